//! The probe scalar: certified binary64 enclosures alone, for the filtered
//! kernel's first pass.
//!
//! A [`Probe`] is a centre `c` and a radius `r` with the exact value within
//! `r` of `c`. It has no expression DAG: it is `Copy`, allocates nothing, and
//! cannot fall back to exact arithmetic. A sign, comparison or equality that
//! the enclosures decide is the exact answer; one they cannot decide is
//! *reported* (a per-thread count read by [`certified`]) and answered by the
//! centres, as the f64 kernel would. Orientations of binary64 points are
//! always decided exactly (Shewchuk's static filter, then his adaptive
//! predicate). Coordinates of central projections fixed by binary64 inputs
//! carry a tag, so that the exact ties between images of box vertices are
//! decided too (see [`Probe::project`]).
//!
//! So a computation run inside [`certified`] that reports no undecided
//! decision took every branch exactly as the exact kernel would: it built
//! the same combinatorial result, and every number in it encloses the exact
//! one. The shadow pipeline uses this to run each pair of the filtered
//! kernel in probes first and to keep the exact values for later
//! ([`Deferred`]): they are recomputed, by the whole filtered kernel, only
//! when a predicate or a caller asks for them (`crate::shadow::two_pass`).

use super::interval::{
    all_robust_safe, centred, count_exact, count_interval, down, exact_product, orient2d_centred,
    orient2d_intervals, orient2d_points, orient3d_adaptive, orient3d_enclosed, orient3d_static,
    two_sum_err, up, Interval, ETA, U,
};
use super::{Point2, Point3, Rational, Scalar, Sign};
use std::cell::{Cell, RefCell};
use std::cmp::Ordering;
use std::ops::{Add, Div, Mul, Neg, Sub};
use std::sync::OnceLock;

thread_local! {
    static UNDECIDED: Cell<u64> = const { Cell::new(0) };
    /// Nesting depth of [`certified`] calls.
    static DEPTH: Cell<u32> = const { Cell::new(0) };
    /// Keys of tagged projected coordinates (see [`Probe::project`]): a
    /// generation, advanced by each outermost [`certified`] call, and one
    /// key per projection with tagged coordinates: the bits of `n`, `o`,
    /// `q`, `x`, `n . q` and `n . x`. The tag of coordinate `i` is `generation << 22
    /// | (index + 1) << 2 | i` (the generation's low 30 bits, see [`Probe`]),
    /// so a tag of an earlier generation is never mistaken for a current one.
    static TAGS: RefCell<(u64, Vec<[u64; KEY]>)> = const { RefCell::new((0, Vec::new())) };
}

fn undecided() {
    UNDECIDED.with(|c| c.set(c.get() + 1));
}

/// Runs `f` on this thread and tells whether every decision that [`Probe`]
/// values took inside it was certain (decided by the intervals or exactly).
/// Nested calls are counted in the outer one too.
pub fn certified<T>(f: impl FnOnce() -> T) -> (T, bool) {
    /// Leaves the nesting level, also when `f` unwinds.
    struct Depth;
    impl Drop for Depth {
        fn drop(&mut self) {
            DEPTH.with(|d| d.set(d.get().saturating_sub(1)));
        }
    }
    /// Adds the outer count back, also when `f` unwinds.
    struct Restore(u64);
    impl Drop for Restore {
        fn drop(&mut self) {
            UNDECIDED.with(|c| c.set(self.0 + c.get()));
        }
    }
    let restore = Restore(UNDECIDED.with(|c| c.replace(0)));
    let outermost = DEPTH.with(|d| d.replace(d.get() + 1)) == 0;
    if outermost {
        // the keys of earlier runs are forgotten, their tags are not reused
        TAGS.with(|t| {
            let mut t = t.borrow_mut();
            t.0 += 1;
            t.1.clear();
        });
    }
    let depth = Depth;
    let out = f();
    drop(depth);
    let inner = UNDECIDED.with(|c| c.get());
    drop(restore);
    (out, inner == 0)
}

/// A certified binary64 enclosure of an exact value, without an exact
/// fallback (see the module documentation), in centre-radius form: the
/// exact value `x` satisfies `|x - c| <= r`.
///
/// `r == 0` exactly when the value is known to be the binary64 number `c`
/// (then operations keep it exact where they can: a sum's rounding error is
/// known exactly by TwoSum, a product is exact when the significands have at
/// most 53 bits between them). A non-finite `c` or `r` means "unknown": every
/// comparison with it fails, so nothing is decided on it.
///
/// Centre-radius arithmetic needs no branch on the signs of bounds (interval
/// products do), which is why the probe uses it; bounds are first-order
/// error analysis, each rounding in computing `r` covered by a factor
/// `1 + k u` (`u = 2^-53`) and a subnormal allowance (`ETA`, see
/// `super::interval`).
///
/// A probe is two binary64 numbers (16 bytes: the size matters, since the
/// algorithms copy points of them around). The radius field `rt` also
/// carries the tag of a projected coordinate (see [`Probe::project`]): a
/// tagged value has the sign bit of `rt` set and the tag in its 52 fraction
/// bits, so its radius `|rt|` is the power of two at or above the computed
/// radius, times `1 + tag / 2^52`: at most four times the computed radius.
/// Only inexact values are tagged (`rt != 0`), and every operation returns
/// an untagged value.
#[derive(Clone, Copy, Debug)]
pub struct Probe {
    c: f64,
    rt: f64,
}

/// The sign bit of a binary64 number.
const SIGN_BIT: u64 = 1 << 63;
/// The fraction bits of a binary64 number.
const FRACTION: u64 = (1 << 52) - 1;

impl Probe {
    /// The enclosure `[lo, hi]` (the whole line when a bound is not finite).
    pub fn new(lo: f64, hi: f64) -> Probe {
        Probe::of_interval(Interval::new(lo, hi))
    }

    /// The centre-radius form of an interval (exact for a point).
    pub(super) fn of_interval(x: Interval) -> Probe {
        if x.is_point() {
            Probe::of(x.lo, 0.0)
        } else {
            let (c, r) = centred(x);
            Probe::of(c, r)
        }
    }

    #[inline(always)]
    fn of(c: f64, r: f64) -> Probe {
        Probe { c, rt: r }
    }

