//! Direct illuminance from a linear light source, in closed form.
//!
//! A [`LineLight`] is the segment `Q(t) = Q1 + t (Q2 − Q1)`, `t ∈ [0, 1]`, of
//! length `L = |Q2 − Q1|`, with luminous intensity `I` per unit length. The
//! illuminance at a point `P` with unit normal `n`, seeing the parts of the
//! light in a set of parameter intervals, is
//!
//! ```text
//! E = ∫_visible I · D(φ) · max(0, n·(Q − P)) / r³ dl,     r = |Q − P|,
//! ```
//!
//! with `D(φ) = 1` for [`Distribution::Isotropic`] (each element radiates
//! `I dl` into every direction) and `D(φ) = sin φ` for
//! [`Distribution::Lambertian`] (a diffusely emitting tube: φ is the angle
//! between the ray and the light's axis; this is the linear source of Nishita,
//! Okamura and Nakamae, "Shading models for point and linear sources", ACM
//! Transactions on Graphics 4(2), 1985).
//!
//! # Closed form
//!
//! Let `F` be the foot of the perpendicular from `P` on the light's line, `u`
//! the unit direction, `h = |F − P|`, and `s` the arc length from `F`, so
//! `Q = F + s u`, `r² = h² + s²` and `n·(Q − P) = a + b s` with `a = n·(F − P)`,
//! `b = n·u`. Since `sin φ = h / r`, with `s = h tan α` (α the angle at `P`
//! from the perpendicular):
//!
//! ```text
//! isotropic:  ∫ (a + b s) / (h² + s²)^{3/2} ds = [ a s / (h² r) − b / r ]
//!                                            = (1/h²) [ a sin α − b h cos α ]
//! lambertian: h ∫ (a + b s) / (h² + s²)² ds   = (1/h²) [ a (α/2 + sin 2α / 4) + b h sin² α / 2 ]
//! ```
//!
//! (the classical linear-source integrals of Nishita et al. 1985; elementary
//! antiderivatives found in any table, e.g. Gradshteyn & Ryzhik, section 2.2).
//! The cosine is clamped at zero by splitting each visible interval at the
//! root `s = −a/b` of `a + b s` and dropping the negative part.
//!
//! # Numerically stable evaluation
//!
//! Between the end points `s_a < s_b` (with `Δ = s_b − s_a` taken from the
//! parameter difference, `r_a`, `r_b` by `hypot`), the differences of the
//! antiderivatives are rewritten without cancellation:
//!
//! * `s_b/r_b − s_a/r_a = h² Δ (s_a + s_b) / (r_a r_b (s_b r_a + s_a r_b))`
//!   when `s_a s_b ≥ 0` (a sum of two terms of the same sign otherwise);
//! * `1/r_a − 1/r_b = Δ (s_a + s_b) / (r_a r_b (r_a + r_b))`;
//! * `β − α = atan2(h Δ, h² + s_a s_b)` (the angle subtended, in `[0, π]`,
//!   with no difference of arctangents);
//! * `(sin 2β − sin 2α)/2 = cos(α+β) sin(β−α)`, with
//!   `sin(β−α) = hΔ/(r_a r_b)` and `1 + cos(α+β)` evaluated as
//!   `h² (1 + (s_a² + s_b² + h²)/(r_a r_b + s_a s_b)) / (r_a r_b)` when
//!   `s_a s_b > 0`, and `δ − sin δ` by its Taylor series for `δ < 1`;
//! * `sin² β − sin² α = h² Δ (s_a + s_b) / (r_a² r_b²)`.
//!
//! All lengths are divided by `max(|s_a|, |s_b|, h)` first (the illuminance is
//! homogeneous of degree −1 in lengths), so nothing overflows or underflows
//! for any representable geometry short of denormal ratios.
//!
//! # Degenerate cases (invariants)
//!
//! * `h = 0` (P on the light's line): isotropic gives `|b| Δ / (s_a s_b)` on
//!   the side the normal faces, Lambertian gives 0 (`sin φ = 0`). If P lies on
//!   the visible part of the segment itself and the normal faces along it, the
//!   isotropic integral diverges and `+∞` is returned.
//! * `Q1 = Q2`: the intensity is per unit length, so a segment of length 0
//!   emits nothing and `E = 0` for both distributions (the point-source limit
//!   of intensity `I_p` is the limit `L → 0` with `I L = I_p` held fixed, which
//!   the caller obtains by scaling `intensity`).
//! * Visible intervals are intersected with `[0, 1]`; empty, reversed or NaN
//!   intervals are ignored, and overlapping ones are merged (the visible set is
//!   their union).
//! * `E ≥ 0` always (each piece integrates a non-negative integrand), and `E`
//!   is linear in `intensity` and in `n` (a non-unit normal scales the result).
//!
//! # Accuracy
//!
//! Against adaptive quadrature of the same integrand ([`LineLight::integrand`])
//! the closed form agrees to about `1e-14` relative on random configurations
//! (the tests demand `1e-12`). The remaining error is the conditioning of the
//! problem itself, shared by any method in binary64:
//!
//! * near the line, the coordinates `s` and `h` carry absolute errors of about
//!   `ε (L + |P − Q_i|)`, which the peaked integrand (width `h`) amplifies to a
//!   relative error about `ε L / h`;
//! * when the normal is nearly perpendicular to the visible rays (`a + b s`
//!   small compared to `|a| + |b s|`), the cosine itself is known only to about
//!   `ε (|a| + |b s|)`, so the relative error grows like the ratio.

