//! The invariant checks that the targets run on decoded inputs; each panics
//! with a message on the first violation.
//!
//! The structured targets run the shadow pipeline and the per-point checks on
//! the filtered kernel ([`Filtered`]: certified intervals with an exact
//! fallback, so every decision is the exact one), which is what users run;
//! the checks are generic over the kernel and compare values exactly. The
//! exact (rational) kernel is run as a cross-check of the filtered one on a
//! deterministic sample of the inputs ([`exact_cross_check`]).

use crate::inputs::*;
use penumbra::io::scene::{parse_scene, SceneDesc, SceneErrorKind};
use penumbra::kernel::{Filtered, Point2, Point3, Rational, Scalar, Sign};
use penumbra::model::{contains, is_canonical_convex, region_contains};
use penumbra::shadow::{
    classify_direct, hidden_interval, lift_canonical, silhouette, Hidden, PointClass,
    SilhouetteError,
};
use penumbra::testing::verify;
use penumbra::{
    scene_shadows, Case, Construction, ConvexPolyhedron, PairOptions, PairShadow, Scene,
    SceneProblem,
};
use std::cmp::Ordering;
use std::fmt;
use std::hash::{Hash, Hasher};
use std::sync::OnceLock;

/// How often the exact kernel cross-checks the filtered one: on one input in
/// `PENUMBRA_FUZZ_EXACT` (0: never; 1: every input). Defaults to 1 in 32
/// under cargo-fuzz (`cfg(fuzzing)`) and to every input elsewhere (the
/// replays of fuzz/tests).
pub fn exact_every() -> u64 {
    static EVERY: OnceLock<u64> = OnceLock::new();
    *EVERY.get_or_init(|| {
        std::env::var("PENUMBRA_FUZZ_EXACT")
            .ok()
            .and_then(|v| v.trim().parse().ok())
            .unwrap_or(if cfg!(fuzzing) { 32 } else { 1 })
    })
}

/// Whether `input` is one of the inputs the exact kernel cross-checks (see
/// [`exact_every`]): a fixed hash of its `Debug` text, so a replay of an
/// input makes the same choice.
pub fn exact_cross_check<T: fmt::Debug + ?Sized>(input: &T) -> bool {
    match exact_every() {
        0 => false,
        1 => true,
        every => {
            let mut h = std::collections::hash_map::DefaultHasher::new();
            format!("{input:?}").hash(&mut h);
            h.finish().is_multiple_of(every)
        }
    }
}

/// A rational point in another kernel.
pub fn to_kernel<N: Scalar>(p: &Point3<Rational>) -> Point3<N> {
    Point3::new(
        N::from_rational(&p.x),
        N::from_rational(&p.y),
        N::from_rational(&p.z),
    )
}

/// `n / d` in kernel `N`.
fn qn<N: Scalar>(n: i64, d: i64) -> N {
    N::from_rational(&q(n, d))
}

fn le<N: Scalar>(a: &N, b: &N) -> bool {
    a.cmp_to(b) != Ordering::Greater
}

fn lt<N: Scalar>(a: &N, b: &N) -> bool {
    a.cmp_to(b) == Ordering::Less
}

/// All checks on one small scene: validation, the three constructions on the
/// filtered kernel, loops, the exact kernel on sampled inputs, and the
/// loops against the shadow function at the loops' vertices, edge midpoints
/// and the C1'/C2' vertices.
pub fn check_small_scene(input: &SmallScene) {
    let desc = input.desc();
    let Some((scene, fscene)) = check_validation_both(&desc) else {
        return;
    };
    let pairs = check_scene(&fscene);
    if exact_cross_check(input) {
        check_exact(&scene, &pairs);
    }
    for pair in &pairs {
        for s in loop_samples(&fscene, pair) {
            check_point(&fscene, pair, &s, false);
        }
    }
}

