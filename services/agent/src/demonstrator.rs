//! The scripted demonstrator: a stand-in for the paper's human player that plays through the
//! same discrete actions from the same percept, with a person's reaction delay and slips.
//!
//! Sessions it plays are synthetic demonstrations (kind `synthetic`, never `human`): they feed
//! tests and benchmarks of the learning pipeline, not claims about people.

use crate::geometry::Vec2Ext;

use crate::action::Action;
use crate::attributes::Attributes;
use crate::geometry::{norm_deg, Vec2};
use crate::policy::{Decision, Explanation, Policy};
use crate::world::Percept;
use std::collections::VecDeque;
use touchline_sim::rng::SimRng;

/// How human-like the demonstrator is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DemonstratorConfig {
    /// It acts on the percept of this many cycles ago (0 = the current one).
    pub reaction_delay_cycles: u32,
    /// Probability of replacing the intended action by a uniformly random one of the six.
    pub error_rate: f64,
    /// Seed of its slips.
    pub seed: u64,
}

impl Default for DemonstratorConfig {
    /// A quick, fairly careful player: 1 cycle (100 ms) of delay, 3 % slips. A person who
    /// watches the ball anticipates its next moves, so in a tracking game the delay they play
    /// with is shorter than a bare reaction time. At 2 cycles the demonstrator still beats the
    /// zone team, but only with a goal-side defence of a carried ball (run in front of the
    /// dribbler) that its clones cannot learn from Table 2's attributes; they half learn it,
    /// turn away from the ball, and score about half as much (`--reaction-delay 2` keeps it).
    fn default() -> Self {
        Self {
            reaction_delay_cycles: 1,
            error_rate: 0.03,
            seed: 1,
        }
    }
}

/// Distance at which the demonstrator believes it can kick (the server allows 1.085 m for the
/// default type; the quantised ball distance 1.0 is the largest reported value below it).
pub const KICK_DIST_M: f64 = 1.0;
/// From this distance to the goal centre it shoots with `kick99`.
pub const SHOOT_DIST_M: f64 = 30.0;
/// It dribbles (`kick60` along the view line) when the goal is within this angle of the view line.
pub const DRIBBLE_CONE_DEG: f64 = 7.0;
/// A contested ball at the feet is kicked away (`kick99`, which aims at the opponent goal's
/// centre) when that goal is within this angle of the view line; beyond it the kick would send
/// the ball back past the player, so it turns first.
pub const CLEAR_CONE_DEG: f64 = 100.0;
/// At the ball, an opponent this close to the player is about to take it.
pub const PRESSED_DIST_M: f64 = 4.0;
/// An opponent this close to the ball carries it: it can kick it, as the player judges its own
/// reach ([`KICK_DIST_M`]). Only then does the player give up the ball for the goal-side run;
/// an opponent merely near a loose ball is raced to it. Wider, the goal-side runs fill the
/// demonstrations with turns away from the ball that the clones copy wherever an opponent is
/// near: at 1.25 m they conceded two to three times as much, at 2 m they scored half as much.
pub const CARRY_DIST_M: f64 = KICK_DIST_M;
/// The player counts as goal-side once the ball is this far in front of it (towards the
/// opponent goal): far enough to turn round (18 `turn10`) before the dribbler arrives.
pub const GOAL_SIDE_M: f64 = 8.0;
/// How far in front of a carried ball, towards the own goal, the player runs to cut it off.
pub const CUT_OFF_M: f64 = 15.0;
/// Beyond this distance an uncontested ball is run to at `dash60`, which costs little more
/// stamina than a cycle recovers (a person paces a 6,000-cycle match).
pub const SPRINT_DIST_M: f64 = 6.0;
/// It does not run below this stamina: under 2,400 (0.3 of 8,000, rcssserver's
/// `recover_dec_thr` and `effort_dec_thr`) the server lowers recovery and effort for the rest
/// of the half, and a person watching the stamina bar keeps above it.
pub const STAMINA_FLOOR: f64 = 2500.0;

