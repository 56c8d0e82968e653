//! Hand-computed scenes outside the projection regime (docs/geometry.md, sections
//! 1 and 4): occluders taller than the light, occluders crossing the receiver
//! plane, receivers behind the light, a light crossing the receiver plane, and
//! two occluders whose combined umbra is larger than the union of their
//! umbrae. Every expected loop is derived by hand in the comment above its
//! test (Python fractions were used only to re-check the arithmetic), never
//! copied from the program's output.
//!
//! Conventions (docs/formats.md): loops are counter-clockwise seen from the lit
//! side, have no repeated closing vertex and no three consecutive collinear
//! vertices, and start at the lexicographically smallest (x, y, z) vertex.
//!
//! For every pair the tests also check, with code written here:
//! * the three constructions (hull/intersection, strings, volumes) give
//!   identical pairs (outside the regime all three trace the volumes; inside
//!   it the volume tracing must reproduce the projection);
//! * every loop lies in the receiver plane and inside the receiver, is strictly
//!   convex, counter-clockwise seen from the lit side, starts at its
//!   lexicographically smallest vertex; the umbra lies in the penumbra;
//! * on a grid of receiver points (at least 441 over the receiver plus a finer
//!   one over the penumbra, the loop vertices and edge midpoints): the closed
//!   loop membership, `classify_direct` (by the definitions) and the shadow
//!   volumes (`inside_all`) agree exactly.

mod common;
use common::hand::*;

use penumbra::kernel::{Point2, Point3, Rational};
use penumbra::shadow::{classify_direct, hidden_interval, shadow_function, Hidden, PointClass};
use penumbra::testing::verify;
use penumbra::{occluder_view, Case, Light, PairShadow, Scene};

// ---------------------------------------------------------------------------
// Helpers (the small ones are copied from tests/hand_scenes.rs)

fn qi(n: i64, d: i64) -> Rational {
    Rational::new(n.into(), d.into())
}

fn midpoint(a: &Point3<Rational>, b: &Point3<Rational>) -> Point3<Rational> {
    let h = q("1/2");
    Point3::new(
        (a.x.clone() + b.x.clone()) * h.clone(),
        (a.y.clone() + b.y.clone()) * h.clone(),
        (a.z.clone() + b.z.clone()) * h,
    )
}

/// Closed membership of a point of the receiver plane in a loop of any shape
/// (empty, a point, a segment, a convex polygon).
fn in_loop(p: &Point3<Rational>, l: &[Point3<Rational>], normal: &[Rational; 3]) -> bool {
    let zero = q("0");
    match l.len() {
        0 => false,
        1 => &l[0] == p,
        2 => {
            let (a, b) = (&l[0], &l[1]);
            cross(&sub(b, a), &sub(p, a)).iter().all(|c| *c == zero)
                && dot(&sub(b, a), &sub(p, a)) >= zero
                && dot(&sub(a, b), &sub(p, b)) >= zero
        }
        _ => inside_convex(p, l, normal),
    }
}

/// Sample points of the receiver: an `n x n` grid over the receiver's chart
/// bounding box (kept when inside the receiver), a 17 x 17 grid over the
/// penumbra's chart bounding box, the vertices and edge midpoints of both
/// loops, and the receiver's own vertices.
fn samples(scene: &Scene<Rational>, pair: &PairShadow<Rational>, n: i64) -> Vec<Point3<Rational>> {
    let rec = &scene.receivers[pair.receiver];
    let normal = newell(&rec.vertices);
    let mut out = Vec::new();
    let mut grid = |corners: &[Point3<Rational>], k: i64| {
        let c: Vec<Point2<Rational>> = corners.iter().map(|p| rec.chart.to_chart(p)).collect();
        let min =
            |f: &dyn Fn(&Point2<Rational>) -> Rational| c.iter().map(f).min().expect("non-empty");
        let max =
            |f: &dyn Fn(&Point2<Rational>) -> Rational| c.iter().map(f).max().expect("non-empty");
        let (x0, x1) = (min(&|p| p.x.clone()), max(&|p| p.x.clone()));
        let (y0, y1) = (min(&|p| p.y.clone()), max(&|p| p.y.clone()));
        for i in 0..k {
            for j in 0..k {
                let x = x0.clone() + (x1.clone() - x0.clone()) * qi(i, k - 1);
                let y = y0.clone() + (y1.clone() - y0.clone()) * qi(j, k - 1);
                let p = rec.chart.lift(&Point2::new(x, y));
                if inside_convex(&p, &rec.vertices, &normal) {
                    out.push(p);
                }
            }
        }
    };
    grid(&rec.vertices, n);
    if !pair.penumbra.is_empty() {
        grid(&pair.penumbra, 17);
    }
    for l in [&pair.penumbra, &pair.umbra, &rec.vertices] {
        for i in 0..l.len() {
            out.push(l[i].clone());
            out.push(midpoint(&l[i], &l[(i + 1) % l.len()]));
        }
    }
    out
}

