//! A sun's disk seen in a Harvey–Shack highlight (docs/PHYSICS.md §5.3): the solve integrates
//! the disk analytically with a Gaussian stand-in only where the lobe is wide enough that the
//! stand-in errs by at most 1 % (src/scene/materials/surface.rs); a sharper lobe sees the
//! disk-sampled sun. Either way the highlight's profile equals the closed form, the lobe
//! convolved with the uniform disk, region by region:
//!
//!   L(w) ∝ Σ_λ ȳ(λ) R_F(λ) · (1/πR²) P(|w + σ_λ Z| < R),  σ_λ = √2 / (ℓ k_λ),
//!
//! for a camera and a sun on the normal of an aluminium plate (ω_o,xy = −w, ζ = k(ω_i,xy − w),
//! the Gaussian PSD's lobe N(0, 2/ℓ²) per axis in ζ, R = sin of the sun's half angle; the
//! BSDF's other factors are constant to < 0.1 % within 4° of the normal, and the specular
//! fraction α < 0.003 here). Before the bound, sample-solve integrated every such sun: the 12 µm
//! lobe's centre share is then the Gaussian stand-in's 0.291 against the closed form's 0.251.
//!
//! SLOW (statistical): about 25 s on two cores; kept in CI.
use crate::common;
use glint::render::{render, Hooks, RenderResult};
use glint::scene::RenderMode;

const RESOLUTION: u32 = 32;
const FOV_DEG: f64 = 8.0;
const SUN_DEG: f64 = 3.0;

fn scene(correlation_length: f64) -> String {
    format!(
        r#"
        [camera]
        position = [0.0, 0.0, 2.0]
        look_at = [0.0, 0.0, 0.0]
        fov = {FOV_DEG}
        resolution = [{RESOLUTION}, {RESOLUTION}]
        [[material]]
        name = "plate"
        type = "rough_conductor"
        ior = "al"
        sigma_h = 0.15
        psd = {{ type = "gaussian", correlation_length = {correlation_length} }}
        [[shape]]
        type = "quad"
        size = [4.0, 4.0]
        material = "plate"
        [[light]]
        type = "distant"
        direction = [0.0, 0.0, -1.0]
        angular_diameter = {SUN_DEG}
        irradiance = 1.0
        spectrum = 1.0
    "#
    )
}

/// e^(−x) I₀(x), x ≥ 0 (Abramowitz & Stegun 9.8.1–9.8.2, |ε| < 2e-7 relative).
fn i0e(x: f64) -> f64 {
    if x <= 3.75 {
        let t = (x / 3.75).powi(2);
        let i0 = 1.0
            + t * (3.5156229 + t * (3.0899424 + t * (1.2067492 + t * (0.2659732 + t * (0.0360768 + t * 0.0045813)))));
        i0 * (-x).exp()
    } else {
        let t = 3.75 / x;
        let p = 0.39894228
            + t * (0.01328592
                + t * (0.00225319
                    + t * (-0.00157565
                        + t * (0.00916281
                            + t * (-0.02057706 + t * (0.02635537 + t * (-0.01647633 + t * 0.00392377)))))));
        p / x.sqrt()
    }
}

