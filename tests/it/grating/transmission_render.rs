//! The transmissive grating end to end (docs/PHYSICS.md §6.6 on a §6.1 interface): a thin glass slab
//! (top face the transmission grating, bottom face a smooth dielectric) under a small distant
//! light at normal incidence. Below the slab the transmitted orders leave at the AIR grating
//! equation angles sin θ_m = sin θ_i + m λ/Λ (the flat exit face undoes the glass's index): a
//! camera at the first- and second-order angles of 550 nm sees the slab in that colour, one at 5°
//! (no visible order) sees it dark, and ray-optics renders a plain slab (dark off the axis);
//! pc-sampling's widened orders light the slab at the first-order angle in a broad green; under a
//! coat the orders leave at the same angles. A
//! slab whose grating has zero depth renders exactly as the smooth-dielectric slab.
use crate::common;
use common::{mean_xyz, SUN_E as SUN};
use glint::render::RenderResult;
use glint::scene::RenderMode;

/// The top face's transmission grating (Λ = 1.6 µm sinusoid of amplitude `height` on n = 1.5),
/// named `name`, with `extra` TOML lines (a coat).
fn grating_material(name: &str, height: f64, extra: &str) -> String {
    format!(
        r#"
        [[material]]
        name = "{name}"
        type = "grating"
        ior = 1.5
        profile = "sinusoidal"
        period = 1.6
        height = {height}
        direction = [1.0, 0.0, 0.0]
        transmissive = true
        {extra}
        "#
    )
}

/// Camera below the slab at `cam_deg` from −z, looking up at it; the top face is the material
/// `top`: "grating", "coated" (the grating under a 1.6 coat) or "glass".
fn slab_scene(cam_deg: f64, height: f64, light: &str, top: &str) -> String {
    let (s, c) = (cam_deg.to_radians().sin(), cam_deg.to_radians().cos());
    format!(
        r#"
        [camera]
        position = [{x}, 0.0, {z}]
        look_at = [0.0, 0.0, -0.005]
        fov = 0.5
        resolution = [8, 8]
        {bare}
        {coated}
        [[material]]
        name = "glass"
        type = "dielectric"
        ior = 1.5
        [[shape]]
        type = "quad"
        size = [2.0, 2.0]
        material = "{top}"
        [[shape]]
        type = "quad"
        size = [2.0, 2.0]
        material = "glass"
        transform = {{ rotate = [180, 0, 0], translate = [0.0, 0.0, -0.01] }}
        {light}
        "#,
        bare = grating_material("grating", height, ""),
        coated = grating_material("coated", height, "coating_ior = 1.6"),
        x = 10.0 * s,
        z = -10.0 * c
    )
}

fn run(text: &str, spp: u32, mode: RenderMode) -> RenderResult {
    common::render_text(text, mode, spp, 4, 9)
}

