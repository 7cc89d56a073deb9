//! Play modes with the server's exact names (`before_kick_off`, `play_on`, `kick_off_l`, ...).

use crate::ids::Side;
use std::fmt;

/// A play mode of rcssserver 19. `AfterGoal(Left)` is the server's `goal_l` (the left team
/// scored); the referee's announcement of it is `goal_l_N` (see [`crate::RefereeEvent`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[allow(missing_docs)]
pub enum PlayMode {
    BeforeKickOff,
    TimeOver,
    PlayOn,
    KickOff(Side),
    KickIn(Side),
    FreeKick(Side),
    CornerKick(Side),
    GoalKick(Side),
    AfterGoal(Side),
    DropBall,
    Offside(Side),
    PenaltyKick(Side),
    FirstHalfOver,
    Pause,
    HumanJudge,
    FoulCharge(Side),
    FoulPush(Side),
    FoulMultipleAttack(Side),
    FoulBallOut(Side),
    BackPass(Side),
    FreeKickFault(Side),
    CatchFault(Side),
    IndirectFreeKick(Side),
    PenaltySetup(Side),
    PenaltyReady(Side),
    PenaltyTaken(Side),
    PenaltyMiss(Side),
    PenaltyScore(Side),
    IllegalDefense(Side),
}

/// How a play mode lets the world move during a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Motion {
    /// `before_kick_off`: nothing moves, velocities and accelerations are zeroed.
    Frozen,
    /// `time_over`: nothing moves at all.
    Halted,
    /// After a goal, offside, fouls...: objects move but the time does not advance.
    Stopped,
    /// Every other mode (play on, set plays, drop ball, penalties, and also pause,
    /// human_judge and first_half_over, which the server's step does not single out):
    /// objects move and the time advances.
    Running,
}

/// Makes a sided mode from its side.
type SidedMode = fn(Side) -> PlayMode;

const SIDED: &[(&str, SidedMode)] = &[
    ("kick_off", PlayMode::KickOff),
    ("kick_in", PlayMode::KickIn),
    ("free_kick", PlayMode::FreeKick),
    ("corner_kick", PlayMode::CornerKick),
    ("goal_kick", PlayMode::GoalKick),
    ("goal", PlayMode::AfterGoal),
    ("offside", PlayMode::Offside),
    ("penalty_kick", PlayMode::PenaltyKick),
    ("foul_charge", PlayMode::FoulCharge),
    ("foul_push", PlayMode::FoulPush),
    ("foul_multiple_attack", PlayMode::FoulMultipleAttack),
    ("foul_ballout", PlayMode::FoulBallOut),
    ("back_pass", PlayMode::BackPass),
    ("free_kick_fault", PlayMode::FreeKickFault),
    ("catch_fault", PlayMode::CatchFault),
    ("indirect_free_kick", PlayMode::IndirectFreeKick),
    ("penalty_setup", PlayMode::PenaltySetup),
    ("penalty_ready", PlayMode::PenaltyReady),
    ("penalty_taken", PlayMode::PenaltyTaken),
    ("penalty_miss", PlayMode::PenaltyMiss),
    ("penalty_score", PlayMode::PenaltyScore),
    ("illegal_defense", PlayMode::IllegalDefense),
];

impl PlayMode {
    /// The side a sided mode belongs to (`kick_in_r` -> Right); `None` for unsided modes.
    pub fn side(self) -> Option<Side> {
        use PlayMode::*;
        match self {
            BeforeKickOff | TimeOver | PlayOn | DropBall | FirstHalfOver | Pause | HumanJudge => {
                None
            }
            KickOff(s)
            | KickIn(s)
            | FreeKick(s)
            | CornerKick(s)
            | GoalKick(s)
            | AfterGoal(s)
            | Offside(s)
            | PenaltyKick(s)
            | FoulCharge(s)
            | FoulPush(s)
            | FoulMultipleAttack(s)
            | FoulBallOut(s)
            | BackPass(s)
            | FreeKickFault(s)
            | CatchFault(s)
            | IndirectFreeKick(s)
            | PenaltySetup(s)
            | PenaltyReady(s)
            | PenaltyTaken(s)
            | PenaltyMiss(s)
            | PenaltyScore(s)
            | IllegalDefense(s) => Some(s),
        }
    }

