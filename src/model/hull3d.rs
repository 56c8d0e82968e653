//! Exact convex hull of points in space.
//!
//! Randomized incremental construction with outside sets: K. L. Clarkson and
//! P. W. Shor, "Applications of random sampling in computational geometry, II",
//! Discrete & Computational Geometry 4 (1989) 387-421, with the outside-set
//! bookkeeping and the discard rule of C. B. Barber, D. P. Dobkin and
//! H. Huhdanpaa, "The Quickhull algorithm for convex hulls", ACM Transactions
//! on Mathematical Software 22(4), 1996, 469-483. The points are inserted in a
//! fixed pseudo-random order (not furthest-first, which would need distances).
//!
//! # Steps
//! 1. Every coordinate is range-checked ([`crate::io::number::check_range`]);
//!    duplicate positions are dropped, keeping the first appearance.
//! 2. Initial tetrahedron: the lexicographically smallest and largest points,
//!    the first point not on their line, the first point off the plane of the
//!    three. Failing that the input is [`HullError::AllCollinear`] or
//!    [`HullError::AllCoplanar`].
//! 3. Every other point goes into the *outside set* of one face it is strictly
//!    above, or is discarded if it is above none.
//! 4. Each pending point `q` (in a fixed xorshift-shuffled order) is inserted:
//!    the faces strictly visible from `q` (`orient3d > 0`) are found by a
//!    search from its face, removed, and every horizon edge is coned to `q`.
//!    The points of the removed faces' outside sets move to the first new face
//!    they are strictly above, or are discarded.
//! 5. Output: adjacent coplanar triangles are merged into facets, each facet's
//!    boundary is walked and its straight (collinear) vertices dropped; what is
//!    left are the extreme points.
//!
//! # Invariants
//! * The working hull is a closed triangulated surface, every triangle
//!   non-degenerate and counter-clockwise seen from outside, every inserted
//!   point weakly below every triangle plane (so it is the boundary of the hull
//!   of the inserted points; coplanar adjacent triangles are allowed).
//! * Every pending point is in exactly one outside set, that of a live face it
//!   is strictly above. A discarded point is weakly below all faces of the
//!   working hull, hence inside the final hull: a point above a removed face and
//!   weakly below every new face lies in the cone from `q` over the old hull and
//!   on `q`'s side of a removed face plane, so in the hull of the old hull and
//!   `q` (the Quickhull argument).
//! * The visible faces form a disk (the facets of a polytope visible from an
//!   outside point form a ball), so the horizon is one simple cycle; a new
//!   triangle is never degenerate, since `q` on the line of a horizon edge
//!   would be in the plane of the visible face through it. Violations are
//!   reported as [`HullError::Internal`], never a panic.
//!
//! # Output
//! Vertices are exactly the extreme points (strict corners) of the hull, in
//! the order of their first appearance in the input. Each face loop is
//! counter-clockwise seen from outside and starts at its smallest vertex
//! index; faces are sorted lexicographically by their loops. With
//! [`HullFaces::Merged`] every face is a maximal planar convex polygon with no
//! collinear vertices; with [`HullFaces::Triangulated`] every merged face is
//! replaced, in place, by the fan of triangles from its first vertex (so
//! adjacent coplanar triangles occur). The result is validated by
//! [`ConvexPolyhedron::new`].
//!
//! # Predicates
//! `orient3d` for visibility, coplanarity of adjacent triangles and
//! straightness of facet corners (against a point off the facet plane). It is
//! the kernel's exact `orient3d`; points with small homogeneous integer
//! coordinates (below 2^30) are cached in that form and use the kernel's
//! exact `i128` fast path ([`SmallPoint`]). Besides: exact equality and lexicographic comparison of
//! coordinates, and one exact cross-product zero test for collinearity while
//! choosing the initial tetrahedron. No floating-point decisions.
//!
//! # Cost
//! With a full conflict graph, random insertion order gives expected
//! `O(n log n)` work (Clarkson and Shor); this outside-set variant behaves
//! alike in practice: in release, 5000 binary64 points on a sphere take about
//! 0.2 s, 5000 exact rational ones (small denominators) about 0.03 s.
//! [`ConvexPolyhedron::new`] then checks every vertex against every face
//! plane (`O(V F)`), which dominates for hulls with many vertices.

