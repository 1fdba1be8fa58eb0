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
//! the shard the header says the file holds. A cell's check also covers the header's
//! fingerprint, so a valid line copied from another map's journal is refused as well; two
//! different lines for one cell are refused naming both, identical ones are one cell.
//!
//! One process writes a journal at a time: the writers hold a [`crate::lock::WriterLock`].
//!
//! Floats are written as JSON numbers (shortest round-trip form; serde_json's `float_roundtrip`
//! reads them back to the same bits), `null` for NaN and `"inf"`/`"-inf"` for infinities, so a
//! map assembled from journals is byte-identical to one computed in a single run.

use std::collections::btree_map::Entry;
use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{bail, Context as _};
use compactor_core::ccc::CccValues;
use compactor_core::map::{shard_cells, Sweep};
use compactor_core::modes::SteadyState;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

mod identity;

pub use identity::MapIdentity;
pub(crate) use identity::{scenario_values, AxisInfo, ScenarioInfo, SweepMode};

/// The `format` of a journal header.
pub(crate) const FORMAT: &str = "compactor-map-journal";
/// The journal format version (2: every line carries a `check`; 3: a cell's check covers the
/// header's fingerprint, and the fingerprint is of the scenario's values, not its text; 4: the
/// identity is the typed plan, its axes the core's `AxisParam` and its settings with the
/// infinities written as `"inf"`, where 3 wrote `null`; 5: the classification options carry the
/// chaos horizon, so a map of 4 would mix labels of two classifiers; 6: a cell carries its
/// compaction values, which a cell of 5 lacks, so a resumed map of 5 would write empty ones; 7: a
/// rocking cell's double impact needs a dip of the total soil force (and carries `dip_ratio`), its
/// cells carry compaction values, and a failed sampling run is flagged, so a resumed map of 6
/// would mix two criteria).
pub(crate) const FORMAT_VERSION: u32 = 7;

/// FNV-1a, 64 bit: a hash that is the same on every platform and Rust version.
pub(crate) fn fnv1a(bytes: &[u8]) -> u64 {
    fnv1a_parts(&[bytes])
}

