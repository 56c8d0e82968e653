//! Exact real algebraic numbers of any degree: a square-free polynomial with
//! rational coefficients and a rational isolating interval.
//!
//! The conic-conic meets of the regions' decomposition have abscissas that
//! are roots of a quartic (the resultant in y of the two conics), which in
//! general are not of the form `a + b sqrt(d)` ([`Quad`]). Such a root is an
//! [`Alg`]: a square-free polynomial `P` (integer coefficients, gcd one,
//! positive leading coefficient) and rational ends `lo < hi` with
//! `P(lo) P(hi) < 0` and exactly one root of `P` in `(lo, hi)` (or
//! `lo == hi`, the root itself, when it turned out rational). Nothing is
//! approximated:
//!
//! * *Isolation* ([`real_roots`]): the square-free part `P / gcd(P, P')`,
//!   a Sturm sequence, bisection of `(-B, B)` (B a power of two above
//!   Cauchy's bound) until each interval holds one root; a midpoint that is
//!   a root is a rational root, divided out. What remains of degree two is
//!   solved as a [`Quad`].
//! * *Refinement*: bisection by the exact sign of `P` at the midpoint,
//!   accelerated by Newton steps that are accepted only when the exact
//!   signs of `P` at the ends of the small interval they propose differ.
//! * *Comparison* ([`Real::cmp_exact`]): disjoint intervals decide; when
//!   they overlap, `G = gcd(P1, P2)` decides equality (the two numbers are
//!   equal exactly when `G` changes sign on the intersection of the
//!   intervals: `G` divides both square-free polynomials, so it has at most
//!   one root there, a simple one, and is non-zero at the ends); unequal
//!   numbers are separated by refining both.
//! * *Sign of a polynomial `Q` at the number* ([`Real::sign_of`]): zero
//!   exactly when `gcd(P, Q)` changes sign on the interval; otherwise the
//!   interval is refined until the Taylor expansion of `Q` at its midpoint
//!   bounds `|Q - Q(m)|` below `|Q(m)|` on it.
//!
//! [`Real`] is either a [`Quad`] (the cheap, common case, compared by the
//! sign rules of `algebra`) or an [`Alg`]; mixed comparisons turn the
//! `Quad` into its polynomial and isolating interval.

use super::algebra::{quadratic_roots, short_between, Iv, Quad};
use crate::kernel::Rational;
use num_bigint::BigInt;
use num_integer::Integer;
use num_traits::{One, Signed, Zero};
use std::cmp::Ordering;

