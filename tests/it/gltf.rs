//! glTF import end to end: a plate of `KHR_materials_iridescence` over a gold base, seen at 45°
//! in the importer's default environment (radiance 1, D65), renders the colour of the f64
//! transfer matrix of its film on gold (src/bsdf_tables/thin_film.rs) within 1 %: the
//! extension's film, rendered exactly (from a .gltf file with an external buffer), with its
//! thickness texture and its factor and factor texture.
use crate::common;
use glint::bsdf_tables::thin_film::{stack_rt_cos, Pol, C64};
use glint::render::{render, Hooks};
use serde_json::json;

#[test]
fn iridescent_gold_plate_renders_the_transfer_matrix_colour() {
    let (film_n, film_nm) = (1.4f64, 250.0f64);
    let ext = json!({ "iridescenceFactor": 1.0, "iridescenceIor": film_n, "iridescenceThicknessMaximum": film_nm });
    let got = render_gold_plate("gltf_iridescent", ext, None, 0.0);
    assert_xyz_within_1_percent(got, film_on_gold_xyz(film_n, film_nm), "250 nm film on gold");
    common::assert_no_validation_errors();
}

/// XYZ = Σ R(λ) D65(λ) x̄ȳz̄(λ) / Σ D65(λ) ȳ(λ) of a film (index film_n, film_nm thick) on gold at
/// 45°, unpolarized, by the f64 transfer matrix: the colour a D65 environment of Y = 1 shows in it.
fn film_on_gold_xyz(film_n: f64, film_nm: f64) -> [f64; 3] {
    let cmf = glint::render::gpu_scene::cmf_table();
    let d65 = glint::spectral::named("D65").unwrap();
    let (gold_n, gold_k) = glint::spectral::named_ior("au").unwrap();
    let (mut want, mut white) = ([0.0f64; 3], 0.0f64);
    let c45 = std::f64::consts::FRAC_1_SQRT_2;
    for (l, c) in cmf.iter().enumerate() {
        let lambda = 380.0 + l as f64;
        let n = [
            C64::real(1.0),
            C64::real(film_n),
            C64::new(gold_n.0[l] as f64, gold_k.0[l] as f64),
        ];
        let thick = [0.0, film_nm, 0.0];
        let rr = 0.5
            * (stack_rt_cos(Pol::S, &n, &thick, c45, lambda).big_r
                + stack_rt_cos(Pol::P, &n, &thick, c45, lambda).big_r);
        let w = if l == 0 || l == cmf.len() - 1 { 0.5 } else { 1.0 } * d65.0[l] as f64;
        white += w * c[1] as f64;
        for k in 0..3 {
            want[k] += w * rr * c[k] as f64;
        }
    }
    want.map(|w| w / white)
}

