//! The combined regions (issue 20): checked against the per-pair loops (one
//! occluder; disjoint penumbrae), against the per-point definition (point
//! location on random points and on points of the arcs), and on the
//! four-component example.

use num_bigint::BigInt;
use penumbra::kernel::{Filtered, Point2, Point3, Rational};
use penumbra::model::contains;
use penumbra::regions::{class_at, closure_class, scene_regions, Location, ReceiverRegions};
use penumbra::shadow::{back_interval, PointClass};
use penumbra::{Construction, PairOptions, Scene};

fn scene_of(text: &str) -> Scene<Rational> {
    let desc = penumbra::io::scene::parse_scene(text).expect("parse");
    Scene::from_desc(&desc).expect("valid")
}

fn q(n: i64, d: i64) -> Rational {
    Rational::new(BigInt::from(n), BigInt::from(d))
}

/// A box occluder (axis-aligned) as scene JSON.
fn cuboid(name: &str, lo: [&str; 3], hi: [&str; 3]) -> String {
    let v = |x: &str, y: &str, z: &str| format!("[\"{x}\",\"{y}\",\"{z}\"]");
    let verts = [
        v(lo[0], lo[1], lo[2]),
        v(hi[0], lo[1], lo[2]),
        v(hi[0], hi[1], lo[2]),
        v(lo[0], hi[1], lo[2]),
        v(lo[0], lo[1], hi[2]),
        v(hi[0], lo[1], hi[2]),
        v(hi[0], hi[1], hi[2]),
        v(lo[0], hi[1], hi[2]),
    ];
    format!(
        "{{\"name\": \"{name}\", \"vertices\": [{}], \"faces\": [[0,3,2,1],[4,5,6,7],[0,1,5,4],[1,2,6,5],[2,3,7,6],[3,0,4,7]]}}",
        verts.join(",")
    )
}

fn floor_scene(occluders: &[String], light: ([&str; 3], [&str; 3])) -> String {
    let p = |a: [&str; 3]| format!("[\"{}\",\"{}\",\"{}\"]", a[0], a[1], a[2]);
    format!(
        "{{\"format\": \"penumbra-scene/1\", \"light\": {{\"q1\": {}, \"q2\": {}}}, \"occluders\": [{}], \"receivers\": [{{\"name\": \"floor\", \"vertices\": [[\"-3\",\"-3\",\"0\"],[\"3\",\"-3\",\"0\"],[\"3\",\"3\",\"0\"],[\"-3\",\"3\",\"0\"]]}}]}}",
        p(light.0),
        p(light.1),
        occluders.join(",")
    )
}

/// The per-point class as `penumbra classify` computes it.
fn reference_class(scene: &Scene<Rational>, ri: usize, p: &Point3<Rational>) -> PointClass {
    let fast = scene.convert::<Filtered>();
    let polys: Vec<_> = fast.occluders.iter().map(|o| &o.polyhedron).collect();
    let back = back_interval(
        scene.receivers[ri].chart.plane(),
        &scene.light.q1,
        &scene.light.q2,
    );
    class_at(&polys, &fast.light.q1, &fast.light.q2, &back, p)
}

/// Twice the signed area of a polygon (exact).
fn area2(poly: &[Point2<Rational>]) -> Rational {
    let mut s = q(0, 1);
    for i in 0..poly.len() {
        let (a, b) = (&poly[i], &poly[(i + 1) % poly.len()]);
        s += &a.x * &b.y - &b.x * &a.y;
    }
    s
}

fn f(x: &Rational) -> f64 {
    penumbra::io::number::nearest_f64(x)
}

fn contains_f(iv: (f64, f64), v: f64) -> bool {
    iv.0 <= v && v <= iv.1
}

/// The certified area interval of class `c`, widened by `tol`, holds `want`.
fn assert_area_near(r: &ReceiverRegions, c: PointClass, want: f64, tol: f64) {
    let a = class_area(r, c);
    assert!(
        contains_f((a.0 - tol, a.1 + tol), want),
        "{c:?}: {a:?} vs {want}"
    );
}

/// Every component's certified area has a relative width of at most 1e-12.
fn assert_tight_areas(r: &ReceiverRegions) {
    for c in &r.components {
        let (lo, hi) = (c.area.lo, c.area.hi);
        assert!(lo > 0.0 && lo <= hi, "{:?}", c.area);
        assert!(
            hi - lo <= 1e-12 * lo,
            "{:?} component of {} cells: relative width {:e}",
            c.class,
            c.cells,
            (hi - lo) / lo
        );
    }
}

fn class_area(r: &ReceiverRegions, c: PointClass) -> (f64, f64) {
    r.of_class(c)
        .fold((0.0, 0.0), |a, k| (a.0 + k.area.lo, a.1 + k.area.hi))
}

