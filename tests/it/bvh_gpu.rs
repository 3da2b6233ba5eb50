//! GLSL CWBVH traversal against obvhs' CPU traversal: a mesh of > 100k triangles and 100k
//! random rays give the same closest triangle and t, and the same any-hit answers.
use crate::common;
use glam::Vec3;
use glint::gpu::{Buffer, KernelSet};
use glint::layout::{StagePush, B};
use glint::scene::bvh::{self, BvhLayout};
use glint::scene::TriangleMesh;

/// Deterministic xorshift for test data.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
    fn vec(&mut self) -> Vec3 {
        Vec3::new(self.next(), self.next(), self.next())
    }
}

/// A bumpy sphere from the icosphere generator plus a cloud of random small triangles.
fn test_mesh() -> TriangleMesh {
    let g = glint::scene::shapes::icosphere(1.0, 6);
    let mut mesh = TriangleMesh::default();
    let mut rng = Rng(0x9e3779b97f4a7c15);
    for p in &g.positions {
        let bump = 1.0 + 0.05 * (rng.next() - 0.5);
        mesh.positions.push(*p * bump);
    }
    mesh.indices = g.indices.clone();
    while mesh.indices.len() < 110_000 {
        let c = (rng.vec() * 2.0 - 1.0) * 1.6;
        let base = mesh.positions.len() as u32;
        for _ in 0..3 {
            mesh.positions.push(c + (rng.vec() - 0.5) * 0.08);
        }
        mesh.indices.push([base, base + 1, base + 2]);
    }
    mesh.material = vec![0; mesh.indices.len()];
    mesh
}

#[test]
fn gpu_cwbvh_traversal_equals_cpu_traversal() {
    traversal_matches(BvhLayout::Cwbvh, "tests_bvh_trace");
}

#[test]
fn gpu_bvh2_traversal_equals_cpu_traversal() {
    traversal_matches(BvhLayout::Bvh2, "tests_bvh_trace_bvh2");
}

fn traversal_matches(layout: BvhLayout, kernel: &str) {
    let mesh = test_mesh();
    assert!(mesh.indices.len() >= 100_000);
    let b = bvh::build(&mesh, layout);
    let n = 100_000usize;
    let mut rng = Rng(12345);
    let mut rays: Vec<[f32; 4]> = Vec::with_capacity(2 * n);
    let mut cpu = Vec::with_capacity(n);
    for i in 0..n {
        // Half from outside toward the scene, half from inside the sphere, random tmax.
        let o = if i % 2 == 0 {
            (rng.vec() * 2.0 - 1.0).normalize() * 4.0
        } else {
            (rng.vec() * 2.0 - 1.0) * 0.5
        };
        let target = (rng.vec() * 2.0 - 1.0) * 1.5;
        let d = (target - o).normalize();
        let tmax = if i % 7 == 0 { 2.0 } else { 1e30 };
        rays.push([o.x, o.y, o.z, 0.0]);
        rays.push([d.x, d.y, d.z, tmax]);
        cpu.push((
            b.closest_hit_cpu(&mesh, o, d, 0.0, tmax),
            b.any_hit_cpu(&mesh, o, d, 0.0, tmax),
        ));
    }
    let ctx = common::context();
    let mut ks = KernelSet::new(&ctx).unwrap();
    let nodes = Buffer::with_data(&ctx, "nodes", bytemuck::cast_slice(&b.nodes)).unwrap();
    let tris = Buffer::with_data(&ctx, "tris", bytemuck::cast_slice(&b.triangles)).unwrap();
    let input = Buffer::with_data(&ctx, "rays", bytemuck::cast_slice(&rays)).unwrap();
    let output = Buffer::storage(&ctx, "out", n as u64 * 16).unwrap();
    let set = ks
        .bind(&[
            (B::BvhNodes, &nodes),
            (B::BvhTriangles, &tris),
            (B::AuxInput, &input),
            (B::AuxOutput, &output),
        ])
        .unwrap();
    let k = ks.get(kernel).unwrap();
    let push = StagePush {
        wave_count: n as u32,
        ..Default::default()
    };
    ctx.run(|cb| ks.cmd_dispatch(cb, k, set, &push, n as u32)).unwrap();
    let out: Vec<[f32; 4]> = output.read_as(&ctx, n).unwrap();
    let (mut hits, mut mismatched) = (0, Vec::new());
    for (i, (o, (c, any))) in out.iter().zip(&cpu).enumerate() {
        let gpu_hit = o[2] == 1.0;
        match c {
            Some((tri, t)) => {
                hits += 1;
                let ok = gpu_hit && o[1].to_bits() == *tri && ((o[0] - t).abs() <= 1e-5 * t.abs().max(1.0));
                if !ok {
                    mismatched.push((i, *c, o[1].to_bits(), o[0]));
                }
            }
            None if gpu_hit => mismatched.push((i, None, o[1].to_bits(), o[0])),
            None => {}
        }
        assert_eq!(o[3] == 1.0, *any, "ray {i}: any-hit differs");
    }
    assert!(hits > n / 2, "too few hits ({hits}) for a meaningful test");
    assert!(
        mismatched.is_empty(),
        "{} of {n} rays differ, first: {:?}",
        mismatched.len(),
        &mismatched[..mismatched.len().min(5)]
    );
    ks.unbind(set);
    drop(ks);
    common::assert_no_validation_errors();
}
