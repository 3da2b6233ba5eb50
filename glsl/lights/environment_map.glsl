// Equirectangular environment map: nearest-texel lookup, sampling proportional to luminance,
// and the solid-angle pdf. The GPU twin of src/scene/environment_map.rs, which builds the two
// buffers and documents them:
//   env_texels[y * width + x] = (R, G, B, luminance), linear sRGB, top row (theta = 0) first;
//   env_cdf = marginal row CDF [0..=height], then per row y the conditional CDF at
//             height + 1 + y * (width + 1) + [0..=width].
// Mapping (scene::model::EnvironmentMap): dir = (sin t cos p, cos t, sin t sin p), t in [0, pi]
// from +Y, p in [0, 2 pi); u = p / 2 pi, v = t / pi; texel (floor(u W), floor(v H)).
// Inside a texel directions are uniform in (p, cos t), so the pdf is P(texel) / Omega(texel),
// finite everywhere including the poles. A zero-luminance map's tables sample the uniform
// sphere (built that way on the host); width or height 0 also falls back to the uniform sphere.
#ifndef GLINT_ENVIRONMENT_MAP_GLSL
#define GLINT_ENVIRONMENT_MAP_GLSL
#include "common/math.glsl"

// Texel (x, y) containing direction `dir` (any length > 0).
uvec2 env_map_texel(vec3 dir, uint width, uint height) {
    // theta = atan2(|dir.xz|, dir.y) (more accurate than acos near the row boundaries and the
    // poles); both atan arguments 0 only for the zero vector, which maps to texel (0, 0).
    float rho = length(dir.xz);
    bool pole = dir.x == 0.0 && dir.z == 0.0;
    float theta = pole ? (dir.y < 0.0 ? PI : 0.0) : atan(rho, dir.y);
    float phi = pole ? 0.0 : atan(dir.z, dir.x);
    if (phi < 0.0) phi += TWO_PI;
    float u = phi / TWO_PI;
    float v = theta / PI;
    uint x = min(uint(u * float(width)), width - 1u);
    uint y = min(uint(v * float(height)), height - 1u);
    return uvec2(x, y);
}

// Solid angle of one texel of row y: (2 pi / W) (cos t_y - cos t_{y+1}) in product form.
float env_map_texel_solid_angle(uint y, uint width, uint height) {
    float h = float(height);
    return (TWO_PI / float(width)) * 2.0 * sin(PI * (float(y) + 0.5) / h) * sin(PI / (2.0 * h));
}

// Probability of texel (x, y): differences of the stored CDFs.
float env_map_texel_probability(uint x, uint y, uint width, uint height) {
    uint row = height + 1u + y * (width + 1u);
    return (env_cdf[y + 1u] - env_cdf[y]) * (env_cdf[row + x + 1u] - env_cdf[row + x]);
}

vec3 env_map_rgb(vec3 dir, uint width, uint height) {
    if (width == 0u || height == 0u) return vec3(0.0);
    uvec2 t = env_map_texel(dir, width, height);
    return env_texels[t.y * width + t.x].xyz;
}

float env_map_pdf(vec3 dir, uint width, uint height) {
    if (width == 0u || height == 0u) return INV_FOUR_PI;
    uvec2 t = env_map_texel(dir, width, height);
    return env_map_texel_probability(t.x, t.y, width, height) / env_map_texel_solid_angle(t.y, width, height);
}

// Largest i in [lo, hi - 1] with env_cdf[i] <= u (env_cdf[lo] <= u assumed).
uint env_map_search(uint lo, uint hi, float u) {
    while (lo + 1u < hi) {
        uint mid = (lo + hi) >> 1u;
        if (env_cdf[mid] <= u) lo = mid; else hi = mid;
    }
    return lo;
}

#define ENV_ONE_MINUS_EPSILON 0.99999994

// A direction distributed proportionally to luminance (times solid angle) from u in [0, 1)^2;
// pdf_solid_angle = env_map_pdf of the returned direction.
vec3 env_map_sample(vec2 u, uint width, uint height, out float pdf_solid_angle) {
    if (width == 0u || height == 0u) {
        pdf_solid_angle = INV_FOUR_PI;
        return sample_uniform_sphere(u);
    }
    float u0 = clamp(u.x, 0.0, ENV_ONE_MINUS_EPSILON);
    float u1 = clamp(u.y, 0.0, ENV_ONE_MINUS_EPSILON);
    uint y = env_map_search(0u, height, u0);
    float c0 = env_cdf[y], c1 = env_cdf[y + 1u];
    float fy = clamp((u0 - c0) / (c1 - c0), 0.0, ENV_ONE_MINUS_EPSILON);
    uint row = height + 1u + y * (width + 1u);
    uint x = env_map_search(row, row + width, u1) - row;
    float r0 = env_cdf[row + x], r1 = env_cdf[row + x + 1u];
    float fx = clamp((u1 - r0) / (r1 - r0), 0.0, ENV_ONE_MINUS_EPSILON);
    float h = float(height);
    float phi = TWO_PI * (float(x) + fx) / float(width);
    float theta0 = PI * float(y) / h;
    float dcos = 2.0 * sin(PI * (float(y) + 0.5) / h) * sin(PI / (2.0 * h));
    float cos_theta = clamp(cos(theta0) - fy * dcos, -1.0, 1.0);
    float sin_theta = sqrt(max(0.0, (1.0 - cos_theta) * (1.0 + cos_theta)));
    vec3 dir = vec3(sin_theta * cos(phi), cos_theta, sin_theta * sin(phi));
    pdf_solid_angle = env_map_pdf(dir, width, height);
    return dir;
}
#endif
