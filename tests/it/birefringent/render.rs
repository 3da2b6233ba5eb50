//! A stressed plate between crossed polarizers, through the whole renderer in all four modes
//! (docs/PHYSICS.md §6.7). The polarizer is Brewster reflection: unpolarized sunlight reflected by
//! smooth glass at θ_B = atan 1.5 is s-polarized along the image's right axis (tests/it/malus.rs);
//! the birefringent plate faces the camera between the glass and the camera, and the camera's
//! analyzer is crossed (90°). The plate's Δn comes from a grayscale texture, a horizontal ramp,
//! so δ(λ) = 2π d Δn/λ grows across the image, and its optic axis is at θ = 45° from the
//! polarization. Expected: I = I₀ T sin²(2θ) sin²(δ/2) with I₀ = L_sun R_s(θ_B)/2 and the plate's
//! isotropic slab transmittance T = (1 − R)/(1 + R) at normal incidence, integrated over λ with ȳ
//! (the E spectrum), per pixel column (the pattern varies only horizontally; each column's 24
//! pixels give its mean and standard error). The statistic is Pearson's χ² of the 48 column
//! means, with 0.3 % of I₀ added in quadrature to each standard error as the model error of the
//! expectation (the plate's internal round trips, weight R² ≈ 0.2 %, retard by 3δ, 5δ, …, and
//! the s-axis turns slightly across the image); p > 10⁻³ per mode.
use crate::common;
use glint::render::{render, Hooks};
use glint::scene::{RenderMode, SampledSpectrum, SPECTRUM_SAMPLES};
use std::f64::consts::PI;

const W: u32 = 48;
const H: u32 = 24;
/// Vertical; the image spans ±1° horizontally, well inside the 6° sun's reflection.
const FOV_DEG: f64 = 0.5;
/// Camera → plate distance (m), plate thickness (µm), texture ramp scale (Δn at value 1).
const PLATE_DISTANCE: f64 = 2.5;
const THICKNESS_UM: f64 = 1000.0;
const DN_SCALE: f64 = 1.5e-3;
const TEXELS: usize = 64;
/// The texture spans this width (m) along the image's right axis, centred on the view axis.
const SPAN: f64 = 0.1;
/// At 45° sin²(2θ) is stationary: the slight turn of the s-axis across the image (off-axis
/// pixels see a tilted plane of incidence) changes it only to second order.
const AXIS_DEG: f64 = 45.0;

fn write_ramp_png(path: &std::path::Path) {
    let file = std::fs::File::create(path).unwrap();
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), TEXELS as u32, 1);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Sixteen);
    let mut w = enc.write_header().unwrap();
    let data: Vec<u8> = (0..TEXELS)
        .flat_map(|i| ((i as f64 / (TEXELS - 1) as f64 * 65535.0).round() as u16).to_be_bytes())
        .collect();
    w.write_image_data(&data).unwrap();
}

/// Δn at texture coordinate s ∈ [0, 1] (bilinear between texel centres, clamped), as the
/// kernel samples it (birefringent.glsl biref_delta_n).
fn ramp_dn(s: f64) -> f64 {
    let x = (s * TEXELS as f64 - 0.5).clamp(0.0, (TEXELS - 1) as f64);
    let v = |i: usize| (i as f64 / (TEXELS - 1) as f64 * 65535.0).round() / 65535.0;
    let x0 = (x.floor() as usize).min(TEXELS - 1);
    let x1 = (x0 + 1).min(TEXELS - 1);
    let f = x - x0 as f64;
    DN_SCALE * (v(x0) * (1.0 - f) + v(x1) * f)
}

