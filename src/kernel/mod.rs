//! The geometric kernel: numbers, predicates and constructions.
//!
//! Everything above this module (silhouettes, projection, hulls, strings, the
//! shadow pipeline) is written once, generic over a [`Scalar`], in the way CGAL
//! separates kernels from algorithms. Three scalars exist today:
//!
//! * [`Rational`] (num-rational's `BigRational`): exact. Every predicate is
//!   decided exactly; orientation of four input points that are binary64 values
//!   in a safe range goes through Shewchuk's adaptive predicates (`robust`),
//!   everything else is evaluated in exact rational arithmetic.
//! * [`Filtered`]: exact and lazy, like CGAL's `Lazy_exact_nt`: a certified
//!   binary64 interval decides most signs, an expression DAG evaluated in
//!   rationals on demand decides the rest, so results equal [`Rational`]'s.
//! * `f64`: plain binary64, no guarantees (the fast path).
//!
//! Predicates return a [`Sign`], never a raw number; constructions return new
//! points whose exactness is a property of the scalar.

/// The [`Scalar`] items of a scalar that is its own probe (no cheaper
/// first pass): `type Probe = Self`, and both conversions are copies.
macro_rules! own_probe {
    () => {
        type Probe = Self;

        fn to_probe(&self) -> Self {
            Clone::clone(self)
        }

        fn from_probe(
            p: &Self,
            _later: &std::sync::Arc<$crate::kernel::Deferred<Self>>,
            _index: usize,
        ) -> Self {
            Clone::clone(p)
        }
    };
}

mod exact;
mod filtered;
mod float;
mod fraction;
pub(crate) use fraction::{gcd, Fraction};
mod interval;
mod point;
mod predicates;
mod probe;
mod small;
mod wide;
pub(crate) use wide::parts as binary64_parts;

pub(crate) use exact::cmp_rational;
pub use exact::Rational;
pub use filtered::Filtered;
pub(crate) use interval::Interval;
pub use interval::{filter_stats, reset_filter_stats};
pub(crate) use interval::{next_down, next_up};
pub use point::{Point2, Point3};
pub use predicates::{orient2d, orient2d_homogeneous, Homogeneous2};
pub(crate) use probe::ProbePlane;
#[doc(hidden)]
pub use probe::{certified, Deferred, Probe};
pub use small::SmallPoint;

/// The sum of `terms` by pairwise reduction (a balanced tree of `add`), so
/// that an exact or lazily evaluated number grows with the depth `log n`
/// rather than with `n`; `None` when there are no terms.
pub(crate) fn pairwise<T>(mut terms: Vec<T>, add: impl Fn(T, T) -> T) -> Option<T> {
    while terms.len() > 1 {
        let mut next = Vec::with_capacity(terms.len().div_ceil(2));
        let mut it = terms.into_iter();
        while let Some(a) = it.next() {
            next.push(match it.next() {
                Some(b) => add(a, b),
                None => a,
            });
        }
        terms = next;
    }
    terms.pop()
}

