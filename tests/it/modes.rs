//! The render modes on one scene (docs/render-modes.md, docs/PHYSICS.md §4–§5):
//! - sample-solve, coherent and pc-sampling converge to the same image on rough conductors and
//!   Lambertian surfaces (a two-sample test over independent passes, per region);
//! - at equal spp, sample-solve has lower variance than coherent where the image depends on
//!   partial coherence (a sharp Harvey–Shack lobe under a small sun, §6.4);
//! - no mode writes a NaN or Inf anywhere on a stress scene (grazing views, TIR, tiny and huge
//!   lights, near-zero Ω).
//!
//! SLOW (statistical): about a minute on two cores; kept in CI.
use crate::common;
use glint::render::{render, Hooks, RenderResult};
use glint::scene::{RenderMode, Scene};

/// Rough gold (Gaussian PSD) and aluminium (ABC PSD), a thin Lambertian post and a Lambertian
/// floor under an area light, a 2° sun and a dim sky.
const AGREEMENT_SCENE: &str = r#"
    [camera]
    position = [0.0, 1.1, 2.8]
    look_at = [0.0, 0.35, 0.0]
    fov = 45.0
    resolution = [24, 24]
    [[material]]
    name = "floor"
    type = "lambertian"
    albedo = 0.5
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
    emission = { spectrum = "F11", scale = 6.0 }
    [[shape]]
    type = "quad"
    size = [4.0, 4.0]
    material = "floor"
    transform = { rotate = [-90, 0, 0] }
    [[shape]]
    type = "sphere"
    radius = 0.35
    subdivisions = 3
    material = "gold"
    transform = { translate = [-0.45, 0.35, 0.0] }
    [[shape]]
    type = "quad"
    size = [0.7, 0.7]
    material = "alu"
    transform = { rotate = [-55, 25, 0], translate = [0.5, 0.4, -0.1] }
    [[shape]]
    type = "cylinder"
    radius = 0.015
    height = 0.9
    segments = 12
    material = "floor"
    transform = { translate = [0.05, 0.45, 0.3] }
    [[shape]]
    type = "quad"
    size = [0.6, 0.6]
    material = "lamp"
    transform = { rotate = [90, 0, 0], translate = [0.2, 2.2, 0.6] }
    [[light]]
    type = "distant"
    direction = [0.4, -1.0, -0.5]
    angular_diameter = 2.0
    irradiance = 1.5
    [[light]]
    type = "environment"
    radiance = 0.1
"#;

fn run(s: &Scene, mode: RenderMode, spp: u32, seed: u64) -> RenderResult {
    let ctx = common::context();
    let mut o = common::options(s);
    // A long render: the specialized kernels run it about 3x faster than the general ones
    // (mitsuba_reference took 352 s with the general kernels), which outweighs their creation.
    o.general_kernels = false;
    o.spp = spp;
    o.seed = seed;
    o.max_depth = 5;
    o.mode = mode;
    let r = render(&ctx, s, &o, Hooks::default()).expect("render");
    assert_eq!(r.dropped_samples, 0, "{mode:?}: non-finite samples");
    r
}

/// Per region (blocks × blocks) and per pass: the mean of channel Y.
fn region_means(r: &RenderResult, blocks: u32) -> Vec<f64> {
    common::region_stats(r, 1, blocks).into_iter().map(|(m, _)| m).collect()
}

/// Mean and variance of the mean over independent passes, per region.
fn pass_statistics(s: &Scene, mode: RenderMode, passes: u32, spp: u32, blocks: u32, seed0: u64) -> Vec<(f64, f64)> {
    let per_pass: Vec<Vec<f64>> = (0..passes)
        .map(|p| region_means(&run(s, mode, spp, seed0 + 1000 * p as u64), blocks))
        .collect();
    let k = passes as f64;
    (0..per_pass[0].len())
        .map(|i| {
            let m = per_pass.iter().map(|v| v[i]).sum::<f64>() / k;
            let var = per_pass.iter().map(|v| (v[i] - m).powi(2)).sum::<f64>() / (k - 1.0);
            (m, var / k)
        })
        .collect()
}

