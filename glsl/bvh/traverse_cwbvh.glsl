// glint: closest-hit and any-hit ray traversal of an obvhs CWBVH (compressed 8-wide BVH).
//
// GLSL 4.60 include file (no #version). The including kernel declares, BEFORE including:
//     layout(std430, ...) readonly buffer ... { uvec4 bvh_nodes[]; };
//     layout(std430, ...) readonly buffer ... { vec4 bvh_triangles[]; };
// (any block/binding names; only the member names matter), both filled from
// src/scene/bvh.rs `GpuBvh` built with `BvhLayout::Cwbvh`. Provides:
//     bool trace_closest(vec3 origin, vec3 dir, float tmin, float tmax,
//                        out float t, out uint tri_id, out vec2 bary);
//     bool trace_any(vec3 origin, vec3 dir, float tmin, float tmax);
// tri_id is the ORIGINAL triangle id (index into the mesh's triangle list); bary = (u, v):
// u weights v1, v weights v2, 1-u-v weights v0. A hit needs tmin < t < tmax (strict), t in
// units of dir (dir need not be normalised). On a miss trace_closest returns t = tmax,
// tri_id = 0xffffffff, bary = (0, 0).
//
// This is a transcription of the CPU reference in src/scene/bvh.rs (`trace_cwbvh`,
// `cwbvh_hitmask`, `intersect_triangle`): same traversal order and tie rule (the first triangle
// found at the smallest t wins; a later one must be strictly closer), so CPU and GPU agree on
// the triangle and on t up to GPU division rounding.
//
// ---- Buffer layout (see src/scene/bvh.rs module docs) ----
// bvh_triangles: 3 vec4 per primitive p (BVH primitive order):
//     [3p+0] = (v0.xyz, uintBitsToFloat(original_triangle_id))  -- read with floatBitsToUint
//     [3p+1] = (e1 = v1 - v0, 0)
//     [3p+2] = (e2 = v2 - v0, 0)
// bvh_nodes: 5 uvec4 per node n (root n = 0), the 80-byte obvhs CwBvhNode verbatim
// (obvhs-0.4.0/src/cwbvh/node.rs, little-endian; byte k of a word = child k, or k+4 in the
// second word of a pair):
//     [5n+0] = (p.x, p.y, p.z as float bits, e.x | e.y << 8 | e.z << 16 | imask << 24)
//     [5n+1] = (child_base_idx, primitive_base_idx, child_meta[0..4], child_meta[4..8])
//     [5n+2] = (child_min_x[0..4], child_min_x[4..8], child_max_x[0..4], child_max_x[4..8])
//     [5n+3] = same for y,   [5n+4] = same for z
//   p: node box minimum; e: per-axis exponent, scale = uintBitsToFloat(e << 23); child box
//   (world) = p + scale * q for the 8-bit quantised q. imask bit i: child i is an inner node.
//   child_meta (obvhs): 0 = empty slot; inner child: 0b001 << 5 | (24 + slot); leaf child:
//   (unary primitive count) << 5 | offset from primitive_base_idx.
// Child nodes of a node are stored contiguously from child_base_idx in slot order; the CWBVH
// builder orders slots so that XOR-ing the slot with the ray octant gives front-to-back order.
//
// Options (#define before including): GLINT_CWBVH_STACK_SIZE (default 32, as obvhs'
// TRAVERSAL_STACK_SIZE). On overflow the newest entry is overwritten (obvhs StackStack
// semantics; the CPU reference does the same): results may miss geometry, traversal never
// hangs nor indexes out of bounds. obvhs CWBVHs are shallow (depth ~8 for 1M triangles).

#ifndef GLINT_BVH_TRAVERSE_CWBVH_GLSL
#define GLINT_BVH_TRAVERSE_CWBVH_GLSL

#include "bvh/triangle.glsl"

#ifndef GLINT_CWBVH_STACK_SIZE
#define GLINT_CWBVH_STACK_SIZE 32
#endif

// Relative rounding slack of the child-box test (bvh.rs CWBVH_SLACK = 2^-20).
#define GLINT_CWBVH_SLACK 9.5367431640625e-7