/// Loop membership, `classify_direct` under `direct_light` and the volume
/// classification of the view built from `volume_light` agree at every sample
/// point of the pair's receiver.
fn check_points(
    scene: &Scene<Rational>,
    pair: &PairShadow<Rational>,
    direct_light: &Light<Rational>,
    volume_light: &Light<Rational>,
) {
    let rec = &scene.receivers[pair.receiver];
    let poly = &scene.occluders[pair.occluder].polyhedron;
    let who = format!(
        "receiver {} / occluder {}",
        rec.name, scene.occluders[pair.occluder].name
    );
    let view = occluder_view(pair.occluder, poly, volume_light).expect("occluder view");
    let normal = newell(&rec.vertices);
    let points = samples(scene, pair, 21);
    assert!(points.len() >= 200, "{who}: only {} samples", points.len());
    let mut seen = std::collections::HashSet::new();
    for p in &points {
        let in_pen = in_loop(p, &pair.penumbra, &normal);
        let in_umb = in_loop(p, &pair.umbra, &normal);
        let from_loops = if in_umb {
            PointClass::Umbra
        } else if in_pen {
            PointClass::Penumbra
        } else {
            PointClass::Lit
        };
        seen.insert(from_loops);
        verify::against_loops(pair, poly, direct_light, &view, p, (in_pen, in_umb))
            .unwrap_or_else(|d| panic!("{who}: {d}"));
    }
    // Not vacuous: every class that the loops allow is sampled.
    assert!(seen.contains(&PointClass::Lit), "{who}: no lit sample");
    if !pair.penumbra.is_empty() {
        assert!(
            seen.contains(&PointClass::Penumbra),
            "{who}: no penumbra sample"
        );
    }
    if !pair.umbra.is_empty() {
        assert!(seen.contains(&PointClass::Umbra), "{who}: no umbra sample");
    }
}

/// Runs the three constructions, checks they agree and the loop invariants,
/// and returns the scene and the pairs of the hull/intersection construction.
fn shadows(json: &str) -> (Scene<Rational>, Vec<PairShadow<Rational>>) {
    let scene = Scene::from_json(json).unwrap_or_else(|e| panic!("invalid scene: {e:?}"));
    let hull = verify::constructions(&scene).unwrap_or_else(|d| panic!("{d}"));
    for h in &hull {
        let who = format!(
            "receiver {} / occluder {}",
            scene.receivers[h.receiver].name, scene.occluders[h.occluder].name
        );
        let rec = &scene.receivers[h.receiver].vertices;
        check_loop(&format!("{who}: penumbra"), &h.penumbra, rec);
        check_loop(&format!("{who}: umbra"), &h.umbra, rec);
        let n = newell(rec);
        for u in &h.umbra {
            assert!(
                inside_convex(u, &h.penumbra, &n),
                "{who}: umbra vertex {:?} outside the penumbra {:?}",
                show(std::slice::from_ref(u)),
                show(&h.penumbra)
            );
        }
        if !h.umbra.is_empty() {
            assert!(!h.penumbra.is_empty(), "{who}: umbra without penumbra");
        }
    }
    (scene, hull)
}

/// `shadows` plus the point checks under the scene's own light on every pair
/// that is not `facing-away`.
fn shadows_checked(json: &str) -> (Scene<Rational>, Vec<PairShadow<Rational>>) {
    let (scene, pairs) = shadows(json);
    for pair in &pairs {
        if pair.case != Case::FacingAway {
            check_points(&scene, pair, &scene.light, &scene.light);
        }
    }
    (scene, pairs)
}

fn expect(
    pair: &PairShadow<Rational>,
    case: Case,
    penumbra: &[Point3<Rational>],
    umbra: &[Point3<Rational>],
) {
    assert_eq!(pair.case, case, "case (reason: {:?})", pair.reason);
    assert!(
        pair.penumbra == penumbra,
        "penumbra\n got      {:?}\n expected {:?}",
        show(&pair.penumbra),
        show(penumbra)
    );
    assert!(
        pair.umbra == umbra,
        "umbra\n got      {:?}\n expected {:?}",
        show(&pair.umbra),
        show(umbra)
    );
}

const BOX_FACES: &str = "[[0,3,2,1],[4,5,6,7],[0,1,5,4],[1,2,6,5],[2,3,7,6],[3,0,4,7]]";

