//! Shared checks for the property tests: every invariant of a scene's pairs,
//! and the agreement of the independent paths on sampled points
//! (docs/verification.md).

#![allow(dead_code)]

pub mod hand;
pub mod kernels;

use penumbra::kernel::{Point2, Rational, Sign};
use penumbra::model::{contains, is_canonical_convex, region_contains};
use penumbra::shadow::{classify_direct, hidden_interval, inside_all, Hidden, PointClass};
use penumbra::{occluder_view, scene_shadows, Case, Construction, PairShadow, Scene};

/// Rational n/d.
pub fn q(n: i64, d: i64) -> Rational {
    Rational::new(n.into(), d.into())
}

/// The case count of a property: `PENUMBRA_PROPTEST_CASES`, else `default`.
pub fn cases(default: u32) -> u32 {
    std::env::var("PENUMBRA_PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// Every invariant of every pair, for all constructions.
pub fn check_invariants(scene: &Scene<Rational>) {
    let hull = scene_shadows(scene, Construction::HullIntersection).expect("hull construction");
    let strings = scene_shadows(scene, Construction::Strings).expect("string construction");
    let volumes = scene_shadows(scene, Construction::Volumes).expect("volume construction");
    for ((h, s), v) in hull.iter().zip(&strings).zip(&volumes) {
        for (other, name) in [(s, "strings"), (v, "volumes")] {
            assert_eq!(h.case, other.case, "{name}: case");
            assert_eq!(
                h.penumbra, other.penumbra,
                "{name}: penumbra (case {:?})",
                h.case
            );
            assert_eq!(h.umbra, other.umbra, "{name}: umbra (case {:?})", h.case);
        }
        if let (Some(hd), Some(sd)) = (&h.detail, &s.detail) {
            assert_eq!(hd.penumbra, sd.penumbra, "unclipped penumbra differs");
            assert_eq!(hd.umbra, sd.umbra, "unclipped umbra differs");
            assert!(region_contains(&hd.penumbra, &hd.c1.points));
            assert!(region_contains(&hd.penumbra, &hd.c2.points));
            assert!(region_contains(&hd.c1.points, &hd.umbra));
            assert!(region_contains(&hd.c2.points, &hd.umbra));
        }
        assert!(
            is_canonical_convex(&h.penumbra_chart),
            "penumbra not canonical"
        );
        assert!(is_canonical_convex(&h.umbra_chart), "umbra not canonical");
        assert!(
            region_contains(&h.penumbra_chart, &h.umbra_chart),
            "umbra not inside penumbra"
        );
        assert!(
            region_contains(&scene.receivers[h.receiver].polygon, &h.penumbra_chart),
            "penumbra off the receiver"
        );
        if h.case == Case::Point {
            assert_eq!(h.penumbra, h.umbra, "point light: umbra != penumbra");
        }
        let plane = scene.receivers[h.receiver].chart.plane();
        let lit = plane.side(&scene.light.q1) == Sign::Positive
            && plane.side(&scene.light.q2) == Sign::Positive;
        if h.case != Case::Unsupported && lit {
            agree_on_samples(scene, h);
        }
    }
}

/// The sample points of a pair: a 7 x 7 grid over the penumbra's box (a unit
/// box around the receiver's first vertex when empty), every loop vertex, edge
/// midpoints and points just off each edge.
pub fn samples(scene: &Scene<Rational>, pair: &PairShadow<Rational>) -> Vec<Point2<Rational>> {
    let mut out: Vec<Point2<Rational>> = Vec::new();
    for region in [&pair.penumbra_chart, &pair.umbra_chart] {
        let n = region.len();
        for i in 0..n {
            let a = &region[i];
            let b = &region[(i + 1) % n];
            out.push(a.clone());
            let mid = a.add(b).scale(&q(1, 2));
            let e = b.sub(a);
            let nrm = Point2::new(e.y.clone(), -e.x.clone()).scale(&q(1, 1000));
            out.push(mid.add(&nrm));
            out.push(mid.sub(&nrm));
            out.push(mid);
        }
    }
    let rec = &scene.receivers[pair.receiver];
    let base = if pair.penumbra_chart.is_empty() {
        &rec.polygon
    } else {
        &pair.penumbra_chart
    };
    let xs: Vec<&Rational> = base.iter().map(|p| &p.x).collect();
    let ys: Vec<&Rational> = base.iter().map(|p| &p.y).collect();
    let (x0, x1) = (
        (*xs.iter().min().unwrap()).clone(),
        (*xs.iter().max().unwrap()).clone(),
    );
    let (y0, y1) = (
        (*ys.iter().min().unwrap()).clone(),
        (*ys.iter().max().unwrap()).clone(),
    );
    let (dx, dy) = (&x1 - &x0 + q(2, 3), &y1 - &y0 + q(2, 3));
    for i in 0..=6 {
        for j in 0..=6 {
            out.push(Point2::new(
                &x0 - q(1, 3) + &dx * q(i, 6),
                &y0 - q(1, 3) + &dy * q(j, 6),
            ));
        }
    }
    out
}

/// On sampled points of the receiver: closed-loop membership, the volumes in
/// space, the shadow function and the direct definitions agree exactly.
pub fn agree_on_samples(scene: &Scene<Rational>, pair: &PairShadow<Rational>) {
    let poly = &scene.occluders[pair.occluder].polyhedron;
    let (q1, q2) = (&scene.light.q1, &scene.light.q2);
    let rec = &scene.receivers[pair.receiver];
    let view = occluder_view(pair.occluder, poly, &scene.light).unwrap();
    for s in samples(scene, pair) {
        if !contains(&rec.polygon, &s) {
            continue;
        }
        let p = rec.chart.lift(&s);
        let in_pen = contains(&pair.penumbra_chart, &s);
        let in_umb = contains(&pair.umbra_chart, &s);
        let hidden = hidden_interval(poly, &p, q1, q2);
        assert_eq!(
            in_pen,
            hidden != Hidden::Nothing,
            "loops vs shadow function (penumbra) at {s:?}: {hidden:?}"
        );
        assert_eq!(
            in_umb,
            hidden.is_all(),
            "loops vs shadow function (umbra) at {s:?}: {hidden:?}"
        );
        let expect = if in_umb {
            PointClass::Umbra
        } else if in_pen {
            PointClass::Penumbra
        } else {
            PointClass::Lit
        };
        assert_eq!(
            classify_direct(poly, &p, q1, q2),
            expect,
            "loops vs direct at {s:?}"
        );
        assert_eq!(
            inside_all(&view.volumes.penumbra, &p),
            in_pen,
            "loops vs penumbra volume at {s:?}"
        );
        assert_eq!(
            inside_all(view.volumes.umbra(), &p),
            in_umb,
            "loops vs umbra volume at {s:?}"
        );
    }
}
