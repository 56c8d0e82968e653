//! The shadow format `penumbra-shadows/1` (docs/formats.md).

use super::number::{nearest_f64, reduced_string};
use crate::kernel::{gcd, next_down, next_up, Fraction, Point3, Rational, Scalar};
use crate::model::scene::Scene;
use crate::shadow::pipeline::{Case, PairShadow};
use num_bigint::BigInt;
use num_traits::Signed;
use num_traits::{One, Zero};
use rayon::prelude::*;
use serde_json::{json, Map, Value};

/// The format tag.
pub const FORMAT: &str = "penumbra-shadows/1";

/// The exact square of the area of a planar polygon in space:
/// `|sum v_i x v_(i+1)|^2 / 4`.
pub fn area_squared<N: Scalar>(pts: &[Point3<N>]) -> N {
    if pts.len() < 3 {
        return N::zero();
    }
    let mut s = Point3::new(N::zero(), N::zero(), N::zero());
    for i in 0..pts.len() {
        s = s.add(&pts[i].cross(&pts[(i + 1) % pts.len()]));
    }
    s.dot(&s) / N::from_rational(&Rational::from_integer(4.into()))
}

/// [`area_squared`] of exact vertices, over one common denominator: the
/// same value, reduced, without the term-by-term fractions.
///
/// With `D` the least common multiple of every coordinate's denominator and
/// `X_i = D v_i` (integer points), `sum v_i x v_(i+1) = S / D^2` for the
/// integer vector `S = sum X_i x X_(i+1)`, so the value is
/// `|S|^2 / (4 D^4)`. The only primes that can divide that denominator are
/// 2 and those of `D`, so the reduction needs gcds of numbers of `D`'s size
/// only ([`lowest_terms`]), not of the whole numerator and denominator.
/// Term by term
/// (as `area_squared` does on rationals, or on the filtered kernel's
/// unreduced fractions) every sum multiplies denominators, and the output's
/// areas were a fifth of a shadow run.
pub fn area_squared_exact(pts: &[Point3<Rational>]) -> Rational {
    if pts.len() < 3 {
        return <Rational as Zero>::zero();
    }
    let mut d = BigInt::one();
    for q in pts.iter().flat_map(|p| [&p.x, &p.y, &p.z]) {
        let den = q.denom();
        if den.is_one() {
            continue;
        }
        // lcm(d, den) = d (den / gcd(d, den)), with gcd(d, den) =
        // gcd(den, d mod den) on numbers of den's size
        let r = &d % den;
        if r.is_zero() {
            continue;
        }
        d *= den / BigInt::from(gcd(den.magnitude(), r.magnitude()));
    }
    let integer = |q: &Rational| q.numer() * (&d / q.denom());
    let xs: Vec<[BigInt; 3]> = pts
        .iter()
        .map(|p| [integer(&p.x), integer(&p.y), integer(&p.z)])
        .collect();
    let mut sum = [BigInt::zero(), BigInt::zero(), BigInt::zero()];
    for i in 0..xs.len() {
        let (a, b) = (&xs[i], &xs[(i + 1) % xs.len()]);
        sum[0] += &a[1] * &b[2] - &a[2] * &b[1];
        sum[1] += &a[2] * &b[0] - &a[0] * &b[2];
        sum[2] += &a[0] * &b[1] - &a[1] * &b[0];
    }
    let d2 = &d * &d;
    let nonzero: Vec<&BigInt> = sum.iter().filter(|c| !c.is_zero()).collect();
    match nonzero.as_slice() {
        [] => <Rational as Zero>::zero(),
        // an axis-aligned plane (floors, walls): the value is the square of
        // `S_c / (2 D^2)`, and the square of a fraction in lowest terms is
        // in lowest terms, so only the half-size fraction is reduced
        [c] => {
            let (n, d) = lowest_terms(c.abs(), &d2 << 1u32, &d);
            Rational::new_raw(&n * &n, &d * &d)
        }
        _ => {
            let num: BigInt = sum.iter().map(|c| c * c).sum();
            let (n, d) = lowest_terms(num, (&d2 * &d2) << 2u32, &d);
            Rational::new_raw(n, d)
        }
    }
}

