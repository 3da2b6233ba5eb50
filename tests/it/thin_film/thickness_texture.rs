//! Film thickness from a texture (`thickness_texture`, docs/PHYSICS.md §6.5 [A]) end to end: a plate
//! whose texture is uniform (factor s) renders as the constant film of thickness s·d, alone and
//! multiplied with thickness noise, and a two-level texture gives the two constant films'
//! colours on the two halves of the plate, for thin_film and coated_rough.
//!
//! A thin film on an opaque substrate reflects through one delta lobe of pmf 1, so the textured
//! and the constant plate follow the same random paths: their images agree pixel by pixel to f32
//! rounding. A coated rough base picks its lobes with pmfs of the packed (unscaled) thicknesses
//! (glsl/bsdf/thin_film_bsdf.glsl: any pmf > 0 is unbiased), so its paths differ: compared by
//! region means within their standard errors.
use crate::common;
use glint::render::RenderResult;
use glint::scene::RenderMode;
use std::path::{Path, PathBuf};

const RES: usize = 24;

fn run(text: &str, mode: RenderMode, spp: u32) -> RenderResult {
    common::render_text(text, mode, spp, 3, 7)
}

/// An 8-bit grayscale `w` × 1 PNG of `texels` in a fresh folder; returns the folder and the path.
fn write_png(name: &str, texels: &[u8]) -> (crate::common::TempDir, PathBuf) {
    let dir = crate::common::TempDir::new(&format!("thickness-texture-{name}"));
    let path = dir.join(name);
    let file = std::fs::File::create(&path).unwrap();
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), texels.len() as u32, 1);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header().unwrap().write_image_data(texels).unwrap();
    (dir, path)
}

/// The texture spans the 2 × 2 plate (x, y ∈ [−1, 1], image top row at y = 1).
fn texture(png: &Path, min: f32, max: f32) -> String {
    format!(
        "thickness_texture = {{ path = \"{}\", origin = [-1.0, 1.0, 0.0], u = [2.0, 0.0, 0.0], v = [0.0, -2.0, 0.0], min = {min}, max = {max} }}",
        png.display()
    )
}

/// A film of thickness `d` nm (thin film: n = 2 on a conductor; coated rough: Cu2O on rough
/// copper) with `extra` fields, as a 2 × 2 plate filling the view (±0.73 at the plate) in a
/// uniform environment.
fn plate(coated: bool, d: f32, extra: &str) -> String {
    let material = if coated {
        format!(
            "type = \"coated_rough\"\nior = \"cu\"\nlayers = [{{ thickness = {d}, ior = \"cu2o\" }}]\n\
             sigma_h = 0.04\npsd = {{ type = \"abc\", b = 5.0, c = 3.0 }}"
        )
    } else {
        format!("type = \"thin_film\"\nlayers = [{{ thickness = {d}, ior = 2.0 }}]\nsubstrate = {{ n = 0.2, k = 3.0 }}")
    };
    format!(
        r#"
        [camera]
        position = [0, 0, 2]
        look_at = [0, 0, 0]
        fov = 40
        resolution = [{RES}, {RES}]
        [[material]]
        name = "film"
        {material}
        {extra}
        [[shape]]
        type = "quad"
        size = [2.0, 2.0]
        material = "film"
        [[light]]
        type = "environment"
        radiance = 1.0
        spectrum = "E"
        "#
    )
}

/// Every pixel of `a` and `b` in the columns `cols` agrees to f32 rounding.
fn assert_pixels_agree(a: &RenderResult, b: &RenderResult, cols: std::ops::Range<usize>, what: &str) {
    let mut worst = 0.0f32;
    for y in 0..RES {
        for x in cols.clone() {
            let (p, q) = (a.xyz[y * RES + x], b.xyz[y * RES + x]);
            for k in 0..3 {
                let d = (p[k] - q[k]).abs() / q[k].abs().max(1e-3);
                worst = worst.max(d);
            }
        }
    }
    eprintln!("  {what}: largest relative pixel difference {worst:.2e}");
    assert!(worst < 2e-5, "{what}: pixels differ by {worst:.2e} (relative)");
}

