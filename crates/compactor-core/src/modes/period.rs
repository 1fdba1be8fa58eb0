//! The period test on stroboscopic samples ([`detect_period`]), and where in a period to cut a
//! run or a signal so that no impact straddles the cut ([`quiet_offset`]).

use super::ClassifyOptions;
use crate::model::Transition;

/// How far `samples` are from period `p`: the largest span of a residue class mod `p` over the
/// last `opts.window(p)` samples, relative to the component scale (`NaN` counts as infinite).
/// `None` when there are too few samples.
pub(crate) fn period_residual<S: AsRef<[f64]>>(
    samples: &[S],
    scale: &S,
    p: usize,
    opts: &ClassifyOptions,
) -> Option<f64> {
    let n = samples.len();
    let w = opts.window(p);
    if w > n || p == 0 {
        return None;
    }
    let win = &samples[n - w..];
    let scale = scale.as_ref();
    let mut worst: f64 = 0.0;
    for c in 0..p {
        for i in 0..scale.len() {
            let mut lo = f64::INFINITY;
            let mut hi = f64::NEG_INFINITY;
            for x in win.iter().skip(c).step_by(p) {
                lo = lo.min(x.as_ref()[i]);
                hi = hi.max(x.as_ref()[i]);
            }
            let r = (hi - lo) / scale[i];
            // NaN (a gap or a blown-up run) never passes.
            worst = if r.is_nan() {
                f64::INFINITY
            } else {
                worst.max(r)
            };
        }
    }
    Some(worst)
}

/// The smallest period `p <= p_max` of `samples` (oldest first): over the last
/// `opts.window(p)` samples each residue class mod `p` spans less than `rel_tol · scale[i]` in
/// every component `i`, **and** every proper divisor `d` of `p` fails clearly (residual above
/// `DIVISOR_MARGIN · rel_tol`). A divisor that fails only narrowly means the sequence is still
/// converging onto period `d` (a decaying oscillation whose phase nearly returns after `p`
/// periods passes the test at `p` first): then no period is reported yet. `None` when no `p`
/// passes, the answer is not yet clear, or there are too few samples for the `p` that could.
pub(crate) fn detect_period<S: AsRef<[f64]>>(
    samples: &[S],
    scale: &S,
    opts: &ClassifyOptions,
) -> Option<usize> {
    let mut residual = vec![f64::NAN; opts.p_max + 1];
    for p in 1..=opts.p_max {
        let r = period_residual(samples, scale, p, opts)?;
        residual[p] = r;
        if r <= opts.rel_tol {
            // 100 tolerances for a simulation (1e-3 of the scale); for a noisy signal, whose
            // tolerance is per cent, at most half the scale (or twice the tolerance).
            let margin = (DIVISOR_MARGIN * opts.rel_tol).min(0.5f64.max(2.0 * opts.rel_tol));
            let clear = (1..p).filter(|d| p % d == 0).all(|d| residual[d] > margin);
            return clear.then_some(p);
        }
    }
    None
}

/// A proper divisor of a detected period must miss by more than this many tolerances.
pub(crate) const DIVISOR_MARGIN: f64 = 100.0;

/// The offset into a period, as a fraction, farthest from every event of `events`.
pub(crate) fn quiet_offset<E: Transition>(events: &[E], period_s: f64) -> f64 {
    const BINS: usize = 64;
    let mut hist = [0usize; BINS];
    for e in events {
        let phase = (e.t_s() / period_s).rem_euclid(1.0);
        hist[((phase * BINS as f64) as usize).min(BINS - 1)] += 1;
    }
    quietest_phase(&hist)
}

