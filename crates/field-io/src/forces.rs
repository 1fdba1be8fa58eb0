//! Exciter force, plate and frame accelerations, and the soil contact force `F_b`.
//!
//! See `docs/field-io.md` for the derivation. In short, with `f1`, `f2` the **upward specific
//! forces** (what the accelerometers read, +g at rest) of the plate at the exciter axis and of the
//! frame, and the model's `z` positive down (`z'' = g − f`):
//!
//! ```text
//! frame:  m_f z2'' = m_f g + F_lc + F_r
//! plate:  (m_b + m_e) z1'' = (m_b + m_e) g − F_r − F_ex − F_b
//! sum:    F_b = (m_b + m_e) f1 + m_f f2 + F_lc − F_ex
//! ```
//!
//! Gravity cancels: `F_b` needs no value of `g`. Without a load cell, `F_lc` is replaced by the
//! layout's `m_a`: `F_b = (m_b + m_e) f1 + (m_f + m_a) f2 − F_ex` (MODEL.md eq. 5).
//! `F_ex = m_e e θ² sin(ψ + offset)`, θ = 2π f from the pulse track.
//!
//! The plate's `f1` at the exciter axis is the plane `a + b x + c y` fitted by least squares
//! through the plate sensors, evaluated at `x = y = 0` (the sensors are not symmetric about the
//! axis, so their plain mean would be biased by pitch). Its slopes are the rotations: pitch
//! (front up) `= b` and roll (left up) `= c`, in rad/s².
//!
//! **Ring-offset calibration** (`offset_deg = "auto"`). The data identify the offset only through
//! flight phases: while the plate is off the ground `F_b = 0`, so there the measured
//! `G = (m_b + m_e) f1 + m_f f2 + F_lc` *is* `F_ex = A sin ψ cos δ + A cos ψ sin δ`. In continuous
//! contact the fundamental of `F_b` and `F_ex` cannot be separated from the data alone, and the
//! offset must come from the layout. The method:
//! 1. G, `A sin ψ`, `A cos ψ` are low-passed (zero phase, 6 × the median frequency, at most 1 kHz);
//! 2. for δ on a 1° grid, count the samples with `|G − F_ex(δ)| < 4 % A` (the time the soil force
//!    is zero); the flight phases make this count peak at the true δ: off it, the flight shows the
//!    sinusoid `F_ex(δ₀) − F_ex(δ)` instead of a flat zero;
//! 3. on the samples so selected, least squares `G = p A sin ψ + q A cos ψ + r` gives
//!    `δ = atan2(q, p)` to sub-degree precision (`r` absorbs accelerometer offsets, and
//!    `hypot(p, q)` should be 1: it checks `m_e e` and the sensitivities); repeated three times.
//!
//! The offset is refused (an error asking for `offset_deg` in the layout) when fewer than 5 % of the
//! samples are selected, when their residual RMS exceeds 0.4 of the band's half-width (a band
//! filled by chance crossings, not by a flat flight phase, gives about 0.58), or when `hypot(p, q)`
//! is outside 0.8..1.25.

use compactor_core::compare::{FieldWindow, PitchWindow};
use compactor_core::{TimeSeries, GRAVITY_M_S2};

use crate::exciter::{track, AngleTrack, PulseEvent, Rotation};
use crate::layout::Part;
pub use crate::plane::PlaneFit;
use crate::plane::{invert3, plane_series};
use crate::recording::{fwd_name, prox_name, up_name, Recording, LOAD_CELL};
use crate::signal::{fill_gaps_in_place, finite_mean, quantile, zero_phase_in_place, Pass};
use crate::Error;

/// `ForceOptions::lowpass_hz` must be at least this many times the exciter frequency.
pub const LOWPASS_MIN_FACTOR: f64 = 2.0;

