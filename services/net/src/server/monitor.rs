//! Monitors (rcssmonitor, soccerwindow2): a client that sends `(dispinit version N)` (N 3 to
//! 5, rcssserver's text protocols) to the player port gets the parameter messages, the play
//! mode and the score, then every cycle rcssserver's monitor `show`: the `.rcg` show with the
//! play mode's number and the score after the time (`DispSenderMonitorV3::sendShow`,
//! `SerializerMonitorStdv3` in rcssserver 19). `(dispstart)` kicks off, `(dispbye)` leaves.

use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use touchline_protocol::RcgShow;

/// rcssserver's play modes in the order of its `PlayMode` enum (`types.h`,
/// `PLAYMODE_STRINGS`): a monitor show carries the index as `(pm N)`.
const PLAYMODE_NAMES: [&str; 52] = [
    "",
    "before_kick_off",
    "time_over",
    "play_on",
    "kick_off_l",
    "kick_off_r",
    "kick_in_l",
    "kick_in_r",
    "free_kick_l",
    "free_kick_r",
    "corner_kick_l",
    "corner_kick_r",
    "goal_kick_l",
    "goal_kick_r",
    "goal_l",
    "goal_r",
    "drop_ball",
    "offside_l",
    "offside_r",
    "penalty_kick_l",
    "penalty_kick_r",
    "first_half_over",
    "pause",
    "human_judge",
    "foul_charge_l",
    "foul_charge_r",
    "foul_push_l",
    "foul_push_r",
    "foul_multiple_attack_l",
    "foul_multiple_attack_r",
    "foul_ballout_l",
    "foul_ballout_r",
    "back_pass_l",
    "back_pass_r",
    "free_kick_fault_l",
    "free_kick_fault_r",
    "catch_fault_l",
    "catch_fault_r",
    "indirect_free_kick_l",
    "indirect_free_kick_r",
    "penalty_setup_l",
    "penalty_setup_r",
    "penalty_ready_l",
    "penalty_ready_r",
    "penalty_taken_l",
    "penalty_taken_r",
    "penalty_miss_l",
    "penalty_miss_r",
    "penalty_score_l",
    "penalty_score_r",
    "illegal_defense_l",
    "illegal_defense_r",
];

/// The `(pm N)` number of a play mode name (0, rcssserver's `PM_Null`, for a name it lacks).
pub(crate) fn playmode_id(name: &str) -> usize {
    PLAYMODE_NAMES
        .iter()
        .position(|n| !n.is_empty() && *n == name)
        .unwrap_or(0)
}

/// Monitor ports this server opens at most (rcssserver's `max_monitors` is unlimited by
/// default; a bound keeps a stream of `dispinit`s from opening sockets without end).
pub(crate) const MAX_MONITORS: usize = 8;

/// What a monitor's `dispinit` asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum DispInit {
    /// A text protocol this server speaks (3 to 5).
    Text,
    /// Versions 1 and 2 (binary), JSON (negative) or anything else: refused.
    Unsupported,
}

/// Reads `(dispinit)` / `(dispinit version N)`; `None` when the text is not a dispinit.
pub(crate) fn parse_dispinit(text: &str) -> Option<DispInit> {
    let t = text.trim().trim_end_matches('\0').trim();
    if t == "(dispinit)" {
        // rcssserver's version 1: binary.
        return Some(DispInit::Unsupported);
    }
    let rest = t.strip_prefix("(dispinit")?.trim_start();
    let version = rest
        .strip_prefix("version")?
        .trim()
        .strip_suffix(')')?
        .trim();
    let v: f64 = version.parse().ok()?;
    Some(if (3.0..6.0).contains(&v) {
        DispInit::Text
    } else {
        DispInit::Unsupported
    })
}

/// The monitor `show` of `show`: `(show T (pm N) (tm L R SL SR) ((b) ...) ...)`.
pub(crate) fn monitor_show(
    show: &RcgShow,
    mode: &str,
    teams: (&str, &str),
    score: (u32, u32),
    penalties: Option<[u32; 4]>,
) -> String {
    let text = show.to_string();
    let head = format!("(show {}", show.time);
    let rest = text.strip_prefix(&head).unwrap_or(&text);
    // The shoot-out's score follows once a penalty is taken (`serializeScore`).
    let pens = penalties.map_or_else(String::new, |[a, b, c, d]| format!(" {a} {b} {c} {d}"));
    format!(
        "{head} (pm {}) (tm {} {} {} {}{pens}){rest}",
        playmode_id(mode),
        teams.0,
        teams.1,
        score.0,
        score.1
    )
}

/// A connected monitor.
pub(crate) struct MonitorConn {
    pub(crate) socket: Arc<UdpSocket>,
    pub(crate) peer: SocketAddr,
    pub(crate) connected: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn play_mode_numbers_are_rcssservers() {
        assert_eq!(playmode_id("before_kick_off"), 1);
        assert_eq!(playmode_id("play_on"), 3);
        assert_eq!(playmode_id("goal_r"), 15);
        assert_eq!(playmode_id("indirect_free_kick_l"), 38);
        assert_eq!(playmode_id("illegal_defense_r"), 51);
        assert_eq!(playmode_id("no_such_mode"), 0);
    }

    #[test]
    fn dispinit_versions() {
        assert_eq!(parse_dispinit("(dispinit version 5)"), Some(DispInit::Text));
        assert_eq!(
            parse_dispinit("(dispinit version 4.0)\0"),
            Some(DispInit::Text)
        );
        assert_eq!(
            parse_dispinit("(dispinit version 2)"),
            Some(DispInit::Unsupported)
        );
        assert_eq!(parse_dispinit("(dispinit)"), Some(DispInit::Unsupported));
        assert_eq!(parse_dispinit("(init Team (version 19))"), None);
    }
}