/// All checks of the `classification` target: validation and the pair
/// invariants of the default construction ([`check_hull`]) on the filtered
/// kernel, then every floor point against every pair on a receiver that
/// holds it, with the segment oracle, on the filtered kernel; on sampled
/// inputs ([`exact_cross_check`]) the hidden interval of every point also on
/// the exact kernel.
pub fn check_classification(input: &Classify) {
    let desc = input.scene.desc();
    let Some((scene, fscene)) = check_validation_both(&desc) else {
        return;
    };
    let pairs = check_hull(&fscene);
    let exact = exact_cross_check(input);
    let (q1, q2) = (&scene.light.q1, &scene.light.q2);
    let verts = scene.occluders[0].polyhedron.vertices().to_vec();
    for fp in &input.points {
        let Some(p) = fp.resolve(&verts, q1, q2) else {
            continue;
        };
        let pf: Point3<Filtered> = to_kernel(&p);
        for pair in &pairs {
            let rec = &fscene.receivers[pair.receiver];
            if rec.chart.plane().side(&pf) != Sign::Zero {
                continue;
            }
            let s = rec.chart.to_chart(&pf);
            assert_eq!(rec.chart.lift(&s), pf, "chart lift of a plane point");
            check_point(&fscene, pair, &s, true);
            if exact {
                let poly = &scene.occluders[pair.occluder].polyhedron;
                let e = hidden_interval(poly, &p, q1, q2);
                let fpoly = &fscene.occluders[pair.occluder].polyhedron;
                let f = match hidden_interval(fpoly, &pf, &fscene.light.q1, &fscene.light.q2) {
                    Hidden::Nothing => Hidden::Nothing,
                    Hidden::Interval(a, b) => Hidden::Interval(
                        a.to_rational().expect("finite t0"),
                        b.to_rational().expect("finite t1"),
                    ),
                };
                assert_eq!(f, e, "{p:?}: filtered vs exact hidden interval");
            }
        }
    }
}

/// Checks of the `light` target: direct illuminance at every
/// receiver vertex and at each receiver's vertex centroid, and a coarse
/// radiosity solve.
///
/// * E is never NaN or negative (it may be `+inf` where the tube itself
///   touches the receiver), and never more than the same point gets with no
///   occluders; an umbra point gets exactly 0, and a point whose occluders
///   hide nothing gets exactly the unoccluded value.
/// * Every corner point's form factors sum to at most 1, and the coupling is
///   reciprocal, `A_i K_ij = A_j K_ji` up to rounding, between points whose
///   rows were not scaled down.
/// * The solve (`radiosity::solve`'s steps, on the mesh and coupling
///   checked above) gives finite, non-negative radiosities when every
///   direct irradiance is finite.
pub fn check_light(input: &SmallScene) {
    use penumbra::kernel::Filtered;
    use penumbra::light::direct_light::{direct_illuminance, line_light, unit_normal, Site};
    use penumbra::light::radiosity::{
        coupling, direct_at_points, solve_with, Discretisation, Options,
    };
    use penumbra::progress::Silent;

    let desc = input.desc();
    let Ok(scene) = Scene::from_desc(&desc) else {
        return;
    };
    let light = line_light(&scene);
    let fscene: Scene<Filtered> = scene.convert();
    let bare = Scene {
        occluders: Vec::new(),
        ..fscene.clone()
    };
    let conv = |p: &Point3<Rational>| {
        Point3::new(
            Filtered::from_rational(&p.x),
            Filtered::from_rational(&p.y),
            Filtered::from_rational(&p.z),
        )
    };
    for (r, rec) in scene.receivers.iter().enumerate() {
        let n = unit_normal(rec.chart.plane());
        let mut pts: Vec<Point3<Rational>> = rec.vertices.clone();
        let k = Rational::from_integer((rec.polygon.len() as i64).into());
        let (mut cx, mut cy) = (
            Rational::from_integer(0.into()),
            Rational::from_integer(0.into()),
        );
        for v in &rec.polygon {
            cx += &v.x;
            cy += &v.y;
        }
        pts.push(rec.chart.lift(&Point2::new(cx / &k, cy / &k)));
        for p in &pts {
            let fp = conv(p);
            let site = Some(Site::Receiver(r));
            let (sf, e) = direct_illuminance(&fscene, &light, &fp, site, n);
            let (_, e0) = direct_illuminance(&bare, &light, &fp, site, n);
            assert!(!e.is_nan() && e >= 0.0, "E = {e} at {p:?}");
            assert!(!e0.is_nan() && e0 >= 0.0, "unoccluded E = {e0} at {p:?}");
            assert!(
                e <= e0 * (1.0 + 1e-9) + 1e-300,
                "E = {e} > unoccluded {e0} at {p:?}"
            );
            if sf.class() == PointClass::Umbra {
                assert_eq!(e, 0.0, "umbra point with light at {p:?}");
            }
            let occluders = &sf.per_occluder[..scene.occluders.len()];
            if occluders.iter().all(|h| *h == Hidden::Nothing) {
                assert_eq!(
                    e.to_bits(),
                    e0.to_bits(),
                    "nothing hidden but E differs at {p:?}"
                );
            }
        }
    }
    // A coarse solve: about 8 subfaces along the largest receiver.
    let extent = scene
        .receivers
        .iter()
        .flat_map(|r| r.vertices.iter())
        .map(|v| v.to_f64().iter().fold(0.0f64, |a, x| a.max(x.abs())))
        .fold(0.0f64, f64::max);
    if !(extent.is_finite() && extent > 0.0) {
        return;
    }
    let options = Options {
        size: extent / 4.0,
        max_iterations: 200,
        ..Options::default()
    };
    let Ok(d) = Discretisation::new(&scene, &options, None) else {
        return;
    };
    let c = coupling(&scene, &d, &Silent);
    let n = d.len();
    let sums: Vec<f64> = (0..n)
        .map(|i| c.k[i * n..(i + 1) * n].iter().sum())
        .collect();
    for (i, s) in sums.iter().enumerate() {
        assert!(
            *s <= 1.0 + 1e-12,
            "form factors of corner point {i} sum to {s}"
        );
    }
    // Rows scaled to 1 (coarse meshes) give up reciprocity; the others keep it.
    let scaled = |i: usize| (sums[i] - 1.0).abs() < 1e-12;
    for i in 0..n {
        for j in 0..i {
            if scaled(i) || scaled(j) {
                continue;
            }
            let (a, b) = (d.areas[i] * c.k[i * n + j], d.areas[j] * c.k[j * n + i]);
            assert!(
                (a - b).abs() <= 1e-12 * a.abs().max(b.abs()) + 1e-300,
                "reciprocity: {a} vs {b} for points {i}, {j}"
            );
        }
    }
    // What `solve` does, on the mesh and coupling above.
    let direct = direct_at_points(&scene, &d);
    if direct.iter().all(|e| e.is_finite()) {
        let sol = solve_with(d, &c, direct, light.power(), &options);
        for (i, m) in sol.radiosity.iter().enumerate() {
            assert!(
                m.is_finite() && *m >= 0.0,
                "radiosity {m} at corner point {i}"
            );
        }
    }
}

