//! Checking the combined regions (`penumbra::regions`, issue 20) against
//! the per-point path of `penumbra classify` (`shadow::PointClassifier`,
//! which shares no code with the decomposition): point location
//! ([`ReceiverRegions::locate`]) must give every point the class that
//! `classify` gives it, and the certified areas must hold the Monte Carlo
//! estimate of `classify` within its statistical error.
//!
//! The points of one receiver ([`check_receiver`]):
//!
//! * random binary64 points of the receiver's bounding box, and as many of
//!   the *window* (the bounding box of the boundary pieces of every
//!   penumbra and umbra component, a little enlarged), where the classes
//!   change;
//! * around every end of every boundary piece (the corners of the regions,
//!   where segments and conic arcs meet): the end itself when it is a
//!   rational point, the nearest binary64 point and its eight neighbours
//!   one ulp away in each coordinate, and eight points 2^-40 and 2^-20
//!   (times the coordinates' magnitude) away;
//! * on every piece, at the middle abscissa: the point of the branch when
//!   it is rational, else the ordinate rounded below and above, and the
//!   binary64 neighbours of both.
//!
//! A point on a boundary is located as `Boundary` with the classes around
//! it, and its class is the darkest of them (the umbra and the union of
//! umbra and penumbra are closed sets); a point off the receiver must be
//! located `Off`. The Monte Carlo estimate draws points uniformly in the
//! window (which holds every penumbra and umbra component) and classifies
//! them with `classify`; the fraction of each class times the window's
//! area must lie within four standard deviations of the certified area.

use crate::io::number::nearest_f64;
use crate::kernel::{next_down as down, next_up as up, Point2, Rational};
use crate::model::contains;
use crate::model::scene::Scene;
use crate::regions::algebraic::Real;
use crate::regions::{closure_class, Location, ReceiverRegions};
use crate::rng::SplitMix64;
use crate::shadow::{PointClass, PointClassifier};
use std::collections::HashSet;
use std::fmt;

/// What to check on one receiver.
#[derive(Debug, Clone, Copy)]
pub struct CheckOptions {
    /// Random points in the receiver's bounding box (and as many again in
    /// the window of the shadows).
    pub random: usize,
    /// Points for the Monte Carlo estimate of the areas (0: none).
    pub monte_carlo: usize,
    /// The seed of the random points.
    pub seed: u64,
    /// At most this many boundary pieces get points at their ends and
    /// middles (the first ones, in the order of `ReceiverRegions::pieces`).
    pub max_pieces: usize,
}

impl Default for CheckOptions {
    fn default() -> Self {
        CheckOptions {
            random: 1000,
            monte_carlo: 2000,
            seed: 1,
            max_pieces: usize::MAX,
        }
    }
}

/// A point where point location and `classify` disagree.
#[derive(Debug, Clone)]
pub struct Mismatch {
    /// The point in the receiver's chart.
    pub chart: Point2<Rational>,
    /// What point location said.
    pub located: Location,
    /// The class by `classify` (`None`: the point is off the receiver).
    pub classified: Option<PointClass>,
    /// Which kind of point it was.
    pub kind: &'static str,
}

/// The Monte Carlo check of one class's area.
#[derive(Debug, Clone, Copy)]
pub struct AreaCheck {
    /// The class.
    pub class: PointClass,
    /// The certified area (sum of the components' intervals).
    pub certified: (f64, f64),
    /// The estimate: the class's fraction of the points times the window's
    /// area.
    pub estimate: f64,
    /// The estimate's standard deviation (from the certified fraction).
    pub sigma: f64,
}

impl AreaCheck {
    /// The distance of the estimate from the certified interval, in
    /// standard deviations.
    pub fn z(&self) -> f64 {
        let d = if self.estimate < self.certified.0 {
            self.certified.0 - self.estimate
        } else if self.estimate > self.certified.1 {
            self.estimate - self.certified.1
        } else {
            0.0
        };
        if self.sigma > 0.0 {
            d / self.sigma
        } else if d == 0.0 {
            0.0
        } else {
            f64::INFINITY
        }
    }
}

