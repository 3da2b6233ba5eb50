//! White furnace per material: inside a uniform environment of radiance 1, a lossless
//! material renders 1 everywhere (within statistical error), an absorbing one at most 1.
use crate::common;
use glint::render::{render, Hooks, RenderResult};
use glint::scene::{Ior, MaterialKind, SampledSpectrum, Scene, SPECTRUM_SAMPLES};
use glint::scene::{RoughConductor, SmoothConductor, SmoothDielectric};

fn furnace(kind: impl Fn(&mut Scene) -> MaterialKind) -> Scene {
    let mut s = common::scene(&common::furnace_sphere_toml(32, 40.0, 6, "E"));
    s.materials[0].kind = kind(&mut s);
    s
}

fn constant_ior(s: &mut Scene, n: f32, k: f32) -> Ior {
    let i = s.spectra.len() as u32;
    s.spectra.push(SampledSpectrum(vec![n; SPECTRUM_SAMPLES]));
    s.spectra.push(SampledSpectrum(vec![k; SPECTRUM_SAMPLES]));
    Ior {
        n: i,
        k: i + 1,
        dispersive: false,
    }
}

fn run(s: &Scene, spp: u32, depth: u32) -> RenderResult {
    let ctx = common::context();
    let mut o = common::options(s);
    o.spp = spp;
    o.max_depth = depth;
    o.seed = 5;
    let r = render(&ctx, s, &o, Hooks::default()).unwrap();
    assert_eq!(r.dropped_samples, 0);
    common::assert_no_validation_errors();
    r
}

/// Every 4×4 region mean within 4.5σ of `expected` (plus `bias` for truncated paths).
fn assert_regions(r: &RenderResult, expected: f64, bias: f64, what: &str) {
    for (i, (m, sem)) in common::region_stats(r, 1, 4).into_iter().enumerate() {
        assert!(
            (m - expected).abs() <= 4.5 * sem + bias + 1e-4,
            "{what}: region {i}: Y = {m} ± {sem}, expected {expected}"
        );
    }
}

#[test]
fn smooth_glass_sphere_is_invisible_in_the_furnace() {
    // Lossless: every path ends in the environment (radiance 1) with weight 1 on average;
    // paths cut at depth 24 lose < 1e-3 (internal reflections have F ≤ ~0.2 except grazing).
    let s = furnace(|s| {
        MaterialKind::SmoothDielectric(SmoothDielectric {
            ior: constant_ior(s, 1.5, 0.0),
        })
    });
    let r = run(&s, 64, 24);
    assert_regions(&r, 1.0, 2e-3, "glass");
}

#[test]
fn smooth_conductor_reflects_at_most_everything() {
    // Gold-like η̃ = 0.29 + 2.39i: R ≈ 0.84 at normal incidence, → 1 at grazing.
    let s = furnace(|s| {
        MaterialKind::SmoothConductor(SmoothConductor {
            ior: constant_ior(s, 0.2917, 2.3914),
        })
    });
    let r = run(&s, 64, 4);
    let stats = common::region_stats(&r, 1, 4);
    // The centre regions see the sphere at incidence ≤ 30°, where R = 0.842053…0.841671
    // (fresnel_mueller.txt §3): within 4.5σ plus that spread.
    for i in [5usize, 6, 9, 10] {
        let (m, sem) = stats[i];
        assert!(
            (m - 0.842).abs() < 4.5 * sem + 2e-3,
            "centre region {i}: {m} ± {sem}, expected 0.842"
        );
    }
    for (i, (m, sem)) in stats.into_iter().enumerate() {
        assert!(m <= 1.0 + 4.5 * sem + 1e-4, "region {i}: {m} ± {sem} exceeds 1");
    }
    // A perfect conductor (κ → ∞ limit: η̃ = 0 + 1e4 i) reflects everything: furnace 1.
    let s = furnace(|s| {
        MaterialKind::SmoothConductor(SmoothConductor {
            ior: constant_ior(s, 0.0, 1e4),
        })
    });
    let r = run(&s, 16, 4);
    assert_regions(&r, 1.0, 1e-3, "perfect mirror");
}

#[test]
fn rough_perfect_conductor_furnace_is_one() {
    // Harvey–Shack V4 is energy conserving from the camera side too (docs/PHYSICS.md §6.4: albedo
    // 1 ± 2e-4 with M_R = I); a κ → ∞ conductor has M_R ≈ I. Two surfaces: ABC and Gaussian.
    use glint::scene::{Psd, RoughSurface};
    for psd in [
        Psd::Abc { b_um: 5.0, c: 3.0 },
        Psd::Gaussian {
            correlation_length_um: 1.0,
        },
    ] {
        let s = furnace(|s| {
            MaterialKind::RoughConductor(RoughConductor {
                ior: constant_ior(s, 0.0, 1e4),
                surface: RoughSurface { sigma_h_um: 0.1, psd },
            })
        });
        let r = run(&s, 32, 8);
        assert_regions(&r, 1.0, 3e-3, &format!("rough mirror {psd:?}"));
    }
}
