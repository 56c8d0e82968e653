//! The combined regions of one receiver: a two-level vertical decomposition.
//!
//! docs/regions.md states the method; in short:
//!
//! 1. *Lines.* On the receiver's chart (sheared, `x = u + k v`, so that no
//!    curve is vertical), the traces of every occluder's face planes, of the
//!    pencil planes through the light's line and each vertex, and of the
//!    planes where an edge's tangent parameter `t_e = N_e / D_e` goes
//!    through infinity (`D_e = 0`), clipped to the receiver polygon. Their
//!    vertical decomposition (rational critical abscissas) gives trapezoids;
//!    on each, every occluder's binding constraints of the hidden interval
//!    (docs/geometry.md, section 1.1: silhouette-edge planes through the
//!    point and front faces) are fixed, so each end of each hidden interval
//!    is one fixed function: a ratio `N_e / D_e` of affine functions, or a
//!    constant. They are identified at an exact sample point.
//! 2. *Curves.* Inside a trapezoid the class can change only where an end
//!    of one interval meets 0, 1, the receiver's back-side parameter, or
//!    an end of another occluder's interval: lines and conics
//!    (`N_e D_f - N_f D_e = 0`). Their meets with each other and with the
//!    trapezoid's sides and their vertical tangents (degree at most two, see
//!    `algebra`) cut it into sub-slabs; between consecutive branches lie the
//!    cells, each classified at an exact rational sample point by the
//!    per-point definition (the same computation as `penumbra classify`).
//! 3. *Components.* Adjacent cells of the same class are merged
//!    (union-find); adjacency across a vertical line is decided on the
//!    order of the curves there (exact at rational abscissas; at algebraic
//!    ones by enclosures, where only values known to coincide, from the
//!    event that created the abscissa, may overlap).
//!
//! Two conics of one trapezoid meet at roots of a quartic (their
//! resultant in y), real algebraic numbers (`algebraic::Real`), each with
//! the pairs of branches that meet there (`Curve::meets_conic`); with at
//! most two occluders active they never meet inside a trapezoid
//! (docs/regions.md, "Conic-conic meets").

use super::algebra::{rational_between, Iv, Quad};
use super::algebraic::{between, Real};
use super::curves::{Branch, Curve};
use super::precise::{self, Ball};
use crate::kernel::{Filtered, Point2, Point3, Rational, Scalar, Sign};
use crate::model::polyhedron::ConvexPolyhedron;
use crate::model::scene::Scene;
use crate::shadow::direct::PointClass;
use crate::shadow::silhouette::{silhouette, SilhouetteError};
use crate::shadow::visibility::{back_interval, shadow_function, Hidden, ShadowFunction};
use crate::shadow::volumes::{point_volume, PlaneSource};
use num_bigint::BigInt;
use num_traits::{Signed, Zero};
use std::cmp::Ordering;
use std::collections::HashMap;

/// Why the regions could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RegionsError {
    /// A configuration the method does not handle (yet); nothing is guessed.
    #[error("receiver {receiver:?}: unsupported: {what}")]
    Unsupported {
        /// The receiver.
        receiver: String,
        /// What is missing.
        what: String,
    },
}

/// Outcome of an internal step: a failure, or a request to start again with
/// another shear (a curve was vertical).
enum Fail {
    Retry,
    Unsupported(String),
}

type R<T> = Result<T, Fail>;

fn q(n: i64) -> Rational {
    Rational::from_integer(BigInt::from(n))
}

fn half() -> Rational {
    Rational::new(BigInt::from(1), BigInt::from(2))
}

/// An affine function `c0 + cx x + cy y` of the sheared chart.
#[derive(Debug, Clone, PartialEq)]
struct Aff([Rational; 3]);

impl Aff {
    fn times(&self, o: &Aff) -> Curve {
        let [a0, ax, ay] = &self.0;
        let [b0, bx, by] = &o.0;
        Curve {
            c: [
                ax * bx,
                ax * by + ay * bx,
                ay * by,
                a0 * bx + ax * b0,
                a0 * by + ay * b0,
                a0 * b0,
            ],
        }
    }
    fn curve(&self) -> Curve {
        Curve::line(self.0[1].clone(), self.0[2].clone(), self.0[0].clone())
    }
    fn scaled_sub(&self, k: &Rational, o: &Aff) -> Aff {
        // self - k o
        Aff([
            &self.0[0] - k * &o.0[0],
            &self.0[1] - k * &o.0[1],
            &self.0[2] - k * &o.0[2],
        ])
    }
}

/// One end of a hidden interval on a trapezoid.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
enum End {
    /// `N / D` (an edge's tangent parameter).
    Ratio(Aff, Aff),
    /// A constant (a front face's plane meets the light's line there).
    Const(Rational),
}

/// The curve where two ends are equal, if it is not empty or everything.
fn meet_curve(a: &End, b: &End) -> Option<Curve> {
    let c = end_difference(a, b)?;
    if c.is_zero() || c.is_constant() {
        None
    } else {
        Some(c.normalized())
    }
}

/// True when two ends are the same function of the point wherever they
/// are defined (e.g. two edges of an occluder's face lying in the
/// receiver's plane: every plane through the point and one of them is the
/// receiver's plane).
fn same_end(a: &End, b: &End) -> bool {
    match (a, b) {
        (End::Const(x), End::Const(y)) => x == y,
        _ => end_difference(a, b).is_some_and(|c| c.is_zero()),
    }
}

/// `N_a D_b - N_b D_a` (a constant `k` read as `k / 1`): zero where the
/// two ends are equal; `None` for two constants.
fn end_difference(a: &End, b: &End) -> Option<Curve> {
    Some(match (a, b) {
        (End::Const(_), End::Const(_)) => return None,
        (End::Ratio(n, d), End::Const(k)) | (End::Const(k), End::Ratio(n, d)) => {
            n.scaled_sub(k, d).curve()
        }
        (End::Ratio(n1, d1), End::Ratio(n2, d2)) => {
            let p = n1.times(d2);
            let m = n2.times(d1);
            Curve {
                c: std::array::from_fn(|i| &p.c[i] - &m.c[i]),
            }
        }
    })
}

/// What one occluder hides on a trapezoid.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
enum Occ {
    /// Nothing anywhere on it.
    Inactive,
    /// The whole light everywhere on it (the point is in or on the occluder).
    All,
    /// The unclamped interval is non-empty; its ends (`None`: unbounded).
    Active(Option<End>, Option<End>),
}

/// A cell: the open region between two consecutive branches of a sub-slab.
#[derive(Debug, Clone)]
pub struct Cell {
    /// Its class (constant on it).
    pub class: PointClass,
    /// An exact interior point (sheared chart).
    pub sample: (Rational, Rational),
    /// Its area, enclosed (binary64, rounded outwards from `area_bounds`).
    pub area: Iv,
    /// Rational bounds of its area.
    pub area_bounds: (Rational, Rational),
    /// Its component.
    pub component: usize,
}

/// A sub-slab of a trapezoid: the branches between its sides, increasing,
/// and the cells between them (one more than branches).
#[derive(Debug, Clone)]
struct Sub {
    branches: Vec<Branch>,
    cells: Vec<usize>,
}

#[derive(Debug, Clone)]
struct Trap {
    bottom: usize,
    top: usize,
    /// x0, the events, x1.
    xs: Vec<Real>,
    subs: Vec<Sub>,
    /// Per interior event (`xs[k + 1]`): the pairs of items meeting there.
    explained: Vec<Vec<(Item, Item)>>,
}

#[derive(Debug, Clone)]
struct Slab {
    x0: Rational,
    x1: Rational,
    traps: Vec<Trap>,
}

/// A piece of boundary between two cells of different classes (or a cell
/// and the outside of the receiver): a branch over an x-range.
#[derive(Debug, Clone)]
pub struct Piece {
    /// The branch (its curve indexes `ReceiverRegions::curves`).
    pub branch: Branch,
    /// From this abscissa ...
    pub x0: Real,
    /// ... to this one.
    pub x1: Real,
    /// The component below (`None`: outside the receiver).
    pub below: Option<usize>,
    /// The component above.
    pub above: Option<usize>,
}

/// A connected component of one class.
#[derive(Debug, Clone)]
pub struct Component {
    /// Its class.
    pub class: PointClass,
    /// An exact interior point in the receiver's chart (u, v).
    pub sample_chart: Point2<Rational>,
    /// The same point in space.
    pub sample: Point3<Rational>,
    /// Its area (in the chart's units), enclosed.
    pub area: Iv,
    /// Indices of its boundary pieces in `ReceiverRegions::pieces`.
    pub pieces: Vec<usize>,
    /// Number of cells.
    pub cells: usize,
}

/// The regions of one receiver.
#[derive(Debug, Clone)]
pub struct ReceiverRegions {
    /// The receiver's index in the scene.
    pub receiver: usize,
    /// The shear: the decomposition's chart is `x = u + shear v`, `y = v`.
    pub shear: Rational,
    /// Every curve used, in the sheared chart.
    pub curves: Vec<Curve>,
    /// The cells.
    pub cells: Vec<Cell>,
    /// The components.
    pub components: Vec<Component>,
    /// The boundary pieces.
    pub pieces: Vec<Piece>,
    slabs: Vec<Slab>,
    polygon: Vec<(Rational, Rational)>,
    point: PointData,
}

/// What the per-point definition needs at a point of the receiver: point
/// location answers a point on a curve of the decomposition by it, since a
/// class may live there on a set of no area (which no cell represents).
#[derive(Debug, Clone)]
struct PointData {
    polys: Vec<ConvexPolyhedron<Filtered>>,
    q1: Point3<Filtered>,
    q2: Point3<Filtered>,
    back: Option<Hidden<Rational>>,
    /// lift(x, y) = p0 + x px + y py (sheared chart)
    p0: Point3<Rational>,
    px: Point3<Rational>,
    py: Point3<Rational>,
}

