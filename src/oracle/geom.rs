//! Exact helpers of the oracle: the receiver plane's metric in chart
//! coordinates, segment predicates, winding numbers and certified square
//! roots.
//!
//! Predicates: `orient2d` only; every distance is an exact squared value.

use crate::io::output::sqrt_nearest;
use crate::kernel::constructions::Chart;
#[cfg(test)]
use crate::kernel::orient2d;
use crate::kernel::{next_down, next_up, Fraction, Point2, Point3, Rational, Sign};
use num_traits::{Signed, Zero};

/// A chart point of the exact kernel.
pub(crate) type P2 = Point2<Rational>;

/// A point of the exact kernel in space.
pub(crate) type P3 = Point3<Rational>;

pub(crate) fn rat(n: i64) -> Rational {
    Rational::from_integer(n.into())
}

/// The Euclidean metric of a receiver plane, written in its chart
/// coordinates: the chart is the projection along a coordinate axis, so a
/// chart displacement `(du, dv)` is the plane displacement
/// `du e_u + dv e_v` with `e_u`, `e_v` the lifts of the unit chart vectors.
#[derive(Debug, Clone)]
pub(crate) struct Metric {
    g11: Rational,
    g12: Rational,
    g22: Rational,
    /// `[g11, g12, g22]` as unreduced fractions (see [`Metric::seg_dist2_fr`]).
    fr: [Fraction; 3],
    /// `det G`: the square of the factor from chart area to plane area.
    pub(crate) area_scale_sq: Rational,
}

impl Metric {
    pub(crate) fn of(chart: &Chart<Rational>) -> Metric {
        let o = chart.lift(&P2::new(rat(0), rat(0)));
        let eu = chart.lift(&P2::new(rat(1), rat(0))).sub(&o);
        let ev = chart.lift(&P2::new(rat(0), rat(1))).sub(&o);
        let g11 = eu.dot(&eu);
        let g12 = eu.dot(&ev);
        let g22 = ev.dot(&ev);
        let area_scale_sq = &g11 * &g22 - &g12 * &g12;
        let fr = [
            Fraction::from_rational(&g11),
            Fraction::from_rational(&g12),
            Fraction::from_rational(&g22),
        ];
        Metric {
            g11,
            g12,
            g22,
            fr,
            area_scale_sq,
        }
    }

    /// `[g11, g12, g22]`: the inner product of the chart vectors.
    pub(crate) fn coefficients(&self) -> [&Rational; 3] {
        [&self.g11, &self.g12, &self.g22]
    }

    /// Inner product of two chart displacements, in the plane.
    pub(crate) fn dot(&self, a: &P2, b: &P2) -> Rational {
        &self.g11 * &a.x * &b.x + &self.g12 * (&a.x * &b.y + &a.y * &b.x) + &self.g22 * &a.y * &b.y
    }

    /// Squared plane length of a chart displacement.
    pub(crate) fn norm2(&self, d: &P2) -> Rational {
        self.dot(d, d)
    }

    /// Squared plane distance between two chart points.
    pub(crate) fn dist2(&self, a: &P2, b: &P2) -> Rational {
        self.norm2(&a.sub(b))
    }

    /// `p - a`, `|b - a|^2` and `(p - a) . (b - a)` in the plane's inner
    /// product: what both distances below start from.
    fn along(&self, p: &P2, a: &P2, b: &P2) -> (P2, Rational, Rational) {
        let ab = b.sub(a);
        let ap = p.sub(a);
        let l = self.norm2(&ab);
        let t = self.dot(&ap, &ab);
        (ap, l, t)
    }

    /// Squared plane distance from `p` to the closed segment `a b`.
    pub(crate) fn seg_dist2(&self, p: &P2, a: &P2, b: &P2) -> Rational {
        let (ap, l, t) = self.along(p, a, b);
        if l.is_zero() || !t.is_positive() {
            return self.norm2(&ap);
        }
        if t >= l {
            return self.norm2(&p.sub(b));
        }
        // Pythagoras in the plane's inner product.
        self.norm2(&ap) - &t * &t / l
    }