/// What was checked on one receiver and what disagreed.
#[derive(Debug, Clone, Default)]
pub struct CheckReport {
    /// Random points on the receiver (of the bounding box and the window).
    pub random: usize,
    /// Points at and around the ends of the boundary pieces.
    pub ends: usize,
    /// The distinct ends (corners of the regions) they are around.
    pub end_points: usize,
    /// Of those, ends that are rational points, checked exactly.
    pub exact_ends: usize,
    /// Points on and next to the middles of the pieces.
    pub on_pieces: usize,
    /// Points off the receiver (located `Off` as they must be, or listed
    /// in `mismatches`).
    pub off: usize,
    /// Points per class by `classify` (lit, penumbra, umbra).
    pub classes: [usize; 3],
    /// Disagreements (empty when all agree).
    pub mismatches: Vec<Mismatch>,
    /// The area checks (penumbra and umbra), when asked for.
    pub areas: Vec<AreaCheck>,
    /// Components whose sample point `classify` puts in another class.
    pub bad_samples: usize,
    /// The components' certified areas add up to the receiver's area.
    pub areas_add_up: bool,
}

impl CheckReport {
    /// Every point agrees, every sample has its class, the areas add up
    /// and hold the estimates within `z` standard deviations.
    pub fn passed(&self, z: f64) -> bool {
        self.mismatches.is_empty()
            && self.bad_samples == 0
            && self.areas_add_up
            && self.areas.iter().all(|a| a.z() <= z)
    }

    /// Points checked in all.
    pub fn points(&self) -> usize {
        self.random + self.ends + self.on_pieces
    }
}

impl fmt::Display for CheckReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} points ({} random, {} around {} piece ends ({} exact), {} on pieces; {} off the receiver; lit {}, penumbra {}, umbra {}), {} disagreeing",
            self.points(),
            self.random,
            self.ends,
            self.end_points,
            self.exact_ends,
            self.on_pieces,
            self.off,
            self.classes[0],
            self.classes[1],
            self.classes[2],
            self.mismatches.len()
        )?;
        for a in &self.areas {
            write!(
                f,
                "; {:?} area [{:.9}, {:.9}] vs {:.9} +- {:.2e} (z {:.2})",
                a.class,
                a.certified.0,
                a.certified.1,
                a.estimate,
                a.sigma,
                a.z()
            )?;
        }
        if self.bad_samples > 0 {
            write!(
                f,
                "; {} component samples of another class",
                self.bad_samples
            )?;
        }
        if !self.areas_add_up {
            write!(f, "; the areas do not add up to the receiver's")?;
        }
        Ok(())
    }
}

/// The crate's generator, with draws of binary64 values in `[lo, hi]`.
struct Mix(SplitMix64);

impl Mix {
    fn unit(&mut self, lo: f64, hi: f64) -> f64 {
        (lo + (hi - lo) * self.0.next_f64()).clamp(lo, hi)
    }
}

fn rat(v: f64) -> Rational {
    Rational::from_float(v).unwrap_or_default()
}

fn class_index(c: PointClass) -> usize {
    match c {
        PointClass::Lit => 0,
        PointClass::Penumbra => 1,
        PointClass::Umbra => 2,
    }
}

/// A rectangle of the chart, binary64.
#[derive(Debug, Clone, Copy)]
struct Window {
    u: (f64, f64),
    v: (f64, f64),
}

impl Window {
    fn area(&self) -> f64 {
        (self.u.1 - self.u.0) * (self.v.1 - self.v.0)
    }
}

struct Checker<'a> {
    scene: &'a Scene<Rational>,
    classifier: &'a PointClassifier<'a>,
    r: &'a ReceiverRegions,
    report: CheckReport,
}

