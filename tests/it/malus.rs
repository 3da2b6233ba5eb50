//! Malus's law through the whole renderer: unpolarized sunlight reflected by smooth glass at
//! Brewster's angle is fully s-polarized; an ideal polarizer in front of the camera rotated
//! by θ from the s axis transmits cos²θ of it (docs/PHYSICS.md §1.4, §3.2).
use crate::common;
use glint::render::{render, Hooks};
use glint::scene::SmoothDielectric;
use glint::scene::{Ior, MaterialKind, SampledSpectrum, Scene};

/// Glass (n = 1.5) plane at y = 0 under a 6° sun at Brewster's angle; the camera looks along
/// the mirror direction with a 1° field of view, so every pixel sees the sun's reflection.
fn brewster_scene() -> Scene {
    let theta_b = 1.5f64.atan();
    let (s, c) = (theta_b.sin(), theta_b.cos());
    let text = format!(
        r#"
        [camera]
        position = [{px}, {py}, 0.0]
        look_at = [0, 0, 0]
        fov = 1.0
        resolution = [16, 16]
        [[material]]
        name = "glass"
        type = "lambertian"
        albedo = 0.5
        [[shape]]
        type = "quad"
        size = [20.0, 20.0]
        material = "glass"
        transform = {{ rotate = [-90, 0, 0] }}
        [[light]]
        type = "distant"
        direction = [{s}, {mc}, 0.0]
        angular_diameter = 6.0
        irradiance = 1.0
        spectrum = "E"
        "#,
        px = 5.0 * s,
        py = 5.0 * c,
        mc = -c
    );
    let mut scene = common::scene(&text);
    let n = scene.spectra.len() as u32;
    scene
        .spectra
        .push(SampledSpectrum(vec![1.5; glint::scene::SPECTRUM_SAMPLES]));
    scene
        .spectra
        .push(SampledSpectrum(vec![0.0; glint::scene::SPECTRUM_SAMPLES]));
    scene.materials[0].kind = MaterialKind::SmoothDielectric(SmoothDielectric {
        ior: Ior {
            n,
            k: n + 1,
            dispersive: false,
        },
    });
    scene
}

#[test]
fn brewster_reflection_follows_malus_law() {
    let ctx = common::context();
    let scene = brewster_scene();
    let mean_y = |polarizer: Option<f32>, stokes: bool| {
        let mut o = common::options(&scene);
        o.spp = 64;
        o.max_depth = 2;
        o.seed = 3;
        o.polarizer = polarizer;
        o.stokes = stokes;
        let r = render(&ctx, &scene, &o, Hooks::default()).unwrap();
        let y = r.xyz.iter().map(|p| p[1] as f64).sum::<f64>() / r.xyz.len() as f64;
        (y, r)
    };
    let (open, r) = mean_y(None, true);
    assert!(open > 0.0, "the sun's reflection must be visible");
    // Fully s-polarized along the image's right axis: S1 = S0, S2 = S3 = 0.
    let st = r.stokes.as_ref().unwrap();
    let s0: f64 = st.iter().map(|p| p[0] as f64).sum();
    let s1: f64 = st.iter().map(|p| p[1] as f64).sum();
    let s2: f64 = st.iter().map(|p| p[2] as f64).sum();
    let s3: f64 = st.iter().map(|p| p[3] as f64).sum();
    assert!(
        (s1 / s0 - 1.0).abs() < 2e-3,
        "degree of linear polarization {} (S2 {s2}, S3 {s3})",
        s1 / s0
    );
    assert!((s2 / s0).abs() < 2e-3 && (s3 / s0).abs() < 1e-6);
    // Radiance of the reflection: the unpolarized sun (S0 = L = E/(π sin²3°)) reflects R_s/2 with
    // R_s(θ_B) = 0.147929 (fresnel_mueller.txt §1). The noise (reflect/refract choice with
    // pmf F ≈ 0.074, and the hero wavelength) is estimated from the pixel spread: 4.5σ.
    let sun_radiance = 1.0 / (std::f64::consts::PI * 3.0f64.to_radians().sin().powi(2));
    let expected_open = sun_radiance * 0.147929 / 2.0;
    let (_, sem) = common::region_stats(&r, 1, 1)[0];
    assert!(
        (open - expected_open).abs() < 4.5 * sem,
        "reflected luminance {open} ± {sem}, expected {expected_open}"
    );
    let theta = [0.0f32, 30.0, 45.0, 60.0, 90.0];
    for t in theta {
        let (y, _) = mean_y(Some(t.to_radians()), false);
        let expected = open * (t as f64).to_radians().cos().powi(2);
        assert!(
            (y - expected).abs() <= 1e-3 * open,
            "polarizer at {t}°: {y} vs cos² law {expected}"
        );
    }
    common::assert_no_validation_errors();
}
