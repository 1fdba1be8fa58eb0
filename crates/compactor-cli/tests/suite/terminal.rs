//! Progress bars on a terminal. Regression for issue 14: `main` held the stderr lock for the
//! whole run, so a progress bar drawing from a worker thread (or its own ticker) waited on it
//! forever: `compactor map` on a terminal hung after its first line. The commands run here
//! under `script` (util-linux), which gives them a pseudo-terminal, and must finish.

use std::io::Write as _;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn under_a_terminal(args: &str) -> Option<(i32, String)> {
    let script = ["/usr/bin/script", "/bin/script"]
        .into_iter()
        .find(|p| std::path::Path::new(p).is_file())?;
    let scratch = crate::common::tmp_dir_in("tty-log", "");
    let log = scratch.join("typescript.log");
    let cmd = format!("{} {args}", crate::common::bin());
    let mut child = Command::new(script)
        .args(["-q", "-e", "-c", &cmd])
        .arg(&log)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .ok()?;
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("`compactor {args}` on a terminal did not finish within 120 s (a hung bar?)");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let text = std::fs::read_to_string(&log).unwrap_or_default();
    Some((status.code().unwrap_or(-1), text))
}

#[test]
fn map_and_synth_finish_with_their_bars_on_a_terminal() {
    let scratch = crate::common::tmp_dir_in("tty", "");
    let dir = scratch.join("d");
    let d = dir.display();
    let map = format!(
        "map --freq 44..53:1 --load 0..1000:250 --max-periods 300 --threads 2 --out {d}/map"
    );
    let Some((code, text)) = under_a_terminal(&map) else {
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED map_and_synth_finish_with_their_bars_on_a_terminal: no `script` \
             (util-linux) to give the command a terminal"
        );
        return;
    };
    assert!(matches!(code, 0 | 3), "{code}: {text}");
    assert!(text.contains("wrote 15 files"), "{text}");
    assert!(dir.join("map/map.csv").is_file());
    let synth = format!("synth --seconds 3 --out {d}/rec.csv");
    let (code, text) = under_a_terminal(&synth).unwrap();
    assert_eq!(code, 0, "{text}");
    assert!(
        text.contains("periods simulated"),
        "the bar was drawn: {text}"
    );
}

/// A bifurcation diagram shows the progress of its sweeps on a terminal.
#[test]
fn bifurcation_shows_its_sweeps_progress_on_a_terminal() {
    let scratch = crate::common::tmp_dir_in("tty-bif", "");
    let dir = scratch.join("d");
    let args = format!(
        "bifurcation --scenario frame3 --freq 30..40:0.25 --transient 400 --samples 8 \
         --no-continuation --out {}",
        dir.display()
    );
    let Some((code, text)) = under_a_terminal(&args) else {
        return;
    };
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("/82 frequencies"), "no bar drawn: {text}");
}
