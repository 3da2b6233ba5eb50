//! The thin-film material end to end (docs/PHYSICS.md §6.5): a film plate in a uniform environment
//! renders the colour of the oracle-checked f64 transfer matrix (src/bsdf_tables/thin_film.rs,
//! checked against thin_film_multilayer.py in tests/it/thin_film/mod.rs), and lossless free-standing
//! films (a soap bubble, a three-layer stack) pass the white furnace in every mode.
use crate::common;
use glint::bsdf_tables::thin_film::{stack_rt_cos, Pol, C64};
use glint::render::RenderResult;
use glint::scene::RenderMode;

fn run(text: &str, mode: RenderMode, spp: u32, depth: u32) -> RenderResult {
    common::render_text(text, mode, spp, depth, 3)
}

/// A white furnace: in sample-solve, coherent and ray-optics, every one of the blocks × blocks
/// regions of Y is 1 within 4.5 standard errors + 2·10⁻³.
fn assert_white(text: &str, what: &str, spp: u32, depth: u32, blocks: u32) {
    for mode in [RenderMode::SampleSolve, RenderMode::Coherent, RenderMode::RayOptics] {
        let r = run(text, mode, spp, depth);
        for (i, (m, sem)) in common::region_stats(&r, 1, blocks).into_iter().enumerate() {
            if blocks == 1 {
                println!("{what} {mode:?}: Y = {m:.5} ± {sem:.5}");
            }
            assert!(
                (m - 1.0).abs() < 4.5 * sem + 2e-3,
                "{what} {mode:?} region {i}: Y = {m:.5} ± {sem:.5}"
            );
        }
    }
}

/// Absorbing oxide (2.0 + 0.05i, 120 nm) on gold (0.2917 + 2.3914i), the oracle's section C,
/// seen at 45° in an environment of radiance 1 (spectrum E): XYZ = Σ R(λ) x̄ȳz̄(λ).
#[test]
fn oxide_on_gold_renders_the_transfer_matrix_colour() {
    let text = r#"
        [camera]
        position = [0.0, 0.0, 0.0]
        look_at = [0.70710678, 0.0, -0.70710678]
        fov = 1.0
        resolution = [8, 8]
        [[material]]
        name = "oxide_on_gold"
        type = "thin_film"
        layers = [{ thickness = 120.0, ior = { n = 2.0, k = 0.05 } }]
        substrate = { n = 0.2917, k = 2.3914 }
        [[shape]]
        type = "quad"
        size = [1.0, 1.0]
        material = "oxide_on_gold"
        transform = { translate = [10.0, 0.0, -10.0] }
        [[light]]
        type = "environment"
        radiance = 1.0
        spectrum = "E"
    "#;
    // The plate (normal +z) faces the camera at 45°.
    let r = run(text, RenderMode::SampleSolve, 256, 2);
    let cmf = glint::render::gpu_scene::cmf_table();
    let mut want = [0.0f64; 3];
    for (i, c) in cmf.iter().enumerate() {
        let lambda = 380.0 + i as f64;
        let n = [C64::real(1.0), C64::new(2.0, 0.05), C64::new(0.2917, 2.3914)];
        let d = [0.0, 120.0, 0.0];
        let c45 = std::f64::consts::FRAC_1_SQRT_2;
        let rr =
            0.5 * (stack_rt_cos(Pol::S, &n, &d, c45, lambda).big_r + stack_rt_cos(Pol::P, &n, &d, c45, lambda).big_r);
        let w = if i == 0 || i == cmf.len() - 1 { 0.5 } else { 1.0 };
        for k in 0..3 {
            want[k] += w * rr * c[k] as f64;
        }
    }
    let n = r.xyz.len() as f64;
    for k in 0..3 {
        let got = r.xyz.iter().map(|p| p[k] as f64).sum::<f64>() / n;
        assert!(
            (got / want[k] - 1.0).abs() < 0.01,
            "XYZ[{k}]: rendered {got:.5}, transfer matrix {:.5}",
            want[k]
        );
    }
    common::assert_no_validation_errors();
}

