//! What the detectors read each cycle: a small borrowed view that is built from a stored
//! `CycleRecord` (the binary does it), from the agent runner's cycle record
//! ([`from_runner`]), or from the agent's own percept alone ([`from_percept`]).

use touchline_agent::geometry::Vec2Ext;

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use touchline_agent::action::Action;
use touchline_agent::attributes::Attributes;
use touchline_agent::geometry::Vec2;
use touchline_agent::runner;
use touchline_sim::PlayMode;

/// The rule that chose a cycle's action.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct RuleRef {
    /// The rule set's version (`rule_sets.version`); 0 when the rule set is not registered.
    pub rule_set_version: u32,
    /// 0-based position of the rule in its ordered list.
    pub rule_index: u32,
}

/// Ground truth about the controlled player, when the server exposes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Truth {
    /// Its position, metres, any fixed frame.
    pub self_pos_m: Vec2,
    /// Centre-to-centre distance to the ball, metres.
    pub ball_dist_m: f64,
    /// Centre-to-centre distance to the nearest other player, metres; `None` when alone.
    pub nearest_player_dist_m: Option<f64>,
}

impl Truth {
    /// The truth of a player at `self_pos_m` with the ball and other players where given.
    pub fn from_positions(
        self_pos_m: Vec2,
        ball_pos_m: Vec2,
        others_pos_m: impl IntoIterator<Item = Vec2>,
    ) -> Truth {
        let nearest_player_dist_m = others_pos_m
            .into_iter()
            .map(|p| p.norm_dist(self_pos_m))
            .min_by(f64::total_cmp);
        Truth {
            self_pos_m,
            ball_dist_m: ball_pos_m.norm_dist(self_pos_m),
            nearest_player_dist_m,
        }
    }
}

/// Named percept attributes (Table 2 names and any others).
pub trait PerceptAttributes {
    /// The value of attribute `name`, if the percept has it.
    fn attribute(&self, name: &str) -> Option<f64>;
}

impl PerceptAttributes for BTreeMap<String, f64> {
    fn attribute(&self, name: &str) -> Option<f64> {
        self.get(name).copied()
    }
}

impl PerceptAttributes for Attributes {
    fn attribute(&self, name: &str) -> Option<f64> {
        self.get(name)
    }
}

/// A percept with no attributes at all.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoAttributes;

impl PerceptAttributes for NoAttributes {
    fn attribute(&self, _name: &str) -> Option<f64> {
        None
    }
}

/// One cycle as the detectors see it: the percept, the action chosen from it, the rule that
/// chose it, and the ground truth the percept describes.
#[derive(Clone, Copy)]
pub struct CycleInput<'a> {
    /// Server cycle; a gap (not the previous cycle + 1) ends every open stretch.
    pub cycle: u32,
    /// False outside `play_on` (kick-offs, stopped play): such cycles end every stretch,
    /// since the server ignores or undoes the player's commands then.
    pub play_on: bool,
    /// The action chosen this cycle.
    pub action: Action,
    /// The rule that chose it, for rule-set agents.
    pub rule: Option<RuleRef>,
    /// Ground truth; without it the detectors fall back on the percept's `X`, `Y`,
    /// `Distance_Ball` and `Distance_Opposite1`.
    pub truth: Option<Truth>,
    /// The percept's attributes.
    pub percept: &'a dyn PerceptAttributes,
}

impl std::fmt::Debug for CycleInput<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CycleInput")
            .field("cycle", &self.cycle)
            .field("play_on", &self.play_on)
            .field("action", &self.action)
            .field("rule", &self.rule)
            .field("truth", &self.truth)
            .finish_non_exhaustive()
    }
}

impl<'a> CycleInput<'a> {
    /// The player's position: ground truth, else the percept's `X`/`Y` estimate.
    pub fn self_pos_m(&self) -> Option<Vec2> {
        match self.truth {
            Some(t) => Some(t.self_pos_m),
            None => Some(Vec2::new(
                self.percept.attribute("X")?,
                self.percept.attribute("Y")?,
            )),
        }
    }

    /// Distance to the ball: ground truth, else the percept's `Distance_Ball` (which the
    /// agent's world model carries from memory when the ball is out of view).
    pub fn ball_dist_m(&self) -> Option<f64> {
        match self.truth {
            Some(t) => Some(t.ball_dist_m),
            None => self.percept.attribute("Distance_Ball"),
        }
    }

    /// Distance to the nearest other player: ground truth, else the nearest opponent of the
    /// latest `see` (`Distance_Opposite1` when `Valid_Opposite1` is set).
    pub fn nearest_player_dist_m(&self) -> Option<f64> {
        match self.truth {
            Some(t) => t.nearest_player_dist_m,
            None => {
                if self.percept.attribute("Valid_Opposite1")? > 0.0 {
                    self.percept.attribute("Distance_Opposite1")
                } else {
                    None
                }
            }
        }
    }
}

/// The input of one cycle of the agent runner, with ground truth; `None` when no agent
/// policy plays (team policies have no percept). `rule_set_version` labels the rules that
/// fire (0 when the rule set is not registered).
pub fn from_runner<'a>(
    record: &runner::CycleRecord<'a>,
    rule_set_version: u32,
) -> Option<CycleInput<'a>> {
    let agent: &'a runner::AgentCycle = record.agent?;
    let truth = record.truth;
    let me = truth.player(agent.side, agent.unum)?;
    let others = truth
        .players
        .iter()
        .filter(|p| !(p.side == agent.side && p.unum == agent.unum))
        .map(|p| p.pos);
    Some(CycleInput {
        cycle: record.time,
        play_on: record.play_mode == PlayMode::PlayOn,
        action: agent.decision.action,
        rule: rule_of(&agent.decision, rule_set_version),
        truth: Some(Truth::from_positions(me.pos, truth.ball_pos, others)),
        percept: &agent.percept.attributes,
    })
}

/// The input the agent itself can build from its percept and decision, without ground
/// truth (what an escape mechanism inside the agent sees).
pub fn from_percept<'a>(
    percept: &'a touchline_agent::world::Percept,
    decision: &touchline_agent::policy::Decision,
    rule_set_version: u32,
) -> CycleInput<'a> {
    CycleInput {
        cycle: percept.cycle,
        play_on: true,
        action: decision.action,
        rule: rule_of(decision, rule_set_version),
        truth: None,
        percept: &percept.attributes,
    }
}

fn rule_of(decision: &touchline_agent::policy::Decision, version: u32) -> Option<RuleRef> {
    let index = decision.explanation.as_ref()?.rule_index?;
    Some(RuleRef {
        rule_set_version: version,
        rule_index: u32::try_from(index).ok()?,
    })
}
