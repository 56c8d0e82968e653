//! The independent paths checked against each other (docs/verification.md):
//! one place for the agreement checks that the tests, the fuzz targets and
//! the bench run, each returning the first [`Disagreement`] it finds instead
//! of panicking, so a caller decides what a disagreement means (a failed
//! test, a crash to save, a line of a report).
//!
//! * [`constructions`]: the three constructions (hull and intersection,
//!   strings, volume tracing) give identical pairs, and the first two the same
//!   unclipped construction;
//! * [`filtered_against`] and [`same_pairs`]: the filtered kernel (its
//!   certified first pass and its recomputations) gives the exact kernel's
//!   pairs, field by field, with and without the unclipped detail;
//! * [`at_point`] and [`against_loops`]: at a point of a receiver, membership
//!   in the loops agrees with the shadow function (the hidden part of the
//!   light), the direct classification by the definitions and the shadow
//!   volumes in space; [`on_samples`] runs [`at_point`] on [`samples`].
//!
//! Every comparison is exact: points are compared as rationals.
//!
//! ```
//! use penumbra::testing::verify;
//! use penumbra::Scene;
//! let scene = Scene::from_json(penumbra::DEFAULT_SCENE).unwrap();
//! let pairs = verify::constructions(&scene).unwrap();
//! for pair in &pairs {
//!     verify::on_samples(&scene, pair).unwrap();
//! }
//! ```

use crate::kernel::{Filtered, Point2, Point3, Rational, Scalar};
use crate::model::contains;
use crate::shadow::{classify_direct, hidden_interval, inside_all, Hidden, PointClass};
use crate::{
    occluder_view, scene_shadows, Case, Construction, Light, OccluderView, PairOptions, PairShadow,
    Scene, ShadowError,
};
use std::fmt;

/// One of the independent ways of computing (part of) a shadow.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Path {
    /// A construction on the exact kernel, keeping the unclipped detail.
    Exact(Construction),
    /// A construction on the filtered kernel; `loops_only` when it was asked
    /// for the clipped loops alone ([`PairOptions::loops`]).
    Filtered {
        /// The construction.
        construction: Construction,
        /// Whether the unclipped detail was left out.
        loops_only: bool,
    },
    /// Membership of a point in a pair's loops (closed regions).
    Loops,
    /// The hidden part of the light seen from a point
    /// ([`crate::shadow::hidden_interval`]).
    ShadowFunction,
    /// The classification by the definitions
    /// ([`crate::shadow::classify_direct`]).
    Direct,
    /// The penumbra volume's half-spaces.
    PenumbraVolume,
    /// The umbra volume's half-spaces.
    UmbraVolume,
}

impl fmt::Display for Path {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Path::Exact(c) => write!(f, "{c:?} (exact)"),
            Path::Filtered {
                construction,
                loops_only: false,
            } => write!(f, "{construction:?} (filtered)"),
            Path::Filtered {
                construction,
                loops_only: true,
            } => write!(f, "{construction:?} (filtered, loops only)"),
            Path::Loops => f.write_str("the loops"),
            Path::ShadowFunction => f.write_str("the shadow function"),
            Path::Direct => f.write_str("the direct classification"),
            Path::PenumbraVolume => f.write_str("the penumbra volume"),
            Path::UmbraVolume => f.write_str("the umbra volume"),
        }
    }
}

/// The first difference found between two paths.
#[derive(Debug, Clone, PartialEq)]
pub enum Disagreement {
    /// One path failed where the other did not, or both failed differently.
    Failed {
        /// The path compared against.
        left: Path,
        /// The path that failed (or failed differently).
        right: Path,
        /// What each path gave: an error or `ok`.
        left_gave: String,
        /// What the other path gave.
        right_gave: String,
    },
    /// The two paths gave different numbers of pairs.
    Count {
        /// The path compared against.
        left: Path,
        /// The other path.
        right: Path,
        /// The number of pairs of `left`.
        left_count: usize,
        /// The number of pairs of `right`.
        right_count: usize,
    },
    /// One field of a pair differs between the two paths.
    Pair {
        /// The pair's receiver index (as `left` gave it).
        receiver: usize,
        /// The pair's occluder index (as `left` gave it).
        occluder: usize,
        /// The path compared against.
        left: Path,
        /// The other path.
        right: Path,
        /// The field: `"pair order"`, `"case"`, `"reason"`, `"penumbra"`,
        /// `"umbra"`, `"penumbra chart"`, `"umbra chart"`, `"detail"`, `"C1'"`,
        /// `"C2'"`, `"C1' sources"`, `"C2' sources"`, `"unclipped penumbra"`,
        /// `"unclipped umbra"`.
        field: &'static str,
        /// The field's value from `left` (`{:?}` text).
        left_value: String,
        /// The field's value from `right`.
        right_value: String,
    },
    /// Two paths say different things about a point of a pair's receiver.
    Point {
        /// The pair's receiver index.
        receiver: usize,
        /// The pair's occluder index.
        occluder: usize,
        /// The path compared against (the loops, as a rule).
        left: Path,
        /// The other path.
        right: Path,
        /// The point in space (on the receiver's plane).
        point: Box<Point3<Rational>>,
        /// What `left` says (`"in the penumbra"`, `"umbra"`, ...).
        left_says: String,
        /// What `right` says.
        right_says: String,
    },
}

