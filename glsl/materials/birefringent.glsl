// `birefringent` (src/scene/materials/birefringent.rs): a birefringent slab between Fresnel
// interfaces (docs/PHYSICS.md §6.7; bsdf/birefringent.glsl).
#ifndef GLINT_MATERIALS_BIREFRINGENT_GLSL
#define GLINT_MATERIALS_BIREFRINGENT_GLSL
#include "materials/material.glsl"
#include "bsdf/birefringent.glsl"

// The slab's lobe at p, local directions, e1_l the caller's incident s-axis (local; 0: any).
mat4 biref_mueller(GpuMaterial m, float lambda, vec3 p, LocalFrame f, vec3 wo_l, vec3 wi_l, vec3 e1_l, uint lobe) {
    vec3 a = biref_axis(m, p, f.t, f.b, f.n);
    return biref_lobe_mueller(wo_l, wi_l, e1_l, a, material_eta(m, lambda).x, biref_delta_n(m, p),
                              biref_thickness_um(m), lambda, lobe);
}

// eta: material_eta at λ (the dispatch evaluates it once for every kind).
bool birefringent_material_sample(GpuMaterial m, float lambda, vec2 eta, vec3 p, LocalFrame f, vec3 wo_l, vec4 u,
                                  inout BsdfSample s, out vec3 wi_l) {
    uint lobe;
    float pmf;
    if (!biref_sample(wo_l, eta.x, u.x, wi_l, pmf, lobe)) return false;
    s.lobe = lobe | LOBE_DELTA_BIT;
    s.pdf = pmf;
    s.weight = biref_mueller(m, lambda, p, f, wo_l, wi_l, vec3(0.0), lobe)[0][0] / pmf;
    return true;
}

mat4 birefringent_material_mueller(GpuMaterial m, float lambda, vec3 p, vec3 ns, vec3 ng, vec3 wo, vec3 wi,
                                   uint lobe_bits, vec3 e1) {
    if (!geometric_side_ok(ng, wo, wi, lobe_bits & 255u)) return mat4(0.0);
    LocalFrame f = local_frame(ns);
    return biref_mueller(m, lambda, p, f, to_local(f, wo), to_local(f, wi), to_local(f, e1), lobe_bits & 255u);
}

float birefringent_material_delta_pmf(vec2 eta, vec3 wo_l, uint lobe) {
    float pr = biref_reflection_pmf(abs(wo_l.z), eta.x);
    return lobe == BIREF_LOBE_REFLECTION ? pr : 1.0 - pr;
}
#endif
