//! `penumbra hunt --candidate CMD`: runs another implementation on
//! generated scenes, judges each answer with the oracle, and on the first
//! failure shrinks the scene while the implementation keeps failing the same
//! way (the search and the shrinker are `penumbra::testing::hunt`; this
//! module runs the candidate as a process and writes the files).

use crate::progress::Stages;
use clap::Args;
use penumbra::io::pretty::to_pretty;
use penumbra::io::scene::{parse_scene, SceneDesc};
use penumbra::kernel::Rational;
use penumbra::oracle::{check_text, Tolerances};
use penumbra::testing::families::Family;
use penumbra::testing::hunt::{
    hunt, judging_tolerances, verdict_of, Failure, FailureKind, Found, HuntConfig, HuntResult,
    SceneSize, Verdict,
};
use penumbra::Scene;
use std::fs::File;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// The tolerances of `penumbra check`, as `hunt` takes them (the samples'
/// seed is `--sample-seed` here: `--seed` is the scenes' seed).
#[derive(Args, Clone, Debug)]
pub struct ToleranceArgs {
    /// Largest relative symmetric-difference area (as `check`).
    #[arg(long, default_value_t = 1e-9, allow_negative_numbers = true)]
    pub area_rel: f64,
    /// Largest absolute symmetric-difference area (as `check`).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub area_abs: f64,
    /// Largest Hausdorff distance, also the off-plane limit (as `check`).
    #[arg(long, default_value_t = 1e-9, allow_negative_numbers = true)]
    pub dist: f64,
    /// Largest vertex deviation (not judged unless given).
    #[arg(long, allow_negative_numbers = true)]
    pub vertex_dist: Option<f64>,
    /// Largest fraction of misclassified samples (not judged unless given).
    #[arg(long, allow_negative_numbers = true)]
    pub sample_fraction: Option<f64>,
    /// Sampled points per receiver (as `check`). Without --sample-fraction
    /// they judge nothing, so the runs are judged without them and only the
    /// minimal scene's report has them.
    #[arg(long, default_value_t = 1000)]
    pub samples: usize,
    /// Seed of the sample points (`check --seed`).
    #[arg(long, default_value_t = 0)]
    pub sample_seed: u64,
    /// Work limit of the Hausdorff branch and bound for non-convex candidates.
    #[arg(long, default_value_t = 2000)]
    pub hausdorff_budget: usize,
}

impl ToleranceArgs {
    /// The oracle's tolerances.
    pub fn tolerances(&self) -> Tolerances {
        Tolerances {
            area_rel: self.area_rel,
            area_abs: self.area_abs,
            dist: self.dist,
            vertex_dist: self.vertex_dist,
            sample_fraction: self.sample_fraction,
            samples: self.samples,
            seed: self.sample_seed,
            hausdorff_budget: self.hausdorff_budget,
        }
    }

    /// The same tolerances as `penumbra check` flags.
    fn check_flags(&self) -> String {
        let mut s = format!(
            "--dist {} --area-rel {} --area-abs {}",
            self.dist, self.area_rel, self.area_abs
        );
        if let Some(v) = self.vertex_dist {
            s += &format!(" --vertex-dist {v}");
        }
        if let Some(v) = self.sample_fraction {
            s += &format!(" --sample-fraction {v}");
        }
        s += &format!(
            " --samples {} --seed {} --hausdorff-budget {}",
            self.samples, self.sample_seed, self.hausdorff_budget
        );
        s
    }
}

