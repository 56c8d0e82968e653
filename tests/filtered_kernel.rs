//! The filtered kernel against the exact kernel, through the public API only:
//! arithmetic whose intervals are ambiguous, random expressions, and the whole
//! shadow pipeline on the default scene and on near-degenerate scenes.

mod common;

use common::kernels::{assert_same, compare_scene, CONSTRUCTIONS};
use penumbra::io::number::{parse_exact_str, to_exact_string};
use penumbra::kernel::{filter_stats, reset_filter_stats, Filtered, Point3, Rational};
use penumbra::kernel::{Scalar, Sign};
use penumbra::testing::families::{Draw, Rng};
use penumbra::{
    scene_pairs, scene_shadows, take_pass_stats, Construction, ConvexPolyhedron, PairShadow, Scene,
};
use std::sync::Mutex;

/// The filter counters are per thread, but some tests read global state of
/// the process (panic hooks, timing): tests of this file run one at a time.
static SERIAL: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

fn q(s: &str) -> Rational {
    parse_exact_str(s).unwrap()
}

fn fq(s: &str) -> Filtered {
    Filtered::from_rational(&q(s))
}

fn from_f64(x: f64) -> Rational {
    Rational::from_float(x).unwrap()
}

fn next_up(x: f64) -> f64 {
    // positive finite x only
    f64::from_bits(x.to_bits() + 1)
}

fn next_down(x: f64) -> f64 {
    f64::from_bits(x.to_bits() - 1)
}

// ---------------------------------------------------------------------------
// (1) identities with ambiguous intervals

#[test]
fn identities_with_ambiguous_intervals() {
    let _g = serial();
    let third = fq("1/3");
    let zero = third.clone() * fq("3") - fq("1");
    let (lo, hi) = zero.interval();
    assert!(lo < 0.0 && hi > 0.0, "the interval alone cannot decide");
    assert_eq!(zero.sign(), Sign::Zero);
    assert_eq!(zero.to_rational(), Some(q("0")));

    let tenths = fq("1/10") + fq("2/10") - fq("3/10");
    assert_eq!(tenths.sign(), Sign::Zero);
    assert_eq!(tenths.to_f64(), 0.0);
    let float = 0.1f64 + 0.2 - 0.3;
    assert_ne!(float.sign(), Sign::Zero, "f64 gets it wrong");

    assert_eq!(fq("0.1") + fq("0.2"), fq("0.3"));
    assert_ne!(fq("0.1") + fq("0.2"), fq("0.30000000000000000001"));
    assert_eq!(
        (fq("0.1") + fq("0.2")).cmp_to(&fq("0.3")),
        std::cmp::Ordering::Equal
    );
    // differences far below one ulp of the operands
    let eps = fq("1e-40");
    let d = (fq("1/3") + eps.clone()) * fq("3") - fq("1");
    assert_eq!(d.sign(), Sign::Positive);
    assert_eq!(d.to_rational(), Some(q("3e-40")));
    let d = fq("1") - (fq("1/7") - eps) * fq("7");
    assert_eq!(d.sign(), Sign::Positive);
    // decided by the interval without evaluation
    let clear = fq("1/3") * fq("3") - fq("1/2");
    assert_eq!(clear.sign(), Sign::Positive);
    assert!(!clear.is_evaluated());
    // to_f64 agrees with the exact kernel
    for s in [
        "1/3",
        "0.1",
        "-7/22",
        "1e-300",
        "123456789012345678901234567890",
    ] {
        let x = fq(s) * fq("3") / fq("3");
        assert_eq!(x.to_f64(), q(s).to_f64(), "{s}");
    }
}

// ---------------------------------------------------------------------------
// (2) random expressions

/// The draws of the random expressions, from the families' generator.
trait Draws {
    /// Uniform in `0..n`.
    fn below(&mut self, n: u64) -> u64;
    /// Uniform in `-m..=m`.
    fn int(&mut self, m: i64) -> i64;
}

impl Draws for Rng {
    fn below(&mut self, n: u64) -> u64 {
        self.range(0, n as i64) as u64
    }
    fn int(&mut self, m: i64) -> i64 {
        self.range(-m, m + 1)
    }
}

