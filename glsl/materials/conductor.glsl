// `conductor` (src/scene/materials/conductor.rs): a smooth conductor, a Fresnel mirror
// (docs/PHYSICS.md §6.2; bsdf/smooth_conductor.glsl).
#ifndef GLINT_MATERIALS_CONDUCTOR_GLSL
#define GLINT_MATERIALS_CONDUCTOR_GLSL
#include "materials/material.glsl"
#include "bsdf/smooth_conductor.glsl"

// eta: material_eta at λ (the dispatch evaluates it once for every kind).
bool conductor_material_sample(vec2 eta, vec3 wo_l, inout BsdfSample s, out vec3 wi_l) {
    wi_l = smooth_conductor_direction(wo_l);
    mat4 M = smooth_conductor_mueller(wo_l, eta);
    s.lobe = LOBE_REFLECTION | LOBE_DELTA_BIT;
    s.pdf = 1.0;
    s.weight = M[0][0];
    return true;
}

FresnelLobe conductor_material_lobe(vec2 eta, vec3 wo_l) { return smooth_conductor_lobe(wo_l, eta); }
#endif
