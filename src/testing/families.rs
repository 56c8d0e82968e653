//! The named scene families: one generator for every use.
//!
//! Each [`Family`] turns a stream of drawn numbers (a [`Draw`]) into a scene
//! description. The same code serves three drivers:
//!
//! * [`Rng`], a small seeded generator: `penumbra gen` corpora and the
//!   `penumbra bench` workloads ([`sample`]), the same on every machine;
//! * [`Tape`], a fixed list of numbers: the proptest strategies of
//!   `testing::strategies` (feature `proptest`) draw the list, and
//!   proptest shrinks it towards zeros, which the tape maps to the low end of
//!   every range (small boxes, short hulls, small integers);
//! * any other [`Draw`] a user writes (a fuzzer's bytes, say).
//!
//! Every family draws its parameters as small integers or binary64 values,
//! builds the occluder exactly (boxes, or the exact hull of the drawn points
//! by [`crate::convex_hull_3d`]), and places it over a floor and a tile
//! (except the two classroom families, which have one receiver of their own).
//! A draw that gives no valid occluder (points that span no volume) returns
//! `None`; [`sample`] draws again.

use crate::io::scene::{LightDesc, OccluderDesc, ReceiverDesc, SceneDesc};
use crate::kernel::{Point3, Rational};
use crate::model::{convex_hull_3d, validate_receiver, HullFaces, Light, Occluder, Scene};
use num_bigint::BigInt;

// ------------------------------------------------------------ drawing numbers

/// A source of drawn numbers for the family generators.
pub trait Draw {
    /// A uniform integer in `lo..hi` (`lo < hi`).
    fn range(&mut self, lo: i64, hi: i64) -> i64;
    /// A uniform binary64 value in `[lo, hi)`.
    fn unit(&mut self, lo: f64, hi: f64) -> f64;
}

/// A small deterministic generator (xorshift64*), seeded by a number and a
/// stream name.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed and a stream name (each family draws from its
    /// own stream, so adding a family changes no other family's scenes).
    pub fn new(seed: u64, stream: &str) -> Rng {
        let mut h = 0xcbf2_9ce4_8422_2325u64 ^ seed.wrapping_mul(0x9e37_79b9_7f4a_7c15);
        for b in stream.bytes() {
            h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
        Rng(h | 1)
    }

    /// The next raw 64-bit value.
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
}

impl Draw for Rng {
    fn range(&mut self, lo: i64, hi: i64) -> i64 {
        lo + (self.next_u64() % (hi - lo) as u64) as i64
    }

    fn unit(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// A fixed list of drawn values; past its end every draw is 0. The maps
/// from a value to a range are monotone, so a smaller value never gives a
/// larger parameter: shrinking the values towards 0 shrinks the scene
/// towards the low end of every range.
#[derive(Clone, Debug)]
pub struct Tape<'a> {
    values: &'a [u64],
    at: usize,
}

impl<'a> Tape<'a> {
    /// A tape over `values`.
    pub fn new(values: &'a [u64]) -> Tape<'a> {
        Tape { values, at: 0 }
    }

    fn next_u64(&mut self) -> u64 {
        let v = self.values.get(self.at).copied().unwrap_or(0);
        self.at += 1;
        v
    }
}

impl Draw for Tape<'_> {
    fn range(&mut self, lo: i64, hi: i64) -> i64 {
        let span = (hi - lo) as u128;
        lo + ((self.next_u64() as u128 * span) >> 64) as i64
    }

    fn unit(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// How many values a [`Tape`] needs to cover the longest draw of any family
/// (a 40-point hull: 1 + 3 * 40 + 6 + 3 values).
pub const TAPE_LEN: usize = 160;

// ------------------------------------------------------------ the families

/// What a family is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    /// A degenerate or nearly degenerate configuration (the hard cases).
    Hard,
    /// The non-degenerate reference (`random`).
    Reference,
    /// A numerical-stability example from the literature (`classroom-*`).
    Stability,
}

macro_rules! families {
    ($($variant:ident => $name:literal, $group:ident, $what:literal;)*) => {
        /// A named scene family.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum Family {
            $(
                #[doc = $what]
                $variant,
            )*
        }

        impl Family {
            /// Every family, in the order `penumbra gen --list` prints them.
            pub const ALL: &'static [Family] = &[$(Family::$variant),*];

            /// The family's name (as `penumbra gen` and the bench know it).
            pub fn name(self) -> &'static str {
                match self { $(Family::$variant => $name),* }
            }

            /// A one-line description.
            pub fn description(self) -> &'static str {
                match self { $(Family::$variant => $what),* }
            }

