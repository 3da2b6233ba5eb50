#version 460
// Stage 6, accumulate: adds each slot's XYZ contribution to its pixel. A non-finite sample
// is dropped (and counted) so no NaN/Inf ever reaches the film. The bound film holds one band
// of the image, starting at pixel `push.film_base` (src/render/film_bands.rs); its texels hold
// the sections the film flags enable (layout.rs FILM_SECTIONS).
#include "common/kernel.glsl"
#include "common/queues.glsl"

void main() {
    uint slot = thread_index();
    if (slot >= push.wave_count) return;
    uint pixel = push.wave_offset + slot;
    vec3 c = path_contribution[CONTRIBUTION_HIT * WAVE + slot].xyz + path_contribution[CONTRIBUTION_NEE * WAVE + slot].xyz +
             path_contribution[CONTRIBUTION_MANIFOLD * WAVE + slot].xyz;
    uint texel = pixel - push.film_base;
    uint i = film_index(texel, FILM_XYZ);
    if (any(isnan(c)) || any(isinf(c))) {
        atomicAdd(queue_counters[COUNTER_DROPPED], 1u);
        c = vec3(0.0);
    }
    film[i] += vec4(c, 1.0);
    if ((GLOBALS.film_flags & FILM_STOKES) != 0u) {
        vec4 s = path_contribution[CONTRIBUTION_STOKES_HIT * WAVE + slot] + path_contribution[CONTRIBUTION_STOKES_NEE * WAVE + slot] +
                 path_contribution[CONTRIBUTION_STOKES_MANIFOLD * WAVE + slot];
        if (any(isnan(s)) || any(isinf(s))) s = vec4(0.0);
        film[film_index(texel, FILM_STOKES_SUM)] += s;
    }
    // Feature AOVs (docs/denoising.md): the second moments of the same samples, and each path's
    // albedo estimate and first-hit geometry, and the number of samples that hit (albedo's w).
    if ((GLOBALS.film_flags & FILM_AOV) != 0u) {
        vec4 albedo = path_contribution[CONTRIBUTION_AOV_ALBEDO * WAVE + slot];
        vec4 geometry = path_contribution[CONTRIBUTION_AOV_GEOMETRY * WAVE + slot];
        if (any(isnan(albedo)) || any(isinf(albedo))) albedo = vec4(0.0);
        if (any(isnan(geometry)) || any(isinf(geometry))) geometry = vec4(0.0);
        film[film_index(texel, FILM_MOMENT2)] += vec4(c * c, 0.0);
        film[film_index(texel, FILM_ALBEDO)] += vec4(albedo.xyz, geometry.w > 0.0 ? 1.0 : 0.0);
        film[film_index(texel, FILM_GEOMETRY)] += geometry;
    }
}
