//! The README's and the reference pages' commands run, and print what the pages say.
//!
//! Every `sh` block of README.md and of `docs/*.md` is a list of commands run here, in order, in
//! one fresh directory per page, so that a page's relative paths are a user's and its later
//! commands read what its earlier ones wrote. A block that cannot run (a cluster job, a long
//! map, the sample recordings) says why on the line before it, `<!-- not run: REASON -->`. Each
//! command must exit with status 0, or with the status that a comment line `# exit status N`
//! before it names. The `text` block after a block (before the next `sh` block) is the output of
//! its last command: each of its lines must be one the command printed, but for the lines that
//! report a time or a cost measured on the machine. A figure left stale by a change (as the
//! hysteresis example's multipliers were, 1.029 where the tool printed 1.035) fails here.
//!
//! The same pages' relative links must name files of the repository (and their anchors a
//! heading there), and the README stays a front door of at most 300 lines.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use crate::common::{bin, run_in, text, tmp_dir_in};

/// The line before a block that is not run, and after it the reason.
const NOT_RUN: &str = "<!-- not run:";

/// How the README writes the binary where it is not installed: a prefix standing for `compactor`.
const CARGO_RUN: &str = "cargo run --release -p compactor-cli -- ";

/// Link targets another engineer writes: the check skips them only while they do not exist.
const WRITTEN_ELSEWHERE: &[&str] = &["docs/python.md"];

/// The pages with commands that run, each with its test below.
const PAGES_WITH_COMMANDS: &[&str] = &[
    "README.md",
    "docs/bifurcation.md",
    "docs/commands.md",
    "docs/compare-fit.md",
    "docs/field.md",
    "docs/maps.md",
    "docs/optimize.md",
];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn read(page: &str) -> String {
    let path = root().join(page);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// README.md and every `docs/*.md`, as paths from the repository's root, sorted.
fn pages() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".md"))
        .map(|n| format!("docs/{n}"))
        .collect();
    v.push("README.md".into());
    v.sort();
    v
}

/// One command of a block: where it is, its text with continuation lines joined, the exit
/// status it must give.
#[derive(Debug, PartialEq)]
struct Cmd {
    line: usize,
    text: String,
    status: i32,
}

/// A `sh` block: its first line, whether it runs, its commands and the text block after it.
#[derive(Debug, Default)]
struct Block {
    line: usize,
    run: bool,
    commands: Vec<Cmd>,
    output: Option<Vec<String>>,
}

/// The `sh` blocks of `page` (named `name` in messages). Panics, naming the line, on what the
/// rules above do not allow: a shell block under another name, a marker without a reason, a line
/// in a block that runs which is not a `compactor` command, two text blocks after one block.
fn blocks(name: &str, page: &str) -> Vec<Block> {
    let lines: Vec<&str> = page.lines().collect();
    let mut out: Vec<Block> = Vec::new();
    let mut before = "";
    let mut i = 0;
    while i < lines.len() {
        let Some(info) = lines[i].strip_prefix("```") else {
            if !lines[i].trim().is_empty() {
                before = lines[i];
            }
            i += 1;
            continue;
        };
        let start = i + 1;
        let end = (start..lines.len())
            .find(|&j| lines[j].trim_end() == "```")
            .unwrap_or_else(|| panic!("{name}:{}: a code block that does not end", i + 1));
        let body = &lines[start..end];
        match info.trim() {
            "sh" => {
                let run = match before.trim().strip_prefix(NOT_RUN) {
                    Some(reason) => {
                        let reason = reason.trim_end_matches("-->").trim();
                        assert!(
                            !reason.is_empty(),
                            "{name}:{i}: `{NOT_RUN} -->` without a reason"
                        );
                        false
                    }
                    None => true,
                };
                let commands = if run {
                    commands(name, start + 1, body)
                } else {
                    Vec::new()
                };
                out.push(Block {
                    line: i + 1,
                    run,
                    commands,
                    output: None,
                });
            }
            "bash" | "shell" | "console" | "sh-session" => {
                panic!("{name}:{}: a shell block is written ```sh", i + 1)
            }
            "text" => {
                if let Some(last) = out.last_mut() {
                    assert!(
                        last.output.is_none(),
                        "{name}:{}: a second text block after the block at line {}",
                        i + 1,
                        last.line
                    );
                    last.output = Some(body.iter().map(|l| l.to_string()).collect());
                }
            }
            _ => {}
        }
        before = "";
        i = end + 1;
    }
    out
}

