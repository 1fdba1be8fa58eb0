//! Small angles: `sin` and `cos` together by their Taylor series, for the angle addition that
//! gives an exciter's force at the interior stages of a step from one `sin_cos` at its start.

/// The largest `|x|`, rad, for which [`sin_cos_small`] is accurate to an ulp or two: the first
/// neglected terms, `x¹³/13!` and `x¹⁴/14!`, are below `2.5e-18` there.
pub(crate) const SMALL_ANGLE_MAX_RAD: f64 = 0.25;

/// `(sin x, cos x)` for `|x| <= SMALL_ANGLE_MAX_RAD`, rad, by the series to `x¹¹` and `x¹²`: a
/// dozen multiply-adds, no range reduction, no table.
#[inline]
pub(crate) fn sin_cos_small(x: f64) -> (f64, f64) {
    debug_assert!(x.abs() <= SMALL_ANGLE_MAX_RAD);
    // 1/n! with the series' signs.
    const S3: f64 = -1.0 / 6.0;
    const S5: f64 = 1.0 / 120.0;
    const S7: f64 = -1.0 / 5040.0;
    const S9: f64 = 1.0 / 362_880.0;
    const S11: f64 = -1.0 / 39_916_800.0;
    const C2: f64 = -0.5;
    const C4: f64 = 1.0 / 24.0;
    const C6: f64 = -1.0 / 720.0;
    const C8: f64 = 1.0 / 40_320.0;
    const C10: f64 = -1.0 / 3_628_800.0;
    const C12: f64 = 1.0 / 479_001_600.0;
    // Estrin's scheme in z = x²: the pairs do not wait for each other, so the result comes
    // a few multiply-adds sooner than by Horner's rule (it is on a step's critical path).
    let z = x * x;
    let z2 = z * z;
    let z4 = z2 * z2;
    let ps = (S3 + z * S5) + z2 * (S7 + z * S9) + z4 * S11;
    let pc = (C2 + z * C4) + z2 * (C6 + z * C8) + z4 * (C10 + z * C12);
    (x + (x * z) * ps, 1.0 + z * pc)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against the standard library's correctly rounded (or nearly) `sin` and `cos`, over the
    /// whole range in steps that hit no special value: within two ulp of the result (the sine's
    /// ulp taken at the result, the cosine's at 1).
    #[test]
    fn the_series_agrees_with_sin_and_cos_to_two_ulp_over_the_small_range() {
        let n = 20_000;
        let mut worst_s: f64 = 0.0;
        let mut worst_c: f64 = 0.0;
        for k in -n..=n {
            let x = SMALL_ANGLE_MAX_RAD * k as f64 / n as f64;
            let (s, c) = sin_cos_small(x);
            let ulp_s = f64::EPSILON * x.sin().abs().max(f64::MIN_POSITIVE);
            worst_s = worst_s.max((s - x.sin()).abs() / ulp_s);
            worst_c = worst_c.max((c - x.cos()).abs() / f64::EPSILON);
        }
        assert!(worst_s <= 2.0, "sin: {worst_s} ulp");
        assert!(worst_c <= 2.0, "cos: {worst_c} ulp");
        assert_eq!(sin_cos_small(0.0), (0.0, 1.0));
    }
}
