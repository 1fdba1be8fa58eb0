//! Recordings and their layouts written to disk, each atomically.

use std::io::{Cursor, Write};
use std::path::{Path, PathBuf};

use crate::atomic::AtomicWriteError;

use super::*;

/// What a writer wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Written {
    /// The recording.
    pub recording: PathBuf,
    /// Its layout file.
    pub layout: PathBuf,
    /// Size of the recording, bytes.
    pub bytes: u64,
}

/// The layout path that goes with a recording: the same stem, `.toml`.
pub fn layout_path_for(recording: &Path) -> Result<PathBuf, SynthError> {
    let layout = recording.with_extension("toml");
    if layout == recording {
        return Err(invalid(
            "output",
            recording.display(),
            "a recording path not ending in .toml (the layout is written beside it as .toml)",
        ));
    }
    Ok(layout)
}

/// Writes `path` atomically (field-io's one writer, [`crate::atomic`]) through `fill`; returns
/// the file's size in bytes. Errors name `path`.
pub(super) fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> Result<(), SynthError>,
) -> Result<u64, SynthError> {
    let io = |source: std::io::Error| SynthError::Io {
        path: path.display().to_string(),
        source: source.into(),
    };
    crate::atomic::write_atomic(path, fill).map_err(|e| match e {
        AtomicWriteError::NotAFile { .. } => invalid("output", path.display(), "a file path"),
        AtomicWriteError::Directory { .. } => {
            invalid("output", path.display(), "a file path, not a directory")
        }
        AtomicWriteError::Resolve { source, .. }
        | AtomicWriteError::Open { source, .. }
        | AtomicWriteError::Create { source, .. }
        | AtomicWriteError::Io(source) => io(source),
        AtomicWriteError::Write(e) => rename_errors(path, e),
    })
}

pub(super) fn rename_errors(path: &Path, e: SynthError) -> SynthError {
    match e {
        SynthError::Io { source, .. } => SynthError::Io {
            path: path.display().to_string(),
            source,
        },
        SynthError::Mcap { message, .. } => SynthError::Mcap {
            path: path.display().to_string(),
            message,
        },
        other => other,
    }
}

pub(super) fn file_label(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default()
}

/// Writes the DAQ CSV export and its layout (`<stem>.toml`), each atomically.
pub fn write_csv(rec: &SynthRecording, path: impl AsRef<Path>) -> Result<Written, SynthError> {
    let path = path.as_ref();
    let layout = layout_path_for(path)?;
    let bytes = write_atomic(path, |w| write_csv_to(rec, w))?;
    let text = csv_layout_toml(rec, &file_label(path));
    write_atomic(&layout, |w| write_all(w, text.as_bytes()))?;
    Ok(Written {
        recording: path.to_path_buf(),
        layout,
        bytes,
    })
}

/// Writes the ROS 2 MCAP log and its layout (`<stem>.toml`), each atomically.
pub fn write_mcap(rec: &SynthRecording, path: impl AsRef<Path>) -> Result<Written, SynthError> {
    let path = path.as_ref();
    let layout = layout_path_for(path)?;
    // The MCAP writer seeks: build it in memory, then write it out.
    let bytes = write_mcap_to(rec, Cursor::new(Vec::new()))?.into_inner();
    let size = write_atomic(path, |w| write_all(w, &bytes))?;
    let text = mcap_layout_toml(rec, &file_label(path));
    write_atomic(&layout, |w| write_all(w, text.as_bytes()))?;
    Ok(Written {
        recording: path.to_path_buf(),
        layout,
        bytes: size,
    })
}

/// `bytes` into `w`; the error's path is set by [`write_atomic`].
pub(super) fn write_all(w: &mut dyn Write, bytes: &[u8]) -> Result<(), SynthError> {
    w.write_all(bytes).map_err(|e| SynthError::Io {
        path: String::new(),
        source: e.into(),
    })
}
