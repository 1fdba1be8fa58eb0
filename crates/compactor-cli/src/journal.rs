//! The map journal: JSON lines, a header first, then one line per finished cell, appended and
//! flushed as cells complete.
//!
//! The same format serves `journal.jsonl` (what `--resume` continues) and `shard-K-of-N.jsonl`
//! (what `compactor merge` joins). The header carries the map's identity
//! ([`MapIdentity`]: scenario, axes, tolerances, classification options, sweep, tool version) and
//! its [`fingerprint`](MapHeader::fingerprint), so cells of different maps are never mixed.
//!
//! Every line carries a `check`: FNV-1a 64 of the line's content without it (serialised as
//! written), so a record that was edited or damaged is reported with its file and line, not
//! merged; the header's fingerprint is checked against its identity, and each cell against
//! the shard the header says the file holds.
//!
//! Floats are written as JSON numbers (shortest round-trip form; serde_json's `float_roundtrip`
//! reads them back to the same bits), `null` for NaN and `"inf"`/`"-inf"` for infinities, so a
//! map assembled from journals is byte-identical to one computed in a single run.

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{bail, Context as _};
use compactor_core::map::Sweep;
use compactor_core::modes::Classification;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The `format` of a journal header.
pub const FORMAT: &str = "compactor-map-journal";
/// The journal format version (2: every line carries a `check`).
pub const FORMAT_VERSION: u32 = 2;

/// Everything that decides a map's cells: two journals with equal identities hold
/// interchangeable cells.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapIdentity {
    /// `compactor` version that computed the cells.
    pub tool_version: String,
    /// The scenario.
    pub scenario: ScenarioInfo,
    /// The axes, first fastest.
    pub axes: Vec<AxisInfo>,
    /// `none`, `up`, `down` or `both`.
    pub sweep: SweepMode,
    /// Integrator tolerances (as the core serialises them).
    pub tolerances: serde_json::Value,
    /// Classification options (as the core serialises them).
    pub classify: serde_json::Value,
}

/// The scenario of a map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScenarioInfo {
    /// Its name, e.g. `frame1`.
    pub name: String,
    /// What `--scenario` said (a bundled name or a path).
    pub spec: String,
    /// One line on what it is.
    pub description: String,
    /// Where its numbers come from.
    pub source: String,
    /// FNV-1a 64 of the scenario text, hex.
    pub text_hash: String,
    /// `--set` overrides, in order.
    pub overrides: Vec<String>,
}

/// One axis of a map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AxisInfo {
    /// Column name in `map.csv`, e.g. `freq_hz`.
    pub name: String,
    /// Unit symbol.
    pub unit: String,
    /// Axis label on pictures, e.g. `f [Hz]`.
    pub label: String,
    /// What it varies: `freq_hz`, `m_a_kg`, `hold_down_n`, `k_e` (with `k_p` and `c_e`),
    /// `k_e_only`, or `set:KEY` (a scenario value).
    pub varies: String,
    /// The values, increasing.
    pub values: Vec<f64>,
}

/// Continuation along the frequency axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum SweepMode {
    /// Every cell from rest (the default).
    None,
    /// Upwards in frequency, each cell from its neighbour's end state.
    Up,
    /// Downwards.
    Down,
    /// Both, and a map of where they differ.
    Both,
}

impl SweepMode {
    /// The directions run.
    pub fn directions(self) -> Vec<Option<Sweep>> {
        match self {
            SweepMode::None => vec![None],
            SweepMode::Up => vec![Some(Sweep::Up)],
            SweepMode::Down => vec![Some(Sweep::Down)],
            SweepMode::Both => vec![Some(Sweep::Up), Some(Sweep::Down)],
        }
    }
}

