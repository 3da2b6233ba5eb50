// Manifold NEE's specular chain (Hanika et al. 2015, Zeltner et al. 2020 in the light-side
// form): a light's ray — a distant light's direction, or the ray from a fixed point y on a lamp
// — refracts into a smooth dielectric body at p₁ (on a caster triangle), crosses it to p₂,
// refracts out and must pass through the anchor x. The unknown is p₁ on the caster's plane (2
// coordinates); the constraint is the 2D miss distance of the exit ray at x; Newton steps with
// a finite-difference Jacobian solve it. Casters are flat (gpu_scene.rs caster_triangles), so
// under a distant light the map is affine and one step converges; from a lamp point it curves
// gently, and the iteration continues.
//
// The solution's weight (derivation in docs/manifold-nee.md [D]): a collimated beam of
// perpendicular irradiance E puts E |n_g₁·ω_l| dA₁ through dA₁ at p₁; the chain carries it onto
// dA_⊥ = |det J| dA₁ at x, J = ∂c/∂u the constraint's Jacobian in the plane ⊥ the exit ray at x.
// So the anchor's irradiance from the chain is E T |n_g₁·ω_l| |cos θ_x| / |det J|, with T the
// chain's Fresnel transmission (the solve's Mueller matrices). With no body in the way the same
// construction gives |det J| = |n_g₁·ω_l| and the plain NEE estimate. From a lamp point y
// (radiance L, area element dA_y) the flux through dA₁ is L |n_y·ω| |n_g₁·ω| dA_y dA₁ / r₁²
// (ω = (y − p₁)/r₁, J taken with y fixed), so E = L |n_y·ω| / r₁² per unit lamp area; a point
// light's intensity I gives E = I / r₁².
//
// A transmission grating interface (docs/manifold-nee.md "Transmission gratings") turns the
// light into one order m instead of refracting it (materials/grating.glsl
// grating_chain_transmit), drawn per grating interface by its power (ChainOrders); the same
// weight holds with the order's power share in the solve's Mueller matrix (an order's radiance
// factor (η_x/η_i)² is refraction's: its direction-cosine map has refraction's Jacobian), over
// the order's probability.
#ifndef GLINT_SPECULAR_CHAIN_GLSL
#define GLINT_SPECULAR_CHAIN_GLSL
#include "common/math.glsl"
#include "scene/surface.glsl"
#include "spectral/spectrum.glsl"
#include "lights/lights.glsl"
#include "materials/grating.glsl"

// Newton iterations before giving up, and the miss distance (relative to |x − p₂|) that counts
// as a solution: 1e-5 rad, far below any disc's size.
#define CHAIN_MAX_ITERATIONS 8
#define CHAIN_TOLERANCE 1e-5

struct ChainPoint {
    bool ok;
    vec3 to_light;  // at p₁, toward the light
    Surface s1;  // entry surface, at p₁ on the caster's plane
    vec3 d1;   // propagation direction inside the body
    Surface s2;  // exit surface
    vec3 d2;   // propagation direction after the exit
    ivec2 order;  // the orders at the entry and exit (0 at a smooth dielectric)
    float p_order;  // their probability (1 without a grating)
};

// A caster triangle's plane: origin (vertex 0), orthonormal in-plane axes, front normal.
struct CasterPlane {
    vec3 o;
    vec3 e1;
    vec3 e2;
    vec3 ng;
    float scale;  // √area, m
};

CasterPlane caster_plane(uint tri) {
    uvec4 tv = triangle_vertices[tri];
    vec3 p0 = vertex_positions[tv.x].xyz, p1 = vertex_positions[tv.y].xyz, p2 = vertex_positions[tv.z].xyz;
    CasterPlane c;
    c.o = p0;
    c.ng = triangle_normal(p0, p1, p2);
    c.e1 = normalize(p1 - p0);
    c.e2 = cross(c.ng, c.e1);
    c.scale = sqrt(triangle_area_of(p0, p1, p2));
    return c;
}

float dielectric_index(uint material, float lambda) {
    return max(spectrum_eval(materials[material].ior_n_spectrum, lambda), 1e-4);
}

