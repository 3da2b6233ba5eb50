// Diffraction-grating building blocks (docs/PHYSICS.md §6.6; directions §6.6, dispersive flag §2.2,
// coherence widening §5.5): order directions from the vector grating equation, scalar
// thin-phase-screen efficiencies of sinusoidal / rectangular / triangular / sawtooth profiles,
// renormalisation over the propagating orders, backward (camera-side) and light-side order
// sampling with their pmfs, and the order's Fresnel factor as a FresnelLobe.
//
// Local frame: z = normal, ω_i (toward the light) and ω_o (toward the camera) point AWAY from
// the surface. λ_v in nm (vacuum), periods and heights in µm. A grating has one or two axes
// (ĝ unit tangent vector in the xy plane, period Λ); the second axis is used when its period is
// > 0 (crossed, separable: e_mn = e_m⁽¹⁾ e_n⁽²⁾). Orders are ivec2(m, n); n = 0 for 1D.
//
// Media: η_i on the ω_i side, η_o on the ω_o side (η_o = η_i for reflection). The vector grating
// equation in both cases (§6.6):
//     η_o ω_o,xy = −η_i ω_i,xy + m (λ_v/Λ) ĝ + n (λ_v/Λ₂) ĝ₂,   ω_o,z = ±√(1 − |ω_o,xy|²)
// (+ for reflection, − for transmission); reflection reduces to ω_o,xy = −ω_i,xy + m λ_v/(η_iΛ) ĝ.
// The map is symmetric, so the backward direction ω_i,m(ω_o) swaps the roles of the two sides.
// An order propagates iff |ω_xy|² ≤ 1 (+ GRATING_PROP_EPS, so that the mirror of a grazing but
// normalised f32 direction still counts as propagating).
//
// Phase (§6.6, e^{−iωt}): the profile p(u) ∈ [0, 1]-scaled by the axis height H imposes
// φ(u) = a · p(u) with the SIGNED phase amplitude
//     reflection:   a = −2 k cos θ_i H,                 k = 2π η_i/λ_v   (≈ −k(cos θ_i + cos θ_o) H)
//     transmission: a = +k_v (η_t |cos θ_t| − η_i cos θ_i) H,  θ_t = the m = 0 (Snell) direction
// Profiles (u = x·ĝ/Λ ∈ [0, 1)):
//     SINUSOIDAL       p = sin 2πu           (H = h_amp)            e_m = J_m(a)²
//     RECTANGULAR      p = 1 on u < f_D       (H = step)             e₀ = 1 − 4f_D(1−f_D)sin²(a/2),
//                                                                    e_m = 4 sin²(a/2) sin²(πm f_D)/(πm)²
//     TRIANGLE         p = 1 − |2u − 1|       (H = peak-to-valley)   |½[e^{iA}sinc A + e^{iB}sinc B]|²,
//                                                                    A,B = (|a| ∓ πm)/2
//     SAWTOOTH_RISING  p = u                                         e_m = sinc²(a/2 − πm)
//     SAWTOOTH_FALLING p = 1 − u                                     e_m = sinc²(a/2 + πm)
// so a reflective rising sawtooth (a = −Φ) blazes m_B = −Φ/2π (facet normals tilt toward −ĝ) and a
// transmissive one into η_t > η_i blazes toward +ĝ (§6.6, grating.py §6).
#ifndef GLINT_BSDF_GRATING_GLSL
#define GLINT_BSDF_GRATING_GLSL
#include "common/math.glsl"
#include "polar/fresnel.glsl"

#define GRATING_SINUSOIDAL 0u
#define GRATING_RECTANGULAR 1u
#define GRATING_TRIANGLE 2u
#define GRATING_SAWTOOTH_RISING 3u
#define GRATING_SAWTOOTH_FALLING 4u

// Largest |order| considered on each axis (bounds every loop; ±256 orders cover Λ/λ up to
// ~128 in air). Orders beyond are treated as absent.
#define GRATING_MAX_ORDER 256
#define GRATING_PROP_EPS 1e-6
// Crossed gratings keep each axis' efficiencies for one ω_i in a local array (one Miller pass per
// axis instead of one per order); |order| ≤ GRATING_CROSSED_MAX_ORDER per axis (Λ/λ up to ~16 in
// air), orders beyond are treated as absent. Why: lavapipe (Mesa 22.3 gallivm) caps the loop
// iterations of one shader invocation batch at 65535 in total, for all loops together
// (LP_MAX_TGSI_LOOP_ITERATIONS); past it every loop exits after one pass. The per-order Miller
// passes of the crossed renormaliser (orders² × Bessel length) ran past it at grazing incidence
// and deep grooves, and the sampler then found "no order" (tests/it/grating/mod.rs
// grazing_crossed_sampling).
#define GRATING_CROSSED_MAX_ORDER 32
#define GRATING_CROSSED_SLOTS 65