impl MapIdentity {
    /// Number of cells per direction.
    pub fn num_cells(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// [`num_cells`](Self::num_cells), refusing a count that overflows or has an empty axis
    /// (a damaged or hand-made header).
    pub fn checked_num_cells(&self) -> anyhow::Result<usize> {
        self.axes
            .iter()
            .try_fold(1usize, |n, a| n.checked_mul(a.values.len()))
            .filter(|n| *n > 0)
            .context("line 1 (the header): its axes give no cells or too many")
    }

    /// Coordinates of cell `index`, first axis fastest.
    pub fn coords(&self, mut index: usize) -> Vec<f64> {
        self.axes
            .iter()
            .map(|a| {
                let n = a.values.len();
                let v = a.values[index % n];
                index /= n;
                v
            })
            .collect()
    }

    /// The fingerprint: FNV-1a 64 of the identity's JSON, hex.
    pub fn fingerprint(&self) -> String {
        let json = serde_json::to_string(self).unwrap_or_default();
        format!("{:016x}", fnv1a(json.as_bytes()))
    }

    /// What differs between `self` and `other`, in words (empty when nothing does).
    pub fn differences(&self, other: &MapIdentity) -> Vec<String> {
        let mut d = Vec::new();
        if self.tool_version != other.tool_version {
            d.push(format!(
                "tool version {} vs {}",
                self.tool_version, other.tool_version
            ));
        }
        let (a, b) = (&self.scenario, &other.scenario);
        if a.spec != b.spec || a.overrides != b.overrides {
            d.push(format!(
                "scenario (`{}` with {:?} vs `{}` with {:?})",
                a.spec, a.overrides, b.spec, b.overrides
            ));
        } else if a != b {
            // Same --scenario and --set, other content: the file was edited.
            d.push(format!(
                "the scenario `{}` changed since the journal was written (its text hash was {}, \
                 is {})",
                a.spec, a.text_hash, b.text_hash
            ));
        }
        if self.axes != other.axes {
            // The axes that differ, each with its values (all of them when few, else the ends).
            let show = |x: &AxisInfo| {
                let v = &x.values;
                let list = if v.len() <= 6 {
                    v.iter()
                        .map(|f| f.to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                } else {
                    format!("{} .. {}", v[0], v[v.len() - 1])
                };
                format!(
                    "{} {}: {list}",
                    x.name,
                    crate::numfmt::plural(v.len(), "value")
                )
            };
            let n = self.axes.len().max(other.axes.len());
            let mut what = Vec::new();
            for i in 0..n {
                match (self.axes.get(i), other.axes.get(i)) {
                    (Some(a), Some(b)) if a == b => {}
                    (Some(a), Some(b)) => what.push(format!("{} vs {}", show(a), show(b))),
                    (Some(a), None) => what.push(format!("{} vs no such axis", show(a))),
                    (None, Some(b)) => what.push(format!("no such axis vs {}", show(b))),
                    (None, None) => {}
                }
            }
            d.push(format!("axes ({})", what.join("; ")));
        }
        if self.sweep != other.sweep {
            d.push(format!("sweep {:?} vs {:?}", self.sweep, other.sweep));
        }
        if self.tolerances != other.tolerances {
            d.push("integrator tolerances (--rtol)".into());
        }
        if self.classify != other.classify {
            d.push(format!(
                "classification options ({})",
                classify_differences(&self.classify, &other.classify)
            ));
        }
        d
    }
}

/// The classification options that differ between two journals, `old vs new`, each named by
/// the flag that sets it (`--p-max 32 vs 16`) or, for one no flag sets, by its name with the
/// note that another version of compactor (other defaults) made the map.
fn classify_differences(old: &serde_json::Value, new: &serde_json::Value) -> String {
    let flag = |key: &str| match key {
        "max_periods" => Some("--max-periods"),
        "transient_periods" => Some("--transient"),
        "p_max" => Some("--p-max"),
        _ => None,
    };
    let (Some(a), Some(b)) = (old.as_object(), new.as_object()) else {
        return "--max-periods, --transient, --p-max".into();
    };
    let show = |v: Option<&serde_json::Value>| v.map_or("none".into(), |v| v.to_string());
    let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
    let (mut parts, mut unflagged) = (Vec::new(), Vec::new());
    for key in keys {
        let (x, y) = (a.get(key), b.get(key));
        if x == y {
            continue;
        }
        if flag(key).is_none() {
            unflagged.push(key.as_str());
        }
        parts.push(format!(
            "{} {} vs {}",
            flag(key).unwrap_or(key),
            show(x),
            show(y)
        ));
    }
    let mut text = parts.join(", ");
    if !unflagged.is_empty() {
        text.push_str(&format!(
            "; no flag sets {}: another version of compactor, with other defaults, made that map",
            unflagged.join(", ")
        ));
    }
    text
}

/// FNV-1a, 64 bit: a hash that is the same on every platform and Rust version.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The first line of a journal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapHeader {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`FORMAT_VERSION`].
    pub format_version: u32,
    /// [`MapIdentity::fingerprint`] of `identity`.
    pub fingerprint: String,
    /// `(K, N)` for a shard file, `None` for a whole map.
    pub shard: Option<(usize, usize)>,
    /// The map.
    pub identity: MapIdentity,
    /// FNV-1a 64 of the header's JSON without this field, hex (see `with_check`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub check: Option<String>,
}

impl MapHeader {
    /// A header for `identity` (and a shard, if any).
    pub fn new(identity: MapIdentity, shard: Option<(usize, usize)>) -> Self {
        Self {
            format: FORMAT.into(),
            format_version: FORMAT_VERSION,
            fingerprint: identity.fingerprint(),
            shard,
            identity,
            check: None,
        }
    }

