//! The map journal reader (`compactor_cli::journal::parse_bytes`, what `read` does after opening
//! the file) on arbitrary bytes. Errors are fine, panics are not.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = compactor_cli::journal::parse_bytes(data, Path::new("fuzz.jsonl"));
});