/// The scripted demonstrator.
#[derive(Debug, Clone)]
pub struct Demonstrator {
    cfg: DemonstratorConfig,
    rng: SimRng,
    history: VecDeque<Attributes>,
    /// Degrees turned (counter-clockwise) by each decision since the percept acted on.
    turns_since: VecDeque<f64>,
}

impl Demonstrator {
    /// A demonstrator with the given delay, slip rate and seed.
    pub fn new(cfg: DemonstratorConfig) -> Self {
        Self {
            cfg,
            rng: SimRng::new(cfg.seed),
            history: VecDeque::new(),
            turns_since: VecDeque::new(),
        }
    }

    /// What it means to do on `a`, and why.
    pub fn intent(a: &Attributes) -> (Action, &'static str) {
        if a.ball_never_seen() {
            return (Action::Turn10, "ball never seen: scan to the left");
        }
        // Not seen although it should be (in the view cone, or within the 3 m the player
        // feels), or seen too long ago to be only a hint: look for it, one way, instead of
        // kicking at nothing or swinging back towards where it was.
        if a.ball_lost() {
            return (Action::Turn10, "ball lost: scan");
        }
        let (d, ang) = (a.distance_ball_m, a.angle_ball_deg);
        // Where the nearest seen opponent is, relative to the ball: a person sees whether
        // someone else will get there first.
        let me = Vec2::new(a.x_m, a.y_m);
        let ball = me + Vec2::polar_deg(d, norm_deg(a.angle_deg + ang));
        let opponent = (a.valid_opposite1 > 0.0).then(|| {
            me + Vec2::polar_deg(
                a.distance_opposite1_m,
                norm_deg(a.angle_deg + a.angle_opposite1_deg),
            )
        });
        let contested = opponent.is_some_and(|o| o.norm_dist(ball) < d + 1.0);
        // The goal as the percept places it (seen, or from the self-localised pose), so what
        // the player does about the goal is in the recorded attributes.
        let (goal_dist, goal_rel) = if a.distance_opponent_goal_m > 0.0 {
            (a.distance_opponent_goal_m, a.angle_opponent_goal_deg)
        } else {
            let to_goal = Vec2::new(52.5, 0.0) - me;
            (to_goal.norm(), norm_deg(to_goal.angle_deg() - a.angle_deg))
        };
        if d <= KICK_DIST_M {
            if goal_dist <= SHOOT_DIST_M && goal_rel.abs() <= 90.0 {
                return (Action::Kick99, "at the ball near the goal: shoot");
            }
            // kick99 aims at the opponent goal; with that goal behind the player it would send
            // the ball back past it, so only with the goal in front.
            if a.valid_opposite1 > 0.0
                && a.distance_opposite1_m <= PRESSED_DIST_M
                && goal_rel.abs() <= CLEAR_CONE_DEG
            {
                return (
                    Action::Kick99,
                    "at the ball, an opponent close: kick it goalwards",
                );
            }
            if goal_rel.abs() <= DRIBBLE_CONE_DEG {
                return (Action::Kick60, "at the ball facing the goal: dribble");
            }
            return if goal_rel > 0.0 {
                (Action::Turn10, "at the ball: turn left towards the goal")
            } else {
                (
                    Action::TurnMinus10,
                    "at the ball: turn right towards the goal",
                )
            };
        }
        // An opponent carries the ball towards the own goal and the player is behind it:
        // chasing from behind never wins the ball back, so a person runs to get goal-side,
        // in the dribbler's path, and meets the ball face on.
        let own_goal = Vec2::new(-52.5, 0.0);
        let carried = opponent.is_some_and(|o| o.norm_dist(ball) <= CARRY_DIST_M);
        if carried
            && ball.x - me.x < GOAL_SIDE_M
            && ball.norm_dist(own_goal) < me.norm_dist(own_goal) + 5.0
        {
            let towards = own_goal - ball;
            let target = ball + Vec2::polar_deg(CUT_OFF_M.min(towards.norm()), towards.angle_deg());
            let rel = norm_deg((target - me).angle_deg() - a.angle_deg);
            return if rel > 20.0 {
                (
                    Action::Turn10,
                    "opponent on the ball: turn to get goal-side",
                )
            } else if rel < -20.0 {
                (
                    Action::TurnMinus10,
                    "opponent on the ball: turn to get goal-side",
                )
            } else if a.stamina - 99.0 > STAMINA_FLOOR {
                (Action::Dash99, "opponent on the ball: run goal-side")
            } else if a.stamina - 60.0 > STAMINA_FLOOR {
                (Action::Dash60, "opponent on the ball: run goal-side")
            } else {
                (Action::None, "out of breath: wait")
            };
        }
        // Turn until the ball is within the player's width of the path.
        let cone = (8.0_f64).max((0.6 / d).min(1.0).asin().to_degrees());
        if ang > cone {
            (Action::Turn10, "ball to the left")
        } else if ang < -cone {
            (Action::TurnMinus10, "ball to the right")
        } else if a.stamina - 99.0 > STAMINA_FLOOR
            && ((contested && d <= 15.0) || (d > 3.0 && d <= SPRINT_DIST_M))
        {
            (Action::Dash99, "ball ahead: sprint")
        } else if a.stamina - 60.0 > STAMINA_FLOOR {
            (Action::Dash60, "ball ahead: run, saving stamina")
        } else {
            (Action::None, "out of breath: wait")
        }
    }
}

