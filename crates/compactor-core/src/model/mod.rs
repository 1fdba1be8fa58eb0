//! The plate–soil hybrid system the integrator runs: today the vertical model of [`vertical`]
//! (two masses on elastic-plastic soil, phases L/U/F, four events), whose items are re-exported
//! here.

pub mod vertical;

pub use vertical::{
    idx, reduce_angle_rad, EventKind, Phase, PlateModel, PlateState, State, RATE_DEADBAND,
    STATE_LEN,
};
