//! Spatially varying film thickness (docs/PHYSICS.md §6.5 [A]): the CPU reference of
//! `glsl/bsdf/thickness_noise.glsl` and its packing.
//!
//! Every layer thickness of a film is scaled by s(p) = max(0, 1 + a · fbm(p / L)) at the
//! world-space hit position p (metres): a = amplitude, L = scale, fbm the fractal sum of 3D
//! value noise (quintic fade, integer lattice hash). The functions below repeat the GLSL's f32
//! operations one for one, so the two agree to rounding (tests/it/thickness_noise.rs).
//!
//! # Packing (3 floats after the film's stack)
//!
//! | float | content |
//! |---|---|
//! | `off` | amplitude a (≥ 0) |
//! | `off + 1` | 1/L, 1/m (> 0) |
//! | `off + 2` | octaves (u32 bits, 1..=8) |

use crate::scene::ThicknessNoise;

/// Floats taken by the packed noise parameters.
pub const NOISE_LEN: usize = 3;

/// The packed parameters (see the module documentation).
pub fn pack_noise(n: &ThicknessNoise) -> [f32; NOISE_LEN] {
    [n.amplitude, 1e3 / n.scale_mm, f32::from_bits(n.octaves)]
}

fn hash(c: [i32; 3], octave: u32) -> u32 {
    let mut h = (c[0] as u32).wrapping_mul(0x8da6_b343)
        ^ (c[1] as u32).wrapping_mul(0xd816_3841)
        ^ (c[2] as u32).wrapping_mul(0xcb1a_b31f)
        ^ (octave + 1).wrapping_mul(0x1656_67b1);
    h ^= h >> 16;
    h = h.wrapping_mul(0x7feb_352d);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846c_a68b);
    h ^= h >> 16;
    h
}

fn lattice(c: [i32; 3], octave: u32) -> f32 {
    (hash(c, octave) >> 8) as f32 * (1.0 / 8_388_608.0) - 1.0
}

fn fade(t: f32) -> f32 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// Value noise in [−1, 1] (GLSL `tn_value`).
pub fn value_noise(x: [f32; 3], octave: u32) -> f32 {
    let fl = x.map(f32::floor);
    let i = fl.map(|v| v as i32);
    let w = [fade(x[0] - fl[0]), fade(x[1] - fl[1]), fade(x[2] - fl[2])];
    let v = |dx: i32, dy: i32, dz: i32| lattice([i[0] + dx, i[1] + dy, i[2] + dz], octave);
    let (v000, v100, v010, v110) = (v(0, 0, 0), v(1, 0, 0), v(0, 1, 0), v(1, 1, 0));
    let (v001, v101, v011, v111) = (v(0, 0, 1), v(1, 0, 1), v(0, 1, 1), v(1, 1, 1));
    let a0 = v000 + w[0] * (v100 - v000);
    let a1 = v010 + w[0] * (v110 - v010);
    let a2 = v001 + w[0] * (v101 - v001);
    let a3 = v011 + w[0] * (v111 - v011);
    let b0 = a0 + w[1] * (a1 - a0);
    let b1 = a2 + w[1] * (a3 - a2);
    b0 + w[2] * (b1 - b0)
}

/// Fractal sum Σ_o 2^−o value(2^o x, o) / Σ_o 2^−o (GLSL `tn_fbm`).
pub fn fbm(mut x: [f32; 3], octaves: u32) -> f32 {
    let (mut sum, mut amp, mut norm) = (0.0f32, 1.0f32, 0.0f32);
    for o in 0..octaves {
        sum += amp * value_noise(x, o);
        norm += amp;
        amp *= 0.5;
        x = x.map(|v| v * 2.0);
    }
    if norm > 0.0 {
        sum / norm
    } else {
        0.0
    }
}

/// The thickness scale s(p) at the world point p (m) (GLSL `thickness_noise_scale`).
pub fn thickness_scale(n: &ThicknessNoise, p: [f32; 3]) -> f32 {
    let packed = pack_noise(n);
    let inv_l = packed[1];
    (1.0 + n.amplitude * fbm(p.map(|v| v * inv_l), n.octaves)).max(0.0)
}