/// The box [x0,x1] x [y0,y1] x [z0,z1] (vertices 0-3 bottom, 4-7 top);
/// coordinates are exact rational strings.
fn cuboid(name: &str, x: [&str; 2], y: [&str; 2], z: [&str; 2]) -> String {
    let [x0, x1] = x;
    let [y0, y1] = y;
    let mut v = Vec::new();
    for zz in z {
        for (xx, yy) in [(x0, y0), (x1, y0), (x1, y1), (x0, y1)] {
            v.push(format!(r#"["{xx}","{yy}","{zz}"]"#));
        }
    }
    format!(
        r#"{{ "name": "{name}", "vertices": [{}], "faces": {BOX_FACES} }}"#,
        v.join(",")
    )
}

/// The square [-s,s]^2 in z = 0, counter-clockwise seen from above.
fn floor(name: &str, s: i64) -> String {
    format!(
        r#"{{ "name": "{name}", "vertices": [[-{s},-{s},0],[{s},-{s},0],[{s},{s},0],[-{s},{s},0]] }}"#
    )
}

fn scene(q1: &str, q2: &str, occluders: &[String], receivers: &[String]) -> String {
    format!(
        r#"{{ "format": "penumbra-scene/1", "light": {{ "q1": {q1}, "q2": {q2} }},
  "occluders": [{}], "receivers": [{}] }}"#,
        occluders.join(","),
        receivers.join(",")
    )
}

// ---------------------------------------------------------------------------
// Test 1: a tall box under a low light; the shadow runs off to infinity.

/// Box V = [0,1]^2 x [0,5] on the floor [-10,10]^2 (z = 0), lights
/// (a) (-3,0,2)-(-3,1,2) and (b) (-3,0,2)-(-3,1,3). V reaches above the
/// light: outside the projection regime.
///
/// Every light point Q has 2 <= z <= 3 < 5, so a segment from Q to a floor
/// point P has 0 <= z <= 3 and meets V exactly when its projection to the
/// (x, y) plane meets the square S = [0,1]^2: the problem is planar, with the
/// light points at (-3, y0), y0 = 0 (Q1) and y0 = 1 (Q2) in both (a) and (b).
/// From L = (-3, y0), 0 <= y0 <= 1, only the side x = 0 of S faces L, and
/// {P : [L, P] meets S} = { x >= 0 } between the rays from L through (0,0)
/// and (0,1) (at x = 0 the cone is exactly the side [0,1]).
///   Q1, L = (-3,0): rays y = 0 and y = (x+3)/3:
///     U(Q1) n floor plane = { x >= 0, 0 <= y <= (x+3)/3 }.
///   Q2, L = (-3,1): rays y = 1 - (x+3)/3 = -x/3 and y = 1:
///     U(Q2) n floor plane = { x >= 0, -x/3 <= y <= 1 }.
/// Umbra = U1 n U2 = { x >= 0, max(0, -x/3) <= y <= min(1, (x+3)/3) }
///   = { x >= 0, 0 <= y <= 1 }: the strip behind the box, cut by the floor
///   edge x = 10: (0,0) (10,0) (10,1) (0,1).
/// Penumbra = union over t of the shadows from (-3,t): the same cone with
///   lower ray y = -t x/3 and upper ray y = t + (1-t)(x+3)/3; the intervals
///   overlap (they all contain [0,1] for x >= 0) and the extremes are t = 1
///   below and t = 0 above: { x >= 0, -x/3 <= y <= (x+3)/3 } (already convex,
///   = conv(U1 u U2)). Floor edge x = 10: y from -10/3 to 13/3, inside
///   [-10,10]: (0,0) (10,-10/3) (10,13/3) (0,1). Points with x < 0 are lit:
///   the triangle (Q1, Q2, P) then lies in x < 0.
/// Label: neither of U1, U2 contains the other ((1,-1/3) is only in U2,
///   (1,4/3) only in U1) and U1 n U2 has area: "crossing".
#[test]
fn test1_tall_box_low_light_unbounded_shadow() {
    let tall = cuboid("tall", ["0", "1"], ["0", "1"], ["0", "5"]);
    let pen = pts(&[
        ["0", "0", "0"],
        ["10", "-10/3", "0"],
        ["10", "13/3", "0"],
        ["0", "1", "0"],
    ]);
    let umb = pts(&[
        ["0", "0", "0"],
        ["10", "0", "0"],
        ["10", "1", "0"],
        ["0", "1", "0"],
    ]);
    for (q1, q2) in [("[-3,0,2]", "[-3,1,2]"), ("[-3,0,2]", "[-3,1,3]")] {
        let json = scene(q1, q2, std::slice::from_ref(&tall), &[floor("floor", 10)]);
        let (_, pairs) = shadows_checked(&json);
        assert_eq!(pairs.len(), 1);
        expect(&pairs[0], Case::Crossing, &pen, &umb);
    }
}

// ---------------------------------------------------------------------------
// Test 2: an occluder crossing the floor plane.

