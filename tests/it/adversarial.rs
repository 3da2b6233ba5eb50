//! Adversarial renders: small scenes built to break the numerics (grazing incidence on every
//! material, TIR at the critical angle, zero and 10 µm films, a grating at a Rayleigh anomaly,
//! near-singular coherence, a light inside closed glass, a camera inside objects, coincident
//! triangles, a 0.001° sun, IOR exactly 1, k → 0 and k = 50 conductors), each rendered in every
//! mode. Every pixel must be finite and non-negative, with a physical Stokes vector
//! (|S1..S3| ≤ S0), and no sample may be dropped as non-finite. Furnace cases (passive
//! materials under a uniform D65 environment of Y = 1, nothing else) must not create energy:
//! the image mean stays below 1 within its standard error.
//!
//! The renders use the general kernels, so every case shares one pipeline per stage (the
//! specialized kernels are bit-identical to them: tests/it/specialization.rs). To add a case,
//! add it to `cases()`.
use crate::common;

use glint::render::{render, Hooks, RenderOptions, RenderResult};
use glint::scene::RenderMode;

const MODES: [RenderMode; 4] = [
    RenderMode::SampleSolve,
    RenderMode::Coherent,
    RenderMode::PcSampling,
    RenderMode::RayOptics,
];

struct Case {
    name: String,
    scene: String,
    /// Passive materials under the unit environment only: the image mean may not exceed 1.
    furnace: bool,
}

/// Every material kind (and the variants whose code differs), as a TOML material body.
const MATERIALS: &[(&str, &str)] = &[
    (
        "lambertian",
        r#"type = "lambertian"
albedo = 0.9"#,
    ),
    (
        "dielectric",
        r#"type = "dielectric"
ior = 1.5"#,
    ),
    (
        "conductor",
        r#"type = "conductor"
ior = "au""#,
    ),
    (
        "rough_conductor",
        r#"type = "rough_conductor"
ior = "al"
sigma_h = 0.04
psd = { type = "abc", b = 4.0, c = 3.0 }"#,
    ),
    (
        "rough_dielectric",
        r#"type = "rough_dielectric"
ior = 1.5
sigma_h = 0.05
psd = { type = "gaussian", correlation_length = 1.5 }"#,
    ),
    (
        "thin_film",
        r#"type = "thin_film"
layers = [{ thickness = 300.0, ior = 1.33 }]"#,
    ),
    (
        "multilayer",
        r#"type = "thin_film"
layers = [{ thickness = 100.0, ior = 2.3 }, { thickness = 150.0, ior = 1.38 }, { thickness = 100.0, ior = 2.3 }]
substrate = "bk7""#,
    ),
    (
        "coated_rough",
        r#"type = "coated_rough"
ior = "cu"
layers = [{ thickness = 80.0, ior = "cu2o" }]
sigma_h = 0.02
psd = { type = "abc", b = 5.0, c = 3.0 }"#,
    ),
    (
        "grating",
        r#"type = "grating"
ior = "al"
profile = "sinusoidal"
period = 1.6
height = 0.1
direction = [1, 0, 0]"#,
    ),
    (
        "coated_grating",
        r#"type = "grating"
ior = "al"
profile = "sinusoidal"
period = 1.6
height = 0.1
direction = [1, 0, 0]
coating_ior = 1.58"#,
    ),
    (
        "transmission_grating",
        r#"type = "grating"
ior = 1.5
profile = "sinusoidal"
period = 1.6
height = 0.1
direction = [1, 0, 0]
transmissive = true"#,
    ),
    (
        "crossed_grating",
        r#"type = "grating"
ior = "al"
profile = "sinusoidal"
period = 1.6
height = 0.1
direction = [1, 0, 0]
crossed = { period = 1.2, height = 0.1, profile = "sinusoidal" }"#,
    ),
    (
        "birefringent",
        r#"type = "birefringent"
ior = 1.5
thickness = 500.0
delta_n = 2e-3
direction = [1, 0, 0]"#,
    ),
    (
        "plastic",
        r#"type = "plastic"
albedo = 0.9
ior = 1.5"#,
    ),
];