/// `num / den` in lowest terms, for `num > 0` and a `den` whose odd primes
/// all divide `d`: powers of two first; then every odd prime common to both
/// divides `h = gcd(num, d_odd)`, and after dividing both by
/// `c = gcd(h, den, num)`, a prime still common was common before, so it
/// divides `c`: continue with `h = c` until `c` is 1. Each step removes a
/// factor, and every gcd is of numbers of `d`'s size or less.
fn lowest_terms(mut num: BigInt, mut den: BigInt, d: &BigInt) -> (BigInt, BigInt) {
    let twos = num
        .trailing_zeros()
        .unwrap_or(0)
        .min(den.trailing_zeros().unwrap_or(0));
    num >>= twos;
    den >>= twos;
    let d_odd = d >> d.trailing_zeros().unwrap_or(0);
    let mut h = BigInt::from(gcd((&num % &d_odd).magnitude(), d_odd.magnitude()));
    while !h.is_one() {
        let c = BigInt::from(gcd(h.magnitude(), (&den % &h).magnitude()));
        let c = BigInt::from(gcd(c.magnitude(), (&num % &c).magnitude()));
        if c.is_one() {
            break;
        }
        num /= &c;
        den /= &c;
        h = c;
    }
    (num, den)
}

/// The binary64 value nearest to the square root of a non-negative rational
/// (ties cannot occur for a rational's square root, except at exact midpoints,
/// which are handled by comparing squares exactly).
pub fn sqrt_nearest(q: &Rational) -> f64 {
    if !q.is_positive() {
        return 0.0;
    }
    let mut f = nearest_f64(q).sqrt();
    if !f.is_finite() {
        return f;
    }
    // Move f until it is the nearest: compare q with the squares of the
    // midpoints to its neighbours, exactly (on unreduced fractions: the
    // midpoints are dyadic, so no gcd is needed anywhere).
    let qf = Fraction::from_rational(q);
    let half = Fraction::from_f64(0.5);
    let mid_sq = |a: f64, b: f64| {
        if !(a.is_finite() && b.is_finite()) {
            return None;
        }
        let m = Fraction::from_f64(a).add(&Fraction::from_f64(b)).mul(&half);
        Some(m.mul(&m))
    };
    for _ in 0..4 {
        let up = next_up(f);
        let down = next_down(f).max(0.0);
        if let Some(m) = mid_sq(f, up) {
            if qf.cmp(&m) == std::cmp::Ordering::Greater {
                f = up;
                continue;
            }
        }
        if let Some(m) = mid_sq(down, f) {
            if qf.cmp(&m) == std::cmp::Ordering::Less {
                f = down;
                continue;
            }
        }
        break;
    }
    f
}

/// An exact-or-rounded scalar as the format's exact string.
fn exact_string<N: Scalar>(v: &N) -> String {
    match v.to_rational() {
        // (a scalar's rational is in lowest terms: no second gcd)
        Some(q) => reduced_string(&q),
        None => "NaN".into(),
    }
}

fn f64_value(v: f64) -> Value {
    serde_json::Number::from_f64(v)
        .map(Value::Number)
        .unwrap_or(Value::Null)
}

/// A region as the format's object.
pub fn region_json<N: Scalar>(pts: &[Point3<N>]) -> Value {
    // Exact kernels: each coordinate's rational once, for its string and
    // for the area. (The f64 kernel's area is its own rounded arithmetic.)
    let exact: Option<Vec<Point3<Rational>>> = if N::EXACT {
        pts.iter().map(Point3::to_rational).collect()
    } else {
        None
    };
    let vertices: Vec<Value> = match &exact {
        Some(e) => e
            .iter()
            .map(|p| {
                json!([
                    reduced_string(&p.x),
                    reduced_string(&p.y),
                    reduced_string(&p.z)
                ])
            })
            .collect(),
        None => pts
            .iter()
            .map(|p| json!([exact_string(&p.x), exact_string(&p.y), exact_string(&p.z)]))
            .collect(),
    };
    // (from the rationals when there are: the same nearest binary64 values,
    // without taking each exact value out of the kernel a second time)
    let f64s: Vec<[f64; 3]> = match &exact {
        Some(e) => e
            .iter()
            .map(|p| [nearest_f64(&p.x), nearest_f64(&p.y), nearest_f64(&p.z)])
            .collect(),
        None => pts.iter().map(Point3::to_f64).collect(),
    };
    let vertices_f64: Vec<Value> = f64s
        .iter()
        .map(|p| Value::Array(p.iter().map(|&v| f64_value(v)).collect()))
        .collect();
    let a2 = match &exact {
        Some(e) => Some(area_squared_exact(e)),
        None => area_squared(pts).to_rational(),
    };
    let (a2s, area) = match a2 {
        Some(q) => (reduced_string(&q), sqrt_nearest(&q)),
        None => ("NaN".to_string(), f64::NAN),
    };
    json!({
        "vertices": vertices,
        "vertices_f64": vertices_f64,
        "area_sq": a2s,
        "area": f64_value(if area.is_nan() { 0.0 } else { area }),
    })
}