/// common::gltf_quad as a gold plate (u = (x + 1)/2 on its texture coordinates) whose material
/// carries the `KHR_materials_iridescence` extension `ext` (texture 0, if `texels`, is `tex.png`
/// beside the file, a 4 × 1 RGB PNG of them), from a .gltf file with an external buffer, seen at
/// 45° in the importer's default environment (radiance 1, D65) through a 0.02 rad camera 10 m
/// away aimed at the plate's point (x, 0): the image's mean XYZ.
fn render_gold_plate(tag: &str, ext: serde_json::Value, texels: Option<&[u8]>, x: f64) -> [f64; 3] {
    let au = glint::scene::import::gltf::metal_f0("au");
    let dir = common::TempDir::new(tag);
    let mut doc = common::gltf_quad(&dir);
    if let Some(texels) = texels {
        let file = std::fs::File::create(dir.join("tex.png")).unwrap();
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), 4, 1);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.write_header().unwrap().write_image_data(texels).unwrap();
        doc["images"] = json!([{ "uri": "tex.png" }]);
        doc["textures"] = json!([{ "source": 0 }]);
    }
    let h = (22.5f64).to_radians();
    let d = 10.0 * std::f64::consts::FRAC_1_SQRT_2;
    let more = json!({
        "extensionsUsed": ["KHR_materials_iridescence"],
        "materials": [{
            "name": "iridescent_gold",
            "pbrMetallicRoughness": { "baseColorFactor": [au[0], au[1], au[2], 1.0], "metallicFactor": 1.0, "roughnessFactor": 0.0 },
            "extensions": { "KHR_materials_iridescence": ext }
        }],
        "cameras": [{ "type": "perspective", "perspective": { "yfov": 0.02, "aspectRatio": 1.0, "znear": 0.1 } }],
        "nodes": [
            { "mesh": 0 },
            { "camera": 0, "translation": [x, -d, d], "rotation": [h.sin(), 0.0, 0.0, h.cos()] }
        ],
        "scenes": [{ "nodes": [0, 1] }]
    });
    for (k, v) in more.as_object().unwrap() {
        doc[k] = v.clone();
    }
    let path = dir.join("plate.gltf");
    std::fs::write(&path, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    let i = glint::scene::import::gltf::import(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
    println!("{}\n{}", i.report, i.toml);
    assert!(i.toml.contains("substrate = \"au\""), "{}", i.toml);
    let mut o = common::options(&i.scene);
    o.resolution = Some((8, 8));
    o.spp = 256;
    o.max_depth = 2;
    o.seed = 3;
    let r = render(common::context(), &i.scene, &o, Hooks::default()).expect("render");
    assert_eq!(r.dropped_samples, 0);
    common::mean_xyz(&r)
}

fn assert_xyz_within_1_percent(got: [f64; 3], want: [f64; 3], what: &str) {
    for k in 0..3 {
        println!(
            "{what}: XYZ[{k}] rendered {:.5}, transfer matrix {:.5}",
            got[k], want[k]
        );
        assert!(
            (got[k] / want[k] - 1.0).abs() < 0.01,
            "{what}: XYZ[{k}] rendered {:.5}, transfer matrix {:.5}",
            got[k],
            want[k]
        );
    }
}

/// `iridescenceThicknessTexture`: G is 0 on the left half of the 4 × 1 texture and 1 on the
/// right, film thickness from iridescenceThicknessMinimum 100 nm (G = 0) to Maximum 400 nm
/// (G = 1). Views of the halves' middles (x = ∓½, where the bilinear texture is flat) render the
/// transfer matrix's colours at 100 and 400 nm within 1 %.
#[test]
fn iridescence_thickness_texture_sets_the_film_on_texture_coordinates() {
    let film_n = 1.4f64;
    let ext = json!({
        "iridescenceFactor": 1.0, "iridescenceIor": film_n,
        "iridescenceThicknessMinimum": 100.0, "iridescenceThicknessMaximum": 400.0,
        "iridescenceThicknessTexture": { "index": 0 }
    });
    let texels = [0, 0, 0, 0, 0, 0, 0, 255, 0, 0, 255, 0];
    for (x, nm) in [(-0.5, 100.0), (0.5, 400.0)] {
        let got = render_gold_plate("gltf_iridescent_thickness", ext.clone(), Some(&texels), x);
        assert_xyz_within_1_percent(got, film_on_gold_xyz(film_n, nm), &format!("x = {x}, {nm} nm"));
    }
    // The two thicknesses differ in colour by far more than the 1 % tolerance.
    let (a, b) = (film_on_gold_xyz(film_n, 100.0), film_on_gold_xyz(film_n, 400.0));
    assert!((0..3).any(|k| (a[k] / b[k] - 1.0).abs() > 0.1), "{a:?} {b:?}");
    common::assert_no_validation_errors();
}

/// `iridescenceFactor` 0.5 × `iridescenceTexture`'s R (0 on the left half, 1 on the right):
/// bare gold on the left, and on the right half the film's and the bare gold's reflectances
/// mixed half and half, as the extension mixes their Fresnel terms; within 1 %.
#[test]
fn iridescence_factor_texture_mixes_the_film_with_the_bare_base() {
    let (film_n, nm) = (1.4f64, 400.0f64);
    let ext = json!({
        "iridescenceFactor": 0.5, "iridescenceIor": film_n, "iridescenceThicknessMaximum": nm,
        "iridescenceTexture": { "index": 0 }
    });
    let texels = [0, 0, 0, 0, 0, 0, 255, 0, 0, 255, 0, 0];
    let bare = film_on_gold_xyz(film_n, 0.0);
    let film = film_on_gold_xyz(film_n, nm);
    let left = render_gold_plate("gltf_iridescent_factor", ext.clone(), Some(&texels), -0.5);
    assert_xyz_within_1_percent(left, bare, "bare gold (R = 0)");
    let right = render_gold_plate("gltf_iridescent_factor", ext, Some(&texels), 0.5);
    assert_xyz_within_1_percent(
        right,
        std::array::from_fn(|k| 0.5 * (bare[k] + film[k])),
        "half film (R = 1)",
    );
    assert!(
        (0..3).any(|k| (bare[k] / film[k] - 1.0).abs() > 0.05),
        "{bare:?} {film:?}"
    );
    common::assert_no_validation_errors();
}
