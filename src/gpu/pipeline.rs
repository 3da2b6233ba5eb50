//! Compute pipelines for the kernels compiled by build.rs, all sharing one descriptor-set
//! layout (every binding of `layout::BINDINGS`) and one push-constant block (`StagePush`).

use super::buffer::Buffer;
use super::context::{Context, Context_, GpuError};
use crate::layout::{
    StagePush, BINDINGS, GRID_ROW, SPEC_ALL, SPEC_DEFAULT_FEATURES, SPEC_ID_FEATURES, SPEC_ID_MATERIAL_KINDS,
    SPEC_ID_OPERATION, SPEC_ID_TRAITS, SPEC_OPERATION_ANY,
};
use ash::vk;
use std::collections::HashMap;
use std::io::Cursor;
use std::sync::{Arc, Mutex};

/// One compute pipeline.
#[derive(Clone, Copy, Debug)]
pub struct Kernel {
    pub pipeline: vk::Pipeline,
}

/// The values of a kernel's specialization constants (src/layout.rs SPEC_*): the material kinds
/// and features whose code its pipeline carries; the driver removes the rest when it creates
/// the pipeline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Specialization {
    /// Bit `1 << MATERIAL_*` per material kind.
    pub material_kinds: u32,
    /// `SPEC_FEATURE_*` bits.
    pub features: u32,
    /// The union of the materials' `TRAIT_*` bits.
    pub traits: u32,
    /// A test kernel's operation, or `SPEC_OPERATION_ANY`.
    pub operation: u32,
}

impl Specialization {
    /// A stage kernel's specialization to these kinds, features and traits.
    pub fn stage(material_kinds: u32, features: u32, traits: u32) -> Self {
        Specialization {
            material_kinds,
            features,
            traits,
            operation: SPEC_OPERATION_ANY,
        }
    }

    /// A test kernel (glsl/tests) that runs only `operation`; every other constant as unspecialized.
    pub fn operation(operation: u32) -> Self {
        Specialization {
            operation,
            ..Self::stage(SPEC_ALL, SPEC_DEFAULT_FEATURES, SPEC_ALL)
        }
    }
}

/// A pipeline: a kernel's name and, if any, its specialization.
pub type KernelKey<'a> = (&'a str, Option<Specialization>);

/// The descriptor-set and pipeline layouts and every pipeline created so far, by kernel name:
/// one per `Context`, shared by its `KernelSet`s and destroyed with the context.
pub struct KernelStore {
    set_layout: vk::DescriptorSetLayout,
    pipeline_layout: vk::PipelineLayout,
    pipelines: HashMap<(String, Option<Specialization>), Kernel>,
}

