//! `plastic` (docs/PHYSICS.md §6.9) against closed forms: a white plastic sphere passes the
//! white furnace; a flat plastic under a uniform sky has the directional albedo
//! F(θ) + (1 − F(θ)) ρ (1 − F̄ᵢ)/(1 − ρ F̄ᵢ) at 0°, 45° and 75°; a black-based plastic at
//! Brewster's angle reflects only s-polarized light.
use crate::common;
use glint::scene::RenderMode;

/// F̄ᵢ of a coat of index n, from the external mean reflectance by 1 − F̄ₑ = n² (1 − F̄ᵢ)
/// (Simpson's rule on the test's own Fresnel formula, not the renderer's).
fn mean_internal(n: f64) -> f64 {
    let steps = 2000;
    let h = 1.0 / steps as f64;
    let f = |mu: f64| {
        let (rs, rp) = common::fresnel_sp(mu, n);
        0.5 * (rs + rp) * 2.0 * mu
    };
    let mut s = f(0.0) + f(1.0);
    for i in 1..steps {
        s += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    let external = s * h / 3.0;
    1.0 - (1.0 - external) / (n * n)
}

/// A 60 × 60 m plastic floor (normal +y) seen at `theta_deg` from its normal through a 4° field
/// of view, under a uniform unit-luminance sky.
fn floor_scene(theta_deg: f64, albedo: f64, n: f64) -> String {
    let t = theta_deg.to_radians();
    let (y, z) = (4.0 * t.cos(), 4.0 * t.sin());
    format!(
        r#"
        [camera]
        position = [0, {y}, {z}]
        look_at = [0, 0, 0]
        up = [0, 0, -1]
        fov = 4
        resolution = [16, 16]
        [[material]]
        name = "plastic"
        type = "plastic"
        albedo = {albedo}
        ior = {n}
        [[shape]]
        type = "quad"
        size = [60.0, 60.0]
        material = "plastic"
        transform = {{ rotate = [-90, 0, 0] }}
        [[light]]
        type = "environment"
        radiance = 1.0
        spectrum = "E"
        "#
    )
}

/// cos θ at the floor for each pixel centre of `floor_scene(theta_deg, ..)`'s camera.
fn pixel_cosines(theta_deg: f64) -> Vec<f64> {
    let t = theta_deg.to_radians();
    let pos = [0.0, 4.0 * t.cos(), 4.0 * t.sin()];
    let len = (pos[1] * pos[1] + pos[2] * pos[2]).sqrt();
    let f = [0.0, -pos[1] / len, -pos[2] / len];
    // right = f × up (up = −z), normalized; up' = right × f.
    let r = {
        let c = [
            f[1] * -1.0 - f[2] * 0.0,
            f[2] * 0.0 - f[0] * -1.0,
            f[0] * 0.0 - f[1] * 0.0,
        ];
        let l = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        [c[0] / l, c[1] / l, c[2] / l]
    };
    let u = [
        r[1] * f[2] - r[2] * f[1],
        r[2] * f[0] - r[0] * f[2],
        r[0] * f[1] - r[1] * f[0],
    ];
    let tan_half = 2f64.to_radians().tan();
    let mut out = Vec::new();
    for y in 0..16 {
        for x in 0..16 {
            let (a, b) = (
                (2.0 * (x as f64 + 0.5) / 16.0 - 1.0) * tan_half,
                (1.0 - 2.0 * (y as f64 + 0.5) / 16.0) * tan_half,
            );
            let d = [0, 1, 2].map(|k| f[k] + a * r[k] + b * u[k]);
            let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            out.push((d[1] / l).abs());
        }
    }
    out
}

/// The image mean of `value(cos θ)` over the pixel centres.
fn image_mean(theta_deg: f64, value: impl Fn(f64) -> f64) -> f64 {
    let c = pixel_cosines(theta_deg);
    c.iter().map(|&x| value(x)).sum::<f64>() / c.len() as f64
}

#[test]
fn white_plastic_sphere_passes_the_white_furnace() {
    let text = common::furnace_sphere_toml(32, 45.0, 4, "E").replace(
        "type = \"lambertian\"\n        albedo = 1.0",
        "type = \"plastic\"\n        albedo = 1.0\n        ior = 1.6",
    );
    assert!(text.contains("plastic"));
    let r = common::render_text(&text, RenderMode::SampleSolve, 64, 8, 5);
    for (i, (m, sem)) in common::region_stats(&r, 1, 4).into_iter().enumerate() {
        assert!((m - 1.0).abs() <= 4.5 * sem + 2e-3, "region {i}: Y = {m} ± {sem}");
    }
    common::assert_no_validation_errors();
}

#[test]
fn flat_plastic_has_its_closed_form_directional_albedo() {
    let (rho, n) = (0.5, 1.5);
    let fi = mean_internal(n);
    for theta in [0.0f64, 45.0, 75.0] {
        let expect = image_mean(theta, |c| {
            let (rs, rp) = common::fresnel_sp(c, n);
            let f = 0.5 * (rs + rp);
            f + (1.0 - f) * rho * (1.0 - fi) / (1.0 - rho * fi)
        });
        for mode in [RenderMode::SampleSolve, RenderMode::RayOptics] {
            let r = common::render_text(&floor_scene(theta, rho, n), mode, 64, 3, 9);
            let y: Vec<f64> = r.xyz.iter().map(|p| p[1] as f64).collect();
            let mean = y.iter().sum::<f64>() / y.len() as f64;
            let sem = (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (y.len() * (y.len() - 1)) as f64).sqrt();
            println!(
                "plastic ρ = {rho}, n = {n}, θ = {theta}°, {}: Y = {mean:.5} ± {sem:.5}, closed form {expect:.5}",
                mode.name()
            );
            // The closed form averaged over the pixel centres' incidence angles (±2°).
            assert!(
                (mean - expect).abs() <= 4.0 * sem + 3e-3 * expect,
                "θ = {theta}: {mean} against {expect}"
            );
        }
    }
    common::assert_no_validation_errors();
}

/// With a black base only the coat reflects: Y = F(θ_B) and, at Brewster's angle, the light is
/// s-polarized: S₁/S₀ = ±1 (the sign is the frame's: s ⟂ the plane of incidence, which holds
/// the image's vertical here).
#[test]
fn black_plastic_at_brewster_reflects_s_polarized_light() {
    let n = 1.5f64;
    let theta = n.atan().to_degrees();
    let r = common::render_text_with(&floor_scene(theta, 0.0, n), RenderMode::SampleSolve, 16, 3, 2, |o| {
        o.stokes = true
    });
    let f = image_mean(theta, |c| {
        let (rs, rp) = common::fresnel_sp(c, n);
        0.5 * (rs + rp)
    });
    let mean_y = r.xyz.iter().map(|p| p[1] as f64).sum::<f64>() / r.xyz.len() as f64;
    // A black base draws only the mirror (docs/PHYSICS.md §6.9): no noise but the pixel jitter's.
    assert!((mean_y - f).abs() < 2e-3 * f, "Y = {mean_y}, F = {f}");
    let st = r.stokes.as_ref().unwrap();
    let s0: f64 = st.iter().map(|s| s[0] as f64).sum();
    let s1: f64 = st.iter().map(|s| s[1] as f64).sum();
    println!(
        "black plastic at Brewster ({theta:.2}°): Y = {mean_y:.5} (F = {f:.5}), S1/S0 = {:.4}",
        s1 / s0
    );
    assert!((s1 / s0).abs() > 0.99, "S1/S0 = {}", s1 / s0);
    common::assert_no_validation_errors();
}