/// The commands of a block that runs, its first line being line `first` of the page.
fn commands(name: &str, first: usize, body: &[&str]) -> Vec<Cmd> {
    let mut out = Vec::new();
    let mut status = 0;
    let mut k = 0;
    while k < body.len() {
        let line = first + k;
        let mut cmd = body[k].trim().to_string();
        while cmd.ends_with('\\') && k + 1 < body.len() {
            cmd.pop();
            k += 1;
            cmd = format!("{} {}", cmd.trim_end(), body[k].trim());
        }
        k += 1;
        if cmd.is_empty() {
            continue;
        }
        if let Some(comment) = cmd.strip_prefix('#') {
            if let Some(rest) = comment.trim().strip_prefix("exit status ") {
                let n: String = rest.chars().take_while(char::is_ascii_digit).collect();
                status = n
                    .parse()
                    .unwrap_or_else(|_| panic!("{name}:{line}: `# exit status N` without N"));
            }
            continue;
        }
        // A comment after the command is the reader's, not the shell's.
        let cmd = match cmd.find(" #") {
            Some(at) => cmd[..at].trim_end().to_string(),
            None => cmd,
        };
        let cmd = cmd.replacen(CARGO_RUN, "compactor ", 1);
        assert!(
            cmd.starts_with("compactor "),
            "{name}:{line}: `{cmd}` is not a compactor command: give the block a line \
             `{NOT_RUN} REASON -->` before it, or move the line out of the block"
        );
        out.push(Cmd {
            line,
            text: cmd,
            status,
        });
        status = 0;
    }
    out
}

/// Runs `cmd` in `dir`: through `sh`, with the binary first on the PATH, when it holds a pipe,
/// a redirection, a variable or quotes; else as the binary and its arguments.
fn run(dir: &Path, cmd: &str) -> Output {
    if cmd.contains(['|', '>', '<', '$', ';', '&', '`', '\'', '"', '*', '?']) {
        let bin_dir = Path::new(bin()).parent().unwrap();
        let path = std::env::var("PATH").unwrap_or_default();
        Command::new("sh")
            .arg("-c")
            .arg(cmd)
            .current_dir(dir)
            .env("PATH", format!("{}:{path}", bin_dir.display()))
            .output()
            .expect("sh runs")
    } else {
        let args: Vec<&str> = cmd.split_whitespace().skip(1).collect();
        run_in(Some(dir), None, &args)
    }
}

/// A line that reports a time measured on the machine, or a cost sampled on it (`map
/// --dry-run`'s estimate), not a result.
fn timed(line: &str) -> bool {
    let l = line.trim_start();
    line.contains("wall time")
        || line.contains("cells/s")
        || ((line.contains(" s on ") || line.contains(" ms on ")) && line.contains(" thread"))
        || l.starts_with("estimate:")
        || l.starts_with("dearest sampled cell:")
        || l.starts_with("per shard: about")
        || (l.contains("sampled cells differ") && l.contains("in cost"))
}

/// Runs every command of `page` in a fresh directory and checks the text blocks.
fn check_page(page: &str) {
    let name = page;
    let blocks = blocks(name, &read(page));
    assert!(
        blocks.iter().any(|b| b.run),
        "{name} has no commands that run: take it out of PAGES_WITH_COMMANDS"
    );
    let dir = tmp_dir_in("readme", &page.replace(['/', '.'], "-"));
    for block in blocks.iter().filter(|b| b.run) {
        let mut out = String::new();
        for cmd in &block.commands {
            let o = run(&dir, &cmd.text);
            out = text(&o);
            assert_eq!(
                o.status.code(),
                Some(cmd.status),
                "{name}:{}: `{}`: {out}",
                cmd.line,
                cmd.text
            );
        }
        let Some(want) = &block.output else { continue };
        let last = block
            .commands
            .last()
            .expect("a block that runs has a command");
        let missing: Vec<&str> = want
            .iter()
            .filter(|l| !timed(l) && !out.lines().any(|o| o.trim_end() == l.trim_end()))
            .map(|l| l.as_str())
            .collect();
        assert!(
            missing.is_empty(),
            "{name}:{}: lines the tool does not print after `{}`:\n{}\n--- the tool printed:\n{out}",
            block.line,
            last.text,
            missing.join("\n")
        );
    }
}

#[test]
fn the_readmes_commands_print_what_it_shows() {
    check_page("README.md");
}

#[test]
fn the_commands_page_runs() {
    check_page("docs/commands.md");
}

#[test]
fn the_maps_page_runs() {
    check_page("docs/maps.md");
}

#[test]
fn the_bifurcation_page_runs() {
    check_page("docs/bifurcation.md");
}

#[test]
fn the_optimize_page_runs() {
    check_page("docs/optimize.md");
}

#[test]
fn the_field_page_runs() {
    check_page("docs/field.md");
}

#[test]
fn the_compare_fit_page_runs() {
    check_page("docs/compare-fit.md");
}

/// A page given commands that run is also given a test above; every page's blocks follow the
/// rules (a page without a test is parsed here, so a marker without a reason fails too).
#[test]
fn every_page_with_commands_runs_in_a_test() {
    let with: Vec<String> = pages()
        .into_iter()
        .filter(|p| blocks(p, &read(p)).iter().any(|b| b.run))
        .collect();
    assert_eq!(with, PAGES_WITH_COMMANDS, "pages with commands that run");
}

