#version 460
// Test kernel for glsl/bsdf/birefringent.glsl (tests/it/birefringent/mod.rs). Case i reads
// aux_input[4i .. 4i+3] = (in0, in1, in2, in3) and writes aux_output[16i .. 16i+15] (o[0..15]).
// in0 = (op, λ nm, n, Δn), in1 = (d µm, lobe, 0, 0), in2.xyz = a direction, in3.xyz = the optic
// axis (local, unit or 0); in2.w, in3.w unused. Matrices are written as their four GLSL columns
// (element (row r, col c) = o[k + c][r]).
//   op 0  biref_slab(d_in = in2, ŝ = normalize(z × d_in), a = in3): o0..3 = R, o4..7 = T.
//   op 1  biref_lobe_mueller(ω_o = in2, ω_i from the lobe, e1 = in1.zw as (cos, sin) of its
//         angle about d_in from the plane-of-incidence s-axis): o0..3 = M.
//   op 2  biref_pass(k = in2, a = in3, ŝ = normalize(z × k) or x̂, n, Δn, kd = in1.x): o0.xy = (δ, θ).
//   op 3  smooth_dielectric_mueller (glsl/bsdf/smooth_dielectric.glsl) of the four interface
//         events of a plate at the incidence direction ω = in2 (z > 0): front reflection,
//         entry refraction, inside reflection, exit refraction: o0..3, o4..7, o8..11, o12..15.
//   op 4  o0.x = biref_reflection_pmf(in2.z, n).
#include "common/kernel.glsl"
#include "bsdf/birefringent.glsl"
#include "bsdf/smooth_dielectric.glsl"

vec4 o[16];

void put(uint k, mat4 m) {
    for (uint c = 0u; c < 4u; c++) o[k + c] = m[c];
}

vec3 s_axis_of(vec3 d) {
    vec3 s = vec3(-d.y, d.x, 0.0);
    return length(s) > 1e-6 ? normalize(s) : vec3(1.0, 0.0, 0.0);
}

void main() {
    uint i = thread_index();
    if (i >= push.wave_count) return;
    vec4 in0 = aux_input[4u * i], in1 = aux_input[4u * i + 1u];
    vec4 in2 = aux_input[4u * i + 2u], in3 = aux_input[4u * i + 3u];
    for (uint k = 0u; k < 16u; k++) o[k] = vec4(0.0);
    int op = int(in0.x);
    float lambda = in0.y, n = in0.z, dn = in0.w;
    if (op == 0) {
        mat4 R, T;
        biref_slab(in2.xyz, s_axis_of(in2.xyz), in3.xyz, n, dn, in1.x, lambda, R, T);
        put(0u, R);
        put(4u, T);
    } else if (op == 1) {
        vec3 wo = in2.xyz;
        uint lobe = uint(in1.y);
        vec3 wi = lobe == BIREF_LOBE_REFLECTION ? vec3(-wo.xy, wo.z) : -wo;
        vec3 d_in = -wi;
        vec3 s = s_axis_of(d_in);
        vec3 e1 = in1.z * s + in1.w * cross(d_in, s);
        put(0u, biref_lobe_mueller(wo, wi, e1, in3.xyz, n, dn, in1.x, lambda, lobe));
    } else if (op == 2) {
        o[0] = vec4(biref_pass(in2.xyz, in3.xyz, s_axis_of(in2.xyz), n, dn, in1.x), 0.0, 0.0);
    } else if (op == 3) {
        vec3 w = in2.xyz;
        vec3 t = vec3(-w.xy / n, -fresnel_cos_t(w.z, vec2(n, 0.0)).x);  // refracted, inside
        put(0u, smooth_dielectric_mueller(vec3(-w.xy, w.z), w, n, SMOOTH_LOBE_REFLECTION));
        put(4u, smooth_dielectric_mueller(t, w, n, SMOOTH_LOBE_TRANSMISSION));
        put(8u, smooth_dielectric_mueller(vec3(-t.xy, t.z), t, n, SMOOTH_LOBE_REFLECTION));
        put(12u, smooth_dielectric_mueller(w, t, n, SMOOTH_LOBE_TRANSMISSION));
    } else if (op == 4) {
        o[0] = vec4(biref_reflection_pmf(in2.z, n), 0.0, 0.0, 0.0);
    }
    for (uint k = 0u; k < 16u; k++) aux_output[16u * i + k] = o[k];
}
