// Coherent thin film / multilayer stack (docs/PHYSICS.md §6.5) and the partially-coherent single
// film, evaluated from a stack packed into the `spectra` buffer by
// src/bsdf_tables/thin_film.rs (`pack_stack`).
//
// PACKING at float offset `off` of `spectra` (u32 values stored as float bits):
//   [off]                      N, the number of layers (u32)
//   [off + 1 + 3(j−1) + 0]     thickness d_j of layer j = 1..N in nm (float, ≥ 0)
//   [off + 1 + 3(j−1) + 1]     spectrum index of n_j(λ) (u32)
//   [off + 1 + 3(j−1) + 2]     spectrum index of κ_j(λ) (u32), FILM_NO_SPECTRUM: κ = 0
//   [off + 1 + 3N + 0]         spectrum index of the substrate's n(λ) (u32)
//   [off + 1 + 3N + 1]         spectrum index of the substrate's κ(λ) (u32), FILM_NO_SPECTRUM: 0
// Layer 1 touches the ambient medium, layer N the substrate. The ambient medium (medium 0) is
// not packed: its real index η₀ is the caller's (the medium the ray arrives in). A free-standing
// film (soap bubble) is a stack whose substrate is the ambient medium again.
//
// CONVENTIONS (§1.2, §3.1): e^{−iωt}, η̃ = n + iκ with κ ≥ 0; q_j = η_j cos θ_j =
// √(η_j² − η₀² sin²θ₀) on the branch Im q_j > 0 (Re q_j ≥ 0 when real); δ_j = 2π q_j d_j/λ_v;
// interface amplitudes s: r = (q_a − q_b)/(q_a + q_b), t = 2q_a/(q_a + q_b);
// p (Born & Wolf / tmm sign): r = (η_b² q_a − η_a² q_b)/(η_b² q_a + η_a² q_b),
// t = 2 η_a η_b q_a/(η_b² q_a + η_a² q_b).
//
// DIRECTION OF LIGHT: light travels from the incidence medium (medium 0) into the stack.
// Forward (from_substrate = false): incidence medium = the ambient η₀, transmission into the
// substrate. Reverse (from_substrate = true): the same stack read the other way round: light
// arrives inside the substrate (which must then be transparent; its real part n is used as the
// incidence index), crosses layers N … 1 and leaves into the ambient medium η₀. In both cases
// cos_i is the cosine of the angle of incidence in the incidence medium, and the amplitudes and
// Mueller matrices act in the §1.4 interaction frames (x̂ = ŝ, ŷ = d × ŝ = p) of the incident
// direction d_in and the outgoing direction d_out (reflected or transmitted).
//
// NUMERICS: the Airy recursion from the substrate upward (§6.5 "Numerical range"), where
// |e^{iδ}| ≤ 1 because Im δ ≥ 0: no overflow for evanescent or absorbing layers (frustrated TIR,
// metals), unlike the float32 characteristic-matrix product. A layer with d_j = 0 is skipped,
// so a zero-thickness layer gives exactly the bare interface between its neighbours.
#ifndef GLINT_BSDF_THIN_FILM_GLSL
#define GLINT_BSDF_THIN_FILM_GLSL
#include "polar/complex.glsl"
#include "polar/fresnel.glsl"
#include "spectral/spectrum.glsl"

#define FILM_NO_SPECTRUM 0xffffffffu
#define FILM_TWO_PI 6.28318530717958647

struct FilmAmplitudes {
    vec2 rs;   // reflection amplitudes (incidence medium back into itself)
    vec2 rp;
    vec2 ts;   // transmission amplitudes (incidence medium → exit medium)
    vec2 tp;
    float Ts;  // power transmittances into the exit medium: Re(η c)_exit/Re(η c)_0 |t_s|² (s),
    float Tp;  // Re(η c*)_exit/Re(η c*)_0 |t_p|² (p); for lossless stacks R + T = 1
    float eta_in;   // real index of the incidence medium
    vec2 eta_out;   // complex index of the exit medium
};

uint film_layer_count(uint off) { return floatBitsToUint(spectra[off]); }

