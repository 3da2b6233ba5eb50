//! 8-bit sRGB PNG previews of linear sRGB images.
//!
//! Pipeline per pixel: `linear · 2^exposure` → tone map → sRGB OETF → round to 8 bits.
//!
//! Tone map: a plain per-channel clamp to [0, 1]. It is honest (values up to 1 are shown
//! exactly, nothing is compressed or hue-shifted below white) and previews are for looking, not
//! for measurement: the EXR holds the real data. A pixel with any NaN or infinite channel is
//! written black (not a signal colour), so a preview never looks like it has a legitimate
//! feature where the renderer produced garbage; count such pixels from the EXR instead.

use std::path::Path;

use super::atomic::write_atomically;

/// The sRGB opto-electronic transfer function of IEC 61966-2-1 (piecewise: linear segment
/// `12.92·v` up to 0.0031308, then `1.055·v^(1/2.4) − 0.055`). Input clamped to [0, 1]; NaN
/// maps to 0.
pub fn srgb_oetf(linear: f32) -> f32 {
    let v = if linear.is_nan() { 0.0 } else { linear.clamp(0.0, 1.0) };
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// The inverse of [`srgb_oetf`] (IEC 61966-2-1's decoding of an encoded value in [0, 1]):
/// `v/12.92` up to 0.04045, then `((v + 0.055)/1.055)^2.4`.
pub fn srgb_to_linear(encoded: f64) -> f64 {
    if encoded <= 0.04045 {
        encoded / 12.92
    } else {
        ((encoded + 0.055) / 1.055).powf(2.4)
    }
}

/// One preview pixel: exposure scale, clamp tone map, OETF, 8-bit quantisation (round to
/// nearest). Non-finite input (in any channel, or after scaling) gives black.
pub fn preview_pixel(linear_srgb: [f32; 3], scale: f32) -> [u8; 3] {
    let scaled = linear_srgb.map(|c| c * scale);
    if scaled.iter().any(|c| !c.is_finite()) {
        return [0, 0, 0];
    }
    scaled.map(|c| (srgb_oetf(c) * 255.0 + 0.5).floor().clamp(0.0, 255.0) as u8)
}

/// Write an 8-bit RGB PNG (with an sRGB chunk) of `linear_srgb` (row-major, top row first),
/// scaled by `2^exposure`, atomically (temporary file, then rename). Errors carry the path.
pub fn write_png_preview(
    path: &Path,
    width: usize,
    height: usize,
    linear_srgb: &[[f32; 3]],
    exposure: f32,
) -> Result<(), String> {
    let fail = |msg: String| format!("{}: {msg}", path.display());
    if width == 0 || height == 0 || width > u32::MAX as usize || height > u32::MAX as usize {
        return Err(fail(format!("invalid PNG size {width}x{height}")));
    }
    if width.checked_mul(height) != Some(linear_srgb.len()) {
        return Err(fail(format!(
            "{} pixels given for a {width}x{height} PNG",
            linear_srgb.len()
        )));
    }
    if !exposure.is_finite() {
        return Err(fail(format!("exposure {exposure} is not finite")));
    }
    let scale = exposure.exp2();
    let mut bytes = Vec::with_capacity(linear_srgb.len() * 3);
    for p in linear_srgb {
        bytes.extend_from_slice(&preview_pixel(*p, scale));
    }

    write_atomically(path, |w| {
        let mut encoder = ::png::Encoder::new(w, width as u32, height as u32);
        encoder.set_color(::png::ColorType::Rgb);
        encoder.set_depth(::png::BitDepth::Eight);
        encoder.set_source_srgb(::png::SrgbRenderingIntent::Perceptual);
        let mut writer = encoder.write_header().map_err(|e| format!("PNG header: {e}"))?;
        writer.write_image_data(&bytes).map_err(|e| format!("PNG data: {e}"))?;
        writer.finish().map_err(|e| format!("PNG finish: {e}"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oetf_reference_values() {
        assert_eq!(srgb_oetf(0.0), 0.0);
        // End of the linear segment: 12.92 · 0.0031308 = 0.040449936.
        assert!((srgb_oetf(0.003_130_8) - 0.040_449_936).abs() < 1e-7);
        // The power segment meets the linear one there (continuity within 1e-6).
        let above = 1.055 * 0.003_130_8f32.powf(1.0 / 2.4) - 0.055;
        assert!((above - 0.040_449_936).abs() < 1e-6);
        // 1.055 · 0.5^(1/2.4) − 0.055 = 0.735356983...
        assert!((srgb_oetf(0.5) - 0.735_357).abs() < 1e-6);
        assert!((srgb_oetf(1.0) - 1.0).abs() < 1e-6);
        assert_eq!(srgb_oetf(-1.0), 0.0);
        assert_eq!(srgb_oetf(7.0), srgb_oetf(1.0));
        assert_eq!(srgb_oetf(f32::NAN), 0.0);
    }

    #[test]
    fn preview_pixels() {
        assert_eq!(preview_pixel([0.0, 0.5, 1.0], 1.0), [0, 188, 255]); // 0.7354·255 = 187.5 → 188
        assert_eq!(preview_pixel([0.25, 0.25, 0.25], 2.0), [188, 188, 188]); // exposure +1
        assert_eq!(preview_pixel([f32::NAN, 1.0, 1.0], 1.0), [0, 0, 0]);
        assert_eq!(preview_pixel([f32::INFINITY, 1.0, 1.0], 1.0), [0, 0, 0]);
        assert_eq!(preview_pixel([3e38, 0.0, 0.0], 4.0), [0, 0, 0]); // overflows to inf
        assert_eq!(preview_pixel([-1.0, 10.0, 1.0], 1.0), [0, 255, 255]);
    }

    #[test]
    fn png_writes_decodable_file_of_right_size() {
        let (w, h) = (13usize, 7usize);
        let mut pixels: Vec<[f32; 3]> = (0..w * h)
            .map(|i| [(i % w) as f32 / w as f32, (i / w) as f32 / h as f32, 0.5])
            .collect();
        pixels[3] = [f32::NAN, 0.0, 0.0];
        pixels[4] = [f32::INFINITY, f32::NEG_INFINITY, 1.0];
        let dir = crate::test_dir::TempDir::new("png");
        let path = dir.join("preview.png");
        write_png_preview(&path, w, h, &pixels, 0.0).unwrap();

        let decoder = ::png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (w as u32, h as u32));
        assert_eq!(info.color_type, ::png::ColorType::Rgb);
        assert_eq!(info.bit_depth, ::png::BitDepth::Eight);
        let data = &buf[..info.buffer_size()];
        assert_eq!(data.len(), w * h * 3);
        assert_eq!(&data[9..15], &[0, 0, 0, 0, 0, 0]); // pixels 3 and 4 black
        let last = &data[data.len() - 3..];
        assert_eq!(last, &preview_pixel(pixels[w * h - 1], 1.0));

        assert!(write_png_preview(&path, w, h + 1, &pixels, 0.0)
            .unwrap_err()
            .contains("preview.png"));
        assert!(
            write_png_preview(Path::new("/nonexistent-glint/p.png"), w, h, &pixels, 0.0)
                .unwrap_err()
                .contains("/nonexistent-glint/p.png")
        );
        std::fs::remove_file(&path).unwrap();
    }
}