/// Bubbles (free-standing films on a sphere: a soap film, n = 1.33, 300 nm; a high-index film,
/// n = 2.3, 120 nm; a three-layer stack) in a uniform white environment: R + T = 1 at every angle,
/// wavelength and polarization, so every pixel is 1 (up to the truncation at depth 24) in
/// sample-solve, coherent and ray-optics. The high-index bubble and the stack were 3–11 % too
/// bright toward the silhouette, whatever the tessellation, until the solve took the s axis of a
/// straight transmission from the plane of incidence (glsl/polar/stokes.glsl
/// incidence_plane_axis) instead of the bundle's frame.
#[test]
fn bubbles_pass_the_white_furnace() {
    for layers in [
        "[{ thickness = 300.0, ior = 1.33 }]",
        "[{ thickness = 120.0, ior = 2.3 }]",
        "[{ thickness = 120.0, ior = 2.3 }, { thickness = 200.0, ior = 1.4 }, { thickness = 80.0, ior = 1.7 }]",
    ] {
        let text = common::furnace_sphere_toml(32, 40.0, 6, "E").replace(
            "type = \"lambertian\"\n        albedo = 1.0",
            &format!("type = \"thin_film\"\n        layers = {layers}"),
        );
        assert!(text.contains("thin_film"));
        assert_white(&text, &format!("bubble of {layers}"), 32, 24, 4);
    }
    common::assert_no_validation_errors();
}

/// Free-standing films `layers` as quads (size, centre x, centre z; in the z = const plane) seen
/// from the origin `angle` degrees off −z with a 1° field of view, in a white environment.
fn film_plates_toml(layers: &str, angle: f32, quads: &[(f32, f32, f32)]) -> String {
    let (s, c) = (angle.to_radians().sin(), angle.to_radians().cos());
    let mut text = format!(
        r#"
        [camera]
        position = [0.0, 0.0, 0.0]
        look_at = [{s}, 0.0, {mc}]
        fov = 1.0
        resolution = [8, 8]
        [[material]]
        name = "film"
        type = "thin_film"
        layers = {layers}
        [[light]]
        type = "environment"
        radiance = 1.0
        spectrum = "E"
        "#,
        mc = -c
    );
    for (size, x, z) in quads {
        text += &format!(
            r#"
        [[shape]]
        type = "quad"
        size = [{size}, {size}]
        material = "film"
        transform = {{ translate = [{x}, 0.0, {z}] }}
        "#
        );
    }
    text
}

/// Two parallel free-standing films (n = 2.3) seen through at 0°, 60° and 75° in a white
/// furnace: the light between them is polarized (T_s ≠ T_p), and each film must apply its s/p
/// diattenuation about its plane of incidence for the image to stay 1 (it was 1.14 at 60° and
/// 1.20 at 75° in ray-optics with the bundle's frame).
#[test]
fn parallel_films_pass_the_white_furnace() {
    for angle in [0.0f32, 60.0, 75.0] {
        let plates = [(40.0, 0.0, -1.0), (40.0, 0.0, -1.5)];
        let text = film_plates_toml("[{ thickness = 120.0, ior = 2.3 }]", angle, &plates);
        assert_white(&text, &format!("two films at {angle}°"), 64, 24, 1);
    }
    common::assert_no_validation_errors();
}

/// Lossless free-standing films as flat plates seen at 0–89° in a uniform white environment:
/// reflection and transmission both see the environment, so the image is 1 in every mode.
#[test]
fn free_standing_film_plates_pass_the_white_furnace() {
    for layers in [
        "[{ thickness = 120.0, ior = 2.3 }]",
        "[{ thickness = 120.0, ior = 2.3 }, { thickness = 200.0, ior = 1.4 }, { thickness = 80.0, ior = 1.7 }]",
    ] {
        for angle in [0.0f32, 60.0, 89.0] {
            let (s, c) = (angle.to_radians().sin(), angle.to_radians().cos());
            let text = film_plates_toml(layers, angle, &[(4.0, 10.0 * s, -10.0 * c)]);
            assert_white(&text, &format!("{layers} at {angle}°"), 32, 4, 1);
        }
    }
    common::assert_no_validation_errors();
}