    /// [`Metric::seg_dist2`] on unreduced fractions (no gcd per operation:
    /// the exact distances the oracle compares, reduced only when kept):
    /// points as `[x, y]` fractions ([`fr2`]).
    pub(crate) fn seg_dist2_fr(&self, p: &Fr2, a: &Fr2, b: &Fr2) -> Fraction {
        let sub = |u: &Fr2, v: &Fr2| [u[0].sub(&v[0]), u[1].sub(&v[1])];
        let dot = |u: &Fr2, v: &Fr2| {
            let [g11, g12, g22] = &self.fr;
            g11.mul(&u[0].mul(&v[0]))
                .add(&g12.mul(&u[0].mul(&v[1]).add(&u[1].mul(&v[0]))))
                .add(&g22.mul(&u[1].mul(&v[1])))
        };
        let ab = sub(b, a);
        let ap = sub(p, a);
        let l = dot(&ab, &ab);
        if l.signum() == std::cmp::Ordering::Equal {
            return dot(&ap, &ap);
        }
        let t = dot(&ap, &ab);
        if t.signum() != std::cmp::Ordering::Greater {
            return dot(&ap, &ap);
        }
        if t.cmp(&l) != std::cmp::Ordering::Less {
            let bp = sub(p, b);
            return dot(&bp, &bp);
        }
        dot(&ap, &ap).sub(&t.mul(&t).div(&l))
    }

    /// Squared plane distance from `p` to the line through `a` and `b`
    /// (`a != b`).
    pub(crate) fn line_dist2(&self, p: &P2, a: &P2, b: &P2) -> Rational {
        let (ap, l, t) = self.along(p, a, b);
        if l.is_zero() {
            return self.norm2(&ap);
        }
        self.norm2(&ap) - &t * &t / l
    }
}

/// A chart point as unreduced fractions.
pub(crate) type Fr2 = [Fraction; 2];

/// `p` as unreduced fractions.
pub(crate) fn fr2(p: &P2) -> Fr2 {
    [Fraction::from_rational(&p.x), Fraction::from_rational(&p.y)]
}

/// The exact `orient2d(a, b, c)` on unreduced fractions (no gcd per
/// operation): the fallback of the oracle's filtered orientations.
pub(crate) fn orient2d_fr(a: &P2, b: &P2, c: &P2) -> Sign {
    let [ax, ay] = fr2(a);
    let [bx, by] = fr2(b);
    let [cx, cy] = fr2(c);
    let l = bx.sub(&ax).mul(&cy.sub(&ay));
    let r = by.sub(&ay).mul(&cx.sub(&ax));
    match l.cmp(&r) {
        std::cmp::Ordering::Less => Sign::Negative,
        std::cmp::Ordering::Equal => Sign::Zero,
        std::cmp::Ordering::Greater => Sign::Positive,
    }
}

/// Where the lines `a b` and `c d` meet (`None` if parallel), each
/// coordinate computed on unreduced fractions and reduced once: the value
/// of `kernel::constructions::line_intersection`, `a + t (b - a)` with
/// `t = ((c - a) x (d - c)) / ((b - a) x (d - c))`.
pub(crate) fn line_meet_fr(a: &P2, b: &P2, c: &P2, d: &P2) -> Option<P2> {
    let [ax, ay] = fr2(a);
    let [bx, by] = fr2(b);
    let [cx, cy] = fr2(c);
    let [dx, dy] = fr2(d);
    let cross =
        |ux: &Fraction, uy: &Fraction, vx: &Fraction, vy: &Fraction| ux.mul(vy).sub(&uy.mul(vx));
    let (ux, uy) = (bx.sub(&ax), by.sub(&ay));
    let (wx, wy) = (dx.sub(&cx), dy.sub(&cy));
    let den = cross(&ux, &uy, &wx, &wy);
    if den.signum() == std::cmp::Ordering::Equal {
        return None;
    }
    let t = cross(&cx.sub(&ax), &cy.sub(&ay), &wx, &wy).div(&den);
    // an axis-parallel line fixes its coordinate (the same value): one
    // coordinate of the two ends of each line, then of `a` and `b - a`
    let along = |(c, d): (&Rational, &Rational),
                 (a, b): (&Rational, &Rational),
                 start: &Fraction,
                 step: &Fraction| {
        if c == d {
            c.clone()
        } else if a == b {
            a.clone()
        } else {
            start.add(&t.mul(step)).to_rational()
        }
    };
    let x = along((&c.x, &d.x), (&a.x, &b.x), &ax, &ux);
    let y = along((&c.y, &d.y), (&a.y, &b.y), &ay, &uy);
    Some(P2::new(x, y))
}

