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

/// The tags an imported session keeps its game's team names in.
const TEAM_TAG_LEFT: &str = "team-l:";
/// See [`TEAM_TAG_LEFT`].
const TEAM_TAG_RIGHT: &str = "team-r:";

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

/// The top-level `(...)` commands of a text (the protocol's own splitter; a malformed rest
/// is left out).
fn each_command(text: &str) -> impl Iterator<Item = &str> {
    touchline_protocol::split_commands(text.as_bytes())
        .map_while(Result::ok)
        .filter_map(|c| std::str::from_utf8(c).ok())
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
                    // A cycle's text may hold several commands (`(turn_neck 10)(dash 60)`).
                    let text = v["command"].as_str().unwrap_or("");
                    if let Some(c) = cycle {
                        commands.extend(each_command(text).filter_map(count_slot).map(|s| (c, s)));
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
    // An imported game keeps its own team names.
    let tagged = |prefix: &str| {
        row.tags
            .iter()
            .find_map(|t| t.strip_prefix(prefix))
            .map(str::to_string)
    };
    let left = tagged(TEAM_TAG_LEFT).unwrap_or_else(|| team_name(Side::Left).to_string());
    let right = tagged(TEAM_TAG_RIGHT).unwrap_or_else(|| team_name(Side::Right).to_string());
    let (left, right) = (left.as_str(), right.as_str());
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
                penalties: None,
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
                touchline_net::rcg_stamp(row.started_at_ms),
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
            penalties: None,
        });
    }
    Ok((write_rcg(&lines), shows))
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
    fn check_command_slots() {
        assert_eq!(count_slot("(turn -10)"), Some(2));
        assert_eq!(count_slot("(kick 99 -35.2)"), Some(0));
        assert_eq!(count_slot("(dash 60)"), Some(1));
        assert_eq!(count_slot(""), None);
        let all: Vec<&str> = each_command("(turn_neck 10)(dash 60)(say \"(x)\")").collect();
        assert_eq!(all, ["(turn_neck 10)", "(dash 60)", "(say \"(x)\")"]);
    }
}

/// One command of an `.rcl` text log: `T,S<TAB>Recv TEAM_UNUM: COMMAND`.
#[derive(Debug, Clone, PartialEq)]
struct RclCommand {
    time: u32,
    stoppage: u32,
    team: String,
    unum: u8,
    command: String,
}

/// Reads the player commands of an `.rcl` (coach, referee and other lines are skipped);
/// an error names the line of a `Recv` line that does not read.
fn parse_rcl(text: &str) -> anyhow::Result<Vec<RclCommand>> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let Some((stamp, rest)) = line.split_once('\t') else {
            continue;
        };
        let Some(rest) = rest.strip_prefix("Recv ") else {
            continue;
        };
        let Some((who, command)) = rest.split_once(": ") else {
            continue;
        };
        let Some((team, unum)) = who.rsplit_once('_') else {
            // `Recv Coach: ...`: not a player.
            continue;
        };
        if unum == "Coach" {
            // `Recv TEAM_Coach: ...`: an online coach.
            continue;
        }
        let bad = |what: &str| anyhow::anyhow!("rcl line {}: {what} in `{line}`", i + 1);
        let (t, s) = stamp
            .split_once(',')
            .ok_or_else(|| bad("expected `TIME,STOPPAGE`"))?;
        out.push(RclCommand {
            time: t.parse().map_err(|_| bad("a time that is not a number"))?,
            stoppage: s
                .parse()
                .map_err(|_| bad("a stoppage count that is not a number"))?,
            team: team.to_string(),
            unum: unum
                .parse::<u8>()
                .ok()
                .filter(|u| (1..=11).contains(u))
                .ok_or_else(|| bad("a uniform number that is not 1..=11"))?,
            command: command.trim().to_string(),
        });
    }
    Ok(out)
}

/// The nearest of the paper's six actions to a command a player sent (`none` for the others:
/// the command text is kept beside it).
fn label_of(command: &str) -> touchline_store::schema::ActionLabel {
    use touchline_protocol::PlayerCommand as C;
    use touchline_store::schema::ActionLabel as L;
    match C::parse(command.as_bytes()) {
        Ok(C::Kick { power, .. }) if power >= 80.0 => L::Kick99,
        Ok(C::Kick { .. }) => L::Kick60,
        Ok(C::Dash { power, .. }) if power >= 80.0 => L::Dash99,
        Ok(C::Dash { power, .. }) if power > 0.0 => L::Dash60,
        // The server's moment is clockwise on screen; turn10 turns the view to the left.
        Ok(C::Turn { moment_deg }) if moment_deg < 0.0 => L::Turn10,
        Ok(C::Turn { moment_deg }) if moment_deg > 0.0 => L::TurnMinus10,
        _ => L::None,
    }
}

/// What `sessions import` stored.
pub struct Imported {
    /// The new session.
    pub row: SessionRow,
    /// Show lines (cycles) stored.
    pub cycles: usize,
    /// Commands of the chosen player found in the `.rcl`.
    pub commands: usize,
    /// Team names, left and right.
    pub teams: (String, String),
}

