//! Loopback tests of `touchline-net`: our client against our server over real UDP sockets on
//! ephemeral ports (synch and real-time, protocol 15 and 19, trainer placement), the server's
//! replies to raw datagrams, the client's handling of bad and silent servers, and the zone
//! team playing from its sights.

// Test helpers outside `#[test]` functions unwrap too: a failed socket call fails the test.
#![allow(clippy::unwrap_used)]

mod attention;
mod fake;
mod raw;
mod same_run;
mod team_see;

use raw::RawClient;
use std::net::UdpSocket;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;
use touchline_agent::demonstrator::{Demonstrator, DemonstratorConfig};
use touchline_agent::geometry::Side;
use touchline_agent::policy::{IdlePolicy, Policy};
use touchline_agent::scenario::{place, OwnTeam, ScenarioKind, OPPONENT_TEAM};
use touchline_agent::team::{four_zone_formation, ZoneConfig, ZoneTeam};
use touchline_net::{
    run_agent, AgentConfig, AgentSummary, ClientError, EpisodePlan, NoClientObserver, Server,
    ServerConfig, ServerHandle, TeamClient, TeamConfig, TeamPerception, TeamPlayer, Timing,
};
use touchline_protocol::{ProtocolVersion, TeamName};
use touchline_sim as sim;

/// Real-time tests run 50 ms cycles so that they stay short; the logic is the 100 ms one.
const FAST_REAL_TIME: Timing = Timing::RealTime {
    step: Duration::from_millis(50),
};

fn start_server(timing: Timing) -> ServerHandle {
    let player = UdpSocket::bind("127.0.0.1:0").unwrap();
    let trainer = UdpSocket::bind("127.0.0.1:0").unwrap();
    let config = ServerConfig {
        timing,
        world: sim::WorldConfig {
            seed: 7,
            referee: sim::RefereeMode::On,
            ..sim::WorldConfig::default()
        },
        ..ServerConfig::default()
    };
    Server::from_sockets(player, trainer, config)
        .spawn()
        .unwrap()
}

fn agent_config(server: &ServerHandle, version: f64, cycles: u32, seed: u64) -> AgentConfig {
    let mut cfg = AgentConfig::new(server.player_addr(), TeamName::new("Touchline").unwrap());
    cfg.version = ProtocolVersion(version);
    cfg.max_cycles = Some(cycles);
    cfg.silence_timeout = Duration::from_secs(3);
    cfg.episodes = Some(EpisodePlan {
        trainer: server.trainer_addr(),
        scenario: ScenarioKind::FindBall,
        first_seed: seed,
        episode_cycles: None,
        episodes: None,
    });
    cfg
}

fn play(server: &ServerHandle, cfg: &AgentConfig, policy: &mut dyn Policy) -> AgentSummary {
    let summary = run_agent(cfg, policy, &mut NoClientObserver).unwrap();
    assert_eq!(summary.cycles, cfg.max_cycles.unwrap());
    let _ = server;
    summary
}

/// The trainer's placement arrives at the server exactly, and the idle agent's localisation
/// from its sees lands within a bound of it.
fn check_localises(timing: Timing, version: f64, seed: u64) {
    let server = start_server(timing);
    let cfg = agent_config(&server, version, 12, seed);
    let summary = play(&server, &cfg, &mut IdlePolicy);
    let placement = place(ScenarioKind::FindBall, seed, OwnTeam::Striker);
    let want = placement.own[0];
    let truth = server.truth();
    let me = truth
        .players
        .iter()
        .find(|p| p.side == sim::Side::Left && p.unum == summary.unum)
        .unwrap();
    assert!(
        (me.pos_m.x - want.pos_server.x).abs() < 1e-9,
        "{me:?} vs {want:?}"
    );
    assert!(
        (me.pos_m.y - want.pos_server.y).abs() < 1e-9,
        "{me:?} vs {want:?}"
    );
    assert!((truth.ball_m.x - placement.ball_server.x).abs() < 1e-9);
    assert!((truth.ball_m.y - placement.ball_server.y).abs() < 1e-9);
    assert_eq!(truth.play_mode, "play_on");
    let (x, y, body) = summary.pose.expect("the agent localised");
    let err_m = ((x - want.pos_server.x).powi(2) + (y - want.pos_server.y).powi(2)).sqrt();
    assert!(err_m < 1.0, "localised at ({x}, {y}), placed at {want:?}");
    let body_err = touchline_agent::geometry::norm_deg(body - want.body_server_deg).abs();
    assert!(body_err < 3.0, "body {body} vs {}", want.body_server_deg);
    assert_eq!(summary.synch, timing == Timing::Synch);
    assert!(summary.sees >= 4, "{summary:?}");
    assert_eq!(summary.skipped, 0);
    assert_eq!(summary.server_errors, 0);
    server.shutdown().unwrap();
}

#[test]
fn synch_v19_trainer_placement_and_localisation() {
    check_localises(Timing::Synch, 19.0, 11);
}

#[test]
fn synch_v15_trainer_placement_and_localisation() {
    check_localises(Timing::Synch, 15.0, 12);
}

