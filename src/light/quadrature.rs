//! Adaptive Gauss–Kronrod quadrature (7-point Gauss, 15-point Kronrod) in
//! binary64.
//!
//! [`integrate`] approximates `∫_a^b f(x) dx` for a finite interval by the
//! globally adaptive strategy of QUADPACK's `QAG` (Piessens, de Doncker-Kapenga,
//! Überhuber and Kahaner, *QUADPACK: A Subroutine Package for Automatic
//! Integration*, Springer 1983): keep a list of sub-intervals, each with a
//! 15-point Kronrod estimate and an error estimate, and bisect the one with the
//! largest error until the summed error is within
//! `max(abs_tol, rel_tol · |value|)`.
//!
//! The nodes and weights are those of QUADPACK's `QK15` (Kronrod, *Nodes and
//! Weights of Quadrature Formulas*, 1965). The 15-point rule integrates
//! polynomials of degree ≤ 22 exactly; the embedded 7-point Gauss rule is exact
//! to degree 13.
//!
//! # Error estimate
//!
//! Per sub-interval the raw estimate `|K15 − G7|` is refined as in `QK15`:
//! with `resasc = ∫|f − mean|` (by the Kronrod rule),
//! `err = resasc · min(1, (200 |K15 − G7| / resasc)^{3/2})`, and never below
//! `50 ε ∫|f|` (ε the machine epsilon), the rounding floor of the rule. As a
//! consequence a relative tolerance below about `50 ε ≈ 1.1e-14` of `∫|f|`
//! cannot be met: the routine then stops at the subdivision cap and reports
//! `converged = false` (the value is still the best available).
//!
//! # Invariants
//!
//! * Termination: at most `max_subdivisions` bisections (default
//!   [`DEFAULT_MAX_SUBDIVISIONS`]), so at most `15 (2 max_subdivisions + 1)`
//!   evaluations of `f`. A sub-interval too narrow to bisect in binary64 also
//!   stops the loop.
//! * `integrate(f, b, a, ..)` is `−integrate(f, a, b, ..)`; `a == b` gives 0
//!   with no evaluations. Non-finite bounds give a NaN value, not converged.
//! * A non-finite sample of `f` stops the refinement; the value is then
//!   non-finite and `converged` is false.
//! * The final value is the compensated (Neumaier) sum of the sub-interval
//!   estimates.
//!
//! # Accuracy
//!
//! For smooth integrands the reported `error` is a (usually very pessimistic)
//! bound: on the unit tests the true error is orders of magnitude below it.
//! Peaked integrands (width `w` on an interval of length `ℓ`) need about
//! `log2(ℓ/w)` levels of bisection near the peak, well within the default cap.

/// The result of an adaptive integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quadrature {
    /// The estimate of the integral.
    pub value: f64,
    /// The estimate of the absolute error of `value`.
    pub error: f64,
    /// How many times the integrand was evaluated.
    pub evaluations: usize,
    /// How many sub-intervals the final partition has.
    pub intervals: usize,
    /// Whether `error <= max(abs_tol, rel_tol * |value|)` was reached.
    pub converged: bool,
}

/// The default cap on the number of bisections performed by [`integrate`].
pub const DEFAULT_MAX_SUBDIVISIONS: usize = 2000;

/// Kronrod abscissae on [-1, 1] (non-negative half, descending); the odd
/// indices 1, 3, 5 and index 7 (the centre) are the 7-point Gauss nodes.
#[allow(clippy::excessive_precision)] // the published QK15 digits
const XGK: [f64; 8] = [
    0.991_455_371_120_812_639_206_854_697_526_329,
    0.949_107_912_342_758_524_526_189_684_047_851,
    0.864_864_423_359_769_072_789_712_788_640_926,
    0.741_531_185_599_394_439_863_864_773_280_788,
    0.586_087_235_467_691_130_294_144_845_693_013,
    0.405_845_151_377_397_166_906_606_412_076_961,
    0.207_784_955_007_898_467_600_689_403_773_245,
    0.0,
];