impl fmt::Display for Disagreement {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Disagreement::Failed {
                left,
                right,
                left_gave,
                right_gave,
            } => write!(f, "{left} gave {left_gave}, {right} gave {right_gave}"),
            Disagreement::Count {
                left,
                right,
                left_count,
                right_count,
            } => write!(f, "{left} gave {left_count} pairs, {right} {right_count}"),
            Disagreement::Pair {
                receiver,
                occluder,
                left,
                right,
                field,
                left_value,
                right_value,
            } => write!(
                f,
                "receiver {receiver}, occluder {occluder}: {field} differs:\n  \
                 {left}: {left_value}\n  {right}: {right_value}"
            ),
            Disagreement::Point {
                receiver,
                occluder,
                left,
                right,
                point,
                left_says,
                right_says,
            } => write!(
                f,
                "receiver {receiver}, occluder {occluder}, at ({}, {}, {}): \
                 {left} says {left_says}, {right} says {right_says}",
                point.x, point.y, point.z
            ),
        }
    }
}

impl std::error::Error for Disagreement {}

/// The constructions, in the order [`constructions`] compares them.
pub const CONSTRUCTIONS: [Construction; 3] = [
    Construction::HullIntersection,
    Construction::Strings,
    Construction::Volumes,
];

/// Compares one field of two pairs.
fn field<T: PartialEq + fmt::Debug>(
    pair: (usize, usize),
    paths: (Path, Path),
    name: &'static str,
    a: &T,
    b: &T,
) -> Result<(), Disagreement> {
    if a == b {
        return Ok(());
    }
    Err(Disagreement::Pair {
        receiver: pair.0,
        occluder: pair.1,
        left: paths.0,
        right: paths.1,
        field: name,
        left_value: format!("{a:?}"),
        right_value: format!("{b:?}"),
    })
}

/// The pairs of `path` (the exact kernel), or why they failed.
fn run_exact(
    scene: &Scene<Rational>,
    c: Construction,
) -> Result<Vec<PairShadow<Rational>>, Disagreement> {
    scene_shadows(scene, c).map_err(|e| Disagreement::Failed {
        left: Path::Exact(Construction::HullIntersection),
        right: Path::Exact(c),
        left_gave: "pairs".into(),
        right_gave: e.to_string(),
    })
}

/// Runs the three constructions on the exact kernel and compares them: none
/// fails, each gives one pair per receiver and occluder, in the same order,
/// with the same case, reason, loops and chart loops; the hull and the
/// strings constructions also have the same unclipped construction (C1',
/// C2', and the loops before clipping), or neither has one. Returns the
/// pairs of the hull and intersection construction.
pub fn constructions(scene: &Scene<Rational>) -> Result<Vec<PairShadow<Rational>>, Disagreement> {
    let hull = run_exact(scene, Construction::HullIntersection)?;
    let expected = scene.receivers.len() * scene.occluders.len();
    if hull.len() != expected {
        return Err(Disagreement::Count {
            left: Path::Exact(Construction::HullIntersection),
            right: Path::Exact(Construction::HullIntersection),
            left_count: expected,
            right_count: hull.len(),
        });
    }
    constructions_against(scene, &hull)?;
    Ok(hull)
}

