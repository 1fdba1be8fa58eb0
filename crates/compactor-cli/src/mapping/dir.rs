//! What a map's output directory holds before a run writes into it, and whether it may:
//! `compactor map` (its journal, resumed or started, and the files of a merged map) and
//! `compactor merge` (the same checks for the files it writes) refuse another map's files
//! with the same words, and take the directory's [`WriterLock`] first.

use std::path::Path;

use anyhow::{bail, Context as _};

use crate::context::Context;
use crate::journal::{self, key, CellSet, JournalFile, JournalWriter, MapHeader, MapIdentity};
use crate::lock::WriterLock;

/// The journal of a whole map in its directory; its lock guards the map's files too.
pub(crate) const JOURNAL: &str = "journal.jsonl";

/// Takes the lock of the journal `name` in `dir` (for a whole map, [`JOURNAL`]: the map's
/// files too), warning when the file system has none.
pub(crate) fn lock(ctx: &mut Context, dir: &Path, name: &str) -> anyhow::Result<WriterLock> {
    let what = if name == JOURNAL {
        format!("the map in `{}`", dir.display())
    } else {
        format!("`{}`", dir.join(name).display())
    };
    let lock = WriterLock::acquire(dir, name, &what)?;
    if let Some(why) = lock.unsupported() {
        ctx.warn(why);
    }
    Ok(lock)
}

/// What differs between the map of journal `j` and `header`'s, in words.
fn differences(j: &JournalFile, header: &MapHeader) -> String {
    let mut what = j.header.identity.differences(&header.identity);
    if j.header.shard != header.shard {
        what.push(format!("shard {:?} vs {:?}", j.header.shard, header.shard));
    }
    if what.is_empty() {
        "fingerprints differ".into()
    } else {
        what.join("; ")
    }
}

/// Whether `j` holds every cell of its own map (by its own header, not a new map's count).
fn is_complete(j: &JournalFile) -> bool {
    let targets = j.header.target_cells();
    j.header
        .identity
        .sweep
        .directions()
        .iter()
        .all(|&d| targets.iter().all(|&i| j.cells.contains_key(&key(d, i))))
}

/// The number of cells `j`'s map has when finished.
fn target_count(j: &JournalFile) -> usize {
    j.header.target_cells().len() * j.header.identity.sweep.directions().len()
}

/// Refuses the journal `j` at `jpath` when it is another map's with cells (finished or not),
/// naming what differs and the files to delete; `Ok(true)` when it is this map's with cells.
fn other_map(j: &JournalFile, jpath: &Path, header: &MapHeader) -> anyhow::Result<bool> {
    let dir = jpath.parent().unwrap_or(Path::new("."));
    let same = j.header.fingerprint == header.fingerprint && j.header.shard == header.shard;
    match (j.cells.is_empty(), same, is_complete(j)) {
        (true, _, _) => Ok(false),
        (false, true, _) => Ok(true),
        (false, false, true) => bail!(
            "`{}` holds a finished map of another map ({}): choose another --out, or delete \
             its files ({}) to replace it",
            dir.display(),
            differences(j, header),
            map_files_in(dir, jpath)
        ),
        (false, false, false) => bail!(
            "`{}` holds {} of the {} cells of another map, unfinished ({}): choose another \
             --out, or delete its files ({}) to start over",
            dir.display(),
            j.cells.len(),
            target_count(j),
            differences(j, header),
            map_files_in(dir, jpath)
        ),
    }
}

/// `compactor map`: reads (with `--resume`) or starts the journal `jpath` of `header`'s map,
/// whose run computes `targets` cells; returns the finished cells and the writer. The caller
/// holds the journal's lock. Without `--resume` a journal is replaced only when nothing is
/// lost: it is empty, or it is this very map, finished (and then a note says so).
pub(crate) fn open_journal(
    ctx: &mut Context,
    jpath: &Path,
    header: &MapHeader,
    resume: bool,
    targets: usize,
) -> anyhow::Result<(CellSet, JournalWriter)> {
    if !jpath.exists() {
        if resume {
            ctx.note(format!(
                "--resume: no journal `{}` yet, starting from the first cell",
                jpath.display()
            ));
        }
        return Ok((CellSet::new(), JournalWriter::create(jpath, header)?));
    }
    let read = journal::read(jpath);
    if resume {
        let j = read.context("--resume")?;
        if j.header.fingerprint != header.fingerprint || j.header.shard != header.shard {
            bail!(
                "--resume: `{}` is the journal of a different map ({}); resume with the same \
                 command line, or choose another --out for this one",
                jpath.display(),
                differences(&j, header)
            );
        }
        if j.torn_tail {
            ctx.note("--resume: dropped a torn last line of the journal (a cell in flight)");
        }
        ctx.note(format!(
            "--resume: {} of {} already done",
            j.cells.len(),
            crate::numfmt::plural(targets, "cell")
        ));
        let writer = JournalWriter::append_to(&j)?;
        return Ok((j.cells, writer));
    }
    let j = read.with_context(|| {
        format!(
            "`{}` is there but cannot be read as a map journal, so it is not replaced: delete it \
             or choose another --out",
            jpath.display()
        )
    })?;
    let dir = jpath.parent().unwrap_or(Path::new("."));
    if other_map(&j, jpath, header)? {
        if !is_complete(&j) {
            bail!(
                "`{}` holds {} of the {} cells of this map, unfinished: add --resume to continue \
                 it, or delete the file (or choose another --out) to start over",
                jpath.display(),
                j.cells.len(),
                targets
            );
        }
        ctx.note(format!(
            "`{}` holds this map, finished: computing it again and replacing its files (add \
             --resume to write the files from the journal without computing)",
            dir.display()
        ));
    }
    Ok((CellSet::new(), JournalWriter::create(jpath, header)?))
}

