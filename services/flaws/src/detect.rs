//! The four streaming detectors and [`LiveDetectors`], which runs them together over one
//! session's cycles: `push` each cycle, `finish` at every episode end and at the end.
//!
//! Every detector follows a *stretch*: a maximal run of consecutive cycles meeting its
//! per-cycle condition. A stretch that grows past the detector's threshold is a flaw whose
//! first and last cycles are the stretch's, reported when the stretch ends (so that the
//! window is whole). [`LiveDetectors::detected`] says when a stretch first crosses the
//! threshold, for mechanisms that must react at once (the escape wrapper).

use touchline_agent::geometry::Vec2Ext;

use crate::config::FlawConfig;
use crate::input::{CycleInput, RuleRef};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;
use touchline_agent::action::Action;
use touchline_agent::geometry::Vec2;

/// The kinds of flawed behaviour (the paper's §4.1 list, plus the general case it names).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FlawKind {
    /// Consecutive kicks while the ball is not kickable.
    KickForever,
    /// A net body turn of at least a full circle with no dash or kick, without moving.
    TurnCycle,
    /// Dashing without getting anywhere while in contact with another player.
    CollisionStuck,
    /// The same action over and over while the percept does not change.
    NoEffect,
}

impl FlawKind {
    /// Every kind, in report order.
    pub const ALL: [FlawKind; 4] = [
        FlawKind::KickForever,
        FlawKind::TurnCycle,
        FlawKind::CollisionStuck,
        FlawKind::NoEffect,
    ];

    /// The stored and printed name.
    pub fn as_str(self) -> &'static str {
        match self {
            FlawKind::KickForever => "kick-forever",
            FlawKind::TurnCycle => "turn-cycle",
            FlawKind::CollisionStuck => "collision-stuck",
            FlawKind::NoEffect => "no-effect",
        }
    }
}

impl fmt::Display for FlawKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A flaw kind name that is none of the four.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown flaw kind `{0}`: expected kick-forever, turn-cycle, collision-stuck or no-effect")]
pub struct UnknownFlawKind(pub String);

impl FromStr for FlawKind {
    type Err = UnknownFlawKind;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        FlawKind::ALL
            .into_iter()
            .find(|k| k.as_str() == s)
            .ok_or_else(|| UnknownFlawKind(s.to_string()))
    }
}

/// How often one rule fired inside a flaw's window.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct RuleCount {
    /// The rule.
    pub rule: RuleRef,
    /// Cycles of the window in which it fired.
    pub fired: u32,
}

/// One detected flaw of one session.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Flaw {
    /// What kind.
    pub kind: FlawKind,
    /// First cycle of the window.
    pub first_cycle: u32,
    /// Last cycle of the window (inclusive).
    pub last_cycle: u32,
    /// The rules that fired inside the window, ordered by rule, with their counts.
    pub rules: Vec<RuleCount>,
}

/// A stretch that has just crossed its detector's threshold (the flaw is still open).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Detection {
    /// What kind.
    pub kind: FlawKind,
    /// First cycle of the stretch.
    pub first_cycle: u32,
    /// The cycle at which it crossed the threshold.
    pub cycle: u32,
}

/// Rule counts of one window; a window rarely sees more than a handful of rules, so a small
/// vector beats a map.
#[derive(Debug, Clone, Default)]
struct RuleTally(Vec<RuleCount>);

impl RuleTally {
    fn add(&mut self, rule: Option<RuleRef>, times: u32) {
        let Some(rule) = rule else { return };
        match self.0.iter_mut().find(|c| c.rule == rule) {
            Some(c) => c.fired += times,
            None => self.0.push(RuleCount { rule, fired: times }),
        }
    }

    fn merge(&mut self, other: &RuleTally) {
        for c in &other.0 {
            self.add(Some(c.rule), c.fired);
        }
    }

    fn sorted(&self) -> Vec<RuleCount> {
        let mut v = self.0.clone();
        v.sort_by_key(|c| c.rule);
        v
    }
}

/// A run of consecutive cycles meeting a per-cycle condition.
#[derive(Debug, Clone, Default)]
struct Stretch {
    open: bool,
    first: u32,
    last: u32,
    len: u32,
    anchor: Option<Vec2>,
    rules: RuleTally,
    reported: bool,
}

