//! Shared inputs and invariant checks of the penumbra fuzz targets.
//!
//! Every target is a thin wrapper around one `check_*` function here, so a
//! crashing input can be replayed from a test (`fuzz/tests/regressions.rs`)
//! without libFuzzer. The structured inputs ([`SmallScene`], [`Classify`])
//! print, with `{:?}`, as Rust constructor syntax: with
//! `use penumbra_fuzz::*;` in scope the printed text is an expression that
//! rebuilds the input, e.g.
//!
//! ```
//! use penumbra_fuzz::*;
//! let input = SmallScene {
//!     shape: Shape::Cuboid { x: [H(0), H(2)], y: [H(0), H(2)], z: [Z(2), Z(4)] },
//!     shear: None,
//!     bump: None,
//!     edit: None,
//!     light: LightSpec { q1: LP(L(0), L(0), LZ(12)), kind: LightKind::Parallel(L(4), L(0)) },
//!     small: SmallRec { cx: L(0), cy: L(0), r: 2, z: Z(0), triangle: false, flipped: false },
//! };
//! check_small_scene(&input);
//! ```
//!
//! Coordinates come from tiny sets of integers and halves (`H(n)` is `n / 2`)
//! so that coplanar and collinear configurations, light endpoints in face
//! planes, lights through vertices and lights parallel to the floor are
//! frequent.

use arbitrary::{Arbitrary, Result as AResult, Unstructured};
use penumbra::io::scene::{parse_scene, LightDesc, OccluderDesc, ReceiverDesc, SceneDesc};
use penumbra::kernel::constructions::central_projection;
use penumbra::kernel::{Point2, Point3, Rational, Scalar, Sign};
use penumbra::{scene_shadows, Case, Construction, ConvexPolyhedron, PairShadow, Scene, SceneProblem};
use penumbra::model::{contains, is_canonical_convex, region_contains};
use penumbra::testing::verify;
use penumbra::shadow::{classify_direct, hidden_interval, lift_canonical, silhouette, Hidden, PointClass, SilhouetteError};
use std::cell::RefCell;
use std::cmp::Ordering;
use std::fmt;

// ---------------------------------------------------------------------------
// Crash context: print the input (as Debug) when a check panics.

thread_local! {
    static CONTEXT: RefCell<Option<Box<dyn fmt::Debug>>> = const { RefCell::new(None) };
}

/// Runs `f` with a copy of `input` registered as the current input: if `f`
/// panics, the panic hook prints the input's `Debug` (Rust constructor
/// syntax) before the libFuzzer hook aborts. Formatting happens only on panic.
pub fn with_input<T: fmt::Debug + Clone + 'static>(input: &T, f: impl FnOnce()) {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            CONTEXT.with(|c| {
                if let Ok(c) = c.try_borrow() {
                    if let Some(input) = c.as_ref() {
                        eprintln!("\n==== penumbra-fuzz input (Debug) ====\n{input:?}\n====");
                    }
                }
            });
            previous(info);
        }));
    });
    struct Reset;
    impl Drop for Reset {
        fn drop(&mut self) {
            CONTEXT.with(|c| *c.borrow_mut() = None);
        }
    }
    CONTEXT.with(|c| *c.borrow_mut() = Some(Box::new(input.clone())));
    let _reset = Reset;
    f();
}

// ---------------------------------------------------------------------------
// Numbers.

/// `n / d` as an exact rational.
pub fn q(n: i64, d: i64) -> Rational {
    Rational::new(n.into(), d.into())
}

fn p3(x: Rational, y: Rational, z: Rational) -> Point3<Rational> {
    Point3::new(x, y, z)
}

fn arr(p: &Point3<Rational>) -> [Rational; 3] {
    [p.x.clone(), p.y.clone(), p.z.clone()]
}

fn pt(a: &[Rational; 3]) -> Point3<Rational> {
    p3(a[0].clone(), a[1].clone(), a[2].clone())
}

