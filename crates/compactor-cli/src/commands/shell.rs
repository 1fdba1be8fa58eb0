//! `compactor completions SHELL` and `compactor man --out DIR`: shell completions
//! (clap_complete) and one man page per command (clap_mangen), both generated from the clap
//! definition that parses the command line, so they list exactly the flags there are.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use clap::{Args, CommandFactory};
use clap_complete::Shell;

use crate::cli::Cli;
use crate::context::Context;
use crate::output::OutputSet;

/// Examples shown under `compactor completions --help`.
pub(crate) const COMPLETIONS_HELP: &str = "\
Examples:
  compactor completions bash > ~/.local/share/bash-completion/completions/compactor
  compactor completions zsh > ~/.zfunc/_compactor       (with fpath+=~/.zfunc before compinit)
  compactor completions fish > ~/.config/fish/completions/compactor.fish
  compactor completions powershell >> $PROFILE

Writes the completion script on stdout; open a new shell to use it.";

/// Examples shown under `compactor man --help`.
pub(crate) const MAN_HELP: &str = "\
Examples:
  compactor man --out ~/.local/share/man/man1        then: man compactor-map
  sudo compactor man --out /usr/local/share/man/man1

Writes compactor.1 and one page per command (compactor-map.1, compactor-field-forces.1, ...),
all or none.";

/// Arguments of `compactor completions`.
#[derive(Debug, Clone, Args)]
pub(crate) struct CompletionsArgs {
    /// The shell: bash, zsh, fish, powershell (or elvish).
    #[arg(value_name = "SHELL", value_enum)]
    pub(crate) shell: Shell,
}

/// Arguments of `compactor man`.
#[derive(Debug, Clone, Args)]
pub(crate) struct ManArgs {
    /// Directory for the pages (created if needed), e.g. ~/.local/share/man/man1.
    #[arg(long, value_name = "DIR")]
    pub(crate) out: PathBuf,
}

/// Runs `compactor completions`.
pub(crate) fn completions(args: &CompletionsArgs, ctx: &mut Context) -> anyhow::Result<()> {
    let mut cmd = Cli::command();
    // Into memory first: clap_complete panics on a write error (a full disk, a closed pipe),
    // and the results stream reports one as an error.
    let mut script = Vec::new();
    clap_complete::generate(args.shell, &mut cmd, "compactor", &mut script);
    ctx.out.write_all(&script)?;
    Ok(())
}

/// The man pages: (file name, roff bytes) for `compactor` and every command below it.
pub(crate) fn man_pages() -> anyhow::Result<Vec<(String, Vec<u8>)>> {
    let mut cmd = Cli::command();
    cmd.build();
    let mut pages = Vec::new();
    add_pages(&cmd, "compactor", &mut pages)?;
    Ok(pages)
}

fn add_pages(
    cmd: &clap::Command,
    name: &str,
    pages: &mut Vec<(String, Vec<u8>)>,
) -> anyhow::Result<()> {
    let page = cmd
        .clone()
        .name(name.to_string())
        .bin_name(name.replace('-', " "));
    let mut roff = Vec::new();
    clap_mangen::Man::new(page)
        .render(&mut roff)
        .with_context(|| format!("rendering the man page of `{name}`"))?;
    pages.push((format!("{name}.1"), roff));
    for sub in cmd.get_subcommands() {
        if sub.is_hide_set() || sub.get_name() == "help" {
            continue;
        }
        add_pages(sub, &format!("{name}-{}", sub.get_name()), pages)?;
    }
    Ok(())
}

/// How `man` finds pages written into `out`: through the MANPATH entry above a `man1`
/// directory, or else by the file's path.
fn where_man_finds(out: &Path) -> String {
    let abs = std::path::absolute(out).unwrap_or_else(|_| out.to_path_buf());
    match abs.parent() {
        Some(root) if abs.file_name().is_some_and(|n| n == "man1") => format!(
            "`man compactor-map` finds them when {} is on MANPATH (~/.local/share/man is by \
             default)",
            root.display()
        ),
        _ => format!(
            "`man` looks for pages in a man1 directory under a MANPATH entry, which {} is not: \
             read one with `man {}`, or write them with --out ~/.local/share/man/man1",
            out.display(),
            abs.join("compactor-map.1").display()
        ),
    }
}

/// Runs `compactor man`.
pub(crate) fn man(args: &ManArgs, ctx: &mut Context) -> anyhow::Result<()> {
    let pages = man_pages()?;
    let set = OutputSet::begin(&args.out)?;
    set.dir().write_files(&pages)?;
    let files = set.commit()?;
    ctx.note(format!(
        "wrote {} man pages in {} (compactor.1, compactor-map.1, ...); {}",
        files.len(),
        args.out.display(),
        where_man_finds(&args.out)
    ));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `--out manp` once said "finds them when  is on MANPATH" (the empty parent of a relative
    /// name), and any directory not called man1 named a MANPATH entry man would not search.
    #[test]
    fn the_note_says_how_man_finds_the_pages() {
        let man1 = where_man_finds(Path::new("/opt/share/man/man1"));
        assert!(man1.contains("when /opt/share/man is on MANPATH"), "{man1}");
        let cwd = std::env::current_dir().unwrap();
        let other = where_man_finds(Path::new("manp"));
        assert!(!other.contains("when  is"), "{other}");
        let page = cwd.join("manp").join("compactor-map.1");
        assert!(
            other.contains(&format!("read one with `man {}`", page.display())),
            "{other}"
        );
        let rel = where_man_finds(Path::new("share/man1"));
        assert!(
            rel.contains(&format!(
                "when {} is on MANPATH",
                cwd.join("share").display()
            )),
            "{rel}"
        );
    }

    #[test]
    fn a_page_per_command_including_field_subcommands() {
        let pages = man_pages().unwrap();
        let names: Vec<&str> = pages.iter().map(|(n, _)| n.as_str()).collect();
        for want in [
            "compactor.1",
            "compactor-map.1",
            "compactor-merge.1",
            "compactor-field-forces.1",
            "compactor-completions.1",
        ] {
            assert!(names.contains(&want), "{want} missing: {names:?}");
        }
        let map = &pages
            .iter()
            .find(|(n, _)| n == "compactor-map.1")
            .unwrap()
            .1;
        let text = String::from_utf8_lossy(map);
        assert!(
            text.starts_with(".ie") || text.contains(".TH"),
            "{text:.200}"
        );
        assert!(
            text.contains("dry\\-run") && text.contains("shard"),
            "flags missing"
        );
    }
}
