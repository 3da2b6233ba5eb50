// Partially-coherent single film in the solve stage (docs/PHYSICS.md §6.5 "Partially-coherent single
// film" [D], §11 item 10): reflection and transmission of one layer over a substrate (or
// free-standing), from either side, for a bundle of diffusivity D_eff (plt/coherence.glsl).
//
// ORDERS (§6.5): reflection a₀ = r₀₁, a_m = t₀₁ t₁₀ r₁₂^m r₁₀^{m−1} e^{2imβ} (m ≥ 1);
// transmission b_m = t₀₁ t₁₂ e^{iβ} (r₁₂ r₁₀ e^{2iβ})^m (m ≥ 0), β = k_v q₁ d. Both are
// "ρ, then c·g^{m−1}": reflection (ρ, c, g) = (r₀₁, t₀₁t₁₀r₁₂e^{2iβ}, r₁₂r₁₀e^{2iβ}),
// transmission (ρ, c, g) = (t₀₁t₁₂e^{iβ}, ρ g, g). Order m leaves shifted by m·Δ along the plane
// of incidence, Δ = 2 d tan θ₁.
//
// CROSS TERMS: X_ab = Σ_{m,m′≥0} a_m^{(a)} conj(a_m′^{(b)}) μ₁^{(m−m′)²}, regrouped by k = m − m′
// (an exact resummation of the spec's double sum with Nord = ∞):
//   X = C₀ + Σ_{k≥1} μ₁^{k²} T_k,   C₀ = ρ_a ρ_b* + U,   U = c_a c_b*/(1 − g_a g_b*),
//   T_k = g_a^{k−1} A + (g_b*)^{k−1} B,   A = c_a ρ_b* + U g_a,   B = ρ_a c_b* + U g_b*.
// k = 1 … K explicitly, K the first order difference where the neglected Σ_{j>K} μ₁^{j²}|T_j| is
// below 1e-9 (at most FILM_PC_ORDERS), the rest as μ₁^{(K+1)²} × (X_coh − C₀ − Σ_{k≤K} T_k), with
// X_coh = the Airy product (film_amplitudes_ext). Hence μ₁ = 0 gives C₀, the incoherent slab,
// and μ₁ = 1 gives X_coh, Airy, both without truncation error: the spec's direct sum truncated at
// Nord = 8–16 loses |r₁₀ r₁₂|^{Nord+1}, which is not small near grazing incidence or over a metal.
// μ₁ ∈ [0, 1] weights a positive-definite kernel, so X_aa = E_φ|Σ a_m e^{imφ}|² is an average of
// the coherent value over a phase jitter: 0 ≤ R, R + T = 1 for lossless films, as in both limits.
#ifndef GLINT_BSDF_THIN_FILM_PC_GLSL
#define GLINT_BSDF_THIN_FILM_PC_GLSL
#include "bsdf/thin_film.glsl"
#include "bsdf/thin_film_bsdf.glsl"
#include "plt/coherence.glsl"

// Order differences k summed explicitly: until the neglected weighted terms are below 1e-9
// (|g| ≤ 0.5 needs ~30, typical films stop far sooner), at most FILM_PC_ORDERS.
#define FILM_PC_ORDERS 256

// X_ab of two order series (ρ, c, g) (see CROSS TERMS), x_coh = X at μ₁ = 1.
vec2 film_pc_cross(vec2 rho_a, vec2 c_a, vec2 g_a, vec2 rho_b, vec2 c_b, vec2 g_b, vec2 x_coh, float mu1) {
    vec2 gb = c_conj(g_b);
    vec2 den = vec2(1.0, 0.0) - c_mul(g_a, gb);
    // |g| ≤ 1; den → 0 only at grazing incidence, where c → 0 faster (t₀₁ → 0).
    vec2 U = c_abs2(den) > 1e-30 ? c_div(c_mul(c_a, c_conj(c_b)), den) : vec2(0.0);
    vec2 C0 = c_mul(rho_a, c_conj(rho_b)) + U;
    if (!(mu1 > 0.0)) return C0;
    vec2 A = c_mul(c_a, c_conj(rho_b)) + c_mul(U, g_a);
    vec2 B = c_mul(rho_a, c_conj(c_b)) + c_mul(U, gb);
    float lmu = log2(min(mu1, 1.0));
    float la = c_abs(A), lb = c_abs(B), ma = c_abs(g_a), mb = c_abs(g_b);
    float geo = 1.0 / max(1.0 - max(ma, mb), 1e-6);  // Σ_j |g|^j
    vec2 ga = vec2(1.0, 0.0), gbk = vec2(1.0, 0.0);  // g_a^{k−1}, (g_b*)^{k−1}
    float pa = 1.0, pb = 1.0;                         // their moduli
    vec2 s = vec2(0.0), plain = vec2(0.0);
    int K = FILM_PC_ORDERS;
    for (int k = 1; k <= FILM_PC_ORDERS; k++) {
        vec2 T = c_mul(ga, A) + c_mul(gbk, B);
        s += exp2(float(k * k) * lmu) * T;
        plain += T;
        ga = c_mul(ga, g_a);
        gbk = c_mul(gbk, gb);
        pa *= ma;
        pb *= mb;
        // Bound on Σ_{j>k} μ₁^{j²} |T_j|.
        if (exp2(float((k + 1) * (k + 1)) * lmu) * (pa * la + pb * lb) * geo < 1e-9) {
            K = k;
            break;
        }
    }
    // The rest: weights ≤ μ₁^{(K+1)²} on the exact unweighted tail (exact for μ₁ = 1).
    float w = exp2(float((K + 1) * (K + 1)) * lmu);
    return C0 + s + w * (x_coh - C0 - plain);
}

