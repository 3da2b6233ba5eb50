//! The coated rough base and the thickness noise end to end: a coated rough base without film
//! renders bit-identically to its rough conductor, every render mode gives finite images of it
//! bounded by the furnace, and thickness noise of amplitude 0 is bit-identical to the constant
//! film while a non-zero amplitude varies the film's colour across the surface; over a transparent
//! base without film it reflects as the rough dielectric.
use crate::common;
use glint::render::RenderResult;
use glint::scene::RenderMode;

fn run(text: &str, mode: RenderMode, spp: u32, depth: u32) -> RenderResult {
    common::render_text(text, mode, spp, depth, 5)
}

fn bits(r: &RenderResult) -> Vec<u32> {
    r.xyz.iter().flat_map(|p| p.iter().map(|v| v.to_bits())).collect()
}

/// A sphere of `material` under a sun and a sky (constant environment of radiance `env`).
fn sphere_scene(material: &str, env: f32, sun: bool) -> String {
    let sun = if sun {
        "[[light]]\ntype = \"distant\"\ndirection = [-0.4, -1.0, -0.6]\nangular_diameter = 0.53\nirradiance = 3.0\n"
    } else {
        ""
    };
    format!(
        r#"
        [camera]
        position = [0, 0, 3]
        look_at = [0, 0, 0]
        fov = 40
        resolution = [16, 16]
        {material}
        [[shape]]
        type = "sphere"
        radius = 1.0
        subdivisions = 3
        material = "m"
        [[light]]
        type = "environment"
        radiance = {env}
        spectrum = "E"
        {sun}
        "#
    )
}

const ROUGH_GOLD: &str = r#"
    [[material]]
    name = "m"
    type = "rough_conductor"
    ior = "au"
    sigma_h = 0.05
    psd = { type = "abc", b = 5.0, c = 3.0 }
"#;

const BARE_COATED_GOLD: &str = r#"
    [[material]]
    name = "m"
    type = "coated_rough"
    ior = "au"
    layers = [{ thickness = 0.0, ior = "cu2o" }]
    sigma_h = 0.05
    psd = { type = "abc", b = 5.0, c = 3.0 }
"#;

const TARNISHED_COPPER: &str = r#"
    [[material]]
    name = "m"
    type = "coated_rough"
    ior = "cu"
    layers = [{ thickness = 120.0, ior = "cu2o" }]
    sigma_h = 0.04
    psd = { type = "abc", b = 5.0, c = 3.0 }
    thickness_noise = { amplitude = 0.4, scale_mm = 300.0, octaves = 3 }
"#;

#[test]
fn zero_thickness_film_is_the_rough_conductor_bit_for_bit() {
    for mode in [RenderMode::SampleSolve, RenderMode::RayOptics] {
        let a = run(&sphere_scene(ROUGH_GOLD, 0.5, true), mode, 4, 3);
        let b = run(&sphere_scene(BARE_COATED_GOLD, 0.5, true), mode, 4, 3);
        assert!(a.xyz.iter().any(|p| p[1] > 0.0));
        assert_eq!(
            bits(&a),
            bits(&b),
            "{mode:?}: coated rough base without film differs from rough_conductor"
        );
    }
    common::assert_no_validation_errors();
}

#[test]
fn every_mode_renders_the_tarnished_base_within_the_furnace() {
    // White furnace: radiance 1 everywhere, so no pixel may exceed 1 beyond noise; the film and
    // the copper absorb, so the sphere is darker than the environment but not black.
    for mode in [
        RenderMode::SampleSolve,
        RenderMode::Coherent,
        RenderMode::PcSampling,
        RenderMode::RayOptics,
    ] {
        let r = run(&sphere_scene(TARNISHED_COPPER, 1.0, false), mode, 32, 4);
        let centre: Vec<f32> = (6..10)
            .flat_map(|y| (6..10).map(move |x| (y, x)))
            .map(|(y, x)| r.xyz[y * 16 + x][1])
            .collect();
        let mean = centre.iter().sum::<f32>() / centre.len() as f32;
        eprintln!(
            "  {mode:?}: centre Y = {mean:.4}, max pixel Y {:.4}",
            r.xyz.iter().map(|p| p[1]).fold(0.0, f32::max)
        );
        assert!(r.xyz.iter().all(|p| p.iter().all(|v| v.is_finite())));
        assert!(mean > 0.05 && mean < 1.02, "{mode:?}: centre Y = {mean}");
    }
    common::assert_no_validation_errors();
}

