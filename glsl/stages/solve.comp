#version 460
// Variants: the materials axis of src/layout.rs KERNEL_AXES.
// Stage 5, the PLT solve (docs/PHYSICS.md §5). For each light connection: source a ray bundle at the
// light (unpolarized Stokes vector, diffusivity D_eff, §5.3), then walk the recorded vertices
// forward, light → camera (§5.4): propagate (area bundles), rotate S and D into the interaction
// frame (§1.4), apply the recorded lobe's Mueller matrix at each wavelength (partially coherent:
// the lobe sees the bundle's Σ_surf), × |cos θ_i| at non-delta vertices, transform D (§5.5).
// At the camera: rotate into the sensor frame, apply the optional polarizer, and accumulate S₀
// with the spectral estimator of §2.2 (hero only, rotation rule, or emission sampling).
//
// Specialization ("model no more than a scene needs", src/layout.rs SPEC_*): the pipeline
// carries the scene's material kinds only (bsdf/bsdf.glsl material_is); depolarizers only give
// scalar S₀ transport (no frames, no coherence); without SPEC_FEATURE_COHERENCE (the mode or
// the scene's materials need no D) the D bookkeeping folds away. The general kernel tracks D
// only on paths with a coherence-sensitive vertex; tests/it/specialization.rs shows that the
// skipped work changes no pixel.
#include "common/kernel.glsl"
#include "common/math.glsl"
#include "common/rng.glsl"
#include "common/queues.glsl"
#include "spectral/spectrum.glsl"
#include "spectral/emission_sampling.glsl"
#include "lights/lights.glsl"
#include "polar/stokes.glsl"
#include "polar/retarder.glsl"
#include "bsdf/bsdf.glsl"
#include "plt/coherence.glsl"

#define SOLVE_COHERENCE ((SPEC_FEATURES & SPEC_FEATURE_COHERENCE) != 0u && !scene_lambertian_only() && \
                         (GLOBALS.coherence_flags & COHERENCE_SOLVE) != 0u)

// Manifold NEE's connections (the refraction and the reflection chain) and their chains' lengths.
bool is_manifold(uint kind) { return kind == CONNECT_MANIFOLD || kind == CONNECT_MANIFOLD_REFLECTION; }
uint manifold_chain(uint kind) { return kind == CONNECT_MANIFOLD ? MANIFOLD_CHAIN : 1u; }

// The vertex where a light connection leaves the sampled path (its lobe is chosen by the
// connection, not recorded): the last one for NEE, the one before the chain for manifold NEE;
// none (n) for hits and escapes.
uint connection_anchor(uint n, uint kind) {
    if (kind == CONNECT_NEE) return n - 1u;
    if (is_manifold(kind)) return n - 1u - manifold_chain(kind);
    return n;
}

// ω_i at the anchor: toward the light (NEE), toward the chain's first vertex (manifold NEE).
vec3 anchor_wi(uint slot, uint v, uint kind, vec3 wl) {
    if (!is_manifold(kind)) return wl;
    vec3 p = path_vertices[vertex_index(VERTEX_POSITION, v, slot)].xyz;
    return normalize(path_vertices[vertex_index(VERTEX_POSITION, v + 1u, slot)].xyz - p);
}

// The recorded lobe of vertex v; at a connection's anchor, the non-delta lobe on the side of
// the light (§5.4).
uint vertex_lobe(uint slot, uint v, uint n, uint kind, vec3 wl) {
    uint lobe = floatBitsToUint(path_vertices[vertex_index(VERTEX_SHADING_NORMAL, v, slot)].w);
    if (v == connection_anchor(n, kind)) {
        vec3 ng = path_vertices[vertex_index(VERTEX_GEOMETRIC_NORMAL, v, slot)].xyz;
        vec3 wo = path_vertices[vertex_index(VERTEX_OUTGOING, v, slot)].xyz;
        lobe = lobe_between(ng, wo, anchor_wi(slot, v, kind, wl));
    }
    return lobe;
}

