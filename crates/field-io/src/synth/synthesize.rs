//! The synthesiser: the core simulator sampled on a fine grid, seen through the sensor models.

use std::f64::consts::PI;

use compactor_core::model::PlateState;
use compactor_core::ode::Tolerances;
use compactor_core::simulate::{GridSampler, Simulation};
use compactor_core::{LoadMode, ModelParams, Progress, Scenario, GRAVITY_M_S2};

use crate::layout::Part;
use crate::signal::{Biquad, Pass};
use crate::units::STANDARD_GRAVITY_M_S2;

use super::*;

pub(super) fn hold_down_n(p: &ModelParams, a2_down: f64) -> f64 {
    match p.load.mode {
        LoadMode::Mass => p.load.added_mass_kg * (GRAVITY_M_S2 - a2_down),
        LoadMode::Force => p.load.added_mass_kg * GRAVITY_M_S2,
    }
}

/// The smallest oversampling `m >= 4` of `rate` that the load cell's rate divides.
pub(super) fn oversampling(rate: f64, lc_rate: Option<f64>) -> Result<u64, SynthError> {
    for m in 4..=64u64 {
        let internal = rate * m as f64;
        match lc_rate {
            None => return Ok(m),
            Some(l) => {
                let q = internal / l;
                if q >= 1.0 && (q - q.round()).abs() < 1e-9 {
                    return Ok(m);
                }
            }
        }
    }
    Err(invalid(
        "load_cell.rate_hz",
        lc_rate.unwrap_or(f64::NAN),
        "a rate that divides a multiple (4 to 64) of the sample rate, such as 1000 Hz for 3200 Hz",
    ))
}

pub(super) fn butterworth_causal(x: &mut [f64], corner_hz: f64, rate_hz: f64) {
    if let Some(s) = Biquad::butterworth(Pass::Low, corner_hz, rate_hz) {
        s.run(x);
    }
}

pub(super) fn quantise(v: f64, step: f64) -> f64 {
    (v / step).round() * step
}

/// The shortest distance from `a` to `b` on the circle, deg, in [−180, 180).
pub(super) fn wrap180(d: f64) -> f64 {
    (d + 180.0).rem_euclid(360.0) - 180.0
}

/// How far a synthesis is, told once per exciter period of the simulation (where the time goes
/// for a long recording).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SynthProgress {
    /// Simulated seconds so far, settling included.
    pub done_s: f64,
    /// Simulated seconds in all, settling included.
    pub total_s: f64,
}

/// Tells `progress` the simulated time and the time to simulate once per exciter period.
struct PeriodProgress<'a> {
    end_s: f64,
    period_s: f64,
    progress: &'a dyn Progress<SynthProgress>,
}

impl compactor_core::simulate::Observer for PeriodProgress<'_> {
    fn on_period(&mut self, index: u64, _state: &PlateState) {
        self.progress.tell(&SynthProgress {
            done_s: (index + 1) as f64 * self.period_s,
            total_s: self.end_s,
        });
    }
}