// The order series of the single film at `off` (layer 1 of a one-layer stack) for light from
// the incidence medium (thin_film.glsl DIRECTION OF LIGHT), thickness × d_scale, and the lateral
// shift Δ = 2 d tan θ₁ = 2 d η₀ sin θ₀ / Re q₁ (µm, along the surface; 0 for an evanescent or
// metal-like layer, below). reflect: the reflection series, else transmission.
struct FilmPcSeries {
    vec2 rho_s, c_s, g_s;
    vec2 rho_p, c_p, g_p;
    float shift_um;
};

FilmPcSeries film_pc_series(uint off, float lambda_nm, float cos_i, float eta_ambient, bool from_substrate,
                            float d_scale, bool reflect) {
    float ci = clamp(cos_i, 0.0, 1.0);
    float d_nm, d_unused;
    float eta0 = film_medium(off, 1u, 0u, from_substrate, eta_ambient, lambda_nm, d_unused).x;
    vec2 eta1 = film_medium(off, 1u, 1u, from_substrate, eta_ambient, lambda_nm, d_nm);
    vec2 eta2 = film_medium(off, 1u, 2u, from_substrate, eta_ambient, lambda_nm, d_unused);
    d_nm *= d_scale;
    vec2 q0 = vec2(eta0 * ci, 0.0);
    vec2 q1 = film_q(eta1, eta0, q0.x), q2 = film_q(eta2, eta0, q0.x);
    vec2 e0 = vec2(eta0, 0.0);
    vec2 r01s, t01s, r01p, t01p, r10s, t10s, r10p, t10p, r12s, t12s, r12p, t12p;
    film_interface(e0, q0, eta1, q1, r01s, t01s, r01p, t01p);
    film_interface(eta1, q1, e0, q0, r10s, t10s, r10p, t10p);
    film_interface(eta1, q1, eta2, q2, r12s, t12s, r12p, t12p);
    vec2 delta = (FILM_TWO_PI / lambda_nm * max(d_nm, 0.0)) * q1;
    vec2 e = exp(-delta.y) * c_exp_i(delta.x);  // e^{iβ}, |e| ≤ 1
    vec2 e2 = c_mul(e, e);
    FilmPcSeries o;
    o.g_s = c_mul(c_mul(r12s, r10s), e2);
    o.g_p = c_mul(c_mul(r12p, r10p), e2);
    if (reflect) {
        o.rho_s = r01s;
        o.rho_p = r01p;
        o.c_s = c_mul(c_mul(t01s, t10s), c_mul(r12s, e2));
        o.c_p = c_mul(c_mul(t01p, t10p), c_mul(r12p, e2));
    } else {
        o.rho_s = c_mul(c_mul(t01s, t12s), e);
        o.rho_p = c_mul(c_mul(t01p, t12p), e);
        o.c_s = c_mul(o.rho_s, o.g_s);
        o.c_p = c_mul(o.rho_p, o.g_p);
    }
    float s0 = eta0 * sqrt(max(0.0, (1.0 - ci) * (1.0 + ci)));  // η₀ sin θ₀ = η₁ sin θ₁
    // No ray picture where the layer's field decays faster than it advances (Im q₁ ≥ Re q₁:
    // frustrated TIR, metal layers): Δ = 0 there, so the solve keeps the coherent film [A].
    o.shift_um = q1.x > q1.y && d_nm > 0.0 ? 2.0e-3 * d_nm * s0 / q1.x : 0.0;
    return o;
}

// M_pc of §6.5 from X_ss, X_pp, X_sp (same layout as mueller_from_amplitudes, which it equals for
// X_ab = a_s^{(a)} conj(a^{(b)})), clamped to a physical (Cauchy–Schwarz) matrix against rounding.
mat4 film_pc_matrix(float xss, float xpp, vec2 xsp) {
    xss = max(xss, 0.0);
    xpp = max(xpp, 0.0);
    float lim = sqrt(xss * xpp), l = length(xsp);
    if (l > lim) xsp *= l > 0.0 ? lim / l : 0.0;
    float A = 0.5 * (xss + xpp), B = 0.5 * (xss - xpp);
    // Columns (fresnel.glsl MATRIX LAYOUT): element (2,3) = Im X_sp, (3,2) = −Im X_sp.
    return mat4(vec4(A, B, 0.0, 0.0), vec4(B, A, 0.0, 0.0), vec4(0.0, 0.0, xsp.x, -xsp.y), vec4(0.0, 0.0, xsp.y, xsp.x));
}

