//! The rocking plate (MODEL.md, "The rocking plate: heave and pitch") against checks nobody
//! tuned: with the exciter on the plate's mass centre it is the vertical model (pitch exactly
//! zero, heave, forces and events the vertical model's); on elastic soil in continuous contact
//! it is the linear 4-DOF system, whose steady state and Floquet multipliers are computed here
//! from the matrices alone; a symmetric start gives no pitch; the static equilibrium balances
//! whatever the lever arms; and the energy balances period by period.

use compactor_core::model::rocking::{
    idx, Edge, EdgeEvent, RockingGeometry, RockingModel, RockingRun, RockingState, STATE_LEN,
};
use compactor_core::model::{EventKind, Phase, PlateState};
use compactor_core::ode::{SpeedHooks, System, Tolerances};
use compactor_core::params::ModelParams;
use compactor_core::simulate::{EventRecord, Observer, Simulation, StepView};
use compactor_core::Scenario;

// The integrator's stage nodes, from its own tableau file (the core keeps the tableau private).
#[allow(dead_code)]
#[path = "../../src/ode/tableau.rs"]
mod tableau;

fn scenario(name: &str, overrides: &[&str]) -> ModelParams {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scenario::bundled_with_overrides(name, &o).unwrap().params
}

/// The vertical run sampled on the grid `k dt` from the dense output (as [`RockingRecorder`]
/// samples the rocking run), and its events.
#[derive(Default)]
struct VerticalRecorder {
    dt_s: f64,
    next_k: u64,
    rows: Vec<PlateState>,
    events: Vec<EventRecord>,
}

impl Observer for VerticalRecorder {
    fn on_step(&mut self, step: &StepView<'_>) {
        loop {
            let t = self.next_k as f64 * self.dt_s;
            if t > step.t_end_s {
                return;
            }
            if t >= step.t_start_s {
                self.rows.push(step.state_at(t));
            }
            self.next_k += 1;
        }
    }
    fn on_event(&mut self, e: &EventRecord, _: &PlateState, _: &PlateState) {
        self.events.push(*e);
    }
}

/// The rocking run sampled on the grid `k dt` from `from_s` on, and its edge events.
#[derive(Default)]
struct RockingRecorder {
    dt_s: f64,
    next_k: u64,
    rows: Vec<RockingState>,
    events: Vec<EdgeEvent>,
}

impl RockingRecorder {
    fn new(dt_s: f64, from_s: f64) -> Self {
        Self {
            dt_s,
            next_k: (from_s / dt_s).ceil().max(0.0) as u64,
            ..Self::default()
        }
    }
}

impl Observer<RockingModel, STATE_LEN> for RockingRecorder {
    fn on_step(&mut self, step: &StepView<'_, RockingModel, STATE_LEN>) {
        loop {
            let t = self.next_k as f64 * self.dt_s;
            if t > step.t_end_s {
                return;
            }
            if t >= step.t_start_s {
                self.rows.push(step.state_at(t));
            }
            self.next_k += 1;
        }
    }
    fn on_event(&mut self, e: &EdgeEvent, _: &RockingState, _: &RockingState) {
        self.events.push(*e);
    }
}

/// Peak-to-peak of a signal, its amplitude for the comparisons.
fn span(v: impl Iterator<Item = f64>) -> f64 {
    let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
        (lo.min(x), hi.max(x))
    });
    hi - lo
}

/// Every edge quantity of the two edges is the same number.
fn edges_equal(r: &RockingState) -> bool {
    let (f, b) = (&r.front, &r.rear);
    f.z_m == b.z_m
        && f.v_m_s == b.v_m_s
        && f.a_m_s2 == b.a_m_s2
        && f.z_e_m == b.z_e_m
        && f.z_p_m == b.z_p_m
        && f.force_n == b.force_n
        && f.buffer_force_n == b.buffer_force_n
        && f.soil_work_j == b.soil_work_j
        && f.phase == b.phase
}

/// Runs both models `n` periods on `p`'s grid of `T/40`, the rocking one with the exciter on
/// the plate's mass centre.
fn both(p: &ModelParams, tol: Tolerances, n: u64) -> (VerticalRecorder, RockingRecorder) {
    let dt = p.exciter.period_s() / 40.0;
    let mut vert = VerticalRecorder {
        dt_s: dt,
        ..Default::default()
    };
    Simulation::new(p, tol)
        .unwrap()
        .run_periods(n, &mut vert)
        .unwrap();
    let mut rock = RockingRecorder::new(dt, 0.0);
    RockingRun::rocking(p, &RockingGeometry::default().centred(), tol)
        .unwrap()
        .run_periods(n, &mut rock)
        .unwrap();
    (vert, rock)
}

/// The pitch is exactly zero and the edges are the same numbers at every sample, and every
/// vertical event is a pair of edge events of the same kind and phases, the front's located and
/// the rear switching with it at the same instant; returns the largest difference of the event
/// times from the vertical model's, s.
fn check_mirror(name: &str, vert: &VerticalRecorder, rock: &RockingRecorder) -> f64 {
    assert_eq!(rock.rows.len(), vert.rows.len(), "{name}");
    for r in &rock.rows {
        assert!(
            r.pitch1_rad == 0.0 && r.pitch2_rad == 0.0,
            "{name}: t {} s: pitch {:e}, {:e} rad",
            r.t_s,
            r.pitch1_rad,
            r.pitch2_rad
        );
        assert!(edges_equal(r), "{name}: t {} s: {r:?}", r.t_s);
    }
    assert!(
        vert.events.len() > 100,
        "{name}: {} events",
        vert.events.len()
    );
    assert_eq!(rock.events.len(), 2 * vert.events.len(), "{name}");
    let mut worst: f64 = 0.0;
    for (v, pair) in vert.events.iter().zip(rock.events.chunks(2)) {
        let (f, r) = (pair[0], pair[1]);
        let at = v.t_s;
        assert_eq!(
            (f.edge, r.edge),
            (Edge::Front, Edge::Rear),
            "{name}: t {at} s"
        );
        assert!(f.located && !r.located, "{name}: t {at} s: {f:?} {r:?}");
        assert_eq!((f.kind, r.kind), (v.kind, v.kind), "{name}: t {at} s");
        assert_eq!((f.from, f.to), (v.from, v.to), "{name}: t {at} s");
        assert_eq!((r.from, r.to), (v.from, v.to), "{name}: t {at} s");
        assert_eq!(f.t_s, r.t_s, "{name}: t {at} s");
        worst = worst.max((f.t_s - v.t_s).abs());
    }
    worst
}

