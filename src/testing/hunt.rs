//! Hunting counterexamples in another implementation: generate scenes of
//! the named families, judge the implementation's answer on each with the
//! oracle, and on the first failure shrink the scene, deterministically,
//! while the implementation keeps failing with the same kind of defect.
//!
//! The search and the shrinker know nothing of how the implementation is
//! run: they call a *judge*, a function from a scene to a [`Verdict`]. The
//! `penumbra hunt` command's judge runs a shell command and checks its
//! output; [`hunt_fn`] judges a Rust closure that returns a shadow document.
//!
//! Shrinking ([`shrink`]) is greedy and deterministic: it tries the
//! simplifications of the current scene in a fixed order (fewer occluders
//! and receivers, a box turned into the hull of its corners, fewer hull
//! points and receiver vertices, a power-of-two rescaling, coordinates
//! rounded to integers and short dyadics before long ones, smaller
//! receivers, a shorter or axis-aligned light), keeps the first that is a
//! valid scene on which the judge still reports the same [`FailureKind`],
//! and goes on, round after round, until a round keeps nothing (the rounds
//! after the first take the numbers before the removals of points); then
//! each point is rounded once on its own. The removals and the halving
//! gallop: after a kept step (two in a row for hull points) they take
//! twice as many items at once, after a miss one again. A simplification is only tried when it makes the scene
//! smaller in some measure of [`SceneSize`] and larger in none, so the
//! minimal scene is at most as large as the first failing one in every
//! measure, and the shrinking ends. Verdicts are cached by the scene's
//! JSON, so a scene is never judged twice, and a scene without a pair is
//! never judged at all when the failure is a pair's defect
//! ([`FailureKind::needs_pair`]): it cannot show one. With several jobs the next
//! candidates of the same greedy sequence are judged at once, each
//! assuming the verdicts before it; the sequence followed is the one of a
//! single job, so the result depends neither on `jobs` nor on timing (only
//! a time or run budget that runs out cuts it short).

use super::families::{Family, Rng};
use crate::io::scene::{SceneDesc, ShadowsDoc};
use crate::kernel::Rational;
use crate::model::scene::Scene;
use crate::oracle::{check, Defect, Region, Report, Tolerances};
use crate::progress::Progress;
use crate::shadow::pipeline::Case;
use num_bigint::BigInt;
use num_traits::Zero;
use std::collections::{HashMap, HashSet};
use std::fmt;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::time::{Duration, Instant};

// ------------------------------------------------------------ verdicts

/// What kind of failure a run is: the category the shrinker keeps.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum FailureKind {
    /// The implementation did not finish normally (a non-zero exit status,
    /// a signal, a panic).
    Crash,
    /// It ran past its time limit and was stopped.
    Timeout,
    /// Its output is not a `penumbra-shadows/1` document.
    NotDocument,
    /// The oracle found a defect ([`Defect::kind`]) in the document.
    Defect {
        /// The defect's kind (`wrong-case`, `area`, `clockwise`, ...).
        kind: String,
        /// The loop concerned, for the defects of one loop.
        region: Option<Region>,
        /// For `wrong-case`: the exact case the candidate missed.
        expected: Option<Case>,
    },
}

impl FailureKind {
    /// The kind of an oracle defect.
    pub fn of_defect(d: &Defect) -> FailureKind {
        FailureKind::Defect {
            kind: d.kind().to_string(),
            region: d.region(),
            expected: match d {
                Defect::WrongCase { expected, .. } => Some(*expected),
                _ => None,
            },
        }
    }

    /// Whether only a scene with a pair (a receiver and an occluder) can
    /// fail this way: every defect the oracle finds belongs to a pair except
    /// `extra-pair`, the one defect of the document itself; so a scene
    /// without a receiver or without an occluder cannot show the others,
    /// whatever the candidate writes.
    pub fn needs_pair(&self) -> bool {
        matches!(self, FailureKind::Defect { kind, .. } if kind != "extra-pair")
    }

    /// A short name: `crash`, `timeout`, `not-a-document` or the defect's
    /// kind.
    pub fn name(&self) -> &str {
        match self {
            FailureKind::Crash => "crash",
            FailureKind::Timeout => "timeout",
            FailureKind::NotDocument => "not-a-document",
            FailureKind::Defect { kind, .. } => kind,
        }
    }
}

impl fmt::Display for FailureKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FailureKind::Defect {
                kind,
                region,
                expected,
            } => {
                if let Some(r) = region {
                    write!(f, "{}: ", r.as_str())?;
                }
                write!(f, "{kind}")?;
                if let Some(c) = expected {
                    write!(f, " (expected {})", c.as_str())?;
                }
                Ok(())
            }
            other => f.write_str(other.name()),
        }
    }
}

/// A failing run of the implementation on one scene.
#[derive(Clone, Debug)]
pub struct Failure {
    /// Every kind of failure the run shows, the first one first (for a
    /// document, one entry per distinct defect kind in report order).
    pub kinds: Vec<FailureKind>,
    /// One line saying what went wrong (the first defect, the exit status).
    pub detail: String,
    /// The oracle's report, when the output was a document.
    pub report: Option<Report>,
    /// What the implementation wrote (its document, when it wrote one).
    pub output: Option<String>,
    /// What it wrote on standard error, for a process.
    pub stderr: Option<String>,
}

impl Failure {
    /// A failure of one kind, without report.
    pub fn new(kind: FailureKind, detail: impl Into<String>) -> Failure {
        Failure {
            kinds: vec![kind],
            detail: detail.into(),
            report: None,
            output: None,
            stderr: None,
        }
    }

    /// The first kind: what the hunt reports and the shrinker keeps.
    pub fn kind(&self) -> &FailureKind {
        &self.kinds[0]
    }

    /// Whether the run fails with `kind` (among others).
    pub fn shows(&self, kind: &FailureKind) -> bool {
        self.kinds.contains(kind)
    }
}

/// The judge's answer on one scene.
#[derive(Clone, Debug)]
pub enum Verdict {
    /// The implementation's answer is within tolerance.
    Pass,
    /// It is not, or the implementation crashed, hung or wrote no document.
    Fail(Box<Failure>),
    /// Nothing to judge (the oracle has no answer for the scene).
    Skip(String),
}

/// The verdict of an oracle report: [`Verdict::Pass`] when it passed,
/// [`Verdict::Skip`] on an internal error of the oracle, otherwise a
/// failure whose kinds are the report's defects in order.
pub fn verdict_of(report: Report, output: Option<String>) -> Verdict {
    if let Some(e) = &report.internal_error {
        return Verdict::Skip(format!("the oracle has no answer: {e}"));
    }
    if report.passed() {
        return Verdict::Pass;
    }
    let mut kinds: Vec<FailureKind> = Vec::new();
    let mut detail = String::new();
    for p in &report.pairs {
        for d in &p.defects {
            if detail.is_empty() {
                detail = format!("{}/{}: {d}", p.receiver, p.occluder);
            }
            let k = FailureKind::of_defect(d);
            if !kinds.contains(&k) {
                kinds.push(k);
            }
        }
    }
    for d in &report.defects {
        if detail.is_empty() {
            detail = format!("document: {d}");
        }
        let k = FailureKind::of_defect(d);
        if !kinds.contains(&k) {
            kinds.push(k);
        }
    }
    Verdict::Fail(Box::new(Failure {
        kinds,
        detail,
        report: Some(report),
        output,
        stderr: None,
    }))
}

/// A judge: the verdict on a scene, given as read ([`SceneDesc`]) and
/// validated ([`Scene`]). Called from several threads at once when `jobs`
/// is more than 1.
pub type Judge<'a> = dyn Fn(&SceneDesc, &Scene<Rational>) -> Verdict + Sync + 'a;

// ------------------------------------------------------------ sizes

/// The measures in which a shrunk scene is never larger than the scene it
/// came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneSize {
    /// Receivers.
    pub receivers: usize,
    /// Occluders.
    pub occluders: usize,
    /// Points: occluder vertices (or hull points) and receiver vertices.
    pub vertices: usize,
    /// Face indices listed (0 for hull occluders).
    pub face_indices: usize,
    /// Bits of every coordinate's numerator and denominator, summed.
    pub number_bits: u64,
    /// The most bits of one coordinate (numerator and denominator).
    pub longest_number: u64,
    /// The squared length of the light, exactly.
    pub light_length_sq: Rational,
}

fn number_bits(q: &Rational) -> u64 {
    q.numer().bits() + q.denom().bits()
}