// The partially-coherent Mueller matrix of the single film at `off` for coherence μ₁ between
// successive orders: reflection M_pc (§6.5), or transmission in the radiance form of
// film_transmission_mueller, (η_out/η_in)² × M_pc with each polarization's amplitudes × √f
// (power factor f = T/|t|²). μ₁ = 1: the Airy matrices film_reflection_mueller /
// film_transmission_mueller up to rounding; μ₁ = 0: the incoherent slab.
mat4 film_pc_stack_mueller(uint off, float lambda_nm, float cos_i, float eta_ambient, bool from_substrate,
                           float d_scale, float mu1, bool reflect) {
    FilmAmplitudes f = film_amplitudes_ext(off, lambda_nm, cos_i, eta_ambient, from_substrate, d_scale, false, 0.0);
    FilmPcSeries o = film_pc_series(off, lambda_nm, cos_i, eta_ambient, from_substrate, d_scale, reflect);
    vec2 as = reflect ? f.rs : f.ts, ap = reflect ? f.rp : f.tp;
    float xss = film_pc_cross(o.rho_s, o.c_s, o.g_s, o.rho_s, o.c_s, o.g_s, c_mul(as, c_conj(as)), mu1).x;
    float xpp = film_pc_cross(o.rho_p, o.c_p, o.g_p, o.rho_p, o.c_p, o.g_p, c_mul(ap, c_conj(ap)), mu1).x;
    vec2 xsp = film_pc_cross(o.rho_s, o.c_s, o.g_s, o.rho_p, o.c_p, o.g_p, c_mul(as, c_conj(ap)), mu1);
    if (reflect) return film_pc_matrix(xss, xpp, xsp);
    float fs = c_abs2(f.ts) > 0.0 ? f.Ts / c_abs2(f.ts) : 0.0;
    float fp = c_abs2(f.tp) > 0.0 ? f.Tp / c_abs2(f.tp) : 0.0;
    float ratio = f.eta_out.x / f.eta_in;
    return (ratio * ratio) * film_pc_matrix(fs * xss, fp * xpp, sqrt(fs * fp) * xsp);
}

// μ₁ = exp(−½ uᵀ Θ⁻¹ u) (§5.2) for the bundle d_in (D_eff, xx xy yy) in the incident frame
// (e1, e2 = d × e1), d = −wi (local, z = the film side's normal): u is the surface shift Δ along
// the plane of incidence projected onto the incident transverse plane, |u| = Δ cos θ₀ (the
// spec's v = (0, Δ cos θ₀) in the exit (s, p) frame: P of §5.5 maps the one to the other).
// λ_med (µm) is the wavelength in the incidence medium. Only Θ⁻¹ = D_eff/λ_med² is used (no
// inverse of D), so a singular or huge D stays finite (μ₁ ∈ [0, 1]).
float film_pc_mu1(vec3 d_in, vec3 e1, vec3 wi, float shift_um, float lambda_med_um) {
    vec2 t = -wi.xy;
    float tl = length(t);
    if (!(shift_um > 0.0) || !(tl > 0.0)) return 1.0;
    vec3 tt = vec3(t / tl, 0.0);
    vec2 u = shift_um * vec2(dot(tt, e1), dot(tt, cross(-wi, e1)));
    return clamp(coherence_mutual(d_in, lambda_med_um, u), 0.0, 1.0);
}

// Whether the material's delta lobes take the partially-coherent form: a one-layer film (or a
// free-standing one). Multilayer stacks stay coherent (§6.5 [A]).
bool film_pc_single(GpuMaterial m) { return m.kind == MATERIAL_THIN_FILM && film_layer_count(m.table_offset) == 1u; }

// The solve stage's film lobe (film_mueller's coherent branch) for a bundle d_in in the incident
// frame (e1, −ω_i × e1), local directions; layer thickness × d_scale. Where μ₁ = 1 (d_in = 0 in
// coherent mode, normal incidence, zero thickness, an evanescent layer) it is film_mueller
// itself, bit for bit.
mat4 film_pc_mueller(GpuMaterial m, float lambda_nm, vec3 wo, vec3 wi, uint lobe, float d_scale, vec3 d_in, vec3 e1) {
    bool back = wi.z < 0.0;
    bool reflect_lobe = lobe == 0u;
    if (wo.z * wi.z > 0.0 != reflect_lobe || (!reflect_lobe && film_opaque(m))) return mat4(0.0);
    float ci = abs(wi.z);
    FilmPcSeries o = film_pc_series(m.table_offset, lambda_nm, ci, 1.0, back, d_scale, true);
    // Θ⁻¹ = D_eff/λ_med² on the incident side (the substrate for light from behind, §5.2).
    float lm = lambda_nm * 1e-3 / film_side_index(m, lambda_nm, wi.z);
    float mu1 = film_pc_mu1(d_in, e1, wi, o.shift_um, lm);
    if (!(mu1 < 1.0)) return film_mueller(m, lambda_nm, wo, wi, lobe, false, d_scale);
    return film_pc_stack_mueller(m.table_offset, lambda_nm, ci, 1.0, back, d_scale, mu1, reflect_lobe);
}
#endif
