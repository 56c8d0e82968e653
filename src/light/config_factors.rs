//! Closed-form configuration (view) factors between rectangles.
//!
//! The configuration factor `F_{1→2}` from a diffuse surface `A1` to a surface
//! `A2` is the fraction of the radiation leaving `A1` that arrives at `A2`:
//!
//! ```text
//! F_{1→2} = (1 / A1) ∫_{A1} ∫_{A2} cos θ1 cos θ2 / (π r²) dA2 dA1,
//! ```
//!
//! and for a differential element `dA1` the outer average is dropped. These
//! are the standard catalogue entries of J. R. Howell, *A Catalog of Radiation
//! Heat Transfer Configuration Factors* (entries B-3, C-11 and C-14; also in
//! Siegel & Howell, *Thermal Radiation Heat Transfer*, appendix C, and
//! Hottel & Sarofim, *Radiative Transfer*, 1967):
//!
//! * [`parallel_rectangles`]: two directly opposed, parallel, equal `a × b`
//!   rectangles a distance `c` apart (C-11);
//! * [`perpendicular_rectangles_common_edge`]: from an `l × w` rectangle to an
//!   `l × h` rectangle perpendicular to it, sharing the edge of length `l`
//!   (C-14);
//! * [`differential_to_parallel_rectangle`]: from a differential element to a
//!   parallel `a × b` rectangle, the element lying on the normal through one
//!   corner at distance `c` (B-3).
//!
//! # Invariants
//!
//! Every factor lies in `[0, 1]` (the result is clamped there against
//! rounding), and reciprocity `A1 F_{1→2} = A2 F_{2→1}` holds for the
//! perpendicular pair by construction of the formula (tested). Arguments must
//! be positive and finite (NaN otherwise), except that a zero distance `c`
//! gives the limit (1 for the parallel rectangles, 1/4 for the corner
//! element).
//!
//! # Accuracy
//!
//! The textbook forms suffer cancellation in some regimes; they are
//! evaluated here in rearranged forms:
//!
//! * parallel rectangles: the logarithm is written as
//!   `½ log1p(X²Y²/(1 + X² + Y²))`, and each difference
//!   `√(1+Y²) atan(X/√(1+Y²)) − atan X` either as a series in `X` (for
//!   `X ≤ 1/2`) or as `m atan(X/p) − atan(X m/(p + X²))` with
//!   `p = √(1+Y²)`, `m = p − 1 = Y²/(p + 1)`; all three terms are then
//!   non-negative, so the sum has no cancellation and the factor is accurate
//!   to a few ulps for all `X = a/c`, `Y = b/c` in about `[1e-70, 1e70]`,
//!   including far-apart rectangles where `F ≈ XY/π`;
//! * perpendicular rectangles: the logarithms use `log1p` or an explicit
//!   ratio, whichever is exact; the remaining difference
//!   `H atan(1/H) − R atan(1/R)` (with `R = √(H² + W²)`) leaves a relative
//!   error of about `ε / W` for a very narrow first rectangle (`W = w/l ≪ 1`);
//! * the corner element: a sum of positive terms, accurate to a few ulps.
//!
//! The tests check all three against independent numerical integration of
//! the defining integral (with [`crate::light::quadrature`]) to `1e-10` relative or
//! better, and the tabulated values 0.19982, 0.20004 and 0.13853 for unit
//! geometry.

use std::f64::consts::PI;