    /// True when this file may hold `cell`: every cell for a whole map; for shard `K/N`, the
    /// cells `compactor map --shard K/N` computes (every N-th cell from K, or every N-th
    /// frequency line with a sweep).
    pub fn holds(&self, cell: usize) -> bool {
        let Some((k, n)) = self.shard else {
            return true;
        };
        let unit = if self.identity.sweep == SweepMode::None {
            cell
        } else {
            cell / self
                .identity
                .axes
                .first()
                .map_or(1, |a| a.values.len().max(1))
        };
        unit % n.max(1) == k
    }
}

/// A line's JSON with its `check` (FNV-1a 64 of the JSON without it): `value` must serialise a
/// `check: None` as nothing, and `set` puts the check in.
fn with_check<T: Serialize>(
    value: &mut T,
    set: impl Fn(&mut T, Option<String>),
) -> serde_json::Result<String> {
    set(value, None);
    let plain = serde_json::to_string(value)?;
    set(value, Some(format!("{:016x}", fnv1a(plain.as_bytes()))));
    let line = serde_json::to_string(value);
    set(value, None);
    line
}

/// Whether a parsed line's `check` matches its content: `Err` with what is wrong.
fn verify<T: Serialize>(
    value: &mut T,
    take: impl Fn(&mut T) -> Option<String>,
) -> Result<(), String> {
    let Some(stored) = take(value) else {
        return Err("the line has no `check` (was it written by hand?)".into());
    };
    let plain = serde_json::to_string(value).map_err(|e| e.to_string())?;
    let actual = format!("{:016x}", fnv1a(plain.as_bytes()));
    if actual == stored {
        Ok(())
    } else {
        Err(format!(
            "its check {stored} does not match its content ({actual}): the line was edited or \
             damaged"
        ))
    }
}

impl MapHeader {
    /// The header line (without the newline), with its check.
    pub fn to_line(&self) -> serde_json::Result<String> {
        with_check(&mut self.clone(), |h, c| h.check = c)
    }
}

/// A float as JSON: a number, `null` for NaN, `"inf"` / `"-inf"`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Float(pub f64);

impl Float {
    /// No value (`NaN`, written as `null`).
    pub fn nan() -> Self {
        Float(f64::NAN)
    }
}

impl Serialize for Float {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let v = self.0;
        if v.is_finite() {
            s.serialize_f64(v)
        } else if v.is_nan() {
            s.serialize_none()
        } else if v > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }
}

impl<'de> Deserialize<'de> for Float {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Wire {
            N(f64),
            S(String),
            Null(()),
        }
        match Option::<Wire>::deserialize(d)? {
            None | Some(Wire::Null(())) => Ok(Float(f64::NAN)),
            Some(Wire::N(v)) => Ok(Float(v)),
            Some(Wire::S(s)) => match s.as_str() {
                "inf" => Ok(Float(f64::INFINITY)),
                "-inf" => Ok(Float(f64::NEG_INFINITY)),
                _ => Err(serde::de::Error::custom(format!(
                    "`{s}` is not a float (expected a number, null, \"inf\" or \"-inf\")"
                ))),
            },
        }
    }
}

