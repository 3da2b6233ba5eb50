// Light sampling for NEE and light pdfs for MIS (docs/PHYSICS.md §4): one light category is
// chosen with the probabilities in Globals (emissive triangles by power, each distant
// light, each point or spot light, the environment), then a direction on it.
#ifndef GLINT_LIGHTS_GLSL
#define GLINT_LIGHTS_GLSL
#include "spectral/spectrum.glsl"
#include "spectral/rgb_uplift.glsl"
#include "lights/environment_map.glsl"

struct LightSample {
    vec3 wi;         // unit direction from the shading point toward the light
    float distance;  // to the sampled point (1e30 for lights at infinity)
    float pdf;       // solid-angle pdf including the category choice (selection prob for delta)
    uint light_ref;  // kind << LIGHT_KIND_SHIFT | index
    bool delta;      // a delta distribution (no MIS)
};

uint light_ref(uint kind, uint index) { return (kind << LIGHT_KIND_SHIFT) | index; }
uint light_kind(uint ref) { return ref >> LIGHT_KIND_SHIFT; }
uint light_index(uint ref) { return ref & ((1u << LIGHT_KIND_SHIFT) - 1u); }

bool has_environment() { return GLOBALS.environment_spectrum != 0xffffffffu; }
bool has_environment_map() { return GLOBALS.env_width > 0u && GLOBALS.env_height > 0u; }

// Solid-angle pdf of NEE choosing the environment and then direction wi.
float environment_light_pdf(vec3 wi) {
    float p = has_environment_map() ? env_map_pdf(wi, GLOBALS.env_width, GLOBALS.env_height) : INV_FOUR_PI;
    return GLOBALS.select_environment * p;
}

// Index of the emitter whose CDF interval contains u (emitter_cdf has emitter_count + 1 entries).
uint emitter_search(float u) {
    uint lo = 0u, hi = GLOBALS.emitter_count;
    while (lo + 1u < hi) {
        uint mid = (lo + hi) >> 1u;
        if (emitter_cdf[mid] <= u) lo = mid; else hi = mid;
    }
    return lo;
}

// Solid-angle pdf of reaching emissive triangle `tri` along ω from distance d with cosine cos_l.
float triangle_light_pdf_solid_angle(uint tri, float d, float cos_l) {
    if (cos_l <= 0.0) return 0.0;
    return GLOBALS.select_emitters * triangle_light_pdf[tri] * d * d / cos_l;
}

// The manifold NEE mirror group of triangle `tri` (lights/mirror_chain.glsl), or −1 if it is no
// mirror caster: its triangle_light_pdf holds −(1 + group).
int mirror_group_of(uint tri) {
    float v = triangle_light_pdf[tri];
    return v < 0.0 ? int(-v + 0.5) - 1 : -1;
}

// A uniform point on triangle `tri` (√u barycentrics) and the triangle's front normal ng.
vec3 triangle_point(uint tri, vec2 u, out vec3 ng) {
    uvec4 tv = triangle_vertices[tri];
    vec3 p0 = vertex_positions[tv.x].xyz, p1 = vertex_positions[tv.y].xyz, p2 = vertex_positions[tv.z].xyz;
    float su = sqrt(u.x);
    ng = triangle_normal(p0, p1, p2);
    return (1.0 - su) * p0 + (u.y * su) * p1 + ((1.0 - u.y) * su) * p2;
}

// The index k of `tri` among the refraction casters of manifold NEE (flat smooth-dielectric and
// transmission-grating triangles), or −1: the casters follow the emitters in emitter_triangles,
// in increasing order.
int refraction_caster_index(uint tri) {
    uint lo = GLOBALS.emitter_count, hi = GLOBALS.emitter_count + GLOBALS.caster_count;
    while (lo < hi) {
        uint mid = (lo + hi) >> 1u;
        uint t = emitter_triangles[mid];
        if (t == tri) return int(mid - GLOBALS.emitter_count);
        if (t < tri) lo = mid + 1u; else hi = mid;
    }
    return -1;
}
bool is_refraction_caster(uint tri) { return refraction_caster_index(tri) >= 0; }

