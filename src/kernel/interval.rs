//! Binary64 enclosures: directed rounding without changing the rounding
//! mode, closed intervals, and the orientation filters on them.
//!
//! Shared by the two interval-based scalars: [`super::Filtered`] (intervals
//! plus an exact DAG) and [`super::Probe`] (intervals alone, for the
//! pipeline's first pass). Results are computed in round-to-nearest and then
//! stepped outward by at least one ulp (`x ± (|x| 2^-52 + 2^-1074)`), which
//! encloses the exact result because IEEE operations are correctly rounded.
//! Operations on two points (`[v, v]`) keep exact results exact: TwoSum
//! proves a sum exact, and a product is exact when the significands have at
//! most 53 bits between them. Non-finite bounds (overflow, division by an
//! interval containing zero, NaN) widen the interval to `(-inf, +inf)`.
//! Products take only the end products that the signs of the bounds select.

use super::Rational;
use super::Sign;
use crate::io::number::{exactly_f64, nearest_f64};

thread_local! {
    /// Sign decisions `(by the filters, not by them)`: see [`filter_stats`].
    static STATS: std::cell::Cell<(u64, u64)> = const { std::cell::Cell::new((0, 0)) };
}

/// Counters of the sign decisions of the interval-based scalars
/// ([`super::Filtered`] and [`super::Probe`]: signs, comparisons, equality
/// tests, `orient2d` and `orient3d`) on the calling thread since its last
/// [`reset_filter_stats`]: `(decided by the floating-point filters, not
/// decided by them)`. The filters are the intervals and, for orientations of
/// binary64 points, Shewchuk's static error bound. The second number counts
/// the decisions that needed the exact values or, for orientations of
/// binary64 points, Shewchuk's adaptive predicate. A probe's undecided
/// decisions are not counted: the filtered kernel redoes them.
pub fn filter_stats() -> (u64, u64) {
    STATS.with(|c| c.get())
}

/// Resets the calling thread's counters of [`filter_stats`].
pub fn reset_filter_stats() {
    STATS.with(|c| c.set((0, 0)));
}

/// Counts a decision of the filters.
#[inline]
pub(super) fn count_interval() {
    STATS.with(|c| {
        let (a, b) = c.get();
        c.set((a + 1, b));
    });
}

/// `decided`, counted as a decision of the filters when there is one.
#[inline]
pub(super) fn count_decided<T>(decided: Option<T>) -> Option<T> {
    if decided.is_some() {
        count_interval();
    }
    decided
}

/// Counts a decision that the filters could not take.
#[inline]
pub(super) fn count_exact() {
    STATS.with(|c| {
        let (a, b) = c.get();
        c.set((a, b + 1));
    });
}

/// Exponent bound of the adaptive predicates (the exact kernel's safe range).
const ROBUST_EXP: i32 = 150;

// ---------------------------------------------------------------------------
// Directed rounding on binary64

/// The least binary64 value greater than `x` (`+inf` and NaN are kept).
pub(crate) fn next_up(x: f64) -> f64 {
    if x.is_nan() || x == f64::INFINITY {
        return x;
    }
    if x == 0.0 {
        return f64::from_bits(1); // also for -0
    }
    let bits = x.to_bits();
    if x > 0.0 {
        f64::from_bits(bits + 1)
    } else {
        f64::from_bits(bits - 1)
    }
}

/// The greatest binary64 value less than `x` (`-inf` and NaN are kept).
pub(crate) fn next_down(x: f64) -> f64 {
    -next_up(-x)
}