    /// The radius.
    #[inline(always)]
    fn r(self) -> f64 {
        self.rt.abs()
    }

    /// The tag (`0` for none). Only a finite negative `rt` carries one: a
    /// NaN radius (from an unknown value) may have its sign bit set too.
    #[inline(always)]
    fn tag(self) -> u64 {
        let bits = self.rt.to_bits();
        if bits & SIGN_BIT == 0 || !self.rt.is_finite() {
            0
        } else {
            bits & FRACTION
        }
    }

    /// The value with tag `tag` (a nonzero 52-bit number), if it is inexact
    /// and its radius leaves room (see [`Probe`]); else the value itself.
    fn tagged(self, tag: u64) -> Probe {
        let bits = self.rt.to_bits();
        // the power of two at or above r: its biased exponent
        let exp = (bits >> 52) + u64::from(bits & FRACTION != 0);
        if self.rt == 0.0 || tag == 0 || tag > FRACTION || exp >= 0x7ff || bits & SIGN_BIT != 0 {
            return self;
        }
        let exp = exp.max(1);
        Probe {
            c: self.c,
            rt: f64::from_bits(SIGN_BIT | exp << 52 | tag),
        }
    }

    /// Whether the values are tagged with the same key (then they are
    /// exactly equal; see [`Probe::project`]).
    fn tied(&self, o: &Probe) -> bool {
        let (ta, tb) = (self.tag(), o.tag());
        if ta == 0 || tb == 0 {
            return false;
        }
        if ta == tb {
            return true;
        }
        // the same coordinate of two projections whose keys agree on what
        // fixes it (see `Probe::project`)
        let i = (ta & 3) as usize;
        if i != (tb & 3) as usize || i > 2 {
            return false;
        }
        TAGS.with(|t| {
            let t = t.borrow();
            let key = |tag: u64| {
                let index = ((tag >> 2) & INDEX) as usize;
                (tag >> 22 == t.0 & GENERATION && index > 0)
                    .then(|| t.1.get(index - 1))
                    .flatten()
            };
            let same = |a: &[u64; KEY], b: &[u64; KEY]| {
                // the plane, q_i and x_i; then either n . q and n . x (known
                // exactly), or q_j and x_j wherever n_j is not zero
                let dots = a[10] != INEXACT && a[11] != INEXACT && a[10..] == b[10..];
                a[..4] == b[..4]
                    && a[4 + i] == b[4 + i]
                    && a[7 + i] == b[7 + i]
                    && (dots
                        || (0..3)
                            .all(|j| a[j] == 0 || (a[4 + j] == b[4 + j] && a[7 + j] == b[7 + j])))
            };
            matches!((key(ta), key(tb)), (Some(a), Some(b)) if same(a, b))
        })
    }

    /// An interval enclosing the value (a point for a point).
    pub(super) fn to_interval(self) -> Interval {
        if self.rt == 0.0 {
            Interval::point(self.c)
        } else {
            let r = self.r();
            Interval::new(down(self.c - r), up(self.c + r))
        }
    }

    /// The bounds `(lo, hi)` of an interval that encloses the value (both
    /// finite, or the whole line).
    pub fn interval(&self) -> (f64, f64) {
        let x = self.to_interval();
        (x.lo, x.hi)
    }

    /// Whether the value is the binary64 number `c` exactly.
    pub fn is_point(&self) -> bool {
        self.rt == 0.0
    }

    /// The sign of every value within the enclosure, if it is the same.
    #[inline(always)]
    fn certain_sign(self) -> Option<Sign> {
        let r = self.r();
        if self.c > r {
            Some(Sign::Positive)
        } else if -self.c > r {
            Some(Sign::Negative)
        } else if self.c == 0.0 && r == 0.0 {
            Some(Sign::Zero)
        } else {
            None
        }
    }

    /// The answer when nothing can be decided: the centre's.
    fn guess(self) -> f64 {
        self.c
    }
}

/// One plane's orientation test against many points, in probes: the
/// normal `(b - a) x (c - a)` is computed once, so each point costs a
/// difference and a dot product instead of a whole [`Probe::orient3d`]
/// (for the O(V F) scans of validation).
#[derive(Clone, Copy, Debug)]
pub(crate) struct ProbePlane {
    a: [Probe; 3],
    n: [Probe; 3],
}

impl ProbePlane {
    /// The plane through `a`, `b`, `c` (in that order).
    pub(crate) fn through(a: &Point3<Probe>, b: &Point3<Probe>, c: &Point3<Probe>) -> ProbePlane {
        let n = b.sub(a).cross(&c.sub(a));
        ProbePlane {
            a: [a.x, a.y, a.z],
            n: [n.x, n.y, n.z],
        }
    }

    /// `orient3d(a, b, c, p)` when the enclosures decide it (then it is the
    /// exact sign), `None` otherwise. Counts nothing: an undecided point is
    /// for [`Probe::orient3d`], which decides or reports it.
    #[inline]
    pub(crate) fn side(&self, p: &Point3<Probe>) -> Option<Sign> {
        let w = [p.x - self.a[0], p.y - self.a[1], p.z - self.a[2]];
        Probe::dot3([&self.n[0], &self.n[1], &self.n[2]], [&w[0], &w[1], &w[2]]).certain_sign()
    }
}

impl PartialEq for Probe {
    fn eq(&self, o: &Probe) -> bool {
        if self.rt == 0.0 && o.rt == 0.0 {
            count_interval();
            return self.c == o.c;
        }
        match (*self - *o).certain_sign() {
            Some(Sign::Positive | Sign::Negative) => {
                count_interval();
                false
            }
            _ if self.tied(o) => {
                count_interval();
                true
            }
            _ => {
                undecided();
                self.guess() == o.guess()
            }
        }
    }
}

impl Add for Probe {
    type Output = Probe;
    #[inline(always)]
    fn add(self, o: Probe) -> Probe {
        let c = self.c + o.c;
        let r = self.r() + o.r();
        if r == 0.0 {
            // two points: the rounding error of the sum, exactly (TwoSum;
            // NaN on overflow), so an exact sum stays a point
            return Probe::of(c, two_sum_err(self.c, o.c, c).abs());
        }
        // the rounded sum is within u |c| of the exact sum of the centres
        // (sums do not underflow); the factor covers rounding `r`
        Probe::of(c, (r + U * c.abs()) * (1.0 + 4.0 * U))
    }
}

