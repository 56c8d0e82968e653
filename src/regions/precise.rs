//! Certified enclosures of real numbers at any precision: closed intervals
//! with rational (dyadic) ends, rounded outwards after every operation, and
//! the few transcendental functions the areas of conic cells need (`ln`,
//! `atan`, `asin`), each from a series whose truncation error is bounded
//! explicitly.
//!
//! Nothing here relies on the platform's floating-point library: every end
//! is a rational, every rounding is a floor or a ceiling of an exact
//! rational, and a series contributes its partial sum plus a proven bound on
//! its tail. The price is speed, so the areas are computed at a modest
//! precision first and at a higher one only when the enclosure is too wide
//! (`cell_area_precise` in `decompose`).
//!
//! The series:
//!
//! * `ln v = e ln 2 + 2 atanh(t)` with `v = m 2^e`, `t = (m - 1) / (m + 1)`
//!   (`|t| <= 1/3` for `m` in `[1/2, 2]`), `atanh t = sum t^(2k+1) / (2k+1)`;
//!   after `n` terms the tail is at most `t^(2n+1) / ((2n+1) (1 - t^2))`;
//!   `ln 2 = 2 atanh(1/3)`.
//! * `atan w = sum (-1)^k w^(2k+1) / (2k+1)` for `0 <= w <= 1/4`: an
//!   alternating series with decreasing terms, so the error after `n` terms
//!   is at most the first omitted term; larger arguments are reduced by
//!   `atan w = 2 atan(w / (1 + sqrt(1 + w^2)))` (the half-angle formula).
//! * `asin z = 2 atan(z / (1 + sqrt(1 - z^2)))` for `|z| <= 1`.
//!
//! All three functions are increasing, so an interval argument maps to the
//! lower bound at its lower end and the upper bound at its upper end.

use super::algebra::Quad;
use super::algebraic::Real;
use crate::kernel::Rational;
use num_bigint::BigInt;
use num_integer::Integer;
use num_traits::{One, Signed, Zero};
use std::collections::HashMap;

/// A closed interval `[lo, hi]` of the reals with rational ends.
#[derive(Debug, Clone, PartialEq)]
pub struct Ball {
    /// Lower end.
    pub lo: Rational,
    /// Upper end.
    pub hi: Rational,
}

fn int(n: i64) -> Rational {
    Rational::from_integer(BigInt::from(n))
}

/// `2^k` for any integer `k`.
fn pow2(k: i64) -> Rational {
    if k >= 0 {
        Rational::from_integer(BigInt::one() << (k as usize))
    } else {
        Rational::new(BigInt::one(), BigInt::one() << ((-k) as usize))
    }
}

/// `log2 |v|` within one (0 for zero).
fn mag(v: &Rational) -> i64 {
    if v.is_zero() {
        return 0;
    }
    v.numer().bits() as i64 - v.denom().bits() as i64
}

/// `n 2^-s` in lowest terms, without a gcd (`s >= 0`).
fn dyadic(n: BigInt, s: u64) -> Rational {
    if n.is_zero() {
        return Rational::zero();
    }
    let tz = n.trailing_zeros().unwrap_or(0).min(s);
    Rational::new_raw(n >> (tz as usize), BigInt::one() << ((s - tz) as usize))
}

/// `floor(v 2^s) / 2^s`.
fn floor_at(v: &Rational, s: i64) -> Rational {
    let (n, d) = (v.numer(), v.denom());
    if s >= 0 {
        let f = (n << (s as usize)).div_floor(d);
        dyadic(f, s as u64)
    } else {
        let f = n.div_floor(&(d << ((-s) as usize)));
        Rational::from_integer(f << ((-s) as usize))
    }
}

/// The largest multiple of `2^(log2|v| - p)` at most `v` (a lower bound
/// with about `p` significant bits).
pub fn down(v: &Rational, p: u32) -> Rational {
    if v.is_zero() || v.denom().is_one() && v.numer().bits() <= p as u64 {
        return v.clone();
    }
    floor_at(v, p as i64 - mag(v))
}

