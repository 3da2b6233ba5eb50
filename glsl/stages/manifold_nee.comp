#version 460
// Variants: the bvh axis of src/layout.rs KERNEL_AXES.
// Stage 4b, manifold NEE (docs/manifold-nee.md): for each anchor the sample stage queued (a
// non-delta vertex), one of two specular chains, each chosen with probability ½ where both
// apply:
// - Refraction: connect a light through a smooth dielectric body (or a transmission grating
//   interface of one, in a drawn order): pick a light (a distant
//   light and a direction in its disc, or a point y on an emissive triangle, or a point light),
//   a caster triangle by its area projected toward the light, a seed point on it, solve the
//   chain (lights/specular_chain.glsl), test both free segments, record the chain's two
//   refraction vertices after the anchor and push a CONNECT_MANIFOLD solve connection with the
//   path factor |n_g₁·ω_l| / (|det J| p(ω_l) p(caster)) (a lamp point: × |n_y·ω| / r₁² over
//   the area density p(y) instead of p(ω_l); a point light: over its selection probability).
// - Reflection: connect a point on an emissive triangle, or a point light, through one delta
//   reflection on a mirror caster group (lights/mirror_chain.glsl): record the reflection vertex
//   and push a CONNECT_MANIFOLD_REFLECTION connection with |n_y·d| / (|det J| p(y) p(group))
//   (a point light: r² / (|det J| p(light)), as light_emission divides by r²).
// The solve evaluates the anchor's BSDF toward the chain and the chain's Mueller matrices.
// BSDF-sampled paths of the same shapes skip those lights (solve.comp for escapes,
// sample_bsdf.comp for emitter hits), so each path is counted once (MIS weight 1) [A].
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
#include "lights/mirror_chain.glsl"
#include "scene/texture.glsl"
#include "bsdf/lobe.glsl"

// Index k of the caster whose CDF interval (light `light`) contains u, and the probability of
// a chain through its plane group (render::gpu_scene::caster_cdfs: a distant light's chain
// may end anywhere on the group, a lamp's on the triangle only).
uint caster_search(uint light, float u, out float pmf) {
    uint base = refraction_light_table(light);
    uint lo = 0u, hi = GLOBALS.caster_count;
    while (lo + 1u < hi) {
        uint mid = (lo + hi) >> 1u;
        if (emitter_cdf[base + mid] <= u) lo = mid; else hi = mid;
    }
    pmf = emitter_cdf[base + lo + 1u] > emitter_cdf[base + lo] ? emitter_cdf[base + GLOBALS.caster_count + 1u + lo] : 0.0;
    return lo;
}

void write_vertex(uint v, uint slot, Surface s, vec3 wo, vec3 wi, uint lobe) {
    path_vertices[vertex_index(VERTEX_POSITION, v, slot)] = vec4(s.position, uintBitsToFloat(s.material));
    path_vertices[vertex_index(VERTEX_SHADING_NORMAL, v, slot)] = vec4(s.ns, uintBitsToFloat(lobe | LOBE_DELTA_BIT));
    // .w: the Lambertian prefix length that the sample stage wrote ahead (sample_bsdf.comp).
    path_vertices[vertex_index(VERTEX_GEOMETRIC_NORMAL, v, slot)].xyz = s.ng;
    path_vertices[vertex_index(VERTEX_OUTGOING, v, slot)] = vec4(wo, uintBitsToFloat(uv_pack(s.uv)));
    path_vertices[vertex_index(VERTEX_INCIDENT, v, slot)] = vec4(wi, 0.0);
}

// A refraction chain vertex's order bits: a grating's order, none at a smooth dielectric.
uint chain_lobe_bits(Surface s, int order) {
    return material_is(materials[s.material], MATERIAL_GRATING) ? grating_lobe_bits(ivec2(order, 0)) : 0u;
}