macro_rules! small_int {
    ($(#[$m:meta])* $name:ident: $lo:expr, $hi:expr) => {
        $(#[$m])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub struct $name(pub i8);
        impl<'a> Arbitrary<'a> for $name {
            fn arbitrary(u: &mut Unstructured<'a>) -> AResult<Self> {
                Ok($name(u.int_in_range($lo..=$hi)?))
            }
            fn size_hint(_depth: usize) -> (usize, Option<usize>) {
                (1, Some(1))
            }
        }
    };
}

small_int!(
    /// Occluder x or y: `H(n)` is `n / 2`, generated with `n` in -4..=4.
    H: -4, 4
);
small_int!(
    /// Occluder height: `Z(n)` is `n / 2`, generated with `n` in -1..=7
    /// (mostly between the floor and the light, sometimes crossing either).
    Z: -1, 7
);
small_int!(
    /// Light x or y (and receiver centre): `L(n)` is `n / 2`, `n` in -8..=8.
    L: -8, 8
);
small_int!(
    /// Light height: `LZ(n)` is `n / 2`, generated with `n` in 4..=12.
    LZ: 4, 12
);
small_int!(
    /// Numerator of a free floor point coordinate, -40..=40.
    Num: -40, 40
);
small_int!(
    /// Denominator of a free floor point coordinate, 1..=12.
    Den: 1, 12
);
small_int!(
    /// A parameter `T8(n)` = `n / 8`, `n` in 0..=8.
    T8: 0, 8
);

macro_rules! halves {
    ($($name:ident),*) => {$(
        impl $name {
            /// The value `n / 2`.
            pub fn value(self) -> Rational {
                q(self.0 as i64, 2)
            }
        }
    )*};
}
halves!(H, Z, L, LZ);

/// An occluder vertex.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Arbitrary)]
pub struct P(pub H, pub H, pub Z);

impl P {
    fn point(self) -> Point3<Rational> {
        p3(self.0.value(), self.1.value(), self.2.value())
    }
}

/// A light endpoint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Arbitrary)]
pub struct LP(pub L, pub L, pub LZ);

impl LP {
    fn point(self) -> Point3<Rational> {
        p3(self.0.value(), self.1.value(), self.2.value())
    }
}

// ---------------------------------------------------------------------------
// Small polyhedra.

/// The base shape of the occluder.
#[derive(Clone, Copy, PartialEq, Eq, Arbitrary)]
pub enum Shape {
    /// Axis-aligned box; each pair is sorted (equal ends give a degenerate box).
    Cuboid {
        /// x range.
        x: [H; 2],
        /// y range.
        y: [H; 2],
        /// z range.
        z: [Z; 2],
    },
    /// Tetrahedron, faces oriented by the sign of its volume (flat ones kept).
    Tetra([P; 4]),
    /// Prism over the points `(t, t^2 / 4)` for the first `3 + count % 4`
    /// values of `ts` (sorted, duplicates dropped), between heights `z`.
    Prism {
        /// Parameters t.
        ts: [H; 6],
        /// How many of `ts` to use, `3 + count % 4`.
        count: u8,
        /// Heights (sorted).
        z: [Z; 2],
    },
    /// Rectangle base at height `z` (x, y sorted) and an apex.
    Pyramid {
        /// x range of the base.
        x: [H; 2],
        /// y range of the base.
        y: [H; 2],
        /// Height of the base.
        z: Z,
        /// The apex (below the base gives an inward-oriented pyramid).
        apex: P,
    },
    /// Two tetrahedra glued on the triangle `tri`, with apexes `apexes[0]`
    /// (whose side orients the faces) and `apexes[1]`. Every face is a
    /// triangle, so faces are always planar and convex, but the solid is
    /// convex only when the apexes lie on opposite sides appropriately:
    /// this exercises the convexity and orientation rules.
    Bipyramid {
        /// The shared triangle.
        tri: [P; 3],
        /// The two apexes.
        apexes: [P; 2],
    },
}

impl fmt::Debug for Shape {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Shape::Cuboid { x, y, z } => f
                .debug_struct("Shape::Cuboid")
                .field("x", x)
                .field("y", y)
                .field("z", z)
                .finish(),
            Shape::Tetra(p) => f.debug_tuple("Shape::Tetra").field(p).finish(),
            Shape::Prism { ts, count, z } => f
                .debug_struct("Shape::Prism")
                .field("ts", ts)
                .field("count", count)
                .field("z", z)
                .finish(),
            Shape::Pyramid { x, y, z, apex } => f
                .debug_struct("Shape::Pyramid")
                .field("x", x)
                .field("y", y)
                .field("z", z)
                .field("apex", apex)
                .finish(),
            Shape::Bipyramid { tri, apexes } => f
                .debug_struct("Shape::Bipyramid")
                .field("tri", tri)
                .field("apexes", apexes)
                .finish(),
        }
    }
}

/// Shear `x += sx * z`, `y += sy * z` (keeps planarity and convexity).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Arbitrary)]
pub struct Shear {
    /// x per unit of height.
    pub sx: H,
    /// y per unit of height.
    pub sy: H,
}

/// Moves one vertex (`vertex % count`) by `by`: often breaks planarity or
/// convexity, so it exercises validation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Arbitrary)]
pub struct Bump {
    /// Vertex (modulo the vertex count).
    pub vertex: u8,
    /// Displacement.
    pub by: [H; 3],
}

