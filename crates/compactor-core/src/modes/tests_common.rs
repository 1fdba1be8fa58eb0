//! Cells the stages' unit tests share.

use crate::scenario::params::ModelParams;
use crate::{Exciter, Load, LoadMode, Machine, Soil};

/// Continuous contact on elastic (linear) soil: a heavy load at 30 Hz, a period-1 orbit with
/// the plate never lifting.
pub(super) fn linear_contact() -> ModelParams {
    ModelParams {
        machine: Machine::WBB_530,
        soil: Soil {
            stiffness_n_per_m: 8e7,
            damping_ns_per_m: 2e5,
            plastic_stiffness_n_per_m: None,
        },
        load: Load {
            added_mass_kg: 3000.0,
            mode: LoadMode::Mass,
        },
        exciter: Exciter {
            freq_hz: 30.0,
            phase_rad: 0.0,
        },
    }
}
