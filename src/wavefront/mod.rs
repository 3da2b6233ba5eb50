//! The wavefront: per-stage queue buffers for one wave of path slots, and the recording of
//! one wave's dispatches (generate → per bounce {intersect, sample BSDF, NEE, manifold NEE, solve} →
//! accumulate). Later stages run with indirect dispatch on GPU-written counts, so the host
//! never reads a queue size inside a frame (pbrt-v4's wavefront design).

use crate::gpu::{vk, Buffer, Context, GpuError, Kernel, KernelSet, TimestampPool};
use crate::layout::{self, StagePush, B};

/// Bytes of queue and path state per slot, excluding the path-vertex buffer.
const SLOT_BYTES: u64 =
    2 * (2 * 16 + 4) + (16 + 3 * 4) + (3 * 16 + 16) + (2 * 16 + 16) + 3 * 16 + 3 * 16 + 2 * 16 + 2 * 16;
/// Bytes of path-vertex record per slot and depth (VERTEX_FIELDS vec4 fields).
const VERTEX_BYTES: u64 = layout::VERTEX_FIELDS as u64 * 16;
/// Default upper bound on the wave size.
pub const DEFAULT_MAX_WAVE: u32 = 1 << 18;

/// The stage kernels, by the names build.rs gives them.
pub const STAGES: [&str; 7] = [
    "stages_generate",
    "stages_intersect",
    "stages_sample_bsdf",
    "stages_nee",
    "stages_solve",
    "stages_accumulate",
    "stages_queue_args",
];
/// The manifold NEE stage, built only for scenes that use it (render::models).
pub const MANIFOLD_STAGE: &str = "stages_manifold_nee";

/// Chooses the wave size: at most `pixels`, `requested` (if any) and what a quarter of the
/// device heap and the largest single storage buffer allow.
pub fn choose_wave_size(ctx: &Context, pixels: u32, max_depth: u32, requested: Option<u32>) -> u32 {
    let per_slot = SLOT_BYTES + VERTEX_BYTES * max_depth.max(1) as u64;
    let by_heap = (ctx.info.heap_bytes / 4 / per_slot).max(1024);
    let by_range = (ctx.info.max_storage_buffer_range / (VERTEX_BYTES * max_depth.max(1) as u64)).max(1024);
    let cap = requested.unwrap_or(DEFAULT_MAX_WAVE) as u64;
    let limit = (layout::GRID_ROW as u64) * 2 * layout::WORKGROUP_SIZE as u64;
    by_heap.min(by_range).min(cap).min(pixels as u64).min(limit).max(1) as u32
}

/// The queue, path-state and path-vertex buffers of one wave.
pub struct WaveBuffers {
    pub wave_size: u32,
    pub max_depth: u32,
    pub counters: Buffer,
    pub dispatch_args: Buffer,
    pub stats: Buffer,
    pub ray_data: Buffer,
    pub ray_slot: Buffer,
    pub hit_data: Buffer,
    pub hit_ray: Buffer,
    pub shadow_data: Buffer,
    pub solve_data: Buffer,
    pub path_state: Buffer,
    pub path_scalars: Buffer,
    pub path_contribution: Buffer,
    pub path_vertices: Buffer,
}

impl WaveBuffers {
    pub fn new(ctx: &Context, wave_size: u32, max_depth: u32) -> Result<Self, GpuError> {
        let w = wave_size as u64;
        let d = max_depth.max(1) as u64;
        let b = |name: &str, bytes: u64| Buffer::storage(ctx, name, bytes);
        let wb = WaveBuffers {
            wave_size,
            max_depth,
            counters: b("queue_counters", layout::COUNTER_SLOTS as u64 * 4)?,
            dispatch_args: b("dispatch_args", layout::QUEUE_COUNT as u64 * 16)?,
            stats: b(
                "queue_stats",
                (max_depth as u64 + 1) * layout::STATS_PER_BOUNCE as u64 * 4,
            )?,
            ray_data: b("ray_data", 2 * 2 * w * 16)?,
            ray_slot: b("ray_slot", 2 * w * 4)?,
            hit_data: b("hit_data", w * 16)?,
            // The hit queue's ray indices, then the manifold queue's slots and path factors.
            hit_ray: b("hit_ray", 3 * w * 4)?,
            shadow_data: b("shadow_data", 4 * w * 16)?,
            solve_data: b("solve_data", 3 * 3 * w * 16)?,
            path_state: b("path_state", w * 16)?,
            path_scalars: b("path_scalars", w * 16)?,
            path_contribution: b("path_contribution", 6 * w * 16)?,
            path_vertices: b("path_vertices", VERTEX_BYTES * d * w)?,
        };
        // gpu-allocator does not zero memory (docs/PLATFORM.md): clear everything once.
        ctx.run(|cb| {
            for buf in wb.all() {
                buf.cmd_fill(ctx, cb, 0);
            }
        })?;
        Ok(wb)
    }