/// Mean and standard error of XYZ channel `k` over the columns `cols`.
fn column_stats(r: &RenderResult, k: usize, cols: std::ops::Range<usize>) -> (f64, f64) {
    let v: Vec<f64> = (0..RES)
        .flat_map(|y| cols.clone().map(move |x| (y, x)))
        .map(|(y, x)| r.xyz[y * RES + x][k] as f64)
        .collect();
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

/// Region means of `a` and `b` over `cols` agree in X, Y and Z within their errors.
fn assert_means_agree(a: &RenderResult, b: &RenderResult, cols: std::ops::Range<usize>, what: &str) {
    for k in 0..3 {
        let ((ma, sa), (mb, sb)) = (column_stats(a, k, cols.clone()), column_stats(b, k, cols.clone()));
        let tol = 4.5 * sa.hypot(sb) + 2e-3 * mb.abs();
        eprintln!("  {what} XYZ[{k}]: {ma:.5} ± {sa:.5} vs {mb:.5} ± {sb:.5}");
        assert!(
            (ma - mb).abs() < tol,
            "{what} XYZ[{k}]: {ma:.5} ± {sa:.5} vs {mb:.5} ± {sb:.5}"
        );
    }
}

/// Mean chromaticity distance between two images over `cols` (0.005 ≈ just noticeable).
fn chroma_change(a: &RenderResult, b: &RenderResult, cols: std::ops::Range<usize>) -> f64 {
    let xy = |p: [f32; 3]| {
        let s = (p[0] + p[1] + p[2]).max(1e-9) as f64;
        (p[0] as f64 / s, p[1] as f64 / s)
    };
    let mut sum = 0.0;
    for y in 0..RES {
        for x in cols.clone() {
            let (p, q) = (xy(a.xyz[y * RES + x]), xy(b.xyz[y * RES + x]));
            sum += (p.0 - q.0).hypot(p.1 - q.1);
        }
    }
    sum / (RES * cols.len()) as f64
}

#[test]
fn uniform_texture_is_the_constant_film_of_scaled_thickness() {
    // Value 153/255 = 0.6 everywhere, min 0.5, max 2: s = 1.4.
    let (_dir, png) = write_png("uniform.png", &[153; 4]);
    let tex = texture(&png, 0.5, 2.0);
    let s = 0.5f32 + (2.0 - 0.5) * (153.0 / 255.0);
    for (coated, d) in [(false, 250.0f32), (true, 110.0)] {
        // Each mode compiles its own kernels on lavapipe (minutes): the coherent film in
        // sample-solve, its incoherent counterpart in ray-optics; the coated base in sample-solve.
        let modes: &[RenderMode] = if coated {
            &[RenderMode::SampleSolve]
        } else {
            &[RenderMode::SampleSolve, RenderMode::RayOptics]
        };
        for &mode in modes {
            let what = format!("{} {mode:?}", if coated { "coated_rough" } else { "thin_film" });
            let spp = if coated { 64 } else { 4 };
            let textured = run(&plate(coated, d, &tex), mode, spp);
            let scaled = run(&plate(coated, s * d, ""), mode, spp);
            if coated {
                assert_means_agree(&textured, &scaled, 0..RES, &what);
            } else {
                assert_pixels_agree(&textured, &scaled, 0..RES, &what);
            }
            // The test can fail: the unscaled film has another colour (except without
            // interference, where a thicker lossless film changes nothing).
            if mode != RenderMode::RayOptics {
                let plain = run(&plate(coated, d, ""), mode, spp);
                let change = chroma_change(&plain, &scaled, 0..RES);
                eprintln!("  {what}: chromaticity change d → s·d {change:.4}");
                assert!(change > 0.005, "{what}: s·d and d look alike ({change})");
            }
        }
    }
    // With thickness noise the factors multiply: noise × texture at d = noise at s·d.
    let noise = "thickness_noise = { amplitude = 0.4, scale_mm = 300.0, octaves = 3 }";
    let both = run(
        &plate(false, 250.0, &format!("{noise}\n{tex}")),
        RenderMode::SampleSolve,
        4,
    );
    let noise_only = run(&plate(false, s * 250.0, noise), RenderMode::SampleSolve, 4);
    assert_pixels_agree(&both, &noise_only, 0..RES, "thin_film noise × texture");
    let texture_only = run(&plate(false, 250.0, &tex), RenderMode::SampleSolve, 4);
    assert!(
        chroma_change(&both, &texture_only, 0..RES) > 0.005,
        "the noise is not applied with the texture"
    );
    common::assert_no_validation_errors();
}

#[test]
fn two_level_texture_gives_each_half_its_film() {
    // 16 texels, 0 on the left half, 1 on the right: min 0.6, max 1.4. Bilinear blending is
    // confined to |x| < 1/16 at the plate; the view spans ±0.728 over 24 columns (0.061
    // each), so columns 0–9 see only the thin level and 14–23 only the thick one.
    let mut texels = [0u8; 16];
    texels[8..].fill(255);
    let (_dir, png) = write_png("two_level.png", &texels);
    let tex = texture(&png, 0.6, 1.4);
    let (left, right) = (0..10, 14..RES);
    for (coated, d) in [(false, 250.0f32), (true, 110.0)] {
        let what = if coated { "coated_rough" } else { "thin_film" };
        let spp = if coated { 64 } else { 4 };
        let mode = RenderMode::SampleSolve;
        let textured = run(&plate(coated, d, &tex), mode, spp);
        let thin = run(&plate(coated, 0.6 * d, ""), mode, spp);
        let thick = run(&plate(coated, 1.4 * d, ""), mode, spp);
        if coated {
            assert_means_agree(&textured, &thin, left.clone(), &format!("{what} left"));
            assert_means_agree(&textured, &thick, right.clone(), &format!("{what} right"));
        } else {
            assert_pixels_agree(&textured, &thin, left.clone(), &format!("{what} left"));
            assert_pixels_agree(&textured, &thick, right.clone(), &format!("{what} right"));
        }
        let change = chroma_change(&thin, &thick, 0..RES);
        eprintln!("  {what}: chromaticity change between the levels {change:.4}");
        assert!(change > 0.01, "{what}: the two levels look alike ({change})");
    }
    common::assert_no_validation_errors();
}
