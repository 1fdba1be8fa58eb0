//! The scenario parser on arbitrary bytes: the part before the first NUL byte is the TOML text
//! (lossy UTF-8), each line after it a `key=value` override. A scenario that parses is validated
//! again and its model built and put at rest (`PlateModel::new`, `equilibrium`); nothing is
//! simulated (far too slow for fuzzing). Errors are fine, panics are not.
#![no_main]

use compactor_core::model::PlateModel;
use compactor_core::Scenario;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let (text, rest) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], Some(&data[i + 1..])),
        None => (data, None),
    };
    let text = String::from_utf8_lossy(text);
    let result = match rest {
        None => Scenario::from_toml_str(&text, "fuzz.toml"),
        Some(rest) => {
            let overrides: Vec<String> = String::from_utf8_lossy(rest)
                .lines()
                .map(str::to_string)
                .collect();
            Scenario::from_toml_str_with_overrides(&text, "fuzz.toml", &overrides)
        }
    };
    if let Ok(s) = result {
        let _ = s.params.validate();
        let _ = PlateModel::new(&s.params).equilibrium();
    }
});