    fn all(&self) -> [&Buffer; 13] {
        [
            &self.counters,
            &self.dispatch_args,
            &self.stats,
            &self.ray_data,
            &self.ray_slot,
            &self.hit_data,
            &self.hit_ray,
            &self.shadow_data,
            &self.solve_data,
            &self.path_state,
            &self.path_scalars,
            &self.path_contribution,
            &self.path_vertices,
        ]
    }

    /// Bindings of these buffers for `KernelSet::bind`.
    pub fn bindings(&self) -> Vec<(B, &Buffer)> {
        vec![
            (B::QueueCounters, &self.counters),
            (B::DispatchArgs, &self.dispatch_args),
            (B::QueueStats, &self.stats),
            (B::RayData, &self.ray_data),
            (B::RaySlot, &self.ray_slot),
            (B::HitData, &self.hit_data),
            (B::HitRay, &self.hit_ray),
            (B::ShadowData, &self.shadow_data),
            (B::SolveData, &self.solve_data),
            (B::PathState, &self.path_state),
            (B::PathScalars, &self.path_scalars),
            (B::PathContribution, &self.path_contribution),
            (B::PathVertices, &self.path_vertices),
        ]
    }

    /// Bytes per stage group, for the profiler's memory table.
    pub fn memory_by_stage(&self) -> Vec<(&'static str, u64)> {
        vec![
            ("ray queue", self.ray_data.size + self.ray_slot.size),
            ("hit queue", self.hit_data.size + self.hit_ray.size),
            ("shadow queue", self.shadow_data.size),
            ("solve queue", self.solve_data.size),
            (
                "path state",
                self.path_state.size + self.path_scalars.size + self.path_contribution.size,
            ),
            ("path vertices", self.path_vertices.size),
            (
                "counters",
                self.counters.size + self.dispatch_args.size + self.stats.size,
            ),
        ]
    }

    /// Queue sizes per bounce summed over all waves so far: [bounce][rays in, hits, shadow, solve, rays out].
    pub fn read_stats(&self, ctx: &Context) -> Result<Vec<[u64; 5]>, GpuError> {
        let n = (self.max_depth as usize + 1) * layout::STATS_PER_BOUNCE as usize;
        let v: Vec<u32> = self.stats.read_as(ctx, n)?;
        Ok(v.chunks(5)
            .map(|c| [c[0] as u64, c[1] as u64, c[2] as u64, c[3] as u64, c[4] as u64])
            .collect())
    }

    /// Samples dropped by accumulate for being non-finite.
    pub fn read_dropped(&self, ctx: &Context) -> Result<u32, GpuError> {
        let v: Vec<u32> = self.counters.read_as(ctx, layout::COUNTER_SLOTS as usize)?;
        Ok(v[layout::COUNTER_DROPPED as usize])
    }
}

/// The pipelines of the stage kernels.
#[derive(Clone, Copy)]
pub struct StageKernels {
    pub generate: Kernel,
    pub intersect: Kernel,
    pub sample_bsdf: Kernel,
    pub nee: Kernel,
    pub solve: Kernel,
    pub accumulate: Kernel,
    pub queue_args: Kernel,
    /// Manifold NEE (dispatched after NEE), when the scene has casters and distant lights.
    pub manifold: Option<Kernel>,
}

/// The sample and solve kernels for `spec`: the Lambertian-only kinds have a build-time
/// variant (src/layout.rs glsl_header), every other set specializes the general kernels.
pub fn material_kernels(spec: crate::gpu::Specialization) -> (&'static str, &'static str) {
    if spec.material_kinds == 1 << crate::layout::MATERIAL_LAMBERTIAN {
        ("stages_sample_bsdf_lambertian", "stages_solve_lambertian")
    } else {
        (STAGES[2], STAGES[4])
    }
}

impl StageKernels {
    /// The stage pipelines: the traversal kernels in the variant of the BVH layout, and the
    /// sample and solve kernels with specialization `spec` (render::models chooses it: the
    /// scene's material kinds and features).
    pub fn new(
        ks: &mut KernelSet,
        bvh: crate::scene::bvh::BvhLayout,
        spec: crate::gpu::Specialization,
        manifold: bool,
    ) -> Result<Self, GpuError> {
        let variant = |name: &str| match bvh {
            crate::scene::bvh::BvhLayout::Cwbvh => name.to_string(),
            crate::scene::bvh::BvhLayout::Bvh2 => format!("{name}_bvh2"),
        };
        let (sample, solve) = material_kernels(spec);
        let names = [
            STAGES[0].to_string(),
            variant(STAGES[1]),
            sample.to_string(),
            variant(STAGES[3]),
            solve.to_string(),
            STAGES[5].to_string(),
            STAGES[6].to_string(),
            variant(MANIFOLD_STAGE),
        ];
        // Only the sample and solve kernels branch on material kinds.
        let keys: Vec<crate::gpu::KernelKey> = names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.as_str(), (i == 2 || i == 4).then_some(spec)))
            .collect();
        let k = ks.get_all(&keys[..names.len() - 1 + manifold as usize])?;
        Ok(StageKernels {
            generate: k[0],
            intersect: k[1],
            sample_bsdf: k[2],
            nee: k[3],
            solve: k[4],
            accumulate: k[5],
            queue_args: k[6],
            manifold: k.get(7).copied(),
        })
    }
}