// The lamps that manifold NEE's chains end on besides distant lights: the emissive triangles
// together (one lamp), then each point or spot light.
uint chain_lamp_count() { return (GLOBALS.emitter_count > 0u ? 1u : 0u) + GLOBALS.point_count; }

// The lights of the refraction chain (distant lights, then the lamps); each has a caster CDF.
uint refraction_light_count() { return GLOBALS.distant_count + chain_lamp_count(); }

// The refraction casters' tables in emitter_cdf (render::gpu_scene::caster_cdfs): after the
// emitters' CDF, per light the casters' CDF (caster_count + 1) and their plane-group
// probabilities (caster_count), then each caster's plane group; refraction_tables_end() is where
// the mirror tables start.
uint refraction_light_table(uint light) { return GLOBALS.emitter_count + 1u + light * (2u * GLOBALS.caster_count + 1u); }
uint refraction_tables_end() {
    return GLOBALS.caster_count > 0u ? refraction_light_table(refraction_light_count()) + GLOBALS.caster_count
                                     : GLOBALS.emitter_count + 1u;
}
uint refraction_caster_group(uint k) { return floatBitsToUint(emitter_cdf[refraction_light_table(refraction_light_count()) + k]); }

// Lamp `lamp` of chain_lamp_count()'s list as a chain endpoint: a point y on the emissive
// triangles (one by power from u_tri, then uniform from u_point; its front normal ng_y) or the
// point light's position. Returns y's area density for the emissive triangles, 1 for a point
// light, and the light's ref.
vec3 chain_lamp_point(uint lamp, float u_tri, vec2 u_point, out vec3 ng_y, out float density, out uint ref) {
    ng_y = vec3(0.0);
    density = 1.0;
    if (GLOBALS.emitter_count > 0u && lamp == 0u) {
        uint tri = emitter_triangles[emitter_search(u_tri)];
        density = triangle_light_pdf[tri];
        ref = light_ref(LIGHT_KIND_TRIANGLE, tri);
        return triangle_point(tri, u_point, ng_y);
    }
    uint l = GLOBALS.distant_count + lamp - (GLOBALS.emitter_count > 0u ? 1u : 0u);
    ref = light_ref(LIGHT_KIND_POINT, l);
    return lights[l].to_light.xyz;
}

// Whether the emissive triangle emits toward -wi (front face unless two-sided).
bool emits_toward(uint material, vec3 ng, vec3 wi) {
    GpuMaterial m = materials[material];
    if ((m.flags & MATERIAL_EMISSIVE) == 0u) return false;
    if ((m.flags & MATERIAL_TWO_SIDED_EMISSION) != 0u) return true;
    return dot(ng, -wi) > 0.0;
}

// A spot light's falloff toward unit direction w (from the light), scene::Spot::factor; 1 for
// a point light (§4.1).
float spot_factor(GpuLight l, vec3 w) {
    if (l.spot_falloff == SPOT_NONE) return 1.0;
    float c = dot(w, l.spot_axis.xyz);
    if (c <= l.spot_axis.w) return 0.0;
    if (l.spot_falloff == SPOT_FALLOFF_COSINE) {
        float t = clamp((c - l.spot_axis.w) / max(l.spot_cos_beam - l.spot_axis.w, 1e-7), 0.0, 1.0);
        return t * t;
    }
    float theta = acos(clamp(c, -1.0, 1.0));
    return theta <= l.spot_beam ? 1.0 : clamp((l.spot_cutoff - theta) / max(l.spot_cutoff - l.spot_beam, 1e-7), 0.0, 1.0);
}

