//! The picture path: inexact (`f64`) rendering of scenes and illuminance maps.
//!
//! Everything here works on plain binary64 numbers through [`glam`]; it is for
//! looking at results, never for deciding them (the exact loops come from the
//! kernel-based pipeline). The pieces:
//!
//! * [`camera`]: a pinhole [`Camera`] (rays through pixel centres, projection
//!   back to pixel coordinates, automatic framing);
//! * [`raster`]: hidden-surface removal of planar convex polygons with a
//!   z-buffer driven by exact-per-pixel ray/plane intersections ([`rasterize`]);
//! * [`image`]: an 8-bit RGB [`Image`], written as PNG by [`png`] (the `png`
//!   crate);
//! * [`colour`]: tone mapping ([`ToneMap`]), the [`false_colour`] ramp and
//!   [`shade`];
//! * [`draw`]: clipped lines, hidden-line overlays of 3D loops and a
//!   [`colour_bar`] with a built-in bitmap font;
//! * [`map`]: the orthographic [`MapView`] of one receiver polygon, with
//!   [`map_image`] (false-colour PNG) and [`map_svg`] (vector overlay);
//! * [`regions`]: the combined regions of all occluders drawn over a
//!   rendered picture.
//!
//! Conventions shared by all modules: pixel `(x, y)` has `(0, 0)` at the top
//! left and covers `[x, x + 1) × [y, y + 1)` in continuous pixel coordinates,
//! so its centre is `(x + 0.5, y + 0.5)`. Pixel buffers are row-major.
//! Functions that take coordinates from callers never panic on NaN or
//! infinite values; they skip what cannot be drawn.

pub mod camera;
pub mod colour;
pub mod draw;
pub mod image;
pub mod map;
pub mod picture;
pub mod png;
pub mod raster;
pub mod regions;

pub use camera::Camera;
pub use colour::{false_colour, shade, ToneMap};
pub use draw::{colour_bar, draw_line, draw_polyline_3d, draw_text};
pub use image::Image;
pub use map::{map_image, map_svg, MapView};
pub use raster::{rasterize, Frame, Hit, Polygon3};

use crate::progress::Progress;
use glam::DVec3;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Errors of the picture path.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RenderError {
    /// A camera field is out of its valid range.
    #[error("invalid camera field `{field}`: {reason}")]
    InvalidCamera {
        /// The offending field of [`Camera`].
        field: &'static str,
        /// Why it is invalid.
        reason: String,
    },
    /// A polygon has too few vertices, a zero-length first edge, zero area or
    /// non-finite coordinates.
    #[error("degenerate polygon: {0}")]
    DegeneratePolygon(String),
    /// An image size outside `1..=8192` (or too small for its layout).
    #[error("invalid image size {width}x{height}: {reason}")]
    InvalidSize {
        /// Requested width in pixels.
        width: u32,
        /// Requested height in pixels.
        height: u32,
        /// Why it is invalid.
        reason: String,
    },
}

/// Largest accepted image side, in pixels.
pub const MAX_SIDE: u32 = 8192;

/// Images with more pixels than this are worth a progress bar (the binary
/// shows one above this size).
pub const PROGRESS_PIXELS: usize = 200_000;

/// Newell's area vector of a polygon: twice its area times its unit normal,
/// oriented by the right-hand rule on the vertex order. Computed around the
/// vertex centroid to limit cancellation. Zero for fewer than 3 vertices.
pub(crate) fn newell(vertices: &[DVec3]) -> DVec3 {
    if vertices.len() < 3 {
        return DVec3::ZERO;
    }
    let c = vertices.iter().copied().sum::<DVec3>() / vertices.len() as f64;
    let mut n = DVec3::ZERO;
    for i in 0..vertices.len() {
        let a = vertices[i] - c;
        let b = vertices[(i + 1) % vertices.len()] - c;
        n += a.cross(b);
    }
    n
}

/// The lowest and highest corners of the axis-aligned box of `points`
/// (infinite and inverted when there are none), for the 2D charts of the
/// maps and the 3D frames of the pictures alike.
pub(crate) fn bounds<V: Copy>(
    points: &[V],
    splat: fn(f64) -> V,
    min: fn(V, V) -> V,
    max: fn(V, V) -> V,
) -> (V, V) {
    let lo = points.iter().fold(splat(f64::INFINITY), |a, b| min(a, *b));
    let hi = points
        .iter()
        .fold(splat(f64::NEG_INFINITY), |a, b| max(a, *b));
    (lo, hi)
}

/// Runs `f(y, row)` over the rows of a row-major buffer in parallel (rayon),
/// reporting the stage `label` to `progress` (the fraction of rows done).
pub(crate) fn par_rows<T, F>(
    data: &mut [T],
    width: usize,
    label: &str,
    progress: &dyn Progress,
    f: F,
) where
    T: Send,
    F: Fn(usize, &mut [T]) + Sync,
{
    use rayon::prelude::*;
    if width == 0 || data.is_empty() {
        return;
    }
    let rows = data.len().div_ceil(width);
    let done = AtomicUsize::new(0);
    data.par_chunks_mut(width).enumerate().for_each(|(y, row)| {
        f(y, row);
        let d = done.fetch_add(1, Ordering::Relaxed) + 1;
        progress.update(d as f64 / rows as f64, label);
    });
    progress.finish(label);
}