/// Small splitmix for the random points.
struct Mix(u64);
impl Mix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e3779b97f4a7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        z ^ (z >> 31)
    }
    /// A rational in [lo, hi] with denominator 2^20.
    fn rat(&mut self, lo: i64, hi: i64) -> Rational {
        let n = (self.next() % (((hi - lo) as u64) << 20)) as i64;
        q(lo, 1) + q(n, 1 << 20)
    }
}

/// Locate agrees with the per-point definition on `n` random points of
/// receiver `ri` (exactly: a boundary point's closed class is the darkest
/// of the adjacent classes).
fn check_locate(
    scene: &Scene<Rational>,
    r: &ReceiverRegions,
    n: usize,
    seed: u64,
) -> (usize, usize) {
    let rec = &scene.receivers[r.receiver];
    let mut rng = Mix(seed);
    let (mut lo, mut hi) = (rec.polygon[0].clone(), rec.polygon[0].clone());
    for p in &rec.polygon {
        if p.x < lo.x {
            lo.x = p.x.clone();
        }
        if p.y < lo.y {
            lo.y = p.y.clone();
        }
        if p.x > hi.x {
            hi.x = p.x.clone();
        }
        if p.y > hi.y {
            hi.y = p.y.clone();
        }
    }
    let (x0, x1) = (f(&lo.x).floor() as i64, f(&hi.x).ceil() as i64);
    let (y0, y1) = (f(&lo.y).floor() as i64, f(&hi.y).ceil() as i64);
    let mut checked = 0;
    let mut umbra = 0;
    for _ in 0..n {
        let c = Point2::new(rng.rat(x0, x1), rng.rat(y0, y1));
        let loc = r.locate(&c);
        if !contains(&rec.polygon, &c) {
            assert_eq!(loc, Location::Off);
            continue;
        }
        let p = rec.chart.lift(&c);
        let want = reference_class(scene, r.receiver, &p);
        assert_located(loc, &c, want);
        checked += 1;
        umbra += usize::from(want == PointClass::Umbra);
    }
    assert!(checked > n / 4);
    (checked, umbra)
}

/// One occluder: the regions are the pair's loops. The umbra is one
/// component whose certified area holds the umbra loop's exact area; the
/// penumbra one component (a ring) with the difference of the loops'
/// areas; the lit part the rest of the floor.
///
/// With the light along the x axis the penumbra is two strips (left and
/// right of the umbra, whose sides along x are sharp); with a diagonal
/// light it is one ring.
#[test]
fn one_occluder_regions_are_the_pair_loops() {
    one_occluder((["-0.25", "0", "3"], ["0.25", "0", "3"]), 2);
    one_occluder((["-0.25", "-0.2", "3"], ["0.25", "0.2", "3"]), 1);
}

fn one_occluder(light: ([&str; 3], [&str; 3]), penumbra_components: usize) {
    let text = floor_scene(
        &[cuboid("box", ["-0.5", "-0.5", "1"], ["0.5", "0.5", "1.25"])],
        light,
    );
    let scene = scene_of(&text);
    let regions = scene_regions(&scene, None).expect("regions");
    let r = &regions[0];
    let pairs = penumbra::scene_shadows(&scene, PairOptions::loops(Construction::default()))
        .expect("pairs");
    let pair = &pairs[0];
    let umbra = f(&area2(&pair.umbra_chart)) / 2.0;
    let pen = f(&area2(&pair.penumbra_chart)) / 2.0;
    assert!(umbra > 0.0 && pen > umbra);
    assert_eq!(r.of_class(PointClass::Umbra).count(), 1);
    assert_eq!(
        r.of_class(PointClass::Penumbra).count(),
        penumbra_components
    );
    assert_eq!(r.of_class(PointClass::Lit).count(), 1);
    // the loops' exact areas, rounded to binary64 (and the differences):
    // within a few ulps
    assert_tight_areas(r);
    let tol = 1e-14;
    assert_area_near(r, PointClass::Umbra, umbra, tol * umbra);
    assert_area_near(r, PointClass::Penumbra, pen - umbra, tol * pen);
    assert_area_near(r, PointClass::Lit, 36.0 - pen, tol * 36.0);
    // every point: the loops' containment decides the class
    let mut rng = Mix(7);
    for _ in 0..300 {
        let c = Point2::new(rng.rat(-3, 3), rng.rat(-3, 3));
        let want = if contains(&pair.umbra_chart, &c) {
            PointClass::Umbra
        } else if contains(&pair.penumbra_chart, &c) {
            PointClass::Penumbra
        } else {
            PointClass::Lit
        };
        assert_located(r.locate(&c), &c, want);
    }
    check_locate(&scene, r, 300, 11);
}

