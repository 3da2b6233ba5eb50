//! Polarizing sheets through the whole renderer (docs/PHYSICS.md §6.10): a constant, unpolarized
//! environment seen through stacks of sheets in front of the camera. Every path is camera →
//! sheets (undeviated, pmf 1) → environment, so each pixel is exact up to the hero-wavelength
//! estimate of a flat spectrum (Russian roulette off): Malus's law ½cos²Δ, three polarizers' 1/8, a quarter-wave plate
//! making circular light, and the Stokes signs of the camera frame (x̂ = image right, ŷ = up).
use crate::common;
use glint::scene::RenderMode;

/// The camera at z = 3 looks down −z at the sheets (2 × 2 m quads at z = 2, 1.5, 1, …), each
/// `(axis angle from +x toward +y in degrees, extra fields)`; `flip` turns every sheet over.
fn stack(sheets: &[(f64, &str)], flip: bool) -> String {
    let mut text = String::from(
        r#"
        [camera]
        position = [0, 0, 3]
        look_at = [0, 0, 0]
        fov = 10
        resolution = [8, 8]
        [[light]]
        type = "environment"
        radiance = 1.0
        spectrum = "E"
        "#,
    );
    for (i, (deg, extra)) in sheets.iter().enumerate() {
        let (s, c) = deg.to_radians().sin_cos();
        text += &format!(
            "[[material]]\nname = \"sheet{i}\"\ntype = \"polarizer\"\naxis = [{c}, {s}, 0]\n{extra}\n\
             [[shape]]\ntype = \"quad\"\nsize = [2, 2]\nmaterial = \"sheet{i}\"\nflip_normals = {flip}\n\
             transform = {{ translate = [0, 0, {z}] }}\n",
            z = 2.0 - 0.5 * i as f64
        );
    }
    text
}

/// The image's mean luminance and Stokes vector (luminance-weighted), relative to S₀ of the
/// open environment (Y = 1).
fn render(sheets: &[(f64, &str)], flip: bool) -> [f64; 4] {
    // No Russian roulette: the sheets' deterministic paths keep their exact weights.
    let r = common::render_text_with(&stack(sheets, flip), RenderMode::SampleSolve, 16, 8, 5, |o| {
        o.stokes = true;
        o.rr_start_depth = 8;
    });
    let st = r.stokes.as_ref().unwrap();
    let n = st.len() as f64;
    let mut s = [0.0; 4];
    for p in st {
        for k in 0..4 {
            s[k] += p[k] as f64 / n;
        }
    }
    let y = common::mean_xyz(&r)[1];
    assert!((y - s[0]).abs() <= 1e-4 * y.max(1e-3), "Y {y} vs S0 {}", s[0]);
    s
}

fn assert_stokes(got: [f64; 4], want: [f64; 4], what: &str) {
    // A flat spectrum under flat sheets: the hero-wavelength estimate's spread only.
    let ok = got.iter().zip(want).all(|(g, w)| (g - w).abs() < 3e-3);
    assert!(ok, "{what}: Stokes {got:?}, expected {want:?}");
}

#[test]
fn sheets_follow_malus_law_and_make_circular_light() {
    let open = render(&[], false);
    assert_stokes(open, [1.0, 0.0, 0.0, 0.0], "no sheet");
    // One polarizer along +x (the image's right): half the light, S₁ = S₀.
    assert_stokes(render(&[(0.0, "")], false), [0.5, 0.5, 0.0, 0.0], "polarizer at 0°");
    // At 45° counter-clockwise seen from the camera (from x̂ toward ŷ): S₂ = S₀.
    assert_stokes(render(&[(45.0, "")], false), [0.5, 0.0, 0.5, 0.0], "polarizer at 45°");
    // Malus: the second sheet (nearer the light) at Δ from the first.
    for delta in [0.0f64, 30.0, 60.0, 90.0] {
        let got = render(&[(0.0, ""), (delta, "")], false);
        let t = 0.5 * delta.to_radians().cos().powi(2);
        assert_stokes(got, [t, t, 0.0, 0.0], &format!("crossed at {delta}°"));
    }
    // Crossed polarizers pass nothing; a third at 45° between them passes 1/8.
    assert_stokes(
        render(&[(90.0, ""), (45.0, ""), (0.0, "")], false),
        [0.125, -0.125, 0.0, 0.0],
        "0/45/90",
    );
    // Turned over, each sheet keeps its axis: the same light.
    assert_stokes(
        render(&[(90.0, ""), (45.0, ""), (0.0, "")], true),
        [0.125, -0.125, 0.0, 0.0],
        "0/45/90 flipped",
    );
    // x-linear light through a quarter-wave plate with its fast axis at 45°: (1, 0, 0, −1)/2
    // (polar/retarder.glsl's convention; S₃ = 2 Im(E_x* E_y)).
    let qwp = "cross_transmittance = 1.0\nretardance = 90";
    assert_stokes(
        render(&[(45.0, qwp), (0.0, "")], false),
        [0.5, 0.0, 0.0, -0.5],
        "quarter-wave plate",
    );
    // A half-wave plate at 22.5° turns x-linear light by 45°.
    let hwp = "cross_transmittance = 1.0\nretardance = 180";
    assert_stokes(
        render(&[(22.5, hwp), (0.0, "")], false),
        [0.5, 0.0, 0.5, 0.0],
        "half-wave plate",
    );
    // A partial polarizer: T∥ = 0.8, T⊥ = 0.2 passes ½(0.8 + 0.2) with S₁ = ½(0.8 − 0.2).
    assert_stokes(
        render(&[(0.0, "transmittance = 0.8\ncross_transmittance = 0.2")], false),
        [0.5, 0.3, 0.0, 0.0],
        "partial polarizer",
    );
    common::assert_no_validation_errors();
}