#[test]
fn transmitted_orders_leave_the_slab_at_the_air_grating_angles() {
    // CIE 1931 chromaticity of 550 nm: (0.3016, 0.6923).
    for (order, what, mode, top) in [
        (1.0, "first", RenderMode::SampleSolve, "grating"),
        (2.0, "second", RenderMode::SampleSolve, "grating"),
        (1.0, "first (coherent)", RenderMode::Coherent, "grating"),
        // Under a coat (n_c = 1.6) the orders leave at the same air angles (the coat cancels in the
        // tangential relation: coated_transmission_grating.glsl). They are ~20× fainter: the
        // grating interface's phase k_v (n cos θ_t − n_c cos θ_i) h sees the contrast 1.5 − 1.6
        // instead of 1.5 − 1, and e₁ ≈ (a/2)².
        (1.0, "coated first", RenderMode::SampleSolve, "coated"),
    ] {
        let theta = (order * 0.55f64 / 1.6).asin().to_degrees();
        let xyz = mean_xyz(&run(&slab_scene(theta, 0.2, SUN, top), 1024, mode));
        let sum = xyz[0] + xyz[1] + xyz[2];
        let (x, y) = (xyz[0] / sum, xyz[1] / sum);
        println!("{what} order at {theta:.2}°: Y = {:.4}, xy = ({x:.4}, {y:.4})", xyz[1]);
        assert!(xyz[1] > 0.05, "{what} order: the slab is dark at {theta:.2}°");
        assert!(
            (x - 0.3016).abs() < 0.04 && (y - 0.6923).abs() < 0.04,
            "{what} order colour xy = ({x}, {y})"
        );
    }
    // At 5° no visible wavelength has an order toward the camera (m = 1 needs λ = 139 nm).
    let dark = mean_xyz(&run(
        &slab_scene(5.0, 0.2, SUN, "grating"),
        256,
        RenderMode::SampleSolve,
    ));
    println!("5°: Y = {:.2e}", dark[1]);
    assert!(dark[1] < 1e-4, "Y = {} at 5°", dark[1]);
    // pc-sampling widens every order by its bound (σ = 2.56° in direction cosines at the default
    // C_src = π, Ω_g = 0.025 sr: transmission_grating_pc.glsl), i.e. ±70 nm of λ at the first order
    // of Λ = 1.6 µm, so the slab is lit at the first-order angle in a desaturated green (measured
    // xy = (0.33, 0.42)) rather than 550 nm's colour. At 5° the widened m = 0 lobe's tail (2σ from
    // the sun) lights it white (Y = 5.6 against 14.8); at 10° (3.9σ from m = 0, and m = 1 needs
    // λ = 278 nm) it is dark.
    let theta = (0.55f64 / 1.6).asin().to_degrees();
    let lit = mean_xyz(&run(
        &slab_scene(theta, 0.2, SUN, "grating"),
        1024,
        RenderMode::PcSampling,
    ));
    let sum = lit[0] + lit[1] + lit[2];
    println!(
        "pc-sampling first order at {theta:.2}°: Y = {:.4}, xy = ({:.4}, {:.4})",
        lit[1],
        lit[0] / sum,
        lit[1] / sum
    );
    assert!(
        lit[1] > 0.05,
        "pc-sampling: the slab is dark at {theta:.2}°: Y = {}",
        lit[1]
    );
    let y = lit[1] / sum;
    assert!(
        y > 0.38 && lit[1] > lit[0] && lit[1] > lit[2],
        "pc-sampling: not green: {lit:?}"
    );
    assert!(
        y < 0.6,
        "pc-sampling: as saturated as the delta order (y = {y}): not widened?"
    );
    let pc_dark = mean_xyz(&run(
        &slab_scene(10.0, 0.2, SUN, "grating"),
        256,
        RenderMode::PcSampling,
    ));
    println!("pc-sampling 10°: Y = {:.2e}", pc_dark[1]);
    assert!(pc_dark[1] < 0.05 * lit[1], "pc-sampling: Y = {} at 10°", pc_dark[1]);
    common::assert_no_validation_errors();
}

#[test]
fn zero_depth_slab_is_the_smooth_dielectric_slab() {
    let env = r#"
        [[light]]
        type = "environment"
        radiance = 1.0
        spectrum = "D65"
    "#;
    for cam in [0.0, 35.0, 70.0] {
        let g = mean_xyz(&run(&slab_scene(cam, 0.0, env, "grating"), 64, RenderMode::SampleSolve));
        let d = mean_xyz(&run(&slab_scene(cam, 0.0, env, "glass"), 64, RenderMode::SampleSolve));
        println!("camera {cam}°: grating Y = {:.6}, dielectric Y = {:.6}", g[1], d[1]);
        for k in 0..3 {
            assert!(
                (g[k] / d[k] - 1.0).abs() < 2e-3,
                "camera {cam}°, channel {k}: grating {} vs dielectric {}",
                g[k],
                d[k]
            );
        }
    }
    common::assert_no_validation_errors();
}
