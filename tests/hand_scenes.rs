//! Hand-computed scenes: every expected loop below is derived by hand in the
//! comment above it (central projection onto the receiver plane, convex hull,
//! convex intersection, clipping), never copied from the program's output.
//!
//! Conventions (docs/formats.md): loops are counter-clockwise seen from the lit
//! side, have no repeated closing vertex and no three consecutive collinear
//! vertices, and start at the lexicographically smallest (x, y, z) vertex.
//!
//! Projection used throughout: for a receiver plane with signed height h
//! (positive on the lit side), a point x seen from the light point Q lands at
//!     x' = Q + t (x - Q),   t = h(Q) / (h(Q) - h(x)).
//! In the projection regime the image C_k' of the occluder from Q_k is the
//! convex hull of the images of its vertices (its boundary is the image of the
//! silhouette C_k), so the derivations list the vertex images and their hull.
//!
//! For every scene the tests also check, with code written here (not the
//! crate's own checkers): both constructions (hull/intersection and the P_L/P_R
//! strings) give identical pairs; every loop lies in the receiver plane, is
//! closed, strictly convex, counter-clockwise seen from the lit side and starts
//! at its lexicographically smallest vertex; every umbra vertex lies in the
//! penumbra.

mod common;
use common::hand::*;

use penumbra::kernel::{Point2, Point3, Rational};
use penumbra::testing::verify;
use penumbra::{Case, PairShadow, Scene};

// ---------------------------------------------------------------------------
// Helpers

fn pts2(v: &[[&str; 2]]) -> Vec<Point2<Rational>> {
    v.iter().map(|[x, y]| Point2 { x: q(x), y: q(y) }).collect()
}

fn show2(v: &[Point2<Rational>]) -> Vec<String> {
    v.iter().map(|p| format!("({}, {})", p.x, p.y)).collect()
}

/// Runs the constructions, checks they agree (`verify::constructions`) and
/// the invariants, and returns the pairs of the hull/intersection
/// construction.
fn shadows(json: &str) -> Vec<PairShadow<Rational>> {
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
    hull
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

/// Compares two chart polygons as cycles (same vertices in the same cyclic
/// order, any starting point).
fn same_cycle(what: &str, got: &[Point2<Rational>], expected: &[Point2<Rational>]) {
    let ok = got.len() == expected.len()
        && (0..got.len().max(1)).any(|k| {
            got.is_empty() || (0..got.len()).all(|i| got[(i + k) % got.len()] == expected[i])
        });
    assert!(
        ok,
        "{what}\n got      {:?}\n expected {:?}",
        show2(got),
        show2(expected)
    );
}

const BOX_FACES: &str = "[[0,3,2,1],[4,5,6,7],[0,1,5,4],[1,2,6,5],[2,3,7,6],[3,0,4,7]]";

/// The box [0,1]^2 x [z0, z0 + 1] (vertices 0-3 bottom, 4-7 top).
fn unit_box(name: &str, z0: i64) -> String {
    let z1 = z0 + 1;
    format!(
        r#"{{ "name": "{name}",
  "vertices": [[0,0,{z0}],[1,0,{z0}],[1,1,{z0}],[0,1,{z0}],[0,0,{z1}],[1,0,{z1}],[1,1,{z1}],[0,1,{z1}]],
  "faces": {BOX_FACES} }}"#
    )
}

const FLOOR: &str =
    r#"{ "name": "floor", "vertices": [[-10,-10,0],[10,-10,0],[10,10,0],[-10,10,0]] }"#;

fn scene(q1: &str, q2: &str, occluders: &[String], receivers: &[&str]) -> String {
    format!(
        r#"{{ "format": "penumbra-scene/1", "light": {{ "q1": {q1}, "q2": {q2} }},
  "occluders": [{}], "receivers": [{}] }}"#,
        occluders.join(","),
        receivers.join(",")
    )
}