/// A step outward from a rounded result `x` (to nearest) that is at least
/// one ulp, without branches: `x + (|x| 2^-52 + 2^-1074)`. For a normal `x`,
/// `|x| 2^-52` is at least `ulp(x)` (and exact), and for smaller ones the
/// smallest subnormal is the ulp; the neighbour `x + ulp(x)` is representable,
/// so rounding the sum to nearest cannot fall below it. A rounded sum or
/// product is within half an ulp of the exact one, so `[down(x), up(x)]`
/// encloses it. Overflow gives an infinite bound (the whole line).
#[inline(always)]
pub(super) fn up(x: f64) -> f64 {
    x + (x.abs() * (1.0 / 4_503_599_627_370_496.0) + f64::from_bits(1))
}

/// The step outward below `x` (see [`up`]).
#[inline(always)]
pub(super) fn down(x: f64) -> f64 {
    x - (x.abs() * (1.0 / 4_503_599_627_370_496.0) + f64::from_bits(1))
}

/// Error of the rounded sum `s = a + b` (TwoSum): `a + b - s`, exact unless an
/// intermediate overflows (then non-finite).
#[inline(always)]
pub(super) fn two_sum_err(a: f64, b: f64, s: f64) -> f64 {
    let bb = s - a;
    (a - (s - bb)) + (b - bb)
}

/// Lower and upper bounds of `a + b`.
#[inline(always)]
pub(super) fn add_bounds(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let e = two_sum_err(a, b, s);
    if !e.is_finite() {
        return (next_down(s), next_up(s)); // an intermediate overflowed
    }
    // e >= 0: s <= a + b; e <= 0: s >= a + b.
    let lo = if e >= 0.0 { s } else { next_down(s) };
    let hi = if e <= 0.0 { s } else { next_up(s) };
    (lo, hi)
}

/// Number of significant bits of a normal binary64 value (1 to 53), or
/// `None` for zero, subnormal and non-finite values.
#[inline(always)]
pub(super) fn significant_bits(x: f64) -> Option<u32> {
    let bits = x.to_bits();
    let exp = (bits >> 52) & 0x7ff;
    if exp == 0 || exp == 0x7ff {
        return None;
    }
    let mantissa = (bits & ((1u64 << 52) - 1)) | (1u64 << 52);
    Some(53 - mantissa.trailing_zeros())
}

/// Lower and upper bounds of `x * y` (finite operands).
///
/// The rounded product `p` is within half an ulp of `x y`, so `x y` lies in
/// `[next_down(p), next_up(p)]` (also when `p` is subnormal, where the
/// spacing is the smallest subnormal). The product is exact, and the bounds
/// are `[p, p]`, when the significands have at most 53 bits between them
/// and `p` is normal. (No fused multiply-add: on the baseline x86-64 target
/// it is a library call.)
#[inline(always)]
pub(super) fn mul_bounds(x: f64, y: f64) -> (f64, f64) {
    if x == 0.0 || y == 0.0 {
        return (0.0, 0.0);
    }
    let p = x * y;
    if exact_product(x, y, p) {
        return (p, p);
    }
    (next_down(p), next_up(p))
}

/// Whether the rounded product `p = x * y` is exact: a factor is zero, or
/// the significands have at most 53 bits between them and `p` is normal.
#[inline(always)]
pub(super) fn exact_product(x: f64, y: f64, p: f64) -> bool {
    if x == 0.0 || y == 0.0 {
        return p == 0.0;
    }
    match (
        significant_bits(x),
        significant_bits(y),
        significant_bits(p),
    ) {
        (Some(a), Some(b), Some(_)) => a + b <= 53,
        _ => false,
    }
}

/// The rounded product `x y` (finite operands) moved one step by `step`
/// ([`down`] or [`up`]), or exactly 0 when a factor is 0.
#[inline(always)]
fn mul_stepped(x: f64, y: f64, step: fn(f64) -> f64) -> f64 {
    if x == 0.0 || y == 0.0 {
        0.0
    } else {
        step(x * y)
    }
}

/// A lower bound of `x y` (finite operands): the rounded product one step
/// down, or exactly 0 when a factor is 0.
#[inline(always)]
pub(super) fn mul_down(x: f64, y: f64) -> f64 {
    mul_stepped(x, y, down)
}

