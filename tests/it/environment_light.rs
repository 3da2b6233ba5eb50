//! Image environment lights through the whole renderer: NEE samples the map by luminance and
//! MIS weighs it against BSDF sampling; both must give the analytic answers.
use crate::common;
use glint::scene::{EnvironmentMap, Scene};

fn with_map(mut s: Scene, width: u32, height: u32, texel: impl Fn(u32, u32) -> [f32; 3]) -> Scene {
    let rgb = (0..height)
        .flat_map(|y| (0..width).map(move |x| (x, y)))
        .map(|(x, y)| texel(x, y))
        .collect();
    let env = s.environment.as_mut().expect("scene has an environment");
    env.map = Some(EnvironmentMap {
        path: "generated".into(),
        width,
        height,
        rgb,
    });
    s
}

#[test]
fn white_map_furnace_is_one() {
    let ctx = common::context();
    // A furnace needs a uniform map: white on a non-square grid (the non-uniform case is the
    // analytic hemisphere test below).
    let s = with_map(
        common::scene(&common::furnace_sphere_toml(32, 45.0, 4, "D65")),
        16,
        8,
        |_, _| [1.0, 1.0, 1.0],
    );
    let r = common::render_scene(&ctx, &s, 64, 4, 9);
    for (i, (m, sem)) in common::region_stats(&r, 1, 4).into_iter().enumerate() {
        assert!((m - 1.0).abs() <= 4.5 * sem + 1e-4, "region {i}: Y = {m} ± {sem}");
    }
    common::assert_no_validation_errors();
}

#[test]
fn lambertian_plane_under_bright_upper_hemisphere() {
    // Upper hemisphere (θ < 90°) radiance 1, lower 0, plus a 50× brighter patch near the
    // zenith that dominates luminance sampling. A plane of albedo ρ facing +Y sees irradiance
    // E = π·1 + (patch) and reflects ρE/π. The patch: rows y < 2 of 32 (θ < 11.25°), all φ.
    let ctx = common::context();
    let text = r#"
        [camera]
        position = [0, 3, 0]
        look_at = [0, 0, 0]
        up = [0, 0, -1]
        fov = 20
        resolution = [24, 24]
        [[material]]
        name = "grey"
        type = "lambertian"
        albedo = 0.5
        [[shape]]
        type = "quad"
        size = [100.0, 100.0]
        material = "grey"
        transform = { rotate = [-90, 0, 0] }
        [[light]]
        type = "environment"
        radiance = 1.0
    "#;
    let (w, h) = (64u32, 32u32);
    let s = with_map(common::scene(text), w, h, |_, y| {
        if y < 2 {
            [50.0; 3]
        } else if y < h / 2 {
            [1.0; 3]
        } else {
            [0.0; 3]
        }
    });
    // E = ∫ L cosθ dω = π (1 − sin²θ_p) + 50 π sin²θ_p over the patch θ < θ_p = π·2/32.
    let sp2 = (std::f64::consts::PI * 2.0 / 32.0).sin().powi(2);
    let e = std::f64::consts::PI * ((1.0 - sp2) + 50.0 * sp2);
    let expected = 0.5 * e / std::f64::consts::PI;
    let r = common::render_scene(&ctx, &s, 64, 2, 4);
    for (i, (m, sem)) in common::region_stats(&r, 1, 4).into_iter().enumerate() {
        assert!(
            (m - expected).abs() <= 4.5 * sem + 1e-3 * expected,
            "region {i}: Y = {m} ± {sem}, expected {expected}"
        );
    }
    common::assert_no_validation_errors();
}
