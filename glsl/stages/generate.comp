#version 460
// Stage 1, generate: one camera generalized ray per slot (pixel = wave_offset + slot).
// Draws λ₀ first from the pixel's RNG stream (docs/PHYSICS.md §2.1), then the pixel jitter
// and the lens sample; initialises the path state and clears the slot's contributions.
#include "common/kernel.glsl"
#include "common/math.glsl"
#include "common/rng.glsl"
#include "common/queues.glsl"
#include "spectral/spectrum.glsl"

void main() {
    uint slot = thread_index();
    if (slot >= push.wave_count) return;
    if (slot == 0u) queue_counters[QUEUE_RAY0] = push.wave_count;
    uint pixel = push.wave_offset + slot;
    uint rng = rng_seed(pixel, push.sample_index, GLOBALS.seed);
    float lambda = sample_hero_wavelength(rng_next(rng));
    vec2 jitter = rng_next2(rng);
    vec2 lens = rng_next2(rng);

    uint px = pixel % GLOBALS.width, py = pixel / GLOBALS.width;
    float tan_half = GLOBALS.camera_origin.w, aspect = GLOBALS.camera_right.w;
    vec2 ndc = vec2(2.0 * (float(px) + jitter.x) / float(GLOBALS.width) - 1.0,
                    1.0 - 2.0 * (float(py) + jitter.y) / float(GLOBALS.height));
    vec3 fwd = GLOBALS.camera_forward.xyz, right = GLOBALS.camera_right.xyz, up = GLOBALS.camera_up.xyz;
    vec3 dir = normalize(fwd + ndc.x * tan_half * aspect * right + ndc.y * tan_half * up);
    vec3 origin = GLOBALS.camera_origin.xyz;
    float lens_radius = GLOBALS.camera_up.w;
    if (lens_radius > 0.0) {
        // Thin lens: the ray through the lens point that reaches the same focal-plane point.
        vec3 focus = origin + dir * (GLOBALS.camera_forward.w / dot(dir, fwd));
        vec2 d = lens_radius * sample_uniform_disk(lens);
        origin += d.x * right + d.y * up;
        dir = normalize(focus - origin);
    }
    ray_write(0u, slot, origin, 0.0, dir, 1e30, slot);
    path_state[slot] = uvec4(rng, pixel, 0u, 0u);
    // λ₀, path factor, pdf of the last BSDF sample (0: camera, no MIS), RR throughput.
    path_scalars[slot] = vec4(lambda, 1.0, 0.0, 1.0);
    for (uint c = 0u; c < CONTRIBUTION_SECTIONS; ++c) path_contribution[c * WAVE + slot] = vec4(0.0);
}
