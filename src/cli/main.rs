//! The `penumbra` command line.

mod bench;
mod check_series;
mod commands;
mod gen;
mod plot;
mod progress;
mod regions_series;
mod whole;

/// The binary's allocator (docs/architecture.md, "Features"): exact runs
/// make and free millions of small blocks (big integers) on several
/// threads, which mimalloc serves faster than the system's allocator.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

use clap::{Parser, Subcommand, ValueEnum};
use penumbra::io::{output, report, svg};
use penumbra::kernel::{Rational, Scalar};
use penumbra::render::picture::Overlay;
use penumbra::{scene_shadows, Construction, PairOptions, Scene, SceneProblem};
use std::process::ExitCode;

/// Exact umbra and penumbra loops of convex polyhedra under a linear light.
///
/// Exit codes: 0 success; 1 `validate` found problems (bad JSON included),
/// `check` found a candidate out of tolerance, `hunt` found a failing scene,
/// `radiosity` did not converge;
/// 2 unusable input for the other commands (unreadable file, bad JSON,
/// invalid scene, bad arguments); 3 internal error.
#[derive(Parser)]
#[command(
    name = "penumbra",
    version,
    about,
    long_about = None,
    after_help = "Exit codes: 0 success; 1 `validate` found problems (bad JSON included), \
                  `check` found a candidate out of tolerance, `hunt` found a failing scene, \
                  `radiosity` did not converge; \
                  2 unusable input (unreadable file, bad JSON, invalid scene, bad arguments); \
                  3 internal error."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the umbra and penumbra loops of every (receiver, occluder) pair
    /// as penumbra-shadows/1 JSON (docs/formats.md).
    Shadow {
        /// Scene file (penumbra-scene/1). Without it, the embedded default
        /// scene is used: a box resting on a floor and a box floating above it.
        scene: Option<String>,
        /// Also draw each receiver with its loops into this SVG file (then
        /// every pair is held until the end; without it the pairs are
        /// written a chunk at a time and memory does not grow with them).
        #[arg(long, value_name = "FILE")]
        svg: Option<String>,
        /// Write the JSON to this file instead of standard output. The file
        /// appears whole or not at all; standard output is written as the
        /// pairs come, so an internal error (exit code 3) part way leaves a
        /// truncated document there.
        #[arg(short, long, value_name = "FILE")]
        output: Option<String>,
        /// Construction of the loops from the projected contours C1', C2'.
        #[arg(long, value_enum, default_value_t = ConstructionArg::Hull)]
        construction: ConstructionArg,
        /// Number kernel: `filtered` (exact answers, floating-point intervals
        /// with exact fallback), `exact` (rationals throughout) or `f64` (plain
        /// binary64, no guarantees).
        #[arg(long, value_enum, default_value_t = KernelArg::Filtered)]
        kernel: KernelArg,
    },
    /// Check a scene and report every problem found, each with the JSON path
    /// of the object at fault.
    Validate {
        /// Scene file (penumbra-scene/1).
        scene: String,
    },
    /// Print the shadow volumes U(Q1), U(Q2) and the penumbra volume of every
    /// occluder as tagged half-spaces (JSON, penumbra-volumes/1).
    Volumes {
        /// Scene file; the embedded default scene without it.
        scene: Option<String>,
    },
    /// Classify points as lit, penumbra or umbra, per occluder and combined,
    /// with the exact hidden and visible parts of the light (JSON,
    /// penumbra-classification/1).
    ///
    /// Points on a receiver (`--grid`) also lose the part of the light behind
    /// the receiver's plane. The combined class comes from the union of the
    /// hidden intervals: two occluders can hide the whole light where neither
    /// does alone, so the combined umbra is not the union of the umbrae.
    #[command(group(clap::ArgGroup::new("input").required(true).args(["points", "grid"])))]
    Classify {
        /// Scene file; the embedded default scene without it.
        scene: Option<String>,
        /// A JSON file with the points: `[[x, y, z], ...]` or `{"points": [...]}`.
        #[arg(long, value_name = "FILE")]
        points: Option<String>,
        /// An N x N grid of cell centres over each receiver's bounding box in
        /// its chart, keeping the points inside the receiver.
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=2000))]
        grid: Option<u32>,
        /// Write the JSON to this file instead of standard output.
        #[arg(short, long, value_name = "FILE")]
        output: Option<String>,
    },
    /// The combined regions of all occluders on each receiver: the exact
    /// partition into lit, penumbra and umbra, bounded by segments and conic
    /// arcs, as penumbra-regions/1 JSON (docs/formats.md, docs/regions.md);
    /// with `--locate`, the class of each point by point location in them
    /// (penumbra-locate/1).
    Regions {
        /// Scene file; the embedded default scene without it.
        scene: Option<String>,
        /// Only this receiver.
        #[arg(long, value_name = "NAME")]
        receiver: Option<String>,
        /// Also draw the regions into this SVG file.
        #[arg(long, value_name = "FILE")]
        svg: Option<String>,
        /// Locate the points of this JSON file (`[[x, y, z], ...]`).
        #[arg(long, value_name = "POINTS")]
        locate: Option<String>,
        /// Write the JSON to this file instead of standard output.
        #[arg(short, long, value_name = "FILE")]
        output: Option<String>,
    },
    /// Direct illuminance from the linear light at points: exact visible
    /// parts of the light, then the closed-form integral over them (JSON,
    /// penumbra-illuminance/1). The light's `intensity` and `distribution`
    /// (lambertian: a diffuse tube, intensity ~ sin of the angle to its axis;
    /// isotropic) come from the scene.
    ///
    /// A point on a receiver is oriented by it and loses the light behind
    /// its plane; other points need `--normal`.
    #[command(group(clap::ArgGroup::new("input").required(true).args(["points", "grid"])))]
    Illuminance {
        /// Scene file; the embedded default scene without it.
        scene: Option<String>,
        /// A JSON file with the points: `[[x, y, z], ...]` or `{"points": [...]}`.
        #[arg(long, value_name = "FILE")]
        points: Option<String>,
        /// An N x N grid of cell centres over each receiver (as `classify`).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=2000))]
        grid: Option<u32>,
        /// Unit normal `X,Y,Z` for points that lie on no receiver.
        #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
        normal: Option<String>,
        /// Write the JSON to this file instead of standard output.
        #[arg(short, long, value_name = "FILE")]
        output: Option<String>,
    },
    /// Interreflection (Nishita-Nakamae): mesh every receiver and occluder
    /// face into subfaces of size H, decide the shadow functions between
    /// corner points exactly, and solve for the radiosity of every corner
    /// point (JSON, penumbra-radiosity/1, with the energy bookkeeping).
    /// Exit 1 when the sweeps do not converge.
    Radiosity {
        /// Scene file; the embedded default scene without it.
        scene: Option<String>,
        /// Subface size.
        #[arg(long, value_name = "H", allow_negative_numbers = true)]
        size: f64,
        /// Mesh receivers adaptively: shadow loops as constraint edges,
        /// penumbrae refined to this size.
        #[arg(long, value_name = "H2", allow_negative_numbers = true)]
        refine: Option<f64>,
        /// Stop when a sweep changes no radiosity by more than this times the
        /// largest radiosity.
        #[arg(long, default_value_t = 1e-9, allow_negative_numbers = true)]
        tolerance: f64,
        /// Largest number of Gauss-Seidel sweeps.
        #[arg(long, default_value_t = 10_000)]
        max_iterations: usize,
        /// Write the JSON to this file instead of standard output.
        #[arg(short, long, value_name = "FILE")]
        output: Option<String>,
    },
    /// The form factor between two faces (seed Eq. 9.1 summed over corner
    /// points, exact shadow functions), both ways (JSON,
    /// penumbra-form-factor/1). A face is a receiver's name or
    /// `OCCLUDER/INDEX` for an occluder's face.
    FormFactor {
        /// Scene file.
        scene: String,
        /// The face the factor is from.
        face_a: String,
        /// The face the factor is to.
        face_b: String,
        /// Subface size.
        #[arg(long, value_name = "H", allow_negative_numbers = true)]
        size: f64,
        /// Write the JSON to this file instead of standard output.
        #[arg(short, long, value_name = "FILE")]
        output: Option<String>,
    },
    /// Render the scene to a PNG: perspective camera (the scene's `camera`,
    /// or a default framing every object), z-buffer hidden-surface removal,
    /// each visible pixel shaded with the exact direct illuminance (closed
    /// form over the visible parts of the light) times reflectance / pi,
    /// plus interpolated interreflection with `--interreflection H`.
    Render {
        /// Scene file; the embedded default scene without it.
        scene: Option<String>,
        /// Output PNG file.
        #[arg(short, long, value_name = "FILE")]
        output: String,
        /// Image width in pixels (overrides the camera's).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=8192))]
        width: Option<u32>,
        /// Image height in pixels (overrides the camera's).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=8192))]
        height: Option<u32>,
        /// Draw the exact umbra (red) and penumbra (yellow) loops over the
        /// receivers.
        #[arg(long)]
        overlay: bool,
        /// With --overlay: draw the combined regions of all occluders
        /// (`penumbra regions`: the umbra's boundary red, the penumbra's
        /// yellow) instead of each pair's loops.
        #[arg(long, requires = "overlay")]
        regions: bool,
        /// Add interreflection from a radiosity solve with subfaces of size H.
        #[arg(long, value_name = "H", allow_negative_numbers = true)]
        interreflection: Option<f64>,
        /// Tone-mapping exposure (default: automatic, see docs/pictures.md).
        #[arg(long, allow_negative_numbers = true)]
        exposure: Option<f64>,
    },
    /// A false-colour illuminance map of one receiver seen from its lit side,
    /// with a colour bar and the exact loops drawn on top (PNG; `--svg` also
    /// writes the loops as vectors over the PNG).
    Map {
        /// Scene file.
        scene: String,
        /// The receiver's name.
        receiver: String,
        /// Output PNG file.
        #[arg(short, long, value_name = "FILE")]
        output: String,
        /// Also write an SVG with the loops.
        #[arg(long, value_name = "FILE")]
        svg: Option<String>,
        /// Image width in pixels.
        #[arg(long, default_value_t = 800, value_parser = clap::value_parser!(u32).range(64..=8192))]
        width: u32,
        /// Image height in pixels.
        #[arg(long, default_value_t = 600, value_parser = clap::value_parser!(u32).range(64..=8192))]
        height: u32,
        /// Add interreflection from a radiosity solve with subfaces of size H.
        #[arg(long, value_name = "H", allow_negative_numbers = true)]
        interreflection: Option<f64>,
    },
    /// Regenerate the interreflection accuracy report (docs/interreflection.md
    /// and its plots): form factors against closed-form configuration
    /// factors, direct illuminance against quadrature and Monte Carlo.
    Accuracy {
        /// Write the Markdown report to this file (plots next to it).
        #[arg(long, value_name = "FILE")]
        report: Option<String>,
        /// A short run (CI smoke test).
        #[arg(long)]
        quick: bool,
    },
    /// Write a corpus of hard scenes with their exact expected shadows: for
    /// each scene FAMILY-NNNN.scene.json and FAMILY-NNNN.shadows.json.
    Gen {
        /// Family name (see `--list`), or `all`.
        family: Option<String>,
        /// List the families, one line each.
        #[arg(long)]
        list: bool,
        /// Scenes per family.
        #[arg(long, default_value_t = 10)]
        count: usize,
        /// Seed (the corpus is the same for the same seed on every machine).
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Output directory.
        #[arg(long, value_name = "DIR", default_value = "corpus")]
        out: String,
        /// Write only part K of N of the corpus (the scenes of index i in
        /// the order of `all`, families in `--list` order, with
        /// i % N == K - 1); the N parts together are the whole corpus.
        #[arg(long, value_name = "K/N", value_parser = parse_shard)]
        shard: Option<penumbra::oracle::corpus::Shard>,
    },
    /// Judge another implementation's shadows (penumbra-shadows/1, plain
    /// numbers allowed) against the exact ones: case agreement, loop validity,
    /// exact symmetric-difference area, certified Hausdorff distance, vertex
    /// deviation, sampled misclassification (docs/oracle.md). With two
    /// directories, checks a corpus (`penumbra gen`): a per-family table and
    /// the failures by scene and pair.
    ///
    /// The human summary goes to standard error (its last line is the
    /// verdict); standard output only carries `--report -` or `--junit -`.
    /// Tolerances are binary64 values compared exactly; `inf` means no limit.
    /// Exit codes: 0 within tolerance; 1 some pair or document is not (a NaN,
    /// infinite or out-of-range candidate coordinate included); 2 unusable
    /// input (unreadable file, not JSON, not the expected format, invalid
    /// scene, an empty corpus or a scene without candidate, a bad tolerance
    /// or output path); 3 internal error.
    Check {
        /// Scene file (`-`: standard input), or a corpus directory of
        /// FAMILY-NNNN.scene.json.
        scene: String,
        /// Candidate shadows (`-`: standard input, not both), or a directory
        /// of FAMILY-NNNN.shadows.json.
        candidate: String,
        /// Largest relative symmetric-difference area.
        #[arg(long, default_value_t = 1e-9, allow_negative_numbers = true)]
        area_rel: f64,
        /// Largest absolute symmetric-difference area.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        area_abs: f64,
        /// Largest Hausdorff distance (also the off-plane limit).
        #[arg(long, default_value_t = 1e-9, allow_negative_numbers = true)]
        dist: f64,
        /// Largest vertex deviation (not judged unless given).
        #[arg(long, allow_negative_numbers = true)]
        vertex_dist: Option<f64>,
        /// Largest fraction of misclassified samples (not judged unless given).
        #[arg(long, allow_negative_numbers = true)]
        sample_fraction: Option<f64>,
        /// Sampled points per receiver.
        #[arg(long, default_value_t = 1000)]
        samples: usize,
        /// Seed of the samples.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Work limit of the Hausdorff branch and bound for non-convex candidates.
        #[arg(long, default_value_t = 2000)]
        hausdorff_budget: usize,
        /// Write the JSON report to this file (`-`: standard output):
        /// penumbra-check/1 for one scene, penumbra-check-corpus/1 for a
        /// corpus.
        #[arg(long, value_name = "FILE")]
        report: Option<String>,
        /// Write a JUnit XML report to this file (`-`: standard output), one
        /// test case per pair.
        #[arg(long, value_name = "FILE")]
        junit: Option<String>,
        /// Print only the last summary line (and errors) on standard error.
        #[arg(long)]
        quiet: bool,
        /// Check only part K of N of a corpus (the scenes of sorted index i
        /// with i % N == K - 1).
        #[arg(long, value_name = "K/N", value_parser = parse_shard)]
        shard: Option<penumbra::oracle::corpus::Shard>,
    },
    /// Hunt for a scene on which another implementation is wrong: run the
    /// candidate command on generated scenes of the named families, judge
    /// each answer as `check` does, and on the first failure shrink the
    /// scene while the candidate keeps failing with the same kind of defect
    /// (docs/hunt.md). Writes the minimal scene, the candidate's output on
    /// it, the check report and a reproduction command to --out, and prints
    /// the defect and that command. Exit codes: 0 no failure within the
    /// budget; 1 a failure was found; 2 unusable input (a candidate that
    /// cannot run on the default scene, a bad option or regression scene).
    Hunt(commands::hunt::HuntArgs),
    /// Measure speed against error of the three kernels (f64, filtered,
    /// exact) on sphere hulls of growing size, growing occluder counts and the
    /// hard families, then the whole runs, the check series and the regions
    /// series; with `--report FILE`, write the markdown report (and an SVG
    /// plot beside it), as docs/speed-vs-error.md was made. With `--only
    /// SECTION`, run that section alone and print its markdown.
    Bench {
        /// Write the markdown report here.
        #[arg(long, value_name = "FILE")]
        report: Option<String>,
        /// Small sizes and few repeats (a smoke run of about a minute).
        #[arg(long)]
        quick: bool,
        /// Seed of the generated workloads.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Run only this section (with the sizes of the full run, or of
        /// `--quick`) and print its markdown, as the report has it, on
        /// standard output; exit code 3 if it failed.
        #[arg(long, value_name = "SECTION", value_enum, conflicts_with = "report")]
        only: Option<bench::Section>,
        /// The same as `--only check` (kept for old scripts).
        #[arg(long, hide = true, conflicts_with_all = ["report", "only"])]
        check_only: bool,
    },
    /// Print the embedded default scene.
    DefaultScene,
}

