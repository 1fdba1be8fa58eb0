//! The exciter's shaft angle and frequency from the proximity pulses.
//!
//! 1. **Pulses.** Each sensor's signal is cut at a threshold (the layout's, or half-way between
//!    the 5 % and 99.9 % quantiles of that sensor) with a hysteresis of 10 % of that span. Rising
//!    and falling crossings are interpolated linearly between samples; the pulse centre is their
//!    mid-point, which is where a symmetric pulse peaks, whatever its width or height.
//! 2. **Sense of rotation.** In the merged pulse sequence, each step from sensor a to sensor b is a
//!    vote for "increasing" when `(angle_b − angle_a) mod 360 < 180`, else for "decreasing"; the
//!    majority wins (a layout that says otherwise is an error).
//! 3. **Unwrapping.** Each pulse is a known angle (its sensor's angle plus whole turns). The step to
//!    the next pulse is the candidate `(angle_b − angle_a) mod 360 + 360 j` nearest to the step the
//!    current speed predicts. A step of 0 is a doubled pulse (of the two, the one nearer the
//!    prediction is kept); a step past the next sensor means missing pulses. Both are reported as
//!    [`PulseEvent`]s, and the angle is interpolated across them.
//! 4. **Angle and frequency.** Between pulse centres the angle is interpolated linearly (exact at
//!    constant speed). The frequency at the mid-time of two pulses one turn apart is `360° / Δt`:
//!    over a whole turn the sensors' mounting errors cancel. It is interpolated linearly between
//!    those points, so a speed step is smeared over one turn. Up to one turn beyond the first and
//!    last pulse the angle is extrapolated at the edge speed; farther out it is `NaN`.

use crate::layout::{Proximity, RotationSetting};
use crate::signal::{pulses, quantile};

/// Something in the pulse train that is not one pulse per sensor passage.
#[derive(Debug, Clone, PartialEq)]
pub struct PulseEvent {
    /// Time of the pulse after which it happened, s.
    pub t_s: f64,
    /// What happened.
    pub kind: PulseEventKind,
}

/// What kind of irregularity.
#[derive(Debug, Clone, PartialEq)]
pub enum PulseEventKind {
    /// `count` pulses missing, the first of them from `sensor` (angle interpolated across).
    Missing {
        /// The proximity sensor.
        sensor: String,
        /// Pulses missing.
        count: usize,
    },
    /// A second pulse of `sensor` where one was expected (the worse-timed one dropped).
    Doubled {
        /// The proximity sensor.
        sensor: String,
    },
    /// A step that disagrees with the speed by more than half a sensor spacing (kept).
    Irregular {
        /// The proximity sensor.
        sensor: String,
        /// The angle step between the pulses seen, deg.
        step_deg: f64,
        /// The step the layout's sensor angles give, deg.
        expected_deg: f64,
    },
}

/// The sense of rotation as found in the data.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rotation {
    /// ψ increases (forward → top → rear → bottom in the layout's frame).
    Increasing,
    /// ψ decreases.
    Decreasing,
}

impl Rotation {
    /// +1 or −1.
    pub fn sign(self) -> f64 {
        match self {
            Rotation::Increasing => 1.0,
            Rotation::Decreasing => -1.0,
        }
    }
}

/// The shaft angle at each pulse, unwrapped.
#[derive(Debug, Clone, PartialEq)]
pub struct AngleTrack {
    /// Pulse centre times, s, increasing.
    pub time_s: Vec<f64>,
    /// Nominal (uncalibrated) unwrapped angle at each, deg.
    pub angle_deg: Vec<f64>,
    /// The sense of rotation.
    pub rotation: Rotation,
    /// Missing, doubled and irregular pulses.
    pub events: Vec<PulseEvent>,
    /// Thresholds used, V, per sensor in layout order.
    pub thresholds_v: Vec<f64>,
}

/// Why no angle could be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ExciterError {
    /// Too few pulses.
    #[error("proximity sensors: {found} pulses in all (expected at least 8; is the threshold {threshold}?)")]
    TooFewPulses {
        /// What the pulses say.
        found: usize,
        /// The pulse threshold used.
        threshold: String,
    },
    /// The pulse order contradicts the layout's sense of rotation.
    #[error("proximity sensors: the pulse order says the rotation is {found:?}, the layout says {layout:?} (check proximity.rotation or the sensors' angle_deg)")]
    RotationMismatch {
        /// What the pulses say.
        found: Rotation,
        /// What the layout says.
        layout: Rotation,
    },
    /// A proximity signal is missing from the recording.
    #[error("proximity sensor `{0}`: no signal in the recording")]
    NoSignal(String),
}

