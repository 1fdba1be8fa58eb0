//! Outputs given as something other than a plain file: `--csv /dev/null` (or another device or
//! FIFO) is written into and stays what it was, a `--csv` symbolic link stays a link and the
//! file it names gets the table, and a directory where a file belongs (or a device where a
//! directory belongs) is an error that names it before any cell is computed.

use std::process::Output;

use crate::common::{compactor, map_cmd, names, s, text};

fn tmp_dir(tag: &str) -> crate::common::Scratch {
    crate::common::tmp_dir_in("special", tag)
}

/// The smallest map, one cell of the bundled frame 1, into `out` with its table at `csv`.
fn map(out: &std::path::Path, csv: &str) -> Output {
    map_cmd()
        .scenario("frame1")
        .freq("50")
        .max_periods("300")
        .quiet()
        .out(s(out))
        .arg("--csv", csv)
        .run()
}

#[cfg(unix)]
#[test]
fn map_csv_to_a_symlink_keeps_the_link_and_fills_its_target() {
    use std::os::unix::fs::symlink;
    let dir = tmp_dir("link");
    std::fs::create_dir(dir.join("real")).unwrap();
    std::fs::write(dir.join("real/map.csv"), "old\n").unwrap();
    symlink("real/map.csv", dir.join("link.csv")).unwrap();
    let o = map(&dir.join("out"), s(&dir.join("link.csv")));
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let link = dir.join("link.csv");
    assert!(link.symlink_metadata().unwrap().file_type().is_symlink());
    let table = std::fs::read_to_string(dir.join("real/map.csv")).unwrap();
    assert!(
        table.lines().count() == 2 && table.contains("50"),
        "{table}"
    );
    assert_eq!(
        names(&dir.join("real")),
        ["map.csv"],
        "no temporary file left"
    );
}

#[cfg(unix)]
#[test]
fn map_csv_to_dev_null_writes_into_it() {
    use std::os::unix::fs::{symlink, FileTypeExt};
    let dir = tmp_dir("null");
    // First a link of this test's own to /dev/null: a tool that replaced what it is given would
    // replace this link and fail here, before it could replace /dev/null itself as root.
    symlink("/dev/null", dir.join("null.csv")).unwrap();
    let o = map(&dir.join("a"), s(&dir.join("null.csv")));
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let link = dir.join("null.csv").symlink_metadata().unwrap();
    assert!(
        link.file_type().is_symlink(),
        "the link to /dev/null was replaced"
    );

    let o = map(&dir.join("b"), "/dev/null");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let null = std::fs::metadata("/dev/null").unwrap();
    assert!(null.file_type().is_char_device(), "/dev/null: {null:?}");
    // The map's other files are in --out as always.
    assert!(dir.join("b/map.json").is_file() && !dir.join("b/map.csv").exists());
}

#[test]
fn a_directory_as_csv_fails_before_the_map() {
    let dir = tmp_dir("dir");
    std::fs::create_dir(dir.join("tables")).unwrap();
    let tables = dir.join("tables");
    // It fails before the first cell: no journal.
    let o = map_cmd()
        .scenario("frame1")
        .freq("40..60:2")
        .quiet()
        .out(s(&dir.join("out")))
        .arg("--csv", s(&tables))
        .run();
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let err = text(&o);
    assert!(
        err.contains(s(&tables)) && err.contains("is a directory; expected a file"),
        "{err}"
    );
    assert!(!dir.join("out/journal.jsonl").exists(), "the map ran");
    assert!(tables.is_dir());
}

#[cfg(unix)]
#[test]
fn a_device_as_out_directory_is_an_error_that_names_it() {
    use std::os::unix::fs::FileTypeExt;
    let o = map_cmd()
        .scenario("frame1")
        .freq("50")
        .quiet()
        .out("/dev/null")
        .run();
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let err = text(&o);
    assert!(
        err.contains("`/dev/null` is a character device, not a directory"),
        "{err}"
    );
    assert!(std::fs::metadata("/dev/null")
        .unwrap()
        .file_type()
        .is_char_device());
}

#[cfg(unix)]
#[test]
fn synth_to_a_device_fails_before_the_simulation() {
    // Through a link of this test's own, so that a tool that replaced it would not replace
    // /dev/null itself. A recording's layout goes beside it: it cannot go to a device.
    let dir = tmp_dir("synth");
    let rec = dir.join("rec.csv");
    std::os::unix::fs::symlink("/dev/null", &rec).unwrap();
    let o = compactor(&[
        "synth",
        "--scenario",
        "frame1",
        "--seconds",
        "1",
        "--quiet",
        "--force",
        "--out",
        s(&rec),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let err = text(&o);
    assert!(
        err.contains(&format!("--out {}: expected a file path", rec.display())),
        "{err}"
    );
    assert_eq!(names(&dir), ["rec.csv"]);
}
