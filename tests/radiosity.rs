//! Interreflection (src/radiosity.rs): form factors against closed forms,
//! reciprocity, the closed-box sum, the furnace test, energy, and the exact
//! row shadow functions against a per-pair segment test.

use penumbra::kernel::{Point3, Rational};
use penumbra::light::config_factors::{parallel_rectangles, perpendicular_rectangles_common_edge};
use penumbra::light::radiosity::{
    coupling, patch_form_factor, patches, solve, Discretisation, Options,
};
use penumbra::progress::Silent;
use penumbra::Scene;

fn scene(light: &str, occluders: &str, receivers: &[String]) -> Scene<Rational> {
    let text = format!(
        r#"{{"light":{light},"occluders":[{occluders}],"receivers":[{}]}}"#,
        receivers.join(",")
    );
    Scene::from_json(&text).unwrap_or_else(|e| panic!("{e:?}\n{text}"))
}

fn receiver(name: &str, vertices: &str, extra: &str) -> String {
    format!(r#"{{"name":"{name}","vertices":{vertices}{extra}}}"#)
}

const DARK: &str = r#"{"q1":[5,5,5],"q2":[6,5,5],"intensity":"0"}"#;

/// A closed unit box: six walls, counter-clockwise seen from inside, with
/// the given extra fields, and a light of the given intensity inside.
fn closed_box(extra: &str, intensity: &str) -> Scene<Rational> {
    let walls = [
        ("floor", "[[0,0,0],[1,0,0],[1,1,0],[0,1,0]]"),
        ("ceiling", "[[0,0,1],[0,1,1],[1,1,1],[1,0,1]]"),
        ("south", "[[0,0,0],[0,0,1],[1,0,1],[1,0,0]]"),
        ("north", "[[0,1,0],[1,1,0],[1,1,1],[0,1,1]]"),
        ("west", "[[0,0,0],[0,1,0],[0,1,1],[0,0,1]]"),
        ("east", "[[1,0,0],[1,0,1],[1,1,1],[1,1,0]]"),
    ];
    let rs: Vec<String> = walls.iter().map(|(n, v)| receiver(n, v, extra)).collect();
    let light = format!(
        r#"{{"q1":["1/4","1/2","1/2"],"q2":["3/4","1/2","1/2"],"intensity":"{intensity}"}}"#
    );
    scene(&light, "", &rs)
}

fn opts(size: f64) -> Options {
    Options {
        size,
        ..Options::default()
    }
}

/// Parallel opposed unit squares at distance 1: bottom faces up, top faces
/// down.
fn parallel_squares() -> Scene<Rational> {
    scene(
        DARK,
        "",
        &[
            receiver("bottom", "[[0,0,0],[1,0,0],[1,1,0],[0,1,0]]", ""),
            receiver("top", "[[0,0,1],[0,1,1],[1,1,1],[1,0,1]]", ""),
        ],
    )
}

/// A 1 x 1 floor (z = 0) and a 1 x 2 wall (x = 0, up to z = 2) sharing the
/// edge x = 0, 0 <= y <= 1.
fn perpendicular_pair() -> Scene<Rational> {
    scene(
        DARK,
        "",
        &[
            receiver("floor", "[[0,0,0],[1,0,0],[1,1,0],[0,1,0]]", ""),
            receiver("wall", "[[0,0,0],[0,1,0],[0,1,2],[0,0,2]]", ""),
        ],
    )
}

#[test]
fn parallel_plates_converge_to_closed_form_at_second_order() {
    let s = parallel_squares();
    let exact = parallel_rectangles(1.0, 1.0, 1.0);
    let err: Vec<f64> = [8.0, 16.0]
        .iter()
        .map(|k| (patch_form_factor(&s, 0, 1, 1.0 / k).unwrap().ab - exact).abs())
        .collect();
    assert!(err[1] < 3e-3 * exact, "error at h = 1/16: {}", err[1]);
    let ratio = err[0] / err[1];
    assert!(
        (3.5..4.5).contains(&ratio),
        "order-2 ratio expected, got {ratio}"
    );
}

#[test]
fn shared_edge_converges_at_first_order_and_reciprocity_holds() {
    let s = perpendicular_pair();
    // From the 1 x 1 floor (w = 1) to the 1 x 2 wall (h = 2), common edge l = 1.
    let exact = perpendicular_rectangles_common_edge(1.0, 1.0, 2.0);
    let mut err = Vec::new();
    for k in [4.0, 8.0, 16.0] {
        let ff = patch_form_factor(&s, 0, 1, 1.0 / k).unwrap();
        let gap = (ff.area_a * ff.ab - ff.area_b * ff.ba).abs();
        assert!(gap <= 1e-12 * ff.area_a * ff.ab, "reciprocity gap {gap}");
        assert!((ff.area_a - 1.0).abs() < 1e-12 && (ff.area_b - 2.0).abs() < 1e-12);
        // The corner-point sum underestimates: the points on the shared edge
        // contribute nothing while the integrand is largest there.
        assert!(ff.ab < exact);
        err.push(exact - ff.ab);
    }
    for w in err.windows(2) {
        let ratio = w[0] / w[1];
        assert!(
            (1.7..2.3).contains(&ratio),
            "order-1 ratio expected, got {ratio}"
        );
    }
    // Richardson extrapolation for order 1 removes the leading term.
    let f8 = exact - err[1];
    let f16 = exact - err[2];
    let extrapolated = 2.0 * f16 - f8;
    assert!(
        (extrapolated - exact).abs() < 0.1 * err[2],
        "extrapolated {extrapolated} vs {exact}"
    );
}

/// Sum over all walls of F from the floor, at subface size 1/k.
fn box_sum(s: &Scene<Rational>, k: f64) -> f64 {
    let d = Discretisation::new(s, &opts(1.0 / k), None).unwrap();
    let c = coupling(s, &d, &Silent);
    (0..6).map(|b| c.patch_factor(&d, 0, b)).sum()
}

#[test]
fn closed_box_sums_to_one_within_the_predicted_discretisation_error() {
    let s = closed_box("", "0");
    let (s4, s8, s16) = (box_sum(&s, 4.0), box_sum(&s, 8.0), box_sum(&s, 16.0));
    let (e4, e8, e16) = (1.0 - s4, 1.0 - s8, 1.0 - s16);
    // First order (docs/interreflection.md): the error halves with h, so
    // the error at 1/16 is predicted from the two coarser ones.
    let predicted = e8 * e8 / e4;
    assert!(
        (e16 - predicted).abs() < 0.1 * predicted,
        "error {e16} at h = 1/16, predicted {predicted}"
    );
    let extrapolated = 2.0 * s16 - s8;
    assert!(
        (extrapolated - 1.0).abs() < 0.01,
        "extrapolated {extrapolated}"
    );
    // Symmetry: every wall of the cube gives the same sum.
    let d = Discretisation::new(&s, &opts(0.25), None).unwrap();
    let c = coupling(&s, &d, &Silent);
    for a in 1..6 {
        let sa: f64 = (0..6).map(|b| c.patch_factor(&d, a, b)).sum();
        assert!((sa - s4).abs() < 1e-12, "wall {a}: {sa} vs {s4}");
    }
}

#[test]
fn furnace_closed_box_against_the_analytic_radiosity() {
    // Uniform emission e = 1 and reflectance 1/2 on every wall of a closed
    // box: M = e + rho M, so M = e / (1 - rho) = 2 wherever the walls see
    // the whole hemisphere. The discrete solution satisfies
    // M_i = 1 + rho sum_j K_ij M_j; with row sums S_i = sum_j K_ij, the error
    // is bounded by rho * 2 * max|1 - S_i| / (1 - rho max S_i).
    let s = closed_box(r#","reflectance":"1/2","emission":"1""#, "0");
    let mut means = Vec::new();
    for k in [8.0, 16.0] {
        let sol = solve(&s, &opts(1.0 / k), &Silent).unwrap();
        assert!(sol.converged);
        let d = &sol.discretisation;
        let c = coupling(&s, d, &Silent);
        let n = d.len();
        let sums: Vec<f64> = (0..n)
            .map(|i| c.k[i * n..(i + 1) * n].iter().sum())
            .collect();
        let max_s = sums.iter().cloned().fold(0.0, f64::max);
        let max_dev = sums.iter().map(|x| (1.0 - x).abs()).fold(0.0, f64::max);
        let bound = 0.5 * 2.0 * max_dev / (1.0 - 0.5 * max_s);
        let mut area = 0.0;
        let mut mean = 0.0;
        for i in 0..n {
            assert!(
                (sol.radiosity[i] - 2.0).abs() <= bound + 1e-9,
                "point {i}: M = {} outside the bound {bound}",
                sol.radiosity[i]
            );
            // And the discrete equation itself holds at convergence.
            let gathered: f64 = (0..n).map(|j| c.k[i * n + j] * sol.radiosity[j]).sum();
            assert!((sol.radiosity[i] - (1.0 + 0.5 * gathered)).abs() < 1e-6);
            mean += sol.radiosity[i] * d.areas[i];
            area += d.areas[i];
        }
        means.push(mean / area);
        // No light: emitted = surfaces only; a closed box absorbs what the
        // walls emit up to the discretisation error of the row sums.
        assert_eq!(sol.energy.light, 0.0);
        assert!((sol.energy.surfaces - 6.0).abs() < 1e-12);
    }
    // The area-mean radiosity converges at first order to 2.
    let extrapolated = 2.0 * means[1] - means[0];
    assert!(
        (extrapolated - 2.0).abs() < 0.02,
        "means {means:?}, extrapolated {extrapolated}"
    );
}

#[test]
fn light_in_a_black_box_deposits_its_whole_flux() {
    // Reflectance 0: every watt the tube emits lands on a wall once. The
    // corner-point sum of the (smooth) direct irradiance is a trapezoid
    // rule, so it converges at second order to the light's power.
    let s = closed_box(r#","reflectance":"0""#, "1");
    let mut rel = Vec::new();
    for k in [4.0, 8.0] {
        let sol = solve(&s, &opts(1.0 / k), &Silent).unwrap();
        let e = sol.energy;
        assert!(e.light > 0.0);
        assert_eq!(sol.irradiance, sol.direct);
        assert!((e.absorbed - e.direct).abs() < 1e-12 * e.direct);
        rel.push((e.direct - e.light).abs() / e.light);
    }
    assert!(rel[1] < 0.02, "relative flux error {}", rel[1]);
    let ratio = rel[0] / rel[1];
    assert!(
        (3.0..5.0).contains(&ratio),
        "order-2 ratio expected, got {ratio}"
    );
}

#[test]
fn row_shadow_functions_agree_with_per_pair_segment_tests() {
    // Parallel plates with a box between them. The grid is dyadic, so the
    // exact row points equal the binary64 mesh points, and the row method
    // must block exactly the pairs whose open segment meets the box.
    let boxv = r#"{"name":"b","vertices":[["1/4","1/4","1/4"],["5/8","1/4","1/4"],["5/8","5/8","1/4"],["1/4","5/8","1/4"],["1/4","1/4","5/8"],["5/8","1/4","5/8"],["5/8","5/8","5/8"],["1/4","5/8","5/8"]],"faces":[[0,3,2,1],[4,5,6,7],[0,1,5,4],[1,2,6,5],[2,3,7,6],[3,0,4,7]]}"#;
    let s = scene(
        DARK,
        boxv,
        &[
            receiver("bottom", "[[0,0,0],[1,0,0],[1,1,0],[0,1,0]]", ""),
            receiver("top", "[[0,0,1],[0,1,1],[1,1,1],[1,0,1]]", ""),
        ],
    );
    let d = Discretisation::new(&s, &opts(1.0 / 8.0), Some(&[0, 1])).unwrap();
    let c = coupling(&s, &d, &Silent);
    let n = d.len();
    let exact = |i: usize| {
        let p = d.points[i];
        let r = |x: f64| Rational::from_float(x).unwrap();
        Point3::new(r(p.x), r(p.y), r(p.z))
    };
    let poly = &s.occluders[0].polyhedron;
    let mut blocked = 0;
    let mut open = 0;
    for i in d.range(0) {
        for j in d.range(1) {
            let meets = penumbra::shadow::segment_meets(poly, &exact(i), &exact(j));
            let k = c.k[i * n + j];
            if meets {
                blocked += 1;
                assert_eq!(k, 0.0, "pair ({i}, {j}) passes through the box");
            } else {
                open += 1;
                assert!(k > 0.0, "pair ({i}, {j}) is unobstructed");
            }
        }
    }
    assert!(
        blocked > 100 && open > 100,
        "{blocked} blocked, {open} open"
    );
    assert_eq!(c.blocked_pairs, blocked);
}

#[test]
fn patches_cover_receivers_and_occluder_faces() {
    let s = Scene::from_json(penumbra::DEFAULT_SCENE).unwrap();
    let ps = patches(&s);
    assert_eq!(ps.len(), 1 + 6 + 6);
    assert_eq!(ps[0].label, "floor");
    assert_eq!(ps[1].label, "floating-box/0");
    // The floating box's face 0 is its bottom: its normal points down.
    assert!(ps[1].normal.z < -0.99);
    for p in &ps {
        assert!((p.normal.length() - 1.0).abs() < 1e-12);
        assert_eq!(p.surface.reflectance, 0.5);
    }
}

#[test]
fn coarse_meshes_of_close_faces_are_clamped_and_still_solve() {
    // Two unit squares 1/100 apart, meshed with one cell each: Eq. 9.1
    // treats a whole square as a point at distance 0.01 and gives form
    // factors of order 1e3. Rows are scaled to sum to 1, so the sweeps
    // still contract and every radiosity is finite.
    let s = scene(
        r#"{"q1":[5,5,5],"q2":[6,5,5]}"#,
        "",
        &[
            receiver(
                "bottom",
                "[[0,0,0],[1,0,0],[1,1,0],[0,1,0]]",
                r#","emission":"1""#,
            ),
            receiver(
                "top",
                r#"[[0,0,"1/100"],[0,1,"1/100"],[1,1,"1/100"],[1,0,"1/100"]]"#,
                "",
            ),
        ],
    );
    let d = Discretisation::new(&s, &opts(1.0), None).unwrap();
    let c = coupling(&s, &d, &Silent);
    assert!(c.clamped_rows > 0);
    let n = d.len();
    for i in 0..n {
        let sum: f64 = c.k[i * n..(i + 1) * n].iter().sum();
        assert!(sum <= 1.0 + 1e-12, "row {i} sums to {sum}");
    }
    let sol = solve(&s, &opts(1.0), &Silent).unwrap();
    assert!(sol.converged);
    assert_eq!(sol.clamped_rows, c.clamped_rows);
    assert!(sol.radiosity.iter().all(|m| m.is_finite() && *m >= 0.0));
}

#[test]
fn adaptive_receiver_meshes_follow_the_exact_loops() {
    // With `refine`, each receiver's mesh has the exact shadow loops as
    // constraint edges: every loop vertex (rounded) is a corner point, and
    // the penumbrae are meshed more finely than the rest.
    let s = Scene::from_json(penumbra::DEFAULT_SCENE).unwrap();
    let options = Options {
        size: 2.0,
        refine: Some(0.25),
        ..Options::default()
    };
    let d = Discretisation::new(&s, &options, None).unwrap();
    let floor = &d.meshes[0];
    assert_eq!(floor.kind, penumbra::light::mesh::MeshKind::Triangulated);
    let pairs = penumbra::scene_shadows(&s, penumbra::Construction::HullIntersection).unwrap();
    let mut checked = 0;
    for pair in &pairs {
        for v in pair.penumbra.iter().chain(&pair.umbra) {
            let [x, y, z] = v.to_f64();
            let p = glam::DVec3::new(x, y, z);
            let nearest = floor
                .points
                .iter()
                .map(|q| (*q - p).length())
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest < 1e-9,
                "loop vertex {p} is not a mesh point ({nearest})"
            );
            checked += 1;
        }
    }
    assert!(checked >= 8);
    let uniform = Discretisation::new(&s, &opts(2.0), Some(&[0])).unwrap();
    assert!(floor.points.len() > 2 * uniform.meshes[0].points.len());
    let total: f64 = floor.weights.iter().sum();
    assert!((total - 14.0 * 12.0).abs() < 1e-9 * total);
    // And the solve runs on it.
    let sol = solve(&s, &options, &Silent).unwrap();
    assert!(sol.converged && sol.radiosity.iter().all(|m| m.is_finite()));
}
