//! Invariances and monotonicity of the shadows, on every exported scene
//! family (feature `proptest`): swapping the light's endpoints, relabelling
//! the input (face loops rotated, faces and vertices permuted), exact rigid
//! changes of coordinates (axis permutations, reflections, translations,
//! scaling by powers of two), shortening the light, adding an occluder, and
//! validation of generated broken polyhedra.

mod common;

use penumbra::io::scene::{OccluderDesc, SceneDesc};
use penumbra::kernel::{Point3, Rational};
use penumbra::model::region_contains;
use penumbra::shadow::shadow_function;
use penumbra::testing::strategies::any_scene;
use penumbra::{scene_shadows, Construction, PairShadow, PolyhedronError, Scene, SceneProblem};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRunner};

fn shadows(desc: &SceneDesc) -> Vec<PairShadow<Rational>> {
    let scene = Scene::from_desc(desc).expect("valid scene");
    scene_shadows(&scene, Construction::HullIntersection).expect("pipeline")
}

/// A loop as its canonical cycle: counter-clockwise as given, or reversed,
/// rotated to start at the lexicographically smallest vertex.
fn canonical(mut pts: Vec<Point3<Rational>>, reverse: bool) -> Vec<Point3<Rational>> {
    if reverse && pts.len() > 2 {
        pts.reverse();
    }
    if let Some(k) = (0..pts.len()).min_by(|&a, &b| pts[a].lex_cmp(&pts[b])) {
        pts.rotate_left(k);
    }
    if pts.len() == 2 && pts[1].lex_cmp(&pts[0]).is_lt() {
        pts.swap(0, 1);
    }
    pts
}

fn run<S: Strategy>(
    name: &str,
    default_cases: u32,
    strategy: S,
    f: impl Fn(&S::Value) -> Result<(), TestCaseError>,
) where
    S::Value: std::fmt::Debug,
{
    let mut runner = TestRunner::new(Config {
        cases: common::cases(default_cases),
        ..Config::default()
    });
    runner
        .run(&strategy, |g| f(&g))
        .unwrap_or_else(|e| panic!("{name}: {e}"));
}

fn map_points(
    desc: &SceneDesc,
    f: &dyn Fn(&[Rational; 3]) -> [Rational; 3],
    reverse: bool,
) -> SceneDesc {
    let mut d = desc.clone();
    d.light.q1 = f(&d.light.q1);
    d.light.q2 = f(&d.light.q2);
    for o in &mut d.occluders {
        for v in &mut o.vertices {
            *v = f(v);
        }
        if reverse {
            for face in &mut o.faces {
                face.reverse();
            }
        }
    }
    for r in &mut d.receivers {
        for v in &mut r.vertices {
            *v = f(v);
        }
        if reverse {
            r.vertices.reverse();
        }
    }
    d
}

/// Checks that `transformed` has the shadows of `original` mapped by `f`.
fn same_under(
    original: &[PairShadow<Rational>],
    transformed: &[PairShadow<Rational>],
    f: &dyn Fn(&[Rational; 3]) -> [Rational; 3],
    reverse: bool,
) -> Result<(), TestCaseError> {
    let map = |pts: &[Point3<Rational>]| -> Vec<Point3<Rational>> {
        pts.iter()
            .map(|p| {
                let [x, y, z] = f(&[p.x.clone(), p.y.clone(), p.z.clone()]);
                Point3::new(x, y, z)
            })
            .collect()
    };
    prop_assert_eq!(original.len(), transformed.len());
    for (a, b) in original.iter().zip(transformed) {
        prop_assert_eq!(a.case, b.case);
        prop_assert_eq!(canonical(map(&a.penumbra), reverse), b.penumbra.clone());
        prop_assert_eq!(canonical(map(&a.umbra), reverse), b.umbra.clone());
    }
    Ok(())
}

#[test]
fn swapping_the_endpoints_changes_nothing() {
    run("swap", 12, any_scene(), |g| {
        let mut d = g.desc.clone();
        std::mem::swap(&mut d.light.q1, &mut d.light.q2);
        same_under(&shadows(&g.desc), &shadows(&d), &|p| p.clone(), false)
    });
}