/// Simulates `params` for [`SensorModel::settle_s`] + `seconds` and records `seconds` of it
/// through `model` (see the module docs); `progress` is told how far the simulation is
/// ([`SynthProgress`]; `()` tells nothing).
pub fn synthesize(
    params: &ModelParams,
    seconds: f64,
    model: &SensorModel,
    progress: impl Progress<SynthProgress>,
) -> Result<SynthRecording, SynthError> {
    model.validate()?;
    let rate = model.sample_rate_hz;
    if !(seconds.is_finite() && seconds * rate >= 2.0) {
        return Err(invalid(
            "seconds",
            seconds,
            "a duration of at least two samples",
        ));
    }
    let lc_rate = model.load_cell.as_ref().map(|l| l.rate_hz.unwrap_or(rate));
    let m = oversampling(rate, lc_rate)?;
    let r_int = rate * m as f64;
    let n = (seconds * rate).round() as usize;
    let k0 = (model.settle_s * rate).round() as u64;
    let first = k0 * m; // internal index of the recording's first sample
    let pre = ((0.05 * r_int).ceil() as u64).min(first); // filter pre-roll
    let i0 = first - pre;
    let last = first + (n as u64 - 1) * m;

    let mut sim = Simulation::new(params, Tolerances::default())?;
    let mut grid = GridSampler::new(r_int, i0, last);
    let mut periods = PeriodProgress {
        end_s: grid.end_s(),
        period_s: 1.0 / params.exciter.freq_hz,
        progress: &progress,
    };
    sim.run_until(grid.end_s(), &mut (&mut grid, &mut periods))?;
    let rows = grid.into_rows();
    if rows.len() as u64 != last - i0 + 1 {
        return Err(invalid(
            "seconds",
            seconds,
            "a run the simulator samples completely (internal error: samples missing)",
        ));
    }
    let at = |j: usize| (first - i0) as usize + j * m as usize; // row of recording sample j

    // True specific forces at the internal rate.
    let mach = &params.machine;
    let m_lower = mach.lower_mass_kg();
    let amp = params.exciter_amplitude_n();
    let f1: Vec<f64> = rows.iter().map(|r| GRAVITY_M_S2 - r.a1_m_s2).collect();
    let f2: Vec<f64> = rows.iter().map(|r| GRAVITY_M_S2 - r.a2_m_s2).collect();
    let ax: Vec<f64> = rows
        .iter()
        .map(|r| amp * r.exciter_angle_rad.cos() / m_lower)
        .collect();
    let zeros = vec![0.0; rows.len()];

    // Accelerometers.
    let a = &model.accel;
    let max_count = a.max_count();
    let mut clipped = 0usize;
    let mut accelerometers = Vec::new();
    let sensors: Vec<(&SensorPlacement, Part)> = model
        .plate_sensors
        .iter()
        .map(|p| (p, Part::Plate))
        .chain(std::iter::once((&model.frame_sensor, Part::Frame)))
        .collect();
    for (si, (place, part)) in sensors.iter().enumerate() {
        let mut rng = Pcg32::new(model.seed, 100 + si as u64);
        let mut truth: [Vec<f64>; 3] = match part {
            Part::Plate => {
                let tilt = model.pitch_per_m * place.x_m + model.roll_per_m * place.y_m;
                let z = f1.iter().map(|&f| f + (f - GRAVITY_M_S2) * tilt).collect();
                [ax.clone(), zeros.clone(), z]
            }
            Part::Frame => [zeros.clone(), zeros.clone(), f2.clone()],
        };
        if let Some(b) = a.bandwidth_hz {
            for axis in truth.iter_mut() {
                butterworth_causal(axis, b, r_int);
            }
        }
        let offset_g = [0; 3].map(|_| rng.symmetric(a.offset_max_g));
        let sensitivity = [0; 3].map(|_| rng.symmetric(a.sensitivity_max));
        let mut mix = [[0.0; 3]; 3];
        for (i, row) in mix.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = if i == j {
                    1.0 + sensitivity[i]
                } else {
                    rng.symmetric(a.cross_axis_max)
                };
            }
        }
        let mut counts: [Vec<i16>; 3] = [
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        ];
        for j in 0..n {
            let k = at(j);
            let v = [truth[0][k], truth[1][k], truth[2][k]];
            for axis in 0..3 {
                let s = (0..3).map(|b| mix[axis][b] * v[b]).sum::<f64>() / STANDARD_GRAVITY_M_S2;
                let g = s + offset_g[axis] + a.noise_g_rms * rng.normal();
                let c = (g / a.lsb_g).round();
                let cl = c.clamp(-(max_count as f64) - 1.0, max_count as f64);
                if cl != c {
                    clipped += 1;
                }
                counts[axis].push(cl as i16);
            }
        }
        accelerometers.push(AccelChannel {
            placement: (*place).clone(),
            part: *part,
            counts,
            lsb_g: a.lsb_g,
            offset_g,
            sensitivity,
        });
    }

    // Proximity sensors.
    let p = &model.proximity;
    let mut proximity = Vec::new();
    for (k, (name, angle)) in SensorModel::proximity_sensors().iter().enumerate() {
        let mut rng = Pcg32::new(model.seed, 200 + k as u64);
        let base = rng.range(p.baseline_v.0, p.baseline_v.1);
        let peak = rng.range(p.peak_v.0, p.peak_v.1);
        let width = p.width_deg + rng.symmetric(p.width_spread_deg);
        let centre = angle + p.ring_offset_deg;
        let volts = (0..n)
            .map(|j| {
                let psi = rows[at(j)].exciter_angle_rad.to_degrees();
                let d = wrap180(psi - centre);
                let bump = if d.abs() < 0.5 * width {
                    (PI * d / width).cos().powi(2)
                } else {
                    0.0
                };
                let v = base + (peak - base) * bump + p.noise_v_rms * rng.normal();
                quantise(v.clamp(0.0, p.supply_v), p.resolution_v)
            })
            .collect();
        proximity.push(ProximityChannel {
            name: name.to_string(),
            angle_deg: *angle,
            volts,
        });
    }

    // Load cell.
    let load_cell = match (&model.load_cell, lc_rate) {
        (Some(lc), Some(lc_rate)) => {
            let mut rng = Pcg32::new(model.seed, 300);
            let mut force: Vec<f64> = rows
                .iter()
                .map(|r| hold_down_n(params, r.a2_m_s2))
                .collect();
            butterworth_causal(&mut force, lc.bandwidth_hz, r_int);
            let q = (r_int / lc_rate).round() as u64;
            let mut time_s = Vec::new();
            let mut force_n = Vec::new();
            let mut l = 0u64;
            while first + l * q <= last {
                let v = force[(pre + l * q) as usize] + lc.tare_n + lc.noise_n_rms * rng.normal();
                time_s.push(l as f64 / lc_rate);
                force_n.push(quantise(v, lc.resolution_n));
                l += 1;
            }
            Some(LoadCellChannel {
                rate_hz: lc_rate,
                time_s,
                force_n,
            })
        }
        _ => None,
    };

    let truth: Vec<PlateState> = (0..n).map(|j| rows[at(j)]).collect();
    let t0_sim_s = truth[0].t_s;
    let load = &params.load;
    Ok(SynthRecording {
        description: format!(
            "synthetic: {:.1} Hz, m_a {:.0} kg ({}), {:.2} s after {:.2} s settling, seed {}",
            params.exciter.freq_hz,
            load.added_mass_kg,
            match load.mode {
                LoadMode::Mass => "mass",
                LoadMode::Force => "force",
            },
            n as f64 / rate,
            t0_sim_s,
            model.seed
        ),
        params: *params,
        model: model.clone(),
        time_s: (0..n).map(|j| j as f64 / rate).collect(),
        accelerometers,
        proximity,
        load_cell,
        truth,
        t0_sim_s,
        clipped_samples: clipped,
    })
}

