//! The synthesiser: the core simulator sampled on a fine grid, seen through the sensor models.

use std::f64::consts::PI;

use compactor_core::model::rocking::{RockingGeometry, RockingState};
use compactor_core::model::{HybridModel, PlateState};
use compactor_core::ode::Tolerances;
use compactor_core::scenario::rocking::ModelKind;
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

impl<M: HybridModel<N>, const N: usize> compactor_core::simulate::Observer<M, N>
    for PeriodProgress<'_>
{
    fn on_period(&mut self, index: u64, _state: &M::Observed) {
        self.progress.tell(&SynthProgress {
            done_s: (index + 1) as f64 * self.period_s,
            total_s: self.end_s,
        });
    }
}

/// The model's motion at one instant of the internal grid, as the sensors see it (`z` down,
/// pitch nose down positive, MODEL.md): accelerations at the mass centres.
#[derive(Debug, Clone, Copy)]
struct Motion {
    t_s: f64,
    angle_rad: f64,
    /// Plate heave, m/s².
    a1: f64,
    /// Plate pitch, rad/s².
    alpha1: f64,
    /// Frame heave, m/s².
    a2: f64,
    /// Frame pitch, rad/s².
    alpha2: f64,
}

impl Motion {
    fn vertical(r: &PlateState) -> Self {
        Self {
            t_s: r.t_s,
            angle_rad: r.exciter_angle_rad,
            a1: r.a1_m_s2,
            alpha1: 0.0,
            a2: r.a2_m_s2,
            alpha2: 0.0,
        }
    }

    fn rocking(r: &RockingState) -> Self {
        Self {
            t_s: r.t_s,
            angle_rad: r.exciter_angle_rad,
            a1: r.a1_m_s2,
            alpha1: r.pitch_acc1_rad_s2,
            a2: r.a2_m_s2,
            alpha2: r.pitch_acc2_rad_s2,
        }
    }
}

/// The internal sampling grid of a recording: its rate, where the recording starts in it, and
/// the filters' pre-roll.
struct Grid {
    n: usize,
    m: u64,
    r_int: f64,
    lc_rate: Option<f64>,
    first: u64,
    pre: u64,
    i0: u64,
    last: u64,
}

impl Grid {
    fn new(seconds: f64, model: &SensorModel) -> Result<Self, SynthError> {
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
        let first = (model.settle_s * rate).round() as u64 * m; // the recording's first sample
        let pre = ((0.05 * r_int).ceil() as u64).min(first); // filter pre-roll
        Ok(Self {
            n,
            m,
            r_int,
            lc_rate,
            first,
            pre,
            i0: first - pre,
            last: first + (n as u64 - 1) * m,
        })
    }

    /// A sampler of the whole grid.
    fn sampler<O>(&self) -> GridSampler<O> {
        GridSampler::new(self.r_int, self.i0, self.last)
    }

    /// Runs `sim` from rest through the grid's last point, `progress` told each period, and
    /// returns its observations on the grid (every point, or an error).
    fn run<M: HybridModel<N>, const N: usize>(
        &self,
        mut sim: Simulation<M, N>,
        seconds: f64,
        progress: &dyn Progress<SynthProgress>,
    ) -> Result<Vec<M::Observed>, SynthError> {
        let mut sampler = self.sampler::<M::Observed>();
        let mut periods = PeriodProgress {
            end_s: sampler.end_s(),
            period_s: sim.period_s(),
            progress,
        };
        sim.run_until(sampler.end_s(), &mut (&mut sampler, &mut periods))?;
        let rows = sampler.into_rows();
        self.complete(&rows, seconds)?;
        Ok(rows)
    }

    /// Checks that the run sampled every grid point.
    fn complete<O>(&self, rows: &[O], seconds: f64) -> Result<(), SynthError> {
        if rows.len() as u64 != self.last - self.i0 + 1 {
            return Err(invalid(
                "seconds",
                seconds,
                "a run the simulator samples completely (internal error: samples missing)",
            ));
        }
        Ok(())
    }

