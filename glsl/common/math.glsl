// Constants, orthonormal frames and direction sampling.
#ifndef GLINT_MATH_GLSL
#define GLINT_MATH_GLSL

#define PI 3.14159265358979323846
#define INV_PI 0.31830988618379067154
#define TWO_PI 6.28318530717958647692
#define INV_FOUR_PI 0.07957747154594766788

// Orthonormal basis with n as z (Duff et al. 2017, "Building an orthonormal basis, revisited").
void make_frame(vec3 n, out vec3 t, out vec3 b) {
    float s = n.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (s + n.z);
    float c = n.x * n.y * a;
    t = vec3(1.0 + s * n.x * n.x * a, s * c, -s * n.x);
    b = vec3(c, s + n.y * n.y * a, -n.y);
}

vec3 to_world(vec3 local, vec3 n) {
    vec3 t, b;
    make_frame(n, t, b);
    return local.x * t + local.y * b + local.z * n;
}

// Cosine-weighted hemisphere about +z (Malley's method, concentric disk).
vec3 sample_cosine_hemisphere(vec2 u) {
    vec2 d = 2.0 * u - 1.0;
    vec2 p;
    if (d.x == 0.0 && d.y == 0.0) {
        p = vec2(0.0);
    } else if (abs(d.x) > abs(d.y)) {
        float r = d.x, phi = (PI / 4.0) * (d.y / d.x);
        p = r * vec2(cos(phi), sin(phi));
    } else {
        float r = d.y, phi = (PI / 2.0) - (PI / 4.0) * (d.x / d.y);
        p = r * vec2(cos(phi), sin(phi));
    }
    float z = sqrt(max(0.0, 1.0 - dot(p, p)));
    return vec3(p, z);
}

vec3 sample_uniform_sphere(vec2 u) {
    float z = 1.0 - 2.0 * u.x;
    float r = sqrt(max(0.0, 1.0 - z * z));
    float phi = TWO_PI * u.y;
    return vec3(r * cos(phi), r * sin(phi), z);
}

// Uniform direction inside the cone of half angle acos(cos_max) about +z.
vec3 sample_uniform_cone(vec2 u, float cos_max) {
    float z = 1.0 - u.x * (1.0 - cos_max);
    float r = sqrt(max(0.0, 1.0 - z * z));
    float phi = TWO_PI * u.y;
    return vec3(r * cos(phi), r * sin(phi), z);
}

vec2 sample_uniform_disk(vec2 u) {
    float r = sqrt(u.x);
    float phi = TWO_PI * u.y;
    return r * vec2(cos(phi), sin(phi));
}

// Power heuristic with β = 2 (Veach 1997, §9.2).
float power_heuristic(float pdf_a, float pdf_b) {
    float a = pdf_a * pdf_a, b = pdf_b * pdf_b;
    return a + b > 0.0 ? a / (a + b) : 0.0;
}

// cross(a, b) of a and b scaled to unit max-norm, and in `scale` the factor |a|∞ |b|∞ that
// restores its length. The plain product's squared length leaves f32's range for triangle
// edges beyond ~4e9 m (overflow) or below ~1e-10 m (underflow), where normalize() fails.
vec3 scaled_cross(vec3 a, vec3 b, out float scale) {
    float sa = max(abs(a.x), max(abs(a.y), abs(a.z)));
    float sb = max(abs(b.x), max(abs(b.y), abs(b.z)));
    scale = sa * sb;
    return (sa > 0.0 && sb > 0.0) ? cross(a / sa, b / sb) : vec3(0.0);
}

// Unit normal of the triangle p0 p1 p2 (winding: front face), or 0 if it is degenerate.
vec3 triangle_normal(vec3 p0, vec3 p1, vec3 p2) {
    float scale;
    vec3 c = scaled_cross(p1 - p0, p2 - p0, scale);
    float len = length(c);
    return len > 0.0 ? c / len : vec3(0.0);
}

// Area of the triangle p0 p1 p2.
float triangle_area_of(vec3 p0, vec3 p1, vec3 p2) {
    float scale;
    vec3 c = scaled_cross(p1 - p0, p2 - p0, scale);
    return 0.5 * scale * length(c);
}

// Offsets a ray origin along the geometric normal, to the side of direction d: by at least
// eps (scene-relative, Globals::ray_epsilon) and 16 float ulps of the coordinates.
vec3 offset_origin(vec3 p, vec3 ng, vec3 d, float eps) {
    float s = dot(ng, d) >= 0.0 ? 1.0 : -1.0;
    float m = max(abs(p.x), max(abs(p.y), abs(p.z)));
    return p + ng * (s * max(eps, 1e-6 * m));
}
// |z| of the unit direction refracted from a medium where it has |z| = cos_from into one of
// relative index n (tangential part divided by n, Snell): √(n² − 1 + cos_from²)/n, which keeps
// full f32 precision near grazing where 1 − |xy/n|² rounds to 0 (n = 1 returns cos_from). 0
// past the critical angle.
float refracted_cos(float cos_from, float n) {
    return sqrt(max(0.0, (n - 1.0) * (n + 1.0) + cos_from * cos_from)) / n;
}
// Miss of the ray o + t d (t > 0) at target x, in the plane through x ⊥ d_ref with in-plane axes
// a1, a2: the specular chains' Newton constraint (lights/specular_chain.glsl,
// lights/mirror_chain.glsl), with d_ref fixed during one step. False if the ray does not reach
// that plane ahead of o.
bool ray_miss(vec3 o, vec3 d, vec3 x, vec3 d_ref, vec3 a1, vec3 a2, out vec2 miss) {
    miss = vec2(0.0);
    float den = dot(d, d_ref);
    if (den <= 1e-4) return false;
    float t = dot(x - o, d_ref) / den;
    if (t <= 0.0) return false;
    vec3 y = o + t * d - x;
    miss = vec2(dot(y, a1), dot(y, a2));
    return true;
}
#endif
