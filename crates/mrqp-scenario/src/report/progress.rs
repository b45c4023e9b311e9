//! A progress bar over the control ticks of a long run, drawn on stderr.

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Progress of a run in ticks.
///
/// Drawn on stderr at most 10 times a second, and only when stderr is a terminal: in CI, in tests and
/// when stderr is redirected to a file the bar is hidden and costs an atomic add per [`Progress::inc`].
/// All methods take `&self`, so the bar can be shared by reference.
#[derive(Debug, Clone)]
pub struct Progress {
    bar: ProgressBar,
}

impl Progress {
    /// A bar for `total_ticks` ticks, `label` (e.g. the scenario name) shown before it.
    pub fn new(total_ticks: u64, label: &str) -> Self {
        let target = if std::io::stderr().is_terminal() {
            ProgressDrawTarget::stderr_with_hz(10)
        } else {
            ProgressDrawTarget::hidden()
        };
        Self::with_target(total_ticks, label, target)
    }

    /// A bar that is never drawn (for tests and quiet runs).
    pub fn hidden(total_ticks: u64) -> Self {
        Self::with_target(total_ticks, "", ProgressDrawTarget::hidden())
    }

    fn with_target(total_ticks: u64, label: &str, target: ProgressDrawTarget) -> Self {
        let bar = ProgressBar::with_draw_target(Some(total_ticks), target);
        let style = ProgressStyle::with_template(
            "{prefix} [{elapsed_precise}] {wide_bar} {pos}/{len} ticks ({per_sec}, eta {eta}) {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar());
        bar.set_style(style);
        bar.set_prefix(label.to_string());
        Self { bar }
    }

    /// Advances by `n` ticks.
    pub fn inc(&self, n: u64) {
        self.bar.inc(n);
    }

    /// Sets the text shown after the bar (e.g. `"QP failures: 2"`).
    pub fn set_message(&self, message: impl Into<String>) {
        self.bar.set_message(message.into());
    }

    /// Ticks counted so far.
    pub fn position(&self) -> u64 {
        self.bar.position()
    }

    /// Whether the bar is drawn (stderr is a terminal).
    pub fn is_visible(&self) -> bool {
        !self.bar.is_hidden()
    }

    /// Stops the bar, leaving its last state on the terminal.
    pub fn finish(&self) {
        self.bar.finish();
    }
}