use crate::light::quadrature;
use crate::rng::SplitMix64;
use glam::DVec3;
use std::f64::consts::PI;

pub use super::distribution::Distribution;

/// A linear light source: the segment `q1`–`q2` with luminous intensity
/// `intensity` per unit length and the angular `distribution`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineLight {
    /// The end point at `t = 0`.
    pub q1: DVec3,
    /// The end point at `t = 1`.
    pub q2: DVec3,
    /// Luminous intensity per unit length (for the Lambertian tube, at
    /// `φ = 90°`).
    pub intensity: f64,
    /// The angular distribution of each element.
    pub distribution: Distribution,
}

/// The geometry of the light's line relative to a receiving point.
#[derive(Debug, Clone, Copy)]
struct Frame {
    /// The light's length.
    len: f64,
    /// The parameter (0 or 1) of the end point the coordinates are taken from.
    base_t: f64,
    /// Arc-length coordinate of the foot of the perpendicular, from the base.
    foot: f64,
    /// Distance from the point to the line.
    h: f64,
    /// `n · (F − P)`.
    a: f64,
    /// `n · u`.
    b: f64,
}

impl Frame {
    /// Arc length from the foot of the perpendicular to `Q(t)`.
    fn s(&self, t: f64) -> f64 {
        (t - self.base_t) * self.len - self.foot
    }

    /// The parameter at arc length `s` from the foot.
    fn t(&self, s: f64) -> f64 {
        self.base_t + (s + self.foot) / self.len
    }
}

/// The visible set: intervals intersected with [0, 1], empty and NaN ones
/// dropped, sorted and merged.
fn visible_set(visible: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut v: Vec<(f64, f64)> = visible
        .iter()
        .filter(|(a, b)| !(a.is_nan() || b.is_nan()))
        .map(|&(a, b)| (a.max(0.0), b.min(1.0)))
        .filter(|(a, b)| a < b)
        .collect();
    v.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut merged: Vec<(f64, f64)> = Vec::with_capacity(v.len());
    for (a, b) in v {
        match merged.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => merged.push((a, b)),
        }
    }
    merged
}

/// `(δ − sin δ) / δ³` for `0 ≤ δ < 1`, by its Taylor series
/// `Σ (−1)^k δ^{2k} / (2k+3)!` (9 terms: the next is below `2^-56`).
fn delta_minus_sin_over_cube(delta: f64) -> f64 {
    let x = delta * delta;
    // 1/(2k+3)! for k = 0..8.
    const C: [f64; 9] = [
        1.0 / 6.0,
        1.0 / 120.0,
        1.0 / 5040.0,
        1.0 / 362_880.0,
        1.0 / 39_916_800.0,
        1.0 / 6_227_020_800.0,
        1.0 / 1_307_674_368_000.0,
        1.0 / 355_687_428_096_000.0,
        1.0 / 121_645_100_408_832_000.0,
    ];
    let mut acc = 0.0;
    for (k, c) in C.iter().enumerate().rev() {
        let c = if k % 2 == 1 { -c } else { *c };
        acc = acc * x + c;
    }
    acc
}

