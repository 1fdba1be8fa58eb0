//! # field-io
//!
//! Field recordings of vibratory plate compactors (CSV exports from a DAQ, MCAP logs from a ROS 2
//! logger) into [`compactor_core::TimeSeries`], and the processing to exciter force, soil contact
//! force and plate orbits (formulas in `docs/field-io.md`).
//!
//! ## Brief overview
//!
//! - [`Layout`] (module [`layout`]): the sensor layout TOML: which column or topic is which
//!   sensor, units, positions, proximity angles, machine.
//! - [`Reader`]: the seam between file formats and processing, implemented by
//!   [`csv::CsvReader`] (streamed, one reused record) and [`mcap::McapReader`] (memory-mapped;
//!   ROS 2 CDR via [`cdr`], JSON).
//! - [`Recording`]: the signals in SI units on one uniform axis; [`open`] reads one,
//!   [`open_with`] only a time window of it ([`ReadOptions`]: memory bounded by the window).
//! - [`estimate::whole_read`]: the rows and the memory of a whole read, from the first bytes of
//!   the file, before reading it.
//! - [`survey`] (module [`inspect`]): what a file holds, in one streaming pass with memory for
//!   the signals' statistics only, with a layout or (CSV columns, MCAP topics) without one.
//! - [`Recording::clipping`], [`Recording::implausible`] (module [`plausible`]): samples at a
//!   sensor's range, beyond what a sensor or a plate can do, single-sample spikes; the
//!   processing leaves them out (as gaps).
//! - [`Recording::forces`] → [`Forces`]: frequency, angle, `F_ex`, `F_b`, accelerations;
//!   [`Recording::calibrate_offset`] → [`Calibration`] of the proximity ring;
//!   [`Recording::orbits`] → displacements of front, rear and centre.
//! - [`ccc_timeline`], [`ccc_window`] (module [`ccc`]): the compaction values CMV, RMV, `k_B`
//!   and Omega per window of the mode timeline, with the reasons a value is not meaningful.
//! - `synth` (the feature `synth`, off by default): synthetic recordings from the core simulator through a sensor model, written as
//!   a DAQ CSV or a ROS 2 MCAP with their layout files (tests, demos, fuzz seeds).
//!
//! ## Example
//!
//! A tiny CSV export, read with a layout and turned into accelerations:
//!
//! ```
//! use field_io::{Layout, Recording, Reader, csv::CsvReader};
//!
//! let layout = Layout::from_toml_str(r#"
//!     source = "csv"
//!     [csv]
//!     delimiter = ";"
//!     decimal = ","
//!     units_row = 2
//!     time_column = "t"
//!     [machine]
//!     scenario = "frame1"
//!     [[accelerometer]]
//!     name = "A"
//!     part = "plate"
//!     x_m = 0.3
//!     vertical = { column = "A" }
//!     [[accelerometer]]
//!     name = "B"
//!     part = "plate"
//!     x_m = -0.3
//!     y_m = 0.2
//!     vertical = { column = "B" }
//!     [[accelerometer]]
//!     name = "C"
//!     part = "plate"
//!     x_m = -0.3
//!     y_m = -0.2
//!     vertical = { column = "C" }
//!     [[accelerometer]]
//!     name = "F"
//!     part = "frame"
//!     x_m = 0.0
//!     vertical = { column = "F" }
//!     [proximity]
//!     offset_deg = 0.0
//!     sensors = [{ name = "P", angle_deg = 90.0, column = "P" }]
//! "#, "example.toml")?;
//! let text = "t;A;B;C;F;P\r\ns;g;g;g;g;V\r\n0,0;1,0;1,0;1,0;1,0;0,5\r\n0,5;1,5;;1,0;1,0;0,5\r\n";
//! let raw = CsvReader::new(text.as_bytes(), "example.csv").read(&layout)?;
//! let rec = Recording::assemble(raw, &layout, "example.csv")?;
//! assert_eq!(rec.series.time_s(), &[0.0, 0.5]);
//! let a = rec.series.values("A.up").unwrap();
//! assert!((a[1] - 1.5 * 9.80665).abs() < 1e-9);          // g -> m/s^2
//! assert!(rec.series.values("B.up").unwrap()[1].is_nan()); // empty cell -> gap
//! # Ok::<(), field_io::Error>(())
//! ```
//!
//! With a real file: `let rec = field_io::open("pass1.csv", &layout)?;` then
//! `rec.forces(&ForceOptions::default())?.series` holds `F_b`.

#![warn(missing_docs)]

pub mod atomic;
pub mod ccc;
pub mod cdr;
pub mod csv;
pub mod estimate;
pub mod exciter;
pub mod forces;
#[doc(hidden)]
pub mod fuzzing;
pub mod inspect;
pub mod layout;
pub mod mcap;
pub mod orbit;
mod plane;
pub mod plausible;
pub mod recording;
pub mod scenario;
pub mod signal;
#[cfg(feature = "synth")]
pub mod synth;
pub mod timeline;
mod truncation;
pub mod units;