/// With `x_e = h_e = 0` nothing excites pitch: over 200 periods of each bundled frame at its
/// bundled load the pitch of plate and frame is exactly zero, the two edges are the same numbers,
/// the events pair up ([`check_mirror`]), and heave, velocities, the soil force (both edges
/// together) and the plastic settlement equal the vertical model's to 1e-10 of each one's
/// peak-to-peak, the event times to 1e-10 T.
///
/// The two runs take their steps from error norms that differ in rounding (a mean over 16
/// components against one over 8), so they separate at rounding level. At the default event
/// location tolerance of 1e-12 s that moves a located instant by up to the tolerance, and the
/// soil force rises at up to 3e8 N/s after a touchdown: 2e-9 of its peak-to-peak, the vertical
/// model's own resolution at that setting (measured: 2.1e-9 of `F_b`, 1.1e-10 T). So the
/// comparison locates events to 1e-14 s, where only rounding separates the runs (measured:
/// 3.1e-11 of `F_b`, 6e-12 of `v1`, 1.1e-12 T); the mirror holds at the default as well.
#[test]
fn centred_exciter_gives_zero_pitch_and_the_vertical_model() {
    for name in ["frame1", "frame2", "frame3"] {
        let p = scenario(name, &[]);
        let (vert, rock) = both(&p, Tolerances::default(), 200);
        check_mirror(name, &vert, &rock);

        let tol = Tolerances {
            event_time_tol_s: 1e-14,
            ..Tolerances::default()
        };
        let (vert, rock) = both(&p, tol, 200);
        let worst_t = check_mirror(name, &vert, &rock);
        let period = p.exciter.period_s();
        assert!(
            worst_t <= 1e-10 * period,
            "{name}: events {worst_t:e} s apart"
        );
        type Pick<'a> = (&'a str, fn(&PlateState) -> f64, fn(&RockingState) -> f64);
        let picks: [Pick; 6] = [
            ("z1", |v| v.z1_m, |r| r.z1_m),
            ("z2", |v| v.z2_m, |r| r.z2_m),
            ("v1", |v| v.v1_m_s, |r| r.v1_m_s),
            ("v2", |v| v.v2_m_s, |r| r.v2_m_s),
            ("F_b", |v| v.soil_force_n, |r| r.soil_force_n),
            ("z_p", |v| v.z_p_m, |r| r.front.z_p_m),
        ];
        for (what, of_v, of_r) in picks {
            let amp = span(vert.rows.iter().map(of_v));
            let worst = vert
                .rows
                .iter()
                .zip(&rock.rows)
                .map(|(v, r)| {
                    assert_eq!(v.t_s, r.t_s);
                    (of_v(v) - of_r(r)).abs()
                })
                .fold(0.0, f64::max);
            assert!(
                worst <= 1e-10 * amp,
                "{name}: {what}: {worst:e} against a peak-to-peak of {amp:e}"
            );
        }
    }
}

/// The linear case: purely elastic soil (`k_p = inf`) under a hold-down heavy enough that no edge
/// lifts, the frame-1 soil at 30 Hz with a quarter of the unbalance, MODEL.md's geometry. In
/// `q = (z1, φ1, z2, φ2)` the model is then `M q'' + C q' + K q = F(t)` with
/// `F = (-F_ex, -x_e F_ex + h_e F_h, 0, 0)` (weights aside), the matrices from the machine, the
/// soil and the geometry alone.
struct Linear {
    p: ModelParams,
    g: RockingGeometry,
    m: nalgebra::Matrix4<f64>,
    c: nalgebra::Matrix4<f64>,
    k: nalgebra::Matrix4<f64>,
}

impl Linear {
    fn new() -> Self {
        let p = scenario("frame1", &["k_p=inf", "e=0.008", "m_a=3000", "f=30"]);
        let g = RockingGeometry::default();
        let mc = &p.machine;
        let (a, half) = (g.buffer_arm_m, 0.5 * g.contact_length_m);
        let stiffness = |kr: f64, ke: f64| {
            nalgebra::Matrix4::new(
                kr + ke,
                0.0,
                -kr,
                0.0,
                0.0,
                kr * a * a + ke * half * half,
                0.0,
                -kr * a * a,
                -kr,
                0.0,
                kr,
                0.0,
                0.0,
                -kr * a * a,
                0.0,
                kr * a * a,
            )
        };
        Self {
            m: nalgebra::Matrix4::from_diagonal(&nalgebra::Vector4::new(
                mc.lower_mass_kg(),
                g.plate_pitch_inertia_kg_m2,
                p.frame_inertia_kg(),
                g.frame_pitch_inertia_kg_m2,
            )),
            c: stiffness(mc.buffer_damping_ns_per_m, p.soil.damping_ns_per_m),
            k: stiffness(mc.buffer_stiffness_n_per_m, p.soil.stiffness_n_per_m),
            p,
            g,
        }
    }