/// `∫_{sa}^{sb} (a + b s) / (h² + s²)^{3/2} ds` for `sa < sb`, `delta = sb − sa`,
/// assuming `a + b s ≥ 0` on the interval (isotropic, without the intensity).
fn isotropic_piece(h: f64, a: f64, b: f64, sa: f64, sb: f64, delta: f64) -> f64 {
    let scale = sa.abs().max(sb.abs()).max(h);
    let (h, a, sa, sb, delta) = (h / scale, a / scale, sa / scale, sb / scale, delta / scale);
    let ra = h.hypot(sa);
    let rb = h.hypot(sb);
    let value = if sa < 0.0 && sb > 0.0 {
        // The foot is inside: s/r has opposite signs at the ends (h > 0 here,
        // since h = 0 puts the cosine root at s = 0).
        let sin_diff = sb / rb - sa / ra;
        (a / h) / h * sin_diff + b * delta * (sa + sb) / (ra * rb * (ra + rb))
    } else {
        if ra == 0.0 || rb == 0.0 {
            // P is an end point of the piece and on the line: divergent.
            return f64::INFINITY;
        }
        let common = delta * (sa + sb) / (ra * rb);
        common * (a / (sb * ra + sa * rb) + b / (ra + rb))
    };
    value.max(0.0) / scale
}

/// `h ∫_{sa}^{sb} (a + b s) / (h² + s²)² ds` for `sa < sb`, `delta = sb − sa`,
/// assuming `a + b s ≥ 0` on the interval (Lambertian, without the intensity).
fn lambertian_piece(h: f64, a: f64, b: f64, sa: f64, sb: f64, delta: f64) -> f64 {
    if h == 0.0 {
        return 0.0;
    }
    let scale = sa.abs().max(sb.abs()).max(h);
    let (h, a, sa, sb, delta) = (h / scale, a / scale, sa / scale, sb / scale, delta / scale);
    let ra = h.hypot(sa);
    let rb = h.hypot(sb);
    let rr = ra * rb;
    let p = sa * sb;
    // δ = β − α, the angle the piece subtends at P, in [0, π].
    let d = (h * delta).atan2(h * h + p);
    // sin δ / h.
    let sin_over_h = delta / rr;
    // (δ − sin δ) / h.
    let dms_over_h = if d < 1.0 {
        (d / h) * d * d * delta_minus_sin_over_cube(d)
    } else {
        d / h - sin_over_h
    };
    // 1 + cos(α + β).
    let one_plus_cos = if p > 0.0 {
        h * h * (1.0 + (sa * sa + sb * sb + h * h) / (rr + p)) / rr
    } else {
        (rr + h * h - p) / rr
    };
    // T / h with T = δ + cos(α+β) sin δ = (δ − sin δ) + (1 + cos(α+β)) sin δ.
    let t_over_h = dms_over_h + one_plus_cos * sin_over_h;
    let value = 0.5 * (a / h) * t_over_h + 0.5 * b * h * delta * (sa + sb) / (rr * rr);
    value.max(0.0) / scale
}

impl LineLight {
    /// The light's length `L = |q2 − q1|`.
    pub fn length(&self) -> f64 {
        (self.q2 - self.q1).length()
    }

    /// The point `Q(t) = q1 + t (q2 − q1)`.
    pub fn point(&self, t: f64) -> DVec3 {
        self.q1 + t * (self.q2 - self.q1)
    }

    /// The light's frame seen from `p` with normal `n`; `None` for a
    /// degenerate (zero-length or non-finite) light.
    fn frame(&self, p: DVec3, n: DVec3) -> Option<Frame> {
        let d = self.q2 - self.q1;
        let len = d.length();
        if !(len > 0.0 && len.is_finite()) {
            return None;
        }
        let u = d / len;
        let w1 = p - self.q1;
        let w2 = p - self.q2;
        // Coordinates from the nearer end point: smaller rounding in h and s.
        let (base_t, w) = if w1.length_squared() <= w2.length_squared() {
            (0.0, w1)
        } else {
            (1.0, w2)
        };
        let foot = w.dot(u);
        let perp = w - foot * u; // P − F
        let h = perp.length();
        Some(Frame {
            len,
            base_t,
            foot,
            h,
            a: if h == 0.0 { 0.0 } else { -n.dot(perp) },
            b: n.dot(u),
        })
    }

