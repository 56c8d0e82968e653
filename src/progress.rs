//! Progress of long computations (the radiosity form factors, the rows of a
//! picture), reported to the caller. The library never prints: a caller that
//! wants a progress bar passes a [`Progress`] and draws it (the `penumbra`
//! binary's bars are in src/cli/progress.rs); [`Silent`] reports to nobody.
//!
//! A computation runs in named stages (`"form factors"`, `"rasterize"`,
//! `"shade"`, `"map"`); within a stage it calls [`Progress::update`] with the
//! fraction done so far, possibly from several threads at once, and at its
//! end [`Progress::finish`] once, from the calling thread.
//!
//! ```
//! use penumbra::progress::Progress;
//! use std::sync::Mutex;
//! let seen = Mutex::new(Vec::new());
//! let report = |fraction: f64, stage: &str| seen.lock().unwrap().push((fraction, stage.to_string()));
//! report.update(0.5, "shade");
//! assert_eq!(seen.lock().unwrap()[0], (0.5, "shade".to_string()));
//! ```

/// A receiver of progress reports.
pub trait Progress: Sync {
    /// `fraction` (from 0 to 1) of the stage named `stage` is done.
    fn update(&self, fraction: f64, stage: &str);

    /// The stage named `stage` is over. The default does nothing.
    fn finish(&self, stage: &str) {
        let _ = stage;
    }
}

/// Any `Fn(fraction, stage)` closure receives the updates (and ignores the
/// end of a stage).
impl<F: Fn(f64, &str) + Sync> Progress for F {
    fn update(&self, fraction: f64, stage: &str) {
        self(fraction, stage)
    }
}

/// Reports to nobody.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Silent;

impl Progress for Silent {
    fn update(&self, _fraction: f64, _stage: &str) {}
}
