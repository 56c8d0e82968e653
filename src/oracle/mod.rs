//! The reference oracle: judges another implementation's shadow document
//! (`penumbra-shadows/1`) against the exact loops of this crate.
//!
//! [`check`] computes the exact pairs of a scene and compares every pair of
//! the candidate document with them. Each candidate loop is read exactly
//! (strings as exact rationals, plain JSON numbers as their binary64 values)
//! and projected into the receiver's chart along the chart's dropped axis;
//! every figure is then computed exactly in rational arithmetic, in the
//! Euclidean metric of the receiver plane (docs/oracle.md gives the exact
//! meaning of each):
//!
//! * case agreement and missing or extra pairs;
//! * validity of each loop: repeated vertices, simplicity, orientation,
//!   convexity, the distance of its vertices from the receiver plane;
//! * the areas of the candidate region, of its intersection with the exact
//!   region and of their symmetric difference, by a slab decomposition that
//!   is exact for any loop (non-convex, self-intersecting, clockwise), and
//!   reported as not computed beyond its work bounds (a badly tangled
//!   loop);
//! * the Hausdorff distance between the two closed regions, exact or as a
//!   certified interval ([`HausdorffMethod`]);
//! * the worst vertex deviation (the Hausdorff distance of the vertex sets);
//! * on seeded sample points of the receiver, the points classified
//!   differently (lit, penumbra, umbra).
//!
//! The candidate region of a loop is its trace (the closed edges) together
//! with the points of nonzero winding number: for a simple loop, the closed
//! polygon whatever its orientation. Nothing here panics on any candidate.
//!
//! ```
//! use penumbra::io::output::shadows_json;
//! use penumbra::io::scene::parse_shadows;
//! use penumbra::oracle::{check, Tolerances};
//! use penumbra::{scene_shadows, Construction, Scene};
//! let scene = Scene::from_json(penumbra::DEFAULT_SCENE).unwrap();
//! let pairs = scene_shadows(&scene, Construction::HullIntersection).unwrap();
//! let text = shadows_json(&scene, &pairs, "exact").to_string();
//! let report = check(&scene, &parse_shadows(&text).unwrap(), &Tolerances::exact());
//! assert!(report.passed());
//! ```

mod approx;
pub mod cli;
pub mod corpus;
mod edge_index;
mod geom;
mod hausdorff;
mod report;
mod sample;
mod slabs;
mod validity;

pub use hausdorff::HausdorffMethod;
pub use report::FORMAT as REPORT_FORMAT;
pub use sample::SampleReport;

use crate::io::scene::{
    parse_shadows_with, PairDoc, RegionDoc, SceneError, ShadowLimits, ShadowsDoc,
};
use crate::kernel::{Filtered, Rational, Sign};
use crate::model::scene::{Receiver, Scene};
use crate::shadow::pipeline::{
    scene_shadows, Case, Construction, PairOptions, PairShadow, ShadowError,
};
use geom::{sqrt_approx, sqrt_down, sqrt_up, tolerance, Metric, P2, P3};
use num_traits::{Signed, Zero};
use std::collections::HashMap;
use std::fmt;

/// Tolerances and settings of a check.
#[derive(Debug, Clone, PartialEq)]
pub struct Tolerances {
    /// Largest accepted symmetric-difference area relative to the exact
    /// region's area (a loop passes the area test if it meets this or
    /// `area_abs`).
    pub area_rel: f64,
    /// Largest accepted symmetric-difference area, absolute.
    pub area_abs: f64,
    /// Largest accepted Hausdorff distance, also the largest accepted
    /// distance of a vertex from the receiver plane and depth of a reflex
    /// vertex.
    pub dist: f64,
    /// Largest accepted vertex deviation (`None`: reported, not judged).
    pub vertex_dist: Option<f64>,
    /// Largest accepted fraction of sample points classified differently
    /// (`None`: reported, not judged).
    pub sample_fraction: Option<f64>,
    /// Sample points per receiver (0: no sampling).
    pub samples: usize,
    /// Seed of the sample points.
    pub seed: u64,
    /// Most pieces split per directed Hausdorff distance.
    pub hausdorff_budget: usize,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            area_rel: 1e-9,
            area_abs: 0.0,
            dist: 1e-9,
            vertex_dist: None,
            sample_fraction: None,
            samples: 1000,
            seed: 0,
            hausdorff_budget: 2000,
        }
    }
}

impl Tolerances {
    /// Zero tolerances: only an exactly equal candidate passes.
    pub fn exact() -> Self {
        Tolerances {
            area_rel: 0.0,
            area_abs: 0.0,
            dist: 0.0,
            vertex_dist: Some(0.0),
            sample_fraction: Some(0.0),
            ..Tolerances::default()
        }
    }

    /// Checks that every tolerance is a non-negative number (infinity is
    /// allowed: no limit).
    pub fn validate(&self) -> Result<(), String> {
        let mut all = vec![
            ("area-rel", self.area_rel),
            ("area-abs", self.area_abs),
            ("dist", self.dist),
        ];
        if let Some(v) = self.vertex_dist {
            all.push(("vertex-dist", v));
        }
        if let Some(v) = self.sample_fraction {
            all.push(("sample-fraction", v));
        }
        for (name, v) in all {
            if v.is_nan() || v < 0.0 {
                return Err(format!("--{name} must be a non-negative number, got {v}"));
            }
        }
        Ok(())
    }
}

/// Which loop of a pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Region {
    /// The penumbra loop.
    Penumbra,
    /// The umbra loop.
    Umbra,
}

impl Region {
    /// `"penumbra"` or `"umbra"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Region::Penumbra => "penumbra",
            Region::Umbra => "umbra",
        }
    }
}

/// Orientation of a candidate loop in the receiver chart (seen from the lit
/// side): the sign of its shoelace area.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Orientation {
    /// Positive shoelace area (the format's orientation).
    CounterClockwise,
    /// Negative shoelace area.
    Clockwise,
    /// Zero shoelace area (fewer than three vertices, collinear, or lobes
    /// that cancel).
    Zero,
}