impl Sub for Probe {
    type Output = Probe;
    #[inline(always)]
    fn sub(self, o: Probe) -> Probe {
        self + (-o)
    }
}

impl Mul for Probe {
    type Output = Probe;
    #[inline(always)]
    fn mul(self, o: Probe) -> Probe {
        let c = self.c * o.c;
        let zero = |v: &Probe| v.c == 0.0 && v.rt == 0.0;
        if (self.rt == 0.0 && o.rt == 0.0 && exact_product(self.c, o.c, c))
            || zero(&self)
            || zero(&o)
        {
            return Probe::of(c + 0.0, 0.0);
        }
        // |x y - c| <= |a| r_b + |b| r_a + r_a r_b + (rounding of c)
        let (ra, rb) = (self.r(), o.r());
        let r = self.c.abs() * rb + o.c.abs() * ra + ra * rb + U * c.abs();
        Probe::of(c, r * (1.0 + 8.0 * U) + ETA)
    }
}

impl Div for Probe {
    type Output = Probe;
    /// For `x` within `r_a` of `a` and `y` within `r_b` of `b`, `|b| > r_b`:
    /// `x / y - a / b = ((x - a) b - a (y - b)) / (y b)`, so
    /// `|x / y - a / b| <= (r_a |b| + |a| r_b) / ((|b| - r_b) |b|)`; the
    /// rounded quotient adds at most `u |q|`. The denominator is rounded
    /// down (each step by a factor `1 - 2u`), the rest up; a denominator
    /// that is not safely positive and normal gives "unknown".
    #[inline(always)]
    fn div(self, o: Probe) -> Probe {
        let q = self.c / o.c;
        if self.rt == 0.0 && o.rt == 0.0 {
            let p = q * o.c;
            if q.is_finite() && exact_product(q, o.c, p) && p == self.c {
                return Probe::of(q, 0.0);
            }
        }
        let (b, ra, rb) = (o.c.abs(), self.r(), o.r());
        let low = ((b - rb) * (1.0 - 2.0 * U)) * b * (1.0 - 2.0 * U);
        let num = (ra * b + self.c.abs() * rb) * (1.0 + 4.0 * U) + ETA;
        let r = (num / low + U * q.abs()) * (1.0 + 4.0 * U) + ETA;
        // not safely away from zero (or not finite): unknown
        let r = if low >= TINY && q.is_finite() {
            r
        } else {
            f64::INFINITY
        };
        Probe::of(q, r)
    }
}

/// The distance of the product of any values of `a` and `b` to the exact
/// product of their centres, `|a_c| r_b + |b_c| r_a + r_a r_b`, rounded to
/// nearest (see [`fused_error`]).
#[inline(always)]
fn product_error(a: &Probe, b: &Probe) -> f64 {
    let (ra, rb) = (a.r(), b.r());
    a.c.abs() * rb + b.c.abs() * ra + ra * rb
}

/// The radius of a fused operation (a short sum of products of centres,
/// each rounded): `e`, the propagated radii (sums of [`product_error`]), plus
/// `u m`, where `m` bounds the magnitudes the roundings of the products and
/// the sums act on (each rounding adds at most `u` times its result, or
/// `2^-1075` when a product underflows). The bound is computed in
/// round-to-nearest on non-negative terms, fewer than 16 operations each
/// rounding down by at most a factor `1 - u`; the factor `1 + 32u` and
/// `4 ETA` cover them and any underflow. NaN or infinite terms give a
/// radius that decides nothing.
#[inline(always)]
fn fused_error(e: f64, m: f64) -> f64 {
    (e + U * m) * (1.0 + 32.0 * U) + 4.0 * ETA
}

/// `2^-1000`: a denominator bound below it may have lost its relative
/// accuracy to underflow.
const TINY: f64 = 9.332636185032189e-302;

impl Neg for Probe {
    type Output = Probe;
    #[inline(always)]
    fn neg(self) -> Probe {
        Probe::of(-self.c, self.r())
    }
}

impl Scalar for Probe {
    const EXACT: bool = false;
    const NAME: &'static str = "probe";

    own_probe!();

    fn zero() -> Self {
        Probe::of(0.0, 0.0)
    }

    fn one() -> Self {
        Probe::of(1.0, 0.0)
    }

    fn from_rational(q: &Rational) -> Self {
        Probe::of_interval(Interval::of_rational(q))
    }

    /// The centre (the value itself for a point).
    fn to_f64(&self) -> f64 {
        self.guess()
    }

    /// The centre's value (not exact: a probe has no exact value).
    fn to_rational(&self) -> Option<Rational> {
        Rational::from_float(self.guess())
    }

    fn sign(&self) -> Sign {
        if let Some(s) = self.certain_sign() {
            count_interval();
            return s;
        }
        undecided();
        Sign::of_f64(self.guess())
    }

    /// Fused for inexact operands (see [`fused_error`]); operations one by
    /// one when all four are points, which keeps exact results points.
    fn det2(a: &Self, b: &Self, c: &Self, d: &Self) -> Self {
        if a.rt == 0.0 && b.rt == 0.0 && c.rt == 0.0 && d.rt == 0.0 {
            return *a * *d - *b * *c;
        }
        let (p1, p2) = (a.c * d.c, b.c * c.c);
        let v = p1 - p2;
        let e = product_error(a, d) + product_error(b, c);
        Probe::of(v, fused_error(e, p1.abs() + p2.abs() + v.abs()))
    }

