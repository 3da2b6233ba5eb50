// Transmissive grating: a 1D diffraction grating on a smooth dielectric interface, reflecting and
// transmitting delta orders (docs/PHYSICS.md §6.6 orders and efficiencies, §6.1 the interface, §6.8
// faces, §2.2 dispersive deltas). Scene material `type = "grating"`, `transmissive = true`
// (flag MATERIAL_GRATING_TRANSMISSIVE).
//
// Local frame as the smooth dielectric (smooth_dielectric.glsl): z = the FRONT normal, never
// flipped; the exterior (z ≥ 0) has η = 1, the interior η = n. ω_i, ω_o point away from the
// surface and either may lie inside. Light arriving along −ω_i (side index η_i, other side η_x):
//   reflection order m:    ê^R_m(λ, ω_i) · M_R(cos θ_i, η_x/η_i),
//                          η_i ω_o,xy = −η_i ω_i,xy + m (λ_v/Λ) ĝ          (ω_o on the ω_i side)
//   transmission order m:  ê^T_m(λ, ω_i) · M_T(cos θ_i, cos θ_t, η_x/η_i),
//                          η_x ω_o,xy = −η_i ω_i,xy + m (λ_v/Λ) ĝ          (ω_o on the other side)
// ê^R uses the reflection phase a = −2 k_v η_i cos θ_i H, ê^T the transmission phase
// a = k_v (η_x |cos θ_t| − η_i cos θ_i) H with θ_t the Snell (m = 0) direction (§6.6 table,
// grating.glsl), each renormalised over its own propagating set (§6.6 [D/A]). M_T is the radiance
// form with (η_x/η_i)², as smooth_dielectric_lobe: every order map ω_i,xy ↦ ω_o,xy above has the
// Jacobian (η_i/η_x)² of refraction, so the delta in ω_i (§6 delta notation) carries the same
// radiance factor for every order [D].
//
// Fresnel split [A]: both order sets share the flat interface's split at ω_i, F = ½(R_s + R_p)
// (cos θ_i) and 1 − F (the reference's cos θ_i choice, §6.6), so the light-side albedo is
// F Σ ê^R + (1 − F) Σ ê^T = 1 (lossless, to rounding). The reflective grating's half-vector
// Fresnel (grating_order_lobe) is NOT used here: with two separately renormalised sets it creates
// energy, Σ M₀₀ = 1.008 at θ_i = 30° and 1.63 at 87° (sinusoid, Λ = 0.8 µm, h = 50–200 nm,
// λ = 400–550 nm, air → n = 1.5; the generalized half vector of a diffracted transmitted order is
// far less grazing than ω_i, so its T is far above 1 − F).
// Total internal reflection [A]: where the m = 0 refraction from ω_i is evanescent (inside, beyond
// the critical angle), F = 1 and the transmitted set is empty: the screen's transmission phase is
// defined by the Snell direction, which does not exist. (Out-coupling of trapped light by m ≠ 0
// orders, as in waveguide gratings, is outside this model.)
// Faces: the height profile h(u) is measured along +z (toward the exterior); seen from inside it is
// −h, so the phase changes sign (only the sawtooth's blaze direction depends on it).
// Zero depth: only m = 0 propagates with ê = 1, and the lobes, Fresnel factors and pmfs are the
// smooth dielectric's (tests/it/grating/transmission.rs).
//
// Backward sampling (sample stage, §4, §6.6 "Sampling in the sample stage") for a known ω_o:
//   branch:  P(R) = W_R/(W_R + W_T), W_R = Σ_m b^R_m F(ω^R_i,m), W_T = Σ_m b^T_m (1 − F(ω^T_i,m))
//            (for m = 0 as 1 − F(ω_o), equal by reciprocity),
//            b_m = ê_m(λ, ω_i,m) at the incident direction that order m maps onto ω_o (its own
//            phase and propagating set), F at that ω_i,m [D]. At zero depth W_R = F(ω_o) and
//            W_T = 1 − F(ω_o) (reciprocity): the smooth dielectric's choice. Unlike P(R) = F(ω_o),
//            it also reaches the transmitted orders that land inside beyond the critical angle
//            (|η_x ω_o,xy| > 1 is reachable from outside when m ≠ 0).
//   order:   within the branch pmf b_m/S with the λ₀-robust P(m = 0) = clamp(b₀/S, 0.05, 0.95)
//            (grating_robust_p0, §2.2), so the four-wavelength m = 0 lobes keep a pmf ≥ 0.05 P(branch).
// The recorded lobe: SMOOTH_LOBE_REFLECTION / _TRANSMISSION (= LOBE_REFLECTION / _TRANSMISSION) |
// order bits (grating_lobe_bits); the caller adds LOBE_DELTA_BIT. Orders m ≠ 0 are dispersive
// deltas (§2.2); so is the m = 0 transmission through a dispersive n (solve.comp path_models).
// Modes: sample-solve and coherent use these delta orders (sample-solve's partial coherence acts
// through the solve's D transform, §5.5); pc-sampling widens them into lobes under its global
// bound (transmission_grating_pc.glsl); ray-optics uses the smooth dielectric (order bits (0, 0)).
// Entry points: transmission_grating_bsdf.glsl.
#ifndef GLINT_BSDF_TRANSMISSION_GRATING_GLSL
#define GLINT_BSDF_TRANSMISSION_GRATING_GLSL
#include "spectral/spectrum.glsl"
#include "bsdf/grating_bsdf.glsl"
#include "bsdf/smooth_dielectric.glsl"

