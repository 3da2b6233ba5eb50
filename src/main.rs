//! The `glint` command line: render, profile, converge, experiment, info.

use clap::{Parser, Subcommand};
use glint::gpu::{Context, DeviceSelector};
use glint::render::{self, output, Hooks, Progress, RenderOptions, RenderResult};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

#[derive(Parser)]
#[command(
    name = "glint",
    version,
    about = "Wave-optical spectral path tracer on Vulkan compute"
)]
struct Cli {
    /// Vulkan device: index or UUID from `glint info --devices` (nvidia-smi's `GPU-…` UUIDs
    /// too), or part of its name.
    #[arg(long, global = true)]
    device: Option<String>,
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Args, Clone)]
struct RenderArgs {
    /// Scene file (TOML, Mitsuba 3 XML: `.xml`, or glTF 2.0: `.gltf`, `.glb`).
    scene: PathBuf,
    /// Scene parameters (repeatable): for Mitsuba XML, override a `<default name=.. value=..>`,
    /// e.g. -D spp=64; for glTF, -D camera=NAME picks a camera by its (or its node's) name.
    #[arg(short = 'D', long = "define", value_name = "NAME=VALUE", value_parser = parse_define)]
    defines: Vec<(String, String)>,
    /// Samples per pixel (default: the scene's [render] spp, else 16).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_positive_u32)]
    spp: Option<u32>,
    /// Render only the sample indices START..END (END excluded) of every pixel, instead of
    /// 0..spp; renders of disjoint ranges combine with `glint merge`.
    #[arg(long, value_name = "START..END", allow_hyphen_values = true, value_parser = parse_sample_range)]
    samples: Option<(u32, u32)>,
    /// RNG seed.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_seed)]
    seed: Option<u64>,
    /// Maximum number of scattering vertices per path.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_positive_u32)]
    max_depth: Option<u32>,
    /// Image size WxH, overriding the scene's camera.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_resolution)]
    resolution: Option<(u32, u32)>,
    /// Stop after this many seconds; the image holds what was accumulated.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_seconds)]
    time_limit: Option<f64>,
    /// Upper bound on path slots per wave (default chosen from device memory).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_positive_u32)]
    wave_size: Option<u32>,
    /// Put an ideal linear polarizer in front of the camera, transmission axis at this many
    /// degrees from the image's right axis toward up.
    #[arg(long, allow_hyphen_values = true)]
    polarizer: Option<f32>,
    /// Also write the Stokes vector S0..S3 (luminance-weighted) as EXR layers stokes.S0..S3.
    #[arg(long)]
    stokes: bool,
    /// Also write the feature AOVs as EXR layers (docs/denoising.md): albedo.R/G/B, normal.X/Y/Z,
    /// depth.Z and variance.X/Y/Z (the variance of each pixel's mean XYZ), with their sums.
    #[arg(long)]
    aov: bool,
    /// BVH layout: cwbvh (default, faster on lavapipe) or bvh2.
    #[arg(long, default_value = "cwbvh", value_parser = ["cwbvh", "bvh2"])]
    bvh: String,
    /// Render mode: sample-solve (the paper's method), coherent, pc-sampling or ray-optics
    /// (default: the scene's [render] mode, else sample-solve).
    #[arg(long, value_parser = ["sample-solve", "coherent", "pc-sampling", "ray-optics"])]
    mode: Option<String>,
    /// Watchdog: end with an error (writing the image read back last) when the GPU has not
    /// finished one submission (one wave) after this many seconds.
    #[arg(long, default_value_t = 300.0, allow_hyphen_values = true, value_parser = parse_seconds)]
    watchdog: f64,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to EXR (+ a PNG preview beside it).
    Render {
        #[command(flatten)]
        args: RenderArgs,
        /// Output EXR path (default: the scene name with .exr in the current folder).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Write the image so far every this many seconds (0 = never).
        #[arg(long, default_value_t = 30.0, allow_hyphen_values = true, value_parser = parse_seconds)]
        checkpoint_every: f64,
        /// Continue the interrupted render whose checkpoint (or partial image) this EXR is:
        /// same scene, settings and sample range; the result equals the uninterrupted render.
        #[arg(long, value_name = "CHECKPOINT.exr")]
        resume: Option<PathBuf>,
        /// Render from the start even where the output is an interrupted render of the same
        /// settings (which is otherwise continued).
        #[arg(long, conflicts_with = "resume")]
        fresh: bool,
        /// Stream the image in progress to the tev viewer listening at HOST:PORT (tev's default
        /// port is 14158): after the first pass, then at most once a second, and the final image.
        #[arg(long, value_name = "HOST:PORT")]
        display: Option<String>,
        /// Denoise the image (implies --aov): the `denoised` EXR layer and the PNG preview (and the
        /// live preview) are filtered; R, G, B, xyz and Stokes stay the raw estimate. svgf
        /// (default): variance-guided à-trous; eaw: fixed-width edge-avoiding à-trous.
        #[arg(long, value_name = "METHOD", num_args = 0..=1, default_missing_value = "svgf", value_parser = ["svgf", "eaw"])]
        denoise: Option<String>,
    },
    /// Per-stage GPU times per bounce, queue sizes, throughput and memory.
    Profile {
        #[command(flatten)]
        args: RenderArgs,
        /// Also write the profile as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
    },
    /// Error against a reference image as each render mode progresses (CSV and charts).
    Converge {
        /// Scene file (TOML); its [[region]] tables name the regions of interest.
        scene: PathBuf,
        /// Scene parameters (repeatable): a Mitsuba XML `<default>`, or a glTF camera (-D camera=NAME).
        #[arg(short = 'D', long = "define", value_name = "NAME=VALUE", value_parser = parse_define)]
        defines: Vec<(String, String)>,
        /// Comma-separated render modes, e.g. sample-solve,coherent,pc-sampling.
        #[arg(long, default_value = "sample-solve,coherent,pc-sampling")]
        modes: String,
        /// Reference EXR (e.g. `glint render SCENE --spp 4096 -o ref.exr`).
        #[arg(long)]
        reference: PathBuf,
        /// Render time per mode, seconds (kernel compilation and a 1-spp warm-up not counted).
        #[arg(long, allow_hyphen_values = true, value_parser = parse_seconds)]
        budget: f64,
        /// Stop a mode earlier, after this many samples per pixel.
        #[arg(long, allow_hyphen_values = true, value_parser = parse_positive_u32)]
        max_spp: Option<u32>,
        /// Image size WxH (must equal the reference's).
        #[arg(long, allow_hyphen_values = true, value_parser = parse_resolution)]
        resolution: Option<(u32, u32)>,
        /// RNG seed (each mode uses the same).
        #[arg(long, allow_hyphen_values = true, value_parser = parse_seed)]
        seed: Option<u64>,
        /// Maximum number of scattering vertices per path.
        #[arg(long, allow_hyphen_values = true, value_parser = parse_positive_u32)]
        max_depth: Option<u32>,
        /// Output folder for converge.csv and the charts.
        #[arg(long, default_value = "converge")]
        out: PathBuf,
        /// Comma-separated denoisers (svgf, eaw): each adds a curve per mode, the snapshots
        /// denoised (docs/denoising.md).
        #[arg(long, value_name = "METHODS")]
        denoise: Option<String>,
    },
    /// Combine renders of disjoint sample ranges (`render --samples`) into one EXR.
    Merge {
        /// The partial renders (EXR files written by glint render).
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// Output EXR path (its PNG preview is written beside it).
        #[arg(short, long)]
        output: PathBuf,
        /// Accept sample ranges with gaps between them (they are reported).
        #[arg(long)]
        allow_gaps: bool,
        /// Denoise the merged image as `glint render --denoise` does (the parts must hold AOV
        /// layers: rendered with --aov or --denoise).
        #[arg(long, value_name = "METHOD", num_args = 0..=1, default_missing_value = "svgf", value_parser = ["svgf", "eaw"])]
        denoise: Option<String>,
    },
    /// Numerical experiments that validate the theory (docs/PHYSICS.md §7).
    Experiment {
        #[command(subcommand)]
        which: Experiment,
    },
    /// Device list, or what a scene contains.
    Info {
        /// List Vulkan devices.
        #[arg(long)]
        devices: bool,
        /// A scene to describe (for Mitsuba XML, the import report first).
        scene: Option<PathBuf>,
        /// Scene parameters (repeatable): a Mitsuba XML `<default>`, or a glTF camera (-D camera=NAME).
        #[arg(short = 'D', long = "define", value_name = "NAME=VALUE", value_parser = parse_define)]
        defines: Vec<(String, String)>,
        /// The render mode whose models to describe (default: the scene's, else sample-solve).
        #[arg(long, value_parser = ["sample-solve", "coherent", "pc-sampling", "ray-optics"])]
        mode: Option<String>,
        /// The maximum path depth to plan for (default: the scene's, else 8).
        #[arg(long)]
        max_depth: Option<u32>,
    },
}

