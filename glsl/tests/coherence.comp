#version 460
// Test kernel for the bundle coherence bookkeeping (plt/coherence.glsl, docs/PHYSICS.md §5).
// Case i reads aux_input[4i .. 4i+3] = (in0..in3), in0.x = op code; writes aux_output[4i .. 4i+3].
//   op 0  Frame rotation: dir = in0.yzw, D = in1.xyz, x_from = in2, x_to = in3.  o0 = D′.
//   op 1  Interface: d_in = in1.xyz, d_out = in2.xyz, n = in3.xyz, D = (in1.w, in2.w, in3.w),
//         λ_o/λ_i = in0.y; frame ŝ from interaction_s_axis with the bundle x̂ = (0.3, 0.9, 0.1).
//         o0 = P as (P11, P21, P12, P22), o1 = D_o, o2 = ŝ,
//         o3 = Σ_surf with Θ⁻¹ = D (λ_med = 1) in the tangent basis (x̂, ŷ).
//   op 2  Sources: Ω = in0.y, C_src = in0.z, Ω_max = in0.w, a = in1.x, r₁ = in1.y, Δ = in1.z.
//         o0 = coherence_source_distant, o1 = coherence_source_area,
//         o2 = coherence_propagate(o1, r₁, Δ).
//   op 3  Mutual coherence: D = in1.xyz, v = in2.xy, λ = in2.z.  o0.x = μ(v).
#include "common/kernel.glsl"
#include "polar/stokes.glsl"
#include "plt/coherence.glsl"

void main() {
    uint i = thread_index();
    if (i >= push.wave_count) return;
    vec4 in0 = aux_input[4u * i], in1 = aux_input[4u * i + 1u];
    vec4 in2 = aux_input[4u * i + 2u], in3 = aux_input[4u * i + 3u];
    vec4 o0 = vec4(0.0), o1 = vec4(0.0), o2 = vec4(0.0), o3 = vec4(0.0);
    int op = int(in0.x);
    if (op == 0) {
        o0.xyz = coherence_to_frame(in1.xyz, in2.xyz, in3.xyz, in0.yzw);
    } else if (op == 1) {
        vec3 d_in = in1.xyz, d_out = in2.xyz, n = in3.xyz;
        vec3 D = vec3(in1.w, in2.w, in3.w);
        vec3 s = interaction_s_axis(d_in, d_out, normalize(vec3(0.3, 0.9, 0.1)));
        mat2 P = coherence_transfer(d_in, d_out, s, n);
        o0 = vec4(P[0], P[1]);
        o1.xyz = coherence_transform(D, P, in0.y);
        o2.xyz = s;
        o3.xyz = coherence_sigma_surf(coherence_theta_inv(D, 1.0), s, cross(d_in, s), vec3(1.0, 0.0, 0.0), vec3(0.0, 1.0, 0.0));
    } else if (op == 2) {
        o0.xyz = coherence_source_distant(in0.y, in0.z, in0.w);
        o1.xyz = coherence_source_area(in1.x, in1.y, in0.z, in0.w);
        o2.xyz = coherence_propagate(o1.xyz, in1.y, in1.z);
    } else if (op == 3) {
        o0.x = coherence_mutual(in1.xyz, in2.z, in2.xy);
    }
    aux_output[4u * i] = o0;
    aux_output[4u * i + 1u] = o1;
    aux_output[4u * i + 2u] = o2;
    aux_output[4u * i + 3u] = o3;
}
