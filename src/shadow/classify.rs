//! Classifying many points of a scene by both per-point definitions at
//! once: the direct tests of `direct` (segments and triangles against each
//! occluder) and the hidden intervals of `visibility`, which must agree.
//!
//! Most (point, occluder) pairs of a scene are lit: the triangle spanned by
//! the point and the light misses the occluder. Each pair is therefore
//! tried first by a certified binary64 separating-axis filter
//! ([`TriangleFilter`]): when one axis certainly separates the closed
//! triangle from the closed occluder, every segment from the point to the
//! light misses the occluder too, so the point is lit by both definitions
//! (hidden interval empty) and nothing else is computed. Every other pair
//! is decided by both definitions on the filtered kernel, whose answers are
//! the exact ones, and its interval endpoints are evaluated exactly; when
//! the filter certified that the triangle meets the occluder (every axis
//! strictly overlapping), the direct test reuses that answer.
//!
//! The two definitions share no code, so on those pairs a disagreement
//! between them is an internal error, reported as [`Disagreement`] rather
//! than written.

use crate::kernel::{Filtered, Point3, Rational, Scalar};
use crate::model::scene::Scene;
use crate::shadow::direct::{classify_direct_given, PointClass, TriangleFilter};
use crate::shadow::visibility::{back_interval, hidden_interval, Hidden, ShadowFunction};

/// The scene's occluders and light on the probe and filtered kernels, ready
/// to classify points.
pub struct PointClassifier<'a> {
    scene: &'a Scene<Rational>,
    fast: Scene<Filtered>,
    filters: Vec<TriangleFilter>,
}

/// Both definitions' answers at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct Classified {
    /// The direct class for each occluder, then, when the point is on a
    /// receiver whose plane hides part of the light, for that back side.
    pub direct: Vec<PointClass>,
    /// The shadow function over the same list (exact intervals).
    pub shadow: ShadowFunction<Rational>,
    /// True when the last entry of both lists is the receiver's back side.
    pub back_side: bool,
}

/// The two definitions disagree about one occluder at one point: an
/// internal error of the library (never expected).
#[derive(Debug, Clone, PartialEq)]
pub struct Disagreement {
    /// The point.
    pub point: Point3<Rational>,
    /// The occluder's index in the scene.
    pub occluder: usize,
    /// The direct tests' class.
    pub direct: PointClass,
    /// The class by the hidden interval.
    pub by_interval: PointClass,
}

impl std::fmt::Display for Disagreement {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "internal disagreement at {:?} for occluder {}: direct {:?}, shadow function {:?}",
            self.point, self.occluder, self.direct, self.by_interval
        )
    }
}

impl std::error::Error for Disagreement {}

fn exact(x: &Filtered) -> Rational {
    // a filtered value is always finite and has an exact value
    x.to_rational().unwrap_or_default()
}

fn exact_hidden(h: &Hidden<Filtered>) -> Hidden<Rational> {
    match h {
        Hidden::Nothing => Hidden::Nothing,
        Hidden::Interval(a, b) => Hidden::Interval(exact(a), exact(b)),
    }
}

impl<'a> PointClassifier<'a> {
    /// Prepares the scene (its occluders and light on both kernels).
    pub fn new(scene: &'a Scene<Rational>) -> Self {
        PointClassifier {
            scene,
            fast: scene.convert::<Filtered>(),
            filters: scene
                .occluders
                .iter()
                .map(|o| TriangleFilter::new(&o.polyhedron, &scene.light.q1, &scene.light.q2))
                .collect(),
        }
    }

    /// The classes and the shadow function of `p`; `receiver` is the index
    /// of the receiver `p` lies on, if any (its plane's back side hides part
    /// of the light when the light crosses it).
    pub fn classify(
        &self,
        p: &Point3<Rational>,
        receiver: Option<usize>,
    ) -> Result<Classified, Box<Disagreement>> {
        let mut pf: Option<Point3<Filtered>> = None;
        let n = self.scene.occluders.len();
        let mut direct = Vec::with_capacity(n + 1);
        let mut hidden = Vec::with_capacity(n + 1);
        for k in 0..n {
            let triangle = self.filters[k].decide(p);
            if triangle == Some(false) {
                direct.push(PointClass::Lit);
                hidden.push(Hidden::Nothing);
                continue;
            }
            let pf = pf.get_or_insert_with(|| p.map(Filtered::from_rational));
            let poly = &self.fast.occluders[k].polyhedron;
            let (q1, q2) = (&self.fast.light.q1, &self.fast.light.q2);
            let d = classify_direct_given(poly, pf, q1, q2, triangle);
            let h = exact_hidden(&hidden_interval(poly, pf, q1, q2));
            let by_interval = h.class();
            if d != by_interval {
                return Err(Box::new(Disagreement {
                    point: p.clone(),
                    occluder: k,
                    direct: d,
                    by_interval,
                }));
            }
            direct.push(d);
            hidden.push(h);
        }
        let mut back_side = false;
        if let Some(ri) = receiver {
            let plane = self.scene.receivers[ri].chart.plane();
            let (q1, q2) = (&self.scene.light.q1, &self.scene.light.q2);
            if let Some(back) = back_interval(plane, q1, q2) {
                direct.push(if back.is_all() {
                    PointClass::Umbra
                } else {
                    PointClass::Penumbra
                });
                hidden.push(back);
                back_side = true;
            }
        }
        Ok(Classified {
            direct,
            shadow: ShadowFunction::from_hidden(hidden),
            back_side,
        })
    }
}
