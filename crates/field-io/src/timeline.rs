//! Mode of operation along a recording: the simulator's classifier on measured soil force.
//!
//! The reconstructed `F_b` is cut into windows (default 0.5 s). In each, the exciter period is the
//! median measured frequency's and the reference instant is the first wrap of the exciter angle
//! through zero (the model's period boundary, where `F_ex = m_e e θ² sin(angle)` starts a cycle).
//! [`compactor_core::modes::classify_force_signal`] then finds the period and the touchdowns, with
//! a tolerance suited to measured data. A window without a period is reported as
//! [`Mode::Unresolved`], shown as "irregular": no Lyapunov exponent is known for a measurement.

use compactor_core::modes::{classify_force_signal, Mode};
use compactor_core::series::finite_range;
use serde::Serialize;

use crate::forces::Forces;

/// Settings of the mode timeline.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimelineOptions {
    /// Window length, s. Default 0.5.
    pub window_s: f64,
    /// Periods must repeat to this fraction of the window's force range. Default 0.08 (noise,
    /// and the cycle-to-cycle scatter of a real soil, are per cent of the peak).
    pub rel_tol: f64,
    /// A touchdown is a rise of `F_b` through this fraction of the window's peak force.
    /// Default 0.1 (well above the noise and the ringing after impacts).
    pub contact_fraction: f64,
    /// Largest period looked for. Default 8.
    pub p_max: usize,
}

impl Default for TimelineOptions {
    fn default() -> Self {
        Self {
            window_s: 0.5,
            rel_tol: 0.08,
            contact_fraction: 0.1,
            p_max: 8,
        }
    }
}

/// The mode of one window.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeWindow {
    /// Window start, s.
    pub t_start_s: f64,
    /// Window end, s.
    pub t_end_s: f64,
    /// Median exciter frequency, Hz.
    pub freq_hz: f64,
    /// The mode ([`Mode::Unresolved`] for "irregular").
    pub mode: Mode,
    /// Period in exciter periods, if one repeats.
    pub period: Option<u32>,
    /// Touchdowns per `period` periods.
    pub touchdowns: Option<u32>,
    /// Largest soil force in the window, N.
    pub peak_force_n: f64,
}

/// The mode timeline of reconstructed forces (channels `freq`, `angle`, `F_b`).
pub fn mode_timeline(forces: &Forces, opts: &TimelineOptions) -> Vec<ModeWindow> {
    let s = &forces.series;
    let (Some(freq), Some(angle), Some(f_b)) =
        (s.values("freq"), s.values("angle"), s.values("F_b"))
    else {
        return Vec::new();
    };
    let t = s.time_s();
    let mut out = Vec::new();
    if t.len() < 2 || opts.window_s.is_nan() || opts.window_s <= 0.0 {
        return out;
    }
    let mut start = t[0];
    while start + opts.window_s <= t[t.len() - 1] + 1e-12 {
        let end = start + opts.window_s;
        let lo = t.partition_point(|&x| x < start);
        let hi = t.partition_point(|&x| x < end);
        let (tw, fw, aw) = (&t[lo..hi], &f_b[lo..hi], &angle[lo..hi]);
        let mut fr: Vec<f64> = freq[lo..hi]
            .iter()
            .copied()
            .filter(|x| x.is_finite())
            .collect();
        fr.sort_by(f64::total_cmp);
        let freq_hz = fr.get(fr.len() / 2).copied().unwrap_or(f64::NAN);
        let peak = finite_range(fw).1;
        // First wrap of the angle through zero.
        let t0 = (1..aw.len())
            .find(|&i| aw[i] < aw[i - 1] - std::f64::consts::PI)
            .map(|i| {
                let (a0, a1) = (aw[i - 1], aw[i] + std::f64::consts::TAU);
                let w = (std::f64::consts::TAU - a0) / (a1 - a0);
                tw[i - 1] + w * (tw[i] - tw[i - 1])
            });
        let (mode, period, touchdowns) = match t0 {
            Some(t0) if freq_hz.is_finite() && freq_hz > 0.0 && peak > 0.0 => {
                // Gaps (NaN) would poison the profiles: use only finite samples.
                let (tt, ff): (Vec<f64>, Vec<f64>) = tw
                    .iter()
                    .zip(fw)
                    .filter(|(_, f)| f.is_finite())
                    .map(|(a, b)| (*a, *b))
                    .unzip();
                let c = classify_force_signal(
                    &tt,
                    &ff,
                    t0,
                    1.0 / freq_hz,
                    opts.contact_fraction * peak,
                    opts.rel_tol,
                    opts.p_max,
                );
                (c.mode, c.period, c.touchdowns)
            }
            _ => (Mode::Unresolved, None, None),
        };
        out.push(ModeWindow {
            t_start_s: start,
            t_end_s: end,
            freq_hz,
            mode,
            period,
            touchdowns,
            peak_force_n: peak,
        });
        start = end;
    }
    out
}

/// The word a timeline shows for a mode ("irregular" where no period repeats).
pub fn timeline_label(mode: Mode) -> &'static str {
    match mode {
        Mode::Unresolved | Mode::Chaotic => "irregular",
        m => m.label(),
    }
}
