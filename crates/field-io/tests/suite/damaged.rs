//! Damaged recordings: what the readers do with a file that is damaged (a flipped bit in an
//! MCAP chunk), cut short (a logger that lost power: an MCAP without its summary and with a torn
//! last chunk, a CSV cut mid-row), or that holds implausible samples.

use std::io::Cursor;

use compactor_core::Scenario;
use field_io::csv::CsvReader;
use field_io::mcap::McapReader;
use field_io::synth::{
    synthesize, write_csv_to, write_mcap_to_with, McapOptions, SensorModel, SynthRecording,
};
use field_io::{Layout, ReadOptions, Reader, Recording};

use crate::common::{csv_layout, mcap_layout};

fn synth(seconds: f64, model: &SensorModel) -> SynthRecording {
    let s = Scenario::bundled_with_overrides("frame1", &["m_a=250".into()]).unwrap();
    synthesize(&s.params, seconds, model, ()).unwrap()
}

/// An MCAP log of `rec` with small chunks (several per second), zstd or not.
fn mcap_bytes(rec: &SynthRecording, zstd: bool) -> Vec<u8> {
    let opts = McapOptions {
        zstd,
        chunk_bytes: 64 << 10,
    };
    write_mcap_to_with(rec, Cursor::new(Vec::new()), &opts)
        .unwrap()
        .into_inner()
}

/// Byte offsets of the top-level chunk records (opcode 0x06), read the simple way.
fn chunk_offsets(b: &[u8]) -> Vec<usize> {
    let mut out = Vec::new();
    let mut pos = 8;
    while pos + 9 <= b.len() {
        let op = b[pos];
        let len = u64::from_le_bytes(b[pos + 1..pos + 9].try_into().unwrap()) as usize;
        if op == 0x06 {
            out.push(pos);
        }
        if op == 0x02 {
            break;
        }
        pos += 9 + len;
    }
    out
}

/// Where a chunk's records start, and its stored CRC's offset.
fn chunk_layout(b: &[u8], at: usize) -> (usize, usize, usize) {
    let body = at + 9;
    let crc_at = body + 24;
    let name_len = u32::from_le_bytes(b[crc_at + 4..crc_at + 8].try_into().unwrap()) as usize;
    let size_at = crc_at + 8 + name_len;
    let size = u64::from_le_bytes(b[size_at..size_at + 8].try_into().unwrap()) as usize;
    (size_at + 8, size, crc_at)
}

fn read_mcap(b: &[u8], layout: &Layout, opts: &ReadOptions) -> Result<Recording, field_io::Error> {
    let raw = McapReader::from_bytes(b, "rec.mcap").read_with(layout, opts)?;
    Recording::assemble(raw, layout, "rec.mcap")
}

#[test]
fn a_flipped_bit_in_an_mcap_chunk_is_a_crc_error_naming_file_offset_and_crcs() {
    // Before: a one-bit flip inside a chunk was accepted (CRCs were not checked) and changed
    // the samples it hit, and through the offsets and the calibration every row of forces.csv.
    let rec = synth(1.0, &SensorModel::ros2_logger());
    let layout = mcap_layout(&rec, "rec.mcap", "rec.toml");
    for zstd in [false, true] {
        let good = mcap_bytes(&rec, zstd);
        let chunks = chunk_offsets(&good);
        assert!(chunks.len() >= 3, "{} chunks", chunks.len());
        let at = chunks[chunks.len() / 2];
        let (records, size, crc_at) = chunk_layout(&good, at);
        // A flip that still decompresses (every byte of an uncompressed chunk; for zstd, the
        // first of the middle bytes whose flip the decoder does not notice).
        let mut verdict = None;
        for k in (size / 2..size).step_by(97) {
            let mut bad = good.clone();
            bad[records + k] ^= 0x10;
            match read_mcap(&bad, &layout, &ReadOptions::default()) {
                Err(e) if e.to_string().contains("does not decompress") => continue,
                other => {
                    verdict = Some(other.map(|r| r.series.len()));
                    break;
                }
            }
        }
        let e = verdict
            .expect("a flip that decompresses")
            .unwrap_err()
            .to_string();
        let expected = u32::from_le_bytes(good[crc_at..crc_at + 4].try_into().unwrap());
        assert_ne!(expected, 0, "the writer computes chunk CRCs");
        assert!(
            e.starts_with(&format!("rec.mcap: the chunk at byte {at} ")),
            "zstd {zstd}: {e}"
        );
        assert!(
            e.contains(&format!("chunk CRC failed (expected {expected:08X}, got ")),
            "{e}"
        );
        // A CRC of 0 means "not computed" (MCAP spec): the same file without CRCs reads.
        let mut no_crc = good.clone();
        for &c in &chunks {
            let (_, _, crc_at) = chunk_layout(&good, c);
            no_crc[crc_at..crc_at + 4].copy_from_slice(&[0; 4]);
        }
        let a = read_mcap(&good, &layout, &ReadOptions::default()).unwrap();
        let b = read_mcap(&no_crc, &layout, &ReadOptions::default()).unwrap();
        assert_eq!(a.series, b.series);
        assert!(a.truncated.is_none());
    }
}