float film_spectrum_or_zero(uint id, float lambda_nm) {
    return id == FILM_NO_SPECTRUM ? 0.0 : spectrum_eval(id, lambda_nm);
}

// Complex index n + iκ stored as the (n, κ) spectrum-index pair at spectra[p], spectra[p + 1].
vec2 film_index_at(uint p, float lambda_nm) {
    return vec2(spectrum_eval(floatBitsToUint(spectra[p]), lambda_nm),
                film_spectrum_or_zero(floatBitsToUint(spectra[p + 1u]), lambda_nm));
}

// Medium m = 0 … N+1 of the stack as seen by the incoming light (see DIRECTION OF LIGHT):
// its complex index and (layers only, 0 otherwise) its thickness in nm.
vec2 film_medium(uint off, uint N, uint m, bool from_substrate, float eta_ambient, float lambda_nm,
                 out float d_nm) {
    d_nm = 0.0;
    uint orig = from_substrate ? N + 1u - m : m;  // index in the packed (ambient-first) order
    if (orig == 0u) return vec2(eta_ambient, 0.0);
    if (orig == N + 1u) return film_index_at(off + 1u + 3u * N, lambda_nm);
    uint p = off + 1u + 3u * (orig - 1u);
    d_nm = spectra[p];
    return film_index_at(p + 1u, lambda_nm);
}

// q = √(η² − η₀² sin²θ₀), as √((η − η₀)(η + η₀) + (η₀ c₀)²) so that η = η₀ gives q = η₀ c₀
// exactly (full precision near grazing incidence); branch Im q ≥ 0.
vec2 film_q(vec2 eta, float eta0, float q0) {
    vec2 z = c_mul(eta - vec2(eta0, 0.0), eta + vec2(eta0, 0.0)) + vec2(q0 * q0, 0.0);
    vec2 q = c_sqrt(z);
    return q.y < 0.0 ? -q : q;
}

// Interface amplitudes from medium a into medium b (s and p); the limit r = 0, t = 1 where
// both q vanish (index-matched grazing incidence).
void film_interface(vec2 eta_a, vec2 qa, vec2 eta_b, vec2 qb,
                    out vec2 rs, out vec2 ts, out vec2 rp, out vec2 tp) {
    vec2 ds = qa + qb;
    vec2 ea2 = c_mul(eta_a, eta_a), eb2 = c_mul(eta_b, eta_b);
    vec2 pa = c_mul(eb2, qa), pb = c_mul(ea2, qb);
    vec2 dp = pa + pb;
    rs = c_abs2(ds) > 1e-30 ? c_div(qa - qb, ds) : vec2(0.0);
    ts = c_abs2(ds) > 1e-30 ? c_div(2.0 * qa, ds) : vec2(1.0, 0.0);
    rp = c_abs2(dp) > 1e-30 ? c_div(pa - pb, dp) : vec2(0.0);
    tp = c_abs2(dp) > 1e-30 ? c_div(2.0 * c_mul(c_mul(eta_a, eta_b), qa), dp) : vec2(1.0, 0.0);
}

// One Airy step: the stack below (r, t) seen through the layer phase e = e^{iδ} from the
// interface (ri, ti) above it.
void film_airy_step(vec2 ri, vec2 ti, vec2 e, inout vec2 r, inout vec2 t) {
    vec2 e2 = c_mul(e, e);
    vec2 re2 = c_mul(r, e2);
    vec2 den = vec2(1.0, 0.0) + c_mul(ri, re2);
    r = c_div(ri + re2, den);
    t = c_div(c_mul(c_mul(ti, t), e), den);
}

