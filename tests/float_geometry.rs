//! Geometry built in binary64 (a box or a wall rotated with `cos` and `sin`)
//! is almost never exactly planar. Occluders given as `{"name": ..., "hull":
//! [[x, y, z], ...]}` are the exact convex hull of the points: as vertices
//! and faces the box is refused, as a hull it validates, and its loops are
//! those of the exact hull of the same points built directly. Receivers
//! with `"plane_through": [i, j, k]` take the plane through three vertices
//! and the others' exact projections onto it.

use penumbra::io::scene::parse_scene;
use penumbra::kernel::{Point3, Rational};
use penumbra::{
    convex_hull_3d, scene_shadows, Construction, HullFaces, Occluder, Scene, SceneProblem,
};
use serde_json::json;

/// The corners of the box [0,1] x [0,2] x [1,2] turned by `a` radians about
/// the z axis and by `b` about the x axis, in binary64.
fn rotated_box(a: f64, b: f64) -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    for &(x, y, z) in &[
        (0.0, 0.0, 1.0),
        (1.0, 0.0, 1.0),
        (1.0, 2.0, 1.0),
        (0.0, 2.0, 1.0),
        (0.0, 0.0, 2.0),
        (1.0, 0.0, 2.0),
        (1.0, 2.0, 2.0),
        (0.0, 2.0, 2.0),
    ] {
        let (x1, y1) = (x * a.cos() - y * a.sin(), x * a.sin() + y * a.cos());
        let (y2, z2) = (
            y1 * b.cos() - (z - 1.5) * b.sin(),
            y1 * b.sin() + (z - 1.5) * b.cos(),
        );
        out.push([x1, y2, z2 + 1.5]);
    }
    out
}

const FACES: [[usize; 4]; 6] = [
    [0, 3, 2, 1],
    [4, 5, 6, 7],
    [0, 1, 5, 4],
    [1, 2, 6, 5],
    [2, 3, 7, 6],
    [3, 0, 4, 7],
];

fn scene_json(occluder: serde_json::Value) -> String {
    json!({
        "light": { "q1": [-1, 0.5, 10], "q2": [3, 1, 10.5] },
        "occluders": [occluder],
        "receivers": [
            { "name": "floor", "vertices": [[-20, -20, 0], [20, -20, 0], [20, 20, 0], [-20, 20, 0]] }
        ]
    })
    .to_string()
}

#[test]
fn a_rotated_float_box_is_refused_as_a_mesh_and_accepted_as_a_hull() {
    let pts = rotated_box(0.3, 0.2);
    let mesh = scene_json(json!({ "name": "box", "vertices": pts, "faces": FACES }));
    let problems = Scene::from_json(&mesh).expect_err("binary64 rotation is not exactly planar");
    let text = problems[0].to_string();
    assert!(text.contains("is not planar"), "{text}");
    assert!(
        text.contains("\"hull\""),
        "the message points to the hull form: {text}"
    );

    let hull = scene_json(json!({ "name": "box", "hull": pts }));
    let scene = Scene::from_json(&hull).expect("the hull of the points is valid");
    let poly = &scene.occluders[0].polyhedron;
    // every point is a vertex; a side that is not exactly planar (the mesh
    // form was refused for one) splits into triangles, so there are more
    // than six faces
    assert_eq!(poly.vertices().len(), 8);
    assert!(poly.faces().len() > 6, "{} faces", poly.faces().len());

    // the same loops as the exact hull of the same points, built directly
    let exact: Vec<Point3<Rational>> = pts
        .iter()
        .map(|p| {
            let r = |v: f64| Rational::from_float(v).unwrap();
            Point3::new(r(p[0]), r(p[1]), r(p[2]))
        })
        .collect();
    let direct = Scene {
        light: scene.light.clone(),
        occluders: vec![Occluder {
            name: "box".into(),
            polyhedron: convex_hull_3d(&exact, HullFaces::Merged).expect("a hull"),
        }],
        receivers: scene.receivers.clone(),
        optics: Default::default(),
    };
    let a = scene_shadows(&scene, Construction::HullIntersection).unwrap();
    let b = scene_shadows(&direct, Construction::HullIntersection).unwrap();
    assert_eq!(a.len(), 1);
    assert_eq!(a[0].case, b[0].case);
    assert_eq!(a[0].penumbra, b[0].penumbra);
    assert_eq!(a[0].umbra, b[0].umbra);
    assert!(!a[0].penumbra.is_empty());
}

#[test]
fn coplanar_hull_points_merge_into_one_face() {
    // the axis-aligned box as a hull, with extra points in the middle of
    // its top face, on a bottom edge and inside it: six quadrilateral
    // faces, the extra points absorbed
    let mut pts: Vec<[f64; 3]> = rotated_box(0.0, 0.0);
    pts.extend([[0.5, 1.0, 2.0], [0.5, 0.0, 1.0], [0.5, 0.5, 1.5]]);
    let scene = Scene::from_json(&scene_json(json!({ "name": "box", "hull": pts }))).unwrap();
    let poly = &scene.occluders[0].polyhedron;
    assert_eq!(poly.faces().len(), 6);
    assert_eq!(poly.vertices().len(), 8);
}

