//! The server's `.rcg` game log (`server::game_logging`): what rcssserver 19 writes to
//! `game_log_dir` as the game runs, text version 6 (`touchline_protocol::write_rcg`'s lines):
//! the parameter lines, `playmode` and `team` when they change, a `show` per cycle outside
//! `before_kick_off`, and the result message at the end. With `game_log_fixed` the file is
//! `NAME.rcg`; otherwise it is renamed at the end as rcssserver names it,
//! `YYYYmmddHHMMSS-LEFT_SL-vs-RIGHT_SR.rcg`.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::PathBuf;
use touchline_protocol as proto;
use touchline_protocol::{RcgBall, RcgLine, RcgPlayer, RcgShow};
use touchline_sim as sim;

/// Where and how the log is written.
#[derive(Debug, Clone, PartialEq)]
pub struct GameLogConfig {
    /// `game_log_dir`.
    pub dir: PathBuf,
    /// `game_log_fixed_name` when `game_log_fixed` is on; `None`: a dated name at the end.
    pub fixed_name: Option<String>,
    /// `server::text_logging`: also the `.rcl` text log beside it (every command received,
    /// `T,S<TAB>Recv TEAM_UNUM: COMMAND`, and the referee's messages), named as the `.rcg`.
    pub text_log: bool,
}

/// What a team line says: names, score, the shoot-out's score.
type TeamLine = (String, String, u32, u32, Option<[u32; 4]>);

/// An open `.rcl` text log.
struct TextLog {
    out: BufWriter<File>,
    path: PathBuf,
    failed: bool,
}

/// An open game log.
pub(crate) struct GameLog {
    text: Option<TextLog>,
    out: BufWriter<File>,
    path: PathBuf,
    dated: Option<PathBuf>,
    mode: Option<String>,
    team: Option<TeamLine>,
    last_time: u32,
    failed: bool,
}

fn state_bits(p: &sim::Player) -> u32 {
    let f = &p.flags;
    let mut s = proto::STATE_STAND;
    for (on, bit) in [
        (p.is_goalie(), proto::STATE_GOALIE),
        (f.kick, proto::STATE_KICK),
        (f.kick_fault, 0x4),
        (f.catch, 0x10),
        (f.catch_fault, 0x20),
        (f.ball_collision, 0x400),
        (f.player_collision, 0x800),
        (f.tackle, 0x1000),
        (f.tackle_fault, 0x2000),
        (f.post_collision, 0x10000),
    ] {
        if on {
            s |= bit;
        }
    }
    s
}

impl GameLog {
    /// Creates the file and writes the header (`ULG6` and the parameter lines).
    pub(crate) fn create(config: &GameLogConfig, params: &[String]) -> std::io::Result<GameLog> {
        std::fs::create_dir_all(&config.dir)?;
        let (path, dated) = match &config.fixed_name {
            Some(name) => (config.dir.join(format!("{name}.rcg")), None),
            None => (config.dir.join("incomplete.rcg"), Some(config.dir.clone())),
        };
        let mut out = BufWriter::new(File::create(&path)?);
        writeln!(out, "{}", proto::RCG_HEADER)?;
        for p in params {
            writeln!(out, "{p}")?;
        }
        let text = if config.text_log {
            let path = path.with_extension("rcl");
            Some(TextLog {
                out: BufWriter::new(File::create(&path)?),
                path,
                failed: false,
            })
        } else {
            None
        };
        Ok(GameLog {
            text,
            out,
            path,
            dated,
            mode: None,
            team: None,
            last_time: 0,
            failed: false,
        })
    }

    fn write(&mut self, line: &RcgLine) {
        if self.failed {
            return;
        }
        if let Err(e) = writeln!(self.out, "{line}") {
            tracing::error!(path = %self.path.display(), error = %e, "the game log stopped: writing failed");
            self.failed = true;
        }
    }

