//! GLSL environment map sampling (glsl/lights/environment_map.glsl) against the host tables
//! and sampler (src/scene/environment_map.rs): GPU pdf == host pdf, the sampled directions
//! follow the pdf (χ² over texels), the returned pdf is env_map_pdf of the sample, the pdf
//! integrates to 1, zero maps sample the uniform sphere, and the poles are finite.
use crate::common;
use glam::Vec3;
use glint::gpu::{Buffer, Context, KernelSet};
use glint::layout::{StagePush, B};
use glint::scene::environment_map::{texel_direction, texel_of, EnvMapSampler};
use std::f32::consts::PI;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

struct GpuOut {
    dir: Vec3,
    pdf: f32,
    pdf_of_sample: f32,
    pdf_query: f32,
    texel: (u32, u32),
    rgb: [f32; 3],
}

fn run_gpu(ctx: &Context, s: &EnvMapSampler, us: &[[f32; 2]], queries: &[Vec3]) -> Vec<GpuOut> {
    let n = us.len();
    assert_eq!(queries.len(), n);
    let mut input: Vec<[f32; 4]> = vec![[f32::from_bits(s.width), f32::from_bits(s.height), 0.0, 0.0]];
    for (u, q) in us.iter().zip(queries) {
        input.push([u[0], u[1], 0.0, 0.0]);
        input.push([q.x, q.y, q.z, 0.0]);
    }
    let mut ks = KernelSet::new(ctx).unwrap();
    let texels = Buffer::with_data(ctx, "env_texels", bytemuck::cast_slice(&s.texels)).unwrap();
    let cdf = Buffer::with_data(ctx, "env_cdf", bytemuck::cast_slice(&s.cdf)).unwrap();
    let inbuf = Buffer::with_data(ctx, "in", bytemuck::cast_slice(&input)).unwrap();
    let outbuf = Buffer::storage(ctx, "out", 3 * n as u64 * 16).unwrap();
    let set = ks
        .bind(&[
            (B::EnvTexels, &texels),
            (B::EnvCdf, &cdf),
            (B::AuxInput, &inbuf),
            (B::AuxOutput, &outbuf),
        ])
        .unwrap();
    let k = ks.get("tests_environment_map").unwrap();
    let push = StagePush {
        wave_count: n as u32,
        ..Default::default()
    };
    ctx.run(|cb| ks.cmd_dispatch(cb, k, set, &push, n as u32)).unwrap();
    let out: Vec<[f32; 4]> = outbuf.read_as(ctx, 3 * n).unwrap();
    ks.unbind(set);
    (0..n)
        .map(|i| {
            let (a, b, c) = (out[3 * i], out[3 * i + 1], out[3 * i + 2]);
            GpuOut {
                dir: Vec3::new(a[0], a[1], a[2]),
                pdf: a[3],
                pdf_of_sample: b[0],
                pdf_query: b[1],
                texel: (b[2] as u32, b[3] as u32),
                rgb: [c[0], c[1], c[2]],
            }
        })
        .collect()
}

fn close(a: f32, b: f32, rel: f32) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()) + 1e-30
}

/// Query directions well inside texels (GPU and host may disagree on which side of a texel
/// boundary a direction exactly on it falls).
fn interior_queries(rng: &mut Rng, w: u32, h: u32, n: usize) -> Vec<Vec3> {
    (0..n)
        .map(|_| {
            let x = ((rng.next() * w as f32) as u32).min(w - 1);
            let y = ((rng.next() * h as f32) as u32).min(h - 1);
            texel_direction(x, y, 0.05 + 0.9 * rng.next(), 0.05 + 0.9 * rng.next(), w, h)
        })
        .collect()
}