impl ReceiverRegions {
    /// How many abscissas of the second level are meets of two conics:
    /// (all of them, those of degree three or four).
    pub fn conic_meets(&self) -> (usize, usize) {
        let (mut all, mut high) = (0, 0);
        for slab in &self.slabs {
            for t in &slab.traps {
                for (k, ex) in t.explained.iter().enumerate() {
                    let conics = ex.iter().any(|(a, b)| match (a, b) {
                        (Item::B(p), Item::B(q)) => {
                            p.sign != 0 && q.sign != 0 && p.curve != q.curve
                        }
                        _ => false,
                    });
                    if conics {
                        all += 1;
                        high += usize::from(t.xs[k + 1].as_quad().is_none());
                    }
                }
            }
        }
        (all, high)
    }
}

/// Where a point lies.
#[derive(Debug, Clone, PartialEq)]
pub enum Location {
    /// Inside (or on a boundary between cells of) one class.
    Class(PointClass),
    /// On a boundary between these classes.
    Boundary(Vec<PointClass>),
    /// Not on this receiver.
    Off,
}

struct UnionFind(Vec<usize>);
impl UnionFind {
    fn find(&mut self, mut i: usize) -> usize {
        while self.0[i] != i {
            self.0[i] = self.0[self.0[i]];
            i = self.0[i];
        }
        i
    }
    fn union(&mut self, a: usize, b: usize) {
        let (a, b) = (self.find(a), self.find(b));
        if a != b {
            self.0[a.max(b)] = a.min(b);
        }
    }
}

/// The per-point class of `p` exactly as `penumbra classify` decides it:
/// the occluders' hidden intervals on the filtered kernel, made exact, and
/// the receiver's back side.
pub fn class_at(
    polys: &[&ConvexPolyhedron<Filtered>],
    q1: &Point3<Filtered>,
    q2: &Point3<Filtered>,
    back: &Option<Hidden<Rational>>,
    p: &Point3<Rational>,
) -> PointClass {
    let pf = p.map(Filtered::from_rational);
    let sf = shadow_function(polys, &pf, q1, q2);
    let mut hidden: Vec<Hidden<Rational>> = sf
        .per_occluder
        .iter()
        .map(|h| match h {
            Hidden::Nothing => Hidden::Nothing,
            Hidden::Interval(a, b) => Hidden::Interval(
                a.to_rational().expect("filtered values are finite"),
                b.to_rational().expect("filtered values are finite"),
            ),
        })
        .collect();
    if let Some(b) = back {
        hidden.push(b.clone());
    }
    ShadowFunction::from_hidden(hidden).class()
}

/// lit < penumbra < umbra.
pub fn class_rank(c: PointClass) -> u8 {
    match c {
        PointClass::Lit => 0,
        PointClass::Penumbra => 1,
        PointClass::Umbra => 2,
    }
}

/// One abscissa where two curves meet (or a conic has a vertical
/// tangent), its enclosure, and, when known, which branches meet there
/// (pairs of branch signs; `None`: any of the two curves' branches).
#[derive(Debug, Clone)]
struct Meet {
    x: Real,
    iv: Iv,
    pairs: Option<Vec<(i8, i8)>>,
}

/// Abscissas where two curves meet (shared).
type Meets = std::rc::Rc<Vec<Meet>>;

/// An occluder's edge: (occluder, vertex, vertex).
type EdgeKey = (usize, usize, usize);

/// An event of a trapezoid: its abscissa, an enclosure, and the pairs of
/// items meeting there.
type Event = (Real, Iv, Vec<(Item, Item)>);

/// Per occluder, its clip polygon's edge inequalities (exact, binary64).
type ClipLines = Vec<Option<Vec<([Rational; 3], [f64; 3])>>>;

/// The edges of convex counter-clockwise polygons as inequalities
/// `c0 x + c1 y + c2 >= 0`: a point is in the closed polygon when it
/// satisfies all of them.
fn clip_lines(clips: &[Option<Vec<(Rational, Rational)>>]) -> ClipLines {
    clips
        .iter()
        .map(|c| {
            c.as_ref().map(|poly| {
                let n = poly.len();
                if n < 3 {
                    return Vec::new();
                }
                (0..n)
                    .map(|i| {
                        let (a, b) = (&poly[i], &poly[(i + 1) % n]);
                        // (b.x - a.x)(y - a.y) - (b.y - a.y)(x - a.x)
                        let (dx, dy) = (&b.0 - &a.0, &b.1 - &a.1);
                        let c = [-dy.clone(), dx.clone(), &dy * &a.0 - &dx * &a.1];
                        let cf = c.clone().map(|v| crate::io::number::nearest_f64(&v));
                        (c, cf)
                    })
                    .collect()
            })
        })
        .collect()
}

/// Per-receiver context.
struct Ctx<'a> {
    scene: &'a Scene<Rational>,
    polys_f: Vec<&'a ConvexPolyhedron<Filtered>>,
    q1f: Point3<Filtered>,
    q2f: Point3<Filtered>,
    back: Option<Hidden<Rational>>,
    /// The back side's constant end, when the light crosses the plane.
    back_const: Option<Rational>,
    /// lift(x, y) = p0 + x px + y py
    p0: Point3<Rational>,
    px: Point3<Rational>,
    py: Point3<Rational>,
    curves: Vec<Curve>,
    index: HashMap<Curve, usize>,
    /// Per occluder, the sheared closed penumbra outside which it hides
    /// nothing, as edge inequalities `c0 x + c1 y + c2 >= 0`, exact
    /// and rounded to binary64 (empty for fewer than three vertices).
    clip_lines: ClipLines,
    /// Per occluder, whether it may be alone (`line_clips`): in a
    /// trapezoid inside its penumbra and no other's, the class is constant.
    alone: Vec<bool>,
    /// The meets of two curves (`(i, i)`: a conic's vertical tangents),
    /// with enclosures, computed once.
    meets: HashMap<(usize, usize), Meets>,
    /// `edge_ratio` of an occluder's edge `(oi, a, b)`, computed once.
    ratios: std::cell::RefCell<HashMap<EdgeKey, (Aff, Aff)>>,
}

fn add3(a: &Point3<Rational>, b: &Point3<Rational>) -> Point3<Rational> {
    Point3::new(&a.x + &b.x, &a.y + &b.y, &a.z + &b.z)
}
fn sub3(a: &Point3<Rational>, b: &Point3<Rational>) -> Point3<Rational> {
    Point3::new(&a.x - &b.x, &a.y - &b.y, &a.z - &b.z)
}
fn scale3(a: &Point3<Rational>, k: &Rational) -> Point3<Rational> {
    Point3::new(&a.x * k, &a.y * k, &a.z * k)
}
fn cross(a: &Point3<Rational>, b: &Point3<Rational>) -> Point3<Rational> {
    Point3::new(
        &a.y * &b.z - &a.z * &b.y,
        &a.z * &b.x - &a.x * &b.z,
        &a.x * &b.y - &a.y * &b.x,
    )
}
fn dot(a: &Point3<Rational>, b: &Point3<Rational>) -> Rational {
    &a.x * &b.x + &a.y * &b.y + &a.z * &b.z
}

impl<'a> Ctx<'a> {
    fn lift(&self, x: &Rational, y: &Rational) -> Point3<Rational> {
        add3(&add3(&self.p0, &scale3(&self.px, x)), &scale3(&self.py, y))
    }

    /// An affine function of space restricted to the chart, from its values.
    fn aff_of(&self, f: impl Fn(&Point3<Rational>) -> Rational) -> Aff {
        let f0 = f(&self.p0);
        let fx = f(&add3(&self.p0, &self.px)) - &f0;
        let fy = f(&add3(&self.p0, &self.py)) - &f0;
        Aff([f0, fx, fy])
    }

    /// `N_e`, `D_e` of the edge (e0, e1): the plane through p, e0, e1 meets
    /// the light's line at `t = N_e(p) / D_e(p)`.
    fn edge_ratio(&self, e0: &Point3<Rational>, e1: &Point3<Rational>) -> (Aff, Aff) {
        let q1 = &self.scene.light.q1;
        let d = sub3(&self.scene.light.q2, q1);
        let w = sub3(e0, q1);
        let normal = |p: &Point3<Rational>| cross(&sub3(e0, p), &sub3(e1, p));
        let n = self.aff_of(|p| dot(&normal(p), &w));
        let dd = self.aff_of(|p| dot(&normal(p), &d));
        (n, dd)
    }

    /// The abscissas where curve `i` meets curve `j` (or, for `i == j`,
    /// where the conic `i` has a vertical tangent), with enclosures; for
    /// two conics also which branches meet (`Curve::meets_conic`).
    fn meets(&mut self, i: usize, j: usize) -> R<Meets> {
        if let Some(m) = self.meets.get(&(i, j)) {
            return Ok(m.clone());
        }
        let (g, h) = (&self.curves[i], &self.curves[j]);
        let plain = |xs: Vec<Quad>| -> Vec<Meet> {
            xs.into_iter()
                .map(|x| {
                    let iv = x.interval();
                    Meet {
                        x: Real::Q(x),
                        iv,
                        pairs: None,
                    }
                })
                .collect()
        };
        let v = if i == j {
            plain(g.vertical_tangents())
        } else if h.is_line() {
            plain(g.meets_line(h))
        } else if g.is_line() {
            plain(h.meets_line(g))
        } else {
            let m = g
                .meets_conic(h)
                .ok_or_else(|| Fail::Unsupported("two conics with a common component".into()))?;
            m.into_iter()
                .map(|(x, pairs)| {
                    let iv = x.interval();
                    Meet {
                        x,
                        iv,
                        pairs: Some(pairs),
                    }
                })
                .collect()
        };
        let m = std::rc::Rc::new(v);
        self.meets.insert((i, j), std::rc::Rc::clone(&m));
        Ok(m)
    }

    /// `edge_ratio` of the edge `(a, b)` of occluder `oi`, remembered.
    fn edge_ratio_of(&self, oi: usize, a: usize, b: usize) -> (Aff, Aff) {
        if let Some(r) = self.ratios.borrow().get(&(oi, a, b)) {
            return r.clone();
        }
        let v = self.scene.occluders[oi].polyhedron.vertices();
        let r = self.edge_ratio(&v[a], &v[b]);
        self.ratios.borrow_mut().insert((oi, a, b), r.clone());
        r
    }