impl Stretch {
    fn start(&mut self, cycle: u32, anchor: Option<Vec2>) {
        self.open = true;
        self.first = cycle;
        self.last = cycle;
        self.len = 0;
        self.anchor = anchor;
        self.rules.0.clear();
        self.reported = false;
    }

    fn extend(&mut self, cycle: u32, rule: Option<RuleRef>) {
        self.last = cycle;
        self.len += 1;
        self.rules.add(rule, 1);
    }

    /// The stretch as a flaw when it reached `min_len`; closes it either way.
    fn close(&mut self, kind: FlawKind, min_len: u32) -> Option<Flaw> {
        let flaw = (self.open && self.len >= min_len).then(|| Flaw {
            kind,
            first_cycle: self.first,
            last_cycle: self.last,
            rules: self.rules.sorted(),
        });
        self.open = false;
        flaw
    }

    /// A detection the first time the stretch reaches `min_len`.
    fn crossed(&mut self, kind: FlawKind, min_len: u32) -> Option<Detection> {
        (self.open && !self.reported && self.len >= min_len).then(|| {
            self.reported = true;
            Detection {
                kind,
                first_cycle: self.first,
                cycle: self.last,
            }
        })
    }
}

/// The turn-cycle stretch: turns and idle cycles, counted up to the last turn.
#[derive(Debug, Clone, Default)]
struct TurnStretch {
    stretch: Stretch,
    net_deg: f64,
    max_abs_deg: f64,
    /// Rules of the idle cycles since the last turn: they join the window only if another
    /// turn follows.
    pending: RuleTally,
}

/// The no-effect stretch and the previous cycle it compares with.
#[derive(Debug, Clone, Default)]
struct NoEffectState {
    stretch: Stretch,
    has_prev: bool,
    prev_cycle: u32,
    prev_action: Option<Action>,
    prev_rule: Option<RuleRef>,
    prev_excluded: bool,
    prev_values: Vec<Option<f64>>,
    values: Vec<Option<f64>>,
}

/// The signed body turn an action intends, degrees counter-clockwise: the agent scales the
/// turn moment by `1 + inertia_moment * speed` so that the body turns exactly the label's
/// 10° (server noise aside), which makes the nominal value exact enough and lag-free.
fn turn_deg(action: Action) -> Option<f64> {
    match action {
        Action::Turn10 => Some(10.0),
        Action::TurnMinus10 => Some(-10.0),
        _ => None,
    }
}

fn is_kick(action: Action) -> bool {
    matches!(action, Action::Kick60 | Action::Kick99)
}

fn is_dash(action: Action) -> bool {
    matches!(action, Action::Dash60 | Action::Dash99)
}

/// The four detectors over one session's cycles.
///
/// Cycles must come in order; a gap in cycle numbers or a cycle outside `play_on` ends every
/// open stretch. Call [`LiveDetectors::finish`] at the end of every episode (trial) and of
/// the session, so that no window spans two trials.
#[derive(Debug, Clone)]
pub struct LiveDetectors {
    config: FlawConfig,
    last_cycle: Option<u32>,
    kick: Stretch,
    collision: Stretch,
    turn: TurnStretch,
    no_effect: NoEffectState,
    detected: Vec<Detection>,
}

impl LiveDetectors {
    /// Detectors with these thresholds (validate the config first; see
    /// [`FlawConfig::validate`]).
    pub fn new(config: FlawConfig) -> LiveDetectors {
        let n = config.no_effect_attributes.len();
        LiveDetectors {
            config,
            last_cycle: None,
            kick: Stretch::default(),
            collision: Stretch::default(),
            turn: TurnStretch::default(),
            no_effect: NoEffectState {
                prev_values: Vec::with_capacity(n),
                values: Vec::with_capacity(n),
                ..NoEffectState::default()
            },
            detected: Vec::new(),
        }
    }

    /// The thresholds.
    pub fn config(&self) -> &FlawConfig {
        &self.config
    }

    /// Stretches that crossed their threshold during the latest [`LiveDetectors::push`].
    pub fn detected(&self) -> &[Detection] {
        &self.detected
    }