struct GratingAxis {
    vec2 g;           // unit grating vector in the tangent plane
    float period_um;  // Λ; ≤ 0 disables the axis (only for the second one)
    float height_um;  // H: h_amp (sinusoid), step (rect), peak-to-valley (triangle, sawtooth)
    uint profile;     // GRATING_*
    float duty;       // f_D of the rectangular profile
};

struct Grating {
    GratingAxis a1;
    GratingAxis a2;   // crossed grating when a2.period_um > 0
};

// Crossed (2D) orders exist only in pipelines specialized with SPEC_FEATURE_CROSSED_GRATING
// (src/layout.rs) and in kernels that define GLINT_GRATING_CROSSED (glsl/tests/grating.comp):
// the crossed order loops and local arrays more than double the render kernels' cold lavapipe
// compile time.
bool grating_crossed(Grating gr) {
#ifdef GLINT_GRATING_CROSSED
    bool carried = true;
#else
    bool carried = (SPEC_FEATURES & SPEC_FEATURE_CROSSED_GRATING) != 0u;
#endif
    return carried && gr.a2.period_um > 0.0;
}

// The dispersive flag of §2.2: every order other than (0, 0) has a λ-dependent direction.
bool grating_order_dispersive(ivec2 mn) { return mn.x != 0 || mn.y != 0; }

bool grating_propagates(vec2 xy) { return dot(xy, xy) <= 1.0 + GRATING_PROP_EPS; }

// ---------------------------------------------------------------------------------------------
// Directions.

// Tangential wavevector offset of order (m, n) in units of k_v: m (λ_v/Λ) ĝ + n (λ_v/Λ₂) ĝ₂.
vec2 grating_order_shift(Grating gr, float lambda_nm, ivec2 mn) {
    float lam_um = lambda_nm * 1e-3;
    vec2 s = float(mn.x) * (lam_um / gr.a1.period_um) * gr.a1.g;
    if (grating_crossed(gr) && mn.y != 0) s += float(mn.y) * (lam_um / gr.a2.period_um) * gr.a2.g;
    return s;
}

// Tangential part on the far side: (−η_near w_xy + shift)/η_far.
vec2 grating_order_xy(Grating gr, float lambda_nm, float eta_near, float eta_far, vec3 w, ivec2 mn) {
    return (grating_order_shift(gr, lambda_nm, mn) - eta_near * w.xy) / eta_far;
}

// Direction of order (m, n) leaving on the far side (z > 0 for reflection, z < 0 for
// transmission), from w on the near side. Returns false (and w_out = 0) if evanescent.
// Forward: w = ω_i, η_near = η_i, η_far = η_o. Backward (ω_i,m from ω_o): w = ω_o, η_near = η_o,
// η_far = η_i, and `transmit` flips the side exactly as forward.
bool grating_order_direction(Grating gr, float lambda_nm, float eta_near, float eta_far, bool transmit,
                             vec3 w, ivec2 mn, out vec3 w_out) {
    vec2 shift = grating_order_shift(gr, lambda_nm, mn);
    vec2 xy = (shift - eta_near * w.xy) / eta_far;
    if (!grating_propagates(xy)) {
        w_out = vec3(0.0);
        return false;
    }
    // η_far² z² = η_far² − |shift − η_near w_xy|², expanded with |w_xy|² = 1 − w_z² so that it
    // keeps full f32 precision near grazing (order 0 in reflection gives z = |w_z| exactly,
    // where 1 − |xy|² rounds to 0 below ~0.02° elevation).
    float num = (eta_far - eta_near) * (eta_far + eta_near) + eta_near * eta_near * w.z * w.z +
                dot(shift, 2.0 * eta_near * w.xy - shift);
    float z = sqrt(max(0.0, num)) / eta_far;
    // The near direction's side decides the far side: reflection keeps the sign of w.z.
    float side = (w.z >= 0.0 ? 1.0 : -1.0) * (transmit ? -1.0 : 1.0);
    w_out = vec3(xy, side * z);
    return true;
}

// Range [lo, hi] of integers t with |c + t s|² ≤ 1 (+eps); empty (lo > hi) if none. The float
// bounds are corrected against the direct test so that the range agrees with grating_propagates.
ivec2 grating_line_range(vec2 c, vec2 s) {
    float s2 = dot(s, s);
    if (!(s2 > 0.0)) return grating_propagates(c) ? ivec2(0, 0) : ivec2(1, 0);
    float b = dot(c, s) / s2;
    float disc = b * b - (dot(c, c) - 1.0 - GRATING_PROP_EPS) / s2;
    if (disc < 0.0) {
        int t = int(round(-b));
        return grating_propagates(c + float(t) * s) ? ivec2(t, t) : ivec2(1, 0);
    }
    float r = sqrt(disc);
    float flo = clamp(-b - r, -float(GRATING_MAX_ORDER) - 1.0, float(GRATING_MAX_ORDER) + 1.0);
    float fhi = clamp(-b + r, -float(GRATING_MAX_ORDER) - 1.0, float(GRATING_MAX_ORDER) + 1.0);
    int lo = int(ceil(flo)), hi = int(floor(fhi));
    if (grating_propagates(c + float(lo - 1) * s)) lo--;
    if (lo <= hi && !grating_propagates(c + float(lo) * s)) lo++;
    if (grating_propagates(c + float(hi + 1) * s)) hi++;
    if (lo <= hi && !grating_propagates(c + float(hi) * s)) hi--;
    return ivec2(max(lo, -GRATING_MAX_ORDER), min(hi, GRATING_MAX_ORDER));
}