#[derive(Subcommand)]
enum Experiment {
    /// Young's double slit with generalized rays (docs/PHYSICS.md §7, paper Fig. 6): exact
    /// Rayleigh–Sommerfeld plane wave + pixel window vs an incoherent sum of Gaussian beams.
    DoubleSlit {
        /// Output folder for the CSVs and charts.
        #[arg(long, default_value = "double_slit")]
        out: PathBuf,
    },
}

fn parse_define(s: &str) -> Result<(String, String), String> {
    match s.split_once('=') {
        Some((n, v)) if !n.trim().is_empty() => Ok((n.trim().to_string(), v.to_string())),
        _ => Err(format!("define {s:?}: expected NAME=VALUE")),
    }
}

fn parse_resolution(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("resolution {s:?}: expected WxH, e.g. 640x480"))?;
    let w: i64 = w
        .trim()
        .parse()
        .map_err(|_| format!("resolution {s:?}: width is not an integer"))?;
    let h: i64 = h
        .trim()
        .parse()
        .map_err(|_| format!("resolution {s:?}: height is not an integer"))?;
    if w <= 0 || h <= 0 || w > 65536 || h > 65536 {
        return Err(format!("resolution {s:?}: width and height must be in 1..=65536"));
    }
    Ok((w as u32, h as u32))
}

