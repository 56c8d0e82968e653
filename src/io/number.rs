//! Exact numbers read from JSON.
//!
//! Every coordinate of a scene is an exact rational number. It can be written
//! either as a JSON number, whose meaning is the IEEE-754 binary64 value
//! nearest to its decimal text (the usual meaning of a JSON number), or as a
//! JSON string holding an exact rational: an integer (`"-3"`), a decimal
//! (`"0.1"`, `"-2.5e-3"`, `"1E5"`) or a fraction (`"1/3"`, `"-7/22"`). The
//! string form is exact: `"0.1"` is exactly one tenth.
//!
//! The module also converts rationals back to binary64 values (exactly or
//! correctly rounded) and to an exact textual form.

use num_bigint::{BigInt, BigUint, Sign};
use num_integer::Integer;
use num_traits::{One, Zero};

/// An exact rational number, always kept in lowest terms with a positive
/// denominator.
pub type Rational = num_rational::BigRational;

/// Largest allowed binary logarithm of the magnitude of a nonzero coordinate;
/// see [`check_range`].
pub const MAX_LOG2: i64 = 512;

/// Longest exact-number string accepted by [`parse_exact_str`] in a scene,
/// in bytes. Scenes are the input of every computation, so their numbers
/// bound its work; a shadow document read back for judging has a limit of
/// its own, derived from the exact answer ([`parse_exact_str_within`]).
pub const MAX_STR_LEN: usize = 1000;

/// Largest allowed magnitude of the decimal exponent written in an
/// exact-number string (the `2000` in `"1e2000"`).
pub const MAX_DECIMAL_EXPONENT: u64 = 2000;

/// Number of characters of offending text quoted in error messages.
const QUOTE_LEN: usize = 40;

/// Why a number could not be read or is not acceptable.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum NumberError {
    /// The exact-number string is longer than the limit ([`MAX_STR_LEN`]
    /// bytes in a scene).
    #[error("number string \"{text}\" is {len} bytes long; at most {limit} bytes are allowed")]
    TooLong {
        /// The beginning of the offending text.
        text: String,
        /// Its length in bytes.
        len: usize,
        /// The limit in bytes.
        limit: usize,
    },
    /// The exact-number string is empty.
    #[error("empty number string; expected an integer, a decimal or a fraction p/q")]
    Empty,
    /// The text is not an integer, a decimal or a fraction.
    #[error(
        "invalid number \"{text}\"; expected an integer (\"-3\"), a decimal (\"0.1\", \"-2.5e-3\") \
         or a fraction (\"1/3\", \"-7/22\")"
    )]
    InvalidSyntax {
        /// The (possibly truncated) offending text.
        text: String,
    },
    /// A fraction has denominator zero.
    #[error("invalid fraction \"{text}\": the denominator is zero")]
    ZeroDenominator {
        /// The (possibly truncated) offending text.
        text: String,
    },
    /// The decimal exponent is larger in magnitude than
    /// [`MAX_DECIMAL_EXPONENT`].
    #[error("the decimal exponent of \"{text}\" is too large; its magnitude must be at most 2000")]
    ExponentTooLarge {
        /// The (possibly truncated) offending text.
        text: String,
    },
    /// A JSON number lies outside the range of binary64 values.
    #[error(
        "JSON number {text} is out of the binary64 range; write it as an exact string \
         such as \"1e400\" if it is meant exactly"
    )]
    JsonNumberOutOfRange {
        /// The (possibly truncated) offending text.
        text: String,
    },
    /// A JSON number's text could not be read as a binary64 value.
    #[error("invalid JSON number {text}")]
    InvalidJsonNumber {
        /// The (possibly truncated) offending text.
        text: String,
    },
    /// A nonzero value has magnitude larger than `2^512`.
    #[error("value {value} is too large: nonzero magnitudes must lie between 2^-512 and 2^512")]
    TooLarge {
        /// The (possibly truncated) exact value.
        value: String,
    },
    /// A nonzero value has magnitude smaller than `2^-512`.
    #[error("value {value} is too small: nonzero magnitudes must lie between 2^-512 and 2^512")]
    TooSmall {
        /// The (possibly truncated) exact value.
        value: String,
    },
}

/// Quotes at most [`QUOTE_LEN`] characters of `s`, marking a cut with `...`
/// (the offending text in the error messages of numbers and scenes).
pub(crate) fn quote(s: &str) -> String {
    let mut chars = s.chars();
    let head: String = chars.by_ref().take(QUOTE_LEN).collect();
    if chars.next().is_some() {
        format!("{head}...")
    } else {
        head
    }
}

/// Splits off the longest prefix of ASCII digits.
fn split_digits(s: &str) -> (&str, &str) {
    let end = s
        .bytes()
        .position(|b| !b.is_ascii_digit())
        .unwrap_or(s.len());
    s.split_at(end)
}

/// Reads a non-empty string of ASCII digits.
fn digits_to_biguint(digits: &str) -> Option<BigUint> {
    if digits.is_empty() {
        return None;
    }
    // up to 38 digits fit a u128 (the usual binary64 and dyadic numerators)
    if digits.len() <= 38 {
        return digits.parse::<u128>().ok().map(BigUint::from);
    }
    BigUint::parse_bytes(digits.as_bytes(), 10)
}

