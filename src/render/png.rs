//! PNG files of 8-bit RGB images, written and read by the `png` crate.
//!
//! Invariant: [`encode_rgb8`] gives a complete, valid PNG for any
//! `width, height ≥ 1` with `rgb.len() == 3 · width · height`, and
//! [`decode_rgb8`] gives its pixels back unchanged.

/// Encodes an 8-bit RGB image (`rgb` row-major, 3 bytes a pixel) as a PNG.
///
/// # Panics
/// If `rgb.len() != 3 * width * height` or a side is zero.
pub fn encode_rgb8(width: u32, height: u32, rgb: &[u8]) -> Vec<u8> {
    assert!(width > 0 && height > 0, "empty image");
    assert_eq!(
        rgb.len(),
        3 * width as usize * height as usize,
        "pixel buffer size"
    );
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    // Writing to memory cannot fail, and the header and the data size were
    // checked above.
    let mut writer = encoder.write_header().expect("a valid PNG header");
    writer.write_image_data(rgb).expect("a full PNG image");
    writer.finish().expect("a finished PNG stream");
    out
}

/// Decodes a PNG of 8-bit RGB pixels: `(width, height, rgb)`, row-major, 3
/// bytes a pixel. Any other PNG (another colour type or depth, a palette) or
/// a broken file is an error.
pub fn decode_rgb8(bytes: &[u8]) -> Result<(u32, u32, Vec<u8>), String> {
    let decoder = png::Decoder::new(bytes);
    let mut reader = decoder.read_info().map_err(|e| e.to_string())?;
    let mut rgb = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut rgb).map_err(|e| e.to_string())?;
    if (info.color_type, info.bit_depth) != (png::ColorType::Rgb, png::BitDepth::Eight) {
        return Err(format!(
            "not 8-bit RGB: {:?}, {:?}",
            info.color_type, info.bit_depth
        ));
    }
    rgb.truncate(info.buffer_size());
    Ok((info.width, info.height, rgb))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn images_round_trip() {
        for (w, h) in [(1, 1), (3, 2), (17, 5), (300, 200)] {
            let rgb: Vec<u8> = (0..3 * w * h)
                .map(|i| (i * 7 % 251 + (i / 97) % 3) as u8)
                .collect();
            let png = encode_rgb8(w, h, &rgb);
            assert_eq!(&png[..8], &[0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A]);
            assert_eq!(decode_rgb8(&png), Ok((w, h, rgb)));
        }
    }

    #[test]
    fn broken_files_are_errors() {
        let png = encode_rgb8(4, 4, &[9; 48]);
        assert!(decode_rgb8(&png[..png.len() / 2]).is_err());
        assert!(decode_rgb8(b"not a png").is_err());
    }

    #[test]
    #[should_panic(expected = "pixel buffer size")]
    fn a_short_buffer_panics() {
        encode_rgb8(2, 2, &[0; 11]);
    }
}
