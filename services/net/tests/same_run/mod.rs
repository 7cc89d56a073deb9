//! The embedded run and the same run over UDP on our server are the same run: one seed gives
//! the same messages to the striker, the same commands back, the same ground truth and the
//! same team decisions every cycle, and the same outcome (issue 36, item 1).

use std::sync::{Arc, Mutex};
use std::time::Duration;
use touchline_agent::action::Command;
use touchline_agent::demonstrator::{Demonstrator, DemonstratorConfig};
use touchline_agent::geometry::Side;
use touchline_agent::policy::{Policy, RuleSetPolicy};
use touchline_agent::rules::LearnedRules;
use touchline_agent::runner::{
    run_episode, Controller, CycleObserver, CycleRecord, EpisodeOutcome, EpisodeSpec,
};
use touchline_agent::scenario::{ScenarioKind, OPPONENT_TEAM};
use touchline_agent::team::{FieldTruth, TeamKind, TeamPolicy};
use touchline_agent::wire::to_player_command;
use touchline_net::{
    run_agent_against, AgentConfig, ClientCycle, ClientObserver, EpisodePlan, Opponents, Server,
    ServerConfig, TeamConfig, TeamPlayer, Timing,
};
use touchline_protocol::{ProtocolVersion, TeamName};
use touchline_sim as sim;

/// One cycle of the striker: what it got and what it sent.
#[derive(Debug, Clone, PartialEq)]
struct StrikerCycle {
    sense_body: String,
    see: Option<String>,
    command: Option<String>,
    rule: Option<usize>,
}

/// One decision of the opponents: the ground truth they decided on and their commands.
#[derive(Debug, Clone, PartialEq)]
struct TeamCycle {
    truth: String,
    commands: Vec<(u8, String)>,
}

fn truth_line(t: &FieldTruth) -> String {
    let mut s = format!(
        "t={} ball=({:?},{:?}) v=({:?},{:?})",
        t.time, t.ball_pos.x, t.ball_pos.y, t.ball_vel.x, t.ball_vel.y
    );
    for p in &t.players {
        s.push_str(&format!(
            " {}{}=({:?},{:?}) v=({:?},{:?}) b={:?} n={:?} st={:?}",
            p.side.letter(),
            p.unum,
            p.pos.x,
            p.pos.y,
            p.vel.x,
            p.vel.y,
            p.body_deg,
            p.neck_deg,
            p.stamina
        ));
    }
    s
}

fn command_text(c: &Command) -> String {
    to_player_command(c).to_string()
}

/// A team policy that writes down every decision.
struct Logged {
    inner: Box<dyn TeamPolicy>,
    log: Arc<Mutex<Vec<TeamCycle>>>,
}

impl TeamPolicy for Logged {
    fn name(&self) -> String {
        self.inner.name()
    }
    fn side(&self) -> Side {
        self.inner.side()
    }
    fn decide(&mut self, truth: &FieldTruth) -> Vec<(u8, Command)> {
        let out = self.inner.decide(truth);
        self.log.lock().unwrap().push(TeamCycle {
            truth: truth_line(truth),
            commands: out.iter().map(|(u, c)| (*u, command_text(c))).collect(),
        });
        out
    }
}

#[derive(Default)]
struct EmbeddedLog {
    cycles: Vec<StrikerCycle>,
}

impl CycleObserver for EmbeddedLog {
    fn cycle(&mut self, r: &CycleRecord<'_>) {
        let Some(a) = r.agent else { return };
        self.cycles.push(StrikerCycle {
            sense_body: a.sense_body_text.clone().unwrap_or_default(),
            see: a.see_text.clone(),
            command: a.command.as_ref().map(command_text),
            rule: a.decision.explanation.as_ref().and_then(|e| e.rule_index),
        });
    }
}

#[derive(Default)]
struct UdpLog {
    cycles: Vec<StrikerCycle>,
    outcomes: Vec<EpisodeOutcome>,
}

impl ClientObserver for UdpLog {
    fn cycle(&mut self, c: &ClientCycle<'_>) {
        let pick = |head: &str| {
            c.messages
                .iter()
                .rev()
                .find(|m| m.starts_with(head))
                .map(|m| m.trim_end_matches('\0').to_string())
        };
        // A see of an earlier cycle is not this cycle's (none arrives late in v19).
        let see = pick("(see ").filter(|s| s.starts_with(&format!("(see {} ", c.time)));
        self.cycles.push(StrikerCycle {
            sense_body: pick("(sense_body ").unwrap_or_default(),
            see,
            command: c.command.map(command_text),
            rule: c.decision.explanation.as_ref().and_then(|e| e.rule_index),
        });
    }
    fn episode_end(&mut self, _episode: u32, outcome: &EpisodeOutcome) {
        self.outcomes.push(*outcome);
    }
}

fn make_policy(which: &str) -> Box<dyn Policy> {
    match which {
        "demonstrator" => Box::new(Demonstrator::new(DemonstratorConfig::default())),
        _ => {
            let path = concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../agent/tests/data/robosoccer_5370.default.rules.txt"
            );
            let text = std::fs::read_to_string(path).unwrap();
            let rules = LearnedRules::from_text(&text).unwrap();
            Box::new(RuleSetPolicy::new("rules:robosoccer_5370", rules))
        }
    }
}