use crate::kernel::{orient3d, Filtered, Point3, Rational, Scalar, Sign, SmallPoint};
use crate::model::polyhedron::ConvexPolyhedron;
use std::cmp::Ordering;
use std::collections::HashMap;

/// How hull faces are reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum HullFaces {
    /// Maximal planar convex polygons, without collinear vertices.
    #[default]
    Merged,
    /// Triangles: each merged face fanned from its first vertex.
    Triangulated,
}

/// Why a 3D convex hull cannot be built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum HullError {
    /// Fewer than 4 distinct points (duplicates count once).
    #[error("a 3D hull needs at least 4 distinct points, got {count}")]
    TooFewPoints {
        /// Number of distinct points given.
        count: usize,
    },
    /// All points lie on one line.
    #[error("all points are collinear: the hull has zero volume")]
    AllCollinear,
    /// All points lie in one plane (and not on one line).
    #[error("all points are coplanar: the hull has zero volume")]
    AllCoplanar,
    /// A coordinate is outside the accepted range.
    #[error("point {index}: coordinate {axis} is out of range (0 or 2^-512 <= |x| <= 2^512)")]
    CoordinateOutOfRange {
        /// Index of the point in the input.
        index: usize,
        /// Axis (0 = x, 1 = y, 2 = z).
        axis: usize,
    },
    /// A broken invariant (a bug; please report the input).
    #[error("internal error in the 3D hull: {0}")]
    Internal(String),
}

impl ConvexPolyhedron<Rational> {
    /// The convex hull of `points` with merged faces (see [`convex_hull_3d`]).
    pub fn hull(points: &[Point3<Rational>]) -> Result<Self, HullError> {
        convex_hull_3d(points, HullFaces::Merged)
    }
}

/// The exact convex hull of `points` as a validated polyhedron.
///
/// Vertices are the extreme points only, in the order of their first
/// appearance in `points`; faces are counter-clockwise seen from outside, each
/// starting at its smallest vertex index, sorted lexicographically (see the
/// module docs for [`HullFaces`]). Duplicates, collinear and coplanar subsets
/// are allowed; the whole set must span space.
pub fn convex_hull_3d(
    points: &[Point3<Rational>],
    faces: HullFaces,
) -> Result<ConvexPolyhedron<Rational>, HullError> {
    convex_hull_both(points, faces).map(|(exact, _)| exact)
}

/// [`convex_hull_3d`] with the polyhedron's fast twin (as
/// `ConvexPolyhedron::validated` gives it).
pub(crate) fn convex_hull_both(
    points: &[Point3<Rational>],
    faces: HullFaces,
) -> Result<(ConvexPolyhedron<Rational>, crate::model::polyhedron::Twin), HullError> {
    let (vertices, loops) = hull_loops(points, faces)?;
    ConvexPolyhedron::validated_hull(vertices, loops)
        .map_err(|e| HullError::Internal(format!("the hull failed validation: {e}")))
}

fn internal(what: &str) -> HullError {
    HullError::Internal(what.to_string())
}

/// Output vertices and face loops (vertex indices).
pub(crate) type Loops = (Vec<Point3<Rational>>, Vec<Vec<usize>>);

/// Vertices and face loops of the hull (before validation).
pub(crate) fn hull_loops(
    points: &[Point3<Rational>],
    faces: HullFaces,
) -> Result<Loops, HullError> {
    for (index, p) in points.iter().enumerate() {
        for axis in 0..3 {
            if crate::io::number::check_range(p.coord(axis)).is_err() {
                return Err(HullError::CoordinateOutOfRange { index, axis });
            }
        }
    }
    let distinct = distinct_in_order(points);
    if distinct.len() < 4 {
        return Err(HullError::TooFewPoints {
            count: distinct.len(),
        });
    }
    let orient = Orient::new(points);
    let simplex = initial_simplex(&orient.pts, &distinct)?;
    let (mut builder, order) = start(orient, simplex, &distinct);
    for q in order {
        builder.insert(q)?;
    }
    let facets = builder.facets()?;
    Ok(relabel(points, facets, faces))
}

/// The start of the incremental construction: the simplex, every other
/// distinct point assigned to a facet it is outside of, and the order in
/// which they are inserted (shuffled).
fn start(orient: Orient, simplex: [usize; 4], distinct: &[usize]) -> (Builder, Vec<usize>) {
    let mut builder = Builder::new(orient, simplex);
    let mut order: Vec<usize> = distinct
        .iter()
        .copied()
        .filter(|i| !simplex.contains(i))
        .collect();
    builder.assign_initial(&order);
    shuffle(&mut order);
    (builder, order)
}

