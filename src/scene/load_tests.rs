//! Tests of `load.rs`: every error class, OBJ handling, procedural shapes through the
//! loader, and the example scenes.

use super::*;
use crate::scene::shapes::tri_cross;
use std::path::PathBuf;

const CAMERA: &str = "[camera]
position = [0.0, 1.0, 3.0]
look_at = [0.0, 1.0, 0.0]
fov = 40.0
resolution = [64, 32]
";

const REST: &str = "
[[material]]
name = \"white\"
type = \"lambertian\"
albedo = 0.5

[[shape]]
type = \"sphere\"
radius = 1.0
material = \"white\"

[[light]]
type = \"environment\"
radiance = 1.0
";

fn scene_text(camera: &str, rest: &str) -> String {
    format!("{camera}{rest}")
}

fn ok(text: &str) -> Scene {
    match load_str(text, Path::new("t.toml")) {
        Ok(s) => s,
        Err(e) => panic!("unexpected error: {e}"),
    }
}

/// Load `text` expecting an error; return its Display string.
fn err(text: &str) -> String {
    match load_str(text, Path::new("t.toml")) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn assert_err(text: &str, prefix: &str, contains: &str) {
    let e = err(text);
    assert!(e.starts_with(prefix), "error `{e}` does not start with `{prefix}`");
    assert!(e.contains(contains), "error `{e}` does not contain `{contains}`");
}

/// A fresh empty temporary folder for one test.
fn temp_dir(name: &str) -> crate::test_dir::TempDir {
    crate::test_dir::TempDir::new(&format!("scene-test-{name}"))
}

/// An example scene: `<crate>/scenes/<name>` if it exists, else `/work/main/scenes/<name>`.
fn example(name: &str) -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name);
    if p.exists() {
        p
    } else {
        Path::new("/work/main/scenes").join(name)
    }
}

#[test]
fn minimal_scene_loads() {
    let s = ok(&scene_text(CAMERA, REST));
    assert_eq!(s.source, PathBuf::from("t.toml"));
    assert_eq!((s.camera.width, s.camera.height), (64, 32));
    assert!((s.camera.fov_y - 40f32.to_radians()).abs() < 1e-6);
    assert_eq!(s.camera.up, Vec3::Y);
    assert_eq!(s.camera.projection, Projection::Pinhole);
    assert_eq!(s.render, RenderSettings::default());
    assert_eq!(s.materials.len(), 1);
    assert_eq!(s.mesh.indices.len(), 5120);
    assert_eq!(s.mesh.material.len(), 5120);
    assert_eq!(s.mesh.normals.len(), s.mesh.positions.len());
    let env = s.environment.as_ref().unwrap();
    assert_eq!(env.scale, 1.0);
    // Default spectrum D65, normalised to Y = 1.
    assert_eq!(s.spectra[env.spectrum as usize], spectral::named("D65").unwrap());
    let MaterialKind::Lambertian(Lambertian { albedo, .. }) = s.materials[0].kind else {
        panic!("not lambertian")
    };
    assert_eq!(s.spectra[albedo as usize], spectral::constant(0.5));
}

#[test]
fn full_camera_render_and_spectra() {
    let cam = "[camera]
position = [0, 0, 5]
look_at = [0, 0, 0]
up = [0, 2, 0]
fov = 30
resolution = [10, 20]
aperture_radius = 0.05
focus_distance = 4.5

[render]
spp = 7
max_depth = 3
seed = 42
";
    let rest = "
[[material]]
name = \"a\"
type = \"lambertian\"
albedo = 0.5
[[material]]
name = \"b\"
type = \"lambertian\"
albedo = 0.5
emission = { scale = 2.0 }
[[material]]
name = \"c\"
type = \"lambertian\"
albedo = { nm = [400, 700], values = [0.1, 0.9] }
emission = { spectrum = { blackbody = 3000 }, scale = 1.5, two_sided = true }
[[shape]]
type = \"quad\"
size = [1, 1]
material = \"b\"
[[light]]
type = \"distant\"
direction = [0, -2, 0]
irradiance = 2
angular_diameter = 0.5
spectrum = \"f11\"
";
    let s = ok(&scene_text(cam, rest));
    assert_eq!(
        s.camera.projection,
        Projection::ThinLens {
            aperture_radius: 0.05,
            focus_distance: 4.5
        }
    );
    assert_eq!(s.camera.up, Vec3::Y);
    assert_eq!(
        s.render,
        RenderSettings {
            spp: Some(7),
            max_depth: Some(3),
            seed: Some(42),
            mode: None,
            manifold_nee: None
        }
    );
    // a and b share the constant 0.5 albedo; b's emission defaults to D65.
    let albedo = |i: usize| match s.materials[i].kind {
        MaterialKind::Lambertian(Lambertian { albedo, .. }) => albedo,
        _ => panic!("not lambertian"),
    };
    assert_eq!(albedo(0), albedo(1));
    let e = s.materials[1].emission.as_ref().unwrap();
    assert_eq!((e.scale, e.two_sided), (2.0, false));
    assert_eq!(s.spectra[e.spectrum as usize], spectral::named("D65").unwrap());
    let e = s.materials[2].emission.as_ref().unwrap();
    assert_eq!((e.scale, e.two_sided), (1.5, true));
    assert_eq!(s.spectra[e.spectrum as usize], spectral::blackbody(3000.0));
    let d = &s.distant_lights[0];
    assert_eq!(d.direction, -Vec3::Y);
    assert!((d.angular_diameter - 0.5f32.to_radians()).abs() < 1e-7);
    assert_eq!(d.irradiance, 2.0);
    assert_eq!(s.spectra[d.spectrum as usize], spectral::named("F11").unwrap());
    // No duplicate spectra.
    for i in 0..s.spectra.len() {
        for j in 0..i {
            assert_ne!(s.spectra[i], s.spectra[j]);
        }
    }
}

// ---- error classes -------------------------------------------------------------------

#[test]
fn syntax_error() {
    assert_err("[camera\nfov = 1\n", "t.toml:1:8: toml: TOML syntax error", "");
    assert_err(&format!("{CAMERA}fov = \n"), "t.toml:6:7: toml: TOML syntax error", "");
    // toml's multi-line messages are joined into one line.
    let e = err("[camera\n");
    assert!(!e.contains('\n'), "{e}");
    let e = err(&format!("{CAMERA}[camera]\n"));
    assert!(
        e.starts_with("t.toml:6:1: toml: TOML syntax error") && e.contains("duplicate key `camera`"),
        "{e}"
    );
}

#[test]
fn unknown_field() {
    let cam = CAMERA.replace("fov = 40.0", "fov = 40.0\nfovv = 3");
    assert_err(
        &scene_text(&cam, REST),
        "t.toml:5:1: camera.fovv: unknown field `fovv`",
        "expected one of",
    );
    let rest = REST.replace("radius = 1.0", "radius = 1.0\ncolour = 2");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:15:1: shape[0].colour: unknown field `colour`",
        "",
    );
    assert_err(
        &scene_text(CAMERA, &format!("{REST}\n[extra]\n")),
        "t.toml:21:2: extra: unknown field `extra`",
        "",
    );
}

#[test]
fn wrong_type() {
    let cam = CAMERA.replace("fov = 40.0", "fov = \"wide\"");
    assert_err(
        &scene_text(&cam, REST),
        "t.toml:4:7: camera.fov: invalid type: string \"wide\"",
        "",
    );
    let cam = CAMERA.replace("[64, 32]", "[64]");
    assert_err(
        &scene_text(&cam, REST),
        "t.toml:5:14: camera.resolution: invalid length 1",
        "",
    );
    let cam = CAMERA.replace("[64, 32]", "[64, 32.5]");
    assert_err(
        &scene_text(&cam, REST),
        "t.toml:5:19: camera.resolution[1]: invalid type: floating point",
        "",
    );
    let rest = REST.replace("albedo = 0.5", "albedo = true");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:10:10: material[0].albedo: invalid type: boolean `true`",
        "a spectrum",
    );
    let rest = REST.replace("albedo = 0.5", "albedo = { kelvin = 3 }");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:10:10: material[0].albedo: unknown field `kelvin`",
        "",
    );
}

#[test]
fn missing_required_field() {
    let cam = CAMERA.replace("fov = 40.0\n", "");
    assert_err(
        &scene_text(&cam, REST),
        "t.toml:1:1: camera.fov: missing field `fov`",
        "",
    );
    let rest = REST.replace("material = \"white\"\n", "");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:12:1: shape[0].material: missing field `material`",
        "",
    );
    assert_err(REST, "t.toml:1:1: camera: missing field `camera`", "");
    let rest = REST.replace("radius = 1.0\n", "");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:13:8: shape[0].radius: a `sphere` shape needs `radius`",
        "",
    );
    let rest = REST.replace("radiance = 1.0\n", "");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:18:8: light[0].radiance: a `environment` light needs `radiance`",
        "",
    );
}