/// The unit D65 environment (Y = 1) and a camera; `body` adds materials, shapes and lights.
fn scene(camera: &str, body: &str, coherence: &str) -> String {
    format!(
        "[camera]\n{camera}\nresolution = [16, 16]\n{coherence}\n{body}\n\
         [[light]]\ntype = \"environment\"\nradiance = 1.0\nspectrum = \"D65\"\n"
    )
}

fn material(name: &str, body: &str) -> String {
    format!("[[material]]\nname = \"{name}\"\n{body}\n")
}

/// A camera 1 cm above a 200 m plane, looking 5.7 m ahead: incidence 89.9° at the image centre.
const GRAZING_CAMERA: &str = "position = [0, 0.01, 0]\nlook_at = [0, 0, -5.73]\nfov = 20";

fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    for (name, body) in MATERIALS {
        // Transmissive kinds as a closed slab (an open interface would show the environment
        // from inside the medium), the others as a plane; a sphere of it adds every incidence
        // up to its silhouette.
        let transmits = body.contains("dielectric") || body.contains("transmissive") || body.contains("birefringent");
        let floor = if transmits {
            "[[shape]]\ntype = \"box\"\nsize = [200.0, 0.2, 200.0]\nmaterial = \"m\"\ntransform = { translate = [0, -0.1, 0] }\n"
        } else {
            "[[shape]]\ntype = \"quad\"\nsize = [200.0, 200.0]\nmaterial = \"m\"\ntransform = { rotate = [-90, 0, 0] }\n"
        };
        let sphere = "[[shape]]\ntype = \"sphere\"\nradius = 0.3\nsubdivisions = 3\nmaterial = \"m\"\n\
                      transform = { translate = [0.4, 0.3, -3.0] }\n";
        // The grating model's camera-side albedo exceeds 1 toward grazing (the scalar
        // efficiencies are renormalised per incident direction, not reciprocal: S(ω_o) = 1.23 at
        // 80° in tools/oracles/grating.py §7, docs/render-modes.md), so no energy bound holds.
        out.push(Case {
            name: format!("grazing {name}"),
            scene: scene(GRAZING_CAMERA, &format!("{}{floor}{sphere}", material("m", body)), ""),
            furnace: !body.contains("grating"),
        });
    }
    let centre_camera = "position = [0, 0, 3]\nlook_at = [0, 0, 0]\nfov = 40";
    let sphere_of =
        |m: &str, r: f64| format!("[[shape]]\ntype = \"sphere\"\nradius = {r}\nsubdivisions = 3\nmaterial = \"{m}\"\n");
    // TIR: a camera inside a glass block looks up at its top face at exactly the critical
    // angle asin(1/1.5) = 41.810°.
    let critical = (1.0f64 / 1.5).asin();
    let (s, c) = critical.sin_cos();
    out.push(Case {
        name: "TIR at the critical angle".into(),
        scene: scene(
            &format!("position = [0, 0, 0]\nlook_at = [{s}, {c}, 0]\nup = [0, 0, 1]\nfov = 2"),
            &format!(
                "{}[[shape]]\ntype = \"box\"\nsize = [4.0, 2.0, 4.0]\nmaterial = \"glass\"\n",
                material("glass", "type = \"dielectric\"\nior = 1.5")
            ),
            "",
        ),
        furnace: false,
    });
    for (name, thickness) in [("zero-thickness film", 0.0), ("10 µm film", 10000.0)] {
        out.push(Case {
            name: name.into(),
            scene: scene(
                centre_camera,
                &format!(
                    "{}{}",
                    material(
                        "f",
                        &format!("type = \"thin_film\"\nlayers = [{{ thickness = {thickness}, ior = 1.33 }}]")
                    ),
                    sphere_of("f", 1.0)
                ),
                "",
            ),
            furnace: true,
        });
    }
    // Rayleigh anomaly: Λ = 0.55 µm seen and lit head-on, so order ±1 leaves at grazing for
    // λ = 550 nm (sin θ₁ = λ/Λ = 1).
    out.push(Case {
        name: "grating at a Rayleigh anomaly".into(),
        scene: scene(
            "position = [0, 0, 3]\nlook_at = [0, 0, 0]\nfov = 10",
            &format!(
                "{}[[shape]]\ntype = \"quad\"\nsize = [2.0, 2.0]\nmaterial = \"g\"\n\
                 [[light]]\ntype = \"distant\"\ndirection = [0, 0, -1]\nangular_diameter = 0.5\nirradiance = 2.0\n",
                material(
                    "g",
                    "type = \"grating\"\nior = \"ag\"\nprofile = \"sinusoidal\"\nperiod = 0.55\nheight = 0.08\ndirection = [1, 0, 0]"
                )
            ),
            "",
        ),
        furnace: false,
    });
    // Point lights at their singularity: one 1 µm above a rough aluminium floor (E ~ 1e12 under it),
    // a spot inside a closed glass sphere (no path reaches it but through its refraction).
    out.push(Case {
        name: "point light touching a floor, spot inside glass".into(),
        scene: scene(
            "position = [0, 1, 2]\nlook_at = [0, 0, 0]\nfov = 60",
            &format!(
                "{}{}[[shape]]\ntype = \"quad\"\nsize = [4.0, 4.0]\nmaterial = \"floor\"\n\
                 transform = {{ rotate = [-90, 0, 0] }}\n[[shape]]\ntype = \"sphere\"\nradius = 0.3\nsubdivisions = 3\n\
                 material = \"glass\"\ntransform = {{ translate = [0.5, 0.5, 0] }}\n\
                 [[light]]\ntype = \"point\"\nposition = [-0.3, 1e-6, 0.2]\nintensity = 1.0\n\
                 [[light]]\ntype = \"spot\"\nposition = [0.5, 0.5, 0]\ndirection = [0, -1, 0]\nintensity = 5.0\n\
                 cutoff_angle = 40\nbeam_width = 0\n",
                material("floor", MATERIALS[3].1),
                material("glass", MATERIALS[1].1),
            ),
            "",
        ),
        furnace: false,
    });
    // Near-singular coherence: Ω_max and the sourcing area at their smallest (Θ huge) and at
    // their largest (Θ → 0), over every coherence-sensitive material, under a 1° sun.
    let sensitive = format!(
        "{}{}{}{}[[shape]]\ntype = \"sphere\"\nradius = 0.5\nsubdivisions = 3\nmaterial = \"film\"\n\
         transform = {{ translate = [-0.6, 0, 0] }}\n[[shape]]\ntype = \"quad\"\nsize = [0.8, 0.8]\nmaterial = \"rough\"\n\
         transform = {{ translate = [0.6, 0.5, 0] }}\n[[shape]]\ntype = \"quad\"\nsize = [0.8, 0.8]\nmaterial = \"grating\"\n\
         transform = {{ translate = [0.6, -0.5, 0] }}\n[[shape]]\ntype = \"quad\"\nsize = [6, 6]\nmaterial = \"coat\"\n\
         transform = {{ translate = [0, 0, -1] }}\n[[light]]\ntype = \"distant\"\ndirection = [0.3, -0.4, -1]\n\
         angular_diameter = 1.0\nirradiance = 2.0\n",
        material("film", MATERIALS[5].1),
        material("rough", MATERIALS[3].1),
        material("grating", MATERIALS[8].1),
        material("coat", MATERIALS[7].1),
    );
    for (name, coherence) in [
        (
            "coherence: Ω_max and area → 0",
            "[coherence]\nmax_solid_angle = 1e-30\nsource_area = 1e-30\nc_src = 1e-30\n",
        ),
        (
            "coherence: Ω_max = 4π",
            "[coherence]\nmax_solid_angle = 12.566\nsource_area = 1e30\nc_src = 1e30\n",
        ),
    ] {
        out.push(Case {
            name: name.into(),
            scene: scene(centre_camera, &sensitive, coherence),
            furnace: false,
        });
    }
    // A lamp inside a closed glass box (its light leaves only through two interfaces).
    out.push(Case {
        name: "light inside a closed glass box".into(),
        scene: scene(
            centre_camera,
            &format!(
                "{}{}[[shape]]\ntype = \"box\"\nsize = [1.0, 1.0, 1.0]\nmaterial = \"glass\"\n{}",
                material("glass", "type = \"dielectric\"\nior = 1.5"),
                material(
                    "lamp",
                    "type = \"lambertian\"\nalbedo = 0.5\nemission = { scale = 5.0 }"
                ),
                sphere_of("lamp", 0.1)
            ),
            "",
        ),
        furnace: false,
    });
    // The camera inside a glass sphere, a mirror sphere and a Lambertian sphere.
    for (name, body) in [
        ("glass", MATERIALS[1].1),
        ("mirror", MATERIALS[2].1),
        ("lambertian", MATERIALS[0].1),
    ] {
        out.push(Case {
            name: format!("camera inside a {name} sphere"),
            scene: scene(
                "position = [0, 0, 0.2]\nlook_at = [0, 0, -1]\nfov = 90",
                &format!("{}{}", material("m", body), sphere_of("m", 1.0)),
                "",
            ),
            furnace: name != "glass",
        });
    }
    // Coincident triangles of two materials (the same quad twice, and a face of a box on it).
    out.push(Case {
        name: "coincident triangles".into(),
        scene: scene(
            centre_camera,
            &format!(
                "{}{}[[shape]]\ntype = \"quad\"\nsize = [2.0, 2.0]\nmaterial = \"a\"\n\
                 [[shape]]\ntype = \"quad\"\nsize = [2.0, 2.0]\nmaterial = \"b\"\n\
                 [[shape]]\ntype = \"box\"\nsize = [1.0, 1.0, 1.0]\nmaterial = \"b\"\ntransform = {{ translate = [0, 0, -0.5] }}\n",
                material("a", MATERIALS[0].1),
                material("b", MATERIALS[2].1)
            ),
            "",
        ),
        furnace: true,
    });
    // A 0.001° sun (radiance 4e9 × its irradiance) over mirror, film, grating and diffuse.
    out.push(Case {
        name: "0.001° sun".into(),
        scene: scene(
            centre_camera,
            &format!(
                "{}{}{}{}[[shape]]\ntype = \"quad\"\nsize = [6.0, 6.0]\nmaterial = \"d\"\ntransform = {{ translate = [0, 0, -1] }}\n\
                 {}[[shape]]\ntype = \"quad\"\nsize = [0.8, 0.8]\nmaterial = \"mirror\"\ntransform = {{ rotate = [20, 0, 0], translate = [0.6, 0.5, 0] }}\n\
                 [[shape]]\ntype = \"quad\"\nsize = [0.8, 0.8]\nmaterial = \"grating\"\ntransform = {{ translate = [0.6, -0.5, 0] }}\n\
                 [[light]]\ntype = \"distant\"\ndirection = [0, -0.3, -1]\nangular_diameter = 0.001\nirradiance = 3.0\n",
                material("d", MATERIALS[0].1),
                material("mirror", MATERIALS[2].1),
                material("film", MATERIALS[5].1),
                material("grating", MATERIALS[8].1),
                sphere_of("film", 0.4)
            ),
            "",
        ),
        furnace: false,
    });
    // IOR exactly 1: an invisible interface (dielectric, film layer and substrate).
    out.push(Case {
        name: "IOR 1.0 exactly".into(),
        scene: scene(
            centre_camera,
            &format!(
                "{}{}{}[[shape]]\ntype = \"box\"\nsize = [0.6, 0.6, 0.6]\nmaterial = \"film\"\ntransform = {{ translate = [0.5, 0, 0] }}\n",
                material("air", "type = \"dielectric\"\nior = 1.0"),
                sphere_of("air", 0.5),
                material("film", "type = \"thin_film\"\nlayers = [{ thickness = 200.0, ior = 1.0 }]\nsubstrate = 1.0")
            ),
            "",
        ),
        furnace: true,
    });
    for (name, ior) in [("k → 0", "{ n = 1.5, k = 1e-9 }"), ("k = 50", "{ n = 0.2, k = 50.0 }")] {
        out.push(Case {
            name: format!("conductor {name}"),
            scene: scene(
                centre_camera,
                &format!(
                    "{}{}{}[[shape]]\ntype = \"quad\"\nsize = [1.0, 1.0]\nmaterial = \"rough\"\ntransform = {{ translate = [0, -1.0, 0], rotate = [-60, 0, 0] }}\n",
                    material("m", &format!("type = \"conductor\"\nior = {ior}")),
                    material(
                        "rough",
                        &format!("type = \"rough_conductor\"\nior = {ior}\nsigma_h = 0.03\npsd = {{ type = \"abc\", b = 4.0, c = 3.0 }}")
                    ),
                    sphere_of("m", 0.7)
                ),
                "",
            ),
            furnace: true,
        });
    }
    out
}