uint vertex_material(uint slot, uint v) {
    return floatBitsToUint(path_vertices[vertex_index(VERTEX_POSITION, v, slot)].w);
}

// What a path needs (§2.2, §5): λ₀ only if it has a dispersive delta vertex or a Harvey–Shack
// scatter/specular vertex (its lobe shape or choice depends on λ, no hero-wavelength MIS), or in
// the coherent and pc-sampling modes (one generalized ray has one wavelength); the coherence
// bookkeeping only if some vertex's lobe depends on the bundle's coherence.
struct PathModels {
    bool hero_only;
    bool hero_mis;        // four rotated wavelengths with hero-wavelength MIS (λ-dependent lobes)
    bool coherence;
    bool last_sensitive;  // the vertex nearest the light is coherence-sensitive
    float last_disk_max;  // its material's disk_radius_max (largest analytically integrated sun)
};

// The connection's Lambertian prefix (docs/PHYSICS.md §5.4): vertices 0..m−1 are Lambertian and
// q holds Q_m at the rotated wavelengths; read at the anchor (manifold NEE: the chain after it is
// the manifold stage's), else at the last vertex. None (m = 0) without vertices.
struct Prefix {
    uint m;
    vec4 q;
};

Prefix connection_prefix(uint slot, uint n, uint kind) {
    Prefix p;
    p.m = 0u;
    p.q = vec4(1.0);
    if (n == 0u || (GLOBALS.coherence_flags & SOLVE_WHOLE_PATH) != 0u) return p;
    uint a = is_manifold(kind) ? connection_anchor(n, kind) : n - 1u;
    p.m = floatBitsToUint(path_vertices[vertex_index(VERTEX_GEOMETRIC_NORMAL, a, slot)].w);
    p.q = path_vertices[vertex_index(VERTEX_PREFIX, a, slot)];
    return p;
}

// Vertices below `first` are Lambertian: they change none of the path's models.
PathModels path_models(uint slot, uint n, uint kind, vec3 wl, uint first) {
    PathModels pm;
    pm.hero_only = GLOBALS.mode == MODE_COHERENT || GLOBALS.mode == MODE_PC_SAMPLING;
    pm.hero_mis = false;
    pm.coherence = false;
    pm.last_sensitive = false;
    pm.last_disk_max = 0.0;
    if (scene_lambertian_only()) return pm;
    bool classical = GLOBALS.mode == MODE_RAY_OPTICS;
    bool lambda_lobe = false;
    for (uint v = first; v < n; ++v) {
        uint mi = vertex_material(slot, v);
        GpuMaterial m = materials[mi];
        uint lobe = vertex_lobe(slot, v, n, kind, wl);
        if (material_has(m, TRAIT_COHERENCE_SENSITIVE) && !classical) lambda_lobe = true;
        // A dispersive refraction leaves in a λ-dependent direction (a transmissive grating's m = 0
        // transmission refracts like the smooth dielectric).
        if (material_has(m, TRAIT_DISPERSIVE) && (lobe & 255u) == LOBE_TRANSMISSION) pm.hero_only = true;
        // Diffraction orders m ≠ 0 do too (§2.2), except in ray-optics.
        if (material_has(m, TRAIT_DIFFRACTIVE) && !classical && (lobe >> 16) != ((128u << 8) | 128u)) pm.hero_only = true;
        bool sensitive = bsdf_coherence_sensitive(mi, lobe);
        // A single film needs D too (bsdf_needs_d) but is not "sensitive": last_sensitive, and
        // with it the analytic sun integration, stays off.
        pm.coherence = pm.coherence || sensitive || bsdf_needs_d(mi);
        if (v + 1u == n) {
            pm.last_sensitive = sensitive;
            pm.last_disk_max = m.disk_radius_max;
        }
    }
    // A Harvey–Shack vertex (lobe shape and specular/scatter choice depend on λ) keeps four
    // wavelengths only with hero-wavelength MIS over the symmetric rotated set (§2.2).
    pm.hero_mis = lambda_lobe && !pm.hero_only;
    if (!SOLVE_COHERENCE) {
        pm.coherence = false;
        pm.last_sensitive = false;
    } else if ((GLOBALS.coherence_flags & COHERENCE_TRACK_ALL) != 0u) {
        pm.coherence = true;
    }
    return pm;
}

