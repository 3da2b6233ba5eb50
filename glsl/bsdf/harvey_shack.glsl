// Harvey–Shack rough conductor / rough dielectric with an ABC or Gaussian surface PSD
// (docs/PHYSICS.md §6.4, recommended reciprocal form V4), coherent, one vacuum wavelength λ (nm).
//
// FRAME. Local shading frame, z = outward normal; the exterior has η = 1 and `eta` is the
// interior index relative to it (complex (n, κ) for a conductor, real for a dielectric).
// ω_o and ω_i both point away from the surface (§1.3): ω_i toward the light, ω_o toward the
// camera. A direction with z > 0 lies in the exterior, z < 0 in the interior; z = 0 is rejected
// (every function returns 0 / false there). Same side → reflection lobe (R), opposite sides →
// transmission lobe (T, rough dielectric only). A conductor only has exterior reflection: any
// direction with z < 0 gives 0 (§6.8: the caller flips the frame for two-sided conductors).
//
// MATERIAL. GpuMaterial m: m.surface = (σ_h µm, PSD family PSD_ABC/PSD_GAUSSIAN as float,
// T µm² (ABC) or ℓ µm (Gaussian), C (ABC)); m.kind = MATERIAL_ROUGH_CONDUCTOR or
// MATERIAL_ROUGH_DIELECTRIC; m.table_offset = start in spectra[] of the table of
// src/bsdf_tables/harvey_shack.rs:
//   blocks of 41 × 64 floats, value (l, j) at l·64 + j, λ_l = 380 + 10 l nm, μ_j = 1 − 0.996 j/63
//   (μ = |cos θ|), bilinear interpolation, clamped outside;
//   block 0: τ(μ) for exterior reflection (k = k_v)          [always]
//   block 1: τ(μ) for interior reflection (k = n k_v)        [dielectric]
//   block 2: N_T(μ_i) for light incident from the exterior   [dielectric]
//   block 3: N_T(μ_i) for light incident from the interior   [dielectric]
//
// LOBES (k = η_med k_v, k_v = 2π/λ_µm, ζ in rad/µm, p = unit-mass PSD density):
//   R:  f = α M_R(cos θ) δ²(…) + τ(μ_i) τ(μ_o) k² p(k(ω_i,xy + ω_o,xy)) · M_R(ω_i·m),  m ∝ ω_i + ω_o
//   T:  f = α_T M_T δ²(…) + (1 − α_T(ω_i)) k_v² η_o² p(ζ)/N_T(ω_i) · M_T(m),
//       ζ = k_v(η_i ω_i,xy + η_o ω_o,xy), m ∝ −(η_i ω_i + η_o ω_o) (zero where m does not refract
//       ω_i into ω_o); M_T includes (η_t/η_i)² (fresnel_transmission_mueller).
// SAMPLING (backward: ω_o known, ω_i sampled; every pdf belongs to ω_o):
//   lobe choice (dielectric): p_T = max(1 − F(θ_o), 0.05), p_R = 1 − p_T (conductor: p_R = 1);
//   then specular with pmf 1 − ξ, ξ_R = max(1 − α(θ_o), min(½, 1 − α(0°))),
//   ξ_T = max(1 − α_T(θ_o), min(½, 1 − α_T(0°))) (ξ_T = 1 beyond the critical angle, where
//   1 − α_T uses cos θ_t := 0 — see hs_alpha_t_exponent; σ_h = 0: ξ = 0);
//   else the radial-CDF + arc construction on the disk of ω_o (centre k_v η_o ω_o,xy, radius k_v η_i).
//
// PARTIAL COHERENCE (§6.4 "Partially-coherent form", §5.5 Σ_surf): the *_pc functions take the
// covariance Σ = (Σxx, Σxy, Σyy) µm⁻² of the bundle's tangential wavevector in the same local
// (x, y) basis as ζ and replace p by p ⋆ N(0, Σ) (α, τ, N_T unchanged); Σ = 0 gives exactly the
// coherent values. hs_sample_pc / hs_scatter_pdf_pc are the pc-sampling mode: ζ = ζ_p + ζ_g with
// ζ_p from the full (untruncated) PSD and ζ_g ~ N(0, σ_iso I), a global isotropic bound.
//
// Define HS_WHITE_FURNACE before including to replace every Fresnel Mueller matrix (M_R, M_T) by
// the identity (white-furnace tests); the sampling pmfs are unchanged.
//
// MATRIX LAYOUT: column-major GLSL, math element (r, c) = M[c][r] (see polar/fresnel.glsl).
#ifndef GLINT_HARVEY_SHACK_GLSL
#define GLINT_HARVEY_SHACK_GLSL
#include "common/math.glsl"
#include "polar/fresnel.glsl"

// The table layout (HS_MU_COUNT, HS_LAMBDA_COUNT, HS_SECTION_*, HS_MU_MIN): src/layout.rs.
#define HS_LOBE_R 0u
#define HS_LOBE_T 1u

