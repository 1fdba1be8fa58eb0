//! The `scenario_toml` fuzz target's code (`fuzz/fuzz_targets/scenario_toml.rs`, `fuzz/run.sh`)
//! on its seeds. A crash the fuzzer finds is kept here as a test named after the case: its input
//! through [`run`] (TOML text before the first NUL byte, one `key=value` override a line after
//! it), which must be refused with an error, not a panic.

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
