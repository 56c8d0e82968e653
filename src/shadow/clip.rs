//! Intersection of convex regions by half-plane clipping
//! (Sutherland and Hodgman, "Reentrant polygon clipping", CACM 17 (1974)).
//!
//! The subject is clipped by the closed left half-plane of every edge of a
//! counter-clockwise convex clipper. Output is a canonical convex region (see
//! [`crate::model::polygon`]), possibly degenerate (segment, point) or empty. In
//! [`intersect_convex`] every new vertex is the intersection of two
//! *original* edge lines (of the subject or of the clipper), so its
//! expression depth does not grow with the number of clipping steps.
//! Predicates: `orient2d`; constructions: line intersection (exact with the
//! exact scalar).
//!
//! `halfplanes::clip_all` clips by half-planes too, with its own code on
//! purpose: the projection loops (this module) and the traced volumes
//! (`halfplanes`) are independent paths to the same loops, and the tests
//! require them to agree exactly, which shared clipping code would weaken.

use crate::kernel::constructions::line_intersection;
use crate::kernel::{orient2d, Point2, Scalar, Sign};
use crate::model::polygon::{simplified_indices, simplify_convex};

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

/// The original line an edge of the working polygon lies on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Line {
    /// Edge `i -> i + 1` of the (canonical) subject.
    Subject(usize),
    /// Edge `i -> i + 1` of the clipper.
    Clipper(usize),
}

/// Where a vertex of [`intersect_traced`]'s result comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClipVertex {
    /// Vertex `i` of the subject.
    Subject(usize),
    /// `line_intersection(p, q, a, b)` of the line's ends `p, q` and the
    /// clipper's edge `a = clipper[i], b = clipper[i + 1]`.
    Meet(Line, usize),
}

/// The intersection of two convex regions; `clipper` must be a polygon with at
/// least three vertices, counter-clockwise (collinear vertices allowed).
///
/// Every edge of the working polygon lies on an edge line of the subject or
/// of the clipper, and it remembers which. A new vertex is built as the
/// intersection of the clipping line with that *original* line, not with the
/// current (already constructed) edge ends: the point is the same, but its
/// expression has constant depth instead of growing with the number of
/// clipping steps, which keeps the filtered kernel's intervals tight and its
/// exact fallbacks cheap. The result is simplified once, at the end.
pub fn intersect_convex<N: Scalar>(subject: &[Point2<N>], clipper: &[Point2<N>]) -> Vec<Point2<N>> {
    intersect_canonical(&simplify_convex(subject), clipper)
}

/// [`intersect_convex`] for a `subject` that already has the canonical shape
/// (as [`simplify_convex`], the convex hull and the intersections return
/// it), which saves simplifying it again.
pub fn intersect_canonical<N: Scalar>(base: &[Point2<N>], clipper: &[Point2<N>]) -> Vec<Point2<N>> {
    intersect_traced(base, clipper).0
}

