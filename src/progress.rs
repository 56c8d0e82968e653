//! A one-line progress bar on standard error for long runs (`bench`,
//! `render`, `radiosity`, `accuracy`). It redraws at most ten times a
//! second, and only when standard error is a terminal (so logs of CI runs
//! stay clean).

use std::io::Write as _;
use std::time::{Duration, Instant};

/// Progress over `total` steps; fractions of a step can be shown too.
pub struct Progress {
    total: f64,
    done: f64,
    start: Instant,
    last: Instant,
    enabled: bool,
}

impl Progress {
    /// A bar for `total` steps, drawn on the first call to `show`.
    pub fn new(total: f64) -> Progress {
        let now = Instant::now();
        Progress {
            total,
            done: 0.0,
            start: now,
            last: now - Duration::from_secs(1),
            enabled: std::io::IsTerminal::is_terminal(&std::io::stderr()),
        }
    }

    /// Shows the bar at `frac` of the current step, with a short label.
    pub fn show(&mut self, frac: f64, what: &str) {
        if !self.enabled {
            return;
        }
        let now = Instant::now();
        if now.duration_since(self.last) < Duration::from_millis(100) {
            return;
        }
        self.last = now;
        let f = ((self.done + frac) / self.total).clamp(0.0, 1.0);
        let width = 30;
        let full = (f * width as f64).round() as usize;
        let bar: String = (0..width)
            .map(|i| if i < full { '#' } else { '.' })
            .collect();
        // Truncated by characters, never inside a multi-byte one.
        let what: String = what.chars().take(44).collect();
        eprint!(
            "\r[{bar}] {:3.0}% {:6.1}s  {what:<44}",
            f * 100.0,
            self.start.elapsed().as_secs_f64()
        );
        let _ = std::io::stderr().flush();
    }

    /// Marks one step done.
    pub fn step(&mut self, what: &str) {
        self.done += 1.0;
        self.last = Instant::now() - Duration::from_secs(1);
        self.show(0.0, what);
    }

    /// Fills the bar and ends the line.
    pub fn finish(&mut self) {
        self.done = self.total;
        self.last = Instant::now() - Duration::from_secs(1);
        self.show(0.0, "done");
        if self.enabled {
            eprintln!();
        }
    }
}