/// Checks one render; returns a description of what is wrong, if anything.
fn check(r: &RenderResult, furnace: bool) -> Option<String> {
    if r.dropped_samples != 0 {
        return Some(format!("{} non-finite samples dropped", r.dropped_samples));
    }
    for (i, p) in r.xyz.iter().enumerate() {
        if !p.iter().all(|c| c.is_finite() && *c >= 0.0) {
            return Some(format!("pixel {i}: XYZ {p:?}"));
        }
    }
    for (i, s) in r.stokes.as_ref().expect("stokes").iter().enumerate() {
        let pol = (s[1] * s[1] + s[2] * s[2] + s[3] * s[3]).sqrt();
        if !s.iter().all(|c| c.is_finite()) || s[0] < 0.0 || pol > s[0] * (1.0 + 1e-3) + 1e-6 {
            return Some(format!("pixel {i}: Stokes {s:?}"));
        }
    }
    if furnace {
        let y: Vec<f64> = r.xyz.iter().map(|p| p[1] as f64).collect();
        let n = y.len() as f64;
        let mean = y.iter().sum::<f64>() / n;
        let var = y.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0);
        // 5 standard errors of the mean (from the pixel spread, which the image's own variation
        // only widens): over all furnace renders a false failure has probability < 1e-4.
        let bound = 1.0 + 5.0 * (var / n).sqrt() + 1e-3;
        if mean > bound {
            return Some(format!(
                "furnace image mean Y = {mean:.4} exceeds {bound:.4}: energy is created"
            ));
        }
    }
    None
}

