//! Grayscale textures for material parameters (the Δn map of a birefringent slab, docs/PHYSICS.md
//! §6.7): PNG (8 or 16 bits; values = integer / maximum, no sRGB decoding) or EXR (the mean
//! of R, G, B, as stored). RGB(A) PNGs use the mean of R, G, B; alpha is ignored.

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

fn read_png(path: &Path) -> Result<(usize, usize, Vec<f32>), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: cannot read PNG: {e}", path.display());
    let file = std::fs::File::open(path).map_err(|e| err(&e))?;
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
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
    let colour = channels.min(3);
    let sample = |row: usize, i: usize| -> f32 {
        let o = row * info.line_size + i * bytes;
        if sixteen {
            u16::from_be_bytes([buf[o], buf[o + 1]]) as f32 / 65535.0
        } else {
            buf[o] as f32 / 255.0
        }
    };
    let mut texels = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let c = if colour == 1 { 1 } else { 3 };
            let v: f32 = (0..c).map(|k| sample(y, x * channels + k)).sum::<f32>() / c as f32;
            texels.push(v);
        }
    }
    Ok((w, h, texels))
}
