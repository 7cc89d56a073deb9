//! `touchline agent`: plays one policy as a player on any rcssserver-protocol server over UDP
//! (the real rcssserver or `touchline sim serve`), optionally with a trainer that places each
//! episode, and optionally records the session in the store (kind `agent` for rule sets,
//! `synthetic` for scripted play; external server).

use crate::cmd::sessions::DataDirArg;
use anyhow::Context;
use clap::Args;
use std::net::{SocketAddr, ToSocketAddrs};
use std::time::Duration;
use touchline_agent::demonstrator::DemonstratorConfig;
use touchline_agent::geometry::Side as AgentSide;
use touchline_agent::policy::{Policy, PolicySpec};
use touchline_agent::rules::LearnedRules;
use touchline_agent::scenario::ScenarioKind;
use touchline_app::policy::player_policy;
use touchline_app::udp::{judge_recorded, play_and_record};
use touchline_net::{AgentConfig, EpisodePlan};
use touchline_protocol::{ProtocolVersion, TeamName};
use touchline_store::blocking::Store;
use touchline_store::schema::{ServerInfo, ServerMode};
use touchline_store::{SessionMeta, SessionRow};

/// Arguments of `touchline agent`.
#[derive(Debug, Args)]
pub struct AgentArgs {
    /// The server's player port, HOST:PORT.
    #[arg(long, default_value = "127.0.0.1:6000")]
    server: String,
    /// Team name (1-15 of `[-+_a-zA-Z0-9]`).
    #[arg(long, default_value = "Touchline")]
    team: String,
    /// The policy: demonstrator, idle or rules:PATH (static and zone are team policies that
    /// play from ground truth, which a network player does not have).
    #[arg(long, default_value = "demonstrator")]
    policy: PolicySpec,
    /// Protocol version sent at init.
    #[arg(long = "version", value_parser = ["15", "19"], default_value = "19")]
    protocol: String,
    /// Stop after this many cycles (decisions); default: play until the server stops.
    #[arg(long)]
    cycles: Option<u32>,
    /// The server's trainer port, HOST:PORT: place ball and player at each episode start.
    #[arg(long)]
    trainer: Option<String>,
    /// Whose placement the trainer uses: find-ball, dribble-static or match.
    #[arg(long, default_value = "find-ball")]
    scenario: ScenarioKind,
    /// Seed of the first episode's placement (episode k uses SEED + k) and of the
    /// demonstrator's slips.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Cycles per trainer episode (default: the scenario's budget).
    #[arg(long)]
    episode_cycles: Option<u32>,
    /// Connect as the goalie.
    #[arg(long)]
    goalie: bool,
    /// Give up when the server says nothing for this many seconds.
    #[arg(long, default_value_t = 5.0)]
    timeout_s: f64,
    /// Record the session in the store (server external; kind `agent` for rules:PATH,
    /// `synthetic` for the demonstrator and idle).
    #[arg(long)]
    record: bool,
    #[command(flatten)]
    data_dir: DataDirArg,
}

/// The address of HOST:PORT, IPv4 first (`localhost` may list `::1` first while rcssserver
/// listens on IPv4 only).
pub(crate) fn resolve(what: &str, addr: &str) -> anyhow::Result<SocketAddr> {
    let all: Vec<SocketAddr> = addr
        .to_socket_addrs()
        .with_context(|| format!("{what} `{addr}`: expected HOST:PORT"))?
        .collect();
    all.iter()
        .find(|a| a.is_ipv4())
        .or_else(|| all.first())
        .copied()
        .with_context(|| format!("{what} `{addr}` resolves to no address"))
}

/// Registers the rule file at `path` in `store`'s registry (the existing version when the
/// same rules are registered already).
pub(crate) fn register_rule_file(
    store: &Store,
    path: &str,
    rules: &touchline_learner::RuleSet,
) -> anyhow::Result<touchline_store::RuleSetVersion> {
    let registry = touchline_app::registry::Registry::new(store.inner().clone());
    store
        .block_on(registry.register_rule_file(rules, path))
        .with_context(|| format!("registering rule set {path}"))
}

/// The policy `args` name; `rules` is `rules:PATH`'s file, already loaded.
fn policy_for(args: &AgentArgs, rules: Option<&LearnedRules>) -> anyhow::Result<Box<dyn Policy>> {
    Ok(player_policy(
        &args.policy,
        rules,
        DemonstratorConfig {
            seed: args.seed,
            ..DemonstratorConfig::default()
        },
    )?)
}