/// An upper bound of `x y` (finite operands), as [`mul_down`].
#[inline(always)]
pub(super) fn mul_up(x: f64, y: f64) -> f64 {
    mul_stepped(x, y, up)
}

/// The product of two intervals with finite bounds: only the end products
/// that the signs of the bounds select, each rounded outward.
#[inline(always)]
pub(super) fn mul_intervals(a: Interval, b: Interval) -> (f64, f64) {
    if a.lo >= 0.0 {
        if b.lo >= 0.0 {
            (mul_down(a.lo, b.lo), mul_up(a.hi, b.hi))
        } else if b.hi <= 0.0 {
            (mul_down(a.hi, b.lo), mul_up(a.lo, b.hi))
        } else {
            (mul_down(a.hi, b.lo), mul_up(a.hi, b.hi))
        }
    } else if a.hi <= 0.0 {
        if b.lo >= 0.0 {
            (mul_down(a.lo, b.hi), mul_up(a.hi, b.lo))
        } else if b.hi <= 0.0 {
            (mul_down(a.hi, b.hi), mul_up(a.lo, b.lo))
        } else {
            (mul_down(a.lo, b.hi), mul_up(a.lo, b.lo))
        }
    } else if b.lo >= 0.0 {
        (mul_down(a.lo, b.hi), mul_up(a.hi, b.hi))
    } else if b.hi <= 0.0 {
        (mul_down(a.hi, b.lo), mul_up(a.lo, b.lo))
    } else {
        (
            mul_down(a.lo, b.hi).min(mul_down(a.hi, b.lo)),
            mul_up(a.lo, b.lo).max(mul_up(a.hi, b.hi)),
        )
    }
}

/// Lower and upper bounds of `x / y` (finite operands, `y != 0`): the
/// rounded quotient `q` itself when `q y == x` exactly, else its two
/// neighbours (the exact quotient is within half an ulp of `q`, also when
/// `q` is subnormal). No fused multiply-add for the remainder: on the
/// baseline x86-64 target it is a library call.
pub(super) fn div_bounds(x: f64, y: f64) -> (f64, f64) {
    if x == 0.0 {
        return (0.0, 0.0);
    }
    let q = x / y;
    if q.is_finite() {
        let p = q * y;
        if exact_product(q, y, p) && p == x {
            return (q, q);
        }
    }
    (next_down(q), next_up(q))
}

// ---------------------------------------------------------------------------
// Intervals

/// A closed interval with binary64 bounds; either both bounds are finite or it
/// is the whole line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Interval {
    pub(crate) lo: f64,
    pub(crate) hi: f64,
}

impl Interval {
    pub(crate) const ENTIRE: Interval = Interval {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };

    /// The interval `[lo, hi]`, or the whole line if a bound is not finite.
    #[inline(always)]
    pub(crate) fn new(lo: f64, hi: f64) -> Interval {
        if lo.is_finite() && hi.is_finite() {
            // +0 for a zero bound, so that points compare and print uniformly
            Interval {
                lo: lo + 0.0,
                hi: hi + 0.0,
            }
        } else {
            Interval::ENTIRE
        }
    }

    #[inline(always)]
    pub(crate) fn point(v: f64) -> Interval {
        Interval::new(v, v)
    }

    /// An enclosure of an exact rational.
    pub(crate) fn of_rational(q: &Rational) -> Interval {
        match exactly_f64(q) {
            Some(v) => Interval::point(v),
            None => {
                let v = nearest_f64(q);
                Interval::new(next_down(v), next_up(v))
            }
        }
    }

    #[inline(always)]
    pub(crate) fn is_point(self) -> bool {
        self.lo == self.hi
    }

    #[inline(always)]
    pub(crate) fn is_finite(self) -> bool {
        self.lo.is_finite() // both bounds are finite or neither is
    }

