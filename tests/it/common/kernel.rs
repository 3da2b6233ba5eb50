//! Running one GLSL test kernel (glsl/tests/*.comp) on a buffer of inputs.
use glint::gpu::{Buffer, Context, KernelSet};
use glint::layout::{StagePush, B};

/// Runs test kernel `name` on `threads` threads with `input` bound to `test_input` and the
/// `extra` bindings (materials, spectra, …); returns the first `outputs` vec4s of `test_output`.
pub fn run_kernel<T: bytemuck::Pod>(
    ctx: &Context,
    ks: &mut KernelSet,
    name: &str,
    extra: &[(B, &Buffer)],
    input: &[T],
    threads: usize,
    outputs: usize,
) -> Vec<[f32; 4]> {
    let input = Buffer::with_data(ctx, "test input", bytemuck::cast_slice(input)).unwrap();
    let output = Buffer::storage(ctx, "test output", outputs.max(1) as u64 * 16).unwrap();
    let mut binds = extra.to_vec();
    binds.push((B::TestInput, &input));
    binds.push((B::TestOutput, &output));
    let set = ks.bind(&binds).unwrap();
    let k = ks.get(name).unwrap();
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
