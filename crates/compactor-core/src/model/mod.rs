//! The plate–soil hybrid systems the integrator runs: the vertical model of `vertical` (two
//! masses on elastic-plastic soil, phases L/U/F, four events), whose items are re-exported here,
//! and the [`rocking`] plate beside it (heave and pitch, two contact edges).

pub(crate) mod hybrid;
pub mod rocking;
pub(crate) mod vertical;

pub use hybrid::{
    Column, Components, ForceExtremum, HybridModel, Observation, Stretch, Transition,
};

pub use vertical::{idx, EventKind, Phase, PlateModel, PlateState, State, STATE_LEN};
pub(crate) use vertical::{reduce_angle_rad, RATE_DEADBAND, REDUCED_LEN};