fn film_plate(noise: &str) -> String {
    format!(
        r#"
        [camera]
        position = [0, 0, 2]
        look_at = [0, 0, 0]
        fov = 40
        resolution = [24, 24]
        [[material]]
        name = "oil"
        type = "thin_film"
        layers = [{{ thickness = 250.0, ior = 2.0 }}]
        substrate = {{ n = 0.2, k = 3.0 }}
        {noise}
        [[shape]]
        type = "quad"
        size = [2.0, 2.0]
        material = "oil"
        [[light]]
        type = "environment"
        radiance = 1.0
        spectrum = "E"
        "#
    )
}

/// Chromaticity (x, y) per pixel.
fn chroma(r: &RenderResult) -> Vec<(f64, f64)> {
    r.xyz
        .iter()
        .map(|p| {
            let s = (p[0] + p[1] + p[2]).max(1e-9) as f64;
            (p[0] as f64 / s, p[1] as f64 / s)
        })
        .collect()
}

#[test]
fn thickness_noise_varies_the_film_colour_and_vanishes_at_zero_amplitude() {
    let plain = run(&film_plate(""), RenderMode::SampleSolve, 4, 2);
    let zero = run(
        &film_plate("thickness_noise = { amplitude = 0.0, scale_mm = 200.0 }"),
        RenderMode::SampleSolve,
        4,
        2,
    );
    assert_eq!(bits(&plain), bits(&zero), "amplitude 0 must be the constant film");
    let varied = run(
        &film_plate("thickness_noise = { amplitude = 0.5, scale_mm = 200.0, octaves = 3 }"),
        RenderMode::SampleSolve,
        4,
        2,
    );
    // The plate reflects a constant environment through delta lobes: the images are noise-free,
    // so any change of colour comes from the thickness.
    let (a, b) = (chroma(&plain), chroma(&varied));
    let d: Vec<f64> = a.iter().zip(&b).map(|(p, q)| (p.0 - q.0).hypot(p.1 - q.1)).collect();
    let mean_change = d.iter().sum::<f64>() / d.len() as f64;
    let largest = d.iter().cloned().fold(0.0, f64::max);
    eprintln!("  chromaticity (x, y) change from the noise: mean {mean_change:.4}, largest {largest:.4}");
    // A just-noticeable chromaticity difference is about 0.005 (MacAdam ellipses).
    assert!(
        mean_change > 0.005 && largest > 0.02,
        "noise does not vary the colour: mean |Δxy| = {mean_change}, largest {largest}"
    );
    common::assert_no_validation_errors();
}
/// A transparent (k = 0) base: `coated_rough` takes it as an opaque dielectric (reflection only; the
/// light refracted into the base is absorbed there, docs/materials.md "Coated rough base"). Without film its
/// reflection is the rough dielectric's: a quad under a delta sun (NEE only, so the delta lobe and
/// the rough dielectric's transmission, which leaves through the quad's back, play no part) renders
/// the same mean Y in every mode. Measured (64 spp): 0.22749 / 0.22905 / 0.22572 (sample-solve /
/// coherent / pc-sampling), identical for both.
#[test]
fn film_free_dielectric_base_reflects_as_the_rough_dielectric() {
    let quad = |mat: &str| {
        format!(
            r#"
        [camera]
        position = [0, -2.0, 2.0]
        look_at = [0, 0, 0]
        fov = 30
        resolution = [16, 16]
        [[material]]
        name = "m"
        {mat}
        ior = 1.5
        sigma_h = 0.05
        psd = {{ type = "abc", b = 5.0, c = 3.0 }}
        [[shape]]
        type = "quad"
        size = [4.0, 4.0]
        material = "m"
        [[light]]
        type = "distant"
        direction = [0.0, -1.0, -1.0]
        angular_diameter = 0.0
        irradiance = 3.0
    "#
        )
    };
    let mean_y = |r: &RenderResult| r.xyz.iter().map(|p| p[1] as f64).sum::<f64>() / r.xyz.len() as f64;
    for mode in [RenderMode::SampleSolve, RenderMode::Coherent, RenderMode::PcSampling] {
        let d = mean_y(&run(&quad("type = \"rough_dielectric\""), mode, 64, 4));
        let c = mean_y(&run(
            &quad("type = \"coated_rough\"\n        layers = [{ thickness = 0.0, ior = 1.38 }]"),
            mode,
            64,
            4,
        ));
        println!("{mode:?}: rough dielectric Y = {d:.5}, coated_rough without film Y = {c:.5}");
        assert!(d > 0.05 && (c / d - 1.0).abs() < 1e-3, "{mode:?}: {c} vs {d}");
    }
    common::assert_no_validation_errors();
}