    /// Complex amplitudes `X` of the steady state `q = q_static + Im(X e^{iψ})`,
    /// `ψ = θt + φ0`: `(K - θ² M + iθ C) X = F̂` with `F_ex = Im(A e^{iψ})` and
    /// `F_h = Im(i s A e^{iψ})`.
    fn steady_amplitudes(&self) -> [nalgebra::Complex<f64>; 4] {
        use nalgebra::Complex;
        let w = self.p.exciter.omega_rad_s();
        let amp = self.p.exciter_amplitude_n();
        let z = self.k.map(|x| Complex::new(x, 0.0)) - self.m.map(|x| Complex::new(w * w * x, 0.0))
            + self.c.map(|x| Complex::new(0.0, w * x));
        let s = self.g.sense.sign();
        let f = nalgebra::Vector4::new(
            Complex::new(-amp, 0.0),
            Complex::new(
                -self.g.exciter_ahead_m * amp,
                self.g.exciter_above_m * s * amp,
            ),
            Complex::new(0.0, 0.0),
            Complex::new(0.0, 0.0),
        );
        let x = z.lu().solve(&f).expect("regular");
        [x[0], x[1], x[2], x[3]]
    }

    /// The first-order matrix of `(q, q')`.
    fn first_order(&self) -> nalgebra::SMatrix<f64, 8, 8> {
        let inv = self.m.try_inverse().expect("masses");
        let mut a = nalgebra::SMatrix::<f64, 8, 8>::zeros();
        a.fixed_view_mut::<4, 4>(0, 4)
            .copy_from(&nalgebra::Matrix4::identity());
        a.fixed_view_mut::<4, 4>(4, 0).copy_from(&(-inv * self.k));
        a.fixed_view_mut::<4, 4>(4, 4).copy_from(&(-inv * self.c));
        a
    }
}

/// `(z1, φ1, z2, φ2, z1', φ1', z2', φ2')` of a rocking state.
fn coords(s: &RockingState) -> [f64; 8] {
    [
        s.z1_m,
        s.pitch1_rad,
        s.z2_m,
        s.pitch2_rad,
        s.v1_m_s,
        s.pitch_rate1_rad_s,
        s.v2_m_s,
        s.pitch_rate2_rad_s,
    ]
}

/// The raw state (both edges in U on elastic soil, `z_e` the edge's position) of coordinates
/// `q` ([`coords`]).
fn raw_of(g: &RockingGeometry, q: &[f64; 8]) -> compactor_core::model::rocking::State {
    let (half, a) = (0.5 * g.contact_length_m, g.buffer_arm_m);
    let mut y = [0.0; 16];
    for e in Edge::BOTH {
        let (b, s) = (e.base(), e.sign());
        y[b + idx::Z1] = q[0] + s * half * q[1];
        y[b + idx::V1] = q[4] + s * half * q[5];
        y[b + idx::Z2] = q[2] + s * a * q[3];
        y[b + idx::V2] = q[6] + s * a * q[7];
        y[b + idx::ZE] = y[b + idx::Z1];
    }
    y
}

/// The steady state of the linear case has the closed form's complex amplitudes in heave and
/// pitch of plate and frame, to 1e-6 of each (their fundamental over 4 periods after the
/// transient has decayed to 1e-10, sampled 64 times a period; measured: 4e-11 at most); no
/// edge ever lifts or changes phase.
#[test]
fn linear_continuous_contact_has_the_closed_form_steady_state() {
    let lin = Linear::new();
    let tol = Tolerances {
        rtol: 1e-11,
        atol: 1e-11,
        ..Tolerances::default()
    };
    let period = lin.p.exciter.period_s();
    // The slowest mode's decay sets the transient.
    let slowest = lin
        .first_order()
        .complex_eigenvalues()
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(slowest < 0.0, "{slowest}");
    let transient = ((1e-10f64).ln() / (slowest * period)).ceil() as u64;
    let mut run = RockingRun::rocking(&lin.p, &lin.g, tol).unwrap();
    let mut rec = RockingRecorder::new(period / 64.0, transient as f64 * period);
    run.run_periods(transient + 4, &mut rec).unwrap();
    assert!(rec.events.is_empty(), "{:?}", rec.events.first());
    let rows = &rec.rows[..4 * 64];
    let expect = lin.steady_amplitudes();
    let w = lin.p.exciter.omega_rad_s();
    for (j, x) in expect.iter().enumerate() {
        // X = (2i / N) Σ q(t_k) e^{-iψ_k} over whole periods.
        let sum: nalgebra::Complex<f64> = rows
            .iter()
            .map(|r| {
                let psi = w * r.t_s + lin.p.exciter.phase_rad;
                coords(r)[j] * nalgebra::Complex::new(psi.cos(), -psi.sin())
            })
            .sum();
        let got = sum * nalgebra::Complex::new(0.0, 2.0 / rows.len() as f64);
        assert!(
            (got - x).norm() <= 1e-6 * x.norm(),
            "coordinate {j}: {got} against the closed form's {x} ({:e})",
            (got - x).norm() / x.norm()
        );
    }
    // Pitch is there to be compared: the lever arms tilt the plate by about 13 µrad.
    assert!(
        expect[1].norm() > 1e-5 && expect[3].norm() > 1e-6,
        "{expect:?}"
    );
}