/// The arguments of `penumbra hunt`.
#[derive(Args, Clone, Debug)]
pub struct HuntArgs {
    /// The implementation to hunt: a shell command line (run by `sh -c`) in
    /// which `{scene}` is replaced by the path of a scene file
    /// (penumbra-scene/1; without `{scene}` the scene comes on standard
    /// input). It writes penumbra-shadows/1 to standard output, or to the
    /// path that replaces `{out}` when the command contains `{out}`. A
    /// non-zero exit, output that is not a shadows document and a run past
    /// --candidate-timeout are failures.
    #[arg(long, value_name = "CMD")]
    pub candidate: String,
    /// Draw scenes from this family (repeatable; `penumbra gen --list`
    /// lists them). Default: every family, in turn.
    #[arg(long = "family", value_name = "NAME", value_parser = parse_family)]
    pub families: Vec<Family>,
    /// Most generated scenes to judge.
    #[arg(long, value_name = "N", default_value_t = 1000)]
    pub cases: usize,
    /// Seed of the generated scenes (case k of a family is the k-th scene
    /// `penumbra gen FAMILY --seed S` writes).
    #[arg(long, value_name = "S", default_value_t = 1)]
    pub seed: u64,
    /// Time budget of the search in seconds (regressions included); no
    /// limit by default. The shrinking has its own budget.
    #[arg(long, value_name = "SECONDS")]
    pub time: Option<f64>,
    /// Candidate runs at once (default: the number of processors). The
    /// result does not depend on it.
    #[arg(long, value_name = "J")]
    pub jobs: Option<usize>,
    /// Stop a candidate run after this many seconds (its whole process
    /// group is killed) and count it as a `timeout` failure.
    #[arg(long, value_name = "SECONDS", default_value_t = 10.0)]
    pub candidate_timeout: f64,
    /// Time budget of the shrinking in seconds.
    #[arg(long, value_name = "SECONDS", default_value_t = 600.0)]
    pub shrink_time: f64,
    /// Most candidate runs while shrinking.
    #[arg(long, value_name = "N", default_value_t = 5000)]
    pub shrink_runs: usize,
    /// Write the failure here: minimal.scene.json, minimal.shadows.json
    /// (the candidate's output on it), minimal.stderr.txt,
    /// minimal.report.json (the check report), first.scene.json (the first
    /// failing scene), repro.sh (the one-line reproduction command) and
    /// summary.txt. Created if missing; nothing is written when no failure
    /// is found.
    #[arg(long, value_name = "DIR", default_value = "hunt-failure")]
    pub out: String,
    /// Replay the scenes of earlier hunts first: every `*.scene.json` file
    /// under DIR (subdirectories included, `first.scene.json` files left
    /// out), in path order; a failure found is also saved there as
    /// `hunt-KIND-HASH.scene.json`.
    #[arg(long, value_name = "DIR")]
    pub regressions: Option<String>,
    #[command(flatten)]
    pub tolerances: ToleranceArgs,
}

fn parse_family(name: &str) -> Result<Family, String> {
    Family::from_name(name)
        .ok_or_else(|| format!("unknown family {name:?}; `penumbra gen --list` lists them"))
}

