//! The geometric kernel: numbers, predicates and constructions.
//!
//! Everything above this module (silhouettes, projection, hulls, strings, the
//! shadow pipeline) is written once, generic over a [`Scalar`], in the way CGAL
//! separates kernels from algorithms. Two scalars exist today:
//!
//! * [`Rational`] (num-rational's `BigRational`): exact. Every predicate is
//!   decided exactly; orientation of four input points that are binary64 values
//!   in a safe range goes through Shewchuk's adaptive predicates (`robust`),
//!   everything else is evaluated in exact rational arithmetic.
//! * `f64`: plain binary64, no guarantees (the fast path).
//!
//! Predicates return a [`Sign`], never a raw number; constructions return new
//! points whose exactness is a property of the scalar.

mod exact;
mod float;
mod point;
mod predicates;

pub use exact::Rational;
pub use point::{Point2, Point3};
pub use predicates::{orient2d, orient2d_homogeneous, Homogeneous2};

use std::cmp::Ordering;
use std::fmt::Debug;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// The sign of a predicate: the result of every predicate in the kernel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Sign {
    /// Strictly negative.
    Negative,
    /// Exactly zero (a degenerate configuration).
    Zero,
    /// Strictly positive.
    Positive,
}

impl Sign {
    /// The opposite sign.
    pub fn flip(self) -> Sign {
        match self {
            Sign::Negative => Sign::Positive,
            Sign::Zero => Sign::Zero,
            Sign::Positive => Sign::Negative,
        }
    }

    /// Sign of a product.
    pub fn times(self, other: Sign) -> Sign {
        match (self, other) {
            (Sign::Zero, _) | (_, Sign::Zero) => Sign::Zero,
            (a, b) if a == b => Sign::Positive,
            _ => Sign::Negative,
        }
    }

    /// The sign as an ordering against zero.
    pub fn as_ordering(self) -> Ordering {
        match self {
            Sign::Negative => Ordering::Less,
            Sign::Zero => Ordering::Equal,
            Sign::Positive => Ordering::Greater,
        }
    }

    /// The sign of an `f64` (NaN is reported as zero: the f64 kernel has no guarantees).
    pub fn of_f64(v: f64) -> Sign {
        if v > 0.0 {
            Sign::Positive
        } else if v < 0.0 {
            Sign::Negative
        } else {
            Sign::Zero
        }
    }
}

/// A number type the algorithms are generic over: an ordered field.
///
/// Implementations decide how exact they are ([`Scalar::EXACT`]). Arithmetic is
/// by value; algorithms clone where they need to.
pub trait Scalar:
    Clone
    + Debug
    + PartialEq
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// True when every predicate and construction is exact.
    const EXACT: bool;
    /// A short name for reports ("exact", "f64").
    const NAME: &'static str;

    /// Zero.
    fn zero() -> Self;
    /// One.
    fn one() -> Self;
    /// Converts an exact input number (exactly for exact kernels, to nearest otherwise).
    fn from_rational(q: &Rational) -> Self;
    /// Nearest binary64 value.
    fn to_f64(&self) -> f64;
    /// The value as an exact rational (`None` for a non-finite float).
    fn to_rational(&self) -> Option<Rational>;
    /// The sign of the value.
    fn sign(&self) -> Sign;

    /// Compares two values (by the sign of their difference).
    fn cmp_to(&self, other: &Self) -> Ordering {
        (self.clone() - other.clone()).sign().as_ordering()
    }

    /// Orientation of `d` against the oriented plane through `a`, `b`, `c`:
    /// the sign of `det[b - a, c - a, d - a]`, positive when `d` lies on the side
    /// of the right-hand normal `(b - a) x (c - a)`.
    ///
    /// The default evaluates the determinant in the scalar's own arithmetic;
    /// the exact kernel overrides it with Shewchuk's adaptive predicate on
    /// binary64 inputs.
    fn orient3d(a: &Point3<Self>, b: &Point3<Self>, c: &Point3<Self>, d: &Point3<Self>) -> Sign {
        predicates::orient3d_by_determinant(a, b, c, d)
    }
}

/// Sign of `orient3d` (see [`Scalar::orient3d`]).
pub fn orient3d<N: Scalar>(a: &Point3<N>, b: &Point3<N>, c: &Point3<N>, d: &Point3<N>) -> Sign {
    N::orient3d(a, b, c, d)
}

/// Largest of two values.
pub fn max_of<N: Scalar>(a: N, b: N) -> N {
    if a.cmp_to(&b) == Ordering::Less {
        b
    } else {
        a
    }
}

/// Smallest of two values.
pub fn min_of<N: Scalar>(a: N, b: N) -> N {
    if a.cmp_to(&b) == Ordering::Greater {
        b
    } else {
        a
    }
}

pub mod constructions;
