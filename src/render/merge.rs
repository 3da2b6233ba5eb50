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
//! A merged EXR is itself a part: its `glint.sample_ranges` list is what it covers, so more
//! samples can be added to a finished render later (render a new range, merge the two).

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
    /// The sample ranges the film holds, each up to the last sample any pixel has: one range
    /// for a render, the merged ranges for a merge.
    pub ranges: Vec<(u64, u64)>,
    /// Complete passes (`glint.spp`).
    pub passes: u64,
    pub meta: Vec<(String, String)>,
    /// The film's per-pixel XYZ sums, sample counts and Stokes sums.
    pub sums: [Vec<f32>; 3],
    pub counts: Vec<f32>,
    pub stokes_sums: Option<[Vec<f32>; 4]>,
    /// The AOV sums (film::aov), when the render kept them.
    pub aov_sums: Option<Vec<crate::film::aov::AovTexel>>,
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
    let passes = number("glint.spp")?;
    let listed = parse_ranges(&get("glint.sample_ranges")?).ok_or_else(|| {
        format!(
            "{}: metadata `glint.sample_ranges` is not a list START..END,…",
            path.display()
        )
    })?;
    // A render lists its complete passes; a merge lists what each of its parts reaches.
    let ranges = if listed == [(first, end)] {
        vec![(first, end + u64::from(partial))]
    } else {
        listed
    };
    get("glint.scene_hash")?;
    get("glint.options")?;
    let (width, height, mut channels) = read_exr_channels(path)?;
    let aov_sums = crate::film::aov::sums_from_channels(&channels, width * height);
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
        ranges,
        passes,
        meta,
        sums,
        counts,
        stokes_sums,
        aov_sums,
    })
}

/// `"0..3,5..8"` → `[(0, 3), (5, 8)]`: ascending, non-empty ranges; `None` otherwise.
fn parse_ranges(text: &str) -> Option<Vec<(u64, u64)>> {
    let ranges: Vec<(u64, u64)> = text
        .split(',')
        .map(|r| {
            let (a, b) = r.trim().split_once("..")?;
            Some((a.parse().ok()?, b.parse().ok()?))
        })
        .collect::<Option<_>>()?;
    let ordered = ranges.iter().all(|(a, b)| a < b) && ranges.windows(2).all(|w| w[0].1 <= w[1].0);
    ordered.then_some(ranges)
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
    /// The parts without AOV sums, when others have them (the merge then has no AOVs).
    pub without_aovs: Vec<PathBuf>,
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
    // Every range of every part, in order; neighbours may touch but not overlap.
    let mut ranges: Vec<(u64, u64, usize)> = parts
        .iter()
        .enumerate()
        .flat_map(|(i, p)| p.ranges.iter().map(move |&(a, b)| (a, b, i)))
        .collect();
    ranges.sort();
    let mut gaps = Vec::new();
    for w in ranges.windows(2) {
        let ((a0, a1, ai), (b0, b1, bi)) = (w[0], w[1]);
        if a1 > b0 {
            let (a, b) = (&parts[ai], &parts[bi]);
            let what = |p: &Part, r0: u64, r1: u64| {
                if p.partial && p.ranges.len() == 1 {
                    format!("samples {}..{}, plus an interrupted pass", p.first, p.end)
                } else {
                    format!("samples {r0}..{r1}")
                }
            };
            return Err(format!(
                "{} ({}) and {} ({}) overlap",
                a.path.display(),
                what(a, a0, a1),
                b.path.display(),
                what(b, b0, b1)
            ));
        }
        if a1 < b0 {
            gaps.push((a1, b0));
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
    let aov = parts.iter().all(|p| p.aov_sums.is_some());
    let mut aov_sums = vec![[[0f64; 4]; 3]; if aov { n } else { 0 }];
    for p in &parts {
        for i in 0..n {
            for c in 0..3 {
                sums[i][c] += p.sums[c][i] as f64;
            }
            counts[i] += p.counts[i] as f64;
        }
        if let (true, Some(a)) = (aov, &p.aov_sums) {
            for (m, t) in aov_sums.iter_mut().zip(a) {
                for (ms, ts) in m.iter_mut().zip(t) {
                    for (x, &y) in ms.iter_mut().zip(ts) {
                        *x += y as f64;
                    }
                }
            }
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
    let passes: u64 = parts.iter().map(|p| p.passes).sum();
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
        aov_sum: aov.then(|| aov_sums.iter().map(|t| t.map(|s| s.map(|v| v as f32))).collect()),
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
        ranges: ranges.iter().map(|&(a, b, _)| (a, b)).collect(),
        gaps,
        end: parts.iter().map(|p| p.end).max().unwrap_or(0),
        scene: first.get("glint.scene").to_string(),
        without_aovs: if parts.iter().any(|p| p.aov_sums.is_some()) {
            parts
                .iter()
                .filter(|p| p.aov_sums.is_none())
                .map(|p| p.path.clone())
                .collect()
        } else {
            Vec::new()
        },
    })
}

#[cfg(test)]
mod tests {
    use super::parse_ranges;

    #[test]
    fn sample_range_lists_parse_in_order_or_not_at_all() {
        assert_eq!(parse_ranges("0..3"), Some(vec![(0, 3)]));
        assert_eq!(parse_ranges("0..3,5..8"), Some(vec![(0, 3), (5, 8)]));
        assert_eq!(parse_ranges("0..3, 3..8"), Some(vec![(0, 3), (3, 8)]));
        for bad in ["", "3", "0..3,2..4", "5..8,0..3", "4..4", "a..b", "0..3,", "-1..2"] {
            assert_eq!(parse_ranges(bad), None, "{bad:?}");
        }
    }
}
