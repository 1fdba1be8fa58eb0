//! The workspace's integration tests against closed forms, energy balance, events, golden
//! outputs and properties: one test binary for the files below (each was its own binary: one
//! link of compactor-core and the helpers per file). `cargo test -p compactor-tests --test suite
//! FILE::` runs one of them.
//!
//! `tests/alloc.rs` stays a binary of its own: it installs a counting global allocator, which
//! would count the allocations of every other test in the same process.

mod energy;
mod events;
mod golden;
mod physics;
mod properties;
