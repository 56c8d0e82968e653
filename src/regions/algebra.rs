//! Exact real algebraic numbers of degree at most two, and binary64
//! enclosures.
//!
//! Every critical abscissa of the regions' vertical decomposition is a root
//! of a rational polynomial of degree at most two (a line meets a line, a
//! line meets a conic, a conic has a vertical tangent), and every ordinate
//! of a curve at a rational abscissa is too. Such a number is kept as
//! `a + b sqrt(d)` with rational `a`, `b` and `d >= 0` ([`Quad`]); two of
//! them are compared exactly by the sign of `p + q sqrt(d1) + r sqrt(d2)`,
//! decided by squaring where the signs of the parts differ (each squaring
//! removes one radical; no approximation is involved).
//!
//! [`Iv`] is a closed binary64 interval with outward rounding (each
//! operation widens its result by one ulp in each direction, which contains
//! the exact result since every IEEE operation used is correctly rounded);
//! it encloses values at irrational abscissas, where the decomposition only
//! needs to separate numbers that are known to differ.

use crate::kernel::Rational;
use crate::kernel::{next_down, next_up};
use num_bigint::BigInt;
use num_traits::{One, Signed, Zero};
use std::cmp::Ordering;

/// The real number `a + b sqrt(d)` (`d >= 0`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Quad {
    /// Rational part.
    pub a: Rational,
    /// Coefficient of the radical.
    pub b: Rational,
    /// Radicand (non-negative).
    pub d: Rational,
}

fn sgn(q: &Rational) -> i32 {
    if q.is_positive() {
        1
    } else if q.is_negative() {
        -1
    } else {
        0
    }
}

/// The sign of `a + b sqrt(d)`, exactly.
fn sign_ab(a: &Rational, b: &Rational, d: &Rational) -> i32 {
    let sa = sgn(a);
    let sb = if d.is_zero() { 0 } else { sgn(b) };
    if sb == 0 {
        return sa;
    }
    if sa == 0 || sa == sb {
        return sb;
    }
    // Opposite signs: compare a^2 with b^2 d.
    match (a * a).cmp(&(b * b * d)) {
        Ordering::Greater => sa,
        Ordering::Less => sb,
        Ordering::Equal => 0,
    }
}

impl Quad {
    /// A rational number.
    pub fn rational(a: Rational) -> Quad {
        Quad {
            a,
            b: Rational::zero(),
            d: Rational::zero(),
        }
    }

    /// `a + b sqrt(d)`; `d` must be non-negative.
    pub fn new(a: Rational, b: Rational, d: Rational) -> Quad {
        debug_assert!(!d.is_negative());
        if b.is_zero() || d.is_zero() {
            return Quad::rational(a);
        }
        // A perfect square radicand makes the number rational.
        if let Some(r) = rational_sqrt(&d) {
            return Quad::rational(a + b * r);
        }
        Quad { a, b, d }
    }

    /// True when the number is rational (no radical part).
    pub fn as_rational(&self) -> Option<&Rational> {
        if self.b.is_zero() {
            Some(&self.a)
        } else {
            None
        }
    }

    /// The sign, exactly.
    pub fn sign(&self) -> i32 {
        sign_ab(&self.a, &self.b, &self.d)
    }

    /// Exact comparison.
    pub fn cmp_exact(&self, other: &Quad) -> Ordering {
        let p = &self.a - &other.a;
        let s = if self.b.is_zero() || other.b.is_zero() || self.d == other.d {
            // one radical at most
            if other.b.is_zero() {
                sign_ab(&p, &self.b, &self.d)
            } else if self.b.is_zero() {
                sign_ab(&p, &(-&other.b), &other.d)
            } else {
                sign_ab(&p, &(&self.b - &other.b), &self.d)
            }
        } else {
            // p + q sqrt(d1) + r sqrt(d2) with q = self.b, r = -other.b
            let (q, d1) = (&self.b, &self.d);
            let (r, d2) = (-&other.b, &other.d);
            let s_alpha = sign_ab(&p, q, d1);
            let s_r = sgn(&r);
            if s_alpha == 0 {
                s_r
            } else if s_alpha == s_r {
                s_alpha
            } else {
                // alpha^2 - r^2 d2 with alpha^2 = p^2 + q^2 d1 + 2 p q sqrt(d1)
                let a2 = &p * &p + q * q * d1 - &r * &r * d2;
                let b2 = Rational::from_integer(BigInt::from(2)) * &p * q;
                match sign_ab(&a2, &b2, d1) {
                    1 => s_alpha,
                    -1 => s_r,
                    _ => 0,
                }
            }
        };
        s.cmp(&0)
    }