// ---- small numerics --------------------------------------------------------------------------

// log(1 + x), x > −1, without cancellation for small |x|.
float hs_log1p(float x) {
    if (abs(x) < 0.05) return x * (1.0 - x * (0.5 - x * (1.0 / 3.0 - x * (0.25 - x * 0.2))));
    return log(1.0 + x);
}

// exp(y) − 1 without cancellation for small |y|; y is clamped to ≤ 80 (finite in f32).
float hs_expm1(float y) {
    y = min(y, 80.0);
    if (abs(y) < 0.05) return y * (1.0 + y * 0.5 * (1.0 + y * (1.0 / 3.0) * (1.0 + y * 0.25 * (1.0 + y * 0.2))));
    return exp(y) - 1.0;
}

float hs_kv(float lambda_nm) { return TWO_PI / (lambda_nm * 1e-3); }

bool hs_is_dielectric(GpuMaterial m) { return m.kind == MATERIAL_ROUGH_DIELECTRIC; }

// Real index of the medium on the side of a direction with this z.
float hs_medium(vec2 eta, float z) { return z > 0.0 ? 1.0 : eta.x; }

// Relative index η_t/η_i for incidence from the side of a direction with this z.
vec2 hs_rel_eta(vec2 eta, float z) { return z > 0.0 ? eta : c_div(vec2(1.0, 0.0), eta); }

// ---- PSD (§6.4 table) ------------------------------------------------------------------------

bool hs_psd_gaussian(GpuMaterial m) { return m.surface.y > 0.5; }

// p(ζ) at ρ² = |ζ|², rad⁻² µm².
float hs_psd_density(GpuMaterial m, float rho2) {
    if (hs_psd_gaussian(m)) {
        float l2 = m.surface.z * m.surface.z;
        return l2 * (0.25 * INV_PI) * exp(-0.25 * l2 * rho2);
    }
    float t = m.surface.z, c = m.surface.w;
    return (c - 1.0) * t * (0.5 * INV_PI) * exp(-0.5 * (c + 1.0) * hs_log1p(t * rho2));
}

// Radial CDF P(ρ) and survival 1 − P(ρ).
float hs_psd_cdf(GpuMaterial m, float rho) {
    if (hs_psd_gaussian(m)) return -hs_expm1(-0.25 * m.surface.z * m.surface.z * rho * rho);
    return -hs_expm1(-0.5 * (m.surface.w - 1.0) * hs_log1p(m.surface.z * rho * rho));
}

float hs_psd_survival(GpuMaterial m, float rho) {
    if (hs_psd_gaussian(m)) return exp(-0.25 * m.surface.z * m.surface.z * rho * rho);
    return exp(-0.5 * (m.surface.w - 1.0) * hs_log1p(m.surface.z * rho * rho));
}

// PSD mass of the annulus lo ≤ ρ ≤ hi (M_tr of the sampler).
float hs_psd_mass(GpuMaterial m, float lo, float hi) {
    if (lo <= 0.0) return hs_psd_cdf(m, hi);
    return max(hs_psd_survival(m, lo) - hs_psd_survival(m, hi), 0.0);
}

// Radius at which the survival 1 − P(ρ) equals exp(lg), lg ≤ 0.
float hs_psd_radius_at(GpuMaterial m, float lg) {
    bool gauss = hs_psd_gaussian(m);
    float a = gauss ? 0.25 * m.surface.z * m.surface.z : m.surface.z;  // ℓ²/4 or T
    float e = gauss ? 1.0 : 2.0 / (m.surface.w - 1.0);
    // Gaussian: ρ² = −4 ln S / ℓ²;  ABC: ρ² = (S^{−2/(C−1)} − 1)/T.
    float r2 = gauss ? -lg / a : hs_expm1(-e * lg) / a;
    return sqrt(max(r2, 0.0));
}

// Radius with the PSD's radial distribution restricted to [lo, hi], u ∈ [0, 1).
float hs_psd_radius(GpuMaterial m, float lo, float hi, float u) {
    float lg;  // log of the survival value 1 − P(ρ) to invert (≤ 0)
    if (lo <= 0.0) {
        float q = min(u * hs_psd_cdf(m, hi), 0.99999994);
        lg = hs_log1p(-q);
    } else {
        lg = log(max(mix(hs_psd_survival(m, lo), hs_psd_survival(m, hi), u), 1e-38));
    }
    return hs_psd_radius_at(m, lg);
}

// Half-angle of the arc |ζ| = ρ inside the disk |ζ − c| ≤ ρ_r, |c| = ρ_c (π if the arc is a
// full circle, 0 if empty).
float hs_phi_max(float rho, float rho_c, float rho_r) {
    if (rho_c <= 0.0) return rho <= rho_r ? PI : 0.0;
    if (rho <= 0.0) return rho_c <= rho_r ? PI : 0.0;
    float c = ((rho - rho_r) * (rho + rho_r) + rho_c * rho_c) / (2.0 * rho * rho_c);
    return acos(clamp(c, -1.0, 1.0));
}