/// A sample range START..END with START < END ≤ 2³².
fn parse_sample_range(s: &str) -> Result<(u32, u32), String> {
    let (a, b) = s
        .split_once("..")
        .ok_or_else(|| format!("{s:?}: expected START..END, e.g. 0..64"))?;
    let int = |x: &str, what: &str| -> Result<i128, String> {
        x.trim()
            .parse::<i128>()
            .map_err(|_| format!("{s:?}: {what} is not an integer"))
    };
    let (a, b) = (int(a, "START")?, int(b, "END")?);
    if a < 0 || b > u32::MAX as i128 || a >= b {
        return Err(format!("{s:?}: need 0 <= START < END <= {}", u32::MAX));
    }
    Ok((a as u32, b as u32))
}

/// A positive integer that fits in u32 (clap names the option in the error).
fn parse_positive_u32(s: &str) -> Result<u32, String> {
    match s.trim().parse::<i128>() {
        Ok(v) if (1..=u32::MAX as i128).contains(&v) => Ok(v as u32),
        Ok(_) => Err(format!("{s} is out of range: give an integer in 1..={}", u32::MAX)),
        Err(_) => Err(format!("{s:?} is not an integer")),
    }
}

/// A seed: an integer in 0..=u64::MAX.
fn parse_seed(s: &str) -> Result<u64, String> {
    match s.trim().parse::<i128>() {
        Ok(v) if (0..=u64::MAX as i128).contains(&v) => Ok(v as u64),
        Ok(_) => Err(format!("{s} is out of range: give an integer in 0..={}", u64::MAX)),
        Err(_) => Err(format!("{s:?} is not an integer")),
    }
}

/// The longest time a duration option takes: ten years, far beyond any render, and well inside
/// what `Duration` holds.
const MAX_SECONDS: f64 = 3.2e8;

/// A number of seconds in [0, MAX_SECONDS] (whether 0 is allowed is the option's to say).
fn parse_seconds(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("{s:?} is not a number of seconds"))?;
    if !(0.0..=MAX_SECONDS).contains(&v) {
        return Err(format!("{s} is out of range: give seconds in [0, {MAX_SECONDS:e}]"));
    }
    Ok(v)
}

/// Checks the output path before the render starts: an `.exr` (its PNG preview goes beside it),
/// neither of the two files the scene itself, a folder that takes new files and has `bytes`
/// free for them. Also removes
/// the temporaries a killed earlier run left beside them.
fn check_output(out: &Path, scene: &Path, bytes: u64) -> Result<(), String> {
    let is_exr = out.extension().is_some_and(|e| e.eq_ignore_ascii_case("exr"));
    if !is_exr {
        return Err(format!(
            "{}: the output must be an .exr path (the PNG preview is written beside it, as {})",
            out.display(),
            output::preview_path(out).display()
        ));
    }
    let preview = output::preview_path(out);
    for p in [out, preview.as_path()] {
        if same_file(p, scene) {
            return Err(format!("{}: the output would overwrite the scene file", p.display()));
        }
        glint::film::remove_stale_temporaries(p);
        glint::film::check_writable(p)?;
    }
    glint::film::check_free_space(out, bytes)
}

/// Whether `a` and `b` name the same existing file.
fn same_file(a: &Path, b: &Path) -> bool {
    matches!((std::fs::canonicalize(a), std::fs::canonicalize(b)), (Ok(x), Ok(y)) if x == y)
}

/// The state `--resume` continues from: the checkpoint's film, checked against this render.
fn resume_state(path: &Path, opts: &RenderOptions, w: u32, h: u32) -> Result<render::Resume, String> {
    let part = render::merge::read_part(path)?;
    let key = opts.sample_key(w, h);
    if part.get("glint.options") != key {
        return Err(format!(
            "{}: the checkpoint was rendered with other settings: {:?}; this render: {key:?}",
            path.display(),
            part.get("glint.options")
        ));
    }
    if part.first != opts.first_sample as u64 {
        return Err(format!(
            "{}: the checkpoint starts at sample {}, this render at {}",
            path.display(),
            part.first,
            opts.first_sample
        ));
    }
    let passes = (part.end - part.first) as u32;
    // The interrupted pass covers a prefix of the pixels (waves run in pixel order).
    let done = part
        .counts
        .iter()
        .take_while(|&&c| c as u64 == passes as u64 + 1)
        .count();
    if let Some(i) = part.counts[done..].iter().position(|&c| c as u64 != passes as u64) {
        return Err(format!(
            "{}: pixel {} has {} samples, where a checkpoint of {passes} complete passes has {passes} (or {} in \
             the pixels before): not a checkpoint glint can continue",
            path.display(),
            done + i,
            part.counts[done + i],
            passes + 1
        ));
    }
    let n = part.counts.len();
    let [x, y, z] = &part.sums;
    Ok(render::Resume {
        film: (0..n).map(|i| [x[i], y[i], z[i], part.counts[i]]).collect(),
        stokes: part
            .stokes_sums
            .as_ref()
            .map(|s| (0..n).map(|i| [s[0][i], s[1][i], s[2][i], s[3][i]]).collect()),
        aov: part.aov_sums.clone(),
        passes,
        pixels_done: done as u32,
        scene_hash: u64::from_str_radix(part.get("glint.scene_hash"), 16)
            .map_err(|_| format!("{}: glint.scene_hash is not a hash", path.display()))?,
        elapsed: Duration::from_secs_f64(part.get("glint.time_s").parse::<f64>().unwrap_or(0.0).max(0.0)),
    })
}

