//! The oracle (`penumbra::oracle`) on hand-made candidates, one kind of
//! defect each, with every expected figure computed by hand (in the
//! comments) rather than by the oracle's own code.

use penumbra::io::number::parse_exact_str;
use penumbra::io::output::shadows_json;
use penumbra::io::scene::parse_shadows;
use penumbra::kernel::Rational;
use penumbra::oracle::{check, sample_points, Region, Report, Tolerances};
use penumbra::{scene_shadows, Construction, Scene};
use serde_json::{json, Value};

/// The README scene: penumbra [-1, 5/4] x [0, 5/4] (area 45/16), umbra the
/// pentagon (0,0) (2/3,0) (2/3,10/9) (1/4,5/4) (0,5/4).
const CUBE: &str = r#"{"light":{"q1":[0,0,10],"q2":[4,0,10]},"occluders":[{"name":"box",
  "vertices":[[0,0,1],[1,0,1],[1,1,1],[0,1,1],[0,0,2],[1,0,2],[1,1,2],[0,1,2]],
  "faces":[[0,3,2,1],[4,5,6,7],[0,1,5,4],[1,2,6,5],[2,3,7,6],[3,0,4,7]]}],
  "receivers":[{"name":"floor","vertices":[[-10,-10,0],[10,-10,0],[10,10,0],[-10,10,0]]}]}"#;

/// The same cube over the tilted receiver z = x/10 - 2 (normal (-1/10, 0, 1)).
const TILTED: &str = r#"{"light":{"q1":[0,0,10],"q2":[4,0,10]},"occluders":[{"name":"box",
  "vertices":[[0,0,1],[1,0,1],[1,1,1],[0,1,1],[0,0,2],[1,0,2],[1,1,2],[0,1,2]],
  "faces":[[0,3,2,1],[4,5,6,7],[0,1,5,4],[1,2,6,5],[2,3,7,6],[3,0,4,7]]}],
  "receivers":[{"name":"slope","vertices":[[-10,-10,-3],[10,-10,-1],[10,10,-1],[-10,10,-3]]}]}"#;

fn q(s: &str) -> Rational {
    parse_exact_str(s).unwrap()
}

fn scene(text: &str) -> Scene<Rational> {
    Scene::from_json(text).unwrap()
}

/// The crate's own output for the scene, as JSON.
fn exact_doc(s: &Scene<Rational>) -> Value {
    let pairs = scene_shadows(s, Construction::HullIntersection).unwrap();
    shadows_json(s, &pairs, "exact")
}

fn run(s: &Scene<Rational>, doc: &Value, tol: &Tolerances) -> Report {
    let cand = parse_shadows(&doc.to_string()).expect("the candidate parses");
    check(s, &cand, tol)
}

/// Replaces the vertices of a loop (and drops its now stale `area_sq`).
fn set_loop(doc: &mut Value, pair: usize, region: &str, vertices: Value) {
    let r = &mut doc["pairs"][pair][region];
    r["vertices"] = vertices;
    if let Some(o) = r.as_object_mut() {
        o.remove("area_sq");
    }
}

fn kinds(r: &Report) -> Vec<&'static str> {
    r.all_defects().map(|d| d.kind()).collect()
}

fn sqr(a: Rational) -> Rational {
    &a * &a
}

#[test]
fn the_exact_candidate_passes_with_zero_error() {
    for text in [CUBE, TILTED, penumbra::DEFAULT_SCENE] {
        let s = scene(text);
        let tol = Tolerances {
            samples: 500,
            ..Tolerances::exact()
        };
        let r = run(&s, &exact_doc(&s), &tol);
        assert!(r.passed(), "{}", r.summary());
        assert!(r.notes.is_empty());
        for p in &r.pairs {
            assert!(p.case_agrees() && p.notes.is_empty(), "{}", r.summary());
            assert_eq!(p.samples.as_ref().unwrap().mismatched, 0);
            assert_eq!(p.samples.as_ref().unwrap().points, 500);
            for l in [p.penumbra.as_ref().unwrap(), p.umbra.as_ref().unwrap()] {
                assert!(l.sym_diff.as_ref().unwrap().is_zero());
                assert_eq!(l.candidate_area.as_ref(), Some(&l.exact_area));
                assert_eq!(l.intersection_area.as_ref(), Some(&l.exact_area));
                let h = l.hausdorff.as_ref().unwrap();
                assert!(h.distance.is_exact() && h.distance.upper_sq == q("0"));
                if let Some(v) = &l.vertex_deviation {
                    assert!(v.worst.is_zero());
                }
                if let Some((d, _)) = &l.off_plane {
                    assert!(d.is_zero());
                }
            }
        }
    }
}

