//! A pinhole camera: rays through pixel centres and central projection back
//! to pixel coordinates.
//!
//! The camera looks from `eye` towards `target`; `up` fixes the roll. Its
//! orthonormal basis is `f = (target - eye)/|..|`, `r = f × up / |..|`,
//! `u = r × f`. The vertical field of view is `fov_y_degrees`; pixels are
//! square, so the horizontal half-extent of the image plane at unit distance
//! is `tan(fov_y/2) · width/height`.
//!
//! Invariants (checked by [`Camera::validate`]): all fields finite,
//! `eye ≠ target`, `up` not parallel to the view direction,
//! `1 ≤ fov_y_degrees < 179`, `1 ≤ width, height ≤ 8192`. [`Camera::ray`] and
//! [`Camera::project`] are inverse to each other on points in front of the
//! eye: `project(origin + t·dir) = (px, py)` up to rounding for any `t > 0`.

use super::{RenderError, MAX_SIDE};
use glam::{DVec2, DVec3};

/// A pinhole camera producing `width × height` pixel images.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Centre of projection.
    pub eye: DVec3,
    /// A point on the optical axis (projects to the image centre).
    pub target: DVec3,
    /// Approximate up direction (only its component orthogonal to the view
    /// direction matters).
    pub up: DVec3,
    /// Vertical field of view, in degrees.
    pub fov_y_degrees: f64,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}

/// The derived orthonormal basis and image-plane extents of a camera.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Basis {
    pub(crate) f: DVec3,
    pub(crate) r: DVec3,
    pub(crate) u: DVec3,
    /// Half-height of the image plane at unit distance.
    pub(crate) ty: f64,
    /// Half-width of the image plane at unit distance.
    pub(crate) tx: f64,
    pub(crate) w: f64,
    pub(crate) h: f64,
}

impl Basis {
    /// Unnormalised ray direction through continuous pixel point `(px, py)`.
    #[inline]
    pub(crate) fn dir(&self, px: f64, py: f64) -> DVec3 {
        let sx = (px / self.w * 2.0 - 1.0) * self.tx;
        let sy = (1.0 - py / self.h * 2.0) * self.ty;
        self.f + sx * self.r + sy * self.u
    }
}

/// Default vertical field of view of [`Camera::framing`], in degrees.
pub const DEFAULT_FOV_Y: f64 = 40.0;

impl Camera {
    /// A camera that sees all `points` (non-finite ones are ignored): it looks
    /// at the centre of their bounding box from above-front, along direction
    /// `(1, -2, 1.5)` normalised with `z` up, at a distance where the bounding
    /// sphere fits the narrower field of view with a 10 % margin. With no
    /// finite points it frames the unit sphere at the origin.
    pub fn framing(points: &[DVec3], width: u32, height: u32) -> Camera {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for p in points.iter().filter(|p| p.is_finite()) {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let (centre, mut radius) = if lo.x <= hi.x {
            ((lo + hi) * 0.5, (hi - lo).length() * 0.5)
        } else {
            (DVec3::ZERO, 1.0)
        };
        if !(radius.is_finite() && radius > 0.0) {
            radius = if radius.is_finite() {
                1.0_f64.max(centre.abs().max_element() * 1e-3)
            } else {
                1.0
            };
        }
        let w = width.max(1) as f64;
        let h = height.max(1) as f64;
        let half_y = (DEFAULT_FOV_Y.to_radians() * 0.5).tan();
        let half_min = half_y.min(half_y * w / h).atan();
        let distance = 1.1 * radius / half_min.sin();
        let dir = DVec3::new(1.0, -2.0, 1.5).normalize();
        Camera {
            eye: centre + dir * distance,
            target: centre,
            up: DVec3::Z,
            fov_y_degrees: DEFAULT_FOV_Y,
            width,
            height,
        }
    }

    /// Checks the invariants listed in the module documentation and names the
    /// first offending field.
    pub fn validate(&self) -> Result<(), RenderError> {
        let bad = |field: &'static str, reason: &str| {
            Err(RenderError::InvalidCamera {
                field,
                reason: reason.to_string(),
            })
        };
        if !self.eye.is_finite() {
            return bad("eye", "not finite");
        }
        if !self.target.is_finite() {
            return bad("target", "not finite");
        }
        if !self.up.is_finite() {
            return bad("up", "not finite");
        }
        let v = self.target - self.eye;
        let vl = v.length();
        if !(vl > 0.0 && vl.is_finite()) {
            return bad("target", "equal to eye (or too far for binary64)");
        }
        let ul = self.up.length();
        if !(ul > 0.0 && ul.is_finite()) {
            return bad("up", "zero vector");
        }
        if (v / vl).cross(self.up / ul).length() < 1e-9 {
            return bad("up", "parallel to the view direction");
        }
        if !(self.fov_y_degrees >= 1.0 && self.fov_y_degrees < 179.0) {
            return bad("fov_y_degrees", "must be in [1, 179)");
        }
        if !(1..=MAX_SIDE).contains(&self.width) {
            return bad("width", "must be in 1..=8192");
        }
        if !(1..=MAX_SIDE).contains(&self.height) {
            return bad("height", "must be in 1..=8192");
        }
        Ok(())
    }