impl SceneSize {
    /// The size of a scene.
    pub fn of(desc: &SceneDesc) -> SceneSize {
        let points = all_points(desc);
        let bits = points.iter().flat_map(|p| p.iter()).map(number_bits);
        let d: Vec<Rational> = (0..3)
            .map(|a| &desc.light.q2[a] - &desc.light.q1[a])
            .collect();
        SceneSize {
            receivers: desc.receivers.len(),
            occluders: desc.occluders.len(),
            vertices: points.len() - 2,
            face_indices: desc
                .occluders
                .iter()
                .map(|o| o.faces.iter().map(Vec::len).sum::<usize>())
                .sum(),
            number_bits: bits.clone().sum(),
            longest_number: bits.max().unwrap_or(0),
            light_length_sq: d.iter().map(|v| v * v).sum(),
        }
    }

    /// At most `other` in every measure.
    pub fn at_most(&self, other: &SceneSize) -> bool {
        self.receivers <= other.receivers
            && self.occluders <= other.occluders
            && self.vertices <= other.vertices
            && self.face_indices <= other.face_indices
            && self.number_bits <= other.number_bits
            && self.longest_number <= other.longest_number
            && self.light_length_sq <= other.light_length_sq
    }

    /// The binary64 light length (for display).
    pub fn light_length(&self) -> f64 {
        use num_traits::ToPrimitive;
        self.light_length_sq
            .to_f64()
            .unwrap_or(f64::INFINITY)
            .sqrt()
    }
}

impl fmt::Display for SceneSize {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} receivers, {} occluders, {} vertices, {} face indices, \
             {} number bits (longest {}), light length {:.4e}",
            self.receivers,
            self.occluders,
            self.vertices,
            self.face_indices,
            self.number_bits,
            self.longest_number,
            self.light_length()
        )
    }
}

fn all_points(desc: &SceneDesc) -> Vec<&[Rational; 3]> {
    let mut v = vec![&desc.light.q1, &desc.light.q2];
    v.extend(desc.occluders.iter().flat_map(|o| o.vertices.iter()));
    v.extend(desc.receivers.iter().flat_map(|r| r.vertices.iter()));
    v
}

// ------------------------------------------------------------ configuration

/// The settings of a hunt.
#[derive(Clone, Debug)]
pub struct HuntConfig {
    /// The families drawn from, in turn (every family when empty).
    pub families: Vec<Family>,
    /// Most generated scenes judged.
    pub cases: usize,
    /// The seed of the generated scenes (case `k` of a family is the scene
    /// `penumbra gen FAMILY --seed S` writes `k`-th).
    pub seed: u64,
    /// Time budget of the search (regressions included); `None`: no limit.
    pub time: Option<Duration>,
    /// Scenes judged at once, each on its own thread.
    pub jobs: usize,
    /// Time budget of the shrinking; `None`: no limit.
    pub shrink_time: Option<Duration>,
    /// Most judge runs while shrinking.
    pub shrink_runs: usize,
}

impl Default for HuntConfig {
    fn default() -> Self {
        HuntConfig {
            families: Vec::new(),
            cases: 1000,
            seed: 1,
            time: None,
            jobs: 1,
            shrink_time: None,
            shrink_runs: 5000,
        }
    }
}

/// A scene to judge and where it came from.
#[derive(Clone, Debug)]
pub struct HuntCase {
    /// Its position in the search (regressions first, from 0).
    pub index: usize,
    /// Where it came from: `FAMILY #k` (`k` from 1) or a regression file.
    pub origin: String,
    /// The scene.
    pub desc: SceneDesc,
}

/// A failure found and shrunk.
#[derive(Clone, Debug)]
pub struct Found {
    /// The first failing scene.
    pub first: HuntCase,
    /// The failure on it.
    pub first_failure: Failure,
    /// The minimal scene.
    pub minimal: SceneDesc,
    /// The failure on the minimal scene (it shows the first failure's kind).
    pub minimal_failure: Failure,
    /// The kind kept while shrinking.
    pub kind: FailureKind,
    /// Scenes judged by the search.
    pub cases_run: usize,
    /// Wall time of the search up to the failure.
    pub search_time: Duration,
    /// What the shrinking did.
    pub shrink: ShrinkStats,
}

/// What a shrinking did.
#[derive(Clone, Debug, Default)]
pub struct ShrinkStats {
    /// Judge runs.
    pub runs: usize,
    /// Simplifications kept.
    pub steps: usize,
    /// Simplifications that gave an invalid scene (not run).
    pub invalid: usize,
    /// Simplifications not run because their verdict was known: a scene
    /// without a pair cannot show a pair's defect.
    pub foregone: usize,
    /// Runs made ahead (with `jobs` above 1) whose verdicts the shrinking
    /// did not need in the end.
    pub unused: usize,
    /// Wall time.
    pub time: Duration,
    /// A budget ran out before no simplification was left.
    pub cut_short: bool,
    /// Per pass, in order: its name, the runs it made and the
    /// simplifications it kept.
    pub passes: Vec<(&'static str, usize, usize)>,
}

/// The result of a hunt.
#[derive(Clone, Debug)]
pub enum HuntResult {
    /// A failure was found (and shrunk).
    Found(Box<Found>),
    /// None within the budget.
    NotFound {
        /// Scenes judged.
        cases_run: usize,
        /// Scenes the judge skipped.
        skipped: usize,
        /// Wall time.
        time: Duration,
    },
}

// ------------------------------------------------------------ parallel runs

/// Judges `scenes` with up to `jobs` threads; the verdicts in order. With
/// `stop_at_fail`, scenes after a failing one may be left unjudged (`None`).
fn judge_all(
    scenes: &[(SceneDesc, Scene<Rational>)],
    judge: &Judge<'_>,
    jobs: usize,
    stop_at_fail: bool,
) -> Vec<Option<Verdict>> {
    let n = scenes.len();
    let next = AtomicUsize::new(0);
    let first_fail = AtomicUsize::new(usize::MAX);
    let out: Mutex<Vec<Option<Verdict>>> = Mutex::new(vec![None; n]);
    let work = || loop {
        let i = next.fetch_add(1, Ordering::SeqCst);
        if i >= n || (stop_at_fail && i > first_fail.load(Ordering::SeqCst)) {
            break;
        }
        let (d, s) = &scenes[i];
        let v = judge(d, s);
        if matches!(v, Verdict::Fail(_)) {
            first_fail.fetch_min(i, Ordering::SeqCst);
        }
        out.lock().unwrap_or_else(|e| e.into_inner())[i] = Some(v);
    };
    let threads = jobs.clamp(1, n.max(1));
    if threads == 1 {
        work();
    } else {
        std::thread::scope(|s| {
            for _ in 0..threads {
                s.spawn(work);
            }
        });
    }
    out.into_inner().unwrap_or_else(|e| e.into_inner())
}

// ------------------------------------------------------------ the search

/// The generated cases, families in turn, each family drawing from its own
/// seeded stream (as `penumbra gen` does); draws that give no valid scene
/// are drawn again.
struct Cases {
    streams: Vec<(Family, Rng, usize)>,
    turn: usize,
}

impl Cases {
    fn new(families: &[Family], seed: u64) -> Cases {
        let families = if families.is_empty() {
            Family::ALL
        } else {
            families
        };
        Cases {
            streams: families
                .iter()
                .map(|&f| (f, Rng::new(seed, f.name()), 0))
                .collect(),
            turn: 0,
        }
    }