fn relabel(o: &OccluderDesc, rot: usize, seed: u64) -> OccluderDesc {
    let n = o.vertices.len();
    // a permutation of the vertices by a seeded shuffle
    let mut perm: Vec<usize> = (0..n).collect();
    let mut s = seed | 1;
    for i in (1..n).rev() {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        perm.swap(i, (s % (i as u64 + 1)) as usize);
    }
    let mut vertices = vec![o.vertices[0].clone(); n];
    for (old, &new) in perm.iter().enumerate() {
        vertices[new] = o.vertices[old].clone();
    }
    let mut faces: Vec<Vec<usize>> = o
        .faces
        .iter()
        .map(|f| {
            let mut g: Vec<usize> = f.iter().map(|&i| perm[i]).collect();
            let k = rot % g.len();
            g.rotate_left(k);
            g
        })
        .collect();
    let nf = faces.len();
    faces.rotate_left(rot % nf);
    faces.reverse();
    OccluderDesc {
        hull: false,
        name: o.name.clone(),
        vertices,
        faces,
    }
}

#[test]
fn relabelling_the_input_changes_nothing() {
    run(
        "relabel",
        12,
        (any_scene(), 0usize..7, any::<u64>()),
        |(g, rot, seed)| {
            {
                let mut d = g.desc.clone();
                d.occluders = d
                    .occluders
                    .iter()
                    .map(|o| relabel(o, *rot, *seed))
                    .collect();
                same_under(&shadows(&g.desc), &shadows(&d), &|p| p.clone(), false)
            }
            .clone()
        },
    );
}

#[test]
fn exact_changes_of_coordinates_map_the_shadows() {
    // (axis permutation, sign flips, translation, power-of-two scale)
    let change = (0usize..6, 0u8..8, (-5i64..6, -5i64..6, -5i64..6), -3i32..4);
    run(
        "coordinates",
        12,
        (any_scene(), change),
        |(g, (perm, flips, t, k))| {
            let axes = [
                [0, 1, 2],
                [0, 2, 1],
                [1, 0, 2],
                [1, 2, 0],
                [2, 0, 1],
                [2, 1, 0],
            ][*perm];
            let odd_perm = matches!(*perm, 1 | 2 | 5);
            let flips = *flips;
            let reflections = (flips.count_ones() % 2 == 1) != odd_perm;
            let scale = if *k >= 0 {
                Rational::from_integer(num_bigint::BigInt::from(1) << *k as u32)
            } else {
                Rational::new(1.into(), num_bigint::BigInt::from(1) << (-*k) as u32)
            };
            let tr = [t.0, t.1, t.2].map(|v| Rational::from_integer(v.into()));
            let f = move |p: &[Rational; 3]| -> [Rational; 3] {
                let mut out = [0, 1, 2].map(|i| p[axes[i]].clone());
                for (i, c) in out.iter_mut().enumerate() {
                    if flips & (1 << i) != 0 {
                        *c = -c.clone();
                    }
                    *c = c.clone() * scale.clone() + tr[i].clone();
                }
                out
            };
            let d = map_points(&g.desc, &f, reflections);
            if Scene::from_desc(&d).is_err() {
                return Ok(()); // scaled out of the coordinate range (huge-tiny family)
            }
            same_under(&shadows(&g.desc), &shadows(&d), &f, reflections)
        },
    );
}

#[test]
fn a_shorter_light_never_shrinks_the_umbra_nor_grows_the_penumbra() {
    run(
        "shorter",
        12,
        (any_scene(), 0i64..5, 0i64..5),
        |(g, a, b)| {
            let mut d = g.desc.clone();
            // the sub-segment from t = a/8 to t = 1 - b/8
            let at = |t: Rational| -> [Rational; 3] {
                [0, 1, 2].map(|i| {
                    g.desc.light.q1[i].clone()
                        + (g.desc.light.q2[i].clone() - g.desc.light.q1[i].clone()) * t.clone()
                })
            };
            d.light.q1 = at(Rational::new((*a).into(), 8.into()));
            d.light.q2 = at(Rational::new((8 - *b).into(), 8.into()));
            let long = shadows(&g.desc);
            let short = shadows(&d);
            for (l, s) in long.iter().zip(&short) {
                prop_assert!(
                    region_contains(&s.umbra_chart, &l.umbra_chart),
                    "umbra shrank"
                );
                prop_assert!(
                    region_contains(&l.penumbra_chart, &s.penumbra_chart),
                    "penumbra grew"
                );
            }
            Ok(())
        },
    );
}