#[test]
fn a_square_shifted_by_one_eighth() {
    // Penumbra [-1, 5/4] x [0, 5/4] moved to [-7/8, 11/8] x [0, 5/4]: the
    // symmetric difference is two strips 1/8 x 5/4, area 5/16, relative
    // (5/16) / (45/16) = 1/9; the Hausdorff distance and the vertex deviation
    // are 1/8 (each vertex moved by 1/8 along x).
    let s = scene(CUBE);
    let mut doc = exact_doc(&s);
    set_loop(
        &mut doc,
        0,
        "penumbra",
        json!([
            ["-7/8", 0, 0],
            ["11/8", 0, 0],
            ["11/8", "5/4", 0],
            ["-7/8", "5/4", 0]
        ]),
    );
    let tol = Tolerances {
        samples: 20000,
        seed: 42,
        ..Tolerances::default()
    };
    let r = run(&s, &doc, &tol);
    let p = &r.pairs[0];
    let l = p.penumbra.as_ref().unwrap();
    assert_eq!(l.sym_diff.as_ref().unwrap().squared, sqr(q("5/16")));
    assert_eq!(l.sym_diff_rel.as_ref().unwrap().exact, q("1/9"));
    assert_eq!(l.candidate_area.as_ref().unwrap().squared, sqr(q("45/16")));
    assert_eq!(
        l.intersection_area.as_ref().unwrap().squared,
        sqr(q("45/16") - q("5/32"))
    );
    let h = l.hausdorff.as_ref().unwrap();
    assert!(h.distance.is_exact());
    assert_eq!(h.distance.upper_sq, q("1/64"));
    assert_eq!(h.candidate_to_exact.bound.upper_sq, q("1/64"));
    assert_eq!(h.exact_to_candidate.bound.upper_sq, q("1/64"));
    assert_eq!(h.distance.upper, 0.125);
    assert_eq!(
        l.vertex_deviation.as_ref().unwrap().worst.squared,
        q("1/64")
    );
    assert!(l.simple && l.convex);
    assert_eq!(kinds(&r), ["area", "distance"]);
    assert!(p.has("distance", Some(Region::Penumbra)));
    assert!(!p.has("distance", Some(Region::Umbra)));
    // The sample points in the two strips are exactly the ones classified
    // differently (the umbra is unchanged and inside x in [0, 2/3]).
    let pts = sample_points(&s, 0, 20000, 42);
    let in_strips = pts
        .iter()
        .filter(|p| {
            let (x, y) = (&p.x, &p.y);
            let in_y = *y >= q("0") && *y <= q("5/4");
            let left = *x >= q("-1") && *x < q("-7/8");
            let right = *x > q("5/4") && *x <= q("11/8");
            in_y && (left || right)
        })
        .count();
    let sm = p.samples.as_ref().unwrap();
    assert!(in_strips > 0);
    assert_eq!(sm.mismatched, in_strips);
    assert_eq!(sm.penumbra_differs, in_strips);
    assert_eq!(sm.umbra_differs, 0);
    // loose tolerances accept it
    let loose = Tolerances {
        area_rel: 0.2,
        dist: 0.125,
        ..Tolerances::default()
    };
    assert!(run(&s, &doc, &loose).passed());
}

#[test]
fn a_clockwise_loop() {
    let s = scene(CUBE);
    let mut doc = exact_doc(&s);
    set_loop(
        &mut doc,
        0,
        "penumbra",
        json!([[-1, 0, 0], [-1, "5/4", 0], ["5/4", "5/4", 0], ["5/4", 0, 0]]),
    );
    let r = run(&s, &doc, &Tolerances::exact());
    assert_eq!(kinds(&r), ["clockwise"], "{}", r.summary());
    let l = r.pairs[0].penumbra.as_ref().unwrap();
    // the same set: nothing else differs
    assert!(
        l.sym_diff.as_ref().unwrap().is_zero()
            && l.hausdorff.as_ref().unwrap().distance.upper_sq == q("0")
    );
    assert_eq!(l.shoelace_area.squared, sqr(q("45/16")));
    assert_eq!(l.orientation.as_str(), "cw");
}

#[test]
fn a_self_intersecting_loop() {
    // Vertices 2 and 3 of the penumbra swapped: a bow tie of two triangles
    // meeting at (1/8, 5/8), each of area (9/4)(5/8)/2 = 45/64. The region
    // has area 45/32, so the symmetric difference is 45/16 - 45/32 = 45/32.
    // The farthest points of the rectangle from the bow tie are (-1, 5/8)
    // and (5/4, 5/8): their distance to the diagonal through (-1, 0) and
    // (5/4, 5/4) (direction (9, 5)) is |(9,5) x (0,5/8)| / sqrt 106, squared
    // (45/8)^2 / 106 = 2025/6784.
    let s = scene(CUBE);
    let mut doc = exact_doc(&s);
    set_loop(
        &mut doc,
        0,
        "penumbra",
        json!([[-1, 0, 0], ["5/4", 0, 0], [-1, "5/4", 0], ["5/4", "5/4", 0]]),
    );
    let r = run(&s, &doc, &Tolerances::default());
    let p = &r.pairs[0];
    assert!(p.has("self-intersecting", Some(Region::Penumbra)));
    let l = p.penumbra.as_ref().unwrap();
    assert!(!l.simple && !l.convex);
    assert_eq!(l.candidate_area.as_ref().unwrap().squared, sqr(q("45/32")));
    assert_eq!(l.sym_diff.as_ref().unwrap().squared, sqr(q("45/32")));
    assert!(l.shoelace_area.is_zero()); // the lobes cancel
    let h = l.hausdorff.as_ref().unwrap();
    assert_eq!(h.exact_to_candidate.bound.lower_sq, q("2025/6784"));
    assert!(h.distance.is_exact(), "{h:?}");
    assert_eq!(h.candidate_to_exact.bound.upper_sq, q("0"));
    assert_eq!(kinds(&r), ["self-intersecting", "area", "distance"]);
}