#[test]
fn camera_semantic_errors() {
    let cases: [(&str, &str, &str); 9] = [
        (
            "[64, 32]",
            "[0, 32]",
            "t.toml:5:14: camera.resolution: width and height must be positive",
        ),
        (
            "[64, 32]",
            "[64, -1]",
            "t.toml:5:14: camera.resolution: width and height must be positive",
        ),
        (
            "fov = 40.0",
            "fov = 180.0",
            "t.toml:4:7: camera.fov: must be in (0, 180) degrees, got 180",
        ),
        (
            "fov = 40.0",
            "fov = 0",
            "t.toml:4:7: camera.fov: must be in (0, 180) degrees, got 0",
        ),
        (
            "fov = 40.0",
            "fov = nan",
            "t.toml:4:7: camera.fov: must be a finite number, got NaN",
        ),
        (
            "[0.0, 1.0, 3.0]",
            "[inf, 1.0, 3.0]",
            "t.toml:2:12: camera.position: components must be finite numbers, got inf",
        ),
        (
            "look_at = [0.0, 1.0, 0.0]",
            "look_at = [0.0, 1.0, 3.0]",
            "t.toml:3:11: camera.look_at: look_at equals position",
        ),
        (
            "fov = 40.0",
            "fov = 40.0\naperture_radius = -0.1",
            "t.toml:5:19: camera.aperture_radius: must not be negative, got -0.1",
        ),
        (
            "fov = 40.0",
            "fov = 40.0\naperture_radius = 0.1",
            "t.toml:5:19: camera.focus_distance: focus_distance is required when aperture_radius > 0",
        ),
    ];
    let cam = CAMERA.replace("fov = 40.0", "fov = 1e300");
    assert_err(
        &scene_text(&cam, REST),
        "t.toml:4:7: camera.fov: must be a finite number, got 1e300",
        "",
    );
    for (from, to, prefix) in cases {
        assert_err(&scene_text(&CAMERA.replace(from, to), REST), prefix, "");
    }
    let cam = CAMERA.replace("fov = 40.0", "fov = 40.0\nup = [0, 0, 0]");
    assert_err(
        &scene_text(&cam, REST),
        "t.toml:5:6: camera.up: zero-length direction",
        "",
    );
    let cam = CAMERA.replace("fov = 40.0", "fov = 40.0\nup = [0, 0, 1]");
    assert_err(
        &scene_text(&cam, REST),
        "t.toml:5:6: camera.up: up is parallel to the view direction",
        "",
    );
    let cam = CAMERA.replace("fov = 40.0", "fov = 40.0\naperture_radius = 0.1\nfocus_distance = 0");
    assert_err(
        &scene_text(&cam, REST),
        "t.toml:6:18: camera.focus_distance: must be positive, got 0",
        "",
    );
}

#[test]
fn render_semantic_errors() {
    let t = scene_text(CAMERA, &format!("{REST}\n[render]\nspp = 0\n"));
    assert_err(&t, "t.toml:22:7: render.spp: must be in 1..=4294967295, got 0", "");
    let t = scene_text(CAMERA, &format!("{REST}\n[render]\nseed = -3\n"));
    assert_err(&t, "t.toml:22:8: render.seed: must be at least 0, got -3", "");
    // max_depth takes what the CLI takes, not a silent clamp.
    let t = scene_text(CAMERA, &format!("{REST}\n[render]\nmax_depth = 0\n"));
    assert_err(&t, "t.toml:22:13: render.max_depth: must be in 1..=64, got 0", "");
    let t = scene_text(CAMERA, &format!("{REST}\n[render]\nmax_depth = 4000000000\n"));
    assert_err(
        &t,
        "t.toml:22:13: render.max_depth: must be in 1..=64, got 4000000000",
        "",
    );
    // manifold_nee is a boolean; a number is a type error at its line.
    let t = scene_text(CAMERA, &format!("{REST}\n[render]\nmanifold_nee = 3\n"));
    assert_err(&t, "t.toml:22:", "manifold_nee");
}

/// An unknown type is reported as such even when the table also has fields that no known
/// type takes.
#[test]
fn unknown_type_is_reported_before_its_fields() {
    let rest = format!("{REST}\n[[light]]\ntype = \"projector\"\ncone = 30.0\n");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:",
        "light[1].type: unknown light type `projector`",
    );
    let rest = REST.replace("type = \"lambertian\"", "type = \"velvet\"\nroughness = 0.1");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:",
        "material[0].type: unknown material type `velvet`",
    );
    let rest = REST.replace("type = \"sphere\"", "type = \"torus\"\nminor_radius = 0.1");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:",
        "shape[0].type: unknown shape type `torus`",
    );
}

/// A far camera is named as such, not as "look_at equals position" (f32 overflow).
#[test]
fn far_camera_is_named() {
    let far = CAMERA.replace("position = [0.0, 1.0, 3.0]", "position = [0, 1, 1e38]");
    assert_err(&scene_text(&far, REST), "t.toml:2:", "camera.position: the camera is");
    let same = CAMERA.replace("look_at = [0.0, 1.0, 0.0]", "look_at = [0.0, 1.0, 3.0]");
    assert_err(&scene_text(&same, REST), "t.toml:3:", "look_at equals position");
}

/// Arrays longer (or shorter) than their field takes are errors, not silently truncated.
#[test]
fn array_lengths_are_exact() {
    let long_position = CAMERA.replace("position = [0.0, 1.0, 3.0]", "position = [0, 1, 3, 4]");
    assert_err(&scene_text(&long_position, REST), "t.toml:2:", "camera.position");
    assert_err(&scene_text(&long_position, REST), "t.toml:2:", "array of 3 numbers");
    let long_res = CAMERA.replace("resolution = [64, 32]", "resolution = [32, 24, 99]");
    assert_err(&scene_text(&long_res, REST), "t.toml:5:", "array of 2 numbers");
    let short = CAMERA.replace("look_at = [0.0, 1.0, 0.0]", "look_at = [0.0, 1.0]");
    assert_err(&scene_text(&short, REST), "t.toml:3:", "array of 3 numbers");
    let rest = format!("{REST}\n[[light]]\ntype = \"distant\"\ndirection = [0, -1, 0, 1]\n");
    assert_err(&scene_text(CAMERA, &rest), "t.toml:", "array of 3 numbers");
    let rest = format!("{REST}\n[[region]]\nname = \"r\"\nrect = [0, 0, 1, 1, 1]\n");
    assert_err(&scene_text(CAMERA, &rest), "t.toml:", "array of 4 numbers");
    let rest = REST.replace("albedo = 0.5", "albedo = { rgb = [0.5, 0.5, 0.5, 0.5] }");
    assert_err(&scene_text(CAMERA, &rest), "t.toml:", "array of 3 numbers");
}

#[test]
fn manifold_nee_setting() {
    let s = ok(&scene_text(
        CAMERA,
        &format!("{REST}\n[render]\nmanifold_nee = false\n"),
    ));
    assert_eq!(s.render.manifold_nee, Some(false));
    assert_eq!(ok(&scene_text(CAMERA, REST)).render.manifold_nee, None);
}

#[test]
fn material_errors() {
    let rest = REST.replace("material = \"white\"", "material = \"whte\"");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:15:12: shape[0].material: unknown material `whte`; defined materials: white",
        "",
    );
    let rest = REST.replace("albedo = 0.5", "albedo = 1.5");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:10:10: material[0].albedo: a reflectance must lie in [0, 1]",
        "",
    );
    let rest = REST.replace("\"lambertian\"", "\"mirror\"");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:9:8: material[0].type: unknown material type `mirror`",
        "lambertian",
    );
    let rest = format!("{REST}\n[[material]]\nname = \"white\"\ntype = \"lambertian\"\nalbedo = 0.1\n");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:22:8: material[1].name: duplicate material name `white`",
        "",
    );
    let rest = REST.replace("albedo = 0.5", "albedo = 0.5\nemission = { scale = -1 }");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:11:22: material[0].emission.scale: must not be negative",
        "",
    );
    let rest = REST.replace("albedo = 0.5", "albedo = 0.5\nemission = { spectrum = -1 }");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:11:25: material[0].emission.spectrum: an emission spectrum must not be negative",
        "",
    );
}

#[test]
fn spectrum_errors() {
    let rest = REST.replace("albedo = 0.5", "albedo = \"D66\"");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:10:10: material[0].albedo: unknown spectrum `D66`; known names: D65, A, E, F1,",
        "F12",
    );
    let rest = REST.replace("albedo = 0.5", "albedo = { nm = [500, 400], values = [0.1, 0.2] }");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:10:10: material[0].albedo: invalid spectrum table: wavelengths must be strictly increasing",
        "",
    );
    let rest = REST.replace("albedo = 0.5", "albedo = { nm = [400, 500], values = [0.1] }");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:10:10: material[0].albedo: invalid spectrum table:",
        "same length",
    );
    let rest = REST.replace("albedo = 0.5", "albedo = { nm = [400, 500] }");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:10:10: material[0].albedo.values: missing field `values`",
        "",
    );
    let rest = REST.replace("radiance = 1.0", "radiance = 1.0\nspectrum = { blackbody = -5 }");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:20:12: light[0].spectrum: blackbody temperature must be positive",
        "",
    );
    let rest = REST.replace(
        "radiance = 1.0",
        "radiance = 1.0\nspectrum = { blackbody = 5000, nm = [1, 2] }",
    );
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:20:12: light[0].spectrum: a spectrum table must be exactly one of",
        "",
    );
}

#[test]
fn shape_errors() {
    let rest = REST.replace("radius = 1.0", "radius = -1.0");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:14:10: shape[0].radius: must be positive, got -1",
        "",
    );
    let rest = REST.replace("\"sphere\"", "\"teapot\"");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:13:8: shape[0].type: unknown shape type `teapot`",
        "obj, quad, disk, box, sphere, cylinder",
    );
    let rest = REST.replace("\"sphere\"", "\"quad\"");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:14:10: shape[0].radius: `radius` is not a field of a `quad` shape",
        "size, material, transform",
    );
    let rest = REST
        .replace("\"sphere\"", "\"box\"")
        .replace("radius = 1.0", "size = [1, 2]");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:14:8: shape[0].size: a `box` size needs 3 numbers, got 2",
        "",
    );
    let rest = REST.replace("radius = 1.0", "radius = 1.0\nsubdivisions = 12");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:15:16: shape[0].subdivisions: must be in 0..=9, got 12",
        "",
    );
    let rest = REST.replace("radius = 1.0", "radius = 1.0\ntransform = { scale = [1, 0, 1] }");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:15:23: shape[0].transform.scale: scale components must be non-zero",
        "",
    );
    let rest = REST.replace("radius = 1.0", "radius = 1.0\ntransform = { rotate = [1, 2] }");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:15:24: shape[0].transform.rotate: invalid length 2",
        "",
    );
    let rest = REST.replace("radius = 1.0", "radius = 1.0\ntransform = { scale = \"big\" }");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:15:23: shape[0].transform.scale: invalid type: string",
        "a number or an array of 3 numbers",
    );
}

