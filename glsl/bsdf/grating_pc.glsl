// pc-sampling's widened grating orders (docs/PHYSICS.md §6.6 "Partially-coherent form", §5.5): under
// pc-sampling's global coherence bound every order (m, n) of a reflective grating, bare or
// coated, becomes a Gaussian lobe in direction cosines,
//     f_pc(ω_i, ω_o) = Σ_mn ê_mn M_mn · N₂(ω_i,xy + ω_o,xy − s_mn ; σ² I)    [sr⁻¹],
// s_mn = m (λ_v/Λ) ĝ + n (λ_v/Λ₂) ĝ₂ the order's tangential shift in the air (the coat's n_c
// cancels, coated_grating.glsl), so ∫ f_pc cos θ_i dω_i = Σ ê_mn M_mn (unit Jacobian ω_i,xy ↦ ω_o,xy).
// σ² = Σ_surf / k² = C_src Ω_g / (4π²): the global bound's width at normal incidence [A: isotropic in
// the surface's direction cosines; the incident-frame form diag(1, cos²θ) of grating_pc_sigma_dc
// would narrow the plane-of-incidence axis at grazing, and its density is unbounded there]. It is
// λ-independent: 2.56° at the defaults Ω_g = 0.025 sr, C_src = π (1.44° at C_src = 1).
//
// The uncoated lobes share one Fresnel matrix, M_R at the half vector of (ω_i, ω_o), so
// f_pc = G M_R with G = Σ ê_mn(λ, ω_i) N₂. The coated lobes are the composite Mueller matrix of
// coated_grating_mueller at the actual (ω_i, ω_o) per order; the coat's top reflection rides on
// the widened (0, 0) lobe [A: it is a flat-surface reflection, widened with the order it shares].
// A bare grating runs the coated code at n_c = 1, which is f_pc = G M_R (one inlined copy of the
// order loops per kernel; grating_pc_gain stays as the test kernels' reference for G).
//
// Sampling (backward): the order from the coherent sampler (grating_bsdf_sample, pmf p_mn with
// the λ₀-robust P(0, 0)), then ω_i,xy = ω_i,mn,xy + σ z, z ~ N(0, I); the solid-angle pdf is
//     p(ω_i) = cos θ_i · Σ_mn p_mn N₂(ω_i,xy − ω_i,mn,xy(ω_o) ; σ² I).
// Only orders within GRATING_PC_REACH σ of the pair are summed (exp(−½ 6.5²) = 7e-10), at most
// ±GRATING_PC_MAX_WINDOW about the nearest one on each axis (loop bound; lavapipe's loop cap,
// grating.glsl).
// Local frame as in grating.glsl: z = normal, ω_i, ω_o in the air (z > 0), pointing away.
#ifndef GLINT_BSDF_GRATING_PC_GLSL
#define GLINT_BSDF_GRATING_PC_GLSL
#include "bsdf/grating.glsl"
#include "bsdf/coated_grating.glsl"

#define GRATING_PC_REACH 6.5
#define GRATING_PC_MAX_WINDOW 8

// The widened lobes' direction-cosine variance σ² per axis from the bound's diffusivity C_src Ω_g
// (Θ_g = λ²/(C_src Ω_g), Σ_surf = Θ_g⁻¹, k = 2π/λ).
float grating_pc_variance(float bound_diffusivity) { return bound_diffusivity / (4.0 * PI * PI); }

// Normalised isotropic 2D Gaussian density N₂(d; var I).
float grating_pc_gauss(vec2 d, float var) { return exp(-0.5 * dot(d, d) / var) / (TWO_PI * var); }

// The orders (m, n) whose lobe can reach the pair: m ∈ [lo.x, hi.x], n ∈ [lo.y, hi.y] with
// c = ω_i,xy + ω_o,xy ≈ s_mn. The order coordinates of c come from the dual basis of the axes'
// shifts (one axis: m = c·ĝ Λ/λ); each window is ±GRATING_PC_REACH σ in that coordinate.
void grating_pc_window(Grating gr, float lambda_nm, vec2 c, float var, out ivec2 lo, out ivec2 hi) {
    float lam_um = lambda_nm * 1e-3;
    vec2 a1 = (lam_um / gr.a1.period_um) * gr.a1.g;
    float reach = GRATING_PC_REACH * sqrt(var);
    vec2 mc, half_width;
    if (grating_crossed(gr)) {
        vec2 a2 = (lam_um / gr.a2.period_um) * gr.a2.g;
        float det = a1.x * a2.y - a1.y * a2.x;
        if (abs(det) < 1e-12) det = 1e-12;
        // Rows of [a1 a2]⁻¹.
        vec2 r1 = vec2(a2.y, -a2.x) / det, r2 = vec2(-a1.y, a1.x) / det;
        mc = vec2(dot(r1, c), dot(r2, c));
        half_width = reach * vec2(length(r1), length(r2));
    } else {
        float l = length(a1);
        mc = vec2(dot(c, a1) / (l * l), 0.0);
        half_width = vec2(reach / l, 0.0);
    }
    half_width = min(half_width, vec2(float(GRATING_PC_MAX_WINDOW)));
    lo = ivec2(ceil(mc - half_width));
    hi = ivec2(floor(mc + half_width));
    if (!grating_crossed(gr)) {
        lo.y = 0;
        hi.y = 0;
    }
    lo = max(lo, ivec2(-GRATING_MAX_ORDER));
    hi = min(hi, ivec2(GRATING_MAX_ORDER));
}

