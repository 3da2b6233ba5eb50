// A grating under a smooth dielectric overcoat (the CD: a reflective grating under
// polycarbonate; docs/PHYSICS.md §6.6 orders inside a medium, §3.2 Fresnel, §6.1 refraction).
// Single-pass model [A]: light from the air (η = 1) at ω_i is
//   1. reflected by the coat's top surface (the specular lobe, M_R(cos θ_i, n_c)), or
//   2. refracted into the coat (M_T, ω′_i,xy = ω_i,xy / n_c), diffracted by the grating at the coat /
//      base interface into order m with the grating equation in the medium
//          n_c ω′_o,xy = −n_c ω′_i,xy + m (λ_v/Λ) ĝ  (+ n (λ_v/Λ₂) ĝ₂),
//      i.e. the wavelength λ_v/n_c and the phase −2 k_v n_c cos θ′_i h (grating.glsl with η_i = n_c),
//      with ê_m renormalised over the orders that propagate IN THE COAT, times M_R(ω′·ĥ_m, η_base/n_c),
//   3. refracted out (M_T from n_c to 1): ω_o,xy = n_c ω′_o,xy = −ω_i,xy + m (λ_v/Λ) ĝ, the same air
//      directions as the uncoated grating.
// Orders with 1 < |n_c ω′_o,xy| ≤ n_c propagate in the coat but are trapped by total internal
// reflection at the top; they are dropped (their energy is lost), and so are the light reflected
// back down at the exit and every further bounce inside the coat. The albedo is therefore
// R_top + Σ_escaping T_in ê_m R_m T_out ≤ 1 (tests/it/grating/mod.rs coated_*). The radiance factors n_c²
// of M_T in and 1/n_c² out cancel, and ω_i,xy ↦ ω_o,xy has unit Jacobian, so the deltas are
// those of the uncoated grating (§6.6). n_c = 1 is exactly the uncoated grating.
//
// Lobes: the specular direction carries the top reflection plus the coat's order (0, 0) (one
// recorded delta lobe, order bits (0, 0)); orders m ≠ 0 are dispersive deltas as in §6.6.
// Backward sampling: P(specular) = clamp(R_top + (1 − R_top) b₀₀/S, 0.05, 0.95) (1 if no other
// order is reachable), the other orders share the rest in proportion to b_m = ê_m(λ, ω′_i,m);
// orders whose ω′_i,m cannot be reached from the air (|n_c ω′_i,m,xy| > 1) are skipped.
//
// Local frame as in grating.glsl: z = normal, ω_i, ω_o in the air (z > 0), pointing away.
#ifndef GLINT_BSDF_COATED_GRATING_GLSL
#define GLINT_BSDF_COATED_GRATING_GLSL
#include "bsdf/grating.glsl"
#include "polar/stokes.glsl"

// Air direction (z ≥ 0) → the direction in the coat (pointing away from the base), Snell (§6.1).
// z from refracted_cos (full precision near grazing; n_c = 1 returns w exactly).
vec3 coated_grating_into_coat(vec3 w, float nc) { return vec3(w.xy / nc, refracted_cos(w.z, nc)); }

// Coat direction → air, for a direction that escapes (coated_grating_escapes).
vec3 coated_grating_out_of_coat(vec3 wc, float nc) { return vec3(nc * wc.xy, refracted_cos(wc.z, 1.0 / nc)); }

// Whether a coat direction refracts out into the air (not trapped by TIR at the top).
bool coated_grating_escapes(vec3 wc, float nc) { return grating_propagates(nc * wc.xy); }

// Unpolarized reflectance of the coat's top surface seen from the air.
float coated_grating_top_reflectance(float cos_air, float nc) { return fresnel_reflectance(cos_air, vec2(nc, 0.0)); }

// b_m of the coat's backward sampler for the air direction ω_o: ê_m(λ, ω′_i,m) in the coat
// (grating_backward_b with η = n_c on both sides), 0 if ω′_i,m cannot come from the air.
float coated_grating_backward_b(Grating gr, float lambda_nm, float nc, vec3 wo, ivec2 mn, out vec3 wi_coat) {
    float b = grating_backward_b(gr, lambda_nm, nc, nc, false, coated_grating_into_coat(wo, nc), mn, wi_coat);
    return coated_grating_escapes(wi_coat, nc) ? b : 0.0;
}

