//! [`RockingModel`]: the plate compactor that heaves and pitches, the soil acting at the plate's
//! front and rear edges (MODEL.md, "The rocking plate: heave and pitch"), as a hybrid [`System`].
//!
//! Plate and frame each heave and pitch; the buffers act at `x = ±a_r`, each with half of `k_r`
//! and `c_r`; the soil acts at the edges `x = ±L/2`, each edge the vertical model's soil element
//! with half of `k_e`, `c_e`, `k_p`, its own phase (L/U/F), plastic deformation and four events.
//! The exciter sits `x_e` ahead of and `h_e` above the plate's mass centre; its horizontal force
//! acts only through its moment.
//!
//! **State.** Heave and pitch are carried as the motions of two points of each body: the state
//! is two halves, front and rear ([`idx`]), each laid out as the vertical model's state vector
//! ([`crate::model::idx`]) at its side: the plate at its edge `z1 ± (L/2) φ1`, the frame at its
//! buffer point `z2 ± a_r φ2`, that edge's `z_e`, `z_p`, `F_L` and soil work. So when nothing
//! excites pitch (`x_e = h_e = 0` and a symmetric start) the two halves are the vertical model's
//! state twice, bit for bit the same, with `F_L` and the soil work halved: the pitch is exactly
//! zero, the heave sees the same forces to the last bit, and the integrator's error norm (a
//! mean over components) is the vertical model's up to the rounding of its sum, so it takes the
//! vertical model's steps.
//!
//! **Events.** Slot `4 e + k` is edge `e`'s ([`Edge`]) event of kind `k` ([`EventKind`]), eight
//! in all. The integrator locates one event at a time; an edge whose own event of the same kind
//! has its function at or below zero at that instant crossed with it, and the reset switches it
//! too (see
//! `RockingModel::switched`): otherwise its event, unarmed at a non-positive value, would be
//! lost. While the rear half is the front half's numbers, the rear's functions are reported as
//! the front's, kept positive, so that the front's event is located where the vertical model
//! locates it and the rear switches with it (docs/model.md §10).
//!
//! The geometry ([`RockingGeometry`]) is not in the source paper: its defaults are MODEL.md's,
//! ours, and every output that uses them must say so ([`RockingGeometry::ASSUMED`]).

mod figures;

pub use figures::DOUBLE_IMPACT_MIN_LAG;
mod geometry;
mod run;
mod state;
mod system;

pub use geometry::{RockingGeometry, RotationSense};
pub use run::{EdgeEvent, Reduced, RockingRun, Tracked, ROCKING_SECTION_LEN};
pub use state::{EdgeState, RockingState};

use std::cell::Cell;

use serde::Serialize;

use crate::model::{reduce_angle_rad, EventKind, Phase, RATE_DEADBAND};
use crate::names::stable_names;
use crate::ode::Forcing;
#[cfg(doc)]
use crate::ode::System;
use crate::params::{ModelParams, GRAVITY_M_S2};

/// Indices into the state vector: a side's base plus an offset (the vertical model's layout).
pub mod idx {
    /// Components per side.
    pub(crate) const SIDE_LEN: usize = 8;
    /// Base of the front half (`x > 0`).
    pub const FRONT: usize = 0;
    /// Base of the rear half (`x < 0`).
    pub const REAR: usize = SIDE_LEN;
    /// Plate at the edge, `z1 ± (L/2) φ1`, m.
    pub const Z1: usize = 0;
    /// Its velocity, m/s.
    pub const V1: usize = 1;
    /// Frame at the buffer point, `z2 ± a_r φ2`, m.
    pub const Z2: usize = 2;
    /// Its velocity, m/s.
    pub const V2: usize = 3;
    /// The edge's elastic soil displacement `z_e`, m.
    pub const ZE: usize = 4;
    /// The edge's plastic soil displacement `z_p`, m.
    pub const ZP: usize = 5;
    /// The edge's soil force while loading `F_L`, N (phase L only).
    pub(crate) const FL: usize = 6;
    /// Work done on the soil at the edge, `∫ F_b± z1±' dt`, J.
    pub const WSOIL: usize = 7;
}

/// Size of the state vector.
pub const STATE_LEN: usize = 2 * idx::SIDE_LEN;

/// The state vector.
pub type State = [f64; STATE_LEN];