/// [`constructions`] given the pairs `hull` of the hull and intersection
/// construction: the strings and volume constructions agree with them.
pub fn constructions_against(
    scene: &Scene<Rational>,
    hull: &[PairShadow<Rational>],
) -> Result<(), Disagreement> {
    for c in [Construction::Strings, Construction::Volumes] {
        let other = run_exact(scene, c)?;
        let paths = (Path::Exact(Construction::HullIntersection), Path::Exact(c));
        if other.len() != hull.len() {
            return Err(Disagreement::Count {
                left: paths.0,
                right: paths.1,
                left_count: hull.len(),
                right_count: other.len(),
            });
        }
        for (h, o) in hull.iter().zip(&other) {
            let at = (h.receiver, h.occluder);
            field(at, paths, "pair order", &at, &(o.receiver, o.occluder))?;
            field(at, paths, "case", &h.case, &o.case)?;
            field(at, paths, "reason", &h.reason, &o.reason)?;
            field(at, paths, "penumbra", &h.penumbra, &o.penumbra)?;
            field(at, paths, "umbra", &h.umbra, &o.umbra)?;
            field(
                at,
                paths,
                "penumbra chart",
                &h.penumbra_chart,
                &o.penumbra_chart,
            )?;
            field(at, paths, "umbra chart", &h.umbra_chart, &o.umbra_chart)?;
            if c != Construction::Strings {
                continue;
            }
            field(
                at,
                paths,
                "detail",
                &h.detail.is_some(),
                &o.detail.is_some(),
            )?;
            if let (Some(hd), Some(od)) = (&h.detail, &o.detail) {
                field(at, paths, "C1'", &hd.c1.points, &od.c1.points)?;
                field(at, paths, "C2'", &hd.c2.points, &od.c2.points)?;
                field(at, paths, "unclipped penumbra", &hd.penumbra, &od.penumbra)?;
                field(at, paths, "unclipped umbra", &hd.umbra, &od.umbra)?;
            }
        }
    }
    Ok(())
}

/// A filtered kernel's points as exact rationals (`None` for a value that is
/// not finite, which a filtered pair never has).
fn exact_points<P, F: Fn(&P) -> Option<Q>, Q>(points: &[P], f: F) -> Option<Vec<Q>> {
    points.iter().map(f).collect()
}

fn rational2(p: &Point2<Filtered>) -> Option<Point2<Rational>> {
    Some(Point2::new(p.x.to_rational()?, p.y.to_rational()?))
}

fn rational3(p: &Point3<Filtered>) -> Option<Point3<Rational>> {
    p.convert()
}

/// Compares filtered pairs `f` (computed by `path`) with exact ones `e`
/// (computed by `against`), field by field: pair order, case, reason, the
/// loops and chart loops, whether there is an unclipped detail, and the
/// detail itself (C1' and C2' with their vertex sources, the unclipped
/// loops).
pub fn same_pairs(
    against: Path,
    path: Path,
    f: &[PairShadow<Filtered>],
    e: &[PairShadow<Rational>],
) -> Result<(), Disagreement> {
    let paths = (against, path);
    if f.len() != e.len() {
        return Err(Disagreement::Count {
            left: against,
            right: path,
            left_count: e.len(),
            right_count: f.len(),
        });
    }
    for (a, b) in f.iter().zip(e) {
        let at = (b.receiver, b.occluder);
        let two = |name, v: &[Point2<Filtered>], w: &Vec<Point2<Rational>>| {
            field(
                at,
                paths,
                name,
                w,
                &exact_points(v, rational2).unwrap_or_default(),
            )
        };
        let three = |name, v: &[Point3<Filtered>], w: &Vec<Point3<Rational>>| {
            field(
                at,
                paths,
                name,
                w,
                &exact_points(v, rational3).unwrap_or_default(),
            )
        };
        field(at, paths, "pair order", &at, &(a.receiver, a.occluder))?;
        field(at, paths, "case", &b.case, &a.case)?;
        field(at, paths, "reason", &b.reason, &a.reason)?;
        three("penumbra", &a.penumbra, &b.penumbra)?;
        three("umbra", &a.umbra, &b.umbra)?;
        two("penumbra chart", &a.penumbra_chart, &b.penumbra_chart)?;
        two("umbra chart", &a.umbra_chart, &b.umbra_chart)?;
        field(
            at,
            paths,
            "detail",
            &b.detail.is_some(),
            &a.detail.is_some(),
        )?;
        if let (Some(da), Some(db)) = (&a.detail, &b.detail) {
            two("C1'", &da.c1.points, &db.c1.points)?;
            field(at, paths, "C1' sources", &db.c1.sources, &da.c1.sources)?;
            two("C2'", &da.c2.points, &db.c2.points)?;
            field(at, paths, "C2' sources", &db.c2.sources, &da.c2.sources)?;
            two("unclipped penumbra", &da.penumbra, &db.penumbra)?;
            two("unclipped umbra", &da.umbra, &db.umbra)?;
        }
    }
    Ok(())
}

