//! The rcssserver number conventions used by perception: `rint` rounding, quantisation,
//! the log-space distance quantisation, angle normalisation and C++ stream number printing.
//!
//! Every function repeats the server's floating-point operations in the server's order
//! (`utility.h`, `visualsenderplayer.h` of rcssserver 19), so the results are bit-identical and
//! the printed text byte-identical (reference §6.3, §4.3).

use std::fmt::Write;

/// The server's `EPS`, added before taking a logarithm of a distance.
pub const EPS: f64 = 1.0e-10;

/// The server's `RAD2DEG` constant (`180.0 / M_PI`).
pub const RAD2DEG: f64 = 180.0 / std::f64::consts::PI;

/// The server's `DEG2RAD` constant (`M_PI / 180.0`).
pub const DEG2RAD: f64 = std::f64::consts::PI / 180.0;

/// C `rint` in the default rounding mode: round half to even.
#[inline]
pub fn rint(v: f64) -> f64 {
    // Adding and removing 1.5 * 2^52 makes the FPU round to an integer, ties to even (the
    // default IEEE mode, as C `rint`), without the libm call `round_ties_even` compiles to on
    // baseline x86-64. `copysign` restores the sign of results that round to zero (-0.3 -> -0).
    const MAGIC: f64 = 6_755_399_441_055_744.0;
    if v.abs() < 2_251_799_813_685_248.0 {
        ((v + MAGIC) - MAGIC).copysign(v)
    } else {
        v.round_ties_even()
    }
}

/// The server's `Quantize(v, q) = rint(v / q) * q`.
#[inline]
pub fn quantize(v: f64, q: f64) -> f64 {
    rint(v / q) * q
}

/// `rint(v / q)` computed as `rint(v * inv_q)` when that is certainly the same integer (the
/// product is more than 1e-9 away from a half-integer), else with the exact division.
#[inline]
pub fn quantize_steps_fast(v: f64, q: f64, inv_q: f64) -> f64 {
    let t = v * inv_q;
    let r = rint(t);
    if ((t - r).abs() - 0.5).abs() > 1e-9 && t.abs() < 1e12 {
        r
    } else {
        rint(v / q)
    }
}

/// The server's `normalize_angle` (radians into [-pi, pi]).
#[inline]
pub fn normalize_angle_rad(mut ang: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if ang.abs() > TAU {
        ang %= TAU;
    }
    if ang < -PI {
        ang += TAU;
    }
    if ang > PI {
        ang -= TAU;
    }
    ang
}

/// `Rad2IDegRound`: radians to whole degrees, rounded half to even (see directions, v7+).
#[inline]
pub fn rad_to_deg_round(rad: f64) -> i32 {
    rint(rad * RAD2DEG) as i32
}

/// `Rad2IDeg`: radians to whole degrees, truncated towards zero (sense_body angles).
#[inline]
pub fn rad_to_deg_trunc(rad: f64) -> i32 {
    (rad * RAD2DEG) as i32
}

/// Log-space quantised distance `Q(exp(Q(ln(d + EPS), q)), 0.1)` (reference §6.3): what a
/// player is told for an object at true distance `dist_m`, with `q` = `quantize_step` (ball,
/// players) or `quantize_step_l` (flags, goals).
#[inline]
pub fn quantized_distance(dist_m: f64, q: f64) -> f64 {
    quantize(quantize((dist_m + EPS).ln(), q).exp(), 0.1)
}

/// The v18+ focus-point distance (reference §6.3): `focus_dist_m` is the distance from the
/// focus point to the object. Equal to [`quantized_distance`] when the focus point is the
/// observer's own position.
#[inline]
pub fn quantized_distance_focus(dist_m: f64, focus_dist_m: f64, q: f64) -> f64 {
    let quant_focus = quantize((focus_dist_m + EPS).ln(), q).exp();
    let quant = quantize((dist_m + EPS).ln(), q).exp();
    let v = dist_m - ((focus_dist_m - quant_focus) + (dist_m - quant)) / 2.0;
    quantize(v.max(0.0), 0.1)
}

/// Quantised distance along the line of sight to a field line (`calcLineDist`).
#[inline]
pub fn quantized_line_distance(sight_to_line_rad: f64, player_to_line_m: f64, q: f64) -> f64 {
    let along = (player_to_line_m / sight_to_line_rad.cos()).abs();
    quantize(quantize((along + EPS).ln(), q).exp(), 0.1)
}