bool sample_light(vec3 p, vec3 u, out LightSample ls) {
    ls.delta = false;
    ls.distance = 1e30;
    float x = u.x;
    // Emissive triangles.
    if (GLOBALS.emitter_count > 0u) {
        if (x < GLOBALS.select_emitters) {
            float ue = x / GLOBALS.select_emitters;
            uint k = emitter_search(ue);
            uint tri = emitter_triangles[k];
            vec3 ng;
            vec3 q = triangle_point(tri, u.yz, ng);
            vec3 v = q - p;
            float d = length(v);
            if (d <= 0.0) return false;
            ls.wi = v / d;
            ls.distance = d;
            if (!emits_toward(triangle_vertices[tri].w, ng, ls.wi)) return false;
            ls.pdf = triangle_light_pdf_solid_angle(tri, d, abs(dot(ng, ls.wi)));
            ls.light_ref = light_ref(LIGHT_KIND_TRIANGLE, tri);
            return ls.pdf > 0.0;
        }
        x -= GLOBALS.select_emitters;
    }
    // Distant lights, each with probability select_distant.
    for (uint i = 0u; i < GLOBALS.distant_count; ++i) {
        if (x < GLOBALS.select_distant) {
            GpuLight l = lights[i];
            ls.light_ref = light_ref(LIGHT_KIND_DISTANT, i);
            if (l.to_light.w >= 1.0) {
                ls.wi = l.to_light.xyz;
                ls.pdf = GLOBALS.select_distant;
                ls.delta = true;
            } else {
                ls.wi = to_world(sample_uniform_cone(u.yz, l.to_light.w), l.to_light.xyz);
                ls.pdf = GLOBALS.select_distant / l.solid_angle;
            }
            return true;
        }
        x -= GLOBALS.select_distant;
    }
    // Point and spot lights, each with probability select_point: delta lights (§4.1).
    for (uint i = 0u; i < GLOBALS.point_count; ++i) {
        if (x < GLOBALS.select_point) {
            uint li = GLOBALS.distant_count + i;
            GpuLight l = lights[li];
            vec3 v = l.to_light.xyz - p;
            float d = length(v);
            if (!(d > 0.0)) return false;
            ls.wi = v / d;
            ls.distance = d;
            ls.pdf = GLOBALS.select_point;
            ls.delta = true;
            ls.light_ref = light_ref(LIGHT_KIND_POINT, li);
            return spot_factor(l, -ls.wi) > 0.0;
        }
        x -= GLOBALS.select_point;
    }
    // Environment: the map by luminance, or the uniform sphere.
    if (has_environment()) {
        if (has_environment_map()) {
            float pdf;
            ls.wi = env_map_sample(u.yz, GLOBALS.env_width, GLOBALS.env_height, pdf);
            ls.pdf = GLOBALS.select_environment * pdf;
        } else {
            ls.wi = sample_uniform_sphere(u.yz);
            ls.pdf = GLOBALS.select_environment * INV_FOUR_PI;
        }
        ls.light_ref = light_ref(LIGHT_KIND_ENVIRONMENT, 0u);
        return true;
    }
    return false;
}

// Radiance of light `ref` toward -wi at λ, seen from distance `dist` (for delta distant lights:
// the irradiance; for point and spot lights: the irradiance I(λ, −wi) / dist² on a surface
// facing them, §4.1).
float light_emission(uint ref, vec3 wi, float lambda, float dist) {
    uint kind = light_kind(ref);
    if (kind == LIGHT_KIND_TRIANGLE) {
        GpuMaterial m = materials[triangle_vertices[light_index(ref)].w];
        return m.emission_scale * spectrum_eval(m.emission_spectrum, lambda);
    }
    if (kind == LIGHT_KIND_POINT) {
        GpuLight l = lights[light_index(ref)];
        // d² floored where it would underflow (a light touching a surface): finite, never NaN.
        return l.irradiance * spectrum_eval(l.spectrum, lambda) * spot_factor(l, -wi) / max(dist * dist, 1e-30);
    }
    if (kind == LIGHT_KIND_DISTANT) {
        GpuLight l = lights[light_index(ref)];
        if (l.to_light.w >= 1.0) return l.irradiance * spectrum_eval(l.spectrum, lambda);
        if (dot(wi, l.to_light.xyz) < l.to_light.w) return 0.0;
        return l.radiance * spectrum_eval(l.spectrum, lambda);
    }
    // Environment: constant spectrum, or the map's RGB uplifted under the emission white
    // (environment_spectrum then holds spectral::emission_white, so rgb (1,1,1) has Y = 1).
    float white = spectrum_eval(GLOBALS.environment_spectrum, lambda);
    if (has_environment_map()) {
        return GLOBALS.environment_scale * white * max(rgb_uplift(env_map_rgb(wi, GLOBALS.env_width, GLOBALS.env_height), lambda), 0.0);
    }
    return GLOBALS.environment_scale * white;
}
#endif