fn rat(n: i64) -> Rational {
    Rational::from_integer(BigInt::from(n))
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

/// A polynomial with rational coefficients, lowest degree first, without
/// trailing zeros (the zero polynomial is empty).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Poly(pub Vec<Rational>);

impl Poly {
    /// From coefficients (lowest degree first); trailing zeros dropped.
    pub fn new(mut c: Vec<Rational>) -> Poly {
        while c.last().is_some_and(|v| v.is_zero()) {
            c.pop();
        }
        Poly(c)
    }

    /// The constant `c`.
    pub fn constant(c: Rational) -> Poly {
        Poly::new(vec![c])
    }

    /// True for the zero polynomial.
    pub fn is_zero(&self) -> bool {
        self.0.is_empty()
    }

    /// The degree (0 for constants and for zero).
    pub fn degree(&self) -> usize {
        self.0.len().saturating_sub(1)
    }

    /// For integer coefficients, `d^n P(m / d)` (`x = m / d`, `n` the
    /// degree) by Horner's rule on integers, and `d^n`: no gcd is taken.
    fn scaled_eval(&self, x: &Rational) -> Option<(BigInt, BigInt)> {
        if !self.0.iter().all(|c| c.denom().is_one()) {
            return None;
        }
        let (m, d) = (x.numer(), x.denom());
        let mut it = self.0.iter().rev();
        let mut acc = match it.next() {
            None => return Some((BigInt::zero(), BigInt::one())),
            Some(c) => c.numer().clone(),
        };
        let mut dpow = BigInt::one();
        for c in it {
            dpow *= d;
            acc = acc * m + c.numer() * &dpow;
        }
        Some((acc, dpow))
    }

    /// The value at a rational (Horner).
    pub fn eval(&self, x: &Rational) -> Rational {
        if let Some((n, d)) = self.scaled_eval(x) {
            return Rational::new(n, d);
        }
        let mut v = Rational::zero();
        for c in self.0.iter().rev() {
            v = v * x + c;
        }
        v
    }

    /// The sign of the value at a rational.
    pub fn sign_at(&self, x: &Rational) -> i32 {
        if let Some((n, _)) = self.scaled_eval(x) {
            // d^n > 0
            return if n.is_positive() {
                1
            } else if n.is_negative() {
                -1
            } else {
                0
            };
        }
        sgn(&self.eval(x))
    }

    /// The derivative.
    pub fn derivative(&self) -> Poly {
        Poly::new(
            self.0
                .iter()
                .enumerate()
                .skip(1)
                .map(|(i, c)| c * rat(i as i64))
                .collect(),
        )
    }

    /// Sum.
    pub fn add(&self, o: &Poly) -> Poly {
        let n = self.0.len().max(o.0.len());
        let z = Rational::zero();
        Poly::new(
            (0..n)
                .map(|i| self.0.get(i).unwrap_or(&z) + o.0.get(i).unwrap_or(&z))
                .collect(),
        )
    }

    /// Difference.
    pub fn sub(&self, o: &Poly) -> Poly {
        self.add(&o.scale(&rat(-1)))
    }

    /// Product.
    pub fn mul(&self, o: &Poly) -> Poly {
        if self.is_zero() || o.is_zero() {
            return Poly(Vec::new());
        }
        let mut c = vec![Rational::zero(); self.0.len() + o.0.len() - 1];
        for (i, a) in self.0.iter().enumerate() {
            for (j, b) in o.0.iter().enumerate() {
                c[i + j] += a * b;
            }
        }
        Poly::new(c)
    }

    /// Times a rational.
    pub fn scale(&self, k: &Rational) -> Poly {
        Poly::new(self.0.iter().map(|c| c * k).collect())
    }

    /// Quotient and remainder (`d` not zero).
    pub fn div_rem(&self, d: &Poly) -> (Poly, Poly) {
        debug_assert!(!d.is_zero());
        let mut r = self.0.clone();
        let dn = d.0.len();
        if r.len() < dn {
            return (Poly(Vec::new()), self.clone());
        }
        let lead = d.0.last().expect("non-zero").clone();
        let mut quot = vec![Rational::zero(); r.len() - dn + 1];
        for k in (0..quot.len()).rev() {
            let c = &r[k + dn - 1] / &lead;
            if !c.is_zero() {
                for (j, dj) in d.0.iter().enumerate() {
                    r[k + j] -= &c * dj;
                }
            }
            quot[k] = c;
        }
        r.truncate(dn - 1);
        (Poly::new(quot), Poly::new(r))
    }

    /// The monic greatest common divisor (zero only when both are zero).
    pub fn gcd(&self, o: &Poly) -> Poly {
        let (mut a, mut b) = (self.clone(), o.clone());
        while !b.is_zero() {
            let (_, r) = a.div_rem(&b);
            a = b;
            b = r.primitive();
        }
        match a.0.last() {
            None => a,
            Some(l) => {
                let l = l.clone();
                a.scale(&(Rational::one() / l))
            }
        }
    }

    /// The same polynomial up to a rational factor, with integer
    /// coefficients whose gcd is one and a positive leading coefficient.
    pub fn primitive(&self) -> Poly {
        if self.is_zero() {
            return self.clone();
        }
        let mut l = BigInt::one();
        for c in &self.0 {
            l = l.lcm(c.denom());
        }
        let ints: Vec<BigInt> = self
            .0
            .iter()
            .map(|c| c.numer() * (&l / c.denom()))
            .collect();
        let mut g = BigInt::zero();
        for v in &ints {
            g = g.gcd(v);
        }
        if ints.last().expect("non-zero").is_negative() {
            g = -g;
        }
        Poly(
            ints.into_iter()
                .map(|v| Rational::from_integer(v / &g))
                .collect(),
        )
    }

    /// The square-free part `P / gcd(P, P')`, primitive.
    pub fn square_free(&self) -> Poly {
        if self.degree() < 2 {
            return self.primitive();
        }
        let g = self.gcd(&self.derivative());
        if g.degree() == 0 {
            return self.primitive();
        }
        self.div_rem(&g).0.primitive()
    }

    /// The Taylor coefficients at `m`: `P(x) = sum c_k (x - m)^k`.
    fn shifted(&self, m: &Rational) -> Vec<Rational> {
        let mut c = self.0.clone();
        let n = c.len();
        for i in 0..n {
            for j in (i..n - 1).rev() {
                let t = &c[j + 1] * m;
                c[j] += t;
            }
        }
        c
    }

    /// The sign of `P` on the whole closed interval around `m` of radius
    /// `r`, when the Taylor expansion at `m` proves it constant.
    fn sign_on(&self, m: &Rational, r: &Rational) -> Option<i32> {
        let c = self.shifted(m);
        let mut bound = Rational::zero();
        let mut rk = Rational::one();
        for ck in c.iter().skip(1) {
            rk *= r;
            bound += ck.abs() * &rk;
        }
        let c0 = c.first().cloned().unwrap_or_else(Rational::zero);
        if c0.abs() > bound {
            Some(sgn(&c0))
        } else {
            None
        }
    }
}

/// The Sturm sequence of a square-free polynomial.
fn sturm(p: &Poly) -> Vec<Poly> {
    let mut seq = vec![p.clone(), p.derivative()];
    loop {
        let n = seq.len();
        if seq[n - 1].is_zero() {
            seq.pop();
            break;
        }
        let (_, r) = seq[n - 2].div_rem(&seq[n - 1]);
        if r.is_zero() {
            break;
        }
        // -r divided by a positive number (Sturm's signs must be kept)
        let neg = r.scale(&rat(-1));
        let prim = neg.primitive();
        let same = neg.0.last().expect("non-zero").is_positive();
        seq.push(if same { prim } else { prim.scale(&rat(-1)) });
    }
    seq
}

/// Sign variations of the sequence at `x` (zeros skipped).
fn variations(seq: &[Poly], x: &Rational) -> usize {
    let mut last = 0;
    let mut v = 0;
    for p in seq {
        let s = p.sign_at(x);
        if s != 0 {
            if last != 0 && s != last {
                v += 1;
            }
            last = s;
        }
    }
    v
}

/// A power of two strictly above the magnitude of every root (Cauchy:
/// `1 + max |c_i / c_n|`).
fn root_bound(p: &Poly) -> Rational {
    let lead = p.0.last().expect("non-zero").abs();
    let mut m = Rational::zero();
    for c in &p.0[..p.0.len() - 1] {
        let v = c.abs() / &lead;
        if v > m {
            m = v;
        }
    }
    let b = m + Rational::one();
    let mut t = Rational::one();
    while t <= b {
        t *= rat(2);
    }
    t
}

/// The distinct real roots of a non-zero polynomial, increasing.
pub fn real_roots(p: &Poly) -> Vec<Real> {
    let mut out: Vec<Real> = Vec::new();
    let mut p = p.square_free();
    'outer: loop {
        match p.degree() {
            0 => break,
            1 => {
                out.push(Real::Q(Quad::rational(-&p.0[0] / &p.0[1])));
                break;
            }
            2 => {
                out.extend(
                    quadratic_roots(&p.0[2], &p.0[1], &p.0[0])
                        .into_iter()
                        .map(Real::Q),
                );
                break;
            }
            _ => {}
        }
        let seq = sturm(&p);
        let b = root_bound(&p);
        let nb = -b.clone();
        let mut stack = vec![(
            nb.clone(),
            b.clone(),
            variations(&seq, &nb),
            variations(&seq, &b),
        )];
        let mut found: Vec<(Rational, Rational)> = Vec::new();
        while let Some((lo, hi, vl, vh)) = stack.pop() {
            let n = vl.saturating_sub(vh);
            if n == 0 {
                continue;
            }
            if n == 1 {
                found.push((lo, hi));
                continue;
            }
            let m = (&lo + &hi) / rat(2);
            if p.sign_at(&m) == 0 {
                // a rational root: divide it out and start again
                out.push(Real::Q(Quad::rational(m.clone())));
                let lin = Poly::new(vec![-m, Rational::one()]);
                p = p.div_rem(&lin).0.primitive();
                continue 'outer;
            }
            let vm = variations(&seq, &m);
            stack.push((lo, m.clone(), vl, vm));
            stack.push((m, hi, vm, vh));
        }
        // A rational root m / n of the primitive integer polynomial has
        // n dividing the leading coefficient c, so c times the root is an
        // integer: the nearest one to c times a point of an interval
        // narrower than 1 / (4 c) is the only candidate.
        let lead = p.0.last().expect("non-zero").abs();
        let quarter = Rational::one() / (&lead * rat(4));
        let mut roots = Vec::new();
        for (lo, hi) in found {
            let mut a = Alg::new(p.clone(), lo, hi);
            a.refine_to(&quarter);
            let mid = (&a.lo + &a.hi) / rat(2);
            let cand =
                (&mid * &lead + Rational::new(BigInt::one(), BigInt::from(2))).floor() / &lead;
            if a.exact().is_some() || p.sign_at(&cand) == 0 {
                let m = a.exact().cloned().unwrap_or(cand);
                out.push(Real::rational(m.clone()));
                let lin = Poly::new(vec![-m, Rational::one()]);
                p = p.div_rem(&lin).0.primitive();
                continue 'outer;
            }
            a.iv = a.enclosure();
            roots.push(Real::A(Box::new(a)));
        }
        out.extend(roots);
        break;
    }
    out.sort_by(|a, b| a.cmp_exact(b));
    out
}

