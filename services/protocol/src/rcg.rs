//! rcssserver's `.rcg` game log in its default text version 6 (`ULG6`, rcssserver 19):
//! writing a game line by line and reading one back. The layout is rcssserver's
//! (`src/serializertext.cpp`, reference §11.1): a `ULG6` header, the `server_param`,
//! `player_param` and `player_type` lines as sent to players, then `(playmode T MODE)` and
//! `(team T L R SL SR)` whenever they change, one `(show T ...)` per cycle with the ball and
//! all 22 players, and `(msg T BOARD "text")`. Positions and velocities are quantised to
//! 1e-4, angles to 1e-3, as the server writes them.

use crate::types::Side;
use std::fmt::{self, Write as _};

/// The first line of a version-6 log.
pub const RCG_HEADER: &str = "ULG6";

/// The ball in a show line, field coordinates (metres, the server's frame).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RcgBall {
    /// Position x, m.
    pub x_m: f64,
    /// Position y, m.
    pub y_m: f64,
    /// Velocity x, m per cycle.
    pub vx_m: f64,
    /// Velocity y, m per cycle.
    pub vy_m: f64,
}

/// One player in a show line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RcgPlayer {
    /// Its side.
    pub side: Side,
    /// Its uniform number, 1..=11.
    pub unum: u8,
    /// Heterogeneous type id.
    pub player_type: u8,
    /// The state bit set (`0x1` connected and standing, `0x8` goalie, ...; 0 = not in the game).
    pub state: u32,
    /// Position x, m.
    pub x_m: f64,
    /// Position y, m.
    pub y_m: f64,
    /// Velocity x, m per cycle.
    pub vx_m: f64,
    /// Velocity y, m per cycle.
    pub vy_m: f64,
    /// Body direction, degrees, global.
    pub body_deg: f64,
    /// Neck angle relative to the body, degrees.
    pub neck_deg: f64,
    /// Where the arm points (x, y), when it does.
    pub arm_m: Option<(f64, f64)>,
    /// View quality high (`h`) or low (`l`).
    pub view_high: bool,
    /// View width, degrees (60, 90, 120, 180).
    pub view_width_deg: f64,
    /// The focus point: distance, m, and direction, degrees (`(fp 0 0)` when unfocused).
    pub focus: (f64, f64),
    /// The player it attends to (`(f l 3)`), when it does.
    pub attention: Option<(Side, u8)>,
    /// Stamina.
    pub stamina: f64,
    /// Effort.
    pub effort: f64,
    /// Recovery.
    pub recovery: f64,
    /// Stamina capacity.
    pub capacity: f64,
    /// Command counts: kick, dash, turn, catch, move, turn_neck, change_view, say, tackle,
    /// pointto, attentionto, change_focus.
    pub counts: [u32; 12],
}

/// State bit: in the game (connected, standing).
pub const STATE_STAND: u32 = 0x1;
/// State bit: kicked this cycle.
pub const STATE_KICK: u32 = 0x2;
/// State bit: a goalie.
pub const STATE_GOALIE: u32 = 0x8;

impl RcgPlayer {
    /// A player who is not in the game, where rcssserver parks one: left players at
    /// (-3·unum, -37), right ones at (3·unum, -37), type 0, state 0.
    pub fn absent(side: Side, unum: u8) -> RcgPlayer {
        let x = 3.0 * f64::from(unum);
        RcgPlayer {
            side,
            unum,
            player_type: 0,
            state: 0,
            x_m: if side == Side::Left { -x } else { x },
            y_m: -37.0,
            vx_m: 0.0,
            vy_m: 0.0,
            body_deg: 0.0,
            neck_deg: 0.0,
            arm_m: None,
            view_high: true,
            view_width_deg: 90.0,
            focus: (0.0, 0.0),
            attention: None,
            stamina: 8000.0,
            effort: 1.0,
            recovery: 1.0,
            capacity: 130_600.0,
            counts: [0; 12],
        }
    }
}

impl RcgPlayer {
    /// Its position, m.
    pub fn position(&self) -> (f64, f64) {
        (self.x_m, self.y_m)
    }
}