/// The valley functions' slack of both edges for one pair of phases: per edge the absolute
/// coefficients of the state, and the bound of the time part's second derivative over 8.
type ValleySlack = ([State; 2], [f64; 2]);

/// Event slots per edge.
pub(crate) const EVENTS_PER_EDGE: usize = 4;

/// A contact edge of the plate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum Edge {
    /// `x = +L/2`, ahead (the travel direction).
    Front,
    /// `x = -L/2`.
    Rear,
}

stable_names!(Edge, "edge", {
    Front => "front",
    Rear => "rear",
});

impl Edge {
    /// Both, in slot order.
    pub const BOTH: [Edge; 2] = [Edge::Front, Edge::Rear];

    /// 0 for the front, 1 for the rear.
    pub fn index(self) -> usize {
        match self {
            Edge::Front => 0,
            Edge::Rear => 1,
        }
    }

    /// Base of the edge's half of the state vector.
    pub fn base(self) -> usize {
        self.index() * idx::SIDE_LEN
    }

    /// `+1` at the front, `-1` at the rear: the edge is at `x = sign L/2`.
    pub fn sign(self) -> f64 {
        match self {
            Edge::Front => 1.0,
            Edge::Rear => -1.0,
        }
    }

    /// The other edge.
    pub fn other(self) -> Edge {
        match self {
            Edge::Front => Edge::Rear,
            Edge::Rear => Edge::Front,
        }
    }

    /// The event slot of this edge's event `kind`.
    pub(crate) fn slot(self, kind: EventKind) -> usize {
        self.index() * EVENTS_PER_EDGE + kind as usize
    }

    /// The edge and event kind of slot `i` (`< 8`).
    pub(crate) fn of_slot(i: usize) -> (Edge, EventKind) {
        let edge = if i < EVENTS_PER_EDGE {
            Edge::Front
        } else {
            Edge::Rear
        };
        (edge, EventKind::from_index(i % EVENTS_PER_EDGE))
    }
}

/// The hybrid rocking plate–soil system. Cheap to clone; its phases (one per edge) are its only
/// mutable state, besides the record of the last reset and a cache of the exciter angle's
/// `sin_cos` that makes it `Send` but not `Sync` (give each thread its own clone).
#[derive(Debug, Clone)]
pub struct RockingModel {
    params: ModelParams,
    geometry: RockingGeometry,
    inv_lower_mass_per_kg: f64,
    inv_frame_inertia_per_kg: f64,
    lower_weight_n: f64,
    frame_weight_n: f64,
    /// Per buffer point: `k_r / 2`, `c_r / 2`.
    k_r: f64,
    c_r: f64,
    /// Per edge: `k_e / 2`, `c_e / 2`, `k_p / 2` (infinite for elastic soil), `1 / (c_e / 2)`.
    k_e: f64,
    c_e: f64,
    k_p: f64,
    inv_c_e: f64,
    /// `k_e / c_e`, 1/s: the surface's relaxation rate in flight.
    relax_rate_per_s: f64,
    plastic: bool,
    omega_rad_s: f64,
    phase0_rad: f64,
    exciter_amp_n: f64,
    /// `s m_e e θ²`, N.
    horizontal_amp_n: f64,
    /// `s`: `+1` or `-1`.
    sense_sign: f64,
    half_length_m: f64,
    buffer_arm_m: f64,
    /// `a_r / L`: the buffer point's share of the difference of the edges.
    arm_ratio: f64,
    exciter_ahead_m: f64,
    exciter_above_m: f64,
    inv_plate_pitch: f64,
    inv_frame_pitch: f64,
    /// `1 / (2 a_r)`.
    inv_buffer_span: f64,
    phases: [Phase; 2],
    scale: State,
    /// Per edge, half the vertical model's dead band (see [`RATE_DEADBAND`]), N/s.
    rate_deadband_n_s: f64,
    /// The dead band in the peak function's units, `δ c_e / k_p` per edge, N.
    peak_bias_n: f64,
    /// Per edge: `|∂g/∂y_j|` of its valley function for the present phases (it is affine in
    /// the state), and the bound of its time part's second derivative over 8, N/s³.
    valley_slack: [State; 2],
    valley_time_curvature: [f64; 2],
    /// Both of them for every pair of phases.
    valley_table: [ValleySlack; 9],
    switched: [Option<EventKind>; 2],
    /// `[t, sin, cos]` of the exciter angle at the last `t` whose quadrature was computed: the
    /// end of a step, where the next step's stages start again (a hint, never a different
    /// value: `sin_cos` of the same angle).
    last_sin_cos: Cell<[f64; 3]>,
}

