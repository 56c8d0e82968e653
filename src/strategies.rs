//! proptest strategies for hard shadow scenes, for this crate's tests and for
//! other crates' property-test CI (feature `proptest`).
//!
//! Every family yields a [`GenScene`]: a valid scene description (validated by
//! [`crate::Scene::from_desc`]) whose `Debug` prints the scene as JSON, so a
//! shrunk failure can be pasted into a file and run with `penumbra shadow`.
//! Families are also available by name ([`FAMILIES`], [`family`]) for
//! `penumbra gen` and for corpora. Parameters are small integers, so proptest
//! shrinks them towards small readable scenes.

use crate::hull3d::{convex_hull_3d, HullFaces};
use crate::io::scene::{LightDesc, OccluderDesc, ReceiverDesc, SceneDesc};
use crate::kernel::{Point3, Rational};
use num_bigint::BigInt;
use proptest::prelude::*;

/// A generated scene.
#[derive(Clone, PartialEq)]
pub struct GenScene {
    /// The family it comes from.
    pub family: &'static str,
    /// The scene.
    pub desc: SceneDesc,
}

impl std::fmt::Debug for GenScene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "family {}: {}",
            self.family,
            crate::io::pretty::to_pretty(&self.desc.to_json())
        )
    }
}

/// The families: name and one-line description.
pub const FAMILIES: &[(&str, &str)] = &[
    (
        "random-hull",
        "hull of 4 to 40 random integer points above the floor",
    ),
    (
        "coplanar-faces",
        "a box with every face split into coplanar triangles",
    ),
    (
        "collinear-vertices",
        "a box with extra vertices on its edges",
    ),
    (
        "nearly-coplanar",
        "hull of points on a paraboloid perturbed by a few ulps",
    ),
    ("flat", "a box of height 2^-k (k up to 40)"),
    ("needle", "a long thin box, length to width up to 2^20"),
    (
        "sliver",
        "a tetrahedron whose fourth vertex is a few ulps off the others' plane",
    ),
    ("edge-on", "a light endpoint exactly in a face plane"),
    (
        "edge-line",
        "a light endpoint exactly on the line of an edge",
    ),
    ("through-vertex", "the light's line through a vertex"),
    ("point-light", "q1 == q2"),
    (
        "nested",
        "the light's line through the occluder (one shadow encloses the other)",
    ),
    ("parallel", "the light parallel to the receiver"),
    (
        "critical-umbra",
        "the umbra shrinks to a segment: light length at the critical value, or a few ulps off",
    ),
    ("touching", "the occluder resting on the receiver"),
    ("huge-tiny", "a scene scaled by 2^k, k in +-[380, 420]"),
    (
        "decimal-strings",
        "coordinates as decimal strings binary64 cannot hold (\"0.1\")",
    ),
    (
        "tall",
        "an occluder reaching above the light (outside the projection regime)",
    ),
    ("crossing-floor", "an occluder crossing the receiver plane"),
];

/// The strategy of a family by name.
pub fn family(name: &str) -> Option<BoxedStrategy<GenScene>> {
    Some(match name {
        "random-hull" => random_hull().boxed(),
        "coplanar-faces" => coplanar_faces().boxed(),
        "collinear-vertices" => collinear_vertices().boxed(),
        "nearly-coplanar" => nearly_coplanar().boxed(),
        "flat" => flat().boxed(),
        "needle" => needle().boxed(),
        "sliver" => sliver().boxed(),
        "edge-on" => edge_on().boxed(),
        "edge-line" => edge_line().boxed(),
        "through-vertex" => through_vertex().boxed(),
        "point-light" => point_light().boxed(),
        "nested" => nested().boxed(),
        "parallel" => parallel().boxed(),
        "critical-umbra" => critical_umbra().boxed(),
        "touching" => touching().boxed(),
        "huge-tiny" => huge_tiny().boxed(),
        "decimal-strings" => decimal_strings().boxed(),
        "tall" => tall().boxed(),
        "crossing-floor" => crossing_floor().boxed(),
        _ => return None,
    })
}