/// Appends an integer as `{}` prints it, without `core::fmt` (the see and sense_body texts
/// hold dozens every cycle).
pub fn write_int(out: &mut String, v: impl itoa::Integer) {
    out.push_str(itoa::Buffer::new().format(v));
}

/// Appends `v` as a C++ `std::ostream` prints a double by default (`%g` with 6 significant
/// digits: no trailing zeros, exponent form below 1e-4 and from 1e6, `-0` for negative zero).
pub fn write_g6(out: &mut String, v: f64) {
    if v == 0.0 {
        out.push_str(if v.is_sign_negative() { "-0" } else { "0" });
        return;
    }
    if !v.is_finite() {
        out.push_str(if v.is_nan() {
            "nan"
        } else if v > 0.0 {
            "inf"
        } else {
            "-inf"
        });
        return;
    }
    if write_short_decimal(out, v) {
        return;
    }
    let a = v.abs();
    // Fast path: the decimal exponent is read off exact comparisons; a carry from rounding
    // (9.9999996 -> 10.00000) only adds zeros that the trimming below removes again.
    if (1e-4..999_999.5).contains(&a) {
        let exp10: i32 = if a >= 1e5 {
            5
        } else if a >= 1e4 {
            4
        } else if a >= 1e3 {
            3
        } else if a >= 1e2 {
            2
        } else if a >= 1e1 {
            1
        } else if a >= 1.0 {
            0
        } else if a >= 1e-1 {
            -1
        } else if a >= 1e-2 {
            -2
        } else if a >= 1e-3 {
            -3
        } else {
            -4
        };
        write_fixed_trimmed(out, v, (5 - exp10) as usize);
        return;
    }
    write_g6_general(out, v);
}

/// Prints `v` when it is, within 1e-9 of its last digit, a decimal `n / 10^p` with at most six
/// digits and `p <= 4` (every quantised value of a see): then `%g` prints exactly that
/// decimal. Returns `false` (printing nothing) otherwise.
#[inline]
fn write_short_decimal(out: &mut String, v: f64) -> bool {
    const SCALE: [f64; 5] = [1.0, 10.0, 100.0, 1000.0, 10000.0];
    for (p, &scale) in SCALE.iter().enumerate() {
        let m = v * scale;
        if m.abs() >= 999_999.5 {
            return false;
        }
        // `m.round()` without its libm call (no SSE4.1 rounding instruction in the baseline
        // target): below 1e6 the truncating conversion of |m| + 0.5 rounds half away from
        // zero as `round` does, but for |m| within an ulp below a half, which then fails the
        // 1e-9 test below either way.
        let n = ((m.abs() + 0.5) as i64 as f64).copysign(m);
        if n != 0.0 && (m - n).abs() < 1e-9 {
            let mut digits = n.abs() as u64;
            let mut frac_digits = p;
            // Drop trailing zeros of the fraction.
            while frac_digits > 0 && digits.is_multiple_of(10) {
                digits /= 10;
                frac_digits -= 1;
            }
            if n < 0.0 {
                out.push('-');
            }
            const POW10: [u64; 5] = [1, 10, 100, 1000, 10000];
            let pow = POW10[frac_digits];
            let mut buf = itoa::Buffer::new();
            out.push_str(buf.format(digits / pow));
            if frac_digits > 0 {
                out.push('.');
                let frac = buf.format(digits % pow);
                for _ in frac.len()..frac_digits {
                    out.push('0');
                }
                out.push_str(frac);
            }
            return true;
        }
    }
    false
}

fn write_fixed_trimmed(out: &mut String, v: f64, decimals: usize) {
    let start = out.len();
    let _ = write!(out, "{v:.decimals$}");
    if decimals > 0 {
        let trimmed_len = out[start..]
            .trim_end_matches('0')
            .trim_end_matches('.')
            .len();
        out.truncate(start + trimmed_len);
    }
}

fn write_g6_general(out: &mut String, v: f64) {
    // `{:.5e}` rounds to 6 significant digits exactly like printf; its exponent decides the
    // notation as %g does.
    let mut buf = StackBuf::default();
    let _ = write!(buf, "{v:.5e}");
    let sci = buf.as_str();
    let (mantissa, exp) = match sci.split_once('e') {
        Some((m, e)) => (m, e.parse::<i32>().unwrap_or(0)),
        None => (sci, 0),
    };
    if (-4..6).contains(&exp) {
        write_fixed_trimmed(out, v, (5 - exp) as usize);
    } else {
        let m = mantissa.trim_end_matches('0').trim_end_matches('.');
        let _ = write!(
            out,
            "{m}e{}{:02}",
            if exp < 0 { '-' } else { '+' },
            exp.abs()
        );
    }
}

