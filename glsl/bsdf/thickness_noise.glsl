// Spatially varying film thickness (docs/PHYSICS.md §6.5 [A]): every layer thickness of a
// film is scaled by s(p) = max(0, 1 + a · fbm(p / L)) at the world-space hit position p (m),
// a = amplitude, L = scale (stored as 1/L in 1/m), fbm = fractal sum of 3D value noise.
// The CPU reference is src/bsdf_tables/thickness_noise.rs; both use the same integer hash and
// the same f32 operations (tests/it/thickness_noise.rs compares them).
//
// PACKING: 3 floats at `off` in `spectra` (after the film's stack, src/bsdf_tables/thin_film.rs):
//   [off] amplitude a (≥ 0), [off + 1] 1/L (1/m, > 0), [off + 2] octaves (u32 bits, 1..8).
#ifndef GLINT_THICKNESS_NOISE_GLSL
#define GLINT_THICKNESS_NOISE_GLSL

// Integer hash of a lattice point and an octave (a xorshift-multiply finaliser).
uint tn_hash(ivec3 c, uint octave) {
    uint h = uint(c.x) * 0x8da6b343u ^ uint(c.y) * 0xd8163841u ^ uint(c.z) * 0xcb1ab31fu ^ (octave + 1u) * 0x165667b1u;
    h ^= h >> 16u;
    h *= 0x7feb352du;
    h ^= h >> 15u;
    h *= 0x846ca68bu;
    h ^= h >> 16u;
    return h;
}

// Lattice value in [−1, 1): 24 hash bits, exact in f32.
float tn_lattice(ivec3 c, uint octave) { return float(tn_hash(c, octave) >> 8u) * (1.0 / 8388608.0) - 1.0; }

// Quintic fade 6t⁵ − 15t⁴ + 10t³ (C² value noise).
float tn_fade(float t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

// Value noise in [−1, 1]: trilinear blend of the 8 lattice values with quintic weights.
float tn_value(vec3 x, uint octave) {
    vec3 fl = floor(x);
    ivec3 i = ivec3(fl);
    vec3 f = x - fl;
    vec3 w = vec3(tn_fade(f.x), tn_fade(f.y), tn_fade(f.z));
    float v000 = tn_lattice(i, octave), v100 = tn_lattice(i + ivec3(1, 0, 0), octave);
    float v010 = tn_lattice(i + ivec3(0, 1, 0), octave), v110 = tn_lattice(i + ivec3(1, 1, 0), octave);
    float v001 = tn_lattice(i + ivec3(0, 0, 1), octave), v101 = tn_lattice(i + ivec3(1, 0, 1), octave);
    float v011 = tn_lattice(i + ivec3(0, 1, 1), octave), v111 = tn_lattice(i + ivec3(1, 1, 1), octave);
    float a0 = v000 + w.x * (v100 - v000), a1 = v010 + w.x * (v110 - v010);
    float a2 = v001 + w.x * (v101 - v001), a3 = v011 + w.x * (v111 - v011);
    float b0 = a0 + w.y * (a1 - a0), b1 = a2 + w.y * (a3 - a2);
    return b0 + w.z * (b1 - b0);
}

// Fractal sum: Σ_o 2^−o value(2^o x, o) / Σ_o 2^−o, o = 0 … octaves − 1; in [−1, 1].
float tn_fbm(vec3 x, uint octaves) {
    float sum = 0.0, amp = 1.0, norm = 0.0;
    for (uint o = 0u; o < octaves; o++) {
        sum += amp * tn_value(x, o);
        norm += amp;
        amp *= 0.5;
        x *= 2.0;
    }
    return norm > 0.0 ? sum / norm : 0.0;
}

// The thickness scale s(p) = max(0, 1 + a · fbm(p / L)) of the noise packed at `off`.
float thickness_noise_scale(uint off, vec3 p) {
    float a = spectra[off];
    float inv_l = spectra[off + 1u];
    uint octaves = floatBitsToUint(spectra[off + 2u]);
    return max(0.0, 1.0 + a * tn_fbm(p * inv_l, octaves));
}
#endif
