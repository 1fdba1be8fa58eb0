//! The vertical model as a [`HybridModel`]: its section coordinates (relative to the plastic
//! surface), the ones Newton may vary, its observation's columns and its transitions.

use super::{idx, EventKind, Phase, PlateModel, PlateState, State, STATE_LEN};
use crate::model::hybrid::{Column, HybridModel, Observation};
use crate::ode::Forcing;
use crate::params::ModelParams;
use crate::simulate::{EventRecord, SECTION_LEN};

/// Length of the vertical model's section coordinates.
pub(crate) const REDUCED_LEN: usize = 6;

/// The vertical model's section coordinates `[z1 - z_p (m), z1' (m/s), z2 - z_p (m), z2' (m/s),
/// z_e (m), F_L (N)]`: the model is invariant under a common shift of `z1`, `z2` and `z_p`.
pub type Reduced = [f64; REDUCED_LEN];

/// The section coordinates of a raw state.
pub fn reduce(y: &State) -> Reduced {
    let zp = y[idx::ZP];
    [
        y[idx::Z1] - zp,
        y[idx::V1],
        y[idx::Z2] - zp,
        y[idx::V2],
        y[idx::ZE],
        y[idx::FL],
    ]
}

/// The raw state of section coordinates `u` in `phase`, with the plastic displacement `z_p_m`
/// and the soil work `soil_work_j`. In contact `z_e = z1 - z_p` is enforced.
pub(crate) fn expand(u: &Reduced, phase: Phase, z_p_m: f64, soil_work_j: f64) -> State {
    let mut y = [0.0; STATE_LEN];
    y[idx::Z1] = u[0] + z_p_m;
    y[idx::V1] = u[1];
    y[idx::Z2] = u[2] + z_p_m;
    y[idx::V2] = u[3];
    y[idx::ZE] = if phase.in_contact() { u[0] } else { u[4] };
    y[idx::ZP] = z_p_m;
    y[idx::FL] = if phase == Phase::Loading { u[5] } else { 0.0 };
    y[idx::WSOIL] = soil_work_j;
    y
}

/// The section coordinates that are free in `phase`: in contact `z_e = z1 - z_p`, and `F_L` is
/// a state only in loading.
pub fn free_coords(phase: Phase) -> &'static [usize] {
    match phase {
        Phase::Unloading => &[0, 1, 2, 3],
        Phase::Loading => &[0, 1, 2, 3, 5],
        Phase::Flight => &[0, 1, 2, 3, 4],
    }
}

/// The vertical model's tracked quantities: `[z1 - z_p, z2 - z_p]`, m.
type Tracked = [f64; 2];

/// The section components of [`crate::simulate::SECTION_NAMES`] of an observation.
pub(crate) fn section_of(s: &PlateState) -> [f64; SECTION_LEN] {
    [
        s.z1_m - s.z2_m,
        s.v1_m_s,
        s.v2_m_s,
        s.soil_force_n,
        s.z1_m - s.z_p_m,
        s.z_e_m,
    ]
}

impl Observation for PlateState {
    fn t_s(&self) -> f64 {
        self.t_s
    }

    fn columns() -> Vec<Column<Self>> {
        vec![
            ("z1", "m", |r| r.z1_m),
            ("z2", "m", |r| r.z2_m),
            ("v1", "m/s", |r| r.v1_m_s),
            ("v2", "m/s", |r| r.v2_m_s),
            ("a1", "m/s^2", |r| r.a1_m_s2),
            ("a2", "m/s^2", |r| r.a2_m_s2),
            ("gap", "m", |r| r.gap_m),
            ("z_e", "m", |r| r.z_e_m),
            ("z_p", "m", |r| r.z_p_m),
            ("F_b", "N", |r| r.soil_force_n),
            ("F_ex", "N", |r| r.exciter_force_n),
            ("F_r", "N", |r| r.buffer_force_n),
            ("angle", "rad", |r| r.exciter_angle_rad),
            ("phase", "-", |r| r.phase.number()),
        ]
    }

    fn settlement_m(&self) -> f64 {
        self.z_p_m
    }

    fn soil_work_j(&self) -> f64 {
        self.soil_work_j
    }
}

impl HybridModel<STATE_LEN> for PlateModel {
    type Phase = Phase;
    type Observed = PlateState;
    type Event = EventRecord;
    type Reduced = Reduced;
    type Jacobian = [Reduced; REDUCED_LEN];
    type Section = [f64; SECTION_LEN];
    type Tracked = Tracked;

