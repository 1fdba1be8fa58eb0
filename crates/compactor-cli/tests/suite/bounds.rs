//! Numeric bounds: values the computation cannot honour or would run for days on are refused
//! before any work, with the flag or key, the value and the accepted range named.

use crate::common::{compactor, s, stderr};

fn tmp_dir(tag: &str) -> crate::common::Scratch {
    crate::common::tmp_dir_in("bounds", tag)
}

/// `--rtol 0.5` found folds where the default finds a period doubling; `--rtol 1e-20` passed
/// without a word.
#[test]
fn rtol_outside_the_honoured_range_is_refused() {
    let dir = tmp_dir("rtol");
    let out = dir.join("out");
    for (cmd, freq, status) in [
        ("bifurcation", "45..50", 2),
        ("map", "50", 2),
        ("simulate", "50", 1),
    ] {
        for rtol in ["0.5", "1e-20", "2e-4"] {
            let o = compactor(&[
                cmd,
                "--scenario",
                "frame1",
                "--freq",
                freq,
                "--rtol",
                rtol,
                "--out",
                s(&out),
            ]);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(status), "{cmd} --rtol {rtol}: {err}");
            assert!(
                err.contains("--rtol") && err.contains("from 1e-13 to 1e-4"),
                "{cmd} --rtol {rtol}: {err}"
            );
        }
    }
    assert!(!out.exists(), "a refused run wrote {out:?}");
}

/// `phase_deg = 1e300` was taken as some angle and `m_a = -0.0` as 0, both without a word.
#[test]
fn a_huge_phase_is_refused_and_a_negative_zero_load_warned_of() {
    let dir = tmp_dir("phase");
    let out = dir.join("out");
    let sim = [
        "simulate",
        "--scenario",
        "frame1",
        "--periods",
        "5",
        "--out",
        s(&out),
    ];
    let o = compactor(&[&sim[..], &["--set", "phi0=1e300"]].concat());
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("exciter.phase_deg = 1e300: expected a finite angle in degrees, at most 1e6"),
        "{err}"
    );
    assert!(!out.exists(), "a refused run wrote {out:?}");
    let o = compactor(&[&sim[..], &["--set", "m_a=-0.0"]].concat());
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(
        err.contains("warning: the override m_a=-0.0: load.added_mass_kg = -0: expected 0 or more without a minus sign"),
        "{err}"
    );
}

/// `bifurcation --transient 1e9` had no bound, and 1e5 frequencies ran with no progress.
#[test]
fn bifurcation_bounds_name_the_flag_and_the_limit() {
    let dir = tmp_dir("bif");
    let out = dir.join("out");
    for (flags, want) in [
        (
            &["--freq", "30,31", "--transient", "1000000000"][..],
            "--transient 1000000000: expected at most 100000 periods before sampling",
        ),
        (
            &["--freq", "20..70/100000"][..],
            "--freq gives 100000 frequencies: expected at most 10000 frequencies",
        ),
        (
            &["--freq", "30,31", "--samples", "20000"][..],
            "--samples 20000: expected 1 to 10000 periods sampled at each frequency",
        ),
        (
            &["--freq", "20..70:0.01", "--transient", "100000"][..],
            "--freq, --transient and --samples give 500260032 periods per sweep: expected at \
             most 1e8 periods in one sweep (5001 frequencies x 100032 periods each)",
        ),
    ] {
        let mut args = vec!["bifurcation", "--scenario", "frame1", "--out", s(&out)];
        args.extend_from_slice(flags);
        let o = compactor(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{flags:?}: {err}");
        assert!(err.contains(want), "{flags:?}: {err}");
    }
    assert!(!out.exists(), "a refused run wrote {out:?}");
}