// A sourced bundle (§5.3): the direction it arrives from at the last vertex, its D_eff there,
// and whether it is an area bundle (D_eff ∝ 1/r², r = its distance from the source, m).
struct Bundle {
    vec3 dir;
    vec3 d;
    bool area;
    float r;
};

// Whether the distant light `ref` is integrated analytically over its disk at the last vertex:
// the vertex is coherence-sensitive, the disk fits the bundle (Ω_s ≤ Ω_max), and the lobe is
// wide enough that the Gaussian stand-in errs by at most 1 % anywhere in the highlight
// (disk radius ≤ disk_radius_max, src/scene/materials/surface.rs); a sharper lobe sees the
// disk-sampled light with D = 0, exact in the mean like the coherent mode. The bundle then
// arrives along the axis with D = C_src Ω_s (C_src = π matches the disk's second moment,
// coherence.py §3), the sample stage's disk sample only decides visibility, and for MIS the
// light is a delta light there: NEE weight 1, BSDF-sampled escapes do not add it (§4) [A].
bool distant_integrated(uint ref, PathModels pm) {
    if (!pm.last_sensitive || light_kind(ref) != LIGHT_KIND_DISTANT) return false;
    GpuLight l = lights[light_index(ref)];
    float radius = sqrt(max(0.0, 1.0 - l.to_light.w * l.to_light.w));
    return l.to_light.w < 1.0 && l.solid_angle <= GLOBALS.omega_max && radius <= pm.last_disk_max;
}

// The NEE technique's solid-angle density of reaching the light along wl: stored with NEE and
// emitter-hit connections, looked up for an escape (ref names the environment or one distant light).
float light_pdf_of(uint kind, uint ref, vec3 wl, vec4 w) {
    if (kind != CONNECT_ESCAPE) return w.y;
    if (light_kind(ref) == LIGHT_KIND_ENVIRONMENT) return environment_light_pdf(wl);
    return GLOBALS.select_distant / lights[light_index(ref)].solid_angle;
}

// The connection's MIS weight (power heuristic, §4), the same at every wavelength: 1 for an
// analytically integrated or delta light (NEE only), and after a delta lobe or at the camera
// (pdf_bsdf = w.x = 0).
float source_mis(uint kind, float p_light, vec4 w, bool integrated) {
    // Manifold NEE: its escapes are skipped (main), so it alone generates its paths.
    if (integrated || is_manifold(kind)) return 1.0;
    if (kind == CONNECT_NEE) return w.z != 0.0 ? 1.0 : power_heuristic(p_light, w.x);
    return w.x > 0.0 ? power_heuristic(w.x, p_light) : 1.0;
}