#[test]
fn modes_agree_on_rough_conductors_and_lambertian_slow() {
    let s = common::scene(AGREEMENT_SCENE);
    let blocks = 4;
    let stats: Vec<(RenderMode, Vec<(f64, f64)>)> =
        [RenderMode::SampleSolve, RenderMode::Coherent, RenderMode::PcSampling]
            .into_iter()
            .map(|m| (m, pass_statistics(&s, m, 12, 4, blocks, 11)))
            .collect();
    let reference = &stats[0].1;
    assert!(reference.iter().all(|r| r.0 > 0.0), "every region lit: {reference:?}");
    // Welch z per region, two comparisons × 16 regions: |z| < 4.5 (two-sided p ≈ 7e-6 each),
    // plus 1% of the mean for the small, documented biases (Gaussian vs disk spread of the sun,
    // the pc bound's blur, the 10 mm² sourcing area).
    for (mode, st) in &stats[1..] {
        let zmax = reference
            .iter()
            .zip(st)
            .map(|(a, b)| ((a.0 - b.0) / (a.1 + b.1).sqrt().max(1e-12)).abs())
            .fold(0.0, f64::max);
        println!(
            "sample-solve vs {mode:?}: max |z| over {} regions = {zmax:.2}",
            st.len()
        );
        for (i, (a, b)) in reference.iter().zip(st).enumerate() {
            let z = (a.0 - b.0) / (a.1 + b.1).sqrt().max(1e-12);
            let allowed = 4.5 + 0.01 * a.0 / (a.1 + b.1).sqrt().max(1e-12);
            assert!(
                z.abs() < allowed,
                "{mode:?} region {i}: sample-solve {:.5} ± {:.5}, {mode:?} {:.5} ± {:.5} (z = {z:.2})",
                a.0,
                a.1.sqrt(),
                b.0,
                b.1.sqrt()
            );
        }
    }
    common::assert_no_validation_errors();
}

/// A rough aluminium plate with a narrow scatter lobe (Gaussian PSD, ℓ = 2.5 µm: ~2.8° rms at
/// 550 nm) and no specular part (σ_h = 0.15 µm: α ≈ 1e-5) reflecting a 3° sun into the camera,
/// on black: its appearance is the lobe convolved with the sun. The lobe is wide enough for the
/// solve to integrate the disk analytically (within 1 %, tests/it/disk_source.rs); a sharper
/// lobe sees the disk-sampled sun, as the coherent mode does.
const HIGHLIGHT_SCENE: &str = r#"
    [camera]
    position = [0.0, 0.0, 2.0]
    look_at = [0.0, 0.0, 0.0]
    fov = 5.0
    resolution = [16, 16]
    [[material]]
    name = "plate"
    type = "rough_conductor"
    ior = "al"
    sigma_h = 0.15
    psd = { type = "gaussian", correlation_length = 2.5 }
    [[shape]]
    type = "quad"
    size = [1.0, 1.0]
    material = "plate"
    [[light]]
    type = "distant"
    direction = [0.0, 0.0, -1.0]
    angular_diameter = 3.0
    irradiance = 1.0
"#;

#[test]
fn sample_solve_has_lower_variance_than_coherent_slow() {
    let s = common::scene(HIGHLIGHT_SCENE);
    // Pixel variance over independent passes of 2 spp, pooled over the image.
    let pixel_variance = |mode: RenderMode| -> (f64, f64) {
        let passes: Vec<RenderResult> = (0..10).map(|p| run(&s, mode, 2, 7 + 100 * p)).collect();
        let n = passes[0].xyz.len();
        let (mut var, mut mean) = (0.0, 0.0);
        for i in 0..n {
            let v: Vec<f64> = passes.iter().map(|r| r.xyz[i][1] as f64).collect();
            let m = v.iter().sum::<f64>() / v.len() as f64;
            var += v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64;
            mean += m;
        }
        (var / n as f64, mean / n as f64)
    };
    let (var_ss, mean_ss) = pixel_variance(RenderMode::SampleSolve);
    let (var_co, mean_co) = pixel_variance(RenderMode::Coherent);
    let ratio = var_co / var_ss;
    println!("coherent / sample-solve variance ratio: {ratio:.2} (means {mean_co:.4} vs {mean_ss:.4})");
    assert!(
        mean_ss > 0.05 && mean_co > 0.05,
        "the highlight is seen: {mean_ss} {mean_co}"
    );
    assert!((mean_ss / mean_co - 1.0).abs() < 0.1, "means {mean_ss} vs {mean_co}");
    assert!(ratio > 2.0, "variance ratio coherent / sample-solve = {ratio:.2}");
    common::assert_no_validation_errors();
}

