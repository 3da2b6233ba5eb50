// Beckmann microfacet rough conductor / rough dielectric: the CLASSICAL (geometric-optics,
// no interference) counterpart of the Harvey–Shack BSDF (docs/PHYSICS.md §6.4) for the ray-optics
// render mode. Walter et al. 2007, "Microfacet models for refraction through rough surfaces".
//
// FRAME (as bsdf/harvey_shack.glsl). Local shading frame, z = outward normal; the exterior has
// η = 1 and `eta` is the interior index relative to it (complex (n, κ) for a conductor, real for
// a dielectric). ω_o (toward the camera) and ω_i (toward the light) both point away from the
// surface; z > 0 is the exterior, z < 0 the interior, z = 0 is rejected (0 / false). Same side →
// reflection (R), opposite sides → transmission (T, dielectric only). A conductor reflects only
// on the exterior side (any z < 0 gives 0; the caller flips the frame for two-sided
// conductors, §6.8). A dielectric works from both sides (incidence from inside sees 1/η).
//
// MATERIAL. m.kind = MATERIAL_ROUGH_CONDUCTOR or MATERIAL_ROUGH_DIELECTRIC; `alpha` = Beckmann
// roughness (rms slope, src/bsdf_tables/classical.rs, stored in m.classical.x), clamped here to
// [1e-4, 1].
//
// MODEL (η_o, η_i = real indices of the media of ω_o, ω_i; h = microfacet normal, h_z > 0):
//   D(h)   = exp(−tan²θ_h/α²) / (π α² cos⁴θ_h)                              (Beckmann)
//   Λ(ω)   = ½ (e^{−a²}/(a√π) − erfc(a)),  a = |cot θ|/α                     (exact Smith Λ)
//   G1(ω,h)= χ⁺((ω·h) ω_z) / (1 + Λ(ω)),   G = G1(ω_o,h) G1(ω_i,h)           (separable, Walter)
//   R:  h ∝ ω_i + ω_o,             f = D G / (4 |ω_i,z| |ω_o,z|) · M_R(|ω_i·h|)
//   T:  h ∝ −(η_i ω_i + η_o ω_o),  f = |ω_i·h||ω_o·h| / (|ω_i,z||ω_o,z|) · η_i² D G / |η_i ω_i + η_o ω_o|²
//                                      · M_T(|ω_i·h|)
//   M_R, M_T: Fresnel Mueller matrices for incidence from ω_i's side (polar/fresnel.glsl; M_T
//   includes (η_o/η_i)², so f₀₀ is Walter's η_o² (1 − F) D G |…| / (η_i ω_i·h + η_o ω_o·h)²).
//   f(i → o)/η_o² = f(o → i)/η_i² (and f_R is symmetric).
//   erfc: Numerical Recipes' Chebyshev fit `erfcc` (fractional error < 1.2e-7), erf by its
//   Taylor series below 0.5; erf⁻¹: Giles 2010 (single precision).
//
// SAMPLING (backward: ω_o known, ω_i sampled). Visible normals of ω_o (Heitz & d'Eon 2014) with
// the Beckmann slope inversion of Jakob 2014 / Mitsuba 3 (safeguarded Newton in erf space):
//   pdf(h) = G1(ω_o) max(0, ω_o·h) D(h) / |ω_o,z|   (in the frame flipped to ω_o,z > 0)
//   dielectric: R with probability F(ω_o·h) (unpolarized, incidence from ω_o's side; 1 under
//   TIR at the facet), else T;
//   pdf(ω_i) = pdf(h) · P(lobe) · { 1/(4 ω_o·h) (R);  η_i² |ω_i·h| / |η_o ω_o + η_i ω_i|² (T) }.
//   A sample below its hemisphere fails (that mass is lost; mf_pdf integrates to ≤ 1). Weight
//   f₀₀ |cos θ_i| / pdf = G1(ω_i) for R and (η_o/η_i)² G1(ω_i) for T (real Fresnel).
//   Slope accuracy (f32): |Δs| ≤ 2e-6 (unit-α slope) for u ∈ [0.01, 0.99], ≤ 3e-4 within 1e-4 of
//   the ends, a few 1e-2 in the last 1e-4 (resolution of erf near ±1; tests/it/rough/microfacet.rs).
//
// Define MF_WHITE_FURNACE before including for white-furnace tests: the conductor's M_R becomes
// the identity (depolarizing lobe with M₀₀ = scale); the dielectric keeps the Fresnel power split
// but drops polarization and the radiance factor: M_R → F, M_T → 1 − F (scalars), so that the
// sampler's weight is G1(ω_i) for both lobes and ∫ f |cos θ_i| dω_i = R + T power ≤ 1.
//
// MATRIX LAYOUT: column-major GLSL, math element (r, c) = M[c][r] (see polar/fresnel.glsl).
#ifndef GLINT_MICROFACET_GLSL
#define GLINT_MICROFACET_GLSL
#include "common/math.glsl"
#include "polar/fresnel.glsl"