/// [`synthesize`] for a scenario; the description names it.
pub fn synthesize_scenario(
    scenario: &Scenario,
    seconds: f64,
    model: &SensorModel,
    progress: impl Progress<SynthProgress>,
) -> Result<SynthRecording, SynthError> {
    let mut rec = synthesize(&scenario.params, seconds, model, progress)?;
    rec.description = format!("{} ({})", rec.description, scenario.name);
    Ok(rec)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_counts_simulated_time_up_to_the_end_and_changes_nothing() {
        let params = Scenario::bundled("frame1").unwrap().params;
        let model = SensorModel::daq();
        let seen = std::sync::Mutex::new(Vec::new());
        let with = synthesize(&params, 0.2, &model, |p: &SynthProgress| {
            seen.lock().unwrap().push((p.done_s, p.total_s))
        })
        .unwrap();
        let seen = seen.into_inner().unwrap();
        let total = seen[0].1;
        // The end of the sampling grid: settling and the recording, to within a sample.
        assert!((total - (0.2 + model.settle_s)).abs() < 1e-3, "{total}");
        assert!(seen.windows(2).all(|w| w[1].0 > w[0].0 && w[1].1 == total));
        let last = seen.last().unwrap().0;
        assert!(
            total - last < 1.0 / params.exciter.freq_hz + 1e-9,
            "{last} of {total}"
        );
        let plain = synthesize(&params, 0.2, &model, ()).unwrap();
        assert_eq!(with.time_s, plain.time_s);
        assert_eq!(with.load_cell, plain.load_cell);
    }
}
