//! Which part of the light a point sees: the hidden parameter interval.
//!
//! docs/geometry.md, section 4: for convex V and a point P, the set
//! `{ t in [0, 1] : [P, Q(t)] meets V }`, with `Q(t) = (1 - t) Q1 + t Q2`, is
//! one interval, found exactly as `{ t : Q(t) in U_P(V) }` where `U_P(V)` is
//! V's shadow volume for a point light at P (section 1): the intersection of
//! the half-spaces through P and each silhouette edge seen from P (the side
//! holding V) and the inner half-spaces of the faces front-facing from P.
//! Each constraint is affine in t, so the interval comes from one pass of
//! exact comparisons.
//!
//! This is a per-point definition, independent of the projected loops: the
//! tests use it to check the loops (a point is in the closed penumbra exactly
//! when its hidden interval is non-empty, in the closed umbra exactly when it
//! is all of [0, 1]).
//!
//! Predicates: `orient3d` (through the silhouette), exact plane evaluation.

use crate::kernel::constructions::Plane;
use crate::kernel::{Point3, Scalar, Sign};
use crate::model::polyhedron::ConvexPolyhedron;
use crate::shadow::direct::PointClass;
use crate::shadow::silhouette::{silhouette, SilhouetteError};
use crate::shadow::volumes::point_volume;
use std::cmp::Ordering;

/// How much of the light a point sees past one occluder.
#[derive(Debug, Clone, PartialEq)]
pub enum Hidden<N> {
    /// No part of the light is hidden.
    Nothing,
    /// The closed parameter interval `[t0, t1]` of the light is hidden.
    Interval(N, N),
}

impl<N: Scalar> Hidden<N> {
    /// True when the whole light `[0, 1]` is hidden.
    pub fn is_all(&self) -> bool {
        match self {
            Hidden::Nothing => false,
            Hidden::Interval(a, b) => {
                a.sign() == Sign::Zero && b.cmp_to(&N::one()) == Ordering::Equal
            }
        }
    }

    /// The class of a point whose hidden part of the light this is:
    /// lit when nothing is hidden, umbra when all of it is, else penumbra.
    pub fn class(&self) -> PointClass {
        match self {
            Hidden::Nothing => PointClass::Lit,
            h if h.is_all() => PointClass::Umbra,
            _ => PointClass::Penumbra,
        }
    }
}

/// The hidden interval of the light `q1 -> q2` seen from `p` past `poly`.
/// A point inside or on `poly` sees nothing: the whole light is hidden.
pub fn hidden_interval<N: Scalar>(
    poly: &ConvexPolyhedron<N>,
    p: &Point3<N>,
    q1: &Point3<N>,
    q2: &Point3<N>,
) -> Hidden<N> {
    PointVolume::new(poly, p).hidden(q1, q2)
}

/// The shadow volume `U_P(V)` of a convex polyhedron for a point light at
/// P, kept so that the hidden parts of many segments seen from the same
/// point cost one plane evaluation per plane and endpoint.
#[derive(Debug, Clone)]
pub enum PointVolume<N> {
    /// P is inside or on V: every segment from P is hidden.
    Everything,
    /// P sees no silhouette loop (cannot happen for a valid polyhedron and
    /// a point outside it): nothing is hidden.
    Nothing,
    /// `U_P(V)` as the intersection of `plane <= 0` half-spaces.
    Planes(Vec<Plane<N>>),
}

impl<N: Scalar> PointVolume<N> {
    /// The shadow volume of `poly` for a point light at `p`.
    pub fn new(poly: &ConvexPolyhedron<N>, p: &Point3<N>) -> Self {
        match silhouette(poly, p) {
            Ok(sil) => PointVolume::Planes(
                point_volume(poly, p, &sil, None)
                    .into_iter()
                    .map(|bp| bp.plane)
                    .collect(),
            ),
            Err(SilhouetteError::Inside) | Err(SilhouetteError::OnSurface { .. }) => {
                PointVolume::Everything
            }
            Err(SilhouetteError::NotOneLoop { .. }) => PointVolume::Nothing,
        }
    }

    /// The closed parameter interval of `q1 -> q2` inside the volume: the
    /// part of that segment hidden from P.
    pub fn hidden(&self, q1: &Point3<N>, q2: &Point3<N>) -> Hidden<N> {
        let planes = match self {
            PointVolume::Everything => return Hidden::Interval(N::zero(), N::one()),
            PointVolume::Nothing => return Hidden::Nothing,
            PointVolume::Planes(planes) => planes,
        };
        // g(t) = (1 - t) g(Q1) + t g(Q2) <= 0 for every plane, t in [0, 1].
        let mut lo = N::zero();
        let mut hi = N::one();
        for pl in planes {
            let g0 = pl.eval(q1);
            let g1 = pl.eval(q2);
            let slope = g1 - g0.clone();
            match slope.sign() {
                Sign::Zero => {
                    if g0.sign() == Sign::Positive {
                        return Hidden::Nothing;
                    }
                }
                s => {
                    let t = -g0 / slope;
                    if s == Sign::Positive {
                        if t.cmp_to(&hi) == Ordering::Less {
                            hi = t;
                        }
                    } else if t.cmp_to(&lo) == Ordering::Greater {
                        lo = t;
                    }
                }
            }
            if lo.cmp_to(&hi) == Ordering::Greater {
                return Hidden::Nothing;
            }
        }
        Hidden::Interval(lo, hi)
    }
}

