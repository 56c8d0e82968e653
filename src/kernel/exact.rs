//! The exact scalar: arbitrary-precision rationals.

use super::{predicates, Point3, Scalar, Sign};
use num_traits::{One, Signed, ToPrimitive, Zero};

/// Exact rational numbers (num-rational's `BigRational`).
pub type Rational = num_rational::BigRational;

/// Largest binary exponent of a coordinate handed to Shewchuk's predicates.
///
/// Inside `[2^-ROBUST_EXP, 2^ROBUST_EXP)` (or zero) no intermediate value of the
/// adaptive orient3d can overflow or underflow, so its answer is exact; outside
/// it the exact kernel evaluates the determinant in rationals instead.
const ROBUST_EXP: i64 = 150;

/// The order of two rationals in lowest terms (positive denominators), by
/// their signs, then their numerators when the denominators are equal, and
/// otherwise one cross multiplication. The same answer as their `Ord`,
/// which on different denominators expands both into continued fractions,
/// a long division per step: on two long nearby numbers (the coordinates
/// of a float candidate against the exact ones) that took many times the
/// two products.
pub(crate) fn cmp_rational(a: &Rational, b: &Rational) -> std::cmp::Ordering {
    use num_bigint::Sign as S;
    let rank = |s: S| match s {
        S::Minus => 0,
        S::NoSign => 1,
        S::Plus => 2,
    };
    let (sa, sb) = (a.numer().sign(), b.numer().sign());
    if sa != sb || sa == S::NoSign {
        return rank(sa).cmp(&rank(sb));
    }
    if a.denom() == b.denom() {
        return a.numer().cmp(b.numer());
    }
    (a.numer() * b.denom()).cmp(&(b.numer() * a.denom()))
}

/// The binary64 value of `q` if `q` is exactly such a value with magnitude in
/// the safe range of the adaptive predicates.
pub(crate) fn robust_safe_f64(q: &Rational) -> Option<f64> {
    if q.is_zero() {
        return Some(0.0);
    }
    let d = q.denom();
    let k = d.trailing_zeros()?;
    if d.bits() != k + 1 {
        return None; // denominator not a power of two
    }
    let n = q.numer();
    let nb = n.bits();
    let ntz = n.trailing_zeros()?;
    if nb - ntz > 53 {
        return None;
    }
    let e = nb as i64 - 1 - k as i64;
    if !(-ROBUST_EXP..ROBUST_EXP).contains(&e) {
        return None;
    }
    // n has at most 53 significant bits, so its conversion is exact, and the
    // scaling by a power of two stays in the normal range.
    let m = n.to_f64()?;
    Some(m * 2f64.powi(-(k as i32)))
}

fn robust_coord(p: &Point3<Rational>) -> Option<robust::Coord3D<f64>> {
    Some(robust::Coord3D {
        x: robust_safe_f64(&p.x)?,
        y: robust_safe_f64(&p.y)?,
        z: robust_safe_f64(&p.z)?,
    })
}

impl Scalar for Rational {
    const EXACT: bool = true;
    const NAME: &'static str = "exact";

    own_probe!();

    fn zero() -> Self {
        Zero::zero()
    }
    fn one() -> Self {
        One::one()
    }
    fn from_rational(q: &Rational) -> Self {
        q.clone()
    }
    fn to_f64(&self) -> f64 {
        crate::io::number::nearest_f64(self)
    }
    fn to_rational(&self) -> Option<Rational> {
        Some(self.clone())
    }
    fn sign(&self) -> Sign {
        if self.is_positive() {
            Sign::Positive
        } else if self.is_negative() {
            Sign::Negative
        } else {
            Sign::Zero
        }
    }
    fn cmp_to(&self, other: &Self) -> std::cmp::Ordering {
        cmp_rational(self, other)
    }

    fn orient3d(a: &Point3<Self>, b: &Point3<Self>, c: &Point3<Self>, d: &Point3<Self>) -> Sign {
        if let (Some(fa), Some(fb), Some(fc), Some(fd)) = (
            robust_coord(a),
            robust_coord(b),
            robust_coord(c),
            robust_coord(d),
        ) {
            // robust's orient3d is positive when d lies below the plane (a, b, c),
            // that is opposite to our right-hand convention.
            return Sign::of_f64(robust::orient3d(fa, fb, fc, fd)).flip();
        }
        predicates::orient3d_by_determinant(a, b, c, d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_bigint::BigInt;

    /// `cmp_rational` is the rationals' own order: on every pair of a set
    /// with both signs, zero, equal and different denominators, equal
    /// numerators, integers, and long nearby values (a binary64 value
    /// against a decimal close to it, and two ratios a unit apart in a
    /// 200-bit numerator).
    #[test]
    fn cross_multiplied_order_is_the_rationals_order() {
        let q = |n: i64, d: i64| Rational::new(n.into(), d.into());
        let big = |n: &str, d: &str| {
            Rational::new(n.parse::<BigInt>().unwrap(), d.parse::<BigInt>().unwrap())
        };
        let mut xs = vec![
            q(0, 1),
            q(1, 1),
            q(-1, 1),
            q(1, 2),
            q(-1, 2),
            q(1, 3),
            q(2, 3),
            q(-2, 3),
            q(3, 2),
            q(7, 3),
            q(-7, 3),
            q(5, 7),
            q(10, 7),
            q(i64::MAX, 3),
            Rational::from_float(0.1).unwrap(),
            big("1", "10"),
            big("-1", "10"),
            big(
                "1606938044258990275541962092341162602522202993782792835301375",
                "3",
            ),
            big(
                "1606938044258990275541962092341162602522202993782792835301376",
                "3",
            ),
            big(
                "1606938044258990275541962092341162602522202993782792835301375",
                "7",
            ),
        ];
        let neg: Vec<Rational> = xs.iter().map(|x| -x.clone()).collect();
        xs.extend(neg);
        for a in &xs {
            for b in &xs {
                assert_eq!(cmp_rational(a, b), a.cmp(b), "{a} against {b}");
            }
        }
    }
}