    /// Fused for inexact operands, as [`Probe::det2`].
    fn dot3(a: [&Self; 3], b: [&Self; 3]) -> Self {
        let p = [a[0].c * b[0].c, a[1].c * b[1].c, a[2].c * b[2].c];
        if a.iter().chain(&b).all(|v| v.rt == 0.0) {
            let exact = |i: usize| exact_product(a[i].c, b[i].c, p[i]);
            if exact(0) & exact(1) & exact(2) {
                // Exact products: TwoSum gives the sums' errors exactly, so
                // the value is s + e1 + e2 (NaN errors on overflow), a
                // point when both are zero.
                let s1 = p[0] + p[1];
                let e1 = two_sum_err(p[0], p[1], s1);
                let s = s1 + p[2];
                let e2 = two_sum_err(s1, p[2], s);
                return Probe::of(s, (e1.abs() + e2.abs()) * (1.0 + 2.0 * U));
            }
            // a rounded product: the fused bound below (with no propagated
            // radius) encloses it as well as the separate operations would
        }
        let v = (p[0] + p[1]) + p[2];
        let e = product_error(a[0], b[0]) + product_error(a[1], b[1]) + product_error(a[2], b[2]);
        // the products and the two sums: at most 3.01 u sum |p_i| (the
        // sums' rounding is below u (1 + u) (|p_0| + |p_1|) + u sum |p_i|)
        let m = p[0].abs() + p[1].abs() + p[2].abs();
        Probe::of(v, fused_error(e, 4.0 * m))
    }

    /// Fused for inexact operands, as [`Probe::det2`].
    fn mul_add(a: &Self, b: &Self, c: &Self) -> Self {
        if a.rt == 0.0 && b.rt == 0.0 && c.rt == 0.0 {
            return *a + *b * *c;
        }
        let p = b.c * c.c;
        let v = a.c + p;
        let e = a.r() + product_error(b, c);
        Probe::of(v, fused_error(e, p.abs() + v.abs()))
    }

    fn apart(&self, other: &Self) -> bool {
        matches!(
            (*self - *other).certain_sign(),
            Some(Sign::Positive | Sign::Negative)
        )
    }

    /// Central projection by the plain formula. A coordinate `i` whose
    /// value is fixed by binary64 inputs gets a tag: with `t = (o - n . q) /
    /// (n . x - n . q)`, coordinate `i` is `q_i + t (x_i - q_i)`, so it is
    /// fixed by `n`, `o`, `q_i`, `x_i` and either `n . q` and `n . x` or the
    /// coordinates `q_j`, `x_j` for which `n_j` is not zero; when `n`, `o`,
    /// `q` and `x` are binary64 points, the tag names their bits (and those
    /// of the two dot products when binary64 gives them exactly), and two
    /// tags whose keys agree on those words decide a tie. Images of box vertices that share a
    /// coordinate and a height tie like this on a receiver of axis-aligned
    /// normal, also when seen from the two ends of a light parallel to an
    /// axis (the same `q_i` and `q_j`).
    fn project(
        plane: &super::constructions::Plane<Self>,
        q: &Point3<Self>,
        x: &Point3<Self>,
    ) -> Option<Point3<Self>> {
        let mut p = super::constructions::projection_formula(plane, q, x)?;
        let n = &plane.normal;
        let fixed = [n.x, n.y, n.z, plane.offset, q.x, q.y, q.z];
        // the coordinates worth a tag: inexact, from a binary64 x_i
        let wanted = [0, 1, 2].map(|i| p.coord(i).rt != 0.0 && x.coord(i).rt == 0.0);
        let points = |vs: &[&Probe]| vs.iter().all(|v| v.rt == 0.0);
        if wanted.contains(&true)
            && fixed.iter().all(|v| v.rt == 0.0)
            && points(&[&x.x, &x.y, &x.z])
        {
            let mut key = [0u64; KEY];
            for (k, v) in key.iter_mut().zip(fixed.iter().chain([&x.x, &x.y, &x.z])) {
                *k = (v.c + 0.0).to_bits();
            }
            // n . q and n . x where binary64 gives them exactly
            let dot = |v: &Point3<Probe>| {
                let d = Probe::dot3([&n.x, &n.y, &n.z], [&v.x, &v.y, &v.z]);
                if d.rt == 0.0 {
                    (d.c + 0.0).to_bits()
                } else {
                    INEXACT
                }
            };
            key[10] = dot(q);
            key[11] = dot(x);
            let base = tag_of(key);
            for (i, coord) in [&mut p.x, &mut p.y, &mut p.z].into_iter().enumerate() {
                if wanted[i] {
                    *coord = coord.tagged(base | i as u64);
                }
            }
        }
        Some(p)
    }

    fn cmp_to(&self, other: &Self) -> Ordering {
        if self.rt == 0.0 && other.rt == 0.0 {
            if let Some(o) = self.c.partial_cmp(&other.c) {
                count_interval();
                return o;
            }
        }
        if let Some(s) = (*self - *other).certain_sign() {
            count_interval();
            return s.as_ordering();
        }
        if self.tied(other) {
            count_interval();
            return Ordering::Equal;
        }
        undecided();
        self.guess()
            .partial_cmp(&other.guess())
            .unwrap_or(Ordering::Equal)
    }

    /// The centre-radius filter first (for binary64 points its bound is
    /// about Shewchuk's static one); if it cannot decide, binary64 points in
    /// the safe range go to Shewchuk's adaptive predicate, others to interval
    /// arithmetic.
    fn orient2d(a: &Point2<Self>, b: &Point2<Self>, c: &Point2<Self>) -> Sign {
        let pts = [a, b, c];
        if let Some(s) = orient2d_centred(pts.map(|q| [(q.x.c, q.x.r()), (q.y.c, q.y.r())])) {
            count_interval();
            return s;
        }
        let radii = pts
            .iter()
            .fold(0, |bits, q| bits | q.x.rt.to_bits() | q.y.rt.to_bits());
        let centres = pts.map(|q| [q.x.c, q.y.c]);
        // binary64 points (every radius +0) in the safe range
        if radii << 1 == 0 && all_robust_safe(centres.as_flattened()) {
            let (s, by_filter) = orient2d_points(centres);
            if by_filter {
                count_interval();
            } else {
                count_exact();
            }
            return s;
        }
        if let Some(s) = orient2d_intervals(pts.map(|q| [q.x.to_interval(), q.y.to_interval()])) {
            count_interval();
            return s;
        }
        if let Some(s) = orient2d_by_ties(a, b, c) {
            count_interval();
            return s;
        }
        undecided();
        let g = |q: &Point2<Probe>| Point2::new(q.x.guess(), q.y.guess());
        f64::orient2d(&g(a), &g(b), &g(c))
    }