fn random_leaf(rng: &mut Rng) -> Rational {
    match rng.below(6) {
        0 => q(&rng.int(20).to_string()),
        1 => q(&format!("{}/{}", rng.int(50), 1 + rng.below(30))),
        2 => q(&format!("{}.{}", rng.int(9), rng.below(1000))),
        3 => {
            let x = rng.int(1000) as f64 / 64.0 + 1.0 / 3.0;
            let x = match rng.below(3) {
                0 => next_up(x.abs()),
                1 => next_down(x.abs()),
                _ => x,
            };
            from_f64(x)
        }
        4 => q(&format!("{}e{}", 1 + rng.below(9), rng.int(120))),
        _ => from_f64(rng.int(1 << 20) as f64 * 2f64.powi(rng.int(60) as i32)),
    }
}

#[test]
fn random_expressions_agree_with_rationals() {
    let _g = serial();
    let mut rng = Rng::new(0x853c_49e6_748f_ea9b, "expressions");
    let mut zeros = 0;
    for round in 0..40 {
        let mut pool: Vec<(Filtered, Rational)> = (0..8)
            .map(|_| {
                let r = random_leaf(&mut rng);
                (Filtered::from_rational(&r), r)
            })
            .collect();
        for step in 0..120 {
            let i = rng.below(pool.len() as u64) as usize;
            let j = rng.below(pool.len() as u64) as usize;
            let (fa, ra) = pool[i].clone();
            let (fb, rb) = pool[j].clone();
            let (f, r) = match rng.below(9) {
                0 => (fa + fb, ra + rb),
                1 => (fa - fb, ra - rb),
                2 => (fa * fb, ra * rb),
                3 if rb != q("0") => (fa / fb, ra / rb),
                4 => (-fa, -ra),
                // cancellations: exactly zero, but not in floating point
                5 => (
                    fa.clone() * fb.clone() - fb * fa,
                    Rational::from_integer(0.into()),
                ),
                6 if rb != q("0") => (fa.clone() / fb.clone() * fb - fa, q("0")),
                7 => ((fa.clone() + fb.clone()) - fb - fa.clone() + fa, ra.clone()),
                // a constructed value against a leaf of its exact value
                _ => (fa - Filtered::from_rational(&ra), q("0")),
            };
            assert_eq!(f.sign(), r.sign(), "round {round} step {step}");
            if r == q("0") {
                zeros += 1;
            }
            for (g, s) in pool.iter().take(3) {
                assert_eq!(f.cmp_to(g), r.cmp(s));
                assert_eq!(f == *g, r == *s);
            }
            if step % 7 == 0 {
                assert_eq!(f.to_rational(), Some(r.clone()));
                assert_eq!(f.to_f64(), r.to_f64());
            }
            let (lo, hi) = f.interval();
            assert!(
                from_f64_bound(lo).is_none_or(|l| l <= r)
                    && from_f64_bound(hi).is_none_or(|h| r <= h),
                "interval [{lo:e}, {hi:e}] misses the value"
            );
            // keep magnitudes bounded: replace a random entry
            let k = rng.below(pool.len() as u64) as usize;
            if r.numer().bits() + r.denom().bits() < 2000 {
                pool[k] = (f, r);
            }
        }
    }
    assert!(zeros > 500, "{zeros}");
}

fn from_f64_bound(x: f64) -> Option<Rational> {
    Rational::from_float(x)
}

// ---------------------------------------------------------------------------
// (3) the pipeline

fn s(x: &Rational) -> String {
    format!("\"{}\"", to_exact_string(x))
}

fn pt(p: &[Rational; 3], scale: &Rational) -> String {
    format!(
        "[{},{},{}]",
        s(&(&p[0] * scale)),
        s(&(&p[1] * scale)),
        s(&(&p[2] * scale))
    )
}

const BOX_FACES: &str = "[[0,3,2,1],[4,5,6,7],[0,1,5,4],[1,2,6,5],[2,3,7,6],[3,0,4,7]]";