// The bundle of §5.3 for a connection to light `ref` reached along wl (distance w.w, m).
Bundle source_bundle(uint ref, vec3 wl, vec4 w, PathModels pm) {
    Bundle b;
    b.dir = wl;
    b.d = vec3(0.0);
    b.area = false;
    b.r = 0.0;
    if (!pm.coherence) return b;
    uint lk = light_kind(ref);
    if (lk == LIGHT_KIND_TRIANGLE) {
        b.area = true;
        b.r = w.w;
        b.d = coherence_source_area(GLOBALS.source_area, w.w, GLOBALS.c_src, GLOBALS.omega_max);
    } else if (lk == LIGHT_KIND_POINT) {
        // A point source is spatially coherent at every distance (§4.1): D = 0.
    } else if (lk == LIGHT_KIND_DISTANT) {
        // The sample stage's disk sample already spreads a distant light over its cone, so a
        // bundle along it carries no extra spread (D = 0, §5.3 "avoid double counting"), unless
        // the disk is integrated analytically (distant_integrated).
        GpuLight l = lights[light_index(ref)];
        if (distant_integrated(ref, pm)) {
            b.dir = l.to_light.xyz;
            b.d = coherence_source_distant(l.solid_angle, GLOBALS.c_src, GLOBALS.omega_max);
        }
    } else {
        // Environment: a cluster of 3 × 3 texels around the direction, or Ω_max for a constant
        // environment (§5.3).
        float om = GLOBALS.omega_max;
        if (has_environment_map()) {
            float st = sqrt(max(0.0, 1.0 - wl.y * wl.y));
            om = 9.0 * (TWO_PI / float(GLOBALS.env_width)) * (PI / float(GLOBALS.env_height)) * st;
        }
        b.d = coherence_source_distant(om, GLOBALS.c_src, GLOBALS.omega_max);
    }
    return b;
}

