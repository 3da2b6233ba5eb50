// Material dispatch (docs/PHYSICS.md §6): the one switch over GpuMaterial::kind, one call per
// kind into its glsl/materials/<kind>.glsl; the predicates read the material's traits (TRAIT_*,
// set by its host module). World-space entry points; the kinds' files build the local shading
// frame (z = shading normal) where they need it. Directions point away from the surface (§1.3).
//
// Two roles: the sample stage needs scalar values f₀₀, pdfs and sampling at λ₀; the solve
// stage needs the Mueller matrix of the recorded lobe at each wavelength (§5.4).
#ifndef GLINT_BSDF_GLSL
#define GLINT_BSDF_GLSL
#include "materials/material.glsl"
#include "materials/lambertian.glsl"
#include "materials/dielectric.glsl"
#include "materials/conductor.glsl"
#include "materials/rough.glsl"
#include "materials/thin_film.glsl"
#include "materials/birefringent.glsl"
#include "materials/polarizer.glsl"
#include "materials/coated_rough.glsl"
#include "materials/plastic.glsl"
#include "materials/grating.glsl"

// Distinguishes its two faces (an interface between two media: the exterior is the front);
// every other material is two-sided (docs/PHYSICS.md §6.8 [A]).
bool material_is_two_sided(uint material) { return !material_has(materials[material], TRAIT_ONE_SIDED); }

// Only delta lobes: NEE cannot connect through it. pc-sampling widens a grating's orders into
// lobes NEE can reach (bsdf/grating_pc.glsl).
bool material_is_delta_only(uint material) {
    GpuMaterial m = materials[material];
    return material_has(m, TRAIT_DELTA_ONLY) && !grating_pc_widened(m);
}

// The albedo guide's spectrum (docs/denoising.md): a Lambertian's or a plastic base's albedo, a conductor's (or a
// coated base's) normal-incidence reflectance ((n−1)² + k²)/((n+1)² + k²), 1 for the rest.
float bsdf_guide_albedo(GpuMaterial m, float lambda) {
    if (material_is(m, MATERIAL_LAMBERTIAN) || material_is(m, MATERIAL_PLASTIC)) return material_albedo(m, lambda);
    if (material_is(m, MATERIAL_SMOOTH_CONDUCTOR) || material_is(m, MATERIAL_ROUGH_CONDUCTOR) ||
        material_is(m, MATERIAL_COATED_ROUGH)) {
        vec2 e = material_eta(m, lambda);
        return ((e.x - 1.0) * (e.x - 1.0) + e.y * e.y) / ((e.x + 1.0) * (e.x + 1.0) + e.y * e.y);
    }
    return 1.0;
}

// The albedo guide in XYZ: its spectrum at the AOV wavelengths of λ₀ (spectral/spectrum.glsl).
vec3 bsdf_guide_albedo_xyz(uint material, float lambda0) {
    GpuMaterial m = materials[material];
    vec3 xyz = vec3(0.0);
    for (uint j = 0u; j < AOV_ALBEDO_WAVELENGTHS; ++j) {
        float l = aov_albedo_wavelength(lambda0, j);
        xyz += bsdf_guide_albedo(m, l) * cmf_eval(l);
    }
    return xyz * AOV_ALBEDO_STEP;
}

// Whether the recorded lobe's value depends on the bundle's coherence (docs/PHYSICS.md §5.4 step 3):
// the Harvey–Shack scatter lobe (in every mode but ray-optics). Lambertian, smooth and specular
// delta lobes do not; their D transform still matters for later vertices.
bool bsdf_coherence_sensitive(uint material, uint lobe_bits) {
    return material_has(materials[material], TRAIT_COHERENCE_SENSITIVE) && (lobe_bits & LOBE_DELTA_BIT) == 0u &&
           !mode_ray_optics();
}

// Whether the recorded lobe needs the incident bundle's D without being coherence-sensitive in
// the sense above: a single film's delta lobes (partially-coherent film, §6.5 [D]). The solve
// then tracks D on the path, but the vertex does not change the distant-light handling
// (solve.comp distant_integrated): a sun seen in a film stays a disk-sampled light, D = 0 (§5.3).
bool bsdf_needs_d(uint material) {
    return material_has(materials[material], TRAIT_NEEDS_D) && !mode_ray_optics();
}

