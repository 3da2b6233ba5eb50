//! Running one GLSL test kernel (glsl/tests/*.comp) on a buffer of inputs.
use glint::gpu::{Buffer, Context, KernelSet, Specialization};
use glint::layout::{StagePush, B};

/// Runs test kernel `name` on `threads` threads with `input` bound to `aux_input` and the
/// `extra` bindings (materials, spectra, …); returns the first `outputs` vec4s of `aux_output`.
pub fn run_kernel<T: bytemuck::Pod>(
    ctx: &Context,
    ks: &mut KernelSet,
    name: &str,
    extra: &[(B, &Buffer)],
    input: &[T],
    threads: usize,
    outputs: usize,
) -> Vec<[f32; 4]> {
    run_kernel_operation(ctx, ks, name, None, extra, input, threads, outputs)
}

/// The one operation all of `ops` name, if they agree: a test kernel specialized to it
/// compiles only that operation's code (src/layout.rs SPEC_ID_OPERATION).
pub fn common_operation(ops: impl IntoIterator<Item = u32>) -> Option<u32> {
    let mut ops = ops.into_iter();
    let first = ops.next()?;
    ops.all(|o| o == first).then_some(first)
}

/// [`run_kernel`] with the kernel specialized to `operation` (every case must be of it).
#[allow(clippy::too_many_arguments)]
pub fn run_kernel_operation<T: bytemuck::Pod>(
    ctx: &Context,
    ks: &mut KernelSet,
    name: &str,
    operation: Option<u32>,
    extra: &[(B, &Buffer)],
    input: &[T],
    threads: usize,
    outputs: usize,
) -> Vec<[f32; 4]> {
    let input = Buffer::with_data(ctx, "test input", bytemuck::cast_slice(input)).unwrap();
    let output = Buffer::storage(ctx, "test output", outputs.max(1) as u64 * 16).unwrap();
    let mut binds = extra.to_vec();
    binds.push((B::AuxInput, &input));
    binds.push((B::AuxOutput, &output));
    let set = ks.bind(&binds).unwrap();
    let k = match operation {
        Some(op) => ks.get_all(&[(name, Some(Specialization::operation(op)))]).unwrap()[0],
        None => ks.get(name).unwrap(),
    };
    let push = StagePush {
        wave_count: threads as u32,
        ..Default::default()
    };
    ctx.run(|cb| ks.cmd_dispatch(cb, k, set, &push, threads as u32))
        .unwrap();
    let out = output.read_as(ctx, outputs).unwrap();
    ks.unbind(set);
    out
}

/// A kernel set with a materials and a spectra buffer bound: the harness of the tests that
/// run one material's GLSL functions (glsl/tests/*.comp) on the shared context.
pub struct MaterialKernels {
    ks: KernelSet,
    materials: Buffer,
    spectra: Buffer,
}

impl MaterialKernels {
    /// Uploads `materials` and `spectra` (spectra followed by the materials' tables).
    pub fn new(label: &str, materials: &[glint::layout::GpuMaterial], spectra: &[f32]) -> Self {
        let ctx = super::context();
        let ks = KernelSet::new(ctx).unwrap();
        // SAFETY: GpuMaterial is #[repr(C)] plain old data (layout.rs checks std430 offsets).
        let bytes =
            unsafe { std::slice::from_raw_parts(materials.as_ptr() as *const u8, std::mem::size_of_val(materials)) };
        let materials = Buffer::with_data(ctx, &format!("{label} materials"), bytes).unwrap();
        let spectra = Buffer::with_data(ctx, &format!("{label} spectra"), bytemuck::cast_slice(spectra)).unwrap();
        MaterialKernels { ks, materials, spectra }
    }

    /// The packed materials and spectra (with tables) of a loaded scene.
    pub fn of_scene(label: &str, scene: &glint::scene::Scene) -> (Self, Vec<glint::layout::GpuMaterial>) {
        let mut spectra: Vec<f32> = scene.spectra.iter().flat_map(|s| s.0.iter().copied()).collect();
        let mut tables = Vec::new();
        let packed = glint::render::gpu_scene::materials_with_tables(scene, spectra.len(), &mut tables);
        spectra.extend_from_slice(&tables);
        (Self::new(label, &packed, &spectra), packed)
    }

    /// Runs `kernel` on `threads` threads with `input`; returns `outputs` vec4s.
    pub fn run(&mut self, kernel: &str, input: &[[f32; 4]], threads: usize, outputs: usize) -> Vec<[f32; 4]> {
        let extra = [(B::Materials, &self.materials), (B::Spectra, &self.spectra)];
        run_kernel(super::context(), &mut self.ks, kernel, &extra, input, threads, outputs)
    }
}