// Stokes vector arriving at the camera (image frame, after the polarizer) at wavelength λ for
// the source value `value` (emission × MIS × path factor) and the bundle `bun`. The walk stops
// at vertex `first`: the Lambertian vertices below it leave S₀ × q (their prefix product at λ,
// 1 for first = 0) and no polarization. With `densities` (hero-wavelength MIS) it also returns
// the sample stage's densities at λ: log Π p_v over the walked vertices before the last
// (log_prefix; the Lambertian prefix's do not depend on λ and cancel in the MIS weight), and
// the last vertex's density of the connection direction (p_last), and then walks the whole
// path even where S vanishes.
vec4 transport(uint slot, uint n, uint kind, vec3 wl, Bundle bun, float value, float lambda, bool track,
               bool densities, uint first, float q, out float log_prefix, out float p_last) {
    log_prefix = 0.0;
    p_last = 0.0;
    vec4 S = vec4(value, 0.0, 0.0, 0.0);
    vec3 x = perpendicular_axis(-bun.dir);  // bundle frame x̂ about the travel direction
    vec3 D = bun.d;
    bool area = bun.area, pending = false;
    float r = bun.r;
    vec3 prev = vec3(0.0);
    vec3 travel = -bun.dir;
    uint anchor = connection_anchor(n, kind);
    // Hero-wavelength MIS densities: the sampled vertices before the anchor (manifold NEE's
    // chain is solved, not sampled), else all before the last.
    uint prefix_end = is_manifold(kind) ? anchor : n - 1u;
    for (int v = int(n) - 1; v >= int(first) && (S.x != 0.0 || densities); --v) {
        uint dv = uint(v);
        vec4 pos = path_vertices[vertex_index(VERTEX_POSITION, dv, slot)];
        vec4 ns_lobe = path_vertices[vertex_index(VERTEX_SHADING_NORMAL, dv, slot)];
        vec3 ng = path_vertices[vertex_index(VERTEX_GEOMETRIC_NORMAL, dv, slot)].xyz;
        vec4 wo_uv = path_vertices[vertex_index(VERTEX_OUTGOING, dv, slot)];
        vec3 wo = wo_uv.xyz;
        shading_uv = uv_unpack(floatBitsToUint(wo_uv.w));
        bool last = dv + 1u == n;
        vec3 wi = last ? bun.dir
                : (dv == anchor ? anchor_wi(slot, dv, kind, wl) : path_vertices[vertex_index(VERTEX_INCIDENT, dv, slot)].xyz);
        uint lobe = vertex_lobe(slot, dv, n, kind, wl);
        uint mi = floatBitsToUint(pos.w);
        if (scene_lambertian_only()) {
            // Depolarizers only: S stays (S₀, 0, 0, 0), which frame rotations leave unchanged,
            // and M = diag(f, 0, 0, 0): the same arithmetic on S₀ as the general kernel.
            float f = lambertian_eval(material_albedo(materials[mi], lambda), ns_lobe.xyz, ng, wo, wi);
            S = vec4(f * S.x, 0.0, 0.0, 0.0) * abs(dot(ns_lobe.xyz, wi));
            prev = pos.xyz;
            travel = wo;
            continue;
        }
        vec3 s_axis = interaction_s_axis(-wi, wo, incidence_plane_axis(-wi, ns_lobe.xyz, x));
        vec3 d_in = vec3(0.0);
        if (track) {
            // 1. Propagate from the previous vertex (area bundles; a Lambertian vertex sources a
            //    new area bundle at the next receiver, §5.5 [A]).
            if (!last) {
                float dist = distance(pos.xyz, prev);
                if (pending) {
                    D = coherence_source_area(GLOBALS.source_area, dist, GLOBALS.c_src, GLOBALS.omega_max);
                    r = dist;
                    area = true;
                    pending = false;
                } else if (area) {
                    D = coherence_propagate(D, r, dist);
                    r += dist;
                }
            }
            // 2. Rotate D into the incident interaction frame.
            D = coherence_to_frame(D, x, s_axis, -wi);
            d_in = D;
        } else if (GLOBALS.mode == MODE_PC_SAMPLING) {
            // pc-sampling: every vertex sees the global coherence bound, isotropic.
            d_in = pc_bound_d();
        }
        if (densities) {
            float p = bsdf_lobe_density(mi, lambda, pos.xyz, ns_lobe.xyz, ng, wo, wi, lobe);
            if (last) p_last = p; else if (dv < prefix_end) log_prefix += log(max(p, 1e-30));
        }
        // 3. The recorded lobe at λ (partially coherent through d_in), × |cos θ_i| if non-delta.
        mat4 M = bsdf_mueller(mi, lambda, pos.xyz, ns_lobe.xyz, ng, wo, wi, lobe, d_in, s_axis);
        S = M * stokes_to_frame(S, x, s_axis, -wi);
        if ((lobe & LOBE_DELTA_BIT) == 0u) S *= abs(dot(ns_lobe.xyz, wi));
        // 4. Transform D into the outgoing frame (§5.5): P for every lobe but a diffuse reset.
        if (track) {
            if (bsdf_resets_coherence(mi, lobe)) {
                pending = true;
            } else {
                mat2 P = coherence_transfer(-wi, wo, s_axis, ns_lobe.xyz);
                D = coherence_transform(D, P, bsdf_medium_ratio(mi, lambda, ng, wo, wi));
            }
        }
        x = s_axis;
        prev = pos.xyz;
        travel = wo;
    }

    if (first > 0u) {
        // Through the Lambertian prefix: S₀ only, which no frame rotation changes.
        S = vec4(S.x * q, 0.0, 0.0, 0.0);
    } else if (!scene_lambertian_only()) {
        // Sensor frame (docs/PHYSICS.md §1.4): ŷ = the image's up projected onto the plane ⟂ the
        // ray, x̂ = up × travel (the image's right on the axis): the frame of an ideal analyzer
        // sheet on the sensor plane under Korger's tilted-incidence rule (§6.10), and Mitsuba's.
        vec3 x_cam = cross(GLOBALS.camera_up.xyz, travel);
        x_cam = dot(x_cam, x_cam) > 1e-12 ? normalize(x_cam) : perpendicular_axis(travel);
        S = stokes_to_frame(S, x, x_cam, travel);
    }
    if ((GLOBALS.film_flags & FILM_POLARIZER) != 0u) S = linear_polarizer(GLOBALS.polarizer_angle) * S;
    return S;
}