/// One cycle's `(show ...)` line.
#[derive(Debug, Clone, PartialEq)]
pub struct RcgShow {
    /// The cycle.
    pub time: u32,
    /// The ball.
    pub ball: RcgBall,
    /// The players, left 1..11 then right 1..11 as the server writes them.
    pub players: Vec<RcgPlayer>,
}

/// One line of a log.
#[derive(Debug, Clone, PartialEq)]
pub enum RcgLine {
    /// `ULG6`.
    Header(u32),
    /// `(server_param ...)`, `(player_param ...)`, `(player_type ...)`, kept as text.
    Params(String),
    /// `(playmode T MODE)`.
    PlayMode {
        /// The cycle.
        time: u32,
        /// The mode's name (`play_on`, `kick_off_l`, ...).
        mode: String,
    },
    /// `(team T LEFT RIGHT SCORE_L SCORE_R ...)`.
    Team {
        /// The cycle.
        time: u32,
        /// Left team name (`null` for none).
        left: String,
        /// Right team name.
        right: String,
        /// Left score.
        score_left: u32,
        /// Right score.
        score_right: u32,
        /// After a penalty shoot-out has begun: left scored, left missed, right scored, right
        /// missed (rcssserver writes them once a penalty has been taken).
        penalties: Option<[u32; 4]>,
    },
    /// `(show T ...)`.
    Show(RcgShow),
    /// `(msg T BOARD "text")`.
    Msg {
        /// The cycle.
        time: u32,
        /// The board number.
        board: u32,
        /// The text, unquoted.
        text: String,
    },
}

/// A line of a log that does not read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("rcg line {line}: {message}")]
pub struct RcgError {
    /// 1-based line number.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

/// A number as the server's text log prints it: C++ streams' default, six significant digits
/// (`%g`: `2394.91`, `124705`, `1.23457e+06`).
struct G6(f64);

impl fmt::Display for G6 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0 + 0.0;
        if !v.is_finite() {
            return f.write_str("0");
        }
        if v == 0.0 {
            return f.write_str("0");
        }
        // The exponent after rounding to six significant digits (9.999995 is 10.0000).
        let sci = format!("{v:.5e}");
        let (mantissa, exp) = sci.split_once('e').unwrap_or((sci.as_str(), "0"));
        let exp: i32 = exp.parse().unwrap_or(0);
        if !(-4..6).contains(&exp) {
            let m = mantissa.trim_end_matches('0').trim_end_matches('.');
            let sign = if exp < 0 { '-' } else { '+' };
            return write!(f, "{m}e{sign}{:02}", exp.abs());
        }
        let decimals = usize::try_from(5 - exp).unwrap_or(0);
        let fixed = format!("{v:.decimals$}");
        let fixed = if fixed.contains('.') {
            fixed.trim_end_matches('0').trim_end_matches('.')
        } else {
            fixed.as_str()
        };
        f.write_str(fixed)
    }
}

/// Quantised to 1e-4 (positions, velocities), then as the server prints it.
fn q4(v: f64) -> G6 {
    G6((v * 1e4).round() / 1e4)
}

/// Quantised to 1e-3 (angles), then as the server prints it.
fn q3(v: f64) -> G6 {
    G6((v * 1e3).round() / 1e3)
}

impl fmt::Display for RcgShow {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let b = &self.ball;
        write!(
            f,
            "(show {} ((b) {} {} {} {})",
            self.time,
            q4(b.x_m),
            q4(b.y_m),
            q4(b.vx_m),
            q4(b.vy_m)
        )?;
        for p in &self.players {
            let state = if p.state == 0 {
                "0".to_string()
            } else {
                format!("{:#x}", p.state)
            };
            write!(
                f,
                " (({} {}) {} {state} {} {} {} {} {} {}",
                p.side.letter(),
                p.unum,
                p.player_type,
                q4(p.x_m),
                q4(p.y_m),
                q4(p.vx_m),
                q4(p.vy_m),
                q3(p.body_deg),
                q3(p.neck_deg),
            )?;
            if let Some((ax, ay)) = p.arm_m {
                write!(f, " {} {}", q4(ax), q4(ay))?;
            }
            write!(
                f,
                " (v {} {}) (fp {} {}) (s {} {} {} {})",
                if p.view_high { "h" } else { "l" },
                G6(p.view_width_deg),
                q4(p.focus.0),
                q3(p.focus.1),
                G6(p.stamina),
                G6(p.effort),
                G6(p.recovery),
                G6(p.capacity),
            )?;
            if let Some((side, unum)) = p.attention {
                write!(f, " (f {} {unum})", side.letter())?;
            }
            f.write_str(" (c")?;
            for c in p.counts {
                write!(f, " {c}")?;
            }
            f.write_str("))")?;
        }
        f.write_str(")")
    }
}

