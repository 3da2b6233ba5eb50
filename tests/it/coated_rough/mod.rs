//! The coated rough base (glsl/bsdf/coated_rough.glsl, docs/PHYSICS.md §6.5 "Coated rough base"):
//! chi-square tests of its samplers (coherent, pc-sampling, ray-optics) against their pdfs, the
//! white-furnace bound (a lossless film over a nearly perfect conductor reflects at most 1 and
//! close to its base), and the thickness noise of GLSL against its Rust reference.
mod render;
use crate::common;
use crate::common::kernel::MaterialKernels;
use common::chi_square::{self, SphereGrid};
use glint::bsdf_tables::thickness_noise;
use glint::layout::GpuMaterial;
use glint::scene::CoatedRough;
use glint::scene::{MaterialKind, Scene};

const SCENE: &str = r#"
    [camera]
    position = [0, 0, 3]
    look_at = [0, 0, 0]
    fov = 30
    resolution = [4, 4]
    [[material]]
    name = "oxide_on_gold"          # 0: Cu2O-like film on rough gold, narrow ABC lobe
    type = "coated_rough"
    ior = "au"
    layers = [{ thickness = 150.0, ior = 2.5 }]
    sigma_h = 0.05
    psd = { type = "abc", b = 5.0, c = 3.0 }
    thickness_noise = { amplitude = 0.3, scale_mm = 5.0, octaves = 4 }
    [[material]]
    name = "stack_on_copper"        # 1: two layers on rough copper, wide Gaussian lobe
    type = "coated_rough"
    ior = "cu"
    layers = [{ thickness = 90.0, ior = 1.45 }, { thickness = 60.0, ior = { n = 2.3, k = 0.02 } }]
    sigma_h = 0.08
    psd = { type = "gaussian", correlation_length = 1.0 }
    [[material]]
    name = "lossless_on_mirror"     # 2: lossless film on a nearly perfect conductor (R = 0.998)
    type = "coated_rough"
    ior = { n = 0.05, k = 10.0 }
    layers = [{ thickness = 200.0, ior = 1.5 }]
    sigma_h = 0.06
    psd = { type = "gaussian", correlation_length = 1.5 }
    [[shape]]
    type = "quad"
    size = [1, 1]
    material = "oxide_on_gold"
    [[light]]
    type = "environment"
    radiance = 1.0
"#;

/// The coated test kernel with the scene's materials bound.
struct Gpu {
    kernels: MaterialKernels,
    scene: Scene,
    packed: Vec<GpuMaterial>,
}

impl Gpu {
    fn new() -> Gpu {
        let scene = common::scene(SCENE);
        let (kernels, packed) = MaterialKernels::of_scene("coated", &scene);
        Gpu { kernels, scene, packed }
    }

    fn run(&mut self, input: &[[f32; 4]], threads: usize) -> Vec<[f32; 4]> {
        self.kernels.run("tests_coated_rough", input, threads, 2 * threads)
    }
}

/// The sampler form of the test kernel.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Form {
    /// coherent (σ_iso < 0) or pc-sampling (σ_iso ≥ 0) coated lobe
    Coated,
    Classical,
    /// the bare Harvey–Shack base (hs_sample)
    Bare,
    /// the bare Beckmann base (mf_sample)
    BareClassical,
}

fn form_code(f: Form) -> f32 {
    match f {
        Form::Coated => 0.0,
        Form::Classical => 1.0,
        Form::Bare => 2.0,
        Form::BareClassical => 3.0,
    }
}

fn dir(theta_deg: f64, phi_deg: f64) -> [f32; 3] {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    [(t.sin() * p.cos()) as f32, (t.sin() * p.sin()) as f32, t.cos() as f32]
}

#[allow(clippy::too_many_arguments)]
fn header(
    wo: [f32; 3],
    lambda: f32,
    mat: usize,
    mode: f32,
    seed: u32,
    sigma: f32,
    grid: (usize, usize),
    scale: f32,
    form: Form,
) -> Vec<[f32; 4]> {
    vec![
        [wo[0], wo[1], wo[2], lambda],
        [mat as f32, mode, f32::from_bits(seed), sigma],
        [grid.0 as f32, grid.1 as f32, scale, form_code(form)],
        [0.0; 4],
    ]
}

const GRID: SphereGrid = SphereGrid { n_cos: 64, n_phi: 64 };
const SAMPLES: usize = 1 << 18;

struct Chi {
    name: &'static str,
    mat: usize,
    theta: f64,
    sigma: f32,
    form: Form,
}