/// Largest `scene_json` input considered.
pub const MAX_JSON_BYTES: usize = 64 * 1024;

/// Whether a parsed scene is small enough to validate and shade in a fuzz run.
pub(crate) fn small_enough(desc: &SceneDesc) -> bool {
    let coord_ok = |c: &[Rational; 3]| {
        c.iter()
            .all(|x| x.numer().bits() + x.denom().bits() <= 1200)
    };
    desc.occluders.len() <= 4
        && desc.receivers.len() <= 4
        && desc.occluders.iter().all(|o| {
            o.vertices.len() <= 32
                && o.faces.len() <= 32
                && o.faces.iter().map(|f| f.len()).sum::<usize>() <= 256
                && o.vertices.iter().all(coord_ok)
        })
        && desc
            .receivers
            .iter()
            .all(|r| r.vertices.len() <= 16 && r.vertices.iter().all(coord_ok))
        && coord_ok(&desc.light.q1)
        && coord_ok(&desc.light.q2)
}

/// The `scene_json` checks on one text.
pub fn check_scene_json(text: &str) {
    let desc = match parse_scene(text) {
        Err(e) => {
            let _ = e.to_string();
            match Scene::from_json(text) {
                // A repeated name is the one parse error `from_json` reads
                // past (so that `validate` reports every problem): the
                // scene's other problems follow it. Any other parse error
                // is the only problem.
                Err(problems) if matches!(e.kind, SceneErrorKind::DuplicateName { .. }) => {
                    assert_eq!(
                        problems.first(),
                        Some(&SceneProblem::Parse(e)),
                        "from_json vs parse_scene (a repeated name first)"
                    )
                }
                Err(problems) => {
                    assert_eq!(
                        problems,
                        vec![SceneProblem::Parse(e)],
                        "from_json vs parse_scene"
                    )
                }
                Ok(_) => panic!("from_json accepted a text parse_scene rejects: {e}"),
            }
            return;
        }
        Ok(desc) => desc,
    };
    // Round trip through the writer.
    let printed = desc.to_json().to_string();
    let again = parse_scene(&printed)
        .unwrap_or_else(|e| panic!("SceneDesc::to_json output does not parse: {e}\n{printed}"));
    assert_eq!(again, desc, "parse(to_json(desc)) != desc\n{printed}");
    assert_eq!(again.to_json().to_string(), printed, "to_json not stable");
    if !small_enough(&desc) {
        return;
    }
    let from_json = Scene::from_json(text);
    let validated = check_validation_both(&desc);
    assert_eq!(
        from_json.is_ok(),
        validated.is_some(),
        "Scene::from_json and Scene::from_desc disagree"
    );
    let Some((scene, fscene)) = validated else {
        return;
    };
    let pairs = check_scene(&fscene);
    if exact_cross_check(text) {
        check_exact(&scene, &pairs);
    }
    for pair in &pairs {
        for s in loop_samples(&fscene, pair) {
            check_point(&fscene, pair, &s, false);
        }
    }
}

