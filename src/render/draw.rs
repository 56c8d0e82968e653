//! Vector overlays on images: clipped lines, hidden-line drawing of 3D loops
//! against a rasterized [`Frame`], a tiny bitmap font and a colour bar.
//!
//! Lines ([`draw_line`]) are clipped to the image rectangle `[0, w] × [0, h]`
//! by Liang–Barsky before any stepping, so the work is bounded by the image
//! size whatever the input; non-finite endpoints draw nothing; a segment whose
//! difference overflows is split at its midpoint first. The clipped segment
//! is stepped with a DDA of `⌈max(|dx|, |dy|)⌉` steps, plotting the pixel
//! containing each sample (pixel `(x, y)` covers `[x, x+1) × [y, y+1)`).
//!
//! 3D loops ([`draw_polyline_3d`]) are clipped against a near plane in front
//! of the eye before projection, and each plotted pixel can be restricted to
//! those where the frame's visible polygon has a given id (hidden lines).
//!
//! The font is a hand-made 3×5 bitmap for `0-9 . - + e` (and space), scaled
//! by an integer factor; other characters advance without drawing.

use super::camera::Camera;
use super::colour::false_colour;
use super::image::Image;
use super::raster::Frame;
use glam::{DVec2, DVec3};

/// Liang–Barsky clip of segment `a b` to `[0, w] × [0, h]`.
fn clip(a: DVec2, b: DVec2, w: f64, h: f64) -> Option<(DVec2, DVec2)> {
    let d = b - a;
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (p, q) in [(-d.x, a.x), (d.x, w - a.x), (-d.y, a.y), (d.y, h - a.y)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then(|| (a + d * t0, a + d * t1))
}

/// Draws segment `a b` where `keep(x, y)` holds (see the module docs).
pub(crate) fn draw_line_if(
    img: &mut Image,
    a: DVec2,
    b: DVec2,
    colour: [u8; 3],
    keep: &dyn Fn(u32, u32) -> bool,
) {
    if !a.is_finite() || !b.is_finite() {
        return;
    }
    if !(b - a).is_finite() {
        let m = a * 0.5 + b * 0.5;
        draw_line_if(img, a, m, colour, keep);
        draw_line_if(img, m, b, colour, keep);
        return;
    }
    let (w, h) = (img.width as f64, img.height as f64);
    let Some((p, q)) = clip(a, b, w, h) else {
        return;
    };
    let d = q - p;
    let n = d.x.abs().max(d.y.abs()).ceil().max(1.0) as usize;
    for i in 0..=n {
        let s = p + d * (i as f64 / n as f64);
        let (x, y) = (s.x.floor(), s.y.floor());
        if x >= 0.0 && y >= 0.0 && x < w && y < h {
            let (x, y) = (x as u32, y as u32);
            if keep(x, y) {
                img.set(x, y, colour);
            }
        }
    }
}

/// Draws the segment from `a` to `b` (continuous pixel coordinates), clipped
/// to the image. Never panics; non-finite endpoints draw nothing.
pub fn draw_line(img: &mut Image, a: DVec2, b: DVec2, colour: [u8; 3]) {
    draw_line_if(img, a, b, colour, &|_, _| true);
}

/// Draws the projection of the 3D polyline `loop3` (closed back to its first
/// vertex when `closed`). Segments are clipped to the part in front of the
/// eye. With `visible_id = Some(id)` a pixel is drawn only where `frame` has
/// a hit with that id, so a loop lying on a receiver is hidden where another
/// polygon is in front of it; with `None` it is drawn everywhere. `frame`
/// should come from `camera` (pixels outside it count as not visible).
pub fn draw_polyline_3d(
    img: &mut Image,
    frame: &Frame,
    camera: &Camera,
    loop3: &[DVec3],
    closed: bool,
    visible_id: Option<usize>,
    colour: [u8; 3],
) {
    if loop3.len() < 2 || camera.validate().is_err() {
        if loop3.len() == 1 {
            if let Some(p) = camera.project(loop3[0]) {
                draw_line_if(img, p, p, colour, &|x, y| visible(frame, visible_id, x, y));
            }
        }
        return;
    }
    let b = camera.basis();
    let segments = if closed { loop3.len() } else { loop3.len() - 1 };
    for i in 0..segments {
        let (mut p, mut q) = (loop3[i], loop3[(i + 1) % loop3.len()]);
        if !p.is_finite() || !q.is_finite() {
            continue;
        }
        let zp = (p - camera.eye).dot(b.f);
        let zq = (q - camera.eye).dot(b.f);
        let near = 1e-9 * (p - camera.eye).length().max((q - camera.eye).length());
        if zp <= near && zq <= near {
            continue;
        }
        if zp <= near {
            p += (q - p) * ((near - zp) / (zq - zp));
        } else if zq <= near {
            q = p + (q - p) * ((near - zp) / (zq - zp));
        }
        let (Some(a), Some(c)) = (camera.project_with(&b, p), camera.project_with(&b, q)) else {
            continue;
        };
        draw_line_if(img, a, c, colour, &|x, y| visible(frame, visible_id, x, y));
    }
}

fn visible(frame: &Frame, id: Option<usize>, x: u32, y: u32) -> bool {
    match id {
        None => true,
        Some(id) => frame.get(x, y).is_some_and(|h| h.id == id),
    }
}

/// 3×5 glyph rows (bit 2 = left column) for `ch`, `None` if not in the font.
fn glyph(ch: char) -> Option<[u8; 5]> {
    Some(match ch {
        '0' => [0b111, 0b101, 0b101, 0b101, 0b111],
        '1' => [0b010, 0b110, 0b010, 0b010, 0b111],
        '2' => [0b111, 0b001, 0b111, 0b100, 0b111],
        '3' => [0b111, 0b001, 0b011, 0b001, 0b111],
        '4' => [0b101, 0b101, 0b111, 0b001, 0b001],
        '5' => [0b111, 0b100, 0b111, 0b001, 0b111],
        '6' => [0b111, 0b100, 0b111, 0b101, 0b111],
        '7' => [0b111, 0b001, 0b001, 0b010, 0b010],
        '8' => [0b111, 0b101, 0b111, 0b101, 0b111],
        '9' => [0b111, 0b101, 0b111, 0b001, 0b111],
        '.' => [0b000, 0b000, 0b000, 0b000, 0b010],
        '-' => [0b000, 0b000, 0b111, 0b000, 0b000],
        '+' => [0b000, 0b010, 0b111, 0b010, 0b000],
        'e' => [0b000, 0b111, 0b111, 0b100, 0b011],
        ' ' => [0; 5],
        _ => return None,
    })
}

/// Width in pixels of `text` drawn by [`draw_text`] at `scale`.
pub fn text_width(text: &str, scale: u32) -> u32 {
    (text.chars().count() as u32 * 4).saturating_sub(1) * scale.max(1)
}

/// Draws `text` with the built-in 3×5 font, top-left corner at `(x, y)`,
/// each font pixel a `scale × scale` block; characters advance 4 font
/// pixels. Clipped to the image.
pub fn draw_text(img: &mut Image, x: i64, y: i64, text: &str, scale: u32, colour: [u8; 3]) {
    let s = scale.max(1) as i64;
    for (k, ch) in text.chars().enumerate() {
        let Some(rows) = glyph(ch) else { continue };
        let gx = x + k as i64 * 4 * s;
        for (r, bits) in rows.iter().enumerate() {
            for c in 0..3 {
                if bits & (0b100 >> c) != 0 {
                    img.fill_rect(gx + c * s, y + r as i64 * s, s, s, colour);
                }
            }
        }
    }
}

/// A short label for tick value `v` using only the font's characters:
/// three significant digits, exponent form outside `[0.01, 10000)`.
pub fn format_tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        return "-".into();
    }
    let a = v.abs();
    if !(1e-2..1e4).contains(&a) {
        return format!("{v:.2e}");
    }
    let prec = (2 - a.log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.prec$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Draws a vertical colour bar in `[x, x + w) × [y, y + h)`: false colour of
/// `max` at the top down to `min` at the bottom, a dark frame, and five tick
/// marks with labels (on white backing boxes) to the right of the bar.
pub fn colour_bar(img: &mut Image, x: u32, y: u32, w: u32, h: u32, min: f64, max: f64) {
    if w == 0 || h == 0 {
        return;
    }
    let (x, y, w, h) = (x as i64, y as i64, w as i64, h as i64);
    for r in 0..h {
        let t = if h > 1 {
            1.0 - r as f64 / (h - 1) as f64
        } else {
            1.0
        };
        img.fill_rect(x, y + r, w, 1, false_colour(t));
    }
    let dark = [40, 40, 40];
    img.fill_rect(x - 1, y - 1, w + 2, 1, dark);
    img.fill_rect(x - 1, y + h, w + 2, 1, dark);
    img.fill_rect(x - 1, y - 1, 1, h + 2, dark);
    img.fill_rect(x + w, y - 1, 1, h + 2, dark);
    let scale = (h / 120).clamp(1, 4) as u32;
    let s = scale as i64;
    for k in 0..5 {
        let f = k as f64 / 4.0;
        let v = min + (max - min) * f;
        let ty = y + ((1.0 - f) * (h - 1) as f64).round() as i64;
        img.fill_rect(x + w + 1, ty, 3 * s, 1, dark);
        let label = format_tick(v);
        let lx = x + w + 2 + 4 * s;
        let ly = ty - 2 * s;
        img.fill_rect(
            lx - 1,
            ly - 1,
            text_width(&label, scale) as i64 + 2,
            5 * s + 2,
            [255, 255, 255],
        );
        draw_text(img, lx, ly, &label, scale, dark);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Silent;
    use crate::render::raster::{rasterize, Polygon3};

    fn count(img: &Image, c: [u8; 3]) -> usize {
        img.rgb.iter().filter(|p| **p == c).count()
    }

    #[test]
    fn lines_are_clipped_and_never_panic() {
        let mut img = Image::new(20, 10, [0; 3]);
        let red = [255, 0, 0];
        draw_line(&mut img, DVec2::new(0.5, 0.5), DVec2::new(19.5, 0.5), red);
        assert_eq!(count(&img, red), 20);
        draw_line(
            &mut img,
            DVec2::new(-100.0, 5.5),
            DVec2::new(100.0, 5.5),
            red,
        );
        assert_eq!(count(&img, red), 40);
        let bad = [
            (f64::NAN, 0.0),
            (f64::INFINITY, 1.0),
            (f64::NEG_INFINITY, f64::INFINITY),
            (1e308, -1e308),
            (-f64::MAX, f64::MAX),
            (1e-320, 3.0),
            (5.0, 5.0),
        ];
        for &(a, b) in &bad {
            for &(c, d) in &bad {
                draw_line(&mut img, DVec2::new(a, b), DVec2::new(c, d), [1, 2, 3]);
                draw_line(&mut img, DVec2::new(a, 3.0), DVec2::new(7.0, d), [1, 2, 3]);
            }
        }
        // The huge diagonal through the image did draw something.
        let mut img2 = Image::new(20, 10, [0; 3]);
        draw_line(
            &mut img2,
            DVec2::new(-f64::MAX, -f64::MAX),
            DVec2::new(f64::MAX, f64::MAX),
            red,
        );
        assert!(count(&img2, red) >= 9);
        // Outside entirely: nothing.
        let mut img3 = Image::new(20, 10, [0; 3]);
        draw_line(
            &mut img3,
            DVec2::new(-5.0, -5.0),
            DVec2::new(30.0, -1.0),
            red,
        );
        assert_eq!(count(&img3, red), 0);
    }

    #[test]
    fn polyline_hidden_behind_occluder() {
        let cam = Camera {
            eye: DVec3::new(0.0, 0.0, 10.0),
            target: DVec3::ZERO,
            up: DVec3::Y,
            fov_y_degrees: 30.0,
            width: 80,
            height: 80,
        };
        let sq = |z: f64, half: f64, id: usize| Polygon3 {
            vertices: vec![
                DVec3::new(-half, -half, z),
                DVec3::new(half, -half, z),
                DVec3::new(half, half, z),
                DVec3::new(-half, half, z),
            ],
            id,
        };
        let receiver = sq(0.0, 2.0, 0);
        let occluder = sq(3.0, 0.4, 1);
        let frame = rasterize(&cam, &[receiver, occluder], &Silent);
        let line = [DVec3::new(-1.5, 0.0, 0.0), DVec3::new(1.5, 0.0, 0.0)];
        let green = [0, 255, 0];
        let mut all = Image::new(80, 80, [0; 3]);
        draw_polyline_3d(&mut all, &frame, &cam, &line, false, None, green);
        let mut vis = Image::new(80, 80, [0; 3]);
        draw_polyline_3d(&mut vis, &frame, &cam, &line, false, Some(0), green);
        let (na, nv) = (count(&all, green), count(&vis, green));
        assert!(na > 20 && nv > 10 && nv < na, "{na} {nv}");
        // The centre of the line is behind the occluder.
        assert!(vis.get(40, 40) != Some(green) && all.get(40, 40) == Some(green));
        // Lines through and behind the eye do not panic.
        let through = [
            DVec3::new(0.0, 0.0, 20.0),
            DVec3::new(0.5, 0.2, -5.0),
            DVec3::new(0.0, 1.0, 11.0),
        ];
        draw_polyline_3d(&mut all, &frame, &cam, &through, true, Some(0), green);
        draw_polyline_3d(
            &mut all,
            &frame,
            &cam,
            &[DVec3::splat(f64::NAN), DVec3::ZERO],
            true,
            None,
            green,
        );
    }

    #[test]
    fn ticks_and_font() {
        for (v, s) in [
            (0.0, "0"),
            (1.0, "1"),
            (0.5, "0.5"),
            (123.456, "123"),
            (-2.25, "-2.25"),
            (12345.0, "1.23e4"),
            (0.001, "1.00e-3"),
        ] {
            assert_eq!(format_tick(v), s);
        }
        for v in [1e-300, -7e200, 3.3, 0.0123, f64::NAN] {
            assert!(format_tick(v).chars().all(|c| glyph(c).is_some()), "{v}");
        }
        let mut img = Image::new(100, 200, [255; 3]);
        colour_bar(&mut img, 10, 10, 20, 180, 0.0, 2.5);
        assert_eq!(img.get(20, 10), Some(false_colour(1.0)));
        assert_eq!(img.get(20, 189), Some(false_colour(0.0)));
        // Labels drew dark pixels right of the bar.
        assert!((35..100).any(|x| (0..200).any(|y| img.get(x, y) == Some([40, 40, 40]))));
        colour_bar(&mut img, 90, 190, 50, 50, f64::NAN, f64::INFINITY);
    }
}