/// Kronrod weights matching [`XGK`].
#[allow(clippy::excessive_precision)] // the published QK15 digits
const WGK: [f64; 8] = [
    0.022_935_322_010_529_224_963_732_008_058_970,
    0.063_092_092_629_978_553_290_700_663_189_204,
    0.104_790_010_322_250_183_839_876_322_541_518,
    0.140_653_259_715_525_918_745_189_590_510_238,
    0.169_004_726_639_267_902_826_583_426_598_550,
    0.190_350_578_064_785_409_913_256_402_421_014,
    0.204_432_940_075_298_892_414_161_999_234_649,
    0.209_482_141_084_727_828_012_999_174_891_714,
];

/// Gauss weights for the nodes `XGK[1]`, `XGK[3]`, `XGK[5]` and `XGK[7]`.
#[allow(clippy::excessive_precision)] // the published QK15 digits
const WG: [f64; 4] = [
    0.129_484_966_168_869_693_270_611_432_679_082,
    0.279_705_391_489_276_667_901_467_771_423_780,
    0.381_830_050_505_118_944_950_369_775_488_975,
    0.417_959_183_673_469_387_755_102_040_816_327,
];

/// One sub-interval with its local estimates.
#[derive(Debug, Clone, Copy)]
struct Segment {
    a: f64,
    b: f64,
    value: f64,
    error: f64,
}

