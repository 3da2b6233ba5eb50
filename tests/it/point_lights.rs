//! Point and spot lights (docs/PHYSICS.md §4.1): a Lambertian floor's radiance against the
//! closed form ρ I f(θ) cos θ_x / (π r²) pixel block by pixel block, darkness beyond a spot's
//! cutoff, and a plastic floor under a far point light against the distant light of the same
//! irradiance in every mode.
use crate::common;
use glam::DVec3;
use glint::scene::{RenderMode, Spot, SpotFalloff};

const RES: u32 = 48;
const FOV_DEG: f64 = 40.0;
const CAMERA_HEIGHT: f64 = 3.0;
const ALBEDO: f64 = 0.5;

/// A floor (y = 0, normal +y) of `material` seen from straight above, lit by `light`.
fn floor_scene(material: &str, light: &str) -> String {
    format!(
        r#"
        [camera]
        position = [0, {CAMERA_HEIGHT}, 0]
        up = [0, 0, -1]
        look_at = [0, 0, 0]
        fov = {FOV_DEG}
        resolution = [{RES}, {RES}]
        [[material]]
        name = "floor"
        {material}
        [[shape]]
        type = "quad"
        size = [40.0, 40.0]
        material = "floor"
        transform = {{ rotate = [-90, 0, 0] }}
        [[light]]
        {light}
        "#
    )
}

/// The floor point seen through image position (px + jx, py + jy) (generate.comp's camera:
/// right = +x, up = −z).
fn floor_point(px: f64, py: f64) -> DVec3 {
    let t = (0.5 * FOV_DEG).to_radians().tan();
    let nx = 2.0 * px / RES as f64 - 1.0;
    let ny = 1.0 - 2.0 * py / RES as f64;
    DVec3::new(CAMERA_HEIGHT * nx * t, 0.0, -CAMERA_HEIGHT * ny * t)
}

/// Y radiance of the Lambertian floor at x under a light of intensity `i` at `pos` (D65: Y = 1
/// per unit of the spectrum), with the spot's falloff.
fn closed_form(x: DVec3, pos: DVec3, i: f64, spot: Option<&Spot>) -> f64 {
    let v = pos - x;
    let r2 = v.length_squared();
    let cos_x = v.y / r2.sqrt();
    let f = spot.map_or(1.0, |s| {
        s.factor((-v.normalize()).dot(s.direction.as_dvec3()) as f32) as f64
    });
    ALBEDO / std::f64::consts::PI * i * f * cos_x.max(0.0) / r2
}

/// Renders the Lambertian floor under `light` and checks each 6 × 6 block of pixels against the
/// closed form averaged over 8 × 8 positions per pixel: the block's mean ratio rendered/expected
/// within 4.5 standard errors (from the ratios' scatter) plus 0.3 %, and pixels whose whole
/// footprint lies beyond a spot's cutoff exactly black.
fn check_floor(light: &str, pos: DVec3, intensity: f64, spot: Option<Spot>) {
    let s = common::scene(&floor_scene(
        &format!("type = \"lambertian\"\nalbedo = {ALBEDO}"),
        light,
    ));
    assert_eq!(s.point_lights.len(), 1);
    let loaded = s.point_lights[0].spot;
    assert_eq!(loaded.is_some(), spot.is_some());
    if let (Some(a), Some(b)) = (&loaded, &spot) {
        assert!(a.direction.abs_diff_eq(b.direction, 1e-6) && a.cutoff == b.cutoff && a.beam_width == b.beam_width);
        assert_eq!(a.falloff, b.falloff);
    }
    let spot = loaded;
    let r = common::render_scene(common::context(), &s, 64, 2, 11);
    assert_eq!(r.dropped_samples, 0);
    let n = RES as usize;
    let mut expected = vec![0.0; n * n];
    let mut dark = vec![true; n * n];
    for py in 0..n {
        for px in 0..n {
            let mut sum = 0.0;
            for k in 0..64 {
                let (jx, jy) = ((k % 8) as f64 + 0.5, (k / 8) as f64 + 0.5);
                let x = floor_point(px as f64 + jx / 8.0, py as f64 + jy / 8.0);
                sum += closed_form(x, pos, intensity, spot.as_ref());
            }
            expected[py * n + px] = sum / 64.0;
            // Dark: no light anywhere on the footprint widened by a quarter pixel.
            for k in 0..144 {
                let (jx, jy) = ((k % 12) as f64 / 11.0 * 1.5 - 0.25, (k / 12) as f64 / 11.0 * 1.5 - 0.25);
                let x = floor_point(px as f64 + jx, py as f64 + jy);
                dark[py * n + px] &= closed_form(x, pos, intensity, spot.as_ref()) == 0.0;
            }
        }
    }
    let (mut blocks, mut lit, mut black) = (0, 0, 0);
    for by in 0..n / 6 {
        for bx in 0..n / 6 {
            let mut ratios = Vec::new();
            for py in by * 6..by * 6 + 6 {
                for px in bx * 6..bx * 6 + 6 {
                    let i = py * n + px;
                    let y = r.xyz[i][1] as f64;
                    assert!(y.is_finite() && y >= 0.0, "pixel ({px}, {py}): {y}");
                    if dark[i] {
                        assert_eq!(y, 0.0, "pixel ({px}, {py}) lies beyond the cutoff");
                        black += 1;
                    } else if expected[i] > 1e-3 * intensity {
                        ratios.push(y / expected[i]);
                    }
                }
            }
            if ratios.len() < 12 {
                continue;
            }
            let m = ratios.iter().sum::<f64>() / ratios.len() as f64;
            let var = ratios.iter().map(|q| (q - m) * (q - m)).sum::<f64>() / (ratios.len() - 1) as f64;
            let sem = (var / ratios.len() as f64).sqrt();
            assert!(
                (m - 1.0).abs() <= 4.5 * sem + 3e-3,
                "{light}: block ({bx}, {by}): rendered/expected = {m:.5} ± {sem:.5}"
            );
            blocks += 1;
            lit += ratios.len();
        }
    }
    assert!(blocks >= 12 && lit >= 400, "{blocks} blocks, {lit} lit pixels");
    if spot.is_some() {
        assert!(black >= 200, "{black} black pixels beyond the cutoff");
    }
}