impl RockingModel {
    /// The model for validated parameters and geometry (see [`ModelParams::validate`],
    /// `RockingGeometry::validate`), both edges in phase U.
    pub fn new(params: &ModelParams, geometry: &RockingGeometry) -> Self {
        let m = &params.machine;
        let kp = params.soil.plastic_stiffness_n_per_m;
        let total = params.total_weight_n();
        let g = geometry;
        let a = params.exciter_amplitude_n();
        let w = params.exciter.omega_rad_s();
        // The vertical model's scales, the force and the work halved with the edge's share.
        let side_scale = [1e-3, 1e-1, 1e-3, 1e-1, 1e-4, 1e-3, 0.5 * total, 50.0];
        let mut scale = [0.0; STATE_LEN];
        scale[..idx::SIDE_LEN].copy_from_slice(&side_scale);
        scale[idx::SIDE_LEN..].copy_from_slice(&side_scale);
        let rate_deadband_n_s = 0.5 * RATE_DEADBAND * (total + a) * w;
        let (c_e, k_p) = (
            0.5 * params.soil.damping_ns_per_m,
            0.5 * kp.unwrap_or(f64::INFINITY),
        );
        let mut model = Self {
            params: *params,
            geometry: *geometry,
            inv_lower_mass_per_kg: 1.0 / m.lower_mass_kg(),
            inv_frame_inertia_per_kg: 1.0 / params.frame_inertia_kg(),
            lower_weight_n: m.lower_mass_kg() * GRAVITY_M_S2,
            frame_weight_n: params.frame_weight_n(),
            k_r: 0.5 * m.buffer_stiffness_n_per_m,
            c_r: 0.5 * m.buffer_damping_ns_per_m,
            k_e: 0.5 * params.soil.stiffness_n_per_m,
            c_e,
            k_p,
            inv_c_e: 2.0 / params.soil.damping_ns_per_m,
            relax_rate_per_s: params.soil.stiffness_n_per_m / params.soil.damping_ns_per_m,
            plastic: kp.is_some(),
            omega_rad_s: w,
            phase0_rad: reduce_angle_rad(params.exciter.phase_rad),
            exciter_amp_n: a,
            horizontal_amp_n: g.sense.sign() * a,
            sense_sign: g.sense.sign(),
            half_length_m: 0.5 * g.contact_length_m,
            buffer_arm_m: g.buffer_arm_m,
            arm_ratio: g.buffer_arm_m / g.contact_length_m,
            exciter_ahead_m: g.exciter_ahead_m,
            exciter_above_m: g.exciter_above_m,
            inv_plate_pitch: 1.0 / g.plate_pitch_inertia_kg_m2,
            inv_frame_pitch: 1.0 / g.frame_pitch_inertia_kg_m2,
            inv_buffer_span: 0.5 / g.buffer_arm_m,
            phases: [Phase::Unloading; 2],
            scale,
            rate_deadband_n_s,
            peak_bias_n: rate_deadband_n_s * c_e / k_p,
            valley_slack: [[0.0; STATE_LEN]; 2],
            valley_time_curvature: [0.0; 2],
            valley_table: [([[0.0; STATE_LEN]; 2], [0.0; 2]); 9],
            switched: [None; 2],
            last_sin_cos: Cell::new([f64::NAN; 3]),
        };
        model.valley_table = model.valley_slack_table();
        model.update_valley_slack();
        model
    }

    /// The parameters.
    pub fn params(&self) -> &ModelParams {
        &self.params
    }

    /// The geometry.
    pub fn geometry(&self) -> &RockingGeometry {
        &self.geometry
    }

    /// The phases of the front and rear edge.
    pub(crate) fn phases(&self) -> [Phase; 2] {
        self.phases
    }

    /// Sets both edges' phases (with a state consistent with them).
    pub fn set_phases(&mut self, phases: [Phase; 2]) {
        self.phases = phases;
        self.update_valley_slack();
    }

