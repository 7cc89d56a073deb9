//! The zone team plays from its players' own `sense_body` and `see` on a server that sends no
//! full state (as a competition's does, issue 36 item 3): against the demonstrator striker in
//! a `match` it decides every cycle, its field players move, its goalie keeps to its goal, and
//! its estimates of the ball and of its own players stay close to the server's truth.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::Duration;
use touchline_agent::action::Command;
use touchline_agent::demonstrator::{Demonstrator, DemonstratorConfig};
use touchline_agent::geometry::{Side, Vec2, Vec2Ext};
use touchline_agent::scenario::{place, OwnTeam, ScenarioKind, OPPONENT_TEAM};
use touchline_agent::team::{FieldTruth, TeamKind, TeamPolicy};
use touchline_net::{
    run_agent_against, AgentConfig, ClientCycle, ClientObserver, EpisodePlan, Opponents, Server,
    ServerConfig, ServerHandle, TeamConfig, TeamPerception, TeamPlayer, Timing,
};
use touchline_protocol::{ProtocolVersion, TeamName};
use touchline_sim as sim;

/// The server's truth at one cycle: the ball and the right side's players.
#[derive(Debug, Clone)]
struct TruthAt {
    ball: Vec2,
    right: Vec<(u8, Vec2)>,
}

/// Reads the server's truth at every striker decision: in synch mode the server waits for
/// every `(done)`, so the truth then is the cycle both the striker and the team decide on.
struct TruthLog<'a> {
    server: &'a ServerHandle,
    by_time: HashMap<u32, TruthAt>,
    goalie_min_x_m: f64,
}

impl ClientObserver for TruthLog<'_> {
    fn cycle(&mut self, c: &ClientCycle<'_>) {
        let t = self.server.truth();
        let right: Vec<(u8, Vec2)> = t
            .players
            .iter()
            .filter(|p| p.side == sim::Side::Right)
            .map(|p| (p.unum, Vec2::new(p.pos_m.x, p.pos_m.y)))
            .collect();
        if let Some((_, g)) = right.iter().find(|(u, _)| *u == 1) {
            self.goalie_min_x_m = self.goalie_min_x_m.min(g.x);
        }
        self.by_time.insert(
            c.time,
            TruthAt {
                ball: Vec2::new(t.ball_m.x, t.ball_m.y),
                right,
            },
        );
    }
}

/// The zone team, writing down the field it decided on.
struct Estimates {
    inner: Box<dyn TeamPolicy>,
    log: Arc<Mutex<Vec<FieldTruth>>>,
}

impl TeamPolicy for Estimates {
    fn name(&self) -> String {
        self.inner.name()
    }
    fn side(&self) -> Side {
        self.inner.side()
    }
    fn decide(&mut self, truth: &FieldTruth) -> Vec<(u8, Command)> {
        self.log.lock().unwrap().push(truth.clone());
        self.inner.decide(truth)
    }
}

fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len().max(1) as f64
}

/// How close the team's estimates must stay to the truth, metres: on average (the ball, its
/// own players) and at its last decision (the ball).
struct Bounds {
    ball_mean_m: f64,
    own_mean_m: f64,
    last_ball_m: f64,
}