#[test]
fn gpu_environment_map_matches_host() {
    let ctx = common::context();
    let (w, h) = (32u32, 16u32);
    let map = glint::scene::environment_map::test_map(w, h);
    let s = EnvMapSampler::new(&map);
    let n = 400_000usize;
    let mut rng = Rng(0xfeed_beef_0123_4567);
    let us: Vec<[f32; 2]> = (0..n).map(|_| [rng.next(), rng.next()]).collect();
    let mut queries = interior_queries(&mut rng, w, h, n - 3);
    // The poles (not on a texel boundary in φ: φ = 0 there by definition).
    queries.extend([Vec3::Y, -Vec3::Y, Vec3::new(0.0, 3.0, 0.0)]);
    let out = run_gpu(&ctx, &s, &us, &queries);

    let mut counts = vec![0u64; (w * h) as usize];
    let mut boundary = 0usize;
    for (i, o) in out.iter().enumerate() {
        // The returned pdf is env_map_pdf of the returned direction, and finite.
        assert_eq!(o.pdf, o.pdf_of_sample, "sample {i}");
        assert!(o.dir.is_finite() && (o.dir.length() - 1.0).abs() < 1e-5, "{:?}", o.dir);
        assert!(
            o.pdf.is_finite() && o.pdf > 0.0,
            "sample {i}: {:?} pdf {}",
            o.dir,
            o.pdf
        );
        // Host pdf of the GPU direction (identical unless the direction sits on a boundary).
        let (hx, hy) = texel_of(o.dir, w, h);
        let host = s.pdf(o.dir);
        if !close(o.pdf, host, 1e-4) {
            boundary += 1;
            if boundary < 8 {
                let (hd, hp) = s.sample(us[i]);
                eprintln!(
                    "mismatch u {:?}: gpu {:?} pdf {} texel {:?}; host {hd:?} pdf {hp} texel {:?}; host pdf(gpu dir) {host}",
                    us[i], o.dir, o.pdf, (hx, hy), texel_of(hd, w, h)
                );
            }
        }
        counts[(hy * w + hx) as usize] += 1;
        // The host sampler gives (nearly) the same direction for the same u.
        let (hd, _) = s.sample(us[i]);
        assert!(
            (hd - o.dir).length() < 1e-4,
            "u {:?}: gpu {:?} host {hd:?}",
            us[i],
            o.dir
        );
        // Queries: texel, pdf and rgb.
        let q = queries[i];
        let qt = texel_of(q, w, h);
        assert_eq!(o.texel, qt, "query {q:?}");
        assert!(
            close(o.pdf_query, s.pdf(q), 1e-4),
            "query {q:?}: gpu {} host {}",
            o.pdf_query,
            s.pdf(q)
        );
        assert_eq!(o.rgb, s.rgb(q), "query {q:?}");
    }
    // GPU atan/sin/cos are less exact than the host's: a direction within ~1e-6 of a texel
    // boundary may land on the other side. Expect a handful at most (1 seen on lavapipe).
    assert!(boundary < n / 40_000, "{boundary} samples with a GPU/host pdf mismatch");
    // χ² of the GPU samples against the texel probabilities.
    let (mut chi2, mut dof) = (0.0f64, 0usize);
    for y in 0..h {
        for x in 0..w {
            let e = n as f64 * s.texel_probability(x, y) as f64;
            let o = counts[(y * w + x) as usize] as f64;
            if e == 0.0 {
                assert_eq!(o, 0.0, "texel ({x},{y}) has probability 0 but was sampled");
                continue;
            }
            chi2 += (o - e) * (o - e) / e;
            dof += 1;
        }
    }
    let limit = dof as f64 + 4.5 * (2.0 * dof as f64).sqrt();
    eprintln!("χ² = {chi2:.1} over {dof} texels (limit {limit:.1}); {boundary} boundary samples");
    assert!(chi2 < limit, "χ² = {chi2} over {dof} texels (limit {limit})");
    // Row marginals (a KS-style check on the cumulative row histogram).
    let mut cum = 0.0f64;
    let mut worst = 0.0f64;
    for y in 0..h {
        cum += (0..w).map(|x| counts[(y * w + x) as usize]).sum::<u64>() as f64 / n as f64;
        worst = worst.max((cum - s.cdf[y as usize + 1] as f64).abs());
    }
    assert!(worst < 1.63 / (n as f64).sqrt() * 1.5, "KS distance of rows {worst}");

    // ∫ pdf dω = 1 with the GPU pdf: midpoint rule on a (φ, cos θ) grid not aligned to texels.
    let (nphi, ncos) = (512usize, 256usize);
    let grid: Vec<Vec3> = (0..nphi * ncos)
        .map(|k| {
            let (i, j) = (k % nphi, k / nphi);
            let c = 1.0 - 2.0 * (j as f32 + 0.5) / ncos as f32;
            let st = (1.0 - c * c).sqrt();
            let phi = 2.0 * PI * (i as f32 + 0.5) / nphi as f32;
            Vec3::new(st * phi.cos(), c, st * phi.sin())
        })
        .collect();
    let u0 = vec![[0.5f32, 0.5]; grid.len()];
    let out = run_gpu(&ctx, &s, &u0, &grid);
    let integral: f64 =
        out.iter().map(|o| o.pdf_query as f64).sum::<f64>() * 4.0 * std::f64::consts::PI / grid.len() as f64;
    assert!((integral - 1.0).abs() < 1e-2, "∫ pdf = {integral}");
    common::assert_no_validation_errors();
}

#[test]
fn gpu_zero_map_is_uniform_and_poles_are_finite() {
    let ctx = common::context();
    let mut map = glint::scene::environment_map::test_map(12, 6);
    map.rgb.iter_mut().for_each(|c| *c = [0.0; 3]);
    let s = EnvMapSampler::new(&map);
    assert!(s.uniform);
    let mut rng = Rng(42);
    let n = 50_000;
    let mut us: Vec<[f32; 2]> = (0..n).map(|_| [rng.next(), rng.next()]).collect();
    // Extreme u: the first and last rows (poles) and the clamp at 1.
    us[0] = [0.0, 0.0];
    us[1] = [1.0, 1.0];
    us[2] = [0.999_999_9, 0.5];
    let queries = interior_queries(&mut rng, 12, 6, n);
    let out = run_gpu(&ctx, &s, &us, &queries);
    let mut mean = Vec3::ZERO;
    for o in &out {
        assert!(o.dir.is_finite() && o.pdf.is_finite());
        assert!((o.pdf * 4.0 * PI - 1.0).abs() < 1e-4, "pdf {}", o.pdf);
        assert!((o.pdf_query * 4.0 * PI - 1.0).abs() < 1e-4);
        assert_eq!(o.rgb, [0.0; 3]);
        mean += o.dir;
    }
    assert!((mean / n as f32).length() < 0.02, "mean direction {mean:?}");
    // A large map: the top/bottom rows have tiny solid angles; pdfs stay finite.
    let big = glint::scene::environment_map::test_map(2048, 1024);
    let s = EnvMapSampler::new(&big);
    let us = vec![[0.0f32, 0.0], [0.999_999_9, 0.999_999_9], [1e-9, 0.3], [0.5, 0.5]];
    let qs = vec![Vec3::Y, -Vec3::Y, Vec3::new(1e-7, 1.0, 0.0), Vec3::new(0.0, -1.0, 1e-7)];
    for o in run_gpu(&ctx, &s, &us, &qs) {
        assert!(
            o.dir.is_finite() && o.pdf.is_finite() && o.pdf_query.is_finite(),
            "{:?} {} {}",
            o.dir,
            o.pdf,
            o.pdf_query
        );
        assert!(o.pdf_query > 0.0);
    }
    common::assert_no_validation_errors();
}
