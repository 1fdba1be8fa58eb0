//! The CLI's integration tests: the binary as a user runs it, its files and reports.
//!
//! One test binary for the files below (each was its own binary: one link of the crate and
//! its dependencies per file). `cargo test -p CRATE --test suite FILE::` runs one of them.

// The shared helpers stay at tests/common/, where a test file of its own finds them too.
#[path = "../common/mod.rs"]
mod common;

mod boundaries;
mod cli;
mod commands;
mod compare_fit;
mod files;
mod journal_fuzz;
mod map;
mod optimize;
mod reports;
mod synth;