    fn next_case(&mut self) -> Option<(String, SceneDesc, Scene<Rational>)> {
        for _ in 0..self.streams.len() {
            let k = self.turn % self.streams.len();
            self.turn += 1;
            let (family, rng, count) = &mut self.streams[k];
            for _ in 0..100 {
                if let Some(desc) = family.draw(rng) {
                    if let Ok(scene) = Scene::from_desc(&desc) {
                        *count += 1;
                        return Some((format!("{} #{}", family.name(), count), desc, scene));
                    }
                }
            }
        }
        None
    }
}

/// Runs a hunt: the `regressions` first (each as given: an origin label and
/// a scene), then up to `config.cases` generated scenes, `config.jobs` at a
/// time; on the first failure (the lowest index of its batch), shrinks it
/// ([`shrink`]). Progress goes to `progress` (stages `search` and
/// `shrink`). Invalid regression scenes are skipped (callers validate them
/// first to report them).
pub fn hunt(
    config: &HuntConfig,
    regressions: &[(String, SceneDesc)],
    judge: &Judge<'_>,
    progress: &dyn Progress,
) -> HuntResult {
    let start = Instant::now();
    let jobs = config.jobs.max(1);
    let mut cases = Cases::new(&config.families, config.seed);
    let mut pending: Vec<(String, SceneDesc, Scene<Rational>)> = regressions
        .iter()
        .rev()
        .filter_map(|(o, d)| Scene::from_desc(d).ok().map(|s| (o.clone(), d.clone(), s)))
        .collect();
    let total = pending.len() + config.cases;
    let mut generated = 0usize;
    let mut run = 0usize;
    let mut skipped = 0usize;
    loop {
        if config.time.is_some_and(|t| start.elapsed() >= t) {
            break;
        }
        let mut batch = Vec::new();
        while batch.len() < jobs {
            if let Some(c) = pending.pop() {
                batch.push(c);
            } else if generated < config.cases {
                match cases.next_case() {
                    Some(c) => {
                        generated += 1;
                        batch.push(c);
                    }
                    None => break,
                }
            } else {
                break;
            }
        }
        if batch.is_empty() {
            break;
        }
        let scenes: Vec<(SceneDesc, Scene<Rational>)> = batch
            .iter()
            .map(|(_, d, s)| (d.clone(), s.clone()))
            .collect();
        let verdicts = judge_all(&scenes, judge, jobs, true);
        for (i, v) in verdicts.into_iter().enumerate() {
            let Some(v) = v else { continue };
            let index = run;
            run += 1;
            match v {
                Verdict::Pass => {}
                Verdict::Skip(_) => skipped += 1,
                Verdict::Fail(failure) => {
                    progress.finish("search");
                    let search_time = start.elapsed();
                    let first = HuntCase {
                        index,
                        origin: batch[i].0.clone(),
                        desc: batch[i].1.clone(),
                    };
                    let kind = failure.kind().clone();
                    let (minimal, minimal_failure, shrink) =
                        shrink(&first.desc, &failure, &kind, judge, config, progress);
                    return HuntResult::Found(Box::new(Found {
                        first,
                        first_failure: *failure,
                        minimal,
                        minimal_failure,
                        kind,
                        cases_run: run,
                        search_time,
                        shrink,
                    }));
                }
            }
        }
        progress.update(run as f64 / total.max(1) as f64, "search");
    }
    progress.finish("search");
    HuntResult::NotFound {
        cases_run: run,
        skipped,
        time: start.elapsed(),
    }
}

// ------------------------------------------------------------ shrinking

/// The simplification passes, in the order they are tried.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Pass {
    RemoveOccluder,
    RemoveReceiver,
    HullOfBox,
    DropHullPoint,
    DropReceiverVertex,
    Rescale,
    RoundGroups,
    HalveReceivers,
    Light,
    RoundPoints,
}

impl Pass {
    fn name(self) -> &'static str {
        match self {
            Pass::RemoveOccluder => "remove occluder",
            Pass::RemoveReceiver => "remove receiver",
            Pass::HullOfBox => "box to hull",
            Pass::DropHullPoint => "drop hull point",
            Pass::DropReceiverVertex => "drop receiver vertex",
            Pass::Rescale => "rescale",
            Pass::RoundGroups => "round groups",
            Pass::HalveReceivers => "halve receivers",
            Pass::Light => "light",
            Pass::RoundPoints => "round points",
        }
    }
}

/// The passes of the first round, in order: the scene's structure first
/// (what is removed makes every later run cheaper), then its numbers.
const PASSES: [Pass; 9] = [
    Pass::RemoveOccluder,
    Pass::RemoveReceiver,
    Pass::HullOfBox,
    Pass::DropHullPoint,
    Pass::DropReceiverVertex,
    Pass::Rescale,
    Pass::RoundGroups,
    Pass::HalveReceivers,
    Pass::Light,
];

/// The passes of every later round: the numbers before the removals of
/// points and receiver vertices. A round after the first exists because
/// the one before kept something, most often a number (a shorter light
/// lets the receivers shrink and round further); when the numbers come
/// first, those steps are taken before the removals are tried again, so
/// the removals' misses (one run per point that stays) are made once on
/// the scene the next round starts with and the confirming round meets
/// them in the cache of verdicts. The first round keeps the structure
/// first: tried there, the numbers before the removals gave a larger
/// minimal scene in more runs (docs/hunt.md, section 6).
const LATER_PASSES: [Pass; 9] = [
    Pass::RemoveOccluder,
    Pass::RemoveReceiver,
    Pass::HullOfBox,
    Pass::Rescale,
    Pass::RoundGroups,
    Pass::HalveReceivers,
    Pass::Light,
    Pass::DropHullPoint,
    Pass::DropReceiverVertex,
];

/// The passes of round `round` (from 0).
fn round_passes(round: usize) -> &'static [Pass; 9] {
    if round == 0 {
        &PASSES
    } else {
        &LATER_PASSES
    }
}

/// The pass run once after the rounds: one candidate per coordinate and
/// value tried, so repeating it would cost a run per coordinate a round.
const FINAL_PASS: Pass = Pass::RoundPoints;

/// Every pass once, in the order of [`ShrinkStats::passes`]: the first
/// round's, then the final one.
fn all_passes() -> impl Iterator<Item = Pass> {
    PASSES.into_iter().chain([FINAL_PASS])
}

/// The index of `pass` in [`ShrinkStats::passes`].
fn stat_index(pass: Pass) -> usize {
    all_passes().position(|p| p == pass).unwrap_or(0)
}

/// The fractional bits tried when rounding, short dyadics first.
const DYADIC_BITS: [u32; 12] = [0, 1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48];

fn pow2(k: u32) -> BigInt {
    BigInt::from(1) << k
}

/// `x` rounded to the nearest multiple of `2^-j` (ties away from zero).
fn round_dyadic(x: &Rational, j: u32) -> Rational {
    let scale = Rational::from_integer(pow2(j));
    (x * &scale).round() / scale
}

/// `x` rounded to `2^-j`, when that is a shorter number.
fn simpler(x: &Rational, j: u32) -> Option<Rational> {
    let r = round_dyadic(x, j);
    (number_bits(&r) < number_bits(x)).then_some(r)
}

/// Applies `f` to every coordinate of the group `g` (0: the light, then the
/// occluders, then the receivers); `true` if something changed.
fn map_group(d: &mut SceneDesc, g: usize, f: &dyn Fn(&Rational) -> Option<Rational>) -> bool {
    let no = d.occluders.len();
    let points: Vec<&mut [Rational; 3]> = if g == 0 {
        vec![&mut d.light.q1, &mut d.light.q2]
    } else if g <= no {
        d.occluders[g - 1].vertices.iter_mut().collect()
    } else {
        d.receivers[g - 1 - no].vertices.iter_mut().collect()
    };
    let mut changed = false;
    for p in points {
        for c in p.iter_mut() {
            if let Some(v) = f(c) {
                if v != *c {
                    *c = v;
                    changed = true;
                }
            }
        }
    }
    changed
}

fn groups(d: &SceneDesc) -> usize {
    1 + d.occluders.len() + d.receivers.len()
}

fn map_all(d: &mut SceneDesc, f: &dyn Fn(&Rational) -> Option<Rational>) -> bool {
    let mut changed = false;
    for g in 0..groups(d) {
        changed |= map_group(d, g, f);
    }
    changed
}

/// The largest binary exponent of the scene's non-zero coordinates, about
/// `floor(log2 |x|)`.
fn exponent_range(d: &SceneDesc) -> Option<(i64, i64)> {
    let e = |q: &Rational| q.numer().bits() as i64 - q.denom().bits() as i64;
    let es: Vec<i64> = all_points(d)
        .into_iter()
        .flat_map(|p| p.iter())
        .filter(|q| !q.is_zero())
        .map(e)
        .collect();
    Some((*es.iter().min()?, *es.iter().max()?))
}

/// Removes the items `at..at + n` of `v` (as many as there are).
fn remove_run<T>(v: &mut Vec<T>, at: usize, n: usize) {
    if at < v.len() {
        v.drain(at..(at + n).min(v.len()));
    }
}

/// For each of the `n` items of a list of the scene (`lists` gives it and
/// its optics list), the scene without the `chunk` items from there.
fn remove_each<T, U>(
    d: &SceneDesc,
    n: usize,
    chunk: usize,
    out: &mut Vec<SceneDesc>,
    lists: fn(&mut SceneDesc) -> (&mut Vec<T>, &mut Vec<U>),
) {
    for i in 0..n {
        let mut c = d.clone();
        let (items, optics) = lists(&mut c);
        remove_run(items, i, chunk);
        remove_run(optics, i, chunk);
        out.push(c);
    }
}