/// Two occluders whose penumbrae are disjoint: the regions are the two
/// pairs' loops (areas of the umbrae and penumbrae, component counts).
#[test]
fn disjoint_penumbrae_are_the_two_pairs_loops() {
    let text = floor_scene(
        &[
            cuboid("a", ["-2", "-1", "1"], ["-1.5", "-0.25", "1.5"]),
            cuboid("b", ["1", "0.5", "0.5"], ["1.75", "1", "0.75"]),
        ],
        (["-0.25", "-0.2", "3"], ["0.25", "0.2", "3"]),
    );
    let scene = scene_of(&text);
    let regions = scene_regions(&scene, None).expect("regions");
    let r = &regions[0];
    let pairs = penumbra::scene_shadows(&scene, PairOptions::loops(Construction::default()))
        .expect("pairs");
    let (mut umbra, mut pen) = (0.0, 0.0);
    for p in &pairs {
        umbra += f(&area2(&p.umbra_chart)) / 2.0;
        pen += f(&area2(&p.penumbra_chart)) / 2.0;
    }
    assert_eq!(r.of_class(PointClass::Umbra).count(), 2);
    assert_eq!(r.of_class(PointClass::Penumbra).count(), 2);
    assert_eq!(r.of_class(PointClass::Lit).count(), 1);
    assert_tight_areas(r);
    let tol = 1e-14;
    assert_area_near(r, PointClass::Umbra, umbra, tol * pen);
    assert_area_near(r, PointClass::Penumbra, pen - umbra, tol * pen);
    let mut rng = Mix(5);
    for _ in 0..300 {
        let c = Point2::new(rng.rat(-3, 3), rng.rat(-3, 3));
        let mut want = PointClass::Lit;
        for p in &pairs {
            if contains(&p.umbra_chart, &c) {
                want = PointClass::Umbra;
            } else if contains(&p.penumbra_chart, &c) && want == PointClass::Lit {
                want = PointClass::Penumbra;
            }
        }
        assert_located(r.locate(&c), &c, want);
    }
}

/// The multi-occluder boxes family (src/testing/families.rs): point
/// location agrees with the per-point definition on random points, on
/// rational points of the boundary segments, and next to the boundary.
#[test]
fn locate_agrees_with_classify_on_box_scenes() {
    for seed in 1..=2u64 {
        let desc = penumbra::testing::families::boxes_scene(3, seed);
        let scene = Scene::from_desc(&desc).expect("valid");
        let t = std::time::Instant::now();
        // the two tiles (the 2000 x 2000 floor takes minutes in a debug build)
        let mut regions = Vec::new();
        for ri in [1, 2] {
            regions.extend(scene_regions(&scene, Some(ri)).expect("regions"));
        }
        eprintln!("seed {seed}: {:?}", t.elapsed());
        for r in &regions {
            eprintln!(
                "  {}: {} curves, {} cells, {} components ({} umbra)",
                scene.receivers[r.receiver].name,
                r.curves.len(),
                r.cells.len(),
                r.components.len(),
                r.of_class(PointClass::Umbra).count()
            );
            assert_tight_areas(r);
            check_locate(&scene, r, 100, seed);
            check_boundary_points(&scene, r, 2);
        }
    }
}

/// Points on and next to the boundary pieces: for each piece, its
/// midpoint abscissa rounded to a rational; on a segment the exact point of
/// the segment, on a conic arc the points rounded below and above; and
/// points 2^-40 away on both sides.
fn check_boundary_points(scene: &Scene<Rational>, r: &ReceiverRegions, per_piece: usize) {
    let rec = &scene.receivers[r.receiver];
    for piece in r.pieces.iter().take(120) {
        let (a, b) = (piece.x0.bounds(60).0, piece.x1.bounds(60).1);
        for k in 1..=per_piece {
            let x = &a + (&b - &a) * q(k as i64, per_piece as i64 + 1);
            let curve = &r.curves[piece.branch.curve];
            let Some(y) = curve.branch_at(piece.branch.sign, &x) else {
                continue;
            };
            let mut ys = vec![];
            if let Some(y) = y.as_rational() {
                ys.push(y.clone());
            }
            let (lo, hi) = y.bounds(70);
            let eps = q(1, 1 << 40);
            // and about an ulp (2^-52 relative to a unit coordinate) away
            let ulp = q(1, 1 << 52);
            ys.extend([
                lo.clone(),
                hi.clone(),
                &lo - &eps,
                &hi + &eps,
                &lo - &ulp,
                &hi + &ulp,
            ]);
            for y in ys {
                // back to the chart: u = x - k y
                let c = Point2::new(&x - &r.shear * &y, y);
                let loc = r.locate(&c);
                if !contains(&rec.polygon, &c) {
                    continue;
                }
                let want = reference_class(scene, r.receiver, &rec.chart.lift(&c));
                assert_located(loc, &c, want);
            }
        }
    }
}

