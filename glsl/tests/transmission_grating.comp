#version 460
// Test kernel for the transmissive grating (bsdf/transmission_grating.glsl and its coated and
// widened forms). Case i reads
// aux_input[8i .. 8i+7] = in[0..7] and writes aux_output[8i .. 8i+7] = o[0..7]. Local frame:
// z = the front normal, exterior η = 1, interior η = n.
//   in0 = (op, λ_nm, n, u.x)   in1 = (transmit, m, 0, u.y)   in2 = (w.xyz, 0)
//   in3 = (ĝ.xy, Λ, H)         in4 = (profile, duty, σ², n_c) in5 = (w₂.xyz, 0)
//   op 0 backward from ω_o = w: o0 = (ok, transmit, m, pmf) of tgrating_sample, o1 = (its ω_i,
//        tgrating_pmf of the sampled branch and order), o2 = (S_R, W_R, S_T, W_T),
//        o3 = (b₀₀ᴿ, b₀₀ᵀ, P(R), tgrating_pmf(in1 branch, in1 order)), o4 = (M₀₀ of the sampled lobe,
//        smooth_dielectric_pmf of the sampled branch, smooth ok, smooth pmf), o5 = (smooth-sampled
//        ω_i (u.x), smooth lobe), o6 = (ω_i,m of the in1 branch and order, its b)
//   op 1 forward from ω_i = w: o0 = (light-side albedo, propagating orders, 0, 0), o1 = (ω_o of the
//        in1 branch and order, ok), o2 = (ê, M₀₀ of its lobe, the branch's split, 0)
//   op 2 Mueller, ω_o = w, ω_i = w₂, in1 branch and order: o0..o3 = the columns of
//        tgrating_bsdf_mueller, o4..o7 = those of smooth_dielectric_mueller (same lobe)
//   pc-sampling's widened orders (bsdf/transmission_grating_pc.glsl), σ² = in4.z:
//   op 3 sample from ω_o = w, u as op 0, v = in5.xy the Gaussian offset: o0 = (ω_i, ok),
//        o1 = (pdf(ω_i), f₀₀(ω_i), weight f₀₀ |cos θ_i| / pdf, transmit), o2 = (ω_i,m, m),
//        o3 = (the coherent delta weight M₀₀ / pmf of that order, its pmf, 0, 0)
//   op 4 probe ω_o = w, ω_i = w₂: o0 = (pdf, f₀₀, 0, 0)
//   in4.w = the coat's index n_c (0: none; ops 3 to 6, coated_transmission_grating.glsl):
//   op 5 coated backward from ω_o = w: o0 = (ok, transmit, m, pmf), o1 = (ω_i, ctgrating_pmf of the
//        drawn lobe), o2 = (ctgrating_pmf of the in1 branch and order, p_top, 0, 0), o3 = (M₀₀ of the
//        drawn lobe, 0, 0, 0)
//   op 6 coated: o0 = (light-side albedo from ω_i = w, escaping orders, 0, 0); the lobe of the in1
//        branch and order for ω_o = w, ω_i = w₂: o1 = its column 0, o2 = (M₁₁, M₂₂, M₃₃, M₀₁)
#include "common/kernel.glsl"
#include "bsdf/transmission_grating_bsdf.glsl"