/// The filtered kernel against the exact kernel's result `exact` for
/// construction `c` on `scene`: the same error, or pairs identical field by
/// field ([`same_pairs`]), both with the unclipped detail and with the loops
/// alone ([`PairOptions::loops`]: the filtered kernel then defers fewer
/// values, indexed differently, and its recomputation must match too).
pub fn filtered_against(
    scene: &Scene<Rational>,
    c: Construction,
    exact: Result<&[PairShadow<Rational>], &ShadowError>,
) -> Result<(), Disagreement> {
    let filtered = scene.convert::<Filtered>();
    let (against, full, loops) = (
        Path::Exact(c),
        Path::Filtered {
            construction: c,
            loops_only: false,
        },
        Path::Filtered {
            construction: c,
            loops_only: true,
        },
    );
    let failed = |path, e: Option<&ShadowError>, f: Option<&ShadowError>| Disagreement::Failed {
        left: against,
        right: path,
        left_gave: e.map_or("pairs".into(), |e| e.to_string()),
        right_gave: f.map_or("pairs".into(), |e| e.to_string()),
    };
    let e = match (scene_shadows(&filtered, c), exact) {
        (Ok(f), Ok(e)) => {
            same_pairs(against, full, &f, e)?;
            e
        }
        (Err(fe), Err(ee)) if fe == *ee => return Ok(()),
        (f, e) => return Err(failed(full, e.err(), f.as_ref().err())),
    };
    let only = scene_shadows(&filtered, PairOptions::loops(c))
        .map_err(|err| failed(loops, None, Some(&err)))?;
    let without: Vec<PairShadow<Rational>> = e
        .iter()
        .cloned()
        .map(|mut p| {
            p.detail = None;
            p
        })
        .collect();
    same_pairs(against, loops, &only, &without)
}

/// What a membership pair `(in penumbra, in umbra)` says about a point.
fn class_of(in_penumbra: bool, in_umbra: bool) -> PointClass {
    if in_umbra {
        PointClass::Umbra
    } else if in_penumbra {
        PointClass::Penumbra
    } else {
        PointClass::Lit
    }
}

fn says(inside: bool, region: &str) -> String {
    format!("{} the {region}", if inside { "in" } else { "not in" })
}

/// The pair's loops and the path `right` disagree at `p`: the loops say
/// `left_says`, the other path `right_says`.
fn loops_disagree(
    pair: &PairShadow<Rational>,
    p: &Point3<Rational>,
    right: Path,
    left_says: String,
    right_says: String,
) -> Disagreement {
    Disagreement::Point {
        receiver: pair.receiver,
        occluder: pair.occluder,
        left: Path::Loops,
        right,
        point: Box::new(p.clone()),
        left_says,
        right_says,
    }
}

/// Checks a point `p` of the pair's receiver plane whose membership in the
/// pair's closed loops is `(in_penumbra, in_umbra)` (however the caller
/// decided it) against the direct classification under `light` and against
/// the penumbra and umbra volumes of `view`.
pub fn against_loops(
    pair: &PairShadow<Rational>,
    poly: &crate::ConvexPolyhedron<Rational>,
    light: &Light<Rational>,
    view: &OccluderView<Rational>,
    p: &Point3<Rational>,
    (in_penumbra, in_umbra): (bool, bool),
) -> Result<(), Disagreement> {
    let point =
        |right, left_says, right_says| loops_disagree(pair, p, right, left_says, right_says);
    let from_loops = class_of(in_penumbra, in_umbra);
    let direct = classify_direct(poly, p, &light.q1, &light.q2);
    if direct != from_loops {
        return Err(point(
            Path::Direct,
            format!("{from_loops:?}"),
            format!("{direct:?}"),
        ));
    }
    let in_volume = inside_all(&view.volumes.penumbra, p);
    if in_volume != in_penumbra {
        return Err(point(
            Path::PenumbraVolume,
            says(in_penumbra, "penumbra"),
            says(in_volume, "penumbra volume"),
        ));
    }
    let in_volume = inside_all(view.volumes.umbra(), p);
    if in_volume != in_umbra {
        return Err(point(
            Path::UmbraVolume,
            says(in_umbra, "umbra"),
            says(in_volume, "umbra volume"),
        ));
    }
    Ok(())
}

/// Checks the hidden part `hidden` of the light seen from `p` (the point of
/// chart point `s` of the pair's receiver) against the pair's chart loops:
/// `s` is in the closed penumbra exactly when something is hidden, and in the
/// closed umbra exactly when all of the light is.
pub fn loops_vs_hidden(
    pair: &PairShadow<Rational>,
    s: &Point2<Rational>,
    p: &Point3<Rational>,
    hidden: &Hidden<Rational>,
) -> Result<(), Disagreement> {
    let (in_penumbra, in_umbra) = (
        contains(&pair.penumbra_chart, s),
        contains(&pair.umbra_chart, s),
    );
    let point = |left_says| {
        let right_says = format!("{hidden:?} hidden");
        loops_disagree(pair, p, Path::ShadowFunction, left_says, right_says)
    };
    if in_penumbra != (*hidden != Hidden::Nothing) {
        return Err(point(says(in_penumbra, "penumbra")));
    }
    if in_umbra != hidden.is_all() {
        return Err(point(says(in_umbra, "umbra")));
    }
    Ok(())
}