#[test]
fn light_errors() {
    let rest = REST.replace(
        "type = \"environment\"\nradiance = 1.0",
        "type = \"distant\"\ndirection = [0, 0, 0]\nirradiance = 1",
    );
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:19:13: light[0].direction: zero-length direction",
        "",
    );
    let rest = REST.replace(
        "type = \"environment\"\nradiance = 1.0",
        "type = \"distant\"\nirradiance = 1",
    );
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:18:8: light[0].direction: a `distant` light needs `direction`",
        "",
    );
    let rest = REST.replace("radiance = 1.0", "radiance = 1.0\ndirection = [0, 1, 0]");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:20:13: light[0].direction: `direction` is not a field of a `environment` light",
        "",
    );
    let rest = REST.replace("\"environment\"", "\"projector\"");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:18:8: light[0].type: unknown light type `projector`",
        "distant, point, spot, environment",
    );
    // Point and spot lights: required fields, ranges, fields of the other kind.
    let light = |body: &str| REST.replace("type = \"environment\"\nradiance = 1.0", body);
    for (body, prefix) in [
        (
            "type = \"point\"\nintensity = 1",
            "t.toml:18:8: light[0].position: a `point` light needs `position`",
        ),
        (
            "type = \"point\"\nposition = [0, 2, 0]",
            "t.toml:18:8: light[0].intensity: a `point` light needs `intensity`",
        ),
        (
            "type = \"point\"\nposition = [0, 2, 0]\nintensity = -1",
            "t.toml:20:13: light[0].intensity: must not be negative",
        ),
        (
            "type = \"point\"\nposition = [0, 2e13, 0]\nintensity = 1",
            "t.toml:19:12: light[0].position: must lie within 1e12 m of the origin",
        ),
        (
            "type = \"point\"\nposition = [0, 2, 0]\nintensity = 1\ncutoff_angle = 10",
            "t.toml:21:16: light[0].cutoff_angle: `cutoff_angle` is not a field of a `point` light",
        ),
        (
            "type = \"spot\"\nposition = [0, 2, 0]\nintensity = 1",
            "t.toml:18:8: light[0].direction: a `spot` light needs `direction` (its axis)",
        ),
        (
            "type = \"spot\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\nintensity = 1\ncutoff_angle = 0",
            "t.toml:22:16: light[0].cutoff_angle: must be in (0, 180] degrees, got 0",
        ),
        (
            "type = \"spot\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\nintensity = 1\ncutoff_angle = 10\nbeam_width = 12",
            "t.toml:23:14: light[0].beam_width: must be in [0, cutoff_angle] = [0, 10] degrees, got 12",
        ),
        (
            "type = \"spot\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\nintensity = 1\nfalloff = \"linear\"",
            "t.toml:22:11: light[0].falloff: unknown falloff `linear`; expected \"angle\" or \"cosine\"",
        ),
    ] {
        assert_err(&scene_text(CAMERA, &light(body)), prefix, "");
    }
    let rest = format!("{REST}\n[[light]]\ntype = \"environment\"\nradiance = 2.0\n");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:22:8: light[1].type: at most one environment light is allowed",
        "",
    );
    let rest = REST.replace("radiance = 1.0", "radiance = -1.0");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:19:12: light[0].radiance: must not be negative",
        "",
    );
}

#[test]
fn point_and_spot_lights_parse_with_their_defaults() {
    let rest = REST.replace(
        "type = \"environment\"\nradiance = 1.0",
        "type = \"point\"\nposition = [0, 2, 0]\nintensity = 3\n\n[[light]]\ntype = \"spot\"\nposition = [1, 2, 0]\ndirection = [0, -2, 0]\nintensity = 5\nspectrum = \"A\"",
    );
    let s = ok(&scene_text(CAMERA, &rest));
    let p = &s.point_lights[0];
    assert_eq!((p.position, p.intensity, p.spot), (Vec3::new(0.0, 2.0, 0.0), 3.0, None));
    let spot = s.point_lights[1].spot.unwrap();
    assert_eq!(spot.direction, -Vec3::Y);
    assert!((spot.cutoff - 20f32.to_radians()).abs() < 1e-7 && (spot.beam_width - 15f32.to_radians()).abs() < 1e-7);
    assert_eq!(spot.falloff, SpotFalloff::Angle);
    // The falloff: 1 in the core, 0 beyond the cutoff, linear in angle or t² between.
    let at = |deg: f32| deg.to_radians().cos();
    assert_eq!((spot.factor(at(10.0)), spot.factor(at(20.5))), (1.0, 0.0));
    assert!((spot.factor(at(17.5)) - 0.5).abs() < 1e-4);
    let smooth = Spot {
        falloff: SpotFalloff::Cosine,
        ..spot
    };
    let t = (at(17.5) - at(20.0)) / (at(15.0) - at(20.0));
    assert!((smooth.factor(at(17.5)) - t * t).abs() < 1e-5);
}

#[test]
fn no_light() {
    let rest = REST.replace("[[light]]\ntype = \"environment\"\nradiance = 1.0\n", "");
    assert_err(&scene_text(CAMERA, &rest), "t.toml:1:1: light: scene has no light", "");
    // An emissive material that no shape uses does not count; one that a shape uses does.
    let emissive = rest.replace("albedo = 0.5", "albedo = 0.5\nemission = { scale = 1.0 }");
    let s = ok(&scene_text(CAMERA, &emissive));
    assert!(s.distant_lights.is_empty() && s.environment.is_none());
    let unused = format!(
        "{}\n[[material]]\nname = \"lamp\"\ntype = \"lambertian\"\nalbedo = 0\nemission = {{ scale = 1 }}\n",
        rest
    );
    assert_err(
        &scene_text(CAMERA, &unused),
        "t.toml:1:1: light: scene has no light",
        "",
    );
}

#[test]
fn unreadable_scene_file() {
    let e = load(Path::new("/nonexistent/glint/scene.toml")).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("/nonexistent/glint/scene.toml:1:1: scene: cannot read scene file"),
        "{e}"
    );
}

// ---- OBJ -------------------------------------------------------------------------------

fn obj_scene(file: &str) -> String {
    scene_text(
        CAMERA,
        &REST.replace(
            "type = \"sphere\"\nradius = 1.0",
            &format!("type = \"obj\"\nfile = \"{file}\""),
        ),
    )
}