// Crossed lattice: the k of every line {c + k s + t ĝ_other} (t real) that meets the unit disk,
// from the lines' distance to the origin along ĝ_other⊥ (clamped to GRATING_CROSSED_MAX_ORDER).
ivec2 grating_lattice_line_range(vec2 c, vec2 s, vec2 g_other) {
    vec2 nrm = vec2(-g_other.y, g_other.x);
    ivec2 r = grating_line_range(vec2(dot(c, nrm), 0.0), vec2(dot(s, nrm), 0.0));
    return ivec2(max(r.x, -GRATING_CROSSED_MAX_ORDER), min(r.y, GRATING_CROSSED_MAX_ORDER));
}

// Propagating range of the first index m. 1D: the orders with |xy| ≤ 1. Crossed: the m whose
// line {xy_m + t ĝ₂ q₂} meets the unit disk (the n range per m is grating_n_range).
ivec2 grating_m_range(Grating gr, float lambda_nm, float eta_near, float eta_far, vec3 w) {
    vec2 c = -eta_near * w.xy / eta_far;
    vec2 s1 = (lambda_nm * 1e-3 / (gr.a1.period_um * eta_far)) * gr.a1.g;
    if (!grating_crossed(gr)) return grating_line_range(c, s1);
    return grating_lattice_line_range(c, s1, gr.a2.g);
}

// The n of every order (m, n) that propagates, whatever m: the n whose line {xy_n + t ĝ₁ q₁}
// meets the unit disk (a superset of the union of the grating_n_range over m; crossed only).
ivec2 grating_n_range_any_m(Grating gr, float lambda_nm, float eta_near, float eta_far, vec3 w) {
    vec2 s2 = (lambda_nm * 1e-3 / (gr.a2.period_um * eta_far)) * gr.a2.g;
    return grating_lattice_line_range(-eta_near * w.xy / eta_far, s2, gr.a1.g);
}

ivec2 grating_n_range(Grating gr, float lambda_nm, float eta_near, float eta_far, vec3 w, int m) {
    if (!grating_crossed(gr)) return ivec2(0, 0);
    vec2 c = grating_order_xy(gr, lambda_nm, eta_near, eta_far, w, ivec2(m, 0));
    vec2 s2 = (lambda_nm * 1e-3 / (gr.a2.period_um * eta_far)) * gr.a2.g;
    ivec2 r = grating_line_range(c, s2);
    return ivec2(max(r.x, -GRATING_CROSSED_MAX_ORDER), min(r.y, GRATING_CROSSED_MAX_ORDER));
}

// ---------------------------------------------------------------------------------------------
// Efficiencies.

// sinc x = sin x / x (series below 1e-3).
float grating_sinc(float x) {
    float ax = abs(x);
    return ax < 1e-3 ? 1.0 - x * x / 6.0 : sin(x) / x;
}

// sinc²(x − π m) with sin²(x − πm) = sin²x, so large m loses no precision in the numerator.
float grating_sinc2_shift(float x, int m) {
    float t = x - PI * float(m);
    if (abs(t) < 0.5) {
        float s = grating_sinc(t);
        return s * s;
    }
    float sx = sin(x);
    return sx * sx / (t * t);
}

// Start index of Miller's backward recurrence for J_0..J_M at x (even; large enough for f32).
int grating_miller_start(float x, int M) {
    float top = max(float(M), x);
    int n = int(top + 12.0 + 4.0 * sqrt(top + 1.0) + 0.5 * x);
    return 2 * ((n + 1) / 2);
}