/// At chart point `s` of the pair's receiver (skipped when outside the
/// receiver polygon): the loops agree with the shadow function
/// ([`loops_vs_hidden`]), the direct classification and the volumes of
/// `view` ([`against_loops`]).
pub fn at_point(
    scene: &Scene<Rational>,
    pair: &PairShadow<Rational>,
    view: &OccluderView<Rational>,
    s: &Point2<Rational>,
) -> Result<(), Disagreement> {
    let rec = &scene.receivers[pair.receiver];
    if !contains(&rec.polygon, s) {
        return Ok(());
    }
    let poly = &scene.occluders[pair.occluder].polyhedron;
    let p = rec.chart.lift(s);
    let hidden = hidden_interval(poly, &p, &scene.light.q1, &scene.light.q2);
    loops_vs_hidden(pair, s, &p, &hidden)?;
    let membership = (
        contains(&pair.penumbra_chart, s),
        contains(&pair.umbra_chart, s),
    );
    against_loops(pair, poly, &scene.light, view, &p, membership)
}

/// Rational n/d.
fn q(n: i64, d: i64) -> Rational {
    Rational::new(n.into(), d.into())
}

/// The sample points of a pair: a 7 x 7 grid over the penumbra's box (over
/// the receiver's box when the penumbra is empty), widened by 1/3 on each
/// side, and for each edge of both loops its start vertex, its midpoint and
/// the points just off the midpoint on either side (1/1000 of the edge).
pub fn samples(scene: &Scene<Rational>, pair: &PairShadow<Rational>) -> Vec<Point2<Rational>> {
    let mut out: Vec<Point2<Rational>> = Vec::new();
    for region in [&pair.penumbra_chart, &pair.umbra_chart] {
        let n = region.len();
        for i in 0..n {
            let a = &region[i];
            let b = &region[(i + 1) % n];
            out.push(a.clone());
            let mid = a.add(b).scale(&q(1, 2));
            let e = b.sub(a);
            let nrm = Point2::new(e.y.clone(), -e.x.clone()).scale(&q(1, 1000));
            out.push(mid.add(&nrm));
            out.push(mid.sub(&nrm));
            out.push(mid);
        }
    }
    let rec = &scene.receivers[pair.receiver];
    let base = if pair.penumbra_chart.is_empty() {
        &rec.polygon
    } else {
        &pair.penumbra_chart
    };
    let (Some(x0), Some(x1), Some(y0), Some(y1)) = (
        base.iter().map(|p| &p.x).min(),
        base.iter().map(|p| &p.x).max(),
        base.iter().map(|p| &p.y).min(),
        base.iter().map(|p| &p.y).max(),
    ) else {
        return out;
    };
    let (dx, dy) = (x1 - x0 + q(2, 3), y1 - y0 + q(2, 3));
    for i in 0..=6 {
        for j in 0..=6 {
            out.push(Point2::new(
                x0 - q(1, 3) + &dx * q(i, 6),
                y0 - q(1, 3) + &dy * q(j, 6),
            ));
        }
    }
    out
}

/// [`at_point`] on every one of the pair's [`samples`], for a pair that is
/// neither unsupported nor on a receiver facing away from (a part of) the
/// light; other pairs have nothing to compare and pass.
pub fn on_samples(
    scene: &Scene<Rational>,
    pair: &PairShadow<Rational>,
) -> Result<(), Disagreement> {
    let plane = scene.receivers[pair.receiver].chart.plane();
    let lit = plane.side(&scene.light.q1) == crate::kernel::Sign::Positive
        && plane.side(&scene.light.q2) == crate::kernel::Sign::Positive;
    if pair.case == Case::Unsupported || !lit {
        return Ok(());
    }
    let poly = &scene.occluders[pair.occluder].polyhedron;
    let view =
        occluder_view(pair.occluder, poly, &scene.light).map_err(|e| Disagreement::Failed {
            left: Path::Exact(Construction::HullIntersection),
            right: Path::Exact(Construction::Volumes),
            left_gave: "pairs".into(),
            right_gave: format!("no occluder view: {e}"),
        })?;
    for s in samples(scene, pair) {
        at_point(scene, pair, &view, &s)?;
    }
    Ok(())
}
