// SoA queue and path-vertex accessors. Each queue buffer holds one section of
// `wave_size` elements per field; the sections and their order are defined once, in
// src/layout.rs (SOA_BUFFERS), which generates their index macros (RAY_ORIGIN, …).
#ifndef GLINT_QUEUES_GLSL
#define GLINT_QUEUES_GLSL

#define GLOBALS globals[0]
#define WAVE GLOBALS.wave_size

// Ray queue: half h (0/1) ------------------------------------------------------------
void ray_write(uint h, uint j, vec3 o, float tmin, vec3 d, float tmax, uint slot) {
    ray_data[(h * RAY_SECTIONS + RAY_ORIGIN) * WAVE + j] = vec4(o, tmin);
    ray_data[(h * RAY_SECTIONS + RAY_DIRECTION) * WAVE + j] = vec4(d, tmax);
    ray_slot[h * WAVE + j] = slot;
}
vec4 ray_origin_at(uint h, uint j) { return ray_data[(h * RAY_SECTIONS + RAY_ORIGIN) * WAVE + j]; }
vec4 ray_direction_at(uint h, uint j) { return ray_data[(h * RAY_SECTIONS + RAY_DIRECTION) * WAVE + j]; }
uint ray_slot_at(uint h, uint j) { return ray_slot[h * WAVE + j]; }

// Shadow queue ------------------------------------------------------------------------
void shadow_write(uint j, vec3 o, float tmax, uvec4 info, vec4 dir_factor, vec4 weights) {
    shadow_data[SHADOW_ORIGIN * WAVE + j] = vec4(o, tmax);
    shadow_data[SHADOW_DIRECTION_FACTOR * WAVE + j] = dir_factor;
    shadow_data[SHADOW_WEIGHTS * WAVE + j] = weights;
    shadow_data[SHADOW_INFO * WAVE + j] = uintBitsToFloat(info);
}
uvec4 shadow_info_at(uint j) { return floatBitsToUint(shadow_data[SHADOW_INFO * WAVE + j]); }
vec4 shadow_origin_at(uint j) { return shadow_data[SHADOW_ORIGIN * WAVE + j]; }
vec4 shadow_direction_factor_at(uint j) { return shadow_data[SHADOW_DIRECTION_FACTOR * WAVE + j]; }
vec4 shadow_weights_at(uint j) { return shadow_data[SHADOW_WEIGHTS * WAVE + j]; }

// Manifold NEE queue (glsl/stages/manifold_nee.comp): the anchor's slot and its path factor
// before the continuation's 1/pdf, in the sections of hit_ray after the hit queue's.
void manifold_write(uint j, uint slot, float factor) {
    hit_ray[MANIFOLD_SLOT * WAVE + j] = slot;
    hit_ray[MANIFOLD_FACTOR * WAVE + j] = floatBitsToUint(factor);
}
uint manifold_slot_at(uint j) { return hit_ray[MANIFOLD_SLOT * WAVE + j]; }
float manifold_factor_at(uint j) { return uintBitsToFloat(hit_ray[MANIFOLD_FACTOR * WAVE + j]); }

// Path chain state (path_state.w), which tells an escape or an emitter hit whether manifold NEE
// already covers its light. Low bits (PATH_CHAIN_REFRACTION), the lights along a refraction
// chain (distant lights for escapes, lamps for emitter hits): PATH_CHAIN_ANCHOR after a
// non-delta draw at a vertex that ran the refraction chain, then one step per refraction
// through a caster triangle of the kind the chain solver builds (light leaving the body, then
// entering it), PATH_CHAIN_COVERED after MANIFOLD_CHAIN of them;
// anything else resets them to PATH_CHAIN_NONE. PATH_MIRROR_ANCHOR after a non-delta draw at a
// vertex that ran the reflection chain, PATH_MIRROR_COVERED after a delta reflection on a mirror
// caster right after it: the next hit's emitter is not counted.
#define PATH_CHAIN_NONE 0u
#define PATH_CHAIN_ANCHOR 1u
#define PATH_CHAIN_COVERED (PATH_CHAIN_ANCHOR + MANIFOLD_CHAIN)
#define PATH_CHAIN_REFRACTION 3u
#define PATH_MIRROR_ANCHOR 4u
#define PATH_MIRROR_COVERED 8u

// Solve queue: info = (slot, vertex count, light ref, kind);
// dir_factor = (ω_i at the last vertex, path factor with the last 1/pdf);
// weights = (bsdf pdf of ω_i, light pdf of ω_i, 1 if the light is a delta light, distance to
// the light in m: the area bundle's first propagation, §5.3).
// Capacity SOLVE_DATA_CAPACITY × wave (layout.rs SOLVE_DATA).
#define SOLVE_CAPACITY (SOLVE_DATA_CAPACITY * WAVE)
void solve_push(uvec4 info, vec4 dir_factor, vec4 weights) {
    uint j = atomicAdd(queue_counters[QUEUE_SOLVE], 1u);
    solve_data[SOLVE_DIRECTION_FACTOR * SOLVE_CAPACITY + j] = dir_factor;
    solve_data[SOLVE_WEIGHTS * SOLVE_CAPACITY + j] = weights;
    solve_data[SOLVE_INFO * SOLVE_CAPACITY + j] = uintBitsToFloat(info);
}
uvec4 solve_info_at(uint j) { return floatBitsToUint(solve_data[SOLVE_INFO * SOLVE_CAPACITY + j]); }
vec4 solve_direction_factor_at(uint j) { return solve_data[SOLVE_DIRECTION_FACTOR * SOLVE_CAPACITY + j]; }
vec4 solve_weights_at(uint j) { return solve_data[SOLVE_WEIGHTS * SOLVE_CAPACITY + j]; }

// Path-vertex buffer [field][depth][slot] (docs/PHYSICS.md §4: the per-vertex record; its
// fields VERTEX_* in layout.rs PATH_VERTICES). VERTEX_PREFIX (§5.4 "Lambertian prefix"):
// vertices 0..m−1 are Lambertian, m ≤ the vertex's depth (GEOMETRIC_NORMAL.w, uint bits), and
// the field holds Q_m = Π_{v<m} f_v |cos θ_i,v| at the four rotated wavelengths of λ₀.
uint vertex_index(uint field, uint depth, uint slot) {
    return (field * GLOBALS.max_depth + depth) * WAVE + slot;
}
#endif
