#version 460
// Test kernel: environment map sampling, pdf and lookup.
// aux_input[0] = (width bits, height bits, 0, 0); then per item i:
//   aux_input[1 + 2i] = (u0, u1, 0, 0), aux_input[2 + 2i] = (query direction, 0).
// aux_output[3i]     = (sampled direction, pdf returned by env_map_sample)
// aux_output[3i + 1] = (env_map_pdf(sampled), env_map_pdf(query), query texel x, query texel y)
// aux_output[3i + 2] = (env_map_rgb(query), 0)
#include "common/kernel.glsl"
#include "lights/environment_map.glsl"

void main() {
    uint i = thread_index();
    if (i >= push.wave_count) return;
    uint w = floatBitsToUint(aux_input[0].x);
    uint h = floatBitsToUint(aux_input[0].y);
    vec2 u = aux_input[1u + 2u * i].xy;
    vec3 q = aux_input[2u + 2u * i].xyz;
    float pdf;
    vec3 d = env_map_sample(u, w, h, pdf);
    uvec2 t = (w == 0u || h == 0u) ? uvec2(0u) : env_map_texel(q, w, h);
    aux_output[3u * i] = vec4(d, pdf);
    aux_output[3u * i + 1u] = vec4(env_map_pdf(d, w, h), env_map_pdf(q, w, h), float(t.x), float(t.y));
    aux_output[3u * i + 2u] = vec4(env_map_rgb(q, w, h), 0.0);
}
