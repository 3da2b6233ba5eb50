#version 460
// Variants: the bvh axis of src/layout.rs KERNEL_AXES.
// Stage 2, intersect: closest hit of each queued ray through the BVH. Hits go to the hit
// queue; escaped rays become environment/sun connections in the solve queue.
#include "common/kernel.glsl"
#include "common/math.glsl"
#include "common/queues.glsl"
#ifdef BVH_LAYOUT_BVH2
#include "bvh/traverse_bvh2.glsl"
#else
#include "bvh/traverse_cwbvh.glsl"
#endif
#include "lights/lights.glsl"

void main() {
    uint j = thread_index();
    uint qin = push.parity == 0u ? QUEUE_RAY0 : QUEUE_RAY1;
    if (j >= queue_counters[qin]) return;
    vec4 o = ray_origin_at(push.parity, j);
    vec4 d = ray_direction_at(push.parity, j);
    float t;
    uint tri;
    vec2 bary;
    if (trace_closest(o.xyz, d.xyz, o.w, d.w, t, tri, bary)) {
        uint k = atomicAdd(queue_counters[QUEUE_HIT], 1u);
        hit_ray[k] = j;
        hit_data[k] = vec4(t, bary, uintBitsToFloat(tri));
        return;
    }
    uint slot = ray_slot_at(push.parity, j);
    vec4 sc = path_scalars[slot];
    // An escape before any non-delta vertex: the albedo guide is white (docs/denoising.md).
    if ((GLOBALS.film_flags & FILM_AOV) != 0u) {
        uint ai = CONTRIBUTION_AOV_ALBEDO * WAVE + slot;
        if (path_contribution[ai].w == 0.0) {
            vec3 white = vec3(0.0);
            for (uint k = 0u; k < AOV_ALBEDO_WAVELENGTHS; ++k) white += cmf_eval(aov_albedo_wavelength(sc.x, k));
            path_contribution[ai] = vec4(white * AOV_ALBEDO_STEP, 1.0);
        }
    }
    bool finite_sun = false;
    for (uint i = 0u; i < GLOBALS.distant_count; ++i) finite_sun = finite_sun || lights[i].to_light.w < 1.0;
    if (!has_environment() && !finite_sun) return;
    // Vertex count = bounce: the ray left vertex bounce-1 along d.
    // w.z = 1: manifold NEE covers the distant lights along this chain (solve.comp skips them).
    float covered = (path_state[slot].w & PATH_CHAIN_REFRACTION) == PATH_CHAIN_COVERED ? 1.0 : 0.0;
    solve_push(uvec4(slot, push.bounce, 0u, CONNECT_ESCAPE), vec4(d.xyz, sc.y), vec4(sc.z, 0.0, covered, 0.0));
}