/// A game log read into memory, with its text log's player commands.
pub struct GameLog {
    lines: Vec<RcgLine>,
    commands: Vec<RclCommand>,
    /// Team names, left and right (`null` for a side nobody played).
    pub teams: (String, String),
    /// The log's file name, for the sessions' policy field.
    name: String,
}

impl GameLog {
    /// Reads `rcg` and, when given, `rcl`; errors name the file and the line.
    pub fn load(rcg_path: &Path, rcl_path: Option<&Path>) -> anyhow::Result<GameLog> {
        let text = crate::cmd::read_capped(rcg_path, RCG_MAX_BYTES, "game log")?;
        let lines = touchline_protocol::parse_rcg(&text)
            .with_context(|| format!("reading {}", rcg_path.display()))?;
        let commands = match rcl_path {
            Some(p) => parse_rcl(&crate::cmd::read_capped(p, RCG_MAX_BYTES, "text log")?)
                .with_context(|| format!("reading {}", p.display()))?,
            None => Vec::new(),
        };
        let mut teams = ("null".to_string(), "null".to_string());
        for l in &lines {
            if let RcgLine::Team { left, right, .. } = l {
                teams = (left.clone(), right.clone());
            }
        }
        let shows = lines
            .iter()
            .filter(|l| matches!(l, RcgLine::Show(_)))
            .count();
        anyhow::ensure!(
            shows > 0,
            "{}: a game log without a single show line",
            rcg_path.display()
        );
        Ok(GameLog {
            lines,
            commands,
            teams,
            name: rcg_path
                .file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
        })
    }

    /// Every player who was in the game at some cycle, left 1..11 then right 1..11.
    pub fn players(&self) -> Vec<(Side, u8)> {
        let mut seen = Vec::new();
        for l in &self.lines {
            if let RcgLine::Show(s) = l {
                for p in s.players.iter().filter(|p| p.state != 0) {
                    if !seen.contains(&(p.side, p.unum)) {
                        seen.push((p.side, p.unum));
                    }
                }
            }
        }
        seen.sort_by_key(|&(side, unum)| (side == Side::Right, unum));
        seen
    }
}

/// Stores a game log as a session of kind `imported`: every show line a cycle of ground
/// truth (numbered in order, since stopped cycles repeat the server's time), play modes as
/// events, one episode with the final score, and the commands of player `controlled` from
/// the `.rcl` as its actions.
pub fn import(
    store: &touchline_store::blocking::Store,
    game: &GameLog,
    controlled: (Side, u8),
) -> anyhow::Result<Imported> {
    import_with(store, game, controlled, &[])
}