/// Single-quotes `s` for `sh` unless it is made of safe characters only.
fn sh_quote(s: &str) -> String {
    let safe = !s.is_empty()
        && s.bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"/._-+=:,@%".contains(&b));
    if safe {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// The output of one candidate run.
struct RunOutput {
    /// `None`: stopped at the timeout.
    status: Option<std::process::ExitStatus>,
    /// What it wrote (standard output, or the `{out}` file).
    output: Option<String>,
    stderr: String,
    time: Duration,
}

/// The candidate as a process.
struct ProcessCandidate {
    cmd: String,
    timeout: Duration,
    work: PathBuf,
    counter: AtomicUsize,
}

impl ProcessCandidate {
    fn uses_out(&self) -> bool {
        self.cmd.contains("{out}")
    }

    /// The command line for a scene file and an output path.
    fn line(&self, scene: &Path, out: &Path) -> String {
        self.cmd
            .replace("{scene}", &sh_quote(&scene.to_string_lossy()))
            .replace("{out}", &sh_quote(&out.to_string_lossy()))
    }

    /// Runs the candidate on a scene written to a fresh file.
    fn run(&self, desc: &SceneDesc) -> Result<RunOutput, String> {
        let n = self.counter.fetch_add(1, Ordering::SeqCst);
        let dir = self.work.join(format!("run-{n}"));
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let scene = dir.join("scene.json");
        std::fs::write(&scene, format!("{}\n", to_pretty(&desc.to_json())))
            .map_err(|e| format!("{}: {e}", scene.display()))?;
        let result = self.run_file(&scene, &dir);
        let _ = std::fs::remove_dir_all(&dir);
        result
    }

    fn run_file(&self, scene: &Path, dir: &Path) -> Result<RunOutput, String> {
        let out = dir.join("out.json");
        let stdout = dir.join("stdout");
        let stderr = dir.join("stderr");
        let file = |p: &Path| File::create(p).map_err(|e| format!("{}: {e}", p.display()));
        let stdin = if self.cmd.contains("{scene}") {
            Stdio::null()
        } else {
            Stdio::from(File::open(scene).map_err(|e| format!("{}: {e}", scene.display()))?)
        };
        let start = Instant::now();
        let mut child = Command::new("sh")
            .arg("-c")
            .arg(self.line(scene, &out))
            .stdin(stdin)
            .stdout(file(&stdout)?)
            .stderr(file(&stderr)?)
            .process_group(0)
            .spawn()
            .map_err(|e| format!("cannot start sh: {e}"))?;
        let status = loop {
            match child.try_wait() {
                Ok(Some(s)) => break Some(s),
                Ok(None) if start.elapsed() >= self.timeout => {
                    // the whole group: the shell and whatever it started
                    let _ = Command::new("kill")
                        .args(["-KILL", "--", &format!("-{}", child.id())])
                        .stderr(Stdio::null())
                        .status();
                    let _ = child.kill();
                    let _ = child.wait();
                    break None;
                }
                Ok(None) => std::thread::sleep(Duration::from_millis(2)),
                Err(e) => return Err(format!("waiting for the candidate: {e}")),
            }
        };
        let time = start.elapsed();
        let read = |p: &Path| {
            std::fs::read(p)
                .ok()
                .map(|b| String::from_utf8_lossy(&b).into_owned())
        };
        Ok(RunOutput {
            status,
            output: read(if self.uses_out() { &out } else { &stdout }),
            stderr: read(&stderr).unwrap_or_default(),
            time,
        })
    }

    /// The verdict on a scene.
    fn judge(&self, desc: &SceneDesc, scene: &Scene<Rational>, tol: &Tolerances) -> Verdict {
        let run = match self.run(desc) {
            Ok(r) => r,
            Err(e) => return Verdict::Skip(e),
        };
        let with = |mut f: Failure| {
            f.output = run.output.clone();
            f.stderr = Some(run.stderr.clone());
            Verdict::Fail(Box::new(f))
        };
        let Some(status) = run.status else {
            return with(Failure::new(
                FailureKind::Timeout,
                format!("still running after {:.3} s", run.time.as_secs_f64()),
            ));
        };
        if !status.success() {
            let how = match (status.code(), status.signal()) {
                (Some(c), _) => format!("exit status {c}"),
                (None, Some(s)) => format!("killed by signal {s}"),
                _ => "abnormal exit".into(),
            };
            return with(Failure::new(
                FailureKind::Crash,
                format!("{how}{}", stderr_tail(&run.stderr)),
            ));
        }
        let Some(text) = run.output.clone() else {
            return with(Failure::new(
                FailureKind::NotDocument,
                "no output file was written at {out}",
            ));
        };
        match check_text(scene, &text, tol) {
            Err(e) => with(Failure::new(
                FailureKind::NotDocument,
                format!("not a penumbra-shadows/1 document: {e}"),
            )),
            Ok(report) => match verdict_of(report, Some(text)) {
                Verdict::Fail(mut f) => {
                    f.stderr = Some(run.stderr);
                    Verdict::Fail(f)
                }
                v => v,
            },
        }
    }
}

/// `: ` and the last line of a standard error text, when there is one.
fn stderr_tail(stderr: &str) -> String {
    stderr
        .lines()
        .rev()
        .find(|l| !l.trim().is_empty())
        .map(|l| {
            let l: String = l.chars().take(200).collect();
            format!(": {l}")
        })
        .unwrap_or_default()
}

/// The regression scenes under `dir`, in path order.
fn regressions(dir: &Path) -> Result<Vec<(String, SceneDesc)>, String> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), String> {
        let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        for e in entries {
            let p = e.map_err(|e| format!("{}: {e}", dir.display()))?.path();
            if p.is_dir() {
                walk(&p, out)?;
            } else {
                let name = p.file_name().unwrap_or_default().to_string_lossy();
                if name.ends_with(".scene.json") && name != "first.scene.json" {
                    out.push(p);
                }
            }
        }
        Ok(())
    }
    let mut paths = Vec::new();
    walk(dir, &mut paths)?;
    paths.sort();
    let mut out = Vec::new();
    for p in paths {
        let text = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
        let desc = parse_scene(&text).map_err(|e| format!("{}: {e}", p.display()))?;
        if let Err(problems) = Scene::from_desc(&desc) {
            let first = problems.first().map(|p| p.to_string()).unwrap_or_default();
            return Err(format!("{}: not a valid scene: {first}", p.display()));
        }
        out.push((p.display().to_string(), desc));
    }
    Ok(out)
}

fn seconds(name: &str, v: f64) -> Result<Duration, String> {
    if v.is_finite() && v > 0.0 {
        Ok(Duration::from_secs_f64(v))
    } else {
        Err(format!(
            "--{name} must be a positive number of seconds, got {v}"
        ))
    }
}

