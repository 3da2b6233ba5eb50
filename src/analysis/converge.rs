//! `glint converge`: the error of each render mode against a reference image as the render
//! progresses. Each mode renders once, progressively (`render::PassSnapshots`), and the image is
//! read back after 1, 2, 3, 4, 6, 8, 12, ... passes until the time budget is spent. Every
//! snapshot gives one relative MSE for the whole image and for each `[[region]]` of the scene,
//! and, with denoisers, one more per denoiser for the snapshot denoised (its time is the render
//! time plus the denoiser's).

use super::chart::{write_chart, Chart, Series};
use super::equal_error::{equal_error, CrossingKind, EqualError};
use crate::denoise::{Method, Settings};
use crate::gpu::Context;
use crate::render::{render, Hooks, PassSnapshots, RenderOptions, RenderResult};
use crate::scene::{RenderMode, Scene};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// ε of the relative MSE, in units of luminance (Y = 1 is a white surface under a unit light).
pub const REL_MSE_EPSILON: f64 = 1e-2;
/// The name of the whole-image region in the CSV and the charts.
pub const WHOLE_IMAGE: &str = "image";

/// A reference image: CIE XYZ per pixel, row-major, top row first.
#[derive(Clone, Debug)]
pub struct Reference {
    pub width: u32,
    pub height: u32,
    pub xyz: Vec<[f32; 3]>,
    /// The variance of each pixel's mean X, Y, Z (its `variance` layer, from `glint render
    /// --aov`), when it has one.
    pub variance: Option<Vec<[f32; 3]>>,
}

impl Reference {
    /// Reads the `xyz.X`, `xyz.Y`, `xyz.Z` layers of an EXR written by `glint render`.
    pub fn read(path: &Path) -> Result<Reference, String> {
        let (w, h, channels) = crate::film::read_exr_channels(path)?;
        let find = |name: &str| {
            channels.iter().find(|(n, _)| n == name).map(|(_, v)| v).ok_or_else(|| {
                format!(
                    "{}: no `{name}` channel (make the reference with `glint render`)",
                    path.display()
                )
            })
        };
        let (x, y, z) = (find("xyz.X")?, find("xyz.Y")?, find("xyz.Z")?);
        if x.len() != w * h || y.len() != w * h || z.len() != w * h {
            return Err(format!("{}: channel sizes do not match {w}x{h}", path.display()));
        }
        if let Some(i) = (0..w * h).find(|&i| ![x[i], y[i], z[i]].iter().all(|v| v.is_finite())) {
            return Err(format!("{}: pixel {i} is not finite", path.display()));
        }
        let variance = match (find("variance.X"), find("variance.Y"), find("variance.Z")) {
            (Ok(a), Ok(b), Ok(c)) if a.len() == w * h && b.len() == w * h && c.len() == w * h => {
                Some((0..w * h).map(|i| [a[i], b[i], c[i]]).collect())
            }
            _ => None,
        };
        Ok(Reference {
            width: w as u32,
            height: h as u32,
            xyz: (0..w * h).map(|i| [x[i], y[i], z[i]]).collect(),
            variance,
        })
    }

    /// The reference's own expected contribution to every relative MSE over `pixels`:
    /// the mean of var / (r² + ε), from its variance layer. An image independent of the
    /// reference measures its true relMSE plus this (the cross term has zero mean).
    pub fn noise_floor(&self, pixels: &[usize]) -> Option<f64> {
        let v = self.variance.as_ref()?;
        let mut sum = 0.0;
        for &i in pixels {
            for c in 0..3 {
                let r = self.xyz[i][c] as f64;
                sum += v[i][c] as f64 / (r * r + REL_MSE_EPSILON);
            }
        }
        Some(sum / (3 * pixels.len().max(1)) as f64)
    }