impl Checker<'_> {
    /// The class of a chart point by `classify` (`None`: off the receiver).
    fn classified(&self, c: &Point2<Rational>) -> Result<Option<PointClass>, String> {
        let rec = &self.scene.receivers[self.r.receiver];
        if !contains(&rec.polygon, c) {
            return Ok(None);
        }
        let p = rec.chart.lift(c);
        let k = self
            .classifier
            .classify(&p, Some(self.r.receiver))
            .map_err(|e| e.to_string())?;
        Ok(Some(k.shadow.class()))
    }

    /// Checks one point; returns its class by `classify`.
    fn check(
        &mut self,
        c: Point2<Rational>,
        kind: &'static str,
    ) -> Result<Option<PointClass>, String> {
        let want = self.classified(&c)?;
        let got = self.r.locate(&c);
        let ok = match (&got, want) {
            (Location::Off, None) => true,
            (Location::Class(k), Some(w)) => *k == w,
            (Location::Boundary(ks), Some(w)) => closure_class(ks) == w,
            _ => false,
        };
        match want {
            Some(w) => self.report.classes[class_index(w)] += 1,
            None => self.report.off += 1,
        }
        if !ok {
            self.report.mismatches.push(Mismatch {
                chart: c,
                located: got,
                classified: want,
                kind,
            });
        }
        Ok(want)
    }

    /// The sheared-chart point (x, y) in the receiver's chart.
    fn chart(&self, x: &Rational, y: &Rational) -> Point2<Rational> {
        Point2::new(x - &self.r.shear * y, y.clone())
    }

    /// The nearest binary64 point of a chart point, and its neighbours one
    /// ulp away (3 x 3), then points 2^-40 and 2^-20 (relative) away in
    /// eight directions.
    fn around(&mut self, c: &Point2<Rational>, kind: &'static str) -> Result<usize, String> {
        let (u, v) = (nearest_f64(&c.x), nearest_f64(&c.y));
        if !u.is_finite() || !v.is_finite() {
            return Ok(0);
        }
        let mut n = 0;
        let steps = |x: f64| [down(x), x, up(x)];
        for pu in steps(u) {
            for pv in steps(v) {
                self.check(Point2::new(rat(pu), rat(pv)), kind)?;
                n += 1;
            }
        }
        let scale = u.abs().max(v.abs()).max(1.0);
        for e in [2f64.powi(-40), 2f64.powi(-20)] {
            let d = e * scale;
            for (du, dv) in [
                (1.0, 0.0),
                (-1.0, 0.0),
                (0.0, 1.0),
                (0.0, -1.0),
                (1.0, 1.0),
                (1.0, -1.0),
                (-1.0, 1.0),
                (-1.0, -1.0),
            ] {
                let p = Point2::new(&c.x + rat(du * d), &c.y + rat(dv * d));
                self.check(p, kind)?;
                n += 1;
            }
        }
        Ok(n)
    }

    /// A rational abscissa at (or, for an irrational one, within 2^-80 of)
    /// `x` where the branch is defined, with its ordinate there.
    fn on_branch(
        &self,
        curve: usize,
        sign: i8,
        x: &Real,
    ) -> Option<(Rational, crate::regions::algebra::Quad)> {
        let c = &self.r.curves[curve];
        if let Some(x) = x.as_rational() {
            return c.branch_at(sign, x).map(|y| (x.clone(), y));
        }
        let (lo, hi) = x.bounds(100);
        let mid = (&lo + &hi) / Rational::from_integer(2.into());
        [mid, lo, hi]
            .into_iter()
            .find_map(|x| c.branch_at(sign, &x).map(|y| (x, y)))
    }

    fn piece_ends(&mut self, max_pieces: usize) -> Result<(), String> {
        let r = self.r;
        let mut seen = HashSet::new();
        for piece in r.pieces.iter().take(max_pieces) {
            let (curve, sign) = (piece.branch.curve, piece.branch.sign);
            for x in [&piece.x0, &piece.x1] {
                let Some((xr, y)) = self.on_branch(curve, sign, x) else {
                    continue;
                };
                let exact = x.as_rational().is_some() && y.as_rational().is_some();
                let yr = match y.as_rational() {
                    Some(y) => y.clone(),
                    None => y.bounds(100).0,
                };
                let c = self.chart(&xr, &yr);
                // consecutive pieces share their ends, and corners are the
                // ends of several pieces: each point once
                let key = (nearest_f64(&c.x).to_bits(), nearest_f64(&c.y).to_bits());
                if !seen.insert(key) {
                    continue;
                }
                self.report.end_points += 1;
                if exact {
                    self.check(c.clone(), "piece end (exact)")?;
                    self.report.exact_ends += 1;
                    self.report.ends += 1;
                }
                self.report.ends += self.around(&c, "next to a piece end")?;
            }
            // the middle of the piece: on the branch, and next to it
            let xm = {
                let (a, b) = (piece.x0.bounds(60).0, piece.x1.bounds(60).1);
                (a + b) / Rational::from_integer(2.into())
            };
            let Some(y) = r.curves[curve].branch_at(sign, &xm) else {
                continue;
            };
            let ys = match y.as_rational() {
                Some(y) => vec![y.clone()],
                None => {
                    let (lo, hi) = y.bounds(100);
                    vec![lo, hi]
                }
            };
            for yr in ys {
                let c = self.chart(&xm, &yr);
                self.check(c.clone(), "on a piece")?;
                self.report.on_pieces += 1;
                let (u, v) = (nearest_f64(&c.x), nearest_f64(&c.y));
                for (pu, pv) in [(u, down(v)), (u, up(v)), (down(u), v), (up(u), v)] {
                    if pu.is_finite() && pv.is_finite() {
                        self.check(Point2::new(rat(pu), rat(pv)), "next to a piece")?;
                        self.report.on_pieces += 1;
                    }
                }
            }
        }
        Ok(())
    }
}

