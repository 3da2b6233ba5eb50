// Spectra on the 1 nm grid 380..780 nm and the CIE 1931 matching functions
// (docs/PHYSICS.md §2.1, §2.3); linear interpolation between grid points.
#ifndef GLINT_SPECTRUM_GLSL
#define GLINT_SPECTRUM_GLSL

float spectrum_eval(uint id, float lambda_nm) {
    float x = clamp(lambda_nm - LAMBDA_MIN, 0.0, float(SPECTRUM_SAMPLES - 1u));
    uint i = min(uint(x), SPECTRUM_SAMPLES - 2u);
    float f = x - float(i);
    uint base = id * SPECTRUM_SAMPLES;
    return mix(spectra[base + i], spectra[base + i + 1u], f);
}

// x̄ȳz̄(λ) / ∫ȳ dλ, so a constant spectrum of 1 integrates to Y = 1.
vec3 cmf_eval(float lambda_nm) {
    float x = clamp(lambda_nm - LAMBDA_MIN, 0.0, float(SPECTRUM_SAMPLES - 1u));
    uint i = min(uint(x), SPECTRUM_SAMPLES - 2u);
    float f = x - float(i);
    return mix(cmf[i].xyz, cmf[i + 1u].xyz, f);
}

// Hero wavelength λ₀ ~ U[380, 780] nm (docs/PHYSICS.md §2.1); p_u = 1/400 per nm.
float sample_hero_wavelength(float u) { return LAMBDA_MIN + (LAMBDA_MAX - LAMBDA_MIN) * u; }
#define HERO_PDF (1.0 / (LAMBDA_MAX - LAMBDA_MIN))

// The rotation rule of docs/PHYSICS.md §2.2: λ_j = 380 + ((λ₀ − 380 + 100 j) mod 400).
float rotated_wavelength(float lambda0, uint j) {
    return LAMBDA_MIN + mod(lambda0 - LAMBDA_MIN + 100.0 * float(j), LAMBDA_MAX - LAMBDA_MIN);
}

// The albedo guide's wavelengths (docs/denoising.md): AOV_ALBEDO_WAVELENGTHS stratified from λ₀,
// each standing for AOV_ALBEDO_STEP nm.
#define AOV_ALBEDO_WAVELENGTHS 16u
#define AOV_ALBEDO_STEP ((LAMBDA_MAX - LAMBDA_MIN) / float(AOV_ALBEDO_WAVELENGTHS))
float aov_albedo_wavelength(float lambda0, uint j) {
    return LAMBDA_MIN + mod(lambda0 - LAMBDA_MIN + AOV_ALBEDO_STEP * float(j), LAMBDA_MAX - LAMBDA_MIN);
}
#endif
