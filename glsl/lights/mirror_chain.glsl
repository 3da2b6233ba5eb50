// Manifold NEE's reflection chain (docs/manifold-nee.md "Reflections"): a ray from the anchor x
// along ω meets a mirror caster at p (its closest hit), reflects about the shading normal and
// must pass through a point y on a lamp. The unknown is ω (two coordinates in a frame about the
// current iterate, so that the Jacobian is per radian of ω at the solution); the constraint is
// the reflected ray's 2D miss distance at y, in the plane through y perpendicular to it; Newton
// steps with a finite-difference Jacobian, halved where they would leave the caster's group or
// not shrink the miss.
//
// The weight [D]: radiance along a specular chain is the lamp's times the reflection's Mueller
// matrix (the solve applies it), and a cone dω at x reaches dA_⊥ = |det J| dω perpendicular to
// the ray at y, J = ∂c/∂ω. The anchor's irradiance from a lamp patch dA_y is therefore
// R L |n_y·d| dA_y |cos θ_x| / |det J|; from a point light of intensity I, R I |cos θ_x| / |det J|.
// Without the mirror the same construction gives |det J| = r² and plain NEE.
//
// A reflective grating caster turns the ray into one diffraction order m instead (docs/PHYSICS.md
// §4.2): the air grating equation t(ω_o) + t(ω_i) = m (λ₀/Λ) ĝ(p) replaces the law of reflection
// (bare or under a coat: the same air directions, an order trapped in the coat fails), and an
// order carries L_o = η_m L_i along unit-Jacobian direction cosines, so the weight above holds
// with the order's efficiency in the solve's Mueller matrix.
#ifndef GLINT_MIRROR_CHAIN_GLSL
#define GLINT_MIRROR_CHAIN_GLSL
#include "common/math.glsl"
#include "scene/surface.glsl"
#include "lights/lights.glsl"
#include "materials/material.glsl"
#include "bsdf/grating_bsdf.glsl"

// Newton iterations, step halvings per iteration, and the miss (relative to |y − p|) that
// counts as a solution; the finite-difference step in ω (rad).
#define MIRROR_MAX_ITERATIONS 6
#define MIRROR_MAX_HALVINGS 3
#define MIRROR_TOLERANCE 1e-5
#define MIRROR_FD_STEP 1e-4
// Newton iterations of a grating order's seed on the caster's plane.
#define GRATING_SEED_ITERATIONS 16

// A group of mirror casters (render::gpu_scene::mirror_tables): its casters are
// emitter_triangles[mirror_first() + first ..][count], chosen with probability cdf_hi − cdf_lo.
struct MirrorGroup {
    uint first;
    uint count;
    float cdf_lo;
    float cdf_hi;
    vec3 centre;   // bounding sphere
    float radius;
};

// Where the mirror tables start in emitter_cdf: after the emitters' CDF and the refraction
// casters' tables (lights.glsl refraction_tables_end).
uint mirror_table_base() { return refraction_tables_end(); }
uint mirror_first() { return GLOBALS.emitter_count + GLOBALS.caster_count; }

MirrorGroup mirror_group(uint g) {
    uint o = mirror_table_base() + g * MIRROR_GROUP_FLOATS;
    MirrorGroup m;
    m.first = floatBitsToUint(emitter_cdf[o]);
    m.count = floatBitsToUint(emitter_cdf[o + 1u]);
    m.cdf_lo = emitter_cdf[o + 2u];
    m.cdf_hi = emitter_cdf[o + 3u];
    m.centre = vec3(emitter_cdf[o + 4u], emitter_cdf[o + 5u], emitter_cdf[o + 6u]);
    m.radius = emitter_cdf[o + 7u];
    return m;
}

// The group whose CDF interval contains u, and u rescaled to [0, 1) within it.
uint mirror_group_search(float u, out MirrorGroup m, out float u_in) {
    uint lo = 0u, hi = GLOBALS.mirror_group_count;
    while (lo + 1u < hi) {
        uint mid = (lo + hi) >> 1u;
        if (mirror_group(mid).cdf_lo <= u) lo = mid; else hi = mid;
    }
    m = mirror_group(lo);
    u_in = clamp((u - m.cdf_lo) / max(m.cdf_hi - m.cdf_lo, 1e-30), 0.0, 0.99999994);
    return lo;
}

