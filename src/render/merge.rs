//! `glint merge`: renders of disjoint sample ranges of one scene and one set of settings,
//! combined into the render of their union.
//!
//! A pixel's sample i depends only on (seed, pixel, i) (glsl/stages/generate.comp), so the
//! union's image is the sum of the parts' film sums over the sum of their sample counts. The
//! parts' `xyz_sum` / `stokes_sum` layers are added in f64, in the order of their ranges, and
//! rounded to f32 once; a single render adds its samples to an f32 film one at a time, so the
//! merged sums equal a single render's to within its own f32 rounding (a few ulps), not bit for
//! bit. Checked before anything is merged: the same resolution, scene content hash
//! (`glint.scene_hash`) and sample-affecting settings (`glint.options`); ranges that do not
//! overlap (also not through an interrupted pass's extra samples); and no gaps unless allowed.

use super::RenderResult;
use crate::film::{read_exr_channels, read_exr_metadata};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// One partial render read back from its EXR.
pub struct Part {
    pub path: PathBuf,
    pub width: usize,
    pub height: usize,
    /// Complete passes cover `first..end`.
    pub first: u64,
    pub end: u64,
    /// An interrupted pass added sample `end` to some pixels.
    pub partial: bool,
    pub meta: Vec<(String, String)>,
    /// The film's per-pixel XYZ sums, sample counts and Stokes sums.
    pub sums: [Vec<f32>; 3],
    pub counts: Vec<f32>,
    pub stokes_sums: Option<[Vec<f32>; 4]>,
}

impl Part {
    /// A metadata value ("" when absent).
    pub fn get(&self, key: &str) -> &str {
        self.meta.iter().find(|(k, _)| k == key).map_or("", |(_, v)| v.as_str())
    }
}

/// Reads `path`, which must be a glint render with sample ranges and film sums.
pub fn read_part(path: &Path) -> Result<Part, String> {
    let meta = read_exr_metadata(path)?;
    let get = |key: &str| {
        meta.iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.clone())
            .ok_or_else(|| {
                format!(
                    "{}: no `{key}` metadata: not a glint render that can be merged (glint writes it since sample ranges exist)",
                    path.display()
                )
            })
    };
    let number = |key: &str| -> Result<u64, String> {
        get(key)?
            .parse()
            .map_err(|_| format!("{}: metadata `{key}` is not a number", path.display()))
    };
    let (first, end) = (number("glint.samples_first")?, number("glint.samples_end")?);
    if end < first {
        return Err(format!("{}: sample range {first}..{end} is reversed", path.display()));
    }
    let partial = get("glint.partial_pass")? == "true";
    get("glint.scene_hash")?;
    get("glint.options")?;
    let (width, height, mut channels) = read_exr_channels(path)?;
    let mut take = |name: &str| -> Result<Vec<f32>, String> {
        let i = channels.iter().position(|(n, _)| n == name).ok_or_else(|| {
            format!(
                "{}: no `{name}` channel: not a glint render that can be merged",
                path.display()
            )
        })?;
        Ok(channels.swap_remove(i).1)
    };
    let sums = [take("xyz_sum.X")?, take("xyz_sum.Y")?, take("xyz_sum.Z")?];
    let counts = take("samples.count")?;
    let stokes_sums = match take("stokes_sum.S0") {
        Ok(s0) => Some([
            s0,
            take("stokes_sum.S1")?,
            take("stokes_sum.S2")?,
            take("stokes_sum.S3")?,
        ]),
        Err(_) => None,
    };
    if let Some((i, n)) = counts
        .iter()
        .enumerate()
        .find(|(_, n)| !(n.is_finite() && **n >= 0.0 && n.fract() == 0.0))
    {
        return Err(format!("{}: pixel {i} has sample count {n}", path.display()));
    }
    Ok(Part {
        path: path.to_path_buf(),
        width,
        height,
        first,
        end,
        partial,
        meta,
        sums,
        counts,
        stokes_sums,
    })
}

/// The merged render and the metadata it adds (the list of sample ranges), from `parts`. Gaps
/// between the ranges are an error unless `allow_gaps`; `gaps` lists them either way.
pub struct Merged {
    pub result: RenderResult,
    pub ranges: Vec<(u64, u64)>,
    pub gaps: Vec<(u64, u64)>,
    /// End of the last part's complete passes ("glint.samples_end" of the merge).
    pub end: u64,
    pub scene: String,
}

