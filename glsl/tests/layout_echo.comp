#version 460
// Test kernel: echoes aux_input into aux_output doubled, with the push-constant bounce.
#include "common/kernel.glsl"

void main() {
    uint i = thread_index();
    if (i >= push.wave_count) return;
    aux_output[i] = aux_input[i] * 2.0 + vec4(float(push.bounce));
}
