// The grating material (docs/PHYSICS.md §6.6): a reflective 1D grating on a conductor or dielectric
// base, as delta diffraction orders (glsl/bsdf/grating.glsl). Local frame: z = the shading
// normal (two-sided: flipped to ω_o's side). The grating vector ĝ is a world direction projected
// onto the tangent plane, or radial about a world point (CD tracks). The recorded lobe carries
// its order in bits 16..31 (grating_lobe_bits). The sample stage picks an order by the backward
// pmf with the λ₀-robust P(m = 0) of §2.2; the solve evaluates ê_m(λ, ω_i) × M_R at the order's
// half vector. Orders m ≠ 0 are dispersive deltas (the path is solved at λ₀ only, §2.2); their
// partially-coherent widening is the D transform of the solve (§5.5). ray-optics: the flat base.
// pc-sampling: every order is a widened lobe under the global bound (bsdf/grating_pc.glsl).
// MATERIAL_GRATING_COATED: the grating under a smooth dielectric coat (bsdf/coated_grating.glsl).
//
// Packed parameters at m.table_offset: the GRATING_* word offsets of src/layout.rs grating_record
// (the crossed axis only with MATERIAL_GRATING_CROSSED; its orders exist only in pipelines
// specialized with SPEC_FEATURE_CROSSED_GRATING).
#ifndef GLINT_GRATING_BSDF_GLSL
#define GLINT_GRATING_BSDF_GLSL
#include "bsdf/grating.glsl"
#include "bsdf/coated_grating.glsl"
#include "bsdf/grating_pc.glsl"

bool grating_coated(GpuMaterial m) { return (m.flags & MATERIAL_GRATING_COATED) != 0u; }
// The coat's (real) index at λ.
float grating_coat_index(GpuMaterial m, float lambda_nm) {
    return spectrum_eval(floatBitsToUint(spectra[m.table_offset + GRATING_COAT_IOR]), lambda_nm);
}

// The index the order code runs with: the coat's, or 1 for a bare grating. The coated grating
// with n_c = 1 is exactly the uncoated one (tests/it/grating/mod.rs
// coated_unit_index_is_the_uncoated_grating), so bare and coated gratings share one inlined copy
// of the order loops in the stage kernels instead of two (their cold lavapipe compile).
float grating_coat_or_air(GpuMaterial m, float lambda_nm) { return grating_coated(m) ? grating_coat_index(m, lambda_nm) : 1.0; }

Grating grating_at(GpuMaterial m, vec3 p, vec3 t, vec3 b) {
    uint o = m.table_offset;
    vec3 v = vec3(spectra[o + GRATING_VECTOR], spectra[o + GRATING_VECTOR + 1u], spectra[o + GRATING_VECTOR + 2u]);
    vec3 gw = floatBitsToUint(spectra[o + GRATING_DIRECTION_MODE]) == 1u ? p - v : v;
    vec2 g = vec2(dot(gw, t), dot(gw, b));
    float l = length(g);
    g = l > 1e-12 ? g / l : vec2(1.0, 0.0);
    Grating gr;
    gr.a1 = GratingAxis(g, spectra[o + GRATING_PERIOD], spectra[o + GRATING_HEIGHT], floatBitsToUint(spectra[o + GRATING_PROFILE]),
                        spectra[o + GRATING_DUTY]);
    gr.a2 = GratingAxis(vec2(0.0, 1.0), 0.0, 0.0, 0u, 0.5);
    if ((m.flags & MATERIAL_GRATING_CROSSED) != 0u) {
        // ĝ₂ = ĝ₁ turned by the packed angle (layout.rs MATERIAL_GRATING_CROSSED).
        vec2 cs = vec2(spectra[o + GRATING_CROSSED_COS], spectra[o + GRATING_CROSSED_SIN]);
        vec2 g2 = vec2(cs.x * g.x - cs.y * g.y, cs.y * g.x + cs.x * g.y);
        gr.a2 = GratingAxis(g2, spectra[o + GRATING_CROSSED_PERIOD], spectra[o + GRATING_CROSSED_HEIGHT],
                            floatBitsToUint(spectra[o + GRATING_CROSSED_PROFILE]), spectra[o + GRATING_CROSSED_DUTY]);
    }
    return gr;
}

// The largest |m| a 1D order can have between two air directions at any wavelength:
// |t(ω_o) + t(ω_i)| ≤ 2, so |m| λ/Λ ≤ 2 (§4.2), at the shortest λ (manifold NEE's order ranges:
// the same at every λ).
int grating_max_order(GpuMaterial m) {
    float period_um = spectra[m.table_offset + GRATING_PERIOD];
    return int(min(floor(2e3 * period_um / LAMBDA_MIN), 127.0));
}

// Order (m, n) in the lobe bits 16..23 and 24..31 (offset 128).
uint grating_lobe_bits(ivec2 mn) { return (uint(mn.x + 128) << 16) | (uint(mn.y + 128) << 24); }
ivec2 grating_lobe_order(uint lobe_bits) {
    return ivec2(int((lobe_bits >> 16) & 255u) - 128, int(lobe_bits >> 24) - 128);
}

// Backward sample of an order for ω_o (z > 0): ω_i, its pmf and the order bits (the coat's
// sampler, bare gratings at n_c = 1).
bool grating_bsdf_sample(GpuMaterial mat, Grating gr, float lambda_nm, vec3 wo, float u, bool classical, out vec3 wi,
                         out float pmf, out uint order_bits) {
    wi = vec3(-wo.xy, wo.z);
    pmf = 1.0;
    order_bits = grating_lobe_bits(ivec2(0));
    if (!(wo.z > 0.0)) return false;
    if (classical) return true;
    ivec2 mn;
    if (!coated_grating_sample(gr, lambda_nm, grating_coat_or_air(mat, lambda_nm), wo, u, mn, wi, pmf)) return false;
    if (abs(mn.x) > 127 || abs(mn.y) > 127) return false;
    order_bits = grating_lobe_bits(mn);
    return pmf > 0.0 && wi.z > 0.0;
}

// The sample stage's pmf of the recorded order at λ (hero-wavelength MIS).
float grating_bsdf_pmf(GpuMaterial mat, Grating gr, float lambda_nm, vec3 wo, uint lobe_bits, bool classical) {
    if (classical) return 1.0;
    return coated_grating_pmf(gr, lambda_nm, grating_coat_or_air(mat, lambda_nm), wo, grating_lobe_order(lobe_bits));
}

// The recorded order for light arriving along −ω_i: ê_m(λ, ω_i) × M_R at the half vector of
// (ω_i, ω_o) (coated: the composite of bsdf/coated_grating.glsl), as a Mueller matrix in the
// interaction frames of §1.4 with the s axis s_axis (local).
mat4 grating_bsdf_mueller(GpuMaterial mat, Grating gr, float lambda_nm, vec2 eta, vec3 wo, vec3 wi, uint lobe_bits,
                          vec3 s_axis, bool classical) {
    if (!(wo.z > 0.0) || !(wi.z > 0.0)) return mat4(0.0);
    return coated_grating_mueller(gr, lambda_nm, grating_coat_or_air(mat, lambda_nm), eta, wo, wi,
                                  grating_lobe_order(lobe_bits), s_axis, classical);
}
#endif
