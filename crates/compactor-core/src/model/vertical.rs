//! [`PlateModel`]: the plate compactor on elastic-plastic soil as a hybrid [`System`].
//!
//! State vector `y` (see [`idx`]), `z` positive downward from the undeformed soil surface:
//!
//! | index | symbol | unit | meaning |
//! |---|---|---|---|
//! | 0 | `z1` | m | base plate displacement |
//! | 1 | `z1'` | m/s | base plate velocity |
//! | 2 | `z2` | m | frame displacement |
//! | 3 | `z2'` | m/s | frame velocity |
//! | 4 | `z_e` | m | elastic part of the soil surface displacement |
//! | 5 | `z_p` | m | plastic part (surface `z0 = z_e + z_p`) |
//! | 6 | `F_L` | N | soil force while loading (a state only in phase L) |
//! | 7 | `W_soil` | J | work done on the soil, `∫ F_b z1' dt` |
//!
//! Phases ([`Phase`]): **L** loading (`F_b' > 0`, plastic spring active), **U** unloading
//! (plastic spring locked), **F** flight (no contact, the surface relaxes). Events
//! ([`EventKind`]), each a falling zero crossing:
//!
//! - force peak (L → U): `g = c_e z1' + k_e z_e - F_L`, proportional to `F_b'` in L;
//! - force valley (U → L): `g = -F_b'` with `F_b' = k_e z1' + c_e z1''` in U;
//! - lift-off (U → F): `g = F_b = k_e z_e + c_e z1'`;
//! - touchdown (F → L, or F → U for elastic soil): `g = gap = z_e - (z1 - z_p)`.
//!
//! Resets are written so that a new phase's event function starts at exactly zero where it
//! starts at zero in exact arithmetic (after a valley, after lift-off); the integrator arms an
//! event only once its function is strictly positive, so nothing fires twice.

use std::cell::Cell;

use serde::Serialize;

use crate::angle::{sin_cos_small, SMALL_ANGLE_MAX_RAD};
use crate::names::stable_names;
use crate::ode::{EventAction, Forcing, SpeedHooks, System};
use crate::scenario::params::{ModelParams, GRAVITY_M_S2};

mod section;

pub(crate) use section::{expand, REDUCED_LEN};
pub use section::{free_coords, reduce, Reduced};

/// Indices into the state vector.
pub mod idx {
    /// `z1`, m.
    pub const Z1: usize = 0;
    /// `z1'`, m/s.
    pub const V1: usize = 1;
    /// `z2`, m.
    pub const Z2: usize = 2;
    /// `z2'`, m/s.
    pub const V2: usize = 3;
    /// `z_e`, m.
    pub const ZE: usize = 4;
    /// `z_p`, m.
    pub const ZP: usize = 5;
    /// `F_L`, N (phase L only).
    pub const FL: usize = 6;
    /// `W_soil`, J.
    pub const WSOIL: usize = 7;
}

/// The force peak and valley events take a soil-force rate below this fraction of
/// `(static weight + exciter amplitude) θ` as zero: a valley fires when `F_b'` rises through
/// `+δ`, a peak when it falls through `-δ`. That moves an event by `δ / F_b''`, about 1e-13 s,
/// and keeps round-off (a residual of a few ulp of the weight at rest drives a motion of
/// 1e-23 m whose force rate changes sign) from firing events that no physics asks for.
pub(crate) const RATE_DEADBAND: f64 = 1e-9;

/// Size of the model's state vector.
pub const STATE_LEN: usize = 8;

/// The model's state vector.
pub type State = [f64; STATE_LEN];

/// Soil phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum Phase {
    /// L: in contact, contact force growing, plastic spring active.
    Loading,
    /// U: in contact, contact force not growing, plastic spring locked.
    Unloading,
    /// F: no contact.
    Flight,
}

