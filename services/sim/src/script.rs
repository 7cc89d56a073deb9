//! Command scripts (`touchline sim script FILE`): the parser, the runner and the CSV rows.
//!
//! The format and its mapping onto the real server's synch mode are those of
//! `shared/reference/sim-script.md`: cycle 0 is the trainer's placement, commands `at N` run in
//! the step that produces cycle N, and row N is the state after step N.

use crate::command::Command;
use crate::geom::Vec2;
use crate::ids::{PlayerId, Side};
use crate::params::NoiseConfig;
use crate::playmode::PlayMode;
use crate::world::{RefereeMode, Role, ViewQuality, ViewWidth, World, WorldConfig};
use std::fmt::Write as _;

/// The CSV header line (without the newline).
pub const CSV_HEADER: &str = "cycle,object,x,y,vx,vy,body_deg,neck_deg,stamina";

/// A script error: the line (1-based) and what was expected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ScriptError {
    /// A line that does not match the form of its keyword.
    #[error("script line {line}: expected `{expected}`, got `{got}`")]
    Syntax {
        /// 1-based line number.
        line: usize,
        /// The expected form.
        expected: &'static str,
        /// The offending line, comment removed.
        got: String,
    },
    /// A well-formed line that contradicts the rest of the script.
    #[error("script line {line}: {reason}")]
    Invalid {
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// The script has no `run CYCLES` line.
    #[error("script: expected one `run CYCLES` line, found none")]
    MissingRun,
}

/// Noise of a script run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ScriptNoise {
    /// Every random source off (`noise off`, the default).
    #[default]
    Off,
    /// The server's noise with a seed (`noise on SEED`).
    On {
        /// Seed of every random stream.
        seed: u64,
    },
}

/// A player's placement (`place SIDE UNUM X Y BODY_DEG`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// The player.
    pub id: PlayerId,
    /// Global position, metres.
    pub pos: Vec2,
    /// Global body direction, degrees.
    pub body_dir_deg: f64,
}

/// One `at CYCLE SIDE UNUM COMMAND` line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Action {
    /// The cycle whose step executes the command (1-based).
    pub cycle: u32,
    /// The sender.
    pub id: PlayerId,
    /// The command.
    pub command: Command,
}

/// A parsed script.
#[derive(Debug, Clone, PartialEq)]
pub struct Script {
    /// Noise on or off.
    pub noise: ScriptNoise,
    /// Referee on or off (default off).
    pub referee: RefereeMode,
    /// Players that connect as goalies.
    pub goalies: Vec<PlayerId>,
    /// Ball position and velocity (default at rest on the centre spot).
    pub ball_pos: Vec2,
    /// Ball velocity, metres per cycle.
    pub ball_vel: Vec2,
    /// Player placements in file order.
    pub placements: Vec<Placement>,
    /// Commands in file order.
    pub actions: Vec<Action>,
    /// Cycles to simulate and record.
    pub cycles: u32,
}

const FORM_NOISE: &str = "noise off` or `noise on SEED";
const FORM_REFEREE: &str = "referee on` or `referee off";
const FORM_GOALIE: &str = "goalie SIDE UNUM";
const FORM_PLACE_BALL: &str = "place ball X Y [VX VY]";
const FORM_PLACE: &str = "place SIDE UNUM X Y BODY_DEG";
const FORM_AT: &str = "at CYCLE SIDE UNUM COMMAND";
const FORM_RUN: &str = "run CYCLES";
const FORM_LINE: &str = "noise`, `referee`, `goalie`, `place`, `at` or `run";
const FORM_COMMAND: &str = "at CYCLE SIDE UNUM COMMAND` with COMMAND one of `dash POWER [DIR]`, `turn MOMENT`, `turn_neck MOMENT`, `kick POWER DIR`, `catch DIR`, `move X Y`, `tackle DIR`, `change_view WIDTH [QUALITY]`, `change_focus DIST DIR`, `pointto DIST DIR`, `pointto off";

/// A decimal number as the script format allows it: `-12.5`, `0`, `33.4` (no exponent, no
/// `inf`/`nan`).
fn decimal(tok: &str) -> Option<f64> {
    let digits = tok.strip_prefix(['-', '+']).unwrap_or(tok);
    let mut parts = digits.splitn(2, '.');
    let int = parts.next().unwrap_or("");
    let frac = parts.next();
    let all_digits = |s: &str| s.bytes().all(|b| b.is_ascii_digit());
    let ok = all_digits(int)
        && frac.is_none_or(all_digits)
        && (!int.is_empty() || frac.is_some_and(|f| !f.is_empty()));
    if ok {
        tok.parse().ok()
    } else {
        None
    }
}