#[derive(Clone, Copy, ValueEnum)]
enum ConstructionArg {
    /// Convex hull of C1' and C2' (penumbra) and their intersection (umbra).
    Hull,
    /// The seed's P_L / P_R strings.
    Strings,
    /// The shadow volumes traced on the receiver plane, for every pair.
    Volumes,
}

#[derive(Clone, Copy, ValueEnum)]
enum KernelArg {
    /// Certified floating-point intervals, exact rationals when undecided.
    Filtered,
    /// Exact rationals.
    Exact,
    /// Plain binary64.
    F64,
}

fn read_scene(path: Option<&str>) -> Result<String, String> {
    match path {
        None => Ok(penumbra::DEFAULT_SCENE.to_string()),
        Some("-") => {
            let mut s = String::new();
            std::io::Read::read_to_string(&mut std::io::stdin(), &mut s)
                .map_err(|e| format!("standard input: {e}"))?;
            Ok(s)
        }
        Some(p) => std::fs::read_to_string(p).map_err(|e| format!("{p}: {e}")),
    }
}

fn report_problems(file: &str, problems: &[SceneProblem]) {
    for p in problems {
        eprintln!("error: {file}: {p}");
    }
}

fn write_out(path: Option<&str>, text: &str) -> Result<(), String> {
    match path {
        None => {
            println!("{text}");
            Ok(())
        }
        Some(p) => std::fs::write(p, format!("{text}\n")).map_err(|e| format!("{p}: {e}")),
    }
}

