// glint: closest-hit and any-hit ray traversal of an obvhs BVH2 (binary BVH).
//
// GLSL 4.60 include file (no #version). The including kernel declares, BEFORE including:
//     layout(std430, ...) readonly buffer ... { uvec4 bvh_nodes[]; };
//     layout(std430, ...) readonly buffer ... { vec4 bvh_triangles[]; };
// (any block/binding names; only the member names matter), both filled from
// src/scene/bvh.rs `GpuBvh` built with `BvhLayout::Bvh2`. Provides the same API as
// traverse_cwbvh.glsl (include only one of the two):
//     bool trace_closest(vec3 origin, vec3 dir, float tmin, float tmax,
//                        out float t, out uint tri_id, out vec2 bary);
//     bool trace_any(vec3 origin, vec3 dir, float tmin, float tmax);
// tri_id is the ORIGINAL triangle id; bary = (u, v): u weights v1, v weights v2. A hit needs
// tmin < t < tmax (strict), t in units of dir. On a miss trace_closest returns t = tmax,
// tri_id = 0xffffffff, bary = (0, 0).
//
// Transcription of the CPU reference `GpuBvh::trace_bvh2` in src/scene/bvh.rs, itself obvhs'
// Bvh2::ray_traverse_dynamic (obvhs-0.4.0/src/bvh2/mod.rs): test both children, visit the
// nearer first, intersect leaf children at once, push the farther inner child.
//
// ---- Buffer layout (see src/scene/bvh.rs module docs) ----
// bvh_triangles: 3 vec4 per primitive p (BVH primitive order):
//     [3p+0] = (v0.xyz, uintBitsToFloat(original_triangle_id)), [3p+1] = (v1 - v0, 0),
//     [3p+2] = (v2 - v0, 0)
// bvh_nodes: 2 uvec4 per node n (root n = 0), repacked from obvhs Bvh2Node:
//     [2n+0] = (aabb.min.xyz as float bits, prim_count)
//     [2n+1] = (aabb.max.xyz as float bits, first_index)
//   prim_count == 0: inner node, children are nodes first_index and first_index + 1;
//   else leaf with primitives first_index .. first_index + prim_count - 1.
//
// Options (#define before including): GLINT_BVH2_STACK_SIZE (default 64). On overflow the
// newest entry is overwritten (as the CPU reference): results may miss geometry, traversal
// never hangs nor indexes out of bounds. GpuBvh::max_depth (~25 for 1M triangles) tells
// whether a tree fits.

#ifndef GLINT_BVH_TRAVERSE_BVH2_GLSL
#define GLINT_BVH_TRAVERSE_BVH2_GLSL

#include "bvh/triangle.glsl"

#ifndef GLINT_BVH2_STACK_SIZE
#define GLINT_BVH2_STACK_SIZE 64
#endif

// Far-distance scale of the box test (bvh.rs BVH2_FAR_SCALE = 1 + 2^-21).
#define GLINT_BVH2_FAR_SCALE 1.000000476837158203125

// Slab test of node n (obvhs Aabb::intersect_ray, far distance scaled by GLINT_BVH2_FAR_SCALE
// and compared with tmin). Returns the entry distance, or +inf for a miss.
float glint_bvh2_node_t(uint n, vec3 o, vec3 inv, float tmin) {
    uvec4 a = bvh_nodes[2u * n];
    uvec4 b = bvh_nodes[2u * n + 1u];
    vec3 t1 = (uintBitsToFloat(a.xyz) - o) * inv;
    vec3 t2 = (uintBitsToFloat(b.xyz) - o) * inv;
    float t_near = glint_bvh_max3(min(t1, t2));
    float t_far = glint_bvh_min3(max(t1, t2)) * GLINT_BVH2_FAR_SCALE;
    return (t_far >= t_near && t_far >= tmin) ? t_near : GLINT_BVH_INFINITY;
}