// r_s, r_p, t_s, t_p and the power transmittances of the stack at `off` (§6.5), light incident
// at cosine cos_i ∈ [0, 1] from the incidence medium (see DIRECTION OF LIGHT), every layer
// thickness scaled by d_scale (thickness noise; 1 = as packed, bit-exact).
// rough_base (coated rough base, glsl/bsdf/coated_rough.glsl; forward only): the substrate is a
// rough conductor of rms height base_sigma_um. Its interface amplitudes r carry the Debye–Waller
// factor √α = exp(−½(2 k_v σ_h Re q_a)²) of the medium a just above it (the coherent reflection
// of a rough interface, §6.4 α in amplitude form), and t := 1 with the exit medium := a, so that
// t_s, t_p, T_s, T_p are the downward wave and its power flux arriving at the base (the field
// that the base scatters), including every reflection between the base and the layers.
FilmAmplitudes film_amplitudes_ext(uint off, float lambda_nm, float cos_i, float eta_ambient,
                                   bool from_substrate, float d_scale, bool rough_base, float base_sigma_um) {
    float ci = clamp(cos_i, 0.0, 1.0);
    uint N = film_layer_count(off);
    float d_unused;
    float eta0 = film_medium(off, N, 0u, from_substrate, eta_ambient, lambda_nm, d_unused).x;
    float q0 = eta0 * ci;
    float kv = FILM_TWO_PI / lambda_nm;

    FilmAmplitudes f;
    f.eta_in = eta0;
    float d_b;
    vec2 eta_b = film_medium(off, N, N + 1u, from_substrate, eta_ambient, lambda_nm, d_b);
    vec2 q_b = film_q(eta_b, eta0, q0);
    f.eta_out = eta_b;
    vec2 q_exit = q_b, eta_exit = eta_b;
    vec2 e_b = vec2(1.0, 0.0);  // e^{iδ} of the layer below the next interface
    bool have = false;
    // From the substrate upward: interface (m → b) for m = N … 0, skipping zero-thickness layers.
    for (uint k = 0u; k <= N; k++) {
        uint m = N - k;
        float d_a;
        vec2 eta_a = m == 0u ? vec2(eta0, 0.0)
                             : film_medium(off, N, m, from_substrate, eta_ambient, lambda_nm, d_a);
        d_a *= d_scale;
        if (m == 0u) d_a = 0.0;
        if (m > 0u && !(d_a > 0.0)) continue;
        vec2 q_a = m == 0u ? vec2(q0, 0.0) : film_q(eta_a, eta0, q0);
        vec2 ris, tis, rip, tip;
        film_interface(eta_a, q_a, eta_b, q_b, ris, tis, rip, tip);
        if (!have) {
            if (rough_base) {
                float x = 2.0 * (FILM_TWO_PI / (lambda_nm * 1e-3)) * base_sigma_um * q_a.x;
                float sa = exp(-0.5 * min(x * x, 80.0));
                ris *= sa;
                rip *= sa;
                tis = vec2(1.0, 0.0);
                tip = vec2(1.0, 0.0);
                q_exit = q_a;
                eta_exit = eta_a;
                f.eta_out = eta_a;
            }
            f.rs = ris; f.ts = tis; f.rp = rip; f.tp = tip;
            have = true;
        } else {
            film_airy_step(ris, tis, e_b, f.rs, f.ts);
            film_airy_step(rip, tip, e_b, f.rp, f.tp);
        }
        // e^{iδ_a} = e^{−Im δ} (cos Re δ, sin Re δ), Im δ ≥ 0: |e| ≤ 1, underflows to 0 at worst.
        vec2 delta = (kv * d_a) * q_a;
        e_b = exp(-delta.y) * c_exp_i(delta.x);
        eta_b = eta_a;
        q_b = q_a;
    }
    // Power factors (§6.5): Re(η c)_exit / Re(η c)_0 with η c = q; p uses η conj(c) = η q*/η*.
    // Zero at grazing incidence (q0 = 0, where t = 0 too) and for an evanescent exit medium.
    if (q0 > 0.0) {
        f.Ts = max(0.0, q_exit.x) / q0 * c_abs2(f.ts);
        vec2 fp = c_div(c_mul(eta_exit, c_conj(q_exit)), c_conj(eta_exit));
        f.Tp = max(0.0, fp.x) / q0 * c_abs2(f.tp);
    } else {
        f.Ts = 0.0;
        f.Tp = 0.0;
    }
    return f;
}

FilmAmplitudes film_amplitudes(uint off, float lambda_nm, float cos_i, float eta_ambient,
                               bool from_substrate) {
    return film_amplitudes_ext(off, lambda_nm, cos_i, eta_ambient, from_substrate, 1.0, false, 0.0);
}

