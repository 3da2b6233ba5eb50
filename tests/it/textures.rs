//! Albedo textures on texture coordinates (model::UvTexture, glsl/scene/texture.glsl): a
//! uniform texture renders as the same RGB albedo without one (Lambertian and plastic, so both
//! the Lambertian-only and the general solve), and a texture shows each colour block at its
//! centre, the right way up, as ρ(texel) E cos θ / π.
use crate::common;
use glint::scene::RenderMode;
use std::path::{Path, PathBuf};

/// An 8-bit RGB PNG of `w` × `h` texels (row-major, top row first) in `dir`.
fn write_rgb_png(dir: &Path, name: &str, w: u32, h: u32, texels: &[[u8; 3]]) -> PathBuf {
    let path = dir.join(name);
    let file = std::fs::File::create(&path).unwrap();
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let bytes: Vec<u8> = texels.iter().flatten().copied().collect();
    enc.write_header().unwrap().write_image_data(&bytes).unwrap();
    path
}

/// A 2 × 2 floor (y = 0) filling a 32² view from above (image right = +x = +u, image up = −z =
/// +v), lit by a D65 distant light of irradiance 2 at 30° from the normal.
fn floor(material: &str) -> String {
    format!(
        r#"
        [camera]
        position = [0, 2, 0]
        up = [0, 0, -1]
        look_at = [0, 0, 0]
        fov = 53.13010235
        resolution = [32, 32]
        [[material]]
        name = "floor"
        {material}
        [[shape]]
        type = "quad"
        size = [2.0, 2.0]
        material = "floor"
        transform = {{ rotate = [-90, 0, 0] }}
        [[light]]
        type = "distant"
        direction = [0.5, -0.8660254, 0.0]
        irradiance = 2.0
        "#
    )
}

/// sRGB-decoded value of an 8-bit channel (the loader's PNG decoding).
fn decode(c: u8) -> f32 {
    let c = c as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

#[test]
fn uniform_texture_renders_as_the_same_rgb_albedo() {
    let dir = common::TempDir::new("uniform-texture");
    let c = [204u8, 77, 26];
    let png = write_rgb_png(&dir, "c.png", 2, 2, &[c; 4]);
    let rgb = c.map(decode);
    for kind in ["lambertian", "plastic"] {
        let textured = floor(&format!(
            "type = \"{kind}\"\nalbedo = 1.0\nalbedo_texture = {{ path = \"{}\" }}",
            png.display()
        ));
        let plain = floor(&format!(
            "type = \"{kind}\"\nalbedo = {{ rgb = [{}, {}, {}] }}",
            rgb[0], rgb[1], rgb[2]
        ));
        let a = common::mean_xyz(&common::render_text(&textured, RenderMode::SampleSolve, 8, 3, 9));
        let b = common::mean_xyz(&common::render_text(&plain, RenderMode::SampleSolve, 8, 3, 9));
        common::assert_means_agree(a, b, 1e-4, 0.005, &format!("{kind}: textured vs rgb albedo"));
    }
    common::assert_no_validation_errors();
}

#[test]
fn texels_show_at_their_centres_the_right_way_up() {
    let dir = common::TempDir::new("texel-centres");
    // Top half (v > ½): white, red; bottom half: dark grey, blue; each a 2 × 2 block of a 4 × 4
    // image, so that the bilinear value is the block's colour around the block's centre.
    let texels = [[230u8, 230, 230], [200, 20, 20], [40, 40, 40], [20, 40, 200]];
    let image: Vec<[u8; 3]> = (0..16).map(|i| texels[(i / 8) * 2 + (i % 4) / 2]).collect();
    let png = write_rgb_png(&dir, "quad.png", 4, 4, &image);
    let s = common::scene(&floor(&format!(
        "type = \"lambertian\"\nalbedo = 1.0\nalbedo_texture = {{ path = \"{}\" }}",
        png.display()
    )));
    let r = common::render_scene(common::context(), &s, 64, 2, 3);
    assert_eq!(r.dropped_samples, 0);
    // Y of ρ(λ) under D65 relative to D65's, × E cos θ / π.
    let d65 = glint::spectral::named("D65").unwrap();
    let y_d65 = glint::spectral::spectrum_to_xyz(&d65)[1];
    let e_cos_over_pi = 2.0 * 30f64.to_radians().cos() / std::f64::consts::PI;
    // Block centres at uv = (¼ or ¾, ¾ or ¼): pixels 8 and 24 of 32 (image up = +v).
    for (i, (px, py)) in [(8usize, 8usize), (24, 8), (8, 24), (24, 24)].into_iter().enumerate() {
        let rho = glint::spectral::rgb_to_spectrum(texels[i].map(decode));
        let lit: Vec<f32> = rho.0.iter().zip(&d65.0).map(|(a, b)| a * b).collect();
        let want = glint::spectral::spectrum_to_xyz(&glint::scene::SampledSpectrum(lit))[1] / y_d65 * e_cos_over_pi;
        // The 2 × 2 pixels around the centre (inside the block's flat middle): 256 samples with
        // the wavelength noise of a coloured albedo.
        let got: f64 = [(px - 1, py - 1), (px, py - 1), (px - 1, py), (px, py)]
            .iter()
            .map(|&(x, y)| r.xyz[y * 32 + x][1] as f64)
            .sum::<f64>()
            / 4.0;
        assert!(
            (got - want).abs() <= 0.04 * want,
            "block {i} at pixel ({px}, {py}): Y {got} vs ρ E cos θ / π = {want}"
        );
    }
    common::assert_no_validation_errors();
}
