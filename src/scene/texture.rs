//! Image textures. Grayscale ones for material parameters (the Δn map of a birefringent slab,
//! docs/PHYSICS.md §6.7): PNG (8 or 16 bits; values = integer / maximum, no sRGB decoding) or
//! EXR (the mean of R, G, B, as stored); RGB(A) PNGs use the mean of R, G, B. Colour ones for
//! albedos ([`read_rgb_texture`]): linear sRGB, from a PNG decoded with the sRGB transfer curve
//! (unless `srgb = false`) or an EXR as stored. Alpha is ignored.

use std::path::Path;

/// Largest texture accepted (texels): it is packed into the float table buffer.
pub const MAX_TEXELS: usize = 1 << 22;

/// Reads `path` as `(width, height, texels)`, row-major, top row first.
pub fn read_gray_texture(path: &Path) -> Result<(u32, u32, Vec<f32>), String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    let (w, h, texels) = match ext.as_deref() {
        Some("png") => read_png(path)?,
        Some("exr") => {
            let (w, h, rgb) = crate::film::read_exr_rgb(path)?;
            (w, h, rgb.iter().map(|p| (p[0] + p[1] + p[2]) / 3.0).collect())
        }
        _ => return Err(format!("{}: a texture must be a .png or .exr file", path.display())),
    };
    if w == 0 || h == 0 || w * h > MAX_TEXELS {
        return Err(format!(
            "{}: texture size {w}x{h} must be non-empty and at most {MAX_TEXELS} texels",
            path.display()
        ));
    }
    if let Some(x) = texels.iter().find(|x| !x.is_finite()) {
        return Err(format!("{}: texture values must be finite, found {x}", path.display()));
    }
    Ok((w as u32, h as u32, texels))
}

/// Reads `path` as `(width, height, linear sRGB texels)`, row-major, top row first. PNG values
/// are integer / maximum, then decoded with the sRGB curve when `srgb` (a grey PNG gives equal
/// R, G, B); EXR values are used as stored, and `srgb` must not be set for them.
pub fn read_rgb_texture(path: &Path, srgb: Option<bool>) -> Result<(u32, u32, Vec<[f32; 3]>), String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    let (w, h, texels) = match ext.as_deref() {
        Some("png") => {
            let (w, h, rgb) = read_png_rgb(path)?;
            let decode = srgb.unwrap_or(true);
            let eotf = |c: f32| if decode { srgb_eotf(c) } else { c };
            (w, h, rgb.into_iter().map(|p| p.map(eotf)).collect::<Vec<_>>())
        }
        Some("exr") => {
            if srgb == Some(true) {
                return Err(format!(
                    "{}: an EXR texture holds linear values: `srgb = true` applies to PNG files only",
                    path.display()
                ));
            }
            crate::film::read_exr_rgb(path)?
        }
        _ => return Err(format!("{}: a texture must be a .png or .exr file", path.display())),
    };
    if w == 0 || h == 0 || w * h > MAX_TEXELS {
        return Err(format!(
            "{}: texture size {w}x{h} must be non-empty and at most {MAX_TEXELS} texels",
            path.display()
        ));
    }
    if let Some(x) = texels.iter().flatten().find(|x| !x.is_finite() || **x < 0.0) {
        return Err(format!(
            "{}: texture values must be finite and non-negative, found {x}",
            path.display()
        ));
    }
    Ok((w as u32, h as u32, texels))
}

/// Decodes the PNG `bytes` (named `what` in errors) as linear sRGB: sRGB-decoded unless `srgb`
/// is false (embedded images of imported scenes).
pub fn decode_png_rgb(bytes: &[u8], what: &str, srgb: bool) -> Result<(u32, u32, Vec<[f32; 3]>), String> {
    let (w, h, channels, values) = png_values(std::io::Cursor::new(bytes), what)?;
    if w == 0 || h == 0 || w * h > MAX_TEXELS {
        return Err(format!(
            "{what}: texture size {w}x{h} must be non-empty and at most {MAX_TEXELS} texels"
        ));
    }
    let rgb = rgb_of(w, h, channels, &values)
        .into_iter()
        .map(|p| if srgb { p.map(srgb_eotf) } else { p })
        .collect();
    Ok((w as u32, h as u32, rgb))
}

/// An sRGB-encoded texel value decoded to linear (film::srgb_to_linear).
fn srgb_eotf(c: f32) -> f32 {
    crate::film::srgb_to_linear(c as f64) as f32
}