            /// What the family is for.
            pub fn group(self) -> Group {
                match self { $(Family::$variant => Group::$group),* }
            }
        }
    };
}

families! {
    Random => "random", Reference,
        "hull of 4 to 40 random binary64 points (non-degenerate)";
    RandomHull => "random-hull", Hard,
        "hull of 4 to 39 random integer points above the floor";
    CoplanarFaces => "coplanar-faces", Hard,
        "a box with every face split into coplanar triangles";
    CollinearVertices => "collinear-vertices", Hard,
        "a box with an extra vertex on an edge";
    NearlyCoplanar => "nearly-coplanar", Hard,
        "hull of points on a paraboloid moved by a few ulps";
    Flat => "flat", Hard,
        "a box of height 2^-k (k up to 40)";
    Needle => "needle", Hard,
        "a long thin box, length to width up to 2^20";
    Sliver => "sliver", Hard,
        "a tetrahedron whose fourth vertex is a few ulps off the others' plane";
    EdgeOn => "edge-on", Hard,
        "a light endpoint exactly in a face plane";
    EdgeLine => "edge-line", Hard,
        "a light endpoint exactly on the line of an edge";
    ThroughVertex => "through-vertex", Hard,
        "the light's line through a vertex";
    PointLight => "point-light", Hard,
        "q1 == q2";
    Nested => "nested", Hard,
        "the light's line through the occluder (one shadow encloses the other)";
    Parallel => "parallel", Hard,
        "the light parallel to the receiver";
    CriticalUmbra => "critical-umbra", Hard,
        "the umbra shrinks to a segment: light length at the critical value, or a few ulps off";
    Touching => "touching", Hard,
        "the occluder resting on the receiver";
    HugeTiny => "huge-tiny", Hard,
        "a scene scaled by 2^k, k in +-[380, 420]";
    DecimalStrings => "decimal-strings", Hard,
        "coordinates binary64 cannot hold (\"0.1\")";
    Tall => "tall", Hard,
        "an occluder reaching above the light (outside the projection regime)";
    CrossingFloor => "crossing-floor", Hard,
        "an occluder crossing the receiver plane";
    ClassroomA => "classroom-a", Stability,
        "Kettner et al.: box corner at p, receiver edge on the line qr";
    ClassroomB => "classroom-b", Stability,
        "Kettner et al.: receiver vertex at p, box corner at q on the edge pr";
}

impl Family {
    /// The family of a name.
    pub fn from_name(name: &str) -> Option<Family> {
        Family::ALL.iter().copied().find(|f| f.name() == name)
    }

    /// The hard families (every group but the reference and the stability
    /// examples): what property tests run by default.
    pub fn hard() -> impl Iterator<Item = Family> {
        Family::ALL
            .iter()
            .copied()
            .filter(|f| f.group() == Group::Hard)
    }

