// Plastic: a Lambertian base under a smooth dielectric coat of index n (docs/PHYSICS.md §6.9,
// docs/materials.md "Plastic"). Two lobes, in the local shading frame (z = normal, ω away from
// the surface, both above it; the material is two-sided):
//   specular: the coat's delta mirror reflection, Mueller M_R(cos θ_o, n);
//   diffuse:  light refracted into the coat, scattered by the base (albedo ρ) and refracted out,
//             summed over its internal reflections at the coat (mean internal reflectance F̄ᵢ):
//             f = ρ (1 − F(θ_i)) (1 − F(θ_o)) / (π n² (1 − ρ F̄ᵢ)), depolarized [A].
// For ρ = 1 the directional albedo is exactly 1 at every angle (F(θ_o) + (1 − F(θ_o))), by
// 1 − F̄ₑ = n² (1 − F̄ᵢ). Sampling: the mirror or the diffuse lobe in proportion to their albedos,
// F(θ_o) against (1 − F(θ_o)) a_max, a_max = ρ_max (1 − F̄ᵢ)/(1 − ρ_max F̄ᵢ) the diffuse albedo of
// the base's largest ρ over λ (so the choice does not depend on λ, and a black base never
// draws the diffuse lobe); the diffuse direction cosine-weighted.
// The GpuMaterial: albedo_spectrum = ρ, ior_n_spectrum = n (constant), classical.y = F̄ᵢ,
// classical.z = a_max.
#ifndef GLINT_PLASTIC_GLSL
#define GLINT_PLASTIC_GLSL
#include "polar/fresnel.glsl"

float plastic_fresnel(float cos_theta, float n) { return fresnel_reflectance(abs(cos_theta), vec2(n, 0.0)); }

// The diffuse lobe's f (sr⁻¹, no cosine) for local directions above the surface.
float plastic_diffuse_eval(float albedo, float n, float mean_internal, vec3 wo, vec3 wi) {
    if (wo.z <= 0.0 || wi.z <= 0.0) return 0.0;
    float t = (1.0 - plastic_fresnel(wi.z, n)) * (1.0 - plastic_fresnel(wo.z, n));
    return albedo * t * INV_PI / (n * n * max(1.0 - albedo * mean_internal, 1e-6));
}

// Probability of drawing the mirror: F / (F + (1 − F) a_max).
float plastic_specular_pmf(vec3 wo, float n, float a_max) {
    float f = plastic_fresnel(wo.z, n), d = f + (1.0 - f) * a_max;
    return d > 0.0 ? f / d : 1.0;
}

// Solid-angle pdf of the diffuse draw.
float plastic_diffuse_pdf(vec3 wo, float n, float a_max, vec3 wi) {
    if (wi.z <= 0.0) return 0.0;
    return (1.0 - plastic_specular_pmf(wo, n, a_max)) * wi.z * INV_PI;
}

// Draws the lobe: the mirror (delta) or a cosine-weighted diffuse direction.
bool plastic_sample(vec3 wo, float n, float a_max, vec3 u, out vec3 wi, out float pdf, out bool specular) {
    float ps = plastic_specular_pmf(wo, n, a_max);
    specular = u.x < ps;
    if (specular) {
        wi = vec3(-wo.x, -wo.y, wo.z);
        pdf = ps;
    } else {
        wi = sample_cosine_hemisphere(u.yz);
        pdf = (1.0 - ps) * wi.z * INV_PI;
    }
    return pdf > 0.0 && wo.z > 0.0;
}

// The recorded lobe as scale × one Fresnel matrix (§1.4 frames).
FresnelLobe plastic_lobe(float albedo, float n, float mean_internal, vec3 wo, vec3 wi, bool delta) {
    if (delta) return fresnel_lobe(FRESNEL_LOBE_REFLECT, 1.0, abs(wo.z), 0.0, vec2(n, 0.0));
    return fresnel_lobe(FRESNEL_LOBE_DEPOLARIZE, plastic_diffuse_eval(albedo, n, mean_internal, wo, wi), 1.0, 1.0,
                        vec2(1.0, 0.0));
}
#endif