impl Orientation {
    fn of(twice_area: &Rational) -> Self {
        match crate::kernel::Scalar::sign(twice_area) {
            Sign::Positive => Orientation::CounterClockwise,
            Sign::Negative => Orientation::Clockwise,
            Sign::Zero => Orientation::Zero,
        }
    }

    /// `"ccw"`, `"cw"` or `"zero"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Orientation::CounterClockwise => "ccw",
            Orientation::Clockwise => "cw",
            Orientation::Zero => "zero",
        }
    }
}

/// A non-negative length or area given by its exact square.
#[derive(Debug, Clone, PartialEq)]
pub struct Measure {
    /// The exact square.
    pub squared: Rational,
    /// The binary64 value nearest to the square root.
    pub value: f64,
}

impl Measure {
    fn of_square(squared: Rational) -> Self {
        let value = sqrt_approx(&squared);
        Measure { squared, value }
    }

    /// True for zero.
    pub fn is_zero(&self) -> bool {
        self.squared.is_zero()
    }
}

/// An exact ratio.
#[derive(Debug, Clone, PartialEq)]
pub struct Ratio {
    /// The exact value.
    pub exact: Rational,
    /// The nearest binary64 value.
    pub value: f64,
}

/// A certified interval for a distance: `lower^2 <= d^2 <= upper^2` exactly,
/// and `lower <= d <= upper` for the binary64 bounds (rounded outward).
#[derive(Debug, Clone, PartialEq)]
pub struct Interval {
    /// Exact lower bound of the squared distance.
    pub lower_sq: Rational,
    /// Exact upper bound of the squared distance.
    pub upper_sq: Rational,
    /// Binary64 lower bound of the distance.
    pub lower: f64,
    /// Binary64 upper bound of the distance.
    pub upper: f64,
}

impl Interval {
    fn new(lower_sq: Rational, upper_sq: Rational) -> Self {
        Interval {
            lower: sqrt_down(&lower_sq),
            upper: sqrt_up(&upper_sq),
            lower_sq,
            upper_sq,
        }
    }

    fn zero() -> Self {
        Interval::new(Rational::zero(), Rational::zero())
    }

    /// True when the bounds are equal: the distance is known exactly.
    pub fn is_exact(&self) -> bool {
        self.lower_sq == self.upper_sq
    }
}

/// One directed Hausdorff distance and how it was obtained.
#[derive(Debug, Clone, PartialEq)]
pub struct DirectedDistance {
    /// The certified bounds.
    pub bound: Interval,
    /// The method.
    pub method: HausdorffMethod,
}

/// The Hausdorff distance between the candidate region and the exact
/// region, in the receiver plane.
#[derive(Debug, Clone, PartialEq)]
pub struct Hausdorff {
    /// `max over the candidate region of the distance to the exact region`.
    pub candidate_to_exact: DirectedDistance,
    /// `max over the exact region of the distance to the candidate region`.
    pub exact_to_candidate: DirectedDistance,
    /// The larger of the two: the Hausdorff distance.
    pub distance: Interval,
}

/// The Hausdorff distance between the vertex sets, in space (candidate
/// vertices as written, not projected).
#[derive(Debug, Clone, PartialEq)]
pub struct VertexDeviation {
    /// Largest distance from a candidate vertex to its nearest exact vertex.
    pub candidate_to_exact: Measure,
    /// That candidate vertex (index as written).
    pub worst_candidate_vertex: usize,
    /// Largest distance from an exact vertex to its nearest candidate vertex.
    pub exact_to_candidate: Measure,
    /// That exact vertex.
    pub worst_exact_vertex: usize,
    /// The larger of the two.
    pub worst: Measure,
}

/// The figures of one candidate loop against its exact loop. Areas are
/// areas in the receiver plane, given by their exact squares.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopReport {
    /// Which loop.
    pub region: Region,
    /// Vertices of the candidate loop as written.
    pub candidate_vertices: usize,
    /// Vertices of the exact loop.
    pub exact_vertices: usize,
    /// The projected loop is simple (no two edges meet except consecutive
    /// ones at their common vertex), or a region of at most two points.
    pub simple: bool,
    /// The candidate region is convex (a simple loop without reflex vertex,
    /// or a degenerate one).
    pub convex: bool,
    /// Orientation of the projected loop.
    pub orientation: Orientation,
    /// Largest distance of a candidate vertex (as written) from the receiver
    /// plane, and that vertex (`None` without vertices).
    pub off_plane: Option<(Measure, usize)>,
    /// |shoelace area| of the projected loop (the winding-number integral;
    /// its sign is `orientation`).
    pub shoelace_area: Measure,
    /// Area of the candidate region (points of nonzero winding number);
    /// `None` when not computed ([`LoopReport::areas_not_computed`]).
    pub candidate_area: Option<Measure>,
    /// Area of the exact region.
    pub exact_area: Measure,
    /// Area of their intersection (`None`: not computed).
    pub intersection_area: Option<Measure>,
    /// Area of their symmetric difference (`None`: not computed).
    pub sym_diff: Option<Measure>,
    /// `sym_diff / exact_area` (chart-independent, exact); `None` when the
    /// exact area is zero and the symmetric difference is not (infinite),
    /// or when the areas are not computed.
    pub sym_diff_rel: Option<Ratio>,
    /// Set when the three areas above are not computed: the loop's edges
    /// cross (each other or the exact loop's) more often than the slab
    /// decomposition's work bound.
    pub areas_not_computed: Option<AreasNotComputed>,
    /// `None` when exactly one of the regions is empty (infinite distance).
    pub hausdorff: Option<Hausdorff>,
    /// `None` when one of the loops has no vertex.
    pub vertex_deviation: Option<VertexDeviation>,
}

/// Why the areas of a loop were not computed: its edges cross (each other
/// or the exact loop's) `crossings` times, more than the `limit` the slab
/// decomposition takes on; or, within that, its slabs would hold
/// `slab_edges` edge pieces, more than the decomposition computes. A
/// crossing is a pair of edges each of whose ends lie strictly on both
/// sides of the other's line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AreasNotComputed {
    /// Crossing pairs of edges found.
    pub crossings: usize,
    /// The most crossings the decomposition computes.
    pub limit: usize,
    /// With the crossings within the limit: the edge pieces (an edge in
    /// one slab) the slabs would hold, beyond their limit.
    pub slab_edges: Option<usize>,
}

