// Albedo textures on texture coordinates (model::UvTexture, layout.rs UV_TEX_*): a material's
// table holds width, height and the linear-sRGB texels (row-major, top row first); uv (0, 0) is
// the image's bottom-left corner, the image repeats, bilinear between texel centres. The path
// vertex keeps the hit's uv wrapped to [0, 1) in 15 bits each (VERTEX_OUTGOING.w), and both
// the sample stage and the solve shade with that rounded uv, so they see the same texel.
#ifndef GLINT_TEXTURE_GLSL
#define GLINT_TEXTURE_GLSL
#include "spectral/rgb_uplift.glsl"

// The texture coordinates of the vertex being shaded: set by the stage before it calls the
// BSDF functions of that vertex (sample_bsdf.comp at the hit, solve.comp per path vertex).
vec2 shading_uv = vec2(0.0);

bool material_textured(GpuMaterial m) { return (m.flags & MATERIAL_ALBEDO_TEXTURE) != 0u; }

// uv wrapped to [0, 1) in the 15 + 15 bits a path vertex stores in a float's place: the two top
// bits stay 0, so the word is never a NaN or infinity pattern; uv_unpack gives it back.
uint uv_pack(vec2 uv) {
    uvec2 q = uvec2(round(fract(uv) * 32767.0));
    return (q.x << 15) | q.y;
}
vec2 uv_unpack(uint bits) { return vec2(float(bits >> 15), float(bits & 32767u)) * (1.0 / 32767.0); }

// The texture block at `o` at uv (CPU reference: UvTexture::value).
vec3 uv_texture_rgb(uint o, vec2 uv) {
    int w = int(spectra[o + UV_TEX_WIDTH]), h = int(spectra[o + UV_TEX_HEIGHT]);
    float x = fract(uv.x) * float(w) - 0.5;
    float y = (1.0 - fract(uv.y)) * float(h) - 0.5;
    float xf = floor(x), yf = floor(y);
    float fx = x - xf, fy = y - yf;
    // x ≥ −½ and y > −½, so xf, yf ≥ −1: one period up keeps the remainders non-negative.
    uint x0 = uint((int(xf) + w) % w), x1 = uint((int(xf) + 1 + w) % w);
    uint y0 = uint((int(yf) + h) % h), y1 = uint((int(yf) + 1 + h) % h);
    uint t = o + UV_TEX_TEXELS, uw = uint(w);
    vec3 c00 = vec3(spectra[t + 3u * (y0 * uw + x0)], spectra[t + 3u * (y0 * uw + x0) + 1u], spectra[t + 3u * (y0 * uw + x0) + 2u]);
    vec3 c10 = vec3(spectra[t + 3u * (y0 * uw + x1)], spectra[t + 3u * (y0 * uw + x1) + 1u], spectra[t + 3u * (y0 * uw + x1) + 2u]);
    vec3 c01 = vec3(spectra[t + 3u * (y1 * uw + x0)], spectra[t + 3u * (y1 * uw + x0) + 1u], spectra[t + 3u * (y1 * uw + x0) + 2u]);
    vec3 c11 = vec3(spectra[t + 3u * (y1 * uw + x1)], spectra[t + 3u * (y1 * uw + x1) + 1u], spectra[t + 3u * (y1 * uw + x1) + 2u]);
    return mix(mix(c00, c10, fx), mix(c01, c11, fx), fy);
}

// A material's albedo at λ at the shaded vertex: its spectrum × the texture's uplifted RGB
// (clamped to [0, 1], rgb_uplift_reflectance) where it has one.
float material_albedo(GpuMaterial m, float lambda) {
    float a = spectrum_eval(m.albedo_spectrum, lambda);
    if (material_textured(m)) a *= rgb_uplift_reflectance(uv_texture_rgb(m.table_offset, shading_uv), lambda);
    return a;
}
#endif