#[test]
fn real_time_v19_trainer_placement_and_localisation() {
    check_localises(FAST_REAL_TIME, 19.0, 13);
}

#[test]
fn real_time_v15_trainer_placement_and_localisation() {
    check_localises(FAST_REAL_TIME, 15.0, 14);
}

/// Follows the true distance between the agent and the ball, cycle by cycle.
struct BallTracker<'a> {
    server: &'a ServerHandle,
    unum: u8,
    min_dist_m: f64,
}

impl touchline_net::ClientObserver for BallTracker<'_> {
    fn connected(&mut self, _side: touchline_agent::geometry::Side, unum: u8) {
        self.unum = unum;
    }
    fn cycle(&mut self, _cycle: &touchline_net::ClientCycle<'_>) {
        let truth = self.server.truth();
        if let Some(me) = truth.players.iter().find(|p| p.unum == self.unum) {
            self.min_dist_m = self.min_dist_m.min(me.pos_m.dist(truth.ball_m));
        }
    }
}

/// The demonstrator, placed by the trainer, closes in on the ball: the true distance falls
/// below `reach_m` at some cycle.
fn check_chases_ball(timing: Timing, version: f64, cycles: u32, reach_m: f64) {
    let seed = 5;
    let server = start_server(timing);
    let cfg = agent_config(&server, version, cycles, seed);
    let mut policy = Demonstrator::new(DemonstratorConfig {
        error_rate: 0.0,
        ..DemonstratorConfig::default()
    });
    let mut tracker = BallTracker {
        server: &server,
        unum: 0,
        min_dist_m: f64::INFINITY,
    };
    let summary = run_agent(&cfg, &mut policy, &mut tracker).unwrap();
    assert_eq!(summary.cycles, cycles);
    let placement = place(ScenarioKind::FindBall, seed, OwnTeam::Striker);
    let start = placement.own[0].pos_server;
    let d0 = ((start.x - placement.ball_server.x).powi(2)
        + (start.y - placement.ball_server.y).powi(2))
    .sqrt();
    assert!(
        tracker.min_dist_m < reach_m,
        "ball distance {d0:.1} m at the start, at best {:.1} m",
        tracker.min_dist_m
    );
    assert!(summary.commands > cycles / 2, "{summary:?}");
    server.shutdown().unwrap();
}

#[test]
fn synch_v19_demonstrator_moves_towards_the_ball() {
    check_chases_ball(Timing::Synch, 19.0, 100, 1.5);
}

#[test]
fn synch_v15_demonstrator_moves_towards_the_ball() {
    check_chases_ball(Timing::Synch, 15.0, 100, 1.5);
}

#[test]
fn real_time_v19_demonstrator_moves_towards_the_ball() {
    check_chases_ball(FAST_REAL_TIME, 19.0, 50, 20.0);
}

