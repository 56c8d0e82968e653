//! Hidden-surface removal of planar convex polygons: a z-buffer whose samples
//! are ray/plane intersections at the pixel centres.
//!
//! For every polygon the vertices are projected to get a screen bounding box
//! (grown by one pixel and clipped to the image; the whole image when a vertex
//! is not safely in front of the eye, so polygons crossing the eye plane are
//! handled). Each pixel centre in the box casts the camera ray, intersects it
//! with the polygon's plane (`t > 0`), and the hit point is tested against the
//! polygon's edges in 3D: point `p` is inside when `(n × (b − a))·(p − a) ≥ −ε`
//! for every edge `a → b`, `n` the Newell normal (the polygon is convex, its
//! vertex order fixes the front side by the right-hand rule). The tolerance
//! `ε` is relative (1e-12 of the polygon's size), so polygons sharing an edge
//! leave no cracks between them.
//!
//! The nearest hit per pixel wins; two hits whose depths agree to a relative
//! 1e-12 are a tie, resolved by the smaller id, so the frame does not depend on
//! polygon order for coincident surfaces and two runs give equal frames
//! (rows are processed in parallel, but each pixel's computation is
//! sequential over the polygons in input order). Degenerate polygons (fewer
//! than 3 vertices, zero area, non-finite coordinates) are skipped.

use super::camera::{Basis, Camera};
use super::{newell, par_rows};
use crate::progress::Progress;
use glam::DVec3;

/// A planar convex polygon, counter-clockwise when seen from its front.
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon3 {
    /// Vertices in order (at least 3, coplanar, convex).
    pub vertices: Vec<DVec3>,
    /// The caller's id for this polygon (e.g. a face id), reported in [`Hit`].
    pub id: usize,
}

/// The visible surface at one pixel centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Id of the visible polygon.
    pub id: usize,
    /// The ray/plane intersection at the pixel centre.
    pub point: DVec3,
    /// Distance from the eye to `point` along the ray.
    pub depth: f64,
    /// Whether the front (counter-clockwise) side faces the eye.
    pub front: bool,
}

/// The result of [`rasterize`]: one optional hit per pixel, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height` entries, row-major from the top-left pixel.
    pub hits: Vec<Option<Hit>>,
}

impl Frame {
    /// The hit at pixel `(x, y)`, `None` for background or outside the frame.
    pub fn get(&self, x: u32, y: u32) -> Option<&Hit> {
        if x >= self.width || y >= self.height {
            return None;
        }
        self.hits[y as usize * self.width as usize + x as usize].as_ref()
    }

    /// Number of pixels with a hit.
    pub fn covered(&self) -> usize {
        self.hits.iter().filter(|h| h.is_some()).count()
    }
}

/// A polygon prepared for the per-pixel test.
struct Prepared {
    id: usize,
    n: DVec3,
    /// `n · v0`.
    offset: f64,
    /// Inward edge normals `m` and thresholds `m · a - ε`.
    edges: Vec<(DVec3, f64)>,
    /// Inclusive pixel ranges.
    x0: usize,
    x1: usize,
    y0: usize,
    y1: usize,
}

fn prepare(camera: &Camera, b: &Basis, poly: &Polygon3) -> Option<Prepared> {
    let v = &poly.vertices;
    if v.len() < 3 || v.iter().any(|p| !p.is_finite()) {
        return None;
    }
    let area = newell(v);
    let al = area.length();
    if !(al > 0.0 && al.is_finite()) {
        return None;
    }
    let n = area / al;
    let mut size = 0.0_f64;
    for i in 0..v.len() {
        size = size.max((v[(i + 1) % v.len()] - v[i]).length());
    }
    // Reject polygons that are (numerically) segments.
    if al < 1e-14 * size * size {
        return None;
    }
    let scale = size + v[0].abs().max_element();
    let edges = (0..v.len())
        .filter_map(|i| {
            let a = v[i];
            let e = v[(i + 1) % v.len()] - a;
            let m = n.cross(e);
            let ml = m.length();
            (ml > 0.0).then(|| (m, m.dot(a) - 1e-12 * ml * scale))
        })
        .collect();
    let (w, h) = (camera.width as usize, camera.height as usize);
    let mut bx = (0, w - 1, 0, h - 1);
    let eye_dist = v
        .iter()
        .map(|p| (*p - camera.eye).length())
        .fold(0.0, f64::max);
    let safe = v
        .iter()
        .all(|p| (*p - camera.eye).dot(b.f) > 1e-9 * eye_dist.max(f64::MIN_POSITIVE));
    if safe {
        let mut lo = glam::DVec2::splat(f64::INFINITY);
        let mut hi = glam::DVec2::splat(f64::NEG_INFINITY);
        for p in v {
            match camera.project_with(b, *p) {
                Some(q) => {
                    lo = lo.min(q);
                    hi = hi.max(q);
                }
                None => return None,
            }
        }
        // Pixel centre x + 0.5 in [lo, hi], grown by one pixel.
        let clip = |lo: f64, hi: f64, n: usize| -> Option<(usize, usize)> {
            let a = (lo - 1.5).ceil().max(0.0);
            let z = (hi + 0.5).floor().min(n as f64 - 1.0);
            (a <= z).then_some((a as usize, z as usize))
        };
        let (x0, x1) = clip(lo.x, hi.x, w)?;
        let (y0, y1) = clip(lo.y, hi.y, h)?;
        bx = (x0, x1, y0, y1);
    }
    Some(Prepared {
        id: poly.id,
        n,
        offset: n.dot(v[0]),
        edges,
        x0: bx.0,
        x1: bx.1,
        y0: bx.2,
        y1: bx.3,
    })
}