    /// The closed-form illuminance at `p` (unit normal `n`) from the parts of
    /// the light whose parameters lie in `visible` (a list of `[t0, t1]`
    /// intervals; see the module documentation for how they are normalised).
    ///
    /// Negative cosines are clamped to zero: the part of the light behind the
    /// plane through `p` normal to `n` contributes nothing.
    pub fn illuminance(&self, p: DVec3, n: DVec3, visible: &[(f64, f64)]) -> f64 {
        let Some(fr) = self.frame(p, n) else {
            return 0.0;
        };
        let piece = match self.distribution {
            Distribution::Isotropic => isotropic_piece,
            Distribution::Lambertian => lambertian_piece,
        };
        let (h, a, b) = (fr.h, fr.a, fr.b);
        let mut total = 0.0;
        for (ta, tb) in visible_set(visible) {
            let sa = fr.s(ta);
            let sb = fr.s(tb);
            let delta = (tb - ta) * fr.len;
            let ga = a + b * sa;
            let gb = a + b * sb;
            let e = if ga >= 0.0 && gb >= 0.0 {
                if ga == 0.0 && gb == 0.0 {
                    0.0
                } else {
                    piece(h, a, b, sa, sb, delta)
                }
            } else if ga <= 0.0 && gb <= 0.0 {
                0.0
            } else {
                // Exactly one sign change: b ≠ 0.
                let root = (-a / b).clamp(sa, sb);
                if ga > 0.0 {
                    piece(h, a, b, sa, root, root - sa)
                } else {
                    piece(h, a, b, root, sb, sb - root)
                }
            };
            total += e;
        }
        self.intensity * total
    }

    /// The closed-form illuminance with the whole light visible.
    pub fn illuminance_unoccluded(&self, p: DVec3, n: DVec3) -> f64 {
        self.illuminance(p, n, &[(0.0, 1.0)])
    }

    /// `dE/dt` at parameter `t`: `I L D(φ) max(0, n·(Q − P)) / r³`, evaluated
    /// directly from `Q(t) − P` (with `sin φ` from a cross product), for
    /// checks by quadrature and sampling. Zero where the cosine is not
    /// positive.
    pub fn integrand(&self, p: DVec3, n: DVec3, t: f64) -> f64 {
        let d = self.q2 - self.q1;
        let len = d.length();
        if len.is_nan() || len <= 0.0 {
            return 0.0;
        }
        let rv = (self.q1 - p) + t * d;
        let c = n.dot(rv);
        if c.is_nan() || c <= 0.0 {
            return 0.0;
        }
        let r2 = rv.length_squared();
        match self.distribution {
            Distribution::Isotropic => self.intensity * len * c / (r2 * r2.sqrt()),
            Distribution::Lambertian => {
                let sin_r = rv.cross(d / len).length(); // r sin φ
                self.intensity * len * c * sin_r / (r2 * r2)
            }
        }
    }

    /// The illuminance by adaptive Gauss–Kronrod quadrature
    /// ([`crate::light::quadrature`]) of [`LineLight::integrand`] over the visible
    /// set, split at the foot of the perpendicular and at the cosine's root.
    /// An independent check of [`LineLight::illuminance`], accurate to about
    /// `3e-14` relative (the requested tolerance) where the integrand is well
    /// resolved.
    pub fn illuminance_quadrature(&self, p: DVec3, n: DVec3, visible: &[(f64, f64)]) -> f64 {
        let Some(fr) = self.frame(p, n) else {
            return 0.0;
        };
        let mut breaks = vec![fr.t(0.0)];
        if fr.b != 0.0 {
            breaks.push(fr.t(-fr.a / fr.b));
        }
        let f = |t: f64| self.integrand(p, n, t);
        let mut total = 0.0;
        for (ta, tb) in visible_set(visible) {
            let mut cuts = vec![ta];
            let mut inner: Vec<f64> = breaks
                .iter()
                .copied()
                .filter(|&x| x > ta && x < tb)
                .collect();
            inner.sort_by(f64::total_cmp);
            cuts.extend(inner);
            cuts.push(tb);
            for w in cuts.windows(2) {
                total += quadrature::integrate(f, w[0], w[1], 3e-14, 0.0).value;
            }
        }
        total
    }

