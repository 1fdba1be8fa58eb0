//! Documentation pages rendered with the API docs (on docs.rs too).
//!
//! The text lives in the repository's `docs/` folder; the crate reaches it through
//! `crates/compactor-core/docs/`, a link that `cargo package` resolves into the packaged
//! crate, so the page survives publishing.

#[doc = include_str!("../docs/model.md")]
pub mod model {}
