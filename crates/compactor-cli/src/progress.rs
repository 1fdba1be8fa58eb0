//! Progress bars on stderr with a rate and an ETA (and a spinner for stages of unknown
//! length), hidden when stderr is not a terminal or with `--quiet` (so logs and CI output stay
//! clean).

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressFinish, ProgressStyle};

/// A bar for `len` items (e.g. map cells); hidden when `quiet` or stderr is not a terminal.
pub(crate) fn bar(len: u64, what: &str, quiet: bool) -> ProgressBar {
    let target = if quiet || !std::io::stderr().is_terminal() {
        ProgressDrawTarget::hidden()
    } else {
        ProgressDrawTarget::stderr()
    };
    let bar = ProgressBar::with_draw_target(Some(len), target);
    let template = format!(
        "{{elapsed_precise}} [{{wide_bar}}] {{pos}}/{{len}} {what} ({{per_sec}}, ETA {{eta}})"
    );
    if let Ok(style) = ProgressStyle::with_template(&template) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

fn target(quiet: bool) -> ProgressDrawTarget {
    if quiet || !std::io::stderr().is_terminal() {
        ProgressDrawTarget::hidden()
    } else {
        ProgressDrawTarget::stderr()
    }
}

/// A bar for `len` items with a message after it (e.g. the simulations of a fit so far, set
/// with [`ProgressBar::set_message`]); hidden as [`bar`] is.
pub(crate) fn bar_with_message(len: u64, what: &str, quiet: bool) -> ProgressBar {
    // Cleared also when dropped on an error path, so the error is not printed after a bar.
    let bar = ProgressBar::with_draw_target(Some(len), target(quiet))
        .with_finish(ProgressFinish::AndClear);
    let template =
        format!("{{elapsed_precise}} [{{wide_bar}}] {{pos}}/{{len}} {what}, {{msg}} (ETA {{eta}})");
    if let Ok(style) = ProgressStyle::with_template(&template) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

/// A spinner with the elapsed time and a message naming the stage (`reading rec.csv (280
/// MB)`), for work whose length is not known beforehand; hidden as [`bar`] is. It ticks by
/// itself until finished.
pub(crate) fn spinner(message: &str, quiet: bool) -> ProgressBar {
    let bar =
        ProgressBar::with_draw_target(None, target(quiet)).with_finish(ProgressFinish::AndClear);
    if let Ok(style) = ProgressStyle::with_template("{elapsed_precise} {spinner} {msg}") {
        bar.set_style(style);
    }
    bar.set_message(message.to_string());
    if !bar.is_hidden() {
        bar.enable_steady_tick(std::time::Duration::from_millis(120));
    }
    bar
}

#[cfg(test)]
mod tests {
    #[test]
    fn quiet_bar_is_hidden() {
        let bar = super::bar(10, "cells", true);
        assert!(bar.is_hidden());
        bar.inc(10);
        bar.finish();
        let bar = super::bar_with_message(4, "starts", true);
        assert!(bar.is_hidden());
        bar.set_message("12 simulations");
        bar.finish();
        let s = super::spinner("reading", true);
        assert!(s.is_hidden());
        s.finish_and_clear();
    }
}