    fn orient3d(a: &Point3<Self>, b: &Point3<Self>, c: &Point3<Self>, d: &Point3<Self>) -> Sign {
        let pts = [a, b, c, d];
        let coords = |q: &Point3<Probe>| [q.x, q.y, q.z];
        let radii = pts.iter().fold(0, |bits, q| {
            bits | q.x.rt.to_bits() | q.y.rt.to_bits() | q.z.rt.to_bits()
        });
        let centres = pts.map(|q| coords(q).map(|v| v.c));
        // binary64 points (every radius +0): the static filter (valid for
        // any finite points), then, in the safe range, the adaptive
        // predicate
        if radii << 1 == 0 {
            let [p0, p1, p2, p3] = centres;
            if let Some(s) = orient3d_static(p0, p1, p2, p3) {
                count_interval();
                return s;
            }
            if all_robust_safe(centres.as_flattened()) {
                count_exact();
                return orient3d_adaptive(centres);
            }
        }
        // ((b - a) x (c - a)) . (d - a) in centre-radius arithmetic, then on
        // intervals (with the power-of-two retry)
        let (u, v, w) = (b.sub(a), c.sub(a), d.sub(a));
        let det = Probe::dot3(
            [&u.x, &u.y, &u.z],
            [
                &(v.y * w.z - v.z * w.y),
                &(v.z * w.x - v.x * w.z),
                &(v.x * w.y - v.y * w.x),
            ],
        );
        let decided = det
            .certain_sign()
            .or_else(|| orient3d_enclosed(pts.map(|q| coords(q).map(|v| v.to_interval()))));
        if let Some(s) = decided {
            count_interval();
            return s;
        }
        undecided();
        let g = |q: &Point3<Probe>| q.map(|v| v.guess());
        f64::orient3d(&g(a), &g(b), &g(c), &g(d))
    }
}

/// The index bits of a tag, above its two coordinate bits (see `TAGS`).
const INDEX: u64 = (1 << 20) - 1;
/// The generation bits of a tag, above its index bits (see `TAGS`).
const GENERATION: u64 = (1 << 30) - 1;

/// A new tag for a projection key, coordinate bits zero (see `TAGS`).
/// The sign of `orient2d(a, b, c)` when two of the points have a coordinate
/// known to be exactly equal (the same binary64 value, or tied projections,
/// see [`Probe::project`]): with that difference zero the determinant
/// `(bx - ax)(cy - ay) - (by - ay)(cx - ax)` is one product of two
/// differences, whose signs are asked of the enclosures and ties (`None`
/// if one of them is not certain). Collinear images of box vertices (three
/// on one line of equal coordinate) are decided this way.
fn orient2d_by_ties(a: &Point2<Probe>, b: &Point2<Probe>, c: &Point2<Probe>) -> Option<Sign> {
    let same = |u: &Probe, v: &Probe| (u.rt == 0.0 && v.rt == 0.0 && u.c == v.c) || u.tied(v);
    // the sign of u - v, when certain
    let diff = |u: &Probe, v: &Probe| -> Option<Sign> {
        if same(u, v) {
            return Some(Sign::Zero);
        }
        (*u - *v).certain_sign()
    };
    let product = |s: Option<Sign>, t: Option<Sign>| Some(s?.times(t?));
    let (ax, ay, bx, by, cx, cy) = (&a.x, &a.y, &b.x, &b.y, &c.x, &c.y);
    if same(ay, by) || same(ax, cx) {
        // the second product is zero
        product(diff(bx, ax), diff(cy, ay))
    } else if same(ay, cy) || same(ax, bx) {
        // the first product is zero
        product(diff(by, ay), diff(cx, ax)).map(Sign::flip)
    } else if same(by, cy) {
        // cy - ay = by - ay: the determinant is (by - ay)(bx - cx)
        product(diff(by, ay), diff(bx, cx))
    } else if same(bx, cx) {
        // cx - ax = bx - ax: the determinant is (bx - ax)(cy - by)
        product(diff(bx, ax), diff(cy, by))
    } else {
        None
    }
}

/// The words of a projection's key: the normal, the offset, `q`, `x`,
/// `n . q` and `n . x` (see [`Probe::project`]).
const KEY: usize = 12;

/// A key's word for a dot product that binary64 does not give exactly.
const INEXACT: u64 = u64::MAX;

fn tag_of(key: [u64; KEY]) -> u64 {
    TAGS.with(|t| {
        let mut t = t.borrow_mut();
        if t.1.len() >= INDEX as usize {
            // (only outside `certified`): a new generation, old tags void
            t.0 += 1;
            t.1.clear();
        }
        t.1.push(key);
        (t.0 & GENERATION) << 22 | (t.1.len() as u64) << 2
    })
}

/// Exact values computed later, all at once, on first demand: the values of
/// a certified first pass, recomputed by the kernel that needs them exactly
/// (see [`Scalar::from_probe`]).
pub struct Deferred<N> {
    compute: Box<dyn Fn() -> Vec<N> + Send + Sync>,
    values: OnceLock<Vec<N>>,
}

impl<N> Deferred<N> {
    /// Values that `compute` will produce, in the order of their indices.
    pub fn new(compute: impl Fn() -> Vec<N> + Send + Sync + 'static) -> Deferred<N> {
        Deferred {
            compute: Box::new(compute),
            values: OnceLock::new(),
        }
    }

    /// Value `index`, computing all of them on the first call (`None` if
    /// the computation gave fewer values).
    pub fn get(&self, index: usize) -> Option<&N> {
        self.values.get_or_init(|| (self.compute)()).get(index)
    }

    /// Whether the values have been computed.
    pub fn is_computed(&self) -> bool {
        self.values.get().is_some()
    }
}