/// The server's replies to a hand-driven client, on the manual clock (no sleeps): the
/// message sequence after init, malformed datagrams answered as the real server does and
/// changing nothing, and the trainer's replies of the reference capture.
#[test]
fn malformed_datagrams_get_the_real_replies_and_change_nothing() {
    let server = start_server(Timing::Manual);
    let mut p = RawClient::new(server.player_addr());
    p.send("(init Probe (version 19))");
    let init = p.recv_n(22);
    assert_eq!(init[0], "(init l 1 before_kick_off)");
    assert!(init[1].starts_with("(server_param (audio_cut_dist 50)"));
    assert!(init[1].contains("(synch_mode 0)"));
    assert!(init[2].starts_with("(player_param "));
    for (k, m) in init[3..21].iter().enumerate() {
        assert!(m.starts_with(&format!("(player_type (id {k})")), "{m}");
    }
    assert_eq!(init[21], "(ok synch_see)");
    assert_ne!(
        p.peer(),
        server.player_addr(),
        "answers come from a dedicated port"
    );

    p.send("(jump 3)");
    assert_eq!(p.recv(), "(error unknown_command)");
    p.send("(dash abc)");
    assert_eq!(p.recv(), "(error illegal_command_form)");
    // One bad command spoils the datagram: the dash before it is not applied either.
    p.send("(dash 100)(turn)");
    assert_eq!(p.recv(), "(error illegal_command_form)");
    server.tick();
    let body = p.recv_until("(sense_body");
    assert!(body.contains("(dash 0)"), "{body}");
    // `(sense_body)` answers at once: the turn was processed before the next tick.
    p.send("(turn 30)(sense_body)");
    let body = p.recv_until("(sense_body");
    assert!(body.contains("(turn 1)"), "{body}");
    server.tick();
    let body = p.recv_until("(sense_body");
    // The step committed the turn: the speed direction is minus the body direction, which is
    // 30 deg give or take the server's 10 % turn noise (the capture shows `(speed 0 -29)`).
    assert!(
        body.contains("(turn 1)") && body.contains("(speed 0 -"),
        "{body}"
    );

    let mut t = RawClient::new(server.trainer_addr());
    t.send("(init (version 19))");
    let init = t.recv_n(21);
    assert_eq!(init[0], "(init ok)");
    let replies = [
        ("(team_names)", "(ok team_names (team l Probe))"),
        ("(change_mode play_on)", "(ok change_mode)"),
        ("(move (ball) -36.93 22.24)", "(ok move)"),
        ("(move (player Probe 1) 26.64 -15.68 -1.6 0 0)", "(ok move)"),
        (
            "(move (ball) -36.93 22.24 0.5 -0.3)",
            "(error illegal_command_form)",
        ),
        ("(move (ball) -36.93 22.24 0 0 0)", "(ok move)"),
        ("(recover)", "(ok recover)"),
        ("(check_ball)", "(ok check_ball 0 in_field)"),
        (
            "(look)",
            "(ok look 0 ((g r) 52.5 0) ((g l) -52.5 0) ((b) -36.93 22.24 0 0) ((p \"Probe\" 1) 26.64 -15.68 0 0 -2 0))",
        ),
        ("(eye off)", "(ok eye off)"),
        ("(change_mode no_such_mode)", "(error illegal_mode)"),
        ("(move (player NoTeam 1) 0 0)", "(ok move)"),
        ("(fly)", "(error unknown_command)"),
        ("(ear on)", "(ok ear on)"),
    ];
    for (cmd, want) in replies {
        t.send(cmd);
        assert_eq!(t.recv(), want, "reply to {cmd}");
    }
    t.send("(change_mode free_kick_l)");
    assert_eq!(t.recv(), "(hear referee 0 free_kick_l)");
    assert_eq!(t.recv(), "(ok change_mode)");
    assert_eq!(p.recv_until("(hear"), "(hear 0 referee play_on)");
    assert_eq!(p.recv_until("(hear"), "(hear 0 referee free_kick_l)");
    // Each change is heard once, as the real server sends it (trainer_transcript_v19.txt):
    // a step after the change does not announce it again, back to play_on is play_on alone,
    // and `(start)` outside before_kick_off says nothing.
    server.tick();
    t.send("(change_mode play_on)");
    let heard = t.recv();
    assert!(
        heard.starts_with("(hear referee ") && heard.ends_with(" play_on)"),
        "{heard}"
    );
    assert_eq!(t.recv(), "(ok change_mode)");
    t.send("(start)");
    assert_eq!(t.recv(), "(ok start)");
    // The real server ends these two replies with a newline (the blank lines of the capture).
    t.send("(team_names)");
    assert_eq!(t.recv_raw(), "(ok team_names (team l Probe))\n");
    t.send("(recover)");
    assert_eq!(t.recv_raw(), "(ok recover)\n");
    t.send("(eye off)");
    assert_eq!(t.recv_raw(), "(ok eye off)");
    // The ball and the player stayed where the good commands put them.
    let truth = server.truth();
    assert_eq!(truth.ball_m, sim::Vec2::new(-36.93, 22.24));
    assert_eq!(truth.players[0].pos_m, sim::Vec2::new(26.64, -15.68));
    let stats = server.shutdown().unwrap();
    assert_eq!(stats.errors_sent, 6);
    assert_eq!(stats.steps, 3);
}

/// The synch-mode sequence of the reference capture: sense_body, see (v19, even cycles),
/// think, and nothing advances until `(done)`.
#[test]
fn synch_mode_waits_for_done() {
    let server = start_server(Timing::Synch);
    let mut p = RawClient::new(server.player_addr());
    p.send("(init Probe (version 19))");
    let _ = p.recv_n(22);
    let mut heads = Vec::new();
    for _ in 0..3 {
        let m = p.recv();
        heads.push(m.split_whitespace().next().unwrap_or("").to_string());
        if m == "(think)" {
            break;
        }
    }
    // The first step is the server's first cycle: its see is due (v19 normal view, even
    // step count) or not; either way sense_body comes first and think last.
    assert_eq!(heads.first().map(String::as_str), Some("(sense_body"));
    assert_eq!(heads.last().map(String::as_str), Some("(think)"));
    let steps = server.truth().steps;
    p.send("(turn 30)(done)");
    let next = p.recv_until("(think)");
    assert_eq!(next, "(think)");
    assert_eq!(server.truth().steps, steps + 1);
    server.shutdown().unwrap();
}

/// Unknown and malformed server messages are skipped (and logged once); the agent keeps
/// answering `(think)` and follows the dedicated port.
#[test]
fn bad_server_input_is_skipped_and_the_agent_keeps_playing() {
    let fake = fake::FakeServer::start(fake::Script::Garbage { cycles: 8 });
    let mut cfg = AgentConfig::new(fake.addr(), TeamName::new("Touchline").unwrap());
    cfg.max_cycles = Some(8);
    cfg.silence_timeout = Duration::from_secs(3);
    let summary = run_agent(&cfg, &mut IdlePolicy, &mut NoClientObserver).unwrap();
    assert_eq!(summary.cycles, 8);
    assert!(summary.synch);
    assert_eq!(summary.skipped, 2 * 8);
    let report = fake.finish();
    assert_eq!(report.dones, 8, "{report:?}");
    assert!(report.all_on_dedicated_port);
}