/// The smallest multiple of `2^(log2|v| - p)` at least `v`.
pub fn up(v: &Rational, p: u32) -> Rational {
    -down(&-v, p)
}

/// `floor(sqrt(v) 2^t) / 2^t` and that plus `2^-t` (`v >= 0`), with `t`
/// chosen for about `p` significant bits.
fn sqrt_point(v: &Rational, p: u32) -> (Rational, Rational) {
    if v.is_zero() {
        return (Rational::zero(), Rational::zero());
    }
    let t = (p as i64 - mag(v) / 2).max(0);
    // floor(sqrt(x)) = isqrt(floor(x)) for real x >= 0
    let scaled = (v.numer() << (2 * t as usize)).div_floor(v.denom());
    let s = scaled.sqrt();
    let exact = &s * &s == scaled && (v.numer() << (2 * t as usize)).is_multiple_of(v.denom());
    let lo = dyadic(s.clone(), t as u64);
    let hi = if exact {
        lo.clone()
    } else {
        dyadic(s + BigInt::one(), t as u64)
    };
    (lo, hi)
}

/// `floor(v 2^s)`.
fn fix_floor(v: &Rational, s: u32) -> BigInt {
    (v.numer() << (s as usize)).div_floor(v.denom())
}

/// `ceil(v 2^s)`.
fn fix_ceil(v: &Rational, s: u32) -> BigInt {
    (v.numer() << (s as usize)).div_ceil(v.denom())
}

/// `n 2^-s`.
fn from_fix(n: BigInt, s: u32) -> Rational {
    dyadic(n, s as u64)
}

/// The odd powers `x^(2k+1)` of an odd power series (atanh, atan) at
/// precision `p`, in fixed point: integers counting `2^-s` with
/// `s = p + 16`, each power rounded down (`lo`) and up (`hi`), and `stop`,
/// the term size `2^-(p + 8)` at which a sum ends.
struct OddPowers {
    s: u32,
    unit: BigInt,
    stop: BigInt,
    x2_lo: BigInt,
    x2_hi: BigInt,
    lo: BigInt,
    hi: BigInt,
}

impl OddPowers {
    /// The first power, `x` itself (`x >= 0`).
    fn new(x: &Rational, p: u32) -> OddPowers {
        let s = p + 16;
        let unit = BigInt::one() << (s as usize);
        let stop = BigInt::one() << 8; // 2^-(p + 8)
        let (lo, hi) = (fix_floor(x, s), fix_ceil(x, s));
        let x2_lo = (&lo * &lo).div_floor(&unit);
        let x2_hi = (&hi * &hi).div_ceil(&unit);
        OddPowers {
            s,
            unit,
            stop,
            x2_lo,
            x2_hi,
            lo,
            hi,
        }
    }

    /// On to the next power: both bounds times `x^2`, rounded outward.
    fn advance(&mut self) {
        self.lo = (&self.lo * &self.x2_lo).div_floor(&self.unit);
        self.hi = (&self.hi * &self.x2_hi).div_ceil(&self.unit);
    }

    /// The fixed-point sums `lo`, `hi` as rationals.
    fn enclosure(&self, lo: BigInt, hi: BigInt) -> (Rational, Rational) {
        (from_fix(lo, self.s), from_fix(hi, self.s))
    }
}

