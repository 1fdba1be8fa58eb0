//! What a whole read of a recording will hold, said before it is read ([`whole_read`]): the
//! rows (CSV) or messages per signal (MCAP), extrapolated from the first bytes of the file, and
//! the peak heap that [`crate::open`], [`Recording::forces`] and [`crate::mode_timeline`] reach
//! over them. A command can say how much memory it will take before it starts, and refuse what
//! would not fit.
//!
//! The model follows the stages of a whole read, with `A` samples on the common time axis, `S`
//! samples read over all `C` signals (`S = C A` for CSV):
//!
//! - reading: 8 bytes per value and (MCAP) 8 per sample time, twice that while an MCAP log's
//!   samples are gathered (their vectors grow by doubling), and [`MCAP_READ_BYTES`] for its
//!   chunks; a CSV export's columns are reserved from the estimate and share one time axis;
//! - the common axis: its times and the signals moved or interpolated onto it;
//! - the forces: the recording (`8 (C + 1) A`) and [`FORCES_BYTES_PER_SAMPLE`] plus 8 per plate
//!   and frame accelerometer per sample of the axis (the forces' ten signals and their time,
//!   the angle track, the calibration's filtered signals, the plane fit's inputs).
//!
//! `tests/bounded_memory.rs` checks the model against the peak of a counting allocator.
//!
//! [`Recording::forces`]: crate::Recording::forces

use std::io::Read;
use std::path::Path;

use crate::layout::{Layout, Part, SourceKind};
use crate::Error;

/// Bytes at the start of a CSV export whose lines give the mean length of a row.
pub const CSV_PREFIX_BYTES: u64 = 256 << 10;

/// Bytes at the start of an MCAP log whose messages are counted (more when they hold none: a
/// log with chunks larger than this).
pub const MCAP_PREFIX_BYTES: u64 = 8 << 20;

/// Heap per sample of the common axis that the forces add to the recording besides 8 per
/// accelerometer, bytes: their ten signals and the time (88) and the ring-offset calibration's
/// three low-passed signals and their band while it runs (a DAQ export with five accelerometers
/// measured 129 in all: `tests/bounded_memory.rs`), with room to spare.
pub const FORCES_BYTES_PER_SAMPLE: u64 = 120;

/// Heap an MCAP read holds besides its samples, bytes: a decompressed chunk (the ROS 2 logger
/// writes chunks of 1 MiB) and the decompressor's state.
pub const MCAP_READ_BYTES: u64 = 2 << 20;

/// What a whole read of a recording holds ([`whole_read`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ReadEstimate {
    /// The file's size, bytes.
    pub file_bytes: u64,
    /// Bytes of the file the estimate looked at (all of it for a small file).
    pub looked_at_bytes: u64,
    /// Samples on the common time axis (CSV: data rows), estimated.
    pub samples: u64,
    /// Signals the layout reads.
    pub signals: usize,
    /// Peak heap of the read, its forces and its mode timeline, bytes (an upper estimate).
    pub heap_bytes: u64,
}

impl ReadEstimate {
    /// True when the figures are extrapolated from the file's first bytes.
    pub fn extrapolated(&self) -> bool {
        self.looked_at_bytes < self.file_bytes
    }
}