/// Runs `penumbra hunt`. Exit 1 when a failure was found, 0 when none was
/// found within the budget, 2 on unusable input.
pub fn run(args: &HuntArgs) -> ExitCode {
    match run_inner(args) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn run_inner(args: &HuntArgs) -> Result<ExitCode, String> {
    let tol = args.tolerances.tolerances();
    tol.validate()?;
    let timeout = seconds("candidate-timeout", args.candidate_timeout)?;
    let time = args.time.map(|t| seconds("time", t)).transpose()?;
    let shrink_time = seconds("shrink-time", args.shrink_time)?;
    if args.cases == 0 && args.regressions.is_none() {
        return Err("--cases 0 and no --regressions: nothing to run".into());
    }
    if args.jobs == Some(0) {
        return Err("--jobs must be at least 1".into());
    }
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let out_dir = PathBuf::from(&args.out);
    if out_dir.exists() && !out_dir.is_dir() {
        return Err(format!("{}: exists and is not a directory", args.out));
    }
    let regs = match &args.regressions {
        Some(d) => regressions(Path::new(d))?,
        None => Vec::new(),
    };
    let work = std::env::temp_dir().join(format!("penumbra-hunt-{}", std::process::id()));
    std::fs::create_dir_all(&work).map_err(|e| format!("{}: {e}", work.display()))?;
    let candidate = ProcessCandidate {
        cmd: args.candidate.clone(),
        timeout,
        work: work.clone(),
        counter: AtomicUsize::new(0),
    };
    let result = hunt_with(args, &candidate, &tol, &regs, time, shrink_time, jobs);
    let _ = std::fs::remove_dir_all(&work);
    result
}

fn hunt_with(
    args: &HuntArgs,
    candidate: &ProcessCandidate,
    tol: &Tolerances,
    regs: &[(String, SceneDesc)],
    time: Option<Duration>,
    shrink_time: Duration,
    jobs: usize,
) -> Result<ExitCode, String> {
    // A trivial scene first: a command that cannot run is unusable input.
    let trivial = Scene::from_json(penumbra::DEFAULT_SCENE)
        .map_err(|_| "internal: the default scene is invalid".to_string())?;
    let trivial_desc = parse_scene(penumbra::DEFAULT_SCENE).map_err(|e| e.to_string())?;
    let sanity = candidate.judge(&trivial_desc, &trivial, tol);
    if let Verdict::Skip(e) = &sanity {
        return Err(format!("the candidate cannot be run: {e}"));
    }
    if let Verdict::Fail(f) = sanity {
        if !matches!(f.kind(), FailureKind::Defect { .. }) {
            let mut msg = format!(
                "the candidate cannot run: on the default scene (`penumbra default-scene`) \
                 it failed with {} ({})",
                f.kind(),
                f.detail
            );
            if let Some(e) = f.stderr.as_deref().filter(|e| !e.trim().is_empty()) {
                msg += &format!("\nits standard error:\n{}", e.trim_end());
            }
            return Err(msg);
        }
    }
    let config = HuntConfig {
        families: if args.families.is_empty() {
            Family::ALL.to_vec()
        } else {
            args.families.clone()
        },
        cases: args.cases,
        seed: args.seed,
        time,
        jobs,
        shrink_time: Some(shrink_time),
        shrink_runs: args.shrink_runs,
    };
    eprintln!(
        "hunt: {} regression scene(s), then up to {} generated scenes of {} famil{} \
         (seed {}), {jobs} at a time",
        regs.len(),
        config.cases,
        config.families.len(),
        if config.families.len() == 1 {
            "y"
        } else {
            "ies"
        },
        config.seed
    );
    let judging = judging_tolerances(tol);
    let judge = |d: &SceneDesc, s: &Scene<Rational>| candidate.judge(d, s, &judging);
    let bars = Stages::default();
    match hunt(&config, regs, &judge, &bars) {
        HuntResult::NotFound {
            cases_run,
            skipped,
            time,
        } => {
            eprintln!(
                "hunt: no failure in {cases_run} scene(s) ({skipped} skipped) in {:.1} s",
                time.as_secs_f64()
            );
            Ok(ExitCode::SUCCESS)
        }
        HuntResult::Found(found) => {
            report_found(args, candidate, tol, &found)?;
            Ok(ExitCode::from(1))
        }
    }
}

/// Writes the failure's files and prints the defect and the reproduction
/// command.
fn report_found(
    args: &HuntArgs,
    candidate: &ProcessCandidate,
    tol: &Tolerances,
    found: &Found,
) -> Result<(), String> {
    let dir = PathBuf::from(&args.out);
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let dir = dir.canonicalize().unwrap_or(dir);
    let path = |name: &str| dir.join(name);
    let scene_text = |d: &SceneDesc| format!("{}\n", to_pretty(&d.to_json()));
    let minimal = path("minimal.scene.json");
    let shadows = path("minimal.shadows.json");
    let me = std::env::current_exe()
        .map(|p| p.display().to_string())
        .unwrap_or_else(|_| "penumbra".into());
    let mut f = found.minimal_failure.clone();
    // the saved output judged again with the sample points, when the hunt
    // judged without them
    if let (Some(_), Some(text)) = (&f.report, &f.output) {
        if let Ok(scene) = Scene::from_desc(&found.minimal) {
            if let Ok(r) = check_text(&scene, text, tol) {
                f.report = Some(r);
            }
        }
    }
    let f = &f;
    let cand_line = candidate.line(&minimal, &path("repro.shadows.json"));
    let run_cand = format!("sh -c {}", sh_quote(&cand_line));
    let repro = match &found.kind {
        FailureKind::Crash => run_cand.clone(),
        // `timeout` (GNU coreutils) exits with 124 when the limit is reached
        FailureKind::Timeout => format!("timeout {} {run_cand}", args.candidate_timeout),
        _ => {
            let produce = if candidate.uses_out() {
                run_cand.clone()
            } else {
                format!(
                    "{run_cand} > {}",
                    sh_quote(&path("repro.shadows.json").to_string_lossy())
                )
            };
            format!(
                "{produce} && {} check {} {} {}",
                sh_quote(&me),
                sh_quote(&minimal.to_string_lossy()),
                sh_quote(&path("repro.shadows.json").to_string_lossy()),
                args.tolerances.check_flags()
            )
        }
    };
    let first_size = SceneSize::of(&found.first.desc);
    let min_size = SceneSize::of(&found.minimal);
    let summary = format!(
        "defect: {kind}\n\
         detail: {detail}\n\
         first failing scene: {origin} (scene {index} of the search), {first_size}\n\
         minimal scene: {min_size}\n\
         search: {cases} scene(s) in {st:.2} s; shrinking: {runs} run(s) ({unused} of them \
         ahead and not needed), {steps} step(s) kept, {invalid} invalid scene(s) and \
         {foregone} without a pair skipped, \
         {sh:.2} s{cut}\n\
         shrinking by pass (runs/kept): {passes}\n\
         reproduce: {repro}\n",
        kind = found.kind,
        detail = f.detail,
        origin = found.first.origin,
        index = found.first.index + 1,
        cases = found.cases_run,
        st = found.search_time.as_secs_f64(),
        runs = found.shrink.runs,
        steps = found.shrink.steps,
        invalid = found.shrink.invalid,
        foregone = found.shrink.foregone,
        unused = found.shrink.unused,
        sh = found.shrink.time.as_secs_f64(),
        passes = found
            .shrink
            .passes
            .iter()
            .filter(|p| p.1 > 0)
            .map(|(n, r, k)| format!("{n} {r}/{k}"))
            .collect::<Vec<_>>()
            .join(", "),
        cut = if found.shrink.cut_short {
            " (cut short by its budget)"
        } else {
            ""
        },
    );
    let mut files: Vec<(PathBuf, String)> = vec![
        (path("first.scene.json"), scene_text(&found.first.desc)),
        (minimal.clone(), scene_text(&found.minimal)),
        (path("repro.sh"), format!("{repro}\n")),
        (path("summary.txt"), summary.clone()),
    ];
    files.push((shadows, f.output.clone().unwrap_or_default()));
    files.push((
        path("minimal.stderr.txt"),
        f.stderr.clone().unwrap_or_default(),
    ));
    if let Some(r) = &f.report {
        files.push((
            path("minimal.report.json"),
            format!("{}\n", to_pretty(&r.to_json())),
        ));
    } else {
        let _ = std::fs::remove_file(path("minimal.report.json"));
    }
    if let Some(reg) = &args.regressions {
        let text = scene_text(&found.minimal);
        let hash = text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
        });
        let kind: String = found
            .kind
            .name()
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
            .collect();
        files.push((
            Path::new(reg).join(format!("hunt-{kind}-{:016x}.scene.json", hash)),
            text,
        ));
    }
    for (p, text) in &files {
        std::fs::write(p, text).map_err(|e| format!("{}: {e}", p.display()))?;
    }
    if let Some(r) = &f.report {
        eprintln!("{}", r.summary().trim_end());
    }
    print!("{summary}");
    println!("files: {}", dir.display());
    Ok(())
}