/// An axis-aligned box `[x0,x1] x [y0,y1] x [z0,z1]`.
fn cuboid(name: &str, lo: [Rational; 3], hi: [Rational; 3], scale: &Rational) -> String {
    let v = |i: usize, j: usize, k: usize| {
        let c = |b: usize, a: usize| if b == 0 { lo[a].clone() } else { hi[a].clone() };
        pt(&[c(i, 0), c(j, 1), c(k, 2)], scale)
    };
    let verts = [
        v(0, 0, 0),
        v(1, 0, 0),
        v(1, 1, 0),
        v(0, 1, 0),
        v(0, 0, 1),
        v(1, 0, 1),
        v(1, 1, 1),
        v(0, 1, 1),
    ];
    format!(
        r#"{{ "name": "{name}", "vertices": [{}], "faces": {BOX_FACES} }}"#,
        verts.join(",")
    )
}

#[derive(Clone)]
struct SceneSpec {
    name: String,
    q1: [Rational; 3],
    q2: [Rational; 3],
    boxes: Vec<([Rational; 3], [Rational; 3])>,
    scale: Rational,
}

fn three(a: &str, b: &str, c: &str) -> [Rational; 3] {
    [q(a), q(b), q(c)]
}

fn float3(a: f64, b: f64, c: f64) -> [Rational; 3] {
    [from_f64(a), from_f64(b), from_f64(c)]
}

impl SceneSpec {
    fn json(&self) -> String {
        let sc = &self.scale;
        let boxes: Vec<String> = self
            .boxes
            .iter()
            .enumerate()
            .map(|(i, (lo, hi))| cuboid(&format!("box{i}"), lo.clone(), hi.clone(), sc))
            .collect();
        let rec = |v: [[&str; 3]; 4], name: &str| {
            let vs: Vec<String> = v.iter().map(|[a, b, c]| pt(&three(a, b, c), sc)).collect();
            format!(r#"{{ "name": "{name}", "vertices": [{}] }}"#, vs.join(","))
        };
        let receivers = [
            rec(
                [
                    ["-10", "-10", "0"],
                    ["10", "-10", "0"],
                    ["10", "10", "0"],
                    ["-10", "10", "0"],
                ],
                "floor",
            ),
            // a wall x = 6, lit from x < 6
            rec(
                [
                    ["6", "-10", "0"],
                    ["6", "-10", "10"],
                    ["6", "10", "10"],
                    ["6", "10", "0"],
                ],
                "wall",
            ),
            // a tilted receiver z = x / 10 - 1 with decimal coefficients
            rec(
                [
                    ["-10", "-10", "-2"],
                    ["10", "-10", "0"],
                    ["10", "10", "0"],
                    ["-10", "10", "-2"],
                ],
                "ramp",
            ),
        ];
        format!(
            r#"{{ "format": "penumbra-scene/1", "light": {{ "q1": {}, "q2": {} }},
  "occluders": [{}], "receivers": [{}] }}"#,
            pt(&self.q1, sc),
            pt(&self.q2, sc),
            boxes.join(","),
            receivers.join(",")
        )
    }
}