fn scene_text(png: &std::path::Path) -> String {
    let tb = 1.5f64.atan();
    let (s, c) = (tb.sin(), tb.cos());
    let cam = [5.0 * s, 5.0 * c];
    // View direction f = −(s, c, 0); image right = f × Y = (0, 0, −1); image up = (−c, s, 0).
    let plate = [cam[0] - PLATE_DISTANCE * s, cam[1] - PLATE_DISTANCE * c, 0.0];
    let right = [0.0, 0.0, -1.0];
    let up = [-c, s, 0.0];
    let u = right.map(|x| x * SPAN);
    let v = up.map(|x| -x * SPAN); // down the image from the top row
    let origin: Vec<f64> = (0..3).map(|k| plate[k] - 0.5 * u[k] - 0.5 * v[k]).collect();
    let a = AXIS_DEG.to_radians();
    // The optic axis at θ from the polarization (image right) toward image up.
    let axis: Vec<f64> = (0..3).map(|k| a.cos() * right[k] + a.sin() * up[k]).collect();
    // Plate: a quad (normal +Z locally) turned to face the camera: its normal along (s, c, 0).
    let yaw = 90.0;
    let pitch = -(90.0 - tb.to_degrees());
    format!(
        r#"
        [camera]
        position = [{cx}, {cy}, 0.0]
        look_at = [0, 0, 0]
        fov = {FOV_DEG}
        resolution = [{W}, {H}]
        [[material]]
        name = "glass"
        type = "dielectric"
        ior = 1.5
        [[material]]
        name = "plate"
        type = "birefringent"
        ior = 1.5
        thickness = {THICKNESS_UM}
        dn_texture = {{ path = "{png}", origin = [{o0}, {o1}, {o2}], u = [{u0}, {u1}, {u2}], v = [{v0}, {v1}, {v2}], scale = {DN_SCALE} }}
        direction = [{a0}, {a1}, {a2}]
        [[shape]]
        type = "quad"
        size = [20.0, 20.0]
        material = "glass"
        transform = {{ rotate = [-90, 0, 0] }}
        [[shape]]
        type = "quad"
        size = [0.5, 0.5]
        material = "plate"
        transform = {{ rotate = [{pitch}, {yaw}, 0], translate = [{p0}, {p1}, 0.0] }}
        [[light]]
        type = "distant"
        direction = [{s}, {mc}, 0.0]
        angular_diameter = 6.0
        irradiance = 1.0
        spectrum = "E"
        "#,
        cx = cam[0],
        cy = cam[1],
        png = png.display(),
        o0 = origin[0],
        o1 = origin[1],
        o2 = origin[2],
        u0 = u[0],
        u1 = u[1],
        u2 = u[2],
        v0 = v[0],
        v1 = v[1],
        v2 = v[2],
        a0 = axis[0],
        a1 = axis[1],
        a2 = axis[2],
        p0 = plate[0],
        p1 = plate[1],
        mc = -c,
    )
}

/// Expected mean Y of the pixel columns [x0, x1) under crossed polarizers.
fn expected_band(x0: u32, x1: u32) -> f64 {
    let sun = 1.0 / (PI * 3.0f64.to_radians().sin().powi(2));
    let r_s = 0.147929; // fresnel_mueller.txt §1, η = 1.5 at 56.31°
    let r = 0.04; // plate faces at normal incidence
    let i0 = sun * r_s / 2.0 * (1.0 - r) / (1.0 + r);
    let geom = (2.0 * AXIS_DEG.to_radians()).sin().powi(2);
    let tan_half = (0.5 * FOV_DEG.to_radians()).tan();
    let aspect = W as f64 / H as f64;
    let mut sum = 0.0;
    let mut count = 0.0;
    for x in x0..x1 {
        for sub in 0..8 {
            let ndc = 2.0 * (x as f64 + (sub as f64 + 0.5) / 8.0) / W as f64 - 1.0;
            let s = 0.5 + PLATE_DISTANCE * ndc * tan_half * aspect / SPAN;
            let dn = ramp_dn(s);
            let spectrum: Vec<f32> = (0..SPECTRUM_SAMPLES)
                .map(|i| {
                    let lambda_um = (380.0 + i as f64) * 1e-3;
                    let delta = 2.0 * PI * THICKNESS_UM * dn / lambda_um;
                    (i0 * geom * (0.5 * delta).sin().powi(2)) as f32
                })
                .collect();
            sum += glint::spectral::xyz::spectrum_to_xyz(&SampledSpectrum(spectrum))[1];
            count += 1.0;
        }
    }
    sum / count
}