    fn curve_id(&mut self, c: Curve) -> usize {
        let c = c.normalized();
        if let Some(&i) = self.index.get(&c) {
            return i;
        }
        self.curves.push(c.clone());
        self.index.insert(c, self.curves.len() - 1);
        self.curves.len() - 1
    }

    /// True when `(x, y)` (binary64 values `xf`, `yf`, nearest) is in the
    /// closed penumbra of occluder `oi` (or the occluder is not clipped):
    /// each edge's sign decided in binary64 when the value is far enough
    /// from zero for the rounding errors, exactly otherwise.
    fn in_clip(&self, oi: usize, x: &Rational, y: &Rational, xf: f64, yf: f64) -> bool {
        let Some(lines) = &self.clip_lines[oi] else {
            return true;
        };
        if lines.is_empty() {
            return false; // fewer than three vertices
        }
        lines.iter().all(|(c, cf)| {
            // c0 x + c1 y + c2 >= 0; each of the coefficients, x, y, the
            // two products and the two sums is within a relative 2^-53 of
            // its exact value, so the error is below 8 2^-53 times the sum
            // of the magnitudes (with room to spare)
            let t = [cf[0] * xf, cf[1] * yf, cf[2]];
            let v = t[0] + t[1] + t[2];
            // (and a subnormal x or y may be off by 2^-1074 absolutely)
            let bound = (t[0].abs() + t[1].abs() + t[2].abs()) * (16.0 * f64::EPSILON)
                + (cf[0].abs() + cf[1].abs() + 1.0) * f64::MIN_POSITIVE;
            if v.is_finite() && v.abs() > bound {
                v > 0.0
            } else {
                !(&c[0] * x + &c[1] * y + &c[2]).is_negative()
            }
        })
    }

    fn class_at(&self, x: &Rational, y: &Rational) -> PointClass {
        let (xf, yf) = (
            crate::io::number::nearest_f64(x),
            crate::io::number::nearest_f64(y),
        );
        // An occluder hides nothing outside its pair's closed penumbra, so
        // leaving it out changes no union.
        let polys: Vec<&ConvexPolyhedron<Filtered>> = self
            .polys_f
            .iter()
            .enumerate()
            .filter(|(i, _)| self.in_clip(*i, x, y, xf, yf))
            .map(|(_, p)| *p)
            .collect();
        class_at(&polys, &self.q1f, &self.q2f, &self.back, &self.lift(x, y))
    }

    /// The end given by a bounding plane of occluder `oi` whose parameter
    /// at the point is `t`: an edge's ratio, or a constant.
    fn end_of(&self, oi: usize, t: &Filtered, src: &PlaneSource) -> End {
        match src {
            PlaneSource::SilhouetteEdge { a, b, .. } => {
                let (n, d) = self.edge_ratio_of(oi, *a, *b);
                End::Ratio(n, d)
            }
            _ => End::Const(t.to_rational().expect("finite")),
        }
    }

    /// The occluders' binding ends at a point, or `None` on a tie (the
    /// point is not generic; the caller tries another).
    fn bindings(&self, x: &Rational, y: &Rational) -> Option<Vec<Occ>> {
        let p = self.lift(x, y);
        let pf = p.map(Filtered::from_rational);
        let mut out = Vec::new();
        let (xf, yf) = (
            crate::io::number::nearest_f64(x),
            crate::io::number::nearest_f64(y),
        );
        for (oi, poly) in self.polys_f.iter().enumerate() {
            if !self.in_clip(oi, x, y, xf, yf) {
                out.push(Occ::Inactive);
                continue;
            }
            let sil = match silhouette(poly, &pf) {
                Ok(s) => s,
                Err(SilhouetteError::Inside) | Err(SilhouetteError::OnSurface { .. }) => {
                    out.push(Occ::All);
                    continue;
                }
                Err(SilhouetteError::NotOneLoop { .. }) => {
                    out.push(Occ::Inactive);
                    continue;
                }
            };
            let planes = point_volume(poly, &pf, &sil, None);
            let mut lo: Option<(Filtered, PlaneSource)> = None;
            let mut hi: Option<(Filtered, PlaneSource)> = None;
            let mut dead = false;
            for bp in planes {
                let g0 = bp.plane.eval(&self.q1f);
                let g1 = bp.plane.eval(&self.q2f);
                let slope = g1 - g0.clone();
                match slope.sign() {
                    Sign::Zero => {
                        if let PlaneSource::SilhouetteEdge { a, b, .. } = bp.source {
                            // An edge parallel to the light gives planes
                            // parallel to it from every point (D_e = 0
                            // everywhere): a constant constraint, whose
                            // side changes only across the pencil plane
                            // through the edge (a first-level line).
                            let (_, d) = self.edge_ratio_of(oi, a, b);
                            if d.0.iter().any(|c| !c.is_zero()) {
                                return None; // on a D_e = 0 line
                            }
                        }
                        if g0.sign() == Sign::Positive {
                            dead = true;
                        }
                    }
                    s => {
                        let t = -g0 / slope;
                        let slot = if s == Sign::Positive {
                            &mut hi
                        } else {
                            &mut lo
                        };
                        let better = match slot {
                            None => true,
                            Some((cur, cur_src)) => {
                                let o = t.cmp_to(cur);
                                if o == Ordering::Equal {
                                    // a tie of two constraints that are
                                    // one function (either binds on the
                                    // whole face), or a non-generic point
                                    if same_end(
                                        &self.end_of(oi, &t, &bp.source),
                                        &self.end_of(oi, cur, cur_src),
                                    ) {
                                        continue;
                                    }
                                    return None;
                                }
                                (o == Ordering::Greater) == (s == Sign::Negative)
                            }
                        };
                        if better {
                            *slot = Some((t, bp.source));
                        }
                    }
                }
            }
            if dead {
                out.push(Occ::Inactive);
                continue;
            }
            if let (Some((a, _)), Some((b, _))) = (&lo, &hi) {
                match a.cmp_to(b) {
                    Ordering::Equal => return None,
                    Ordering::Greater => {
                        out.push(Occ::Inactive);
                        continue;
                    }
                    Ordering::Less => {}
                }
            }
            let end = |s: &Option<(Filtered, PlaneSource)>| -> Option<End> {
                let (t, src) = s.as_ref()?;
                Some(self.end_of(oi, t, src))
            };
            out.push(Occ::Active(end(&lo), end(&hi)));
        }
        Some(out)
    }
}

/// Items of a vertical line inside a trapezoid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Item {
    Bottom,
    Top,
    B(Branch),
}

/// The items of curve `curve`: its one branch for a line, else its two
/// branches (signs -1 and 1).
fn curve_items(curve: usize, line: bool) -> Vec<Item> {
    if line {
        vec![Item::B(Branch { curve, sign: 0 })]
    } else {
        vec![
            Item::B(Branch { curve, sign: -1 }),
            Item::B(Branch { curve, sign: 1 }),
        ]
    }
}

/// A boundary piece before numbering: branch, x-range, cells below and above.
type RawPiece = (Branch, Real, Real, Option<usize>, Option<usize>);

/// The pieces of the receiver's boundary along the bottom line of `t`
/// (`bottom`, cells above them) or its top line (cells below), one per
/// sub-trapezoid.
fn boundary_pieces(t: &Trap, bottom: bool, pieces: &mut Vec<RawPiece>) {
    let curve = if bottom { t.bottom } else { t.top };
    for (k, sub) in t.subs.iter().enumerate() {
        let (below, above) = if bottom {
            (None, Some(sub.cells[0]))
        } else {
            (Some(*sub.cells.last().expect("cells")), None)
        };
        let edge = Branch { curve, sign: 0 };
        pieces.push((edge, t.xs[k].clone(), t.xs[k + 1].clone(), below, above));
    }
}

/// A line segment of the first level: a line over `[x0, x1]`.
#[derive(Debug, Clone)]
struct Seg {
    curve: usize,
    m: Rational,
    c: Rational,
    x0: Rational,
    x1: Rational,
}

/// The regions of every receiver of the scene (or only `only`).
pub fn scene_regions(
    scene: &Scene<Rational>,
    only: Option<usize>,
) -> Result<Vec<ReceiverRegions>, RegionsError> {
    let fast = scene.convert::<Filtered>();
    // The pairs' closed penumbrae bound where each occluder matters.
    let pairs = crate::shadow::scene_shadows(
        scene,
        crate::shadow::PairOptions::loops(crate::shadow::Construction::default()),
    )
    .ok();
    let mut out = Vec::new();
    for ri in 0..scene.receivers.len() {
        if only.is_some_and(|o| o != ri) {
            continue;
        }
        let pair_of = |oi: usize| {
            pairs
                .as_ref()?
                .iter()
                .find(|p| p.receiver == ri && p.occluder == oi)
        };
        let clips: Vec<Option<Vec<Point2<Rational>>>> = (0..scene.occluders.len())
            .map(|oi| {
                let pair = pair_of(oi)?;
                match pair.case {
                    crate::shadow::Case::Unsupported => None,
                    _ => Some(pair.penumbra_chart.clone()),
                }
            })
            .collect();
        // The umbra loops of the pairs in the projection regime's cases
        // (the closed set where the pair hides the whole light).
        let umbras: Vec<Option<Vec<Point2<Rational>>>> = (0..scene.occluders.len())
            .map(|oi| {
                use crate::shadow::Case;
                let pair = pair_of(oi)?;
                match pair.case {
                    Case::Point | Case::Nested | Case::Separate | Case::Crossing => {
                        Some(pair.umbra_chart.clone())
                    }
                    _ => None,
                }
            })
            .collect();
        out.push(receiver_regions(scene, &fast, &clips, &umbras, ri)?);
    }
    Ok(out)
}

/// The shears tried in turn (the first for which no curve is vertical).
fn shears() -> Vec<Rational> {
    [
        (0, 1),
        (1, 7),
        (-2, 9),
        (3, 13),
        (-5, 17),
        (7, 23),
        (-11, 31),
    ]
    .iter()
    .map(|&(n, d)| Rational::new(BigInt::from(n), BigInt::from(d)))
    .collect()
}