/// Near-degenerate scenes around the unit cube `[0,1]^2 x [1,2]`.
fn degenerate_scenes() -> Vec<SceneSpec> {
    let cube = || (three("0", "0", "1"), three("1", "1", "2"));
    let (up2, down2, up1, down1) = (next_up(2.0), next_down(2.0), next_up(1.0), next_down(1.0));
    let mut base: Vec<(&str, [Rational; 3], [Rational; 3], Vec<_>)> = vec![
        // both endpoints in the plane of the top face
        (
            "light in top face plane",
            three("-1", "3", "2"),
            three("3", "3", "2"),
            vec![cube()],
        ),
        // one endpoint in the top face plane
        (
            "endpoint in top face plane",
            three("-1", "0.5", "2"),
            three("3", "0.5", "6"),
            vec![cube()],
        ),
        // light in the plane x = 1 of a side face, above the cube
        (
            "light in side face plane",
            three("1", "-2", "4"),
            three("1", "3", "4"),
            vec![cube()],
        ),
        // the light's line is the line of the edge x = 1, z = 2
        (
            "light on edge line",
            three("1", "-3", "2"),
            three("1", "-1", "2"),
            vec![cube()],
        ),
        (
            "endpoint on edge line",
            three("1", "3", "2"),
            three("4", "3", "5"),
            vec![cube()],
        ),
        // the light's line passes through the vertex (1, 1, 2)
        (
            "line through vertex",
            three("2", "2", "3"),
            three("4", "4", "5"),
            vec![cube()],
        ),
        (
            "line through vertex in face plane",
            three("2", "2", "2"),
            three("3", "3", "2"),
            vec![cube()],
        ),
        // lights parallel to the floor
        (
            "parallel to floor",
            three("-1", "0.5", "6"),
            three("3", "0.5", "6"),
            vec![cube()],
        ),
        (
            "parallel to floor, diagonal",
            three("-2", "-2", "5"),
            three("3", "3", "5"),
            vec![cube()],
        ),
        (
            "parallel to floor, above an edge",
            three("1", "-3", "4"),
            three("1", "4", "4"),
            vec![cube(), (three("2", "0", "0"), three("3", "1", "1"))],
        ),
        (
            "point light over a vertex",
            three("1", "1", "5"),
            three("1", "1", "5"),
            vec![cube()],
        ),
        // one-ulp perturbations of the degenerate positions
        (
            "light one ulp off the face plane",
            float3(-1.0, 3.0, up2),
            float3(3.0, 3.0, down2),
            vec![cube()],
        ),
        (
            "light one ulp off the edge line",
            float3(up1, -3.0, 2.0),
            float3(1.0, -1.0, down2),
            vec![cube()],
        ),
        (
            "box one ulp taller",
            three("-1", "3", "2"),
            three("3", "3", "2"),
            vec![(float3(0.0, 0.0, 1.0), float3(up1, 1.0, up2))],
        ),
        (
            "line one ulp off the vertex",
            float3(2.0, 2.0, 3.0),
            float3(4.0, 4.0, next_up(5.0)),
            vec![(float3(0.0, 0.0, down1), float3(1.0, 1.0, 2.0))],
        ),
        // decimal coordinates (no point intervals) in degenerate position
        (
            "decimal box, light in face plane",
            three("-1", "3", "2.1"),
            three("3", "3", "2.1"),
            vec![(three("0.1", "0.1", "1.1"), three("1.1", "1.1", "2.1"))],
        ),
        (
            "decimal box, line through vertex",
            three("2.1", "2.1", "3.1"),
            three("4.1", "4.1", "5.1"),
            vec![(three("0.1", "0.1", "1.1"), three("1.1", "1.1", "2.1"))],
        ),
        (
            "thirds",
            three("-1/3", "1/3", "16/3"),
            three("10/3", "1/3", "17/3"),
            vec![(three("1/3", "-1/3", "4/3"), three("4/3", "2/3", "7/3"))],
        ),
    ];
    let mut out = Vec::new();
    for (name, q1, q2, boxes) in base.drain(..) {
        for (tag, scale) in [
            ("", q("1")),
            (" x 2^100", from_f64(2f64.powi(100))),
            (" x 2^-100", from_f64(2f64.powi(-100))),
            (" x 2^400", from_f64(2f64.powi(400))),
            (" x 2^-400", from_f64(2f64.powi(-400))),
        ] {
            out.push(SceneSpec {
                name: format!("{name}{tag}"),
                q1: q1.clone(),
                q2: q2.clone(),
                boxes: boxes.clone(),
                scale,
            });
        }
    }
    out
}