/// Whether `(depth, id)` beats the current best hit.
#[inline]
fn better(depth: f64, id: usize, best: &Option<Hit>) -> bool {
    match best {
        None => true,
        Some(h) => {
            let tol = 1e-12 * depth.max(h.depth);
            if (depth - h.depth).abs() <= tol {
                id < h.id
            } else {
                depth < h.depth
            }
        }
    }
}

/// Hidden-surface removal of `polys` seen by `camera` (see the module
/// documentation). An invalid camera gives an empty frame of its (clamped)
/// size; check [`Camera::validate`] first to get the reason. Reports the
/// stage `"rasterize"` to `progress`.
pub fn rasterize(camera: &Camera, polys: &[Polygon3], progress: &dyn Progress) -> Frame {
    let width = camera.width.clamp(1, super::MAX_SIDE);
    let height = camera.height.clamp(1, super::MAX_SIDE);
    let mut hits = vec![None; width as usize * height as usize];
    if camera.validate().is_err() {
        return Frame {
            width,
            height,
            hits,
        };
    }
    let b = camera.basis();
    let prepared: Vec<Prepared> = polys
        .iter()
        .filter_map(|p| prepare(camera, &b, p))
        .collect();
    let eye = camera.eye;
    par_rows(
        &mut hits,
        width as usize,
        "rasterize",
        progress,
        |y, row| {
            let active: Vec<&Prepared> =
                prepared.iter().filter(|p| p.y0 <= y && y <= p.y1).collect();
            if active.is_empty() {
                return;
            }
            let py = y as f64 + 0.5;
            for p in active {
                let ne = p.n.dot(eye);
                for x in p.x0..=p.x1.min(row.len() - 1) {
                    let d = b.dir(x as f64 + 0.5, py).normalize();
                    let denom = p.n.dot(d);
                    if denom == 0.0 {
                        continue;
                    }
                    let t = (p.offset - ne) / denom;
                    if !(t > 0.0 && t.is_finite()) {
                        continue;
                    }
                    let q = eye + d * t;
                    if !p.edges.iter().all(|(m, c)| m.dot(q) >= *c) {
                        continue;
                    }
                    if better(t, p.id, &row[x]) {
                        row[x] = Some(Hit {
                            id: p.id,
                            point: q,
                            depth: t,
                            front: denom < 0.0,
                        });
                    }
                }
            }
        },
    );
    Frame {
        width,
        height,
        hits,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Silent;

    /// Camera on the +z axis looking down at the origin, y up in the image.
    fn top_camera(w: u32, h: u32, dist: f64, fov: f64) -> Camera {
        Camera {
            eye: DVec3::new(0.0, 0.0, dist),
            target: DVec3::ZERO,
            up: DVec3::Y,
            fov_y_degrees: fov,
            width: w,
            height: h,
        }
    }

    fn square(c: DVec3, half: f64, id: usize) -> Polygon3 {
        Polygon3 {
            vertices: vec![
                c + DVec3::new(-half, -half, 0.0),
                c + DVec3::new(half, -half, 0.0),
                c + DVec3::new(half, half, 0.0),
                c + DVec3::new(-half, half, 0.0),
            ],
            id,
        }
    }

    #[test]
    fn square_covers_its_area() {
        let cam = top_camera(100, 80, 10.0, 30.0);
        let sq = square(DVec3::ZERO, 1.0, 7);
        let f = rasterize(&cam, std::slice::from_ref(&sq), &Silent);
        // Analytic projected area in pixels.
        let pts: Vec<_> = sq
            .vertices
            .iter()
            .map(|v| cam.project(*v).unwrap())
            .collect();
        let side_x = pts[1].x - pts[0].x;
        let side_y = pts[0].y - pts[3].y;
        let area = side_x * side_y;
        let perimeter = 2.0 * (side_x + side_y);
        let n = f.covered() as f64;
        assert!((n - area).abs() <= perimeter, "{n} vs {area} ± {perimeter}");
        for h in f.hits.iter().flatten() {
            assert_eq!(h.id, 7);
            assert!(h.front);
            assert!(h.point.z.abs() < 1e-12 && h.point.x.abs() <= 1.0 + 1e-9);
            assert!((h.depth - (h.point - cam.eye).length()).abs() < 1e-9);
        }
        // Centre pixel is hit, corner pixel is not.
        assert!(f.get(50, 40).is_some());
        assert!(f.get(0, 0).is_none());
        // Reversed orientation is a back face.
        let mut back = sq;
        back.vertices.reverse();
        let fb = rasterize(&cam, &[back], &Silent);
        assert_eq!(fb.covered(), f.covered());
        assert!(fb.hits.iter().flatten().all(|h| !h.front));
    }

    #[test]
    fn nearer_square_wins_and_is_deterministic() {
        let cam = top_camera(64, 64, 10.0, 40.0);
        let far = square(DVec3::new(0.0, 0.0, 0.0), 1.5, 1);
        let near = square(DVec3::new(0.5, 0.5, 2.0), 1.0, 2);
        let polys = [far.clone(), near.clone()];
        let f = rasterize(&cam, &polys, &Silent);
        let only_near = rasterize(&cam, &[near], &Silent);
        let only_far = rasterize(&cam, &[far], &Silent);
        for i in 0..f.hits.len() {
            match (only_near.hits[i], only_far.hits[i]) {
                (Some(_), _) => assert_eq!(f.hits[i].unwrap().id, 2),
                (None, Some(_)) => assert_eq!(f.hits[i].unwrap().id, 1),
                (None, None) => assert!(f.hits[i].is_none()),
            }
        }
        assert!(f.hits.iter().flatten().any(|h| h.id == 1));
        assert_eq!(f, rasterize(&cam, &polys, &Silent));
        // Order of the input does not matter here.
        assert_eq!(
            f,
            rasterize(&cam, &[polys[1].clone(), polys[0].clone()], &Silent)
        );
        // Coincident squares: the smaller id wins whatever the order.
        let a = square(DVec3::ZERO, 1.0, 5);
        let b = square(DVec3::ZERO, 1.0, 3);
        let f1 = rasterize(&cam, &[a.clone(), b.clone()], &Silent);
        let f2 = rasterize(&cam, &[b, a], &Silent);
        assert_eq!(f1, f2);
        assert!(f1.hits.iter().flatten().all(|h| h.id == 3));
    }

    #[test]
    fn shared_edge_has_no_cracks() {
        let cam = top_camera(50, 50, 5.0, 40.0);
        let v = [
            DVec3::new(-1.0, -1.0, 0.0),
            DVec3::new(1.0, -1.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(-1.0, 1.0, 0.0),
        ];
        let t1 = Polygon3 {
            vertices: vec![v[0], v[1], v[2]],
            id: 0,
        };
        let t2 = Polygon3 {
            vertices: vec![v[0], v[2], v[3]],
            id: 1,
        };
        let whole = rasterize(
            &cam,
            &[Polygon3 {
                vertices: v.to_vec(),
                id: 9,
            }],
            &Silent,
        );
        let split = rasterize(&cam, &[t1, t2], &Silent);
        assert_eq!(whole.covered(), split.covered());
    }

    #[test]
    fn polygon_through_eye_plane() {
        // A ground plane quad extending behind the camera.
        let cam = Camera {
            eye: DVec3::new(0.0, 0.0, 1.0),
            target: DVec3::new(0.0, 5.0, 0.5),
            up: DVec3::Z,
            fov_y_degrees: 60.0,
            width: 40,
            height: 30,
        };
        let ground = Polygon3 {
            vertices: vec![
                DVec3::new(-100.0, -100.0, 0.0),
                DVec3::new(100.0, -100.0, 0.0),
                DVec3::new(100.0, 100.0, 0.0),
                DVec3::new(-100.0, 100.0, 0.0),
            ],
            id: 0,
        };
        let f = rasterize(&cam, &[ground], &Silent);
        // The bottom rows see the ground, the top row sees the sky.
        assert!((0..40).all(|x| f.get(x, 29).is_some()));
        assert!((0..40).all(|x| f.get(x, 0).is_none()));
        // A polygon containing the eye and degenerate input do not panic.
        let through = square(DVec3::new(0.0, 0.0, 1.0), 1.0, 1);
        let degenerate = Polygon3 {
            vertices: vec![DVec3::ZERO, DVec3::X, DVec3::X * 2.0],
            id: 2,
        };
        let nan = Polygon3 {
            vertices: vec![DVec3::ZERO, DVec3::X, DVec3::splat(f64::NAN)],
            id: 3,
        };
        let _ = rasterize(
            &cam,
            &[
                through,
                degenerate,
                nan,
                Polygon3 {
                    vertices: vec![],
                    id: 4,
                },
            ],
            &Silent,
        );
        let mut bad = cam;
        bad.target = bad.eye;
        assert_eq!(rasterize(&bad, &[], &Silent).covered(), 0);
    }
}
