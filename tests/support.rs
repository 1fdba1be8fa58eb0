//! Shared helpers of the integration tests: parameter builders, tight tolerances, a tiny complex
//! type for closed-form frequency responses, an energy-bookkeeping wrapper around the model, and
//! the text format of the golden files.
//!
//! Nothing here is tuned to the core's output: closed forms are derived from MODEL.md's
//! equations alone.

use compactor_core::model::{idx, PlateModel, State, STATE_LEN};
use compactor_core::ode::{EventAction, SpeedHooks, System, Tolerances};
use compactor_core::{Exciter, Load, LoadMode, Machine, ModelParams, Soil, GRAVITY_M_S2};

/// `g`, m/s² (MODEL.md).
pub const G: f64 = GRAVITY_M_S2;

/// Frame-1 soil from the cone model (`G = 2e7 Pa`, `ν = 0.3`, `ρ = 1900 kg/m³`, `A = 0.4 m²`),
/// recomputed here from the closed form so that a test owns its numbers: `(k_e, c_e)`.
pub fn frame1_soil_springs() -> (f64, f64) {
    let (g, nu, rho, a) = (2.0e7_f64, 0.30_f64, 1900.0_f64, 0.40_f64);
    let r0 = (a / std::f64::consts::PI).sqrt();
    let cs = (g / rho).sqrt();
    let cp = cs * (2.0 * (1.0 - nu) / (1.0 - 2.0 * nu)).sqrt();
    (4.0 * g * r0 / (1.0 - nu), rho * cp * a)
}

/// The WBB 530 on a directly given soil.
pub fn wbb_params(
    k_e: f64,
    c_e: f64,
    k_p: Option<f64>,
    m_a: f64,
    mode: LoadMode,
    freq_hz: f64,
) -> ModelParams {
    ModelParams {
        machine: Machine::WBB_530,
        soil: Soil {
            stiffness_n_per_m: k_e,
            damping_ns_per_m: c_e,
            plastic_stiffness_n_per_m: k_p,
        },
        load: Load {
            added_mass_kg: m_a,
            mode,
        },
        exciter: Exciter {
            freq_hz,
            phase_rad: 0.0,
        },
    }
}

/// Default tolerances with `rtol = atol = tol`.
pub fn tol(tol: f64) -> Tolerances {
    Tolerances {
        rtol: tol,
        atol: tol,
        ..Default::default()
    }
}

/// `|a - b| / |b|`.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// A minimal complex number, for closed-form frequency responses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct C {
    pub re: f64,
    pub im: f64,
}

impl C {
    pub const fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }
    pub fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
    pub fn arg(self) -> f64 {
        self.im.atan2(self.re)
    }
}

