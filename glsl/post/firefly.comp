#version 460
// The denoiser's firefly pass (docs/denoising.md "Fireflies"), before the à-trous iterations.
// A pixel whose mean one sample dominates — the variance of its mean at least
// P.firefly_dominance × its squared mean (a lone spike among n samples gives exactly 1, n iid
// samples CV²/n) — and whose demodulated luminance exceeds P.firefly_ratio × the brightest of its
// eight neighbours is scaled down to that bound, colour and variance with it.
// Reads aux_output half 0 and writes half 1 (layout as in denoise.comp).
#include "common/kernel.glsl"
#include "post/denoise.glsl"

void main() {
    uint p = thread_index();
    uint n = P.width * P.height;
    if (p >= n) return;
    int w = int(P.width), h = int(P.height);
    int x = int(p % P.width), y = int(p / P.width);
    vec4 cp = aux_output[p];
    float lp = luminance(cp.rgb), brightest = 0.0;
    for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
            int qx = x + dx, qy = y + dy;
            if ((dx == 0 && dy == 0) || qx < 0 || qy < 0 || qx >= w || qy >= h) continue;
            brightest = max(brightest, luminance(aux_output[uint(qy * w + qx)].rgb));
        }
    }
    float bound = P.firefly_ratio * brightest;
    if (lp > bound && cp.w >= P.firefly_dominance * lp * lp) {
        float s = bound / lp;
        cp = vec4(cp.rgb * s, cp.w * s * s);
    }
    aux_output[n + p] = cp;
}
