#version 460
// Test kernel for pc-sampling's widened grating orders (bsdf/grating_pc.glsl), 1D gratings. Case i
// reads aux_input[5i .. 5i+4] = in[0..4] and writes aux_output[4i .. 4i+3] = o[0..3].
//   in0 = (op, λ_nm, n_c (0: bare), σ²)   in1 = (ω_o.xyz, u)   in2 = (ĝ.xy, Λ, H)
//   in3 = (profile, base η.re, η.im, 0)   in4 = (v.xy, 0, 0)
//   op 0 sample: u picks the order, v the Gaussian offset; o0 = (ω_i, ok), o1 = (pdf(ω_i),
//        f₀₀(ω_i), weight f₀₀ cos θ_i / pdf, pmf of the order), o2 = (ω_i,mn, m),
//        o3 = (the coherent delta weight of that order, 0, 0, 0)
//   op 1 probe at ω_i = (v, √(1 − |v|²)): o0 = (pdf, f₀₀, G (bare only), 0)
#include "common/kernel.glsl"
#include "bsdf/grating_pc.glsl"

void main() {
    uint i = thread_index();
    if (i >= push.wave_count) return;
    vec4 inp[5];
    for (uint k = 0u; k < 5u; k++) inp[k] = aux_input[5u * i + k];
    vec4 o[4];
    for (uint k = 0u; k < 4u; k++) o[k] = vec4(0.0);

    int op = test_operation(inp[0].x);
    float lam = inp[0].y, nc = inp[0].z, var = inp[0].w;
    vec3 wo = inp[1].xyz;
    Grating gr;
    gr.a1 = GratingAxis(inp[2].xy, inp[2].z, inp[2].w, uint(inp[3].x), 0.5);
    gr.a2 = GratingAxis(vec2(0.0, 1.0), 0.0, 0.0, 0u, 0.5);
    vec2 eta = inp[3].yz;
    bool coated = nc > 0.0;

    if (op == 0) {
        float u = inp[1].w;
        vec2 u2 = inp[4].xy;
        ivec2 mn = ivec2(0);
        vec3 wi_m;
        float pmf = 0.0;
        bool ok;
        if (coated) {
            ok = coated_grating_sample(gr, lam, nc, wo, u, mn, wi_m, pmf);
        } else {
            float b0;
            float S = grating_backward_sum(gr, lam, 1.0, 1.0, false, wo, b0);
            float b, weight;
            ok = grating_sample_order_given(gr, lam, 1.0, 1.0, false, wo, u, grating_robust_p0(b0, S), S, b0, mn, wi_m,
                                            pmf, b, weight);
        }
        vec3 wi = vec3(0.0);
        if (ok) ok = grating_pc_perturb(wi_m, u2, var, wi);
        if (ok) {
            float pdf = grating_pc_pdf(gr, lam, nc, wo, wi, var);
            float f = grating_pc_mueller(gr, lam, nc, eta, wo, wi, interaction_s_axis(-wi, wo, vec3(1.0, 0.0, 0.0)), var)[0][0];
            o[0] = vec4(wi, 1.0);
            o[1] = vec4(pdf, f, pdf > 0.0 ? f * wi.z / pdf : 0.0, pmf);
        }
        o[2] = vec4(wi_m, float(mn.x));
        // The coherent (delta) weight of the drawn order: b_m F₀₀ / p_m (bare), M₀₀ / p_m (coated).
        if (pmf > 0.0) {
            vec3 s_ax = interaction_s_axis(-wi_m, wo, vec3(1.0, 0.0, 0.0));
            float m00 = coated ? coated_grating_mueller(gr, lam, nc, eta, wo, wi_m, mn, s_ax, false)[0][0]
                               : grating_efficiency(gr, lam, 1.0, 1.0, false, wi_m, mn) *
                                     grating_order_f00(grating_order_lobe(wi_m, wo, 1.0, eta, false, 1.0, 1.0));
            o[3] = vec4(m00 / pmf, 0.0, 0.0, 0.0);
        }
    } else if (op == 1) {
        vec2 xy = inp[4].xy;
        vec3 wi = vec3(xy, sqrt(max(0.0, 1.0 - dot(xy, xy))));
        float pdf = grating_pc_pdf(gr, lam, nc, wo, wi, var);
        float f = grating_pc_mueller(gr, lam, nc, eta, wo, wi, interaction_s_axis(-wi, wo, vec3(1.0, 0.0, 0.0)), var)[0][0];
        o[0] = vec4(pdf, f, coated ? 0.0 : grating_pc_gain(gr, lam, wo, wi, var), 0.0);
    }
    for (uint k = 0u; k < 4u; k++) aux_output[4u * i + k] = o[k];
}
