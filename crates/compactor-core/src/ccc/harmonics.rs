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

/// [`fit`] without a trend on `n` uniform samples from `t0_s` that span whole cycles of `f/2`
/// (the `n` from the sample rate): the columns are then orthogonal on the samples, so the fit
/// is the DFT at `j f / 2`, computed directly (the powers of `e^{iφ}` by recurrence) at a tenth
/// of the normal equations' cost. Only the components up to `computed` (at most
/// `half_harmonics`) are computed, the rest left zero: on orthogonal columns each is the same
/// whether the others are computed or not. `None` when a sample is not finite, or there are
/// fewer than four samples per fitted component (the caller then fits).
pub(crate) fn uniform_cycle(
    time_s: &[f64],
    channels: &[&[f64]],
    t0_s: f64,
    t_end_s: f64,
    freq_hz: f64,
    half_harmonics: usize,
    computed: usize,
) -> Option<Fit> {
    let n_all = time_s.len();
    if n_all < 2 {
        return None;
    }
    let rate = (n_all - 1) as f64 / (time_s[n_all - 1] - time_s[0]);
    let lo = time_s.partition_point(|&t| t < t0_s);
    let n = ((t_end_s - t0_s) * rate).round() as usize;
    if n < 4 * half_harmonics.max(1) || lo + n > n_all {
        return None;
    }
    let w = std::f64::consts::PI * freq_hz;
    let jn = computed.min(half_harmonics);
    let mut sums: Vec<(f64, Vec<f64>, Vec<f64>)> =
        vec![(0.0, vec![0.0; jn], vec![0.0; jn]); channels.len()];
    for i in lo..lo + n {
        if channels.iter().any(|c| !c[i].is_finite()) {
            return None;
        }
        let (s1, c1) = (w * (time_s[i] - t0_s)).sin_cos();
        let (mut c, mut s) = (1.0, 0.0);
        for j in 0..jn {
            (c, s) = (c * c1 - s * s1, s * c1 + c * s1);
            for (k, ch) in channels.iter().enumerate() {
                sums[k].1[j] += ch[i] * c;
                sums[k].2[j] += ch[i] * s;
            }
        }
        for (k, ch) in channels.iter().enumerate() {
            sums[k].0 += ch[i];
        }
    }
    let scale = 2.0 / n as f64;
    let out = sums
        .into_iter()
        .map(|(mean, cos, sin)| Harmonics {
            mean: mean / n as f64,
            trend_per_s: 0.0,
            cos: padded(cos, scale, half_harmonics),
            sin: padded(sin, scale, half_harmonics),
        })
        .collect();
    Some(Fit {
        channels: out,
        used: n,
        skipped: 0,
    })
}

/// `v` scaled by `scale`, padded with zeros to `len`.
fn padded(v: Vec<f64>, scale: f64, len: usize) -> Vec<f64> {
    let mut out: Vec<f64> = v.into_iter().map(|x| x * scale).collect();
    out.resize(len.max(out.len()), 0.0);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a model's grid (256 samples per period over two periods, the end point included as
    /// the grid has it), the direct DFT gives the normal equations' fit to rounding, for a
    /// signal with components far above the fitted ones too (a corner, as at a touchdown).
    #[test]
    fn the_direct_dft_of_a_uniform_cycle_is_the_fit() {
        let f = 47.0;
        let rate = 256.0 * f;
        let first = 123_456_u64;
        let t: Vec<f64> = (first..=first + 512).map(|k| k as f64 / rate).collect();
        let w = std::f64::consts::TAU * f;
        let x: Vec<f64> = t
            .iter()
            .map(|&ti| {
                let p = w * (ti - t[0]);
                1.5 + 3.0 * (0.5 * p + 0.4).sin() + 40.0 * (p - 1.1).cos() + (p.sin()).abs()
            })
            .collect();
        let (t0, t_end) = (t[0], t[0] + 2.0 / f);
        let a = fit(&t, &[&x], &[false], t0, t_end, f, 16).unwrap();
        let b = uniform_cycle(&t, &[&x], t0, t_end, f, 16, 16).unwrap();
        // Fewer components computed: the same ones, to the bit.
        let few = uniform_cycle(&t, &[&x], t0, t_end, f, 16, 4).unwrap();
        for j in 1..=4 {
            assert_eq!(
                few.channels[0].phasor(j),
                b.channels[0].phasor(j),
                "j = {j}"
            );
        }
        assert_eq!(few.channels[0].amplitude(5), 0.0);
        assert_eq!((a.used, b.used), (512, 512));
        let (a, b) = (&a.channels[0], &b.channels[0]);
        assert!((a.mean - b.mean).abs() < 1e-12, "{} {}", a.mean, b.mean);
        for j in 1..=16 {
            assert!((a.amplitude(j) - b.amplitude(j)).abs() < 1e-11, "j = {j}");
            let (pa, pb) = (a.phasor(j), b.phasor(j));
            assert!(
                (pa.0 - pb.0).abs() < 1e-11 && (pa.1 - pb.1).abs() < 1e-11,
                "j = {j}"
            );
        }
        // Too few samples for the harmonics: refused, the caller fits.
        assert!(uniform_cycle(&t, &[&x], t0, t0 + 10.0 / rate, f, 16, 16).is_none());
    }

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