// The caster of group g (group record m) whose CDF interval contains u.
uint mirror_caster_search(uint g, MirrorGroup m, float u) {
    uint base = mirror_table_base() + GLOBALS.mirror_group_count * MIRROR_GROUP_FLOATS + m.first + g;
    uint lo = 0u, hi = m.count;
    while (lo + 1u < hi) {
        uint mid = (lo + hi) >> 1u;
        if (emitter_cdf[base + mid] <= u) lo = mid; else hi = mid;
    }
    return emitter_triangles[mirror_first() + m.first + lo];
}

struct MirrorChain {
    Surface s;  // at p, normals on the side the ray arrives from (mirror casters are two-sided)
    vec3 w;     // x → p
    vec3 d;     // the reflected direction, p → y
};

// Whether caster material m diffracts: a reflective 1D grating, bare or coated (the only
// gratings render::gpu_scene makes casters).
bool mirror_diffracts(GpuMaterial m) { return material_is(m, MATERIAL_GRATING); }

// The order range of a mirror caster: a grating's (grating_max_order; the same at every λ, so
// the chain's density does not depend on the path's wavelength: an order-0 chain keeps four, and
// the solve's hero-wavelength MIS takes a manifold connection's density as λ-independent); 0 for
// a mirror.
int mirror_max_order(GpuMaterial m) { return mirror_diffracts(m) ? grating_max_order(m) : 0; }

// The turn at surface point c.s of the ray along c.w: normals turned toward the ray (mirror
// casters are two-sided), then the reflection about the shading normal (order 0 of a mirror),
// or a grating's order `order` at λ (nm), from the same frame and grating vector as the sample
// stage (materials/grating.glsl); false unless the shading normal faces the ray, the order
// leaves the grating into the air and it leaves above the geometric surface (the sample
// stage's side test, bsdf.glsl geometric_side_ok).
bool mirror_redirect(inout MirrorChain c, float lambda, int order) {
    if (dot(c.s.ng, c.w) > 0.0) {
        c.s.ng = -c.s.ng;
        c.s.ns = -c.s.ns;
    }
    if (dot(c.s.ns, c.w) >= 0.0) return false;
    GpuMaterial m = materials[c.s.material];
    if (mirror_diffracts(m)) {
        LocalFrame f = local_frame(c.s.ns);
        float nc = grating_coat_or_air(m, lambda);
        vec3 wic;
        if (!grating_order_direction(grating_at(m, c.s.position, f.t, f.b), lambda, nc, nc, false,
                                     coated_grating_into_coat(to_local(f, -c.w), nc), ivec2(order, 0), wic) ||
            !coated_grating_escapes(wic, nc))
            return false;
        c.d = from_local(f, coated_grating_out_of_coat(wic, nc));
    } else {
        if (order != 0) return false;
        c.d = reflect(c.w, c.s.ns);
    }
    return dot(c.d, c.s.ng) > 0.0;
}

// The chain along ω = w from origin o: its closest hit must be a caster of group g.
bool mirror_trace(vec3 o, vec3 w, int g, float lambda, int order, out MirrorChain c) {
    float t;
    uint tri;
    vec2 bary;
    c.w = w;
    if (!trace_closest(o, w, 0.0, 1e30, t, tri, bary) || mirror_group_of(tri) != g) return false;
    c.s = surface_at(tri, bary);
    return mirror_redirect(c, lambda, order);
}

// The chain along w on the plane of triangle `tri`, its barycentrics (and so its shading
// normal) extended linearly beyond the edges: the finite differences' chain, without a trace.
bool mirror_on_plane(uint tri, vec3 o, vec3 w, float lambda, int order, out MirrorChain c) {
    c.w = w;
    uvec4 tv = triangle_vertices[tri];
    vec3 p0 = vertex_positions[tv.x].xyz;
    vec3 n = cross(vertex_positions[tv.y].xyz - p0, vertex_positions[tv.z].xyz - p0);
    float den = dot(n, w);
    if (den == 0.0) return false;
    float t = dot(p0 - o, n) / den;
    if (!(t > 0.0)) return false;
    vec3 p = o + t * w;
    c.s = surface_at(tri, triangle_barycentric(tri, p));
    c.s.position = p;
    return mirror_redirect(c, lambda, order);
}