/// Indices of the first appearance of each distinct position, in input order.
fn distinct_in_order(points: &[Point3<Rational>]) -> Vec<usize> {
    let mut seen: HashMap<(&Rational, &Rational, &Rational), ()> =
        HashMap::with_capacity(points.len());
    let mut out = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        if seen.insert((&p.x, &p.y, &p.z), ()).is_none() {
            out.push(i);
        }
    }
    out
}

/// Four non-coplanar points `[a, b, c, d]` with `orient3d(a, b, c, d) < 0`
/// (`pts` the filtered copies of the input points: every sign is exact).
fn initial_simplex(pts: &[Point3<Filtered>], distinct: &[usize]) -> Result<[usize; 4], HullError> {
    let mut lo = distinct[0];
    let mut hi = distinct[0];
    for &i in distinct {
        if pts[i].lex_cmp(&pts[lo]) == Ordering::Less {
            lo = i;
        }
        if pts[i].lex_cmp(&pts[hi]) == Ordering::Greater {
            hi = i;
        }
    }
    let u = pts[hi].sub(&pts[lo]);
    let c = distinct
        .iter()
        .copied()
        .find(|&i| !u.cross(&pts[i].sub(&pts[lo])).is_zero())
        .ok_or(HullError::AllCollinear)?;
    let (d, s) = distinct
        .iter()
        .map(|&i| (i, orient3d(&pts[lo], &pts[hi], &pts[c], &pts[i])))
        .find(|&(_, s)| s != Sign::Zero)
        .ok_or(HullError::AllCoplanar)?;
    Ok(if s == Sign::Negative {
        [lo, hi, c, d]
    } else {
        [lo, c, hi, d]
    })
}

/// A fixed-seed xorshift64 Fisher-Yates shuffle (deterministic output).
fn shuffle(v: &mut [usize]) {
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    for i in (1..v.len()).rev() {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let j = (state % (i as u64 + 1)) as usize;
        v.swap(i, j);
    }
}

const NONE: usize = usize::MAX;

/// `orient3d` on indexed points, with the kernel's exact small-integer fast
/// path ([`SmallPoint`]) cached per point; anything else goes to the
/// filtered kernel's [`orient3d`] on the points converted once (a
/// floating-point filter whose uncertain cases are decided exactly, so every
/// sign is the exact one).
struct Orient {
    pts: Vec<Point3<Filtered>>,
    small: Vec<Option<SmallPoint>>,
}

impl Orient {
    fn new(pts: &[Point3<Rational>]) -> Self {
        Orient {
            pts: filtered_points(pts),
            small: pts.iter().map(SmallPoint::of).collect(),
        }
    }

    /// The sign of `orient3d(pts[a], pts[b], pts[c], pts[d])`.
    fn sign(&self, a: usize, b: usize, c: usize, d: usize) -> Sign {
        if let (Some(ra), Some(rb), Some(rc), Some(rd)) =
            (self.small[a], self.small[b], self.small[c], self.small[d])
        {
            return SmallPoint::orient3d(&ra, &rb, &rc, &rd);
        }
        orient3d(&self.pts[a], &self.pts[b], &self.pts[c], &self.pts[d])
    }
}

/// Exact points as filtered ones (each coordinate an enclosure with its
/// exact value behind it).
pub(crate) fn filtered_points(pts: &[Point3<Rational>]) -> Vec<Point3<Filtered>> {
    pts.iter()
        .map(|p| {
            Point3::new(
                Filtered::from_rational(&p.x),
                Filtered::from_rational(&p.y),
                Filtered::from_rational(&p.z),
            )
        })
        .collect()
}

/// A triangle of the working hull.
struct Tri {
    /// Point indices, counter-clockwise seen from outside.
    v: [usize; 3],
    /// `nbr[i]` is the triangle across the edge `v[i] -> v[i + 1]`.
    nbr: [usize; 3],
    alive: bool,
    /// Pending points strictly above this triangle's plane.
    outside: Vec<usize>,
}

struct Builder {
    orient: Orient,
    simplex: [usize; 4],
    tris: Vec<Tri>,
    /// Per point: the face whose outside set holds it, or `NONE`.
    assigned: Vec<usize>,
    /// Per triangle: the insertion that classified it last, and how.
    seen: Vec<u64>,
    visible: Vec<bool>,
    stamp: u64,
    /// Per point: the new triangle whose horizon edge starts there.
    start_at: Vec<usize>,
    start_stamp: Vec<u64>,
}