    /// Feeds one cycle; returns the flaws whose window this cycle closed.
    pub fn push(&mut self, input: &CycleInput<'_>) -> Vec<Flaw> {
        self.detected.clear();
        let mut flaws = Vec::new();
        let contiguous = self
            .last_cycle
            .is_none_or(|last| input.cycle == last.wrapping_add(1));
        if !contiguous {
            self.close_all(&mut flaws);
        }
        self.last_cycle = Some(input.cycle);
        if !input.play_on {
            self.close_all(&mut flaws);
            return flaws;
        }
        let pos = input.self_pos_m();
        let kick_cond = self.step_kick(input, &mut flaws);
        let collision_cond = self.step_collision(input, pos, &mut flaws);
        self.step_turn(input, pos, &mut flaws);
        self.step_no_effect(input, kick_cond || collision_cond, &mut flaws);
        flaws.sort_by_key(|f| (f.first_cycle, f.kind));
        flaws
    }

    /// Ends every open stretch (end of an episode or of the session); returns the flaws
    /// they make. The detectors are then as new.
    pub fn finish(&mut self) -> Vec<Flaw> {
        self.detected.clear();
        let mut flaws = Vec::new();
        self.close_all(&mut flaws);
        self.last_cycle = None;
        flaws.sort_by_key(|f| (f.first_cycle, f.kind));
        flaws
    }

    fn close_all(&mut self, flaws: &mut Vec<Flaw>) {
        let (kick_min, collision_min, no_effect_min) = (
            self.config.kick_min_cycles,
            self.config.collision_min_cycles,
            self.config.no_effect_min_cycles,
        );
        flaws.extend(self.kick.close(FlawKind::KickForever, kick_min));
        flaws.extend(
            self.collision
                .close(FlawKind::CollisionStuck, collision_min),
        );
        flaws.extend(self.close_turn());
        flaws.extend(
            self.no_effect
                .stretch
                .close(FlawKind::NoEffect, no_effect_min),
        );
        self.no_effect.has_prev = false;
    }

    /// kick-forever: a kick while the ball is out of reach (or nowhere known).
    fn step_kick(&mut self, input: &CycleInput<'_>, flaws: &mut Vec<Flaw>) -> bool {
        let min = self.config.kick_min_cycles;
        let unkickable = input
            .ball_dist_m()
            .is_none_or(|d| d > self.config.kickable_dist_m);
        let cond = is_kick(input.action) && unkickable;
        if cond {
            if !self.kick.open {
                self.kick.start(input.cycle, None);
            }
            self.kick.extend(input.cycle, input.rule);
            self.detected
                .extend(self.kick.crossed(FlawKind::KickForever, min));
        } else {
            flaws.extend(self.kick.close(FlawKind::KickForever, min));
        }
        cond
    }

    /// collision-stuck: a dash in contact with another player, not far from where the
    /// stretch began.
    fn step_collision(
        &mut self,
        input: &CycleInput<'_>,
        pos: Option<Vec2>,
        flaws: &mut Vec<Flaw>,
    ) -> bool {
        let min = self.config.collision_min_cycles;
        let contact = input
            .nearest_player_dist_m()
            .is_some_and(|d| d <= self.config.contact_dist_m);
        let cond = is_dash(input.action) && contact && pos.is_some();
        if !cond {
            flaws.extend(self.collision.close(FlawKind::CollisionStuck, min));
            return false;
        }
        let moved = match (self.collision.anchor, pos) {
            (Some(a), Some(p)) => a.norm_dist(p) > self.config.collision_max_displacement_m,
            _ => false,
        };
        if moved {
            flaws.extend(self.collision.close(FlawKind::CollisionStuck, min));
        }
        if !self.collision.open {
            self.collision.start(input.cycle, pos);
        }
        self.collision.extend(input.cycle, input.rule);
        self.detected
            .extend(self.collision.crossed(FlawKind::CollisionStuck, min));
        true
    }

