//! C4.5's pessimistic error estimate (`weka.core.Stats.addErrs`) and the inverse normal CDF it
//! needs (Cephes `ndtri`, as in `weka.core.Statistics.normalInverse`).

// The Cephes coefficients are kept digit for digit as Weka prints them.
#![allow(clippy::excessive_precision)]

/// Extra errors predicted at a node of weight `n` with `e` training errors, for the confidence
/// factor `cf` (Weka passes it as a Java float; callers give the float widened to f64).
pub fn add_errs(n: f64, e: f64, cf: f32) -> f64 {
    if cf > 0.5 {
        // Weka warns and leaves the estimate unmodified for such values.
        return 0.0;
    }
    let cf64 = f64::from(cf);
    if e < 1.0 {
        // Base case from the Documenta Geigy tables; C4.5 interpolates linearly up to e = 1.
        let base = n * (1.0 - cf64.powf(1.0 / n));
        if e == 0.0 {
            return base;
        }
        return base + e * (add_errs(n, 1.0, cf) - base);
    }
    if e + 0.5 >= n {
        return (n - e).max(0.0);
    }
    // `1 - CF` is evaluated in float arithmetic in Weka.
    let z = normal_inverse(f64::from(1.0f32 - cf));
    let f = (e + 0.5) / n;
    let r =
        (f + (z * z) / (2.0 * n) + z * ((f / n) - (f * f / n) + (z * z / (4.0 * n * n))).sqrt())
            / (1.0 + (z * z) / n);
    (r * n) - e
}

const P0: [f64; 5] = [
    -5.996_335_010_141_079e1,
    9.800_107_541_859_997e1,
    -5.667_628_574_690_703e1,
    1.393_126_093_872_797e1,
    -1.239_165_838_673_812_5,
];
const Q0: [f64; 8] = [
    1.954_488_583_381_417_6,
    4.676_279_128_988_815,
    8.636_024_213_908_905e1,
    -2.254_626_878_541_193_7e2,
    2.002_602_123_800_606_6e2,
    -8.203_722_561_683_334e1,
    1.590_562_251_262_117e1,
    -1.183_316_211_213_3,
];
const P1: [f64; 9] = [
    4.055_448_923_059_624_5,
    3.152_510_945_998_938_8e1,
    5.716_281_922_464_213e1,
    4.408_050_738_932_008e1,
    1.468_495_619_288_580_3e1,
    2.186_633_068_507_902_5,
    -1.402_560_791_713_545e-1,
    -3.504_246_268_278_482e-2,
    -8.574_567_851_546_854_5e-4,
];
const Q1: [f64; 8] = [
    1.577_998_832_564_667_5e1,
    4.539_076_351_288_792e1,
    4.131_720_382_546_72e1,
    1.504_253_856_929_075e1,
    2.504_649_462_083_094,
    -1.421_829_228_547_878e-1,
    -3.808_064_076_915_783e-2,
    -9.332_594_808_954_574e-4,
];
const P2: [f64; 9] = [
    3.237_748_917_769_460_3,
    6.915_228_890_689_842,
    3.938_810_252_924_744_4,
    1.333_034_608_158_075_5,
    2.014_853_895_491_790_8e-1,
    1.237_166_348_178_200_3e-2,
    3.015_815_535_082_354_3e-4,
    2.658_069_746_867_375_5e-6,
    6.239_745_391_849_833e-9,
];
const Q2: [f64; 8] = [
    6.024_270_393_647_42,
    3.679_835_638_561_608_7,
    1.377_020_994_890_813_2,
    2.162_369_935_944_966_3e-1,
    1.342_040_060_885_431_8e-2,
    3.280_144_646_821_277_4e-4,
    2.892_478_647_453_806_8e-6,
    6.790_194_080_099_813e-9,
];

fn polevl(x: f64, coef: &[f64]) -> f64 {
    coef.iter().fold(0.0, |acc, c| acc * x + c)
}

fn p1evl(x: f64, coef: &[f64]) -> f64 {
    coef.iter().fold(1.0, |acc, c| acc * x + c)
}

/// The x with Φ(x) = y for 0 < y < 1 (Cephes `ndtri`, the algorithm Weka uses). Returns NaN
/// outside (0, 1).
pub fn normal_inverse(y0: f64) -> f64 {
    if !(y0 > 0.0 && y0 < 1.0) {
        return f64::NAN;
    }
    let s2pi = (2.0 * std::f64::consts::PI).sqrt();
    let exp_m2 = 0.135_335_283_236_612_7;
    let mut y = y0;
    let mut negate = true;
    if y > 1.0 - exp_m2 {
        y = 1.0 - y;
        negate = false;
    }
    if y > exp_m2 {
        y -= 0.5;
        let y2 = y * y;
        let x = y + y * (y2 * polevl(y2, &P0) / p1evl(y2, &Q0));
        return x * s2pi;
    }
    let x = (-2.0 * y.ln()).sqrt();
    let x0 = x - x.ln() / x;
    let z = 1.0 / x;
    let x1 = if x < 8.0 {
        z * polevl(z, &P1) / p1evl(z, &Q1)
    } else {
        z * polevl(z, &P2) / p1evl(z, &Q2)
    };
    let r = x0 - x1;
    if negate {
        -r
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_close(got: f64, expected: f64) {
        assert!(
            (got - expected).abs() < 1e-12,
            "got {got}, expected {expected}"
        );
    }

    #[test]
    fn check_z_values_from_part_md() {
        check_close(
            normal_inverse(f64::from(1.0f32 - 0.25f32)),
            0.6744897501960816,
        );
        check_close(
            normal_inverse(f64::from(1.0f32 - 0.1f32)),
            1.281551429692279,
        );
        check_close(
            normal_inverse(f64::from(1.0f32 - 0.05f32)),
            1.6448535113665226,
        );
    }

    #[test]
    fn check_add_errs_values_from_part_md() {
        check_close(add_errs(10.0, 0.0, 0.25), 1.2944943670387588);
        check_close(add_errs(10.0, 1.0, 0.25), 1.4125615010094896);
        check_close(add_errs(100.0, 5.0, 0.25), 2.2489270283540783);
        check_close(add_errs(2.0, 0.0, 0.25), 1.0);
        check_close(add_errs(1.0, 0.0, 0.25), 0.75);
        check_close(add_errs(6.0, 1.0, 0.25), 1.3035065579682552);
        check_close(add_errs(100.0, 5.0, 0.1), 4.20490304290392);
        assert_eq!(add_errs(10.0, 1.0, 0.6), 0.0);
    }
}