impl Builder {
    fn new(orient: Orient, simplex: [usize; 4]) -> Self {
        let n = orient.pts.len();
        let mut b = Builder {
            orient,
            simplex,
            tris: Vec::new(),
            assigned: vec![NONE; n],
            seen: Vec::new(),
            visible: Vec::new(),
            stamp: 0,
            start_at: vec![NONE; n],
            start_stamp: vec![0; n],
        };
        let [a, bb, c, d] = simplex;
        // orient3d(a, b, c, d) < 0: d is inside the face (a, b, c).
        let faces = [[a, bb, c], [a, d, bb], [bb, d, c], [c, d, a]];
        let mut edge: HashMap<(usize, usize), usize> = HashMap::new();
        for (t, f) in faces.iter().enumerate() {
            for i in 0..3 {
                edge.insert((f[i], f[(i + 1) % 3]), t);
            }
        }
        for f in faces {
            let mut nbr = [NONE; 3];
            for (i, n) in nbr.iter_mut().enumerate() {
                *n = edge.get(&(f[(i + 1) % 3], f[i])).copied().unwrap_or(NONE);
            }
            b.push_tri(f, nbr);
        }
        b
    }

    fn push_tri(&mut self, v: [usize; 3], nbr: [usize; 3]) -> usize {
        self.tris.push(Tri {
            v,
            nbr,
            alive: true,
            outside: Vec::new(),
        });
        self.seen.push(0);
        self.visible.push(false);
        self.tris.len() - 1
    }

    /// Side of point `p` against triangle `t`'s plane (positive: outside).
    fn side(&self, t: usize, p: usize) -> Sign {
        let [a, b, c] = self.tris[t].v;
        self.orient.sign(a, b, c, p)
    }

    /// Puts `p` in the outside set of the first of `candidates` it is strictly
    /// above, or marks it discarded.
    fn assign(&mut self, p: usize, candidates: std::ops::Range<usize>) {
        self.assigned[p] = NONE;
        for t in candidates {
            if self.side(t, p) == Sign::Positive {
                self.assigned[p] = t;
                self.tris[t].outside.push(p);
                return;
            }
        }
    }

    fn assign_initial(&mut self, points: &[usize]) {
        for &p in points {
            self.assign(p, 0..4);
        }
    }

    /// Inserts pending point `q` (a no-op if it was discarded).
    fn insert(&mut self, q: usize) -> Result<(), HullError> {
        let f0 = self.assigned[q];
        if f0 == NONE {
            return Ok(());
        }
        if !self.tris[f0].alive {
            return Err(internal("a pending point is assigned to a removed face"));
        }
        self.stamp += 1;
        let stamp = self.stamp;
        // The visible faces (a disk containing f0) and the horizon edges.
        self.seen[f0] = stamp;
        self.visible[f0] = true;
        let mut stack = vec![f0];
        let mut dead = vec![f0];
        let mut horizon: Vec<(usize, usize)> = Vec::new();
        while let Some(t) = stack.pop() {
            for i in 0..3 {
                let g = self.tris[t].nbr[i];
                if g >= self.tris.len() || !self.tris[g].alive {
                    return Err(internal("a face has a missing neighbour"));
                }
                if self.seen[g] != stamp {
                    self.seen[g] = stamp;
                    let vis = self.side(g, q) == Sign::Positive;
                    self.visible[g] = vis;
                    if vis {
                        stack.push(g);
                        dead.push(g);
                    }
                }
                if !self.visible[g] {
                    horizon.push((t, i));
                }
            }
        }
        // Cone the horizon to q.
        let first_new = self.tris.len();
        for &(t, i) in &horizon {
            let a = self.tris[t].v[i];
            let b = self.tris[t].v[(i + 1) % 3];
            let g = self.tris[t].nbr[i];
            let n = self.tris.len();
            let j = (0..3)
                .find(|&j| self.tris[g].v[j] == b && self.tris[g].v[(j + 1) % 3] == a)
                .ok_or_else(|| internal("neighbouring faces do not share their edge"))?;
            self.tris[g].nbr[j] = n;
            if self.start_stamp[a] == stamp {
                return Err(internal("the horizon is not a simple cycle"));
            }
            self.start_stamp[a] = stamp;
            self.start_at[a] = n;
            self.push_tri([a, b, q], [g, NONE, NONE]);
        }
        for n in first_new..self.tris.len() {
            let b = self.tris[n].v[1];
            if self.start_stamp[b] != stamp {
                return Err(internal("the horizon is not closed"));
            }
            let m = self.start_at[b];
            self.tris[n].nbr[1] = m;
            self.tris[m].nbr[2] = n;
        }
        if self.tris[first_new..].iter().any(|t| t.nbr[2] == NONE) {
            return Err(internal("the horizon is not one cycle"));
        }
        // Remove the visible faces and redistribute their outside sets.
        self.assigned[q] = NONE;
        for &t in &dead {
            self.tris[t].alive = false;
        }
        let new_faces = first_new..self.tris.len();
        for &t in &dead {
            let outside = std::mem::take(&mut self.tris[t].outside);
            for r in outside {
                if r != q {
                    self.assign(r, new_faces.clone());
                }
            }
        }
        Ok(())
    }

