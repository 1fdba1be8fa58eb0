//! Shell conventions: completions for each shell, man pages per command.

use std::process::Command;

use crate::common::{compactor, names};

#[test]
fn completions_know_the_commands_and_flags_of_every_shell() {
    for shell in ["bash", "zsh", "fish", "powershell"] {
        let o = compactor(&["completions", shell]);
        assert_eq!(o.status.code(), Some(0), "{shell}: {o:?}");
        let script = String::from_utf8(o.stdout).unwrap();
        for word in ["merge", "dry-run", "shard", "partial", "field"] {
            assert!(script.contains(word), "{shell}: `{word}` missing");
        }
        assert!(o.stderr.is_empty(), "{shell}: stderr {:?}", o.stderr);
    }
    // The bash script is one bash accepts and registers.
    let o = compactor(&["completions", "bash"]);
    let scratch = crate::common::tmp_dir_in("compl", "");
    let script = scratch.join("compactor.bash");
    std::fs::write(&script, &o.stdout).unwrap();
    if let Ok(b) = Command::new("bash")
        .arg("-c")
        .arg(format!(
            "source {} && complete -p compactor",
            script.display()
        ))
        .output()
    {
        let said = String::from_utf8_lossy(&b.stdout);
        assert!(
            b.status.success(),
            "bash: {}",
            String::from_utf8_lossy(&b.stderr)
        );
        assert!(said.contains("compactor"), "{said}");
    }
    let o = compactor(&["completions", "tcsh"]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "an unknown shell is a usage error"
    );
}

#[test]
fn man_writes_a_page_per_command() {
    let scratch = crate::common::tmp_dir_in("man", "");
    let dir = scratch.join("d");
    let o = compactor(&["man", "--out", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    let names = names(&dir);
    // One page per command of the clap definition, and no stage left behind.
    use clap::CommandFactory;
    let cmd = compactor_cli::cli::Cli::command();
    for sub in cmd.get_subcommands() {
        let page = format!("compactor-{}.1", sub.get_name());
        assert!(names.contains(&page), "{page} missing: {names:?}");
    }
    assert!(names.contains(&"compactor-field-orbit.1".to_string()));
    assert!(names.iter().all(|n| n.ends_with(".1")), "{names:?}");
    let map = std::fs::read_to_string(dir.join("compactor-map.1")).unwrap();
    assert!(
        map.contains(".TH") && map.contains("\\-\\-freq"),
        "{map:.300}"
    );
}
