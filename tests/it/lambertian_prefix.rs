//! The solve's Lambertian prefix (docs/PHYSICS.md §5.4): the camera-side product
//! Q_m = Π f_v |cos θ_i,v| over the Lambertian vertices nearest the camera replaces their walk.
//! It must give the whole walk's image up to f32 rounding (the product is associated
//! differently): per pixel and channel |a − b| ≤ 1e-5 |a| + 1e-6 × the image's mean Y, XYZ and
//! Stokes, on a Lambertian box and on a scene with glass, water, a rough conductor
//! (hero-wavelength MIS), an F11 lamp (emission-sampled wavelengths, which walk the whole path)
//! and a polarizer.
use crate::common;
use glint::render::{render, Hooks};

/// XYZ then Stokes of a render with and without the prefix product.
fn pair(s: &glint::scene::Scene, polarizer: Option<f32>) -> [Vec<[f32; 4]>; 2] {
    let ctx = common::context();
    let run = |whole: bool| {
        let mut o = common::options(s);
        o.spp = 4;
        o.max_depth = 8;
        o.resolution = Some((32, 24));
        o.stokes = true;
        o.polarizer = polarizer;
        o.whole_path_solve = whole;
        let r = render(&ctx, s, &o, Hooks::default()).unwrap();
        let mut v: Vec<[f32; 4]> = r.xyz.iter().map(|p| [p[0], p[1], p[2], 0.0]).collect();
        v.extend(r.stokes.unwrap());
        v
    };
    [run(false), run(true)]
}

fn assert_rounding_only(name: &str, [a, b]: &[Vec<[f32; 4]>; 2]) {
    let pixels = a.len() / 2; // XYZ, then Stokes
    let mean_y = a[..pixels].iter().map(|p| p[1] as f64).sum::<f64>() / pixels as f64;
    assert!(mean_y > 0.0, "{name}: black image");
    let mut worst = 0.0f64;
    let mut differ = false;
    for (i, (p, q)) in a.iter().zip(b).enumerate() {
        for c in 0..4 {
            let (x, y) = (p[c] as f64, q[c] as f64);
            assert!(x.is_finite() && y.is_finite(), "{name}: pixel {i} not finite");
            let bound = 1e-5 * x.abs() + 1e-6 * mean_y;
            worst = worst.max((x - y).abs() / bound);
            differ |= p[c].to_bits() != q[c].to_bits();
        }
    }
    println!("{name}: mean Y {mean_y:.5}, largest difference {worst:.3} of the rounding bound");
    assert!(
        worst <= 1.0,
        "{name}: the prefix product changed the image beyond f32 rounding ({worst:.2}×)"
    );
    // Identical bits everywhere would mean the prefix was never taken.
    assert!(
        differ,
        "{name}: no pixel's rounding changed: the prefix product was not used"
    );
}

#[test]
fn lambertian_box_matches_the_whole_walk() {
    let s = glint::scene::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/cornell.toml"
    )))
    .unwrap();
    assert_rounding_only("cornell", &pair(&s, None));
    common::assert_no_validation_errors();
}

#[test]
fn mixed_scene_matches_the_whole_walk() {
    let s = common::scene(&crate::specialization::mixed_scene_with_rough_gold());
    assert_rounding_only("mixed", &pair(&s, Some(0.4)));
    common::assert_no_validation_errors();
}