    /// The lines of one step: play mode and team when they changed, then `show`, the step's
    /// [`show_of`] (nothing in `before_kick_off`, as rcssserver logs nothing then).
    pub(crate) fn step(
        &mut self,
        world: &sim::World,
        teams: &[Option<proto::TeamName>; 2],
        show: RcgShow,
    ) {
        let mode = world.play_mode();
        if mode == sim::PlayMode::BeforeKickOff {
            return;
        }
        let time = world.time();
        self.last_time = time;
        let name = mode.name();
        if self.mode.as_deref() != Some(name.as_str()) {
            self.write(&RcgLine::PlayMode {
                time,
                mode: name.clone(),
            });
            self.mode = Some(name);
        }
        let (left, right) = team_names(teams);
        let score = world.score();
        let team = (left, right, score.left, score.right, penalties_of(world));
        if self.team.as_ref() != Some(&team) {
            self.write(&RcgLine::Team {
                time,
                left: team.0.clone(),
                right: team.1.clone(),
                score_left: team.2,
                score_right: team.3,
                penalties: team.4,
            });
            self.team = Some(team);
        }
        self.write(&RcgLine::Show(show));
    }

    /// Whether the `.rcl` is written beside the `.rcg`.
    pub(crate) fn has_text_log(&self) -> bool {
        self.text.is_some()
    }

    /// One line of the text log: `TIME,STOPPAGE<TAB>TEXT` (`Recv TEAM_3: (dash 100)`,
    /// `Recv Coach: (look)`, `(referee play_on)`).
    pub(crate) fn text_line(&mut self, world: &sim::World, text: &str) {
        let Some(t) = self.text.as_mut().filter(|t| !t.failed) else {
            return;
        };
        if let Err(e) = writeln!(t.out, "{},{}\t{text}", world.time(), world.stoppage()) {
            tracing::error!(path = %t.path.display(), error = %e, "the text log stopped: writing failed");
            t.failed = true;
        }
    }

    /// Ends the log as rcssserver does when it exits: the result message and the team line,
    /// then the dated name when the name is not fixed. `stamp` is `YYYYmmddHHMM` (UTC).
    pub(crate) fn finish(mut self, stamp: &str) {
        if let Some((l, r, sl, sr, penalties)) = self.team.clone() {
            let time = self.last_time;
            self.write(&RcgLine::Msg {
                time,
                board: 1,
                text: format!(
                    "(result {stamp} {})",
                    result_name(&l, sl, &r, sr, penalties)
                ),
            });
            self.write(&RcgLine::Team {
                time,
                left: l,
                right: r,
                score_left: sl,
                score_right: sr,
                penalties,
            });
        }
        if let Err(e) = self.out.flush() {
            tracing::error!(path = %self.path.display(), error = %e, "the game log could not be finished");
            return;
        }
        let mut text_path = None;
        if let Some(mut t) = self.text.take() {
            match t.out.flush() {
                Ok(()) => text_path = Some(t.path),
                Err(e) => {
                    tracing::error!(path = %t.path.display(), error = %e, "the text log could not be finished")
                }
            }
        }
        if let (Some(dir), Some((l, r, sl, sr, pens))) = (&self.dated, &self.team) {
            let base = format!("{stamp}00-{}", result_name(l, *sl, r, *sr, *pens));
            let moves = std::iter::once((self.path.clone(), dir.join(format!("{base}.rcg"))))
                .chain(text_path.map(|p| (p, dir.join(format!("{base}.rcl")))));
            for (from, to) in moves {
                match std::fs::rename(&from, &to) {
                    Ok(()) => tracing::info!(path = %to.display(), "log written"),
                    Err(e) => {
                        tracing::error!(path = %from.display(), error = %e, "the log kept its temporary name")
                    }
                }
            }
        } else {
            tracing::info!(path = %self.path.display(), "game log written");
        }
    }
}

/// `LEFT_SL-vs-RIGHT_SR` as rcssserver's result message and dated log names write it; after a
/// shoot-out of a drawn game each side's penalties scored follow its goals
/// (`HELIOS_A_0_3-vs-HELIOS_B_0_1`, `Logger::closeGameLog`).
fn result_name(l: &str, sl: u32, r: &str, sr: u32, penalties: Option<[u32; 4]>) -> String {
    match penalties {
        Some([ls, lm, rs, rm]) if sl == sr && ls + lm > 0 && rs + rm > 0 => {
            format!("{l}_{sl}_{ls}-vs-{r}_{sr}_{rs}")
        }
        _ => format!("{l}_{sl}-vs-{r}_{sr}"),
    }
}

/// `YYYYmmddHHMM` (UTC) of a Unix time in milliseconds, as rcssserver's result message and
/// dated log names write it.
pub fn rcg_stamp(unix_ms: i64) -> String {
    jiff::Timestamp::from_millisecond(unix_ms).map_or_else(
        |_| "000000000000".to_string(),
        |t| t.strftime("%Y%m%d%H%M").to_string(),
    )
}

