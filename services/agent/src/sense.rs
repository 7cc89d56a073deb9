//! What the agent receives each cycle, as the world model consumes it: one `see` and one
//! `sense_body`, in the server's frame and units.
//!
//! These are deliberately small: `touchline-protocol`'s parsed messages convert into them with
//! a few lines of glue ([`crate::wire`]), and so does the embedded simulator's typed view.

use crate::geometry::{Side, Vec2};

/// The kind of one object in a `see` message.
#[derive(Debug, Clone, PartialEq)]
pub enum SeenKind {
    /// A named flag or goal, with its known position.
    Landmark {
        /// Its position in the server frame, metres (rcssserver reference §2).
        pos_server: Vec2,
        /// For `(g l)` / `(g r)`: the side whose goal it is (`g l` is the left team's).
        goal: Option<Side>,
    },
    /// `(F)` or `(G)`: a landmark felt behind the player, without a name.
    UnnamedLandmark,
    /// `(b)` in the view cone, or `(B)` felt behind.
    Ball,
    /// A player; team and number are absent when the server hides them.
    Player {
        /// The team name without quotes, when shown.
        team: Option<String>,
        /// The uniform number, when shown.
        unum: Option<u8>,
        /// True when the player is marked `goalie`.
        goalie: bool,
    },
    /// A field line `(l l|r|t|b)`.
    Line(char),
}

/// One object of a `see` message.
#[derive(Debug, Clone, PartialEq)]
pub struct SeenObject {
    /// What it is.
    pub kind: SeenKind,
    /// Quantised distance from the observer, metres (absent in low quality).
    pub dist_m: Option<f64>,
    /// Direction relative to the observer's head, degrees, positive to the right (server sense).
    pub dir_deg: f64,
    /// Distance change (`DCHG`), when sent.
    pub dist_chg: Option<f64>,
    /// Direction change (`DIRCHG`), degrees per cycle, when sent.
    pub dir_chg_deg: Option<f64>,
    /// The other player's body direction relative to the observer's head, when sent.
    pub body_dir_deg: Option<f64>,
    /// The other player's head direction relative to the observer's head, when sent.
    pub head_dir_deg: Option<f64>,
}

/// A parsed `see` message.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Sight {
    /// The server cycle it describes.
    pub time: u32,
    /// Its objects in message order.
    pub objects: Vec<SeenObject>,
}

/// The part of `sense_body` the world model uses.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BodySense {
    /// The server cycle it describes.
    pub time: u32,
    /// `speed SPEED`: own speed after decay, metres per cycle.
    pub speed_per_cycle: f64,
    /// `speed .. DIR`: direction of the velocity relative to the head, degrees (server sense).
    pub speed_dir_deg: f64,
    /// `head_angle`: neck angle relative to the body, degrees (server sense).
    pub head_angle_deg: f64,
    /// `stamina` first value.
    pub stamina: f64,
    /// `kick` counter: kicks that actually accelerated the ball.
    pub kick_count: u32,
    /// `dash` counter.
    pub dash_count: u32,
    /// `turn` counter.
    pub turn_count: u32,
    /// True when `collision` lists anything but `none`.
    pub collided: bool,
}