fn chi_square_one(g: &mut Gpu, c: &Chi, seed: u32) -> f64 {
    let wo = dir(c.theta, 30.0);
    let lambda = 550.0;
    // The thickness scale changes values, never the sampler: a non-unit scale checks that too.
    let h = |mode: f32| {
        header(
            wo,
            lambda,
            c.mat,
            mode,
            seed,
            c.sigma,
            (GRID.n_cos, GRID.n_phi),
            0.8,
            c.form,
        )
    };
    let samples = g.run(&h(0.0), SAMPLES);
    let cells = g.run(&h(2.0), GRID.cells());
    let n = SAMPLES as f64;
    let mut observed = vec![0.0; GRID.cells() + 2];
    let pmf = samples[1][2] as f64;
    for s in samples.chunks(2) {
        assert!(
            s[0].iter().chain(s[1].iter()).all(|v| v.is_finite()),
            "{}: non-finite {s:?}",
            c.name
        );
        match s[0][3] as u32 {
            0 => observed[GRID.cells() + 1] += 1.0,
            1 => observed[GRID.cell([s[0][0], s[0][1], s[0][2]])] += 1.0,
            _ => observed[GRID.cells()] += 1.0,
        }
    }
    let mut expected: Vec<f64> = cells.chunks(2).map(|v| v[0][0] as f64 * n).collect();
    let lobe_mass: f64 = expected.iter().sum::<f64>() / n;
    expected.push(pmf * n);
    // The pc-sampling and ray-optics draws have a sub-probability density (a ζ outside the
    // propagating disk, a direction that cannot leave the film): their failures are a cell with
    // the missing mass. The coherent draw does not fail (but for f32 edge cases): the failure
    // cell is left out, as the cell quadrature's 1e-4 error near the horizon would dominate it.
    let sub_probability = c.sigma >= 0.0 || c.form == Form::Classical;
    let failed = observed[GRID.cells() + 1];
    if sub_probability {
        expected.push(((1.0 - pmf - lobe_mass) * n).max(0.0));
    } else {
        assert!(failed < 1e-4 * n, "{}: {failed} failed samples", c.name);
        observed.pop();
    }
    assert!(
        pmf + lobe_mass < 1.0 + 2e-3,
        "{}: pdf + pmf integrate to {} (> 1)",
        c.name,
        pmf + lobe_mass
    );
    let r = chi_square::pearson(&observed, &expected, 5.0).unwrap_or_else(|e| panic!("{}: {e}", c.name));
    eprintln!(
        "  χ² {:<40} p = {:.4}  (χ² = {:.1}, dof {}, pooled {}, lobe mass {:.5}, specular pmf {:.4}, failed {})",
        c.name, r.p_value, r.statistic, r.dof, r.pooled, lobe_mass, pmf, failed
    );
    r.p_value
}

// SLOW: 8 configurations × 2^18 samples, 4,096 cells each.
#[test]
fn chi_square_coated_rough_samplers() {
    let mut g = Gpu::new();
    // pc-sampling's bound at 550 nm for the default C_src Ω_g = π · 0.025 sr: C_src Ω_g / λ².
    let pc = (std::f64::consts::PI * 0.025 / (0.55 * 0.55)) as f32;
    let configs = [
        Chi {
            name: "oxide/au coherent 0°",
            mat: 0,
            theta: 0.0,
            sigma: -1.0,
            form: Form::Coated,
        },
        Chi {
            name: "oxide/au coherent 45°",
            mat: 0,
            theta: 45.0,
            sigma: -1.0,
            form: Form::Coated,
        },
        Chi {
            name: "oxide/au coherent 75°",
            mat: 0,
            theta: 75.0,
            sigma: -1.0,
            form: Form::Coated,
        },
        Chi {
            name: "oxide/au pc-sampling 30°",
            mat: 0,
            theta: 30.0,
            sigma: pc,
            form: Form::Coated,
        },
        Chi {
            name: "stack/cu coherent 60°",
            mat: 1,
            theta: 60.0,
            sigma: -1.0,
            form: Form::Coated,
        },
        Chi {
            name: "stack/cu pc-sampling 10°",
            mat: 1,
            theta: 10.0,
            sigma: pc,
            form: Form::Coated,
        },
        Chi {
            name: "stack/cu ray-optics 30°",
            mat: 1,
            theta: 30.0,
            sigma: -1.0,
            form: Form::Classical,
        },
        Chi {
            name: "oxide/au ray-optics 70°",
            mat: 0,
            theta: 70.0,
            sigma: -1.0,
            form: Form::Classical,
        },
    ];
    chi_square::assert_family(
        &configs,
        |c| c.name.into(),
        |k, c| chi_square_one(&mut g, c, 0x1234 + k as u32),
    );
    common::assert_no_validation_errors();
}

