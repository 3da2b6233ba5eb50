// Surface attributes at a hit: position from barycentrics, geometric and shading
// normals, material. Triangle winding gives the front face (docs/PHYSICS.md §6.8).
#ifndef GLINT_SURFACE_GLSL
#define GLINT_SURFACE_GLSL

struct Surface {
    vec3 position;
    vec3 ng;       // geometric normal of the triangle's front face
    vec3 ns;       // shading normal on the same side as ng
    uint material;
    uint triangle;
    vec2 uv;       // texture coordinates (model::UvTexture)
};

Surface surface_at(uint tri, vec2 bary) {
    uvec4 tv = triangle_vertices[tri];
    vec3 p0 = vertex_positions[tv.x].xyz, p1 = vertex_positions[tv.y].xyz, p2 = vertex_positions[tv.z].xyz;
    float b0 = 1.0 - bary.x - bary.y;
    Surface s;
    s.position = b0 * p0 + bary.x * p1 + bary.y * p2;
    vec3 n = triangle_normal(p0, p1, p2);
    s.ng = n != vec3(0.0) ? n : vec3(0.0, 0.0, 1.0);
    vec4 n0 = vertex_normals[tv.x], n1 = vertex_normals[tv.y], n2 = vertex_normals[tv.z];
    vec3 ns = b0 * n0.xyz + bary.x * n1.xyz + bary.y * n2.xyz;
    float nl = length(ns);
    s.ns = nl > 1e-8 ? ns / nl : s.ng;
    s.uv = b0 * vec2(vertex_positions[tv.x].w, n0.w) + bary.x * vec2(vertex_positions[tv.y].w, n1.w) +
           bary.y * vec2(vertex_positions[tv.z].w, n2.w);
    if (dot(s.ns, s.ng) < 0.0) s.ns = -s.ns;
    s.material = tv.w;
    s.triangle = tri;
    return s;
}

// Area of triangle `tri`.
// Barycentrics (weights of vertices 1 and 2, surface_at's convention) of a point on the
// triangle's plane; outside the triangle they extend linearly.
vec2 triangle_barycentric(uint tri, vec3 p) {
    uvec4 tv = triangle_vertices[tri];
    vec3 p0 = vertex_positions[tv.x].xyz;
    vec3 a = vertex_positions[tv.y].xyz - p0, b = vertex_positions[tv.z].xyz - p0, q = p - p0;
    float aa = dot(a, a), ab = dot(a, b), bb = dot(b, b), qa = dot(q, a), qb = dot(q, b);
    float den = aa * bb - ab * ab;
    return vec2(bb * qa - ab * qb, aa * qb - ab * qa) / den;
}

float triangle_area(uint tri) {
    uvec4 tv = triangle_vertices[tri];
    vec3 p0 = vertex_positions[tv.x].xyz, p1 = vertex_positions[tv.y].xyz, p2 = vertex_positions[tv.z].xyz;
    return triangle_area_of(p0, p1, p2);
}
#endif
