//! Russian roulette under hero-wavelength MIS (docs/PHYSICS.md §2.2): the survival probability
//! q = clamp(β(λ₀), 0.05, 1) is left out of the MIS densities, which stays unbiased because the
//! weights still sum to one over the techniques (hero = λ_k) and the path divides by the q it
//! was actually sampled with. A closed room of Lambertian walls around two Harvey–Shack metals
//! (λ-dependent lobes: hero MIS on) is rendered with roulette from depth 3 and without it; the
//! per-pixel difference has mean zero.
use crate::common;
use glint::scene::RenderMode;

const ROOM: &str = r#"
    [camera]
    position = [0.0, 0.0, 0.9]
    look_at = [0.0, -0.2, 0.0]
    fov = 60.0
    resolution = [24, 24]
    [[material]]
    name = "wall"
    type = "lambertian"
    albedo = 0.7
    [[material]]
    name = "gold"
    type = "rough_conductor"
    ior = "au"
    sigma_h = 0.08
    psd = { type = "gaussian", correlation_length = 1.5 }
    [[material]]
    name = "alu"
    type = "rough_conductor"
    ior = "al"
    sigma_h = 0.04
    psd = { type = "abc", b = 4.0, c = 3.0 }
    [[material]]
    name = "lamp"
    type = "lambertian"
    albedo = 0.0
    emission = { spectrum = "D65", scale = 8.0 }
    [[shape]]
    type = "box"
    size = [2.0, 2.0, 2.0]
    flip_normals = true
    material = "wall"
    [[shape]]
    type = "sphere"
    radius = 0.35
    subdivisions = 3
    material = "gold"
    transform = { translate = [-0.3, -0.5, -0.3] }
    [[shape]]
    type = "quad"
    size = [0.8, 0.8]
    material = "alu"
    transform = { rotate = [-60, 30, 0], translate = [0.4, -0.5, -0.4] }
    [[shape]]
    type = "quad"
    size = [0.5, 0.5]
    material = "lamp"
    transform = { rotate = [90, 0, 0], translate = [0.0, 0.99, 0.0] }
"#;

#[test]
fn roulette_leaves_hero_wavelength_mis_unbiased_slow() {
    let render = |rr_start: u32| {
        common::render_text_with(ROOM, RenderMode::SampleSolve, 128, 8, 11, |o| {
            // A long render: the specialized kernels run it about 3x faster than the general ones
            // (mitsuba_reference took 352 s with the general kernels), which outweighs their creation.
            o.general_kernels = false;
            o.rr_start_depth = rr_start
        })
    };
    let with_rr = render(3);
    let without = render(100);
    // Per pixel and channel Y: the difference of two independent estimates of the same value.
    let d: Vec<f64> = with_rr
        .xyz
        .iter()
        .zip(&without.xyz)
        .map(|(a, b)| a[1] as f64 - b[1] as f64)
        .collect();
    let n = d.len() as f64;
    let mean = d.iter().sum::<f64>() / n;
    let var = d.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0);
    let z = mean / (var / n).sqrt();
    let mean_y = without.xyz.iter().map(|p| p[1] as f64).sum::<f64>() / n;
    println!(
        "mean Y without RR {mean_y:.5}, with RR − without {mean:+.5} (z = {z:+.2}, sd {:.5})",
        var.sqrt()
    );
    assert!(var > 0.0, "the two renders are identical: roulette never acted");
    // 4σ: a false failure has probability 6e-5.
    assert!(z.abs() < 4.0, "roulette biases the hero-MIS estimate: z = {z}");
    common::assert_no_validation_errors();
}