impl KernelStore {
    pub(crate) fn new(device: &ash::Device) -> Result<Self, GpuError> {
        let bindings: Vec<vk::DescriptorSetLayoutBinding> = (0..BINDINGS.len() as u32)
            .map(|i| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(i)
                    .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                    .descriptor_count(1)
                    .stage_flags(vk::ShaderStageFlags::COMPUTE)
            })
            .collect();
        let set_layout = unsafe {
            device.create_descriptor_set_layout(&vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings), None)
        }
        .ctx("create descriptor set layout")?;
        let ranges = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::COMPUTE)
            .offset(0)
            .size(std::mem::size_of::<StagePush>() as u32)];
        let layouts = [set_layout];
        let pipeline_layout = unsafe {
            device.create_pipeline_layout(
                &vk::PipelineLayoutCreateInfo::default()
                    .set_layouts(&layouts)
                    .push_constant_ranges(&ranges),
                None,
            )
        }
        .ctx("create pipeline layout")?;
        Ok(KernelStore {
            set_layout,
            pipeline_layout,
            pipelines: HashMap::new(),
        })
    }

    /// The pipeline of kernel `name` (see `kernels::KERNELS`), created on first use.
    fn get(&mut self, device: &ash::Device, name: &str) -> Result<Kernel, GpuError> {
        let key = (name.to_string(), None);
        if let Some(k) = self.pipelines.get(&key) {
            return Ok(*k);
        }
        // One kernel: created on this thread (get_all spawns one per kernel).
        let k = create_pipeline(device, self.pipeline_layout, (name, None))?;
        self.pipelines.insert(key, k);
        Ok(k)
    }

    /// The pipelines of `names`, creating the missing ones concurrently, one thread each: a
    /// software driver (lavapipe) compiles a pipeline on the calling thread, so a cold start
    /// with a large sample and solve kernel takes the longest one's time instead of the sum.
    fn get_all(&mut self, device: &ash::Device, keys: &[KernelKey]) -> Result<Vec<Kernel>, GpuError> {
        let owned = |(n, s): &KernelKey| (n.to_string(), *s);
        let mut missing: Vec<KernelKey> = keys
            .iter()
            .copied()
            .filter(|k| !self.pipelines.contains_key(&owned(k)))
            .collect();
        missing.sort_unstable();
        missing.dedup();
        let layout = self.pipeline_layout;
        let created: Vec<(KernelKey, Result<Kernel, GpuError>)> = std::thread::scope(|scope| {
            let jobs: Vec<_> = missing
                .iter()
                .map(|&key| (key, scope.spawn(move || create_pipeline(device, layout, key))))
                .collect();
            jobs.into_iter()
                .map(|(key, job)| {
                    let r = job.join().unwrap_or_else(|_| {
                        Err(GpuError(format!(
                            "create pipeline {}: the compile thread panicked",
                            key.0
                        )))
                    });
                    (key, r)
                })
                .collect()
        });
        let mut first_error = None;
        for (key, r) in created {
            match r {
                Ok(k) => {
                    self.pipelines.insert(owned(&key), k);
                }
                Err(e) => {
                    first_error.get_or_insert(e);
                }
            }
        }
        if let Some(e) = first_error {
            return Err(e);
        }
        Ok(keys.iter().map(|k| self.pipelines[&owned(k)]).collect())
    }

    /// Destroys every pipeline and the layouts (the owning context is being dropped).
    pub(crate) fn destroy(&mut self, device: &ash::Device) {
        unsafe {
            for k in self.pipelines.values() {
                device.destroy_pipeline(k.pipeline, None);
            }
            self.pipelines.clear();
            device.destroy_pipeline_layout(self.pipeline_layout, None);
            device.destroy_descriptor_set_layout(self.set_layout, None);
        }
        self.pipeline_layout = vk::PipelineLayout::null();
        self.set_layout = vk::DescriptorSetLayout::null();
    }
}

/// Creates the compute pipeline of kernel `name` with `layout` and specialization `spec`
/// (`GLINT_KERNEL_TIMES` prints the creation time of each).
fn create_pipeline(
    device: &ash::Device,
    layout: vk::PipelineLayout,
    (name, spec): KernelKey,
) -> Result<Kernel, GpuError> {
    let bytes = crate::kernels::spirv(name).ok_or_else(|| GpuError(format!("no kernel named {name}")))?;
    let code =
        ash::util::read_spv(&mut Cursor::new(bytes)).map_err(|e| GpuError(format!("{name}: bad SPIR-V: {e}")))?;
    let module = unsafe { device.create_shader_module(&vk::ShaderModuleCreateInfo::default().code(&code), None) }
        .ctx(&format!("create shader module {name}"))?;
    let entry = c"main";
    let values = spec.map_or([0; 4], |s| [s.material_kinds, s.features, s.traits, s.operation]);
    let map = [
        vk::SpecializationMapEntry::default()
            .constant_id(SPEC_ID_MATERIAL_KINDS)
            .offset(0)
            .size(4),
        vk::SpecializationMapEntry::default()
            .constant_id(SPEC_ID_FEATURES)
            .offset(4)
            .size(4),
        vk::SpecializationMapEntry::default()
            .constant_id(SPEC_ID_TRAITS)
            .offset(8)
            .size(4),
        vk::SpecializationMapEntry::default()
            .constant_id(SPEC_ID_OPERATION)
            .offset(12)
            .size(4),
    ];
    let data: Vec<u8> = values.iter().flat_map(|v| v.to_ne_bytes()).collect();
    let spec_info = vk::SpecializationInfo::default().map_entries(&map).data(&data);
    let mut stage = vk::PipelineShaderStageCreateInfo::default()
        .stage(vk::ShaderStageFlags::COMPUTE)
        .module(module)
        .name(entry);
    if spec.is_some() {
        stage = stage.specialization_info(&spec_info);
    }
    let info = [vk::ComputePipelineCreateInfo::default().stage(stage).layout(layout)];
    let t0 = std::time::Instant::now();
    let result = unsafe { device.create_compute_pipelines(vk::PipelineCache::null(), &info, None) };
    if std::env::var_os("GLINT_KERNEL_TIMES").is_some() {
        let label = match spec {
            Some(s) if s.operation != SPEC_OPERATION_ANY => format!("{name}[operation={}]", s.operation),
            Some(s) => format!(
                "{name}[kinds={:#x},features={:#x},traits={:#x}]",
                s.material_kinds, s.features, s.traits
            ),
            None => name.to_string(),
        };
        eprintln!("glint: pipeline {label}: {:.2} s", t0.elapsed().as_secs_f64());
    }
    unsafe { device.destroy_shader_module(module, None) };
    let pipeline = result.map_err(|(_, e)| GpuError(format!("create pipeline {name}: {e}")))?[0];
    Ok(Kernel { pipeline })
}