/// The penalty shoot-out's score as the team line writes it (left scored, missed, right
/// scored, missed), once a penalty has been taken.
pub(crate) fn penalties_of(world: &sim::World) -> Option<[u32; 4]> {
    world
        .penalty_score()
        .map(|s| [s.left_scored, s.left_missed, s.right_scored, s.right_missed])
        .filter(|p| p.iter().any(|&n| n > 0))
}

/// The teams' names as the logs and monitors write them (`null` for a side nobody took).
pub(crate) fn team_names(teams: &[Option<proto::TeamName>; 2]) -> (String, String) {
    let name = |t: &Option<proto::TeamName>| {
        t.map_or_else(|| "null".to_string(), |t| t.as_str().to_string())
    };
    (name(&teams[0]), name(&teams[1]))
}

/// The `show` of the world's current cycle, every player of both sides in number order (an
/// absent one as rcssserver writes it); `wide_normal` says whose normal view is 120 degrees.
pub(crate) fn show_of(world: &sim::World, wide_normal: impl Fn(sim::PlayerId) -> bool) -> RcgShow {
    let time = world.time();
    let ball = world.ball();
    let mut players = Vec::with_capacity(22);
    for side in [proto::Side::Left, proto::Side::Right] {
        for unum in 1..=11u8 {
            let found = world.players().iter().find(|p| {
                p.id.unum.get() == unum
                    && matches!(
                        (p.id.side, side),
                        (sim::Side::Left, proto::Side::Left)
                            | (sim::Side::Right, proto::Side::Right)
                    )
            });
            let Some(p) = found else {
                players.push(RcgPlayer::absent(side, unum));
                continue;
            };
            let normal = if wide_normal(p.id) { 120.0 } else { 90.0 };
            let c = &p.counts;
            players.push(RcgPlayer {
                player_type: u8::try_from(p.ptype.id).unwrap_or(u8::MAX),
                state: state_bits(p),
                x_m: p.pos.x,
                y_m: p.pos.y,
                vx_m: p.vel.x,
                vy_m: p.vel.y,
                body_deg: p.body_dir_deg,
                neck_deg: p.neck_dir_deg,
                arm_m: p.point_to.map(|t| (t.x, t.y)),
                view_high: p.view_quality == sim::ViewQuality::High,
                view_width_deg: match p.view_width {
                    sim::ViewWidth::Narrow => normal / 2.0,
                    sim::ViewWidth::Normal => normal,
                    sim::ViewWidth::Wide => normal * 2.0,
                },
                focus: (p.focus_dist_m, p.focus_dir_deg),
                attention: p
                    .attention
                    .map(|t| (crate::datagram::proto_side(t.side), t.unum.get())),
                stamina: p.stamina,
                effort: p.effort,
                recovery: p.recovery,
                capacity: p.capacity,
                counts: [
                    c.kick,
                    c.dash,
                    c.turn,
                    c.catch,
                    c.moves,
                    c.turn_neck,
                    c.change_view,
                    c.say,
                    c.tackle,
                    c.point_to,
                    c.attention_to,
                    c.change_focus,
                ],
                ..RcgPlayer::absent(side, unum)
            });
        }
    }
    RcgShow {
        time,
        ball: RcgBall {
            x_m: ball.pos.x,
            y_m: ball.pos.y,
            vx_m: ball.vel.x,
            vy_m: ball.vel.y,
        },
        players,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn result_names_carry_the_shootout_as_rcssservers_do() {
        assert_eq!(result_name("A", 2, "B", 0, None), "A_2-vs-B_0");
        // A real rcssserver 19 log of HELIOS base: 0-0, then 3 of 3 against 1 of 4.
        assert_eq!(
            result_name("HELIOS_A", 0, "HELIOS_B", 0, Some([3, 0, 1, 3])),
            "HELIOS_A_0_3-vs-HELIOS_B_0_1"
        );
    }

    #[test]
    fn stamps_are_rcssservers() {
        assert_eq!(rcg_stamp(0), "197001010000");
        // 2026-12-12 07:02 UTC, the reference log's own result line.
        assert_eq!(rcg_stamp(1_797_058_920_000), "202612120702");
    }
}