/// A real root of a square-free polynomial, isolated (module docs).
#[derive(Debug, Clone)]
pub struct Alg {
    poly: Poly,
    lo: Rational,
    hi: Rational,
    /// The sign of `poly` at `lo` (when `lo < hi`).
    slo: i32,
    /// A binary64 enclosure.
    iv: Iv,
    /// Newton's step size exponent (refinement state).
    nk: u32,
}

impl Alg {
    /// The root of `poly` (square-free) in `(lo, hi)`, where `poly` has
    /// exactly one root and values of opposite signs at the ends (or the
    /// root `lo == hi`).
    fn new(poly: Poly, lo: Rational, hi: Rational) -> Alg {
        let slo = poly.sign_at(&lo);
        let mut a = Alg {
            poly,
            lo,
            hi,
            slo,
            iv: Iv::point(0.0),
            nk: 2,
        };
        if a.slo == 0 {
            a.hi = a.lo.clone();
        }
        a.iv = a.enclosure();
        a
    }

    fn exact(&self) -> Option<&Rational> {
        (self.lo == self.hi).then_some(&self.lo)
    }

    /// A binary64 enclosure, a few ulps wide (refining a copy).
    fn enclosure(&self) -> Iv {
        let mut a = self.clone();
        for _ in 0..1200 {
            let iv = Iv {
                lo: Iv::of(&a.lo).lo,
                hi: Iv::of(&a.hi).hi,
            };
            let close = crate::kernel::next_up(crate::kernel::next_up(iv.lo)) >= iv.hi;
            if a.exact().is_some() || close {
                return iv;
            }
            a.step(None);
        }
        Iv {
            lo: Iv::of(&a.lo).lo,
            hi: Iv::of(&a.hi).hi,
        }
    }