    /// A Monte-Carlo estimate of the illuminance: `samples` parameters drawn
    /// uniformly over the visible set (a deterministic splitmix64 stream from
    /// `seed`), the mean of [`LineLight::integrand`] times the visible
    /// measure. Unbiased; the error decreases like `samples^{-1/2}`. Returns 0
    /// for an empty visible set and NaN for `samples = 0` otherwise.
    pub fn illuminance_monte_carlo(
        &self,
        p: DVec3,
        n: DVec3,
        visible: &[(f64, f64)],
        samples: usize,
        seed: u64,
    ) -> f64 {
        let set = visible_set(visible);
        let measure: f64 = set.iter().map(|(a, b)| b - a).sum();
        if set.is_empty() || measure <= 0.0 {
            return 0.0;
        }
        if samples == 0 {
            return f64::NAN;
        }
        let mut rng = SplitMix64(seed);
        let mut sum = 0.0;
        for _ in 0..samples {
            let mut x = rng.next_f64() * measure;
            let mut t = set[set.len() - 1].1;
            for &(a, b) in &set {
                if x < b - a {
                    t = a + x;
                    break;
                }
                x -= b - a;
            }
            sum += self.integrand(p, n, t);
        }
        measure * sum / samples as f64
    }

    /// Total emitted luminous flux.
    ///
    /// An element `dl` emits intensity `I D(φ) dl` in the direction at angle φ
    /// from the axis, so its flux is `I dl ∫ D(φ) dΩ` over the sphere, with
    /// `dΩ = sin φ dφ dψ`:
    ///
    /// * isotropic: `∫ dΩ = 4π`, flux `4π I L`;
    /// * Lambertian: `∫_0^{2π} ∫_0^π sin φ · sin φ dφ dψ = 2π · π/2 = π²`,
    ///   flux `π² I L`.
    pub fn power(&self) -> f64 {
        let factor = match self.distribution {
            Distribution::Isotropic => 4.0 * PI,
            Distribution::Lambertian => PI * PI,
        };
        factor * self.intensity * self.length()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn light(q1: DVec3, q2: DVec3, distribution: Distribution) -> LineLight {
        LineLight {
            q1,
            q2,
            intensity: 1.0,
            distribution,
        }
    }

    fn unit_vector(rng: &mut SplitMix64) -> DVec3 {
        loop {
            let v = DVec3::new(
                2.0 * rng.next_f64() - 1.0,
                2.0 * rng.next_f64() - 1.0,
                2.0 * rng.next_f64() - 1.0,
            );
            let l = v.length();
            if l > 0.1 && l <= 1.0 {
                return v / l;
            }
        }
    }

    /// A random configuration: light, point, normal, visible intervals, and a
    /// tag for the regime.
    fn configuration(rng: &mut SplitMix64, k: usize) -> (LineLight, DVec3, DVec3, Vec<(f64, f64)>) {
        let dist = if k % 2 == 0 {
            Distribution::Isotropic
        } else {
            Distribution::Lambertian
        };
        let q1 = DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) * 4.0 - 2.0;
        let len = 0.1 + 3.0 * rng.next_f64();
        let u = unit_vector(rng);
        let q2 = q1 + len * u;
        let lt = light(q1, q2, dist);
        // Foot parameter and a perpendicular direction.
        let tf = -0.5 + 2.0 * rng.next_f64();
        let mut e = unit_vector(rng);
        e = (e - e.dot(u) * u).normalize();
        let h = match (k / 2) % 5 {
            0 => len * 10f64.powf(-3.0 + 2.0 * rng.next_f64()), // near the line
            1 => len * 10f64.powf(1.0 + 3.0 * rng.next_f64()),  // far
            _ => len * (0.05 + 2.0 * rng.next_f64()),
        };
        let p = lt.point(tf) + h * e;
        let n = match (k / 10) % 3 {
            0 => -e,                                        // facing the line
            1 => (-e + 0.7 * unit_vector(rng)).normalize(), // tilted
            _ => unit_vector(rng),                          // anything (often straddling)
        };
        let visible = match (k / 30) % 4 {
            0 => vec![(0.0, 1.0)],
            1 => {
                let a = rng.next_f64();
                let b = rng.next_f64();
                vec![(a.min(b), a.max(b))]
            }
            2 => {
                let mut c: Vec<f64> = (0..4).map(|_| rng.next_f64()).collect();
                c.sort_by(f64::total_cmp);
                vec![(c[0], c[1]), (c[2], c[3])]
            }
            _ => vec![(tf - 0.05, tf + 0.05), (0.9, 1.3)],
        };
        (lt, p, n, visible)
    }