// The orders of a chain's grating interfaces (materials/grating.glsl grating_chain_order): the
// entry's, drawn before the chain is solved from the chain's reference at the caster's centroid
// (the light's direction there, and d1_ref, the light's direction inside after that order), and
// the exit's, drawn from u_exit at the exit triangle each trace meets (its centroid, d1_ref),
// kept while the traces meet the same triangle.
struct ChainOrders {
    int entry;
    float p_entry;
    vec3 d1_ref;
    float u_exit;
    uint exit_tri;
    int exit;
    float p_exit;
};

ChainOrders chain_orders(uint tri, vec4 light, float lambda, vec2 u_order) {
    ChainOrders o;
    o.entry = 0;
    o.p_entry = 1.0;
    o.u_exit = u_order.y;
    o.exit_tri = 0xffffffffu;
    o.exit = 0;
    o.p_exit = 1.0;
    o.d1_ref = vec3(0.0);
    if (!scene_has_kind(MATERIAL_GRATING)) return o;
    Surface s = surface_at(tri, vec2(1.0 / 3.0));
    vec3 to_light = light.w != 0.0 ? normalize(light.xyz - s.position) : light.xyz;
    GpuMaterial m = materials[s.material];
    o.d1_ref = -s.ns;
    if (material_is(m, MATERIAL_GRATING)) {
        o.entry = grating_chain_order(m, lambda, s.position, s.ns, -to_light, u_order.x, o.p_entry);
        vec3 d;
        if (grating_chain_transmit(m, lambda, s.position, s.ns, -to_light, o.entry, d) ||
            grating_chain_transmit(m, lambda, s.position, s.ns, -to_light, 0, d))
            o.d1_ref = d;
    } else {
        vec3 d = refract(-to_light, s.ns, 1.0 / dielectric_index(s.material, lambda));
        if (dot(d, d) > 0.0) o.d1_ref = d;
    }
    return o;
}

// The chain from plane coordinates u on caster `tri` at λ for `light`: a direction toward a
// distant light (w = 0) or a lamp point (w = 1). Refraction in (air → body), the closest hit
// inside, refraction out (body → air); at a transmission grating the order of `orders`. Fails unless the light meets the caster's front, the exit is a
// refraction caster (a flat smooth-dielectric or transmission-grating triangle) hit from inside
// and does not reflect totally.
ChainPoint trace_chain(uint tri, CasterPlane cp, vec2 u, vec4 light, float lambda, inout ChainOrders orders) {
    ChainPoint c;
    c.ok = false;
    c.order = ivec2(0);
    c.p_order = 1.0;
    vec3 p1 = cp.o + u.x * cp.e1 + u.y * cp.e2;
    vec3 to_light = light.xyz;
    if (light.w != 0.0) {
        to_light -= p1;
        float r = length(to_light);
        if (!(r > 0.0)) return c;
        to_light /= r;
    }
    c.to_light = to_light;
    c.s1 = surface_at(tri, triangle_barycentric(tri, p1));
    c.s1.position = p1;
    if (dot(cp.ng, to_light) <= 0.0 || dot(c.s1.ns, to_light) <= 0.0) return c;
    GpuMaterial m1 = materials[c.s1.material];
    c.order.x = orders.entry;
    c.p_order = orders.p_entry;
    if (material_is(m1, MATERIAL_GRATING)) {
        if (!grating_chain_transmit(m1, lambda, p1, c.s1.ns, -to_light, orders.entry, c.d1)) return c;
    } else {
        c.d1 = refract(-to_light, c.s1.ns, 1.0 / dielectric_index(c.s1.material, lambda));
    }
    if (dot(c.d1, cp.ng) >= 0.0) return c;
    float t;
    uint tri2;
    vec2 bary2;
    vec3 o = offset_origin(p1, cp.ng, c.d1, GLOBALS.ray_epsilon);
    if (!trace_closest(o, c.d1, 0.0, 1e30, t, tri2, bary2)) return c;
    c.s2 = surface_at(tri2, bary2);
    if (!is_refraction_caster(tri2)) return c;
    if (dot(c.d1, c.s2.ng) <= 0.0 || dot(c.d1, c.s2.ns) <= 0.0) return c;
    GpuMaterial m2 = materials[c.s2.material];
    if (material_is(m2, MATERIAL_GRATING)) {
        if (orders.exit_tri != tri2) {
            Surface r = surface_at(tri2, vec2(1.0 / 3.0));
            orders.exit = grating_chain_order(m2, lambda, r.position, r.ns, orders.d1_ref, orders.u_exit, orders.p_exit);
            orders.exit_tri = tri2;
        }
        c.order.y = orders.exit;
        c.p_order *= orders.p_exit;
        if (!grating_chain_transmit(m2, lambda, c.s2.position, c.s2.ns, c.d1, orders.exit, c.d2)) return c;
    } else {
        c.d2 = refract(c.d1, -c.s2.ns, dielectric_index(c.s2.material, lambda));
    }
    if (dot(c.d2, c.d2) == 0.0 || dot(c.d2, c.s2.ng) <= 0.0) return c;
    c.d2 = normalize(c.d2);
    c.ok = true;
    return c;
}

