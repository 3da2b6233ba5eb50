// Material entry points of the transmissive grating (bsdf.glsl, MATERIAL_GRATING with
// MATERIAL_GRATING_TRANSMISSIVE), bare (nc = 1) or under a coat of index nc
// (MATERIAL_GRATING_COATED, coated_transmission_grating.glsl): the delta orders (sample-solve,
// coherent), their widened lobes under pc-sampling's bound (var > 0, transmission_grating_pc.glsl),
// and for ray-optics (`classical`) the same interfaces without grooves: the smooth dielectric bare
// (order bits (0, 0)), the coated flat interface under a coat (the grating at zero depth, where only
// (0, 0) propagates with ê = 1: the smooth interface, tests/it/grating/transmission.rs).
// lobe_bits: the branch (SMOOTH_LOBE_*) | grating_lobe_bits(order), without LOBE_DELTA_BIT.
#ifndef GLINT_BSDF_TRANSMISSION_GRATING_BSDF_GLSL
#define GLINT_BSDF_TRANSMISSION_GRATING_BSDF_GLSL
#include "bsdf/transmission_grating_pc.glsl"

bool tgrating_transmissive(GpuMaterial m) { return (m.flags & MATERIAL_GRATING_TRANSMISSIVE) != 0u; }

// The grooves removed (ray-optics under a coat).
Grating tgrating_flat(Grating gr) {
    gr.a1.height_um = 0.0;
    gr.a2.height_um = 0.0;
    return gr;
}

bool tgrating_bsdf_sample(Grating gr, float lambda_nm, float n, float nc, vec3 wo, vec2 u, bool classical, out vec3 wi,
                          out float pmf, out uint lobe_bits) {
    uint lobe;
    if (classical && nc == 1.0) {
        bool ok = smooth_dielectric_sample(wo, n, u.x, wi, pmf, lobe);
        lobe_bits = lobe | grating_lobe_bits(ivec2(0));
        return ok;
    }
    if (classical) gr = tgrating_flat(gr);
    bool transmit;
    ivec2 mn;
    bool ok = ctgrating_sample(gr, lambda_nm, n, nc, wo, u, wi, pmf, transmit, mn);
    lobe_bits = (transmit ? SMOOTH_LOBE_TRANSMISSION : SMOOTH_LOBE_REFLECTION) | grating_lobe_bits(mn);
    return ok && abs(mn.x) <= 127 && abs(mn.y) <= 127;
}

float tgrating_bsdf_pmf(Grating gr, float lambda_nm, float n, float nc, vec3 wo, uint lobe_bits, bool classical) {
    uint lobe = lobe_bits & 255u;
    if (classical && nc == 1.0) return smooth_dielectric_pmf(wo, n, lobe);
    if (classical) gr = tgrating_flat(gr);
    return ctgrating_pmf(gr, lambda_nm, n, nc, wo, lobe == SMOOTH_LOBE_TRANSMISSION, grating_lobe_order(lobe_bits));
}

// The recorded delta order (var = 0) or, under pc-sampling's bound (var = σ² > 0), the widened
// orders of the branch the sides of ω_i, ω_o select; s_axis: the interaction frames' s axis (local).
mat4 tgrating_bsdf_mueller(Grating gr, float lambda_nm, float n, float nc, vec3 wo, vec3 wi, uint lobe_bits,
                           bool classical, vec3 s_axis, float var) {
    uint lobe = lobe_bits & 255u;
    if (classical && nc == 1.0) return smooth_dielectric_mueller(wo, wi, n, lobe);
    if (classical) gr = tgrating_flat(gr);
    return tgrating_orders_mueller(gr, lambda_nm, n, nc, wo, wi, lobe == SMOOTH_LOBE_TRANSMISSION,
                                   grating_lobe_order(lobe_bits), s_axis, var);
}
#endif