/// Any family.
pub fn any_scene() -> BoxedStrategy<GenScene> {
    let all: Vec<BoxedStrategy<GenScene>> =
        FAMILIES.iter().filter_map(|(n, _)| family(n)).collect();
    proptest::strategy::Union::new(all).boxed()
}

// ---------------------------------------------------------------- helpers

fn q(n: i64, d: i64) -> Rational {
    Rational::new(n.into(), d.into())
}

fn pow2(k: i32) -> Rational {
    let one = BigInt::from(1);
    if k >= 0 {
        Rational::from_integer(one << k as u32)
    } else {
        Rational::new(one.clone(), one << (-k) as u32)
    }
}

fn pt(x: Rational, y: Rational, z: Rational) -> [Rational; 3] {
    [x, y, z]
}

fn ipt(x: i64, y: i64, z: i64) -> [Rational; 3] {
    pt(q(x, 1), q(y, 1), q(z, 1))
}

fn f64pt(x: f64, y: f64, z: f64) -> [Rational; 3] {
    let c = |v: f64| Rational::from_float(v).unwrap_or_default();
    pt(c(x), c(y), c(z))
}

/// The box [x0,x1] x [y0,y1] x [z0,z1].
fn cuboid(lo: [Rational; 3], hi: [Rational; 3]) -> OccluderDesc {
    let [x0, y0, z0] = lo;
    let [x1, y1, z1] = hi;
    let v = vec![
        pt(x0.clone(), y0.clone(), z0.clone()),
        pt(x1.clone(), y0.clone(), z0.clone()),
        pt(x1.clone(), y1.clone(), z0.clone()),
        pt(x0.clone(), y1.clone(), z0.clone()),
        pt(x0.clone(), y0.clone(), z1.clone()),
        pt(x1.clone(), y0.clone(), z1.clone()),
        pt(x1, y1.clone(), z1.clone()),
        pt(x0, y1, z1),
    ];
    let faces = vec![
        vec![0, 3, 2, 1],
        vec![4, 5, 6, 7],
        vec![0, 1, 5, 4],
        vec![1, 2, 6, 5],
        vec![2, 3, 7, 6],
        vec![3, 0, 4, 7],
    ];
    OccluderDesc {
        name: "occluder".into(),
        vertices: v,
        faces,
    }
}

fn unit_box() -> OccluderDesc {
    cuboid(ipt(0, 0, 1), ipt(1, 1, 2))
}

fn floor(half: i64) -> ReceiverDesc {
    ReceiverDesc {
        name: "floor".into(),
        vertices: vec![
            ipt(-half, -half, 0),
            ipt(half, -half, 0),
            ipt(half, half, 0),
            ipt(-half, half, 0),
        ],
    }
}

fn tile(cx: i64, cy: i64, r: i64) -> ReceiverDesc {
    let (x0, x1, y0, y1) = (q(cx - r, 2), q(cx + r, 2), q(cy - r, 2), q(cy + r, 2));
    ReceiverDesc {
        name: "tile".into(),
        vertices: vec![
            pt(x0.clone(), y0.clone(), q(0, 1)),
            pt(x1.clone(), y0, q(0, 1)),
            pt(x1, y1.clone(), q(0, 1)),
            pt(x0, y1, q(0, 1)),
        ],
    }
}

fn scene(
    family: &'static str,
    q1: [Rational; 3],
    q2: [Rational; 3],
    occ: OccluderDesc,
    tile_at: (i64, i64, i64),
) -> GenScene {
    GenScene {
        family,
        desc: SceneDesc {
            light: LightDesc { q1, q2 },
            occluders: vec![occ],
            receivers: vec![floor(1000), tile(tile_at.0, tile_at.1, tile_at.2)],
            optics: Default::default(),
        },
    }
}

fn mesh_of(points: &[[Rational; 3]], faces: HullFaces) -> Option<OccluderDesc> {
    let pts: Vec<Point3<Rational>> = points
        .iter()
        .map(|p| Point3::new(p[0].clone(), p[1].clone(), p[2].clone()))
        .collect();
    let poly = convex_hull_3d(&pts, faces).ok()?;
    Some(OccluderDesc {
        name: "occluder".into(),
        vertices: poly
            .vertices()
            .iter()
            .map(|v| pt(v.x.clone(), v.y.clone(), v.z.clone()))
            .collect(),
        faces: poly.faces().iter().map(|f| f.vertices.to_vec()).collect(),
    })
}