// Intersect primitives first .. first + count - 1; true = stop (any-hit found).
bool glint_bvh2_leaf(uint first, uint count, vec3 o, vec3 d, float tmin, bool any_hit,
                     inout float tmax, inout bool hit, inout uint prim_hit, inout vec2 bary_hit) {
    uint prim_count = uint(bvh_triangles.length()) / 3u;
    uint end = min(first + count, prim_count);
    for (uint prim = first; prim < end; ++prim) {
        float t;
        vec2 uv;
        if (glint_bvh_intersect_triangle(o, d, prim, tmin, tmax, t, uv)) {
            tmax = t;
            hit = true;
            prim_hit = prim;
            bary_hit = uv;
            if (any_hit) {
                return true;
            }
        }
    }
    return false;
}

bool glint_bvh2_trace(vec3 o, vec3 d, float tmin, float tmax, bool any_hit,
                      out float t_hit, out uint prim_hit, out vec2 bary_hit) {
    prim_hit = GLINT_BVH_NO_TRIANGLE;
    bary_hit = vec2(0.0);
    bool hit = false;
    vec3 inv = glint_bvh_safe_inverse(d);
    uint node_count = uint(bvh_nodes.length()) / 2u;

    if (!(glint_bvh2_node_t(0u, o, inv, tmin) < tmax)) {
        t_hit = tmax;
        return false;
    }
    uint root_count = bvh_nodes[0].w;
    if (root_count != 0u) {
        glint_bvh2_leaf(bvh_nodes[1].w, root_count, o, d, tmin, any_hit, tmax, hit, prim_hit, bary_hit);
        t_hit = tmax;
        return hit;
    }

    uint stack[GLINT_BVH2_STACK_SIZE];
    uint sp = 0u;
    uint current = bvh_nodes[1].w;
    while (true) {
        if (current + 1u >= node_count) {
            break; // corrupt buffer: stop rather than read out of bounds
        }
        uint near_node = current;
        uint far_node = current + 1u;
        float t_near = glint_bvh2_node_t(near_node, o, inv, tmin);
        float t_far = glint_bvh2_node_t(far_node, o, inv, tmin);
        if (t_near > t_far) {
            uint tmp_node = near_node;
            near_node = far_node;
            far_node = tmp_node;
            float tmp_t = t_near;
            t_near = t_far;
            t_far = tmp_t;
        }
        uint near_count = bvh_nodes[2u * near_node].w;
        uint near_first = bvh_nodes[2u * near_node + 1u].w;
        uint far_count = bvh_nodes[2u * far_node].w;
        uint far_first = bvh_nodes[2u * far_node + 1u].w;

        bool go_near = t_near < tmax;
        if (go_near && near_count != 0u) {
            if (glint_bvh2_leaf(near_first, near_count, o, d, tmin, any_hit, tmax, hit, prim_hit, bary_hit)) {
                break;
            }
            go_near = false;
        }
        bool go_far = t_far < tmax;
        if (go_far && far_count != 0u) {
            if (glint_bvh2_leaf(far_first, far_count, o, d, tmin, any_hit, tmax, hit, prim_hit, bary_hit)) {
                break;
            }
            go_far = false;
        }

        if (go_near && go_far) {
            current = near_first;
            stack[sp] = far_first;
            sp = min(sp + 1u, uint(GLINT_BVH2_STACK_SIZE) - 1u);
        } else if (go_near) {
            current = near_first;
        } else if (go_far) {
            current = far_first;
        } else {
            if (sp == 0u) {
                break;
            }
            sp -= 1u;
            current = stack[sp];
        }
    }
    t_hit = tmax;
    return hit;
}

bool trace_closest(vec3 origin, vec3 dir, float tmin, float tmax, out float t, out uint tri_id,
                   out vec2 bary) {
    uint prim;
    bool hit = glint_bvh2_trace(origin, dir, tmin, tmax, false, t, prim, bary);
    tri_id = hit ? glint_bvh_triangle_id(prim) : GLINT_BVH_NO_TRIANGLE;
    return hit;
}

bool trace_any(vec3 origin, vec3 dir, float tmin, float tmax) {
    float t;
    uint prim;
    vec2 bary;
    return glint_bvh2_trace(origin, dir, tmin, tmax, true, t, prim, bary);
}

#endif // GLINT_BVH_TRAVERSE_BVH2_GLSL
