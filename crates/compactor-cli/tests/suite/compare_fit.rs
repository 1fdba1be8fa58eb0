//! `compactor compare` and `compactor fit` on a synthetic recording (issue 5): the files, the
//! figures they report, the fitted scenario that `--scenario` reads back, and the errors.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::common::{compactor, text};

/// A 3 s synthetic DAQ recording of frame 3 at 35 Hz with 1000 kg (periodic loss of contact).
fn recording(dir: &Path) -> (PathBuf, PathBuf) {
    let rec = dir.join("f3.csv");
    let o = compactor(&[
        "synth",
        "--scenario",
        "frame3",
        "--m-a",
        "1000",
        "--seconds",
        "3",
        "--format",
        "csv",
        "--out",
        rec.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    (rec, dir.join("f3.toml"))
}

/// The window of the frame-3 recording the tests here compare and fit on, s.
const WINDOW: &str = "2.0..2.3";

/// `compactor CMD REC --layout LAYOUT --window WINDOW --scenario frame3 --out OUT EXTRA...`.
fn on_window(
    cmd: &str,
    (rec, layout): (&str, &str),
    window: &str,
    out: &Path,
    extra: &[&str],
) -> Output {
    let mut args = vec![
        cmd,
        rec,
        "--layout",
        layout,
        "--window",
        window,
        "--scenario",
        "frame3",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    compactor(&args)
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

#[test]
fn compare_and_fit_on_a_synthetic_recording() {
    let scratch = crate::common::tmp_dir_in("cmpfit", "");
    let dir = scratch.join("d");
    let (rec, layout) = recording(&dir);
    let (rec, layout) = (rec.to_str().unwrap(), layout.to_str().unwrap());

    // The model that made the recording agrees with it.
    let out = dir.join("cmp");
    let o = on_window("compare", (rec, layout), WINDOW, &out, &[]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("-> equal"), "{t}");
    for f in ["compare.csv", "compare.json", "compare.png", "compare.svg"] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let j = json(&out.join("compare.json"));
    assert_eq!(j["modes_equal"], true);
    assert_eq!(j["field_mode"]["mode"], "periodic_loss_of_contact");
    assert!(
        j["agreement"]["rms_error_rel"].as_f64().unwrap() < 0.03,
        "{j}"
    );
    assert!(
        j["agreement"]["correlation"].as_f64().unwrap() > 0.99,
        "{j}"
    );
    let f = j["inputs"]["freq_hz"].as_f64().unwrap();
    assert!((f - 35.0).abs() < 0.05, "measured frequency {f}");
    let m_a = j["inputs"]["added_mass_kg"].as_f64().unwrap();
    assert!(
        (m_a - 1000.0).abs() < 50.0,
        "load from the load cell: {m_a}"
    );
    assert_eq!(j["inputs"]["load_from"], "load cell");
    let csv = std::fs::read_to_string(out.join("compare.csv")).unwrap();
    assert!(csv.starts_with("t_s,angle_rad,sim_t_s,F_ex_field_N,F_ex_sim_N,F_ex_delta_N,F_b_field_N,F_b_sim_N,F_b_delta_N\n"));
    assert!(csv.lines().count() > 900, "0.3 s at 3200 Hz");

    // A soil five times stiffer does not: the figures say so.
    let o = on_window(
        "compare",
        (rec, layout),
        WINDOW,
        &dir.join("cmp2"),
        &["--set", "k_e=2e8"],
    );
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    let j = json(&dir.join("cmp2/compare.json"));
    assert!(
        j["agreement"]["rms_error_rel"].as_f64().unwrap() > 0.05,
        "{j}"
    );

    // Fit from 40 % off; the fitted scenario simulates.
    let out = dir.join("fit");
    let o = compactor(&[
        "fit",
        rec,
        "--layout",
        layout,
        "--window",
        "2.0..2.4",
        "--scenario",
        "frame3",
        "--set",
        "k_e=6.86e7",
        "--set",
        "c_e=1.26e5",
        "--set",
        "k_p=1.68e8",
        "--starts",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(0), "{t}");
    assert!(t.contains("reproduced: periodic loss of contact"), "{t}");
    let j = json(&out.join("fit.json"));
    let est = j["result"]["estimates"].as_array().unwrap();
    for (e, truth) in est.iter().zip([4.9e7, 2.1e5, 2.8e8]) {
        let v = e["value"].as_f64().unwrap();
        assert!((v / truth - 1.0).abs() < 0.05, "{e}");
    }
    let fitted = out.join("fitted.toml");
    let toml = std::fs::read_to_string(&fitted).unwrap();
    assert!(toml.starts_with("name = \"frame3-fit\"\n"), "{toml}");
    assert!(toml.contains("\nfit_reproduced = true\n"), "{toml}");
    assert!(
        toml.contains(
            "--window 2..2.4 --scenario frame3 --set k_e=6.86e7 --set c_e=1.26e5 \
             --set k_p=1.68e8 --params k_e,c_e,k_p --starts 2\""
        ),
        "the source line must repeat the start's overrides:\n{toml}"
    );
    let o = compactor(&[
        "simulate",
        "--scenario",
        fitted.to_str().unwrap(),
        "--periods",
        "5",
        "--out",
        dir.join("sim").to_str().unwrap(),
    ]);
    // A good fit's scenario loads without a word about the fit.
    let t = text(&o);
    assert_eq!(o.status.code(), Some(0), "{t}");
    assert!(!t.contains("did not reproduce"), "{t}");
}

#[test]
fn bad_requests_name_the_flag_and_what_was_expected() {
    let scratch = crate::common::tmp_dir_in("cmpfit-bad", "");
    let dir = scratch.join("d");
    let (rec, layout) = recording(&dir);
    let (rec, layout) = (rec.to_str().unwrap(), layout.to_str().unwrap());
    let out = dir.join("out");
    // (command, window, extra flags, what the message must say)
    let cases: [(&str, &str, &[&str], &[&str]); 4] = [
        (
            "compare",
            "20..21",
            &[],
            &["--window 20..21", "the recording spans t = 0"],
        ),
        (
            "compare",
            "1.0..1.03",
            &[],
            &["exciter periods long; expected at least 2"],
        ),
        (
            "fit",
            "1.0..1.3",
            &["--params", "k_e,G"],
            &["unknown parameter `G`"],
        ),
        (
            "fit",
            "1.0..1.3",
            &["--set", "k_p=inf"],
            &["k_p is infinite"],
        ),
    ];
    for (cmd, window, extra, want) in cases {
        let o = on_window(cmd, (rec, layout), window, &out, extra);
        let t = text(&o);
        let args = format!("{cmd} --window {window} {extra:?}");
        assert_eq!(o.status.code(), Some(1), "{args}: {t}");
        for w in want {
            assert!(t.contains(w), "{args}: no `{w}` in {t}");
        }
    }
}

/// A new-user review: `compare ... --m-a 1500 --freq 35` exited 0 and ran the model at the
/// measured frequency and the load cell's load, saying nothing of either flag (`fit --m-a` the
/// same). A frequency given can never take effect there: it is refused, naming the flag and
/// the measured value. A load given is replaced unless `--scenario-load`: said once, with the
/// value given, the value used and the flag that keeps the given one.
#[test]
fn a_frequency_or_load_the_recording_replaces_is_refused_or_named() {
    let scratch = crate::common::tmp_dir_in("cmpfit-given", "");
    let dir = scratch.join("d");
    let (rec, layout) = recording(&dir);
    let (rec, layout) = (rec.to_str().unwrap(), layout.to_str().unwrap());
    let run = |cmd: &str, out: &str, extra: &[&str]| {
        let out = dir.join(out);
        let o = on_window(cmd, (rec, layout), WINDOW, &out, extra);
        (o.status.code(), text(&o), out)
    };

    for (flag, given) in [
        (&["--m-a", "1500"][..], "--m-a 1500 kg"),
        (&["--set", "m_a=1500"][..], "--set m_a=1500"),
    ] {
        let (code, t, out) = run("compare", "cmp", flag);
        assert_eq!(code, Some(3), "{t}");
        let warning = format!(
            "warning: {given}: not used; `compare` takes the load from the recording, m_a = "
        );
        assert_eq!(t.matches(&warning).count(), 1, "{t}");
        assert!(
            t.contains("(the load cell's mean over the window); add --scenario-load to simulate with the value given"),
            "{t}"
        );
        let j = json(&out.join("compare.json"));
        let used = j["inputs"]["added_mass_kg"].as_f64().unwrap();
        assert!((used - 1000.0).abs() < 50.0, "{used}");
        assert!(
            t.contains(&format!("m_a = {} kg", (used * 10.0).round() / 10.0)),
            "{t}"
        );
    }

    // With --scenario-load the value given is the one simulated, and nothing is said.
    let (code, t, out) = run("compare", "cmp-sl", &["--m-a", "1500", "--scenario-load"]);
    assert_eq!(code, Some(0), "{t}");
    assert!(!t.contains("not used"), "{t}");
    let j = json(&out.join("compare.json"));
    assert_eq!(j["inputs"]["added_mass_kg"], 1500.0);
    assert_eq!(j["inputs"]["load_from"], "scenario");

    for cmd in ["compare", "fit"] {
        for (flag, given) in [
            (&["--freq", "50"][..], "--freq 50 Hz"),
            (&["--set", "f=50", "--scenario-load"][..], "--set f=50"),
        ] {
            let (code, t, out) = run(cmd, "refused", flag);
            assert_eq!(code, Some(1), "{cmd} {flag:?}: {t}");
            assert!(
                t.contains(&format!(
                    "{given}: `{cmd}` always runs the model at the recording's exciter \
                     frequency (here 35"
                )) && t.contains("leave it out"),
                "{cmd} {flag:?}: {t}"
            );
            assert!(!out.exists(), "{cmd} {flag:?}: nothing is written");
        }
    }

    let (code, t, _) = run("fit", "fit", &["--m-a", "250", "--starts", "1"]);
    assert!(matches!(code, Some(0 | 3)), "{t}");
    assert_eq!(
        t.matches("warning: --m-a 250 kg: not used; `fit` takes the load from the recording")
            .count(),
        1,
        "{t}"
    );
    assert_eq!(code, Some(3), "the warning sets the status: {t}");
}

/// A new-user review: a fit that ended "NOT reproduced" (exit 3) wrote a fitted.toml named
/// like a good one (`frame1-fit`), and `optimize --scenario` of it recommended an operating
/// point with exit 0 and no word; the verdict was only in the description. The file now says
/// `fit_reproduced = false`, is named `...-fit-not-reproduced`, and every command that loads it
/// warns, naming the file.
#[test]
fn a_scenario_from_a_failed_fit_is_marked_and_every_command_warns() {
    let scratch = crate::common::tmp_dir_in("cmpfit-failed", "");
    let dir = scratch.join("d");
    std::fs::create_dir_all(&dir).unwrap();
    let rec = dir.join("rec.csv");
    let layout = crate::common::synth_frame1(&rec, "csv", "6");
    let out = dir.join("fit");
    // The README's failed fit: the hold-down wrongly taken as 1500 kg.
    let o = compactor(&[
        "fit",
        rec.to_str().unwrap(),
        "--layout",
        layout.to_str().unwrap(),
        "--window",
        "5.0..5.4",
        "--scenario",
        "frame1",
        "--scenario-load",
        "--set",
        "m_a=1500",
        "--out",
        out.to_str().unwrap(),
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(3), "{t}");
    assert!(t.contains("NOT reproduced"), "{t}");
    let fitted = out.join("fitted.toml");
    let toml = std::fs::read_to_string(&fitted).unwrap();
    assert!(toml.contains("\nfit_reproduced = false\n"), "{toml}");
    assert!(
        toml.starts_with("name = \"frame1-fit-not-reproduced\"\n"),
        "{toml}"
    );
    let fitted = fitted.to_str().unwrap();
    let warning = format!(
        "warning: --scenario {fitted}: its parameters come from a fit that did not reproduce \
         its recording (fit_reproduced = false) (Fitted to rec.csv over 5..5.4 s: NOT reproduced"
    );
    let sim = dir.join("sim");
    let opt = dir.join("opt");
    let runs: [&[&str]; 3] = [
        &[
            "simulate",
            "--scenario",
            fitted,
            "--periods",
            "5",
            "--out",
            sim.to_str().unwrap(),
        ],
        &[
            "optimize",
            "--scenario",
            fitted,
            "--freq",
            "40..42",
            "--freq-step",
            "1",
            "--m-a",
            "0..100:100",
            "--max-periods",
            "200",
            "--out",
            opt.to_str().unwrap(),
        ],
        &["scenarios", "--scenario", fitted],
    ];
    for args in runs {
        let o = compactor(args);
        let t = text(&o);
        assert_eq!(o.status.code(), Some(3), "{args:?}: {t}");
        assert_eq!(t.matches(&warning).count(), 1, "{args:?}: {t}");
        assert!(t.contains("frame1-fit-not-reproduced"), "{args:?}: {t}");
    }
}

/// `compare` on a window too short to classify (2.6 periods; a period must repeat over 6 or
/// more) still compares the figures of agreement but not the modes ("too short to classify",
/// `modes_equal` null in compare.json), and a warning names the window, its periods and the
/// minimum (exit 3), rather than calling the modes "DIFFERENT" with exit 0.
#[test]
fn a_window_too_short_to_classify_is_compared_without_its_modes() {
    let scratch = crate::common::tmp_dir_in("cmpfit-short", "");
    let dir = scratch.join("d");
    let (rec, layout) = recording(&dir);
    let (rec, layout) = (rec.to_str().unwrap(), layout.to_str().unwrap());
    let out = dir.join("short");
    let o = on_window("compare", (rec, layout), "2.0..2.075", &out, &[]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(3), "{t}");
    assert!(!t.contains("DIFFERENT"), "{t}");
    assert_eq!(
        t.matches(
            "warning: --window 2..2.075: 2.6 exciter periods, too short to classify the \
             measured mode (10 or more are needed): the modes are not compared"
        )
        .count(),
        1,
        "{t}"
    );
    assert!(t.contains("-> not compared (too short to classify)"), "{t}");
    let j = json(&out.join("compare.json"));
    assert!(j["modes_equal"].is_null(), "{j}");
    assert!(j["agreement"]["rms_error_rel"].as_f64().is_some(), "{j}");
}