/// The state to continue from when `out` already holds an interrupted glint render (a
/// checkpoint) of these settings and sample range that is not complete; None otherwise (no
/// file, a finished render, another render's checkpoint: those are overwritten as before).
fn auto_resume(out: &Path, opts: &RenderOptions, w: u32, h: u32) -> Option<render::Resume> {
    let meta = glint::film::read_exr_metadata(out).ok()?;
    let interrupted = meta.iter().any(|(k, v)| k == "glint.interrupted" && v == "true");
    if !interrupted {
        return None;
    }
    match resume_state(out, opts, w, h) {
        Ok(state) => (state.passes < opts.spp).then_some(state),
        Err(why) => {
            // Say why the interrupted render is not continued before it is overwritten.
            eprintln!("glint: not continuing the interrupted render: {why}; rendering from the start");
            None
        }
    }
}

/// `glint merge`: reads the parts, checks and merges them (render::merge), writes the result.
fn merge(
    parts: &[PathBuf],
    out: &Path,
    allow_gaps: bool,
    denoise: Option<glint::denoise::Method>,
    device: &Option<String>,
) -> Result<(), String> {
    if !out.extension().is_some_and(|e| e.eq_ignore_ascii_case("exr")) {
        return Err(format!("{}: the output must be an .exr path", out.display()));
    }
    if let Some(p) = parts
        .iter()
        .find(|p| same_file(p, out) || same_file(p, &output::preview_path(out)))
    {
        return Err(format!(
            "{}: the output would overwrite the part {}",
            out.display(),
            p.display()
        ));
    }
    glint::film::remove_stale_temporaries(out);
    glint::film::check_writable(out)?;
    let read: Vec<_> = parts
        .iter()
        .map(|p| render::merge::read_part(p))
        .collect::<Result<_, _>>()?;
    let m = render::merge::merge(read, allow_gaps)?;
    let list = |r: &[(u64, u64)]| r.iter().map(|(a, b)| format!("{a}..{b}")).collect::<Vec<_>>().join(",");
    if !m.without_aovs.is_empty() {
        let names: Vec<String> = m.without_aovs.iter().map(|p| p.display().to_string()).collect();
        eprintln!(
            "glint: warning: {} rendered without --aov: the merge has no AOV layers",
            names.join(", ")
        );
    }
    if !m.gaps.is_empty() {
        eprintln!("glint: warning: samples {} are missing (--allow-gaps)", list(&m.gaps));
    }
    let denoiser = denoise.map(glint::denoise::Settings::new);
    let (denoised, mut extra) = match &denoiser {
        Some(_) if m.result.aov_sum.is_none() => {
            let lacking = if m.without_aovs.is_empty() {
                parts
            } else {
                &m.without_aovs[..]
            };
            let names: Vec<String> = lacking.iter().map(|p| p.display().to_string()).collect();
            return Err(format!(
                "--denoise needs AOV layers, and {} has none: render it with --aov (or --denoise)",
                names.join(", ")
            ));
        }
        // As in a render, a failed denoise (here also: no device) never costs the merge.
        Some(d) => match Context::new(&selector(device)) {
            Ok(ctx) => denoise_for_output(&ctx, &m.result, Some(d)),
            Err(e) => {
                eprintln!("glint: warning: denoising failed ({e}); writing the raw image only");
                (None, Vec::new())
            }
        },
        None => (None, Vec::new()),
    };
    extra.push(("glint.sample_ranges".to_string(), list(&m.ranges)));
    extra.push(("glint.samples_end".to_string(), m.end.to_string()));
    output::write_with(&m.result, out, Path::new(&m.scene), &extra, denoised.as_deref())?;
    println!(
        "merged {} renders (samples {}): {} samples in all; wrote {} and {}",
        parts.len(),
        list(&m.ranges),
        m.result.total_samples(),
        out.display(),
        output::preview_path(out).display()
    );
    Ok(())
}

fn main() -> ExitCode {
    // A closed stdout (`glint info scene | head`) ends the process quietly, as for any Unix
    // tool, instead of `println!` panicking on the broken pipe. Rust ignores SIGPIPE by default.
    #[cfg(unix)]
    // SAFETY: restores the default disposition of one signal before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("glint: error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn selector(d: &Option<String>) -> DeviceSelector {
    d.as_deref().map(DeviceSelector::parse).unwrap_or_default()
}