/// Options of [`Recording::forces`].
#[derive(Debug, Clone, PartialEq)]
pub struct ForceOptions {
    /// Remove each accelerometer's offset by setting its vertical mean over the recording to the
    /// model's g (and the forward mean to 0): on average the plate does not accelerate.
    /// Default true. Sensitivity errors are not corrected.
    pub remove_accel_bias: bool,
    /// Zero-phase low-pass of the output forces and accelerations, Hz; `None` (default) keeps the
    /// full bandwidth. It must be at least [`LOWPASS_MIN_FACTOR`] times the highest exciter
    /// frequency measured (the 95 % quantile) and below half the sample rate, else
    /// [`Recording::forces`] refuses it: a lower corner takes away the harmonics that make
    /// the impacts (below the exciter frequency, the force itself).
    pub lowpass_hz: Option<f64>,
    /// Ring offset, deg, overriding the layout (and the calibration); default `None`.
    pub offset_deg: Option<f64>,
}

impl Default for ForceOptions {
    fn default() -> Self {
        Self {
            remove_accel_bias: true,
            lowpass_hz: None,
            offset_deg: None,
        }
    }
}

/// How the ring offset was found.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The offset, deg, in (−180, 180].
    pub offset_deg: f64,
    /// Share of the samples used (flight, `F_b ≈ 0`).
    pub flight_fraction: f64,
    /// `hypot(p, q)`: measured over modelled exciter amplitude in flight (ideal 1).
    pub amplitude_ratio: f64,
    /// RMS of `G − F_ex` over the flight samples, N (the noise floor of `F_b`).
    pub residual_rms_n: f64,
}

/// What [`Recording::forces`] found besides the series.
#[derive(Debug, Clone, PartialEq)]
pub struct ExciterReport {
    /// The sense of rotation.
    pub rotation: Rotation,
    /// The ring offset used, deg.
    pub offset_deg: f64,
    /// The calibration, when the offset was calibrated.
    pub calibration: Option<Calibration>,
    /// Pulses found (after dropping doubled ones).
    pub pulses: usize,
    /// Missing, doubled and irregular pulses.
    pub events: Vec<PulseEvent>,
    /// Pulse thresholds used, V, per sensor.
    pub thresholds_v: Vec<f64>,
}

/// Forces and accelerations over the recording.
///
/// Channels of `series` (time axis of the recording):
/// `freq` (Hz), `angle` (rad, calibrated ψ wrapped to [0, 2π): π/2 = unbalance at the top),
/// `F_ex` (N, upward vertical exciter force), `F_ex_x` (N, forward horizontal exciter force),
/// `F_b` (N, soil force on the plate, compression positive), `F_lc` (N, load cell, or `m_a g`),
/// `z1_acc` and `z2_acc` (m/s², plate at the exciter axis and frame, the model's `z''`: positive
/// **down**, gravity removed), `pitch_acc` (rad/s², front up positive), `roll_acc` (rad/s², left up
/// positive).
#[derive(Debug, Clone, PartialEq)]
pub struct Forces {
    /// The signals.
    pub series: TimeSeries,
    /// Exciter findings.
    pub exciter: ExciterReport,
    /// The time axis gives a sample rate or exciter frequency no plate has (see
    /// [`crate::plausible::time_scale`]); `None` when both are plausible.
    pub time_scale: Option<crate::plausible::TimeScale>,
}

