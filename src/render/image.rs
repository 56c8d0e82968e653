//! An 8-bit RGB raster image, row-major from the top-left pixel, written as
//! PNG by [`super::png`].
//!
//! Invariant: `rgb.len() == width * height`. [`Image::set`] ignores pixels
//! outside the image, so drawing code may clip lazily.

use super::png::encode_rgb8;
use std::path::Path;

/// An 8-bit RGB image.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height` pixels, row-major from the top left.
    pub rgb: Vec<[u8; 3]>,
}

impl Image {
    /// A `width × height` image filled with `fill`. Zero sides are raised to 1
    /// so every image is encodable.
    pub fn new(width: u32, height: u32, fill: [u8; 3]) -> Image {
        let (width, height) = (width.max(1), height.max(1));
        Image {
            width,
            height,
            rgb: vec![fill; width as usize * height as usize],
        }
    }

    /// Sets pixel `(x, y)`; does nothing outside the image.
    #[inline]
    pub fn set(&mut self, x: u32, y: u32, colour: [u8; 3]) {
        if x < self.width && y < self.height {
            self.rgb[y as usize * self.width as usize + x as usize] = colour;
        }
    }

    /// Sets pixel `(x, y)` given as signed coordinates; does nothing outside.
    #[inline]
    pub fn set_i(&mut self, x: i64, y: i64, colour: [u8; 3]) {
        if x >= 0 && y >= 0 && x < self.width as i64 && y < self.height as i64 {
            self.set(x as u32, y as u32, colour);
        }
    }

    /// Pixel `(x, y)`, `None` outside the image.
    pub fn get(&self, x: u32, y: u32) -> Option<[u8; 3]> {
        (x < self.width && y < self.height)
            .then(|| self.rgb[y as usize * self.width as usize + x as usize])
    }

    /// Fills the rectangle `[x, x + w) × [y, y + h)` (clipped).
    pub fn fill_rect(&mut self, x: i64, y: i64, w: i64, h: i64, colour: [u8; 3]) {
        let x0 = x.max(0);
        let y0 = y.max(0);
        let x1 = x.saturating_add(w).min(self.width as i64);
        let y1 = y.saturating_add(h).min(self.height as i64);
        for yy in y0..y1 {
            for xx in x0..x1 {
                self.set(xx as u32, yy as u32, colour);
            }
        }
    }

    /// The image as a PNG file.
    pub fn encode_png(&self) -> Vec<u8> {
        let bytes: Vec<u8> = self.rgb.iter().flatten().copied().collect();
        encode_rgb8(self.width, self.height, &bytes)
    }

    /// Writes [`Image::encode_png`] to `path`.
    pub fn write_png(&self, path: &Path) -> std::io::Result<()> {
        std::fs::write(path, self.encode_png())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_get_and_png() {
        let mut img = Image::new(5, 4, [1, 2, 3]);
        img.set(4, 3, [9, 9, 9]);
        img.set(5, 0, [0; 3]);
        img.set_i(-1, 2, [0; 3]);
        img.fill_rect(-3, -3, 5, 5, [7, 7, 7]);
        assert_eq!(img.get(4, 3), Some([9, 9, 9]));
        assert_eq!(img.get(1, 1), Some([7, 7, 7]));
        assert_eq!(img.get(2, 2), Some([1, 2, 3]));
        assert_eq!(img.get(5, 0), None);
        let (w, h, rgb) = super::super::png::decode_rgb8(&img.encode_png()).unwrap();
        assert_eq!((w, h), (5, 4));
        assert_eq!(rgb, img.rgb.iter().flatten().copied().collect::<Vec<_>>());
        let dir = std::env::temp_dir().join(format!("penumbra-render-{}.png", std::process::id()));
        img.write_png(&dir).unwrap();
        assert_eq!(std::fs::read(&dir).unwrap(), img.encode_png());
        let _ = std::fs::remove_file(&dir);
        assert_eq!(Image::new(0, 0, [0; 3]).rgb.len(), 1);
    }
}
