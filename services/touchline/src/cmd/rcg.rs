//! `touchline sessions export ID --format rcg`: a recorded session as an rcssserver 19 game
//! log (`.rcg`, text version 6), which rcssmonitor, soccerwindow2 and librcsc's log tools read.
//! Ground truth (`/world`) gives the ball and every player each cycle, the play modes and the
//! score; the controlled player's commands (`/action`) give its command counts.

use anyhow::Context as _;
use std::path::Path;
use touchline_agent::scenario::{OPPONENT_TEAM, STRIKER_TEAM};
use touchline_protocol::{
    write_rcg, RcgBall, RcgLine, RcgPlayer, RcgShow, Side, STATE_GOALIE, STATE_KICK, STATE_STAND,
};
use touchline_store::schema::WorldState;
use touchline_store::{for_each_message, ReadMode, SessionRow};

/// The command counts' slots in a show line, by command name.
fn count_slot(command: &str) -> Option<usize> {
    let name = command
        .trim_start_matches('(')
        .split([' ', ')'])
        .next()
        .unwrap_or("");
    Some(match name {
        "kick" => 0,
        "dash" => 1,
        "turn" => 2,
        "catch" => 3,
        "move" => 4,
        "turn_neck" => 5,
        "change_view" => 6,
        "say" => 7,
        "tackle" => 8,
        "pointto" => 9,
        "attentionto" => 10,
        "change_focus" => 11,
        _ => return None,
    })
}

fn side_of(s: touchline_store::schema::Side) -> Side {
    match s {
        touchline_store::schema::Side::Left => Side::Left,
        touchline_store::schema::Side::Right => Side::Right,
    }
}