impl std::ops::Add for C {
    type Output = C;
    fn add(self, o: C) -> C {
        C::new(self.re + o.re, self.im + o.im)
    }
}
impl std::ops::Sub for C {
    type Output = C;
    fn sub(self, o: C) -> C {
        C::new(self.re - o.re, self.im - o.im)
    }
}
impl std::ops::Mul for C {
    type Output = C;
    fn mul(self, o: C) -> C {
        C::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
}
impl std::ops::Div for C {
    type Output = C;
    fn div(self, o: C) -> C {
        let d = o.re * o.re + o.im * o.im;
        C::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
}
impl std::ops::Neg for C {
    type Output = C;
    fn neg(self) -> C {
        C::new(-self.re, -self.im)
    }
}

/// Steady-state complex amplitudes `(Z1, Z2)` of plate and frame in continuous contact on purely
/// elastic soil (phase U throughout, so the system is linear), about the static equilibrium.
///
/// Deviations `x1 = z1 - z1s`, `x2 = z2 - z2s` from the static state obey (MODEL.md, eqs. of the
/// frame and the plate with `F_b = k_e z1 + c_e z1'` in U, `z_p = 0`):
///
/// ```text
/// m x1'' = -c_r (x1' - x2') - k_r (x1 - x2) - F_ex - k_e x1 - c_e x1'
/// M x2'' =  c_r (x1' - x2') + k_r (x1 - x2)
/// F_ex = A sin(θ t + φ0) = Im(A e^{iφ0} e^{iθt})
/// ```
///
/// With `x = Im(X e^{iθt})`, `X = [X1, X2]` solves
///
/// ```text
/// [k_r + k_e - m θ² + iθ(c_r + c_e)]  X1 - (k_r + iθ c_r) X2 = -A e^{iφ0}
/// -(k_r + iθ c_r) X1 + [k_r - M θ² + iθ c_r] X2 = 0
/// ```
///
/// so `x(t) = Re(X) sin θt + Im(X) cos θt`.
pub fn contact_response(p: &ModelParams) -> (C, C) {
    let m = p.machine.lower_mass_kg();
    let big_m = p.frame_inertia_kg();
    let th = p.exciter.omega_rad_s();
    let (kr, cr) = (
        p.machine.buffer_stiffness_n_per_m,
        p.machine.buffer_damping_ns_per_m,
    );
    let (ke, ce) = (p.soil.stiffness_n_per_m, p.soil.damping_ns_per_m);
    let a11 = C::new(kr + ke - m * th * th, th * (cr + ce));
    let a12 = -C::new(kr, th * cr);
    let a22 = C::new(kr - big_m * th * th, th * cr);
    let (s, c) = p.exciter.phase_rad.sin_cos();
    let f = -C::new(p.exciter_amplitude_n() * c, p.exciter_amplitude_n() * s);
    // Cramer's rule on the symmetric 2x2 system [[a11, a12], [a12, a22]] X = [f, 0].
    let det = a11 * a22 - a12 * a12;
    (f * a22 / det, -(f * a12) / det)
}

/// MODEL.md's static equilibrium `(z1, z2)` for purely elastic soil.
pub fn static_positions(p: &ModelParams) -> (f64, f64) {
    let w = p.total_weight_n();
    let z1 =
        w / p.soil.stiffness_n_per_m + p.soil.plastic_stiffness_n_per_m.map_or(0.0, |kp| w / kp);
    (
        z1,
        z1 + p.frame_weight_n() / p.machine.buffer_stiffness_n_per_m,
    )
}

/// Number of extra quadrature states of [`EnergyModel`].
pub const ENERGY_EXTRA: usize = 4;
/// State length of [`EnergyModel`].
pub const ENERGY_LEN: usize = STATE_LEN + ENERGY_EXTRA;

/// Indices of the energy quadratures in [`EnergyModel`]'s state.
pub mod eidx {
    use super::STATE_LEN;
    /// Exciter work `W_ex = ∫ -F_ex z1' dt`, J.
    pub const W_EX: usize = STATE_LEN;
    /// Buffer dissipation `D_r = ∫ c_r (z1' - z2')² dt`, J.
    pub const D_R: usize = STATE_LEN + 1;
    /// Soil dashpot dissipation `D_e = ∫ c_e z_e'² dt`, J.
    pub const D_E: usize = STATE_LEN + 2;
    /// Plastic work `W_p = ∫ F_b z_p' dt`, J.
    pub const W_P: usize = STATE_LEN + 3;
}

/// The plate model with four extra quadrature states (exciter work and the three dissipations
/// of docs/model.md §6), integrated by the same [`Dopri5`](compactor_core::ode::Dopri5).
/// Events and resets are forwarded to the model unchanged.
#[derive(Debug, Clone)]
pub struct EnergyModel {
    pub model: PlateModel,
}

fn head(y: &[f64; ENERGY_LEN]) -> State {
    let mut s = [0.0; STATE_LEN];
    s.copy_from_slice(&y[..STATE_LEN]);
    s
}

impl EnergyModel {
    /// Mechanical energy `K + V_g + V_r + V_e` of the state, J (docs/model.md §6).
    pub fn mechanical_energy(&self, y: &[f64; ENERGY_LEN]) -> f64 {
        let p = self.model.params();
        let m1 = p.machine.lower_mass_kg();
        let m2 = p.frame_inertia_kg();
        let (z1, v1, z2, v2, ze) = (y[idx::Z1], y[idx::V1], y[idx::Z2], y[idx::V2], y[idx::ZE]);
        let k = 0.5 * m1 * v1 * v1 + 0.5 * m2 * v2 * v2;
        let vg = -G * (m1 * z1 + (p.machine.frame_mass_kg + p.load.added_mass_kg) * z2);
        let vr = 0.5 * p.machine.buffer_stiffness_n_per_m * (z1 - z2) * (z1 - z2);
        let ve = 0.5 * p.soil.stiffness_n_per_m * ze * ze;
        k + vg + vr + ve
    }
}

impl System<ENERGY_LEN> for EnergyModel {
    fn rhs(&self, t: f64, y: &[f64; ENERGY_LEN], d: &mut [f64; ENERGY_LEN]) {
        let s = head(y);
        let mut ds = [0.0; STATE_LEN];
        self.model.rhs(t, &s, &mut ds);
        d[..STATE_LEN].copy_from_slice(&ds);
        let p = self.model.params();
        let f_b = self.model.soil_force_n(&s);
        let dv = s[idx::V1] - s[idx::V2];
        d[eidx::W_EX] = -self.model.exciter_force_n(t) * s[idx::V1];
        d[eidx::D_R] = p.machine.buffer_damping_ns_per_m * dv * dv;
        d[eidx::D_E] = p.soil.damping_ns_per_m * ds[idx::ZE] * ds[idx::ZE];
        d[eidx::W_P] = f_b * ds[idx::ZP];
    }