/// Box V = [0,1]^2 x [-1,1] crossing the floor [-10,10]^2, light
/// Q1 = (-1,1/2,4), Q2 = (2,1/2,4). V has vertices below the floor: outside
/// the projection regime.
///
/// A segment from a light point (z = 4) to a floor point P has 0 <= z <= 4,
/// so it meets V exactly when it meets V' = V n {z >= 0} = [0,1]^2 x [0,1],
/// the box resting on the floor, whose shadows are found by projection
/// (floor points project to themselves; top vertices: t = 4/(4-1) = 4/3,
/// y' = 1/2 + 4/3 (y - 1/2): y = 0 -> -1/6, y = 1 -> 7/6):
///   Q1: x' = -1 + 4/3 (x+1): x = 0 -> 1/3, x = 1 -> 5/3;
///     C1' = (0,0) (1/3,-1/6) (5/3,-1/6) (5/3,7/6) (1/3,7/6) (0,1)
///     ((1,0), (1,1) inside).
///   Q2: x' = 2 + 4/3 (x-2): x = 0 -> -2/3, x = 1 -> 2/3;
///     C2' = (-2/3,-1/6) (2/3,-1/6) (1,0) (1,1) (2/3,7/6) (-2/3,7/6)
///     ((0,0), (0,1) inside).
/// Penumbra = conv(C1' u C2') = [-2/3,5/3] x [-1/6,7/6].
/// Umbra = C1' n C2' = { 0 <= x <= 1, y >= max(-1/6, -x/2, x/2 - 1/2),
///   y <= min(7/6, 1 + x/2, 3/2 - x/2) } (the corner edges of C1' lie on
///   y = -x/2 and y = 1 + x/2, those of C2' on y = x/2 - 1/2 and
///   y = 3/2 - x/2): the octagon (0,0) (1/3,-1/6) (2/3,-1/6) (1,0) (1,1)
///   (2/3,7/6) (1/3,7/6) (0,1).
/// V n floor = [0,1]^2 (points inside V see nothing) lies in the umbra; its
/// corners are umbra vertices. "crossing" (each of C1', C2' sticks out of the
/// other). Projecting V's own vertices instead would be wrong: (0,0,-1) seen
/// from Q1 lands at t = 4/5, x' = -1/5 < 0, outside the true C1'.
/// Test 3 checks that the resting box V' gives these same loops.
#[test]
fn test2_occluder_crossing_the_floor() {
    let json = scene(
        r#"[-1,"1/2",4]"#,
        r#"[2,"1/2",4]"#,
        &[cuboid("sunk", ["0", "1"], ["0", "1"], ["-1", "1"])],
        &[floor("floor", 10)],
    );
    let (scene, pairs) = shadows_checked(&json);
    let (pen, umb) = resting_box_loops();
    expect(&pairs[0], Case::Crossing, &pen, &umb);
    let poly = &scene.occluders[0].polyhedron;
    let (q1, q2) = (&scene.light.q1, &scene.light.q2);
    for i in 0..=4 {
        for j in 0..=4 {
            let p = Point3::new(qi(i, 4), qi(j, 4), q("0"));
            assert!(
                in_loop(&p, &pairs[0].umbra, &newell(&scene.receivers[0].vertices)),
                "footprint point {:?} not in the umbra",
                show(std::slice::from_ref(&p))
            );
            assert_eq!(classify_direct(poly, &p, q1, q2), PointClass::Umbra);
        }
    }
    for c in pts(&[
        ["0", "0", "0"],
        ["1", "0", "0"],
        ["1", "1", "0"],
        ["0", "1", "0"],
    ]) {
        assert!(
            pairs[0].umbra.contains(&c),
            "footprint corner is an umbra vertex"
        );
    }
}

/// The loops of the box [0,1]^2 x [0,1] on the floor under
/// (-1,1/2,4)-(2,1/2,4), derived in the comment of test 2.
fn resting_box_loops() -> (Vec<Point3<Rational>>, Vec<Point3<Rational>>) {
    let pen = pts(&[
        ["-2/3", "-1/6", "0"],
        ["5/3", "-1/6", "0"],
        ["5/3", "7/6", "0"],
        ["-2/3", "7/6", "0"],
    ]);
    let umb = pts(&[
        ["0", "0", "0"],
        ["1/3", "-1/6", "0"],
        ["2/3", "-1/6", "0"],
        ["1", "0", "0"],
        ["1", "1", "0"],
        ["2/3", "7/6", "0"],
        ["1/3", "7/6", "0"],
        ["0", "1", "0"],
    ]);
    (pen, umb)
}

// ---------------------------------------------------------------------------
// Test 3: the projection regime, projection against volume tracing.

