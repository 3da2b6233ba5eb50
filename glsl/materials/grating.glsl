// `grating` (src/scene/materials/grating.rs): reflective and transmissive diffraction gratings,
// 1D or crossed, bare or under a coat: delta orders in sample-solve and coherent, widened into
// lobes in pc-sampling, the smooth surface's mirror or refraction in ray-optics
// (docs/PHYSICS.md §6.6; bsdf/grating_bsdf.glsl, bsdf/transmission_grating_bsdf.glsl).
#ifndef GLINT_MATERIALS_GRATING_GLSL
#define GLINT_MATERIALS_GRATING_GLSL
#include "materials/material.glsl"
#include "bsdf/grating_bsdf.glsl"
#include "bsdf/transmission_grating_bsdf.glsl"

// Whether the grating's orders are the widened lobes of bsdf/grating_pc.glsl (pc-sampling) rather
// than deltas.
bool grating_pc_widened(GpuMaterial m) {
    // Reflective (bsdf/grating_pc.glsl) and transmissive (bsdf/transmission_grating_pc.glsl).
    return material_is(m, MATERIAL_GRATING) && mode_pc_sampling();
}

// The widened grating orders' direction-cosine variance under the bound (bsdf/grating_pc.glsl).
float grating_pc_bound_variance() { return grating_pc_variance(pc_bound_diffusivity()); }

// The widened orders' f₀₀ (pc-sampling); 0 for delta orders.
float grating_material_eval(GpuMaterial m, float lambda, vec3 p, vec3 ns, vec3 ng, vec3 wo, vec3 wi) {
    if (!grating_pc_widened(m)) return 0.0;
    if (tgrating_transmissive(m)) {
        uint lobe = lobe_between(ng, wo, wi);
        if (!geometric_side_ok(ng, wo, wi, lobe)) return 0.0;
        LocalFrame f = local_frame(ns);
        vec3 wo_l = to_local(f, wo), wi_l = to_local(f, wi);
        return tgrating_bsdf_mueller(grating_at(m, p, f.t, f.b), lambda, material_eta(m, lambda).x,
                                     grating_coat_or_air(m, lambda), wo_l, wi_l, lobe, false,
                                     interaction_s_axis(-wi_l, wo_l, vec3(1.0, 0.0, 0.0)), grating_pc_bound_variance())[0][0];
    }
    if (!geometric_side_ok(ng, wo, wi, LOBE_REFLECTION)) return 0.0;
    LocalFrame f = local_frame(ns);
    vec3 wo_l = to_local(f, wo), wi_l = to_local(f, wi);
    return grating_pc_mueller(grating_at(m, p, f.t, f.b), lambda, grating_coat_or_air(m, lambda), material_eta(m, lambda),
                              wo_l, wi_l, interaction_s_axis(-wi_l, wo_l, vec3(1.0, 0.0, 0.0)),
                              grating_pc_bound_variance())[0][0];
}

// The widened orders' mixture density (pc-sampling); 0 for delta orders.
float grating_material_pdf(GpuMaterial m, float lambda, vec3 p, vec3 ns, vec3 ng, vec3 wo, vec3 wi) {
    if (!grating_pc_widened(m)) return 0.0;
    if (tgrating_transmissive(m)) {
        uint lobe = lobe_between(ng, wo, wi);
        if (!geometric_side_ok(ng, wo, wi, lobe)) return 0.0;
        LocalFrame f = local_frame(ns);
        return tgrating_pc_pdf(grating_at(m, p, f.t, f.b), lambda, material_eta(m, lambda).x,
                               grating_coat_or_air(m, lambda), to_local(f, wo), to_local(f, wi), grating_pc_bound_variance());
    }
    if (!geometric_side_ok(ng, wo, wi, LOBE_REFLECTION)) return 0.0;
    LocalFrame f = local_frame(ns);
    return grating_pc_pdf(grating_at(m, p, f.t, f.b), lambda, grating_coat_or_air(m, lambda), to_local(f, wo),
                          to_local(f, wi), grating_pc_bound_variance());
}