impl Phase {
    /// One-letter code: `L`, `U`, `F`.
    pub fn code(self) -> char {
        match self {
            Phase::Loading => 'L',
            Phase::Unloading => 'U',
            Phase::Flight => 'F',
        }
    }

    /// True in L and U.
    pub fn in_contact(self) -> bool {
        self != Phase::Flight
    }

    /// The phase as a number in a time series: 0 = L, 1 = U, 2 = F.
    pub(crate) fn number(self) -> f64 {
        match self {
            Phase::Loading => 0.0,
            Phase::Unloading => 1.0,
            Phase::Flight => 2.0,
        }
    }
}

/// The four transitions, in event-slot order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum EventKind {
    /// L → U at a force maximum.
    ForcePeak,
    /// U → L at a force minimum in contact.
    ForceValley,
    /// U → F: the contact force reaches zero.
    LiftOff,
    /// F → L (or U): the plate reaches the relaxing surface.
    Touchdown,
}

impl EventKind {
    /// All kinds in slot order.
    pub const ALL: [EventKind; 4] = [
        EventKind::ForcePeak,
        EventKind::ForceValley,
        EventKind::LiftOff,
        EventKind::Touchdown,
    ];

    /// The kind of event slot `i`.
    pub(crate) fn from_index(i: usize) -> EventKind {
        Self::ALL[i]
    }
}

// Snake-case names, as written in `events.csv`.
stable_names!(EventKind, "event kind", {
    ForcePeak => "force_peak",
    ForceValley => "force_valley",
    LiftOff => "lift_off",
    Touchdown => "touchdown",
});

/// All derived quantities at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlateState {
    /// Time, s.
    pub t_s: f64,
    /// Plate displacement `z1`, m (down).
    pub z1_m: f64,
    /// Frame displacement `z2`, m (down).
    pub z2_m: f64,
    /// Plate velocity, m/s.
    pub v1_m_s: f64,
    /// Frame velocity, m/s.
    pub v2_m_s: f64,
    /// Plate acceleration, m/s².
    pub a1_m_s2: f64,
    /// Frame acceleration, m/s².
    pub a2_m_s2: f64,
    /// Gap between soil surface and plate `z0 - z1`, m (0 in contact).
    pub gap_m: f64,
    /// Elastic soil displacement `z_e`, m.
    pub z_e_m: f64,
    /// Plastic soil displacement `z_p`, m.
    pub z_p_m: f64,
    /// Soil contact force `F_b`, N (compression positive).
    pub soil_force_n: f64,
    /// Exciter force `F_ex`, N (upward positive).
    pub exciter_force_n: f64,
    /// Buffer force `F_r`, N.
    pub buffer_force_n: f64,
    /// Exciter angle `θt + φ0`, rad, wrapped to `[0, 2π)`.
    pub exciter_angle_rad: f64,
    /// Work done on the soil since t = 0, J.
    pub soil_work_j: f64,
    /// Soil phase.
    pub phase: Phase,
}

/// `φ` reduced to `[0, 2π)`, rad: `rem_euclid` is exact for any finite angle (1e300 degrees
/// included), and a result that rounds up to `2π` is `0` (so `sin` is exactly 0 there, not
/// `-2.4e-16`).
pub(crate) fn reduce_angle_rad(phi: f64) -> f64 {
    let r = phi.rem_euclid(std::f64::consts::TAU);
    if r >= std::f64::consts::TAU {
        0.0
    } else {
        r
    }
}

// Evaluations of the exciter angle's sine (and cosine) on this thread, counted in tests.
#[cfg(test)]
thread_local! {
    static EXCITER_TRIG: Cell<u64> = const { Cell::new(0) };
}

#[inline(always)]
fn count_exciter_trig() {
    #[cfg(test)]
    EXCITER_TRIG.with(|n| n.set(n.get() + 1));
}

