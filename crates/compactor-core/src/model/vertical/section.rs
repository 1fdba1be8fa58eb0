//! The vertical model as a [`HybridModel`]: its section coordinates (relative to the plastic
//! surface), the ones Newton may vary, its observation's columns and its transitions.

use super::{idx, EventKind, Phase, PlateModel, PlateState, State, STATE_LEN};
use crate::model::hybrid::{Column, HybridModel, Observation};
use crate::simulate::EventRecord;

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

impl PlateModel {
    /// The section components of [`crate::simulate::SECTION_NAMES`] and `z2 - z_p` of raw
    /// state `y` in `phase` (cheap: no exciter force).
    pub(crate) fn section_in(&self, phase: Phase, y: &State) -> ([f64; 6], f64) {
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
            y[idx::Z2] - y[idx::ZP],
        )
    }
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
}

impl HybridModel<STATE_LEN> for PlateModel {
    type Phase = Phase;
    type Observed = PlateState;
    type Event = EventRecord;
    type Reduced = Reduced;
    type Jacobian = [Reduced; REDUCED_LEN];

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
}
