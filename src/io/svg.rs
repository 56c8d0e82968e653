//! SVG pictures: each receiver in its chart with its penumbra and umbra loops.
//!
//! One panel per receiver, in the receiver's own chart (counter-clockwise seen
//! from the lit side, so the picture shows the receiver as the light sees it).
//! Penumbrae are drawn light and translucent, umbrae dark, each labelled with
//! its occluder; the coordinates are the binary64 values of the exact loops.

use super::xml::escape as xml_escape;
use crate::kernel::{Point2, Scalar};
use crate::model::scene::Scene;
use crate::shadow::pipeline::PairShadow;
use std::fmt::Write;

const PANEL: f64 = 480.0;
const MARGIN: f64 = 24.0;

/// Renders the picture.
pub fn render<N: Scalar>(scene: &Scene<N>, pairs: &[PairShadow<N>]) -> String {
    let height = (PANEL + 2.0 * MARGIN) * scene.receivers.len().max(1) as f64;
    let width = PANEL + 2.0 * MARGIN + 200.0;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    for (ri, rec) in scene.receivers.iter().enumerate() {
        let pts: Vec<[f64; 2]> = rec.polygon.iter().map(f2).collect();
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for p in &pts {
            x0 = x0.min(p[0]);
            y0 = y0.min(p[1]);
            x1 = x1.max(p[0]);
            y1 = y1.max(p[1]);
        }
        let span = (x1 - x0).max(y1 - y0).max(f64::MIN_POSITIVE);
        let oy = ri as f64 * (PANEL + 2.0 * MARGIN) + MARGIN;
        let map = |p: &[f64; 2]| -> (f64, f64) {
            (
                MARGIN + (p[0] - x0) / span * PANEL,
                oy + PANEL - (p[1] - y0) / span * PANEL,
            )
        };
        let path = |poly: &[[f64; 2]]| -> String {
            poly.iter()
                .map(|p| {
                    let (x, y) = map(p);
                    format!("{x:.3},{y:.3}")
                })
                .collect::<Vec<_>>()
                .join(" ")
        };
        let _ = writeln!(
            s,
            r##"<g><title>receiver {}</title><polygon points="{}" fill="#fbf6e4" stroke="#333" stroke-width="1.5"/>"##,
            xml_escape(&rec.name),
            path(&pts)
        );
        let _ = writeln!(
            s,
            r#"<text x="{MARGIN}" y="{}">receiver: {}</text>"#,
            oy - 6.0,
            xml_escape(&rec.name)
        );
        let mut legend_y = oy + 16.0;
        for p in pairs.iter().filter(|p| p.receiver == ri) {
            let name = xml_escape(&scene.occluders[p.occluder].name);
            let pen: Vec<[f64; 2]> = p.penumbra_chart.iter().map(f2).collect();
            let umb: Vec<[f64; 2]> = p.umbra_chart.iter().map(f2).collect();
            if !pen.is_empty() {
                let _ = writeln!(
                    s,
                    r##"<polygon points="{}" fill="#8a94a6" fill-opacity="0.45" stroke="#4a5568" stroke-width="1"><title>penumbra of {name}</title></polygon>"##,
                    path(&pen)
                );
            }
            if !umb.is_empty() {
                let _ = writeln!(
                    s,
                    r##"<polygon points="{}" fill="#1a202c" fill-opacity="0.8" stroke="#000" stroke-width="1"><title>umbra of {name}</title></polygon>"##,
                    path(&umb)
                );
            }
            let _ = writeln!(
                s,
                r#"<text x="{}" y="{legend_y}">{name}: {}</text>"#,
                PANEL + 2.0 * MARGIN,
                p.case.as_str()
            );
            legend_y += 16.0;
        }
        let _ = writeln!(s, "</g>");
    }
    let _ = writeln!(s, "</svg>");
    s
}

fn f2<N: Scalar>(p: &Point2<N>) -> [f64; 2] {
    [p.x.to_f64(), p.y.to_f64()]
}