/// The simplifications of one pass, in order; a galloping pass
/// ([`gallops`]) applies each to `chunk` consecutive items (occluders,
/// receivers, hull points) or, for the halving, halves `chunk` times.
fn candidates(pass: Pass, d: &SceneDesc, chunk: usize) -> Vec<SceneDesc> {
    let mut out = Vec::new();
    match pass {
        Pass::RemoveOccluder => remove_each(d, d.occluders.len(), chunk, &mut out, |c| {
            (&mut c.occluders, &mut c.optics.occluders)
        }),
        Pass::RemoveReceiver => remove_each(d, d.receivers.len(), chunk, &mut out, |c| {
            (&mut c.receivers, &mut c.optics.receivers)
        }),
        Pass::HullOfBox => {
            for i in 0..d.occluders.len() {
                // per-face optical values would lose their faces
                let per_face = d.optics.occluders.get(i).is_some_and(|s| {
                    matches!(s.reflectance, Some(crate::io::scene::PerFace::Each(_)))
                        || matches!(s.emission, Some(crate::io::scene::PerFace::Each(_)))
                });
                if !d.occluders[i].hull && !per_face {
                    let mut c = d.clone();
                    c.occluders[i].hull = true;
                    c.occluders[i].faces.clear();
                    out.push(c);
                }
            }
        }
        Pass::DropHullPoint => {
            for (i, o) in d.occluders.iter().enumerate() {
                if o.hull && o.vertices.len() > 4 {
                    // at least four points stay
                    let n = chunk.min(o.vertices.len() - 4);
                    for k in 0..o.vertices.len() {
                        let mut c = d.clone();
                        remove_run(&mut c.occluders[i].vertices, k, n);
                        out.push(c);
                    }
                }
            }
        }
        Pass::DropReceiverVertex => {
            for (i, r) in d.receivers.iter().enumerate() {
                if r.vertices.len() <= 3 {
                    continue;
                }
                for k in 0..r.vertices.len() {
                    if r.plane_through.is_some_and(|ijk| ijk.contains(&k)) {
                        continue;
                    }
                    let mut c = d.clone();
                    let cr = &mut c.receivers[i];
                    cr.vertices.remove(k);
                    if let Some(ijk) = &mut cr.plane_through {
                        for v in ijk.iter_mut() {
                            if *v > k {
                                *v -= 1;
                            }
                        }
                    }
                    out.push(c);
                }
            }
        }
        Pass::Rescale => {
            // shadows commute with scaling by a power of two: bring the
            // largest coordinate near 16
            if let Some((_, hi)) = exponent_range(d) {
                let k = 4 - hi;
                if k != 0 {
                    let f = if k > 0 {
                        Rational::from_integer(pow2(k as u32))
                    } else {
                        Rational::new(BigInt::from(1), pow2((-k) as u32))
                    };
                    let mut c = d.clone();
                    map_all(&mut c, &|q| Some(q * &f));
                    out.push(c);
                }
            }
        }
        Pass::RoundGroups => {
            for j in DYADIC_BITS {
                let mut c = d.clone();
                if map_all(&mut c, &|q| simpler(q, j)) {
                    out.push(c);
                }
            }
            for g in 0..groups(d) {
                for j in DYADIC_BITS {
                    let mut c = d.clone();
                    if map_group(&mut c, g, &|q| simpler(q, j)) {
                        out.push(c);
                    }
                }
            }
        }
        Pass::HalveReceivers => {
            // halved `chunk` times (divided by 2^chunk), truncated
            let by = Rational::from_integer(pow2(chunk.min(64) as u32));
            let half = |q: &Rational| {
                let h = (q / &by).trunc();
                (number_bits(&h) < number_bits(q)).then_some(h)
            };
            let no = d.occluders.len();
            for i in 0..d.receivers.len() {
                let mut c = d.clone();
                if map_group(&mut c, 1 + no + i, &half) {
                    out.push(c);
                }
            }
        }
        Pass::Light => {
            let (q1, q2) = (&d.light.q1, &d.light.q2);
            if q1 != q2 {
                let mut c = d.clone();
                c.light.q2 = q1.clone();
                out.push(c);
                let mut c = d.clone();
                c.light.q1 = q2.clone();
                out.push(c);
            }
            for a in 0..3 {
                if q1[a] != q2[a] {
                    let mut c = d.clone();
                    c.light.q2[a] = q1[a].clone();
                    out.push(c);
                    let mut c = d.clone();
                    c.light.q1[a] = q2[a].clone();
                    out.push(c);
                }
            }
            if q1 != q2 {
                // shorter by a factor 2^-k, long jumps first, moving either
                // end towards the other: the exact point, and its rounding
                // to integers
                for k in [64u32, 32, 16, 8, 4, 2, 1] {
                    let f = Rational::new(BigInt::from(1), pow2(k));
                    for (keep, moved) in [(q1, 2), (q2, 1)] {
                        let other = if moved == 2 { q2 } else { q1 };
                        let at: [Rational; 3] =
                            std::array::from_fn(|a| &keep[a] + (&other[a] - &keep[a]) * &f);
                        let rounded: [Rational; 3] = std::array::from_fn(|a| at[a].round());
                        for p in [rounded, at] {
                            let mut c = d.clone();
                            if moved == 2 {
                                c.light.q2 = p;
                            } else {
                                c.light.q1 = p;
                            }
                            out.push(c);
                        }
                    }
                }
            }
        }
        Pass::RoundPoints => {
            let no = d.occluders.len();
            let mut points: Vec<(usize, usize)> = vec![(0, 0), (0, 1)];
            for (i, o) in d.occluders.iter().enumerate() {
                points.extend((0..o.vertices.len()).map(|p| (1 + i, p)));
            }
            for (i, r) in d.receivers.iter().enumerate() {
                points.extend((0..r.vertices.len()).map(|p| (1 + no + i, p)));
            }
            for (g, p) in points {
                let mut seen: Vec<[Rational; 3]> = Vec::new();
                for j in DYADIC_BITS {
                    let mut c = d.clone();
                    let point = if g == 0 && p == 0 {
                        &mut c.light.q1
                    } else if g == 0 {
                        &mut c.light.q2
                    } else if g <= no {
                        &mut c.occluders[g - 1].vertices[p]
                    } else {
                        &mut c.receivers[g - 1 - no].vertices[p]
                    };
                    let mut changed = false;
                    for x in point.iter_mut() {
                        if let Some(v) = simpler(x, j) {
                            *x = v;
                            changed = true;
                        }
                    }
                    if changed && !seen.contains(point) {
                        seen.push(point.clone());
                        out.push(c);
                    }
                }
            }
        }
    }
    out
}

/// Whether a pass takes chunks: its simplification at a position can be
/// applied to `chunk` consecutive items at once (see [`Cursor`]).
fn gallops(pass: Pass) -> bool {
    matches!(
        pass,
        Pass::RemoveOccluder | Pass::RemoveReceiver | Pass::DropHullPoint | Pass::HalveReceivers
    )
}

/// The kept steps in a row at one place of a galloping pass after which
/// it takes twice as many items at once. The points of a generated hull
/// that can go are mostly alone between points that must stay, so a pair
/// tried after one kept point is mostly a miss that costs a run and finds
/// nothing (on the hunts of docs/hunt.md, section 7, eight pairs in ten);
/// after two kept points in a row a run of droppable points is likely,
/// and the chunks double from there. The other galloping passes double
/// after one kept step: two occluders or receivers, or a receiver halved
/// twice, are as likely to go as one.
fn gallop_after(pass: Pass) -> usize {
    if pass == Pass::DropHullPoint {
        2
    } else {
        1
    }
}

/// A verdict as the shrinker keeps it: the failure when the scene fails
/// with the kind kept, `None` otherwise.
type Kept = Option<Box<Failure>>;

