//! The filtered kernel against the exact kernel: identical pairs, field by
//! field, for every construction.

use penumbra::kernel::{Filtered, Point2, Point3, Rational, Scalar};
use penumbra::{scene_shadows, Construction, PairOptions, PairShadow, Scene};

pub fn exact2(v: &[Point2<Filtered>]) -> Vec<Point2<Rational>> {
    v.iter()
        .map(|p| Point2::new(p.x.to_rational().unwrap(), p.y.to_rational().unwrap()))
        .collect()
}

pub fn exact3(v: &[Point3<Filtered>]) -> Vec<Point3<Rational>> {
    v.iter()
        .map(|p| {
            Point3::new(
                p.x.to_rational().unwrap(),
                p.y.to_rational().unwrap(),
                p.z.to_rational().unwrap(),
            )
        })
        .collect()
}

/// Asserts that the filtered pairs equal the exact ones, field by field.
pub fn assert_same(what: &str, f: &[PairShadow<Filtered>], e: &[PairShadow<Rational>]) {
    assert_eq!(f.len(), e.len(), "{what}");
    for (a, b) in f.iter().zip(e) {
        let w = format!("{what}, receiver {} occluder {}", b.receiver, b.occluder);
        assert_eq!((a.receiver, a.occluder), (b.receiver, b.occluder), "{w}");
        assert_eq!(a.case, b.case, "{w}");
        assert_eq!(a.reason, b.reason, "{w}");
        assert_eq!(exact3(&a.penumbra), b.penumbra, "{w}: penumbra");
        assert_eq!(exact3(&a.umbra), b.umbra, "{w}: umbra");
        assert_eq!(exact2(&a.penumbra_chart), b.penumbra_chart, "{w}");
        assert_eq!(exact2(&a.umbra_chart), b.umbra_chart, "{w}");
        assert_eq!(a.detail.is_some(), b.detail.is_some(), "{w}");
        if let (Some(da), Some(db)) = (&a.detail, &b.detail) {
            assert_eq!(exact2(&da.c1.points), db.c1.points, "{w}: c1");
            assert_eq!(da.c1.sources, db.c1.sources, "{w}: c1");
            assert_eq!(exact2(&da.c2.points), db.c2.points, "{w}: c2");
            assert_eq!(da.c2.sources, db.c2.sources, "{w}: c2");
            assert_eq!(exact2(&da.penumbra), db.penumbra, "{w}");
            assert_eq!(exact2(&da.umbra), db.umbra, "{w}");
        }
    }
}

pub const CONSTRUCTIONS: [Construction; 3] = [
    Construction::HullIntersection,
    Construction::Strings,
    Construction::Volumes,
];

/// Runs every construction in both kernels; returns the case labels seen.
pub fn compare_scene(what: &str, scene: &Scene<Rational>) -> Vec<String> {
    let filtered = scene.convert::<Filtered>();
    let mut cases = Vec::new();
    for c in CONSTRUCTIONS {
        let e = scene_shadows(scene, c);
        let f = scene_shadows(&filtered, c);
        match (&f, &e) {
            (Ok(f), Ok(e)) => {
                assert_same(&format!("{what} ({c:?})"), f, e);
                cases.extend(e.iter().map(|p| p.case.as_str().to_string()));
                // The loops alone: the same pairs without the detail. (The
                // filtered kernel then defers fewer values, indexed
                // differently, and its recomputation must match.)
                let loops = scene_shadows(&filtered, PairOptions::loops(c))
                    .unwrap_or_else(|err| panic!("{what} ({c:?}), loops only: {err}"));
                assert!(loops.iter().all(|p| p.detail.is_none()), "{what} ({c:?})");
                let without: Vec<PairShadow<Rational>> = e
                    .iter()
                    .cloned()
                    .map(|mut p| {
                        p.detail = None;
                        p
                    })
                    .collect();
                assert_same(&format!("{what} ({c:?}), loops only"), &loops, &without);
            }
            (Err(fe), Err(ee)) => assert_eq!(fe, ee, "{what} ({c:?})"),
            _ => panic!("{what} ({c:?}): {:?} vs {:?}", f.is_ok(), e.is_ok()),
        }
    }
    cases
}