impl Forces {
    /// The stretch `[t0_s, t1_s]` as the core's [`FieldWindow`] for a comparison with the model:
    /// angle, frequency, `F_ex`, `F_b` and the mean hold-down force `F_lc` (the load cell's, or
    /// the layout's `m_a g` without one: the load `F_b` was computed with), averaged over a whole
    /// number of exciter periods (a multiple of 4 where the window is long enough) so that the
    /// frame's acceleration averages out of it.
    pub fn field_window(&self, t0_s: f64, t1_s: f64) -> Result<FieldWindow, Error> {
        let s = self.series.window(t0_s, t1_s);
        let no_data = |why: String| Error::NoData {
            origin: format!("window {t0_s}..{t1_s} s"),
            why,
        };
        let (a, b) = match (self.series.time_s().first(), self.series.time_s().last()) {
            (Some(a), Some(b)) => (*a, *b),
            _ => (f64::NAN, f64::NAN),
        };
        // Half a sample of slack at either end (a window given to the sample).
        let slack = 0.5 * (b - a) / (self.series.len().max(2) - 1) as f64;
        if s.len() < 2 || t0_s < a - slack || t1_s > b + slack || t0_s >= t1_s {
            return Err(no_data(format!(
                "{} samples in it; expected a window FROM..TO inside the {} s read (the first and \
                 last sample; a window reaching past an end would compare fewer periods than asked \
                 for)",
                s.len(),
                span_inside(a, b)
            )));
        }
        let ch = |name: &str| {
            s.values(name)
                .map(<[f64]>::to_vec)
                .ok_or_else(|| no_data(format!("no {name} channel")))
        };
        let f_lc = ch("F_lc")?;
        let freq = ch("freq")?;
        // The hold-down pushes the frame with m_a (g - z2''): its mean is m_a g only over whole
        // cycles of the motion (a double jump's cycle is two exciter periods). Average over the
        // longest stretch of 4, else 2, else 1 whole exciter periods from the window's start.
        let t = s.time_s();
        let f_mean = finite_mean(&freq).unwrap_or(f64::NAN);
        let span = t[t.len() - 1] - t[0];
        let whole = [4.0, 2.0, 1.0]
            .iter()
            .map(|m| (span * f_mean / m).floor() * m / f_mean)
            .find(|d| *d > 0.0)
            .unwrap_or(span);
        let n_load = t.partition_point(|&x| x < t[0] + whole).max(1);
        Ok(FieldWindow {
            time_s: t.to_vec(),
            angle_rad: ch("angle")?,
            freq_hz: freq,
            exciter_force_n: ch("F_ex")?,
            soil_force_n: ch("F_b")?,
            hold_down_n: finite_mean(&f_lc[..n_load]),
        })
    }
}

impl Forces {
    /// The plate's pitch and the vertical motion of its front and rear sensor rows over
    /// `[t0_s, t1_s]`, on the samples of [`Forces::field_window`] for the same stretch: the pitch
    /// (front up) of the plane fit, and its value `z1'' − x pitch` at each row's mean `x` (the
    /// plate sensors of `layout` ahead of the exciter axis, and those behind it).
    pub fn pitch_window(
        &self,
        t0_s: f64,
        t1_s: f64,
        layout: &crate::Layout,
    ) -> Result<PitchWindow, Error> {
        let s = self.series.window(t0_s, t1_s);
        let origin = format!("window {t0_s}..{t1_s} s");
        let row = |front: bool| {
            let xs: Vec<f64> = layout
                .accelerometers_on(Part::Plate)
                .map(|a| a.x_m)
                .filter(|&x| if front { x > 0.0 } else { x < 0.0 })
                .collect();
            (!xs.is_empty()).then(|| xs.iter().sum::<f64>() / xs.len() as f64)
        };
        let (Some(front_x_m), Some(rear_x_m)) = (row(true), row(false)) else {
            return Err(Error::NoData {
                origin,
                why: "the layout has no plate sensor ahead of the exciter axis or none behind \
                      it; expected front and rear sensors (x > 0 and x < 0) for the plate's \
                      front and rear motion"
                    .to_string(),
            });
        };
        let ch = |name: &str| {
            s.values(name).ok_or_else(|| Error::NoData {
                origin: origin.clone(),
                why: format!("no {name} channel"),
            })
        };
        let (z1, pitch) = (ch("z1_acc")?, ch("pitch_acc")?);
        let at = |x: f64| z1.iter().zip(pitch).map(|(z, p)| z - x * p).collect();
        Ok(PitchWindow {
            front_acc_m_s2: at(front_x_m),
            rear_acc_m_s2: at(rear_x_m),
            pitch_acc_rad_s2: pitch.to_vec(),
            front_x_m,
            rear_x_m,
        })
    }
}