use std::cmp::Ordering;
use std::fmt::Debug;
use std::ops::{Add, Div, Mul, Neg, Sub};
use std::sync::Arc;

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

    /// Whether the shadow pipeline runs this kernel on a copy of the scene
    /// rescaled by a power of two that brings its largest coordinate near 1
    /// (see `shadow::scene_shadows`). The results are scaled back and are
    /// identical; a kernel whose filters have a limited exponent range (the
    /// filtered kernel's binary64 intervals) then stays in range on scenes at
    /// 2^±400. `false` by default.
    const UNIT_SCALE: bool = false;

    /// The scalar of a cheaper first pass: [`Probe`] for the filtered
    /// kernel, the scalar itself for the others.
    type Probe: Scalar;

    /// Whether the shadow pipeline runs each pair in [`Scalar::Probe`] first
    /// and keeps the result when every decision in it was certain
    /// ([`certified`]); see `crate::shadow::two_pass`. `false` by default.
    const PROBE_FIRST: bool = false;

    /// The value in the first-pass scalar (an enclosure of it).
    fn to_probe(&self) -> Self::Probe;

    /// The value of a certified first pass that `p` encloses, whose exact
    /// value is value `index` of `later` (computed only if asked for). For
    /// a scalar that is its own probe, `p` itself.
    fn from_probe(p: &Self::Probe, later: &Arc<Deferred<Self>>, index: usize) -> Self;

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

    /// True when the values are known to differ without exact work (the
    /// filtered kernel: disjoint intervals). `false` means "not known", so
    /// callers still compare with `==`. The default is `false`.
    fn apart(&self, _other: &Self) -> bool {
        false
    }

    /// `a d - b c`, a 2x2 determinant. Kernels may evaluate it as one
    /// operation (the filtered kernel builds one lazy node, not three).
    fn det2(a: &Self, b: &Self, c: &Self, d: &Self) -> Self {
        a.clone() * d.clone() - b.clone() * c.clone()
    }

    /// The dot product `a0 b0 + a1 b1 + a2 b2` (one operation, as [`Scalar::det2`]).
    fn dot3(a: [&Self; 3], b: [&Self; 3]) -> Self {
        a[0].clone() * b[0].clone() + a[1].clone() * b[1].clone() + a[2].clone() * b[2].clone()
    }

    /// `a + b c` (one operation, as [`Scalar::det2`]; not a fused
    /// multiply-add in the rounding sense for `f64`).
    fn mul_add(a: &Self, b: &Self, c: &Self) -> Self {
        a.clone() + b.clone() * c.clone()
    }

    /// The sign of `a . b - c` (the filtered kernel decides it without
    /// building nodes when its intervals can).
    fn dot3_minus_sign(a: [&Self; 3], b: [&Self; 3], c: &Self) -> Sign {
        (Self::dot3(a, b) - c.clone()).sign()
    }

    /// Where the lines `a b` and `c d` meet (`None` if parallel): the formula
    /// of [`constructions::line_meet_formula`], which the filtered kernel
    /// evaluates as one construction.
    fn line_meet(
        a: &Point2<Self>,
        b: &Point2<Self>,
        c: &Point2<Self>,
        d: &Point2<Self>,
    ) -> Option<Point2<Self>> {
        constructions::line_meet_formula(a, b, c, d)
    }

    /// Central projection of `x` from `q` onto `plane` (`None` if the line
    /// is parallel to it): [`constructions::projection_formula`], which the
    /// filtered kernel evaluates as one construction.
    fn project(
        plane: &constructions::Plane<Self>,
        q: &Point3<Self>,
        x: &Point3<Self>,
    ) -> Option<Point3<Self>> {
        constructions::projection_formula(plane, q, x)
    }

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

    /// Orientation of `c` against the directed line `a -> b`: the sign of
    /// `(b - a) x (c - a)`, positive for a counter-clockwise turn.
    ///
    /// The default evaluates the cross product in the scalar's own
    /// arithmetic; the filtered kernel overrides it with an allocation-free
    /// interval filter.
    fn orient2d(a: &Point2<Self>, b: &Point2<Self>, c: &Point2<Self>) -> Sign {
        b.sub(a).cross(&c.sub(a)).sign()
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

/// Helpers of the unit tests: small exact numbers and points.
#[cfg(test)]
pub(crate) mod test_values {
    use super::{Point3, Rational};

    /// The rational `n / d`.
    pub(crate) fn q(n: i64, d: i64) -> Rational {
        Rational::new(n.into(), d.into())
    }

    /// The point of integer coordinates `(x, y, z)`.
    pub(crate) fn p(x: i64, y: i64, z: i64) -> Point3<Rational> {
        Point3::new(q(x, 1), q(y, 1), q(z, 1))
    }
}

#[cfg(test)]
mod defaults_tests;

#[cfg(test)]
mod tests {
    use super::test_values::p;
    use super::*;

    #[test]
    fn orient3d_sign_convention() {
        // (b - a) x (c - a) = +z for the counter-clockwise triangle in z = 0
        let (a, b, c) = (p(0, 0, 0), p(1, 0, 0), p(0, 1, 0));
        assert_eq!(orient3d(&a, &b, &c, &p(0, 0, 1)), Sign::Positive);
        assert_eq!(orient3d(&a, &b, &c, &p(5, 5, -1)), Sign::Negative);
        assert_eq!(orient3d(&a, &b, &c, &p(7, -3, 0)), Sign::Zero);
    }

    #[test]
    fn robust_path_and_rational_path_agree() {
        // Points that are binary64 values take the robust path; the same
        // configuration scaled by 2^-200 (outside the safe range) takes the
        // rational path. The sign must be the same, on near-degenerate input.
        let tiny = Rational::new(1.into(), num_bigint::BigInt::from(1) << 200u32);
        let mut rng = crate::rng::SplitMix64(0x9e3779b97f4a7c15);
        let mut next = || rng.within(1000);
        for _ in 0..500 {
            let pts: Vec<Point3<Rational>> = (0..4).map(|_| p(next(), next(), next())).collect();
            // make d nearly coplanar: d = a + (b - a) + (c - a) + tiny offset in z
            let d = pts[1].add(&pts[2]).sub(&pts[0]).add(&p(0, 0, next() % 2));
            let fast = orient3d(&pts[0], &pts[1], &pts[2], &d);
            let scaled: Vec<Point3<Rational>> = pts[..3]
                .iter()
                .chain([&d])
                .map(|q| q.scale(&tiny))
                .collect();
            assert!(
                exact::robust_safe_f64(&scaled[0].x).is_none() || scaled[0].x == Rational::zero()
            );
            let slow = orient3d(&scaled[0], &scaled[1], &scaled[2], &scaled[3]);
            let det = predicates::orient3d_by_determinant(&pts[0], &pts[1], &pts[2], &d);
            assert_eq!(fast, slow);
            assert_eq!(fast, det);
        }
    }

    #[test]
    fn robust_safe_range() {
        assert_eq!(
            exact::robust_safe_f64(&Rational::new(3.into(), 8.into())),
            Some(0.375)
        );
        assert_eq!(
            exact::robust_safe_f64(&Rational::new(1.into(), 10.into())),
            None
        );
        let big = Rational::from_integer(num_bigint::BigInt::from(1) << 149u32);
        assert!(exact::robust_safe_f64(&big).is_some());
        let too_big = Rational::from_integer(num_bigint::BigInt::from(1) << 150u32);
        assert!(exact::robust_safe_f64(&too_big).is_none());
    }

    #[test]
    fn chart_keeps_orientation_and_lifts_back() {
        use constructions::{Chart, Plane};
        // A plane with a negative dominant normal component: the chart swaps axes.
        let (a, b, c) = (p(0, 0, 0), p(0, 1, 0), p(1, 0, 0)); // normal (b-a)x(c-a) = -z
        let chart = Chart::new(Plane::through(&a, &b, &c)).unwrap();
        let (ca, cb, cc) = (chart.to_chart(&a), chart.to_chart(&b), chart.to_chart(&c));
        // a, b, c is counter-clockwise seen from the normal's side, so in the chart too
        assert_eq!(orient2d(&ca, &cb, &cc), Sign::Positive);
        for q in [&a, &b, &c] {
            assert_eq!(&chart.lift(&chart.to_chart(q)), q);
        }
        // a tilted plane z = x / 10 with exact decimals
        let tenth = Rational::new(1.into(), 10.into());
        let t = |x: i64, y: i64| {
            Point3::new(
                Rational::from_integer(x.into()),
                Rational::from_integer(y.into()),
                tenth.clone() * Rational::from_integer(x.into()),
            )
        };
        let (a, b, c) = (t(0, 0), t(1, 0), t(0, 1));
        let chart = Chart::new(Plane::through(&a, &b, &c)).unwrap();
        assert_eq!(
            orient2d(
                &chart.to_chart(&a),
                &chart.to_chart(&b),
                &chart.to_chart(&c)
            ),
            Sign::Positive
        );
        let q = t(7, -3);
        assert_eq!(chart.lift(&chart.to_chart(&q)), q);
    }

    #[test]
    fn homogeneous_orientation_is_the_limit() {
        let a = Point2::new(Rational::zero(), Rational::zero());
        let b = Point2::new(Rational::one(), Rational::zero());
        // O at infinity toward +y is left of a -> b, like any far point up there
        let up = Homogeneous2 {
            x: Rational::zero(),
            y: Rational::one(),
            w: Rational::zero(),
        };
        assert_eq!(orient2d_homogeneous(&a, &b, &up), Sign::Positive);
        let far = Homogeneous2 {
            x: Rational::from_integer(5.into()),
            y: Rational::from_integer(1000.into()),
            w: Rational::one(),
        };
        assert_eq!(orient2d_homogeneous(&a, &b, &far), Sign::Positive);
        let below = Homogeneous2 {
            x: Rational::zero(),
            y: Rational::from_integer((-3).into()),
            w: Rational::from_integer(2.into()),
        };
        assert_eq!(orient2d_homogeneous(&a, &b, &below), Sign::Negative);
    }
}
