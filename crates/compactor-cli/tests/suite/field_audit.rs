//! The field-data audit: what `field forces`, `field inspect`, `field orbit`, `compare` and `fit` say about a
//! default hold-down, gaps in the time column, a time column in the wrong unit and a window
//! outside the recording. Each test says in its first sentence what it checks.

use std::path::{Path, PathBuf};

use crate::common::{compactor, s, stderr, stdout, synth_frame1, text, tmp_dir_in};

/// `compactor synth` of frame 1 (51 Hz, 250 kg), `seconds` long, as a DAQ CSV into `dir`;
/// returns the recording and its layout.
fn synth_csv(dir: &Path, seconds: &str) -> (PathBuf, PathBuf) {
    let rec = dir.join("rec.csv");
    let layout = synth_frame1(&rec, "csv", seconds);
    (rec, layout)
}

/// The synthetic layout with its machine given as `scenario = "frame1"` (plus `extra` lines)
/// and without its load cell, written to `dir/name`.
fn scenario_layout_without_load_cell(
    layout: &Path,
    dir: &Path,
    name: &str,
    extra: &str,
) -> PathBuf {
    let text = std::fs::read_to_string(layout).unwrap();
    let (head, rest) = text.split_once("[machine]").unwrap();
    let (_, after) = rest.split_once("\n\n").unwrap();
    let body = format!("{head}[machine]\nscenario = \"frame1\"\n{extra}\n{after}");
    let cut = body.find("\n# Load cell").expect("a load cell section");
    let path = dir.join(name);
    std::fs::write(&path, &body[..cut]).unwrap();
    path
}

fn forces(rec: &Path, layout: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "field",
        "forces",
        s(rec),
        "--layout",
        s(layout),
        "--out",
        s(out),
    ];
    args.extend_from_slice(extra);
    compactor(&args)
}

