// Wavelengths drawn from an emission spectrum (docs/PHYSICS.md §2.2, emissive geometry): a tabulated
// CDF over the 400 one-nanometre bins of [380, 780] nm (spectra[off + i], i = 0..400, cdf[0] = 0,
// cdf[400] = 1; bin masses by the trapezoid rule, src/spectral/emission_cdf.rs). Within a bin
// the density is uniform, so p_e(λ) = cdf[b + 1] − cdf[b] per nm.
#ifndef GLINT_EMISSION_SAMPLING_GLSL
#define GLINT_EMISSION_SAMPLING_GLSL
#define EMISSION_CDF_NONE 0xffffffffu

// Bin b of [380 + b, 381 + b] nm with cdf[b] ≤ u < cdf[b + 1].
uint emission_bin(uint off, float u) {
    uint lo = 0u, hi = SPECTRUM_SAMPLES - 1u;
    while (lo + 1u < hi) {
        uint mid = (lo + hi) >> 1u;
        if (spectra[off + mid] <= u) lo = mid; else hi = mid;
    }
    return lo;
}

// λ ~ p_e for u ∈ [0, 1).
float sample_emission_wavelength(uint off, float u) {
    uint b = emission_bin(off, u);
    float c0 = spectra[off + b], c1 = spectra[off + b + 1u];
    float t = c1 > c0 ? clamp((u - c0) / (c1 - c0), 0.0, 0.99999994) : 0.5;
    return LAMBDA_MIN + float(b) + t;
}

// p_e(λ) per nm.
float emission_wavelength_pdf(uint off, float lambda) {
    float x = clamp(lambda - LAMBDA_MIN, 0.0, float(SPECTRUM_SAMPLES - 2u) + 0.99999);
    uint b = uint(x);
    return max(spectra[off + b + 1u] - spectra[off + b], 0.0);
}
#endif
