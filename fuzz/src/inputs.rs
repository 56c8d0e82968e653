//! The structured inputs of the fuzz targets: small integers and halves,
//! the small polyhedra, lights and receivers of [`SmallScene`], and the
//! classification points of [`Classify`]; each prints (`{:?}`) as the Rust
//! expression that rebuilds it.

use arbitrary::{Arbitrary, Result as AResult, Unstructured};
use penumbra::io::scene::{LightDesc, OccluderDesc, ReceiverDesc, SceneDesc};
use penumbra::kernel::constructions::central_projection;
use penumbra::kernel::{Point3, Rational, Scalar, Sign};
use penumbra::testing::families::BOX_FACES;
use std::fmt;

// ---------------------------------------------------------------------------
// Numbers.

/// `n / d` as an exact rational.
pub fn q(n: i64, d: i64) -> Rational {
    Rational::new(n.into(), d.into())
}

pub(crate) fn p3(x: Rational, y: Rational, z: Rational) -> Point3<Rational> {
    Point3::new(x, y, z)
}

pub(crate) fn arr(p: &Point3<Rational>) -> [Rational; 3] {
    [p.x.clone(), p.y.clone(), p.z.clone()]
}

pub(crate) fn pt(a: &[Rational; 3]) -> Point3<Rational> {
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

pub(crate) fn sorted<T: Ord + Copy>(a: [T; 2]) -> [T; 2] {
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
                let f = BOX_FACES.iter().map(|f| f.to_vec()).collect();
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
                plane_through: None,
                name: "floor".into(),
                vertices: floor,
            },
            ReceiverDesc {
                plane_through: None,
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
                hull: false,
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