/// Name of a sweep direction as written in files.
pub fn sweep_name(s: Option<Sweep>) -> &'static str {
    match s {
        None => "none",
        Some(Sweep::Up) => "up",
        Some(Sweep::Down) => "down",
    }
}

/// One finished cell: a journal line. The figures are the core's [`Classification`], which
/// persists itself (NaN and infinities included), so a new figure needs no edit here.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellRecord {
    /// Cell index (first axis fastest).
    pub cell: usize,
    /// Sweep direction: `up`, `down`, or absent for independent cells.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sweep: Option<String>,
    /// The cell's classification.
    #[serde(flatten)]
    pub class: Classification,
    /// FNV-1a 64 of the record's JSON without this field, hex.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub check: Option<String>,
}

impl CellRecord {
    /// The record of cell `cell` of direction `sweep`.
    pub fn new(cell: usize, sweep: Option<Sweep>, c: &Classification) -> Self {
        Self {
            cell,
            sweep: sweep.map(|s| sweep_name(Some(s)).to_string()),
            class: c.clone(),
            check: None,
        }
    }

    /// The journal line (without the newline), with its check.
    pub fn to_line(&self) -> serde_json::Result<String> {
        with_check(&mut self.clone(), |r, c| r.check = c)
    }

    /// The direction, parsed.
    pub fn direction(&self) -> anyhow::Result<Option<Sweep>> {
        match self.sweep.as_deref() {
            None => Ok(None),
            Some("up") => Ok(Some(Sweep::Up)),
            Some("down") => Ok(Some(Sweep::Down)),
            Some(s) => bail!("unknown sweep `{s}` (expected up or down)"),
        }
    }

    /// Back to the core's type.
    pub fn classification(&self) -> anyhow::Result<Classification> {
        Ok(self.class.clone())
    }
}

/// Cells of a map keyed by (direction, cell index).
pub type CellSet = BTreeMap<(u8, usize), Classification>;

/// The key of a cell in a [`CellSet`]: directions in the order up/none, down.
pub fn key(sweep: Option<Sweep>, cell: usize) -> (u8, usize) {
    (u8::from(sweep == Some(Sweep::Down)), cell)
}

/// A journal as read from disk.
#[derive(Debug)]
pub struct JournalFile {
    /// Where it was read from.
    pub path: PathBuf,
    /// Its header.
    pub header: MapHeader,
    /// Its cells (the first record of a cell wins when a cell appears twice).
    pub cells: CellSet,
    /// Bytes of complete, valid lines (a torn last line from a killed process is not counted).
    pub valid_len: u64,
    /// True when a torn last line was dropped.
    pub torn_tail: bool,
}

/// Reads a journal, one line at a time (memory grows with the cells, not the file).
///
/// A torn last line (a process killed mid-write: no final newline) is dropped. Any other bad
/// line is an error naming the file and line: one that does not parse, whose `check` does not
/// match its content, whose cell is outside the map or (in a shard) not one of the shard's.
/// The header's fingerprint must match its identity.
pub fn read(path: &Path) -> anyhow::Result<JournalFile> {
    let file = File::open(path).with_context(|| format!("cannot open `{}`", path.display()))?;
    read_from(BufReader::new(file), path)
}

/// [`read`] on a journal held in memory; `path` names it in errors and becomes
/// [`JournalFile::path`]. Nothing is read from or written to disk (the fuzz target
/// `fuzz/fuzz_targets/journal.rs` calls it).
pub fn parse_bytes(bytes: &[u8], path: &Path) -> anyhow::Result<JournalFile> {
    read_from(bytes, path)
}