// Offset in `spectra` of the emission CDF of light `ref`, or EMISSION_CDF_NONE (rotation rule).
uint source_emission_cdf(uint ref) {
    uint lk = light_kind(ref);
    if (lk == LIGHT_KIND_TRIANGLE) return materials[triangle_vertices[light_index(ref)].w].emission_cdf;
    if (lk == LIGHT_KIND_DISTANT || lk == LIGHT_KIND_POINT) return lights[light_index(ref)].emission_cdf;
    return EMISSION_CDF_NONE;
}

vec3 xyz_sum;
vec4 stokes_sum;

// One source's contribution with the estimator of §2.2 [D]:
//   emission sampling: F̂ = Σ_s g(λ_s) / (p_u + 3 p_e(λ_s)), λ₁..λ₃ ~ p_e;
//   rotation rule:     F̂ = ¼ Σ_s g(λ_s) / p_u;   hero only: F̂ = g(λ₀) / p_u.
void contribute(uint slot, uint n, uint kind, uint ref, vec3 wl, vec4 dir_factor, vec4 w, PathModels pm,
                Prefix pre, float lambda0, uint rng) {
    bool integrated = distant_integrated(ref, pm);
    if (integrated && kind != CONNECT_NEE) return;
    Bundle bun = source_bundle(ref, wl, w, pm);
    uint count = pm.hero_only ? 1u : 4u;
    uint cdf = count == 4u && !pm.hero_mis ? source_emission_cdf(ref) : EMISSION_CDF_NONE;
    vec3 xyz = vec3(0.0);
    vec4 stokes = vec4(0.0);
    // Hero-wavelength MIS: Σ_k exp(log_prefix_k − log_prefix_0) · P_k, P_k = the densities at λ_k
    // of every technique that generates the last segment.
    float denominator = 0.0, log_prefix0 = 0.0, p_technique = 0.0;
    float p_light = light_pdf_of(kind, ref, wl, w);
    bool light_delta = integrated || (kind == CONNECT_NEE && w.z != 0.0);
    // Hero-wavelength MIS replaces the per-technique weight by its own (below).
    float mis = pm.hero_mis ? 1.0 : source_mis(kind, p_light, w, integrated);
    // λ₁..λ₃ ~ p_e, stratified: P_e⁻¹((u + (j − 1)/3) mod 1). Each is marginally p_e, so the
    // balance heuristic stays unbiased; the strata cut the colour noise of broadband lights
    // (iid draws gave 2–3× the per-pixel variance of the rotation rule under D65).
    float u_strata = rng_next(rng);
    for (uint j = 0u; j < count; ++j) {
        float u = fract(u_strata + float(j - 1u) * (1.0 / 3.0));
        float lambda = j == 0u ? lambda0
                     : (cdf != EMISSION_CDF_NONE ? sample_emission_wavelength(cdf, u) : rotated_wavelength(lambda0, j));
        float weight = cdf != EMISSION_CDF_NONE ? 1.0 / (HERO_PDF + 3.0 * emission_wavelength_pdf(cdf, lambda))
                                                : 1.0 / (float(count) * HERO_PDF);
        float value = mis * light_emission(ref, wl, lambda, w.w) * dir_factor.w;
        if (pm.hero_mis) {
            weight = 1.0 / HERO_PDF;  // the MIS weight replaces the ¼ (§2.2)
        } else if (!(value != 0.0)) {
            continue;
        }
        float lp, pl;
        // The prefix holds the rotated wavelengths: emission-sampled ones walk the whole path.
        bool rotated = j == 0u || cdf == EMISSION_CDF_NONE;
        vec4 S = transport(slot, n, kind, wl, bun, value, lambda, pm.coherence, pm.hero_mis, rotated ? pre.m : 0u,
                           pre.q[j], lp, pl) *
                 weight;
        if (pm.hero_mis) {
            if (j == 0u) {
                log_prefix0 = lp;
                p_technique = is_manifold(kind) ? 1.0 : (kind == CONNECT_NEE ? p_light : pl);
            }
            // Techniques of the last segment: NEE (p_light) unless the last lobe is a delta, and
            // BSDF sampling (pl) unless the light is a delta light.
            bool last_delta = kind != CONNECT_NEE && w.x == 0.0;
            float pk = last_delta ? pl : p_light + (light_delta ? 0.0 : pl);
            // Manifold NEE alone generates its last segments, with a density that does not
            // depend on λ for the non-dispersive bodies and the mirrors it shares wavelengths
            // through.
            if (is_manifold(kind)) pk = 1.0;
            denominator += exp(min(lp - log_prefix0, 80.0)) * pk;
        }
        vec3 cmf_l = cmf_eval(lambda);
        xyz += S.x * cmf_l;
        stokes += S * cmf_l.y;
    }
    float w_hero = 1.0;
    if (pm.hero_mis) w_hero = denominator > 0.0 && p_technique > 0.0 ? p_technique / denominator : 0.0;
    xyz_sum += xyz * w_hero;
    stokes_sum += stokes * w_hero;
}

