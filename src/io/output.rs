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
/// only (`lowest_terms`), not of the whole numerator and denominator.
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

/// The numbers of a region as the format writes them: each vertex's exact
/// coordinates, their nearest binary64 values, the exact squared area and
/// its nearest square root. (Exact kernels: each coordinate's rational is
/// taken once, for its string, its binary64 value and the area; the f64
/// kernel's area is its own rounded arithmetic.)
struct RegionNumbers {
    /// The exact strings (`"NaN"` where a scalar has no value).
    exact: Vec<[String; 3]>,
    vertices_f64: Vec<[f64; 3]>,
    area_sq: String,
    /// `area` as written (0 for a NaN area).
    area: f64,
}

impl RegionNumbers {
    /// At least the length of the region's text in [`pair_text`]: the
    /// strings as they are (quoted, escapes aside), each binary64 value at
    /// most 24 characters, and the padding and punctuation of each row.
    fn text_bound(&self) -> usize {
        let strings: usize = self.exact.iter().flatten().map(String::len).sum();
        200 + self.area_sq.len() + strings + self.exact.len() * (3 * 24 + 3 * 10 + 40)
    }

    fn of<N: Scalar>(pts: &[Point3<N>]) -> RegionNumbers {
        let rationals: Option<Vec<Point3<Rational>>> = if N::EXACT {
            pts.iter().map(Point3::to_rational).collect()
        } else {
            None
        };
        let (exact, vertices_f64) = match &rationals {
            Some(e) => (
                e.iter()
                    .map(|p| [&p.x, &p.y, &p.z].map(reduced_string))
                    .collect(),
                e.iter()
                    .map(|p| [nearest_f64(&p.x), nearest_f64(&p.y), nearest_f64(&p.z)])
                    .collect(),
            ),
            None => (
                pts.iter()
                    .map(|p| [&p.x, &p.y, &p.z].map(exact_string))
                    .collect(),
                pts.iter().map(Point3::to_f64).collect(),
            ),
        };
        let a2 = match &rationals {
            Some(e) => Some(area_squared_exact(e)),
            None => area_squared(pts).to_rational(),
        };
        let (area_sq, area) = match a2 {
            Some(q) => (reduced_string(&q), sqrt_nearest(&q)),
            None => ("NaN".to_string(), f64::NAN),
        };
        RegionNumbers {
            exact,
            vertices_f64,
            area_sq,
            area: if area.is_nan() { 0.0 } else { area },
        }
    }
}

