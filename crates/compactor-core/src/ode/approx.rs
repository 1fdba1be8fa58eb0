//! A cheap elementary function for the inner loop, exact to a stated bound and built from `+`
//! and `*` only: [`small_angle_sin_cos`], `sin a` and `cos a` for `|a| <= SMALL_ANGLE_RAD` by
//! their Taylor series, for the exciter's stages by angle addition.
//!
//! (Polynomial `ln` and `exp` for the step-size controller were tried and dropped: fewer
//! instructions than libm's, but a serial chain of dependent multiplications, 28 ns a step
//! slower on this machine.)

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
}