/// The linear case's Floquet multipliers are `exp(λ_i T)` for the eigenvalues `λ_i` of the
/// first-order matrix: the monodromy of the rocking run over one period, by central differences
/// in the eight coordinates around the steady state, has those eigenvalues to 1e-7 (measured:
/// 2e-9 at most).
#[test]
fn linear_continuous_contact_multipliers_are_the_exponentials_of_the_eigenvalues() {
    use nalgebra::Complex;
    let lin = Linear::new();
    let tol = Tolerances {
        rtol: 1e-11,
        atol: 1e-11,
        ..Tolerances::default()
    };
    let period = lin.p.exciter.period_s();
    let mut run = RockingRun::rocking(&lin.p, &lin.g, tol).unwrap();
    run.run_periods(100, &mut ()).unwrap();
    let (t0, base) = (run.t_s(), coords(&run.state()));
    let after = |q: &[f64; 8]| {
        let y = raw_of(&lin.g, q);
        let mut r =
            RockingRun::rocking_with_state(&lin.p, &lin.g, tol, t0, y, [Phase::Unloading; 2])
                .unwrap();
        let mut rec = RockingRecorder::new(period, f64::INFINITY);
        r.run_periods(1, &mut rec).unwrap();
        assert!(rec.events.is_empty(), "{:?}", rec.events.first());
        coords(&r.state())
    };
    // Steps of 1e-6 of each coordinate's typical size: the map is affine, so the difference
    // quotient is exact but for the integration error.
    let step = [1e-7, 1e-7, 1e-7, 1e-7, 1e-5, 1e-5, 1e-5, 1e-5];
    let mut mono = nalgebra::SMatrix::<f64, 8, 8>::zeros();
    for j in 0..8 {
        let (mut up, mut down) = (base, base);
        up[j] += step[j];
        down[j] -= step[j];
        let (a, b) = (after(&up), after(&down));
        for i in 0..8 {
            mono[(i, j)] = (a[i] - b[i]) / (2.0 * step[j]);
        }
    }
    let order = |v: &mut Vec<Complex<f64>>| {
        v.sort_by(|x, y| y.norm().total_cmp(&x.norm()).then(y.im.total_cmp(&x.im)))
    };
    let mut expect: Vec<Complex<f64>> = lin
        .first_order()
        .complex_eigenvalues()
        .iter()
        .map(|l| (l * period).exp())
        .collect();
    let mut got: Vec<Complex<f64>> = mono.complex_eigenvalues().iter().copied().collect();
    order(&mut expect);
    order(&mut got);
    for (g, e) in got.iter().zip(&expect) {
        assert!((g - e).norm() < 1e-7, "{got:?} against {expect:?}");
    }
    // Not all of them negligible: the slowest mode survives a period.
    assert!(expect[0].norm() > 0.1, "{expect:?}");
}

/// The static equilibrium has zero pitch and balances every force whatever the lever arms: at
/// rest there, with MODEL.md's geometry (`x_e`, `h_e` not zero), only the exciter accelerates
/// anything, the plate's heave by `-F_ex / (m_b + m_e)` and its pitch by `M_ex / J_b`; without an
/// unbalance nothing moves over 20 periods.
#[test]
fn static_equilibrium_is_level_and_at_rest_whatever_the_lever_arms() {
    for name in ["frame1", "frame3"] {
        for g in [
            RockingGeometry::default(),
            RockingGeometry::default().centred(),
        ] {
            let p = scenario(name, &[]);
            let model = RockingModel::new(&p, &g);
            let (y, _) = model.equilibrium();
            let s = model.observe(0.0, &y);
            assert!(s.pitch1_rad == 0.0 && s.pitch2_rad == 0.0, "{name}: {s:?}");
            assert_eq!(y[..8], y[8..], "{name}");
            for t in [0.0, 0.0071, 0.013] {
                let mut d = [0.0; 16];
                model.rhs(t, &y, &mut d);
                let s = model.observe(t, &y);
                let heave = -s.exciter_force_n / p.machine.lower_mass_kg();
                let pitch = s.exciter_moment_n_m / g.plate_pitch_inertia_kg_m2;
                let half = 0.5 * g.contact_length_m;
                for e in Edge::BOTH {
                    let b = e.base();
                    let expect = heave + e.sign() * half * pitch;
                    // Rounding of forces of the order of the weight.
                    let floor = 1e-12 * p.total_weight_n() / p.machine.lower_mass_kg();
                    assert!(
                        (d[b + idx::V1] - expect).abs() <= floor + 1e-12 * expect.abs(),
                        "{name}, t {t} s, {e:?}: {} against {expect} m/s²",
                        d[b + idx::V1]
                    );
                    assert!(
                        d[b + idx::V2].abs() <= floor,
                        "{name}: frame {}",
                        d[b + idx::V2]
                    );
                    for i in [idx::Z1, idx::Z2, idx::ZE, idx::ZP, idx::WSOIL] {
                        assert_eq!(d[b + i], 0.0, "{name}: component {i}");
                    }
                }
            }
            let still = scenario(name, &["m_e=0"]);
            let mut run = RockingRun::rocking(&still, &g, Tolerances::default()).unwrap();
            let mut rec = RockingRecorder::new(still.exciter.period_s() / 8.0, 0.0);
            run.run_periods(20, &mut rec).unwrap();
            assert!(rec.events.is_empty(), "{name}: {:?}", rec.events.first());
            let (y_end, _) = run.raw_state();
            let (y0, _) = RockingModel::new(&still, &g).equilibrium();
            for (i, (a, b)) in y_end.iter().zip(&y0).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-12 * b.abs().max(1e-9),
                    "{name}: {i}: {a} vs {b}"
                );
            }
        }
    }
}