/// One half.
pub(crate) static HALF: std::sync::LazyLock<Fraction> =
    std::sync::LazyLock::new(|| Fraction::from_rational(&Rational::new(1.into(), 2.into())));

/// The sum of unreduced fractions, added pairwise (a balanced tree), so the
/// sizes grow with the depth log n, not with n. A partial sum longer than
/// [`REDUCE_BITS`] is reduced: unreduced, the denominator near the root
/// would be the product of every term's (a slab decomposition's thousands
/// of areas made it megabits long, and its final gcd quadratic in that),
/// while in lowest terms it stays the size of the value itself.
pub(crate) fn sum_fr(terms: Vec<Fraction>) -> Fraction {
    crate::kernel::pairwise(terms, |a, b| {
        let s = a.add(&b);
        if s.bits() > REDUCE_BITS {
            s.reduced()
        } else {
            s
        }
    })
    .unwrap_or_else(Fraction::zero)
}

/// The size beyond which [`sum_fr`] reduces a partial sum.
const REDUCE_BITS: u64 = 4096;

/// Twice the signed chart area of a cycle, on unreduced fractions (one
/// reduction at the end).
pub(crate) fn twice_area_fr(pts: &[&P2]) -> Rational {
    let f: Vec<Fr2> = pts.iter().map(|p| fr2(p)).collect();
    twice_area_of(&f)
}

/// Twice the signed chart area of a cycle of points given as unreduced
/// fractions (one reduction at the end).
pub(crate) fn twice_area_of(f: &[Fr2]) -> Rational {
    let n = f.len();
    let terms: Vec<Fraction> = (0..n)
        .map(|i| {
            let (p, q) = (&f[i], &f[(i + 1) % n]);
            p[0].mul(&q[1]).sub(&p[1].mul(&q[0]))
        })
        .collect();
    sum_fr(terms).to_rational()
}

/// `a * b` in lowest terms for `a` and `b` in lowest terms, by the cross
/// gcds (`gcd(numer a, denom b)` and `gcd(numer b, denom a)`): the result
/// needs no further reduction. `num-rational`'s product reduces the product
/// once more, with its binary gcd, which on the megabit areas of a badly
/// self-intersecting candidate took most of a check; here a gcd of a long
/// number with a short one is one division.
pub(crate) fn mul_lowest(a: &Rational, b: &Rational) -> Rational {
    use num_bigint::BigInt;
    if a.is_zero() || b.is_zero() {
        return rat(0);
    }
    let g = |x: &BigInt, y: &BigInt| BigInt::from(crate::kernel::gcd(x.magnitude(), y.magnitude()));
    let (g1, g2) = (g(a.numer(), b.denom()), g(b.numer(), a.denom()));
    let n = (a.numer() / &g1) * (b.numer() / &g2);
    let d = (a.denom() / &g2) * (b.denom() / &g1);
    Rational::new_raw(n, d)
}

/// `a^2` for `a` in lowest terms (no gcd: the square of a fraction in lowest
/// terms is in lowest terms).
pub(crate) fn square_lowest(a: &Rational) -> Rational {
    Rational::new_raw(a.numer() * a.numer(), a.denom() * a.denom())
}

/// `a / b` (`b` not zero) in lowest terms, as [`mul_lowest`].
pub(crate) fn div_lowest(a: &Rational, b: &Rational) -> Rational {
    mul_lowest(a, &b.recip())
}

/// Squared Euclidean distance between two points in space (the reference
/// of the oracle's filtered nearest-point distances).
#[cfg(test)]
pub(crate) fn dist2_3(a: &P3, b: &P3) -> Rational {
    let d = a.sub(b);
    d.dot(&d)
}

#[cfg(test)]
fn between(a: &Rational, b: &Rational, c: &Rational) -> bool {
    (a <= c && c <= b) || (b <= c && c <= a)
}