impl fmt::Display for RcgLine {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RcgLine::Header(v) => write!(f, "ULG{v}"),
            RcgLine::Params(t) => f.write_str(t),
            RcgLine::PlayMode { time, mode } => write!(f, "(playmode {time} {mode})"),
            RcgLine::Team {
                time,
                left,
                right,
                score_left,
                score_right,
                penalties,
            } => {
                write!(f, "(team {time} {left} {right} {score_left} {score_right}")?;
                if let Some([a, b, c, d]) = penalties {
                    write!(f, " {a} {b} {c} {d}")?;
                }
                f.write_str(")")
            }
            RcgLine::Show(s) => s.fmt(f),
            RcgLine::Msg { time, board, text } => {
                let mut quoted = String::with_capacity(text.len() + 2);
                quoted.push('"');
                for ch in text.chars() {
                    if ch == '"' || ch == '\\' {
                        quoted.push('\\');
                    }
                    quoted.push(ch);
                }
                quoted.push('"');
                write!(f, "(msg {time} {board} {quoted})")
            }
        }
    }
}

/// A parsed s-expression.
#[derive(Debug, Clone, PartialEq)]
enum Node<'a> {
    Atom(&'a str),
    Text(String),
    List(Vec<Node<'a>>),
}

fn parse_node(s: &str) -> Result<Node<'_>, String> {
    let bytes = s.as_bytes();
    let mut stack: Vec<Vec<Node<'_>>> = Vec::new();
    let mut top: Option<Node<'_>> = None;
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'(' => {
                stack.push(Vec::new());
                i += 1;
            }
            b')' => {
                let list = stack.pop().ok_or("unbalanced `)`")?;
                let node = Node::List(list);
                match stack.last_mut() {
                    Some(parent) => parent.push(node),
                    None => {
                        if top.is_some() {
                            return Err("more than one expression".into());
                        }
                        top = Some(node);
                    }
                }
                i += 1;
            }
            b' ' | b'\t' | b'\r' | b'\n' => i += 1,
            b'"' => {
                let mut text = String::new();
                i += 1;
                loop {
                    let Some(&c) = bytes.get(i) else {
                        return Err("unterminated string".into());
                    };
                    match c {
                        b'"' => {
                            i += 1;
                            break;
                        }
                        b'\\' if i + 1 < bytes.len() => {
                            text.push(char::from(bytes[i + 1]));
                            i += 2;
                        }
                        _ => {
                            // Whole UTF-8 characters: copy up to the next byte of interest.
                            let start = i;
                            while i < bytes.len() && bytes[i] != b'"' && bytes[i] != b'\\' {
                                i += 1;
                            }
                            text.push_str(&s[start..i]);
                        }
                    }
                }
                stack
                    .last_mut()
                    .ok_or("a string outside any list")?
                    .push(Node::Text(text));
            }
            _ => {
                let start = i;
                while i < bytes.len() && !matches!(bytes[i], b'(' | b')' | b' ' | b'\t' | b'"') {
                    i += 1;
                }
                stack
                    .last_mut()
                    .ok_or("a word outside any list")?
                    .push(Node::Atom(&s[start..i]));
            }
        }
    }
    if !stack.is_empty() {
        return Err("unbalanced `(`: the line ends inside a list".into());
    }
    top.ok_or_else(|| "empty line".into())
}

fn atom<'a>(n: Option<&Node<'a>>, what: &str) -> Result<&'a str, String> {
    match n {
        Some(Node::Atom(a)) => Ok(a),
        _ => Err(format!("expected {what}")),
    }
}

fn number(n: Option<&Node<'_>>, what: &str) -> Result<f64, String> {
    let a = atom(n, what)?;
    let v = a
        .parse::<f64>()
        .map_err(|_| format!("{what}: `{a}` is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{what}: `{a}` is not a finite number"))
    }
}

