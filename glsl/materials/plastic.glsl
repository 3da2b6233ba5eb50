// `plastic` (src/scene/materials/plastic.rs): a Lambertian base under a smooth coat, a Fresnel
// mirror plus a depolarized diffuse lobe (docs/PHYSICS.md §6.9; bsdf/plastic.glsl).
#ifndef GLINT_MATERIALS_PLASTIC_GLSL
#define GLINT_MATERIALS_PLASTIC_GLSL
#include "materials/material.glsl"
#include "bsdf/plastic.glsl"

// The diffuse lobe's f₀₀.
float plastic_material_eval(GpuMaterial m, float lambda, vec3 ns, vec3 ng, vec3 wo, vec3 wi) {
    if (!geometric_side_ok(ng, wo, wi, LOBE_REFLECTION)) return 0.0;
    LocalFrame f = local_frame(ns);
    return plastic_diffuse_eval(material_albedo(m, lambda), spectrum_eval(m.ior_n_spectrum, lambda), m.classical.y,
                                to_local(f, wo), to_local(f, wi));
}

// The diffuse lobe's density, with its selection probability.
float plastic_material_pdf(GpuMaterial m, float lambda, vec3 ns, vec3 ng, vec3 wo, vec3 wi) {
    if (dot(ng, wi) <= 0.0) return 0.0;
    LocalFrame f = local_frame(ns);
    return plastic_diffuse_pdf(to_local(f, wo), spectrum_eval(m.ior_n_spectrum, lambda), m.classical.z, to_local(f, wi));
}

// eta: material_eta at λ (the dispatch evaluates it once for every kind).
bool plastic_material_sample(GpuMaterial m, vec2 eta, vec3 wo_l, vec4 u, inout BsdfSample s, out vec3 wi_l) {
    bool spec;
    float pdf;
    if (!plastic_sample(wo_l, eta.x, m.classical.z, u.xyz, wi_l, pdf, spec)) return false;
    s.pdf = pdf;
    s.lobe = LOBE_REFLECTION | (spec ? LOBE_DELTA_BIT : 0u);
    if (spec) s.weight = plastic_fresnel(wo_l.z, eta.x) / pdf;
    return true;
}

FresnelLobe plastic_material_lobe(GpuMaterial m, float lambda, vec2 eta, vec3 wo_l, vec3 wi_l, uint lobe, bool delta) {
    if (lobe != LOBE_REFLECTION) return fresnel_lobe_zero();
    return plastic_lobe(material_albedo(m, lambda), eta.x, m.classical.y, wo_l, wi_l, delta);
}

float plastic_material_delta_pmf(GpuMaterial m, vec2 eta, vec3 wo_l) { return plastic_specular_pmf(wo_l, eta.x, m.classical.z); }
#endif