/// `compactor merge --out DIR`: refuses `dir` when it holds another map's journal or files,
/// with the words of `compactor map` into that directory; the files of this map (its journal
/// or an earlier merge) are replaced, and a note says so.
pub(crate) fn check_merge_target(
    ctx: &mut Context,
    dir: &Path,
    id: &MapIdentity,
) -> anyhow::Result<()> {
    let jpath = dir.join(JOURNAL);
    if !jpath.exists() {
        return check_finished_files(ctx, dir, id, "replacing them with the merged map");
    }
    let j = journal::read(&jpath).with_context(|| {
        format!(
            "`{}` is there but cannot be read as a map journal, so the map beside it is not \
             replaced: delete it or choose another --out",
            jpath.display()
        )
    })?;
    if other_map(&j, &jpath, &MapHeader::new(id.clone(), None))? {
        ctx.note(format!(
            "`{}` holds this map's journal: replacing its files with the merged map",
            dir.display()
        ));
    }
    Ok(())
}

/// Without a journal, the files of a finished map in `dir` (after `compactor merge` into it)
/// are replaced only by the same map (`doing` says how, in the note); another map is refused
/// before any cell is computed or written.
pub(crate) fn check_finished_files(
    ctx: &mut Context,
    dir: &Path,
    id: &MapIdentity,
    doing: &str,
) -> anyhow::Result<()> {
    let path = dir.join("map.json");
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(());
    };
    let doc = serde_json::from_str::<serde_json::Value>(&text).ok();
    let found = doc.as_ref().and_then(|v| {
        v.get("fingerprint")
            .and_then(|f| f.as_str())
            .map(str::to_string)
    });
    let partial = doc
        .as_ref()
        .and_then(|v| v.get("partial"))
        .and_then(|p| p.as_bool())
        .unwrap_or(false);
    if partial && found.as_deref() == Some(id.fingerprint().as_str()) {
        ctx.note(format!(
            "`{}` holds a partial preview of this map (compactor merge --partial): {doing}",
            dir.display()
        ));
        return Ok(());
    }
    if found.as_deref() == Some(id.fingerprint().as_str()) {
        ctx.note(format!(
            "`{}` holds the files of this map, finished: {doing}",
            dir.display()
        ));
        return Ok(());
    }
    bail!(
        "`{}` holds the files of another map (map.json{}): choose another --out, or delete \
         its files ({}) to replace it",
        dir.display(),
        found
            .map(|f| format!(", fingerprint {f}"))
            .unwrap_or_default(),
        map_files_in(dir, &dir.join(JOURNAL))
    )
}

/// The files of the map in `dir` that are there, in backquotes, for advice that must work when
/// followed: the journal `journal`, `map.json` and the files `map.json` lists. Deleting them
/// all is what lets another map into `dir` (the journal alone leaves `map.json`, which is
/// refused in turn).
fn map_files_in(dir: &Path, journal: &Path) -> String {
    let mut names: Vec<String> = Vec::new();
    if journal.is_file() {
        if let Some(n) = journal.file_name() {
            names.push(n.to_string_lossy().into_owned());
        }
    }
    let json = dir.join("map.json");
    if json.is_file() {
        names.push("map.json".into());
        let listed = std::fs::read_to_string(&json)
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v.get("files").and_then(|f| f.as_array()).cloned())
            .unwrap_or_default();
        for f in listed.iter().filter_map(|f| f.as_str()) {
            // Only plain names inside `dir`: map.json is read, not trusted with paths.
            let plain = Path::new(f).file_name().is_some_and(|n| n == f);
            if plain && dir.join(f).is_file() && !names.iter().any(|n| n == f) {
                names.push(f.to_string());
            }
        }
    }
    names
        .iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}