/// Inside the projection regime `Construction::Volumes` must give exactly the
/// pairs of the projection (`shadows` compares all three constructions field
/// by field: case, loops in space and in the chart).
/// (a) The box [0,1]^2 x [0,1] resting on the floor under
///     (-1,1/2,4)-(2,1/2,4): the loops of test 2 (derived there), "crossing".
/// (b) The same box under the vertical light (1/2,1/2,4)-(1/2,1/2,3), whose
///     line passes through the box: only the top face is front-facing, C' is
///     the image of the top square (the footprint [0,1]^2 lies inside):
///     Q1, t = 4/3: x' = 1/2 + 4/3 (x - 1/2): 0 -> -1/6, 1 -> 7/6,
///       C1' = [-1/6,7/6]^2;
///     Q2, t = 3/2: 0 -> -1/4, 1 -> 5/4, C2' = [-1/4,5/4]^2.
///     C1' inside C2': "nested", penumbra = C2', umbra = C1'.
/// (c) The embedded default scene (a floating and a resting box): the
///     constructions agree (no hand values).
#[test]
fn test3_projection_regime_matches_volumes() {
    let resting = cuboid("resting", ["0", "1"], ["0", "1"], ["0", "1"]);
    let json = scene(
        r#"[-1,"1/2",4]"#,
        r#"[2,"1/2",4]"#,
        std::slice::from_ref(&resting),
        &[floor("floor", 10)],
    );
    let (_, pairs) = shadows_checked(&json);
    let (pen, umb) = resting_box_loops();
    expect(&pairs[0], Case::Crossing, &pen, &umb);
    assert!(pairs[0].detail.is_some(), "(a) is in the projection regime");

    let json = scene(
        r#"["1/2","1/2",4]"#,
        r#"["1/2","1/2",3]"#,
        &[resting],
        &[floor("floor", 10)],
    );
    let (_, pairs) = shadows_checked(&json);
    let pen = pts(&[
        ["-1/4", "-1/4", "0"],
        ["5/4", "-1/4", "0"],
        ["5/4", "5/4", "0"],
        ["-1/4", "5/4", "0"],
    ]);
    let umb = pts(&[
        ["-1/6", "-1/6", "0"],
        ["7/6", "-1/6", "0"],
        ["7/6", "7/6", "0"],
        ["-1/6", "7/6", "0"],
    ]);
    expect(&pairs[0], Case::Nested, &pen, &umb);

    let (_, pairs) = shadows_checked(penumbra::DEFAULT_SCENE);
    assert_eq!(pairs.len(), 2);
    assert!(pairs.iter().all(|p| p.detail.is_some()));
}

// ---------------------------------------------------------------------------
// Test 4: receivers behind the light.

/// docs/formats.md, case labels: `facing-away` when neither light endpoint is
/// strictly on the receiver's lit side; otherwise `none` when the clipped
/// penumbra is empty.
/// (a) Tall box [0,1]^2 x [0,5], light (-3,0,2)-(-3,1,2) (test 1), and
///   - "wall": the square x = -5, y in [-10,10], z in [0,10], listed
///     (-5,-10,0) (-5,10,0) (-5,10,10) (-5,-10,10): Newell normal
///     (0,20,0) x (0,0,10) = (200,0,0), lit side +x, toward the light
///     (h = x + 5: h(Q) = 2 > 0). Every segment from a light point (x = -3)
///     to the wall (x = -5) has x <= -3 and misses the box (x >= 0): nothing
///     reaches it, "none", empty loops.
///   - "wall backwards": the same square listed in reverse, lit side -x:
///     h(Q1) = h(Q2) = -2, "facing-away".
///
/// (b) Cube [0,1]^2 x [1,2], light (0,0,10)-(4,0,10), and
///   - "ceiling": [-10,10]^2 in z = 12 listed (-10,-10,12) (-10,10,12)
///     (10,10,12) (10,-10,12): normal (0,20,0) x (20,0,0) = (0,0,-400), lit
///     side down, toward the light (h = 12 - z, h(Q) = 2 > 0); the cube has
///     h in [10,11], farther than the light (outside the regime). Segments
///     from the light (z = 10) to the ceiling have z >= 10 > 2: "none".
///   - "ceiling backwards": lit side up, h(Q) = -2: "facing-away".
///   - "light plane": [10,20] x [-10,10] in z = 10, the light's own plane,
///     listed (10,-10,10) (10,10,10) (20,10,10) (20,-10,10), facing down
///     (a light endpoint on the receiver polygon itself is refused by the
///     scene rules, so the tile avoids x <= 4): h(Q1) = h(Q2) = 0, no
///     endpoint strictly on the lit side: "facing-away".
#[test]
fn test4_receivers_behind_the_light() {
    let tall = cuboid("tall", ["0", "1"], ["0", "1"], ["0", "5"]);
    let wall = r#"{ "name": "wall", "vertices": [[-5,-10,0],[-5,10,0],[-5,10,10],[-5,-10,10]] }"#;
    let wall_back = r#"{ "name": "wall backwards", "vertices": [[-5,-10,10],[-5,10,10],[-5,10,0],[-5,-10,0]] }"#;
    let json = scene(
        "[-3,0,2]",
        "[-3,1,2]",
        &[tall],
        &[wall.to_string(), wall_back.to_string()],
    );
    let (_, pairs) = shadows_checked(&json);
    assert_eq!(pairs.len(), 2);
    expect(&pairs[0], Case::None, &[], &[]);
    expect(&pairs[1], Case::FacingAway, &[], &[]);

    let cube = cuboid("cube", ["0", "1"], ["0", "1"], ["1", "2"]);
    let ceiling =
        r#"{ "name": "ceiling", "vertices": [[-10,-10,12],[-10,10,12],[10,10,12],[10,-10,12]] }"#;
    let ceiling_back = r#"{ "name": "ceiling backwards", "vertices": [[-10,-10,12],[10,-10,12],[10,10,12],[-10,10,12]] }"#;
    let light_plane =
        r#"{ "name": "light plane", "vertices": [[10,-10,10],[10,10,10],[20,10,10],[20,-10,10]] }"#;
    let json = scene(
        "[0,0,10]",
        "[4,0,10]",
        &[cube],
        &[
            ceiling.to_string(),
            ceiling_back.to_string(),
            light_plane.to_string(),
        ],
    );
    let (_, pairs) = shadows_checked(&json);
    assert_eq!(pairs.len(), 3);
    expect(&pairs[0], Case::None, &[], &[]);
    expect(&pairs[1], Case::FacingAway, &[], &[]);
    expect(&pairs[2], Case::FacingAway, &[], &[]);
}

