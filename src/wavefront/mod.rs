//! The wavefront: per-stage queue buffers for one wave of path slots, and the recording of
//! one wave's dispatches (generate → per bounce {intersect, sample BSDF, NEE, manifold NEE, solve} →
//! accumulate). Later stages run with indirect dispatch on GPU-written counts, so the host
//! never reads a queue size inside a frame (pbrt-v4's wavefront design).

use crate::gpu::{vk, Buffer, Context, GpuError, Kernel, KernelSet, TimestampPool};
use crate::layout::{self, StagePush, B};

/// Bytes of one slot's share of an SoA buffer (per depth for the path-vertex record).
fn soa_slot_bytes(b: &layout::SoaBuffer) -> u64 {
    let stride = layout::BINDINGS
        .iter()
        .find(|x| x.name == b.binding)
        .map_or(0, |x| x.stride as u64);
    b.slot_bytes(stride)
}

/// Bytes of queue and path state per slot, excluding the path-vertex buffer.
fn slot_bytes() -> u64 {
    layout::SOA_BUFFERS
        .iter()
        .filter(|b| !b.per_depth)
        .map(soa_slot_bytes)
        .sum()
}

/// Default upper bound on the wave size.
pub const DEFAULT_MAX_WAVE: u32 = 1 << 18;

/// When a stage runs in a wave, and on which queue its threads are launched.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Launch {
    /// Once per wave before the first bounce, one thread per slot.
    First,
    /// Every bounce, by indirect dispatch on the size of one queue.
    Bounce(Queue),
    /// Once per wave after the last bounce, one thread per slot.
    Last,
}

/// The queue a per-bounce stage reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Queue {
    /// The ray queue half this bounce reads (QUEUE_RAY0 on even bounces, QUEUE_RAY1 on odd).
    RaysIn,
    /// A fixed queue (`layout::QUEUE_*`).
    Fixed(u32),
}

impl Queue {
    fn index(self, bounce: u32) -> u32 {
        match self {
            Queue::RaysIn if bounce & 1 == 0 => layout::QUEUE_RAY0,
            Queue::RaysIn => layout::QUEUE_RAY1,
            Queue::Fixed(q) => q,
        }
    }
}

/// One stage of the wavefront.
#[derive(Clone, Copy, Debug)]
pub struct Stage {
    /// Timestamp label ("label@bounce") and profiler column.
    pub label: &'static str,
    /// The kernel, by the name build.rs gives it; its variants follow `layout::KERNEL_AXES`.
    pub kernel: &'static str,
    pub launch: Launch,
    /// Its pipeline is specialized to the scene's material kinds, features and traits.
    pub specialized: bool,
    /// Recorded only when the scene has manifold NEE casters (render::models).
    pub manifold_only: bool,
}

/// The wavefront's stages in the order they run (per bounce: intersect, sample BSDF, NEE,
/// manifold NEE, solve). Recording, kernel lookup, `glint info` and the profiler read this table.
pub const STAGES: [Stage; 7] = [
    Stage {
        label: "generate",
        kernel: "stages_generate",
        launch: Launch::First,
        specialized: false,
        manifold_only: false,
    },
    Stage {
        label: "intersect",
        kernel: "stages_intersect",
        launch: Launch::Bounce(Queue::RaysIn),
        specialized: false,
        manifold_only: false,
    },
    Stage {
        label: "sample_bsdf",
        kernel: "stages_sample_bsdf",
        launch: Launch::Bounce(Queue::Fixed(layout::QUEUE_HIT)),
        specialized: true,
        manifold_only: false,
    },
    Stage {
        label: "nee",
        kernel: "stages_nee",
        launch: Launch::Bounce(Queue::Fixed(layout::QUEUE_SHADOW)),
        specialized: false,
        manifold_only: false,
    },
    Stage {
        label: "manifold_nee",
        kernel: "stages_manifold_nee",
        launch: Launch::Bounce(Queue::Fixed(layout::QUEUE_MANIFOLD)),
        // The grating chains' code folds away where the scene has no grating.
        specialized: true,
        manifold_only: true,
    },
    Stage {
        label: "solve",
        kernel: "stages_solve",
        launch: Launch::Bounce(Queue::Fixed(layout::QUEUE_SOLVE)),
        specialized: true,
        manifold_only: false,
    },
    Stage {
        label: "accumulate",
        kernel: "stages_accumulate",
        launch: Launch::Last,
        specialized: false,
        manifold_only: false,
    },
];
pub const STAGE_COUNT: usize = STAGES.len();
/// Writes the indirect dispatch arguments of every queue (and, on request, a bounce's queue
/// statistics) before each per-bounce stage.
pub const QUEUE_ARGS_KERNEL: &str = "stages_queue_args";

