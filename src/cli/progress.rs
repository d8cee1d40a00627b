//! Progress of the long commands (`learn`, `simulate`, `bench`, `compare`, `fuzz`,
//! `repair`) on stderr, through indicatif. A bar is drawn only when stderr is a
//! terminal; otherwise nothing is drawn at all (no `\r` redraws in a log file), since
//! what a command finishes is already one line of its own output. Everything printed
//! while a bar may be on screen goes through [`Progress::suspend`] or
//! [`Progress::note`], so a table row or a warning never lands inside the bar.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

/// A progress bar or spinner on stderr, hidden unless stderr is a terminal.
pub struct Progress {
    bar: ProgressBar,
}

impl Progress {
    /// A bar over `total` items: `[=====>    ] 3/10 0:00:01 <item>`.
    pub fn bar(total: u64) -> Progress {
        Progress::with_template(
            Some(total),
            "[{bar:30}] {pos}/{len} {elapsed_precise} {msg}",
        )
    }

    /// A spinner for work of unknown length: `⠁ 0:00:01 <message>`.
    pub fn spinner() -> Progress {
        Progress::with_template(None, "{spinner} {elapsed_precise} {msg}")
    }

    fn with_template(total: Option<u64>, template: &str) -> Progress {
        let target = if std::io::stderr().is_terminal() {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        };
        let bar = ProgressBar::with_draw_target(total, target);
        if let Ok(s) = ProgressStyle::with_template(template) {
            bar.set_style(s.progress_chars("=> "));
        }
        if total.is_none() {
            bar.enable_steady_tick(std::time::Duration::from_millis(200));
        }
        Progress { bar }
    }

    /// Whether the bar is drawn (stderr is a terminal).
    pub fn drawn(&self) -> bool {
        !self.bar.is_hidden()
    }

    /// Names the item or stage being worked on.
    pub fn message(&self, text: impl Into<String>) {
        self.bar.set_message(text.into());
    }

    /// One more item finished.
    pub fn inc(&self) {
        self.bar.inc(1);
    }

    /// Sets the total and how many items are finished.
    pub fn set(&self, done: u64, total: u64) {
        self.bar.set_length(total);
        self.bar.set_position(done);
    }

    /// Sets the total (a spinner keeps its shape).
    pub fn length(&self, total: u64) {
        self.bar.set_length(total);
    }

    /// Sets how many items are finished.
    pub fn position(&self, done: u64) {
        self.bar.set_position(done);
    }

    /// Runs `f` (which prints) with the bar taken off the screen.
    pub fn suspend<R>(&self, f: impl FnOnce() -> R) -> R {
        self.bar.suspend(f)
    }

    /// A line on stderr (a warning, an error of one item) above the bar.
    pub fn note(&self, line: &str) {
        self.bar.suspend(|| eprintln!("{line}"));
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        // An error that ends the command must not leave a bar behind its message.
        self.bar.finish_and_clear();
    }
}
