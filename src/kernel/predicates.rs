//! Predicates: orientation in the chart and in space.

use super::{Point2, Point3, Scalar, Sign};

/// Sign of `det[b - a, c - a, d - a]`, evaluated in the scalar's arithmetic.
pub(crate) fn orient3d_by_determinant<N: Scalar>(
    a: &Point3<N>,
    b: &Point3<N>,
    c: &Point3<N>,
    d: &Point3<N>,
) -> Sign {
    let u = b.sub(a);
    let v = c.sub(a);
    let w = d.sub(a);
    u.cross(&v).dot(&w).sign()
}

/// Orientation of `c` against the directed line `a -> b` in a chart:
/// positive when `c` is strictly to the left (counter-clockwise turn).
pub fn orient2d<N: Scalar>(a: &Point2<N>, b: &Point2<N>, c: &Point2<N>) -> Sign {
    N::orient2d(a, b, c)
}

/// A chart point in homogeneous coordinates `(x, y, w)` with `w >= 0`;
/// `w = 0` is the point at infinity in the direction `(x, y)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Homogeneous2<N> {
    /// x (times w).
    pub x: N,
    /// y (times w).
    pub y: N,
    /// Weight, never negative.
    pub w: N,
}

/// Orientation of the homogeneous point `o` against the directed line `a -> b`:
/// for a finite point it equals [`orient2d`]`(a, b, o)`; for a point at infinity
/// in direction `D` it is the sign of `(b - a) x D`, the limit of `orient2d`
/// for points moving off along `D`.
pub fn orient2d_homogeneous<N: Scalar>(a: &Point2<N>, b: &Point2<N>, o: &Homogeneous2<N>) -> Sign {
    let e = b.sub(a);
    // (b - a) x (o - w a) = w (b - a) x (o/w - a)
    let ox = o.x.clone() - o.w.clone() * a.x.clone();
    let oy = o.y.clone() - o.w.clone() * a.y.clone();
    (e.x.clone() * oy - e.y.clone() * ox).sign()
}
