//! Every crash the `scenario_toml` fuzz target (`fuzz/fuzz_targets/scenario_toml.rs`,
//! `fuzz/run.sh`) found, kept as a regression test: each input in `tests/data/fuzz/` is split as
//! the target splits it (TOML text before the first NUL byte, one `key=value` override a line
//! after it) and must be refused with an error, not a panic.

use std::path::PathBuf;

use compactor_core::model::PlateModel;
use compactor_core::{Scenario, ScenarioError};

/// What the fuzz target runs.
fn run(data: &[u8]) -> Result<Scenario, ScenarioError> {
    let (text, rest) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], Some(&data[i + 1..])),
        None => (data, None),
    };
    let text = String::from_utf8_lossy(text);
    let s = match rest {
        None => Scenario::from_toml_str(&text, "fuzz.toml"),
        Some(rest) => {
            let overrides: Vec<String> = String::from_utf8_lossy(rest)
                .lines()
                .map(str::to_string)
                .collect();
            Scenario::from_toml_str_with_overrides(&text, "fuzz.toml", &overrides)
        }
    }?;
    s.params.validate().unwrap();
    let _ = PlateModel::new(&s.params).equilibrium();
    Ok(s)
}

#[test]
fn every_kept_reproducer_is_an_error_not_a_panic() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().is_some_and(|n| n != ".gitkeep"))
        .collect();
    files.sort();
    for p in files {
        let e = run(&std::fs::read(&p).unwrap()).unwrap_err();
        println!("{}: {e}", p.display());
    }
}

#[test]
fn the_bundled_scenarios_and_their_override_seeds_pass_the_target() {
    // The seeds `fuzz/run.sh` writes: each bundled scenario, alone and with overrides.
    for (name, text) in compactor_core::scenario::BUNDLED {
        run(text.as_bytes()).unwrap_or_else(|e| panic!("{name}: {e}"));
        let mut b = text.as_bytes().to_vec();
        b.extend_from_slice(b"\0f=54\nm_a=250\nk_p=inf\nload.mode=force\n");
        let s = run(&b).unwrap_or_else(|e| panic!("{name} with overrides: {e}"));
        assert_eq!(s.params.exciter.freq_hz, 54.0);
    }
}
