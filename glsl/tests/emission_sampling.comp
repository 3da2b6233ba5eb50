#version 460
// Test kernel for spectral/emission_sampling.glsl: case i draws λ = sample_emission_wavelength
// (CDF at spectra[0..401), u = aux_input[i].x) and evaluates p_e at it and at aux_input[i].y.
// aux_output[i] = (λ, p_e(λ), p_e(aux_input[i].y), 0).
#include "common/kernel.glsl"
#include "spectral/emission_sampling.glsl"

void main() {
    uint i = thread_index();
    if (i >= push.wave_count) return;
    vec4 in0 = aux_input[i];
    float l = sample_emission_wavelength(0u, in0.x);
    aux_output[i] = vec4(l, emission_wavelength_pdf(0u, l), emission_wavelength_pdf(0u, in0.y), 0.0);
}