/// Where the greedy shrinking stands: the current scene and the next
/// simplification to try. [`Cursor::propose`] gives the next candidate
/// whose verdict is not known yet, taking the known ones (the `cache`) as
/// it goes; [`Cursor::advance`] takes a verdict. The sequence of
/// candidates depends only on the verdicts, so a copy of the cursor that
/// assumes verdicts can look ahead (the candidates run in parallel) without
/// changing where the real one goes.
#[derive(Clone)]
struct Cursor {
    current: SceneDesc,
    size: SceneSize,
    /// The round (from 0): which order of passes ([`round_passes`]).
    round: usize,
    /// Index into the round's passes; their number is the final pass.
    pass: usize,
    /// Position in the pass's candidates.
    at: usize,
    /// Items taken at once by a galloping pass: doubled after a kept step,
    /// back to 1 after a candidate that was not kept.
    chunk: usize,
    /// Something was kept in this round.
    changed: bool,
    /// The last verdict was a kept step (what a look-ahead assumes next).
    last_kept: bool,
    /// Kept steps in a row at this place of a galloping pass.
    streak: usize,
    /// Verdicts on the candidates that followed a kept step in a galloping
    /// pass: how many were kept, how many not (the look-ahead's guess).
    after_kept: (usize, usize),
    done: bool,
    /// The failure kept needs a pair ([`FailureKind::needs_pair`]):
    /// candidates without one are misses known in advance, never run.
    needs_pair: bool,
    /// Candidates passed over as such misses.
    foregone: usize,
    /// The candidates of (pass, chunk) for the current scene.
    list: Option<(Pass, usize, Arc<Vec<SceneDesc>>)>,
}

/// A candidate to judge: where the cursor was (the pass's index in
/// [`ShrinkStats::passes`]) and the scene.
struct Proposal {
    pass: usize,
    desc: SceneDesc,
    scene: Arc<Scene<Rational>>,
    key: String,
}

impl Cursor {
    fn new(desc: &SceneDesc, kind: &FailureKind) -> Cursor {
        Cursor {
            needs_pair: kind.needs_pair(),
            foregone: 0,
            size: SceneSize::of(desc),
            current: desc.clone(),
            round: 0,
            pass: 0,
            at: 0,
            chunk: 1,
            changed: false,
            last_kept: false,
            streak: 0,
            after_kept: (0, 0),
            done: false,
            list: None,
        }
    }

    fn pass_of(&self) -> Pass {
        round_passes(self.round)
            .get(self.pass)
            .copied()
            .unwrap_or(FINAL_PASS)
    }

    fn candidates(&mut self) -> Arc<Vec<SceneDesc>> {
        // keyed by the pass itself, not its index: the index of a pass
        // differs between the first round and the later ones
        let pass = self.pass_of();
        match &self.list {
            Some((p, c, l)) if *p == pass && *c == self.chunk => l.clone(),
            _ => {
                let l = Arc::new(candidates(pass, &self.current, self.chunk));
                self.list = Some((pass, self.chunk, l.clone()));
                l
            }
        }
    }

    /// What a look-ahead assumes of the candidate at the cursor: for a box
    /// turned into the hull of its corners (the same solid), kept; after a
    /// kept step in a galloping pass, kept when more of the candidates
    /// after a kept step were kept than not so far (runs of droppable
    /// items, as the receivers of a generated scene or the points of a
    /// box's hull) and otherwise a miss (droppable points alone between
    /// needed ones, as on a generated hull); elsewhere a miss, the common
    /// verdict. A guess only chooses which run is made ahead: the sequence
    /// followed is the one of the verdicts.
    fn likely_kept(&self) -> bool {
        let pass = self.pass_of();
        let (kept, missed) = self.after_kept;
        (self.last_kept && gallops(pass) && kept > missed) || pass == Pass::HullOfBox
    }

    /// The candidate at the cursor was not kept (or not usable).
    fn miss(&mut self) {
        if self.last_kept && gallops(self.pass_of()) {
            self.after_kept.1 += 1;
        }
        self.streak = 0;
        if self.chunk > 1 {
            self.chunk = 1;
        } else {
            self.at += 1;
        }
        self.last_kept = false;
    }

    /// Takes the verdict on the candidate at the cursor (`desc`): kept, it
    /// becomes the current scene.
    fn advance(&mut self, desc: &SceneDesc, kept: bool) {
        if !kept {
            self.miss();
            return;
        }
        let pass = self.pass_of();
        if self.last_kept && gallops(pass) {
            self.after_kept.0 += 1;
        }
        self.current = desc.clone();
        self.size = SceneSize::of(desc);
        self.list = None;
        self.changed = true;
        self.last_kept = true;
        self.streak += 1;
        if gallops(pass) && (self.chunk > 1 || self.streak >= gallop_after(pass)) {
            self.chunk = self.chunk.saturating_mul(2);
        }
    }

    /// The next pass, or the next round when this one kept something, or
    /// the final pass, or the end.
    fn next_pass(&mut self) {
        self.at = 0;
        self.chunk = 1;
        self.last_kept = false;
        self.streak = 0;
        let n = round_passes(self.round).len();
        if self.pass + 1 < n {
            self.pass += 1;
        } else if self.pass + 1 == n && self.changed {
            self.pass = 0;
            self.round += 1;
            self.changed = false;
        } else if self.pass + 1 == n {
            self.pass = n;
        } else {
            self.done = true;
        }
    }

    /// The next candidate whose verdict is not in `cache`, taking the known
    /// verdicts on the way (`on_known(pass, key, failure)` for each, the
    /// failure when it was kept, so the real cursor can count them, and
    /// `on_invalid(key)` for each invalid scene passed over); `None` when
    /// the shrinking is over. Scenes are validated once: `checked` keeps
    /// the outcome by key.
    fn propose(
        &mut self,
        cache: &HashMap<String, Kept>,
        checked: &mut Checked,
        on_known: &mut dyn FnMut(usize, &str, Option<&Failure>),
        on_invalid: &mut dyn FnMut(&str),
    ) -> Option<Proposal> {
        while !self.done {
            let all = self.candidates();
            let Some(c) = all.get(self.at) else {
                self.next_pass();
                continue;
            };
            let s = SceneSize::of(c);
            if !s.at_most(&self.size) || s == self.size {
                self.miss();
                continue;
            }
            if self.needs_pair && (c.receivers.is_empty() || c.occluders.is_empty()) {
                // known in advance: no pair, so not the same failure
                self.foregone += 1;
                self.miss();
                continue;
            }
            let key = c.to_json().to_string();
            if let Some(known) = cache.get(&key) {
                on_known(stat_index(self.pass_of()), &key, known.as_deref());
                let kept = known.is_some();
                self.advance(&c.clone(), kept);
                continue;
            }
            let scene = checked
                .entry(key.clone())
                .or_insert_with(|| Scene::from_desc(c).ok().map(Arc::new))
                .clone();
            match scene {
                Some(scene) => {
                    return Some(Proposal {
                        pass: stat_index(self.pass_of()),
                        desc: c.clone(),
                        scene,
                        key,
                    })
                }
                None => {
                    on_invalid(&key);
                    self.miss();
                }
            }
        }
        None
    }
}

/// Candidate scenes validated so far, by key: the scene, or `None` when it
/// is invalid.
type Checked = HashMap<String, Option<Arc<Scene<Rational>>>>;

