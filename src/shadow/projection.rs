//! Central projection of silhouette contours onto a receiver plane (C_k').
//!
//! Seed, section 9.6.3: C_k' is the projection of C_k onto the receiving face
//! F from Q_k. It is the exact shadow U(Q_k) on the receiver plane only in the
//! *projection regime* (docs/geometry.md, section 2), which this module tests:
//! every vertex v of V has `0 <= h(v) < min(h(Q1), h(Q2))`, where h is the
//! receiver plane's signed distance (positive on the lit side). The lower
//! bound matters: a part of V behind the plane would project to points its
//! shadow never reaches (docs/geometry.md, section 2, the correction).
//!
//! # Invariants
//! The projected contour is a strictly convex counter-clockwise polygon of the
//! receiver chart (the silhouette is counter-clockwise seen from Q_k, the
//! receiver is counter-clockwise seen from its lit side where Q_k is, and a
//! central projection onto a plane seen from the centre keeps that). Every kept
//! vertex remembers the polyhedron vertex it is the image of.
//!
//! Predicates: exact sign of plane evaluations; constructions: central
//! projection and the receiver chart.

use crate::kernel::constructions::{central_projection, Chart};
use crate::kernel::{orient2d, Point2, Point3, Scalar, Sign};
use crate::model::polyhedron::ConvexPolyhedron;
use crate::shadow::silhouette::Silhouette;

/// A projected contour C_k' in the receiver chart.
#[derive(Debug, Clone)]
pub struct ProjectedContour<N> {
    /// Strictly convex counter-clockwise polygon.
    pub points: Vec<Point2<N>>,
    /// For each point, the index of the polyhedron vertex it is the image of.
    pub sources: Vec<usize>,
}

/// Where an occluder lies relative to the projection regime of a receiver.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Regime {
    /// Strictly behind the receiver plane: it casts nothing on it.
    Behind,
    /// The projection method applies.
    Projection,
    /// Outside the regime; the string says why.
    Outside(String),
}

/// Classifies the occluder against the receiver plane (given by `chart`) for
/// the light endpoints `q1`, `q2` (both assumed strictly on the lit side).
pub fn regime<N: Scalar>(
    chart: &Chart<N>,
    poly: &ConvexPolyhedron<N>,
    q1: &Point3<N>,
    q2: &Point3<N>,
) -> Regime {
    let plane = chart.plane();
    let h1 = plane.eval(q1);
    let h2 = plane.eval(q2);
    let hmin = crate::kernel::min_of(h1, h2);
    let mut all_behind = true;
    let mut below = false;
    let mut too_high = false;
    for v in poly.vertices() {
        let h = plane.eval(v);
        match h.sign() {
            Sign::Negative => below = true,
            _ => all_behind = false,
        }
        if h.cmp_to(&hmin) != std::cmp::Ordering::Less {
            too_high = true;
        }
    }
    if all_behind {
        Regime::Behind
    } else if below {
        Regime::Outside("the occluder crosses the receiver plane".into())
    } else if too_high {
        Regime::Outside(
            "the occluder reaches as high above the receiver plane as a light endpoint".into(),
        )
    } else {
        Regime::Projection
    }
}

/// Projects the silhouette `sil` of `poly` from `q` onto the chart's plane.
///
/// Must only be called in the projection regime; returns `None` if a vertex
/// cannot be projected (its ray is parallel to the plane) or the result is not
/// a strictly convex counter-clockwise polygon, which the regime excludes.
pub fn project_contour<N: Scalar>(
    chart: &Chart<N>,
    poly: &ConvexPolyhedron<N>,
    sil: &Silhouette,
    q: &Point3<N>,
) -> Option<ProjectedContour<N>> {
    let mut points = Vec::with_capacity(sil.loop_vertices.len());
    let mut sources = Vec::with_capacity(sil.loop_vertices.len());
    for &v in &sil.loop_vertices {
        let p = central_projection(chart.plane(), q, &poly.vertices()[v])?;
        points.push(chart.to_chart(&p));
        sources.push(v);
    }
    // Usually every turn is strictly to the left: then no vertex goes
    // straight on and the contour is strictly convex (the checks below, in
    // one pass).
    let n = points.len();
    let left = |i: usize| {
        orient2d(&points[(i + n - 1) % n], &points[i], &points[(i + 1) % n]) == Sign::Positive
    };
    if n >= 3 && (0..n).all(left) {
        return Some(ProjectedContour { points, sources });
    }
    // Drop vertices where the contour goes straight on (collinear images).
    let mut changed = true;
    while changed && points.len() > 3 {
        changed = false;
        let n = points.len();
        for i in 0..n {
            if orient2d(&points[(i + n - 1) % n], &points[i], &points[(i + 1) % n]) == Sign::Zero {
                points.remove(i);
                sources.remove(i);
                changed = true;
                break;
            }
        }
    }
    let n = points.len();
    let convex = n >= 3
        && (0..n).all(|i| {
            orient2d(&points[i], &points[(i + 1) % n], &points[(i + 2) % n]) == Sign::Positive
        });
    if !convex {
        return None;
    }
    Some(ProjectedContour { points, sources })
}