    /// One scene description from drawn numbers, or `None` when the draw
    /// gives no valid occluder (draw again).
    pub fn draw(self, r: &mut impl Draw) -> Option<SceneDesc> {
        let s = |l: (P3, P3), occ, t| Some(family_scene(l.0, l.1, occ, t));
        match self {
            Family::Random => {
                let occ = random_hull(r, 41, |r| {
                    f64pt(r.unit(-3.0, 3.0), r.unit(-3.0, 3.0), r.unit(1.0, 6.0))
                })?;
                let q1 = f64pt(r.unit(-4.0, 4.0), r.unit(-4.0, 4.0), r.unit(9.0, 12.0));
                let q2 = f64pt(r.unit(-4.0, 4.0), r.unit(-4.0, 4.0), r.unit(9.0, 12.0));
                s((q1, q2), occ, tile_param(r))
            }
            Family::RandomHull => {
                let occ = random_hull(r, 40, |r| {
                    ipt(r.range(-6, 7), r.range(-6, 7), r.range(1, 7))
                })?;
                s(high_light(r), occ, tile_param(r))
            }
            Family::CoplanarFaces => {
                let (w, d, h) = (r.range(1, 5), r.range(1, 5), r.range(1, 4));
                let corners = cuboid(ipt(0, 0, 1), ipt(w, d, 1 + h)).vertices;
                let occ = mesh_of(&corners, HullFaces::Triangulated)?;
                s(high_light(r), occ, tile_param(r))
            }
            Family::CollinearVertices => {
                let (l, t, k) = (high_light(r), tile_param(r), r.range(1, 4));
                // the unit box with a point of the top front edge 4-5 inserted:
                // it belongs to the top face and to the front face
                let mut occ = unit_box();
                occ.vertices.push([q(k, 4), q(0, 1), q(2, 1)]);
                occ.faces[1] = vec![4, 8, 5, 6, 7];
                occ.faces[2] = vec![0, 1, 5, 8, 4];
                s(l, occ, t)
            }
            Family::NearlyCoplanar => {
                // points on the paraboloid z = 1 + (x^2 + y^2) / 16, moved by a few ulps
                let n = r.range(5, 20);
                let pts: Vec<P3> = (0..n)
                    .map(|_| {
                        let (x, y, k) = (r.range(-3, 4), r.range(-3, 4), r.range(-3, 4));
                        let z = 1.0 + ((x * x + y * y) as f64) / 16.0;
                        let zb = (z.to_bits() as i64 + k) as u64;
                        f64pt(x as f64 / 2.0, y as f64 / 2.0, f64::from_bits(zb))
                    })
                    .collect();
                let occ = mesh_of(&pts, HullFaces::Merged)?;
                s(high_light(r), occ, tile_param(r))
            }
            Family::Flat => {
                let k = r.range(1, 41) as i32;
                let occ = cuboid(ipt(0, 0, 1), [q(1, 1), q(1, 1), q(1, 1) + pow2(-k)]);
                s(high_light(r), occ, tile_param(r))
            }
            Family::Needle => {
                let w = pow2(-(r.range(1, 21) as i32));
                let occ = cuboid(ipt(-2, 0, 1), [q(2, 1), w.clone(), q(1, 1) + w]);
                s(high_light(r), occ, tile_param(r))
            }
            Family::Sliver => {
                // a, b, c in z = 1 and d just above their plane, above the triangle
                let k = r.range(1, 8) as u64;
                let d_z = f64::from_bits(1.0f64.to_bits() + k);
                let occ = OccluderDesc {
                    hull: false,
                    name: "occluder".into(),
                    vertices: vec![
                        ipt(0, 0, 1),
                        ipt(2, 0, 1),
                        ipt(0, 2, 1),
                        f64pt(0.5, 0.5, d_z),
                    ],
                    faces: vec![vec![0, 2, 1], vec![0, 1, 3], vec![1, 2, 3], vec![2, 0, 3]],
                };
                s(high_light(r), occ, tile_param(r))
            }
            Family::EdgeOn => {
                // q1 in the plane x = 1 of the box's side face, outside the box
                let (x, y) = (r.range(2, 6), r.range(-4, 5));
                let l = high_light(r);
                s(
                    ([q(1, 1), q(y, 1), q(3 + x, 1)], l.1),
                    unit_box(),
                    tile_param(r),
                )
            }
            Family::EdgeLine => {
                // on the vertical edge x = 1, y = 1 continued upward
                let k = r.range(1, 6);
                let l = high_light(r);
                s(
                    ([q(1, 1), q(1, 1), q(2 + k, 1)], l.1),
                    unit_box(),
                    tile_param(r),
                )
            }
            Family::ThroughVertex => {
                // the line through the top corner (1, 1, 2), away from the box
                let (a, b) = (r.range(1, 5), r.range(1, 5));
                let q1 = ipt(1 + a, 1 + b, 2 + a + b);
                let q2 = ipt(1 + 2 * a, 1 + 2 * b, 2 + 2 * (a + b));
                s((q1, q2), unit_box(), tile_param(r))
            }
            Family::PointLight => {
                let l = high_light(r);
                s((l.0.clone(), l.0), unit_box(), tile_param(r))
            }
            Family::Nested => {
                // a line through the box centre (1/2, 1/2, 3/2), both endpoints above it
                let (a, b, c) = (r.range(1, 4), r.range(1, 4), r.range(0, 3));
                let (dx, dy) = (q(a, 8), q(b - 2, 8));
                let at = |k: i64| {
                    [
                        q(1, 2) + dx.clone() * q(k, 1),
                        q(1, 2) + dy.clone() * q(k, 1),
                        q(3, 2) + q(k, 1),
                    ]
                };
                s((at(5 + c), at(8 + c)), unit_box(), tile_param(r))
            }
            Family::Parallel => {
                let (a, mut b) = distinct_light(high_light(r));
                b[2] = a[2].clone();
                s(distinct_light((a, b)), unit_box(), tile_param(r))
            }
            Family::CriticalUmbra => {
                // Unit box [0,1]^2 x [1,2], light at height 10 centred over it
                // along x: the umbra's x-range is [-x1/9, 1 + x1/9] for
                // q1 = (x1, 1/2, 10), q2 = (1 - x1, 1/2, 10), empty for
                // x1 < -9/2 and a segment at x1 = -9/2 (light length 10); k
                // moves x1 by k ulps (1 - x1 is exact: both in [4, 8)).
                let k = r.range(-3, 4);
                let x1 = f64::from_bits(((-4.5f64).to_bits() as i64 + k) as u64);
                let l = (f64pt(x1, 0.5, 10.0), f64pt(1.0 - x1, 0.5, 10.0));
                s(l, unit_box(), tile_param(r))
            }
            Family::Touching => {
                let (w, d, h) = (r.range(1, 5), r.range(1, 5), r.range(1, 6));
                s(
                    high_light(r),
                    cuboid(ipt(0, 0, 0), ipt(w, d, h)),
                    tile_param(r),
                )
            }
            Family::HugeTiny => {
                let k = if r.range(0, 2) == 0 {
                    r.range(380, 421)
                } else {
                    r.range(-420, -379)
                } as i32;
                let sc = pow2(k);
                let l = high_light(r);
                let mut d = family_scene(l.0, l.1, unit_box(), tile_param(r));
                let scale = |p: &mut P3| {
                    for c in p.iter_mut() {
                        *c = c.clone() * sc.clone();
                    }
                };
                scale(&mut d.light.q1);
                scale(&mut d.light.q2);
                d.occluders
                    .iter_mut()
                    .for_each(|o| o.vertices.iter_mut().for_each(scale));
                d.receivers
                    .iter_mut()
                    .for_each(|o| o.vertices.iter_mut().for_each(scale));
                Some(d)
            }
            Family::DecimalStrings => {
                let (a, b) = (r.range(1, 10), r.range(1, 10));
                let occ = cuboid(
                    [q(a, 10), q(b, 10), q(11, 10)],
                    [q(a + 7, 10), q(b + 3, 10), q(23, 10)],
                );
                s(high_light(r), occ, tile_param(r))
            }
            Family::Tall => {
                let (h, x, dy) = (r.range(11, 20), r.range(-8, -2), r.range(0, 3));
                let occ = cuboid(ipt(0, 0, 0), ipt(1, 1, h));
                s((ipt(x, 0, 3), ipt(x, 1 + dy, 4)), occ, tile_param(r))
            }
            Family::CrossingFloor => {
                let d = r.range(1, 4);
                let occ = cuboid(ipt(0, 0, -d), ipt(1, 1, 2));
                s(high_light(r), occ, tile_param(r))
            }
            Family::ClassroomA | Family::ClassroomB => {
                let (x, y) = (r.range(0, 256), r.range(0, 256));
                Some(classroom(self == Family::ClassroomB, x, y))
            }
        }
    }
}