#[test]
fn a_non_convex_loop() {
    // A vertex (1/8, 1) inserted in the penumbra's top edge: a notch of
    // depth 1/4 and area (9/4)(1/4)/2 = 9/32. The farthest point of the
    // rectangle from the candidate is the notch's top (1/8, 5/4), at distance
    // |(9,2) x (0,1/4)| / sqrt 85 = (9/4) / sqrt 85 from both sides:
    // squared 81/1360.
    let s = scene(CUBE);
    let mut doc = exact_doc(&s);
    set_loop(
        &mut doc,
        0,
        "penumbra",
        json!([
            [-1, 0, 0],
            ["5/4", 0, 0],
            ["5/4", "5/4", 0],
            ["1/8", 1, 0],
            [-1, "5/4", 0]
        ]),
    );
    let r = run(&s, &doc, &Tolerances::default());
    let p = &r.pairs[0];
    assert!(p.defects.iter().any(|d| matches!(
        d,
        penumbra::oracle::Defect::NonConvex { vertex: 3, depth_sq, .. } if *depth_sq == q("1/16")
    )));
    let l = p.penumbra.as_ref().unwrap();
    assert!(l.simple && !l.convex);
    assert_eq!(l.sym_diff.as_ref().unwrap().squared, sqr(q("9/32")));
    let h = l.hausdorff.as_ref().unwrap();
    assert!(h.distance.is_exact());
    assert_eq!(h.distance.upper_sq, q("81/1360"));
    // a notch within the distance tolerance is only a note
    let tol = Tolerances {
        dist: 0.5,
        area_rel: 0.5,
        ..Tolerances::default()
    };
    let r = run(&s, &doc, &tol);
    assert!(r.passed(), "{}", r.summary());
    assert_eq!(r.pairs[0].notes[0].kind(), "slightly-reflex");
}

#[test]
fn a_vertex_moved_by_1e_minus_9() {
    // (5/4, 5/4) moved to (5/4 + e, 5/4), e = 10^-9: the candidate still
    // contains the rectangle, the extra sliver is a triangle of area
    // e (5/4) / 2 = 5e/8 (relative 2e/9), and the Hausdorff distance and
    // the vertex deviation are e.
    let e = q("1/1000000000");
    let s = scene(CUBE);
    let mut doc = exact_doc(&s);
    set_loop(
        &mut doc,
        0,
        "penumbra",
        json!([
            [-1, 0, 0],
            ["5/4", 0, 0],
            ["1250000001/1000000000", "5/4", 0],
            [-1, "5/4", 0]
        ]),
    );
    let strict = Tolerances {
        dist: 1e-10,
        area_rel: 1e-10,
        ..Tolerances::default()
    };
    let r = run(&s, &doc, &strict);
    let l = r.pairs[0].penumbra.as_ref().unwrap();
    assert_eq!(l.sym_diff.as_ref().unwrap().squared, sqr(q("5/8") * &e));
    assert_eq!(l.sym_diff_rel.as_ref().unwrap().exact, q("2/9") * &e);
    let h = l.hausdorff.as_ref().unwrap();
    assert!(h.distance.is_exact());
    assert_eq!(h.distance.upper_sq, sqr(e.clone()));
    assert_eq!(h.exact_to_candidate.bound.upper_sq, q("0"));
    assert_eq!(
        l.vertex_deviation.as_ref().unwrap().worst.squared,
        sqr(e.clone())
    );
    assert_eq!(
        l.vertex_deviation.as_ref().unwrap().worst_candidate_vertex,
        2
    );
    assert_eq!(kinds(&r), ["area", "distance"]);
    assert!(r.pairs[0].defects.iter().any(|d| matches!(
        d,
        penumbra::oracle::Defect::Distance {
            certified: true,
            ..
        }
    )));
    let ok = Tolerances {
        dist: 1e-8,
        area_rel: 1e-9,
        ..Tolerances::default()
    };
    assert!(run(&s, &doc, &ok).passed());
    // The same move written as a plain JSON number means its binary64 value.
    set_loop(
        &mut doc,
        0,
        "penumbra",
        json!([
            [-1, 0, 0],
            [1.25, 0, 0],
            [1.250000001, 1.25, 0],
            [-1, 1.25, 0]
        ]),
    );
    let r = run(&s, &doc, &strict);
    let moved = Rational::from_float(1.250000001f64).unwrap() - q("5/4");
    let l = r.pairs[0].penumbra.as_ref().unwrap();
    assert_eq!(l.hausdorff.as_ref().unwrap().distance.upper_sq, sqr(moved));
}

#[test]
fn a_missing_pair_and_extra_pairs() {
    let s = scene(penumbra::DEFAULT_SCENE);
    let full = exact_doc(&s);
    let mut doc = full.clone();
    doc["pairs"].as_array_mut().unwrap().remove(0);
    let r = run(&s, &doc, &Tolerances::exact());
    assert!(!r.passed());
    let missing = r.pair("floor", "floating-box").unwrap();
    assert_eq!(
        missing.defects.iter().map(|d| d.kind()).collect::<Vec<_>>(),
        ["missing-pair"]
    );
    assert!(missing.penumbra.is_none() && missing.candidate_case.is_none());
    assert!(r.pair("floor", "resting-box").unwrap().passed());

    let mut doc = full.clone();
    let pairs = doc["pairs"].as_array_mut().unwrap();
    let again = pairs[1].clone();
    let mut ghost = pairs[0].clone();
    ghost["occluder"] = json!("ghost");
    pairs.push(again);
    pairs.push(ghost);
    let r = run(&s, &doc, &Tolerances::exact());
    assert!(!r.passed());
    assert!(r.pairs.iter().all(|p| p.passed()));
    let extra: Vec<(usize, bool)> = r
        .defects
        .iter()
        .map(|d| match d {
            penumbra::oracle::Defect::ExtraPair {
                index, duplicate, ..
            } => (*index, *duplicate),
            other => panic!("unexpected {other:?}"),
        })
        .collect();
    assert_eq!(extra, [(2, true), (3, false)]);

    // pairs in another order are accepted, with a note
    let mut doc = full;
    doc["pairs"].as_array_mut().unwrap().swap(0, 1);
    let r = run(&s, &doc, &Tolerances::exact());
    assert!(r.passed());
    assert_eq!(r.notes[0].kind(), "order-differs");
}