/// `atanh t` for `0 <= t <= 1/3`, enclosed (absolute error about `2^-p`).
/// The series is summed in fixed point (integers counting `2^-s`), each
/// power and term rounded down for the lower sum and up for the upper one.
fn atanh_abs(t: &Rational, p: u32) -> (Rational, Rational) {
    debug_assert!(!t.is_negative() && t <= &Rational::new(BigInt::from(1), BigInt::from(3)));
    let mut pw = OddPowers::new(t, p);
    let (mut lo, mut hi) = (BigInt::zero(), BigInt::zero());
    let mut k = 0i64;
    loop {
        let den = BigInt::from(2 * k + 1);
        lo += pw.lo.div_floor(&den);
        hi += pw.hi.div_ceil(&den);
        pw.advance();
        // the rest, sum over j > k of t^(2j+1) / (2j+1), is at most
        // t^(2k+3) / ((2k+3) (1 - t^2)) <= 9 t^(2k+3) / (8 (2k+3))
        let tail = (&pw.hi * BigInt::from(9)).div_ceil(&BigInt::from(8 * (2 * k + 3)));
        if tail <= pw.stop {
            hi += tail;
            return pw.enclosure(lo, hi);
        }
        k += 1;
    }
}

thread_local! {
    /// `ln 2` enclosed, per precision.
    static LN2: std::cell::RefCell<HashMap<u32, (Rational, Rational)>> =
        std::cell::RefCell::new(HashMap::new());
}

/// `ln 2 = 2 atanh(1/3)`, enclosed.
fn ln2(p: u32) -> (Rational, Rational) {
    LN2.with(|m| {
        m.borrow_mut()
            .entry(p)
            .or_insert_with(|| {
                let (lo, hi) = atanh_abs(&Rational::new(BigInt::from(1), BigInt::from(3)), p);
                (int(2) * lo, int(2) * hi)
            })
            .clone()
    })
}

/// `ln v` for a rational `v > 0`, enclosed.
fn ln_point(v: &Rational, p: u32) -> (Rational, Rational) {
    debug_assert!(v.is_positive());
    let e = mag(v);
    let m = v * pow2(-e); // in (1/2, 2)
    let one = Rational::one();
    let t = (&m - &one) / (&m + &one);
    let (a_lo, a_hi) = atanh_abs(&t.abs(), p);
    let (a_lo, a_hi) = if t.is_negative() {
        (-a_hi, -a_lo)
    } else {
        (a_lo, a_hi)
    };
    let (l2_lo, l2_hi) = ln2(p);
    let two = int(2);
    let ev = int(e);
    let (e_lo, e_hi) = if e >= 0 {
        (&ev * &l2_lo, &ev * &l2_hi)
    } else {
        (&ev * &l2_hi, &ev * &l2_lo)
    };
    (&two * a_lo + e_lo, &two * a_hi + e_hi)
}

/// `atan w` for a rational `w`, enclosed.
fn atan_point(w: &Rational, p: u32) -> (Rational, Rational) {
    if w.is_negative() {
        let (lo, hi) = atan_point(&-w, p);
        return (-hi, -lo);
    }
    if w.is_zero() {
        return (Rational::zero(), Rational::zero());
    }
    let quarter = Rational::new(BigInt::from(1), BigInt::from(4));
    if w > &quarter {
        // atan w = 2 atan(j), j = w / (1 + sqrt(1 + w^2)), increasing in w
        let one = Rational::one();
        let (s_lo, s_hi) = sqrt_point(&(&one + w * w), p + 8);
        let j_lo = down(&(w / (&one + s_hi)), p + 8);
        let j_hi = up(&(w / (&one + s_lo)), p + 8);
        let lo = atan_point(&j_lo, p).0;
        let hi = atan_point(&j_hi, p).1;
        return (int(2) * lo, int(2) * hi);
    }
    let mut pw = OddPowers::new(w, p);
    let (mut lo, mut hi) = (BigInt::zero(), BigInt::zero());
    let mut k = 0i64;
    loop {
        let den = BigInt::from(2 * k + 1);
        let (t_lo, t_hi) = (pw.lo.div_floor(&den), pw.hi.div_ceil(&den));
        if k % 2 == 0 {
            lo += t_lo;
            hi += t_hi;
        } else {
            lo -= t_hi;
            hi -= t_lo;
        }
        pw.advance();
        // the first omitted term bounds the error of the partial sum
        let next = pw.hi.div_ceil(&BigInt::from(2 * k + 3));
        if next <= pw.stop {
            return pw.enclosure(lo - &next, hi + next);
        }
        k += 1;
    }
}

