#version 460
// Test kernel for glsl/bsdf/thin_film_pc.glsl (tests/it/thin_film/pc.rs). Case i reads
// aux_input[4i .. 4i+3] = (in0, in1, in2, in3) and writes aux_output[12i .. 12i+11] (o[0..11]).
// Matrices are written as their four GLSL columns (element (row r, col c) = o[k + c][r]).
//   op 0  in0 = (0, stack offset (u32 bits), λ nm, cos_i), in1 = (η_ambient, from_substrate, μ₁, d_scale):
//         o0.x = the lateral shift Δ (µm), o4..7 = film_pc_stack_mueller reflection,
//         o8..11 = transmission.
//   op 1  film_pc_mu1: in1 = (D_xx, D_xy, D_yy, Δ µm), in2 = (e1, λ_med µm), in3 = (ω_i, 0): o0.x = μ₁.
#include "common/kernel.glsl"
#include "bsdf/thin_film_pc.glsl"

vec4 o[12];

void put(uint k, mat4 m) {
    for (uint c = 0u; c < 4u; c++) o[k + c] = m[c];
}

void main() {
    uint i = thread_index();
    if (i >= push.wave_count) return;
    vec4 in0 = aux_input[4u * i], in1 = aux_input[4u * i + 1u];
    vec4 in2 = aux_input[4u * i + 2u], in3 = aux_input[4u * i + 3u];
    for (uint k = 0u; k < 12u; k++) o[k] = vec4(0.0);
    int op = int(in0.x);
    uint off = floatBitsToUint(in0.y);
    if (op == 0) {
        bool back = in1.y > 0.5;
        o[0].x = film_pc_series(off, in0.z, in0.w, in1.x, back, in1.w, true).shift_um;
        put(4u, film_pc_stack_mueller(off, in0.z, in0.w, in1.x, back, in1.w, in1.z, true));
        put(8u, film_pc_stack_mueller(off, in0.z, in0.w, in1.x, back, in1.w, in1.z, false));
    } else if (op == 1) {
        o[0].x = film_pc_mu1(in1.xyz, in2.xyz, in3.xyz, in1.w, in2.w);
    }
    for (uint k = 0u; k < 12u; k++) aux_output[12u * i + k] = o[k];
}