/// A default hold-down is noted: a layout naming `scenario = "frame1"` (whose m_a is 350 kg)
/// without a load cell and without `machine.added_mass_kg` computes F_b with the documented
/// default of 0 kg, and says so with the value, the scenario's m_a and the key to set.
#[test]
fn a_default_hold_down_is_noted_with_its_value_and_the_key_to_set() {
    let dir = tmp_dir_in("audit", "hold-down");
    let (rec, layout) = synth_csv(&dir, "3");
    let bare = scenario_layout_without_load_cell(&layout, &dir, "bare.toml", "");
    let o = forces(&rec, &bare, &dir.join("f-bare"), &[]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let want = format!(
        "note: {}: no [load_cell] and no machine.added_mass_kg: F_b is computed with a hold-down \
         of m_a = 0 kg, the default (the scenario `frame1` gives the machine only; its m_a of 350 \
         kg is a model input and is not taken); set machine.added_mass_kg",
        bare.display()
    );
    assert!(err.contains(&want), "{err}");
    // The mean F_b is the static weight with m_a = 0: (385 + 295 + 20) kg g = 6.87 kN.
    assert!(stdout(&o).contains("mean F_b 6.8"), "{}", stdout(&o));
    // inspect says it too.
    let o = compactor(&["field", "inspect", s(&rec), "--layout", s(&bare)]);
    assert!(stderr(&o).contains(&want), "{}", text(&o));
    // An explicit value is the layout's own, 0 included: no note.
    for m in ["0.0", "250.0"] {
        let given = scenario_layout_without_load_cell(
            &layout,
            &dir,
            "given.toml",
            &format!("added_mass_kg = {m}"),
        );
        let o = forces(&rec, &given, &dir.join("f-given"), &[]);
        assert_eq!(o.status.code(), Some(0), "{}", text(&o));
        assert!(!stderr(&o).contains("added_mass_kg"), "{}", stderr(&o));
    }
    // compare (and fit, which shares the reading) note it as well.
    let o = compactor(&[
        "compare",
        s(&rec),
        "--layout",
        s(&bare),
        "--window",
        "1.0..1.3",
        "--scenario",
        "frame1",
        "--out",
        s(&dir.join("cmp")),
    ]);
    assert!(stderr(&o).contains(&want), "{}", text(&o));
}

/// A gap in the time column (300 rows, 94 ms, cut out of a recording) is noted by `field
/// forces` with where it is and how long, as `inspect` shows it, not only as samples missing
/// from one signal; F_b stays empty over the gap.
#[test]
fn a_gap_in_the_time_column_is_noted_with_where_and_how_long() {
    let dir = tmp_dir_in("audit", "gap");
    let (rec, layout) = synth_csv(&dir, "3");
    let body = std::fs::read_to_string(&rec).unwrap();
    let mut lines: Vec<&str> = body.split("\r\n").collect();
    // Rows 3200..3500 of the data (t = 1.0 .. 1.0934 s at 3200 Hz) are cut out.
    let first_cut = 2 + 3200;
    lines.drain(first_cut..first_cut + 300);
    let cut = dir.join("cut.csv");
    std::fs::write(&cut, lines.join("\r\n")).unwrap();
    let note = format!(
        "note: {}: 1 time gap in the time column (intervals over 2.5 times the sample interval): \
         t = 0.999688 .. 1.09375 s (94.1 ms, 300 samples missing); the signals are not bridged",
        cut.display()
    );
    let o = forces(&cut, &layout, &dir.join("f"), &[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(stderr(&o).contains(&note), "{}", stderr(&o));
    // With a window over the gap (read with its padding only) too; none for the whole file.
    let o = forces(
        &cut,
        &layout,
        &dir.join("fw"),
        &["--window", "0.5..1.5", "--read", "window"],
    );
    assert!(stderr(&o).contains(&note), "{}", stderr(&o));
    let o = forces(&rec, &layout, &dir.join("whole"), &[]);
    assert!(!stderr(&o).contains("time gap"), "{}", stderr(&o));
    // compare (and fit) read the same way.
    let o = compactor(&[
        "compare",
        s(&cut),
        "--layout",
        s(&layout),
        "--window",
        "1.5..1.8",
        "--scenario",
        "frame1",
        "--out",
        s(&dir.join("cmp")),
    ]);
    assert!(stderr(&o).contains(&note), "{}", text(&o));
    // field orbit integrates the accelerations: it notes the gap with what it does there, and
    // leaves the displacements in it empty.
    let o = compactor(&[
        "field",
        "orbit",
        s(&cut),
        "--layout",
        s(&layout),
        "--window",
        "0.8..1.3",
        "--out",
        s(&dir.join("orbit")),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let (head, _) = note.split_once("; the signals").unwrap();
    let want = format!("{head}; the displacements are empty there; for the integration");
    assert!(stderr(&o).contains(&want), "{}", stderr(&o));
    let csv = std::fs::read_to_string(dir.join("orbit/orbit.csv")).unwrap();
    let in_gap = csv
        .lines()
        .skip(1)
        .filter(|l| l.split(',').next().unwrap().parse::<f64>().unwrap() > 1.01)
        .find(|l| l.split(',').next().unwrap().parse::<f64>().unwrap() < 1.08)
        .unwrap();
    assert!(in_gap.ends_with(",,,,,,"), "{in_gap}");
}

/// The recording with every time value multiplied by 1000 (ms, still labelled s).
fn times_in_ms(rec: &Path, dir: &Path) -> PathBuf {
    let body = std::fs::read_to_string(rec).unwrap();
    let lines: Vec<String> = body
        .split("\r\n")
        .enumerate()
        .map(|(i, l)| match (i, l.split_once(';')) {
            (0 | 1, _) | (_, None) => l.to_string(),
            (_, Some((t, rest))) => {
                let t: f64 = t.replace(',', ".").parse().unwrap();
                format!("{};{rest}", format!("{:.4}", t * 1e3).replace('.', ","))
            }
        })
        .collect();
    let ms = dir.join("ms.csv");
    std::fs::write(&ms, lines.join("\r\n")).unwrap();
    ms
}

/// A time column in ms labelled as s (3000 "s", sampling 3.2 Hz, an exciter at 1.37 Hz) is
/// called implausible, with the factor that would make it plausible, by `inspect` (a warning,
/// exit 3), by `forces` before its ring-offset calibration fails, and by `field orbit`.
#[test]
fn a_time_column_in_ms_read_as_s_is_called_implausible_with_the_factor() {
    let dir = tmp_dir_in("audit", "ms");
    let (rec, layout) = synth_csv(&dir, "3");
    let ms = times_in_ms(&rec, &dir);
    let o = compactor(&["field", "inspect", s(&ms), "--layout", s(&layout)]);
    let out = stdout(&o);
    assert_eq!(o.status.code(), Some(3), "{}", text(&o));
    assert!(
        out.contains("\nverdict: every signal of the layout found")
            && out.contains(", but the time axis does not look like seconds: the signals are sampled at 3.20 Hz"),
        "{out}"
    );
    assert!(
        out.contains("are the times in ms read as s? Times 1000 times smaller give 3200 Hz"),
        "{out}"
    );
    assert!(
        out.contains("(the time column's unit: `ms` in the units row, or csv.time_unit = \"ms\""),
        "{out}"
    );
    assert!(stderr(&o).contains("warning: "), "{}", stderr(&o));
    // forces says so before the calibration's message.
    let o = forces(&ms, &layout, &dir.join("f"), &[]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    let (a, b) = (
        err.find("the time axis does not look like seconds")
            .expect(&err),
        err.find("cannot calibrate the proximity ring offset")
            .expect(&err),
    );
    assert!(a < b, "{err}");
    assert!(
        err.contains("Times 1000 times smaller give 3200 Hz and an exciter at 51"),
        "{err}"
    );
    // field orbit integrated it into displacements of kilometres with exit status 0.
    let o = compactor(&[
        "field",
        "orbit",
        s(&ms),
        "--layout",
        s(&layout),
        "--window",
        "800..1300",
        "--out",
        s(&dir.join("orbit")),
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(
        err.contains("the time axis does not look like seconds")
            && err.contains("Times 1000 times smaller give 3200 Hz and an exciter at 51"),
        "{err}"
    );
    // The same file with its time column in ms is fine.
    let labelled = dir.join("ms-labelled.csv");
    let body = std::fs::read_to_string(&ms).unwrap();
    let (names, rest) = body.split_once("\r\n").unwrap();
    let units = rest.strip_prefix("s;").unwrap();
    std::fs::write(&labelled, format!("{names}\r\nms;{units}")).unwrap();
    let fixed = dir.join("ms.toml");
    let lay = std::fs::read_to_string(&layout).unwrap();
    std::fs::write(
        &fixed,
        lay.replace("time_unit = \"s\"", "time_unit = \"ms\""),
    )
    .unwrap();
    let o = compactor(&["field", "inspect", s(&labelled), "--layout", s(&fixed)]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(
        !stdout(&o).contains("does not look like seconds"),
        "{}",
        stdout(&o)
    );
}

/// A window outside the recording is refused naming the recording's own first and last
/// sample (on a 6 s recording, 0 and 5.9997 s), not the padded read's span nor a rounded
/// end.
#[test]
fn window_errors_give_the_recordings_own_first_and_last_sample() {
    let dir = tmp_dir_in("audit", "window");
    let (rec, layout) = synth_csv(&dir, "6");
    for cmd in ["compare", "fit"] {
        for window in ["-1..0.5", "0..6"] {
            let o = compactor(&[
                cmd,
                s(&rec),
                "--layout",
                s(&layout),
                "--window",
                window,
                "--scenario",
                "frame1",
                "--out",
                s(&dir.join("out")),
            ]);
            let t = text(&o);
            assert_eq!(o.status.code(), Some(1), "{cmd} {window}: {t}");
            assert!(
                t.contains(&format!(
                    "--window {}: expected a window FROM..TO inside the recording's \
                     0.0000..5.9996 s (its first and last sample",
                    window
                )),
                "{cmd} {window}: {t}"
            );
        }
    }
}

/// `field orbit` of a recording with a clipped acceleration warns of the clipped samples in the
/// same words as `field forces` of the same file.
#[test]
fn field_orbit_warns_of_clipped_samples_as_field_forces_does() {
    let dir = tmp_dir_in("audit", "orbit-clip");
    let (rec, layout) = synth_csv(&dir, "2");
    let body = std::fs::read_to_string(&rec).unwrap();
    let mut lines: Vec<String> = body.split("\r\n").map(String::from).collect();
    let head: Vec<&str> = lines[0].split(';').collect();
    let col = head.iter().position(|c| *c == "BP_VL_Z").unwrap();
    for line in &mut lines[3000..3010] {
        let mut cells: Vec<&str> = line.split(';').collect();
        cells[col] = "200,000";
        *line = cells.join(";");
    }
    let clipped = dir.join("clipped.csv");
    std::fs::write(&clipped, lines.join("\r\n")).unwrap();
    let with_range = dir.join("range.toml");
    let ranged = std::fs::read_to_string(&layout).unwrap().replacen(
        "vertical = { column = \"BP_VL_Z\"",
        "range_g = 200.0\nvertical = { column = \"BP_VL_Z\"",
        1,
    );
    std::fs::write(&with_range, ranged).unwrap();
    let want = format!(
        "warning: {}: 10 samples of `BP_VL.up` (column `BP_VL_Z`) within 0.5 % of the sensor's \
         ±200 g range",
        clipped.display()
    );
    let o = forces(&clipped, &with_range, &dir.join("f"), &[]);
    assert_eq!(o.status.code(), Some(3), "{}", text(&o));
    assert!(stderr(&o).contains(&want), "{}", stderr(&o));
    let orbit = |layout: &Path, out: &str| {
        compactor(&[
            "field",
            "orbit",
            s(&clipped),
            "--layout",
            s(layout),
            "--window",
            "0.6..1.2",
            "--out",
            s(&dir.join(out)),
        ])
    };
    let o = orbit(&with_range, "o");
    assert_eq!(o.status.code(), Some(3), "{}", text(&o));
    assert!(stderr(&o).contains(&want), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("(the displacements are wrong where every plate sensor clips)"),
        "{}",
        stderr(&o)
    );
    // Without a range in the layout nothing is known to clip.
    let o = orbit(&layout, "o2");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    // A clipped frame sensor is not used by the orbits: forces warn of it, orbit does not.
    let frame = with_range.with_file_name("frame.toml");
    let ranged = std::fs::read_to_string(&layout).unwrap().replacen(
        "vertical = { column = \"Rahmen_Z\"",
        "range_g = 0.5\nvertical = { column = \"Rahmen_Z\"",
        1,
    );
    assert!(ranged.contains("range_g = 0.5"), "{ranged}");
    std::fs::write(&frame, ranged).unwrap();
    let o = forces(&clipped, &frame, &dir.join("f2"), &[]);
    assert!(stderr(&o).contains("`Rahmen"), "{}", text(&o));
    let o = orbit(&frame, "o3");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
}

/// A new-user review: `field forces` of a 0.2 s recording printed `mode timeline: 0 windows of
/// 0.5 s:  (modes.csv, modes.png)` and wrote no modes.png. It now says there is no window and
/// why, and names only the timeline files it wrote.
#[test]
fn a_recording_shorter_than_one_timeline_window_says_so_and_names_only_what_is_written() {
    let dir = tmp_dir_in("audit", "short");
    let (rec, layout) = synth_csv(&dir, "0.2");
    let out = dir.join("out");
    let o = forces(&rec, &layout, &out, &[]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(0), "{t}");
    let line = stdout(&o)
        .lines()
        .find(|l| l.starts_with("mode timeline:"))
        .unwrap_or_else(|| panic!("no timeline line: {t}"))
        .to_string();
    assert!(
        line.starts_with("mode timeline: no window: the data read spans 0.")
            && line.ends_with(" s, shorter than one 0.5 s window (modes.csv with its header only)"),
        "{line}"
    );
    assert!(!out.join("modes.png").exists() && !out.join("modes.svg").exists());
    let csv = std::fs::read_to_string(out.join("modes.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1, "{csv}");

    // A recording with windows names every timeline file, and each exists.
    let longer = dir.join("longer");
    std::fs::create_dir_all(&longer).unwrap();
    let (rec, layout) = synth_csv(&longer, "1.2");
    let out = dir.join("out2");
    let o = forces(&rec, &layout, &out, &[]);
    let line = stdout(&o)
        .lines()
        .find(|l| l.starts_with("mode timeline:"))
        .unwrap()
        .to_string();
    assert!(
        line.starts_with("mode timeline: 2 windows of 0.5 s: ")
            && line.ends_with(" (modes.csv, modes.png, modes.svg)"),
        "{line}"
    );
    for f in ["modes.csv", "modes.png", "modes.svg"] {
        assert!(out.join(f).exists(), "{f}");
    }
}

/// A new-user review: `field forces --window 5.5..7` of a 6 s recording clipped the window
/// to the recording and exited 0 without a word, while `compare --window 5.8..9` refused it.
/// `compare` and `fit` still refuse (fewer periods would change the comparison); `field
/// forces` and `field orbit`, which show what is there, clip with a warning (exit 3) naming
/// the recording's last sample and the window used.
#[test]
fn a_window_past_the_end_is_clipped_with_a_warning_by_field_forces_and_orbit() {
    let dir = tmp_dir_in("audit", "clip");
    let (rec, layout) = synth_csv(&dir, "6");
    let out = dir.join("out");
    let o = forces(&rec, &layout, &out, &["--window", "5.5..7"]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(3), "{t}");
    let warning = "warning: --window 5.5..7: reaches past the recording (its last sample is at \
                   t = 5.99969 s): clipped, the window used is t = 5.5 .. 5.99969 s (0.49969 s of \
                   the 1.5 s asked for; choose a window inside the recording's t = 0 .. 5.99969 s)";
    assert_eq!(t.matches(warning).count(), 1, "{t}");
    let csv = std::fs::read_to_string(out.join("forces.csv")).unwrap();
    let last: f64 = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((last - 5.9996875).abs() < 1e-9, "{last}");

    let o = forces(
        &rec,
        &layout,
        &dir.join("out-before"),
        &["--window", "-0.5..0.3"],
    );
    let t = text(&o);
    assert_eq!(o.status.code(), Some(3), "{t}");
    assert!(
        t.contains("warning: --window -0.5..0.3: reaches past the recording (its first sample is at t = 0 s): clipped, the window used is t = 0 .. 0.3 s"),
        "{t}"
    );

    let o = forces(
        &rec,
        &layout,
        &dir.join("out-inside"),
        &["--window", "5.0..5.9997"],
    );
    let t = text(&o);
    assert_eq!(o.status.code(), Some(0), "{t}");
    assert!(!t.contains("reaches past"), "{t}");

    let o = compactor(&[
        "field",
        "orbit",
        s(&rec),
        "--layout",
        s(&layout),
        "--window",
        "5.95..6.5",
        "--out",
        s(&dir.join("orbit")),
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(3), "{t}");
    assert!(
        t.contains("warning: --window 5.95..6.5: reaches past the recording (its last sample is at t = 5.99969 s): clipped"),
        "{t}"
    );
}

/// A windowed read knows only the end it reached: `field orbit --window 5.9..6.5` of a 6 s
/// recording (and `field forces --read window`) reports the window used, clipped to the
/// recording, and its clip warning names that end, not the stretch read around the window as
/// the recording's span.
#[test]
fn a_clipped_window_of_a_windowed_read_names_only_the_end_it_reached() {
    let dir = tmp_dir_in("audit", "clip-read");
    let (rec, layout) = synth_csv(&dir, "6");
    let o = compactor(&[
        "field",
        "orbit",
        s(&rec),
        "--layout",
        s(&layout),
        "--window",
        "5.9..6.5",
        "--out",
        s(&dir.join("orbit")),
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(3), "{t}");
    let warning = "warning: --window 5.9..6.5: reaches past the recording (its last sample is at \
                   t = 5.99969 s): clipped, the window used is t = 5.9 .. 5.99969 s (0.09969 s \
                   of the 0.6 s asked for; choose a window that ends by t = 5.99969 s)";
    assert_eq!(t.matches(warning).count(), 1, "{t}");
    assert!(
        stdout(&o).contains("window t = 5.9..5.99969 s ("),
        "{}",
        stdout(&o)
    );
    assert!(!t.contains("5.9..6.5 s"), "{t}");

    let o = forces(
        &rec,
        &layout,
        &dir.join("forces"),
        &["--window", "-0.5..0.3", "--read", "window"],
    );
    let t = text(&o);
    assert_eq!(o.status.code(), Some(3), "{t}");
    let warning = "warning: --window -0.5..0.3: reaches past the recording (its first sample is \
                   at t = 0 s): clipped, the window used is t = 0 .. 0.3 s (0.3 s of the 0.8 s \
                   asked for; choose a window that starts at or after t = 0 s)";
    assert_eq!(t.matches(warning).count(), 1, "{t}");
}

/// A whole read of a recording above the size `--read auto` reads whole (512 MB; lowered here
/// through COMPACTOR_READ_ALL_UP_TO_BYTES) is refused before reading, with the memory it needs
/// and the flags that help; `--read all` reads it, saying so first; `--read window` without a
/// window is refused.
#[test]
fn a_whole_read_of_a_large_recording_is_refused_with_its_memory_or_announced() {
    let dir = tmp_dir_in("audit", "whole-read");
    let (rec, layout) = synth_csv(&dir, "2");
    let size = std::fs::metadata(&rec).unwrap().len();
    let limit = (size / 2).to_string();
    let run = |out: &str, extra: &[&str]| {
        let mut args = vec!["field", "forces", s(&rec), "--layout", s(&layout), "--out"];
        let out = dir.join(out);
        args.push(s(&out));
        args.extend_from_slice(extra);
        let o = crate::common::run_in(
            None,
            Some(("COMPACTOR_READ_ALL_UP_TO_BYTES", limit.as_str())),
            &args,
        );
        (o, out)
    };
    let (o, out) = run("refused", &[]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains(&format!(
            "error: `{}` is {:.1} MB, more than --read auto reads whole ({:.1} MB): reading all \
             of it needs about ",
            rec.display(),
            size as f64 / 1e6,
            (size / 2) as f64 / 1e6
        )) && t.contains(" MB of memory (")
            && t.contains("give --window FROM..TO to read a stretch of it")
            && t.contains("or --read all to read it whole"),
        "{t}"
    );
    assert!(!out.join("forces.csv").exists());

    let (o, out) = run("all", &["--read", "all"]);
    let t = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let note = format!("note: reading all of `{}` (", rec.display());
    assert!(t.starts_with(&note) && t.contains(" MB of memory"), "{t}");
    assert!(out.join("forces.csv").exists());

    // A window reads by window above the limit (`--read auto`), and says so.
    let (o, _) = run("window", &["--window", "1.0..1.2"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(
        stderr(&o).contains("note: reading only the window"),
        "{}",
        text(&o)
    );

    let o = forces(&rec, &layout, &dir.join("w"), &["--read", "window"]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains("--read window: expected a --window FROM..TO to read"),
        "{t}"
    );
}