// Delta reflection Mueller matrix M_R = M(r_s, r_p) (§3.2) in the §1.4 frames of d_in and the
// mirror direction d_out; M₀₀ = ½(R_s + R_p).
mat4 film_reflection_mueller(FilmAmplitudes f) { return mueller_from_amplitudes(f.rs, f.rp); }

// Delta transmission Mueller matrix in radiance form (§3.2), light from the incidence medium
// into the exit medium (the substrate, or the ambient medium again for a free-standing film, or
// the ambient medium when from_substrate): (η_out/η_in)² · M(t_s √f_s, t_p √f_p) with the power
// factors f = T/|t|², i.e. (η_out/η_in)² · [[½(T_s+T_p), ½(T_s−T_p), 0, 0], …] with
// C + iD = √(T_s T_p) · t_s t_p*/|t_s t_p|. For a free-standing film η_out = η_in and M₀₀ = ½(T_s + T_p).
// Meaningful for a transparent exit medium (for complex η the radiance prefactor uses (Re η)²,
// as fresnel_transmission_mueller does).
mat4 film_transmission_mueller(FilmAmplitudes f) {
    float as = c_abs2(f.ts), ap = c_abs2(f.tp);
    vec2 ts = as > 0.0 ? f.ts * sqrt(f.Ts / as) : vec2(0.0);
    vec2 tp = ap > 0.0 ? f.tp * sqrt(f.Tp / ap) : vec2(0.0);
    float ratio = f.eta_out.x / f.eta_in;
    return (ratio * ratio) * mueller_from_amplitudes(ts, tp);
}

// Lateral shift of successive internal orders of a single (transparent) film, in µm, projected
// on the exit beam's p axis: v_p = Δ cos θ₀ with Δ = 2 d tan θ₁ (§6.5 partially-coherent film);
// μ₁ = exp(−½ vᵀ Θ⁻¹ v) with v = (0, v_p) is the caller's (it owns Θ).
float film_pc_shift_um(uint off, float lambda_nm, float cos_i, float eta_ambient) {
    float ci = clamp(cos_i, 0.0, 1.0);
    float d_nm;
    vec2 eta1 = film_medium(off, 1u, 1u, false, eta_ambient, lambda_nm, d_nm);
    float q0 = eta_ambient * ci;
    float s = eta_ambient * sqrt(max(0.0, (1.0 - ci) * (1.0 + ci)));  // η₀ sin θ₀
    vec2 q1 = film_q(eta1, eta_ambient, q0);                              // η₁ cos θ₁
    return q1.x > 0.0 ? 2.0e-3 * d_nm * (s / q1.x) * ci : 0.0;
}

