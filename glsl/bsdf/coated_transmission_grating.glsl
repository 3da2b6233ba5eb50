// A transmission grating under a smooth dielectric overcoat (a holographic sheet laminated under a
// protective coat; docs/PHYSICS.md §6.6 orders inside a medium, §6.1 the interfaces, §3.2 Fresnel).
// Layers along the FRONT normal z: air (z > 0) | coat n_c (smooth top) | grating interface | the
// substrate n (interior, z < 0). Single-pass model [A], as the reflective coated grating
// (coated_grating.glsl):
//   * the coat's top reflects (M_R(cos θ_i, n_c), sharing the specular delta lobe with the coat's
//     reflected order (0, 0)) or refracts into the coat (M_T, ω′_xy = ω_xy / n_c);
//   * at the grating interface the transmission grating of transmission_grating.glsl acts IN THE
//     COAT FRAME: wavelength λ_v/n_c and relative index n/n_c, so its grating equation
//     η′_i ω′_i,xy + η′_o ω′_o,xy = m (λ_v/(n_c Λ)) ĝ is n_c ω′_xy + n ω_xy = m (λ_v/Λ) ĝ and its
//     phases k_v (n cos θ_t − n_c cos θ′_i) H and −2 k_v n_c cos θ′_i H are those of a grating
//     between the coat and the substrate (exact rescaling [D]);
//   * coat directions leave through the top (M_T from n_c to 1); orders trapped in the coat by
//     total internal reflection at the top, the light the top reflects back down, and every
//     further bounce inside the coat are dropped (energy lost, the albedo stays ≤ 1).
// Substrate directions do not meet the coat. All matrices are in radiance form, so the composite
// lobes carry the air ↔ substrate factor n² of the uncoated grating, and the air-frame order map
// ω_i,xy ↦ ω_o,xy is the uncoated grating's (the coat cancels in n_c ω′_xy = ω_xy): the deltas
// are the uncoated grating's [D]. n_c = 1 runs the uncoated code exactly (no top, no rotations).
//
// Backward sampling for ω_o: in the air, the top reflection with p_top = R_top(cos θ_o, n_c), else
// the coat-frame sampler (tgrating_sample) at ω′_o; in the substrate, the coat-frame sampler at
// ω_o. A drawn coat direction that cannot leave through the top fails the draw. pmf of a lobe:
// (1 − p_top) P′(branch, m) (+ p_top for the specular (R, (0, 0)) lobe).
// Local frame as transmission_grating.glsl: z = the front normal, never flipped.
#ifndef GLINT_BSDF_COATED_TRANSMISSION_GRATING_GLSL
#define GLINT_BSDF_COATED_TRANSMISSION_GRATING_GLSL
#include "bsdf/transmission_grating.glsl"
#include "bsdf/coated_grating.glsl"

// The coat frame's wavelength and relative substrate index: (λ_v/n_c, n/n_c).
vec2 ctgrating_coat_frame(float lambda_nm, float n, float nc) { return vec2(lambda_nm / nc, n / nc); }

// A direction in the coat frame: air directions refracted into the coat; substrate ones unchanged
// (and every direction unchanged without a coat).
vec3 ctgrating_coat_dir(vec3 w, float nc) { return w.z > 0.0 && nc != 1.0 ? coated_grating_into_coat(w, nc) : w; }

// A coat-frame direction seen from outside: coat directions refracted out into the air (false if
// trapped by total internal reflection at the top); substrate ones unchanged.
bool ctgrating_outer_dir(vec3 wc, float nc, out vec3 w) {
    w = wc;
    if (!(wc.z > 0.0) || nc == 1.0) return true;
    if (!coated_grating_escapes(wc, nc)) return false;
    w = coated_grating_out_of_coat(wc, nc);
    return w.z > 0.0;  // an exactly grazing exit carries no power (and z = 0 would read as the substrate)
}