pub fn merge(mut parts: Vec<Part>, allow_gaps: bool) -> Result<Merged, String> {
    if parts.is_empty() {
        return Err("nothing to merge".into());
    }
    parts.sort_by_key(|p| (p.first, p.end));
    let first = &parts[0];
    for p in &parts[1..] {
        if (p.width, p.height) != (first.width, first.height) {
            return Err(format!(
                "{} is {}x{}, {} is {}x{}",
                p.path.display(),
                p.width,
                p.height,
                first.path.display(),
                first.width,
                first.height
            ));
        }
        for key in ["glint.scene_hash", "glint.options"] {
            if p.get(key) != first.get(key) {
                return Err(format!(
                    "{} and {} differ in `{key}`: {:?} vs {:?} (other scene or settings)",
                    first.path.display(),
                    p.path.display(),
                    first.get(key),
                    p.get(key)
                ));
            }
        }
    }
    let mut gaps = Vec::new();
    for w in parts.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        // An interrupted pass of `a` holds sample `a.end` in some pixels.
        let a_reach = a.end + u64::from(a.partial);
        if a_reach > b.first {
            return Err(format!(
                "{} (samples {}..{}{}) and {} (samples {}..{}) overlap",
                a.path.display(),
                a.first,
                a.end,
                if a.partial { ", plus an interrupted pass" } else { "" },
                b.path.display(),
                b.first,
                b.end
            ));
        }
        if a.end < b.first && !(a.partial && a.end + 1 == b.first) {
            gaps.push((a_reach, b.first));
        }
    }
    if !gaps.is_empty() && !allow_gaps {
        let list: Vec<String> = gaps.iter().map(|(a, b)| format!("{a}..{b}")).collect();
        return Err(format!(
            "the sample ranges leave gaps: {} (render them, or pass --allow-gaps)",
            list.join(", ")
        ));
    }
    let n = first.width * first.height;
    let mut sums = vec![[0f64; 3]; n];
    let mut counts = vec![0f64; n];
    let stokes = parts.iter().all(|p| p.stokes_sums.is_some());
    let mut stokes_sums = vec![[0f64; 4]; if stokes { n } else { 0 }];
    for p in &parts {
        for i in 0..n {
            for c in 0..3 {
                sums[i][c] += p.sums[c][i] as f64;
            }
            counts[i] += p.counts[i] as f64;
        }
        if let (true, Some(st)) = (stokes, &p.stokes_sums) {
            for i in 0..n {
                for c in 0..4 {
                    stokes_sums[i][c] += st[c][i] as f64;
                }
            }
        }
    }
    let mean = |s: f64, n: f64| if n > 0.0 { (s / n) as f32 } else { 0.0 };
    let elapsed: f64 = parts
        .iter()
        .map(|p| p.get("glint.time_s").parse::<f64>().unwrap_or(0.0))
        .sum();
    let dropped: u64 = parts
        .iter()
        .map(|p| p.get("glint.dropped_samples").parse::<u64>().unwrap_or(0))
        .sum();
    let passes: u64 = parts.iter().map(|p| p.end - p.first).sum();
    let result = RenderResult {
        width: first.width as u32,
        height: first.height as u32,
        xyz: sums.iter().zip(&counts).map(|(s, &k)| s.map(|v| mean(v, k))).collect(),
        xyz_sum: sums.iter().map(|s| s.map(|v| v as f32)).collect(),
        samples: counts.iter().map(|&k| k as u32).collect(),
        stokes: stokes.then(|| {
            stokes_sums
                .iter()
                .zip(&counts)
                .map(|(s, &k)| s.map(|v| mean(v, k)))
                .collect()
        }),
        stokes_sum: stokes.then(|| stokes_sums.iter().map(|s| s.map(|v| v as f32)).collect()),
        first_sample: first.first as u32,
        scene_hash: u64::from_str_radix(first.get("glint.scene_hash"), 16).unwrap_or(0),
        sample_key: first.get("glint.options").to_string(),
        passes: passes.min(u32::MAX as u64) as u32,
        elapsed: Duration::from_secs_f64(elapsed.max(0.0)),
        wave_size: 0,
        max_depth: first.get("glint.max_depth").parse().unwrap_or(0),
        seed: first.get("glint.seed").parse().unwrap_or(0),
        device: format!("merged from {} renders", parts.len()),
        queue_stats: Vec::new(),
        stage_ms: Default::default(),
        dropped_samples: dropped.min(u32::MAX as u64) as u32,
        interrupted: parts.iter().any(|p| p.partial),
        bvh_build_time: Duration::ZERO,
        memory_by_stage: Vec::new(),
        scene_memory: 0,
        pass_seconds: Vec::new(),
    };
    Ok(Merged {
        result,
        ranges: parts.iter().map(|p| (p.first, p.end + u64::from(p.partial))).collect(),
        gaps,
        end: parts.last().map_or(0, |p| p.end),
        scene: first.get("glint.scene").to_string(),
    })
}