// Partially-coherent single film, reflection (§6.5 [D]): orders a₀ = r₀₁,
// a_m = t₀₁ t₁₀ r₁₂^m r₁₀^{m−1} e^{2imβ} (m = 1 … nord), β = k_v q₁ d, and
// X_ab = Σ_{m,m′} a_m^{(a)} conj(a_m′^{(b)}) μ₁^{(m−m′)²}; returns
// M_pc = [[½(X_ss+X_pp), ½(X_ss−X_pp), 0, 0], [½(X_ss−X_pp), ½(X_ss+X_pp), 0, 0],
//         [0, 0, Re X_sp, Im X_sp], [0, 0, −Im X_sp, Re X_sp]].
// Uses layer 1 of the stack at `off` and its substrate (N must be 1), light from the ambient
// side. μ₁ = 1 gives Airy (M(r_s, r_p) up to the order-nord truncation, |r₁₀ r₁₂|^{nord+1}),
// μ₁ = 0 the incoherent slab. Recommended nord = 16.
mat4 film_pc_reflection_mueller(uint off, float lambda_nm, float cos_i, float eta_ambient,
                                float mu1, uint nord) {
    float ci = clamp(cos_i, 0.0, 1.0);
    float d_nm, d2;
    vec2 eta1 = film_medium(off, 1u, 1u, false, eta_ambient, lambda_nm, d_nm);
    vec2 eta2 = film_medium(off, 1u, 2u, false, eta_ambient, lambda_nm, d2);
    vec2 eta0 = vec2(eta_ambient, 0.0);
    vec2 q0 = vec2(eta_ambient * ci, 0.0);
    vec2 q1 = film_q(eta1, eta_ambient, q0.x), q2 = film_q(eta2, eta_ambient, q0.x);
    vec2 r01s, t01s, r01p, t01p, r10s, t10s, r10p, t10p, r12s, t12s, r12p, t12p;
    film_interface(eta0, q0, eta1, q1, r01s, t01s, r01p, t01p);
    film_interface(eta1, q1, eta0, q0, r10s, t10s, r10p, t10p);
    film_interface(eta1, q1, eta2, q2, r12s, t12s, r12p, t12p);
    vec2 delta = (FILM_TWO_PI / lambda_nm * d_nm) * q1;
    vec2 e = exp(-delta.y) * c_exp_i(delta.x);
    vec2 e2 = c_mul(e, e);
    // a_{m+1} = a_m · g with g = r₁₂ r₁₀ e^{2iβ}; a₁ = t₀₁ t₁₀ r₁₂ e^{2iβ}.
    vec2 gs = c_mul(c_mul(r12s, r10s), e2), gp = c_mul(c_mul(r12p, r10p), e2);
    vec2 a1s = c_mul(c_mul(t01s, t10s), c_mul(r12s, e2));
    vec2 a1p = c_mul(c_mul(t01p, t10p), c_mul(r12p, e2));
    float lmu = mu1 > 0.0 ? log2(min(mu1, 1.0)) : 0.0;
    vec2 xss = vec2(0.0), xpp = vec2(0.0), xsp = vec2(0.0);
    vec2 as = r01s, ap = r01p;
    for (uint m = 0u; m <= nord; m++) {
        vec2 bs = r01s, bp = r01p;
        for (uint n = 0u; n <= nord; n++) {
            int dm = int(m) - int(n);
            float w = dm == 0 ? 1.0 : (mu1 > 0.0 ? exp2(float(dm * dm) * lmu) : 0.0);
            xss += w * c_mul(as, c_conj(bs));
            xpp += w * c_mul(ap, c_conj(bp));
            xsp += w * c_mul(as, c_conj(bp));
            bs = n == 0u ? a1s : c_mul(bs, gs);
            bp = n == 0u ? a1p : c_mul(bp, gp);
        }
        as = m == 0u ? a1s : c_mul(as, gs);
        ap = m == 0u ? a1p : c_mul(ap, gp);
    }
    float A = 0.5 * (xss.x + xpp.x), B = 0.5 * (xss.x - xpp.x);
    // Columns (fresnel.glsl MATRIX LAYOUT): element (2,3) = Im X_sp, (3,2) = −Im X_sp.
    return mat4(vec4(A, B, 0.0, 0.0),
                vec4(B, A, 0.0, 0.0),
                vec4(0.0, 0.0, xsp.x, -xsp.y),
                vec4(0.0, 0.0, xsp.y, xsp.x));
}

