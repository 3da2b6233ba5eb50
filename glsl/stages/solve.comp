#version 460
// Stage 5, solve: for each light connection, sources the light's emission at λ₀ and walks
// the recorded vertices forward (light → camera), evaluating each BSDF times |cos θ_i|.
// Classical radiometric transport for now; the PLT solve (PHYSICS.md §5) replaces the
// per-vertex scalar product with Stokes/Mueller and coherence transforms.
#include "common/kernel.glsl"
#include "common/math.glsl"
#include "common/queues.glsl"
#include "spectral/spectrum.glsl"
#include "lights/lights.glsl"
#include "bsdf/bsdf.glsl"

// Emission arriving along an escaped ray, with MIS against the BSDF pdf `pdf_bsdf`
// (0: the previous vertex was the camera or a delta lobe, so no MIS).
float escape_emission(vec3 wi, float lambda, float pdf_bsdf) {
    float sum = 0.0;
    if (has_environment()) {
        float w = pdf_bsdf > 0.0 ? power_heuristic(pdf_bsdf, GLOBALS.select_environment * INV_FOUR_PI) : 1.0;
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

void main() {
    uint k = thread_index();
    if (k >= queue_counters[QUEUE_SOLVE]) return;
    uvec4 info = solve_info_at(k);
    vec4 dir_factor = solve_data[0u * SOLVE_CAPACITY + k];
    vec4 w = solve_data[1u * SOLVE_CAPACITY + k];
    uint slot = info.x, n = info.y, ref = info.z, kind = info.w;
    float lambda = path_scalars[slot].x;
    vec3 wl = dir_factor.xyz;

    // Source: emitted radiance at λ₀ with its MIS weight.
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
    value *= dir_factor.w;

    // Forward walk over the recorded vertices, light to camera.
    for (int v = int(n) - 1; v >= 0 && value != 0.0; --v) {
        uint dv = uint(v);
        vec4 pos = path_vertices[vertex_index(VERTEX_POSITION, dv, slot)];
        vec3 ns = path_vertices[vertex_index(VERTEX_SHADING_NORMAL, dv, slot)].xyz;
        vec3 ng = path_vertices[vertex_index(VERTEX_GEOMETRIC_NORMAL, dv, slot)].xyz;
        vec3 wo = path_vertices[vertex_index(VERTEX_OUTGOING, dv, slot)].xyz;
        vec3 wi = dv + 1u == n ? wl : path_vertices[vertex_index(VERTEX_INCIDENT, dv, slot)].xyz;
        value *= bsdf_eval(floatBitsToUint(pos.w), lambda, ns, ng, wo, wi) * abs(dot(ns, wi));
    }

    // Hero-wavelength estimator (PHYSICS.md §2.2, hero only): g(λ₀)/p_u into XYZ.
    vec3 xyz = value * cmf_eval(lambda) / HERO_PDF;
    uint section = kind == CONNECT_NEE ? CONTRIBUTION_NEE : CONTRIBUTION_HIT;
    path_contribution[section * WAVE + slot] += vec4(xyz, 0.0);
}
