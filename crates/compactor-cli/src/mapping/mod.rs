//! The map domain that `map`, `merge`, `map --dry-run` and `map.html` share, importing no
//! command: what a map is ([`plan`]: its cells from flags or a journal, and the checks before
//! it runs), what its output directory holds ([`dir`]: resume or start, another map refused),
//! its files ([`files`]), its refined boundaries ([`refine`]), what it says when done
//! ([`summary`]) and the unit-slip hints of its axes ([`hints`]). The journal itself is
//! [`crate::journal`].

pub mod dir;
pub mod files;
pub mod hints;
pub mod plan;
pub mod refine;
pub mod summary;
