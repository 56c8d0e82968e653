//! Tone mapping of radiance to 8-bit grey, a false-colour ramp, and
//! [`shade`] (frame + radiance function → image).
//!
//! Tone map ([`ToneMap`]): `v = 1 − exp(−exposure · L)` (an exponential
//! "film" curve: linear for small `L`, saturating smoothly to white), then
//! display encoding `v^(1/gamma)` (gamma 2.2 approximates sRGB) and rounding
//! to `0..=255`. Negative, NaN or zero `L` gives black; `+∞` gives white.
//! [`ToneMap::auto`] picks the exposure mapping the 95th percentile of the
//! positive finite values to `v = 0.8`, so typical scenes use most of the
//! range and only the brightest 5 % come near saturation.
//!
//! False colours ([`false_colour`]): a piecewise-linear ramp through nine
//! control points that approximate the "inferno" map (black → purple → red →
//! orange → pale yellow). Its Rec. 709 luma `0.2126 R + 0.7152 G + 0.0722 B`
//! (on the encoded values) strictly increases along the unrounded ramp (it
//! is linear on each piece and increases at the control points), so lighter
//! always means larger; rounding to 8 bits can only lower it by the blue
//! weight (0.0722) between neighbouring values, because red and green never
//! decrease along the ramp.

use super::image::Image;
use super::par_rows;
use super::raster::{Frame, Hit};
use crate::progress::Progress;

/// Exposure and display gamma for radiance → 8-bit grey (see the module
/// documentation for the formula).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToneMap {
    /// Scale applied to radiance before the exponential curve (`> 0`).
    pub exposure: f64,
    /// Display gamma; the encoded value is `v^(1/gamma)`.
    pub gamma: f64,
}

impl Default for ToneMap {
    fn default() -> ToneMap {
        ToneMap {
            exposure: 1.0,
            gamma: 2.2,
        }
    }
}

impl ToneMap {
    /// Exposure chosen so that the 95th percentile of the positive finite
    /// `values` maps to `v = 0.8` (`exposure = ln 5 / p95`); gamma 2.2. With
    /// no positive value the exposure is 1.
    pub fn auto(values: &[f64]) -> ToneMap {
        let mut pos: Vec<f64> = values
            .iter()
            .copied()
            .filter(|v| v.is_finite() && *v > 0.0)
            .collect();
        let mut tm = ToneMap::default();
        if pos.is_empty() {
            return tm;
        }
        pos.sort_by(f64::total_cmp);
        let k = ((pos.len() - 1) as f64 * 0.95).round() as usize;
        let p = pos[k];
        let e = 5.0_f64.ln() / p;
        if e.is_finite() && e > 0.0 {
            tm.exposure = e;
        }
        tm
    }

    /// The display value in `[0, 1]` of radiance `l`.
    pub fn value(&self, l: f64) -> f64 {
        if l.is_nan() || l <= 0.0 {
            return 0.0;
        }
        let v = 1.0 - (-self.exposure * l).exp();
        let g = if self.gamma > 0.0 && self.gamma.is_finite() {
            self.gamma
        } else {
            1.0
        };
        let v = v.clamp(0.0, 1.0).powf(1.0 / g);
        if v.is_nan() {
            0.0
        } else {
            v
        }
    }

    /// The 8-bit grey level of radiance `l`.
    pub fn grey(&self, l: f64) -> u8 {
        (self.value(l) * 255.0).round() as u8
    }
}

/// Control points of the false-colour ramp, evenly spaced in `t`.
const RAMP: [[u8; 3]; 9] = [
    [0, 0, 4],
    [31, 12, 72],
    [85, 15, 109],
    [136, 34, 106],
    [186, 54, 85],
    [227, 89, 51],
    [249, 140, 10],
    [249, 201, 50],
    [252, 255, 164],
];

/// The false colour of `t ∈ [0, 1]` (clamped; NaN maps to 0): an
/// inferno-like ramp with increasing luma (module documentation).
pub fn false_colour(t: f64) -> [u8; 3] {
    ramp(t).map(|v| v.round() as u8)
}