// The reflection chain from anchor x (geometric normal ng_x) at bounce b and the path's λ₀,
// with the path factor `factor` (already divided by the technique's probability) and four
// uniform numbers.
void reflection_chain(uint slot, uint b, vec3 x, vec3 ng_x, float lambda, float factor, float u_light,
                      vec2 u_point, float u_group, float u_order) {
    // A lamp: the emissive triangles together, or one point light, uniformly.
    uint lamps = chain_lamp_count();
    if (lamps == 0u) return;
    float ul = u_light * float(lamps);
    uint li = min(uint(ul), lamps - 1u);
    ul = fract(ul);
    float p = 1.0 / float(lamps), density;
    vec3 ng_y;
    uint ref;
    vec3 y = chain_lamp_point(li, ul, u_point, ng_y, density, ref);
    p *= density;
    if (!(p > 0.0)) return;
    // A group by area, a caster in it by area, then seeds: the reflection point of the group's
    // bounding sphere (close on a sphere; a ray toward it that misses the group fails at once),
    // then the point where the caster's plane reflects y toward x (exact on flat pieces).
    MirrorGroup m;
    float u_tri;
    uint g = mirror_group_search(u_group, m, u_tri);
    p *= m.cdf_hi - m.cdf_lo;
    if (!(p > 0.0) || m.count == 0u) return;
    // A one-sided lamp lights nothing behind its plane.
    if (light_kind(ref) == LIGHT_KIND_TRIANGLE &&
        (materials[triangle_vertices[light_index(ref)].w].flags & MATERIAL_TWO_SIDED_EMISSION) == 0u &&
        dot(m.centre - y, ng_y) <= -m.radius)
        return;
    uint tri = mirror_caster_search(g, m, u_tri);
    // A lone flat caster reflects toward x only what comes from x's side of its plane.
    if (m.count == 1u) {
        uvec4 tv = triangle_vertices[tri];
        vec3 p0 = vertex_positions[tv.x].xyz;
        vec3 n = cross(vertex_positions[tv.y].xyz - p0, vertex_positions[tv.z].xyz - p0);
        if (!(dot(x - p0, n) * dot(y - p0, n) > 0.0)) return;
    }
    // A grating's order by its power (materials/grating.glsl grating_mirror_order), over every
    // order that can propagate between two directions at some wavelength (§4.2): its probability
    // depends neither on the unknown point nor, for order 0, on λ. Groups hold one material
    // (render::gpu_scene::mirror_groups).
    GpuMaterial caster = materials[triangle_vertices[tri].w];
    int max_order = mirror_max_order(caster);
    float p_order = 1.0;
    int order = max_order > 0 ? grating_mirror_order(caster, lambda, u_order, p_order) : 0;
    p *= p_order;
    MirrorChain c;
    float det_j;
    bool found = false;
    for (uint k = m.count == 1u ? 1u : 0u; k < 2u && !found; ++k) {
        vec3 q = k == 0u ? sphere_reflection_point(x, y, m.centre, m.radius) : plane_reflection_point(tri, x, y);
        // A grating's order leaves the mirror's direction: the seed solves the grating equation
        // on the caster's plane.
        if (k == 1u && max_order > 0) {
            if (!grating_plane_seed(tri, x, y, lambda, order, q)) continue;
            // A lone flat caster whose plane has its root outside it has no solution on it (the
            // root is unique, grating_plane_seed): no trace.
            vec2 bq = triangle_barycentric(tri, q);
            if (m.count == 1u && (min(bq.x, bq.y) < -1e-3 || bq.x + bq.y > 1.001)) continue;
        }
        vec3 w0 = q - x;
        if (!(dot(w0, w0) > 0.0)) continue;
        found = solve_mirror_chain(x, ng_x, normalize(w0), int(g), y, lambda, order, c, det_j);
    }
    if (!found) return;

    // The lamp's side and the free segment p → y (x → p is the chain's closest hit).
    vec3 to_y = y - c.s.position;
    float dist = length(to_y);
    if (!(dist > 0.0)) return;
    float cos_y = 1.0;
    if (light_kind(ref) == LIGHT_KIND_TRIANGLE) {
        uint tri_y = light_index(ref);
        if (!emits_toward(triangle_vertices[tri_y].w, ng_y, c.d)) return;
        cos_y = abs(dot(ng_y, c.d));
    } else {
        cos_y = dist * dist;  // light_emission divides the intensity by r²
    }
    float eps = GLOBALS.ray_epsilon;
    if (trace_any(offset_origin(c.s.position, c.s.ng, c.d, eps), c.d, 0.0, dist * (1.0 - 1e-4))) return;
    float w = factor * cos_y / (det_j * p);
    if (!(w > 0.0) || isinf(w)) return;
    // A grating's vertex records its order (bsdf/grating_bsdf.glsl grating_lobe_bits).
    uint lobe = mirror_diffracts(materials[c.s.material]) ? grating_lobe_bits(ivec2(order, 0)) : 0u;
    write_vertex(b + 1u, slot, c.s, -c.w, c.d, LOBE_REFLECTION | lobe);
    solve_push(uvec4(slot, b + 2u, ref, CONNECT_MANIFOLD_REFLECTION), vec4(c.d, w), vec4(0.0, 0.0, 1.0, dist));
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
    float u_technique = rng_next(rng);
    vec2 u_order = rng_next2(rng);

    // The techniques that fit this anchor's depth (sample_bsdf.comp queued it for either).
    bool refraction = GLOBALS.caster_count > 0u && refraction_light_count() > 0u && b + 1u + MANIFOLD_CHAIN <= GLOBALS.max_depth;
    bool reflection = GLOBALS.mirror_count > 0u && b + 2u <= GLOBALS.max_depth;
    if (refraction && reflection) {
        factor *= 2.0;
        if (u_technique >= 0.5) refraction = false; else reflection = false;
    }
    if (reflection) {
        vec3 xr = path_vertices[vertex_index(VERTEX_POSITION, b, slot)].xyz;
        vec3 ng_r = path_vertices[vertex_index(VERTEX_GEOMETRIC_NORMAL, b, slot)].xyz;
        reflection_chain(slot, b, xr, ng_r, lambda, factor, u_light, u_disc, u_caster, u_seed.x);
        return;
    }
    if (!refraction) return;

    // A light of the chain uniformly (each distant light, the emissive triangles together, each
    // point light), then a direction in a distant light's disc or a point y on the lamp.
    uint lights_n = refraction_light_count();
    float ul = u_light * float(lights_n);
    uint li = min(uint(ul), lights_n - 1u);
    ul = fract(ul);
    float p_light = 1.0 / float(lights_n);  // × the direction's or y's density below
    vec4 light;
    uint ref;
    vec3 ng_y = vec3(0.0);
    if (li < GLOBALS.distant_count) {
        GpuLight l = lights[li];
        light = vec4(l.to_light.xyz, 0.0);
        if (l.to_light.w < 1.0) {
            light.xyz = to_world(sample_uniform_cone(u_disc, l.to_light.w), l.to_light.xyz);
            p_light /= l.solid_angle;
        }
        ref = light_ref(LIGHT_KIND_DISTANT, li);
    } else {
        float density;
        light = vec4(chain_lamp_point(li - GLOBALS.distant_count, ul, u_disc, ng_y, density, ref), 1.0);
        p_light *= density;
    }
    if (!(p_light > 0.0)) return;
    // A caster by the light's CDF, then a uniform seed point on it.
    float p_caster;
    uint k = caster_search(li, u_caster, p_caster);
    if (!(p_caster > 0.0)) return;
    uint tri = emitter_triangles[GLOBALS.emitter_count + k];
    CasterPlane cp = caster_plane(tri);
    uvec4 tv = triangle_vertices[tri];
    vec3 v0 = vertex_positions[tv.x].xyz, v1 = vertex_positions[tv.y].xyz, v2 = vertex_positions[tv.z].xyz;
    vec3 x = path_vertices[vertex_index(VERTEX_POSITION, b, slot)].xyz;
    vec3 ng_x = path_vertices[vertex_index(VERTEX_GEOMETRIC_NORMAL, b, slot)].xyz;
    // Seeds: where the straight line from x toward the light crosses the caster's plane (close to
    // the solution through thin or flat bodies; from a lamp, the chains of far seeds diverge from
    // x and fail at once), a uniform point, then the centroid (mid_point) and the points halfway
    // to each vertex. Newton needs a seed whose own chain is valid (enters, exits, no TIR); on
    // flat faces under a distant light every valid seed reaches the triangle's solution, so
    // trying a few more only fills in where one fell on a part of the face that reflects totally
    // or exits elsewhere. The first solution inside the triangle is taken [A: several solutions
    // in one triangle, through different exit faces, are not summed].
    ChainPoint c;
    float det_j;
    bool found = false;
    vec3 mid_point = (v0 + v1 + v2) / 3.0, ng_seed;
    vec3 line = light.w != 0.0 ? light.xyz - x : light.xyz;
    float den = dot(line, cp.ng), t_line = dot(cp.o - x, cp.ng) / den;
    bool line_seed = abs(den) > 1e-12 && t_line > 0.0 && (light.w == 0.0 || t_line < 1.0);
    // The grating interfaces' orders (one draw for every seed).
    ChainOrders orders = chain_orders(tri, light, lambda, u_order);
    for (uint k = line_seed ? 0u : 1u; k < 6u && !found; ++k) {
        vec3 q = k == 0u ? x + t_line * line
               : (k == 1u ? triangle_point(tri, u_seed, ng_seed)
               : (k == 2u ? mid_point : 0.5 * (mid_point + (k == 3u ? v0 : (k == 4u ? v1 : v2)))));
        vec2 u = vec2(dot(q - cp.o, cp.e1), dot(q - cp.o, cp.e2));
        found = solve_chain(tri, cp, u, x, light, lambda, orders, c, det_j);
    }
    if (!found) return;
    vec3 to_light = c.to_light;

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
    // p₁ → the light, and the lamp's factor: |n_y·ω| / r₁² for a point on an emissive triangle
    // (which must face p₁), 1 for a point light (light_emission divides by r₁², passed as the
    // connection's distance), 1 for a distant light.
    float dist_light = 1e30, g_light = 1.0;
    if (light.w != 0.0) {
        dist_light = distance(light.xyz, c.s1.position);
        if (light_kind(ref) == LIGHT_KIND_TRIANGLE) {
            if (!emits_toward(triangle_vertices[light_index(ref)].w, ng_y, to_light)) return;
            g_light = abs(dot(ng_y, to_light)) / (dist_light * dist_light);
        }
    }
    float t_light = light.w != 0.0 ? dist_light * (1.0 - 1e-4) : 1e30;
    if (trace_any(offset_origin(c.s1.position, cp.ng, to_light, eps), to_light, 0.0, t_light)) return;

    float w = factor * abs(dot(cp.ng, to_light)) * g_light / (det_j * p_light * p_caster * c.p_order);
    if (!(w > 0.0) || isinf(w)) return;
    // The chain's vertices after the anchor: p₂ (light leaving the body toward x), p₁ (light
    // entering from the light); a grating's records its order (bsdf/grating_bsdf.glsl).
    write_vertex(b + 1u, slot, c.s2, -wi_x, -c.d1, LOBE_TRANSMISSION | chain_lobe_bits(c.s2, c.order.y));
    write_vertex(b + 2u, slot, c.s1, c.d1, to_light, LOBE_TRANSMISSION | chain_lobe_bits(c.s1, c.order.x));
    solve_push(uvec4(slot, b + 1u + MANIFOLD_CHAIN, ref, CONNECT_MANIFOLD), vec4(to_light, w),
               vec4(0.0, p_light, 1.0, dist_light));
}