    /// The facets of the final hull: loops of extreme points (input indices),
    /// counter-clockwise seen from outside.
    fn facets(&self) -> Result<Vec<Vec<usize>>, HullError> {
        let n = self.tris.len();
        let mut parent: Vec<usize> = (0..n).collect();
        fn find(parent: &mut [usize], mut x: usize) -> usize {
            while parent[x] != x {
                parent[x] = parent[parent[x]];
                x = parent[x];
            }
            x
        }
        let alive: Vec<usize> = (0..n).filter(|&t| self.tris[t].alive).collect();
        for &t in &alive {
            for i in 0..3 {
                let g = self.tris[t].nbr[i];
                if g >= n || !self.tris[g].alive {
                    return Err(internal("a hull face has a missing neighbour"));
                }
                if g < t {
                    continue;
                }
                let (a, b) = (self.tris[t].v[i], self.tris[t].v[(i + 1) % 3]);
                let opp = self.tris[g]
                    .v
                    .iter()
                    .copied()
                    .find(|&x| x != a && x != b)
                    .ok_or_else(|| internal("a degenerate hull triangle"))?;
                match self.side(t, opp) {
                    Sign::Zero => {
                        let (rt, rg) = (find(&mut parent, t), find(&mut parent, g));
                        parent[rt.max(rg)] = rt.min(rg);
                    }
                    Sign::Negative => {}
                    Sign::Positive => return Err(internal("the hull has a reflex edge")),
                }
            }
        }
        // Group the triangles by facet, in order of their first triangle.
        let mut group_of = vec![NONE; n];
        let mut groups: Vec<Vec<usize>> = Vec::new();
        for &t in &alive {
            let r = find(&mut parent, t);
            if group_of[r] == NONE {
                group_of[r] = groups.len();
                groups.push(Vec::new());
            }
            groups[group_of[r]].push(t);
        }
        let mut facets = Vec::with_capacity(groups.len());
        for group in &groups {
            let root = find(&mut parent, group[0]);
            // Boundary edges of the facet, chained into one loop.
            let mut next: HashMap<usize, usize> = HashMap::new();
            for &t in group {
                for i in 0..3 {
                    if find(&mut parent, self.tris[t].nbr[i]) != root {
                        let (a, b) = (self.tris[t].v[i], self.tris[t].v[(i + 1) % 3]);
                        if next.insert(a, b).is_some() {
                            return Err(internal("a facet boundary is not a simple loop"));
                        }
                    }
                }
            }
            let start = next
                .keys()
                .copied()
                .min()
                .ok_or_else(|| internal("a facet has no boundary"))?;
            let mut cycle = vec![start];
            let mut cur = start;
            loop {
                cur = *next
                    .get(&cur)
                    .ok_or_else(|| internal("a facet boundary is open"))?;
                if cur == start {
                    break;
                }
                if cycle.len() >= next.len() {
                    return Err(internal("a facet boundary is not one loop"));
                }
                cycle.push(cur);
            }
            if cycle.len() != next.len() {
                return Err(internal("a facet boundary is not one loop"));
            }
            // A point strictly below the facet plane: one of the tetrahedron's.
            let off = self
                .simplex
                .iter()
                .copied()
                .find(|&s| self.side(group[0], s) != Sign::Zero)
                .ok_or_else(|| internal("a facet contains the initial tetrahedron"))?;
            let k = cycle.len();
            let corners: Vec<usize> = (0..k)
                .filter(|&i| {
                    let (u, v, w) = (cycle[(i + k - 1) % k], cycle[i], cycle[(i + 1) % k]);
                    self.orient.sign(u, v, w, off) != Sign::Zero
                })
                .map(|i| cycle[i])
                .collect();
            if corners.len() < 3 {
                return Err(internal("a facet has fewer than 3 corners"));
            }
            facets.push(corners);
        }
        Ok(facets)
    }
}

