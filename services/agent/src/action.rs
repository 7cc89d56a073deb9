//! The paper's discrete actions (§3.2) and how each becomes one rcssserver command.

use std::fmt;
use std::str::FromStr;

/// One of the discrete actions the human interface offered, plus `none`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Action {
    /// Turn the body 10 degrees to the left (counter-clockwise on a +y-left field).
    Turn10,
    /// Turn the body 10 degrees to the right.
    TurnMinus10,
    /// Dash with power 60.
    Dash60,
    /// Dash with power 99.
    Dash99,
    /// Kick with power 60 along the view line.
    Kick60,
    /// Kick with power 99 towards the centre of the opponent goal.
    Kick99,
    /// Send no command this cycle.
    None,
}

impl Action {
    /// Every action, in the order of the data sets' class attribute, then `none`.
    pub const ALL: [Action; 7] = [
        Action::Kick60,
        Action::Kick99,
        Action::Dash60,
        Action::Dash99,
        Action::Turn10,
        Action::TurnMinus10,
        Action::None,
    ];

    /// Degrees the action turns the body counter-clockwise (10 for `turn10`, −10 for
    /// `turnminus10`, 0 for the others), as the player itself counts its turns.
    pub fn turn_ccw_deg(self) -> f64 {
        match self {
            Action::Turn10 => 10.0,
            Action::TurnMinus10 => -10.0,
            _ => 0.0,
        }
    }

    /// The label as written in the data sets and rule files.
    pub fn label(self) -> &'static str {
        match self {
            Action::Turn10 => "turn10",
            Action::TurnMinus10 => "turnminus10",
            Action::Dash60 => "dash60",
            Action::Dash99 => "dash99",
            Action::Kick60 => "kick60",
            Action::Kick99 => "kick99",
            Action::None => "none",
        }
    }
}

impl fmt::Display for Action {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.label())
    }
}

/// An action label that is none of the seven.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown action `{0}`: expected one of turn10, turnminus10, dash60, dash99, kick60, kick99, none")]
pub struct UnknownAction(pub String);

impl FromStr for Action {
    type Err = UnknownAction;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Action::ALL
            .into_iter()
            .find(|a| a.label() == s)
            .ok_or_else(|| UnknownAction(s.to_string()))
    }
}

/// A player command in the server's frame and units, as it goes on the wire.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    /// `(turn MOMENT)`: degrees, positive clockwise on screen (to the right).
    Turn {
        /// The moment sent, degrees (the server divides it by `1 + inertia_moment * speed`).
        moment_deg: f64,
    },
    /// `(dash POWER)`.
    Dash {
        /// Dash power, 0..100.
        power: f64,
    },
    /// `(kick POWER DIR)`.
    Kick {
        /// Kick power, -100..100.
        power: f64,
        /// Direction relative to the body, degrees, positive to the right.
        dir_deg: f64,
    },
}

/// The player state an action's command depends on.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActionContext {
    /// Own speed after decay from the latest `sense_body`, metres per cycle.
    pub speed_per_cycle: f64,
    /// The player type's inertia moment (5.0 for the default type 0).
    pub inertia_moment: f64,
    /// Neck angle relative to the body, server sense, degrees.
    pub neck_deg: f64,
    /// Direction of the opponent goal's centre relative to the body, server sense, degrees.
    pub goal_dir_from_body_deg: f64,
}

/// The server command for `action`, or `None` for [`Action::None`].
///
/// * `turn10` / `turnminus10`: the body should turn exactly 10 degrees counter-clockwise /
///   clockwise in the attack frame. The server frame is mirrored, so counter-clockwise is a
///   negative moment, and the server divides the moment by `1 + inertia_moment * speed`
///   (reference §5.4), so the moment is `∓10 * (1 + inertia_moment * speed)`, clamped to ±180.
///   The server's ±10 % turn noise (`player_rand`) remains.
/// * `dash60` / `dash99`: `(dash 60)` / `(dash 99)` along the body.
/// * `kick60`: `(kick 60 NECK)`, along the view line (body + neck).
/// * `kick99`: `(kick 99 GOAL_DIR)`, towards the opponent goal centre relative to the body.
pub fn to_command(action: Action, ctx: &ActionContext) -> Option<Command> {
    let turn = |deg_ccw: f64| {
        let moment = -deg_ccw * (1.0 + ctx.inertia_moment * ctx.speed_per_cycle);
        Command::Turn {
            moment_deg: moment.clamp(-180.0, 180.0),
        }
    };
    match action {
        Action::Turn10 => Some(turn(10.0)),
        Action::TurnMinus10 => Some(turn(-10.0)),
        Action::Dash60 => Some(Command::Dash { power: 60.0 }),
        Action::Dash99 => Some(Command::Dash { power: 99.0 }),
        Action::Kick60 => Some(Command::Kick {
            power: 60.0,
            dir_deg: ctx.neck_deg,
        }),
        Action::Kick99 => Some(Command::Kick {
            power: 99.0,
            dir_deg: crate::geometry::norm_deg(ctx.goal_dir_from_body_deg),
        }),
        Action::None => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turn10_is_a_negative_moment_scaled_by_speed() {
        let ctx = ActionContext {
            speed_per_cycle: 0.4,
            inertia_moment: 5.0,
            ..ActionContext::default()
        };
        assert_eq!(
            to_command(Action::Turn10, &ctx),
            Some(Command::Turn { moment_deg: -30.0 })
        );
        assert_eq!(
            to_command(Action::TurnMinus10, &ActionContext::default())
                .map(|c| crate::wire::to_player_command(&c).to_string()),
            Some("(turn 10)".to_string())
        );
        assert_eq!(
            to_command(
                Action::Kick99,
                &ActionContext {
                    goal_dir_from_body_deg: -35.25,
                    ..ActionContext::default()
                }
            )
            .map(|c| crate::wire::to_player_command(&c).to_string()),
            Some("(kick 99 -35.25)".to_string())
        );
        assert_eq!("turnminus10".parse::<Action>(), Ok(Action::TurnMinus10));
        assert!("jump".parse::<Action>().is_err());
    }
}
