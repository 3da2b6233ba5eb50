// Fresnel amplitudes and Fresnel Mueller matrices (docs/PHYSICS.md §1.2, §3.1, §3.2).
//
// MATRIX LAYOUT: GLSL matrices are column-major. The mathematical element M(row r, col c) is
// m[c][r], and the constructor mat4(c0, c1, c2, c3) takes COLUMNS. With that, `M * S` is the
// textbook product S_out = M S_in. All Mueller matrices here are written that way.
//
// Conventions: time dependence e^{−iωt}, η̃ = n + iκ (κ ≥ 0 absorbs), relative index
// η = η_t/η_i, c_t = √(1 − (1 − c_i²)/η²) on the branch Im(η c_t) ≥ 0 (decaying wave). r_p uses the
// Born & Wolf / tmm sign (r_p = −r_s at normal incidence). Matrices act in the interaction
// frames of §1.4 (x̂ = ŝ, ŷ = d × ŝ = p).
#ifndef GLINT_POLAR_FRESNEL_GLSL
#define GLINT_POLAR_FRESNEL_GLSL
#include "polar/complex.glsl"

struct FresnelAmplitudes {
    vec2 rs;
    vec2 rp;
    vec2 ts;
    vec2 tp;
    vec2 cos_t;
};

// Transmitted cosine for incidence cosine c_i (clamped to [0, 1]) and complex η (Im η ≥ 0):
// c_t = q/η with q = η c_t = √((η − 1)(η + 1) + c_i²) on the branch Im q ≥ 0, the wave that
// decays into the transmitting medium (docs/PHYSICS.md §1.2). The principal root already has
// Im q ≥ 0 whenever Im η ≥ 0. A branch rule on Im c_t instead is ill-conditioned at normal
// incidence on a conductor, where c_t = 1 and the rounding of Im c_t picks c_t ≈ −1 at random
// (r = 1/r*, a reflectance of 1/R). (η − 1)(η + 1) keeps full f32 precision for η → 1, and c_i²
// is added last so that it survives near grazing incidence (η = 1 gives c_t = c_i exactly).
vec2 fresnel_cos_t(float cos_i, vec2 eta) {
    float ci = clamp(cos_i, 0.0, 1.0);
    vec2 q = c_sqrt(c_mul(eta - vec2(1.0, 0.0), eta + vec2(1.0, 0.0)) + vec2(ci * ci, 0.0));
    return c_div(q.y < 0.0 ? -q : q, eta);
}

// Total internal reflection: real η and sin²θ_i > η², tested as η² − 1 + c_i² < 0.
bool fresnel_is_tir(float cos_i, vec2 eta) {
    float ci = clamp(cos_i, 0.0, 1.0);
    return eta.y == 0.0 && (eta.x - 1.0) * (eta.x + 1.0) + ci * ci < 0.0;
}

// Denominators d_s = c_i + η c_t and d_p = η c_i + c_t. Both vanish only at c_i = 0 with
// η² = 1 (index-matched grazing incidence), where the limits are r = 0, t = 1.
bool fresnel_denominators(float ci, vec2 eta, vec2 ct, out vec2 den_s, out vec2 den_p) {
    den_s = vec2(ci, 0.0) + c_mul(eta, ct);
    den_p = eta * ci + ct;
    return c_abs2(den_s) > 1e-30 && c_abs2(den_p) > 1e-30;
}

