//! Exact central projections of dyadic points (binary64 values, and
//! dyadic rationals of up to 100 significant bits) onto axis-aligned planes
//! in machine integers: the filtered kernel's exact value of a projected
//! coordinate without big-integer arithmetic until the result.
//!
//! The projection of `x` from `q` onto the plane `n . p = o` is
//! `p = q + t (x - q)` with `t = (o - n . q) / (n . (x - q))`. When the
//! normal has a single non-zero component `n_k` and `c = o / n_k` is itself
//! dyadic (a floor, a wall or a ceiling at a dyadic height: most
//! receivers), `n_k` cancels and, for every coordinate `i`,
//!
//! ```text
//! p_i = (q_i (x_k - q_k) + (c - q_k) (x_i - q_i)) / (x_k - q_k).
//! ```
//!
//! Every dyadic value is `m 2^e` with an odd integer `m` (at most 53 bits
//! for a binary64 value). With `E` the least exponent among the five
//! values, each is the integer `m 2^(e - E)` times `2^E`; when those
//! integers have at most 120 bits (for binary64 values: exponents within 67
//! of each other), the differences have at most 121 bits, the two products at most 242 and their sum 243, so the
//! numerator `A` fits in 256 bits (`i128` pairs, [`Wide`]) and the
//! denominator `D = x_k - q_k` in an `i128`, and `p_i = A 2^E / D` exactly.
//! Otherwise (other planes, values that are not dyadic or too long,
//! exponents too far apart) the caller uses its general exact path.

use super::fraction::Fraction;
use num_bigint::{BigInt, BigUint, Sign as BigSign};

/// A binary64 value as `m 2^e` (`m` odd, or zero), `None` if not finite:
/// the crate's one decoding of a binary64 value (`kernel::binary64_parts`).
pub(crate) fn parts(v: f64) -> Option<(i128, i64)> {
    if !v.is_finite() {
        return None;
    }
    if v == 0.0 {
        return Some((0, 0));
    }
    let bits = v.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i64;
    let frac = (bits & ((1u64 << 52) - 1)) as i128;
    let (m, e) = if biased == 0 {
        (frac, -1074)
    } else {
        (frac | (1i128 << 52), biased - 1075)
    };
    let tz = m.trailing_zeros();
    let m = if v < 0.0 { -(m >> tz) } else { m >> tz };
    Some((m, e + tz as i64))
}

/// The number of bits of `|m|`.
fn bits(m: i128) -> u32 {
    128 - m.unsigned_abs().leading_zeros()
}

/// A signed 256-bit integer as sign and magnitude (`hi 2^128 + lo`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Wide {
    negative: bool,
    hi: u128,
    lo: u128,
}

impl Wide {
    /// The exact product of two `i128` values.
    fn product(a: i128, b: i128) -> Wide {
        let (x, y) = (a.unsigned_abs(), b.unsigned_abs());
        let (x1, x0) = (x >> 64, x & u64::MAX as u128);
        let (y1, y0) = (y >> 64, y & u64::MAX as u128);
        let (p00, p01, p10, p11) = (x0 * y0, x0 * y1, x1 * y0, x1 * y1);
        // the middle terms, with their carries, split at 64 bits
        let (mid, carry) = p01.overflowing_add(p10);
        let (lo, c1) = p00.overflowing_add(mid << 64);
        let hi = p11 + (mid >> 64) + ((carry as u128) << 64) + c1 as u128;
        Wide {
            negative: (a < 0) != (b < 0) && (hi != 0 || lo != 0),
            hi,
            lo,
        }
    }

    /// The exact sum, `None` if it needs more than 256 bits.
    fn add(self, o: Wide) -> Option<Wide> {
        if self.negative == o.negative {
            let (lo, c) = self.lo.overflowing_add(o.lo);
            let hi = self.hi.checked_add(o.hi)?.checked_add(c as u128)?;
            return Some(Wide {
                negative: self.negative,
                hi,
                lo,
            });
        }
        // opposite signs: the larger magnitude minus the smaller
        let (big, small) = if (self.hi, self.lo) >= (o.hi, o.lo) {
            (self, o)
        } else {
            (o, self)
        };
        let (lo, borrow) = big.lo.overflowing_sub(small.lo);
        let hi = big.hi - small.hi - borrow as u128;
        Some(Wide {
            negative: big.negative && (hi != 0 || lo != 0),
            hi,
            lo,
        })
    }