// S = Σ_m b_m over the reachable orders, b₀₀, and b of the order `target` (0 if unreachable), in
// one pass: a pmf needs all three, and a second loop would be a second inlined copy of the
// order code.
float coated_grating_backward_sums(Grating gr, float lambda_nm, float nc, vec3 wo, ivec2 target, out float b0,
                                   out float b_target) {
    vec3 woc = coated_grating_into_coat(wo, nc);
    ivec2 mr = grating_m_range(gr, lambda_nm, nc, nc, woc);
    float s = 0.0;
    b0 = 0.0;
    b_target = 0.0;
    vec3 wi;
    for (int m = mr.x; m <= mr.y; m++) {
        ivec2 nr = grating_n_range(gr, lambda_nm, nc, nc, woc, m);
        for (int n = nr.x; n <= nr.y; n++) {
            float b = coated_grating_backward_b(gr, lambda_nm, nc, wo, ivec2(m, n), wi);
            if (m == 0 && n == 0) b0 = b;
            if (ivec2(m, n) == target) b_target = b;
            s += b;
        }
    }
    return s;
}

// S = Σ_m b_m over the reachable orders, and b₀₀.
float coated_grating_backward_sum(Grating gr, float lambda_nm, float nc, vec3 wo, out float b0) {
    float unused;
    return coated_grating_backward_sums(gr, lambda_nm, nc, wo, ivec2(0), b0, unused);
}

// P(specular lobe): the top reflection plus the coat's (0, 0) share, clamped (§2.2 robustness);
// 1 when no dispersive order carries weight.
float coated_grating_p0(float b0, float S, float r_top) {
    if (!(S - b0 > 0.0)) return 1.0;
    return clamp(r_top + (1.0 - r_top) * b0 / S, 0.05, 0.95);
}

// pmf of order mn given b_mn, b₀₀, S and P(specular).
float coated_grating_pmf_from(float b, float b0, float S, float p0, ivec2 mn) {
    if (!grating_order_dispersive(mn)) return p0;
    float rest = S - b0;
    return rest > 0.0 && b > 0.0 ? (1.0 - p0) * b / rest : 0.0;
}

// The sampler's pmf of a recorded order for ω_o.
float coated_grating_pmf(Grating gr, float lambda_nm, float nc, vec3 wo, ivec2 mn) {
    float b0, b;
    float S = coated_grating_backward_sums(gr, lambda_nm, nc, wo, mn, b0, b);
    return coated_grating_pmf_from(b, b0, S, coated_grating_p0(b0, S, coated_grating_top_reflectance(wo.z, nc)), mn);
}

// Backward sample for ω_o (z > 0) and u ∈ [0, 1): the order, ω_i in the air and its pmf.
bool coated_grating_sample(Grating gr, float lambda_nm, float nc, vec3 wo, float u, out ivec2 mn, out vec3 wi,
                           out float pmf) {
    mn = ivec2(0);
    wi = vec3(-wo.xy, wo.z);
    pmf = 0.0;
    if (!(wo.z > 0.0)) return false;
    float b0;
    float S = coated_grating_backward_sum(gr, lambda_nm, nc, wo, b0);
    float p0 = coated_grating_p0(b0, S, coated_grating_top_reflectance(wo.z, nc));
    if (u < p0) {
        pmf = p0;
        return true;
    }
    // The dispersive orders in proportion to b_m, with u rescaled to [0, 1) × (S − b₀₀). The
    // loop has no early exit (lavapipe, see grating_sample_order_given).
    float target = (u - p0) / (1.0 - p0) * (S - b0);
    vec3 woc = coated_grating_into_coat(wo, nc);
    ivec2 mr = grating_m_range(gr, lambda_nm, nc, nc, woc);
    float cdf = 0.0;
    bool found = false;
    float last_b = 0.0;
    vec3 last_wi = vec3(0.0, 0.0, 1.0);
    ivec2 last = ivec2(0);
    for (int m = mr.x; m <= mr.y; m++) {
        ivec2 nr = grating_n_range(gr, lambda_nm, nc, nc, woc, m);
        for (int n = nr.x; n <= nr.y; n++) {
            if (!found && grating_order_dispersive(ivec2(m, n))) {
                vec3 w;
                float b = coated_grating_backward_b(gr, lambda_nm, nc, wo, ivec2(m, n), w);
                if (b > 0.0) {
                    last = ivec2(m, n);
                    last_b = b;
                    last_wi = w;
                    cdf += b;
                    if (target < cdf) found = true;
                }
            }
        }
    }
    if (!(last_b > 0.0)) return false;
    mn = last;
    wi = coated_grating_out_of_coat(last_wi, nc);
    pmf = coated_grating_pmf_from(last_b, b0, S, p0, mn);
    return pmf > 0.0;
}

