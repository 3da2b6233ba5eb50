#version 460
// Stage 6, accumulate: adds each slot's XYZ contribution to its pixel. A non-finite sample
// is dropped (and counted) so no NaN/Inf ever reaches the film. The bound film holds one band
// of the image, starting at pixel `push.film_base` (src/render/film_bands.rs).
#include "common/kernel.glsl"
#include "common/queues.glsl"

void main() {
    uint slot = thread_index();
    if (slot >= push.wave_count) return;
    uint pixel = push.wave_offset + slot;
    vec3 c = path_contribution[CONTRIBUTION_HIT * WAVE + slot].xyz + path_contribution[CONTRIBUTION_NEE * WAVE + slot].xyz +
             path_contribution[CONTRIBUTION_MANIFOLD * WAVE + slot].xyz;
    uint texel = pixel - push.film_base;
    vec4 f = film[texel];
    if (any(isnan(c)) || any(isinf(c))) {
        atomicAdd(queue_counters[COUNTER_DROPPED], 1u);
        c = vec3(0.0);
    }
    film[texel] = vec4(f.xyz + c, f.w + 1.0);
    if ((GLOBALS.film_flags & FILM_STOKES) != 0u) {
        vec4 s = path_contribution[CONTRIBUTION_STOKES_HIT * WAVE + slot] + path_contribution[CONTRIBUTION_STOKES_NEE * WAVE + slot] +
                 path_contribution[CONTRIBUTION_STOKES_MANIFOLD * WAVE + slot];
        if (any(isnan(s)) || any(isinf(s))) s = vec4(0.0);
        film_stokes[texel] += s;
    }
}
