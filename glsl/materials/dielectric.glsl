// `dielectric` (src/scene/materials/dielectric.rs): a smooth dielectric interface, Fresnel
// reflection and refraction (docs/PHYSICS.md §6.1; bsdf/smooth_dielectric.glsl).
#ifndef GLINT_MATERIALS_DIELECTRIC_GLSL
#define GLINT_MATERIALS_DIELECTRIC_GLSL
#include "materials/material.glsl"
#include "bsdf/smooth_dielectric.glsl"

bool dielectric_material_sample(GpuMaterial m, float lambda, vec3 wo_l, vec4 u, inout BsdfSample s, out vec3 wi_l) {
    vec2 eta = material_eta(m, lambda);
    uint lobe;
    float pmf;
    if (!smooth_dielectric_sample(wo_l, eta.x, u.x, wi_l, pmf, lobe)) return false;
    mat4 M = smooth_dielectric_mueller(wo_l, wi_l, eta.x, lobe);
    s.lobe = lobe | LOBE_DELTA_BIT;
    s.pdf = pmf;
    s.weight = M[0][0] / pmf;
    return true;
}

FresnelLobe dielectric_material_lobe(GpuMaterial m, float lambda, vec3 wo_l, vec3 wi_l, uint lobe) {
    return smooth_dielectric_lobe(wo_l, wi_l, material_eta(m, lambda).x, lobe);
}

float dielectric_material_delta_pmf(GpuMaterial m, float lambda, vec3 wo_l, uint lobe) {
    return smooth_dielectric_pmf(wo_l, material_eta(m, lambda).x, lobe);
}
#endif