/// A region as the format's object.
pub fn region_json<N: Scalar>(pts: &[Point3<N>]) -> Value {
    let r = RegionNumbers::of(pts);
    let vertices: Vec<Value> = r.exact.iter().map(|c| json!(c)).collect();
    let vertices_f64: Vec<Value> = r
        .vertices_f64
        .iter()
        .map(|p| Value::Array(p.iter().map(|&v| f64_value(v)).collect()))
        .collect();
    json!({
        "vertices": vertices,
        "vertices_f64": vertices_f64,
        "area_sq": r.area_sq,
        "area": f64_value(r.area),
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

/// The text `pretty::to_pretty_at(&pair_json(scene, p), 2)` gives, written
/// directly (no value tree, no string per number).
pub fn pair_text<N: Scalar>(scene: &Scene<N>, p: &PairShadow<N>) -> String {
    use super::pretty::push_string;
    let regions = [&p.penumbra, &p.umbra].map(|pts| RegionNumbers::of(pts));
    // The text's length is known to within the binary64 values' digits, so
    // the string is allocated once instead of grown (a copy of the text at
    // every doubling).
    let names = scene.receivers[p.receiver].name.len()
        + scene.occluders[p.occluder].name.len()
        + p.reason.as_ref().map_or(0, String::len);
    let mut out = String::with_capacity(
        320 + 2 * names + regions.iter().map(RegionNumbers::text_bound).sum::<usize>(),
    );
    let mut scratch = Vec::with_capacity(32);
    let (p3, p4, p5) = ("      ", "        ", "          ");
    out.push_str("{\n");
    key(&mut out, p3, "receiver");
    push_string(&scene.receivers[p.receiver].name, &mut out);
    out.push_str(",\n");
    key(&mut out, p3, "occluder");
    push_string(&scene.occluders[p.occluder].name, &mut out);
    out.push_str(",\n");
    key(&mut out, p3, "case");
    push_string(p.case.as_str(), &mut out);
    out.push_str(",\n");
    if p.case == Case::Unsupported {
        key(&mut out, p3, "reason");
        push_string(p.reason.as_deref().unwrap_or_default(), &mut out);
        out.push_str(",\n");
    }
    let mut number = |v: f64, out: &mut String| {
        scratch.clear();
        // (serde_json writes a binary64 as its Number does, `null` if not
        // finite; writing to memory cannot fail)
        let _ = serde_json::to_writer(&mut scratch, &v);
        out.push_str(std::str::from_utf8(&scratch).unwrap_or("null"));
    };
    for ((name, last), r) in [("penumbra", false), ("umbra", true)]
        .into_iter()
        .zip(regions)
    {
        key(&mut out, p3, name);
        out.push_str("{\n");
        key(&mut out, p4, "vertices");
        push_rows(&mut out, p4, p5, &r.exact, |c, out| push_string(c, out));
        out.push_str(",\n");
        key(&mut out, p4, "vertices_f64");
        push_rows(&mut out, p4, p5, &r.vertices_f64, |&v, out| number(v, out));
        out.push_str(",\n");
        key(&mut out, p4, "area_sq");
        push_string(&r.area_sq, &mut out);
        out.push_str(",\n");
        key(&mut out, p4, "area");
        number(r.area, &mut out);
        out.push('\n');
        out.push_str(p3);
        out.push('}');
        out.push_str(if last { "\n" } else { ",\n" });
    }
    out.push_str("    }");
    out
}

/// A key of an object whose keys are padded by `pad`.
fn key(out: &mut String, pad: &str, k: &str) {
    out.push_str(pad);
    super::pretty::push_string(k, out);
    out.push_str(": ");
}

/// A list of points, as the pretty printer writes an array of flat arrays
/// whose key is padded by `pad` (rows padded by `row_pad`).
fn push_rows<T>(
    out: &mut String,
    pad: &str,
    row_pad: &str,
    rows: &[[T; 3]],
    mut scalar: impl FnMut(&T, &mut String),
) {
    if rows.is_empty() {
        out.push_str("[]");
        return;
    }
    out.push_str("[\n");
    for (i, row) in rows.iter().enumerate() {
        out.push_str(row_pad);
        super::pretty::push_flat(row, out, &mut scalar);
        out.push_str(if i + 1 < rows.len() { ",\n" } else { "\n" });
    }
    out.push_str(pad);
    out.push(']');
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
        let parts: Vec<String> = pairs.par_iter().map(|p| pair_text(scene, p)).collect();
        self.0.items(&parts)
    }

    /// Writes the next pairs given as their texts ([`pair_text`]), as
    /// [`ShadowsWriter::pairs`] would write those pairs. (The `shadow`
    /// command makes each text on the thread that computed the pair:
    /// `scene_shadows_mapped`.)
    pub fn texts(&mut self, texts: &[String]) -> std::io::Result<()> {
        self.0.items(texts)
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
    /// The text written directly, pair by pair ([`pair_text`]), is the
    /// pretty-printed value tree ([`shadows_json`]), on scenes of every
    /// family in the three kernels, on a scene whose names need escapes and
    /// whose pair is `unsupported` (with its reason), and on an empty list
    /// of pairs.
    #[test]
    fn shadows_text_is_the_pretty_document() {
        use crate::kernel::Filtered;
        use crate::shadow::{scene_shadows, PairOptions};
        use crate::testing::families::{sample, Family};
        use std::collections::BTreeSet;
        fn compare<N: Scalar>(scene: &Scene<N>, what: &str, cases: &mut BTreeSet<&'static str>) {
            let Ok(pairs) = scene_shadows(scene, PairOptions::loops(Default::default())) else {
                return;
            };
            let want = super::super::pretty::to_pretty(&shadows_json(scene, &pairs, N::NAME));
            assert_eq!(
                shadows_text(scene, &pairs, N::NAME),
                want,
                "{what} ({})",
                N::NAME
            );
            cases.extend(pairs.iter().map(|p| p.case.as_str()));
        }
        let mut cases = BTreeSet::new();
        let mut compared = 0;
        for &f in Family::ALL {
            for g in sample(f, 1, 3) {
                let Ok(scene) = Scene::from_desc(&g.desc) else {
                    continue;
                };
                compare(&scene, f.name(), &mut cases);
                compare(&scene.convert::<Filtered>(), f.name(), &mut cases);
                compare(&scene.convert::<f64>(), f.name(), &mut cases);
                assert_eq!(
                    shadows_text(&scene, &[], "f64"),
                    super::super::pretty::to_pretty(&shadows_json(&scene, &[], "f64"))
                );
                compared += 1;
            }
        }
        assert!(compared > 5, "{compared}");
        // The light crosses the floor's plane beside the floor, and the box
        // rests on it: `unsupported`, with a reason.
        let odd = r#"{"format": "penumbra-scene/1",
            "light": {"q1": [50, 0.5, 10], "q2": [50, 0.5, -1]},
            "occluders": [{"name": "box \"a\"\n\u0007", "vertices": [[0,0,0],[1,0,0],[1,1,0],[0,1,0],[0,0,1],[1,0,1],[1,1,1],[0,1,1]],
              "faces": [[0,3,2,1],[4,5,6,7],[0,1,5,4],[1,2,6,5],[2,3,7,6],[3,0,4,7]]}],
            "receivers": [{"name": "fl\\oor \u00e9", "vertices": [[-20,-20,0],[20,-20,0],[20,20,0],[-20,20,0]]}]}"#;
        let scene = Scene::<Rational>::from_json(odd).expect("the odd scene");
        compare(&scene, "odd names", &mut cases);
        compare(&scene.convert::<f64>(), "odd names", &mut cases);
        assert!(cases.contains("unsupported"), "{cases:?}");
        assert!(cases.len() >= 4, "{cases:?}");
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