// eta: material_eta at λ (the dispatch evaluates it once for every kind).
bool grating_material_sample(GpuMaterial m, float lambda, vec2 eta, vec3 p, LocalFrame f, vec3 wo_l, vec4 u,
                             inout BsdfSample s, out vec3 wi_l) {
    Grating gr = grating_at(m, p, f.t, f.b);
    if (tgrating_transmissive(m) && grating_pc_widened(m)) {
        // pc-sampling: the drawn order's lobe (bsdf/transmission_grating_pc.glsl).
        bool transmit;
        vec3 wi_m;
        ivec2 mn;
        float pmf;
        if (!tgrating_pc_sample(gr, lambda, eta.x, grating_coat_or_air(m, lambda), wo_l, u.xy, u.zw,
                                grating_pc_bound_variance(), wi_l, transmit, wi_m, mn, pmf)) return false;
        s.lobe = transmit ? LOBE_TRANSMISSION : LOBE_REFLECTION;
        s.pdf = BSDF_PDF_BY_CALLER;  // the order mixture's density: bsdf_pdf
        return true;
    }
    float pmf;
    uint bits;
    if (tgrating_transmissive(m)) {
        // Delta orders in sample-solve and coherent; ray-optics: the smooth dielectric.
        float nc = grating_coat_or_air(m, lambda);
        if (!tgrating_bsdf_sample(gr, lambda, eta.x, nc, wo_l, u.xy, mode_ray_optics(), wi_l, pmf, bits)) return false;
        s.lobe = bits | LOBE_DELTA_BIT;
        s.pdf = pmf;
        // M₀₀ does not depend on the frames' s axis.
        s.weight = tgrating_bsdf_mueller(gr, lambda, eta.x, nc, wo_l, wi_l, bits, mode_ray_optics(),
                                         interaction_s_axis(-wi_l, wo_l, vec3(1.0, 0.0, 0.0)), 0.0)[0][0] /
                   pmf;
        return true;
    }
    if (!grating_bsdf_sample(m, gr, lambda, wo_l, u.x, mode_ray_optics(), wi_l, pmf, bits)) return false;
    if (grating_pc_widened(m)) {
        // pc-sampling: the order's lobe around ω_i,mn (bsdf/grating_pc.glsl).
        float var = grating_pc_bound_variance();
        vec3 wi_m = wi_l;
        if (!grating_pc_perturb(wi_m, u.yz, var, wi_l)) return false;
        s.lobe = LOBE_REFLECTION;
        s.pdf = BSDF_PDF_BY_CALLER;  // the order mixture's density: bsdf_pdf
    } else {
        s.lobe = LOBE_REFLECTION | LOBE_DELTA_BIT | bits;
        s.pdf = pmf;
        // M₀₀ does not depend on the frames' s axis.
        s.weight = grating_bsdf_mueller(m, gr, lambda, eta, wo_l, wi_l, bits,
                                        interaction_s_axis(-wi_l, wo_l, vec3(1.0, 0.0, 0.0)), mode_ray_optics())[0][0] /
                   pmf;
    }
    return true;
}

mat4 grating_material_mueller(GpuMaterial m, float lambda, vec3 p, vec3 ns, vec3 ng, vec3 wo, vec3 wi, uint lobe_bits,
                              vec3 e1) {
    if (!geometric_side_ok(ng, wo, wi, lobe_bits & 255u)) return mat4(0.0);
    LocalFrame f = local_frame(ns);
    if (tgrating_transmissive(m)) {
        // A non-delta lobe is pc-sampling's widened orders (bsdf/transmission_grating_pc.glsl).
        float var = (lobe_bits & LOBE_DELTA_BIT) == 0u ? grating_pc_bound_variance() : 0.0;
        return tgrating_bsdf_mueller(grating_at(m, p, f.t, f.b), lambda, material_eta(m, lambda).x,
                                     grating_coat_or_air(m, lambda), to_local(f, wo), to_local(f, wi),
                                     lobe_bits & ~LOBE_DELTA_BIT, mode_ray_optics(), to_local(f, e1), var);
    }
    Grating gr = grating_at(m, p, f.t, f.b);
    if ((lobe_bits & LOBE_DELTA_BIT) == 0u) {
        // pc-sampling's widened orders (bsdf/grating_pc.glsl).
        return grating_pc_mueller(gr, lambda, grating_coat_or_air(m, lambda), material_eta(m, lambda), to_local(f, wo),
                                  to_local(f, wi), to_local(f, e1), grating_pc_bound_variance());
    }
    return grating_bsdf_mueller(m, gr, lambda, material_eta(m, lambda), to_local(f, wo), to_local(f, wi), lobe_bits,
                                to_local(f, e1), mode_ray_optics());
}

