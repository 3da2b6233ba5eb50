#version 460
// Test kernel for glsl/bsdf/thin_film.glsl (tests/it/thin_film/mod.rs). Case i reads
// aux_input[4i .. 4i+3] = (in0, in1, in2, in3) and writes aux_output[12i .. 12i+11] (o[0..11]).
// in0 = (op, stack offset (u32 bits), λ nm, cos_i), in1 = (η_ambient, from_substrate, μ₁, nord).
// Matrices are written as their four GLSL columns (element (row r, col c) = o[k + c][r]).
//   op 0  film_amplitudes: o0 = (rs, rp), o1 = (ts, tp), o2 = (Ts, Tp, η_in, 0),
//         o4..7 = film_reflection_mueller, o8..11 = film_transmission_mueller.
//   op 1  o4..7 = film_pc_reflection_mueller(μ₁, nord), o0.x = film_pc_shift_um.
//   op 3  film_incoherent_powers (ray-optics counterpart): o0 = (R_s, R_p, T_s, T_p).
//   op 2  bare interface (fresnel.glsl): fresnel_amplitudes(cos_i, η = in2.xy / η_ambient):
//         o0 = (rs, rp), o1 = (ts, tp).
#include "common/kernel.glsl"
#include "bsdf/thin_film.glsl"

vec4 o[12];

void put(uint k, mat4 m) {
    for (uint c = 0u; c < 4u; c++) o[k + c] = m[c];
}

void main() {
    uint i = thread_index();
    if (i >= push.wave_count) return;
    vec4 in0 = aux_input[4u * i], in1 = aux_input[4u * i + 1u];
    vec4 in2 = aux_input[4u * i + 2u];
    for (uint k = 0u; k < 12u; k++) o[k] = vec4(0.0);
    int op = int(in0.x);
    uint off = floatBitsToUint(in0.y);
    if (op == 0) {
        FilmAmplitudes f = film_amplitudes(off, in0.z, in0.w, in1.x, in1.y > 0.5);
        o[0] = vec4(f.rs, f.rp);
        o[1] = vec4(f.ts, f.tp);
        o[2] = vec4(f.Ts, f.Tp, f.eta_in, 0.0);
        put(4u, film_reflection_mueller(f));
        put(8u, film_transmission_mueller(f));
    } else if (op == 1) {
        o[0] = vec4(film_pc_shift_um(off, in0.z, in0.w, in1.x), 0.0, 0.0, 0.0);
        put(4u, film_pc_reflection_mueller(off, in0.z, in0.w, in1.x, in1.z, uint(in1.w)));
    } else if (op == 3) {
        o[0] = film_incoherent_powers(off, in0.z, in0.w, in1.x, in1.y > 0.5);
    } else if (op == 2) {
        FresnelAmplitudes f = fresnel_amplitudes(in0.w, in2.xy / in1.x);
        o[0] = vec4(f.rs, f.rp);
        o[1] = vec4(f.ts, f.tp);
    }
    for (uint k = 0u; k < 12u; k++) aux_output[12u * i + k] = o[k];
}