// Amplitudes for incidence from η_i onto η_t, eta = η_t/η_i (complex), cos_i ∈ [0, 1]:
// r_s = (c_i − η c_t)/(c_i + η c_t), r_p = (η c_i − c_t)/(η c_i + c_t),
// t_s = 2c_i/(c_i + η c_t),         t_p = 2c_i/(η c_i + c_t).  (§3.1)
// Under TIR, c_t is purely imaginary and |r_s| = |r_p| = 1 with phases.
FresnelAmplitudes fresnel_amplitudes(float cos_i, vec2 eta) {
    float ci = clamp(cos_i, 0.0, 1.0);
    FresnelAmplitudes f;
    f.cos_t = fresnel_cos_t(ci, eta);
    vec2 den_s, den_p;
    if (!fresnel_denominators(ci, eta, f.cos_t, den_s, den_p)) {
        f.rs = vec2(0.0);
        f.rp = vec2(0.0);
        f.ts = vec2(1.0, 0.0);
        f.tp = vec2(1.0, 0.0);
        return f;
    }
    vec2 eta_ct = c_mul(eta, f.cos_t);
    f.rs = c_div(vec2(ci, 0.0) - eta_ct, den_s);
    f.rp = c_div(eta * ci - f.cos_t, den_p);
    f.ts = c_div(vec2(2.0 * ci, 0.0), den_s);
    f.tp = c_div(vec2(2.0 * ci, 0.0), den_p);
    return f;
}

// M(a_s, a_p) of §3.2:
//   [[A, B, 0, 0], [B, A, 0, 0], [0, 0, C, D], [0, 0, −D, C]]
//   A = ½(|a_s|²+|a_p|²), B = ½(|a_s|²−|a_p|²), C = Re(a_s a_p*), D = Im(a_s a_p*).
mat4 mueller_from_amplitudes(vec2 a_s, vec2 a_p) {
    float s2 = c_abs2(a_s), p2 = c_abs2(a_p);
    float A = 0.5 * (s2 + p2), B = 0.5 * (s2 - p2);
    vec2 sp = c_mul(a_s, c_conj(a_p));
    float C = sp.x, D = sp.y;
    // Columns (see MATRIX LAYOUT above).
    return mat4(vec4(A, B, 0.0, 0.0),
                vec4(B, A, 0.0, 0.0),
                vec4(0.0, 0.0, C, -D),
                vec4(0.0, 0.0, D, C));
}

// M_R = M(r_s, r_p), including the TIR phases (§3.2).
mat4 fresnel_reflection_mueller(float cos_i, vec2 eta) {
    FresnelAmplitudes f = fresnel_amplitudes(cos_i, eta);
    return mueller_from_amplitudes(f.rs, f.rp);
}

// M_T in radiance form (§3.2): (η_t/η_i)² · M(t_s √(Re(η c_t)/c_i), t_p √(Re(η c_t*)/c_i)),
// which for real η is (η_t/η_i)² · Re(η c_t)/c_i · M(t_s, t_p). The power factors are folded
// into the amplitudes as t_s' = 2√(c_i Re(η c_t))/(c_i + η c_t) (likewise t_p' with c_t*), so
// nothing divides by c_i (M_T → 0 at grazing incidence). The radiance prefactor uses (Re η)²
// (= (η_t/η_i)² for real η; for complex η the spec leaves it open). Zero under TIR, where
// Re(η c_t) = 0.
mat4 fresnel_transmission_mueller(float cos_i, vec2 eta) {
    float ci = clamp(cos_i, 0.0, 1.0);
    if (fresnel_is_tir(ci, eta)) return mat4(0.0);  // exact zeros, whatever the rounding
    vec2 ct = fresnel_cos_t(ci, eta);
    float radiance = eta.x * eta.x;
    vec2 den_s, den_p;
    if (!fresnel_denominators(ci, eta, ct, den_s, den_p)) {
        return radiance * mueller_from_amplitudes(vec2(1.0, 0.0), vec2(1.0, 0.0));
    }
    float fs = max(0.0, c_mul(eta, ct).x);
    float fp = max(0.0, c_mul(eta, c_conj(ct)).x);
    vec2 ts = c_div(vec2(2.0 * sqrt(ci * fs), 0.0), den_s);
    vec2 tp = c_div(vec2(2.0 * sqrt(ci * fp), 0.0), den_p);
    return radiance * mueller_from_amplitudes(ts, tp);
}