    fn to_bigint(self) -> BigInt {
        let mut digits = [0u32; 8];
        for (k, d) in digits.iter_mut().enumerate() {
            let word = if k < 4 { self.lo } else { self.hi };
            *d = (word >> (32 * (k % 4))) as u32;
        }
        let sign = if self.negative {
            BigSign::Minus
        } else {
            BigSign::Plus
        };
        BigInt::from_biguint(sign, BigUint::from_slice(&digits))
    }
}

/// Coordinate `i` of the central projection of `x` from `q` onto the plane
/// `n . p = o`, for inputs `[nx, ny, nz, o, qx, qy, qz, xx, xy, xz]` given
/// as `(m, e)` for `m 2^e` with `m` odd or zero (as [`parts`] and the
/// filtered kernel's dyadic leaves give them), exactly, by the formula of
/// the module documentation; `None` when that formula does not apply (see
/// there) or the ray is parallel to the plane.
pub(crate) fn projected_coordinate(inputs: &[(i128, i64); 10], i: usize) -> Option<Fraction> {
    let n = &inputs[0..3];
    let mut nonzero = (0..3).filter(|&j| n[j].0 != 0);
    let k = nonzero.next()?;
    if nonzero.next().is_some() {
        return None;
    }
    // c = o / n_k, when it is dyadic: n_k's odd part divides o's
    let ((om, oe), (nm, ne)) = (inputs[3], n[k]);
    if bits(om) > 120 || bits(nm) > 120 || om % nm != 0 {
        return None;
    }
    let c = (om / nm, oe.checked_sub(ne)?);
    let (q, x) = (&inputs[4..7], &inputs[7..10]);
    let values = [c, q[i], q[k], x[i], x[k]];
    let lowest = values
        .iter()
        .filter(|(m, _)| *m != 0)
        .map(|&(_, e)| e)
        .min()
        .unwrap_or(0);
    let mut ints = [0i128; 5];
    for (v, &(m, e)) in ints.iter_mut().zip(&values) {
        if m == 0 {
            continue;
        }
        let shift = e.checked_sub(lowest)?;
        if shift + bits(m) as i64 > 120 {
            return None;
        }
        *v = m << shift;
    }
    let [c, qi, qk, xi, xk] = ints;
    let d = xk - qk;
    if d == 0 {
        return None;
    }
    let a = Wide::product(qi, d).add(Wide::product(c - qk, xi - qi))?;
    Some(Fraction::from_parts(a.to_bigint(), lowest, BigInt::from(d)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    /// The projected coordinate by the textbook formula on exact fractions
    /// (`q_i + t (x_i - q_i)`, `t = (o - n . q) / (n . (x - q))`): an
    /// independent construction.
    fn reference(inputs: &[(i128, i64); 10], i: usize) -> Option<Fraction> {
        let f: Vec<Fraction> = inputs
            .iter()
            .map(|&(m, e)| Fraction::from_parts(BigInt::from(m), e, BigInt::from(1)))
            .collect();
        let dot = |a: &[Fraction], b: &[Fraction]| {
            a[0].mul(&b[0]).add(&a[1].mul(&b[1])).add(&a[2].mul(&b[2]))
        };
        let xq: Vec<Fraction> = (0..3).map(|j| f[7 + j].sub(&f[4 + j])).collect();
        let den = dot(&f[0..3], &xq);
        if den.signum().is_eq() {
            return None;
        }
        let t = f[3].sub(&dot(&f[0..3], &f[4..7])).div(&den);
        Some(f[4 + i].add(&t.mul(&xq[i])))
    }

    /// `m 2^e` with `m` made odd.
    fn odd(m: i128, e: i64) -> (i128, i64) {
        if m == 0 {
            return (0, 0);
        }
        let tz = m.trailing_zeros();
        (m >> tz, e + tz as i64)
    }

    /// Products and sums of the 256-bit integers against big integers, at
    /// the limits of `i128` and with every sign.
    #[test]
    fn wide_products_and_sums_are_exact() {
        let mut rng = SplitMix64(0x51de_0001);
        let edge = [
            0i128,
            1,
            -1,
            i128::MAX,
            -i128::MAX,
            1 << 64,
            (1 << 64) - 1,
            -(1 << 100),
        ];
        let mut values: Vec<i128> = edge.to_vec();
        for _ in 0..200 {
            let bits = rng.next_u64() % 127;
            let v = ((rng.next_u64() as i128) << 64 | rng.next_u64() as i128) >> (127 - bits);
            values.push(if rng.next_u64() % 2 == 0 { v } else { -v });
        }
        for (n, &a) in values.iter().enumerate() {
            let b = values[(n * 7 + 3) % values.len()];
            let (c, d) = (
                values[(n * 13 + 5) % values.len()],
                values[(n * 3 + 1) % values.len()],
            );
            let p = Wide::product(a, b);
            assert_eq!(p.to_bigint(), BigInt::from(a) * BigInt::from(b), "{a} {b}");
            let s = p.add(Wide::product(c, d)).expect("two products fit");
            assert_eq!(
                s.to_bigint(),
                BigInt::from(a) * BigInt::from(b) + BigInt::from(c) * BigInt::from(d),
                "{a} {b} {c} {d}"
            );
            // the difference of equal products is a positive zero
            let z = p.add(Wide::product(-a, b)).unwrap();
            assert_eq!((z.negative, z.hi, z.lo), (false, 0, 0));
        }
    }

    /// The fast path equals the reference formula wherever it applies, on
    /// axis-aligned planes at dyadic heights (and at heights that are not:
    /// `o / n_k` not dyadic, where it must decline), with binary64
    /// coordinates of mixed magnitudes and signs, dyadic coordinates of up
    /// to 100 bits, zeros, and exponents both within and beyond its reach;
    /// it declines oblique planes.
    #[test]
    fn fast_projections_equal_the_reference() {
        let mut rng = SplitMix64(0x51de_0002);
        let mut value = |spread: i64| -> (i128, i64) {
            let r = rng.next_u64();
            let e = ((r >> 3) % (2 * spread as u64 + 1)) as i64 - spread;
            let s = if r & 4 == 0 { 1 } else { -1 };
            match r % 9 {
                0 => (0, 0),
                1 => parts((r >> 8) as f64 % 41.0 - 20.0).unwrap(),
                2 => {
                    // a long dyadic value (not binary64)
                    let m = (((r as i128) << 36) | 1) & ((1 << 99) - 1);
                    odd(s * (m | (1 << 98)), e - 98)
                }
                _ => {
                    let m = ((r >> 11) as f64) / (1u64 << 53) as f64 + 0.5;
                    parts(s as f64 * m * f64::powi(2.0, e as i32)).unwrap()
                }
            }
        };
        let (mut fast, mut declined, mut oblique) = (0, 0, 0);
        for round in 0..6000 {
            let spread = [4, 20, 40, 80][round % 4];
            let k = round % 3;
            let mut inputs = [(0i128, 0i64); 10];
            inputs[k] = [(1, 0), (-1, 1), (25, 8), (3, 0), (3, -2)][round % 5];
            let (hm, he) = value(spread);
            inputs[3] = if round % 7 == 0 {
                value(spread)
            } else {
                odd(hm * inputs[k].0, he + inputs[k].1)
            };
            for v in &mut inputs[4..10] {
                *v = value(spread);
            }
            if round % 11 == 0 {
                inputs[(k + 1) % 3] = (1, -1); // an oblique plane
            }
            for i in 0..3 {
                match (projected_coordinate(&inputs, i), reference(&inputs, i)) {
                    (Some(a), Some(b)) => {
                        assert_eq!(
                            a.to_rational(),
                            b.to_rational(),
                            "{inputs:?} coordinate {i}"
                        );
                        fast += 1;
                    }
                    (Some(a), None) => panic!("{inputs:?} {i}: {a:?} on a parallel ray"),
                    (None, _) => {
                        if inputs[..3].iter().filter(|v| v.0 != 0).count() > 1 {
                            oblique += 1;
                        } else {
                            declined += 1;
                        }
                    }
                }
            }
        }
        assert!(
            fast > 4000 && declined > 500 && oblique > 100,
            "{fast} {declined} {oblique}"
        );
    }
}
