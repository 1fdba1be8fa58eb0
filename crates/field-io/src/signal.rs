//! Signal tools: zero-phase Butterworth filters, integration, gap filling, threshold crossings.
//!
//! Filters are second-order Butterworth sections (bilinear transform with frequency prewarping)
//! run forward and backward ([`filtfilt`]): zero phase, and the magnitude response squared (a
//! 2nd-order section run both ways is −6 dB at the corner and rolls off at 80 dB/decade). The ends
//! are padded with the odd reflection of the signal (as SciPy's `filtfilt`) so steps do not ring in.

/// A second-order IIR section, `b0 + b1 z⁻¹ + b2 z⁻²` over `1 + a1 z⁻¹ + a2 z⁻²`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
}

/// High- or low-pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pass {
    /// Passes above the corner.
    High,
    /// Passes below the corner.
    Low,
}

impl Biquad {
    /// A 2nd-order Butterworth section with corner `corner_hz` at sample rate `rate_hz`; `None`
    /// unless `0 < corner_hz < rate_hz / 2`.
    pub fn butterworth(pass: Pass, corner_hz: f64, rate_hz: f64) -> Option<Self> {
        if !(corner_hz > 0.0 && corner_hz < 0.5 * rate_hz && rate_hz.is_finite()) {
            return None;
        }
        let k = (std::f64::consts::PI * corner_hz / rate_hz).tan();
        let q = std::f64::consts::FRAC_1_SQRT_2;
        let norm = 1.0 / (1.0 + k / q + k * k);
        let a = [2.0 * (k * k - 1.0) * norm, (1.0 - k / q + k * k) * norm];
        let b = match pass {
            Pass::Low => [k * k * norm, 2.0 * k * k * norm, k * k * norm],
            Pass::High => [norm, -2.0 * norm, norm],
        };
        Some(Self { b, a })
    }

    /// Runs the section forward only (causal, with the phase lag of the analog filter it
    /// models), in place; started in the steady state of the first value.
    pub fn run(&self, x: &mut [f64]) {
        // Direct form II transposed, started in the steady state of the first value.
        let x0 = x.first().copied().unwrap_or(0.0);
        let dc = (self.b[0] + self.b[1] + self.b[2]) / (1.0 + self.a[0] + self.a[1]);
        let y0 = dc * x0;
        let mut z1 = y0 - self.b[0] * x0;
        let mut z2 = self.b[2] * x0 - self.a[1] * y0;
        for v in x.iter_mut() {
            let xi = *v;
            let yi = self.b[0] * xi + z1;
            z1 = self.b[1] * xi - self.a[0] * yi + z2;
            z2 = self.b[2] * xi - self.a[1] * yi;
            *v = yi;
        }
    }
}

/// Zero-phase filtering: `section` forward, then backward, with odd-reflection padding of
/// `pad` samples (clamped to the signal length − 1). The input must have no `NaN`
/// (see [`fill_gaps`]).
pub fn filtfilt(section: &Biquad, x: &[f64], pad: usize) -> Vec<f64> {
    let mut y = x.to_vec();
    filtfilt_in_place(section, &mut y, pad);
    y
}

/// [`filtfilt`] in `x`'s own buffer (grown by the padding, then cut back), for long signals.
pub(crate) fn filtfilt_in_place(section: &Biquad, x: &mut Vec<f64>, pad: usize) {
    let n = x.len();
    if n < 2 {
        return;
    }
    let pad = pad.min(n - 1);
    let (first, last) = (x[0], x[n - 1]);
    let front: Vec<f64> = (1..=pad).rev().map(|i| 2.0 * first - x[i]).collect();
    let back: Vec<f64> = (1..=pad).map(|i| 2.0 * last - x[n - 1 - i]).collect();
    x.reserve_exact(2 * pad);
    x.splice(0..0, front);
    x.extend(back);
    section.run(x);
    x.reverse();
    section.run(x);
    x.reverse();
    x.truncate(pad + n);
    x.drain(..pad);
}