fn options(scene: &glint::scene::Scene, a: &RenderArgs) -> Result<RenderOptions, String> {
    let mut o = RenderOptions::from_scene(scene);
    if let Some(s) = a.spp {
        o.spp = s;
    }
    if let Some((start, end)) = a.samples {
        if a.spp.is_some() {
            return Err("give --spp or --samples, not both".into());
        }
        o.first_sample = start;
        o.spp = end - start;
    }
    if let Some(s) = a.seed {
        o.seed = s;
    }
    if let Some(d) = a.max_depth {
        if d == 0 || d > 64 {
            return Err("--max-depth must be in 1..=64".into());
        }
        o.max_depth = d;
    }
    o.resolution = a.resolution;
    if let Some(p) = a.polarizer {
        if !p.is_finite() {
            return Err("--polarizer must be an angle in degrees".into());
        }
        o.polarizer = Some(p.to_radians());
    }
    o.stokes = a.stokes;
    o.aov = a.aov;
    if let Some(m) = &a.mode {
        o.mode = glint::scene::RenderMode::parse(m).ok_or_else(|| format!("unknown mode {m:?}"))?;
    }
    o.bvh = if a.bvh == "bvh2" {
        glint::scene::bvh::BvhLayout::Bvh2
    } else {
        glint::scene::bvh::BvhLayout::Cwbvh
    };
    if let Some(t) = a.time_limit {
        if t <= 0.0 {
            return Err("--time-limit must be a positive number of seconds".into());
        }
        o.time_limit = Some(Duration::from_secs_f64(t));
    }
    o.wave_size = a.wave_size.or(o.wave_size);
    if a.watchdog <= 0.0 {
        return Err("--watchdog must be a positive number of seconds".into());
    }
    // Diagnostic fault injection: GLINT_FAULT=hang@PASS makes the GPU hang from that pass on.
    if let Ok(f) = std::env::var("GLINT_FAULT") {
        let pass = f
            .strip_prefix("hang@")
            .and_then(|p| p.parse::<u32>().ok())
            .ok_or_else(|| format!("GLINT_FAULT={f:?}: the only fault is hang@PASS (a pass index)"))?;
        eprintln!("glint: GLINT_FAULT: the GPU will hang from pass {pass} on (a watchdog test)");
        o.fault_hang_at_pass = Some(pass);
    }
    Ok(o)
}

/// A context on the chosen device with the render arguments' watchdog.
fn render_context(device: &Option<String>, a: &RenderArgs) -> Result<Context, String> {
    let ctx = Context::new(&selector(device)).map_err(|e| e.to_string())?;
    ctx.set_watchdog(Duration::from_secs_f64(a.watchdog));
    Ok(ctx)
}

fn progress_bar(p: Progress) {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() && p.waves_done != p.waves_total {
        return;
    }
    let frac = p.waves_done as f64 / p.waves_total.max(1) as f64;
    let n = (frac * 30.0) as usize;
    eprint!(
        "\r[{}{}] {:5.1}%  {:.1}s ",
        "#".repeat(n),
        " ".repeat(30 - n.min(30)),
        frac * 100.0,
        p.elapsed.as_secs_f64()
    );
    let _ = std::io::stderr().flush();
}

fn summary(r: &RenderResult) -> String {
    let s = r.elapsed.as_secs_f64().max(1e-9);
    format!(
        "{} {}x{}, {} spp in {:.2} s: {:.3} Msamples/s, {:.3} Mrays/s{}{} on {}",
        if r.interrupted { "interrupted:" } else { "rendered" },
        r.width,
        r.height,
        r.passes,
        s,
        r.total_samples() as f64 / s * 1e-6,
        r.total_rays() as f64 / s * 1e-6,
        if r.dropped_samples > 0 {
            format!(", {} non-finite samples dropped", r.dropped_samples)
        } else {
            String::new()
        },
        if r.interrupted { " (partial image written)" } else { "" },
        r.device
    )
}