// The top reflection's share of the backward draw at ω_o (0 in the substrate or without a coat).
float ctgrating_top_pmf(vec3 wo, float nc) {
    return wo.z > 0.0 && nc != 1.0 ? coated_grating_top_reflectance(wo.z, nc) : 0.0;
}

// The pmf of a lobe from the top's share pt and the coat-frame pmf pc of the same (branch, order):
// the specular lobe (reflection, (0, 0)) is drawn by both.
float ctgrating_lobe_pmf(float pt, float pc, bool transmit, ivec2 mn) {
    return (1.0 - pt) * pc + (!transmit && !grating_order_dispersive(mn) ? pt : 0.0);
}

// Backward sample for ω_o (u.x < p_top: the top reflection; else u.x rescaled picks the branch and
// u.y the order): ω_i, its pmf, the branch and the order (the specular lobe is (reflection, (0, 0))).
bool ctgrating_sample(Grating gr, float lambda_nm, float n, float nc, vec3 wo, vec2 u, out vec3 wi, out float pmf,
                      out bool transmit, out ivec2 mn) {
    vec2 cf = ctgrating_coat_frame(lambda_nm, n, nc);
    float pt = ctgrating_top_pmf(wo, nc);
    bool top = u.x < pt;
    vec2 uc = vec2(top ? 0.0 : min((u.x - pt) / (1.0 - pt), 0.99999994), u.y);
    vec3 wic;
    float pc, p_spec;
    bool ok = tgrating_sample(gr, cf.x, cf.y, ctgrating_coat_dir(wo, nc), uc, wic, pc, transmit, mn, p_spec);
    if (top) {
        wi = vec3(-wo.xy, wo.z);
        transmit = false;
        mn = ivec2(0);
        pmf = ctgrating_lobe_pmf(pt, p_spec, false, ivec2(0));
        return pmf > 0.0;
    }
    if (!ok || !ctgrating_outer_dir(wic, nc, wi)) {
        wi = vec3(-wo.xy, wo.z);
        pmf = 0.0;
        return false;
    }
    pmf = ctgrating_lobe_pmf(pt, pc, transmit, mn);
    return pmf > 0.0;
}

// The backward pmf of the lobe (branch, order) at ω_o: 0 for an order trapped in the coat (the
// sampler's draw of it fails).
float ctgrating_pmf(Grating gr, float lambda_nm, float n, float nc, vec3 wo, bool transmit, ivec2 mn) {
    vec2 cf = ctgrating_coat_frame(lambda_nm, n, nc);
    float pt = ctgrating_top_pmf(wo, nc);
    vec3 woc = ctgrating_coat_dir(wo, nc), wic, wi;
    bool leaves = tgrating_backward_direction(gr, cf.x, cf.y, woc, transmit, mn, wic) && ctgrating_outer_dir(wic, nc, wi);
    float pc = leaves ? tgrating_pmf(gr, cf.x, cf.y, woc, transmit, mn) : 0.0;
    return ctgrating_lobe_pmf(pt, pc, transmit, mn);
}