/// A change of the face lists (indices taken modulo the counts).
#[derive(Clone, Copy, PartialEq, Eq, Arbitrary)]
pub enum FaceEdit {
    /// Reverse one face loop (inconsistent orientation).
    Reverse(u8),
    /// Rotate one face loop (still valid).
    Rotate(u8, u8),
    /// Remove one face (open edges).
    Drop(u8),
    /// Set one index of one face to `to % (vertex count + 1)`.
    Retarget {
        /// Face.
        face: u8,
        /// Position in the face.
        pos: u8,
        /// New index (may be out of range).
        to: u8,
    },
}

impl fmt::Debug for FaceEdit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FaceEdit::Reverse(a) => f.debug_tuple("FaceEdit::Reverse").field(a).finish(),
            FaceEdit::Rotate(a, b) => f.debug_tuple("FaceEdit::Rotate").field(a).field(b).finish(),
            FaceEdit::Drop(a) => f.debug_tuple("FaceEdit::Drop").field(a).finish(),
            FaceEdit::Retarget { face, pos, to } => f
                .debug_struct("FaceEdit::Retarget")
                .field("face", face)
                .field("pos", pos)
                .field("to", to)
                .finish(),
        }
    }
}

/// The second light endpoint.
#[derive(Clone, Copy, PartialEq, Eq, Arbitrary)]
pub enum LightKind {
    /// Point light: q2 = q1.
    Point,
    /// q2 = (x, y, height of q1): light parallel to the floor.
    Parallel(L, L),
    /// Any q2.
    Free(LP),
}

impl fmt::Debug for LightKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LightKind::Point => f.write_str("LightKind::Point"),
            LightKind::Parallel(x, y) => f
                .debug_tuple("LightKind::Parallel")
                .field(x)
                .field(y)
                .finish(),
            LightKind::Free(p) => f.debug_tuple("LightKind::Free").field(p).finish(),
        }
    }
}

/// The light.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Arbitrary)]
pub struct LightSpec {
    /// First endpoint.
    pub q1: LP,
    /// How the second endpoint is chosen.
    pub kind: LightKind,
}

impl LightSpec {
    /// The two endpoints.
    pub fn endpoints(&self) -> (Point3<Rational>, Point3<Rational>) {
        let q1 = self.q1.point();
        let q2 = match self.kind {
            LightKind::Point => q1.clone(),
            LightKind::Parallel(x, y) => p3(x.value(), y.value(), q1.z.clone()),
            LightKind::Free(p) => p.point(),
        };
        (q1, q2)
    }
}

/// The small receiver: a square of half-size `r / 2` (or a triangle) centred
/// at `(cx, cy)`, horizontal at height `z`, counter-clockwise from above
/// unless `flipped` (then its lit side faces down: `facing-away`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SmallRec {
    /// Centre x.
    pub cx: L,
    /// Centre y.
    pub cy: L,
    /// Half-size in halves, 1..=8.
    pub r: u8,
    /// Height (mostly 0, the floor's plane).
    pub z: Z,
    /// Triangle instead of square.
    pub triangle: bool,
    /// Clockwise from above.
    pub flipped: bool,
}

impl<'a> Arbitrary<'a> for SmallRec {
    fn arbitrary(u: &mut Unstructured<'a>) -> AResult<Self> {
        Ok(SmallRec {
            cx: L::arbitrary(u)?,
            cy: L::arbitrary(u)?,
            r: u.int_in_range(1..=8)?,
            z: if u.ratio(3, 4)? {
                Z(0)
            } else {
                Z(u.int_in_range(1..=4)?)
            },
            triangle: u.ratio(1, 4)?,
            flipped: u.ratio(1, 8)?,
        })
    }
}

/// A scene of one small occluder, the floor `[-60, 60]^2` at z = 0 and a
/// small receiver, under a light on a small grid above.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SmallScene {
    /// Base shape.
    pub shape: Shape,
    /// Optional shear.
    pub shear: Option<Shear>,
    /// Optional vertex displacement.
    pub bump: Option<Bump>,
    /// Optional face-list change.
    pub edit: Option<FaceEdit>,
    /// The light.
    pub light: LightSpec,
    /// The small receiver.
    pub small: SmallRec,
}

impl<'a> Arbitrary<'a> for SmallScene {
    fn arbitrary(u: &mut Unstructured<'a>) -> AResult<Self> {
        Ok(SmallScene {
            shape: Shape::arbitrary(u)?,
            shear: if u.ratio(1, 3)? {
                Some(Shear::arbitrary(u)?)
            } else {
                None
            },
            bump: if u.ratio(1, 6)? {
                Some(Bump::arbitrary(u)?)
            } else {
                None
            },
            edit: if u.ratio(1, 8)? {
                Some(FaceEdit::arbitrary(u)?)
            } else {
                None
            },
            light: LightSpec::arbitrary(u)?,
            small: SmallRec::arbitrary(u)?,
        })
    }
}

