//! The seed's P_L / P_R string construction of the umbra and penumbra loops.
//!
//! Nishita, Okamura and Nakamae (1985), as summarised in the seed text
//! (section 9.6.3): when neither endpoint's shadow volume encloses the other,
//! two points P_L and P_R common to both silhouettes split C1' and C2' into
//! strings S_1A, S_1B, S_2A, S_2B, which are joined into the loops. Our reading
//! (docs/geometry.md, section 3): let O be where the light's line meets the receiver
//! plane (a point at infinity when the light is parallel to it). P_L and P_R
//! are the contacts of the two planes through the light's line that support V
//! (found in 3D with `orient3d(Q1, Q2, ., .)`); their images split each C_k'
//! into the chain facing O (*near*) and the chain facing away (*far*). With
//! Q_n the endpoint nearer O and Q_f the other:
//!
//! * penumbra = near chain of C_f' + far chain of C_n', joined by the two
//!   bridge segments on the tangent pencil lines;
//! * umbra = the region between the inner strings (near chain of C_n', far
//!   chain of C_f'): walked by pencil angle around O, each string's vertices
//!   merged in angular order, the umbra is where the far string lies beyond the
//!   near one, and its loop is closed at the (at most two) string crossings.
//!
//! If the light's line meets V (found exactly by line clipping), one shadow
//! encloses the other: C_n' is the penumbra and C_f' the umbra.
//!
//! This construction shares no code with [`crate::shadow::hull`] and [`crate::shadow::clip`];
//! the tests check that both give the same loops exactly.
//!
//! # Invariants
//! Both returned regions are canonical convex regions ([`crate::model::polygon`]).
//!
//! # Predicates and constructions
//! `orient2d`, `orient2d_homogeneous` (sides of O), and line intersection for
//! the crossing points.

use crate::kernel::constructions::line_intersection;
use crate::kernel::{orient2d, orient2d_homogeneous, Homogeneous2, Point2, Scalar, Sign};
use crate::model::polygon::simplify_convex;
use crate::shadow::projection::ProjectedContour;
use crate::shadow::volumes::{Endpoint, Tangency};

/// Input of the string construction.
#[derive(Debug, Clone)]
pub struct StringInput<'a, N> {
    /// C1', projected from Q1.
    pub c1: &'a ProjectedContour<N>,
    /// C2', projected from Q2.
    pub c2: &'a ProjectedContour<N>,
    /// `None` when the light's line meets V (enclosure); the tangent contacts otherwise.
    pub tangency: Option<&'a Tangency>,
    /// O in homogeneous chart coordinates.
    pub o: Homogeneous2<N>,
    /// The endpoint nearer O.
    pub nearer: Endpoint,
}

/// An assumption of the construction that did not hold (a bug or a false claim
/// of docs/geometry.md; never expected on valid input).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("string construction: {0}")]
pub struct StringError(pub String);

/// A pair of chart regions or chains: (penumbra, umbra) or (near, far).
type RegionPair<N> = (Vec<Point2<N>>, Vec<Point2<N>>);

/// Unclipped penumbra and umbra by the string construction.
pub fn string_loops<N: Scalar>(input: &StringInput<'_, N>) -> Result<RegionPair<N>, StringError> {
    let (cn, cf) = match input.nearer {
        Endpoint::Q1 => (input.c1, input.c2),
        Endpoint::Q2 => (input.c2, input.c1),
    };
    let Some(t) = input.tangency else {
        return Ok((simplify_convex(&cn.points), simplify_convex(&cf.points)));
    };
    let (near_n, far_n) = chains(cn, t, &input.o)?;
    let (near_f, far_f) = chains(cf, t, &input.o)?;
    let mut pen = near_f.clone();
    pen.extend(far_n.iter().cloned());
    let pen = simplify_convex(&pen);
    let mut far_f_rev = far_f;
    far_f_rev.reverse();
    let umb = between(&near_n, &far_f_rev, &input.o)?;
    Ok((pen, umb))
}

