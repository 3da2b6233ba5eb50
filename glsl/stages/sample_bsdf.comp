#version 460
// Variants: the materials axis of src/layout.rs KERNEL_AXES.
// Stage 3, sample BSDF (the sample stage, docs/PHYSICS.md §4): at the hero wavelength with a
// scalar throughput. For each hit: pushes an emitter-hit connection, records the path
// vertex (with its lobe and delta flag), pushes an NEE shadow ray at non-delta materials,
// queues manifold NEE there, samples the next direction from the coherent BSDF, applies
// Russian roulette.
// BSDF values are not baked into the path factor; the solve stage evaluates them.
#include "common/kernel.glsl"
#include "common/math.glsl"
#include "common/rng.glsl"
#include "common/queues.glsl"
#include "spectral/spectrum.glsl"
#include "scene/surface.glsl"
#include "lights/lights.glsl"
#include "bsdf/bsdf.glsl"

void main() {
    uint k = thread_index();
    if (k >= queue_counters[QUEUE_HIT]) return;
    uint j = hit_ray[k];
    vec4 hd = hit_data[k];
    uint slot = ray_slot_at(push.parity, j);
    vec3 d = ray_direction_at(push.parity, j).xyz;
    uint tri = floatBitsToUint(hd.w);
    Surface s = surface_at(tri, hd.yz);
    uvec4 st = path_state[slot];
    vec4 sc = path_scalars[slot];
    uint rng = st.x;
    float lambda = sc.x;
    uint b = push.bounce;
    vec3 wo = -d;
    // The hit's texture coordinates as the path vertex stores them (scene/texture.glsl).
    uint uv_bits = uv_pack(s.uv);
    shading_uv = uv_unpack(uv_bits);

    // Emitter hit: connection with the vertices recorded so far (count b). sc.z = 0 after a
    // delta lobe or at the camera: MIS weight 1. Skipped where manifold NEE's reflection or
    // refraction chain generates the path (PATH_MIRROR_COVERED, PATH_CHAIN_COVERED).
    if (emits_toward(s.material, s.ng, d) && (st.w & PATH_MIRROR_COVERED) == 0u &&
        (st.w & PATH_CHAIN_REFRACTION) != PATH_CHAIN_COVERED) {
        float pdf_light = sc.z > 0.0 ? triangle_light_pdf_solid_angle(tri, hd.x, abs(dot(s.ng, d))) : 0.0;
        solve_push(uvec4(slot, b, light_ref(LIGHT_KIND_TRIANGLE, tri), CONNECT_EMITTER_HIT),
                   vec4(d, sc.y), vec4(sc.z, pdf_light, 0.0, hd.x));
    }
    if (b >= GLOBALS.max_depth) return;

    // Two-sided materials see their normals on the side of ω_o; dielectrics keep the front.
    vec3 ng = s.ng, ns = s.ns;
    if (material_is_two_sided(s.material) && dot(ng, wo) < 0.0) { ng = -ng; ns = -ns; }

    // Fixed number of random numbers per vertex, whatever the branch (determinism).
    vec3 u_light = vec3(rng_next(rng), rng_next2(rng));
    vec4 u_bsdf = vec4(rng_next2(rng), rng_next2(rng));
    float u_rr = rng_next(rng);
    float eps = GLOBALS.ray_epsilon;

    // Continue the path: sample the coherent BSDF at λ₀ (a non-delta draw's weight comes below).
    BsdfSample bs;
    bool ok = bsdf_sample(s.material, lambda, s.position, ns, ng, wo, u_bsdf, bs);
    bool delta = (bs.lobe & LOBE_DELTA_BIT) != 0u;
    // NEE at non-delta materials: a shadow ray carrying the connection it becomes if unoccluded.
    LightSample ls;
    bool nee = !material_is_delta_only(s.material) && sample_light(s.position, u_light, ls);
    // One call site of bsdf_eval and bsdf_pdf for both directions (pass 0: the light's, pass 1:
    // the drawn one): each call site inlines every material's lobe (bsdf_sample's comment), and
    // an unrolled loop would be two call sites again.
    [[dont_unroll]] for (uint pass = 0u; pass < 2u; ++pass) {
        bool drawn = pass == 1u;
        if (drawn ? ok && !delta : nee) {
            vec3 wi = drawn ? bs.wi : ls.wi;
            float f = bsdf_eval(s.material, lambda, s.position, ns, ng, wo, wi);
            bool pdf_needed = drawn ? bs.pdf == BSDF_PDF_BY_CALLER : f > 0.0 && !ls.delta;
            float pdf_b = pdf_needed ? bsdf_pdf(s.material, lambda, s.position, ns, ng, wo, wi) : (drawn ? bs.pdf : 0.0);
            if (drawn) {
                bs.pdf = pdf_b;
                bs.weight = f * abs(dot(ns, wi)) / pdf_b;
                ok = pdf_b > 0.0 && bs.weight > 0.0 && !isinf(bs.weight) && !isnan(bs.weight);
            } else if (f > 0.0) {
                vec3 o = offset_origin(s.position, ng, ls.wi, eps);
                float tmax = ls.distance < 1e29 ? ls.distance * (1.0 - 1e-4) : 1e30;
                uint q = atomicAdd(queue_counters[QUEUE_SHADOW], 1u);
                shadow_write(q, o, tmax, uvec4(slot, b + 1u, ls.light_ref, CONNECT_NEE),
                             vec4(ls.wi, sc.y / ls.pdf), vec4(pdf_b, ls.pdf, ls.delta ? 1.0 : 0.0, min(ls.distance, 1e30)));
            }
        }
    }

    // Feature AOVs (docs/denoising.md): the first hit's shading normal (toward ω_o) and distance;
    // the albedo guide of the path's first vertex that is not delta-only.
    if ((GLOBALS.film_flags & FILM_AOV) != 0u) {
        if (b == 0u) path_contribution[CONTRIBUTION_AOV_GEOMETRY * WAVE + slot] = vec4(dot(s.ns, wo) < 0.0 ? -s.ns : s.ns, hd.x);
        uint ai = CONTRIBUTION_AOV_ALBEDO * WAVE + slot;
        if (path_contribution[ai].w == 0.0 && !material_is_delta_only(s.material))
            path_contribution[ai] = vec4(bsdf_guide_albedo_xyz(s.material, lambda), 1.0);
    }

    // Manifold NEE from this vertex (manifold_nee.comp) when a chain's vertices fit in
    // max_depth, as they would for a BSDF-sampled path; and the chain state its escapes and
    // emitter hits read (common/queues.glsl PATH_CHAIN_*, PATH_MIRROR_*).
    bool anchor = !material_is_delta_only(s.material);
    bool refraction = anchor && GLOBALS.caster_count > 0u && b + 1u + MANIFOLD_CHAIN <= GLOBALS.max_depth;
    bool reflection = anchor && GLOBALS.mirror_count > 0u && b + 2u <= GLOBALS.max_depth;
    if (refraction || reflection) manifold_write(atomicAdd(queue_counters[QUEUE_MANIFOLD], 1u), slot, sc.y);
    uint chain = PATH_CHAIN_NONE;
    uint refraction_state = st.w & PATH_CHAIN_REFRACTION;
    if (refraction && ok && !delta) {
        chain = PATH_CHAIN_ANCHOR;
    } else if (ok && delta && refraction_state != PATH_CHAIN_NONE && (bs.lobe & 255u) == LOBE_TRANSMISSION &&
               is_refraction_caster(tri) && refraction_chain_order_ok(materials[s.material], bs.lobe)) {
        // The solver's chain seen backward, through caster triangles only (at a transmission
        // grating, in an order the chain draws): first the light leaving the body (ω_o outside),
        // then entering it (ω_o inside).
        bool outside = dot(s.ng, wo) > 0.0;
        if ((refraction_state == PATH_CHAIN_ANCHOR && outside) || (refraction_state == PATH_CHAIN_ANCHOR + 1u && !outside))
            chain = refraction_state + 1u;
    }
    if (reflection && ok && !delta) {
        chain |= PATH_MIRROR_ANCHOR;
    } else if (ok && delta && (bs.lobe & 255u) == LOBE_REFLECTION && (st.w & PATH_MIRROR_ANCHOR) != 0u &&
               mirror_group_of(tri) >= 0) {
        // The reflection chain seen backward: a delta reflection on a mirror caster right after
        // its anchor; the next hit's emitter is manifold NEE's.
        chain |= PATH_MIRROR_COVERED;
    }

    // The Lambertian prefix of vertex b (docs/PHYSICS.md §5.4), written ahead by bounce b−1;
    // empty at the camera (the solve reads no product for a prefix of length 0).
    uint prefix_len = 0u;
    vec4 prefix = vec4(1.0);
    if (b > 0u) {
        prefix_len = floatBitsToUint(path_vertices[vertex_index(VERTEX_GEOMETRIC_NORMAL, b, slot)].w);
        prefix = path_vertices[vertex_index(VERTEX_PREFIX, b, slot)];
    }
    path_vertices[vertex_index(VERTEX_POSITION, b, slot)] = vec4(s.position, uintBitsToFloat(s.material));
    path_vertices[vertex_index(VERTEX_SHADING_NORMAL, b, slot)] = vec4(ns, uintBitsToFloat(bs.lobe));
    path_vertices[vertex_index(VERTEX_GEOMETRIC_NORMAL, b, slot)] = vec4(ng, uintBitsToFloat(prefix_len));
    path_vertices[vertex_index(VERTEX_OUTGOING, b, slot)] = vec4(wo, uintBitsToFloat(uv_bits));
    path_vertices[vertex_index(VERTEX_INCIDENT, b, slot)] = vec4(bs.wi, ok ? bs.pdf : 0.0);
    path_state[slot] = uvec4(rng, st.y, b + 1u, chain);
    if (!ok) return;
    // Vertex b+1's Lambertian prefix: this one's, times this vertex's factor at λ₀ and the rotated
    // wavelengths when the prefix reaches it and it is Lambertian (the solve's arithmetic, with
    // the recorded ns, ng, ω_o, ω_i). manifold_nee.comp leaves the fields alone.
    if (b + 1u < GLOBALS.max_depth) {
        GpuMaterial m = materials[s.material];
        if (prefix_len == b && material_is(m, MATERIAL_LAMBERTIAN)) {
            float cos_i = abs(dot(ns, bs.wi));
            for (uint j = 0u; j < 4u; ++j) {
                float lj = j == 0u ? lambda : rotated_wavelength(lambda, j);
                prefix[j] *= lambertian_eval(material_albedo(m, lj), ns, ng, wo, bs.wi) * cos_i;
            }
            prefix_len = b + 1u;
        }
        path_vertices[vertex_index(VERTEX_GEOMETRIC_NORMAL, b + 1u, slot)].w = uintBitsToFloat(prefix_len);
        path_vertices[vertex_index(VERTEX_PREFIX, b + 1u, slot)] = prefix;
    }
    float beta = sc.w * bs.weight;
    float factor = sc.y / bs.pdf;
    if (b + 1u >= GLOBALS.rr_start_depth) {
        float q = clamp(beta, 0.05, 1.0);
        if (u_rr >= q) return;
        factor /= q;
        beta /= q;
    }
    path_scalars[slot] = vec4(lambda, factor, delta ? 0.0 : bs.pdf, beta);
    uint r = atomicAdd(queue_counters[push.parity == 0u ? QUEUE_RAY1 : QUEUE_RAY0], 1u);
    ray_write(1u - push.parity, r, offset_origin(s.position, ng, bs.wi, eps), 0.0, bs.wi, 1e30, slot);
}