#[test]
fn a_wrong_case() {
    let s = scene(CUBE);
    for label in ["nested", "no-such-case"] {
        let mut doc = exact_doc(&s);
        doc["pairs"][0]["case"] = json!(label);
        let r = run(&s, &doc, &Tolerances::exact());
        assert_eq!(kinds(&r), ["wrong-case"]);
        assert!(!r.pairs[0].case_agrees());
        assert!(r.pairs[0]
            .penumbra
            .as_ref()
            .unwrap()
            .sym_diff
            .as_ref()
            .unwrap()
            .is_zero());
    }
}

#[test]
fn a_loop_off_the_plane() {
    // The umbra lifted by 1/1000 above the floor z = 0: squared distance
    // 10^-6; its projection is the exact umbra.
    let s = scene(CUBE);
    let mut doc = exact_doc(&s);
    let lifted: Vec<Value> = doc["pairs"][0]["umbra"]["vertices"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| json!([v[0], v[1], "1/1000"]))
        .collect();
    set_loop(&mut doc, 0, "umbra", Value::Array(lifted));
    let r = run(&s, &doc, &Tolerances::default());
    assert_eq!(kinds(&r), ["off-plane"]);
    let l = r.pairs[0].umbra.as_ref().unwrap();
    assert_eq!(l.off_plane.as_ref().unwrap().0.squared, q("1/1000000"));
    assert!(l.sym_diff.as_ref().unwrap().is_zero());
    let loose = Tolerances {
        dist: 1e-2,
        ..Tolerances::default()
    };
    assert!(run(&s, &doc, &loose).passed());
}

#[test]
fn a_tilted_receiver_uses_the_planes_metric() {
    // Receiver z = x/10 - 2, normal n = (-1/10, 0, 1), |n|^2 = 101/100.
    let s = scene(TILTED);
    let doc = exact_doc(&s);
    let verts: Vec<[Rational; 3]> = doc["pairs"][0]["penumbra"]["vertices"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| [0, 1, 2].map(|k| q(v[k].as_str().unwrap())))
        .collect();
    assert!(verts.len() >= 3);
    let text = |v: &[Rational; 3]| json!(v.iter().map(|c| c.to_string()).collect::<Vec<_>>());
    // (1) every vertex moved by v = (1/8, 0, 1/80), a vector of the plane:
    // a translation of a convex region, Hausdorff distance |v|, squared
    // 1/64 + 1/6400 = 101/6400 (the chart alone would say 1/64).
    let moved: Vec<Value> = verts
        .iter()
        .map(|p| text(&[&p[0] + q("1/8"), p[1].clone(), &p[2] + q("1/80")]))
        .collect();
    let mut d1 = doc.clone();
    set_loop(&mut d1, 0, "penumbra", Value::Array(moved));
    let r = run(&s, &d1, &Tolerances::default());
    let l = r.pairs[0].penumbra.as_ref().unwrap();
    assert_eq!(
        l.hausdorff.as_ref().unwrap().distance.upper_sq,
        q("101/6400")
    );
    assert!(l.hausdorff.as_ref().unwrap().distance.is_exact());
    assert!(l.off_plane.as_ref().unwrap().0.is_zero());
    // (2) vertex 1 moved by (0, 0, 1/2): its distance from the plane is
    // (1/2) |n_z| / |n|, squared (1/4) (100/101) = 25/101.
    let mut lifted: Vec<Value> = verts.iter().map(text).collect();
    lifted[1] = text(&[
        verts[1][0].clone(),
        verts[1][1].clone(),
        &verts[1][2] + q("1/2"),
    ]);
    let mut d2 = doc;
    set_loop(&mut d2, 0, "penumbra", Value::Array(lifted));
    let r = run(&s, &d2, &Tolerances::default());
    let (d, vertex) = r.pairs[0]
        .penumbra
        .as_ref()
        .unwrap()
        .off_plane
        .clone()
        .unwrap();
    assert_eq!((d.squared, vertex), (q("25/101"), 1));
    assert_eq!(kinds(&r), ["off-plane"]); // projected along z, it is exact
}

#[test]
fn an_empty_candidate_loop() {
    let s = scene(CUBE);
    let mut doc = exact_doc(&s);
    set_loop(&mut doc, 0, "umbra", json!([]));
    let r = run(&s, &doc, &Tolerances::default());
    assert_eq!(kinds(&r), ["area", "emptiness"]);
    let l = r.pairs[0].umbra.as_ref().unwrap();
    assert_eq!(l.sym_diff.as_ref(), Some(&l.exact_area));
    assert!(l.hausdorff.is_none());
}