    /// Row of recording sample `j` in the grid's samples.
    fn at(&self, j: usize) -> usize {
        (self.first - self.i0) as usize + j * self.m as usize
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
    let grid = Grid::new(seconds, model)?;
    let sim = Simulation::new(params, Tolerances::default())?;
    let rows: Vec<PlateState> = grid.run(sim, seconds, &progress)?;
    let motion: Vec<Motion> = rows.iter().map(Motion::vertical).collect();
    let truth = Truth::Vertical((0..grid.n).map(|j| rows[grid.at(j)]).collect());
    sense(params, &grid, &motion, None, truth, model)
}

/// [`synthesize`] on the rocking model with `geometry` (MODEL.md's rocking plate): each plate
/// and frame sensor sees its body's heave and pitch at its mounting position (see the module
/// docs), the sensor model and everything else as [`synthesize`]'s.
pub fn synthesize_rocking(
    params: &ModelParams,
    geometry: &RockingGeometry,
    seconds: f64,
    model: &SensorModel,
    progress: impl Progress<SynthProgress>,
) -> Result<SynthRecording, SynthError> {
    let grid = Grid::new(seconds, model)?;
    let sim = Simulation::rocking(params, geometry, Tolerances::default())?;
    let rows: Vec<RockingState> = grid.run(sim, seconds, &progress)?;
    let motion: Vec<Motion> = rows.iter().map(Motion::rocking).collect();
    let truth = Truth::Rocking {
        geometry: *geometry,
        states: (0..grid.n).map(|j| rows[grid.at(j)]).collect(),
    };
    sense(params, &grid, &motion, Some(geometry), truth, model)
}

/// The sensors' outputs of the sampled `motion` (`geometry` for the rocking model: the sensors
/// then see the model's pitch), with the simulated `truth` at the recording's samples.
fn sense(
    params: &ModelParams,
    grid: &Grid,
    rows: &[Motion],
    geometry: Option<&RockingGeometry>,
    truth: Truth,
    model: &SensorModel,
) -> Result<SynthRecording, SynthError> {
    let Grid {
        n,
        r_int,
        lc_rate,
        first,
        pre,
        last,
        ..
    } = *grid;
    let rate = model.sample_rate_hz;
    let at = |j: usize| grid.at(j);

    // True specific forces at the internal rate: the plate's at the exciter axis, `x_e` ahead
    // of its mass centre on the rocking model (the sensors' positions are the axis's).
    let mach = &params.machine;
    let m_lower = mach.lower_mass_kg();
    let amp = params.exciter_amplitude_n();
    let x_e = geometry.map_or(0.0, |g| g.exciter_ahead_m);
    let f1: Vec<f64> = match geometry {
        None => rows.iter().map(|r| GRAVITY_M_S2 - r.a1).collect(),
        Some(_) => rows
            .iter()
            .map(|r| GRAVITY_M_S2 - (r.a1 + x_e * r.alpha1))
            .collect(),
    };
    let f2: Vec<f64> = rows.iter().map(|r| GRAVITY_M_S2 - r.a2).collect();
    let ax: Vec<f64> = rows
        .iter()
        .map(|r| amp * r.angle_rad.cos() / m_lower)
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
        let mut truth: [Vec<f64>; 3] = match (part, geometry) {
            (Part::Plate, None) => {
                let tilt = model.pitch_per_m * place.x_m + model.roll_per_m * place.y_m;
                let z = f1.iter().map(|&f| f + (f - GRAVITY_M_S2) * tilt).collect();
                [ax.clone(), zeros.clone(), z]
            }
            // The model's pitch at the sensor's position; its roll is the sensor model's.
            (Part::Plate, Some(_)) => {
                let roll = model.roll_per_m * place.y_m;
                let z = f1
                    .iter()
                    .zip(rows)
                    .map(|(&f, r)| f - place.x_m * r.alpha1 + (f - GRAVITY_M_S2) * roll)
                    .collect();
                [ax.clone(), zeros.clone(), z]
            }
            (Part::Frame, None) => [zeros.clone(), zeros.clone(), f2.clone()],
            (Part::Frame, Some(_)) => {
                let x = x_e + place.x_m;
                let z = f2
                    .iter()
                    .zip(rows)
                    .map(|(&f, r)| f - x * r.alpha2)
                    .collect();
                [zeros.clone(), zeros.clone(), z]
            }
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
                let psi = rows[at(j)].angle_rad.to_degrees();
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
            let mut force: Vec<f64> = rows.iter().map(|r| hold_down_n(params, r.a2)).collect();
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

    let t0_sim_s = rows[at(0)].t_s;
    let load = &params.load;
    Ok(SynthRecording {
        description: format!(
            "synthetic{}: {:.1} Hz, m_a {:.0} kg ({}), {:.2} s after {:.2} s settling, seed {}",
            match geometry {
                None => String::new(),
                Some(g) => format!(
                    " (rocking model, x_e {} m, h_e {} m)",
                    g.exciter_ahead_m, g.exciter_above_m
                ),
            },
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

/// [`synthesize`] for a scenario, on its model ([`synthesize_rocking`] with its geometry for
/// `model = "rocking"`); the description names it.
pub fn synthesize_scenario(
    scenario: &Scenario,
    seconds: f64,
    model: &SensorModel,
    progress: impl Progress<SynthProgress>,
) -> Result<SynthRecording, SynthError> {
    let mut rec = match scenario.model {
        ModelKind::Vertical => synthesize(&scenario.params, seconds, model, progress)?,
        ModelKind::Rocking => synthesize_rocking(
            &scenario.params,
            &scenario.rocking.geometry,
            seconds,
            model,
            progress,
        )?,
    };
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