/// A reason for a pair (or the document) to fail the check.
#[derive(Debug, Clone, PartialEq)]
pub enum Defect {
    /// The candidate has no entry for this (receiver, occluder) pair.
    MissingPair,
    /// A candidate entry matches no pair of the scene, or repeats one.
    ExtraPair {
        /// Index in the candidate's `pairs`.
        index: usize,
        /// Its receiver name.
        receiver: String,
        /// Its occluder name.
        occluder: String,
        /// True if the pair exists but was listed before.
        duplicate: bool,
    },
    /// The case label differs (or is not a label of the format).
    WrongCase {
        /// The exact case.
        expected: Case,
        /// The candidate's label.
        found: String,
    },
    /// A simple loop with negative shoelace area.
    Clockwise {
        /// Which loop.
        region: Region,
    },
    /// Two edges of the loop meet other than consecutive edges at their
    /// common vertex (edge `i` runs from vertex `i` to the next one).
    SelfIntersecting {
        /// Which loop.
        region: Region,
        /// First edge.
        first_edge: usize,
        /// Second edge.
        second_edge: usize,
    },
    /// Three or more distinct vertices, all collinear (the format lists a
    /// segment by its two endpoints).
    Degenerate {
        /// Which loop.
        region: Region,
    },
    /// A reflex vertex deeper than the distance tolerance.
    NonConvex {
        /// Which loop.
        region: Region,
        /// The vertex.
        vertex: usize,
        /// Squared distance of the vertex from the line through its neighbours.
        depth_sq: Rational,
    },
    /// A vertex farther from the receiver plane than the distance tolerance.
    OffPlane {
        /// Which loop.
        region: Region,
        /// The farthest vertex.
        vertex: usize,
        /// Its squared distance from the plane.
        distance_sq: Rational,
    },
    /// Exactly one of the candidate and the exact region is empty.
    Emptiness {
        /// Which loop.
        region: Region,
        /// True if the candidate is the empty one.
        candidate_empty: bool,
        /// True if the other region has zero area (a segment or a point):
        /// then the loop fails only a zero distance tolerance.
        zero_area: bool,
    },
    /// The symmetric difference exceeds both area tolerances.
    Area {
        /// Which loop.
        region: Region,
        /// Squared symmetric-difference area.
        sym_diff_sq: Rational,
        /// Relative symmetric difference (`None`: infinite).
        relative: Option<Rational>,
    },
    /// The Hausdorff distance is not certified within the tolerance.
    Distance {
        /// Which loop.
        region: Region,
        /// Lower bound (squared).
        lower_sq: Rational,
        /// Upper bound (squared).
        upper_sq: Rational,
        /// True if certified beyond the tolerance (lower bound above it),
        /// false if undecided (the interval contains the tolerance).
        certified: bool,
    },
    /// The vertex deviation exceeds `vertex_dist`.
    VertexDeviation {
        /// Which loop.
        region: Region,
        /// Squared deviation.
        distance_sq: Rational,
    },
    /// The loop has more vertices than the oracle examines
    /// ([`max_loop_vertices`]); its figures are not computed.
    TooManyVertices {
        /// Which loop.
        region: Region,
        /// Vertices written.
        count: usize,
        /// The limit for this pair.
        limit: usize,
    },
    /// A coordinate of the loop is a number that cannot be judged (not
    /// finite, outside the scene range, or longer than the reader's limit);
    /// the loop's figures are not computed.
    BadCoordinate {
        /// Which loop.
        region: Region,
        /// The vertex.
        vertex: usize,
        /// The coordinate (0 x, 1 y, 2 z).
        axis: usize,
        /// What is wrong with it.
        problem: String,
    },
    /// The fraction of sample points classified differently exceeds
    /// `sample_fraction`.
    Samples {
        /// Points classified differently.
        mismatched: usize,
        /// Points sampled.
        points: usize,
    },
}

impl Defect {
    /// A short kebab-case name of the kind of defect (the JSON `kind`).
    pub fn kind(&self) -> &'static str {
        match self {
            Defect::MissingPair => "missing-pair",
            Defect::ExtraPair { .. } => "extra-pair",
            Defect::WrongCase { .. } => "wrong-case",
            Defect::Clockwise { .. } => "clockwise",
            Defect::SelfIntersecting { .. } => "self-intersecting",
            Defect::Degenerate { .. } => "degenerate",
            Defect::NonConvex { .. } => "non-convex",
            Defect::OffPlane { .. } => "off-plane",
            Defect::Emptiness { .. } => "emptiness",
            Defect::Area { .. } => "area",
            Defect::Distance { .. } => "distance",
            Defect::VertexDeviation { .. } => "vertex-deviation",
            Defect::TooManyVertices { .. } => "too-many-vertices",
            Defect::BadCoordinate { .. } => "bad-coordinate",
            Defect::Samples { .. } => "samples",
        }
    }

    /// The loop concerned, if any.
    pub fn region(&self) -> Option<Region> {
        match self {
            Defect::Clockwise { region }
            | Defect::SelfIntersecting { region, .. }
            | Defect::Degenerate { region }
            | Defect::NonConvex { region, .. }
            | Defect::OffPlane { region, .. }
            | Defect::Emptiness { region, .. }
            | Defect::Area { region, .. }
            | Defect::Distance { region, .. }
            | Defect::VertexDeviation { region, .. }
            | Defect::TooManyVertices { region, .. }
            | Defect::BadCoordinate { region, .. } => Some(*region),
            _ => None,
        }
    }
}

