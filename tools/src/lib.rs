//! Developers' diagnostics of the compactor workspace, one binary per file in `src/bin/`
//! (`cargo run --release -p compactor-tools --bin NAME -- ARGS`; each file's first lines say
//! what it measures and its arguments). What a user of the libraries would write is in the
//! libraries' `examples/`.