impl Policy for Demonstrator {
    fn name(&self) -> String {
        "demonstrator".to_string()
    }

    fn decide(&mut self, percept: &Percept) -> Decision {
        self.history.push_back(percept.attributes);
        while self.history.len() > self.cfg.reaction_delay_cycles as usize + 1 {
            self.history.pop_front();
        }
        let mut seen = self.history.front().copied().unwrap_or(percept.attributes);
        // A person who reacts late still knows which way they turned since (an efference
        // copy): without it the delay makes every turn overshoot and the player oscillates.
        let turned: f64 = self.turns_since.iter().sum();
        seen = seen.turned(turned);
        let (mut action, mut why) = Self::intent(&seen);
        if self.rng.chance(self.cfg.error_rate) {
            // A slip presses the neighbouring key: the other turn, the other dash power, the
            // other kick; a wait stays a wait.
            action = match action {
                Action::Turn10 => Action::TurnMinus10,
                Action::TurnMinus10 => Action::Turn10,
                Action::Dash60 => Action::Dash99,
                Action::Dash99 => Action::Dash60,
                Action::Kick60 => Action::Kick99,
                Action::Kick99 => Action::Kick60,
                Action::None => Action::None,
            };
            why = "slip";
        }
        self.turns_since.push_back(action.turn_ccw_deg());
        while self.turns_since.len() > self.cfg.reaction_delay_cycles as usize {
            self.turns_since.pop_front();
        }
        Decision {
            action,
            explanation: Some(Explanation {
                rule_index: None,
                text: why.to_string(),
            }),
        }
    }