/// P(|w + σZ| < R) for a 2D standard normal Z (the Rice distribution's CDF), by Simpson's rule.
fn rice_cdf(w: f64, sigma: f64, r: f64) -> f64 {
    let n = 400;
    let h = r / n as f64;
    let s2 = sigma * sigma;
    let f = |x: f64| x / s2 * (-(x - w) * (x - w) / (2.0 * s2)).exp() * i0e(x * w / s2);
    let mut sum = f(0.0) + f(r);
    for i in 1..n {
        sum += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * h / 3.0
}

/// The image's direction-cosine offset w of pixel (i, j) at sub-pixel (a, b) ∈ [0, 1)².
fn offset(i: u32, j: u32, a: f64, b: f64) -> f64 {
    let t = (FOV_DEG.to_radians() / 2.0).tan();
    let u = (2.0 * (i as f64 + a) / RESOLUTION as f64 - 1.0) * t;
    let v = (1.0 - 2.0 * (j as f64 + b) / RESOLUTION as f64) * t;
    ((u * u + v * v) / (1.0 + u * u + v * v)).sqrt()
}

/// The closed-form profile, up to a constant: per pixel, averaged over a 4 × 4 grid. The
/// radial profile is tabulated on 512 offsets and interpolated linearly (it is smooth on the
/// scale of the 12 µm lobe's 0.4° width at 380 nm; the table step is 0.014°).
fn closed_form(correlation_length: f64) -> Vec<f64> {
    let (n, k) = glint::spectral::ior::named_ior("al").unwrap();
    let cmf = glint::spectral::cmf::cie_cmf();
    let r = (SUN_DEG.to_radians() / 2.0).sin();
    let w_max = offset(0, 0, 0.0, 0.0) * 1.001;
    let nodes = 512;
    let mut table = vec![0.0; nodes + 1];
    for s in 0..41 {
        let lambda = 380.0 + 10.0 * s as f64;
        let i = (lambda - 380.0) as usize;
        assert_eq!(
            glint::spectral::grid::wavelength_nm(i),
            lambda as f32,
            "1 nm grid from 380 nm"
        );
        let eta = [n.0[i] as f64, k.0[i] as f64];
        let weight = cmf[i][1] as f64 * glint::bsdf_tables::harvey_shack::fresnel_reflectance(1.0, eta);
        let sigma = std::f64::consts::SQRT_2 / (correlation_length * std::f64::consts::TAU / (lambda * 1e-3));
        for (t, v) in table.iter_mut().enumerate() {
            *v += weight * rice_cdf(w_max * t as f64 / nodes as f64, sigma, r);
        }
    }
    let profile = |w: f64| {
        let x = (w / w_max * nodes as f64).min(nodes as f64 - 1e-9);
        let (i, f) = (x.floor() as usize, x.fract());
        table[i] * (1.0 - f) + table[i + 1] * f
    };
    let mut out = Vec::new();
    for j in 0..RESOLUTION {
        for i in 0..RESOLUTION {
            let mut v = 0.0;
            for sa in 0..4 {
                for sb in 0..4 {
                    v += profile(offset(i, j, (sa as f64 + 0.5) / 4.0, (sb as f64 + 0.5) / 4.0));
                }
            }
            out.push(v / 16.0);
        }
    }
    out
}

/// The share of the image's Y in the highlight's centre (|w| < R/2) and in the ring
/// R/2 ≤ |w| < R.
fn shares(profile: &[f64]) -> [f64; 2] {
    let r = (SUN_DEG.to_radians() / 2.0).sin();
    let total: f64 = profile.iter().sum();
    let mut s = [0.0; 2];
    for j in 0..RESOLUTION {
        for i in 0..RESOLUTION {
            let w = offset(i, j, 0.5, 0.5);
            let g = if w < r / 2.0 {
                0
            } else if w < r {
                1
            } else {
                continue;
            };
            s[g] += profile[(j * RESOLUTION + i) as usize] / total;
        }
    }
    s
}

/// The shares of the passes' pooled image, and their jackknife standard errors (leave one
/// pass out). The pooled image, not the mean of per-pass shares: the highlight's rare bright
/// samples make a short pass's share a biased estimate (+0.9 % at 32 spp, 0.0 % at 512).
fn pooled_shares(passes: &[Vec<f64>]) -> [(f64, f64); 2] {
    let pool = |skip: Option<usize>| -> Vec<f64> {
        let mut sum = vec![0.0; passes[0].len()];
        for (k, p) in passes.iter().enumerate() {
            if Some(k) != skip {
                sum.iter_mut().zip(p).for_each(|(a, b)| *a += b);
            }
        }
        sum
    };
    let all = shares(&pool(None));
    let leave: Vec<[f64; 2]> = (0..passes.len()).map(|k| shares(&pool(Some(k)))).collect();
    let n = passes.len() as f64;
    [0, 1].map(|g| {
        let m = leave.iter().map(|s| s[g]).sum::<f64>() / n;
        let var = (n - 1.0) / n * leave.iter().map(|s| (s[g] - m).powi(2)).sum::<f64>();
        (all[g], var.sqrt())
    })
}

fn render_passes(text: &str, mode: RenderMode, passes: u32, spp: u32) -> Vec<RenderResult> {
    let s = common::scene(text);
    let ctx = common::context();
    (0..passes)
        .map(|p| {
            let mut o = common::options(&s);
            // A long render: the specialized kernels run it about 3x faster than the general ones
            // (mitsuba_reference took 352 s with the general kernels), which outweighs their creation.
            o.general_kernels = false;
            o.spp = spp;
            o.seed = 17 + 1000 * p as u64;
            o.max_depth = 1;
            o.mode = mode;
            let r = render(ctx, &s, &o, Hooks::default()).expect("render");
            assert_eq!(r.dropped_samples, 0);
            r
        })
        .collect()
}

#[test]
fn sun_disk_highlight_matches_the_closed_form_profile_slow() {
    for (l, integrated) in [(12.0, false), (2.5, true)] {
        // Which way the solve goes is the material's bound (the sun's radius against it).
        let psd = glint::scene::materials::surface::Psd::Gaussian {
            correlation_length_um: l as f32,
        };
        let bound = psd.disk_radius_max(glint::scene::materials::surface::DISK_STAND_IN_ERROR);
        assert_eq!(
            bound >= (SUN_DEG.to_radians() / 2.0).sin(),
            integrated,
            "ℓ = {l}: bound {bound}"
        );
        let text = scene(l);
        let exact = shares(&closed_form(l));
        // The coherent mode (disk-sampled, exact in the mean) checks the closed form once.
        let modes: &[RenderMode] = if integrated {
            &[RenderMode::SampleSolve]
        } else {
            &[RenderMode::SampleSolve, RenderMode::Coherent]
        };
        for &mode in modes {
            // The disk-sampled highlight is noisy (rare bright samples); the integrated one is not.
            let (count, spp) = match (integrated, mode) {
                (true, _) => (4, 16),
                (false, RenderMode::SampleSolve) => (8, 64),
                _ => (8, 32),
            };
            let passes = render_passes(&text, mode, count, spp);
            let ys: Vec<Vec<f64>> = passes
                .iter()
                .map(|r| r.xyz.iter().map(|p| p[1] as f64).collect())
                .collect();
            let got = pooled_shares(&ys);
            for (g, name) in ["centre", "ring"].iter().enumerate() {
                let z = (got[g].0 - exact[g]) / got[g].1.max(1e-12);
                println!(
                    "ℓ = {l} µm ({}), {mode:?}: {name} share {:.4} ± {:.4}, closed form {:.4} (z = {z:.2})",
                    if integrated { "disk integrated" } else { "disk sampled" },
                    got[g].0,
                    got[g].1,
                    exact[g]
                );
                // Sampling noise, plus the stated 1 % bound where the stand-in is used.
                let allowed = 4.5 * got[g].1 + if integrated { 0.01 * exact[g] } else { 0.0 };
                assert!(
                    (got[g].0 - exact[g]).abs() < allowed,
                    "ℓ = {l}, {mode:?}, {name}: {:.4} ± {:.4} against the closed form {:.4}",
                    got[g].0,
                    got[g].1,
                    exact[g]
                );
            }
        }
    }
    common::assert_no_validation_errors();
}