    fn set_exact(&mut self, r: Rational) {
        self.lo = r.clone();
        self.hi = r;
        self.slo = 0;
    }

    /// One refinement step: a Newton step when one is accepted, else a
    /// bisection. `target`: the width aimed at (for Newton's step size).
    fn step(&mut self, target: Option<&Rational>) {
        if self.exact().is_some() {
            return;
        }
        let w = &self.hi - &self.lo;
        let m = (&self.lo + &self.hi) / rat(2);
        // Newton: x = m - P(m) / P'(m), then the interval x -+ w 2^-nk
        let dp = self.poly.derivative().eval(&m);
        if !dp.is_zero() && self.nk < 4096 {
            let pm = self.poly.eval(&m);
            let x = &m - pm / dp;
            let mut delta = &w / Rational::from_integer(BigInt::one() << self.nk as usize);
            if let Some(t) = target {
                let t4 = t / rat(4);
                if delta < t4 {
                    delta = t4;
                }
            }
            // round x to a multiple of delta / 4 (dyadic, short)
            let unit = &delta / rat(4);
            let xr = (&x / &unit).floor() * &unit;
            let a = (&xr - &delta).max(self.lo.clone());
            let b = (&xr + &delta).min(self.hi.clone());
            if a < b && (a > self.lo || b < self.hi) {
                let sa = if a == self.lo {
                    self.slo
                } else {
                    self.poly.sign_at(&a)
                };
                let sb = if b == self.hi {
                    -self.slo
                } else {
                    self.poly.sign_at(&b)
                };
                if sa == 0 {
                    self.set_exact(a);
                    return;
                }
                if sb == 0 {
                    self.set_exact(b);
                    return;
                }
                if sa == self.slo && sb != self.slo {
                    self.lo = a;
                    self.hi = b;
                    self.nk = (self.nk * 2).min(4096);
                    return;
                }
            }
            self.nk = (self.nk / 2).max(2);
        }
        let s = self.poly.sign_at(&m);
        if s == 0 {
            self.set_exact(m);
        } else if s == self.slo {
            self.lo = m;
        } else {
            self.hi = m;
        }
    }