/// A light high above the unit box, from small integer parameters.
fn high_light() -> impl Strategy<Value = ([Rational; 3], [Rational; 3])> {
    (-8i64..9, -8i64..9, -8i64..9, -8i64..9, 0i64..3).prop_map(|(a, b, c, d, dz)| {
        (
            pt(q(a, 2), q(b, 2), q(10, 1)),
            pt(q(c, 2), q(d, 2), q(10 + dz, 1)),
        )
    })
}

fn tile_param() -> impl Strategy<Value = (i64, i64, i64)> {
    (-12i64..13, -12i64..13, 1i64..6)
}

fn distinct_light(l: ([Rational; 3], [Rational; 3])) -> ([Rational; 3], [Rational; 3]) {
    if l.0 == l.1 {
        let mut b = l.1.clone();
        b[0] += q(1, 1);
        (l.0, b)
    } else {
        l
    }
}

// ---------------------------------------------------------------- families

fn random_hull() -> impl Strategy<Value = GenScene> {
    (
        proptest::collection::vec((-6i64..7, -6i64..7, 1i64..7), 4..40),
        high_light(),
        tile_param(),
    )
        .prop_filter_map("points must span a volume", |(pts, l, t)| {
            let pts: Vec<[Rational; 3]> = pts.iter().map(|&(x, y, z)| ipt(x, y, z)).collect();
            let occ = mesh_of(&pts, HullFaces::Merged)?;
            Some(scene("random-hull", l.0, l.1, occ, t))
        })
}

fn coplanar_faces() -> impl Strategy<Value = GenScene> {
    (1i64..5, 1i64..5, 1i64..4, high_light(), tile_param()).prop_filter_map(
        "box",
        |(w, d, h, l, t)| {
            let corners = [
                ipt(0, 0, 1),
                ipt(w, 0, 1),
                ipt(w, d, 1),
                ipt(0, d, 1),
                ipt(0, 0, 1 + h),
                ipt(w, 0, 1 + h),
                ipt(w, d, 1 + h),
                ipt(0, d, 1 + h),
            ];
            let occ = mesh_of(&corners, HullFaces::Triangulated)?;
            Some(scene("coplanar-faces", l.0, l.1, occ, t))
        },
    )
}

fn collinear_vertices() -> impl Strategy<Value = GenScene> {
    (high_light(), tile_param(), 1i64..4).prop_map(|(l, t, k)| {
        // the unit box with the midpoint of the top front edge inserted: it
        // belongs to the top face and the front face.
        let mut occ = unit_box();
        occ.vertices.push(pt(q(k, 4), q(0, 1), q(2, 1))); // vertex 8 on edge 4-5
        occ.faces[1] = vec![4, 8, 5, 6, 7];
        occ.faces[2] = vec![0, 1, 5, 8, 4];
        scene("collinear-vertices", l.0, l.1, occ, t)
    })
}

fn nearly_coplanar() -> impl Strategy<Value = GenScene> {
    (
        proptest::collection::vec((-3i64..4, -3i64..4, -3i64..4), 5..20),
        high_light(),
        tile_param(),
    )
        .prop_filter_map("hull", |(pts, l, t)| {
            // points on the paraboloid z = 1 + (x^2 + y^2) / 16, moved by a few ulps
            let pts: Vec<[Rational; 3]> = pts
                .iter()
                .map(|&(x, y, k)| {
                    let z = 1.0 + ((x * x + y * y) as f64) / 16.0;
                    let mut zb = z.to_bits() as i64;
                    zb += k;
                    f64pt(x as f64 / 2.0, y as f64 / 2.0, f64::from_bits(zb as u64))
                })
                .collect();
            let occ = mesh_of(&pts, HullFaces::Merged)?;
            Some(scene("nearly-coplanar", l.0, l.1, occ, t))
        })
}