#[test]
#[ignore]
/// Writes scenes of the multi-occluder families to the temporary directory
/// (for checks of the binary: `cargo test --test regions dump -- --ignored`).
fn dump_family_scenes() {
    let dir = std::env::temp_dir();
    for seed in 1..=4u64 {
        let desc = penumbra::testing::families::boxes_scene(3, seed);
        let text = penumbra::io::pretty::to_pretty(&desc.to_json());
        std::fs::write(dir.join(format!("boxes-{seed}.json")), text).unwrap();
        let desc = penumbra::testing::families::hulls_scene(2, seed);
        let text = penumbra::io::pretty::to_pretty(&desc.to_json());
        std::fs::write(dir.join(format!("hulls-{seed}.json")), text).unwrap();
    }
    // the bench's regions series (seed 1): k boxes
    for k in [1, 2, 3, 4, 6, 8] {
        let desc = penumbra::testing::families::boxes_scene(k, 1);
        let text = penumbra::io::pretty::to_pretty(&desc.to_json());
        std::fs::write(dir.join(format!("boxes-k{k}.json")), text).unwrap();
    }
}

/// examples/scenes/two-blades.json: a segment light and two thin triangular
/// prisms whose combined umbra on the floor has four connected components
/// (Demouth, Devillers, Everett, Glisse, Lazard and Seidel, "Between umbra
/// and penumbra", SoCG 2007, show that this can happen; docs/regions.md
/// derives this configuration). The program counts the components, and
/// each component's sample point is umbra by the per-point definition;
/// point location agrees with it on random points.
#[test]
fn two_blades_cast_four_umbra_components() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/scenes/two-blades.json"
    ))
    .expect("example scene");
    let scene = scene_of(&text);
    let regions = scene_regions(&scene, None).expect("regions");
    let r = &regions[0];
    let umbra: Vec<_> = r.of_class(PointClass::Umbra).collect();
    assert_eq!(umbra.len(), 4, "umbra components");
    for c in &umbra {
        assert_eq!(reference_class(&scene, 0, &c.sample), PointClass::Umbra);
        assert!(c.area.lo > 0.0);
    }
    // no component is the receiver's whole area twice: the areas add up
    let total: (f64, f64) = r
        .components
        .iter()
        .fold((0.0, 0.0), |a, k| (a.0 + k.area.lo, a.1 + k.area.hi));
    let floor = f(&area2(&scene.receivers[0].polygon)) / 2.0;
    let tol = 1e-14 * floor; // the binary64 sums of the bounds
    assert!(
        total.0 - tol <= floor && floor <= total.1 + tol,
        "{total:?} vs {floor}"
    );
    // the certified widths (the conic components' were about 1e-10 with
    // the binary64 closed form)
    assert_tight_areas(r);
    assert!(umbra
        .iter()
        .all(|c| c.area.hi - c.area.lo <= 1e-12 * c.area.lo));
    // Monte Carlo: the points are uniform on the floor (its bounding box is
    // the floor), so the umbra fraction estimates the umbra's share of the
    // area; the certified areas must agree within 4 standard deviations.
    let (n, hits) = check_locate(&scene, r, 400, 3);
    let p_hat = hits as f64 / n as f64;
    let share = umbra.iter().map(|c| c.area.mid()).sum::<f64>() / floor;
    let sigma = (share * (1.0 - share) / n as f64).sqrt();
    assert!(
        (p_hat - share).abs() <= 4.0 * sigma + 1e-12,
        "{p_hat} vs {share} (sigma {sigma})"
    );
}

/// A rectangle of the chart `[x0, x1] x [y0, y1]` (integers over 64).
type Window = (i64, i64, i64, i64);

/// Locate agrees with the per-point definition on `n` random points of the
/// window (in 64ths of a chart unit); returns (points inside the receiver,
/// umbra points among them).
fn check_locate_window(
    scene: &Scene<Rational>,
    r: &ReceiverRegions,
    n: usize,
    seed: u64,
    w: Window,
) -> (usize, usize) {
    let rec = &scene.receivers[r.receiver];
    let mut rng = Mix(seed);
    let (mut checked, mut umbra) = (0, 0);
    for _ in 0..n {
        let c = Point2::new(rng.rat(w.0, w.1) * q(1, 64), rng.rat(w.2, w.3) * q(1, 64));
        let loc = r.locate(&c);
        if !contains(&rec.polygon, &c) {
            assert_eq!(loc, Location::Off);
            continue;
        }
        let want = reference_class(scene, r.receiver, &rec.chart.lift(&c));
        assert_located(loc, &c, want);
        checked += 1;
        umbra += usize::from(want == PointClass::Umbra);
    }
    (checked, umbra)
}

