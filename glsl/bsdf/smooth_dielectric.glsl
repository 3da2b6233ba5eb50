// Smooth dielectric interface: delta reflection and refraction (docs/PHYSICS.md §6.1, §6.8).
//
// Local shading frame: z = the surface's outward (front) normal; the exterior (z > 0) is air
// (η = 1), the interior (z < 0) has real index n_int. ω_o and ω_i point away from the surface
// (§1.3); ω_o may lie on either side (ω_o.z < 0: the camera is inside). z = 0 counts as the
// exterior. Mueller matrices are column-major (m[col][row]); see polar/fresnel.glsl.
#ifndef GLINT_SMOOTH_DIELECTRIC_GLSL
#define GLINT_SMOOTH_DIELECTRIC_GLSL
#include "polar/fresnel.glsl"

#define SMOOTH_LOBE_REFLECTION 0u
#define SMOOTH_LOBE_TRANSMISSION 1u

// Index on the side of direction w (n_int is clamped to ≥ 1e-4 so that no ratio overflows).
float smooth_dielectric_side_index(vec3 w, float n_int) { return w.z >= 0.0 ? 1.0 : max(n_int, 1e-4); }
// Index on the side opposite to w.
float smooth_dielectric_other_index(vec3 w, float n_int) { return w.z >= 0.0 ? max(n_int, 1e-4) : 1.0; }

// F = ½(R_s + R_p) for light arriving at ω_o's side, i.e. cos = |ω_o.z| and
// η = η(other side)/η(ω_o side); 1 under TIR (no refracted path can reach ω_o). By reciprocity
// this equals the reflectance seen from the refracted side.
float smooth_dielectric_fresnel(vec3 wo, float n_int) {
    float eta_o = smooth_dielectric_side_index(wo, n_int);
    float eta_x = smooth_dielectric_other_index(wo, n_int);
    return fresnel_reflectance(abs(wo.z), vec2(eta_x / eta_o, 0.0));
}

// Probability of choosing `lobe` for this ω_o: F (reflection) or 1 − F (transmission).
float smooth_dielectric_pmf(vec3 wo, float n_int, uint lobe) {
    float F = smooth_dielectric_fresnel(wo, n_int);
    return lobe == SMOOTH_LOBE_REFLECTION ? F : 1.0 - F;
}

// Backward sampling for known ω_o: reflection (ω_i = (−ω_o.x, −ω_o.y, ω_o.z)) with pmf F,
// else refraction with pmf 1 − F, where ω_i lies on the other side and the light, travelling
// along −ω_i, refracts into ω_o: η_o ω_o,xy = −η_i ω_i,xy. u ∈ [0, 1). Returns false (pmf 0,
// ω_i = mirror) only for ω_o in the tangent plane (ω_o.z = 0). Under TIR F = 1 exactly, so the
// sample is always the reflection.
bool smooth_dielectric_sample(vec3 wo, float n_int, float u, out vec3 wi, out float pmf, out uint lobe) {
    wi = vec3(-wo.x, -wo.y, wo.z);
    lobe = SMOOTH_LOBE_REFLECTION;
    pmf = 0.0;
    if (wo.z == 0.0) return false;
    float F = smooth_dielectric_fresnel(wo, n_int);
    if (u < F) {
        pmf = F;
        return true;
    }
    float eta_o = smooth_dielectric_side_index(wo, n_int);
    float eta_i = smooth_dielectric_other_index(wo, n_int);
    // |ω_i.z| is the transmitted cosine seen from ω_o's side, the same value that F used (so
    // that M_T,00/(1 − F) = (η_t/η_i)² to rounding); F < 1 here, so it is real.
    float z = fresnel_cos_t(abs(wo.z), vec2(eta_i / eta_o, 0.0)).x;
    vec2 xy = -(eta_o / eta_i) * wo.xy;
    wi = normalize(vec3(xy, wo.z > 0.0 ? -z : z));
    lobe = SMOOTH_LOBE_TRANSMISSION;
    pmf = 1.0 - F;
    return true;
}

// Mueller matrix of `lobe` for light arriving along d_in = −ω_i and leaving along d_out = ω_o,
// in the §1.4 interaction frames (ŝ = normalize(d_in × d_out); the caller rotates into ŝ
// first). Reflection: M_R(|ω_i.z|, η(other)/η(ω_o side)). Transmission: M_T (radiance form,
// incl. (η_t/η_i)²) with η = η(ω_o side)/η(ω_i side), cos_i = |ω_i.z| — forward light flow;
// the transmitted cosine is taken as |ω_o.z| (exact for the delta partner, and well conditioned
// near the critical angle, where recomputing it from cos_i is not).
// Zero when ω_i is strictly on the wrong side for the lobe (ω_i.z = 0 is accepted by both).
FresnelLobe smooth_dielectric_lobe(vec3 wo, vec3 wi, float n_int, uint lobe) {
    float eta_o = smooth_dielectric_side_index(wo, n_int);
    float eta_x = smooth_dielectric_other_index(wo, n_int);
    if (lobe == SMOOTH_LOBE_REFLECTION) {
        if (wo.z * wi.z < 0.0) return fresnel_lobe_zero();
        return fresnel_lobe(FRESNEL_LOBE_REFLECT, 1.0, abs(wi.z), 0.0, vec2(eta_x / eta_o, 0.0));
    }
    if (wo.z * wi.z > 0.0) return fresnel_lobe_zero();
    return fresnel_lobe(FRESNEL_LOBE_TRANSMIT_COSINES, 1.0, abs(wi.z), abs(wo.z), vec2(eta_o / eta_x, 0.0));
}

mat4 smooth_dielectric_mueller(vec3 wo, vec3 wi, float n_int, uint lobe) {
    return fresnel_lobe_mueller(smooth_dielectric_lobe(wo, wi, n_int, lobe));
}
#endif
