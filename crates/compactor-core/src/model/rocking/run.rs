//! The rocking model as a [`HybridModel`]: the generic [`Simulation`] runs it
//! ([`RockingRun`]), observers see a [`RockingState`] per instant and an [`EdgeEvent`] per edge
//! that switched, and the shooting closes its orbits in [`Reduced`] coordinates (the vertical
//! model's per edge, relative to each edge's plastic surface).

use serde::Serialize;

use super::idx::{self, FRONT, REAR, SIDE_LEN};
use super::{Edge, RockingGeometry, RockingModel, RockingState, State, STATE_LEN};
use crate::model::{
    vertical, Column, EventKind, HybridModel, Observation, Phase, Stretch, Transition, REDUCED_LEN,
};
use crate::modes::EdgeFigures;
use crate::ode::{Forcing, Tolerances};
use crate::params::ModelParams;
use crate::simulate::SECTION_LEN;
use crate::simulate::{SimError, Simulation};

/// One edge's transition, as observers see it. When both edges switch at one instant, each has
/// its record, in edge order.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EdgeEvent {
    /// Event time, s.
    pub t_s: f64,
    /// The edge that switched.
    pub edge: Edge,
    /// Which transition.
    pub kind: EventKind,
    /// Its phase before.
    pub from: Phase,
    /// Its phase after.
    pub to: Phase,
    /// Its soil force just before, N.
    pub force_before_n: f64,
    /// Its soil force just after, N (differs only at an elastic-soil touchdown).
    pub force_after_n: f64,
    /// True when the integrator located this edge's event; false for an edge that crossed
    /// with the located one and switched in the same reset.
    pub located: bool,
    /// The plate's soil force (both edges) just before, N.
    pub plate_force_before_n: f64,
    /// True when the plate as a whole was in flight before (both edges).
    pub plate_in_flight_before: bool,
}

impl Transition for EdgeEvent {
    fn t_s(&self) -> f64 {
        self.t_s
    }

    fn kind(&self) -> EventKind {
        self.kind
    }

    fn plate_peak_n(&self) -> Option<f64> {
        (self.kind == EventKind::ForcePeak && self.located).then_some(self.plate_force_before_n)
    }

    fn plate_touchdown(&self) -> bool {
        self.kind == EventKind::Touchdown && self.located && self.plate_in_flight_before
    }
}

/// Components of the rocking model's stroboscopic section: the vertical model's
/// ([`crate::simulate::SECTION_NAMES`]) per edge, front then rear, each edge's frame at its
/// buffer point.
pub const ROCKING_SECTION_LEN: usize = 2 * SECTION_LEN;

/// The rocking model's tracked quantities: plate and frame heave relative to the mean plastic
/// surface (m), plate and frame pitch (rad), the front and the rear edge relative to its own
/// plastic surface (m).
pub type Tracked = [f64; 6];

/// Length of the rocking model's section coordinates: the vertical model's per edge.
pub(crate) const ROCKING_REDUCED_LEN: usize = 2 * REDUCED_LEN;

/// Section coordinates of the rocking model: per edge (front, then rear) `[z1± - z_p±, z1±',
/// z2± - z_p(±a_r), z2±', z_e±, F_L±]`, the frame's buffer point taken relative to the plastic
/// surface's line through both edges at that point. The model is invariant under a common
/// heave and a common (small) tilt of plate, frame and surface, and these coordinates are
/// invariant under both; with equal edges they are the vertical model's, twice.
pub type Reduced = [f64; ROCKING_REDUCED_LEN];

/// A run of the rocking plate.
pub type RockingRun = Simulation<RockingModel, STATE_LEN>;

impl Simulation<RockingModel, STATE_LEN> {
    /// A run from the static equilibrium (both edges in contact, at rest), the exciter switched
    /// on at t = 0 at full frequency; steps capped at `T/8` as the vertical run's, so that both
    /// take the same steps.
    pub fn rocking(
        params: &ModelParams,
        geometry: &RockingGeometry,
        tol: Tolerances,
    ) -> Result<Self, SimError> {
        params.validate()?;
        geometry.validate()?;
        let model = RockingModel::new(params, geometry);
        let (y0, phases) = model.equilibrium();
        Self::of_model(model, tol, 0.0, y0, phases)
    }

    /// A run from a raw state and the edges' phases at `t0_s` (a period boundary, for the
    /// periods to line up).
    pub fn rocking_with_state(
        params: &ModelParams,
        geometry: &RockingGeometry,
        tol: Tolerances,
        t0_s: f64,
        y0: State,
        phases: [Phase; 2],
    ) -> Result<Self, SimError> {
        params.validate()?;
        geometry.validate()?;
        Self::of_model(RockingModel::new(params, geometry), tol, t0_s, y0, phases)
    }
}