// Mueller matrix of order mn (branch `transmit`) for light arriving along −ω_i and leaving along
// ω_o, in the interaction frames with the s axis s_axis (⟂ ω_i and ω_o, local) in and out:
// T_in (if ω_i is in the air) · the coat-frame order lobe · T_out (if ω_o is in the air), plus the
// top reflection on the specular lobe. `delta`: tgrating_lobe's cos θ_t rule. Without a coat it is
// the uncoated lobe itself (in the frames of (ω_i, ω_o), which s_axis is).
mat4 ctgrating_lobe_mueller(Grating gr, float lambda_nm, float n, float nc, vec3 wo, vec3 wi, bool transmit, ivec2 mn,
                            vec3 s_axis, bool delta) {
    vec2 cf = ctgrating_coat_frame(lambda_nm, n, nc);
    vec3 woc = ctgrating_coat_dir(wo, nc), wic = ctgrating_coat_dir(wi, nc);
    mat4 L = fresnel_lobe_mueller(tgrating_lobe(gr, cf.x, cf.y, woc, wic, transmit, mn, delta));
    if (nc == 1.0) return L;
    if (wo.z == 0.0 || wi.z == 0.0) return mat4(0.0);  // grazing at the top: T = 0 (and no side)
    bool air_i = wi.z > 0.0, air_o = wo.z > 0.0;
    // Travel directions: −ω_i, (into the coat: −ω′_i), the order (ω′_o), (out: ω_o).
    vec3 s = s_axis, d = -wi;
    mat4 M = mat4(1.0);
    if (air_i) {
        vec3 s1 = interaction_s_axis(d, -wic, s);
        M = fresnel_transmission_mueller_cosines(wi.z, wic.z, nc) * stokes_frame_rotator(s, s1, d);
        s = s1;
        d = -wic;
    }
    vec3 s2 = interaction_s_axis(d, woc, s);
    M = L * stokes_frame_rotator(s, s2, d) * M;
    s = s2;
    d = woc;
    if (air_o) {
        vec3 s3 = interaction_s_axis(d, wo, s);
        M = fresnel_transmission_mueller_cosines(woc.z, wo.z, 1.0 / nc) * stokes_frame_rotator(s, s3, d) * M;
        s = s3;
        d = wo;
    }
    M = stokes_frame_rotator(s, s_axis, wo) * M;
    // The top reflection shares the specular direction; its plane of incidence is (ω_i, ω_o).
    if (air_i && air_o && !transmit && !grating_order_dispersive(mn)) M += fresnel_reflection_mueller(wi.z, vec2(nc, 0.0));
    return M;
}
// Light-side albedo from ω_i (either side): Σ over the orders of both branches that leave the
// material (trapped ones excluded) of the composite lobes' M₀₀ divided by the radiance factor
// (η_o/η_i)², plus the top reflectance from the air: the reflected + transmitted power fraction
// (≤ 1; tests). `orders` receives the number of escaping orders.
float ctgrating_albedo(Grating gr, float lambda_nm, float n, float nc, vec3 wi, out int orders) {
    vec2 cf = ctgrating_coat_frame(lambda_nm, n, nc);
    vec3 wic = ctgrating_coat_dir(wi, nc);
    float eta_i = smooth_dielectric_side_index(wi, n);
    float ei = smooth_dielectric_side_index(wic, cf.y), ex = smooth_dielectric_other_index(wic, cf.y);
    float r_top = nc != 1.0 && wi.z > 0.0 ? coated_grating_top_reflectance(wi.z, nc) : 0.0;
    float a = r_top;
    orders = 0;
    for (int t = 0; t < 2; t++) {
        bool transmit = t == 1;
        float eo = transmit ? ex : ei;
        ivec2 mr = grating_m_range(gr, cf.x, ei, eo, wic);
        for (int m = mr.x; m <= mr.y; m++) {
            ivec2 nr = grating_n_range(gr, cf.x, ei, eo, wic, m);
            for (int k = nr.x; k <= nr.y; k++) {
                vec3 woc, wo;
                if (grating_order_direction(gr, cf.x, ei, eo, transmit, wic, ivec2(m, k), woc) &&
                    ctgrating_outer_dir(woc, nc, wo)) {
                    float M00 = ctgrating_lobe_mueller(gr, lambda_nm, n, nc, wo, wi, transmit, ivec2(m, k),
                                                       interaction_s_axis(-wi, wo, vec3(1.0, 0.0, 0.0)), true)[0][0];
                    // Without the top's reflection (counted once above).
                    if (!transmit && m == 0 && k == 0) M00 -= r_top;
                    if (M00 > 0.0) orders++;
                    float eta_o = smooth_dielectric_side_index(wo, n);
                    a += M00 * (eta_i * eta_i) / (eta_o * eta_o);
                }
            }
        }
    }
    return a;
}
#endif
