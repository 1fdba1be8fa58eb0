//! Harmonics at exactly known frequencies over whole exciter periods, by least squares.
//!
//! Each channel is fitted with `mean + Σ_j (c_j cos(j φ/2) + s_j sin(j φ/2))`, `φ = 2π f (t − t0)`,
//! `j = 1 ..= J` (the subharmonic `f/2`, the fundamental `f`, `3f/2`, `2f`, ...), and optionally a
//! linear trend. Over a whole even number of periods these columns are orthogonal in the limit of
//! fine sampling, so the fit is the DFT at exactly those frequencies; unlike a sampled DFT it stays
//! exact for a signal made of them when a period is not a whole number of samples (a recording at
//! 3200 Hz of a 51 Hz exciter), and it simply leaves out samples that are gaps.

use nalgebra::{DMatrix, DVector};

/// One channel's coefficients; index `j - 1` holds the component at `j f / 2`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Harmonics {
    /// The mean.
    pub mean: f64,
    /// The trend's slope per second (0 without a trend column).
    pub trend_per_s: f64,
    /// Cosine coefficients.
    pub cos: Vec<f64>,
    /// Sine coefficients.
    pub sin: Vec<f64>,
}

impl Harmonics {
    /// Amplitude of the component at `j f / 2` (`j >= 1`).
    pub(super) fn amplitude(&self, j: usize) -> f64 {
        self.cos[j - 1].hypot(self.sin[j - 1])
    }

    /// The component at `j f / 2` as a phasor `X` with `x = Re(X e^{i j φ / 2})`: `(re, im)`.
    pub(super) fn phasor(&self, j: usize) -> (f64, f64) {
        (self.cos[j - 1], -self.sin[j - 1])
    }
}

/// The fit of every channel, and how many samples it used.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Fit {
    /// Per channel, in the order given.
    pub channels: Vec<Harmonics>,
    /// Samples in `[t0, t_end)` where every channel is finite.
    pub used: usize,
    /// Samples in `[t0, t_end)` left out (some channel not finite).
    pub skipped: usize,
}

/// Fits `half_harmonics` components (`j = 1 ..= J`) to each of `channels` on the samples with
/// `t0 <= t < t_end` where every channel is finite; `trend[k]` gives channel `k` a linear trend
/// column. `None` when the normal equations are singular (too few samples for the columns).
pub(crate) fn fit(
    time_s: &[f64],
    channels: &[&[f64]],
    trend: &[bool],
    t0_s: f64,
    t_end_s: f64,
    freq_hz: f64,
    half_harmonics: usize,
) -> Option<Fit> {
    let jn = half_harmonics;
    // Columns: 1, τ, then cos/sin pairs; τ in [-1, 1] over the window keeps them of one size.
    let cols = 2 + 2 * jn;
    let mid = 0.5 * (t0_s + t_end_s);
    let half = 0.5 * (t_end_s - t0_s);
    let w = std::f64::consts::PI * freq_hz;
    let mut gram = DMatrix::<f64>::zeros(cols, cols);
    let mut rhs: Vec<DVector<f64>> = vec![DVector::zeros(cols); channels.len()];
    let mut row = vec![0.0; cols];
    let (mut used, mut skipped) = (0, 0);
    let lo = time_s.partition_point(|&t| t < t0_s);
    let hi = time_s.partition_point(|&t| t < t_end_s);
    for i in lo..hi {
        if channels.iter().any(|c| !c[i].is_finite()) {
            skipped += 1;
            continue;
        }
        used += 1;
        let t = time_s[i];
        row[0] = 1.0;
        row[1] = (t - mid) / half;
        let phase = w * (t - t0_s);
        for j in 1..=jn {
            let (s, c) = (j as f64 * phase).sin_cos();
            row[2 * j] = c;
            row[2 * j + 1] = s;
        }
        for a in 0..cols {
            for b in a..cols {
                gram[(a, b)] += row[a] * row[b];
            }
            for (r, c) in rhs.iter_mut().zip(channels) {
                r[a] += row[a] * c[i];
            }
        }
    }
    for a in 0..cols {
        for b in 0..a {
            gram[(a, b)] = gram[(b, a)];
        }
    }
    // Channels without a trend use the system with the τ row and column taken out.
    let keep: Vec<usize> = (0..cols).filter(|&k| k != 1).collect();
    let reduced = gram.select_rows(&keep).select_columns(&keep);
    let full = gram.cholesky();
    let part = reduced.cholesky();
    let mut out = Vec::with_capacity(channels.len());
    for (k, r) in rhs.iter().enumerate() {
        let x: Vec<f64> = if trend.get(k).copied().unwrap_or(false) {
            full.as_ref()?.solve(r).iter().copied().collect()
        } else {
            let sol = part.as_ref()?.solve(&r.select_rows(&keep));
            let mut x = vec![0.0; cols];
            for (slot, v) in keep.iter().zip(sol.iter()) {
                x[*slot] = *v;
            }
            x
        };
        out.push(Harmonics {
            mean: x[0],
            trend_per_s: x[1] / half,
            cos: (1..=jn).map(|j| x[2 * j]).collect(),
            sin: (1..=jn).map(|j| x[2 * j + 1]).collect(),
        });
    }
    Some(Fit {
        channels: out,
        used,
        skipped,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sum of known components at 3200 Hz of a 51 Hz exciter (62.7 samples per period, so no
    /// period is a whole number of samples) comes back to rounding, gaps and all.
    #[test]
    fn known_components_come_back_exactly_off_the_sample_grid() {
        let f = 51.0;
        let dt = 1.0 / 3200.0;
        let w = std::f64::consts::TAU * f;
        let t: Vec<f64> = (0..1700).map(|i| 0.013 + i as f64 * dt).collect();
        let mut x: Vec<f64> = t
            .iter()
            .map(|&t| {
                let p = w * (t - 0.013);
                9.81 + 3.0 * (0.5 * p + 0.4).sin()
                    + 40.0 * (p - 1.1).cos()
                    + 7.0 * (2.0 * p + 2.0).sin()
                    + 0.5 * (5.0 * p).cos()
            })
            .collect();
        x[100] = f64::NAN;
        x[900] = f64::INFINITY;
        let trend: Vec<f64> = t.iter().map(|&t| 2e-3 * t - 1e-3).collect();
        let t_end = 0.013 + 26.0 / f;
        let fit = fit(&t, &[&x, &trend], &[false, true], 0.013, t_end, f, 16).unwrap();
        assert_eq!(fit.skipped, 2);
        let h = &fit.channels[0];
        assert!((h.mean - 9.81).abs() < 1e-10);
        for (j, want) in [
            (1, 3.0),
            (2, 40.0),
            (3, 0.0),
            (4, 7.0),
            (10, 0.5),
            (16, 0.0),
        ] {
            assert!(
                (h.amplitude(j) - want).abs() < 1e-9,
                "j = {j}: {} vs {want}",
                h.amplitude(j)
            );
        }
        // 40 cos(p - 1.1) = Re(40 e^{-1.1 i} e^{ip}).
        let (re, im) = h.phasor(2);
        assert!(
            (re - 40.0 * (1.1f64).cos()).abs() < 1e-9 && (im + 40.0 * (1.1f64).sin()).abs() < 1e-9
        );
        let d = &fit.channels[1];
        assert!((d.trend_per_s - 2e-3).abs() < 1e-12, "{}", d.trend_per_s);
        assert!(d.amplitude(2) < 1e-12);
    }
}
