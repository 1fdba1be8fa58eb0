//! # compactor-core
//!
//! Vibratory plate compactors on elastic-plastic soil: the model of [`docs::model`] (equations,
//! soil law, events, modes, integrator), an adaptive Dormand–Prince 5(4) integrator with dense
//! output and event location, steady-state operating-mode classification and mode maps. No I/O:
//! nothing here reads files or prints.
//!
//! ## Brief overview
//!
//! The modules in the order data flows through them: a scenario's parameters drive the model,
//! which the integrator runs; a simulation runs it period by period for its observers; the
//! orbits and the classifier read the runs; maps, the field comparison and the optimiser
//! classify many cells.
//!
//! | module | main types | what for |
//! |---|---|---|
//! | [`scenario`] ([`params`], [`cone`]) | [`Scenario`], [`ModelParams`], [`cone::ConeSoil`] | inputs: TOML scenarios and their overrides, bundled scenarios; machine, soil, load, exciter; soil springs from soil properties |
//! | [`model`] | [`model::PlateModel`], [`model::Phase`], [`model::EventKind`], [`model::PlateState`] | the plate–soil system: phases L/U/F, four events |
//! | [`model::rocking`] | [`model::rocking::RockingModel`], [`model::rocking::RockingGeometry`], [`model::rocking::RockingRun`] | the plate that also pitches: two contact edges, each with its own phase and events |
//! | [`ode`] | [`ode::System`], [`ode::Dopri5`], [`ode::Tolerances`] | the integrator (step-size control, dense output, event location) and the trait a hybrid system implements |
//! | [`simulate`] | [`simulate::Simulation`], [`simulate::Observer`], [`simulate::Recorder`], [`simulate::PeriodStats`], [`simulate::Stroboscope`] | runs and what they record |
//! | `orbits` ([`shooting`], [`continuation`]) | [`shooting::shoot`], [`shooting::PeriodicOrbit`], [`continuation::follow_attractors`] | periodic orbits by Newton's method on the stroboscopic map, Floquet multipliers; orbits continued in frequency, their bifurcations |
//! | [`modes`] | [`modes::Mode`], [`modes::classify`], [`modes::SteadyState`] | operating modes of a steady state or a force signal |
//! | [`map`] ([`boundaries`]) | [`map::MapSpec`], [`map::CellBuilder`], [`map::BifurcationSpec`], [`boundaries::refine`] | grids of cells in parallel, sweeps with continuation, mode boundaries refined |
//! | `field` ([`compare`], [`fit`]) | [`compare::FieldWindow`], [`compare::compare`], [`fit::fit`] | the model against a measured window; soil parameters from it |
//! | [`optimize`] | [`optimize::OptimizeSpec`], [`optimize::optimize`], [`optimize::OptimizeResult`] | the best safe operating point (frequency, load) by a coarse pass and hill climbs |
//! | [`ccc`] | [`ccc::compute`], [`ccc::CccValues`], [`ccc::classify_with_values`] | compaction values CMV, RMV, `k_B`, Omega of a window or a steady state, each with why it is not meaningful |
//! | [`series`] | [`TimeSeries`] | sampled signals, simulated or measured |
//!
//! The modules in parentheses live inside the folder before them and are re-exported at the
//! root as well (`compactor_core::params`, `compactor_core::shooting`, ...); `orbits` and `field`
//! are folders only, their modules public at the root.
//!
//! ## Example
//!
//! ```
//! use compactor_core::{modes::{classify, ClassifyOptions, Mode}, ode::Tolerances, Scenario};
//!
//! // Frame 3 of the paper (35 Hz) with a 1000 kg hold-down: one impact per exciter period.
//! let s = Scenario::bundled("frame3")?.with([("m_a", 1000.0)])?;
//! let c = classify(&s.params, Tolerances::default(), &ClassifyOptions::default())?;
//! assert_eq!(c.mode, Mode::PeriodicLossOfContact);
//! assert_eq!(c.period, Some(1));
//! println!("peak soil force {:.0} kN", c.peak_force_n / 1e3);
//!
//! // One more key varied: the same scenario on a stiffer soil, nothing parsed again.
//! let stiff = s.with([("k_e", 8e7)])?;
//! assert_eq!(stiff.params.soil.stiffness_n_per_m, 8e7);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]
#![warn(unreachable_pub)]

mod angle;
pub mod ccc;
pub mod docs;
mod field;
pub mod map;
pub mod model;
pub mod modes;
mod names;
pub mod ode;
pub mod optimize;
mod orbits;
mod progress;
pub mod scenario;
mod serde_float;
pub mod series;
pub mod simulate;

// The modules inside the folders at the paths they had at the root, which users write.
pub use field::{compare, fit};
pub use map::boundaries;
pub use orbits::{continuation, shooting};
pub use scenario::{cone, params};

pub use names::UnknownName;
pub use params::{Exciter, Load, LoadMode, Machine, ModelParams, ParamError, Soil, GRAVITY_M_S2};
pub use progress::Progress;
pub use scenario::{Scenario, ScenarioError};
pub use series::{Channel, SeriesError, TimeSeries};