/// Pairs computed and written per chunk by the streamed `shadow` output.
const SHADOW_CHUNK: usize = 1024;

/// What stops a streamed `shadow` or `classify` run.
enum StreamError {
    Shadow(penumbra::ShadowError),
    /// A point that could not be classified.
    Classify(String),
    Output(String),
}

impl From<penumbra::ShadowError> for StreamError {
    fn from(e: penumbra::ShadowError) -> Self {
        StreamError::Shadow(e)
    }
}

impl StreamError {
    /// Reports the error on standard error: exit code 3 for a failed
    /// computation, 2 for an output that could not be written.
    fn exit(self) -> ExitCode {
        let (message, code) = match self {
            StreamError::Shadow(e) => (e.to_string(), 3),
            StreamError::Classify(e) => (e, 3),
            StreamError::Output(e) => (e, 2),
        };
        eprintln!("error: {message}");
        ExitCode::from(code)
    }
}

impl From<String> for StreamError {
    fn from(e: String) -> Self {
        StreamError::Output(e)
    }
}

/// `shadow` without a picture: the pairs are computed a chunk at a time and
/// each chunk is written and dropped, so memory does not grow with the
/// pairs already written. The bytes are those of `output::shadows_text`.
fn stream_shadow<N: Scalar>(scene: &Scene<N>, construction: Construction, out: &str) -> ExitCode {
    let result = penumbra::io::files::write_streamed(out, |w| {
        let io = |e: std::io::Error| StreamError::Output(format!("{}: {e}", shown(out)));
        let mut doc = output::ShadowsWriter::begin(w, N::NAME).map_err(io)?;
        // each pair's text is made (and the pair freed) on the thread that
        // computed it
        penumbra::scene_shadows_mapped(
            scene,
            PairOptions::loops(construction),
            SHADOW_CHUNK,
            |p| output::pair_text(scene, &p),
            |texts| doc.texts(&texts).map_err(io),
        )?;
        doc.finish().and_then(|w| w.write_all(b"\n")).map_err(io)
    });
    result.map_or_else(StreamError::exit, |()| ExitCode::SUCCESS)
}