    /// The sign of every value in the interval, if it is the same for all.
    #[inline(always)]
    pub(crate) fn sign(self) -> Option<Sign> {
        if self.lo > 0.0 {
            Some(Sign::Positive)
        } else if self.hi < 0.0 {
            Some(Sign::Negative)
        } else if self.lo == 0.0 && self.hi == 0.0 {
            Some(Sign::Zero)
        } else {
            None
        }
    }

    pub(crate) fn intersect(self, o: Interval) -> Interval {
        Interval::new(self.lo.max(o.lo), self.hi.min(o.hi))
    }

    #[inline(always)]
    pub(crate) fn neg(self) -> Interval {
        Interval::new(-self.hi, -self.lo)
    }

    /// A binary operation: the whole line when an operand is; on two
    /// points, the bounds `points` gives from their values (which keep an
    /// exact result exact); else the outward bounds `wide` gives.
    #[inline(always)]
    fn binary(
        self,
        o: Interval,
        points: impl FnOnce(f64, f64) -> (f64, f64),
        wide: impl FnOnce(Interval, Interval) -> (f64, f64),
    ) -> Interval {
        if !self.is_finite() || !o.is_finite() {
            return Interval::ENTIRE;
        }
        let (lo, hi) = if self.is_point() && o.is_point() {
            points(self.lo, o.lo)
        } else {
            wide(self, o)
        };
        Interval::new(lo, hi)
    }

    #[inline(always)]
    pub(crate) fn add(self, o: Interval) -> Interval {
        // Points: TwoSum tells whether the sum is exact. Else the rounded
        // sum is within half an ulp: one step outward encloses the exact one
        // (a sum of binary64 values cannot underflow).
        self.binary(o, add_bounds, |a, b| (down(a.lo + b.lo), up(a.hi + b.hi)))
    }

    #[inline(always)]
    pub(crate) fn sub(self, o: Interval) -> Interval {
        self.add(o.neg())
    }

    #[inline(always)]
    pub(crate) fn mul(self, o: Interval) -> Interval {
        self.binary(o, mul_bounds, mul_intervals)
    }

    /// An enclosure of the interval times `2^k` (`|k| <= 1022`): exact
    /// unless a bound becomes subnormal, so the bounds are stepped outward.
    pub(super) fn scaled(self, k: i32) -> Interval {
        if k == 0 || !self.is_finite() {
            return self;
        }
        let f = 2f64.powi(k);
        Interval::new(down(self.lo * f), up(self.hi * f))
    }

    pub(crate) fn div(self, o: Interval) -> Interval {
        if !self.is_finite() || !o.is_finite() || (o.lo <= 0.0 && o.hi >= 0.0) {
            return Interval::ENTIRE;
        }
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for x in [self.lo, self.hi] {
            for y in [o.lo, o.hi] {
                let (l, h) = div_bounds(x, y);
                lo = lo.min(l);
                hi = hi.max(h);
            }
        }
        Interval::new(lo, hi)
    }
}

/// The power of two that brings the largest finite bound among `ivs` near 1
/// when it is far from it (beyond 2^±200), else 0; a predicate of degree 3 on
/// the scaled values then neither overflows nor, for its largest terms,
/// underflows.
pub(super) fn scale_exponent<'a>(ivs: impl Iterator<Item = &'a Interval>) -> i32 {
    let m = ivs
        .filter(|x| x.is_finite())
        .map(|x| x.lo.abs().max(x.hi.abs()))
        .fold(0.0, f64::max);
    if m == 0.0 {
        return 0;
    }
    let e = ((m.to_bits() >> 52) & 0x7ff) as i32 - 1023; // -1023 for subnormals
    if e.abs() > 200 {
        (-e).clamp(-1022, 1022)
    } else {
        0
    }
}

