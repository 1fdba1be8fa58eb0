//! The DAQ CSV export (semicolon, decimal comma, CRLF, names and units rows).

use std::fmt::Write as _;
use std::io::{BufWriter, Write};

use super::*;

/// Appends `v / 10^decimals` with a decimal separator `sep`.
pub(super) fn push_fixed(buf: &mut Vec<u8>, v: i64, decimals: u32, sep: u8) {
    if v < 0 {
        buf.push(b'-');
    }
    let a = v.unsigned_abs();
    let p = 10u64.pow(decimals);
    push_u64(buf, a / p);
    if decimals > 0 {
        buf.push(sep);
        let mut frac = a % p;
        let start = buf.len();
        for _ in 0..decimals {
            buf.push(b'0' + (frac % 10) as u8);
            frac /= 10;
        }
        buf[start..].reverse();
    }
}

pub(super) fn push_u64(buf: &mut Vec<u8>, mut v: u64) {
    let start = buf.len();
    loop {
        buf.push(b'0' + (v % 10) as u8);
        v /= 10;
        if v == 0 {
            break;
        }
    }
    buf[start..].reverse();
}

/// Decimals that show `step` exactly (at most 9), and `step` in those units.
pub(super) fn decimals_for(step: f64) -> (u32, i64) {
    for d in 0..=9u32 {
        let s = step * 10f64.powi(d as i32);
        if (s - s.round()).abs() < 1e-6 * s.max(1.0) && s.round() >= 1.0 {
            return (d, s.round() as i64);
        }
    }
    (9, (step * 1e9).round().max(1.0) as i64)
}

/// The DAQ CSV export of `rec` (see the module docs) into `out`.
///
/// Needs every channel at one rate: a load cell at its own rate ([`SensorModel::ros2_logger`])
/// is refused.
pub fn write_csv_to(rec: &SynthRecording, out: impl Write) -> Result<(), SynthError> {
    let io = |e: std::io::Error| SynthError::Io {
        path: "(csv)".to_string(),
        source: e.into(),
    };
    if let Some(lc) = &rec.load_cell {
        if lc.force_n.len() != rec.time_s.len() {
            return Err(invalid(
                "load_cell.rate_hz",
                lc.rate_hz,
                "the sample rate of the other channels (a DAQ export has one row per sample for all channels; use SensorModel::daq())",
            ));
        }
    }
    let mut out = BufWriter::with_capacity(1 << 16, out);
    let mut head = String::from(CSV_TIME);
    let mut units = String::from("s");
    for a in &rec.accelerometers {
        for axis in ["X", "Y", "Z"] {
            let _ = write!(head, ";{}_{axis}", a.placement.name);
            units.push_str(";g");
        }
    }
    for p in &rec.proximity {
        let _ = write!(head, ";{}", p.name);
        units.push_str(";V");
    }
    if rec.load_cell.is_some() {
        let _ = write!(head, ";{CSV_LOAD_CELL}");
        units.push_str(";kN");
    }
    write!(out, "{head}\r\n{units}\r\n").map_err(io)?;
    let (acc_dec, acc_unit) = decimals_for(rec.model.accel.lsb_g);
    let sep = b',';
    let mut buf = Vec::with_capacity(256);
    for (j, &t) in rec.time_s.iter().enumerate() {
        buf.clear();
        push_fixed(&mut buf, (t * 1e7).round() as i64, 7, sep);
        for a in &rec.accelerometers {
            for axis in 0..3 {
                buf.push(b';');
                push_fixed(&mut buf, a.counts[axis][j] as i64 * acc_unit, acc_dec, sep);
            }
        }
        for p in &rec.proximity {
            buf.push(b';');
            push_fixed(&mut buf, (p.volts[j] * 1e3).round() as i64, 3, sep);
        }
        if let Some(lc) = &rec.load_cell {
            buf.push(b';');
            // kN with 4 decimals = 0.1 N.
            push_fixed(&mut buf, (lc.force_n[j] * 10.0).round() as i64, 4, sep);
        }
        buf.extend_from_slice(b"\r\n");
        out.write_all(&buf).map_err(io)?;
    }
    out.flush().map_err(io)?;
    Ok(())
}