    pub fn from_result(r: &RenderResult) -> Reference {
        Reference {
            width: r.width,
            height: r.height,
            xyz: r.xyz.clone(),
            variance: r.aovs().map(|a| a.variance),
        }
    }
}

/// Relative MSE over `pixels` (Rousselle et al. 2011): the mean over those pixels and the three
/// XYZ channels of (v − r)² / (r² + ε), ε = [`REL_MSE_EPSILON`].
pub fn rel_mse(image: &[[f32; 3]], reference: &[[f32; 3]], pixels: &[usize]) -> f64 {
    let mut sum = 0.0;
    for &i in pixels {
        for c in 0..3 {
            let (v, r) = (image[i][c] as f64, reference[i][c] as f64);
            sum += (v - r).powi(2) / (r * r + REL_MSE_EPSILON);
        }
    }
    sum / (3 * pixels.len().max(1)) as f64
}

/// A region's name and its pixels at the rendered resolution.
#[derive(Clone, Debug)]
pub struct RegionPixels {
    pub name: String,
    pub pixels: Vec<usize>,
}

/// The whole image, then the scene's regions; an error names a region with no pixel centre.
pub fn regions(scene: &Scene, width: u32, height: u32) -> Result<Vec<RegionPixels>, String> {
    let mut out = vec![RegionPixels {
        name: WHOLE_IMAGE.into(),
        pixels: (0..(width * height) as usize).collect(),
    }];
    for r in &scene.regions {
        let pixels = r.pixels(width, height);
        if pixels.is_empty() {
            return Err(format!(
                "{}: region {:?} holds no pixel centre at {width}x{height}",
                scene.source.display(),
                r.name
            ));
        }
        out.push(RegionPixels {
            name: r.name.clone(),
            pixels,
        });
    }
    Ok(out)
}

/// One measurement: a mode's error in a region after `spp` samples per pixel (the mean over
/// pixels) and `seconds` of render time.
#[derive(Clone, Debug, PartialEq)]
pub struct ErrorSample {
    pub mode: RenderMode,
    /// The denoiser the image went through (None: the raw image).
    pub denoiser: Option<Method>,
    pub spp: f64,
    pub seconds: f64,
    pub region: String,
    pub rel_mse: f64,
}

/// Whether the image is read back after `passes` complete passes: two snapshots per octave
/// (1, 2, 3, 4, 6, 8, 12, 16, ...), so a log-log chart is evenly sampled.
pub fn is_snapshot_pass(passes: u32) -> bool {
    if passes == 0 {
        return false;
    }
    let octave = 1u32 << (31 - passes.leading_zeros());
    passes == octave || (octave >= 2 && passes == octave + octave / 2)
}

/// The name of a curve: the mode, and `+METHOD` for a denoised one.
pub fn curve_name(mode: RenderMode, denoiser: Option<Method>) -> String {
    match denoiser {
        Some(d) => format!("{}+{}", mode.name(), d.name()),
        None => mode.name().to_string(),
    }
}

/// The errors of one snapshot, one per region, then per denoiser one per region of the
/// snapshot denoised.
fn measure(
    ctx: &Context,
    r: &RenderResult,
    mode: RenderMode,
    reference: &Reference,
    regions: &[RegionPixels],
    denoisers: &[Settings],
) -> Result<Vec<ErrorSample>, String> {
    let spp = r.total_samples() as f64 / r.samples.len().max(1) as f64;
    let errors = |xyz: &[[f32; 3]], denoiser: Option<Method>, seconds: f64| {
        regions
            .iter()
            .map(|g| ErrorSample {
                mode,
                denoiser,
                spp,
                seconds,
                region: g.name.clone(),
                rel_mse: rel_mse(xyz, &reference.xyz, &g.pixels),
            })
            .collect::<Vec<_>>()
    };
    let mut out = errors(&r.xyz, None, r.elapsed.as_secs_f64());
    if !denoisers.is_empty() {
        let aovs = r.aovs().ok_or("denoised curves need the AOVs")?;
        let rgb = r.linear_srgb();
        for d in denoisers {
            let t0 = std::time::Instant::now();
            let image = crate::denoise::denoise(ctx, r.width, r.height, &rgb, &aovs, d).map_err(|e| e.to_string())?;
            let seconds = r.elapsed.as_secs_f64() + t0.elapsed().as_secs_f64();
            let xyz: Vec<[f32; 3]> = image.iter().map(|&p| crate::spectral::linear_srgb_to_xyz(p)).collect();
            out.extend(errors(&xyz, Some(d.method), seconds));
        }
    }
    Ok(out)
}

