// What every material's device side shares (docs/architecture.md "How to add a material"): the
// kind and trait tests that the pipeline's specialization folds, the render mode, the local
// shading frame, the sample record and pc-sampling's global coherence bound. Each kind's
// entry points live in glsl/materials/<kind>.glsl (the twin of src/scene/materials/<kind>.rs);
// glsl/bsdf/bsdf.glsl dispatches to them. Directions point away from the surface (§1.3).
#ifndef GLINT_MATERIAL_GLSL
#define GLINT_MATERIAL_GLSL
//
// "Model no more than a scene needs": every branch on a material kind tests material_is, which
// is false for a kind outside the pipeline's SPEC_MATERIAL_KINDS (a specialization constant,
// src/layout.rs SPEC_*). The driver folds those branches, and the code only they reach, away
// when it creates the pipeline, so a smooth-dielectric scene's kernels carry no grating, film
// or Harvey–Shack code. The general kernels (every kind) give the same pixels
// (tests/it/specialization.rs).
#include "polar/fresnel.glsl"
#include "polar/stokes.glsl"
#include "plt/coherence.glsl"
#include "scene/texture.glsl"
#include "common/queues.glsl"
#include "bsdf/lobe.glsl"

// Whether the pipeline carries material kind `kind`'s code.
bool scene_has_kind(uint kind) { return (SPEC_MATERIAL_KINDS & (1u << kind)) != 0u; }
// m is of kind `kind`, and the pipeline carries that kind.
bool material_is(GpuMaterial m, uint kind) { return scene_has_kind(kind) && m.kind == kind; }
// Every material is a Lambertian depolarizer: scalar S₀ transport (solve.comp).
bool scene_lambertian_only() { return SPEC_MATERIAL_KINDS == (1u << MATERIAL_LAMBERTIAN); }
// m has trait `t` (TRAIT_*, set by its host module, src/scene/materials), and some material of
// the pipeline's scene does (SPEC_TRAITS), so code only that trait needs folds away elsewhere.
bool material_has(GpuMaterial m, uint t) { return (SPEC_TRAITS & t) != 0u && (m.traits & t) != 0u; }

// Render mode (layout.rs MODE_*): which form of each BSDF the kernels use.
bool mode_ray_optics() { return GLOBALS.mode == MODE_RAY_OPTICS; }
bool mode_pc_sampling() { return GLOBALS.mode == MODE_PC_SAMPLING; }

// Complex IOR of the interior relative to the exterior at λ.
vec2 material_eta(GpuMaterial m, float lambda) {
    return vec2(spectrum_eval(m.ior_n_spectrum, lambda), spectrum_eval(m.ior_k_spectrum, lambda));
}

// The local shading frame: z = the shading normal.
struct LocalFrame { vec3 t; vec3 b; vec3 n; };
LocalFrame local_frame(vec3 ns) {
    LocalFrame f;
    f.n = ns;
    make_frame(ns, f.t, f.b);
    return f;
}
vec3 to_local(LocalFrame f, vec3 v) { return vec3(dot(v, f.t), dot(v, f.b), dot(v, f.n)); }
vec3 from_local(LocalFrame f, vec3 v) { return v.x * f.t + v.y * f.b + v.z * f.n; }

// A reflection lobe needs ω_i, ω_o on the same side of the geometric normal, transmission on
// opposite sides (§6.8).
bool geometric_side_ok(vec3 ng, vec3 wo, vec3 wi, uint lobe) {
    float s = dot(ng, wo) * dot(ng, wi);
    return lobe == LOBE_TRANSMISSION ? s < 0.0 : s > 0.0;
}

// A backward draw of ω_i (bsdf_sample).
struct BsdfSample {
    vec3 wi;
    float pdf;     // solid-angle pdf (BSDF_PDF_BY_CALLER: bsdf_pdf's), or the pmf of a delta lobe
    uint lobe;     // LOBE_* | LOBE_DELTA_BIT
    float weight;  // delta lobes: M₀₀ / pmf, the scalar throughput for RR; else left to the caller
};

// A non-delta draw whose density is bsdf_pdf's (the pc-sampling grating's order mixture).
#define BSDF_PDF_BY_CALLER -1.0

// pc-sampling's global coherence bound as an isotropic diffusivity (Θ_g = λ²/(C_src Ω_g)).
float pc_bound_diffusivity() { return GLOBALS.c_src * GLOBALS.pc_solid_angle; }
vec3 pc_bound_d() { return vec3(pc_bound_diffusivity(), 0.0, pc_bound_diffusivity()); }

// pc-sampling's isotropic sampling covariance of ζ (µm⁻², per axis) at a vertex whose known
// direction lies in the medium of index eta_k: Θ_g⁻¹ = C_src Ω_g / λ_med² bounds Σ_surf from above.
float pc_sampling_sigma(float lambda_nm, float eta_k) {
    float lm = lambda_nm * 1e-3 / eta_k;
    return pc_bound_diffusivity() / (lm * lm);
}
#endif