// ---------------------------------------------------------------------------
// Scene 1: the check of docs/geometry.md section 3.

/// Unit cube [0,1]^2 x [1,2] over the floor z = 0, light (0,0,10)-(4,0,10).
///
/// Floor: h = z, h(Q1) = h(Q2) = 10; z = 1 gives t = 10/9, z = 2 gives t = 5/4.
/// The chart is (x, y).
///
/// From Q1 = (0,0,10): x' = t x, y' = t y.
///   bottom (t = 10/9): (0,0) (10/9,0) (10/9,10/9) (0,10/9)
///   top    (t = 5/4):  (0,0) (5/4,0)  (5/4,5/4)   (0,5/4)
///   Q1 lies in the planes x = 0 and y = 0 (two faces edge-on); only the top
///   face is front-facing. Hull: the top image, C1' = [0,5/4]^2, so C1' spans
///   x in [0, 5/4] as docs/geometry.md says.
/// From Q2 = (4,0,10): x' = 4 + t (x - 4), y' = t y.
///   bottom: x = 0 -> 4 - 40/9 = -4/9, x = 1 -> 4 - 30/9 = 2/3; y -> 0, 10/9
///   top:    x = 0 -> 4 - 5 = -1,      x = 1 -> 4 - 15/4 = 1/4; y -> 0, 5/4
///   Front faces: top and x = 1 (y = 0 edge-on). Hull:
///   C2' = (-1,0) (2/3,0) (2/3,10/9) (1/4,5/4) (-1,5/4); x in [-1, 2/3] as
///   docs/geometry.md says ((1/4,0) lies on the edge y = 0, (-4/9, *) inside).
/// Penumbra = conv(C1' u C2'): the extreme points are (-1,0), (5/4,0),
///   (5/4,5/4), (-1,5/4); (0,5/4) and (1/4,5/4) lie on the top edge y = 5/4,
///   (2/3,10/9) below it. Rectangle [-1,5/4] x [0,5/4].
/// Umbra = C1' n C2' = C2' cut by x >= 0 (C1' adds nothing else: C2' has
///   x <= 2/3 < 5/4 and y <= 5/4): (0,0) (2/3,0) (2/3,10/9) (1/4,5/4) (0,5/4).
/// Neither contains the other and the umbra has area: "crossing".
#[test]
fn scene1_cube_over_floor_crossing() {
    let json = scene("[0,0,10]", "[4,0,10]", &[unit_box("cube", 1)], &[FLOOR]);
    let pairs = shadows(&json);
    assert_eq!(pairs.len(), 1);
    let pen = pts(&[
        ["-1", "0", "0"],
        ["5/4", "0", "0"],
        ["5/4", "5/4", "0"],
        ["-1", "5/4", "0"],
    ]);
    let umb = pts(&[
        ["0", "0", "0"],
        ["2/3", "0", "0"],
        ["2/3", "10/9", "0"],
        ["1/4", "5/4", "0"],
        ["0", "5/4", "0"],
    ]);
    expect(&pairs[0], Case::Crossing, &pen, &umb);
    // The unclipped endpoint shadows of docs/geometry.md's check, in the chart (x, y).
    let d = pairs[0].detail.as_ref().expect("projected pair has detail");
    same_cycle(
        "C1'",
        &d.c1.points,
        &pts2(&[["0", "0"], ["5/4", "0"], ["5/4", "5/4"], ["0", "5/4"]]),
    );
    same_cycle(
        "C2'",
        &d.c2.points,
        &pts2(&[
            ["-1", "0"],
            ["2/3", "0"],
            ["2/3", "10/9"],
            ["1/4", "5/4"],
            ["-1", "5/4"],
        ]),
    );
}

// ---------------------------------------------------------------------------
// Scene 2: nested, the light's line through the occluder.