/// `√(1+Y²) atan(X/√(1+Y²)) − atan X ≥ 0` without cancellation.
fn atan_gap(x: f64, y: f64) -> f64 {
    let p = 1f64.hypot(y);
    if x <= 0.5 {
        // Σ_{k≥1} (−1)^k X^{2k+1} ((1+Y²)^{−k} − 1) / (2k+1): alternating,
        // decreasing terms (|X| ≤ 1/2 gives 4^{-k} convergence).
        let l = (y * y).ln_1p();
        let x2 = x * x;
        let mut power = x; // X^{2k+1}
        let mut sum = 0.0;
        for k in 1..=40 {
            power *= x2;
            let kf = k as f64;
            let term = power * (-kf * l).exp_m1() / (2.0 * kf + 1.0);
            let term = if k % 2 == 1 { -term } else { term };
            sum += term;
            if term.abs() <= 1e-17 * sum.abs() {
                break;
            }
        }
        sum
    } else {
        let m = if y < 1.0 { y * y / (p + 1.0) } else { p - 1.0 };
        m * (x / p).atan() - (x * m / (p + x * x)).atan()
    }
}

fn valid(v: f64) -> bool {
    v > 0.0 && v.is_finite()
}

/// The ratios `(a / c, b / c)` of an `a × b` rectangle parallel to the other
/// surface at distance `c`, or else the factor itself: NaN for a
/// non-positive or non-finite `a` or `b` or a negative or non-finite `c`,
/// `at_contact` for `c = 0`.
fn parallel_ratios(a: f64, b: f64, c: f64, at_contact: f64) -> Result<(f64, f64), f64> {
    if !(valid(a) && valid(b) && c >= 0.0 && c.is_finite()) {
        return Err(f64::NAN);
    }
    if c == 0.0 {
        return Err(at_contact);
    }
    Ok((a / c, b / c))
}

/// Configuration factor between two directly opposed parallel `a × b`
/// rectangles at distance `c` (Howell C-11).
///
/// With `X = a/c`, `Y = b/c`:
///
/// ```text
/// F = 2/(π X Y) · { ln √[(1+X²)(1+Y²)/(1+X²+Y²)]
///                   + X √(1+Y²) atan(X/√(1+Y²)) + Y √(1+X²) atan(Y/√(1+X²))
///                   − X atan X − Y atan Y }
/// ```
///
/// `c = 0` gives the limit 1. Non-positive or non-finite `a`, `b`, negative
/// or non-finite `c` give NaN.
pub fn parallel_rectangles(a: f64, b: f64, c: f64) -> f64 {
    let (x, y) = match parallel_ratios(a, b, c, 1.0) {
        Ok(ratios) => ratios,
        Err(factor) => return factor,
    };
    if x.min(y) > 1e100 {
        return 1.0;
    }
    let q = x * y / 1f64.hypot(x.hypot(y)); // XY / √(1+X²+Y²)
    let braces = 0.5 * (q * q).ln_1p() + x * atan_gap(x, y) + y * atan_gap(y, x);
    (2.0 * braces / (PI * x * y)).clamp(0.0, 1.0)
}

/// `ln(1 − x)` for `x = num/den ∈ [0, 1)`, given also `1 − x` as an exact
/// ratio `rest_num/rest_den` for when `x` is near 1.
fn ln_one_minus(num: f64, den: f64, rest_num: f64, rest_den: f64) -> f64 {
    let x = num / den;
    if x < 0.5 {
        (-x).ln_1p()
    } else {
        rest_num.ln() - rest_den.ln()
    }
}