// Whether the recorded lobe depolarizes and resets the bundle's coherence to an area source at
// the next receiver (docs/PHYSICS.md §5.5): a Lambertian, and a plastic's diffuse lobe.
bool bsdf_resets_coherence(uint material, uint lobe_bits) {
    return material_has(materials[material], TRAIT_DEPOLARIZING) && (lobe_bits & LOBE_DELTA_BIT) == 0u;
}

// Scalar f₀₀ of the non-delta part at λ (sr⁻¹, no cosine), in the mode's form (pc-sampling:
// under the global coherence bound, isotropic in the incident frame).
float bsdf_eval(uint material, float lambda, vec3 p, vec3 ns, vec3 ng, vec3 wo, vec3 wi) {
    GpuMaterial m = coated_or_bare(materials[material]);
    if (material_is(m, MATERIAL_LAMBERTIAN)) return lambertian_material_eval(m, lambda, ns, ng, wo, wi);
    if (material_is(m, MATERIAL_PLASTIC)) return plastic_material_eval(m, lambda, ns, ng, wo, wi);
    if (material_is(m, MATERIAL_GRATING)) return grating_material_eval(m, lambda, p, ns, ng, wo, wi);
    if (material_is(m, MATERIAL_COATED_ROUGH)) return coated_rough_material_eval(m, lambda, ns, ng, wo, wi);
    if (material_is_rough(m)) return rough_material_eval(m, lambda, ns, ng, wo, wi);
    return 0.0;
}

// Solid-angle pdf of sampling ω_i (non-delta part, including lobe-selection probabilities),
// for the mode's sampler.
float bsdf_pdf(uint material, float lambda, vec3 p, vec3 ns, vec3 ng, vec3 wo, vec3 wi) {
    GpuMaterial m = coated_or_bare(materials[material]);
    if (material_is(m, MATERIAL_LAMBERTIAN)) return lambertian_pdf(ns, ng, wi);
    if (material_is(m, MATERIAL_PLASTIC)) return plastic_material_pdf(m, lambda, ns, ng, wo, wi);
    if (material_is(m, MATERIAL_GRATING)) return grating_material_pdf(m, lambda, p, ns, ng, wo, wi);
    if (material_is(m, MATERIAL_COATED_ROUGH)) return coated_rough_material_pdf(m, lambda, ns, wo, wi);
    if (material_is_rough(m)) return rough_material_pdf(m, lambda, ns, ng, wo, wi);
    return 0.0;
}