/// A deviation from the format that does not fail the check.
#[derive(Debug, Clone, PartialEq)]
pub enum Note {
    /// A vertex equal (in the chart) to the one before it, cyclically (a
    /// repeated closing vertex included); ignored for the geometry.
    RepeatedVertex {
        /// Which loop.
        region: Region,
        /// The repeated vertex.
        vertex: usize,
    },
    /// Three consecutive collinear vertices.
    CollinearVertex {
        /// Which loop.
        region: Region,
        /// The middle vertex.
        vertex: usize,
    },
    /// A reflex vertex within the distance tolerance.
    SlightlyReflex {
        /// Which loop.
        region: Region,
        /// The vertex.
        vertex: usize,
        /// Squared distance from the line through its neighbours.
        depth_sq: Rational,
    },
    /// The first vertex is not the lexicographically smallest.
    NotCanonicalStart {
        /// Which loop.
        region: Region,
    },
    /// The declared `area_sq` is not the exact squared area of the vertices
    /// as written.
    AreaSqMismatch {
        /// Which loop.
        region: Region,
        /// Declared.
        declared: Rational,
        /// Computed from the written vertices.
        computed: Rational,
    },
    /// The declared `area_sq` is a number that cannot be read (not finite or
    /// too long); it is ignored.
    AreaSqUnreadable {
        /// Which loop.
        region: Region,
        /// What is wrong with it.
        problem: String,
    },
    /// The exact pair is `unsupported`: the oracle has no answer, the pair
    /// is not judged.
    NotJudged {
        /// The exact pair's reason.
        reason: String,
    },
    /// The candidate's pairs are not in scene order (receivers major).
    OrderDiffers,
    /// The loop's areas are not computed: its edges cross more often than
    /// the slab decomposition takes on ([`AreasNotComputed`]).
    AreasNotComputed {
        /// Which loop.
        region: Region,
        /// Why.
        why: AreasNotComputed,
    },
}

impl Note {
    /// A short kebab-case name (the JSON `kind`).
    pub fn kind(&self) -> &'static str {
        match self {
            Note::RepeatedVertex { .. } => "repeated-vertex",
            Note::CollinearVertex { .. } => "collinear-vertex",
            Note::SlightlyReflex { .. } => "slightly-reflex",
            Note::NotCanonicalStart { .. } => "not-canonical-start",
            Note::AreaSqMismatch { .. } => "area-sq-mismatch",
            Note::AreaSqUnreadable { .. } => "area-sq-unreadable",
            Note::NotJudged { .. } => "not-judged",
            Note::OrderDiffers => "order-differs",
            Note::AreasNotComputed { .. } => "areas-not-computed",
        }
    }
}

fn approx(q: &Rational) -> f64 {
    crate::io::number::nearest_f64(q)
}

impl fmt::Display for Defect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = |r: &Region| r.as_str();
        match self {
            Defect::MissingPair => write!(f, "missing pair: the candidate has no entry"),
            Defect::ExtraPair {
                index,
                receiver,
                occluder,
                duplicate,
            } => {
                let why = if *duplicate {
                    "repeats an earlier entry"
                } else {
                    "matches no pair of the scene"
                };
                write!(
                    f,
                    "extra pair: candidate pairs[{index}] ({receiver}/{occluder}) {why}"
                )
            }
            Defect::WrongCase { expected, found } => {
                write!(
                    f,
                    "wrong case: expected {}, found {found:?}",
                    expected.as_str()
                )
            }
            Defect::Clockwise { region } => write!(f, "{}: clockwise loop", r(region)),
            Defect::SelfIntersecting {
                region,
                first_edge,
                second_edge,
            } => write!(
                f,
                "{}: self-intersecting loop (edges {first_edge} and {second_edge} meet)",
                r(region)
            ),
            Defect::Degenerate { region } => {
                write!(
                    f,
                    "{}: degenerate loop (3 or more collinear vertices)",
                    r(region)
                )
            }
            Defect::NonConvex {
                region,
                vertex,
                depth_sq,
            } => write!(
                f,
                "{}: non-convex at vertex {vertex} (reflex depth {:.3e})",
                r(region),
                sqrt_approx(depth_sq)
            ),
            Defect::OffPlane {
                region,
                vertex,
                distance_sq,
            } => write!(
                f,
                "{}: off the receiver plane (vertex {vertex} at distance {:.3e})",
                r(region),
                sqrt_approx(distance_sq)
            ),
            Defect::Emptiness {
                region,
                candidate_empty,
                zero_area,
            } => {
                let (a, b) = if *candidate_empty {
                    ("candidate", "exact")
                } else {
                    ("exact", "candidate")
                };
                let why = if *zero_area {
                    " (it has zero area: distance 0+, beyond a zero tolerance)"
                } else {
                    ""
                };
                write!(
                    f,
                    "{}: the {a} region is empty, the {b} one is not{why}",
                    r(region)
                )
            }
            Defect::Area {
                region,
                sym_diff_sq,
                relative,
            } => {
                let rel = relative
                    .as_ref()
                    .map_or("inf".to_string(), |q| format!("{:.3e}", approx(q)));
                write!(
                    f,
                    "{}: symmetric difference {:.3e} (relative {rel}) beyond tolerance",
                    r(region),
                    sqrt_approx(sym_diff_sq)
                )
            }
            Defect::Distance {
                region,
                lower_sq,
                upper_sq,
                certified,
            } => write!(
                f,
                "{}: Hausdorff distance in [{:.3e}, {:.3e}] {}",
                r(region),
                sqrt_down(lower_sq),
                sqrt_up(upper_sq),
                if *certified {
                    "beyond tolerance"
                } else {
                    "not certified within tolerance"
                }
            ),
            Defect::VertexDeviation {
                region,
                distance_sq,
            } => write!(
                f,
                "{}: vertex deviation {:.3e} beyond tolerance",
                r(region),
                sqrt_approx(distance_sq)
            ),
            Defect::TooManyVertices {
                region,
                count,
                limit,
            } => write!(
                f,
                "{}: {count} vertices, more than the {limit} the oracle examines",
                r(region)
            ),
            Defect::BadCoordinate {
                region,
                vertex,
                axis,
                problem,
            } => write!(
                f,
                "{}: vertex {vertex} coordinate {} is {problem}",
                r(region),
                ["x", "y", "z"].get(*axis).copied().unwrap_or("?")
            ),
            Defect::Samples { mismatched, points } => write!(
                f,
                "samples: {mismatched} of {points} points classified differently, beyond tolerance"
            ),
        }
    }
}