/// A small fixed buffer so that the rare exponent-form numbers need no heap allocation.
#[derive(Default)]
struct StackBuf {
    bytes: [u8; 32],
    len: usize,
}

impl StackBuf {
    fn as_str(&self) -> &str {
        std::str::from_utf8(&self.bytes[..self.len]).unwrap_or("")
    }
}

impl Write for StackBuf {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        let end = self.len + s.len();
        if end > self.bytes.len() {
            return Err(std::fmt::Error);
        }
        self.bytes[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g(v: f64) -> String {
        let mut s = String::new();
        write_g6(&mut s, v);
        s
    }

    #[test]
    fn prints_like_cpp_ostream() {
        assert_eq!(g(125.09596), "125.096");
        assert_eq!(g(0.0125), "0.0125");
        assert_eq!(g(8000.0), "8000");
        assert_eq!(g(-0.0), "-0");
        assert_eq!(g(0.0), "0");
        assert_eq!(g(11.100000000000001), "11.1");
        assert_eq!(g(-0.554), "-0.554");
        assert_eq!(g(130600.0), "130600");
        assert_eq!(g(1234567.0), "1.23457e+06");
        assert_eq!(g(0.00001234), "1.234e-05");
        assert_eq!(g(0.0001), "0.0001");
        assert_eq!(g(99999.94), "99999.9");
        assert_eq!(g(99999.95), "99999.9");
        assert_eq!(g(99999.96), "100000");
        assert_eq!(g(999999.4), "999999");
        assert_eq!(g(999999.6), "1e+06");
        assert_eq!(g(1e-5), "1e-05");
        assert_eq!(g(9.9999996), "10");
        assert_eq!(g(0.30000000000000004), "0.3");
        assert_eq!(g(-57.0), "-57");
    }

    #[test]
    fn short_decimals_print_like_the_general_path() {
        let mut x = 0.000_1_f64;
        while x < 2e6 {
            for v in [
                x,
                -x,
                quantize(x, 0.1),
                quantize(x, 0.01),
                -quantize(x, 0.02),
            ] {
                // The general path is %g itself (round to 6 digits, then choose the notation).
                let mut fast = String::new();
                write_g6(&mut fast, v);
                let mut general = String::new();
                write_g6_general(&mut general, v);
                assert_eq!(fast, general, "{v:e}");
            }
            x *= 1.000_71;
        }
        let mut s = String::new();
        write_g6(&mut s, 0.1);
        s.push(' ');
        write_g6(&mut s, 10.0);
        s.push(' ');
        write_g6(&mut s, 0.0001);
        s.push(' ');
        write_g6(&mut s, -7.5);
        assert_eq!(s, "0.1 10 0.0001 -7.5");
    }

    #[test]
    fn fast_quantisation_agrees_with_division() {
        let mut x = 0.000_123_f64;
        while x < 5000.0 {
            for v in [x, -x, x.ln()] {
                for q in [0.1, 0.01, 0.02] {
                    assert_eq!(quantize_steps_fast(v, q, 1.0 / q), rint(v / q), "{v} {q}");
                }
            }
            x *= 1.000_37;
        }
        assert_eq!(quantize_steps_fast(0.25, 0.1, 10.0), rint(0.25 / 0.1));
    }

    #[test]
    fn rint_rounds_half_to_even() {
        for v in [
            0.49999999999999994,
            2.5000000000000004,
            -7.5,
            1e17 + 1.0,
            -1e300,
        ] {
            assert_eq!(rint(v).to_bits(), v.round_ties_even().to_bits(), "{v}");
        }
        assert_eq!(rint(0.5), 0.0);
        assert_eq!(rint(1.5), 2.0);
        assert_eq!(rint(2.5), 2.0);
        assert_eq!(rint(-0.5), -0.0);
        assert!(rint(-0.3).is_sign_negative());
    }

    #[test]
    fn normalizes_angles() {
        use std::f64::consts::PI;
        assert_eq!(normalize_angle_rad(PI), PI);
        assert!((normalize_angle_rad(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert!((normalize_angle_rad(-3.0 * PI / 2.0) - PI / 2.0).abs() < 1e-15);
    }
}