    /// Refine until the width is at most `w`.
    fn refine_to(&mut self, w: &Rational) {
        while self.exact().is_none() && &(&self.hi - &self.lo) > w {
            self.step(Some(w));
        }
    }

    /// A copy as an interval form of a `Quad` (its square-free polynomial
    /// and isolating interval).
    fn of_quad(x: &Quad) -> Alg {
        let (lo, hi) = x.isolating_interval();
        let poly = Poly::new(x.polynomial());
        let slo = if lo == hi { 0 } else { poly.sign_at(&lo) };
        Alg {
            poly,
            lo,
            hi,
            slo,
            iv: x.interval(),
            nk: 2,
        }
    }

    fn cmp_rational(&self, r: &Rational) -> Ordering {
        if let Some(e) = self.exact() {
            return e.cmp(r);
        }
        if r <= &self.lo {
            return Ordering::Greater;
        }
        if r >= &self.hi {
            return Ordering::Less;
        }
        match self.poly.sign_at(r) {
            0 => Ordering::Equal,
            s if s == self.slo => Ordering::Greater, // the root is in (r, hi)
            _ => Ordering::Less,
        }
    }

    fn cmp(&self, o: &Alg) -> Ordering {
        if let Some(e) = o.exact() {
            return self.cmp_rational(e);
        }
        if let Some(e) = self.exact() {
            return o.cmp_rational(e).reverse();
        }
        let (mut a, mut b) = (self.clone(), o.clone());
        let mut equal_tested = false;
        loop {
            if a.hi <= b.lo {
                return Ordering::Less;
            }
            if b.hi <= a.lo {
                return Ordering::Greater;
            }
            if !equal_tested {
                equal_tested = true;
                let g = a.poly.gcd(&b.poly);
                if g.degree() >= 1 {
                    let lo = (&a.lo).max(&b.lo).clone();
                    let hi = (&a.hi).min(&b.hi).clone();
                    // G is non-zero at both ends (module docs)
                    if g.sign_at(&lo) != g.sign_at(&hi) {
                        return Ordering::Equal;
                    }
                }
            }
            // unequal: refine the wider
            if &a.hi - &a.lo >= &b.hi - &b.lo {
                a.step(None);
                if let Some(e) = a.exact().cloned() {
                    return b.cmp_rational(&e).reverse();
                }
            } else {
                b.step(None);
                if let Some(e) = b.exact().cloned() {
                    return a.cmp_rational(&e);
                }
            }
        }
    }