/// An output path as messages name it.
fn shown(path: &str) -> &str {
    if path == "-" {
        "standard output"
    } else {
        path
    }
}

/// [`run_shadow`] as the command's last work: the scene is not freed
/// afterwards (the process ends, see the `shadow` command).
fn run_shadow_last<N: Scalar>(
    scene: Scene<N>,
    construction: Construction,
    svg_path: Option<&str>,
    out: Option<&str>,
) -> ExitCode {
    let code = run_shadow(&scene, construction, svg_path, out);
    std::mem::forget(scene);
    code
}

fn run_shadow<N: Scalar>(
    scene: &Scene<N>,
    construction: Construction,
    svg_path: Option<&str>,
    out: Option<&str>,
) -> ExitCode {
    if svg_path.is_none() {
        return stream_shadow(scene, construction, out.unwrap_or("-"));
    }
    let pairs = match scene_shadows(scene, PairOptions::loops(construction)) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(3);
        }
    };
    let text = format!("{}\n", output::shadows_text(scene, &pairs, N::NAME));
    let picture = svg_path.map(|_| svg::render(scene, &pairs));
    let mut files: Vec<(&str, &[u8])> = vec![(out.unwrap_or("-"), text.as_bytes())];
    if let (Some(p), Some(svg)) = (svg_path, &picture) {
        files.push((p, svg.as_bytes()));
    }
    match penumbra::io::files::write_all(&files) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn parse_shard(text: &str) -> Result<penumbra::oracle::corpus::Shard, String> {
    penumbra::oracle::corpus::Shard::parse(text)
}

