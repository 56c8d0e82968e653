//! Convex hull of points in a chart (Andrew's monotone chain).
//!
//! A. M. Andrew, "Another efficient algorithm for convex hulls in two
//! dimensions", Information Processing Letters 9 (1979) 216-219.
//!
//! Output: a canonical convex region (see [`crate::polygon`]): strictly
//! convex and counter-clockwise, or one or two points for degenerate input.
//! Predicates: `orient2d` and lexicographic comparison only; no construction,
//! so with the exact scalar the hull is exact.

use crate::kernel::{orient2d, Point2, Scalar, Sign};

/// The convex hull of `points`.
pub fn convex_hull<N: Scalar>(points: &[Point2<N>]) -> Vec<Point2<N>> {
    let mut pts: Vec<Point2<N>> = points.to_vec();
    pts.sort_by(|a, b| a.lex_cmp(b));
    pts.dedup();
    if pts.len() <= 2 {
        return pts;
    }
    let mut hull: Vec<Point2<N>> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Point2<N>>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for p in iter {
            while hull.len() >= start + 2
                && orient2d(&hull[hull.len() - 2], &hull[hull.len() - 1], p) != Sign::Positive
            {
                hull.pop();
            }
            hull.push(p.clone());
        }
        hull.pop(); // the last point starts the other chain
    }
    if hull.len() == 2 && hull[0] == hull[1] {
        hull.pop();
    }
    hull
}
