// `lambertian` (src/scene/materials/lambertian.rs): a Lambertian depolarizer (docs/PHYSICS.md §6.3).
#ifndef GLINT_MATERIALS_LAMBERTIAN_GLSL
#define GLINT_MATERIALS_LAMBERTIAN_GLSL
#include "materials/material.glsl"
#include "bsdf/lambertian.glsl"

float lambertian_material_eval(GpuMaterial m, float lambda, vec3 ns, vec3 ng, vec3 wo, vec3 wi) {
    return lambertian_eval(material_albedo(m, lambda), ns, ng, wo, wi);
}

// Cosine-weighted about the shading normal, in world space.
bool lambertian_material_sample(vec3 ns, vec3 ng, vec2 u, inout BsdfSample s) {
    s.wi = lambertian_sample(ns, u);
    s.pdf = lambertian_pdf(ns, ng, s.wi);
    return s.pdf > 0.0;
}

// Depolarizer: only M₀₀ (§6.3).
FresnelLobe lambertian_material_lobe(GpuMaterial m, float lambda, vec3 ns, vec3 ng, vec3 wo, vec3 wi) {
    float f = lambertian_eval(material_albedo(m, lambda), ns, ng, wo, wi);
    return fresnel_lobe(FRESNEL_LOBE_DEPOLARIZE, f, 1.0, 1.0, vec2(1.0, 0.0));
}
#endif