/// The 15-point Kronrod estimate on [a, b] and the QUADPACK error estimate.
fn kronrod15(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> Segment {
    let centre = 0.5 * (a + b);
    let half = 0.5 * (b - a);
    let abs_half = half.abs();
    let fc = f(centre);
    let mut res_g = fc * WG[3];
    let mut res_k = fc * WGK[7];
    let mut res_abs = fc.abs() * WGK[7];
    let mut fv1 = [0.0; 7];
    let mut fv2 = [0.0; 7];
    for j in 0..7 {
        let dx = half * XGK[j];
        let f1 = f(centre - dx);
        let f2 = f(centre + dx);
        fv1[j] = f1;
        fv2[j] = f2;
        res_k += WGK[j] * (f1 + f2);
        res_abs += WGK[j] * (f1.abs() + f2.abs());
        if j % 2 == 1 {
            res_g += WG[j / 2] * (f1 + f2);
        }
    }
    let mean = res_k * 0.5;
    let mut res_asc = WGK[7] * (fc - mean).abs();
    for j in 0..7 {
        res_asc += WGK[j] * ((fv1[j] - mean).abs() + (fv2[j] - mean).abs());
    }
    let value = res_k * half;
    res_abs *= abs_half;
    res_asc *= abs_half;
    let mut error = ((res_k - res_g) * half).abs();
    if res_asc != 0.0 && error != 0.0 {
        error = res_asc * (200.0 * error / res_asc).powf(1.5).min(1.0);
    }
    if res_abs > f64::MIN_POSITIVE / (50.0 * f64::EPSILON) {
        error = error.max(50.0 * f64::EPSILON * res_abs);
    }
    Segment { a, b, value, error }
}

/// Neumaier (improved Kahan) summation.
pub(crate) fn compensated_sum(values: impl IntoIterator<Item = f64>) -> f64 {
    let mut sum = 0.0f64;
    let mut comp = 0.0f64;
    for v in values {
        let t = sum + v;
        if sum.abs() >= v.abs() {
            comp += (sum - t) + v;
        } else {
            comp += (v - t) + sum;
        }
        sum = t;
    }
    sum + comp
}

/// `∫_a^b f(x) dx` by adaptive G7/K15 quadrature with at most
/// [`DEFAULT_MAX_SUBDIVISIONS`] bisections.
///
/// Stops when the estimated absolute error is at most
/// `max(abs_tol, rel_tol · |value|)`. See the module documentation for the
/// error model and the limits of attainable accuracy.
///
/// ```
/// use penumbra::light::quadrature::integrate;
/// let q = integrate(|x: f64| x.sin(), 0.0, std::f64::consts::PI, 1e-13, 0.0);
/// assert!(q.converged && (q.value - 2.0).abs() < 1e-13);
/// ```
pub fn integrate(f: impl Fn(f64) -> f64, a: f64, b: f64, rel_tol: f64, abs_tol: f64) -> Quadrature {
    integrate_capped(f, a, b, rel_tol, abs_tol, DEFAULT_MAX_SUBDIVISIONS)
}

/// As [`integrate`], with an explicit cap on the number of bisections.
///
/// `max_subdivisions = 0` evaluates the single 15-point rule on `[a, b]`.
pub fn integrate_capped(
    f: impl Fn(f64) -> f64,
    a: f64,
    b: f64,
    rel_tol: f64,
    abs_tol: f64,
    max_subdivisions: usize,
) -> Quadrature {
    if !(a.is_finite() && b.is_finite()) {
        return Quadrature {
            value: f64::NAN,
            error: f64::INFINITY,
            evaluations: 0,
            intervals: 0,
            converged: false,
        };
    }
    if a == b {
        return Quadrature {
            value: 0.0,
            error: 0.0,
            evaluations: 0,
            intervals: 0,
            converged: true,
        };
    }
    if a > b {
        let mut q = integrate_capped(f, b, a, rel_tol, abs_tol, max_subdivisions);
        q.value = -q.value;
        return q;
    }
    let rel_tol = if rel_tol.is_nan() {
        0.0
    } else {
        rel_tol.max(0.0)
    };
    let abs_tol = if abs_tol.is_nan() {
        0.0
    } else {
        abs_tol.max(0.0)
    };
    let tolerance = |value: f64| abs_tol.max(rel_tol * value.abs());

    let mut segments = vec![kronrod15(&f, a, b)];
    let mut evaluations = 15;
    let mut converged = false;
    let mut bisections = 0;
    loop {
        let value = compensated_sum(segments.iter().map(|s| s.value));
        let error = compensated_sum(segments.iter().map(|s| s.error));
        if !(value.is_finite() && error.is_finite()) {
            break;
        }
        if error <= tolerance(value) {
            converged = true;
            break;
        }
        if bisections >= max_subdivisions {
            break;
        }
        // The sub-interval with the largest error estimate.
        let (worst, _) =
            segments
                .iter()
                .enumerate()
                .fold((0, f64::NEG_INFINITY), |(bi, be), (i, s)| {
                    if s.error > be {
                        (i, s.error)
                    } else {
                        (bi, be)
                    }
                });
        let s = segments[worst];
        let mid = 0.5 * (s.a + s.b);
        // Too narrow to bisect (or to hold distinct Kronrod nodes).
        if !(s.a < mid && mid < s.b) || (s.b - s.a) <= 1e3 * f64::EPSILON * mid.abs() {
            break;
        }
        segments[worst] = kronrod15(&f, s.a, mid);
        segments.push(kronrod15(&f, mid, s.b));
        evaluations += 30;
        bisections += 1;
    }
    Quadrature {
        value: compensated_sum(segments.iter().map(|s| s.value)),
        error: compensated_sum(segments.iter().map(|s| s.error)),
        evaluations,
        intervals: segments.len(),
        converged,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn weights_sum_to_two() {
        let k = 2.0 * WGK[..7].iter().sum::<f64>() + WGK[7];
        let g = 2.0 * WG[..3].iter().sum::<f64>() + WG[3];
        assert!((k - 2.0).abs() < 4.0 * f64::EPSILON);
        assert!((g - 2.0).abs() < 4.0 * f64::EPSILON);
    }

    #[test]
    fn kronrod_exact_on_polynomials() {
        // Degree ≤ 22 is exact for the single 15-point rule.
        for n in 0..=22 {
            let s = kronrod15(&|x: f64| (n as f64 + 1.0) * x.powi(n), 0.0, 1.0);
            assert!((s.value - 1.0).abs() < 1e-14, "degree {n}: {}", s.value);
        }
        // And the 7-point Gauss rule to degree 13: the error estimate is then
        // only the rounding floor.
        let s = kronrod15(&|x: f64| 14.0 * x.powi(13), 0.0, 1.0);
        assert!(s.error < 1e-13, "{}", s.error);
    }

    #[test]
    fn adaptive_polynomials() {
        let q = integrate(|x: f64| 3.0 * x * x - 2.0 * x + 1.0, -1.0, 2.0, 1e-13, 0.0);
        // x³ − x² + x from −1 to 2: (8 − 4 + 2) − (−1 − 1 − 1) = 9.
        assert!(q.converged && rel(q.value, 9.0) < 1e-14);
        assert_eq!(q.evaluations, 15);
        let q = integrate(|x: f64| x.powi(30), 0.0, 1.0, 1e-13, 0.0);
        assert!(q.converged && rel(q.value, 1.0 / 31.0) < 1e-13);
    }

    #[test]
    fn known_integrals() {
        let q = integrate(f64::sin, 0.0, PI, 1e-13, 0.0);
        assert!(q.converged && rel(q.value, 2.0) < 1e-13, "{q:?}");
        let q = integrate(f64::sin, 0.0, 1.0, 1e-13, 0.0);
        assert!(rel(q.value, 1.0 - 1f64.cos()) < 1e-13, "{q:?}");
        let q = integrate(|x: f64| 1.0 / (1.0 + x * x), -1.0, 1.0, 1e-13, 0.0);
        assert!(q.converged && rel(q.value, PI / 2.0) < 1e-13, "{q:?}");
        let q = integrate(|x: f64| 1.0 / (1.0 + x * x), 0.0, 1000.0, 1e-13, 0.0);
        assert!(q.converged && rel(q.value, 1000f64.atan()) < 1e-13, "{q:?}");
        let q = integrate(f64::exp, 0.0, 3.0, 1e-13, 0.0);
        assert!(q.converged && rel(q.value, 3f64.exp_m1()) < 1e-13, "{q:?}");
    }

    #[test]
    fn peaked_integrand() {
        // A Lorentzian of width 1e-4 centred off the midpoint.
        let w = 1e-4;
        let c = 0.3;
        let q = integrate(|x: f64| w / ((x - c).powi(2) + w * w), 0.0, 1.0, 1e-13, 0.0);
        let exact = ((1.0 - c) / w).atan() + (c / w).atan();
        assert!(q.converged && rel(q.value, exact) < 1e-13, "{q:?}");
        // A narrow Gaussian (half of it) at the end point.
        let q = integrate(|x: f64| (-(x / 1e-3).powi(2)).exp(), 0.0, 1.0, 1e-13, 0.0);
        let exact = 1e-3 * PI.sqrt() / 2.0;
        assert!(q.converged && rel(q.value, exact) < 1e-13, "{q:?}");
    }

    #[test]
    fn endpoint_singularity() {
        // ∫_0^1 x^{-1/2} = 2 and ∫_0^1 ln x = -1.
        let q = integrate(|x: f64| 1.0 / x.sqrt(), 0.0, 1.0, 1e-10, 0.0);
        assert!(rel(q.value, 2.0) < 1e-9, "{q:?}");
        let q = integrate(f64::ln, 0.0, 1.0, 1e-12, 0.0);
        assert!(q.converged && rel(q.value, -1.0) < 1e-12, "{q:?}");
    }

    #[test]
    fn reversed_empty_and_bad_bounds() {
        let q = integrate(|x: f64| x, 1.0, 0.0, 1e-13, 0.0);
        assert!((q.value + 0.5).abs() < 1e-15);
        let q = integrate(|x: f64| x, 1.0, 1.0, 1e-13, 0.0);
        assert_eq!((q.value, q.evaluations, q.converged), (0.0, 0, true));
        let q = integrate(|x: f64| x, 0.0, f64::INFINITY, 1e-13, 0.0);
        assert!(q.value.is_nan() && !q.converged);
        let q = integrate(|_| f64::NAN, 0.0, 1.0, 1e-13, 0.0);
        assert!(q.value.is_nan() && !q.converged && q.evaluations == 15);
    }

    #[test]
    fn cap_terminates() {
        // An unattainable tolerance on an oscillating integrand stops at the cap.
        let q = integrate_capped(|x: f64| (1.0 / x).sin(), 1e-6, 1.0, 0.0, 0.0, 50);
        assert!(!q.converged);
        assert_eq!(q.intervals, 51);
        assert_eq!(q.evaluations, 15 * 101);
        let q = integrate(|x: f64| (1.0 / x).sin(), 1e-9, 1.0, 0.0, 0.0);
        assert!(!q.converged && q.intervals <= DEFAULT_MAX_SUBDIVISIONS + 1);
    }
}