// One backward Miller pass: returns J_m(x) and, through sum_sq, Σ_{k=lo..hi} J_k(x)² (k of
// either sign, J_{−k}² = J_k²). Normalisation J₀ + 2 Σ J_{2k} = 1. x ≥ 0.
float grating_bessel_pass(float x, int m, int lo, int hi, out float sum_sq) {
    int am = abs(m);
    sum_sq = 0.0;
    if (x < 1e-4) {
        // J₀ ≈ 1 − x²/4, J₁ ≈ x/2, J₂ ≈ x²/8 (J_k² for k ≥ 2 below 1e-17).
        float j0 = 1.0 - 0.25 * x * x, j1 = 0.5 * x, j2 = 0.125 * x * x;
        for (int k = lo; k <= hi; k++) {
            int a = abs(k);
            sum_sq += a == 0 ? j0 * j0 : (a == 1 ? j1 * j1 : (a == 2 ? j2 * j2 : 0.0));
        }
        return am == 0 ? j0 : (am == 1 ? j1 : (am == 2 ? j2 : 0.0));
    }
    int kmax = max(am, max(abs(lo), abs(hi)));
    int n = grating_miller_start(x, kmax);
    float jp = 0.0, j = 1e-20;  // J_{k+1}, J_k (unnormalised)
    float norm = 0.0, acc = 0.0, jm = 0.0;
    float inv_x = 1.0 / x;
    for (int k = n; k >= 0; k--) {
        // j holds J_k (unnormalised).
        if (k == am) jm = j;
        float w = (k <= hi && k >= lo ? 1.0 : 0.0) + (k > 0 && -k >= lo && -k <= hi ? 1.0 : 0.0);
        acc += w * j * j;
        if (k == 0) norm += j;
        else if ((k & 1) == 0) norm += 2.0 * j;
        if (k == 0) break;
        float jn = 2.0 * float(k) * inv_x * j - jp;  // J_{k−1}
        jp = j;
        j = jn;
        if (abs(j) > 1e10) {  // rescale everything accumulated so far
            j *= 1e-10;
            jp *= 1e-10;
            jm *= 1e-10;
            norm *= 1e-10;
            acc *= 1e-20;
        }
    }
    sum_sq = acc / (norm * norm);
    return jm / norm;
}

// Bessel J_m(x) of integer order, x ≥ 0 (Miller's backward recurrence).
float grating_bessel_j(int m, float x) {
    float s;
    float j = grating_bessel_pass(abs(x), m, 1, 0, s);
    // J_{−m}(x) = J_m(−x) = (−1)^m J_m(x)
    bool flip = (x < 0.0) != (m < 0);
    return (flip && (abs(m) & 1) == 1) ? -j : j;
}

// Raw efficiency e_m of one axis for the signed phase amplitude a (φ = a p(u)).
float grating_axis_efficiency(GratingAxis ax, float a, int m) {
    if (ax.profile == GRATING_SINUSOIDAL) {
        float j = grating_bessel_j(m, abs(a));
        return j * j;
    }
    if (ax.profile == GRATING_RECTANGULAR) {
        float f = clamp(ax.duty, 0.0, 1.0);
        float s = sin(0.5 * a);
        if (m == 0) return 1.0 - 4.0 * f * (1.0 - f) * s * s;
        float pm = PI * float(m);
        // sin(π m f): reduce m f mod 1 first for large m.
        float sf = sin(PI * fract(float(m) * f));
        return 4.0 * s * s * sf * sf / (pm * pm);
    }
    if (ax.profile == GRATING_TRIANGLE) {
        float P = abs(a);
        if (m == 0) {
            float s = grating_sinc(0.5 * P);
            return s * s;
        }
        // |c|² = sinc²((P − πm)/2) P²/(P + πm)² = sinc²((P + πm)/2) P²/(P − πm)²; take the form whose
        // sinc argument is the smaller one (P ≥ 0: m > 0 → first). sin²((P ∓ πm)/2) is sin²(P/2)
        // for even m and cos²(P/2) for odd m.
        int am = abs(m);
        float t = 0.5 * (P - PI * float(am));
        float s2;
        if (abs(t) < 0.5) {
            float s = grating_sinc(t);
            s2 = s * s;
        } else {
            float h = (am & 1) == 0 ? sin(0.5 * P) : cos(0.5 * P);
            s2 = h * h / (t * t);
        }
        float r = P / (P + PI * float(am));
        return s2 * r * r;
    }
    if (ax.profile == GRATING_SAWTOOTH_RISING) return grating_sinc2_shift(0.5 * a, m);
    return grating_sinc2_shift(-0.5 * a, m);  // falling: φ = a − a u, sinc²(a/2 + πm)
}

// Σ_{m=lo..hi} e_m (0 for an empty range).
float grating_axis_efficiency_sum(GratingAxis ax, float a, int lo, int hi) {
    if (lo > hi) return 0.0;
    if (ax.profile == GRATING_SINUSOIDAL) {
        float s;
        grating_bessel_pass(abs(a), 0, lo, hi, s);
        return s;
    }
    float s = 0.0;
    for (int m = lo; m <= hi; m++) s += grating_axis_efficiency(ax, a, m);
    return s;
}

