//! GLSL `rgb_uplift` / `rgb_uplift_reflectance` (glsl/spectral/rgb_uplift.glsl) against the host
//! uplift (src/spectral/uplift.rs) at many (rgb, λ), and the rgb → GPU spectrum → XYZ (under
//! D65) → linear sRGB round trip.
use crate::common;
use glint::gpu::{Buffer, KernelSet};
use glint::layout::{StagePush, B};
use glint::scene::SampledSpectrum;
use glint::spectral::{self, rgb_uplift, spectrum_to_xyz, xyz_to_linear_srgb};

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

const PRIMARIES: [[f32; 3]; 9] = [
    [1.0, 1.0, 1.0],
    [0.18, 0.18, 0.18],
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.0, 1.0, 1.0],
    [1.0, 0.0, 1.0],
    [1.0, 1.0, 0.0],
    [0.8, 0.3, 0.1],
];

#[test]
fn gpu_uplift_equals_host() {
    let mut rng = Rng(0x5eed_1234_abcd_0001);
    let mut input: Vec<[f32; 4]> = Vec::new();
    // Every primary at every grid wavelength (for the round trip below).
    for rgb in PRIMARIES {
        for i in 0..401 {
            input.push([rgb[0], rgb[1], rgb[2], 380.0 + i as f32]);
        }
    }
    let grid_items = input.len();
    // Random reflectances, HDR radiances, negative components, off-grid and out-of-range λ.
    for k in 0..20_000 {
        let scale = match k % 4 {
            0 | 1 => 1.0,
            2 => 20.0,
            _ => 2.0,
        };
        let mut rgb = [rng.next() * scale, rng.next() * scale, rng.next() * scale];
        if k % 97 == 0 {
            rgb[k % 3] = -0.3;
        }
        if k % 13 == 0 {
            rgb[(k / 13) % 3] = rgb[(k / 13 + 1) % 3]; // ties between components
        }
        let lambda = match k % 50 {
            0 => 300.0,
            1 => 900.0,
            _ => 370.0 + 420.0 * rng.next(),
        };
        input.push([rgb[0], rgb[1], rgb[2], lambda]);
    }
    let n = input.len();
    let ctx = common::context();
    let mut ks = KernelSet::new(&ctx).unwrap();
    let inbuf = Buffer::with_data(&ctx, "in", bytemuck::cast_slice(&input)).unwrap();
    let outbuf = Buffer::storage(&ctx, "out", n as u64 * 16).unwrap();
    // The kernel reads the uplift basis from `spectra` at globals.uplift_basis (here 0).
    let basis: Vec<f32> = glint::spectral::uplift::smits_basis_spectra()
        .iter()
        .flat_map(|s| s.0.clone())
        .collect();
    let spectra = Buffer::with_data(&ctx, "basis", bytemuck::cast_slice(&basis)).unwrap();
    let g = glint::layout::Globals::default();
    let globals = Buffer::with_data(&ctx, "globals", unsafe {
        std::slice::from_raw_parts(&g as *const _ as *const u8, std::mem::size_of_val(&g))
    })
    .unwrap();
    let set = ks
        .bind(&[
            (B::AuxInput, &inbuf),
            (B::AuxOutput, &outbuf),
            (B::Spectra, &spectra),
            (B::Globals, &globals),
        ])
        .unwrap();
    let k = ks.get("tests_rgb_uplift").unwrap();
    let push = StagePush {
        wave_count: n as u32,
        ..Default::default()
    };
    ctx.run(|cb| ks.cmd_dispatch(cb, k, set, &push, n as u32)).unwrap();
    let out: Vec<[f32; 4]> = outbuf.read_as(&ctx, n).unwrap();
    let mut worst = 0.0f32;
    for (q, o) in input.iter().zip(&out) {
        let host = rgb_uplift([q[0], q[1], q[2]], q[3]);
        let tol = 2e-6 * host.abs().max(1.0);
        worst = worst.max((o[0] - host).abs() / host.abs().max(1.0));
        assert!((o[0] - host).abs() <= tol, "{q:?}: gpu {} host {host}", o[0]);
        assert!(
            (o[1] - host.clamp(0.0, 1.0)).abs() <= tol,
            "{q:?}: gpu refl {} host {host}",
            o[1]
        );
        assert!(o[0] >= 0.0 && (0.0..=1.0).contains(&o[1]));
    }
    eprintln!("worst relative GPU-host difference {worst:e} over {n} points");

    // Round trip with the GPU's values: reflectance × D65 → XYZ → linear sRGB.
    let d65 = spectral::named("D65").unwrap();
    for (j, rgb) in PRIMARIES.iter().enumerate() {
        let s: Vec<f32> = (0..401).map(|i| out[j * 401 + i][1] * d65.0[i]).collect();
        let back = xyz_to_linear_srgb(spectrum_to_xyz(&SampledSpectrum(s)).map(|v| v as f32));
        let scale = rgb.iter().copied().fold(0.0f32, f32::max);
        for c in 0..3 {
            assert!((back[c] - rgb[c]).abs() <= 0.05 * scale, "{rgb:?} → {back:?}");
        }
        if rgb[0] == rgb[1] && rgb[1] == rgb[2] {
            assert!(back.iter().all(|c| (c - rgb[0]).abs() < 1e-3), "{rgb:?} → {back:?}");
        }
    }
    // White is constant 1 (to the table's 4 digits).
    assert!(out[..401].iter().all(|o| (o[1] - 1.0).abs() <= 1e-3));
    assert_eq!(grid_items, PRIMARIES.len() * 401);
    ks.unbind(set);
    drop(ks);
    common::assert_no_validation_errors();
}