/// Grazing camera over a rough dielectric and a conductor, a glass sphere (TIR), a tiny and a
/// huge sun, a near-delta sun, a tiny lamp and a huge lamp, and an environment.
const STRESS_SCENE: &str = r#"
    [camera]
    position = [0.0, 0.02, 3.0]
    look_at = [0.0, 0.0, 0.0]
    fov = 60.0
    resolution = [24, 16]
    [coherence]
    source_area = 1e-6
    max_solid_angle = 1e-9
    pc_solid_angle = 1e-9
    [[material]]
    name = "ground"
    type = "rough_dielectric"
    ior = 1.5
    sigma_h = 0.3
    psd = { type = "abc", b = 50.0, c = 1.5 }
    [[material]]
    name = "steel"
    type = "rough_conductor"
    ior = "fe"
    sigma_h = 0.001
    psd = { type = "gaussian", correlation_length = 200.0 }
    [[material]]
    name = "glass"
    type = "dielectric"
    ior = { cauchy = [1.5, 0.01] }
    [[material]]
    name = "chrome"
    type = "conductor"
    ior = "cr"
    [[material]]
    name = "matte"
    type = "lambertian"
    albedo = 0.9
    [[material]]
    name = "tiny_lamp"
    type = "lambertian"
    albedo = 0.0
    emission = { spectrum = "D65", scale = 1e6 }
    [[material]]
    name = "huge_lamp"
    type = "lambertian"
    albedo = 0.0
    emission = { spectrum = "A", scale = 0.5, two_sided = true }
    [[shape]]
    type = "quad"
    size = [20.0, 20.0]
    material = "ground"
    transform = { rotate = [-90, 0, 0] }
    [[shape]]
    type = "quad"
    size = [2.0, 2.0]
    material = "steel"
    transform = { rotate = [-89.9, 0, 0], translate = [0.0, 0.001, 1.0] }
    [[shape]]
    type = "sphere"
    radius = 0.3
    subdivisions = 3
    material = "glass"
    transform = { translate = [-0.5, 0.3, 0.0] }
    [[shape]]
    type = "sphere"
    radius = 0.2
    subdivisions = 2
    material = "chrome"
    transform = { translate = [0.5, 0.2, 0.0] }
    [[shape]]
    type = "box"
    size = [0.3, 0.3, 0.3]
    material = "matte"
    transform = { translate = [0.0, 0.15, -0.6] }
    [[shape]]
    type = "quad"
    size = [0.001, 0.001]
    material = "tiny_lamp"
    transform = { rotate = [90, 0, 0], translate = [0.0, 1.0, 0.0] }
    [[shape]]
    type = "quad"
    size = [30.0, 30.0]
    material = "huge_lamp"
    transform = { rotate = [90, 0, 0], translate = [0.0, 8.0, 0.0] }
    [[light]]
    type = "distant"
    direction = [0.0, -0.02, -1.0]
    angular_diameter = 0.0001
    irradiance = 3.0
    [[light]]
    type = "distant"
    direction = [0.3, -1.0, 0.0]
    angular_diameter = 170.0
    irradiance = 0.5
    [[light]]
    type = "distant"
    direction = [-0.2, -1.0, 0.1]
    irradiance = 1.0
    [[light]]
    type = "environment"
    radiance = 0.05
"#;

#[test]
fn every_mode_is_finite_on_the_stress_scene() {
    let s = common::scene(STRESS_SCENE);
    for mode in RenderMode::ALL {
        let r = run(&s, mode, 3, 3);
        assert!(
            r.xyz.iter().all(|p| p.iter().all(|x| x.is_finite() && *x >= -1e-3)),
            "{mode:?}: non-finite or negative pixel"
        );
        assert!(r.xyz.iter().any(|p| p[1] > 0.0), "{mode:?}: black image");
    }
    // Default coherence settings too (Ω_max = 0.025 sr, 10 mm²).
    let mut s2 = s.clone();
    s2.coherence = Default::default();
    let r = run(&s2, RenderMode::SampleSolve, 3, 4);
    assert!(r.xyz.iter().all(|p| p.iter().all(|x| x.is_finite())));
    common::assert_no_validation_errors();
}