pub(crate) fn inside_or_on<N: Scalar>(poly: &ConvexPolyhedron<N>, p: &Point3<N>) -> (bool, bool) {
    let sides: Vec<Sign> = (0..poly.faces().len())
        .map(|f| poly.face_side(f, p))
        .collect();
    let on_or_in = sides.iter().all(|&s| s != Sign::Positive);
    let strictly = sides.iter().all(|&s| s == Sign::Negative);
    (on_or_in, strictly)
}

/// Whether the closed segment `a b` (a != b) meets the closed polyhedron.
pub fn segment_meets<N: Scalar>(poly: &ConvexPolyhedron<N>, a: &Point3<N>, b: &Point3<N>) -> bool {
    if a == b {
        return inside_or_on(poly, a).0;
    }
    match poly.line_interval(a, b) {
        None => false,
        Some((lo, hi)) => {
            lo.is_none_or(|l| le(&l, &N::one())) && hi.is_none_or(|h| le(&N::zero(), &h))
        }
    }
}

/// Independent checks of an accepted polyhedron: planar faces, every vertex
/// inside or on every face plane, each face with a vertex strictly inside,
/// and the edge-to-face map matching the loops.
pub fn check_polyhedron<N: Scalar>(poly: &ConvexPolyhedron<N>) {
    let nv = poly.vertices().len();
    for (f, face) in poly.faces().iter().enumerate() {
        assert!(face.vertices.len() >= 3, "face {f} has < 3 vertices");
        for &t in &face.triple {
            assert!(face.vertices.contains(&t), "face {f}: triple not in face");
        }
        for &v in face.vertices.iter() {
            assert_eq!(
                poly.face_side(f, &poly.vertices()[v]),
                Sign::Zero,
                "face {f} not planar at {v}"
            );
        }
        let mut strictly_inside = false;
        for v in 0..nv {
            let s = poly.face_side(f, &poly.vertices()[v]);
            assert_ne!(
                s,
                Sign::Positive,
                "accepted polyhedron not convex: vertex {v} outside face {f}"
            );
            strictly_inside |= s == Sign::Negative;
            assert_eq!(
                face.plane().side(&poly.vertices()[v]),
                s,
                "face {f}: plane and orient3d disagree on vertex {v}"
            );
        }
        assert!(
            strictly_inside,
            "face {f}: no vertex strictly inside (flat polyhedron accepted)"
        );
        let m = face.vertices.len();
        for i in 0..m {
            let (a, b) = (face.vertices[i], face.vertices[(i + 1) % m]);
            assert_eq!(
                poly.face_of_edge(a, b),
                Some(f),
                "edge {a}->{b} not mapped to face {f}"
            );
            let g = poly.face_of_edge(b, a);
            assert!(
                g.is_some() && g != Some(f),
                "edge {b}->{a} has no other face"
            );
        }
    }
}

/// Validates a description and checks the problems reported against an
/// independent account ([`expected_problems`]). Returns the scene when
/// valid.
pub fn check_validation(desc: &SceneDesc) -> Option<Scene<Rational>> {
    check_validation_both(desc).map(|(scene, _)| scene)
}

/// [`check_validation`], returning the valid scene also on the filtered
/// kernel. An accepted scene is checked on the filtered kernel: its
/// occluders are the described vertices, planar, convex and closed
/// ([`check_polyhedron`]), no light endpoint is inside or on an occluder or
/// on a receiver, and the light segment meets no occluder; on sampled inputs
/// ([`exact_cross_check`]) the whole exact account is also empty. A rejected
/// scene's problems are the exact account's.
pub fn check_validation_both(desc: &SceneDesc) -> Option<(Scene<Rational>, Scene<Filtered>)> {
    match Scene::from_desc(desc) {
        Ok(scene) => {
            let fscene: Scene<Filtered> = scene.convert();
            check_accepted(desc, &fscene);
            if exact_cross_check(desc) {
                let expected = expected_problems(desc);
                assert!(expected.is_empty(), "scene accepted despite {expected:?}");
            }
            Some((scene, fscene))
        }
        Err(problems) => {
            for p in &problems {
                let _ = (p.to_string(), p.path());
            }
            assert!(!problems.is_empty(), "Err with no problem");
            assert_eq!(
                problems,
                expected_problems(desc),
                "validation problems differ from the independent account"
            );
            None
        }
    }
}

