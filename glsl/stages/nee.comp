#version 460
// Variants: the bvh axis of src/layout.rs KERNEL_AXES.
// Stage 4, NEE: any-hit occlusion of each shadow ray; visible ones become solve connections.
#include "common/kernel.glsl"
#include "common/queues.glsl"
#ifdef BVH_LAYOUT_BVH2
#include "bvh/traverse_bvh2.glsl"
#else
#include "bvh/traverse_cwbvh.glsl"
#endif

void main() {
    uint j = thread_index();
    if (j >= queue_counters[QUEUE_SHADOW]) return;
    vec4 o = shadow_origin_at(j);
    vec4 dir_factor = shadow_direction_factor_at(j);
    if (trace_any(o.xyz, dir_factor.xyz, 0.0, o.w)) return;
    solve_push(shadow_info_at(j), dir_factor, shadow_weights_at(j));
}