// ---- partially-coherent PSD (§6.4 "Partially-coherent form") ---------------------------------

// ln Γ(x), x > 0: Stirling's series at x + 6 and the recurrence (error ~1e-6 absolute in f32).
float hs_lgamma(float x) {
    float p = 1.0;
    for (int i = 0; i < 6; i++) {
        p *= x;
        x += 1.0;
    }
    float r = 1.0 / x, r2 = r * r;
    return (x - 0.5) * log(x) - x + 0.91893853320467274 +
           r * (1.0 / 12.0 - r2 * (1.0 / 360.0 - r2 * (1.0 / 1260.0))) - log(p);
}

// N(z; 0, b I + Σ) for b > 0 and a symmetric positive semi-definite Σ = (Σxx, Σxy, Σyy). The
// determinant and the quadratic form are written as sums of non-negative terms, so a
// near-singular Σ loses no precision; 0 where the determinant overflows.
float hs_normal2(vec2 z, float b, vec3 s) {
    float det = b * (b + s.x + s.z) + max(s.x * s.z - s.y * s.y, 0.0);
    float q = b * dot(z, z) + max(s.z * z.x * z.x - 2.0 * s.y * z.x * z.y + s.x * z.y * z.y, 0.0);
    if (!(det < 1e37)) return 0.0;
    return exp(-0.5 * q / det) / (TWO_PI * sqrt(det));
}

// (p ⋆ N(0, Σ))(ζ), rad⁻² µm², Σ = sigma = (Σxx, Σxy, Σyy) µm⁻²; exactly hs_psd_density at Σ = 0.
//   Gaussian: N(ζ; 0, (2/ℓ²) I + Σ).
//   ABC: p is a 2D Student-t (ν = C − 1), p = ∫ Gamma(t; ν/2, 1) N(0, I/(2Tt)) dt, so
//   p ⋆ N(0, Σ) = ∫ Gamma(t; ν/2, 1) N(0, I/(2Tt) + Σ) dt: trapezoid rule in u = ln t with 64
//   nodes on [min(−16, c − 16), max(4, c + 4)], c = ln(ν/2) (≤ 2e-7 relative for 1.2 ≤ C ≤ 9,
//   rough_surface_hs.py §4; the Gamma narrows with C: ~1e-5 at C = 20, ~5e-3 at C = 50).
float hs_psd_density_pc(GpuMaterial m, vec2 zeta, vec3 sigma) {
    float rho2 = dot(zeta, zeta);
    if (sigma.x == 0.0 && sigma.y == 0.0 && sigma.z == 0.0) return hs_psd_density(m, rho2);
    if (hs_psd_gaussian(m)) return hs_normal2(zeta, 2.0 / (m.surface.z * m.surface.z), sigma);
    // A bundle spread below 1e-7 of the PSD's own scale (1/T) changes p by less than f32
    // resolution: skip the 64-node mixture (most area-light bundles, a = 10 mm² at metres).
    if ((sigma.x + sigma.z) * m.surface.z < 1e-7) return hs_psd_density(m, rho2);
    float a = 0.5 * (m.surface.w - 1.0), b0 = 0.5 / m.surface.z;
    float c = log(a);
    float lo = min(-16.0, c - 16.0), h = (max(4.0, c + 4.0) - lo) * (1.0 / 63.0);
    float lg = hs_lgamma(a);
    float sum = 0.0;
    for (int j = 0; j < 64; j++) {
        float u = lo + h * float(j);
        float w = exp(a * u - exp(u) - lg) * (j == 0 || j == 63 ? 0.5 : 1.0);
        sum += w * hs_normal2(zeta, b0 * exp(-u), sigma);
    }
    return h * sum;
}

// ---- specular fractions ----------------------------------------------------------------------

// (2kσ_h μ)², clamped so that exp(−x) stays finite and positive-definite.
float hs_alpha_exponent(float sigma, float k, float mu) {
    float x = 2.0 * k * sigma * mu;
    return min(x * x, 80.0);
}

// α = exp(−(2kσ_h cos θ)²) in the EXTERIOR medium (k = k_v).
float hs_specular_fraction(GpuMaterial m, float lambda_nm, float cos_theta) {
    return exp(-hs_alpha_exponent(m.surface.x, hs_kv(lambda_nm), abs(cos_theta)));
}