    fn period_s(&self) -> f64 {
        self.params.exciter.period_s()
    }

    fn phase(&self) -> Phase {
        self.phase
    }

    fn set_phase(&mut self, phase: Phase) {
        PlateModel::set_phase(self, phase)
    }

    fn observe_in(&self, phase: Phase, t: f64, y: &State) -> PlateState {
        PlateModel::observe_in(self, phase, t, y)
    }

    fn transitions(
        &self,
        t: f64,
        index: usize,
        before: Phase,
        y_before: &State,
        y_after: &State,
        out: &mut dyn FnMut(EventRecord),
    ) {
        out(EventRecord {
            t_s: t,
            kind: EventKind::from_index(index),
            from: before,
            to: self.phase,
            force_before_n: self.soil_force_in_phase(before, y_before),
            force_after_n: self.soil_force_in_phase(self.phase, y_after),
        })
    }

    fn exciter_power_w(&self, t: f64, y: &State) -> f64 {
        self.exciter_power_with_force_w(self.exciter_force_n(t), y)
    }

    fn reduce(&self, y: &State) -> Reduced {
        reduce(y)
    }

    fn expand(&self, u: &Reduced, phase: Phase) -> State {
        expand(u, phase, 0.0, 0.0)
    }

    fn constrain(u: &mut Reduced, phase: Phase) {
        if phase.in_contact() {
            u[4] = u[0];
        }
    }

    fn free_coords(phase: Phase) -> Vec<usize> {
        free_coords(phase).to_vec()
    }

    fn params(&self) -> &ModelParams {
        &self.params
    }

    fn in_contact(phase: Phase) -> bool {
        phase.in_contact()
    }

    #[inline]
    fn exciter_power_with_forcing_w(&self, [f_ex, _]: Forcing, y: &State) -> f64 {
        self.exciter_power_with_force_w(f_ex, y)
    }

    fn event_force_n(before: &PlateState, after: &PlateState) -> f64 {
        // The lift-off is the root of F_b; its located instant lies at or just after it (F_b a
        // sliver below zero, within the location tolerance): it counts as 0.
        if before.phase != Phase::Flight && after.phase == Phase::Flight {
            0.0
        } else {
            before.soil_force_n
        }
    }

    #[inline]
    fn section_in(&self, phase: Phase, y: &State) -> ([f64; SECTION_LEN], Tracked) {
        let f_b = self.soil_force_in_phase(phase, y);
        (
            [
                y[idx::Z1] - y[idx::Z2],
                y[idx::V1],
                y[idx::V2],
                f_b,
                y[idx::Z1] - y[idx::ZP],
                y[idx::ZE],
            ],
            self.tracked(y),
        )
    }

    fn observed_section(s: &PlateState) -> ([f64; SECTION_LEN], Tracked) {
        (section_of(s), [s.z1_m - s.z_p_m, s.z2_m - s.z_p_m])
    }

    #[inline]
    fn tracked(&self, y: &State) -> Tracked {
        [y[idx::Z1] - y[idx::ZP], y[idx::Z2] - y[idx::ZP]]
    }

    #[inline]
    fn section_force_n(s: &[f64; SECTION_LEN]) -> f64 {
        s[3]
    }

    /// `[m, m/s, m/s, N, m, m]`, the force floor relative to the static weight.
    fn section_floor(&self) -> [f64; SECTION_LEN] {
        let w = self.params.total_weight_n();
        [1e-7, 1e-5, 1e-5, 1e-6 * w, 1e-7, 1e-7]
    }

    fn reduced_scale(
        s: &[f64; SECTION_LEN],
        tracked: &Tracked,
        floor: &[f64; SECTION_LEN],
    ) -> Reduced {
        [s[4], s[1], tracked[1].max(floor[0]), s[2], s[5], s[3]]
    }

    fn recurrence_scale(r: &Reduced) -> [f64; SECTION_LEN] {
        [r[0].max(r[2]), r[1], r[3], r[5], r[0], r[4]]
    }

    fn kick(y: &mut State, size: f64, scale: &[f64; SECTION_LEN]) {
        y[idx::V1] += size * scale[1];
    }

    fn nudge(y: &mut State, rel: f64) {
        y[idx::V1] *= 1.0 + rel;
    }

    fn expand_like(&self, u: &Reduced, phase: Phase, like: &State) -> State {
        expand(u, phase, like[idx::ZP], like[idx::WSOIL])
    }

    fn centre_signals(o: &PlateState) -> [f64; 3] {
        [o.a1_m_s2, o.z1_m, o.soil_force_n]
    }
}
