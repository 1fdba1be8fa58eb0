//! Periodic orbits of the stroboscopic map: [`shooting`] closes one by Newton's method and gives
//! its Floquet multipliers; [`continuation`] follows it in frequency and locates its
//! bifurcations.

pub mod continuation;
pub mod shooting;