/// Plays `cycles` striker cycles of a `match` with seed `seed` against the zone team from its
/// sights on our server run with `timing`, and checks what the team did and saw.
fn check_zone_team_from_sights(timing: Timing, seed: u64, cycles: u32, bounds: Bounds) {
    let player = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let trainer = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    // No `fullstate_l`/`fullstate_r`: the server sends the team only what its eyes see.
    let config = ServerConfig {
        timing,
        before_kick_off_pause: Duration::ZERO,
        world: sim::WorldConfig {
            seed,
            referee: sim::RefereeMode::On,
            ..sim::WorldConfig::default()
        },
        ..ServerConfig::default()
    };
    let server = Server::from_sockets(player, trainer, config)
        .spawn()
        .unwrap();
    let mut cfg = AgentConfig::new(server.player_addr(), TeamName::new("Touchline").unwrap());
    cfg.silence_timeout = Duration::from_secs(5);
    cfg.max_cycles = Some(cycles);
    cfg.episodes = Some(EpisodePlan {
        trainer: server.trainer_addr(),
        scenario: ScenarioKind::Match,
        first_seed: seed,
        episode_cycles: None,
        episodes: Some(1),
    });
    let placed = place(ScenarioKind::Match, seed, OwnTeam::Striker).opponents;
    let team_config = TeamConfig {
        server: server.player_addr(),
        team: TeamName::new(OPPONENT_TEAM).unwrap(),
        version: ProtocolVersion::V19,
        side: None,
        players: TeamPlayer::from_placement(&placed),
        silence_timeout: Duration::from_secs(5),
        perception: TeamPerception::See,
    };
    let log = Arc::new(Mutex::new(Vec::new()));
    let make = |side: Side| {
        Box::new(Estimates {
            inner: TeamKind::Zone.policy(side),
            log: Arc::clone(&log),
        }) as Box<dyn TeamPolicy>
    };
    let mut truths = TruthLog {
        server: &server,
        by_time: HashMap::new(),
        goalie_min_x_m: f64::INFINITY,
    };
    let mut striker = Demonstrator::new(DemonstratorConfig::default());
    let (agent, team) = run_agent_against(
        &cfg,
        &mut striker,
        Some(Opponents {
            config: team_config,
            make: &make,
        }),
        &mut truths,
    )
    .unwrap();
    let TruthLog {
        by_time,
        goalie_min_x_m,
        ..
    } = truths;
    server.shutdown().unwrap();
    let team = team.unwrap();

    assert_eq!((agent.side, team.side), (Side::Left, Side::Right));
    assert_eq!(agent.cycles, cycles);
    // It decided (nearly) every cycle the striker played, never from a full state.
    assert_eq!(team.full_states, 0, "{team:?}");
    let slack = if timing == Timing::Synch {
        5
    } else {
        cycles / 10
    };
    assert!(
        team.cycles + slack >= cycles && team.cycles <= cycles + slack,
        "{} team decisions in {cycles} striker cycles",
        team.cycles
    );
    assert!(team.sees >= 4 * cycles / 3, "{team:?}");
    assert!(team.commands >= team.cycles, "{team:?}");

    // At the striker's last cycle (the server runs on by itself once everybody has left),
    // every field player had moved off the spot the trainer put it on (the right side's spots
    // are the placement's server frame), and the goalie was in its zone; it kept to its goal's
    // side of x = 35 throughout.
    let end = by_time
        .iter()
        .max_by_key(|(t, _)| **t)
        .map(|(_, t)| t.clone())
        .expect("the striker played");
    assert_eq!(end.right.len(), 4, "{:?}", end.right);
    for (unum, pos) in &end.right {
        let spot = placed.iter().find(|q| q.unum == *unum).unwrap().pos_server;
        if *unum == 1 {
            assert!(pos.x >= 36.0, "goalie left its zone: {pos:?}");
        } else {
            assert!(pos.norm_dist(spot) > 1.0, "player {unum} stayed at {pos:?}");
        }
    }
    assert!(
        goalie_min_x_m >= 35.0,
        "the goalie came out to x = {:.1}",
        goalie_min_x_m
    );

    // The estimates the team decided on, against the truth of the same cycle.
    let log = log.lock().unwrap();
    let mut ball_err_m = Vec::new();
    let mut own_err_m = Vec::new();
    for est in log.iter() {
        let Some(truth) = by_time.get(&est.time) else {
            continue;
        };
        ball_err_m.push(est.ball_pos.norm_dist(truth.ball));
        for p in est.players.iter().filter(|p| p.side == Side::Right) {
            if let Some((_, at)) = truth.right.iter().find(|(u, _)| *u == p.unum) {
                own_err_m.push(p.pos.norm_dist(*at));
            }
        }
    }
    assert!(
        ball_err_m.len() >= cycles as usize * 8 / 10,
        "{}",
        ball_err_m.len()
    );
    let (ball_mean_m, own_mean_m) = (mean(&ball_err_m), mean(&own_err_m));
    eprintln!(
        "team from sights ({timing:?}): {} decisions, ball error mean {ball_mean_m:.2} m (max {:.2}), own position error mean {own_mean_m:.2} m (max {:.2})",
        log.len(),
        ball_err_m.iter().copied().fold(0.0, f64::max),
        own_err_m.iter().copied().fold(0.0, f64::max),
    );
    assert!(
        ball_mean_m < bounds.ball_mean_m,
        "ball estimate off by {ball_mean_m:.2} m on average"
    );
    assert!(
        own_mean_m < bounds.own_mean_m,
        "own positions off by {own_mean_m:.2} m on average"
    );
    // The summary's ball is the last decision's, and that was close to the truth then.
    let last = log.last().expect("the team decided");
    assert_eq!(team.ball_pos_server, Some(last.ball_pos));
    let truth = by_time.get(&last.time).expect("the striker's cycle too");
    assert!(
        last.ball_pos.norm_dist(truth.ball) < bounds.last_ball_m,
        "the team's last ball {:?}, the server's {:?} at {}",
        last.ball_pos,
        truth.ball,
        last.time
    );
}

#[test]
fn synch_the_zone_team_plays_a_match_from_its_sights_without_full_state() {
    // Synch mode: the truth read at the striker's decision is the cycle the team decides on.
    let bounds = Bounds {
        ball_mean_m: 1.0,
        own_mean_m: 0.5,
        last_ball_m: 2.0,
    };
    check_zone_team_from_sights(Timing::Synch, 3601, 300, bounds);
}

#[test]
fn real_time_the_zone_team_plays_a_match_from_its_sights_without_full_state() {
    // Real time (50 ms cycles, as the other real-time tests): the truth is read whenever the
    // striker decides, which may be a step off the team's cycle, and a player's see may come
    // after the team decided.
    let bounds = Bounds {
        ball_mean_m: 2.0,
        own_mean_m: 1.0,
        last_ball_m: 5.0,
    };
    let timing = Timing::RealTime {
        step: Duration::from_millis(50),
    };
    check_zone_team_from_sights(timing, 3602, 100, bounds);
}
