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
        let mags = [
            n.x.clone() * n.x.clone(),
            n.y.clone() * n.y.clone(),
            n.z.clone() * n.z.clone(),
        ];
        let known_largest = (0..3).find(|&i| {
            (0..3)
                .filter(|&j| j != i)
                .all(|j| mags[i].apart(&mags[j]) && mags[i].cmp_to(&mags[j]) == Ordering::Greater)
        });
        let drop = known_largest.unwrap_or_else(|| {
            let mut drop = 0;
            for i in 1..3 {
                if mags[i].cmp_to(&mags[drop]) == Ordering::Greater {
                    drop = i;
                }
            }
            drop
        });
        let (mut u, mut v) = ((drop + 1) % 3, (drop + 2) % 3);
        if n.coord(drop).sign() == Sign::Negative {
            std::mem::swap(&mut u, &mut v);
        }
        Some(Chart { plane, drop, u, v })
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