#define MF_LOBE_R 0u
#define MF_LOBE_T 1u
#define MF_INV_SQRT_PI 0.56418958354775628695
#define MF_ALPHA_MIN 1e-4

// ---- special functions ---------------------------------------------------------------------

// erfc(x), fractional error < 1.2e-7 for every x (Numerical Recipes §6.2, erfcc).
float mf_erfc(float x) {
    float z = abs(x);
    float t = 1.0 / (1.0 + 0.5 * z);
    float p = -0.82215223 + t * 0.17087277;
    p = 1.48851587 + t * p;
    p = -1.13520398 + t * p;
    p = 0.27886807 + t * p;
    p = -0.18628806 + t * p;
    p = 0.09678418 + t * p;
    p = 0.37409196 + t * p;
    p = 1.00002368 + t * p;
    float r = t * exp(min(z, 1e4) * -min(z, 1e4) - 1.26551223 + t * p);
    return x >= 0.0 ? r : 2.0 - r;
}

// erf(x): Taylor series for |x| < 0.5 (error < 3e-8), 1 − erfc otherwise.
float mf_erf(float x) {
    if (abs(x) < 0.5) {
        float x2 = x * x;
        float s = 1.0 + x2 * (-1.0 / 3.0 + x2 * (0.1 + x2 * (-1.0 / 42.0 + x2 * (1.0 / 216.0 - x2 * (1.0 / 1320.0)))));
        return 1.12837916709551257390 * x * s;
    }
    return x > 0.0 ? 1.0 - mf_erfc(x) : mf_erfc(-x) - 1.0;
}

// erf⁻¹(x), |x| < 1 (Giles 2010, "Approximating the erfinv function", single precision).
float mf_erfinv(float x) {
    float w = -log(max((1.0 - x) * (1.0 + x), 1e-30));
    float p;
    if (w < 5.0) {
        w -= 2.5;
        p = 2.81022636e-08;
        p = 3.43273939e-07 + p * w;
        p = -3.5233877e-06 + p * w;
        p = -4.39150654e-06 + p * w;
        p = 0.00021858087 + p * w;
        p = -0.00125372503 + p * w;
        p = -0.00417768164 + p * w;
        p = 0.246640727 + p * w;
        p = 1.50140941 + p * w;
    } else {
        w = sqrt(w) - 3.0;
        p = -0.000200214257;
        p = 0.000100950558 + p * w;
        p = 0.00134934322 + p * w;
        p = -0.00367342844 + p * w;
        p = 0.00573950773 + p * w;
        p = -0.0076224613 + p * w;
        p = 0.00943887047 + p * w;
        p = 1.00167406 + p * w;
        p = 2.83297682 + p * w;
    }
    return p * x;
}

// ---- media -----------------------------------------------------------------------------------

bool mf_is_dielectric(GpuMaterial m) { return m.kind == MATERIAL_ROUGH_DIELECTRIC; }

float mf_alpha(float alpha) { return clamp(alpha, MF_ALPHA_MIN, 1.0); }

// Real index of the medium on the side of a direction with this z.
float mf_medium(vec2 eta, float z) { return z > 0.0 ? 1.0 : eta.x; }

// Relative index η_t/η_i for incidence from the side of a direction with this z.
vec2 mf_rel_eta(vec2 eta, float z) { return z > 0.0 ? eta : c_div(vec2(1.0, 0.0), eta); }

bool mf_pair_valid(GpuMaterial m, vec3 wo, vec3 wi) {
    if (wo.z == 0.0 || wi.z == 0.0) return false;
    return mf_is_dielectric(m) || (wo.z > 0.0 && wi.z > 0.0);
}

// ---- Beckmann D and Smith G ------------------------------------------------------------------

// D(h) for a unit h with h.z > 0 (0 otherwise, and beyond tan²θ_h/α² = 80).
float mf_d(float alpha, vec3 h) {
    float c2 = h.z * h.z, s2 = dot(h.xy, h.xy), a2 = alpha * alpha;
    if (!(h.z > 0.0) || !(s2 < 80.0 * a2 * c2)) return 0.0;
    return exp(-s2 / (a2 * c2)) / (PI * a2 * c2 * c2);
}

// Smith Λ(ω) of the Beckmann distribution (exact form; 0 for a = |cot θ|/α ≥ 6, where
// Λ < 1e-17, and at normal incidence).
float mf_lambda(float alpha, vec3 w) {
    float s = length(w.xy), c = abs(w.z);
    if (!(c < 6.0 * alpha * s)) return 0.0;
    float a = max(c / (alpha * s), 1e-20);
    return max(0.5 * (exp(-a * a) * MF_INV_SQRT_PI / a - mf_erfc(a)), 0.0);
}

