//! The map's flags to its plan.

use super::axes::setup;
use super::*;
use crate::mapping::plan::MapSetup;
use compactor_core::map::CellBuilder;

fn map_args(args: &[&str]) -> MapArgs {
    use clap::Parser;
    let mut argv = vec!["compactor", "map"];
    argv.extend(args);
    let cli = crate::cli::Cli::try_parse_from(argv).unwrap();
    let crate::cli::Command::Map(args) = cli.command else {
        panic!("not a map");
    };
    args
}

/// A journal's identity rebuilds the setup of the command line that wrote it: the same
/// identity and the same parameters in every cell (what `merge --boundaries` relies on).
#[test]
fn the_identity_rebuilds_the_setup_of_its_command_line() {
    for argv in [
        &["--freq", "44..47:1.5", "--load", "0,350"][..],
        &[
            "--scenario",
            "frame3",
            "--freq",
            "30,40",
            "--load-force",
            "1000",
            "--soil-stiffness",
            "5e7,8e7",
            "--soil-stiffness-only",
            "--axis",
            "m_f=300,385",
            "--set",
            "e=0.03",
            "--rtol",
            "1e-7",
            "--max-periods",
            "500",
            "--transient",
            "20",
            "--p-max",
            "8",
            "--max-steps-per-period",
            "5000",
        ],
    ] {
        let a = setup(&map_args(argv), None).unwrap();
        let b = MapSetup::from_identity(&a.identity).unwrap();
        assert_eq!(a.identity, b.identity, "{argv:?}");
        assert_eq!(a.spec.tol, b.spec.tol);
        assert_eq!(a.spec.opts, b.spec.opts);
        for i in 0..a.spec.num_cells() {
            let c = a.spec.coords(i);
            assert_eq!(
                a.spec.builder.params(&c).unwrap(),
                b.spec.builder.params(&c).unwrap(),
                "{argv:?} cell {i}"
            );
        }
    }
}

/// A header this version cannot rebuild is refused with what differs, not guessed at.
#[test]
fn an_identity_that_does_not_rebuild_is_refused() {
    let a = setup(&map_args(&["--freq", "44,47", "--load", "0"]), None).unwrap();
    let mut id = a.identity.clone();
    id.scenario
        .values
        .insert("machine.frame_mass_kg".into(), serde_json::json!(1.0));
    let e = format!("{:#}", MapSetup::from_identity(&id).err().unwrap());
    assert!(e.contains("changed since"), "{e}");
    // A setting no flag gives is the journal's too (it was rebuilt from defaults once).
    let mut id = a.identity.clone();
    id.classify.rel_tol = 1e-3;
    let b = MapSetup::from_identity(&id).unwrap();
    assert_eq!(
        (b.spec.opts.rel_tol, b.identity.classify.rel_tol),
        (1e-3, 1e-3)
    );
    // Settings out of range are refused, named.
    let mut id = a.identity.clone();
    id.classify.p_max = 0;
    let e = format!("{:#}", MapSetup::from_identity(&id).err().unwrap());
    assert!(
        e.contains("the map's classification options: p_max = 0"),
        "{e}"
    );
    let mut id = a.identity;
    id.tolerances.rtol = 0.5;
    let e = format!("{:#}", MapSetup::from_identity(&id).err().unwrap());
    assert!(
        e.contains("the map's tolerances") && e.contains("rtol = 0.5"),
        "{e}"
    );
}

#[test]
fn auto_shard_fills_the_shard_and_says_where_from() {
    use clap::Parser;
    let cli = crate::cli::Cli::try_parse_from([
        "compactor",
        "map",
        "--freq",
        "30..60",
        "--shard",
        "auto",
        "--shards",
        "8",
    ])
    .unwrap();
    let crate::cli::Command::Map(args) = cli.command else {
        panic!("not a map");
    };
    let (mut out, mut err) = (Vec::new(), Vec::new());
    let env = |n: &str| (n == "JOB_COMPLETION_INDEX").then(|| "5".to_string());
    {
        let mut ctx = Context::new(&mut out, &mut err, Default::default());
        let shard = resolve_shard(&args, &mut ctx, &env).unwrap();
        assert_eq!(shard, Some((5, 8)));
    }
    let said = String::from_utf8(err).unwrap();
    assert!(
        said.contains("shard: 5/8 (JOB_COMPLETION_INDEX=5)"),
        "{said}"
    );
}