// The grating as seen from the side of w: heights negated inside (h measured along +z).
Grating tgrating_side(Grating gr, vec3 w) {
    if (w.z < 0.0) {
        gr.a1.height_um = -gr.a1.height_um;
        gr.a2.height_um = -gr.a2.height_um;
    }
    return gr;
}

// The m = 0 refraction from w is evanescent (TIR): no transmitted orders (see above [A]).
bool tgrating_tir(vec3 w, float n) {
    float eta_i = smooth_dielectric_side_index(w, n), eta_x = smooth_dielectric_other_index(w, n);
    return fresnel_is_tir(abs(w.z), vec2(eta_x / eta_i, 0.0));
}

// Power share of a branch at ω_i: F(cos θ_i) for reflection, 1 − F for transmission (0 under TIR).
float tgrating_split(vec3 wi, float n, bool transmit) {
    float eta_i = smooth_dielectric_side_index(wi, n), eta_x = smooth_dielectric_other_index(wi, n);
    float F = fresnel_reflectance(abs(wi.z), vec2(eta_x / eta_i, 0.0));
    return transmit ? 1.0 - F : F;
}

// ê_m(λ, ω_i) of one branch: the reflection or transmission phase of the side of ω_i, renormalised
// over that branch's orders propagating from ω_i (0 if evanescent; transmission: 0 under TIR).
float tgrating_efficiency(Grating gr, float lambda_nm, float n, vec3 wi, bool transmit, ivec2 mn) {
    if (transmit && tgrating_tir(wi, n)) return 0.0;
    float eta_i = smooth_dielectric_side_index(wi, n);
    float eta_t = transmit ? smooth_dielectric_other_index(wi, n) : eta_i;
    // The forward model of grating.glsl is written for ω_i on +z; it depends on |ω_i.z| only.
    return grating_efficiency(tgrating_side(gr, wi), lambda_nm, eta_i, eta_t, transmit, vec3(wi.xy, abs(wi.z)), mn);
}

// Indices (η_o, η_i) of ω_o's side and of the branch's incident side.
vec2 tgrating_backward_indices(vec3 wo, float n, bool transmit) {
    float eta_o = smooth_dielectric_side_index(wo, n);
    return vec2(eta_o, transmit ? smooth_dielectric_other_index(wo, n) : eta_o);
}

// The ω_i that order mn of the branch maps onto ω_o (the grating equation solved for ω_i,
// grating_order_direction); false if evanescent. Order (0, 0) is built as smooth_dielectric_sample
// builds its mirror and refraction: the same directions in exact arithmetic [D], and exact at
// grazing ω_o, where z = √(1 − |xy|²) loses f32 precision (F(ω_i) then differed by 7e-6 at 89.5°).
bool tgrating_backward_direction(Grating gr, float lambda_nm, float n, vec3 wo, bool transmit, ivec2 mn, out vec3 wi) {
    vec2 e = tgrating_backward_indices(wo, n, transmit);
    if (grating_order_dispersive(mn)) return grating_order_direction(gr, lambda_nm, e.x, e.y, transmit, wo, mn, wi);
    wi = vec3(-wo.xy, wo.z);
    if (!transmit) return true;
    wi = vec3(0.0);
    if (tgrating_tir(wo, n)) return false;  // no refraction reaches ω_o beyond the critical angle
    float z = fresnel_cos_t(abs(wo.z), vec2(e.y / e.x, 0.0)).x;
    wi = normalize(vec3(-(e.x / e.y) * wo.xy, wo.z > 0.0 ? -z : z));
    return true;
}

