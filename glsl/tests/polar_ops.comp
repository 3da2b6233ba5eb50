#version 460
// Test kernel for the polarimetry building blocks (polar/*.glsl) and the smooth BSDFs.
// Case i reads aux_input[4i .. 4i+3] = (in0, in1, in2, in3), in0.x = op code, and writes
// aux_output[12i .. 12i+11] (o[0..11]); unused outputs are 0. Matrices are written as their
// four GLSL columns (column c = o[k + c], so element (row r, col c) = o[k + c][r]).
//   op 0  Fresnel: cos_i = in0.y, η = in0.zw.
//         o0 = (rs, rp), o1 = (ts, tp), o2 = (cos_t, fresnel_reflectance, 0),
//         o4..7 = fresnel_reflection_mueller, o8..11 = fresnel_transmission_mueller.
//   op 1  Frames: x_from = in1, x_to = in2, d = in3, S = in0.yzw with S₃ = in1.w.
//         o0 = stokes_to_frame(S), o1 = (ψ, 0, 0, 0), o2 = stokes_rotator(ψ) S,
//         o4..7 = stokes_rotator(ψ).
//   op 2  Axes: d_in = in1, d_out = in2, x_current = in3.
//         o0 = interaction_s_axis, o1 = perpendicular_axis(d_in).
//   op 3  Retarder/polarizer: θ = in0.y, δ = in0.z, S = in1.
//         o0 = linear_retarder S, o1 = linear_polarizer S, o4..7 = retarder, o8..11 = polarizer.
//   op 4  Smooth dielectric: n_int = in0.y, u = in0.z, ω_o = in1, explicit ω_i = in2, lobe = in2.w.
//         o0 = (sampled ω_i, pmf), o1 = (ok, lobe, pmf(0), pmf(1)),
//         o4..7 = mueller(ω_o, sampled ω_i, sampled lobe), o8..11 = mueller(ω_o, in2, in2.w).
//   op 5  Smooth conductor: η̃ = in0.yz, ω_o = in1.  o0 = direction, o4..7 = mueller.
//   op 6  Complex: a = in1.xy, b = in1.zw, φ = in0.y.
//         o0 = (a b, a / b), o1 = (√a, conj a), o2 = (|a|², c_exp_i φ, arg a).
#include "common/kernel.glsl"
#include "polar/complex.glsl"
#include "polar/fresnel.glsl"
#include "polar/stokes.glsl"
#include "polar/retarder.glsl"
#include "bsdf/smooth_dielectric.glsl"
#include "bsdf/smooth_conductor.glsl"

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
    if (op == 0) {
        FresnelAmplitudes f = fresnel_amplitudes(in0.y, in0.zw);
        o[0] = vec4(f.rs, f.rp);
        o[1] = vec4(f.ts, f.tp);
        o[2] = vec4(f.cos_t, fresnel_reflectance(in0.y, in0.zw), 0.0);
        put(4u, fresnel_reflection_mueller(in0.y, in0.zw));
        put(8u, fresnel_transmission_mueller(in0.y, in0.zw));
    } else if (op == 1) {
        vec4 S = vec4(in0.yzw, in1.w);
        float psi = frame_rotation_angle(in1.xyz, in2.xyz, in3.xyz);
        o[0] = stokes_to_frame(S, in1.xyz, in2.xyz, in3.xyz);
        o[1] = vec4(psi, 0.0, 0.0, 0.0);
        o[2] = stokes_rotator(psi) * S;
        put(4u, stokes_rotator(psi));
    } else if (op == 2) {
        o[0] = vec4(interaction_s_axis(in1.xyz, in2.xyz, in3.xyz), 0.0);
        o[1] = vec4(perpendicular_axis(in1.xyz), 0.0);
    } else if (op == 3) {
        mat4 r = linear_retarder(in0.y, in0.z);
        mat4 p = linear_polarizer(in0.y);
        o[0] = r * in1;
        o[1] = p * in1;
        put(4u, r);
        put(8u, p);
    } else if (op == 4) {
        vec3 wi;
        float pmf;
        uint lobe;
        bool ok = smooth_dielectric_sample(in1.xyz, in0.y, in0.z, wi, pmf, lobe);
        o[0] = vec4(wi, pmf);
        o[1] = vec4(ok ? 1.0 : 0.0, float(lobe), smooth_dielectric_pmf(in1.xyz, in0.y, 0u),
                    smooth_dielectric_pmf(in1.xyz, in0.y, 1u));
        put(4u, smooth_dielectric_mueller(in1.xyz, wi, in0.y, lobe));
        put(8u, smooth_dielectric_mueller(in1.xyz, in2.xyz, in0.y, uint(in2.w)));
    } else if (op == 5) {
        o[0] = vec4(smooth_conductor_direction(in1.xyz), 0.0);
        put(4u, smooth_conductor_mueller(in1.xyz, in0.yz));
    } else if (op == 6) {
        vec2 a = in1.xy, b = in1.zw;
        o[0] = vec4(c_mul(a, b), c_div(a, b));
        o[1] = vec4(c_sqrt(a), c_conj(a));
        o[2] = vec4(c_abs2(a), c_exp_i(in0.y), c_arg(a));
    }
    for (uint k = 0u; k < 12u; k++) aux_output[12u * i + k] = o[k];
}