/// [`fnv1a`] of the concatenation of `parts`.
fn fnv1a_parts(parts: &[&[u8]]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in parts.iter().flat_map(|p| p.iter()) {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The check of a line whose JSON without its check is `plain`, tied to `tie` (the header's
/// fingerprint for a cell, nothing for the header itself).
fn check_of(tie: &str, plain: &str) -> String {
    let parts: &[&[u8]] = if tie.is_empty() {
        &[plain.as_bytes()]
    } else {
        &[tie.as_bytes(), b"\n", plain.as_bytes()]
    };
    format!("{:016x}", fnv1a_parts(parts))
}

/// The first line of a journal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapHeader {
    /// Always [`FORMAT`].
    pub(crate) format: String,
    /// Always [`FORMAT_VERSION`].
    pub(crate) format_version: u32,
    /// [`MapIdentity::fingerprint`] of `identity`.
    pub fingerprint: String,
    /// `(K, N)` for a shard file, `None` for a whole map.
    pub shard: Option<(usize, usize)>,
    /// The map.
    pub identity: MapIdentity,
    /// FNV-1a 64 of the header's JSON without this field, hex (see `with_check`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) check: Option<String>,
}

impl MapHeader {
    /// A header for `identity` (and a shard, if any).
    pub(crate) fn new(identity: MapIdentity, shard: Option<(usize, usize)>) -> Self {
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
    pub(crate) fn holds(&self, cell: usize) -> bool {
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

    /// The cells this file holds when finished, per direction: every cell for a whole map; a
    /// shard's every N-th cell (whole lines along frequency for sweeps).
    pub(crate) fn target_cells(&self) -> Vec<usize> {
        let id = &self.identity;
        let n = id.num_cells();
        let (k, of) = self.shard.unwrap_or((0, 1));
        if id.sweep == SweepMode::None {
            shard_cells(n, k, of)
        } else {
            let nf = id.axes[0].values.len();
            shard_cells(n / nf, k, of)
                .into_iter()
                .flat_map(|l| l * nf..(l + 1) * nf)
                .collect()
        }
    }
}

/// A line's JSON with its `check` (FNV-1a 64 of `tie` and the JSON without it, see
/// [`check_of`]): `value` must serialise a `check: None` as nothing, and `set` puts the check
/// in.
fn with_check<T: Serialize>(
    value: &mut T,
    set: impl Fn(&mut T, Option<String>),
    tie: &str,
) -> serde_json::Result<String> {
    set(value, None);
    let plain = serde_json::to_string(value)?;
    set(value, Some(check_of(tie, &plain)));
    let line = serde_json::to_string(value);
    set(value, None);
    line
}

/// Whether a parsed line's `check` matches its content: `Err` with what is wrong.
fn verify<T: Serialize>(
    value: &mut T,
    take: impl Fn(&mut T) -> Option<String>,
    tie: &str,
) -> Result<(), String> {
    let Some(stored) = take(value) else {
        return Err("the line has no `check` (was it written by hand?)".into());
    };
    let plain = serde_json::to_string(value).map_err(|e| e.to_string())?;
    let actual = check_of(tie, &plain);
    if actual == stored {
        Ok(())
    } else if tie.is_empty() {
        Err(format!(
            "its check {stored} does not match its content ({actual}): the line was edited or \
             damaged"
        ))
    } else {
        Err(format!(
            "its check {stored} does not match its content with this journal's fingerprint \
             {tie} ({actual}): the line was edited or damaged, or copied from the journal of \
             another map"
        ))
    }
}

impl MapHeader {
    /// The header line (without the newline), with its check.
    pub fn to_line(&self) -> serde_json::Result<String> {
        with_check(&mut self.clone(), |h, c| h.check = c, "")
    }
}

/// A float as JSON: a number, `null` for NaN, `"inf"` / `"-inf"`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Float(pub f64);

impl Float {}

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
pub(crate) fn sweep_name(s: Option<Sweep>) -> &'static str {
    match s {
        None => "none",
        Some(Sweep::Up) => "up",
        Some(Sweep::Down) => "down",
    }
}

/// One finished cell: a journal line. The figures are the core's [`SteadyState`], which
/// persists itself (NaN and infinities included), so a new figure needs no edit here.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellRecord {
    /// Cell index (first axis fastest).
    pub(crate) cell: usize,
    /// Sweep direction: `up`, `down`, or absent for independent cells.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) sweep: Option<String>,
    /// The cell's classification.
    #[serde(flatten)]
    pub(crate) class: SteadyState,
    /// Its compaction values (the core's `CccValues`), absent when it has none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) compaction: Option<CccValues>,
    /// FNV-1a 64 of the header's fingerprint and the record's JSON without this field, hex.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) check: Option<String>,
}

impl CellRecord {
    /// The record of cell `cell` of direction `sweep`.
    pub(crate) fn new(cell: usize, sweep: Option<Sweep>, c: &MapCell) -> Self {
        Self {
            cell,
            sweep: sweep.map(|s| sweep_name(Some(s)).to_string()),
            class: c.class.clone(),
            compaction: c.compaction,
            check: None,
        }
    }

    /// The journal line (without the newline), with its check, for the journal whose header
    /// has `fingerprint`.
    pub fn to_line(&self, fingerprint: &str) -> serde_json::Result<String> {
        with_check(&mut self.clone(), |r, c| r.check = c, fingerprint)
    }

    /// The direction, parsed.
    pub(crate) fn direction(&self) -> anyhow::Result<Option<Sweep>> {
        match self.sweep.as_deref() {
            None => Ok(None),
            Some("up") => Ok(Some(Sweep::Up)),
            Some("down") => Ok(Some(Sweep::Down)),
            Some(s) => bail!("unknown sweep `{s}` (expected up or down)"),
        }
    }

    /// Back to the core's types.
    pub(crate) fn map_cell(&self) -> MapCell {
        MapCell {
            class: self.class.clone(),
            compaction: self.compaction,
        }
    }
}

/// What a map holds of one cell: the core's `CellResult` without its coordinates, which the
/// map's identity gives.
#[derive(Debug, Clone, PartialEq)]
pub struct MapCell {
    /// Verdict and figures.
    pub(crate) class: SteadyState,
    /// The compaction values of its steady state, if it has them.
    pub(crate) compaction: Option<CccValues>,
}

impl From<SteadyState> for MapCell {
    /// A cell without compaction values.
    fn from(class: SteadyState) -> Self {
        Self {
            class,
            compaction: None,
        }
    }
}

impl From<compactor_core::map::CellResult> for MapCell {
    fn from(r: compactor_core::map::CellResult) -> Self {
        Self {
            class: r.outcome.into_row(),
            compaction: r.compaction,
        }
    }
}

/// Cells of a map keyed by (direction, cell index).
pub(crate) type CellSet = BTreeMap<(u8, usize), MapCell>;

/// The key of a cell in a [`CellSet`]: directions in the order up/none, down.
pub(crate) fn key(sweep: Option<Sweep>, cell: usize) -> (u8, usize) {
    (u8::from(sweep == Some(Sweep::Down)), cell)
}

/// A journal as read from disk.
#[derive(Debug)]
pub struct JournalFile {
    /// Where it was read from.
    pub(crate) path: PathBuf,
    /// Its header.
    pub header: MapHeader,
    /// Its cells (a cell written twice, identically, is one cell).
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
    let open = || -> anyhow::Result<Box<dyn BufRead>> {
        let file = File::open(path).with_context(|| format!("cannot open `{}`", path.display()))?;
        Ok(Box::new(BufReader::new(file)))
    };
    read_from(&open, path)
}

/// [`read`] on a journal held in memory; `path` names it in errors and becomes
/// `JournalFile::path`. Nothing is read from or written to disk (the fuzz target
/// `fuzz/fuzz_targets/journal.rs` calls it).
pub fn parse_bytes(bytes: &[u8], path: &Path) -> anyhow::Result<JournalFile> {
    read_from(&|| Ok(Box::new(bytes)), path)
}

/// [`read`] from the reader `open` gives; `open` is called again only to find the first line
/// of a cell written twice with different figures (the lines are not kept).
fn read_from<'a>(
    open: &dyn Fn() -> anyhow::Result<Box<dyn BufRead + 'a>>,
    path: &Path,
) -> anyhow::Result<JournalFile> {
    let what = || format!("`{}`", path.display());
    let mut reader = open()?;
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
        match cells.entry(k) {
            Entry::Vacant(e) => {
                e.insert(c);
            }
            // A resumed sweep computes a line again from its start: the same figures, one cell.
            Entry::Occupied(e) if same_figures(e.get(), &c) => {}
            Entry::Occupied(_) => {
                let first = first_line_of(open, k)
                    .map_or("an earlier line".to_string(), |n| format!("line {n}"));
                bail!(
                    "{}: {first} and line {number} both hold cell {}{}, with different figures \
                     (two runs wrote into the journal at once, or a line was copied in); the \
                     map cannot tell which is right: delete both lines and run the map again \
                     with --resume to compute the cell again",
                    what(),
                    k.1,
                    direction_words(k, &header)
                );
            }
        }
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

/// Whether two records of one cell say the same (as their lines would be written).
fn same_figures(a: &MapCell, b: &MapCell) -> bool {
    let text = |c: &MapCell| serde_json::to_string(&(&c.class, &c.compaction));
    match (text(a), text(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

/// ` (sweep up)` for a cell of a sweep, nothing otherwise.
fn direction_words(k: (u8, usize), header: &MapHeader) -> String {
    if header.identity.sweep == SweepMode::None {
        return String::new();
    }
    let dir = if k.0 == 1 { Sweep::Down } else { Sweep::Up };
    format!(" (sweep {})", sweep_name(Some(dir)))
}

/// The number of the first line that holds cell `k`, reading the journal again.
fn first_line_of<'a>(
    open: &dyn Fn() -> anyhow::Result<Box<dyn BufRead + 'a>>,
    k: (u8, usize),
) -> Option<usize> {
    #[derive(Deserialize)]
    struct Which {
        cell: usize,
        #[serde(default)]
        sweep: Option<String>,
    }
    let reader = open().ok()?;
    reader
        .split(b'\n')
        .map_while(Result::ok)
        .enumerate()
        .skip(1)
        .find(|(_, line)| {
            serde_json::from_slice::<Which>(line).is_ok_and(|w| {
                let down = w.sweep.as_deref() == Some("down");
                (u8::from(down), w.cell) == k
            })
        })
        .map(|(i, _)| i + 1)
}

fn read_header(line: &[u8]) -> anyhow::Result<MapHeader> {
    /// The format alone, read before the rest: another version's header says so instead of
    /// failing to read (or, worse, reading with another meaning).
    #[derive(Deserialize)]
    struct Format {
        format: String,
        format_version: u32,
    }
    let not_a_header = "line 1 is not a compactor map journal header (was this file written by \
                        `compactor map`?)";
    let format: Format = serde_json::from_slice(line)
        .ok()
        .filter(|f: &Format| f.format == FORMAT && line.last() == Some(&b'\n'))
        .context(not_a_header)?;
    if format.format_version < FORMAT_VERSION {
        bail!(
            "journal format version {}, of an earlier compactor, whose header this one does not \
             read: this compactor reads version {FORMAT_VERSION}; finish the map with the \
             compactor that wrote it, or start it over (delete the file, or choose another \
             --out)",
            format.format_version
        );
    }
    if format.format_version != FORMAT_VERSION {
        bail!(
            "journal format version {} (this compactor reads version {FORMAT_VERSION}; run the \
             map again with the compactor that wrote it, or start it over)",
            format.format_version
        );
    }
    let mut header: MapHeader =
        serde_json::from_slice(line).map_err(|e| anyhow::anyhow!("line 1 (the header): {e}"))?;
    verify(&mut header, |h| h.check.take(), "")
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
) -> anyhow::Result<((u8, usize), MapCell)> {
    let mut r: CellRecord = serde_json::from_slice(line)?;
    verify(&mut r, |r| r.check.take(), &header.fingerprint).map_err(|e| {
        anyhow::anyhow!(
            "{e}; delete the line and run the map again with --resume to compute cell {} again",
            r.cell
        )
    })?;
    let dir = r.direction()?;
    if !header.identity.sweep.directions().contains(&dir) {
        bail!(
            "cell {} is of the sweep `{}`, which the map (--sweep {}) does not run",
            r.cell,
            sweep_name(dir),
            sweep_name_of(header.identity.sweep)
        );
    }
    if r.cell >= ncells {
        bail!("cell {} is outside the map's {ncells} cells", r.cell);
    }
    if !header.holds(r.cell) {
        let (k, n) = header.shard.unwrap_or((0, 1));
        bail!("cell {} is not one of shard {k}/{n}'s cells", r.cell);
    }
    Ok((key(dir, r.cell), r.map_cell()))
}

/// `--sweep`'s word for `mode`.
fn sweep_name_of(mode: SweepMode) -> &'static str {
    match mode {
        SweepMode::None => "none",
        SweepMode::Up => "up",
        SweepMode::Down => "down",
        SweepMode::Both => "both",
    }
}

/// A journal open for appending; shareable between threads. Its writer holds the map's
/// [`crate::lock::WriterLock`] (`compactor map` takes it before the journal is read or
/// created), so no other process writes into the file.
pub(crate) struct JournalWriter {
    path: PathBuf,
    /// The header's fingerprint, which every cell's check covers.
    fingerprint: String,
    file: Mutex<File>,
    error: Mutex<Option<std::io::Error>>,
}

impl JournalWriter {
    /// Starts a new journal at `path` (replacing any file there) with `header`.
    pub(crate) fn create(path: &Path, header: &MapHeader) -> anyhow::Result<Self> {
        let mut file = File::create(path)
            .with_context(|| format!("cannot create the journal `{}`", path.display()))?;
        let mut line = header.to_line()?;
        line.push('\n');
        file.write_all(line.as_bytes())
            .with_context(|| format!("writing `{}`", path.display()))?;
        Ok(Self::wrap(path, &header.fingerprint, file))
    }

    /// Continues the journal `j` (already read): cuts a torn last line, then appends.
    pub(crate) fn append_to(j: &JournalFile) -> anyhow::Result<Self> {
        let mut file = OpenOptions::new()
            .write(true)
            .open(&j.path)
            .with_context(|| format!("cannot open `{}` for appending", j.path.display()))?;
        file.set_len(j.valid_len)
            .and_then(|()| file.seek(SeekFrom::End(0)).map(|_| ()))
            .with_context(|| format!("cannot cut the torn last line of `{}`", j.path.display()))?;
        Ok(Self::wrap(&j.path, &j.header.fingerprint, file))
    }

    fn wrap(path: &Path, fingerprint: &str, file: File) -> Self {
        Self {
            path: path.to_path_buf(),
            fingerprint: fingerprint.to_string(),
            file: Mutex::new(file),
            error: Mutex::new(None),
        }
    }

    /// Appends one cell (one `write` of one line; the OS has it when this returns). An I/O
    /// error is kept for [`finish`](Self::finish), not raised: the map goes on.
    pub(crate) fn append(&self, record: &CellRecord) {
        let mut line = match record.to_line(&self.fingerprint) {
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
    pub(crate) fn finish(self) -> anyhow::Result<()> {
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
    use super::identity::test_identity as identity;
    use super::*;
    use compactor_core::map::{CellError, CellOutcome};
    use compactor_core::ParamError;

    /// The table row of a cell whose parameters are out of range, as a map writes it.
    fn failed_row(field: &str) -> SteadyState {
        let e = ParamError {
            field: field.into(),
            value: -1.0,
            expected: "a finite value > 0".into(),
        };
        CellOutcome::Failed(CellError::Param(e).into()).into_row()
    }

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
        let failed = failed_row("soil.stiffness_n_per_m");
        let r = CellRecord::new(7, Some(Sweep::Down), &failed.clone().into());
        let s = serde_json::to_string(&r).unwrap();
        let back: CellRecord = serde_json::from_str(&s).unwrap();
        let c = back.map_cell().class;
        assert_eq!(c.mode, compactor_core::modes::Mode::Failed);
        assert_eq!(c.error, failed.error);
        assert!(c.peak_force_n.is_nan());
        assert_eq!(back.direction().unwrap(), Some(Sweep::Down));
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
            let mut c = failed_row("x");
            c.periods_run = 100 + i as u64;
            w.append(&CellRecord::new(i, None, &c.into()));
        }
        w.finish().unwrap();
    }

    /// Issue 12: journal and shard records carry a checksum and the header's identity is
    /// checked against its content, so an edited or damaged record is reported, not merged.
    #[test]
    fn edited_records_and_headers_are_reported_with_their_line() {
        let path = tmp("check");
        let header = MapHeader::new(identity(), None);
        write_journal(&path, &header, &[0, 1, 2]);
        let j = read(&path).unwrap();
        assert_eq!((j.cells.len(), j.torn_tail), (3, false));
        assert_eq!(j.cells[&key(None, 2)].class.periods_run, 102);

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

    /// Issue 23: a valid line of another map's journal (frame 2's cell in frame 1's journal)
    /// was read as this map's cell; its check now covers the header's fingerprint.
    #[test]
    fn a_line_copied_from_another_maps_journal_is_refused() {
        let (ours, theirs) = (tmp("ours"), tmp("theirs"));
        let header = MapHeader::new(identity(), None);
        let mut other = identity();
        other.scenario.name = "frame2".into();
        write_journal(&ours, &header, &[0, 1, 2]);
        write_journal(&theirs, &MapHeader::new(other, None), &[0, 1, 2]);
        let text = std::fs::read_to_string(&ours).unwrap();
        let foreign = std::fs::read_to_string(&theirs).unwrap();
        let (mine, copied) = (
            text.lines().nth(2).unwrap(),
            foreign.lines().nth(2).unwrap(),
        );
        std::fs::write(&ours, text.replacen(mine, copied, 1)).unwrap();
        let e = format!("{:#}", read(&ours).unwrap_err());
        assert!(
            e.contains("line 3") && e.contains("copied from the journal of another map"),
            "{e}"
        );
        for p in [ours, theirs] {
            std::fs::remove_file(p).unwrap();
        }
    }

    /// Issue 23: with two different lines for one cell the first won without a word; they are
    /// refused now, naming both lines. The same line twice is one cell.
    #[test]
    fn two_different_lines_for_one_cell_are_refused_naming_both() {
        let path = tmp("twice");
        let header = MapHeader::new(identity(), None);
        write_journal(&path, &header, &[0, 1, 2]);
        let text = std::fs::read_to_string(&path).unwrap();
        let cell1 = text.lines().nth(2).unwrap().to_string();
        std::fs::write(&path, format!("{text}{cell1}\n")).unwrap();
        let j = read(&path).unwrap();
        assert_eq!(j.cells.len(), 3, "an identical line is one cell");

        let mut c = failed_row("x");
        c.periods_run = 555;
        let other = CellRecord::new(1, None, &c.into())
            .to_line(&header.fingerprint)
            .unwrap();
        std::fs::write(&path, format!("{text}{other}\n")).unwrap();
        let e = format!("{:#}", read(&path).unwrap_err());
        assert!(
            e.contains("line 3 and line 5 both hold cell 1, with different figures"),
            "{e}"
        );
        let bytes = std::fs::read(&path).unwrap();
        let e = format!("{:#}", parse_bytes(&bytes, &path).unwrap_err());
        assert!(e.contains("line 3 and line 5"), "{e}");
        std::fs::remove_file(&path).unwrap();
    }

    /// A journal of the previous format (lines not tied to their map) gets a message saying
    /// what it is and what to do, not a parse error.
    #[test]
    fn a_journal_of_the_previous_format_is_named_as_such() {
        let path = tmp("v2");
        let mut header = MapHeader::new(identity(), None);
        header.format_version = 2;
        write_journal(&path, &header, &[0]);
        let e = format!("{:#}", read(&path).unwrap_err());
        assert!(
            e.contains("journal format version 2, of an earlier compactor")
                && e.contains("start it over"),
            "{e}"
        );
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
