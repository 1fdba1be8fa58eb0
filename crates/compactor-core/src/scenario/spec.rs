//! [`Spec`]: what names a scenario (a bundled name or a file), the rule every front end
//! follows. Reading the file is I/O, so it is not done here: `field_io::scenario::load` reads
//! a `Spec`.

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use thiserror::Error;

use super::bundled::bundled_text;

/// A scenario as a user names it: `frame1` (bundled) or `x.toml`, `./x`, `dir/x` (a file).
///
/// A text is a file when it looks like a path (it holds a path separator or ends in `.toml`);
/// otherwise it is the bundled scenario of that name, and a bare word that no bundled
/// scenario has is a file of that name in the working directory (its loader says when there
/// is none, [`is_bare_name`](Self::is_bare_name)).
///
/// ```
/// use compactor_core::scenario::Spec;
/// let s: Spec = "frame1".parse().unwrap();
/// assert_eq!(s, Spec::Bundled("frame1".to_string()));
/// assert!(matches!("frame1.toml".parse::<Spec>(), Ok(Spec::File(_))));
/// assert!(matches!("./frame1".parse::<Spec>(), Ok(Spec::File(_))));
/// assert_eq!("sc/x.toml".parse::<Spec>().unwrap().to_string(), "sc/x.toml");
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Spec {
    /// A scenario compiled into the crate ([`BUNDLED`](super::BUNDLED)), by name.
    Bundled(String),
    /// A scenario TOML file, by its path as given.
    File(PathBuf),
}

/// An empty scenario name.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error(
    "expected a bundled scenario name ({}) or the path of a scenario TOML file, not an empty text",
    super::bundled_names()
)]
pub struct SpecError;

impl Spec {
    /// The TOML text of a bundled scenario; `None` for a file.
    pub fn bundled_text(&self) -> Option<&'static str> {
        match self {
            Spec::Bundled(name) => bundled_text(name),
            Spec::File(_) => None,
        }
    }

    /// The file a file spec names; `None` for a bundled scenario.
    pub(crate) fn path(&self) -> Option<&Path> {
        match self {
            Spec::Bundled(_) => None,
            Spec::File(p) => Some(p),
        }
    }

    /// True for a file named by a bare word (no separator, no `.toml`): the text was taken for
    /// a bundled name first, so when there is no such file the word was likely a misspelt one.
    pub fn is_bare_name(&self) -> bool {
        self.path()
            .and_then(Path::to_str)
            .is_some_and(|p| !looks_like_path(p))
    }

    /// The scenario's origin in errors: the bundled name, or the path as given.
    pub fn origin(&self) -> String {
        self.to_string()
    }
}

/// A path separator of any platform this runs on, or the `.toml` ending.
fn looks_like_path(text: &str) -> bool {
    text.contains('/') || text.contains(std::path::MAIN_SEPARATOR) || text.ends_with(".toml")
}

impl FromStr for Spec {
    type Err = SpecError;

    fn from_str(text: &str) -> Result<Self, SpecError> {
        if text.is_empty() {
            return Err(SpecError);
        }
        if !looks_like_path(text) && bundled_text(text).is_some() {
            return Ok(Spec::Bundled(text.to_string()));
        }
        Ok(Spec::File(PathBuf::from(text)))
    }
}

impl fmt::Display for Spec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Spec::Bundled(name) => f.write_str(name),
            Spec::File(p) => write!(f, "{}", p.display()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_bundled_paths_are_files_and_both_print_as_given() {
        for name in ["frame1", "frame2", "frame3", "cone-example"] {
            let s: Spec = name.parse().unwrap();
            assert_eq!(s, Spec::Bundled(name.into()));
            assert!(s.bundled_text().is_some() && !s.is_bare_name());
            assert_eq!(s.to_string(), name);
        }
        for file in ["frame1.toml", "./frame1", "sc/x.toml", "/abs/frame2"] {
            let s: Spec = file.parse().unwrap();
            assert_eq!(s, Spec::File(file.into()), "{file}");
            assert_eq!(s.to_string(), file);
            assert!(!s.is_bare_name(), "{file}");
        }
        let s: Spec = "frame9".parse().unwrap();
        assert_eq!(s, Spec::File("frame9".into()));
        assert!(s.is_bare_name());
        assert!(""
            .parse::<Spec>()
            .unwrap_err()
            .to_string()
            .contains("frame1"));
    }
}