    fn sign_of(&self, q: &Poly) -> i32 {
        if q.is_zero() {
            return 0;
        }
        if let Some(e) = self.exact() {
            return q.sign_at(e);
        }
        // the common case first: Q's sign constant on the interval
        let m = (&self.lo + &self.hi) / rat(2);
        if let Some(s) = q.sign_on(&m, &((&self.hi - &self.lo) / rat(2))) {
            return s;
        }
        let g = self.poly.gcd(q);
        if g.degree() >= 1 && g.sign_at(&self.lo) != g.sign_at(&self.hi) {
            return 0;
        }
        let mut a = self.clone();
        loop {
            let m = (&a.lo + &a.hi) / rat(2);
            let r = (&a.hi - &a.lo) / rat(2);
            if let Some(s) = q.sign_on(&m, &r) {
                return s;
            }
            a.step(None);
            if let Some(e) = a.exact() {
                return q.sign_at(e);
            }
        }
    }
}

/// A real algebraic number: `a + b sqrt(d)` or a root of a square-free
/// polynomial in an isolating interval.
#[derive(Debug, Clone)]
pub enum Real {
    /// Degree at most two.
    Q(Quad),
    /// Any degree (from [`real_roots`] of degree three or more).
    A(Box<Alg>),
}

impl From<Quad> for Real {
    fn from(q: Quad) -> Real {
        Real::Q(q)
    }
}

impl Real {
    /// A rational number.
    pub fn rational(r: Rational) -> Real {
        Real::Q(Quad::rational(r))
    }

    /// The rational value, if the number is known to be rational.
    pub fn as_rational(&self) -> Option<&Rational> {
        match self {
            Real::Q(q) => q.as_rational(),
            Real::A(a) => a.exact(),
        }
    }

    /// The number as `a + b sqrt(d)`, when it is one.
    pub fn as_quad(&self) -> Option<&Quad> {
        match self {
            Real::Q(q) => Some(q),
            Real::A(_) => None,
        }
    }

    /// A binary64 enclosure.
    pub fn interval(&self) -> Iv {
        match self {
            Real::Q(q) => q.interval(),
            Real::A(a) => a.iv,
        }
    }

    fn alg(&self) -> Alg {
        match self {
            Real::Q(q) => Alg::of_quad(q),
            Real::A(a) => (**a).clone(),
        }
    }

    /// Exact comparison.
    pub fn cmp_exact(&self, o: &Real) -> Ordering {
        match (self, o) {
            (Real::Q(a), Real::Q(b)) => a.cmp_exact(b),
            _ => {
                let (ai, bi) = (self.interval(), o.interval());
                if ai.hi < bi.lo {
                    return Ordering::Less;
                }
                if ai.lo > bi.hi {
                    return Ordering::Greater;
                }
                if let Some(r) = o.as_rational() {
                    return self.cmp_rational(r);
                }
                if let Some(r) = self.as_rational() {
                    return o.cmp_rational(r).reverse();
                }
                self.alg().cmp(&o.alg())
            }
        }
    }