// Signed phase factor per unit height (µm⁻¹), a = factor · H, from the incident direction w_i
// (on the η_i side, pointing away). Reflection: −2 k cos θ_i; transmission: k_v (η_t|cos θ_t| −
// η_i cos θ_i) with θ_t the specular (m = 0) refraction (0 beyond the critical angle).
float grating_phase_factor(float lambda_nm, float eta_i, float eta_t, bool transmit, vec3 wi) {
    float kv = TWO_PI / (lambda_nm * 1e-3);
    float ci = abs(wi.z);
    if (!transmit) return -2.0 * kv * eta_i * ci;
    float st2 = (eta_i * eta_i) * max(0.0, 1.0 - ci * ci);
    float ct = sqrt(max(0.0, eta_t * eta_t - st2)) / eta_t;  // |cos θ_t|
    return kv * (eta_t * ct - eta_i * ci);
}

// Raw efficiency of order (m, n) for the incident direction wi (separable product when crossed).
float grating_efficiency_raw(Grating gr, float lambda_nm, float eta_i, float eta_t, bool transmit, vec3 wi,
                             ivec2 mn) {
    float pf = grating_phase_factor(lambda_nm, eta_i, eta_t, transmit, wi);
    float e = grating_axis_efficiency(gr.a1, pf * gr.a1.height_um, mn.x);
    if (grating_crossed(gr)) {
        e *= grating_axis_efficiency(gr.a2, pf * gr.a2.height_um, mn.y);
        if (max(abs(mn.x), abs(mn.y)) > GRATING_CROSSED_MAX_ORDER) e = 0.0;
    } else if (mn.y != 0) {
        e = 0.0;
    }
    return e;
}

// e[k + GRATING_CROSSED_MAX_ORDER] = e_k of one axis at the signed phase a, for k ∈ [lo, hi] (within
// ±GRATING_CROSSED_MAX_ORDER). The sinusoid takes ONE Miller pass for the whole range (the same
// recurrence and normalisation as grating_bessel_pass; entries stored before a rescale are
// rescaled with the recurrence); the other profiles are closed forms.
void grating_axis_fill(GratingAxis ax, float a, int lo, int hi, inout float e[GRATING_CROSSED_SLOTS]) {
    float x = abs(a);
    if (ax.profile != GRATING_SINUSOIDAL || x < 1e-4) {
        for (int k = lo; k <= hi; k++) e[k + GRATING_CROSSED_MAX_ORDER] = grating_axis_efficiency(ax, a, k);
        return;
    }
    int kmax = max(abs(lo), abs(hi));
    int n = grating_miller_start(x, kmax);
    float jp = 0.0, j = 1e-20, norm = 0.0;  // J_{k+1}, J_k (unnormalised)
    float inv_x = 1.0 / x;
    // Rescales of the recurrence so far, and when each entry was stored: an entry stored before
    // r rescales is scaled by 1e-10^r at the end (one loop instead of a rescaling loop nested in
    // the recurrence).
    int rescales = 0;
    int stored_at[GRATING_CROSSED_SLOTS];
    for (int k = n; k > 0; k--) {
        if (k <= kmax) {
            if (k >= lo && k <= hi) {
                e[k + GRATING_CROSSED_MAX_ORDER] = j;
                stored_at[k + GRATING_CROSSED_MAX_ORDER] = rescales;
            }
            if (-k >= lo && -k <= hi) {  // J_{−k}² = J_k²
                e[-k + GRATING_CROSSED_MAX_ORDER] = j;
                stored_at[-k + GRATING_CROSSED_MAX_ORDER] = rescales;
            }
        }
        if ((k & 1) == 0) norm += 2.0 * j;
        float jn = 2.0 * float(k) * inv_x * j - jp;  // J_{k−1}
        jp = j;
        j = jn;
        if (abs(j) > 1e10) {
            j *= 1e-10;
            jp *= 1e-10;
            norm *= 1e-10;
            rescales++;
        }
    }
    if (lo <= 0 && hi >= 0) {
        e[GRATING_CROSSED_MAX_ORDER] = j;
        stored_at[GRATING_CROSSED_MAX_ORDER] = rescales;
    }
    norm += j;
    for (int q = lo; q <= hi; q++) {
        // 1e-10^r; r ≥ 4 leaves the entry below 1e-30 of the largest, i.e. 0 in f32 after squaring.
        int r = rescales - stored_at[q + GRATING_CROSSED_MAX_ORDER];
        float scale = r == 0 ? 1.0 : (r == 1 ? 1e-10 : (r == 2 ? 1e-20 : (r == 3 ? 1e-30 : 0.0)));
        float v = e[q + GRATING_CROSSED_MAX_ORDER] * scale / norm;
        e[q + GRATING_CROSSED_MAX_ORDER] = v * v;
    }
}

