// Lambertian reflector (docs/PHYSICS.md §6.3): f = ρ(λ)/π on the side of ω_o, cosine sampling.
// Two-sided: the caller passes normals already flipped to the side of ω_o.
#ifndef GLINT_LAMBERTIAN_GLSL
#define GLINT_LAMBERTIAN_GLSL

// f(ω_o, ω_i) without the cosine; zero unless both lie above the geometric and shading surface.
float lambertian_eval(float albedo, vec3 ns, vec3 ng, vec3 wo, vec3 wi) {
    if (dot(ng, wi) <= 0.0 || dot(ns, wi) <= 0.0 || dot(ng, wo) <= 0.0) return 0.0;
    return albedo * INV_PI;
}

float lambertian_pdf(vec3 ns, vec3 ng, vec3 wi) {
    if (dot(ng, wi) <= 0.0) return 0.0;
    return max(dot(ns, wi), 0.0) * INV_PI;
}

vec3 lambertian_sample(vec3 ns, vec2 u) {
    return to_world(sample_cosine_hemisphere(u), ns);
}
#endif