/// Zero-phase Butterworth filter of `x` sampled at `rate_hz`; padding of three corner periods.
/// Returns `x` unchanged when the corner is outside `(0, rate/2)`.
pub fn zero_phase(pass: Pass, corner_hz: f64, rate_hz: f64, x: &[f64]) -> Vec<f64> {
    let mut y = x.to_vec();
    zero_phase_in_place(pass, corner_hz, rate_hz, &mut y);
    y
}

/// [`zero_phase`] in `x`'s own buffer.
pub(crate) fn zero_phase_in_place(pass: Pass, corner_hz: f64, rate_hz: f64, x: &mut Vec<f64>) {
    if let Some(s) = Biquad::butterworth(pass, corner_hz, rate_hz) {
        filtfilt_in_place(&s, x, (3.0 * rate_hz / corner_hz).ceil() as usize);
    }
}

/// Replaces `NaN` runs by linear interpolation between their neighbours (held at the ends);
/// returns the filled signal and the mask of filled samples. All `NaN` gives zeros.
pub fn fill_gaps(x: &[f64]) -> (Vec<f64>, Vec<bool>) {
    let mask: Vec<bool> = x.iter().map(|v| !v.is_finite()).collect();
    let mut out = x.to_vec();
    let good: Vec<usize> = (0..x.len()).filter(|&i| !mask[i]).collect();
    if good.is_empty() {
        return (vec![0.0; x.len()], mask);
    }
    let first = good[0];
    out[..first].fill(x[first]);
    let last = *good.last().unwrap_or(&0);
    out[last + 1..].fill(x[last]);
    for w in good.windows(2) {
        let (a, b) = (w[0], w[1]);
        for (i, o) in out.iter_mut().enumerate().take(b).skip(a + 1) {
            let f = (i - a) as f64 / (b - a) as f64;
            *o = x[a] + f * (x[b] - x[a]);
        }
    }
    (out, mask)
}

/// [`fill_gaps`] in place, without the mask: the same values.
pub(crate) fn fill_gaps_in_place(x: &mut [f64]) {
    let mut last: Option<usize> = None;
    for i in 0..x.len() {
        if !x[i].is_finite() {
            continue;
        }
        match last {
            None => {
                let v = x[i];
                x[..i].fill(v);
            }
            Some(a) if i > a + 1 => {
                let (xa, xb) = (x[a], x[i]);
                for (j, o) in x.iter_mut().enumerate().take(i).skip(a + 1) {
                    let f = (j - a) as f64 / (i - a) as f64;
                    *o = xa + f * (xb - xa);
                }
            }
            Some(_) => {}
        }
        last = Some(i);
    }
    match last {
        None => x.fill(0.0),
        Some(a) => {
            let v = x[a];
            x[a + 1..].fill(v);
        }
    }
}

/// Cumulative trapezoidal integral with step `dt_s`, starting at 0.
pub fn integrate(x: &[f64], dt_s: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(x.len());
    let mut acc = 0.0;
    for (i, &v) in x.iter().enumerate() {
        if i > 0 {
            acc += 0.5 * (v + x[i - 1]) * dt_s;
        }
        out.push(acc);
    }
    out
}

/// Mean of the finite values; `None` when there are none.
pub fn finite_mean(x: &[f64]) -> Option<f64> {
    let (s, n) = x
        .iter()
        .filter(|v| v.is_finite())
        .fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    (n > 0).then(|| s / n as f64)
}