/// A symmetric impulse gives no pitch: without an unbalance (so the lever arms exert nothing),
/// both plate edges thrown up at 1.5 m/s from the equilibrium (in flight from there: the soil
/// cannot pull) fall back onto the soil and settle through a touchdown, force peaks and
/// valleys with the pitch exactly zero and the edges the same numbers, the rear switching with the front at every event. The
/// same impulse on the front edge alone pitches the plate.
#[test]
fn a_symmetric_impulse_gives_no_pitch() {
    let p = scenario("frame1", &["m_e=0"]);
    let g = RockingGeometry::default();
    let (y0, phases) = RockingModel::new(&p, &g).equilibrium();
    let period = p.exciter.period_s();
    let kick = |edges: &[Edge]| {
        let (mut y, mut ph) = (y0, phases);
        for e in edges {
            y[e.base() + idx::V1] = -1.5;
            ph[e.index()] = Phase::Flight;
        }
        let mut run =
            RockingRun::rocking_with_state(&p, &g, Tolerances::default(), 0.0, y, ph).unwrap();
        let mut rec = RockingRecorder::new(period / 64.0, 0.0);
        run.run_periods(30, &mut rec).unwrap();
        rec
    };
    let rec = kick(&Edge::BOTH);
    let count = |k: EventKind| rec.events.iter().filter(|e| e.kind == k).count();
    assert!(
        count(EventKind::Touchdown) == 2 && count(EventKind::ForceValley) >= 2,
        "{:?}",
        rec.events
    );
    for r in &rec.rows {
        assert!(
            r.pitch1_rad == 0.0 && r.pitch2_rad == 0.0,
            "t {} s: {r:?}",
            r.t_s
        );
        assert!(edges_equal(r), "t {} s: {r:?}", r.t_s);
    }
    for pair in rec.events.chunks(2) {
        assert_eq!(pair.len(), 2, "{:?}", rec.events);
        assert_eq!((pair[0].edge, pair[1].edge), (Edge::Front, Edge::Rear));
        assert_eq!((pair[0].kind, pair[0].t_s), (pair[1].kind, pair[1].t_s));
    }
    let one = kick(&[Edge::Front]);
    let pitch = span(one.rows.iter().map(|r| r.pitch1_rad));
    assert!(pitch > 1e-3, "{pitch} rad");
}

/// Extra quadratures after the rocking state: exciter work, buffer, dashpot and plastic
/// dissipation.
const W_EX: usize = 16;
const D_R: usize = 17;
const D_E: usize = 18;
const W_P: usize = 19;

/// The rocking model with the energy quadratures of docs/model.md §6 for two bodies that heave
/// and pitch, integrated by the same Dormand–Prince (as tests/suite/energy.rs wraps the vertical
/// model): exciter power `-F_ex (z1' + x_e φ1') + h_e F_h φ1'` (the generalised forces of the
/// exciter on heave and pitch), buffer dissipation `Σ c_r/2 (z1b±' - z2±')²` at the two buffer
/// points, soil dashpots `Σ c_e/2 z_e±'²`, plastic work `Σ F_b± z_p±'`. Only `z_e'` and `z_p'`
/// come from the model's right-hand side (they are the soil law under test); the rest from the
/// observed positions, velocities and forces.
struct EnergyRocking {
    model: compactor_core::model::rocking::RockingModel,
}

fn head(y: &[f64; 20]) -> compactor_core::model::rocking::State {
    let mut s = [0.0; 16];
    s.copy_from_slice(&y[..16]);
    s
}

impl EnergyRocking {
    /// `K + V_g + V_r + V_e`, J; without the plate's pitch kinetic energy unless `pitch`.
    fn mechanical_energy(&self, t: f64, y: &[f64; 20], pitch: bool) -> f64 {
        let p = self.model.params();
        let g = self.model.geometry();
        let s = self.model.observe(t, &head(y));
        let m1 = p.machine.lower_mass_kg();
        let k = 0.5 * m1 * s.v1_m_s * s.v1_m_s
            + f64::from(u8::from(pitch))
                * (0.5 * g.plate_pitch_inertia_kg_m2 * s.pitch_rate1_rad_s * s.pitch_rate1_rad_s)
            + 0.5 * p.frame_inertia_kg() * s.v2_m_s * s.v2_m_s
            + 0.5 * g.frame_pitch_inertia_kg_m2 * s.pitch_rate2_rad_s * s.pitch_rate2_rad_s;
        let vg = -compactor_core::GRAVITY_M_S2
            * (m1 * s.z1_m + (p.machine.frame_mass_kg + p.load.added_mass_kg) * s.z2_m);
        let (kr, ke) = (p.machine.buffer_stiffness_n_per_m, p.soil.stiffness_n_per_m);
        let a = g.buffer_arm_m;
        let mut v = 0.0;
        for e in Edge::BOTH {
            let d = (s.z1_m + e.sign() * a * s.pitch1_rad) - (s.z2_m + e.sign() * a * s.pitch2_rad);
            let ze = s.edge(e).z_e_m;
            v += 0.25 * kr * d * d + 0.25 * ke * ze * ze;
        }
        k + vg + v
    }
}

