//! Every scene shipped in `scenes/` loads and renders from the repository alone: a tiny image
//! at 2 spp in each render mode the scene does not rule out, finite and non-negative, with no
//! validation errors. (The gallery renders in docs/gallery.md use the scenes' own settings.)

use crate::common;

use glint::render::{render, Hooks, RenderOptions};
use glint::scene::{load, RenderMode};
use std::path::Path;

fn shipped_scenes() -> Vec<std::path::PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut v: Vec<_> = std::fs::read_dir(&dir)
        .expect("scenes folder")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

#[test]
fn every_shipped_scene_renders_in_every_mode() {
    let scenes = shipped_scenes();
    for required in [
        "cd.toml",
        "cornell.toml",
        "prism.toml",
        "snake.toml",
        "snake-night.toml",
    ] {
        assert!(
            scenes.iter().any(|p| p.file_name().is_some_and(|n| n == required)),
            "scenes/{required} is missing"
        );
    }
    let ctx = common::context();
    for path in &scenes {
        let scene = load(path).unwrap_or_else(|e| panic!("{e}"));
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
            let r = render(&ctx, &scene, &o, Hooks::default()).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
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
    }
    common::assert_no_validation_errors();
}