/// The hybrid plate–soil system. Cheap to clone; holds the phase as its only mutable state
/// (besides a cache of the exciter angle's `sin_cos`, a hint that never changes a value).
/// That cache makes it `Send` but not `Sync`: give each thread its own clone, as the map does
/// with each cell's model.
#[derive(Debug, Clone)]
pub struct PlateModel {
    params: ModelParams,
    /// `1 / (m_b + m_e)`, 1/kg.
    inv_lower_mass_per_kg: f64,
    /// `1 / (m_f (+ m_a))`, 1/kg.
    inv_frame_inertia_per_kg: f64,
    /// `k_e / c_e`, 1/s (surface relaxation rate in flight).
    relax_rate_per_s: f64,
    /// `1 / c_e`, m/(N s).
    inv_c_e: f64,
    lower_weight_n: f64,
    frame_weight_n: f64,
    k_r: f64,
    c_r: f64,
    k_e: f64,
    c_e: f64,
    /// `k_p`; infinite for elastic soil.
    k_p: f64,
    plastic: bool,
    omega_rad_s: f64,
    phase0_rad: f64,
    exciter_amp_n: f64,
    phase: Phase,
    scale: State,
    /// A force rate this small, N/s, is taken as zero by the peak and valley events.
    rate_deadband_n_s: f64,
    /// `[t, sin, cos]` of the exciter angle at the last step end ([`SpeedHooks::forcing`]),
    /// where the next step's stages start from (`sin_cos` of the same angle: the same values).
    last_sin_cos: Cell<[f64; 3]>,
}

impl PlateModel {
    /// The model for validated parameters (see [`ModelParams::validate`]), in phase U.
    pub fn new(params: &ModelParams) -> Self {
        let m = &params.machine;
        let kp = params.soil.plastic_stiffness_n_per_m;
        let total = params.total_weight_n();
        Self {
            params: *params,
            inv_lower_mass_per_kg: 1.0 / m.lower_mass_kg(),
            inv_frame_inertia_per_kg: 1.0 / params.frame_inertia_kg(),
            relax_rate_per_s: params.soil.stiffness_n_per_m / params.soil.damping_ns_per_m,
            inv_c_e: 1.0 / params.soil.damping_ns_per_m,
            lower_weight_n: m.lower_mass_kg() * GRAVITY_M_S2,
            frame_weight_n: params.frame_weight_n(),
            k_r: m.buffer_stiffness_n_per_m,
            c_r: m.buffer_damping_ns_per_m,
            k_e: params.soil.stiffness_n_per_m,
            c_e: params.soil.damping_ns_per_m,
            k_p: kp.unwrap_or(f64::INFINITY),
            plastic: kp.is_some(),
            omega_rad_s: params.exciter.omega_rad_s(),
            phase0_rad: reduce_angle_rad(params.exciter.phase_rad),
            exciter_amp_n: params.exciter_amplitude_n(),
            phase: Phase::Unloading,
            scale: [1e-3, 1e-1, 1e-3, 1e-1, 1e-4, 1e-3, total, 1e2],
            rate_deadband_n_s: RATE_DEADBAND
                * (total + params.exciter_amplitude_n())
                * params.exciter.omega_rad_s(),
            last_sin_cos: Cell::new([f64::NAN; 3]),
        }
    }

    /// The parameters.
    pub fn params(&self) -> &ModelParams {
        &self.params
    }

    /// The current soil phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Sets the soil phase (with a state consistent with it).
    pub fn set_phase(&mut self, phase: Phase) {
        self.phase = phase;
    }

    /// Exciter force `F_ex = m_e e θ² sin(θt + φ0)`, N (upward).
    #[inline]
    pub fn exciter_force_n(&self, t: f64) -> f64 {
        count_exciter_trig();
        self.exciter_amp_n * (self.omega_rad_s * t + self.phase0_rad).sin()
    }

