//! "Model no more than a scene needs": a Lambertian-only scene runs specialised sample and
//! solve kernels without the Fresnel, Harvey–Shack and Stokes-rotation code. The skipped work
//! must change no pixel: both kernel sets give bit-identical images, Stokes layers included.
use crate::common;
use glint::render::{render, Hooks, RenderOptions};

#[test]
fn lambertian_specialisation_changes_no_pixel() {
    let ctx = common::context();
    let s = glint::scene::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/cornell.toml"
    )))
    .unwrap();
    assert!(glint::render::models::plan(&s, &RenderOptions::from_scene(&s)).lambertian_only);
    let run = |general: bool| {
        let mut o = RenderOptions::from_scene(&s);
        o.spp = 2;
        o.resolution = Some((48, 48));
        o.stokes = true;
        o.polarizer = Some(0.3);
        o.general_kernels = general;
        render(&ctx, &s, &o, Hooks::default()).unwrap()
    };
    let (a, b) = (run(false), run(true));
    assert!(a.xyz.iter().any(|p| p[1] > 0.0));
    assert_eq!(image_bits(&a), image_bits(&b), "specialised and general kernels differ");
    common::assert_no_validation_errors();
}

/// The image's bits: XYZ, then the Stokes layers.
fn image_bits(r: &glint::render::RenderResult) -> Vec<u32> {
    let mut v: Vec<u32> = r.xyz.iter().flat_map(|p| p.map(f32::to_bits)).collect();
    v.extend(r.stokes.as_ref().unwrap().iter().flat_map(|p| p.map(f32::to_bits)));
    v
}

/// Renders `s` with the default kernels and with the general solve tracking the bundle
/// diffusivity on every path; returns both images' bits (XYZ and Stokes).
fn coherence_tracking_pair(s: &glint::scene::Scene) -> (Vec<u32>, Vec<u32>) {
    let ctx = common::context();
    let run = |track: bool| {
        let mut o = RenderOptions::from_scene(s);
        o.spp = 2;
        o.max_depth = 6;
        o.stokes = true;
        o.polarizer = Some(0.7);
        o.track_all_coherence = track;
        let r = render(&ctx, s, &o, Hooks::default()).unwrap();
        assert!(r.xyz.iter().any(|p| p[1] > 0.0));
        image_bits(&r)
    };
    (run(false), run(true))
}

/// Lambertian floor, two smooth dielectrics, a gold conductor and an F11 lamp under a sun and a
/// sky (also used by tests/it/lambertian_prefix.rs).
pub(crate) const MIXED_SCENE: &str = r#"
    [camera]
    position = [0.0, 0.8, 2.5]
    look_at = [0.0, 0.3, 0.0]
    fov = 45.0
    resolution = [32, 24]
    [[material]]
    name = "floor"
    type = "lambertian"
    albedo = 0.6
    [[material]]
    name = "glass"
    type = "dielectric"
    ior = "bk7"
    [[material]]
    name = "water"
    type = "dielectric"
    ior = 1.33
    [[material]]
    name = "gold"
    type = "conductor"
    ior = "au"
    [[material]]
    name = "lamp"
    type = "lambertian"
    albedo = 0.0
    emission = { spectrum = "F11", scale = 5.0 }
    [[shape]]
    type = "quad"
    size = [4.0, 4.0]
    material = "floor"
    transform = { rotate = [-90, 0, 0] }
    [[shape]]
    type = "sphere"
    radius = 0.3
    subdivisions = 3
    material = "glass"
    transform = { translate = [-0.4, 0.3, 0.0] }
    [[shape]]
    type = "box"
    size = [0.4, 0.4, 0.4]
    material = "water"
    transform = { translate = [0.5, 0.2, -0.2], rotate = [0, 30, 0] }
    [[shape]]
    type = "sphere"
    radius = 0.2
    subdivisions = 3
    material = "gold"
    transform = { translate = [0.1, 0.2, 0.5] }
    [[shape]]
    type = "quad"
    size = [0.5, 0.5]
    material = "lamp"
    transform = { rotate = [90, 0, 0], translate = [0.0, 2.0, 0.3] }
    [[light]]
    type = "distant"
    direction = [0.3, -1.0, -0.4]
    angular_diameter = 2.0
    irradiance = 1.0
    [[light]]
    type = "environment"
    radiance = 0.1
"#;

