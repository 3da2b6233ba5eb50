//! The `glint` binary: scene-file errors are reported with file, line, column and field and a
//! non-zero exit, never a panic; `glint render` writes EXR + PNG with metadata.
use std::path::{Path, PathBuf};
use std::process::Command;

fn glint() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_glint"));
    c.env("GLINT_VALIDATION", "1");
    c
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("glint-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

const GOOD: &str = r#"
[camera]
position = [0, 1, 3]
look_at = [0, 1, 0]
fov = 40
resolution = [16, 12]

[[material]]
name = "white"
type = "lambertian"
albedo = 0.5

[[shape]]
type = "sphere"
radius = 0.5
material = "white"

[[light]]
type = "environment"
radiance = 1.0
"#;

/// Runs `glint render` on `text` and returns (exit ok, stderr).
fn render_text(name: &str, text: &str) -> (bool, String, PathBuf) {
    let d = temp_dir(name);
    let scene = d.join("scene.toml");
    std::fs::write(&scene, text).unwrap();
    let out = glint()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(d.join("out.exr"))
        .arg("--spp")
        .arg("1")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "glint panicked: {stderr}");
    (out.status.success(), stderr, scene)
}

fn assert_error(name: &str, text: &str, line: usize, needles: &[&str]) {
    let (ok, stderr, scene) = render_text(name, text);
    assert!(!ok, "{name}: expected failure, stderr: {stderr}");
    let prefix = format!("{}:{line}:", scene.display());
    assert!(stderr.contains(&prefix), "{name}: expected {prefix} in: {stderr}");
    for n in needles {
        assert!(stderr.contains(n), "{name}: expected {n:?} in: {stderr}");
    }
}

#[test]
fn broken_toml_reports_file_line_column() {
    let text = GOOD.replace("fov = 40", "fov = = 40");
    assert_error("broken", &text, 5, &[]);
}

#[test]
fn unknown_field_is_named() {
    let text = GOOD.replace("fov = 40", "fov = 40\nfocal = 3");
    assert_error("unknown", &text, 6, &["focal"]);
}

#[test]
fn missing_obj_names_the_file() {
    let text = GOOD.replace(
        "type = \"sphere\"\nradius = 0.5",
        "type = \"obj\"\nfile = \"meshes/missing.obj\"",
    );
    assert_error("missing-obj", &text, 15, &["missing.obj"]);
}

#[test]
fn negative_resolution_is_rejected() {
    let text = GOOD.replace("resolution = [16, 12]", "resolution = [-16, 12]");
    assert_error("negative", &text, 6, &["resolution"]);
}

#[test]
fn render_writes_exr_and_png_with_metadata() {
    let d = temp_dir("ok");
    let scene = d.join("scene.toml");
    std::fs::write(&scene, GOOD).unwrap();
    let exr = d.join("out.exr");
    let out = glint()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(&exr)
        .args(["--spp", "2", "--seed", "5"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("Msamples/s") && stdout.contains("Mrays/s"), "{stdout}");
    let (w, h, px) = glint::film::read_exr_rgb(&exr).unwrap();
    assert_eq!((w, h), (16, 12));
    assert!(px.iter().all(|p| p.iter().all(|c| c.is_finite())));
    let meta = glint::film::read_exr_metadata(&exr).unwrap();
    let get = |k: &str| meta.iter().find(|(n, _)| n == k).map(|(_, v)| v.clone());
    assert_eq!(get("glint.spp").as_deref(), Some("2"));
    assert_eq!(get("glint.seed").as_deref(), Some("5"));
    assert!(get("glint.device").is_some() && get("glint.scene").is_some() && get("glint.time_s").is_some());
    assert!(Path::new(&d.join("out.png")).exists());
}
