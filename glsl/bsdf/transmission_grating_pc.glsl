// pc-sampling's widened transmission-grating orders (docs/PHYSICS.md §6.6 "Partially-coherent form",
// §5.5; the reflective grating's are bsdf/grating_pc.glsl). Under pc-sampling's global coherence
// bound each order m of either branch (reflection or transmission, fixed by the sides of ω_i and
// ω_o) becomes a Gaussian lobe about the incident direction ω_i,m(ω_o) that the order maps onto ω_o:
//     f_pc(ω_i, ω_o) = Σ_m M_m(ω_i, ω_o) · N₂(ω_i,xy − ω_i,m,xy ; σ² I)          [sr⁻¹],
// M_m the delta order's lobe (ê_m(λ, ω_i) × M_R or M_T in radiance form, transmission_grating.glsl)
// at the actual pair. With order m's tangential relation η_i ω_i,xy + η_o ω_o,xy = s_m (η_i, η_o the
// indices of the sides of ω_i, ω_o; s_m = m (λ_v/Λ) ĝ), ω_i,xy − ω_i,m,xy = (c − s_m)/η_i with
// c = η_i ω_i,xy + η_o ω_o,xy. Since |cos θ_i| dω_i = dω_i,xy on a hemisphere,
// ∫ f_pc |cos θ_i| dω_i = Σ_m M_m: the delta weights, to the variation of M_m across the lobe.
// σ² = C_src Ω_g/(4π²) is the bound's spread in direction cosines of the incident medium [A: as
// for the Harvey–Shack pc lobes, pc_sampling_sigma, whose Σ_surf uses the medium's wavelength;
// the tangential wavevector spread is then η_i σ k_v]. M_T's cos θ_t is the Snell cosine at ω_i
// (tgrating_lobe with delta = false): ω_o is no longer the m = 0 partner.
// Sampling (backward): the branch and order from the coherent sampler (ctgrating_sample), then
// ω_i,xy = ω_i,m,xy + σ z, z ~ N(0, I), on ω_i,m's side; the solid-angle pdf is
//     p(ω_i) = |cos θ_i| · P(branch) · Σ_m p_m N₂(ω_i,xy − ω_i,m,xy ; σ² I)
// over the branch of ω_i's side, every order reaching ω_o summed (tgrating_backward_sums_at).
// Under a coat (coated_transmission_grating.glsl) the lobes are the composite order lobes, the top
// reflection rides on the widened (0, 0) lobe [A: a flat-surface reflection widened with the order
// it shares], and the mixture counts the top's draw and only the orders that can leave the coat;
// c and ω_i,m are air / substrate quantities, which the coat leaves unchanged.
// Local frame as transmission_grating.glsl: z = the front normal, exterior η = 1, interior η = n.
#ifndef GLINT_BSDF_TRANSMISSION_GRATING_PC_GLSL
#define GLINT_BSDF_TRANSMISSION_GRATING_PC_GLSL
#include "bsdf/coated_transmission_grating.glsl"
#include "bsdf/grating_pc.glsl"

// The recorded delta order (var ≤ 0: order `recorded` of the branch `transmit`) or the widened
// orders' sum f_pc (var > 0: branch from the sides, every order whose lobe reaches ω_i), under a
// coat of index nc (1: none), as a Mueller matrix in the interaction frames with the s axis s_axis;
// one function so that a kernel inlines one copy of the order lobe.
mat4 tgrating_orders_mueller(Grating gr, float lambda_nm, float n, float nc, vec3 wo, vec3 wi, bool transmit,
                             ivec2 recorded, vec3 s_axis, float var) {
    ivec2 lo = recorded, hi = recorded;
    vec2 c = vec2(0.0);
    float eta_i = smooth_dielectric_side_index(wi, n);
    bool widened = var > 0.0;
    if (widened) {
        if (wo.z == 0.0 || wi.z == 0.0) return mat4(0.0);
        transmit = wo.z * wi.z < 0.0;
        c = eta_i * wi.xy + smooth_dielectric_side_index(wo, n) * wo.xy;
        grating_pc_window(gr, lambda_nm, c, eta_i * eta_i * var, lo, hi);
    }
    mat4 M = mat4(0.0);
    for (int m = lo.x; m <= hi.x; m++) {
        for (int k = lo.y; k <= hi.y; k++) {
            ivec2 mn = ivec2(m, k);
            float w = widened ? grating_pc_gauss((c - grating_order_shift(gr, lambda_nm, mn)) / eta_i, var) : 1.0;
            if (w > 0.0) M += w * ctgrating_lobe_mueller(gr, lambda_nm, n, nc, wo, wi, transmit, mn, s_axis, !widened);
        }
    }
    return M;
}

// Solid-angle pdf of the widened backward sampler (header) at ω_i, under a coat of index nc.
float tgrating_pc_pdf(Grating gr, float lambda_nm, float n, float nc, vec3 wo, vec3 wi, float var) {
    if (wo.z == 0.0 || wi.z == 0.0 || !(var > 0.0)) return 0.0;
    bool transmit = wo.z * wi.z < 0.0;
    vec2 cf = ctgrating_coat_frame(lambda_nm, n, nc);
    // The coat-frame mixture: an air-side ω_i is ω′_i = ω_i,xy / n_c in the coat, where
    // N₂(ω_i,xy − ω_i,m,xy; σ²) = N₂(ω′_i,xy − ω′_i,m,xy; σ²/n_c²) / n_c².
    bool coat_i = wi.z > 0.0 && nc != 1.0;
    float sc = coat_i ? 1.0 / (nc * nc) : 1.0;
    vec2 Ss, b0s, Ws;
    float unused, A, N0;
    tgrating_both_sums(gr, cf.x, cf.y, ctgrating_coat_dir(wo, nc), transmit, ivec2(0), ctgrating_coat_dir(wi, nc),
                       var * sc, nc, Ss, b0s, Ws, unused, A, N0);
    float mix = 0.0;
    if (Ws.x + Ws.y > 0.0) {
        float pr = tgrating_reflect_pmf(Ws.x, Ws.y);
        float pb = transmit ? 1.0 - pr : pr;
        float S = transmit ? Ss.y : Ss.x, b0 = transmit ? b0s.y : b0s.x;
        if (S > 0.0) mix = pb * sc * grating_pc_order_mixture(grating_robust_p0(b0, S), N0, A, S, b0);
    }
    float pt = ctgrating_top_pmf(wo, nc);
    mix = (1.0 - pt) * mix;
    if (!transmit && pt > 0.0) mix += pt * grating_pc_gauss(wi.xy + wo.xy, var);  // the top's mirror draw
    return mix * abs(wi.z);
}

// The widened draw: the coherent sampler's lobe, ω_i,m perturbed by σ z on its side (u as
// ctgrating_sample, v the Gaussian offset); wi_m, mn, pmf: the coherent draw. False if nothing
// reaches ω_o or the perturbed direction leaves the hemisphere.
bool tgrating_pc_sample(Grating gr, float lambda_nm, float n, float nc, vec3 wo, vec2 u, vec2 v, float var,
                        out vec3 wi, out bool transmit, out vec3 wi_m, out ivec2 mn, out float pmf) {
    wi = vec3(0.0, 0.0, 1.0);
    if (!ctgrating_sample(gr, lambda_nm, n, nc, wo, u, wi_m, pmf, transmit, mn)) return false;
    vec3 up = vec3(wi_m.xy, abs(wi_m.z));
    if (!grating_pc_perturb(up, v, var, wi)) return false;
    if (wi_m.z < 0.0) wi.z = -wi.z;
    return wi.z != 0.0;
}
#endif
