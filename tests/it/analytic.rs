//! Whole renders against closed forms, on lavapipe with validation:
//! white furnace (Y = 1 everywhere), a Lambertian plane under a distant light
//! (L = ρ E cosθ / π), and bit-identical determinism.
use crate::common;

/// Asserts every region mean is within `k` standard errors (plus a float floor) of `expected`.
fn assert_regions(r: &glint::render::RenderResult, expected: f64, k: f64, what: &str) {
    for (i, (m, sem)) in common::region_stats(r, 1, 4).into_iter().enumerate() {
        let tol = k * sem + 1e-4 * expected.abs();
        assert!(
            (m - expected).abs() <= tol,
            "{what}: region {i}: Y = {m} ± {sem}, expected {expected} (tolerance {tol})"
        );
    }
}

#[test]
fn white_furnace_lambertian_sphere_is_one_everywhere() {
    let ctx = common::context();
    let s = common::scene(&common::furnace_sphere_toml(48, 45.0, 4, "D65"));
    let r = common::render_scene(&ctx, &s, 64, 8, 7);
    assert_eq!(r.dropped_samples, 0);
    // 4.5σ per region, 16 regions: a false failure has probability < 1e-4.
    assert_regions(&r, 1.0, 4.5, "furnace");
    // D65 maps to sRGB (1,1,1): the image mean is grey 1.
    let rgb = r.linear_srgb();
    for c in 0..3 {
        let m: f64 = rgb.iter().map(|p| p[c] as f64).sum::<f64>() / rgb.len() as f64;
        assert!((m - 1.0).abs() < 0.03, "channel {c} mean {m}");
    }
    common::assert_no_validation_errors();
}

fn plane_under_sun(angular_diameter_deg: f64, theta_deg: f64, albedo: f64, irradiance: f64) -> String {
    let t = theta_deg.to_radians();
    // direction of travel: down and sideways, at θ from the normal (+Y)
    let (dx, dy) = (t.sin(), -t.cos());
    format!(
        r#"
        [camera]
        position = [0, 3, 0]
        up = [0, 0, -1]
        look_at = [0, 0, 0]
        fov = 30
        resolution = [32, 32]
        [[material]]
        name = "grey"
        type = "lambertian"
        albedo = {albedo}
        [[shape]]
        type = "quad"
        size = [40.0, 40.0]
        material = "grey"
        transform = {{ rotate = [-90, 0, 0] }}
        [[light]]
        type = "distant"
        direction = [{dx}, {dy}, 0.0]
        angular_diameter = {angular_diameter_deg}
        irradiance = {irradiance}
        spectrum = "D65"
        "#
    )
}

#[test]
fn lambertian_plane_under_distant_light_matches_rho_e_cos_over_pi() {
    let ctx = common::context();
    let (rho, e, theta) = (0.5, 2.0, 60.0f64);
    let expected = rho * e * theta.to_radians().cos() / std::f64::consts::PI;
    // A delta sun (NEE only) and a 4° sun (NEE + MIS with escaped BSDF rays).
    for diameter in [0.0, 4.0] {
        let s = common::scene(&plane_under_sun(diameter, theta, rho, e));
        let r = common::render_scene(&ctx, &s, 32, 4, 3);
        assert_regions(&r, expected, 4.5, &format!("sun diameter {diameter}°"));
    }
    common::assert_no_validation_errors();
}

#[test]
fn same_seed_gives_bit_identical_images() {
    let ctx = common::context();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/cornell.toml");
    let s = glint::scene::load(std::path::Path::new(path)).unwrap();
    let mut o = glint::render::RenderOptions::from_scene(&s);
    o.spp = 2;
    o.resolution = Some((40, 30));
    o.seed = 11;
    // Waves smaller than the image, so several waves and queue orders are exercised.
    o.wave_size = Some(512);
    let a = glint::render::render(&ctx, &s, &o, Default::default()).unwrap();
    let b = glint::render::render(&ctx, &s, &o, Default::default()).unwrap();
    let bits = |r: &glint::render::RenderResult| r.xyz.iter().flat_map(|p| p.map(f32::to_bits)).collect::<Vec<u32>>();
    assert_eq!(bits(&a), bits(&b));
    assert!(a.xyz.iter().any(|p| p[1] > 0.0), "image is black");
    o.seed = 12;
    let c = glint::render::render(&ctx, &s, &o, Default::default()).unwrap();
    assert_ne!(bits(&a), bits(&c), "a different seed must change the image");
    common::assert_no_validation_errors();
}