fn unsigned(n: Option<&Node<'_>>, what: &str) -> Result<u32, String> {
    let a = atom(n, what)?;
    a.parse::<u32>()
        .map_err(|_| format!("{what}: `{a}` is not a whole number"))
}

fn hex_state(n: Option<&Node<'_>>) -> Result<u32, String> {
    let a = atom(n, "a player state")?;
    let parsed = match a.strip_prefix("0x") {
        Some(h) => u32::from_str_radix(h, 16),
        None => a.parse::<u32>(),
    };
    parsed.map_err(|_| format!("player state `{a}` is not a number"))
}

fn list<'n, 'a>(n: Option<&'n Node<'a>>, what: &str) -> Result<&'n [Node<'a>], String> {
    match n {
        Some(Node::List(l)) => Ok(l),
        _ => Err(format!("expected {what}")),
    }
}

fn parse_player(items: &[Node<'_>]) -> Result<RcgPlayer, String> {
    let id = list(items.first(), "a player id `(l 1)`")?;
    let side = match atom(id.first(), "a side")? {
        "l" => Side::Left,
        "r" => Side::Right,
        other => return Err(format!("side `{other}`: expected l or r")),
    };
    let unum = unsigned(id.get(1), "a uniform number")?;
    let unum = u8::try_from(unum)
        .ok()
        .filter(|u| (1..=11).contains(u))
        .ok_or_else(|| format!("uniform number {unum}: expected 1..=11"))?;
    let player_type = u8::try_from(unsigned(items.get(1), "a player type")?)
        .map_err(|_| "player type out of range".to_string())?;
    let state = hex_state(items.get(2))?;
    let mut p = RcgPlayer {
        player_type,
        state,
        x_m: number(items.get(3), "x")?,
        y_m: number(items.get(4), "y")?,
        vx_m: number(items.get(5), "vx")?,
        vy_m: number(items.get(6), "vy")?,
        body_deg: number(items.get(7), "body")?,
        neck_deg: number(items.get(8), "neck")?,
        ..RcgPlayer::absent(side, unum)
    };
    // After the neck: the arm's target when it points (two numbers), then tagged lists.
    if let (Some(Node::Atom(_)), Some(Node::Atom(_))) = (items.get(9), items.get(10)) {
        p.arm_m = Some((
            number(items.get(9), "arm x")?,
            number(items.get(10), "arm y")?,
        ));
    }
    for item in items.get(9..).unwrap_or_default() {
        let Node::List(l) = item else { continue };
        match atom(l.first(), "a tag")? {
            "fp" => {
                p.focus = (
                    number(l.get(1), "focus distance")?,
                    number(l.get(2), "focus direction")?,
                )
            }
            "f" => {
                let side = match atom(l.get(1), "a side")? {
                    "l" => Side::Left,
                    "r" => Side::Right,
                    other => return Err(format!("attention side `{other}`: expected l or r")),
                };
                let unum = u8::try_from(unsigned(l.get(2), "a uniform number")?)
                    .map_err(|_| "attention uniform number out of range".to_string())?;
                p.attention = Some((side, unum));
            }
            "v" => {
                p.view_high = atom(l.get(1), "view quality")? == "h";
                p.view_width_deg = number(l.get(2), "view width")?;
            }
            "s" => {
                p.stamina = number(l.get(1), "stamina")?;
                p.effort = number(l.get(2), "effort")?;
                p.recovery = number(l.get(3), "recovery")?;
                if l.len() > 4 {
                    p.capacity = number(l.get(4), "capacity")?;
                }
            }
            "c" => {
                for (k, slot) in p.counts.iter_mut().enumerate() {
                    if let Some(n) = l.get(k + 1) {
                        *slot = unsigned(Some(n), "a command count")?;
                    }
                }
            }
            _ => {}
        }
    }
    Ok(p)
}

fn parse_show(items: &[Node<'_>]) -> Result<RcgShow, String> {
    let time = unsigned(items.get(1), "the cycle")?;
    let mut ball = None;
    let mut players = Vec::new();
    for item in items.get(2..).unwrap_or_default() {
        let l = list(Some(item), "an object")?;
        match l.first() {
            Some(Node::List(id)) if matches!(id.first(), Some(Node::Atom("b"))) => {
                ball = Some(RcgBall {
                    x_m: number(l.get(1), "ball x")?,
                    y_m: number(l.get(2), "ball y")?,
                    vx_m: number(l.get(3), "ball vx")?,
                    vy_m: number(l.get(4), "ball vy")?,
                });
            }
            Some(Node::List(_)) => players.push(parse_player(l)?),
            _ => return Err("expected `((b) ...)` or `((l N) ...)`".into()),
        }
    }
    Ok(RcgShow {
        time,
        ball: ball.ok_or("a show line without the ball")?,
        players,
    })
}

/// Reads one line (not the `ULG` header).
pub fn parse_rcg_line(text: &str) -> Result<RcgLine, String> {
    let node = parse_node(text)?;
    let Node::List(items) = &node else {
        return Err("expected a list".into());
    };
    match atom(items.first(), "a line kind")? {
        "server_param" | "player_param" | "player_type" => Ok(RcgLine::Params(text.to_string())),
        "playmode" => Ok(RcgLine::PlayMode {
            time: unsigned(items.get(1), "the cycle")?,
            mode: atom(items.get(2), "a play mode")?.to_string(),
        }),
        "team" => Ok(RcgLine::Team {
            time: unsigned(items.get(1), "the cycle")?,
            left: atom(items.get(2), "the left team")?.to_string(),
            right: atom(items.get(3), "the right team")?.to_string(),
            score_left: unsigned(items.get(4), "the left score")?,
            score_right: unsigned(items.get(5), "the right score")?,
            penalties: if items.len() > 6 {
                Some([
                    unsigned(items.get(6), "the left penalties scored")?,
                    unsigned(items.get(7), "the left penalties missed")?,
                    unsigned(items.get(8), "the right penalties scored")?,
                    unsigned(items.get(9), "the right penalties missed")?,
                ])
            } else {
                None
            },
        }),
        "show" => parse_show(items).map(RcgLine::Show),
        "msg" => Ok(RcgLine::Msg {
            time: unsigned(items.get(1), "the cycle")?,
            board: unsigned(items.get(2), "the board")?,
            text: match items.get(3) {
                Some(Node::Text(t)) => t.clone(),
                _ => return Err("expected a quoted message".into()),
            },
        }),
        other => Err(format!("unknown line `({other} ...)`")),
    }
}

/// Reads a whole version-6 log.
pub fn parse_rcg(text: &str) -> Result<Vec<RcgLine>, RcgError> {
    let mut out = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() {
            continue;
        }
        let err = |message: String| RcgError {
            line: i + 1,
            message,
        };
        if out.is_empty() {
            let v = line
                .strip_prefix("ULG")
                .and_then(|v| v.parse::<u32>().ok())
                .ok_or_else(|| err(format!("expected the header `ULG6`, got `{}`", clip(line))))?;
            if v != 6 {
                return Err(err(format!(
                    "log version {v}: only version 6 (rcssserver 19's default) is read"
                )));
            }
            out.push(RcgLine::Header(v));
            continue;
        }
        out.push(parse_rcg_line(line).map_err(err)?);
    }
    if out.is_empty() {
        return Err(RcgError {
            line: 1,
            message: "empty file: expected the header `ULG6`".into(),
        });
    }
    Ok(out)
}

fn clip(s: &str) -> String {
    let mut out: String = s.chars().take(40).collect();
    if out.len() < s.len() {
        out.push('…');
    }
    out
}

/// Writes `lines` as a log (a newline after each).
pub fn write_rcg(lines: &[RcgLine]) -> String {
    let mut out = String::new();
    for l in lines {
        let _ = writeln!(out, "{l}");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_numbers_print_as_the_servers_streams_do() {
        for (v, text) in [
            (2394.9124, "2394.91"),
            (124705.0, "124705"),
            (1234567.0, "1.23457e+06"),
            (0.00001234, "1.234e-05"),
            (-47.33, "-47.33"),
            (24.51984, "24.5198"),
            (9.9999996, "10"),
            (-0.0, "0"),
            (0.995, "0.995"),
        ] {
            assert_eq!(G6(v).to_string(), text, "{v}");
        }
        assert_eq!(q4(-36.93004).to_string(), "-36.93");
        assert_eq!(q3(90.3564).to_string(), "90.356");
    }
}