/// `num / den` in lowest terms (`den` > 0). A power-of-two denominator (the
/// "p/2^k" strings of binary64 and dyadic inputs) is reduced by shifting out
/// the common factors of two, without a gcd.
fn ratio(num: BigInt, den: BigUint) -> Rational {
    if num.is_zero() {
        return Rational::zero();
    }
    if let Some(dz) = den.trailing_zeros() {
        if den.bits() == dz + 1 {
            let shift = num.trailing_zeros().unwrap_or(0).min(dz);
            return Rational::new_raw(num >> shift, BigInt::from(den >> shift));
        }
    }
    let g = crate::kernel::gcd(num.magnitude(), &den);
    if g.is_one() {
        Rational::new_raw(num, BigInt::from(den))
    } else {
        Rational::new_raw(num / BigInt::from(g.clone()), BigInt::from(den / g))
    }
}

/// Parses an exact rational written as an integer, a decimal or a fraction.
///
/// Accepted forms (no spaces, no leading `+`):
/// - integer: an optional `-` and digits, e.g. `"-3"`;
/// - decimal: an optional `-`, digits, optionally `.` followed by digits,
///   optionally `e` or `E` with an optional sign and digits, e.g. `"0.1"`,
///   `"-2.5e-3"`, `"1E5"` (`".5"` and `"5."` are rejected);
/// - fraction: `p/q` where `p` is an optional `-` and digits and `q` is
///   digits and not zero, e.g. `"1/3"`, `"-7/22"`.
///
/// The result is exact and in lowest terms: `"0.1"` is exactly `1/10`.
/// To bound the work, the string may be at most [`MAX_STR_LEN`] bytes long
/// and the decimal exponent at most [`MAX_DECIMAL_EXPONENT`] in magnitude.
pub fn parse_exact_str(s: &str) -> Result<Rational, NumberError> {
    parse_exact_str_within(s, MAX_STR_LEN)
}

/// [`parse_exact_str`] with a length limit of `max_len` bytes instead of
/// [`MAX_STR_LEN`]. The length is checked before any digit is read, so a
/// refused string costs nothing; the exponent limit is the same. The work of
/// reading an accepted string is quadratic in its length at worst.
pub fn parse_exact_str_within(s: &str, max_len: usize) -> Result<Rational, NumberError> {
    if s.len() > max_len {
        return Err(NumberError::TooLong {
            text: quote(s),
            len: s.len(),
            limit: max_len,
        });
    }
    if s.is_empty() {
        return Err(NumberError::Empty);
    }
    let invalid = || NumberError::InvalidSyntax { text: quote(s) };
    let (negative, body) = match s.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, s),
    };
    let sign = if negative { Sign::Minus } else { Sign::Plus };

    if let Some((p, q)) = body.split_once('/') {
        if !p.bytes().all(|b| b.is_ascii_digit()) || !q.bytes().all(|b| b.is_ascii_digit()) {
            return Err(invalid());
        }
        let p = digits_to_biguint(p).ok_or_else(invalid)?;
        let q = digits_to_biguint(q).ok_or_else(invalid)?;
        if q.is_zero() {
            return Err(NumberError::ZeroDenominator { text: quote(s) });
        }
        return Ok(ratio(BigInt::from_biguint(sign, p), q));
    }

    // Decimal: digits [ '.' digits ] [ ('e' | 'E') [sign] digits ].
    let (int_digits, rest) = split_digits(body);
    if int_digits.is_empty() {
        return Err(invalid());
    }
    let (frac_digits, rest) = match rest.strip_prefix('.') {
        Some(after_dot) => {
            let (frac, rest) = split_digits(after_dot);
            if frac.is_empty() {
                return Err(invalid());
            }
            (frac, rest)
        }
        None => ("", rest),
    };
    let exponent: i64 = if rest.is_empty() {
        0
    } else {
        let after_e = rest
            .strip_prefix('e')
            .or_else(|| rest.strip_prefix('E'))
            .ok_or_else(invalid)?;
        let (exp_negative, exp_digits) = if let Some(d) = after_e.strip_prefix('-') {
            (true, d)
        } else if let Some(d) = after_e.strip_prefix('+') {
            (false, d)
        } else {
            (false, after_e)
        };
        if exp_digits.is_empty() || !exp_digits.bytes().all(|b| b.is_ascii_digit()) {
            return Err(invalid());
        }
        let significant = exp_digits.trim_start_matches('0');
        let too_large = || NumberError::ExponentTooLarge { text: quote(s) };
        // More than 4 significant digits means at least 10000 > 2000.
        if significant.len() > 4 {
            return Err(too_large());
        }
        let magnitude: u64 = if significant.is_empty() {
            0
        } else {
            significant.parse().map_err(|_| invalid())?
        };
        if magnitude > MAX_DECIMAL_EXPONENT {
            return Err(too_large());
        }
        let magnitude = magnitude as i64; // at most 2000, lossless
        if exp_negative {
            -magnitude
        } else {
            magnitude
        }
    };

    let mut all_digits = String::with_capacity(int_digits.len() + frac_digits.len());
    all_digits.push_str(int_digits);
    all_digits.push_str(frac_digits);
    let mantissa = digits_to_biguint(&all_digits).ok_or_else(invalid)?;
    // frac_digits.len() <= s.len() < 2^63, so this cannot overflow.
    let scale = exponent - frac_digits.len() as i64;
    let ten = BigUint::from(10u32);
    let magnitude_scale = u32::try_from(scale.unsigned_abs()).map_err(|_| invalid())?;
    let power = num_traits::pow::pow(ten, magnitude_scale as usize);
    let numer = BigInt::from_biguint(sign, mantissa);
    Ok(if scale >= 0 {
        Rational::from_integer(numer * BigInt::from(power))
    } else {
        Rational::new(numer, BigInt::from(power))
    })
}