#[test]
fn odd_candidates_never_panic() {
    let s = scene(penumbra::DEFAULT_SCENE);
    let tol = Tolerances {
        samples: 50,
        ..Tolerances::default()
    };
    let small = [
        json!([]),
        json!([[0, 0, 0]]),
        json!([[0, 0, 0], [0, 0, 0]]),
        json!([[0, 0, 0], [1, 0, 0]]),
        json!([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]]),
        json!([[0, 0, 0], [1, 0, 0], [0, 0, 0], [1, 0, 0]]),
        json!([[0, 0, 0], [4, 0, 0], [4, 4, 0], [0, 4, 0], [0, 0, 0]]),
        json!([[0, 0, 5], [0, 0, -5], [0, 1, 0]]),
        json!([
            [0, 0, 0],
            [2, 0, 0],
            [2, 2, 0],
            [1, -1, 0],
            [0, 2, 0],
            [3, 1, 0],
            [-1, 1, 0]
        ]),
        json!([
            [0, 0, 0],
            [1, 0, 0],
            [1, 1, 0],
            [0, 1, 0],
            [0, 0, 0],
            [1, 0, 0],
            [1, 1, 0],
            [0, 1, 0]
        ]),
        json!([[-9, -9, 0], [9, -9, 0], [9, 9, 0], [-9, 9, 0]]),
        json!([
            [3, -1, 0],
            [3, -1, 0],
            ["17/3", "-17/6", 0],
            [3, "-17/6", 0]
        ]),
    ];
    let extreme = [
        json!([["1e150", 0, 0], [0, "1e150", 0], ["-1e150", "-1e150", 0]]),
        json!([["1e-150", 0, 0], [0, "1e-150", 0], [0, 0, 0]]),
        json!([
            [1e150, -1e150, 1e150],
            [-1e150, 1e150, 0],
            [0, 0, -1e150],
            [1e-150, 0, 0]
        ]),
    ];
    let mut cases: Vec<(&Value, &Value)> = Vec::new();
    for l in &small {
        for m in &small {
            cases.push((l, m));
        }
    }
    for (k, x) in extreme.iter().enumerate() {
        cases.push((x, x));
        cases.push((x, &small[k * 3 + 4]));
        cases.push((&small[k * 2 + 6], x));
    }
    for (l, m) in cases {
        let mut doc = exact_doc(&s);
        set_loop(&mut doc, 0, "penumbra", l.clone());
        set_loop(&mut doc, 1, "umbra", m.clone());
        let r = run(&s, &doc, &tol);
        // the exact penumbra of pair 0 (the floor under the floating box) is
        // the rectangle [-3, 3] x [-1/2, 3/2], none of the loops above, so
        // every candidate must fail, and say so in both forms of the report
        assert!(!r.passed(), "penumbra {l}, umbra {m} passed");
        assert_eq!(
            r.to_json()["passed"],
            json!(false),
            "penumbra {l}, umbra {m}"
        );
        assert!(!r.summary().is_empty());
    }
}

#[test]
fn a_loop_with_too_many_vertices_is_refused() {
    // 2000 points on a circle-like convex loop: more than 1000 + 4 * 4.
    let s = scene(CUBE);
    let mut doc = exact_doc(&s);
    let n = 2000;
    let pts: Vec<Value> = (0..n)
        .map(|k| {
            let t = k as f64 * std::f64::consts::TAU / n as f64;
            json!([t.cos(), t.sin(), 0])
        })
        .collect();
    set_loop(&mut doc, 0, "penumbra", Value::Array(pts));
    let r = run(&s, &doc, &Tolerances::default());
    assert_eq!(kinds(&r), ["too-many-vertices"]);
    assert!(r.pairs[0].penumbra.is_none());
}

/// `n` points on a circle around the centre of the pair's exact penumbra
/// (radius `r`), in a scrambled order: a badly self-intersecting loop.
fn scrambled_circle(doc: &Value, n: usize, r: f64) -> Value {
    let exact = doc["pairs"][0]["penumbra"]["vertices"].as_array().unwrap();
    let coord = |v: &Value, k: usize| penumbra::io::number::nearest_f64(&q(v[k].as_str().unwrap()));
    let (cx, cy) = (
        exact.iter().map(|v| coord(v, 0)).sum::<f64>() / exact.len() as f64,
        exact.iter().map(|v| coord(v, 1)).sum::<f64>() / exact.len() as f64,
    );
    let mut order: Vec<usize> = (0..n).collect();
    let mut seed = 0x2545_f491_u64;
    for i in (1..n).rev() {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        order.swap(i, (seed % (i as u64 + 1)) as usize);
    }
    Value::Array(
        order
            .iter()
            .map(|&k| {
                let t = k as f64 * std::f64::consts::TAU / n as f64;
                json!([cx + r * t.cos(), cy + r * t.sin(), 0])
            })
            .collect(),
    )
}

