// RGB → spectrum uplift, Smits 1999 (docs/PHYSICS.md §2.3): the GPU twin of
// src/spectral/uplift.rs (same table, same f32 arithmetic; tests/it/rgb_uplift.rs compares them).
// Basis: B. Smits, J. Graphics Tools 4(4), 11-22 (1999), 10 bins of 34 nm over 380-720 nm,
// each value placed at its bin centre 397 + 34 i nm, linear between centres, end values held
// outside 397-703 nm.
#ifndef GLINT_RGB_UPLIFT_GLSL
#define GLINT_RGB_UPLIFT_GLSL

#include "spectral/spectrum.glsl"

// The 7 basis spectra live in `spectra` from globals[0].uplift_basis on (white, cyan,
// magenta, yellow, red, green, blue), sampled by the host on the 1 nm grid (an earlier version
// indexed const arrays here, which made lavapipe take minutes to compile the solve kernel).
#define SMITS_BASIS(k) spectrum_eval(globals[0].uplift_basis + (k), lambda_nm)

// Uplifted spectrum of linear sRGB `rgb` at `lambda_nm`, not clamped above (HDR radiance is
// fine: the uplift is positively homogeneous); negative components count as 0; result >= 0.
float rgb_uplift(vec3 rgb, float lambda_nm) {
    vec3 c = max(rgb, vec3(0.0));
    if (!(lambda_nm == lambda_nm)) lambda_nm = LAMBDA_MIN;  // NaN wavelength
    // Smits 1999: the smallest component as white, the middle one's excess as the secondary
    // (cyan/magenta/yellow), the largest one's excess as the primary.
    float w, s, p;
    uint sk, pk;
    if (c.r <= c.g && c.r <= c.b) {
        w = c.r;
        if (c.g <= c.b) { s = c.g - c.r; sk = 1u; p = c.b - c.g; pk = 6u; }
        else { s = c.b - c.r; sk = 1u; p = c.g - c.b; pk = 5u; }
    } else if (c.g <= c.r && c.g <= c.b) {
        w = c.g;
        if (c.r <= c.b) { s = c.r - c.g; sk = 2u; p = c.b - c.r; pk = 6u; }
        else { s = c.b - c.g; sk = 2u; p = c.r - c.b; pk = 4u; }
    } else {
        w = c.b;
        if (c.r <= c.g) { s = c.r - c.b; sk = 3u; p = c.g - c.r; pk = 5u; }
        else { s = c.g - c.b; sk = 3u; p = c.r - c.g; pk = 4u; }
    }
    float v = w * SMITS_BASIS(0u) + s * SMITS_BASIS(sk) + p * SMITS_BASIS(pk);
    return max(v, 0.0);
}
#undef SMITS_BASIS

// A reflectance (albedo) from linear sRGB: the uplift clamped to [0, 1] (host rgb_to_spectrum).
float rgb_uplift_reflectance(vec3 rgb, float lambda_nm) { return clamp(rgb_uplift(rgb, lambda_nm), 0.0, 1.0); }
#endif
