//! The README's examples print what the tool prints.
//!
//! Each case runs a command exactly as the README writes it (the test fails when the README no
//! longer has it), in a fresh directory so that its relative `--out` paths are the README's, and
//! checks every line of the text block that the README shows after it, but for the lines that
//! report wall time (which move from run to run). A README figure left stale by a change (as
//! the hysteresis example's multipliers were, 1.029 where the tool printed 1.035) fails here.

use std::path::Path;

use crate::common::{run_in, text};

/// The README at the workspace root.
fn readme() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../README.md");
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The lines of the first ```text block after `command` in the README.
fn block_after(readme: &str, command: &str) -> Vec<String> {
    let at = readme
        .find(command)
        .unwrap_or_else(|| panic!("the README no longer has `{command}`"));
    let rest = &readme[at..];
    let start = rest
        .find("```text\n")
        .expect("a text block after the command")
        + 8;
    let end = rest[start..].find("```").expect("the block ends");
    rest[start..start + end]
        .lines()
        .map(str::to_string)
        .collect()
}

/// A line that reports a time measured on the machine, not a result.
fn timed(line: &str) -> bool {
    line.contains("wall time")
        || line.contains("cells/s")
        || (line.contains(" s on ") && line.contains(" thread"))
}

/// Runs each of `commands` (as the README writes them, `compactor ...`; a `cargo run ... --`
/// prefix stands for the binary) in `dir`, and checks the README's block after the last one.
fn check(dir: &Path, commands: &[&str]) {
    let readme = readme();
    let mut out = String::new();
    for command in commands {
        assert!(
            readme.contains(command),
            "the README no longer has `{command}`"
        );
        let flat = command.replace("\\\n", " ");
        let args: Vec<&str> = match flat.split_once(" -- ") {
            Some((_, after)) => after,
            None => flat
                .strip_prefix("compactor ")
                .expect("a compactor command"),
        }
        .split_whitespace()
        .collect();
        let o = run_in(Some(dir), None, &args);
        assert_eq!(o.status.code(), Some(0), "{command}: {}", text(&o));
        out = text(&o);
    }
    let want = block_after(&readme, commands.last().unwrap());
    assert!(!want.is_empty());
    let missing: Vec<&String> = want
        .iter()
        .filter(|l| !timed(l) && !out.lines().any(|o| o.trim_end() == l.trim_end()))
        .collect();
    assert!(
        missing.is_empty(),
        "README lines the tool does not print ({}):\n{}\n--- the tool printed:\n{out}",
        commands.last().unwrap(),
        missing
            .iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );
}

fn dir(tag: &str) -> std::path::PathBuf {
    crate::common::tmp_dir_in("readme", tag)
}

#[test]
fn the_main_job_prints_the_readmes_counts() {
    let d = dir("main");
    check(
        &d,
        &["cargo run --release -p compactor-cli -- map --scenario frame1 --freq 30..60:1 --load 0..2000:250 --out runs/frame1-map"],
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn the_simulate_example_prints_the_readmes_figures() {
    let d = dir("simulate");
    check(
        &d,
        &["compactor simulate --scenario frame1 --m-a 250 --periods 200 --out runs/f1"],
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn the_optimize_example_prints_the_readmes_optimum() {
    let d = dir("optimize");
    check(
        &d,
        &["compactor optimize --scenario frame1 --freq 30..60 --m-a 0..2000 --max-power-kw 8 --out runs/opt-f1"],
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn the_bifurcation_examples_print_the_readmes_points() {
    // Each in its own directory: both write to the same default --out.
    let d = dir("bifurcation");
    for (sub, command) in [
        ("pd", "compactor bifurcation --scenario frame1 --freq 40..70"),
        (
            "fold",
            "compactor bifurcation --scenario frame1 --freq 26..34:0.25 --set c_e=5e4 --set m_a=1000",
        ),
    ] {
        let at = d.join(sub);
        std::fs::create_dir_all(&at).unwrap();
        check(&at, &[command]);
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn the_demo_compare_prints_the_readmes_comparison() {
    let d = dir("compare");
    check(
        &d,
        &[
            "compactor synth --scenario frame1 --m-a 250 --seconds 6 --format csv --out runs/demo/rec.csv",
            "compactor compare runs/demo/rec.csv --layout runs/demo/rec.toml --window 5.0..5.3 \\\n    --scenario frame1 --set k_e=8.5e7 --out runs/demo/compare",
        ],
    );
    std::fs::remove_dir_all(&d).unwrap();
}