/// Configuration factor from rectangle 1 (`l × w`) to rectangle 2 (`l × h`),
/// perpendicular to each other and sharing the edge of length `l`
/// (Howell C-14).
///
/// With `H = h/l`, `W = w/l`:
///
/// ```text
/// F = 1/(π W) · { W atan(1/W) + H atan(1/H) − √(H²+W²) atan(1/√(H²+W²))
///       + ¼ ln( (1+W²)(1+H²)/(1+W²+H²)
///               · [W²(1+W²+H²)/((1+W²)(W²+H²))]^{W²}
///               · [H²(1+H²+W²)/((1+H²)(H²+W²))]^{H²} ) }
/// ```
///
/// Reciprocity: `w · F(l, w, h) = h · F(l, h, w)`. For `l → ∞` it tends to the
/// two-dimensional (crossed-strings) value `(w + h − √(w² + h²)) / (2w)`, and
/// that to 1/2 as `h/w → ∞`. With `l` finite the limit `h → ∞` is below 1/2
/// (rectangle 1 also radiates past the ends of the strip `l × ∞`).
pub fn perpendicular_rectangles_common_edge(l: f64, w: f64, h: f64) -> f64 {
    if !(valid(l) && valid(w) && valid(h)) {
        return f64::NAN;
    }
    let hh = h / l;
    let ww = w / l;
    let r = hh.hypot(ww);
    let (h2, w2, r2) = (hh * hh, ww * ww, r * r);
    let g = |x: f64| x * (1.0 / x).atan();
    // ln[(1+W²)(1+H²)/(1+W²+H²)] = ln(1 + W²H²/(1+W²+H²)).
    let q = ww * hh / 1f64.hypot(r);
    let ln1 = (q * q).ln_1p();
    // ln[W²(1+R²)/((1+W²)R²)] = ln(1 − H²/((1+W²)R²)).
    let ln_w = ln_one_minus(h2, (1.0 + w2) * r2, w2 * (1.0 + r2), (1.0 + w2) * r2);
    let ln_h = ln_one_minus(w2, (1.0 + h2) * r2, h2 * (1.0 + r2), (1.0 + h2) * r2);
    let braces = g(ww) + g(hh) - g(r) + 0.25 * (ln1 + w2 * ln_w + h2 * ln_h);
    (braces / (PI * ww)).clamp(0.0, 1.0)
}

