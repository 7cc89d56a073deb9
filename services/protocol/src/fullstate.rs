//! The full state message `(fullstate TIME ...)` rcssserver sends a player each cycle when
//! `server::fullstate_l` / `fullstate_r` is on, in its v14..v17 (e.g. 15) and v18+ (e.g. 19,
//! adds `change_focus` and `focus_point`) forms: the true ball and players, without noise.

// The layout is rcssserver 19.0.0's `FullStateSenderPlayerV8::sendSelf` / `sendScore` /
// `sendBall`, `FullStateSenderPlayerV13::sendPlayer` (protocol 13..17) and
// `FullStateSenderPlayerV18::sendPlayer` (18, 19), written by `SerializerPlayerStdv14` /
// `SerializerPlayerStdv18` (src/fullstatesender.cpp, src/serializerplayerstdv*.cpp).

use crate::error::ParseError;
use crate::lexer::{Cursor, Num};
use crate::see::SeenAction;
use crate::sense_body::{ArmState, CommandCounts, FocusPoint};
use crate::types::{Card, PlayMode, PlayerTypeId, Side, Unum, ViewQuality, ViewWidth};
use std::fmt;

/// A `fullstate` message.
///
/// Positions, velocities and body directions are **global and never mirrored**, whatever
/// side the receiving player plays on; only the score is ordered from the receiver's point
/// of view (own goals first). The server writes the sections in a fixed order: `pmode`,
/// `vmode`, `count`, `arm` (the receiver's own), `score`, then the ball and every enabled
/// player, the receiver included. Unknown header sections are skipped (forward
/// compatibility); a missing known one is an error.
#[derive(Debug, Clone, PartialEq)]
pub struct FullState {
    /// Simulation cycle.
    pub cycle: u32,
    /// Play mode as the full state names it.
    pub play_mode: FullStatePlayMode,
    /// The receiver's view quality.
    pub view_quality: ViewQuality,
    /// The receiver's view width.
    pub view_width: ViewWidth,
    /// The receiver's cumulative command counts (`change_focus` from v18 on).
    pub counts: CommandCounts,
    /// The receiver's pointing arm; the target direction is in whole degrees relative to
    /// the head, as in `sense_body`.
    pub arm: ArmState,
    /// The receiver's team's goals.
    pub our_score: u32,
    /// The opponents' goals.
    pub opp_score: u32,
    /// The ball.
    pub ball: FullStateBall,
    /// Every enabled player in the server's order (left team, then right, by connection).
    pub players: Vec<FullStatePlayer>,
}

/// The `pmode` of a full state: a play mode, or the name the full state alone uses while a
/// goalie holds the ball.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FullStatePlayMode {
    /// A play mode by its usual name.
    Mode(PlayMode),
    /// `goalie_catch_ball_l` / `_r`: the server is in `free_kick_l` / `_r` and that side's
    /// goalie holds the ball.
    GoalieCatchBall(Side),
}

impl FullStatePlayMode {
    /// The server's play mode (a goalie catch is its side's free kick).
    pub fn play_mode(self) -> PlayMode {
        match self {
            FullStatePlayMode::Mode(m) => m,
            FullStatePlayMode::GoalieCatchBall(side) => PlayMode::FreeKick(side),
        }
    }

    /// Parses a wire name such as `play_on` or `goalie_catch_ball_r`.
    pub fn from_wire(word: &[u8]) -> Option<FullStatePlayMode> {
        if let Some(side) = word.strip_prefix(b"goalie_catch_ball_") {
            return Side::from_letter(side).map(FullStatePlayMode::GoalieCatchBall);
        }
        PlayMode::from_wire(word).map(FullStatePlayMode::Mode)
    }
}

impl fmt::Display for FullStatePlayMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FullStatePlayMode::Mode(m) => write!(f, "{m}"),
            FullStatePlayMode::GoalieCatchBall(side) => write!(f, "goalie_catch_ball_{side}"),
        }
    }
}

/// The ball of a full state, `((b) X Y VX VY)`, global.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FullStateBall {
    /// Global x.
    pub x_m: f64,
    /// Global y.
    pub y_m: f64,
    /// Global velocity x.
    pub vx_m_per_cycle: f64,
    /// Global velocity y.
    pub vy_m_per_cycle: f64,
}

