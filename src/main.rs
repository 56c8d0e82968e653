//! The `penumbra` command line.

use clap::{Parser, Subcommand, ValueEnum};
use penumbra::io::{output, svg};
use penumbra::kernel::{Rational, Scalar};
use penumbra::{scene_shadows, Construction, Scene, SceneProblem};
use std::process::ExitCode;

/// Exact umbra and penumbra loops of convex polyhedra under a linear light.
///
/// Exit codes: 0 success; 1 `validate` found problems (bad JSON included);
/// 2 unusable input for the other commands (unreadable file, bad JSON,
/// invalid scene, bad arguments); 3 internal error.
#[derive(Parser)]
#[command(name = "penumbra", version, about, long_about = None)]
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
        /// Also draw each receiver with its loops into this SVG file.
        #[arg(long, value_name = "FILE")]
        svg: Option<String>,
        /// Write the JSON to this file instead of standard output.
        #[arg(short, long, value_name = "FILE")]
        output: Option<String>,
        /// Construction of the loops from the projected contours C1', C2'.
        #[arg(long, value_enum, default_value_t = ConstructionArg::Hull)]
        construction: ConstructionArg,
        /// Number kernel: `exact` (rationals, every predicate exact) or `f64`
        /// (plain binary64, no guarantees).
        #[arg(long, value_enum, default_value_t = KernelArg::Exact)]
        kernel: KernelArg,
    },
    /// Check a scene and report every problem found, each with the JSON path
    /// of the object at fault.
    Validate {
        /// Scene file (penumbra-scene/1).
        scene: String,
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
}

#[derive(Clone, Copy, ValueEnum)]
enum KernelArg {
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

fn run_shadow<N: Scalar>(
    scene: &Scene<N>,
    construction: Construction,
    svg_path: Option<&str>,
    out: Option<&str>,
) -> ExitCode {
    let pairs = match scene_shadows(scene, construction) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(3);
        }
    };
    let doc = output::shadows_json(scene, &pairs, N::NAME);
    let text = match serde_json::to_string_pretty(&doc) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: cannot write JSON: {e}");
            return ExitCode::from(3);
        }
    };
    if let Err(e) = write_out(out, &text) {
        eprintln!("error: {e}");
        return ExitCode::from(2);
    }
    if let Some(p) = svg_path {
        if let Err(e) = std::fs::write(p, svg::render(scene, &pairs)) {
            eprintln!("error: {p}: {e}");
            return ExitCode::from(2);
        }
    }
    ExitCode::SUCCESS
}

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
                    ExitCode::SUCCESS
                }
                Err(problems) => {
                    report_problems(&scene, &problems);
                    eprintln!("{scene}: {} problem(s)", problems.len());
                    ExitCode::from(1)
                }
            }
        }
        Command::Shadow {
            scene,
            svg,
            output,
            construction,
            kernel,
        } => {
            let name = scene.clone().unwrap_or_else(|| "<default scene>".into());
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
            let construction = match construction {
                ConstructionArg::Hull => Construction::HullIntersection,
                ConstructionArg::Strings => Construction::Strings,
            };
            match kernel {
                KernelArg::Exact => {
                    run_shadow(&exact, construction, svg.as_deref(), output.as_deref())
                }
                KernelArg::F64 => run_shadow(
                    &exact.convert::<f64>(),
                    construction,
                    svg.as_deref(),
                    output.as_deref(),
                ),
            }
        }
    }
}
