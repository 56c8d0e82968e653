//! The shadow format `penumbra-shadows/1` (docs/formats.md).

use super::number::{nearest_f64, reduced_string};
use crate::kernel::{next_down, next_up, Fraction, Point3, Rational, Scalar};
use crate::model::scene::Scene;
use crate::shadow::pipeline::{Case, PairShadow};
use num_traits::Signed;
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
    let vertices: Vec<Value> = pts
        .iter()
        .map(|p| json!([exact_string(&p.x), exact_string(&p.y), exact_string(&p.z)]))
        .collect();
    let vertices_f64: Vec<Value> = pts
        .iter()
        .map(|p| Value::Array(p.to_f64().iter().map(|&v| f64_value(v)).collect()))
        .collect();
    let a2 = area_squared(pts);
    let (a2s, area) = match a2.to_rational() {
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
pub struct ShadowsWriter<W: std::io::Write> {
    out: W,
    written: usize,
}

impl<W: std::io::Write> ShadowsWriter<W> {
    /// Writes the document's head (format and kernel).
    pub fn begin(mut out: W, kernel: &str) -> std::io::Result<Self> {
        use super::pretty::to_pretty_at;
        write!(
            out,
            "{{\n  \"format\": {},\n  \"kernel\": {},\n  \"pairs\": ",
            to_pretty_at(&json!(FORMAT), 0),
            to_pretty_at(&json!(kernel), 0)
        )?;
        Ok(ShadowsWriter { out, written: 0 })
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
        for part in &parts {
            let gap: &[u8] = if self.written == 0 {
                b"[\n    "
            } else {
                b",\n    "
            };
            self.out.write_all(gap)?;
            self.out.write_all(part.as_bytes())?;
            self.written += 1;
        }
        Ok(())
    }

    /// Writes the document's tail and hands back the output.
    pub fn finish(mut self) -> std::io::Result<W> {
        let tail: &[u8] = if self.written == 0 {
            b"[]\n}"
        } else {
            b"\n  ]\n}"
        };
        self.out.write_all(tail)?;
        Ok(self.out)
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
