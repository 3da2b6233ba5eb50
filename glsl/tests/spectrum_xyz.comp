#version 460
// Test kernel: CIE XYZ of spectrum i (aux_output[i].xyz) by the GPU's spectrum and CMF
// interpolation, trapezoid rule on the 1 nm grid; and the hero-wavelength estimator's value
// at λ = aux_input[i].x (aux_output[i].w = Y contribution S(λ) ȳ(λ) / p_u).
#include "common/kernel.glsl"
#include "spectral/spectrum.glsl"

void main() {
    uint i = thread_index();
    if (i >= push.wave_count) return;
    vec3 xyz = vec3(0.0);
    for (uint k = 0u; k < SPECTRUM_SAMPLES; ++k) {
        float l = LAMBDA_MIN + float(k);
        float w = (k == 0u || k == SPECTRUM_SAMPLES - 1u) ? 0.5 : 1.0;
        xyz += w * spectrum_eval(i, l) * cmf_eval(l);
    }
    float lambda = aux_input[i].x;
    aux_output[i] = vec4(xyz, spectrum_eval(i, lambda) * cmf_eval(lambda).y / HERO_PDF);
}