/// Runs `touchline agent`.
pub fn run(args: AgentArgs) -> anyhow::Result<()> {
    let server = resolve("--server", &args.server)?;
    let team = TeamName::new(&args.team)
        .with_context(|| format!("--team `{}`: expected 1 to 15 of [-+_a-zA-Z0-9]", args.team))?;
    anyhow::ensure!(
        args.timeout_s.is_finite() && args.timeout_s > 0.0,
        "--timeout-s must be a positive number of seconds, got {}",
        args.timeout_s
    );
    let version: u32 = args.protocol.parse().context("--version")?;
    let mut cfg = AgentConfig::new(server, team);
    cfg.version = ProtocolVersion(f64::from(version));
    cfg.goalie = args.goalie;
    cfg.max_cycles = args.cycles;
    cfg.silence_timeout = Duration::from_secs_f64(args.timeout_s);
    cfg.episodes = match &args.trainer {
        Some(t) => Some(EpisodePlan {
            trainer: resolve("--trainer", t)?,
            scenario: args.scenario,
            first_seed: args.seed,
            episode_cycles: args.episode_cycles,
            episodes: None,
        }),
        None => None,
    };
    let rules = match &args.policy {
        PolicySpec::Rules(path) => Some(crate::cmd::load_rule_file(path)?),
        _ => None,
    };
    let store = if args.record {
        Some(args.data_dir.open()?)
    } else {
        None
    };
    // A rule file is registered by content hash on first use, so the session names its
    // version and records the rule that fired every cycle.
    let rule_set_version = match (&args.policy, &rules, &store) {
        (PolicySpec::Rules(path), Some(r), Some(store)) => {
            Some(register_rule_file(store, path, r.rule_set())?)
        }
        _ => None,
    };
    let mut policy = policy_for(&args, rules.as_ref())?;

    let meta = SessionMeta {
        policy: Some(policy.name()),
        server: ServerInfo {
            mode: ServerMode::External,
            address: Some(server.to_string()),
            protocol_version: version,
        },
        tags: vec!["udp".to_string()],
        rule_set_version,
        ..SessionMeta::new(
            crate::cmd::run::stored_kind(&policy.name()),
            args.scenario.name(),
            args.seed,
        )
    };
    let (summary, recorded) = play_and_record(&cfg, policy.as_mut(), store.as_ref(), meta)
        .with_context(|| format!("playing on {server}"))?;
    let side = match summary.side {
        AgentSide::Left => "l",
        AgentSide::Right => "r",
    };
    println!(
        "side={side} unum={} cycles={} commands={} sees={} synch={} last_time={} skipped={} server_errors={}",
        summary.unum,
        summary.cycles,
        summary.commands,
        summary.sees,
        summary.synch,
        summary.last_time,
        summary.skipped,
        summary.server_errors
    );
    if let Some((x, y, body)) = summary.pose {
        println!("pose x={x:.2} y={y:.2} body_deg={body:.1}");
    }
    for (i, r) in summary.episodes.iter().enumerate() {
        println!("episode {} result={r}", i + 1);
    }
    if let (Some(row), Some(store)) = (recorded, store.as_ref()) {
        report_recorded(store, &row)?;
    }
    Ok(())
}

