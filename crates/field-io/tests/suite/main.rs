//! field-io's integration tests: compaction values, readers, damaged files, windows, the synthesiser, the whole sensor chain (bounded_memory.rs stays a binary of its own: it counts the allocations of the whole process).
//!
//! One test binary for the files below (each was its own binary: one link of the crate and
//! its dependencies per file). `cargo test -p CRATE --test suite FILE::` runs one of them.

// The shared helpers stay at tests/common/, where a test file of its own finds them too.
#[path = "../common/mod.rs"]
mod common;

mod ccc;
mod damaged;
mod fit;
mod fuzz_regressions;
mod independent_cdr;
mod readers;
mod rocking;
mod roundtrip;
mod samples;
mod synth;
mod synthetic;
mod window;