impl Observation for RockingState {
    fn t_s(&self) -> f64 {
        self.t_s
    }

    fn columns() -> Vec<Column<Self>> {
        vec![
            ("z1", "m", |r| r.z1_m),
            ("pitch1", "rad", |r| r.pitch1_rad),
            ("z2", "m", |r| r.z2_m),
            ("pitch2", "rad", |r| r.pitch2_rad),
            ("v1", "m/s", |r| r.v1_m_s),
            ("v2", "m/s", |r| r.v2_m_s),
            ("a1", "m/s^2", |r| r.a1_m_s2),
            ("a2", "m/s^2", |r| r.a2_m_s2),
            ("F_b", "N", |r| r.soil_force_n),
            ("F_ex", "N", |r| r.exciter_force_n),
            ("F_h", "N", |r| r.exciter_horizontal_n),
            ("angle", "rad", |r| r.exciter_angle_rad),
            ("z_front", "m", |r| r.front.z_m),
            ("v_front", "m/s", |r| r.front.v_m_s),
            ("gap_front", "m", |r| r.front.gap_m),
            ("z_p_front", "m", |r| r.front.z_p_m),
            ("F_b_front", "N", |r| r.front.force_n),
            ("phase_front", "-", |r| r.front.phase.number()),
            ("z_rear", "m", |r| r.rear.z_m),
            ("v_rear", "m/s", |r| r.rear.v_m_s),
            ("gap_rear", "m", |r| r.rear.gap_m),
            ("z_p_rear", "m", |r| r.rear.z_p_m),
            ("F_b_rear", "N", |r| r.rear.force_n),
            ("phase_rear", "-", |r| r.rear.phase.number()),
        ]
    }

    fn settlement_m(&self) -> f64 {
        0.5 * (self.front.z_p_m + self.rear.z_p_m)
    }

    fn soil_work_j(&self) -> f64 {
        self.soil_work_j
    }
}

impl HybridModel<STATE_LEN> for RockingModel {
    type Phase = [Phase; 2];
    type Observed = RockingState;
    type Event = EdgeEvent;
    type Reduced = Reduced;
    type Jacobian = [Reduced; ROCKING_REDUCED_LEN];
    type Section = [f64; ROCKING_SECTION_LEN];
    type Tracked = Tracked;

    fn period_s(&self) -> f64 {
        self.params().exciter.period_s()
    }

    fn phase(&self) -> [Phase; 2] {
        self.phases()
    }

    fn set_phase(&mut self, phases: [Phase; 2]) {
        self.set_phases(phases)
    }

    fn observe_in(&self, phases: [Phase; 2], t: f64, y: &State) -> RockingState {
        RockingModel::observe_in(self, phases, t, y)
    }

    fn transitions(
        &self,
        t: f64,
        index: usize,
        before: [Phase; 2],
        y_before: &State,
        y_after: &State,
        out: &mut dyn FnMut(EdgeEvent),
    ) {
        let (located, _) = Edge::of_slot(index);
        let after = self.phases();
        let plate_force_before_n = self.soil_force_in_phase(Edge::Front, before[0], y_before)
            + self.soil_force_in_phase(Edge::Rear, before[1], y_before);
        let plate_in_flight_before = !before.iter().any(|p| p.in_contact());
        for (e, kind) in Edge::BOTH.into_iter().zip(self.switched()) {
            let Some(kind) = kind else { continue };
            let i = e.index();
            out(EdgeEvent {
                t_s: t,
                edge: e,
                kind,
                from: before[i],
                to: after[i],
                force_before_n: self.soil_force_in_phase(e, before[i], y_before),
                force_after_n: self.soil_force_in_phase(e, after[i], y_after),
                located: e == located,
                plate_force_before_n,
                plate_in_flight_before,
            });
        }
    }

    fn exciter_power_w(&self, t: f64, y: &State) -> f64 {
        let g = self.geometry();
        let (vf, vr) = (y[FRONT + idx::V1], y[REAR + idx::V1]);
        let heave_rate = 0.5 * (vf + vr);
        let pitch_rate = (vf - vr) / g.contact_length_m;
        -self.exciter_force_n(t) * (heave_rate + g.exciter_ahead_m * pitch_rate)
            + g.exciter_above_m * self.horizontal_force_n(t) * pitch_rate
    }

    fn reduce(&self, y: &State) -> Reduced {
        let surface_at_buffer = self.surface_at_buffers(y);
        let mut u = [0.0; ROCKING_REDUCED_LEN];
        for e in Edge::BOTH {
            let side: [f64; 8] = y[e.base()..e.base() + SIDE_LEN]
                .try_into()
                .expect("one side");
            let mut r = vertical::reduce(&side);
            r[2] = side[idx::Z2] - surface_at_buffer[e.index()];
            u[REDUCED_LEN * e.index()..REDUCED_LEN * (e.index() + 1)].copy_from_slice(&r);
        }
        u
    }

