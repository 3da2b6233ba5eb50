// `dielectric` (src/scene/materials/dielectric.rs): a smooth dielectric interface, Fresnel
// reflection and refraction (docs/PHYSICS.md §6.1; bsdf/smooth_dielectric.glsl).
#ifndef GLINT_MATERIALS_DIELECTRIC_GLSL
#define GLINT_MATERIALS_DIELECTRIC_GLSL
#include "materials/material.glsl"
#include "bsdf/smooth_dielectric.glsl"

// eta: material_eta at λ (the dispatch evaluates it once for every kind).
bool dielectric_material_sample(vec2 eta, vec3 wo_l, vec4 u, inout BsdfSample s, out vec3 wi_l) {
    uint lobe;
    float pmf;
    if (!smooth_dielectric_sample(wo_l, eta.x, u.x, wi_l, pmf, lobe)) return false;
    mat4 M = smooth_dielectric_mueller(wo_l, wi_l, eta.x, lobe);
    s.lobe = lobe | LOBE_DELTA_BIT;
    s.pdf = pmf;
    s.weight = M[0][0] / pmf;
    return true;
}

FresnelLobe dielectric_material_lobe(vec2 eta, vec3 wo_l, vec3 wi_l, uint lobe) {
    return smooth_dielectric_lobe(wo_l, wi_l, eta.x, lobe);
}

float dielectric_material_delta_pmf(vec2 eta, vec3 wo_l, uint lobe) { return smooth_dielectric_pmf(wo_l, eta.x, lobe); }
#endif
