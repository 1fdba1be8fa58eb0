//! The model against a measured window: [`compare`] simulates with the measured inputs and
//! aligns the two; [`fit`] finds the soil parameters that reproduce the measurement, by the
//! least-squares method of the private `lsq`; `rocking` (re-exported by [`compare`]) does both on
//! the rocking model, with the measured pitch.

pub mod compare;
mod error;
pub mod fit;
mod lsq;
mod rocking;