/// The unrounded ramp, channels in `[0, 255]`.
fn ramp(t: f64) -> [f64; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let s = t * (RAMP.len() - 1) as f64;
    let i = (s.floor() as usize).min(RAMP.len() - 2);
    let f = s - i as f64;
    std::array::from_fn(|k| {
        let a = RAMP[i][k] as f64;
        let b = RAMP[i + 1][k] as f64;
        a + (b - a) * f
    })
}

/// Rec. 709 luma of an encoded colour, in `[0, 255]`.
pub fn luma(c: [u8; 3]) -> f64 {
    0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64
}

/// Shades a frame: each hit becomes the grey level of `radiance(hit)` under
/// `tone`, each empty pixel `background`. Rows are computed in parallel,
/// reported to `progress` as the stage `"shade"`. Back faces are passed to
/// `radiance` too (`hit.front == false`); the caller decides how dark.
pub fn shade<F: Fn(&Hit) -> f64 + Sync>(
    frame: &Frame,
    radiance: F,
    tone: &ToneMap,
    background: [u8; 3],
    progress: &dyn Progress,
) -> Image {
    let mut img = Image::new(frame.width, frame.height, background);
    let w = frame.width as usize;
    if frame.hits.len() != img.rgb.len() {
        return img;
    }
    par_rows(&mut img.rgb, w, "shade", progress, |y, row| {
        for (x, px) in row.iter_mut().enumerate() {
            if let Some(h) = &frame.hits[y * w + x] {
                let g = tone.grey(radiance(h));
                *px = [g, g, g];
            }
        }
    });
    img
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Silent;
    use glam::DVec3;

    #[test]
    fn false_colour_is_monotone_in_luma() {
        let lum = |c: [f64; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        let (mut last, mut last_exact) = (-1.0, -1.0);
        for i in 0..=1000 {
            let t = i as f64 / 1000.0;
            let exact = lum(ramp(t));
            assert!(exact > last_exact, "t = {t}");
            let l = luma(false_colour(t));
            assert!(l >= last - 0.0723, "t = {t}");
            assert!((l - exact).abs() <= 0.5 + 1e-9);
            last = l;
            last_exact = exact;
        }
        assert!(luma(false_colour(1.0)) - luma(false_colour(0.0)) > 200.0);
        assert_eq!(false_colour(-3.0), false_colour(0.0));
        assert_eq!(false_colour(7.0), false_colour(1.0));
        assert_eq!(false_colour(f64::NAN), false_colour(0.0));
        assert_eq!(false_colour(f64::INFINITY), RAMP[8]);
    }

    #[test]
    fn tone_map_behaviour() {
        let tm = ToneMap::auto(&[0.0, -1.0, f64::NAN, 1.0, 2.0, 3.0, 4.0]);
        // 95th percentile of [1,2,3,4] is 4 -> 0.8 before gamma.
        assert!((tm.value(4.0) - 0.8_f64.powf(1.0 / 2.2)).abs() < 1e-12);
        assert_eq!(tm.grey(0.0), 0);
        assert_eq!(tm.grey(-5.0), 0);
        assert_eq!(tm.grey(f64::NAN), 0);
        assert_eq!(tm.grey(f64::INFINITY), 255);
        let mut last = 0;
        for i in 0..100 {
            let g = tm.grey(i as f64 * 0.1);
            assert!(g >= last);
            last = g;
        }
        assert_eq!(ToneMap::auto(&[]).exposure, 1.0);
    }

    #[test]
    fn shade_uses_background_and_radiance() {
        let hit = Hit {
            id: 0,
            point: DVec3::ZERO,
            depth: 1.0,
            front: true,
        };
        let frame = Frame {
            width: 2,
            height: 1,
            hits: vec![Some(hit), None],
        };
        let img = shade(&frame, |_| 1e9, &ToneMap::default(), [0, 0, 200], &Silent);
        assert_eq!(img.rgb, vec![[255; 3], [0, 0, 200]]);
    }
}