// ---------------------------------------------------------------------------
// Test 5: two occluders whose combined umbra exceeds the union of umbrae.

/// Light Q(t) = (4t, 0, 4), i.e. Q1 = (0,0,4), Q2 = (4,0,4); floor
/// [-20,20]^2; two disjoint boxes at different heights whose x ranges overlap:
///   A = [0,5/2] x [-1,1] x [2,3],   B = [7/4,4] x [-1,1] x [1,3/2].
/// Point P = (2,0,0). The segment [P, Q(t)] lies in y = 0 and at height z
/// passes through x(z) = 2 + z (t - 1/2).
///   A: for t <= 1/2, x(z) <= 2 and x(2) = 1 + 2t >= 1 > 0: hidden. For
///      t > 1/2, x(z) grows with z, smallest at z = 2: 1 + 2t <= 5/2 iff
///      t <= 3/4. Hidden interval [0, 3/4].
///   B: for t < 1/2, x(z) < 2 everywhere; x is largest at z = 1:
///      2 + (t - 1/2) >= 7/4 iff t >= 1/4. For t >= 1/2, x(z) in
///      [2, 2 + 3/4] on z in [1,3/2], inside [7/4,4]. Hidden [1/4, 1].
///   Together: [0,1], P is in the combined umbra; alone each leaves a quarter
///   of the light visible ((3/4,1] and [0,1/4)): penumbra.
/// Loops (projection regime, h = z; t = 4/(4 - z): z = 2 -> 2, z = 3 -> 4,
/// z = 1 -> 4/3, z = 3/2 -> 8/5; y' = t y):
///   A from Q1: x' = t x: (0,+-2) (5,+-2) (0,+-4) (10,+-4):
///     C1' = [0,10] x [-4,4].
///   A from Q2: x' = 4 + t (x - 4): z = 2: 0 -> -4, 5/2 -> 1; z = 3:
///     0 -> -12, 5/2 -> -2: C2' = (-12,-4) (-2,-4) (1,-2) (1,2) (-2,4)
///     (-12,4) ((-4,+-2) inside).
///   Penumbra(A) = [-12,10] x [-4,4]. Umbra(A) = C1' n C2': x in [0,1],
///     |y| <= 4 - (2/3)(x + 2) (the edge (-2,-4)-(1,-2) and its mirror):
///     (0,-8/3) (1,-2) (1,2) (0,8/3). "crossing".
///   B from Q1: z = 1: x' = 4x/3: 7/4 -> 7/3, 4 -> 16/3, y' = +-4/3;
///     z = 3/2: x' = 8x/5: 7/4 -> 14/5, 4 -> 32/5, y' = +-8/5:
///     C1' = (7/3,-4/3) (14/5,-8/5) (32/5,-8/5) (32/5,8/5) (14/5,8/5)
///     (7/3,4/3) ((16/3,+-4/3) inside).
///   B from Q2: z = 1: 7/4 -> 4 - 3 = 1, 4 -> 4; z = 3/2: 7/4 -> 4 - 18/5 =
///     2/5, 4 -> 4: C2' = [2/5,4] x [-8/5,8/5] ((1,+-4/3) inside).
///   Penumbra(B) = [2/5,32/5] x [-8/5,8/5]. Umbra(B) = C1' cut by x <= 4:
///     (7/3,-4/3) (14/5,-8/5) (4,-8/5) (4,8/5) (14/5,8/5) (7/3,4/3).
///     "crossing".
/// P = (2,0): inside both penumbrae; outside umbra(A) (x > 1) and umbra(B)
/// (x < 7/3), in agreement with its per-occluder intervals.
#[test]
fn test5_combined_umbra_exceeds_union_of_umbrae() {
    let a = cuboid("A", ["0", "5/2"], ["-1", "1"], ["2", "3"]);
    let b = cuboid("B", ["7/4", "4"], ["-1", "1"], ["1", "3/2"]);
    let json = scene("[0,0,4]", "[4,0,4]", &[a, b], &[floor("floor", 20)]);
    let (scene, pairs) = shadows_checked(&json);
    assert_eq!(pairs.len(), 2);
    expect(
        &pairs[0],
        Case::Crossing,
        &pts(&[
            ["-12", "-4", "0"],
            ["10", "-4", "0"],
            ["10", "4", "0"],
            ["-12", "4", "0"],
        ]),
        &pts(&[
            ["0", "-8/3", "0"],
            ["1", "-2", "0"],
            ["1", "2", "0"],
            ["0", "8/3", "0"],
        ]),
    );
    expect(
        &pairs[1],
        Case::Crossing,
        &pts(&[
            ["2/5", "-8/5", "0"],
            ["32/5", "-8/5", "0"],
            ["32/5", "8/5", "0"],
            ["2/5", "8/5", "0"],
        ]),
        &pts(&[
            ["7/3", "-4/3", "0"],
            ["14/5", "-8/5", "0"],
            ["4", "-8/5", "0"],
            ["4", "8/5", "0"],
            ["14/5", "8/5", "0"],
            ["7/3", "4/3", "0"],
        ]),
    );

    let pa = &scene.occluders[0].polyhedron;
    let pb = &scene.occluders[1].polyhedron;
    let (q1, q2) = (&scene.light.q1, &scene.light.q2);
    let p = p3("2", "0", "0");
    let normal = newell(&scene.receivers[0].vertices);
    for pair in &pairs {
        assert!(in_loop(&p, &pair.penumbra, &normal), "P in each penumbra");
        assert!(!in_loop(&p, &pair.umbra, &normal), "P outside each umbra");
    }
    let ia = Hidden::Interval(q("0"), q("3/4"));
    let ib = Hidden::Interval(q("1/4"), q("1"));
    assert_eq!(hidden_interval(pa, &p, q1, q2), ia);
    assert_eq!(hidden_interval(pb, &p, q1, q2), ib);
    assert_eq!(classify_direct(pa, &p, q1, q2), PointClass::Penumbra);
    assert_eq!(classify_direct(pb, &p, q1, q2), PointClass::Penumbra);

    let both = shadow_function(&[pa, pb], &p, q1, q2);
    assert_eq!(both.per_occluder, vec![ia.clone(), ib.clone()]);
    assert_eq!(both.hidden, vec![(q("0"), q("1"))]);
    assert!(both.visible.is_empty(), "visible {:?}", both.visible);
    assert_eq!(both.visible_fraction, q("0"));
    assert_eq!(both.class(), PointClass::Umbra);

    let only_a = shadow_function(&[pa], &p, q1, q2);
    assert_eq!(only_a.per_occluder, vec![ia]);
    assert_eq!(only_a.hidden, vec![(q("0"), q("3/4"))]);
    assert_eq!(only_a.visible, vec![(q("3/4"), q("1"))]);
    assert_eq!(only_a.visible_fraction, q("1/4"));
    assert_eq!(only_a.class(), PointClass::Penumbra);

    let only_b = shadow_function(&[pb], &p, q1, q2);
    assert_eq!(only_b.per_occluder, vec![ib]);
    assert_eq!(only_b.hidden, vec![(q("1/4"), q("1"))]);
    assert_eq!(only_b.visible, vec![(q("0"), q("1/4"))]);
    assert_eq!(only_b.visible_fraction, q("1/4"));
    assert_eq!(only_b.class(), PointClass::Penumbra);

    // On the grid, the per-occluder intervals agree with the direct classes,
    // and the combined class is consistent with them.
    for pair in &pairs[..1] {
        for s in samples(&scene, pair, 21) {
            let f = shadow_function(&[pa, pb], &s, q1, q2);
            let mut classes = Vec::new();
            for (k, poly) in [pa, pb].into_iter().enumerate() {
                let c = classify_direct(poly, &s, q1, q2);
                let h = &f.per_occluder[k];
                let at = show(std::slice::from_ref(&s));
                assert_eq!(*h == Hidden::Nothing, c == PointClass::Lit, "{k} at {at:?}");
                assert_eq!(h.is_all(), c == PointClass::Umbra, "{k} at {at:?}");
                classes.push(c);
            }
            let combined = f.class();
            if classes.iter().all(|c| *c == PointClass::Lit) {
                assert_eq!(combined, PointClass::Lit);
            } else if classes.contains(&PointClass::Umbra) {
                assert_eq!(combined, PointClass::Umbra);
            } else {
                assert_ne!(combined, PointClass::Lit);
            }
        }
    }
}

