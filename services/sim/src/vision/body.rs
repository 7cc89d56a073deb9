//! The `sense_body` message of rcssserver 19 for protocols 14..17 ([`Protocol::V15`]) and 18+
//! ([`Protocol::V19`]), byte-exact (reference §7, samples `sense_body_v15.txt`,
//! `sense_body_v19.txt`), built from a typed [`BodyState`].

use super::{view_quality_name, view_width_name, Protocol, Side, Vec2, ViewQuality, ViewWidth};
use crate::quantize::{
    normalize_angle_rad, quantize, rad_to_deg_trunc, write_g6, write_int as int, DEG2RAD,
};

/// Cumulative command counters shown in `sense_body`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CommandCounts {
    /// Kicks that accelerated the ball.
    pub kick: u32,
    /// Dashes processed.
    pub dash: u32,
    /// Turns processed.
    pub turn: u32,
    /// Says.
    pub say: u32,
    /// Neck turns.
    pub turn_neck: u32,
    /// Legal catch attempts.
    pub catch: u32,
    /// Moves.
    pub moves: u32,
    /// View changes.
    pub change_view: u32,
    /// Focus changes (v18+).
    pub change_focus: u32,
}

/// The arm (`pointto`) state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ArmState {
    /// Cycles until the arm may be moved again.
    pub movable_cycles: u32,
    /// Cycles until the pointing expires.
    pub expires_cycles: u32,
    /// Distance to the pointed-at point (m).
    pub target_dist_m: f64,
    /// Direction to the pointed-at point relative to the head (whole deg, truncated).
    pub target_dir_deg: i32,
    /// Number of `pointto` commands.
    pub count: u32,
}

/// The yellow/red card state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Card {
    /// No card.
    #[default]
    None,
    /// One yellow card.
    Yellow,
    /// Sent off.
    Red,
}

/// Collisions of the last step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Collisions {
    /// With the ball.
    pub ball: bool,
    /// With another player.
    pub player: bool,
    /// With a goal post.
    pub post: bool,
}

/// Everything `sense_body` reports, in the state after the latest step.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyState {
    /// The cycle number.
    pub time: u32,
    /// Client protocol (decides the v18+ fields).
    pub protocol: Protocol,
    /// View quality.
    pub view_quality: ViewQuality,
    /// View width.
    pub view_width: ViewWidth,
    /// Stamina.
    pub stamina: f64,
    /// Effort.
    pub effort: f64,
    /// Remaining stamina capacity.
    pub stamina_capacity: f64,
    /// Velocity after decay (m per cycle).
    pub vel_per_cycle: Vec2,
    /// Committed global body direction (deg).
    pub body_dir_deg: f64,
    /// Committed neck angle relative to the body (deg).
    pub neck_dir_deg: f64,
    /// Command counters.
    pub counts: CommandCounts,
    /// Arm state.
    pub arm: ArmState,
    /// `attentionto` target, if any.
    pub focus_target: Option<(Side, u8)>,
    /// Number of `attentionto` commands.
    pub focus_count: u32,
    /// Cycles left of a tackle freeze.
    pub tackle_expires_cycles: u32,
    /// Number of tackles.
    pub tackle_count: u32,
    /// Collisions of the last step.
    pub collision: Collisions,
    /// Cycles left of a foul-charged freeze.
    pub foul_charged_cycles: u32,
    /// Card state.
    pub card: Card,
    /// `change_focus` distance (m, v18+).
    pub focus_dist_m: f64,
    /// `change_focus` direction (deg, v18+).
    pub focus_dir_deg: f64,
}

impl BodyState {
    /// The state of a freshly connected player at rest (stamina 8000, effort 1, capacity
    /// 130600, everything else zero), as in the samples.
    pub fn new(time: u32, protocol: Protocol) -> Self {
        Self {
            time,
            protocol,
            view_quality: ViewQuality::High,
            view_width: ViewWidth::Normal,
            stamina: 8000.0,
            effort: 1.0,
            stamina_capacity: 130_600.0,
            vel_per_cycle: Vec2::default(),
            body_dir_deg: 0.0,
            neck_dir_deg: 0.0,
            counts: CommandCounts::default(),
            arm: ArmState::default(),
            focus_target: None,
            focus_count: 0,
            tackle_expires_cycles: 0,
            tackle_count: 0,
            collision: Collisions::default(),
            foul_charged_cycles: 0,
            card: Card::None,
            focus_dist_m: 0.0,
            focus_dir_deg: 0.0,
        }
    }