/// Mean sample weight (the camera-side albedo at ω_o) and its standard error.
fn albedo(g: &mut Gpu, mat: usize, theta: f64, sigma: f32, form: Form, lambda: f32) -> (f64, f64) {
    let h = header(dir(theta, 0.0), lambda, mat, 0.0, 77, sigma, (0, 0), 1.0, form);
    let out = g.run(&h, SAMPLES);
    let w: Vec<f64> = out.chunks(2).map(|s| s[1][1] as f64).collect();
    let n = w.len() as f64;
    let mean = w.iter().sum::<f64>() / n;
    let var = w.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

#[test]
fn furnace_lossless_film_over_a_mirror() {
    let mut g = Gpu::new();
    let pc = (std::f64::consts::PI * 0.025 / (0.55 * 0.55)) as f32;
    for &(sigma, form) in &[(-1.0f32, Form::Coated), (pc, Form::Coated), (-1.0, Form::Classical)] {
        for &theta in &[0.0, 40.0, 70.0] {
            for &lambda in &[450.0f32, 600.0] {
                let (a, e) = albedo(&mut g, 2, theta, sigma, form, lambda);
                let base_form = if form == Form::Classical {
                    Form::BareClassical
                } else {
                    Form::Bare
                };
                let (b, eb) = albedo(&mut g, 2, theta, sigma, base_form, lambda);
                eprintln!(
                    "  furnace {form:?} σ_iso {sigma:.3} θ_o {theta:>4}° λ {lambda}: coated {a:.4} ± {e:.4}, base {b:.4} ± {eb:.4}, base × T² {:.4}",
                    b * (1.0 - common::fresnel_unpolarized(theta.to_radians().cos(), 1.5)).powi(2)
                );
                assert!(a <= 1.0 + 4.0 * e + 1e-3, "albedo {a} > 1");
                // First-order scatter through the film: the light that the film's top reflects back
                // toward the base is dropped (docs/materials.md "Coated rough base"), so the coated albedo is
                // about the base's times the two passes through the top, T(θ_o)² (the lobe is
                // narrow), give or take the film's interference; never above 1.
                let t = 1.0 - common::fresnel_unpolarized(theta.to_radians().cos(), 1.5);
                let want = b * t * t;
                assert!(
                    (a - want).abs() < 0.07,
                    "coated albedo {a}, expected ≈ base × T² = {want:.4}"
                );
            }
        }
    }
    common::assert_no_validation_errors();
}

#[test]
fn thickness_noise_glsl_matches_the_rust_reference() {
    let mut g = Gpu::new();
    let MaterialKind::CoatedRough(CoatedRough {
        thickness_noise: Some(noise),
        layers,
        ..
    }) = g.scene.materials[0].kind.clone()
    else {
        panic!("material 0 is a coated rough base with noise")
    };
    // The noise parameters follow the stack: offset = table_offset + HS tables + 2 + stack.
    let hs = glint::bsdf_tables::harvey_shack_table_len(true);
    let off = g.packed[0].table_offset as usize + hs + 2 + glint::bsdf_tables::thin_film::stack_len(layers.len());
    let mut input = header([0.0, 0.0, 1.0], 550.0, 0, 5.0, 0, -1.0, (0, 0), 1.0, Form::Coated);
    let n = 4096;
    let mut state = 0x9e37_79b9u32;
    let mut rnd = || {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        state as f32 / u32::MAX as f32 * 2.0 - 1.0
    };
    let pts: Vec<[f32; 3]> = (0..n).map(|_| [rnd() * 0.5, rnd() * 0.5, rnd() * 0.5]).collect();
    for p in &pts {
        input.push([p[0], p[1], p[2], f32::from_bits(off as u32)]);
    }
    let out = g.run(&input, n);
    let (mut max_scale, mut max_fbm, mut max_value) = (0.0f64, 0.0f64, 0.0f64);
    let (mut lo, mut hi) = (f32::MAX, f32::MIN);
    for (k, p) in pts.iter().enumerate() {
        let o = out[2 * k];
        let s = thickness_noise::thickness_scale(&noise, *p);
        let f = thickness_noise::fbm(*p, 4);
        let v = thickness_noise::value_noise(*p, 0);
        max_scale = max_scale.max((o[0] - s).abs() as f64);
        max_fbm = max_fbm.max((o[1] - f).abs() as f64);
        max_value = max_value.max((o[2] - v).abs() as f64);
        lo = lo.min(s);
        hi = hi.max(s);
    }
    eprintln!(
        "  noise GLSL − Rust: max |Δ scale| {max_scale:.2e}, |Δ fbm| {max_fbm:.2e}, |Δ value| {max_value:.2e}; scale range [{lo:.3}, {hi:.3}]"
    );
    assert!(max_scale < 2e-4 && max_fbm < 1e-5 && max_value < 1e-5);
    // The modulation is used: amplitude 0.3 spans most of [0.7, 1.3].
    assert!(lo < 0.85 && hi > 1.15, "scale range [{lo}, {hi}]");
    common::assert_no_validation_errors();
}