    /// Compare with a rational.
    pub fn cmp_rational(&self, r: &Rational) -> Ordering {
        match self {
            Real::Q(q) => q.cmp_rational(r),
            Real::A(a) => a.cmp_rational(r),
        }
    }

    /// The sign of the polynomial `p` at the number, exactly.
    pub fn sign_of(&self, p: &Poly) -> i32 {
        match self {
            Real::Q(q) if q.as_rational().is_some() => p.sign_at(&q.a),
            _ => self.alg().sign_of(p),
        }
    }

    /// Rational bounds `lo <= self <= hi`, `hi - lo` at most `2^-bits`
    /// (a `Quad`: at most `|b| 2^-bits`).
    pub fn bounds(&self, bits: u32) -> (Rational, Rational) {
        match self {
            Real::Q(q) => q.bounds(bits),
            Real::A(a) => {
                let mut a = (**a).clone();
                let w = Rational::new(BigInt::one(), BigInt::one() << bits as usize);
                a.refine_to(&w);
                (a.lo, a.hi)
            }
        }
    }

    /// The nearest binary64 value (within an ulp or two; for output).
    pub fn to_f64(&self) -> f64 {
        match self {
            Real::Q(q) => q.to_f64(),
            Real::A(a) => {
                let iv = a.iv;
                let mag = iv.lo.abs().max(iv.hi.abs()).max(1e-300).log2().ceil() as i64;
                let bits = (80 - mag).clamp(60, 1200) as u32;
                let (lo, hi) = self.bounds(bits);
                crate::io::number::nearest_f64(&((lo + hi) / rat(2)))
            }
        }
    }

    /// A square-free polynomial with the number as a root, coefficients
    /// from degree 0 up.
    pub fn polynomial(&self) -> Vec<Rational> {
        match self {
            Real::Q(q) => q.polynomial(),
            Real::A(a) => match a.exact() {
                Some(e) => vec![-e.clone(), Rational::one()],
                None => a.poly.0.clone(),
            },
        }
    }

    /// An interval with rational ends holding the number and no other root
    /// of `polynomial` (a point when the number is rational).
    pub fn isolating_interval(&self) -> (Rational, Rational) {
        match self {
            Real::Q(q) => q.isolating_interval(),
            Real::A(a) => (a.lo.clone(), a.hi.clone()),
        }
    }
}