fn side(tok: &str) -> Option<Side> {
    match tok {
        "l" => Some(Side::Left),
        "r" => Some(Side::Right),
        _ => None,
    }
}

fn player_id(side_tok: &str, unum_tok: &str) -> Option<PlayerId> {
    let unum: u8 = unum_tok.parse().ok()?;
    PlayerId::new(side(side_tok)?, unum)
}

fn command(toks: &[&str]) -> Option<Command> {
    let num = |i: usize| toks.get(i).and_then(|t| decimal(t));
    let (name, n) = (*toks.first()?, toks.len());
    Some(match (name, n) {
        ("dash", 2) => Command::Dash {
            power: num(1)?,
            dir_deg: 0.0,
        },
        ("dash", 3) => Command::Dash {
            power: num(1)?,
            dir_deg: num(2)?,
        },
        ("turn", 2) => Command::Turn {
            moment_deg: num(1)?,
        },
        ("turn_neck", 2) => Command::TurnNeck {
            moment_deg: num(1)?,
        },
        ("kick", 3) => Command::Kick {
            power: num(1)?,
            dir_deg: num(2)?,
        },
        ("catch", 2) => Command::Catch { dir_deg: num(1)? },
        ("move", 3) => Command::Move {
            x: num(1)?,
            y: num(2)?,
        },
        ("tackle", 2) => Command::Tackle { dir_deg: num(1)? },
        ("change_view", 2 | 3) => Command::ChangeView {
            width: match toks[1] {
                "narrow" => ViewWidth::Narrow,
                "normal" => ViewWidth::Normal,
                "wide" => ViewWidth::Wide,
                _ => return None,
            },
            quality: match toks.get(2).copied() {
                None | Some("high") => ViewQuality::High,
                Some("low") => ViewQuality::Low,
                Some(_) => return None,
            },
        },
        ("change_focus", 3) => Command::ChangeFocus {
            dist_m: num(1)?,
            dir_deg: num(2)?,
        },
        ("pointto", 2) if toks[1] == "off" => Command::PointToOff,
        ("pointto", 3) => Command::PointTo {
            dist_m: num(1)?,
            dir_deg: num(2)?,
        },
        _ => return None,
    })
}