fn run_gen(
    family: Option<&str>,
    list: bool,
    count: usize,
    seed: u64,
    out: &str,
    shard: Option<penumbra::oracle::corpus::Shard>,
) -> ExitCode {
    match (list, family) {
        (true, _) => gen::list(),
        (false, Some(f)) => gen::run(f, count, seed, out, shard),
        (false, None) => {
            eprintln!("error: name a family (or `all`), or pass --list");
            ExitCode::from(2)
        }
    }
}

/// Reads and validates a scene, reporting problems on stderr.
fn load(path: Option<&str>) -> Result<Scene<Rational>, ExitCode> {
    let name = path.unwrap_or("<default scene>");
    let text = read_scene(path).map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::from(2)
    })?;
    Scene::from_json(&text).map_err(|problems| {
        report_problems(name, &problems);
        ExitCode::from(2)
    })
}

fn print_json(doc: &serde_json::Value, out: Option<&str>) -> ExitCode {
    let text = penumbra::io::pretty::to_pretty(doc);
    match write_out(out, &text) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn run_volumes(scene: &Scene<Rational>) -> ExitCode {
    let mut occ = Vec::new();
    for (i, o) in scene.occluders.iter().enumerate() {
        let view = match penumbra::occluder_view(i, &o.polyhedron, &scene.light) {
            Ok(v) => v,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(3);
            }
        };
        occ.push(serde_json::json!({
            "name": o.name,
            "silhouette_q1": view.sil1.loop_vertices,
            "silhouette_q2": view.sil2.loop_vertices,
            "tangency": report::tangency_json(view.tangency.as_ref()),
            "u1": report::planes_json(&view.volumes.u1),
            "u2": report::planes_json(&view.volumes.u2),
            "penumbra": report::planes_json(&view.volumes.penumbra),
        }));
    }
    let doc = serde_json::json!({
        "format": report::VOLUMES_FORMAT,
        "light": { "q1": report::point_json(&scene.light.q1), "q2": report::point_json(&scene.light.q2) },
        "inside": "a point p is inside a volume when normal . p <= offset for every plane; the umbra volume is u1 and u2 together",
        "occluders": occ,
    });
    print_json(&doc, None)
}

