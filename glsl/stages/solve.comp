#version 460
// @variant lambertian GLINT_LAMBERTIAN_ONLY
// Stage 5, solve (PHYSICS.md §5.4 without the coherence terms yet): for each light
// connection and each spectral sample (λ₀ and three rotated wavelengths, or λ₀ alone, §2.2),
// sources an unpolarized Stokes vector at the light and walks the recorded vertices forward
// (light → camera): rotate into the interaction frame (§1.4), apply the recorded lobe's Mueller
// matrix at that wavelength, times |cos θ_i| at non-delta vertices. At the camera: rotate into
// the sensor frame, apply the optional polarizer, accumulate S₀ (and S).
#include "common/kernel.glsl"
#include "common/math.glsl"
#include "common/queues.glsl"
#include "spectral/spectrum.glsl"
#include "lights/lights.glsl"
#include "polar/stokes.glsl"
#include "polar/retarder.glsl"
#include "bsdf/bsdf.glsl"

// Emission arriving along an escaped ray, with MIS against the BSDF pdf `pdf_bsdf`
// (0: the previous vertex was the camera or a delta lobe, so no MIS).
float escape_emission(vec3 wi, float lambda, float pdf_bsdf) {
    float sum = 0.0;
    if (has_environment()) {
        float w = pdf_bsdf > 0.0 ? power_heuristic(pdf_bsdf, environment_light_pdf(wi)) : 1.0;
        sum += w * light_emission(light_ref(LIGHT_KIND_ENVIRONMENT, 0u), wi, lambda);
    }
    for (uint i = 0u; i < GLOBALS.distant_count; ++i) {
        GpuDistantLight l = distant_lights[i];
        if (l.to_light.w >= 1.0 || dot(wi, l.to_light.xyz) < l.to_light.w) continue;
        float w = pdf_bsdf > 0.0 ? power_heuristic(pdf_bsdf, GLOBALS.select_distant / l.solid_angle) : 1.0;
        sum += w * light_emission(light_ref(LIGHT_KIND_DISTANT, i), wi, lambda);
    }
    return sum;
}

// The rotation rule of PHYSICS.md §2.2: λ_j = 380 + ((λ₀ − 380 + 100 j) mod 400).
float rotated_wavelength(float lambda0, uint j) {
    return LAMBDA_MIN + mod(lambda0 - LAMBDA_MIN + 100.0 * float(j), LAMBDA_MAX - LAMBDA_MIN);
}

// A path is solved at λ₀ only if it has a dispersive delta vertex (refraction through a
// dispersive dielectric) or a Harvey–Shack vertex, whose lobe shape (scatter) or choice
// (specular fraction) depends on λ without hero-wavelength MIS (§2.2, §6.4).
bool path_is_hero_only(uint slot, uint n) {
#ifdef GLINT_LAMBERTIAN_ONLY
    return false;
#else
    for (uint v = 0u; v < n; ++v) {
        GpuMaterial m = materials[floatBitsToUint(path_vertices[vertex_index(VERTEX_POSITION, v, slot)].w)];
        if (m.kind == MATERIAL_ROUGH_CONDUCTOR || m.kind == MATERIAL_ROUGH_DIELECTRIC) return true;
        uint lobe = floatBitsToUint(path_vertices[vertex_index(VERTEX_SHADING_NORMAL, v, slot)].w);
        if (m.kind == MATERIAL_SMOOTH_DIELECTRIC && (m.flags & MATERIAL_DISPERSIVE) != 0u &&
            (lobe & 255u) == LOBE_TRANSMISSION) return true;
    }
    return false;
#endif
}