// M_T for real η when both cosines are known (c_i on the incident side, c_t ≥ 0 on the
// transmitted side, e.g. a delta lobe's two directions): the same radiance form,
// η² · M(2√(c_i η c_t)/(c_i + η c_t), 2√(c_i η c_t)/(η c_i + c_t)). Recomputing c_t from c_i
// loses all f32 precision near the critical angle (c_t² is a difference of two O(1) terms);
// with the given pair, R + T = 1 holds to rounding for any (c_i, c_t).
mat4 fresnel_transmission_mueller_cosines(float cos_i, float cos_t, float eta) {
    float ci = clamp(cos_i, 0.0, 1.0), ct = clamp(cos_t, 0.0, 1.0);
    float e = max(eta, 0.0);
    float den_s = ci + e * ct, den_p = e * ci + ct;
    if (!(den_s > 1e-30) || !(den_p > 1e-30)) {
        return (e * e) * mueller_from_amplitudes(vec2(1.0, 0.0), vec2(1.0, 0.0));
    }
    float num = 2.0 * sqrt(ci * e * ct);
    return (e * e) * mueller_from_amplitudes(vec2(num / den_s, 0.0), vec2(num / den_p, 0.0));
}

// Unpolarized reflectance ½(R_s + R_p) in [0, 1]; exactly 1 under TIR (real η).
float fresnel_reflectance(float cos_i, vec2 eta) {
    float ci = clamp(cos_i, 0.0, 1.0);
    if (fresnel_is_tir(ci, eta)) return 1.0;
    FresnelAmplitudes f = fresnel_amplitudes(ci, eta);
    return clamp(0.5 * (c_abs2(f.rs) + c_abs2(f.rp)), 0.0, 1.0);
}
// A lobe's Mueller matrix as "scale × one Fresnel matrix": BSDFs describe their lobe with
// these parameters and `fresnel_lobe_mueller` evaluates it once, so a kernel that handles many
// materials inlines each Fresnel form once (lavapipe compiles such kernels far faster).
#define FRESNEL_LOBE_ZERO 0u
#define FRESNEL_LOBE_DEPOLARIZE 1u          // scale · diag(1, 0, 0, 0)
#define FRESNEL_LOBE_REFLECT 2u             // scale · M_R(cos_i, eta)
#define FRESNEL_LOBE_TRANSMIT 3u            // scale · M_T(cos_i, eta)
#define FRESNEL_LOBE_TRANSMIT_COSINES 4u    // scale · M_T(cos_i, cos_t, eta.x), real η
struct FresnelLobe { uint kind; float scale; float cos_i; float cos_t; vec2 eta; };

FresnelLobe fresnel_lobe(uint kind, float scale, float cos_i, float cos_t, vec2 eta) {
    FresnelLobe l;
    l.kind = kind;
    l.scale = scale;
    l.cos_i = cos_i;
    l.cos_t = cos_t;
    l.eta = eta;
    return l;
}
FresnelLobe fresnel_lobe_zero() { return fresnel_lobe(FRESNEL_LOBE_ZERO, 0.0, 1.0, 1.0, vec2(1.0, 0.0)); }

mat4 fresnel_lobe_mueller(FresnelLobe l) {
    if (l.kind == FRESNEL_LOBE_ZERO || !(l.scale > 0.0)) return mat4(0.0);
    if (l.kind == FRESNEL_LOBE_DEPOLARIZE) {
        mat4 m = mat4(0.0);
        m[0][0] = l.scale;
        return m;
    }
    if (l.kind == FRESNEL_LOBE_REFLECT) return l.scale * fresnel_reflection_mueller(l.cos_i, l.eta);
    if (l.kind == FRESNEL_LOBE_TRANSMIT_COSINES) return l.scale * fresnel_transmission_mueller_cosines(l.cos_i, l.cos_t, l.eta.x);
    return l.scale * fresnel_transmission_mueller(l.cos_i, l.eta);
}
#endif