/// A generated scene and the family it comes from. Its `Debug` prints the
/// scene as JSON, so a shrunk failure pastes into a file that `penumbra
/// shadow` runs.
#[derive(Clone, PartialEq)]
pub struct GenScene {
    /// The family it comes from.
    pub family: Family,
    /// The scene.
    pub desc: SceneDesc,
}

impl std::fmt::Debug for GenScene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "family {}: {}",
            self.family.name(),
            crate::io::pretty::to_pretty(&self.desc.to_json())
        )
    }
}

/// `count` valid scenes of a family, deterministic for a given `seed` (the
/// same on every machine): draws that give no valid scene are drawn again,
/// at most `50 count + 50` draws in all.
pub fn sample(family: Family, count: usize, seed: u64) -> Vec<GenScene> {
    let mut r = Rng::new(seed, family.name());
    let mut out = Vec::with_capacity(count);
    let mut tries = 0;
    while out.len() < count && tries < 50 * count + 50 {
        tries += 1;
        if let Some(desc) = family.draw(&mut r) {
            if Scene::from_desc(&desc).is_ok() {
                out.push(GenScene { family, desc });
            }
        }
    }
    out
}

// ------------------------------------------------------------ workloads

/// `u = 2^-53`, the unit of the classroom grid.
pub const CLASSROOM_UNIT: f64 = 1.0 / 9_007_199_254_740_992.0;