#[test]
fn lambertian_floor_under_point_and_spot_lights_matches_the_closed_form() {
    let pos = DVec3::new(0.3, 1.0, -0.2);
    check_floor(
        "type = \"point\"\nposition = [0.3, 1.0, -0.2]\nintensity = 2.0",
        pos,
        2.0,
        None,
    );
    // A tilted spot, with each falloff; the cone's edge crosses the image.
    let axis = DVec3::new(0.3, -1.0, 0.1).normalize();
    for (name, falloff) in [("angle", SpotFalloff::Angle), ("cosine", SpotFalloff::Cosine)] {
        let spot = Spot {
            direction: axis.as_vec3(),
            cutoff: 25f32.to_radians(),
            beam_width: 12f32.to_radians(),
            falloff,
        };
        check_floor(
            &format!(
                "type = \"spot\"\nposition = [-0.2, 1.2, 0.1]\ndirection = [0.3, -1.0, 0.1]\nintensity = 3.0\n\
                 cutoff_angle = 25\nbeam_width = 12\nfalloff = \"{name}\""
            ),
            DVec3::new(-0.2, 1.2, 0.1),
            3.0,
            Some(spot),
        );
    }
    common::assert_no_validation_errors();
}

/// A point light 1000 m away along θ = 40° with I = E d² lights the floor as the distant light of
/// irradiance E does (the irradiance differs by ~1e-3 across the image, linearly, so the image
/// means agree to ~1e-6): a plastic floor (Fresnel-Mueller coat, polarizing) in every mode.
#[test]
fn far_point_light_is_the_distant_light_of_the_same_irradiance_in_every_mode() {
    let (e, d, theta) = (2.0f64, 1000.0f64, 40f64.to_radians());
    let to_light = DVec3::new(theta.sin(), theta.cos(), 0.0);
    let p = to_light * d;
    let plastic = "type = \"plastic\"\nalbedo = 0.6\nior = 1.5";
    let point = floor_scene(
        plastic,
        &format!(
            "type = \"point\"\nposition = [{}, {}, {}]\nintensity = {}",
            p.x,
            p.y,
            p.z,
            e * d * d
        ),
    );
    let distant = floor_scene(
        plastic,
        &format!(
            "type = \"distant\"\ndirection = [{}, {}, 0.0]\nirradiance = {e}",
            -to_light.x, -to_light.y
        ),
    );
    for mode in [
        RenderMode::SampleSolve,
        RenderMode::Coherent,
        RenderMode::PcSampling,
        RenderMode::RayOptics,
    ] {
        let a = common::mean_xyz(&common::render_text(&point, mode, 8, 2, 5));
        let b = common::mean_xyz(&common::render_text(&distant, mode, 8, 2, 5));
        common::assert_means_agree(a, b, 1e-3, 0.01, &format!("{mode:?}: point vs distant"));
    }
    common::assert_no_validation_errors();
}
