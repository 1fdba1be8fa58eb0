//! The `compactor` binary as a user runs it: output, exit status, error messages.

use std::process::{Command, Stdio};

use clap::CommandFactory;
use compactor_cli::cli::Cli;

use crate::common::{compactor, map_cmd, stderr, stdout};

fn tmp_dir(tag: &str) -> crate::common::Scratch {
    crate::common::tmp_dir_in("cli", tag)
}

#[test]
fn scenarios_lists_the_bundled_frames() {
    let o = compactor(&["scenarios"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    for name in ["frame1", "frame2", "frame3"] {
        assert!(
            out.lines().any(|l| l.starts_with(name)),
            "{name} not listed:\n{out}"
        );
    }
    assert!(stderr(&o).is_empty(), "{}", stderr(&o));
}

/// An override one bundled scenario refuses (a cone key where there is no cone) once killed the
/// whole listing (exit 1); now that one is left out with a warning (exit 3), and a refusal by
/// all of them is the error. A unit-slip hint names the file or the override, as `simulate`
/// does, not the scenario's `name` field.
#[test]
fn scenarios_shows_what_the_overrides_allow_and_names_where_a_hint_came_from() {
    let o = compactor(&["scenarios", "--set", "soil.cone.shear_modulus_pa=3e7"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let err = stderr(&o);
    for name in ["frame1", "frame2", "frame3"] {
        assert!(
            err.contains(&format!(
                "warning: {name}: override `soil.cone.shear_modulus_pa=3e7`: the scenario has no \
                 [soil.cone] table"
            )) && err.contains(&format!("; {name} is not shown")),
            "{err}"
        );
    }
    assert!(stdout(&o).contains("shear modulus          G                 3e7 Pa"));
    let o = compactor(&["scenarios", "--set", "m_f=-1"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(
            "every bundled scenario refuses the overrides, e.g. frame1: machine.frame_mass_kg = -1"
        ),
        "{}",
        stderr(&o)
    );
    // c_e on the cone example: replaces the cone's (no longer a refusal).
    let o = compactor(&["scenarios", "--set", "c_e=2e5"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        stdout(&o).matches("c_e               200000 N s/m").count(),
        4
    );

    let dir = tmp_dir("scenarios-hint");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("heavy.toml");
    let text = compactor_core::scenario::bundled_text("frame1").unwrap();
    let text = text.replace("eccentric_mass_kg = 20", "eccentric_mass_kg = 20000");
    assert!(text.contains("eccentric_mass_kg = 20000"));
    std::fs::write(&file, text).unwrap();
    let spec = file.to_str().unwrap();
    let o = compactor(&["scenarios", "--scenario", spec]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(&format!(
            "warning: --scenario {spec}: machine.eccentric_mass_kg = 20000"
        )),
        "{}",
        stderr(&o)
    );
    let o = compactor(&["scenarios", "--scenario", "frame1", "--set", "m_e=20000"]);
    assert!(
        stderr(&o).contains(
            "warning: scenario frame1, the override m_e=20000: machine.eccentric_mass_kg"
        ),
        "{}",
        stderr(&o)
    );
}

/// `--set`'s help says k_e on a cone soil replaces the cone's value, c_e following as
/// sqrt(k_e); it was refused as the file's error.
#[test]
fn an_override_of_k_e_replaces_a_cone_soils_value() {
    let o = compactor(&[
        "scenarios",
        "--scenario",
        "cone-example",
        "--set",
        "k_e=6e7",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let soil = &v[0]["params"]["soil"];
    assert_eq!(soil["stiffness_n_per_m"], 6e7);
    let cone = compactor_core::Scenario::bundled("cone-example")
        .unwrap()
        .params
        .soil;
    let want = cone.damping_ns_per_m * (6e7 / cone.stiffness_n_per_m).sqrt();
    let got = soil["damping_ns_per_m"].as_f64().unwrap();
    assert!((got / want - 1.0).abs() < 1e-12, "{got} against {want}");
}

#[test]
fn verbose_shows_derived_soil_values_for_every_frame() {
    let o = compactor(&["scenarios", "--verbose"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert_eq!(
        out.matches("elastic stiffness      k_e").count(),
        4,
        "{out}"
    );
    // Table 1's frames give their soil; the cone example derives it.
    assert_eq!(out.matches("N/m  (given)").count(), 3, "{out}");
    assert_eq!(
        out.matches("N/m  (from the cone model)").count(),
        1,
        "{out}"
    );
    assert!(out.contains("m_f") && out.contains("m_b + m_e"), "{out}");
}

#[test]
fn one_scenario_with_overrides_and_as_json() {
    let o = compactor(&[
        "scenarios",
        "--scenario",
        "frame1",
        "--freq",
        "54",
        "--m-a",
        "250",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v[0]["name"], "frame1");
    assert_eq!(v[0]["params"]["exciter"]["freq_hz"], 54.0);
    assert_eq!(v[0]["params"]["load"]["added_mass_kg"], 250.0);
}

#[test]
fn unknown_scenario_fails_naming_it_and_the_bundled_ones() {
    let o = compactor(&["scenarios", "--scenario", "frame9"]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.starts_with("error: "), "{err}");
    assert!(err.contains("frame9"), "{err}");
    assert!(err.contains("frame1, frame2, frame3"), "{err}");
    assert!(stdout(&o).is_empty());
}

#[test]
fn users_own_file_is_read_and_a_bad_one_is_named() {
    let dir = tmp_dir("file");
    let path = dir.join("plate.toml");
    let text = compactor_core::scenario::bundled_text("frame3")
        .unwrap()
        .replace("name = \"frame3\"", "name = \"my-plate\"");
    std::fs::write(&path, text).unwrap();
    let o = compactor(&["scenarios", "--scenario", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).starts_with("my-plate:"), "{}", stdout(&o));

    std::fs::write(&path, "name = \"x\"\nbogus = 1\n").unwrap();
    let o = compactor(&["scenarios", "--scenario", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("plate.toml"), "{}", stderr(&o));

    // A value out of range: `FILE:LINE: key = value: expected ...`, the form an editor jumps
    // to, the file named once.
    let bad = compactor_core::scenario::bundled_text("frame3")
        .unwrap()
        .replace("plate_mass_kg = 295.0", "plate_mass_kg = -295.0");
    let line = 1 + bad
        .lines()
        .position(|l| l.starts_with("plate_mass_kg"))
        .unwrap();
    std::fs::write(&path, bad).unwrap();
    let o = compactor(&["scenarios", "--scenario", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        format!(
            "error: {}:{line}: machine.plate_mass_kg = -295: expected a finite value > 0\n",
            path.display()
        )
    );

    let missing = dir.join("missing.toml");
    let o = compactor(&["scenarios", "--scenario", missing.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("missing.toml"), "{}", stderr(&o));
}

#[test]
fn bad_override_names_the_key() {
    let o = compactor(&["scenarios", "--scenario", "frame2", "--set", "k_p=-1"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("soil.plastic_stiffness_n_per_m"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn help_works_for_every_command_with_an_example() {
    let o = compactor(&["--help"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stdout(&o).contains("Exit status"), "{}", stdout(&o));
    let cmd = Cli::command();
    let names: Vec<&str> = cmd.get_subcommands().map(|c| c.get_name()).collect();
    assert!(names.contains(&"scenarios"));
    for name in names {
        let o = compactor(&[name, "--help"]);
        assert_eq!(o.status.code(), Some(0), "{name} --help: {}", stderr(&o));
        assert!(
            stdout(&o).contains("Examples:"),
            "{name} --help has no example:\n{}",
            stdout(&o)
        );
    }
}

#[test]
fn optimize_help_defines_feasible_and_shows_the_limits() {
    let o = compactor(&["optimize", "--help"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o);
    for flag in [
        "--freq",
        "--m-a",
        "--max-power-kw",
        "--safe",
        "--margin-hz",
        "--criterion",
    ] {
        assert!(
            text.contains(flag),
            "{flag} missing from optimize --help:\n{text}"
        );
    }
    assert!(text.contains("Feasible:") && text.contains("compactor optimize --scenario frame1"));
}

#[test]
fn usage_errors_exit_with_2() {
    for args in [
        &["scenarios", "--freq", "fast"][..],
        &["scenarios", "--no-such-flag"],
        &["no-such-command"],
        &[],
    ] {
        let o = compactor(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn closed_stdout_is_not_an_error() {
    // The reader is gone before the listing is written (like `compactor ... | head -0`).
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let o = Command::new(env!("CARGO_BIN_EXE_compactor"))
        .args(["scenarios", "--verbose"])
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).is_empty(), "{}", stderr(&o));
}

/// Every command that takes `--scenario` defaults to frame 1 (`compactor map --freq 30..60`
/// runs as the README starts) and says so on one stderr line, not under --quiet.
#[test]
fn scenario_defaults_to_frame1_and_is_named() {
    let dir = tmp_dir("default-scenario");
    let map = dir.join("map");
    let o = map_cmd()
        .freq("50")
        .max_periods("150")
        .out(map.to_str().unwrap())
        .run();
    assert!(matches!(o.status.code(), Some(0 | 3)), "{}", stderr(&o));
    let line =
        "scenario: frame1 (bundled, Table 1 frame 1; the default, --scenario chooses another)";
    assert_eq!(
        stderr(&o).lines().filter(|l| *l == line).count(),
        1,
        "{}",
        stderr(&o)
    );
    assert!(map.join("map.csv").is_file());

    let sim = dir.join("sim");
    let o = compactor(&["simulate", "--periods", "3", "--out", sim.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains(line), "{}", stderr(&o));
    let summary = std::fs::read_to_string(sim.join("summary.json")).unwrap();
    assert!(
        summary.contains("\"scenario_arg\": \"frame1\""),
        "{summary}"
    );

    let o = compactor(&[
        "simulate",
        "--scenario",
        "frame3",
        "--periods",
        "3",
        "--quiet",
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).is_empty(), "--quiet: {}", stderr(&o));
    let o = compactor(&[
        "simulate",
        "--scenario",
        "frame3",
        "--periods",
        "3",
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert!(
        stderr(&o).contains("scenario: frame3 (bundled, Table 1 frame 3)\n"),
        "{}",
        stderr(&o)
    );
}

/// A parameter error is printed once (the core's error holds its source in its message, so the
/// source is not printed again after it).
#[test]
fn a_parameter_error_is_printed_once() {
    let o = compactor(&[
        "scenarios",
        "--scenario",
        "frame1",
        "--set",
        "exciter.freq_hz=0",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert_eq!(e.matches("exciter.freq_hz = 0").count(), 1, "{e}");
}

/// A NaN phase is named by the scenario file's key, `exciter.phase_deg`, not by the internal
/// `exciter.phase_rad`.
#[test]
fn a_nan_phase_is_named_phase_deg() {
    let dir = tmp_dir("nan-phase");
    let o = compactor(&[
        "simulate",
        "--set",
        "exciter.phase_deg=nan",
        "--out",
        dir.join("o").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("exciter.phase_deg = NaN"), "{e}");
    assert!(!e.contains("phase_rad"), "{e}");
}

/// A value valid but a thousand times off (grams for kilograms, rad/s for Hz) is run as given,
/// with a warning naming the key and the likely slip, and the warnings' exit status; the
/// bundled scenarios give none.
#[test]
fn a_likely_unit_slip_is_warned_of_and_run_as_given() {
    let dir = tmp_dir("unit-slip");
    let out = dir.join("o");
    let o = compactor(&[
        "simulate",
        "--set",
        "m_e=20000",
        "--periods",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{e}");
    assert!(
        e.contains("warning: the override m_e=20000: machine.eccentric_mass_kg = 20000")
            && e.contains("(is it in g?)"),
        "{e}"
    );
    assert!(out.join("summary.json").is_file());
    let o = compactor(&["scenarios", "--set", "exciter.freq_hz=314.16"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{e}");
    assert_eq!(
        e.matches("(is it the angular frequency in rad/s?").count(),
        4,
        "{e}"
    );
    let o = compactor(&["scenarios", "--verbose"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    // A value the command replaces is not warned of: the map runs at its --freq values.
    let o = map_cmd()
        .arg("--set", "f=300")
        .freq("44,45")
        .load("0")
        .max_periods("300")
        .out(dir.join("m").to_str().unwrap())
        .run();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    // A file's own value is named by the file.
    let file = dir.join("heavy.toml");
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/frame1.toml"),
    )
    .unwrap()
    .replace("frame_mass_kg = 385.0", "frame_mass_kg = 385000.0");
    assert!(text.contains("385000.0"));
    std::fs::write(&file, text).unwrap();
    let o = compactor(&["scenarios", "--scenario", file.to_str().unwrap()]);
    assert!(
        stderr(&o).contains("machine.frame_mass_kg = 385000: expected a plate compactor's mass"),
        "{}",
        stderr(&o)
    );
    let o = compactor(&[
        "simulate",
        "--scenario",
        file.to_str().unwrap(),
        "--periods",
        "2",
        "--out",
        dir.join("s").to_str().unwrap(),
    ]);
    let want = format!(
        "warning: --scenario {}: machine.frame_mass_kg = 385000",
        file.display()
    );
    assert!(stderr(&o).contains(&want), "{}", stderr(&o));
}

/// Every command that runs the vertical model takes the shared scenario flags, `--model`
/// among them, and refuses `--model rocking` in the same words before it writes anything.
#[test]
fn every_vertical_model_command_refuses_model_rocking_alike() {
    let dir = tmp_dir("model-rocking");
    let out = dir.as_ref().join("out");
    let out = out.to_str().unwrap();
    let commands: [&[&str]; 3] = [
        &["bifurcation", "--freq", "40..50:5"],
        &["optimize", "--freq", "40..50", "--m-a", "0..500"],
        &["calibrate"],
    ];
    for command in commands {
        let mut a = command.to_vec();
        a.extend(["--scenario", "frame1", "--model", "rocking", "--out", out]);
        let o = compactor(&a);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{a:?}: {err}");
        assert!(
            err.contains("--model rocking: the rocking model runs in simulate, map, synth, compare and fit only so far"),
            "{a:?}: {err}"
        );
        assert!(!std::path::Path::new(out).exists(), "{a:?} wrote {out}");
    }
}
