#version 460
// @variant bvh2 BVH_LAYOUT_BVH2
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
    vec4 o = shadow_data[0u * WAVE + j];
    vec4 dir_factor = shadow_data[1u * WAVE + j];
    if (trace_any(o.xyz, dir_factor.xyz, 0.0, o.w)) return;
    solve_push(shadow_info_at(j), dir_factor, shadow_data[2u * WAVE + j]);
}