// Backward sampling of ω_i for known ω_o at λ (the sample stage, §4), from the mode's form of
// the BSDF: coherent (sample-solve, coherent), partially coherent under the global bound
// (pc-sampling), classical microfacet (ray-optics). A non-delta draw returns its direction,
// lobe and pdf only: its weight f₀₀ |cos θ_i| / pdf is the caller's, from bsdf_eval (and from
// bsdf_pdf when pdf = BSDF_PDF_BY_CALLER), so that the stage kernel evaluates every material's
// lobe at one call site, shared with NEE (sample_bsdf.comp): each call site inlines the whole
// material switch, and the kernel's cold lavapipe compile grows faster than its size.
bool bsdf_sample(uint material, float lambda, vec3 p, vec3 ns, vec3 ng, vec3 wo, vec4 u, out BsdfSample s) {
    GpuMaterial m = coated_or_bare(materials[material]);
    s.wi = vec3(0.0, 0.0, 1.0);
    s.pdf = 0.0;
    s.lobe = LOBE_REFLECTION;
    s.weight = 0.0;
    if (material_is(m, MATERIAL_LAMBERTIAN)) return lambertian_material_sample(ns, ng, u.xy, s);
    LocalFrame f = local_frame(ns);
    vec3 wo_l = to_local(f, wo);
    // Evaluated once here rather than in each kind's branch: every copy is inlined into the
    // general kernels, and lavapipe's compile time grows with them.
    vec2 eta = material_eta(m, lambda);
    vec3 wi_l;
    bool ok = false;
    if (material_is(m, MATERIAL_SMOOTH_DIELECTRIC)) ok = dielectric_material_sample(eta, wo_l, u, s, wi_l);
    else if (material_is(m, MATERIAL_SMOOTH_CONDUCTOR)) ok = conductor_material_sample(eta, wo_l, s, wi_l);
    else if (material_is(m, MATERIAL_GRATING)) ok = grating_material_sample(m, lambda, eta, p, f, wo_l, u, s, wi_l);
    else if (material_is(m, MATERIAL_BIREFRINGENT)) ok = birefringent_material_sample(m, lambda, eta, p, f, wo_l, u, s, wi_l);
    else if (material_is(m, MATERIAL_POLARIZER)) ok = polarizer_material_sample(m, wo_l, s, wi_l);
    else if (material_is(m, MATERIAL_THIN_FILM)) ok = thin_film_material_sample(m, lambda, p, wo_l, u, s, wi_l);
    else if (material_is(m, MATERIAL_PLASTIC)) ok = plastic_material_sample(m, eta, wo_l, u, s, wi_l);
    else if (material_is(m, MATERIAL_COATED_ROUGH)) ok = coated_rough_material_sample(m, lambda, eta, p, wo_l, u, s, wi_l);
    else if (material_is_rough(m)) ok = rough_material_sample(m, lambda, eta, wo_l, u, s, wi_l);
    if (!ok) return false;
    s.wi = from_local(f, wi_l);
    if (!(s.pdf > 0.0 || s.pdf == BSDF_PDF_BY_CALLER) || !geometric_side_ok(ng, wo, s.wi, s.lobe & 255u)) return false;
    if ((s.lobe & LOBE_DELTA_BIT) == 0u) return true;  // the weight is the caller's
    return s.weight > 0.0 && !isinf(s.weight) && !isnan(s.weight);
}

// The recorded lobe at λ for light arriving along −ω_i and leaving along ω_o, as scale × one
// Fresnel matrix in the interaction frames of §1.4 (the caller rotates the Stokes vector), for
// the kinds whose lobe is one (bsdf_mueller has the others). A non-delta lobe is f (sr⁻¹); the
// caller multiplies by |cos θ_i| (§5.4). Zero if not allowed. d_in: the incident bundle's
// diffusivity D_eff (xx, xy, yy) in the incident interaction frame (e1, −ω_i × e1)
// (plt/coherence.glsl); the partially-coherent lobe uses it (0: coherent).
FresnelLobe bsdf_lobe(GpuMaterial m, float lambda, vec3 ns, vec3 ng, vec3 wo, vec3 wi, uint lobe_bits, vec3 d_in,
                      vec3 e1) {
    uint lobe = lobe_bits & 255u;
    bool delta = (lobe_bits & LOBE_DELTA_BIT) != 0u;
    if (!geometric_side_ok(ng, wo, wi, lobe)) return fresnel_lobe_zero();
    if (material_is(m, MATERIAL_LAMBERTIAN)) return lambertian_material_lobe(m, lambda, ns, ng, wo, wi);
    LocalFrame f = local_frame(ns);
    vec3 wo_l = to_local(f, wo), wi_l = to_local(f, wi);
    vec2 eta = material_eta(m, lambda);
    if (material_is(m, MATERIAL_SMOOTH_DIELECTRIC)) return dielectric_material_lobe(eta, wo_l, wi_l, lobe);
    if (material_is(m, MATERIAL_SMOOTH_CONDUCTOR)) return conductor_material_lobe(eta, wo_l);
    if (material_is(m, MATERIAL_PLASTIC)) return plastic_material_lobe(m, lambda, eta, wo_l, wi_l, lobe, delta);
    if (material_is_rough(m)) return rough_material_lobe(m, lambda, eta, wi, f, wo_l, wi_l, lobe, delta, d_in, e1);
    return fresnel_lobe_zero();
}