/// The checks of an accepted scene (see [`check_validation_both`]).
fn check_accepted(desc: &SceneDesc, scene: &Scene<Filtered>) {
    let (q1, q2) = (&scene.light.q1, &scene.light.q2);
    assert_eq!(
        scene.occluders.len(),
        desc.occluders.len(),
        "occluder count"
    );
    assert_eq!(
        scene.receivers.len(),
        desc.receivers.len(),
        "receiver count"
    );
    for (index, (o, d)) in scene.occluders.iter().zip(&desc.occluders).enumerate() {
        let poly = &o.polyhedron;
        let given: Vec<Point3<Filtered>> = d.vertices.iter().map(|v| to_kernel(&pt(v))).collect();
        assert_eq!(poly.vertices(), &given[..], "occluder {index}: vertices");
        check_polyhedron(poly);
        for q in [q1, q2] {
            let (on_or_in, _) = inside_or_on(poly, q);
            assert!(
                !on_or_in,
                "accepted: light endpoint {q:?} in or on occluder {index}"
            );
        }
        assert!(
            !segment_meets(poly, q1, q2),
            "accepted: the light meets occluder {index}"
        );
    }
    for (index, rec) in scene.receivers.iter().enumerate() {
        for q in [q1, q2] {
            let on = rec.chart.plane().side(q) == Sign::Zero
                && contains(&rec.polygon, &rec.chart.to_chart(q));
            assert!(!on, "accepted: light endpoint {q:?} on receiver {index}");
        }
    }
}

/// The problems a description should have, by an independent account on the
/// exact kernel: polyhedron errors as [`ConvexPolyhedron::new`] reports them
/// (with [`check_polyhedron`] on the accepted ones), light endpoints inside
/// or on an occluder by face sides, the light segment through an occluder by
/// [`segment_meets`], receiver errors as `validate_receiver` reports them and
/// light endpoints on a receiver polygon.
pub fn expected_problems(desc: &SceneDesc) -> Vec<SceneProblem> {
    let (q1, q2) = (pt(&desc.light.q1), pt(&desc.light.q2));
    let mut expected = Vec::new();
    for (index, o) in desc.occluders.iter().enumerate() {
        let verts: Vec<Point3<Rational>> = o.vertices.iter().map(pt).collect();
        match ConvexPolyhedron::new(verts, o.faces.clone()) {
            Err(error) => {
                let _ = error.to_string();
                expected.push(SceneProblem::Occluder {
                    index,
                    name: o.name.clone(),
                    error,
                })
            }
            Ok(poly) => {
                check_polyhedron(&poly);
                let mut light_in = false;
                for (endpoint, q) in [("q1", &q1), ("q2", &q2)] {
                    let (on_or_in, strictly) = inside_or_on(&poly, q);
                    if on_or_in {
                        light_in = true;
                        expected.push(SceneProblem::LightInOccluder {
                            endpoint,
                            what: if strictly {
                                "inside"
                            } else {
                                "on the surface of"
                            },
                            index,
                            name: o.name.clone(),
                        });
                    }
                }
                if !light_in && segment_meets(&poly, &q1, &q2) {
                    expected.push(SceneProblem::LightThroughOccluder {
                        index,
                        name: o.name.clone(),
                    });
                }
            }
        }
    }
    for (index, r) in desc.receivers.iter().enumerate() {
        match penumbra::validate_receiver(&r.name, r.vertices.iter().map(pt).collect()) {
            Err(error) => expected.push(SceneProblem::Receiver {
                index,
                name: r.name.clone(),
                error,
            }),
            Ok(rec) => {
                // a light endpoint on the closed receiver polygon
                for (endpoint, q) in [("q1", &q1), ("q2", &q2)] {
                    let on = rec.chart.plane().side(q) == Sign::Zero
                        && contains(&rec.polygon, &rec.chart.to_chart(q));
                    if on {
                        expected.push(SceneProblem::LightOnReceiver {
                            endpoint,
                            index,
                            name: r.name.clone(),
                        });
                    }
                }
            }
        }
    }
    expected
}

/// The default construction on a validated scene: no error, the per-pair
/// invariants of [`check_pair`]. Returns the pairs.
pub fn check_hull<N: Scalar>(scene: &Scene<N>) -> Vec<PairShadow<N>> {
    let hull = scene_shadows(scene, Construction::HullIntersection)
        .unwrap_or_else(|e| panic!("hull construction failed on a validated scene: {e}"));
    assert_eq!(hull.len(), scene.receivers.len() * scene.occluders.len());
    for h in &hull {
        check_pair(scene, h);
    }
    hull
}