/// Vertices and faces of an occluder.
pub type Mesh = (Vec<Point3<Rational>>, Vec<Vec<usize>>);

fn sorted<T: Ord + Copy>(a: [T; 2]) -> [T; 2] {
    if a[0] <= a[1] {
        a
    } else {
        [a[1], a[0]]
    }
}

impl Shape {
    /// The shape's vertices and faces (before shear, bump and edit).
    pub fn mesh(&self) -> Mesh {
        match *self {
            Shape::Cuboid { x, y, z } => {
                let [x0, x1] = sorted(x).map(H::value);
                let [y0, y1] = sorted(y).map(H::value);
                let [z0, z1] = sorted(z).map(Z::value);
                let mut v = Vec::new();
                for zz in [&z0, &z1] {
                    for (xx, yy) in [(&x0, &y0), (&x1, &y0), (&x1, &y1), (&x0, &y1)] {
                        v.push(p3(xx.clone(), yy.clone(), zz.clone()));
                    }
                }
                let f = vec![
                    vec![0, 3, 2, 1],
                    vec![4, 5, 6, 7],
                    vec![0, 1, 5, 4],
                    vec![1, 2, 6, 5],
                    vec![2, 3, 7, 6],
                    vec![3, 0, 4, 7],
                ];
                (v, f)
            }
            Shape::Tetra(ps) => {
                let v: Vec<Point3<Rational>> = ps.iter().map(|p| p.point()).collect();
                let vol = v[1]
                    .sub(&v[0])
                    .cross(&v[2].sub(&v[0]))
                    .dot(&v[3].sub(&v[0]));
                let f = if vol.sign() == Sign::Negative {
                    vec![vec![0, 1, 2], vec![0, 3, 1], vec![1, 3, 2], vec![0, 2, 3]]
                } else {
                    vec![vec![0, 2, 1], vec![0, 1, 3], vec![1, 2, 3], vec![0, 3, 2]]
                };
                (v, f)
            }
            Shape::Prism { ts, count, z } => {
                let mut t: Vec<i8> = ts[..3 + (count % 4) as usize].iter().map(|h| h.0).collect();
                t.sort();
                t.dedup();
                let [z0, z1] = sorted(z).map(Z::value);
                let n = t.len();
                let mut v = Vec::new();
                for zz in [&z0, &z1] {
                    for &ti in &t {
                        let ti = ti as i64;
                        v.push(p3(q(ti, 2), q(ti * ti, 16), zz.clone()));
                    }
                }
                let mut f = vec![(0..n).rev().collect::<Vec<_>>(), (n..2 * n).collect()];
                for i in 0..n {
                    let j = (i + 1) % n;
                    f.push(vec![i, j, n + j, n + i]);
                }
                (v, f)
            }
            Shape::Pyramid { x, y, z, apex } => {
                let [x0, x1] = sorted(x).map(H::value);
                let [y0, y1] = sorted(y).map(H::value);
                let zz = z.value();
                let mut v: Vec<Point3<Rational>> = [(&x0, &y0), (&x1, &y0), (&x1, &y1), (&x0, &y1)]
                    .iter()
                    .map(|(a, b)| p3((*a).clone(), (*b).clone(), zz.clone()))
                    .collect();
                v.push(apex.point());
                let f = vec![
                    vec![0, 3, 2, 1],
                    vec![0, 1, 4],
                    vec![1, 2, 4],
                    vec![2, 3, 4],
                    vec![3, 0, 4],
                ];
                (v, f)
            }
            Shape::Bipyramid { tri, apexes } => {
                let v: Vec<Point3<Rational>> =
                    tri.iter().chain(apexes.iter()).map(|p| p.point()).collect();
                // orient the triangle (0, 1, 2) so that apex 3 is outside it
                let vol = v[1]
                    .sub(&v[0])
                    .cross(&v[2].sub(&v[0]))
                    .dot(&v[3].sub(&v[0]));
                let (a, b, c) = if vol.sign() == Sign::Negative {
                    (0, 2, 1)
                } else {
                    (0, 1, 2)
                };
                // (a, b, c) counter-clockwise seen from apex 3
                let f = vec![
                    vec![a, b, 3],
                    vec![b, c, 3],
                    vec![c, a, 3],
                    vec![b, a, 4],
                    vec![c, b, 4],
                    vec![a, c, 4],
                ];
                (v, f)
            }
        }
    }
}