/// Stage names used as timestamp labels: "stage@bounce".
pub const STAGE_LABELS: [&str; STAGE_COUNT] = [
    "generate",
    "intersect",
    "sample_bsdf",
    "nee",
    "manifold_nee",
    "solve",
    "accumulate",
];
pub const STAGE_COUNT: usize = 7;

/// One wave of a pass: `count` slots starting at pixel `offset`, all inside the film band that
/// starts at pixel `film_base`.
#[derive(Clone, Copy, Debug)]
pub struct Wave {
    pub offset: u32,
    pub count: u32,
    pub sample_index: u32,
    pub film_base: u32,
}

/// Records one wave. With `timestamps`, every stage dispatch is timed ("stage@bounce").
#[allow(clippy::too_many_arguments)]
pub fn record_wave(
    ctx: &Context,
    ks: &KernelSet,
    k: &StageKernels,
    wb: &WaveBuffers,
    set: vk::DescriptorSet,
    cb: vk::CommandBuffer,
    wave: Wave,
    mut timestamps: Option<&mut TimestampPool>,
) {
    let count = wave.count;
    let mut push = StagePush {
        wave_offset: wave.offset,
        wave_count: count,
        sample_index: wave.sample_index,
        film_base: wave.film_base,
        ..Default::default()
    };
    let args = |q: u32| q as u64 * 16;
    let timed = |ts: &mut Option<&mut TimestampPool>, label: String, f: &mut dyn FnMut()| {
        let id = ts.as_mut().and_then(|t| t.cmd_begin(cb, &label));
        f();
        if let Some(t) = ts.as_mut() {
            t.cmd_end(cb, id);
        }
    };
    // Counters start at zero for every wave.
    wb.counters
        .cmd_fill_range(ctx, cb, 0, layout::QUEUE_COUNT as u64 * 4, 0);
    ctx.barrier(cb);
    timed(&mut timestamps, "generate@0".into(), &mut || {
        ks.cmd_dispatch(cb, k.generate, set, &push, count)
    });
    ctx.barrier(cb);
    for bounce in 0..=wb.max_depth {
        let parity = bounce & 1;
        push.bounce = bounce;
        push.parity = parity;
        push.record_stats = 0;
        let ray_in = if parity == 0 {
            layout::QUEUE_RAY0
        } else {
            layout::QUEUE_RAY1
        };
        let stages: [Option<(&str, Kernel, u32)>; 5] = [
            Some(("intersect", k.intersect, ray_in)),
            Some(("sample_bsdf", k.sample_bsdf, layout::QUEUE_HIT)),
            Some(("nee", k.nee, layout::QUEUE_SHADOW)),
            k.manifold.map(|m| ("manifold_nee", m, layout::QUEUE_MANIFOLD)),
            Some(("solve", k.solve, layout::QUEUE_SOLVE)),
        ];
        for (name, kernel, queue) in stages.into_iter().flatten() {
            ks.cmd_dispatch(cb, k.queue_args, set, &push, 1);
            ctx.barrier(cb);
            timed(&mut timestamps, format!("{name}@{bounce}"), &mut || {
                ks.cmd_dispatch_indirect(cb, kernel, set, &push, &wb.dispatch_args, args(queue))
            });
            ctx.barrier(cb);
        }
        // Record this bounce's queue sizes, then clear the consumed queues.
        push.record_stats = 1;
        ks.cmd_dispatch(cb, k.queue_args, set, &push, 1);
        ctx.barrier(cb);
        for q in [
            ray_in,
            layout::QUEUE_HIT,
            layout::QUEUE_SHADOW,
            layout::QUEUE_SOLVE,
            layout::QUEUE_MANIFOLD,
        ] {
            wb.counters.cmd_fill_range(ctx, cb, q as u64 * 4, 4, 0);
        }
        ctx.barrier(cb);
    }
    push.record_stats = 0;
    timed(&mut timestamps, format!("accumulate@{}", wb.max_depth), &mut || {
        ks.cmd_dispatch(cb, k.accumulate, set, &push, count)
    });
    ctx.barrier(cb);
}