#[test]
fn default_scene_matches_exact_kernel() {
    let _g = serial();
    let scene = Scene::from_json(penumbra::DEFAULT_SCENE).unwrap();
    let filtered = scene.convert::<Filtered>();
    reset_filter_stats();
    // serial, so that this thread's counters see every decision
    let f = scene_pairs(&filtered, Construction::HullIntersection, false).unwrap();
    let (by_interval, by_exact) = filter_stats();
    let e = scene_shadows(&scene, Construction::HullIntersection).unwrap();
    assert_same("default scene", Construction::HullIntersection, &f, &e);
    let share = by_interval as f64 / (by_interval + by_exact) as f64;
    println!(
        "default scene: {by_interval} signs decided by intervals, {by_exact} not ({:.1}% filtered)",
        100.0 * share
    );
    assert!(share > 0.5, "{share}");
    compare_scene("default scene", &scene);
}

#[test]
fn degenerate_scenes_match_exact_kernel() {
    let _g = serial();
    let mut valid = 0;
    let mut cases = std::collections::BTreeMap::new();
    reset_filter_stats();
    for spec in degenerate_scenes() {
        let json = spec.json();
        let scene = match Scene::from_json(&json) {
            Ok(s) => s,
            Err(e) => panic!("{}: invalid scene: {e:?}", spec.name),
        };
        valid += 1;
        for c in compare_scene(&spec.name, &scene) {
            *cases.entry(c).or_insert(0) += 1;
        }
    }
    let (by_interval, by_exact) = filter_stats();
    println!("degenerate scenes: {valid}, cases {cases:?}");
    println!("degenerate scenes: {by_interval} signs decided by intervals, {by_exact} not");
    assert!(valid >= 50);
    assert!(cases.len() >= 4, "{cases:?}");
}

/// The filtered kernel computes scenes far from unit scale on a copy scaled
/// by a power of two (`Scene::unit_scaled`), relying on shadows commuting
/// with scaling. Checked here in the exact kernel, independently of that
/// code: the shadows of every degenerate scene built at 2^400 and 2^-400 are
/// those of the same scene built at scale 1, times the factor.
#[test]
fn exact_shadows_commute_with_power_of_two_scaling() {
    let _g = serial();
    let mut compared = 0;
    for spec in degenerate_scenes()
        .into_iter()
        .filter(|s| s.scale == q("1"))
    {
        let base = Scene::from_json(&spec.json()).unwrap();
        for k in [400, -400] {
            let f = from_f64(2f64.powi(k));
            let scaled = Scene::from_json(
                &SceneSpec {
                    scale: f.clone(),
                    ..spec.clone()
                }
                .json(),
            )
            .unwrap();
            // the scaled scene is far from unit scale, the base is not
            assert!(scaled.unit_scaled().is_some() && base.unit_scaled().is_none());
            for c in CONSTRUCTIONS {
                let (Ok(a), Ok(b)) = (scene_shadows(&base, c), scene_shadows(&scaled, c)) else {
                    continue;
                };
                for (pa, pb) in a.iter().zip(&b) {
                    let times = |v: &[Point3<Rational>]| -> Vec<Point3<Rational>> {
                        v.iter()
                            .map(|p| Point3::new(&p.x * &f, &p.y * &f, &p.z * &f))
                            .collect()
                    };
                    let w = format!("{} x 2^{k} ({c:?})", spec.name);
                    assert_eq!(pa.case, pb.case, "{w}");
                    assert_eq!(times(&pa.penumbra), pb.penumbra, "{w}: penumbra");
                    assert_eq!(times(&pa.umbra), pb.umbra, "{w}: umbra");
                    compared += 1;
                }
            }
        }
    }
    assert!(compared > 100, "{compared}");
}

/// Numbers of the pairs: `(deferred and not yet computed, not evaluated, all)`.
fn evaluated_counts(pairs: &[PairShadow<Filtered>]) -> (usize, usize, usize) {
    let (mut deferred, mut lazy, mut all) = (0, 0, 0);
    for p in pairs {
        p.map(|v| {
            all += 1;
            if !v.is_evaluated() {
                lazy += 1;
                if v.is_deferred() {
                    deferred += 1;
                }
            }
            v.clone()
        });
    }
    (deferred, lazy, all)
}

