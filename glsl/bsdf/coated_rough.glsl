// Coated rough base (docs/PHYSICS.md §6.5 "Coated rough base", §6.4): a thin film or stack over a
// Harvey–Shack rough conductor, the tarnished-metal look. Local frame, z = the normal on the side
// of ω_o (two-sided, like the rough conductor); reflection only, ω_o.z > 0 and ω_i.z > 0.
//
// MODEL [A/D] (docs/materials.md "Coated rough base"). Medium f = the layer just above the base (index n_f,
// the last layer of non-zero thickness), the film's top interfaces smooth and parallel.
// * Specular (delta) lobe: the coherent transfer matrix of the stack over the base, with the
//   base's interface amplitudes times the Debye–Waller factor √α_f, α_f = exp(−(2 k_v σ_h q_f)²),
//   q_f = n_f cos θ_f (film_amplitudes_ext, rough_base): the coherent reflection of a rough
//   interface seen from medium f. All interferences of the film are in it.
// * Scatter lobe: the §6.4 V4 lobe of the base seen from medium f, k = n_f k_v, at the refracted
//   directions ω_f (n_f ω_f,xy = ω_xy; ζ = n_f k_v(ω_i,f + ω_o,f)_xy = k_v(ω_i + ω_o)_xy is the
//   exterior ζ, the tangential wavevector is conserved by the smooth top), Fresnel at the half
//   vector with η_base/n_f, times g(θ_i) g(θ_o):
//       f_s = g(θ_i) g(θ_o) τ_f(μ_i,f) τ_f(μ_o,f) k_v² p(ζ) M_R(ω_i,f·m, η_base/n_f)
//   [D: the radiance law across the top, L/n² invariant, cancels the k² = n_f² k_v² of the
//   inner lobe against the 1/n_f² of the exit], where g = min(P_down, 1) and
//   P_down(θ) = ½(T_s + T_p) of film_amplitudes_ext: the coherent power flux that reaches the
//   base from the outside (the film's standing wave, so the scattered light is coloured by the
//   film too). By reciprocity the same factor couples a wave scattered up from the base to the
//   outside; it is clamped at 1 there [A], which makes f_s reciprocal (symmetric in i ↔ o) and
//   bounds the albedo: the power the base scatters, (1 − α_f) R P_down, is at most what the
//   specular part leaves, 1 − R_spec, for a lossless film (flux balance of the standing wave),
//   and each scattered direction leaves with a factor g ≤ 1. Scatter into directions beyond the
//   film's critical angle, and light scattered a second time, are dropped [A] (energy lost).
//   τ_f is the §6.4 table at k = n_f k_v (table block 1). Polarization: the film factors are
//   scalar (s/p averaged) [A]; the Mueller matrix is the base's at the half vector.
// * Sampling (backward, ω_o known): specular with pmf clamp(max(1 − ξ_f, R̄_spec), 0.05, 0.95),
//   ξ_f = §6.4 ξ in medium f (hs_xi at k = n_f k_v and cos θ_o,f), R̄_spec at the packed
//   thickness (coated_xi: independent of the position), else
//   the base's scatter sampler on the exterior disk of ω_o (its ζ is the same), pdf ξ_f × the
//   base's lobe pdf; pc-sampling widens that draw by the global bound (hs_sample_pc's form).
// * Ray-optics (classical): the incoherent stack (film_incoherent_powers_ext, to_base) gives a
//   delta top reflection R_top and the power T(θ) reaching the base, where the Beckmann lobe of
//   the base (microfacet.glsl, η_base/n_f) takes over at the refracted directions:
//       f = T(θ_i) T(θ_o) f_Beckmann(ω_i,f, ω_o,f)/n_f²;  delta pmf clamp(R̄_top, 0.05, 0.95)
//   at the packed thickness (position-independent); the lobe is sampled in medium f and mapped
//   out (pdf × cos θ/(n_f² cos θ_f); directions that cannot leave fail).
// * A material whose layers all have zero thickness is the bare base (bsdf.glsl maps it onto
//   MATERIAL_ROUGH_CONDUCTOR: bit-identical to a rough_conductor). Thickness noise scales every
//   layer by s(p) ≥ 1e-6 (the film never vanishes at a hit, so medium f stays the same).
//
// PACKING (src/render/gpu_scene.rs): m.table_offset = the Harvey–Shack tables of the surface built
// as a dielectric of interior index n_f(λ) (4 blocks: block 0 τ for k_v, block 1 τ for n_f k_v);
// then 2 floats: the spectrum indices (u32 bits) of n_f and κ_f (FILM_NO_SPECTRUM: no film); then
// the packed stack with the base as substrate (bsdf/thin_film.glsl), then its thickness noise
// if MATERIAL_FILM_THICKNESS_NOISE. m.ior_* = the base conductor; m.surface, m.classical as for
// the rough conductor.
#ifndef GLINT_COATED_ROUGH_GLSL
#define GLINT_COATED_ROUGH_GLSL
#include "bsdf/harvey_shack.glsl"
#include "bsdf/microfacet.glsl"
#include "bsdf/thin_film_bsdf.glsl"

