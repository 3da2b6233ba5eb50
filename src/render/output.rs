//! Writing a render: the EXR (linear sRGB plus metadata) and the PNG preview beside it.

use super::RenderResult;
use crate::film::{self, ExrLayer};
use std::path::{Path, PathBuf};

/// The PNG preview path for an EXR path (`out.exr` → `out.png`).
pub fn preview_path(exr: &Path) -> PathBuf {
    exr.with_extension("png")
}

/// Most bytes `write` needs for a `width` × `height` image: the EXR's float channels
/// uncompressed (RGB, XYZ, sample count, XYZ sums, Stokes S0..S3 and their sums) and the PNG's 8-bit RGB, plus 64 KiB of
/// headers. ZIP-compressed noise is rarely much smaller, so this is what is checked for.
pub fn bytes_needed(width: u32, height: u32, stokes: bool, aov: bool) -> u64 {
    // With AOVs: their layers, their sums and the denoised R, G, B.
    let aov_channels = film::aov::CHANNELS + film::aov::SUM_CHANNELS.len() + 3;
    let channels = 3 + 3 + 1 + 3 + if stokes { 8 } else { 0 } + if aov { aov_channels as u64 } else { 0 };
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
        // What `glint merge` checks: the sample range of the complete passes, whether an
        // interrupted pass added samples past it (per pixel: samples.count), the scene's
        // content hash and the settings every sample depends on.
        ("glint.samples_first".into(), r.first_sample.to_string()),
        (
            "glint.samples_end".into(),
            (r.first_sample as u64 + r.passes as u64).to_string(),
        ),
        (
            "glint.sample_ranges".into(),
            format!("{}..{}", r.first_sample, r.first_sample as u64 + r.passes as u64),
        ),
        (
            "glint.partial_pass".into(),
            r.samples.iter().any(|&n| n > r.passes).to_string(),
        ),
        ("glint.scene_hash".into(), format!("{:016x}", r.scene_hash)),
        ("glint.options".into(), r.sample_key.clone()),
        ("glint.version".into(), env!("CARGO_PKG_VERSION").into()),
        ("software".into(), format!("glint {}", env!("CARGO_PKG_VERSION"))),
    ]
}

/// Writes `exr` and its PNG preview.
pub fn write(r: &RenderResult, exr: &Path, scene: &Path) -> Result<(), String> {
    write_with(r, exr, scene, &[], None)
}

/// `write`, with `extra` metadata replacing (or adding to) the entries of `metadata`, and a
/// denoised linear sRGB image (docs/denoising.md) as the `denoised` layer and the PNG preview.
pub fn write_with(
    r: &RenderResult,
    exr: &Path,
    scene: &Path,
    extra: &[(String, String)],
    denoised: Option<&[[f32; 3]]>,
) -> Result<(), String> {
    let mut meta = metadata(r, scene);
    for (k, v) in extra {
        match meta.iter_mut().find(|(mk, _)| mk == k) {
            Some(entry) => entry.1 = v.clone(),
            None => meta.push((k.clone(), v.clone())),
        }
    }
    let rgb = r.linear_srgb();
    let (w, h) = (r.width as usize, r.height as usize);
    let mut layers = vec![ExrLayer::rgb(&rgb)];
    layers.push(ExrLayer::triples(Some("xyz"), ["X", "Y", "Z"], &r.xyz));
    // Samples accumulated per pixel: 0 marks a pixel never sampled (an interrupted first
    // pass), which the image alone cannot tell from black.
    layers.push(ExrLayer {
        name: Some("samples".into()),
        channels: vec![("count".into(), r.samples.iter().map(|&n| n as f32).collect())],
    });
    // The film's own sums, so that partial renders merge without re-rounding the means.
    layers.push(ExrLayer::triples(Some("xyz_sum"), ["X", "Y", "Z"], &r.xyz_sum));
    if let Some(st) = &r.stokes {
        layers.push(ExrLayer {
            name: Some("stokes".into()),
            channels: (0..4)
                .map(|i| (format!("S{i}"), st.iter().map(|p| p[i]).collect()))
                .collect(),
        });
    }
    if let Some(st) = &r.stokes_sum {
        layers.push(ExrLayer {
            name: Some("stokes_sum".into()),
            channels: (0..4)
                .map(|i| (format!("S{i}"), st.iter().map(|p| p[i]).collect()))
                .collect(),
        });
    }
    if let (Some(sums), Some(aovs)) = (&r.aov_sum, r.aovs()) {
        layers.extend(film::aov::exr_layers(&aovs, sums));
    }
    if let Some(d) = denoised {
        layers.push(ExrLayer::triples(Some("denoised"), ["R", "G", "B"], d));
    }
    film::write_exr(exr, w, h, &layers, &meta)?;
    film::write_png_preview(&preview_path(exr), w, h, denoised.unwrap_or(&rgb), 0.0)
}