/// Prints `recorded session N`, runs the detectors an embedded session runs over what the
/// session recorded (with no ground truth over UDP they judge by the percept and the
/// commands) and prints `flaws session=N count=M`.
pub(crate) fn report_recorded(store: &Store, row: &SessionRow) -> anyhow::Result<()> {
    println!("recorded session {}", row.id);
    let count = judge_recorded(store, row)?;
    println!("flaws session={} count={count}", row.id);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cmd::test_support::synch_server;
    use touchline_agent::policy::{IdlePolicy, RuleSetPolicy};
    use touchline_store::schema::Outcome;
    use touchline_store::schema::SessionKind;

    /// A session played over UDP against the embedded server is stored as an agent session on
    /// an external server, with every decided cycle and the trainer's episodes.
    #[test]
    fn records_a_udp_session() {
        let server = synch_server();
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        let mut cfg = AgentConfig::new(server.player_addr(), TeamName::new("Touchline").unwrap());
        cfg.max_cycles = Some(40);
        cfg.episodes = Some(EpisodePlan {
            trainer: server.trainer_addr(),
            scenario: ScenarioKind::FindBall,
            first_seed: 2,
            episode_cycles: Some(25),
            episodes: None,
        });
        let meta = SessionMeta {
            policy: Some("idle".to_string()),
            server: ServerInfo {
                mode: ServerMode::External,
                address: Some(server.player_addr().to_string()),
                protocol_version: 19,
            },
            ..SessionMeta::new(SessionKind::Agent, "find-ball", 2)
        };
        let (summary, row) = play_and_record(&cfg, &mut IdlePolicy, Some(&store), meta).unwrap();
        let row = row.unwrap();
        assert_eq!(summary.cycles, 40);
        assert_eq!(row.kind, SessionKind::Agent);
        assert_eq!(row.cycles, 40);
        assert_eq!(row.server.mode, ServerMode::External);
        assert_eq!(row.server.protocol_version, 19);
        assert_eq!(
            row.server.address.as_deref(),
            Some(server.player_addr().to_string().as_str())
        );
        assert_eq!(row.controlled.unum, 1);
        let episodes = store.episodes(row.id).unwrap();
        let outcomes: Vec<Outcome> = episodes.iter().map(|e| e.outcome).collect();
        assert_eq!(outcomes, vec![Outcome::Timeout, Outcome::Timeout]);
        assert_eq!((episodes[0].first_cycle, episodes[0].last_cycle), (1, 25));
        server.shutdown().unwrap();
    }

    /// A match over UDP played to its length is over at full time, and its episode row has
    /// the goals the referee announced and the outcome by the score, as an embedded session's
    /// (it was a `timeout` with no goals before, and a full time was always a draw).
    #[test]
    fn a_match_over_udp_records_its_score_and_full_time_outcome() {
        let server = synch_server();
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        let mut cfg = AgentConfig::new(server.player_addr(), TeamName::new("Touchline").unwrap());
        cfg.episodes = Some(EpisodePlan {
            trainer: server.trainer_addr(),
            scenario: ScenarioKind::Match,
            first_seed: 4,
            episode_cycles: Some(900),
            episodes: Some(1),
        });
        let meta = SessionMeta {
            policy: Some("demonstrator".to_string()),
            ..SessionMeta::new(SessionKind::Synthetic, "match", 4)
        };
        let mut demo = touchline_agent::demonstrator::Demonstrator::new(
            touchline_agent::demonstrator::DemonstratorConfig::default(),
        );
        let (_, row) = play_and_record(&cfg, &mut demo, Some(&store), meta).unwrap();
        let row = row.unwrap();
        let episodes = store.episodes(row.id).unwrap();
        assert_eq!(episodes.len(), 1);
        // The goals the referee announced to the player, from the recorded hear messages.
        let mut heard = (0u32, 0u32);
        touchline_store::for_each_message(&row.mcap_path, touchline_store::ReadMode::Strict, |m| {
            if m.topic == "/percept" {
                let text = String::from_utf8_lossy(&m.data);
                heard.0 += text.matches("referee goal_l_").count() as u32;
                heard.1 += text.matches("referee goal_r_").count() as u32;
            }
            Ok(())
        })
        .unwrap();
        let e = &episodes[0];
        assert!(
            heard.0 >= 1,
            "the demonstrator scored no goal against an empty field"
        );
        assert_eq!((e.goals_for, e.goals_against), heard);
        assert_eq!(e.outcome, Outcome::Win);
        server.shutdown().unwrap();
    }

    /// A rule-set agent over UDP records the rule that fired in every cycle it decided, under
    /// the version its file was registered as (the same version when registered again).
    #[test]
    fn a_rule_set_agent_records_the_rule_that_fired() {
        let server = synch_server();
        let dir = tempfile::tempdir().unwrap();
        let rules = dir.path().join("rules.txt");
        std::fs::write(
            &rules,
            "PART decision list\n------------------\n\n: turn10 (3.0)\n\nNumber of Rules  : \t1\n",
        )
        .unwrap();
        let path = rules.to_str().unwrap();
        let data = dir.path().join("data");
        let text = std::fs::read_to_string(&rules).unwrap();
        let loaded = LearnedRules::from_text(&text).unwrap();
        let store = Store::open(&data).unwrap();
        let v = register_rule_file(&store, path, loaded.rule_set()).unwrap();
        assert_eq!(
            register_rule_file(&store, path, loaded.rule_set()).unwrap(),
            v
        );
        let mut cfg = AgentConfig::new(server.player_addr(), TeamName::new("Touchline").unwrap());
        cfg.max_cycles = Some(30);
        let mut policy = RuleSetPolicy::new(format!("rules:{path}"), loaded);
        let meta = SessionMeta {
            policy: Some(format!("rules:{path}")),
            rule_set_version: Some(v),
            ..SessionMeta::new(SessionKind::Agent, "find-ball", 1)
        };
        let (summary, row) = play_and_record(&cfg, &mut policy, Some(&store), meta).unwrap();
        let row = row.unwrap();
        assert_eq!(row.rule_set_version, Some(v));
        let mut fired = Vec::new();
        touchline_store::for_each_message(&row.mcap_path, touchline_store::ReadMode::Strict, |m| {
            if m.topic == "/rule" {
                fired.push(m.sequence);
            }
            Ok(())
        })
        .unwrap();
        assert_eq!(fired.len() as u64, row.cycles, "{} cycles", summary.cycles);
        store.close();
        server.shutdown().unwrap();
    }
}