    /// The reported speed: `Q(|v|, 0.01)`.
    pub fn speed(&self) -> f64 {
        let v = self.vel_per_cycle;
        quantize((v.x * v.x + v.y * v.y).sqrt(), 0.01)
    }

    /// The reported speed direction relative to the head, truncated (`Rad2IDeg`).
    pub fn speed_dir_deg(&self) -> i32 {
        let v = self.vel_per_cycle;
        let th = v.y.atan2(v.x);
        rad_to_deg_trunc(normalize_angle_rad(
            th - self.body_dir_deg * DEG2RAD - self.neck_dir_deg * DEG2RAD,
        ))
    }

    /// The reported neck angle, truncated.
    pub fn head_angle_deg(&self) -> i32 {
        rad_to_deg_trunc(self.neck_dir_deg * DEG2RAD)
    }
}

fn num(out: &mut String, v: f64) {
    write_g6(out, v);
}

/// Appends the `sense_body` message for `body` to `out` (without the trailing NUL).
pub fn write_sense_body(out: &mut String, body: &BodyState) {
    let c = &body.counts;
    out.push_str("(sense_body ");
    int(out, body.time);
    out.push_str(" (view_mode ");
    out.push_str(view_quality_name(body.view_quality));
    out.push(' ');
    out.push_str(view_width_name(body.view_width));
    out.push_str(") (stamina ");
    num(out, body.stamina);
    out.push(' ');
    num(out, body.effort);
    out.push(' ');
    num(out, body.stamina_capacity);
    out.push_str(") (speed ");
    num(out, body.speed());
    for (text, v) in [
        (" ", body.speed_dir_deg()),
        (") (head_angle ", body.head_angle_deg()),
    ] {
        out.push_str(text);
        int(out, v);
    }
    for (text, v) in [
        (") (kick ", c.kick),
        (") (dash ", c.dash),
        (") (turn ", c.turn),
        (") (say ", c.say),
        (") (turn_neck ", c.turn_neck),
        (") (catch ", c.catch),
        (") (move ", c.moves),
        (") (change_view ", c.change_view),
    ] {
        out.push_str(text);
        int(out, v);
    }
    out.push(')');
    if body.protocol == Protocol::V19 {
        out.push_str(" (change_focus ");
        int(out, c.change_focus);
        out.push(')');
    }
    out.push_str(" (arm (movable ");
    int(out, body.arm.movable_cycles);
    out.push_str(") (expires ");
    int(out, body.arm.expires_cycles);
    out.push_str(") (target ");
    num(out, body.arm.target_dist_m);
    out.push(' ');
    int(out, body.arm.target_dir_deg);
    out.push_str(") (count ");
    int(out, body.arm.count);
    out.push_str(")) (focus (target ");
    match body.focus_target {
        None => out.push_str("none"),
        Some((side, unum)) => {
            out.push(match side {
                Side::Left => 'l',
                Side::Right => 'r',
            });
            out.push(' ');
            int(out, unum);
        }
    }
    out.push_str(") (count ");
    int(out, body.focus_count);
    out.push_str(")) (tackle (expires ");
    int(out, body.tackle_expires_cycles);
    out.push_str(") (count ");
    int(out, body.tackle_count);
    out.push_str(")) (collision");
    let col = body.collision;
    if col.ball {
        out.push_str(" (ball)");
    }
    if col.player {
        out.push_str(" (player)");
    }
    if col.post {
        out.push_str(" (post)");
    }
    if !(col.ball || col.player || col.post) {
        out.push_str(" none");
    }
    out.push_str(") (foul (charged ");
    int(out, body.foul_charged_cycles);
    out.push_str(") (card ");
    out.push_str(match body.card {
        Card::None => "none",
        Card::Yellow => "yellow",
        Card::Red => "red",
    });
    out.push_str("))");
    if body.protocol == Protocol::V19 {
        out.push_str(" (focus_point ");
        num(out, body.focus_dist_m);
        out.push(' ');
        // The server prints Rad2Deg of the stored radians.
        num(out, body.focus_dir_deg * DEG2RAD * crate::quantize::RAD2DEG);
        out.push(')');
    }
    out.push(')');
}
