//! Named regression tests for wrong answers found while building penumbra.

use penumbra::kernel::{Point3, Rational};
use penumbra::{convex_hull_3d, scene_shadows, Construction, HullFaces, Light, Occluder, Scene};

/// Found by `penumbra bench`: on the f64 path, a silhouette-edge plane was
/// oriented by one of its own edge's endpoints (zero in exact arithmetic,
/// rounding noise in f64), so planes came out flipped and the early
/// rejection reported `none` for receivers inside the penumbra. Exact and
/// f64 must agree on the case of this plain, non-degenerate scene: a hull of
/// 100 binary64 points on a sphere over a floor.
#[test]
fn f64_cone_planes_are_not_oriented_by_their_own_edge() {
    let n = 100;
    let pts: Vec<Point3<Rational>> = (0..n)
        .map(|i| {
            let z = 1.0 - (2.0 * i as f64 + 1.0) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = i as f64 * 2.399_963_229_728_653;
            let c = |x: f64| Rational::from_float(x).unwrap();
            Point3::new(c(r * phi.cos()), c(r * phi.sin()), c(z + 3.0))
        })
        .collect();
    let poly = convex_hull_3d(&pts, HullFaces::Merged).unwrap();
    let r = |x: i64| Rational::from_integer(x.into());
    let floor = penumbra::validate_receiver(
        "floor",
        vec![
            Point3::new(r(-20), r(-20), r(0)),
            Point3::new(r(20), r(-20), r(0)),
            Point3::new(r(20), r(20), r(0)),
            Point3::new(r(-20), r(20), r(0)),
        ],
    )
    .unwrap();
    let tile = |cx: i64, cy: i64| {
        penumbra::validate_receiver(
            "tile",
            vec![
                Point3::new(r(cx - 1), r(cy - 1), r(0)),
                Point3::new(r(cx + 1), r(cy - 1), r(0)),
                Point3::new(r(cx + 1), r(cy + 1), r(0)),
                Point3::new(r(cx - 1), r(cy + 1), r(0)),
            ],
        )
        .unwrap()
    };
    let mut receivers = vec![floor];
    for (cx, cy) in [(0, 0), (1, 0), (0, 1), (-1, -1), (2, 2)] {
        receivers.push(tile(cx, cy));
    }
    let mut checked = 0;
    for (x1, y1, x2, y2) in [
        (-1, 0, 2, 1),
        (0, 0, 1, 0),
        (-2, -1, 1, 2),
        (1, 1, 1, -1),
        (-3, 2, 3, -2),
    ] {
        let scene = Scene {
            light: Light {
                q1: Point3::new(r(x1), r(y1), r(8)),
                q2: Point3::new(r(x2), r(y2), r(9)),
            },
            occluders: vec![Occluder {
                name: "sphere".into(),
                polyhedron: poly.clone(),
            }],
            receivers: receivers.clone(),
            optics: Default::default(),
        };
        let exact = scene_shadows(&scene, Construction::HullIntersection).unwrap();
        let fast = scene_shadows(&scene.convert::<f64>(), Construction::HullIntersection).unwrap();
        for (e, f) in exact.iter().zip(&fast) {
            assert_eq!(
                e.case, f.case,
                "light ({x1},{y1})-({x2},{y2}), receiver {}",
                e.receiver
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 30);
}

/// Found by the `scene_json` fuzz target: a scene with a repeated receiver
/// name and another problem. `Scene::from_json` reads past a repeated name
/// so that `validate` reports every problem: the repeated name comes first,
/// then the second receiver's own problem. Its five vertices are not in one
/// plane: (-9, 30, 0), (9, 30, 0) and (9, -9, -1/2) span the plane
/// z = (y - 30) / 78, on which (9, 9, -1/2) would need z = -21/78. (The
/// fuzz check had expected the repeated name alone.)
#[test]
fn a_repeated_name_comes_first_and_the_other_problems_follow() {
    use penumbra::io::scene::SceneErrorKind;
    use penumbra::SceneProblem;
    let text = r#"{"format":"penumbra-scene/1","light":{"q1":["1/3",4,8],"q2":["1/3","-5/2",8]},
 "occluders":[{"name":"tet","vertices":[[0,0,1],[2,0,1],[0,2,1],[1,0,"3.5"]],"faces":[[0,2,1],[0,1,3],[1,2,3],[0,3,2]]}],
 "receivers":[{"name":"ramp","vertices":[[-9,-9,0],[9,-9,"-1/2"],[9,9,"-1/2"],[-9,8,0]]},
              {"name":"wall","vertices":[[-9,30,0],[9,30,0],[9,-9,"-1/2"],[9,9,"-1/2"],[-9,8,0]]},
              {"name":"wall","vertices":[[-9,30,0],[9,30,0],[9,30,9],[-9,30,9]]}]}"#;
    let problems = Scene::from_json(text).unwrap_err();
    assert_eq!(problems.len(), 2, "{problems:?}");
    assert!(
        matches!(&problems[0], SceneProblem::Parse(e)
            if e.path == "receivers[2].name"
                && matches!(&e.kind, SceneErrorKind::DuplicateName { name, .. } if name == "wall")),
        "{problems:?}"
    );
    assert!(
        matches!(&problems[1], SceneProblem::Receiver { index: 1, name, .. } if name == "wall"),
        "{problems:?}"
    );
    // the strict parser stops at the repeated name
    let strict = penumbra::io::scene::parse_scene(text).unwrap_err();
    assert_eq!(problems[0], SceneProblem::Parse(strict));
}