/// Shrinks `scene` (on which the judge gave `failure`) while the judge
/// keeps failing with `kind`: the minimal scene, the failure on it and what
/// the shrinking did. See the module documentation for the order of the
/// simplifications.
///
/// The shrinking is the greedy sequence of a single cursor: each
/// candidate is judged in turn and the first that still fails is kept.
/// With `jobs` above 1, `jobs` runs are kept under way: the next candidate
/// of that sequence and the ones after it, up to `jobs` candidates ahead,
/// each proposed by a copy of the cursor that assumes the verdicts before
/// it (a miss, except a box turned into the hull of its corners, the same
/// solid, and, in a galloping pass, a step after a kept step when such
/// steps were kept more often than not so far: `Cursor::likely_kept`).
/// Whenever a run ends, the real cursor walks the verdicts known
/// so far and a new run starts in its place; verdicts of candidates the
/// cursor does not reach stay in the cache of verdicts (by the scene's
/// JSON) in case it reaches them later. The minimal scene is therefore the
/// one of `jobs = 1`.
pub fn shrink(
    scene: &SceneDesc,
    failure: &Failure,
    kind: &FailureKind,
    judge: &Judge<'_>,
    config: &HuntConfig,
    progress: &dyn Progress,
) -> (SceneDesc, Failure, ShrinkStats) {
    let start = Instant::now();
    let jobs = config.jobs.max(1);
    let mut stats = ShrinkStats {
        passes: all_passes().map(|p| (p.name(), 0, 0)).collect(),
        ..ShrinkStats::default()
    };
    let mut cursor = Cursor::new(scene, kind);
    let mut current_failure = failure.clone();
    let mut cache: HashMap<String, Kept> = HashMap::new();
    let mut checked = Checked::new();
    let mut invalid: HashSet<String> = HashSet::new();
    let mut used: HashSet<String> = HashSet::new();
    let take = |stats: &mut ShrinkStats, cache: &mut HashMap<String, Kept>, p: Proposal, v| {
        stats.runs += 1;
        stats.passes[p.pass].1 += 1;
        let kept = match v {
            Verdict::Fail(f) if f.shows(kind) => Some(f),
            _ => None,
        };
        cache.insert(p.key, kept);
    };
    type Ran = (Proposal, std::thread::Result<Verdict>);
    let (to_run, runs) = mpsc::channel::<Proposal>();
    let runs = Mutex::new(runs);
    let (ran, results) = mpsc::channel::<Ran>();
    let mut panicked = None;
    std::thread::scope(|s| {
        for _ in 0..jobs {
            let (runs, ran) = (&runs, ran.clone());
            s.spawn(move || loop {
                let next = runs.lock().unwrap_or_else(|e| e.into_inner()).recv();
                let Ok(p) = next else { break };
                let v = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    judge(&p.desc, &p.scene)
                }));
                if ran.send((p, v)).is_err() {
                    break;
                }
            });
        }
        // the keys of the runs under way, and how many runs were started
        let mut running: HashSet<String> = HashSet::new();
        let mut started = 0usize;
        loop {
            if config.shrink_time.is_some_and(|t| start.elapsed() >= t) {
                stats.cut_short = true;
                break;
            }
            // the real cursor takes the known verdicts up to the first unknown
            let first = {
                let (steps, passes, cf) =
                    (&mut stats.steps, &mut stats.passes, &mut current_failure);
                cursor.propose(
                    &cache,
                    &mut checked,
                    &mut |p, key, f| {
                        used.insert(key.to_string());
                        if let Some(f) = f {
                            *steps += 1;
                            passes[p].2 += 1;
                            *cf = f.clone();
                        }
                    },
                    &mut |key| {
                        invalid.insert(key.to_string());
                    },
                )
            };
            let Some(first) = first else { break };
            if !running.contains(&first.key) && started >= config.shrink_runs {
                stats.cut_short = true;
                break;
            }
            // keep up to `jobs` runs under way on the next `jobs` candidates
            // of the sequence (known ones included), assuming verdicts: a
            // run on a wrong guess costs a run, so no further
            let mut ahead = cursor.clone();
            let mut next = Some(first);
            let mut depth = 0;
            while let Some(p) = next.take() {
                if depth >= jobs {
                    break;
                }
                depth += 1;
                let desc = p.desc.clone();
                if !running.contains(&p.key) {
                    if running.len() >= jobs || started >= config.shrink_runs {
                        break;
                    }
                    running.insert(p.key.clone());
                    started += 1;
                    if to_run.send(p).is_err() {
                        break;
                    }
                }
                ahead.advance(&desc, ahead.likely_kept());
                let mut known = 0;
                next = ahead.propose(&cache, &mut checked, &mut |_, _, _| known += 1, &mut |_| {});
                depth += known;
            }
            // the next verdict
            let Ok((p, v)) = results.recv() else { break };
            running.remove(&p.key);
            match v {
                Ok(v) => take(&mut stats, &mut cache, p, v),
                Err(payload) => {
                    panicked = Some(payload);
                    break;
                }
            }
            progress.update(
                (stats.runs as f64 / config.shrink_runs.max(1) as f64).min(1.0),
                "shrink",
            );
        }
        // the workers end after the runs under way
        drop(to_run);
        drop(ran);
    });
    if let Some(payload) = panicked {
        std::panic::resume_unwind(payload);
    }
    // the runs that were under way when the shrinking ended
    for (p, v) in results.try_iter() {
        if let Ok(v) = v {
            take(&mut stats, &mut cache, p, v);
        }
    }
    stats.invalid = invalid.len();
    stats.foregone = cursor.foregone;
    stats.unused = cache.keys().filter(|k| !used.contains(*k)).count();
    progress.finish("shrink");
    stats.time = start.elapsed();
    (cursor.current, current_failure, stats)
}

// ------------------------------------------------------------ from Rust

/// Hunts a Rust implementation: `candidate` maps a validated scene to its
/// shadow document (`None`: it gives none, a [`FailureKind::NotDocument`]
/// failure; a panic is a [`FailureKind::Crash`]), judged by
/// [`crate::oracle::check`] with `tol` (without sample points unless
/// `tol.sample_fraction` is set: [`judging_tolerances`]; the minimal
/// scene's report is then computed again with them). The same search and
/// shrinking as `penumbra hunt`.
///
/// ```
/// use penumbra::oracle::Tolerances;
/// use penumbra::testing::families::Family;
/// use penumbra::testing::hunt::{hunt_fn, HuntConfig, HuntResult};
/// use penumbra::testing::candidate;
/// let config = HuntConfig { families: vec![Family::Flat], cases: 4, ..HuntConfig::default() };
/// // the plain binary64 pipeline is within 1e-9 on these scenes
/// let tol = Tolerances { samples: 50, ..Tolerances::default() };
/// let result = hunt_fn(&config, &tol, candidate::binary64);
/// assert!(matches!(result, HuntResult::NotFound { .. }));
/// ```
pub fn hunt_fn<F>(config: &HuntConfig, tol: &Tolerances, candidate: F) -> HuntResult
where
    F: Fn(&Scene<Rational>) -> Option<ShadowsDoc> + Sync,
{
    let judging = judging_tolerances(tol);
    let judge = judge_fn(&judging, &candidate);
    let mut result = hunt(config, &[], &judge, &crate::progress::Silent);
    // the minimal scene's report with the sample points, when they were
    // left out of the judging
    if let HuntResult::Found(found) = &mut result {
        if judging != *tol && found.minimal_failure.report.is_some() {
            if let Ok(scene) = Scene::from_desc(&found.minimal) {
                let doc =
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| candidate(&scene)));
                if let Ok(Some(doc)) = doc {
                    found.minimal_failure.report = Some(check(&scene, &doc, tol));
                }
            }
        }
    }
    result
}

/// The tolerances a hunt judges with: `tol` without sample points when
/// their fraction is not judged (`sample_fraction` unset), since they then
/// change no verdict and cost most of a small check.
pub fn judging_tolerances(tol: &Tolerances) -> Tolerances {
    if tol.sample_fraction.is_none() {
        Tolerances {
            samples: 0,
            ..tol.clone()
        }
    } else {
        tol.clone()
    }
}