    fn expand(&self, u: &Reduced, phases: [Phase; 2]) -> State {
        let mut y = [0.0; STATE_LEN];
        for e in Edge::BOTH {
            let i = e.index();
            let r: [f64; REDUCED_LEN] = u[REDUCED_LEN * i..REDUCED_LEN * (i + 1)]
                .try_into()
                .expect("one edge");
            y[e.base()..e.base() + SIDE_LEN]
                .copy_from_slice(&vertical::expand(&r, phases[i], 0.0, 0.0));
        }
        y
    }

    fn constrain(u: &mut Reduced, phases: [Phase; 2]) {
        for (i, p) in phases.into_iter().enumerate() {
            if p.in_contact() {
                u[REDUCED_LEN * i + 4] = u[REDUCED_LEN * i];
            }
        }
    }

    fn free_coords(phases: [Phase; 2]) -> Vec<usize> {
        let mut free = vertical::free_coords(phases[0]).to_vec();
        free.extend(
            vertical::free_coords(phases[1])
                .iter()
                .map(|j| j + REDUCED_LEN),
        );
        free
    }

    fn params(&self) -> &ModelParams {
        RockingModel::params(self)
    }

    fn in_contact(phases: [Phase; 2]) -> bool {
        phases[0].in_contact() || phases[1].in_contact()
    }

    fn exciter_power_with_forcing_w(&self, [f_ex, quad]: Forcing, y: &State) -> f64 {
        let g = self.geometry();
        let (vf, vr) = (y[FRONT + idx::V1], y[REAR + idx::V1]);
        let heave_rate = 0.5 * (vf + vr);
        let pitch_rate = (vf - vr) / g.contact_length_m;
        let f_h = g.sense.sign() * quad;
        -f_ex * (heave_rate + g.exciter_ahead_m * pitch_rate) + g.exciter_above_m * f_h * pitch_rate
    }

    fn event_force_n(before: &RockingState, after: &RockingState) -> f64 {
        // An edge that lifts off at this reset is at the root of its force (see the vertical
        // model's): it counts as 0.
        let force = |e: Edge| {
            let (b, a) = (before.edge(e), after.edge(e));
            if b.phase.in_contact() && !a.phase.in_contact() {
                0.0
            } else {
                b.force_n
            }
        };
        force(Edge::Front) + force(Edge::Rear)
    }

    fn section_in(&self, phases: [Phase; 2], y: &State) -> ([f64; ROCKING_SECTION_LEN], Tracked) {
        let mut s = [0.0; ROCKING_SECTION_LEN];
        for e in Edge::BOTH {
            let (b, i) = (e.base(), e.index());
            s[SECTION_LEN * i..SECTION_LEN * (i + 1)].copy_from_slice(&[
                y[b + idx::Z1] - y[b + idx::Z2],
                y[b + idx::V1],
                y[b + idx::V2],
                self.soil_force_in_phase(e, phases[i], y),
                y[b + idx::Z1] - y[b + idx::ZP],
                y[b + idx::ZE],
            ]);
        }
        (s, self.tracked(y))
    }

    fn observed_section(o: &RockingState) -> ([f64; ROCKING_SECTION_LEN], Tracked) {
        let mut s = [0.0; ROCKING_SECTION_LEN];
        for e in Edge::BOTH {
            let (x, i) = (o.edge(e), e.index());
            s[SECTION_LEN * i..SECTION_LEN * (i + 1)].copy_from_slice(&[
                x.z_m - x.frame_z_m,
                x.v_m_s,
                x.frame_v_m_s,
                x.force_n,
                x.z_m - x.z_p_m,
                x.z_e_m,
            ]);
        }
        let zp = o.settlement_m();
        let tracked = [
            o.z1_m - zp,
            o.z2_m - zp,
            o.pitch1_rad,
            o.pitch2_rad,
            o.front.z_m - o.front.z_p_m,
            o.rear.z_m - o.rear.z_p_m,
        ];
        (s, tracked)
    }

    fn tracked(&self, y: &State) -> Tracked {
        let g = self.geometry();
        let (f, r) = (FRONT, REAR);
        let zp = 0.5 * (y[f + idx::ZP] + y[r + idx::ZP]);
        [
            0.5 * (y[f + idx::Z1] + y[r + idx::Z1]) - zp,
            0.5 * (y[f + idx::Z2] + y[r + idx::Z2]) - zp,
            (y[f + idx::Z1] - y[r + idx::Z1]) / g.contact_length_m,
            (y[f + idx::Z2] - y[r + idx::Z2]) * (0.5 / g.buffer_arm_m),
            y[f + idx::Z1] - y[f + idx::ZP],
            y[r + idx::Z1] - y[r + idx::ZP],
        ]
    }