// Manifold NEE's refraction chain (lights/specular_chain.glsl) through a transmission grating:
// the orders it draws, |m| ≤ this (grating_max_order; in ray-optics the grating is its smooth
// interface, order 0 only), and the direction d_out of order `order` for light travelling along d
// at surface point p with front shading normal ns (the sample stage's frame: the grating equation
// η_x ω_o,xy = −η_i ω_i,xy + m (λ/Λ) ĝ, §6.6); false if the order is evanescent or the m = 0
// refraction reflects totally (no transmitted orders, transmission_grating.glsl [A]).
int grating_chain_max_order(GpuMaterial m) {
    return material_is(m, MATERIAL_GRATING) && tgrating_transmissive(m) && !mode_ray_optics() ? grating_max_order(m) : 0;
}

bool grating_chain_transmit(GpuMaterial m, float lambda, vec3 p, vec3 ns, vec3 d, int order, out vec3 d_out) {
    d_out = vec3(0.0);
    LocalFrame f = local_frame(ns);
    float n = material_eta(m, lambda).x;
    vec3 wi = to_local(f, -d);
    if (tgrating_tir(wi, n)) return false;
    vec3 wo;
    if (!grating_order_direction(grating_at(m, p, f.t, f.b), lambda, smooth_dielectric_side_index(wi, n),
                                 smooth_dielectric_other_index(wi, n), true, wi, ivec2(order, 0), wo))
        return false;
    d_out = from_local(f, wo);
    return true;
}

// The orders of manifold NEE's chains through a grating are drawn by the grating's power
// [A], |m| ≤ M = grating_max_order, with a probability that is a function of the path (not of
// Newton's iterate): P(0) = clamp(e₀/Σe, 0.05, 0.95) at 550 nm, the same at every λ (an order-0
// chain through non-dispersive media keeps four wavelengths and hero MIS takes its density as
// the same at each); the orders m ≠ 0 share the rest, 80 % by e_m(λ₀)/Σ_{k≠0} e_k and 20 %
// uniformly over all 2M (every order of the range keeps a probability, so that every path the
// chain skips is one it can generate). e: the raw efficiencies of grating.glsl of branch
// `transmit` for wi (local, pointing away) between the indices eta (.x its side, .y the other),
// eta0 at 550 nm; Σ over the orders r (r0 at 550 nm). pmf receives P(m).
float grating_draw_efficiency(Grating gr, float lambda, vec2 eta, bool transmit, vec3 wi, int m) {
    return grating_efficiency_raw(gr, lambda, eta.x, eta.y, transmit, vec3(wi.xy, abs(wi.z)), ivec2(m, 0));
}

int grating_draw_order(Grating gr, bool transmit, vec3 wi, vec2 eta0, ivec2 r0, float lambda, vec2 eta, ivec2 r,
                       int max_order, float u, out float pmf) {
    float s0 = 0.0;
    for (int k = r0.x; k <= r0.y; ++k) s0 += grating_draw_efficiency(gr, 550.0, eta0, transmit, wi, k);
    float p0 = s0 > 0.0 && r0.x <= 0 && r0.y >= 0
                   ? clamp(grating_draw_efficiency(gr, 550.0, eta0, transmit, wi, 0) / s0, 0.05, 0.95)
                   : 0.5;
    float s = 0.0;
    for (int k = r.x; k <= r.y; ++k)
        if (k != 0) s += grating_draw_efficiency(gr, lambda, eta, transmit, wi, k);
    float by_power = s > 0.0 ? 0.8 : 0.0;
    float uniform_share = (1.0 - by_power) / float(2 * max_order);
    if (u < p0) {
        pmf = p0;
        return 0;
    }
    float v = (u - p0) / (1.0 - p0);
    int order = 0;
    float e_order = 0.0;  // e of the drawn order, 0 outside r
    if (v < by_power) {
        // Walk the CDF of e_m / s over the m ≠ 0 of r.
        float t = v / by_power * s, c = 0.0;
        for (int k = r.x; k <= r.y; ++k) {
            if (k == 0) continue;
            e_order = grating_draw_efficiency(gr, lambda, eta, transmit, wi, k);
            c += e_order;
            order = k;
            if (t < c) break;
        }
    } else {
        int j = min(int((v - by_power) / (1.0 - by_power) * float(2 * max_order)), 2 * max_order - 1);
        order = j < max_order ? j - max_order : j - max_order + 1;
        if (order >= r.x && order <= r.y) e_order = grating_draw_efficiency(gr, lambda, eta, transmit, wi, order);
    }
    float e = s > 0.0 ? e_order / s : 0.0;
    pmf = (1.0 - p0) * (by_power * e + uniform_share);
    return order;
}