    /// The exciter's power on the plate, W, for an exciter force `f_ex_n` already computed
    /// (`-F_ex z1'`, z downward): observers that take the force from a cheaper form than
    /// [`exciter_force_n`](Self::exciter_force_n) do not name the state's indices.
    #[inline]
    pub(crate) fn exciter_power_with_force_w(&self, f_ex_n: f64, y: &State) -> f64 {
        -f_ex_n * y[idx::V1]
    }

    /// Static equilibrium in contact, at rest (MODEL.md's default initial state), and the
    /// phase it starts in: L if the soil force grows from t = 0, else U.
    ///
    /// The decision is taken on the force's actual motion, not on the sign of a rounded sine
    /// (issue 12: `phi0 = 360` degrees gave `sin = -2.4e-16`, a start in L while the force fell,
    /// and the soil in tension). In U at rest, with `z1'' = -F_ex / m` and `F_r' = c_r z1''`:
    ///
    /// - `F_b'  = c_e z1'' = -c_e F_ex / m`,
    /// - `F_b'' = k_e z1'' + c_e z1''' = -k_e F_ex / m - c_e (F_ex' - (c_r + c_e) F_ex / m) / m`,
    ///
    /// and the start is L when `F_b(δ) - F_b(0) = F_b' δ + F_b'' δ² / 2 > 0` for `δ = 1e-9 T`. A
    /// rate at rounding level (`|φ0| < ~1e-9` rad) is dominated by the curvature term, whose sign
    /// is the exact one; either way the chosen phase's own exit event lies ahead, not behind.
    pub fn equilibrium(&self) -> (State, Phase) {
        let f_b = self.params.total_weight_n();
        let z_e = f_b / self.k_e;
        let z_p = if self.plastic { f_b / self.k_p } else { 0.0 };
        let z1 = z_e + z_p;
        let z2 = z1 + self.frame_weight_n / self.k_r;
        let y = [z1, 0.0, z2, 0.0, z_e, z_p, f_b, 0.0];
        let phase = if self.plastic && self.force_grows_from_rest_at_zero() {
            Phase::Loading
        } else {
            Phase::Unloading
        };
        (y, phase)
    }

    /// True when the soil force of the equilibrium state grows from t = 0 (see
    /// [`equilibrium`](Self::equilibrium)).
    fn force_grows_from_rest_at_zero(&self) -> bool {
        let m = 1.0 / self.inv_lower_mass_per_kg;
        let (s, c) = self.phase0_rad.sin_cos();
        let f_ex = self.exciter_amp_n * s;
        let f_ex_rate = self.exciter_amp_n * self.omega_rad_s * c;
        let rate = -self.c_e * f_ex / m;
        let curvature =
            -self.k_e * f_ex / m - self.c_e * (f_ex_rate - (self.c_r + self.c_e) * f_ex / m) / m;
        let delta = 1e-9 * std::f64::consts::TAU / self.omega_rad_s;
        rate * delta + 0.5 * curvature * delta * delta > 0.0
    }

    /// Soil force `F_b`, N, in the current phase.
    #[inline]
    pub fn soil_force_n(&self, y: &State) -> f64 {
        Self::soil_force_in(self.phase, self.k_e, self.c_e, y)
    }

    /// Soil force `F_b`, N, of raw state `y` as if in `phase`.
    #[inline]
    pub(crate) fn soil_force_in_phase(&self, phase: Phase, y: &State) -> f64 {
        Self::soil_force_in(phase, self.k_e, self.c_e, y)
    }

    #[inline]
    fn soil_force_in(phase: Phase, k_e: f64, c_e: f64, y: &State) -> f64 {
        match phase {
            Phase::Loading => y[idx::FL],
            Phase::Unloading => k_e * y[idx::ZE] + c_e * y[idx::V1],
            Phase::Flight => 0.0,
        }
    }

    #[inline]
    fn buffer_force_n(&self, y: &State) -> f64 {
        self.c_r * (y[idx::V1] - y[idx::V2]) + self.k_r * (y[idx::Z1] - y[idx::Z2])
    }

