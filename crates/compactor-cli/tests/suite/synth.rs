//! `compactor synth` writes a recording and its layout that `compactor field forces` reads back.

use crate::common::compactor;

#[test]
fn synth_then_field_forces_round_trip_in_both_formats() {
    let scratch = crate::common::tmp_dir_in("synth", "");
    let dir = scratch.join("d");
    for (fmt, ext) in [("csv", "csv"), ("mcap", "mcap")] {
        // One stem per format: synth keeps the CSV's layout from the MCAP's of the same stem.
        let rec = dir.join(format!("f3-{ext}.{ext}"));
        let o = compactor(&[
            "synth",
            "--scenario",
            "frame3",
            "--m-a",
            "1000",
            "--seconds",
            "1.5",
            "--format",
            fmt,
            "--out",
            rec.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let layout = dir.join(format!("f3-{ext}.toml"));
        assert!(rec.exists() && layout.exists());
        // Without a layout: the topics (MCAP) or columns (CSV), with counts and rates.
        let o = compactor(&["field", "inspect", rec.to_str().unwrap()]);
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{text}");
        if fmt == "mcap" {
            for needle in [
                "MCAP log, 7 topics",
                "/compactor/plate/front_left/imu   sensor_msgs/msg/Imu",
                "std_msgs/msg/Float64",
                "json",
                "3200",
                "1000",
            ] {
                assert!(text.contains(needle), "`{needle}` missing from\n{text}");
            }
            // 1.5 s at 3200 Hz from header.stamp.
            assert!(text.contains(" 4800 "), "{text}");
        } else {
            assert!(
                text.contains("semicolon-delimited, decimal comma") && text.contains("3200 Hz"),
                "{text}"
            );
        }
        let out = dir.join(format!("forces-{ext}"));
        let o = compactor(&[
            "field",
            "forces",
            rec.to_str().unwrap(),
            "--layout",
            layout.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success(),
            "{}{}",
            text,
            String::from_utf8_lossy(&o.stderr)
        );
        // The simulated 35 Hz comes back, and a timeline is written.
        assert!(text.contains("f 35") || text.contains("f 34.99"), "{text}");
        assert!(out.join("modes.csv").exists());
    }
    let o = compactor(&[
        "synth",
        "--scenario",
        "frame3",
        "--seconds",
        "0",
        "--out",
        "x.csv",
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--seconds 0"));
}

#[test]
fn a_forces_window_keeps_the_whole_timeline_unless_asked_to_read_the_window_only() {
    let scratch = crate::common::tmp_dir_in("readwin", "");
    let dir = scratch.join("d");
    let rec = dir.join("f3.csv");
    let o = compactor(&[
        "synth",
        "--scenario",
        "frame3",
        "--m-a",
        "1000",
        "--seconds",
        "4",
        "--format",
        "csv",
        "--out",
        rec.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let layout = dir.join("f3.toml");
    let windows = |read: &str| {
        let out = dir.join(format!("forces-{read}"));
        let o = compactor(&[
            "field",
            "forces",
            rec.to_str().unwrap(),
            "--layout",
            layout.to_str().unwrap(),
            "--window",
            "0.5..0.7",
            "--read",
            read,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let csv = std::fs::read_to_string(out.join("modes.csv")).unwrap();
        (
            csv.lines().count() - 1,
            String::from_utf8_lossy(&o.stderr).to_string(),
        )
    };
    // 4 s in whole 0.5 s windows (the last sample is at 4 s - 1/3200): seven; by window:
    // 0 .. 1.7 s read, three.
    assert_eq!(windows("auto").0, 7);
    assert_eq!(windows("all").0, 7);
    let (n, note) = windows("window");
    assert_eq!(n, 3);
    assert!(note.contains("reading only the window"), "{note}");
}

/// `compactor synth` of frame 1 (51 Hz, 250 kg) into `dir`; returns the recording and its layout.
fn synth_into(dir: &std::path::Path, format: &str, seconds: &str) -> (String, String) {
    let _ = std::fs::remove_dir_all(dir);
    let rec = dir.join(format!("f1.{format}"));
    let layout = crate::common::synth_frame1(&rec, format, seconds);
    (
        rec.to_str().unwrap().to_string(),
        layout.to_str().unwrap().to_string(),
    )
}

#[test]
fn truncated_recordings_are_read_to_their_last_complete_record_with_a_warning() {
    // Before: an MCAP cut short (a logger without power) could not be read at all; a CSV cut
    // mid-row failed on its last row.
    let scratch = crate::common::tmp_dir_in("torn", "");
    let dir = scratch.join("d");
    for format in ["mcap", "csv"] {
        let (rec, layout) = synth_into(&dir, format, "3");
        let bytes = std::fs::read(&rec).unwrap();
        let cut = format!("{rec}.cut.{format}");
        std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3 + 7]).unwrap();
        // A CSV read stops after the window (and its 1 s padding): this one reaches the cut.
        for window in [None, Some("1.6..1.9")] {
            let out = dir.join(format!("forces-{format}-{}", window.is_some()));
            let mut args = vec![
                "field",
                "forces",
                &cut,
                "--layout",
                &layout,
                "--out",
                out.to_str().unwrap(),
            ];
            if let Some(w) = window {
                args.extend(["--window", w, "--read", "window"]);
            }
            let o = compactor(&args);
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(3), "{format} {window:?}: {err}");
            assert!(
                err.contains(&format!("warning: {cut}: the file is truncated at "))
                    && err.contains("read up to the last complete record, t = "),
                "{err}"
            );
            assert!(out.join("forces.csv").exists());
        }
        let o = compactor(&["field", "inspect", &cut, "--layout", &layout]);
        let text = String::from_utf8_lossy(&o.stdout);
        assert_eq!(o.status.code(), Some(3), "{text}");
        assert!(
            text.contains("but truncated: the file is truncated at "),
            "{text}"
        );
        // Without a layout too.
        let o = compactor(&["field", "inspect", &cut]);
        let text = String::from_utf8_lossy(&o.stdout);
        assert_eq!(o.status.code(), Some(3), "{text}");
        assert!(
            text.contains("\ntruncated: the file is truncated at "),
            "{text}"
        );
    }
}

#[test]
fn a_5000_g_sample_is_flagged_and_a_destructive_lowpass_refused() {
    // Before: a single 5,000 g sample passed `inspect` as healthy and made a peak F_b of
    // thousands of kN in `forces`; --lowpass 0.001 was accepted.
    let scratch = crate::common::tmp_dir_in("spike", "");
    let dir = scratch.join("d");
    let (rec, layout) = synth_into(&dir, "csv", "3");
    let text = std::fs::read_to_string(&rec).unwrap();
    let mut lines: Vec<String> = text.split("\r\n").map(str::to_string).collect();
    let col = lines[0].split(';').position(|c| c == "BP_VL_Z").unwrap();
    let mut cells: Vec<String> = lines[2 + 4800].split(';').map(str::to_string).collect();
    cells[col] = "5000,000".into();
    lines[2 + 4800] = cells.join(";");
    let bad = format!("{rec}.spike.csv");
    std::fs::write(&bad, lines.join("\r\n")).unwrap();
    let peak = |o: &std::process::Output| -> f64 {
        let text = String::from_utf8_lossy(&o.stdout);
        let at = text.find("peak F_b ").expect("a peak") + "peak F_b ".len();
        text[at..].split(' ').next().unwrap().parse().unwrap()
    };
    let forces = |file: &str, extra: &[&str]| {
        let out = dir.join("forces");
        let mut args = vec![
            "field",
            "forces",
            file,
            "--layout",
            &layout,
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(extra);
        compactor(&args)
    };
    let clean = forces(&rec, &[]);
    assert_eq!(clean.status.code(), Some(0));
    let o = forces(&bad, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(
        err.contains(&format!(
            "warning: {bad}: `BP_VL.up` (column `BP_VL_Z`): 1 sample beyond the 500 g a plate can \
             do (the first at t = 1.5 s, the largest 5000 g): implausible, left out of the plane fit"
        )),
        "{err}"
    );
    assert!(
        (peak(&o) - peak(&clean)).abs() < 0.02 * peak(&clean),
        "{} vs {}",
        peak(&o),
        peak(&clean)
    );
    let o = compactor(&["field", "inspect", &bad, "--layout", &layout]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(3), "{text}");
    assert!(
        text.contains("but implausible samples in BP_VL.up (1 beyond ±500 g, 0 spikes, the first at t = 1.5 s)"),
        "{text}"
    );

    let o = forces(&rec, &["--lowpass", "0.001"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("invalid value '0.001' for '--lowpass <HZ>'")
            && err.contains("expected a corner frequency of at least 10 Hz"),
        "{err}"
    );
    let o = forces(&rec, &["--lowpass", "60"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("--lowpass 60: refused for ")
            && err.contains("lowpass_hz = 60: expected a corner frequency of 102."),
        "{err}"
    );
    assert_eq!(forces(&rec, &["--lowpass", "500"]).status.code(), Some(0));
}

/// `field orbit --connectors` beyond its range (100000000) is refused before anything is
/// read, naming the range.
#[test]
fn absurd_connector_counts_are_refused() {
    let o = compactor(&[
        "field",
        "orbit",
        "no-such.csv",
        "--layout",
        "no-such.toml",
        "--connectors",
        "100000000",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("'100000000' for '--connectors <N>'") && err.contains("0..=1000"),
        "{err}"
    );
}

#[test]
fn an_mcap_without_its_last_byte_is_named_by_inspect_and_forces() {
    // Before: a log missing its last byte (a copy cut short in its closing magic) was read by
    // every command without a word, exit 0.
    let scratch = crate::common::tmp_dir_in("magic", "");
    let dir = scratch.join("d");
    let (rec, layout) = synth_into(&dir, "mcap", "1.5");
    let bytes = std::fs::read(&rec).unwrap();
    let cut = format!("{rec}.cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() - 1]).unwrap();
    let want = format!(
        "warning: {cut}: the file is truncated at byte {} (the closing magic bytes, 7 of 8); \
         every record before it is complete and was read",
        bytes.len() - 8
    );
    let out = dir.join("forces");
    for args in [
        vec!["field", "inspect", &cut],
        vec!["field", "inspect", &cut, "--layout", &layout],
        vec![
            "field",
            "forces",
            &cut,
            "--layout",
            &layout,
            "--out",
            out.to_str().unwrap(),
        ],
    ] {
        let o = compactor(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(3), "{args:?}: {err}");
        assert!(err.contains(&want), "{args:?}: {err}");
        assert!(!err.contains("cover only what was read"), "{err}");
    }
}

#[test]
fn a_utf16_csv_is_named_by_inspect_and_forces() {
    // Before: `field inspect` of a UTF-16 export listed its columns with raw NUL bytes, and
    // `field forces` failed on a column "missing" from a header full of NULs.
    let scratch = crate::common::tmp_dir_in("utf16", "");
    let dir = scratch.join("d");
    let (rec, layout) = synth_into(&dir, "csv", "0.5");
    let text = std::fs::read_to_string(&rec).unwrap();
    let wide = format!("{rec}.utf16.csv");
    let bytes: Vec<u8> = std::iter::once(0xFEFF)
        .chain(text.encode_utf16())
        .flat_map(u16::to_le_bytes)
        .collect();
    std::fs::write(&wide, bytes).unwrap();
    let out = dir.join("forces");
    for args in [
        vec!["field", "inspect", &wide],
        vec!["field", "inspect", &wide, "--layout", &layout],
        vec![
            "field",
            "forces",
            &wide,
            "--layout",
            &layout,
            "--out",
            out.to_str().unwrap(),
        ],
    ] {
        let o = compactor(&args);
        let all = format!(
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        assert_eq!(o.status.code(), Some(1), "{args:?}: {all}");
        assert!(
            all.contains(&format!(
                "{wide}: the file looks UTF-16 encoded (a UTF-16 LE byte-order mark), not UTF-8 \
                 text: save it as UTF-8"
            )),
            "{args:?}: {all}"
        );
        assert!(!all.contains('\0'), "{args:?}: {all:?}");
    }
}