// (k_v σ_h (η_i cos θ_i − η_t |cos θ_t|))² for light incident along w (clamped to 80).
// Beyond the critical angle (tir = true) there is no specular transmission; the scatter lobe
// keeps the weight 1 − α_T with cos θ_t := 0, the continuous extension of the formula (the spec
// sets α_T := 0 there, which makes the transmitted scatter independent of σ_h and lets a nearly
// smooth surface leak energy at total internal reflection; this choice tends to 0 with σ_h).
float hs_alpha_t_exponent(GpuMaterial m, float kv, vec2 eta, vec3 w, out bool tir) {
    float ei = hs_medium(eta, w.z), et = hs_medium(eta, -w.z);
    float st = ei * length(w.xy) / et;
    tir = st >= 1.0;
    float ct = tir ? 0.0 : sqrt(max(0.0, 1.0 - st * st));
    float x = kv * m.surface.x * (ei * abs(w.z) - et * ct);
    return min(x * x, 80.0);
}

// Total internal reflection of the mean surface for a direction (no refracted partner).
bool hs_tir(vec2 eta, vec3 w) { return hs_medium(eta, w.z) * length(w.xy) >= hs_medium(eta, -w.z); }

// ---- lobe selection ----------------------------------------------------------------------------

// p_R at the known direction: 1 for a conductor, 1 − max(1 − F(θ_o), 0.05) for a dielectric
// (1 under total internal reflection of a perfectly smooth surface, σ_h = 0: no T lobe at all).
float hs_prob_r(GpuMaterial m, vec2 eta, vec3 wo) {
    if (!hs_is_dielectric(m)) return 1.0;
    if (!(m.surface.x > 0.0) && hs_tir(eta, wo)) return 1.0;
    float f = fresnel_reflectance(abs(wo.z), hs_rel_eta(eta, wo.z));
    return 1.0 - max(1.0 - f, 0.05);
}

// ξ (scatter probability) of a lobe at the known direction (0 for σ_h = 0; ξ_T = 1 under total
// internal reflection, where the lobe has no specular branch).
float hs_xi(GpuMaterial m, float kv, vec2 eta, vec3 wo, uint lobe) {
    float sigma = m.surface.x;
    if (!(sigma > 0.0)) return 0.0;
    if (lobe == HS_LOBE_R) {
        float k = hs_medium(eta, wo.z) * kv;
        return max(-hs_expm1(-hs_alpha_exponent(sigma, k, abs(wo.z))),
                   min(0.5, -hs_expm1(-hs_alpha_exponent(sigma, k, 1.0))));
    }
    float x0 = kv * sigma * (hs_medium(eta, wo.z) - hs_medium(eta, -wo.z));
    float floor_t = min(0.5, -hs_expm1(-min(x0 * x0, 80.0)));
    bool tir;
    float e = hs_alpha_t_exponent(m, kv, eta, wo, tir);
    return tir ? 1.0 : max(-hs_expm1(-e), floor_t);
}

bool hs_pair_valid(GpuMaterial m, vec3 wo, vec3 wi) {
    if (wo.z == 0.0 || wi.z == 0.0) return false;
    return hs_is_dielectric(m) || (wo.z > 0.0 && wi.z > 0.0);
}

// ---- tables ------------------------------------------------------------------------------------

float hs_table(GpuMaterial m, uint section, float lambda_nm, float mu) {
    float fl = clamp((lambda_nm - 380.0) * 0.1, 0.0, 40.0);
    uint l0 = min(uint(fl), 39u);
    float tl = fl - float(l0);
    float fm = clamp((1.0 - mu) * (63.0 / (1.0 - HS_MU_MIN)), 0.0, 63.0);
    uint j0 = min(uint(fm), 62u);
    float tm = fm - float(j0);
    uint b = m.table_offset + section * HS_SECTION_LEN + l0 * HS_MU_COUNT + j0;
    float a0 = mix(spectra[b], spectra[b + 1u], tm);
    float a1 = mix(spectra[b + HS_MU_COUNT], spectra[b + HS_MU_COUNT + 1u], tm);
    return mix(a0, a1, tl);
}

// ---- scatter lobe --------------------------------------------------------------------------------