#define COATED_MIN_SCALE 1e-6

uint coated_header(GpuMaterial m) { return m.table_offset + 4u * HS_SECTION_LEN; }
uint coated_stack(GpuMaterial m) { return coated_header(m) + 2u; }

// No layer of non-zero thickness: the bare rough conductor.
bool coated_bare(GpuMaterial m) { return floatBitsToUint(spectra[coated_header(m)]) == FILM_NO_SPECTRUM; }

struct Coated {
    GpuMaterial base;   // the bare rough conductor (HS block 0: τ at k_v)
    GpuMaterial inner;  // the surface seen from medium f (a rough "dielectric": block 1, τ at n_f k_v)
    uint stack;
    float nf;           // Re n_f at λ
    float d_scale;      // thickness scale at the hit (≥ COATED_MIN_SCALE)
};

Coated coated_at(GpuMaterial m, float lambda_nm, float d_scale) {
    Coated c;
    c.base = m;
    c.base.kind = MATERIAL_ROUGH_CONDUCTOR;
    c.inner = m;
    c.inner.kind = MATERIAL_ROUGH_DIELECTRIC;
    c.stack = coated_stack(m);
    c.nf = spectrum_eval(floatBitsToUint(spectra[coated_header(m)]), lambda_nm);
    c.d_scale = max(d_scale, COATED_MIN_SCALE);
    return c;
}

// The thickness scale of the material at the world point p.
float coated_scale_at(GpuMaterial m, vec3 p) { return film_thickness_scale(m, coated_stack(m), p); }

// A direction of the exterior refracted into medium f, mirrored to z < 0 (the "interior" side of
// the inner material, which is where harvey_shack.glsl puts k = n_f k_v and the τ_f table).
vec3 coated_inner_dir(vec3 w, float nf) { return vec3(w.xy / nf, -refracted_cos(w.z, nf)); }

// The scatter probability ξ at the known direction; the specular pmf is 1 − ξ =
// clamp(max(1 − ξ_f, R̄_spec), 0.05, 0.95): ξ_f is the §6.4 ξ in medium f, and R̄_spec the
// specular reflectance at the packed thickness, which the film's top keeps large even where the
// rough base has no specular fraction left (1 − ξ_f alone gave weights R̄_spec/(1 − ξ_f) of
// several hundred). Independent of the position, so bsdf_pdf needs no hit point.
float coated_xi(Coated c, float lambda_nm, vec3 wo) {
    float xi_f = hs_xi(c.inner, hs_kv(lambda_nm), vec2(c.nf, 0.0), coated_inner_dir(wo, c.nf), HS_LOBE_R);
    FilmAmplitudes a = film_amplitudes_ext(c.stack, lambda_nm, wo.z, 1.0, false, 1.0, true, c.base.surface.x);
    float r = 0.5 * (c_abs2(a.rs) + c_abs2(a.rp));
    return 1.0 - clamp(max(1.0 - xi_f, r), 0.05, 0.95);
}

// The film over the rough base at incidence cosine cos_i: specular amplitudes and the flux
// reaching the base (film_amplitudes_ext).
FilmAmplitudes coated_amplitudes(Coated c, float lambda_nm, float cos_i) {
    return film_amplitudes_ext(c.stack, lambda_nm, cos_i, 1.0, false, c.d_scale, true, c.base.surface.x);
}

// g(θ) = min(P_down, 1).
float coated_g(Coated c, float lambda_nm, float cos_i) {
    FilmAmplitudes a = coated_amplitudes(c, lambda_nm, cos_i);
    return min(0.5 * (a.Ts + a.Tp), 1.0);
}

