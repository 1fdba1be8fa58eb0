//! compactor-core's integration tests: compaction values and their calibration curve, the paper's findings, Table 1, periodic orbits, the optimiser, the golden map, a map's boundaries, force-signal classification, fuzz regressions, transient chaos.
//!
//! One test binary for the files below (each was its own binary: one link of the crate and
//! its dependencies per file). `cargo test -p CRATE --test suite FILE::` runs one of them.

mod boundaries;
mod calibration;
mod ccc;
mod ccc_map;
mod force_signal;
mod fuzz_regressions;
mod golden_map;
mod optimize;
mod paper;
mod rocking;
mod rocking_modes;
mod shooting;
mod table1;
mod transient_chaos;