/// The classroom scenes at grid point `(x, y)`, `p = (0.5 + x u, 0.5 + y u)`,
/// `q = (12, 12)`, `r = (24, 24)`, from the orient2d example of Kettner,
/// Mehlhorn, Pion, Schirra and Yap, "Classroom examples of robustness
/// problems in geometric computations", Computational Geometry 40 (2008).
/// Every coordinate is a binary64 value, so the three kernels see the same
/// scene. The light is placed so that the central projection of a bottom
/// corner is computed exactly in binary64 (Sterbenz: each coordinate
/// difference is exact and `t = 1`), so the near-degeneracy reaches the
/// clipping unchanged.
///
/// * `a`: the box `[p, 1.5]^2 x [0, 1]` rests on the floor with its corner at
///   p; the receiver `(-24,-24) q r (-24,24)` has the edge q -> r, so
///   clipping evaluates `orient2d(q, r, p)`.
/// * `b` (the paper's own evaluation order, pivot p): the receiver triangle
///   `p r (-24,24)`; the box `[q, 13]^2 x [0, 1]` rests with its corner at q,
///   so clipping evaluates `orient2d(p, r, q)`, which binary64 computes as
///   exactly `-orient2d(p, q, r)` of the paper.
pub fn classroom(b: bool, x: i64, y: i64) -> SceneDesc {
    let px = 0.5 + x as f64 * CLASSROOM_UNIT;
    let py = 0.5 + y as f64 * CLASSROOM_UNIT;
    let at = |x: f64, y: f64| f64pt(x, y, 0.0);
    let (light, occluder, receiver) = if !b {
        (
            (f64pt(0.25, 0.375, 8.0), f64pt(0.375, 0.25, 8.0)),
            cuboid(f64pt(px, py, 0.0), f64pt(1.5, 1.5, 1.0)),
            vec![
                at(-24.0, -24.0),
                at(12.0, 12.0),
                at(24.0, 24.0),
                at(-24.0, 24.0),
            ],
        )
    } else {
        (
            (f64pt(8.0, 10.0, 20.0), f64pt(10.0, 7.0, 20.0)),
            cuboid(ipt(12, 12, 0), ipt(13, 13, 1)),
            vec![at(px, py), at(24.0, 24.0), at(-24.0, 24.0)],
        )
    };
    SceneDesc {
        light: LightDesc {
            q1: light.0,
            q2: light.1,
        },
        occluders: vec![occluder],
        receivers: vec![ReceiverDesc {
            plane_through: None,
            name: "receiver".into(),
            vertices: receiver,
        }],
        optics: Default::default(),
    }
}

/// Binary64 points on the sphere of radius 1 about `(0, 0, 3)` (a Fibonacci
/// lattice), taken as their exact values.
pub fn sphere_points(n: usize) -> Vec<Point3<Rational>> {
    (0..n)
        .map(|i| {
            let z = 1.0 - (2.0 * i as f64 + 1.0) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = i as f64 * 2.399_963_229_728_653;
            Point3::new(rf(r * phi.cos()), rf(r * phi.sin()), rf(3.0 + z))
        })
        .collect()
}

/// The three receivers of the size and count workloads: a large floor and
/// two tiles, in z = 0.
fn three_receivers() -> Vec<ReceiverDesc> {
    let f = rf;
    vec![
        rect("floor", f(-100.0), f(-100.0), f(100.0), f(100.0)),
        rect("tile-a", f(-0.5), f(-0.75), f(1.5), f(0.75)),
        rect("tile-b", f(-3.0), f(0.0), f(-0.25), f(3.0)),
    ]
}

/// The hull of `n` sphere points ([`sphere_points`]) over three receivers,
/// under the light `(-1, 1/4, 10)`-`(2, -1/2, 21/2)`. The hull is built and
/// validated once by [`convex_hull_3d`] and the scene assembled from it
/// directly (the light is far outside it).
pub fn sphere_scene(n: usize) -> Scene<Rational> {
    let poly = convex_hull_3d(&sphere_points(n), HullFaces::Merged)
        .expect("the hull of sphere points spans a volume");
    let point = |p: &P3| Point3::new(p[0].clone(), p[1].clone(), p[2].clone());
    Scene {
        light: Light {
            q1: point(&f64pt(-1.0, 0.25, 10.0)),
            q2: point(&f64pt(2.0, -0.5, 10.5)),
        },
        occluders: vec![Occluder {
            name: "sphere".into(),
            polyhedron: poly,
        }],
        receivers: three_receivers()
            .into_iter()
            .map(|r| {
                validate_receiver(&r.name, r.vertices.iter().map(point).collect())
                    .expect("a valid receiver")
            })
            .collect(),
        optics: Default::default(),
    }
}