/// Configuration factor from a differential element to a parallel `a × b`
/// rectangle, the element facing the rectangle and lying on the normal
/// through one of its corners at distance `c` (Howell B-3).
///
/// With `A = a/c`, `B = b/c`:
///
/// ```text
/// F = 1/(2π) · [ A/√(1+A²) atan(B/√(1+A²)) + B/√(1+B²) atan(A/√(1+B²)) ]
/// ```
///
/// `c = 0` gives the limit 1/4. By superposition (sums and differences of
/// such corner rectangles) it gives the factor to any parallel rectangle.
pub fn differential_to_parallel_rectangle(a: f64, b: f64, c: f64) -> f64 {
    let (x, y) = match parallel_ratios(a, b, c, 0.25) {
        Ok(ratios) => ratios,
        Err(factor) => return factor,
    };
    let px = 1f64.hypot(x);
    let py = 1f64.hypot(y);
    // A/√(1+A²) computed as 1/√(1+1/A²) when A is huge, to avoid inf/inf.
    let ratio = |t: f64, pt: f64| {
        if t > 1e150 {
            1.0
        } else {
            t / pt
        }
    };
    let f = ratio(x, px) * (y / px).atan() + ratio(y, py) * (x / py).atan();
    (f / (2.0 * PI)).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::light::quadrature::integrate;

    const TOL: f64 = 1e-13;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    /// The defining integral for directly opposed rectangles, reduced by the
    /// substitution u = x1 − x2, v = y1 − y2 (the overlap of the two
    /// rectangles shifted by (u, v) has area (a − |u|)(b − |v|)):
    /// F = 4/(π a b) ∫_0^a ∫_0^b (a−u)(b−v) c² / (u² + v² + c²)² dv du.
    fn parallel_numeric(a: f64, b: f64, c: f64) -> f64 {
        let inner = |u: f64| {
            integrate(
                |v: f64| (a - u) * (b - v) * c * c / (u * u + v * v + c * c).powi(2),
                0.0,
                b,
                TOL,
                0.0,
            )
            .value
        };
        4.0 / (PI * a * b) * integrate(inner, 0.0, a, TOL, 0.0).value
    }

    /// Rectangle 1: x ∈ [0, l], y ∈ [0, w], z = 0 (normal +z); rectangle 2:
    /// x ∈ [0, l], z ∈ [0, h], y = 0 (normal +y). cos θ1 cos θ2 / r² =
    /// y z / r⁴; the x integrals reduce to 2 ∫_0^l (l − u) du.
    fn perpendicular_numeric(l: f64, w: f64, h: f64) -> f64 {
        let over_u = |y: f64, z: f64| {
            integrate(
                |u: f64| (l - u) * y * z / (u * u + y * y + z * z).powi(2),
                0.0,
                l,
                TOL,
                0.0,
            )
            .value
        };
        let over_z = |y: f64| integrate(|z| over_u(y, z), 0.0, h, TOL, 0.0).value;
        2.0 / (PI * l * w) * integrate(over_z, 0.0, w, TOL, 0.0).value
    }

    /// Element at the origin, normal +z; rectangle [0, a] × [0, b] at z = c.
    fn differential_numeric(a: f64, b: f64, c: f64) -> f64 {
        let inner = |x: f64| {
            integrate(
                |y: f64| c * c / (x * x + y * y + c * c).powi(2),
                0.0,
                b,
                TOL,
                0.0,
            )
            .value
        };
        integrate(inner, 0.0, a, TOL, 0.0).value / PI
    }

    #[test]
    fn tabulated_unit_values() {
        let f = parallel_rectangles(1.0, 1.0, 1.0);
        let n = parallel_numeric(1.0, 1.0, 1.0);
        assert!(rel(f, n) < 1e-12, "{f} {n}");
        assert!((f - 0.19982).abs() < 5e-6, "{f}");
        let f = perpendicular_rectangles_common_edge(1.0, 1.0, 1.0);
        let n = perpendicular_numeric(1.0, 1.0, 1.0);
        assert!(rel(f, n) < 1e-10, "{f} {n}");
        assert!((f - 0.20004).abs() < 5e-6, "{f}");
        let f = differential_to_parallel_rectangle(1.0, 1.0, 1.0);
        let n = differential_numeric(1.0, 1.0, 1.0);
        assert!(rel(f, n) < 1e-12, "{f} {n}");
        assert!((f - 0.13853).abs() < 5e-6, "{f}");
    }

    #[test]
    fn against_numerical_integration() {
        let mut worst = [0.0f64; 3];
        for &(a, b, c) in &[
            (1.0, 2.0, 0.5),
            (0.3, 5.0, 2.0),
            (3.0, 0.2, 7.0),
            (0.01, 0.02, 1.0),
            (10.0, 10.0, 0.1),
            (0.7, 0.7, 1e-3 * 0.7 + 0.7),
        ] {
            let e = rel(parallel_rectangles(a, b, c), parallel_numeric(a, b, c));
            worst[0] = worst[0].max(e);
            let e = rel(
                differential_to_parallel_rectangle(a, b, c),
                differential_numeric(a, b, c),
            );
            worst[2] = worst[2].max(e);
        }
        for &(l, w, h) in &[
            (1.0, 2.0, 0.5),
            (2.0, 0.3, 1.0),
            (0.5, 1.0, 3.0),
            (1.0, 0.1, 0.1),
        ] {
            let e = rel(
                perpendicular_rectangles_common_edge(l, w, h),
                perpendicular_numeric(l, w, h),
            );
            worst[1] = worst[1].max(e);
        }
        eprintln!("worst relative errors vs quadrature: parallel {:e}, perpendicular {:e}, differential {:e}", worst[0], worst[1], worst[2]);
        assert!(
            worst[0] < 1e-12 && worst[2] < 1e-12 && worst[1] < 1e-10,
            "{worst:?}"
        );
    }

    #[test]
    fn limits() {
        // Parallel: touching rectangles exchange everything; far apart,
        // F ≈ a b / (π c²) (1 − O((a² + b²)/c²)).
        assert_eq!(parallel_rectangles(1.0, 2.0, 0.0), 1.0);
        let f = parallel_rectangles(1.0, 1.0, 1e-9);
        assert!(f < 1.0 && 1.0 - f < 2e-9, "{f}");
        for &c in &[1e3f64, 1e6, 1e12, 1e60] {
            let f = parallel_rectangles(1.0, 2.0, c);
            let leading = 2.0 / (PI * c * c);
            assert!(rel(f, leading) < 5.0 / (c * c) + 1e-14, "{c} {f} {leading}");
        }
        // Perpendicular, two-dimensional limit l → ∞ (crossed strings), then
        // h → ∞: 1/2.
        let f = perpendicular_rectangles_common_edge(1e7, 1.0, 2.0);
        let strip = (1.0 + 2.0 - 5f64.sqrt()) / 2.0;
        assert!((f - strip).abs() < 1e-6, "{f} {strip}");
        let f = perpendicular_rectangles_common_edge(1e9, 1.0, 1e5);
        assert!((f - 0.5).abs() < 1e-5, "{f}");
        // With l finite the tall-wall limit is below 1/2 and is approached
        // monotonically.
        let mut last = 0.0;
        for &h in &[1.0, 10.0, 1e3, 1e6] {
            let f = perpendicular_rectangles_common_edge(1.0, 1.0, h);
            assert!(f > last && f < 0.5, "{h} {f}");
            last = f;
        }
        // The corner element: a quarter of the hemisphere when touching; far
        // away a b / (π c²).
        assert_eq!(differential_to_parallel_rectangle(1.0, 3.0, 0.0), 0.25);
        let f = differential_to_parallel_rectangle(1.0, 3.0, 1e-12);
        assert!((f - 0.25).abs() < 1e-11, "{f}");
        let f = differential_to_parallel_rectangle(1.0, 3.0, 1e4);
        assert!(rel(f, 3.0 / (PI * 1e8)) < 1e-7, "{f}");
    }

    #[test]
    fn reciprocity_and_symmetry() {
        for &(l, w, h) in &[
            (1.0, 1.0, 2.0),
            (0.3, 4.0, 0.2),
            (5.0, 1e-3, 7.0),
            (1.0, 10.0, 1e3),
        ] {
            let f12 = perpendicular_rectangles_common_edge(l, w, h);
            let f21 = perpendicular_rectangles_common_edge(l, h, w);
            assert!(rel(l * w * f12, l * h * f21) < 1e-13, "{l} {w} {h}");
        }
        assert!(
            rel(
                parallel_rectangles(2.0, 3.0, 1.5),
                parallel_rectangles(3.0, 2.0, 1.5)
            ) < 1e-15
        );
        assert!(
            rel(
                differential_to_parallel_rectangle(2.0, 3.0, 1.5),
                differential_to_parallel_rectangle(3.0, 2.0, 1.5)
            ) < 1e-15
        );
        // Homogeneity.
        assert!(
            rel(
                parallel_rectangles(2.0, 3.0, 1.5),
                parallel_rectangles(2e-5, 3e-5, 1.5e-5)
            ) < 1e-14
        );
    }

    #[test]
    fn series_and_closed_branch_agree() {
        // atan_gap switches method at X = 1/2.
        for &y in &[1e-8f64, 0.01, 0.5, 1.0, 3.0, 1e4] {
            let below = atan_gap(0.5, y);
            let above = atan_gap(0.5 + 1e-15, y);
            assert!(rel(below, above) < 1e-13, "{y} {below} {above}");
        }
    }

    #[test]
    fn invalid_arguments() {
        assert!(parallel_rectangles(-1.0, 1.0, 1.0).is_nan());
        assert!(parallel_rectangles(1.0, 1.0, f64::NAN).is_nan());
        assert!(perpendicular_rectangles_common_edge(1.0, 0.0, 1.0).is_nan());
        assert!(differential_to_parallel_rectangle(1.0, 1.0, -1.0).is_nan());
    }
}