impl SmallScene {
    /// The occluder after shear, bump and face edit.
    pub fn mesh(&self) -> Mesh {
        let (mut v, mut f) = self.shape.mesh();
        if let Some(Shear { sx, sy }) = self.shear {
            for p in v.iter_mut() {
                let x = p.x.clone() + sx.value() * p.z.clone();
                let y = p.y.clone() + sy.value() * p.z.clone();
                *p = p3(x, y, p.z.clone());
            }
        }
        if let Some(Bump { vertex, by }) = self.bump {
            if !v.is_empty() {
                let k = vertex as usize % v.len();
                v[k] = v[k].add(&p3(by[0].value(), by[1].value(), by[2].value()));
            }
        }
        if let Some(edit) = self.edit {
            let nf = f.len();
            let nv = v.len();
            if nf > 0 {
                match edit {
                    FaceEdit::Reverse(i) => f[i as usize % nf].reverse(),
                    FaceEdit::Rotate(i, k) => {
                        let face = &mut f[i as usize % nf];
                        let m = face.len();
                        if m > 0 {
                            face.rotate_left(k as usize % m);
                        }
                    }
                    FaceEdit::Drop(i) => {
                        f.remove(i as usize % nf);
                    }
                    FaceEdit::Retarget { face, pos, to } => {
                        let face = &mut f[face as usize % nf];
                        let m = face.len();
                        if m > 0 {
                            face[pos as usize % m] = to as usize % (nv + 1);
                        }
                    }
                }
            }
        }
        (v, f)
    }

    /// The receivers: the floor, then the small receiver.
    pub fn receivers(&self) -> Vec<ReceiverDesc> {
        let floor = [(-60, -60), (60, -60), (60, 60), (-60, 60)]
            .iter()
            .map(|&(x, y)| [q(x, 1), q(y, 1), q(0, 1)])
            .collect();
        let s = self.small;
        let (cx, cy, r, z) = (s.cx.0 as i64, s.cy.0 as i64, s.r as i64, s.z.value());
        let corners: Vec<(i64, i64)> = if s.triangle {
            vec![(cx - r, cy - r), (cx + r, cy - r), (cx, cy + r)]
        } else {
            vec![
                (cx - r, cy - r),
                (cx + r, cy - r),
                (cx + r, cy + r),
                (cx - r, cy + r),
            ]
        };
        let mut small: Vec<[Rational; 3]> = corners
            .iter()
            .map(|&(x, y)| [q(x, 2), q(y, 2), z.clone()])
            .collect();
        if s.flipped {
            small.reverse();
        }
        vec![
            ReceiverDesc {
                name: "floor".into(),
                vertices: floor,
            },
            ReceiverDesc {
                name: "small".into(),
                vertices: small,
            },
        ]
    }

    /// The scene description (not yet validated).
    pub fn desc(&self) -> SceneDesc {
        let (q1, q2) = self.light.endpoints();
        let (v, f) = self.mesh();
        SceneDesc {
            light: LightDesc {
                q1: arr(&q1),
                q2: arr(&q2),
            },
            occluders: vec![OccluderDesc {
                name: "occluder".into(),
                vertices: v.iter().map(arr).collect(),
                faces: f,
            }],
            receivers: self.receivers(),
            optics: Default::default(),
        }
    }
}

// ---------------------------------------------------------------------------
// Classification points.

/// A point on the floor z = 0.
#[derive(Clone, Copy, PartialEq, Eq, Arbitrary)]
pub enum FloorPoint {
    /// `(x / den, y / den)`.
    Free {
        /// Numerator of x.
        x: Num,
        /// Numerator of y.
        y: Num,
        /// Common denominator.
        den: Den,
    },
    /// The image of occluder vertex `vertex % count` seen from q1 (or q2):
    /// a vertex of C1' (C2') when that vertex is on the silhouette.
    Shadow {
        /// Vertex (modulo the count).
        vertex: u8,
        /// Project from q2 instead of q1.
        from_q2: bool,
    },
    /// The point `(1 - t) A + t B` between two images as in `Shadow`.
    Between {
        /// First vertex.
        a: u8,
        /// Second vertex.
        b: u8,
        /// Project a (b) from q2 instead of q1.
        from_q2: [bool; 2],
        /// Parameter.
        t: T8,
    },
    /// The point below occluder vertex `vertex % count`.
    Foot(u8),
}