#[test]
fn hull_documents_round_trip_and_bad_hulls_are_named() {
    let pts = rotated_box(0.7, 0.1);
    let text = scene_json(json!({ "name": "box", "hull": pts }));
    let desc = parse_scene(&text).unwrap();
    assert!(desc.occluders[0].hull && desc.occluders[0].faces.is_empty());
    let again = parse_scene(&desc.to_json().to_string()).unwrap();
    assert_eq!(again, desc);

    // flat points: no hull of positive volume, named by occluder
    let flat =
        scene_json(json!({ "name": "slab", "hull": [[0, 0, 1], [1, 0, 1], [0, 1, 1], [1, 1, 1]] }));
    let problems = Scene::from_json(&flat).unwrap_err();
    assert!(
        matches!(&problems[0], SceneProblem::Hull { index: 0, name, .. } if name == "slab"),
        "{problems:?}"
    );
    assert_eq!(problems[0].path(), "occluders[0]");

    // hull beside vertices or faces is a format error
    let both = scene_json(json!({ "name": "box", "hull": pts, "faces": FACES }));
    let e = parse_scene(&both).unwrap_err();
    assert!(e.to_string().contains("either by \"hull\""), "{e}");
}

/// A wall in the plane x = 3 turned by `a` about the z axis and tilted by
/// `b` about the y axis (binary64).
fn rotated_wall(a: f64, b: f64) -> Vec<[f64; 3]> {
    [(-5.0, 0.0), (5.0, 0.0), (5.0, 6.0), (-5.0, 6.0)]
        .iter()
        .map(|&(y, z)| {
            let (x, y) = (3.0 * a.cos() - y * a.sin(), 3.0 * a.sin() + y * a.cos());
            let (x, z) = (x * b.cos() + z * b.sin(), -x * b.sin() + z * b.cos());
            [x, y, z]
        })
        .collect()
}

#[test]
fn a_rotated_float_wall_gets_its_plane_through_three_vertices() {
    // the wall faces -x (towards the origin) after the turn: its vertices
    // are listed counter-clockwise seen from there
    let wall: Vec<[f64; 3]> = rotated_wall(0.4, 0.1).into_iter().rev().collect();
    let box_pts = rotated_box(0.0, 0.0);
    let scene = |receiver: serde_json::Value| {
        json!({
            "light": { "q1": [-6, 0.5, 4], "q2": [-6, 1.5, 4.5] },
            "occluders": [{ "name": "box", "hull": box_pts }],
            "receivers": [receiver]
        })
        .to_string()
    };
    let plain = scene(json!({ "name": "wall", "vertices": wall }));
    let problems = Scene::from_json(&plain).expect_err("the float wall is not exactly planar");
    assert!(
        problems[0].to_string().contains("plane_through"),
        "{}",
        problems[0]
    );

    let text = scene(json!({ "name": "wall", "vertices": wall, "plane_through": [0, 1, 2] }));
    let s = Scene::from_json(&text).expect("valid with its plane through three vertices");
    let rec = &s.receivers[0];
    let exact = |p: &[f64; 3]| {
        let r = |v: f64| Rational::from_float(v).unwrap();
        Point3::new(r(p[0]), r(p[1]), r(p[2]))
    };
    // the three named vertices are kept, the fourth is moved onto their plane
    for (v, w) in rec.vertices.iter().zip(&wall).take(3) {
        assert_eq!(*v, exact(w));
    }
    assert_ne!(rec.vertices[3], exact(&wall[3]));
    let plane = penumbra::kernel::constructions::Plane::through(
        &rec.vertices[0],
        &rec.vertices[1],
        &rec.vertices[2],
    );
    assert!(rec
        .vertices
        .iter()
        .all(|v| plane.eval(v) == Rational::from_integer(0.into())));
    // ... by less than 1e-12 (the float wall was planar up to rounding)
    let d = rec.vertices[3].sub(&exact(&wall[3]));
    let len2 = d.dot(&d);
    assert!(len2 < Rational::new(1.into(), num_bigint::BigInt::from(10).pow(24)));
    // and it takes a shadow
    let pairs = scene_shadows(&s, Construction::HullIntersection).unwrap();
    assert!(!pairs[0].penumbra.is_empty(), "{:?}", pairs[0].case);
    // written back with the same field, read again the same
    let desc = parse_scene(&text).unwrap();
    assert_eq!(desc.receivers[0].plane_through, Some([0, 1, 2]));
    assert_eq!(parse_scene(&desc.to_json().to_string()).unwrap(), desc);

    // bad indices and collinear vertices are named
    for (ijk, what) in [
        (json!([0, 1, 9]), "out of range"),
        (json!([0, 1]), "three vertex indices"),
    ] {
        let t = scene(json!({ "name": "wall", "vertices": wall, "plane_through": ijk }));
        let e = match Scene::from_json(&t) {
            Err(p) => p[0].to_string(),
            Ok(_) => panic!("accepted {ijk}"),
        };
        assert!(e.contains(what), "{e}");
    }
}