/// One user's view of the context's kernels: the shared layouts and pipelines, plus its own
/// descriptor pool.
pub struct KernelSet {
    pub set_layout: vk::DescriptorSetLayout,
    pub pipeline_layout: vk::PipelineLayout,
    pool: vk::DescriptorPool,
    store: Arc<Mutex<KernelStore>>,
    device: ash::Device,
    /// Bound to bindings a caller leaves empty, so every descriptor is valid.
    dummy: Buffer,
    hung: Arc<std::sync::atomic::AtomicBool>,
}

impl KernelSet {
    /// A kernel set whose pool holds up to 16 descriptor sets.
    pub fn new(ctx: &Context) -> Result<Self, GpuError> {
        Self::with_sets(ctx, 16)
    }

    /// A kernel set whose pool holds up to `max_sets` descriptor sets (one per film band).
    pub fn with_sets(ctx: &Context, max_sets: u32) -> Result<Self, GpuError> {
        let max_sets = max_sets.max(1);
        let (set_layout, pipeline_layout) = {
            let s = ctx
                .kernels
                .lock()
                .map_err(|_| GpuError("kernel store lock poisoned".into()))?;
            (s.set_layout, s.pipeline_layout)
        };
        let sizes = [vk::DescriptorPoolSize::default()
            .ty(vk::DescriptorType::STORAGE_BUFFER)
            .descriptor_count(BINDINGS.len() as u32 * max_sets)];
        let pool = unsafe {
            ctx.device.create_descriptor_pool(
                &vk::DescriptorPoolCreateInfo::default()
                    .max_sets(max_sets)
                    .pool_sizes(&sizes)
                    .flags(vk::DescriptorPoolCreateFlags::FREE_DESCRIPTOR_SET),
                None,
            )
        }
        .ctx("create descriptor pool")?;
        let dummy = Buffer::storage(ctx, "unused binding", 256)?;
        ctx.run(|cb| dummy.cmd_fill(ctx, cb, 0))?;
        Ok(KernelSet {
            set_layout,
            pipeline_layout,
            pool,
            store: ctx.kernels.clone(),
            device: ctx.device.clone(),
            dummy,
            hung: ctx.hung.clone(),
        })
    }

    /// The pipeline of kernel `name` (see `kernels::KERNELS`), created on first use in this
    /// context and reused by every later `KernelSet` of it.
    pub fn get(&mut self, name: &str) -> Result<Kernel, GpuError> {
        let mut s = self
            .store
            .lock()
            .map_err(|_| GpuError("kernel store lock poisoned".into()))?;
        s.get(&self.device, name)
    }

    /// The pipelines of `keys`, in order; the missing ones are compiled concurrently.
    pub fn get_all(&mut self, keys: &[KernelKey]) -> Result<Vec<Kernel>, GpuError> {
        let mut s = self
            .store
            .lock()
            .map_err(|_| GpuError("kernel store lock poisoned".into()))?;
        s.get_all(&self.device, keys)
    }