    fn close_turn(&mut self) -> Option<Flaw> {
        let t = &mut self.turn;
        let flaw = (t.stretch.open && t.max_abs_deg >= self.config.turn_min_deg).then(|| Flaw {
            kind: FlawKind::TurnCycle,
            first_cycle: t.stretch.first,
            last_cycle: t.stretch.last,
            rules: t.stretch.rules.sorted(),
        });
        t.stretch.open = false;
        t.pending.0.clear();
        flaw
    }

    /// turn-cycle: turns (and idle cycles between them) with no dash or kick, near where the
    /// stretch began; the window runs from its first to its last turn.
    fn step_turn(&mut self, input: &CycleInput<'_>, pos: Option<Vec2>, flaws: &mut Vec<Flaw>) {
        if is_kick(input.action) || is_dash(input.action) {
            flaws.extend(self.close_turn());
            return;
        }
        let moved = match (self.turn.stretch.anchor, pos) {
            (Some(a), Some(p)) if self.turn.stretch.open => {
                a.norm_dist(p) > self.config.turn_max_displacement_m
            }
            _ => false,
        };
        if moved {
            flaws.extend(self.close_turn());
        }
        let t = &mut self.turn;
        match turn_deg(input.action) {
            Some(deg) => {
                if !t.stretch.open {
                    t.stretch.start(input.cycle, pos);
                    t.net_deg = 0.0;
                    t.max_abs_deg = 0.0;
                    t.pending.0.clear();
                }
                t.stretch.rules.merge(&t.pending);
                t.pending.0.clear();
                t.stretch.extend(input.cycle, input.rule);
                t.net_deg += deg;
                t.max_abs_deg = t.max_abs_deg.max(t.net_deg.abs());
                if !t.stretch.reported && t.max_abs_deg >= self.config.turn_min_deg {
                    t.stretch.reported = true;
                    self.detected.push(Detection {
                        kind: FlawKind::TurnCycle,
                        first_cycle: t.stretch.first,
                        cycle: input.cycle,
                    });
                }
            }
            None => {
                if t.stretch.open {
                    t.pending.add(input.rule, 1);
                }
            }
        }
    }

    /// no-effect: the same (non-`none`) action as the previous cycle over the same percept,
    /// except in cycles that kick-forever or collision-stuck already account for.
    fn step_no_effect(&mut self, input: &CycleInput<'_>, excluded: bool, flaws: &mut Vec<Flaw>) {
        let min = self.config.no_effect_min_cycles;
        let tol = self.config.no_effect_tolerance;
        let s = &mut self.no_effect;
        s.values.clear();
        s.values.extend(
            self.config
                .no_effect_attributes
                .iter()
                .map(|name| input.percept.attribute(name)),
        );
        // A percept without any of the compared attributes says nothing about change.
        let unchanged = s.has_prev
            && s.values.iter().any(Option::is_some)
            && s.values.len() == s.prev_values.len()
            && s.values
                .iter()
                .zip(&s.prev_values)
                .all(|(a, b)| match (a, b) {
                    (Some(a), Some(b)) => (a - b).abs() <= tol,
                    (None, None) => true,
                    _ => false,
                });
        let same = unchanged
            && !excluded
            && input.action != Action::None
            && s.prev_action == Some(input.action);
        if same {
            if !s.stretch.open {
                if s.prev_excluded {
                    s.stretch.start(input.cycle, None);
                } else {
                    s.stretch.start(s.prev_cycle, None);
                    s.stretch.extend(s.prev_cycle, s.prev_rule);
                }
            }
            s.stretch.extend(input.cycle, input.rule);
            self.detected
                .extend(s.stretch.crossed(FlawKind::NoEffect, min));
        } else {
            flaws.extend(s.stretch.close(FlawKind::NoEffect, min));
        }
        std::mem::swap(&mut s.values, &mut s.prev_values);
        s.has_prev = true;
        s.prev_cycle = input.cycle;
        s.prev_action = Some(input.action);
        s.prev_rule = input.rule;
        s.prev_excluded = excluded;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kind_names_round_trip() {
        for k in FlawKind::ALL {
            assert_eq!(k.as_str().parse::<FlawKind>(), Ok(k));
            assert_eq!(serde_json::to_string(&k).unwrap(), format!("\"{k}\""));
        }
        assert!("stuck".parse::<FlawKind>().is_err());
    }
}