/// `a..b` with 4 decimals, rounded inwards (`a` up, `b` down) so that a window written as
/// printed lies inside: 5.9996875 is `5.9996`, not `6.000`.
pub fn span_inside(a: f64, b: f64) -> String {
    // A hair of slack so that a time given to 4 decimals (1.5 read as 1.4999999) stays itself.
    // `+ 0.0` turns the -0 of a start at 0 into 0.
    let up = ((a * 1e4) - 1e-6).ceil() / 1e4 + 0.0;
    let down = ((b * 1e4) + 1e-6).floor() / 1e4 + 0.0;
    format!("{up:.4}..{down:.4}")
}

/// Plate and frame upward specific forces (m/s²), the plane slopes and the load cell (N).
pub(crate) struct Kinematics {
    pub f1: Vec<f64>,
    pub pitch: Vec<f64>,
    pub roll: Vec<f64>,
    pub f2: Vec<f64>,
    pub f_lc: Vec<f64>,
    pub has_load_cell: bool,
}

impl Recording {
    /// One accelerometer signal, with its offset removed when asked (mean set to `target`).
    /// Implausible and clipped samples ([`Recording::excluded`]) are gaps (`NaN`), before the
    /// mean is taken: the plane fit then drops that sensor at those samples.
    pub(crate) fn accel(
        &self,
        name: &str,
        target: f64,
        remove_bias: bool,
    ) -> Result<Vec<f64>, Error> {
        let mut v = self.signal(name)?.to_vec();
        if let Some(mask) = self.excluded(name) {
            for (x, out) in v.iter_mut().zip(mask) {
                if out {
                    *x = f64::NAN;
                }
            }
        }
        if let (true, Some(m)) = (remove_bias, finite_mean(&v)) {
            for x in v.iter_mut() {
                *x = *x - m + target;
            }
        }
        Ok(v)
    }

    pub(crate) fn kinematics(&self, remove_bias: bool) -> Result<Kinematics, Error> {
        let n = self.series.len();
        let plate: Vec<_> = self.layout.accelerometers_on(Part::Plate).collect();
        let points: Vec<(f64, f64)> = plate.iter().map(|a| (a.x_m, a.y_m)).collect();
        // Each group's copies of its sensors are freed once their result is made.
        let [f1, pitch, roll] = {
            let signals = plate
                .iter()
                .map(|a| self.accel(&up_name(&a.name), GRAVITY_M_S2, remove_bias))
                .collect::<Result<Vec<_>, _>>()?;
            plane_series(&points, &signals, n)
        };
        // Frame: the mean of the frame sensors (one on the WBB 530).
        let f2: Vec<f64> = {
            let frames = self
                .layout
                .accelerometers_on(Part::Frame)
                .map(|a| self.accel(&up_name(&a.name), GRAVITY_M_S2, remove_bias))
                .collect::<Result<Vec<_>, _>>()?;
            (0..n)
                .map(|i| frames.iter().map(|f| f[i]).sum::<f64>() / frames.len() as f64)
                .collect()
        };
        let (f_lc, has_load_cell) = match self.layout.load_cell {
            Some(_) => (self.signal(LOAD_CELL)?.to_vec(), true),
            None => (vec![0.0; n], false),
        };
        Ok(Kinematics {
            f1,
            pitch,
            roll,
            f2,
            f_lc,
            has_load_cell,
        })
    }

    /// The exciter's pulse track (nominal angles, no offset).
    pub fn angle_track(&self) -> Result<AngleTrack, Error> {
        let prox = &self.layout.proximity;
        let signals = prox
            .sensors
            .iter()
            .map(|s| self.signal(&prox_name(&s.name)))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(track(self.series.time_s(), &signals, prox)?)
    }

    /// Calibrates the proximity ring's offset from the flight phases (see the module docs).
    pub fn calibrate_offset(&self) -> Result<Calibration, Error> {
        let tr = self.angle_track()?;
        let (angle, freq) = tr.sample(self.series.time_s());
        let k = self.kinematics(true)?;
        self.calibrate_with(&k, &angle, &freq)
    }