impl fmt::Debug for FloorPoint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FloorPoint::Free { x, y, den } => f
                .debug_struct("FloorPoint::Free")
                .field("x", x)
                .field("y", y)
                .field("den", den)
                .finish(),
            FloorPoint::Shadow { vertex, from_q2 } => f
                .debug_struct("FloorPoint::Shadow")
                .field("vertex", vertex)
                .field("from_q2", from_q2)
                .finish(),
            FloorPoint::Between { a, b, from_q2, t } => f
                .debug_struct("FloorPoint::Between")
                .field("a", a)
                .field("b", b)
                .field("from_q2", from_q2)
                .field("t", t)
                .finish(),
            FloorPoint::Foot(v) => f.debug_tuple("FloorPoint::Foot").field(v).finish(),
        }
    }
}

/// Input of the `classification` target: a small scene and floor points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Arbitrary)]
pub struct Classify {
    /// The scene.
    pub scene: SmallScene,
    /// Points on the floor.
    pub points: [FloorPoint; 6],
}

impl FloorPoint {
    /// The point in space (on z = 0), if it exists.
    pub fn resolve(
        &self,
        verts: &[Point3<Rational>],
        q1: &Point3<Rational>,
        q2: &Point3<Rational>,
    ) -> Option<Point3<Rational>> {
        let floor = penumbra::kernel::constructions::Plane {
            normal: p3(q(0, 1), q(0, 1), q(1, 1)),
            offset: q(0, 1),
        };
        let image = |k: u8, from_q2: bool| {
            if verts.is_empty() {
                return None;
            }
            let v = &verts[k as usize % verts.len()];
            central_projection(&floor, if from_q2 { q2 } else { q1 }, v)
        };
        match *self {
            FloorPoint::Free { x, y, den } => Some(p3(
                q(x.0 as i64, den.0 as i64),
                q(y.0 as i64, den.0 as i64),
                q(0, 1),
            )),
            FloorPoint::Shadow { vertex, from_q2 } => image(vertex, from_q2),
            FloorPoint::Between { a, b, from_q2, t } => {
                let pa = image(a, from_q2[0])?;
                let pb = image(b, from_q2[1])?;
                Some(pa.add(&pb.sub(&pa).scale(&q(t.0 as i64, 8))))
            }
            FloorPoint::Foot(k) => {
                if verts.is_empty() {
                    return None;
                }
                let v = &verts[k as usize % verts.len()];
                Some(p3(v.x.clone(), v.y.clone(), q(0, 1)))
            }
        }
    }
}

// ---------------------------------------------------------------------------
// Checks.

fn decode<'a, T: Arbitrary<'a>>(data: &'a [u8]) -> Option<T> {
    T::arbitrary_take_rest(Unstructured::new(data)).ok()
}

/// The `small_polyhedra` target on raw bytes.
pub fn fuzz_small_polyhedra(data: &[u8]) {
    if let Some(input) = decode::<SmallScene>(data) {
        with_input(&input, || check_small_scene(&input));
    }
}

/// The `classification` target on raw bytes.
pub fn fuzz_classification(data: &[u8]) {
    if let Some(input) = decode::<Classify>(data) {
        with_input(&input, || check_classification(&input));
    }
}

/// The `scene_json` target on raw bytes.
pub fn fuzz_scene_json(data: &[u8]) {
    if data.len() > MAX_JSON_BYTES {
        return;
    }
    if let Ok(text) = std::str::from_utf8(data) {
        with_input(&text.to_string(), || check_scene_json(text));
    }
}

/// All checks on one small scene: validation, both constructions, loops, and
/// the per-point oracle at the loops' vertices, edge midpoints and points
/// just off the edges.
pub fn check_small_scene(input: &SmallScene) {
    let desc = input.desc();
    let Some(scene) = check_validation(&desc) else {
        return;
    };
    let pairs = check_scene(&scene);
    for pair in &pairs {
        for s in loop_samples(&scene, pair) {
            check_point(&scene, pair, &s, false);
        }
    }
}

/// All checks of the `classification` target: validation and the pair
/// invariants of the default construction ([`check_hull`]), then every floor point
/// against every pair on a receiver that holds it, with the segment oracle.
pub fn check_classification(input: &Classify) {
    let desc = input.scene.desc();
    let Some(scene) = check_validation(&desc) else {
        return;
    };
    let pairs = check_hull(&scene);
    let (q1, q2) = (&scene.light.q1, &scene.light.q2);
    let verts = scene.occluders[0].polyhedron.vertices().to_vec();
    for fp in &input.points {
        let Some(p) = fp.resolve(&verts, q1, q2) else {
            continue;
        };
        for pair in &pairs {
            let rec = &scene.receivers[pair.receiver];
            if rec.chart.plane().side(&p) != Sign::Zero {
                continue;
            }
            let s = rec.chart.to_chart(&p);
            assert_eq!(rec.chart.lift(&s), p, "chart lift of a plane point");
            check_point(&scene, pair, &s, true);
        }
    }
}