/// The bounding box of a receiver's polygon (binary64, rounded outwards).
fn bounding_box(poly: &[Point2<Rational>]) -> Window {
    let mut w = Window {
        u: (f64::INFINITY, f64::NEG_INFINITY),
        v: (f64::INFINITY, f64::NEG_INFINITY),
    };
    for p in poly {
        let (u, v) = (nearest_f64(&p.x), nearest_f64(&p.y));
        w.u = (w.u.0.min(down(u)), w.u.1.max(up(u)));
        w.v = (w.v.0.min(down(v)), w.v.1.max(up(v)));
    }
    w
}

/// The window of the shadows: the bounding box of the boundary pieces of
/// the penumbra and umbra components (from 64 points along each piece),
/// enlarged by 2% of its size on each side and clipped to `bbox`; `None`
/// when every component is lit.
fn shadow_window(r: &ReceiverRegions, bbox: Window) -> Option<Window> {
    let mut w = Window {
        u: (f64::INFINITY, f64::NEG_INFINITY),
        v: (f64::INFINITY, f64::NEG_INFINITY),
    };
    let shear = nearest_f64(&r.shear);
    let mut any = false;
    for c in r.components.iter().filter(|c| c.class != PointClass::Lit) {
        for &pi in &c.pieces {
            for (x, y) in r.piece_points(&r.pieces[pi], 64) {
                let u = x - shear * y;
                if u.is_finite() && y.is_finite() {
                    w.u = (w.u.0.min(u), w.u.1.max(u));
                    w.v = (w.v.0.min(y), w.v.1.max(y));
                    any = true;
                }
            }
        }
    }
    if !any {
        return None;
    }
    let (du, dv) = (0.02 * (w.u.1 - w.u.0), 0.02 * (w.v.1 - w.v.0));
    let m = (du.max(dv)).max(1e-9 * w.u.1.abs().max(w.v.1.abs()).max(1.0));
    let clip = Window {
        u: ((w.u.0 - m).max(bbox.u.0), (w.u.1 + m).min(bbox.u.1)),
        v: ((w.v.0 - m).max(bbox.v.0), (w.v.1 + m).min(bbox.v.1)),
    };
    (clip.u.0 < clip.u.1 && clip.v.0 < clip.v.1).then_some(clip)
}