/// `n` small boxes (dyadic coordinates, multiples of 1/64) between the floor
/// and the light, over a floor and two tiles.
pub fn boxes_scene(n: usize, seed: u64) -> SceneDesc {
    let mut r = Rng::new(seed, "boxes");
    let d = |v: i64| q(v, 64);
    let occluders = (0..n)
        .map(|i| {
            let (x, y, z) = (r.range(-640, 640), r.range(-640, 640), r.range(64, 256));
            let (w, l, h) = (r.range(8, 64), r.range(8, 64), r.range(8, 64));
            let mut o = cuboid([d(x), d(y), d(z)], [d(x + w), d(y + l), d(z + h)]);
            o.name = format!("box{i}");
            o
        })
        .collect();
    SceneDesc {
        light: LightDesc {
            q1: f64pt(-3.0, -2.0, 12.0),
            q2: f64pt(4.0, 3.0, 12.5),
        },
        occluders,
        receivers: vec![
            floor(1000),
            rect("tile-a", q(-5, 1), q(-5, 1), q(5, 1), q(5, 1)),
            rect("tile-b", q(3, 2), q(-20, 1), q(20, 1), q(7, 2)),
        ],
        optics: Default::default(),
    }
}

/// `n` hull occluders of 22 vertices each over one floor: on a grid of
/// cells 2 apart, each the exact hull of 22 binary64 points on a sphere of
/// radius 0.4 to 0.7 (a Fibonacci lattice, turned and scaled per occluder)
/// translated exactly to its cell. The translation makes most x coordinates
/// dyadic rationals that binary64 cannot hold (about a third of all
/// coordinates); y and z stay binary64. The light spans the grid from
/// above.
pub fn hulls_scene(n: usize, seed: u64) -> SceneDesc {
    hulls_scene_of(n, 22, seed)
}

/// [`hulls_scene`] with hulls of `points` points each (at least 4; the
/// same occluder positions, sizes and light for every `points`): the
/// regions bench's series against the vertices at a fixed occluder count.
pub fn hulls_scene_of(n: usize, points: usize, seed: u64) -> SceneDesc {
    let points = points.max(4);
    let mut r = Rng::new(seed, "hulls");
    let side = (n as f64).sqrt().ceil().max(1.0) as i64;
    let half = side; // cells 2 apart: the grid spans [-side, side]
    let occluders = (0..n)
        .map(|i| {
            let (cx, cy) = (
                2 * (i as i64 % side) - half + 1,
                2 * (i as i64 / side) - half + 1,
            );
            let radius = r.unit(0.4, 0.7);
            let turn = r.unit(0.0, std::f64::consts::TAU);
            let z0 = r.unit(2.0, 4.0);
            let pts: Vec<P3> = (0..points)
                .map(|k| {
                    let z = 1.0 - (2.0 * k as f64 + 1.0) / points as f64;
                    let ring = (1.0 - z * z).sqrt();
                    let phi = turn + k as f64 * 2.399_963_229_728_653;
                    let (x, y) = (radius * ring * phi.cos(), radius * ring * phi.sin());
                    // y rounded to a multiple of 2^-30 stays binary64 after the shift
                    let y = (y * (1u64 << 30) as f64).round() / (1u64 << 30) as f64;
                    [rf(x) + q(cx, 1), rf(y) + q(cy, 1), rf(z0 + radius * z)]
                })
                .collect();
            let mut o = mesh_of(&pts, HullFaces::Merged).expect("sphere points span a volume");
            o.name = format!("hull{i}");
            o
        })
        .collect();
    let h = (half + 2) as f64;
    SceneDesc {
        light: LightDesc {
            q1: f64pt(-0.5 * h, -0.25 * h, 12.0),
            q2: f64pt(0.5 * h, 0.25 * h, 12.5),
        },
        occluders,
        receivers: vec![rect(
            "floor",
            q(-4 * (half + 2), 1),
            q(-4 * (half + 2), 1),
            q(4 * (half + 2), 1),
            q(4 * (half + 2), 1),
        )],
        optics: Default::default(),
    }
}

