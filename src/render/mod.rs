//! One render: scene → GPU scene → wavefront passes → film. Used by the CLI, the profiler
//! and the tests alike.

pub mod film_bands;
pub mod gpu_scene;
pub mod merge;
pub mod models;
pub mod output;

use crate::gpu::{Context, GpuError, KernelSet, TimestampPool};
use crate::scene::bvh::BvhLayout;
use crate::scene::{RenderMode, Scene};
use crate::wavefront::{self, StageKernels, WaveBuffers};
use film_bands::FilmBands;
use gpu_scene::{GpuScene, LightTables};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

#[derive(Clone, Debug)]
pub struct RenderOptions {
    /// Passes to render: the sample indices `first_sample .. first_sample + spp`.
    pub spp: u32,
    /// The first sample index. A pixel's sample i depends only on (seed, pixel, i), so renders
    /// of disjoint ranges merge into the render of their union (`glint merge`).
    pub first_sample: u32,
    pub seed: u64,
    pub max_depth: u32,
    /// Overrides the camera resolution.
    pub resolution: Option<(u32, u32)>,
    /// Stop after this much wall time (the film keeps per-pixel sample counts).
    pub time_limit: Option<Duration>,
    /// Upper bound on the wave size (default: `wavefront::DEFAULT_MAX_WAVE`).
    pub wave_size: Option<u32>,
    /// Time every stage dispatch with timestamp queries.
    pub timestamps: bool,
    /// BVH layout built on the CPU and traversed on the GPU (CWBVH by default: see docs/how-it-works.md "BVH").
    pub bvh: BvhLayout,
    /// An ideal linear polarizer in front of the camera: transmission axis in radians from the
    /// image's right axis toward up.
    pub polarizer: Option<f32>,
    /// Accumulate the Stokes vector S0..S3 (luminance-weighted) per pixel.
    pub stokes: bool,
    /// Accumulate the feature AOVs and second moments (film::aov): albedo, normal, depth and the
    /// variance of each pixel's mean. They change no sample of the image.
    pub aov: bool,
    /// Use the general material kernels even where a specialised variant applies (tests).
    pub general_kernels: bool,
    /// The render mode (docs/render-modes.md).
    pub mode: RenderMode,
    /// Track the bundle diffusivity on every path, also where no vertex needs it (tests: the
    /// skipped bookkeeping must change no pixel). Implies the general kernels.
    pub track_all_coherence: bool,
    /// The solve walks every vertex of a path, the Lambertian prefix too (tests: the prefix
    /// product must give the whole walk's image up to f32 rounding).
    pub whole_path_solve: bool,
    /// Manifold NEE through smooth dielectrics toward distant lights (where the scene has both;
    /// glsl/stages/manifold_nee.comp). Off: such paths are left to BSDF sampling.
    pub manifold_nee: bool,
    /// The first path depth (scattering vertices so far) at which Russian roulette may end a
    /// path (default 3; above max_depth it never does: tests compare the two).
    pub rr_start_depth: u32,
    /// Most pixels one film buffer holds (default: the device's storage-buffer limit; tests set
    /// it small to render in several bands).
    pub film_band_pixels: Option<u32>,
    /// Continue an interrupted render from its checkpoint instead of an empty film.
    pub resume: Option<std::sync::Arc<Resume>>,
    /// Fault injection for the watchdog: from this pass on, each wave waits for an event that is
    /// never set, so the GPU never finishes it (`GLINT_FAULT=hang@PASS` in the CLI).
    pub fault_hang_at_pass: Option<u32>,
}

impl RenderOptions {
    /// The settings a pixel's samples depend on, as one line ("glint.options" in the EXR):
    /// renders agree sample for sample exactly when these, the seed and the scene hash agree.
    /// Not in it: the sample range, the wave size, the BVH layout, timestamps, the kernel
    /// variant and the time limits, which change no sample.
    pub fn sample_key(&self, width: u32, height: u32) -> String {
        format!(
            "resolution={width}x{height} mode={} max_depth={} seed={} rr_start_depth={} manifold_nee={} \
             polarizer={} stokes={} track_all_coherence={} whole_path_solve={}",
            self.mode.name(),
            self.max_depth.clamp(1, 64),
            self.seed,
            self.rr_start_depth,
            self.manifold_nee,
            self.polarizer
                .map_or("none".to_string(), |a| format!("{:08x}", a.to_bits())),
            self.stokes,
            self.track_all_coherence,
            self.whole_path_solve
        )
    }