    /// The derived basis. Meaningful only for a camera that validates.
    pub(crate) fn basis(&self) -> Basis {
        let f = (self.target - self.eye).normalize_or_zero();
        let r = f.cross(self.up).normalize_or_zero();
        let u = r.cross(f);
        let w = self.width.max(1) as f64;
        let h = self.height.max(1) as f64;
        let ty = (self.fov_y_degrees.to_radians() * 0.5).tan();
        Basis {
            f,
            r,
            u,
            ty,
            tx: ty * w / h,
            w,
            h,
        }
    }

    /// The ray through continuous pixel coordinates `(px, py)`: origin at the
    /// eye and a unit direction. Pixel `(x, y)`'s centre is
    /// `(x + 0.5, y + 0.5)`; `(0, 0)` is the top-left corner of the image.
    pub fn ray(&self, px: f64, py: f64) -> (DVec3, DVec3) {
        (self.eye, self.basis().dir(px, py).normalize_or_zero())
    }

    /// Central projection of `p` to continuous pixel coordinates (the inverse
    /// of [`Camera::ray`]); `None` when `p` is not strictly in front of the
    /// eye (or the result is not finite). Points outside the field of view
    /// give coordinates outside `[0, width] × [0, height]`.
    pub fn project(&self, p: DVec3) -> Option<DVec2> {
        self.project_with(&self.basis(), p)
    }

    pub(crate) fn project_with(&self, b: &Basis, p: DVec3) -> Option<DVec2> {
        let d = p - self.eye;
        let z = d.dot(b.f);
        if z.is_nan() || z <= 0.0 {
            return None;
        }
        let sx = d.dot(b.r) / z / b.tx;
        let sy = d.dot(b.u) / z / b.ty;
        let q = DVec2::new((sx + 1.0) * 0.5 * b.w, (1.0 - sy) * 0.5 * b.h);
        q.is_finite().then_some(q)
    }

    /// Depth of `p` along the optical axis (positive in front of the eye).
    pub fn view_depth(&self, p: DVec3) -> f64 {
        (p - self.eye).dot(self.basis().f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cam() -> Camera {
        Camera {
            eye: DVec3::new(0.3, -5.0, 2.0),
            target: DVec3::new(0.0, 0.0, 0.5),
            up: DVec3::Z,
            fov_y_degrees: 50.0,
            width: 64,
            height: 48,
        }
    }

    #[test]
    fn ray_project_round_trip() {
        let c = cam();
        c.validate().unwrap();
        for &(x, y) in &[(0u32, 0u32), (63, 47), (10, 30), (32, 24)] {
            let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
            let (o, d) = c.ray(px, py);
            assert!((d.length() - 1.0).abs() < 1e-12);
            for t in [0.1, 1.0, 7.5, 1e3] {
                let q = c.project(o + d * t).unwrap();
                assert!((q.x - px).abs() < 1e-9 && (q.y - py).abs() < 1e-9, "{q:?}");
            }
        }
        // Target projects to the image centre; behind the eye is None.
        let q = c.project(c.target).unwrap();
        assert!((q - DVec2::new(32.0, 24.0)).length() < 1e-9);
        assert!(c.project(c.eye - (c.target - c.eye)).is_none());
        assert!(c.project(c.eye).is_none());
    }

    #[test]
    fn top_left_is_up_left() {
        let c = cam();
        let b = c.basis();
        let (_, d) = c.ray(0.5, 0.5);
        assert!(d.dot(b.u) > 0.0 && d.dot(b.r) < 0.0);
    }

    #[test]
    fn validate_names_fields() {
        let field = |c: Camera| match c.validate() {
            Err(RenderError::InvalidCamera { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        let mut c = cam();
        c.target = c.eye;
        assert_eq!(field(c), "target");
        let mut c = cam();
        c.up = c.target - c.eye;
        assert_eq!(field(c), "up");
        let mut c = cam();
        c.fov_y_degrees = 179.0;
        assert_eq!(field(c), "fov_y_degrees");
        let mut c = cam();
        c.fov_y_degrees = f64::NAN;
        assert_eq!(field(c), "fov_y_degrees");
        let mut c = cam();
        c.width = 0;
        assert_eq!(field(c), "width");
        let mut c = cam();
        c.height = 8193;
        assert_eq!(field(c), "height");
        let mut c = cam();
        c.eye.x = f64::INFINITY;
        assert_eq!(field(c), "eye");
    }

    #[test]
    fn framing_sees_everything() {
        let pts = [
            DVec3::new(-3.0, -1.0, 0.0),
            DVec3::new(4.0, 2.0, 0.0),
            DVec3::new(0.0, 0.0, 3.0),
            DVec3::new(f64::NAN, 0.0, 0.0),
        ];
        for (w, h) in [(200, 100), (100, 300)] {
            let c = Camera::framing(&pts, w, h);
            c.validate().unwrap();
            for p in &pts[..3] {
                let q = c.project(*p).unwrap();
                assert!(q.x > 0.0 && q.x < w as f64 && q.y > 0.0 && q.y < h as f64);
            }
        }
        Camera::framing(&[], 10, 10).validate().unwrap();
        Camera::framing(&[DVec3::ONE], 10, 10).validate().unwrap();
    }
}
