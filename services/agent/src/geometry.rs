//! Points, angles and the two frames the agent works in: the server's global frame and the
//! controlled player's attack frame.
//!
//! Server frame (rcssserver §1): +x towards the right goal, +y down the screen, angles from +x
//! towards +y, so a positive angle is clockwise on screen and a positive relative direction is
//! to the player's right. Attack frame (Touchline's attribute frame, the one of the paper's data
//! sets): +x towards the goal the player attacks, +y to the player's left when facing it, angles
//! counter-clockwise positive. A relative direction therefore only changes sign between the two.

use std::ops::{Add, Mul, Sub};

/// A 2D point or displacement in metres (the frame is given by the variable's name).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Vec2 {
    /// x in metres.
    pub x: f64,
    /// y in metres.
    pub y: f64,
}

impl Vec2 {
    /// A vector from its coordinates.
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }

    /// The vector of length `len` at `angle_deg` from +x (towards +y).
    pub fn polar(len: f64, angle_deg: f64) -> Self {
        let a = angle_deg.to_radians();
        Self::new(len * a.cos(), len * a.sin())
    }

    /// Euclidean length.
    pub fn norm(self) -> f64 {
        self.x.hypot(self.y)
    }

    /// Distance to another point.
    pub fn dist(self, other: Vec2) -> f64 {
        (other - self).norm()
    }

    /// Direction from +x towards +y in degrees, in (-180, 180]; 0 for the zero vector.
    pub fn angle_deg(self) -> f64 {
        if self.x == 0.0 && self.y == 0.0 {
            0.0
        } else {
            norm_deg(self.y.atan2(self.x).to_degrees())
        }
    }

    /// Dot product.
    pub fn dot(self, other: Vec2) -> f64 {
        self.x * other.x + self.y * other.y
    }

    /// z component of the cross product.
    pub fn cross(self, other: Vec2) -> f64 {
        self.x * other.y - self.y * other.x
    }

    /// This vector rotated by `angle_deg` (from +x towards +y).
    pub fn rotated(self, angle_deg: f64) -> Self {
        let (s, c) = angle_deg.to_radians().sin_cos();
        Self::new(c * self.x - s * self.y, s * self.x + c * self.y)
    }
}

impl Add for Vec2 {
    type Output = Vec2;
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x + o.x, self.y + o.y)
    }
}

impl Sub for Vec2 {
    type Output = Vec2;
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}

impl Mul<f64> for Vec2 {
    type Output = Vec2;
    fn mul(self, k: f64) -> Vec2 {
        Vec2::new(self.x * k, self.y * k)
    }
}

/// Maps an angle in degrees into (-180, 180], as rcssserver's `normalize_angle` does.
pub fn norm_deg(a: f64) -> f64 {
    let mut r = a % 360.0;
    if r > 180.0 {
        r -= 360.0;
    } else if r <= -180.0 {
        r += 360.0;
    }
    r
}

/// The side of the field a team plays on, as rcssserver names it (`l` attacks +x).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// Left team: own goal at x = -52.5, attacks the right goal `(g r)`.
    Left,
    /// Right team: own goal at x = +52.5, attacks the left goal `(g l)`.
    Right,
}

impl Side {
    /// The other side.
    pub fn opposite(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }

    /// The protocol letter, `l` or `r`.
    pub fn letter(self) -> char {
        match self {
            Side::Left => 'l',
            Side::Right => 'r',
        }
    }

    /// +1 for left, -1 for right: the sign that turns server x into attack x.
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }

    /// Centre of the goal this side attacks, server frame.
    pub fn attacked_goal_server(self) -> Vec2 {
        Vec2::new(52.5 * self.sign(), 0.0)
    }
}

/// Converts between the server frame and the attack frame of one side.
///
/// Left: `(x, y)_attack = (x, -y)_server`, `angle_attack = -angle_server`. Right: the left map
/// after a half turn, `(x, y)_attack = (-x, y)_server`, `angle_attack = 180 - angle_server`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AttackFrame {
    /// The side whose attack direction defines +x.
    pub side: Side,
}

impl AttackFrame {
    /// The attack frame of `side`.
    pub fn new(side: Side) -> Self {
        Self { side }
    }

    /// A server-frame point in the attack frame.
    pub fn point_from_server(self, p: Vec2) -> Vec2 {
        match self.side {
            Side::Left => Vec2::new(p.x, -p.y),
            Side::Right => Vec2::new(-p.x, p.y),
        }
    }

    /// An attack-frame point in the server frame (the map is its own inverse).
    pub fn point_to_server(self, p: Vec2) -> Vec2 {
        self.point_from_server(p)
    }

    /// A global server-frame direction (degrees) in the attack frame.
    pub fn angle_from_server(self, server_deg: f64) -> f64 {
        match self.side {
            Side::Left => norm_deg(-server_deg),
            Side::Right => norm_deg(180.0 - server_deg),
        }
    }

    /// An attack-frame direction (degrees) in the server frame (the map is its own inverse).
    pub fn angle_to_server(self, attack_deg: f64) -> f64 {
        self.angle_from_server(attack_deg)
    }
}

/// A direction relative to the view line in the attack frame's sense (counter-clockwise, to
/// the left positive) from a relative direction as the server sends it (to the right positive).
pub fn rel_dir_from_server(server_rel_deg: f64) -> f64 {
    norm_deg(-server_rel_deg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_round_trip_and_agree_on_relative_angles() {
        for side in [Side::Left, Side::Right] {
            let f = AttackFrame::new(side);
            let p = Vec2::new(12.0, -7.5);
            assert_eq!(f.point_to_server(f.point_from_server(p)), p);
            let a = 37.0;
            assert!((f.angle_to_server(f.angle_from_server(a)) - a).abs() < 1e-12);
            // A target seen at server relative dir +20 (right) is at attack relative -20.
            let body_s = 30.0;
            let target_s = norm_deg(body_s + 20.0);
            let rel_attack = norm_deg(f.angle_from_server(target_s) - f.angle_from_server(body_s));
            assert!((rel_attack - rel_dir_from_server(20.0)).abs() < 1e-9);
        }
        let right = AttackFrame::new(Side::Right);
        assert_eq!(
            right.point_from_server(Vec2::new(-52.5, 0.0)),
            Vec2::new(52.5, 0.0)
        );
        assert_eq!(right.angle_from_server(180.0), 0.0);
    }
}