impl fmt::Display for Note {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Note::RepeatedVertex { region, vertex } => {
                write!(
                    f,
                    "{}: vertex {vertex} repeats the previous one",
                    region.as_str()
                )
            }
            Note::CollinearVertex { region, vertex } => write!(
                f,
                "{}: vertex {vertex} is collinear with its neighbours",
                region.as_str()
            ),
            Note::SlightlyReflex {
                region,
                vertex,
                depth_sq,
            } => write!(
                f,
                "{}: vertex {vertex} is reflex by {:.3e} (within tolerance)",
                region.as_str(),
                sqrt_approx(depth_sq)
            ),
            Note::NotCanonicalStart { region } => write!(
                f,
                "{}: the loop does not start at its lexicographically smallest vertex",
                region.as_str()
            ),
            Note::AreaSqMismatch {
                region,
                declared,
                computed,
            } => write!(
                f,
                "{}: declared area_sq {:.6e} differs from the vertices' {:.6e}",
                region.as_str(),
                approx(declared),
                approx(computed)
            ),
            Note::AreaSqUnreadable { region, problem } => write!(
                f,
                "{}: declared area_sq ignored: {problem}",
                region.as_str()
            ),
            Note::NotJudged { reason } => {
                write!(f, "not judged: the exact pair is unsupported ({reason})")
            }
            Note::OrderDiffers => write!(f, "the candidate's pairs are not in scene order"),
            Note::AreasNotComputed { region, why } => match why.slab_edges {
                None => write!(
                    f,
                    "{}: sym-diff not computed beyond {} crossings (the edges cross {} times)",
                    region.as_str(),
                    why.limit,
                    why.crossings
                ),
                Some(k) => write!(
                    f,
                    "{}: sym-diff not computed beyond {} edge pieces in the slabs ({k} here)",
                    region.as_str(),
                    slabs::SLAB_EDGE_LIMIT
                ),
            },
        }
    }
}

/// The result for one exact pair of the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct PairReport {
    /// Receiver name.
    pub receiver: String,
    /// Occluder name.
    pub occluder: String,
    /// Receiver index in the scene.
    pub receiver_index: usize,
    /// Occluder index in the scene.
    pub occluder_index: usize,
    /// The exact case.
    pub expected_case: Case,
    /// Index of the matching candidate entry.
    pub candidate_index: Option<usize>,
    /// The candidate's case label.
    pub candidate_case: Option<String>,
    /// False when the exact pair is `unsupported` (nothing to compare with).
    pub judged: bool,
    /// Penumbra figures (when judged and present).
    pub penumbra: Option<LoopReport>,
    /// Umbra figures (when judged and present).
    pub umbra: Option<LoopReport>,
    /// Sample points classified differently (when judged, present, and
    /// sampling is on).
    pub samples: Option<SampleReport>,
    /// Everything that fails the pair.
    pub defects: Vec<Defect>,
    /// Deviations that do not fail it.
    pub notes: Vec<Note>,
}

impl PairReport {
    /// The candidate's label is the exact case.
    pub fn case_agrees(&self) -> bool {
        self.candidate_case.as_deref() == Some(self.expected_case.as_str())
    }

    /// No defect.
    pub fn passed(&self) -> bool {
        self.defects.is_empty()
    }

    /// Whether a defect of the given [`Defect::kind`] was found (for the
    /// given loop, when `region` is given).
    pub fn has(&self, kind: &str, region: Option<Region>) -> bool {
        self.defects
            .iter()
            .any(|d| d.kind() == kind && (region.is_none() || d.region() == region))
    }

    /// The report of one loop.
    pub fn region(&self, region: Region) -> Option<&LoopReport> {
        match region {
            Region::Penumbra => self.penumbra.as_ref(),
            Region::Umbra => self.umbra.as_ref(),
        }
    }
}

/// The result of a check.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// The tolerances used.
    pub tolerances: Tolerances,
    /// One entry per exact pair, in scene order (receivers major).
    pub pairs: Vec<PairReport>,
    /// Defects of the document as a whole (extra pairs).
    pub defects: Vec<Defect>,
    /// Notes on the document as a whole.
    pub notes: Vec<Note>,
    /// The exact pairs could not be computed (never expected on a validated
    /// scene); the check fails.
    pub internal_error: Option<String>,
}

impl Report {
    /// Every pair within tolerance, no extra pair, no internal error.
    pub fn passed(&self) -> bool {
        self.internal_error.is_none()
            && self.defects.is_empty()
            && self.pairs.iter().all(PairReport::passed)
    }

    /// Every defect, the document's first.
    pub fn all_defects(&self) -> impl Iterator<Item = &Defect> {
        self.defects
            .iter()
            .chain(self.pairs.iter().flat_map(|p| p.defects.iter()))
    }

    /// The report of the pair with these names.
    pub fn pair(&self, receiver: &str, occluder: &str) -> Option<&PairReport> {
        self.pairs
            .iter()
            .find(|p| p.receiver == receiver && p.occluder == occluder)
    }
}

/// Defects and notes collected while checking.
#[derive(Debug, Default)]
pub(crate) struct Findings {
    pub defects: Vec<Defect>,
    pub notes: Vec<Note>,
}

/// The exact loops of every pair of `scene`, computed on the filtered
/// kernel (whose every decision is the exact one) and written as their
/// exact values: the same pairs as the exact kernel gives, faster.
pub fn exact_pairs(scene: &Scene<Rational>) -> Result<Vec<PairShadow<Rational>>, ShadowError> {
    let fast = scene.convert::<Filtered>();
    let pairs = scene_shadows(&fast, PairOptions::loops(Construction::HullIntersection))?;
    Ok(pairs
        .iter()
        .map(|p| {
            p.map(|x| crate::kernel::Scalar::to_rational(x).expect("a filtered value is finite"))
        })
        .collect())
}

/// Checks a candidate document against the exact loops of `scene`.
pub fn check(scene: &Scene<Rational>, candidate: &ShadowsDoc, tol: &Tolerances) -> Report {
    match exact_pairs(scene) {
        Ok(exact) => check_pairs(scene, &exact, candidate, tol),
        Err(e) => Report {
            tolerances: tol.clone(),
            pairs: vec![],
            defects: vec![],
            notes: vec![],
            internal_error: Some(e.to_string()),
        },
    }
}