    /// Options from the scene's `[render]` table, with glint's defaults.
    pub fn from_scene(scene: &Scene) -> Self {
        RenderOptions {
            spp: scene.render.spp.unwrap_or(16),
            first_sample: 0,
            seed: scene.render.seed.unwrap_or(0),
            max_depth: scene.render.max_depth.unwrap_or(8),
            resolution: None,
            time_limit: None,
            wave_size: None,
            timestamps: false,
            bvh: BvhLayout::Cwbvh,
            polarizer: None,
            stokes: false,
            aov: false,
            general_kernels: false,
            mode: scene.render.mode.unwrap_or_default(),
            track_all_coherence: false,
            whole_path_solve: false,
            manifold_nee: scene.render.manifold_nee.unwrap_or(true),
            rr_start_depth: crate::render::gpu_scene::RR_START_DEPTH,
            film_band_pixels: None,
            fault_hang_at_pass: None,
            resume: None,
        }
    }
}

/// An interrupted render to continue (`glint render --resume`): a checkpoint's film and how
/// far it got. Waves run in pixel order, and a checkpoint is taken between waves, so the
/// sampled part of the interrupted pass is a prefix of the pixels. The film holds f32 sums, so
/// continuing it repeats the uninterrupted render's additions exactly: the result is the same
/// image bit for bit.
#[derive(Clone, Debug)]
pub struct Resume {
    /// Per pixel: the XYZ sums and the sample count (the film texels).
    pub film: Vec<[f32; 4]>,
    /// Per pixel: the Stokes sums S0..S3 (when the checkpoint has them).
    pub stokes: Option<Vec<[f32; 4]>>,
    /// Per pixel: the AOV sums (when the checkpoint has them).
    pub aov: Option<Vec<crate::film::aov::AovTexel>>,
    /// Complete passes of the checkpoint.
    pub passes: u32,
    /// Pixels of the next pass already sampled.
    pub pixels_done: u32,
    /// The checkpoint's scene content hash: the scene must still hash the same.
    pub scene_hash: u64,
    /// Render time the checkpoint had spent.
    pub elapsed: Duration,
}

/// Progress reported after each wave.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub waves_done: u64,
    pub waves_total: u64,
    pub passes_done: u32,
    pub elapsed: Duration,
}

