// Birefringent dielectric slab (docs/PHYSICS.md §6.7): a thin plate of mean index n between two
// smooth interfaces, enclosing a linear retarder (§3.4). The plate is a two-sided sheet with
// air on both sides: no back geometry, and the ray leaves undeviated (d_out = d_in on
// transmission, the lateral shift of a thin plate is neglected), so no λ makes it dispersive in
// direction.
//
// Passes inside the slab (o/e walk-off and interface mode mixing neglected, §6.7 [A]): the
// entry pass with wave normal k₁ (refracted at the mean index) and the return pass
// k₂ = mirror(k₁). Each pass is a retarder M_ret(θ_j, δ_j): θ_j the o-wave polarization
// (k_j × optic axis) in the pass's beam frame (ŝ, k_j × ŝ), δ_j = k_v d (n_e,eff − n_o)/cos θ_t.
// All interactions share the tangent s-axis ŝ ⟂ plane of incidence, and every Fresnel matrix is
// real: M_R = M(r_s, r_p) at both faces (the inside reflection has −r_s, −r_p: the same Mueller
// matrix), M_T = M(t′_s, t′_p) in power form for entry and exit alike (the radiance factors
// n² in and n⁻² out cancel across the slab).
//
// The internal reflections are summed incoherently to all orders (§6.7 gives the first back
// reflection, which leaves R + T = 0.9985 at normal incidence and 0.86 at 85° for n = 1.5; the
// full sum is what a path tracer gives for two smooth dielectric interfaces, and it makes
// R + T = 1 for the lossless slab, tests/it/birefringent/mod.rs):
//   Y = ret₁ M_R ret₂ M_R,   W = (I − Y)⁻¹ ret₁ M_T     (the entry-pass state, all orders)
//   T = M_T W,               R = M_R + M_T ret₂ M_R W.
// MATRIX LAYOUT: column-major (m[col][row]), see polar/fresnel.glsl.
#ifndef GLINT_BIREFRINGENT_GLSL
#define GLINT_BIREFRINGENT_GLSL
#include "polar/fresnel.glsl"
#include "polar/retarder.glsl"
#include "polar/stokes.glsl"
#include "bsdf/planar_texture.glsl"

#define BIREF_LOBE_REFLECTION 0u
#define BIREF_LOBE_TRANSMISSION 1u

// Retardance δ and fast-axis angle θ (from ŝ toward k × ŝ) of one pass with unit wave normal k,
// unit optic axis a (0: isotropic), mean index n, Δn = n_e − n_o, and kd = k_v d / cos θ_t
// (rad). n_e,eff − n_o = n_o (1/√(1 + q) − 1) = −n_o q/(√(1 + q)(1 + √(1 + q))),
// q = sin²θ (n_o² − n_e²)/n_e²: written without the difference of two ≈ n values (§6.7), whose
// f32 rounding erred by 4·10⁻⁵ relative in δ at Δn = 3·10⁻³.
vec2 biref_pass(vec3 k, vec3 a, vec3 s, float n, float dn, float kd) {
    vec3 o = cross(k, a);
    float sin2 = dot(o, o);
    if (!(sin2 > 1e-14) || dn == 0.0) return vec2(0.0);
    float no = n - 0.5 * dn, ne = n + 0.5 * dn;
    float q = -sin2 * dn * (2.0 * n) / (ne * ne);  // n_o − n_e = −Δn exactly, n_o + n_e = 2n
    float r = sqrt(1.0 + q);
    float dn_eff = -no * q / (r * (1.0 + r));
    return vec2(kd * dn_eff, atan(dot(o, cross(k, s)), dot(o, s)));
}

// The slab's reflection (R) and transmission (T) Mueller matrices for light travelling along
// d_in (local frame, z = the normal of the face it enters, d_in.z < 0 or > 0 either), in the
// frames (ŝ, d × ŝ) of the incident and outgoing directions; ŝ: a unit tangent ⟂ d_in (the s-axis
// of the plane of incidence; any tangent at normal incidence). a: unit optic axis (local), or 0.
// At grazing incidence (c_i → 0) R → M_R (total reflection) and T → 0, finitely.
void biref_slab(vec3 d_in, vec3 s, vec3 a, float n, float dn, float d_um, float lambda_nm, out mat4 R,
                out mat4 T) {
    float ci = clamp(abs(d_in.z), 0.0, 1.0);
    float ct = fresnel_cos_t(ci, vec2(n, 0.0)).x;
    float den_s = ci + n * ct, den_p = n * ci + ct;
    float rs = (ci - n * ct) / den_s, rp = (n * ci - ct) / den_p;
    float num = 2.0 * sqrt(ci * n * ct);
    mat4 MR = mueller_from_amplitudes(vec2(rs, 0.0), vec2(rp, 0.0));
    mat4 MT = mueller_from_amplitudes(vec2(num / den_s, 0.0), vec2(num / den_p, 0.0));
    if (!(ci > 1e-7)) {
        R = MR;
        T = mat4(0.0);
        return;
    }
    // Entry-pass wave normal: η_t k_xy = η_i d_xy (Snell), on d_in's side of travel.
    vec3 k1 = vec3(d_in.xy / n, d_in.z >= 0.0 ? ct : -ct);
    k1 /= length(k1);
    vec3 k2 = vec3(k1.xy, -k1.z);
    float kd = 6.28318530718 / (lambda_nm * 1e-3) * d_um / ct;
    vec2 p1 = biref_pass(k1, a, s, n, dn, kd);
    vec2 p2 = biref_pass(k2, a, s, n, dn, kd);
    mat4 ret1 = linear_retarder(p1.y, p1.x);
    mat4 ret2 = linear_retarder(p2.y, p2.x);
    mat4 W = inverse(mat4(1.0) - ret1 * MR * ret2 * MR) * ret1 * MT;
    T = MT * W;
    R = MR + MT * ret2 * MR * W;
}