// Σ of the raw efficiencies over the orders propagating from wi (the renormaliser of §6.6), and
// through raw the raw efficiency of order mn. Crossed: Σ_m e_m⁽¹⁾ Σ_{n ∈ N(m)} e_n⁽²⁾ from the two
// filled axes (grating_axis_fill).
float grating_propagating_sum_raw(Grating gr, float lambda_nm, float eta_i, float eta_t, bool transmit, vec3 wi,
                                  ivec2 mn, out float raw) {
    float eo = transmit ? eta_t : eta_i;
    float pf = grating_phase_factor(lambda_nm, eta_i, eta_t, transmit, wi);
    float a1 = pf * gr.a1.height_um;
    ivec2 mr = grating_m_range(gr, lambda_nm, eta_i, eo, wi);
    raw = 0.0;
    if (!grating_crossed(gr)) {
        raw = grating_efficiency_raw(gr, lambda_nm, eta_i, eta_t, transmit, wi, mn);
        return grating_axis_efficiency_sum(gr.a1, a1, mr.x, mr.y);
    }
    float a2 = pf * gr.a2.height_um;
    // Each axis once, over every n that any propagating order uses (no loop over m for it: every
    // loop in these order loops is inlined many times and lengthens llvmpipe's compile).
    ivec2 nrange = grating_n_range_any_m(gr, lambda_nm, eta_i, eo, wi);
    int nlo = nrange.x, nhi = nrange.y;
    if (nlo > nhi || mr.x > mr.y) return 0.0;
    float e1[GRATING_CROSSED_SLOTS], e2[GRATING_CROSSED_SLOTS];
    grating_axis_fill(gr.a1, a1, mr.x, mr.y, e1);
    grating_axis_fill(gr.a2, a2, nlo, nhi, e2);
    float s = 0.0;
    for (int m = mr.x; m <= mr.y; m++) {
        ivec2 nr = grating_n_range(gr, lambda_nm, eta_i, eo, wi, m);
        float row = 0.0;
        for (int n = nr.x; n <= nr.y; n++) row += e2[n + GRATING_CROSSED_MAX_ORDER];
        s += e1[m + GRATING_CROSSED_MAX_ORDER] * row;
    }
    if (mn.x >= mr.x && mn.x <= mr.y && mn.y >= nlo && mn.y <= nhi) {
        raw = e1[mn.x + GRATING_CROSSED_MAX_ORDER] * e2[mn.y + GRATING_CROSSED_MAX_ORDER];
    }
    return s;
}

float grating_propagating_sum(Grating gr, float lambda_nm, float eta_i, float eta_t, bool transmit, vec3 wi) {
    float raw;
    return grating_propagating_sum_raw(gr, lambda_nm, eta_i, eta_t, transmit, wi, ivec2(0), raw);
}

// Renormalised efficiency ê_m(λ, ω_i) = e_m / Σ_{prop from ω_i} e (0 if the order is evanescent
// or nothing propagates).
float grating_efficiency(Grating gr, float lambda_nm, float eta_i, float eta_t, bool transmit, vec3 wi,
                         ivec2 mn) {
    float eo = transmit ? eta_t : eta_i;
    if (!grating_propagates(grating_order_xy(gr, lambda_nm, eta_i, eo, wi, mn))) return 0.0;
    float raw;
    float tot = grating_propagating_sum_raw(gr, lambda_nm, eta_i, eta_t, transmit, wi, mn, raw);
    if (!(tot > 0.0)) return 0.0;
    return raw / tot;
}

// ---------------------------------------------------------------------------------------------
// Backward (camera-side) order sampling (§6.6 "Sampling in the sample stage", grating.py §7).
// For ω_o (on the η_o side: η_o = η_i for reflection, η_t for transmission), order (m, n) comes
// from ω_i,m with η_i ω_i,m,xy = −η_o ω_o,xy + shift(m, n); b_m = ê_m(λ, ω_i,m) (forward definition
// at ω_i,m: its own Φ and its own propagating set), S = Σ b_m. Default pmf b_m/S (p0 < 0);
// with p0 ∈ [0, 1] the (0, 0) order gets P = p0 (the λ₀-robust choice of §2.2, e.g.
// grating_robust_p0) and the others share 1 − p0 in proportion to b_m. The efficiency weight is
// b_m/p_m (= S for the default pmf); the sample-stage weight is that times F₀₀ of
// grating_order_lobe.

// b_m for a given order (0 if ω_i,m is evanescent); wi_m receives ω_i,m.
float grating_backward_b(Grating gr, float lambda_nm, float eta_i, float eta_t, bool transmit, vec3 wo,
                         ivec2 mn, out vec3 wi_m) {
    float eo = transmit ? eta_t : eta_i;
    if (!grating_order_direction(gr, lambda_nm, eo, eta_i, transmit, wo, mn, wi_m)) return 0.0;
    // The forward model is defined for ω_i on the +z side; mirror into it.
    vec3 wi_up = vec3(wi_m.xy, abs(wi_m.z));
    return grating_efficiency(gr, lambda_nm, eta_i, eta_t, transmit, wi_up, mn);
}