/// The phase, as a fraction of a period, in the middle of the longest circular run of the
/// least-populated bins of `hist`: as far as possible from the edges of any contact (cutting
/// next to an impact would let the sampling jitter of its steep front into the neighbouring
/// period's peak).
pub(super) fn quietest_phase(hist: &[usize]) -> f64 {
    let n = hist.len();
    let Some(&least) = hist.iter().min() else {
        return 0.0;
    };
    if hist.iter().all(|&h| h == least) {
        return 0.0;
    }
    // Start scanning after a bin above the minimum, so that no run wraps past the scan's end.
    let start = (0..n).find(|&b| hist[b] > least).unwrap_or(0) + 1;
    let (mut best, mut run, mut best_mid) = (0usize, 0usize, 0.0);
    for j in 0..n {
        let b = (start + j) % n;
        if hist[b] == least {
            run += 1;
            if run > best {
                best = run;
                // The run covers bins b+1-run ..= b; its middle, as a phase:
                best_mid = (b + 1) as f64 - run as f64 / 2.0;
            }
        } else {
            run = 0;
        }
    }
    (best_mid / n as f64).rem_euclid(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts() -> ClassifyOptions {
        ClassifyOptions::default()
    }

    #[test]
    fn the_cut_goes_to_the_middle_of_the_longest_quiet_run_even_across_the_wrap() {
        // Equal bins: the start.
        assert_eq!(quietest_phase(&[3, 3, 3, 3]), 0.0);
        // Contact in bins 2..=3 of 8: the quiet run is 4..=7 then 0..=1 (across the wrap), from
        // phase 4/8 to 10/8; its middle is 7/8.
        let ph = quietest_phase(&[0, 0, 5, 9, 0, 0, 0, 0]);
        assert!((ph - 7.0 / 8.0).abs() < 1e-12, "{ph}");
        // Contact in bins 0 and 5 of 8: runs 1..=4 (4 bins) and 6..=7 (2): middle of 1..=4 is 3/8.
        let ph = quietest_phase(&[4, 0, 0, 0, 0, 1, 0, 0]);
        assert!((ph - 3.0 / 8.0).abs() < 1e-12, "{ph}");
        // The least-populated bins need not be empty.
        let ph = quietest_phase(&[9, 2, 2, 9, 9, 9, 9, 9]);
        assert!((ph - 2.0 / 8.0).abs() < 1e-12, "{ph}");
    }

    #[test]
    fn constructed_period_two_is_period_two() {
        let s: Vec<[f64; 2]> = (0..60)
            .map(|k| if k % 2 == 0 { [1.0, 0.0] } else { [-1.0, 0.5] })
            .collect();
        assert_eq!(detect_period(&s, &[2.0, 0.5], &opts()), Some(2));
    }

    #[test]
    fn a_period_three_sequence_is_period_three_not_one_or_six() {
        // Three distinct points visited in turn, with a small jitter below the tolerance.
        let pts = [[1.0, 0.0, 0.5], [-0.5, 0.8, 0.1], [-0.5, -0.8, -0.6]];
        let samples: Vec<[f64; 3]> = (0..120)
            .map(|k| pts[k % 3].map(|v| v + 1e-6 * ((k * 7) % 5) as f64))
            .collect();
        assert_eq!(detect_period(&samples, &[1.0; 3], &opts()), Some(3));
        // Broken once in the window: no period.
        let mut broken = samples.clone();
        broken[117][1] += 0.3;
        assert_eq!(detect_period(&broken, &[1.0; 3], &opts()), None);
    }

    #[test]
    fn period_nine_and_twelve_are_found_not_their_multiples() {
        for p in [9usize, 12, 32] {
            let s: Vec<[f64; 1]> = (0..200).map(|k| [((k % p) as f64).sin()]).collect();
            assert_eq!(detect_period(&s, &[2.0], &opts()), Some(p));
        }
    }

    #[test]
    fn decaying_rotation_is_not_taken_for_its_near_return_period() {
        // A period-1 orbit plus a transient rotating by 2π/7 per period and decaying slowly:
        // after 7 periods the phase returns and only the decay remains, which is below the
        // tolerance at lag 7 while lag 1 misses narrowly. That is not a period-7 orbit.
        let s: Vec<[f64; 1]> = (0..60)
            .map(|k| {
                let k = k as f64;
                [1.0 + 3e-5 * 0.9995f64.powf(k) * (std::f64::consts::TAU * k / 7.0).cos()]
            })
            .collect();
        let o = opts();
        assert!(period_residual(&s, &[1.0], 7, &o).unwrap() < o.rel_tol);
        assert!(period_residual(&s, &[1.0], 1, &o).unwrap() > o.rel_tol);
        assert_eq!(detect_period(&s, &[1.0], &o), None);
    }

    #[test]
    fn random_sequence_is_not_periodic() {
        // xorshift: deterministic, no dependency.
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        let s: Vec<[f64; 3]> = (0..400)
            .map(|_| {
                let mut v = [0.0; 3];
                for c in v.iter_mut() {
                    x ^= x << 13;
                    x ^= x >> 7;
                    x ^= x << 17;
                    *c = (x >> 11) as f64 / (1u64 << 53) as f64;
                }
                v
            })
            .collect();
        assert_eq!(detect_period(&s, &[1.0; 3], &opts()), None);
    }

    #[test]
    fn slow_drift_is_not_a_period_even_when_neighbours_agree() {
        // Period-1 samples decaying as 0.999^k: neighbours differ by 1e-3 of the deviation, but
        // the residue class drifts across the window.
        let s: Vec<[f64; 1]> = (0..100).map(|k| [1.0 + 0.05 * 0.999f64.powi(k)]).collect();
        assert_eq!(
            detect_period(
                &s,
                &[1.0],
                &ClassifyOptions {
                    rel_tol: 1e-4,
                    ..opts()
                }
            ),
            None
        );
    }
}