/// The regions of one receiver; `clips[o]`, when given, is a convex
/// polygon of the receiver's chart outside which occluder `o` hides
/// nothing (its closed penumbra on the receiver; empty: nowhere).
/// `umbras[o]`, when given (with `clips[o]`), is the convex polygon where
/// occluder `o` alone hides the whole light (its pair's closed umbra,
/// possibly empty): where `o` is the only occluder that hides anything,
/// the class is then that of the two loops, and `o`'s other lines are
/// left out there (see "Where an occluder is alone", docs/regions.md).
pub fn receiver_regions(
    scene: &Scene<Rational>,
    fast: &Scene<Filtered>,
    clips: &[Option<Vec<Point2<Rational>>>],
    umbras: &[Option<Vec<Point2<Rational>>>],
    ri: usize,
) -> Result<ReceiverRegions, RegionsError> {
    let name = scene.receivers[ri].name.clone();
    for k in shears() {
        match attempt(scene, fast, clips, umbras, ri, k) {
            Ok(r) => return Ok(r),
            Err(Fail::Retry) => continue,
            Err(Fail::Unsupported(what)) => {
                return Err(RegionsError::Unsupported {
                    receiver: name,
                    what,
                })
            }
        }
    }
    Err(RegionsError::Unsupported {
        receiver: name,
        what: "a vertical curve in every sheared chart tried".into(),
    })
}

/// A polygon of the sheared chart.
type ShearedPolygon = Vec<(Rational, Rational)>;

/// Where a first-level line is needed (inside the receiver).
#[derive(Clone)]
enum Need<'a> {
    /// On the whole receiver.
    Everywhere,
    /// In the union of these convex polygons (sheared chart).
    Inside(&'a Vec<Vec<(Rational, Rational)>>),
    /// Over this x-range (a polygon's edge).
    Span(Rational, Rational),
}

/// A convex polygon of the chart in the sheared chart, counter-clockwise;
/// empty when it has no area.
fn sheared_polygon(pts: &[Point2<Rational>], shear: &Rational) -> Vec<(Rational, Rational)> {
    let mut v: Vec<(Rational, Rational)> = pts
        .iter()
        .map(|p| (&p.x + shear * &p.y, p.y.clone()))
        .collect();
    let mut a2 = q(0);
    for i in 0..v.len() {
        let (a, b) = (&v[i], &v[(i + 1) % v.len()]);
        a2 += &a.0 * &b.1 - &b.0 * &a.1;
    }
    if a2.is_negative() {
        v.reverse();
    }
    if !a2.is_positive() {
        v.clear(); // no area: nothing hidden on a set of positive measure
    }
    v
}

/// Where each occluder's own lines (face, pencil and `D_e = 0` lines) are
/// needed, as convex polygons of the sheared chart whose union it is
/// (`None`: everywhere), and whether each occluder may be *alone*: where
/// it is the only occluder whose closed penumbra holds a point, the class
/// is that of its pair's loops, so its lines are needed only where another
/// occluder may hide something too. That holds when the receiver's back
/// side hides nothing and the pair's umbra loop is known.
fn line_clips(
    chart_clips: &[Option<Vec<Point2<Rational>>>],
    clips: &[Option<Vec<(Rational, Rational)>>],
    umbras: &[Option<Vec<Point2<Rational>>>],
    back: bool,
    shear: &Rational,
) -> (Vec<Option<Vec<ShearedPolygon>>>, Vec<bool>) {
    let n = clips.len();
    let alone: Vec<bool> = (0..n)
        .map(|oi| {
            !back
                && umbras.get(oi).is_some_and(|u| u.is_some())
                && clips[oi].as_ref().is_some_and(|c| !c.is_empty())
        })
        .collect();
    let regions = (0..n)
        .map(|oi| {
            let own = clips[oi].as_ref()?;
            if !alone[oi] {
                return Some(vec![own.clone()]);
            }
            let mut v = Vec::new();
            for j in (0..n).filter(|&j| j != oi) {
                match (&chart_clips[oi], &chart_clips[j]) {
                    // an occluder that may hide something anywhere
                    (_, None) => return Some(vec![own.clone()]),
                    (Some(a), Some(b)) => {
                        // the clipper counter-clockwise, with an area
                        let mut b = b.clone();
                        let mut a2 = q(0);
                        for i in 0..b.len() {
                            let (p, r) = (&b[i], &b[(i + 1) % b.len()]);
                            a2 += &p.x * &r.y - &r.x * &p.y;
                        }
                        if a2.is_zero() || a.len() < 3 {
                            continue;
                        }
                        if a2.is_negative() {
                            b.reverse();
                        }
                        let both = sheared_polygon(&crate::shadow::intersect_convex(a, &b), shear);
                        if !both.is_empty() {
                            v.push(both);
                        }
                    }
                    (None, Some(_)) => {}
                }
            }
            Some(v)
        })
        .collect();
    (regions, alone)
}

