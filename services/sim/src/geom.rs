//! Plane geometry in the server's frame: `Vec2`, angle normalisation and C `rint` rounding.
//!
//! The frame is rcssserver's: +x towards the right goal, +y down (towards the bottom
//! touchline), angles measured from +x towards +y, so positive angles turn clockwise on screen.

use std::ops::{Add, AddAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A point or displacement in metres (or a velocity in metres per cycle), global frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Vec2 {
    /// Towards the right goal.
    pub x: f64,
    /// Towards the bottom touchline.
    pub y: f64,
}

impl Vec2 {
    /// The zero vector.
    pub const ZERO: Vec2 = Vec2 { x: 0.0, y: 0.0 };

    /// A vector from its components.
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }

    /// The vector of length `r` in direction `dir_rad` (radians from +x towards +y).
    pub fn polar(r: f64, dir_rad: f64) -> Self {
        let (s, c) = dir_rad.sin_cos();
        Self { x: r * c, y: r * s }
    }

    /// The vector of length `r` in direction `dir_deg` (degrees from +x towards +y).
    pub fn polar_deg(r: f64, dir_deg: f64) -> Self {
        Self::polar(r, dir_deg.to_radians())
    }

    /// Euclidean length, computed as the server's `PVector::r()` does: `sqrt(x² + y²)`.
    pub fn length(self) -> f64 {
        (self.x * self.x + self.y * self.y).sqrt()
    }

    /// Squared length.
    pub fn length_sq(self) -> f64 {
        self.x * self.x + self.y * self.y
    }

    /// Direction in radians, in (-pi, pi]; 0 for the zero vector.
    pub fn dir_rad(self) -> f64 {
        if self.x == 0.0 && self.y == 0.0 {
            0.0
        } else {
            self.y.atan2(self.x)
        }
    }

    /// Direction in degrees, in (-180, 180]; 0 for the zero vector.
    pub fn dir_deg(self) -> f64 {
        self.dir_rad().to_degrees()
    }

    /// Distance to `other`.
    pub fn dist(self, other: Vec2) -> f64 {
        (other - self).length()
    }

    /// Dot product.
    pub fn dot(self, other: Vec2) -> f64 {
        self.x * other.x + self.y * other.y
    }

    /// This vector scaled to length `len` (the zero vector stays zero).
    pub fn with_length(self, len: f64) -> Self {
        let r = self.length();
        if r == 0.0 {
            self
        } else {
            self * (len / r)
        }
    }

    /// This vector rotated by `angle_rad`.
    pub fn rotated(self, angle_rad: f64) -> Self {
        let (s, c) = angle_rad.sin_cos();
        Self {
            x: self.x * c - self.y * s,
            y: self.x * s + self.y * c,
        }
    }
}

impl Add for Vec2 {
    type Output = Vec2;
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x + o.x, self.y + o.y)
    }
}

impl AddAssign for Vec2 {
    fn add_assign(&mut self, o: Vec2) {
        self.x += o.x;
        self.y += o.y;
    }
}

impl Sub for Vec2 {
    type Output = Vec2;
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}

impl SubAssign for Vec2 {
    fn sub_assign(&mut self, o: Vec2) {
        self.x -= o.x;
        self.y -= o.y;
    }
}

impl Mul<f64> for Vec2 {
    type Output = Vec2;
    fn mul(self, k: f64) -> Vec2 {
        Vec2::new(self.x * k, self.y * k)
    }
}

impl MulAssign<f64> for Vec2 {
    fn mul_assign(&mut self, k: f64) {
        self.x *= k;
        self.y *= k;
    }
}

impl Neg for Vec2 {
    type Output = Vec2;
    fn neg(self) -> Vec2 {
        Vec2::new(-self.x, -self.y)
    }
}

/// Maps an angle in degrees into (-180, 180], as the server's `normalize_angle` does.
pub fn norm_deg(angle_deg: f64) -> f64 {
    let mut a = angle_deg;
    if !a.is_finite() {
        return 0.0;
    }
    if a.abs() > 360.0 * 4.0 {
        a %= 360.0;
    }
    while a > 180.0 {
        a -= 360.0;
    }
    while a <= -180.0 {
        a += 360.0;
    }
    a
}

/// Maps an angle in radians into (-pi, pi].
pub fn norm_rad(angle_rad: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let mut a = angle_rad;
    if !a.is_finite() {
        return 0.0;
    }
    if a.abs() > TAU * 4.0 {
        a %= TAU;
    }
    while a > PI {
        a -= TAU;
    }
    while a <= -PI {
        a += TAU;
    }
    a
}

/// C `rint` in the default rounding mode: round half to even.
pub fn rint(x: f64) -> f64 {
    x.round_ties_even()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn norm_deg_wraps_into_half_open_range() {
        assert_eq!(norm_deg(180.0), 180.0);
        assert_eq!(norm_deg(-180.0), 180.0);
        assert_eq!(norm_deg(190.0), -170.0);
        assert_eq!(norm_deg(-540.0), 180.0);
        assert_eq!(norm_deg(725.0), 5.0);
    }

    #[test]
    fn rint_rounds_half_to_even() {
        assert_eq!(rint(0.5), 0.0);
        assert_eq!(rint(1.5), 2.0);
        assert_eq!(rint(-2.5), -2.0);
        assert_eq!(rint(2.6), 3.0);
    }

    #[test]
    fn polar_points_down_for_positive_angles() {
        let v = Vec2::polar_deg(2.0, 90.0);
        assert!(v.x.abs() < 1e-15);
        assert_eq!(v.y, 2.0);
        assert_eq!(Vec2::new(0.0, 1.0).dir_deg(), 90.0);
    }
}
