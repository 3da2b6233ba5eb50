//! The grating material end to end (docs/PHYSICS.md §6.6): under a small distant light at normal
//! incidence, a camera at the first-order angle of 550 nm (sin θ = λ/Λ) sees the grating in that
//! colour, one at an angle with no visible order sees it dark, and the second order of 550 nm
//! lies at sin θ = 2λ/Λ; a grating of zero depth renders its base mirror.
use crate::common;
use common::{mean_xyz, SUN_E as SUN};
use glint::render::RenderResult;
use glint::scene::RenderMode;

fn grating_scene(cam_deg: f64, height: f64, light: &str) -> String {
    let (s, c) = (cam_deg.to_radians().sin(), cam_deg.to_radians().cos());
    format!(
        r#"
        [camera]
        position = [{x}, 0.0, {z}]
        look_at = [0.0, 0.0, 0.0]
        fov = 0.5
        resolution = [8, 8]
        [[material]]
        name = "grating"
        type = "grating"
        ior = "al"
        profile = "sinusoidal"
        period = 1.6
        height = {height}
        direction = [1.0, 0.0, 0.0]
        [[shape]]
        type = "quad"
        size = [2.0, 2.0]
        material = "grating"
        {light}
        "#,
        x = 10.0 * s,
        z = 10.0 * c
    )
}

fn run(text: &str, spp: u32, mode: RenderMode) -> RenderResult {
    common::render_text(text, mode, spp, 2, 9)
}

#[test]
fn diffraction_orders_appear_at_the_grating_equation_angles() {
    // CIE 1931 chromaticity of 550 nm: (0.3016, 0.6923).
    for (order, what) in [(1.0, "first"), (2.0, "second")] {
        let theta = (order * 0.55f64 / 1.6).asin().to_degrees();
        let xyz = mean_xyz(&run(&grating_scene(theta, 0.1, SUN), 1024, RenderMode::SampleSolve));
        let sum = xyz[0] + xyz[1] + xyz[2];
        let (x, y) = (xyz[0] / sum, xyz[1] / sum);
        println!("{what} order at {theta:.2}°: Y = {:.4}, xy = ({x:.4}, {y:.4})", xyz[1]);
        assert!(xyz[1] > 0.05, "{what} order: the grating is dark at {theta:.2}°");
        assert!(
            (x - 0.3016).abs() < 0.04 && (y - 0.6923).abs() < 0.04,
            "{what} order colour xy = ({x}, {y})"
        );
    }
    // At 5° no visible wavelength has an order toward the camera (m = 1 needs λ = 139 nm).
    let dark = mean_xyz(&run(&grating_scene(5.0, 0.1, SUN), 256, RenderMode::SampleSolve));
    assert!(dark[1] < 1e-4, "Y = {} at 5°", dark[1]);
    // ray-optics: a flat mirror, no orders off the specular direction.
    let flat = mean_xyz(&run(
        &grating_scene((0.55f64 / 1.6).asin().to_degrees(), 0.1, SUN),
        256,
        RenderMode::RayOptics,
    ));
    assert!(flat[1] < 1e-4, "ray-optics shows diffraction: Y = {}", flat[1]);
    common::assert_no_validation_errors();
}

#[test]
fn zero_depth_grating_is_its_base_mirror() {
    let env = r#"
        [[light]]
        type = "environment"
        radiance = 1.0
        spectrum = "D65"
    "#;
    let grating = run(&grating_scene(30.0, 0.0, env), 64, RenderMode::SampleSolve);
    let mirror_text = grating_scene(30.0, 0.0, env).replace(
        "type = \"grating\"\n        ior = \"al\"\n        profile = \"sinusoidal\"\n        period = 1.6\n        height = 0\n        direction = [1.0, 0.0, 0.0]",
        "type = \"conductor\"\n        ior = \"al\"",
    );
    assert!(mirror_text.contains("conductor"), "{mirror_text}");
    let mirror = run(&mirror_text, 64, RenderMode::SampleSolve);
    let (a, b) = (mean_xyz(&grating), mean_xyz(&mirror));
    for k in 0..3 {
        assert!(
            (a[k] / b[k] - 1.0).abs() < 2e-3,
            "channel {k}: grating {} vs mirror {}",
            a[k],
            b[k]
        );
    }
    common::assert_no_validation_errors();
}