/// A finished (or interrupted) render.
#[derive(Clone, Debug)]
pub struct RenderResult {
    pub width: u32,
    pub height: u32,
    /// Mean XYZ per pixel (row-major, top row first).
    pub xyz: Vec<[f32; 3]>,
    /// The film's per-pixel XYZ sums (what `xyz` divides by `samples`), kept for exact merges.
    pub xyz_sum: Vec<[f32; 3]>,
    /// Samples accumulated per pixel.
    pub samples: Vec<u32>,
    /// Mean luminance-weighted Stokes vector S0..S3 per pixel (with `RenderOptions::stokes`).
    pub stokes: Option<Vec<[f32; 4]>>,
    /// The Stokes film's per-pixel sums.
    pub stokes_sum: Option<Vec<[f32; 4]>>,
    /// The AOV sums per pixel (with `RenderOptions::aov`; film::aov).
    pub aov_sum: Option<Vec<crate::film::aov::AovTexel>>,
    /// The first sample index rendered; complete passes cover `first_sample .. first_sample +
    /// passes` (an interrupted pass adds one more sample to some pixels: see `samples`).
    pub first_sample: u32,
    /// GpuScene::content_hash of the rendered scene.
    pub scene_hash: u64,
    /// RenderOptions::sample_key of the render.
    pub sample_key: String,
    /// Complete passes over the image.
    pub passes: u32,
    pub elapsed: Duration,
    pub wave_size: u32,
    pub max_depth: u32,
    pub seed: u64,
    pub device: String,
    /// Queue sizes per bounce summed over waves: rays in, hits, shadow rays, solve, rays out.
    pub queue_stats: Vec<[u64; 5]>,
    /// GPU milliseconds per "stage@bounce" label, summed over waves (with `timestamps`).
    pub stage_ms: BTreeMap<String, f64>,
    pub dropped_samples: u32,
    pub interrupted: bool,
    pub bvh_build_time: Duration,
    pub memory_by_stage: Vec<(&'static str, u64)>,
    pub scene_memory: u64,
    /// Wall time of each complete pass over the image (one sample per pixel), in order; empty
    /// in checkpoint and snapshot images.
    pub pass_seconds: Vec<f64>,
}

impl RenderResult {
    pub fn total_samples(&self) -> u64 {
        self.samples.iter().map(|&s| s as u64).sum()
    }
    /// Rays traced: camera and bounce rays plus shadow rays.
    pub fn total_rays(&self) -> u64 {
        self.queue_stats.iter().map(|b| b[0] + b[2]).sum()
    }
    /// The feature AOV layers (with `RenderOptions::aov`).
    pub fn aovs(&self) -> Option<crate::film::aov::Aovs> {
        let sums = self.aov_sum.as_ref()?;
        Some(crate::film::aov::Aovs::from_sums(&self.xyz_sum, &self.samples, sums))
    }
    /// Linear sRGB per pixel (docs/PHYSICS.md §2.3).
    pub fn linear_srgb(&self) -> Vec<[f32; 3]> {
        self.xyz
            .iter()
            .map(|&x| crate::spectral::xyz_to_linear_srgb(x))
            .collect()
    }
}

/// What the render loop sees of the outside: a stop flag (Ctrl-C), progress, checkpoints.
pub struct Hooks<'a> {
    pub stop: Option<&'a AtomicBool>,
    pub progress: Option<&'a mut dyn FnMut(Progress)>,
    /// Called with the image so far every `checkpoint_every` (for crash-safe long renders).
    pub checkpoint: Option<(&'a mut dyn FnMut(&RenderResult), Duration)>,
    /// Progressive snapshots (convergence runs): the image after selected complete passes.
    pub snapshots: Option<PassSnapshots<'a>>,
    /// Called, before the render returns the error, with the last image read back when the GPU
    /// fails (the watchdog fired or the device was lost). With it set, the render reads the
    /// image back after its first pass and then at least every `RESCUE_EVERY`, so at most
    /// that much work is lost.
    pub rescue: Option<&'a mut dyn FnMut(&RenderResult)>,
}

/// Longest render time between two rescue readbacks (`Hooks::rescue`).
pub const RESCUE_EVERY: Duration = Duration::from_secs(30);

/// Reads the image back after every complete pass count for which `after` holds and hands it to
/// `take`. The readback and `take` are not counted in the render's `elapsed` nor against its
/// time limit, so the snapshots' times are those of an uninterrupted render.
pub struct PassSnapshots<'a> {
    pub after: &'a dyn Fn(u32) -> bool,
    pub take: &'a mut dyn FnMut(&RenderResult),
}

impl Default for Hooks<'_> {
    fn default() -> Self {
        Hooks {
            stop: None,
            progress: None,
            checkpoint: None,
            snapshots: None,
            rescue: None,
        }
    }
}

const MIB: f64 = (1u64 << 20) as f64;

