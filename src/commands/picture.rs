//! `render` and `map`: pictures of a scene (being written).

use std::process::ExitCode;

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
    /// Draw the exact umbra and penumbra loops over the receivers.
    pub overlay: bool,
    /// Add interreflection from a radiosity solve with this subface size.
    pub interreflection: Option<f64>,
    /// Tone-mapping exposure (None: automatic).
    pub exposure: Option<f64>,
}

/// `penumbra render`.
pub fn run_render(args: &RenderArgs<'_>) -> ExitCode {
    let _ = args.scene;
    eprintln!("error: render is not built yet");
    ExitCode::from(3)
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

/// `penumbra map`.
pub fn run_map(args: &MapArgs<'_>) -> ExitCode {
    let _ = args.scene;
    eprintln!("error: map is not built yet");
    ExitCode::from(3)
}
