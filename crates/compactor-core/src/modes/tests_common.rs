//! Cells the stages' unit tests share.

use super::stepping::Stepping;
use super::transient::run_transient;
use super::ClassifyOptions;
use crate::ode::Tolerances;
use crate::scenario::params::ModelParams;
use crate::simulate::Simulation;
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

/// [`linear_contact`] after its transient run without Newton (no shooting attempts), which must
/// end with no orbit: where the stages after the transient start.
pub(super) fn linear_contact_after_transient() -> (Simulation, Stepping, ClassifyOptions) {
    let mut sim = Simulation::new(&linear_contact(), Tolerances::default()).unwrap();
    let opts = ClassifyOptions {
        max_shooting_attempts: 0,
        ..ClassifyOptions::default()
    };
    let mut st = Stepping::new(&sim, &opts);
    assert!(run_transient(&mut sim, &mut st, &opts).unwrap().is_none());
    (sim, st, opts)
}
