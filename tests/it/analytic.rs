//! Whole renders against closed forms, on lavapipe with validation:
//! white furnace (Y = 1 everywhere), a Lambertian plane under a distant light
//! (L = ρ E cosθ / π), and bit-identical determinism (also with the film in bands).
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
    let mut o = common::options(&s);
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
    // The film split into bands of 333 pixels (neither a row nor a wave): the same image, the
    // same sample counts and Stokes vectors, as one film buffer.
    o.stokes = true;
    let whole = glint::render::render(&ctx, &s, &o, Default::default()).unwrap();
    o.film_band_pixels = Some(333);
    let banded = glint::render::render(&ctx, &s, &o, Default::default()).unwrap();
    assert_eq!(bits(&whole), bits(&banded), "banded film changed the image");
    assert_eq!(whole.samples, banded.samples);
    assert!(banded.samples.iter().all(|&n| n == 2));
    let stokes_bits = |r: &glint::render::RenderResult| {
        r.stokes
            .as_ref()
            .unwrap()
            .iter()
            .flat_map(|p| p.map(f32::to_bits))
            .collect::<Vec<u32>>()
    };
    assert_eq!(stokes_bits(&whole), stokes_bits(&banded));
    o.stokes = false;
    o.film_band_pixels = None;
    o.seed = 12;
    let c = glint::render::render(&ctx, &s, &o, Default::default()).unwrap();
    assert_ne!(bits(&a), bits(&c), "a different seed must change the image");
    common::assert_no_validation_errors();
}

/// DCI 4K (8.8 M pixels, a 135 MiB film) exceeds one storage buffer on lavapipe (128 MiB):
/// the film is split into bands, and every pixel of both bands is sampled and sees the emitter.
#[test]
fn dci_4k_film_renders_in_bands() {
    let ctx = common::context();
    let s = common::scene(
        r#"
        [camera]
        position = [0, 0, 1]
        look_at = [0, 0, 0]
        fov = 20
        resolution = [4096, 2160]
        [[material]]
        name = "lamp"
        type = "lambertian"
        albedo = 0.0
        emission = { spectrum = "D65", scale = 1.0 }
        [[shape]]
        type = "quad"
        size = [10.0, 10.0]
        material = "lamp"
        "#,
    );
    let r = common::render_scene(&ctx, &s, 1, 1, 1);
    assert_eq!((r.width, r.height), (4096, 2160));
    // The premise: on lavapipe one buffer cannot hold this film.
    if ctx.info.name.contains("llvmpipe") {
        assert!(ctx.info.max_storage_buffer_range < 4096 * 2160 * 16);
    }
    assert!(r.samples.iter().all(|&n| n == 1), "every pixel gets its sample");
    // Each pixel's one sample is at its own wavelengths, so pixels differ; the bands' means
    // (4.5 M pixels each) agree to well under 1 %.
    assert!(r.xyz.iter().all(|p| p[1] > 0.0), "every pixel sees the emitter");
    let half = r.xyz.len() / 2;
    let mean = |px: &[[f32; 3]]| px.iter().map(|p| p[1] as f64).sum::<f64>() / px.len() as f64;
    let (top, bottom) = (mean(&r.xyz[..half]), mean(&r.xyz[half..]));
    assert!(
        (top / bottom - 1.0).abs() < 0.01,
        "top half Y {top}, bottom half {bottom}"
    );
    common::assert_no_validation_errors();
}
