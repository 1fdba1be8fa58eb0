//! The stroboscopic (Poincaré) section: the relative state once per exciter period.

use super::Observer;
use crate::model::PlateState;

/// Number of components of a stroboscopic sample.
pub const SECTION_LEN: usize = 6;

/// Names of the stroboscopic sample's components.
pub const SECTION_NAMES: [&str; SECTION_LEN] = ["z1-z2", "v1", "v2", "F_b", "z1-z_p", "z_e"];

/// The relative state once per period, at `t_k = k T` (the Poincaré section). Components:
/// [`SECTION_NAMES`]; absolute positions drift with settlement and are left out.
#[derive(Debug, Clone, Default)]
pub struct Stroboscope {
    /// `(period index, sample)` for every boundary passed.
    pub samples: Vec<(u64, [f64; SECTION_LEN])>,
}

/// The section components of a state.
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

impl Observer for Stroboscope {
    fn on_period(&mut self, index: u64, state: &PlateState) {
        self.samples.push((index + 1, section_of(state)));
    }
}
