//! `accuracy`: the interreflection accuracy report (being written).

use std::process::ExitCode;

/// `penumbra accuracy`.
pub fn run_accuracy(report: Option<&str>, quick: bool) -> ExitCode {
    let _ = (report, quick);
    eprintln!("error: accuracy is not built yet");
    ExitCode::from(3)
}