/// The ends where two boundary pieces on two different conics meet, each
/// as (the abscissa, the two branches).
fn conic_conic_corners(
    r: &ReceiverRegions,
) -> Vec<(
    penumbra::regions::algebraic::Real,
    penumbra::regions::curves::Branch,
    penumbra::regions::curves::Branch,
)> {
    let mut out = Vec::new();
    let conic = |p: &penumbra::regions::Piece| !r.curves[p.branch.curve].is_line();
    for (i, a) in r.pieces.iter().enumerate() {
        for b in &r.pieces[i + 1..] {
            if !conic(a) || !conic(b) || a.branch.curve == b.branch.curve {
                continue;
            }
            for xa in [&a.x0, &a.x1] {
                for xb in [&b.x0, &b.x1] {
                    if xa.cmp_exact(xb) == std::cmp::Ordering::Equal {
                        out.push((xa.clone(), a.branch, b.branch));
                    }
                }
            }
        }
    }
    out
}

/// Points on and next to two conic arcs where they meet: at rational
/// abscissas just left and right of the meet (its isolating bounds, and
/// 2^-40 and 2^-52 beyond them), each arc's ordinate rounded below and
/// above, and 2^-40 and 2^-52 beyond. Locate must agree with the per-point
/// definition at all of them (a boundary point's class is the darkest
/// adjacent one). Returns how many points were checked.
fn check_corner_points(scene: &Scene<Rational>, r: &ReceiverRegions) -> usize {
    let rec = &scene.receivers[r.receiver];
    let mut n = 0;
    for (x, b1, b2) in conic_conic_corners(r).iter().take(40) {
        let (lo, hi) = x.bounds(70);
        let (e40, e52) = (q(1, 1 << 40), q(1, 1 << 52));
        for xr in [
            &lo - &e40,
            &lo - &e52,
            lo.clone(),
            hi.clone(),
            &hi + &e52,
            &hi + &e40,
        ] {
            for b in [b1, b2] {
                let Some(y) = r.curves[b.curve].branch_at(b.sign, &xr) else {
                    continue;
                };
                let (ylo, yhi) = y.bounds(70);
                for yr in [
                    &ylo - &e40,
                    &ylo - &e52,
                    ylo.clone(),
                    yhi.clone(),
                    &yhi + &e52,
                    &yhi + &e40,
                ] {
                    let c = Point2::new(&xr - &r.shear * &yr, yr);
                    if !contains(&rec.polygon, &c) {
                        continue;
                    }
                    let want = reference_class(scene, r.receiver, &rec.chart.lift(&c));
                    assert_located(r.locate(&c), &c, want);
                    n += 1;
                }
            }
        }
    }
    n
}

/// The index of the receiver named `name`.
fn receiver_index(scene: &Scene<Rational>, name: &str) -> usize {
    scene
        .receivers
        .iter()
        .position(|r| r.name == name)
        .unwrap_or_else(|| panic!("no receiver {name}"))
}

