//! Every scene shipped in `scenes/` loads and renders from the repository alone: a tiny image
//! at 2 spp in each render mode the scene does not rule out, finite and non-negative, with no
//! validation errors. One test per scene, so that the suite's threads share them. (The gallery
//! renders in docs/gallery.md use the scenes' own settings.)

use crate::common;

use glint::render::{render, Hooks, RenderOptions};
use glint::scene::{load, RenderMode};
use std::path::{Path, PathBuf};

fn scene_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(format!("{name}.toml"))
}

#[test]
fn every_shipped_scene_has_a_test() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut found: Vec<String> = std::fs::read_dir(&dir)
        .expect("scenes folder")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    found.sort();
    let mut listed: Vec<String> = SHIPPED.iter().map(|s| s.to_string()).collect();
    listed.sort();
    assert_eq!(found, listed, "scenes/ and tests/it/scenes.rs SHIPPED differ");
    for required in ["cd", "cornell", "prism", "snake", "snake-night"] {
        assert!(SHIPPED.contains(&required), "scenes/{required}.toml is missing");
    }
}

/// Renders scene `name` in every mode it does not rule out.
fn renders_in_every_mode(name: &str) {
    let path = scene_path(name);
    let ctx = common::context();
    let scene = load(&path).unwrap_or_else(|e| panic!("{e}"));
    // The 1.4 M-triangle benchmark scene only in the default mode: its BVH build dominates.
    let modes: &[RenderMode] = if scene.mesh.indices.len() > 200_000 {
        &[RenderMode::SampleSolve]
    } else {
        &[
            RenderMode::SampleSolve,
            RenderMode::Coherent,
            RenderMode::PcSampling,
            RenderMode::RayOptics,
        ]
    };
    for &mode in modes {
        let t0 = std::time::Instant::now();
        let mut o = RenderOptions::from_scene(&scene);
        o.spp = 2;
        o.max_depth = o.max_depth.min(5);
        o.resolution = Some((12, 9));
        o.mode = mode;
        let r = render(ctx, &scene, &o, Hooks::default()).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(r.samples.iter().all(|&n| n == 2), "{}: dropped samples", path.display());
        let bad = r.xyz.iter().flatten().filter(|v| !v.is_finite() || **v < -1e-6).count();
        assert_eq!(
            bad,
            0,
            "{} in {mode:?}: {bad} non-finite or negative values",
            path.display()
        );
        eprintln!("{} {mode:?}: {:.1} s", path.display(), t0.elapsed().as_secs_f64());
    }
    common::assert_no_validation_errors();
}

/// One test per shipped scene, and `SHIPPED`, their names (`every_shipped_scene_has_a_test`
/// keeps the list equal to the folder).
macro_rules! shipped_scenes {
    ($($test:ident => $name:literal),* $(,)?) => {
        const SHIPPED: &[&str] = &[$($name),*];
        $(
            #[test]
            fn $test() {
                renders_in_every_mode($name);
            }
        )*
    };
}

shipped_scenes! {
    beetle_renders_in_every_mode => "beetle",
    bike_parts_renders_in_every_mode => "bike-parts",
    cd_lamp_renders_in_every_mode => "cd-lamp",
    cd_renders_in_every_mode => "cd",
    cornell_renders_in_every_mode => "cornell",
    dense_renders_in_every_mode => "dense",
    films_renders_in_every_mode => "films",
    furnace_renders_in_every_mode => "furnace",
    lamp_renders_in_every_mode => "lamp",
    ore_renders_in_every_mode => "ore",
    prism_renders_in_every_mode => "prism",
    rough_metals_renders_in_every_mode => "rough_metals",
    snake_night_renders_in_every_mode => "snake-night",
    snake_renders_in_every_mode => "snake",
}
