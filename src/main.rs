fn main() {
    let v = std::env::var("V").is_ok();
    let ctx = glint::gpu::Context::with_validation(&Default::default(), v).unwrap();
    eprintln!("ks");
    let mut ks = glint::gpu::KernelSet::new(&ctx).unwrap();
    eprintln!("data");
    let input: Vec<f32> = (0..400000).map(|i| i as f32).collect();
    let b = glint::gpu::Buffer::with_data(&ctx, "x", bytemuck::cast_slice(&input)).unwrap();
    eprintln!("get");
    let k = ks.get("tests_layout_echo").unwrap();
    eprintln!("done");
}