/// A server that stops talking ends the agent with a clear error after the timeout.
#[test]
fn dead_server_ends_the_agent_with_a_clear_error() {
    let fake = fake::FakeServer::start(fake::Script::GoSilent);
    let mut cfg = AgentConfig::new(fake.addr(), TeamName::new("Touchline").unwrap());
    cfg.silence_timeout = Duration::from_millis(300);
    let err = run_agent(&cfg, &mut IdlePolicy, &mut NoClientObserver).unwrap_err();
    assert!(matches!(err, ClientError::Silent { .. }), "{err}");
    let text = err.to_string();
    assert!(
        text.contains("no message from") && text.contains("0.3 s"),
        "{text}"
    );
    let _ = fake.finish();

    // Nobody listening at all: the init is never answered.
    let nobody = UdpSocket::bind("127.0.0.1:0").unwrap();
    let addr = nobody.local_addr().unwrap();
    let mut cfg = AgentConfig::new(addr, TeamName::new("Touchline").unwrap());
    cfg.silence_timeout = Duration::from_millis(200);
    let err = run_agent(&cfg, &mut IdlePolicy, &mut NoClientObserver).unwrap_err();
    assert!(
        err.to_string()
            .contains("no answer to `(init Touchline (version 19))`"),
        "{err}"
    );
}

/// The v15 see pattern in synch mode, as captured (reference §4.2): sees in two of every
/// three cycles, one of them after `(think)`; v19 sees every second cycle before `(think)`.
#[test]
fn synch_see_schedules_follow_the_capture() {
    let server = start_server(Timing::Synch);
    let mut v15 = RawClient::new(server.player_addr());
    v15.send("(init Probe (version 15))");
    let init = v15.recv_n(21);
    assert_eq!(init[0], "(init l 1 before_kick_off)");
    assert!(init[20].starts_with("(player_type (id 17)"), "{}", init[20]);
    let mut v19 = RawClient::new(server.player_addr());
    v19.send("(init Probe (version 19))");
    assert_eq!(v19.recv_n(22)[0], "(init l 2 before_kick_off)");
    // Both clients answer every think; their message heads are logged in arrival order.
    let mut logs: [Vec<String>; 2] = [Vec::new(), Vec::new()];
    for _ in 0..12 {
        for (k, client) in [&mut v15, &mut v19].into_iter().enumerate() {
            loop {
                let m = client.recv();
                logs[k].push(m.split_whitespace().next().unwrap_or("").to_string());
                if m == "(think)" {
                    client.send("(done)");
                    break;
                }
            }
        }
    }
    server.shutdown().unwrap();
    // Per cycle (from one sense_body to the next): sees before and after think.
    let cycles = |log: &[String]| -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        let mut cur: Option<(u32, u32, bool)> = None;
        for h in log {
            match h.as_str() {
                "(sense_body" => {
                    if let Some((b, a, _)) = cur {
                        out.push((b, a));
                    }
                    cur = Some((0, 0, false));
                }
                "(see" => {
                    if let Some(c) = cur.as_mut() {
                        if c.2 {
                            c.1 += 1;
                        } else {
                            c.0 += 1;
                        }
                    }
                }
                "(think)" => {
                    if let Some(c) = cur.as_mut() {
                        c.2 = true;
                    }
                }
                _ => {}
            }
        }
        out
    };
    // The first cycles overlap the second client's init; the last one may miss its late see.
    let v15_cycles = cycles(&logs[0]);
    let v15_cycles = &v15_cycles[2..v15_cycles.len() - 1];
    assert!(v15_cycles.len() >= 6, "{v15_cycles:?}");
    for w in v15_cycles.windows(3) {
        let before: u32 = w.iter().map(|c| c.0).sum();
        let after: u32 = w.iter().map(|c| c.1).sum();
        assert_eq!((before, after), (1, 1), "v15 cycles {v15_cycles:?}");
    }
    let v19_cycles = cycles(&logs[1]);
    let v19_cycles = &v19_cycles[2..v19_cycles.len() - 1];
    for w in v19_cycles.windows(2) {
        assert_eq!(w[0].0 + w[1].0, 1, "v19 cycles {v19_cycles:?}");
        assert_eq!(w[0].1 + w[1].1, 0, "v19 cycles {v19_cycles:?}");
    }
}