fn flat() -> impl Strategy<Value = GenScene> {
    (1i32..41, high_light(), tile_param()).prop_map(|(k, l, t)| {
        let occ = cuboid(ipt(0, 0, 1), pt(q(1, 1), q(1, 1), q(1, 1) + pow2(-k)));
        scene("flat", l.0, l.1, occ, t)
    })
}

fn needle() -> impl Strategy<Value = GenScene> {
    (1i32..21, high_light(), tile_param()).prop_map(|(k, l, t)| {
        let w = pow2(-k);
        let occ = cuboid(ipt(-2, 0, 1), pt(q(2, 1), w.clone(), q(1, 1) + w));
        scene("needle", l.0, l.1, occ, t)
    })
}

fn sliver() -> impl Strategy<Value = GenScene> {
    (1i64..8, high_light(), tile_param()).prop_map(|(k, l, t)| {
        // a, b, c in z = 1 and d just above their plane, above the triangle
        let d_z = f64::from_bits(1.0f64.to_bits() + k as u64);
        let verts = vec![
            ipt(0, 0, 1),
            ipt(2, 0, 1),
            ipt(0, 2, 1),
            f64pt(0.5, 0.5, d_z),
        ];
        let faces = vec![vec![0, 2, 1], vec![0, 1, 3], vec![1, 2, 3], vec![2, 0, 3]];
        scene(
            "sliver",
            l.0,
            l.1,
            OccluderDesc {
                name: "occluder".into(),
                vertices: verts,
                faces,
            },
            t,
        )
    })
}

fn edge_on() -> impl Strategy<Value = GenScene> {
    (2i64..6, -4i64..5, high_light(), tile_param()).prop_map(|(x, y, l, t)| {
        // q1 in the plane x = 1 of the box's side face (outside the box, above it)
        let q1 = pt(q(1, 1), q(y, 1), q(3 + x, 1));
        // the box's right face is x = 1: q1 lies exactly in it
        scene("edge-on", q1, l.1, unit_box(), t)
    })
}

fn edge_line() -> impl Strategy<Value = GenScene> {
    (1i64..6, high_light(), tile_param()).prop_map(|(k, l, t)| {
        // the vertical edge x = 1, y = 1 continued upward
        let q1 = pt(q(1, 1), q(1, 1), q(2 + k, 1));
        scene("edge-line", q1, l.1, unit_box(), t)
    })
}

fn through_vertex() -> impl Strategy<Value = GenScene> {
    (1i64..5, 1i64..5, tile_param()).prop_map(|(a, b, t)| {
        // the line through the top corner (1, 1, 2) and beyond it away from the box
        let q1 = pt(q(1 + a, 1), q(1 + b, 1), q(2 + a + b, 1));
        let q2 = pt(q(1 + 2 * a, 1), q(1 + 2 * b, 1), q(2 + 2 * (a + b), 1));
        scene("through-vertex", q1, q2, unit_box(), t)
    })
}

fn point_light() -> impl Strategy<Value = GenScene> {
    (high_light(), tile_param())
        .prop_map(|(l, t)| scene("point-light", l.0.clone(), l.0, unit_box(), t))
}

fn nested() -> impl Strategy<Value = GenScene> {
    (1i64..4, 1i64..4, 0i64..3, tile_param()).prop_map(|(a, b, c, t)| {
        // a line through the box centre (1/2, 1/2, 3/2), both endpoints above it
        let dx = q(a, 8);
        let dy = q(b - 2, 8);
        let c0 = pt(q(1, 2), q(1, 2), q(3, 2));
        let at = |s: i64| {
            pt(
                c0[0].clone() + dx.clone() * q(s, 1),
                c0[1].clone() + dy.clone() * q(s, 1),
                c0[2].clone() + q(s, 1),
            )
        };
        scene("nested", at(5 + c), at(8 + c), unit_box(), t)
    })
}

fn parallel() -> impl Strategy<Value = GenScene> {
    (high_light(), tile_param()).prop_map(|(l, t)| {
        let (a, mut b) = distinct_light(l);
        b[2] = a[2].clone();
        let (a, b) = distinct_light((a, b));
        scene("parallel", a, b, unit_box(), t)
    })
}