    fn reset(&mut self) {
        self.history.clear();
        self.turns_since.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A percept at `me` (attack frame) facing `facing_deg`, the ball at `ball`, the nearest
    /// opponent at `opp`, full stamina.
    fn seen(me: Vec2, facing_deg: f64, ball: Vec2, opp: Vec2) -> Attributes {
        let rel = |p: Vec2| {
            let d = p - me;
            (d.norm(), norm_deg(d.angle_deg() - facing_deg))
        };
        let (db, ab) = rel(ball);
        let (d_o, a_o) = rel(opp);
        Attributes {
            x_m: me.x,
            y_m: me.y,
            angle_deg: facing_deg,
            valid_ball: 1.0,
            distance_ball_m: db,
            angle_ball_deg: ab,
            valid_opposite1: 1.0,
            distance_opposite1_m: d_o,
            angle_opposite1_deg: a_o,
            mem_ball_age_cycles: 0.0,
            stamina: 8000.0,
            ..Attributes::default()
        }
    }

    fn check(a: &Attributes, action: Action, why: &str) {
        let (got, reason) = Demonstrator::intent(a);
        assert_eq!((got, reason), (action, why));
    }

    #[test]
    fn behind_a_dribbler_it_runs_goal_side_instead_of_chasing() {
        // The opponent carries the ball at x = -10 towards the own goal; the player is 5 m
        // behind it (x = -5), facing its own goal: it runs to get in front.
        let a = seen(
            Vec2::new(-5.0, 0.5),
            180.0,
            Vec2::new(-10.0, 0.0),
            Vec2::new(-9.5, 0.0),
        );
        check(&a, Action::Dash99, "opponent on the ball: run goal-side");
        // Facing the other way, it first turns towards the cut-off point.
        let b = seen(
            Vec2::new(-5.0, 0.5),
            0.0,
            Vec2::new(-10.0, 0.0),
            Vec2::new(-9.5, 0.0),
        );
        let (act, why) = Demonstrator::intent(&b);
        assert!(
            matches!(act, Action::Turn10 | Action::TurnMinus10),
            "{act:?}"
        );
        assert_eq!(why, "opponent on the ball: turn to get goal-side");
        // Goal-side (the ball 10 m in front, towards the opponent goal), it goes for the ball.
        let c = seen(
            Vec2::new(-20.0, 0.0),
            0.0,
            Vec2::new(-10.0, 0.0),
            Vec2::new(-9.5, 0.0),
        );
        check(&c, Action::Dash99, "ball ahead: sprint");
    }

    #[test]
    fn a_slip_presses_the_neighbouring_key() {
        let mut d = Demonstrator::new(DemonstratorConfig {
            reaction_delay_cycles: 0,
            error_rate: 1.0,
            seed: 3,
        });
        // Ball never seen: it means to scan left, and slips to the right turn.
        let percept = |attributes| Percept {
            cycle: 1,
            attributes,
            saw_this_cycle: true,
            localised: true,
            action_context: Default::default(),
        };
        let lost = Attributes {
            mem_ball_age_cycles: crate::attributes::MEM_AGE_NEVER,
            ..Attributes::default()
        };
        let got = d.decide(&percept(lost));
        assert_eq!(got.action, Action::TurnMinus10);
        assert_eq!(got.explanation.map(|e| e.text), Some("slip".to_string()));
        // At the ball facing the goal 20 m away: it means to shoot, and slips to kick60.
        let a = seen(
            Vec2::new(32.5, 0.0),
            0.0,
            Vec2::new(33.2, 0.0),
            Vec2::new(45.0, 10.0),
        );
        assert_eq!(Demonstrator::intent(&a).0, Action::Kick99);
        assert_eq!(d.decide(&percept(a)).action, Action::Kick60);
    }

    #[test]
    fn it_never_kicks_a_contested_ball_towards_its_own_goal() {
        // At the ball, an opponent next to it, facing the own goal: turn, not kick99.
        let a = seen(
            Vec2::new(-10.0, 0.0),
            180.0,
            Vec2::new(-10.8, 0.0),
            Vec2::new(-11.5, 0.3),
        );
        let (act, _) = Demonstrator::intent(&a);
        assert!(
            matches!(act, Action::Turn10 | Action::TurnMinus10),
            "{act:?}"
        );
        // Facing the opponent goal: it kicks it away goalwards.
        let b = seen(
            Vec2::new(-10.0, 0.0),
            0.0,
            Vec2::new(-9.2, 0.0),
            Vec2::new(-8.5, 0.3),
        );
        check(
            &b,
            Action::Kick99,
            "at the ball, an opponent close: kick it goalwards",
        );
    }
}
