//! # compactor-core
//!
//! Vibratory plate compactors on elastic-plastic soil: the model of [`docs::model`] (equations,
//! soil law, events, modes, integrator), an adaptive Dormand–Prince 5(4) integrator with dense output and event
//! location, steady-state operating-mode classification and mode maps. No I/O: nothing here
//! reads files or prints.
//!
//! ## Brief overview
//!
//! | module | main types | what for |
//! |---|---|---|
//! | [`params`], [`scenario`], [`cone`] | [`ModelParams`], [`Scenario`], [`cone::ConeSoil`] | inputs: machine, soil, load, exciter; TOML scenarios; soil springs from soil properties |
//! | [`ode`] | [`ode::System`], [`ode::Dopri5`], [`ode::Tolerances`] | the integrator and the trait a hybrid system implements |
//! | [`model`] | [`model::PlateModel`], [`model::Phase`], [`model::EventKind`], [`model::PlateState`] | the plate–soil system: phases L/U/F, four events |
//! | [`simulate`] | [`simulate::Simulation`], [`simulate::Observer`], [`simulate::Recorder`], [`simulate::PeriodStats`], [`simulate::Stroboscope`] | runs and what they record |
//! | [`modes`] | [`modes::Mode`], [`modes::classify`], [`modes::Classification`] | operating modes of a steady state or a force signal |
//! | [`shooting`] | [`shooting::shoot`], [`shooting::PeriodicOrbit`], [`shooting::Multiplier`] | periodic orbits by Newton's method on the stroboscopic map; Floquet multipliers |
//! | [`map`] | [`map::MapSpec`], [`map::CellBuilder`], [`map::bifurcation`] | grids of cells in parallel, sweeps with continuation |
//! | [`compare`], [`fit`] | [`compare::FieldWindow`], [`compare::compare`], [`fit::fit`] | the model against a measured window; soil parameters from it |
//! | [`optimize`] | [`optimize::OptimizeSpec`], [`optimize::optimize`], [`optimize::OptimizeResult`] | the best safe operating point (frequency, load) by a coarse pass and hill climbs |
//! | [`series`] | [`TimeSeries`] | sampled signals, simulated or measured |
//! | [`ccc`] | [`ccc::compute`], [`ccc::CccValues`], [`ccc::classify_with_values`] | compaction values CMV, RMV, `k_B`, Omega of a window or a steady state, each with why it is not meaningful |
//!
//! ## Example
//!
//! ```
//! use compactor_core::{modes::{classify, ClassifyOptions, Mode}, ode::Tolerances, Scenario};
//!
//! // Frame 3 of the paper (35 Hz) with a 1000 kg hold-down: one impact per exciter period.
//! let s = Scenario::bundled_with_overrides("frame3", &["m_a=1000".into()]).unwrap();
//! let c = classify(&s.params, Tolerances::default(), &ClassifyOptions::default());
//! assert_eq!(c.mode, Mode::PeriodicLossOfContact);
//! assert_eq!(c.period, Some(1));
//! println!("peak soil force {:.0} kN", c.peak_force_n / 1e3);
//! ```

#![warn(missing_docs)]

mod angle;
pub mod ccc;
pub mod docs;
pub mod field;
pub mod map;
pub mod model;
pub mod modes;
pub mod ode;
pub mod optimize;
pub mod orbits;
pub mod scenario;
pub mod serde_float;
pub mod series;
pub mod simulate;

// The modules' paths from before the folders, kept for every user who writes them.
pub use field::{compare, fit};
pub use map::boundaries;
pub use orbits::{continuation, shooting};
pub use scenario::{cone, params};

pub use params::{Exciter, Load, LoadMode, Machine, ModelParams, ParamError, Soil, GRAVITY_M_S2};
pub use scenario::{Scenario, ScenarioError};
pub use series::{Channel, SeriesError, TimeSeries};