/// Cube [0,1]^2 x [1,2], vertical light (1/2,1/2,10)-(1/2,1/2,8): the line
/// x = y = 1/2 passes through the cube, the segment stays above z = 2.
///
/// From Q = (1/2,1/2,H), H > 2: all four side faces are back-facing (Q is
/// strictly between their planes), only the top face is front-facing, so C'
/// is the image of the top square: t = H/(H-2), x' = 1/2 + t (x - 1/2).
///   Q1, H = 10: t = 5/4, x = 0 -> 1/2 - 5/8 = -1/8, x = 1 -> 9/8:
///     C1' = [-1/8, 9/8]^2.
///   Q2, H = 8: t = 4/3, x = 0 -> 1/2 - 2/3 = -1/6, x = 1 -> 7/6:
///     C2' = [-1/6, 7/6]^2.
///   (The bottom images, t = 10/9 and 8/7, lie inside.)
/// C1' is inside C2': "nested"; penumbra = C2' (lower endpoint), umbra = C1'
/// (upper endpoint).
#[test]
fn scene2_vertical_light_nested() {
    let json = scene(
        r#"["0.5","0.5",10]"#,
        r#"["0.5","0.5",8]"#,
        &[unit_box("cube", 1)],
        &[FLOOR],
    );
    let pairs = shadows(&json);
    let pen = pts(&[
        ["-1/6", "-1/6", "0"],
        ["7/6", "-1/6", "0"],
        ["7/6", "7/6", "0"],
        ["-1/6", "7/6", "0"],
    ]);
    let umb = pts(&[
        ["-1/8", "-1/8", "0"],
        ["9/8", "-1/8", "0"],
        ["9/8", "9/8", "0"],
        ["-1/8", "9/8", "0"],
    ]);
    expect(&pairs[0], Case::Nested, &pen, &umb);
}

// ---------------------------------------------------------------------------
// Scene 3: separate (long light, empty umbra).

/// Cube [0,1]^2 x [1,2] over the floor, light (-8,0,10)-(9,1,10).
///
/// From Q1 = (-8,0,10): x' = -8 + t (x + 8), y' = t y.
///   bottom (t = 10/9): x = 0 -> 8/9, x = 1 -> 2;     y -> 0, 10/9
///   top    (t = 5/4):  x = 0 -> 2,   x = 1 -> 13/4;  y -> 0, 5/4
///   Front faces: top, x = 0 (y = 0 edge-on). Hull:
///   C1' = (8/9,0) (13/4,0) (13/4,5/4) (2,5/4) (8/9,10/9)
///   ((2,10/9) is below the edge (8/9,10/9)-(2,5/4), (2,0) on y = 0).
/// From Q2 = (9,1,10): x' = 9 + t (x - 9), y' = 1 + t (y - 1).
///   bottom: x = 0 -> -1, x = 1 -> 1/9;    y = 0 -> -1/9, y = 1 -> 1
///   top:    x = 0 -> -9/4, x = 1 -> -1;   y = 0 -> -1/4, y = 1 -> 1
///   Front faces: top, x = 1 (y = 1 edge-on). Hull:
///   C2' = (-9/4,-1/4) (-1,-1/4) (1/9,-1/9) (1/9,1) (-9/4,1).
/// C1' has x >= 8/9, C2' has x <= 1/9: disjoint, umbra empty, "separate".
/// Penumbra = conv of both:
///   lower chain from (-9/4,-1/4): to (-1,-1/4) (slope 0), then from (-1,-1/4)
///   the slopes are 1/8 to (1/9,-1/9), 9/68 to (8/9,0), 1/17 to (13/4,0):
///   the smallest wins, (13/4,0). Right side (13/4,0)-(13/4,5/4).
///   Upper chain from (13/4,5/4) to (-9/4,1): the line has y = 1 + (x+9/4)/22,
///   which is 1 + 17/88 < 5/4 at x = 2, so (2,5/4) is a vertex; the line
///   (2,5/4)-(-9/4,1) has y = 1 + (x+9/4)/17, above (8/9,10/9) (1 + 113/612)
///   and above (1/9,1) (1 + 5/36).
///   Penumbra = (-9/4,-1/4) (-1,-1/4) (13/4,0) (13/4,5/4) (2,5/4) (-9/4,1).
#[test]
fn scene3_long_light_separate() {
    let json = scene("[-8,0,10]", "[9,1,10]", &[unit_box("cube", 1)], &[FLOOR]);
    let pairs = shadows(&json);
    let pen = pts(&[
        ["-9/4", "-1/4", "0"],
        ["-1", "-1/4", "0"],
        ["13/4", "0", "0"],
        ["13/4", "5/4", "0"],
        ["2", "5/4", "0"],
        ["-9/4", "1", "0"],
    ]);
    expect(&pairs[0], Case::Separate, &pen, &[]);
}