/// A uniform environment of radiance 1 (luminance 1) and nothing else, seen at grazing angles: a
/// floor of a grating whose period (0.2 µm < λ/2) leaves only the zeroth order propagating, a
/// free-standing film of zero thickness (a sphere against the sky), and a rough conductor and a
/// rough dielectric at grazing incidence. Nothing emits, so no pixel may be brighter than the
/// sky; a zero-thickness film reflects nothing, so where the camera sees the sky through it the
/// image is the sky itself.
const GRAZING_FURNACE_SCENE: &str = r#"
    [camera]
    position = [0.0, 0.05, 4.0]
    look_at = [0.0, 0.3, 0.0]
    fov = 30.0
    resolution = [24, 16]
    [[material]]
    name = "grating"
    type = "grating"
    ior = "al"
    profile = "sinusoidal"
    period = 0.2
    height = 0.05
    direction = [1, 0, 0]
    [[material]]
    name = "bare_film"
    type = "thin_film"
    layers = [{ thickness = 0.0, ior = 1.33 }]
    [[material]]
    name = "rough_gold"
    type = "rough_conductor"
    ior = "au"
    sigma_h = 0.05
    psd = { type = "gaussian", correlation_length = 2.0 }
    [[material]]
    name = "frosted"
    type = "rough_dielectric"
    ior = 1.5
    sigma_h = 0.2
    psd = { type = "abc", b = 20.0, c = 2.0 }
    [[shape]]
    type = "quad"
    size = [20.0, 20.0]
    material = "grating"
    transform = { rotate = [-90, 0, 0] }
    [[shape]]
    type = "sphere"
    radius = 0.35
    subdivisions = 3
    material = "bare_film"
    transform = { translate = [0.0, 0.75, 0.0] }
    [[shape]]
    type = "sphere"
    radius = 0.25
    subdivisions = 3
    material = "rough_gold"
    transform = { translate = [-0.8, 0.25, 0.5] }
    [[shape]]
    type = "box"
    size = [0.4, 0.4, 0.4]
    material = "frosted"
    transform = { translate = [0.8, 0.2, 0.3] }
    [[light]]
    type = "environment"
    radiance = 1.0
    spectrum = "E"
"#;

#[test]
fn every_mode_is_energy_bounded_in_a_grazing_furnace() {
    let s = common::scene(GRAZING_FURNACE_SCENE);
    let (w, h) = (s.camera.width as usize, s.camera.height as usize);
    for mode in RenderMode::ALL {
        let r = run(&s, mode, 16, 5);
        assert!(
            r.xyz.iter().all(|p| p.iter().all(|x| x.is_finite() && *x >= -1e-4)),
            "{mode:?}: non-finite or negative pixel"
        );
        // Energy bound: every 4 × 4-block mean of Y at most the sky's 1, allowing 4.5 standard
        // errors (from the pixel spread within the block) and 1 % for the spectral estimator.
        let blocks = common::region_stats(&r, 1, 4);
        let worst = blocks
            .iter()
            .map(|(m, sem)| (m - 1.0) / (sem + 1e-6))
            .fold(f64::NEG_INFINITY, f64::max);
        let brightest = blocks.iter().map(|b| b.0).fold(0.0, f64::max);
        println!("{mode:?}: brightest block Y = {brightest:.4}, worst excess = {worst:.2} sem");
        for (i, (m, sem)) in blocks.iter().enumerate() {
            assert!(*m <= 1.01 + 4.5 * sem, "{mode:?} block {i}: Y = {m:.4} ± {sem:.4} > 1");
        }
        // Through the top half of the zero-thickness film onto the sky: the sky itself, in the
        // wave-optical modes because R = 0 and T = 1, in ray-optics because the incoherent stack
        // is lossless (R + T = 1) in a uniform sky. Within 4.5 standard errors (the sky's own
        // spectral noise) plus 1 %.
        let v: Vec<f64> = (h / 8..3 * h / 8)
            .flat_map(|y| (w / 2 - 2..w / 2 + 2).map(move |x| (y, x)))
            .map(|(y, x)| r.xyz[y * w + x][1] as f64)
            .collect();
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let sem = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
        println!("{mode:?}: Y through the bare film = {mean:.4} ± {sem:.4} over {n} pixels");
        assert!(
            (mean - 1.0).abs() < 0.01 + 4.5 * sem,
            "{mode:?}: the zero-thickness film shows: Y = {mean:.4} ± {sem:.4}"
        );
    }
    common::assert_no_validation_errors();
}