    /// What the last reset did to each edge (front, rear): the located event's edge, and the
    /// other edge when its own event function was at or below zero at that instant (it crossed
    /// with it, as both edges do when nothing excites pitch).
    pub(crate) fn switched(&self) -> [Option<EventKind>; 2] {
        self.switched
    }

    /// Exciter force `F_ex = m_e e θ² sin(θt + φ0)`, N (upward).
    #[inline]
    pub fn exciter_force_n(&self, t: f64) -> f64 {
        self.exciter_amp_n * (self.omega_rad_s * t + self.phase0_rad).sin()
    }

    /// Horizontal exciter force `F_h = s m_e e θ² cos(θt + φ0)`, N (forward).
    #[inline]
    pub(crate) fn horizontal_force_n(&self, t: f64) -> f64 {
        self.horizontal_amp_n * (self.omega_rad_s * t + self.phase0_rad).cos()
    }

    /// The exciter's forcing at `t`, `[F_ex, m_e e θ² cos(θt + φ0)]` (the second is `F_h / s`):
    /// one `sin_cos`, or one `sin` when the exciter has no height and `F_h` is not needed.
    #[inline]
    fn exciter_forcing(&self, t: f64) -> Forcing {
        let angle = self.omega_rad_s * t + self.phase0_rad;
        if self.exciter_above_m == 0.0 {
            [self.exciter_amp_n * angle.sin(), 0.0]
        } else {
            let (s, c) = angle.sin_cos();
            self.last_sin_cos.set([t, s, c]);
            [self.exciter_amp_n * s, self.exciter_amp_n * c]
        }
    }

    /// `sin_cos` of the exciter angle at `t`, from the last forcing when it was at `t`.
    #[inline]
    fn exciter_sin_cos(&self, t: f64) -> (f64, f64) {
        match self.last_sin_cos.get() {
            [t_last, s, c] if t_last == t => (s, c),
            _ => (self.omega_rad_s * t + self.phase0_rad).sin_cos(),
        }
    }

    /// The exciter's moment about the plate's mass centre, `-x_e F_ex + h_e F_h`, N m (nose
    /// down), from its forcing ([`exciter_forcing`](Self::exciter_forcing)). Without a height
    /// `F_h` is not needed.
    #[inline]
    fn exciter_moment_n_m(&self, [f_ex, f_quad]: Forcing) -> f64 {
        let m = -self.exciter_ahead_m * f_ex;
        if self.exciter_above_m == 0.0 {
            m
        } else {
            m + self.exciter_above_m * (self.sense_sign * f_quad)
        }
    }

    /// Static equilibrium, both edges in contact and at rest, each carrying half the weight
    /// (the exciter has no static force, so the pitch is zero whatever the geometry), and the
    /// phase each edge starts in: L if its soil force grows from t = 0, else U.
    pub fn equilibrium(&self) -> (State, [Phase; 2]) {
        let f_b = 0.5 * self.params.total_weight_n();
        let z_e = f_b / self.k_e;
        let z_p = if self.plastic { f_b / self.k_p } else { 0.0 };
        let z1 = z_e + z_p;
        let z2 = z1 + (0.5 * self.frame_weight_n) / self.k_r;
        let side = [z1, 0.0, z2, 0.0, z_e, z_p, f_b, 0.0];
        let mut y = [0.0; STATE_LEN];
        y[..idx::SIDE_LEN].copy_from_slice(&side);
        y[idx::SIDE_LEN..].copy_from_slice(&side);
        let grows = self.forces_grow_from_rest_at_zero();
        let phase = |g: bool| {
            if self.plastic && g {
                Phase::Loading
            } else {
                Phase::Unloading
            }
        };
        (y, [phase(grows[0]), phase(grows[1])])
    }