void main() {
    uint i = thread_index();
    if (i >= push.wave_count) return;
    vec4 inp[8];
    for (uint k = 0u; k < 8u; k++) inp[k] = aux_input[8u * i + k];
    vec4 o[8];
    for (uint k = 0u; k < 8u; k++) o[k] = vec4(0.0);

    int op = test_operation(inp[0].x);
    float lam = inp[0].y, n = inp[0].z;
    vec2 u = vec2(inp[0].w, inp[1].w);
    bool transmit = inp[1].x > 0.5;
    ivec2 mn = ivec2(int(round(inp[1].y)), 0);
    uint lobe = transmit ? SMOOTH_LOBE_TRANSMISSION : SMOOTH_LOBE_REFLECTION;
    vec3 w = inp[2].xyz;
    float nc = inp[4].w > 0.0 ? inp[4].w : 1.0;  // the coat's index (0: none)
    Grating gr;
    gr.a1 = GratingAxis(inp[3].xy, inp[3].z, inp[3].w, uint(inp[4].x), inp[4].y);
    gr.a2 = GratingAxis(vec2(0.0, 1.0), 0.0, 0.0, 0u, 0.5);

    if (op == 0) {
        vec3 wi;
        float pmf;
        bool tr;
        ivec2 smn;
        float p_spec;
        bool ok = tgrating_sample(gr, lam, n, w, u, wi, pmf, tr, smn, p_spec);
        o[0] = vec4(ok ? 1.0 : 0.0, tr ? 1.0 : 0.0, float(smn.x), pmf);
        o[1] = vec4(wi, ok ? tgrating_pmf(gr, lam, n, w, tr, smn) : 0.0);
        float b0r, wr, b0t, wt;
        float sr = tgrating_backward_sums(gr, lam, n, w, false, b0r, wr);
        float st = tgrating_backward_sums(gr, lam, n, w, true, b0t, wt);
        o[2] = vec4(sr, wr, st, wt);
        o[3] = vec4(b0r, b0t, tgrating_reflect_pmf(wr, wt), tgrating_pmf(gr, lam, n, w, transmit, mn));
        float m00 = ok ? fresnel_lobe_mueller(tgrating_lobe(gr, lam, n, w, wi, tr, smn, true))[0][0] : 0.0;
        vec3 swi;
        float spmf;
        uint slobe;
        bool sok = smooth_dielectric_sample(w, n, u.x, swi, spmf, slobe);
        o[4] = vec4(m00, smooth_dielectric_pmf(w, n, tr ? SMOOTH_LOBE_TRANSMISSION : SMOOTH_LOBE_REFLECTION),
                    sok ? 1.0 : 0.0, spmf);
        o[5] = vec4(swi, float(slobe));
        vec3 wim;
        float b = tgrating_backward_b(gr, lam, n, w, transmit, mn, wim);
        o[6] = vec4(wim, b);
    } else if (op == 1) {
        int orders;
        o[0] = vec4(tgrating_albedo(gr, lam, n, w, orders), float(orders), 0.0, 0.0);
        float eta_i = smooth_dielectric_side_index(w, n);
        float eo = transmit ? smooth_dielectric_other_index(w, n) : eta_i;
        vec3 wo;
        bool ok = grating_order_direction(gr, lam, eta_i, eo, transmit, w, mn, wo);
        o[1] = vec4(wo, ok ? 1.0 : 0.0);
        float m00 = ok ? fresnel_lobe_mueller(tgrating_lobe(gr, lam, n, wo, w, transmit, mn, true))[0][0] : 0.0;
        o[2] = vec4(tgrating_efficiency(gr, lam, n, w, transmit, mn), m00, tgrating_split(w, n, transmit), 0.0);
    } else if (op == 2) {
        vec3 wi = inp[5].xyz;
        mat4 M = tgrating_bsdf_mueller(gr, lam, n, 1.0, w, wi, lobe | grating_lobe_bits(mn), false, interaction_s_axis(-wi, w, vec3(1.0, 0.0, 0.0)), 0.0);
        mat4 D = smooth_dielectric_mueller(w, wi, n, lobe);
        for (int k = 0; k < 4; k++) {
            o[k] = M[k];
            o[4 + k] = D[k];
        }
    } else if (op == 3) {
        float var = inp[4].z;
        vec3 wi, wim;
        bool tr;
        ivec2 smn;
        float pmf;
        bool ok = tgrating_pc_sample(gr, lam, n, nc, w, u, inp[5].xy, var, wi, tr, wim, smn, pmf);
        if (ok) {
            float pdf = tgrating_pc_pdf(gr, lam, n, nc, w, wi, var);
            float f = tgrating_orders_mueller(gr, lam, n, nc, w, wi, tr, ivec2(0), interaction_s_axis(-wi, w, vec3(1.0, 0.0, 0.0)),
                                              var)[0][0];
            o[0] = vec4(wi, 1.0);
            o[1] = vec4(pdf, f, pdf > 0.0 ? f * abs(wi.z) / pdf : 0.0, tr ? 1.0 : 0.0);
        }
        o[2] = vec4(wim, float(smn.x));
        if (pmf > 0.0) {
            float m00 = ctgrating_lobe_mueller(gr, lam, n, nc, w, wim, tr, smn, interaction_s_axis(-wim, w, vec3(1.0, 0.0, 0.0)),
                                               true)[0][0];
            o[3] = vec4(m00 / pmf, pmf, 0.0, 0.0);
        }
    } else if (op == 4) {
        float var = inp[4].z;
        vec3 wi = inp[5].xyz;
        o[0] = vec4(tgrating_pc_pdf(gr, lam, n, nc, w, wi, var),
                    tgrating_orders_mueller(gr, lam, n, nc, w, wi, false, ivec2(0), interaction_s_axis(-wi, w, vec3(1.0, 0.0, 0.0)),
                                            var)[0][0],
                    0.0, 0.0);
    } else if (op == 5) {
        vec3 wi;
        float pmf;
        bool tr;
        ivec2 smn;
        bool ok = ctgrating_sample(gr, lam, n, nc, w, u, wi, pmf, tr, smn);
        o[0] = vec4(ok ? 1.0 : 0.0, tr ? 1.0 : 0.0, float(smn.x), pmf);
        o[1] = vec4(wi, ok ? ctgrating_pmf(gr, lam, n, nc, w, tr, smn) : 0.0);
        o[2] = vec4(ctgrating_pmf(gr, lam, n, nc, w, transmit, mn), ctgrating_top_pmf(w, nc), 0.0, 0.0);
        o[3] = vec4(ok ? ctgrating_lobe_mueller(gr, lam, n, nc, w, wi, tr, smn, interaction_s_axis(-wi, w, vec3(1.0, 0.0, 0.0)),
                                                true)[0][0]
                       : 0.0,
                    0.0, 0.0, 0.0);
    } else if (op == 6) {
        int orders;
        o[0] = vec4(ctgrating_albedo(gr, lam, n, nc, w, orders), float(orders), 0.0, 0.0);
        vec3 wi = inp[5].xyz;
        mat4 M = ctgrating_lobe_mueller(gr, lam, n, nc, w, wi, transmit, mn, interaction_s_axis(-wi, w, vec3(1.0, 0.0, 0.0)), true);
        o[1] = M[0];
        o[2] = vec4(M[1][1], M[2][2], M[3][3], M[1][0]);
    }
    for (uint k = 0u; k < 8u; k++) aux_output[8u * i + k] = o[k];
}
