//! Exact numbers for the filtered kernel's fallback: `num 2^exp / den`,
//! never reduced by a gcd.
//!
//! `num-rational` reduces every result by a gcd, and on the filtered kernel's
//! exact fallbacks (short expressions over binary64 inputs) the binary gcd
//! was most of the time (profiles of the critical-umbra and classroom
//! families). Binary64 inputs are dyadic, so this type keeps the power of two
//! apart: the denominator is odd, and is 1 until a division by a value that
//! is not dyadic. Sums align exponents by shifts, products and quotients
//! multiply; only trailing zero bits of the numerator are moved into the
//! exponent. Signs, comparisons and equality are decided without reducing;
//! [`Fraction::to_rational`] reduces once, at the boundary.

use super::Rational;
use num_bigint::{BigInt, BigUint, Sign as BigSign};
use num_traits::{One, Signed, Zero};
use std::cmp::Ordering;

/// `num * 2^exp / den` with `den >= 1` odd; zero is `0 * 2^0 / 1`, and a
/// non-zero `num` is odd (its factors of two are in `exp`).
#[derive(Clone, Debug)]
pub(crate) struct Fraction {
    num: BigInt,
    exp: i64,
    den: BigInt,
}

impl Default for Fraction {
    fn default() -> Fraction {
        Fraction::zero()
    }
}

impl Fraction {
    pub(crate) fn zero() -> Fraction {
        Fraction {
            num: BigInt::zero(),
            exp: 0,
            den: BigInt::one(),
        }
    }

    /// `num 2^exp / den` brought to the invariant (`den` odd and positive).
    fn normalized(mut num: BigInt, mut exp: i64, mut den: BigInt) -> Fraction {
        if num.is_zero() {
            return Fraction::zero();
        }
        if den.is_negative() {
            num = -num;
            den = -den;
        }
        if let Some(tz) = num.trailing_zeros() {
            if tz > 0 {
                num >>= tz;
                exp += tz as i64;
            }
        }
        if let Some(tz) = den.trailing_zeros() {
            if tz > 0 {
                den >>= tz;
                exp -= tz as i64;
            }
        }
        Fraction { num, exp, den }
    }

    /// `num 2^exp / den` (`den` non-zero) as a fraction.
    pub(crate) fn from_parts(num: BigInt, exp: i64, den: BigInt) -> Fraction {
        Fraction::normalized(num, exp, den)
    }

    /// `(m, e)` with the value `m 2^e` (`m` odd, or zero) when the value is
    /// dyadic and `|m| < 2^100`.
    pub(crate) fn dyadic_parts(&self) -> Option<(i128, i64)> {
        use num_traits::ToPrimitive;
        if !self.den.is_one() || self.num.bits() > 100 {
            return None;
        }
        Some((self.num.to_i128()?, self.exp))
    }

    /// The exact value of a finite binary64 number (0 for a non-finite one).
    pub(crate) fn from_f64(v: f64) -> Fraction {
        match super::binary64_parts(v) {
            Some((m, e)) if m != 0 => Fraction::normalized(BigInt::from(m), e, BigInt::one()),
            _ => Fraction::zero(),
        }
    }

    pub(crate) fn from_rational(q: &Rational) -> Fraction {
        Fraction::normalized(q.numer().clone(), 0, q.denom().clone())
    }

    /// The value as a reduced rational. The numerator and the denominator
    /// are odd and the power of two is apart, so a dyadic value (`den` 1)
    /// is already in lowest terms and needs no gcd; otherwise one gcd of the
    /// two odd parts reduces it.
    pub(crate) fn to_rational(&self) -> Rational {
        let (mut n, mut d) = if self.den.is_one() || self.num.is_zero() {
            (self.num.clone(), self.den.clone())
        } else {
            let g = BigInt::from(gcd(self.num.magnitude(), self.den.magnitude()));
            if g.is_one() {
                (self.num.clone(), self.den.clone())
            } else {
                (&self.num / &g, &self.den / &g)
            }
        };
        if self.exp >= 0 {
            n <<= self.exp as u64;
        } else {
            d <<= self.exp.unsigned_abs();
        }
        // lowest terms with a positive denominator: no reduction left to do
        Rational::new_raw(n, d)
    }

