//! `render` and `map`: pictures of a scene (docs/pictures.md), on top of
//! [`penumbra::render::picture`].

use crate::load;
use crate::progress::Stages;
use penumbra::progress::{Progress, Silent};
use penumbra::render::picture::{self, Overlay, PictureError, RenderOptions};
use penumbra::render::PROGRESS_PIXELS;
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

/// What `penumbra render` was asked for.
pub struct RenderArgs<'a> {
    /// Scene file (None: the embedded default scene).
    pub scene: Option<&'a str>,
    /// Output PNG.
    pub output: &'a str,
    /// Image size overriding the scene's camera.
    pub width: Option<u32>,
    /// Image size overriding the scene's camera.
    pub height: Option<u32>,
    /// What to draw over the picture (the pairs' exact loops, or the
    /// combined regions).
    pub overlay: Overlay,
    /// Add interreflection from a radiosity solve with this subface size.
    pub interreflection: Option<f64>,
    /// Tone-mapping exposure (None: automatic).
    pub exposure: Option<f64>,
}

/// Reports a picture error and gives its exit code.
fn fail(e: &PictureError) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(if e.is_input() { 2 } else { 3 })
}

/// Writes `bytes` to `path`, reporting failures (exit code 2).
fn write(path: &str, bytes: &[u8]) -> Result<(), ExitCode> {
    std::fs::write(path, bytes).map_err(|e| {
        eprintln!("error: {path}: {e}");
        ExitCode::from(2)
    })
}

/// Refuses an output that is not a `.png` file (the pictures are PNG only),
/// and checks the output paths before any work.
fn check_outputs(png: &str, svg: Option<&str>) -> Result<(), ExitCode> {
    let is = |p: &str, ext: &str| {
        Path::new(p)
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case(ext))
    };
    let fail = |msg: String| {
        eprintln!("error: {msg}");
        ExitCode::from(2)
    };
    if !is(png, "png") {
        return Err(fail(format!(
            "{png}: the picture is written as PNG only; give an output file ending in .png"
        )));
    }
    if let Some(svg) = svg {
        if !is(svg, "svg") {
            return Err(fail(format!("{svg}: --svg needs a file ending in .svg")));
        }
    }
    let paths: Vec<&str> = std::iter::once(png).chain(svg).collect();
    penumbra::io::files::check_output_paths(&paths).map_err(fail)
}

/// `penumbra render`.
pub fn run_render(args: &RenderArgs<'_>) -> ExitCode {
    if let Err(code) = check_outputs(args.output, None) {
        return code;
    }
    let scene = match load(args.scene) {
        Ok(s) => s,
        Err(code) => return code,
    };
    for (name, v) in [("--width", args.width), ("--height", args.height)] {
        if v == Some(0) {
            eprintln!("error: {name} must be positive");
            return ExitCode::from(2);
        }
    }
    let start = Instant::now();
    let options = RenderOptions {
        camera: picture::default_camera(&scene, args.width, args.height),
        overlay: args.overlay,
        interreflection: args.interreflection,
        exposure: args.exposure,
    };
    let bar = Stages::default();
    let pixels = options.camera.width as usize * options.camera.height as usize;
    let progress: &dyn Progress = if pixels > PROGRESS_PIXELS {
        &bar
    } else {
        &Silent
    };
    let rendered = match picture::render_scene(&scene, &options, progress) {
        Ok(r) => r,
        Err(e) => return fail(&e),
    };
    if let Err(code) = write(args.output, &rendered.image.encode_png()) {
        return code;
    }
    let c = rendered.counts();
    eprintln!(
        "render: {} {}x{} in {:.2} s: lit {}, penumbra {}, umbra {}, back faces {}, background {} \
         (exposure {:.4})",
        args.output,
        rendered.image.width,
        rendered.image.height,
        start.elapsed().as_secs_f64(),
        c.lit,
        c.penumbra,
        c.umbra,
        c.back,
        c.background,
        rendered.tone.exposure
    );
    ExitCode::SUCCESS
}

/// What `penumbra map` was asked for.
pub struct MapArgs<'a> {
    /// Scene file.
    pub scene: &'a str,
    /// The receiver's name.
    pub receiver: &'a str,
    /// Output PNG.
    pub output: &'a str,
    /// Also write an SVG with the loops.
    pub svg: Option<&'a str>,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Add interreflection from a radiosity solve with this subface size.
    pub interreflection: Option<f64>,
}

/// The PNG's name as the SVG should reference it: relative to the SVG's
/// directory when both are in the same one, else the path as given.
fn png_href(png: &str, svg: &str) -> String {
    let (p, s) = (Path::new(png), Path::new(svg));
    match (p.parent(), s.parent(), p.file_name()) {
        (Some(a), Some(b), Some(name)) if a == b => name.to_string_lossy().into_owned(),
        _ => png.to_string(),
    }
}

/// `penumbra map`.
pub fn run_map(args: &MapArgs<'_>) -> ExitCode {
    if let Err(code) = check_outputs(args.output, args.svg) {
        return code;
    }
    let scene = match load(Some(args.scene)) {
        Ok(s) => s,
        Err(code) => return code,
    };
    let receiver = match picture::find_receiver(&scene, args.receiver) {
        Ok(r) => r,
        Err(e) => return fail(&e),
    };
    let start = Instant::now();
    let href = args.svg.map(|svg| png_href(args.output, svg));
    let bar = Stages::default();
    let pixels = args.width as usize * args.height as usize;
    let progress: &dyn Progress = if pixels > PROGRESS_PIXELS {
        &bar
    } else {
        &Silent
    };
    let map = match picture::map_receiver(
        &scene,
        receiver,
        args.width,
        args.height,
        args.interreflection,
        href.as_deref(),
        progress,
    ) {
        Ok(m) => m,
        Err(e) => return fail(&e),
    };
    let png = map.image.encode_png();
    let mut files: Vec<(&str, &[u8])> = vec![(args.output, &png)];
    if let Some(svg) = args.svg {
        files.push((svg, map.svg.as_bytes()));
    }
    if let Err(e) = penumbra::io::files::write_all(&files) {
        eprintln!("error: {e}");
        return ExitCode::from(2);
    }
    eprintln!(
        "map: {} ({}) {}x{} in {:.2} s: illuminance {:.3} .. {:.3}, {} loops",
        args.output,
        args.receiver,
        map.image.width,
        map.image.height,
        start.elapsed().as_secs_f64(),
        map.min,
        map.max,
        map.loops
    );
    ExitCode::SUCCESS
}
