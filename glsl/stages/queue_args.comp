#version 460
// Turns queue counters into indirect dispatch arguments (the host never reads queue sizes
// inside a frame) and, when asked, adds this bounce's sizes to queue_stats.
#extension GL_GOOGLE_include_directive : require
#include "layout.glsl"
layout(local_size_x = 1) in;

void main() {
    for (uint q = 0u; q < QUEUE_COUNT; ++q) {
        uint n = queue_counters[q];
        dispatch_args[q] = uvec4(max((n + WORKGROUP_SIZE - 1u) / WORKGROUP_SIZE, 0u), 1u, 1u, n);
    }
    if (push.record_stats != 0u) {
        uint base = push.bounce * STATS_PER_BOUNCE;
        uint rin = push.parity == 0u ? QUEUE_RAY0 : QUEUE_RAY1;
        uint rout = push.parity == 0u ? QUEUE_RAY1 : QUEUE_RAY0;
        queue_stats[base + 0u] += queue_counters[rin];
        queue_stats[base + 1u] += queue_counters[QUEUE_HIT];
        queue_stats[base + 2u] += queue_counters[QUEUE_SHADOW];
        queue_stats[base + 3u] += queue_counters[QUEUE_SOLVE];
        queue_stats[base + 4u] += queue_counters[rout];
    }
}