/// The scene with every occluder sheared by a fixed exact linear map of
/// positive determinant (faces stay planar and outward; coordinates stop
/// being shared, so the filtered kernel's first pass applies).
fn sheared(scene: &Scene<Rational>) -> Scene<Rational> {
    let m = [
        [q("1"), q("1/7"), q("1/5")],
        [q("1/3"), q("1"), q("1/11")],
        [q("1/13"), q("1/17"), q("1")],
    ];
    let mut out = scene.clone();
    for o in &mut out.occluders {
        let vertices = o
            .polyhedron
            .vertices()
            .iter()
            .map(|v| {
                let row = |r: &[Rational; 3]| &r[0] * &v.x + &r[1] * &v.y + &r[2] * &v.z;
                Point3::new(row(&m[0]), row(&m[1]), row(&m[2]))
            })
            .collect();
        let faces = o
            .polyhedron
            .faces()
            .iter()
            .map(|f| f.vertices.to_vec())
            .collect();
        o.polyhedron = ConvexPolyhedron::new(vertices, faces).expect("a sheared box is valid");
    }
    out
}

/// The filtered kernel's two passes (src/two_pass.rs): pairs whose interval
/// pass was certified come back with exact values deferred, the others are
/// redone at once; both agree with the exact kernel, and deferred values are
/// computed only when asked for.
#[test]
fn two_passes_defer_exact_values_and_redo_uncertain_pairs() {
    let _g = serial();
    let (mut certified, mut redone, mut deferred_before) = (0, 0, 0);
    let default = Scene::from_json(penumbra::DEFAULT_SCENE).unwrap();
    let mut scenes = vec![("default".to_string(), sheared(&default))];
    for spec in degenerate_scenes() {
        let scene = Scene::from_json(&spec.json()).unwrap();
        scenes.push((format!("{} (sheared)", spec.name), sheared(&scene)));
    }
    for (name, scene) in &scenes {
        let filtered = scene.convert::<Filtered>();
        for c in CONSTRUCTIONS {
            take_pass_stats();
            let f = scene_pairs(&filtered, c, false);
            let (yes, no) = take_pass_stats();
            certified += yes;
            redone += no;
            let e = scene_pairs(scene, c, false);
            match (f, e) {
                (Ok(f), Ok(e)) => {
                    deferred_before += evaluated_counts(&f).0;
                    assert_same(&format!("{name} ({c:?})"), c, &f, &e);
                    let (_, lazy_after, all) = evaluated_counts(&f);
                    assert_eq!(
                        lazy_after, 0,
                        "{name}: {all} numbers compared, some not evaluated"
                    );
                }
                (Err(fe), Err(ee)) => assert_eq!(fe, ee, "{name} ({c:?})"),
                (f, e) => panic!("{name} ({c:?}): {:?} vs {:?}", f.is_ok(), e.is_ok()),
            }
        }
    }
    println!("two passes: {certified} pairs certified, {redone} redone, {deferred_before} numbers deferred");
    assert!(
        certified > 0 && redone > 0,
        "{certified} certified, {redone} redone"
    );
    assert!(deferred_before > 0);
}