/// A player of a full state: `((p SIDE UNUM [g] TYPE) X Y VX VY BODY NECK [ARM_DIST ARM_DIR]
/// [(focus_point DIST DIR)] (stamina S E R C) [t|k|f] [y|r])`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullStatePlayer {
    /// The player's side.
    pub side: Side,
    /// Uniform number.
    pub unum: Unum,
    /// The player is its team's goalie.
    pub goalie: bool,
    /// Heterogeneous player type.
    pub player_type: PlayerTypeId,
    /// Global x.
    pub x_m: f64,
    /// Global y.
    pub y_m: f64,
    /// Global velocity x.
    pub vx_m_per_cycle: f64,
    /// Global velocity y.
    pub vy_m_per_cycle: f64,
    /// Global body direction (not rounded, unlike in a `see`).
    pub body_dir_deg: f64,
    /// Neck angle relative to the body.
    pub neck_deg: f64,
    /// Where the arm points, while it points.
    pub pointing: Option<ArmPointing>,
    /// v18+ focus point.
    pub focus_point: Option<FocusPoint>,
    /// Stamina.
    pub stamina: f64,
    /// Effort factor.
    pub effort: f64,
    /// Recovery factor.
    pub recovery: f64,
    /// Remaining stamina capacity of the half.
    pub stamina_capacity: f64,
    /// Tackling (`t`), kicked this cycle (`k`) or frozen after being charged with a foul
    /// (`f`); the server writes at most one, in that priority.
    pub action: Option<SeenAction>,
    /// Card (`y` / `r`).
    pub card: Option<Card>,
}

/// A pointing arm in a full state's player entry.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArmPointing {
    /// Distance from the player to the pointed-at point.
    pub dist_m: f64,
    /// Direction of the pointed-at point relative to the player's head (body + neck), in
    /// **radians**: the server writes the raw `atan2` here, unlike every other angle of the
    /// protocol (the receiver's own `(arm (target ...))` has the same direction in degrees).
    pub dir_rad: f64,
}

impl ArmPointing {
    /// [`ArmPointing::dir_rad`] in degrees.
    pub fn dir_deg(&self) -> f64 {
        self.dir_rad.to_degrees()
    }
}

/// Reads `(name VALUE)` where VALUE is one unsigned integer.
fn sub_uint(c: &mut Cursor<'_>, word: &[u8], what: &'static str) -> Result<u32, ParseError> {
    c.open(what)?;
    c.keyword(word, what)?;
    let v = c.uint("a non-negative integer")?;
    c.close("`)`")?;
    Ok(v)
}

fn read_counts(c: &mut Cursor<'_>) -> Result<CommandCounts, ParseError> {
    // Order of SerializerPlayerStdv8/v18::serializeFSCounts; not the sense_body order.
    let mut counts = CommandCounts {
        kick: c.uint("a kick count")?,
        dash: c.uint("a dash count")?,
        turn: c.uint("a turn count")?,
        catch: c.uint("a catch count")?,
        moves: c.uint("a move count")?,
        turn_neck: c.uint("a turn_neck count")?,
        change_view: c.uint("a change_view count")?,
        say: c.uint("a say count")?,
        change_focus: None,
    };
    if c.peek() != Some(b')') {
        counts.change_focus = Some(c.uint("a change_focus count or `)`")?);
    }
    Ok(counts)
}

fn read_arm(c: &mut Cursor<'_>) -> Result<ArmState, ParseError> {
    let movable_cycles = sub_uint(c, b"movable", "`(movable N)`")?;
    let expires_cycles = sub_uint(c, b"expires", "`(expires N)`")?;
    c.open("`(target DIST DIR)`")?;
    c.keyword(b"target", "`target`")?;
    let target_dist_m = c.number("an arm target distance")?;
    let target_dir_deg = c.number("an arm target direction")?;
    c.close("`)`")?;
    Ok(ArmState {
        movable_cycles,
        expires_cycles,
        target_dist_m,
        target_dir_deg,
        count: sub_uint(c, b"count", "`(count N)`")?,
    })
}