/// Converts a JSON number to the exact rational it denotes.
///
/// The meaning of a JSON number is the IEEE-754 binary64 value nearest to its
/// decimal text, so `0.1` denotes exactly `3602879701896397/36028797018963968`.
/// A number outside the binary64 range (such as `1e400`) is rejected; `-0`
/// becomes `0`. `text` is the number's literal JSON text, as the readers'
/// JSON tree keeps it.
pub fn from_json_number(text: &str) -> Result<Rational, NumberError> {
    let value: f64 = text
        .parse()
        .map_err(|_| NumberError::InvalidJsonNumber { text: quote(text) })?;
    if !value.is_finite() {
        return Err(NumberError::JsonNumberOutOfRange { text: quote(text) });
    }
    Ok(f64_to_rational(value))
}

/// Converts a finite binary64 value to the exact rational it is.
///
/// Infinities and NaN give zero; callers pass finite values only.
fn f64_to_rational(x: f64) -> Rational {
    // x = m 2^e with m odd, so m / 2^-e is in lowest terms
    match crate::kernel::binary64_parts(x) {
        Some((m, e)) if m != 0 && e >= 0 => Rational::from_integer(BigInt::from(m) << e as usize),
        Some((m, e)) if m != 0 => {
            Rational::new_raw(BigInt::from(m), BigInt::one() << e.unsigned_abs() as usize)
        }
        _ => Rational::zero(),
    }
}

/// Absolute values of numerator and denominator of `q`, and whether `q` is
/// negative. Works for unnormalized values too.
fn abs_parts(q: &Rational) -> (BigUint, BigUint, bool) {
    let n = q.numer();
    let d = q.denom();
    let negative = (n.sign() == Sign::Minus) != (d.sign() == Sign::Minus) && !n.is_zero();
    (n.magnitude().clone(), d.magnitude().clone(), negative)
}

/// `floor(log2(n / d))` for positive `n` and `d`.
fn floor_log2_ratio(n: &BigUint, d: &BigUint) -> i64 {
    // Bit lengths of values built from at most a few thousand digits fit i64.
    let k = n.bits() as i64 - d.bits() as i64;
    // n/d lies in (2^(k-1), 2^(k+1)); decide which side of 2^k it is on.
    let at_least = if k >= 0 {
        *n >= d << k as usize
    } else {
        (n << k.unsigned_abs() as usize) >= *d
    };
    if at_least {
        k
    } else {
        k - 1
    }
}

/// Checks that a coordinate lies in the supported range: `q == 0` or
/// `2^-512 <= |q| <= 2^512` (see [`MAX_LOG2`]).
///
/// The scene geometry is computed with exact rational arithmetic, whose cost
/// grows with the size of the numbers. Bounding the magnitude of every
/// nonzero input coordinate keeps the bit lengths of intermediate results
/// bounded by a fixed multiple of the inputs' sizes, while still covering any
/// realistic model, including binary64 values with magnitudes near `2^±400`.
/// The comparison is exact.
pub fn check_range(q: &Rational) -> Result<(), NumberError> {
    if q.is_zero() {
        return Ok(());
    }
    let (n, d, _) = abs_parts(q);
    if d.is_zero() {
        return Err(NumberError::TooLarge {
            value: quote(&to_exact_string(q)),
        });
    }
    let e = floor_log2_ratio(&n, &d);
    // |q| in [2^e, 2^(e+1)).
    let too_large = e > MAX_LOG2 || (e == MAX_LOG2 && n != (d << MAX_LOG2 as usize));
    if too_large {
        return Err(NumberError::TooLarge {
            value: quote(&to_exact_string(q)),
        });
    }
    if e < -MAX_LOG2 {
        return Err(NumberError::TooSmall {
            value: quote(&to_exact_string(q)),
        });
    }
    Ok(())
}

/// `2^e` as a binary64 value, for `-1074 <= e <= 1023`.
fn pow2(e: i64) -> f64 {
    if e >= -1022 {
        f64::from_bits(((e + 1023) as u64) << 52)
    } else {
        f64::from_bits(1u64 << (e + 1074))
    }
}

/// Returns `Some(v)` if `q` is exactly the binary64 value `v` (normal or
/// subnormal), and `None` otherwise. Zero gives `Some(0.0)`.
pub fn exactly_f64(q: &Rational) -> Option<f64> {
    if q.is_zero() {
        return Some(0.0);
    }
    let (n, d, negative) = abs_parts(q);
    if d.is_zero() {
        return None;
    }
    // The denominator must be a power of two (after reduction; a power of
    // two needs none here, the shifts below take any common factor out).
    // (the odd part of the denominator must divide the numerator: one
    // division instead of a gcd, and none for a power of two)
    let dz0 = d.trailing_zeros().unwrap_or(0);
    let odd = &d >> dz0 as usize;
    let (n, d) = if odd.is_one() {
        (n, d)
    } else {
        let (quotient, remainder) = n.div_rem(&odd);
        if !remainder.is_zero() {
            return None;
        }
        (quotient, BigUint::one() << dz0 as usize)
    };
    let dz = d.trailing_zeros()?;
    if d.bits() != dz + 1 {
        return None;
    }
    let nz = n.trailing_zeros()?;
    let m = &n >> nz as usize;
    if m.bits() > 53 {
        return None;
    }
    // |q| = m * 2^e with m odd.
    let e = nz as i64 - dz as i64;
    let top = e + m.bits() as i64 - 1;
    if e < -1074 || top > 1023 {
        return None;
    }
    let m = m.iter_u64_digits().next().unwrap_or(0);
    // m has at most 53 bits, so the conversion and the product are exact.
    let v = m as f64 * pow2(e);
    Some(if negative { -v } else { v })
}