/// The index in [`STAGES`] of the stage labelled `label`.
pub fn stage_index(label: &str) -> Option<usize> {
    STAGES.iter().position(|s| s.label == label)
}

/// What selects the stage kernels of one render: the BVH layout the traversals read, the
/// specialization of the material stages, and whether manifold NEE runs.
#[derive(Clone, Copy, Debug)]
pub struct StageChoice {
    pub bvh: crate::scene::bvh::BvhLayout,
    pub spec: crate::gpu::Specialization,
    pub manifold: bool,
}

impl StageChoice {
    /// The value this render takes on a kernel variant axis (layout::KERNEL_AXES): the BVH
    /// layout, and Lambertian-only material code when the scene has no other kind (a build-time
    /// variant: src/layout.rs glsl_header); every other set specializes the general kernels.
    fn axis_value(&self, axis: &layout::VariantAxis) -> &'static str {
        match axis.name {
            "bvh" => match self.bvh {
                crate::scene::bvh::BvhLayout::Cwbvh => "",
                crate::scene::bvh::BvhLayout::Bvh2 => "bvh2",
            },
            "materials" if self.spec.material_kinds == 1 << layout::MATERIAL_LAMBERTIAN => "lambertian",
            _ => "",
        }
    }

    /// The kernel (variant) name of each stage this render records, `None` for a stage it skips.
    pub fn kernel_names(&self) -> [Option<String>; STAGE_COUNT] {
        STAGES.map(|st| {
            (!st.manifold_only || self.manifold).then(|| layout::variant_name(st.kernel, |a| self.axis_value(a)))
        })
    }
}

/// The pipelines of one render's stages ([`STAGES`] order; `None`: not recorded) and of the
/// queue-arguments kernel.
#[derive(Clone, Copy)]
pub struct StageKernels {
    pub stages: [Option<Kernel>; STAGE_COUNT],
    pub queue_args: Kernel,
}

impl StageKernels {
    pub fn new(ks: &mut KernelSet, choice: StageChoice) -> Result<Self, GpuError> {
        let names = choice.kernel_names();
        let mut keys: Vec<crate::gpu::KernelKey> = Vec::new();
        for (st, name) in STAGES.iter().zip(&names) {
            if let Some(n) = name {
                keys.push((n.as_str(), st.specialized.then_some(choice.spec)));
            }
        }
        keys.push((QUEUE_ARGS_KERNEL, None));
        let mut got = ks.get_all(&keys)?.into_iter();
        let stages = names.map(|n| n.and_then(|_| got.next()));
        let queue_args = got.next().expect("the queue-arguments kernel");
        Ok(StageKernels { stages, queue_args })
    }
}

