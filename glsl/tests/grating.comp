#version 460
// Test kernel for the grating building blocks (bsdf/grating.glsl). Case i reads
// aux_input[8i .. 8i+7] = in[0..7] and writes aux_output[8i .. 8i+7] = o[0..7].
//   in0 = (op, λ_nm, η_i, η_t)   in1 = (transmit, m, n, u)   in2 = (w.xyz, p0)
//   in3 = (ĝ₁.xy, Λ₁, H₁)        in4 = (profile₁, duty₁, profile₂, duty₂)   in5 = (ĝ₂.xy, Λ₂, H₂)
//   in6 = (Fresnel η.re, η.im, Ω, cos)   in7 = (x or a, lo, hi, 0)
//   op 0 directions: o0 = (forward order dir from w, ok), o1 = (m range, n range for m)
//   op 1 efficiency at ω_i = w: o0 = (raw, renormalised, propagating sum, phase factor)
//   op 2 backward: o0 = (b_mn, S, b₀₀, pmf(mn; p0)), o1 = (sampled m, n, pmf, weight),
//        o2 = (sampled ω_i, b), o3 = (lobe kind, scale, cos_i, cos_t), o4 = (F₀₀ of the
//        weight lobe, dispersive(sampled), ok, ω_i,mn.z), o5 = (ω_i,mn from grating_backward_b, ok)
//   op 3 Bessel: o0 = (J_m(x), Σ_{k=lo..hi} J_k(x)², 0, 0)   (m = in1.y, x = in7.x)
//   op 4 axis efficiency (axis 1) at signed phase a = in7.x: o0 = (e_m, Σ_{lo..hi} e, 0, 0)
//   op 5 light-side sample from ω_i = w: o0 = (m, n, pmf, ok), o1 = (ω_o, 0)
//   op 6 PC width: o0 = (grating_pc_sigma_dc(Ω, cos), 0, 0)
//   op 7 coated backward (coat index n_c = η_i, base η = in6.xy, ω_o = w): o0 = (b_mn, S, b₀₀,
//        pmf(mn)), o1 = (sampled m, n, pmf, ok), o2 = (sampled ω_i, M₀₀ of its lobe),
//        o3 = (ω′_i,mn in the coat, b_mn > 0)
//   op 8 coated Mueller (ω_o = w, ω_i = in7.xyz, order mn; s axis = interaction_s_axis(−ω_i, ω_o, x̂)):
//        o0..o3 = the columns of M, o4 = (light-side albedo from ω_i, 0, 0, 0)
#include "common/kernel.glsl"
#define GLINT_GRATING_CROSSED
#include "bsdf/coated_grating.glsl"