/// One pair as the format's object.
pub fn pair_json<N: Scalar>(scene: &Scene<N>, p: &PairShadow<N>) -> Value {
    let mut m = Map::new();
    m.insert("receiver".into(), json!(scene.receivers[p.receiver].name));
    m.insert("occluder".into(), json!(scene.occluders[p.occluder].name));
    m.insert("case".into(), json!(p.case.as_str()));
    if p.case == Case::Unsupported {
        m.insert("reason".into(), json!(p.reason.clone().unwrap_or_default()));
    }
    m.insert("penumbra".into(), region_json(&p.penumbra));
    m.insert("umbra".into(), region_json(&p.umbra));
    Value::Object(m)
}

/// The whole document as the text `pretty::to_pretty(&shadows_json(..))`
/// gives, built pair by pair (in parallel), without the document's value
/// tree: each pair's value lives only while its text is written.
pub fn shadows_text<N: Scalar>(scene: &Scene<N>, pairs: &[PairShadow<N>], kernel: &str) -> String {
    let mut out = ShadowsWriter::begin(Vec::new(), kernel).expect("writing to memory");
    out.pairs(scene, pairs).expect("writing to memory");
    let bytes = out.finish().expect("writing to memory");
    String::from_utf8(bytes).expect("the writer writes UTF-8")
}

/// The document's text written as the pairs come, for scenes with more
/// pairs than are worth holding at once: [`ShadowsWriter::begin`], then
/// [`ShadowsWriter::pairs`] for each chunk of pairs in order, then
/// [`ShadowsWriter::finish`]. The bytes are those of [`shadows_text`] on
/// all the pairs (without a final newline).
pub struct ShadowsWriter<W: std::io::Write>(super::pretty::ListWriter<W>);

impl<W: std::io::Write> ShadowsWriter<W> {
    /// Writes the document's head (format and kernel).
    pub fn begin(out: W, kernel: &str) -> std::io::Result<Self> {
        let fields = [("format", &json!(FORMAT)), ("kernel", &json!(kernel))];
        super::pretty::ListWriter::begin(out, &fields, "pairs").map(ShadowsWriter)
    }

    /// Writes the next pairs (their texts built in parallel).
    pub fn pairs<N: Scalar>(
        &mut self,
        scene: &Scene<N>,
        pairs: &[PairShadow<N>],
    ) -> std::io::Result<()> {
        use super::pretty::to_pretty_at;
        let parts: Vec<String> = pairs
            .par_iter()
            .map(|p| to_pretty_at(&pair_json(scene, p), 2))
            .collect();
        self.0.items(&parts)
    }

    /// Writes the document's tail and hands back the output.
    pub fn finish(self) -> std::io::Result<W> {
        self.0.finish()
    }
}