/// The CD's structure: the grating under a polycarbonate coat (coating_ior = 1.58). The orders
/// leave at the air grating-equation angles in every mode that diffracts (sample-solve,
/// coherent, pc-sampling), no visible order reaches 5°, and ray-optics renders a flat coated
/// mirror (dark off the specular direction).
#[test]
fn coated_grating_orders_at_the_air_angles_in_every_mode() {
    let coat = |s: String| s.replace("ior = \"al\"\n", "ior = \"al\"\n        coating_ior = 1.58\n");
    let theta = (0.55f64 / 1.6).asin().to_degrees();
    let text = coat(grating_scene(theta, 0.1, SUN));
    assert!(text.contains("coating_ior"), "{text}");
    // pc-sampling is left out: its orders are widened by the 2.56° bound (bsdf/grating_pc.glsl),
    // which spreads ~70 nm of spectrum over this 0.5° view, so the pixel is no longer the order's
    // single 550 nm colour (tests/it/grating/pc.rs checks the widened lobes).
    for mode in [RenderMode::SampleSolve, RenderMode::Coherent] {
        let xyz = mean_xyz(&run(&text, 512, mode));
        let sum = xyz[0] + xyz[1] + xyz[2];
        let (x, y) = (xyz[0] / sum, xyz[1] / sum);
        println!(
            "coated, {mode:?}, first order at {theta:.2}°: Y = {:.4}, xy = ({x:.4}, {y:.4})",
            xyz[1]
        );
        assert!(xyz[1] > 0.02, "{mode:?}: the coated grating is dark at {theta:.2}°");
        assert!(
            (x - 0.3016).abs() < 0.04 && (y - 0.6923).abs() < 0.04,
            "{mode:?}: first-order colour xy = ({x}, {y})"
        );
    }
    let dark = mean_xyz(&run(&coat(grating_scene(5.0, 0.1, SUN)), 128, RenderMode::SampleSolve));
    assert!(dark[1] < 1e-4, "coated: Y = {} at 5°", dark[1]);
    let flat = mean_xyz(&run(&text, 128, RenderMode::RayOptics));
    assert!(flat[1] < 1e-4, "coated ray-optics shows diffraction: Y = {}", flat[1]);
    common::assert_no_validation_errors();
}

/// A coat that absorbs, or has n < 1, is an error naming the field.
#[test]
fn coating_ior_must_be_a_transparent_dielectric() {
    for bad in ["{ n = 1.5, k = 0.2 }", "0.8"] {
        let text = grating_scene(30.0, 0.1, SUN).replace(
            "ior = \"al\"\n",
            &format!("ior = \"al\"\n        coating_ior = {bad}\n"),
        );
        let e = glint::scene::load_str(&text, std::path::Path::new("coat.toml"))
            .err()
            .unwrap_or_else(|| panic!("coating_ior = {bad} accepted"))
            .to_string();
        println!("{e}");
        assert!(e.contains("coat.toml:") && e.contains("material[0].coating_ior"), "{e}");
    }
}

/// Camera-side furnace (docs/PHYSICS.md §6.6, §11.8): a grating on a near-perfect reflector
/// (n = 0.01, k = 30: F ≥ 0.9999) in a uniform narrow-band (548–552 nm) environment, divided by
/// the same reflector as a flat mirror, is S(ω_o) = Σ_m ê_m(λ, ω_i,m), not 1: the renormalisation
/// per incident direction makes the grating non-reciprocal. grating.py §7 (Λ = 1.6 µm,
/// h_amp = 60 nm, 550 nm): S = 0.932, 0.929, 1.166, 1.234 at θ_o = 0, 30, 60, 80°; measured
/// (coherent, 256 spp) 0.9319, 0.9292, 1.1659, 1.2343.
#[test]
fn camera_side_furnace_is_s_of_omega_o() {
    let env = r#"
        [[light]]
        type = "environment"
        radiance = 1.0
        spectrum = { nm = [547.0, 548.0, 552.0, 553.0], values = [0.0, 1.0, 1.0, 0.0] }
    "#;
    let perfect = "ior = { n = 0.01, k = 30.0 }\n";
    for (theta, s_oracle) in [(0.0, 0.932), (30.0, 0.929), (60.0, 1.166), (80.0, 1.234)] {
        let g = grating_scene(theta, 0.06, env).replace("ior = \"al\"\n", perfect);
        let mirror = g.replace(
            "type = \"grating\"\n        ior = { n = 0.01, k = 30.0 }\n        profile = \"sinusoidal\"\n        period = 1.6\n        height = 0.06\n        direction = [1.0, 0.0, 0.0]",
            "type = \"conductor\"\n        ior = { n = 0.01, k = 30.0 }",
        );
        assert!(mirror.contains("conductor"), "{mirror}");
        // Coherent mode: λ₀ only, so the narrow band does not starve the hero-only orders
        // (sample-solve agrees within its noise: 0.961, 0.949, 1.188, 1.252 at 1024 spp). The
        // same seed and spp for both renders: the λ₀ draws are shared and their noise cancels.
        let (a, b) = (
            mean_xyz(&run(&g, 256, RenderMode::Coherent)),
            mean_xyz(&run(&mirror, 256, RenderMode::Coherent)),
        );
        let s = a[1] / b[1];
        println!("camera-side furnace θ_o = {theta}°: S = {s:.4} (grating.py §7 at 550 nm: {s_oracle})");
        assert!(
            (s - s_oracle).abs() < 0.005,
            "θ_o = {theta}°: S = {s}, oracle {s_oracle}"
        );
        // The bound of §6.6: S stays within the oracle's range 0.93–1.23 (± noise).
        assert!((0.9..1.27).contains(&s), "S = {s} outside the documented 0.93–1.23");
    }
    common::assert_no_validation_errors();
}
