//! ODE integration: the [`System`] trait and the [`Dopri5`] solver.

mod dopri5;
mod system;
pub mod tableau;

pub use dopri5::{Dopri5, SolverError, Stats, StepResult, Tolerances};
pub use system::{EventAction, System, MAX_EVENTS, MAX_EVENT_SAMPLES};