// S(ω_o) = Σ_m b_m (the camera-side furnace value) and b₀₀.
float grating_backward_sum(Grating gr, float lambda_nm, float eta_i, float eta_t, bool transmit, vec3 wo,
                           out float b0) {
    float eo = transmit ? eta_t : eta_i;
    ivec2 mr = grating_m_range(gr, lambda_nm, eo, eta_i, wo);
    float s = 0.0;
    b0 = 0.0;
    vec3 wi;
    for (int m = mr.x; m <= mr.y; m++) {
        ivec2 nr = grating_n_range(gr, lambda_nm, eo, eta_i, wo, m);
        for (int n = nr.x; n <= nr.y; n++) {
            float b = grating_backward_b(gr, lambda_nm, eta_i, eta_t, transmit, wo, ivec2(m, n), wi);
            if (m == 0 && n == 0) b0 = b;
            s += b;
        }
    }
    return s;
}

// P(m = 0) = clamp(b₀/S, 0.05, 0.95) (§2.2 without the rotation rule); 1 when no other order
// carries weight, 0 when the (0, 0) order does not propagate.
float grating_robust_p0(float b0, float S) {
    if (!(S > 0.0) || !(b0 > 0.0)) return 0.0;
    if (!(S - b0 > 0.0)) return 1.0;
    return clamp(b0 / S, 0.05, 0.95);
}

// pmf of order mn given b_mn, b₀₀, S and the p0 rule above.
float grating_order_pmf_from(float b, float b0, float S, float p0, ivec2 mn) {
    if (!(S > 0.0) || !(b > 0.0)) return 0.0;
    if (p0 < 0.0) return b / S;
    float rest = S - b0;
    // All weight on (0, 0) or none on the rest: the p0 rule degenerates (grating_robust_p0 = 1).
    if (!(rest > 0.0)) return grating_order_dispersive(mn) ? 0.0 : 1.0;
    if (!(b0 > 0.0)) return grating_order_dispersive(mn) ? b / rest : 0.0;
    return grating_order_dispersive(mn) ? (1.0 - p0) * b / rest : p0;
}

// pmf of the backward sampler for a given order (and ω_i,m through wi_m).
float grating_order_pmf(Grating gr, float lambda_nm, float eta_i, float eta_t, bool transmit, vec3 wo, float p0,
                        ivec2 mn) {
    float b0;
    float S = grating_backward_sum(gr, lambda_nm, eta_i, eta_t, transmit, wo, b0);
    vec3 wi;
    float b = grating_backward_b(gr, lambda_nm, eta_i, eta_t, transmit, wo, mn, wi);
    return grating_order_pmf_from(b, b0, S, p0, mn);
}

// Samples an order given ω_o and u ∈ [0, 1). Outputs the order, ω_i,m, its pmf, b_m, and the
// efficiency weight b_m/pmf (S for the default pmf). False if nothing propagates (S = 0).
// The same with S(ω_o) and b₀₀ already computed by grating_backward_sum.
bool grating_sample_order_given(Grating gr, float lambda_nm, float eta_i, float eta_t, bool transmit, vec3 wo,
                                float u, float p0, float S, float b0, out ivec2 mn, out vec3 wi, out float pmf,
                                out float b, out float weight) {
    mn = ivec2(0);
    wi = vec3(0.0, 0.0, 1.0);
    pmf = 0.0;
    b = 0.0;
    weight = 0.0;
    if (!(S > 0.0)) return false;
    float eo = transmit ? eta_t : eta_i;
    ivec2 mr = grating_m_range(gr, lambda_nm, eo, eta_i, wo);
    float cdf = 0.0;
    bool found = false;
    ivec2 last = ivec2(0);
    float last_p = 0.0, last_b = 0.0;
    vec3 last_wi = vec3(0.0, 0.0, 1.0);
    // No early exit, continue or compound loop condition: lavapipe mis-handled those in
    // divergent nested loops (a lane returned "no order" while its neighbours ran other code).
    for (int m = mr.x; m <= mr.y; m++) {
        ivec2 nr = grating_n_range(gr, lambda_nm, eo, eta_i, wo, m);
        for (int n = nr.x; n <= nr.y; n++) {
            if (!found) {
                vec3 w;
                float bm = grating_backward_b(gr, lambda_nm, eta_i, eta_t, transmit, wo, ivec2(m, n), w);
                float p = grating_order_pmf_from(bm, b0, S, p0, ivec2(m, n));
                if (p > 0.0) {
                    last = ivec2(m, n);
                    last_p = p;
                    last_b = bm;
                    last_wi = w;
                    cdf += p;
                    if (u < cdf) found = true;
                }
            }
        }
    }
    // Rounding: u beyond the last cdf step picks the last order with p > 0.
    if (!(last_p > 0.0)) return false;
    mn = last;
    pmf = last_p;
    b = last_b;
    wi = last_wi;
    weight = b / pmf;
    return true;
}

