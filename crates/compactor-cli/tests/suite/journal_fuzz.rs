//! The map journal reader under the `journal` fuzz target (`fuzz/fuzz_targets/journal.rs`): the
//! fuzzer's seed journal (`tests/data/journal/tiny.jsonl`, which `fuzz/run.sh` copies to
//! `fuzz/seeds/journal/`) must stay one the reader accepts. A crash the fuzzer finds is kept
//! here as a test named after the case, asserting `journal::parse_bytes` returns an error.

use std::path::{Path, PathBuf};

use compactor_cli::journal;

fn data(sub: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(sub)
}

/// The seed: `compactor map --freq 51,52 --load 350 --out DIR`'s `journal.jsonl` (2 cells).
#[test]
fn the_fuzz_seed_journal_is_read() {
    let path = data("journal/tiny.jsonl");
    let kept = std::fs::read(&path).unwrap();
    let j = journal::parse_bytes(&kept, Path::new("tiny.jsonl")).unwrap_or_else(|e| {
        panic!(
            "{e:#}: if the journal format changed, write the seed again with `compactor map \\
             --freq 51,52 --load 350 --out DIR` and copy DIR/journal.jsonl"
        )
    });
    assert_eq!((j.cells.len(), j.torn_tail), (2, false));
    assert_eq!(j.valid_len, kept.len() as u64);
    // The same as reading the file.
    let r = journal::read(&path).unwrap();
    assert_eq!((r.header, r.cells.len()), (j.header, 2));
}