/// Twice the signed area of a polygon (exact).
fn area2(poly: &[Point2<Rational>]) -> Rational {
    let mut s = Rational::default();
    for i in 0..poly.len() {
        let (a, b) = (&poly[i], &poly[(i + 1) % poly.len()]);
        s += &a.x * &b.y - &b.x * &a.y;
    }
    s
}

/// Checks the regions `r` of one receiver of `scene` against `classify`
/// (see the module's documentation). An error is `classify`'s own internal
/// disagreement, never expected.
pub fn check_receiver(
    scene: &Scene<Rational>,
    classifier: &PointClassifier,
    r: &ReceiverRegions,
    opts: CheckOptions,
) -> Result<CheckReport, String> {
    let rec = &scene.receivers[r.receiver];
    let mut ck = Checker {
        scene,
        classifier,
        r,
        report: CheckReport::default(),
    };
    let bbox = bounding_box(&rec.polygon);
    let window = shadow_window(r, bbox);
    let mut rng = Mix(SplitMix64(
        opts.seed ^ (r.receiver as u64).wrapping_mul(0x1234_5678_9abc_def1),
    ));
    for w in [Some(bbox), window].into_iter().flatten() {
        for _ in 0..opts.random {
            let c = Point2::new(rat(rng.unit(w.u.0, w.u.1)), rat(rng.unit(w.v.0, w.v.1)));
            ck.check(c, "random")?;
            ck.report.random += 1;
        }
    }
    ck.piece_ends(opts.max_pieces)?;
    for comp in &r.components {
        let want = ck.classified(&comp.sample_chart)?;
        if want != Some(comp.class) {
            ck.report.bad_samples += 1;
        }
    }
    // the areas add up to the receiver's (binary64 sums of the bounds)
    let total = r
        .components
        .iter()
        .fold((0.0, 0.0), |a, k| (a.0 + k.area.lo, a.1 + k.area.hi));
    let area = nearest_f64(&area2(&rec.polygon)).abs() / 2.0;
    let tol = 1e-13 * area;
    ck.report.areas_add_up = total.0 - tol <= area && area <= total.1 + tol;
    // Monte Carlo in the window, by classify alone
    if let (Some(w), true) = (window, opts.monte_carlo > 0) {
        let mut counts = [0usize; 3];
        for _ in 0..opts.monte_carlo {
            let c = Point2::new(rat(rng.unit(w.u.0, w.u.1)), rat(rng.unit(w.v.0, w.v.1)));
            if let Some(k) = ck.classified(&c)? {
                counts[class_index(k)] += 1;
            }
        }
        let n = opts.monte_carlo as f64;
        for class in [PointClass::Penumbra, PointClass::Umbra] {
            let certified = r
                .of_class(class)
                .fold((0.0, 0.0), |a, k| (a.0 + k.area.lo, a.1 + k.area.hi));
            let share = (certified.0 + certified.1) / 2.0 / w.area();
            let sigma = (share * (1.0 - share) / n).max(0.0).sqrt() * w.area();
            ck.report.areas.push(AreaCheck {
                class,
                certified,
                estimate: counts[class_index(class)] as f64 / n * w.area(),
                sigma,
            });
        }
    }
    Ok(ck.report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_z_score_is_the_distance_to_the_interval() {
        let a = AreaCheck {
            class: PointClass::Umbra,
            certified: (1.0, 2.0),
            estimate: 2.5,
            sigma: 0.25,
        };
        assert_eq!(a.z(), 2.0);
        let inside = AreaCheck { estimate: 1.5, ..a };
        assert_eq!(inside.z(), 0.0);
        let none = AreaCheck {
            certified: (0.0, 0.0),
            estimate: 0.0,
            sigma: 0.0,
            ..a
        };
        assert_eq!(none.z(), 0.0);
        let missed = AreaCheck {
            estimate: 0.5,
            ..none
        };
        assert_eq!(missed.z(), f64::INFINITY);
    }
}