/// Plays `scenario` with seed `seed` embedded and over UDP on `sim serve` (synch, the same
/// seed) and asserts that the two are the same run, cycle for cycle.
fn check_same_run(scenario: ScenarioKind, which: &str, seed: u64, max_cycles: Option<u32>) {
    let kind = TeamKind::of_scenario(scenario);

    // Embedded.
    let embedded_team = Arc::new(Mutex::new(Vec::new()));
    let mut opponents: Option<Box<dyn TeamPolicy>> = kind.map(|k| {
        Box::new(Logged {
            inner: k.policy(Side::Right),
            log: Arc::clone(&embedded_team),
        }) as Box<dyn TeamPolicy>
    });
    let mut spec = EpisodeSpec::new(scenario, seed);
    spec.max_cycles = max_cycles;
    let mut policy = make_policy(which);
    let mut embedded = EmbeddedLog::default();
    let opponents_ref = opponents
        .as_mut()
        .map(|o| o.as_mut() as &mut dyn TeamPolicy);
    let embedded_out = run_episode(
        &spec,
        Controller::Agent(policy.as_mut()),
        opponents_ref,
        &mut embedded,
    )
    .unwrap();

    // Over UDP: our server with the same seed, the opponents as clients.
    let player = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let trainer = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let mut config = ServerConfig {
        timing: Timing::Synch,
        before_kick_off_pause: Duration::ZERO,
        // A loaded test machine must not make the server go on without someone's commands
        // (rcssserver's 1.25 s): that would be another run, not a bug of either path.
        think_timeout: Duration::from_secs(30),
        world: sim::WorldConfig {
            seed,
            referee: sim::RefereeMode::On,
            ..sim::WorldConfig::default()
        },
        ..ServerConfig::default()
    };
    config.params = touchline_net::ParamOverrides::server_options(&[("fullstate_r", "1")]);
    let server = Server::from_sockets(player, trainer, config)
        .spawn()
        .unwrap();
    let mut cfg = AgentConfig::new(server.player_addr(), TeamName::new("Touchline").unwrap());
    cfg.silence_timeout = Duration::from_secs(5);
    cfg.episodes = Some(EpisodePlan {
        trainer: server.trainer_addr(),
        scenario,
        first_seed: seed,
        episode_cycles: max_cycles,
        episodes: Some(1),
    });
    let udp_team = Arc::new(Mutex::new(Vec::new()));
    let make = |side: Side| {
        Box::new(Logged {
            inner: kind.unwrap_or(TeamKind::Zone).policy(side),
            log: Arc::clone(&udp_team),
        }) as Box<dyn TeamPolicy>
    };
    let team_config = kind.map(|k| TeamConfig {
        server: server.player_addr(),
        team: TeamName::new(OPPONENT_TEAM).unwrap(),
        version: ProtocolVersion::V19,
        side: None,
        players: TeamPlayer::from_placement(
            &touchline_agent::scenario::place(
                k.scenario(),
                seed,
                touchline_agent::scenario::OwnTeam::Striker,
            )
            .opponents,
        ),
        silence_timeout: Duration::from_secs(5),
        perception: touchline_net::TeamPerception::FullState,
    });
    let mut policy = make_policy(which);
    let mut udp = UdpLog::default();
    let (summary, team) = run_agent_against(
        &cfg,
        policy.as_mut(),
        team_config.map(|config| Opponents {
            config,
            make: &make,
        }),
        &mut udp,
    )
    .unwrap();
    server.shutdown().unwrap();
    assert_eq!(
        summary.side,
        Side::Left,
        "the striker plays left, as embedded"
    );
    if kind.is_some() {
        assert_eq!(team.map(|t| t.side), Some(Side::Right));
    }

    let what = format!("{} with {which}, seed {seed}", scenario.name());
    let embedded_team = embedded_team.lock().unwrap();
    let udp_team = udp_team.lock().unwrap();
    if std::env::var_os("SAME_RUN_DEBUG").is_some() {
        for k in 0..3.min(udp_team.len()) {
            eprintln!(
                "E{k} {:?}\nU{k} {:?}",
                embedded_team.get(k),
                udp_team.get(k)
            );
        }
        for k in 0..3.min(udp.cycles.len()) {
            eprintln!(
                "ES{k} {:?}\nUS{k} {:?}",
                embedded.cycles.get(k),
                udp.cycles.get(k)
            );
        }
    }
    for k in 0..embedded_team.len().min(udp_team.len()) {
        assert_eq!(
            embedded_team[k], udp_team[k],
            "{what}: the opponents' decision {k} parts"
        );
    }
    let n = embedded.cycles.len().min(udp.cycles.len());
    for k in 0..n {
        assert_eq!(
            embedded.cycles[k],
            udp.cycles[k],
            "{what}: the striker's cycle {k} (of {} embedded, {} over UDP) parts",
            embedded.cycles.len(),
            udp.cycles.len()
        );
    }
    assert_eq!(embedded.cycles.len(), udp.cycles.len(), "{what}: cycles");
    // The end races with the team's leaving: it leaves once the striker's episode is over,
    // a cycle before the last or a few after it (what it decides then is never played; every
    // decision both made was compared above).
    assert!(
        udp_team.len() + 1 >= embedded_team.len(),
        "{what}: {} team decisions embedded, {} over UDP",
        embedded_team.len(),
        udp_team.len()
    );
    assert_eq!(udp.outcomes, vec![embedded_out], "{what}: the outcome");
}

#[test]
fn find_ball_is_the_same_run_embedded_and_over_udp() {
    check_same_run(ScenarioKind::FindBall, "demonstrator", 7701, None);
    check_same_run(ScenarioKind::FindBall, "rules", 7702, None);
}

#[test]
fn dribble_static_is_the_same_run_embedded_and_over_udp() {
    check_same_run(ScenarioKind::DribbleStatic, "demonstrator", 7700, None);
    check_same_run(ScenarioKind::DribbleStatic, "rules", 7703, None);
}

#[test]
fn a_match_is_the_same_run_embedded_and_over_udp() {
    check_same_run(ScenarioKind::Match, "demonstrator", 4242, None);
    check_same_run(ScenarioKind::Match, "rules", 4243, None);
}
