//! Displacements and orbits of the plate (vertical over horizontal), by double integration.
//!
//! For each point (front, rear, centre) the upward and forward specific forces are taken from the
//! plate sensors (vertical: the fitted plane at the front sensors' mean x, the rear sensors' mean x
//! and the exciter axis, all at y = 0; forward: the mean of the front sensors, of the rear
//! sensors, and the plane through all of them at the axis). Then, for each:
//!
//! 1. remove the mean (gravity and sensor offset), fill gaps linearly;
//! 2. zero-phase high-pass (2nd-order Butterworth, forward–backward), integrate (trapezoid) to
//!    velocity; high-pass again, integrate to displacement; high-pass once more.
//!
//! The high-pass removes the drift that integration turns any offset and noise into; it also
//! removes the true slow settlement, so these are **dynamic** displacements about a zero mean. The
//! default corner is a quarter of the lowest exciter frequency in the window (5 % quantile): the
//! subharmonic at f/2 of a double jump keeps 94 % of its amplitude, the exciter frequency more than
//! 99.6 %. Gaps come back as `NaN`.

use compactor_core::{TimeSeries, GRAVITY_M_S2};

use crate::layout::Part;
use crate::plane::plane_series;
use crate::recording::{up_name, Recording};
use crate::signal::{fill_gaps, integrate, quantile, zero_phase, Pass};
use crate::Error;

/// Options of [`Recording::orbits`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OrbitOptions {
    /// Only this window, s (from, to); default the whole recording. Filtering is done on the window
    /// with its ends padded, so pick it a few periods wider than what you plot.
    pub window_s: Option<(f64, f64)>,
    /// High-pass corner, Hz; default (`None`) a quarter of the lowest exciter frequency.
    pub highpass_hz: Option<f64>,
}

/// Double integration with a high-pass before each step and after the last.
pub fn displacement(accel_m_s2: &[f64], dt_s: f64, highpass_hz: f64) -> Vec<f64> {
    let (filled, mask) = fill_gaps(accel_m_s2);
    let rate = 1.0 / dt_s;
    let mean = filled.iter().sum::<f64>() / filled.len().max(1) as f64;
    let a: Vec<f64> = filled.iter().map(|v| v - mean).collect();
    let a = zero_phase(Pass::High, highpass_hz, rate, &a);
    let v = zero_phase(Pass::High, highpass_hz, rate, &integrate(&a, dt_s));
    let mut d = zero_phase(Pass::High, highpass_hz, rate, &integrate(&v, dt_s));
    for (x, gap) in d.iter_mut().zip(mask) {
        if gap {
            *x = f64::NAN;
        }
    }
    d
}

/// The gain of [`displacement`] at `freq_hz`: its three zero-phase high-passes (each a 2nd-order
/// Butterworth run forward and backward, `1 / (1 + (tan(π f_c h) / tan(π f h))⁴)` with the
/// bilinear transform's prewarping) times its two trapezoid integrations (`(π f h) / tan(π f h)`
/// each, against the exact integral). Both are real (zero phase), so a component at `freq_hz` comes
/// out of [`displacement`] scaled by this and not shifted.
pub fn displacement_gain(freq_hz: f64, dt_s: f64, highpass_hz: f64) -> f64 {
    let x = std::f64::consts::PI * freq_hz * dt_s;
    let ratio = (std::f64::consts::PI * highpass_hz * dt_s).tan() / x.tan();
    let highpass = 1.0 / (1.0 + ratio.powi(4));
    highpass.powi(3) * (x / x.tan()).powi(2)
}

