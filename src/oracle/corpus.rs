//! Checking a whole corpus directory (`penumbra check SCENES_DIR CANDIDATES_DIR`):
//! every scene against its candidate, with a per-family table, the failures
//! by scene and pair, a JSON report and a JUnit XML report.
//!
//! A corpus is what `penumbra gen` writes: `FAMILY-NNNN.scene.json` files. The
//! candidate for each is `FAMILY-NNNN.shadows.json` in the candidates
//! directory. The family is the file stem without its `-NNNN` suffix.
//!
//! What is unusable input (exit code 2, as for a single file): a scenes
//! directory that cannot be read or holds no scene (of this shard), a
//! candidates directory that does not exist, a scene that is invalid, a
//! candidate file that is missing or is not a shadows document. The other
//! scenes are still checked and listed. A candidate that is read but wrong
//! is a failure (exit code 1).

use super::{check_text, Report, Tolerances};
use crate::io::xml::escape as xml_escape;
use crate::model::scene::Scene;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// The format tag of the corpus report.
pub const CORPUS_FORMAT: &str = "penumbra-check-corpus/1";

/// Part `k` of `n` (1-based `k`) of a sorted list: the items whose 0-based
/// index `i` has `i % n == k - 1`. The `n` parts are disjoint and their union
/// is the whole list, whatever the list, with no coordination between the
/// jobs that run them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This part, `1..=n`.
    pub k: usize,
    /// The number of parts.
    pub n: usize,
}

impl Shard {
    /// Reads `K/N` with `1 <= K <= N`.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || format!("invalid shard {text:?}: expected K/N with 1 <= K <= N, like 2/4");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let k: usize = k.parse().map_err(|_| bad())?;
        let n: usize = n.parse().map_err(|_| bad())?;
        if k == 0 || n == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }

    /// Whether the item of 0-based index `i` belongs to this part.
    pub fn contains(&self, i: usize) -> bool {
        i % self.n == self.k - 1
    }
}

/// One row of the summary: a family.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FamilyRow {
    /// Scenes checked.
    pub scenes: usize,
    /// Pairs checked.
    pub pairs: usize,
    /// Pairs (or scenes, for unusable candidates and document defects) that
    /// failed.
    pub failures: usize,
    /// Worst relative area of the symmetric difference over all loops.
    pub worst_area_rel: f64,
    /// Worst Hausdorff distance (certified upper bound) over all loops.
    pub worst_distance: f64,
}

/// What became of one scene.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// The candidate was read and checked.
    Checked(Box<Report>),
    /// The scene or its candidate could not be used.
    Unusable {
        /// The file at fault.
        file: String,
        /// Why.
        why: String,
    },
}

/// One scene of the corpus.
#[derive(Debug, Clone)]
pub struct SceneResult {
    /// The file stem, like `nested-0003`.
    pub stem: String,
    /// The family (the stem without its `-NNNN`).
    pub family: String,
    /// What became of it.
    pub outcome: Outcome,
}

impl SceneResult {
    /// The scene passed.
    pub fn passed(&self) -> bool {
        matches!(&self.outcome, Outcome::Checked(r) if r.passed())
    }
}

/// The result of a corpus check.
#[derive(Debug, Clone)]
pub struct CorpusResult {
    /// The tolerances used.
    pub tolerances: Tolerances,
    /// The scenes of this shard, in file-name order.
    pub scenes: Vec<SceneResult>,
}

/// The per-family summary of a corpus check.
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
            let _ = writeln!(
                s,
                "| {name} | {} | {} | {} | {:.3e} | {:.3e} |",
                r.scenes, r.pairs, r.failures, r.worst_area_rel, r.worst_distance
            );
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

impl CorpusResult {
    /// The per-family table and the unusable files.
    pub fn summary(&self) -> CorpusSummary {
        let mut out = CorpusSummary::default();
        for s in &self.scenes {
            let row = out.families.entry(s.family.clone()).or_default();
            row.scenes += 1;
            match &s.outcome {
                Outcome::Checked(r) => record(row, r),
                Outcome::Unusable { file, why } => {
                    row.failures += 1;
                    out.unusable.push((file.clone(), why.clone()));
                }
            }
        }
        out
    }

    /// Every scene passed and nothing was unusable (and there was a scene).
    pub fn passed(&self) -> bool {
        !self.scenes.is_empty() && self.scenes.iter().all(SceneResult::passed)
    }

    /// The exit code: 3 when a scene had an internal error, else 2 when some
    /// input was unusable (or there was no scene), else 1 when some pair or
    /// document failed, else 0.
    pub fn exit_code(&self) -> u8 {
        let internal = self
            .scenes
            .iter()
            .any(|s| matches!(&s.outcome, Outcome::Checked(r) if r.internal_error.is_some()));
        let unusable = self
            .scenes
            .iter()
            .any(|s| matches!(s.outcome, Outcome::Unusable { .. }));
        if internal {
            3
        } else if unusable || self.scenes.is_empty() {
            2
        } else if !self.passed() {
            1
        } else {
            0
        }
    }