/// Renders `scene` in `opts.mode` for `budget` seconds of render time (or `opts.spp` passes,
/// whichever comes first) and measures every snapshot. A 1-spp warm-up render (other seed) comes
/// first, so first touches of fresh memory (docs/PLATFORM.md) are not timed.
pub fn run_mode(
    ctx: &Context,
    scene: &Scene,
    opts: &RenderOptions,
    budget: Duration,
    reference: &Reference,
    denoisers: &[Settings],
) -> Result<Vec<ErrorSample>, String> {
    let (w, h) = opts.resolution.unwrap_or((scene.camera.width, scene.camera.height));
    if (w, h) != (reference.width, reference.height) {
        return Err(format!(
            "the reference is {}x{} but the render is {w}x{h} (use --resolution {}x{})",
            reference.width, reference.height, reference.width, reference.height
        ));
    }
    let regions = regions(scene, w, h)?;
    let mut warm = opts.clone();
    warm.spp = 1;
    warm.seed = opts.seed.wrapping_add(0x9e37_79b9);
    warm.time_limit = None;
    render(ctx, scene, &warm, Hooks::default()).map_err(|e| e.to_string())?;

    let mut timed = opts.clone();
    timed.time_limit = Some(budget);
    timed.aov |= !denoisers.is_empty();
    let mode = opts.mode;
    let mut samples = Vec::new();
    let mut failed = None;
    let mut take = |r: &RenderResult| match measure(ctx, r, mode, reference, &regions, denoisers) {
        Ok(s) => samples.extend(s),
        Err(e) => failed = Some(e),
    };
    let hooks = Hooks {
        snapshots: Some(PassSnapshots {
            after: &is_snapshot_pass,
            take: &mut take,
        }),
        ..Hooks::default()
    };
    let last = render(ctx, scene, &timed, hooks).map_err(|e| e.to_string())?;
    if let Some(e) = failed {
        return Err(e);
    }
    if last.dropped_samples > 0 {
        eprintln!(
            "glint: warning: {}: {} non-finite samples dropped",
            mode.name(),
            last.dropped_samples
        );
    }
    // The final image, unless it is the last snapshot already.
    let final_errors = measure(ctx, &last, mode, reference, &regions, denoisers)?;
    if samples.last().map(|e: &ErrorSample| e.spp) != Some(final_errors[0].spp) {
        samples.extend(final_errors);
    }
    Ok(samples)
}

/// Every mode in turn, with the same options and seed.
pub fn converge(
    ctx: &Context,
    scene: &Scene,
    opts: &RenderOptions,
    modes: &[RenderMode],
    budget: Duration,
    reference: &Reference,
) -> Result<Vec<ErrorSample>, String> {
    let mut all = Vec::new();
    for &mode in modes {
        let mut o = opts.clone();
        o.mode = mode;
        all.extend(run_mode(ctx, scene, &o, budget, reference, &[])?);
    }
    Ok(all)
}

/// The CSV: a header, then `mode,spp,seconds,region,rel_mse` per sample.
pub fn csv(samples: &[ErrorSample]) -> String {
    let mut s = String::from("mode,spp,seconds,region,rel_mse\n");
    for e in samples {
        s += &format!(
            "{},{:.4},{:.6},{},{:.6e}\n",
            curve_name(e.mode, e.denoiser),
            e.spp,
            e.seconds,
            e.region,
            e.rel_mse
        );
    }
    s
}