// The scatter lobe's scalar factor without Fresnel (sr⁻¹), and the facet incidence: cosine at the
// half vector (0: no valid refraction at m) and the relative index there; `trans` = T lobe.
// sigma: the bundle covariance Σ of the *_pc functions (vec3(0.0): coherent); it convolves p at
// the lobe's ζ, reflection and transmission alike.
float hs_lobe_factor(GpuMaterial m, float lambda_nm, vec2 eta, vec3 wo, vec3 wi, vec3 sigma,
                     out float cos_m, out vec2 eta_m, out bool trans) {
    cos_m = 0.0;
    eta_m = vec2(1.0, 0.0);
    trans = false;
    if (!hs_pair_valid(m, wo, wi)) return 0.0;
    float kv = hs_kv(lambda_nm);
    eta_m = hs_rel_eta(eta, wi.z);
    if (wo.z * wi.z > 0.0) {
        float k = hs_medium(eta, wo.z) * kv;
        vec2 zeta = k * (wi.xy + wo.xy);
        float p = hs_psd_density_pc(m, zeta, sigma);
        uint sec = wo.z > 0.0 ? HS_SECTION_TAU_EXTERIOR : HS_SECTION_TAU_INTERIOR;
        float tau_o = hs_table(m, sec, lambda_nm, abs(wo.z));
        float tau_i = hs_table(m, sec, lambda_nm, abs(wi.z));
        vec3 h = wi + wo;  // never 0: both directions lie on the same side
        cos_m = min(abs(dot(wi, h)) / length(h), 1.0);
        return tau_o * tau_i * k * k * p;
    }
    trans = true;
    float ei = hs_medium(eta, wi.z), eo = hs_medium(eta, wo.z);
    vec2 zeta = kv * (ei * wi.xy + eo * wo.xy);
    float p = hs_psd_density_pc(m, zeta, sigma);
    float nt = hs_table(m, wi.z > 0.0 ? HS_SECTION_NT_EXTERIOR : HS_SECTION_NT_INTERIOR, lambda_nm, abs(wi.z));
    if (!(nt > 1e-30)) return 0.0;
    bool tir;
    float one_minus_at = -hs_expm1(-hs_alpha_t_exponent(m, kv, eta, wi, tir));
    vec3 h = -(ei * wi + eo * wo);
    float hl = length(h);
    h = hl > 1e-6 ? h / hl : vec3(0.0, 0.0, wi.z > 0.0 ? 1.0 : -1.0);
    if (dot(h, wi) < 0.0) h = -h;
    float ci = dot(wi, h), ct = -dot(wo, h);
    cos_m = (ci > 0.0 && ct > 0.0) ? min(ci, 1.0) : 0.0;
    return one_minus_at * kv * kv * eo * eo * p / nt;
}

// The scatter lobe (sr⁻¹, no cosine) as scale × Fresnel at the half vector, in the
// (d_in = −ω_i, d_out = ω_o) frames; p convolved with N(0, Σ), sigma = (Σxx, Σxy, Σyy) µm⁻².
FresnelLobe hs_scatter_lobe_pc(GpuMaterial m, float lambda_nm, vec2 eta, vec3 wo, vec3 wi, vec3 sigma) {
    float c;
    vec2 e;
    bool trans;
    float f = hs_lobe_factor(m, lambda_nm, eta, wo, wi, sigma, c, e, trans);
    if (!(f > 0.0)) return fresnel_lobe_zero();
#ifdef HS_WHITE_FURNACE
    return fresnel_lobe(FRESNEL_LOBE_DEPOLARIZE, f, 1.0, 1.0, e);  // M₀₀ only (furnace tests)
#else
    if (!trans) return fresnel_lobe(FRESNEL_LOBE_REFLECT, f, c, 0.0, e);
    if (!(c > 0.0)) return fresnel_lobe_zero();
    return fresnel_lobe(FRESNEL_LOBE_TRANSMIT, f, c, 0.0, e);
#endif
}

// Mueller matrix of the scatter lobe (sr⁻¹, no cosine) in the (d_in = −ω_i, d_out = ω_o) frames,
// p convolved with N(0, Σ).
mat4 hs_scatter_mueller_pc(GpuMaterial m, float lambda_nm, vec2 eta, vec3 wo, vec3 wi, vec3 sigma) {
#ifdef HS_WHITE_FURNACE
    float c;
    vec2 e;
    bool trans;
    float f = hs_lobe_factor(m, lambda_nm, eta, wo, wi, sigma, c, e, trans);
    return f > 0.0 ? f * mat4(1.0) : mat4(0.0);
#else
    return fresnel_lobe_mueller(hs_scatter_lobe_pc(m, lambda_nm, eta, wo, wi, sigma));
#endif
}

// f₀₀ of the scatter lobe (sr⁻¹, no cosine), p convolved with N(0, Σ).
float hs_scatter_eval_pc(GpuMaterial m, float lambda_nm, vec2 eta, vec3 wo, vec3 wi, vec3 sigma) {
    float c;
    vec2 e;
    bool trans;
    float f = hs_lobe_factor(m, lambda_nm, eta, wo, wi, sigma, c, e, trans);
    if (!(f > 0.0)) return 0.0;
#ifdef HS_WHITE_FURNACE
    return f;
#else
    if (!trans) return f * fresnel_reflectance(c, e);
    if (!(c > 0.0)) return 0.0;
    return f * fresnel_transmission_mueller(c, e)[0][0];
#endif
}

// The coherent scatter lobe (Σ = 0).
FresnelLobe hs_scatter_lobe(GpuMaterial m, float lambda_nm, vec2 eta, vec3 wo, vec3 wi) {
    return hs_scatter_lobe_pc(m, lambda_nm, eta, wo, wi, vec3(0.0));
}

mat4 hs_scatter_mueller(GpuMaterial m, float lambda_nm, vec2 eta, vec3 wo, vec3 wi) {
    return hs_scatter_mueller_pc(m, lambda_nm, eta, wo, wi, vec3(0.0));
}