    /// Allocates a descriptor set with `buffers` at their bindings (the rest get a dummy).
    pub fn bind(&self, buffers: &[(crate::layout::B, &Buffer)]) -> Result<vk::DescriptorSet, GpuError> {
        let layouts = [self.set_layout];
        let set = unsafe {
            self.device.allocate_descriptor_sets(
                &vk::DescriptorSetAllocateInfo::default()
                    .descriptor_pool(self.pool)
                    .set_layouts(&layouts),
            )
        }
        .ctx("allocate descriptor set")?[0];
        let infos: Vec<[vk::DescriptorBufferInfo; 1]> = (0..BINDINGS.len())
            .map(|i| {
                let b = buffers
                    .iter()
                    .find(|(id, _)| *id as usize == i)
                    .map(|(_, b)| *b)
                    .unwrap_or(&self.dummy);
                [vk::DescriptorBufferInfo {
                    buffer: b.handle,
                    offset: 0,
                    range: vk::WHOLE_SIZE,
                }]
            })
            .collect();
        let writes: Vec<vk::WriteDescriptorSet> = infos
            .iter()
            .enumerate()
            .map(|(i, info)| {
                vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(i as u32)
                    .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                    .buffer_info(info)
            })
            .collect();
        unsafe { self.device.update_descriptor_sets(&writes, &[]) };
        Ok(set)
    }

    /// Frees a descriptor set from `bind`.
    pub fn unbind(&self, set: vk::DescriptorSet) {
        if self.hung.load(std::sync::atomic::Ordering::SeqCst) {
            return;
        }
        unsafe {
            let _ = self.device.free_descriptor_sets(self.pool, &[set]);
        }
    }

    /// Records: bind `kernel` with `set`, push `push`.
    pub fn cmd_prepare(&self, cb: vk::CommandBuffer, kernel: Kernel, set: vk::DescriptorSet, push: &StagePush) {
        unsafe {
            self.device
                .cmd_bind_pipeline(cb, vk::PipelineBindPoint::COMPUTE, kernel.pipeline);
            self.device.cmd_bind_descriptor_sets(
                cb,
                vk::PipelineBindPoint::COMPUTE,
                self.pipeline_layout,
                0,
                &[set],
                &[],
            );
            let bytes =
                std::slice::from_raw_parts(push as *const StagePush as *const u8, std::mem::size_of::<StagePush>());
            self.device
                .cmd_push_constants(cb, self.pipeline_layout, vk::ShaderStageFlags::COMPUTE, 0, bytes);
        }
    }

    /// Records a dispatch of `invocations` threads in workgroups of `WORKGROUP_SIZE`, laid out
    /// as a 2D grid of rows of `GRID_ROW` groups (past 65,535 groups per dimension).
    pub fn cmd_dispatch(
        &self,
        cb: vk::CommandBuffer,
        kernel: Kernel,
        set: vk::DescriptorSet,
        push: &StagePush,
        invocations: u32,
    ) {
        self.cmd_prepare(cb, kernel, set, push);
        let groups = invocations.div_ceil(crate::layout::WORKGROUP_SIZE).max(1);
        let (x, y) = if groups <= GRID_ROW {
            (groups, 1)
        } else {
            (GRID_ROW, groups.div_ceil(GRID_ROW))
        };
        unsafe { self.device.cmd_dispatch(cb, x, y, 1) };
    }

    /// Records an indirect dispatch reading `VkDispatchIndirectCommand` at `offset` of `args`.
    pub fn cmd_dispatch_indirect(
        &self,
        cb: vk::CommandBuffer,
        kernel: Kernel,
        set: vk::DescriptorSet,
        push: &StagePush,
        args: &Buffer,
        offset: u64,
    ) {
        self.cmd_prepare(cb, kernel, set, push);
        unsafe { self.device.cmd_dispatch_indirect(cb, args.handle, offset) };
    }
}

impl Drop for KernelSet {
    fn drop(&mut self) {
        if self.hung.load(std::sync::atomic::Ordering::SeqCst) {
            return;
        }
        // The pipelines and layouts belong to the context's KernelStore.
        unsafe { self.device.destroy_descriptor_pool(self.pool, None) };
    }
}