/// The streamed run (`scene_shadows_each`, as the `shadow` command writes
/// its output) hands over the pairs of `scene_shadows`, in its order and
/// with the same values, whatever the chunk size; with one receiver the
/// occluders run in blocks on copies of their geometry, so the occluder
/// indices are renumbered back. The text written chunk by chunk is the
/// document `shadows_text` writes from all the pairs at once, and so is
/// the text of the pairs' texts made as they are computed
/// (`scene_shadows_mapped`, the `shadow` command's way).
#[test]
fn streamed_chunks_are_the_whole_run() {
    use penumbra::io::output::{pair_text, shadows_text, ShadowsWriter};
    use penumbra::testing::families::{boxes_scene, hulls_scene, sample, Family};
    let _g = serial();
    let mut scenes: Vec<(String, Scene<Rational>)> = Vec::new();
    for f in [
        "random",
        "edge-line",
        "through-vertex",
        "nested",
        "coplanar-faces",
    ] {
        let family = Family::from_name(f).unwrap();
        for g in sample(family, 3, 11) {
            if let Ok(s) = Scene::from_desc(&g.desc) {
                scenes.push((f.to_string(), s));
            }
        }
    }
    for seed in 0..3 {
        scenes.push((
            format!("boxes {seed}"),
            Scene::from_desc(&boxes_scene(7, seed)).unwrap(),
        ));
        scenes.push((
            format!("hulls {seed}"),
            Scene::from_desc(&hulls_scene(5, seed)).unwrap(),
        ));
    }
    scenes.push((
        "default".into(),
        Scene::from_json(penumbra::DEFAULT_SCENE).unwrap(),
    ));
    for spec in degenerate_scenes() {
        scenes.push((
            spec.name.to_string(),
            Scene::from_json(&spec.json()).unwrap(),
        ));
    }
    fn check<N: Scalar>(name: &str, scene: &Scene<N>, blocks: &mut usize) {
        let whole = scene_shadows(scene, Construction::HullIntersection);
        let whole_text = whole.as_ref().ok().map(|p| shadows_text(scene, p, N::NAME));
        for chunk in [1, 2, 3, 1000] {
            let mut streamed = Vec::new();
            let mut writer = ShadowsWriter::begin(Vec::new(), N::NAME).unwrap();
            let mut sizes = Vec::new();
            let run = penumbra::scene_shadows_each(
                scene,
                Construction::HullIntersection,
                chunk,
                |pairs| {
                    sizes.push(pairs.len());
                    writer.pairs(scene, &pairs).unwrap();
                    streamed.extend(pairs);
                    Ok::<(), penumbra::ShadowError>(())
                },
            );
            match (&whole, run) {
                (Ok(whole), Ok(())) => {
                    assert!(sizes.iter().all(|&n| n <= chunk), "{name}: {sizes:?}");
                    if scene.receivers.len() == 1 && scene.occluders.len() > chunk {
                        *blocks += 1;
                    }
                    let key = |p: &PairShadow<N>| (p.receiver, p.occluder);
                    assert_eq!(
                        streamed.iter().map(key).collect::<Vec<_>>(),
                        whole.iter().map(key).collect::<Vec<_>>(),
                        "{name} ({}, chunk {chunk})",
                        N::NAME
                    );
                    let text = String::from_utf8(writer.finish().unwrap()).unwrap();
                    assert_eq!(
                        Some(&text),
                        whole_text.as_ref(),
                        "{name} ({}, chunk {chunk})",
                        N::NAME
                    );
                }
                (Err(a), Err(b)) => assert_eq!(*a, b, "{name} ({}, chunk {chunk})", N::NAME),
                (a, b) => panic!("{name} chunk {chunk}: {:?} vs {:?}", a.is_ok(), b.is_ok()),
            }
            // the texts made on the pairs' own threads, as `shadow` writes
            let mut writer = ShadowsWriter::begin(Vec::new(), N::NAME).unwrap();
            let mapped = penumbra::scene_shadows_mapped(
                scene,
                Construction::HullIntersection,
                chunk,
                |p| pair_text(scene, &p),
                |texts| {
                    assert!(texts.len() <= chunk, "{name}: {} texts", texts.len());
                    writer.texts(&texts).unwrap();
                    Ok::<(), penumbra::ShadowError>(())
                },
            );
            match (&whole, mapped) {
                (Ok(_), Ok(())) => {
                    let text = String::from_utf8(writer.finish().unwrap()).unwrap();
                    assert_eq!(
                        Some(&text),
                        whole_text.as_ref(),
                        "{name} mapped, chunk {chunk}"
                    );
                }
                (Err(a), Err(b)) => assert_eq!(*a, b, "{name} mapped, chunk {chunk}"),
                (a, b) => panic!("{name} mapped {chunk}: {:?} vs {:?}", a.is_ok(), b.is_ok()),
            }
        }
    }
    let mut blocks = 0;
    for (name, scene) in &scenes {
        check(name, scene, &mut blocks);
        check(name, &scene.convert::<Filtered>(), &mut blocks);
        check(name, &scene.convert::<f64>(), &mut blocks);
    }
    assert!(blocks > 10, "{blocks} runs in blocks of occluders");
}
