//! ODE integration: the [`System`] trait, the [`Dopri5`] solver and its [`Tolerances`].

mod dopri5;
mod system;
pub(crate) mod tableau;
mod tolerances;

pub use dopri5::{Dopri5, SolverError, Stats, StepResult};
pub use system::{EventAction, Forcing, SpeedHooks, System, MAX_EVENTS};
pub use tolerances::Tolerances;
