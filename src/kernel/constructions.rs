//! Constructions: planes, central projection, the receiver chart, line
//! intersections. They build new points; with the exact scalar they are exact.

use super::{Point2, Point3, Scalar, Sign};
use std::cmp::Ordering;

/// An oriented plane `{ p : normal . p = offset }`; the positive side is the
/// side `normal` points to.
#[derive(Debug, Clone)]
pub struct Plane<N> {
    /// Normal vector (not normalised).
    pub normal: Point3<N>,
    /// `normal . p` for points of the plane.
    pub offset: N,
}

impl<N: Scalar> PartialEq for Plane<N> {
    fn eq(&self, o: &Self) -> bool {
        self.normal == o.normal && self.offset == o.offset
    }
}

impl<N: Scalar> Plane<N> {
    /// The plane with `f` applied to every coefficient.
    pub fn map<M: Scalar>(&self, mut f: impl FnMut(&N) -> M) -> Plane<M> {
        Plane {
            normal: self.normal.map(&mut f),
            offset: f(&self.offset),
        }
    }

    /// The plane through `a`, `b`, `c` with normal `(b - a) x (c - a)`.
    pub fn through(a: &Point3<N>, b: &Point3<N>, c: &Point3<N>) -> Self {
        let normal = b.sub(a).cross(&c.sub(a));
        let offset = normal.dot(a);
        Plane { normal, offset }
    }

    /// The plane with the given normal through `p`.
    pub fn with_normal(normal: Point3<N>, p: &Point3<N>) -> Self {
        let offset = normal.dot(p);
        Plane { normal, offset }
    }

    /// `normal . p - offset`: a signed multiple of the distance of `p`.
    pub fn eval(&self, p: &Point3<N>) -> N {
        self.normal.dot(p) - self.offset.clone()
    }

    /// The side of `p`.
    pub fn side(&self, p: &Point3<N>) -> Sign {
        let n = &self.normal;
        N::dot3_minus_sign([&n.x, &n.y, &n.z], [&p.x, &p.y, &p.z], &self.offset)
    }

    /// The same plane with the opposite orientation.
    pub fn flipped(&self) -> Self {
        Plane {
            normal: self.normal.scale(&-N::one()),
            offset: -self.offset.clone(),
        }
    }
}

/// Central projection of `x` from the centre `q` onto `plane`: the point where
/// the line through `q` and `x` meets the plane. `None` when that line is
/// parallel to the plane.
pub fn central_projection<N: Scalar>(
    plane: &Plane<N>,
    q: &Point3<N>,
    x: &Point3<N>,
) -> Option<Point3<N>> {
    N::project(plane, q, x)
}

/// The formula of [`central_projection`]: `q + t (x - q)` with
/// `t = (offset - n . q) / (n . (x - q))`, in the scalar's own arithmetic.
pub fn projection_formula<N: Scalar>(
    plane: &Plane<N>,
    q: &Point3<N>,
    x: &Point3<N>,
) -> Option<Point3<N>> {
    let dir = x.sub(q);
    let den = plane.normal.dot(&dir);
    if den.sign() == Sign::Zero {
        return None;
    }
    let t = (plane.offset.clone() - plane.normal.dot(q)) / den;
    Some(q.add_scaled(&t, &dir))
}

/// Where the lines `a b` and `c d` of a chart meet (`None` if parallel).
pub fn line_intersection<N: Scalar>(
    a: &Point2<N>,
    b: &Point2<N>,
    c: &Point2<N>,
    d: &Point2<N>,
) -> Option<Point2<N>> {
    let mut x = N::line_meet(a, b, c, d)?;
    // On an axis-parallel line the coordinate is known: take it as it is
    // rather than as the value of a longer expression that equals it.
    // (Equal values either way; this keeps the filtered kernel's later
    // comparisons of points on a receiver's edge x = const decided by the
    // intervals, and makes the f64 kernel exact there.)
    if c.x == d.x {
        x.x = c.x.clone();
    } else if a.x == b.x {
        x.x = a.x.clone();
    }
    if c.y == d.y {
        x.y = c.y.clone();
    } else if a.y == b.y {
        x.y = a.y.clone();
    }
    Some(x)
}

/// The formula of [`line_intersection`]: `a + t (b - a)` with
/// `t = ((c - a) x (d - c)) / ((b - a) x (d - c))`, in the scalar's own
/// arithmetic.
pub fn line_meet_formula<N: Scalar>(
    a: &Point2<N>,
    b: &Point2<N>,
    c: &Point2<N>,
    d: &Point2<N>,
) -> Option<Point2<N>> {
    let r = b.sub(a);
    let s = d.sub(c);
    let den = r.cross(&s);
    if den.sign() == Sign::Zero {
        return None;
    }
    let t = c.sub(a).cross(&s) / den;
    Some(a.add_scaled(&t, &r))
}