// ---------------------------------------------------------------------------
// Scene 4: point light.

/// Cube [0,1]^2 x [1,2], point light q1 = q2 = (3,-2,10).
///
/// x' = 3 + t (x - 3), y' = -2 + t (y + 2).
///   top (t = 5/4):     x = 0 -> -3/4, x = 1 -> 1/2;  y = 0 -> 1/2, y = 1 -> 7/4
///   bottom (t = 10/9): x = 0 -> -1/3, x = 1 -> 7/9;  y = 0 -> 2/9, y = 1 -> 4/3
/// Front faces: top, x = 1, y = 0. Hull of the 8 images (every turn checked
/// positive: 50/162, 100/81, 50/162, 25/48, 25/16, 25/48):
///   (-3/4,1/2) (-1/3,2/9) (7/9,2/9) (7/9,4/3) (1/2,7/4) (-3/4,7/4)
/// ((1/2,1/2) and (-1/3,4/3) are inside). Umbra = penumbra, "point".
#[test]
fn scene4_point_light() {
    let json = scene("[3,-2,10]", "[3,-2,10]", &[unit_box("cube", 1)], &[FLOOR]);
    let pairs = shadows(&json);
    let loop_ = pts(&[
        ["-3/4", "1/2", "0"],
        ["-1/3", "2/9", "0"],
        ["7/9", "2/9", "0"],
        ["7/9", "4/3", "0"],
        ["1/2", "7/4", "0"],
        ["-3/4", "7/4", "0"],
    ]);
    expect(&pairs[0], Case::Point, &loop_, &loop_);
}

// ---------------------------------------------------------------------------
// Scene 5: tilted receiver with decimal-string coordinates.