    /// One line per failure: `FAIL STEM RECEIVER/OCCLUDER: defect` for each
    /// defect of a pair, `FAIL STEM: defect` for the document's,
    /// `UNUSABLE FILE: why` for unusable input.
    pub fn failures(&self) -> String {
        let mut s = String::new();
        for r in &self.scenes {
            match &r.outcome {
                Outcome::Unusable { file, why } => {
                    let _ = writeln!(s, "UNUSABLE {file}: {why}");
                }
                Outcome::Checked(rep) => {
                    if let Some(e) = &rep.internal_error {
                        let _ = writeln!(s, "ERROR {}: internal error: {e}", r.stem);
                    }
                    for d in &rep.defects {
                        let _ = writeln!(s, "FAIL {}: {d}", r.stem);
                    }
                    for p in &rep.pairs {
                        for d in &p.defects {
                            let _ =
                                writeln!(s, "FAIL {} {}/{}: {d}", r.stem, p.receiver, p.occluder);
                        }
                    }
                }
            }
        }
        s
    }

    /// The one-line summary: scenes, pairs, failures and the verdict.
    pub fn summary_line(&self) -> String {
        let mut pairs = 0;
        let mut failed = 0;
        let mut failed_scenes = 0;
        let mut unusable = 0;
        for s in &self.scenes {
            match &s.outcome {
                Outcome::Checked(r) => {
                    pairs += r.pairs.len();
                    failed += r.pairs.iter().filter(|p| !p.passed()).count();
                    failed_scenes += usize::from(!r.passed());
                }
                Outcome::Unusable { .. } => unusable += 1,
            }
        }
        let verdict = match self.exit_code() {
            0 => "PASS",
            1 => "FAIL",
            2 => "UNUSABLE INPUT",
            _ => "INTERNAL ERROR",
        };
        format!(
            "check: {} scenes, {pairs} pairs: {failed} pairs failed in {failed_scenes} scenes, \
             {unusable} scenes unusable: {verdict}",
            self.scenes.len()
        )
    }

    /// The JSON report (`penumbra-check-corpus/1`): the verdict, the counts
    /// and, per scene, its stem, family and either the scene's
    /// `penumbra-check/1` report or the unusable file and why.
    pub fn to_json(&self) -> Value {
        let scenes: Vec<Value> = self
            .scenes
            .iter()
            .map(|s| match &s.outcome {
                Outcome::Checked(r) => json!({
                    "scene": s.stem, "family": s.family, "passed": r.passed(),
                    "report": r.to_json(),
                }),
                Outcome::Unusable { file, why } => json!({
                    "scene": s.stem, "family": s.family, "passed": false,
                    "unusable": { "file": file, "reason": why },
                }),
            })
            .collect();
        json!({
            "format": CORPUS_FORMAT,
            "passed": self.passed(),
            "exit_code": self.exit_code(),
            "summary": self.summary_line(),
            "scenes": scenes,
        })
    }

    /// JUnit XML: one `testsuite` per scene (named by its stem), one
    /// `testcase` per exact pair (`classname` the stem, `name`
    /// `RECEIVER/OCCLUDER`) with a `failure` listing its defects or a
    /// `skipped` for a pair not judged; a testcase `(document)` for a scene
    /// with document-level defects, and one with an `error` for an unusable
    /// scene or candidate.
    pub fn junit(&self) -> String {
        let mut body = String::new();
        let (mut tests, mut failures, mut errors, mut skipped) = (0usize, 0usize, 0usize, 0usize);
        for s in &self.scenes {
            let stem = xml_escape(&s.stem);
            let mut cases = String::new();
            let (mut t, mut f, mut e, mut k) = (0usize, 0usize, 0usize, 0usize);
            match &s.outcome {
                Outcome::Unusable { file, why } => {
                    t += 1;
                    e += 1;
                    let _ = writeln!(
                        cases,
                        "    <testcase classname=\"{stem}\" name=\"(input)\">\n      <error message=\"{}\">{}</error>\n    </testcase>",
                        xml_escape(&format!("unusable input: {file}")),
                        xml_escape(why)
                    );
                }
                Outcome::Checked(r) => {
                    if r.internal_error.is_some() || !r.defects.is_empty() {
                        t += 1;
                        let text: Vec<String> = r
                            .internal_error
                            .iter()
                            .map(|e| format!("internal error: {e}"))
                            .chain(r.defects.iter().map(|d| d.to_string()))
                            .collect();
                        let tag = if r.internal_error.is_some() {
                            e += 1;
                            "error"
                        } else {
                            f += 1;
                            "failure"
                        };
                        let _ = writeln!(
                            cases,
                            "    <testcase classname=\"{stem}\" name=\"(document)\">\n      <{tag} message=\"{}\">{}</{tag}>\n    </testcase>",
                            xml_escape(&text[0]),
                            xml_escape(&text.join("\n"))
                        );
                    }
                    for p in &r.pairs {
                        t += 1;
                        let name = xml_escape(&format!("{}/{}", p.receiver, p.occluder));
                        if !p.judged {
                            k += 1;
                            let _ = writeln!(
                                cases,
                                "    <testcase classname=\"{stem}\" name=\"{name}\">\n      <skipped message=\"not judged: the exact pair is unsupported\"/>\n    </testcase>"
                            );
                        } else if p.passed() {
                            let _ = writeln!(
                                cases,
                                "    <testcase classname=\"{stem}\" name=\"{name}\"/>"
                            );
                        } else {
                            f += 1;
                            let lines: Vec<String> =
                                p.defects.iter().map(|d| d.to_string()).collect();
                            let _ = writeln!(
                                cases,
                                "    <testcase classname=\"{stem}\" name=\"{name}\">\n      <failure message=\"{}\" type=\"{}\">{}</failure>\n    </testcase>",
                                xml_escape(&lines[0]),
                                p.defects[0].kind(),
                                xml_escape(&lines.join("\n"))
                            );
                        }
                    }
                }
            }
            let _ = write!(
                body,
                "  <testsuite name=\"{stem}\" tests=\"{t}\" failures=\"{f}\" errors=\"{e}\" skipped=\"{k}\">\n{cases}  </testsuite>\n"
            );
            tests += t;
            failures += f;
            errors += e;
            skipped += k;
        }
        format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"penumbra check\" tests=\"{tests}\" failures=\"{failures}\" errors=\"{errors}\" skipped=\"{skipped}\">\n{body}</testsuites>\n"
        )
    }
}