    fn calibrate_with(
        &self,
        k: &Kinematics,
        angle_deg: &[f64],
        freq: &[f64],
    ) -> Result<Calibration, Error> {
        let m = &self.layout.machine;
        let m_lower = m.lower_mass_kg();
        let m_frame = m.frame_mass_kg
            + if k.has_load_cell {
                0.0
            } else {
                self.layout.added_mass_kg
            };
        let n = self.series.len();
        let amp = |i: usize| m.static_moment_kg_m() * (std::f64::consts::TAU * freq[i]).powi(2);
        let mut g = Vec::with_capacity(n);
        let mut s = Vec::with_capacity(n);
        let mut c = Vec::with_capacity(n);
        for (i, deg) in angle_deg.iter().enumerate().take(n) {
            let a = amp(i);
            let psi = deg.to_radians();
            g.push(m_lower * k.f1[i] + m_frame * k.f2[i] + k.f_lc[i]);
            s.push(a * psi.sin());
            c.push(a * psi.cos());
        }
        let f_med = quantile(freq, 0.5).unwrap_or(f64::NAN);
        let rate = 1.0 / self.dt_s;
        let corner = (6.0 * f_med).min(1000.0);
        // Skip one turn at each end (filter and extrapolation edges).
        let edge = if f_med > 0.0 {
            (rate / f_med).ceil() as usize
        } else {
            0
        };
        let idx: Vec<usize> = (edge..n.saturating_sub(edge))
            .filter(|&i| g[i].is_finite() && s[i].is_finite())
            .collect();
        let not_identifiable = |why: String| Error::Calibration {
            origin: self.origin.clone(),
            why,
        };
        if idx.len() < 100 {
            return Err(not_identifiable(format!(
                "only {} usable samples",
                idx.len()
            )));
        }
        // Filtered in their own buffers: a whole recording's calibration holds three signals.
        let lp = |mut x: Vec<f64>| {
            fill_gaps_in_place(&mut x);
            zero_phase_in_place(Pass::Low, corner, rate, &mut x);
            x
        };
        let (gl, sl, cl) = (lp(g), lp(s), lp(c));
        let tol = |i: usize| 0.04 * amp(i);
        // The band's half-width at each usable sample, for the 360 counts.
        let band: Vec<(usize, f64)> = idx.into_iter().map(|i| (i, tol(i))).collect();
        let mut best = (0usize, 0.0f64);
        for step in 0..360 {
            let d = (step as f64).to_radians();
            let (cd, sd) = (d.cos(), d.sin());
            let count = band
                .iter()
                .filter(|&&(i, t)| (gl[i] - sl[i] * cd - cl[i] * sd).abs() < t)
                .count();
            if count > best.0 {
                best = (count, d);
            }
        }
        let mut delta = best.1;
        let mut bias = 0.0;
        let mut ratio = 1.0;
        let mut used: Vec<usize> = Vec::new();
        for _ in 0..3 {
            let (cd, sd) = (ratio * delta.cos(), ratio * delta.sin());
            used = band
                .iter()
                .filter(|&&(i, t)| (gl[i] - sl[i] * cd - cl[i] * sd - bias).abs() < t)
                .map(|&(i, _)| i)
                .collect();
            if used.len() < 10 {
                break;
            }
            // Normal equations for [p q r].
            let mut mtx = [[0.0f64; 3]; 3];
            let mut rhs = [0.0f64; 3];
            for &i in &used {
                let r = [sl[i], cl[i], 1.0];
                for a in 0..3 {
                    rhs[a] += r[a] * gl[i];
                    for b in 0..3 {
                        mtx[a][b] += r[a] * r[b];
                    }
                }
            }
            let Some(inv) = invert3(&mtx) else { break };
            let p: Vec<f64> = (0..3)
                .map(|a| (0..3).map(|b| inv[a][b] * rhs[b]).sum())
                .collect();
            delta = p[1].atan2(p[0]);
            ratio = p[0].hypot(p[1]);
            bias = p[2];
        }
        let flight_fraction = used.len() as f64 / band.len() as f64;
        let (cd, sd) = (ratio * delta.cos(), ratio * delta.sin());
        let rss: f64 = used
            .iter()
            .map(|&i| (gl[i] - sl[i] * cd - cl[i] * sd - bias).powi(2))
            .sum();
        let residual_rms_n = (rss / used.len().max(1) as f64).sqrt();
        let tol_mean = used.iter().map(|&i| tol(i)).sum::<f64>() / used.len().max(1) as f64;
        // In real flight the residual is noise, well inside the band; a band filled by chance
        // crossings is nearly uniform (RMS = band / sqrt 3 = 0.58 of its half-width).
        if flight_fraction < 0.05 || residual_rms_n > 0.4 * tol_mean {
            return Err(not_identifiable(format!(
                "{:.1} % of the samples look like a flight phase (F_b = 0), with a residual of {residual_rms_n:.0} N (expected at least 5 % and below {:.0} N); in continuous contact the ring offset cannot be told from the soil force; set proximity.offset_deg in the layout",
                100.0 * flight_fraction,
                0.4 * tol_mean
            )));
        }
        if !(0.8..=1.25).contains(&ratio) {
            return Err(not_identifiable(format!(
                "in the flight phases the measured force is {ratio:.2} times m_e e θ² (expected about 1: check the masses, m_e e and the units); set proximity.offset_deg in the layout"
            )));
        }
        let mut offset_deg = delta.to_degrees();
        if offset_deg <= -180.0 {
            offset_deg += 360.0;
        }
        Ok(Calibration {
            offset_deg,
            flight_fraction,
            amplitude_ratio: ratio,
            residual_rms_n,
        })
    }