/// Receiver in the plane z = x/10, given with strings: (-3,-3,"-0.3"),
/// (3,-3,"0.3"), (3,3,"0.3"), (-3,3,"-0.3") ("0.3" is exactly 3/10; the
/// binary64 0.3 is not, and would put the vertices off one plane). CCW seen
/// from above; h = z - x/10, the chart drops z: (x, y).
/// Cube [0,1]^2 x [1,2]; light (0,0,10)-(1,0,10).
///
/// h of the cube: (0,*,1) -> 1, (1,*,1) -> 9/10, (0,*,2) -> 2, (1,*,2) -> 19/10.
/// From Q1 = (0,0,10), h(Q1) = 10, t = 10/(10 - h):
///   (0,y,1): t = 10/9    -> (0, 10y/9, 0)
///   (1,y,1): t = 100/91  -> (100/91, 100y/91, 10 - 900/91 = 10/91)
///   (0,y,2): t = 5/4     -> (0, 5y/4, 0)
///   (1,y,2): t = 100/81  -> (100/81, 100y/81, 10 - 800/81 = 10/81)
///   Hull: C1' = (0,0) (100/81,0) (100/81,100/81) (0,5/4).
/// From Q2 = (1,0,10), h(Q2) = 99/10, t = (99/10)/(99/10 - h):
///   (0,y,1): t = 99/89 -> (1 - 99/89 = -10/89, 99y/89, -1/89)
///   (1,y,1): t = 11/10 -> (1, 11y/10, 1/10)
///   (0,y,2): t = 99/79 -> (1 - 99/79 = -20/79, 99y/79, -2/79)
///   (1,y,2): t = 99/80 -> (1, 99y/80, 1/10)
///   Hull: C2' = (-20/79,0) (1,0) (1,99/80) (-20/79,99/79).
/// Both top edges lie on the line y = (100 - x)/80 (the pencil plane through
/// the light's line y = 0, z = 10 and the parallel cube edge y = 1, z = 2),
/// and both bottom edges on y = 0 (the pencil plane y = 0).
/// Penumbra: x from -20/79 to 100/81 between y = 0 and that line:
///   (-20/79,0) (100/81,0) (100/81,100/81) (-20/79,99/79).
/// Umbra: x from 0 to 1: (0,0) (1,0) (1,99/80) (0,5/4).
/// Lifted with z = x/10: -20/79 -> -2/79, 100/81 -> 10/81, 1 -> 1/10.
/// "crossing" (each of C1', C2' sticks out of the other).
#[test]
fn scene5_tilted_receiver_decimal_strings() {
    let rec = r#"{ "name": "ramp", "vertices":
      [["-3","-3","-0.3"],["3","-3","0.3"],["3","3","0.3"],["-3","3","-0.3"]] }"#;
    let json = scene("[0,0,10]", "[1,0,10]", &[unit_box("cube", 1)], &[rec]);
    let pairs = shadows(&json);
    let pen = pts(&[
        ["-20/79", "0", "-2/79"],
        ["100/81", "0", "10/81"],
        ["100/81", "100/81", "10/81"],
        ["-20/79", "99/79", "-2/79"],
    ]);
    let umb = pts(&[
        ["0", "0", "0"],
        ["1", "0", "0.1"],
        ["1", "99/80", "0.1"],
        ["0", "5/4", "0"],
    ]);
    expect(&pairs[0], Case::Crossing, &pen, &umb);
    let ten = q("10");
    for p in pairs[0].penumbra.iter().chain(&pairs[0].umbra) {
        assert_eq!(p.z.clone() * ten.clone(), p.x, "off the plane z = x/10");
    }
}

// ---------------------------------------------------------------------------
// Scene 6: a box resting on the floor.

/// Box [0,1]^2 x [0,1] (bottom face in z = 0), light (-1,1/2,4)-(2,1/2,4).
///
/// Bottom vertices have h = 0, t = 1: they project to themselves, (0,0)
/// (1,0) (1,1) (0,1). Top vertices: t = 4/3, y' = 1/2 + 4/3 (y - 1/2):
/// y = 0 -> -1/6, y = 1 -> 7/6.
///   Q1 = (-1,1/2,4): x' = -1 + 4/3 (x + 1): x = 0 -> 1/3, x = 1 -> 5/3.
///     C1' = hull = (0,0) (1/3,-1/6) (5/3,-1/6) (5/3,7/6) (1/3,7/6) (0,1)
///     ((1,0), (1,1) inside).
///   Q2 = (2,1/2,4): x' = 2 + 4/3 (x - 2): x = 0 -> -2/3, x = 1 -> 2/3.
///     C2' = hull = (-2/3,-1/6) (2/3,-1/6) (1,0) (1,1) (2/3,7/6) (-2/3,7/6)
///     ((0,0), (0,1) inside).
/// Penumbra = conv = [-2/3,5/3] x [-1/6,7/6].
/// Umbra = C1' n C2': C1' gives x >= 0 and the corner cuts at x = 0..1/3,
/// C2' gives x <= 1 and the corner cuts at x = 2/3..1, both give
/// -1/6 <= y <= 7/6; the octagon
///   (0,0) (1/3,-1/6) (2/3,-1/6) (1,0) (1,1) (2/3,7/6) (1/3,7/6) (0,1).
/// The box's footprint (the bottom face) is a subset of the umbra; its corners
/// are umbra vertices. "crossing".
#[test]
fn scene6_box_resting_on_floor() {
    let json = scene(
        r#"[-1,"1/2",4]"#,
        r#"[2,"1/2",4]"#,
        &[unit_box("box", 0)],
        &[FLOOR],
    );
    let pairs = shadows(&json);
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
    expect(&pairs[0], Case::Crossing, &pen, &umb);
    for p in pts(&[
        ["0", "0", "0"],
        ["1", "0", "0"],
        ["1", "1", "0"],
        ["0", "1", "0"],
    ]) {
        assert!(
            pairs[0].umbra.contains(&p),
            "bottom corner is an umbra vertex"
        );
    }
}