// b_m of the backward sampler: ê_m(λ, ω_i,m) at the ω_i,m that order mn of the branch maps onto
// ω_o; wi_m receives it.
float tgrating_backward_b(Grating gr, float lambda_nm, float n, vec3 wo, bool transmit, ivec2 mn, out vec3 wi_m) {
    if (!tgrating_backward_direction(gr, lambda_nm, n, wo, transmit, mn, wi_m)) return 0.0;
    return tgrating_efficiency(gr, lambda_nm, n, wi_m, transmit, mn);
}

// One branch's sums over the orders reaching ω_o: returns S = Σ b_m; b₀₀, W = Σ b_m × split, and
// b of the order `target` (0 if unreachable; the pmf's, in the same pass). With var > 0, also the
// widened sampler's order mixture at the probe ω_i (transmission_grating_pc.glsl) when it lies on
// this branch's side: A = Σ_{m ≠ 0} b_m N₂(ω_i,xy − ω_i,m,xy; var), N0 = N₂ of order 0, over the
// orders whose ω_i,m can come from outside a coat of index nc (exterior side: |nc ω_i,m,xy| < 1;
// nc = 1: every order).
float tgrating_backward_sums_at(Grating gr, float lambda_nm, float n, vec3 wo, bool transmit, ivec2 target,
                                vec3 wi_probe, float var, float nc, out float b0, out float W, out float b_target,
                                out float A, out float N0) {
    vec2 e = tgrating_backward_indices(wo, n, transmit);
    ivec2 mr = grating_m_range(gr, lambda_nm, e.x, e.y, wo);
    float s = 0.0;
    b0 = 0.0;
    W = 0.0;
    b_target = 0.0;
    A = 0.0;
    N0 = 0.0;
    bool probe = var > 0.0 && (transmit ? wo.z * wi_probe.z < 0.0 : wo.z * wi_probe.z > 0.0);
    for (int m = mr.x; m <= mr.y; m++) {
        ivec2 nr = grating_n_range(gr, lambda_nm, e.x, e.y, wo, m);
        for (int k = nr.x; k <= nr.y; k++) {
            vec3 wi;
            float b = tgrating_backward_b(gr, lambda_nm, n, wo, transmit, ivec2(m, k), wi);
            bool dispersive = grating_order_dispersive(ivec2(m, k));
            if (!dispersive) b0 = b;
            if (ivec2(m, k) == target) b_target = b;
            s += b;
            // The m = 0 refraction's split is taken at ω_o, 1 − F(ω_o) (= 1 − F(ω_i) by reciprocity, §6.1
            // smooth_dielectric_fresnel): F(ω_i) inside near the critical angle recomputes the grazing
            // cosine in f32 (4.7e-5 off at ω_o 89.5° from the normal).
            float split = transmit && !dispersive ? 1.0 - smooth_dielectric_fresnel(wo, n) : tgrating_split(wi, n, transmit);
            W += b * split;
            if (probe && b > 0.0 && (wi.z < 0.0 || grating_propagates(nc * wi.xy))) {
                float g = grating_pc_gauss(wi_probe.xy - wi.xy, var);
                if (dispersive) {
                    A += g * b;
                } else {
                    N0 = g;
                }
            }
        }
    }
    return s;
}

float tgrating_backward_sums(Grating gr, float lambda_nm, float n, vec3 wo, bool transmit, out float b0,
                             out float W) {
    float unused, a, n0;
    return tgrating_backward_sums_at(gr, lambda_nm, n, wo, transmit, ivec2(0), vec3(0.0), 0.0, 1.0, b0, W, unused, a,
                                     n0);
}