void main() {
    uint i = thread_index();
    if (i >= push.wave_count) return;
    vec4 inp[8];
    for (uint k = 0u; k < 8u; k++) inp[k] = aux_input[8u * i + k];
    vec4 o[8];
    for (uint k = 0u; k < 8u; k++) o[k] = vec4(0.0);

    int op = test_operation(inp[0].x);
    float lam = inp[0].y, eta_i = inp[0].z, eta_t = inp[0].w;
    bool transmit = inp[1].x > 0.5;
    ivec2 mn = ivec2(int(round(inp[1].y)), int(round(inp[1].z)));
    float u = inp[1].w;
    vec3 w = inp[2].xyz;
    float p0 = inp[2].w;
    Grating gr;
    gr.a1.g = inp[3].xy;
    gr.a1.period_um = inp[3].z;
    gr.a1.height_um = inp[3].w;
    gr.a1.profile = uint(inp[4].x);
    gr.a1.duty = inp[4].y;
    gr.a2.profile = uint(inp[4].z);
    gr.a2.duty = inp[4].w;
    gr.a2.g = inp[5].xy;
    gr.a2.period_um = inp[5].z;
    gr.a2.height_um = inp[5].w;
    float eo = transmit ? eta_t : eta_i;

    if (op == 0) {
        vec3 d;
        bool ok = grating_order_direction(gr, lam, eta_i, eo, transmit, w, mn, d);
        o[0] = vec4(d, ok ? 1.0 : 0.0);
        ivec2 mr = grating_m_range(gr, lam, eta_i, eo, w);
        ivec2 nr = grating_n_range(gr, lam, eta_i, eo, w, mn.x);
        o[1] = vec4(mr, nr);
    } else if (op == 1) {
        o[0] = vec4(grating_efficiency_raw(gr, lam, eta_i, eta_t, transmit, w, mn),
                    grating_efficiency(gr, lam, eta_i, eta_t, transmit, w, mn),
                    grating_propagating_sum(gr, lam, eta_i, eta_t, transmit, w),
                    grating_phase_factor(lam, eta_i, eta_t, transmit, w));
    } else if (op == 2) {
        float b0;
        float S = grating_backward_sum(gr, lam, eta_i, eta_t, transmit, w, b0);
        vec3 wim;
        float b = grating_backward_b(gr, lam, eta_i, eta_t, transmit, w, mn, wim);
        o[0] = vec4(b, S, b0, grating_order_pmf(gr, lam, eta_i, eta_t, transmit, w, p0, mn));
        ivec2 smn;
        vec3 wi;
        float pmf, bs, weight;
        bool ok = grating_sample_order(gr, lam, eta_i, eta_t, transmit, w, u, p0, smn, wi, pmf, bs, weight);
        o[1] = vec4(vec2(smn), pmf, weight);
        o[2] = vec4(wi, bs);
        FresnelLobe l = grating_order_lobe(wi, w, weight, inp[6].xy, transmit, eta_i, eta_t);
        o[3] = vec4(float(l.kind), l.scale, l.cos_i, l.cos_t);
        o[4] = vec4(ok ? grating_order_f00(l) : 0.0, grating_order_dispersive(smn) ? 1.0 : 0.0, ok ? 1.0 : 0.0,
                    wim.z);
        o[5] = vec4(wim, b > 0.0 ? 1.0 : 0.0);
    } else if (op == 3) {
        float s;
        float j = grating_bessel_pass(abs(inp[7].x), mn.x, int(inp[7].y), int(inp[7].z), s);
        o[0] = vec4(grating_bessel_j(mn.x, inp[7].x), s, j, 0.0);
    } else if (op == 4) {
        float a = inp[7].x;
        o[0] = vec4(grating_axis_efficiency(gr.a1, a, mn.x),
                    grating_axis_efficiency_sum(gr.a1, a, int(inp[7].y), int(inp[7].z)), 0.0, 0.0);
    } else if (op == 5) {
        ivec2 smn;
        vec3 wo;
        float pmf;
        bool ok = grating_sample_order_forward(gr, lam, eta_i, eta_t, transmit, w, u, smn, wo, pmf);
        o[0] = vec4(vec2(smn), pmf, ok ? 1.0 : 0.0);
        o[1] = vec4(wo, 0.0);
    } else if (op == 6) {
        o[0] = vec4(grating_pc_sigma_dc(inp[6].z, inp[6].w), 0.0, 0.0);
    } else if (op == 7) {
        float nc = eta_i;
        float b0;
        float S = coated_grating_backward_sum(gr, lam, nc, w, b0);
        vec3 wic;
        float b = coated_grating_backward_b(gr, lam, nc, w, mn, wic);
        o[0] = vec4(b, S, b0, coated_grating_pmf(gr, lam, nc, w, mn));
        ivec2 smn;
        vec3 wi;
        float pmf;
        bool ok = coated_grating_sample(gr, lam, nc, w, u, smn, wi, pmf);
        o[1] = vec4(vec2(smn), pmf, ok ? 1.0 : 0.0);
        mat4 M = coated_grating_mueller(gr, lam, nc, inp[6].xy, w, wi, smn,
                                        interaction_s_axis(-wi, w, vec3(1.0, 0.0, 0.0)), false);
        o[2] = vec4(wi, ok ? M[0][0] : 0.0);
        o[3] = vec4(wic, b > 0.0 ? 1.0 : 0.0);
    } else if (op == 8) {
        float nc = eta_i;
        vec3 wi = inp[7].xyz;
        mat4 M = coated_grating_mueller(gr, lam, nc, inp[6].xy, w, wi, mn,
                                        interaction_s_axis(-wi, w, vec3(1.0, 0.0, 0.0)), false);
        for (int k = 0; k < 4; k++) o[k] = M[k];
        o[4] = vec4(coated_grating_albedo(gr, lam, nc, inp[6].xy, wi), 0.0, 0.0, 0.0);
    }
    for (uint k = 0u; k < 8u; k++) aux_output[8u * i + k] = o[k];
}
