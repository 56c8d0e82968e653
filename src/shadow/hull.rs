//! Convex hull of points in a chart (Andrew's monotone chain).
//!
//! A. M. Andrew, "Another efficient algorithm for convex hulls in two
//! dimensions", Information Processing Letters 9 (1979) 216-219.
//!
//! Output: a canonical convex region (see [`crate::model::polygon`]): strictly
//! convex and counter-clockwise, or one or two points for degenerate input.
//! Predicates: `orient2d` and lexicographic comparison only; no construction,
//! so with the exact scalar the hull is exact.

use crate::kernel::{orient2d, Point2, Scalar, Sign};

/// The convex hull of `points`.
pub fn convex_hull<N: Scalar>(points: &[Point2<N>]) -> Vec<Point2<N>> {
    hull_indices(points)
        .into_iter()
        .map(|i| points[i].clone())
        .collect()
}

/// [`convex_hull`] as indices into `points` (of equal points, the one that
/// comes first in `points` stands for all): the pipeline follows the hull's
/// vertices back to the occluder vertices they are images of
/// (`crate::shadow::origins`).
pub fn hull_indices<N: Scalar>(points: &[Point2<N>]) -> Vec<usize> {
    let mut pts: Vec<usize> = (0..points.len()).collect();
    // (a stable sort: equal points keep their order, so dedup keeps the first)
    pts.sort_by(|&a, &b| points[a].lex_cmp(&points[b]));
    pts.dedup_by(|a, b| points[*a] == points[*b]);
    if pts.len() <= 2 {
        return pts;
    }
    let mut hull: Vec<usize> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &usize>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && orient2d(
                    &points[hull[hull.len() - 2]],
                    &points[hull[hull.len() - 1]],
                    &points[p],
                ) != Sign::Positive
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop(); // the last point starts the other chain
    }
    if hull.len() == 2 && points[hull[0]] == points[hull[1]] {
        hull.pop();
    }
    hull
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::Rational;
    use crate::model::polygon::simplify_convex;
    use crate::rng::SplitMix64;
    use crate::shadow::clip::{intersect_canonical, intersect_convex};

    /// Points of a small lattice (so duplicates and collinear triples are
    /// frequent), from a seeded stream.
    fn lattice_points(rng: &mut SplitMix64, n: usize) -> Vec<Point2<Rational>> {
        (0..n)
            .map(|_| {
                let mut next = || Rational::from_integer((rng.below(7) as i64 - 3).into());
                Point2::new(next(), next())
            })
            .collect()
    }

    /// The shadow pipeline passes the hull and the intersection on without
    /// simplifying them again, so both must already have the canonical
    /// shape that `simplify_convex` gives.
    #[test]
    fn hull_and_intersection_are_already_canonical() {
        let mut s = SplitMix64(0x9e37_79b9_7f4a_7c15);
        let mut shapes = [0usize; 4];
        for round in 0..400 {
            let a = lattice_points(&mut s, 1 + round % 9);
            let b = lattice_points(&mut s, 3 + round % 7);
            let ha = convex_hull(&a);
            let hb = convex_hull(&b);
            assert_eq!(simplify_convex(&ha), ha, "hull of {a:?}");
            shapes[ha.len().min(3)] += 1;
            if hb.len() >= 3 {
                let i = intersect_canonical(&ha, &hb);
                assert_eq!(simplify_convex(&i), i);
                assert_eq!(i, intersect_convex(&ha, &hb));
            }
        }
        // points, segments and polygons all occurred
        assert!(
            shapes[1] > 0 && shapes[2] > 0 && shapes[3] > 0,
            "{shapes:?}"
        );
    }
}
