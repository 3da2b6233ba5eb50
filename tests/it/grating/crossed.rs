//! Crossed (2D) gratings as a scene material (`crossed = { … }`, docs/PHYSICS.md §6.6: separable
//! e_mn = e_m e_n, orders from the vector grating equation with both axes; kernels specialized
//! with SPEC_FEATURE_CROSSED_GRATING). Under a small sun at normal incidence a camera at the direction of order (0, 1) or
//! (1, 1) at 550 nm sees that order's green, in every diffracting mode; the same grating without
//! its second axis is dark there; bad input names the field.
use crate::common;
use common::{mean_xyz, SUN_E as SUN};
use glint::scene::RenderMode;

/// A 2 × 2 grating quad (normal +z) seen from the unit direction `cam` at 10 m. The first axis is
/// 0.05 µm deep: at 0.1 µm its e₀ = J₀(a)² is near its zero at 522 nm and rises 3.4× across the
/// ±10 nm the view and the sun's disc admit, which makes order (0, 1)'s colour yellower than
/// 550 nm's by design (an f64 model of the window gives x = 0.312 there, 0.304 at 0.05 µm).
fn scene(cam: [f64; 3], crossed: &str) -> String {
    format!(
        r#"
        [camera]
        position = [{x}, {y}, {z}]
        look_at = [0.0, 0.0, 0.0]
        fov = 0.5
        resolution = [8, 8]
        [[material]]
        name = "grating"
        type = "grating"
        ior = "al"
        profile = "sinusoidal"
        period = 1.6
        height = 0.05
        direction = [1.0, 0.0, 0.0]
        {crossed}
        [[shape]]
        type = "quad"
        size = [2.0, 2.0]
        material = "grating"
        {SUN}
        "#,
        x = 10.0 * cam[0],
        y = 10.0 * cam[1],
        z = 10.0 * cam[2]
    )
}

const SECOND_AXIS: &str = r#"crossed = { period = 1.2, height = 0.1, profile = "sinusoidal" }"#;

/// The unit direction of order (m, n) at 550 nm for normal incidence: (m λ/Λ₁, n λ/Λ₂, z).
fn order_dir(m: f64, n: f64) -> [f64; 3] {
    let (x, y) = (m * 0.55 / 1.6, n * 0.55 / 1.2);
    [x, y, (1.0 - x * x - y * y).sqrt()]
}

/// The render test of the crossed kernels. Their cold lavapipe compile takes minutes (about 7
/// on two busy cores, the kernels' one-call-site structure, docs/how-it-works.md "lavapipe's compile time").
/// pc-sampling is checked for light only: its orders are widened by the 2.56° bound
/// (bsdf/grating_pc.glsl), so the view takes in ~100 nm of spectrum (as in grating_render.rs).
#[test]
fn crossed_orders_at_the_2d_grating_equation() {
    for (m, n) in [(0.0, 1.0), (1.0, 1.0)] {
        let cam = order_dir(m, n);
        let text = scene(cam, SECOND_AXIS);
        for mode in [RenderMode::SampleSolve, RenderMode::Coherent, RenderMode::PcSampling] {
            let xyz = mean_xyz(&common::render_text(&text, mode, 256, 2, 5));
            let sum = xyz[0] + xyz[1] + xyz[2];
            let (x, y) = (xyz[0] / sum, xyz[1] / sum);
            println!("order ({m}, {n}), {mode:?}: Y = {:.4}, xy = ({x:.4}, {y:.4})", xyz[1]);
            assert!(xyz[1] > 0.01, "order ({m}, {n}) {mode:?}: dark, Y = {}", xyz[1]);
            if mode == RenderMode::PcSampling {
                continue;
            }
            assert!(
                (x - 0.3016).abs() < 0.05 && (y - 0.6923).abs() < 0.05,
                "order ({m}, {n}) {mode:?}: colour xy = ({x}, {y}), expected 550 nm's (0.3016, 0.6923)"
            );
        }
        // Without the second axis nothing leaves toward an order with n ≠ 0.
        let flat = mean_xyz(&common::render_text(&scene(cam, ""), RenderMode::SampleSolve, 64, 2, 5));
        println!("order ({m}, {n}) without the second axis: Y = {:.2e}", flat[1]);
        assert!(flat[1] < 1e-4, "1D grating lights order ({m}, {n}): Y = {}", flat[1]);
    }
    common::assert_no_validation_errors();
}

#[test]
fn crossed_axis_errors_name_the_field() {
    for (bad, field) in [
        ("crossed = { period = -1.0, height = 0.1 }", "crossed.period"),
        (
            "crossed = { period = 1.0, height = 0.1, profile = \"wavy\" }",
            "crossed.profile",
        ),
        ("crossed = { period = 1.0, height = 0.1, angle = 0.0 }", "crossed.angle"),
        ("crossed = { period = 1.0, height = 0.1, duty = 2.0 }", "crossed.duty"),
    ] {
        let e = glint::scene::load_str(&scene(order_dir(0.0, 1.0), bad), std::path::Path::new("x.toml"))
            .err()
            .unwrap_or_else(|| panic!("{bad} accepted"))
            .to_string();
        println!("{e}");
        assert!(
            e.contains("x.toml:") && e.contains(&format!("material[0].{field}")),
            "{e}"
        );
    }
    let e = glint::scene::load_str(
        &scene(order_dir(0.0, 1.0), "crossed = { period = 1.0 }"),
        std::path::Path::new("x.toml"),
    )
    .err()
    .expect("missing height accepted")
    .to_string();
    println!("{e}");
    assert!(e.contains("x.toml:") && e.contains("height"), "{e}");
}