/// The first field in which two runs' pairs differ, compared exactly (the
/// loops and chart loops, and with `detail` the unclipped construction:
/// C1' and C2' with their vertex sources, the unclipped loops).
fn pairs_differ<N: Scalar>(
    a: &[PairShadow<N>],
    b: &[PairShadow<N>],
    detail: bool,
) -> Option<String> {
    fn differ<T: PartialEq + fmt::Debug>(name: &str, x: &T, y: &T) -> Result<(), String> {
        if x == y {
            Ok(())
        } else {
            Err(format!("{name} differs:\n  {x:?}\n  {y:?}"))
        }
    }
    if a.len() != b.len() {
        return Some(format!("{} pairs vs {}", a.len(), b.len()));
    }
    let each = |x: &PairShadow<N>, y: &PairShadow<N>| -> Result<(), String> {
        differ(
            "pair order",
            &(x.receiver, x.occluder),
            &(y.receiver, y.occluder),
        )?;
        differ("case", &x.case, &y.case)?;
        differ("reason", &x.reason, &y.reason)?;
        differ("penumbra chart", &x.penumbra_chart, &y.penumbra_chart)?;
        differ("umbra chart", &x.umbra_chart, &y.umbra_chart)?;
        differ("penumbra", &x.penumbra, &y.penumbra)?;
        differ("umbra", &x.umbra, &y.umbra)?;
        if detail {
            differ("detail", &x.detail.is_some(), &y.detail.is_some())?;
            if let (Some(dx), Some(dy)) = (&x.detail, &y.detail) {
                differ("C1'", &dx.c1.points, &dy.c1.points)?;
                differ("C2'", &dx.c2.points, &dy.c2.points)?;
                differ("unclipped penumbra", &dx.penumbra, &dy.penumbra)?;
                differ("unclipped umbra", &dx.umbra, &dy.umbra)?;
            }
        }
        Ok(())
    };
    a.iter().zip(b).find_map(|(x, y)| {
        each(x, y)
            .err()
            .map(|e| format!("receiver {}, occluder {}: {e}", x.receiver, x.occluder))
    })
}

/// The exact kernel's hull and intersection construction gives exactly the
/// filtered kernel's pairs `filtered`, field by field, with the unclipped
/// detail and the C1'/C2' provenance (`verify::same_pairs`).
pub fn check_exact(scene: &Scene<Rational>, filtered: &[PairShadow<Filtered>]) {
    let c = Construction::HullIntersection;
    let exact = scene_shadows(scene, c)
        .unwrap_or_else(|e| panic!("exact hull construction failed on a validated scene: {e}"));
    let path = verify::Path::Filtered {
        construction: c,
        loops_only: false,
    };
    verify::same_pairs(verify::Path::Exact(c), path, filtered, &exact)
        .unwrap_or_else(|d| panic!("filtered kernel: {d}"));
}

/// The three constructions on a validated scene, all in the scene's kernel:
/// no error, the per-pair invariants of [`check_pair`] on the hull
/// construction, the same pairs from the hull construction asked for the
/// loops alone ([`PairOptions::loops`]), from the strings construction
/// (including the unclipped detail) and from volume tracing (the loops).
/// Returns the hull construction's pairs.
pub fn check_scene<N: Scalar>(scene: &Scene<N>) -> Vec<PairShadow<N>> {
    let hull = check_hull(scene);
    let run = |o: PairOptions, what: &str| {
        scene_shadows(scene, o)
            .unwrap_or_else(|e| panic!("{what} failed on a validated scene: {e}"))
    };
    let loops = run(
        PairOptions::loops(Construction::HullIntersection),
        "hull construction (loops only)",
    );
    if let Some(d) = pairs_differ(&hull, &loops, false) {
        panic!("hull construction vs the same with the loops only: {d}");
    }
    if let Some(p) = loops.iter().find(|p| p.detail.is_some()) {
        panic!(
            "loops only, but a detail for {}, {}",
            p.receiver, p.occluder
        );
    }
    let strings = run(Construction::Strings.into(), "strings construction");
    if let Some(d) = pairs_differ(&hull, &strings, true) {
        panic!("hull construction vs strings: {d}");
    }
    let volumes = run(Construction::Volumes.into(), "volume tracing");
    if let Some(d) = pairs_differ(&hull, &volumes, false) {
        panic!("hull construction vs volumes: {d}");
    }
    hull
}