#[test]
fn stressed_plate_between_crossed_polarizers() {
    let dir = common::TempDir::new("biref-plate");
    let png = dir.join("ramp.png");
    write_ramp_png(&png);
    let scene = common::scene(&scene_text(&png));
    let ctx = common::context();
    let i0 = expected_band(W - 1, W).max(1e-9);
    for (mode, spp) in [
        (RenderMode::SampleSolve, 64),
        (RenderMode::RayOptics, 64),
        (RenderMode::Coherent, 128),
        (RenderMode::PcSampling, 128),
    ] {
        let mut o = common::options(&scene);
        o.spp = spp;
        o.max_depth = 4;
        o.seed = 7;
        o.mode = mode;
        o.polarizer = Some(90f32.to_radians());
        let r = render(&ctx, &scene, &o, Hooks::default()).unwrap();
        assert_eq!(r.dropped_samples, 0);
        let (mut chi2, mut worst, mut line) = (0.0, 0.0f64, String::new());
        for x in 0..W {
            let v: Vec<f64> = (0..H).map(|y| r.xyz[(y * W + x) as usize][1] as f64).collect();
            let n = v.len() as f64;
            let mean = v.iter().sum::<f64>() / n;
            let sem2 = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0) / n;
            let want = expected_band(x, x + 1);
            let z = (mean - want) / (sem2 + (0.003 * i0).powi(2)).sqrt();
            chi2 += z * z;
            worst = worst.max(z.abs());
            if x % 6 == 0 {
                line.push_str(&format!(" {mean:.3}/{want:.3}"));
            }
        }
        let p = common::chi_square::gamma_q(0.5 * W as f64, 0.5 * chi2);
        println!(
            "{}: Y/expected (every 6th column):{line}; χ² = {chi2:.1} ({W} columns), p = {p:.3}, max |z| = {worst:.2}",
            mode.name()
        );
        assert!(p > 1e-3, "{}: χ² = {chi2} over {W} columns, p = {p}", mode.name());
    }
    let _ = std::fs::remove_dir_all(&dir);
    common::assert_no_validation_errors();
}

/// White furnace through the renderer: a closed box of birefringent sheets in a uniform
/// environment of radiance 1 must vanish (R + T = 1 at every sheet, all four modes): every pixel
/// sees radiance 1 whatever the retardance, the polarization and the number of crossings. (A
/// box: flat faces, so no shading-normal rejections, which end paths on smooth spheres with
/// any delta material.)
#[test]
fn birefringent_box_vanishes_in_a_white_furnace() {
    let scene = common::scene(
        r#"
        [camera]
        position = [0, 0, 3]
        look_at = [0, 0, 0]
        fov = 45
        resolution = [16, 16]
        [[material]]
        name = "sheet"
        type = "birefringent"
        ior = { cauchy = [1.5, 0.005] }
        thickness = 500.0
        delta_n = 2e-3
        radial_center = [0.3, 0.2, 0.0]
        [[shape]]
        type = "box"
        size = [1.2, 1.2, 1.2]
        material = "sheet"
        transform = { rotate = [30, 40, 0] }
        [[light]]
        type = "environment"
        radiance = 1.0
        spectrum = "E"
        "#,
    );
    let ctx = common::context();
    for mode in RenderMode::ALL {
        let mut o = common::options(&scene);
        o.spp = 16;
        o.max_depth = 32;
        o.seed = 3;
        o.mode = mode;
        let r = render(&ctx, &scene, &o, Hooks::default()).unwrap();
        assert_eq!(r.dropped_samples, 0);
        // Each pixel is an independent estimate of 1 (the coherent and pc-sampling modes carry
        // λ₀ only, so their pixels are noisier): the image mean against 1 with its standard error.
        let y: Vec<f64> = r.xyz.iter().map(|p| p[1] as f64).collect();
        let n = y.len() as f64;
        let mean = y.iter().sum::<f64>() / n;
        let sem = (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
        println!("{}: furnace mean Y = {mean:.5} ± {sem:.5}", mode.name());
        assert!(
            (mean - 1.0).abs() < 4.5 * sem + 1e-3,
            "{}: mean {mean} ± {sem}",
            mode.name()
        );
    }
    common::assert_no_validation_errors();
}