#[test]
fn a_truncated_mcap_reads_to_its_last_complete_record_and_says_what_was_lost() {
    // Before: a file without its summary, even one byte short, was "truncated MCAP" and nothing
    // could be read.
    let rec = synth(2.0, &SensorModel::ros2_logger());
    let layout = mcap_layout(&rec, "rec.mcap", "rec.toml");
    let good = mcap_bytes(&rec, true);
    let full = read_mcap(&good, &layout, &ReadOptions::default()).unwrap();
    let t_end = *full.series.time_s().last().unwrap();

    // One byte short: only the closing magic is cut; every record is there.
    let r = read_mcap(&good[..good.len() - 1], &layout, &ReadOptions::default()).unwrap();
    assert_eq!(r.series, full.series);

    // Cut in the middle of a chunk (the summary and the rest of the data lost).
    let chunks = chunk_offsets(&good);
    let torn_at = chunks[chunks.len() / 2];
    let cut = torn_at + 1000;
    let r = read_mcap(&good[..cut], &layout, &ReadOptions::default()).unwrap();
    let note = r.truncated.clone().expect("a truncation note");
    assert_eq!(note.bytes_unread, 1000);
    assert!(note.bytes_missing.unwrap() > 0, "{note:?}");
    assert_eq!(note.at, format!("byte {torn_at} (a chunk record)"));
    let last = note.last_complete_s.unwrap();
    let lost_until = note.lost_until_s.unwrap();
    let t_last = *r.series.time_s().last().unwrap();
    assert!(
        t_last <= last + 1e-9 && last < lost_until,
        "{note:?}, series to {t_last}"
    );
    assert!(t_last > 0.3 && t_last < t_end - 0.3, "{t_last} of {t_end}");
    let text = note.to_string();
    assert!(
        text.starts_with(&format!(
            "the file is truncated at byte {torn_at} (a chunk record): the last 1000 bytes are an incomplete record ("
        )) && text.contains("read up to the last complete record, t = ")
            && text.contains("of data after it are lost"),
        "{text}"
    );
    // What was read is the full recording's beginning, sample for sample (to rounding: the
    // shorter axis may be interpolated where the full one is copied), but for the last 10 ms:
    // the logger writes messages a little out of order, so the torn chunk held a few samples
    // of some topics from before the last one read (interpolated across there, or gaps).
    let n = r.series.len() - 32;
    for c in r.series.channels() {
        let f = full.series.values(&c.name).unwrap();
        assert!(
            c.values[..n].iter().zip(&f[..n]).all(|(a, b)| (a - b).abs()
                <= 1e-9 * b.abs().max(1.0)
                || (a.is_nan() && b.is_nan())),
            "{}",
            c.name
        );
    }

    // A window inside the readable part reads (no summary, no index: a linear scan) ...
    let w = read_mcap(&good[..cut], &layout, &ReadOptions::window(0.2, 0.3)).unwrap();
    assert!(w.truncated.is_some());
    assert!(w.series.len() > 1000, "{}", w.series.len());
    // ... and one after it says where the recording ends.
    let late = ReadOptions {
        window_s: Some((t_end - 0.1, t_end)),
        pad_s: 0.0,
    };
    let e = read_mcap(&good[..cut], &layout, &late)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(e.contains("samples in the window"), "{e}");

    // Cut inside a record header, and exactly between two records.
    let r = read_mcap(&good[..torn_at + 4], &layout, &ReadOptions::default()).unwrap();
    assert_eq!(r.truncated.unwrap().bytes_unread, 4);
    let r = read_mcap(&good[..torn_at], &layout, &ReadOptions::default()).unwrap();
    let note = r.truncated.unwrap();
    assert_eq!((note.bytes_unread, note.bytes_missing), (0, None));
    assert!(note.at.contains("without the footer"), "{}", note.at);
}

