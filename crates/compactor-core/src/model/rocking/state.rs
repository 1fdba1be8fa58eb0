//! [`RockingState`]: the rocking model's derived quantities at an instant, per body and per
//! edge.

use serde::Serialize;

use super::Edge;
use crate::model::Phase;

/// One edge's derived quantities at an instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EdgeState {
    /// Plate edge displacement `z1 ± (L/2) φ1`, m (down).
    pub z_m: f64,
    /// Its velocity, m/s.
    pub v_m_s: f64,
    /// Its acceleration, m/s².
    pub a_m_s2: f64,
    /// Gap between the soil surface and the edge, m (0 in contact).
    pub gap_m: f64,
    /// Elastic soil displacement `z_e`, m.
    pub z_e_m: f64,
    /// Plastic soil displacement `z_p`, m.
    pub z_p_m: f64,
    /// Soil force on the edge, N (compression positive).
    pub force_n: f64,
    /// Buffer force at this side's buffer point, N.
    pub buffer_force_n: f64,
    /// Frame displacement at this side's buffer point `z2 ± a_r φ2`, m (down).
    pub frame_z_m: f64,
    /// Its velocity, m/s.
    pub frame_v_m_s: f64,
    /// Work done on the soil at this edge since t = 0, J.
    pub soil_work_j: f64,
    /// The edge's soil phase.
    pub phase: Phase,
}

/// All derived quantities of the rocking model at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RockingState {
    /// Time, s.
    pub t_s: f64,
    /// Plate heave `z1` at its mass centre, m (down).
    pub z1_m: f64,
    /// Plate pitch `φ1`, rad (nose down positive).
    pub pitch1_rad: f64,
    /// Frame heave `z2` at its mass centre, m (down).
    pub z2_m: f64,
    /// Frame pitch `φ2`, rad.
    pub pitch2_rad: f64,
    /// Plate heave velocity, m/s.
    pub v1_m_s: f64,
    /// Plate pitch rate, rad/s.
    pub pitch_rate1_rad_s: f64,
    /// Frame heave velocity, m/s.
    pub v2_m_s: f64,
    /// Frame pitch rate, rad/s.
    pub pitch_rate2_rad_s: f64,
    /// Plate heave acceleration, m/s².
    pub a1_m_s2: f64,
    /// Plate pitch acceleration, rad/s².
    pub pitch_acc1_rad_s2: f64,
    /// Frame heave acceleration, m/s².
    pub a2_m_s2: f64,
    /// Frame pitch acceleration, rad/s².
    pub pitch_acc2_rad_s2: f64,
    /// The front edge.
    pub front: EdgeState,
    /// The rear edge.
    pub rear: EdgeState,
    /// Soil force of both edges `F_b+ + F_b-`, N.
    pub soil_force_n: f64,
    /// Exciter force `F_ex`, N (upward positive).
    pub exciter_force_n: f64,
    /// Horizontal exciter force `F_h`, N (forward positive).
    pub exciter_horizontal_n: f64,
    /// Exciter moment about the plate's mass centre `-x_e F_ex + h_e F_h`, N m (nose down).
    pub exciter_moment_n_m: f64,
    /// Exciter angle `θt + φ0`, rad, wrapped to `[0, 2π)`.
    pub exciter_angle_rad: f64,
    /// Work done on the soil at both edges since t = 0, J.
    pub soil_work_j: f64,
}

impl RockingState {
    /// The edge's quantities.
    pub fn edge(&self, e: Edge) -> &EdgeState {
        match e {
            Edge::Front => &self.front,
            Edge::Rear => &self.rear,
        }
    }

    /// True while either edge is in contact: the plate as a whole is.
    pub fn in_contact(&self) -> bool {
        self.front.phase.in_contact() || self.rear.phase.in_contact()
    }
}