/// The limits of the candidate reader for a scene whose exact pairs are
/// `exact`: an exact-number string may be as long as the longest exact
/// value of the answer (every coordinate and every `area_sq`, as this crate
/// writes them) twice over, and at least [`MIN_NUMBER_LEN`] bytes (room for
/// any binary64 value written exactly as a decimal or a fraction). The
/// longer a number, the more the judging costs; this bound ties that cost to
/// the size of the answer, so a candidate cannot make the check much dearer
/// than computing the answer, while every exact value of the answer is read.
pub fn candidate_limits(exact: &[PairShadow<Rational>]) -> ShadowLimits {
    use crate::io::output::area_squared_exact;
    // Decimal digits of an integer of `bits` bits: at most
    // floor(bits log10 2) + 1 <= bits * 0.30103 + 1.
    let digits = |bits: u64| (bits.saturating_mul(30_103) / 100_000 + 1) as usize;
    let len = |q: &Rational| digits(q.numer().bits()) + digits(q.denom().bits()) + 2;
    let mut longest = 0usize;
    for e in exact {
        for region in [&e.penumbra, &e.umbra] {
            for p in region {
                for c in [&p.x, &p.y, &p.z] {
                    longest = longest.max(len(c));
                }
            }
            longest = longest.max(len(&area_squared_exact(region)));
        }
    }
    ShadowLimits {
        max_number_len: longest.saturating_mul(2).max(MIN_NUMBER_LEN),
    }
}

/// The least limit on a candidate's exact-number strings, in bytes (see
/// [`candidate_limits`]).
pub const MIN_NUMBER_LEN: usize = 4096;

/// Reads a candidate document for `scene` and checks it: the exact pairs
/// first, then the candidate with the limits they give
/// ([`candidate_limits`]). `Err` when the text is not a shadows document
/// (the error names the JSON path); a document with broken numbers is read
/// and fails the check instead.
pub fn check_text(
    scene: &Scene<Rational>,
    candidate: &str,
    tol: &Tolerances,
) -> Result<Report, SceneError> {
    match exact_pairs(scene) {
        Ok(exact) => {
            let doc = parse_shadows_with(candidate, &candidate_limits(&exact))?;
            Ok(check_pairs(scene, &exact, &doc, tol))
        }
        Err(e) => {
            parse_shadows_with(candidate, &ShadowLimits::default())?;
            Ok(Report {
                tolerances: tol.clone(),
                pairs: vec![],
                defects: vec![],
                notes: vec![],
                internal_error: Some(e.to_string()),
            })
        }
    }
}

/// Checks a candidate document against exact pairs already computed (by
/// [`scene_shadows`] on `scene`).
pub fn check_pairs(
    scene: &Scene<Rational>,
    exact: &[PairShadow<Rational>],
    candidate: &ShadowsDoc,
    tol: &Tolerances,
) -> Report {
    use rayon::prelude::*;
    let name = |e: &PairShadow<Rational>| {
        (
            scene
                .receivers
                .get(e.receiver)
                .map_or_else(|| format!("#{}", e.receiver), |r| r.name.clone()),
            scene
                .occluders
                .get(e.occluder)
                .map_or_else(|| format!("#{}", e.occluder), |o| o.name.clone()),
        )
    };
    let exact_keys: HashMap<(String, String), usize> = exact
        .iter()
        .enumerate()
        .map(|(i, e)| (name(e), i))
        .collect();
    let mut first: HashMap<(String, String), usize> = HashMap::new();
    let mut defects = Vec::new();
    for (index, c) in candidate.pairs.iter().enumerate() {
        let key = (c.receiver.clone(), c.occluder.clone());
        let known = exact_keys.contains_key(&key);
        if known && !first.contains_key(&key) {
            first.insert(key, index);
        } else {
            defects.push(Defect::ExtraPair {
                index,
                receiver: c.receiver.clone(),
                occluder: c.occluder.clone(),
                duplicate: known,
            });
        }
    }
    let mut notes = Vec::new();
    let order: Vec<usize> = exact
        .iter()
        .filter_map(|e| first.get(&name(e)).copied())
        .collect();
    if order.windows(2).any(|w| w[0] > w[1]) {
        notes.push(Note::OrderDiffers);
    }
    let samples: Vec<Vec<P2>> = if exact.is_empty() || tol.samples == 0 {
        vec![vec![]; scene.receivers.len()]
    } else {
        scene
            .receivers
            .par_iter()
            .enumerate()
            .map(|(i, r)| sample::points(&r.polygon, tol.samples, tol.seed, i))
            .collect()
    };
    let pairs = exact
        .par_iter()
        .map(|e| {
            let (receiver, occluder) = name(e);
            let ci = first.get(&(receiver.clone(), occluder.clone())).copied();
            let mut report = PairReport {
                receiver,
                occluder,
                receiver_index: e.receiver,
                occluder_index: e.occluder,
                expected_case: e.case,
                candidate_index: ci,
                candidate_case: ci.map(|i| candidate.pairs[i].case.clone()),
                judged: e.case != Case::Unsupported,
                penumbra: None,
                umbra: None,
                samples: None,
                defects: vec![],
                notes: vec![],
            };
            let Some(rec) = scene.receivers.get(e.receiver) else {
                return report;
            };
            if !report.judged {
                report.notes.push(Note::NotJudged {
                    reason: e.reason.clone().unwrap_or_default(),
                });
                return report;
            }
            let Some(ci) = ci else {
                report.defects.push(Defect::MissingPair);
                return report;
            };
            let pts = samples.get(e.receiver).map_or(&[][..], |v| &v[..]);
            compare_pair(&mut report, rec, e, &candidate.pairs[ci], pts, tol);
            report
        })
        .collect();
    Report {
        tolerances: tol.clone(),
        pairs,
        defects,
        notes,
        internal_error: None,
    }
}