float hs_scatter_eval(GpuMaterial m, float lambda_nm, vec2 eta, vec3 wo, vec3 wi) {
    return hs_scatter_eval_pc(m, lambda_nm, eta, wo, wi, vec3(0.0));
}

// Solid-angle density of sampling ω_i from the scatter lobe of its side, given that lobe
// (no ξ, no R/T choice): (π/φ_max) p(ζ) k_v² η_i² |cos θ_i| / M_tr on the disk of ω_o.
float hs_lobe_pdf(GpuMaterial m, float lambda_nm, vec2 eta, vec3 wo, vec3 wi) {
    if (wo.z == 0.0 || wi.z == 0.0) return 0.0;
    float kv = hs_kv(lambda_nm);
    float ek = hs_medium(eta, wo.z), es = hs_medium(eta, wi.z);
    float rho_c = kv * ek * length(wo.xy), rho_r = kv * es;
    vec2 zeta = kv * (es * wi.xy + ek * wo.xy);
    float rho2 = dot(zeta, zeta);
    float pm = hs_phi_max(sqrt(rho2), rho_c, rho_r);
    float mtr = hs_psd_mass(m, max(rho_c - rho_r, 0.0), rho_c + rho_r);
    if (!(pm > 0.0) || !(mtr > 0.0)) return 0.0;
    float pdf = (PI / pm) * hs_psd_density(m, rho2) * (kv * es) * (kv * es) * abs(wi.z) / mtr;
    return pdf < 3.0e38 ? pdf : 0.0;
}

// Solid-angle density of hs_sample_pc's scatter draw given its lobe (no ξ, no R/T choice):
// (p ⋆ N(0, σ_iso I))(ζ) k_v² η_i² |cos θ_i|, untruncated, so it integrates to the probability
// that ζ = ζ_p + ζ_g lands in the disk of ω_o (≤ 1).
float hs_lobe_pdf_pc(GpuMaterial m, float lambda_nm, vec2 eta, vec3 wo, vec3 wi, float sigma_iso) {
    if (wo.z == 0.0 || wi.z == 0.0) return 0.0;
    float kv = hs_kv(lambda_nm);
    float es = hs_medium(eta, wi.z);
    vec2 zeta = kv * (es * wi.xy + hs_medium(eta, wo.z) * wo.xy);
    float s = max(sigma_iso, 0.0);
    float pdf = hs_psd_density_pc(m, zeta, vec3(s, 0.0, s)) * (kv * es) * (kv * es) * abs(wi.z);
    return pdf < 3.0e38 ? pdf : 0.0;
}

// p_lobe · ξ_lobe of the scatter lobe that contains ω_i, for known ω_o (0 for an invalid pair).
float hs_scatter_prob(GpuMaterial m, float lambda_nm, vec2 eta, vec3 wo, vec3 wi) {
    if (!hs_pair_valid(m, wo, wi)) return 0.0;
    uint lobe = wo.z * wi.z > 0.0 ? HS_LOBE_R : HS_LOBE_T;
    float pr = hs_prob_r(m, eta, wo);
    float pl = lobe == HS_LOBE_R ? pr : 1.0 - pr;
    return pl * hs_xi(m, hs_kv(lambda_nm), eta, wo, lobe);
}

// Solid-angle pdf of the scatter lobe at ω_i for known ω_o, including ξ and the R/T choice.
float hs_scatter_pdf(GpuMaterial m, float lambda_nm, vec2 eta, vec3 wo, vec3 wi) {
    return hs_scatter_prob(m, lambda_nm, eta, wo, wi) * hs_lobe_pdf(m, lambda_nm, eta, wo, wi);
}

// The same for hs_sample_pc (pc-sampling mode, isotropic bound σ_iso µm⁻² per axis), for MIS.
float hs_scatter_pdf_pc(GpuMaterial m, float lambda_nm, vec2 eta, vec3 wo, vec3 wi, float sigma_iso) {
    return hs_scatter_prob(m, lambda_nm, eta, wo, wi) * hs_lobe_pdf_pc(m, lambda_nm, eta, wo, wi, sigma_iso);
}

// ω_i on the side `side` (z sign) with ζ = k_v (es ω_i,xy + ek ω_o,xy); false outside the
// propagating disk (centre k_v ek ω_o,xy, radius k_v es).
bool hs_direction_from_zeta(vec2 zeta, float kv, float ek, float es, float side, vec3 wo, out vec3 wi) {
    wi = vec3(0.0, 0.0, 1.0);
    vec2 xy = (zeta - (kv * ek) * wo.xy) / (kv * es);
    float r2 = dot(xy, xy);
    if (!(r2 < 1.0)) return false;
    wi = vec3(xy, side * sqrt(1.0 - r2));
    return wi.z != 0.0;
}

