//! The string construction and the hull/intersection construction give the
//! same loops exactly, and umbra ⊆ penumbra, on randomly generated scenes in
//! the projection regime: prisms over convex polygons (points on a parabola),
//! frustums and tetrahedra, under random exact affine maps, with random lights
//! above, including lights parallel to the floor and point lights.

mod common;

use penumbra::kernel::{Point3, Rational, Scalar};
use penumbra::{scene_shadows, Case, Construction, ConvexPolyhedron, Light, Occluder, Scene};
use proptest::prelude::*;

fn q(n: i64, d: i64) -> Rational {
    Rational::new(n.into(), d.into())
}

fn p3(x: Rational, y: Rational, z: Rational) -> Point3<Rational> {
    Point3::new(x, y, z)
}

/// A prism over the polygon of points (t, t^2 / 4) for the given distinct
/// sorted t (convex position), between heights z0 < z1.
/// Vertices and faces of a generated occluder.
type Mesh = (Vec<Point3<Rational>>, Vec<Vec<usize>>);

fn prism(ts: &[i64], z0: Rational, z1: Rational) -> Mesh {
    let n = ts.len();
    let mut v = Vec::new();
    for z in [&z0, &z1] {
        for &t in ts {
            v.push(p3(q(t, 1), q(t * t, 4), z.clone()));
        }
    }
    // The base polygon (t, t^2/4) in increasing t is counter-clockwise seen from +z
    // (the parabola bends upward, so consecutive turns are left turns).
    let bottom: Vec<usize> = (0..n).rev().collect();
    let top: Vec<usize> = (n..2 * n).collect();
    let mut faces = vec![bottom, top];
    for i in 0..n {
        let j = (i + 1) % n;
        faces.push(vec![i, j, n + j, n + i]);
    }
    (v, faces)
}

fn tetra(a: [i64; 3], b: [i64; 3], c: [i64; 3], d: [i64; 3]) -> Option<Mesh> {
    let v: Vec<Point3<Rational>> = [a, b, c, d]
        .iter()
        .map(|p| p3(q(p[0], 1), q(p[1], 1), q(p[2], 1)))
        .collect();
    let vol = v[1]
        .sub(&v[0])
        .cross(&v[2].sub(&v[0]))
        .dot(&v[3].sub(&v[0]));
    let faces = match vol.sign() {
        penumbra::kernel::Sign::Zero => return None,
        penumbra::kernel::Sign::Positive => {
            vec![vec![0, 2, 1], vec![0, 1, 3], vec![1, 2, 3], vec![0, 3, 2]]
        }
        penumbra::kernel::Sign::Negative => {
            vec![vec![0, 1, 2], vec![0, 3, 1], vec![1, 3, 2], vec![0, 2, 3]]
        }
    };
    Some((v, faces))
}

/// Applies x -> M x + t with M lower-unitriangular-ish (shear, keeps z order)
/// scaled, so the occluder stays between floor and light.
fn shear(v: &mut [Point3<Rational>], sx: Rational, sy: Rational, lift: Rational) {
    for p in v.iter_mut() {
        let x = p.x.clone() + sx.clone() * p.z.clone();
        let y = p.y.clone() + sy.clone() * p.z.clone();
        *p = p3(x, y, p.z.clone() + lift.clone());
    }
}

fn floor() -> penumbra::Receiver<Rational> {
    let v = vec![
        p3(q(-60, 1), q(-60, 1), q(0, 1)),
        p3(q(60, 1), q(-60, 1), q(0, 1)),
        p3(q(60, 1), q(60, 1), q(0, 1)),
        p3(q(-60, 1), q(60, 1), q(0, 1)),
    ];
    penumbra::validate_receiver("floor", v).unwrap()
}

fn small_receiver(cx: i64, cy: i64, r: i64) -> penumbra::Receiver<Rational> {
    let v = vec![
        p3(q(cx - r, 2), q(cy - r, 2), q(0, 1)),
        p3(q(cx + r, 2), q(cy - r, 2), q(0, 1)),
        p3(q(cx + r, 2), q(cy + r, 2), q(0, 1)),
        p3(q(cx - r, 2), q(cy + r, 2), q(0, 1)),
    ];
    penumbra::validate_receiver("small", v).unwrap()
}

fn check_scene(occ: Mesh, light: Light<Rational>, small: (i64, i64, i64)) {
    let poly = ConvexPolyhedron::new(occ.0, occ.1).expect("generated polyhedron is valid");
    let scene = Scene {
        light,
        occluders: vec![Occluder {
            name: "v".into(),
            polyhedron: poly,
        }],
        receivers: vec![floor(), small_receiver(small.0, small.1, small.2)],
        optics: Default::default(),
    };
    let pairs = scene_shadows(&scene, Construction::HullIntersection).expect("pipeline");
    for p in &pairs {
        assert_ne!(
            p.case,
            Case::Unsupported,
            "generated scenes are in the projection regime"
        );
        assert!(
            p.detail.is_some() || p.case == Case::None,
            "projection regime expected"
        );
    }
    common::check_invariants(&scene);
}

