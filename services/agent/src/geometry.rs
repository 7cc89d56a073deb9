//! Points, angles and the two frames the agent works in: the server's global frame and the
//! controlled player's attack frame.
//!
//! Server frame (rcssserver §1): +x towards the right goal, +y down the screen, angles from +x
//! towards +y, so a positive angle is clockwise on screen and a positive relative direction is
//! to the player's right. Attack frame (Touchline's attribute frame, the one of the paper's data
//! sets): +x towards the goal the player attacks, +y to the player's left when facing it, angles
//! counter-clockwise positive. A relative direction therefore only changes sign between the two.

pub use touchline_sim::{Side, Vec2};

/// What the agent measures with, beside the simulator's own [`Vec2`] methods (those keep
/// rcssserver's arithmetic; these the agent's estimates: lengths by `hypot`, angles in
/// degrees normalised by [`norm_deg`]).
pub trait Vec2Ext {
    /// Euclidean length, by `hypot`.
    fn norm(self) -> f64;
    /// Distance to another point, by `hypot`.
    fn norm_dist(self, other: Vec2) -> f64;
    /// Direction from +x towards +y in degrees, in (-180, 180]; 0 for the zero vector.
    fn angle_deg(self) -> f64;
    /// z component of the cross product.
    fn cross(self, other: Vec2) -> f64;
    /// This vector rotated by `angle_deg` (from +x towards +y).
    fn rotated_deg(self, angle_deg: f64) -> Vec2;
}

impl Vec2Ext for Vec2 {
    fn norm(self) -> f64 {
        self.x.hypot(self.y)
    }

    fn norm_dist(self, other: Vec2) -> f64 {
        (other - self).norm()
    }

    fn angle_deg(self) -> f64 {
        if self.x == 0.0 && self.y == 0.0 {
            0.0
        } else {
            norm_deg(self.y.atan2(self.x).to_degrees())
        }
    }

    fn cross(self, other: Vec2) -> f64 {
        self.x * other.y - self.y * other.x
    }

    fn rotated_deg(self, angle_deg: f64) -> Vec2 {
        let (s, c) = angle_deg.to_radians().sin_cos();
        Vec2::new(c * self.x - s * self.y, s * self.x + c * self.y)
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

/// Centre of the goal `side` attacks, server frame.
pub fn attacked_goal_server(side: Side) -> Vec2 {
    Vec2::new(52.5 * side.sign(), 0.0)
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
