//! The CLI's integration tests: the binary as a user runs it, its files and reports.
//!
//! One test binary for the files below (each was its own binary: one link of the crate and
//! its dependencies per file). `cargo test -p CRATE --test suite FILE::` runs one of them.

// The shared helpers stay at tests/common/ (a directory, so cargo does not take them for a test
// binary of their own); every module below uses them instead of copies of its own.
#[path = "../common/mod.rs"]
mod common;

mod boundaries;
mod bounds;
mod calibrate;
mod cli;
mod cluster;
mod commands;
mod compare_fit;
mod field_audit;
mod files;
mod html;
mod inputs;
mod journal_fuzz;
mod map;
mod messages;
mod optimize;
mod pictures;
mod pipes;
mod readme;
mod reports;
mod rocking_field;
mod shell;
mod special_files;
mod stdout_errors;
mod synth;
mod terminal;
mod writers;