// Seeds for the chain from x to y on a group. A sphere's reflection point p = c + r n has its
// normal n bisecting the directions to x and y: the fixed-point iteration
// n ← normalize(x̂(p) + ŷ(p)) contracts by about r/distance, and gives a group that is (nearly) a
// sphere a seed within its tessellation. A flat triangle reflects y at the point where the line
// from x to y's mirror image crosses its plane (exact).
vec3 sphere_reflection_point(vec3 x, vec3 y, vec3 centre, float radius) {
    vec3 n = normalize(normalize(x - centre) + normalize(y - centre));
    for (int i = 0; i < 12; ++i) {
        vec3 p = centre + radius * n;
        vec3 b = normalize(x - p) + normalize(y - p);
        if (!(dot(b, b) > 1e-12)) break;
        n = normalize(b);
    }
    return centre + radius * n;
}

vec3 plane_reflection_point(uint tri, vec3 x, vec3 y) {
    uvec4 tv = triangle_vertices[tri];
    vec3 p0 = vertex_positions[tv.x].xyz;
    vec3 n = normalize(cross(vertex_positions[tv.y].xyz - p0, vertex_positions[tv.z].xyz - p0));
    vec3 y_image = y - 2.0 * dot(y - p0, n) * n;
    float dx = dot(x - p0, n), dy = dot(y_image - p0, n);
    if (!(abs(dx - dy) > 0.0)) return p0;
    return x + (dx / (dx - dy)) * (y_image - x);
}

// The seed of a grating order's chain: the point p on the plane of triangle `tri` where the
// tangential parts of the unit directions toward x and y sum to the order's shift s(p) =
// m (λ/Λ) ĝ(p) (§4.2), found by Newton on G(p) = t(û_x) + t(û_y) − s(p), whose Jacobian is minus
// the Hessian of |p − x| + |p − y| (the shift's own derivative, zero on a linear grating, is left
// out), with the step halved until |G| shrinks. On a linear grating G is the gradient of a
// strictly convex function, so the root is unique and Newton reaches it from the plane's mirror
// point even where the order does not propagate there (the mirror's seed would fail). False
// if there is no root (the order propagates nowhere on the plane).
// G(p) in the plane's frame (e1, e2), and H (false where p meets x or y).
bool grating_seed_residual(uint tri, vec3 x, vec3 y, float lambda, int order, vec3 p, vec3 e1, vec3 e2,
                           out vec2 g, out mat2 H) {
    g = vec2(0.0);
    H = mat2(0.0);
    vec3 ux = x - p, uy = y - p;
    float rx = length(ux), ry = length(uy);
    if (!(rx > 0.0) || !(ry > 0.0)) return false;
    ux /= rx;
    uy /= ry;
    Surface s = surface_at(tri, triangle_barycentric(tri, p));
    // The frame of mirror_redirect: the shading normal turned toward x.
    vec3 ns = dot(s.ns, ux) < 0.0 ? -s.ns : s.ns;
    LocalFrame f = local_frame(ns);
    vec2 shift = grating_order_shift(grating_at(materials[s.material], p, f.t, f.b), lambda, ivec2(order, 0));
    vec3 gw = ux + uy - (shift.x * f.t + shift.y * f.b);
    g = vec2(dot(gw, e1), dot(gw, e2));
    // H = Σ (I − û ûᵀ)/r restricted to the plane.
    vec2 tx = vec2(dot(ux, e1), dot(ux, e2)), ty = vec2(dot(uy, e1), dot(uy, e2));
    H = (mat2(1.0) - outerProduct(tx, tx)) / rx + (mat2(1.0) - outerProduct(ty, ty)) / ry;
    return true;
}

