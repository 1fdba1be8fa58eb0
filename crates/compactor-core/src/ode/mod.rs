//! ODE integration: the [`System`] trait and the [`Dopri5`] solver.

mod approx;
mod dopri5;
mod system;
pub mod tableau;

pub(crate) use approx::{small_angle_sin_cos, SMALL_ANGLE_RAD};
pub use dopri5::{Dopri5, SolverError, Stats, StepResult, Tolerances};
pub use system::{EventAction, System, MAX_EVENTS, MAX_EVENT_SAMPLES, STAGE_TIMES};