// ---------------------------------------------------------------------------
// Test 6: a light segment crossing the receiver plane.

/// Cube V = [0,1]^2 x [1,2] above the floor [-10,10]^2, vertical light
/// (-3,1/2,-1)-(-3,1/2,3) (and the same with the endpoints swapped). Only the
/// part above the floor lights it (docs/geometry.md, section 1): the clipped light
/// is Q* = (-3,1/2,0) - (-3,1/2,3), Q* on the floor plane.
///
/// Umbra: a segment from Q* to a floor point lies in the floor and misses V
/// (z >= 1): U(Q*) n floor = empty, umbra empty.
/// Penumbra: the triangle (Q*, Q2, P) lies in the vertical half-plane from
/// the light's line toward P; with r the horizontal distance from
/// O = (-3,1/2) in that half-plane it is { 0 <= r, 0 <= z <= 3 (1 - r/r_P) }.
/// V meets the half-plane in [r_in, r_out] x [1,2] when the ray from O toward
/// P meets the square [0,1]^2 (r_in its entry distance), and the triangle
/// meets that rectangle iff its corner (r_in, 1) is in it: r_P >= 3/2 r_in.
/// So the penumbra is the cone from O over the square's near side x = 0
/// (rays y = 1/2 -+ (x+3)/6 through (0,0) and (0,1)) beyond that side scaled
/// by 3/2 from O (its image from Q2 at t = 3/(3-1)): x = -3 + 3/2 * 3 = 3/2,
/// y = 1/2 + 3/2 (y - 1/2): 0 -> -1/4, 1 -> 5/4. Unbounded (light points
/// between heights 1 and 2 cast unbounded shadows), cut by x = 10 at
/// y = 1/2 -+ 13/6 = -5/3, 8/3:
///   (3/2,-1/4) (10,-5/3) (10,8/3) (3/2,5/4).
/// Label: U(Q*) n plane is empty, so it is contained in U(Q2) n plane: by the
/// precedence of formats.md (nested before separate) "nested".
/// The unclipped light gives the same direct classes here (the part of the
/// triangle (Q1, Q2, P) above the floor is the triangle (Q*, Q2, P), and
/// [P, Q1] stays below the floor), so both lights are checked directly; the
/// volumes are built from the clipped light.
#[test]
fn test6_light_crossing_the_floor() {
    let cube = cuboid("cube", ["0", "1"], ["0", "1"], ["1", "2"]);
    let pen = pts(&[
        ["3/2", "-1/4", "0"],
        ["10", "-5/3", "0"],
        ["10", "8/3", "0"],
        ["3/2", "5/4", "0"],
    ]);
    let star = p3("-3", "1/2", "0");
    let top = p3("-3", "1/2", "3");
    for swapped in [false, true] {
        let (q1, q2) = (r#"[-3,"1/2",-1]"#, r#"[-3,"1/2",3]"#);
        let (q1, q2) = if swapped { (q2, q1) } else { (q1, q2) };
        let json = scene(q1, q2, std::slice::from_ref(&cube), &[floor("floor", 10)]);
        let (scene, pairs) = shadows(&json);
        assert_eq!(pairs.len(), 1);
        expect(&pairs[0], Case::Nested, &pen, &[]);
        let clipped = if swapped {
            Light {
                q1: top.clone(),
                q2: star.clone(),
            }
        } else {
            Light {
                q1: star.clone(),
                q2: top.clone(),
            }
        };
        check_points(&scene, &pairs[0], &clipped, &clipped);
        let poly = &scene.occluders[0].polyhedron;
        for s in samples(&scene, &pairs[0], 21) {
            assert_eq!(
                classify_direct(poly, &s, &scene.light.q1, &scene.light.q2),
                classify_direct(poly, &s, &clipped.q1, &clipped.q2),
                "unclipped vs clipped light at {:?}",
                show(std::slice::from_ref(&s))
            );
        }
    }
}
