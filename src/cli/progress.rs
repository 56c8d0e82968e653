//! The binary's progress bars, on standard error and only when standard
//! error is a terminal (so the logs of CI runs stay clean), drawn by
//! indicatif at most ten times a second.
//!
//! [`Steps`] counts the steps of a long run (`bench`, `accuracy`), each
//! shown in fractions; [`Stages`] receives the library's reports
//! ([`penumbra::progress::Progress`]: radiosity, pictures), one bar a stage.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use penumbra::progress::Progress;
use std::sync::Mutex;

/// Positions per step: the bars count in thousandths of a step.
const SCALE: f64 = 1000.0;

/// A bar of `steps` steps, drawn on standard error when it is a terminal.
fn bar(steps: f64) -> ProgressBar {
    let len = (steps.max(0.0) * SCALE).round() as u64;
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr_with_hz(10));
    let style = ProgressStyle::with_template("[{bar:30}] {percent:>3}% {elapsed:>6}  {wide_msg}")
        .expect("a valid template")
        .progress_chars("##.");
    bar.set_style(style);
    bar
}

/// Sets `bar` at `done` steps, labelled `what`.
fn show(bar: &ProgressBar, done: f64, what: &str) {
    bar.set_position((done.max(0.0) * SCALE).round() as u64);
    bar.set_message(what.to_string());
}

/// Progress over a number of steps; fractions of a step can be shown too.
pub struct Steps {
    bar: ProgressBar,
    done: f64,
}

impl Steps {
    /// A bar for `total` steps.
    pub fn new(total: f64) -> Steps {
        Steps {
            bar: bar(total),
            done: 0.0,
        }
    }

    /// Shows the bar at `frac` of the current step, with a short label.
    pub fn show(&mut self, frac: f64, what: &str) {
        show(&self.bar, self.done + frac, what);
    }

    /// Marks one step done.
    pub fn step(&mut self, what: &str) {
        self.done += 1.0;
        self.show(0.0, what);
    }

    /// Fills the bar and ends the line.
    pub fn finish(&mut self) {
        self.bar.set_position(self.bar.length().unwrap_or(0));
        self.bar.finish_with_message("done");
    }
}

/// The library's progress reports: one bar for each stage, from 0 to 1.
#[derive(Default)]
pub struct Stages {
    current: Mutex<Option<ProgressBar>>,
}

impl Progress for Stages {
    fn update(&self, fraction: f64, stage: &str) {
        // Updates come from worker threads: one that finds the bar busy skips
        // its update (the next one shows the progress).
        if let Ok(mut current) = self.current.try_lock() {
            show(current.get_or_insert_with(|| bar(1.0)), fraction, stage);
        }
    }

    fn finish(&self, _stage: &str) {
        if let Ok(mut current) = self.current.lock() {
            let done = current.take().unwrap_or_else(|| bar(1.0));
            show(&done, 1.0, "done");
            done.finish();
        }
    }
}
