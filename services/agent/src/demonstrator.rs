//! The scripted demonstrator: a stand-in for the paper's human player that plays through the
//! same discrete actions from the same percept, with a person's reaction delay and slips.
//!
//! Sessions it plays are synthetic demonstrations (kind `synthetic`, never `human`): they feed
//! tests and benchmarks of the learning pipeline, not claims about people.

use crate::action::Action;
use crate::attributes::{Attributes, MEM_AGE_NEVER};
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
    /// A fairly quick, fairly careful player: 2 cycles (200 ms) of delay, 3 % slips.
    fn default() -> Self {
        Self {
            reaction_delay_cycles: 2,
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
/// It turns towards the remembered ball only while the memory is at most this old.
pub const MEMORY_TRUST_CYCLES: f64 = 10.0;
/// It dribbles (`kick60` along the view line) when the goal is within this angle of the view line.
pub const DRIBBLE_CONE_DEG: f64 = 15.0;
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
        let ball_known = a.valid_ball > 0.0 || a.mem_ball_age_cycles < MEM_AGE_NEVER;
        if !ball_known {
            return (Action::Turn10, "ball never seen: scan to the left");
        }
        let (d, ang) = (a.distance_ball_m, a.angle_ball_deg);
        // Not seen although it should be (in the view cone, or within the 3 m the player
        // feels): the memory is stale, so look for it instead of kicking at nothing.
        if a.valid_ball == 0.0 && (ang.abs() < 45.0 || d <= 3.0) {
            return (Action::Turn10, "ball is not where it was seen: scan");
        }
        // A memory older than a few cycles is only a hint: keep scanning one way rather than
        // swinging back towards it.
        if a.valid_ball == 0.0 && a.mem_ball_age_cycles > MEMORY_TRUST_CYCLES {
            return (Action::Turn10, "ball lost: scan");
        }
        // Where the nearest seen opponent is, relative to the ball: a person sees whether
        // someone else will get there first.
        let ball_rel = Vec2::polar(d, ang);
        let contested = a.valid_opposite1 > 0.0 && {
            let opp = Vec2::polar(a.distance_opposite1_m, a.angle_opposite1_deg);
            opp.dist(ball_rel) < d + 1.0
        };
        if d <= KICK_DIST_M {
            let me = Vec2::new(a.x_m, a.y_m);
            let to_goal = Vec2::new(52.5, 0.0) - me;
            let goal_rel = norm_deg(to_goal.angle_deg() - a.angle_deg);
            if to_goal.norm() <= SHOOT_DIST_M {
                return (Action::Kick99, "at the ball near the goal: shoot");
            }
            if contested {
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
        for turned in &self.turns_since {
            seen.angle_deg = norm_deg(seen.angle_deg + turned);
            seen.angle_ball_deg = norm_deg(seen.angle_ball_deg - turned);
        }
        let (mut action, mut why) = Self::intent(&seen);
        if self.rng.chance(self.cfg.error_rate) {
            let slips = [
                Action::Turn10,
                Action::TurnMinus10,
                Action::Dash60,
                Action::Dash99,
                Action::Kick60,
                Action::Kick99,
            ];
            action = slips[self.rng.below(slips.len() as u64) as usize];
            why = "slip";
        }
        let turned = match action {
            Action::Turn10 => 10.0,
            Action::TurnMinus10 => -10.0,
            _ => 0.0,
        };
        self.turns_since.push_back(turned);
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