fn example_scene(name: &str) -> Scene<Rational> {
    let path = format!("{}/examples/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
    scene_of(&std::fs::read_to_string(path).expect("example scene"))
}

/// examples/scenes/three-blades.json: three thin tilted triangles, each
/// hiding about a third of the light from the middle of the floor, so the
/// combined umbra is where b_0 >= a_1 and b_1 >= a_2 (conics) together
/// with a_0 <= 0 and b_2 >= 1: its boundary has corners where two conics
/// cross, at abscissas of degree three or four (not a + b sqrt d). Point
/// location agrees with the per-point definition on random points around
/// the shadows, on the boundary pieces, and on and next to both arcs at
/// every conic-conic corner; the certified umbra area agrees with the
/// Monte Carlo fraction of the per-point definition.
#[test]
fn three_blades_conic_conic_corners_agree_with_classify() {
    let scene = example_scene("three-blades");
    let regions = scene_regions(&scene, None).expect("regions");
    let r = &regions[0];
    let (meets, high) = r.conic_meets();
    assert!(
        meets > 0 && high > 0,
        "conic meets {meets}, of degree > 2: {high}"
    );
    let corners = conic_conic_corners(r);
    assert!(
        corners.iter().any(|(x, _, _)| x.as_quad().is_none()),
        "a corner of degree three or four"
    );
    for c in r.of_class(PointClass::Umbra) {
        assert_eq!(reference_class(&scene, 0, &c.sample), PointClass::Umbra);
    }
    assert_tight_areas(r);
    let checked = check_corner_points(&scene, r);
    assert!(checked >= 100, "{checked} corner points");
    check_boundary_points(&scene, r, 2);
    // the shadows lie in [-1, 1] x [-3.5, 3.5]; the umbra inside it
    let w: Window = (-64, 64, -224, 224);
    let (n, hits) = check_locate_window(&scene, r, 1500, 9, w);
    let umbra: f64 = r.of_class(PointClass::Umbra).map(|c| c.area.mid()).sum();
    let share = umbra / (2.0 * 7.0);
    let p_hat = hits as f64 / n as f64;
    let sigma = (share * (1.0 - share) / n as f64).sqrt();
    assert!(
        (p_hat - share).abs() <= 4.0 * sigma + 1e-12,
        "{p_hat} vs {share} (sigma {sigma})"
    );
}

/// examples/scenes/desk.json (six boxes, three of them active together
/// under the desk top's edge, which the first version reported as
/// unsupported): the regions answer, the areas add up to each
/// receiver's, and point location agrees with the per-point definition on
/// random points of the desk's shadow and on and next to the boundary.
#[test]
fn desk_regions_agree_with_classify() {
    let scene = example_scene("desk");
    let regions = scene_regions(&scene, None).expect("regions");
    for r in &regions {
        let total: (f64, f64) = r
            .components
            .iter()
            .fold((0.0, 0.0), |a, k| (a.0 + k.area.lo, a.1 + k.area.hi));
        let area = f(&area2(&scene.receivers[r.receiver].polygon)) / 2.0;
        let tol = 1e-14 * area;
        assert!(
            total.0 - tol <= area && area <= total.1 + tol,
            "{total:?} vs {area}"
        );
        assert_tight_areas(r);
    }
    let floor = &regions[0];
    // (the first version found three conic-conic meets here, inside
    // trapezoids that straddled the missing lines of the legs' shared
    // faces; with those lines there are none, and the three blades test the
    // meets)
    assert!(floor.of_class(PointClass::Umbra).count() >= 1);
    // the desk's shadow: [-1.6, 1.6] x [-1, 1]
    let (n, hits) = check_locate_window(&scene, floor, 1500, 4, (-102, 102, -64, 64));
    assert!(n > 1000 && hits > 50, "{n} points, {hits} umbra");
    check_boundary_points(&scene, floor, 2);
    check_corner_points(&scene, floor);
}

/// A located point inside the receiver has class `want`: the cell's own
/// class, or on a boundary the darkest class around it.
fn assert_located(loc: Location, c: &Point2<Rational>, want: PointClass) {
    match loc {
        Location::Class(k) => assert_eq!(k, want, "at {c:?}"),
        Location::Boundary(ks) => assert_eq!(closure_class(&ks), want, "at {c:?}"),
        Location::Off => panic!("inside point located off: {c:?}"),
    }
}

/// examples/scenes/room.json, floor: the table's four legs stand on the
/// floor, and legs 00 and 10 have their faces y = 1.45 in one plane (legs
/// 01 and 11 likewise at y = 2.1 and 2.15). Each occluder's lines are
/// clipped to its own penumbra, so the one line y = 1.45 has a piece under
/// each leg; the first version kept only the first piece, and the
/// trapezoids next to leg 10 straddled its footprint's edge (the leg hides
/// the whole light on its footprint, only part of it just in front), which
/// the adjacency check reported as `class changes across the vertical line
/// x = 3.1502...` (2117/672 in the sheared chart). Point location agrees
/// with the per-point definition on random points around the foot of each
/// leg and on and next to the boundary.
#[test]
fn room_floor_lines_shared_by_two_legs_agree_with_classify() {
    let scene = example_scene("room");
    let floor = receiver_index(&scene, "floor");
    let regions = scene_regions(&scene, Some(floor)).expect("regions");
    let r = &regions[0];
    assert_tight_areas(r);
    // the legs' feet: [1.85, 1.9] and [2.9, 2.95] in u, [1.45, 1.5] and
    // [2.1, 2.15] in v; windows of +-0.1 around each (in 64ths)
    let mut umbra = 0;
    for (k, (u0, v0)) in [(118, 93), (186, 93), (118, 134), (186, 134)]
        .into_iter()
        .enumerate()
    {
        let (n, hits) = check_locate_window(
            &scene,
            r,
            300,
            20 + k as u64,
            (u0 - 7, u0 + 7, v0 - 7, v0 + 7),
        );
        assert!(n == 300, "{n} points on the floor");
        umbra += hits;
    }
    assert!(umbra > 100, "{umbra} umbra points around the feet");
    // around the abscissa where the first version stopped: x = 2117/672
    // (u = x - y / 7), y in [1.40, 1.5]
    let shear = &r.shear;
    assert_eq!(shear, &q(1, 7), "the chart the first version used");
    for i in 0..=40 {
        for dx in [-1i64, 0, 1] {
            let x = q(2117, 672) + q(dx, 1 << 20);
            let y = q(140, 100) + q(i, 400);
            let c = Point2::new(&x - shear * &y, y);
            let want = reference_class(&scene, floor, &scene.receivers[floor].chart.lift(&c));
            assert_located(r.locate(&c), &c, want);
        }
    }
    check_boundary_points(&scene, r, 2);
}

/// Occluders standing on (or touching) the receiver: every plane through
/// a point of the receiver and an edge of the occluder's face in the
/// receiver's plane is the receiver's plane, so those edges' constraints
/// tie everywhere, and the first version, which took any tie for a
/// non-generic sample point, reported `no generic sample point`
/// (examples/scenes/room.json's right wall, where the sofa touches it, and
/// examples/scenes/stack.json's floor). Such constraints are one function
/// (N_e D_f - N_f D_e vanishes identically) and either binds. Point
/// location agrees with the per-point definition on the wall, and each
/// component's sample has the component's class.
#[test]
fn occluder_touching_the_receiver_has_generic_sample_points() {
    let scene = example_scene("room");
    let wall = receiver_index(&scene, "right-wall");
    let regions = scene_regions(&scene, Some(wall)).expect("regions");
    let r = &regions[0];
    // the sofa touches the wall on y in [0.5, 1.7], z in [0, 0.9]: umbra
    // there (the point is on the occluder), and the wall is lit far from it
    assert!(r.of_class(PointClass::Umbra).count() >= 1);
    assert!(r.of_class(PointClass::Lit).count() >= 1);
    for c in &r.components {
        assert_eq!(reference_class(&scene, wall, &c.sample), c.class);
    }
    assert_tight_areas(r);
    let (n, hits) = check_locate(&scene, r, 1500, 31);
    assert!(n > 1000 && hits > 100, "{n} points, {hits} umbra");
    check_boundary_points(&scene, r, 3);
    // stack.json: two boxes stand on the floor, two more on top of them
    let scene = example_scene("stack");
    let regions = scene_regions(&scene, None).expect("regions");
    let r = &regions[0];
    for c in &r.components {
        assert_eq!(reference_class(&scene, 0, &c.sample), c.class);
    }
    assert!(r.of_class(PointClass::Umbra).count() >= 1);
    let (n, hits) = check_locate(&scene, r, 1500, 32);
    assert!(n > 1000 && hits > 30, "{n} points, {hits} umbra");
    check_boundary_points(&scene, r, 1);
}

/// The multi-occluder scene families (`testing::families::boxes_scene` and
/// `hulls_scene`; every family of `penumbra gen` has one occluder): on
/// every receiver, point location agrees with `penumbra classify`'s
/// per-point path (`shadow::PointClassifier`) on random points of the
/// receiver and of the shadows' window, at and one ulp around every end of
/// every boundary piece and on the pieces, and the certified penumbra and
/// umbra areas hold the Monte Carlo estimate of `classify` within four
/// standard deviations (`testing::regions_check`; the first 40 pieces of
/// each receiver here, all of them in the runs of
/// examples/regions_families.rs, docs/regions.md). The floors of
/// `boxes_scene(6, 1)` and `boxes_scene(8, 2)` have overlapping penumbrae
/// (the combined computation); elsewhere each occluder is alone, and the
/// one-hull scene has few cells: there the regions are the pair's loops
/// (the first version cut the hull's penumbra by all of its lines: 18373
/// cells).
#[test]
fn locate_agrees_with_classify_on_every_multi_occluder_family() {
    use penumbra::shadow::PointClassifier;
    use penumbra::testing::families::{boxes_scene, hulls_scene};
    use penumbra::testing::regions_check::{check_receiver, CheckOptions};
    let scenes = [
        ("boxes(3, 1)", boxes_scene(3, 1)),
        ("boxes(6, 1)", boxes_scene(6, 1)),
        ("boxes(8, 2)", boxes_scene(8, 2)),
        ("hulls(1, 1)", hulls_scene(1, 1)),
        ("hulls(2, 3)", hulls_scene(2, 3)),
    ];
    let mut overlapping = 0;
    for (name, desc) in scenes {
        let scene = Scene::from_desc(&desc).expect("valid");
        let regions = scene_regions(&scene, None).expect("regions");
        let classifier = PointClassifier::new(&scene);
        let pairs = penumbra::scene_shadows(&scene, PairOptions::loops(Construction::default()))
            .expect("pairs");
        for r in &regions {
            let opts = CheckOptions {
                random: 200,
                monte_carlo: 1000,
                seed: 5,
                max_pieces: 40,
            };
            let rep = check_receiver(&scene, &classifier, r, opts).expect("classify");
            eprintln!(
                "{name} {}: {} cells; {rep}",
                scene.receivers[r.receiver].name,
                r.cells.len()
            );
            assert!(
                rep.passed(4.0),
                "{name}: {rep}: {:?}",
                rep.mismatches.first()
            );
            // pairs of occluders whose closed penumbrae overlap here
            let pens: Vec<Vec<Point2<Rational>>> = pairs
                .iter()
                .filter(|p| p.receiver == r.receiver && p.penumbra_chart.len() >= 3)
                .map(|p| {
                    let mut v = p.penumbra_chart.clone();
                    if area2(&v) < q(0, 1) {
                        v.reverse();
                    }
                    v
                })
                .collect();
            for (i, a) in pens.iter().enumerate() {
                for b in &pens[i + 1..] {
                    let both = penumbra::shadow::intersect_convex(a, b);
                    overlapping += usize::from(both.len() >= 3 && area2(&both) > q(0, 1));
                }
            }
        }
        if name == "hulls(1, 1)" {
            assert!(regions[0].cells.len() < 200, "{}", regions[0].cells.len());
        }
    }
    assert!(overlapping >= 2, "{overlapping} overlapping penumbrae");
}

/// Classes that live on a set of no area, on a curve of the
/// decomposition, where the cells around have a lighter class: point
/// location decides such points by the per-point definition. The first
/// version located them by the cells around only, and disagreed with
/// `classify`:
///
/// * the `tall` family's second scene (seed 1), tile: the light's end q1
///   lies in the plane y = 0 of a face of the box standing on the floor,
///   so every point of the tile on that line sees q1 along the face and is
///   umbra (the closed box hides the segment), with penumbra on both sides
///   (the first version: penumbra at (1/2, 0), found by
///   examples/regions_families.rs);
/// * a critical umbra of one segment ([`critical_umbra_segment_agrees_with_classify`]):
///   the unit box [0, 1]^2 x [1, 2] under the light (-9/2, 1/2, 10) -
///   (11/2, 1/2, 10), whose endpoint shadows meet only on x = 1/2, y in
///   [-1/18, 19/18] (the segment from such a point to the light's point t
///   meets the plane z = 1 at x = t).
#[test]
fn zero_area_classes_on_curves_agree_with_classify() {
    use penumbra::shadow::PointClassifier;
    let desc = penumbra::testing::families::sample(penumbra::testing::families::Family::Tall, 2, 1)
        .remove(1)
        .desc;
    let scene = Scene::from_desc(&desc).expect("valid");
    let tile = receiver_index(&scene, "tile");
    let classifier = PointClassifier::new(&scene);
    let regions = scene_regions(&scene, Some(tile)).expect("regions");
    let r = &regions[0];
    let rec = &scene.receivers[tile];
    let mut umbra = 0;
    for k in 0..=16 {
        let c = Point2::new(q(k, 16), q(0, 1));
        if !contains(&rec.polygon, &c) {
            continue;
        }
        let want = classifier
            .classify(&rec.chart.lift(&c), Some(tile))
            .expect("classify")
            .shadow
            .class();
        umbra += usize::from(want == PointClass::Umbra);
        assert_located(r.locate(&c), &c, want);
    }
    assert!(umbra > 0, "no umbra point on y = 0");
}

/// The critical umbra of [`zero_area_classes_on_curves_agree_with_classify`].
#[test]
fn critical_umbra_segment_agrees_with_classify() {
    use penumbra::shadow::PointClassifier;
    let text = floor_scene(
        &[cuboid("box", ["0", "0", "1"], ["1", "1", "2"])],
        (["-4.5", "0.5", "10"], ["5.5", "0.5", "10"]),
    );
    let scene = scene_of(&text);
    let classifier = PointClassifier::new(&scene);
    let regions = scene_regions(&scene, None).expect("regions");
    let r = &regions[0];
    let rec = &scene.receivers[0];
    for k in -2..=20 {
        let c = Point2::new(q(1, 2), q(k, 18));
        let want = classifier
            .classify(&rec.chart.lift(&c), Some(0))
            .expect("classify")
            .shadow
            .class();
        let inside = (-1..=19).contains(&k);
        assert_eq!(want == PointClass::Umbra, inside, "classify at {c:?}");
        assert_located(r.locate(&c), &c, want);
    }
}
