//! `touchline run SCENARIO --policy POLICY --episodes N --seed S`: runs the trainer's
//! scenarios on the embedded simulator as fast as it goes, one line per episode and a summary
//! whose last line is `total: episodes=N cycles=C wall_s=W`.

use crate::cmd::sessions::DataDirArg;
use crate::progress::Progress;
use anyhow::Context;
use clap::{Args, ValueEnum};
use std::time::Instant;
use touchline_agent::demonstrator::DemonstratorConfig;
use touchline_agent::geometry::Side;
use touchline_agent::policy::{Policy, PolicySpec};
use touchline_agent::rules::LearnedRules;
use touchline_agent::runner::{
    run_episode, Controller, EpisodeOutcome, EpisodeResult, EpisodeSpec, NoObserver, PerceptionPath,
};
use touchline_agent::scenario::ScenarioKind;
use touchline_agent::team::{TeamKind, TeamPolicy};
use touchline_app::policy::{player_policy, PolicyError};

/// Who plays against the controlled side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OpponentsArg {
    /// The scenario's own: none in find-ball, static in dribble-static, zone in match.
    Default,
    /// Nobody.
    None,
    /// Static players that only kick the ball away.
    Static,
    /// The zone-defence team.
    Zone,
}

/// How the controlled player's messages reach its world model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PerceptionArg {
    /// Print and parse the server's see/sense_body text (the real server's path).
    Text,
    /// Convert the simulator's typed view directly (same values, faster).
    Structured,
}

/// Arguments of `touchline run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The scenario: find-ball, dribble-static or match.
    scenario: ScenarioKind,
    /// The controlled side's policy: demonstrator, static, zone, idle or rules:PATH.
    #[arg(long, default_value = "demonstrator")]
    policy: PolicySpec,
    /// The opponents.
    #[arg(long, value_enum, default_value = "default")]
    opponents: OpponentsArg,
    /// Number of episodes; episode i (from 0) uses seed S + i.
    #[arg(long, default_value_t = 1)]
    episodes: u32,
    /// Seed of the first episode.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Cycle budget per episode (default: the scenario's).
    #[arg(long)]
    max_cycles: Option<u32>,
    /// Perception path of the controlled player.
    #[arg(long, value_enum, default_value = "text")]
    perception: PerceptionArg,
    /// Demonstrator: reaction delay in cycles.
    #[arg(long, default_value_t = DemonstratorConfig::default().reaction_delay_cycles)]
    reaction_delay: u32,
    /// Demonstrator: probability of a random slip per cycle.
    #[arg(long, default_value_t = DemonstratorConfig::default().error_rate)]
    error_rate: f64,
    /// Store each episode as a session, with its flaws: kind `agent` for rules:PATH,
    /// `synthetic` for the demonstrator and idle. With `--server`, the whole run is one
    /// session (as `touchline agent --record`: the server's address, every episode, the flaw
    /// detectors after it).
    #[arg(long)]
    record: bool,
    /// With --record: record each session as a summary (its episodes and the flaws found
    /// while it played, no per-cycle messages), as evaluation episodes are by default; the
    /// cycles replay identically from the seed.
    #[arg(long, requires = "record")]
    summary: bool,
    /// Play on an rcssserver-protocol server over UDP (a real rcssserver, or `touchline sim
    /// serve`) instead of the embedded simulator; its trainer places every episode, and the
    /// scenario's opponents connect as clients (then the server needs
    /// `server::fullstate_r=1`: they play right, the striker left; `--opponents none` plays without them).
    #[arg(long, value_name = "HOST:PORT")]
    server: Option<String>,
    /// Embedded: seed the simulator's noise with K + episode instead of the placement's seed
    /// (the same placements under other noise draws; episode 1 with `--noise-seed K` is the
    /// run `touchline sim serve --seed K` gives over UDP).
    #[arg(long, value_name = "K", conflicts_with_all = ["server", "record"])]
    noise_seed: Option<u64>,
    /// The server's trainer port (default: the player port + 1, as rcssserver has it).
    #[arg(long, value_name = "HOST:PORT", requires = "server")]
    trainer: Option<String>,
    /// What the opponents decide from over UDP: the server's full state (`fullstate`, the
    /// embedded run's ground truth) or each player's own `see` (`see`, on a server started
    /// without `server::fullstate_r`).
    #[arg(
        long,
        value_enum,
        default_value = "fullstate",
        value_name = "fullstate|see",
        requires = "server"
    )]
    opponents_perception: crate::cmd::team::PerceptionArg,
    #[command(flatten)]
    data_dir: DataDirArg,
}