/// Invariants of one pair.
pub fn check_pair<N: Scalar>(scene: &Scene<N>, h: &PairShadow<N>) {
    let at = format!(
        "receiver {}, occluder {}, case {:?}",
        h.receiver, h.occluder, h.case
    );
    let rec = &scene.receivers[h.receiver];
    let (q1, q2) = (&scene.light.q1, &scene.light.q2);
    let plane = rec.chart.plane();
    assert!(
        is_canonical_convex(&h.penumbra_chart),
        "{at}: penumbra not canonical: {:?}",
        h.penumbra_chart
    );
    assert!(
        is_canonical_convex(&h.umbra_chart),
        "{at}: umbra not canonical: {:?}",
        h.umbra_chart
    );
    assert!(
        region_contains(&h.penumbra_chart, &h.umbra_chart),
        "{at}: umbra not inside penumbra"
    );
    assert!(
        region_contains(&rec.polygon, &h.penumbra_chart),
        "{at}: penumbra not inside the receiver"
    );
    assert_eq!(
        h.penumbra,
        lift_canonical(rec, &h.penumbra_chart),
        "{at}: lifted penumbra"
    );
    assert_eq!(
        h.umbra,
        lift_canonical(rec, &h.umbra_chart),
        "{at}: lifted umbra"
    );
    for v in h.penumbra.iter().chain(&h.umbra) {
        assert_eq!(
            plane.side(v),
            Sign::Zero,
            "{at}: loop vertex off the receiver plane"
        );
    }
    for l in [&h.penumbra, &h.umbra] {
        if let Some(first) = l.first() {
            assert!(
                l.iter().all(|v| first.lex_cmp(v) != Ordering::Greater),
                "{at}: loop does not start at its smallest vertex"
            );
        }
    }
    let lit = |q: &Point3<N>| plane.side(q) == Sign::Positive;
    let empty = h.penumbra.is_empty() && h.umbra.is_empty();
    match h.case {
        Case::FacingAway => {
            assert!(!lit(q1) && !lit(q2), "{at}: a light endpoint is lit");
            assert!(
                empty && h.detail.is_none(),
                "{at}: loops on a facing-away pair"
            );
        }
        Case::Unsupported => {
            assert!(
                empty && h.detail.is_none() && h.reason.is_some(),
                "{at}: unsupported with loops or no reason"
            );
        }
        Case::None => assert!(empty, "{at}: none with loops"),
        Case::Point => {
            assert_eq!(q1, q2, "{at}: point case for a segment light");
            assert_eq!(h.penumbra, h.umbra, "{at}: point light umbra != penumbra");
            assert!(!h.penumbra.is_empty(), "{at}: empty point shadow");
        }
        Case::Nested | Case::Separate | Case::Crossing => {
            assert_ne!(q1, q2, "{at}: point light not labelled point");
            assert!(!h.penumbra.is_empty(), "{at}: empty penumbra");
        }
    }
    if let Some(d) = &h.detail {
        for c in [&d.c1.points, &d.c2.points] {
            assert!(
                c.len() >= 3 && is_canonical_convex_cycle(c),
                "{at}: C' not strictly convex ccw: {c:?}"
            );
        }
        assert!(
            is_canonical_convex(&d.penumbra),
            "{at}: unclipped penumbra not canonical"
        );
        assert!(
            is_canonical_convex(&d.umbra),
            "{at}: unclipped umbra not canonical"
        );
        assert!(
            region_contains(&d.penumbra, &d.c1.points),
            "{at}: C1' not in penumbra"
        );
        assert!(
            region_contains(&d.penumbra, &d.c2.points),
            "{at}: C2' not in penumbra"
        );
        assert!(
            region_contains(&d.c1.points, &d.umbra),
            "{at}: umbra not in C1'"
        );
        assert!(
            region_contains(&d.c2.points, &d.umbra),
            "{at}: umbra not in C2'"
        );
        let nested = region_contains(&d.c1.points, &d.c2.points)
            || region_contains(&d.c2.points, &d.c1.points);
        match h.case {
            Case::Nested => assert!(nested),
            Case::Separate => assert!(
                !nested && d.umbra.len() < 3,
                "{at}: separate with an umbra of area"
            ),
            Case::Crossing => assert!(
                !nested && d.umbra.len() >= 3,
                "{at}: crossing without an umbra of area"
            ),
            _ => {}
        }
    }
}

/// A strictly convex counter-clockwise cycle (any start vertex).
pub(crate) fn is_canonical_convex_cycle<N: Scalar>(c: &[Point2<N>]) -> bool {
    let n = c.len();
    (0..n).all(|i| {
        penumbra::kernel::orient2d(&c[i], &c[(i + 1) % n], &c[(i + 2) % n]) == Sign::Positive
    })
}

/// Sample points of a pair's chart, within the receiver polygon and without
/// repeats: loop vertices, edge midpoints and the vertices of C1' and C2'
/// (none for unsupported and facing-away pairs).
pub fn loop_samples<N: Scalar>(scene: &Scene<N>, pair: &PairShadow<N>) -> Vec<Point2<N>> {
    let mut samples: Vec<Point2<N>> = Vec::new();
    if matches!(pair.case, Case::Unsupported | Case::FacingAway) {
        return samples;
    }
    let rec = &scene.receivers[pair.receiver];
    let half: N = qn(1, 2);
    let mut add = |p: Point2<N>| {
        if !samples.contains(&p) && contains(&rec.polygon, &p) {
            samples.push(p);
        }
    };
    for region in [&pair.penumbra_chart, &pair.umbra_chart] {
        let n = region.len();
        for i in 0..n {
            let a = &region[i];
            add(a.clone());
            if n >= 2 {
                add(a.add(&region[(i + 1) % n]).scale(&half));
            }
        }
    }
    if let Some(d) = &pair.detail {
        for p in d.c1.points.iter().chain(&d.c2.points) {
            add(p.clone());
        }
    }
    samples
}

