//! Fixtures shared by field-io's integration tests: the layouts of synthetic recordings,
//! parsed, and the repository root. Each test file uses some of them.
#![allow(dead_code)]

use std::path::PathBuf;

use field_io::synth::{csv_layout_toml, mcap_layout_toml, SynthRecording};
use field_io::Layout;

/// The layout of `rec` as a DAQ CSV export named `file`, parsed with origin `origin`.
pub fn csv_layout(rec: &SynthRecording, file: &str, origin: &str) -> Layout {
    Layout::from_toml_str(&csv_layout_toml(rec, file), origin).unwrap()
}

/// The layout of `rec` as a ROS 2 MCAP log named `file`, parsed with origin `origin`.
pub fn mcap_layout(rec: &SynthRecording, file: &str, origin: &str) -> Layout {
    Layout::from_toml_str(&mcap_layout_toml(rec, file), origin).unwrap()
}

/// The repository's root (for `layouts/`, `../shared/field-samples`).
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}
