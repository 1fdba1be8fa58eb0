//! [`classify_force_signal`]: the period test on a sampled soil force alone, for measured
//! recordings.

use serde::Serialize;

use super::period::{detect_period, quietest_phase};
use super::{ClassifyOptions, Mode};

/// Period and touchdowns of a sampled soil-force signal (simulated or measured).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ForceSignalClass {
    /// The mode (only the force-derivable labels: never chaotic, since no exponent is known).
    pub mode: Mode,
    /// Period in exciter periods, if one repeats.
    pub period: Option<u32>,
    /// Touchdowns per `period` periods (per period when none).
    pub touchdowns: Option<u32>,
    /// Exciter periods in the signal.
    pub periods: usize,
}

/// Classifies a soil-force signal `f_b_n` on `time_s` with exciter period `period_s`, starting at
/// `t0_s` (an exciter-angle reference, e.g. a zero of the exciter phase). The periods are cut at
/// the exciter phase where contact is rarest (so an impact is never split between two periods),
/// and each period is described by its peak force, its contact fraction (time above
/// `contact_threshold_n`) and its touchdowns (rises through the threshold); the period test runs
/// on these descriptors with tolerance `rel_tol` (of the peak-force range, and absolute on the
/// contact fraction and touchdowns). Descriptors, unlike the force at fixed phases, do not care
/// about the sub-millisecond jitter of real impacts: `1e-4` suits a simulation, a measurement
/// needs some per cent.
pub fn classify_force_signal(
    time_s: &[f64],
    f_b_n: &[f64],
    t0_s: f64,
    period_s: f64,
    contact_threshold_n: f64,
    rel_tol: f64,
    p_max: usize,
) -> ForceSignalClass {
    // Cut the periods where contact is rarest, so that no impact straddles a boundary (its tail
    // would count as the next period's peak): shift t0 to the start of the exciter-phase bin
    // with the fewest contact samples.
    const BINS: usize = 32;
    let mut hist = [0usize; BINS];
    for (t, f) in time_s.iter().zip(f_b_n) {
        if *f > contact_threshold_n {
            let ph = ((t - t0_s) / period_s).rem_euclid(1.0);
            hist[((ph * BINS as f64) as usize).min(BINS - 1)] += 1;
        }
    }
    let quiet = quietest_phase(&hist);
    let t0_s = t0_s + quiet * period_s;
    let n_periods = if time_s.is_empty() {
        0
    } else {
        // A signal ending on a period boundary holds that period (to 1e-9 of a period).
        (((time_s[time_s.len() - 1] - t0_s) / period_s + 1e-9)
            .floor()
            .max(0.0)) as usize
    };
    // [peak force, contact fraction, touchdowns] per period.
    let mut desc = vec![[f64::NEG_INFINITY, 0.0, 0.0]; n_periods];
    let mut samples = vec![0usize; n_periods];
    for w in 0..time_s.len() {
        let k = ((time_s[w] - t0_s) / period_s + 1e-9).floor();
        if k < 0.0 || k as usize >= n_periods || !f_b_n[w].is_finite() {
            continue;
        }
        let d = &mut desc[k as usize];
        d[0] = d[0].max(f_b_n[w]);
        samples[k as usize] += 1;
        if f_b_n[w] > contact_threshold_n {
            d[1] += 1.0;
            if w > 0 && f_b_n[w - 1] <= contact_threshold_n {
                d[2] += 1.0;
            }
        }
    }
    for (d, &n) in desc.iter_mut().zip(&samples) {
        d[1] /= n.max(1) as f64;
    }
    let lo = f_b_n
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(f64::INFINITY, f64::min);
    let hi = f_b_n
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    let range = (hi - lo).max(f64::MIN_POSITIVE);
    let opts = ClassifyOptions {
        p_max,
        rel_tol,
        repeats: 3,
        min_window: 6,
        ..Default::default()
    };
    // Touchdowns are integers: a tolerance below one keeps them exact.
    let period = detect_period(&desc, &[range, 1.0, 1.0], &opts);
    let flies = lo <= contact_threshold_n;
    let td = |from: usize| desc[from..].iter().map(|d| d[2]).sum::<f64>().round() as u32;
    let (mode, touchdowns) = match period {
        Some(p) => {
            let t = td(n_periods - p);
            let mode = if !flies {
                Mode::ContinuousContact
            } else {
                match p {
                    1 => Mode::PeriodicLossOfContact,
                    2 if t < 2 => Mode::DoubleJump,
                    2 => Mode::Period2Alternating,
                    _ => Mode::PeriodN,
                }
            };
            (mode, Some(t))
        }
        None if n_periods == 0 => (Mode::Unresolved, None),
        None => {
            let t = (td(0) as f64 / n_periods as f64).round() as u32;
            (
                if flies {
                    Mode::Unresolved
                } else {
                    Mode::ContinuousContact
                },
                Some(t),
            )
        }
    };
    ForceSignalClass {
        mode,
        period: period.map(|p| p as u32),
        touchdowns,
        periods: n_periods,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn force_signal_of_a_double_jump_is_period_two_with_one_touchdown() {
        // A half-sine spike every other period, zero otherwise.
        let t: Vec<f64> = (0..20_000).map(|i| i as f64 * 1e-4).collect();
        let period = 0.02;
        let f: Vec<f64> = t
            .iter()
            .map(|&t| {
                let ph = (t / period) % 2.0;
                if ph < 0.3 {
                    5e4 * (std::f64::consts::PI * ph / 0.3).sin()
                } else {
                    0.0
                }
            })
            .collect();
        let c = classify_force_signal(&t, &f, 0.0, period, 100.0, 1e-3, 32);
        assert_eq!(c.period, Some(2), "{c:?}");
        assert_eq!(c.touchdowns, Some(1));
        assert_eq!(c.mode, Mode::DoubleJump);
    }
}
