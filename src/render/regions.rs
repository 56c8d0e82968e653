//! The combined regions of all occluders ([`crate::regions`]) drawn over a
//! rendered picture (`penumbra render --overlay --regions`).
//!
//! Each boundary piece of each receiver's regions is drawn in the colour of
//! the darker class it bounds (umbra red, penumbra yellow, as the per-pair
//! loops), hidden where another polygon is in front of its receiver. A
//! segment is one line; a conic arc is lifted to space at equally spaced
//! abscissas of the sheared chart ([`ReceiverRegions::piece_points`]), their
//! number doubled until every projected chord is at most
//! [`CHORD_PX`] pixels long (at most 4096 chords): in a raster the arc then
//! covers the pixels the exact curve crosses, up to the line stepping.
//! The exact arcs are in `penumbra regions`' JSON and SVG.

use super::camera::Camera;
use super::draw::draw_polyline_3d;
use super::image::Image;
use super::raster::Frame;
use crate::kernel::{Point2, Rational};
use crate::light::direct_light::dvec;
use crate::model::scene::Scene;
use crate::regions::{Piece, ReceiverRegions};
use crate::shadow::direct::PointClass;
use glam::DVec3;
use num_bigint::BigInt;

/// A conic arc's projected chords are at most this long, in pixels.
pub const CHORD_PX: f64 = 1.0;

/// How many pieces of each kind were drawn.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Drawn {
    /// Segments.
    pub segments: usize,
    /// Conic arcs (as chains of chords).
    pub arcs: usize,
}

/// The darker class of the two sides of a piece (`None` outside the
/// receiver), or `None` when it bounds only lit components.
fn piece_class(r: &ReceiverRegions, p: &Piece) -> Option<PointClass> {
    [p.below, p.above]
        .into_iter()
        .flatten()
        .map(|c| r.components[c].class)
        .max_by_key(|c| crate::regions::class_rank(*c))
        .filter(|c| *c != PointClass::Lit)
}

/// Draws the boundary pieces of `regions` (module documentation), with
/// `colour` for the umbra's and the penumbra's pieces.
pub fn draw_regions(
    img: &mut Image,
    frame: &Frame,
    camera: &Camera,
    scene: &Scene<Rational>,
    regions: &[ReceiverRegions],
    colour: impl Fn(PointClass) -> [u8; 3],
) -> Drawn {
    let mut drawn = Drawn::default();
    for r in regions {
        let chart = &scene.receivers[r.receiver].chart;
        let lift = |u: i64, v: i64| {
            dvec(&chart.lift(&Point2::new(
                Rational::from_integer(BigInt::from(u)),
                Rational::from_integer(BigInt::from(v)),
            )))
        };
        // the chart is affine: o + u eu + v ev
        let o = lift(0, 0);
        let (eu, ev) = (lift(1, 0) - o, lift(0, 1) - o);
        let k = crate::io::number::nearest_f64(&r.shear);
        let to_space = |(x, y): (f64, f64)| o + eu * (x - k * y) + ev * y;
        for p in &r.pieces {
            let Some(class) = piece_class(r, p) else {
                continue;
            };
            let pts: Vec<DVec3> = if r.curves[p.branch.curve].is_line() {
                drawn.segments += 1;
                r.piece_points(p, 1).into_iter().map(to_space).collect()
            } else {
                drawn.arcs += 1;
                let mut n = 8;
                loop {
                    let pts: Vec<DVec3> = r.piece_points(p, n).into_iter().map(to_space).collect();
                    let short = pts.windows(2).all(|w| {
                        match (camera.project(w[0]), camera.project(w[1])) {
                            (Some(a), Some(b)) => a.distance(b) <= CHORD_PX,
                            _ => true, // behind the eye: clipped when drawn
                        }
                    });
                    if short || n >= 4096 {
                        break pts;
                    }
                    n *= 2;
                }
            };
            draw_polyline_3d(
                img,
                frame,
                camera,
                &pts,
                false,
                Some(r.receiver),
                colour(class),
            );
        }
    }
    drawn
}
