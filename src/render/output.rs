//! Writing a render: the EXR (linear sRGB plus metadata) and the PNG preview beside it.

use super::RenderResult;
use crate::film::{self, ExrLayer};
use std::path::{Path, PathBuf};

/// The PNG preview path for an EXR path (`out.exr` → `out.png`).
pub fn preview_path(exr: &Path) -> PathBuf {
    exr.with_extension("png")
}

/// Most bytes `write` needs for a `width` × `height` image: the EXR's float channels
/// uncompressed (RGB, XYZ, sample count, Stokes S0..S3) and the PNG's 8-bit RGB, plus 64 KiB of
/// headers. ZIP-compressed noise is rarely much smaller, so this is what is checked for.
pub fn bytes_needed(width: u32, height: u32, stokes: bool) -> u64 {
    let channels = 3 + 3 + 1 + if stokes { 4 } else { 0 };
    width as u64 * height as u64 * (channels * 4 + 3) + (64 << 10)
}

/// Metadata stored in the EXR header.
pub fn metadata(r: &RenderResult, scene: &Path) -> Vec<(String, String)> {
    vec![
        ("glint.spp".into(), r.passes.to_string()),
        ("glint.samples".into(), r.total_samples().to_string()),
        ("glint.seed".into(), r.seed.to_string()),
        ("glint.scene".into(), scene.display().to_string()),
        ("glint.device".into(), r.device.clone()),
        ("glint.time_s".into(), format!("{:.3}", r.elapsed.as_secs_f64())),
        ("glint.max_depth".into(), r.max_depth.to_string()),
        ("glint.interrupted".into(), r.interrupted.to_string()),
        ("glint.dropped_samples".into(), r.dropped_samples.to_string()),
        ("glint.version".into(), env!("CARGO_PKG_VERSION").into()),
        ("software".into(), format!("glint {}", env!("CARGO_PKG_VERSION"))),
    ]
}

/// Writes `exr` and its PNG preview.
pub fn write(r: &RenderResult, exr: &Path, scene: &Path) -> Result<(), String> {
    let rgb = r.linear_srgb();
    let (w, h) = (r.width as usize, r.height as usize);
    let mut layers = vec![ExrLayer::rgb(&rgb)];
    layers.push(ExrLayer {
        name: Some("xyz".into()),
        channels: vec![
            ("X".into(), r.xyz.iter().map(|p| p[0]).collect()),
            ("Y".into(), r.xyz.iter().map(|p| p[1]).collect()),
            ("Z".into(), r.xyz.iter().map(|p| p[2]).collect()),
        ],
    });
    // Samples accumulated per pixel: 0 marks a pixel never sampled (an interrupted first
    // pass), which the image alone cannot tell from black.
    layers.push(ExrLayer {
        name: Some("samples".into()),
        channels: vec![("count".into(), r.samples.iter().map(|&n| n as f32).collect())],
    });
    if let Some(st) = &r.stokes {
        layers.push(ExrLayer {
            name: Some("stokes".into()),
            channels: (0..4)
                .map(|i| (format!("S{i}"), st.iter().map(|p| p[i]).collect()))
                .collect(),
        });
    }
    film::write_exr(exr, w, h, &layers, &metadata(r, scene))?;
    film::write_png_preview(&preview_path(exr), w, h, &rgb, 0.0)
}