// ---------------------------------------------------------------------------
// Scene 7: a receiver that clips the loops.

/// Scene 1 (cube [0,1]^2 x [1,2], light (0,0,10)-(4,0,10)) on the small floor
/// tile [1/2,2] x [1/2,2] (z = 0).
///
/// Unclipped (scene 1): penumbra [-1,5/4] x [0,5/4]; umbra (0,0) (2/3,0)
/// (2/3,10/9) (1/4,5/4) (0,5/4).
/// Penumbra clipped by x >= 1/2 and y >= 1/2 (x <= 2, y <= 2 do not cut):
///   [1/2,5/4] x [1/2,5/4].
/// Umbra clipped by x >= 1/2 and y >= 1/2: the edge (2/3,10/9)-(1/4,5/4)
///   meets x = 1/2 at y = 10/9 + (1/6)/(5/12) * (5/36) = 10/9 + 1/18 = 7/6;
///   the edge x = 2/3 meets y = 1/2 at (2/3,1/2):
///   (1/2,1/2) (2/3,1/2) (2/3,10/9) (1/2,7/6).
/// The case describes the unclipped shadows: "crossing".
#[test]
fn scene7_receiver_clips_loops() {
    let tile =
        r#"{ "name": "tile", "vertices": [["1/2","1/2",0],[2,"1/2",0],[2,2,0],["1/2",2,0]] }"#;
    let json = scene("[0,0,10]", "[4,0,10]", &[unit_box("cube", 1)], &[tile]);
    let pairs = shadows(&json);
    let pen = pts(&[
        ["1/2", "1/2", "0"],
        ["5/4", "1/2", "0"],
        ["5/4", "5/4", "0"],
        ["1/2", "5/4", "0"],
    ]);
    let umb = pts(&[
        ["1/2", "1/2", "0"],
        ["2/3", "1/2", "0"],
        ["2/3", "10/9", "0"],
        ["1/2", "7/6", "0"],
    ]);
    expect(&pairs[0], Case::Crossing, &pen, &umb);
}

// ---------------------------------------------------------------------------
// Scene 8: no shadow, facing away.

/// Cube [0,1]^2 x [1,2], light (0,0,10)-(4,0,10), three receivers:
/// - "ceiling": the square [-10,10]^2 in z = 3, CCW seen from above (lit side
///   up, h(Q) = 7 > 0): the cube (z <= 2) lies strictly behind it: "none".
/// - "upside-down floor": the floor square listed clockwise seen from above,
///   so its lit side is below, where neither endpoint is: "facing-away".
/// - "far tile": [20,21]^2 in z = 0, while the whole penumbra is
///   [-1,5/4] x [0,5/4] (scene 1): "none".
///
/// All loops empty.
#[test]
fn scene8_none_and_facing_away() {
    let ceiling =
        r#"{ "name": "ceiling", "vertices": [[-10,-10,3],[10,-10,3],[10,10,3],[-10,10,3]] }"#;
    let away = r#"{ "name": "upside-down floor", "vertices": [[-10,-10,0],[-10,10,0],[10,10,0],[10,-10,0]] }"#;
    let far = r#"{ "name": "far tile", "vertices": [[20,20,0],[21,20,0],[21,21,0],[20,21,0]] }"#;
    let json = scene(
        "[0,0,10]",
        "[4,0,10]",
        &[unit_box("cube", 1)],
        &[ceiling, away, far],
    );
    let pairs = shadows(&json);
    assert_eq!(pairs.len(), 3);
    expect(&pairs[0], Case::None, &[], &[]);
    expect(&pairs[1], Case::FacingAway, &[], &[]);
    expect(&pairs[2], Case::None, &[], &[]);
}

