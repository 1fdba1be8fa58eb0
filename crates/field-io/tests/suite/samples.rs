//! End-to-end on the two lane-2 field samples in `../shared/field-samples` beside the workspace
//! root: ignored by a plain `cargo test`, run by `.ci/run` (which has them there) with `--ignored`.

use std::path::PathBuf;

use field_io::{open, ForceOptions, Layout, OrbitOptions};

use crate::common::repo_root;

/// The samples' folder; a missing one fails the test, naming it.
pub(crate) fn samples() -> PathBuf {
    let dir = repo_root().join("../shared/field-samples");
    assert!(
        dir.join("lane2_pass1.csv").exists(),
        "{}: no lane2_pass1.csv; these tests need the field samples there",
        dir.display()
    );
    dir
}

fn window_stats(t: &[f64], v: &[f64], t0: f64, t1: f64) -> (f64, f64, f64) {
    let sel: Vec<f64> = t
        .iter()
        .zip(v)
        .filter(|(t, _)| **t >= t0 && **t < t1)
        .map(|(_, v)| *v)
        .collect();
    let max = sel.iter().cloned().fold(f64::MIN, f64::max);
    let mean = sel.iter().sum::<f64>() / sel.len() as f64;
    let min = sel.iter().cloned().fold(f64::MAX, f64::min);
    (min, mean, max)
}

#[test]
#[ignore = "needs ../shared/field-samples (.ci/run runs it with --ignored)"]
fn lane2_samples_end_to_end() {
    let dir = samples();
    let mut offsets = Vec::new();
    for (file, layout, windows) in [
        (
            "lane2_pass1.csv",
            "lane2_pass1.toml",
            vec![(1.0, 6.5, 51.0), (9.0, 11.9, 35.0)],
        ),
        (
            "lane2_pass2.mcap",
            "lane2_pass2.toml",
            vec![(0.5, 7.5, 54.0)],
        ),
    ] {
        let layout = Layout::from_file(repo_root().join("layouts").join(layout)).unwrap();
        let rec = open(dir.join(file), &layout).unwrap();
        let forces = rec.forces(&ForceOptions::default()).unwrap();
        let rep = &forces.exciter;
        let cal = rep.calibration.clone().unwrap();
        println!(
            "{file}: {} samples at {:.0} Hz; rotation {:?}; {} pulses, {} irregular; ring offset {:.2} deg (flight {:.0} %, amplitude ratio {:.3}, residual {:.0} N)",
            rec.series.len(),
            1.0 / rec.dt_s,
            rep.rotation,
            rep.pulses,
            rep.events.len(),
            cal.offset_deg,
            100.0 * cal.flight_fraction,
            cal.amplitude_ratio,
            cal.residual_rms_n
        );
        let s = &forces.series;
        let t = s.time_s();
        for (t0, t1, nominal) in windows {
            let (fmin, fmean, fmax) = window_stats(t, s.values("freq").unwrap(), t0, t1);
            let (bmin, bmean, bmax) = window_stats(t, s.values("F_b").unwrap(), t0, t1);
            let (_, lc, _) = window_stats(t, s.values("F_lc").unwrap(), t0, t1);
            println!(
                "  {t0:4.1}..{t1:4.1} s: f {fmean:.3} Hz ({fmin:.3}..{fmax:.3}); F_b peak {:.1} kN, min {:.1} kN, mean {:.2} kN; load cell mean {:.2} kN",
                bmax / 1e3,
                bmin / 1e3,
                bmean / 1e3,
                lc / 1e3
            );
            assert!(
                (fmean - nominal).abs() < 0.2,
                "{file}: {fmean} Hz vs {nominal}"
            );
            // Static balance: the mean soil force carries the machine and the hold-down.
            let weight = (315.0 + 385.0) * 9.81 + lc;
            assert!(
                (bmean - weight).abs() < 0.05 * weight,
                "{file}: mean F_b {bmean} vs {weight}"
            );
        }
        let orbit = rec
            .orbits(&OrbitOptions {
                window_s: Some((2.0, 2.5)),
                highpass_hz: None,
            })
            .unwrap();
        let pp = |name: &str| {
            let v = orbit.values(name).unwrap();
            let inner = &v[v.len() / 5..v.len() * 4 / 5];
            1e3 * (inner.iter().cloned().fold(f64::MIN, f64::max)
                - inner.iter().cloned().fold(f64::MAX, f64::min))
        };
        println!(
            "  orbit 2.0..2.5 s, peak-to-peak mm: front {:.2} up / {:.2} fwd, rear {:.2} / {:.2}, centre {:.2} / {:.2}",
            pp("front_up"),
            pp("front_fwd"),
            pp("rear_up"),
            pp("rear_fwd"),
            pp("centre_up"),
            pp("centre_fwd")
        );
        assert!(
            pp("front_up") > pp("rear_up"),
            "README: the front moves more than the rear"
        );
        offsets.push(cal.offset_deg);
    }
    assert!(offsets.iter().all(|o| o.abs() <= 25.0), "{offsets:?}");
    assert!(
        (offsets[0] - offsets[1]).abs() < 1.0,
        "the ring was not touched: {offsets:?}"
    );
}