/// The whole document.
pub fn shadows_json<N: Scalar>(scene: &Scene<N>, pairs: &[PairShadow<N>], kernel: &str) -> Value {
    json!({
        "format": FORMAT,
        "kernel": kernel,
        // pairs in parallel (their exact values are evaluated here, on
        // demand); the list keeps the pairs' order
        "pairs": pairs.par_iter().map(|p| pair_json(scene, p)).collect::<Vec<_>>(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_bigint::BigInt;

    /// The common-denominator area equals the term-by-term one on rationals
    /// (an independent construction: `area_squared` reduces after every
    /// operation) on random vertex lists: dyadic, decimal and odd
    /// denominators, shared and distinct, planar or not, degenerate ones,
    /// and integers; both reduced branches are reached.
    #[test]
    fn common_denominator_area_is_the_term_by_term_area() {
        use num_integer::Integer;
        let mut rng = crate::rng::SplitMix64(0x5eed_a7ea);
        let dens = [1i64, 2, 4, 3, 5, 7, 9, 10, 1024, 999_983, 6, 12];
        let mut odd_prime = 0;
        let mut gcd_needed = 0;
        for case in 0..600 {
            let n = (rng.next_u64() % 9) as usize;
            let shared = rng.next_u64() % 3 == 0;
            let d0 = dens[(rng.next_u64() % dens.len() as u64) as usize];
            let mut coord = |axis: usize| {
                let num = (rng.next_u64() % 2001) as i64 - 1000;
                let den = if shared || (case % 5 == 0 && axis == 2) {
                    d0
                } else {
                    dens[(rng.next_u64() % dens.len() as u64) as usize]
                };
                Rational::new(BigInt::from(num), BigInt::from(den))
            };
            let mut pts: Vec<Point3<Rational>> = (0..n)
                .map(|_| Point3::new(coord(0), coord(1), coord(2)))
                .collect();
            if case % 7 == 0 {
                // planar: a receiver-like polygon on z = const
                for p in &mut pts {
                    p.z = Rational::new(BigInt::from(3), BigInt::from(7));
                }
            }
            if case % 11 == 0 && n > 1 {
                // a repeated vertex and a collinear list
                pts[1] = pts[0].clone();
            }
            let fast = area_squared_exact(&pts);
            let slow: Rational = area_squared(&pts);
            assert_eq!(fast, slow, "case {case}: {pts:?}");
            // the result is in lowest terms with a positive denominator
            assert!(fast.denom() > &BigInt::from(0));
            assert_eq!(
                gcd(fast.numer().magnitude(), fast.denom().magnitude()),
                if fast.numer() == &BigInt::from(0) {
                    fast.denom().magnitude().clone()
                } else {
                    num_bigint::BigUint::from(1u32)
                }
            );
            if !fast.is_zero() {
                // 4 D^4 (D by num-integer's lcm): the denominator before any
                // reduction; both outcomes must occur
                let d = pts
                    .iter()
                    .flat_map(|p| [&p.x, &p.y, &p.z])
                    .fold(BigInt::from(1), |d, q| d.lcm(q.denom()));
                let d2 = &d * &d;
                if fast.denom() == &((&d2 * &d2) << 2u32) {
                    odd_prime += 1;
                } else {
                    gcd_needed += 1;
                }
            }
        }
        assert!(
            odd_prime > 50 && gcd_needed > 50,
            "{odd_prime} {gcd_needed}"
        );
    }

    /// `sqrt_nearest` against an independent reference: the integer square
    /// root of `q 2^400` (`sqrt(q)` to 200 bits below the point), rounded
    /// to binary64; and, by construction, just above and below the squares
    /// of midpoints between neighbouring binary64 values (where the answer
    /// is the neighbour on that side).
    /// The text built pair by pair is the pretty-printed document, on
    /// scenes of every family (and on an empty list of pairs).
    #[test]
    fn shadows_text_is_the_pretty_document() {
        use crate::testing::families::{sample, Family};
        let mut compared = 0;
        for &f in Family::ALL {
            for g in sample(f, 1, 3) {
                let Ok(scene) = Scene::from_desc(&g.desc) else {
                    continue;
                };
                let Ok(pairs) = crate::shadow::scene_shadows(
                    &scene,
                    crate::shadow::PairOptions::loops(Default::default()),
                ) else {
                    continue;
                };
                let want = super::super::pretty::to_pretty(&shadows_json(&scene, &pairs, "exact"));
                assert_eq!(shadows_text(&scene, &pairs, "exact"), want, "{}", f.name());
                assert_eq!(
                    shadows_text(&scene, &[], "f64"),
                    super::super::pretty::to_pretty(&shadows_json(&scene, &[], "f64"))
                );
                compared += 1;
            }
        }
        assert!(compared > 5, "{compared}");
    }

    #[test]
    fn sqrt_nearest_is_the_nearest_binary64() {
        let reference = |q: &Rational| {
            let scaled = q.numer() * (BigInt::from(1) << 400u32) / q.denom();
            let root = scaled.sqrt();
            nearest_f64(&Rational::new(root, BigInt::from(1) << 200u32))
        };
        let mut rng = crate::rng::SplitMix64(0x5eed_f5a7);
        let mut checked = 0;
        for _ in 0..400 {
            let n = BigInt::from(rng.next_u64() >> (rng.next_u64() % 60)) + 1;
            let d = BigInt::from(rng.next_u64() >> (rng.next_u64() % 60)) + 1;
            let q = Rational::new(n, d);
            assert_eq!(sqrt_nearest(&q), reference(&q), "q = {q}");
            checked += 1;
        }
        let tiny = Rational::new(1.into(), BigInt::from(1) << 300u32);
        for f in [1.0f64, 1.5, 3.0e-10, 7.25e12, 0.1] {
            let up = next_up(f);
            let m = (Rational::from_float(f).unwrap() + Rational::from_float(up).unwrap())
                / Rational::from_integer(2.into());
            let m2 = &m * &m;
            assert_eq!(
                sqrt_nearest(&(&m2 + &tiny)),
                up,
                "just above the midpoint after {f}"
            );
            assert_eq!(
                sqrt_nearest(&(&m2 - &tiny)),
                f,
                "just below the midpoint after {f}"
            );
            let f2 = Rational::from_float(f).unwrap();
            assert_eq!(sqrt_nearest(&(&f2 * &f2)), f, "an exact square");
        }
        assert_eq!(sqrt_nearest(&Rational::from_integer(0.into())), 0.0);
        assert!(checked == 400);
    }
}