#[test]
fn adding_an_occluder_never_lights_a_point() {
    run("add", 12, (any_scene(), any_scene()), |(a, b)| {
        let scene_a = Scene::from_desc(&a.desc).expect("valid");
        let mut d = a.desc.clone();
        let mut extra = b.desc.occluders[0].clone();
        extra.name = "extra".into();
        d.occluders.push(extra);
        let Ok(scene_ab) = Scene::from_desc(&d) else {
            return Ok(()); // the extra occluder meets the light
        };
        let polys_a: Vec<_> = scene_a.occluders.iter().map(|o| &o.polyhedron).collect();
        let polys_ab: Vec<_> = scene_ab.occluders.iter().map(|o| &o.polyhedron).collect();
        let (q1, q2) = (&scene_a.light.q1, &scene_a.light.q2);
        for pair in scene_shadows(&scene_a, Construction::HullIntersection).expect("pipeline") {
            if pair.receiver != 0 {
                continue;
            }
            for s in penumbra::testing::verify::samples(&scene_a, &pair)
                .into_iter()
                .take(40)
            {
                let p = scene_a.receivers[0].chart.lift(&s);
                let fa = shadow_function(&polys_a, &p, q1, q2);
                let fab = shadow_function(&polys_ab, &p, q1, q2);
                prop_assert!(
                    fab.visible_fraction <= fa.visible_fraction,
                    "a point got more light"
                );
            }
        }
        Ok(())
    });
}

#[test]
fn validation_rejects_generated_broken_polyhedra_with_the_right_error() {
    run(
        "broken",
        24,
        (any_scene(), 0usize..4, any::<u64>()),
        |(g, kind, seed)| {
            let mut d = g.desc.clone();
            let o = &mut d.occluders[0];
            let f = (*seed as usize) % o.faces.len();
            let expected: fn(&PolyhedronError) -> bool = match kind {
                0 => {
                    o.faces[f].reverse(); // one face clockwise
                    |e| matches!(e, PolyhedronError::InconsistentOrientation { .. })
                }
                1 => {
                    o.faces.remove(f); // a hole
                    |e| {
                        matches!(
                            e,
                            PolyhedronError::OpenEdge { .. }
                                | PolyhedronError::TooFewFaces { .. }
                                | PolyhedronError::UnusedVertex { .. }
                        )
                    }
                }
                2 => {
                    let v = o.vertices[0].clone();
                    o.vertices.push(v); // a duplicate position, used by no face
                    |e| matches!(e, PolyhedronError::DuplicateVertex { .. })
                }
                _ => {
                    for face in &mut o.faces {
                        face.reverse(); // inside out
                    }
                    |e| matches!(e, PolyhedronError::InwardOrientation)
                }
            };
            match Scene::from_desc(&d) {
                Ok(_) => prop_assert!(false, "a broken polyhedron was accepted"),
                Err(problems) => {
                    let found = problems.iter().any(
                        |p| matches!(p, SceneProblem::Occluder { error, .. } if expected(error)),
                    );
                    prop_assert!(found, "wrong error: {:?}", problems);
                }
            }
            Ok(())
        },
    );
}

#[test]
fn a_light_line_through_the_occluder_gives_nested() {
    // docs/geometry.md: if the light's line meets V one shadow encloses the other.
    // (The converse fails when the tangent contacts lie on the receiver plane;
    // docs/geometry.md, section 3.5, and tests/hand_scenes.rs, scene 9.)
    run("nested", 24, any_scene(), |g| {
        let scene = Scene::from_desc(&g.desc).expect("valid");
        for pair in scene_shadows(&scene, Construction::HullIntersection).expect("pipeline") {
            let poly = &scene.occluders[pair.occluder].polyhedron;
            let (q1, q2) = (&scene.light.q1, &scene.light.q2);
            let meets = q1 != q2 && poly.line_interval(q1, q2).is_some();
            if meets && pair.detail.is_some() && pair.case != penumbra::Case::None {
                prop_assert_eq!(pair.case, penumbra::Case::Nested);
            }
        }
        Ok(())
    });
}