    #[inline]
    fn plate_accel(&self, f_r: f64, f_ex: f64, f_b: f64) -> f64 {
        (self.lower_weight_n - f_r - f_ex - f_b) * self.inv_lower_mass_per_kg
    }

    #[inline]
    fn frame_accel(&self, f_r: f64) -> f64 {
        (self.frame_weight_n + f_r) * self.inv_frame_inertia_per_kg
    }

    /// Gap `z0 - z1 = z_e - (z1 - z_p)`, m.
    #[inline]
    pub(crate) fn gap_m(y: &State) -> f64 {
        y[idx::ZE] - (y[idx::Z1] - y[idx::ZP])
    }

    /// All derived quantities at `(t, y)` in the current phase.
    pub fn observe(&self, t: f64, y: &State) -> PlateState {
        self.observe_in(self.phase, t, y)
    }

    /// All derived quantities at `(t, y)` as if in `phase` (for points inside a step that
    /// ended in an event, whose phase the model has already left).
    pub(crate) fn observe_in(&self, phase: Phase, t: f64, y: &State) -> PlateState {
        let f_ex = self.exciter_force_n(t);
        let f_r = self.buffer_force_n(y);
        let f_b = Self::soil_force_in(phase, self.k_e, self.c_e, y);
        let angle = (self.omega_rad_s * t + self.phase0_rad).rem_euclid(std::f64::consts::TAU);
        PlateState {
            t_s: t,
            z1_m: y[idx::Z1],
            z2_m: y[idx::Z2],
            v1_m_s: y[idx::V1],
            v2_m_s: y[idx::V2],
            a1_m_s2: self.plate_accel(f_r, f_ex, f_b),
            a2_m_s2: self.frame_accel(f_r),
            gap_m: if phase == Phase::Flight {
                Self::gap_m(y)
            } else {
                0.0
            },
            z_e_m: y[idx::ZE],
            z_p_m: y[idx::ZP],
            soil_force_n: f_b,
            exciter_force_n: f_ex,
            buffer_force_n: f_r,
            exciter_angle_rad: angle,
            soil_work_j: y[idx::WSOIL],
            phase,
        }
    }
}

impl System<STATE_LEN> for PlateModel {
    #[inline]
    fn rhs(&self, t: f64, y: &State, d: &mut State) {
        self.rhs_forced(t, [self.exciter_force_n(t), 0.0], y, d)
    }

    fn num_events(&self) -> usize {
        4
    }

    fn active_events(&self) -> u32 {
        match self.phase {
            Phase::Loading => 1 << 0,
            Phase::Unloading if self.plastic => (1 << 1) | (1 << 2),
            Phase::Unloading => 1 << 2,
            Phase::Flight => 1 << 3,
        }
    }

    #[inline]
    fn events(&self, t: f64, y: &State, g: &mut [f64]) {
        g[..4].fill(0.0);
        match self.phase {
            Phase::Loading => {
                // c_e z_p' = c_e F_b' / k_p, less the dead band.
                g[0] = self.c_e * y[idx::V1] + self.k_e * y[idx::ZE] - y[idx::FL]
                    + self.rate_deadband_n_s * self.c_e / self.k_p;
            }
            Phase::Unloading => {
                let f_b = self.k_e * y[idx::ZE] + self.c_e * y[idx::V1];
                if self.plastic {
                    let a1 = self.plate_accel(self.buffer_force_n(y), self.exciter_force_n(t), f_b);
                    g[1] = self.rate_deadband_n_s - (self.k_e * y[idx::V1] + self.c_e * a1);
                }
                g[2] = f_b;
            }
            Phase::Flight => g[3] = Self::gap_m(y),
        }
    }

