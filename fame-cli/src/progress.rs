//! Progress bars on long work, drawn on stderr only when it is a terminal (and never with
//! `--json`), so pipes, logs and tests see clean output.

use std::io::IsTerminal;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};

/// Whether progress bars are drawn: stderr is a terminal and `--json` was not given.
fn visible(json: bool) -> bool {
    !json && std::io::stderr().is_terminal()
}

/// A bar counting `total` items, with `message` in front.
pub(crate) fn bar(total: usize, message: &str, json: bool) -> ProgressBar {
    if !visible(json) {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total as u64);
    if let Ok(style) = ProgressStyle::with_template(
        "{msg:>12} [{bar:30.cyan/blue}] {pos}/{len} {elapsed} (eta {eta})",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(message.to_owned());
    bar
}

/// A spinner for work of unknown length, with `message`.
pub(crate) fn spinner(message: &str, json: bool) -> ProgressBar {
    if !visible(json) {
        return ProgressBar::hidden();
    }
    let spinner = ProgressBar::new_spinner();
    if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} {elapsed}") {
        spinner.set_style(style);
    }
    spinner.set_message(message.to_owned());
    spinner.enable_steady_tick(Duration::from_millis(120));
    spinner
}