/// Returns the binary64 value nearest to `q`, rounding ties to even.
///
/// Values too large in magnitude give an infinity; values too small give a
/// (signed) zero, exactly as IEEE-754 rounding of the exact value would.
/// The computation is exact: the quotient is formed with integer division at
/// the precision of the result, and rounded using the remainder.
pub fn nearest_f64(q: &Rational) -> f64 {
    let (n, d, negative) = abs_parts(q);
    let signed = |v: f64| if negative { -v } else { v };
    if d.is_zero() {
        return if n.is_zero() {
            f64::NAN
        } else {
            signed(f64::INFINITY)
        };
    }
    if n.is_zero() {
        return 0.0;
    }
    let e = floor_log2_ratio(&n, &d);
    // |q| in [2^e, 2^(e+1)).
    if e > 1023 {
        return signed(f64::INFINITY);
    }
    if e < -1076 {
        // Below half of the smallest subnormal: rounds to zero.
        return signed(0.0);
    }
    // Unit in the last place of the result.
    let u = (e - 52).max(-1074);
    let (num, den) = if u >= 0 {
        (n, d << u as usize)
    } else {
        (n << u.unsigned_abs() as usize, d)
    };
    let (mut quotient, remainder) = num.div_rem(&den);
    let twice = remainder << 1u32;
    if twice > den || (twice == den && quotient.bit(0)) {
        quotient += 1u32;
    }
    // quotient <= 2^53 here.
    let qv = quotient.iter_u64_digits().next().unwrap_or(0);
    // Exact, or overflows to infinity when the rounded value is 2^1024.
    signed(qv as f64 * pow2(u))
}

/// [`to_exact_string`] of a rational known to be in lowest terms (every
/// `Rational` but those built by `new_raw`): no gcd.
pub(crate) fn reduced_string(q: &Rational) -> String {
    // (a b-bit integer has at most 1 + b log10(2) digits: 0.302 > log10(2))
    let digits = |n: &BigInt| 1 + n.bits() as usize * 302 / 1000;
    let mut out = String::with_capacity(3 + digits(q.numer()) + digits(q.denom()));
    push_decimal(q.numer(), &mut out);
    if !q.denom().is_one() {
        out.push('/');
        push_decimal(q.denom(), &mut out);
    }
    out
}

/// Appends the decimal digits of `n`, as its `Display` writes them; an
/// integer of at most 127 bits goes through `i128`, without the big
/// integer's radix conversion (most coordinates of an output are such).
fn push_decimal(n: &BigInt, out: &mut String) {
    use num_traits::ToPrimitive;
    use std::fmt::Write;
    let _ = match n.to_i128() {
        Some(v) => write!(out, "{v}"),
        None => write!(out, "{n}"),
    };
}

