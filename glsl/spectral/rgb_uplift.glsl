// RGB → spectrum uplift, Smits 1999 (PHYSICS.md §2.3): the GPU twin of
// src/spectral/uplift.rs (same table, same f32 arithmetic; tests/rgb_uplift.rs compares them).
// Basis: B. Smits, J. Graphics Tools 4(4), 11-22 (1999), 10 bins of 34 nm over 380-720 nm,
// each value placed at its bin centre 397 + 34 i nm, linear between centres, end values held
// outside 397-703 nm.
#ifndef GLINT_RGB_UPLIFT_GLSL
#define GLINT_RGB_UPLIFT_GLSL

#define SMITS_FIRST_CENTRE_NM 397.0
#define SMITS_STEP_NM 34.0
#define SMITS_INV_STEP_PER_NM 0.029411764705882353  // 1/34, a multiply (exact rounding) not a divide

const float SMITS_WHITE[10] = float[10](1.0000, 1.0000, 0.9999, 0.9993, 0.9992, 0.9998, 1.0000, 1.0000, 1.0000, 1.0000);
const float SMITS_CYAN[10] = float[10](0.9710, 0.9426, 1.0007, 1.0007, 1.0007, 1.0007, 0.1564, 0.0000, 0.0000, 0.0000);
const float SMITS_MAGENTA[10] = float[10](1.0000, 1.0000, 0.9685, 0.2229, 0.0000, 0.0458, 0.8369, 1.0000, 1.0000, 0.9959);
const float SMITS_YELLOW[10] = float[10](0.0001, 0.0000, 0.1088, 0.6651, 1.0000, 1.0000, 0.9996, 0.9586, 0.9685, 0.9840);
const float SMITS_RED[10] = float[10](0.1012, 0.0515, 0.0000, 0.0000, 0.0000, 0.0000, 0.8325, 1.0149, 1.0149, 1.0149);
const float SMITS_GREEN[10] = float[10](0.0000, 0.0000, 0.0273, 0.7937, 1.0000, 0.9418, 0.1719, 0.0000, 0.0000, 0.0025);
const float SMITS_BLUE[10] = float[10](1.0000, 1.0000, 0.8916, 0.3323, 0.0000, 0.0000, 0.0003, 0.0369, 0.0483, 0.0496);

// Uplifted spectrum of linear sRGB `rgb` at `lambda_nm`, not clamped above (HDR radiance is
// fine: the uplift is positively homogeneous); negative components count as 0; result >= 0.
float rgb_uplift(vec3 rgb, float lambda_nm) {
    vec3 c = max(rgb, vec3(0.0));
    float t = clamp((lambda_nm - SMITS_FIRST_CENTRE_NM) * SMITS_INV_STEP_PER_NM, 0.0, 9.0);
    if (!(t == t)) t = 0.0;  // NaN wavelength
    uint i = min(uint(t), 8u);
    float f = t - float(i);
#define SMITS_AT(B) (B[i] + f * (B[i + 1u] - B[i]))
    float v;
    if (c.r <= c.g && c.r <= c.b) {
        v = c.r * SMITS_AT(SMITS_WHITE);
        if (c.g <= c.b) v += (c.g - c.r) * SMITS_AT(SMITS_CYAN) + (c.b - c.g) * SMITS_AT(SMITS_BLUE);
        else v += (c.b - c.r) * SMITS_AT(SMITS_CYAN) + (c.g - c.b) * SMITS_AT(SMITS_GREEN);
    } else if (c.g <= c.r && c.g <= c.b) {
        v = c.g * SMITS_AT(SMITS_WHITE);
        if (c.r <= c.b) v += (c.r - c.g) * SMITS_AT(SMITS_MAGENTA) + (c.b - c.r) * SMITS_AT(SMITS_BLUE);
        else v += (c.b - c.g) * SMITS_AT(SMITS_MAGENTA) + (c.r - c.b) * SMITS_AT(SMITS_RED);
    } else {
        v = c.b * SMITS_AT(SMITS_WHITE);
        if (c.r <= c.g) v += (c.r - c.b) * SMITS_AT(SMITS_YELLOW) + (c.g - c.r) * SMITS_AT(SMITS_GREEN);
        else v += (c.g - c.b) * SMITS_AT(SMITS_YELLOW) + (c.r - c.g) * SMITS_AT(SMITS_RED);
    }
#undef SMITS_AT
    return max(v, 0.0);
}

// A reflectance (albedo) from linear sRGB: the uplift clamped to [0, 1] (host rgb_to_spectrum).
float rgb_uplift_reflectance(vec3 rgb, float lambda_nm) { return clamp(rgb_uplift(rgb, lambda_nm), 0.0, 1.0); }
#endif