fn run(cli: Cli) -> Result<(), String> {
    match cli.command {
        Command::Info {
            devices,
            scene,
            mode,
            max_depth,
            defines,
        } => {
            if devices || scene.is_none() {
                let list = glint::gpu::list_devices().map_err(|e| e.to_string())?;
                for d in list {
                    println!(
                        "{}: {} ({}, Vulkan {}, {:.1} GiB heap, uuid {})",
                        d.index,
                        d.name,
                        d.kind,
                        d.api_version,
                        d.heap_bytes as f64 / (1u64 << 30) as f64,
                        d.uuid
                    );
                }
            }
            if let Some(path) = scene {
                let s = if let Some(imported) = glint::scene::import::import_by_extension(&path, &defines) {
                    let i = imported.map_err(|e| e.to_string())?;
                    println!("{}", i.report);
                    i.scene
                } else {
                    glint::scene::load_with_defines(&path, &defines).map_err(|e| e.to_string())?
                };
                let mode = match &mode {
                    Some(m) => glint::scene::RenderMode::parse(m).ok_or_else(|| format!("unknown mode {m:?}"))?,
                    None => s.render.mode.unwrap_or_default(),
                };
                let mut opts = glint::render::RenderOptions::from_scene(&s);
                opts.mode = mode;
                if let Some(d) = max_depth {
                    opts.max_depth = d;
                }
                println!("{}", glint::profile::describe_scene(&s, &opts));
            }
            Ok(())
        }
        Command::Render {
            args,
            output,
            checkpoint_every,
            resume,
            fresh,
            display,
            denoise,
        } => {
            let scene = glint::scene::load_with_defines(&args.scene, &args.defines).map_err(|e| e.to_string())?;
            let mut opts = options(&scene, &args)?;
            let denoiser = denoise
                .as_deref()
                .and_then(glint::denoise::Method::parse)
                .map(glint::denoise::Settings::new);
            opts.aov |= denoiser.is_some();
            let out = output.unwrap_or_else(|| default_output(&args.scene));
            let (w, h) = opts.resolution.unwrap_or((scene.camera.width, scene.camera.height));
            if let Some(path) = &resume {
                opts.resume = Some(Arc::new(resume_state(path, &opts, w, h)?));
            } else if !fresh {
                // An interrupted render of the same settings at -o is continued, not overwritten.
                if let Some(state) = auto_resume(&out, &opts, w, h) {
                    eprintln!(
                        "glint: continuing the interrupted render in {} ({} complete passes; --fresh starts over)",
                        out.display(),
                        state.passes
                    );
                    opts.resume = Some(Arc::new(state));
                }
            }
            check_output(&out, &args.scene, output::bytes_needed(w, h, opts.stokes, opts.aov))?;
            let ctx = render_context(&cli.device, &args)?;
            let name = out
                .file_name()
                .map_or("glint".into(), |n| n.to_string_lossy().into_owned());
            let mut display = match &display {
                Some(addr) => Some(glint::film::tev::TevDisplay::connect(addr, &name, w, h)?),
                None => None,
            };
            let stop = Arc::new(AtomicBool::new(false));
            {
                let stop = stop.clone();
                let _ = ctrlc::set_handler(move || {
                    if stop.swap(true, Ordering::SeqCst) {
                        std::process::exit(130);
                    }
                });
            }
            eprintln!(
                "glint: rendering {} at {w}x{h}, {} spp on {} (Ctrl-C or SIGTERM writes the image so far)",
                args.scene.display(),
                opts.spp,
                ctx.info.name
            );
            let mut progress = progress_bar;
            let scene_path = args.scene.clone();
            let out_ck = out.clone();
            let mut checkpoint = |r: &RenderResult| {
                if let Err(e) = output::write(r, &out_ck, &scene_path) {
                    eprintln!("\nglint: warning: checkpoint failed: {e}");
                }
            };
            let mut rescue = |r: &RenderResult| match output::write(r, &out, &args.scene) {
                Ok(()) => eprintln!(
                    "\nglint: the GPU failed; wrote the image read back last ({} pass(es)) to {}",
                    r.passes,
                    out.display()
                ),
                Err(e) => eprintln!("\nglint: the GPU failed, and writing the image so far failed too: {e}"),
            };
            // The live preview: after the first pass, then at most once a second.
            let live = display.is_some();
            let last_frame = std::cell::Cell::new(None::<std::time::Instant>);
            let due = |_pass: u32| last_frame.get().is_none_or(|t| t.elapsed() >= Duration::from_secs(1));
            let mut send = |r: &RenderResult| {
                last_frame.set(Some(std::time::Instant::now()));
                show(&mut display, r, denoiser.as_ref().map(|d| (&ctx, d)));
            };
            let hooks = Hooks {
                stop: Some(&stop),
                progress: Some(&mut progress),
                checkpoint: if checkpoint_every > 0.0 {
                    Some((&mut checkpoint, Duration::from_secs_f64(checkpoint_every)))
                } else {
                    None
                },
                snapshots: live.then(|| render::PassSnapshots {
                    after: &due,
                    take: &mut send,
                }),
                rescue: Some(&mut rescue),
            };
            let r = render::render(&ctx, &scene, &opts, hooks).map_err(|e| e.to_string())?;
            eprintln!();
            let (denoised, extra) = denoise_for_output(&ctx, &r, denoiser.as_ref());
            match &denoised {
                Some(image) => send_frame(&mut display, image),
                None if display.is_some() => send_frame(&mut display, &r.linear_srgb()),
                None => {}
            }
            output::write_with(&r, &out, &args.scene, &extra, denoised.as_deref())?;
            println!("{}", summary(&r));
            println!("wrote {} and {}", out.display(), output::preview_path(&out).display());
            if r.interrupted {
                return Err("interrupted".into());
            }
            Ok(())
        }
        Command::Converge {
            scene,
            defines,
            modes,
            reference,
            budget,
            max_spp,
            resolution,
            seed,
            max_depth,
            out,
            denoise,
        } => converge(
            &cli.device,
            &scene,
            &defines,
            &modes,
            &reference,
            budget,
            max_spp,
            resolution,
            seed,
            max_depth,
            &out,
            denoise.as_deref(),
        ),
        Command::Merge {
            parts,
            output: out,
            allow_gaps,
            denoise,
        } => merge(
            &parts,
            &out,
            allow_gaps,
            denoise.as_deref().and_then(glint::denoise::Method::parse),
            &cli.device,
        ),
        Command::Experiment {
            which: Experiment::DoubleSlit { out },
        } => double_slit(&out),
        Command::Profile { args, json } => {
            let scene = glint::scene::load_with_defines(&args.scene, &args.defines).map_err(|e| e.to_string())?;
            let mut opts = options(&scene, &args)?;
            opts.timestamps = true;
            let ctx = render_context(&cli.device, &args)?;
            // Warm-up pass: first touches of fresh memory are slow on lavapipe (docs/PLATFORM.md).
            let mut warm = opts.clone();
            warm.spp = 1;
            warm.timestamps = false;
            render::render(&ctx, &scene, &warm, Hooks::default()).map_err(|e| e.to_string())?;
            let r = render::render(&ctx, &scene, &opts, Hooks::default()).map_err(|e| e.to_string())?;
            let profile = glint::profile::Profile::from_result(&r, &args.scene);
            println!("{}", profile.table());
            println!("{}", summary(&r));
            if let Some(j) = json {
                std::fs::write(&j, profile.json()).map_err(|e| format!("{}: {e}", j.display()))?;
                println!("wrote {}", j.display());
            }
            Ok(())
        }
    }
}