fn critical_umbra() -> impl Strategy<Value = GenScene> {
    (-3i64..4, tile_param()).prop_map(|(k, t)| {
        // Unit box [0,1]^2 x [1,2], light at height 10 centred over it along x:
        // the umbra's x-range is [-x1/9, 1 + x1/9] for q1 = (x1, 1/2, 10) and
        // q2 = (1 - x1, 1/2, 10), empty for x1 < -9/2 and a segment at x1 = -9/2
        // (light length 10). k moves x1 by k ulps.
        let x1 = f64::from_bits(((-4.5f64).to_bits() as i64 + k) as u64);
        let x2 = 1.0 - x1; // exact: both in [4, 8) with the same ulp
        scene(
            "critical-umbra",
            f64pt(x1, 0.5, 10.0),
            f64pt(x2, 0.5, 10.0),
            unit_box(),
            t,
        )
    })
}

fn touching() -> impl Strategy<Value = GenScene> {
    (1i64..5, 1i64..5, 1i64..6, high_light(), tile_param()).prop_map(|(w, d, h, l, t)| {
        scene("touching", l.0, l.1, cuboid(ipt(0, 0, 0), ipt(w, d, h)), t)
    })
}

fn huge_tiny() -> impl Strategy<Value = GenScene> {
    (
        prop_oneof![380i32..421, -420i32..-379],
        high_light(),
        tile_param(),
    )
        .prop_map(|(k, l, t)| {
            let s = pow2(k);
            let sc = |p: [Rational; 3]| p.map(|c| c * s.clone());
            let mut g = scene("huge-tiny", sc(l.0), sc(l.1), unit_box(), t);
            for o in &mut g.desc.occluders {
                for v in &mut o.vertices {
                    *v = sc(v.clone());
                }
            }
            for r in &mut g.desc.receivers {
                for v in &mut r.vertices {
                    *v = sc(v.clone());
                }
            }
            g
        })
}

fn decimal_strings() -> impl Strategy<Value = GenScene> {
    (1i64..10, 1i64..10, high_light(), tile_param()).prop_map(|(a, b, l, t)| {
        let occ = cuboid(
            pt(q(a, 10), q(b, 10), q(11, 10)),
            pt(q(a + 7, 10), q(b + 3, 10), q(23, 10)),
        );
        scene("decimal-strings", l.0, l.1, occ, t)
    })
}

fn tall() -> impl Strategy<Value = GenScene> {
    (11i64..20, -8i64..-2, 0i64..3, tile_param()).prop_map(|(h, x, dy, t)| {
        let q1 = ipt(x, 0, 3);
        let q2 = ipt(x, 1 + dy, 4);
        scene("tall", q1, q2, cuboid(ipt(0, 0, 0), ipt(1, 1, h)), t)
    })
}

fn crossing_floor() -> impl Strategy<Value = GenScene> {
    (1i64..4, high_light(), tile_param()).prop_map(|(d, l, t)| {
        scene(
            "crossing-floor",
            l.0,
            l.1,
            cuboid(ipt(0, 0, -d), ipt(1, 1, 2)),
            t,
        )
    })
}

/// `count` scenes of a family, deterministic for a given `seed` (the same on
/// every machine and proptest version), for corpora (`penumbra gen`).
/// `None` for an unknown family.
pub fn sample(name: &str, count: usize, seed: u64) -> Option<Vec<GenScene>> {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    let strategy = family(name)?;
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    bytes[8..16].copy_from_slice(&(name.len() as u64).to_le_bytes());
    for (i, b) in name.bytes().enumerate() {
        bytes[16 + i % 16] ^= b;
    }
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &bytes);
    let mut runner = TestRunner::new_with_rng(Config::default(), rng);
    let mut out = Vec::with_capacity(count);
    let mut attempts = 0;
    while out.len() < count && attempts < count * 20 + 100 {
        attempts += 1;
        if let Ok(tree) = strategy.new_tree(&mut runner) {
            out.push(tree.current());
        }
    }
    Some(out)
}