/// Output vertices (corners in input order) and canonical face loops.
fn relabel(pts: &[Point3<Rational>], facets: Vec<Vec<usize>>, mode: HullFaces) -> Loops {
    let mut used: Vec<usize> = facets.iter().flatten().copied().collect();
    used.sort_unstable();
    used.dedup();
    let mut index = vec![NONE; pts.len()];
    for (k, &i) in used.iter().enumerate() {
        index[i] = k;
    }
    let mut loops: Vec<Vec<usize>> = facets
        .into_iter()
        .map(|f| {
            let mut l: Vec<usize> = f.iter().map(|&i| index[i]).collect();
            if let Some(m) = (0..l.len()).min_by_key(|&k| l[k]) {
                l.rotate_left(m);
            }
            l
        })
        .collect();
    loops.sort();
    if mode == HullFaces::Triangulated {
        loops = loops
            .iter()
            .flat_map(|l| (1..l.len() - 1).map(move |k| vec![l[0], l[k], l[k + 1]]))
            .collect();
    }
    let vertices = used.iter().map(|&i| pts[i].clone()).collect();
    (vertices, loops)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::test_values::p;

    #[test]
    fn distinct_keeps_first_appearance() {
        let pts = vec![p(1, 0, 0), p(0, 0, 0), p(1, 0, 0), p(0, 0, 0), p(2, 0, 0)];
        assert_eq!(distinct_in_order(&pts), vec![0, 1, 4]);
    }

    #[test]
    fn initial_simplex_is_negatively_oriented() {
        let pts = [p(0, 0, 0), p(1, 0, 0), p(0, 1, 0), p(0, 0, 1), p(0, 0, -1)];
        for order in [[0, 1, 2, 3], [0, 1, 2, 4], [3, 2, 1, 0], [4, 0, 2, 1]] {
            let sub: Vec<_> = order.iter().map(|&i| pts[i].clone()).collect();
            let [a, b, c, d] = initial_simplex(&filtered_points(&sub), &[0, 1, 2, 3]).unwrap();
            assert_eq!(orient3d(&sub[a], &sub[b], &sub[c], &sub[d]), Sign::Negative);
        }
    }

    #[test]
    fn initial_simplex_degenerate() {
        let line: Vec<_> = (0..5).map(|i| p(i, 2 * i, 3 * i)).collect();
        assert_eq!(
            initial_simplex(&filtered_points(&line), &[0, 1, 2, 3, 4]),
            Err(HullError::AllCollinear)
        );
        let plane: Vec<_> = (0..5).map(|i| p(i, i * i, 7)).collect();
        assert_eq!(
            initial_simplex(&filtered_points(&plane), &[0, 1, 2, 3, 4]),
            Err(HullError::AllCoplanar)
        );
    }

    /// The integer fast path agrees with the kernel's orient3d, including
    /// values at the edge of its range and points that take the slow path.
    #[test]
    fn fast_orientation_agrees_with_kernel() {
        let mut rng = crate::rng::SplitMix64(0xdead_beef);
        let mut pts = Vec::new();
        for k in 0..400u64 {
            let mut c = |_: usize| {
                let r = rng.next_u64();
                let (num, den): (i64, i64) = match k % 4 {
                    0 => ((r % 7) as i64 - 3, 1),
                    1 => ((r % (1 << 29)) as i64 * if r & 1 == 0 { 1 } else { -1 }, 1),
                    2 => ((r % 2001) as i64 - 1000, (r >> 40) as i64 % 97 + 1),
                    _ => ((r % (1 << 31)) as i64 - (1 << 30), (r >> 33) as i64 % 5 + 1),
                };
                Rational::new(num.into(), den.into())
            };
            pts.push(Point3::new(c(0), c(1), c(2)));
        }
        // Exactly coplanar quadruples too: d = a + (b - a) * 2 + (c - a) * 3.
        for k in 0..40 {
            let (a, b, c) = (&pts[k], &pts[k + 1], &pts[k + 2]);
            let two = Rational::from_integer(2.into());
            let three = Rational::from_integer(3.into());
            pts.push(a.add(&b.sub(a).scale(&two)).add(&c.sub(a).scale(&three)));
        }
        let o = Orient::new(&pts);
        assert!(o.small.iter().filter(|x| x.is_some()).count() > 100);
        assert!(o.small.iter().filter(|x| x.is_none()).count() > 50);
        let n = pts.len();
        let mut zeros = 0;
        for k in 0..4000 {
            let idx = if k < 40 {
                [k, k + 1, k + 2, 400 + k]
            } else {
                let mut r = || (rng.next_u64() % n as u64) as usize;
                [r(), r(), r(), r()]
            };
            let [a, b, c, d] = idx;
            let expected = crate::kernel::orient3d(&pts[a], &pts[b], &pts[c], &pts[d]);
            assert_eq!(o.sign(a, b, c, d), expected, "{idx:?}");
            zeros += usize::from(expected == Sign::Zero);
        }
        assert!(zeros >= 40);
    }

    #[test]
    fn shuffle_is_a_permutation() {
        let mut v: Vec<usize> = (0..1000).collect();
        shuffle(&mut v);
        assert_ne!(v, (0..1000).collect::<Vec<_>>());
        v.sort_unstable();
        assert_eq!(v, (0..1000).collect::<Vec<_>>());
    }

    /// The working triangulation is closed, consistently linked and locally
    /// convex after every insertion, and no point is lost.
    #[test]
    fn working_hull_invariants() {
        let mut rng = crate::rng::SplitMix64(7);
        let mut rnd = || rng.within(3);
        let pts: Vec<_> = (0..120).map(|_| p(rnd(), rnd(), rnd())).collect();
        let distinct = distinct_in_order(&pts);
        let orient = Orient::new(&pts);
        let simplex = initial_simplex(&orient.pts, &distinct).unwrap();
        let (mut b, order) = start(orient, simplex, &distinct);
        let mut inserted: Vec<usize> = simplex.to_vec();
        for q in order {
            b.insert(q).unwrap();
            inserted.push(q);
            for (t, tri) in b.tris.iter().enumerate().filter(|(_, t)| t.alive) {
                for i in 0..3 {
                    let g = &b.tris[tri.nbr[i]];
                    assert!(g.alive);
                    let j = (0..3).find(|&j| g.nbr[j] == t).unwrap();
                    assert_eq!((g.v[j], g.v[(j + 1) % 3]), (tri.v[(i + 1) % 3], tri.v[i]));
                }
                for &r in &inserted {
                    assert_ne!(b.side(t, r), Sign::Positive);
                }
                for &r in &tri.outside {
                    assert_eq!(b.assigned[r], t);
                    assert_eq!(b.side(t, r), Sign::Positive);
                }
            }
            // Points not yet inserted and not pending are inside or on.
            for &r in &distinct {
                if b.assigned[r] == NONE {
                    for (t, _) in b.tris.iter().enumerate().filter(|(_, t)| t.alive) {
                        assert_ne!(b.side(t, r), Sign::Positive, "point {r} lost");
                    }
                }
            }
        }
    }

    #[test]
    fn triangulated_fans_merged_faces() {
        let pts = vec![
            p(0, 0, 0),
            p(2, 0, 0),
            p(2, 2, 0),
            p(0, 2, 0),
            p(1, 1, 3),
            p(1, 1, 0),
            p(1, 0, 0),
        ];
        let (v, merged) = hull_loops(&pts, HullFaces::Merged).unwrap();
        assert_eq!(v.len(), 5);
        // Square base (0, 3, 2, 1 seen from below) and four triangles.
        assert_eq!(
            merged,
            vec![
                vec![0, 1, 4],
                vec![0, 3, 2, 1],
                vec![0, 4, 3],
                vec![1, 2, 4],
                vec![2, 3, 4]
            ]
        );
        let (_, tri) = hull_loops(&pts, HullFaces::Triangulated).unwrap();
        assert_eq!(
            tri,
            vec![
                vec![0, 1, 4],
                vec![0, 3, 2],
                vec![0, 2, 1],
                vec![0, 4, 3],
                vec![1, 2, 4],
                vec![2, 3, 4]
            ]
        );
    }
}