// obvhs cwbvh::ray_get_octant_inv4, from the sign of the reciprocal direction (= sign bit of
// the direction). Each byte holds the inverted octant (7 - octant).
uint glint_cwbvh_octant_inv4(vec3 inv) {
    return (inv.x < 0.0 ? 0u : 0x04040404u) | (inv.y < 0.0 ? 0u : 0x02020202u) |
           (inv.z < 0.0 ? 0u : 0x01010101u);
}

// Four children (one 32-bit word of each per-child byte array) of the node test below.
// obvhs CwBvhNode::get_child_and_index_bits + intersect_ray_basic, 32 bits at a time.
uint glint_cwbvh_intersect_4(uint meta4, uint lo_x4, uint hi_x4, uint lo_y4, uint hi_y4,
                             uint lo_z4, uint hi_z4, vec3 adj_inv, vec3 adj_org, bvec3 neg,
                             float slack, float tmin, float tmax, uint oct_inv4) {
    // Inner children have meta 0b00111xxx (24 + slot): bits 3 and 4 both set, never for leaves.
    uint is_inner4 = (meta4 & (meta4 << 1u)) & 0x10101010u;
    uint inner_mask4 = (is_inner4 >> 4u) * 0xffu;
    // Inner: traversal priority (24 + slot) ^ octant -> hit bit 24..31. Leaf: primitive offset.
    uint bit_index4 = (meta4 ^ (oct_inv4 & inner_mask4)) & 0x1f1f1f1fu;
    // Inner: 1. Leaf: unary primitive count (1, 3 or 7). Empty slot: 0.
    uint child_bits4 = (meta4 >> 5u) & 0x07070707u;
    uint hitmask = 0u;
    for (uint j = 0u; j < 4u; ++j) {
        uint s = 8u * j;
        vec3 lo = vec3(float((lo_x4 >> s) & 0xffu), float((lo_y4 >> s) & 0xffu), float((lo_z4 >> s) & 0xffu));
        vec3 hi = vec3(float((hi_x4 >> s) & 0xffu), float((hi_y4 >> s) & 0xffu), float((hi_z4 >> s) & 0xffu));
        vec3 near_q = mix(lo, hi, neg);
        vec3 far_q = mix(hi, lo, neg);
        vec3 t0 = near_q * adj_inv + adj_org;
        vec3 t1 = far_q * adj_inv + adj_org;
        float tn = max(glint_bvh_max3(t0) - slack, tmin);
        float tf = min(glint_bvh_min3(t1) + slack, tmax);
        if (tn <= tf) {
            hitmask |= ((child_bits4 >> s) & 0xffu) << ((bit_index4 >> s) & 0xffu);
        }
    }
    return hitmask;
}

// Child hit mask of node `node` (bvh.rs `cwbvh_hitmask`): bits 24..31 = inner children hit, by
// traversal priority; bits 0..23 = leaf primitives hit (bit i = primitive prim_base + i).
// The ray is transformed into the node's quantised frame: t = q * (scale / d) + (p - o) / d.
uint glint_cwbvh_intersect_node(uint node, vec3 o, vec3 inv, float tmin, float tmax,
                                uint oct_inv4, out uint child_base, out uint prim_base,
                                out uint imask) {
    uvec4 n0 = bvh_nodes[5u * node + 0u];
    uvec4 n1 = bvh_nodes[5u * node + 1u];
    uvec4 n2 = bvh_nodes[5u * node + 2u];
    uvec4 n3 = bvh_nodes[5u * node + 3u];
    uvec4 n4 = bvh_nodes[5u * node + 4u];
    child_base = n1.x;
    prim_base = n1.y;
    imask = n0.w >> 24u;
    vec3 p = uintBitsToFloat(n0.xyz);
    vec3 e = uintBitsToFloat((uvec3(n0.w, n0.w >> 8u, n0.w >> 16u) & 0xffu) << 23u);
    vec3 adj_inv = e * inv;
    vec3 adj_org = (p - o) * inv;
    // Widen each interval so rays through faces/edges/corners are never culled by rounding.
    float slack = GLINT_CWBVH_SLACK * (glint_bvh_max3(abs(adj_org)) + 255.0 * glint_bvh_max3(abs(adj_inv)));
    bvec3 neg = lessThan(inv, vec3(0.0));
    return glint_cwbvh_intersect_4(n1.z, n2.x, n2.z, n3.x, n3.z, n4.x, n4.z, adj_inv, adj_org, neg,
                                   slack, tmin, tmax, oct_inv4) |
           glint_cwbvh_intersect_4(n1.w, n2.y, n2.w, n3.y, n3.w, n4.y, n4.w, adj_inv, adj_org, neg,
                                   slack, tmin, tmax, oct_inv4);
}