/// The controlled side, built afresh for every episode.
enum Own {
    Agent(Box<dyn Policy>),
    Team(Box<dyn TeamPolicy>),
}

/// The opponents asked for, the scenario's own resolved.
fn opponents_kind(args: &RunArgs) -> Option<TeamKind> {
    match args.opponents {
        OpponentsArg::Default => TeamKind::of_scenario(args.scenario),
        OpponentsArg::Static => Some(TeamKind::Static),
        OpponentsArg::Zone => Some(TeamKind::Zone),
        OpponentsArg::None => None,
    }
}

fn opponents_for(args: &RunArgs) -> Option<Box<dyn TeamPolicy>> {
    opponents_kind(args).map(|k| k.policy(Side::Right))
}

/// Validated, ready-to-run arguments.
struct Plan {
    rules: Option<LearnedRules>,
    /// The registry version of a recorded rule file (registered by content hash).
    rule_set_version: Option<touchline_store::RuleSetVersion>,
}

fn own_for(args: &RunArgs, plan: &Plan, seed: u64) -> Result<Own, PolicyError> {
    match &args.policy {
        PolicySpec::Static => Ok(Own::Team(TeamKind::Static.policy(Side::Left))),
        PolicySpec::Zone => Ok(Own::Team(TeamKind::Zone.policy(Side::Left))),
        spec => Ok(Own::Agent(player_policy(
            spec,
            plan.rules.as_ref(),
            DemonstratorConfig {
                reaction_delay_cycles: args.reaction_delay,
                error_rate: args.error_rate,
                seed,
            },
        )?)),
    }
}

/// Runs `touchline run`.
pub fn run(args: RunArgs) -> anyhow::Result<()> {
    anyhow::ensure!(args.episodes > 0, "--episodes must be at least 1");
    anyhow::ensure!(
        (0.0..=1.0).contains(&args.error_rate),
        "--error-rate must be within 0..=1, got {}",
        args.error_rate
    );
    let rules = match &args.policy {
        PolicySpec::Rules(path) => Some(crate::cmd::load_rule_file(path)?),
        _ => None,
    };
    let mut plan = Plan {
        rules,
        rule_set_version: None,
    };
    let perception = match args.perception {
        PerceptionArg::Text => PerceptionPath::Text,
        PerceptionArg::Structured => PerceptionPath::Structured,
    };
    let recording = if args.record {
        anyhow::ensure!(
            args.max_cycles.is_none(),
            "--max-cycles: recorded episodes play the scenario's own budget; drop it or --record"
        );
        anyhow::ensure!(
            matches!(
                args.policy,
                PolicySpec::Demonstrator | PolicySpec::Idle | PolicySpec::Rules(_)
            ),
            "--record: policy {} is a ground-truth team, not a recordable player; use \
             demonstrator, idle or rules:PATH",
            args.policy
        );
        if args.server.is_some() {
            // Over UDP the client records the session (`run_on_server`).
            None
        } else {
            let runtime = crate::cmd::serve::runtime()?;
            let dir = args.data_dir.resolve();
            let location = crate::cmd::store_location(&dir)?;
            let store = runtime
                .block_on(touchline_store::Store::open_at(&location))
                .with_context(|| format!("opening the session store in {}", dir.display()))?;
            // A rule file is registered by content hash on first use (the same rules again get
            // the same version), so its sessions record the rule that fired every cycle.
            if let (PolicySpec::Rules(path), Some(rules)) = (&args.policy, &plan.rules) {
                let registry = touchline_app::registry::Registry::new(store.clone());
                let v = runtime
                    .block_on(registry.register_rule_file(rules.rule_set(), path))
                    .with_context(|| format!("registering rule set {path}"))?;
                plan.rule_set_version = Some(v);
            }
            Some((runtime, store))
        }
    } else {
        None
    };
    let started = Instant::now();
    let outcomes = match &args.server {
        Some(server) => run_on_server(&args, &plan, server)?,
        None => run_embedded(&args, &plan, perception, recording.as_ref())?,
    };
    let wall_s = started.elapsed().as_secs_f64();
    let count = |r: EpisodeResult| outcomes.iter().filter(|o| o.result == r).count();
    let cycles: u64 = outcomes.iter().map(|o| u64::from(o.cycles)).sum();
    let goals_for: u32 = outcomes.iter().map(|o| o.goals_for).sum();
    let goals_against: u32 = outcomes.iter().map(|o| o.goals_against).sum();
    println!(
        "results: goal={} conceded={} out={} timeout={} full-time={}",
        count(EpisodeResult::Goal),
        count(EpisodeResult::Conceded),
        count(EpisodeResult::Out),
        count(EpisodeResult::Timeout),
        count(EpisodeResult::FullTime)
    );
    println!(
        "scenario={} policy={} goals_for={goals_for} goals_against={goals_against} cycles_per_s={:.0}",
        args.scenario,
        args.policy,
        cycles as f64 / wall_s.max(1e-9)
    );
    println!(
        "total: episodes={} cycles={cycles} wall_s={wall_s:.3}",
        outcomes.len()
    );
    Ok(())
}