impl System<20> for EnergyRocking {
    fn rhs(&self, t: f64, y: &[f64; 20], d: &mut [f64; 20]) {
        let s = head(y);
        let mut ds = [0.0; 16];
        self.model.rhs(t, &s, &mut ds);
        d[..16].copy_from_slice(&ds);
        let p = self.model.params();
        let g = self.model.geometry();
        let o = self.model.observe(t, &s);
        let (v1, w1) = (o.v1_m_s, o.pitch_rate1_rad_s);
        d[W_EX] = -o.exciter_force_n * (v1 + g.exciter_ahead_m * w1)
            + g.exciter_above_m * o.exciter_horizontal_n * w1;
        let (cr, ce) = (p.machine.buffer_damping_ns_per_m, p.soil.damping_ns_per_m);
        let a = g.buffer_arm_m;
        let (mut dr, mut de, mut wp) = (0.0, 0.0, 0.0);
        for e in Edge::BOTH {
            let (b, sg) = (e.base(), e.sign());
            let dv = (v1 + sg * a * w1) - (o.v2_m_s + sg * a * o.pitch_rate2_rad_s);
            dr += 0.5 * cr * dv * dv;
            de += 0.5 * ce * ds[b + idx::ZE] * ds[b + idx::ZE];
            wp += o.edge(e).force_n * ds[b + idx::ZP];
        }
        d[D_R] = dr;
        d[D_E] = de;
        d[W_P] = wp;
    }

    fn num_events(&self) -> usize {
        self.model.num_events()
    }

    fn active_events(&self) -> u32 {
        self.model.active_events()
    }

    fn events(&self, t: f64, y: &[f64; 20], g: &mut [f64]) {
        self.model.events(t, &head(y), g)
    }

    fn on_event(
        &mut self,
        event: usize,
        t: f64,
        y: &mut [f64; 20],
    ) -> compactor_core::ode::EventAction {
        let mut s = head(y);
        let a = self.model.on_event(event, t, &mut s);
        y[..16].copy_from_slice(&s);
        a
    }

    fn scale(&self) -> [f64; 20] {
        let mut sc = [1e2; 20];
        sc[..16].copy_from_slice(&self.model.scale());
        sc
    }
}

impl SpeedHooks<20> for EnergyRocking {}

/// Per period, relative to `W_ex` and worst over `n` periods from rest: the balance's residual
/// `W_ex - (ΔE + D_r + D_e + W_p)`, the same without the plate's pitch kinetic energy, and the
/// soil work's `ΔW_soil - (ΔV_e + D_e + W_p)`; and the events located.
fn energy_residuals(p: &ModelParams, g: &RockingGeometry, rtol: f64, n: u64) -> ([f64; 3], u64) {
    use compactor_core::ode::{Dopri5, StepResult};
    let mut model = RockingModel::new(p, g);
    let (y0, phases) = model.equilibrium();
    model.set_phases(phases);
    let mut sys = EnergyRocking { model };
    let mut y = [0.0; 20];
    y[..16].copy_from_slice(&y0);
    let period = p.exciter.period_s();
    let tol = Tolerances {
        rtol,
        atol: rtol,
        h_max_s: period / 8.0,
        ..Tolerances::default()
    };
    let mut solver = Dopri5::<20>::new(tol).unwrap();
    solver.reset(&sys, 0.0, y).unwrap();
    let (mut worst, mut events) = ([0.0f64; 3], 0);
    let mut prev = *solver.y();
    let soil = |y: &[f64; 20]| {
        let ke = p.soil.stiffness_n_per_m;
        let ve: f64 = Edge::BOTH
            .iter()
            .map(|e| 0.25 * ke * y[e.base() + idx::ZE] * y[e.base() + idx::ZE])
            .sum();
        (y[idx::FRONT + idx::WSOIL] + y[idx::REAR + idx::WSOIL], ve)
    };
    for k in 1..=n {
        let t1 = k as f64 * period;
        loop {
            match solver.step(&mut sys, t1).unwrap() {
                StepResult::Done => break,
                StepResult::Event { .. } => events += 1,
                StepResult::Step { .. } => {}
            }
        }
        let cur = *solver.y();
        let w_ex = cur[W_EX] - prev[W_EX];
        assert!(w_ex > 0.0, "period {k}: {w_ex} J");
        let lost = cur[D_R] - prev[D_R] + cur[D_E] - prev[D_E] + cur[W_P] - prev[W_P];
        for (i, pitch) in [(0, true), (1, false)] {
            let d_e = sys.mechanical_energy(t1, &cur, pitch)
                - sys.mechanical_energy(t1 - period, &prev, pitch);
            worst[i] = worst[i].max((w_ex - d_e - lost).abs() / w_ex);
        }
        let ((ws1, ve1), (ws0, ve0)) = (soil(&cur), soil(&prev));
        let into_soil = ve1 - ve0 + cur[D_E] - prev[D_E] + cur[W_P] - prev[W_P];
        worst[2] = worst[2].max((ws1 - ws0 - into_soil).abs() / w_ex);
        prev = cur;
    }
    (worst, events)
}

/// The energy balances period by period, as the vertical model's (tests/suite/energy.rs):
/// below 1e-6 of the period's exciter work at rtol 1e-8, below 1e-8 at rtol 1e-11 (the residual
/// falls with the tolerance, where a wrong term would leave a floor), on frame 1 (plastic soil,
/// both edges lifting off), frame 3 with the sense reversed, and frame 1 on elastic soil (the
/// Kelvin–Voigt impact at each edge's touchdown), all with MODEL.md's geometry (pitch excited);
/// measured: at most 7e-7 and 6e-10. Leaving out the plate's pitch kinetic energy breaks it by
/// 7e-2 to 2.5e-1.
#[test]
fn energy_balances_per_period() {
    use compactor_core::model::rocking::RotationSense;
    let reversed = RockingGeometry {
        sense: RotationSense::Reversed,
        ..RockingGeometry::default()
    };
    let cases = [
        (
            "frame1",
            scenario("frame1", &[]),
            RockingGeometry::default(),
        ),
        ("frame3 reversed", scenario("frame3", &[]), reversed),
        (
            "frame1 elastic",
            scenario("frame1", &["k_p=inf"]),
            RockingGeometry::default(),
        ),
    ];
    for (name, p, g) in cases {
        for (rtol, limit) in [(1e-8, 1e-6), (1e-11, 1e-8)] {
            let ([worst, without_pitch, soil], events) = energy_residuals(&p, &g, rtol, 60);
            eprintln!(
                "{name}, rtol {rtol:e}: residual {worst:.1e}, soil work {soil:.1e}, without the \
                 pitch kinetic energy {without_pitch:.1e}; {events} events"
            );
            assert!(events > 100, "{name}: {events} events");
            assert!(worst < limit, "{name}, rtol {rtol:e}: residual {worst:e}");
            assert!(soil < limit, "{name}, rtol {rtol:e}: soil work {soil:e}");
            assert!(without_pitch > 1e-3, "{name}: {without_pitch:e}");
        }
    }
}