    /// Whether each edge's soil force grows from the equilibrium at t = 0: as the vertical
    /// model decides (`F_b(δ) - F_b(0) = F_b' δ + F_b'' δ² / 2 > 0` for `δ = 1e-9 T`), on the
    /// edge's own motion. At rest in U the forces of buffers and soil balance the weights, so
    /// the exciter alone accelerates the plate (`z1'' = -F_ex / m`, `J_b φ1'' = M_ex`), and the
    /// force rates that follow (`F_r±' = c_r/2 z1b±''`, `F_b±' = c_e/2 z1±''`) give the jerk.
    fn forces_grow_from_rest_at_zero(&self) -> [bool; 2] {
        let (s, c) = self.phase0_rad.sin_cos();
        let w = self.omega_rad_s;
        let f_ex = self.exciter_amp_n * s;
        let f_ex_rate = self.exciter_amp_n * w * c;
        let f_h = self.horizontal_amp_n * c;
        let f_h_rate = -self.horizontal_amp_n * w * s;
        let (x_e, h_e, half, a_r) = (
            self.exciter_ahead_m,
            self.exciter_above_m,
            self.half_length_m,
            self.buffer_arm_m,
        );
        let m = 1.0 / self.inv_lower_mass_per_kg;
        let a1 = -f_ex / m;
        let alpha1 = (-x_e * f_ex + h_e * f_h) * self.inv_plate_pitch;
        let edge_acc = [a1 + half * alpha1, a1 - half * alpha1];
        let buffer_acc = [a1 + a_r * alpha1, a1 - a_r * alpha1];
        let f_b_rate = edge_acc.map(|a| self.c_e * a);
        let f_r_rate = buffer_acc.map(|a| self.c_r * a);
        let jerk1 = -(f_r_rate[0] + f_r_rate[1] + f_ex_rate + f_b_rate[0] + f_b_rate[1]) / m;
        let snap = (-a_r * (f_r_rate[0] - f_r_rate[1]) - x_e * f_ex_rate + h_e * f_h_rate
            - half * (f_b_rate[0] - f_b_rate[1]))
            * self.inv_plate_pitch;
        let delta = 1e-9 * std::f64::consts::TAU / w;
        let grows = |e: usize, sign: f64| {
            let curvature = self.k_e * edge_acc[e] + self.c_e * (jerk1 + sign * half * snap);
            f_b_rate[e] * delta + 0.5 * curvature * delta * delta > 0.0
        };
        [grows(0, 1.0), grows(1, -1.0)]
    }

    /// Soil force on `edge`, N, of raw state `y` as if in `phase`.
    #[inline]
    pub(crate) fn soil_force_in_phase(&self, edge: Edge, phase: Phase, y: &State) -> f64 {
        let b = edge.base();
        match phase {
            Phase::Loading => y[b + idx::FL],
            Phase::Unloading => self.k_e * y[b + idx::ZE] + self.c_e * y[b + idx::V1],
            Phase::Flight => 0.0,
        }
    }

    /// Gap `z0 - z1±` of `edge`, m.
    #[inline]
    pub(crate) fn gap_m(edge: Edge, y: &State) -> f64 {
        let b = edge.base();
        y[b + idx::ZE] - (y[b + idx::Z1] - y[b + idx::ZP])
    }

    /// Buffer forces at the front and rear buffer point, N: the plate there is at the mean of
    /// its edges plus `a_r / L` of their difference (exactly the edges' value when they agree).
    #[inline(always)]
    fn buffer_forces_n(&self, y: &State) -> [f64; 2] {
        use idx::*;
        let (zf, zr) = (y[FRONT + Z1], y[REAR + Z1]);
        let (vf, vr) = (y[FRONT + V1], y[REAR + V1]);
        let (zm, zd) = (0.5 * (zf + zr), self.arm_ratio * (zf - zr));
        let (vm, vd) = (0.5 * (vf + vr), self.arm_ratio * (vf - vr));
        [
            self.c_r * ((vm + vd) - y[FRONT + V2]) + self.k_r * ((zm + zd) - y[FRONT + Z2]),
            self.c_r * ((vm - vd) - y[REAR + V2]) + self.k_r * ((zm - zd) - y[REAR + Z2]),
        ]
    }

