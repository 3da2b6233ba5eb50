// Per-path random numbers: a PCG32 stream seeded by hashing (pixel, sample, seed), so a
// path's samples depend only on its pixel and sample index (determinism across waves).
#ifndef GLINT_RNG_GLSL
#define GLINT_RNG_GLSL

// PCG hash (Jarzynski & Olano 2020, "Hash functions for GPU rendering").
uint pcg_hash(uint v) {
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

uint rng_seed(uint pixel, uint sample_index, uint seed) {
    return pcg_hash(pixel ^ pcg_hash(sample_index ^ pcg_hash(seed)));
}

// Advances the state and returns a float in [0, 1).
float rng_next(inout uint state) {
    state = state * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    word = (word >> 22u) ^ word;
    return float(word >> 8) * (1.0 / 16777216.0);
}

vec2 rng_next2(inout uint state) {
    float a = rng_next(state);
    float b = rng_next(state);
    return vec2(a, b);
}
#endif
