//! `glint converge` (src/analysis/converge.rs) and the "stability where methods fail" check
//! that uses it:
//! - `[[region]]` tables are validated with file:line:column and field;
//! - on a sharp Harvey–Shack lobe under a small sun, sample-solve's relative MSE against a
//!   high-spp reference falls as 1/spp, coherent's falls too (more slowly in absolute terms),
//!   and pc-sampling's plateaus: its global coherence bound blurs a lobe sharper than the bound
//!   (docs/render-modes.md), a bias that no number of samples removes;
//! - the CSV and the charts are written, and the equal-error helper reads the curves.
use crate::common;
use glint::analysis::converge::{self, Axis, ErrorSample, Reference, WHOLE_IMAGE};
use glint::analysis::equal_error::{equal_error, tail_slope, CrossingKind};
use glint::render::{render, Hooks};
use glint::scene::RenderMode;
use std::path::Path;
use std::time::Duration;

/// Rough aluminium with a sharp scatter lobe (Gaussian PSD, ℓ = 12 µm: ~0.6° rms; σ_h = 0.15 µm
/// leaves no specular part) facing the camera, lit by a 1° sun along the view axis: the image is
/// the lobe convolved with the sun, much sharper than pc-sampling's 0.025 sr bound.
const SHARP_LOBE_SCENE: &str = r#"
    [camera]
    position = [0.0, 0.0, 2.0]
    look_at = [0.0, 0.0, 0.0]
    fov = 5.0
    resolution = [16, 16]
    [render]
    max_depth = 3
    [[material]]
    name = "plate"
    type = "rough_conductor"
    ior = "al"
    sigma_h = 0.15
    psd = { type = "gaussian", correlation_length = 12.0 }
    [[shape]]
    type = "quad"
    size = [1.0, 1.0]
    material = "plate"
    [[light]]
    type = "distant"
    direction = [0.0, 0.0, -1.0]
    angular_diameter = 1.0
    irradiance = 1.0
    [[region]]
    name = "highlight"
    rect = [0.25, 0.25, 0.75, 0.75]
"#;