/// The enclosure of `a0 b0 + a1 b1 + a2 b2` from the operands' enclosures.
#[inline(always)]
pub(super) fn dot3_interval(a: [Interval; 3], b: [Interval; 3]) -> Interval {
    a[0].mul(b[0]).add(a[1].mul(b[1])).add(a[2].mul(b[2]))
}

/// Whether `v` lies in the safe range of the adaptive predicates (the binary64
/// counterpart of the exact kernel's `robust_safe_f64`).
/// Decided on the bits, without branches: zero, or a biased exponent in
/// `[1023 - ROBUST_EXP, 1023 + ROBUST_EXP)` (so `2^-ROBUST_EXP <= |v| <
/// 2^ROBUST_EXP`; NaN and infinities have exponent 2047).
#[inline(always)]
pub(super) fn robust_safe(v: f64) -> bool {
    let bits = v.to_bits();
    let exp = (bits >> 52) & 0x7ff;
    let low = (1023 - ROBUST_EXP) as u64;
    (bits << 1 == 0) | (exp.wrapping_sub(low) < 2 * ROBUST_EXP as u64)
}

/// Whether every value is in the safe range of the adaptive predicates
/// (see [`robust_safe`]), without branches.
#[inline(always)]
pub(super) fn all_robust_safe(values: &[f64]) -> bool {
    values.iter().fold(true, |ok, &v| ok & robust_safe(v))
}

/// Half an ulp of 1: Shewchuk's `epsilon`.
pub(super) const HALF_ULP: f64 = 1.0 / 9_007_199_254_740_992.0; // 2^-53