/// A rational strictly between `x < y`, short when one is found quickly.
pub fn between(x: &Real, y: &Real) -> Rational {
    if let (Real::Q(a), Real::Q(b)) = (x, y) {
        return super::algebra::rational_between(a, b);
    }
    debug_assert_eq!(x.cmp_exact(y), Ordering::Less);
    let mut bits = 8;
    loop {
        let (_, xh) = x.bounds(bits);
        let (yl, _) = y.bounds(bits);
        if xh < yl {
            let mid = (&xh + &yl) / rat(2);
            return short_between(&xh, &yl).unwrap_or(mid);
        }
        bits *= 2;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(n: i64, d: i64) -> Rational {
        Rational::new(BigInt::from(n), BigInt::from(d))
    }
    fn poly(c: &[i64]) -> Poly {
        Poly::new(c.iter().map(|&v| q(v, 1)).collect())
    }

    /// x^4 - 10 x^2 + 1 (roots +-sqrt 2 +- sqrt 3: 0.3178, 3.1462 and
    /// their negatives, irreducible over Q): four isolated roots, each
    /// compared exactly with Quads worked out by hand.
    #[test]
    fn quartic_roots_compare_with_quads() {
        let p = poly(&[1, 0, -10, 0, 1]);
        let r = real_roots(&p);
        assert_eq!(r.len(), 4);
        let want = [
            -3.1462643699419726,
            -0.31783724519578227,
            0.31783724519578227,
            3.1462643699419726,
        ];
        for (x, w) in r.iter().zip(want) {
            let iv = x.interval();
            assert!(iv.lo <= w && w <= iv.hi, "{iv:?} vs {w}");
            assert!(iv.hi - iv.lo <= 4.0 * f64::EPSILON * w.abs());
        }
        // sqrt2 + sqrt3 vs pi (3.14159...): greater; vs 1 + sqrt(4.6)
        // (3.14476...): greater; vs 1 + sqrt(4.61) (3.147091...): less
        let top = &r[3];
        assert_eq!(top.cmp_rational(&q(314159, 100000)), Ordering::Greater);
        let s1 = Real::Q(Quad::new(q(1, 1), q(1, 1), q(46, 10)));
        let s2 = Real::Q(Quad::new(q(1, 1), q(1, 1), q(461, 100)));
        assert_eq!(top.cmp_exact(&s1), Ordering::Greater);
        assert_eq!(top.cmp_exact(&s2), Ordering::Less);
        assert_eq!(s2.cmp_exact(top), Ordering::Greater);
        // the number itself, from another polynomial: (x^2 - 5)^2 - 24
        // times (x - 7): the same root, compared equal
        let p2 = poly(&[1, 0, -10, 0, 1]).mul(&poly(&[-7, 1]));
        let r2 = real_roots(&p2);
        assert_eq!(r2.len(), 5);
        assert_eq!(r2[3].cmp_exact(top), Ordering::Equal);
        assert_eq!(r2[4].as_rational(), Some(&q(7, 1)));
        // the sign of x^2 - 5 at sqrt2 + sqrt3 (x^2 = 5 + 2 sqrt6): positive;
        // of x^2 - 5 - 2 sqrt6's polynomial ((x^2 - 5)^2 - 24): zero
        assert_eq!(top.sign_of(&poly(&[-5, 0, 1])), 1);
        assert_eq!(r[1].sign_of(&poly(&[-5, 0, 1])), -1);
        assert_eq!(top.sign_of(&poly(&[1, 0, -10, 0, 1])), 0);
        // bounds are tight and hold the value
        let (lo, hi) = top.bounds(200);
        assert!(&hi - &lo <= q(1, 1) / Rational::from_integer(BigInt::one() << 200usize));
        assert_eq!(top.cmp_rational(&lo), Ordering::Greater);
        assert_eq!(top.cmp_rational(&hi), Ordering::Less);
        let m = between(&r[2], top);
        assert!(
            r[2].cmp_rational(&m) == Ordering::Less && top.cmp_rational(&m) == Ordering::Greater
        );
    }

    /// Square-free parts and rational roots: (x - 1/2)^2 (x^2 - 2) (x + 3)
    /// has the distinct roots -3, -sqrt 2, 1/2, sqrt 2.
    #[test]
    fn repeated_and_rational_roots() {
        let p = Poly::new(vec![q(-1, 2), q(1, 1)])
            .mul(&Poly::new(vec![q(-1, 2), q(1, 1)]))
            .mul(&poly(&[-2, 0, 1]))
            .mul(&poly(&[3, 1]));
        let r = real_roots(&p);
        assert_eq!(r.len(), 4);
        assert_eq!(r[0].as_rational(), Some(&q(-3, 1)));
        assert_eq!(r[2].as_rational(), Some(&q(1, 2)));
        let s2 = Real::Q(Quad::new(q(0, 1), q(1, 1), q(2, 1)));
        assert_eq!(r[3].cmp_exact(&s2), Ordering::Equal);
        // x^4 + 1 has no real root
        assert!(real_roots(&poly(&[1, 0, 0, 0, 1])).is_empty());
    }
}
