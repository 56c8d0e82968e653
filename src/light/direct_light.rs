//! Direct illuminance at points of the scene's faces: exact visibility, then
//! the closed-form integral over what is visible.
//!
//! For a point P on a face with front plane h (h > 0 on the lit side):
//! 1. every occluder but the one the face belongs to hides the closed
//!    parameter interval [`crate::shadow::hidden_interval`] of the light (exact, in the
//!    caller's kernel); the part of the light with `h(Q(t)) <= 0` is hidden
//!    too ([`crate::shadow::back_interval`]), which clips the light to the face's lit
//!    side as the seed's step 3 requires;
//! 2. the union of these intervals and its complement are the exact shadow
//!    function ([`ShadowFunction`]);
//! 3. the visible intervals, rounded to binary64, go to the closed-form line
//!    integral of [`crate::light::illuminance`] (Nishita, Okamura and Nakamae 1985,
//!    section 9.6.3 of the seed: illuminance from a linear source as an
//!    integral along the visible parts of the segment).
//!
//! Only step 3 rounds. The class (lit / penumbra / umbra) of a point comes
//! from step 2 and is exact, so a picture or a mesh that shades by this
//! module changes class exactly where the exact loops say it does.
//!
//! The own occluder is skipped because a point on a face of a convex
//! polyhedron sees the light past that polyhedron exactly where the light is
//! in front of the face, which step 1's back interval already accounts for.
//! Receivers never block light (model blocking surfaces as occluders).

use crate::kernel::constructions::Plane;
use crate::kernel::{Point3, Scalar};
use crate::light::illuminance::LineLight;
use crate::model::scene::Scene;
use crate::shadow::visibility::{back_interval, hidden_interval, Hidden, ShadowFunction};
use glam::DVec3;

/// Where a point of the scene lies: on which face, if any.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Site {
    /// On receiver `0`.
    Receiver(usize),
    /// On face `face` of occluder `occluder`.
    OccluderFace {
        /// The occluder's index.
        occluder: usize,
        /// The face's index in the occluder.
        face: usize,
    },
}

/// The front plane of a site (the receiver's lit side, the face's outside).
pub fn site_plane<N: Scalar>(scene: &Scene<N>, site: Site) -> Plane<N> {
    match site {
        Site::Receiver(r) => scene.receivers[r].chart.plane().clone(),
        Site::OccluderFace { occluder, face } => scene.occluders[occluder].polyhedron.faces()[face]
            .plane()
            .clone(),
    }
}

/// The scene's light as a binary64 line source with its photometry.
pub fn line_light<N: Scalar>(scene: &Scene<N>) -> LineLight {
    LineLight {
        q1: dvec(&scene.light.q1),
        q2: dvec(&scene.light.q2),
        intensity: scene.optics.intensity,
        distribution: scene.optics.distribution,
    }
}

/// The binary64 point nearest (per coordinate) to an exact point.
pub fn dvec<N: Scalar>(p: &Point3<N>) -> DVec3 {
    let [x, y, z] = p.to_f64();
    DVec3::new(x, y, z)
}

/// The unit normal of a plane, in binary64.
pub fn unit_normal<N: Scalar>(plane: &Plane<N>) -> DVec3 {
    dvec(&plane.normal).normalize_or_zero()
}

/// The exact shadow function of `p` seen from the site's front side: each
/// occluder's hidden interval (the own occluder hides nothing), then the
/// part of the light behind the site's plane as one more entry.
pub fn visible_light<N: Scalar>(
    scene: &Scene<N>,
    p: &Point3<N>,
    site: Option<Site>,
) -> ShadowFunction<N> {
    let own = match site {
        Some(Site::OccluderFace { occluder, .. }) => Some(occluder),
        _ => None,
    };
    let (q1, q2) = (&scene.light.q1, &scene.light.q2);
    let mut hidden: Vec<Hidden<N>> = scene
        .occluders
        .iter()
        .enumerate()
        .map(|(k, o)| {
            if Some(k) == own {
                Hidden::Nothing
            } else {
                hidden_interval(&o.polyhedron, p, q1, q2)
            }
        })
        .collect();
    if let Some(site) = site {
        let back = back_interval(&site_plane(scene, site), q1, q2).unwrap_or(Hidden::Nothing);
        hidden.push(back);
    }
    ShadowFunction::from_hidden(hidden)
}

/// The visible intervals of a shadow function, rounded to binary64.
pub fn visible_f64<N: Scalar>(sf: &ShadowFunction<N>) -> Vec<(f64, f64)> {
    sf.visible
        .iter()
        .map(|(a, b)| (a.to_f64(), b.to_f64()))
        .collect()
}

/// Direct illuminance at `p` on `site` with unit normal `normal`: the exact
/// shadow function and the closed-form illuminance over its visible parts.
/// Without a site, `normal` alone orients the point (the light behind it is
/// clipped by the integrand's cosine).
pub fn direct_illuminance<N: Scalar>(
    scene: &Scene<N>,
    light: &LineLight,
    p: &Point3<N>,
    site: Option<Site>,
    normal: DVec3,
) -> (ShadowFunction<N>, f64) {
    let sf = visible_light(scene, p, site);
    let e = light.illuminance(dvec(p), normal, &visible_f64(&sf));
    (sf, e)
}