/// Plays the episodes on the embedded simulator, through the recorder when `recording` is
/// given. Prints the episode lines as they end.
fn run_embedded(
    args: &RunArgs,
    plan: &Plan,
    perception: PerceptionPath,
    recording: Option<&(tokio::runtime::Runtime, touchline_store::Store)>,
) -> anyhow::Result<Vec<EpisodeOutcome>> {
    let mut outcomes = Vec::with_capacity(args.episodes as usize);
    let progress = Progress::new(args.scenario.name(), u64::from(args.episodes), "episodes");
    for i in 0..args.episodes {
        let seed = args.seed.wrapping_add(u64::from(i));
        progress.set(u64::from(i), &format!("seed {seed}"));
        if let Some((runtime, store)) = recording {
            let (out, id) = record_episode(args, plan, perception, seed, runtime, store)
                .with_context(|| format!("episode {} (seed {seed})", i + 1))?;
            progress.println(&format!("{} session={id}", episode_line(i, seed, &out)));
            outcomes.push(out);
            continue;
        }
        let spec = EpisodeSpec {
            max_cycles: args.max_cycles,
            perception,
            noise_seed: args.noise_seed.map(|k| k.wrapping_add(u64::from(i))),
            ..EpisodeSpec::new(args.scenario, seed)
        };
        let mut own = own_for(args, plan, seed)?;
        let mut opp = opponents_for(args);
        let controller = match &mut own {
            Own::Agent(p) => Controller::Agent(p.as_mut()),
            Own::Team(t) => Controller::Team(t.as_mut()),
        };
        // Coerce inside the closure: `Option<&mut T>` does not shorten the object lifetime.
        let opp_ref = opp.as_mut().map(|o| o.as_mut() as &mut dyn TeamPolicy);
        let out = run_episode(&spec, controller, opp_ref, &mut NoObserver)
            .with_context(|| format!("episode {} (seed {seed})", i + 1))?;
        progress.println(&episode_line(i, seed, &out));
        outcomes.push(out);
    }
    progress.finish();
    Ok(outcomes)
}