/// Raw states, phases and times at the ends of a run's steps.
#[derive(Default)]
struct Ends(Vec<(f64, compactor_core::model::rocking::State, [Phase; 2])>);

impl Observer<RockingModel, STATE_LEN> for Ends {
    fn on_step(&mut self, s: &StepView<'_, RockingModel, STATE_LEN>) {
        self.0.push((s.t_end_s, s.raw_at(s.t_end_s), s.phase));
    }
}

/// The chord slack the integrator skips a step's interior search by bounds what it must: at
/// step ends of frame 1 and of frame 3 reversed (every phase at each edge, pitch excited), each
/// active event function changes under a deviation `dev_j` of each state component (found by
/// central differences, one component at a time: the functions are affine in the state) by no
/// more than its slack for `dev`, and falls below its chord over a tenth of a period at a fixed
/// state by no more than its slack for a zero deviation.
#[test]
fn the_chord_slack_bounds_each_event_function() {
    use compactor_core::model::rocking::RotationSense;
    use compactor_core::ode::MAX_EVENTS;
    let reversed = RockingGeometry {
        sense: RotationSense::Reversed,
        ..RockingGeometry::default()
    };
    for (name, g) in [("frame1", RockingGeometry::default()), ("frame3", reversed)] {
        let p = scenario(name, &[]);
        let period = p.exciter.period_s();
        let mut ends = Ends::default();
        let mut run = RockingRun::rocking(&p, &g, Tolerances::default()).unwrap();
        run.run_periods(30, &mut ends).unwrap();
        let mut model = RockingModel::new(&p, &g);
        let dev = model.scale().map(|s| 1e-3 * s);
        let mut checked = [0usize; 4];
        for (t, y, phases) in ends.0.iter().skip(1) {
            model.set_phases(*phases);
            let active = model.active_events();
            let value = |y: &[f64; 16], t: f64, i: usize| {
                let mut g = [0.0; MAX_EVENTS];
                model.events(t, y, &mut g);
                g[i]
            };
            for i in (0..8).filter(|i| active & (1 << i) != 0) {
                checked[i % 4] += 1;
                let moved: f64 = (0..16)
                    .map(|j| {
                        let (mut up, mut down) = (*y, *y);
                        up[j] += dev[j];
                        down[j] -= dev[j];
                        0.5 * (value(&up, *t, i) - value(&down, *t, i)).abs()
                    })
                    .sum();
                let slack = model.event_chord_slack(i, &dev, 0.0).unwrap();
                assert!(
                    moved <= slack * (1.0 + 1e-9) + 1e-9,
                    "{name}, t {t} s, slot {i}: the function moves by {moved:e}, slack {slack:e}"
                );
                let h = 0.1 * period;
                let (g0, g1) = (value(y, *t, i), value(y, t + h, i));
                let below = (1..20)
                    .map(|k| {
                        let th = k as f64 / 20.0;
                        g0 + th * (g1 - g0) - value(y, t + th * h, i)
                    })
                    .fold(0.0, f64::max);
                let slack = model.event_chord_slack(i, &[0.0; 16], h).unwrap();
                assert!(
                    below <= slack * (1.0 + 1e-9) + 1e-9,
                    "{name}, t {t} s, slot {i}: {below:e} below the chord, slack {slack:e}"
                );
            }
        }
        assert!(checked.iter().all(|&n| n > 10), "{name}: {checked:?}");
    }
}