// Delta lobe Mueller matrix (ω_i the mirror of ω_o), §1.4 frames.
mat4 coated_specular_mueller(Coated c, float lambda_nm, vec3 wo) {
    return film_reflection_mueller(coated_amplitudes(c, lambda_nm, wo.z));
}

// Scatter lobe as scale × Fresnel at the half vector in medium f (sr⁻¹, no cosine); eta = the
// base's complex index relative to the exterior; sigma = the bundle covariance Σ (µm⁻², the
// exterior ζ basis = the local xy basis; 0: coherent).
FresnelLobe coated_scatter_lobe(Coated c, float lambda_nm, vec2 eta, vec3 wo, vec3 wi, vec3 sigma) {
    if (!(wo.z > 0.0) || !(wi.z > 0.0)) return fresnel_lobe_zero();
    vec3 wo_f = coated_inner_dir(wo, c.nf), wi_f = coated_inner_dir(wi, c.nf);
    float cos_m;
    vec2 e;
    bool trans;
    float fl = hs_lobe_factor(c.inner, lambda_nm, vec2(c.nf, 0.0), wo_f, wi_f, sigma, cos_m, e, trans);
    if (!(fl > 0.0)) return fresnel_lobe_zero();
    // fl = τ_f τ_f k² p with k = n_f k_v: the exit's 1/n_f² (radiance law) leaves k_v² p.
    float g = coated_g(c, lambda_nm, wi.z) * coated_g(c, lambda_nm, wo.z);
    return fresnel_lobe(FRESNEL_LOBE_REFLECT, g * fl / (c.nf * c.nf), cos_m, 0.0, eta / c.nf);
}

float coated_scatter_eval(Coated c, float lambda_nm, vec2 eta, vec3 wo, vec3 wi, vec3 sigma) {
    FresnelLobe l = coated_scatter_lobe(c, lambda_nm, eta, wo, wi, sigma);
    return l.kind == FRESNEL_LOBE_ZERO ? 0.0 : l.scale * fresnel_reflectance(l.cos_i, l.eta);
}

// Solid-angle pdf of the scatter draw at ω_i (ξ_f included): coherent (sigma_iso < 0) or the
// pc-sampling draw under the isotropic bound sigma_iso (µm⁻² per axis).
float coated_scatter_pdf(Coated c, float lambda_nm, vec2 eta, vec3 wo, vec3 wi, float sigma_iso) {
    if (!(wo.z > 0.0) || !(wi.z > 0.0)) return 0.0;
    float lp = sigma_iso < 0.0 ? hs_lobe_pdf(c.base, lambda_nm, eta, wo, wi)
                               : hs_lobe_pdf_pc(c.base, lambda_nm, eta, wo, wi, sigma_iso);
    return coated_xi(c, lambda_nm, wo) * lp;
}

// Backward sample for known ω_o (u.x: specular vs scatter, then the draw as hs_sample_branches).
bool coated_sample(Coated c, float lambda_nm, vec2 eta, vec3 wo, vec4 u, float sigma_iso,
                   out vec3 wi, out float pdf, out bool is_specular) {
    wi = vec3(0.0, 0.0, 1.0);
    pdf = 0.0;
    is_specular = false;
    if (!(wo.z > 0.0)) return false;
    float xi = coated_xi(c, lambda_nm, wo);
    float ux = u.x;
    if (ux >= xi) {
        is_specular = true;
        wi = vec3(-wo.xy, wo.z);
        pdf = 1.0 - xi;
        return pdf > 0.0;
    }
    ux = min(ux / xi, 0.99999994);
    if (sigma_iso < 0.0) {
        if (!hs_sample_lobe(c.base, lambda_nm, eta, wo, HS_LOBE_R, u.yz, wi)) return false;
    } else {
        float rho = hs_psd_radius_at(c.base, hs_log1p(-min(u.y, 0.99999994)));
        float rg = sqrt(-2.0 * sigma_iso * hs_log1p(-u.z));
        float ph = TWO_PI * ux, pg = TWO_PI * u.w;
        vec2 zeta = rho * vec2(cos(ph), sin(ph)) + rg * vec2(cos(pg), sin(pg));
        if (!hs_direction_from_zeta(zeta, hs_kv(lambda_nm), 1.0, 1.0, 1.0, wo, wi)) return false;
    }
    pdf = coated_scatter_pdf(c, lambda_nm, eta, wo, wi, sigma_iso);
    return pdf > 0.0;
}