/// The axis a curve is read against.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    Seconds,
    Spp,
}

/// One mode's raw (x, relMSE) curve in one region, x increasing.
pub fn curve(samples: &[ErrorSample], mode: RenderMode, region: &str, axis: Axis) -> Vec<(f64, f64)> {
    curve_of(samples, (mode, None), region, axis)
}

/// One curve (a mode, raw or denoised) in one region, x increasing.
pub fn curve_of(
    samples: &[ErrorSample],
    key: (RenderMode, Option<Method>),
    region: &str,
    axis: Axis,
) -> Vec<(f64, f64)> {
    let mut c: Vec<(f64, f64)> = samples
        .iter()
        .filter(|e| (e.mode, e.denoiser) == key && e.region == region)
        .map(|e| {
            let x = match axis {
                Axis::Seconds => e.seconds,
                Axis::Spp => e.spp,
            };
            (x, e.rel_mse)
        })
        .collect();
    c.sort_by(|a, b| a.0.total_cmp(&b.0));
    c
}

/// Every curve (mode, denoiser) in the samples, in order of appearance.
fn curves_in(samples: &[ErrorSample]) -> Vec<(RenderMode, Option<Method>)> {
    let mut m = Vec::new();
    for e in samples {
        if !m.contains(&(e.mode, e.denoiser)) {
            m.push((e.mode, e.denoiser));
        }
    }
    m
}

fn regions_in(samples: &[ErrorSample]) -> Vec<String> {
    let mut r: Vec<String> = Vec::new();
    for e in samples {
        if !r.contains(&e.region) {
            r.push(e.region.clone());
        }
    }
    r
}

/// Per region, the error-vs-time and error-vs-spp charts (log-log, one curve per mode) as
/// `error_vs_{time,spp}_{region}.{svg,png}` in `dir`. Returns the files written.
pub fn write_charts(samples: &[ErrorSample], dir: &Path, scene_name: &str) -> Result<Vec<PathBuf>, String> {
    let mut files = Vec::new();
    for region in regions_in(samples) {
        for (axis, tag, x_label) in [
            (Axis::Seconds, "time", "render time (s)"),
            (Axis::Spp, "spp", "samples per pixel"),
        ] {
            let chart = Chart {
                title: format!("{scene_name}: relative MSE, region {region}"),
                x_label: x_label.into(),
                y_label: "relative MSE".into(),
                log_log: true,
                series: curves_in(samples)
                    .into_iter()
                    .map(|k| Series {
                        label: curve_name(k.0, k.1),
                        points: curve_of(samples, k, &region, axis),
                    })
                    .collect(),
            };
            files.extend(write_chart(&chart, &dir.join(format!("error_vs_{tag}_{region}")))?);
        }
    }
    Ok(files)
}

/// Equal-error comparisons of `mode`'s raw curve against every other curve (other modes, and
/// denoised ones), per region, by time and by spp.
pub fn equal_error_table(
    samples: &[ErrorSample],
    mode: RenderMode,
) -> Vec<(String, (RenderMode, Option<Method>), Axis, Option<EqualError>)> {
    let mut out = Vec::new();
    for region in regions_in(samples) {
        for other in curves_in(samples).into_iter().filter(|&k| k != (mode, None)) {
            for axis in [Axis::Seconds, Axis::Spp] {
                let r = equal_error(
                    &curve(samples, mode, &region, axis),
                    &curve_of(samples, other, &region, axis),
                );
                out.push((region.clone(), other, axis, r));
            }
        }
    }
    out
}