/// The generic shooting on the rocking model: with the exciter on the mass centre, frame 3's
/// period-1 orbit (periodic loss of contact) is the vertical model's on each edge, and every
/// vertical Floquet multiplier is one of the rocking orbit's (the others are the pitch's); with
/// the default geometry the orbit closes in the section's coordinates (relative to each edge's
/// surface: the plate settles and tilts) and running it one period returns to it.
#[test]
fn the_generic_shooting_closes_rocking_orbits_and_reduces_to_the_vertical_one() {
    use compactor_core::model::HybridModel;
    use compactor_core::shooting::{shoot, shoot_model, Section, ShootingOptions};
    let p = scenario("frame3", &[]);
    let tol = Tolerances::default();
    let opts = ShootingOptions::default();
    let scale = [1e-3, 0.1, 1e-3, 0.1, 1e-3, 1e5];
    let mut both_scale = [0.0; 12];
    both_scale[..6].copy_from_slice(&scale);
    both_scale[6..].copy_from_slice(&scale);

    let mut sim = Simulation::new(&p, tol).unwrap();
    sim.run_periods(30, &mut ()).unwrap();
    let t0 = sim.t_s() + 0.25 * sim.period_s();
    sim.run_until(t0, &mut ()).unwrap();
    let vertical = shoot(&p, tol, &Section::of(&sim), 1, &scale, &opts)
        .orbit
        .unwrap();

    let mut centred = RockingRun::rocking(&p, &RockingGeometry::default().centred(), tol).unwrap();
    centred.run_periods(30, &mut ()).unwrap();
    centred.run_until(t0, &mut ()).unwrap();
    let model = centred.model().clone();
    let start = Section::of(&centred);
    let orbit = shoot_model(&model, tol, &start, 1, &both_scale, &opts)
        .orbit
        .unwrap();
    assert_eq!(orbit.phase, [vertical.phase; 2]);
    for i in RockingModel::free_coords(orbit.phase) {
        let d = (orbit.state[i] - vertical.state[i % 6]) / both_scale[i];
        assert!(d.abs() < 1e-6, "coordinate {i}: {d:e} of its scale");
    }
    for v in &vertical.multipliers {
        let nearest = orbit
            .multipliers
            .iter()
            .map(|m| (m.re - v.re).hypot(m.im - v.im))
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 1e-4, "{v:?} not among {:?}", orbit.multipliers);
    }
    assert_eq!(orbit.multipliers.len(), 2 * vertical.multipliers.len());

    let g = RockingGeometry::default();
    let mut run = RockingRun::rocking(&p, &g, tol).unwrap();
    run.run_periods(60, &mut ()).unwrap();
    run.run_until(t0 + 30.0 * run.period_s(), &mut ()).unwrap();
    let model = run.model().clone();
    let start = Section::of(&run);
    let orbit = shoot_model(&model, tol, &start, 1, &both_scale, &opts)
        .orbit
        .unwrap();
    assert!(orbit.residual <= opts.accept_tol, "{orbit:?}");
    let y = model.expand(&orbit.state, orbit.phase);
    let mut again =
        RockingRun::rocking_with_state(&p, &g, tol, orbit.t0_s, y, orbit.phase).unwrap();
    again
        .run_until(orbit.t0_s + again.period_s(), &mut ())
        .unwrap();
    let (back, phase) = again.raw_state();
    assert_eq!(phase, orbit.phase);
    let back = model.reduce(&back);
    for (i, s) in both_scale.iter().enumerate() {
        let d = (back[i] - orbit.state[i]) / s;
        let free = RockingModel::free_coords(orbit.phase);
        assert!(
            !free.contains(&i) || d.abs() < 1e-7,
            "coordinate {i}: {d:e}"
        );
    }
    eprintln!(
        "frame 3, default geometry: period-1 orbit in phases {:?}, leading multiplier {:.3}",
        orbit.phase,
        orbit.leading().modulus()
    );
}

/// What the integrator's shortcuts take from the model is what the full evaluations give: one
/// event function alone (the location of a zero computes only that one) is the value `events`
/// writes for it, to the bit, at step ends of every phase pair, the rear mirroring the front
/// when nothing excites pitch; and the stages' forcing is `F_ex` and its quadrature
/// `m_e e θ² cos(θt + φ0)` (the horizontal force over `s`), the interior stages' by angle
/// addition to a few ulp of the amplitude.
#[test]
fn one_event_function_and_the_stage_forcing_are_the_full_evaluations() {
    use compactor_core::model::rocking::RotationSense;
    use compactor_core::ode::MAX_EVENTS;
    use tableau::{C2, C3, C4, C5};
    let reversed = RockingGeometry {
        sense: RotationSense::Reversed,
        ..RockingGeometry::default()
    };
    for (name, g) in [
        ("frame1", RockingGeometry::default()),
        ("frame3", reversed),
        ("frame1", RockingGeometry::default().centred()),
    ] {
        let p = scenario(name, &[]);
        let (amp, w) = (p.exciter_amplitude_n(), p.exciter.omega_rad_s());
        let mut ends = Ends::default();
        let mut run = RockingRun::rocking(&p, &g, Tolerances::default()).unwrap();
        run.run_periods(20, &mut ends).unwrap();
        let mut model = RockingModel::new(&p, &g);
        let mut pairs = std::collections::HashSet::new();
        for (t, y, phases) in &ends.0 {
            model.set_phases(*phases);
            pairs.insert(format!("{phases:?}"));
            let mut all = [0.0; MAX_EVENTS];
            model.events(*t, y, &mut all);
            for (i, gi) in all.iter().enumerate() {
                assert_eq!(
                    model.event(i, *t, y).to_bits(),
                    gi.to_bits(),
                    "{name} {g:?}, t {t} s, {phases:?}, slot {i}"
                );
            }
            let angle = w * t + p.exciter.phase_rad;
            let [f_ex, quad] = model.forcing(*t);
            assert_eq!(f_ex, model.exciter_force_n(*t), "{name}, t {t} s");
            let expected = if g.exciter_above_m == 0.0 {
                0.0
            } else {
                amp * angle.cos()
            };
            let ulps = amp * f64::EPSILON * (8.0 + 2.0 * angle.abs());
            assert!((quad - expected).abs() <= ulps, "{name}, t {t} s: {quad} N");
            let h = p.exciter.period_s() / 50.0;
            let offsets = [C2 * h, C3 * h, C4 * h, C5 * h];
            let mut stages = [[0.0; 2]; 4];
            model.forcings_after(*t, &offsets, &mut stages);
            for (dt, [f, q]) in offsets.iter().zip(stages) {
                let [f_direct, q_direct] = model.forcing(t + dt);
                assert!((f - f_direct).abs() <= ulps, "{name}, t {t} s, dt {dt:e} s");
                assert!((q - q_direct).abs() <= ulps, "{name}, t {t} s, dt {dt:e} s");
            }
        }
        assert!(pairs.len() >= 3, "{name}: only the phase pairs {pairs:?}");
    }
}