fn attempt(
    scene: &Scene<Rational>,
    fast: &Scene<Filtered>,
    chart_clips: &[Option<Vec<Point2<Rational>>>],
    umbras: &[Option<Vec<Point2<Rational>>>],
    ri: usize,
    shear: Rational,
) -> R<ReceiverRegions> {
    let rec = &scene.receivers[ri];
    let clips: Vec<Option<Vec<(Rational, Rational)>>> = chart_clips
        .iter()
        .map(|c| c.as_ref().map(|pts| sheared_polygon(pts, &shear)))
        .collect();
    let chart = &rec.chart;
    let lift_uv = |u: Rational, v: Rational| chart.lift(&Point2::new(u, v));
    let o = lift_uv(q(0), q(0));
    let pu = sub3(&lift_uv(q(1), q(0)), &o);
    let pv = sub3(&lift_uv(q(0), q(1)), &o);
    // u = x - k y, v = y: lift = o + x pu + y (pv - k pu)
    let py = sub3(&pv, &scale3(&pu, &shear));
    let back = back_interval(chart.plane(), &scene.light.q1, &scene.light.q2);
    let back_const = match &back {
        Some(Hidden::Interval(a, b)) => {
            if a.is_zero() && b == &q(1) {
                None
            } else if a.is_zero() {
                Some(b.clone())
            } else {
                Some(a.clone())
            }
        }
        _ => None,
    };
    let mut ctx = Ctx {
        scene,
        polys_f: fast.occluders.iter().map(|o| &o.polyhedron).collect(),
        q1f: fast.light.q1.clone(),
        q2f: fast.light.q2.clone(),
        back,
        back_const,
        p0: o,
        px: pu,
        py,
        curves: Vec::new(),
        index: HashMap::new(),
        clip_lines: clip_lines(&clips),
        alone: Vec::new(),
        meets: HashMap::new(),
        ratios: std::cell::RefCell::new(HashMap::new()),
    };
    // The receiver polygon in the sheared chart (x = u + k v).
    let poly: Vec<(Rational, Rational)> = rec
        .polygon
        .iter()
        .map(|p| (&p.x + &shear * &p.y, p.y.clone()))
        .collect();
    // First-level lines, each with where it is needed: occluder oi's own
    // lines in the convex polygons `own[oi]` (`None`: the whole receiver),
    // the edges of its closed penumbra and umbra as the edges' segments.
    let (own, alone) = line_clips(chart_clips, &clips, umbras, ctx.back.is_some(), &shear);
    ctx.alone = alone;
    let mut lines: Vec<(Need, Curve)> = Vec::new();
    // the lines along a polygon's edges, with the edges' x-ranges
    let edge_lines = |poly: &[(Rational, Rational)]| -> R<Vec<(Need, Curve)>> {
        let mut out = Vec::new();
        for i in 0..poly.len() {
            let (a, b) = (&poly[i], &poly[(i + 1) % poly.len()]);
            let (dx, dy) = (&b.0 - &a.0, &b.1 - &a.1);
            if dx.is_zero() {
                if dy.is_zero() {
                    continue;
                }
                return Err(Fail::Retry);
            }
            let span = Need::Span(a.0.clone().min(b.0.clone()), a.0.clone().max(b.0.clone()));
            out.push((
                span,
                Curve::line(dy.clone(), -dx.clone(), &dx * &a.1 - &dy * &a.0),
            ));
        }
        Ok(out)
    };
    for (oi, occ) in scene.occluders.iter().enumerate() {
        let ph = &occ.polyhedron;
        if clips[oi].as_ref().is_some_and(|c| c.is_empty()) {
            continue; // no penumbra on this receiver
        }
        if let Some(clip) = &clips[oi] {
            // the closed penumbra's edges
            lines.extend(edge_lines(clip)?);
        }
        if ctx.alone[oi] {
            // the closed umbra's edges (also of an umbra of no area, a
            // segment: point location decides points on it by the
            // per-point definition)
            if let Some(u) = &umbras[oi] {
                let u: Vec<(Rational, Rational)> = u
                    .iter()
                    .map(|p| (&p.x + &shear * &p.y, p.y.clone()))
                    .collect();
                lines.extend(edge_lines(&u)?);
            }
        }
        let own = match own[oi].as_ref() {
            None => Need::Everywhere,
            Some(polys) => Need::Inside(polys),
        };
        for f in ph.faces() {
            lines.push((own.clone(), ctx.aff_of(|p| f.plane().eval(p)).curve()));
        }
        for v in ph.vertices() {
            let pl =
                crate::kernel::constructions::Plane::through(&scene.light.q1, &scene.light.q2, v);
            lines.push((own.clone(), ctx.aff_of(|p| pl.eval(p)).curve()));
        }
        for f in ph.faces() {
            let n = f.vertices.len();
            for i in 0..n {
                let (a, b) = (f.vertices[i], f.vertices[(i + 1) % n]);
                if a < b {
                    let (_, d) = ctx.edge_ratio(&ph.vertices()[a], &ph.vertices()[b]);
                    lines.push((own.clone(), d.curve()));
                }
            }
        }
    }
    let np = poly.len();
    let mut edge_ids = Vec::new();
    for i in 0..np {
        let (a, b) = (&poly[i], &poly[(i + 1) % np]);
        // the line through a and b: (b.y - a.y) x - (b.x - a.x) y + c = 0
        let (dx, dy) = (&b.0 - &a.0, &b.1 - &a.1);
        if dx.is_zero() {
            if dy.is_zero() {
                continue;
            }
            return Err(Fail::Retry);
        }
        let c = &dx * &a.1 - &dy * &a.0;
        let id = ctx.curve_id(Curve::line(dy.clone(), -dx.clone(), c));
        edge_ids.push((
            id,
            a.0.clone().min(b.0.clone()),
            a.0.clone().max(b.0.clone()),
        ));
    }
    let mut segs: Vec<Seg> = Vec::new();
    for (id, x0, x1) in &edge_ids {
        let (m, c) = ctx.curves[*id].slope_intercept();
        segs.push(Seg {
            curve: *id,
            m,
            c,
            x0: x0.clone(),
            x1: x1.clone(),
        });
    }
    // Each line's x-range inside the receiver (and its owner's penumbra),
    // per curve: two occluders may share a line (the faces of two table
    // legs in one plane), and each one's range counts.
    let mut ranges: Vec<(usize, Vec<(Rational, Rational)>)> = Vec::new();
    for (needed, l) in lines {
        if !l.is_line() || (l.c[3].is_zero() && l.c[4].is_zero()) {
            continue;
        }
        if l.c[4].is_zero() {
            return Err(Fail::Retry);
        }
        let id = ctx.curve_id(l);
        if edge_ids.iter().any(|e| e.0 == id) {
            continue; // a receiver edge, already whole
        }
        let (m, c) = ctx.curves[id].slope_intercept();
        let Some((a, b)) = clip_line(&m, &c, &poly) else {
            continue;
        };
        let parts: Vec<(Rational, Rational)> = match needed {
            Need::Everywhere => vec![(a, b)],
            Need::Span(p, q) => {
                let (lo, hi) = (a.max(p), b.min(q));
                if lo < hi {
                    vec![(lo, hi)]
                } else {
                    vec![]
                }
            }
            Need::Inside(polys) => polys
                .iter()
                .filter_map(|clip| {
                    clip_line(&m, &c, clip).and_then(|(p, q)| {
                        let (lo, hi) = ((&a).max(&p).clone(), (&b).min(&q).clone());
                        (lo < hi).then_some((lo, hi))
                    })
                })
                .collect(),
        };
        if parts.is_empty() {
            continue;
        }
        match ranges.iter_mut().find(|(i, _)| *i == id) {
            Some((_, v)) => v.extend(parts),
            None => ranges.push((id, parts)),
        }
    }
    for (id, v) in ranges {
        let (m, c) = ctx.curves[id].slope_intercept();
        for (x0, x1) in merge_ranges(v) {
            segs.push(Seg {
                curve: id,
                m: m.clone(),
                c: c.clone(),
                x0,
                x1,
            });
        }
    }
    // Critical abscissas.
    let mut xs: Vec<Rational> = Vec::new();
    for s in &segs {
        xs.push(s.x0.clone());
        xs.push(s.x1.clone());
    }
    for i in 0..segs.len() {
        for j in i + 1..segs.len() {
            let (a, b) = (&segs[i], &segs[j]);
            if a.m == b.m {
                continue;
            }
            let x = (&b.c - &a.c) / (&a.m - &b.m);
            if x > a.x0 && x < a.x1 && x > b.x0 && x < b.x1 {
                xs.push(x);
            }
        }
    }
    xs.sort();
    xs.dedup();
    if std::env::var_os("PENUMBRA_REGIONS_DEBUG").is_some() {
        eprintln!(
            "regions: {} segments, {} critical abscissas",
            segs.len(),
            xs.len()
        );
    }
    // Slabs and trapezoids.
    let mut slabs: Vec<Slab> = Vec::new();
    let mut cells: Vec<Cell> = Vec::new();
    for w in xs.windows(2) {
        let (x0, x1) = (w[0].clone(), w[1].clone());
        let mid = (&x0 + &x1) * half();
        let mut here: Vec<(&Seg, Rational)> = segs
            .iter()
            .filter(|s| s.x0 <= x0 && s.x1 >= x1)
            .map(|s| (s, &s.m * &mid + &s.c))
            .collect();
        here.sort_by(|a, b| a.1.cmp(&b.1));
        here.dedup_by(|a, b| a.1 == b.1);
        let mut traps = Vec::new();
        for pair in here.windows(2) {
            let trap = trapezoid(&mut ctx, &mut cells, &x0, &x1, pair[0].0, pair[1].0)?;
            traps.push(trap);
        }
        slabs.push(Slab { x0, x1, traps });
    }
    // Components.
    let mut uf = UnionFind((0..cells.len()).collect());
    let mut pieces: Vec<RawPiece> = Vec::new();
    let curves = ctx.curves.clone();
    for (si, slab) in slabs.iter().enumerate() {
        for (ti, t) in slab.traps.iter().enumerate() {
            // within the trapezoid: across branches, and across events
            for (k, sub) in t.subs.iter().enumerate() {
                for (bi, b) in sub.branches.iter().enumerate() {
                    let (c0, c1) = (sub.cells[bi], sub.cells[bi + 1]);
                    if cells[c0].class == cells[c1].class {
                        uf.union(c0, c1);
                    } else {
                        pieces.push((*b, t.xs[k].clone(), t.xs[k + 1].clone(), Some(c0), Some(c1)));
                    }
                }
                if k + 1 < t.subs.len() {
                    let pairs = across_event(&curves, t, k).map_err(Fail::Unsupported)?;
                    for (a, b) in pairs {
                        let (ca, cb) = (t.subs[k].cells[a], t.subs[k + 1].cells[b]);
                        if cells[ca].class != cells[cb].class {
                            return Err(Fail::Unsupported(format!(
                                "internal: class changes across a vertical line at x ~ {}",
                                t.xs[k + 1].to_f64()
                            )));
                        }
                        uf.union(ca, cb);
                    }
                }
            }
            // the receiver's boundary
            if ti == 0 {
                boundary_pieces(t, true, &mut pieces);
            }
            if ti + 1 == slab.traps.len() {
                boundary_pieces(t, false, &mut pieces);
            }
            // across the top line, to the next trapezoid up
            if ti + 1 < slab.traps.len() {
                let u = &slab.traps[ti + 1];
                let (mut i, mut j) = (0, 0);
                while i < t.subs.len() && j < u.subs.len() {
                    let common = common_range(
                        (&t.xs[i], &t.xs[i + 1]),
                        (&u.xs[j], &u.xs[j + 1]),
                        Real::cmp_exact,
                    );
                    if let Some((lo, hi)) = common {
                        let ca = *t.subs[i].cells.last().expect("cells");
                        let cb = u.subs[j].cells[0];
                        if cells[ca].class == cells[cb].class {
                            uf.union(ca, cb);
                        } else {
                            pieces.push((
                                Branch {
                                    curve: t.top,
                                    sign: 0,
                                },
                                lo.clone(),
                                hi.clone(),
                                Some(ca),
                                Some(cb),
                            ));
                        }
                    }
                    if t.xs[i + 1].cmp_exact(&u.xs[j + 1]) == Ordering::Less {
                        i += 1;
                    } else {
                        j += 1;
                    }
                }
            }
        }
        // across the slab's right side
        if si + 1 < slabs.len() {
            let pairs = across_slab(&curves, slab, &slabs[si + 1])?;
            for (ca, cb) in pairs {
                if cells[ca].class != cells[cb].class {
                    return Err(Fail::Unsupported(format!(
                        "internal: class changes across the vertical line x = {}",
                        crate::io::number::nearest_f64(&slab.x1)
                    )));
                }
                uf.union(ca, cb);
            }
        }
    }
    // Number the components.
    let mut comp_of: HashMap<usize, usize> = HashMap::new();
    let mut comps: Vec<Component> = Vec::new();
    let mut biggest: Vec<f64> = Vec::new();
    let mut sums: Vec<(Rational, Rational)> = Vec::new();
    #[allow(clippy::needless_range_loop)]
    for ci in 0..cells.len() {
        let root = uf.find(ci);
        let k = *comp_of.entry(root).or_insert_with(|| {
            comps.push(Component {
                class: cells[ci].class,
                sample_chart: Point2::new(q(0), q(0)),
                sample: Point3::new(q(0), q(0), q(0)),
                area: Iv::point(0.0),
                pieces: Vec::new(),
                cells: 0,
            });
            biggest.push(-1.0);
            sums.push((q(0), q(0)));
            comps.len() - 1
        });
        cells[ci].component = k;
        let c = &mut comps[k];
        sums[k].0 += &cells[ci].area_bounds.0;
        sums[k].1 += &cells[ci].area_bounds.1;
        c.cells += 1;
        if cells[ci].area.lo > biggest[k] {
            biggest[k] = cells[ci].area.lo;
            let (x, y) = &cells[ci].sample;
            c.sample_chart = Point2::new(x - &shear * y, y.clone());
            c.sample = ctx.lift(x, y);
        }
    }
    // The component areas: exact sums of the cells' bounds, rounded
    // outwards once.
    for (c, (lo, hi)) in comps.iter_mut().zip(&sums) {
        c.area = Iv {
            lo: Iv::of(lo).lo,
            hi: Iv::of(hi).hi,
        };
    }
    let mut out_pieces = Vec::new();
    for (b, x0, x1, below, above) in pieces {
        let below = below.map(|c| cells[c].component);
        let above = above.map(|c| cells[c].component);
        if below.is_some() && below == above {
            continue;
        }
        let idx = out_pieces.len();
        for c in [below, above].into_iter().flatten() {
            comps[c].pieces.push(idx);
        }
        out_pieces.push(Piece {
            branch: b,
            x0,
            x1,
            below,
            above,
        });
    }
    Ok(ReceiverRegions {
        receiver: ri,
        shear,
        curves: ctx.curves,
        cells,
        components: comps,
        pieces: out_pieces,
        slabs,
        polygon: poly,
        point: PointData {
            polys: ctx.polys_f.iter().map(|p| (*p).clone()).collect(),
            q1: ctx.q1f.clone(),
            q2: ctx.q2f.clone(),
            back: ctx.back.clone(),
            p0: ctx.p0.clone(),
            px: ctx.px.clone(),
            py: ctx.py.clone(),
        },
    })
}

