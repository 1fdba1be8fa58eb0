//! Cheap elementary functions for the inner loop, each exact to a stated bound and built from
//! `+`, `*` and bit operations only (so they give the same bits on every platform, unlike a
//! platform's `libm`).
//!
//! - [`small_angle_sin_cos`]: `sin a` and `cos a` for `|a| <= SMALL_ANGLE_RAD` by their Taylor
//!   series, for the exciter's stages by angle addition.
//! - [`ln_approx`] and [`exp_approx`]: the step-size controller's logarithm and exponential, to a
//!   relative 1e-9 (the controller's factor is a heuristic clamped to `[0.1, 5]`; `libm`'s last
//!   bits buy nothing there and cost a fifth of a step).

/// The largest angle [`small_angle_sin_cos`] takes, rad.
pub const SMALL_ANGLE_RAD: f64 = 0.25;

/// `(sin a, cos a)` for `|a| <= SMALL_ANGLE_RAD`, within 2e-17 of the exact values (the first
/// omitted terms, `a^13 / 13!` and `a^14 / 14!`, are below 3e-18 there).
#[inline]
pub fn small_angle_sin_cos(a: f64) -> (f64, f64) {
    debug_assert!(a.abs() <= SMALL_ANGLE_RAD);
    const S1: f64 = -1.0 / 6.0;
    const S2: f64 = 1.0 / 120.0;
    const S3: f64 = -1.0 / 5040.0;
    const S4: f64 = 1.0 / 362_880.0;
    const S5: f64 = -1.0 / 39_916_800.0;
    const C1: f64 = -0.5;
    const C2: f64 = 1.0 / 24.0;
    const C3: f64 = -1.0 / 720.0;
    const C4: f64 = 1.0 / 40_320.0;
    const C5: f64 = -1.0 / 3_628_800.0;
    const C6: f64 = 1.0 / 479_001_600.0;
    let z = a * a;
    let s = a + a * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * S5))));
    let c = 1.0 + z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    (s, c)
}

/// `ln x` for a finite `x > 0` (normal or subnormal), to a relative 1e-9 of `|ln x|` plus 1e-12.
///
/// `x = m 2^e` with `m` in `[√½, √2)`, and `ln m = 2 atanh s` with `s = (m-1)/(m+1)`,
/// `|s| <= 0.172`, by its series to `s^11` (the first omitted term, `2 s^13 / 13`, is below
/// 2e-11).
#[inline]
pub fn ln_approx(x: f64) -> f64 {
    debug_assert!(x > 0.0 && x.is_finite());
    const LN2: f64 = std::f64::consts::LN_2;
    // Subnormals: scale up by 2^54 first.
    let (x, e_bias) = if x < f64::MIN_POSITIVE {
        (x * 18_014_398_509_481_984.0, -54)
    } else {
        (x, 0)
    };
    let bits = x.to_bits();
    let mut e = ((bits >> 52) & 0x7ff) as i64 - 1023 + e_bias;
    let mut m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    if m >= std::f64::consts::SQRT_2 {
        m *= 0.5;
        e += 1;
    }
    let s = (m - 1.0) / (m + 1.0);
    let z = s * s;
    let ln_m = 2.0
        * s
        * (1.0 + z * (1.0 / 3.0 + z * (1.0 / 5.0 + z * (1.0 / 7.0 + z * (1.0 / 9.0 + z / 11.0)))));
    e as f64 * LN2 + ln_m
}

/// `exp x` to a relative 1e-12, for `x` in `[-700, 700]` (clamped there).
///
/// `x = k ln 2 + r` with `|r| <= ln 2 / 2`, `exp r` by its series to `r^11`, times `2^k` built
/// from bits.
#[inline]
pub fn exp_approx(x: f64) -> f64 {
    const LN2: f64 = std::f64::consts::LN_2;
    let x = x.clamp(-700.0, 700.0);
    let k = (x * std::f64::consts::LOG2_E).round();
    let r = x - k * LN2;
    let mut p = 1.0 / 39_916_800.0;
    for d in [
        1.0 / 3_628_800.0,
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
        1.0,
        1.0,
    ] {
        p = p * r + d;
    }
    // 2^k for k in [-1010, 1010]: two factors keep each exponent in the normal range.
    let k = k as i64;
    let k1 = k / 2;
    let k2 = k - k1;
    let pow2 = |n: i64| f64::from_bits(((n + 1023) as u64) << 52);
    p * pow2(k1) * pow2(k2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_angles_match_libm_to_two_units_in_the_last_place() {
        let n = 20_001;
        for i in 0..n {
            let a = SMALL_ANGLE_RAD * (2.0 * i as f64 / (n - 1) as f64 - 1.0);
            let (s, c) = small_angle_sin_cos(a);
            assert!(
                (s - a.sin()).abs() <= 2.0 * f64::EPSILON * a.abs().max(1e-300),
                "sin {a}"
            );
            assert!((c - a.cos()).abs() <= 2.0 * f64::EPSILON, "cos {a}");
        }
        assert_eq!(small_angle_sin_cos(0.0), (0.0, 1.0));
    }

    #[test]
    fn ln_and_exp_match_libm_over_the_controllers_range() {
        // The controller takes ln of errors from 1e-300 to ~1e3 and exp of -120..+2.
        let mut x = 1e-310;
        while x < 1e300 {
            let (a, b) = (ln_approx(x), x.ln());
            assert!(
                (a - b).abs() <= 1e-9 * b.abs() + 1e-12,
                "ln {x}: {a} vs {b}"
            );
            x *= 1.37;
        }
        for &x in &[
            1.0,
            0.5,
            2.0,
            std::f64::consts::SQRT_2,
            0.999_999_999,
            1.000_000_001,
        ] {
            let (a, b) = (ln_approx(x), x.ln());
            assert!(
                (a - b).abs() <= 1e-9 * b.abs() + 1e-12,
                "ln {x}: {a} vs {b}"
            );
        }
        let mut x = -700.0;
        while x <= 700.0 {
            let (a, b) = (exp_approx(x), x.exp());
            assert!((a - b).abs() <= 1e-12 * b, "exp {x}: {a} vs {b}");
            x += 0.173;
        }
        assert_eq!(exp_approx(0.0), 1.0);
    }
}
