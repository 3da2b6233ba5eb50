#version 460
// Test kernel: the RGB uplift. aux_input[i] = (r, g, b, lambda_nm);
// aux_output[i] = (rgb_uplift, rgb_uplift_reflectance, 0, 0).
#include "common/kernel.glsl"
#include "spectral/rgb_uplift.glsl"

void main() {
    uint i = thread_index();
    if (i >= push.wave_count) return;
    vec4 q = aux_input[i];
    aux_output[i] = vec4(rgb_uplift(q.rgb, q.w), rgb_uplift_reflectance(q.rgb, q.w), 0.0, 0.0);
}