/// The union of closed intervals as disjoint closed intervals, increasing
/// (intervals that touch are joined).
fn merge_ranges(mut v: Vec<(Rational, Rational)>) -> Vec<(Rational, Rational)> {
    v.sort();
    let mut out: Vec<(Rational, Rational)> = Vec::new();
    for (a, b) in v {
        match out.last_mut() {
            Some(last) if a <= last.1 => {
                if b > last.1 {
                    last.1 = b;
                }
            }
            _ => out.push((a, b)),
        }
    }
    out
}

/// The x-range of the line `y = m x + c` inside a convex counter-clockwise
/// polygon (closed), if it is a segment of positive length.
fn clip_line(
    m: &Rational,
    c: &Rational,
    poly: &[(Rational, Rational)],
) -> Option<(Rational, Rational)> {
    let np = poly.len();
    if np < 3 {
        return None;
    }
    let mut lo: Option<Rational> = None;
    let mut hi: Option<Rational> = None;
    for i in 0..np {
        let (a, b) = (&poly[i], &poly[(i + 1) % np]);
        let (dx, dy) = (&b.0 - &a.0, &b.1 - &a.1);
        // dx (y - a.y) - dy (x - a.x) >= 0 with y = m x + c
        let alpha = &dx * m - &dy;
        let beta = &dx * (c - &a.1) + &dy * &a.0;
        if alpha.is_zero() {
            if !(beta.is_positive() || dx.is_zero() && dy.is_zero()) {
                return None; // outside, or along an edge (the edge is a line already)
            }
            continue;
        }
        let root = -&beta / &alpha;
        if alpha.is_positive() {
            if lo.as_ref().is_none_or(|l| &root > l) {
                lo = Some(root);
            }
        } else if hi.as_ref().is_none_or(|h| &root < h) {
            hi = Some(root);
        }
    }
    match (lo, hi) {
        (Some(x0), Some(x1)) if x0 < x1 => Some((x0, x1)),
        _ => None,
    }
}

/// The common part `(lo, hi)` of the ranges `a` and `b` (each `(low,
/// high)`) in the exact order `cmp`, an end of `a` on a tie; `None` when it
/// is empty or a single point.
fn common_range<'a, T>(
    a: (&'a T, &'a T),
    b: (&'a T, &'a T),
    cmp: impl Fn(&T, &T) -> Ordering,
) -> Option<(&'a T, &'a T)> {
    let lo = if cmp(a.0, b.0) == Ordering::Less {
        b.0
    } else {
        a.0
    };
    let hi = if cmp(a.1, b.1) == Ordering::Greater {
        b.1
    } else {
        a.1
    };
    (cmp(lo, hi) == Ordering::Less).then_some((lo, hi))
}

/// The exact order of two numbers, decided by their enclosures when these
/// are disjoint (then the exact order is theirs) and exactly otherwise.
fn cmp_filtered(a: &Real, ai: Iv, b: &Real, bi: Iv) -> Ordering {
    if ai.hi < bi.lo {
        Ordering::Less
    } else if ai.lo > bi.hi {
        Ordering::Greater
    } else {
        a.cmp_exact(b)
    }
}

/// Value of a branch at a rational abscissa (exact).
fn branch_value(curves: &[Curve], b: &Branch, x: &Rational) -> Option<Quad> {
    curves[b.curve].branch_at(b.sign, x)
}

/// One trapezoid: the second level.
fn trapezoid(
    ctx: &mut Ctx,
    cells: &mut Vec<Cell>,
    x0: &Rational,
    x1: &Rational,
    bottom: &Seg,
    top: &Seg,
) -> R<Trap> {
    let mid = (x0 + x1) * half();
    let yb = |x: &Rational| &bottom.m * x + &bottom.c;
    let yt = |x: &Rational| &top.m * x + &top.c;
    // Where one occluder alone may hide something and its loops' edges
    // are first-level lines (`Ctx::alone`), the class is constant on the
    // trapezoid: no local curves. (The trapezoid lies wholly inside or
    // outside each closed penumbra, whose edges are first-level lines.)
    let single = {
        let x = &mid;
        let y = (yb(x) + yt(x)) * half();
        let (xf, yf) = (
            crate::io::number::nearest_f64(x),
            crate::io::number::nearest_f64(&y),
        );
        let mut inside = (0..ctx.polys_f.len()).filter(|&i| ctx.in_clip(i, x, &y, xf, yf));
        match (inside.next(), inside.next()) {
            (Some(i), None) => ctx.alone[i],
            _ => false,
        }
    };
    // a generic sample: try a few interior points
    let mut occs = if single { Some(Vec::new()) } else { None };
    for (fx, fy) in [(1, 2), (1, 3), (2, 3), (3, 7), (5, 11), (7, 13)] {
        if occs.is_some() {
            break;
        }
        let tx = Rational::new(BigInt::from(fx), BigInt::from(fy + 1));
        let ty = Rational::new(BigInt::from(fy), BigInt::from(fy + fx + 2));
        let x = x0 + (x1 - x0) * &tx;
        let y = yb(&x) + (yt(&x) - yb(&x)) * &ty;
        if let Some(o) = ctx.bindings(&x, &y) {
            occs = Some(o);
            break;
        }
    }
    let occs = occs.ok_or_else(|| {
        Fail::Unsupported(format!(
            "no generic sample point found in the trapezoid at x ~ {}",
            crate::io::number::nearest_f64(&mid)
        ))
    })?;
    // The local curves.
    let mut local: Vec<Curve> = Vec::new();
    let all = occs.iter().any(|o| matches!(o, Occ::All));
    if !all {
        let active: Vec<(&Option<End>, &Option<End>)> = occs
            .iter()
            .filter_map(|o| match o {
                Occ::Active(a, b) => Some((a, b)),
                _ => None,
            })
            .collect();
        let mut consts = vec![q(0), q(1)];
        if let Some(c) = &ctx.back_const {
            consts.push(c.clone());
        }
        for (i, (lo, hi)) in active.iter().enumerate() {
            for e in [*lo, *hi].into_iter().flatten() {
                for c in &consts {
                    local.extend(meet_curve(e, &End::Const(c.clone())));
                }
            }
            for (j, (_, hj)) in active.iter().enumerate() {
                if i != j {
                    if let (Some(a), Some(b)) = (lo, hj) {
                        local.extend(meet_curve(a, b));
                    }
                }
            }
        }
        // conics that are pairs of rational lines are those lines
        let mut split = Vec::new();
        for c in local {
            match c.rational_lines() {
                Some(ls) if !c.c[2].is_zero() => split.extend(ls),
                _ => split.push(c),
            }
        }
        local = split;
    }
    let mut ids: Vec<usize> = Vec::new();
    for c in local {
        if c.is_line() {
            if c.c[4].is_zero() {
                return Err(Fail::Retry);
            }
        } else if c.c[2].is_zero() {
            return Err(Fail::Retry);
        }
        let id = ctx.curve_id(c);
        if id != bottom.curve && id != top.curve && !ids.contains(&id) {
            ids.push(id);
        }
    }
    // Events: (abscissa, pairs of items that meet there).
    let mut events: Vec<Event> = Vec::new();
    {
        let (x0i, x1i) = (Iv::of(x0), Iv::of(x1));
        let sign_of = |it: &Item| match it {
            Item::B(b) => b.sign,
            _ => 0,
        };
        // the trapezoid's curves (for the ordinates of conic-conic meets)
        let here: HashMap<usize, Curve> = ids
            .iter()
            .chain([&bottom.curve, &top.curve])
            .map(|&i| (i, ctx.curves[i].clone()))
            .collect();
        // A meet of two branches at x is a cut only when its point may be
        // inside the trapezoid: not when the branch's enclosure there lies
        // wholly below the bottom's or above the top's (enclosures that
        // separate decide; otherwise the meet is kept, which is harmless).
        // Which branches of two conics meet is known (`Meet::pairs`); a
        // meet with a line is the line's point there, on one of the conic's
        // branches, so a pair is kept when both items may be inside.
        let inside = |it: &Item, xi: Iv| -> bool {
            let Item::B(b) = it else { return true };
            let y = here[&b.curve].branch_interval(b.sign, xi);
            let yb = here[&bottom.curve].branch_interval(0, xi);
            let yt = here[&top.curve].branch_interval(0, xi);
            !(y.hi < yb.lo || y.lo > yt.hi)
        };
        // every meet of `v` strictly inside (x0, x1), for the pairs of
        // items of the two curves that meet there
        let mut push = |v: &[Meet], items_a: &[Item], items_b: &[Item]| {
            for m in v {
                let (x, xi) = (&m.x, &m.iv);
                // strictly inside (x0, x1): the enclosures decide unless
                // they overlap the ends, then the exact comparison
                let after = if xi.lo > x0i.hi {
                    true
                } else if xi.hi < x0i.lo {
                    false
                } else {
                    x.cmp_rational(x0) == Ordering::Greater
                };
                let before = after
                    && if xi.hi < x1i.lo {
                        true
                    } else if xi.lo > x1i.hi {
                        false
                    } else {
                        x.cmp_rational(x1) == Ordering::Less
                    };
                if !before {
                    continue;
                }
                let mut pairs = Vec::new();
                for a in items_a {
                    for b in items_b {
                        let known = match &m.pairs {
                            // a meet with a line (or a vertical tangent):
                            // the point is on both items, so both must
                            // reach into the trapezoid there
                            None => inside(a, *xi) && inside(b, *xi),
                            Some(ps) => ps.contains(&(sign_of(a), sign_of(b))) && inside(a, *xi),
                        };
                        if known {
                            pairs.push((*a, *b));
                        }
                    }
                }
                if !pairs.is_empty() {
                    events.push((x.clone(), *xi, pairs));
                }
            }
        };
        for (n, &i) in ids.iter().enumerate() {
            let g_line = ctx.curves[i].is_line();
            let items = curve_items(i, g_line);
            let with_bottom = ctx.meets(i, bottom.curve)?;
            let with_top = ctx.meets(i, top.curve)?;
            push(&with_bottom, &items, &[Item::Bottom]);
            push(&with_top, &items, &[Item::Top]);
            if !g_line {
                let vt = ctx.meets(i, i)?;
                push(&vt, &items[..1], &items[1..]);
            }
            for &j in &ids[n + 1..] {
                let h_line = ctx.curves[j].is_line();
                let hitems = curve_items(j, h_line);
                let meets = ctx.meets(i, j)?;
                push(&meets, &items, &hitems);
            }
        }
    }
    events.sort_by(|a, b| cmp_filtered(&a.0, a.1, &b.0, b.1));
    let mut merged: Vec<Event> = Vec::new();
    for (x, xi, p) in events {
        match merged.last_mut() {
            Some(last) if cmp_filtered(&last.0, last.1, &x, xi) == Ordering::Equal => {
                last.2.extend(p)
            }
            _ => merged.push((x, xi, p)),
        }
    }
    let mut xs = vec![Real::rational(x0.clone())];
    xs.extend(merged.iter().map(|e| e.0.clone()));
    xs.push(Real::rational(x1.clone()));
    let explained: Vec<Vec<(Item, Item)>> = merged.into_iter().map(|e| e.2).collect();
    let mut subs = Vec::new();
    // each branch's antiderivative at each abscissa of `xs` (and precision)
    // is shared by the cells on its two sides and the sub-slabs on its two
    // sides
    let mut prims = Prims::default();
    for k in 0..xs.len() - 1 {
        let xsamp = between(&xs[k], &xs[k + 1]);
        let (b, t) = (yb(&xsamp), yt(&xsamp));
        let mut brs: Vec<(Branch, Quad)> = Vec::new();
        for &i in &ids {
            for (s, v) in ctx.curves[i].values_at(&xsamp) {
                if v.cmp_rational(&b) == Ordering::Greater && v.cmp_rational(&t) == Ordering::Less {
                    brs.push((Branch { curve: i, sign: s }, v));
                }
            }
        }
        brs.sort_by(|a, b| a.1.cmp_exact(&b.1));
        for w in brs.windows(2) {
            if w[0].1.cmp_exact(&w[1].1) == Ordering::Equal {
                return Err(Fail::Unsupported(format!(
                    "two curves meet inside a cell near x ~ {}",
                    crate::io::number::nearest_f64(&xsamp)
                )));
            }
        }
        let mut ys = vec![Quad::rational(b.clone())];
        ys.extend(brs.iter().map(|x| x.1.clone()));
        ys.push(Quad::rational(t.clone()));
        let mut sub_cells = Vec::new();
        for j in 0..ys.len() - 1 {
            let ysamp = rational_between(&ys[j], &ys[j + 1]);
            let class = ctx.class_at(&xsamp, &ysamp);
            sub_cells.push(cells.len());
            cells.push(Cell {
                class,
                sample: (xsamp.clone(), ysamp),
                area: Iv::point(0.0),
                area_bounds: (q(0), q(0)),
                component: 0,
            });
        }
        let branches: Vec<Branch> = brs.into_iter().map(|x| x.0).collect();
        // areas
        let lower: Vec<Branch> = std::iter::once(Branch {
            curve: bottom.curve,
            sign: 0,
        })
        .chain(branches.iter().cloned())
        .collect();
        let upper: Vec<Branch> = branches
            .iter()
            .cloned()
            .chain(std::iter::once(Branch {
                curve: top.curve,
                sign: 0,
            }))
            .collect();
        for (j, &ci) in sub_cells.iter().enumerate() {
            let (lo, hi) = cell_area(&ctx.curves, &lower[j], &upper[j], &xs, k, &mut prims);
            cells[ci].area = Iv {
                lo: Iv::of(&lo).lo,
                hi: Iv::of(&hi).hi,
            };
            cells[ci].area_bounds = (lo, hi);
        }
        subs.push(Sub {
            branches,
            cells: sub_cells,
        });
    }
    let trap = Trap {
        bottom: bottom.curve,
        top: top.curve,
        xs,
        subs,
        explained,
    };
    Ok(trap)
}