/// `asin z` for a rational `|z| <= 1`, enclosed.
fn asin_point(z: &Rational, p: u32) -> (Rational, Rational) {
    if z.is_negative() {
        let (lo, hi) = asin_point(&-z, p);
        return (-hi, -lo);
    }
    // asin z = 2 atan(z / (1 + sqrt(1 - z^2))), increasing in z
    let one = Rational::one();
    let (s_lo, s_hi) = sqrt_point(&(&one - z * z), p + 8);
    let j_lo = down(&(z / (&one + s_hi)), p + 8);
    let j_hi = up(&(z / (&one + s_lo)), p + 8);
    (
        int(2) * atan_point(&j_lo, p).0,
        int(2) * atan_point(&j_hi, p).1,
    )
}

impl Ball {
    /// The point `v`.
    pub fn point(v: Rational) -> Ball {
        Ball {
            lo: v.clone(),
            hi: v,
        }
    }

    /// An enclosure of `x` with about `p` significant bits.
    pub fn of_quad(x: &Quad, p: u32) -> Ball {
        if let Some(r) = x.as_rational() {
            return Ball::point(r.clone());
        }
        // width |b| 2^-bits, relative to the number's size
        let radical = mag(&x.b) + mag(&x.d) / 2;
        let scale = if x.a.is_zero() {
            radical
        } else {
            mag(&x.a).max(radical)
        };
        let extra = (mag(&x.b) - scale).max(0) as u32;
        let (lo, hi) = x.bounds(p + 8 + extra);
        Ball {
            lo: down(&lo, p + 8),
            hi: up(&hi, p + 8),
        }
    }

    /// An enclosure of a real algebraic number with about `p + 8`
    /// significant bits.
    pub fn of_real(x: &Real, p: u32) -> Ball {
        match x {
            Real::Q(q) => Ball::of_quad(q, p),
            Real::A(_) => {
                if let Some(r) = x.as_rational() {
                    return Ball::point(r.clone());
                }
                // the magnitude from a coarse enclosure, then the width
                // 2^(mag - p - 8), at most 2^-(p + 8) for small numbers
                let (lo, hi) = x.bounds(16);
                let m = mag(&lo).max(mag(&hi)).max(0);
                let bits = (p as i64 + 8 - m).max(1) as u32;
                let (lo, hi) = x.bounds(bits);
                Ball {
                    lo: down(&lo, p + 8),
                    hi: up(&hi, p + 8),
                }
            }
        }
    }

    fn round(lo: Rational, hi: Rational, p: u32) -> Ball {
        Ball {
            lo: down(&lo, p),
            hi: up(&hi, p),
        }
    }

    /// Sum.
    pub fn add(&self, o: &Ball, p: u32) -> Ball {
        Ball::round(&self.lo + &o.lo, &self.hi + &o.hi, p)
    }

    /// Difference.
    pub fn sub(&self, o: &Ball, p: u32) -> Ball {
        Ball::round(&self.lo - &o.hi, &self.hi - &o.lo, p)
    }

    /// Negation (exact).
    pub fn neg(&self) -> Ball {
        Ball {
            lo: -&self.hi,
            hi: -&self.lo,
        }
    }

    /// Product.
    pub fn mul(&self, o: &Ball, p: u32) -> Ball {
        let c = [
            &self.lo * &o.lo,
            &self.lo * &o.hi,
            &self.hi * &o.lo,
            &self.hi * &o.hi,
        ];
        let lo = c.iter().min().expect("four").clone();
        let hi = c.iter().max().expect("four").clone();
        Ball::round(lo, hi, p)
    }

    /// Product with a rational.
    pub fn scale(&self, k: &Rational, p: u32) -> Ball {
        let (a, b) = (&self.lo * k, &self.hi * k);
        if k.is_negative() {
            Ball::round(b, a, p)
        } else {
            Ball::round(a, b, p)
        }
    }