/// Parses a script; any invalid line is an error naming the line and the expected form.
pub fn parse(text: &str) -> Result<Script, ScriptError> {
    let mut script = Script {
        noise: ScriptNoise::Off,
        referee: RefereeMode::Off,
        goalies: Vec::new(),
        ball_pos: Vec2::ZERO,
        ball_vel: Vec2::ZERO,
        placements: Vec::new(),
        actions: Vec::new(),
        cycles: 0,
    };
    let mut run_line: Option<usize> = None;
    let mut ball_line: Option<usize> = None;
    // Lines of `goalie` and `at` lines, checked once all placements are known.
    let mut refs: Vec<(usize, PlayerId)> = Vec::new();
    let mut at_lines: Vec<(usize, u32)> = Vec::new();
    let mut place_lines: Vec<usize> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let content = raw.split('#').next().unwrap_or("").trim();
        let toks: Vec<&str> = content.split_whitespace().collect();
        if toks.is_empty() {
            continue;
        }
        let syntax = |expected: &'static str| ScriptError::Syntax {
            line,
            expected,
            got: content.to_string(),
        };
        match toks[0] {
            "noise" => {
                script.noise = match toks.as_slice() {
                    ["noise", "off"] => ScriptNoise::Off,
                    ["noise", "on", seed] => ScriptNoise::On {
                        seed: seed.parse().map_err(|_| syntax(FORM_NOISE))?,
                    },
                    _ => return Err(syntax(FORM_NOISE)),
                }
            }
            "referee" => {
                script.referee = match toks.as_slice() {
                    ["referee", "on"] => RefereeMode::On,
                    ["referee", "off"] => RefereeMode::Off,
                    _ => return Err(syntax(FORM_REFEREE)),
                }
            }
            "goalie" => {
                let ["goalie", s, u] = toks.as_slice() else {
                    return Err(syntax(FORM_GOALIE));
                };
                let id = player_id(s, u).ok_or_else(|| syntax(FORM_GOALIE))?;
                if script.goalies.iter().any(|g| g.side == id.side) {
                    return Err(ScriptError::Invalid {
                        line,
                        reason: format!("a second goalie for side {}", id.side.letter()),
                    });
                }
                script.goalies.push(id);
                refs.push((line, id));
            }
            "place" if toks.get(1) == Some(&"ball") => {
                let nums: Option<Vec<f64>> = toks[2..].iter().map(|t| decimal(t)).collect();
                let nums = match nums {
                    Some(v) if v.len() == 2 || v.len() == 4 => v,
                    _ => return Err(syntax(FORM_PLACE_BALL)),
                };
                if let Some(first) = ball_line {
                    return Err(ScriptError::Invalid {
                        line,
                        reason: format!("the ball is already placed on line {first}"),
                    });
                }
                ball_line = Some(line);
                script.ball_pos = Vec2::new(nums[0], nums[1]);
                if nums.len() == 4 {
                    script.ball_vel = Vec2::new(nums[2], nums[3]);
                }
            }
            "place" => {
                let ["place", s, u, x, y, body] = toks.as_slice() else {
                    return Err(syntax(FORM_PLACE));
                };
                let id = player_id(s, u).ok_or_else(|| syntax(FORM_PLACE))?;
                let (Some(x), Some(y), Some(body)) = (decimal(x), decimal(y), decimal(body)) else {
                    return Err(syntax(FORM_PLACE));
                };
                if let Some(k) = script.placements.iter().position(|p| p.id == id) {
                    return Err(ScriptError::Invalid {
                        line,
                        reason: format!("player {id} is already placed on line {}", place_lines[k]),
                    });
                }
                script.placements.push(Placement {
                    id,
                    pos: Vec2::new(x, y),
                    body_dir_deg: body,
                });
                place_lines.push(line);
            }
            "at" => {
                if toks.len() < 5 {
                    return Err(syntax(FORM_AT));
                }
                let cycle: u32 = toks[1].parse().map_err(|_| syntax(FORM_AT))?;
                let id = player_id(toks[2], toks[3]).ok_or_else(|| syntax(FORM_AT))?;
                let command = command(&toks[4..]).ok_or_else(|| syntax(FORM_COMMAND))?;
                if cycle == 0 {
                    return Err(ScriptError::Invalid {
                        line,
                        reason: "commands start at cycle 1 (cycle 0 is the placement)".into(),
                    });
                }
                script.actions.push(Action { cycle, id, command });
                refs.push((line, id));
                at_lines.push((line, cycle));
            }
            "run" => {
                let ["run", n] = toks.as_slice() else {
                    return Err(syntax(FORM_RUN));
                };
                let n: u32 = n.parse().map_err(|_| syntax(FORM_RUN))?;
                if n == 0 {
                    return Err(syntax(FORM_RUN));
                }
                if let Some(first) = run_line {
                    return Err(ScriptError::Invalid {
                        line,
                        reason: format!("a second `run` line (the first is line {first})"),
                    });
                }
                run_line = Some(line);
                script.cycles = n;
            }
            _ => return Err(syntax(FORM_LINE)),
        }
    }
    if run_line.is_none() {
        return Err(ScriptError::MissingRun);
    }
    validate_unums(&script, &place_lines)?;
    for (line, id) in refs {
        if !script.placements.iter().any(|p| p.id == id) {
            return Err(ScriptError::Invalid {
                line,
                reason: format!(
                    "player {id} is not placed (expected a `place {} {} X Y BODY_DEG` line)",
                    id.side.letter(),
                    id.unum
                ),
            });
        }
    }
    for (line, cycle) in at_lines {
        if cycle > script.cycles {
            return Err(ScriptError::Invalid {
                line,
                reason: format!(
                    "cycle {cycle} is after the last cycle {} of `run`",
                    script.cycles
                ),
            });
        }
    }
    Ok(script)
}

