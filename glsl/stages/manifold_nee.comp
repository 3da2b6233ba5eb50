#version 460
// Variants: the bvh axis of src/layout.rs KERNEL_AXES.
// Stage 4b, manifold NEE (docs/manifold-nee.md): for each anchor the sample stage queued (a
// non-delta vertex), connect a distant light through a smooth dielectric body: pick a light
// and a direction in its disc, a caster triangle by its area projected toward the light, a
// seed point on it, solve the specular chain (lights/specular_chain.glsl), test both free
// segments, record the chain's two refraction vertices after the anchor and push a solve
// connection (CONNECT_MANIFOLD). The solve evaluates the anchor's BSDF toward p₂ and the
// refractions' Mueller matrices; this stage supplies the path factor
// |n_g₁·ω_l| / (|det J| p(ω_l) p(caster)). Escapes along such chains skip the distant lights
// (solve.comp), so each path is counted once (MIS weight 1) [A].
#include "common/kernel.glsl"
#include "common/math.glsl"
#include "common/rng.glsl"
#include "common/queues.glsl"
#ifdef BVH_LAYOUT_BVH2
#include "bvh/traverse_bvh2.glsl"
#else
#include "bvh/traverse_cwbvh.glsl"
#endif
#include "lights/lights.glsl"
#include "lights/specular_chain.glsl"
#include "bsdf/lobe.glsl"

// Index k of the caster whose CDF interval (light `light`) contains u.
uint caster_search(uint light, float u, out float pmf) {
    uint base = GLOBALS.emitter_count + 1u + light * (GLOBALS.caster_count + 1u);
    uint lo = 0u, hi = GLOBALS.caster_count;
    while (lo + 1u < hi) {
        uint mid = (lo + hi) >> 1u;
        if (emitter_cdf[base + mid] <= u) lo = mid; else hi = mid;
    }
    pmf = emitter_cdf[base + lo + 1u] - emitter_cdf[base + lo];
    return lo;
}

void write_vertex(uint v, uint slot, Surface s, vec3 wo, vec3 wi) {
    path_vertices[vertex_index(VERTEX_POSITION, v, slot)] = vec4(s.position, uintBitsToFloat(s.material));
    path_vertices[vertex_index(VERTEX_SHADING_NORMAL, v, slot)] = vec4(s.ns, uintBitsToFloat(LOBE_TRANSMISSION | LOBE_DELTA_BIT));
    // .w: the Lambertian prefix length that the sample stage wrote ahead (sample_bsdf.comp).
    path_vertices[vertex_index(VERTEX_GEOMETRIC_NORMAL, v, slot)].xyz = s.ng;
    path_vertices[vertex_index(VERTEX_OUTGOING, v, slot)] = vec4(wo, 0.0);
    path_vertices[vertex_index(VERTEX_INCIDENT, v, slot)] = vec4(wi, 0.0);
}

void main() {
    uint j = thread_index();
    if (j >= queue_counters[QUEUE_MANIFOLD]) return;
    uint slot = manifold_slot_at(j);
    float factor = manifold_factor_at(j);
    uint b = push.bounce;
    float lambda = path_scalars[slot].x;
    // Its own random stream (pixel, pass, bounce), so the path's stream is the same with and
    // without manifold NEE.
    uint rng = rng_seed(path_state[slot].y, push.sample_index, pcg_hash(GLOBALS.seed ^ (b * 2654435761u + 0x6d2b79f5u)));
    float u_light = rng_next(rng);
    vec2 u_disc = rng_next2(rng);
    float u_caster = rng_next(rng);
    vec2 u_seed = rng_next2(rng);

    // A distant light, uniformly, then a direction in its disc.
    uint li = min(uint(u_light * float(GLOBALS.distant_count)), GLOBALS.distant_count - 1u);
    GpuLight l = lights[li];
    vec3 to_light = l.to_light.xyz;
    float p_dir = 1.0 / float(GLOBALS.distant_count);
    if (l.to_light.w < 1.0) {
        to_light = to_world(sample_uniform_cone(u_disc, l.to_light.w), l.to_light.xyz);
        p_dir /= l.solid_angle;
    }
    // A caster, then a uniform seed point on it.
    float p_caster;
    uint k = caster_search(li, u_caster, p_caster);
    if (!(p_caster > 0.0)) return;
    uint tri = emitter_triangles[GLOBALS.emitter_count + k];
    CasterPlane cp = caster_plane(tri);
    uvec4 tv = triangle_vertices[tri];
    vec3 v0 = vertex_positions[tv.x].xyz, v1 = vertex_positions[tv.y].xyz, v2 = vertex_positions[tv.z].xyz;
    vec3 x = path_vertices[vertex_index(VERTEX_POSITION, b, slot)].xyz;
    vec3 ng_x = path_vertices[vertex_index(VERTEX_GEOMETRIC_NORMAL, b, slot)].xyz;
    // Seeds: a uniform point, then the centroid (mid_point) and the points halfway to each vertex. Newton
    // needs a seed whose own chain is valid (enters, exits, no TIR); on flat faces every valid
    // seed reaches the triangle's solution, so trying a few more only fills in where the random
    // one fell on a part of the face that reflects totally or exits elsewhere. The first
    // solution inside the triangle is taken [A: several solutions in one triangle, through
    // different exit faces, are not summed].
    ChainPoint c;
    float det_j;
    bool found = false;
    vec3 mid_point = (v0 + v1 + v2) / 3.0;
    float su = sqrt(u_seed.x);
    for (uint k = 0u; k < 5u && !found; ++k) {
        vec3 q = k == 0u ? (1.0 - su) * v0 + (u_seed.y * su) * v1 + ((1.0 - u_seed.y) * su) * v2
               : (k == 1u ? mid_point : 0.5 * (mid_point + (k == 2u ? v0 : (k == 3u ? v1 : v2))));
        vec2 u = vec2(dot(q - cp.o, cp.e1), dot(q - cp.o, cp.e2));
        found = solve_chain(tri, cp, u, x, to_light, lambda, c, det_j);
    }
    if (!found) return;

    // The two free segments: anchor → p₂ and p₁ → the light.
    float eps = GLOBALS.ray_epsilon;
    vec3 to_p2 = c.s2.position - x;
    float dist = length(to_p2);
    vec3 wi_x = to_p2 / dist;
    // Both ends offset off their surfaces, so the segment tests only what lies between.
    vec3 o = offset_origin(x, ng_x, wi_x, eps);
    vec3 oe = offset_origin(c.s2.position, c.s2.ng, -wi_x, eps) - o;
    float l_oe = length(oe);
    if (dot(oe, wi_x) <= 0.0 || trace_any(o, oe / l_oe, 0.0, l_oe)) return;
    if (trace_any(offset_origin(c.s1.position, cp.ng, to_light, eps), to_light, 0.0, 1e30)) return;

    float w = factor * abs(dot(cp.ng, to_light)) / (det_j * p_dir * p_caster);
    if (!(w > 0.0) || isinf(w)) return;
    // The chain's vertices after the anchor: p₂ (light leaving the body toward x), p₁ (light
    // entering from the light).
    write_vertex(b + 1u, slot, c.s2, -wi_x, -c.d1);
    write_vertex(b + 2u, slot, c.s1, c.d1, to_light);
    solve_push(uvec4(slot, b + 1u + MANIFOLD_CHAIN, light_ref(LIGHT_KIND_DISTANT, li), CONNECT_MANIFOLD),
               vec4(to_light, w), vec4(0.0, p_dir, 1.0, 1e30));
}
