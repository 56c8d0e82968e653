//! Intersection of convex regions by half-plane clipping
//! (Sutherland and Hodgman, "Reentrant polygon clipping", CACM 17 (1974)).
//!
//! The subject is clipped by the closed left half-plane of every edge of a
//! counter-clockwise convex clipper. Output is a canonical convex region (see
//! [`crate::polygon`]), possibly degenerate (segment, point) or empty.
//! Predicates: `orient2d`; constructions: line intersection (exact with the
//! exact scalar).

use crate::kernel::constructions::line_intersection;
use crate::kernel::{orient2d, Point2, Scalar, Sign};
use crate::polygon::simplify_convex;

/// Clips `subject` to the closed half-plane left of the directed line `a -> b`.
pub fn clip_half_plane<N: Scalar>(
    subject: &[Point2<N>],
    a: &Point2<N>,
    b: &Point2<N>,
) -> Vec<Point2<N>> {
    let n = subject.len();
    let mut out = Vec::with_capacity(n + 1);
    for i in 0..n {
        let cur = &subject[i];
        let next = &subject[(i + 1) % n];
        let sc = orient2d(a, b, cur);
        let sn = orient2d(a, b, next);
        if sc != Sign::Negative {
            out.push(cur.clone());
        }
        if (sc == Sign::Positive && sn == Sign::Negative)
            || (sc == Sign::Negative && sn == Sign::Positive)
        {
            if let Some(x) = line_intersection(cur, next, a, b) {
                out.push(x);
            }
        }
    }
    simplify_convex(&out)
}

/// The intersection of two convex regions; `clipper` must be a polygon with at
/// least three vertices, counter-clockwise (collinear vertices allowed).
pub fn intersect_convex<N: Scalar>(subject: &[Point2<N>], clipper: &[Point2<N>]) -> Vec<Point2<N>> {
    let mut cur = simplify_convex(subject);
    let m = clipper.len();
    for i in 0..m {
        if cur.is_empty() {
            break;
        }
        let (a, b) = (&clipper[i], &clipper[(i + 1) % m]);
        if a == b {
            continue;
        }
        cur = clip_half_plane(&cur, a, b);
    }
    cur
}