    #[test]
    fn distribution_names() {
        for d in [Distribution::Lambertian, Distribution::Isotropic] {
            assert_eq!(Distribution::parse(d.as_str()), Some(d));
        }
        assert_eq!(
            Distribution::parse(" Lambertian "),
            Some(Distribution::Lambertian)
        );
        assert_eq!(Distribution::parse("point"), None);
    }

    #[test]
    fn series_matches_direct() {
        for &d in &[0.5f64, 0.9, 0.999] {
            let direct = (d - d.sin()) / (d * d * d);
            assert!((delta_minus_sin_over_cube(d) - direct).abs() < 1e-14 * direct / (d * d));
        }
    }

    #[test]
    fn closed_form_matches_quadrature() {
        let mut rng = SplitMix64(0x5eed);
        let mut worst = [0.0f64; 2];
        let mut nonzero = 0;
        for k in 0..600 {
            let (lt, p, n, vis) = configuration(&mut rng, k);
            let exact = lt.illuminance(p, n, &vis);
            let quad = lt.illuminance_quadrature(p, n, &vis);
            // The cosine's own rounding: the scale of ∫|n·(Q−P)| D / r³.
            let scale = vis_total(&vis, |t| lt.integrand(p, n, t) + lt.integrand(p, -n, t));
            let err = (exact - quad).abs();
            assert!(exact >= 0.0 && exact.is_finite());
            if quad > 0.0 {
                nonzero += 1;
            }
            let rel = err / quad.max(1e-300);
            let allowed = 1e-12 * quad + 1e-14 * scale;
            assert!(
                err <= allowed,
                "k={k} {:?} exact={exact:e} quad={quad:e} rel={rel:e} scale={scale:e}",
                lt.distribution
            );
            let i = (lt.distribution == Distribution::Lambertian) as usize;
            if quad > 1e-6 * scale {
                worst[i] = worst[i].max(rel);
            }
        }
        eprintln!("nonzero {nonzero}");
        assert!(nonzero > 300);
        eprintln!(
            "worst relative error: isotropic {:e}, lambertian {:e}",
            worst[0], worst[1]
        );
    }

    fn vis_total(vis: &[(f64, f64)], f: impl Fn(f64) -> f64) -> f64 {
        visible_set(vis)
            .iter()
            .map(|&(a, b)| quadrature::integrate(&f, a, b, 1e-10, 0.0).value)
            .sum()
    }

    #[test]
    fn bisector_exact_and_far_field() {
        let l = 2.0;
        for dist in [Distribution::Isotropic, Distribution::Lambertian] {
            let lt = LineLight {
                q1: DVec3::new(-1.0, 0.0, 0.0),
                q2: DVec3::new(1.0, 0.0, 0.0),
                intensity: 3.0,
                distribution: dist,
            };
            for &d in &[0.01f64, 0.5, 1.0, 7.0, 1e3, 1e6, 1e12] {
                let p = DVec3::new(0.0, 0.0, -d);
                let e = lt.illuminance_unoccluded(p, DVec3::Z);
                let exact = match dist {
                    Distribution::Isotropic => 3.0 * l / (d * (d * d + 1.0).sqrt()),
                    Distribution::Lambertian => {
                        let delta = 2.0 * (1.0 / d).atan();
                        3.0 * (delta + delta.sin()) / (2.0 * d)
                    }
                };
                assert!(
                    (e - exact).abs() <= 1e-14 * exact,
                    "{dist:?} d={d} {e} {exact}"
                );
                if d >= 1e3 {
                    let far = 3.0 * l / (d * d);
                    assert!((e - far).abs() <= far * (2.0 / (d * d)).max(1e-15));
                }
            }
        }
    }