/// The judge of a Rust implementation (see [`hunt_fn`]), for [`hunt`] and
/// [`shrink`].
pub fn judge_fn<'a, F>(
    tol: &'a Tolerances,
    candidate: F,
) -> impl Fn(&SceneDesc, &Scene<Rational>) -> Verdict + Sync + 'a
where
    F: Fn(&Scene<Rational>) -> Option<ShadowsDoc> + Sync + 'a,
{
    move |_desc: &SceneDesc, scene: &Scene<Rational>| {
        let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| candidate(scene)));
        match run {
            Err(payload) => {
                let msg = payload
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| payload.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "a panic".into());
                Verdict::Fail(Box::new(Failure::new(
                    FailureKind::Crash,
                    format!("panicked: {msg}"),
                )))
            }
            Ok(None) => Verdict::Fail(Box::new(Failure::new(
                FailureKind::NotDocument,
                "the implementation gave no document",
            ))),
            Ok(Some(doc)) => verdict_of(check(scene, &doc, tol), None),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::candidate;
    use crate::testing::families::sample;

    #[test]
    fn rounding_ladder_is_shorter_first() {
        let x = Rational::new(BigInt::from(12345), BigInt::from(1024));
        assert_eq!(
            round_dyadic(&x, 0),
            Rational::from_integer(BigInt::from(12))
        );
        assert_eq!(
            round_dyadic(&x, 1),
            Rational::new(BigInt::from(12), BigInt::from(1))
        );
        assert!(simpler(&x, 20).is_none());
        assert!(simpler(&x, 3).is_some());
    }

    #[test]
    fn every_candidate_of_a_generated_scene_is_no_larger() {
        let g = &sample(Family::RandomHull, 1, 3)[0];
        let size = SceneSize::of(&g.desc);
        for pass in all_passes() {
            for c in candidates(pass, &g.desc, 1) {
                let s = SceneSize::of(&c);
                // the shrinker filters the others out; most must pass
                if s.at_most(&size) {
                    assert_ne!(c, g.desc, "{pass:?} gave the same scene");
                }
            }
        }
    }

    /// The scene without its receivers (`receivers`) or without its
    /// occluders.
    fn without(d: &SceneDesc, receivers: bool) -> SceneDesc {
        let mut c = d.clone();
        if receivers {
            c.receivers.clear();
            c.optics.receivers.clear();
        } else {
            c.occluders.clear();
            c.optics.occluders.clear();
        }
        c
    }

    /// A document with one pair that no scene here has.
    fn ghost_pair() -> crate::io::scene::PairDoc {
        let text = r#"{"format": "penumbra-shadows/1", "pairs": [{"receiver": "ghost",
            "occluder": "ghost", "case": "none", "penumbra": {"vertices": []},
            "umbra": {"vertices": []}}]}"#;
        crate::io::shadows::parse_shadows(text)
            .expect("a document")
            .pairs[0]
            .clone()
    }

    /// What the shrinker's skip rule rests on, checked on the oracle: on a
    /// scene without a receiver or without an occluder, whatever the
    /// candidate writes (the loops of another scene, wrong labels, no pair,
    /// a pair of unknown names), no failure kind that needs a pair shows;
    /// on the scene itself, the same documents do show such kinds.
    #[test]
    fn a_scene_without_a_pair_shows_no_failure_that_needs_one() {
        let tol = Tolerances {
            samples: 0,
            ..Tolerances::default()
        };
        let mut scenes: Vec<SceneDesc> = sample(Family::Flat, 2, 1)
            .into_iter()
            .chain(sample(Family::RandomHull, 2, 1))
            .map(|g| g.desc)
            .collect();
        scenes.push(crate::io::scene::parse_scene(crate::DEFAULT_SCENE).unwrap());
        let mut pair_kinds = 0;
        for d in &scenes {
            let full = Scene::from_desc(d).unwrap();
            let exact = candidate::binary64(&full).expect("a binary64 answer");
            let mut wrong = exact.clone();
            for p in &mut wrong.pairs {
                p.case = "no-such-case".into();
            }
            let mut ghost = exact.clone();
            ghost.pairs.push(ghost_pair());
            let docs = [exact, wrong.clone(), ShadowsDoc { pairs: vec![] }, ghost];
            if let Verdict::Fail(f) = verdict_of(check(&full, &wrong, &tol), None) {
                pair_kinds += f.kinds.iter().filter(|k| k.needs_pair()).count();
            }
            for receivers in [true, false] {
                let bare = Scene::from_desc(&without(d, receivers)).expect("a valid scene");
                for doc in &docs {
                    match verdict_of(check(&bare, doc, &tol), None) {
                        Verdict::Pass => assert!(doc.pairs.is_empty()),
                        Verdict::Fail(f) => {
                            assert!(!f.kinds.is_empty());
                            for k in &f.kinds {
                                assert!(!k.needs_pair(), "{k} on a scene without a pair");
                            }
                        }
                        Verdict::Skip(e) => panic!("{e}"),
                    }
                }
            }
        }
        assert!(pair_kinds >= scenes.len(), "wrong labels are pair defects");
    }

    /// For a failure that needs a pair, the shrinker never runs a scene
    /// without one (it counts them as foregone); for the one defect of the
    /// document itself, `extra-pair`, it does, and reaches the empty scene.
    #[test]
    fn only_failures_that_need_a_pair_forgo_the_scenes_without_one() {
        let first = sample(Family::Flat, 1, 2).remove(0).desc;
        assert!(first.receivers.len() >= 2 && !first.occluders.is_empty());
        let area = FailureKind::Defect {
            kind: "area".into(),
            region: Some(Region::Penumbra),
            expected: None,
        };
        assert!(area.needs_pair());
        let pairless = AtomicUsize::new(0);
        let judge = |d: &SceneDesc, _s: &Scene<Rational>| {
            if d.receivers.is_empty() || d.occluders.is_empty() {
                pairless.fetch_add(1, Ordering::SeqCst);
                Verdict::Pass
            } else {
                Verdict::Fail(Box::new(Failure::new(area.clone(), "planted")))
            }
        };
        let failure = first_failure(&judge, &first);
        let (m, _, stats) = shrink_with(&first, &failure, &area, &judge, 2);
        assert_eq!((m.receivers.len(), m.occluders.len()), (1, 1));
        assert_eq!(
            pairless.load(Ordering::SeqCst),
            0,
            "a scene without a pair was run"
        );
        assert!(stats.foregone >= 2, "{} foregone", stats.foregone);
        // the same scenes, a candidate that adds a pair of unknown names
        let tol = Tolerances {
            samples: 0,
            ..Tolerances::default()
        };
        let judge = judge_fn(&tol, |scene: &Scene<Rational>| {
            let mut doc = candidate::binary64(scene)?;
            doc.pairs.push(ghost_pair());
            Some(doc)
        });
        let failure = first_failure(&judge, &first);
        let extra = failure.kind().clone();
        assert_eq!(extra.name(), "extra-pair");
        assert!(!extra.needs_pair());
        let (m, f, stats) = shrink_with(&first, &failure, &extra, &judge, 2);
        assert!(m.receivers.is_empty() && m.occluders.is_empty(), "{m:?}");
        assert!(f.shows(&extra));
        assert_eq!(stats.foregone, 0);
    }

    /// A judge that fails exactly when the scene has a receiver and an
    /// occluder of at least six points: the minimal scene has one receiver
    /// and one hull of exactly six points (one fewer passes), whatever the
    /// jobs, and the galloping drops the points in fewer steps and runs
    /// than a one-at-a-time shrinker would need.
    #[test]
    fn galloping_shrinking_is_deterministic_and_reaches_six_points() {
        let judge = |d: &SceneDesc, _s: &Scene<Rational>| {
            crash_if(
                !d.receivers.is_empty() && d.occluders.iter().any(|o| o.vertices.len() >= 6),
                "six points",
            )
        };
        // 24 points of the moment curve (t, t^2, t^3), all vertices of their
        // hull (a cyclic polytope), over two receivers
        let n = 24;
        let hull: Vec<String> = (1..=n)
            .map(|t| format!("[{t}, {}, {}]", t * t, t * t * t))
            .collect();
        let text = format!(
            r#"{{"light": {{"q1": [0, 0, 30000], "q2": [1, 0, 30000]}},
                "occluders": [{{"name": "curve", "hull": [{}]}}],
                "receivers": [
                  {{"name": "floor", "vertices": [[-99999, -99999, -1], [99999, -99999, -1], [99999, 99999, -1], [-99999, 99999, -1]]}},
                  {{"name": "tile", "vertices": [[0, 0, -1], [1, 0, -1], [1, 1, -1]]}}]}}"#,
            hull.join(", ")
        );
        let first = crate::io::scene::parse_scene(&text).expect("a scene");
        let failure = first_failure(&judge, &first);
        let mut minimal = None;
        for jobs in [1, 2, 3] {
            let (m, f, stats) = shrink_with(&first, &failure, &FailureKind::Crash, &judge, jobs);
            assert!(f.shows(&FailureKind::Crash));
            assert!(matches!(
                judge(&m, &Scene::from_desc(&m).unwrap()),
                Verdict::Fail(_)
            ));
            assert_eq!((m.receivers.len(), m.occluders.len()), (1, 1));
            assert_eq!(m.occluders[0].vertices.len(), 6);
            assert!(SceneSize::of(&m).at_most(&SceneSize::of(&first)));
            let drops = stats
                .passes
                .iter()
                .find(|p| p.0 == "drop hull point")
                .unwrap();
            if jobs == 1 {
                // one point at a time: n - 6 kept steps and 6 misses in the
                // first round alone
                assert!(drops.2 < n - 6, "{n} points: {} kept", drops.2);
                assert!(drops.1 < n, "{n} points: {} runs", drops.1);
                assert_eq!(stats.unused, 0);
            }
            match &minimal {
                None => minimal = Some(m),
                Some(m1) => assert_eq!(&m, m1, "jobs {jobs}"),
            }
        }
    }

    /// The runs a shrinking made in `pass`.
    fn pass_runs(stats: &ShrinkStats, pass: Pass) -> usize {
        stats.passes[stat_index(pass)].1
    }

    /// A convex 16-gon of small integer corners at height `z`.
    fn sixteen_gon(z: i64) -> Vec<[i64; 3]> {
        let q = [(10, 0), (9, 4), (7, 7), (4, 9)];
        let mut v: Vec<[i64; 3]> = Vec::new();
        for (sx, sy, swap) in [(1, 1, false), (-1, 1, true), (-1, -1, false), (1, -1, true)] {
            for &(a, b) in &q {
                let (x, y) = if swap { (b, a) } else { (a, b) };
                v.push([sx * x, sy * y, z]);
            }
        }
        v
    }

    /// A scene of the light from (0, 0, 30) to (`light_x`, 0, 30), one
    /// occluder `name` (the hull of `points`) and the floor, the square of
    /// half-side 16 at z = 0.
    fn hull_over_floor(light_x: i64, name: &str, points: &[[i64; 3]]) -> SceneDesc {
        let hull: Vec<String> = points
            .iter()
            .map(|p| format!("[{}, {}, {}]", p[0], p[1], p[2]))
            .collect();
        let text = format!(
            r#"{{"light": {{"q1": [0, 0, 30], "q2": [{light_x}, 0, 30]}},
                "occluders": [{{"name": "{name}", "hull": [{}]}}],
                "receivers": [{{"name": "floor", "vertices": [[-16, -16, 0], [16, -16, 0], [16, 16, 0], [-16, 16, 0]]}}]}}"#,
            hull.join(", ")
        );
        crate::io::scene::parse_scene(&text).expect("a scene")
    }

    /// The failure `judge` finds on `first`, which must fail.
    fn first_failure(judge: &Judge<'_>, first: &SceneDesc) -> Box<Failure> {
        let Verdict::Fail(failure) = judge(first, &Scene::from_desc(first).unwrap()) else {
            panic!("the first scene fails");
        };
        failure
    }

    /// A planted crash (`why`) when `holds`, else a pass: the verdict of
    /// the judges here, which look at the scene alone.
    fn crash_if(holds: bool, why: &str) -> Verdict {
        if holds {
            Verdict::Fail(Box::new(Failure::new(FailureKind::Crash, why)))
        } else {
            Verdict::Pass
        }
    }

    /// `shrink` of `first`, failing with `failure`, for `kind` with `jobs`
    /// jobs and the other settings by default, silently.
    fn shrink_with(
        first: &SceneDesc,
        failure: &Failure,
        kind: &FailureKind,
        judge: &Judge<'_>,
        jobs: usize,
    ) -> (SceneDesc, Failure, ShrinkStats) {
        let config = HuntConfig {
            jobs,
            ..HuntConfig::default()
        };
        shrink(
            first,
            failure,
            kind,
            judge,
            &config,
            &crate::progress::Silent,
        )
    }

    fn same_point(p: &[Rational; 3], q: &[i64; 3]) -> bool {
        (0..3).all(|a| p[a] == Rational::from_integer(BigInt::from(q[a])))
    }

    /// Thirty-two hull points (two 16-gons) of which every other one must
    /// stay: a droppable point is always alone between two needed ones,
    /// so a pair is never droppable. A hull point goes after a kept single
    /// without a pair tried first (the pair would be a miss): the first
    /// round makes one run per point (16 kept, 16 missed), the confirming
    /// round one per needed point except the last, whose removal from the
    /// final scene the first round already judged: 32 + 15 = 47 runs with
    /// one job (doubling after one kept point makes 61). The minimal
    /// scene is the needed points, whatever the jobs.
    #[test]
    fn lone_droppable_hull_points_cost_one_run_each() {
        let mut points = sixteen_gon(5);
        points.extend(sixteen_gon(7));
        let needed: Vec<[i64; 3]> = points.iter().skip(1).step_by(2).copied().collect();
        let first = hull_over_floor(1, "gons", &points);
        let (light, receivers) = (first.light.clone(), first.receivers.clone());
        let judge = |d: &SceneDesc, _s: &Scene<Rational>| {
            let holds = d.light == light
                && d.receivers == receivers
                && d.occluders.len() == 1
                && needed
                    .iter()
                    .all(|q| d.occluders[0].vertices.iter().any(|p| same_point(p, q)));
            crash_if(holds, "planted")
        };
        let failure = first_failure(&judge, &first);
        let mut minimal = None;
        for jobs in [1, 2, 3] {
            let (m, _, stats) = shrink_with(&first, &failure, &FailureKind::Crash, &judge, jobs);
            assert_eq!(m.occluders[0].vertices.len(), needed.len());
            if jobs == 1 {
                assert_eq!(
                    pass_runs(&stats, Pass::DropHullPoint),
                    47,
                    "{:?}",
                    stats.passes
                );
                assert_eq!(stats.steps, 16);
            }
            match &minimal {
                None => minimal = Some(m),
                Some(m1) => assert_eq!(&m, m1, "jobs {jobs}"),
            }
        }
    }

    /// A judge that fails while the eight corners of a box stay, the
    /// light is at least 1/2 long and the floor (a square of half-side w,
    /// its four corners) at least twice as wide as the light is long. The
    /// first round cannot halve the floor (w = 16 and a light of length 8)
    /// and then shortens the light to 1; the second round halves the floor
    /// to w = 2. As the later rounds take the numbers first, the second
    /// round's removals are tried on the scene the third round starts with,
    /// which meets them in the cache: the eight corners are tried in two
    /// rounds, 16 runs, not three (24 runs with the first round's order).
    #[test]
    fn later_rounds_take_the_numbers_before_the_removals() {
        let corners: Vec<[i64; 3]> = (0..8)
            .map(|i| [2 * (i & 1) - 1, (i & 2) - 1, 5 + (i >> 2)])
            .collect();
        let first = hull_over_floor(8, "box", &corners);
        let q = |n: i64, d: i64| Rational::new(BigInt::from(n), BigInt::from(d));
        let judge = |d: &SceneDesc, _s: &Scene<Rational>| {
            let len2 = SceneSize::of(d).light_length_sq;
            let holds = d.occluders.len() == 1
                && d.occluders[0].vertices.len() == 8
                && corners
                    .iter()
                    .all(|c| d.occluders[0].vertices.iter().any(|p| same_point(p, c)))
                && d.receivers.len() == 1
                && d.receivers[0].vertices.len() == 4
                && len2 >= q(1, 4)
                && d.receivers[0].vertices.iter().all(|v| {
                    let w = if v[0] < q(0, 1) { -&v[0] } else { v[0].clone() };
                    &w * &w >= &len2 * q(4, 1)
                });
            crash_if(holds, "planted")
        };
        let failure = first_failure(&judge, &first);
        let (m, _, stats) = shrink_with(&first, &failure, &FailureKind::Crash, &judge, 1);
        assert_eq!(SceneSize::of(&m).light_length_sq, q(1, 1));
        assert_eq!(m.receivers[0].vertices[1][0], q(2, 1), "{m:?}");
        assert_eq!(
            pass_runs(&stats, Pass::DropHullPoint),
            16,
            "{:?}",
            stats.passes
        );
    }

    /// A judge that fails exactly when some occluder vertex has x > 1 and
    /// the scene has a receiver: the minimal scene has one receiver and
    /// one occluder, and small numbers.
    #[test]
    fn shrinking_a_synthetic_failure_reaches_a_small_scene() {
        let judge = |d: &SceneDesc, _s: &Scene<Rational>| {
            let one = Rational::from_integer(BigInt::from(1));
            let bad = !d.receivers.is_empty()
                && d.occluders
                    .iter()
                    .any(|o| o.vertices.iter().any(|v| v[0] > one));
            crash_if(bad, "x > 1")
        };
        let config = HuntConfig {
            families: vec![Family::RandomHull],
            cases: 20,
            jobs: 2,
            ..HuntConfig::default()
        };
        let HuntResult::Found(found) = hunt(&config, &[], &judge, &crate::progress::Silent) else {
            panic!("the synthetic failure is found");
        };
        let m = &found.minimal;
        assert_eq!((m.receivers.len(), m.occluders.len()), (1, 1));
        assert!(SceneSize::of(m).at_most(&SceneSize::of(&found.first.desc)));
        assert!(m.occluders[0].hull);
        // deterministic, whatever the number of jobs
        let again = hunt(
            &HuntConfig { jobs: 1, ..config },
            &[],
            &judge,
            &crate::progress::Silent,
        );
        let HuntResult::Found(again) = again else {
            panic!("found again")
        };
        assert_eq!(&again.minimal, m);
    }
}