fn load_err(text: &str) -> String {
    match glint::scene::load_str(text, Path::new("regions.toml")) {
        Ok(_) => panic!("scene should be rejected:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn regions_are_loaded_and_validated() {
    let s = common::scene(SHARP_LOBE_SCENE);
    assert_eq!(s.regions.len(), 1);
    assert_eq!(s.regions[0].name, "highlight");
    // Pixel centres inside [0.25, 0.75) of a 16 × 16 image: columns and rows 4..=11.
    let px = s.regions[0].pixels(16, 16);
    assert_eq!(px.len(), 64);
    assert_eq!((px[0], px[63]), (4 * 16 + 4, 11 * 16 + 11));

    let base = SHARP_LOBE_SCENE.split("[[region]]").next().unwrap().to_string();
    let with = |r: &str| format!("{base}[[region]]\n{r}\n");
    let line_of = |text: &str, needle: &str| text.lines().position(|l| l.contains(needle)).unwrap() + 1;
    let t = with("name = \"a\"\nrect = [0.5, 0.0, 0.4, 1.0]");
    let e = load_err(&t);
    assert!(
        e.starts_with(&format!("regions.toml:{}:", line_of(&t, "rect = [0.5")))
            && e.contains("region[0].rect")
            && e.contains("x0 < x1"),
        "{e}"
    );
    let e = load_err(&with("name = \"a\"\nrect = [0.0, 0.0, 1.5, 1.0]"));
    assert!(e.contains("region[0].rect") && e.contains("0..1"), "{e}");
    let e = load_err(&with("name = \"image\"\nrect = [0.0, 0.0, 1.0, 1.0]"));
    assert!(e.contains("region[0].name") && e.contains("taken"), "{e}");
    let t = format!(
        "{}[[region]]\nname = \"a\"\nrect = [0, 0, 1, 1]\n[[region]]\nname = \"a\"\nrect = [0, 0, 1, 1]\n",
        base
    );
    let e = load_err(&t);
    assert!(e.contains("region[1].name") && e.contains("taken"), "{e}");
    let e = load_err(&with("name = \"a,b\"\nrect = [0, 0, 1, 1]"));
    assert!(e.contains("region[0].name") && e.contains("comma"), "{e}");
    let e = load_err(&with("name = \"a\"\nrect = [0, 0, 1, 1]\ncolour = 1"));
    assert!(e.contains("colour"), "{e}");
    let e = load_err(&with("name = \"a\"\nrect = [0, 0, 1]"));
    assert!(e.contains("region"), "{e}");
}

fn curve(s: &[ErrorSample], mode: RenderMode, region: &str) -> Vec<(f64, f64)> {
    converge::curve(s, mode, region, Axis::Spp)
}

// SLOW: a 128-spp reference and three progressive runs to 32 spp on 16 × 16, with the
// validation layer on every dispatch (~1 min on two busy cores).
#[test]
fn error_falls_with_spp_and_pc_sampling_plateaus_on_a_sharp_lobe_slow() {
    let ctx = common::context();
    let scene = common::scene(SHARP_LOBE_SCENE);
    let mut opts = common::options(&scene);
    // A long render: the specialized kernels run it about 3x faster than the general ones
    // (mitsuba_reference took 352 s with the general kernels), which outweighs their creation.
    opts.general_kernels = false;
    opts.spp = 128;
    opts.seed = 1000;
    let reference = render(&ctx, &scene, &opts, Hooks::default()).expect("reference");
    assert_eq!(reference.dropped_samples, 0);
    let reference = Reference::from_result(&reference);

    opts.spp = 32;
    opts.seed = 1;
    let modes = [RenderMode::SampleSolve, RenderMode::Coherent, RenderMode::PcSampling];
    let samples =
        converge::converge(&ctx, &scene, &opts, &modes, Duration::from_secs(600), &reference).expect("converge");

    // Snapshots after 1, 2, 3, 4, 6, 8, 12, 16, 24, 32 passes, two regions, three modes.
    assert_eq!(samples.len(), 10 * 2 * 3, "{samples:#?}");
    let dir = common::TempDir::new("converge");
    let csv_path = dir.join("converge.csv");
    std::fs::write(&csv_path, converge::csv(&samples)).unwrap();
    let text = std::fs::read_to_string(&csv_path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("mode,spp,seconds,region,rel_mse"));
    let rows: Vec<Vec<String>> = lines.map(|l| l.split(',').map(String::from).collect()).collect();
    assert_eq!(rows.len(), samples.len());
    for (r, s) in rows.iter().zip(&samples) {
        assert_eq!(r[0], s.mode.name());
        assert_eq!(r[3], s.region);
        let (spp, secs, err): (f64, f64, f64) = (r[1].parse().unwrap(), r[2].parse().unwrap(), r[4].parse().unwrap());
        assert!((spp - s.spp).abs() < 1e-3 && (secs - s.seconds).abs() < 1e-5);
        assert!((err / s.rel_mse - 1.0).abs() < 1e-5 && err.is_finite() && err > 0.0);
    }
    let charts = converge::write_charts(&samples, &dir, "sharp_lobe").expect("charts");
    assert_eq!(charts.len(), 2 * 2 * 2);
    assert!(charts
        .iter()
        .all(|p| std::fs::metadata(p).is_ok_and(|m| m.len() > 1000)));
    std::fs::remove_dir_all(&dir).unwrap();

    for region in [WHOLE_IMAGE, "highlight"] {
        let ss = curve(&samples, RenderMode::SampleSolve, region);
        let co = curve(&samples, RenderMode::Coherent, region);
        let pc = curve(&samples, RenderMode::PcSampling, region);
        let slope = |c: &[(f64, f64)]| tail_slope(c, 0.5).unwrap();
        let (s_ss, s_co, s_pc) = (slope(&ss), slope(&co), slope(&pc));
        let last = |c: &[(f64, f64)]| c.last().unwrap().1;
        println!(
            "{region}: relMSE at 1 / 32 spp: sample-solve {:.3e} / {:.3e}, coherent {:.3e} / {:.3e}, \
             pc-sampling {:.3e} / {:.3e}; log-log slopes over the last half (6..32 spp): {s_ss:.2}, {s_co:.2}, {s_pc:.2}",
            ss[0].1,
            last(&ss),
            co[0].1,
            last(&co),
            pc[0].1,
            last(&pc)
        );
        // An unbiased estimator's MSE falls as 1/spp (slope −1) down to the reference's noise
        // (128 spp); pc-sampling's bias makes it flat.
        assert!(s_ss < -0.6, "{region}: sample-solve slope {s_ss:.2}");
        assert!(last(&ss) < ss[0].1 / 10.0, "{region}: sample-solve {ss:?}");
        assert!(
            s_co < -0.5,
            "{region}: coherent slope {s_co:.2}: it must converge to the same image"
        );
        // Over the whole image pc-sampling is still partly noise-limited at 32 spp (slope −0.24
        // measured), in the highlight it is flat (+0.01 at 64 spp).
        assert!(
            s_pc > -0.4 && s_pc - s_ss > 0.4,
            "{region}: pc-sampling slope {s_pc:.2} vs sample-solve {s_ss:.2}: expected a plateau"
        );
        assert!(last(&pc) > 10.0 * last(&ss), "{region}: pc-sampling {pc:?} vs {ss:?}");
        // Sample-solve reaches coherent's final error with fewer samples.
        let r = equal_error(&ss, &co).expect("sample-solve reaches coherent's error");
        println!(
            "{region}: equal-error spp ratio sample-solve vs coherent: {:.1} ({:?})",
            r.ratio, r.mode_x.kind
        );
        assert!(r.ratio > 2.0, "{region}: {r:?}");
        // pc-sampling does not reach sample-solve's final error within its run; at most its
        // nearly flat tail extrapolates there far beyond it.
        if let Some(r) = equal_error(&pc, &ss) {
            assert!(
                r.mode_x.kind == CrossingKind::Extrapolated && r.mode_x.x > 100.0 * 32.0,
                "{region}: pc-sampling reaches sample-solve's error: {r:?}"
            );
        }
    }
    common::assert_no_validation_errors();
}