/// Estimates what reading all of `path` with `layout` (and computing its forces) holds, from
/// its size and its first bytes ([`CSV_PREFIX_BYTES`], [`MCAP_PREFIX_BYTES`]): cheap enough to
/// run before every whole read. Fails as the reader would on a file that cannot be opened.
pub fn whole_read(path: impl AsRef<Path>, layout: &Layout) -> Result<ReadEstimate, Error> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let plane_and_frame = (layout.accelerometers_on(Part::Plate).count()
        + layout.accelerometers_on(Part::Frame).count()) as u64;
    let (file_bytes, looked_at_bytes, per_signal, mcap) = match layout.source {
        SourceKind::Csv => {
            let io = |e: std::io::Error| crate::csv::CsvError::Io {
                file: file.clone(),
                source: e.into(),
            };
            let size = std::fs::metadata(path).map_err(io)?.len();
            let (rows, looked) = csv_rows(path).map_err(io)?;
            let signals = crate::mcap::signal_count(layout);
            (size, looked, vec![rows; signals], false)
        }
        SourceKind::Mcap => {
            let reader = crate::mcap::McapReader::open(path)?;
            let data: &[u8] = reader.bytes.as_ref();
            let size = data.len() as u64;
            let mut prefix = MCAP_PREFIX_BYTES;
            let (counts, covered) = loop {
                let end = usize::try_from(prefix.min(size)).unwrap_or(data.len());
                let (counts, covered) = crate::mcap::count_samples(&data[..end], &file, layout)?;
                if end == data.len() || counts.iter().any(|&c| c > 0) {
                    break (counts, covered);
                }
                prefix *= 4;
            };
            let scale = |c: u64| {
                if covered >= size || covered == 0 {
                    c
                } else {
                    (c as u128 * size as u128).div_ceil(covered as u128) as u64
                }
            };
            let looked = if covered >= size { size } else { covered };
            (size, looked, counts.into_iter().map(scale).collect(), true)
        }
    };
    let samples = per_signal.iter().copied().max().unwrap_or(0);
    Ok(ReadEstimate {
        file_bytes,
        looked_at_bytes,
        samples,
        signals: per_signal.len(),
        heap_bytes: heap_bytes(&per_signal, samples, plane_and_frame, mcap),
    })
}

/// The model of the module docs: the largest of the stages' heaps, bytes.
fn heap_bytes(per_signal: &[u64], axis: u64, plane_and_frame: u64, mcap: bool) -> u64 {
    let s: u64 = per_signal.iter().sum();
    let c = per_signal.len() as u64;
    let largest = per_signal.iter().copied().max().unwrap_or(0);
    let (read, assemble) = if mcap {
        // (time, value) pairs that grow by doubling, then the signals built from them, and a
        // decompressed chunk.
        let read = 16 * (2 * s + largest) + MCAP_READ_BYTES;
        // The signals as read, the axis and its grid, the series filled, one signal's times.
        let assemble = 16 * s + 8 * axis * (c + 2) + 8 * largest;
        (read, assemble)
    } else {
        // The columns, reserved a little above the estimate, and the time axis twice while it
        // becomes the shared one; then the series' time axis beside the columns it takes over.
        let read = (8 * s + 8 * axis) * 21 / 20 + 8 * axis;
        let assemble = 8 * s + 16 * axis;
        (read, assemble)
    };
    let forces = 8 * axis * (c + 1) + axis * (FORCES_BYTES_PER_SAMPLE + 8 * plane_and_frame);
    read.max(assemble).max(forces)
}

/// Data rows of the CSV export at `path`, and the bytes looked at: the lines of its first
/// [`CSV_PREFIX_BYTES`] after the first three (header rows) give the mean length of a row, and
/// the file's size the rows. Exact (header lines counted as rows) when the file is that small.
pub(crate) fn csv_rows(path: &Path) -> std::io::Result<(u64, u64)> {
    let size = std::fs::metadata(path)?.len();
    let mut input = std::fs::File::open(path)?.take(CSV_PREFIX_BYTES);
    let mut buf = [0u8; 8192];
    // Line ends seen, the offset after the third, the offset after the last; bytes read.
    let (mut lines, mut after_head, mut after_last, mut read) = (0u64, 0u64, 0u64, 0u64);
    let mut last_byte = b'\n';
    loop {
        let n = input.read(&mut buf)?;
        if n == 0 {
            break;
        }
        for (i, &b) in buf[..n].iter().enumerate() {
            if b == b'\n' {
                lines += 1;
                after_last = read + i as u64 + 1;
                if lines == 3 {
                    after_head = after_last;
                }
            }
        }
        last_byte = buf[n - 1];
        read += n as u64;
    }
    if read >= size {
        return Ok((lines + u64::from(last_byte != b'\n' && read > 0), size));
    }
    let rows = if lines > 3 {
        let per_row = (after_last - after_head) as u128;
        3 + ((size - after_head) as u128 * (lines - 3) as u128).div_ceil(per_row) as u64
    } else {
        // Lines longer than the prefix: one row per prefix at least.
        size.div_ceil(read.max(1))
    };
    Ok((rows, read))
}