#[test]
fn the_rules_of_a_page_read_as_written() {
    let page = "intro\n\
        ```sh\n\
        compactor scenarios   # the bundled ones\n\
        # exit status 3\n\
        cargo run --release -p compactor-cli -- map --freq 30..60 \\\n    --quiet\n\
        ```\n\
        prose\n\
        ```text\n\
        a line\n\
        ```\n\
        <!-- not run: a cluster -->\n\
        ```sh\n\
        sbatch map.sbatch\n\
        ```\n";
    let b = blocks("p.md", page);
    assert_eq!(b.len(), 2);
    assert!(b[0].run && !b[1].run);
    assert_eq!(
        b[0].commands,
        vec![
            Cmd {
                line: 3,
                text: "compactor scenarios".into(),
                status: 0
            },
            Cmd {
                line: 5,
                text: "compactor map --freq 30..60 --quiet".into(),
                status: 3
            },
        ]
    );
    assert_eq!(b[0].output.as_deref(), Some(&["a line".to_string()][..]));
    assert!(b[1].commands.is_empty());
    // What a page may not do.
    for bad in [
        "<!-- not run: -->\n```sh\ncompactor scenarios\n```\n",
        "```sh\nsbatch map.sbatch\n```\n",
        "```bash\ncompactor scenarios\n```\n",
        "```sh\ncompactor scenarios\n```\n```text\na\n```\n```text\nb\n```\n",
    ] {
        let r = std::panic::catch_unwind(|| blocks("p.md", bad));
        assert!(r.is_err(), "accepted:\n{bad}");
    }
}

/// GitHub's anchor of a heading: lower case, letters, digits, `-` and `_` kept, spaces as `-`.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The lines of `page` outside its code blocks.
fn prose(page: &str) -> Vec<&str> {
    let mut inside = false;
    page.lines()
        .filter(|l| {
            if l.starts_with("```") {
                inside = !inside;
                return false;
            }
            !inside
        })
        .collect()
}

/// The anchors of the headings of `page`.
fn anchors(page: &str) -> Vec<String> {
    prose(page)
        .into_iter()
        .filter_map(|l| l.strip_prefix('#'))
        .map(|h| slug(h.trim_start_matches('#')))
        .collect()
}

/// The targets of the `](target)` links of `page`, outside its code blocks and code spans.
fn links(page: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in prose(page) {
        // The even pieces between backticks are the text outside code spans.
        let outside: String = line.split('`').step_by(2).collect::<Vec<_>>().join(" ");
        let mut rest = outside.as_str();
        while let Some(at) = rest.find("](") {
            rest = &rest[at + 2..];
            if let Some(end) = rest.find(')') {
                out.push(rest[..end].to_string());
                rest = &rest[end..];
            }
        }
    }
    out
}

#[test]
fn every_relative_link_names_a_file_of_the_repository() {
    let root = root();
    let mut broken = Vec::new();
    for page in pages() {
        let text = read(&page);
        let dir = Path::new(&page).parent().unwrap().to_path_buf();
        for target in links(&text) {
            if target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            let (file, anchor) = match target.split_once('#') {
                Some((f, a)) => (f, Some(a)),
                None => (target.as_str(), None),
            };
            let rel = if file.is_empty() {
                PathBuf::from(&page)
            } else {
                dir.join(file)
            };
            // `docs/../ARCHITECTURE.md` as the repository names it.
            let mut norm = PathBuf::new();
            for c in rel.components() {
                match c {
                    std::path::Component::ParentDir => {
                        norm.pop();
                    }
                    c => norm.push(c),
                }
            }
            let shown = norm.to_string_lossy().into_owned();
            let path = root.join(&norm);
            if !path.exists() {
                if !WRITTEN_ELSEWHERE.contains(&shown.as_str()) {
                    broken.push(format!("{page}: ({target}): no file {shown}"));
                }
                continue;
            }
            if let Some(a) = anchor {
                if shown.ends_with(".md") && !anchors(&read(&shown)).iter().any(|h| h == a) {
                    broken.push(format!("{page}: ({target}): no heading #{a} in {shown}"));
                }
            }
        }
    }
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

#[test]
fn the_link_check_sees_a_missing_file_and_a_missing_heading() {
    let page = "# A page\n[x](docs/model.md) [y](#a-page) `[no](span)` ![z](img/none.png)\n\
        ```sh\n[no](link)\n```\n";
    assert_eq!(links(page), ["docs/model.md", "#a-page", "img/none.png"]);
    assert_eq!(anchors(page), ["a-page"]);
    assert_eq!(
        slug(" Before submitting: `--dry-run`"),
        "before-submitting---dry-run"
    );
    assert!(!root().join("docs/img/none.png").exists());
}

#[test]
fn the_readme_is_a_front_door_of_at_most_300_lines() {
    let n = read("README.md").lines().count();
    assert!(
        n <= 300,
        "README.md has {n} lines; move reference material to docs/"
    );
}