// ------------------------------------------------------------ building blocks

type P3 = [Rational; 3];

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

fn ipt(x: i64, y: i64, z: i64) -> P3 {
    [q(x, 1), q(y, 1), q(z, 1)]
}

fn rf(v: f64) -> Rational {
    Rational::from_float(v).unwrap_or_default()
}

fn f64pt(x: f64, y: f64, z: f64) -> P3 {
    [rf(x), rf(y), rf(z)]
}

/// The faces of a box whose vertices are numbered as in [`cuboid`]: bottom
/// 0-3 and top 4-7, each counter-clockwise seen from above, vertex `i + 4`
/// above vertex `i`; the faces counter-clockwise seen from outside.
pub const BOX_FACES: [[usize; 4]; 6] = [
    [0, 3, 2, 1],
    [4, 5, 6, 7],
    [0, 1, 5, 4],
    [1, 2, 6, 5],
    [2, 3, 7, 6],
    [3, 0, 4, 7],
];

/// The box `[lo, hi]` (`lo < hi` in every coordinate), named `occluder`.
pub fn cuboid(lo: [Rational; 3], hi: [Rational; 3]) -> OccluderDesc {
    let [x0, y0, z0] = lo;
    let [x1, y1, z1] = hi;
    let c = |x: &Rational, y: &Rational, z: &Rational| [x.clone(), y.clone(), z.clone()];
    OccluderDesc {
        hull: false,
        name: "occluder".into(),
        vertices: vec![
            c(&x0, &y0, &z0),
            c(&x1, &y0, &z0),
            c(&x1, &y1, &z0),
            c(&x0, &y1, &z0),
            c(&x0, &y0, &z1),
            c(&x1, &y0, &z1),
            c(&x1, &y1, &z1),
            c(&x0, &y1, &z1),
        ],
        faces: BOX_FACES.iter().map(|f| f.to_vec()).collect(),
    }
}

fn unit_box() -> OccluderDesc {
    cuboid(ipt(0, 0, 1), ipt(1, 1, 2))
}

fn rect(name: &str, x0: Rational, y0: Rational, x1: Rational, y1: Rational) -> ReceiverDesc {
    let z = q(0, 1);
    ReceiverDesc {
        plane_through: None,
        name: name.into(),
        vertices: vec![
            [x0.clone(), y0.clone(), z.clone()],
            [x1.clone(), y0, z.clone()],
            [x1, y1.clone(), z.clone()],
            [x0, y1, z],
        ],
    }
}

fn floor(half: i64) -> ReceiverDesc {
    rect("floor", q(-half, 1), q(-half, 1), q(half, 1), q(half, 1))
}

fn tile((cx, cy, r): (i64, i64, i64)) -> ReceiverDesc {
    rect(
        "tile",
        q(cx - r, 2),
        q(cy - r, 2),
        q(cx + r, 2),
        q(cy + r, 2),
    )
}

fn family_scene(q1: P3, q2: P3, occ: OccluderDesc, t: (i64, i64, i64)) -> SceneDesc {
    SceneDesc {
        light: LightDesc { q1, q2 },
        occluders: vec![occ],
        receivers: vec![floor(1000), tile(t)],
        optics: Default::default(),
    }
}

/// The exact hull of the points as an occluder, or `None` when they span no
/// volume.
/// The merged hull of 4 to `below - 1` points drawn by `point` (the count
/// first, then the points in order).
fn random_hull<R: Draw + ?Sized>(
    r: &mut R,
    below: i64,
    mut point: impl FnMut(&mut R) -> P3,
) -> Option<OccluderDesc> {
    let n = r.range(4, below);
    let pts: Vec<P3> = (0..n).map(|_| point(r)).collect();
    mesh_of(&pts, HullFaces::Merged)
}

fn mesh_of(points: &[P3], faces: HullFaces) -> Option<OccluderDesc> {
    let pts: Vec<Point3<Rational>> = points
        .iter()
        .map(|p| Point3::new(p[0].clone(), p[1].clone(), p[2].clone()))
        .collect();
    let poly = convex_hull_3d(&pts, faces).ok()?;
    Some(OccluderDesc {
        hull: false,
        name: "occluder".into(),
        vertices: poly
            .vertices()
            .iter()
            .map(|v| [v.x.clone(), v.y.clone(), v.z.clone()])
            .collect(),
        faces: poly.faces().iter().map(|f| f.vertices.to_vec()).collect(),
    })
}

