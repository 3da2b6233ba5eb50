//! glint against Mitsuba 3 on Mitsuba XML scenes, both renderers reading the same file
//! (tests/data/mitsuba_xml/*/scene.xml; the references are Mitsuba's renders of them by
//! tools/mitsuba_xml_reference.py with `scalar_spectral_polarized`, 8 passes of 1024 spp, their
//! per-pixel variances included). Per region and layer a two-sample z-test, Šidák-corrected to
//! a family-wise 1 % per scene.
//!
//! Slow statistical tests (on 2 cores: the Brewster and material-preview scenes ~15 s each, the
//! Cornell box ~85 s with its specialized kernels): 8 glint passes per scene give glint's
//! standard errors; small images (48 pixels wide).
use crate::common;
use crate::common::cross_renderer::{compare, pass_layers, rect, report, z_bound, Cell, Rect, Reference};
use glint::render::{render, Hooks};
use std::path::{Path, PathBuf};

fn dir(scene: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/mitsuba_xml")
        .join(scene)
}

/// Renders `scene`'s XML in 8 independent passes of `spp` and compares `regions` × `layers`
/// with its reference: a cell agrees when |z| is within the Šidák bound, or when it is within
/// `systematic` (relative) of the reference, for a known difference of the two renderers'
/// conventions that the scene cannot avoid; `by_design` names regions whose model differs on
/// purpose, checked to a relative bound alone.
fn check(
    scene: &str,
    spp: u32,
    stokes: bool,
    regions: &[(&'static str, Rect)],
    layers: &[&'static str],
    systematic: f64,
    by_design: &[(&str, f64)],
) -> Vec<Cell> {
    let reference = Reference::load(&dir(scene).join("reference.exr"));
    let imported = glint::scene::import::import_by_extension(&dir(scene).join("scene.xml"), &[])
        .expect("an XML scene")
        .unwrap_or_else(|e| panic!("{e}"));
    let s = imported.scene;
    assert_eq!((s.camera.width, s.camera.height), (reference.width, reference.height));
    let ctx = common::context();
    let passes: Vec<_> = (0..8u64)
        .map(|p| {
            let mut o = common::options(&s);
            // Long renders: the specialized kernels (tests/it/mitsuba_reference.rs).
            o.general_kernels = spp < 64;
            o.spp = spp;
            o.seed = 2000 + p;
            o.stokes = stokes;
            let r = render(&ctx, &s, &o, Hooks::default()).unwrap();
            assert_eq!(r.dropped_samples, 0);
            pass_layers(&r)
        })
        .collect();
    let cells = compare(&reference, &passes, regions, layers);
    let bound = z_bound(0.01, cells.len());
    let text = report(&cells);
    eprintln!("{scene}: |z| bound {bound:.2}\n{text}");
    let failures: Vec<String> = cells
        .iter()
        .filter(|c| match by_design.iter().find(|(r, _)| *r == c.region) {
            Some((_, rel)) => c.rel().abs() >= *rel,
            None => !(c.z.abs() < bound || c.rel().abs() < systematic),
        })
        .map(|c| format!("{} {}", c.region, c.layer))
        .collect();
    assert!(
        failures.is_empty(),
        "{scene}: regions disagree with Mitsuba: {failures:?}\n{text}"
    );
    common::assert_no_validation_errors();
    cells
}

/// Black glass at Brewster's angle seen through three polarizer sheets (θ = 0°, 90°, 45°) and
/// open sky above: the importer's sheet axes, glint's Fresnel Mueller matrices and the sensor's
/// Stokes frame against Mitsuba's, S₀–S₃.
#[test]
fn polarizers_over_brewster_glass_match_mitsuba() {
    // 48 × 32: the sheets fill the lower half, 16 columns each (their seams excluded).
    let regions = [
        ("open sky glass", rect(2, 14, 4, 44)),
        ("sheet 0°", rect(18, 30, 2, 14)),
        ("sheet 90°", rect(18, 30, 18, 30)),
        ("sheet 45°", rect(18, 30, 34, 46)),
    ];
    check(
        "brewster",
        16,
        true,
        &regions,
        &["R", "G", "B", "S1", "S2", "S3"],
        0.0,
        &[],
    );
}

/// A Cornell box with diffuse walls, a glass sphere and a rough gold sphere.
#[test]
fn cornell_box_xml_matches_mitsuba() {
    let regions = [
        ("back wall", rect(10, 24, 12, 36)),
        ("red wall", rect(10, 38, 1, 7)),
        ("green wall", rect(10, 38, 41, 47)),
        ("floor", rect(42, 48, 4, 44)),
        ("ceiling", rect(0, 4, 8, 40)),
        ("glass sphere", rect(29, 37, 13, 21)),
        ("gold sphere", rect(29, 37, 27, 34)),
    ];
    // Beckmann α = 0.06 in Mitsuba, the lobe-width-matched Harvey–Shack surface in glint.
    check(
        "cornell",
        64,
        false,
        &regions,
        &["R", "G", "B"],
        0.0,
        &[("gold sphere", 0.15)],
    );
}

/// Mitsuba's material-preview scene: a checkerboard floor and a plastic object under an
/// environment map.
#[test]
fn material_preview_matches_mitsuba() {
    // 48 × 36: the object fills the middle, its hollow shows the grey diffuse interior.
    let regions = [
        ("floor near", rect(31, 36, 0, 48)),
        ("floor left", rect(4, 24, 0, 10)),
        ("floor right", rect(4, 24, 38, 48)),
        ("shell top", rect(4, 8, 18, 30)),
        ("shell left", rect(10, 22, 13, 17)),
        ("shell right", rect(10, 22, 31, 35)),
        ("interior", rect(9, 16, 20, 28)),
    ];
    // The sky is an RGB EXR: glint uplifts each texel by Smits 1999 (within 5 % per channel
    // of the RGB, tests/it/rgb_uplift.rs), Mitsuba by Jakob and Hanika 2019 (near exact). On
    // this grey floor that shows as −1.5 to −2 % in R (and +1 % in R under a constant
    // rgb(1.2, 0.95, 0.83) sky in place of the map), so a cell may also agree within 2.5 %.
    check("matpreview", 16, false, &regions, &["R", "G", "B"], 0.025, &[]);
}