#[test]
fn a_csv_cut_mid_row_reads_its_complete_rows_with_a_note() {
    // Before: the torn last row was an error ("N fields, but column ... is field M"), or, cut
    // inside a number, silently a wrong value.
    let rec = synth(1.0, &SensorModel::daq());
    let layout = csv_layout(&rec, "rec.csv", "rec.toml");
    let mut text = Vec::new();
    write_csv_to(&rec, &mut text).unwrap();
    let read = |b: &[u8], opts: &ReadOptions| {
        let raw = CsvReader::new(b, "rec.csv").read_with(&layout, opts)?;
        Recording::assemble(raw, &layout, "rec.csv")
    };
    let full = read(&text, &ReadOptions::default()).unwrap();
    assert!(full.truncated.is_none());
    let rows = full.series.len();
    let lines = text.iter().filter(|&&b| b == b'\n').count();
    // Cut a few bytes into the last row, in the middle of it, and just before its line end.
    let last_start = text[..text.len() - 1]
        .iter()
        .rposition(|&b| b == b'\n')
        .unwrap()
        + 1;
    let row_len = text.len() - last_start;
    for keep in [3, row_len / 2, row_len - 2] {
        let cut = &text[..last_start + keep];
        for opts in [ReadOptions::default(), ReadOptions::window(0.5, 2.0)] {
            let r = read(cut, &opts).unwrap();
            let note = r.truncated.clone().expect("a truncation note");
            assert_eq!(note.bytes_unread, keep as u64);
            assert_eq!(
                note.at,
                format!("line {lines} (a row without its line end)")
            );
            let t_last = *r.series.time_s().last().unwrap();
            assert!((note.last_complete_s.unwrap() - t_last).abs() < 1e-9);
            if opts.window_s.is_none() {
                assert_eq!(r.series.len(), rows - 1);
            }
            assert!(note.to_string().contains("line "), "{note}");
        }
    }
}

#[test]
fn a_layout_for_the_other_format_says_what_the_file_is() {
    // Before: a CSV layout given an MCAP file said "no column ... in the header row"; an MCAP
    // layout given a CSV export "does not start with the MCAP magic bytes".
    let rec = synth(0.2, &SensorModel::daq());
    let csv_layout = csv_layout(&rec, "r.csv", "r-csv.toml");
    let mcap_layout = mcap_layout(&rec, "r.mcap", "r-mcap.toml");
    let mut csv = Vec::new();
    write_csv_to(&rec, &mut csv).unwrap();
    let mcap = mcap_bytes(&rec, true);
    let e = CsvReader::new(mcap.as_slice(), "r.mcap")
        .read(&csv_layout)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "r.mcap: an MCAP file (it starts with the MCAP magic bytes), not a CSV export, but the \
         layout `r-csv.toml` has source = \"csv\": for an MCAP log use a layout with source = \
         \"mcap\" and its topics and fields"
    );
    let e = McapReader::from_bytes(csv.as_slice(), "r.csv")
        .read(&mcap_layout)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("r.csv: not an MCAP file but text (it starts with `Zeit;BP_VL_X;")
            && e.ends_with(
                "...`), and the layout `r-mcap.toml` has source = \"mcap\": for a CSV export use \
                 a layout with source = \"csv\" and its columns"
            ),
        "{e}"
    );
}