/// The session's log as text, with the number of show lines.
pub fn session_rcg(row: &SessionRow) -> anyhow::Result<(String, usize)> {
    let mut worlds: Vec<WorldState> = Vec::new();
    // (cycle the command was decided in, count slot) of the controlled player.
    let mut commands: Vec<(u32, usize)> = Vec::new();
    // The last episode's outcome: a match that ended at full time (`win`, `draw`, `loss`)
    // gets the `time_over` rcssserver logs at the end of a game.
    let mut last_outcome: Option<String> = None;
    let path = &row.mcap_path;
    for_each_message(path, ReadMode::for_status(row.status), |m| {
        match m.topic.as_str() {
            "/world" => {
                if let Ok(w) = serde_json::from_slice::<WorldState>(&m.data) {
                    worlds.push(w);
                }
            }
            "/action" => {
                if let Ok(v) = serde_json::from_slice::<serde_json::Value>(&m.data) {
                    let cycle = v["cycle"].as_u64().and_then(|c| u32::try_from(c).ok());
                    let slot = v["command"].as_str().and_then(count_slot);
                    if let (Some(c), Some(s)) = (cycle, slot) {
                        commands.push((c, s));
                    }
                }
            }
            "/episode" => {
                if let Ok(v) = serde_json::from_slice::<serde_json::Value>(&m.data) {
                    last_outcome = v["outcome"].as_str().map(str::to_string);
                }
            }
            _ => {}
        }
        Ok(())
    })
    .with_context(|| format!("reading {}", path.display()))?;
    anyhow::ensure!(
        !worlds.is_empty(),
        "session {} has no ground truth (`/world`) to write a game log from",
        row.id
    );
    let controlled = (side_of(row.controlled.side), row.controlled.unum);
    let team_name = |side: Side| {
        let present = worlds
            .iter()
            .any(|w| w.players.iter().any(|p| side_of(p.side) == side));
        if !present {
            "null"
        } else if side == controlled.0 {
            STRIKER_TEAM
        } else {
            OPPONENT_TEAM
        }
    };
    let (left, right) = (team_name(Side::Left), team_name(Side::Right));
    let mut lines = vec![RcgLine::Header(6)];
    lines.extend(
        touchline_net::param_lines_v19()
            .into_iter()
            .map(RcgLine::Params),
    );
    let mut mode: Option<&str> = None;
    let mut score = None;
    let mut counts = [0u32; 12];
    let mut next_command = 0;
    commands.sort_unstable();
    let mut shows = 0;
    for w in &worlds {
        // A command decided in cycle c acts in the step to c + 1: counted from show c + 1.
        let mut kicked = false;
        while let Some(&(c, slot)) = commands.get(next_command) {
            if c >= w.cycle {
                break;
            }
            counts[slot] += 1;
            kicked |= slot == 0 && c + 1 == w.cycle;
            next_command += 1;
        }
        if mode != Some(w.play_mode.as_str()) {
            lines.push(RcgLine::PlayMode {
                time: w.cycle,
                mode: w.play_mode.clone(),
            });
            mode = Some(w.play_mode.as_str());
        }
        if score != Some((w.score_left, w.score_right)) {
            lines.push(RcgLine::Team {
                time: w.cycle,
                left: left.into(),
                right: right.into(),
                score_left: w.score_left,
                score_right: w.score_right,
            });
            score = Some((w.score_left, w.score_right));
        }
        let mut players = Vec::with_capacity(22);
        for side in Side::ALL {
            for unum in 1..=11u8 {
                let Some(p) = w
                    .players
                    .iter()
                    .find(|p| side_of(p.side) == side && p.unum == unum)
                else {
                    players.push(RcgPlayer::absent(side, unum));
                    continue;
                };
                let me = (side, unum) == controlled;
                let mut state = STATE_STAND;
                if p.goalie {
                    state |= STATE_GOALIE;
                }
                if me && kicked {
                    state |= STATE_KICK;
                }
                players.push(RcgPlayer {
                    state,
                    x_m: p.pos_m.x,
                    y_m: p.pos_m.y,
                    vx_m: p.vel_m_per_cycle.x,
                    vy_m: p.vel_m_per_cycle.y,
                    body_deg: p.body_dir_deg,
                    neck_deg: p.neck_dir_deg,
                    stamina: p.stamina,
                    counts: if me { counts } else { [0; 12] },
                    ..RcgPlayer::absent(side, unum)
                });
            }
        }
        lines.push(RcgLine::Show(RcgShow {
            time: w.cycle,
            ball: RcgBall {
                x_m: w.ball.pos_m.x,
                y_m: w.ball.pos_m.y,
                vx_m: w.ball.vel_m_per_cycle.x,
                vy_m: w.ball.vel_m_per_cycle.y,
            },
            players,
        }));
        shows += 1;
    }
    if let Some(last) = worlds.last() {
        let full_time = row.scenario == "match"
            && matches!(last_outcome.as_deref(), Some("win" | "draw" | "loss"));
        if full_time && mode != Some("time_over") {
            lines.push(RcgLine::PlayMode {
                time: last.cycle,
                mode: "time_over".into(),
            });
        }
        // The result line rcssserver writes when a game ends.
        lines.push(RcgLine::Msg {
            time: last.cycle,
            board: 1,
            text: format!(
                "(result {} {left}_{}-vs-{right}_{})",
                result_stamp(row.started_at_ms),
                last.score_left,
                last.score_right
            ),
        });
        lines.push(RcgLine::Team {
            time: last.cycle,
            left: left.into(),
            right: right.into(),
            score_left: last.score_left,
            score_right: last.score_right,
        });
    }
    Ok((write_rcg(&lines), shows))
}

/// `YYYYmmddHHMM` (UTC) of a Unix ms time, as in rcssserver's result message.
fn result_stamp(ms: i64) -> String {
    let secs = ms.div_euclid(1000);
    let days = secs.div_euclid(86_400);
    let rem = secs.rem_euclid(86_400);
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}{month:02}{day:02}{:02}{:02}",
        rem / 3600,
        (rem % 3600) / 60
    )
}

/// Writes the log to `out` (through a temporary file: `out` is whole or untouched).
pub fn export(row: &SessionRow, out: &Path) -> anyhow::Result<(u64, usize)> {
    let (text, shows) = session_rcg(row)?;
    let tmp = out.with_extension("export-tmp");
    std::fs::write(&tmp, &text).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, out).with_context(|| format!("writing {}", out.display()))?;
    Ok((text.len() as u64, shows))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_result_stamps_and_command_slots() {
        assert_eq!(result_stamp(0), "197001010000");
        // 2026-12-12 07:02 UTC, the reference log's own result line.
        assert_eq!(result_stamp(1_797_058_920_000), "202612120702");
        assert_eq!(count_slot("(turn -10)"), Some(2));
        assert_eq!(count_slot("(kick 99 -35.2)"), Some(0));
        assert_eq!(count_slot("(dash 60)"), Some(1));
        assert_eq!(count_slot(""), None);
    }
}
