//! The GPU layer on lavapipe: kernels run, push constants and buffers round-trip, timestamps.
use crate::common;
use glint::gpu::{Buffer, KernelSet, TimestampPool};
use glint::layout::{StagePush, B};

#[test]
fn test_kernel_round_trip_with_timestamps() {
    let ctx = common::context();
    let mut ks = KernelSet::new(&ctx).unwrap();
    let n = 100_000u32;
    let input: Vec<f32> = (0..n * 4).map(|i| i as f32).collect();
    let inb = Buffer::with_data(&ctx, "in", bytemuck::cast_slice(&input)).unwrap();
    let outb = Buffer::storage(&ctx, "out", n as u64 * 16).unwrap();
    eprintln!("step bind");
    let set = ks.bind(&[(B::AuxInput, &inb), (B::AuxOutput, &outb)]).unwrap();
    let k = ks.get("tests_layout_echo").unwrap();
    let mut ts = TimestampPool::new(&ctx, 4).unwrap();
    let push = StagePush {
        wave_count: n,
        bounce: 3,
        ..Default::default()
    };
    eprintln!("step run");
    ctx.run(|cb| {
        ts.cmd_reset(cb);
        let t = ts.cmd_begin(cb, "echo");
        ks.cmd_dispatch(cb, k, set, &push, n);
        ts.cmd_end(cb, t);
    })
    .unwrap();
    let out: Vec<f32> = outb.read_as(&ctx, (n * 4) as usize).unwrap();
    for (i, v) in out.iter().enumerate() {
        assert_eq!(*v, i as f32 * 2.0 + 3.0);
    }
    let r = ts.results().unwrap();
    assert_eq!(r.len(), 1);
    assert!(r[0].1 > 0.0);
    ks.unbind(set);
    drop(ks);
    common::assert_no_validation_errors();
}
