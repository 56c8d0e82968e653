//! The plain binary64 scalar: the explicitly inexact fast path.

use super::{Rational, Scalar, Sign};

impl Scalar for f64 {
    const EXACT: bool = false;
    const NAME: &'static str = "f64";

    own_probe!();

    fn zero() -> Self {
        0.0
    }
    fn one() -> Self {
        1.0
    }
    fn from_rational(q: &Rational) -> Self {
        crate::io::number::nearest_f64(q)
    }
    fn to_f64(&self) -> f64 {
        *self
    }
    fn to_rational(&self) -> Option<Rational> {
        Rational::from_float(*self)
    }
    fn sign(&self) -> Sign {
        Sign::of_f64(*self)
    }
    fn cmp_to(&self, other: &Self) -> std::cmp::Ordering {
        self.partial_cmp(other).unwrap_or(std::cmp::Ordering::Equal)
    }
}