/// The scene files of a corpus directory (`*.scene.json`), sorted by name.
pub fn scene_files(scenes_dir: &str) -> Result<Vec<std::path::PathBuf>, String> {
    let mut entries: Vec<_> = std::fs::read_dir(scenes_dir)
        .map_err(|e| format!("{scenes_dir}: {e}"))?
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.to_string_lossy().ends_with(".scene.json"))
        .collect();
    entries.sort();
    Ok(entries)
}

/// Checks every scene of `scenes_dir` (of the shard, when given) against its
/// candidate in `candidates_dir`. `Err` only when a directory cannot be
/// used at all (unreadable, or the candidates directory is not a
/// directory); an empty corpus is a result without scenes (exit code 2).
pub fn check_corpus(
    scenes_dir: &str,
    candidates_dir: &str,
    tol: &Tolerances,
    shard: Option<Shard>,
) -> Result<CorpusResult, String> {
    let entries = scene_files(scenes_dir)?;
    if !std::path::Path::new(candidates_dir).is_dir() {
        return Err(format!("{candidates_dir}: not a directory of candidates"));
    }
    let entries: Vec<_> = entries
        .into_iter()
        .enumerate()
        .filter(|(i, _)| shard.is_none_or(|s| s.contains(*i)))
        .map(|(_, p)| p)
        .collect();
    let mut out = CorpusResult {
        tolerances: tol.clone(),
        scenes: Vec::with_capacity(entries.len()),
    };
    let total = entries.len();
    let progress = total >= 50 && std::io::IsTerminal::is_terminal(&std::io::stderr());
    for (k, path) in entries.iter().enumerate() {
        if progress && k % (total / 20).max(1) == 0 {
            eprint!("\rcheck: {k}/{total} scenes");
        }
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        let stem = name.trim_end_matches(".scene.json").to_string();
        let family = family_of(&stem);
        let unusable = |file: String, why: String| SceneResult {
            stem: stem.clone(),
            family: family.clone(),
            outcome: Outcome::Unusable { file, why },
        };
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
                out.scenes
                    .push(unusable(path.to_string_lossy().to_string(), e));
                continue;
            }
        };
        let cand_path = std::path::Path::new(candidates_dir).join(format!("{stem}.shadows.json"));
        let cand_name = cand_path.to_string_lossy().to_string();
        let outcome = match std::fs::read_to_string(&cand_path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Err(
                "no candidate for this scene (every scene needs a shadows document)".to_string(),
            ),
            Err(e) => Err(e.to_string()),
            Ok(t) => check_text(&scene, &t, tol).map_err(|e| e.to_string()),
        };
        out.scenes.push(match outcome {
            Ok(r) => SceneResult {
                stem: stem.clone(),
                family: family.clone(),
                outcome: Outcome::Checked(Box::new(r)),
            },
            Err(e) => unusable(cand_name, e),
        });
    }
    if progress {
        eprintln!("\rcheck: {total}/{total} scenes");
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_are_disjoint_and_cover_everything() {
        for n in 1..6 {
            let shards: Vec<Shard> = (1..=n)
                .map(|k| Shard::parse(&format!("{k}/{n}")).unwrap())
                .collect();
            for i in 0..40 {
                assert_eq!(shards.iter().filter(|s| s.contains(i)).count(), 1);
            }
        }
        for bad in ["0/3", "4/3", "1/0", "1", "a/b", "1/3/4", "-1/3", ""] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }
}