/// The `light` target on raw bytes.
pub fn fuzz_light(data: &[u8]) {
    if let Some(input) = decode::<SmallScene>(data) {
        with_input(&input, || check_light(&input));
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
/// * The solve returns a typed error or finite, non-negative radiosities
///   (when every direct irradiance is finite).
pub fn check_light(input: &SmallScene) {
    use penumbra::light::direct_light::{direct_illuminance, line_light, unit_normal, Site};
    use penumbra::kernel::Filtered;
    use penumbra::light::radiosity::{coupling, solve, Discretisation, Options};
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
    if let Ok(sol) = solve(&scene, &options, &Silent) {
        if sol.direct.iter().all(|e| e.is_finite()) {
            for (i, m) in sol.radiosity.iter().enumerate() {
                assert!(
                    m.is_finite() && *m >= 0.0,
                    "radiosity {m} at corner point {i}"
                );
            }
        }
    }
}

/// Largest `scene_json` input considered.
pub const MAX_JSON_BYTES: usize = 64 * 1024;

/// Whether a parsed scene is small enough to validate and shade in a fuzz run.
fn small_enough(desc: &SceneDesc) -> bool {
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
    let validated = check_validation(&desc);
    assert_eq!(
        from_json.is_ok(),
        validated.is_some(),
        "Scene::from_json and Scene::from_desc disagree"
    );
    let Some(scene) = validated else {
        return;
    };
    let pairs = check_scene(&scene);
    for pair in &pairs {
        for s in loop_samples(&scene, pair) {
            check_point(&scene, pair, &s, false);
        }
    }
}

fn inside_or_on(poly: &ConvexPolyhedron<Rational>, p: &Point3<Rational>) -> (bool, bool) {
    let sides: Vec<Sign> = (0..poly.faces().len())
        .map(|f| poly.face_side(f, p))
        .collect();
    let on_or_in = sides.iter().all(|&s| s != Sign::Positive);
    let strictly = sides.iter().all(|&s| s == Sign::Negative);
    (on_or_in, strictly)
}

/// Whether the closed segment `a b` (a != b) meets the closed polyhedron.
pub fn segment_meets(
    poly: &ConvexPolyhedron<Rational>,
    a: &Point3<Rational>,
    b: &Point3<Rational>,
) -> bool {
    if a == b {
        return inside_or_on(poly, a).0;
    }
    match poly.line_interval(a, b) {
        None => false,
        Some((lo, hi)) => lo.is_none_or(|l| l <= q(1, 1)) && hi.is_none_or(|h| h >= q(0, 1)),
    }
}

/// Independent checks of an accepted polyhedron: planar faces, every vertex
/// inside or on every face plane, each face with a vertex strictly inside,
/// and the edge-to-face map matching the loops.
pub fn check_polyhedron(poly: &ConvexPolyhedron<Rational>) {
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
                face.plane.side(&poly.vertices()[v]),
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
/// independent account: polyhedron errors as [`ConvexPolyhedron::new`]
/// reports them, light endpoints inside or on an occluder by face sides, the
/// light segment through an occluder by [`segment_meets`]. Returns the scene
/// when valid.
pub fn check_validation(desc: &SceneDesc) -> Option<Scene<Rational>> {
    let result = Scene::from_desc(desc);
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
    match result {
        Ok(scene) => {
            assert!(expected.is_empty(), "scene accepted despite {expected:?}");
            Some(scene)
        }
        Err(problems) => {
            for p in &problems {
                let _ = (p.to_string(), p.path());
            }
            assert_eq!(
                problems, expected,
                "validation problems differ from the independent account"
            );
            assert!(!problems.is_empty(), "Err with no problem");
            None
        }
    }
}

/// The default construction on a validated scene: no error, the per-pair
/// invariants of [`check_pair`]. Returns the pairs.
pub fn check_hull(scene: &Scene<Rational>) -> Vec<PairShadow<Rational>> {
    let hull = scene_shadows(scene, Construction::HullIntersection)
        .unwrap_or_else(|e| panic!("hull construction failed on a validated scene: {e}"));
    assert_eq!(hull.len(), scene.receivers.len() * scene.occluders.len());
    for h in &hull {
        check_pair(scene, h);
    }
    hull
}

/// The filtered kernel (its interval-only first pass, and the second pass
/// where the first was not certain) gives exactly the exact kernel's pairs,
/// with and without the unclipped detail (`verify::filtered_against`).
pub fn check_filtered(scene: &Scene<Rational>, exact: &[PairShadow<Rational>]) {
    verify::filtered_against(scene, Construction::HullIntersection, Ok(exact))
        .unwrap_or_else(|d| panic!("filtered kernel: {d}"));
}

/// The three constructions on a validated scene: no error, identical pairs
/// (`verify::constructions`: hull vs strings including the unclipped detail;
/// volumes on the loops), the filtered kernel, and the per-pair invariants of
/// [`check_pair`]. Returns the pairs.
pub fn check_scene(scene: &Scene<Rational>) -> Vec<PairShadow<Rational>> {
    let hull = check_hull(scene);
    check_filtered(scene, &hull);
    verify::constructions_against(scene, &hull).unwrap_or_else(|d| panic!("{d}"));
    hull
}

/// Invariants of one pair.
pub fn check_pair(scene: &Scene<Rational>, h: &PairShadow<Rational>) {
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
    let lit = |q: &Point3<Rational>| plane.side(q) == Sign::Positive;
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
fn is_canonical_convex_cycle(c: &[Point2<Rational>]) -> bool {
    let n = c.len();
    (0..n).all(|i| {
        penumbra::kernel::orient2d(&c[i], &c[(i + 1) % n], &c[(i + 2) % n]) == Sign::Positive
    })
}

/// Sample points of a pair's chart, within the receiver polygon and without
/// repeats: loop vertices, edge midpoints and the vertices of C1' and C2'
/// (none for unsupported and facing-away pairs).
pub fn loop_samples(scene: &Scene<Rational>, pair: &PairShadow<Rational>) -> Vec<Point2<Rational>> {
    let mut samples: Vec<Point2<Rational>> = Vec::new();
    if matches!(pair.case, Case::Unsupported | Case::FacingAway) {
        return samples;
    }
    let rec = &scene.receivers[pair.receiver];
    let mut add = |p: Point2<Rational>| {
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
                add(a.add(&region[(i + 1) % n]).scale(&q(1, 2)));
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
pub fn check_point(
    scene: &Scene<Rational>,
    pair: &PairShadow<Rational>,
    s: &Point2<Rational>,
    oracle: bool,
) {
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
    let (zero, one) = (q(0, 1), q(1, 1));
    if let Hidden::Interval(t0, t1) = &hidden {
        assert!(
            &zero <= t0 && t0 <= t1 && t1 <= &one,
            "hidden interval {hidden:?} of {p:?} not within 0 <= t0 <= t1 <= 1"
        );
    }
    if oracle {
        if let Err(SilhouetteError::NotOneLoop { reason }) = silhouette(poly, &p) {
            panic!("silhouette from {p:?} is not one loop: {reason}");
        }
        let at = |t: &Rational| q1.add(&q2.sub(q1).scale(t));
        let meets = |t: &Rational| segment_meets(poly, &p, &at(t));
        match &hidden {
            Hidden::Nothing => {
                for t in [q(0, 1), q(1, 3), q(1, 2), q(2, 3), q(1, 1)] {
                    assert!(
                        !meets(&t),
                        "{p:?} sees all the light but [p, Q({t})] meets the occluder"
                    );
                }
            }
            Hidden::Interval(t0, t1) => {
                let mid = (t0.clone() + t1.clone()) * q(1, 2);
                for t in [t0, t1, &mid] {
                    assert!(
                        meets(t),
                        "{p:?}: hidden {hidden:?} but [p, Q({t})] misses the occluder"
                    );
                }
                let d = q(1, 4096);
                let outside = [
                    zero.clone(),
                    one.clone(),
                    t0.clone() - d.clone(),
                    t1.clone() + d,
                    t0.clone() * q(1, 2),
                    (t1.clone() + one.clone()) * q(1, 2),
                ];
                for t in outside
                    .iter()
                    .filter(|t| (&zero <= *t && *t < t0) || (t1 < *t && *t <= &one))
                {
                    assert!(
                        !meets(t),
                        "{p:?}: hidden {hidden:?} but [p, Q({t})] meets the occluder"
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
        verify::loops_vs_hidden(pair, s, &p, &hidden)
            .unwrap_or_else(|d| panic!("case {:?}: {d}", pair.case));
    }
}

/// The Debug text of a target's input (what a crash prints).
pub fn describe(target: &str, data: &[u8]) -> String {
    match target {
        "small_polyhedra" => format!("{:?}", decode::<SmallScene>(data)),
        "classification" => format!("{:?}", decode::<Classify>(data)),
        "light" => format!("{:?}", decode::<SmallScene>(data)),
        _ => format!("{:?}", String::from_utf8_lossy(data)),
    }
}
