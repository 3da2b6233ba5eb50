// A grayscale texture on a planar projection in the float table (layout.rs PLANAR_TEX_*, packed
// by src/render/gpu_scene.rs planar_texture_block): the Δn map of a birefringent slab (§6.7)
// and a film's thickness map (§6.5 [A]). Texels row-major, top row first; at the world point p,
// x = (p − origin)·u′ W − ½, y = (p − origin)·v′ H − ½ with u′ = u/|u|², bilinear between texel
// centres, clamped at the edges (no wrap). CPU reference: scene::PlanarTexture::value.
#ifndef GLINT_PLANAR_TEXTURE_GLSL
#define GLINT_PLANAR_TEXTURE_GLSL

// The value of the block at `o` at p (the block must have width, height > 0).
float planar_texture_value(uint o, vec3 p) {
    uint w = uint(spectra[o + PLANAR_TEX_WIDTH]), h = uint(spectra[o + PLANAR_TEX_HEIGHT]);
    uint b = o + PLANAR_TEX_ORIGIN;
    vec3 q = p - vec3(spectra[b], spectra[b + 1u], spectra[b + 2u]);
    b = o + PLANAR_TEX_U;
    float x = dot(q, vec3(spectra[b], spectra[b + 1u], spectra[b + 2u])) * float(w) - 0.5;
    b = o + PLANAR_TEX_V;
    float y = dot(q, vec3(spectra[b], spectra[b + 1u], spectra[b + 2u])) * float(h) - 0.5;
    x = clamp(x, 0.0, float(w - 1u));
    y = clamp(y, 0.0, float(h - 1u));
    uint x0 = min(uint(x), w - 1u), y0 = min(uint(y), h - 1u);
    uint x1 = min(x0 + 1u, w - 1u), y1 = min(y0 + 1u, h - 1u);
    float fx = x - float(x0), fy = y - float(y0);
    uint t = o + PLANAR_TEX_TEXELS;
    float v0 = mix(spectra[t + y0 * w + x0], spectra[t + y0 * w + x1], fx);
    float v1 = mix(spectra[t + y1 * w + x0], spectra[t + y1 * w + x1], fx);
    return mix(v0, v1, fy);
}
#endif