// Samples ω_i from the scatter lobe `lobe` of known ω_o with u ∈ [0, 1)² (radial, arc).
bool hs_sample_lobe(GpuMaterial m, float lambda_nm, vec2 eta, vec3 wo, uint lobe, vec2 u, out vec3 wi) {
    wi = vec3(0.0, 0.0, 1.0);
    if (wo.z == 0.0) return false;
    if (!hs_is_dielectric(m) && (wo.z < 0.0 || lobe != HS_LOBE_R)) return false;
    float kv = hs_kv(lambda_nm);
    float side = (lobe == HS_LOBE_R) == (wo.z > 0.0) ? 1.0 : -1.0;  // z sign of ω_i
    float ek = hs_medium(eta, wo.z), es = hs_medium(eta, side);
    float so = length(wo.xy);
    float rho_c = kv * ek * so, rho_r = kv * es;
    float rho = hs_psd_radius(m, max(rho_c - rho_r, 0.0), rho_c + rho_r, u.x);
    float pm = hs_phi_max(rho, rho_c, rho_r);
    float phk = so > 0.0 ? atan(wo.y, wo.x) : 0.0;
    float ph = phk + (2.0 * u.y - 1.0) * pm;
    return hs_direction_from_zeta(rho * vec2(cos(ph), sin(ph)), kv, ek, es, side, wo, wi);
}

// ---- public sampling API ------------------------------------------------------------------------

// Specular direction of a lobe for known ω_o (mirror, or refraction η_i ω_i,xy = −η_o ω_o,xy);
// false under total internal reflection.
bool hs_specular_direction(vec2 eta, vec3 wo, uint lobe, out vec3 wi) {
    if (lobe == HS_LOBE_R) {
        wi = vec3(-wo.xy, wo.z);
        return true;
    }
    float ek = hs_medium(eta, wo.z), es = hs_medium(eta, -wo.z);
    vec2 xy = -(ek / es) * wo.xy;
    float r2 = dot(xy, xy);
    wi = vec3(0.0, 0.0, 1.0);
    if (!(r2 < 1.0)) return false;
    wi = vec3(xy, (wo.z > 0.0 ? -1.0 : 1.0) * sqrt(1.0 - r2));
    return true;
}

// Discrete pmf of the specular (delta) branch of a lobe at known ω_o: p_lobe (1 − ξ_lobe).
float hs_specular_pmf(GpuMaterial m, float lambda_nm, vec2 eta, vec3 wo, uint lobe) {
    if (wo.z == 0.0) return 0.0;
    if (!hs_is_dielectric(m) && (wo.z < 0.0 || lobe != HS_LOBE_R)) return 0.0;
    if (lobe == HS_LOBE_T && hs_tir(eta, wo)) return 0.0;
    float pr = hs_prob_r(m, eta, wo);
    float pl = lobe == HS_LOBE_R ? pr : 1.0 - pr;
    return pl * (1.0 - hs_xi(m, hs_kv(lambda_nm), eta, wo, lobe));
}

// Delta-lobe Mueller matrix α · M_R(cos θ) or α_T · M_T(cos θ_i) (incidence from ω_i's side) in
// the (d_in = −ω_i, d_out = ω_o) frames; ω_i is the specular partner of ω_o.
FresnelLobe hs_specular_lobe(GpuMaterial m, float lambda_nm, vec2 eta, vec3 wo, vec3 wi, uint lobe) {
    if (!hs_pair_valid(m, wo, wi)) return fresnel_lobe_zero();
    float kv = hs_kv(lambda_nm);
    if (lobe == HS_LOBE_R) {
        if (wo.z * wi.z < 0.0) return fresnel_lobe_zero();
        float a = exp(-hs_alpha_exponent(m.surface.x, hs_medium(eta, wo.z) * kv, abs(wo.z)));
        return fresnel_lobe(FRESNEL_LOBE_REFLECT, a, abs(wi.z), 0.0, hs_rel_eta(eta, wi.z));
    }
    if (wo.z * wi.z > 0.0) return fresnel_lobe_zero();
    bool tir;
    float a = exp(-hs_alpha_t_exponent(m, kv, eta, wi, tir));
    if (tir) return fresnel_lobe_zero();
    return fresnel_lobe(FRESNEL_LOBE_TRANSMIT, a, abs(wi.z), 0.0, hs_rel_eta(eta, wi.z));
}

mat4 hs_specular_mueller(GpuMaterial m, float lambda_nm, vec2 eta, vec3 wo, vec3 wi, uint lobe) {
    FresnelLobe l = hs_specular_lobe(m, lambda_nm, eta, wo, wi, lobe);
#ifdef HS_WHITE_FURNACE
    return l.kind == FRESNEL_LOBE_ZERO ? mat4(0.0) : l.scale * mat4(1.0);
#else
    return fresnel_lobe_mueller(l);
#endif
}