    /// Compare with a rational.
    pub fn cmp_rational(&self, r: &Rational) -> Ordering {
        sign_ab(&(&self.a - r), &self.b, &self.d).cmp(&0)
    }

    /// `self * k + m` for rationals `k`, `m`.
    pub fn affine(&self, k: &Rational, m: &Rational) -> Quad {
        Quad::new(&self.a * k + m, &self.b * k, self.d.clone())
    }

    /// Rational bounds `lo <= self <= hi` with `hi - lo <= |b| 2^-bits`.
    pub fn bounds(&self, bits: u32) -> (Rational, Rational) {
        if self.b.is_zero() {
            return (self.a.clone(), self.a.clone());
        }
        let (slo, shi) = sqrt_bounds(&self.d, bits);
        let x = &self.a + &self.b * &slo;
        let y = &self.a + &self.b * &shi;
        if x <= y {
            (x, y)
        } else {
            (y, x)
        }
    }

    /// An enclosing binary64 interval.
    pub fn interval(&self) -> Iv {
        let a = Iv::of(&self.a);
        if self.b.is_zero() {
            return a;
        }
        a.plus(Iv::of(&self.b).times(Iv::of(&self.d).sqrt()))
    }

    /// The nearest binary64 value (within an ulp or two; for output).
    pub fn to_f64(&self) -> f64 {
        if self.b.is_zero() {
            return crate::io::number::nearest_f64(&self.a);
        }
        let (lo, hi) = self.bounds(80);
        let m = (lo + hi) / Rational::from_integer(BigInt::from(2));
        crate::io::number::nearest_f64(&m)
    }

    /// The defining polynomial (coefficients from degree 0 up), square-free:
    /// `x - a` for a rational, `(x - a)^2 - b^2 d` otherwise.
    pub fn polynomial(&self) -> Vec<Rational> {
        if self.b.is_zero() {
            return vec![-self.a.clone(), Rational::one()];
        }
        let two = Rational::from_integer(BigInt::from(2));
        vec![
            &self.a * &self.a - &self.b * &self.b * &self.d,
            -(two * &self.a),
            Rational::one(),
        ]
    }

    /// An isolating interval of `self` among the roots of `polynomial`:
    /// rational ends, the conjugate `a - b sqrt(d)` outside.
    pub fn isolating_interval(&self) -> (Rational, Rational) {
        if self.b.is_zero() {
            return (self.a.clone(), self.a.clone());
        }
        let conj = Quad {
            a: self.a.clone(),
            b: -self.b.clone(),
            d: self.d.clone(),
        };
        let mut bits = 16;
        loop {
            let (lo, hi) = self.bounds(bits);
            if conj.cmp_rational(&lo) == Ordering::Less
                || conj.cmp_rational(&hi) == Ordering::Greater
            {
                return (lo, hi);
            }
            bits *= 2;
        }
    }
}

/// The exact square root of a rational when it is one.
pub fn rational_sqrt(d: &Rational) -> Option<Rational> {
    if d.is_negative() {
        return None;
    }
    let n = d.numer().sqrt();
    let m = d.denom().sqrt();
    if &(&n * &n) == d.numer() && &(&m * &m) == d.denom() {
        Some(Rational::new(n, m))
    } else {
        None
    }
}

/// Rational bounds of `sqrt(d)` (`d >= 0`) of width at most `2^-bits`.
pub fn sqrt_bounds(d: &Rational, bits: u32) -> (Rational, Rational) {
    // sqrt(n / m) = sqrt(n m) / m; floor(sqrt(n m 4^k)) / (m 2^k) <= sqrt(d).
    let nm: BigInt = d.numer() * d.denom();
    let scale = BigInt::one() << (2 * bits as usize);
    let s = (nm * &scale).sqrt();
    let den = d.denom() * (BigInt::one() << bits as usize);
    let lo = Rational::new(s.clone(), den.clone());
    let hi = Rational::new(s + BigInt::one(), den);
    // The width is 1 / (m 2^bits) <= 2^-bits.
    (lo, hi)
}

