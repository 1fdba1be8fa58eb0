//! Exporters: a command's results as the bytes of its files, each named, with no I/O (as
//! hyperfine's `export/`). A command builds every file it writes this way (its tables with
//! `csv`, its documents with [`json`], its pictures with the plots' `rendered`) and hands the
//! list to [`OutputDir::write_files`](crate::output::OutputDir::write_files), the one place that
//! writes them (atomically, and all or none in an [`OutputSet`](crate::output::OutputSet)).
//! A table too long to hold as bytes (a whole recording's `forces.csv`) is the exception: it is
//! streamed through the same atomic writer.

use anyhow::Context as _;
use serde::Serialize;

/// One output file: its name in the command's output directory and its bytes.
pub(crate) type Exported = (String, Vec<u8>);

/// `bytes` as the file `name`.
pub(crate) fn file(name: &str, bytes: impl Into<Vec<u8>>) -> Exported {
    (name.to_string(), bytes.into())
}

/// `value` as the JSON file `name`: pretty-printed, with a final newline.
pub(crate) fn json<T: Serialize + ?Sized>(name: &str, value: &T) -> anyhow::Result<Exported> {
    let mut bytes =
        serde_json::to_vec_pretty(value).with_context(|| format!("encoding `{name}`"))?;
    bytes.push(b'\n');
    Ok((name.to_string(), bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_is_pretty_with_a_final_newline() {
        let (name, bytes) = json("a.json", &serde_json::json!({"k": [1, 2]})).unwrap();
        assert_eq!(name, "a.json");
        assert_eq!(
            String::from_utf8(bytes).unwrap(),
            "{\n  \"k\": [\n    1,\n    2\n  ]\n}\n"
        );
    }

    #[test]
    fn a_value_json_cannot_hold_is_an_error_naming_the_file() {
        // A map with non-string keys has no JSON form.
        let v = std::collections::BTreeMap::from([((1, 2), 3)]);
        let e = format!("{:#}", json("odd.json", &v).unwrap_err());
        assert!(e.starts_with("encoding `odd.json`"), "{e}");
    }
}
