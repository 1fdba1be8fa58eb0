//! The map domain that `map`, `merge`, `map --dry-run` and `map.html` share, importing no
//! command: what a map is ([`plan`]: its cells from flags or a journal, and the checks before
//! it runs), how it is computed ([`run`]: the checked plan of a run, its journal and cells), what its output directory holds ([`dir`]: resume or start, another map refused),
//! its files ([`files`]), its refined boundaries ([`refine`]), what it says when done
//! ([`summary`]) and the unit-slip hints of its axes ([`hints`]). The journal itself is
//! [`crate::journal`].

pub(crate) mod dir;
pub(crate) mod files;
pub(crate) mod hints;
pub(crate) mod plan;
pub(crate) mod refine;
pub(crate) mod run;
pub(crate) mod summary;