bool grating_plane_seed(uint tri, vec3 x, vec3 y, float lambda, int order, out vec3 p) {
    uvec4 tv = triangle_vertices[tri];
    vec3 p0 = vertex_positions[tv.x].xyz;
    vec3 n = normalize(cross(vertex_positions[tv.y].xyz - p0, vertex_positions[tv.z].xyz - p0));
    vec3 e1, e2;
    make_frame(n, e1, e2);
    p = plane_reflection_point(tri, x, y);
    vec2 g;
    mat2 H;
    if (!grating_seed_residual(tri, x, y, lambda, order, p, e1, e2, g, H)) return false;
    for (int it = 0; it < GRATING_SEED_ITERATIONS; ++it) {
        float err = length(g);
        if (err < 1e-6) return true;
        if (!(abs(determinant(H)) > 0.0)) return false;
        // G(p + δ) ≈ G − H δ: δ = H⁻¹ G, halved until |G| shrinks.
        vec2 delta = inverse(H) * g;
        bool moved = false;
        for (int h = 0; h < 6 && !moved; ++h) {
            vec3 pn = p + delta.x * e1 + delta.y * e2;
            vec2 gn;
            mat2 Hn;
            if (grating_seed_residual(tri, x, y, lambda, order, pn, e1, e2, gn, Hn) && length(gn) < err) {
                p = pn;
                g = gn;
                H = Hn;
                moved = true;
            }
            delta *= 0.5;
        }
        if (!moved) return err < 1e-4;
    }
    return length(g) < 1e-4;
}

// Miss of the chain's reflected ray at y (common/math.glsl ray_miss).
bool mirror_miss(MirrorChain c, vec3 y, vec3 d_ref, vec3 a1, vec3 a2, out vec2 miss) {
    return ray_miss(c.s.position, c.d, y, d_ref, a1, a2, miss);
}

// Solves the chain from anchor x (ray origin o, geometric normal ng_x) to y on group g in order
// `order` at λ (nm), from the seed direction w0. On success returns the chain and |det J| (m²
// per sr).
bool solve_mirror_chain(vec3 x, vec3 ng_x, vec3 w0, int g, vec3 y, float lambda, int order, out MirrorChain c,
                        out float det_j) {
    float eps = GLOBALS.ray_epsilon;
    det_j = 0.0;
    vec3 w = w0;
    if (!mirror_trace(offset_origin(x, ng_x, w, eps), w, g, lambda, order, c)) return false;
    for (int it = 0; it <= MIRROR_MAX_ITERATIONS; ++it) {
        vec3 e1, e2, a1, a2;
        make_frame(w, e1, e2);
        make_frame(c.d, a1, a2);
        vec2 m0, mx, my;
        if (!mirror_miss(c, y, c.d, a1, a2, m0)) return false;
        // Forward differences along the frame's axes, on the hit triangle's plane, in the same
        // miss plane.
        MirrorChain cx, cy;
        vec3 o = offset_origin(x, ng_x, w, eps);
        if (!mirror_on_plane(c.s.triangle, o, normalize(w + MIRROR_FD_STEP * e1), lambda, order, cx) ||
            !mirror_on_plane(c.s.triangle, o, normalize(w + MIRROR_FD_STEP * e2), lambda, order, cy))
            return false;
        if (!mirror_miss(cx, y, c.d, a1, a2, mx) || !mirror_miss(cy, y, c.d, a1, a2, my)) return false;
        mat2 J = mat2((mx - m0) / MIRROR_FD_STEP, (my - m0) / MIRROR_FD_STEP);
        det_j = abs(determinant(J));
        float err = length(m0);
        if (err <= MIRROR_TOLERANCE * distance(y, c.s.position)) return det_j > 0.0;
        if (it == MIRROR_MAX_ITERATIONS || !(det_j > 0.0)) return false;
        vec2 du = -(inverse(J) * m0);
        // At most a quarter turn per step, then halvings until the chain stays on the group
        // and its miss (in the current plane) shrinks.
        float l = length(du);
        if (l > 0.5) du *= 0.5 / l;
        bool moved = false;
        for (int h = 0; h <= MIRROR_MAX_HALVINGS && !moved; ++h) {
            vec3 wn = normalize(w + du.x * e1 + du.y * e2);
            MirrorChain cn;
            vec2 mn;
            if (mirror_trace(offset_origin(x, ng_x, wn, eps), wn, g, lambda, order, cn) && mirror_miss(cn, y, c.d, a1, a2, mn) &&
                length(mn) < err) {
                w = wn;
                c = cn;
                moved = true;
            }
            du *= 0.5;
        }
        if (!moved) return false;
    }
    return false;
}
#endif
