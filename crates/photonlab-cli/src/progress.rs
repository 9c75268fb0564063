//! Progress bars (indicatif) on standard error; hidden automatically when it is not a terminal.

use indicatif::{ProgressBar, ProgressStyle};

/// A bar of `len` steps with a message and a rate.
pub fn bar(len: u64, message: &'static str) -> ProgressBar {
    let bar = ProgressBar::new(len);
    if let Ok(style) =
        ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} ({per_sec}, eta {eta})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(message);
    bar
}

/// A spinner with a count and a rate, for streams of unknown length.
pub fn spinner(message: &'static str) -> ProgressBar {
    let bar = ProgressBar::new_spinner();
    if let Ok(style) = ProgressStyle::with_template("{spinner} {msg}: {pos} ({per_sec})") {
        bar.set_style(style);
    }
    bar.set_message(message);
    bar
}

/// A spinner for work of unknown length (hidden when `hide`, e.g. with `--json`), ticking on
/// its own thread so that a long library call still shows life.
pub fn spinner_unless(hide: bool, message: &'static str) -> ProgressBar {
    if hide {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new_spinner();
    if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
        bar.set_style(style);
    }
    bar.set_message(message);
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    bar
}