/// The area of a cell between two branches over `(x0, x1)`: rational
/// bounds (dyadic, so that sums stay short) whose relative width is at most
/// `2^-50`, or at most what 1024-bit arithmetic achieves.
fn cell_area(
    curves: &[Curve],
    lower: &Branch,
    upper: &Branch,
    xs: &[Real],
    k: usize,
    prims: &mut Prims,
) -> (Rational, Rational) {
    let (x0, x1) = (&xs[k], &xs[k + 1]);
    // Two lines: the area dm (x1^2 - x0^2) / 2 + dq (x1 - x0) exactly, when
    // the ends share their radical (or are rational).
    if lower.sign == 0 && upper.sign == 0 {
        let (m1, q1) = curves[lower.curve].slope_intercept();
        let (m2, q2) = curves[upper.curve].slope_intercept();
        let strip = match (x0.as_quad(), x1.as_quad()) {
            (Some(a), Some(b)) => line_strip_area(&(m2 - m1), &(q2 - q1), a, b),
            _ => None,
        };
        if let Some(v) = strip {
            if let Some(r) = v.as_rational() {
                return (r.clone(), r.clone());
            }
            let mut bits = 64;
            loop {
                let (lo, hi) = v.bounds(bits);
                let (lo, hi) = (precise::down(&lo, 64), precise::up(&hi, 64));
                if lo.is_positive() && (&hi - &lo) * precise_factor() <= lo || bits >= 1024 {
                    return (lo.max(q(0)), hi);
                }
                bits *= 2;
            }
        }
    }
    let mut best: Option<Ball> = None;
    for p in [64u32, 128, 256, 512, 1024] {
        let mut g = |br: &Branch, i: usize| prims.get(curves, br, xs, i, p);
        let v = (|| {
            let top = g(upper, k + 1)?.sub(&g(upper, k)?, p);
            let bot = g(lower, k + 1)?.sub(&g(lower, k)?, p);
            Some(top.sub(&bot, p))
        })();
        if let Some(v) = v {
            let v = Ball {
                lo: v.lo.max(q(0)),
                hi: v.hi,
            };
            if v.lo.is_positive() && v.width() * precise_factor() <= v.lo {
                return (v.lo, v.hi);
            }
            best = Some(v);
        }
    }
    match best {
        Some(v) => (v.lo, v.hi),
        // No precision sufficed to choose a branch of the closed form (not
        // seen): the bound of the cell's bounding box.
        None => (q(0), bounding_area(curves, lower, upper, x0, x1)),
    }
}

/// Antiderivatives of branches at the abscissas of one trapezoid, by
/// (branch, index in `xs`, precision), computed once.
#[derive(Default)]
struct Prims {
    values: HashMap<(Branch, usize, u32), Option<Ball>>,
    abscissas: HashMap<(usize, u32), Ball>,
}

impl Prims {
    fn get(
        &mut self,
        curves: &[Curve],
        br: &Branch,
        xs: &[Real],
        i: usize,
        p: u32,
    ) -> Option<Ball> {
        if let Some(v) = self.values.get(&(*br, i, p)) {
            return v.clone();
        }
        let x = self
            .abscissas
            .entry((i, p))
            .or_insert_with(|| Ball::of_real(&xs[i], p));
        let v = curves[br.curve].antiderivative_precise(br.sign, x, p);
        self.values.insert((*br, i, p), v.clone());
        v
    }
}

/// `2^50`: the cells' areas are computed to a relative width of `2^-50`.
fn precise_factor() -> Rational {
    Rational::from_integer(BigInt::from(1u64 << 50))
}

/// An upper bound of a cell's area: its abscissa range times the largest
/// difference of the two branches' enclosures over it.
fn bounding_area(
    curves: &[Curve],
    lower: &Branch,
    upper: &Branch,
    x0: &Real,
    x1: &Real,
) -> Rational {
    let x = Iv {
        lo: x0.interval().lo,
        hi: x1.interval().hi,
    };
    let t = curves[upper.curve].branch_interval(upper.sign, x);
    let b = curves[lower.curve].branch_interval(lower.sign, x);
    let h = t.hi - b.lo;
    let w = x.hi - x.lo;
    let v = (h * w * (1.0 + 1e-9)).abs();
    Rational::from_float(v).unwrap_or_else(|| Rational::from_integer(BigInt::from(u64::MAX)))
}

/// `dm (b^2 - a^2) / 2 + dq (b - a)` exactly, if `a` and `b` are rational
/// or share their radicand.
fn line_strip_area(dm: &Rational, dq: &Rational, a: &Quad, b: &Quad) -> Option<Quad> {
    let d = if a.as_rational().is_none() {
        if b.as_rational().is_none() && b.d != a.d {
            return None;
        }
        a.d.clone()
    } else {
        b.d.clone()
    };
    let (a0, a1) = (&a.a, &a.b);
    let (b0, b1) = (&b.a, &b.b);
    // squares: (p + r sqrt d)^2 = p^2 + r^2 d + 2 p r sqrt d
    let sq0 = a0 * a0 + a1 * a1 * &d;
    let sq1 = a0 * a1 * q(2);
    let tq0 = b0 * b0 + b1 * b1 * &d;
    let tq1 = b0 * b1 * q(2);
    let rat = dm * (&tq0 - &sq0) * half() + dq * (b0 - a0);
    let rad = dm * (&tq1 - &sq1) * half() + dq * (b1 - a1);
    Some(Quad::new(rat, rad, d))
}