void main() {
    uint k = thread_index();
    if (k >= queue_counters[QUEUE_SOLVE]) return;
    uvec4 info = solve_info_at(k);
    vec4 dir_factor = solve_direction_factor_at(k);
    vec4 w = solve_weights_at(k);
    uint slot = info.x, n = info.y, ref = info.z, kind = info.w;
    float lambda0 = path_scalars[slot].x;
    vec3 wl = dir_factor.xyz;
    Prefix pre = connection_prefix(slot, n, kind);
    PathModels pm = path_models(slot, n, kind, wl, pre.m);
    // Per-connection random numbers from the connection's identity (pixel, pass, depth, kind),
    // so renders are deterministic whatever the order of the solve queue.
    uint rng = rng_seed(path_state[slot].y, push.sample_index, pcg_hash(GLOBALS.seed ^ (n * 4u + kind) * 2654435761u));

    xyz_sum = vec3(0.0);
    stokes_sum = vec4(0.0);
    // The sources of this connection: an escaped ray sees the environment (first) and every
    // distant light whose disk contains it; the other kinds have their one light. One call site
    // of contribute: every call site inlines the whole path walk, and three of them tripled the
    // kernel and its cold lavapipe compile.
    bool escape = kind == CONNECT_ESCAPE;
    uint env = escape && has_environment() ? 1u : 0u;
    uint sources = escape ? env + GLOBALS.distant_count : 1u;
    for (uint s = 0u; s < sources; ++s) {
        uint src = ref;
        bool seen = true;
        if (escape && s < env) {
            src = light_ref(LIGHT_KIND_ENVIRONMENT, 0u);
        } else if (escape) {
            vec4 tl = lights[s - env].to_light;
            src = light_ref(LIGHT_KIND_DISTANT, s - env);
            // w.z = 1: manifold NEE already connects this chain to the distant lights.
            seen = tl.w < 1.0 && dot(wl, tl.xyz) >= tl.w && w.z == 0.0;
        }
        if (seen) contribute(slot, n, kind, src, wl, dir_factor, w, pm, pre, lambda0, rng);
    }
    uint section = kind == CONNECT_NEE ? CONTRIBUTION_NEE : (is_manifold(kind) ? CONTRIBUTION_MANIFOLD : CONTRIBUTION_HIT);
    uint stokes_section = kind == CONNECT_NEE ? CONTRIBUTION_STOKES_NEE
                        : (is_manifold(kind) ? CONTRIBUTION_STOKES_MANIFOLD : CONTRIBUTION_STOKES_HIT);
    path_contribution[section * WAVE + slot] += vec4(xyz_sum, 0.0);
    if ((GLOBALS.film_flags & FILM_STOKES) != 0u) path_contribution[stokes_section * WAVE + slot] += stokes_sum;
}