/// A rational strictly between `x < y`.
pub fn rational_between(x: &Quad, y: &Quad) -> Rational {
    debug_assert_eq!(x.cmp_exact(y), Ordering::Less);
    let two = Rational::from_integer(BigInt::from(2));
    let mut bits = 8;
    loop {
        let (_, xh) = x.bounds(bits);
        let (yl, _) = y.bounds(bits);
        if xh < yl {
            // keep the numbers short: a dyadic between the two when there is one
            let mid = (&xh + &yl) / &two;
            return short_between(&xh, &yl).unwrap_or(mid);
        }
        bits *= 2;
    }
}

/// A rational with a small denominator strictly between `lo < hi`, found by
/// the Stern-Brocot (continued fraction) descent, if one is found quickly.
pub(crate) fn short_between(lo: &Rational, hi: &Rational) -> Option<Rational> {
    // Simplest rational in the open interval (lo, hi).
    let fl = lo.floor();
    if &(&fl + Rational::one()) < hi {
        let c = &fl + Rational::one();
        if &c > lo {
            return Some(c);
        }
    }
    simplest_between(lo, hi, 0)
}

fn simplest_between(lo: &Rational, hi: &Rational, depth: u32) -> Option<Rational> {
    if depth > 200 {
        return None;
    }
    let fl = lo.floor();
    // an integer strictly inside
    let c = &fl + Rational::one();
    if &c < hi {
        return Some(if &fl > lo { fl } else { c });
    }
    // lo and hi share the integer part fl: recurse on the reciprocals
    let (l, h) = (lo - &fl, hi - &fl);
    if l.is_zero() {
        // (0, h): 1 / n with n > 1 / h
        let n = (Rational::one() / &h).floor() + Rational::one();
        return Some(fl + Rational::one() / n);
    }
    let inner = simplest_between(&(Rational::one() / &h), &(Rational::one() / &l), depth + 1)?;
    Some(fl + Rational::one() / inner)
}

/// The real roots of `p2 x^2 + p1 x + p0` (not all zero), increasing;
/// a double root once.
pub fn quadratic_roots(p2: &Rational, p1: &Rational, p0: &Rational) -> Vec<Quad> {
    if p2.is_zero() {
        if p1.is_zero() {
            return Vec::new();
        }
        return vec![Quad::rational(-p0 / p1)];
    }
    let four = Rational::from_integer(BigInt::from(4));
    let two = Rational::from_integer(BigInt::from(2));
    let disc = p1 * p1 - four * p2 * p0;
    if disc.is_negative() {
        return Vec::new();
    }
    let a = -p1 / (&two * p2);
    if disc.is_zero() {
        return vec![Quad::rational(a)];
    }
    let b = Rational::one() / (&two * p2.abs());
    vec![
        Quad::new(a.clone(), -b.clone(), disc.clone()),
        Quad::new(a, b, disc),
    ]
}