// Both branches' sums (S, b₀₀, W per branch: .x reflection, .y transmission), b of `target` in
// the branch `transmit`, and the probe's A, N0 (var > 0: from the branch of the probe's side, nc
// as tgrating_backward_sums_at), in one loop over the branch: one inlined copy of the order code.
void tgrating_both_sums(Grating gr, float lambda_nm, float n, vec3 wo, bool transmit, ivec2 target, vec3 wi_probe,
                        float var, float nc, out vec2 S, out vec2 b0, out vec2 W, out float b_target, out float A,
                        out float N0) {
    S = vec2(0.0);
    b0 = vec2(0.0);
    W = vec2(0.0);
    b_target = 0.0;
    A = 0.0;
    N0 = 0.0;
    [[dont_unroll]] for (int t = 0; t < 2; t++) {
        bool tr = t == 1;
        float sb0, sw, sbt, sa, sn0;
        float ss = tgrating_backward_sums_at(gr, lambda_nm, n, wo, tr, target, wi_probe, var, nc, sb0, sw, sbt, sa, sn0);
        if (tr) {
            S.y = ss;
            b0.y = sb0;
            W.y = sw;
        } else {
            S.x = ss;
            b0.x = sb0;
            W.x = sw;
        }
        if (tr == transmit) b_target = sbt;
        A += sa;
        N0 += sn0;
    }
}

// P(reflection branch) = W_R/(W_R + W_T); 0 if nothing reaches ω_o (then the caller fails).
float tgrating_reflect_pmf(float wr, float wt) {
    float w = wr + wt;
    return w > 0.0 ? wr / w : 0.0;
}

// The backward pmf of order mn in the branch `transmit`: P(branch) × pmf(mn | branch).
float tgrating_pmf(Grating gr, float lambda_nm, float n, vec3 wo, bool transmit, ivec2 mn) {
    if (wo.z == 0.0) return 0.0;
    vec2 Ss, b0s, Ws;
    float b, a, n0;
    tgrating_both_sums(gr, lambda_nm, n, wo, transmit, mn, vec3(0.0), 0.0, 1.0, Ss, b0s, Ws, b, a, n0);
    float pr = tgrating_reflect_pmf(Ws.x, Ws.y);
    if (!(Ws.x + Ws.y > 0.0)) return 0.0;
    float S = transmit ? Ss.y : Ss.x, b0 = transmit ? b0s.y : b0s.x;
    return (transmit ? 1.0 - pr : pr) * grating_order_pmf_from(b, b0, S, grating_robust_p0(b0, S), mn);
}

// Backward sample for ω_o: u.x picks the branch, u.y the order. Outputs ω_i, its pmf (branch ×
// order), the branch and the order, and p_spec, the pmf of the specular lobe (reflection, (0, 0))
// (coated_transmission_grating.glsl). False if no order of the chosen branch reaches ω_o.
bool tgrating_sample(Grating gr, float lambda_nm, float n, vec3 wo, vec2 u, out vec3 wi, out float pmf,
                     out bool transmit, out ivec2 mn, out float p_spec) {
    wi = vec3(-wo.xy, wo.z);
    pmf = 0.0;
    p_spec = 0.0;
    transmit = false;
    mn = ivec2(0);
    if (wo.z == 0.0) return false;
    vec2 Ss, b0s, Ws;
    float unused, a, n0;
    tgrating_both_sums(gr, lambda_nm, n, wo, false, ivec2(0), vec3(0.0), 0.0, 1.0, Ss, b0s, Ws, unused, a, n0);
    if (!(Ws.x + Ws.y > 0.0)) return false;
    float pr = tgrating_reflect_pmf(Ws.x, Ws.y);
    p_spec = pr * grating_order_pmf_from(b0s.x, b0s.x, Ss.x, grating_robust_p0(b0s.x, Ss.x), ivec2(0));
    transmit = u.x >= pr;
    float pb = transmit ? 1.0 - pr : pr;
    float S = transmit ? Ss.y : Ss.x, b0 = transmit ? b0s.y : b0s.x;
    if (!(pb > 0.0) || !(S > 0.0)) return false;
    float p0 = grating_robust_p0(b0, S);
    vec2 e = tgrating_backward_indices(wo, n, transmit);
    ivec2 mr = grating_m_range(gr, lambda_nm, e.x, e.y, wo);
    float cdf = 0.0;
    bool found = false;
    ivec2 last = ivec2(0);
    float last_p = 0.0;
    vec3 last_wi = wi;
    // No early exit, continue or compound loop condition (lavapipe, see grating_sample_order_given).
    for (int m = mr.x; m <= mr.y; m++) {
        ivec2 nr = grating_n_range(gr, lambda_nm, e.x, e.y, wo, m);
        for (int k = nr.x; k <= nr.y; k++) {
            if (!found) {
                vec3 w;
                float b = tgrating_backward_b(gr, lambda_nm, n, wo, transmit, ivec2(m, k), w);
                float p = grating_order_pmf_from(b, b0, S, p0, ivec2(m, k));
                if (p > 0.0) {
                    last = ivec2(m, k);
                    last_p = p;
                    last_wi = w;
                    cdf += p;
                    if (u.y < cdf) found = true;
                }
            }
        }
    }
    // Rounding: u beyond the last cdf step picks the last order with p > 0.
    if (!(last_p > 0.0)) return false;
    mn = last;
    wi = last_wi;
    pmf = pb * last_p;
    return pmf > 0.0;
}