/// The `q`-quantile (0..1) of the finite values; `None` when there are none.
pub fn quantile(x: &[f64], q: f64) -> Option<f64> {
    let mut v: Vec<f64> = x.iter().copied().filter(|v| v.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    let k = ((v.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize;
    let (_, m, _) = v.select_nth_unstable_by(k, |a, b| a.total_cmp(b));
    Some(*m)
}

/// Pulses above a threshold with hysteresis: `(rising, falling)` crossing times of `level`, each
/// interpolated linearly between the two samples around it. A pulse starts when the signal rises
/// through `level` and ends when it falls through it again after having been above
/// `level + hysteresis`; a `NaN` sample drops the pulse it is in.
pub fn pulses(time_s: &[f64], x: &[f64], level: f64, hysteresis: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut rise: Option<f64> = None;
    let mut armed = false; // has been above level + hysteresis since the rise
    for i in 1..x.len() {
        let (a, b) = (x[i - 1], x[i]);
        if !(a.is_finite() && b.is_finite()) {
            rise = None;
            armed = false;
            continue;
        }
        let cross =
            |a: f64, b: f64| time_s[i - 1] + (level - a) / (b - a) * (time_s[i] - time_s[i - 1]);
        match rise {
            None => {
                if a < level && b >= level {
                    rise = Some(cross(a, b));
                    armed = b >= level + hysteresis;
                }
            }
            Some(r) => {
                if b >= level + hysteresis {
                    armed = true;
                }
                if a >= level && b < level {
                    if armed {
                        out.push((r, cross(a, b)));
                        rise = None;
                    } else {
                        // Dipped back before it was a pulse: wait for the next rise.
                        rise = None;
                    }
                    armed = false;
                }
            }
        }
    }
    out
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;

    #[test]
    fn highpass_removes_offset_and_keeps_the_exciter_band_without_phase() {
        let fs = 3200.0;
        let x: Vec<f64> = (0..6400)
            .map(|i| 3.0 + (std::f64::consts::TAU * 50.0 * i as f64 / fs).sin())
            .collect();
        let y = zero_phase(Pass::High, 10.0, fs, &x);
        // Middle part: offset gone, 50 Hz kept with |H|^2 = 1/(1+(10/50)^4) and zero phase.
        let gain = 1.0 / (1.0 + (10.0f64 / 50.0).powi(4));
        for i in 1000..5400 {
            let want = gain * (std::f64::consts::TAU * 50.0 * i as f64 / fs).sin();
            assert!((y[i] - want).abs() < 2e-3, "at {i}: {} vs {want}", y[i]);
        }
    }

    #[test]
    fn pulse_edges_are_subsample_and_symmetric() {
        let fs = 3200.0;
        let t: Vec<f64> = (0..200).map(|i| i as f64 / fs).collect();
        let centre = 0.0301234;
        let x: Vec<f64> = t
            .iter()
            .map(|&ti| 0.5 + 21.0 * (-((ti - centre) / 0.0004).powi(2)).exp())
            .collect();
        let p = pulses(&t, &x, 11.0, 1.0);
        assert_eq!(p.len(), 1);
        let c = 0.5 * (p[0].0 + p[0].1);
        // Linear interpolation on a pulse only ~2 samples wide: within 10 us (0.2 deg at 54 Hz).
        assert!((c - centre).abs() < 1e-5, "{c} vs {centre}");
    }

    #[test]
    fn gaps_are_filled_linearly() {
        let (y, m) = fill_gaps(&[f64::NAN, 1.0, f64::NAN, 3.0, f64::NAN]);
        assert_eq!(y, vec![1.0, 1.0, 2.0, 3.0, 3.0]);
        for x in [
            vec![
                f64::NAN,
                1.0,
                f64::NAN,
                f64::NAN,
                4.0,
                f64::INFINITY,
                0.5,
                f64::NAN,
            ],
            vec![f64::NAN; 3],
            vec![2.0, 3.0],
        ] {
            let mut z = x.clone();
            fill_gaps_in_place(&mut z);
            assert_eq!(z, fill_gaps(&x).0, "{x:?}");
        }
        assert_eq!(m, vec![true, false, true, false, true]);
        assert_eq!(integrate(&[1.0, 1.0, 1.0], 0.5), vec![0.0, 0.5, 1.0]);
    }
}