/// Shewchuk's first-stage filter for `orient2d` on binary64 points in the
/// safe range ("Adaptive precision floating-point arithmetic and fast robust
/// geometric predicates", 1997: `ccwerrboundA`): the rounded determinant's
/// sign when it exceeds the error bound, else `None`. Positive for a
/// counter-clockwise a, b, c.
pub(super) fn orient2d_static(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Option<Sign> {
    let detleft = (a[0] - c[0]) * (b[1] - c[1]);
    let detright = (a[1] - c[1]) * (b[0] - c[0]);
    let det = detleft - detright;
    let bound = (3.0 + 16.0 * HALF_ULP) * HALF_ULP * (detleft.abs() + detright.abs());
    sign_beyond(det, bound)
}

/// The sign of the rounded determinant `det` when its magnitude exceeds
/// the error bound `bound`, else `None` (a NaN fails both comparisons).
#[inline(always)]
fn sign_beyond(det: f64, bound: f64) -> Option<Sign> {
    if det > bound {
        Some(Sign::Positive)
    } else if -det > bound {
        Some(Sign::Negative)
    } else {
        None
    }
}

/// Shewchuk's first-stage filter for `orient3d` (`o3derrboundA`), in this
/// crate's convention: positive when `d` is on the side of the right-hand
/// normal of (a, b, c) (Shewchuk's determinant has the opposite sign).
///
/// Valid for all finite binary64 points, not only in the adaptive
/// predicate's safe range. Shewchuk's bound covers the relative rounding
/// errors; underflow adds at most `2^-1075` to each rounded product (sums
/// and differences are exact when they underflow). The products of the
/// 2x2 minors are then scaled by `|adz|`, `|bdz|`, `|cdz|` (also in the
/// permanent, which they can make too small), and the last three products
/// and the sums add a few more: all within `(|adz| + |bdz| + |cdz| + 1)
/// 2^-1068`. The bound adds `(|adz| + |bdz| + |cdz| + 1) 2^-1000` instead:
/// a subnormal constant would make every call pay for slow subnormal
/// arithmetic, and only determinants below about 2^-990 lose their
/// decision (they go to the next stage). Overflow gives an infinite or
/// NaN determinant or bound (the computed `|det|` never exceeds the
/// computed permanent, by monotonic rounding), and then no sign.
pub(super) fn orient3d_static(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> Option<Sign> {
    let (adx, ady, adz) = (a[0] - d[0], a[1] - d[1], a[2] - d[2]);
    let (bdx, bdy, bdz) = (b[0] - d[0], b[1] - d[1], b[2] - d[2]);
    let (cdx, cdy, cdz) = (c[0] - d[0], c[1] - d[1], c[2] - d[2]);
    let (bdxcdy, cdxbdy) = (bdx * cdy, cdx * bdy);
    let (cdxady, adxcdy) = (cdx * ady, adx * cdy);
    let (adxbdy, bdxady) = (adx * bdy, bdx * ady);
    let det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady);
    let permanent = (bdxcdy.abs() + cdxbdy.abs()) * adz.abs()
        + (cdxady.abs() + adxcdy.abs()) * bdz.abs()
        + (adxbdy.abs() + bdxady.abs()) * cdz.abs();
    let heights = adz.abs() + bdz.abs() + cdz.abs();
    let bound = (7.0 + 56.0 * HALF_ULP) * HALF_ULP * permanent + (heights + 1.0) * UNDERFLOW_3D;
    sign_beyond(-det, bound)
}

/// `2^-1000`: the underflow allowance of [`orient3d_static`] per unit of
/// height (a normal number; see there).
const UNDERFLOW_3D: f64 = 9.332636185032189e-302;

/// Where the static filters and Shewchuk's adaptive predicates apply: every
/// coordinate is a binary64 point in their safe range.
pub(super) fn robust_points<const K: usize>(coords: &[Interval; K]) -> bool {
    coords.iter().all(|x| x.is_point() && robust_safe(x.lo))
}

/// `orient2d` of three binary64 points (see [`robust_points`]): the static
/// filter, then the adaptive predicate; the flag tells whether the filter
/// decided.
pub(super) fn orient2d_points(p: [[f64; 2]; 3]) -> (Sign, bool) {
    if let Some(s) = orient2d_static(p[0], p[1], p[2]) {
        return (s, true);
    }
    let c = |q: [f64; 2]| robust::Coord { x: q[0], y: q[1] };
    // robust's orient2d is positive for a counter-clockwise a, b, c.
    (
        Sign::of_f64(robust::orient2d(c(p[0]), c(p[1]), c(p[2]))),
        false,
    )
}

/// Shewchuk's adaptive `orient3d` on binary64 points (see [`robust_points`]),
/// in this crate's convention.
///
/// A repeated point (frequent in the algorithms' loops) gives zero without
/// the adaptive stages.
pub(super) fn orient3d_adaptive(p: [[f64; 3]; 4]) -> Sign {
    if (0..4).any(|i| (i + 1..4).any(|j| p[i] == p[j])) {
        return Sign::Zero;
    }
    let c = |q: [f64; 3]| robust::Coord3D {
        x: q[0],
        y: q[1],
        z: q[2],
    };
    // robust's orient3d is positive when d lies below the plane (a, b, c),
    // that is opposite to our right-hand convention.
    Sign::of_f64(robust::orient3d(c(p[0]), c(p[1]), c(p[2]), c(p[3]))).flip()
}

/// `(b - a) x (c - a)` on enclosures, if its sign is certain; if not, again
/// with the coordinates scaled by a power of two when they are far from 1
/// (orientation is invariant under such scaling, and near 2^±400 the
/// products overflow or underflow).
pub(super) fn orient2d_enclosed(p: [[Interval; 2]; 3]) -> Option<Sign> {
    orient2d_centred(p.map(|q| q.map(centred))).or_else(|| orient2d_intervals(p))
}

/// The interval part of [`orient2d_enclosed`]: the determinant in interval
/// arithmetic, then on coordinates scaled by a power of two.
pub(super) fn orient2d_intervals(p: [[Interval; 2]; 3]) -> Option<Sign> {
    let det = |k: i32| {
        let [a, b, c] = p.map(|q| q.map(|x| x.scaled(k)));
        let (ux, uy) = (b[0].sub(a[0]), b[1].sub(a[1]));
        let (vx, vy) = (c[0].sub(a[0]), c[1].sub(a[1]));
        ux.mul(vy).sub(uy.mul(vx)).sign()
    };
    det(0).or_else(|| {
        let k = scale_exponent(p.iter().flatten());
        (k != 0).then(|| det(k)).flatten()
    })
}

/// `det[b - a, c - a, d - a] = ((b - a) x (c - a)) . (d - a)` on enclosures,
/// as `orient3d_by_determinant` evaluates it, with the scaled retry of
/// [`orient2d_enclosed`].
pub(super) fn orient3d_enclosed(p: [[Interval; 3]; 4]) -> Option<Sign> {
    let det = |k: i32| {
        let [a, b, c, d] = p.map(|q| q.map(|x| x.scaled(k)));
        let diff = |q: [Interval; 3]| [q[0].sub(a[0]), q[1].sub(a[1]), q[2].sub(a[2])];
        let (u, v, w) = (diff(b), diff(c), diff(d));
        u[1].mul(v[2])
            .sub(u[2].mul(v[1]))
            .mul(w[0])
            .add(u[2].mul(v[0]).sub(u[0].mul(v[2])).mul(w[1]))
            .add(u[0].mul(v[1]).sub(u[1].mul(v[0])).mul(w[2]))
            .sign()
    };
    det(0).or_else(|| {
        let k = scale_exponent(p.iter().flatten());
        (k != 0).then(|| det(k)).flatten()
    })
}

/// `u = 2^-53`, the unit roundoff.
pub(super) const U: f64 = HALF_ULP;

/// `2^-1060`: covers the absolute error of the few operations of a bound
/// whose results may be subnormal (each loses at most `2^-1075`).
pub(super) const ETA: f64 = f64::from_bits(1 << 14);

/// Centre and radius of an interval with finite bounds: `|x - c| <= r` for
/// every `x` in it.
///
/// `c = lo/2 + hi/2` rounded lies in `[lo, hi]` and within `u |c| + 2^-1074`
/// of the midpoint, so the distance to a bound is at most
/// `(hi - lo) / 2 + u |c| + 2^-1074`; every rounding in computing that is
/// covered by the factor `1 + 8u` and `ETA`.
#[inline(always)]
pub(super) fn centred(x: Interval) -> (f64, f64) {
    let c = 0.5 * x.lo + 0.5 * x.hi;
    let r = ((x.hi - x.lo) * 0.5 + U * c.abs()) * (1.0 + 8.0 * U) + ETA;
    (c, r)
}

/// A branch-free first try for [`orient2d_enclosed`] on coordinates in
/// centre-radius form `(c, r)` (see [`centred`]): the determinant of the centres and a bound on its distance to the
/// determinant of any points of the intervals, by first-order error
/// analysis. `None` when the bound does not exclude zero or a value is not
/// finite (the caller then uses interval arithmetic).
///
/// With `u~ = fl(b~ - a~)` for centres `a~, b~` (radii `ra, rb`), the exact
/// difference of any points is within `e_u = ra + rb + u |u~|` of `u~`; for
/// the products `|x y - x~ y~| <= |x~| e_y + |y~| e_x + e_x e_y`, and each
/// rounded product or difference adds at most `u` times its magnitude. The
/// bound is computed in round-to-nearest, on non-negative terms, about 20
/// operations each rounding down by at most a factor `1 - u`: the factor
/// `1 + 32u` and `ETA` cover them and any underflow.
#[inline(always)]
pub(super) fn orient2d_centred(p: [[(f64, f64); 2]; 3]) -> Option<Sign> {
    let [a, b, c] = p;
    let diff = |x: (f64, f64), y: (f64, f64)| {
        let d = x.0 - y.0;
        (d, x.1 + y.1 + U * d.abs())
    };
    let (ux, uy) = (diff(b[0], a[0]), diff(b[1], a[1]));
    let (vx, vy) = (diff(c[0], a[0]), diff(c[1], a[1]));
    let p1 = ux.0 * vy.0;
    let p2 = uy.0 * vx.0;
    let det = p1 - p2;
    let e1 = ux.0.abs() * vy.1 + vy.0.abs() * ux.1 + ux.1 * vy.1;
    let e2 = uy.0.abs() * vx.1 + vx.0.abs() * uy.1 + uy.1 * vx.1;
    let err = (e1 + e2 + U * (p1.abs() + p2.abs() + det.abs())) * (1.0 + 32.0 * U) + ETA;
    // NaN or infinite values fail both comparisons
    sign_beyond(det, err)
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_bigint::BigInt;

    fn rat(x: f64) -> Rational {
        Rational::from_float(x).unwrap()
    }

    /// The exact orientation of three points given by rationals.
    fn exact_orient(p: [[Rational; 2]; 3]) -> Sign {
        let d = (&p[1][0] - &p[0][0]) * (&p[2][1] - &p[0][1])
            - (&p[1][1] - &p[0][1]) * (&p[2][0] - &p[0][0]);
        Sign::of_f64(if d > Rational::from_integer(BigInt::from(0)) {
            1.0
        } else if d < Rational::from_integer(BigInt::from(0)) {
            -1.0
        } else {
            0.0
        })
    }

    #[test]
    fn centred_orientation_is_never_wrong() {
        // Near-collinear points, each coordinate an interval of random
        // width around a binary64 centre; the decision must hold for the
        // interval's corners and for its centre.
        let mut rng = crate::rng::SplitMix64(0x853c49e6748fea9b);
        let (mut decided, mut total) = (0, 0);
        for round in 0..20000 {
            let f = |k: u64| (k % 2_000_001) as f64 / 1000.0 - 1000.0;
            let (ax, ay, bx, by) = (
                f(rng.next_u64()),
                f(rng.next_u64()),
                f(rng.next_u64()),
                f(rng.next_u64()),
            );
            let t = f(rng.next_u64()) / 1000.0;
            let scale = [1.0, 1e-8, 1e-30, 1e200, 1e-300][round % 5];
            let off = f(rng.next_u64()) * [1e-12, 1e-6, 1e-2][round % 3];
            let pts = [
                [ax, ay],
                [bx, by],
                [ax + t * (bx - ax), ay + t * (by - ay) + off],
            ]
            .map(|q| q.map(|x| x * scale));
            let widths = [0.0, 1e-16, 1e-13, 1e-9];
            let iv = pts.map(|q| {
                q.map(|x| {
                    let w = widths[(rng.next_u64() % 4) as usize] * x.abs();
                    Interval::new(x - w, x + w)
                })
            });
            total += 1;
            let Some(sign) = orient2d_centred(iv.map(|q| q.map(centred))) else {
                continue;
            };
            decided += 1;
            for corner in 0..64u32 {
                let pick = |i: usize, j: usize| {
                    let x = iv[i][j];
                    rat(if corner >> (2 * i + j) & 1 == 1 {
                        x.hi
                    } else {
                        x.lo
                    })
                };
                let p = [0, 1, 2].map(|i| [pick(i, 0), pick(i, 1)]);
                assert_eq!(
                    exact_orient(p),
                    sign,
                    "round {round}, corner {corner}: {iv:?}"
                );
            }
            let centre = [0, 1, 2].map(|i| [rat(pts[i][0]), rat(pts[i][1])]);
            assert_eq!(exact_orient(centre), sign, "round {round}");
            // the interval method agrees wherever it decides
            if let Some(s2) = orient2d_intervals(iv) {
                assert_eq!(s2, sign);
            }
        }
        assert!(
            decided > total / 5 && decided < total,
            "{decided} of {total}"
        );
    }
}
