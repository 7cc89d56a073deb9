//! Every conversion between the pure crates' types and the store's recorded ones, in one
//! place: the embedded recorder, the UDP agent's recorder and the game-log import and export
//! all call these, so a session records the same labels and outcomes whichever path played it.

use touchline_agent::action::Action as AgentAction;
use touchline_agent::runner::{EpisodeOutcome, EpisodeResult};
use touchline_sim::{Side, Vec2};
use touchline_store::schema::{self, ActionLabel, Outcome};

/// The store's side of a simulator (and agent) side.
pub fn store_side(s: Side) -> schema::Side {
    match s {
        Side::Left => schema::Side::Left,
        Side::Right => schema::Side::Right,
    }
}

/// The store's vector of a simulator one (same frame, metres).
pub fn store_vec(v: Vec2) -> schema::Vec2 {
    schema::Vec2 { x: v.x, y: v.y }
}

/// The simulator's vector of a recorded one.
pub fn sim_vec(v: schema::Vec2) -> Vec2 {
    Vec2::new(v.x, v.y)
}

/// The agent action of a recorded label.
pub fn agent_action(label: ActionLabel) -> AgentAction {
    match label {
        ActionLabel::Turn10 => AgentAction::Turn10,
        ActionLabel::TurnMinus10 => AgentAction::TurnMinus10,
        ActionLabel::Dash60 => AgentAction::Dash60,
        ActionLabel::Dash99 => AgentAction::Dash99,
        ActionLabel::Kick60 => AgentAction::Kick60,
        ActionLabel::Kick99 => AgentAction::Kick99,
        ActionLabel::None => AgentAction::None,
    }
}

/// The store's label of an agent action.
pub fn action_label(a: AgentAction) -> ActionLabel {
    match a {
        AgentAction::Turn10 => ActionLabel::Turn10,
        AgentAction::TurnMinus10 => ActionLabel::TurnMinus10,
        AgentAction::Dash60 => ActionLabel::Dash60,
        AgentAction::Dash99 => ActionLabel::Dash99,
        AgentAction::Kick60 => ActionLabel::Kick60,
        AgentAction::Kick99 => ActionLabel::Kick99,
        AgentAction::None => ActionLabel::None,
    }
}

/// The store's outcome of an episode: a match at full time is a win, a draw or a loss by
/// its score.
pub fn outcome_of(o: &EpisodeOutcome) -> Outcome {
    match o.result {
        EpisodeResult::Goal => Outcome::Goal,
        EpisodeResult::Conceded | EpisodeResult::Out => Outcome::BallLost,
        EpisodeResult::Timeout => Outcome::Timeout,
        EpisodeResult::FullTime => match o.goals_for.cmp(&o.goals_against) {
            std::cmp::Ordering::Greater => Outcome::Win,
            std::cmp::Ordering::Equal => Outcome::Draw,
            std::cmp::Ordering::Less => Outcome::Loss,
        },
    }
}