/// A 2D chart of a plane that keeps orientation: drops the coordinate in which
/// the plane normal is largest (exact comparison of magnitudes) and swaps the
/// remaining two when that normal component is negative, so that a polygon
/// counter-clockwise seen from the positive side of the plane is
/// counter-clockwise in the chart. Lifting back solves the plane equation for
/// the dropped coordinate, so chart and lift are exact inverses on the plane.
#[derive(Debug, Clone)]
pub struct Chart<N> {
    plane: Plane<N>,
    drop: usize,
    u: usize,
    v: usize,
}

impl<N: Scalar> Chart<N> {
    /// The same chart (same axes) with `f` applied to the plane's
    /// coefficients: no decision is taken again.
    pub fn map<M: Scalar>(&self, f: impl FnMut(&N) -> M) -> Chart<M> {
        Chart {
            plane: self.plane.map(f),
            drop: self.drop,
            u: self.u,
            v: self.v,
        }
    }

    /// The chart of `plane`, or `None` if its normal is zero.
    pub fn new(plane: Plane<N>) -> Option<Self> {
        let n = &plane.normal;
        if n.is_zero() {
            return None;
        }
        // The first coordinate of largest magnitude, compared by squares (the
        // same order as magnitudes, without asking signs). When one is known
        // to be larger than both others without exact work, it is that one,
        // and the ties between the others (exact zeros of an axis-aligned
        // normal, costly on the filtered kernels) are never asked.
        let mags = squares(n);
        let drop = known_largest(&mags).unwrap_or_else(|| {
            let mut drop = 0;
            for i in 1..3 {
                if mags[i].cmp_to(&mags[drop]) == Ordering::Greater {
                    drop = i;
                }
            }
            drop
        });
        Some(Self::dropping(plane, drop))
    }

    /// A chart of `plane` for orientations alone: [`Chart::new`]'s when a
    /// largest coordinate of the normal is known without exact work, and
    /// otherwise the chart that drops the first coordinate known to be
    /// non-zero (`None` if the normal is zero).
    ///
    /// Orientations of points of the plane are the same in every chart that
    /// drops a non-zero coordinate: the chart's orientation of `a, b, c` is
    /// the sign of that coordinate of `(b - a) x (c - a)`, a multiple of the
    /// normal, times the coordinate's sign (the swap of the axes). So this
    /// chart answers as `Chart::new`'s, and a tie of magnitudes (the exact
    /// tie of a normal such as `(1, 1, 1)`, which the fast kernels cannot
    /// decide) is never asked.
    pub fn for_orientations(plane: Plane<N>) -> Option<Self> {
        let n = &plane.normal;
        let zero = N::zero();
        match known_largest(&squares(n)).or_else(|| (0..3).find(|&i| n.coord(i).apart(&zero))) {
            Some(drop) => Some(Self::dropping(plane, drop)),
            None => Self::new(plane),
        }
    }

    /// The chart dropping coordinate `drop` (non-zero in the normal), its
    /// axes ordered so that orientations agree with the normal's.
    fn dropping(plane: Plane<N>, drop: usize) -> Self {
        let (mut u, mut v) = ((drop + 1) % 3, (drop + 2) % 3);
        if plane.normal.coord(drop).sign() == Sign::Negative {
            std::mem::swap(&mut u, &mut v);
        }
        Chart { plane, drop, u, v }
    }

    /// The plane of the chart.
    pub fn plane(&self) -> &Plane<N> {
        &self.plane
    }

    /// Chart coordinates of a point (of the plane).
    pub fn to_chart(&self, p: &Point3<N>) -> Point2<N> {
        Point2::new(p.coord(self.u).clone(), p.coord(self.v).clone())
    }

    /// The point of the plane with the given chart coordinates.
    pub fn lift(&self, p: &Point2<N>) -> Point3<N> {
        let n = &self.plane.normal;
        let rest = n.coord(self.u).clone() * p.x.clone() + n.coord(self.v).clone() * p.y.clone();
        let w = (self.plane.offset.clone() - rest) / n.coord(self.drop).clone();
        let mut c = [N::zero(), N::zero(), N::zero()];
        c[self.u] = p.x.clone();
        c[self.v] = p.y.clone();
        c[self.drop] = w;
        let [x, y, z] = c;
        Point3::new(x, y, z)
    }
}

/// The squares of a normal's coordinates (the order of their magnitudes,
/// without asking signs).
fn squares<N: Scalar>(n: &Point3<N>) -> [N; 3] {
    [0, 1, 2].map(|i| n.coord(i).clone() * n.coord(i).clone())
}

/// The coordinate whose square is known to be larger than both others
/// without exact work, if there is one.
fn known_largest<N: Scalar>(mags: &[N; 3]) -> Option<usize> {
    (0..3).find(|&i| {
        (0..3)
            .filter(|&j| j != i)
            .all(|j| mags[i].apart(&mags[j]) && mags[i].cmp_to(&mags[j]) == Ordering::Greater)
    })
}