    /// Quotient; `None` when `o` contains zero.
    pub fn div(&self, o: &Ball, p: u32) -> Option<Ball> {
        if !o.lo.is_positive() && !o.hi.is_negative() {
            return None;
        }
        let c = [
            &self.lo / &o.lo,
            &self.lo / &o.hi,
            &self.hi / &o.lo,
            &self.hi / &o.hi,
        ];
        let lo = c.iter().min().expect("four").clone();
        let hi = c.iter().max().expect("four").clone();
        Some(Ball::round(lo, hi, p))
    }

    /// Square root of a number known to be non-negative: a negative lower
    /// end is read as 0; `None` when the whole interval is negative.
    pub fn sqrt(&self, p: u32) -> Option<Ball> {
        if self.hi.is_negative() {
            return None;
        }
        let lo = if self.lo.is_positive() {
            sqrt_point(&self.lo, p).0
        } else {
            Rational::zero()
        };
        Some(Ball {
            lo,
            hi: sqrt_point(&self.hi, p).1,
        })
    }

    /// Natural logarithm; `None` unless the interval is positive.
    pub fn ln(&self, p: u32) -> Option<Ball> {
        if !self.lo.is_positive() {
            return None;
        }
        Some(Ball::round(
            ln_point(&self.lo, p).0,
            ln_point(&self.hi, p).1,
            p,
        ))
    }

    /// Arc sine of a number known to lie in `[-1, 1]` (the interval is
    /// clamped to it).
    pub fn asin(&self, p: u32) -> Ball {
        let one = Rational::one();
        let lo = self.lo.clone().clamp(-&one, one.clone());
        let hi = self.hi.clone().clamp(-&one, one);
        Ball::round(asin_point(&lo, p).0, asin_point(&hi, p).1, p)
    }

    /// Arc tangent.
    pub fn atan(&self, p: u32) -> Ball {
        Ball::round(atan_point(&self.lo, p).0, atan_point(&self.hi, p).1, p)
    }

    /// Width.
    pub fn width(&self) -> Rational {
        &self.hi - &self.lo
    }

    /// The midpoint's sign (for choosing between equivalent formulas).
    pub fn mid_sign(&self) -> i32 {
        let m = &self.lo + &self.hi;
        if m.is_positive() {
            1
        } else if m.is_negative() {
            -1
        } else {
            0
        }
    }
}

