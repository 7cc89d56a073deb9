//! The trainer's global view: `(ok look TIME objects...)` and `(see_global TIME objects...)`,
//! with global (never mirrored) positions (reference §9).

use crate::error::ParseError;
use crate::lexer::{Cursor, Num};
use crate::see::SeenAction;
use crate::types::{Card, Side, TeamName, Unum};
use std::fmt;

/// A global view of the pitch.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GlobalView {
    /// Simulation cycle.
    pub cycle: u32,
    /// Goals, ball and players in the order received.
    pub objects: Vec<GlobalObject>,
}

/// An object of a global view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GlobalObject {
    /// `((g r) 52.5 0)`.
    Goal {
        /// Which goal.
        side: Side,
        /// Global x.
        x_m: f64,
        /// Global y.
        y_m: f64,
    },
    /// `((b) X Y VX VY)`.
    Ball {
        /// Global x.
        x_m: f64,
        /// Global y.
        y_m: f64,
        /// Velocity x.
        vx_m_per_cycle: f64,
        /// Velocity y.
        vy_m_per_cycle: f64,
    },
    /// `((p "TEAM" UNUM [goalie]) X Y VX VY BODY NECK [POINTDIR] [t|k|f] [y|r])`.
    Player(GlobalPlayer),
}

/// A player in a global view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GlobalPlayer {
    /// Team name.
    pub team: TeamName,
    /// Uniform number.
    pub unum: Unum,
    /// The player is the goalie.
    pub goalie: bool,
    /// Global x.
    pub x_m: f64,
    /// Global y.
    pub y_m: f64,
    /// Velocity x.
    pub vx_m_per_cycle: f64,
    /// Velocity y.
    pub vy_m_per_cycle: f64,
    /// Global body direction, whole degrees.
    pub body_dir_deg: f64,
    /// Neck angle relative to the body, whole degrees.
    pub neck_deg: f64,
    /// Global arm direction while pointing.
    pub point_dir_deg: Option<f64>,
    /// Tackle / kick / foul marker.
    pub action: Option<SeenAction>,
    /// Card.
    pub card: Option<Card>,
}

impl GlobalView {
    /// Reads `TIME objects... )`.
    pub(crate) fn read_body(c: &mut Cursor<'_>) -> Result<GlobalView, ParseError> {
        let mut view = GlobalView {
            cycle: c.uint("a cycle number")?,
            objects: Vec::new(),
        };
        while !c.try_close() {
            c.open("`(` of an object or `)`")?;
            c.open("`(` of an object name")?;
            let start = c.pos();
            let obj = match c.atom("`g`, `b` or `p`")? {
                b"g" | b"goal" => {
                    let side = Side::read(c)?;
                    c.close("`)`")?;
                    GlobalObject::Goal {
                        side,
                        x_m: c.number("x")?,
                        y_m: c.number("y")?,
                    }
                }
                b"b" | b"ball" => {
                    c.close("`)`")?;
                    GlobalObject::Ball {
                        x_m: c.number("x")?,
                        y_m: c.number("y")?,
                        vx_m_per_cycle: c.number("vx")?,
                        vy_m_per_cycle: c.number("vy")?,
                    }
                }
                b"p" | b"player" => {
                    let team = TeamName::read_maybe_quoted(c)?;
                    let unum = Unum::read(c)?;
                    let goalie = c.try_keyword(b"goalie");
                    c.close("`)`")?;
                    let mut p = GlobalPlayer {
                        team,
                        unum,
                        goalie,
                        x_m: c.number("x")?,
                        y_m: c.number("y")?,
                        vx_m_per_cycle: c.number("vx")?,
                        vy_m_per_cycle: c.number("vy")?,
                        body_dir_deg: c.number("a body direction")?,
                        neck_deg: c.number("a neck angle")?,
                        point_dir_deg: None,
                        action: None,
                        card: None,
                    };
                    p.point_dir_deg = c.try_number();
                    if c.try_keyword(b"t") {
                        p.action = Some(SeenAction::Tackle);
                    } else if c.try_keyword(b"k") {
                        p.action = Some(SeenAction::Kick);
                    } else if c.try_keyword(b"f") {
                        p.action = Some(SeenAction::Foul);
                    }
                    if c.try_keyword(b"y") {
                        p.card = Some(Card::Yellow);
                    } else if c.try_keyword(b"r") {
                        p.card = Some(Card::Red);
                    }
                    GlobalObject::Player(p)
                }
                _ => return Err(c.err_at(start, "`g`, `b` or `p`")),
            };
            c.close("`)` after an object's values")?;
            view.objects.push(obj);
        }
        Ok(view)
    }

    /// Writes ` TIME objects...` (the caller writes the head and the closing `)`).
    pub(crate) fn write_body(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, " {}", self.cycle)?;
        for o in &self.objects {
            match o {
                GlobalObject::Goal { side, x_m, y_m } => {
                    write!(f, " ((g {side}) {} {})", Num(*x_m), Num(*y_m))?
                }
                GlobalObject::Ball {
                    x_m,
                    y_m,
                    vx_m_per_cycle,
                    vy_m_per_cycle,
                } => write!(
                    f,
                    " ((b) {} {} {} {})",
                    Num(*x_m),
                    Num(*y_m),
                    Num(*vx_m_per_cycle),
                    Num(*vy_m_per_cycle)
                )?,
                GlobalObject::Player(p) => {
                    write!(f, " ((p \"{}\" {}", p.team, p.unum)?;
                    if p.goalie {
                        f.write_str(" goalie")?;
                    }
                    write!(
                        f,
                        ") {} {} {} {} {} {}",
                        Num(p.x_m),
                        Num(p.y_m),
                        Num(p.vx_m_per_cycle),
                        Num(p.vy_m_per_cycle),
                        Num(p.body_dir_deg),
                        Num(p.neck_deg)
                    )?;
                    if let Some(d) = p.point_dir_deg {
                        write!(f, " {}", Num(d))?;
                    }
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
            }
        }
        Ok(())
    }
}
