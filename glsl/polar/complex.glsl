// Complex arithmetic on vec2 = (real, imaginary). Used by the Fresnel code (docs/PHYSICS.md §1.2,
// §3.1), where η̃ = n + iκ and amplitudes are complex.
#ifndef GLINT_POLAR_COMPLEX_GLSL
#define GLINT_POLAR_COMPLEX_GLSL

vec2 c_real(float x) { return vec2(x, 0.0); }

vec2 c_mul(vec2 a, vec2 b) { return vec2(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x); }

vec2 c_conj(vec2 a) { return vec2(a.x, -a.y); }

// |a|².
float c_abs2(vec2 a) { return dot(a, a); }

// |a|, pre-scaled so that tiny or huge components do not underflow/overflow when squared.
float c_abs(vec2 a) {
    float m = max(abs(a.x), abs(a.y));
    return m > 0.0 ? m * length(a / m) : 0.0;
}

// a / b; returns 0 when b = 0 (never NaN/Inf for finite inputs; callers guard the limits).
// The divisor is pre-scaled by its largest component so that |b|² does not overflow or
// underflow in f32.
vec2 c_div(vec2 a, vec2 b) {
    float m = max(abs(b.x), abs(b.y));
    if (!(m > 0.0)) return vec2(0.0);
    vec2 bs = b / m;
    return c_mul(a, c_conj(bs)) / (dot(bs, bs) * m);
}

// Principal square root: Re ≥ 0, branch cut on the negative real axis, where the result is
// +i√|z| (an imaginary part of −0.0 is treated as +0). Uses the cancellation-free form:
// t = √((|z| + |Re z|)/2), then the other component is Im z / (2t).
vec2 c_sqrt(vec2 z) {
    float r = c_abs(z);
    if (!(r > 0.0)) return vec2(0.0);
    float t = sqrt(0.5 * (r + abs(z.x)));
    float u = 0.5 * z.y / t;
    if (z.x >= 0.0) return vec2(t, u);
    return vec2(abs(u), z.y < 0.0 ? -t : t);
}

// e^{iφ} = (cos φ, sin φ).
vec2 c_exp_i(float phi) { return vec2(cos(phi), sin(phi)); }

// arg z in (−π, π]; 0 for z = 0 (GLSL atan(0, 0) is undefined).
float c_arg(vec2 z) { return (z.x == 0.0 && z.y == 0.0) ? 0.0 : atan(z.y, z.x); }
#endif