    fn on_event(&mut self, event: usize, _t: f64, y: &mut State) -> EventAction {
        match EventKind::from_index(event) {
            // F_b = F_L = c_e z1' + k_e z_e at the peak: continuous into U.
            EventKind::ForcePeak => self.phase = Phase::Unloading,
            // Re-arm the plastic spring at the present force; same expression as the peak
            // function's, so that function starts at exactly zero.
            EventKind::ForceValley => {
                y[idx::FL] = self.c_e * y[idx::V1] + self.k_e * y[idx::ZE];
                self.phase = Phase::Loading;
            }
            // The surface leaves with the plate: the gap starts at exactly zero.
            EventKind::LiftOff => {
                y[idx::ZE] = y[idx::Z1] - y[idx::ZP];
                self.phase = Phase::Flight;
            }
            // Contact again: close the (1e-12 s) gap; F_b = 0 continuous through the series
            // spring, or the Kelvin–Voigt impact jump for elastic soil.
            EventKind::Touchdown => {
                y[idx::ZE] = y[idx::Z1] - y[idx::ZP];
                if self.plastic {
                    y[idx::FL] = 0.0;
                    self.phase = Phase::Loading;
                } else {
                    self.phase = Phase::Unloading;
                }
            }
        }
        EventAction::Continue
    }

    fn scale(&self) -> State {
        self.scale
    }
}

impl SpeedHooks<STATE_LEN> for PlateModel {
    /// The exciter force `F_ex(t)`, N: the model's only dependence on time (its quadrature is
    /// not needed). The solver asks for it at the end of each trial step, where the next step
    /// starts, so the angle's `sin_cos` is kept for [`forcings_after`](Self::forcings_after):
    /// one `sin_cos` a step instead of a `sin_cos` and a `sin`. Its sine is `sin`'s (the
    /// compiler already joins a `sin` and a `cos` of one angle into this call), so the force is
    /// [`exciter_force_n`](PlateModel::exciter_force_n)'s to the bit.
    #[inline]
    fn forcing(&self, t: f64) -> Forcing {
        count_exciter_trig();
        let (s, c) = (self.omega_rad_s * t + self.phase0_rad).sin_cos();
        self.last_sin_cos.set([t, s, c]);
        [self.exciter_amp_n * s, 0.0]
    }

    /// `F_ex` at `t + dt` by angle addition from one `sin_cos` at `t` and the small angles
    /// `θ dt` (their series): within a few ulp of the amplitude of `sin(θ0 + θ dt)` from the
    /// start angle `θ0` (the direct `sin` of `θ (t + dt) + φ0` differs from it by the rounding of
    /// its argument, which grows with `t`). An instant whose `θ dt` exceeds
    /// `SMALL_ANGLE_MAX_RAD` takes the direct `sin`.
    #[inline]
    fn forcings_after<const K: usize>(&self, t: f64, offsets_s: &[f64; K], out: &mut [Forcing; K])
    where
        Self: Sized,
    {
        let (s0, c0) = match self.last_sin_cos.get() {
            [t_last, s, c] if t_last == t => (s, c),
            _ => {
                count_exciter_trig();
                (self.omega_rad_s * t + self.phase0_rad).sin_cos()
            }
        };
        for (o, &dt) in out.iter_mut().zip(offsets_s) {
            let x = self.omega_rad_s * dt;
            o[0] = if x.abs() <= SMALL_ANGLE_MAX_RAD {
                let (s, c) = sin_cos_small(x);
                self.exciter_amp_n * (s0 * c + c0 * s)
            } else {
                self.exciter_force_n(t + dt)
            };
            o[1] = 0.0;
        }
    }

