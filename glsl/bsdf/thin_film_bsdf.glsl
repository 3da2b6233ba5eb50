// The thin-film material (docs/PHYSICS.md §6.5): a stack over a substrate (glsl/bsdf/thin_film.glsl)
// as a BSDF with a delta reflection and, unless the substrate absorbs (MATERIAL_FILM_OPAQUE), a
// delta transmission. Local frame: z = the film side's normal; ω_o and ω_i point away from the
// surface. A film on a transparent substrate or a free-standing film keeps its front (layer 1
// faces +z): light from −z arrives through the substrate, or from behind a free-standing film,
// and crosses the layers in reverse. A film on an opaque substrate is two-sided (§6.8 [A]).
#ifndef GLINT_THIN_FILM_BSDF_GLSL
#define GLINT_THIN_FILM_BSDF_GLSL
#include "bsdf/thin_film.glsl"
#include "bsdf/thickness_noise.glsl"
#include "bsdf/planar_texture.glsl"
#include "scene/texture.glsl"

bool film_opaque(GpuMaterial m) { return (m.flags & MATERIAL_FILM_OPAQUE) != 0u; }

// Real index of the medium on the side of a direction with this z (the substrate below, unless
// the film is free-standing).
float film_side_index(GpuMaterial m, float lambda_nm, float z) {
    if (z > 0.0 || (m.flags & MATERIAL_FILM_FREE_STANDING) != 0u) return 1.0;
    return spectrum_eval(m.ior_n_spectrum, lambda_nm);
}

// (R, T) unpolarized for light arriving along −w (w on the incidence side).
vec2 film_unpolarized(GpuMaterial m, float lambda_nm, vec3 w, bool classical) {
    bool back = w.z < 0.0;
    if (classical) {
        vec4 P = film_incoherent_powers(m.table_offset, lambda_nm, abs(w.z), 1.0, back);
        return vec2(0.5 * (P.x + P.y), film_opaque(m) ? 0.0 : 0.5 * (P.z + P.w));
    }
    FilmAmplitudes a = film_amplitudes(m.table_offset, lambda_nm, abs(w.z), 1.0, back);
    return vec2(0.5 * (c_abs2(a.rs) + c_abs2(a.rp)), film_opaque(m) ? 0.0 : 0.5 * (a.Ts + a.Tp));
}

// pmf of the reflection lobe at known ω_o: clamp(R/(R + T), 0.05, 0.95), robust in λ₀
// (§2.2: R has exact zeros in λ); 1 without transmission.
float film_reflection_pmf(GpuMaterial m, float lambda_nm, vec3 wo, bool classical) {
    if (film_opaque(m)) return 1.0;
    vec2 rt = film_unpolarized(m, lambda_nm, wo, classical);
    if (!(rt.y > 0.0)) return 1.0;
    return clamp(rt.x / max(rt.x + rt.y, 1e-30), 0.05, 0.95);
}

// The delta partner of ω_o: the mirror direction (lobe 0), or the transmitted one (lobe 1):
// η_o ω_o,xy = −η_i ω_i,xy on the other side; false under total internal reflection.
bool film_direction(GpuMaterial m, float lambda_nm, vec3 wo, uint lobe, out vec3 wi) {
    wi = vec3(-wo.xy, wo.z);
    if (lobe == 0u) return true;
    float eo = film_side_index(m, lambda_nm, wo.z), ei = film_side_index(m, lambda_nm, -wo.z);
    vec2 xy = -(eo / ei) * wo.xy;
    float r2 = dot(xy, xy);
    if (!(r2 < 1.0)) return false;
    wi = vec3(xy, (wo.z > 0.0 ? -1.0 : 1.0) * sqrt(1.0 - r2));
    return true;
}

// Backward sampling for known ω_o: reflection with film_reflection_pmf, else transmission.
bool film_sample(GpuMaterial m, float lambda_nm, vec3 wo, float u, bool classical,
                 out vec3 wi, out float pmf, out uint lobe) {
    float pr = film_reflection_pmf(m, lambda_nm, wo, classical);
    lobe = u < pr ? 0u : 1u;
    pmf = lobe == 0u ? pr : 1.0 - pr;
    return wo.z != 0.0 && pmf > 0.0 && film_direction(m, lambda_nm, wo, lobe, wi);
}

// Where the film packed at `stack` is followed by its variation records (noise, coverage,
// thickness texture; src/scene/materials/film.rs pack_film).
uint film_variation_offset(uint stack) { return stack + 3u * film_layer_count(stack) + 3u; }