    /// Accelerations from the forces: the plate's edges (front, rear) and the frame's buffer
    /// points (front, rear), m/s². Written as the vertical model's `plate_accel` and
    /// `frame_accel` for the heave, so that with equal sides the heave is theirs to the bit and
    /// the pitch terms are exactly zero.
    #[inline(always)]
    fn accelerations(&self, f_r: [f64; 2], f_b: [f64; 2], f_ex: f64, m_ex: f64) -> [[f64; 2]; 2] {
        let f_r_sum = f_r[0] + f_r[1];
        let f_b_sum = f_b[0] + f_b[1];
        let buffer_moment = self.buffer_arm_m * (f_r[0] - f_r[1]);
        let a1 = (self.lower_weight_n - f_r_sum - f_ex - f_b_sum) * self.inv_lower_mass_per_kg;
        let alpha1 =
            (m_ex - buffer_moment - self.half_length_m * (f_b[0] - f_b[1])) * self.inv_plate_pitch;
        let a2 = (self.frame_weight_n + f_r_sum) * self.inv_frame_inertia_per_kg;
        let alpha2 = buffer_moment * self.inv_frame_pitch;
        let (d1, d2) = (self.half_length_m * alpha1, self.buffer_arm_m * alpha2);
        [[a1 + d1, a1 - d1], [a2 + d2, a2 - d2]]
    }

    /// All derived quantities at `(t, y)` in the current phases.
    pub fn observe(&self, t: f64, y: &State) -> RockingState {
        self.observe_in(self.phases, t, y)
    }

    /// All derived quantities at `(t, y)` as if in `phases` (for points inside a step that
    /// ended in an event, whose phases the model has already left).
    pub(crate) fn observe_in(&self, phases: [Phase; 2], t: f64, y: &State) -> RockingState {
        use idx::*;
        // One sin_cos where the stages take one; the vertical model's sine when centred.
        let (f_ex, f_h) = if self.exciter_above_m == 0.0 {
            (self.exciter_force_n(t), self.horizontal_force_n(t))
        } else {
            let [f_ex, quad] = self.exciter_forcing(t);
            (f_ex, self.sense_sign * quad)
        };
        let m_ex = -self.exciter_ahead_m * f_ex + self.exciter_above_m * f_h;
        let f_r = self.buffer_forces_n(y);
        let f_b = [
            self.soil_force_in_phase(Edge::Front, phases[0], y),
            self.soil_force_in_phase(Edge::Rear, phases[1], y),
        ];
        let [a_edge, a_frame] = self.accelerations(f_r, f_b, f_ex, m_ex);
        let l = self.geometry.contact_length_m;
        let (f, r) = (FRONT, REAR);
        let edge = |e: Edge| {
            let (b, i) = (e.base(), e.index());
            EdgeState {
                z_m: y[b + Z1],
                v_m_s: y[b + V1],
                a_m_s2: a_edge[i],
                gap_m: if phases[i] == Phase::Flight {
                    Self::gap_m(e, y)
                } else {
                    0.0
                },
                z_e_m: y[b + ZE],
                z_p_m: y[b + ZP],
                force_n: f_b[i],
                buffer_force_n: f_r[i],
                frame_z_m: y[b + Z2],
                frame_v_m_s: y[b + V2],
                soil_work_j: y[b + WSOIL],
                phase: phases[i],
            }
        };
        RockingState {
            t_s: t,
            z1_m: 0.5 * (y[f + Z1] + y[r + Z1]),
            pitch1_rad: (y[f + Z1] - y[r + Z1]) / l,
            z2_m: 0.5 * (y[f + Z2] + y[r + Z2]),
            pitch2_rad: (y[f + Z2] - y[r + Z2]) * self.inv_buffer_span,
            v1_m_s: 0.5 * (y[f + V1] + y[r + V1]),
            pitch_rate1_rad_s: (y[f + V1] - y[r + V1]) / l,
            v2_m_s: 0.5 * (y[f + V2] + y[r + V2]),
            pitch_rate2_rad_s: (y[f + V2] - y[r + V2]) * self.inv_buffer_span,
            a1_m_s2: 0.5 * (a_edge[0] + a_edge[1]),
            pitch_acc1_rad_s2: (a_edge[0] - a_edge[1]) / l,
            a2_m_s2: 0.5 * (a_frame[0] + a_frame[1]),
            pitch_acc2_rad_s2: (a_frame[0] - a_frame[1]) * self.inv_buffer_span,
            front: edge(Edge::Front),
            rear: edge(Edge::Rear),
            soil_force_n: f_b[0] + f_b[1],
            exciter_force_n: f_ex,
            exciter_horizontal_n: f_h,
            exciter_moment_n_m: m_ex,
            exciter_angle_rad: reduce_angle_rad(self.omega_rad_s * t + self.phase0_rad),
            soil_work_j: y[f + WSOIL] + y[r + WSOIL],
        }
    }
}
