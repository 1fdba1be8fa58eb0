//! Test 9: golden outputs of the bundled scenarios, under `tests/golden/`.
//!
//! Each case runs a bundled scenario at one static load from the default initial state with the
//! default tolerances, and writes, as text, the event sequence (kind, time within its period,
//! force after the event) and the per-period figures of `PeriodStats` of the last 4 periods.
//! The test compares a fresh run with the stored file:
//!
//! - forces relative 1e-6 (plus a 1e-3 N floor for forces that are zero by construction),
//! - times absolute 1e-9 s,
//! - touchdown counts, event kinds and period indices exactly,
//! - settlement, soil energy and peak-to-peak amplitudes relative 1e-6, plus 1e-6 of the column's
//!   largest magnitude (the soil energy of a period is a difference of the accumulated soil work,
//!   ~1e4 J after 300 periods, so its absolute accuracy is about 1e-8 of that, not of the period's
//!   figure, which can be close to 0).
//!
//! Those tolerances are far above what the integration tolerance moves (the same runs at rtol
//! 1e-11 instead of 1e-8 change forces by < 1e-7, times by < 2e-10 s), so a golden file fails on a
//! change of physics or of the output's meaning, not on a harmless change of step placement. For
//! that reason the peak-to-peak amplitudes are sampled at 64 points per step
//! (`PeriodStats::samples_per_step`), where they are converged to ~2e-7; at the default 3 points
//! they move by up to 7e-5 with the step sequence.
//!
//! Only periodic motions make golden files (a chaotic run amplifies the last bit): every case
//! checks that its stroboscopic section repeats with its period `p` to 1e-6 of each component's
//! scale before comparing.
//!
//! Regenerate on purpose only: `UPDATE_GOLDEN=1 cargo test -p compactor-tests --test suite golden::`.

use std::fmt::Write as _;

use compactor_core::model::EventKind;
use compactor_core::simulate::{EventLog, PeriodStats, Simulation, Stroboscope, SECTION_LEN};
use compactor_core::Scenario;
use compactor_tests::*;

/// One golden case.
struct Case {
    scenario: &'static str,
    m_a: f64,
    periods: u64,
    /// Why this load (when it is not the one first asked for).
    note: &'static str,
}

const CASES: &[Case] = &[
    Case {
        scenario: "frame1",
        m_a: 1000.0,
        periods: 300,
        note: "periodic loss of contact, period 1.",
    },
    Case {
        scenario: "frame1",
        m_a: 400.0,
        periods: 300,
        note: "period-2 alternating: a touchdown in every period, peak forces alternating \
               (just above the 380 kg where frame 1's double jump ends, Table 1 soil).",
    },
    Case {
        scenario: "frame1",
        m_a: 250.0,
        periods: 2000,
        note: "the paper's frame-1 finding, double jump (period 2, one touchdown per two \
               periods). With Table 1's soil it converges within 300 periods; the case runs \
               2000 to pin a long run (2000 periods of settlement drift in the absolute \
               positions, which the relative figures must not feel).",
    },
    Case {
        scenario: "frame2",
        m_a: 700.0,
        periods: 300,
        note: "period-2 alternating (two touchdowns per two periods, alternating peaks).",
    },
    Case {
        scenario: "frame2",
        m_a: 520.0,
        periods: 300,
        note: "double jump (period 2, one touchdown per two periods) on the stiffer soil of the \
               second pass. Chosen instead of 1000 kg, whose period-2 transient is still at \
               1e-5 after 300 periods.",
    },
    Case {
        scenario: "frame3",
        m_a: 250.0,
        periods: 300,
        note: "periodic loss of contact, period 1 (the paper's frame-3 finding).",
    },
    Case {
        scenario: "frame3",
        m_a: 1000.0,
        periods: 300,
        note: "periodic loss of contact, period 1.",
    },
];

impl Case {
    fn file_name(&self) -> String {
        if self.periods == 300 {
            format!("{}_m_a{}.golden", self.scenario, self.m_a)
        } else {
            format!("{}_m_a{}_{}.golden", self.scenario, self.m_a, self.periods)
        }
    }
}

/// The smallest `p <= 8` with which the last 40 stroboscopic samples repeat to `1e-6` of each
/// component's scale (its largest magnitude over those samples, at least 0.1 mm, 1 cm/s or 1 kN),
/// and the worst relative repeat error for that `p`.
fn period_of(samples: &[(u64, [f64; SECTION_LEN])]) -> Option<(usize, f64)> {
    let last = &samples[samples.len() - 40..];
    // Components: z1-z2, v1, v2, F_b, z1-z_p, z_e.
    let floor: [f64; SECTION_LEN] = [1e-4, 1e-2, 1e-2, 1e3, 1e-4, 1e-4];
    let mut scale = floor;
    for (_, x) in last {
        for i in 0..SECTION_LEN {
            scale[i] = scale[i].max(x[i].abs());
        }
    }
    (1..=8).find_map(|p| {
        let worst = (0..last.len() - p)
            .flat_map(|k| (0..SECTION_LEN).map(move |i| (k, i)))
            .map(|(k, i)| (last[k + p].1[i] - last[k].1[i]).abs() / scale[i])
            .fold(0.0, f64::max);
        (worst < 1e-6).then_some((p, worst))
    })
}

