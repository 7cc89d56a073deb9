//! The penalty shoot-out against rcssserver 19: an idle drawn game's calls and their cycles
//! as the real server made them (`data/referee/idle_shootout_v19.txt`), and a shoot-out with
//! kicks: goals, misses, the winner once the other side cannot catch up, the score.

use super::common::id;
use touchline_sim::{
    Command, PlayMode, RefereeEvent, RefereeMode, Role, ServerParams, Side, Vec2, World,
    WorldConfig,
};

/// `players` a side (the first the goalie), half_time 1 s, no extra halves, in play from
/// time 0.
fn drawn_game(seed: u64, players: u8) -> World {
    let mut params = ServerParams::v19();
    params.half_time_s = 1;
    params.nr_extra_halfs = 0;
    let mut w = World::new(WorldConfig {
        referee: RefereeMode::On,
        params,
        seed,
        ..WorldConfig::noiseless()
    });
    for (side, unum) in [Side::Left, Side::Right]
        .into_iter()
        .flat_map(|s| (1..=players).map(move |u| (s, u)))
    {
        let role = if unum == 1 {
            Role::Goalie
        } else {
            Role::FieldPlayer
        };
        w.add_player(id(side, unum), role).unwrap();
    }
    assert!(w.trainer_start());
    w
}

/// `penalty_setup_l` -> `penalty_setup_?`: which side is a matter of the coin.
fn sideless(call: &str) -> String {
    call.strip_suffix("_l")
        .or_else(|| call.strip_suffix("_r"))
        .map_or_else(|| call.to_string(), |c| format!("{c}_?"))
}

#[test]
fn an_idle_shootout_calls_what_rcssserver_calls_when_it_calls_it() {
    let real: Vec<(u32, String)> = include_str!("../data/referee/idle_shootout_v19.txt")
        .lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| {
            let rest = l.strip_prefix("(hear ")?.strip_suffix(')')?;
            let (t, call) = rest.split_once(" referee ")?;
            Some((t.parse().ok()?, sideless(call)))
        })
        // The kick-offs come from the auto mode's waits there; compared from half time on.
        .skip_while(|(_, c)| c != "half_time")
        .filter(|(_, c)| !c.starts_with("kick_off") && c != "before_kick_off")
        .collect();
    assert!(real.len() > 60, "{} calls", real.len());
    let mut w = drawn_game(3, 2);
    let mut ours = Vec::new();
    while w.play_mode() != PlayMode::TimeOver && w.time() < 3000 {
        w.step();
        for e in w.events() {
            let c = sideless(&e.message());
            if !c.starts_with("kick_off") && c != "before_kick_off" {
                ours.push((w.time(), c));
            }
        }
        if w.play_mode() == PlayMode::BeforeKickOff {
            assert!(w.trainer_start());
        }
    }
    assert_eq!(ours, real);
    // 21 kicks, all missed; after the sudden death's last the referee calls a draw.
    let s = w.penalty_score().unwrap();
    assert_eq!(s.left_missed + s.right_missed, 21);
    assert_eq!(s.left_scored + s.right_scored, 0);
}

#[test]
fn goals_decide_the_shootout_once_the_other_side_cannot_catch_up() {
    let mut w = drawn_game(5, 4);
    let mut calls = Vec::new();
    let mut steps = 0;
    // Who has kicked, per side: each turn a new field player walks up to the ball, as a team
    // would (the referee only corrects positions that break the rules).
    let mut kicked: [Vec<u8>; 2] = [Vec::new(), Vec::new()];
    let mut before = PlayMode::BeforeKickOff;
    while w.play_mode() != PlayMode::TimeOver && steps < 5000 {
        steps += 1;
        let mode = w.play_mode();
        let new_mode = mode != before;
        before = mode;
        match mode {
            PlayMode::PenaltySetup(side) if new_mode => {
                let k = &mut kicked[usize::from(side == Side::Right)];
                let next = (2..=4u8).find(|u| !k.contains(u)).unwrap();
                k.push(next);
                let spot = w.ball().pos + Vec2::new(0.0, 1.5);
                w.trainer_move_player(id(side, next), spot, Some(-90.0), Some(Vec2::ZERO))
                    .unwrap();
            }
            // The left taker scores, the right one shoots wide: the trainer hands the taker
            // the ball, it kicks, and the ball is sent on its way.
            PlayMode::PenaltyReady(side) => {
                // The taker is the one the referee left next to the ball.
                let ball = w.ball().pos;
                let taker = w
                    .players()
                    .iter()
                    .filter(|p| p.id.side == side)
                    .min_by(|a, b| a.pos.dist(ball).total_cmp(&b.pos.dist(ball)))
                    .unwrap()
                    .clone();
                w.trainer_move_ball(taker.pos + Vec2::new(0.5, 0.0), Vec2::ZERO);
                w.apply_command(
                    taker.id,
                    &Command::Kick {
                        power: 10.0,
                        dir_deg: 0.0,
                    },
                )
                .unwrap();
            }
            PlayMode::PenaltyTaken(side) if w.ball().vel.length() < 2.0 => {
                let goal_x = if w.ball().pos.x < 0.0 { -52.0 } else { 52.0 };
                let y = if side == Side::Left { 0.0 } else { 20.0 };
                w.trainer_move_ball(Vec2::new(goal_x, y), Vec2::new(goal_x.signum() * 2.0, 0.0));
            }
            PlayMode::BeforeKickOff => assert!(w.trainer_start()),
            _ => {}
        }
        w.step();
        for e in w.events() {
            if let RefereeEvent::Call(c) = e {
                calls.push(*c);
            }
        }
    }
    assert_eq!(w.play_mode(), PlayMode::TimeOver);
    let s = w.penalty_score().unwrap();
    // Left scores every kick, right misses every one: after three each at most, the right
    // side can no longer draw level in five (rcssserver's penalty_check_score).
    assert_eq!((s.right_scored, s.left_missed), (0, 0), "{s:?}");
    assert_eq!(s.left_scored, 3, "{s:?}");
    assert!((2..=3).contains(&s.right_missed), "{s:?}");
    assert_eq!(calls.last(), Some(&"penalty_winner_l"), "{calls:?}");
    assert_eq!(
        w.score().left,
        w.score().right,
        "the game's score stays drawn"
    );
}
