//! Checking a whole corpus directory (`penumbra check SCENES_DIR CANDIDATES_DIR`)
//! with a per-family summary table.
//!
//! A corpus is what `penumbra gen` writes: `FAMILY-NNNN.scene.json` files. The
//! candidate for each is `FAMILY-NNNN.shadows.json` in the candidates
//! directory (a missing file counts as a failed scene). The family is the file
//! stem without its `-NNNN` suffix.

use super::{check_text, Report, Tolerances};
use crate::model::scene::Scene;
use std::collections::BTreeMap;

/// One row of the summary: a family.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FamilyRow {
    /// Scenes checked.
    pub scenes: usize,
    /// Pairs checked.
    pub pairs: usize,
    /// Pairs (or scenes, for unusable candidates) that failed.
    pub failures: usize,
    /// Worst relative area of the symmetric difference over all loops.
    pub worst_area_rel: f64,
    /// Worst Hausdorff distance (certified upper bound) over all loops.
    pub worst_distance: f64,
}

/// The summary of a corpus check.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CorpusSummary {
    /// Per family, sorted by name.
    pub families: BTreeMap<String, FamilyRow>,
    /// Files that could not be used, with the reason.
    pub unusable: Vec<(String, String)>,
}

impl CorpusSummary {
    /// True when every pair of every scene passed and nothing was unusable.
    pub fn passed(&self) -> bool {
        self.unusable.is_empty() && self.families.values().all(|r| r.failures == 0)
    }

    /// The table as markdown.
    pub fn table(&self) -> String {
        let mut s = String::from(
            "| family | scenes | pairs | failures | worst relative area error | worst distance |\n|---|---:|---:|---:|---:|---:|\n",
        );
        for (name, r) in &self.families {
            s.push_str(&format!(
                "| {name} | {} | {} | {} | {:.3e} | {:.3e} |\n",
                r.scenes, r.pairs, r.failures, r.worst_area_rel, r.worst_distance
            ));
        }
        s
    }
}

fn family_of(stem: &str) -> String {
    match stem.rsplit_once('-') {
        Some((f, n)) if !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()) => f.to_string(),
        _ => stem.to_string(),
    }
}

fn record(row: &mut FamilyRow, report: &Report) {
    row.pairs += report.pairs.len();
    row.failures += report.pairs.iter().filter(|p| !p.passed()).count();
    if report.internal_error.is_some() || !report.defects.is_empty() {
        row.failures += 1;
    }
    for p in &report.pairs {
        for l in [&p.penumbra, &p.umbra].into_iter().flatten() {
            if let Some(r) = &l.sym_diff_rel {
                row.worst_area_rel = row.worst_area_rel.max(r.value);
            }
            if let Some(h) = &l.hausdorff {
                row.worst_distance = row.worst_distance.max(h.distance.upper);
            }
        }
    }
}

/// Checks every scene of `scenes_dir` against its candidate in `candidates_dir`.
pub fn check_corpus(
    scenes_dir: &str,
    candidates_dir: &str,
    tol: &Tolerances,
) -> Result<CorpusSummary, String> {
    let mut entries: Vec<_> = std::fs::read_dir(scenes_dir)
        .map_err(|e| format!("{scenes_dir}: {e}"))?
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.to_string_lossy().ends_with(".scene.json"))
        .collect();
    entries.sort();
    let mut out = CorpusSummary::default();
    let total = entries.len();
    for (k, path) in entries.iter().enumerate() {
        if total >= 50
            && std::io::IsTerminal::is_terminal(&std::io::stderr())
            && k % (total / 20).max(1) == 0
        {
            eprint!("\rcheck: {k}/{total} scenes");
        }
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        let stem = name.trim_end_matches(".scene.json").to_string();
        let row = out.families.entry(family_of(&stem)).or_default();
        row.scenes += 1;
        let scene = match std::fs::read_to_string(path)
            .map_err(|e| e.to_string())
            .and_then(|t| {
                Scene::from_json(&t).map_err(|p| {
                    p.iter()
                        .map(|x| x.to_string())
                        .collect::<Vec<_>>()
                        .join("; ")
                })
            }) {
            Ok(s) => s,
            Err(e) => {
                row.failures += 1;
                out.unusable.push((name, e));
                continue;
            }
        };
        let cand_path = std::path::Path::new(candidates_dir).join(format!("{stem}.shadows.json"));
        let report = match std::fs::read_to_string(&cand_path)
            .map_err(|e| e.to_string())
            .and_then(|t| check_text(&scene, &t, tol).map_err(|e| e.to_string()))
        {
            Ok(r) => r,
            Err(e) => {
                row.failures += 1;
                out.unusable
                    .push((cand_path.to_string_lossy().to_string(), e));
                continue;
            }
        };
        record(row, &report);
    }
    if total >= 50 && std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        eprintln!("\rcheck: {total}/{total} scenes");
    }
    Ok(out)
}