#[test]
fn a_badly_tangled_loop_gets_a_report_within_the_work_bounds() {
    // 1000 scrambled points: hundreds of thousands of crossings. The loop
    // is failed by its defect, its areas are not computed (the note says
    // why, the JSON has nulls), and its Hausdorff distance is a certified
    // interval from the bounded subdivision.
    let s = scene(CUBE);
    let mut doc = exact_doc(&s);
    let tangled = scrambled_circle(&doc, 1000, 1.5);
    set_loop(&mut doc, 0, "penumbra", tangled);
    let r = run(&s, &doc, &Tolerances::default());
    let p = &r.pairs[0];
    assert!(p.has("self-intersecting", Some(Region::Penumbra)));
    assert!(!p.has("area", Some(Region::Penumbra)));
    let l = p.penumbra.as_ref().unwrap();
    let why = l.areas_not_computed.expect("beyond the limit");
    assert!(
        why.crossings > why.limit && why.crossings > 10_000,
        "{why:?}"
    );
    assert!(l.sym_diff.is_none() && l.candidate_area.is_none() && l.sym_diff_rel.is_none());
    assert!(p.notes.iter().any(|n| n.kind() == "areas-not-computed"));
    let h = l.hausdorff.as_ref().unwrap();
    assert!(h.exact_to_candidate.bound.lower_sq <= h.exact_to_candidate.bound.upper_sq);
    let json = r.to_json();
    let area = &json["pairs"][0]["penumbra"]["area"];
    assert!(area["sym_diff"].is_null() && area["candidate"].is_null());
    assert_eq!(area["not_computed"]["crossings"], why.crossings);
    assert!(r.summary().contains("sym-diff not computed"));
    // the umbra, untouched, is still judged in full
    let u = p.umbra.as_ref().unwrap();
    assert!(u.areas_not_computed.is_none() && u.sym_diff.is_some());
    // a smaller scramble stays within the limit: areas computed
    let mut small = exact_doc(&s);
    let loop30 = scrambled_circle(&small, 30, 1.5);
    set_loop(&mut small, 0, "penumbra", loop30);
    let r = run(&s, &small, &Tolerances::default());
    let l = r.pairs[0].penumbra.as_ref().unwrap();
    assert!(l.areas_not_computed.is_none() && l.sym_diff.is_some());
    assert!(r.pairs[0].has("self-intersecting", Some(Region::Penumbra)));
}

#[test]
fn the_json_report_carries_exact_figures() {
    let s = scene(CUBE);
    let mut doc = exact_doc(&s);
    set_loop(
        &mut doc,
        0,
        "penumbra",
        json!([
            ["-7/8", 0, 0],
            ["11/8", 0, 0],
            ["11/8", "5/4", 0],
            ["-7/8", "5/4", 0]
        ]),
    );
    let r = run(&s, &doc, &Tolerances::default());
    let j = r.to_json();
    assert_eq!(j["format"], "penumbra-check/1");
    assert_eq!(j["passed"], false);
    let pen = &j["pairs"][0]["penumbra"];
    assert_eq!(pen["area"]["sym_diff"]["area_sq"], "25/256");
    assert_eq!(pen["area"]["sym_diff"]["area"], 0.3125);
    assert_eq!(pen["area"]["sym_diff_rel"]["exact"], "1/9");
    assert_eq!(pen["hausdorff"]["distance"]["upper_sq"], "1/64");
    assert_eq!(pen["hausdorff"]["distance"]["exact"], true);
    assert_eq!(
        pen["hausdorff"]["candidate_to_exact"]["method"]["kind"],
        "vertices"
    );
    assert_eq!(j["pairs"][0]["defects"][0]["kind"], "area");
    assert!(r.summary().contains("FAIL floor/box (crossing)"));
}