    #[test]
    fn on_the_line() {
        let q1 = DVec3::ZERO;
        let q2 = DVec3::new(0.0, 0.0, 2.0);
        let iso = light(q1, q2, Distribution::Isotropic);
        let lam = light(q1, q2, Distribution::Lambertian);
        // Beyond q2 at distance 3, facing the light.
        let p = DVec3::new(0.0, 0.0, 5.0);
        let e = iso.illuminance_unoccluded(p, -DVec3::Z);
        let exact = 2.0 / (3.0 * 5.0);
        assert!((e - exact).abs() < 1e-15, "{e}");
        assert_eq!(iso.illuminance_unoccluded(p, DVec3::Z), 0.0);
        assert_eq!(iso.illuminance_unoccluded(p, DVec3::X), 0.0);
        assert_eq!(lam.illuminance_unoccluded(p, -DVec3::Z), 0.0);
        // Part of the light: t in [0.25, 0.5] is s in [-4.5, -4].
        let e = iso.illuminance(p, -DVec3::Z, &[(0.25, 0.5)]);
        assert!((e - 0.5 / (4.0 * 4.5)).abs() < 1e-15);
        let q = iso.illuminance_quadrature(p, -DVec3::Z, &[(0.25, 0.5)]);
        assert!((e - q).abs() < 1e-14 * e);
        // Before q1.
        let p = DVec3::new(0.0, 0.0, -1.0);
        let e = iso.illuminance_unoccluded(p, DVec3::Z);
        assert!((e - 2.0 / 3.0).abs() < 1e-15, "{e}");
        // On the segment: divergent isotropic, zero Lambertian.
        let p = DVec3::new(0.0, 0.0, 1.0);
        assert_eq!(iso.illuminance_unoccluded(p, DVec3::Z), f64::INFINITY);
        assert_eq!(iso.illuminance_unoccluded(p, DVec3::X), 0.0);
        assert_eq!(lam.illuminance_unoccluded(p, DVec3::Z), 0.0);
        // On the segment but outside the visible part.
        let e = iso.illuminance(p, DVec3::Z, &[(0.75, 1.0)]);
        assert!((e - 0.5 / (0.5 * 1.0)).abs() < 1e-15, "{e}");
    }

    #[test]
    fn near_the_axis_beyond_an_end() {
        // P at distance h from the line, one unit before q1, normal towards
        // the line: the antiderivative differences cancel to O(h) and O(h²).
        for &h in &[1e-3f64, 1e-6, 1e-9] {
            let p = DVec3::new(h, 0.0, -1.0);
            let n = -DVec3::X;
            let iso = light(DVec3::ZERO, DVec3::Z, Distribution::Isotropic);
            let lam = light(DVec3::ZERO, DVec3::Z, Distribution::Lambertian);
            // h ∫_1^2 (h² + s²)^{-3/2} ds and h² ∫_1^2 (h² + s²)^{-2} ds.
            let e_iso = iso.illuminance_unoccluded(p, n);
            let e_lam = lam.illuminance_unoccluded(p, n);
            let q_iso = iso.illuminance_quadrature(p, n, &[(0.0, 1.0)]);
            let q_lam = lam.illuminance_quadrature(p, n, &[(0.0, 1.0)]);
            assert!(
                (e_iso - q_iso).abs() <= 1e-13 * q_iso,
                "{h} {e_iso} {q_iso}"
            );
            assert!(
                (e_lam - q_lam).abs() <= 1e-13 * q_lam,
                "{h} {e_lam} {q_lam}"
            );
            let h2 = h * h;
            assert!((e_iso - 3.0 * h / 8.0).abs() <= (2.0 * h2).max(1e-15) * e_iso);
            assert!((e_lam - 7.0 * h2 / 24.0).abs() <= (2.0 * h2).max(1e-15) * e_lam);
        }
    }

    #[test]
    fn degenerate_inputs() {
        let q = DVec3::new(1.0, 2.0, 3.0);
        for dist in [Distribution::Isotropic, Distribution::Lambertian] {
            let lt = light(q, q, dist);
            assert_eq!(lt.illuminance_unoccluded(DVec3::ZERO, DVec3::Z), 0.0);
            assert_eq!(lt.power(), 0.0);
            let lt = light(q, q + DVec3::X, dist);
            let p = DVec3::new(1.5, 2.0, 0.0);
            assert_eq!(lt.illuminance(p, DVec3::Z, &[]), 0.0);
            assert_eq!(lt.illuminance(p, DVec3::Z, &[(0.7, 0.3)]), 0.0);
            assert_eq!(lt.illuminance(p, DVec3::Z, &[(f64::NAN, 0.3)]), 0.0);
            assert_eq!(lt.illuminance(p, DVec3::Z, &[(1.5, 2.0)]), 0.0);
            // Facing away.
            assert_eq!(lt.illuminance_unoccluded(p, -DVec3::Z), 0.0);
            // Clamping to [0, 1] and merging overlaps.
            let whole = lt.illuminance_unoccluded(p, DVec3::Z);
            let e = lt.illuminance(p, DVec3::Z, &[(-1.0, 0.6), (0.4, 0.8), (0.8, 3.0)]);
            assert!((e - whole).abs() < 1e-15 * whole);
            // Additivity over a partition.
            let e = lt.illuminance(p, DVec3::Z, &[(0.0, 0.3)])
                + lt.illuminance(p, DVec3::Z, &[(0.3, 1.0)]);
            assert!((e - whole).abs() < 1e-15 * whole);
        }
    }