// Under a distant light a chain from caster `tri` may enter anywhere on its plane group
// (render::gpu_scene::caster_plane_groups; the map is affine there, so every triangle of the
// group reaches the same solution): whether the solution's entry p₁, outside `tri`, lies on
// another triangle of the group, found by a short ray onto the plane from the light's side;
// c.s1 then becomes that triangle's surface.
bool chain_on_plane_group(uint tri, CasterPlane cp, inout ChainPoint c) {
    float t, h = 1e-3 * cp.scale;
    uint hit;
    vec2 bary;
    if (!trace_closest(c.s1.position + h * c.to_light, -c.to_light, 0.0, 2.0 * h, t, hit, bary)) return false;
    int k = refraction_caster_index(hit), k0 = refraction_caster_index(tri);
    if (k < 0 || k0 < 0 || refraction_caster_group(uint(k)) != refraction_caster_group(uint(k0))) return false;
    vec3 p1 = c.s1.position;
    c.s1 = surface_at(hit, triangle_barycentric(hit, p1));
    c.s1.position = p1;
    return true;
}

// Miss distance of the chain's exit ray at x (common/math.glsl ray_miss).
bool chain_miss(ChainPoint c, vec3 x, vec3 d_ref, vec3 a1, vec3 a2, out vec2 miss) {
    return ray_miss(c.s2.position, c.d2, x, d_ref, a1, a2, miss);
}

// Solves the chain to anchor x from the seed u (coordinates on plane cp of caster `tri`). On
// success returns the chain at the solution (p₁ inside the triangle) and |det J| (m² per m²).
bool solve_chain(uint tri, CasterPlane cp, vec2 u, vec3 x, vec4 light, float lambda, inout ChainOrders orders,
                 out ChainPoint c, out float det_j) {
    float h = 1e-3 * cp.scale;
    det_j = 0.0;
    for (int it = 0; it <= CHAIN_MAX_ITERATIONS; ++it) {
        c = trace_chain(tri, cp, u, light, lambda, orders);
        if (!c.ok) return false;
        vec3 a1, a2;
        make_frame(c.d2, a1, a2);
        vec2 m0, mx, my;
        if (!chain_miss(c, x, c.d2, a1, a2, m0)) return false;
        // Forward differences along the plane axes, in the same miss plane.
        ChainPoint cx = trace_chain(tri, cp, u + vec2(h, 0.0), light, lambda, orders);
        ChainPoint cy = trace_chain(tri, cp, u + vec2(0.0, h), light, lambda, orders);
        if (!cx.ok || !cy.ok) return false;
        if (!chain_miss(cx, x, c.d2, a1, a2, mx) || !chain_miss(cy, x, c.d2, a1, a2, my)) return false;
        mat2 J = mat2((mx - m0) / h, (my - m0) / h);
        det_j = abs(determinant(J));
        float dist = distance(x, c.s2.position);
        if (length(m0) <= CHAIN_TOLERANCE * dist) {
            vec2 b = triangle_barycentric(tri, c.s1.position);
            if (!(det_j > 0.0)) return false;
            if (b.x >= 0.0 && b.y >= 0.0 && b.x + b.y <= 1.0) return true;
            return light.w == 0.0 && chain_on_plane_group(tri, cp, c);
        }
        if (it == CHAIN_MAX_ITERATIONS || !(det_j > 1e-12)) return false;
        vec2 du = -(inverse(J) * m0);
        // Damp steps that would leave the triangle's neighbourhood.
        float l = length(du), lmax = 4.0 * cp.scale;
        if (l > lmax) du *= lmax / l;
        u += du;
    }
    return false;
}
#endif