// Mueller matrix of the recorded lobe (bsdf_lobe, or the kind's own: a film's stack, a grating
// order, a slab, a sheet, a coated base are not one Fresnel matrix) in the §1.4 frames; d_in,
// e1 as for bsdf_lobe.
mat4 bsdf_mueller(uint material, float lambda, vec3 p, vec3 ns, vec3 ng, vec3 wo, vec3 wi, uint lobe_bits,
                  vec3 d_in, vec3 e1) {
    GpuMaterial m = coated_or_bare(materials[material]);
    if (material_is(m, MATERIAL_GRATING)) return grating_material_mueller(m, lambda, p, ns, ng, wo, wi, lobe_bits, e1);
    if (material_is(m, MATERIAL_BIREFRINGENT)) return birefringent_material_mueller(m, lambda, p, ns, ng, wo, wi, lobe_bits, e1);
    if (material_is(m, MATERIAL_POLARIZER)) return polarizer_material_mueller(m, ns, ng, wo, wi, lobe_bits, e1);
    if (material_is(m, MATERIAL_THIN_FILM)) return thin_film_material_mueller(m, lambda, p, ns, ng, wo, wi, lobe_bits, d_in, e1);
    if (material_is(m, MATERIAL_COATED_ROUGH)) {
        return coated_rough_material_mueller(m, lambda, p, ns, ng, wo, wi, lobe_bits, d_in, e1);
    }
    return fresnel_lobe_mueller(bsdf_lobe(m, lambda, ns, ng, wo, wi, lobe_bits, d_in, e1));
}

// The sample stage's density of the recorded lobe at λ: the solid-angle pdf of a non-delta
// lobe (bsdf_pdf), or the pmf of a delta lobe (hero-wavelength MIS, docs/PHYSICS.md §2.2).
float bsdf_lobe_density(uint material, float lambda, vec3 p, vec3 ns, vec3 ng, vec3 wo, vec3 wi, uint lobe_bits) {
    if ((lobe_bits & LOBE_DELTA_BIT) == 0u) return bsdf_pdf(material, lambda, p, ns, ng, wo, wi);
    GpuMaterial m = coated_or_bare(materials[material]);
    uint lobe = lobe_bits & 255u;
    LocalFrame f = local_frame(ns);
    vec3 wo_l = to_local(f, wo);
    vec2 eta = material_eta(m, lambda);
    if (material_is(m, MATERIAL_COATED_ROUGH)) return coated_rough_material_delta_pmf(m, lambda, wo_l);
    if (material_is(m, MATERIAL_SMOOTH_DIELECTRIC)) return dielectric_material_delta_pmf(eta, wo_l, lobe);
    if (material_is(m, MATERIAL_SMOOTH_CONDUCTOR) || material_is(m, MATERIAL_POLARIZER)) return 1.0;
    if (material_is(m, MATERIAL_PLASTIC)) return plastic_material_delta_pmf(m, eta, wo_l);
    if (material_is(m, MATERIAL_GRATING)) return grating_material_delta_pmf(m, lambda, eta, p, f, wo_l, lobe_bits);
    if (material_is(m, MATERIAL_BIREFRINGENT)) return birefringent_material_delta_pmf(eta, wo_l, lobe);
    if (material_is(m, MATERIAL_THIN_FILM)) return thin_film_material_delta_pmf(m, lambda, wo_l, lobe);
    if (material_is_rough(m)) return rough_material_delta_pmf(m, lambda, eta, wo_l, lobe);
    return 0.0;
}

// η_i/η_o = λ_med,o/λ_med,i across the recorded lobe at λ (1 for reflection, and through a thin
// sheet: the same medium on both sides) (§5.5).
float bsdf_medium_ratio(uint material, float lambda, vec3 ng, vec3 wo, vec3 wi) {
    if (dot(ng, wo) * dot(ng, wi) > 0.0) return 1.0;
    GpuMaterial m = materials[material];
    if (material_has(m, TRAIT_THIN_SHEET)) return 1.0;
    float n = spectrum_eval(m.ior_n_spectrum, lambda);
    // Dielectrics keep their front normal: ω on the front side lies in the exterior (η = 1).
    return dot(ng, wi) > 0.0 ? 1.0 / n : n;
}
#endif