/// Reads a point list file (`--points`), reporting problems on stderr.
fn read_points(path: &str) -> Result<Vec<penumbra::kernel::Point3<Rational>>, ExitCode> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        eprintln!("error: {path}: {e}");
        ExitCode::from(2)
    })?;
    let list = penumbra::io::scene::parse_point_list(&text).map_err(|e| {
        eprintln!("error: {path}: {e}");
        ExitCode::from(2)
    })?;
    Ok(list
        .into_iter()
        .map(|[x, y, z]| penumbra::kernel::Point3::new(x, y, z))
        .collect())
}

fn run_classify(
    scene: &Scene<Rational>,
    points: Option<&str>,
    grid: Option<u32>,
    out: Option<&str>,
) -> ExitCode {
    use penumbra::kernel::Point3;
    // (point, receiver index)
    let mut todo: Vec<(Point3<Rational>, Option<usize>)> = Vec::new();
    if let Some(path) = points {
        match read_points(path) {
            Ok(pts) => todo.extend(pts.into_iter().map(|p| {
                let on = commands::light::receiver_of(scene, &p);
                (p, on)
            })),
            Err(code) => return code,
        }
    }
    if let Some(n) = grid {
        for (ri, rec) in scene.receivers.iter().enumerate() {
            for c in commands::light::grid_points(&rec.polygon, n) {
                todo.push((rec.chart.lift(&c), Some(ri)));
            }
        }
    }
    // Lit pairs on certified probes, every other pair on the filtered kernel
    // (exact signs at floating-point speed); the intervals are written as
    // their exact values (src/shadow/classify.rs).
    let classifier = penumbra::shadow::PointClassifier::new(scene);
    let names: Vec<String> = scene.occluders.iter().map(|o| o.name.clone()).collect();
    let total = todo.len();
    let progress = total >= 20_000 && std::io::IsTerminal::is_terminal(&std::io::stderr());
    let done = std::sync::atomic::AtomicUsize::new(0);
    // One row per point, in parallel (each point is independent); the rows
    // keep the order of the points.
    let classify_one = |(p, ri): &(penumbra::kernel::Point3<Rational>, Option<usize>)| -> Result<serde_json::Value, String> {
        if progress {
            let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            if k % (total / 20).max(1) == 0 {
                eprint!("\rclassify: {k}/{total} points");
            }
        }
        let c = classifier.classify(p, *ri).map_err(|e| e.to_string())?;
        let mut row_names = names.clone();
        if c.back_side {
            row_names.push("(receiver back side)".to_string());
        }
        let rname = ri.map(|r| scene.receivers[r].name.as_str());
        Ok(report::classified_point_json(p, rname, &row_names, &c.direct, &c.shadow))
    };
    // The rows are computed and written a chunk at a time, so memory does
    // not grow with the rows already written; the bytes are those of the
    // whole document pretty-printed.
    use penumbra::io::pretty::{to_pretty_at, ListWriter};
    use rayon::prelude::*;
    let path = out.unwrap_or("-");
    let result = penumbra::io::files::write_streamed(path, |w| {
        let io = |e: std::io::Error| StreamError::Output(format!("{}: {e}", shown(path)));
        let fields = [("format", &serde_json::json!(report::CLASSIFY_FORMAT))];
        let mut doc = ListWriter::begin(w, &fields, "points").map_err(io)?;
        for chunk in todo.chunks(CLASSIFY_CHUNK) {
            let rows: Result<Vec<String>, String> = chunk
                .par_iter()
                .map(|t| classify_one(t).map(|row| to_pretty_at(&row, 2)))
                .collect();
            doc.items(&rows.map_err(StreamError::Classify)?)
                .map_err(io)?;
        }
        doc.finish().and_then(|w| w.write_all(b"\n")).map_err(io)
    });
    if progress {
        eprintln!("\rclassify: {total}/{total} points");
    }
    result.map_or_else(StreamError::exit, |()| ExitCode::SUCCESS)
}