/// [`read`] from any buffered reader.
fn read_from(mut reader: impl BufRead, path: &Path) -> anyhow::Result<JournalFile> {
    let what = || format!("`{}`", path.display());
    let mut next_line = |buf: &mut Vec<u8>| -> anyhow::Result<usize> {
        buf.clear();
        reader
            .read_until(b'\n', buf)
            .with_context(|| format!("reading `{}`", path.display()))
    };
    let mut line = Vec::new();
    if next_line(&mut line)? == 0 {
        bail!("{}: empty file, not a compactor map journal", what());
    }
    let header = read_header(&line).with_context(what)?;
    let mut valid_len = line.len() as u64;
    let ncells = header.identity.checked_num_cells().with_context(what)?;
    let mut cells = CellSet::new();
    let mut torn_tail = false;
    let mut number = 1;
    while next_line(&mut line)? > 0 {
        number += 1;
        if line.last() != Some(&b'\n') {
            // Only the last line can lack its newline: a write cut short.
            torn_tail = true;
            break;
        }
        let (k, c) = read_record(&line, &header, ncells)
            .with_context(|| format!("{}: line {number}", what()))?;
        cells.entry(k).or_insert(c);
        valid_len += line.len() as u64;
    }
    Ok(JournalFile {
        path: path.to_path_buf(),
        header,
        cells,
        valid_len,
        torn_tail,
    })
}

fn read_header(line: &[u8]) -> anyhow::Result<MapHeader> {
    let mut header: MapHeader = serde_json::from_slice(line)
        .ok()
        .filter(|h: &MapHeader| h.format == FORMAT && line.last() == Some(&b'\n'))
        .context(
            "line 1 is not a compactor map journal header (was this file written by `compactor \
             map`?)",
        )?;
    if header.format_version != FORMAT_VERSION {
        bail!(
            "journal format version {} (this compactor reads version {FORMAT_VERSION}; run the \
             map again with the compactor that wrote it, or start it over)",
            header.format_version
        );
    }
    verify(&mut header, |h| h.check.take())
        .map_err(|e| anyhow::anyhow!("line 1 (the header): {e}"))?;
    let actual = header.identity.fingerprint();
    if actual != header.fingerprint {
        bail!(
            "line 1 (the header): its fingerprint {} is not that of its map ({actual}): the \
             header was edited",
            header.fingerprint
        );
    }
    if let Some((k, n)) = header.shard {
        if k >= n {
            bail!("line 1 (the header): shard {k}/{n} does not exist (K must be below N)");
        }
    }
    Ok(header)
}

fn read_record(
    line: &[u8],
    header: &MapHeader,
    ncells: usize,
) -> anyhow::Result<((u8, usize), Classification)> {
    let mut r: CellRecord = serde_json::from_slice(line)?;
    verify(&mut r, |r| r.check.take()).map_err(|e| {
        anyhow::anyhow!(
            "{e}; delete the line and run the map again with --resume to compute cell {} again",
            r.cell
        )
    })?;
    let dir = r.direction()?;
    if r.cell >= ncells {
        bail!("cell {} is outside the map's {ncells} cells", r.cell);
    }
    if !header.holds(r.cell) {
        let (k, n) = header.shard.unwrap_or((0, 1));
        bail!("cell {} is not one of shard {k}/{n}'s cells", r.cell);
    }
    Ok((key(dir, r.cell), r.classification()?))
}

/// A journal open for appending; shareable between threads.
pub struct JournalWriter {
    path: PathBuf,
    file: Mutex<File>,
    error: Mutex<Option<std::io::Error>>,
}

impl JournalWriter {
    /// Starts a new journal at `path` (replacing any file there) with `header`.
    pub fn create(path: &Path, header: &MapHeader) -> anyhow::Result<Self> {
        let mut file = File::create(path)
            .with_context(|| format!("cannot create the journal `{}`", path.display()))?;
        let mut line = header.to_line()?;
        line.push('\n');
        file.write_all(line.as_bytes())
            .with_context(|| format!("writing `{}`", path.display()))?;
        Ok(Self::wrap(path, file))
    }

    /// Continues the journal `j` (already read): cuts a torn last line, then appends.
    pub fn append_to(j: &JournalFile) -> anyhow::Result<Self> {
        let mut file = OpenOptions::new()
            .write(true)
            .open(&j.path)
            .with_context(|| format!("cannot open `{}` for appending", j.path.display()))?;
        file.set_len(j.valid_len)
            .and_then(|()| file.seek(SeekFrom::End(0)).map(|_| ()))
            .with_context(|| format!("cannot cut the torn last line of `{}`", j.path.display()))?;
        Ok(Self::wrap(&j.path, file))
    }

    fn wrap(path: &Path, file: File) -> Self {
        Self {
            path: path.to_path_buf(),
            file: Mutex::new(file),
            error: Mutex::new(None),
        }
    }

