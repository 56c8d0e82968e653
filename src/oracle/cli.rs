//! `penumbra check SCENE CANDIDATE`: the oracle on the command line.

use super::corpus::{check_corpus, CorpusResult, Outcome, SceneResult, Shard};
use super::{check_text, Tolerances};
use crate::io::files::{check_output_paths, write_all};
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
    let outputs = CheckOutputs {
        report: report_path,
        ..CheckOutputs::default()
    };
    run_check(scene_path, candidate_path, &tol, &outputs)
}

/// Where `penumbra check` writes, besides the human summary on standard
/// error.
#[derive(Debug, Clone, Copy, Default)]
pub struct CheckOutputs<'a> {
    /// The JSON report (`-`: standard output).
    pub report: Option<&'a str>,
    /// The JUnit XML report (`-`: standard output).
    pub junit: Option<&'a str>,
    /// Only the last line of the summary (and errors).
    pub quiet: bool,
    /// Check only this part of a corpus.
    pub shard: Option<Shard>,
}

impl CheckOutputs<'_> {
    fn check_paths(&self) -> Result<(), String> {
        let paths: Vec<&str> = self
            .report
            .iter()
            .chain(self.junit.iter())
            .copied()
            .collect();
        if paths == ["-", "-"] {
            return Err("--report and --junit cannot both be standard output".into());
        }
        check_output_paths(&paths)
    }

    fn write(&self, report: &str, junit: impl FnOnce() -> String) -> Result<(), String> {
        let junit = self.junit.map(|p| (p, junit()));
        let mut files: Vec<(&str, &[u8])> = Vec::new();
        if let Some(p) = self.report {
            files.push((p, report.as_bytes()));
        }
        if let Some((p, text)) = &junit {
            files.push((p, text.as_bytes()));
        }
        write_all(&files)
    }
}

/// `penumbra check SCENE CANDIDATE` (two files) or `penumbra check
/// SCENES_DIR CANDIDATES_DIR` (a corpus, [`super::corpus`]), with every
/// output path checked before anything is computed or written.
pub fn run_check(
    scene_path: &str,
    candidate_path: &str,
    tol: &Tolerances,
    outputs: &CheckOutputs<'_>,
) -> ExitCode {
    if let Err(e) = tol.validate().and_then(|()| outputs.check_paths()) {
        eprintln!("error: {e}");
        return ExitCode::from(2);
    }
    if std::path::Path::new(scene_path).is_dir() {
        return run_corpus(scene_path, candidate_path, tol, outputs);
    }
    if outputs.shard.is_some() {
        eprintln!("error: --shard applies to a corpus (two directories), not to one scene");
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
    let report = match check_text(&scene, &cand_text, tol) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {candidate_path}: {e}");
            return ExitCode::from(2);
        }
    };
    let summary = report.summary();
    if outputs.quiet {
        eprintln!("{}", summary.lines().last().unwrap_or_default());
    } else {
        eprintln!("{summary}");
    }
    let stem = std::path::Path::new(scene_path)
        .file_name()
        .map(|n| n.to_string_lossy().trim_end_matches(".json").to_string())
        .unwrap_or_else(|| "scene".into());
    let code = if report.internal_error.is_some() {
        3
    } else if report.passed() {
        0
    } else {
        1
    };
    let text = format!("{}\n", to_pretty(&report.to_json()));
    let single = CorpusResult {
        tolerances: tol.clone(),
        scenes: vec![SceneResult {
            family: stem.clone(),
            stem,
            outcome: Outcome::Checked(Box::new(report)),
        }],
    };
    if let Err(e) = outputs.write(&text, || single.junit()) {
        eprintln!("error: {e}");
        return ExitCode::from(2);
    }
    ExitCode::from(code)
}

fn run_corpus(
    scenes: &str,
    candidates: &str,
    tol: &Tolerances,
    outputs: &CheckOutputs<'_>,
) -> ExitCode {
    let result = match check_corpus(scenes, candidates, tol, outputs.shard) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    if result.scenes.is_empty() {
        let part = outputs
            .shard
            .map_or(String::new(), |s| format!(" in shard {}/{}", s.k, s.n));
        eprintln!("error: {scenes}: no FAMILY-NNNN.scene.json file{part}: an empty corpus");
    }
    if !outputs.quiet {
        eprint!("{}", result.summary().table());
        eprint!("{}", result.failures());
    }
    let text = format!("{}\n", to_pretty(&result.to_json()));
    if let Err(e) = outputs.write(&text, || result.junit()) {
        eprintln!("error: {e}");
        return ExitCode::from(2);
    }
    eprintln!("{}", result.summary_line());
    ExitCode::from(result.exit_code())
}