/// The pairs (left cell index, right cell index) of sub-slabs `k` and
/// `k + 1` of a trapezoid that share a piece of the vertical line between.
fn across_event(curves: &[Curve], t: &Trap, k: usize) -> Result<Vec<(usize, usize)>, String> {
    let c = &t.xs[k + 1];
    let x = c.interval();
    let left = &t.subs[k];
    let right = &t.subs[k + 1];
    let seq = |s: &Sub| -> Vec<Item> {
        std::iter::once(Item::Bottom)
            .chain(s.branches.iter().map(|b| Item::B(*b)))
            .chain(std::iter::once(Item::Top))
            .collect()
    };
    let (ls, rs) = (seq(left), seq(right));
    let mut items: Vec<Item> = ls.clone();
    for it in &rs {
        if !items.contains(it) {
            items.push(*it);
        }
    }
    let value = |it: &Item| -> Iv {
        match it {
            Item::Bottom => curves[t.bottom].branch_interval(0, x),
            Item::Top => curves[t.top].branch_interval(0, x),
            Item::B(b) => curves[b.curve].branch_interval(b.sign, x),
        }
    };
    let vals: Vec<(Item, Iv)> = items.iter().map(|i| (*i, value(i))).collect();
    let rank = cluster(&vals, &t.explained[k], c)?;
    let pos = |s: &[Item]| -> Vec<usize> { s.iter().map(|i| rank[i]).collect() };
    let (lp, rp) = (pos(&ls), pos(&rs));
    let mut out = Vec::new();
    for i in 0..lp.len() - 1 {
        for j in 0..rp.len() - 1 {
            let lo = lp[i].max(rp[j]);
            let hi = lp[i + 1].min(rp[j + 1]);
            if lo < hi {
                out.push((i, j));
            }
        }
    }
    Ok(out)
}

/// Ranks of items on a vertical line from enclosures: overlapping
/// enclosures must be explained as meets by the event.
fn cluster(
    vals: &[(Item, Iv)],
    explained: &[(Item, Item)],
    c: &Real,
) -> Result<HashMap<Item, usize>, String> {
    let mut order: Vec<usize> = (0..vals.len()).collect();
    order.sort_by(|&a, &b| {
        vals[a]
            .1
            .lo
            .partial_cmp(&vals[b].1.lo)
            .unwrap_or(Ordering::Equal)
    });
    let mut rank = HashMap::new();
    let mut r = 0usize;
    let mut group: Vec<usize> = Vec::new();
    let mut group_hi = f64::NEG_INFINITY;
    let ok = |a: &Item, b: &Item| {
        explained
            .iter()
            .any(|(p, q)| (p == a && q == b) || (p == b && q == a))
    };
    let close = |group: &Vec<usize>| -> Result<(), String> {
        for (n, &a) in group.iter().enumerate() {
            for &b in &group[n + 1..] {
                if !ok(&vals[a].0, &vals[b].0) {
                    return Err(format!(
                        "curves too close to separate at x ~ {} (a coincidence the method does not resolve)",
                        c.to_f64()
                    ));
                }
            }
        }
        Ok(())
    };
    for &i in &order {
        if !group.is_empty() && vals[i].1.lo > group_hi {
            close(&group)?;
            for &g in &group {
                rank.insert(vals[g].0, r);
            }
            r += 1;
            group.clear();
            group_hi = f64::NEG_INFINITY;
        }
        group.push(i);
        group_hi = group_hi.max(vals[i].1.hi);
    }
    close(&group)?;
    for &g in &group {
        rank.insert(vals[g].0, r);
    }
    Ok(rank)
}

/// Pairs of cells on the two sides of the vertical line between two slabs
/// that share a piece of it (exact: the abscissa is rational).
fn across_slab(curves: &[Curve], left: &Slab, right: &Slab) -> R<Vec<(usize, usize)>> {
    let x = &left.x1;
    // every cell touching the line, with its (lower, upper) values
    let side = |slab: &Slab, last: bool| -> R<Vec<(usize, Quad, Quad)>> {
        let mut out = Vec::new();
        for t in &slab.traps {
            let s = if last { t.subs.last() } else { t.subs.first() }.expect("subs");
            let mut ys = vec![branch_value(
                curves,
                &Branch {
                    curve: t.bottom,
                    sign: 0,
                },
                x,
            )];
            ys.extend(s.branches.iter().map(|b| branch_value(curves, b, x)));
            ys.push(branch_value(
                curves,
                &Branch {
                    curve: t.top,
                    sign: 0,
                },
                x,
            ));
            let ys: Vec<Quad> = ys
                .into_iter()
                .collect::<Option<Vec<Quad>>>()
                .ok_or_else(|| Fail::Unsupported("a branch undefined at a slab side".into()))?;
            for (j, &ci) in s.cells.iter().enumerate() {
                out.push((ci, ys[j].clone(), ys[j + 1].clone()));
            }
        }
        Ok(out)
    };
    let l = side(left, true)?;
    let r = side(right, false)?;
    let mut out = Vec::new();
    let mut j0 = 0;
    for (ci, lo, hi) in &l {
        // cells are sorted by height on both sides
        while j0 < r.len() && r[j0].2.cmp_exact(lo) != Ordering::Greater {
            j0 += 1;
        }
        let mut j = j0;
        while j < r.len() && r[j].1.cmp_exact(hi) == Ordering::Less {
            if common_range((lo, hi), (&r[j].1, &r[j].2), Quad::cmp_exact).is_some() {
                out.push((*ci, r[j].0));
            }
            j += 1;
        }
    }
    Ok(out)
}

impl ReceiverRegions {
    /// Where a point of the receiver's chart (u, v) lies: exact point
    /// location in the computed regions.
    pub fn locate(&self, p: &Point2<Rational>) -> Location {
        let x = &p.x + &self.shear * &p.y;
        let y = p.y.clone();
        // inside the (convex) polygon?
        let n = self.polygon.len();
        for i in 0..n {
            let (a, b) = (&self.polygon[i], &self.polygon[(i + 1) % n]);
            let o = (&b.0 - &a.0) * (&y - &a.1) - (&b.1 - &a.1) * (&x - &a.0);
            if o.is_negative() {
                return Location::Off;
            }
        }
        let mut touched: Vec<usize> = Vec::new();
        let mut on_curve = false;
        // The slabs are consecutive and sorted: the first one whose right
        // side is at or after x, and the next one when x is on their
        // common side.
        let first = self.slabs.partition_point(|s| s.x1 < x);
        for slab in self.slabs[first..].iter().take_while(|s| s.x0 <= x) {
            // The trapezoids of a slab are sorted upwards and their sides do
            // not cross inside it, so at x their tops (and bottoms) are in
            // order: the first whose top is at or above y, then those whose
            // bottom is at or below y.
            let line_at = |c: usize| {
                let (m, q) = self.curves[c].slope_intercept();
                m * &x + q
            };
            let start = slab.traps.partition_point(|t| line_at(t.top) < y);
            for t in &slab.traps[start..] {
                let (yb, yt) = (line_at(t.bottom), line_at(t.top));
                if yb > y {
                    break;
                }
                if yt < y {
                    continue;
                }
                on_curve |= yb == y || yt == y;
                let (yb, yt) = (Quad::rational(yb), Quad::rational(yt));
                for (k, s) in t.subs.iter().enumerate() {
                    if t.xs[k].cmp_rational(&x) == Ordering::Greater
                        || t.xs[k + 1].cmp_rational(&x) == Ordering::Less
                    {
                        continue;
                    }
                    let mut ys = vec![yb.clone()];
                    for b in &s.branches {
                        match self.curves[b.curve].branch_at(b.sign, &x) {
                            Some(v) => ys.push(v),
                            None => ys.push(yb.clone()), // cannot happen on the closed sub-slab
                        }
                    }
                    ys.push(yt.clone());
                    on_curve |= ys[1..ys.len() - 1]
                        .iter()
                        .any(|v| v.cmp_rational(&y) == Ordering::Equal);
                    for (j, &ci) in s.cells.iter().enumerate() {
                        if ys[j].cmp_rational(&y) != Ordering::Greater
                            && ys[j + 1].cmp_rational(&y) != Ordering::Less
                        {
                            touched.push(ci);
                        }
                    }
                }
            }
        }
        let mut classes: Vec<PointClass> = touched.iter().map(|&c| self.cells[c].class).collect();
        if on_curve && !touched.is_empty() {
            // On a curve a darker class than the cells' around may hold on
            // a set of no area (a face plane through a light end, a
            // critical umbra of one segment): the per-point definition
            // decides the point itself. It is never lighter than the cells
            // around (the umbra and the union of umbra and penumbra are
            // closed), so the darkest class listed is the point's.
            let d = &self.point;
            let p = add3(&add3(&d.p0, &scale3(&d.px, &x)), &scale3(&d.py, &y));
            let polys: Vec<&ConvexPolyhedron<Filtered>> = d.polys.iter().collect();
            classes.push(class_at(&polys, &d.q1, &d.q2, &d.back, &p));
        }
        classes.sort_by_key(|c| class_rank(*c));
        classes.dedup();
        match classes.len() {
            0 => Location::Off,
            1 => Location::Class(classes[0]),
            _ => Location::Boundary(classes),
        }
    }

    /// Binary64 points `(x, y)` of the sheared chart along a piece, at
    /// `n + 1` equally spaced abscissas from its start to its end (the
    /// midpoints of certified enclosures of the branch; for pictures).
    pub fn piece_points(&self, p: &Piece, n: usize) -> Vec<(f64, f64)> {
        let (a, b) = (p.x0.to_f64(), p.x1.to_f64());
        let n = n.max(1);
        (0..=n)
            .map(|i| {
                let x = a + (b - a) * i as f64 / n as f64;
                let y = self.curves[p.branch.curve]
                    .branch_interval(p.branch.sign, Iv::point(x))
                    .mid();
                (x, y)
            })
            .collect()
    }

    /// The components of one class.
    pub fn of_class(&self, c: PointClass) -> impl Iterator<Item = &Component> {
        self.components.iter().filter(move |k| k.class == c)
    }
}

/// The closed class of a boundary point: the umbra and the union of umbra
/// and penumbra are closed sets, so a point on the boundary of several
/// classes belongs to the darkest.
pub fn closure_class(classes: &[PointClass]) -> PointClass {
    *classes
        .iter()
        .max_by_key(|c| class_rank(**c))
        .unwrap_or(&PointClass::Lit)
}