impl Recording {
    /// Dynamic displacements of the plate's front, rear and centre (m): channels `front_fwd`,
    /// `front_up`, `rear_fwd`, `rear_up`, `centre_fwd`, `centre_up` (forward and up positive).
    /// Needs the plate sensors' longitudinal signals for the `_fwd` channels (left out without).
    pub fn orbits(&self, opts: &OrbitOptions) -> Result<TimeSeries, Error> {
        let rec = match opts.window_s {
            Some((t0, t1)) => {
                let mut r = self.clone();
                r.series = self.series.window(t0, t1);
                r
            }
            None => self.clone(),
        };
        let n = rec.series.len();
        if n < 16 {
            return Err(Error::NoData {
                origin: self.origin.clone(),
                why: format!("{n} samples in the orbit window (expected at least 16)"),
            });
        }
        let corner = match opts.highpass_hz {
            Some(h) => h,
            None => {
                let tr = rec.angle_track()?;
                let (_, freq) = tr.sample(rec.series.time_s());
                0.25 * quantile(&freq, 0.05).unwrap_or(f64::NAN)
            }
        };
        if !(corner.is_finite() && corner > 0.0 && corner < 0.5 / rec.dt_s) {
            return Err(Error::NoData {
                origin: self.origin.clone(),
                why: format!(
                    "high-pass corner {corner} Hz (expected 0 < f < half the sample rate)"
                ),
            });
        }
        let plate: Vec<_> = rec.layout.accelerometers_on(Part::Plate).collect();
        let points: Vec<(f64, f64)> = plate.iter().map(|a| (a.x_m, a.y_m)).collect();
        let ups = plate
            .iter()
            .map(|a| rec.accel(&up_name(&a.name), GRAVITY_M_S2, true))
            .collect::<Result<Vec<_>, _>>()?;
        let [a0, b, _] = plane_series(&points, &ups, n);
        let mean_x = |front: bool| {
            let xs: Vec<f64> = points
                .iter()
                .map(|p| p.0)
                .filter(|&x| (x > 0.0) == front)
                .collect();
            xs.iter().sum::<f64>() / xs.len().max(1) as f64
        };
        let (xf, xr) = (mean_x(true), mean_x(false));
        let up_at = |x: f64| -> Vec<f64> { (0..n).map(|i| a0[i] + b[i] * x).collect() };
        let mut out = TimeSeries::new(rec.series.time_s().to_vec()).map_err(|e| Error::NoData {
            origin: self.origin.clone(),
            why: e.to_string(),
        })?;
        let mut add = |name: &str, accel: Vec<f64>| -> Result<(), Error> {
            out.add_channel(name, "m", displacement(&accel, rec.dt_s, corner))
                .map_err(|e| Error::NoData {
                    origin: self.origin.clone(),
                    why: e.to_string(),
                })
        };
        let fwd = rec.plate_fwd(true)?;
        let fwd_mean = |front: bool| -> Vec<f64> {
            let sel: Vec<&Vec<f64>> = fwd
                .iter()
                .filter(|f| (f.0 > 0.0) == front)
                .map(|f| &f.2)
                .collect();
            (0..n)
                .map(|i| sel.iter().map(|s| s[i]).sum::<f64>() / sel.len().max(1) as f64)
                .collect()
        };
        let has_fwd = fwd.iter().any(|f| f.0 > 0.0) && fwd.iter().any(|f| f.0 <= 0.0);
        if has_fwd {
            add("front_fwd", fwd_mean(true))?;
        }
        add("front_up", up_at(xf))?;
        if has_fwd {
            add("rear_fwd", fwd_mean(false))?;
        }
        add("rear_up", up_at(xr))?;
        if has_fwd {
            let fp: Vec<(f64, f64)> = fwd.iter().map(|f| (f.0, f.1)).collect();
            let fs: Vec<Vec<f64>> = fwd.iter().map(|f| f.2.clone()).collect();
            let centre = if fp.len() >= 3 {
                let [c, _, _] = plane_series(&fp, &fs, n);
                c
            } else {
                (0..n)
                    .map(|i| fs.iter().map(|s| s[i]).sum::<f64>() / fs.len() as f64)
                    .collect()
            };
            add("centre_fwd", centre)?;
        }
        add("centre_up", a0.clone())?;
        Ok(out)
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;

    /// The gain the docs give is the one a sine sees, to 1e-4 of its amplitude.
    #[test]
    fn displacement_gain_is_what_a_sine_gets() {
        let dt = 1.0 / 3200.0;
        for (f, corner) in [(51.0, 51.0 / 8.0), (35.0, 35.0 / 4.0), (27.0, 12.0)] {
            let w = std::f64::consts::TAU * f;
            let acc: Vec<f64> = (0..32000)
                .map(|i| -w * w * (w * i as f64 * dt).sin())
                .collect();
            let d = displacement(&acc, dt, corner);
            let (s, c) = (8000..24000).fold((0.0, 0.0), |(s, c), i| {
                let p = w * i as f64 * dt;
                (s + d[i] * p.sin(), c + d[i] * p.cos())
            });
            let amp = 2.0 * s.hypot(c) / 16000.0;
            let g = displacement_gain(f, dt, corner);
            assert!((amp - g).abs() < 1e-4, "{f} Hz: amplitude {amp}, gain {g}");
            assert!(g < 0.9995, "{f} Hz: the gain is not 1");
        }
    }

    #[test]
    fn double_integration_recovers_a_sine_displacement() {
        let dt = 1.0 / 3200.0;
        let f: f64 = 40.0;
        let w = std::f64::consts::TAU * f;
        let amp = 1.5e-3;
        let acc: Vec<f64> = (0..6400)
            .map(|i| -amp * w * w * (w * i as f64 * dt).sin() + 9.81)
            .collect();
        let d = displacement(&acc, dt, 0.25 * f);
        for i in 1600..4800 {
            let want = amp * (w * i as f64 * dt).sin();
            assert!(
                (d[i] - want).abs() < 0.03 * amp,
                "at {i}: {} vs {want}",
                d[i]
            );
        }
    }
}