    #[inline]
    fn rhs_forced(&self, _t: f64, [f_ex, _]: Forcing, y: &State, d: &mut State) {
        let f_r = self.buffer_force_n(y);
        let v1 = y[idx::V1];
        let (f_b, dze, dzp, dfl) = match self.phase {
            Phase::Loading => {
                let f_b = y[idx::FL];
                let dze = (f_b - self.k_e * y[idx::ZE]) * self.inv_c_e;
                let dzp = v1 - dze;
                (f_b, dze, dzp, self.k_p * dzp)
            }
            Phase::Unloading => (self.k_e * y[idx::ZE] + self.c_e * v1, v1, 0.0, 0.0),
            Phase::Flight => (0.0, -self.relax_rate_per_s * y[idx::ZE], 0.0, 0.0),
        };
        d[idx::Z1] = v1;
        d[idx::V1] = self.plate_accel(f_r, f_ex, f_b);
        d[idx::Z2] = y[idx::V2];
        d[idx::V2] = self.frame_accel(f_r);
        d[idx::ZE] = dze;
        d[idx::ZP] = dzp;
        d[idx::FL] = dfl;
        d[idx::WSOIL] = f_b * v1;
    }

    /// The valley's `F_b'` needs `z1''`, which `dydt[V1]` already holds (computed by the same
    /// expression as in [`events`](Self::events), so bit for bit the same): no second sine.
    #[inline]
    fn events_with_rate(&self, t: f64, y: &State, dydt: &State, g: &mut [f64]) {
        if self.phase == Phase::Unloading && self.plastic {
            g[..4].fill(0.0);
            g[1] = self.rate_deadband_n_s - (self.k_e * y[idx::V1] + self.c_e * dydt[idx::V1]);
            g[2] = self.k_e * y[idx::ZE] + self.c_e * y[idx::V1];
        } else {
            self.events(t, y, g);
        }
    }