/// Chooses the wave size: at most `pixels`, `requested` (if any) and what a quarter of the
/// device heap and the largest single storage buffer allow.
pub fn choose_wave_size(ctx: &Context, pixels: u32, max_depth: u32, requested: Option<u32>) -> u32 {
    let vertex_bytes = soa_slot_bytes(&layout::PATH_VERTICES);
    let per_slot = slot_bytes() + vertex_bytes * max_depth.max(1) as u64;
    let by_heap = (ctx.info.heap_bytes / 4 / per_slot).max(1024);
    let by_range = (ctx.info.max_storage_buffer_range / (vertex_bytes * max_depth.max(1) as u64)).max(1024);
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
        let soa = |sb: &layout::SoaBuffer| {
            let depths = if sb.per_depth { d } else { 1 };
            b(sb.binding, soa_slot_bytes(sb) * depths * w)
        };
        let wb = WaveBuffers {
            wave_size,
            max_depth,
            counters: b("queue_counters", layout::COUNTER_SLOTS as u64 * 4)?,
            dispatch_args: b("dispatch_args", layout::QUEUE_COUNT as u64 * 16)?,
            stats: b(
                "queue_stats",
                (max_depth as u64 + 1) * layout::STATS_PER_BOUNCE as u64 * 4,
            )?,
            ray_data: soa(&layout::RAY_DATA)?,
            ray_slot: soa(&layout::RAY_SLOT)?,
            hit_data: soa(&layout::HIT_DATA)?,
            hit_ray: soa(&layout::HIT_RAY)?,
            shadow_data: soa(&layout::SHADOW_DATA)?,
            solve_data: soa(&layout::SOLVE_DATA)?,
            path_state: soa(&layout::PATH_STATE)?,
            path_scalars: soa(&layout::PATH_SCALARS)?,
            path_contribution: soa(&layout::PATH_CONTRIBUTION)?,
            path_vertices: soa(&layout::PATH_VERTICES)?,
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
    let recorded = || {
        STAGES
            .iter()
            .zip(k.stages)
            .filter_map(|(st, kernel)| kernel.map(|kn| (st, kn)))
    };
    for (st, kernel) in recorded().filter(|(st, _)| st.launch == Launch::First) {
        timed(&mut timestamps, format!("{}@0", st.label), &mut || {
            ks.cmd_dispatch(cb, kernel, set, &push, count)
        });
        ctx.barrier(cb);
    }
    for bounce in 0..=wb.max_depth {
        push.bounce = bounce;
        push.parity = bounce & 1;
        push.record_stats = 0;
        for (st, kernel) in recorded() {
            let Launch::Bounce(queue) = st.launch else { continue };
            ks.cmd_dispatch(cb, k.queue_args, set, &push, 1);
            ctx.barrier(cb);
            timed(&mut timestamps, format!("{}@{bounce}", st.label), &mut || {
                ks.cmd_dispatch_indirect(cb, kernel, set, &push, &wb.dispatch_args, args(queue.index(bounce)))
            });
            ctx.barrier(cb);
        }
        // Record this bounce's queue sizes, then clear the consumed queues (every bounce
        // stage's, recorded or not).
        push.record_stats = 1;
        ks.cmd_dispatch(cb, k.queue_args, set, &push, 1);
        ctx.barrier(cb);
        for st in &STAGES {
            if let Launch::Bounce(queue) = st.launch {
                wb.counters
                    .cmd_fill_range(ctx, cb, queue.index(bounce) as u64 * 4, 4, 0);
            }
        }
        ctx.barrier(cb);
    }
    push.record_stats = 0;
    for (st, kernel) in recorded().filter(|(st, _)| st.launch == Launch::Last) {
        timed(&mut timestamps, format!("{}@{}", st.label, wb.max_depth), &mut || {
            ks.cmd_dispatch(cb, kernel, set, &push, count)
        });
        ctx.barrier(cb);
    }
}

#[cfg(test)]
mod tests {
    /// Ray queue 2 × (2 vec4 + uint), hit 16 + 3 × 4, shadow 4 vec4, solve 3 × 3 vec4, path state,
    /// scalars and 8 contribution sections; 6 vec4 per path vertex.
    #[test]
    fn slot_bytes_follow_the_soa_table() {
        assert_eq!(super::slot_bytes(), 72 + 28 + 64 + 144 + 16 + 16 + 128);
        assert_eq!(super::soa_slot_bytes(&crate::layout::PATH_VERTICES), 96);
    }
}