fn compare_pair(
    report: &mut PairReport,
    rec: &Receiver<Rational>,
    exact: &PairShadow<Rational>,
    cand: &PairDoc,
    samples: &[P2],
    tol: &Tolerances,
) {
    let mut found = Findings::default();
    if !report.case_agrees() {
        found.defects.push(Defect::WrongCase {
            expected: exact.case,
            found: cand.case.clone(),
        });
    }
    let mut too_many = false;
    for (region, e, c) in [
        (Region::Penumbra, &exact.penumbra, &cand.penumbra),
        (Region::Umbra, &exact.umbra, &cand.umbra),
    ] {
        if let Some(b) = &c.bad_coordinate {
            found.defects.push(Defect::BadCoordinate {
                region,
                vertex: b.vertex,
                axis: b.axis,
                problem: b.problem.clone(),
            });
            too_many = true;
            continue;
        }
        if let Some(why) = &c.bad_area_sq {
            found.notes.push(Note::AreaSqUnreadable {
                region,
                problem: why.clone(),
            });
        }
        let limit = max_loop_vertices(e.len());
        if c.vertices.len() > limit {
            found.defects.push(Defect::TooManyVertices {
                region,
                count: c.vertices.len(),
                limit,
            });
            too_many = true;
        }
    }
    if too_many {
        report.defects.extend(found.defects);
        report.notes.extend(found.notes);
        return;
    }
    let metric = Metric::of(&rec.chart);
    let mut cycles = Vec::new();
    let mut exact_charts = Vec::new();
    // The two loops are judged independently (in parallel); their findings
    // are appended in order, penumbra first.
    let judge = |region: Region, e: &[P3], c: &RegionDoc| {
        let mut own = Findings::default();
        let e_chart: Vec<P2> = e.iter().map(|p| rec.chart.to_chart(p)).collect();
        let (lr, cycle) = compare_loop(region, rec, &metric, e, &e_chart, c, tol, &mut own);
        (lr, cycle, e_chart, own)
    };
    let (pen, umb) = rayon::join(
        || judge(Region::Penumbra, &exact.penumbra, &cand.penumbra),
        || judge(Region::Umbra, &exact.umbra, &cand.umbra),
    );
    for (region, (lr, cycle, e_chart, own)) in [(Region::Penumbra, pen), (Region::Umbra, umb)] {
        match region {
            Region::Penumbra => report.penumbra = Some(lr),
            Region::Umbra => report.umbra = Some(lr),
        }
        found.defects.extend(own.defects);
        found.notes.extend(own.notes);
        cycles.push(cycle);
        exact_charts.push(e_chart);
    }
    if !samples.is_empty() {
        let s = sample::compare(
            samples,
            &exact_charts[0],
            &exact_charts[1],
            &cycles[0],
            &cycles[1],
        );
        if let Some(t) = tol.sample_fraction.and_then(tolerance) {
            let frac = Rational::new(s.mismatched.into(), s.points.max(1).into());
            if frac > t {
                found.defects.push(Defect::Samples {
                    mismatched: s.mismatched,
                    points: s.points,
                });
            }
        }
        report.samples = Some(s);
    }
    report.defects.extend(found.defects);
    report.notes.extend(found.notes);
}

/// The most vertices of a candidate loop that the oracle examines, for an
/// exact loop of `exact` vertices: `1000 + 4 exact` (the simplicity test is
/// quadratic in the number of vertices).
pub fn max_loop_vertices(exact: usize) -> usize {
    1000 + 4 * exact
}

fn sq(q: Option<Rational>) -> Option<Rational> {
    q.map(|t| &t * &t)
}