/// The denoised image of `r` (when a denoiser is given) and the EXR metadata that names it. A
/// failed denoise never costs the render: it warns, and the raw image is written alone.
fn denoise_for_output(
    ctx: &Context,
    r: &RenderResult,
    denoiser: Option<&glint::denoise::Settings>,
) -> (Option<Vec<[f32; 3]>>, Vec<(String, String)>) {
    let Some(d) = denoiser else {
        return (None, Vec::new());
    };
    let t0 = std::time::Instant::now();
    match denoised_image(ctx, r, d) {
        Ok(image) => {
            eprintln!(
                "glint: denoised ({}, {} iterations) in {:.3} s",
                d.method.name(),
                d.iterations,
                t0.elapsed().as_secs_f64()
            );
            let name = format!(
                "{} ({} iterations): layer denoised.R/G/B and the PNG preview",
                d.method.name(),
                d.iterations
            );
            (Some(image), vec![("glint.denoiser".to_string(), name)])
        }
        Err(e) => {
            eprintln!("glint: warning: denoising failed ({e}); writing the raw image only");
            (None, Vec::new())
        }
    }
}

/// The denoised linear sRGB of a render with AOVs.
fn denoised_image(
    ctx: &glint::gpu::Context,
    r: &RenderResult,
    settings: &glint::denoise::Settings,
) -> Result<Vec<[f32; 3]>, String> {
    let aovs = r.aovs().ok_or("denoising needs the AOVs (--aov)")?;
    glint::denoise::denoise(ctx, r.width, r.height, &r.linear_srgb(), &aovs, settings).map_err(|e| e.to_string())
}

/// Sends `r` to the tev display, if any (the denoised image when a denoiser is given).
fn show(
    display: &mut Option<glint::film::tev::TevDisplay>,
    r: &RenderResult,
    denoiser: Option<(&glint::gpu::Context, &glint::denoise::Settings)>,
) {
    if display.is_none() {
        return;
    }
    let rgb = match denoiser {
        Some((ctx, settings)) => match denoised_image(ctx, r, settings) {
            Ok(image) => image,
            Err(e) => {
                eprintln!("\nglint: warning: denoising the preview failed ({e}); sending the raw image");
                r.linear_srgb()
            }
        },
        None => r.linear_srgb(),
    };
    send_frame(display, &rgb);
}

/// Sends one frame to the tev display, if any; a display that fails is dropped with a warning
/// (the render goes on).
fn send_frame(display: &mut Option<glint::film::tev::TevDisplay>, rgb: &[[f32; 3]]) {
    if let Some(d) = display.as_mut() {
        if let Err(e) = d.update(rgb) {
            eprintln!("\nglint: warning: the tev display failed ({e}); going on without it");
            *display = None;
        }
    }
}

fn default_output(scene: &Path) -> PathBuf {
    let stem = scene
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "render".into());
    PathBuf::from(format!("{stem}.exr"))
}

