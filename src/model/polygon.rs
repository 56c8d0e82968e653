//! Convex regions of a chart and the checks on them.
//!
//! A *convex region* is a `Vec<Point2>` in one of four shapes: empty; one
//! point; two distinct points (a segment); or three or more vertices forming a
//! strictly convex, counter-clockwise polygon (no repeated vertex, no three
//! consecutive collinear vertices). Every algorithm module returns regions in
//! this shape; [`simplify_convex`] brings a convex vertex cycle into it and
//! [`is_canonical_convex`] checks it (used by tests and debug assertions).
//!
//! Predicates: `orient2d` only.

use crate::kernel::{orient2d, Point2, Scalar, Sign};

/// Twice the signed area of a vertex cycle (positive for counter-clockwise).
///
/// Beyond 16 terms they are added pairwise (a balanced tree), so a lazily
/// evaluated scalar gets an expression of depth O(log n) rather than n.
pub fn twice_signed_area<N: Scalar>(pts: &[Point2<N>]) -> N {
    let n = pts.len();
    if n <= 16 {
        let mut s = N::zero();
        for i in 0..n {
            s = s + pts[i].cross(&pts[(i + 1) % n]);
        }
        return s;
    }
    let terms: Vec<N> = (0..n).map(|i| pts[i].cross(&pts[(i + 1) % n])).collect();
    pairwise_sum(terms)
}

/// Sum of `terms` by pairwise reduction.
fn pairwise_sum<N: Scalar>(mut terms: Vec<N>) -> N {
    if terms.is_empty() {
        return N::zero();
    }
    while terms.len() > 1 {
        let mut next = Vec::with_capacity(terms.len().div_ceil(2));
        let mut it = terms.into_iter();
        while let Some(a) = it.next() {
            next.push(match it.next() {
                Some(b) => a + b,
                None => a,
            });
        }
        terms = next;
    }
    terms.pop().unwrap_or_else(N::zero)
}

/// Brings a cycle of points that bounds a convex region (in either
/// orientation, possibly with repeated or collinear vertices, possibly
/// degenerate) into the canonical shape described in the module docs,
/// starting at its lexicographically smallest chart point.
pub fn simplify_convex<N: Scalar>(pts: &[Point2<N>]) -> Vec<Point2<N>> {
    let mut v: Vec<Point2<N>> = Vec::with_capacity(pts.len());
    for p in pts {
        if v.last() != Some(p) {
            v.push(p.clone());
        }
    }
    while v.len() > 1 && v.first() == v.last() {
        v.pop();
    }
    if v.len() <= 2 {
        v.sort_by(|a, b| a.lex_cmp(b));
        return v;
    }
    // The orientation of a convex cycle is the sign of any turn that is not
    // straight (all turns of a convex cycle agree or are zero); it equals the
    // sign of the area, which would be a long sum of products to decide.
    let n = v.len();
    let area = (0..n)
        .map(|i| orient2d(&v[(i + n - 1) % n], &v[i], &v[(i + 1) % n]))
        .find(|&s| s != Sign::Zero)
        .unwrap_or(Sign::Zero);
    if area == Sign::Zero {
        // All collinear (a convex cycle of zero area): keep the extremes.
        let mut lo = v[0].clone();
        let mut hi = v[0].clone();
        for p in &v {
            if p.lex_cmp(&lo).is_lt() {
                lo = p.clone();
            }
            if p.lex_cmp(&hi).is_gt() {
                hi = p.clone();
            }
        }
        return if lo == hi { vec![lo] } else { vec![lo, hi] };
    }
    if area == Sign::Negative {
        v.reverse();
    }
    // Remove vertices where the boundary goes straight on.
    let mut changed = true;
    while changed && v.len() >= 3 {
        changed = false;
        let n = v.len();
        let mut keep = Vec::with_capacity(n);
        for i in 0..n {
            let prev = &v[(i + n - 1) % n];
            let next = &v[(i + 1) % n];
            if orient2d(prev, &v[i], next) == Sign::Zero {
                changed = true;
                // drop v[i]; the next test sees the reduced cycle
                keep.extend(v[i + 1..].iter().cloned());
                break;
            }
            keep.push(v[i].clone());
        }
        if changed {
            v = keep;
        }
    }
    if let Some(k) = (0..v.len()).min_by(|&a, &b| v[a].lex_cmp(&v[b])) {
        v.rotate_left(k);
    }
    v
}

/// True if `region` has the canonical convex shape (see the module docs).
pub fn is_canonical_convex<N: Scalar>(region: &[Point2<N>]) -> bool {
    match region.len() {
        0 | 1 => true,
        2 => region[0] != region[1],
        n => (0..n).all(|i| {
            let (a, b) = (&region[i], &region[(i + 1) % n]);
            orient2d(a, b, &region[(i + 2) % n]) == Sign::Positive
                && region.iter().all(|p| orient2d(a, b, p) != Sign::Negative)
        }),
    }
}

/// Whether the closed convex region contains `p` (boundary included).
pub fn contains<N: Scalar>(region: &[Point2<N>], p: &Point2<N>) -> bool {
    match region.len() {
        0 => false,
        1 => &region[0] == p,
        2 => {
            let (a, b) = (&region[0], &region[1]);
            orient2d(a, b, p) == Sign::Zero
                && b.sub(a).dot(&p.sub(a)).sign() != Sign::Negative
                && a.sub(b).dot(&p.sub(b)).sign() != Sign::Negative
        }
        n => (0..n).all(|i| orient2d(&region[i], &region[(i + 1) % n], p) != Sign::Negative),
    }
}

/// Whether the convex region `inner` lies in the convex region `outer`.
pub fn region_contains<N: Scalar>(outer: &[Point2<N>], inner: &[Point2<N>]) -> bool {
    inner.iter().all(|p| contains(outer, p))
}