#[test]
fn the_command_line_entry_exit_codes() {
    use penumbra::oracle::cli::run_check_cli;
    use std::process::ExitCode;
    let dir = std::env::temp_dir().join(format!("penumbra-oracle-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let s = scene(CUBE);
    let scene_path = dir.join("scene.json");
    std::fs::write(&scene_path, CUBE).unwrap();
    let good = dir.join("good.json");
    std::fs::write(&good, exact_doc(&s).to_string()).unwrap();
    let mut doc = exact_doc(&s);
    doc["pairs"][0]["case"] = json!("nested");
    let bad = dir.join("bad.json");
    std::fs::write(&bad, doc.to_string()).unwrap();
    let junk = dir.join("junk.json");
    std::fs::write(&junk, "{\"pairs\": 3}").unwrap();
    let report = dir.join("report.json");
    let sp = scene_path.to_str().unwrap();
    let run = |c: &std::path::Path, rep: Option<&str>| {
        run_check_cli(sp, c.to_str().unwrap(), Tolerances::default(), 100, 1, rep)
    };
    assert_eq!(run(&good, report.to_str()), ExitCode::SUCCESS);
    let written: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(written["passed"], true);
    assert_eq!(written["tolerances"]["samples"], 100);
    assert_eq!(run(&bad, None), ExitCode::from(1));
    assert_eq!(run(&junk, None), ExitCode::from(2));
    assert_eq!(run(&dir.join("absent.json"), None), ExitCode::from(2));
    let bad_tol = Tolerances {
        dist: -1.0,
        ..Tolerances::default()
    };
    assert_eq!(
        run_check_cli(sp, good.to_str().unwrap(), bad_tol, 10, 0, None),
        ExitCode::from(2)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `k + 1/d` for `d = 10^(400 - j) + 7`: an exact string of about 800
/// bytes, with a different denominator for each `j`.
fn near(k: i64, j: usize) -> String {
    let d = q(&format!("1e{}", 400 - j)) + q("7");
    penumbra::io::number::to_exact_string(&(q(&k.to_string()) + q("1") / d))
}

/// The cube with the light and the top of the box at 800-byte fractions:
/// the exact answer holds values of several thousand digits.
fn long_number_scene() -> String {
    let top = format!("\"{}\"", near(2, 1));
    CUBE.replace(
        r#""q1":[0,0,10],"q2":[4,0,10]"#,
        &format!(
            r#""q1":[0,0,"{}"],"q2":["{}","1/3","{}"]"#,
            near(10, 2),
            near(4, 3),
            near(11, 4)
        ),
    )
    .replace(",2]", &format!(",{top}]"))
}

fn longest_string(v: &Value) -> usize {
    match v {
        Value::String(s) => s.len(),
        Value::Array(a) => a.iter().map(longest_string).max().unwrap_or(0),
        Value::Object(o) => o.values().map(longest_string).max().unwrap_or(0),
        _ => 0,
    }
}

#[test]
fn exact_values_longer_than_1000_bytes_are_read_back() {
    let text = long_number_scene();
    let s = scene(&text);
    let doc = exact_doc(&s);
    let longest = longest_string(&doc["pairs"]);
    let umbra_longest = longest_string(&doc["pairs"][0]["umbra"]["vertices"]);
    assert!(
        umbra_longest > 1000,
        "the scene should need long coordinates: {umbra_longest}"
    );
    // The old fixed limit of 1000 bytes refuses this answer...
    let strict = penumbra::io::scene::ShadowLimits {
        max_number_len: 1000,
    };
    let refused = penumbra::io::scene::parse_shadows_with(&doc.to_string(), &strict).unwrap();
    assert!(refused.pairs[0].umbra.bad_coordinate.is_some());
    // ...the limit derived from the answer reads it, and it is exact.
    let r = penumbra::oracle::check_text(&s, &doc.to_string(), &Tolerances::exact()).unwrap();
    assert!(r.passed(), "{}", r.summary());
    // Twice the longest exact value is still read; far beyond it is a
    // failing (not an unusable) candidate.
    let mut padded = doc.clone();
    let v = padded["pairs"][0]["penumbra"]["vertices"][0][0].clone();
    let x = v.as_str().unwrap().to_string();
    let (n, d) = x.split_once('/').unwrap_or((&x, "1"));
    let k = "1".to_string() + &"0".repeat(longest * 3);
    let scaled = format!("{n}{}/{d}{}", &k[1..], &k[1..]);
    padded["pairs"][0]["penumbra"]["vertices"][0][0] = json!(scaled);
    let r = penumbra::oracle::check_text(&s, &padded.to_string(), &Tolerances::exact()).unwrap();
    assert!(!r.passed());
    let p = &r.pairs[0];
    assert!(
        p.has("bad-coordinate", Some(Region::Penumbra)),
        "{}",
        r.summary()
    );
    assert!(
        !p.has("bad-coordinate", Some(Region::Umbra)),
        "{}",
        r.summary()
    );
}

#[test]
fn broken_numbers_are_failing_candidates() {
    let s = scene(CUBE);
    let text = exact_doc(&s).to_string();
    // As Python's json.dump writes non-finite floats: bare tokens.
    for (token, region) in [
        ("NaN", Region::Umbra),
        ("Infinity", Region::Penumbra),
        ("-Infinity", Region::Umbra),
        ("null", Region::Penumbra),
        ("\"1/0\"", Region::Penumbra),
        ("1e400", Region::Umbra),
        ("\"1e999999999\"", Region::Umbra),
        ("\"1e-999999999\"", Region::Penumbra),
        ("1e300", Region::Penumbra),
        ("\"1/3e0\"", Region::Penumbra),
    ] {
        let mut doc: Value = serde_json::from_str(&text).unwrap();
        doc["pairs"][0][region.as_str()]["vertices"][1][2] = json!("PLACEHOLDER");
        let cand = doc.to_string().replace("\"PLACEHOLDER\"", token);
        let result = penumbra::oracle::check_text(&s, &cand, &Tolerances::default());
        if token == "\"1/3e0\"" {
            // Not a number at all: unusable input, with its path.
            let e = result.unwrap_err();
            let path = format!("pairs[0].{}.vertices[1][2]", region.as_str());
            assert_eq!(e.path, path, "{e}");
            continue;
        }
        let r = result.unwrap_or_else(|e| panic!("{token}: {e}"));
        assert!(!r.passed(), "{token}");
        let p = r.pair("floor", "box").unwrap();
        assert!(
            p.has("bad-coordinate", Some(region)),
            "{token}: {}",
            r.summary()
        );
        let d = p
            .defects
            .iter()
            .find(|d| d.kind() == "bad-coordinate")
            .unwrap();
        let msg = d.to_string();
        assert!(msg.contains("vertex 1 coordinate z"), "{token}: {msg}");
        assert!(r.summary().contains("floor/box"), "{}", r.summary());
    }
    // Inside strings the tokens are left alone (a name may hold them).
    let renamed = text.replace("\"floor\"", "\"NaN Infinity\"");
    let doc = parse_shadows(&renamed).unwrap();
    assert_eq!(doc.pairs[0].receiver, "NaN Infinity");
}

#[test]
fn documents_of_the_wrong_kind_name_the_expected_format() {
    let s = scene(CUBE);
    let e = penumbra::oracle::check_text(&s, CUBE, &Tolerances::default()).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("a scene") && msg.contains("\"penumbra-shadows/1\""),
        "{msg}"
    );
    let doc = exact_doc(&s)
        .to_string()
        .replace("penumbra-shadows/1", "penumbra-shadows/2");
    let msg = parse_shadows(&doc).unwrap_err().to_string();
    assert!(
        msg.contains("\"penumbra-shadows/2\"") && msg.contains("expected \"penumbra-shadows/1\""),
        "{msg}"
    );
    let msg = Scene::<Rational>::from_json(&exact_doc(&s).to_string())
        .unwrap_err()
        .iter()
        .map(|p| p.to_string())
        .collect::<String>();
    assert!(
        msg.contains("shadows document") && msg.contains("penumbra-scene/1"),
        "{msg}"
    );
}

/// Through the JSON text, what `penumbra shadow` writes (the filtered
/// kernel), `check` reads and passes with zero tolerances, on every family.
#[cfg(feature = "proptest")]
#[test]
fn shadow_output_of_every_family_checks_exactly() {
    use penumbra::io::pretty::to_pretty;
    use penumbra::kernel::Filtered;
    use penumbra::testing::families::Family;
    use penumbra::testing::strategies::family_strategy;
    use penumbra::PairOptions;
    use proptest::test_runner::{Config, TestRunner};
    let tol = Tolerances {
        samples: 50,
        ..Tolerances::exact()
    };
    for &f in Family::ALL {
        let mut runner = TestRunner::new(Config {
            cases: 3,
            failure_persistence: None,
            ..Config::default()
        });
        runner
            .run(&family_strategy(f), |g| {
                let Ok(s) = Scene::<Rational>::from_desc(&g.desc) else {
                    return Ok(());
                };
                let fast = s.convert::<Filtered>();
                let pairs =
                    scene_shadows(&fast, PairOptions::loops(Construction::HullIntersection))
                        .unwrap();
                let text = to_pretty(&shadows_json(&fast, &pairs, "filtered"));
                let r = penumbra::oracle::check_text(&s, &text, &tol).unwrap();
                proptest::prop_assert!(r.passed(), "{}: {}", f.name(), r.summary());
                Ok(())
            })
            .unwrap();
    }
}

/// The cube with the light from (0,0,10) to `q2`: with q2 = (10,0,10) the
/// umbra is the segment x = 0, 0 <= y <= 10/9 (from q2 the bottom face's
/// edge x = 1 falls on x = 1 + (1 - 10) (10/9 - 1) = 0, and the shadow from
/// q1 starts at x = 0); with q2 = (10,10,10) it is the point (0,0) by the
/// same computation in both coordinates.
fn degenerate_umbra_scene(q2: &str) -> Scene<Rational> {
    scene(&CUBE.replace("\"q2\":[4,0,10]", &format!("\"q2\":{q2}")))
}

#[test]
fn an_empty_umbra_against_a_segment_or_a_point_is_judged_by_the_tolerances() {
    for (q2, exact_umbra) in [
        ("[10,0,10]", json!([["0", "0", "0"], ["0", "10/9", "0"]])),
        ("[10,10,10]", json!([["0", "0", "0"]])),
    ] {
        let s = degenerate_umbra_scene(q2);
        let exact = exact_doc(&s);
        assert_eq!(exact["pairs"][0]["umbra"]["vertices"], exact_umbra);
        assert_eq!(exact["pairs"][0]["case"], "separate");
        let mut doc = exact.clone();
        set_loop(&mut doc, 0, "umbra", json!([]));
        // A float tolerance accepts the dropped degenerate umbra...
        let float = Tolerances::default();
        let r = run(&s, &doc, &float);
        assert!(r.passed(), "{q2}: {}", r.summary());
        let l = r.pairs[0].umbra.as_ref().unwrap();
        let h = l.hausdorff.as_ref().expect("a distance, not infinity");
        assert_eq!(h.distance.upper, 0.0);
        assert_eq!(
            h.exact_to_candidate.method,
            penumbra::oracle::HausdorffMethod::EmptyRegion
        );
        // ...so do the largest tolerances...
        let inf = Tolerances {
            dist: f64::INFINITY,
            area_rel: f64::INFINITY,
            area_abs: f64::INFINITY,
            ..Tolerances::default()
        };
        assert!(run(&s, &doc, &inf).passed(), "{q2}");
        // ...and the smallest positive one, but not a zero one.
        let tiny = Tolerances {
            dist: f64::from_bits(1),
            ..Tolerances::default()
        };
        assert!(run(&s, &doc, &tiny).passed(), "{q2}");
        for tol in [
            Tolerances::exact(),
            Tolerances {
                dist: 0.0,
                ..Tolerances::default()
            },
        ] {
            let r = run(&s, &doc, &tol);
            assert_eq!(kinds(&r), ["emptiness"], "{q2}: {}", r.summary());
            assert!(r.summary().contains("zero area"), "{}", r.summary());
            let j = r.to_json();
            assert_eq!(j["pairs"][0]["defects"][0]["zero_area"], true);
        }
    }
    // The reverse: with q2 = (11,0,10) the exact umbra is empty (from q2 the
    // bottom edge x = 1 falls on x = 1 - 10/9 < 0); a candidate segment
    // umbra there is judged the same way.
    let s = degenerate_umbra_scene("[11,0,10]");
    let mut doc = exact_doc(&s);
    assert_eq!(doc["pairs"][0]["umbra"]["vertices"], json!([]));
    set_loop(
        &mut doc,
        0,
        "umbra",
        json!([["0", "0", "0"], ["0", "1", "0"]]),
    );
    assert!(run(&s, &doc, &Tolerances::default()).passed());
    let r = run(&s, &doc, &Tolerances::exact());
    assert_eq!(kinds(&r), ["emptiness"], "{}", r.summary());
    assert_eq!(
        r.to_json()["pairs"][0]["defects"][0]["candidate_empty"],
        false
    );
    // An empty candidate against an exact region of positive area still
    // fails whatever the tolerances.
    let s = scene(CUBE);
    let mut doc = exact_doc(&s);
    set_loop(&mut doc, 0, "umbra", json!([]));
    let inf = Tolerances {
        dist: f64::INFINITY,
        area_rel: f64::INFINITY,
        area_abs: f64::INFINITY,
        ..Tolerances::default()
    };
    assert_eq!(kinds(&run(&s, &doc, &inf)), ["emptiness"]);
}