// Thickness scale of the film packed at `stack` at the world point p (texture coordinates
// shading_uv): the product of the material's thickness noise (MATERIAL_FILM_THICKNESS_NOISE, 3
// floats after the stack) and its thickness texture (MATERIAL_FILM_THICKNESS_TEXTURE: min, max,
// then a planar texture block or a channel and a UV block; min + (max − min) × value), exactly 1 without either (§6.5 [A]). Both the sample and
// the solve stage call this at the hit's position, so they see the same film.
float film_thickness_scale(GpuMaterial m, uint stack, vec3 p) {
    uint o = film_variation_offset(stack);
    float s = 1.0;
    if ((m.flags & MATERIAL_FILM_THICKNESS_NOISE) != 0u) {
        s = thickness_noise_scale(o, p);
        o += 3u;
    }
    if ((m.flags & MATERIAL_FILM_COVERAGE) != 0u) o += 3u + uint(spectra[o + 2u]);
    if ((m.flags & MATERIAL_FILM_THICKNESS_TEXTURE) != 0u) {
        float lo = spectra[o], hi = spectra[o + 1u];
        // A planar map at o + 2, or (MATERIAL_FILM_THICKNESS_UV) the channel at o + 2 of the
        // texture block at o + 3 on the vertex's texture coordinates (scene/texture.glsl).
        float v = (m.flags & MATERIAL_FILM_THICKNESS_UV) != 0u
                      ? uv_texture_rgb(o + 3u, shading_uv)[uint(spectra[o + 2u])]
                      : planar_texture_value(o + 2u, p);
        s *= lo + (hi - lo) * v;
    }
    return s;
}

// Mueller matrix of the recorded lobe for light arriving along −ω_i and leaving along ω_o, in
// the §1.4 frames (d_in = −ω_i, d_out = ω_o): coherent amplitudes, or intensities (classical);
// layer thicknesses × d_scale (film_thickness_scale at the hit). The sampling pmfs above use the
// packed thicknesses: any pmf > 0 is unbiased, and it keeps bsdf_pdf independent of the position.
mat4 film_mueller(GpuMaterial m, float lambda_nm, vec3 wo, vec3 wi, uint lobe, bool classical, float d_scale) {
    bool back = wi.z < 0.0;
    bool reflect_lobe = lobe == 0u;
    if (wo.z * wi.z > 0.0 != reflect_lobe || (!reflect_lobe && film_opaque(m))) return mat4(0.0);
    if (classical) {
        vec4 P = film_incoherent_powers_ext(m.table_offset, lambda_nm, abs(wi.z), 1.0, back, d_scale, false);
        if (reflect_lobe) return film_power_mueller(P.x, P.y);
        float ratio = film_side_index(m, lambda_nm, wo.z) / film_side_index(m, lambda_nm, wi.z);
        return (ratio * ratio) * film_power_mueller(P.z, P.w);
    }
    FilmAmplitudes a = film_amplitudes_ext(m.table_offset, lambda_nm, abs(wi.z), 1.0, back, d_scale, false, 0.0);
    return reflect_lobe ? film_reflection_mueller(a) : film_transmission_mueller(a);
}

// The film's coverage F at the shaded vertex (MATERIAL_FILM_COVERAGE: factor, channel, block
// length, then an optional UV texture block after the stack and the noise; 1 without).
float film_coverage(GpuMaterial m) {
    if ((m.flags & MATERIAL_FILM_COVERAGE) == 0u) return 1.0;
    uint o = film_variation_offset(m.table_offset);
    if ((m.flags & MATERIAL_FILM_THICKNESS_NOISE) != 0u) o += 3u;
    float f = spectra[o];
    if (spectra[o + 2u] > 0.0) f *= uv_texture_rgb(o + 3u, shading_uv)[uint(spectra[o + 1u])];
    return clamp(f, 0.0, 1.0);
}

// A partly covering film's lobe (§6.5 [A], glTF's iridescence factor): F M_film + (1 − F) M_bare,
// M_bare the zero-thickness film (the bare substrate) for the same directions and lobe.
mat4 film_cover(GpuMaterial m, mat4 M_film, float lambda_nm, vec3 wo, vec3 wi, uint lobe, bool classical) {
    float f = film_coverage(m);
    if (f >= 1.0) return M_film;
    return f * M_film + (1.0 - f) * film_mueller(m, lambda_nm, wo, wi, lobe, classical, 0.0);
}

// film_mueller with the film's coverage.
mat4 film_mueller_covered(GpuMaterial m, float lambda_nm, vec3 wo, vec3 wi, uint lobe, bool classical, float d_scale) {
    return film_cover(m, film_mueller(m, lambda_nm, wo, wi, lobe, classical, d_scale), lambda_nm, wo, wi, lobe, classical);
}
#endif