    /// The same value in lowest terms (one gcd of the odd parts; none for a
    /// dyadic value), still a fraction: for long sums whose unreduced terms
    /// would otherwise multiply every denominator met.
    pub(crate) fn reduced(&self) -> Fraction {
        if self.den.is_one() || self.num.is_zero() {
            return self.clone();
        }
        let g = BigInt::from(gcd(self.num.magnitude(), self.den.magnitude()));
        if g.is_one() {
            return self.clone();
        }
        Fraction {
            num: &self.num / &g,
            exp: self.exp,
            den: &self.den / &g,
        }
    }

    /// The bit length of the numerator plus that of the denominator (the
    /// power of two apart): the size that multiplications pay for.
    pub(crate) fn bits(&self) -> u64 {
        self.num.bits() + self.den.bits()
    }

    /// The value as a rational that is not necessarily in lowest terms
    /// (no gcd), for the conversions that accept any terms.
    fn raw_rational(&self) -> Rational {
        let (n, d) = if self.exp >= 0 {
            (&self.num << self.exp as u64, self.den.clone())
        } else {
            (self.num.clone(), &self.den << self.exp.unsigned_abs())
        };
        Rational::new_raw(n, d)
    }

    /// The binary64 value nearest to this one (ties to even), without
    /// reducing: the quotient is rounded from the value, whatever its terms.
    pub(crate) fn nearest_f64(&self) -> f64 {
        crate::io::number::nearest_f64(&self.raw_rational())
    }

    pub(crate) fn signum(&self) -> Ordering {
        match self.num.sign() {
            BigSign::Minus => Ordering::Less,
            BigSign::NoSign => Ordering::Equal,
            BigSign::Plus => Ordering::Greater,
        }
    }

    pub(crate) fn neg(&self) -> Fraction {
        Fraction {
            num: -&self.num,
            exp: self.exp,
            den: self.den.clone(),
        }
    }

    pub(crate) fn add(&self, o: &Fraction) -> Fraction {
        if self.num.is_zero() {
            return o.clone();
        }
        if o.num.is_zero() {
            return self.clone();
        }
        let e = self.exp.min(o.exp);
        let a = &self.num << (self.exp - e) as u64;
        let b = &o.num << (o.exp - e) as u64;
        if self.den == o.den {
            Fraction::normalized(a + b, e, self.den.clone())
        } else {
            Fraction::normalized(a * &o.den + b * &self.den, e, &self.den * &o.den)
        }
    }

    pub(crate) fn sub(&self, o: &Fraction) -> Fraction {
        self.add(&o.neg())
    }

    pub(crate) fn mul(&self, o: &Fraction) -> Fraction {
        if self.num.is_zero() || o.num.is_zero() {
            return Fraction::zero();
        }
        // odd times odd: already normalized
        Fraction {
            num: &self.num * &o.num,
            exp: self.exp + o.exp,
            den: &self.den * &o.den,
        }
    }

    /// `self / o`; division by zero gives zero (the filtered kernel divides
    /// only by values it has decided are not zero; this keeps it total).
    pub(crate) fn div(&self, o: &Fraction) -> Fraction {
        if self.num.is_zero() || o.num.is_zero() {
            return Fraction::zero();
        }
        Fraction::normalized(&self.num * &o.den, self.exp - o.exp, &self.den * &o.num)
    }

    /// Exact comparison, by the sign of the difference.
    pub(crate) fn cmp(&self, o: &Fraction) -> Ordering {
        self.sub(o).signum()
    }
}

impl PartialEq for Fraction {
    fn eq(&self, o: &Fraction) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}