use std::path::Path;

use thiserror::Error;

pub use ccc::{ccc_timeline, ccc_window, CccSignals, CccWindow};
pub use estimate::ReadEstimate;
pub use exciter::{AngleTrack, ExciterError, PulseEvent, PulseEventKind, Rotation};
pub use forces::{Calibration, ExciterReport, ForceOptions, Forces, LOWPASS_MIN_FACTOR};
pub use inspect::{sniff_kind, survey, Survey};
pub use layout::{Layout, LayoutError, SourceKind, CLIP_FRACTION};
pub use orbit::OrbitOptions;
pub use recording::{
    ChannelInfo, Clipped, Implausible, RawRecording, ReadOptions, Reader, Recording, TimeGap,
    Truncation, TruncationKind, DEFAULT_PAD_S,
};
pub use timeline::{mode_timeline, ModeWindow, TimelineOptions};

/// Anything that can go wrong in this crate.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Error {
    /// The layout file.
    #[error(transparent)]
    Layout(#[from] LayoutError),
    /// A CSV export (boxed: its variants carry the file, line and column).
    #[error(transparent)]
    Csv(Box<csv::CsvError>),
    /// An MCAP log (boxed, as above).
    #[error(transparent)]
    Mcap(Box<mcap::McapReadError>),
    /// The proximity pulses.
    #[error("{0}")]
    Exciter(#[from] ExciterError),
    /// Signals missing or not overlapping.
    #[error("{origin}: {why}")]
    NoData {
        /// Where the text came from (a file path or the name given).
        origin: String,
        /// Why there is nothing to work on, or why it cannot be done.
        why: String,
    },
    /// A processing option outside what the recording allows.
    #[error("{origin}: {option} = {value}: expected {expected}")]
    Option {
        /// Where the text came from (a file path or the name given).
        origin: String,
        /// The option.
        option: String,
        /// The value given.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// The time axis gives a sample rate or an exciter frequency no plate has (times in ms
    /// read as s, say), and the reconstruction then failed: `then` is why.
    #[error("{origin}: {scale}")]
    TimeScale {
        /// The recording.
        origin: String,
        /// What is off, and the likely unit slip.
        scale: plausible::TimeScale,
        /// The error the reconstruction ran into on that axis.
        #[source]
        then: Box<Error>,
    },
    /// The ring offset cannot be calibrated from this recording.
    #[error("{origin}: cannot calibrate the proximity ring offset: {why}")]
    Calibration {
        /// Where the text came from (a file path or the name given).
        origin: String,
        /// Why there is nothing to work on, or why it cannot be done.
        why: String,
    },
}

/// An operating-system I/O error, kept by this crate's errors as their `source()`. Shared
/// (`Arc`), so the errors stay `Clone`; two are equal when kind and text are.
#[derive(Debug, Clone)]
pub struct IoError(std::sync::Arc<std::io::Error>);

impl IoError {
    /// The operating system's error.
    pub fn get(&self) -> &std::io::Error {
        &self.0
    }

    /// Its kind (`NotFound`, `PermissionDenied`, ...).
    pub fn kind(&self) -> std::io::ErrorKind {
        self.0.kind()
    }
}

impl From<std::io::Error> for IoError {
    fn from(e: std::io::Error) -> Self {
        Self(std::sync::Arc::new(e))
    }
}

impl PartialEq for IoError {
    fn eq(&self, other: &Self) -> bool {
        self.kind() == other.kind() && self.0.to_string() == other.0.to_string()
    }
}

impl std::fmt::Display for IoError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

impl std::error::Error for IoError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&*self.0)
    }
}

impl From<csv::CsvError> for Error {
    fn from(e: csv::CsvError) -> Self {
        Error::Csv(Box::new(e))
    }
}

impl From<mcap::McapReadError> for Error {
    fn from(e: mcap::McapReadError) -> Self {
        Error::Mcap(Box::new(e))
    }
}

/// Reads a recording with `layout` (CSV or MCAP as the layout says) onto one uniform axis.
pub fn open(path: impl AsRef<Path>, layout: &Layout) -> Result<Recording, Error> {
    open_with(path, layout, &ReadOptions::default())
}

/// [`open`], keeping only the window of `opts` (and its padding): memory bounded by the window.
pub fn open_with(
    path: impl AsRef<Path>,
    layout: &Layout,
    opts: &ReadOptions,
) -> Result<Recording, Error> {
    let path = path.as_ref();
    let origin = path.display().to_string();
    let raw = match layout.source {
        SourceKind::Csv => csv::CsvReader::open(path)?.read_with(layout, opts)?,
        SourceKind::Mcap => mcap::McapReader::open(path)?.read_with(layout, opts)?,
    };
    Recording::assemble(raw, layout, &origin)
}
