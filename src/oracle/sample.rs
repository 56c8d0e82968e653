//! Seeded sample points of a receiver and their classification.
//!
//! The points are uniform in the receiver polygon: a triangle of the fan
//! from its first vertex is chosen with probability proportional to its
//! exact area, then a point in it from two dyadic numbers `k / 2^32`
//! (reflected into the triangle when their sum exceeds 1). The generator is
//! SplitMix64 seeded with the seed and the receiver index, so the points are
//! exact rationals and the same on every platform.

use super::approx::{Approx, Cycle};
use super::geom::{twice_area, BBox, P2};
use crate::kernel::Rational;
use crate::rng::SplitMix64;
use num_bigint::BigInt;
use num_traits::Signed;

/// A dyadic rational in [0, 1): `k / 2^32`.
fn unit(rng: &mut SplitMix64) -> Rational {
    Rational::new(BigInt::from(rng.next_u64() >> 32), BigInt::from(1u64 << 32))
}

/// `n` sample points of the convex receiver polygon (chart coordinates).
pub(crate) fn points(polygon: &[P2], n: usize, seed: u64, receiver: usize) -> Vec<P2> {
    let mut rng = SplitMix64(seed ^ (receiver as u64).wrapping_mul(0xd1b5_4a32_d192_ed03));
    let m = polygon.len();
    if m < 3 || n == 0 {
        return vec![];
    }
    let tris: Vec<(usize, Rational)> = (1..m - 1)
        .map(|i| {
            let t = [
                polygon[0].clone(),
                polygon[i].clone(),
                polygon[i + 1].clone(),
            ];
            (i, twice_area(&t).abs())
        })
        .collect();
    let total: Rational = tris.iter().map(|t| t.1.clone()).sum();
    if !total.is_positive() {
        return vec![];
    }
    let one = Rational::from_integer(1.into());
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        let target = unit(&mut rng) * &total;
        let mut acc = Rational::from_integer(0.into());
        let mut pick = tris[tris.len() - 1].0;
        for (i, a) in &tris {
            acc += a;
            if target < acc {
                pick = *i;
                break;
            }
        }
        let (mut r, mut s) = (unit(&mut rng), unit(&mut rng));
        if &r + &s > one {
            r = &one - r;
            s = &one - s;
        }
        let (a, b, c) = (&polygon[0], &polygon[pick], &polygon[pick + 1]);
        out.push(a.add(&b.sub(a).scale(&r)).add(&c.sub(a).scale(&s)));
    }
    out
}

/// Counts of sample points classified differently.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SampleReport {
    /// Points sampled on the receiver.
    pub points: usize,
    /// Points whose class (lit, penumbra or umbra) differs.
    pub mismatched: usize,
    /// Points in exactly one of the exact and the candidate penumbra.
    pub penumbra_differs: usize,
    /// Points in exactly one of the exact and the candidate umbra.
    pub umbra_differs: usize,
}

impl SampleReport {
    /// `mismatched / points` (0 without points).
    pub fn fraction(&self) -> f64 {
        if self.points == 0 {
            0.0
        } else {
            self.mismatched as f64 / self.points as f64
        }
    }
}

/// Class of a point: 0 lit, 1 penumbra, 2 umbra.
fn class(in_umbra: bool, in_penumbra: bool) -> u8 {
    if in_umbra {
        2
    } else if in_penumbra {
        1
    } else {
        0
    }
}

/// Classifies every point by the exact regions (closed convex) and by the
/// candidate regions (trace or nonzero winding number).
pub(crate) fn compare(
    pts: &[P2],
    exact_penumbra: &[P2],
    exact_umbra: &[P2],
    cand_penumbra: &[P2],
    cand_umbra: &[P2],
) -> SampleReport {
    let mut r = SampleReport {
        points: pts.len(),
        ..SampleReport::default()
    };
    // Most points of a receiver are far from the shadows: a bounding-box
    // test first (comparisons only).
    let boxes = [exact_penumbra, exact_umbra, cand_penumbra, cand_umbra].map(BBox::of);
    let near = |k: usize, p: &P2| boxes[k].as_ref().is_some_and(|b| b.contains(p));
    let [ep_c, eu_c, cp_c, cu_c] =
        [exact_penumbra, exact_umbra, cand_penumbra, cand_umbra].map(|l| Cycle::new(l.to_vec()));
    for p in pts {
        let pa = Approx::of(p);
        let ep = near(0, p) && ep_c.contains(p, &pa);
        let eu = near(1, p) && eu_c.contains(p, &pa);
        let cp = near(2, p) && cp_c.in_candidate(p, &pa);
        let cu = near(3, p) && cu_c.in_candidate(p, &pa);
        r.penumbra_differs += usize::from(ep != cp);
        r.umbra_differs += usize::from(eu != cu);
        r.mismatched += usize::from(class(eu, ep) != class(cu, cp));
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::polygon::contains;
    use crate::oracle::geom::rat;

    #[test]
    fn points_are_in_the_polygon_and_reproducible() {
        let poly = vec![
            P2::new(rat(0), rat(0)),
            P2::new(rat(4), rat(0)),
            P2::new(rat(4), rat(1)),
            P2::new(rat(0), rat(3)),
        ];
        let a = points(&poly, 200, 7, 0);
        assert_eq!(a.len(), 200);
        assert!(a.iter().all(|p| contains(&poly, p)));
        assert_eq!(a, points(&poly, 200, 7, 0));
        assert_ne!(a, points(&poly, 200, 8, 0));
    }
}