fn rgb_of(w: usize, h: usize, channels: usize, values: &[f32]) -> Vec<[f32; 3]> {
    (0..w * h)
        .map(|i| {
            let px = &values[i * channels..];
            if channels < 3 {
                [px[0]; 3]
            } else {
                [px[0], px[1], px[2]]
            }
        })
        .collect()
}

/// A PNG's R, G, B (grey repeated) as integer / maximum.
fn read_png_rgb(path: &Path) -> Result<(usize, usize, Vec<[f32; 3]>), String> {
    let (w, h, channels, values) = read_png_values(path)?;
    Ok((w, h, rgb_of(w, h, channels, &values)))
}

/// A PNG file's samples as integer / maximum: (width, height, channels, row-major values).
fn read_png_values(path: &Path) -> Result<(usize, usize, usize, Vec<f32>), String> {
    let what = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|e| format!("{what}: cannot read PNG: {e}"))?;
    png_values(std::io::BufReader::new(file), &what)
}

/// A PNG stream's samples as integer / maximum.
fn png_values<R: std::io::BufRead + std::io::Seek>(
    input: R,
    what: &str,
) -> Result<(usize, usize, usize, Vec<f32>), String> {
    let err = |e: &dyn std::fmt::Display| format!("{what}: cannot read PNG: {e}");
    let mut decoder = png::Decoder::new(input);
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().map_err(|e| err(&e))?;
    let size = reader.output_buffer_size().ok_or_else(|| err(&"image too large"))?;
    if size > 16 * MAX_TEXELS {
        return Err(err(&"image too large"));
    }
    let mut buf = vec![0u8; size];
    let info = reader.next_frame(&mut buf).map_err(|e| err(&e))?;
    let (w, h) = (info.width as usize, info.height as usize);
    let channels = match info.color_type {
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        png::ColorType::Indexed => return Err(err(&"unexpanded palette image")),
    };
    let sixteen = info.bit_depth == png::BitDepth::Sixteen;
    let bytes = if sixteen { 2 } else { 1 };
    let mut values = Vec::with_capacity(w * h * channels);
    for y in 0..h {
        for i in 0..w * channels {
            let o = y * info.line_size + i * bytes;
            values.push(if sixteen {
                u16::from_be_bytes([buf[o], buf[o + 1]]) as f32 / 65535.0
            } else {
                buf[o] as f32 / 255.0
            });
        }
    }
    Ok((w, h, channels, values))
}

fn read_png(path: &Path) -> Result<(usize, usize, Vec<f32>), String> {
    let (w, h, channels, values) = read_png_values(path)?;
    // Grey (with or without alpha): the grey value; RGB(A): the mean of R, G, B.
    let c = if channels < 3 { 1 } else { 3 };
    let texels = (0..w * h)
        .map(|i| values[i * channels..i * channels + c].iter().sum::<f32>() / c as f32)
        .collect();
    Ok((w, h, texels))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn png(path: &Path, w: u32, colour: png::ColorType, bytes: &[u8]) {
        let mut enc = png::Encoder::new(std::io::BufWriter::new(std::fs::File::create(path).unwrap()), w, 1);
        enc.set_color(colour);
        enc.set_depth(png::BitDepth::Eight);
        enc.write_header().unwrap().write_image_data(bytes).unwrap();
    }

    /// Grey + alpha: the grey values (alpha ignored); RGBA: the mean of R, G, B; the colour reader
    /// repeats grey and decodes sRGB unless told not to.
    #[test]
    fn channels_are_read_per_pixel() {
        let d = crate::test_dir::TempDir::new("texture-channels");
        let ga = d.join("ga.png");
        png(&ga, 2, png::ColorType::GrayscaleAlpha, &[51, 255, 204, 0]);
        assert_eq!(read_gray_texture(&ga).unwrap(), (2, 1, vec![0.2, 0.8]));
        let rgba = d.join("rgba.png");
        png(&rgba, 1, png::ColorType::Rgba, &[255, 0, 0, 7]);
        assert_eq!(read_gray_texture(&rgba).unwrap().2, vec![1.0 / 3.0]);
        let (_, _, rgb) = read_rgb_texture(&ga, Some(false)).unwrap();
        assert_eq!(rgb, vec![[0.2; 3], [0.8; 3]]);
        let (_, _, rgb) = read_rgb_texture(&ga, None).unwrap();
        assert!((rgb[0][0] - 0.033105).abs() < 1e-5, "sRGB 0.2 → linear 0.0331: {rgb:?}");
    }
}