#[cfg(test)]
mod plane_equality_tests {
    use super::Plane;
    use crate::kernel::test_values::p;

    /// Equal planes are the same oriented plane with the same coefficients:
    /// a plane equals its copy, and differs from the plane of the opposite
    /// orientation, from a parallel one and from one through another point.
    #[test]
    fn planes_are_equal_exactly_when_their_coefficients_are() {
        let (a, b, c) = (p(1, 0, 2), p(3, 1, 2), p(0, 4, 5));
        let plane = Plane::through(&a, &b, &c);
        assert_eq!(plane, Plane::through(&a, &b, &c));
        assert_eq!(plane, plane.map(|x| x.clone()));
        assert_ne!(plane, Plane::through(&a, &c, &b));
        let parallel = Plane::with_normal(plane.normal.clone(), &p(9, 9, 9));
        assert_eq!(parallel.normal, plane.normal);
        assert_ne!(plane, parallel);
        let tilted = Plane::with_normal(p(0, 0, 1), &a);
        assert_ne!(plane.offset, tilted.offset);
        let same_offset = Plane {
            normal: tilted.normal.clone(),
            offset: plane.offset.clone(),
        };
        assert_ne!(plane, same_offset);
    }
}

#[cfg(test)]
mod chart_tests {
    use super::{Chart, Plane};
    use crate::kernel::predicates::orient2d;
    use crate::kernel::{certified, orient3d, Filtered, Point3, Probe, Rational, Scalar};

    fn r(n: i64) -> Rational {
        Rational::from_integer(n.into())
    }

    /// `Chart::for_orientations` answers every orientation as `Chart::new`
    /// does: on the filtered kernel, where an exact tie of magnitudes (as in
    /// the normals (1, 1, 1) and (-1, -2, 2)) makes it drop another
    /// coordinate, the orientations in its chart are the exact chart's; and
    /// its probe twin decides those normals without an undecided decision.
    #[test]
    fn orientation_charts_agree_with_the_chart() {
        let mut next = crate::rng::small_ints(0xc4a7);
        let (mut compared, mut other_axis) = (0, 0);
        for _ in 0..200 {
            // a plane through three lattice points, often with a tied normal
            let base = Point3::new(r(next(5)), r(next(5)), r(next(5)));
            let dirs = [
                [(1, -1, 0), (0, 1, -1)],
                [(2, -1, 0), (2, 0, 1)],
                [(1, 0, 0), (0, 1, 0)],
                [(1, 1, 0), (0, 0, 1)],
                [(next(3) - 1, 1, next(3)), (1, next(3), -1)],
            ][next(5) as usize];
            let d = |(x, y, z): (i64, i64, i64)| Point3::new(r(x), r(y), r(z));
            let (b, c) = (base.add(&d(dirs[0])), base.add(&d(dirs[1])));
            let plane = Plane::through(&base, &b, &c);
            let fast_plane = plane.map(Filtered::from_rational);
            let (Some(chart), Some(quick)) = (
                Chart::new(plane.clone()),
                Chart::for_orientations(fast_plane.clone()),
            ) else {
                assert!(plane.normal.is_zero());
                continue;
            };
            other_axis += usize::from(chart.drop != quick.drop);
            let pts: Vec<Point3<Rational>> = (0..5)
                .map(|_| {
                    let (s, t) = (r(next(7) - 3), r(next(7) - 3));
                    base.add(&b.sub(&base).scale(&s))
                        .add(&c.sub(&base).scale(&t))
                })
                .collect();
            let fast: Vec<Point3<Filtered>> =
                pts.iter().map(|p| p.map(Filtered::from_rational)).collect();
            for i in 0..pts.len() {
                for j in 0..pts.len() {
                    for k in 0..pts.len() {
                        let (p, q, s) = (&pts[i], &pts[j], &pts[k]);
                        let e = |x: &Point3<Rational>| chart.to_chart(x);
                        let want = orient2d(&e(p), &e(q), &e(s));
                        let f = |x: usize| quick.to_chart(&fast[x]);
                        assert_eq!(orient2d(&f(i), &f(j), &f(k)), want);
                        // and both are the 3D orientation against the normal
                        let above = p.add(&plane.normal);
                        assert_eq!(want, orient3d(p, q, s, &above));
                        compared += 1;
                    }
                }
            }
            // the probe twin: no undecided decision, ties included
            let (_, sure) = certified(|| Chart::for_orientations(plane.map(Probe::from_rational)));
            assert!(sure, "{:?}", plane.normal);
        }
        assert!(
            compared > 5000 && other_axis > 10,
            "{compared} compared, {other_axis} other axes"
        );
    }
}