// Mueller matrix of the recorded lobe for light arriving along −ω_i and leaving along ω_o (air
// directions, local frame), in the interaction frames (s_axis, −ω_i × s_axis) in and
// (s_axis, ω_o × s_axis) out (§1.4; s_axis ⟂ ω_i and ω_o, as interaction_s_axis gives it).
// eta_base: the base's complex IOR relative to the air. classical (ray-optics): a flat base
// under the coat (ê = 1 for (0, 0), nothing else).
mat4 coated_grating_mueller(Grating gr, float lambda_nm, float nc, vec2 eta_base, vec3 wo, vec3 wi, ivec2 mn,
                            vec3 s_axis, bool classical) {
    if (!(wo.z > 0.0) || !(wi.z > 0.0)) return mat4(0.0);
    vec3 wic = coated_grating_into_coat(wi, nc), woc = coated_grating_into_coat(wo, nc);
    float e = classical ? (grating_order_dispersive(mn) ? 0.0 : 1.0)
                        : grating_efficiency(gr, lambda_nm, nc, nc, false, wic, mn);
    mat4 M = mat4(0.0);
    if (e > 0.0) {
        // Travel directions: down into the coat, up inside it, out into the air.
        vec3 d_in = -wi, d_down = -wic, d_up = woc;
        vec3 s1 = interaction_s_axis(d_in, d_down, s_axis);
        vec3 s2 = interaction_s_axis(d_down, d_up, s1);
        vec3 s3 = interaction_s_axis(d_up, wo, s2);
        mat4 t_in = fresnel_transmission_mueller_cosines(wi.z, wic.z, nc);
        mat4 r_base = fresnel_lobe_mueller(grating_order_lobe(wic, woc, e, eta_base / nc, false, nc, nc));
        mat4 t_out = fresnel_transmission_mueller_cosines(woc.z, wo.z, 1.0 / nc);
        M = stokes_frame_rotator(s3, s_axis, wo) * t_out * stokes_frame_rotator(s2, s3, d_up) * r_base *
            stokes_frame_rotator(s1, s2, d_down) * t_in * stokes_frame_rotator(s_axis, s1, d_in);
    }
    // The top reflection shares the specular direction; its plane of incidence is (ω_i, ω_o).
    if (!grating_order_dispersive(mn)) M += fresnel_reflection_mueller(wi.z, vec2(nc, 0.0));
    return M;
}

// Σ over the lobes leaving ω_i of M₀₀ (unpolarized light-side albedo, for the energy bound): the
// top reflectance plus every escaping order's T_in ê_m R_m T_out.
float coated_grating_albedo(Grating gr, float lambda_nm, float nc, vec2 eta_base, vec3 wi) {
    vec3 wic = coated_grating_into_coat(wi, nc);
    ivec2 mr = grating_m_range(gr, lambda_nm, nc, nc, wic);
    float a = 0.0;
    for (int m = mr.x; m <= mr.y; m++) {
        ivec2 nr = grating_n_range(gr, lambda_nm, nc, nc, wic, m);
        for (int n = nr.x; n <= nr.y; n++) {
            vec3 woc;
            if (grating_order_direction(gr, lambda_nm, nc, nc, false, wic, ivec2(m, n), woc) &&
                coated_grating_escapes(woc, nc)) {
                vec3 wo = coated_grating_out_of_coat(woc, nc);
                a += coated_grating_mueller(gr, lambda_nm, nc, eta_base, wo, wi, ivec2(m, n),
                                            interaction_s_axis(-wi, wo, vec3(1.0, 0.0, 0.0)), false)[0][0];
            }
        }
    }
    return a;
}
#endif