/// `F(x)` with `F' = sqrt(a x^2 + b x + c)` (the formula of
/// `curves::sqrt_quadratic_integral`, Gradshteyn and Ryzhik 2.261-2.262),
/// enclosed for `x` in the ball; `None` when the precision does not
/// suffice to choose a branch of the formula (the caller raises it).
pub fn sqrt_quadratic_integral(
    a: &Rational,
    b: &Rational,
    c: &Rational,
    x: &Ball,
    p: u32,
) -> Option<Ball> {
    let disc = x
        .mul(x, p)
        .scale(a, p)
        .add(&x.scale(b, p), p)
        .add(&Ball::point(c.clone()), p);
    let s = disc.sqrt(p)?;
    if a.is_zero() {
        if b.is_zero() {
            if c.is_negative() {
                return None;
            }
            let (r_lo, r_hi) = sqrt_point(c, p);
            return Some(x.mul(&Ball { lo: r_lo, hi: r_hi }, p));
        }
        // 2 / (3 b) disc^(3/2)
        let k = int(2) / (int(3) * b);
        return Some(disc.mul(&s, p).scale(&k, p));
    }
    let u = x.scale(&(int(2) * a), p).add(&Ball::point(b.clone()), p);
    let t1 = u.mul(&s, p).scale(&(Rational::one() / (int(4) * a)), p);
    let q4 = int(4) * a * c - b * b;
    if q4.is_zero() {
        return Some(t1);
    }
    let k = &q4 / (int(8) * a);
    let integral_inv = if a.is_positive() {
        let (sa_lo, sa_hi) = sqrt_point(a, p);
        let sa = Ball {
            lo: sa_lo,
            hi: sa_hi,
        };
        let two_sa_s = sa.mul(&s, p).scale(&int(2), p);
        // ln |2 sqrt(a) s + u|, written without cancellation:
        // (2 sqrt(a) s)^2 - u^2 = 4 a c - b^2
        let l = if u.mid_sign() >= 0 {
            two_sa_s.add(&u, p).ln(p)?
        } else {
            let (l_lo, l_hi) = ln_point(&q4.abs(), p);
            Ball { lo: l_lo, hi: l_hi }.sub(&two_sa_s.sub(&u, p).ln(p)?, p)
        };
        l.div(&sa, p)?
    } else {
        let (sa_lo, sa_hi) = sqrt_point(&-a, p);
        let sa = Ball {
            lo: sa_lo,
            hi: sa_hi,
        };
        let rr = b * b - int(4) * a * c;
        if !rr.is_positive() {
            return None;
        }
        let (r_lo, r_hi) = sqrt_point(&rr, p);
        let arg = u.div(&Ball { lo: r_lo, hi: r_hi }, p)?;
        arg.asin(p).div(&sa, p)?.neg()
    };
    Some(t1.add(&integral_inv.scale(&k, p), p))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(n: i64, d: i64) -> Rational {
        Rational::new(BigInt::from(n), BigInt::from(d))
    }

    fn f(v: &Rational) -> f64 {
        crate::io::number::nearest_f64(v)
    }

    /// Enclosures hold the values of the platform's functions (within an
    /// ulp or two: `std` documents them as such) and are narrow.
    #[test]
    fn functions_enclose_known_values() {
        let p = 80;
        let tight = |b: (Rational, Rational), want: f64| {
            let (lo, hi) = (f(&b.0), f(&b.1));
            let ulps = want.abs() * 4e-16 + 1e-300;
            assert!(lo <= want + ulps, "{lo} {want}");
            assert!(hi >= want - ulps, "{hi} {want}");
            assert!(f(&(&b.1 - &b.0)) < 1e-20, "width");
        };
        for &(n, d) in &[(1, 1), (2, 1), (3, 7), (1000, 3), (1, 1000), (123456, 1)] {
            tight(ln_point(&q(n, d), p), (n as f64 / d as f64).ln());
        }
        for &(n, d) in &[(1, 5), (1, 1), (7, 2), (-3, 4), (100, 1)] {
            tight(atan_point(&q(n, d), p), (n as f64 / d as f64).atan());
        }
        for &(n, d) in &[(1, 2), (1, 1), (-1, 1), (3, 5), (-99, 100)] {
            tight(asin_point(&q(n, d), p), (n as f64 / d as f64).asin());
        }
        // ln 1 = 0 and asin 0 = 0 exactly enclosed
        let z = ln_point(&q(1, 1), p);
        assert!(z.0 <= q(0, 1) && z.1 >= q(0, 1));
    }

    /// The closed forms of pi and ln 2 from independent identities:
    /// 4 atan 1 = pi, 2 asin 1 = pi, ln 8 = 3 ln 2, to 1e-30.
    #[test]
    fn identities_hold_to_high_precision() {
        let p = 120;
        let pi_a = atan_point(&q(1, 1), p);
        let pi_b = asin_point(&q(1, 1), p);
        // 4 atan 1 and 2 asin 1 must overlap
        let (a_lo, a_hi) = (q(4, 1) * &pi_a.0, q(4, 1) * &pi_a.1);
        let (b_lo, b_hi) = (q(2, 1) * &pi_b.0, q(2, 1) * &pi_b.1);
        assert!(a_lo <= b_hi && b_lo <= a_hi);
        assert!(f(&(&a_hi - &a_lo)) < 1e-30);
        // pi to 30 digits: 3.14159265358979323846264338327
        let pi_lo = q(314159265358979323, 100000000000000000);
        let pi_hi = q(314159265358979324, 100000000000000000);
        assert!(a_lo < pi_hi && a_hi > pi_lo);
        let l8 = ln_point(&q(8, 1), p);
        let l2 = ln_point(&q(2, 1), p);
        assert!(l8.0 <= q(3, 1) * &l2.1 && q(3, 1) * &l2.0 <= l8.1);
        let s2 = sqrt_point(&q(2, 1), p);
        assert!(&s2.0 * &s2.0 <= q(2, 1) && &s2.1 * &s2.1 >= q(2, 1));
        assert_eq!(sqrt_point(&q(9, 4), p), (q(3, 2), q(3, 2)));
    }

    /// Integrals worked out by hand: the unit circle's upper half,
    /// integral of sqrt(1 - x^2) over [-1, 1] = pi / 2; and
    /// integral of sqrt(x^2 + 1) over [0, 1] = (sqrt 2 + ln(1 + sqrt 2)) / 2
    /// = 1.14779357469631903...; and sqrt(2 x + 1) over [0, 4]:
    /// (9^(3/2) - 1) / 3 = 26 / 3.
    #[test]
    fn integrals_match_hand_values() {
        let p = 100;
        let at = |a: Rational, b: Rational, c: Rational, x: Rational| {
            sqrt_quadratic_integral(&a, &b, &c, &Ball::point(x), p).expect("defined")
        };
        let i = at(q(-1, 1), q(0, 1), q(1, 1), q(1, 1))
            .sub(&at(q(-1, 1), q(0, 1), q(1, 1), q(-1, 1)), p);
        let half_pi = std::f64::consts::FRAC_PI_2;
        assert!(f(&i.lo) <= half_pi * (1.0 + 1e-15) && f(&i.hi) >= half_pi * (1.0 - 1e-15));
        assert!(f(&i.width()) < 1e-25);
        let j =
            at(q(1, 1), q(0, 1), q(1, 1), q(1, 1)).sub(&at(q(1, 1), q(0, 1), q(1, 1), q(0, 1)), p);
        let want = 1.147_793_574_696_319;
        assert!((f(&j.lo) - want).abs() < 1e-15 && (f(&j.hi) - want).abs() < 1e-15);
        let k =
            at(q(0, 1), q(2, 1), q(1, 1), q(4, 1)).sub(&at(q(0, 1), q(2, 1), q(1, 1), q(0, 1)), p);
        assert!(k.lo <= q(26, 3) && k.hi >= q(26, 3));
    }

    /// F' = sqrt(a x^2 + b x + c), by central differences with h = 2^-20
    /// (error O(h^2)), for each branch of the closed form: a > 0 with
    /// u = 2 a x + b of either sign, a < 0, a = 0.
    #[test]
    fn integral_differentiates_back() {
        let p = 120;
        let h = q(1, 1 << 20);
        for &(a, b, c, x) in &[
            ((1, 1), (1, 2), (2, 1), (3, 10)),
            ((1, 1), (-3, 1), (5, 2), (-1, 5)),
            ((3, 1), (-7, 1), (1, 1), (0, 1)), // 4ac - b^2 < 0, u < 0
            ((-1, 1), (1, 5), (1, 1), (1, 10)),
            ((-2, 1), (1, 1), (3, 1), (-7, 10)),
            ((0, 1), (2, 1), (1, 1), (2, 5)),
        ] {
            let (a, b, c, x) = (q(a.0, a.1), q(b.0, b.1), q(c.0, c.1), q(x.0, x.1));
            let at = |x: Rational| {
                sqrt_quadratic_integral(&a, &b, &c, &Ball::point(x), p).expect("defined")
            };
            let d = at(&x + &h).sub(&at(&x - &h), p);
            let slope = f(&d.lo) / f(&(q(2, 1) * &h));
            let exact = f(&(&a * &x * &x + &b * &x + &c)).sqrt();
            assert!(
                (slope - exact).abs() < 1e-9,
                "{a} {b} {c} {x}: {slope} vs {exact}"
            );
            assert!(f(&d.width()) < 1e-28);
        }
    }
}