/// `text` (a DAQ CSV) with the cell of `column` on data row `row` replaced by `value`.
fn with_cell(text: &[u8], column: &str, row: usize, value: &str) -> Vec<u8> {
    let text = String::from_utf8(text.to_vec()).unwrap();
    let mut lines: Vec<String> = text.split("\r\n").map(str::to_string).collect();
    let col = lines[0].split(';').position(|c| c == column).unwrap();
    let mut cells: Vec<String> = lines[2 + row].split(';').map(str::to_string).collect();
    cells[col] = value.to_string();
    lines[2 + row] = cells.join(";");
    lines.join("\r\n").into_bytes()
}

fn peak_kn(r: &Recording, opts: &field_io::ForceOptions) -> f64 {
    let f = r.forces(opts).unwrap();
    f.series
        .values("F_b")
        .unwrap()
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max)
        / 1e3
}

#[test]
fn a_5000_g_sample_is_flagged_and_left_out_of_the_plane_fit() {
    // Before: a single 5,000 g sample on one accelerometer passed inspect as healthy and made a
    // peak F_b of thousands of kN (3,518 kN on the lane-2 sample).
    let rec = synth(3.0, &SensorModel::daq());
    let layout = csv_layout(&rec, "rec.csv", "rec.toml");
    let mut text = Vec::new();
    write_csv_to(&rec, &mut text).unwrap();
    let read = |b: &[u8]| {
        let raw = CsvReader::new(b, "rec.csv").read(&layout).unwrap();
        Recording::assemble(raw, &layout, "rec.csv").unwrap()
    };
    let opts = field_io::ForceOptions::default();
    let clean = read(&text);
    assert!(clean.implausible().is_empty(), "{:?}", clean.implausible());
    let clean_peak = peak_kn(&clean, &opts);
    // Row 4800 is t = 1.5 s; and a 60 g spike (within the bound) on another sensor.
    let bad = with_cell(&text, "BP_VL_Z", 4800, "5000,000");
    let bad = with_cell(&bad, "BP_HR_Z", 6000, "60,000");
    let r = read(&bad);
    let found = r.implausible();
    assert_eq!(found.len(), 2, "{found:?}");
    let (vl, hr) = (&found[0], &found[1]);
    assert_eq!((vl.name.as_str(), vl.beyond, vl.spikes), ("BP_VL.up", 1, 0));
    assert_eq!(vl.source, "column `BP_VL_Z`");
    assert!((vl.first_t_s - 1.5).abs() < 1e-9, "{}", vl.first_t_s);
    assert!((vl.largest_si - 5000.0 * 9.80665).abs() < 1e-6);
    assert!(!vl.from_range && (vl.bound_si - 500.0 * 9.80665).abs() < 1e-9);
    assert_eq!((hr.name.as_str(), hr.beyond, hr.spikes), ("BP_HR.up", 0, 1));
    assert!((hr.first_t_s - 1.875).abs() < 1e-9, "{}", hr.first_t_s);
    let peak = peak_kn(&r, &opts);
    println!("peak F_b: clean {clean_peak:.1} kN, with the 5000 g sample left out {peak:.1} kN");
    assert!(
        (peak - clean_peak).abs() < 0.02 * clean_peak,
        "{peak} vs {clean_peak}"
    );

    // inspect's streaming survey counts the same.
    let scratch = tempfile::Builder::new()
        .prefix("damaged-spike-")
        .tempdir()
        .unwrap();
    let path = scratch.path().join("spike.csv");
    std::fs::write(&path, &bad).unwrap();
    let sv = field_io::survey(&path, &layout).unwrap();
    let s = sv.signals.iter().find(|s| s.name == "BP_VL.up").unwrap();
    assert_eq!((s.beyond_bound, s.spikes), (1, 0));
    assert!((s.first_implausible_s - 1.5).abs() < 1e-9);
    let s = sv.signals.iter().find(|s| s.name == "BP_HR.up").unwrap();
    assert_eq!((s.beyond_bound, s.spikes), (0, 1));
    let flagged = sv
        .signals
        .iter()
        .filter(|s| s.beyond_bound + s.spikes > 0)
        .count();
    assert_eq!(flagged, 2);
}