/// Splits a contour at the images of P_L and P_R into (near chain, far chain),
/// each in counter-clockwise order.
fn chains<N: Scalar>(
    c: &ProjectedContour<N>,
    t: &Tangency,
    o: &Homogeneous2<N>,
) -> Result<RegionPair<N>, StringError> {
    let n = c.points.len();
    let in_l: Vec<bool> = c.sources.iter().map(|s| t.left.contains(s)).collect();
    let in_r: Vec<bool> = c.sources.iter().map(|s| t.right.contains(s)).collect();
    let run = |mask: &[bool], name: &str| -> Result<(usize, usize), StringError> {
        let starts: Vec<usize> = (0..n)
            .filter(|&i| mask[i] && !mask[(i + n - 1) % n])
            .collect();
        let ends: Vec<usize> = (0..n).filter(|&i| mask[i] && !mask[(i + 1) % n]).collect();
        if starts.len() != 1 || ends.len() != 1 {
            return Err(StringError(format!(
                "the image of {name} is not one run of the projected contour ({} runs)",
                starts.len()
            )));
        }
        Ok((starts[0], ends[0]))
    };
    let (sl, el) = run(&in_l, "P_L")?;
    let (sr, er) = run(&in_r, "P_R")?;
    let walk = |from: usize, to: usize| -> Vec<Point2<N>> {
        let mut v = vec![c.points[from].clone()];
        let mut i = from;
        while i != to {
            i = (i + 1) % n;
            v.push(c.points[i].clone());
        }
        v
    };
    let x = walk(el, sr);
    let y = walk(er, sl);
    let side = |chain: &[Point2<N>]| -> Sign {
        if chain.len() < 2 {
            return Sign::Zero;
        }
        orient2d_homogeneous(&chain[0], &chain[1], o)
    };
    match (side(&x), side(&y)) {
        (Sign::Negative, Sign::Positive) => Ok((x, y)),
        (Sign::Positive, Sign::Negative) => Ok((y, x)),
        (a, b) => Err(StringError(format!(
            "the strings between P_L and P_R do not face O on one side and away from it on the other ({a:?}, {b:?})"
        ))),
    }
}

/// The region between the near string `nn` (counter-clockwise order of its
/// contour) and the far string `ff` (reversed, so both run in the same angular
/// direction around O), both spanning the same pencil wedge.
fn between<N: Scalar>(
    nn: &[Point2<N>],
    ff: &[Point2<N>],
    o: &Homogeneous2<N>,
) -> Result<Vec<Point2<N>>, StringError> {
    let (a, b) = (nn.len(), ff.len());
    if a < 2 || b < 2 {
        return Err(StringError("a string has fewer than two vertices".into()));
    }
    // Angular order around O: p before q when orient(O, p, q) has sign `dir`.
    let dir = orient2d_homogeneous(&nn[0], &nn[1], o);
    if dir == Sign::Zero {
        return Err(StringError(
            "the near string starts along a pencil line".into(),
        ));
    }
    let before = |p: &Point2<N>, q: &Point2<N>| orient2d_homogeneous(p, q, o).times(dir);
    // sigma > 0: the far string is strictly beyond the near string at this angle.
    // Near edges (ccw) have V's shadow on their left, far edges (ccw) too; `ff`
    // is reversed, so its ccw direction runs from ff[j] to ff[j - 1].
    let near_seg = |i: usize| if i + 1 < a { (i, i + 1) } else { (i - 1, i) };
    let (mut i, mut j) = (0usize, 0usize);
    let mut lower: Vec<Point2<N>> = Vec::new();
    let mut upper: Vec<Point2<N>> = Vec::new();
    let mut prev_sigma: Option<Sign> = None;
    while i < a || j < b {
        let ord = if i >= a {
            Sign::Negative
        } else if j >= b {
            Sign::Positive
        } else {
            before(&nn[i], &ff[j])
        };
        // ord: Positive -> nn[i] first, Negative -> ff[j] first, Zero -> same angle.
        let (take_n, take_f) = match ord {
            Sign::Positive => (true, false),
            Sign::Negative => (false, true),
            Sign::Zero => (true, true),
        };
        if (take_n && i >= a) || (take_f && j >= b) || (!take_f && j == 0) || (!take_n && i == 0) {
            return Err(StringError(
                "the strings do not start on the same pencil line".into(),
            ));
        }
        if (!take_f && j >= b) || (!take_n && i >= a) {
            // (consistent predicates never get here: both strings end on the
            // same pencil line; inexact kernels may)
            return Err(StringError(
                "the strings do not end on the same pencil line".into(),
            ));
        }
        let sigma = if take_n && take_f {
            let (s, e) = near_seg(i);
            orient2d(&nn[s], &nn[e], &ff[j])
        } else if take_n {
            // far string segment spanning this angle: ff[j - 1] .. ff[j] (ccw: ff[j] -> ff[j - 1])
            orient2d(&ff[j], &ff[j - 1], &nn[i])
        } else {
            orient2d(&nn[i - 1], &nn[i], &ff[j])
        };
        if let Some(ps) = prev_sigma {
            if ps.times(sigma) == Sign::Negative {
                // The strings cross strictly between the previous angle and this one.
                let x =
                    line_intersection(&nn[i - 1], &nn[i.min(a - 1)], &ff[j - 1], &ff[j.min(b - 1)])
                        .ok_or_else(|| StringError("parallel strings cross".into()))?;
                lower.push(x.clone());
                upper.push(x);
            }
        }
        if sigma != Sign::Negative {
            if take_n {
                lower.push(nn[i].clone());
            }
            if take_f {
                upper.push(ff[j].clone());
            }
        }
        if take_n {
            i += 1;
        }
        if take_f {
            j += 1;
        }
        prev_sigma = Some(sigma);
    }
    upper.reverse();
    lower.extend(upper);
    Ok(simplify_convex(&lower))
}
