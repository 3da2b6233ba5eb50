//! glTF import end to end: a plate of `KHR_materials_iridescence` over a gold base, seen at 45°
//! in the importer's default environment (radiance 1, D65), renders the colour of the f64
//! transfer matrix of its film on gold (src/bsdf_tables/thin_film.rs) within 1 %: the
//! extension's film, rendered exactly (from a .gltf file with an external buffer).
use crate::common;
use glint::bsdf_tables::thin_film::{stack_rt_cos, Pol, C64};
use glint::render::{render, Hooks};
use serde_json::json;

#[test]
fn iridescent_gold_plate_renders_the_transfer_matrix_colour() {
    let (film_n, film_nm) = (1.4f64, 250.0f64);
    let au = glint::scene::import::gltf::metal_f0("au");
    // A 2 m plate (normal +z) and a camera 10 m away at 45°, turned about x by 45°; the
    // plate's buffer is a file beside the .gltf.
    let dir = common::TempDir::new("gltf_iridescent");
    let mut doc = common::gltf_quad(&dir);
    let h = (22.5f64).to_radians();
    let d = 10.0 * std::f64::consts::FRAC_1_SQRT_2;
    let more = json!({
        "extensionsUsed": ["KHR_materials_iridescence"],
        "materials": [{
            "name": "iridescent_gold",
            "pbrMetallicRoughness": { "baseColorFactor": [au[0], au[1], au[2], 1.0], "metallicFactor": 1.0, "roughnessFactor": 0.0 },
            "extensions": { "KHR_materials_iridescence": {
                "iridescenceFactor": 1.0, "iridescenceIor": film_n, "iridescenceThicknessMaximum": film_nm
            } }
        }],
        "cameras": [{ "type": "perspective", "perspective": { "yfov": 0.02, "aspectRatio": 1.0, "znear": 0.1 } }],
        "nodes": [
            { "mesh": 0 },
            { "camera": 0, "translation": [0.0, -d, d], "rotation": [h.sin(), 0.0, 0.0, h.cos()] }
        ],
        "scenes": [{ "nodes": [0, 1] }]
    });
    for (k, v) in more.as_object().unwrap() {
        doc[k] = v.clone();
    }
    let path = dir.join("iridescent.gltf");
    std::fs::write(&path, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    let i = glint::scene::import::gltf::import(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
    println!("{}", i.report);
    assert!(i.toml.contains("substrate = \"au\""), "{}", i.toml);
    let mut o = common::options(&i.scene);
    o.resolution = Some((8, 8));
    o.spp = 256;
    o.max_depth = 2;
    o.seed = 3;
    let r = render(common::context(), &i.scene, &o, Hooks::default()).expect("render");
    assert_eq!(r.dropped_samples, 0);
    // XYZ = Σ R(λ) D65(λ) x̄ȳz̄(λ) / Σ D65(λ) ȳ(λ): the environment is D65 of Y = 1.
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
    let got = common::mean_xyz(&r);
    for k in 0..3 {
        let w = want[k] / white;
        println!("XYZ[{k}]: rendered {:.5}, transfer matrix {w:.5}", got[k]);
        assert!(
            (got[k] / w - 1.0).abs() < 0.01,
            "XYZ[{k}]: rendered {:.5}, transfer matrix {w:.5}",
            got[k]
        );
    }
    common::assert_no_validation_errors();
}