/// [`import`], with every other player's commands as `command` events of their cycle and
/// `tags` added (`sim serve --record`: a game of several clients as one session).
pub fn import_with(
    store: &touchline_store::blocking::Store,
    game: &GameLog,
    controlled: (Side, u8),
    tags: &[String],
) -> anyhow::Result<Imported> {
    let all_commands = !tags.is_empty();
    use touchline_store::schema::{
        Action, BallState, CycleRecord, Outcome, Percept, PlayEvent, PlayEventKind, PlayerState,
        SessionKind, Vec2,
    };
    use touchline_store::{EpisodeSummary, SessionMeta};
    let lines = &game.lines;
    let commands = &game.commands;
    let teams = game.teams.clone();
    let shows = lines
        .iter()
        .filter(|l| matches!(l, RcgLine::Show(_)))
        .count();
    let team_of = |side: Side| {
        if side == Side::Left {
            &teams.0
        } else {
            &teams.1
        }
    };
    let store_side = |s: Side| match s {
        Side::Left => touchline_store::schema::Side::Left,
        Side::Right => touchline_store::schema::Side::Right,
    };
    // The player's commands by (time, stoppage), so each cycle finds its own at once.
    let mut mine: std::collections::BTreeMap<(u32, u32), Vec<&RclCommand>> =
        std::collections::BTreeMap::new();
    for c in commands
        .iter()
        .filter(|c| c.unum == controlled.1 && &c.team == team_of(controlled.0))
    {
        mine.entry((c.time, c.stoppage)).or_default().push(c);
    }
    let mut others: std::collections::BTreeMap<(u32, u32), Vec<&RclCommand>> =
        std::collections::BTreeMap::new();
    if all_commands {
        for c in commands
            .iter()
            .filter(|c| !(c.unum == controlled.1 && &c.team == team_of(controlled.0)))
        {
            others.entry((c.time, c.stoppage)).or_default().push(c);
        }
    }
    let mut meta = SessionMeta::new(SessionKind::Imported, "match", 0);
    meta.policy = Some(format!("rcg:{}", game.name));
    meta.server.mode = touchline_store::schema::ServerMode::External;
    meta.controlled = touchline_store::schema::ControlledPlayer {
        side: store_side(controlled.0),
        unum: controlled.1,
    };
    // The game's team names, which an export writes back (`team-l:NAME`, `team-r:NAME`).
    meta.tags = vec![
        "imported".into(),
        format!("{TEAM_TAG_LEFT}{}", teams.0),
        format!("{TEAM_TAG_RIGHT}{}", teams.1),
    ];
    meta.tags.extend(tags.iter().cloned());
    let mut rec = store
        .begin_session(meta)
        .context("beginning the imported session")?;
    let mut mode = String::from("before_kick_off");
    let mut score = (0u32, 0u32);
    let mut cycle = 0u32;
    let mut occurrence = (u32::MAX, 0u32);
    let mut used = 0usize;
    let mut events = Vec::new();
    let mut ended_in_time = false;
    for l in lines {
        match l {
            RcgLine::PlayMode { mode: m, .. } => {
                mode = m.clone();
                ended_in_time |= m == "time_over";
                events.push(m.clone());
            }
            RcgLine::Team {
                score_left,
                score_right,
                ..
            } => score = (*score_left, *score_right),
            RcgLine::Show(show) => {
                // Stopped cycles repeat the time: the k-th show of a time is its stoppage k.
                occurrence = if occurrence.0 == show.time {
                    (show.time, occurrence.1 + 1)
                } else {
                    (show.time, 0)
                };
                let players = show
                    .players
                    .iter()
                    .filter(|p| p.state != 0)
                    .map(|p| PlayerState {
                        side: store_side(p.side),
                        unum: p.unum,
                        goalie: p.state & STATE_GOALIE != 0,
                        pos_m: Vec2 { x: p.x_m, y: p.y_m },
                        vel_m_per_cycle: Vec2 {
                            x: p.vx_m,
                            y: p.vy_m,
                        },
                        body_dir_deg: p.body_deg,
                        neck_dir_deg: p.neck_deg,
                        stamina: p.stamina,
                    })
                    .collect();
                // Nothing is logged in before_kick_off: what the player sent before the first
                // show line goes with the first cycle.
                let sent: Vec<&RclCommand> = if cycle == 0 {
                    mine.range(..=occurrence)
                        .flat_map(|(_, v)| v.iter().copied())
                        .collect()
                } else {
                    mine.get(&occurrence).cloned().unwrap_or_default()
                };
                used += sent.len();
                let heard: Vec<&RclCommand> = if cycle == 0 {
                    others
                        .range(..=occurrence)
                        .flat_map(|(_, v)| v.iter().copied())
                        .collect()
                } else {
                    others.get(&occurrence).cloned().unwrap_or_default()
                };
                // The body command of the cycle names the action; the rest stay in the text.
                let body = sent
                    .iter()
                    .find(|c| {
                        !matches!(
                            label_of(&c.command),
                            touchline_store::schema::ActionLabel::None
                        )
                    })
                    .or(sent.first());
                let record = CycleRecord {
                    cycle,
                    world: Some(WorldState {
                        cycle,
                        play_mode: mode.clone(),
                        score_left: score.0,
                        score_right: score.1,
                        ball: BallState {
                            pos_m: Vec2 {
                                x: show.ball.x_m,
                                y: show.ball.y_m,
                            },
                            vel_m_per_cycle: Vec2 {
                                x: show.ball.vx_m,
                                y: show.ball.vy_m,
                            },
                        },
                        players,
                    }),
                    percept: Percept {
                        cycle,
                        ..Percept::default()
                    },
                    action: Action {
                        cycle,
                        label: body.map_or(touchline_store::schema::ActionLabel::None, |c| {
                            label_of(&c.command)
                        }),
                        command: sent
                            .iter()
                            .map(|c| c.command.as_str())
                            .collect::<Vec<_>>()
                            .join(""),
                    },
                    rule: None,
                    events: events
                        .drain(..)
                        .map(|text| PlayEvent {
                            cycle,
                            kind: PlayEventKind::PlayMode,
                            text,
                        })
                        .chain(heard.iter().map(|c| PlayEvent {
                            cycle,
                            kind: PlayEventKind::Command,
                            text: format!("{}_{}: {}", c.team, c.unum, c.command),
                        }))
                        .collect(),
                };
                rec.record_cycle(&record)
                    .with_context(|| format!("recording cycle {cycle}"))?;
                cycle += 1;
            }
            _ => {}
        }
    }
    let (goals_for, goals_against) = if controlled.0 == Side::Left {
        score
    } else {
        (score.1, score.0)
    };
    let outcome = if !ended_in_time {
        Outcome::Aborted
    } else {
        match goals_for.cmp(&goals_against) {
            std::cmp::Ordering::Greater => Outcome::Win,
            std::cmp::Ordering::Equal => Outcome::Draw,
            std::cmp::Ordering::Less => Outcome::Loss,
        }
    };
    rec.end_episode(EpisodeSummary {
        outcome,
        goals_for,
        goals_against,
    })
    .context("ending the imported game's episode")?;
    let row = rec
        .finish(Some(outcome))
        .context("finishing the imported session")?;
    Ok(Imported {
        row,
        cycles: shows,
        commands: used,
        teams,
    })
}

/// The largest game or text log `sessions import` reads (a full rcssserver game's `.rcg` is
/// ~60 MB).
pub const RCG_MAX_BYTES: u64 = 1 << 30;