/// The greatest common divisor of `a` and `b` (`gcd(0, 0) = 0`).
///
/// The values the kernel reduces are a few limbs long (output coordinates:
/// about 120 bits each part, some a few hundred), where `num-integer`'s
/// binary gcd allocates a new number at every one-bit step. This one runs
/// Lehmer's algorithm (Knuth, TAOCP vol. 2, 4.5.2, Algorithm L): the
/// quotients of the leading 64 bits are simulated on machine words and
/// applied to the full numbers as one 2 x 2 step, about 60 bits at a time;
/// below 2^128 the binary algorithm finishes on `u128`.
pub(crate) fn gcd(a: &BigUint, b: &BigUint) -> BigUint {
    let (mut a, mut b) = if a >= b {
        (a.clone(), b.clone())
    } else {
        (b.clone(), a.clone())
    };
    loop {
        if let (Some(x), Some(y)) = (to_u128(&a), to_u128(&b)) {
            return BigUint::from(gcd_u128(x, y));
        }
        if b.is_zero() {
            return a;
        }
        // a >= b > 0, a at least 2^128
        let shift = a.bits() - 64;
        let x = to_u128(&(&a >> shift)).expect("64 bits") as i128;
        let y = to_u128(&(&b >> shift)).expect("at most 64 bits") as i128;
        // cofactors: a' = ca a + cb b, b' = cc a + cd b
        let (mut ca, mut cb, mut cc, mut cd) = (1i128, 0i128, 0i128, 1i128);
        let (mut x, mut y) = (x, y);
        while y + cc != 0 && y + cd != 0 {
            let q = (x + ca) / (y + cc);
            if q != (x + cb) / (y + cd) {
                break;
            }
            (ca, cc) = (cc, ca - q * cc);
            (cb, cd) = (cd, cb - q * cd);
            (x, y) = (y, x - q * y);
        }
        if cb != 0 {
            // the step is unimodular, so the gcd is kept; Knuth's conditions
            // keep both results non-negative and smaller (magnitudes are
            // taken, and progress checked, anyway)
            let (ba, bb) = (BigInt::from(a.clone()), BigInt::from(b.clone()));
            let na = (&ba * BigInt::from(ca) + &bb * BigInt::from(cb))
                .into_parts()
                .1;
            let nb = (&ba * BigInt::from(cc) + &bb * BigInt::from(cd))
                .into_parts()
                .1;
            let (na, nb) = if na >= nb { (na, nb) } else { (nb, na) };
            if na < a {
                (a, b) = (na, nb);
                continue;
            }
        }
        // no quotient simulated: one full division step
        let r = &a % &b;
        a = b;
        b = r;
    }
}

fn to_u128(x: &BigUint) -> Option<u128> {
    use num_traits::ToPrimitive;
    x.to_u128()
}

