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
use glint::render::{render, Hooks};

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/mitsuba_cornell");

/// (name, y0, y1, x0, x1) pixel rectangles of the 96×96 image.
const REGIONS: [(&str, u32, u32, u32, u32); 7] = [
    ("back wall", 14, 40, 30, 66),
    ("red wall", 20, 70, 2, 12),
    ("green wall", 20, 70, 84, 94),
    ("floor", 85, 95, 10, 86),
    ("ceiling", 2, 8, 20, 76),
    ("glass sphere", 62, 78, 22, 40),
    ("gold sphere", 66, 80, 56, 70),
];

fn region_mean(img: &[[f64; 3]], w: u32, r: (u32, u32, u32, u32)) -> [f64; 3] {
    let mut s = [0.0; 3];
    let mut n = 0.0;
    for y in r.0..r.1 {
        for x in r.2..r.3 {
            for c in 0..3 {
                s[c] += img[(y * w + x) as usize][c];
            }
            n += 1.0;
        }
    }
    s.map(|v| v / n)
}

#[test]
fn cornell_box_matches_mitsuba_per_region() {
    let (w, h, channels) = glint::film::read_exr_channels(&std::path::Path::new(DIR).join("reference.exr")).unwrap();
    let get = |name: &str| -> Vec<f32> {
        channels
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.clone())
            .unwrap_or_else(|| {
                panic!(
                    "reference.exr has no channel {name}: {:?}",
                    channels.iter().map(|c| &c.0).collect::<Vec<_>>()
                )
            })
    };
    let (rm, rv): (Vec<[f64; 3]>, Vec<[f64; 3]>) = {
        let m = [get("R"), get("G"), get("B")];
        let v = [get("var.R"), get("var.G"), get("var.B")];
        (
            (0..w * h)
                .map(|i| [m[0][i] as f64, m[1][i] as f64, m[2][i] as f64])
                .collect(),
            (0..w * h)
                .map(|i| [v[0][i] as f64, v[1][i] as f64, v[2][i] as f64])
                .collect(),
        )
    };
    let ctx = common::context();
    let scene = glint::scene::load(&std::path::Path::new(DIR).join("scene.toml")).unwrap();
    assert_eq!((scene.camera.width as usize, scene.camera.height as usize), (w, h));
    let passes = 8;
    let mut means: Vec<Vec<[f64; 3]>> = Vec::new();
    for p in 0..passes {
        let mut o = common::options(&scene);
        // A long render: the specialized kernels run it about 3x faster than the general ones
        // (mitsuba_reference took 352 s with the general kernels), which outweighs their creation.
        o.general_kernels = false;
        o.spp = 32;
        o.seed = 1000 + p;
        let r = render(&ctx, &scene, &o, Hooks::default()).unwrap();
        assert_eq!(r.dropped_samples, 0);
        let rgb = r.linear_srgb();
        let img: Vec<[f64; 3]> = rgb.iter().map(|p| p.map(|c| c as f64)).collect();
        means.push(
            REGIONS
                .iter()
                .map(|&(_, y0, y1, x0, x1)| region_mean(&img, w as u32, (y0, y1, x0, x1)))
                .collect(),
        );
    }
    let mut report = String::new();
    let mut failures = Vec::new();
    for (ri, &(name, y0, y1, x0, x1)) in REGIONS.iter().enumerate() {
        let npix = ((y1 - y0) * (x1 - x0)) as f64;
        let ref_mean = region_mean(&rm, w as u32, (y0, y1, x0, x1));
        let ref_var = region_mean(&rv, w as u32, (y0, y1, x0, x1)).map(|v| v / npix);
        for c in 0..3 {
            let vals: Vec<f64> = means.iter().map(|m| m[ri][c]).collect();
            let g = vals.iter().sum::<f64>() / passes as f64;
            let gvar = vals.iter().map(|v| (v - g).powi(2)).sum::<f64>() / ((passes - 1) as f64 * passes as f64);
            let z = (g - ref_mean[c]) / (gvar + ref_var[c]).sqrt();
            let rel = g / ref_mean[c] - 1.0;
            report += &format!(
                "{name:>12} {}: glint {g:.5} ± {:.5}  mitsuba {:.5} ± {:.5}  z {z:+.2}  rel {:+.2}%\n",
                ["R", "G", "B"][c],
                gvar.sqrt(),
                ref_mean[c],
                ref_var[c].sqrt(),
                100.0 * rel
            );
            // The gold sphere's model differs by design (Harvey–Shack vs Beckmann). Every other
            // region must agree statistically. (The lamp's light that the near-specular gold
            // reflects onto the walls is manifold NEE's reflection chain, docs/manifold-nee.md;
            // left to BSDF sampling it arrived in rare, very bright samples, and the red wall's R
            // sat 1.5–1.8 % below Mitsuba with z ≈ −5 at 8 × 64 spp.)
            let ok = if name == "gold sphere" {
                rel.abs() < 0.10
            } else {
                z.abs() < 3.6
            };
            if !ok {
                failures.push(format!("{name} {}", ["R", "G", "B"][c]));
            }
        }
    }
    eprintln!("{report}");
    assert!(
        failures.is_empty(),
        "regions disagree with Mitsuba: {failures:?}\n{report}"
    );
    common::assert_no_validation_errors();
}