// Stokes vector arriving at the camera (image frame, after the polarizer) at wavelength λ.
vec4 transport(uint slot, uint n, uint ref, uint kind, vec4 dir_factor, vec4 w, float lambda) {
    vec3 wl = dir_factor.xyz;
    // Source: unpolarized emitted radiance at λ with its MIS weight and path factor.
    float value;
    if (kind == CONNECT_ESCAPE) {
        value = escape_emission(wl, lambda, w.x);
    } else if (kind == CONNECT_NEE) {
        float mis = w.z != 0.0 ? 1.0 : power_heuristic(w.y, w.x);
        value = mis * light_emission(ref, wl, lambda);
    } else {
        float mis = w.x > 0.0 ? power_heuristic(w.x, w.y) : 1.0;
        value = mis * light_emission(ref, wl, lambda);
    }
    vec4 S = vec4(value * dir_factor.w, 0.0, 0.0, 0.0);
    vec3 x = perpendicular_axis(-wl);  // bundle frame x̂ about the travel direction

    // Forward walk over the recorded vertices, light to camera.
    vec3 travel = -wl;
    for (int v = int(n) - 1; v >= 0 && S.x != 0.0; --v) {
        uint dv = uint(v);
        vec4 pos = path_vertices[vertex_index(VERTEX_POSITION, dv, slot)];
        vec4 ns_lobe = path_vertices[vertex_index(VERTEX_SHADING_NORMAL, dv, slot)];
        vec3 ng = path_vertices[vertex_index(VERTEX_GEOMETRIC_NORMAL, dv, slot)].xyz;
        vec3 wo = path_vertices[vertex_index(VERTEX_OUTGOING, dv, slot)].xyz;
        bool last = dv + 1u == n;
        vec3 wi = last ? wl : path_vertices[vertex_index(VERTEX_INCIDENT, dv, slot)].xyz;
        uint lobe = floatBitsToUint(ns_lobe.w);
        // An NEE connection uses the vertex's non-delta lobe on the side of the light.
        if (last && kind == CONNECT_NEE) lobe = dot(ng, wo) * dot(ng, wi) > 0.0 ? LOBE_REFLECTION : LOBE_TRANSMISSION;
#ifdef GLINT_LAMBERTIAN_ONLY
        // Depolarizers only: S stays (S₀, 0, 0, 0), which frame rotations leave unchanged, and
        // M = diag(f, 0, 0, 0): the same arithmetic on S₀ as the general kernel.
        float f = lambertian_eval(spectrum_eval(materials[floatBitsToUint(pos.w)].albedo_spectrum, lambda), ns_lobe.xyz, ng, wo, wi);
        S = vec4(f * S.x, 0.0, 0.0, 0.0) * abs(dot(ns_lobe.xyz, wi));
#else
        mat4 M = bsdf_mueller(floatBitsToUint(pos.w), lambda, ns_lobe.xyz, ng, wo, wi, lobe);
        vec3 s_axis = interaction_s_axis(-wi, wo, x);
        S = M * stokes_to_frame(S, x, s_axis, -wi);
        if ((lobe & LOBE_DELTA_BIT) == 0u) S *= abs(dot(ns_lobe.xyz, wi));
        x = s_axis;
#endif
        travel = wo;
    }

    // Sensor frame: x̂ = the image's right axis (ŷ = travel × x̂ is the image's up).
    vec3 right = GLOBALS.camera_right.xyz;
    vec3 x_cam = right - dot(right, travel) * travel;
    x_cam = dot(x_cam, x_cam) > 1e-12 ? normalize(x_cam) : perpendicular_axis(travel);
#ifndef GLINT_LAMBERTIAN_ONLY
    S = stokes_to_frame(S, x, x_cam, travel);
#endif
    if ((GLOBALS.film_flags & FILM_POLARIZER) != 0u) S = linear_polarizer(GLOBALS.polarizer_angle) * S;

    return S;
}

void main() {
    uint k = thread_index();
    if (k >= queue_counters[QUEUE_SOLVE]) return;
    uvec4 info = solve_info_at(k);
    vec4 dir_factor = solve_data[0u * SOLVE_CAPACITY + k];
    vec4 w = solve_data[1u * SOLVE_CAPACITY + k];
    uint slot = info.x, n = info.y, ref = info.z, kind = info.w;
    float lambda0 = path_scalars[slot].x;

    // Estimator of §2.2: (1/4) Σ_j g(λ_j)/p_u over the rotated set, or g(λ₀)/p_u hero-only.
    uint count = path_is_hero_only(slot, n) ? 1u : 4u;
    vec3 xyz = vec3(0.0);
    vec4 stokes_y = vec4(0.0);
    for (uint j = 0u; j < count; ++j) {
        float lambda = j == 0u ? lambda0 : rotated_wavelength(lambda0, j);
        vec4 S = transport(slot, n, ref, kind, dir_factor, w, lambda);
        vec3 cmf_l = cmf_eval(lambda);
        xyz += S.x * cmf_l;
        stokes_y += S * cmf_l.y;
    }
    float weight = 1.0 / (float(count) * HERO_PDF);
    bool nee = kind == CONNECT_NEE;
    path_contribution[(nee ? CONTRIBUTION_NEE : CONTRIBUTION_HIT) * WAVE + slot] += vec4(xyz * weight, 0.0);
    if ((GLOBALS.film_flags & FILM_STOKES) != 0u) {
        path_contribution[(nee ? CONTRIBUTION_STOKES_NEE : CONTRIBUTION_STOKES_HIT) * WAVE + slot] += stokes_y * weight;
    }
}