    fn section_force_n(s: &[f64; ROCKING_SECTION_LEN]) -> f64 {
        s[3] + s[SECTION_LEN + 3]
    }

    /// The vertical model's floors per edge, the force's halved with the edge's share.
    fn section_floor(&self) -> [f64; ROCKING_SECTION_LEN] {
        let w = self.params().total_weight_n();
        let side = [1e-7, 1e-5, 1e-5, 0.5 * (1e-6 * w), 1e-7, 1e-7];
        let mut s = [0.0; ROCKING_SECTION_LEN];
        s[..SECTION_LEN].copy_from_slice(&side);
        s[SECTION_LEN..].copy_from_slice(&side);
        s
    }

    /// The vertical model's per edge, the frame's scale from its heave.
    fn reduced_scale(
        s: &[f64; ROCKING_SECTION_LEN],
        tracked: &Tracked,
        floor: &[f64; ROCKING_SECTION_LEN],
    ) -> Reduced {
        let mut u = [0.0; ROCKING_REDUCED_LEN];
        for i in 0..2 {
            let (s, f) = (&s[SECTION_LEN * i..], &floor[SECTION_LEN * i..]);
            u[REDUCED_LEN * i..REDUCED_LEN * (i + 1)].copy_from_slice(&[
                s[4],
                s[1],
                tracked[1].max(f[0]),
                s[2],
                s[5],
                s[3],
            ]);
        }
        u
    }

    fn recurrence_scale(r: &Reduced) -> [f64; ROCKING_SECTION_LEN] {
        let mut s = [0.0; ROCKING_SECTION_LEN];
        for i in 0..2 {
            let r = &r[REDUCED_LEN * i..];
            s[SECTION_LEN * i..SECTION_LEN * (i + 1)].copy_from_slice(&[
                r[0].max(r[2]),
                r[1],
                r[3],
                r[5],
                r[0],
                r[4],
            ]);
        }
        s
    }

    /// A heave of the plate: both edges' velocities by the same amount, so that a symmetric
    /// run stays symmetric, each by `size / sqrt 2` so that the partner starts `size` away in
    /// the section's norm over both edges, as the vertical model's does.
    fn kick(y: &mut State, size: f64, scale: &[f64; ROCKING_SECTION_LEN]) {
        let dv = size * scale[1] / std::f64::consts::SQRT_2;
        y[FRONT + idx::V1] += dv;
        y[REAR + idx::V1] += dv;
    }

    fn nudge(y: &mut State, rel: f64) {
        y[FRONT + idx::V1] *= 1.0 + rel;
        y[REAR + idx::V1] *= 1.0 + rel;
    }

    fn edge_figures(
        &self,
        stretch: &Stretch<'_, EdgeEvent, Self::Section, Tracked>,
    ) -> Option<EdgeFigures> {
        Some(super::figures::edge_figures(
            stretch,
            self.params().exciter.period_s(),
        ))
    }

    /// A double impact is a dip of the total force between the edges' blows.
    const LOGS_FORCE_EXTREMA: bool = true;

    fn expand_like(&self, u: &Reduced, phases: [Phase; 2], like: &State) -> State {
        let surface = self.surface_at_buffers(like);
        let mut y = [0.0; STATE_LEN];
        for e in Edge::BOTH {
            let (b, i) = (e.base(), e.index());
            let r: [f64; REDUCED_LEN] = u[REDUCED_LEN * i..REDUCED_LEN * (i + 1)]
                .try_into()
                .expect("one edge");
            let mut side = vertical::expand(&r, phases[i], like[b + idx::ZP], like[b + idx::WSOIL]);
            side[idx::Z2] = r[2] + surface[i];
            y[b..b + SIDE_LEN].copy_from_slice(&side);
        }
        y
    }

    /// The heave at the plate's mass centre (its centre: the edges' arms are measured from
    /// it) and the force of both edges together, which a centre sensor and the plate's
    /// force reconstruction read; the pitch does not reach a centre sensor.
    fn centre_signals(o: &RockingState) -> [f64; 3] {
        [o.a1_m_s2, o.z1_m, o.soil_force_n]
    }
}

impl RockingModel {
    /// The plastic surface's line through both edges at the front and rear buffer point, m.
    fn surface_at_buffers(&self, y: &State) -> [f64; 2] {
        let g = self.geometry();
        let (zpf, zpr) = (y[FRONT + idx::ZP], y[REAR + idx::ZP]);
        let (mean, slope) = (0.5 * (zpf + zpr), g.buffer_arm_m / g.contact_length_m);
        [mean + slope * (zpf - zpr), mean - slope * (zpf - zpr)]
    }
}