// obvhs traverse! macro (obvhs-0.4.0/src/cwbvh/traverse_macro.rs). Returns the primitive (BVH
// order) of the closest hit, or of the first hit found if any_hit.
bool glint_cwbvh_trace(vec3 o, vec3 d, float tmin, float tmax, bool any_hit,
                       out float t_hit, out uint prim_hit, out vec2 bary_hit) {
    t_hit = tmax;
    prim_hit = GLINT_BVH_NO_TRIANGLE;
    bary_hit = vec2(0.0);
    vec3 inv = glint_bvh_safe_inverse(d);
    uint oct_inv4 = glint_cwbvh_octant_inv4(inv);
    uint node_count = uint(bvh_nodes.length()) / 5u;
    uint prim_count = uint(bvh_triangles.length()) / 3u;

    uvec2 stack[GLINT_CWBVH_STACK_SIZE];
    uint sp = 0u;
    // (child base, hit bits 24..31 | imask 0..7): the root is "child 0 of a virtual node".
    uvec2 current_group = uvec2(0u, 0x80000000u);
    // (primitive base, hit primitive bits 0..23)
    uvec2 primitive_group = uvec2(0u);
    bool hit = false;

    while (true) {
        // Intersect the pending primitives, highest bit first.
        while (primitive_group.y != 0u) {
            uint local = uint(findMSB(primitive_group.y));
            primitive_group.y &= ~(1u << local);
            uint prim = primitive_group.x + local;
            float t;
            vec2 uv;
            if (prim < prim_count && glint_bvh_intersect_triangle(o, d, prim, tmin, tmax, t, uv)) {
                tmax = t;
                t_hit = t;
                prim_hit = prim;
                bary_hit = uv;
                hit = true;
                if (any_hit) {
                    return true;
                }
            }
        }
        primitive_group = uvec2(0u);

        if ((current_group.y & 0xff000000u) != 0u) {
            // Next child node of the current group, in octant order.
            uint hits_imask = current_group.y;
            uint child_index_offset = uint(findMSB(hits_imask));
            uint child_index_base = current_group.x;
            current_group.y &= ~(1u << child_index_offset);
            if ((current_group.y & 0xff000000u) != 0u) {
                // Push the rest of the group (StackStack::push: overwrite the top when full).
                stack[sp] = current_group;
                sp = min(sp + 1u, uint(GLINT_CWBVH_STACK_SIZE) - 1u);
            }
            uint slot_index = (child_index_offset - 24u) ^ (oct_inv4 & 0xffu);
            uint relative_index = uint(bitCount(hits_imask & ~(0xffffffffu << slot_index)));
            uint child = child_index_base + relative_index;
            if (child >= node_count) {
                break; // corrupt buffer: stop rather than read out of bounds
            }
            uint child_base, prim_base, imask;
            uint hitmask = glint_cwbvh_intersect_node(child, o, inv, tmin, tmax, oct_inv4,
                                                      child_base, prim_base, imask);
            current_group = uvec2(child_base, (hitmask & 0xff000000u) | imask);
            primitive_group = uvec2(prim_base, hitmask & 0x00ffffffu);
        } else {
            current_group = uvec2(0u);
        }

        if (primitive_group.y == 0u && (current_group.y & 0xff000000u) == 0u) {
            if (sp == 0u) {
                break;
            }
            sp -= 1u;
            current_group = stack[sp];
        }
    }
    return hit;
}

bool trace_closest(vec3 origin, vec3 dir, float tmin, float tmax, out float t, out uint tri_id,
                   out vec2 bary) {
    uint prim;
    bool hit = glint_cwbvh_trace(origin, dir, tmin, tmax, false, t, prim, bary);
    tri_id = hit ? glint_bvh_triangle_id(prim) : GLINT_BVH_NO_TRIANGLE;
    return hit;
}

bool trace_any(vec3 origin, vec3 dir, float tmin, float tmax) {
    float t;
    uint prim;
    vec2 bary;
    return glint_cwbvh_trace(origin, dir, tmin, tmax, true, t, prim, bary);
}

#endif // GLINT_BVH_TRAVERSE_CWBVH_GLSL