fn light_strategy() -> impl Strategy<Value = Light<Rational>> {
    (
        -20i64..20,
        -20i64..20,
        -20i64..20,
        -20i64..20,
        0i64..4,
        0i64..3,
    )
        .prop_map(|(x1, y1, x2, y2, dz, kind)| {
            let h = q(12, 1);
            let q1 = p3(q(x1, 2), q(y1, 2), h.clone());
            let q2 = match kind {
                0 => q1.clone(),                               // point light
                1 => p3(q(x2, 2), q(y2, 2), h.clone()),        // parallel to the floor
                _ => p3(q(x2, 2), q(y2, 2), h + q(dz + 1, 1)), // tilted
            };
            Light { q1, q2 }
        })
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: common::cases(100),
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn prisms_strings_equal_hull(
        mut ts in proptest::collection::btree_set(-6i64..7, 3..7).prop_map(|s| s.into_iter().collect::<Vec<_>>()),
        z0 in 0i64..4, dz in 1i64..5, sx in -3i64..4, sy in -3i64..4,
        light in light_strategy(), small in (-20i64..20, -20i64..20, 1i64..8),
    ) {
        ts.sort();
        let (mut v, f) = prism(&ts, q(z0, 2), q(z0 + dz, 2));
        shear(&mut v, q(sx, 4), q(sy, 4), q(0, 1));
        check_scene((v, f), light, small);
    }

    #[test]
    fn tetrahedra_strings_equal_hull(
        a in proptest::array::uniform3(-6i64..7), b in proptest::array::uniform3(-6i64..7),
        c in proptest::array::uniform3(-6i64..7), d in proptest::array::uniform3(-6i64..7),
        light in light_strategy(), small in (-20i64..20, -20i64..20, 1i64..8),
    ) {
        // heights mapped into [0, 6] so the tetrahedron stays below the light (z = 12)
        let lift = |p: [i64; 3]| [p[0], p[1], (p[2] + 6) / 2];
        if let Some(t) = tetra(lift(a), lift(b), lift(c), lift(d)) {
            check_scene(t, light, small);
        }
    }
}

/// The same checks over the f64 kernel must at least run without error on a
/// plain scene and stay close to the exact loops.
#[test]
fn f64_kernel_runs_the_same_algorithms() {
    let scene = Scene::from_json(penumbra::DEFAULT_SCENE).unwrap();
    let exact = scene_shadows(&scene, Construction::HullIntersection).unwrap();
    let fast = scene_shadows(&scene.convert::<f64>(), Construction::HullIntersection).unwrap();
    for (e, f) in exact.iter().zip(&fast) {
        assert_eq!(e.case, f.case);
        assert_eq!(e.penumbra.len(), f.penumbra.len());
        for (a, b) in e.penumbra.iter().zip(&f.penumbra) {
            let d = (a.x.to_f64() - b.x).abs()
                + (a.y.to_f64() - b.y).abs()
                + (a.z.to_f64() - b.z).abs();
            assert!(d < 1e-9, "f64 vertex {b:?} far from exact {a:?}");
        }
    }
}

/// Any configuration: occluders that reach above the light or cross the
/// floor, checked against the per-point definition (the projection method
/// does not apply, so only the volume construction runs).
fn check_general(occ: Mesh, light: Light<Rational>, small: (i64, i64, i64)) {
    let Ok(poly) = ConvexPolyhedron::new(occ.0, occ.1) else {
        return;
    };
    // the scene rules: light endpoints outside, segment not meeting V
    if penumbra::shadow::silhouette(&poly, &light.q1).is_err()
        || penumbra::shadow::silhouette(&poly, &light.q2).is_err()
    {
        return;
    }
    if penumbra::shadow::segment_meets(&poly, &light.q1, &light.q2) {
        return;
    }
    let scene = Scene {
        light,
        occluders: vec![Occluder {
            name: "v".into(),
            polyhedron: poly,
        }],
        receivers: vec![floor(), small_receiver(small.0, small.1, small.2)],
        optics: Default::default(),
    };
    common::check_invariants(&scene);
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn tetrahedra_any_configuration(
        a in proptest::array::uniform3(-6i64..7), b in proptest::array::uniform3(-6i64..7),
        c in proptest::array::uniform3(-6i64..7), d in proptest::array::uniform3(-6i64..7),
        light in light_strategy(), small in (-20i64..20, -20i64..20, 1i64..8),
    ) {
        // heights in [-6, 18]: reaching above the light (z >= 12) or below the floor
        let lift = |p: [i64; 3]| [p[0], p[1], 2 * p[2] + 6];
        if let Some(t) = tetra(lift(a), lift(b), lift(c), lift(d)) {
            check_general(t, light, small);
        }
    }

    #[test]
    fn tall_prisms_any_configuration(
        ts in proptest::collection::btree_set(-6i64..7, 3..6).prop_map(|s| s.into_iter().collect::<Vec<_>>()),
        z0 in -6i64..6, dz in 1i64..30, sx in -3i64..4, sy in -3i64..4,
        light in light_strategy(), small in (-20i64..20, -20i64..20, 1i64..8),
    ) {
        let (mut v, f) = prism(&ts, q(z0, 1), q(z0 + dz, 1));
        shear(&mut v, q(sx, 4), q(sy, 4), q(0, 1));
        check_general((v, f), light, small);
    }
}
