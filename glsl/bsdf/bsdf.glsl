// Material dispatch: evaluation, pdf and sampling by GpuMaterial::kind. Every BSDF file
// provides eval/pdf/sample; this is the one switch over kinds.
#ifndef GLINT_BSDF_GLSL
#define GLINT_BSDF_GLSL
#include "bsdf/lambertian.glsl"

// f(ω_o, ω_i) at λ (sr⁻¹), without the cosine. Normals face the side of ω_o.
float bsdf_eval(uint material, float lambda, vec3 ns, vec3 ng, vec3 wo, vec3 wi) {
    GpuMaterial m = materials[material];
    return lambertian_eval(spectrum_eval(m.albedo_spectrum, lambda), ns, ng, wo, wi);
}

float bsdf_pdf(uint material, vec3 ns, vec3 ng, vec3 wo, vec3 wi) {
    return lambertian_pdf(ns, ng, wi);
}

// Samples ω_i given ω_o; returns its solid-angle pdf (0: no sample).
float bsdf_sample(uint material, vec3 ns, vec3 ng, vec3 wo, vec2 u, out vec3 wi) {
    wi = lambertian_sample(ns, u);
    return lambertian_pdf(ns, ng, wi);
}
#endif