/// Renders `scene` on `ctx`.
pub fn render(
    ctx: &Context,
    scene: &Scene,
    opts: &RenderOptions,
    mut hooks: Hooks<'_>,
) -> Result<RenderResult, GpuError> {
    let (width, height) = opts.resolution.unwrap_or((scene.camera.width, scene.camera.height));
    if width == 0 || height == 0 {
        return Err(GpuError(format!("resolution {width}x{height} must be positive")));
    }
    let pixels = width
        .checked_mul(height)
        .ok_or_else(|| GpuError(format!("resolution {width}x{height}: more than 2^32 pixels")))?;
    let max_depth = opts.max_depth.clamp(1, 64);
    let wave_size = wavefront::choose_wave_size(ctx, pixels, max_depth, opts.wave_size);
    let models = models::plan(scene, opts);
    let lights: LightTables = gpu_scene::light_tables(scene, models.manifold_nee, opts.mode);
    let seed32 = (opts.seed ^ (opts.seed >> 32)) as u32;
    let mut globals = gpu_scene::globals(scene, &lights, width, height, max_depth, seed32, wave_size);
    globals.rr_start_depth = opts.rr_start_depth;
    if let Some(angle) = opts.polarizer {
        globals.film_flags |= crate::layout::FILM_POLARIZER;
        globals.polarizer_angle = angle;
    }
    if opts.stokes {
        globals.film_flags |= crate::layout::FILM_STOKES;
    }
    if opts.aov {
        globals.film_flags |= crate::layout::FILM_AOV;
    }
    globals.film_stride = crate::layout::film_stride(globals.film_flags);
    let film_flags = globals.film_flags;
    globals.mode = opts.mode.gpu();
    if models.coherence_solve || (opts.track_all_coherence && opts.mode == RenderMode::SampleSolve) {
        globals.coherence_flags |= crate::layout::COHERENCE_SOLVE;
    }
    if opts.track_all_coherence {
        globals.coherence_flags |= crate::layout::COHERENCE_TRACK_ALL;
    }
    if opts.whole_path_solve {
        globals.coherence_flags |= crate::layout::SOLVE_WHOLE_PATH;
    }
    let gscene = GpuScene::upload(ctx, scene, globals, &lights, opts.bvh)?;
    film_bands::check_memory(ctx, pixels, film_flags, &format!("resolution {width}x{height}"))?;
    let films = FilmBands::new(
        ctx,
        pixels,
        film_flags,
        opts.film_band_pixels,
        &format!("resolution {width}x{height}"),
    )?;
    let wb = WaveBuffers::new(ctx, wave_size, max_depth).map_err(|e| {
        GpuError(format!(
            "wave buffers for {wave_size} paths of depth {max_depth} (--wave-size, --max-depth): {e}"
        ))
    })?;
    if let Some(r) = &opts.resume {
        if r.film.len() != pixels as usize
            || (opts.stokes && r.stokes.as_ref().is_none_or(|s| s.len() != pixels as usize))
            || (opts.aov && r.aov.as_ref().is_none_or(|s| s.len() != pixels as usize))
        {
            let with = |stokes: bool, aov: bool| {
                format!(
                    "{}{}",
                    if stokes { " with Stokes" } else { "" },
                    if aov { " with AOVs" } else { "" }
                )
            };
            return Err(GpuError(format!(
                "the checkpoint holds {} pixels{}, this render {width}x{height}{} (`--fresh` starts over)",
                r.film.len(),
                with(r.stokes.is_some(), r.aov.is_some()),
                with(opts.stokes, opts.aov)
            )));
        }
        if r.scene_hash != gscene.content_hash {
            return Err(GpuError(format!(
                "the checkpoint is of another scene (content hash {:016x}, this scene {:016x}); `--fresh` starts over",
                r.scene_hash, gscene.content_hash
            )));
        }
        films.upload(
            ctx,
            &film_bands::FilmSums {
                xyz: r.film.clone(),
                stokes: r.stokes.clone().filter(|_| opts.stokes),
                aov: r.aov.clone().filter(|_| opts.aov),
            },
        )?;
    }
    let mut ks = KernelSet::with_sets(ctx, films.bands.len() as u32)?;
    let kernels = StageKernels::new(
        &mut ks,
        wavefront::StageChoice {
            bvh: opts.bvh,
            spec: models.specialization,
            manifold: lights.caster_count > 0 || lights.mirror_count > 0,
        },
    )?;
    let mut sets = Vec::with_capacity(films.bands.len());
    for band in &films.bands {
        let mut binds = gscene.bindings();
        binds.extend(wb.bindings());
        binds.push((crate::layout::B::Film, &band.film));
        sets.push(ks.bind(&binds)?);
    }
    let mut ts = if opts.timestamps {
        Some(TimestampPool::new(ctx, 10 * (max_depth + 2))?)
    } else {
        None
    };

    let waves_per_pass: u64 = films.bands.iter().map(|b| b.len.div_ceil(wave_size) as u64).sum();
    let waves_total = waves_per_pass * opts.spp as u64;
    let end_sample = opts.first_sample.checked_add(opts.spp).ok_or_else(|| {
        GpuError(format!(
            "samples {}..{} pass 2^32",
            opts.first_sample,
            opts.first_sample as u64 + opts.spp as u64
        ))
    })?;
    let start = Instant::now();
    let mut last_checkpoint = Instant::now();
    let mut stage_ms: BTreeMap<String, f64> = BTreeMap::new();
    let (resumed_passes, resumed_pixels, resumed_time) = opts
        .resume
        .as_ref()
        .map_or((0, 0, Duration::ZERO), |r| (r.passes, r.pixels_done, r.elapsed));
    if resumed_passes >= opts.spp {
        return Err(GpuError(format!(
            "the checkpoint already holds {resumed_passes} complete passes of the {} asked for",
            opts.spp
        )));
    }
    let mut waves_done = waves_per_pass * resumed_passes as u64;
    let mut passes = resumed_passes;
    let mut interrupted = false;
    // Time spent in progressive snapshots, left out of `elapsed`.
    let mut snapshot_time = Duration::ZERO;
    let snapshot = Snapshot {
        ctx,
        films: &films,
        wb: &wb,
        gscene: &gscene,
        width,
        height,
        seed: opts.seed,
        first_sample: opts.first_sample,
        sample_key: opts.sample_key(width, height),
    };
    let commands = ctx.command_buffer()?;
    let cb = commands.cb;
    let mut pass_seconds = Vec::new();
    let fault_event = match opts.fault_hang_at_pass {
        Some(_) => Some(
            unsafe { ctx.device.create_event(&Default::default(), None) }
                .map_err(|e| GpuError(format!("create event: {e}")))?,
        ),
        None => None,
    };
    // The last image read back, handed to `hooks.rescue` if the GPU fails.
    let mut last_good: Option<RenderResult> = None;
    let mut last_rescue = Instant::now();
    let memory = format!(
        "film {:.1} MiB in {} band(s), wave buffers {:.1} MiB, scene {:.1} MiB",
        (pixels as u64 * film_bands::texel_bytes(film_flags)) as f64 / MIB,
        films.bands.len(),
        wb.memory_by_stage().iter().map(|(_, b)| *b).sum::<u64>() as f64 / MIB,
        gscene.memory() as f64 / MIB
    );
    'passes: for sample_index in opts.first_sample + resumed_passes..end_sample {
        let pass_start = Instant::now();
        let mut offset = if sample_index == opts.first_sample + resumed_passes {
            resumed_pixels
        } else {
            0
        };
        while offset < pixels {
            let band_index = films.index_of(offset);
            let band = &films.bands[band_index];
            let count = wave_size.min(band.start + band.len - offset);
            unsafe {
                ctx.device
                    .reset_command_buffer(cb, Default::default())
                    .map_err(|e| GpuError(format!("reset command buffer: {e}")))?;
                ctx.device
                    .begin_command_buffer(cb, &Default::default())
                    .map_err(|e| GpuError(format!("begin command buffer: {e}")))?;
            }
            if let Some(t) = ts.as_mut() {
                t.cmd_reset(cb);
            }
            let pass = sample_index - opts.first_sample;
            if let Some(event) = fault_event.filter(|_| opts.fault_hang_at_pass.is_some_and(|p| pass >= p)) {
                // Injected fault: wait for an event nobody sets, so this submission never ends.
                unsafe {
                    ctx.device.cmd_wait_events(
                        cb,
                        &[event],
                        ash::vk::PipelineStageFlags::HOST,
                        ash::vk::PipelineStageFlags::COMPUTE_SHADER,
                        &[],
                        &[],
                        &[],
                    )
                };
            }
            wavefront::record_wave(
                ctx,
                &ks,
                &kernels,
                &wb,
                sets[band_index],
                cb,
                wavefront::Wave {
                    offset,
                    count,
                    sample_index,
                    film_base: band.start,
                },
                ts.as_mut(),
            );
            unsafe { ctx.device.end_command_buffer(cb) }.map_err(|e| GpuError(format!("end command buffer: {e}")))?;
            if let Err(e) = ctx.submit_and_wait(cb) {
                let saved = match (hooks.rescue.as_mut(), last_good.as_ref()) {
                    (Some(rescue), Some(last)) => {
                        rescue(last);
                        format!("; the image of the first {} pass(es) was kept", last.passes)
                    }
                    _ => String::new(),
                };
                return Err(GpuError(format!(
                    "{e}, in pass {} of {} (the wave of {count} paths from pixel {offset}; {memory}){saved}",
                    sample_index - opts.first_sample + 1,
                    opts.spp
                )));
            }
            if let Some(t) = ts.as_ref() {
                for (label, ms) in t.results()? {
                    *stage_ms.entry(label).or_default() += ms;
                }
            }
            offset += count;
            waves_done += 1;
            let elapsed = start.elapsed().saturating_sub(snapshot_time);
            if let Some(p) = hooks.progress.as_mut() {
                p(Progress {
                    waves_done,
                    waves_total,
                    passes_done: passes,
                    elapsed,
                });
            }
            let stop = hooks.stop.is_some_and(|s| s.load(Ordering::SeqCst));
            let over = opts.time_limit.is_some_and(|t| elapsed >= t);
            if stop || over {
                interrupted = stop;
                if offset >= pixels {
                    passes += 1;
                }
                break 'passes;
            }
            if let Some((f, every)) = hooks.checkpoint.as_mut() {
                if last_checkpoint.elapsed() >= *every {
                    let partial = snapshot.read(passes, elapsed + resumed_time, &stage_ms, true)?;
                    f(&partial);
                    last_checkpoint = Instant::now();
                    last_rescue = last_checkpoint;
                    if hooks.rescue.is_some() {
                        last_good = Some(partial);
                    }
                }
            }
            let first_pass_done = offset >= pixels && passes == 0;
            if hooks.rescue.is_some()
                && (last_rescue.elapsed() >= RESCUE_EVERY || (first_pass_done && last_good.is_none()))
            {
                let done = passes + u32::from(offset >= pixels);
                last_good = Some(snapshot.read(done, elapsed + resumed_time, &stage_ms, true)?);
                last_rescue = Instant::now();
            }
        }
        passes += 1;
        pass_seconds.push(pass_start.elapsed().as_secs_f64());
        if let Some(snap) = hooks.snapshots.as_mut() {
            if (snap.after)(passes) {
                let t0 = Instant::now();
                let elapsed = start.elapsed().saturating_sub(snapshot_time);
                (snap.take)(&snapshot.read(passes, elapsed, &stage_ms, false)?);
                snapshot_time += t0.elapsed();
            }
        }
    }
    drop(commands);
    let elapsed = start.elapsed().saturating_sub(snapshot_time) + resumed_time;
    let mut result = snapshot.read(passes, elapsed, &stage_ms, interrupted)?;
    result.pass_seconds = pass_seconds;
    for set in sets {
        ks.unbind(set);
    }
    Ok(result)
}