#[test]
fn a_lowpass_that_destroys_the_signal_is_refused() {
    let rec = synth(1.5, &SensorModel::daq());
    let layout = csv_layout(&rec, "rec.csv", "rec.toml");
    let mut text = Vec::new();
    write_csv_to(&rec, &mut text).unwrap();
    let raw = CsvReader::new(text.as_slice(), "rec.csv")
        .read(&layout)
        .unwrap();
    let r = Recording::assemble(raw, &layout, "rec.csv").unwrap();
    let lp = |hz: f64| {
        r.forces(&field_io::ForceOptions {
            lowpass_hz: Some(hz),
            ..field_io::ForceOptions::default()
        })
    };
    for hz in [0.001, 60.0, 1600.0, f64::NAN] {
        let e = lp(hz).unwrap_err().to_string();
        assert!(
            e.starts_with(&format!(
                "rec.csv: lowpass_hz = {hz}: expected a corner frequency of 102."
            )) && e.contains(
                " Hz up to 1600 Hz: at least twice the highest exciter frequency measured (51."
            ),
            "{e}"
        );
    }
    assert!(lp(500.0).is_ok());
}

/// Byte offsets of the top-level records (opcode, offset, length) up to the footer.
fn records(b: &[u8]) -> Vec<(u8, usize, u64)> {
    let mut out = Vec::new();
    let mut pos = 8;
    while pos + 9 <= b.len() {
        let op = b[pos];
        let len = u64::from_le_bytes(b[pos + 1..pos + 9].try_into().unwrap());
        out.push((op, pos, len));
        if op == 0x02 {
            break;
        }
        pos += 9 + len as usize;
    }
    out
}

#[test]
fn an_mcap_cut_in_its_closing_magic_is_truncated_with_every_record_read() {
    // Before: a log missing its last byte (or its whole closing magic) read without a word.
    let rec = synth(1.0, &SensorModel::ros2_logger());
    let layout = mcap_layout(&rec, "rec.mcap", "rec.toml");
    let good = mcap_bytes(&rec, true);
    let full = read_mcap(&good, &layout, &ReadOptions::default()).unwrap();
    assert!(full.truncated.is_none());
    let t_end = *full.series.time_s().last().unwrap();
    let magic_at = good.len() - 8;
    for cut in [1, 3, 8] {
        let r = read_mcap(&good[..good.len() - cut], &layout, &ReadOptions::default()).unwrap();
        assert_eq!(r.series, full.series, "cut {cut}");
        let note = r.truncated.expect("a truncation note");
        assert_eq!(
            note.at,
            format!(
                "byte {magic_at} (the closing magic bytes, {} of 8)",
                8 - cut
            )
        );
        assert_eq!(note.bytes_unread, (8 - cut) as u64);
        let text = note.to_string();
        assert!(
            text.starts_with(&format!(
                "the file is truncated at byte {magic_at} (the closing"
            )) && text.contains("every record before it is complete and was read"),
            "{text}"
        );
        assert!(note.last_complete_s.unwrap() >= t_end - 1e-9, "{note:?}");
    }
    // Cut inside the footer: the data section is complete, and the note says so.
    let r = read_mcap(&good[..good.len() - 20], &layout, &ReadOptions::default()).unwrap();
    assert_eq!(r.series, full.series);
    let text = r.truncated.unwrap().to_string();
    assert!(text.contains("the data section is complete"), "{text}");
}