fn wrap360(x: f64) -> f64 {
    x.rem_euclid(360.0)
}

/// Finds the pulses of every sensor and unwraps them into one angle track.
///
/// `signals[k]` is sensor k of `prox.sensors` on the axis `time_s`.
pub fn track(
    time_s: &[f64],
    signals: &[&[f64]],
    prox: &Proximity,
) -> Result<AngleTrack, ExciterError> {
    let mut all: Vec<(f64, usize)> = Vec::new();
    let mut thresholds_v = Vec::new();
    for (k, x) in signals.iter().enumerate() {
        let lo = quantile(x, 0.05).unwrap_or(0.0);
        let hi = quantile(x, 0.999).unwrap_or(0.0);
        let level = prox.threshold_v.unwrap_or(0.5 * (lo + hi));
        let hyst = (0.1 * (hi - lo)).max(0.0);
        thresholds_v.push(level);
        for (r, f) in pulses(time_s, x, level, hyst) {
            all.push((0.5 * (r + f), k));
        }
    }
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    let threshold = match prox.threshold_v {
        Some(v) => format!("{v} V"),
        None => "automatic".to_string(),
    };
    if all.len() < 8 {
        return Err(ExciterError::TooFewPulses {
            found: all.len(),
            threshold,
        });
    }
    let angle = |k: usize| prox.sensors[k].angle_deg;
    let name = |k: usize| prox.sensors[k].name.clone();

    // Sense of rotation by majority vote over steps between different sensors.
    let (mut inc, mut dec) = (0usize, 0usize);
    for w in all.windows(2) {
        if w[0].1 != w[1].1 {
            let d = wrap360(angle(w[1].1) - angle(w[0].1));
            if d < 180.0 {
                inc += 1;
            } else if d > 180.0 {
                dec += 1;
            }
        }
    }
    let single = prox.sensors.len() == 1;
    let found = if inc >= dec {
        Rotation::Increasing
    } else {
        Rotation::Decreasing
    };
    let rotation = match prox.rotation {
        RotationSetting::Auto => found,
        RotationSetting::Increasing | RotationSetting::Decreasing => {
            let layout = if prox.rotation == RotationSetting::Increasing {
                Rotation::Increasing
            } else {
                Rotation::Decreasing
            };
            if layout != found && !single && inc.abs_diff(dec) > (inc + dec) / 4 {
                return Err(ExciterError::RotationMismatch { found, layout });
            }
            layout
        }
    };
    let dir = rotation.sign();

    // Smallest forward step between sensors (the spacing a healthy train shows).
    let mut spacing = 360.0f64;
    for a in 0..prox.sensors.len() {
        for b in 0..prox.sensors.len() {
            if a != b {
                spacing = spacing.min(wrap360(dir * (angle(b) - angle(a))));
            }
        }
    }
    // The sensor that follows sensor a in the sense of rotation.
    let next_after = |a: usize| -> usize {
        (0..prox.sensors.len())
            .filter(|&b| b != a)
            .min_by(|&b, &c| {
                wrap360(dir * (angle(b) - angle(a)))
                    .total_cmp(&wrap360(dir * (angle(c) - angle(a))))
            })
            .unwrap_or(a)
    };
    // Initial speed: the median interval between pulses of one sensor is one turn.
    let mut per_turn: Vec<f64> = Vec::new();
    for k in 0..prox.sensors.len() {
        let ts: Vec<f64> = all.iter().filter(|p| p.1 == k).map(|p| p.0).collect();
        per_turn.extend(ts.windows(2).map(|w| w[1] - w[0]));
    }
    let turn_s = quantile(&per_turn, 0.5).unwrap_or(f64::NAN);
    let mut speed = if turn_s > 0.0 {
        360.0 / turn_s
    } else {
        f64::NAN
    }; // deg/s, magnitude

    let mut time_out = vec![all[0].0];
    let mut ang_out = vec![angle(all[0].1)];
    let mut sensor_out = vec![all[0].1];
    let mut events = Vec::new();
    for &(t, k) in &all[1..] {
        let (ta, ka) = (
            *time_out.last().unwrap_or(&t),
            *sensor_out.last().unwrap_or(&k),
        );
        let expected = speed * (t - ta);
        let base = wrap360(dir * (angle(k) - angle(ka)));
        let mut step = base;
        if expected.is_finite() {
            let j = ((expected - base) / 360.0).round().max(0.0);
            step = base + 360.0 * j;
        }
        if step < 1e-9 {
            // Doubled: keep whichever of the two is nearer the prediction from the pulse before.
            let n = time_out.len();
            if n >= 2 {
                let pred = time_out[n - 2] + (ang_out[n - 1] - ang_out[n - 2]) * dir / speed;
                let err_new = (t - pred).abs();
                if err_new < (time_out[n - 1] - pred).abs() {
                    time_out[n - 1] = t;
                }
            }
            events.push(PulseEvent {
                t_s: t,
                kind: PulseEventKind::Doubled { sensor: name(k) },
            });
            continue;
        }
        if expected.is_finite() && (step - expected).abs() > 0.5 * spacing {
            events.push(PulseEvent {
                t_s: t,
                kind: PulseEventKind::Irregular {
                    sensor: name(k),
                    step_deg: step,
                    expected_deg: expected,
                },
            });
        }
        let missing = ((step / spacing).round() as usize).saturating_sub(1);
        if missing > 0 && !single {
            events.push(PulseEvent {
                t_s: t,
                kind: PulseEventKind::Missing {
                    sensor: name(next_after(ka)),
                    count: missing,
                },
            });
        }
        let dt = t - ta;
        if dt > 0.0 {
            speed = step / dt;
        }
        time_out.push(t);
        ang_out.push(ang_out[ang_out.len() - 1] + dir * step);
        sensor_out.push(k);
    }
    Ok(AngleTrack {
        time_s: time_out,
        angle_deg: ang_out,
        rotation,
        events,
        thresholds_v,
    })
}