#[cfg(test)]
/// Whether `p` lies on the closed segment `a b`.
pub(crate) fn on_segment(a: &P2, b: &P2, p: &P2) -> bool {
    between(&a.x, &b.x, &p.x) && between(&a.y, &b.y, &p.y) && orient2d(a, b, p) == Sign::Zero
}

/// The bounding box of a set of chart points (`None` when empty).
#[derive(Debug, Clone)]
pub(crate) struct BBox {
    lo: P2,
    hi: P2,
}

impl BBox {
    pub(crate) fn of(pts: &[P2]) -> Option<BBox> {
        let first = pts.first()?;
        let (mut lo, mut hi) = (first.clone(), first.clone());
        for p in &pts[1..] {
            if p.x < lo.x {
                lo.x = p.x.clone();
            }
            if p.y < lo.y {
                lo.y = p.y.clone();
            }
            if p.x > hi.x {
                hi.x = p.x.clone();
            }
            if p.y > hi.y {
                hi.y = p.y.clone();
            }
        }
        Some(BBox { lo, hi })
    }

    pub(crate) fn contains(&self, p: &P2) -> bool {
        self.lo.x <= p.x && p.x <= self.hi.x && self.lo.y <= p.y && p.y <= self.hi.y
    }
}

#[cfg(test)]
/// Whether the closed segments `a b` and `c d` have a common point.
pub(crate) fn segments_meet(a: &P2, b: &P2, c: &P2, d: &P2) -> bool {
    segments_meet_by(a, b, c, d, orient2d, on_segment)
}

/// Whether the closed segments `a b` and `c d` have a common point, given
/// the orientation of three points and whether a point lies on a segment
/// (exact here, filtered in `approx::segments_meet_f`): they cross when
/// each one's ends are strictly on both sides of the other's line, and
/// otherwise meet only where an end on the other's line lies on it.
pub(crate) fn segments_meet_by<T: Copy>(
    a: T,
    b: T,
    c: T,
    d: T,
    orient: impl Fn(T, T, T) -> Sign,
    on: impl Fn(T, T, T) -> bool,
) -> bool {
    let o1 = orient(a, b, c);
    let o2 = orient(a, b, d);
    let o3 = orient(c, d, a);
    let o4 = orient(c, d, b);
    if o1.times(o2) == Sign::Negative && o3.times(o4) == Sign::Negative {
        return true;
    }
    (o1 == Sign::Zero && on(a, b, c))
        || (o2 == Sign::Zero && on(a, b, d))
        || (o3 == Sign::Zero && on(c, d, a))
        || (o4 == Sign::Zero && on(c, d, b))
}

#[cfg(test)]
/// The winding number of the closed cycle `poly` around `p` (Sunday's
/// crossing rule, exact). Meaningless for `p` on the cycle.
pub(crate) fn winding(poly: &[P2], p: &P2) -> i64 {
    let n = poly.len();
    let mut w = 0;
    for i in 0..n {
        let (a, b) = (&poly[i], &poly[(i + 1) % n]);
        if a.y <= p.y {
            if b.y > p.y && orient2d(a, b, p) == Sign::Positive {
                w += 1;
            }
        } else if b.y <= p.y && orient2d(a, b, p) == Sign::Negative {
            w -= 1;
        }
    }
    w
}

#[cfg(test)]
/// Whether `p` lies on the cycle's trace (its closed edges; a single vertex
/// for a one-point cycle).
pub(crate) fn on_trace(poly: &[P2], p: &P2) -> bool {
    match poly.len() {
        0 => false,
        1 => &poly[0] == p,
        n => (0..n).any(|i| on_segment(&poly[i], &poly[(i + 1) % n], p)),
    }
}

#[cfg(test)]
/// Membership in the candidate region: the trace together with the points
/// of nonzero winding number.
pub(crate) fn in_candidate(poly: &[P2], p: &P2) -> bool {
    (poly.len() >= 3 && winding(poly, p) != 0) || on_trace(poly, p)
}

/// Twice the signed chart area of a cycle.
pub(crate) fn twice_area(poly: &[P2]) -> Rational {
    let n = poly.len();
    let mut s = rat(0);
    for i in 0..n {
        s += poly[i].cross(&poly[(i + 1) % n]);
    }
    s
}