// The lobe of order mn (branch `transmit`) for light arriving along −ω_i and leaving along ω_o:
// ê_m(λ, ω_i) × M_R or M_T at cos θ_i (radiance form, as smooth_dielectric_lobe). cos θ_t is
// |ω_o.z| for the delta m = 0 (ω_o its partner, exact near the critical angle), else (m ≠ 0, or
// a widened lobe, whose ω_o is any direction) the Snell cosine at cos θ_i. Zero when ω_i is
// strictly on the wrong side for the branch.
FresnelLobe tgrating_lobe(Grating gr, float lambda_nm, float n, vec3 wo, vec3 wi, bool transmit, ivec2 mn, bool delta) {
    if (transmit ? wo.z * wi.z > 0.0 : wo.z * wi.z < 0.0) return fresnel_lobe_zero();
    float eta_i = smooth_dielectric_side_index(wi, n), eta_x = smooth_dielectric_other_index(wi, n);
    vec2 eta = vec2(eta_x / eta_i, 0.0);
    float e = tgrating_efficiency(gr, lambda_nm, n, wi, transmit, mn);
    float ci = abs(wi.z);
    if (!transmit) return fresnel_lobe(FRESNEL_LOBE_REFLECT, e, ci, 0.0, eta);
    float ct = grating_order_dispersive(mn) || !delta ? fresnel_cos_t(ci, eta).x : abs(wo.z);
    return fresnel_lobe(FRESNEL_LOBE_TRANSMIT_COSINES, e, ci, ct, eta);
}

// Light-side albedo from ω_i: Σ over both branches' propagating orders of the lobes' M₀₀ divided
// by the radiance factor (η_x/η_i)² of transmission, i.e. the reflected + transmitted power
// fraction (1 to rounding; tests). `orders` receives the number of propagating orders.
float tgrating_albedo(Grating gr, float lambda_nm, float n, vec3 wi, out int orders) {
    float eta_i = smooth_dielectric_side_index(wi, n), eta_x = smooth_dielectric_other_index(wi, n);
    float a = 0.0;
    orders = 0;
    for (int t = 0; t < 2; t++) {
        bool transmit = t == 1;
        float eo = transmit ? eta_x : eta_i;
        ivec2 mr = grating_m_range(gr, lambda_nm, eta_i, eo, wi);
        for (int m = mr.x; m <= mr.y; m++) {
            ivec2 nr = grating_n_range(gr, lambda_nm, eta_i, eo, wi, m);
            for (int k = nr.x; k <= nr.y; k++) {
                vec3 wo;
                if (grating_order_direction(gr, lambda_nm, eta_i, eo, transmit, wi, ivec2(m, k), wo)) {
                    float M00 = fresnel_lobe_mueller(tgrating_lobe(gr, lambda_nm, n, wo, wi, transmit, ivec2(m, k), true))[0][0];
                    if (M00 > 0.0) orders++;
                    a += transmit ? M00 * (eta_i * eta_i) / (eta_x * eta_x) : M00;
                }
            }
        }
    }
    return a;
}

#endif