/// One chart point of a pair's receiver: the hidden interval is within
/// [0, 1]; with `oracle`, it matches a direct segment test and the reversed
/// light; for pairs neither unsupported nor facing away and points of the
/// receiver polygon, it agrees with the loops (closed penumbra iff something
/// is hidden, closed umbra iff everything is).
pub fn check_point<N: Scalar>(scene: &Scene<N>, pair: &PairShadow<N>, s: &Point2<N>, oracle: bool) {
    let rec = &scene.receivers[pair.receiver];
    let poly = &scene.occluders[pair.occluder].polyhedron;
    let (q1, q2) = (&scene.light.q1, &scene.light.q2);
    let compare =
        !matches!(pair.case, Case::Unsupported | Case::FacingAway) && contains(&rec.polygon, s);
    if !oracle && !compare {
        return;
    }
    let p = rec.chart.lift(s);
    let hidden = hidden_interval(poly, &p, q1, q2);
    let (zero, one) = (N::zero(), N::one());
    if let Hidden::Interval(t0, t1) = &hidden {
        assert!(
            le(&zero, t0) && le(t0, t1) && le(t1, &one),
            "hidden interval {hidden:?} of {p:?} not within 0 <= t0 <= t1 <= 1"
        );
    }
    if oracle {
        if let Err(SilhouetteError::NotOneLoop { reason }) = silhouette(poly, &p) {
            panic!("silhouette from {p:?} is not one loop: {reason}");
        }
        let at = |t: &N| q1.add(&q2.sub(q1).scale(t));
        let meets = |t: &N| segment_meets(poly, &p, &at(t));
        match &hidden {
            Hidden::Nothing => {
                for t in [qn(0, 1), qn(1, 3), qn(1, 2), qn(2, 3), qn(1, 1)] {
                    assert!(
                        !meets(&t),
                        "{p:?} sees all the light but [p, Q({t:?})] meets the occluder"
                    );
                }
            }
            Hidden::Interval(t0, t1) => {
                let mid = (t0.clone() + t1.clone()) * qn(1, 2);
                for t in [t0, t1, &mid] {
                    assert!(
                        meets(t),
                        "{p:?}: hidden {hidden:?} but [p, Q({t:?})] misses the occluder"
                    );
                }
                let d: N = qn(1, 4096);
                let outside = [
                    zero.clone(),
                    one.clone(),
                    t0.clone() - d.clone(),
                    t1.clone() + d,
                    t0.clone() * qn(1, 2),
                    (t1.clone() + one.clone()) * qn(1, 2),
                ];
                for t in outside
                    .iter()
                    .filter(|t| (le(&zero, t) && lt(*t, t0)) || (lt(t1, t) && le(*t, &one)))
                {
                    assert!(
                        !meets(t),
                        "{p:?}: hidden {hidden:?} but [p, Q({t:?})] meets the occluder"
                    );
                }
            }
        }
        let class = classify_direct(poly, &p, q1, q2);
        let expected = if hidden.is_all() {
            PointClass::Umbra
        } else if hidden == Hidden::Nothing {
            PointClass::Lit
        } else {
            PointClass::Penumbra
        };
        assert_eq!(
            class, expected,
            "{p:?}: classify_direct vs hidden {hidden:?}"
        );
        let back = hidden_interval(poly, &p, q2, q1);
        let mirrored = match &hidden {
            Hidden::Nothing => Hidden::Nothing,
            Hidden::Interval(a, b) => {
                Hidden::Interval(one.clone() - b.clone(), one.clone() - a.clone())
            }
        };
        assert_eq!(
            back, mirrored,
            "{p:?}: reversing the light does not mirror the hidden interval"
        );
    }
    if compare {
        let (in_penumbra, in_umbra) = (
            contains(&pair.penumbra_chart, s),
            contains(&pair.umbra_chart, s),
        );
        assert!(
            in_penumbra == (hidden != Hidden::Nothing) && in_umbra == hidden.is_all(),
            "case {:?}, receiver {}, occluder {}, at {p:?}: the loops say in penumbra \
             {in_penumbra}, in umbra {in_umbra}; the shadow function {hidden:?} hidden",
            pair.case,
            pair.receiver,
            pair.occluder
        );
    }
}