// G = Σ_mn ê_mn(λ, ω_i) N₂(ω_i,xy + ω_o,xy − s_mn) of the uncoated grating (sr⁻¹).
float grating_pc_gain(Grating gr, float lambda_nm, vec3 wo, vec3 wi, float var) {
    vec2 c = wi.xy + wo.xy;
    ivec2 lo, hi;
    grating_pc_window(gr, lambda_nm, c, var, lo, hi);
    float g = 0.0;
    for (int m = lo.x; m <= hi.x; m++) {
        for (int n = lo.y; n <= hi.y; n++) {
            ivec2 mn = ivec2(m, n);
            float w = grating_pc_gauss(c - grating_order_shift(gr, lambda_nm, mn), var);
            if (w > 0.0) g += w * grating_efficiency(gr, lambda_nm, 1.0, 1.0, false, wi, mn);
        }
    }
    return g;
}

// The widened lobes' Mueller matrix (sr⁻¹, no cosine) in the interaction frames with the s axis
// s_axis (local), bare or coated (nc: the coat's index; ≤ 0 or 1 for none).
mat4 grating_pc_mueller(Grating gr, float lambda_nm, float nc, vec2 eta, vec3 wo, vec3 wi, vec3 s_axis, float var) {
    if (!(wo.z > 0.0) || !(wi.z > 0.0)) return mat4(0.0);
    if (!(nc > 0.0)) nc = 1.0;  // bare: the coat's code at n_c = 1 (grating_coat_or_air)
    vec2 c = wi.xy + wo.xy;
    ivec2 lo, hi;
    grating_pc_window(gr, lambda_nm, c, var, lo, hi);
    mat4 M = mat4(0.0);
    for (int m = lo.x; m <= hi.x; m++) {
        for (int n = lo.y; n <= hi.y; n++) {
            ivec2 mn = ivec2(m, n);
            float w = grating_pc_gauss(c - grating_order_shift(gr, lambda_nm, mn), var);
            if (w > 0.0) M += w * coated_grating_mueller(gr, lambda_nm, nc, eta, wo, wi, mn, s_axis, false);
        }
    }
    return M;
}

// The order mixture Σ p_mn N_mn of a pmf with P(0, 0) = p0 and the others (1 − p0) b_mn/(S − b₀₀):
// p0 N0 + (1 − p0) A/(S − b₀₀), N0 = N₂ of (0, 0) and A = Σ_{mn ≠ 00} b_mn N_mn (the rule of
// grating_order_pmf_from and coated_grating_pmf_from; p0 = 0 where b₀₀ = 0).
float grating_pc_order_mixture(float p0, float N0, float A, float S, float b0) {
    float rest = S - b0;
    return p0 * N0 + (rest > 0.0 ? (1.0 - p0) * A / rest : 0.0);
}

// Solid-angle pdf of the widened backward sampler (header). pmf_mn: the coherent sampler's pmf of
// each order for ω_o, from its S(ω_o), b₀₀ and P(0, 0) (coated_grating.glsl; bare: n_c = 1).
float grating_pc_pdf(Grating gr, float lambda_nm, float nc, vec3 wo, vec3 wi, float var) {
    if (!(wo.z > 0.0) || !(wi.z > 0.0)) return 0.0;
    if (!(nc > 0.0)) nc = 1.0;  // bare: the coat's code at n_c = 1 (grating_coat_or_air)
    // One pass over the orders reaching ω_o (one inlined copy of the order code): S, b₀₀ and
    // A = Σ_{mn ≠ 00} N₂(c − s_mn) b_mn, then Σ p_mn N₂ = N₂(c) p₀ + (1 − p₀) A/(S − b₀₀)
    // (coated_grating_pmf_from). Every reachable order is summed; the Gaussian vanishes beyond
    // the window of grating_pc_window.
    vec2 c = wi.xy + wo.xy;
    vec3 woc = coated_grating_into_coat(wo, nc);
    ivec2 mr = grating_m_range(gr, lambda_nm, nc, nc, woc);
    float S = 0.0, b0 = 0.0, A = 0.0;
    for (int m = mr.x; m <= mr.y; m++) {
        ivec2 nr = grating_n_range(gr, lambda_nm, nc, nc, woc, m);
        for (int n = nr.x; n <= nr.y; n++) {
            ivec2 mn = ivec2(m, n);
            vec3 wi_m;
            float b = coated_grating_backward_b(gr, lambda_nm, nc, wo, mn, wi_m);
            S += b;
            if (grating_order_dispersive(mn)) {
                A += grating_pc_gauss(c - grating_order_shift(gr, lambda_nm, mn), var) * b;
            } else {
                b0 = b;
            }
        }
    }
    float p0 = coated_grating_p0(b0, S, coated_grating_top_reflectance(wo.z, nc));
    return grating_pc_order_mixture(p0, grating_pc_gauss(c, var), A, S, b0) * wi.z;
}

// Perturbs the coherent sampler's ω_i,mn by σ z (u ∈ [0, 1)²: Box–Muller). False if the result
// leaves the hemisphere.
bool grating_pc_perturb(vec3 wi_m, vec2 u, float var, out vec3 wi) {
    float r = sqrt(-2.0 * var * log(max(1.0 - u.x, 1e-30)));
    float ph = TWO_PI * u.y;
    vec2 xy = wi_m.xy + r * vec2(cos(ph), sin(ph));
    float z2 = 1.0 - dot(xy, xy);
    wi = vec3(xy, sqrt(max(z2, 0.0)));
    return z2 > 0.0;
}
#endif