/// Runs a case and renders its golden text.
fn render(case: &Case) -> String {
    let s =
        Scenario::bundled_with_overrides(case.scenario, &[format!("m_a={}", case.m_a)]).unwrap();
    let p = s.params;
    let period = p.exciter.period_s();
    let mut sim = Simulation::new(&p, Default::default()).unwrap();
    let mut stats = PeriodStats::default();
    stats.samples_per_step = 64;
    let mut obs = (stats, EventLog::default(), Stroboscope::default());
    sim.run_periods(case.periods, &mut obs).unwrap();
    let (stats, log, strobe) = obs;
    let (per, worst) = period_of(&strobe.samples).unwrap_or_else(|| {
        panic!(
            "{}: not periodic after {} periods; a golden file needs a periodic motion",
            case.file_name(),
            case.periods
        )
    });
    let k0 = case.periods - 4;
    let mut out = String::new();
    let w = &mut out;
    writeln!(w, "# Golden output of compactor-core: scenario {}, m_a = {} kg (load mode {}), {} periods of {} Hz from the default initial state (static equilibrium), default tolerances.", case.scenario, case.m_a, mode_name(p.load.mode), case.periods, p.exciter.freq_hz).unwrap();
    writeln!(w, "# Motion: {}", case.note).unwrap();
    writeln!(w, "# Periodicity checked by the test: the stroboscopic section repeats with p = {per} to {worst:.1e} of each component's scale over the last 40 periods.").unwrap();
    writeln!(w, "# Regenerate only on purpose, after checking why it changed: UPDATE_GOLDEN=1 cargo test -p compactor-tests --test suite golden::").unwrap();
    writeln!(w, "# Compared with: forces relative 1e-6 (+1e-3 N), times 1e-9 s, counts and kinds exactly, other figures relative 1e-6 (+1e-6 of the column's largest value). See tests/suite/golden.rs.").unwrap();
    writeln!(
        w,
        "# Periods are numbered from 0 at t = 0; t_in_period_s = t - k T with T = 1/f."
    )
    .unwrap();
    writeln!(w, "[events]").unwrap();
    writeln!(w, "# period kind t_in_period_s force_after_n").unwrap();
    for e in &log.events {
        let k = (e.t_s / period).floor() as u64;
        if k >= k0 {
            writeln!(
                w,
                "{k} {} {:.12} {:.9e}",
                e.kind,
                e.t_s - k as f64 * period,
                e.force_after_n
            )
            .unwrap();
        }
    }
    writeln!(w, "[periods]").unwrap();
    writeln!(w, "# period peak_force_n min_force_n contact_time_s flight_time_s touchdowns plastic_settlement_m soil_energy_j plate_p2p_m frame_p2p_m").unwrap();
    for f in &stats.periods()[k0 as usize..] {
        assert_eq!(
            f.index,
            f.t_start_s.mul_add(p.exciter.freq_hz, 0.5).floor() as u64
        );
        writeln!(
            w,
            "{} {:.9e} {:.9e} {:.12} {:.12} {} {:.9e} {:.9e} {:.9e} {:.9e}",
            f.index,
            f.peak_force_n,
            f.min_force_n,
            f.contact_time_s,
            f.flight_time_s,
            f.touchdowns,
            f.plastic_settlement_m,
            f.soil_energy_j,
            f.plate_p2p_m,
            f.frame_p2p_m
        )
        .unwrap();
    }
    // Every event kind written must parse back.
    for k in EventKind::ALL {
        assert!(!k.to_string().contains(' '));
    }
    out
}

/// How a column is compared.
#[derive(Clone, Copy, Debug)]
enum Cmp {
    Exact,
    Force,
    Time,
    Figure,
}

const EVENT_COLS: &[Cmp] = &[Cmp::Exact, Cmp::Exact, Cmp::Time, Cmp::Force];
const PERIOD_COLS: &[Cmp] = &[
    Cmp::Exact,
    Cmp::Force,
    Cmp::Force,
    Cmp::Time,
    Cmp::Time,
    Cmp::Exact,
    Cmp::Figure,
    Cmp::Figure,
    Cmp::Figure,
    Cmp::Figure,
];

/// Data rows of one section.
fn section<'a>(text: &'a str, name: &str) -> Vec<Vec<&'a str>> {
    let mut inside = false;
    let mut rows = Vec::new();
    for line in text.lines() {
        let line = line.trim();
        if line.starts_with('[') {
            inside = line == name;
        } else if inside && !line.is_empty() && !line.starts_with('#') {
            rows.push(line.split_whitespace().collect());
        }
    }
    rows
}