float mf_g1(float alpha, vec3 w) { return 1.0 / (1.0 + mf_lambda(alpha, w)); }

// ---- lobe ------------------------------------------------------------------------------------

// The lobe's scalar factor without Fresnel (sr⁻¹; f = factor · M(cos_m, eta_m)), the facet
// incidence cosine |ω_i·h| and the relative index there (incidence from ω_i's side).
float mf_lobe_factor(GpuMaterial m, float alpha, vec2 eta, vec3 wo, vec3 wi,
                     out float cos_m, out vec2 eta_m, out bool trans) {
    cos_m = 1.0;
    eta_m = vec2(1.0, 0.0);
    trans = false;
    if (!mf_pair_valid(m, wo, wi)) return 0.0;
    float a = mf_alpha(alpha);
    trans = wo.z * wi.z < 0.0;
    float eo = mf_medium(eta, wo.z), ei = mf_medium(eta, wi.z);
    vec3 h = trans ? -(ei * wi + eo * wo) : wi + wo;
    float hl = length(h);
    if (!(hl > 1e-6)) return 0.0;
    h = h.z < 0.0 ? -h / hl : h / hl;
    float co = dot(wo, h), ci = dot(wi, h);
    // χ⁺ of both G1: each direction sees the facet from its own side of the mean surface
    if (!(co * wo.z > 0.0) || !(ci * wi.z > 0.0)) return 0.0;
    float dg = mf_d(a, h) * mf_g1(a, wo) * mf_g1(a, wi);
    float f = trans ? abs(ci * co) / abs(wi.z * wo.z) * (ei * ei) * dg / (hl * hl)
                    : dg / (4.0 * abs(wi.z * wo.z));
    cos_m = min(abs(ci), 1.0);
    eta_m = mf_rel_eta(eta, wi.z);
    return f < 3.0e38 ? f : 0.0;
}

// The lobe (sr⁻¹, no cosine) as scale × one Fresnel Mueller matrix at the microfacet normal, in
// the (d_in = −ω_i, d_out = ω_o) frames; the zero lobe for an invalid pair.
FresnelLobe mf_lobe(GpuMaterial m, float alpha, vec2 eta, vec3 wo, vec3 wi) {
    float c;
    vec2 e;
    bool trans;
    float f = mf_lobe_factor(m, alpha, eta, wo, wi, c, e, trans);
    if (!(f > 0.0)) return fresnel_lobe_zero();
#ifdef MF_WHITE_FURNACE
    if (!mf_is_dielectric(m)) return fresnel_lobe(FRESNEL_LOBE_DEPOLARIZE, f, 1.0, 1.0, e);
    float fr = fresnel_reflectance(c, e);
    return fresnel_lobe(FRESNEL_LOBE_DEPOLARIZE, f * (trans ? 1.0 - fr : fr), 1.0, 1.0, e);
#else
    return fresnel_lobe(trans ? FRESNEL_LOBE_TRANSMIT : FRESNEL_LOBE_REFLECT, f, c, 0.0, e);
#endif
}

// f₀₀ (sr⁻¹, no cosine).
float mf_eval(GpuMaterial m, float alpha, vec2 eta, vec3 wo, vec3 wi) {
    float c;
    vec2 e;
    bool trans;
    float f = mf_lobe_factor(m, alpha, eta, wo, wi, c, e, trans);
    if (!(f > 0.0)) return 0.0;
#ifdef MF_WHITE_FURNACE
    if (!mf_is_dielectric(m)) return f;
    float fr = fresnel_reflectance(c, e);
    return f * (trans ? 1.0 - fr : fr);
#else
    if (!trans) return f * fresnel_reflectance(c, e);
    return f * fresnel_transmission_mueller(c, e)[0][0];
#endif
}

// ---- sampling ----------------------------------------------------------------------------------