/// A light high above the unit box, from small integer parameters.
fn high_light(r: &mut impl Draw) -> (P3, P3) {
    let (a, b, c, d, dz) = (
        r.range(-8, 9),
        r.range(-8, 9),
        r.range(-8, 9),
        r.range(-8, 9),
        r.range(0, 3),
    );
    (
        [q(a, 2), q(b, 2), q(10, 1)],
        [q(c, 2), q(d, 2), q(10 + dz, 1)],
    )
}

fn tile_param(r: &mut impl Draw) -> (i64, i64, i64) {
    (r.range(-12, 13), r.range(-12, 13), r.range(1, 6))
}

fn distinct_light(l: (P3, P3)) -> (P3, P3) {
    if l.0 == l.1 {
        let mut b = l.1.clone();
        b[0] += q(1, 1);
        (l.0, b)
    } else {
        l
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every point of a `hulls_scene_of` hull is a vertex of it (points of
    /// a sphere, all extreme), the occluders sit where `hulls_scene` puts
    /// them whatever the point count, and 22 points is `hulls_scene`.
    #[test]
    fn hulls_of_m_points_have_m_vertices_in_the_same_places() {
        let centre = |d: &SceneDesc, i: usize| {
            let vs = &d.occluders[i].vertices;
            let n = Rational::from_integer((vs.len() as i64).into());
            let sum = |k: usize| vs.iter().map(|v| v[k].clone()).sum::<Rational>() / &n;
            (sum(0).round(), sum(1).round())
        };
        let base = hulls_scene(3, 5);
        for m in [4, 6, 12, 32] {
            let d = hulls_scene_of(3, m, 5);
            assert_eq!(d.occluders.len(), 3);
            assert_eq!(d.light.q1, base.light.q1);
            for (i, o) in d.occluders.iter().enumerate() {
                assert_eq!(o.vertices.len(), m, "{m} points, hull {i}");
                assert_eq!(centre(&d, i), centre(&base, i), "{m} points, hull {i}");
            }
        }
        let d22 = hulls_scene_of(3, 22, 5);
        assert_eq!(d22.occluders[2].vertices, base.occluders[2].vertices);
    }

    #[test]
    fn names_are_unique_and_found() {
        for (i, f) in Family::ALL.iter().enumerate() {
            assert_eq!(Family::from_name(f.name()), Some(*f));
            assert!(Family::ALL[..i].iter().all(|g| g.name() != f.name()));
        }
        assert_eq!(Family::from_name("no-such-family"), None);
    }

    #[test]
    fn the_tape_maps_monotonically_and_stays_in_range() {
        let vals = [0, 1, u64::MAX / 3, u64::MAX / 2, u64::MAX - 1, u64::MAX];
        let mut last = i64::MIN;
        for v in vals {
            let x = Tape::new(&[v]).range(-8, 9);
            assert!((-8..9).contains(&x), "{v} -> {x}");
            assert!(x >= last, "not monotone at {v}");
            last = x;
        }
        assert_eq!(Tape::new(&[]).range(-8, 9), -8);
        assert_eq!(Tape::new(&[u64::MAX]).range(-8, 9), 8);
        let u = Tape::new(&[u64::MAX]).unit(1.0, 6.0);
        assert!((1.0..6.0).contains(&u));
    }

    #[test]
    fn every_family_samples_valid_scenes_deterministically() {
        for &f in Family::ALL {
            let a = sample(f, 3, 7);
            assert_eq!(a.len(), 3, "family {}", f.name());
            assert_eq!(a, sample(f, 3, 7), "family {} not deterministic", f.name());
            assert!(a.iter().all(|g| g.family == f));
        }
    }

    #[test]
    fn an_all_zero_tape_gives_the_smallest_scene() {
        // random-hull at the low end of every range: four copies of the
        // point (-6, -6, 1), which span no volume
        assert!(Family::RandomHull.draw(&mut Tape::new(&[])).is_none());
        // flat at k = 1: a box of height 1/2 (the least k of 1..41)
        let d = Family::Flat.draw(&mut Tape::new(&[])).expect("a box");
        let zs: Vec<&Rational> = d.occluders[0].vertices.iter().map(|v| &v[2]).collect();
        assert!(zs.contains(&&q(3, 2)) && zs.contains(&&q(1, 1)));
    }
}