/// Writes `q` exactly: `"p/q"` in lowest terms, or `"p"` when the denominator
/// is 1 (`"0"` for zero, `"-1/3"` for negative values).
pub fn to_exact_string(q: &Rational) -> String {
    let (n, d, negative) = abs_parts(q);
    if d.is_zero() {
        // Not a valid rational; written as a (non-parsable) fraction.
        return format!("{}{}/0", if negative { "-" } else { "" }, n);
    }
    // (a Rational is in lowest terms unless built by `new_raw`: then the
    // gcd is 1, found fast on machine words for the usual sizes)
    let g = crate::kernel::gcd(&n, &d);
    let (n, d) = if g.is_one() { (n, d) } else { (n / &g, d / &g) };
    let sign = if negative { "-" } else { "" };
    if d.is_one() {
        format!("{sign}{n}")
    } else {
        format!("{sign}{n}/{d}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(n: i64, d: i64) -> Rational {
        Rational::new(BigInt::from(n), BigInt::from(d))
    }

    fn pow2_rational(e: i64) -> Rational {
        if e >= 0 {
            Rational::from_integer(BigInt::one() << e as usize)
        } else {
            Rational::new(BigInt::one(), BigInt::one() << e.unsigned_abs() as usize)
        }
    }

    /// The literal text serde_json keeps of a JSON number (what the readers
    /// pass on), checked to be one.
    fn json_number(text: &str) -> String {
        match serde_json::from_str::<serde_json::Value>(text) {
            Ok(serde_json::Value::Number(n)) => n.as_str().to_owned(),
            other => panic!("not a number: {other:?}"),
        }
    }

    #[test]
    fn parses_decimals_integers_and_fractions() {
        assert_eq!(parse_exact_str("0.1"), Ok(r(1, 10)));
        assert_eq!(parse_exact_str("-2.5e-3"), Ok(r(-1, 400)));
        assert_eq!(parse_exact_str("1/3"), Ok(r(1, 3)));
        assert_eq!(parse_exact_str("-7/22"), Ok(r(-7, 22)));
        assert_eq!(parse_exact_str("-3"), Ok(r(-3, 1)));
        assert_eq!(parse_exact_str("1E5"), Ok(r(100_000, 1)));
        assert_eq!(parse_exact_str("1e+2"), Ok(r(100, 1)));
        assert_eq!(parse_exact_str("12.50"), Ok(r(25, 2)));
        assert_eq!(parse_exact_str("6/4"), Ok(r(3, 2)));
        assert_eq!(parse_exact_str("-0"), Ok(r(0, 1)));
        assert_eq!(parse_exact_str("0/5"), Ok(r(0, 1)));
        assert_eq!(parse_exact_str("1e-2000"), Ok(pow_ten(-2000)));
        assert_eq!(parse_exact_str("1e2000"), Ok(pow_ten(2000)));
        assert_eq!(parse_exact_str("1e-0002"), Ok(r(1, 100)));
    }

    /// Fractions over powers of two (reduced by shifts, not a gcd) come out
    /// in lowest terms: numerator and denominator compared, not only values.
    #[test]
    fn dyadic_fractions_are_in_lowest_terms() {
        let parts = |s: &str| {
            let q = parse_exact_str(s).unwrap();
            (q.numer().to_string(), q.denom().to_string())
        };
        let want = |n: &str, d: &str| (n.to_string(), d.to_string());
        assert_eq!(parts("6/4"), want("3", "2"));
        assert_eq!(parts("-12/8"), want("-3", "2"));
        assert_eq!(parts("0/8"), want("0", "1"));
        assert_eq!(parts("-0/8"), want("0", "1"));
        assert_eq!(parts("8/8"), want("1", "1"));
        assert_eq!(parts("-1024/256"), want("-4", "1"));
        assert_eq!(parts("3/16"), want("3", "16"));
        assert_eq!(parts("5/1"), want("5", "1"));
        assert_eq!(
            parts("96/2305843009213693952"),
            want("3", "72057594037927936")
        );
        // and a denominator that is not a power of two still gets its gcd
        assert_eq!(parts("-18/12"), want("-3", "2"));
        assert_eq!(parts("7/14"), want("1", "2"));
    }

    fn pow_ten(e: i64) -> Rational {
        let p = num_traits::pow::pow(BigInt::from(10), e.unsigned_abs() as usize);
        if e >= 0 {
            Rational::from_integer(p)
        } else {
            Rational::new(BigInt::one(), p)
        }
    }

    #[test]
    fn rejects_malformed_strings() {
        for bad in [
            "abc", "--1", "1.", ".5", "+4", "1/-3", " 1/3", "1/3 ", "1 /3", "1/", "/3", "1/2/3",
            "1.5/2", "1e", "1e+", "e5", "-", "1.2.3", "0x10", "1_000", "1e5.0", "٣",
        ] {
            assert!(
                matches!(parse_exact_str(bad), Err(NumberError::InvalidSyntax { .. })),
                "{bad:?} -> {:?}",
                parse_exact_str(bad)
            );
        }
        assert_eq!(parse_exact_str(""), Err(NumberError::Empty));
        assert!(matches!(
            parse_exact_str("1/0"),
            Err(NumberError::ZeroDenominator { .. })
        ));
        assert!(matches!(
            parse_exact_str("-5/000"),
            Err(NumberError::ZeroDenominator { .. })
        ));
        for big in ["1e99999", "1e2001", "1e-2001", "1e999999999999999999999999"] {
            assert!(
                matches!(
                    parse_exact_str(big),
                    Err(NumberError::ExponentTooLarge { .. })
                ),
                "{big}"
            );
        }
    }

    #[test]
    fn rejects_long_strings_and_quotes_text() {
        let long = "1".repeat(1001);
        let err = parse_exact_str(&long).unwrap_err();
        assert!(matches!(
            err,
            NumberError::TooLong {
                len: 1001,
                limit: 1000,
                ..
            }
        ));
        let msg = err.to_string();
        assert!(msg.contains("1001 bytes"), "{msg}");
        assert!(msg.len() < 200, "{msg}");
        assert!(parse_exact_str(&"1".repeat(1000)).is_ok());
        // A larger limit reads a longer string exactly.
        let third = format!("{}/3", "1".repeat(3000));
        let q = parse_exact_str_within(&third, 4000).unwrap();
        assert_eq!(
            q * r(3, 1),
            parse_exact_str_within(&"1".repeat(3000), 4000).unwrap()
        );
        let err = parse_exact_str_within(&third, 3000).unwrap_err();
        assert!(err.to_string().contains("at most 3000 bytes"), "{err}");

        let msg = parse_exact_str("abc").unwrap_err().to_string();
        assert!(msg.contains("\"abc\""), "{msg}");
        let bad = format!("x{}", "2".repeat(100));
        let msg = parse_exact_str(&bad).unwrap_err().to_string();
        assert!(msg.contains("..."), "{msg}");
        assert!(!msg.contains(&bad), "{msg}");
        let msg = parse_exact_str("1e99999").unwrap_err().to_string();
        assert!(msg.contains("1e99999") && msg.contains("exponent"), "{msg}");
    }

    #[test]
    fn json_numbers_are_binary64_values() {
        let v = from_json_number(&json_number("0.1")).unwrap();
        let expected = Rational::new(
            BigInt::from(3_602_879_701_896_397_i64),
            BigInt::from(36_028_797_018_963_968_i64),
        );
        assert_eq!(v, expected);
        assert_eq!(from_json_number(&json_number("-0")), Ok(r(0, 1)));
        assert_eq!(from_json_number(&json_number("-0.0")), Ok(r(0, 1)));
        assert_eq!(from_json_number(&json_number("10")), Ok(r(10, 1)));
        assert_eq!(from_json_number(&json_number("-2.5e-3")).ok(), {
            let x: f64 = -2.5e-3;
            Some(f64_to_rational(x))
        });
        // 2^53 + 1 is not a binary64 value: it rounds to 2^53 (tie to even).
        assert_eq!(
            from_json_number(&json_number("9007199254740993")),
            Ok(r(9_007_199_254_740_992, 1))
        );
        assert_eq!(
            from_json_number(&json_number("5e-324")),
            Ok(pow2_rational(-1074))
        );
        let err = from_json_number(&json_number("1e400")).unwrap_err();
        assert!(matches!(err, NumberError::JsonNumberOutOfRange { .. }));
        assert!(err.to_string().contains("1e400"));
        assert!(from_json_number(&json_number("-1e400")).is_err());
        // Underflow is not an error: it is the nearest binary64 value, zero.
        assert_eq!(from_json_number(&json_number("1e-400")), Ok(r(0, 1)));
    }

    #[test]
    fn f64_to_rational_matches_from_float() {
        for x in [
            1.0,
            -1.5,
            0.1,
            1e300,
            -1e-300,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
        ] {
            assert_eq!(Some(f64_to_rational(x)), Rational::from_float(x), "{x}");
        }
    }

    #[test]
    fn range_check_is_exact() {
        assert!(check_range(&r(0, 1)).is_ok());
        assert!(check_range(&r(-5, 7)).is_ok());
        let top = pow2_rational(512);
        assert!(check_range(&top).is_ok());
        assert!(check_range(&-top.clone()).is_ok());
        let above = &top + r(1, 1);
        assert!(matches!(
            check_range(&above),
            Err(NumberError::TooLarge { .. })
        ));
        let just_above = &top + pow2_rational(-600);
        assert!(check_range(&just_above).is_err());
        assert!(check_range(&(&top - r(1, 1))).is_ok());
        assert!(check_range(&pow2_rational(513)).is_err());
        let bottom = pow2_rational(-512);
        assert!(check_range(&bottom).is_ok());
        assert!(check_range(&-bottom.clone()).is_ok());
        assert!(check_range(&(&bottom + pow2_rational(-600))).is_ok());
        assert!(check_range(&(&bottom - pow2_rational(-600))).is_err());
        let err = check_range(&pow2_rational(-513)).unwrap_err();
        assert!(matches!(err, NumberError::TooSmall { .. }));
        assert!(err.to_string().contains("too small"));
        let err = check_range(&parse_exact_str("1e2000").unwrap()).unwrap_err();
        assert!(err.to_string().contains("too large"), "{err}");
        assert!(check_range(&parse_exact_str("1e154").unwrap()).is_ok());
        assert!(check_range(&parse_exact_str("1e-154").unwrap()).is_ok());
    }

    #[test]
    fn exactly_f64_detects_binary64_values() {
        assert_eq!(exactly_f64(&r(1, 10)), None);
        assert_eq!(exactly_f64(&r(3, 8)), Some(0.375));
        // unreduced inputs (`new_raw`) are judged by their values
        let raw = |n: i64, d: i64| Rational::new_raw(n.into(), d.into());
        assert_eq!(exactly_f64(&raw(6, 3)), Some(2.0));
        assert_eq!(exactly_f64(&raw(-9, 24)), Some(-0.375));
        assert_eq!(exactly_f64(&raw(12, 32)), Some(0.375));
        assert_eq!(exactly_f64(&raw(10, 15)), None);
        assert_eq!(exactly_f64(&raw(0, 7)), Some(0.0));
        assert_eq!(exactly_f64(&r(-3, 8)), Some(-0.375));
        assert_eq!(exactly_f64(&r(0, 1)), Some(0.0));
        assert_eq!(exactly_f64(&r(1, 3)), None);
        assert_eq!(exactly_f64(&pow2_rational(-1074)), Some(5e-324));
        assert_eq!(exactly_f64(&pow2_rational(-1075)), None);
        assert_eq!(exactly_f64(&pow2_rational(1023)), Some(2f64.powi(1023)));
        assert_eq!(exactly_f64(&pow2_rational(1024)), None);
        assert_eq!(
            exactly_f64(&r(9_007_199_254_740_992, 1)),
            Some(9_007_199_254_740_992.0)
        );
        assert_eq!(exactly_f64(&r(9_007_199_254_740_993, 1)), None);
        assert_eq!(
            exactly_f64(&Rational::from_float(f64::MAX).unwrap()),
            Some(f64::MAX)
        );
        // 3 * 2^-1075 needs a bit below the smallest subnormal.
        assert_eq!(exactly_f64(&(r(3, 1) * pow2_rational(-1075))), None);
        assert_eq!(
            exactly_f64(&(r(3, 1) * pow2_rational(-1074))),
            Some(1.5e-323)
        );
    }

    /// Decimal expansion of `n/d` with `digits` significant digits after
    /// the first, truncated, followed by extra digits so that `str::parse`
    /// sees the exact value closely enough; computed independently of
    /// `nearest_f64`.
    fn decimal_string(n: &BigInt, d: &BigInt, digits: usize) -> String {
        let negative = n.sign() == Sign::Minus;
        let n = n.magnitude().clone();
        let d = d.magnitude().clone();
        // Find k with 10^k <= n/d < 10^(k+1), then long division.
        let ten = BigUint::from(10u32);
        let mut k: i64 = 0;
        let mut num = n.clone();
        let mut den = d.clone();
        while num >= &den * &ten {
            den *= &ten;
            k += 1;
        }
        while num < den {
            num *= &ten;
            k -= 1;
        }
        let mut out = String::new();
        if negative {
            out.push('-');
        }
        for i in 0..digits {
            let (q, rem) = num.div_rem(&den);
            out.push_str(&q.to_string());
            if i == 0 {
                out.push('.');
            }
            num = rem * &ten;
        }
        // Sticky digit: any nonzero remainder makes the value strictly larger.
        if !num.is_zero() {
            out.push('1');
        }
        out.push_str(&format!("e{k}"));
        out
    }

    fn check_nearest(q: &Rational) {
        let s = decimal_string(q.numer(), q.denom(), 800);
        let expected: f64 = s.parse().unwrap();
        let got = nearest_f64(q);
        assert_eq!(
            got.to_bits(),
            expected.to_bits(),
            "{} -> {got:e}, expected {expected:e}",
            to_exact_string(q)
        );
    }

    #[test]
    fn nearest_f64_rounds_correctly() {
        assert_eq!(nearest_f64(&r(1, 3)), 1.0 / 3.0);
        assert_eq!(nearest_f64(&r(2, 3)), 2.0 / 3.0);
        assert_eq!(nearest_f64(&r(1, 10)), 0.1);
        assert_eq!(nearest_f64(&r(0, 1)), 0.0);
        assert_eq!(nearest_f64(&r(-1, 10)), -0.1);
        for q in [
            r(1, 3),
            r(2, 3),
            r(1, 10),
            r(-7, 22),
            r(355, 113),
            r(1, 7),
            r(123_456_789, 1000),
        ] {
            check_nearest(&q);
        }
        // Ties: 2^53 + 1 lies halfway between 2^53 and 2^53 + 2 -> even 2^53;
        // 2^53 + 3 lies halfway between 2^53 + 2 and 2^53 + 4 -> 2^53 + 4.
        let two53 = Rational::from_integer(BigInt::one() << 53usize);
        assert_eq!(nearest_f64(&(&two53 + r(1, 1))), 9_007_199_254_740_992.0);
        assert_eq!(nearest_f64(&(&two53 + r(3, 1))), 9_007_199_254_740_996.0);
        // Just above a tie rounds up.
        assert_eq!(
            nearest_f64(&(&two53 + r(1, 1) + pow2_rational(-200))),
            9_007_199_254_740_994.0
        );
        // 1 + 2^-53 is a tie -> 1; 1 + 3 * 2^-53 -> 1 + 2^-51.
        assert_eq!(nearest_f64(&(r(1, 1) + pow2_rational(-53))), 1.0);
        assert_eq!(
            nearest_f64(&(r(1, 1) + r(3, 1) * pow2_rational(-53))),
            1.0 + 2f64.powi(-51)
        );
        // Huge values and overflow.
        let huge = parse_exact_str("1e308").unwrap();
        assert_eq!(nearest_f64(&huge), 1e308);
        check_nearest(&parse_exact_str("17976931348623157e292").unwrap());
        assert_eq!(
            nearest_f64(&parse_exact_str("1e309").unwrap()),
            f64::INFINITY
        );
        assert_eq!(
            nearest_f64(&parse_exact_str("-1e309").unwrap()),
            f64::NEG_INFINITY
        );
        // Between f64::MAX and 2^1024: below the midpoint rounds to MAX, at
        // the midpoint (tie, MAX is odd) rounds to infinity.
        let max = Rational::from_float(f64::MAX).unwrap();
        let half_ulp = pow2_rational(970);
        assert_eq!(nearest_f64(&(&max + &half_ulp - r(1, 1))), f64::MAX);
        assert_eq!(nearest_f64(&(&max + &half_ulp)), f64::INFINITY);
        // Huge numerators and denominators.
        let big_n = parse_exact_str("123456789012345678901234567890123456789e100").unwrap();
        let big_d = parse_exact_str("987654321098765432109876543210987654321e90").unwrap();
        check_nearest(&(&big_n / &big_d));
        check_nearest(&(&big_d / &big_n));
        check_nearest(&parse_exact_str("1/98765432109876543210987654321").unwrap());
        // Tiny values and subnormals.
        check_nearest(&parse_exact_str("1e-310").unwrap());
        check_nearest(&parse_exact_str("-2.2250738585072011e-308").unwrap());
        check_nearest(&parse_exact_str("4.9406564584124654e-324").unwrap());
        check_nearest(&(r(1, 3) * pow2_rational(-1060)));
        check_nearest(&(r(2, 3) * pow2_rational(-1074)));
        // Exactly half the smallest subnormal: tie to even -> 0.
        assert_eq!(nearest_f64(&pow2_rational(-1075)), 0.0);
        assert_eq!(nearest_f64(&(pow2_rational(-1075) * r(3, 2))), 5e-324);
        assert_eq!(nearest_f64(&(pow2_rational(-1075) * r(3, 1))), 1e-323);
        assert_eq!(
            nearest_f64(&(pow2_rational(-1075) + pow2_rational(-1200))),
            5e-324
        );
        assert_eq!(nearest_f64(&pow2_rational(-5000)), 0.0);
        assert!(nearest_f64(&-pow2_rational(-5000)).is_sign_negative());
        check_nearest(&parse_exact_str("1e-2000").unwrap());
        assert_eq!(
            nearest_f64(&parse_exact_str("1e2000").unwrap()),
            f64::INFINITY
        );
    }

    #[test]
    fn nearest_f64_round_trips_random_values() {
        let mut rng = crate::rng::SplitMix64(0x9E37_79B9_7F4A_7C15);
        let mut checked = 0;
        for i in 0..600 {
            let bits = rng.next_u64();
            let x = f64::from_bits(bits);
            if !x.is_finite() {
                continue;
            }
            let q = Rational::from_float(x).unwrap();
            assert_eq!(q, f64_to_rational(x));
            let back = nearest_f64(&q);
            assert!(
                back == x && (x != 0.0 || back.to_bits() == 0),
                "{x:e} -> {back:e}"
            );
            assert_eq!(exactly_f64(&q), Some(back));
            // A random perturbation well inside the half-ulp keeps the value.
            if i % 3 == 0 && x != 0.0 {
                let ulp = f64_to_rational(x.abs()) * pow2_rational(-60);
                assert_eq!(nearest_f64(&(&q + &ulp)), x);
                assert_eq!(nearest_f64(&(&q - &ulp)), x);
            }
            checked += 1;
        }
        assert!(checked > 500);
        // Also small-exponent values, to exercise normal numbers near 1.
        for _ in 0..300 {
            let bits = (rng.next_u64() & 0x800F_FFFF_FFFF_FFFF)
                | (0x3FF0_0000_0000_0000 + (rng.next_u64() % 64) * (1 << 52));
            let x = f64::from_bits(bits);
            let q = f64_to_rational(x);
            assert_eq!(nearest_f64(&q), x);
            check_nearest(&(q * r(1, 3)));
        }
    }

    #[test]
    fn exact_strings() {
        assert_eq!(to_exact_string(&r(0, 1)), "0");
        assert_eq!(to_exact_string(&r(-1, 3)), "-1/3");
        assert_eq!(to_exact_string(&r(6, 4)), "3/2");
        assert_eq!(to_exact_string(&r(-8, 2)), "-4");
        for s in [
            "0",
            "-1/3",
            "3/2",
            "-4",
            "123456789012345678901234567891/1024",
        ] {
            assert_eq!(to_exact_string(&parse_exact_str(s).unwrap()), s);
        }
        let q = parse_exact_str("-2.5e-3").unwrap();
        assert_eq!(parse_exact_str(&to_exact_string(&q)), Ok(q));
        // unreduced input is reduced by the gcd
        let raw = Rational::new_raw(BigInt::from(-10), BigInt::from(15));
        assert_eq!(to_exact_string(&raw), "-2/3");
    }

    /// The no-gcd writer of reduced rationals writes what the reducing one
    /// writes, and parsing (which reduces by the crate's own gcd, or by
    /// shifts for powers of two) gives reduced values: numerator and
    /// denominator are compared with num-rational's own reduction.
    #[test]
    fn reduced_strings_are_display_digits_at_every_size() {
        // both sides of the i128 limits, and sizes far beyond them
        let two = BigInt::from(2);
        let mut values: Vec<BigInt> = vec![BigInt::zero(), BigInt::one()];
        for bits in [1u32, 62, 63, 64, 65, 100, 126, 127, 128, 129, 200, 400] {
            let p = two.pow(bits);
            for d in [-1i32, 0, 1] {
                values.push(&p + BigInt::from(d));
                values.push(-(&p + BigInt::from(d)));
            }
        }
        for n in &values {
            for d in values.iter().filter(|d| d.sign() == Sign::Plus) {
                let q = Rational::new(n.clone(), d.clone());
                let display = if q.denom().is_one() {
                    q.numer().to_string()
                } else {
                    format!("{}/{}", q.numer(), q.denom())
                };
                assert_eq!(reduced_string(&q), display);
            }
        }
    }

    #[test]
    fn reduced_strings_and_parsed_fractions_are_in_lowest_terms() {
        let mut rng = crate::rng::SplitMix64(3);
        for _ in 0..400 {
            let big = |rng: &mut crate::rng::SplitMix64| {
                let limbs = rng.next_u64() % 4;
                let mut x = BigInt::from(rng.next_u64() % 1000 + 1);
                for _ in 0..limbs {
                    x = (x << 64u32) + BigInt::from(rng.next_u64());
                }
                x
            };
            let (n, d) = (big(&mut rng), big(&mut rng));
            let common = big(&mut rng);
            let text = format!("-{}/{}", &n * &common, &d * &common);
            let parsed = parse_exact_str(&text).unwrap();
            let reference = Rational::new(-(&n * &common), &d * &common);
            assert_eq!(
                (parsed.numer(), parsed.denom()),
                (reference.numer(), reference.denom())
            );
            assert_eq!(reduced_string(&reference), to_exact_string(&reference));
        }
    }
}
