//! `penumbra check SCENE CANDIDATE`: the oracle on the command line.

use super::{check_text, Tolerances};
use crate::io::pretty::to_pretty;
use crate::io::scene::{document_kind, DocumentKind};
use crate::model::scene::Scene;
use std::process::ExitCode;

fn read(path: &str) -> Result<String, String> {
    if path == "-" {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut std::io::stdin(), &mut s)
            .map_err(|e| format!("standard input: {e}"))?;
        return Ok(s);
    }
    std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))
}

/// Runs the check: the human summary on standard error, the JSON report
/// (`penumbra-check/1`) to `report_path` (`-`: standard output).
///
/// Exit codes: 0 every pair within tolerance; 1 some pair (or the document)
/// is not; 2 unusable input (unreadable file, bad JSON, invalid scene, a
/// candidate that is not `penumbra-shadows/1`, a bad tolerance, an unwritable
/// report); 3 internal error. `samples` and `seed` replace those of `tol`.
pub fn run_check_cli(
    scene_path: &str,
    candidate_path: &str,
    tol: Tolerances,
    samples: usize,
    seed: u64,
    report_path: Option<&str>,
) -> ExitCode {
    let tol = Tolerances {
        samples,
        seed,
        ..tol
    };
    if let Err(e) = tol.validate() {
        eprintln!("error: {e}");
        return ExitCode::from(2);
    }
    if scene_path == "-" && candidate_path == "-" {
        eprintln!("error: the scene and the candidate cannot both be standard input");
        return ExitCode::from(2);
    }
    let (scene_text, cand_text) = match (read(scene_path), read(candidate_path)) {
        (Ok(s), Ok(c)) => (s, c),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let scene = match Scene::from_json(&scene_text) {
        Ok(s) => s,
        Err(problems) => {
            if document_kind(&scene_text) == Some(DocumentKind::Shadows)
                && document_kind(&cand_text) == Some(DocumentKind::Scene)
            {
                eprintln!(
                    "error: the arguments look swapped: {scene_path} is a shadows document \
                     and {candidate_path} a scene; the order is `penumbra check SCENE CANDIDATE`"
                );
                return ExitCode::from(2);
            }
            for p in problems {
                eprintln!("error: {scene_path}: {p}");
            }
            return ExitCode::from(2);
        }
    };
    let report = match check_text(&scene, &cand_text, &tol) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {candidate_path}: {e}");
            return ExitCode::from(2);
        }
    };
    eprintln!("{}", report.summary());
    if let Some(path) = report_path {
        let text = to_pretty(&report.to_json());
        let written = if path == "-" {
            println!("{text}");
            Ok(())
        } else {
            std::fs::write(path, format!("{text}\n")).map_err(|e| format!("{path}: {e}"))
        };
        if let Err(e) = written {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    }
    if report.internal_error.is_some() {
        ExitCode::from(3)
    } else if report.passed() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}