#[test]
fn adversarial_scenes_render_finite_and_physical_in_every_mode() {
    let ctx = common::context();
    let cases = cases();
    let mut failures = Vec::new();
    let mut renders = 0;
    for case in &cases {
        let s = glint::scene::load_str(
            &case.scene,
            std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/adversarial.toml")),
        )
        .unwrap_or_else(|e| panic!("{}: {e}\n{}", case.name, case.scene));
        let t0 = std::time::Instant::now();
        let mut means = Vec::new();
        for mode in MODES {
            let mut o = RenderOptions::from_scene(&s);
            o.spp = 8;
            o.max_depth = 6;
            o.seed = 5;
            o.mode = mode;
            o.stokes = true;
            o.general_kernels = true;
            let r = render(ctx, &s, &o, Hooks::default()).unwrap_or_else(|e| panic!("{} {mode:?}: {e}", case.name));
            renders += 1;
            means.push(format!("{:.3}", common::mean_xyz(&r)[1]));
            if let Some(why) = check(&r, case.furnace) {
                failures.push(format!("{} ({mode:?}): {why}", case.name));
            }
        }
        println!(
            "{}: mean Y per mode {} ({:.1} s)",
            case.name,
            means.join(" "),
            t0.elapsed().as_secs_f64()
        );
    }
    println!(
        "adversarial suite: {} cases × {} modes = {renders} renders",
        cases.len(),
        MODES.len()
    );
    assert!(
        failures.is_empty(),
        "{} of {renders} renders failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
    common::assert_no_validation_errors();
}