    #[test]
    fn straddling_and_extreme_scales() {
        // The receiver plane cuts the light: only the front part counts.
        let lt = light(
            DVec3::new(-1.0, 0.0, -1.0),
            DVec3::new(1.0, 0.0, 1.0),
            Distribution::Lambertian,
        );
        let p = DVec3::new(0.3, 0.5, 0.0);
        let e = lt.illuminance_unoccluded(p, DVec3::Z);
        let front = lt.illuminance(p, DVec3::Z, &[(0.5, 1.0)]);
        assert!((e - front).abs() <= 1e-15 * e);
        // Scale invariance: E(λ x) = E(x) / λ, for λ far from 1.
        for dist in [Distribution::Isotropic, Distribution::Lambertian] {
            let lt = light(DVec3::new(0.1, -0.3, 1.0), DVec3::new(0.7, 0.4, 1.3), dist);
            let p = DVec3::new(0.2, 0.1, -0.2);
            let n = DVec3::new(0.1, 0.2, 1.0).normalize();
            let e = lt.illuminance(p, n, &[(0.1, 0.8)]);
            for &lambda in &[1e-150, 1e150] {
                let big = light(lt.q1 * lambda, lt.q2 * lambda, dist);
                let eb = big.illuminance(p * lambda, n, &[(0.1, 0.8)]) * lambda;
                assert!((eb - e).abs() <= 1e-13 * e, "{dist:?} {lambda} {eb} {e}");
            }
        }
    }

    #[test]
    fn monte_carlo_converges() {
        let mut rng = SplitMix64(7);
        let (mut e16, mut e4096) = (0.0, 0.0);
        let mut count = 0;
        for k in 0..200 {
            let (lt, p, n, vis) = configuration(&mut rng, k);
            let exact = lt.illuminance(p, n, &vis);
            if exact.is_nan() || exact <= 0.0 || (k / 2) % 5 == 0 {
                continue; // skip the very peaked near-line cases
            }
            count += 1;
            e16 += (lt.illuminance_monte_carlo(p, n, &vis, 16, k as u64) - exact).abs() / exact;
            e4096 += (lt.illuminance_monte_carlo(p, n, &vis, 4096, k as u64) - exact).abs() / exact;
        }
        assert!(count > 50);
        let (e16, e4096) = (e16 / count as f64, e4096 / count as f64);
        eprintln!("mean relative MC error: 16 samples {e16:e}, 4096 samples {e4096:e}");
        assert!(e4096 < e16 / 5.0, "{e16} {e4096}");
        let lt = light(DVec3::ZERO, DVec3::X, Distribution::Isotropic);
        let p = DVec3::new(0.5, 0.0, -1.0);
        assert_eq!(lt.illuminance_monte_carlo(p, DVec3::Z, &[], 10, 1), 0.0);
        assert!(lt
            .illuminance_monte_carlo(p, DVec3::Z, &[(0.0, 1.0)], 0, 1)
            .is_nan());
    }

    #[test]
    fn power_matches_flux_through_sphere() {
        // All the light crosses a sphere of radius R around the light once:
        // Φ = ∮ E dA with the normal pointing inward (towards the light), by
        // axial symmetry Φ = 2π R² ∫_0^π E(θ) sin θ dθ.
        for dist in [Distribution::Isotropic, Distribution::Lambertian] {
            let lt = LineLight {
                q1: DVec3::new(0.0, 0.0, -0.5),
                q2: DVec3::new(0.0, 0.0, 0.5),
                intensity: 2.0,
                distribution: dist,
            };
            let r = 3.0;
            let f = |theta: f64| {
                let p = DVec3::new(theta.sin(), 0.0, theta.cos()) * r;
                let e = lt.illuminance_unoccluded(p, -p / r);
                2.0 * PI * r * r * e * theta.sin()
            };
            let flux = quadrature::integrate(f, 0.0, PI, 1e-13, 0.0).value;
            let power = lt.power();
            assert!(
                (flux - power).abs() < 1e-12 * power,
                "{dist:?} {flux} {power}"
            );
        }
    }
}