#[test]
fn a_damaged_length_in_a_complete_mcap_is_named_as_damage_not_truncation() {
    // Before: a chunk index in the summary whose length ran past the end was "truncated" though
    // every message had been read (and one over 2 GiB was an error); a chunk's damaged length
    // in the data section of a file that ends with its footer was "truncated" too.
    let rec = synth(1.0, &SensorModel::ros2_logger());
    let layout = mcap_layout(&rec, "rec.mcap", "rec.toml");
    let good = mcap_bytes(&rec, true);
    let full = read_mcap(&good, &layout, &ReadOptions::default()).unwrap();
    let recs = records(&good);
    let data_end = recs
        .iter()
        .position(|r| r.0 == 0x0F)
        .expect("a data end record");
    let &(_, index_at, _) = recs[data_end..]
        .iter()
        .find(|r| r.0 == 0x08)
        .expect("a chunk index in the summary");
    for claimed in [good.len() as u64, u64::MAX / 2] {
        let mut bad = good.clone();
        bad[index_at + 1..index_at + 9].copy_from_slice(&claimed.to_le_bytes());
        let r = read_mcap(&bad, &layout, &ReadOptions::default()).unwrap();
        assert_eq!(r.series, full.series, "claimed {claimed}");
        let text = r.truncated.expect("a note").to_string();
        assert!(
            text.starts_with(&format!(
                "the file is damaged at byte {index_at} (a record with opcode 0x08, in the summary section)"
            )) && text.contains("the data section before it is complete and was read in full"),
            "{text}"
        );
        assert!(!text.contains("truncated"), "{text}");
    }
    // A chunk of the data section with a damaged length: read up to it, named as damage.
    let chunks = chunk_offsets(&good);
    let at = chunks[chunks.len() / 2];
    let mut bad = good.clone();
    bad[at + 1..at + 9].copy_from_slice(&(good.len() as u64).to_le_bytes());
    let r = read_mcap(&bad, &layout, &ReadOptions::default()).unwrap();
    assert!(r.series.len() < full.series.len());
    let text = r.truncated.expect("a note").to_string();
    assert!(
        text.starts_with(&format!(
            "the file is damaged at byte {at} (a chunk record)"
        )) && text.contains("the file ends with its footer and closing magic")
            && text.contains("read up to the last complete record"),
        "{text}"
    );
}

/// `text` in UTF-16, little or big endian, with or without a byte-order mark.
fn utf16(text: &str, le: bool, bom: bool) -> Vec<u8> {
    let units = bom.then_some(0xFEFF).into_iter().chain(text.encode_utf16());
    units
        .flat_map(|u| if le { u.to_le_bytes() } else { u.to_be_bytes() })
        .collect()
}

#[test]
fn a_utf16_csv_is_named_as_such_by_the_reader_and_inspect() {
    // Before: a UTF-16 export (Excel's "Unicode text") failed on its first column with the
    // header's NUL bytes printed raw, and inspect listed columns full of NULs.
    let rec = synth(0.2, &SensorModel::daq());
    let layout = csv_layout(&rec, "rec.csv", "rec.toml");
    let mut text = Vec::new();
    write_csv_to(&rec, &mut text).unwrap();
    let text = String::from_utf8(text).unwrap();
    let scratch = tempfile::Builder::new()
        .prefix("damaged-utf16-")
        .tempdir()
        .unwrap();
    let dir = scratch.path();
    for (le, bom, evidence) in [
        (true, true, "a UTF-16 LE byte-order mark"),
        (false, true, "a UTF-16 BE byte-order mark"),
        (true, false, "a NUL byte after every character"),
        (false, false, "a NUL byte before every character"),
    ] {
        let bytes = utf16(&text, le, bom);
        let e = CsvReader::new(bytes.as_slice(), "rec.csv")
            .read(&layout)
            .unwrap_err()
            .to_string();
        let want = format!("rec.csv: the file looks UTF-16 encoded ({evidence}), not UTF-8");
        assert!(e.starts_with(&want), "{e}");
        assert!(e.contains("save it as UTF-8"), "{e}");
        assert!(!e.contains('\0'), "{e:?}");
        let path = dir.join("rec.csv");
        std::fs::write(&path, &bytes).unwrap();
        for e in [
            field_io::inspect::survey_csv(&path)
                .unwrap_err()
                .to_string(),
            field_io::survey(&path, &layout).unwrap_err().to_string(),
            field_io::open(&path, &layout).unwrap_err().to_string(),
        ] {
            assert!(
                e.contains("looks UTF-16 encoded") && !e.contains('\0'),
                "{e:?}"
            );
        }
    }
}
