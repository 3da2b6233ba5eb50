// `coated_rough` (src/scene/materials/coated_rough.rs): a thin film over a Harvey–Shack rough
// conductor (docs/PHYSICS.md §6.8; bsdf/coated_rough.glsl).
#ifndef GLINT_MATERIALS_COATED_ROUGH_GLSL
#define GLINT_MATERIALS_COATED_ROUGH_GLSL
#include "materials/material.glsl"
#include "materials/rough.glsl"
#include "bsdf/coated_rough.glsl"

// A coated rough material without a film is its rough conductor base, bit for bit
// (bsdf/coated_rough.glsl); callers then take the rough conductor's branches (so a pipeline that
// carries MATERIAL_COATED_ROUGH carries MATERIAL_ROUGH_CONDUCTOR too: render/models.rs).
GpuMaterial coated_or_bare(GpuMaterial m) {
    if (material_is(m, MATERIAL_COATED_ROUGH) && coated_bare(m)) m.kind = MATERIAL_ROUGH_CONDUCTOR;
    return m;
}

// Film at its packed thickness: this value only gates NEE and sets the drawn direction's
// Russian-roulette weight (sample_bsdf.comp); the solve evaluates the lobe at the hit, with the
// position's thickness (coated_rough_material_mueller).
float coated_rough_material_eval(GpuMaterial m, float lambda, vec3 ns, vec3 ng, vec3 wo, vec3 wi) {
    if (!geometric_side_ok(ng, wo, wi, LOBE_REFLECTION)) return 0.0;
    LocalFrame f = local_frame(ns);
    vec2 eta = material_eta(m, lambda);
    vec3 wo_l = to_local(f, wo), wi_l = to_local(f, wi);
    Coated c = coated_at(m, lambda, 1.0);
    if (mode_ray_optics()) return coated_classical_eval(c, lambda, eta, wo_l, wi_l);
    vec3 sig = vec3(0.0);
    if (mode_pc_sampling()) sig = rough_surface_sigma(eta, lambda, wi, wi_l.z, pc_bound_d(), interaction_s_axis(-wi, wo, f.t), f);
    return coated_scatter_eval(c, lambda, eta, wo_l, wi_l, sig);
}

float coated_rough_material_pdf(GpuMaterial m, float lambda, vec3 ns, vec3 wo, vec3 wi) {
    LocalFrame f = local_frame(ns);
    vec2 eta = material_eta(m, lambda);
    vec3 wo_l = to_local(f, wo), wi_l = to_local(f, wi);
    Coated c = coated_at(m, lambda, 1.0);  // the pdf does not depend on the thickness
    if (mode_ray_optics()) return coated_classical_pdf(c, lambda, eta, wo_l, wi_l);
    float sig = mode_pc_sampling() ? pc_sampling_sigma(lambda, 1.0) : -1.0;
    return coated_scatter_pdf(c, lambda, eta, wo_l, wi_l, sig);
}

// eta: material_eta at λ (the dispatch evaluates it once for every kind).
bool coated_rough_material_sample(GpuMaterial m, float lambda, vec2 eta, vec3 p, vec3 wo_l, vec4 u, inout BsdfSample s,
                                  out vec3 wi_l) {
    Coated c = coated_at(m, lambda, coated_scale_at(m, p));
    bool spec;
    float pdf;
    if (mode_ray_optics()) {
        if (!coated_classical_sample(c, lambda, eta, wo_l, u.xyz, wi_l, pdf, spec)) return false;
    } else {
        float sig = mode_pc_sampling() ? pc_sampling_sigma(lambda, 1.0) : -1.0;
        if (!coated_sample(c, lambda, eta, wo_l, u, sig, wi_l, pdf, spec)) return false;
    }
    s.pdf = pdf;
    s.lobe = LOBE_REFLECTION | (spec ? LOBE_DELTA_BIT : 0u);
    if (spec) {
        mat4 Ms = mode_ray_optics() ? coated_classical_delta_mueller(c, lambda, wo_l) : coated_specular_mueller(c, lambda, wo_l);
        s.weight = Ms[0][0] / pdf;
    }
    return true;
}

// With a film (coated_or_bare leaves a bare one to the rough conductor).
mat4 coated_rough_material_mueller(GpuMaterial m, float lambda, vec3 p, vec3 ns, vec3 ng, vec3 wo, vec3 wi,
                                   uint lobe_bits, vec3 d_in, vec3 e1) {
    if (!geometric_side_ok(ng, wo, wi, LOBE_REFLECTION) || (lobe_bits & 255u) != LOBE_REFLECTION) return mat4(0.0);
    LocalFrame f = local_frame(ns);
    vec3 wo_l = to_local(f, wo), wi_l = to_local(f, wi);
    vec2 eta = material_eta(m, lambda);
    Coated c = coated_at(m, lambda, coated_scale_at(m, p));
    bool delta = (lobe_bits & LOBE_DELTA_BIT) != 0u;
    if (mode_ray_optics()) {
        return delta ? coated_classical_delta_mueller(c, lambda, wo_l)
                     : fresnel_lobe_mueller(coated_classical_lobe(c, lambda, eta, wo_l, wi_l));
    }
    if (delta) return coated_specular_mueller(c, lambda, wo_l);
    vec3 sig = d_in == vec3(0.0) ? vec3(0.0) : rough_surface_sigma(eta, lambda, wi, wi_l.z, d_in, e1, f);
    return fresnel_lobe_mueller(coated_scatter_lobe(c, lambda, eta, wo_l, wi_l, sig));
}

float coated_rough_material_delta_pmf(GpuMaterial m, float lambda, vec3 wo_l) {
    Coated c = coated_at(m, lambda, 1.0);
    return mode_ray_optics() ? coated_classical_delta_pmf(c, lambda, wo_l) : 1.0 - coated_xi(c, lambda, wo_l);
}
#endif