// Unpolarized reflectance of the isotropic slab (Δn = 0) at incidence cosine c_i: per
// polarization 2R/(1 + R), the incoherent sum of §6.7 with M_ret = I. The reflection pmf: it
// is ≥ 2R₀/(1 + R₀) > 0 and → 1 at grazing, so ratios at other wavelengths stay bounded (§2.2).
float biref_reflection_pmf(float ci_in, float n) {
    float ci = clamp(ci_in, 0.0, 1.0);
    float ct = fresnel_cos_t(ci, vec2(n, 0.0)).x;
    float rs = (ci - n * ct) / (ci + n * ct), rp = (n * ci - ct) / (n * ci + ct);
    float Rs = rs * rs, Rp = rp * rp;
    return clamp(0.5 * (2.0 * Rs / (1.0 + Rs) + 2.0 * Rp / (1.0 + Rp)), 0.0, 1.0);
}

// Backward sampling for known ω_o (local, z toward ω_o): the mirror direction with the pmf
// above, else straight through (ω_i = −ω_o).
bool biref_sample(vec3 wo, float n, float u, out vec3 wi, out float pmf, out uint lobe) {
    float pr = biref_reflection_pmf(abs(wo.z), n);
    lobe = u < pr ? BIREF_LOBE_REFLECTION : BIREF_LOBE_TRANSMISSION;
    pmf = lobe == BIREF_LOBE_REFLECTION ? pr : 1.0 - pr;
    wi = lobe == BIREF_LOBE_REFLECTION ? vec3(-wo.xy, wo.z) : -wo;
    return wo.z != 0.0 && pmf > 0.0;
}

// The lobe's Mueller matrix for light arriving along −ω_i and leaving along ω_o (local frame),
// in the caller's §1.4 frames (e1, d × e1), e1 ⟂ d_in: the slab is evaluated with ŝ ⟂ the
// plane of incidence (e1 at normal incidence) and rotated: M = R(ψ_out) M_ŝ R(ψ_in). A
// straight-through transmission has d_in × d_out = 0, so e1 is the bundle's own axis there.
mat4 biref_lobe_mueller(vec3 wo, vec3 wi, vec3 e1, vec3 a, float n, float dn, float d_um, float lambda_nm,
                        uint lobe) {
    vec3 d_in = -wi;
    vec3 e = e1 - dot(e1, d_in) * d_in;
    vec3 s = vec3(-d_in.y, d_in.x, 0.0);  // z × d_in
    float ls = length(s);
    s = ls > 1e-6 ? s / ls : (length(e) > 1e-6 ? normalize(e) : perpendicular_axis(d_in));
    e = length(e) > 1e-6 ? normalize(e) : s;
    mat4 R, T;
    biref_slab(d_in, s, a, n, dn, d_um, lambda_nm, R, T);
    mat4 M = lobe == BIREF_LOBE_REFLECTION ? R : T;
    return stokes_rotator(frame_rotation_angle(s, e, wo)) * M * stokes_rotator(frame_rotation_angle(e, s, d_in));
}

// Per-material parameters in the float table at table_offset (layout.rs BIREF_PARAM_*, packed
// by src/render/gpu_scene.rs): thickness (µm), Δn (or the texture's scale), the axis vector,
// and an optional grayscale Δn texture: a planar texture block (bsdf/planar_texture.glsl) at
// BIREF_PARAM_TEX_WIDTH, width 0 for none.
float biref_delta_n(GpuMaterial m, vec3 p) {
    uint o = m.table_offset;
    float dn = spectra[o + BIREF_PARAM_DELTA_N];
    if (spectra[o + BIREF_PARAM_TEX_WIDTH] == 0.0) return dn;
    return dn * planar_texture_value(o + BIREF_PARAM_TEX_WIDTH, p);
}

// Unit optic axis in the local frame (t, b, n) at p: the packed vector, or p − it
// (MATERIAL_BIREF_RADIAL_AXIS); projected onto the tangent plane unless it is a crystal axis
// (MATERIAL_BIREF_CRYSTAL_AXIS); 0 where it degenerates (the slab is isotropic there).
vec3 biref_axis(GpuMaterial m, vec3 p, vec3 t, vec3 b, vec3 n) {
    uint o = m.table_offset + BIREF_PARAM_AXIS;
    vec3 v = vec3(spectra[o], spectra[o + 1u], spectra[o + 2u]);
    vec3 aw = (m.flags & MATERIAL_BIREF_RADIAL_AXIS) != 0u ? p - v : v;
    vec3 a = vec3(dot(aw, t), dot(aw, b), dot(aw, n));
    if ((m.flags & MATERIAL_BIREF_CRYSTAL_AXIS) == 0u) a.z = 0.0;
    float l = length(a);
    return l > 1e-12 ? a / l : vec3(0.0);
}

float biref_thickness_um(GpuMaterial m) { return spectra[m.table_offset + BIREF_PARAM_THICKNESS]; }
#endif