    fn num_events(&self) -> usize {
        self.model.num_events()
    }

    fn active_events(&self) -> u32 {
        self.model.active_events()
    }

    fn events(&self, t: f64, y: &[f64; ENERGY_LEN], g: &mut [f64]) {
        self.model.events(t, &head(y), g)
    }

    fn on_event(&mut self, event: usize, t: f64, y: &mut [f64; ENERGY_LEN]) -> EventAction {
        let mut s = head(y);
        let a = self.model.on_event(event, t, &mut s);
        y[..STATE_LEN].copy_from_slice(&s);
        a
    }

    fn scale(&self) -> [f64; ENERGY_LEN] {
        let mut sc = [1e2; ENERGY_LEN];
        sc[..STATE_LEN].copy_from_slice(&self.model.scale());
        sc
    }
}

impl SpeedHooks<ENERGY_LEN> for EnergyModel {}

/// Compares two numbers: `|a - b| <= rtol * max(|a|, |b|) + atol`.
pub fn close(a: f64, b: f64, rtol: f64, atol: f64) -> bool {
    (a - b).abs() <= rtol * a.abs().max(b.abs()) + atol
}

/// Absolute tolerance floor for a force compared at a relative tolerance: forces that are zero
/// by construction (lift-off, touchdown on plastic soil) are exact, but a located zero crossing
/// leaves `|F_b'| · Δt` with `Δt <= 1e-12 s`, below 1e-3 N for any force rate in these runs.
pub const FORCE_FLOOR_N: f64 = 1e-3;

/// Is `UPDATE_GOLDEN=1` set?
pub fn update_golden() -> bool {
    std::env::var("UPDATE_GOLDEN").is_ok_and(|v| v == "1")
}

/// The golden directory `tests/golden/`.
pub fn golden_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("golden")
}

/// `LoadMode` name as in scenario files.
pub fn mode_name(m: LoadMode) -> &'static str {
    match m {
        LoadMode::Mass => "mass",
        LoadMode::Force => "force",
    }
}