/// Plays the episodes over UDP: the client places each with the trainer, and the referee's
/// messages give each episode's goals. Prints the episode lines as they end.
fn run_on_server(args: &RunArgs, plan: &Plan, server: &str) -> anyhow::Result<Vec<EpisodeOutcome>> {
    use touchline_agent::scenario::OPPONENT_TEAM;
    use touchline_net::{AgentConfig, ClientObserver, EpisodePlan, Opponents, TeamConfig};
    use touchline_store::schema::{ServerInfo, ServerMode};
    use touchline_store::SessionMeta;
    let server_addr = crate::cmd::agent::resolve("--server", server)?;
    let trainer_addr = match &args.trainer {
        Some(t) => crate::cmd::agent::resolve("--trainer", t)?,
        None => {
            let mut t = server_addr;
            let port = server_addr
                .port()
                .checked_add(1)
                .with_context(|| format!("--server {server}: no port after it for the trainer"))?;
            t.set_port(port);
            t
        }
    };
    let Own::Agent(mut policy) = own_for(args, plan, args.seed)? else {
        anyhow::bail!(
            "--server: policy {} is a ground-truth team; a network player needs demonstrator, \
             idle or rules:PATH",
            args.policy
        );
    };
    let team = touchline_protocol::TeamName::new("Touchline").context("team name")?;
    let mut cfg = AgentConfig::new(server_addr, team);
    cfg.episodes = Some(EpisodePlan {
        trainer: trainer_addr,
        scenario: args.scenario,
        first_seed: args.seed,
        episode_cycles: args.max_cycles,
        episodes: Some(args.episodes),
    });

    /// Prints and keeps each episode's outcome as the client reports it.
    struct Tally {
        first_seed: u64,
        outcomes: Vec<EpisodeOutcome>,
    }
    impl ClientObserver for Tally {
        fn episode_end(&mut self, episode: u32, out: &EpisodeOutcome) {
            let seed = self.first_seed.wrapping_add(u64::from(episode));
            println!("{}", episode_line(episode, seed, out));
            self.outcomes.push(*out);
        }
    }
    let mut tally = Tally {
        first_seed: args.seed,
        outcomes: Vec::new(),
    };
    // `--record`: the session goes through `touchline agent --record`'s recorder, with the
    // server's address and protocol, the rule that fired, and the flaw detectors after it.
    let store = if args.record {
        Some(args.data_dir.open()?)
    } else {
        None
    };
    let rule_set_version = match (&args.policy, &plan.rules, &store) {
        (PolicySpec::Rules(path), Some(r), Some(store)) => Some(
            crate::cmd::agent::register_rule_file(store, path, r.rule_set())?,
        ),
        _ => None,
    };
    let meta = SessionMeta {
        policy: Some(policy.name()),
        server: ServerInfo {
            mode: ServerMode::External,
            address: Some(server_addr.to_string()),
            protocol_version: cfg.version.0.round() as u32,
        },
        tags: vec!["udp".to_string()],
        rule_set_version,
        ..SessionMeta::new(stored_kind(&policy.name()), args.scenario.name(), args.seed)
    };
    // The striker connects first and gets the left side, as in the embedded runner; the
    // scenario's opponents connect after it as a team of their own (the right side, so the
    // server needs `server::fullstate_r=1`), and the first episode is placed once they have
    // their first full state. They leave when the striker's episodes are over.
    let team_cfg = match opponents_kind(args) {
        Some(kind) => Some((
            kind,
            TeamConfig {
                server: server_addr,
                team: touchline_protocol::TeamName::new(OPPONENT_TEAM)
                    .context("opponent team name")?,
                version: cfg.version,
                side: None,
                players: crate::cmd::team::team_players(kind, args.seed),
                silence_timeout: cfg.silence_timeout,
                perception: args.opponents_perception.into(),
            },
        )),
        None => None,
    };
    let make = |side: Side| {
        team_cfg
            .as_ref()
            .map_or(TeamKind::Zone, |(kind, _)| *kind)
            .policy(side)
    };
    let opponents = team_cfg.as_ref().map(|(_, config)| Opponents {
        config: config.clone(),
        make: &make,
    });
    let (_, team, recorded) = touchline_app::udp::play_and_record_with(
        &cfg,
        policy.as_mut(),
        opponents,
        store.as_ref(),
        meta,
        &mut tally,
    )
    .with_context(|| format!("playing on {server}"))?;
    if let (Some(row), Some(store)) = (recorded, store.as_ref()) {
        crate::cmd::agent::report_recorded(store, &row)?;
    }
    if let Some(summary) = team {
        tracing::info!(
            cycles = summary.cycles,
            commands = summary.commands,
            "the opponents left"
        );
    }
    Ok(tally.outcomes)
}