    fn base_name(self) -> &'static str {
        use PlayMode::*;
        match self {
            BeforeKickOff => "before_kick_off",
            TimeOver => "time_over",
            PlayOn => "play_on",
            DropBall => "drop_ball",
            FirstHalfOver => "first_half_over",
            Pause => "pause",
            HumanJudge => "human_judge",
            KickOff(_) => "kick_off",
            KickIn(_) => "kick_in",
            FreeKick(_) => "free_kick",
            CornerKick(_) => "corner_kick",
            GoalKick(_) => "goal_kick",
            AfterGoal(_) => "goal",
            Offside(_) => "offside",
            PenaltyKick(_) => "penalty_kick",
            FoulCharge(_) => "foul_charge",
            FoulPush(_) => "foul_push",
            FoulMultipleAttack(_) => "foul_multiple_attack",
            FoulBallOut(_) => "foul_ballout",
            BackPass(_) => "back_pass",
            FreeKickFault(_) => "free_kick_fault",
            CatchFault(_) => "catch_fault",
            IndirectFreeKick(_) => "indirect_free_kick",
            PenaltySetup(_) => "penalty_setup",
            PenaltyReady(_) => "penalty_ready",
            PenaltyTaken(_) => "penalty_taken",
            PenaltyMiss(_) => "penalty_miss",
            PenaltyScore(_) => "penalty_score",
            IllegalDefense(_) => "illegal_defense",
        }
    }

    /// The server's name of the mode, e.g. `kick_off_l`, `goal_r`, `play_on`.
    pub fn name(self) -> String {
        match self.side() {
            Some(s) => format!("{}_{}", self.base_name(), s.letter()),
            None => self.base_name().to_string(),
        }
    }

    /// The mode of a server name (`play_on`, `corner_kick_r`, ...), as the trainer's
    /// `(change_mode NAME)` accepts it.
    pub fn from_name(name: &str) -> Option<PlayMode> {
        use PlayMode::*;
        let unsided = [
            BeforeKickOff,
            TimeOver,
            PlayOn,
            DropBall,
            FirstHalfOver,
            Pause,
            HumanJudge,
        ];
        if let Some(m) = unsided.into_iter().find(|m| m.base_name() == name) {
            return Some(m);
        }
        let (base, side) = if let Some(b) = name.strip_suffix("_l") {
            (b, Side::Left)
        } else if let Some(b) = name.strip_suffix("_r") {
            (b, Side::Right)
        } else {
            return None;
        };
        SIDED
            .iter()
            .find(|(n, _)| *n == base)
            .map(|(_, make)| make(side))
    }

    /// How objects and time behave in a step of this mode (rcssserver.md section 5, step 2).
    pub fn motion(self) -> Motion {
        use PlayMode::*;
        match self {
            BeforeKickOff => Motion::Frozen,
            TimeOver => Motion::Halted,
            AfterGoal(_) | Offside(_) | FoulCharge(_) | FoulPush(_) | BackPass(_)
            | FreeKickFault(_) | CatchFault(_) | IllegalDefense(_) => Motion::Stopped,
            _ => Motion::Running,
        }
    }

    /// The penalty shoot-out's modes (rcssserver's `Referee::isPenaltyShootOut`).
    pub fn is_penalty_shootout(self) -> bool {
        use PlayMode::*;
        matches!(
            self,
            PenaltySetup(_) | PenaltyReady(_) | PenaltyTaken(_) | PenaltyMiss(_) | PenaltyScore(_)
        )
    }

    /// Whether a kick in this mode fails (kick fault) whatever the ball's distance.
    pub fn forbids_kick(self) -> bool {
        use PlayMode::*;
        matches!(
            self,
            BeforeKickOff
                | TimeOver
                | AfterGoal(_)
                | Offside(_)
                | FoulCharge(_)
                | FoulPush(_)
                | BackPass(_)
                | FreeKickFault(_)
                | CatchFault(_)
                | IllegalDefense(_)
        )
    }

    /// Set plays that become `play_on` as soon as the ball moves (goal kicks wait until the
    /// ball leaves the penalty area instead).
    pub fn is_set_play(self) -> bool {
        use PlayMode::*;
        matches!(
            self,
            KickOff(_) | KickIn(_) | FreeKick(_) | CornerKick(_) | IndirectFreeKick(_)
        )
    }
}

impl fmt::Display for PlayMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for name in [
            "before_kick_off",
            "play_on",
            "kick_off_l",
            "goal_r",
            "corner_kick_r",
            "free_kick_fault_l",
            "foul_ballout_r",
            "illegal_defense_l",
            "time_over",
        ] {
            let mode = PlayMode::from_name(name).unwrap();
            assert_eq!(mode.name(), name);
        }
        assert_eq!(
            PlayMode::from_name("goal_l"),
            Some(PlayMode::AfterGoal(Side::Left))
        );
        assert_eq!(PlayMode::from_name("kick_off"), None);
        assert_eq!(PlayMode::from_name("nonsense_l"), None);
    }
}
