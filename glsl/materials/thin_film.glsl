// `thin_film` (src/scene/materials/thin_film.rs): a thin film or multilayer stack on a
// substrate, or free-standing (docs/PHYSICS.md §6.5; bsdf/thin_film_bsdf.glsl, bsdf/thin_film_pc.glsl).
#ifndef GLINT_MATERIALS_THIN_FILM_GLSL
#define GLINT_MATERIALS_THIN_FILM_GLSL
#include "materials/material.glsl"
#include "bsdf/thin_film_bsdf.glsl"
#include "bsdf/thin_film_pc.glsl"

bool thin_film_material_sample(GpuMaterial m, float lambda, vec3 p, vec3 wo_l, vec4 u, inout BsdfSample s,
                               out vec3 wi_l) {
    uint lobe;
    float pmf;
    if (!film_sample(m, lambda, wo_l, u.x, mode_ray_optics(), wi_l, pmf, lobe)) return false;
    s.lobe = lobe | LOBE_DELTA_BIT;
    s.pdf = pmf;
    s.weight = film_mueller_covered(m, lambda, wo_l, wi_l, lobe, mode_ray_optics(), film_thickness_scale(m, m.table_offset, p))[0][0] / pmf;
    return true;
}

// A single film under a bundle of known D (sample-solve; pc-sampling's global bound) takes the
// partially-coherent form (bsdf/thin_film_pc.glsl).
mat4 thin_film_material_mueller(GpuMaterial m, float lambda, vec3 p, vec3 ns, vec3 ng, vec3 wo, vec3 wi,
                                uint lobe_bits, vec3 d_in, vec3 e1) {
    uint lobe = lobe_bits & 255u;
    if (!geometric_side_ok(ng, wo, wi, lobe)) return mat4(0.0);
    LocalFrame f = local_frame(ns);
    if (d_in != vec3(0.0) && !mode_ray_optics() && film_pc_single(m)) {
        return film_cover(m, film_pc_mueller(m, lambda, to_local(f, wo), to_local(f, wi), lobe,
                                             film_thickness_scale(m, m.table_offset, p), d_in, to_local(f, e1)),
                          lambda, to_local(f, wo), to_local(f, wi), lobe, false);
    }
    return film_mueller_covered(m, lambda, to_local(f, wo), to_local(f, wi), lobe, mode_ray_optics(),
                                film_thickness_scale(m, m.table_offset, p));
}

float thin_film_material_delta_pmf(GpuMaterial m, float lambda, vec3 wo_l, uint lobe) {
    float pr = film_reflection_pmf(m, lambda, wo_l, mode_ray_optics());
    return lobe == 0u ? pr : 1.0 - pr;
}
#endif