/// Unums of each side are 1..n without gaps, and the right side needs a left player (the
/// server numbers players in connection order, left team first).
fn validate_unums(script: &Script, place_lines: &[usize]) -> Result<(), ScriptError> {
    for (k, p) in script.placements.iter().enumerate() {
        let side_has = |u: u8| {
            script
                .placements
                .iter()
                .any(|q| q.id.side == p.id.side && q.id.unum.get() == u)
        };
        if let Some(missing) = (1..p.id.unum.get()).find(|&u| !side_has(u)) {
            return Err(ScriptError::Invalid {
                line: place_lines[k],
                reason: format!(
                    "player {} is placed but {}{missing} is not (unums of a side are 1..n without gaps)",
                    p.id,
                    p.id.side.letter()
                ),
            });
        }
        if p.id.side == Side::Right && !script.placements.iter().any(|q| q.id.side == Side::Left) {
            return Err(ScriptError::Invalid {
                line: place_lines[k],
                reason: format!(
                    "player {} needs at least one left player (the left team connects first)",
                    p.id
                ),
            });
        }
    }
    Ok(())
}

impl Script {
    /// The world configuration of this script: v19 defaults, type 0 players.
    pub fn world_config(&self) -> WorldConfig {
        let (noise, seed) = match self.noise {
            ScriptNoise::Off => (NoiseConfig::off(), 0),
            ScriptNoise::On { seed } => (NoiseConfig::server(), seed),
        };
        WorldConfig {
            noise,
            seed,
            referee: self.referee,
            ..WorldConfig::default()
        }
    }

    /// The world at cycle 0: players connected, play_on, ball and players placed.
    pub fn initial_world(&self) -> World {
        let mut world = World::new(self.world_config());
        let mut ids: Vec<PlayerId> = self.placements.iter().map(|p| p.id).collect();
        ids.sort();
        for id in ids {
            let role = if self.goalies.contains(&id) {
                Role::Goalie
            } else {
                Role::FieldPlayer
            };
            // Ids are unique and in range: the parser checked them.
            let _ = world.add_player(id, role);
        }
        world.trainer_change_mode(PlayMode::PlayOn);
        world.trainer_move_ball(self.ball_pos, self.ball_vel);
        for p in &self.placements {
            let _ = world.trainer_move_player(p.id, p.pos, Some(p.body_dir_deg), Some(Vec2::ZERO));
        }
        world
    }

    /// Simulates cycles 1..=cycles, calling `after_step(cycle, world)` after each step.
    pub fn run(&self, mut after_step: impl FnMut(u32, &World)) -> World {
        let mut world = self.initial_world();
        let mut actions: Vec<&Action> = self.actions.iter().collect();
        // Stable: commands of one cycle keep their file order.
        actions.sort_by_key(|a| a.cycle);
        let mut next = actions.iter().peekable();
        for cycle in 1..=self.cycles {
            while let Some(a) = next.next_if(|a| a.cycle == cycle) {
                // Every id was checked to be placed.
                let _ = world.apply_command(a.id, &a.command);
            }
            world.step();
            after_step(cycle, &world);
        }
        world
    }

    /// The whole CSV text (header and rows) of this script.
    pub fn csv(&self) -> String {
        let mut out =
            String::with_capacity(64 + self.cycles as usize * 80 * (1 + self.placements.len()));
        out.push_str(CSV_HEADER);
        out.push('\n');
        self.run(|cycle, world| write_csv_rows(cycle, world, &mut out));
        out
    }
}

/// A number with 10 decimals; values that round to zero are written without a sign.
pub fn fmt10(x: f64) -> String {
    let s = format!("{x:.10}");
    if s == "-0.0000000000" {
        "0.0000000000".to_string()
    } else {
        s
    }
}

/// Appends the CSV rows of one cycle: the ball, then the players (left, then right, by unum).
pub fn write_csv_rows(cycle: u32, world: &World, out: &mut String) {
    let b = world.ball();
    let _ = writeln!(
        out,
        "{cycle},ball,{},{},{},{},,,",
        fmt10(b.pos.x),
        fmt10(b.pos.y),
        fmt10(b.vel.x),
        fmt10(b.vel.y)
    );
    for p in world.players() {
        let _ = writeln!(
            out,
            "{cycle},{},{},{},{},{},{},{},{}",
            p.id,
            fmt10(p.pos.x),
            fmt10(p.pos.y),
            fmt10(p.vel.x),
            fmt10(p.vel.y),
            fmt10(p.body_dir_deg),
            fmt10(p.neck_dir_deg),
            fmt10(p.stamina)
        );
    }
}
