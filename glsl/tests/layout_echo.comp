#version 460
// Test kernel: echoes test_input into test_output doubled, with the push-constant bounce.
#include "common/kernel.glsl"

void main() {
    uint i = thread_index();
    if (i >= push.wave_count) return;
    test_output[i] = test_input[i] * 2.0 + vec4(float(push.bounce));
}
