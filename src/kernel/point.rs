//! Points and vectors in 2D and 3D over a [`Scalar`].

use super::{Rational, Scalar};
use std::cmp::Ordering;

/// A point (or vector) in space.
#[derive(Debug, Clone)]
pub struct Point3<N> {
    /// x coordinate.
    pub x: N,
    /// y coordinate.
    pub y: N,
    /// z coordinate.
    pub z: N,
}

/// A point (or vector) in a plane chart.
#[derive(Debug, Clone)]
pub struct Point2<N> {
    /// First chart coordinate.
    pub x: N,
    /// Second chart coordinate.
    pub y: N,
}

// Equality asks the scalar's cheap test first on every coordinate, so that
// points differing in y are told apart without deciding, perhaps exactly,
// that their x coordinates are equal (points on a common vertical line).
impl<N: Scalar> PartialEq for Point3<N> {
    fn eq(&self, o: &Self) -> bool {
        if self.x.apart(&o.x) || self.y.apart(&o.y) || self.z.apart(&o.z) {
            return false;
        }
        self.x == o.x && self.y == o.y && self.z == o.z
    }
}

impl<N: Scalar> PartialEq for Point2<N> {
    fn eq(&self, o: &Self) -> bool {
        if self.x.apart(&o.x) || self.y.apart(&o.y) {
            return false;
        }
        self.x == o.x && self.y == o.y
    }
}

impl<N: Scalar> Point3<N> {
    /// A point from its coordinates.
    pub fn new(x: N, y: N, z: N) -> Self {
        Point3 { x, y, z }
    }

    /// The point with `f` applied to every coordinate.
    pub fn map<M: Scalar>(&self, mut f: impl FnMut(&N) -> M) -> Point3<M> {
        let x = f(&self.x);
        let y = f(&self.y);
        Point3::new(x, y, f(&self.z))
    }

    /// Coordinate `i` (0, 1 or 2; anything else is z).
    pub fn coord(&self, i: usize) -> &N {
        match i {
            0 => &self.x,
            1 => &self.y,
            _ => &self.z,
        }
    }

    /// `self - o`.
    pub fn sub(&self, o: &Self) -> Self {
        Point3::new(
            self.x.clone() - o.x.clone(),
            self.y.clone() - o.y.clone(),
            self.z.clone() - o.z.clone(),
        )
    }

    /// `self + o`.
    pub fn add(&self, o: &Self) -> Self {
        Point3::new(
            self.x.clone() + o.x.clone(),
            self.y.clone() + o.y.clone(),
            self.z.clone() + o.z.clone(),
        )
    }

    /// `s * self`.
    pub fn scale(&self, s: &N) -> Self {
        Point3::new(
            self.x.clone() * s.clone(),
            self.y.clone() * s.clone(),
            self.z.clone() * s.clone(),
        )
    }

    /// Dot product.
    pub fn dot(&self, o: &Self) -> N {
        N::dot3([&self.x, &self.y, &self.z], [&o.x, &o.y, &o.z])
    }

    /// Cross product.
    pub fn cross(&self, o: &Self) -> Self {
        Point3::new(
            N::det2(&self.y, &self.z, &o.y, &o.z),
            N::det2(&self.z, &self.x, &o.z, &o.x),
            N::det2(&self.x, &self.y, &o.x, &o.y),
        )
    }

    /// `self + s * d`, coordinate by coordinate (see [`Scalar::mul_add`]).
    pub fn add_scaled(&self, s: &N, d: &Self) -> Self {
        Point3::new(
            N::mul_add(&self.x, &d.x, s),
            N::mul_add(&self.y, &d.y, s),
            N::mul_add(&self.z, &d.z, s),
        )
    }

    /// True when all three coordinates are zero.
    pub fn is_zero(&self) -> bool {
        // A coordinate known to be non-zero without exact work settles it,
        // before the others' signs are asked: on the filtered kernels those
        // may be exact zeros (axis-aligned normals), the costly signs.
        let zero = N::zero();
        if [&self.x, &self.y, &self.z].iter().any(|c| c.apart(&zero)) {
            return false;
        }
        self.x.sign() == super::Sign::Zero
            && self.y.sign() == super::Sign::Zero
            && self.z.sign() == super::Sign::Zero
    }

    /// Lexicographic (x, y, z) comparison.
    pub fn lex_cmp(&self, o: &Self) -> Ordering {
        self.x
            .cmp_to(&o.x)
            .then_with(|| self.y.cmp_to(&o.y))
            .then_with(|| self.z.cmp_to(&o.z))
    }

    /// Nearest binary64 coordinates.
    pub fn to_f64(&self) -> [f64; 3] {
        [self.x.to_f64(), self.y.to_f64(), self.z.to_f64()]
    }

    /// The exact coordinates (`None` if one is not finite).
    pub fn to_rational(&self) -> Option<Point3<Rational>> {
        Some(Point3::new(
            self.x.to_rational()?,
            self.y.to_rational()?,
            self.z.to_rational()?,
        ))
    }

    /// Converts the coordinates to another scalar through exact rationals.
    ///
    /// Returns `None` if a coordinate is not finite.
    pub fn convert<M: Scalar>(&self) -> Option<Point3<M>> {
        Some(Point3::new(
            M::from_rational(&self.x.to_rational()?),
            M::from_rational(&self.y.to_rational()?),
            M::from_rational(&self.z.to_rational()?),
        ))
    }
}

impl<N: Scalar> Point2<N> {
    /// The exact coordinates (`None` if one is not finite).
    pub fn to_rational(&self) -> Option<Point2<Rational>> {
        Some(Point2::new(self.x.to_rational()?, self.y.to_rational()?))
    }

    /// The point with `f` applied to every coordinate.
    pub fn map<M: Scalar>(&self, mut f: impl FnMut(&N) -> M) -> Point2<M> {
        let x = f(&self.x);
        Point2::new(x, f(&self.y))
    }

    /// A chart point from its coordinates.
    pub fn new(x: N, y: N) -> Self {
        Point2 { x, y }
    }

    /// `self - o`.
    pub fn sub(&self, o: &Self) -> Self {
        Point2::new(self.x.clone() - o.x.clone(), self.y.clone() - o.y.clone())
    }

    /// `self + o`.
    pub fn add(&self, o: &Self) -> Self {
        Point2::new(self.x.clone() + o.x.clone(), self.y.clone() + o.y.clone())
    }

    /// `s * self`.
    pub fn scale(&self, s: &N) -> Self {
        Point2::new(self.x.clone() * s.clone(), self.y.clone() * s.clone())
    }

    /// The 2D cross product `self.x * o.y - self.y * o.x`.
    pub fn cross(&self, o: &Self) -> N {
        N::det2(&self.x, &self.y, &o.x, &o.y)
    }

    /// `self + s * d`, coordinate by coordinate (see [`Scalar::mul_add`]).
    pub fn add_scaled(&self, s: &N, d: &Self) -> Self {
        Point2::new(N::mul_add(&self.x, &d.x, s), N::mul_add(&self.y, &d.y, s))
    }

    /// Dot product.
    pub fn dot(&self, o: &Self) -> N {
        self.x.clone() * o.x.clone() + self.y.clone() * o.y.clone()
    }

    /// Lexicographic (x, y) comparison.
    pub fn lex_cmp(&self, o: &Self) -> Ordering {
        self.x.cmp_to(&o.x).then_with(|| self.y.cmp_to(&o.y))
    }
}
