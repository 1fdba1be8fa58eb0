//! Transient chaos: a cell's label is its attractor. A run that is chaotic for a while and then
//! settles onto a stable orbit before the horizon (`chaos_horizon_periods`) is labelled by the
//! orbit, with the chaotic transient's length; a run still chaotic at the horizon stays chaotic.

use compactor_core::map::{AxisParam, CellBuilder, StandardBuilder};
use compactor_core::model::idx;
use compactor_core::modes::{classify, classify_run, ClassifyOptions, Decision, Mode, SteadyState};
use compactor_core::ode::Tolerances;
use compactor_core::params::ModelParams;
use compactor_core::simulate::Simulation;
use compactor_core::Scenario;

/// Frame 1 at frequency `f_hz`, added mass `m_a_kg` and soil stiffness `k_e` (with `k_p` and
/// `c_e` scaled as the first map's soil axis scales them).
fn frame1(f_hz: f64, m_a_kg: f64, k_e: f64) -> ModelParams {
    StandardBuilder {
        base: Scenario::bundled("frame1").expect("bundled").params,
        params: vec![
            AxisParam::FreqHz,
            AxisParam::AddedMassKg,
            AxisParam::SoilStiffness,
        ],
    }
    .params(&[f_hz, m_a_kg, k_e])
    .expect("the cell's parameters")
}

/// The cell's note is the text of its decision.
fn note_is_the_decision(c: &SteadyState) {
    let d = c.decision.as_ref().expect("a decision");
    assert_eq!(c.note.as_deref(), Some(d.to_string().as_str()), "{d:?}");
}

/// Frame 1 with Table 1's soil at 62 Hz and 400 kg, the example of transient chaos.
fn frame1_at_62_hz_and_400_kg() -> ModelParams {
    let mut p = Scenario::bundled("frame1").expect("bundled").params;
    p.exciter.freq_hz = 62.0;
    p.load.added_mass_kg = 400.0;
    p
}

/// The run from rest with the frame displaced by `j` nm: a nearby initial state (`j = 0` is
/// rest itself).
fn classify_from(p: &ModelParams, j: i32, opts: &ClassifyOptions) -> SteadyState {
    let mut sim = Simulation::new(p, Tolerances::default()).expect("the run starts");
    let (mut y, phase) = sim.raw_state();
    y[idx::Z2] += f64::from(j) * 1e-9;
    sim.set_state(y, phase).expect("a nearby state");
    classify_run(&mut sim, opts).expect("the run classifies")
}

/// The cells of `js` classified with `opts` on two threads, in the order of `js`.
fn classify_all(p: &ModelParams, js: &[i32], opts: &ClassifyOptions) -> Vec<SteadyState> {
    let mut out: Vec<Option<SteadyState>> = vec![None; js.len()];
    std::thread::scope(|s| {
        let (a, b) = out.split_at_mut(js.len() / 2);
        let (ja, jb) = js.split_at(js.len() / 2);
        for (part, jp) in [(a, ja), (b, jb)] {
            s.spawn(move || {
                for (o, &j) in part.iter_mut().zip(jp) {
                    *o = Some(classify_from(p, j, opts));
                }
            });
        }
    });
    out.into_iter().map(|c| c.expect("classified")).collect()
}

/// Rest and rest with the frame displaced by up to `n` nm either way.
fn nearby(n: i32) -> Vec<i32> {
    std::iter::once(0)
        .chain((1..=n).flat_map(|j| [j, -j]))
        .collect()
}

/// A horizon long enough for nearly every nearby start of the 62 Hz, 400 kg cell to settle
/// (their transients spread over about 1,000 to 8,000 periods).
const LONG_HORIZON: u64 = 8000;

/// `c` is the cell's stable double jump: period 2, one touchdown, the figures of `like` (an
/// orbit's); by its orbit (with the chaotic transient, a positive exponent before it and a
/// stable multiplier; figures to Newton's accuracy) or, where the run settled before the
/// exponent's stage, by the period test on its window (figures to the window's sampling).
fn the_double_jump(c: &SteadyState, like: &SteadyState) {
    assert_eq!(c.mode, Mode::DoubleJump, "{:?}", c.note);
    assert_eq!((c.period, c.touchdowns), (Some(2), Some(1)), "{:?}", c.note);
    let rel = if c.chaotic_transient_periods.is_some() {
        1e-6
    } else {
        1e-3
    };
    for (a, b) in [
        (c.peak_force_n, like.peak_force_n),
        (c.plate_p2p_m, like.plate_p2p_m),
        (c.soil_power_w, like.soil_power_w),
    ] {
        assert!((a - b).abs() <= rel * b.abs(), "{a} vs {b}: {:?}", c.note);
    }
    note_is_the_decision(c);
    match c.decision {
        Some(Decision::SettledAfterChaos {
            period: 2,
            transient_periods,
            exponent,
        }) => {
            assert_eq!(c.chaotic_transient_periods, Some(transient_periods));
            assert!(exponent.per_s > 0.0, "{exponent:?}");
            assert!(c.multiplier_modulus.is_some_and(|m| m < 1.0), "{c:?}");
            let note = c.note.as_deref().unwrap_or_default();
            let text = format!("after a chaotic transient of {transient_periods} periods");
            assert!(note.contains(&text), "{note}");
        }
        Some(Decision::PeriodConfirmed { period: 2, .. }) => {
            assert_eq!(c.chaotic_transient_periods, None)
        }
        ref d => panic!("not the double jump's decision: {d:?}"),
    }
}

