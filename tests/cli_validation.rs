//! End-to-end tests of scene validation through the `penumbra` binary.
//!
//! Every test writes a scene file to its own temporary directory, runs the real
//! binary (`penumbra validate` and, for invalid scenes, `penumbra shadow`) and
//! checks the exit code and the `error: FILE: PATH...: message` lines on
//! standard error. Each bad scene is a small modification of a valid unit-cube
//! scene, built so that the intended rule is the first one that fires (see the
//! order of checks in `src/polyhedron.rs`).
//!
//! Two `PolyhedronError` variants cannot be reached from a scene file:
//! - `NonFinite`: JSON has no NaN or infinity, and a JSON number that
//!   overflows binary64 (`1e400`) is rejected by the parser
//!   (`json_number_overflowing_binary64`).
//! - `CoordinateOutOfRange`: the parser checks the range of every coordinate
//!   before the geometry is built, so `1e300` is reported as a JSON-level
//!   `invalid coordinate` error (`coordinate_out_of_range_is_caught_by_the_parser`).

use std::path::PathBuf;
use std::process::Command;

type V = [f64; 3];

/// The unit cube `[0,1]^2 x [1,2]`, faces counter-clockwise seen from outside.
fn cube_vertices() -> Vec<V> {
    vec![
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
        [1.0, 1.0, 1.0],
        [0.0, 1.0, 1.0],
        [0.0, 0.0, 2.0],
        [1.0, 0.0, 2.0],
        [1.0, 1.0, 2.0],
        [0.0, 1.0, 2.0],
    ]
}

fn cube_faces() -> Vec<Vec<usize>> {
    vec![
        vec![0, 3, 2, 1],
        vec![4, 5, 6, 7],
        vec![0, 1, 5, 4],
        vec![1, 2, 6, 5],
        vec![2, 3, 7, 6],
        vec![3, 0, 4, 7],
    ]
}

fn floor_vertices() -> Vec<V> {
    vec![
        [-10.0, -10.0, 0.0],
        [10.0, -10.0, 0.0],
        [10.0, 10.0, 0.0],
        [-10.0, 10.0, 0.0],
    ]
}

const LIGHT: (V, V) = ([0.0, 0.0, 10.0], [4.0, 0.0, 10.0]);

fn point(p: &V) -> String {
    format!("[{}, {}, {}]", p[0], p[1], p[2])
}

fn points(ps: &[V]) -> String {
    let items: Vec<String> = ps.iter().map(point).collect();
    format!("[{}]", items.join(", "))
}

fn occluder(name: &str, vertices: &[V], faces: &[Vec<usize>]) -> String {
    let faces: Vec<String> = faces
        .iter()
        .map(|f| {
            let idx: Vec<String> = f.iter().map(ToString::to_string).collect();
            format!("[{}]", idx.join(", "))
        })
        .collect();
    format!(
        r#"{{"name": "{name}", "vertices": {}, "faces": [{}]}}"#,
        points(vertices),
        faces.join(", ")
    )
}

fn receiver(name: &str, vertices: &[V]) -> String {
    format!(r#"{{"name": "{name}", "vertices": {}}}"#, points(vertices))
}

fn scene(light: (V, V), occluders: &[String], receivers: &[String]) -> String {
    format!(
        r#"{{"format": "penumbra-scene/1",
  "light": {{"q1": {}, "q2": {}}},
  "occluders": [{}],
  "receivers": [{}]}}"#,
        point(&light.0),
        point(&light.1),
        occluders.join(",\n    "),
        receivers.join(",\n    ")
    )
}

/// The cube scene with the occluder "box" replaced by the given geometry.
fn box_scene(vertices: &[V], faces: &[Vec<usize>]) -> String {
    scene(
        LIGHT,
        &[occluder("box", vertices, faces)],
        &[receiver("floor", &floor_vertices())],
    )
}

/// The valid cube scene with another light.
fn light_scene(q1: V, q2: V) -> String {
    scene(
        (q1, q2),
        &[occluder("box", &cube_vertices(), &cube_faces())],
        &[receiver("floor", &floor_vertices())],
    )
}

/// The valid cube scene with the receiver "floor" replaced.
fn receiver_scene(vertices: &[V]) -> String {
    scene(
        LIGHT,
        &[occluder("box", &cube_vertices(), &cube_faces())],
        &[receiver("floor", vertices)],
    )
}

fn valid_scene() -> String {
    box_scene(&cube_vertices(), &cube_faces())
}