/// rcssserver's auto mode (`server::auto_mode`, `Stadium::checkAutoMode`): with one player
/// connected the kick-off comes after `connect_wait` cycles, each half after `kick_off_wait`,
/// and the server stops by itself `game_over_wait` cycles after `time_over`, leaving its
/// `.rcg` under rcssserver's dated name with the teams and the score.
#[test]
fn check_auto_mode_kicks_off_plays_both_halves_and_stops_the_server() {
    let logs = tempfile::tempdir().unwrap();
    let mut config = synch_config(&[
        ("auto_mode", "1"),
        ("half_time", "3"),
        ("connect_wait", "20"),
        ("kick_off_wait", "10"),
        ("game_over_wait", "5"),
        ("extra_half_time", "1"),
        ("penalty_shoot_outs", "0"),
    ]);
    for (name, value) in [
        ("half_time", 3.0),
        ("extra_half_time", 1.0),
        ("penalty_shoot_outs", 0.0),
    ] {
        config.world.params.set_by_name(name, value).unwrap();
    }
    config.game_log = Some(touchline_net::GameLogConfig {
        dir: logs.path().to_path_buf(),
        fixed_name: None,
        text_log: true,
    });
    let server = spawn_server(config);
    let mut c = RawClient::new(server.player_addr());
    c.send("(init Auto (version 19))");
    // Answer every (think) with (done) and keep the referee's messages, until the server
    // stops talking.
    let mut heard = Vec::new();
    let mut thinks = 0;
    while let Some(m) = c.try_recv() {
        if m == "(think)" {
            thinks += 1;
            c.send("(done)");
        } else if let Some(rest) = m.strip_prefix("(hear ") {
            if rest.contains(" referee ") {
                heard.push(rest.trim_end_matches(')').to_string());
            }
        }
        if thinks > 400 {
            panic!("the server never stopped: {heard:?}");
        }
    }
    let stats = server.wait().unwrap();
    let modes: Vec<&str> = heard
        .iter()
        .filter_map(|h| h.split(" referee ").nth(1))
        .collect();
    assert_eq!(
        modes,
        [
            "kick_off_l",
            "half_time",
            "before_kick_off",
            "kick_off_r",
            // A drawn game goes into rcssserver's two extra halves (extra_half_time 1 s).
            "time_extended",
            "before_kick_off",
            "kick_off_l",
            "time_extended",
            "before_kick_off",
            "kick_off_r",
            "time_over",
            "time_up"
        ],
        "{heard:?}"
    );
    let times: Vec<&str> = heard.iter().filter_map(|h| h.split(' ').next()).collect();
    assert_eq!(
        times,
        ["0", "30", "30", "30", "60", "60", "60", "70", "70", "70", "80", "80"],
        "{heard:?}"
    );
    // 80 cycles of play and the waits in steps: about 20 to connect, 10 to kick off each
    // later half, 5 after time_over (133 measured).
    assert!((130..140).contains(&stats.steps), "{} steps", stats.steps);
    // The game log: renamed at the end as rcssserver names it, read back line by line.
    let mut files: Vec<String> = std::fs::read_dir(logs.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(files.len(), 2, "{files:?}");
    assert!(
        files[0].ends_with("-Auto_0-vs-null_0.rcg") && files[0].len() == 35,
        "{files:?}"
    );
    // The text log beside it, renamed with it: every command and the referee's calls.
    assert_eq!(files[1], files[0].replace(".rcg", ".rcl"));
    let rcl = std::fs::read_to_string(logs.path().join(&files[1])).unwrap();
    let dones = rcl
        .lines()
        .filter(|l| l.ends_with("\tRecv Auto_1: (done)"))
        .count();
    assert!(dones >= 80, "{dones} dones in the text log");
    // Time stands at 0 before the kick-off while the stoppage count runs, as in rcssserver's.
    assert!(
        rcl.lines()
            .any(|l| l.starts_with("0,") && l.ends_with("\t(referee kick_off_l)")),
        "{rcl:.300}"
    );
    assert!(rcl.contains("\t(referee time_extended)"));
    let text = std::fs::read_to_string(logs.path().join(&files[0])).unwrap();
    let lines = touchline_protocol::parse_rcg(&text).unwrap();
    use touchline_protocol::RcgLine;
    let logged_modes: Vec<&str> = lines
        .iter()
        .filter_map(|l| match l {
            RcgLine::PlayMode { mode, .. } => Some(mode.as_str()),
            _ => None,
        })
        .collect();
    assert_eq!(
        logged_modes,
        [
            "kick_off_l",
            "kick_off_r",
            "kick_off_l",
            "kick_off_r",
            "time_over"
        ],
        "an untaken kick-off lasts its half; nothing is logged in before_kick_off"
    );
    let shows: Vec<&touchline_protocol::RcgShow> = lines
        .iter()
        .filter_map(|l| match l {
            RcgLine::Show(s) => Some(s),
            _ => None,
        })
        .collect();
    assert_eq!(shows.first().map(|s| s.time), Some(0));
    assert_eq!(shows.last().map(|s| s.time), Some(80));
    let me = shows[10].players[0];
    assert_eq!(
        (
            me.unum,
            me.state & touchline_protocol::STATE_STAND,
            me.view_width_deg
        ),
        (1, 1, 120.0)
    );
    assert!(
        matches!(lines.last(), Some(RcgLine::Team { left, right, .. }) if left == "Auto" && right == "null")
    );
}

/// A synch-mode server (seed 7, referee on, no pause before the kick-off) started with
/// rcssserver's `server::NAME=VALUE` options `options`, as `sim serve` takes them.
fn synch_config(options: &[(&str, &str)]) -> ServerConfig {
    ServerConfig {
        timing: Timing::Synch,
        before_kick_off_pause: Duration::ZERO,
        world: sim::WorldConfig {
            seed: 7,
            referee: sim::RefereeMode::On,
            ..sim::WorldConfig::default()
        },
        params: touchline_net::ParamOverrides::server_options(options),
        ..ServerConfig::default()
    }
}

fn spawn_server(config: ServerConfig) -> ServerHandle {
    let player = UdpSocket::bind("127.0.0.1:0").unwrap();
    let trainer = UdpSocket::bind("127.0.0.1:0").unwrap();
    Server::from_sockets(player, trainer, config)
        .spawn()
        .unwrap()
}

/// A synch-mode server whose `server::fullstate_l` is `fullstate_l`.
fn full_state_server(fullstate_l: bool) -> ServerHandle {
    spawn_server(synch_config(&[(
        "fullstate_l",
        if fullstate_l { "1" } else { "0" },
    )]))
}

fn zone_team_config(server: &ServerHandle) -> TeamConfig {
    TeamConfig {
        server: server.player_addr(),
        team: TeamName::new(OPPONENT_TEAM).unwrap(),
        version: ProtocolVersion::V19,
        side: Some(Side::Left),
        players: TeamPlayer::from_placement(
            &place(ScenarioKind::Match, 1, OwnTeam::Striker).opponents,
        ),
        silence_timeout: Duration::from_secs(3),
        perception: TeamPerception::FullState,
    }
}

/// The zone team connects as four player clients and plays from the server's full state
/// against a trainer-placed striker: it decides every cycle, moves every player, and its
/// goalie stays in its zone (the goal area side of x = -36 on the left).
#[test]
fn the_zone_team_plays_as_clients_from_the_full_state() {
    let server = full_state_server(true);
    let team = TeamClient::connect(&zone_team_config(&server)).unwrap();
    assert_eq!(team.side(), Side::Left);
    let stop = AtomicBool::new(false);
    let (agent, summary) = std::thread::scope(|scope| {
        let zone = scope.spawn(|| {
            team.play(
                Box::new(ZoneTeam::new(
                    Side::Left,
                    four_zone_formation(),
                    ZoneConfig::default(),
                )),
                &stop,
            )
        });
        while !team.is_ready() {
            assert!(!zone.is_finished(), "the team ended before any full state");
            std::thread::sleep(Duration::from_millis(2));
        }
        let mut cfg = agent_config(&server, 19.0, 400, 3);
        if let Some(plan) = cfg.episodes.as_mut() {
            plan.scenario = ScenarioKind::Match;
        }
        let mut demo = Demonstrator::new(DemonstratorConfig::default());
        let agent = run_agent(&cfg, &mut demo, &mut NoClientObserver).unwrap();
        stop.store(true, Ordering::Relaxed);
        (agent, zone.join().unwrap().unwrap())
    });
    assert_eq!(agent.side, Side::Right);
    assert_eq!(summary.unums, [1, 2, 3, 4]);
    // One decision per cycle the striker played (the team also decides before the kick-off).
    assert!(
        (390..=420).contains(&summary.cycles),
        "{} decisions in {} striker cycles",
        summary.cycles,
        agent.cycles
    );
    assert!(summary.full_states >= 4 * 390, "{summary:?}");
    assert!(summary.commands >= summary.cycles, "{summary:?}");
    let truth = server.truth();
    let zone: Vec<_> = truth
        .players
        .iter()
        .filter(|p| p.side == sim::Side::Left)
        .collect();
    assert_eq!(zone.len(), 4);
    let goalie = zone.iter().find(|p| p.unum == 1).unwrap();
    assert!(
        goalie.pos_m.x <= -36.0,
        "goalie left its zone: {:?}",
        goalie.pos_m
    );
    // Every field player moved off the spot the trainer put it on.
    let placed = place(ScenarioKind::Match, 3, OwnTeam::Striker).opponents;
    for p in zone.iter().filter(|p| p.unum != 1) {
        let spot = placed.iter().find(|q| q.unum == p.unum).unwrap().pos_server;
        let (sx, sy) = (-spot.x, -spot.y);
        let moved = (p.pos_m.x - sx).hypot(p.pos_m.y - sy);
        assert!(moved > 1.0, "player {} stayed at {:?}", p.unum, p.pos_m);
    }
}

/// A team on a server that sends no full state for its side stops with an error that says
/// which option to start the server with.
#[test]
fn a_team_without_full_state_is_told_the_option_it_needs() {
    let server = full_state_server(false);
    let team = TeamClient::connect(&zone_team_config(&server)).unwrap();
    let stop = AtomicBool::new(false);
    let err = team
        .play(
            Box::new(ZoneTeam::new(
                Side::Left,
                four_zone_formation(),
                ZoneConfig::default(),
            )),
            &stop,
        )
        .unwrap_err()
        .to_string();
    assert!(err.contains("server::fullstate_l=1"), "{err}");
    assert!(!team.is_ready());
}

/// A monitor (`dispinit version 5`, as rcssmonitor and soccerwindow2 send it) gets the
/// parameters, the play mode, the score and rcssserver's monitor `show` every cycle, which
/// reads as an `.rcg` show once its `(pm N) (tm ...)` are taken out; `(dispstart)` kicks off,
/// `(dispbye)` stops the shows; the binary versions are refused, and so is a ninth monitor.
#[test]
fn a_monitor_watches_the_game_and_kicks_it_off() {
    let server = start_server(Timing::Manual);
    let mut mon = RawClient::new(server.player_addr());
    mon.send("(dispinit version 5)");
    let init = mon.recv_n(23);
    assert!(init[0].starts_with("(server_param "), "{}", init[0]);
    assert!(init[1].starts_with("(player_param "));
    for (k, m) in init[2..20].iter().enumerate() {
        assert!(m.starts_with(&format!("(player_type (id {k})")), "{m}");
    }
    assert_eq!(init[20], "(playmode 0 before_kick_off)");
    assert_eq!(init[21], "(team 0 null null 0 0)");
    assert!(
        init[22].starts_with("(show 0 (pm 1) (tm null null 0 0) ((b) 0 0 0 0) ((l 1) "),
        "{}",
        init[22]
    );
    assert_ne!(mon.peer(), server.player_addr(), "a dedicated port");
    let mut player = RawClient::new(server.player_addr());
    player.send("(init Alpha (version 19))");
    player.recv_until("(ok synch_see)");
    mon.send("(dispstart)");
    // Steps until the monitor shows the kick-off (the start and the ticks race through the
    // server's one channel).
    let mut kicked_off = None;
    for _ in 0..20 {
        server.tick();
        let show = mon.recv_until("(show ");
        if show.contains("(pm 4) (tm Alpha null 0 0)") {
            kicked_off = Some(show);
            break;
        }
    }
    let show = kicked_off.expect("the monitor saw kick_off_l");
    let as_rcg = show.replacen(" (pm 4) (tm Alpha null 0 0)", "", 1);
    let Ok(touchline_protocol::RcgLine::Show(s)) = touchline_protocol::parse_rcg_line(&as_rcg)
    else {
        panic!("not an rcg show: {as_rcg}");
    };
    // The connected player (state 0x1) where the server has it; the others absent (state 0).
    let truth = server.truth();
    let me = &s.players[0];
    let want = truth.players[0].pos_m;
    assert_eq!(me.state, 1, "{as_rcg}");
    assert!(
        (me.x_m - want.x).abs() < 1e-3 && (me.y_m - want.y).abs() < 1e-3,
        "{as_rcg} vs {want:?}"
    );
    assert!(s.players[1..].iter().all(|p| p.state == 0), "{as_rcg}");
    mon.send("(dispbye)");
    // After the bye at most the shows already under way arrive, then none.
    let mut after = 0;
    for _ in 0..5 {
        server.tick();
    }
    while mon.try_recv().is_some() {
        after += 1;
    }
    // (The loop ends on a receive timeout: nothing more came.)
    assert!(after <= 5, "{after} shows after the bye");
    let mut old = RawClient::new(server.player_addr());
    old.send("(dispinit version 2)");
    assert_eq!(old.recv(), "(error illegal_client_version)");
    // Eight monitor ports at most (the departed one's is reused): the ninth is refused.
    let mut more: Vec<RawClient> = (0..8)
        .map(|_| RawClient::new(server.player_addr()))
        .collect();
    for m in &mut more {
        m.send("(dispinit version 4)");
        assert!(m.recv().starts_with("(server_param "));
    }
    let mut ninth = RawClient::new(server.player_addr());
    ninth.send("(dispinit version 4)");
    assert_eq!(ninth.recv(), "(error no_more_monitor)");
    server.shutdown().unwrap();
}

/// Who got what in a transcript: (client, text).
type Said = (String, String);

/// `(hear 35 ...`, `(ok look 49 ...`, `(see_global 0 ...` with the time replaced: the
/// capture ran in real time, the replay on a manual clock.
fn without_time(text: &str) -> String {
    for head in ["(hear ", "(ok look ", "(see_global "] {
        if let Some(rest) = text.strip_prefix(head) {
            if let Some((t, tail)) = rest.split_once(' ') {
                if t.parse::<u32>().is_ok() {
                    return format!("{head}T {tail}");
                }
            }
        }
    }
    text.to_string()
}

/// Messages a client gets every cycle or after an init, which the transcript leaves out.
fn periodic(text: &str) -> bool {
    [
        "(sense_body",
        "(see ",
        "(see_global",
        "(server_param",
        "(player_param",
        "(player_type",
        "(think)",
        "(ok start)",
        "(ok change_mode)",
        "(init ok)",
    ]
    .iter()
    .any(|p| text.starts_with(p))
}

/// The online coach transcript of rcssserver 19 (`tests/data/olcoach_transcript_v19.txt`:
/// init and its errors, team_names, check_ball, look, eye, free-form say and who hears it,
/// clang versions, every substitution refusal, the kick-off's type assignment with a
/// coach's choices kept, the limits after kick-off) replayed against this server: every
/// client gets the same replies, and the coach the same 18 player types for seed 42.
#[test]
fn check_online_coach_replays_the_real_servers_transcript() {
    let transcript = include_str!("data/olcoach_transcript_v19.txt");
    let player = UdpSocket::bind("127.0.0.1:0").unwrap();
    let trainer = UdpSocket::bind("127.0.0.1:0").unwrap();
    let olcoach = UdpSocket::bind("127.0.0.1:0").unwrap();
    let config = ServerConfig {
        timing: Timing::Manual,
        world: sim::WorldConfig {
            seed: 7,
            referee: sim::RefereeMode::On,
            ..sim::WorldConfig::default()
        },
        hetero: sim::hetero::HeteroParams {
            random_seed: 42,
            ..sim::hetero::HeteroParams::default()
        },
        ..ServerConfig::default()
    };
    let server = Server::from_sockets(player, trainer, config)
        .with_online_coach(olcoach)
        .spawn()
        .unwrap();
    let coach_addr = server.online_coach_addr().unwrap();
    let mut clients: std::collections::BTreeMap<String, RawClient> = Default::default();
    // The players connect as in the capture: A1 the goalie, A2, the other nine, then B1.
    for u in 1..=11 {
        let c = RawClient::new(server.player_addr());
        c.send(if u == 1 {
            "(init TeamA (version 19) (goalie))"
        } else {
            "(init TeamA (version 19))"
        });
        clients.insert(format!("A{u}"), c);
        std::thread::sleep(Duration::from_millis(5));
    }
    let b1 = RawClient::new(server.player_addr());
    b1.send("(init TeamB (version 19))");
    clients.insert("B1".to_string(), b1);
    clients.insert("X".to_string(), RawClient::new(coach_addr));
    clients.insert("coach".to_string(), RawClient::new(coach_addr));
    clients.insert("trainer".to_string(), RawClient::new(server.trainer_addr()));
    // Blocks: one command sent, then what each client got (`<`) and saw among the
    // periodic messages (`=`).
    let mut blocks: Vec<(String, String, Vec<Said>, Vec<Said>)> = Vec::new();
    for line in transcript.lines() {
        let Some((kind, rest)) = line.split_once(' ') else {
            continue;
        };
        let Some((who, text)) = rest.split_once(' ') else {
            continue;
        };
        let text = text.replace("\\n", "\n");
        match kind {
            ">" => blocks.push((who.to_string(), text, Vec::new(), Vec::new())),
            "<" => blocks.last_mut().unwrap().2.push((who.to_string(), text)),
            "=" => blocks.last_mut().unwrap().3.push((who.to_string(), text)),
            _ => {}
        }
    }
    assert!(blocks.len() > 40, "{} commands", blocks.len());
    let watched = ["A2", "B1", "X", "coach"];
    // The players' inits were sent above, all before any other command.
    let (inits, blocks): (Vec<_>, Vec<_>) = blocks
        .into_iter()
        .partition(|(who, text, ..)| who != "X" && who != "coach" && text.starts_with("(init T"));
    for (who, _, got_back, _) in &inits {
        let got: Vec<String> = clients
            .get_mut(who.as_str())
            .unwrap()
            .drain(Duration::from_millis(100))
            .into_iter()
            .filter(|m| !periodic(m))
            .collect();
        let want: Vec<String> = got_back.iter().map(|(_, t)| t.clone()).collect();
        assert_eq!(got, want, "{who}'s init");
    }
    for (i, (who, text, got_back, seen)) in blocks.iter().enumerate() {
        clients[who.as_str()].send(text);
        // One cycle after each command, as the capture's pauses gave (free-form text is
        // heard at the next step).
        std::thread::sleep(Duration::from_millis(20));
        server.tick();
        let mut received: std::collections::BTreeMap<&str, Vec<String>> = Default::default();
        for (k, name) in watched.iter().enumerate() {
            let wait = if k == 0 { 40 } else { 5 };
            let msgs = clients
                .get_mut(*name)
                .unwrap()
                .drain(Duration::from_millis(wait));
            received.insert(name, msgs);
        }
        for name in watched {
            let mut want: Vec<String> = got_back
                .iter()
                .filter(|(w, _)| w == name)
                .map(|(_, t)| without_time(t))
                .collect();
            if text.starts_with("(compression") && name == "coach" {
                // Not offered here: the reply of an rcssserver built without zlib (the real
                // one answers `(ok compression N)` and compresses both ways from then on).
                want = vec!["(warning compression_unsupported)".to_string()];
            }
            let got: Vec<String> = received[name]
                .iter()
                .filter(|m| !periodic(m))
                .map(|m| without_time(m))
                .collect();
            assert_eq!(got, want, "block {i} `{who} {text}`: replies to {name}");
            for (w, t) in seen.iter().filter(|(w, _)| w == name) {
                assert!(
                    received[name]
                        .iter()
                        .any(|m| without_time(m) == without_time(t)),
                    "block {i} `{who} {text}`: {w} never got {t}"
                );
            }
        }
    }
    server.shutdown().unwrap();
}