/// The binary64 value nearest to `sqrt(q)` (within one unit in the last
/// place outside the range where that is computed exactly), for any
/// non-negative rational, however large or small.
pub(crate) fn sqrt_approx(q: &Rational) -> f64 {
    if !q.is_positive() {
        return 0.0;
    }
    // q = 4^k q' with q' near 1, so that sqrt q = 2^k sqrt q'.
    let e = q.numer().bits() as i64 - q.denom().bits() as i64;
    if e.abs() < 900 {
        return sqrt_nearest(q);
    }
    let k = e / 2;
    let scale = Rational::from_integer(num_bigint::BigInt::from(1) << (2 * k.unsigned_abs()));
    let qs = if k > 0 { q / scale } else { q * scale };
    sqrt_nearest(&qs) * 2f64.powi(k as i32)
}

/// A binary64 value `<= sqrt(q)` (the nearest one or its lower neighbour).
pub(crate) fn sqrt_down(q: &Rational) -> f64 {
    if !q.is_positive() {
        return 0.0;
    }
    let mut f = sqrt_approx(q);
    if !f.is_finite() {
        return f64::MAX;
    }
    for _ in 0..4 {
        match Rational::from_float(f) {
            Some(r) if &(&r * &r) > q => f = next_down(f).max(0.0),
            _ => break,
        }
    }
    f
}

/// A binary64 value `>= sqrt(q)` (the nearest one or its upper neighbour;
/// infinity beyond the binary64 range).
pub(crate) fn sqrt_up(q: &Rational) -> f64 {
    if !q.is_positive() {
        return 0.0;
    }
    let mut f = sqrt_approx(q);
    for _ in 0..4 {
        if !f.is_finite() {
            return f64::INFINITY;
        }
        match Rational::from_float(f) {
            Some(r) if &(&r * &r) < q => f = next_up(f),
            _ => break,
        }
    }
    f
}

/// Exact rational of a tolerance: `None` for +infinity (no limit), zero for
/// NaN or negative values (the strictest reading).
pub(crate) fn tolerance(t: f64) -> Option<Rational> {
    if t == f64::INFINITY {
        return None;
    }
    if t.is_nan() || t <= 0.0 {
        return Some(rat(0));
    }
    Rational::from_float(t)
}

/// The exact point of a parsed coordinate triple.
pub(crate) fn point3(p: &[Rational; 3]) -> P3 {
    Point3::new(p[0].clone(), p[1].clone(), p[2].clone())
}