/// Reads a player entry after its outer `(`, up to and including its closing `)`.
fn read_player(c: &mut Cursor<'_>) -> Result<FullStatePlayer, ParseError> {
    c.open("`(p SIDE UNUM [g] TYPE)`")?;
    c.keyword(b"p", "`p` (a player)")?;
    let side = Side::read(c)?;
    let unum = Unum::read(c)?;
    let goalie = c.try_keyword(b"g");
    let player_type = PlayerTypeId(c.uint("a player type id")?);
    c.close("`)` after the player type")?;
    let x_m = c.number("a player x")?;
    let y_m = c.number("a player y")?;
    let vx_m_per_cycle = c.number("a player velocity x")?;
    let vy_m_per_cycle = c.number("a player velocity y")?;
    let body_dir_deg = c.number("a body direction")?;
    let neck_deg = c.number("a neck angle")?;
    let pointing = match c.try_number() {
        Some(dist_m) => Some(ArmPointing {
            dist_m,
            dir_rad: c.number("an arm direction (radians)")?,
        }),
        None => None,
    };
    c.open("`(focus_point DIST DIR)` or `(stamina S E R C)`")?;
    let mut focus_point = None;
    if c.try_keyword(b"focus_point") {
        focus_point = Some(FocusPoint {
            dist_m: c.number("a focus distance")?,
            dir_deg: c.number("a focus direction")?,
        });
        c.close("`)` after the focus point")?;
        c.open("`(stamina S E R C)`")?;
    }
    c.keyword(b"stamina", "`stamina`")?;
    let stamina = c.number("stamina")?;
    let effort = c.number("effort")?;
    let recovery = c.number("recovery")?;
    let stamina_capacity = c.number("stamina capacity")?;
    c.close("`)` after the stamina capacity")?;
    let action = if c.try_keyword(b"t") {
        Some(SeenAction::Tackle)
    } else if c.try_keyword(b"k") {
        Some(SeenAction::Kick)
    } else if c.try_keyword(b"f") {
        Some(SeenAction::Foul)
    } else {
        None
    };
    let card = if c.try_keyword(b"y") {
        Some(Card::Yellow)
    } else if c.try_keyword(b"r") {
        Some(Card::Red)
    } else {
        None
    };
    c.close("`)` closing a player (after `t|k|f`, `y|r`)")?;
    Ok(FullStatePlayer {
        side,
        unum,
        goalie,
        player_type,
        x_m,
        y_m,
        vx_m_per_cycle,
        vy_m_per_cycle,
        body_dir_deg,
        neck_deg,
        pointing,
        focus_point,
        stamina,
        effort,
        recovery,
        stamina_capacity,
        action,
        card,
    })
}

impl FullState {
    /// Parses a `(fullstate ...)` message.
    pub fn parse(input: &[u8]) -> Result<FullState, ParseError> {
        let mut c = Cursor::new(input);
        c.open("`(fullstate`")?;
        c.keyword(b"fullstate", "`fullstate`")?;
        let fs = FullState::read_body(&mut c)?;
        c.finish()?;
        Ok(fs)
    }

    /// Reads `TIME sections... ball players... )` after the head word.
    pub(crate) fn read_body(c: &mut Cursor<'_>) -> Result<FullState, ParseError> {
        let cycle = c.uint("a cycle number")?;
        let mut play_mode = None;
        let mut view = None;
        let mut counts = None;
        let mut arm = None;
        let mut score = None;
        // The header sections end where the first object, `((b) ...`, begins; its outer
        // `(` is consumed here.
        let ball_at = loop {
            let at = c.pos();
            c.open("`(` of a fullstate section or of the ball")?;
            if c.peek() == Some(b'(') {
                break at;
            }
            match c.atom("a fullstate section name")? {
                b"pmode" => {
                    const WHAT: &str = "a play mode name";
                    let s = c.pos();
                    let word = c.atom(WHAT)?;
                    play_mode =
                        Some(FullStatePlayMode::from_wire(word).ok_or_else(|| c.err_at(s, WHAT))?);
                }
                b"vmode" => view = Some((ViewQuality::read(c)?, ViewWidth::read(c)?)),
                b"count" => counts = Some(read_counts(c)?),
                b"arm" => arm = Some(read_arm(c)?),
                b"score" => {
                    score = Some((c.uint("own score")?, c.uint("opponent score")?));
                }
                _ => {
                    // A section a newer server added: skip it.
                    while !c.at_end() && c.peek() != Some(b')') {
                        c.skip_element("a value")?;
                    }
                }
            }
            c.close("`)` closing a fullstate section")?;
        };
        let (Some(play_mode), Some((view_quality, view_width)), Some(counts), Some(arm)) =
            (play_mode, view, counts, arm)
        else {
            return Err(c.err_at(
                ball_at,
                "the `(pmode ..)`, `(vmode ..)`, `(count ..)` and `(arm ..)` sections before the ball",
            ));
        };
        let Some((our_score, opp_score)) = score else {
            return Err(c.err_at(ball_at, "a `(score OWN OPP)` section before the ball"));
        };
        c.open("`(b)`")?;
        c.keyword(b"b", "`b` (the ball comes first)")?;
        c.close("`)` after `b`")?;
        let ball = FullStateBall {
            x_m: c.number("a ball x")?,
            y_m: c.number("a ball y")?,
            vx_m_per_cycle: c.number("a ball velocity x")?,
            vy_m_per_cycle: c.number("a ball velocity y")?,
        };
        c.close("`)` closing the ball")?;
        let mut players = Vec::new();
        while !c.try_close() {
            c.open("`(` of a player or `)`")?;
            players.push(read_player(c)?);
        }
        Ok(FullState {
            cycle,
            play_mode,
            view_quality,
            view_width,
            counts,
            arm,
            our_score,
            opp_score,
            ball,
            players,
        })
    }
}