// The classical (incoherent) counterpart for ray-optics mode: intensities instead of amplitudes,
// the same stack, incidence and interfaces. Each layer adds its reflections in power, with the
// round-trip absorption A² = e^{−4 Im δ}: from the substrate upward, per polarization,
//   R ← R_ab + T_ab T_ba A² R / (1 − R_ba A² R),   T ← T_ab A T / (1 − R_ba A² R).
// Returns (R_s, R_p, T_s, T_p); R + T = 1 for lossless stacks, and a single film gives the
// incoherent slab of §6.5. Layer thicknesses are scaled by d_scale (as film_amplitudes_ext).
// to_base (coated rough base, ray-optics): the substrate interface is replaced by a perfect
// absorber (R = 0, T = 1 into the medium just above the base): R is the layers' own reflection
// and T the power reaching the base, where the classical microfacet lobe takes it over.
vec4 film_incoherent_powers_ext(uint off, float lambda_nm, float cos_i, float eta_ambient, bool from_substrate,
                                float d_scale, bool to_base) {
    float ci = clamp(cos_i, 0.0, 1.0);
    uint N = film_layer_count(off);
    float d_unused;
    float eta0 = film_medium(off, N, 0u, from_substrate, eta_ambient, lambda_nm, d_unused).x;
    float q0 = eta0 * ci;
    float kv = FILM_TWO_PI / lambda_nm;
    float d_b;
    vec2 eta_b = film_medium(off, N, N + 1u, from_substrate, eta_ambient, lambda_nm, d_b);
    vec2 q_b = film_q(eta_b, eta0, q0);
    vec4 P = vec4(0.0);  // (R_s, R_p, T_s, T_p) of the stack below the current interface
    float a_b = 1.0;     // one-pass power transmission of the layer below
    bool have = false;
    for (uint k = 0u; k <= N; k++) {
        uint m = N - k;
        float d_a;
        vec2 eta_a = m == 0u ? vec2(eta0, 0.0)
                             : film_medium(off, N, m, from_substrate, eta_ambient, lambda_nm, d_a);
        d_a *= d_scale;
        if (m == 0u) d_a = 0.0;
        if (m > 0u && !(d_a > 0.0)) continue;
        vec2 q_a = m == 0u ? vec2(q0, 0.0) : film_q(eta_a, eta0, q0);
        if (!have && to_base) {
            P = vec4(0.0, 0.0, 1.0, 1.0);
            have = true;
            a_b = exp(-2.0 * kv * d_a * q_a.y);
            eta_b = eta_a;
            q_b = q_a;
            continue;
        }
        vec2 rs, ts, rp, tp, rs2, ts2, rp2, tp2;
        film_interface(eta_a, q_a, eta_b, q_b, rs, ts, rp, tp);
        film_interface(eta_b, q_b, eta_a, q_a, rs2, ts2, rp2, tp2);
        // Power transmittances across the interface, both ways (s: Re q; p: Re(η q*/η*)).
        vec2 fa = c_div(c_mul(eta_a, c_conj(q_a)), c_conj(eta_a));
        vec2 fb = c_div(c_mul(eta_b, c_conj(q_b)), c_conj(eta_b));
        float Tab_s = q_a.x > 0.0 ? max(q_b.x, 0.0) / q_a.x * c_abs2(ts) : 0.0;
        float Tba_s = q_b.x > 0.0 ? max(q_a.x, 0.0) / q_b.x * c_abs2(ts2) : 0.0;
        float Tab_p = fa.x > 0.0 ? max(fb.x, 0.0) / fa.x * c_abs2(tp) : 0.0;
        float Tba_p = fb.x > 0.0 ? max(fa.x, 0.0) / fb.x * c_abs2(tp2) : 0.0;
        vec2 Rab = vec2(c_abs2(rs), c_abs2(rp)), Rba = vec2(c_abs2(rs2), c_abs2(rp2));
        vec2 Tab = vec2(Tab_s, Tab_p), Tba = vec2(Tba_s, Tba_p);
        if (!have) {
            P = vec4(Rab, Tab);
            have = true;
        } else {
            float a2 = a_b * a_b;
            vec2 den = max(vec2(1.0) - Rba * a2 * P.xy, vec2(1e-12));
            vec2 R = Rab + Tab * Tba * a2 * P.xy / den;
            vec2 T = Tab * a_b * P.zw / den;
            P = vec4(R, T);
        }
        a_b = exp(-2.0 * kv * d_a * q_a.y);
        eta_b = eta_a;
        q_b = q_a;
    }
    return clamp(P, 0.0, 1.0);
}

vec4 film_incoherent_powers(uint off, float lambda_nm, float cos_i, float eta_ambient, bool from_substrate) {
    return film_incoherent_powers_ext(off, lambda_nm, cos_i, eta_ambient, from_substrate, 1.0, false);
}

// A non-retarding Mueller matrix with power reflectances (or transmittances) x_s, x_p.
mat4 film_power_mueller(float xs, float xp) {
    float a = 0.5 * (xs + xp), b = 0.5 * (xs - xp), c = sqrt(max(xs * xp, 0.0));
    return mat4(vec4(a, b, 0.0, 0.0), vec4(b, a, 0.0, 0.0), vec4(0.0, 0.0, c, 0.0), vec4(0.0, 0.0, 0.0, c));
}
#endif
