//! What the bench and the accuracy reports share: medians, the fitted
//! log-log slope, the compact number format, and the pieces of their SVG
//! plots (the frame, grid lines with their labels, escaped text).

use std::fmt::Write as _;
use std::time::Duration;

/// The median of `v` (sorted in place; the mean of the middle two for an
/// even count), NaN when empty.
pub fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The median of durations (zero when empty).
pub fn median_duration(v: &[Duration]) -> Duration {
    let mut s = v.to_vec();
    s.sort();
    if s.is_empty() {
        Duration::ZERO
    } else if s.len() % 2 == 1 {
        s[s.len() / 2]
    } else {
        (s[s.len() / 2 - 1] + s[s.len() / 2]) / 2
    }
}

/// Least-squares slope of `ln y` against `ln x` over the positive pairs (NaN
/// with fewer than two).
pub fn slope(pts: &[(f64, f64)]) -> f64 {
    let pts: Vec<(f64, f64)> = pts
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0)
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if pts.len() < 2 {
        return f64::NAN;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    sxy / sxx
}

/// `v` in scientific notation with `digits` after the point, and a zero as
/// `0`.
pub fn sci(v: f64, digits: usize) -> String {
    if v == 0.0 {
        "0".into()
    } else {
        format!("{v:.digits$e}")
    }
}

/// Text escaped for SVG content: the library's XML escape.
pub use penumbra::io::xml::escape as esc;

/// A plot's margins: left, right, top and bottom, inside a `w` x `h` image.
#[derive(Clone, Copy)]
pub struct Frame {
    /// Image width.
    pub w: f64,
    /// Image height.
    pub h: f64,
    /// Left margin.
    pub l: f64,
    /// Right margin.
    pub r: f64,
    /// Top margin.
    pub t: f64,
    /// Bottom margin.
    pub b: f64,
}

impl Frame {
    /// Opens the SVG document on a white background.
    pub fn open(&self, s: &mut String) {
        let (w, h) = (self.w, self.h);
        let _ = writeln!(
            s,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"11\">"
        );
        let _ = writeln!(s, "<rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>");
    }

    /// A vertical grid line at `x` with its label under the plot.
    pub fn x_tick(&self, s: &mut String, x: f64, label: &str) {
        let _ = writeln!(
            s,
            "<line x1=\"{x:.1}\" y1=\"{}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"#ddd\"/><text x=\"{x:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{label}</text>",
            self.t,
            self.h - self.b,
            self.h - self.b + 14.0
        );
    }

    /// A horizontal line at `y` with its label left of the plot; `style` is
    /// the line's stroke attributes.
    pub fn y_tick(&self, s: &mut String, y: f64, label: &str, style: &str) {
        let _ = writeln!(
            s,
            "<line x1=\"{}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" {style}/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{label}</text>",
            self.l,
            self.w - self.r,
            self.l - 4.0,
            y + 4.0
        );
    }

    /// The x axis label, centred under the plot.
    pub fn x_label(&self, s: &mut String, text: &str) {
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{text}</text>",
            (self.l + self.w - self.r) / 2.0,
            self.h - 12.0
        );
    }

    /// The y axis label, turned, `dx` from the left edge.
    pub fn y_label(&self, s: &mut String, dx: f64, text: &str) {
        let _ = writeln!(
            s,
            "<text transform=\"translate({dx},{:.1}) rotate(-90)\" text-anchor=\"middle\">{text}</text>",
            (self.t + self.h - self.b) / 2.0
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians_and_slopes() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(median(&mut []).is_nan());
        let d = |ms| Duration::from_millis(ms);
        assert_eq!(median_duration(&[d(5), d(1), d(3), d(9)]), d(4));
        assert_eq!(median_duration(&[]), Duration::ZERO);
        let cube: Vec<(f64, f64)> = (1..6).map(|i| (i as f64, (i * i * i) as f64)).collect();
        assert!((slope(&cube) - 3.0).abs() < 1e-12);
        assert!(slope(&[(1.0, 1.0), (0.0, 5.0)]).is_nan());
    }

    #[test]
    fn numbers_and_text() {
        assert_eq!(sci(0.0, 1), "0");
        assert_eq!(sci(1234.5, 1), "1.2e3");
        assert_eq!(sci(0.000125, 2), "1.25e-4");
    }
}