/// Frame 1 with Table 1's soil at 62 Hz and 400 kg is chaotic for a while (a positive
/// exponent) and then a stable double jump. A transient's length is exponentially sensitive to
/// the initial state (and to the last bit of any arithmetic), so what is pinned is the physics:
/// from rest and from starts a few nm away the run settles onto the same double jump; most do
/// within the long horizon, after transients of thousands of periods; and at the default
/// horizon each cell is labelled by the double jump or as chaos consistently with where its
/// long run settled, a share of them by the watch up to the horizon.
#[test]
fn frame1_at_62_hz_and_400_kg_settles_onto_its_double_jump_from_rest_and_nearby_starts() {
    let p = frame1_at_62_hz_and_400_kg();
    let opts = ClassifyOptions::default();
    let horizon = opts.chaos_horizon_periods;
    let long_opts = ClassifyOptions {
        chaos_horizon_periods: LONG_HORIZON,
        ..opts
    };
    // `nearby(24)` begins with `nearby(6)`: the long runs are the first starts' of the short.
    let (js, all) = (nearby(6), nearby(24));
    let long = classify_all(&p, &js, &long_opts);
    let short = classify_all(&p, &all, &opts);
    let settled: Vec<&SteadyState> = long.iter().filter(|c| c.mode != Mode::Chaotic).collect();
    let orbit = settled
        .iter()
        .find(|c| c.chaotic_transient_periods.is_some())
        .expect("a run settled after chaos");
    for c in &long {
        if c.mode == Mode::Chaotic {
            chaotic_by_its_exponent(c);
            assert!(c.periods_run >= LONG_HORIZON, "{}", c.periods_run);
        } else {
            the_double_jump(c, orbit);
        }
    }
    assert!(
        3 * settled.len() >= 2 * js.len(),
        "{} settled",
        settled.len()
    );
    let mut transients: Vec<u32> = settled
        .iter()
        .filter_map(|c| c.chaotic_transient_periods)
        .collect();
    transients.sort_unstable();
    let median = transients[transients.len() / 2];
    assert!((500..=6000).contains(&median), "{transients:?}");
    // The default horizon labels each start as its long run says: settled before the horizon,
    // the same orbit after the same transient (found in the same samples; the watch's last
    // block may end earlier); chaotic at the horizon, settled after it.
    for ((c, l), j) in short.iter().zip(&long).zip(&js) {
        if c.mode == Mode::Chaotic {
            chaotic_by_its_exponent(c);
            assert!(c.periods_run >= horizon, "{j}: {}", c.periods_run);
            assert!(l.periods_run > horizon, "{j}: settled early {:?}", l.note);
        } else {
            the_double_jump(c, orbit);
            let (a, b) = (c.chaotic_transient_periods, l.chaotic_transient_periods);
            assert!(a.is_some() == b.is_some(), "{j}: {a:?} {b:?}");
            let d = a.unwrap_or(0).abs_diff(b.unwrap_or(0));
            assert!(d <= 10, "{j}: {a:?} {b:?}");
        }
    }
    // At the default horizon a share of the nearby starts is labelled by the watch up to it.
    let mut watched = 0;
    for c in &short {
        if c.mode == Mode::Chaotic {
            chaotic_by_its_exponent(c);
        } else {
            the_double_jump(c, orbit);
            watched += usize::from(c.chaotic_transient_periods.is_some());
        }
    }
    // About a quarter of them; a horizon too short to see a transient end sees none.
    assert!(
        watched >= 4,
        "{watched} of {} settled after chaos",
        all.len()
    );
    // Without the watch up to the horizon the transient is taken for the attractor.
    let none = ClassifyOptions {
        chaos_horizon_periods: 0,
        ..opts
    };
    chaotic_by_its_exponent(&classify_from(&p, 0, &none));
}

/// `c` is labelled chaotic, by a positive exponent, with no transient reported, and its note
/// is that decision's.
fn chaotic_by_its_exponent(c: &SteadyState) {
    assert_eq!(c.mode, Mode::Chaotic, "{:?}", c.note);
    assert_eq!(c.chaotic_transient_periods, None);
    assert!(
        matches!(c.decision, Some(Decision::ChaoticByExponent { .. })),
        "{:?}",
        c.decision
    );
    note_is_the_decision(c);
}

/// Frame 1 at 62 Hz without load on the first map's second-softest soil stays chaotic up to
/// 20,000 periods from rest: it is chaotic at the horizon, with no transient reported, and it
/// ran to the horizon.
#[test]
fn a_cell_chaotic_to_the_horizon_stays_chaotic() {
    let opts = ClassifyOptions::default();
    let c = classify(&frame1(62.0, 0.0, 5.625e7), Tolerances::default(), &opts)
        .expect("the run classifies");
    chaotic_by_its_exponent(&c);
    assert!(c.lyapunov_per_s.is_some_and(|l| l > 0.0), "{c:?}");
    assert!(
        c.periods_run >= opts.chaos_horizon_periods,
        "{}",
        c.periods_run
    );
}