    /// Appends one cell (one `write` of one line; the OS has it when this returns). An I/O
    /// error is kept for [`finish`](Self::finish), not raised: the map goes on.
    pub fn append(&self, record: &CellRecord) {
        let mut line = match record.to_line() {
            Ok(l) => l,
            Err(e) => {
                self.keep_error(std::io::Error::other(e));
                return;
            }
        };
        line.push('\n');
        let result = match self.file.lock() {
            Ok(mut f) => f.write_all(line.as_bytes()),
            Err(_) => Ok(()),
        };
        if let Err(e) = result {
            self.keep_error(e);
        }
    }

    fn keep_error(&self, e: std::io::Error) {
        if let Ok(mut slot) = self.error.lock() {
            slot.get_or_insert(e);
        }
    }

    /// Syncs the file and reports the first write error, if any.
    pub fn finish(self) -> anyhow::Result<()> {
        let what = || format!("writing the journal `{}`", self.path.display());
        if let Some(e) = self.error.into_inner().ok().flatten() {
            return Err(e).with_context(what);
        }
        let file = self.file.into_inner().ok();
        if let Some(f) = file {
            f.sync_all().with_context(what)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_round_trip_to_the_bit() {
        for v in [
            0.1,
            1.0 / 3.0,
            2.5e7,
            -1e-300,
            5e-324,
            f64::MAX,
            123456.789e10,
        ] {
            let s = serde_json::to_string(&Float(v)).unwrap();
            let back: Float = serde_json::from_str(&s).unwrap();
            assert_eq!(back.0.to_bits(), v.to_bits(), "{v} -> {s}");
        }
        assert_eq!(serde_json::to_string(&Float(f64::NAN)).unwrap(), "null");
        let back: Float = serde_json::from_str("null").unwrap();
        assert!(back.0.is_nan());
        let inf: Float = serde_json::from_str("\"-inf\"").unwrap();
        assert_eq!(inf.0, f64::NEG_INFINITY);
        assert!(serde_json::from_str::<Float>("\"x\"").is_err());
    }

    #[test]
    fn records_round_trip_including_failed_cells() {
        let failed = Classification::failed("soil.stiffness_n_per_m must be > 0".into());
        let r = CellRecord::new(7, Some(Sweep::Down), &failed);
        let s = serde_json::to_string(&r).unwrap();
        let back: CellRecord = serde_json::from_str(&s).unwrap();
        let c = back.classification().unwrap();
        assert_eq!(c.mode, compactor_core::modes::Mode::Failed);
        assert_eq!(c.error, failed.error);
        assert!(c.peak_force_n.is_nan());
        assert_eq!(back.direction().unwrap(), Some(Sweep::Down));
    }

    fn identity() -> MapIdentity {
        MapIdentity {
            tool_version: "0.1.0".into(),
            scenario: ScenarioInfo {
                name: "frame1".into(),
                spec: "./mine.toml".into(),
                description: String::new(),
                source: String::new(),
                text_hash: "0000000000000001".into(),
                overrides: vec!["k_p=inf".into()],
            },
            axes: vec![AxisInfo {
                name: "freq_hz".into(),
                unit: "Hz".into(),
                label: "f [Hz]".into(),
                varies: "freq_hz".into(),
                values: vec![40.0, 45.0, 50.0, 55.0],
            }],
            sweep: SweepMode::None,
            tolerances: serde_json::json!({"rtol": 1e-8}),
            classify: serde_json::json!({"max_periods": 300}),
        }
    }

    /// Issue 12: resuming after editing the scenario file printed two identical strings
    /// (`scenario (`x` with [] vs `x` with [])`) as the difference.
    #[test]
    fn issue_12_an_edited_scenario_file_is_named_as_the_difference() {
        let a = identity();
        let mut b = identity();
        b.scenario.text_hash = "0000000000000002".into();
        let d = a.differences(&b).join("; ");
        assert!(
            d.contains("`./mine.toml` changed since the journal was written")
                && d.contains("was 0000000000000001, is 0000000000000002"),
            "{d}"
        );
        b = identity();
        b.scenario.overrides.clear();
        assert!(a.differences(&b)[0].contains("with [\"k_p=inf\"] vs"));
    }

    /// A journal of another version's defaults (the orbit search once started after 40
    /// periods, now 30) is named as such, not as a flag the user never gave.
    #[test]
    fn classification_options_are_named_by_their_flag_or_as_another_versions() {
        let a = identity();
        let mut b = identity();
        b.classify = serde_json::json!({"max_periods": 500});
        assert_eq!(
            a.differences(&b),
            ["classification options (--max-periods 300 vs 500)"]
        );
        let mut old = identity();
        old.classify = serde_json::json!({"max_periods": 300, "search_after_periods": 40});
        b.classify = serde_json::json!({"max_periods": 300, "search_after_periods": 30});
        assert_eq!(
            old.differences(&b),
            [
                "classification options (search_after_periods 40 vs 30; no flag sets \
              search_after_periods: another version of compactor, with other defaults, made \
              that map)"
            ]
        );
    }

    fn tmp(tag: &str) -> PathBuf {
        let p = std::env::temp_dir().join(format!(
            "compactor-journal-{tag}-{}.jsonl",
            std::process::id()
        ));
        let _ = std::fs::remove_file(&p);
        p
    }

    fn write_journal(path: &Path, header: &MapHeader, cells: &[usize]) {
        let w = JournalWriter::create(path, header).unwrap();
        for &i in cells {
            let mut c = Classification::failed("x".into());
            c.periods_run = 100 + i as u64;
            w.append(&CellRecord::new(i, None, &c));
        }
        w.finish().unwrap();
    }

    /// Issue 12: journal and shard records carry a checksum and the header's identity is
    /// checked against its content, so an edited or damaged record is reported, not merged.
    #[test]
    fn issue_12_edited_records_and_headers_are_reported_with_their_line() {
        let path = tmp("check");
        let header = MapHeader::new(identity(), None);
        write_journal(&path, &header, &[0, 1, 2]);
        let j = read(&path).unwrap();
        assert_eq!((j.cells.len(), j.torn_tail), (3, false));
        assert_eq!(j.cells[&key(None, 2)].periods_run, 102);

        let text = std::fs::read_to_string(&path).unwrap();
        let edit = |from: &str, to: &str| {
            assert!(text.contains(from), "{from}");
            std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
            format!("{:#}", read(&path).unwrap_err())
        };
        let e = edit("\"periods_run\":101", "\"periods_run\":999");
        assert!(
            e.contains("line 3") && e.contains("edited or damaged"),
            "{e}"
        );
        // The last line too: a complete line is not a torn write.
        let e = edit("\"periods_run\":102", "\"periods_run\":998");
        assert!(
            e.contains("line 4") && e.contains("edited or damaged"),
            "{e}"
        );
        let e = edit("55.0", "56.0");
        assert!(e.contains("line 1 (the header)"), "{e}");
        // A header whose check is right but whose identity is not its fingerprint's.
        let mut h = header.clone();
        h.identity.axes[0].values.push(60.0);
        let forged = h.to_line().unwrap();
        let first = text.lines().next().unwrap();
        std::fs::write(&path, text.replacen(first, &forged, 1)).unwrap();
        let e = format!("{:#}", read(&path).unwrap_err());
        assert!(e.contains("fingerprint") && e.contains("edited"), "{e}");
        // A torn last line (no newline) is still dropped.
        std::fs::write(&path, &text[..text.len() - 10]).unwrap();
        let j = read(&path).unwrap();
        assert_eq!((j.cells.len(), j.torn_tail), (2, true));
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn a_shard_holds_only_its_own_cells() {
        let path = tmp("shard");
        let header = MapHeader::new(identity(), Some((1, 2)));
        assert!(header.holds(1) && header.holds(3) && !header.holds(2));
        write_journal(&path, &header, &[1, 3]);
        assert_eq!(read(&path).unwrap().cells.len(), 2);
        write_journal(&path, &header, &[1, 2]);
        let e = format!("{:#}", read(&path).unwrap_err());
        assert!(
            e.contains("line 3") && e.contains("not one of shard 1/2"),
            "{e}"
        );
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn fnv_is_stable() {
        assert_eq!(fnv1a(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a(b"a"), 0xaf63dc4c8601ec8c);
    }
}