// First step of the backward samplers: u_x picks the lobe (pmf pl = p_R or p_T) and then the
// specular branch (pmf 1 − ξ) or the scatter branch (ξ). True = scatter, with u_x rescaled to a
// fresh uniform number in [0, 1).
bool hs_sample_branch(GpuMaterial m, float kv, vec2 eta, vec3 wo, inout float ux, out uint lobe,
                      out float pl, out float xi) {
    float pr = hs_prob_r(m, eta, wo);
    lobe = HS_LOBE_R;
    if (ux < pr) {
        ux = ux / pr;
    } else {
        lobe = HS_LOBE_T;
        ux = (ux - pr) / (1.0 - pr);
    }
    pl = lobe == HS_LOBE_R ? pr : 1.0 - pr;
    xi = hs_xi(m, kv, eta, wo, lobe);
    if (ux >= xi) return false;
    ux = min(ux / xi, 0.99999994);
    return true;
}

// Both backward samplers for known ω_o: u.x picks the lobe (R/T) and then specular vs scatter.
// is_specular: the delta branch was taken (ω_i = its specular direction, pdf = the discrete
// pmf). lobe: 0 R, 1 T. The scatter branch (sigma_iso < 0: coherent) draws ω_i on the disk of
// ω_o from u.yz with pdf hs_scatter_pdf; with sigma_iso ≥ 0 (pc-sampling, see hs_sample_pc) it
// draws the untruncated convolution with pdf hs_scatter_pdf_pc.
bool hs_sample_branches(GpuMaterial m, float lambda_nm, vec2 eta, vec3 wo, vec4 u, float sigma_iso,
                        out vec3 wi, out float pdf, out bool is_specular, out uint lobe) {
    wi = vec3(0.0, 0.0, 1.0);
    pdf = 0.0;
    is_specular = false;
    lobe = HS_LOBE_R;
    if (wo.z == 0.0 || (!hs_is_dielectric(m) && wo.z < 0.0)) return false;
    float kv = hs_kv(lambda_nm);
    float ux = u.x, pl, xi;
    if (!hs_sample_branch(m, kv, eta, wo, ux, lobe, pl, xi)) {
        is_specular = true;
        if (!hs_specular_direction(eta, wo, lobe, wi)) return false;
        pdf = pl * (1.0 - xi);
        return pdf > 0.0;
    }
    if (sigma_iso < 0.0) {
        if (!hs_sample_lobe(m, lambda_nm, eta, wo, lobe, u.yz, wi)) return false;
        pdf = pl * xi * hs_lobe_pdf(m, lambda_nm, eta, wo, wi);
        return pdf > 0.0;
    }
    float side = (lobe == HS_LOBE_R) == (wo.z > 0.0) ? 1.0 : -1.0;  // z sign of ω_i
    float rho = hs_psd_radius_at(m, hs_log1p(-min(u.y, 0.99999994)));
    float rg = sqrt(-2.0 * sigma_iso * hs_log1p(-u.z));
    float ph = TWO_PI * ux, pg = TWO_PI * u.w;
    vec2 zeta = rho * vec2(cos(ph), sin(ph)) + rg * vec2(cos(pg), sin(pg));
    if (!hs_direction_from_zeta(zeta, kv, hs_medium(eta, wo.z), hs_medium(eta, side), side, wo, wi)) return false;
    pdf = pl * xi * hs_lobe_pdf_pc(m, lambda_nm, eta, wo, wi, sigma_iso);
    return pdf > 0.0;
}

// Coherent backward sample (u.yz: the scatter direction on the disk of ω_o); otherwise
// pdf = hs_scatter_pdf(ω_o, ω_i).
bool hs_sample(GpuMaterial m, float lambda_nm, vec2 eta, vec3 wo, vec3 u,
               out vec3 wi, out float pdf, out bool is_specular, out uint lobe) {
    return hs_sample_branches(m, lambda_nm, eta, wo, vec4(u, 0.0), -1.0, wi, pdf, is_specular, lobe);
}

// pc-sampling mode (importance sampling under a global isotropic coherence bound σ_iso µm⁻² per
// axis): hs_sample with the same lobe choice, ξ and specular branch, but the scatter branch draws
// ζ = ζ_p + ζ_g, ζ_p from the full (untruncated) PSD (radius: u.y; angle: u.x rescaled by the
// branch choice), ζ_g ~ N(0, σ_iso I) (Box–Muller from u.zw), and maps ζ to ω_i as hs_sample_lobe.
// A ζ outside the propagating disk fails (returns false): the draw has a sub-probability density,
// pdf = hs_scatter_pdf_pc(ω_o, ω_i) = p_lobe ξ (p ⋆ N(0, σ_iso I))(ζ) k_v² η_i² |cos θ_i|.
bool hs_sample_pc(GpuMaterial m, float lambda_nm, vec2 eta, vec3 wo, vec4 u, float sigma_iso,
                  out vec3 wi, out float pdf, out bool is_specular, out uint lobe) {
    return hs_sample_branches(m, lambda_nm, eta, wo, u, max(sigma_iso, 0.0), wi, pdf, is_specular, lobe);
}
#endif