    /// Exciter force, accelerations and the soil force over the whole recording. On a time axis
    /// no plate has ([`crate::plausible::time_scale`]: times in ms read as s, say) a failure is
    /// [`Error::TimeScale`], which says so before the error met; a success carries it in
    /// [`Forces::time_scale`].
    pub fn forces(&self, opts: &ForceOptions) -> Result<Forces, Error> {
        let tr = self.angle_track()?;
        let time = self.series.time_s().to_vec();
        let (angle, freq) = tr.sample(&time);
        let scale = crate::plausible::time_scale(
            1.0 / self.dt_s,
            quantile(&freq, 0.5),
            self.layout.source == crate::layout::SourceKind::Csv,
        );
        match (self.forces_on(opts, &tr, time, angle, freq), scale) {
            (Ok(mut f), scale) => {
                f.time_scale = scale;
                Ok(f)
            }
            (Err(e), Some(scale)) => Err(Error::TimeScale {
                origin: self.origin.clone(),
                scale,
                then: Box::new(e),
            }),
            (Err(e), None) => Err(e),
        }
    }

    fn forces_on(
        &self,
        opts: &ForceOptions,
        tr: &AngleTrack,
        time: Vec<f64>,
        angle: Vec<f64>,
        freq: Vec<f64>,
    ) -> Result<Forces, Error> {
        if let Some(lp) = opts.lowpass_hz {
            let f_hi = quantile(&freq, 0.95).unwrap_or(f64::NAN);
            let (lo, hi) = (LOWPASS_MIN_FACTOR * f_hi, 0.5 / self.dt_s);
            if !(lp >= lo && lp < hi) {
                return Err(Error::Option {
                    origin: self.origin.clone(),
                    option: "lowpass_hz".to_string(),
                    value: format!("{lp}"),
                    expected: format!(
                        "a corner frequency of {lo:.1} Hz up to {hi:.0} Hz: at least twice the \
                         highest exciter frequency measured ({f_hi:.1} Hz; a lower corner takes \
                         away the harmonics that make the impacts, below {f_hi:.1} Hz the force \
                         itself) and below half the sample rate"
                    ),
                });
            }
        }
        let k = self.kinematics(opts.remove_accel_bias)?;
        let (offset_deg, calibration) = match opts.offset_deg.or(self.layout.proximity.offset_deg) {
            Some(o) => (o, None),
            None => {
                let c = self.calibrate_with(&k, &angle, &freq)?;
                (c.offset_deg, Some(c))
            }
        };
        let m = &self.layout.machine;
        let m_lower = m.lower_mass_kg();
        let m_frame = m.frame_mass_kg
            + if k.has_load_cell {
                0.0
            } else {
                self.layout.added_mass_kg
            };
        let n = time.len();
        // The outputs are made in the buffers of the inputs they replace (the angle, the plate's
        // and the frame's specific forces, the load cell): a whole recording holds them once.
        let Kinematics {
            mut f1,
            pitch,
            roll,
            mut f2,
            mut f_lc,
            has_load_cell,
        } = k;
        let mut angle = angle;
        let (mut f_ex, mut f_ex_x, mut f_b) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            let psi = (angle[i] + offset_deg).to_radians();
            let a = m.static_moment_kg_m() * (std::f64::consts::TAU * freq[i]).powi(2);
            let fe = a * psi.sin();
            let lc = if has_load_cell { f_lc[i] } else { 0.0 };
            angle[i] = psi.rem_euclid(std::f64::consts::TAU);
            f_ex[i] = fe;
            f_ex_x[i] = a * psi.cos();
            f_b[i] = m_lower * f1[i] + m_frame * f2[i] + lc - fe;
            f_lc[i] = if has_load_cell {
                lc
            } else {
                self.layout.added_mass_kg * GRAVITY_M_S2
            };
            f1[i] = GRAVITY_M_S2 - f1[i];
            f2[i] = GRAVITY_M_S2 - f2[i];
        }
        let mut ch: Vec<(&str, &str, Vec<f64>)> = vec![
            ("freq", "Hz", freq),
            ("angle", "rad", angle),
            ("F_ex", "N", f_ex),
            ("F_ex_x", "N", f_ex_x),
            ("F_b", "N", f_b),
            ("F_lc", "N", f_lc),
            ("z1_acc", "m/s^2", f1),
            ("z2_acc", "m/s^2", f2),
            ("pitch_acc", "rad/s^2", pitch),
            ("roll_acc", "rad/s^2", roll),
        ];
        if let Some(lp) = opts.lowpass_hz {
            let rate = 1.0 / self.dt_s;
            for c in ch.iter_mut().skip(2) {
                let gaps: Vec<bool> = c.2.iter().map(|v| !v.is_finite()).collect();
                fill_gaps_in_place(&mut c.2);
                zero_phase_in_place(Pass::Low, lp, rate, &mut c.2);
                for (v, gap) in c.2.iter_mut().zip(gaps) {
                    if gap {
                        *v = f64::NAN;
                    }
                }
            }
        }
        let mut series = TimeSeries::new(time).map_err(|e| Error::NoData {
            origin: self.origin.clone(),
            why: e.to_string(),
        })?;
        for (name, unit, values) in ch {
            series
                .add_channel(name, unit, values)
                .map_err(|e| Error::NoData {
                    origin: self.origin.clone(),
                    why: e.to_string(),
                })?;
        }
        Ok(Forces {
            series,
            exciter: ExciterReport {
                rotation: tr.rotation,
                offset_deg,
                calibration,
                pulses: tr.time_s.len(),
                events: tr.events.clone(),
                thresholds_v: tr.thresholds_v.clone(),
            },
            time_scale: None,
        })
    }

    /// Longitudinal specific forces of the plate sensors, m/s² (bias removed when asked).
    pub(crate) fn plate_fwd(&self, remove_bias: bool) -> Result<Vec<(f64, f64, Vec<f64>)>, Error> {
        self.layout
            .accelerometers_on(Part::Plate)
            .filter(|a| a.longitudinal.is_some())
            .map(|a| {
                Ok((
                    a.x_m,
                    a.y_m,
                    self.accel(&fwd_name(&a.name), 0.0, remove_bias)?,
                ))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A span is printed inside the samples it names (an end at 5.9997 s as `5.9996`, not
    /// `6.000`), so a message never shows a window that the check it reports would accept.
    #[test]
    fn spans_are_rounded_inwards() {
        assert_eq!(span_inside(0.0, 5.9996875), "0.0000..5.9996");
        assert_eq!(span_inside(0.0003125, 1.5), "0.0004..1.5000");
        assert_eq!(span_inside(-1.49999999999, 2.0000000001), "-1.5000..2.0000");
    }
}