impl fmt::Display for FullState {
    /// Writes the server's v19 layout (v15 when `change_focus` and `focus_point` are absent).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let k = &self.counts;
        write!(
            f,
            "(fullstate {} (pmode {}) (vmode {} {}) (count {} {} {} {} {} {} {} {}",
            self.cycle,
            self.play_mode,
            self.view_quality.word(),
            self.view_width.word(),
            k.kick,
            k.dash,
            k.turn,
            k.catch,
            k.moves,
            k.turn_neck,
            k.change_view,
            k.say
        )?;
        if let Some(n) = k.change_focus {
            write!(f, " {n}")?;
        }
        let a = &self.arm;
        write!(
            f,
            ") (arm (movable {}) (expires {}) (target {} {}) (count {})) (score {} {})",
            a.movable_cycles,
            a.expires_cycles,
            Num(a.target_dist_m),
            Num(a.target_dir_deg),
            a.count,
            self.our_score,
            self.opp_score
        )?;
        let b = &self.ball;
        write!(
            f,
            " ((b) {} {} {} {})",
            Num(b.x_m),
            Num(b.y_m),
            Num(b.vx_m_per_cycle),
            Num(b.vy_m_per_cycle)
        )?;
        for p in &self.players {
            write!(f, " ((p {} {}", p.side, p.unum)?;
            if p.goalie {
                f.write_str(" g")?;
            }
            write!(
                f,
                " {}) {} {} {} {} {} {}",
                p.player_type,
                Num(p.x_m),
                Num(p.y_m),
                Num(p.vx_m_per_cycle),
                Num(p.vy_m_per_cycle),
                Num(p.body_dir_deg),
                Num(p.neck_deg)
            )?;
            if let Some(arm) = p.pointing {
                write!(f, " {} {}", Num(arm.dist_m), Num(arm.dir_rad))?;
            }
            if let Some(fp) = p.focus_point {
                write!(f, " (focus_point {} {})", Num(fp.dist_m), Num(fp.dir_deg))?;
            }
            write!(
                f,
                " (stamina {} {} {} {})",
                Num(p.stamina),
                Num(p.effort),
                Num(p.recovery),
                Num(p.stamina_capacity)
            )?;
            match p.action {
                Some(SeenAction::Tackle) => f.write_str(" t")?,
                Some(SeenAction::Kick) => f.write_str(" k")?,
                Some(SeenAction::Foul) => f.write_str(" f")?,
                None => {}
            }
            match p.card {
                Some(Card::Yellow) => f.write_str(" y")?,
                Some(Card::Red) => f.write_str(" r")?,
                None => {}
            }
            f.write_str(")")?;
        }
        f.write_str(")")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = "(fullstate 0 (pmode before_kick_off) (vmode high normal) (count 0 0 0 0 0 0 0 0 0) (arm (movable 0) (expires 0) (target 0 0) (count 0)) (score 0 0) ((b) 0 0 0 0))";

    #[test]
    fn a_fullstate_without_players_parses_and_formats_back() {
        let fs = FullState::parse(MINIMAL.as_bytes()).unwrap();
        assert_eq!(
            fs.play_mode,
            FullStatePlayMode::Mode(PlayMode::BeforeKickOff)
        );
        assert_eq!(fs.counts.change_focus, Some(0));
        assert!(fs.players.is_empty());
        assert_eq!(fs.to_string(), MINIMAL);
    }

    #[test]
    fn goalie_catch_ball_is_its_sides_free_kick() {
        let m = FullStatePlayMode::from_wire(b"goalie_catch_ball_r").unwrap();
        assert_eq!(m, FullStatePlayMode::GoalieCatchBall(Side::Right));
        assert_eq!(m.play_mode(), PlayMode::FreeKick(Side::Right));
        assert_eq!(m.to_string(), "goalie_catch_ball_r");
        assert_eq!(FullStatePlayMode::from_wire(b"goalie_catch_ball_x"), None);
        assert_eq!(FullStatePlayMode::from_wire(b"goalie_catch_ball"), None);
    }

    #[test]
    fn unknown_header_sections_are_skipped() {
        let text = MINIMAL.replace("(score 0 0)", "(score 0 0) (new_thing 1 (x 2))");
        let fs = FullState::parse(text.as_bytes()).unwrap();
        assert_eq!(fs.to_string(), MINIMAL);
    }

    #[test]
    fn a_red_card_and_a_tackle_are_read() {
        let text = MINIMAL.replace(
            "0 0 0 0))",
            "0 0 0 0) ((p r 4 2) 1 2 0 0 90 0 (stamina 1 1 1 1) t r))",
        );
        let fs = FullState::parse(text.as_bytes()).unwrap();
        assert_eq!(fs.players[0].action, Some(SeenAction::Tackle));
        assert_eq!(fs.players[0].card, Some(Card::Red));
        assert_eq!(fs.players[0].focus_point, None);
        assert_eq!(fs.to_string(), text);
    }
}