/// The equal-error table as text lines.
pub fn equal_error_report(samples: &[ErrorSample], mode: RenderMode) -> Vec<String> {
    equal_error_table(samples, mode)
        .into_iter()
        .map(|(region, other, axis, r)| {
            let unit = if axis == Axis::Seconds { "s" } else { "spp" };
            match r {
                Some(r) => {
                    let (at, ratio) = match r.mode_x.kind {
                        CrossingKind::Interpolated => ("at", ""),
                        CrossingKind::Extrapolated => ("(extrapolated) at", ""),
                        CrossingKind::AtFirstPoint => ("already at its first snapshot,", "at least "),
                    };
                    format!(
                        "{region}: {} reaches {}'s final relMSE {:.3e} ({:.4} {unit}) {at} {:.4} {unit}: ratio {ratio}{:.2}",
                        mode.name(),
                        curve_name(other.0, other.1),
                        r.target_error,
                        r.other_x,
                        r.mode_x.x,
                        r.ratio
                    )
                }
                None => format!(
                    "{region}: {} does not reach {}'s final relMSE by {unit} (its curve flattens above it)",
                    mode.name(),
                    curve_name(other.0, other.1)
                ),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snapshot_schedule_is_two_per_octave() {
        let s: Vec<u32> = (0..=40).filter(|&p| is_snapshot_pass(p)).collect();
        assert_eq!(s, vec![1, 2, 3, 4, 6, 8, 12, 16, 24, 32]);
    }

    #[test]
    fn denoised_curves_are_named_mode_plus_method() {
        assert_eq!(
            curve_name(RenderMode::SampleSolve, Some(Method::Svgf)),
            "sample-solve+svgf"
        );
    }

    #[test]
    fn rel_mse_matches_its_definition() {
        let reference = [[1.0, 0.0, 2.0], [0.5, 0.5, 0.5]];
        let image = [[1.1, 0.1, 2.0], [0.5, 0.5, 0.0]];
        let expect = (0.01 / 1.01 + 0.01 / 0.01 + 0.25 / 0.26) / 6.0;
        let got = rel_mse(&image, &reference, &[0, 1]);
        assert!((got - expect).abs() < 1e-6, "{got} vs {expect}");
        assert!((rel_mse(&image, &reference, &[1]) - 0.25 / 0.26 / 3.0).abs() < 1e-6);
    }

    #[test]
    fn curves_and_csv() {
        let e = |mode, spp: f64, region: &str, err| ErrorSample {
            mode,
            denoiser: None,
            spp,
            seconds: spp * 0.1,
            region: region.into(),
            rel_mse: err,
        };
        let s = vec![
            e(RenderMode::Coherent, 2.0, "image", 0.5),
            e(RenderMode::Coherent, 1.0, "image", 1.0),
            e(RenderMode::SampleSolve, 1.0, "image", 0.1),
            e(RenderMode::SampleSolve, 2.0, "image", 0.05),
            e(RenderMode::SampleSolve, 1.0, "spot", 0.2),
        ];
        assert_eq!(
            curve(&s, RenderMode::Coherent, "image", Axis::Spp),
            vec![(1.0, 1.0), (2.0, 0.5)]
        );
        let text = csv(&s);
        assert!(text.starts_with("mode,spp,seconds,region,rel_mse\n"));
        assert!(
            text.contains("\nsample-solve,1.0000,0.100000,spot,2.000000e-1\n"),
            "{text}"
        );
        // Sample-solve is below coherent's final 0.5 at its first point: ratio at least 2 / 1.
        let t = equal_error_table(&s, RenderMode::SampleSolve);
        let (_, other, axis, r) = &t[1];
        assert_eq!((*other, *axis), ((RenderMode::Coherent, None), Axis::Spp));
        let r = r.unwrap();
        assert_eq!(
            (r.mode_x.kind, r.mode_x.x, r.ratio),
            (CrossingKind::AtFirstPoint, 1.0, 2.0)
        );
        let lines = equal_error_report(&s, RenderMode::SampleSolve);
        assert!(lines[1].contains("ratio at least 2.00"), "{lines:?}");
    }
}