#[test]
fn relative_obj_resolves_against_scene_folder() {
    let dir = temp_dir("obj-rel");
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    // Two triangles, one wound clockwise relative to the vertex normals (+Z): it is flipped.
    std::fs::write(
        dir.join("meshes/tri.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 2//1 3//1 4//1\n",
    )
    .unwrap();
    let scene_path = dir.join("scene.toml");
    std::fs::write(&scene_path, obj_scene("meshes/tri.obj")).unwrap();
    let s = load(&scene_path).unwrap();
    assert_eq!(s.mesh.indices.len(), 2);
    for t in &s.mesh.indices {
        let n = tri_cross(&s.mesh.positions, t);
        assert!(n.z > 0.0);
        for &i in t {
            assert_eq!(s.mesh.normals[i as usize], Vec3::Z);
        }
    }
    // Without vertex normals: flat shading, one normal per face, quads triangulated.
    std::fs::write(
        dir.join("meshes/flat.obj"),
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n",
    )
    .unwrap();
    std::fs::write(&scene_path, obj_scene("meshes/flat.obj")).unwrap();
    let s = load(&scene_path).unwrap();
    assert_eq!(s.mesh.indices.len(), 2);
    assert!(s.mesh.normals.iter().all(|&n| n == Vec3::Z));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Light strengths past f32's headroom are errors, not black images with dropped samples.
#[test]
fn overflowing_light_strengths_are_errors() {
    let too_big = "must be at most 1e20, got 1e38";
    let rest = REST.replace("albedo = 0.5", "albedo = 0.5\nemission = { scale = 1e38 }");
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:11:22: material[0].emission.scale:",
        too_big,
    );
    let rest = REST.replace("radiance = 1.0", "radiance = 1e38");
    assert_err(&scene_text(CAMERA, &rest), "t.toml:19:12: light[0].radiance:", too_big);
    let light = |l: &str| scene_text(CAMERA, &REST.replace("type = \"environment\"\nradiance = 1.0", l));
    let distant = "type = \"distant\"\ndirection = [0, -1, 0]\nirradiance = 1e38";
    assert_err(&light(distant), "t.toml:20:14: light[0].irradiance:", too_big);
    assert_err(
        &light("type = \"sky\"\ndirection = [0, -1, 0]\nscale = 1e38"),
        "t.toml:20:9: light[0].scale:",
        too_big,
    );
    // The limit itself is accepted.
    ok(&scene_text(CAMERA, &REST.replace("radiance = 1.0", "radiance = 1e20")));
}

/// Geometry that f32 cannot trace is an error naming the shape's field, not a silent drop:
/// areas are taken in f64, so spheres from 1e-12 m to 1e11 m all keep their 5120 triangles.
#[test]
fn extreme_sizes_are_errors_or_kept() {
    let sphere =
        |r: &str, extra: &str| scene_text(CAMERA, &REST.replace("radius = 1.0", &format!("radius = {r}{extra}")));
    for r in ["1e11", "1e-12", "1e-9", "1e9"] {
        assert_eq!(ok(&sphere(r, "")).mesh.indices.len(), 5120, "radius {r}");
    }
    assert_err(&sphere("1e17", ""), "t.toml:14:", "shape[0].radius: a vertex lies at");
    assert_err(&sphere("1e30", ""), "t.toml:14:", "keeps the scene within 1e12 m");
    assert_err(
        &sphere("1e-15", ""),
        "t.toml:14:",
        "shape[0].radius: all 5120 triangles are smaller than 1e-30 m²",
    );
    assert_err(&sphere("1e-30", ""), "t.toml:14:", "smaller than 1e-30 m²");
    let t = |tf: &str| sphere("1.0", &format!("\ntransform = {{ {tf} }}"));
    assert_err(&t("scale = 1e30"), "t.toml:15:", "shape[0].transform: a vertex lies at");
    assert_err(
        &t("scale = 1e-30"),
        "t.toml:15:",
        "shape[0].transform: all 5120 triangles are smaller",
    );
    assert_err(
        &t("translate = [0, 0, 1e38]"),
        "t.toml:15:",
        "shape[0].transform: a vertex lies at",
    );
    // A unit sphere 1e9 m out on every axis: f32 spacing there (64 m) collapses every triangle.
    assert_err(
        &t("translate = [1e9, 1e9, 1e9]"),
        "t.toml:15:",
        "all 5120 triangles have zero area",
    );
    let far = CAMERA
        .replace("position = [0.0, 1.0, 3.0]", "position = [1e15, 1.0, 3.0]")
        .replace("look_at = [0.0, 1.0, 0.0]", "look_at = [1e15, 1.0, 0.0]");
    assert_err(&scene_text(&far, REST), "t.toml:2:", "1e15 m from the origin");
}

#[test]
fn obj_outside_f32_range_or_without_area_is_an_error() {
    let dir = temp_dir("obj-extreme");
    let scene_path = dir.join("scene.toml");
    std::fs::write(&scene_path, obj_scene("m.obj")).unwrap();
    let load_err = |obj: &str| {
        std::fs::write(dir.join("m.obj"), obj).unwrap();
        load(&scene_path).map(|_| ()).unwrap_err().to_string()
    };
    let e = load_err("v 0 0 0\nv 1e18 0 0\nv 0 1e18 0\nf 1 2 3\n");
    assert!(e.contains("shape[0].file: a vertex lies at (1.000e18, 0, 0)"), "{e}");
    let e = load_err("v 0 0 0\nv 1 0 0\nv 2 0 0\nv 5 5 5\nf 1 2 3\nf 1 1 4\n");
    assert!(e.contains("shape[0].file: all 2 triangles have zero area"), "{e}");
    // One real triangle among degenerate ones is kept, alone.
    std::fs::write(
        dir.join("m.obj"),
        "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\n",
    )
    .unwrap();
    assert_eq!(load(&scene_path).unwrap().mesh.indices.len(), 1);
}

#[test]
fn missing_obj() {
    let dir = temp_dir("obj-missing");
    let scene_path = dir.join("scene.toml");
    std::fs::write(&scene_path, obj_scene("meshes/nope.obj")).unwrap();
    let e = load(&scene_path).unwrap_err().to_string();
    let expect = format!(
        "{}:14:8: shape[0].file: OBJ file {} not found",
        scene_path.display(),
        dir.join("meshes/nope.obj").display()
    );
    assert_eq!(e, expect);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn broken_obj() {
    let dir = temp_dir("obj-broken");
    let scene_path = dir.join("scene.toml");
    let obj = dir.join("bad.obj");
    for (text, what) in [
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n",
            "face vertex index out of bounds",
        ),
        ("v 0 zero 0\nf 1 1 1\n", "position parse error"),
        ("v 0 0 0\n", "contains no triangles"),
        ("v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n", "is not finite"),
    ] {
        std::fs::write(&obj, text).unwrap();
        std::fs::write(&scene_path, obj_scene("bad.obj")).unwrap();
        let e = load(&scene_path).unwrap_err().to_string();
        let prefix = format!("{}:14:8: shape[0].file: ", scene_path.display());
        assert!(e.starts_with(&prefix), "{e}");
        assert!(e.contains(&obj.display().to_string()), "{e}");
        assert!(e.contains(what), "{e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn obj_path_that_is_a_folder() {
    let dir = temp_dir("obj-folder");
    std::fs::create_dir_all(dir.join("m.obj")).unwrap();
    let e = load_str(&obj_scene("m.obj"), &dir.join("s.toml")).unwrap_err();
    assert!(e.message.ends_with("m.obj is not a file"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

// ---- procedural shapes and transforms through the loader -------------------------------

fn one_shape(shape: &str) -> Scene {
    let rest = format!(
        "\n[[material]]\nname = \"m\"\ntype = \"lambertian\"\nalbedo = 0.5\n\n[[shape]]\n{shape}\nmaterial = \"m\"\n\n[[light]]\ntype = \"environment\"\nradiance = 1\n"
    );
    ok(&scene_text(CAMERA, &rest))
}

fn mesh_area(m: &TriangleMesh) -> f64 {
    m.indices
        .iter()
        .map(|t| tri_cross(&m.positions, t).length() as f64 * 0.5)
        .sum()
}

/// Geometric normals agree with shading normals everywhere.
fn assert_winding(m: &TriangleMesh) {
    for t in &m.indices {
        let ng = tri_cross(&m.positions, t);
        for &i in t {
            assert!(ng.dot(m.normals[i as usize]) > 0.0);
        }
    }
}

#[test]
fn sphere_area_within_one_percent() {
    let s = one_shape("type = \"sphere\"\nradius = 2.0");
    let exact = 4.0 * std::f64::consts::PI * 4.0;
    assert!((mesh_area(&s.mesh) / exact - 1.0).abs() < 0.01);
    assert_winding(&s.mesh);
    let s = one_shape("type = \"sphere\"\nradius = 1.0\nsubdivisions = 2");
    assert_eq!(s.mesh.indices.len(), 320);
}

#[test]
fn box_room_and_disk_and_cylinder() {
    let s = one_shape("type = \"box\"\nsize = [1, 2, 3]");
    assert!((mesh_area(&s.mesh) - 22.0).abs() < 1e-4);
    for t in &s.mesh.indices {
        let c: Vec3 = t.iter().map(|&i| s.mesh.positions[i as usize]).sum::<Vec3>() / 3.0;
        assert!(tri_cross(&s.mesh.positions, t).dot(c) > 0.0, "outward");
    }
    assert_winding(&s.mesh);
    let s = one_shape("type = \"box\"\nsize = [1, 2, 3]\nflip_normals = true");
    for t in &s.mesh.indices {
        let c: Vec3 = t.iter().map(|&i| s.mesh.positions[i as usize]).sum::<Vec3>() / 3.0;
        assert!(tri_cross(&s.mesh.positions, t).dot(c) < 0.0, "inward");
    }
    assert_winding(&s.mesh);
    let s = one_shape("type = \"disk\"\nradius = 1.0\nsegments = 256");
    assert_eq!(s.mesh.indices.len(), 254);
    assert!((mesh_area(&s.mesh) / std::f64::consts::PI - 1.0).abs() < 1e-3);
    let s = one_shape("type = \"cylinder\"\nradius = 1.0\nheight = 2.0\ncapped = false");
    assert_eq!(s.mesh.indices.len(), 128);
    assert!((mesh_area(&s.mesh) / (4.0 * std::f64::consts::PI) - 1.0).abs() < 2e-3);
    assert_winding(&s.mesh);
}

#[test]
fn transforms_through_loader() {
    let s = one_shape(
        "type = \"quad\"\nsize = [2, 4]\ntransform = { translate = [1, 2, 3], rotate = [-90, 0, 0], scale = [3, 1, 1] }",
    );
    // Scaled to 6 x 4, rotated so the normal is +Y, moved to (1, 2, 3).
    assert!((mesh_area(&s.mesh) - 24.0).abs() < 1e-4);
    for p in &s.mesh.positions {
        assert!((p.y - 2.0).abs() < 1e-6);
        assert!((p.x - 1.0).abs() <= 3.0 + 1e-5 && (p.z - 3.0).abs() <= 2.0 + 1e-5);
    }
    for n in &s.mesh.normals {
        assert!(n.abs_diff_eq(Vec3::Y, 1e-6));
    }
    assert_winding(&s.mesh);
    let s = one_shape("type = \"sphere\"\nradius = 1\ntransform = { scale = 2, translate = [0, 5, 0] }");
    for p in &s.mesh.positions {
        assert!(((*p - Vec3::new(0.0, 5.0, 0.0)).length() - 2.0).abs() < 1e-5);
    }
    // Mirroring keeps the winding consistent with the normals.
    let s = one_shape("type = \"sphere\"\nradius = 1\nsubdivisions = 1\ntransform = { scale = [-1, 1, 1] }");
    assert_winding(&s.mesh);
}

#[test]
fn shapes_merge_with_material_indices() {
    let rest = "
[[material]]
name = \"a\"
type = \"lambertian\"
albedo = 0.1
[[material]]
name = \"b\"
type = \"lambertian\"
albedo = 0.2
[[shape]]
type = \"quad\"
size = [1, 1]
material = \"b\"
[[shape]]
type = \"box\"
size = [1, 1, 1]
material = \"a\"
[[light]]
type = \"environment\"
radiance = 1
";
    let s = ok(&scene_text(CAMERA, rest));
    assert_eq!(s.mesh.indices.len(), 14);
    assert_eq!(s.mesh.material, [vec![1; 2], vec![0; 12]].concat());
    assert!(s
        .mesh
        .indices
        .iter()
        .flatten()
        .all(|&i| (i as usize) < s.mesh.positions.len()));
}

// ---- example scenes ----------------------------------------------------------------------

#[test]
fn example_cornell() {
    let s = load(&example("cornell.toml")).unwrap();
    assert_eq!((s.camera.width, s.camera.height), (256, 256));
    assert_eq!(
        s.render,
        RenderSettings {
            spp: Some(16),
            max_depth: Some(8),
            seed: Some(1),
            mode: None,
            manifold_nee: None
        }
    );
    assert_eq!(s.mesh.indices.len(), 6 * 2 + 2 * 12);
    assert!(s.distant_lights.is_empty() && s.environment.is_none());
    let light = s.materials.iter().position(|m| m.emission.is_some()).unwrap() as u32;
    let light_tris: Vec<_> = s
        .mesh
        .indices
        .iter()
        .zip(&s.mesh.material)
        .filter(|(_, &m)| m == light)
        .collect();
    assert_eq!(light_tris.len(), 2);
    for (t, _) in light_tris {
        let n = tri_cross(&s.mesh.positions, t).normalize();
        assert!(n.abs_diff_eq(-Vec3::Y, 1e-5), "light faces down: {n}");
    }
    assert_winding(&s.mesh);
    // Every wall faces the room's centre.
    let centre = Vec3::new(0.0, 1.0, 0.0);
    for (t, &m) in s.mesh.indices.iter().zip(&s.mesh.material).take(10) {
        let p = s.mesh.positions[t[0] as usize];
        assert!(tri_cross(&s.mesh.positions, t).dot(centre - p) > 0.0, "material {m}");
    }
}

#[test]
fn example_furnace() {
    let s = load(&example("furnace.toml")).unwrap();
    let env = s.environment.as_ref().unwrap();
    assert_eq!(env.scale, 1.0);
    assert_eq!(s.spectra[env.spectrum as usize], spectral::named("D65").unwrap());
    let MaterialKind::Lambertian(Lambertian { albedo, .. }) = s.materials[0].kind else {
        panic!("not lambertian")
    };
    assert_eq!(s.spectra[albedo as usize], spectral::constant(1.0));
}

#[test]
fn example_dense() {
    let s = load(&example("dense.toml")).unwrap();
    assert!(s.mesh.indices.len() >= 1_000_000, "{}", s.mesh.indices.len());
    assert_eq!(s.distant_lights.len(), 1);
    assert!(s.environment.is_some());
}

// ---- optical materials, RGB values, environment maps -------------------------------------

/// A scene whose only material (`m`, lines 7–8 + `body` from line 9) is used by a sphere.
fn with_material(body: &str) -> String {
    format!(
        "{CAMERA}\n[[material]]\nname = \"m\"\n{body}\n\n[[shape]]\ntype = \"sphere\"\nradius = 1.0\nsubdivisions = 0\nmaterial = \"m\"\n\n[[light]]\ntype = \"environment\"\nradiance = 1.0\n"
    )
}

fn material_of(body: &str) -> (Scene, MaterialKind) {
    let s = ok(&with_material(body));
    let k = s.materials[0].kind.clone();
    (s, k)
}

fn ior_of(kind: &MaterialKind) -> Ior {
    match kind {
        MaterialKind::SmoothDielectric(SmoothDielectric { ior })
        | MaterialKind::SmoothConductor(SmoothConductor { ior })
        | MaterialKind::RoughConductor(RoughConductor { ior, .. })
        | MaterialKind::RoughDielectric(RoughDielectric { ior, .. })
        | MaterialKind::Grating(Grating { ior, .. })
        | MaterialKind::Birefringent(Birefringent { ior, .. }) => ior.clone(),
        MaterialKind::CoatedRough(CoatedRough { ior, .. }) => ior.clone(),
        MaterialKind::ThinFilm(ThinFilm { substrate, .. }) => substrate.clone(),
        MaterialKind::Lambertian(_) | MaterialKind::Polarizer(_) => panic!("{kind:?} has no IOR"),
        MaterialKind::Plastic(_) => panic!("plastic's coat index is a number, not an Ior"),
    }
}

#[test]
fn thin_film_layers_and_substrate() {
    let (s, k) = material_of(
        "type = \"thin_film\"\nlayers = [{ thickness = 120.0, ior = 2.3 }, { thickness = 0.0, ior = \"mgf2\" }]\nsubstrate = \"au\"",
    );
    let MaterialKind::ThinFilm(ThinFilm {
        layers,
        substrate,
        free_standing,
        thickness_noise,
        thickness_texture,
        coverage,
    }) = k
    else {
        panic!("{k:?}")
    };
    assert_eq!(thickness_noise, None);
    assert_eq!(thickness_texture, None);
    assert_eq!(coverage, None);
    assert_eq!(layers.len(), 2);
    assert_eq!(layers[0].thickness_nm, 120.0);
    assert_eq!(layers[1].thickness_nm, 0.0);
    assert!(!free_standing);
    assert!(
        s.spectra[substrate.k as usize].0.iter().all(|&k| k > 1.0),
        "gold absorbs"
    );
    // Free-standing: the substrate is the outside (n = 1, k = 0).
    let (s, k) = material_of("type = \"thin_film\"\nlayers = [{ thickness = 300.0, ior = 1.33 }]");
    let MaterialKind::ThinFilm(ThinFilm {
        substrate,
        free_standing,
        ..
    }) = k
    else {
        panic!("{k:?}")
    };
    assert!(free_standing);
    assert!(s.spectra[substrate.n as usize].0.iter().all(|&n| n == 1.0));
}

#[test]
fn thin_film_errors_name_the_field() {
    for (body, field) in [
        ("type = \"thin_film\"", "material[0].layers"),
        ("type = \"thin_film\"\nlayers = []", "material[0].layers"),
        (
            "type = \"thin_film\"\nlayers = [{ thickness = -1.0, ior = 1.3 }]",
            "material[0].layers[0].thickness",
        ),
        (
            "type = \"thin_film\"\nlayers = [{ thickness = 10.0, ior = -1.3 }]",
            "material[0].layers[0].ior",
        ),
        ("type = \"thin_film\"\nlayers = [{ thickness = 10.0 }]", "material[0]"),
        (
            "type = \"thin_film\"\nlayers = [{ thickness = 10.0, ior = 1.3 }]\nalbedo = 0.5",
            "material[0].albedo",
        ),
        (
            "type = \"dielectric\"\nior = 1.5\nlayers = [{ thickness = 10.0, ior = 1.3 }]",
            "material[0].layers",
        ),
    ] {
        let e = crate::scene::load_str(&with_material(body), std::path::Path::new("x.toml"))
            .err()
            .unwrap_or_else(|| panic!("accepted {body}"));
        let msg = e.to_string();
        assert!(msg.contains(field), "{body}: {msg}");
    }
}

#[test]
fn coated_rough_and_thickness_noise() {
    let (_, k) = material_of(
        "type = \"coated_rough\"\nior = \"cu\"\nlayers = [{ thickness = 110.0, ior = \"cu2o\" }]\nsigma_h = 0.03\n\
         psd = { type = \"abc\", b = 4.0 }\nthickness_noise = { amplitude = 0.5, scale_mm = 120.0 }",
    );
    let MaterialKind::CoatedRough(CoatedRough {
        layers,
        surface,
        thickness_noise,
        ..
    }) = k
    else {
        panic!("{k:?}")
    };
    assert_eq!(layers[0].thickness_nm, 110.0);
    assert_eq!(surface.sigma_h_um, 0.03);
    assert_eq!(
        thickness_noise,
        Some(ThicknessNoise {
            amplitude: 0.5,
            scale_mm: 120.0,
            octaves: 4
        })
    );
    let film = "type = \"thin_film\"\nlayers = [{ thickness = 10.0, ior = 1.3 }]\n";
    let coated = "type = \"coated_rough\"\nior = \"au\"\nlayers = [{ thickness = 10.0, ior = 1.3 }]\n";
    for (body, field) in [
        (
            format!("{coated}psd = {{ type = \"abc\", b = 4.0 }}"),
            "material[0].sigma_h",
        ),
        (format!("{coated}sigma_h = 0.03"), "material[0].psd"),
        (
            format!("{film}thickness_noise = {{ amplitude = -0.1, scale_mm = 1.0 }}"),
            "material[0].thickness_noise.amplitude",
        ),
        (
            format!("{film}thickness_noise = {{ amplitude = 0.1, scale_mm = 0.0 }}"),
            "material[0].thickness_noise.scale_mm",
        ),
        (
            format!("{film}thickness_noise = {{ amplitude = 0.1, scale_mm = 1.0, octaves = 9 }}"),
            "material[0].thickness_noise.octaves",
        ),
        (
            "type = \"rough_conductor\"\nior = \"au\"\nsigma_h = 0.1\npsd = { type = \"abc\", b = 4.0 }\n\
             thickness_noise = { amplitude = 0.1, scale_mm = 1.0 }"
                .to_string(),
            "material[0].thickness_noise",
        ),
    ] {
        let e = crate::scene::load_str(&with_material(&body), std::path::Path::new("x.toml"))
            .err()
            .unwrap_or_else(|| panic!("accepted {body}"));
        let msg = e.to_string();
        assert!(msg.contains(field) && msg.starts_with("x.toml:"), "{body}: {msg}");
    }
}

#[test]
fn dielectric_ior_forms() {
    // Constant: not dispersive, k = 0.
    let (s, k) = material_of("type = \"dielectric\"\nior = 1.5");
    let MaterialKind::SmoothDielectric(SmoothDielectric { ior }) = k else {
        panic!("{k:?}")
    };
    assert!(!ior.dispersive);
    assert_eq!(s.spectra[ior.n as usize], spectral::constant(1.5));
    assert_eq!(s.spectra[ior.k as usize], spectral::constant(0.0));
    // Integer IOR.
    let (s, k) = material_of("type = \"dielectric\"\nior = 2");
    assert_eq!(s.spectra[ior_of(&k).n as usize], spectral::constant(2.0));
    // Named table, case-insensitive.
    let (s, k) = material_of("type = \"dielectric\"\nior = \"BK7\"");
    let ior = ior_of(&k);
    assert!(ior.dispersive);
    let (n, kk) = spectral::named_ior("bk7").unwrap();
    assert_eq!((&s.spectra[ior.n as usize], &s.spectra[ior.k as usize]), (&n, &kk));
    // Cauchy: the paper's prism, η(550) = 1.2.
    let (s, k) = material_of("type = \"dielectric\"\nior = { cauchy = [1.18347107, 0.005] }");
    let ior = ior_of(&k);
    assert!(ior.dispersive);
    assert!((spectral::eval(&s.spectra[ior.n as usize], 550.0) - 1.2).abs() < 1e-6);
    // Cauchy with B = 0 is not dispersive.
    let (_, k) = material_of("type = \"dielectric\"\nior = { cauchy = [1.5, 0] }");
    assert!(!ior_of(&k).dispersive);
    // Sellmeier (N-BK7 coefficients) agrees with the table.
    let (s, k) = material_of(
        "type = \"dielectric\"\nior = { sellmeier = { b = [1.03961212, 0.231792344, 1.01046945], c = [0.00600069867, 0.0200179144, 103.560653] } }",
    );
    let ior = ior_of(&k);
    assert!(ior.dispersive);
    assert!((spectral::eval(&s.spectra[ior.n as usize], 550.0) - 1.51852).abs() < 1e-5);
    // { n, k } with spectrum values; k optional.
    let (s, k) =
        material_of("type = \"dielectric\"\nior = { n = { nm = [400, 700], values = [1.6, 1.5] }, k = 0.001 }");
    let ior = ior_of(&k);
    assert!(ior.dispersive);
    assert!((spectral::eval(&s.spectra[ior.n as usize], 550.0) - 1.55).abs() < 1e-6);
    assert_eq!(s.spectra[ior.k as usize], spectral::constant(0.001));
    let (s, k) = material_of("type = \"dielectric\"\nior = { n = 1.33 }");
    let ior = ior_of(&k);
    assert!(!ior.dispersive);
    assert_eq!(s.spectra[ior.k as usize], spectral::constant(0.0));
}

#[test]
fn conductor_and_rough_materials() {
    let (s, k) = material_of("type = \"conductor\"\nior = \"Au\"");
    let MaterialKind::SmoothConductor(SmoothConductor { ior }) = k else {
        panic!("{k:?}")
    };
    let (n, kk) = spectral::named_ior("au").unwrap();
    assert_eq!((&s.spectra[ior.n as usize], &s.spectra[ior.k as usize]), (&n, &kk));
    let (s, k) = material_of("type = \"conductor\"\nior = { n = 0.2, k = 3.5 }");
    let ior = ior_of(&k);
    assert_eq!(s.spectra[ior.k as usize], spectral::constant(3.5));
    // Rough conductor, ABC PSD with the default C = 3.
    let (_, k) =
        material_of("type = \"rough_conductor\"\nior = \"al\"\nsigma_h = 0.05\npsd = { type = \"abc\", b = 5.0 }");
    let MaterialKind::RoughConductor(RoughConductor { surface, .. }) = k else {
        panic!("{k:?}")
    };
    assert_eq!(
        surface,
        RoughSurface {
            sigma_h_um: 0.05,
            psd: Psd::Abc { b_um: 5.0, c: 3.0 }
        }
    );
    let (_, k) = material_of(
        "type = \"rough_conductor\"\nior = \"al\"\nsigma_h = 0.05\npsd = { type = \"abc\", b = 5, c = 2.5 }",
    );
    let MaterialKind::RoughConductor(RoughConductor { surface, .. }) = k else {
        panic!("{k:?}")
    };
    assert_eq!(surface.psd, Psd::Abc { b_um: 5.0, c: 2.5 });
    // Rough dielectric, Gaussian PSD.
    let (_, k) = material_of(
        "type = \"rough_dielectric\"\nior = 1.5\nsigma_h = 0.1\npsd = { type = \"gaussian\", correlation_length = 2.0 }",
    );
    let MaterialKind::RoughDielectric(RoughDielectric { ior, surface }) = k else {
        panic!("{k:?}")
    };
    assert!(!ior.dispersive);
    assert_eq!(
        surface,
        RoughSurface {
            sigma_h_um: 0.1,
            psd: Psd::Gaussian {
                correlation_length_um: 2.0
            }
        }
    );
    // Emission on a non-Lambertian material.
    let (s, _) = material_of("type = \"conductor\"\nior = \"cu\"\nemission = { scale = 2 }");
    assert_eq!(s.materials[0].emission.as_ref().unwrap().scale, 2.0);
}

#[test]
fn rgb_albedo_and_emission() {
    let (s, k) = material_of("type = \"lambertian\"\nalbedo = { rgb = [0.8, 0.3, 0.1] }");
    let MaterialKind::Lambertian(Lambertian { albedo, .. }) = k else {
        panic!("{k:?}")
    };
    assert_eq!(s.spectra[albedo as usize], spectral::rgb_to_spectrum([0.8, 0.3, 0.1]));
    let (s, _) = material_of("type = \"lambertian\"\nalbedo = 0.5\nemission = { rgb = [1, 1, 1], scale = 3 }");
    let e = s.materials[0].emission.as_ref().unwrap();
    assert_eq!(e.scale, 3.0);
    let spec = &s.spectra[e.spectrum as usize];
    assert_eq!(*spec, spectral::rgb_to_emission_spectrum([1.0; 3]));
    assert!((spectral::luminance(spec) - 1.0).abs() < 1e-6);
    // HDR emission colours are allowed; `spectrum = { rgb }` means the same as `rgb`.
    let (s, _) = material_of("type = \"lambertian\"\nalbedo = 0.5\nemission = { spectrum = { rgb = [4, 2, 0] } }");
    let e = s.materials[0].emission.as_ref().unwrap();
    assert_eq!(
        s.spectra[e.spectrum as usize],
        spectral::rgb_to_emission_spectrum([4.0, 2.0, 0.0])
    );
    // Light spectra take rgb too.
    let rest = REST.replace("radiance = 1.0", "radiance = 1.0\nspectrum = { rgb = [1, 0.5, 0.25] }");
    let s = ok(&scene_text(CAMERA, &rest));
    let env = s.environment.unwrap();
    assert_eq!(
        s.spectra[env.spectrum as usize],
        spectral::rgb_to_emission_spectrum([1.0, 0.5, 0.25])
    );
}

#[test]
fn ior_errors() {
    let t = |body: &str| with_material(body);
    assert_err(
        &t("type = \"dielectric\"\nior = 0"),
        "t.toml:10:7: material[0].ior: must be positive, got 0",
        "",
    );
    assert_err(
        &t("type = \"dielectric\"\nior = -1.5"),
        "t.toml:10:7: material[0].ior: must be positive, got -1.5",
        "",
    );
    assert_err(
        &t("type = \"dielectric\"\nior = nan"),
        "t.toml:10:7: material[0].ior: must be a finite number, got NaN",
        "",
    );
    assert_err(
        &t("type = \"conductor\"\nior = \"gold\""),
        "t.toml:10:7: material[0].ior: unknown IOR `gold`; known names: ag, al, au, cr, cu,",
        "bk7, sio2",
    );
    assert_err(
        &t("type = \"conductor\"\nior = { n = 0.2, k = -0.1 }"),
        "t.toml:10:22: material[0].ior.k: k must be finite and non-negative over 380–780 nm, but k(380 nm) = -0.1",
        "",
    );
    assert_err(
        &t("type = \"conductor\"\nior = { n = { nm = [400, 700], values = [1, -1] }, k = 1 }"),
        "t.toml:10:13: material[0].ior.n: n must be finite and positive over 380–780 nm, but n(550 nm) = 0",
        "",
    );
    assert_err(
        &t("type = \"conductor\"\nior = { n = { nm = [400, 300], values = [1, 1] } }"),
        "t.toml:10:13: material[0].ior.n: invalid table: wavelengths must be strictly increasing",
        "",
    );
    assert_err(
        &t("type = \"conductor\"\nior = { n = \"D65\" }"),
        "t.toml:10:13: material[0].ior.n: an IOR component must be a number or a table",
        "",
    );
    assert_err(
        &t("type = \"dielectric\"\nior = { cauchy = [0.5, -0.2] }"),
        "t.toml:10:7: material[0].ior.cauchy: n must be finite and positive over 380–780 nm, but n(",
        "",
    );
    assert_err(
        &t("type = \"dielectric\"\nior = { cauchy = [1.5] }"),
        "t.toml:10:18: material[0].ior.cauchy: invalid length 1",
        "",
    );
    assert_err(
        &t("type = \"dielectric\"\nior = { sellmeier = { b = [1, 0, 0], c = [0.25, 0, 0] } }"),
        "t.toml:10:7: material[0].ior.sellmeier: n must be finite and positive over 380–780 nm, but n(380 nm) = NaN",
        "",
    );
    assert_err(
        &t("type = \"dielectric\"\nior = { sellmeier = { b = [1, 0, 0] } }"),
        "t.toml:10:21: material[0].ior.sellmeier.c: missing field `c`",
        "",
    );
    assert_err(
        &t("type = \"dielectric\"\nior = { cauchy = [1.5, 0], n = 1.5 }"),
        "t.toml:10:7: material[0].ior: an IOR table must be exactly one of",
        "",
    );
    assert_err(
        &t("type = \"dielectric\"\nior = { eta = 1.5 }"),
        "t.toml:10:7: material[0].ior: unknown field `eta`",
        "cauchy",
    );
    assert_err(
        &t("type = \"dielectric\"\nior = { k = 1 }"),
        "t.toml:10:7: material[0].ior.n: missing field `n`",
        "",
    );
    assert_err(
        &t("type = \"dielectric\"\nior = true"),
        "t.toml:10:7: material[0].ior: invalid type: boolean `true`",
        "an IOR",
    );
    assert_err(
        &t("type = \"dielectric\""),
        "t.toml:9:8: material[0].ior: a `dielectric` material needs `ior` (a refractive index)",
        "",
    );
    assert_err(
        &t("type = \"lambertian\"\nalbedo = 0.5\nior = 1.5"),
        "t.toml:11:7: material[0].ior: `ior` is not a field of a `lambertian` material (it takes: name, type, albedo, albedo_texture, emission)",
        "",
    );
    assert_err(
        &t("type = \"conductor\"\nior = \"au\"\nalbedo = 0.5"),
        "t.toml:11:10: material[0].albedo: `albedo` is not a field of a `conductor` material (it takes: name, type, ior, emission)",
        "",
    );
    assert_err(
        &t("type = \"lambertian\""),
        "t.toml:9:8: material[0].albedo: a `lambertian` material needs `albedo`",
        "",
    );
    assert_err(
        &t("type = \"glass\""),
        "t.toml:9:8: material[0].type: unknown material type `glass`; expected one of: lambertian, dielectric, conductor, rough_conductor, rough_dielectric",
        "",
    );
}

#[test]
fn rough_surface_errors() {
    let t = |extra: &str| with_material(&format!("type = \"rough_conductor\"\nior = \"au\"\n{extra}"));
    let psd = "psd = { type = \"abc\", b = 5 }";
    assert_err(
        &t(psd),
        "t.toml:9:8: material[0].sigma_h: a `rough_conductor` material needs `sigma_h` (the rms surface height in µm)",
        "",
    );
    assert_err(
        &t("sigma_h = 0.05"),
        "t.toml:9:8: material[0].psd: a `rough_conductor` material needs `psd`",
        "gaussian",
    );
    assert_err(
        &t(&format!("sigma_h = 0\n{psd}")),
        "t.toml:11:11: material[0].sigma_h: must be positive, got 0",
        "",
    );
    assert_err(
        &t("sigma_h = 0.05\npsd = { type = \"fractal\", b = 5 }"),
        "t.toml:12:16: material[0].psd.type: unknown PSD type `fractal`; expected one of: abc, gaussian",
        "",
    );
    assert_err(
        &t("sigma_h = 0.05\npsd = { type = \"abc\" }"),
        "t.toml:12:16: material[0].psd.b: a `abc` PSD needs `b`",
        "",
    );
    assert_err(
        &t("sigma_h = 0.05\npsd = { type = \"abc\", b = -5 }"),
        "t.toml:12:27: material[0].psd.b: must be positive, got -5",
        "",
    );
    assert_err(
        &t("sigma_h = 0.05\npsd = { type = \"abc\", b = 5, c = 1 }"),
        "t.toml:12:34: material[0].psd.c: must be greater than 1, got 1",
        "",
    );
    assert_err(
        &t("sigma_h = 0.05\npsd = { type = \"gaussian\", b = 5 }"),
        "t.toml:12:32: material[0].psd.b: `b` is not a field of a `gaussian` PSD (it takes: type, correlation_length)",
        "",
    );
    assert_err(
        &t("sigma_h = 0.05\npsd = { type = \"gaussian\", correlation_length = 0 }"),
        "t.toml:12:49: material[0].psd.correlation_length: must be positive, got 0",
        "",
    );
    assert_err(
        &t("sigma_h = 0.05\npsd = { type = \"gaussian\", ell = 1 }"),
        "t.toml:12:28: material[0].psd.ell: unknown field `ell`",
        "",
    );
    assert_err(
        &with_material("type = \"conductor\"\nior = \"au\"\nsigma_h = 0.05"),
        "t.toml:11:11: material[0].sigma_h: `sigma_h` is not a field of a `conductor` material",
        "",
    );
}

#[test]
fn rgb_errors() {
    assert_err(
        &with_material("type = \"lambertian\"\nalbedo = { rgb = [1.2, 0.5, 0.5] }"),
        "t.toml:10:10: material[0].albedo: the rgb components of a reflectance must lie in [0, 1], got [1.2, 0.5, 0.5]",
        "",
    );
    assert_err(
        &with_material("type = \"lambertian\"\nalbedo = { rgb = [0.5, 0.5] }"),
        "t.toml:10:18: material[0].albedo.rgb: invalid length 2",
        "",
    );
    assert_err(
        &with_material("type = \"lambertian\"\nalbedo = 0.5\nemission = { rgb = [1, -1, 1] }"),
        "t.toml:11:20: material[0].emission.rgb: the rgb components of an emission must not be negative",
        "",
    );
    assert_err(
        &with_material("type = \"lambertian\"\nalbedo = 0.5\nemission = { rgb = [1, inf, 1] }"),
        "t.toml:11:20: material[0].emission.rgb: components must be finite numbers, got inf",
        "",
    );
    assert_err(
        &with_material("type = \"lambertian\"\nalbedo = 0.5\nemission = { spectrum = \"D65\", rgb = [1, 1, 1] }"),
        "t.toml:11:38: material[0].emission.rgb: give either `spectrum` or `rgb`, not both",
        "",
    );
    assert_err(
        &with_material("type = \"lambertian\"\nalbedo = { rgb = [1, 1, 1], nm = [1, 2] }"),
        "t.toml:10:10: material[0].albedo: a spectrum table must be exactly one of",
        "",
    );
}

/// A scene in `dir` with the environment light `light` (after `type = "environment"`).
fn env_scene(dir: &Path, light: &str) -> PathBuf {
    let text = scene_text(
        CAMERA,
        &REST.replace(
            "type = \"environment\"\nradiance = 1.0\n",
            &format!("type = \"environment\"\n{light}\n"),
        ),
    );
    let p = dir.join("scene.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn write_env_exr(path: &Path, w: usize, h: usize, f: impl Fn(usize, usize) -> [f32; 3]) {
    let px: Vec<[f32; 3]> = (0..w * h).map(|i| f(i % w, i / w)).collect();
    crate::film::write_exr(path, w, h, &[crate::film::ExrLayer::rgb(&px)], &[]).unwrap();
}

#[test]
fn environment_map_loads() {
    let dir = temp_dir("env-map");
    std::fs::create_dir_all(dir.join("sky")).unwrap();
    write_env_exr(&dir.join("sky/sky.exr"), 8, 4, |x, y| [x as f32, y as f32, 0.5]);
    let s = load(&env_scene(&dir, "file = \"sky/sky.exr\"\nscale = 2.5")).unwrap();
    let env = s.environment.as_ref().unwrap();
    assert_eq!(env.scale, 2.5);
    assert_eq!(s.spectra[env.spectrum as usize], spectral::emission_white());
    let map = env.map.as_ref().unwrap();
    assert_eq!((map.width, map.height), (8, 4));
    assert_eq!(map.path, dir.join("sky/sky.exr"));
    assert_eq!(map.rgb[3 * 8 + 5], [5.0, 3.0, 0.5]);
    // scale defaults to 1.
    let s = load(&env_scene(&dir, "file = \"sky/sky.exr\"")).unwrap();
    assert_eq!(s.environment.unwrap().scale, 1.0);
    // The constant form still has no map.
    assert!(ok(&scene_text(CAMERA, REST)).environment.unwrap().map.is_none());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn environment_map_errors() {
    let dir = temp_dir("env-map-errors");
    write_env_exr(&dir.join("sky.exr"), 4, 2, |_, _| [1.0; 3]);
    let e = |light: &str| load(&env_scene(&dir, light)).unwrap_err().to_string();
    let file = |tail: &str| format!("{}:{tail}", dir.join("scene.toml").display());
    let msg = e("file = \"nope.exr\"");
    assert_eq!(
        msg,
        file(&format!(
            "19:8: light[0].file: environment map {} not found",
            dir.join("nope.exr").display()
        ))
    );
    std::fs::write(dir.join("broken.exr"), b"not an exr").unwrap();
    let msg = e("file = \"broken.exr\"");
    assert!(
        msg.starts_with(&file("19:8: light[0].file: cannot read environment map: ")),
        "{msg}"
    );
    assert!(msg.contains("broken.exr"), "{msg}");
    std::fs::create_dir_all(dir.join("folder.exr")).unwrap();
    assert!(e("file = \"folder.exr\"").ends_with("folder.exr is not a file"));
    write_env_exr(&dir.join("neg.exr"), 4, 2, |x, y| {
        if (x, y) == (2, 1) {
            [1.0, -0.5, 1.0]
        } else {
            [1.0; 3]
        }
    });
    let msg = e("file = \"neg.exr\"");
    assert!(
        msg.starts_with(&file("19:8: light[0].file: environment map "))
            && msg.ends_with("texel (2, 1) is [1.0, -0.5, 1.0]; every R, G, B must be finite and non-negative"),
        "{msg}"
    );
    write_env_exr(&dir.join("nan.exr"), 4, 2, |x, _| {
        if x == 3 {
            [f32::NAN, 0.0, 0.0]
        } else {
            [1.0; 3]
        }
    });
    assert!(e("file = \"nan.exr\"").contains("texel (3, 0) is [NaN, 0.0, 0.0]"));
    assert_eq!(
        e("file = \"sky.exr\"\nradiance = 1.0"),
        file("20:12: light[0].radiance: `radiance` cannot be combined with `file`: an environment light is either a map (`file`, optional `scale`) or constant (`radiance`, optional `spectrum`)")
    );
    assert!(e("file = \"sky.exr\"\nspectrum = \"D65\"").starts_with(&file(
        "20:12: light[0].spectrum: `spectrum` cannot be combined with `file`"
    )));
    assert!(e("radiance = 1.0\nscale = 2").starts_with(&file(
        "19:12: light[0].radiance: `radiance` cannot be combined with `scale`"
    )));
    assert!(e("scale = 2").starts_with(&file("19:9: light[0].scale: `scale` belongs to an environment map")));
    assert!(e("file = \"sky.exr\"\nscale = -1").starts_with(&file("20:9: light[0].scale: must not be negative")));
    assert!(e("file = 3").starts_with(&file("19:8: light[0].file: invalid type: integer `3`")));
    // `file` and `scale` are not fields of a distant light.
    let rest = REST.replace(
        "type = \"environment\"\nradiance = 1.0",
        "type = \"distant\"\ndirection = [0, -1, 0]\nirradiance = 1\nfile = \"sky.exr\"",
    );
    assert_err(
        &scene_text(CAMERA, &rest),
        "t.toml:21:8: light[0].file: `file` is not a field of a `distant` light",
        "",
    );
    // Two environment lights, the second a map.
    let two = scene_text(
        CAMERA,
        &format!("{REST}\n[[light]]\ntype = \"environment\"\nfile = \"sky.exr\"\n"),
    );
    let e = load_str(&two, &dir.join("s.toml")).unwrap_err();
    assert!(e.message.starts_with("at most one environment light is allowed"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

fn sky_scene(light: &str) -> String {
    scene_text(
        CAMERA,
        &REST.replace(
            "type = \"environment\"\nradiance = 1.0\n",
            &format!("type = \"sky\"\n{light}\n"),
        ),
    )
}

#[test]
fn sky_light_loads_as_environment_map_plus_sun() {
    let s = ok(&sky_scene(
        "direction = [0.5, -1.0, 0.2]\nturbidity = 4\nresolution = [64, 32]",
    ));
    let env = s.environment.as_ref().expect("a sky is an environment");
    let map = env.map.as_ref().expect("baked map");
    assert_eq!((map.width, map.height), (64, 32));
    assert_eq!(s.distant_lights.len(), 1);
    let sun = &s.distant_lights[0];
    assert!((sun.angular_diameter - 0.53f32.to_radians()).abs() < 1e-7);
    assert!(sun.irradiance > 0.0 && sun.direction.y < 0.0);
    assert!((crate::spectral::luminance(&s.spectra[sun.spectrum as usize]) - 1.0).abs() < 1e-3);
    let no_sun = ok(&sky_scene("direction = [0.5, -1.0, 0.2]\nsun = false"));
    assert!(no_sun.distant_lights.is_empty());
}

#[test]
fn sky_light_errors() {
    assert_err(
        &sky_scene("turbidity = 3"),
        "t.toml:",
        "light[0].direction: a `sky` light needs `direction`",
    );
    assert_err(
        &sky_scene("direction = [0.0, 1.0, 0.0]"),
        "t.toml:",
        "light[0].direction: the sun must be above the horizon",
    );
    assert_err(
        &sky_scene("direction = [0.0, -1.0, 0.0]\nturbidity = 12"),
        "t.toml:",
        "light[0].turbidity: must be in [2, 10]",
    );
    assert_err(
        &sky_scene("direction = [0.0, -1.0, 0.0]\nground_albedo = 2"),
        "t.toml:",
        "light[0].ground_albedo: must be in [0, 1]",
    );
    assert_err(
        &sky_scene("direction = [0.0, -1.0, 0.0]\nresolution = [1, 1]"),
        "t.toml:",
        "light[0].resolution: width must be in 4..=8192",
    );
    assert_err(
        &sky_scene("direction = [0.0, -1.0, 0.0]\nradiance = 1.0"),
        "t.toml:",
        "`radiance` is not a field of a `sky` light",
    );
    let two = sky_scene("direction = [0.0, -1.0, 0.0]") + "\n[[light]]\ntype = \"environment\"\nradiance = 1.0\n";
    assert_err(&two, "t.toml:", "at most one environment light is allowed");
}

#[test]
fn matrix_transforms() {
    // Row-major: rotate -90° about X (normal +Z → +Y), scale x by 3, translate (1, 2, 3).
    let s = one_shape(
        "type = \"quad\"\nsize = [2, 4]\ntransform = { matrix = [3, 0, 0, 1,  0, 0, 1, 2,  0, -1, 0, 3,  0, 0, 0, 1] }",
    );
    let r = one_shape(
        "type = \"quad\"\nsize = [2, 4]\ntransform = { translate = [1, 2, 3], rotate = [-90, 0, 0], scale = [3, 1, 1] }",
    );
    for (p, q) in s.mesh.positions.iter().zip(&r.mesh.positions) {
        assert!(p.abs_diff_eq(*q, 1e-5), "{p} vs {q}");
    }
    for n in &s.mesh.normals {
        assert!(n.abs_diff_eq(Vec3::Y, 1e-6));
    }
    // Mirroring with shear: winding follows the normals; a box stays outward.
    let s = one_shape("type = \"box\"\nsize = [1, 1, 1]\ntransform = { matrix = [-1, 0.5, 0, 0,  0, 1, 0, 0,  0, 0, 2, 0,  0, 0, 0, 1] }");
    assert_winding(&s.mesh);
    for t in &s.mesh.indices {
        let c: Vec3 = t.iter().map(|&i| s.mesh.positions[i as usize]).sum::<Vec3>() / 3.0;
        assert!(tri_cross(&s.mesh.positions, t).dot(c) > 0.0, "outward");
    }
    // flip_normals on any shape.
    let s = one_shape("type = \"quad\"\nsize = [1, 1]\nflip_normals = true");
    for n in &s.mesh.normals {
        assert!(n.abs_diff_eq(-Vec3::Z, 1e-6));
    }
    assert_winding(&s.mesh);
}

#[test]
fn matrix_transform_errors() {
    let t = |m: &str| REST.replace("radius = 1.0", &format!("radius = 1.0\ntransform = {{ {m} }}"));
    assert_err(
        &scene_text(CAMERA, &t("matrix = [1, 0, 0]")),
        "t.toml:15:24: shape[0].transform.matrix: a matrix needs 16 numbers",
        "got 3",
    );
    assert_err(
        &scene_text(
            CAMERA,
            &t("matrix = [1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0,  0, 1, 0, 1]"),
        ),
        "t.toml:15:24: shape[0].transform.matrix: the last row must be 0 0 0 1",
        "",
    );
    assert_err(
        &scene_text(
            CAMERA,
            &t("matrix = [1, 0, 0, 0,  2, 0, 0, 0,  0, 0, 1, 0,  0, 0, 0, 1]"),
        ),
        "t.toml:15:24: shape[0].transform.matrix: the matrix is singular",
        "",
    );
    assert_err(
        &scene_text(
            CAMERA,
            &t("scale = 2, matrix = [1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0,  0, 0, 0, 1]"),
        ),
        "t.toml:15:23: shape[0].transform.scale: `scale` cannot be combined with `matrix`",
        "",
    );
}

#[test]
fn extra_meshes_are_appended_like_shapes() {
    let text = scene_text(CAMERA, REST);
    let quad = |m: &str| ExtraMesh {
        material: m.into(),
        geometry: shapes::quad(2.0, 1.0),
    };
    let base = ok(&text).mesh.indices.len();
    let s = load_str_with_meshes(&text, Path::new("t.toml"), &[quad("white")]).unwrap();
    assert_eq!(s.mesh.indices.len(), base + 2);
    assert_eq!(s.mesh.material.len(), s.mesh.indices.len());
    let e = load_str_with_meshes(&text, Path::new("t.toml"), &[quad("white"), quad("nope")]).unwrap_err();
    assert_eq!(e.to_string(), "t.toml:1:1: mesh[1].material: unknown material `nope`");
}

#[test]
fn plastic_parses_its_albedo_and_coat_index() {
    let (s, k) = material_of("type = \"plastic\"\nalbedo = { rgb = [0.7, 0.1, 0.1] }\nior = 1.6");
    let MaterialKind::Plastic(p) = k else { panic!("{k:?}") };
    assert_eq!(p.n, 1.6);
    assert_eq!(s.spectra[p.ior as usize].0[0], 1.6);
    let (_, k) = material_of("type = \"plastic\"\nalbedo = 0.5");
    let MaterialKind::Plastic(p) = k else { panic!("{k:?}") };
    assert_eq!(p.n, crate::scene::materials::plastic::DEFAULT_IOR);
    for (body, what) in [
        (
            "type = \"plastic\"\nalbedo = 0.5\nior = 0.8",
            "must be a number in [1, 3]",
        ),
        ("type = \"plastic\"\nalbedo = 0.5\nior = \"bk7\"", "ior"),
        ("type = \"plastic\"\nior = 1.5", "albedo"),
        ("type = \"plastic\"\nalbedo = 0.5\nroughness = 0.1", "roughness"),
    ] {
        let e = err(&with_material(body));
        assert!(e.contains(what), "{body}: {e}");
    }
}

#[test]
fn albedo_textures_and_texture_coordinates() {
    let d = temp_dir("albedo-texture");
    // A 2 × 1 RGB PNG: red, then mid grey (sRGB 188 ≈ linear 0.5).
    let png = d.join("t.png");
    let mut enc = png::Encoder::new(std::io::BufWriter::new(std::fs::File::create(&png).unwrap()), 2, 1);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header()
        .unwrap()
        .write_image_data(&[255, 0, 0, 188, 188, 188])
        .unwrap();
    let obj = d.join("tri.obj");
    std::fs::write(
        &obj,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0.5 1\nf 1/1 2/2 3/3\n",
    )
    .unwrap();
    let scene = |texture: &str| {
        format!(
            "{CAMERA}\n[[material]]\nname = \"m\"\ntype = \"lambertian\"\nalbedo = 1.0\nalbedo_texture = {texture}\n\n\
             [[shape]]\ntype = \"obj\"\nfile = \"{}\"\nmaterial = \"m\"\n\n[[light]]\ntype = \"environment\"\nradiance = 1.0\n",
            obj.display()
        )
    };
    let s = ok(&scene(&format!("{{ path = \"{}\" }}", png.display())));
    assert_eq!(
        s.mesh.uvs,
        vec![glam::Vec2::ZERO, glam::Vec2::new(1.0, 0.0), glam::Vec2::new(0.5, 1.0)]
    );
    let MaterialKind::Lambertian(Lambertian { texture: Some(t), .. }) = &s.materials[0].kind else {
        panic!("{:?}", s.materials[0].kind)
    };
    assert_eq!((t.width, t.height), (2, 1));
    assert_eq!(t.rgb[0], [1.0, 0.0, 0.0]);
    assert!((t.rgb[1][0] - 0.5029).abs() < 1e-3, "sRGB-decoded: {:?}", t.rgb[1]);
    // Texel centres at u = ¼ and ¾, bilinear between, repeating: u = 0 is their mean.
    assert_eq!(t.value(glam::Vec2::new(0.25, 0.5)), t.rgb[0]);
    assert_eq!(t.value(glam::Vec2::new(1.75, -3.5)), t.rgb[1]);
    let mid = t.value(glam::Vec2::new(0.0, 0.5));
    assert!((mid[0] - 0.5 * (1.0 + t.rgb[1][0])).abs() < 1e-6, "{mid:?}");
    let raw = ok(&scene(&format!("{{ path = \"{}\", srgb = false }}", png.display())));
    let MaterialKind::Lambertian(Lambertian { texture: Some(t), .. }) = &raw.materials[0].kind else {
        panic!()
    };
    assert!((t.rgb[1][0] - 188.0 / 255.0).abs() < 1e-6);
    // Bad input: a missing file, an unknown field, sRGB on an EXR.
    let e = err(&scene(&format!("{{ path = \"{}\" }}", d.join("nope.png").display())));
    assert!(
        e.contains("material[0].albedo_texture.path: ") && e.contains("nope.png"),
        "{e}"
    );
    let e = err(&scene(&format!("{{ path = \"{}\", wrap = true }}", png.display())));
    assert!(e.contains("unknown field `wrap`"), "{e}");
    let exr = d.join("t.exr");
    crate::film::write_exr(&exr, 1, 1, &[crate::film::ExrLayer::rgb(&[[0.5, 0.5, 0.5]])], &[]).unwrap();
    let e = err(&scene(&format!("{{ path = \"{}\", srgb = true }}", exr.display())));
    assert!(e.contains("applies to PNG files only"), "{e}");
}
