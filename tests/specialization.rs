//! "Model no more than a scene needs": a Lambertian-only scene runs specialised sample and
//! solve kernels without the Fresnel, Harvey–Shack and Stokes-rotation code. The skipped work
//! must change no pixel: both kernel sets give bit-identical images, Stokes layers included.
mod common;
use glint::render::{render, Hooks, RenderOptions};

#[test]
fn lambertian_specialisation_changes_no_pixel() {
    let ctx = common::context();
    let s = glint::scene::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/cornell.toml"
    )))
    .unwrap();
    assert!(glint::render::lambertian_only(&s));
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
    let bits = |r: &glint::render::RenderResult| {
        let mut v: Vec<u32> = r.xyz.iter().flat_map(|p| p.map(f32::to_bits)).collect();
        v.extend(r.stokes.as_ref().unwrap().iter().flat_map(|p| p.map(f32::to_bits)));
        v
    };
    assert!(a.xyz.iter().any(|p| p[1] > 0.0));
    assert_eq!(bits(&a), bits(&b), "specialised and general kernels differ");
    common::assert_no_validation_errors();
}