/// All differences beyond tolerance between a stored and a fresh golden text.
fn compare(expected: &str, actual: &str) -> Vec<String> {
    let mut diffs = Vec::new();
    for (name, cols) in [("[events]", EVENT_COLS), ("[periods]", PERIOD_COLS)] {
        let (e, a) = (section(expected, name), section(actual, name));
        if e.len() != a.len() {
            diffs.push(format!("{name}: {} rows stored, {} now", e.len(), a.len()));
            continue;
        }
        // Column scales for the `Figure` comparisons.
        let scale: Vec<f64> = (0..cols.len())
            .map(|j| {
                e.iter()
                    .filter_map(|r| r.get(j)?.parse::<f64>().ok())
                    .fold(0.0f64, |m, v| m.max(v.abs()))
            })
            .collect();
        for (i, (re, ra)) in e.iter().zip(&a).enumerate() {
            if re.len() != cols.len() || ra.len() != cols.len() {
                diffs.push(format!("{name} row {i}: malformed: {re:?} / {ra:?}"));
                continue;
            }
            for (j, cmp) in cols.iter().enumerate() {
                let ok = match cmp {
                    Cmp::Exact => re[j] == ra[j],
                    _ => {
                        let (x, y): (f64, f64) = match (re[j].parse(), ra[j].parse()) {
                            (Ok(x), Ok(y)) => (x, y),
                            _ => {
                                diffs.push(format!("{name} row {i} col {j}: not a number"));
                                continue;
                            }
                        };
                        match cmp {
                            Cmp::Force => close(x, y, 1e-6, FORCE_FLOOR_N),
                            Cmp::Time => (x - y).abs() <= 1e-9,
                            Cmp::Figure => close(x, y, 1e-6, 1e-6 * scale[j]),
                            Cmp::Exact => unreachable!(),
                        }
                    }
                };
                if !ok {
                    diffs.push(format!(
                        "{name} row {i} col {j} ({cmp:?}): stored {}, now {}",
                        re[j], ra[j]
                    ));
                }
            }
        }
    }
    diffs
}

#[test]
fn golden_outputs_of_the_bundled_scenarios() {
    let mut failures = Vec::new();
    for case in CASES {
        let path = golden_dir().join(case.file_name());
        let actual = render(case);
        if update_golden() {
            std::fs::create_dir_all(golden_dir()).unwrap();
            std::fs::write(&path, &actual).unwrap();
            eprintln!("wrote {}", path.display());
            continue;
        }
        let expected = std::fs::read_to_string(&path).unwrap_or_else(|e| {
            panic!(
                "{}: {e}; generate it with UPDATE_GOLDEN=1 cargo test -p compactor-tests --test suite golden::",
                path.display()
            )
        });
        let diffs = compare(&expected, &actual);
        let n_events = section(&actual, "[events]").len();
        eprintln!(
            "{}: {n_events} events and 4 periods compared, {} differences",
            case.file_name(),
            diffs.len()
        );
        if !diffs.is_empty() {
            let fresh = std::env::temp_dir().join(case.file_name());
            std::fs::write(&fresh, &actual).unwrap();
            failures.push(format!(
                "{} (fresh output in {}):\n  {}",
                path.display(),
                fresh.display(),
                diffs.join("\n  ")
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "golden mismatch:\n{}",
        failures.join("\n")
    );
}

/// The comparison itself can fail: a force off by 2e-6, a time off by 2e-9 s, a wrong event kind
/// and a figure off by 5e-6 (its tolerance is 1e-6 relative plus 1e-6 of the column's largest
/// value, so 2e-6 for that largest value) are each caught; values within tolerance are not.
#[test]
fn golden_comparison_catches_small_changes() {
    let text = "[events]\n0 touchdown 0.010000000000 1.000000000e5\n[periods]\n\
                0 1.0e5 0.0 0.003 0.016 1 1.0e-3 100.0 5.0e-3 1.0e-3\n";
    assert!(compare(text, text).is_empty());
    let cases = [
        ("1.000000000e5\n[periods]", "1.000002000e5\n[periods]", 1),
        ("0.010000000000", "0.010000002000", 1),
        ("touchdown", "lift_off", 1),
        (" 100.0 ", " 100.0005 ", 1),
        (" 100.0 ", " 100.0001 ", 0),
        ("1.000000000e5\n[periods]", "1.000000500e5\n[periods]", 0),
        ("0.010000000000", "0.010000000500", 0),
    ];
    for (from, to, n) in cases {
        let changed = text.replacen(from, to, 1);
        assert_ne!(changed, text, "{from}");
        assert_eq!(compare(text, &changed).len(), n, "{from} -> {to}");
    }
}