impl<N> std::fmt::Debug for Deferred<N> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Deferred")
            .field("computed", &self.is_computed())
            .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_bigint::BigInt;

    fn r(n: i64, d: i64) -> Rational {
        Rational::new(BigInt::from(n), BigInt::from(d))
    }

    fn contains(p: Probe, q: &Rational) -> bool {
        let (lo, hi) = p.interval();
        let lo_ok = Rational::from_float(lo).is_none_or(|l| l <= *q) || lo == f64::NEG_INFINITY;
        let hi_ok = Rational::from_float(hi).is_none_or(|h| h >= *q) || hi == f64::INFINITY;
        lo_ok && hi_ok
    }

    /// A small seeded stream of rationals with assorted denominators.
    fn rationals(seed: u64, n: usize) -> Vec<Rational> {
        let mut rng = crate::rng::SplitMix64(seed);
        (0..n)
            .map(|_| {
                let s = rng.next_u64();
                let num = (s % 20001) as i64 - 10000;
                let den = [1, 3, 10, 64, 1000, 7919][(s >> 40) as usize % 6];
                r(num, den)
            })
            .collect()
    }

    /// `ProbePlane::side`, when it decides, is the exact orientation; it
    /// decides the clear cases, and leaves the points on the plane, or
    /// closer to it than the enclosures resolve, undecided (binary64
    /// points and points binary64 cannot hold, such as thirds).
    #[test]
    fn probe_plane_sides_are_exact_orientations() {
        use crate::kernel::orient3d;
        let qs = rationals(0x2545f4914f6cdd1d, 3000);
        let point = |k: usize| Point3::new(qs[k].clone(), qs[k + 1].clone(), qs[k + 2].clone());
        let (mut decided, mut undecided, mut on_plane) = (0, 0, 0);
        for t in 0..150 {
            let [a, b, c] = [0, 3, 6].map(|o| point(18 * t + o));
            let plane = ProbePlane::through(
                &a.map(Probe::from_rational),
                &b.map(Probe::from_rational),
                &c.map(Probe::from_rational),
            );
            let lerp = |p: &Point3<Rational>, q: &Point3<Rational>, w: &Rational| {
                p.add(&q.sub(p).scale(w))
            };
            // a free point, a point of the plane (exactly), and one just off it
            let w = r(1, 3);
            let on = lerp(&lerp(&a, &b, &w), &c, &r(2, 7));
            let near = on.add(&Point3::new(r(0, 1), r(0, 1), r(1, 1 << 40)));
            for p in [point(18 * t + 9), on, near] {
                let exact = orient3d(&a, &b, &c, &p);
                if exact == Sign::Zero {
                    on_plane += 1;
                }
                match plane.side(&p.map(Probe::from_rational)) {
                    Some(s) => {
                        assert_eq!(s, exact, "{a:?} {b:?} {c:?} {p:?}");
                        decided += 1;
                    }
                    None => undecided += 1,
                }
            }
        }
        assert!(
            decided > 150 && undecided > 100 && on_plane >= 150,
            "{decided} {undecided} {on_plane}"
        );
    }

    #[test]
    fn tags_widen_the_radius_only_and_do_not_survive_operations() {
        for (i, q) in rationals(0x5851f42d4c957f2d, 200).iter().enumerate() {
            let p = Probe::from_rational(q) * Probe::from_rational(&r(1, 3));
            let tag = 1 + (i as u64 * 0x9e37_79b9) % FRACTION;
            let t = p.tagged(tag);
            let exact = q * r(1, 3);
            if p.is_point() {
                // exact values are never tagged
                assert_eq!(t.tag(), 0);
                continue;
            }
            assert_eq!(t.tag(), tag);
            assert_eq!(t.c, p.c);
            // the tagged radius is at least the computed one, at most 4 times it
            assert!(t.r() >= p.r() && t.r() <= 4.0 * p.r(), "{:?} {:?}", p, t);
            assert!(contains(t, &exact));
            // every operation gives an untagged value (so -t is not "tied" to t)
            for v in [
                -t,
                t + Probe::zero(),
                t * Probe::one(),
                t - t,
                t / Probe::one(),
            ] {
                assert_eq!(v.tag(), 0);
            }
            assert!(contains(-t, &-exact.clone()));
            assert!(contains(t + t, &(&exact + &exact)));
            // a tag that does not fit is not set
            assert_eq!(p.tagged(FRACTION + 1).tag(), 0);
        }
        // Unknown values: a radius that is NaN with the sign bit set (x86's
        // default NaN, from inf * 0) is no tag, and two such values are not
        // tied.
        let huge = Probe::from_rational(&r(1, 1)) / Probe::new(0.0, 1e-300);
        let unknown = huge * Probe::zero() + huge * Probe::one();
        let nan = Probe {
            c: f64::NAN,
            rt: -f64::NAN,
        };
        for u in [unknown, nan] {
            assert!(u.r().is_nan() || u.r().is_infinite(), "{u:?}");
            assert_eq!(u.tag(), 0);
            assert!(!u.tied(&u));
        }
    }

    #[test]
    fn fused_operations_enclose_chains_and_cancellations() {
        // Inexact operands of several widths (quotients, then results of
        // results), in nearly cancelling combinations: every enclosure must
        // hold the exact value.
        let v = rationals(0x7f4a7c159e3779b9, 600);
        let three = r(3, 1);
        for w in v.chunks(3) {
            let [a, b, c] = [&w[0], &w[1], &w[2]];
            let p = |q: &Rational| Probe::from_rational(q) / Probe::from_rational(&three);
            let (ea, eb, ec) = (a / &three, b / &three, c / &three);
            // a d - b c with d chosen so that the determinant nearly cancels
            let d = &eb * &ec / &ea.clone().max(r(1, 7)) + r(1, 1 << 40);
            let pd = Probe::from_rational(&d);
            let det = Probe::det2(&p(a), &p(b), &p(c), &pd);
            let edet = &ea * &d - &eb * &ec;
            assert!(contains(det, &edet), "{det:?} {edet}");
            let dot = Probe::dot3([&det, &p(b), &p(c)], [&p(a), &det, &pd]);
            let edot = &edet * &ea + &eb * &edet + &ec * &d;
            assert!(contains(dot, &edot), "{dot:?} {edot}");
            let fma = Probe::mul_add(&dot, &det, &-p(c));
            assert!(contains(fma, &(&edot - &edet * &ec)));
            let again = Probe::det2(&fma, &dot, &det, &p(a));
            assert!(contains(
                again,
                &((&edot - &edet * &ec) * &ea - &edot * &edet)
            ));
        }
        // Two products of exact operands that round and cancel, beside one
        // inexact operand of tiny radius: (2^27 + k)^2 - (2^27 + k - 1)(2^27
        // + k + 1) = 1, yet both products round (k odd) to values 1 apart
        // or equal, so only the rounding term of the radius covers the sum.
        for k in (1..200).step_by(2) {
            let (x, y) = ((1 << 27) + k, r(1, 3 + 2 * (k % 5)) * r(1, 1 << 20));
            let [pa, pb, pc] = [x, -(x - 1), x + 1].map(|v| Probe::from_rational(&r(v, 1)));
            let (px, one) = (Probe::from_rational(&y), Probe::one());
            let dot = Probe::dot3([&pa, &pb, &px], [&pa, &pc, &one]);
            assert!(contains(dot, &(r(1, 1) + &y)), "{dot:?}");
        }
        // Exact products whose sums round, also with cancellation: the
        // errors of the sums are kept (2^60 + 1 rounds to 2^60; then
        // 2^60 - 2^60 leaves only that error).
        let big = Probe::from_rational(&r(1 << 60, 1));
        let (one, zero) = (Probe::one(), Probe::zero());
        let sum = Probe::dot3([&big, &one, &zero], [&one, &one, &one]);
        assert!(!sum.is_point() && contains(sum, &r((1 << 60) + 1, 1)));
        let back = Probe::dot3([&big, &one, &-big], [&one, &one, &one]);
        assert!(!back.is_point() && contains(back, &r(1, 1)), "{back:?}");
        let exact = Probe::dot3([&big, &one, &-big], [&one, &zero, &one]);
        assert!(exact.is_point() && exact.c == 0.0);
        // Exact operands whose products round, beside one inexact operand:
        // the results are enclosed.
        for k in (1..200).step_by(2) {
            let big = r((1 << 27) + k, 1);
            let third = r(1, 3 + 2 * (k % 5));
            let (pb, pt) = (Probe::from_rational(&big), Probe::from_rational(&third));
            assert!(!pt.is_point());
            let det = Probe::det2(&pt, &pb, &pb, &pt);
            assert!(contains(det, &(&third * &third - &big * &big)));
            let dot = Probe::dot3([&pb, &pb, &pt], [&pb, &pb, &pt]);
            assert!(contains(dot, &(&big * &big * r(2, 1) + &third * &third)));
            let fma = Probe::mul_add(&pt, &pb, &pb);
            assert!(contains(fma, &(&third + &big * &big)));
        }
    }

    #[test]
    fn operations_enclose_the_exact_results() {
        let v = rationals(0x2545f4914f6cdd1d, 400);
        for w in v.chunks(4) {
            let [a, b, c, d] = [&w[0], &w[1], &w[2], &w[3]];
            let p = |q: &Rational| Probe::from_rational(q);
            assert!(contains(p(a) + p(b), &(a + b)));
            assert!(contains(p(a) - p(b), &(a - b)));
            assert!(contains(p(a) * p(b), &(a * b)));
            if *b != Rational::from_integer(0.into()) {
                assert!(contains(p(a) / p(b), &(a / b)));
            }
            let det = Probe::det2(&p(a), &p(b), &p(c), &p(d));
            assert!(contains(det, &(a * d - b * c)));
            let dot = Probe::dot3([&p(a), &p(b), &p(c)], [&p(d), &p(a), &p(b)]);
            assert!(contains(dot, &(a * d + b * a + c * b)));
            assert!(contains(Probe::mul_add(&p(a), &p(b), &p(c)), &(a + b * c)));
        }
    }

    #[test]
    fn certain_decisions_are_exact_and_the_others_are_reported() {
        // 1/10 + 2/10 against 3/10: equal, but no interval can show it
        let tenth = |k: i64| Probe::from_rational(&r(k, 10));
        let (cmp, sure) = certified(|| (tenth(1) + tenth(2)).cmp_to(&tenth(3)));
        assert!(!sure, "an overlap must be reported ({cmp:?})");
        let (cmp, sure) = certified(|| (tenth(1) + tenth(2)).cmp_to(&tenth(4)));
        assert!(sure);
        assert_eq!(cmp, Ordering::Less);
        // binary64 points: equal exactly, decided
        let (eq, sure) =
            certified(|| Probe::from_rational(&r(3, 8)) == Probe::from_rational(&r(6, 16)));
        assert!(sure && eq);
        // nesting: the outer call sees the inner report, the inner one too
        let ((inner, _), outer) = certified(|| certified(|| tenth(3) == tenth(1) + tenth(2)));
        assert!(!inner && !outer);
        let (_, after) = certified(|| tenth(1).sign());
        assert!(after, "reports do not leak into later calls");
    }

    #[test]
    fn certified_orientations_match_the_exact_kernel() {
        // Near-collinear chart points built from non-binary64 rationals:
        // the probe decides most, reports the rest, and is never wrong.
        let v = rationals(0x9e3779b97f4a7c15, 600);
        let (mut decided, mut reported) = (0, 0);
        for w in v.chunks(6) {
            let a = Point2::new(w[0].clone(), w[1].clone());
            let b = Point2::new(w[2].clone(), w[3].clone());
            // c on the line a b, nudged by a tiny multiple of w[4]
            let t = &w[5] / r(997, 1);
            let nudge = &w[4] / r(1 << 40, 1);
            let c = Point2::new(&a.x + (&b.x - &a.x) * &t, &a.y + (&b.y - &a.y) * &t + nudge);
            let want = Rational::orient2d(&a, &b, &c);
            let p = |q: &Point2<Rational>| {
                Point2::new(Probe::from_rational(&q.x), Probe::from_rational(&q.y))
            };
            let (got, sure) = certified(|| Probe::orient2d(&p(&a), &p(&b), &p(&c)));
            if sure {
                decided += 1;
                assert_eq!(got, want);
            } else {
                reported += 1;
            }
            let lift = |q: &Point2<Rational>, z: &Rational| {
                Point3::new(q.x.clone(), q.y.clone(), z.clone())
            };
            let z = r(0, 1);
            let (a3, b3, c3) = (lift(&a, &z), lift(&b, &r(1, 3)), lift(&c, &z));
            let d3 = lift(&c, &r(2, 7));
            let want = Rational::orient3d(&a3, &b3, &c3, &d3);
            let q = |x: &Point3<Rational>| x.map(Probe::from_rational);
            let (got, sure) = certified(|| Probe::orient3d(&q(&a3), &q(&b3), &q(&c3), &q(&d3)));
            if sure {
                assert_eq!(got, want);
            }
        }
        assert!(
            decided > 0 && reported > 0,
            "{decided} decided, {reported} reported"
        );
    }

    #[test]
    fn projection_tags_decide_real_ties_only() {
        use crate::kernel::constructions::{central_projection, Plane};
        // Box-like vertices on a small lattice, projected from lattice light
        // points onto lattice planes: every certified equality of two
        // coordinates must be an exact equality, and the ties of vertices
        // that share a coordinate and a height must be decided.
        let mut next = crate::rng::small_ints(0x9e3779b97f4a7c15);
        let (mut tied, mut decided_ties, mut across_ties, mut masked_ties) = (0, 0, 0, 0);
        let (mut collinear, mut decided_collinear) = (0, 0);
        for _ in 0..300 {
            // (a large normal makes n . x inexact in binary64: the words of
            // q and x decide the ties then)
            let big = next(4) == 0;
            let normal = if big {
                [0, 0, 14400]
            } else {
                [[0, 0, 1], [0, 1, 1], [1, 2, 3]][next(3) as usize]
            };
            let plane = Plane {
                normal: Point3::new(r(normal[0], 1), r(normal[1], 1), r(normal[2], 1)),
                offset: r(next(3) - 1, 1),
            };
            let q = Point3::new(r(next(9) - 4, 2), r(next(9) - 4, 2), r(20 + next(5), 1));
            // the light's other end, one coordinate moved (or none): a tube
            // parallel to an axis
            let mut q2 = q.clone();
            match next(3) {
                0 => q2.x = r(next(9) - 4, 2),
                1 => q2.y = r(next(9) - 4, 2),
                _ => {}
            }
            let xs: Vec<Point3<Rational>> = (0..6)
                .map(|_| {
                    let z = Rational::from_float(5.1 + next(2) as f64).unwrap();
                    Point3::new(r(next(3), 1), r(next(3), 1), z)
                })
                .collect();
            // every vertex seen from both ends
            let pts: Vec<(usize, &Point3<Rational>)> = xs
                .iter()
                .map(|x| (0, x))
                .chain(xs.iter().map(|x| (1, x)))
                .collect();
            let lights = [&q, &q2];
            let exact: Vec<Option<Point3<Rational>>> = pts
                .iter()
                .map(|&(l, x)| central_projection(&plane, lights[l], x))
                .collect();
            // one outer pass, as in the pipeline: tags live as long as it
            let _ = certified(|| {
                let pp = plane.map(Probe::from_rational);
                let pq = lights.map(|q| q.map(Probe::from_rational));
                let probe: Vec<Option<Point3<Probe>>> = pts
                    .iter()
                    .map(|&(l, x)| central_projection(&pp, &pq[l], &x.map(Probe::from_rational)))
                    .collect();
                for i in 0..pts.len() {
                    for j in 0..pts.len() {
                        let (Some(a), Some(b), Some(ea), Some(eb)) =
                            (&probe[i], &probe[j], &exact[i], &exact[j])
                        else {
                            continue;
                        };
                        for k in 0..3 {
                            let (got, sure) = certified(|| a.coord(k).cmp_to(b.coord(k)));
                            let want = ea.coord(k).cmp(eb.coord(k));
                            if sure {
                                assert_eq!(got, want, "{:?} {:?}", pts[i], pts[j]);
                            }
                            if want == Ordering::Equal && i != j {
                                tied += 1;
                                decided_ties += sure as usize;
                                // (inexact on both sides: decided by the keys)
                                let inexact = a.coord(k).rt != 0.0 && b.coord(k).rt != 0.0;
                                if pts[i].0 != pts[j].0 && q != q2 && inexact {
                                    across_ties += sure as usize;
                                }
                                if big && inexact && pts[i].1 != pts[j].1 {
                                    masked_ties += sure as usize;
                                }
                            }
                        }
                    }
                }
                // orientations of the images' (x, y): certified answers are
                // exact, and collinear images on a tied line are decided
                let xy = |p: &Point3<Probe>| Point2::new(p.x, p.y);
                let exy = |p: &Point3<Rational>| Point2::new(p.x.clone(), p.y.clone());
                for i in 0..pts.len() {
                    for j in 0..i {
                        for k in 0..j {
                            let (Some(a), Some(b), Some(c)) = (&probe[i], &probe[j], &probe[k])
                            else {
                                continue;
                            };
                            let (Some(ea), Some(eb), Some(ec)) = (&exact[i], &exact[j], &exact[k])
                            else {
                                continue;
                            };
                            let (got, sure) = certified(|| Probe::orient2d(&xy(a), &xy(b), &xy(c)));
                            let want = Rational::orient2d(&exy(ea), &exy(eb), &exy(ec));
                            if sure {
                                assert_eq!(got, want, "{:?} {:?} {:?}", pts[i], pts[j], pts[k]);
                            }
                            let inexact = [a, b, c].iter().any(|p| p.x.rt != 0.0 || p.y.rt != 0.0);
                            if want == Sign::Zero && inexact {
                                collinear += 1;
                                decided_collinear += sure as usize;
                            }
                        }
                    }
                }
            });
        }
        assert!(
            decided_collinear * 2 > collinear && collinear > 50,
            "{decided_collinear} of {collinear} collinear images decided"
        );
        // (ties of different vertices seen from different ends included)
        assert!(
            tied > 0 && decided_ties * 2 > tied && across_ties > 20 && masked_ties > 20,
            "{decided_ties} of {tied} ties decided, {across_ties} across the ends, \
             {masked_ties} with n . x inexact"
        );
    }

    #[test]
    fn deferred_values_are_computed_once_on_demand() {
        use std::sync::atomic::{AtomicUsize, Ordering as O};
        use std::sync::Arc;
        let calls = Arc::new(AtomicUsize::new(0));
        let c = Arc::clone(&calls);
        let d = Deferred::new(move || {
            c.fetch_add(1, O::SeqCst);
            vec![1.5f64, 2.5]
        });
        assert!(!d.is_computed());
        assert_eq!(d.get(1), Some(&2.5));
        assert_eq!(d.get(0), Some(&1.5));
        assert_eq!(d.get(2), None);
        assert_eq!(calls.load(O::SeqCst), 1);
    }
}