/// The line printed for episode `i` (from 0).
fn episode_line(i: u32, seed: u64, out: &EpisodeOutcome) -> String {
    format!(
        "episode {} seed={seed} result={} cycles={} goals_for={} goals_against={}",
        i + 1,
        out.result,
        out.cycles,
        out.goals_for,
        out.goals_against
    )
}

/// The store's kind of a session played by `policy_name`: `agent` for rule sets, `synthetic`
/// for scripted play (the demonstrator, idle), as `runner::session_kind` files it.
pub(crate) fn stored_kind(policy_name: &str) -> touchline_store::schema::SessionKind {
    match touchline_agent::runner::session_kind(policy_name) {
        touchline_agent::runner::SessionKind::Agent => touchline_store::schema::SessionKind::Agent,
        touchline_agent::runner::SessionKind::Synthetic => {
            touchline_store::schema::SessionKind::Synthetic
        }
    }
}

/// Plays one episode through the daemon's recording path (the same one live sessions use):
/// every cycle into the session's MCAP file, flaws detected on the way and stored.
fn record_episode(
    args: &RunArgs,
    plan: &Plan,
    perception: PerceptionPath,
    seed: u64,
    runtime: &tokio::runtime::Runtime,
    store: &touchline_store::Store,
) -> anyhow::Result<(EpisodeOutcome, touchline_store::SessionId)> {
    use touchline_app::record::{begin, play_session, SessionPlan};
    let Own::Agent(mut policy) = own_for(args, plan, seed)? else {
        anyhow::bail!("--record needs a player policy");
    };
    let mut meta =
        touchline_store::SessionMeta::new(stored_kind(&policy.name()), args.scenario.name(), seed);
    meta.policy = Some(policy.name());
    meta.rule_set_version = plan.rule_set_version;
    let recorder = runtime.block_on(begin(
        store,
        meta,
        touchline_store::RecorderConfig {
            cycle_messages: !args.summary,
            // A summary is played again from its seed, as evaluation episodes are: no
            // fdatasync per flush (a crash leaves it `interrupted`, never wrong).
            fsync_on_flush: !args.summary,
            ..touchline_store::RecorderConfig::default()
        },
    ))?;
    let id = recorder.id();
    let session_plan = SessionPlan {
        scenario: args.scenario,
        first_seed: seed,
        episodes: 1,
        perception,
    };
    let never = std::sync::atomic::AtomicBool::new(false);
    let played = play_session(
        runtime.handle(),
        Some(recorder),
        plan.rule_set_version,
        &session_plan,
        policy.as_mut(),
        None,
        &never,
        &touchline_flaws::FlawConfig::default(),
    )?;
    touchline_app::flawstore::save_flaws(runtime.handle(), store, id, &played.flaws)?;
    let out = played
        .outcomes
        .into_iter()
        .next()
        .context("the recorded episode ended without an outcome")?;
    Ok((out, id))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::cmd::test_support::synch_server;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        run: RunArgs,
    }

    /// `run --record` files the demonstrator's (and idle's) sessions as `synthetic`, so
    /// `dataset build --kind synthetic` finds them, and a rule set's as `agent`.
    #[test]
    fn check_record_files_scripted_play_as_synthetic_and_rule_sets_as_agent() {
        use touchline_store::schema::SessionKind;
        let dir = tempfile::tempdir().unwrap();
        let data_dir = dir.path().join("data");
        let rules = dir.path().join("rules.txt");
        std::fs::write(
            &rules,
            "PART decision list\n------------------\n\n: turn10 (3.0)\n\nNumber of Rules  : \t1\n",
        )
        .unwrap();
        let rules_policy = format!("rules:{}", rules.display());
        // `run find-ball --policy P --seed S --record --data-dir D`, then `extra`.
        let record = |policy: &str, seed: &str, extra: &[&str]| {
            let mut argv = vec!["run", "find-ball", "--policy", policy, "--seed", seed];
            argv.extend(["--record", "--data-dir", data_dir.to_str().unwrap()]);
            argv.extend(extra);
            run(Cli::try_parse_from(argv).unwrap().run).unwrap();
        };
        for policy in ["demonstrator", "idle", rules_policy.as_str()] {
            record(policy, "5", &["--perception", "structured"]);
        }
        let store = touchline_store::blocking::Store::open(&data_dir).unwrap();
        let rows = store
            .sessions(&touchline_store::SessionFilter::default())
            .unwrap();
        let mut kinds: Vec<(String, SessionKind)> = rows
            .iter()
            .map(|r| (r.policy.clone().unwrap_or_default(), r.kind))
            .collect();
        kinds.sort_by(|a, b| a.0.cmp(&b.0));
        assert_eq!(
            kinds,
            [
                ("demonstrator".to_string(), SessionKind::Synthetic),
                ("idle".to_string(), SessionKind::Synthetic),
                (rules_policy.clone(), SessionKind::Agent),
            ]
        );
        let synthetic = store
            .sessions(&touchline_store::SessionFilter {
                kind: Some(SessionKind::Synthetic),
                ..Default::default()
            })
            .unwrap();
        assert_eq!(synthetic.len(), 2);
        // The rule file was registered on first use; its session names the version and
        // records the rule that fired in every cycle it acted.
        let agent: Vec<_> = rows
            .iter()
            .filter(|r| r.kind == SessionKind::Agent)
            .collect();
        let version = agent[0].rule_set_version.expect("a registered version");
        let mut rule_messages = 0;
        touchline_store::for_each_message(
            &agent[0].mcap_path,
            touchline_store::ReadMode::Strict,
            |m| {
                rule_messages += u32::from(m.topic == "/rule");
                Ok(())
            },
        )
        .unwrap();
        assert!(
            u64::from(rule_messages) + 1 >= agent[0].cycles && rule_messages > 0,
            "{rule_messages} /rule messages in {} cycles",
            agent[0].cycles
        );
        store.close();
        // The same rules again: the same version, no new registry entry.
        record(rules_policy.as_str(), "6", &[]);
        let store = touchline_store::blocking::Store::open(&data_dir).unwrap();
        let versions: Vec<_> = store
            .sessions(&touchline_store::SessionFilter {
                kind: Some(SessionKind::Agent),
                ..Default::default()
            })
            .unwrap()
            .iter()
            .map(|r| r.rule_set_version)
            .collect();
        assert_eq!(versions, vec![Some(version), Some(version)]);
        store.close();
    }

    fn run_match_on(server: &touchline_net::ServerHandle) -> anyhow::Result<Vec<EpisodeOutcome>> {
        let player = server.player_addr().to_string();
        let trainer = server.trainer_addr().to_string();
        let cli = Cli::try_parse_from([
            "run",
            "match",
            "--episodes",
            "1",
            "--seed",
            "2",
            "--max-cycles",
            "300",
            "--server",
            &player,
            "--trainer",
            &trainer,
        ])?;
        let plan = Plan {
            rules: None,
            rule_set_version: None,
        };
        run_on_server(&cli.run, &plan, &player)
    }

    /// `run match --server` connects the striker first (the left side, as embedded), then the
    /// zone team as four clients of the server (the right side, with `server::fullstate_r`),
    /// and the trainer places them with the striker.
    #[test]
    fn check_run_match_on_a_server_plays_against_the_zone_team_as_clients() {
        let server = crate::cmd::test_support::synch_server_with(&[("fullstate_r", "1")]);
        let outcomes = run_match_on(&server).unwrap();
        assert_eq!(outcomes.len(), 1, "{outcomes:?}");
        assert_eq!(outcomes[0].result, EpisodeResult::FullTime);
        // A match runs to the referee's full time, bounded at twice its cycles (as embedded).
        assert_eq!(outcomes[0].cycles, 600);
        let truth = server.truth();
        let mut sides: Vec<(touchline_sim::Side, u8)> =
            truth.players.iter().map(|p| (p.side, p.unum)).collect();
        sides.sort_by_key(|(s, u)| (*s == touchline_sim::Side::Right, *u));
        use touchline_sim::Side::{Left, Right};
        assert_eq!(
            sides,
            [(Left, 1), (Right, 1), (Right, 2), (Right, 3), (Right, 4)]
        );
        server.shutdown().unwrap();
    }

    /// `run dribble-static --server --record` (the static 11 as clients) files the run as one
    /// session over UDP: the striker's kind, the server's address, its episodes' cycles and
    /// goals.
    #[test]
    fn check_run_on_a_server_records_the_session() {
        let server = crate::cmd::test_support::synch_server_with(&[("fullstate_r", "1")]);
        let dir = tempfile::tempdir().unwrap();
        let data = dir.path().to_string_lossy().to_string();
        let player = server.player_addr().to_string();
        let trainer = server.trainer_addr().to_string();
        let cli = Cli::try_parse_from([
            "run",
            "dribble-static",
            "--episodes",
            "2",
            "--seed",
            "2",
            "--server",
            &player,
            "--trainer",
            &trainer,
            "--record",
            "--data-dir",
            &data,
        ])
        .unwrap();
        let plan = Plan {
            rules: None,
            rule_set_version: None,
        };
        let outcomes = run_on_server(&cli.run, &plan, &player).unwrap();
        assert_eq!(outcomes.len(), 2);
        let store = touchline_store::blocking::Store::open(dir.path()).unwrap();
        let rows = store
            .sessions(&touchline_store::SessionFilter::default())
            .unwrap();
        assert_eq!(rows.len(), 1, "{rows:?}");
        let row = &rows[0];
        assert_eq!(row.kind, touchline_store::schema::SessionKind::Synthetic);
        assert_eq!(
            row.server.mode,
            touchline_store::schema::ServerMode::External
        );
        assert_eq!(row.server.address.as_deref(), Some(player.as_str()));
        assert!(row.tags.iter().any(|t| t == "udp"), "{:?}", row.tags);
        let cycles: u64 = outcomes.iter().map(|o| u64::from(o.cycles)).sum();
        assert!(row.cycles >= cycles, "{row:?} {outcomes:?}");
        let goals: u32 = outcomes.iter().map(|o| o.goals_for).sum();
        assert_eq!(row.goals_for, goals, "{row:?} {outcomes:?}");
        store.close();
        server.shutdown().unwrap();
    }

    /// Without full state for the opponents' side the run stops at once and names the option.
    #[test]
    fn check_run_match_on_a_server_without_full_state_names_the_option() {
        let server = crate::cmd::test_support::synch_server();
        let err = format!("{:#}", run_match_on(&server).unwrap_err());
        assert!(err.contains("server::fullstate_r=1"), "{err}");
        server.shutdown().unwrap();
    }

    /// `--server` plays the asked number of trainer-placed episodes over real UDP (the embedded
    /// simulator served in synch mode on ephemeral ports) and then leaves.
    #[test]
    fn check_run_on_a_server_plays_the_asked_episodes() {
        let server = synch_server();
        let player = server.player_addr().to_string();
        let trainer = server.trainer_addr().to_string();
        let cli = Cli::try_parse_from([
            "run",
            "find-ball",
            "--policy",
            "demonstrator",
            "--episodes",
            "2",
            "--seed",
            "3",
            "--max-cycles",
            "150",
            "--server",
            &player,
            "--trainer",
            &trainer,
        ])
        .unwrap();
        let plan = Plan {
            rules: None,
            rule_set_version: None,
        };
        let outcomes = run_on_server(&cli.run, &plan, &player).unwrap();
        assert_eq!(outcomes.len(), 2, "{outcomes:?}");
        for o in &outcomes {
            assert!(o.cycles > 0 && o.cycles <= 150, "{o:?}");
            match o.result {
                EpisodeResult::Goal => assert_eq!((o.goals_for, o.goals_against), (1, 0)),
                EpisodeResult::Timeout => assert_eq!(o.cycles, 150, "{o:?}"),
                _ => {}
            }
        }
        server.shutdown().unwrap();
    }
}