// ---- ray-optics (classical) counterpart --------------------------------------------------------

// (R_s, R_p, T_s, T_p): the layers' own reflection and the power reaching the base.
vec4 coated_classical_powers(Coated c, float lambda_nm, float cos_i, float d_scale) {
    return film_incoherent_powers_ext(c.stack, lambda_nm, cos_i, 1.0, false, d_scale, true);
}

// Delta (top reflection) pmf at known ω_o, at the packed thickness.
float coated_classical_delta_pmf(Coated c, float lambda_nm, vec3 wo) {
    vec4 P = coated_classical_powers(c, lambda_nm, wo.z, 1.0);
    return clamp(0.5 * (P.x + P.y), 0.05, 0.95);
}

mat4 coated_classical_delta_mueller(Coated c, float lambda_nm, vec3 wo) {
    vec4 P = coated_classical_powers(c, lambda_nm, wo.z, c.d_scale);
    return film_power_mueller(P.x, P.y);
}

// A direction of the exterior refracted into medium f (z > 0, for the conductor microfacet code).
vec3 coated_refracted(vec3 w, float nf) { return vec3(w.xy / nf, refracted_cos(w.z, nf)); }

FresnelLobe coated_classical_lobe(Coated c, float lambda_nm, vec2 eta, vec3 wo, vec3 wi) {
    if (!(wo.z > 0.0) || !(wi.z > 0.0)) return fresnel_lobe_zero();
    FresnelLobe l = mf_lobe(c.base, c.base.classical.x, eta / c.nf, coated_refracted(wo, c.nf), coated_refracted(wi, c.nf));
    if (l.kind == FRESNEL_LOBE_ZERO) return l;
    float t = 0.5 * dot(coated_classical_powers(c, lambda_nm, wi.z, c.d_scale).zw, vec2(1.0)) *
              0.5 * dot(coated_classical_powers(c, lambda_nm, wo.z, c.d_scale).zw, vec2(1.0));
    l.scale *= t / (c.nf * c.nf);
    return l;
}

float coated_classical_eval(Coated c, float lambda_nm, vec2 eta, vec3 wo, vec3 wi) {
    FresnelLobe l = coated_classical_lobe(c, lambda_nm, eta, wo, wi);
    return l.kind == FRESNEL_LOBE_ZERO ? 0.0 : l.scale * fresnel_reflectance(l.cos_i, l.eta);
}

// Solid-angle pdf of the classical lobe draw (delta pmf included): the microfacet pdf in medium f
// times dω_f/dω = cos θ/(n_f² cos θ_f).
float coated_classical_pdf(Coated c, float lambda_nm, vec2 eta, vec3 wo, vec3 wi) {
    if (!(wo.z > 0.0) || !(wi.z > 0.0)) return 0.0;
    vec3 wi_f = coated_refracted(wi, c.nf);
    if (!(wi_f.z > 0.0)) return 0.0;
    float p = mf_pdf(c.base, c.base.classical.x, eta / c.nf, coated_refracted(wo, c.nf), wi_f);
    return (1.0 - coated_classical_delta_pmf(c, lambda_nm, wo)) * p * wi.z / (c.nf * c.nf * wi_f.z);
}

bool coated_classical_sample(Coated c, float lambda_nm, vec2 eta, vec3 wo, vec3 u,
                             out vec3 wi, out float pdf, out bool is_delta) {
    wi = vec3(0.0, 0.0, 1.0);
    pdf = 0.0;
    is_delta = false;
    if (!(wo.z > 0.0)) return false;
    float pd = coated_classical_delta_pmf(c, lambda_nm, wo);
    if (u.x < pd) {
        is_delta = true;
        wi = vec3(-wo.xy, wo.z);
        pdf = pd;
        return true;
    }
    vec3 wi_f;
    float pf;
    uint lobe;
    if (!mf_sample(c.base, c.base.classical.x, eta / c.nf, coated_refracted(wo, c.nf), u, wi_f, pf, lobe)) return false;
    vec2 xy = c.nf * wi_f.xy;
    float r2 = dot(xy, xy);
    if (!(r2 < 1.0)) return false;  // cannot leave the film (total internal reflection)
    wi = vec3(xy, sqrt(1.0 - r2));
    pdf = coated_classical_pdf(c, lambda_nm, eta, wo, wi);
    return pdf > 0.0;
}
#endif