bool grating_sample_order(Grating gr, float lambda_nm, float eta_i, float eta_t, bool transmit, vec3 wo,
                          float u, float p0, out ivec2 mn, out vec3 wi, out float pmf, out float b,
                          out float weight) {
    float b0;
    float S = grating_backward_sum(gr, lambda_nm, eta_i, eta_t, transmit, wo, b0);
    return grating_sample_order_given(gr, lambda_nm, eta_i, eta_t, transmit, wo, u, p0, S, b0, mn, wi, pmf, b,
                                      weight);
}

// Light-side (forward) sampling: pick (m, n) with pmf ê_m(λ, ω_i) over the orders propagating
// from ω_i; ω_o receives the order's direction. The weight is F₀₀ (ê/pmf = 1).
bool grating_sample_order_forward(Grating gr, float lambda_nm, float eta_i, float eta_t, bool transmit, vec3 wi,
                                  float u, out ivec2 mn, out vec3 wo, out float pmf) {
    float eo = transmit ? eta_t : eta_i;
    float tot = grating_propagating_sum(gr, lambda_nm, eta_i, eta_t, transmit, wi);
    mn = ivec2(0);
    wo = vec3(0.0, 0.0, 1.0);
    pmf = 0.0;
    if (!(tot > 0.0)) return false;
    ivec2 mr = grating_m_range(gr, lambda_nm, eta_i, eo, wi);
    float cdf = 0.0;
    bool found = false;
    for (int m = mr.x; m <= mr.y; m++) {
        ivec2 nr = grating_n_range(gr, lambda_nm, eta_i, eo, wi, m);
        for (int n = nr.x; n <= nr.y; n++) {
            if (!found) {
                float p = grating_efficiency_raw(gr, lambda_nm, eta_i, eta_t, transmit, wi, ivec2(m, n)) / tot;
                if (p > 0.0) {
                    mn = ivec2(m, n);
                    pmf = p;
                    cdf += p;
                    if (u < cdf) found = true;
                }
            }
        }
    }
    if (!(pmf > 0.0)) return false;
    grating_order_direction(gr, lambda_nm, eta_i, eo, transmit, wi, mn, wo);
    return true;
}

// ---------------------------------------------------------------------------------------------
// Fresnel factor of an order (§6.6: M_R at the order half vector ĥ_m [A]; the reference uses
// cos θ_i). Reflection: ĥ = normalize(ω_i + ω_o), cos = ω_i·ĥ → scale · M_R(cos, η).
// Transmission [A, not specified by §6.6]: the generalized half vector ĥ ∝ η_i ω_i + η_t ω_t,
// for which ω_t is exactly the refraction of ω_i; cosines |ω_i·ĥ|, |ω_t·ĥ| → scale · M_T(cos_i,
// cos_t, η_t/η_i) (real η). eta = η_t/η_i (complex for conductors). Grazing/degenerate pairs
// fall back to ĥ = n.
FresnelLobe grating_order_lobe(vec3 wi, vec3 wo, float scale, vec2 eta, bool transmit, float eta_i, float eta_t) {
    if (!transmit) {
        vec3 h = wi + wo;
        float l = length(h);
        float c = l > 1e-6 ? clamp(dot(wi, h / l), 0.0, 1.0) : abs(wi.z);
        return fresnel_lobe(FRESNEL_LOBE_REFLECT, scale, c, 0.0, eta);
    }
    vec3 h = eta_i * wi + eta_t * wo;
    float l = length(h);
    vec3 hn = l > 1e-6 * max(eta_i, eta_t) ? h / l : vec3(0.0, 0.0, 1.0);
    return fresnel_lobe(FRESNEL_LOBE_TRANSMIT_COSINES, scale, clamp(abs(dot(wi, hn)), 0.0, 1.0),
                        clamp(abs(dot(wo, hn)), 0.0, 1.0), vec2(eta_t / eta_i, 0.0));
}

// F₀₀ of that lobe for an unpolarized input (the sample-stage scalar).
float grating_order_f00(FresnelLobe l) { return fresnel_lobe_mueller(l)[0][0]; }

// ---------------------------------------------------------------------------------------------
// Partially-coherent lobe width (grating.py §5): the direction-cosine covariance of an
// isotropic bundle of solid angle Ω (paper-literal Θ = λ²/Ω) at incidence cosine c, in the
// (s, p) tangent axes: Σ_dc = Ω/(4π²) · diag(1, c²). In the solve stage the delta-rule D
// transform of §5.5 already is the order's widening; this is for the optional w_j heuristic
// and for tests.
vec2 grating_pc_sigma_dc(float omega_sr, float cos_i) {
    float v = omega_sr / (4.0 * PI * PI);
    return vec2(v, v * cos_i * cos_i);
}
#endif
