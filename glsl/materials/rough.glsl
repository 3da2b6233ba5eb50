// `rough_conductor`, `rough_dielectric` (src/scene/materials/rough.rs): Harvey–Shack rough
// surfaces in the wave-optical modes, Beckmann microfacets in ray-optics (docs/PHYSICS.md §6.4;
// bsdf/harvey_shack.glsl, bsdf/microfacet.glsl).
#ifndef GLINT_MATERIALS_ROUGH_GLSL
#define GLINT_MATERIALS_ROUGH_GLSL
#include "materials/material.glsl"
#include "bsdf/harvey_shack.glsl"
#include "bsdf/microfacet.glsl"

bool material_is_rough(GpuMaterial m) {
    return material_is(m, MATERIAL_ROUGH_CONDUCTOR) || material_is(m, MATERIAL_ROUGH_DIELECTRIC);
}

// Σ_surf = W Θ⁻¹ Wᵀ (µm⁻², local tangent frame f) of a bundle with diffusivity d_in in the
// incident frame (e1, −ω_i × e1), Θ⁻¹ = D_eff / λ_med² on ω_i's side (local z = wi_z) (§5.5).
vec3 rough_surface_sigma(vec2 eta, float lambda, vec3 wi, float wi_z, vec3 d_in, vec3 e1, LocalFrame f) {
    float lm = lambda * 1e-3 / hs_medium(eta, wi_z);
    return coherence_sigma_surf(coherence_theta_inv(d_in, lm), e1, cross(-wi, e1), f.t, f.b);
}

// The scatter lobe's f₀₀ (pc-sampling: under the global coherence bound).
float rough_material_eval(GpuMaterial m, float lambda, vec3 ns, vec3 ng, vec3 wo, vec3 wi) {
    uint lobe = lobe_between(ng, wo, wi);
    if (material_is(m, MATERIAL_ROUGH_CONDUCTOR) && lobe == LOBE_TRANSMISSION) return 0.0;
    if (!geometric_side_ok(ng, wo, wi, lobe)) return 0.0;
    LocalFrame f = local_frame(ns);
    vec2 eta = material_eta(m, lambda);
    vec3 wo_l = to_local(f, wo), wi_l = to_local(f, wi);
    if (mode_ray_optics()) return mf_eval(m, m.classical.x, eta, wo_l, wi_l);
    if (mode_pc_sampling()) {
        vec3 sig = rough_surface_sigma(eta, lambda, wi, wi_l.z, pc_bound_d(), interaction_s_axis(-wi, wo, f.t), f);
        return hs_scatter_eval_pc(m, lambda, eta, wo_l, wi_l, sig);
    }
    return hs_scatter_eval(m, lambda, eta, wo_l, wi_l);
}

float rough_material_pdf(GpuMaterial m, float lambda, vec3 ns, vec3 ng, vec3 wo, vec3 wi) {
    uint lobe = lobe_between(ng, wo, wi);
    if (material_is(m, MATERIAL_ROUGH_CONDUCTOR) && lobe == LOBE_TRANSMISSION) return 0.0;
    LocalFrame f = local_frame(ns);
    vec2 eta = material_eta(m, lambda);
    vec3 wo_l = to_local(f, wo), wi_l = to_local(f, wi);
    if (mode_ray_optics()) return mf_pdf(m, m.classical.x, eta, wo_l, wi_l);
    if (mode_pc_sampling()) {
        return hs_scatter_pdf_pc(m, lambda, eta, wo_l, wi_l, pc_sampling_sigma(lambda, hs_medium(eta, wo_l.z)));
    }
    return hs_scatter_pdf(m, lambda, eta, wo_l, wi_l);
}

// Ray-optics: the microfacet lobe; else the specular part (a delta) or the scatter lobe.
// eta: material_eta at λ (the dispatch evaluates it once for every kind).
bool rough_material_sample(GpuMaterial m, float lambda, vec2 eta, vec3 wo_l, vec4 u, inout BsdfSample s, out vec3 wi_l) {
    uint lobe;
    float pdf;
    if (mode_ray_optics()) {
        if (!mf_sample(m, m.classical.x, eta, wo_l, u.xyz, wi_l, pdf, lobe)) return false;
        s.lobe = lobe;
        s.pdf = pdf;
        return true;
    }
    bool specular;
    if (mode_pc_sampling()) {
        float sig = pc_sampling_sigma(lambda, hs_medium(eta, wo_l.z));
        if (!hs_sample_pc(m, lambda, eta, wo_l, u, sig, wi_l, pdf, specular, lobe)) return false;
    } else {
        if (!hs_sample(m, lambda, eta, wo_l, u.xyz, wi_l, pdf, specular, lobe)) return false;
    }
    if (material_is(m, MATERIAL_ROUGH_CONDUCTOR) && lobe == LOBE_TRANSMISSION) return false;
    s.pdf = pdf;
    if (specular) {
        s.lobe = lobe | LOBE_DELTA_BIT;
        s.weight = hs_specular_mueller(m, lambda, eta, wo_l, wi_l, lobe)[0][0] / pdf;
    } else {
        s.lobe = lobe;
    }
    return true;
}

// d_in, e1: the incident bundle (bsdf_lobe); d_in = 0: the coherent lobe.
FresnelLobe rough_material_lobe(GpuMaterial m, float lambda, vec2 eta, vec3 wi, LocalFrame f, vec3 wo_l, vec3 wi_l,
                                uint lobe, bool delta, vec3 d_in, vec3 e1) {
    if (material_is(m, MATERIAL_ROUGH_CONDUCTOR) && lobe == LOBE_TRANSMISSION) return fresnel_lobe_zero();
    if (mode_ray_optics()) return mf_lobe(m, m.classical.x, eta, wo_l, wi_l);
    if (delta) return hs_specular_lobe(m, lambda, eta, wo_l, wi_l, lobe);
    if (d_in == vec3(0.0)) return hs_scatter_lobe(m, lambda, eta, wo_l, wi_l);
    return hs_scatter_lobe_pc(m, lambda, eta, wo_l, wi_l, rough_surface_sigma(eta, lambda, wi, wi_l.z, d_in, e1, f));
}

float rough_material_delta_pmf(GpuMaterial m, float lambda, vec2 eta, vec3 wo_l, uint lobe) {
    return hs_specular_pmf(m, lambda, eta, wo_l, lobe);
}
#endif
