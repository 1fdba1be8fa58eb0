use super::*;
use crate::Scenario;

/// Frame 3 at 1000 kg: a period-1 orbit from rest, solved.
fn frame3() -> (Solved, Tolerances, ContinuationOptions) {
    let p = Scenario::bundled("frame3")
        .unwrap()
        .with([("m_a", 1000.0)])
        .unwrap()
        .params;
    let (tol, opts) = (Tolerances::default(), ContinuationOptions::default());
    let s = start_from_rest(&p, tol, &ClassifyOptions::default(), &opts).unwrap();
    (s, tol, opts)
}

/// An orbit not found says whether its parameters, its run or Newton's method failed, and is
/// written (in a branch's end) as the text it always had.
#[test]
fn an_orbit_not_found_says_whether_the_parameters_the_run_or_newton_failed() {
    let (s, tol, opts) = frame3();
    let e = solve_at(&s, -1.0, tol, &opts).unwrap_err();
    assert!(matches!(e, OrbitFailure::Params(_)), "{e:?}");
    let no_newton = ContinuationOptions {
        shooting: ShootingOptions {
            max_iterations: 0,
            ..opts.shooting
        },
        ..opts
    };
    let e = solve_at(&s, 35.5, tol, &no_newton).unwrap_err();
    assert!(matches!(e, OrbitFailure::Shoot(_)), "{e:?}");
    let end = BranchEnd::Lost {
        freq_hz: 35.0,
        reason: e.clone(),
    };
    let json = serde_json::to_value(&end).unwrap();
    assert_eq!(json["lost"]["reason"], e.to_string().as_str(), "{json}");

    let p = s.params;
    let bad = Tolerances { rtol: -1.0, ..tol };
    let e = start_from_rest(&p, bad, &ClassifyOptions::default(), &opts).unwrap_err();
    assert!(
        matches!(
            e,
            ContinuationError::Start {
                reason: OrbitFailure::Sim(_),
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().starts_with("at 35 Hz: "), "{e}");
}
