// `polarizer` (src/scene/materials/polarizer.rs): an ideal thin polarizing sheet, crossed
// undeviated (docs/PHYSICS.md §6.10; bsdf/polarizer.glsl).
#ifndef GLINT_MATERIALS_POLARIZER_GLSL
#define GLINT_MATERIALS_POLARIZER_GLSL
#include "materials/material.glsl"
#include "bsdf/polarizer.glsl"

// Straight through, with pmf 1.
bool polarizer_material_sample(GpuMaterial m, vec3 wo_l, inout BsdfSample s, out vec3 wi_l) {
    wi_l = -wo_l;
    s.lobe = LOBE_TRANSMISSION | LOBE_DELTA_BIT;
    s.pdf = 1.0;
    s.weight = polarizer_unpolarized_transmittance(m);
    return true;
}

mat4 polarizer_material_mueller(GpuMaterial m, vec3 ns, vec3 ng, vec3 wo, vec3 wi, uint lobe_bits, vec3 e1) {
    if (!geometric_side_ok(ng, wo, wi, lobe_bits & 255u)) return mat4(0.0);
    LocalFrame f = local_frame(ns);
    return polarizer_mueller(m, to_local(f, -wi), to_local(f, e1), polarizer_axis(m, f.t, f.b));
}
#endif