/// The part of the light behind (or in) a plane: the closed parameter
/// interval `{ t in [0, 1] : plane(Q(t)) <= 0 }`, or `None` when the whole
/// light is strictly in front. A receiving face never gets light from that
/// part, so it is hidden like a blocker's interval.
pub fn back_interval<N: Scalar>(
    plane: &Plane<N>,
    q1: &Point3<N>,
    q2: &Point3<N>,
) -> Option<Hidden<N>> {
    let h1 = plane.eval(q1);
    let h2 = plane.eval(q2);
    let front1 = h1.sign() == Sign::Positive;
    let front2 = h2.sign() == Sign::Positive;
    match (front1, front2) {
        (true, true) => None,
        (false, false) => Some(Hidden::Interval(N::zero(), N::one())),
        _ => {
            let t = h1.clone() / (h1 - h2);
            if front1 {
                Some(Hidden::Interval(t, N::one()))
            } else {
                Some(Hidden::Interval(N::zero(), t))
            }
        }
    }
}

/// The shadow function of a point: what each occluder hides of the light,
/// the union, and what is left (docs/geometry.md, section 4).
#[derive(Debug, Clone, PartialEq)]
pub struct ShadowFunction<N> {
    /// Per occluder, in order.
    pub per_occluder: Vec<Hidden<N>>,
    /// The union of the hidden intervals: disjoint closed intervals, sorted.
    pub hidden: Vec<(N, N)>,
    /// The visible parts of [0, 1]: the complement of `hidden`, as sorted
    /// intervals (open where they meet a hidden interval).
    pub visible: Vec<(N, N)>,
    /// The visible fraction of the light (exact; the parameter is affine in
    /// arc length, so this is also the fraction of the tube's length).
    pub visible_fraction: N,
}

impl<N: Scalar> ShadowFunction<N> {
    /// The combined class: umbra when the hidden intervals cover [0, 1], lit
    /// when nothing is hidden, penumbra otherwise.
    pub fn class(&self) -> crate::shadow::direct::PointClass {
        use crate::shadow::direct::PointClass;
        match self.hidden.as_slice() {
            [] => PointClass::Lit,
            [(a, b)] if a.sign() == Sign::Zero && b.cmp_to(&N::one()) == Ordering::Equal => {
                PointClass::Umbra
            }
            _ => PointClass::Penumbra,
        }
    }
}

/// The shadow function of `p` for several occluders.
pub fn shadow_function<N: Scalar>(
    occluders: &[&ConvexPolyhedron<N>],
    p: &Point3<N>,
    q1: &Point3<N>,
    q2: &Point3<N>,
) -> ShadowFunction<N> {
    let per_occluder: Vec<Hidden<N>> = occluders
        .iter()
        .map(|o| hidden_interval(o, p, q1, q2))
        .collect();
    ShadowFunction::from_hidden(per_occluder)
}

impl<N: Scalar> ShadowFunction<N> {
    /// The union, complement and visible fraction of given hidden intervals.
    pub fn from_hidden(per_occluder: Vec<Hidden<N>>) -> Self {
        let mut ivs: Vec<(N, N)> = per_occluder
            .iter()
            .filter_map(|h| match h {
                Hidden::Nothing => None,
                Hidden::Interval(a, b) => Some((a.clone(), b.clone())),
            })
            .collect();
        ivs.sort_by(|x, y| x.0.cmp_to(&y.0));
        let mut hidden: Vec<(N, N)> = Vec::new();
        for (a, b) in ivs {
            match hidden.last_mut() {
                Some(last) if a.cmp_to(&last.1) != Ordering::Greater => {
                    if b.cmp_to(&last.1) == Ordering::Greater {
                        last.1 = b;
                    }
                }
                _ => hidden.push((a, b)),
            }
        }
        let mut visible = Vec::new();
        let mut cur = N::zero();
        for (a, b) in &hidden {
            if a.cmp_to(&cur) == Ordering::Greater {
                visible.push((cur.clone(), a.clone()));
            }
            cur = b.clone();
        }
        if cur.cmp_to(&N::one()) == Ordering::Less {
            visible.push((cur, N::one()));
        }
        let mut visible_fraction = N::zero();
        for (a, b) in &visible {
            visible_fraction = visible_fraction + (b.clone() - a.clone());
        }
        ShadowFunction {
            per_occluder,
            hidden,
            visible,
            visible_fraction,
        }
    }
}