#[allow(clippy::too_many_arguments)]
fn converge(
    device: &Option<String>,
    scene_path: &Path,
    defines: &[(String, String)],
    modes: &str,
    reference: &Path,
    budget: f64,
    max_spp: Option<u32>,
    resolution: Option<(u32, u32)>,
    seed: Option<u64>,
    max_depth: Option<u32>,
    out: &Path,
    denoise: Option<&str>,
) -> Result<(), String> {
    use glint::analysis::converge;
    use glint::scene::RenderMode;
    let denoisers: Vec<glint::denoise::Settings> = match denoise {
        Some(list) => list
            .split(',')
            .map(|m| {
                glint::denoise::Method::parse(m.trim())
                    .map(glint::denoise::Settings::new)
                    .ok_or_else(|| format!("--denoise: unknown denoiser {m:?} (svgf, eaw)"))
            })
            .collect::<Result<_, _>>()?,
        None => Vec::new(),
    };
    let modes: Vec<RenderMode> = modes
        .split(',')
        .map(|m| RenderMode::parse(m.trim()).ok_or_else(|| format!("--modes: unknown mode {m:?}")))
        .collect::<Result<_, _>>()?;
    if modes.is_empty() {
        return Err("--modes: give at least one mode".into());
    }
    if budget <= 0.0 {
        return Err("--budget must be a positive number of seconds".into());
    }
    let scene = glint::scene::load_with_defines(scene_path, defines).map_err(|e| e.to_string())?;
    let reference = converge::Reference::read(reference)?;
    let mut opts = RenderOptions::from_scene(&scene);
    opts.spp = max_spp.unwrap_or(u32::MAX).max(1);
    opts.resolution = Some(resolution.unwrap_or((reference.width, reference.height)));
    if let Some(s) = seed {
        opts.seed = s;
    }
    if let Some(d) = max_depth {
        if d == 0 || d > 64 {
            return Err("--max-depth must be in 1..=64".into());
        }
        opts.max_depth = d;
    }
    let ctx = Context::new(&selector(device)).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut samples = Vec::new();
    for &mode in &modes {
        eprintln!("glint: converge: {} for {budget} s on {}", mode.name(), ctx.info.name);
        let mut o = opts.clone();
        o.mode = mode;
        let s = converge::run_mode(
            &ctx,
            &scene,
            &o,
            Duration::from_secs_f64(budget),
            &reference,
            &denoisers,
        )?;
        for d in std::iter::once(None).chain(denoisers.iter().map(|d| Some(d.method))) {
            if let Some(last) = s
                .iter()
                .rev()
                .find(|e| e.region == converge::WHOLE_IMAGE && e.denoiser == d)
            {
                println!(
                    "{}: {:.1} spp in {:.2} s, relMSE {:.4e}",
                    converge::curve_name(mode, d),
                    last.spp,
                    last.seconds,
                    last.rel_mse
                );
            }
        }
        samples.extend(s);
    }
    if let Ok(regions) = converge::regions(&scene, reference.width, reference.height) {
        for g in &regions {
            if let Some(floor) = reference.noise_floor(&g.pixels) {
                println!(
                    "{}: the reference's own noise adds {floor:.4e} to every relMSE (from its variance layer)",
                    g.name
                );
            }
        }
    }
    let csv = out.join("converge.csv");
    std::fs::write(&csv, converge::csv(&samples)).map_err(|e| format!("{}: {e}", csv.display()))?;
    let name = scene_path
        .file_stem()
        .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
    let charts = converge::write_charts(&samples, out, &name)?;
    if modes.contains(&RenderMode::SampleSolve) {
        for line in converge::equal_error_report(&samples, RenderMode::SampleSolve) {
            println!("{line}");
        }
    }
    println!(
        "wrote {} and {} charts in {}",
        csv.display(),
        charts.len(),
        out.display()
    );
    Ok(())
}

fn double_slit(out: &Path) -> Result<(), String> {
    use glint::analysis::chart::{write_chart, Chart, Series};
    use glint::analysis::double_slit::{pattern, Setup, Summary, PAPER_SEPARATIONS};
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let setup = Setup::paper();
    println!(
        "lambda = {}, z = {}, b = {}, sigma_g = {} -> sigma_c = {}, sigma_p = {:.4}",
        setup.wavelength,
        setup.distance,
        setup.slit_width,
        setup.sigma_g,
        setup.sigma_c(),
        setup.sigma_p()
    );
    println!(
        "{:>5} {:>10} {:>10} {:>7} {:>7} {:>7} {:>14} {:>15} {:>9} {:>9}",
        "d", "mu pred", "mu meas", "V_coh", "V_A", "V_B", "max|A-B|/maxA", "rms(A-B)/rms(A)", "I_A(0)", "I_B(0)"
    );
    let mut summary = format!("{}\n", Summary::CSV_HEADER);
    for d in PAPER_SEPARATIONS {
        let p = pattern(&setup, d);
        let s = p.summary(&setup);
        println!(
            "{:5.0} {:10.6} {:10.6} {:7.4} {:7.4} {:7.4} {:14.3e} {:15.3e} {:9.6} {:9.6}",
            d,
            s.mu_predicted,
            s.mu_measured,
            s.visibility_coherent,
            s.visibility_a,
            s.visibility_b,
            s.rel_max_diff,
            s.rel_rms_diff,
            s.i_a0,
            s.i_b0
        );
        summary += &s.csv_row();
        summary.push('\n');
        let path = out.join(format!("double_slit_d{d}.csv"));
        std::fs::write(&path, p.csv()).map_err(|e| format!("{}: {e}", path.display()))?;
        let peak = p.i_a.iter().cloned().fold(0.0, f64::max);
        let norm = |v: &[f64]| p.x.iter().zip(v).map(|(x, i)| (*x, i / peak)).collect();
        write_chart(
            &Chart {
                title: format!(
                    "double slit d = {d}λ: max |A − B| = {:.2} % of peak",
                    100.0 * s.rel_max_diff
                ),
                x_label: "screen position x (λ)".into(),
                y_label: "intensity / max I_A".into(),
                log_log: false,
                series: vec![
                    Series {
                        label: "A: plane wave + pixel window".into(),
                        points: norm(&p.i_a),
                    },
                    Series {
                        label: "B: incoherent generalized rays".into(),
                        points: norm(&p.i_b),
                    },
                ],
            },
            &out.join(format!("double_slit_d{d}")),
        )?;
    }
    let path = out.join("summary.csv");
    std::fs::write(&path, summary).map_err(|e| format!("{}: {e}", path.display()))?;
    println!("wrote {}", out.display());
    Ok(())
}