/// A closed binary64 interval, rounded outwards.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Iv {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl Iv {
    /// The point interval (exact value).
    pub fn point(v: f64) -> Iv {
        Iv { lo: v, hi: v }
    }
    /// An interval holding the rational `q`.
    pub fn of(q: &Rational) -> Iv {
        let v = crate::io::number::nearest_f64(q);
        if Rational::from_float(v).as_ref() == Some(q) {
            Iv::point(v)
        } else {
            Iv {
                lo: next_down(v),
                hi: next_up(v),
            }
        }
    }
    /// Widen by one ulp each way.
    fn out(lo: f64, hi: f64) -> Iv {
        Iv {
            lo: next_down(lo),
            hi: next_up(hi),
        }
    }
    /// Sum.
    pub fn plus(self, o: Iv) -> Iv {
        Iv::out(self.lo + o.lo, self.hi + o.hi)
    }
    /// Difference.
    pub fn minus(self, o: Iv) -> Iv {
        Iv::out(self.lo - o.hi, self.hi - o.lo)
    }
    /// Negation (exact).
    pub fn negated(self) -> Iv {
        Iv {
            lo: -self.hi,
            hi: -self.lo,
        }
    }
    /// Product.
    pub fn times(self, o: Iv) -> Iv {
        let c = [
            self.lo * o.lo,
            self.lo * o.hi,
            self.hi * o.lo,
            self.hi * o.hi,
        ];
        let lo = c.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = c.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        Iv::out(lo, hi)
    }
    /// Quotient (`o` must not contain zero; otherwise the whole line).
    pub fn over(self, o: Iv) -> Iv {
        if o.lo <= 0.0 && o.hi >= 0.0 {
            return Iv {
                lo: f64::NEG_INFINITY,
                hi: f64::INFINITY,
            };
        }
        let c = [
            self.lo / o.lo,
            self.lo / o.hi,
            self.hi / o.lo,
            self.hi / o.hi,
        ];
        let lo = c.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = c.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        Iv::out(lo, hi)
    }
    /// Square root of the non-negative part.
    pub fn sqrt(self) -> Iv {
        let lo = if self.lo <= 0.0 {
            0.0
        } else {
            next_down(self.lo.sqrt()).max(0.0)
        };
        let hi = if self.hi <= 0.0 {
            0.0
        } else {
            next_up(self.hi.sqrt())
        };
        Iv { lo, hi }
    }
    /// True when the two intervals share a point.
    pub fn meets(self, o: Iv) -> bool {
        self.lo <= o.hi && o.lo <= self.hi
    }
    /// Midpoint.
    pub fn mid(self) -> f64 {
        0.5 * (self.lo + self.hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(n: i64, d: i64) -> Rational {
        Rational::new(BigInt::from(n), BigInt::from(d))
    }

    /// Comparisons against values worked out by hand: sqrt 2 = 1.41421...,
    /// sqrt 3 = 1.73205..., so 1 + sqrt 2 < 3/2 + sqrt 3 / 2 (2.41421 vs
    /// 2.36602 is false: the second is smaller) and equal numbers with
    /// different spellings compare equal.
    #[test]
    fn quad_comparisons_are_exact() {
        let x = Quad::new(q(1, 1), q(1, 1), q(2, 1)); // 2.41421
        let y = Quad::new(q(3, 2), q(1, 2), q(3, 1)); // 2.36603
        assert_eq!(x.cmp_exact(&y), Ordering::Greater);
        assert_eq!(y.cmp_exact(&x), Ordering::Less);
        // sqrt 8 = 2 sqrt 2
        let a = Quad::new(q(0, 1), q(1, 1), q(8, 1));
        let b = Quad::new(q(0, 1), q(2, 1), q(2, 1));
        assert_eq!(a.cmp_exact(&b), Ordering::Equal);
        // sqrt 2 + sqrt 3 vs sqrt(10) (3.146 vs 3.162): less
        let c = Quad::new(q(0, 1), q(1, 1), q(2, 1));
        let s = Quad::new(q(0, 1), q(-1, 1), q(3, 1)); // -sqrt 3
        let t = Quad::new(q(0, 1), q(1, 1), q(10, 1));
        // c - s = sqrt2 + sqrt3; compare via c vs s + sqrt10 is not a Quad:
        // test sign of sqrt2 - sqrt10 + sqrt3 through cmp of (sqrt2) with (sqrt10 - sqrt3)?
        // Instead: sqrt 2 < sqrt 10 - 1 (1.414 < 2.162).
        let u = Quad::new(q(-1, 1), q(1, 1), q(10, 1));
        assert_eq!(c.cmp_exact(&u), Ordering::Less);
        assert_eq!(s.sign(), -1);
        assert_eq!(t.cmp_rational(&q(316, 100)), Ordering::Greater);
        assert_eq!(t.cmp_rational(&q(317, 100)), Ordering::Less);
        // perfect squares collapse
        assert_eq!(
            Quad::new(q(1, 1), q(1, 1), q(9, 4)).as_rational(),
            Some(&q(5, 2))
        );
    }

    #[test]
    fn roots_and_between() {
        // x^2 - 2: -sqrt2, sqrt2
        let r = quadratic_roots(&q(1, 1), &q(0, 1), &q(-2, 1));
        assert_eq!(r.len(), 2);
        assert_eq!(r[0].cmp_exact(&r[1]), Ordering::Less);
        let m = rational_between(&r[0], &r[1]);
        assert_eq!(r[0].cmp_rational(&m), Ordering::Less);
        assert_eq!(r[1].cmp_rational(&m), Ordering::Greater);
        // between sqrt 2 and 1.5
        let s = rational_between(&r[1], &Quad::rational(q(3, 2)));
        assert!(s > q(14142, 10000) && s < q(3, 2));
        let (lo, hi) = r[1].isolating_interval();
        assert!(lo * q(1, 1) < q(14143, 10000) && hi > q(14142, 10000));
        let iv = r[1].interval();
        assert!(iv.lo <= std::f64::consts::SQRT_2 && iv.hi >= std::f64::consts::SQRT_2);
        // double root
        assert_eq!(quadratic_roots(&q(1, 1), &q(-2, 1), &q(1, 1)).len(), 1);
    }
}
