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

use crate::kernel::{orient2d, Point2, Rational, Scalar, Sign};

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
    crate::kernel::pairwise(terms, |a, b| a + b).unwrap_or_else(N::zero)
}

/// Brings a cycle of points that bounds a convex region (in either
/// orientation, possibly with repeated or collinear vertices, possibly
/// degenerate) into the canonical shape described in the module docs,
/// starting at its lexicographically smallest chart point.
pub fn simplify_convex<N: Scalar>(pts: &[Point2<N>]) -> Vec<Point2<N>> {
    simplified_indices(pts)
        .into_iter()
        .map(|i| pts[i].clone())
        .collect()
}

/// [`simplify_convex`] as the indices into `pts` of the points it keeps, in
/// its order (of equal points, the first of a run is kept): the shadow
/// pipeline follows its vertices through it to know where each comes from
/// (`crate::shadow::origins`).
pub fn simplified_indices<N: Scalar>(pts: &[Point2<N>]) -> Vec<usize> {
    let mut v: Vec<usize> = Vec::with_capacity(pts.len());
    for (i, p) in pts.iter().enumerate() {
        if v.last().map(|&j| &pts[j]) != Some(p) {
            v.push(i);
        }
    }
    while v.len() > 1 && pts[v[0]] == pts[v[v.len() - 1]] {
        v.pop();
    }
    let lex = |a: usize, b: usize| pts[a].lex_cmp(&pts[b]);
    if v.len() <= 2 {
        v.sort_by(|&a, &b| lex(a, b));
        return v;
    }
    // The orientation of a convex cycle is the sign of any turn that is not
    // straight (all turns of a convex cycle agree or are zero); it equals the
    // sign of the area, which would be a long sum of products to decide.
    let n = v.len();
    let turn = |v: &[usize], i: usize| {
        let n = v.len();
        orient2d(&pts[v[(i + n - 1) % n]], &pts[v[i]], &pts[v[(i + 1) % n]])
    };
    let area = (0..n)
        .map(|i| turn(&v, i))
        .find(|&s| s != Sign::Zero)
        .unwrap_or(Sign::Zero);
    if area == Sign::Zero {
        // All collinear (a convex cycle of zero area): keep the extremes.
        let (mut lo, mut hi) = (v[0], v[0]);
        for &p in &v {
            if lex(p, lo).is_lt() {
                lo = p;
            }
            if lex(p, hi).is_gt() {
                hi = p;
            }
        }
        return if pts[lo] == pts[hi] {
            vec![lo]
        } else {
            vec![lo, hi]
        };
    }
    if area == Sign::Negative {
        v.reverse();
    }
    // Remove vertices where the boundary goes straight on.
    let mut changed = true;
    while changed && v.len() >= 3 {
        changed = false;
        for i in 0..v.len() {
            if turn(&v, i) == Sign::Zero {
                changed = true;
                // drop v[i]; the next test sees the reduced cycle
                v.remove(i);
                break;
            }
        }
    }
    if let Some(k) = (0..v.len()).min_by(|&a, &b| lex(v[a], v[b])) {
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

/// Whether every vertex of the closed loop `pts` lies in the closed left
/// half-plane of every edge line (a convex polygon traversed once
/// counter-clockwise, collinear vertices allowed), decided in linear time.
/// `false` is also returned for loops this test does not vouch for
/// (repeated consecutive points, a loop with no turn); callers that need
/// the offending (edge, vertex) pair run the quadratic scan then, so the
/// answer is only ever used in the direction "true: the scan finds nothing".
///
/// The loop is accepted when (a) every turn is to the left or straight on
/// (`orient2d >= 0`, and a straight turn does not reverse the direction) and
/// (b) the edge directions turn exactly once around: each turn is an angle
/// in [0, pi), so the directions wrap past the direction +x exactly once per
/// full turn, and a wrap is an edge going down (dy < 0) followed by one that
/// does not. A closed polygon whose turns are all to the left and add up to
/// one full turn is convex (the polygonal case of Fenchel's theorem: total
/// curvature 2 pi only for convex curves), so every vertex is left of every
/// edge. Predicates: `orient2d`, signs of coordinate differences and of a dot
/// product.
pub fn is_convex_loop<N: Scalar>(pts: &[Point2<N>]) -> bool {
    let n = pts.len();
    if n < 3 {
        return false;
    }
    let d: Vec<Point2<N>> = (0..n).map(|k| pts[(k + 1) % n].sub(&pts[k])).collect();
    let mut wraps = 0usize;
    for k in 0..n {
        let (prev, next) = (&d[(k + n - 1) % n], &d[k]);
        match orient2d(&pts[(k + n - 1) % n], &pts[k], &pts[(k + 1) % n]) {
            Sign::Negative => return false,
            Sign::Zero if prev.dot(next).sign() != Sign::Positive => return false,
            _ => {}
        }
        if prev.y.sign() == Sign::Negative && next.y.sign() != Sign::Negative {
            wraps += 1;
        }
    }
    wraps == 1
}

/// The centres of an `n` x `n` grid of cells over the bounding box of a
/// closed polygon (convex, counter-clockwise, as a receiver's), kept when
/// they lie in the closed polygon: cell `(i, j)` has the centre
/// `(x0 + (2i + 1) / 2n (x1 - x0), y0 + (2j + 1) / 2n (y1 - y0))`, exactly.
///
/// Containment is decided exactly: by binary64 enclosures of the edge
/// orientations, and by [`contains`] on the exact values when an
/// enclosure cannot tell (a centre on or next to an edge).
pub fn grid_points(polygon: &[Point2<Rational>], n: u32) -> Vec<Point2<Rational>> {
    use crate::kernel::Interval;
    let n = i64::from(n);
    let xs = polygon.iter().map(|p| p.x.clone());
    let ys = polygon.iter().map(|p| p.y.clone());
    let (Some(x0), Some(x1)) = (xs.clone().min(), xs.max()) else {
        return Vec::new();
    };
    let (Some(y0), Some(y1)) = (ys.clone().min(), ys.max()) else {
        return Vec::new();
    };
    let enc = |p: &Point2<Rational>| (Interval::of_rational(&p.x), Interval::of_rational(&p.y));
    let ring: Vec<(Interval, Interval)> = polygon.iter().map(enc).collect();
    // Some(true): certainly inside (every orientation positive); Some(false):
    // certainly outside (one negative); None: undecided.
    let filtered = |c: (Interval, Interval)| -> Option<bool> {
        if ring.len() < 3 {
            return None;
        }
        let mut all_positive = true;
        for i in 0..ring.len() {
            let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
            let o =
                b.0.sub(a.0)
                    .mul(c.1.sub(a.1))
                    .sub(b.1.sub(a.1).mul(c.0.sub(a.0)));
            match o.sign() {
                Some(Sign::Negative) => return Some(false),
                Some(Sign::Positive) => {}
                _ => all_positive = false,
            }
        }
        all_positive.then_some(true)
    };
    let (dx, dy) = (&x1 - &x0, &y1 - &y0);
    let mut out = Vec::new();
    for i in 0..n {
        let x = &x0 + &dx * Rational::new((2 * i + 1).into(), (2 * n).into());
        for j in 0..n {
            let y = &y0 + &dy * Rational::new((2 * j + 1).into(), (2 * n).into());
            let c = Point2::new(x.clone(), y);
            let inside = match filtered(enc(&c)) {
                Some(v) => v,
                None => contains(polygon, &c),
            };
            if inside {
                out.push(c);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::Rational;

    /// The definition: no vertex strictly right of any edge line.
    fn convex_by_scan(pts: &[Point2<Rational>]) -> bool {
        let n = pts.len();
        (0..n).all(|k| {
            (0..n).all(|m| orient2d(&pts[k], &pts[(k + 1) % n], &pts[m]) != Sign::Negative)
        })
    }

    fn loop_of(v: &[(i64, i64)]) -> Vec<Point2<Rational>> {
        v.iter()
            .map(|&(x, y)| {
                Point2::new(
                    Rational::from_integer(x.into()),
                    Rational::from_integer(y.into()),
                )
            })
            .collect()
    }

    #[test]
    fn named_loops() {
        // a square, with a collinear vertex, and every rotation of its start
        let square = [(0, 0), (2, 0), (2, 2), (0, 2)];
        let with_mid = [(0, 0), (1, 0), (2, 0), (2, 2), (0, 2)];
        for l in [&square[..], &with_mid[..]] {
            for r in 0..l.len() {
                let mut v = l.to_vec();
                v.rotate_left(r);
                assert!(is_convex_loop(&loop_of(&v)), "{v:?}");
            }
        }
        // clockwise, a pentagram (all left turns, two full turns), a spike
        // (a straight turn that reverses), a reflex vertex
        let bad: [&[(i64, i64)]; 4] = [
            &[(0, 0), (0, 2), (2, 2), (2, 0)],
            &[(0, 0), (4, 0), (1, 3), (2, -1), (3, 3)],
            &[(0, 0), (2, 0), (1, 0), (1, 1)],
            &[(0, 0), (4, 0), (4, 4), (2, 1), (0, 4)],
        ];
        for v in bad {
            assert!(!is_convex_loop(&loop_of(v)), "{v:?}");
            assert!(!convex_by_scan(&loop_of(v)), "{v:?}");
        }
    }

    /// On every loop of up to 6 vertices drawn from a small grid, the linear
    /// test never vouches for a loop that the definition rejects, and it
    /// accepts every convex counter-clockwise loop of distinct points and
    /// positive area that the definition accepts.
    #[test]
    fn agrees_with_the_definition_on_small_loops() {
        let mut next = crate::rng::small_ints(0x1234_5678_9abc_def1);
        let (mut accepted, mut convex) = (0, 0);
        for _ in 0..20_000 {
            let n = 3 + next(4) as usize;
            let v: Vec<(i64, i64)> = (0..n).map(|_| (next(4), next(4))).collect();
            let pts = loop_of(&v);
            let fast = is_convex_loop(&pts);
            let slow = convex_by_scan(&pts);
            assert!(!fast || slow, "vouched for a non-convex loop {v:?}");
            // distinct points (as faces and receivers are): a loop that
            // visits its points twice may pass the scan, not this test
            let distinct = (0..n).all(|k| (k + 1..n).all(|m| pts[k] != pts[m]));
            let area = twice_signed_area(&pts).sign() == Sign::Positive;
            if slow && distinct && area {
                convex += 1;
                assert!(fast, "declined the convex loop {v:?}");
            }
            accepted += fast as usize;
        }
        assert!(accepted > 100 && convex > 100, "{accepted} {convex}");
    }
}
