#version 460
// Variants: the bvh axis of src/layout.rs KERNEL_AXES.
// Test kernel: closest-hit and any-hit traversal of test rays.
// aux_input[2i] = (origin, tmin), aux_input[2i+1] = (direction, tmax);
// aux_output[i] = (t, triangle id bits, closest hit found, any hit found).
#include "common/kernel.glsl"
#ifdef BVH_LAYOUT_BVH2
#include "bvh/traverse_bvh2.glsl"
#else
#include "bvh/traverse_cwbvh.glsl"
#endif

void main() {
    uint i = thread_index();
    if (i >= push.wave_count) return;
    vec4 o = aux_input[2u * i];
    vec4 d = aux_input[2u * i + 1u];
    float t;
    uint tri;
    vec2 bary;
    bool hit = trace_closest(o.xyz, d.xyz, o.w, d.w, t, tri, bary);
    bool any_hit = trace_any(o.xyz, d.xyz, o.w, d.w);
    aux_output[i] = vec4(hit ? t : -1.0, uintBitsToFloat(hit ? tri : 0xffffffffu), hit ? 1.0 : 0.0, any_hit ? 1.0 : 0.0);
}
