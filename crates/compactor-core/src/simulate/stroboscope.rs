//! The stroboscopic (Poincaré) section: the relative state once per exciter period.

use super::Observer;
use crate::model::HybridModel;

/// Number of components of the vertical model's stroboscopic sample.
pub const SECTION_LEN: usize = 6;

/// Names of the vertical model's stroboscopic sample's components (the rocking model's are
/// these per edge).
pub const SECTION_NAMES: [&str; SECTION_LEN] = ["z1-z2", "v1", "v2", "F_b", "z1-z_p", "z_e"];

/// The relative state once per period, at `t_k = k T` (the Poincaré section). Components: the
/// model's section ([`SECTION_NAMES`] for the vertical model); absolute positions drift with
/// settlement and are left out.
#[derive(Debug, Clone)]
pub struct Stroboscope<S = [f64; SECTION_LEN]> {
    /// `(period index, sample)` for every boundary passed.
    pub samples: Vec<(u64, S)>,
}

impl<S> Default for Stroboscope<S> {
    fn default() -> Self {
        Self {
            samples: Vec::new(),
        }
    }
}

impl<M: HybridModel<N>, const N: usize> Observer<M, N> for Stroboscope<M::Section> {
    fn on_period(&mut self, index: u64, state: &M::Observed) {
        self.samples.push((index + 1, M::observed_section(state).0));
    }
}