    /// Every event function is affine in the state (coefficients as in
    /// [`events`](Self::events)); only the valley's `-F_b'` has a time part, `(c_e/m) F_ex(t)`,
    /// whose chord deviation over `h` is at most `(c_e/m) m_e e θ² · θ² h² / 8`.
    fn event_chord_slack(&self, i: usize, dev: &State, h_s: f64) -> Option<f64> {
        let (k_e, c_e) = (self.k_e, self.c_e);
        let slack = match EventKind::from_index(i) {
            // c_e z1' + k_e z_e - F_L
            EventKind::ForcePeak => c_e * dev[idx::V1] + k_e * dev[idx::ZE] + dev[idx::FL],
            // -(k_e z1' + c_e z1'') with m z1'' = W - c_r (z1' - z2') - k_r (z1 - z2) - F_ex
            // - k_e z_e - c_e z1'
            EventKind::ForceValley => {
                let q = c_e * self.inv_lower_mass_per_kg;
                let w = self.omega_rad_s;
                (k_e - q * (self.c_r + c_e)).abs() * dev[idx::V1]
                    + q * self.c_r * dev[idx::V2]
                    + q * self.k_r * (dev[idx::Z1] + dev[idx::Z2])
                    + q * k_e * dev[idx::ZE]
                    + q * self.exciter_amp_n * w * w * h_s * h_s / 8.0
            }
            // k_e z_e + c_e z1'
            EventKind::LiftOff => k_e * dev[idx::ZE] + c_e * dev[idx::V1],
            // z_e - z1 + z_p
            EventKind::Touchdown => dev[idx::ZE] + dev[idx::Z1] + dev[idx::ZP],
        };
        Some(slack)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ode::tableau::{C2, C3, C4, C5};
    use crate::Scenario;

    /// The interior stages' exciter force by angle addition is the direct sine's, to within what
    /// the direct sine itself can resolve: a few ulp of the amplitude plus the rounding of its
    /// argument `θ (t + dt) + φ0`, which grows with `t`. Both paths: steps of 1/50 of a period
    /// (the series) and of a third (0.25 rad exceeded: the direct sine, exactly).
    #[test]
    fn the_stage_forcing_by_angle_addition_is_the_direct_sine_to_its_resolution() {
        let p = Scenario::bundled_with_overrides("frame1", &["phi0=37".into()])
            .unwrap()
            .params;
        let m = PlateModel::new(&p);
        let (w, amp) = (p.exciter.omega_rad_s(), p.exciter_amplitude_n());
        let period = p.exciter.period_s();
        for t in [0.0, 0.013, 1.7, 12.3, 40.0] {
            for (h, series) in [(period / 50.0, true), (period / 3.0, false)] {
                let offsets = [C2 * h, C3 * h, C4 * h, C5 * h];
                let mut u = [[0.0; 2]; 4];
                m.forcings_after(t, &offsets, &mut u);
                for (dt, [ui, _]) in offsets.iter().zip(u) {
                    let [direct, _] = m.forcing(t + dt);
                    let argument = w * (t + dt) + m.phase0_rad;
                    let resolution = amp * f64::EPSILON * (8.0 + 2.0 * argument.abs());
                    assert!(
                        (ui - direct).abs() <= resolution,
                        "t {t} s, dt {dt:e} s: {ui} N against {direct} N"
                    );
                    if !series && w * dt > SMALL_ANGLE_MAX_RAD {
                        assert_eq!(ui, direct, "t {t} s, dt {dt:e} s");
                    }
                }
            }
        }
    }

    /// The step end's forcing keeps its angle for the next step's stages: one `sin_cos` a step
    /// (the stages of a step that starts where the last one ended take no sine of their own),
    /// and the values are those without the kept angle, to the bit: the step end's force is
    /// `exciter_force_n`'s, and the stages after it are those of a model that kept nothing.
    #[test]
    fn one_sine_a_step_and_the_forcing_unchanged_to_the_bit() {
        let p = Scenario::bundled("frame1").unwrap().params;
        let mut sim = crate::simulate::Simulation::new(&p, crate::ode::Tolerances::default())
            .expect("the run starts");
        let before = (EXCITER_TRIG.with(Cell::get), sim.counts().steps);
        sim.run_periods(20, &mut ()).unwrap();
        let calls = EXCITER_TRIG.with(Cell::get) - before.0;
        let steps = sim.counts().steps - before.1;
        assert!(
            steps > 500 && (calls as f64) < 1.5 * steps as f64,
            "{calls} sines for {steps} steps"
        );

        let m = PlateModel::new(&p);
        let h = p.exciter.period_s() / 40.0;
        let offsets = [C2 * h, C3 * h, C4 * h, C5 * h];
        for k in 0..2000 {
            let t = 0.37 * f64::from(k) * h;
            let cold = m.clone();
            cold.last_sin_cos.set([f64::NAN; 3]);
            let (mut kept, mut fresh) = ([[0.0; 2]; 4], [[0.0; 2]; 4]);
            let [f, _] = m.forcing(t);
            assert_eq!(f.to_bits(), m.exciter_force_n(t).to_bits(), "t {t} s");
            m.forcings_after(t, &offsets, &mut kept);
            cold.forcings_after(t, &offsets, &mut fresh);
            assert_eq!(kept, fresh, "t {t} s");
            // A kept angle of another instant is not taken.
            m.forcings_after(t + h, &offsets, &mut kept);
            cold.forcings_after(t + h, &offsets, &mut fresh);
            assert_eq!(kept, fresh, "t {t} s + h");
        }
    }

    #[test]
    fn reduce_and_expand_are_inverse_on_the_free_coordinates() {
        let y = [0.011, 0.2, 0.013, -0.1, 0.004, 0.007, 12_000.0, 55.0];
        for phase in [Phase::Loading, Phase::Unloading, Phase::Flight] {
            let u = reduce(&y);
            let back = expand(&u, phase, y[idx::ZP], y[idx::WSOIL]);
            for &i in free_coords(phase) {
                assert!((reduce(&back)[i] - u[i]).abs() < 1e-15, "{phase:?} {i}");
            }
        }
    }
}