#[allow(clippy::too_many_arguments)]
fn compare_loop(
    region: Region,
    rec: &Receiver<Rational>,
    metric: &Metric,
    exact: &[P3],
    e_chart: &[P2],
    cand: &RegionDoc,
    tol: &Tolerances,
    found: &mut Findings,
) -> (LoopReport, Vec<P2>) {
    let dist_sq = sq(tolerance(tol.dist));
    let a = validity::analyse(
        region,
        rec,
        metric,
        &cand.vertices,
        cand.area_sq.as_ref(),
        dist_sq.as_ref(),
        found,
    );
    // A simple candidate (the usual case) has its areas from one clipping;
    // any other, from the slab decomposition (the same values), which also
    // gives the Hausdorff subdivision its pieces when it needs them. A
    // decomposition beyond its crossing limit gives neither: the areas are
    // not computed, and the subdivision starts from the exact region's own
    // trapezoids.
    let mut pieces = None;
    let mut not_computed = None;
    let e_cycle = approx::Cycle::new(e_chart.to_vec());
    let areas = if a.simple && a.cycle.len() >= 3 && e_chart.len() >= 3 {
        Some(slabs::simple_areas(&a.cycle, &e_cycle))
    } else {
        let want = hausdorff::needs_pieces(&a.cycle.pts, a.convex_region, e_chart);
        match slabs::decompose(&a.cycle.pts, e_chart, true, want) {
            Ok((areas, p)) => {
                if want {
                    pieces = Some((p, false));
                }
                Some(areas.expect("asked for"))
            }
            Err(t) => {
                if want {
                    pieces = Some((slabs::region_pieces(e_chart), true));
                }
                let why = AreasNotComputed {
                    crossings: t.crossings,
                    limit: t.limit,
                    slab_edges: t.slab_edges,
                };
                found.notes.push(Note::AreasNotComputed { region, why });
                not_computed = Some(why);
                None
            }
        }
    };
    let half = Rational::new(1.into(), 2.into());
    let exact_chart_area = if e_chart.len() >= 3 {
        geom::twice_area_of(&e_cycle.fr).abs() * &half
    } else {
        Rational::zero()
    };
    let plane_area = |chart_area: &Rational| {
        Measure::of_square(geom::mul_lowest(
            &geom::square_lowest(chart_area),
            &metric.area_scale_sq,
        ))
    };
    let sym_diff_rel = areas.as_ref().and_then(|areas| {
        if exact_chart_area.is_zero() {
            areas.sym_diff.is_zero().then(|| Ratio {
                exact: Rational::zero(),
                value: 0.0,
            })
        } else {
            let q = geom::div_lowest(&areas.sym_diff, &exact_chart_area);
            Some(Ratio {
                value: approx(&q),
                exact: q,
            })
        }
    });
    let sym_diff = areas.as_ref().map(|areas| plane_area(&areas.sym_diff));
    if let Some(sym_diff) = sym_diff.as_ref().filter(|m| !m.is_zero()) {
        let abs_ok = sq(tolerance(tol.area_abs)).is_none_or(|t| sym_diff.squared <= t);
        let rel_ok = match (tolerance(tol.area_rel), &sym_diff_rel) {
            (None, _) => true,
            (Some(t), Some(r)) => r.exact <= t,
            (Some(_), None) => false,
        };
        if !abs_ok && !rel_ok {
            found.defects.push(Defect::Area {
                region,
                sym_diff_sq: sym_diff.squared.clone(),
                relative: sym_diff_rel.as_ref().map(|r| r.exact.clone()),
            });
        }
    }
    let hausdorff = match (a.cycle.pts.is_empty(), e_chart.is_empty()) {
        (true, true) => {
            let zero = DirectedDistance {
                bound: Interval::zero(),
                method: HausdorffMethod::Vertices,
            };
            Some(Hausdorff {
                candidate_to_exact: zero.clone(),
                exact_to_candidate: zero,
                distance: Interval::zero(),
            })
        }
        (true, false) | (false, true) => {
            let candidate_empty = a.cycle.pts.is_empty();
            let other: &[P2] = if candidate_empty {
                e_chart
            } else {
                &a.cycle.pts
            };
            if other.len() <= 2 {
                // The empty set against a segment or a point: distance 0+
                // (docs/oracle.md, section 4.6), reported as 0 and judged
                // strictly below.
                let zero = || DirectedDistance {
                    bound: Interval::zero(),
                    method: HausdorffMethod::EmptyRegion,
                };
                Some(Hausdorff {
                    candidate_to_exact: zero(),
                    exact_to_candidate: zero(),
                    distance: Interval::zero(),
                })
            } else {
                found.defects.push(Defect::Emptiness {
                    region,
                    candidate_empty,
                    zero_area: false,
                });
                None
            }
        }
        (false, false) => {
            let ce = hausdorff::candidate_to_exact(metric, &a.cycle.pts, e_chart);
            let ec = hausdorff::exact_to_candidate(
                metric,
                &a.cycle.pts,
                a.convex_region,
                e_chart,
                tol.hausdorff_budget,
                pieces,
            );
            let distance = Interval::new(
                (&ce.lower).max(&ec.lower).clone(),
                (&ce.upper).max(&ec.upper).clone(),
            );
            let directed = |d: hausdorff::Directed| DirectedDistance {
                bound: Interval::new(d.lower, d.upper),
                method: d.method,
            };
            Some(Hausdorff {
                candidate_to_exact: directed(ce),
                exact_to_candidate: directed(ec),
                distance,
            })
        }
    };
    if let (Some(h), Some(t)) = (&hausdorff, &dist_sq) {
        let empty_against_degenerate =
            matches!(h.exact_to_candidate.method, HausdorffMethod::EmptyRegion);
        if empty_against_degenerate {
            if t.is_zero() {
                found.defects.push(Defect::Emptiness {
                    region,
                    candidate_empty: a.cycle.pts.is_empty(),
                    zero_area: true,
                });
            }
        } else if &h.distance.upper_sq > t {
            found.defects.push(Defect::Distance {
                region,
                lower_sq: h.distance.lower_sq.clone(),
                upper_sq: h.distance.upper_sq.clone(),
                certified: &h.distance.lower_sq > t,
            });
        }
    }
    let vertex_deviation = vertex_deviation(&a.raw, exact);
    if let (Some(v), Some(t)) = (&vertex_deviation, tol.vertex_dist.and_then(tolerance)) {
        if v.worst.squared > &t * &t {
            found.defects.push(Defect::VertexDeviation {
                region,
                distance_sq: v.worst.squared.clone(),
            });
        }
    }
    let report = LoopReport {
        region,
        candidate_vertices: cand.vertices.len(),
        exact_vertices: exact.len(),
        simple: a.simple,
        convex: a.convex_region,
        orientation: a.orientation,
        off_plane: a.off_plane.map(|(d, i)| (Measure::of_square(d), i)),
        shoelace_area: plane_area(&(a.twice_area.abs() * &half)),
        candidate_area: areas.as_ref().map(|a| plane_area(&a.candidate)),
        exact_area: plane_area(&exact_chart_area),
        intersection_area: areas.as_ref().map(|a| plane_area(&a.intersection)),
        sym_diff,
        sym_diff_rel,
        areas_not_computed: not_computed,
        hausdorff,
        vertex_deviation,
    };
    (report, a.cycle.pts)
}

fn vertex_deviation(cand: &[P3], exact: &[P3]) -> Option<VertexDeviation> {
    let (ca, ea) = (approx::approx3_all(cand), approx::approx3_all(exact));
    let directed = |from: &[P3], fa: &[approx::Approx3], to: &[P3], ta: &[approx::Approx3]| {
        let sorted = approx::SortedPoints3::new(ta);
        from.iter()
            .zip(fa)
            .enumerate()
            .filter_map(|(i, (p, pa))| {
                approx::nearest_point3_sorted(p, pa, to, ta, &sorted).map(|d| (d, i))
            })
            .max_by(|a, b| a.0.cmp(&b.0))
    };
    let (ce, ci) = directed(cand, &ca, exact, &ea)?;
    let (ec, ei) = directed(exact, &ea, cand, &ca)?;
    let worst = Measure::of_square((&ce).max(&ec).clone());
    Some(VertexDeviation {
        candidate_to_exact: Measure::of_square(ce),
        worst_candidate_vertex: ci,
        exact_to_candidate: Measure::of_square(ec),
        worst_exact_vertex: ei,
        worst,
    })
}

/// The sample points of receiver `receiver` used by a check with these
/// settings, in space (exact points of the receiver polygon), so that a
/// figure of the report can be reproduced independently.
pub fn sample_points(
    scene: &Scene<Rational>,
    receiver: usize,
    samples: usize,
    seed: u64,
) -> Vec<P3> {
    match scene.receivers.get(receiver) {
        None => vec![],
        Some(r) => sample::points(&r.polygon, samples, seed, receiver)
            .iter()
            .map(|p| r.chart.lift(p))
            .collect(),
    }
}
