// Smooth conductor: delta mirror reflection with complex index η̃ = n + iκ (docs/PHYSICS.md §6.2).
// Local shading frame with z = normal; ω_o points away from the surface. Sampling is
// deterministic (pmf 1, weight M₀₀ = R). The back face (black or two-sided, §6.8) is the
// caller's decision; here cos θ = |ω_o.z|. Mueller matrices are column-major (m[col][row]).
#ifndef GLINT_SMOOTH_CONDUCTOR_GLSL
#define GLINT_SMOOTH_CONDUCTOR_GLSL
#include "polar/fresnel.glsl"

vec3 smooth_conductor_direction(vec3 wo) { return vec3(-wo.x, -wo.y, wo.z); }

// M_R(cos θ, η̃) in the §1.4 interaction frames (x̂ = ŝ).
FresnelLobe smooth_conductor_lobe(vec3 wo, vec2 eta) {
    return fresnel_lobe(FRESNEL_LOBE_REFLECT, 1.0, abs(wo.z), 0.0, eta);
}

mat4 smooth_conductor_mueller(vec3 wo, vec2 eta) {
    return fresnel_reflection_mueller(abs(wo.z), eta);
}
#endif
