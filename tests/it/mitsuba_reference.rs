//! glint against Mitsuba 3 (`scalar_spectral_polarized` physics, rendered with its
//! `llvm_ad_spectral_polarized` variant by tools/mitsuba_reference.py) on a Cornell-style box
//! with a Lambertian room, a smooth glass sphere and a rough gold sphere.
//!
//! Slow statistical test (~90 s on 2 cores): 8 independent glint passes of 32 spp give per-region means and
//! their standard errors; the reference EXR carries its own per-pixel variance of the mean, so
//! each region and channel is a two-sample z-test. Šidák-corrected for 6 regions × 3 channels at
//! a family-wise 1 %: |z| < 3.6.
//!
//! The rough gold sphere is Harvey–Shack (σ_h = 20 nm, Gaussian ℓ = 1 µm) in glint and Beckmann
//! microfacets (α = 0.06) in Mitsuba: different lobe shapes by design, so its region is checked
//! only to 10 % (reported in the output).
use crate::common;
use crate::common::cross_renderer::{compare, pass_layers, rect, report, Rect, Reference};
use glint::render::{render, Hooks};

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/mitsuba_cornell");

/// Pixel rectangles of the 96×96 image.
const REGIONS: [(&str, Rect); 7] = [
    ("back wall", rect(14, 40, 30, 66)),
    ("red wall", rect(20, 70, 2, 12)),
    ("green wall", rect(20, 70, 84, 94)),
    ("floor", rect(85, 95, 10, 86)),
    ("ceiling", rect(2, 8, 20, 76)),
    ("glass sphere", rect(62, 78, 22, 40)),
    ("gold sphere", rect(66, 80, 56, 70)),
];

#[test]
fn cornell_box_matches_mitsuba_per_region() {
    let reference = Reference::load(&std::path::Path::new(DIR).join("reference.exr"));
    let ctx = common::context();
    let scene = glint::scene::load(&std::path::Path::new(DIR).join("scene.toml")).unwrap();
    assert_eq!(
        (scene.camera.width, scene.camera.height),
        (reference.width, reference.height)
    );
    let passes: Vec<_> = (0..8)
        .map(|p| {
            let mut o = common::options(&scene);
            // A long render: the specialized kernels run it about 3x faster than the general ones
            // (mitsuba_reference took 352 s with the general kernels), which outweighs their creation.
            o.general_kernels = false;
            o.spp = 32;
            o.seed = 1000 + p;
            let r = render(&ctx, &scene, &o, Hooks::default()).unwrap();
            assert_eq!(r.dropped_samples, 0);
            pass_layers(&r)
        })
        .collect();
    let cells = compare(&reference, &passes, &REGIONS, &["R", "G", "B"]);
    let report = report(&cells);
    eprintln!("{report}");
    // The gold sphere's model differs by design (Harvey–Shack vs Beckmann). Every other region
    // must agree statistically. (The lamp's light that the near-specular gold reflects onto the
    // walls is manifold NEE's reflection chain, docs/manifold-nee.md; left to BSDF sampling it
    // arrived in rare, very bright samples, and the red wall's R sat 1.5–1.8 % below Mitsuba
    // with z ≈ −5 at 8 × 64 spp.)
    let failures: Vec<String> = cells
        .iter()
        .filter(|c| {
            if c.region == "gold sphere" {
                c.rel().abs() >= 0.10
            } else {
                c.z.abs() >= 3.6
            }
        })
        .map(|c| format!("{} {}", c.region, c.layer))
        .collect();
    assert!(
        failures.is_empty(),
        "regions disagree with Mitsuba: {failures:?}\n{report}"
    );
    common::assert_no_validation_errors();
}