/// With only non-diffractive materials (smooth dielectrics, a conductor, Lambertian) the
/// coherence solve reproduces the previous polarimetric transport exactly: the kernels
/// specialized to those kinds without D bookkeeping and the general solve tracking D on every
/// path give bit-identical images.
#[test]
fn coherence_bookkeeping_changes_no_pixel_without_diffractive_materials() {
    let s = common::scene(MIXED_SCENE);
    let m = glint::render::models::plan(&s, &glint::render::RenderOptions::from_scene(&s));
    assert!(!m.coherence_solve && m.polarization);
    let spec = m.specialization;
    use glint::layout::*;
    let kinds = [
        MATERIAL_LAMBERTIAN,
        MATERIAL_SMOOTH_DIELECTRIC,
        MATERIAL_SMOOTH_CONDUCTOR,
    ];
    assert_eq!(spec.material_kinds, kinds.iter().fold(0, |b, k| b | 1 << k));
    assert_eq!(spec.features, 0, "no coherence bookkeeping, no crossed gratings");
    let (a, b) = coherence_tracking_pair(&s);
    assert_eq!(a, b, "D bookkeeping changed pixels");
    common::assert_no_validation_errors();
}

/// With a Harvey–Shack surface in the scene the coherence solve is on, but it tracks D only on
/// paths through that surface; tracking it on every path changes no pixel.
#[test]
fn skipping_coherence_on_insensitive_paths_changes_no_pixel() {
    let text = mixed_scene_with_rough_gold();
    let s = common::scene(&text);
    let m = glint::render::models::plan(&s, &glint::render::RenderOptions::from_scene(&s));
    assert!(m.coherence_solve);
    let (a, b) = coherence_tracking_pair(&s);
    assert_eq!(
        a, b,
        "skipping D on paths without a coherence-sensitive vertex changed pixels"
    );
    common::assert_no_validation_errors();
}

/// Kernels specialized to a scene's material kinds (the grating, film, slab and coated rough
/// branches kept, the others folded away) give the general kernels' pixels in every mode.
#[test]
fn kind_specialized_kernels_match_the_general_ones() {
    let text = MIXED_SCENE
        .replace(
            "name = \"glass\"\n    type = \"dielectric\"\n    ior = \"bk7\"",
            "name = \"glass\"\n    type = \"grating\"\n    ior = \"al\"\n    profile = \"sinusoidal\"\n    \
             period = 1.6\n    height = 0.1\n    direction = [1, 0, 0]",
        )
        .replace(
            "name = \"water\"\n    type = \"dielectric\"\n    ior = 1.33",
            "name = \"water\"\n    type = \"thin_film\"\n    layers = [{ thickness = 350.0, ior = 1.33 }]",
        )
        .replace(
            "name = \"gold\"\n    type = \"conductor\"\n    ior = \"au\"",
            "name = \"gold\"\n    type = \"coated_rough\"\n    ior = \"au\"\n    sigma_h = 0.05\n    \
             psd = { type = \"gaussian\", correlation_length = 2.0 }\n    layers = [{ thickness = 300.0, ior = 1.45 }]",
        );
    let s = common::scene(&text);
    let ctx = common::context();
    use glint::layout::*;
    let want = [
        MATERIAL_LAMBERTIAN,
        MATERIAL_GRATING,
        MATERIAL_THIN_FILM,
        MATERIAL_COATED_ROUGH,
        MATERIAL_ROUGH_CONDUCTOR,
    ];
    for mode in [
        glint::scene::RenderMode::SampleSolve,
        glint::scene::RenderMode::PcSampling,
        glint::scene::RenderMode::RayOptics,
    ] {
        let mut o = glint::render::RenderOptions::from_scene(&s);
        o.mode = mode;
        let m = glint::render::models::plan(&s, &o);
        assert_eq!(m.specialization.material_kinds, want.iter().fold(0, |b, k| b | 1 << k));
        let run = |general: bool| {
            let mut o = RenderOptions::from_scene(&s);
            o.mode = mode;
            o.spp = 2;
            o.max_depth = 4;
            o.stokes = true;
            o.general_kernels = general;
            let r = render(&ctx, &s, &o, Hooks::default()).unwrap();
            assert!(r.xyz.iter().any(|p| p[1] > 0.0));
            image_bits(&r)
        };
        assert_eq!(
            run(false),
            run(true),
            "{mode:?}: specialized and general kernels differ"
        );
    }
    common::assert_no_validation_errors();
}

/// MIXED_SCENE with a Harvey–Shack rough gold (coherence solve on, hero-wavelength MIS).
pub(crate) fn mixed_scene_with_rough_gold() -> String {
    let text = MIXED_SCENE.replace(
        "name = \"gold\"\n    type = \"conductor\"\n    ior = \"au\"",
        "name = \"gold\"\n    type = \"rough_conductor\"\n    ior = \"au\"\n    sigma_h = 0.05\n    psd = { type = \"gaussian\", correlation_length = 2.0 }",
    );
    assert_ne!(text, MIXED_SCENE);
    text
}