// The propagating transmitted orders at λ for wi, within ±max_order (empty under TIR).
ivec2 grating_chain_range(Grating gr, float lambda, float n, vec3 wi, int max_order) {
    if (tgrating_tir(wi, n)) return ivec2(1, 0);
    ivec2 r = grating_m_range(gr, lambda, smooth_dielectric_side_index(wi, n), smooth_dielectric_other_index(wi, n), wi);
    return ivec2(max(r.x, -max_order), min(r.y, max_order));
}

// A refraction chain's transmission-grating interface (lights/specular_chain.glsl): its order
// for light incident along d_ref at p_ref (front shading normal ns_ref), the chain's reference at
// the interface triangle's centroid (a function of the path's triangles, light point and λ₀), Σ
// over the orders propagating there.
int grating_chain_order(GpuMaterial m, float lambda, vec3 p_ref, vec3 ns_ref, vec3 d_ref, float u, out float pmf) {
    pmf = 1.0;
    int max_order = grating_chain_max_order(m);
    if (max_order == 0) return 0;
    LocalFrame f = local_frame(ns_ref);
    vec3 wi = to_local(f, -d_ref);
    Grating gr = tgrating_side(grating_at(m, p_ref, f.t, f.b), wi);
    float n0 = material_eta(m, 550.0).x, n = material_eta(m, lambda).x;
    vec2 eta0 = vec2(smooth_dielectric_side_index(wi, n0), smooth_dielectric_other_index(wi, n0));
    vec2 eta = vec2(smooth_dielectric_side_index(wi, n), smooth_dielectric_other_index(wi, n));
    return grating_draw_order(gr, true, wi, eta0, grating_chain_range(gr, 550.0, n0, wi, max_order), lambda, eta,
                              grating_chain_range(gr, lambda, n, wi, max_order), max_order, u, pmf);
}

// A reflection chain's grating (lights/mirror_chain.glsl): its order, by the power at normal
// incidence in its coat (or air), Σ over the orders that leave into the air there: a function
// of the material and λ₀ alone (the chain's point, its caster in the group and the incidence are
// unknown when it is drawn).
int grating_mirror_order(GpuMaterial m, float lambda, float u, out float pmf) {
    pmf = 1.0;
    int max_order = grating_max_order(m);
    if (max_order == 0) return 0;
    Grating gr = grating_at(m, vec3(0.0), vec3(1.0, 0.0, 0.0), vec3(0.0, 1.0, 0.0));
    vec3 wi = vec3(0.0, 0.0, 1.0);
    float nc0 = grating_coat_or_air(m, 550.0), nc = grating_coat_or_air(m, lambda);
    ivec2 r0 = grating_m_range(gr, 550.0, 1.0, 1.0, wi), r = grating_m_range(gr, lambda, 1.0, 1.0, wi);
    return grating_draw_order(gr, false, wi, vec2(nc0), ivec2(max(r0.x, -max_order), min(r0.y, max_order)), lambda,
                              vec2(nc), ivec2(max(r.x, -max_order), min(r.y, max_order)), max_order, u, pmf);
}

// Whether a BSDF-sampled delta transmission through caster material m (lobe bits) is a path the
// refraction chain generates: a smooth dielectric's always, a grating's in an order it draws.
bool refraction_chain_order_ok(GpuMaterial m, uint lobe) {
    if (!material_is(m, MATERIAL_GRATING)) return true;
    ivec2 mn = grating_lobe_order(lobe);
    return mn.y == 0 && abs(mn.x) <= grating_chain_max_order(m);
}

float grating_material_delta_pmf(GpuMaterial m, float lambda, vec2 eta, vec3 p, LocalFrame f, vec3 wo_l, uint lobe_bits) {
    Grating gr = grating_at(m, p, f.t, f.b);
    if (tgrating_transmissive(m)) {
        return tgrating_bsdf_pmf(gr, lambda, eta.x, grating_coat_or_air(m, lambda), wo_l, lobe_bits,
                                 mode_ray_optics());
    }
    return grating_bsdf_pmf(m, gr, lambda, wo_l, lobe_bits, mode_ray_optics());
}
#endif
