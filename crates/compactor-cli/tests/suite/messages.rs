//! Messages and names: what the commands say is grammatical and names what exists (a flag the
//! command has, the unit the inputs use).

use crate::common::{compactor, map_cmd, s, stderr};

fn tmp_dir(tag: &str) -> crate::common::Scratch {
    crate::common::tmp_dir_in("messages", tag)
}

/// `simulate --set f=3e-4` advised "raise max_steps_per_period", which simulate had no flag
/// for.
#[test]
fn the_step_budget_advice_names_a_flag_simulate_has() {
    let dir = tmp_dir("budget");
    let sim = [
        "simulate",
        "--scenario",
        "frame1",
        "--set",
        "f=3e-4",
        "--periods",
        "1",
    ];
    let o = compactor(&[&sim[..], &["--out", s(&dir)]].concat());
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("step budget of 100000 steps per exciter period")
            && err.contains("--max-steps-per-period N raises the budget"),
        "{err}"
    );
    // The flag it names is one simulate takes.
    let o = compactor(
        &[
            &sim[..],
            &["--max-steps-per-period", "200", "--out", s(&dir)],
        ]
        .concat(),
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("step budget of 200 steps"), "{err}");
}

/// "1 samples" and "merged 1 shard files": a count of one reads singular.
#[test]
fn counts_of_one_are_singular() {
    let dir = tmp_dir("plural");
    let rec = dir.join("rec.csv");
    let layout = crate::common::synth_frame1(&rec, "csv", "1");
    let o = compactor(&[
        "field",
        "forces",
        s(&rec),
        "--layout",
        s(&layout),
        "--window",
        "0.5..0.5001",
        "--out",
        s(&dir.join("f")),
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("0.5..0.5001: 1 sample in the window"), "{err}");

    let map = dir.join("map");
    let o = map_cmd()
        .scenario("frame1")
        .freq("50,51")
        .arg("--shard", "0/1")
        .out(s(&map))
        .run();
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let o = compactor(&["merge", s(&map), "--out", s(&map)]);
    let err = stderr(&o);
    assert!(matches!(o.status.code(), Some(0 | 3)), "{err}");
    assert!(err.contains("merged 1 shard file into"), "{err}");
}

/// `bifurcation` said "give --out to keep both" when --out was given, and "1 sweep(s)" and
/// "0 continued branch(es)".
#[test]
fn bifurcation_says_what_fits_what_was_given() {
    let dir = tmp_dir("bif");
    let out = dir.join("bif");
    let bif = [
        "bifurcation",
        "--scenario",
        "frame3",
        "--freq",
        "30,31",
        "--sweep",
        "up",
        "--no-continuation",
        "--transient",
        "10",
        "--samples",
        "1",
        "--out",
        s(&out),
    ];
    assert_eq!(compactor(&bif).status.code(), Some(0));
    let o = compactor(&bif);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        err.contains("held an earlier bifurcation diagram: replaced by this one\n"),
        "{err}"
    );
    assert!(
        err.contains("2 frequencies x 1 sweep and 0 continued branches in"),
        "{err}"
    );
}

/// summary.json gave `exciter.phase_rad` where every input gives degrees.
#[test]
fn summary_json_gives_the_phase_in_degrees() {
    let dir = tmp_dir("phase");
    let o = compactor(&[
        "simulate",
        "--scenario",
        "frame1",
        "--set",
        "phi0=37",
        "--periods",
        "3",
        "--out",
        s(&dir),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    let exciter = &json["scenario"]["params"]["exciter"];
    assert!(exciter.get("phase_rad").is_none(), "{exciter}");
    let deg = exciter["phase_deg"].as_f64().unwrap();
    assert!((deg - 37.0).abs() < 1e-9, "{exciter}");
}