// ---------------------------------------------------------------------------
// Scene 9: nested although the light's line misses the occluder.

/// Triangular prism on the floor along x, x in [5,6], cross-section
/// (y,z) = (1,0), (3,0), (1,1); light (0,0,2)-(4,0,2).
///
/// The light's line is y = 0, z = 2; the prism has y >= 1, so they are
/// disjoint. Pencil planes through that line: a y + b (z - 2) = 0; over the
/// cross-section (2 - z)/y takes 2 at (1,0), 2/3 at (3,0), 1 at (1,1), so the
/// two tangent pencil planes touch the prism along its bottom edges y = 1 and
/// y = 3 in z = 0, whose images do not move.
///
/// Floor vertices project to themselves: (5,1) (5,3) (6,1) (6,3).
/// Ridge vertices (z = 1): t = 2/(2-1) = 2, x' = 2x - qx, y' = 2y = 2.
///   Q1 = (0,0,2): (5,1,1) -> (10,2), (6,1,1) -> (12,2).
///     C1' = hull = (5,1) (6,1) (12,2) (6,3) (5,3)   ((10,2) inside).
///   Q2 = (4,0,2): (5,1,1) -> (6,2), (6,1,1) -> (8,2).
///     C2' = hull = (5,1) (6,1) (8,2) (6,3) (5,3)    ((6,2) inside).
/// C2' is inside C1' (four shared vertices, (8,2) between x = 6 and 12 on
/// y = 2), so by formats.md's definition (containment) the case is "nested":
/// penumbra = C1', umbra = C2' (on the floor [-20,20]^2, which clips
/// nothing).
///
/// This is the counterexample to the first reading of the method, that
/// nested happens exactly when the light's line meets V (docs/geometry.md,
/// section 3.5, the correction): here the line misses V, two tangent pencil
/// planes exist (touching along edges in the receiver plane), and still one
/// shadow contains the other.
#[test]
fn scene9_nested_although_line_misses_occluder() {
    let prism = r#"{ "name": "prism",
      "vertices": [[5,1,0],[5,3,0],[5,1,1],[6,1,0],[6,3,0],[6,1,1]],
      "faces": [[0,2,1],[3,4,5],[0,1,4,3],[0,3,5,2],[1,2,5,4]] }"#
        .to_string();
    // The floor must reach past x = 12 (FLOOR ends at x = 10 and would clip).
    let big_floor =
        r#"{ "name": "big floor", "vertices": [[-20,-20,0],[20,-20,0],[20,20,0],[-20,20,0]] }"#;
    let json = scene("[0,0,2]", "[4,0,2]", &[prism], &[big_floor]);
    let pairs = shadows(&json);
    let pen = pts(&[
        ["5", "1", "0"],
        ["6", "1", "0"],
        ["12", "2", "0"],
        ["6", "3", "0"],
        ["5", "3", "0"],
    ]);
    let umb = pts(&[
        ["5", "1", "0"],
        ["6", "1", "0"],
        ["8", "2", "0"],
        ["6", "3", "0"],
        ["5", "3", "0"],
    ]);
    expect(&pairs[0], Case::Nested, &pen, &umb);
}