/// Points classified and written per chunk by `classify`.
const CLASSIFY_CHUNK: usize = 4096;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    match cli.command {
        Command::Illuminance {
            scene,
            points,
            grid,
            normal,
            output,
        } => commands::light::run_illuminance(
            scene.as_deref(),
            points.as_deref(),
            grid,
            normal.as_deref(),
            output.as_deref(),
        ),
        Command::Radiosity {
            scene,
            size,
            refine,
            tolerance,
            max_iterations,
            output,
        } => commands::light::run_radiosity(
            scene.as_deref(),
            size,
            refine,
            tolerance,
            max_iterations,
            output.as_deref(),
        ),
        Command::FormFactor {
            scene,
            face_a,
            face_b,
            size,
            output,
        } => commands::light::run_form_factor(
            Some(&scene),
            &face_a,
            &face_b,
            size,
            output.as_deref(),
        ),
        Command::Render {
            scene,
            output,
            width,
            height,
            overlay,
            regions,
            interreflection,
            exposure,
        } => commands::picture::run_render(&commands::picture::RenderArgs {
            scene: scene.as_deref(),
            output: &output,
            width,
            height,
            overlay: match (overlay, regions) {
                (false, _) => Overlay::None,
                (true, false) => Overlay::Loops,
                (true, true) => Overlay::Regions,
            },
            interreflection,
            exposure,
        }),
        Command::Map {
            scene,
            receiver,
            output,
            svg,
            width,
            height,
            interreflection,
        } => commands::picture::run_map(&commands::picture::MapArgs {
            scene: &scene,
            receiver: &receiver,
            output: &output,
            svg: svg.as_deref(),
            width,
            height,
            interreflection,
        }),
        Command::Accuracy { report, quick } => {
            commands::accuracy::run_accuracy(report.as_deref(), quick)
        }
        Command::DefaultScene => {
            print!("{}", penumbra::DEFAULT_SCENE);
            ExitCode::SUCCESS
        }
        Command::Validate { scene } => {
            let text = match read_scene(Some(&scene)) {
                Ok(t) => t,
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            };
            match Scene::from_json(&text) {
                Ok(s) => {
                    println!(
                        "{scene}: valid ({} occluders, {} receivers)",
                        s.occluders.len(),
                        s.receivers.len()
                    );
                    // not freed: the process ends here (see `shadow`)
                    std::mem::forget(s);
                    ExitCode::SUCCESS
                }
                Err(problems) => {
                    report_problems(&scene, &problems);
                    eprintln!("{scene}: {} problem(s)", problems.len());
                    ExitCode::from(1)
                }
            }
        }
        Command::Gen {
            family,
            list,
            count,
            seed,
            out,
            shard,
        } => run_gen(family.as_deref(), list, count, seed, &out, shard),
        Command::Check {
            scene,
            candidate,
            area_rel,
            area_abs,
            dist,
            vertex_dist,
            sample_fraction,
            samples,
            seed,
            hausdorff_budget,
            report,
            junit,
            quiet,
            shard,
        } => {
            let tol = penumbra::oracle::Tolerances {
                area_rel,
                area_abs,
                dist,
                vertex_dist,
                sample_fraction,
                hausdorff_budget,
                samples,
                seed,
            };
            let outputs = penumbra::oracle::cli::CheckOutputs {
                report: report.as_deref(),
                junit: junit.as_deref(),
                quiet,
                shard,
            };
            penumbra::oracle::cli::run_check(&scene, &candidate, &tol, &outputs)
        }
        Command::Hunt(args) => commands::hunt::run(&args),
        Command::Bench {
            report,
            quick,
            seed,
            only,
            check_only,
        } => match only.or(check_only.then_some(bench::Section::Check)) {
            Some(section) => bench::run_section(section, quick, seed),
            None => bench::run(report.as_deref(), quick, seed),
        },
        Command::Volumes { scene } => match load(scene.as_deref()) {
            Ok(s) => run_volumes(&s),
            Err(code) => code,
        },
        Command::Regions {
            scene,
            receiver,
            svg,
            locate,
            output,
        } => {
            let s = match load(scene.as_deref()) {
                Ok(s) => s,
                Err(code) => return code,
            };
            let points = match locate.as_deref().map(read_points).transpose() {
                Ok(p) => p,
                Err(code) => return code,
            };
            match commands::regions::run(
                &s,
                receiver.as_deref(),
                svg.as_deref(),
                points,
                output.as_deref(),
            ) {
                Ok(doc) => print_json(&doc, output.as_deref()),
                Err(code) => code,
            }
        }
        Command::Classify {
            scene,
            points,
            grid,
            output,
        } => match load(scene.as_deref()) {
            Ok(s) => run_classify(&s, points.as_deref(), grid, output.as_deref()),
            Err(code) => code,
        },
        Command::Shadow {
            scene,
            svg,
            output,
            construction,
            kernel,
        } => {
            let name = scene.clone().unwrap_or_else(|| "<default scene>".into());
            let outputs: Vec<&str> = output
                .iter()
                .chain(svg.iter())
                .map(|s| s.as_str())
                .collect();
            if let Err(e) = penumbra::io::files::check_output_paths(&outputs) {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
            let text = match read_scene(scene.as_deref()) {
                Ok(t) => t,
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            };
            let exact: Scene<Rational> = match Scene::from_json(&text) {
                Ok(s) => s,
                Err(problems) => {
                    report_problems(&name, &problems);
                    return ExitCode::from(2);
                }
            };
            drop(text);
            let construction = match construction {
                ConstructionArg::Hull => Construction::HullIntersection,
                ConstructionArg::Strings => Construction::Strings,
                ConstructionArg::Volumes => Construction::Volumes,
            };
            // Neither the exact scene (once converted) nor the scene the run
            // used is freed: the process ends with the command, and their
            // memory goes back to the system at once instead of a few
            // million allocations being freed one by one (a quarter of a
            // second on 100,000 occluders; freeing the exact scene on a
            // thread of its own during the pairs made that thread contend
            // with the pairs' for the allocator's locks, since intake
            // allocates on the rayon pool: docs/large-scenes.md).
            let (svg, output) = (svg.as_deref(), output.as_deref());
            match kernel {
                KernelArg::Exact => run_shadow_last(exact, construction, svg, output),
                KernelArg::Filtered => {
                    let fast = exact.convert::<penumbra::kernel::Filtered>();
                    std::mem::forget(exact);
                    run_shadow_last(fast, construction, svg, output)
                }
                KernelArg::F64 => {
                    let fast = exact.convert::<f64>();
                    std::mem::forget(exact);
                    run_shadow_last(fast, construction, svg, output)
                }
            }
        }
    }
}