/// A per-test temporary directory, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(test: &str) -> Self {
        let dir = std::env::temp_dir().join(format!(
            "penumbra-cli-validation-{}-{test}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("cannot create the temporary directory");
        TempDir(dir)
    }

    fn write(&self, file: &str, text: &str) -> String {
        let path = self.0.join(file);
        std::fs::write(&path, text).expect("cannot write the scene file");
        path.to_str().expect("non-UTF-8 temp path").to_owned()
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

struct Run {
    code: i32,
    stdout: String,
    stderr: String,
}

fn run(args: &[&str]) -> Run {
    let out = Command::new(env!("CARGO_BIN_EXE_penumbra"))
        .args(args)
        .output()
        .expect("cannot run the penumbra binary");
    let run = Run {
        code: out.status.code().expect("penumbra was killed by a signal"),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    };
    assert!(
        !run.stderr.contains("panicked"),
        "penumbra {args:?} panicked:\n{}",
        run.stderr
    );
    run
}

/// Checks that the `error:` lines of `stderr` are exactly one per expected
/// problem, in order, each starting with `error: FILE: ` and the expected text.
#[track_caller]
fn check_error_lines(stderr: &str, file: &str, expected: &[&str]) {
    let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(
        errors.len(),
        expected.len(),
        "expected {} error line(s), stderr:\n{stderr}",
        expected.len()
    );
    for (line, want) in errors.iter().zip(expected) {
        let prefix = format!("error: {file}: {want}");
        assert!(
            line.starts_with(&prefix),
            "expected a line starting with\n  {prefix}\ngot\n  {line}\nstderr:\n{stderr}"
        );
    }
}

/// Writes `json`, expects `validate` to exit 1 reporting exactly the
/// `expected` problems (each given as `PATH...: message start`), and `shadow`
/// to exit 2 with the same problems and nothing on standard output.
#[track_caller]
fn expect_problems(test: &str, json: &str, expected: &[&str]) {
    let dir = TempDir::new(test);
    let file = dir.write("scene.json", json);

    let v = run(&["validate", &file]);
    assert_eq!(v.code, 1, "validate exit code; stderr:\n{}", v.stderr);
    assert!(v.stdout.is_empty(), "validate stdout: {}", v.stdout);
    check_error_lines(&v.stderr, &file, expected);
    let summary = format!("{file}: {} problem(s)", expected.len());
    assert!(
        v.stderr.lines().any(|l| l == summary),
        "missing {summary:?} in:\n{}",
        v.stderr
    );

    let s = run(&["shadow", &file]);
    assert_eq!(s.code, 2, "shadow exit code; stderr:\n{}", s.stderr);
    assert!(s.stdout.is_empty(), "shadow stdout: {}", s.stdout);
    check_error_lines(&s.stderr, &file, expected);
}

#[track_caller]
fn expect_problem(test: &str, json: &str, expected: &str) {
    expect_problems(test, json, &[expected]);
}

// ---------------------------------------------------------------------------
// The valid scene and the command line.

#[test]
fn validate_valid_cube_scene_exits_0() {
    let dir = TempDir::new("valid");
    let file = dir.write("scene.json", &valid_scene());
    let r = run(&["validate", &file]);
    assert_eq!(r.code, 0, "stderr:\n{}", r.stderr);
    assert!(r.stdout.contains("valid"), "stdout: {}", r.stdout);
    assert!(
        r.stdout
            .contains(&format!("{file}: valid (1 occluders, 1 receivers)")),
        "stdout: {}",
        r.stdout
    );
    assert!(!r.stderr.contains("error"), "stderr:\n{}", r.stderr);
}

#[test]
fn shadow_on_valid_cube_scene_succeeds() {
    let dir = TempDir::new("valid-shadow");
    let file = dir.write("scene.json", &valid_scene());
    let r = run(&["shadow", &file]);
    assert_eq!(r.code, 0, "stderr:\n{}", r.stderr);
    assert!(r.stdout.contains("penumbra-shadows/1"), "{}", r.stdout);
}

#[test]
fn shadow_on_bad_scene_exits_2_with_empty_stdout() {
    let mut faces = cube_faces();
    faces.truncate(3);
    let dir = TempDir::new("shadow-bad");
    let file = dir.write("scene.json", &box_scene(&cube_vertices(), &faces));
    let r = run(&["shadow", &file]);
    assert_eq!(r.code, 2, "stderr:\n{}", r.stderr);
    assert!(r.stdout.is_empty(), "stdout: {}", r.stdout);
    check_error_lines(
        &r.stderr,
        &file,
        &[r#"occluders[0] ("box"): a polyhedron needs at least 4 faces, got 3"#],
    );
}

#[test]
fn validate_missing_file_exits_2() {
    let dir = TempDir::new("missing");
    let file = dir.0.join("does-not-exist.json");
    let file = file.to_str().unwrap();
    let r = run(&["validate", file]);
    assert_eq!(r.code, 2, "stderr:\n{}", r.stderr);
    assert!(r.stdout.is_empty(), "stdout: {}", r.stdout);
    assert!(
        r.stderr.starts_with(&format!("error: {file}: ")),
        "stderr:\n{}",
        r.stderr
    );
}

#[test]
fn shadow_help_exits_0_and_mentions_scene() {
    let r = run(&["shadow", "--help"]);
    assert_eq!(r.code, 0, "stderr:\n{}", r.stderr);
    assert!(r.stdout.contains("SCENE"), "stdout:\n{}", r.stdout);
}

#[test]
fn unknown_subcommand_exits_2() {
    let r = run(&["frobnicate"]);
    assert_eq!(r.code, 2, "stderr:\n{}", r.stderr);
    assert!(r.stdout.is_empty(), "stdout: {}", r.stdout);
    assert!(r.stderr.contains("frobnicate"), "stderr:\n{}", r.stderr);
}

#[test]
fn several_problems_are_all_reported() {
    // occluders[0]: too few vertices; occluders[1]: valid but contains q2;
    // occluders[2]: inward faces; receivers[0]: valid; receivers[1]: collinear.
    let shifted: Vec<V> = cube_vertices()
        .iter()
        .map(|p| [p[0] + 3.5, p[1] - 0.5, p[2] + 8.5])
        .collect();
    let inward: Vec<Vec<usize>> = cube_faces()
        .into_iter()
        .map(|mut f| {
            f.reverse();
            f
        })
        .collect();
    let far: Vec<V> = cube_vertices()
        .iter()
        .map(|p| [p[0] - 5.0, p[1], p[2]])
        .collect();
    let json = scene(
        LIGHT,
        &[
            occluder("a", &cube_vertices()[..3], &cube_faces()),
            occluder("b", &shifted, &cube_faces()),
            occluder("c", &far, &inward),
        ],
        &[
            receiver("floor", &floor_vertices()),
            receiver("wall", &[[0.0, 5.0, 0.0], [1.0, 5.0, 0.0], [2.0, 5.0, 0.0]]),
        ],
    );
    expect_problems(
        "several",
        &json,
        &[
            r#"occluders[0] ("a"): a polyhedron needs at least 4 vertices, got 3"#,
            r#"light.q2: the light endpoint is inside occluders[1] ("b")"#,
            r#"occluders[2] ("c"): faces are clockwise seen from outside"#,
            r#"receivers[1] ("wall"): the receiver has zero area"#,
        ],
    );
}

// ---------------------------------------------------------------------------
// PolyhedronError, one test per variant, in the order of the checks.

#[test]
fn occluder_too_few_vertices() {
    expect_problem(
        "too-few-vertices",
        &box_scene(&cube_vertices()[..3], &[vec![0, 1, 2], vec![0, 2, 1]]),
        r#"occluders[0] ("box"): a polyhedron needs at least 4 vertices, got 3"#,
    );
}

#[test]
fn occluder_too_few_faces() {
    let mut faces = cube_faces();
    faces.truncate(3);
    expect_problem(
        "too-few-faces",
        &box_scene(&cube_vertices(), &faces),
        r#"occluders[0] ("box"): a polyhedron needs at least 4 faces, got 3"#,
    );
}

#[test]
fn coordinate_out_of_range_is_caught_by_the_parser() {
    // PolyhedronError::CoordinateOutOfRange is unreachable from JSON: the
    // parser rejects the coordinate first (2^512 < 1e300 < f64::MAX).
    let json = valid_scene().replace("[1, 0, 2]", "[1, 0, 1e300]");
    assert!(json.contains("1e300"), "{json}");
    expect_problem(
        "coordinate-out-of-range",
        &json,
        "occluders[0].vertices[5][2]: invalid coordinate: value ",
    );
    let dir = TempDir::new("coordinate-out-of-range-words");
    let file = dir.write("scene.json", &json);
    let r = run(&["validate", &file]);
    assert!(
        r.stderr.contains("is too large") && r.stderr.contains("2^512"),
        "stderr:\n{}",
        r.stderr
    );
}

#[test]
fn occluder_face_too_small() {
    let mut faces = cube_faces();
    faces[2] = vec![0, 1];
    expect_problem(
        "face-too-small",
        &box_scene(&cube_vertices(), &faces),
        r#"occluders[0] ("box"): face 2 has 2 vertices; a face needs at least 3"#,
    );
}

#[test]
fn occluder_index_out_of_range() {
    let mut faces = cube_faces();
    faces[3] = vec![1, 2, 6, 8];
    expect_problem(
        "index-out-of-range",
        &box_scene(&cube_vertices(), &faces),
        r#"occluders[0] ("box"): face 3, position 3: vertex index 8 is out of range (there are 8 vertices)"#,
    );
}

#[test]
fn occluder_repeated_index() {
    let mut faces = cube_faces();
    faces[1] = vec![4, 5, 6, 4];
    expect_problem(
        "repeated-index",
        &box_scene(&cube_vertices(), &faces),
        r#"occluders[0] ("box"): face 1 lists vertex 4 more than once"#,
    );
}

#[test]
fn occluder_duplicate_vertex() {
    let mut v = cube_vertices();
    v[7] = v[6];
    expect_problem(
        "duplicate-vertex",
        &box_scene(&v, &cube_faces()),
        r#"occluders[0] ("box"): vertices 6 and 7 are at the same position"#,
    );
}

#[test]
fn occluder_unused_vertex() {
    let mut v = cube_vertices();
    v.push([5.0, 5.0, 5.0]);
    expect_problem(
        "unused-vertex",
        &box_scene(&v, &cube_faces()),
        r#"occluders[0] ("box"): vertex 8 is not used by any face"#,
    );
}

#[test]
fn occluder_open_edge() {
    // The cube without its top face: 5 faces, every other rule up to the
    // edge check holds. Face 1 is now [0,1,5,4]; its edge 5-4 has lost 4-5.
    let mut faces = cube_faces();
    faces.remove(1);
    expect_problem(
        "open-edge",
        &box_scene(&cube_vertices(), &faces),
        r#"occluders[0] ("box"): edge 5-4 of face 1 is open: no other face has the edge 4-5"#,
    );
}

#[test]
fn occluder_non_manifold_edge() {
    // A seventh face [0,1,6] puts edge 0-1 in three faces (0, 2 and 6).
    let mut faces = cube_faces();
    faces.push(vec![0, 1, 6]);
    expect_problem(
        "non-manifold-edge",
        &box_scene(&cube_vertices(), &faces),
        r#"occluders[0] ("box"): edge 0-1 is shared by 3 faces (first: 0)"#,
    );
}

#[test]
fn occluder_inconsistent_orientation() {
    let mut faces = cube_faces();
    faces[1].reverse(); // [7,6,5,4]
    expect_problem(
        "inconsistent-orientation",
        &box_scene(&cube_vertices(), &faces),
        r#"occluders[0] ("box"): faces 1 and 2 both traverse edge 5-4 in the same direction"#,
    );
}

fn tetra_vertices(dx: f64) -> Vec<V> {
    vec![
        [dx, 0.0, 1.0],
        [dx + 1.0, 0.0, 1.0],
        [dx, 1.0, 1.0],
        [dx, 0.0, 2.0],
    ]
}

fn tetra_faces(offset: usize) -> Vec<Vec<usize>> {
    [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]]
        .iter()
        .map(|f| f.iter().map(|i| i + offset).collect())
        .collect()
}

#[test]
fn occluder_euler_characteristic() {
    // Two disjoint closed, consistently oriented tetrahedra: 8 - 12 + 8 = 4.
    let mut v = tetra_vertices(0.0);
    v.extend(tetra_vertices(3.0));
    let mut faces = tetra_faces(0);
    faces.extend(tetra_faces(4));
    // Each tetrahedron alone is valid.
    let dir = TempDir::new("euler-single");
    let file = dir.write(
        "scene.json",
        &box_scene(&tetra_vertices(0.0), &tetra_faces(0)),
    );
    let r = run(&["validate", &file]);
    assert_eq!(r.code, 0, "single tetrahedron; stderr:\n{}", r.stderr);
    expect_problem(
        "euler-characteristic",
        &box_scene(&v, &faces),
        r#"occluders[0] ("box"): Euler characteristic V - E + F = 8 - 12 + 8 is not 2"#,
    );
}

#[test]
fn occluder_zero_volume() {
    // A tetrahedron's topology on four coplanar points.
    let v = vec![
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
        [0.0, 1.0, 1.0],
        [1.0, 1.0, 1.0],
    ];
    expect_problem(
        "zero-volume",
        &box_scene(&v, &tetra_faces(0)),
        r#"occluders[0] ("box"): all vertices are coplanar: the polyhedron has zero volume"#,
    );
}

fn prism_faces() -> Vec<Vec<usize>> {
    vec![
        vec![0, 2, 1],
        vec![3, 4, 5],
        vec![0, 1, 4, 3],
        vec![1, 2, 5, 4],
        vec![2, 0, 3, 5],
    ]
}

#[test]
fn occluder_degenerate_face() {
    // A triangular prism whose bottom triangle (face 0, checked first) has
    // collinear vertices; the top triangle is not degenerate.
    let v = vec![
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
        [2.0, 0.0, 1.0],
        [0.0, 0.0, 2.0],
        [1.0, 0.0, 2.0],
        [0.0, 1.0, 2.0],
    ];
    // The same prism with a proper bottom triangle is valid.
    let mut ok = v.clone();
    ok[2] = [0.0, 1.0, 1.0];
    let dir = TempDir::new("degenerate-face-ok");
    let file = dir.write("scene.json", &box_scene(&ok, &prism_faces()));
    let r = run(&["validate", &file]);
    assert_eq!(r.code, 0, "valid prism; stderr:\n{}", r.stderr);
    expect_problem(
        "degenerate-face",
        &box_scene(&v, &prism_faces()),
        r#"occluders[0] ("box"): face 0 has zero area (its vertices are collinear)"#,
    );
}

#[test]
fn occluder_non_planar_face() {
    // Raise vertex 6: the side faces 3 (x = 1) and 4 (y = 1) stay planar, the
    // top face 1 does not. Its Newell plane through vertex 4 is
    // -x - y + 2z = 4, which vertex 5 is the first to miss.
    let mut v = cube_vertices();
    v[6] = [1.0, 1.0, 3.0];
    expect_problem(
        "non-planar-face",
        &box_scene(&v, &cube_faces()),
        r#"occluders[0] ("box"): face 1 is not planar: vertex 5 is off the plane of the others (geometry from floating-point arithmetic is rarely exactly planar: give such an occluder as {"hull": [points]}, the exact convex hull of its points, docs/formats.md)"#,
    );
}

#[test]
fn occluder_non_convex_face() {
    // A prism over the dart (0,0) (2,1) (0,2) (1,1) (reflex at (1,1)), with the
    // cube's topology. The bottom face 0 = [0,3,2,1] is checked first: vertex
    // 2 lies outside its edge 0-3.
    let dart = [[0.0, 0.0], [2.0, 1.0], [0.0, 2.0], [1.0, 1.0]];
    let mut v: Vec<V> = dart.iter().map(|p| [p[0], p[1], 1.0]).collect();
    v.extend(dart.iter().map(|p| [p[0], p[1], 2.0]));
    expect_problem(
        "non-convex-face",
        &box_scene(&v, &cube_faces()),
        r#"occluders[0] ("box"): face 0 is not a convex polygon: vertex 2 lies strictly outside its edge 0-3"#,
    );
}

#[test]
fn occluder_inward_orientation() {
    let faces: Vec<Vec<usize>> = cube_faces()
        .into_iter()
        .map(|mut f| {
            f.reverse();
            f
        })
        .collect();
    expect_problem(
        "inward-orientation",
        &box_scene(&cube_vertices(), &faces),
        r#"occluders[0] ("box"): faces are clockwise seen from outside (the signed volume is negative); reverse every face loop"#,
    );
}

/// The cube with its top face replaced by four triangles around vertex 8.
fn roof_faces() -> Vec<Vec<usize>> {
    let mut faces = cube_faces();
    faces.remove(1);
    faces.extend([vec![4, 5, 8], vec![5, 6, 8], vec![6, 7, 8], vec![7, 4, 8]]);
    faces
}

#[test]
fn occluder_non_convex() {
    // A dent: the roof vertex is pushed into the cube. The first roof
    // triangle (face 5, plane y + z = 2) has vertex 6 (y + z = 3) outside.
    let mut v = cube_vertices();
    v.push([0.5, 0.5, 1.5]);
    // The same roof raised is a valid convex polyhedron.
    let mut ok = v.clone();
    ok[8] = [0.5, 0.5, 2.5];
    let dir = TempDir::new("non-convex-ok");
    let file = dir.write("scene.json", &box_scene(&ok, &roof_faces()));
    let r = run(&["validate", &file]);
    assert_eq!(r.code, 0, "raised roof; stderr:\n{}", r.stderr);
    expect_problem(
        "non-convex",
        &box_scene(&v, &roof_faces()),
        r#"occluders[0] ("box"): not convex: vertex 6 lies strictly outside the plane of face 5"#,
    );
}

// ---------------------------------------------------------------------------
// ReceiverError, one test per variant.

#[test]
fn receiver_too_few_vertices() {
    expect_problem(
        "receiver-too-few-vertices",
        &receiver_scene(&floor_vertices()[..2]),
        r#"receivers[0] ("floor"): a receiver needs at least 3 vertices, got 2"#,
    );
}

#[test]
fn receiver_duplicate_vertex() {
    let mut v = floor_vertices();
    v[2] = v[1];
    expect_problem(
        "receiver-duplicate-vertex",
        &receiver_scene(&v),
        r#"receivers[0] ("floor"): vertices 1 and 2 are at the same position"#,
    );
}

#[test]
fn receiver_zero_area() {
    expect_problem(
        "receiver-zero-area",
        &receiver_scene(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]),
        r#"receivers[0] ("floor"): the receiver has zero area (its vertices are collinear)"#,
    );
}

#[test]
fn receiver_non_planar() {
    // Lift one corner: the Newell plane through vertex 0 is
    // -x - y + 40z = 20, which vertex 1 is the first to miss.
    let mut v = floor_vertices();
    v[2][2] = 1.0;
    expect_problem(
        "receiver-non-planar",
        &receiver_scene(&v),
        r#"receivers[0] ("floor"): the receiver is not planar: vertex 1 is off the plane of the others (for vertices from floating-point arithmetic, "plane_through": [i, j, k] takes the plane through three of them and projects the others onto it exactly, docs/formats.md)"#,
    );
}

#[test]
fn receiver_non_convex() {
    // The dart (0,0) (2,1) (0,2) (1,1), counter-clockwise seen from +z.
    let v = [
        [0.0, 0.0, 0.0],
        [2.0, 1.0, 0.0],
        [0.0, 2.0, 0.0],
        [1.0, 1.0, 0.0],
    ];
    expect_problem(
        "receiver-non-convex",
        &receiver_scene(&v),
        r#"receivers[0] ("floor"): the receiver is not a convex polygon: vertex 0 lies strictly outside its edge 2-3"#,
    );
}

// ---------------------------------------------------------------------------
// SceneProblem: the light against the occluders.

#[test]
fn light_endpoint_inside_occluder() {
    expect_problem(
        "light-inside",
        &light_scene([0.5, 0.5, 1.5], [4.0, 0.0, 10.0]),
        r#"light.q1: the light endpoint is inside occluders[0] ("box"); the light must be outside every occluder"#,
    );
}

#[test]
fn light_endpoint_on_occluder_surface() {
    expect_problem(
        "light-on-surface",
        &light_scene([0.0, 0.0, 10.0], [0.5, 0.5, 2.0]),
        r#"light.q2: the light endpoint is on the surface of occluders[0] ("box"); the light must be outside every occluder"#,
    );
}

#[test]
fn light_endpoint_at_occluder_vertex() {
    expect_problem(
        "light-at-vertex",
        &light_scene([1.0, 1.0, 2.0], [4.0, 0.0, 10.0]),
        r#"light.q1: the light endpoint is on the surface of occluders[0] ("box")"#,
    );
}

#[test]
fn light_segment_through_occluder() {
    expect_problem(
        "light-through",
        &light_scene([-5.0, 0.5, 1.5], [5.0, 0.5, 1.5]),
        r#"light: the light segment passes through occluders[0] ("box"); the light must not meet any occluder"#,
    );
}

/// A scene of 150 occluders, three of them bad: the problems are those of
/// the occluders alone, in the occluders' order, each naming its own index.
/// Cubes `i` sit at x = 2i, below the light; cube 3 has three faces, cube
/// 70 is lifted to z = 9.5 .. 10.5 across the light segment (y = 0.5, z =
/// 10, x from 0 to 300), cube 140 has a face index out of range; the
/// messages are those of the single-occluder tests above.
#[test]
fn many_occluders_report_their_problems_in_order() {
    let shifted = |i: usize, dz: f64| -> Vec<V> {
        cube_vertices()
            .iter()
            .map(|v| [v[0] + 2.0 * i as f64, v[1], v[2] + dz])
            .collect()
    };
    let occluders: Vec<String> = (0..150)
        .map(|i| {
            let name = format!("c{i}");
            let mut faces = cube_faces();
            match i {
                3 => {
                    faces.truncate(3);
                    occluder(&name, &shifted(i, 0.0), &faces)
                }
                70 => occluder(&name, &shifted(i, 8.5), &faces),
                140 => {
                    faces[3] = vec![1, 2, 6, 8];
                    occluder(&name, &shifted(i, 0.0), &faces)
                }
                _ => occluder(&name, &shifted(i, 0.0), &faces),
            }
        })
        .collect();
    let json = scene(
        ([0.0, 0.5, 10.0], [300.0, 0.5, 10.0]),
        &occluders,
        &[receiver("floor", &floor_vertices())],
    );
    expect_problems(
        "many-occluders",
        &json,
        &[
            r#"occluders[3] ("c3"): a polyhedron needs at least 4 faces, got 3"#,
            r#"light: the light segment passes through occluders[70] ("c70"); the light must not meet any occluder"#,
            r#"occluders[140] ("c140"): face 3, position 3: vertex index 8 is out of range (there are 8 vertices)"#,
        ],
    );
}

// ---------------------------------------------------------------------------
// JSON-level errors (SceneErrorKind, NumberError).

#[test]
fn json_syntax_error() {
    let json = valid_scene();
    let cut = &json[..json.len() - 10];
    expect_problem("syntax", cut, "$: invalid JSON at line ");
}

#[test]
fn json_unknown_field_with_path() {
    let json = valid_scene().replace(r#""name": "box","#, r#""name": "box", "colour": "red","#);
    assert!(json.contains("colour"));
    expect_problem(
        "unknown-field",
        &json,
        r#"occluders[0]: unknown field "colour"; allowed fields are: name, vertices, faces"#,
    );
}

#[test]
fn json_missing_field() {
    let json = scene(
        LIGHT,
        &[occluder("box", &cube_vertices(), &cube_faces())],
        &[r#"{"name": "floor"}"#.to_owned()],
    );
    expect_problem(
        "missing-field",
        &json,
        r#"receivers[0]: missing required field "vertices""#,
    );
}

#[test]
fn json_wrong_type() {
    let json = valid_scene().replace(r#""q1": [0, 0, 10]"#, r#""q1": "0, 0, 10""#);
    assert!(json.contains(r#""0, 0, 10""#));
    expect_problem(
        "wrong-type",
        &json,
        "light.q1: expected an array, found a string",
    );
}

#[test]
fn json_bad_point_arity() {
    let json = valid_scene().replace("[1, 1, 2]", "[1, 1]");
    expect_problem(
        "point-arity",
        &json,
        "occluders[0].vertices[6]: a point must have exactly 3 coordinates, found 2",
    );
}

#[test]
fn json_bad_exact_string() {
    let json = valid_scene().replace(r#""q2": [4, 0, 10]"#, r#""q2": [4, "1/0", 10]"#);
    assert!(json.contains("1/0"));
    expect_problem(
        "bad-exact-string",
        &json,
        r#"light.q2[1]: invalid coordinate: invalid fraction "1/0": the denominator is zero"#,
    );
}

#[test]
fn json_number_overflowing_binary64() {
    // Also why PolyhedronError::NonFinite cannot be reached from JSON.
    let json = valid_scene().replace("[1, 1, 2]", "[1, 1, 1e400]");
    assert!(json.contains("1e400"));
    expect_problem(
        "overflow-binary64",
        &json,
        "occluders[0].vertices[6][2]: invalid coordinate: JSON number 1e",
    );
    // serde_json (arbitrary_precision) quotes the literal as "1e+400".
    let dir = TempDir::new("overflow-binary64-words");
    let file = dir.write("scene.json", &json);
    let r = run(&["validate", &file]);
    assert!(
        r.stderr.contains("400 is out of the binary64 range"),
        "stderr:\n{}",
        r.stderr
    );
}

#[test]
fn json_number_out_of_range_in_light() {
    let json = valid_scene().replace(r#""q1": [0, 0, 10]"#, r#""q1": [0, 0, 1e300]"#);
    assert!(json.contains("1e300"));
    expect_problem(
        "out-of-range-light",
        &json,
        "light.q1[2]: invalid coordinate: value ",
    );
}

#[test]
fn json_exact_string_too_small() {
    let json = valid_scene().replace("[10, 10, 0]", r#"[10, 10, "1e-200"]"#);
    assert!(json.contains("1e-200"));
    expect_problem(
        "too-small",
        &json,
        "receivers[0].vertices[2][2]: invalid coordinate: value ",
    );
}

#[test]
fn json_negative_index() {
    let json = valid_scene().replace("[0, 3, 2, 1]", "[0, -1, 2, 1]");
    assert!(json.contains("-1, 2"));
    expect_problem(
        "negative-index",
        &json,
        "occluders[0].faces[0][1]: face index -1 is negative",
    );
}

#[test]
fn json_index_not_integer() {
    let json = valid_scene().replace("[0, 3, 2, 1]", "[0, 3.0, 2, 1]");
    expect_problem(
        "index-not-integer",
        &json,
        "occluders[0].faces[0][1]: face index 3.0 is not an integer literal",
    );
}

#[test]
fn json_index_too_large() {
    let json = valid_scene().replace("[0, 3, 2, 1]", "[0, 4294967296, 2, 1]");
    expect_problem(
        "index-too-large",
        &json,
        "occluders[0].faces[0][1]: face index 4294967296 is too large",
    );
}

#[test]
fn json_empty_name() {
    let json = valid_scene().replace(r#""name": "floor""#, r#""name": """#);
    expect_problem(
        "empty-name",
        &json,
        "receivers[0].name: names must not be empty",
    );
}

#[test]
fn json_duplicate_name() {
    let shifted: Vec<V> = cube_vertices()
        .iter()
        .map(|p| [p[0] + 3.0, p[1], p[2]])
        .collect();
    let json = scene(
        LIGHT,
        &[
            occluder("box", &cube_vertices(), &cube_faces()),
            occluder("box", &shifted, &cube_faces()),
        ],
        &[receiver("floor", &floor_vertices())],
    );
    expect_problem(
        "duplicate-name",
        &json,
        r#"occluders[1].name: duplicate name "box", already used by occluders[0]"#,
    );
}

#[test]
fn json_unsupported_format() {
    let json = valid_scene().replace("penumbra-scene/1", "penumbra-scene/2");
    expect_problem(
        "unsupported-format",
        &json,
        r#"format: unsupported format "penumbra-scene/2"; expected "penumbra-scene/1""#,
    );
}

// ---------------------------------------------------------------------------
// `penumbra check`: broken candidates fail (exit 1), wrong documents are
// unusable input (exit 2) and say what was expected.

/// Writes the valid scene and its exact shadows (from `penumbra shadow`).
fn scene_and_shadows(dir: &TempDir) -> (String, String) {
    let scene = dir.write("scene.json", &valid_scene());
    let s = run(&["shadow", &scene]);
    assert_eq!(s.code, 0, "{}", s.stderr);
    let shadows = dir.write("shadows.json", &s.stdout);
    (scene, shadows)
}

#[test]
fn check_non_finite_candidate_coordinates_exit_1_naming_the_pair() {
    let dir = TempDir::new("check-non-finite");
    let (scene, shadows) = scene_and_shadows(&dir);
    let text = std::fs::read_to_string(&shadows).unwrap();
    let ok = run(&["check", &scene, &shadows]);
    assert_eq!(ok.code, 0, "{}", ok.stderr);
    for token in ["NaN", "Infinity", "-Infinity", "1e300"] {
        // The first exact coordinate of the first umbra, "0" as written.
        let at = text.find("\"umbra\"").unwrap();
        let v = at + text[at..].find("\"vertices\"").unwrap();
        let c = v + text[v..].find("\"0\"").unwrap();
        let cand = format!("{}{token}{}", &text[..c], &text[c + 3..]);
        let file = dir.write("cand.json", &cand);
        let r = run(&["check", &scene, &file]);
        assert_eq!(r.code, 1, "{token}: {}", r.stderr);
        assert!(
            r.stderr.contains("FAIL floor/box")
                && r.stderr.contains("defect: umbra: vertex 0 coordinate"),
            "{token}: {}",
            r.stderr
        );
    }
}

#[test]
fn check_names_the_expected_format_and_swapped_arguments() {
    let dir = TempDir::new("check-formats");
    let (scene, shadows) = scene_and_shadows(&dir);
    let r = run(&["check", &scene, &scene]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("expected a shadows document (\"penumbra-shadows/1\"), found a scene"),
        "{}",
        r.stderr
    );
    let r = run(&["check", &shadows, &scene]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("swapped"), "{}", r.stderr);
    let v2 = std::fs::read_to_string(&shadows)
        .unwrap()
        .replace("penumbra-shadows/1", "penumbra-shadows/2");
    let v2 = dir.write("v2.json", &v2);
    let r = run(&["check", &scene, &v2]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("\"penumbra-shadows/2\"")
            && r.stderr.contains("expected \"penumbra-shadows/1\"")
            && !r.stderr.contains("penumbra-scene/1"),
        "{}",
        r.stderr
    );
}

// ---------------------------------------------------------------------------
// `penumbra check DIR DIR` (corpus mode) and `--shard` on `gen` and `check`.

/// A small well-formedness check of XML: every tag closed in order,
/// attribute values quoted, only the five predefined entities. Returns the
/// attributes of every element named `name`, in document order, with a flag
/// telling whether it has a `failure` child.
fn xml_elements(xml: &str, name: &str) -> Vec<(Vec<(String, String)>, bool)> {
    let body = xml
        .strip_prefix("<?xml version=\"1.0\" encoding=\"UTF-8\"?>")
        .expect("an XML declaration");
    let mut stack: Vec<String> = Vec::new();
    let mut found: Vec<(Vec<(String, String)>, bool)> = Vec::new();
    let mut open_case: Option<usize> = None;
    let mut rest = body;
    let check_text = |t: &str| {
        let mut s = t;
        while let Some(i) = s.find('&') {
            let ent = &s[i..];
            assert!(
                ["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"]
                    .iter()
                    .any(|e| ent.starts_with(e)),
                "bad entity in {t:?}"
            );
            s = &s[i + 1..];
        }
        assert!(!t.contains('<'));
    };
    while let Some(lt) = rest.find('<') {
        check_text(&rest[..lt]);
        let gt = rest[lt..].find('>').expect("an unclosed tag") + lt;
        let tag = &rest[lt + 1..gt];
        rest = &rest[gt + 1..];
        if let Some(close) = tag.strip_prefix('/') {
            assert_eq!(stack.pop().as_deref(), Some(close), "mismatched </{close}>");
            if close == name {
                open_case = None;
            }
            continue;
        }
        let self_closing = tag.ends_with('/');
        let tag = tag.trim_end_matches('/');
        let (el, mut attrs_text) = tag.split_once(' ').unwrap_or((tag, ""));
        assert!(
            !el.is_empty() && el.chars().all(|c| c.is_ascii_alphanumeric()),
            "bad element name {el:?}"
        );
        let mut attrs = Vec::new();
        loop {
            attrs_text = attrs_text.trim_start();
            if attrs_text.is_empty() {
                break;
            }
            let (key, after) = attrs_text.split_once("=\"").expect("an unquoted attribute");
            let end = after.find('"').expect("an unterminated attribute");
            check_text(&after[..end]);
            attrs.push((key.to_string(), after[..end].to_string()));
            attrs_text = &after[end + 1..];
        }
        if el == "failure" {
            if let Some(i) = open_case {
                found[i].1 = true;
            }
        }
        if el == name {
            found.push((attrs, false));
            if !self_closing {
                open_case = Some(found.len() - 1);
            }
        }
        if !self_closing {
            stack.push(el.to_string());
        }
    }
    assert!(
        rest.trim().is_empty() && stack.is_empty(),
        "unclosed {stack:?}"
    );
    found
}

fn attr<'a>(attrs: &'a [(String, String)], key: &str) -> &'a str {
    &attrs
        .iter()
        .find(|(k, _)| k == key)
        .expect("an attribute")
        .1
}

/// `gen` of two small families into `dir`.
fn small_corpus(dir: &TempDir, sub: &str) -> String {
    let out = dir.0.join(sub);
    let out = out.to_str().unwrap().to_string();
    for (family, count) in [("nested", "3"), ("point-light", "2")] {
        let g = run(&[
            "gen", family, "--count", count, "--seed", "5", "--out", &out,
        ]);
        assert_eq!(g.code, 0, "{}", g.stderr);
    }
    out
}

fn files_in(dir: &str) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn check_corpus_lists_failures_and_writes_report_and_junit() {
    let dir = TempDir::new("corpus-check");
    let corpus = small_corpus(&dir, "corpus");
    let junit = dir.0.join("junit.xml");
    let junit = junit.to_str().unwrap();
    let report = dir.0.join("report.json");
    let report = report.to_str().unwrap();
    let ok = run(&[
        "check", &corpus, &corpus, "--junit", junit, "--report", report,
    ]);
    assert_eq!(ok.code, 0, "{}", ok.stderr);
    assert!(
        ok.stderr
            .trim_end()
            .lines()
            .last()
            .unwrap()
            .ends_with(": PASS"),
        "{}",
        ok.stderr
    );
    let xml = std::fs::read_to_string(junit).unwrap();
    let cases = xml_elements(&xml, "testcase");
    // nested and point-light scenes: one floor and one slope receiver each
    // with one occluder (checked against the report's pair counts below).
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report).unwrap()).unwrap();
    assert_eq!(r["format"], "penumbra-check-corpus/1");
    assert_eq!(r["scenes"].as_array().unwrap().len(), 5);
    let pairs: usize = r["scenes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["report"]["pairs"].as_array().unwrap().len())
        .sum();
    assert!(pairs >= 5);
    assert_eq!(cases.len(), pairs);
    assert!(cases.iter().all(|(_, failed)| !failed));

    // Break one pair of one candidate: a wrong case label.
    let cands = dir.0.join("cands");
    std::fs::create_dir_all(&cands).unwrap();
    for f in files_in(&corpus) {
        if f.ends_with(".shadows.json") {
            std::fs::copy(dir.0.join("corpus").join(&f), cands.join(&f)).unwrap();
        }
    }
    let victim = cands.join("nested-0002.shadows.json");
    let text = std::fs::read_to_string(&victim).unwrap();
    let mut doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    let receiver = doc["pairs"][0]["receiver"].as_str().unwrap().to_string();
    let occluder = doc["pairs"][0]["occluder"].as_str().unwrap().to_string();
    let case = doc["pairs"][0]["case"].as_str().unwrap().to_string();
    let wrong = if case == "facing-away" {
        "none"
    } else {
        "facing-away"
    };
    doc["pairs"][0]["case"] = serde_json::json!(wrong);
    std::fs::write(&victim, doc.to_string()).unwrap();
    let cands = cands.to_str().unwrap();
    let bad = run(&[
        "check", &corpus, cands, "--junit", junit, "--report", report,
    ]);
    assert_eq!(bad.code, 1, "{}", bad.stderr);
    let line = format!("FAIL nested-0002 {receiver}/{occluder}: wrong case");
    assert!(bad.stderr.contains(&line), "{line}\n{}", bad.stderr);
    let last = bad.stderr.trim_end().lines().last().unwrap().to_string();
    assert!(
        last.starts_with("check: 5 scenes") && last.ends_with("FAIL"),
        "{last}"
    );
    let xml = std::fs::read_to_string(junit).unwrap();
    let failed: Vec<_> = xml_elements(&xml, "testcase")
        .into_iter()
        .filter(|(_, f)| *f)
        .collect();
    assert_eq!(failed.len(), 1, "{xml}");
    assert_eq!(attr(&failed[0].0, "classname"), "nested-0002");
    assert_eq!(attr(&failed[0].0, "name"), format!("{receiver}/{occluder}"));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report).unwrap()).unwrap();
    assert_eq!(r["passed"], false);
    assert_eq!(r["exit_code"], 1);

    // --quiet: the summary line alone.
    let q = run(&["check", &corpus, cands, "--quiet"]);
    assert_eq!(q.code, 1);
    assert_eq!(q.stderr.trim_end().lines().count(), 1, "{}", q.stderr);
    assert_eq!(q.stderr.trim_end(), last);

    // A scene without a candidate is unusable input (exit 2), listed.
    std::fs::remove_file(std::path::Path::new(cands).join("point-light-0001.shadows.json"))
        .unwrap();
    let missing = run(&["check", &corpus, cands]);
    assert_eq!(missing.code, 2, "{}", missing.stderr);
    assert!(
        missing.stderr.contains("UNUSABLE")
            && missing.stderr.contains("point-light-0001.shadows.json")
            && missing.stderr.contains("FAIL nested-0002"),
        "{}",
        missing.stderr
    );
}

#[test]
fn check_empty_or_wrong_corpus_exits_2() {
    let dir = TempDir::new("corpus-empty");
    let empty = dir.0.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let empty = empty.to_str().unwrap();
    let r = run(&["check", empty, empty]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("empty corpus"), "{}", r.stderr);
    let corpus = small_corpus(&dir, "corpus");
    let nowhere = dir.0.join("nowhere");
    let r = run(&["check", &corpus, nowhere.to_str().unwrap()]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("nowhere"), "{}", r.stderr);
    // More shards than scenes: the last shard is empty.
    let r = run(&["check", &corpus, &corpus, "--shard", "6/6"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("shard 6/6"), "{}", r.stderr);
    for bad in ["0/2", "3/2", "x"] {
        let r = run(&["check", &corpus, &corpus, "--shard", bad]);
        assert_eq!(r.code, 2, "{bad}: {}", r.stderr);
        assert!(r.stderr.contains("K/N"), "{}", r.stderr);
    }
}

#[test]
fn shards_of_gen_and_check_are_disjoint_and_cover_the_whole() {
    let dir = TempDir::new("shards");
    let whole = dir.0.join("whole");
    let whole = whole.to_str().unwrap().to_string();
    let g = run(&["gen", "all", "--count", "1", "--seed", "2", "--out", &whole]);
    assert_eq!(g.code, 0, "{}", g.stderr);
    let all_files = files_in(&whole);
    assert!(all_files.len() > 20);
    let mut union: Vec<String> = Vec::new();
    for k in 1..=3 {
        let part = dir.0.join(format!("part{k}"));
        let part = part.to_str().unwrap().to_string();
        let shard = format!("{k}/3");
        let g = run(&[
            "gen", "all", "--count", "1", "--seed", "2", "--out", &part, "--shard", &shard,
        ]);
        assert_eq!(g.code, 0, "{}", g.stderr);
        let files = files_in(&part);
        assert!(!files.is_empty());
        for f in &files {
            assert!(!union.contains(f), "{f} in two shards");
            let a = std::fs::read(dir.0.join(format!("part{k}")).join(f)).unwrap();
            let b = std::fs::read(std::path::Path::new(&whole).join(f)).unwrap();
            assert_eq!(a, b, "{f} differs from the unsharded corpus");
        }
        union.extend(files);
    }
    union.sort();
    assert_eq!(union, all_files);

    // check --shard: the JUnit test cases of the parts partition the whole's.
    let junit = |shard: Option<&str>| {
        let file = dir.0.join(format!(
            "j-{}.xml",
            shard.unwrap_or("all").replace('/', "-")
        ));
        let file = file.to_str().unwrap().to_string();
        let mut args = vec!["check", &whole, &whole, "--quiet", "--junit", &file];
        if let Some(s) = shard {
            args.extend(["--shard", s]);
        }
        let r = run(&args);
        assert_eq!(r.code, 0, "{}", r.stderr);
        let xml = std::fs::read_to_string(&file).unwrap();
        xml_elements(&xml, "testcase")
            .into_iter()
            .map(|(a, _)| format!("{} {}", attr(&a, "classname"), attr(&a, "name")))
            .collect::<Vec<_>>()
    };
    let mut all_cases = junit(None);
    let mut parts: Vec<String> = Vec::new();
    for s in ["1/2", "2/2"] {
        let cases = junit(Some(s));
        assert!(!cases.is_empty());
        for c in &cases {
            assert!(!parts.contains(c), "{c} in two shards");
        }
        parts.extend(cases);
    }
    parts.sort();
    all_cases.sort();
    assert_eq!(parts, all_cases);
}

// ---------------------------------------------------------------------------
// The adversarial catalogue: duplicate keys, every problem after a duplicate
// name, negative option values, output paths, byte-order marks, pictures,
// help texts.

#[test]
fn duplicate_json_keys_are_refused_with_their_path() {
    // Two `light` keys at the root: the second would silently win.
    let root_dup = valid_scene().replacen(
        "\"light\":",
        "\"light\": {\"q1\": [0, 0, 5], \"q2\": [1, 0, 5]}, \"light\":",
        1,
    );
    assert_ne!(root_dup, valid_scene());
    expect_problem(
        "dup-key-root",
        &root_dup,
        "light: the key \"light\" appears twice in the same object",
    );
    // A second `name` inside the first occluder.
    let nested = valid_scene().replacen(
        "\"name\": \"box\"",
        "\"name\": \"box\", \"name\": \"b2\"",
        1,
    );
    assert_ne!(nested, valid_scene());
    expect_problem(
        "dup-key-nested",
        &nested,
        "occluders[0].name: the key \"name\" appears twice",
    );
    // Keys are compared decoded: "n\u0061me" is "name".
    let escaped = valid_scene().replacen(
        "\"name\": \"box\"",
        "\"name\": \"box\", \"n\\u0061me\": \"b2\"",
        1,
    );
    expect_problem(
        "dup-key-escaped",
        &escaped,
        "occluders[0].name: the key \"name\" appears twice",
    );
    // The same key in two different objects is fine.
    let dir = TempDir::new("dup-key-ok");
    let file = dir.write("scene.json", &valid_scene());
    assert_eq!(run(&["validate", &file]).code, 0);
}

fn light_scene_text() -> String {
    scene(
        LIGHT,
        &[
            occluder("box", &cube_vertices(), &cube_faces()),
            // The same name again, and a face index out of range.
            occluder(
                "box",
                &cube_vertices()
                    .iter()
                    .map(|v| [v[0] + 3.0, v[1], v[2]])
                    .collect::<Vec<_>>(),
                &[
                    vec![0, 3, 2, 1],
                    vec![4, 5, 6, 7],
                    vec![0, 1, 5, 4],
                    vec![1, 2, 6, 5],
                    vec![2, 3, 7, 6],
                    vec![3, 0, 4, 17],
                ],
            ),
        ],
        &[
            receiver("floor", &floor_vertices()),
            receiver("line", &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]),
        ],
    )
}

#[test]
fn validate_reports_every_problem_after_a_duplicate_name() {
    let dir = TempDir::new("dup-name-all");
    let file = dir.write("scene.json", &light_scene_text());
    let v = run(&["validate", &file]);
    assert_eq!(v.code, 1, "{}", v.stderr);
    let errors: Vec<&str> = v
        .stderr
        .lines()
        .filter(|l| l.starts_with("error:"))
        .collect();
    assert_eq!(errors.len(), 3, "{}", v.stderr);
    let prefix = format!("error: {file}: ");
    assert!(errors[0].starts_with(&format!(
        "{prefix}occluders[1].name: duplicate name \"box\""
    )));
    assert!(
        errors
            .iter()
            .any(|l| l.starts_with(&format!("{prefix}occluders[1]")) && l.contains("17")),
        "{}",
        v.stderr
    );
    assert!(
        errors
            .iter()
            .any(|l| l.starts_with(&format!("{prefix}receivers[1]"))),
        "{}",
        v.stderr
    );
    assert!(
        v.stderr.contains(&format!("{file}: 3 problem(s)")),
        "{}",
        v.stderr
    );
}

#[test]
fn negative_option_values_get_the_right_message() {
    let dir = TempDir::new("negative-options");
    let (scene, shadows) = scene_and_shadows(&dir);
    for args in [
        vec!["radiosity", scene.as_str(), "--size", "-1"],
        vec![
            "form-factor",
            scene.as_str(),
            "floor",
            "box/0",
            "--size",
            "-1",
        ],
    ] {
        let r = run(&args);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        assert!(
            r.stderr.contains("--size must be"),
            "{args:?}: {}",
            r.stderr
        );
        assert!(!r.stderr.contains("unexpected argument"), "{}", r.stderr);
    }
    for flag in ["--dist", "--area-rel", "--area-abs", "--vertex-dist"] {
        let r = run(&["check", &scene, &shadows, flag, "-1"]);
        assert_eq!(r.code, 2, "{flag}: {}", r.stderr);
        assert!(
            r.stderr
                .contains(&format!("{flag} must be a non-negative number")),
            "{flag}: {}",
            r.stderr
        );
    }
}

#[test]
fn output_paths_are_checked_before_anything_is_written() {
    let dir = TempDir::new("output-paths");
    let scene = dir.write("scene.json", &valid_scene());
    let out = dir.0.join("out.json");
    let out = out.to_str().unwrap();
    let bad_svg = dir.0.join("no-such-dir").join("x.svg");
    let bad_svg = bad_svg.to_str().unwrap();
    let r = run(&["shadow", &scene, "-o", out, "--svg", bad_svg]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("x.svg"), "{}", r.stderr);
    assert!(!std::path::Path::new(out).exists(), "the JSON was written");
    let png = dir.0.join("m.png");
    let png = png.to_str().unwrap();
    let r = run(&[
        "map", &scene, "floor", "-o", png, "--svg", bad_svg, "--width", "64", "--height", "64",
    ]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(!std::path::Path::new(png).exists(), "the PNG was written");
    let report = dir.0.join("nowhere").join("r.json");
    let r = run(&[
        "check",
        &scene,
        &scene,
        "--report",
        report.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("r.json"), "{}", r.stderr);
    // Nothing but the scene is left in the directory.
    assert_eq!(files_in(dir.0.to_str().unwrap()), ["scene.json"]);
    // And with good paths both files are written.
    let svg = dir.0.join("x.svg");
    let r = run(&["shadow", &scene, "-o", out, "--svg", svg.to_str().unwrap()]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(std::fs::read_to_string(out)
        .unwrap()
        .contains("penumbra-shadows/1"));
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
}

#[test]
fn render_refuses_a_non_png_output() {
    let dir = TempDir::new("render-jpg");
    let scene = dir.write("scene.json", &valid_scene());
    let jpg = dir.0.join("out.jpg");
    let r = run(&[
        "render",
        &scene,
        "-o",
        jpg.to_str().unwrap(),
        "--width",
        "8",
        "--height",
        "8",
    ]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains(".png"), "{}", r.stderr);
    assert!(!jpg.exists());
    let png = dir.0.join("out.png");
    let r = run(&[
        "render",
        &scene,
        "-o",
        png.to_str().unwrap(),
        "--width",
        "8",
        "--height",
        "8",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn a_byte_order_mark_is_accepted() {
    let dir = TempDir::new("bom");
    let file = dir.write("scene.json", &format!("\u{feff}{}", valid_scene()));
    let v = run(&["validate", &file]);
    assert_eq!(v.code, 0, "{}", v.stderr);
    let s = run(&["shadow", &file]);
    assert_eq!(s.code, 0, "{}", s.stderr);
    let cand = dir.write("cand.json", &format!("\u{feff}{}", s.stdout));
    let c = run(&["check", &file, &cand]);
    assert_eq!(c.code, 0, "{}", c.stderr);
    let pts = dir.write("pts.json", "\u{feff}[[0, 0, 0]]");
    let r = run(&["classify", &file, "--points", &pts]);
    assert_eq!(r.code, 0, "{}", r.stderr);
}

#[test]
fn classify_points_name_their_receiver_as_illuminance_does() {
    let dir = TempDir::new("classify-receiver");
    let file = dir.write("scene.json", &valid_scene());
    // (5, 5, 0) is on the floor; (5, 5, 3) is above it, on nothing.
    let pts = dir.write("pts.json", "[[5, 5, 0], [5, 5, 3]]");
    let c = run(&["classify", &file, "--points", &pts]);
    assert_eq!(c.code, 0, "{}", c.stderr);
    let c: serde_json::Value = serde_json::from_str(&c.stdout).unwrap();
    let i = run(&["illuminance", &file, "--points", &pts, "--normal", "0,0,1"]);
    assert_eq!(i.code, 0, "{}", i.stderr);
    let i: serde_json::Value = serde_json::from_str(&i.stdout).unwrap();
    assert_eq!(c["points"][0]["receiver"], "floor");
    assert_eq!(c["points"][1]["receiver"], serde_json::Value::Null);
    for k in 0..2 {
        assert_eq!(
            c["points"][k]["receiver"], i["points"][k]["receiver"],
            "point {k}"
        );
    }
}

#[test]
fn help_and_usage_texts_say_what_users_need() {
    let h = run(&["check", "--help"]);
    assert_eq!(h.code, 0);
    for needle in [
        "`-`: standard input",
        "`inf`",
        "3 internal error",
        "standard error",
        "--junit",
        "--shard",
        "--quiet",
    ] {
        assert!(
            h.stdout.contains(needle),
            "check --help lacks {needle:?}:\n{}",
            h.stdout
        );
    }
    for cmd in ["classify", "illuminance"] {
        let r = run(&[cmd]);
        assert_eq!(r.code, 2);
        let usage = r
            .stderr
            .lines()
            .find(|l| l.starts_with("Usage:"))
            .unwrap_or_default();
        assert!(
            usage.contains("--grid") && usage.contains("--points"),
            "{cmd}: {}",
            r.stderr
        );
    }
    let top = run(&["--help"]);
    assert!(
        top.stdout
            .contains("`check` found a candidate out of tolerance"),
        "{}",
        top.stdout
    );
}

/// `bench --only regions --quick`: the regions section alone (a few hundred
/// milliseconds in a release build), its markdown on standard output and
/// the progress on standard error.
#[test]
fn bench_only_regions_quick_prints_its_section() {
    let r = run(&["bench", "--only", "regions", "--quick", "--seed", "1"]);
    assert_eq!(r.code, 0, "stderr:\n{}", r.stderr);
    assert!(
        r.stdout.starts_with("## Combined regions\n"),
        "stdout:\n{}",
        r.stdout
    );
    for needle in [
        "| series | occluders k | vertices n |",
        "| occluders | 3 | 24 |",
        "| vertices | 2 | 24 |",
        "Scaling exponent of the time against k",
    ] {
        assert!(r.stdout.contains(needle), "no {needle:?}:\n{}", r.stdout);
    }
    assert!(!r.stdout.contains("## Whole runs"), "{}", r.stdout);
    assert!(
        r.stderr.contains("regions series, occluders"),
        "{}",
        r.stderr
    );
}

/// The arguments of `bench --only`, checked before anything runs: an unknown
/// section, `--only` with `--report`, and the hidden `--check-only` (the
/// same as `--only check`, so it conflicts with both).
#[test]
fn bench_only_arguments() {
    let r = run(&["bench", "--only", "everything"]);
    assert_eq!(r.code, 2, "stderr:\n{}", r.stderr);
    assert!(
        r.stderr.contains("check, whole, regions"),
        "stderr:\n{}",
        r.stderr
    );
    for args in [
        &["bench", "--only", "whole", "--report", "x.md"][..],
        &["bench", "--check-only", "--report", "x.md"],
        &["bench", "--check-only", "--only", "regions"],
    ] {
        let r = run(args);
        assert_eq!(r.code, 2, "{args:?}: stderr:\n{}", r.stderr);
        assert!(r.stdout.is_empty(), "{args:?}: {}", r.stdout);
        assert!(r.stderr.contains("cannot be used with"), "{}", r.stderr);
    }
    let h = run(&["bench", "--help"]);
    assert_eq!(h.code, 0);
    assert!(h.stdout.contains("--only <SECTION>"), "{}", h.stdout);
    assert!(!h.stdout.contains("--check-only"), "{}", h.stdout);
}

/// The two commands that give a point's class in the combined shadow agree
/// through the binary: `regions --locate` (point location in the computed
/// regions) and `classify --points` (the per-point definition), on the
/// four-umbra scene, at every component's sample point (each class met),
/// on a 24 x 12 grid over the floor (rational points, off the curves'
/// exact endpoints) and at a point on no receiver. A point `regions` puts on
/// a boundary is only counted (the grid's few).
#[test]
fn regions_locate_agrees_with_classify_through_the_binary() {
    let scene = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/scenes/two-blades.json"
    );
    let doc = run(&["regions", scene]);
    assert_eq!(doc.code, 0, "{}", doc.stderr);
    let doc: serde_json::Value = serde_json::from_str(&doc.stdout).expect("regions JSON");
    let mut points: Vec<serde_json::Value> = Vec::new();
    let mut sampled = std::collections::BTreeMap::new();
    for (class, comps) in doc["receivers"][0]["classes"].as_object().expect("classes") {
        for c in comps.as_array().expect("components") {
            points.push(c["sample"].clone());
            *sampled.entry(class.clone()).or_insert(0) += 1;
        }
    }
    assert_eq!(sampled.get("umbra"), Some(&4), "{sampled:?}");
    // the floor is [-8, 8] x [-4, 4] at z = 0
    for i in 0..24 {
        for j in 0..12 {
            let x = format!("{}/7", -55 + 110 * i / 23);
            let y = format!("{}/11", -43 + 86 * j / 11);
            points.push(serde_json::json!([x, y, "0"]));
        }
    }
    points.push(serde_json::json!([100, 100, 100]));
    let dir = TempDir::new("locate");
    let file = dir.write(
        "points.json",
        &serde_json::Value::Array(points.clone()).to_string(),
    );
    let (located, classified) = (
        run(&["regions", scene, "--locate", &file]),
        run(&["classify", scene, "--points", &file]),
    );
    assert_eq!(
        (located.code, classified.code),
        (0, 0),
        "{}{}",
        located.stderr,
        classified.stderr
    );
    let located: serde_json::Value = serde_json::from_str(&located.stdout).expect("locate JSON");
    let classified: serde_json::Value =
        serde_json::from_str(&classified.stdout).expect("classify JSON");
    let (a, b) = (
        located["points"].as_array().expect("located points"),
        classified["points"].as_array().expect("classified points"),
    );
    assert_eq!((a.len(), b.len()), (points.len(), points.len()));
    let mut boundary = 0;
    let mut seen = std::collections::BTreeSet::new();
    for (k, (l, c)) in a.iter().zip(b).enumerate() {
        let (lc, cc) = (l["class"].as_str().unwrap(), c["class"].as_str().unwrap());
        match lc {
            "boundary" => boundary += 1,
            "off" => assert!(c["receiver"].is_null(), "point {}: {c}", points[k]),
            _ => {
                assert_eq!(lc, cc, "point {}", points[k]);
                assert_eq!(l["receiver"], c["receiver"], "point {}", points[k]);
                seen.insert(lc.to_string());
            }
        }
    }
    assert_eq!(seen.len(), 3, "{seen:?}");
    assert!(boundary <= 8, "{boundary} grid points on a boundary");
}