/// What a readback of the film needs: the buffers and the render's fixed parameters.
struct Snapshot<'a> {
    ctx: &'a Context,
    films: &'a FilmBands,
    wb: &'a WaveBuffers,
    gscene: &'a GpuScene,
    width: u32,
    height: u32,
    seed: u64,
    first_sample: u32,
    sample_key: String,
}

impl Snapshot<'_> {
    /// Reads the film and the statistics back into a `RenderResult`.
    fn read(
        &self,
        passes: u32,
        elapsed: Duration,
        stage_ms: &BTreeMap<String, f64>,
        interrupted: bool,
    ) -> Result<RenderResult, GpuError> {
        let Snapshot {
            ctx,
            films,
            wb,
            gscene,
            width,
            height,
            seed,
            first_sample,
            ref sample_key,
        } = *self;
        let (wave_size, max_depth) = (wb.wave_size, wb.max_depth);
        let sums = films.read(ctx)?;
        let (raw, film_stokes) = (sums.xyz, sums.stokes);
        let xyz = raw
            .iter()
            .map(|p| {
                if p[3] > 0.0 {
                    [p[0] / p[3], p[1] / p[3], p[2] / p[3]]
                } else {
                    [0.0; 3]
                }
            })
            .collect();
        let samples: Vec<u32> = raw.iter().map(|p| p[3] as u32).collect();
        let stokes = film_stokes.as_ref().map(|st| {
            st.iter()
                .zip(&raw)
                .map(|(s, p)| if p[3] > 0.0 { s.map(|c| c / p[3]) } else { [0.0; 4] })
                .collect()
        });
        let xyz_sum = raw.iter().map(|p| [p[0], p[1], p[2]]).collect();
        Ok(RenderResult {
            width,
            height,
            xyz,
            xyz_sum,
            samples,
            stokes,
            stokes_sum: film_stokes,
            aov_sum: sums.aov,
            first_sample,
            scene_hash: gscene.content_hash,
            sample_key: sample_key.clone(),
            passes,
            elapsed,
            wave_size,
            max_depth,
            seed,
            device: ctx.info.name.clone(),
            queue_stats: wb.read_stats(ctx)?,
            stage_ms: stage_ms.clone(),
            dropped_samples: wb.read_dropped(ctx)?,
            pass_seconds: Vec::new(),
            interrupted,
            bvh_build_time: gscene.bvh_build_time,
            memory_by_stage: wb.memory_by_stage(),
            scene_memory: gscene.memory(),
        })
    }
}