/// `(a + b) / 2`.
pub(crate) fn mid(a: &P2, b: &P2) -> P2 {
    // on unreduced fractions: the halving is a shift, one reduction per
    // coordinate
    let half = |x: &Rational, y: &Rational| {
        Fraction::from_rational(x)
            .add(&Fraction::from_rational(y))
            .mul(&HALF)
            .to_rational()
    };
    P2::new(half(&a.x, &b.x), half(&a.y, &b.y))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: i64, y: i64) -> P2 {
        P2::new(rat(x), rat(y))
    }

    #[test]
    fn winding_of_squares_both_ways() {
        let sq = [p(0, 0), p(2, 0), p(2, 2), p(0, 2)];
        assert_eq!(winding(&sq, &p(1, 1)), 1);
        let mut cw = sq.to_vec();
        cw.reverse();
        assert_eq!(winding(&cw, &p(1, 1)), -1);
        assert_eq!(winding(&sq, &p(3, 1)), 0);
        assert!(on_trace(&sq, &p(2, 1)) && !on_trace(&sq, &p(1, 1)));
    }

    #[test]
    fn segment_predicates() {
        assert!(segments_meet(&p(0, 0), &p(2, 2), &p(0, 2), &p(2, 0)));
        assert!(segments_meet(&p(0, 0), &p(2, 0), &p(2, 0), &p(3, 5)));
        assert!(segments_meet(&p(0, 0), &p(4, 0), &p(1, 0), &p(2, 0)));
        assert!(!segments_meet(&p(0, 0), &p(1, 0), &p(2, 0), &p(3, 0)));
        assert!(!segments_meet(&p(0, 0), &p(1, 1), &p(0, 1), &p(-1, 5)));
    }

    #[test]
    fn lowest_terms_products_agree_with_the_library() {
        // numerators and denominators compared, not only values: the
        // results are built with `new_raw` and must already be reduced
        let mut rng = crate::rng::SplitMix64(0x5eed);
        let mut next = || rng.next_u64();
        let big = |k: u64| num_bigint::BigInt::from(3u32).pow(40 + (k % 60) as u32);
        let mut values = vec![rat(0), rat(1), rat(-7), Rational::new(6.into(), 35.into())];
        for _ in 0..30 {
            let (a, b) = (next(), next());
            let n = num_bigint::BigInt::from((a % 2001) as i64 - 1000) * big(a >> 3);
            let d = num_bigint::BigInt::from((b % 997) + 1) * big(b >> 5);
            values.push(Rational::new(n, d));
        }
        let same = |a: Rational, b: Rational| {
            assert_eq!((a.numer(), a.denom()), (b.numer(), b.denom()));
        };
        for x in &values {
            same(square_lowest(x), x * x);
            for y in &values {
                same(mul_lowest(x, y), x * y);
                if !y.is_zero() {
                    same(div_lowest(x, y), x / y);
                }
            }
        }
    }

    #[test]
    fn long_sums_agree_with_rational_sums() {
        // thousands of terms with distinct denominators: the partial sums
        // pass the reduction threshold and are reduced on the way
        let mut want = rat(0);
        let mut terms = Vec::new();
        for k in 1..3000i64 {
            let t = Rational::new((k * k - 1500 * k).into(), (2 * k + 1).into())
                * Rational::new(
                    1.into(),
                    num_bigint::BigInt::from(2u32).pow((k % 70) as u32),
                );
            want += &t;
            terms.push(Fraction::from_rational(&t));
        }
        let got = sum_fr(terms).to_rational();
        assert_eq!((got.numer(), got.denom()), (want.numer(), want.denom()));
        assert!(want.denom().bits() > REDUCE_BITS);
    }

    #[test]
    fn certified_square_roots_bracket() {
        for (n, d) in [(2, 1), (1, 3), (1, 1_000_000_007), (144, 1)] {
            let q = Rational::new(n.into(), d.into());
            let (lo, hi) = (sqrt_down(&q), sqrt_up(&q));
            let (rl, rh) = (
                Rational::from_float(lo).unwrap(),
                Rational::from_float(hi).unwrap(),
            );
            assert!(&rl * &rl <= q && q <= &rh * &rh, "{n}/{d}");
            assert!(hi - lo <= 2.0 * f64::EPSILON * hi);
        }
        let huge = Rational::from_integer(num_bigint::BigInt::from(10).pow(700));
        assert_eq!(sqrt_approx(&huge), f64::INFINITY);
        assert_eq!(sqrt_down(&huge), f64::MAX);
        let big = Rational::from_integer(num_bigint::BigInt::from(10).pow(600));
        assert!((sqrt_approx(&big) / 1e300 - 1.0).abs() < 1e-15);
        let tiny = Rational::new(1.into(), num_bigint::BigInt::from(10).pow(700));
        assert_eq!(sqrt_approx(&tiny), 0.0);
        assert!(sqrt_up(&tiny) > 0.0);
        let small = Rational::new(1.into(), num_bigint::BigInt::from(10).pow(600));
        assert!((sqrt_approx(&small) / 1e-300 - 1.0).abs() < 1e-15);
    }

    #[test]
    fn metric_of_a_tilted_plane() {
        use crate::kernel::constructions::Plane;
        // z = x: the chart drops x or z; unit chart steps have plane lengths
        // 1 and sqrt 2.
        let a = P3::new(rat(0), rat(0), rat(0));
        let b = P3::new(rat(0), rat(1), rat(0));
        let c = P3::new(rat(1), rat(0), rat(1));
        let chart = Chart::new(Plane::through(&a, &b, &c)).unwrap();
        let m = Metric::of(&chart);
        assert_eq!(m.area_scale_sq, rat(2));
        let (ca, cc) = (chart.to_chart(&a), chart.to_chart(&c));
        assert_eq!(m.dist2(&ca, &cc), dist2_3(&a, &c));
    }
}