/// [`intersect_canonical`], with where each vertex of the result comes from
/// (a vertex of `base`, or the meet of an original line with a clipper
/// edge): the pipeline rebuilds its output loops from that record
/// (`crate::shadow::origins`).
pub fn intersect_traced<N: Scalar>(
    base: &[Point2<N>],
    clipper: &[Point2<N>],
) -> (Vec<Point2<N>>, Vec<ClipVertex>) {
    let (nb, m) = (base.len(), clipper.len());
    let ends = |l: Line| match l {
        Line::Subject(i) => (&base[i], &base[(i + 1) % nb]),
        Line::Clipper(i) => (&clipper[i], &clipper[(i + 1) % m]),
    };
    let mut verts: Vec<Point2<N>> = base.to_vec();
    let mut from: Vec<ClipVertex> = (0..nb).map(ClipVertex::Subject).collect();
    let mut lines: Vec<Line> = (0..nb).map(Line::Subject).collect();
    // (the next polygon's lists, swapped with the current ones each step)
    let mut next_verts = Vec::with_capacity(nb + m);
    let mut next_from = Vec::with_capacity(nb + m);
    let mut next_lines = Vec::with_capacity(nb + m);
    let mut signs = Vec::with_capacity(nb + m);
    for i in 0..m {
        if verts.is_empty() {
            break;
        }
        let (a, b) = (&clipper[i], &clipper[(i + 1) % m]);
        if a == b {
            continue;
        }
        let n = verts.len();
        signs.clear();
        signs.extend(verts.iter().map(|v| orient2d(a, b, v)));
        next_verts.clear();
        next_from.clear();
        next_lines.clear();
        for k in 0..n {
            let (sc, sn) = (signs[k], signs[(k + 1) % n]);
            if sc != Sign::Negative {
                next_verts.push(verts[k].clone());
                next_from.push(from[k]);
                // Leaving a kept vertex: along the edge's line, unless the
                // edge leaves the half-plane right here (then along the
                // clipping line).
                next_lines.push(if sc == Sign::Zero && sn == Sign::Negative {
                    Line::Clipper(i)
                } else {
                    lines[k]
                });
            }
            let crossing = (sc == Sign::Positive && sn == Sign::Negative)
                || (sc == Sign::Negative && sn == Sign::Positive);
            if crossing {
                let (p, q) = ends(lines[k]);
                if let Some(x) = line_intersection(p, q, a, b) {
                    next_verts.push(x);
                    next_from.push(ClipVertex::Meet(lines[k], i));
                    // Leaving the half-plane: along the clipping line;
                    // entering it: along the edge's line.
                    next_lines.push(if sc == Sign::Positive {
                        Line::Clipper(i)
                    } else {
                        lines[k]
                    });
                }
            }
        }
        std::mem::swap(&mut verts, &mut next_verts);
        std::mem::swap(&mut from, &mut next_from);
        std::mem::swap(&mut lines, &mut next_lines);
    }
    let kept = simplified_indices(&verts);
    let points = kept.iter().map(|&k| verts[k].clone()).collect();
    (points, kept.into_iter().map(|k| from[k]).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::{Filtered, Rational};

    fn q(n: i64, d: i64) -> Rational {
        Rational::new(n.into(), d.into())
    }

    /// A convex n-gon: points on the parabola-like convex curve
    /// (k, k^2) scaled, closed counter-clockwise, shifted by `dx`.
    fn polygon(n: i64, dx: i64) -> Vec<Point2<Rational>> {
        let mut v: Vec<Point2<Rational>> = (0..n)
            .map(|k| Point2::new(q(2 * k - n + dx, 3), q((2 * k - n) * (2 * k - n), 7 * n)))
            .collect();
        v.push(Point2::new(q(n + dx, 3), q(5 * n, 3)));
        v.push(Point2::new(q(-n + dx, 3), q(5 * n, 3)));
        v
    }

    #[test]
    fn equals_step_by_step_clipping_with_bounded_depth() {
        for n in [4, 16, 64] {
            let (s, c) = (polygon(n, 1), polygon(n, -2));
            // The plain Sutherland-Hodgman sequence, simplified every step.
            let mut chained = simplify_convex(&s);
            for i in 0..c.len() {
                chained = clip_half_plane(&chained, &c[i], &c[(i + 1) % c.len()]);
            }
            let direct = intersect_convex(&s, &c);
            assert_eq!(direct, chained, "n = {n}");
            assert!(direct.len() >= 4);
            // In the filtered kernel every output coordinate is a shallow
            // expression: two original lines intersected.
            let f = |p: &Vec<Point2<Rational>>| -> Vec<Point2<Filtered>> {
                p.iter()
                    .map(|v| {
                        Point2::new(Filtered::from_rational(&v.x), Filtered::from_rational(&v.y))
                    })
                    .collect()
            };
            let out = intersect_convex(&f(&s), &f(&c));
            let depth = out.iter().map(|v| v.x.depth().max(v.y.depth())).max();
            assert!(depth.unwrap_or(0) <= 12, "n = {n}: depth {depth:?}");
        }
    }
}