impl AngleTrack {
    /// Nominal unwrapped angle (deg) and frequency (Hz, positive) at each time of `grid_s`.
    pub fn sample(&self, grid_s: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let t = &self.time_s;
        let a = &self.angle_deg;
        let n = t.len();
        // Frequency points: pulse pairs one turn apart.
        let mut ft = Vec::new();
        let mut fv = Vec::new();
        let mut j = 0usize;
        for i in 0..n {
            j = j.max(i + 1);
            while j < n && (a[j] - a[i]).abs() < 360.0 - 1e-6 {
                j += 1;
            }
            if j >= n {
                break;
            }
            let d = (a[j] - a[i]).abs();
            ft.push(0.5 * (t[i] + t[j]));
            fv.push(d / 360.0 / (t[j] - t[i]));
        }
        let mut angle = Vec::with_capacity(grid_s.len());
        let mut freq = Vec::with_capacity(grid_s.len());
        let edge_rate = |i0: usize, i1: usize| (a[i1] - a[i0]) / (t[i1] - t[i0]);
        let (r_first, r_last) = if n >= 2 {
            (edge_rate(0, 1), edge_rate(n - 2, n - 1))
        } else {
            (f64::NAN, f64::NAN)
        };
        let mut i = 0usize;
        let mut k = 0usize;
        for &g in grid_s {
            while i + 1 < n && t[i + 1] < g {
                i += 1;
            }
            let v = if n < 2 {
                f64::NAN
            } else if g < t[0] {
                let back = a[0] + r_first * (g - t[0]);
                if (a[0] - back).abs() <= 360.0 {
                    back
                } else {
                    f64::NAN
                }
            } else if g > t[n - 1] {
                let fwd = a[n - 1] + r_last * (g - t[n - 1]);
                if (fwd - a[n - 1]).abs() <= 360.0 {
                    fwd
                } else {
                    f64::NAN
                }
            } else {
                let w = (g - t[i]) / (t[i + 1] - t[i]);
                a[i] + w * (a[i + 1] - a[i])
            };
            angle.push(v);
            while k + 1 < ft.len() && ft[k + 1] < g {
                k += 1;
            }
            let f = if ft.is_empty() {
                f64::NAN
            } else if g <= ft[0] {
                fv[0]
            } else if k + 1 >= ft.len() {
                fv[ft.len() - 1]
            } else {
                let w = (g - ft[k]) / (ft[k + 1] - ft[k]);
                fv[k] + w * (fv[k + 1] - fv[k])
            };
            freq.push(if v.is_finite() { f } else { f64::NAN });
        }
        (angle, freq)
    }
}
