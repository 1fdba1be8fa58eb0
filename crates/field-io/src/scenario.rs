//! The one scenario loader: a [`Spec`] (a bundled name or a file, the core's rule) read into a
//! [`Scenario`]. The core parses; reading the file is this crate's, so the command line and
//! the Python package load a scenario the same way.
//!
//! ```
//! use compactor_core::scenario::Spec;
//! let spec: Spec = "frame1".parse()?;
//! let s = field_io::scenario::load(&spec)?.with([("m_a", 500.0)])?;
//! assert_eq!(s.params.load.added_mass_kg, 500.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::path::PathBuf;

use compactor_core::scenario::{bundled_names, Spec};
use compactor_core::{Scenario, ScenarioError};
use thiserror::Error;

/// Why a scenario could not be loaded.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum LoadError {
    /// A bare word that is neither a bundled name nor a file.
    #[error(
        "no bundled scenario `{name}` and no file of that name (bundled: {available}; for your \
         own file give its path, e.g. `./{name}.toml`)"
    )]
    Unknown {
        /// The word given.
        name: String,
        /// The bundled names, comma-separated.
        available: String,
    },
    /// The file cannot be read.
    #[error(
        "{}: cannot read the scenario file: {source} (give a bundled name: {available}, or the \
         path of a readable TOML file)", path.display()
    )]
    Read {
        /// The file, as given.
        path: PathBuf,
        /// The bundled names, comma-separated.
        available: String,
        /// The system's reason.
        #[source]
        source: std::io::Error,
    },
    /// The text is not a valid scenario: the core's error names the origin, the line and key.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
}

/// Reads the scenario `spec` names: a bundled one from the crate, a file from disk (its
/// origin in errors the path as given).
pub fn load(spec: &Spec) -> Result<Scenario, LoadError> {
    load_with(spec, &[])
}

/// As [`load`], with `--set` texts (`KEY=VALUE`) applied to the tree before it is checked, so
/// an override may complete or mend a file ([`Scenario::from_toml_str_with_overrides`]).
pub fn load_with(spec: &Spec, overrides: &[String]) -> Result<Scenario, LoadError> {
    let path = match spec {
        Spec::Bundled(name) => return Ok(Scenario::bundled_with_overrides(name, overrides)?),
        Spec::File(path) => path,
    };
    if spec.is_bare_name() && !path.is_file() {
        return Err(LoadError::Unknown {
            name: spec.to_string(),
            available: bundled_names(),
        });
    }
    let text = std::fs::read_to_string(path).map_err(|source| LoadError::Read {
        path: path.clone(),
        available: bundled_names(),
        source,
    })?;
    Ok(Scenario::from_toml_str_with_overrides(
        &text,
        &spec.origin(),
        overrides,
    )?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_names_files_and_bare_words_load_or_say_why_not() {
        let dir = std::env::temp_dir().join(format!("field-io-scenario-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let frame2 = compactor_core::scenario::bundled_text("frame2").unwrap();
        let path = dir.join("mine.toml");
        std::fs::write(&path, frame2.replace("\"frame2\"", "\"mine\"")).unwrap();
        let s = load(&Spec::File(path.clone())).unwrap();
        assert_eq!(
            (s.name.as_str(), s.origin()),
            ("mine", path.to_str().unwrap())
        );
        let bundled = load(&"frame2".parse().unwrap()).unwrap();
        assert_eq!(s.params, bundled.params);
        let e = load(&"frame9".parse().unwrap()).unwrap_err().to_string();
        assert!(
            e.starts_with("no bundled scenario `frame9` and no file")
                && e.contains("frame1, frame2"),
            "{e}"
        );
        let e = load(&Spec::File(dir.join("nope.toml")))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("nope.toml: cannot read the scenario file"),
            "{e}"
        );
        std::fs::write(&path, "name = \"x\"\n[machine]\nframe_mass_kg = -1\n").unwrap();
        let e = load(&Spec::File(path.clone())).unwrap_err().to_string();
        assert!(e.starts_with(path.to_str().unwrap()), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