/// Stein's binary gcd on machine words.
fn gcd_u128(mut a: u128, mut b: u128) -> u128 {
    if a == 0 {
        return b;
    }
    if b == 0 {
        return a;
    }
    let shift = (a | b).trailing_zeros();
    a >>= a.trailing_zeros();
    loop {
        b >>= b.trailing_zeros();
        if a > b {
            std::mem::swap(&mut a, &mut b);
        }
        b -= a;
        if b == 0 {
            return a << shift;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::test_values::q;

    #[test]
    fn operations_agree_with_rationals() {
        let mut rng = crate::rng::SplitMix64(0x9e37_79b9_7f4a_7c15);
        let mut values: Vec<Rational> = vec![q(0, 1), q(1, 1), q(-3, 4), q(1, 3), q(-10, 7)];
        for _ in 0..40 {
            let bits = rng.next_u64();
            let v = match bits % 3 {
                0 => f64::from_bits(rng.next_u64()),
                1 => (bits % 1000) as f64 / 64.0 - 7.0,
                _ => f64::from_bits(rng.next_u64() >> 12), // subnormal
            };
            if let Some(r) = Rational::from_float(v) {
                values.push(r);
            }
            values.push(q((bits % 97) as i64 - 48, (bits % 89) as i64 + 1));
        }
        // the same reduced rational: numerator and denominator (equality of
        // rationals compares values, so an unreduced result would pass it)
        let same = |a: Rational, b: Rational| {
            assert_eq!((a.numer(), a.denom()), (b.numer(), b.denom()));
        };
        for x in &values {
            let fx = Fraction::from_rational(x);
            same(fx.to_rational(), x.clone());
            for y in &values {
                let fy = Fraction::from_rational(y);
                same(fx.add(&fy).to_rational(), x + y);
                same(fx.sub(&fy).to_rational(), x - y);
                same(fx.mul(&fy).to_rational(), x * y);
                if !y.is_zero() {
                    same(fx.div(&fy).to_rational(), x / y);
                }
                assert_eq!(fx.cmp(&fy), x.cmp(y));
                assert_eq!(fx == fy, x == y);
            }
        }
        assert!(values.len() > 60);
    }

    #[test]
    fn reduced_keeps_the_value_in_lowest_terms() {
        // products of non-dyadic values, unreduced: `reduced` must give the
        // same value with the reduced rational's own numerator and
        // denominator (and keep the power of two apart)
        let mut rng = crate::rng::SplitMix64(23);
        let mut n = 0;
        for _ in 0..200 {
            let a = q(
                (rng.next_u64() % 2001) as i64 - 1000,
                (rng.next_u64() % 999) as i64 + 1,
            );
            let b = q(
                (rng.next_u64() % 77) as i64 - 38,
                (rng.next_u64() % 45) as i64 + 1,
            );
            let f = Fraction::from_rational(&a)
                .mul(&Fraction::from_rational(&b))
                .div(&Fraction::from_rational(&(q(6, 1) + b.abs())));
            let r = f.reduced();
            let want = f.to_rational();
            let got = r.to_rational();
            assert_eq!((got.numer(), got.denom()), (want.numer(), want.denom()));
            assert_eq!(r.cmp(&f), Ordering::Equal);
            // lowest terms already: the odd parts have no common factor
            assert!(gcd(r.num.magnitude(), r.den.magnitude()).is_one() || r.num.is_zero());
            assert!(r.bits() <= f.bits());
            n += 1;
        }
        assert_eq!(n, 200);
    }

    #[test]
    fn gcd_equals_the_library_gcd_at_every_size() {
        use num_integer::Integer;
        let mut rng = crate::rng::SplitMix64(7);
        let mut random = |limbs: u64| {
            let mut x = BigUint::from(0u32);
            for _ in 0..limbs {
                x = (x << 64u32) + BigUint::from(rng.next_u64());
            }
            x
        };
        let mut checked = [0usize; 3];
        for round in 0..1500u64 {
            // a common factor of 0 to 4 limbs times two cofactors of 0 to 5,
            // so sizes cross the machine-word path's 128-bit edge on either
            // side and reach several Lehmer steps
            let common = random(round % 5).max(BigUint::from(1u32));
            let a = &common * random((round / 5) % 6);
            let b = &common * random((round / 30) % 6);
            let g = gcd(&a, &b);
            assert_eq!(g, a.gcd(&b), "gcd({a}, {b})");
            assert_eq!(g, gcd(&b, &a));
            let path = match (a.bits() <= 128, b.bits() <= 128) {
                (true, true) => 0,
                (false, false) => 2,
                _ => 1,
            };
            checked[path] += 1;
        }
        assert!(checked.iter().all(|&n| n > 50), "{checked:?}");
        let zero = BigUint::from(0u32);
        assert_eq!(gcd(&zero, &zero), zero);
        let big = BigUint::from(3u32) << 300u32;
        assert_eq!(gcd(&big, &zero), big);
        assert_eq!(gcd(&zero, &BigUint::from(12u32)), BigUint::from(12u32));
    }

    #[test]
    fn nearest_f64_rounds_the_value_as_the_reduced_rational_does() {
        let mut rng = crate::rng::SplitMix64(11);
        let mut n = 0;
        for _ in 0..300 {
            let a = f64::from_bits(rng.next_u64() >> 2);
            let b = (rng.next_u64() % 1_000_003) as f64 * 3.0 + 1.0;
            let (Some(x), Some(y)) = (Rational::from_float(a), Rational::from_float(b)) else {
                continue;
            };
            for f in [
                Fraction::from_rational(&x).div(&Fraction::from_rational(&y)),
                Fraction::from_rational(&x).mul(&Fraction::from_rational(&y)),
                Fraction::from_rational(&x).neg(),
            ] {
                let reference = crate::io::number::nearest_f64(&f.to_rational());
                assert_eq!(f.nearest_f64().to_bits(), reference.to_bits(), "{f:?}");
                n += 1;
            }
        }
        assert!(n > 600);
    }

    #[test]
    fn binary64_values_convert_exactly() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -1.5,
            0.1,
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::from_bits(1),
            -f64::from_bits(0x000f_ffff_ffff_ffff),
            3.0e-300,
        ] {
            let f = Fraction::from_f64(v);
            assert_eq!(f.to_rational(), Rational::from_float(v).unwrap(), "{v:e}");
            assert_eq!(f.signum(), v.partial_cmp(&0.0).unwrap());
        }
        assert_eq!(Fraction::from_f64(f64::NAN).to_rational(), q(0, 1));
        // division by zero stays total
        assert_eq!(
            Fraction::from_f64(2.0).div(&Fraction::zero()).to_rational(),
            q(0, 1)
        );
    }
}