// Solid-angle pdf of mf_sample drawing ω_i for known ω_o (lobe choice included).
float mf_pdf(GpuMaterial m, float alpha, vec2 eta, vec3 wo, vec3 wi) {
    if (!mf_pair_valid(m, wo, wi)) return 0.0;
    float a = mf_alpha(alpha);
    float sg = wo.z > 0.0 ? 1.0 : -1.0;
    vec3 o = sg * wo, i = sg * wi;  // frame flipped so that o.z > 0
    bool trans = i.z < 0.0;
    float eo = mf_medium(eta, wo.z), ei = mf_medium(eta, wi.z);
    vec3 h = trans ? -(eo * o + ei * i) : o + i;
    float hl = length(h);
    if (!(hl > 1e-6)) return 0.0;
    h = h.z < 0.0 ? -h / hl : h / hl;
    float co = dot(o, h), ci = dot(i, h);
    if (!(co > 0.0) || (trans ? !(ci < 0.0) : !(ci > 0.0))) return 0.0;
    float pv = mf_g1(a, o) * co * mf_d(a, h) / o.z;  // visible-normal density of h
    float pl = 1.0;
    if (mf_is_dielectric(m)) {
        float fr = fresnel_reflectance(co, mf_rel_eta(eta, wo.z));
        pl = trans ? 1.0 - fr : fr;
    }
    float pdf = trans ? pl * pv * (ei * ei) * abs(ci) / (hl * hl) : pl * pv / (4.0 * co);
    return pdf < 3.0e38 ? pdf : 0.0;
}

// Visible slopes of the unit Beckmann distribution (α = 1) seen from a direction with
// tan θ = tan_t, that direction in the +x half of the xz-plane: slope x by a safeguarded Newton
// solve of its CDF in erf space (Jakob 2014, Mitsuba 3's initial guess), slope y = erf⁻¹(2u − 1).
vec2 mf_visible_slopes(float tan_t, vec2 u) {
    u = clamp(u, vec2(1e-6), vec2(1.0 - 1e-6));
    float cot = tan_t > 1e-7 ? 1.0 / tan_t : 1e7;
    float hi = mf_erf(cot), lo = -1.0;
    float k = MF_INV_SQRT_PI * tan_t;
    float target = u.x * (1.0 + hi + k * exp(-cot * cot));
    float x = clamp(hi - (hi + 1.0) * mf_erf(sqrt(-log(u.x))), lo, hi);
    for (int n = 0; n < 16; n++) {
        float s = mf_erfinv(x);
        float v = 1.0 + x + k * exp(-s * s) - target;  // CDF(x) − target, increasing in x
        if (v == 0.0) break;
        if (v > 0.0) hi = x; else lo = x;
        float xn = x - v / (1.0 - s * tan_t);
        // bisection when Newton leaves the bracket (also for NaN); a step below f32 resolution
        // gives xn = x, inside the closed bracket, and ends the loop
        if (!(xn >= lo && xn <= hi)) xn = 0.5 * (lo + hi);
        bool done = abs(xn - x) < 1e-7;
        x = xn;
        if (done) break;
    }
    return vec2(mf_erfinv(clamp(x, -1.0 + 6e-8, 1.0 - 6e-8)), mf_erfinv(2.0 * u.y - 1.0));
}

// Backward sample for known ω_o: u.yz pick the visible normal, u.x the dielectric's R/T (by
// F at the facet). pdf = mf_pdf(ω_o, ω_i). lobe: 0 R, 1 T. false: no sample (ω_o in the
// tangent plane or on a conductor's inside, or ω_i below its hemisphere).
bool mf_sample(GpuMaterial m, float alpha, vec2 eta, vec3 wo, vec3 u,
               out vec3 wi, out float pdf, out uint lobe) {
    wi = vec3(0.0, 0.0, 1.0);
    pdf = 0.0;
    lobe = MF_LOBE_R;
    bool diel = mf_is_dielectric(m);
    if (wo.z == 0.0 || (!diel && wo.z < 0.0)) return false;
    float a = mf_alpha(alpha);
    float sg = wo.z > 0.0 ? 1.0 : -1.0;
    vec3 o = sg * wo;
    float so = length(o.xy);
    float tan_t = a * so < 1e7 * o.z ? a * so / o.z : 1e7;
    vec2 sl = mf_visible_slopes(tan_t, u.yz);
    vec2 d = so > 0.0 ? o.xy / so : vec2(1.0, 0.0);
    vec3 h = normalize(vec3(-a * (d.x * sl.x - d.y * sl.y), -a * (d.y * sl.x + d.x * sl.y), 1.0));
    float co = dot(o, h);
    if (!(co > 0.0)) return false;
    vec3 i;
    if (diel && u.x >= fresnel_reflectance(co, mf_rel_eta(eta, wo.z))) {
        lobe = MF_LOBE_T;
        float r = mf_medium(eta, wo.z) / mf_medium(eta, -wo.z);  // η_o/η_i
        float ct2 = 1.0 - r * r * (1.0 - co * co);
        if (!(ct2 > 0.0)) return false;
        i = normalize(-r * o + (r * co - sqrt(ct2)) * h);
        if (!(i.z < 0.0)) return false;
    } else {
        i = 2.0 * co * h - o;
        if (!(i.z > 0.0)) return false;
    }
    wi = sg * i;
    pdf = mf_pdf(m, a, eta, wo, wi);
    return pdf > 0.0;
}
#endif
