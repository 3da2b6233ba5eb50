// Material dispatch (PHYSICS.md §6): the one switch over GpuMaterial::kind. World-space
// entry points build the local shading frame (z = shading normal) and call the BSDF files,
// which work in local coordinates. Directions point away from the surface (§1.3).
//
// Two roles: the sample stage needs scalar values f₀₀, pdfs and sampling at λ₀; the solve
// stage needs the Mueller matrix of the recorded lobe at each wavelength (§5.4).
#ifndef GLINT_BSDF_GLSL
#define GLINT_BSDF_GLSL
// GLINT_LAMBERTIAN_ONLY (a kernel variant, chosen by the host when every material of the
// scene is Lambertian) compiles only the Lambertian branches: "model no more than a scene
// needs". The general kernels give the same pixels (tests/specialization.rs).
#include "polar/fresnel.glsl"
#include "bsdf/lambertian.glsl"
#ifndef GLINT_LAMBERTIAN_ONLY
#include "bsdf/smooth_dielectric.glsl"
#include "bsdf/smooth_conductor.glsl"
#include "bsdf/harvey_shack.glsl"
#endif

// Recorded lobe ids (vertex flags, bits 0..7) and the delta flag (bit 8).
#define LOBE_REFLECTION 0u
#define LOBE_TRANSMISSION 1u
#define LOBE_DELTA_BIT 256u

// Dielectrics distinguish the two faces; every other material is two-sided (PHYSICS.md §6.8 [A]).
bool material_is_two_sided(uint material) {
#ifdef GLINT_LAMBERTIAN_ONLY
    return true;
#endif
    uint kind = materials[material].kind;
    return kind != MATERIAL_SMOOTH_DIELECTRIC && kind != MATERIAL_ROUGH_DIELECTRIC;
}

// Only delta lobes: NEE cannot connect through it.
bool material_is_delta_only(uint material) {
#ifdef GLINT_LAMBERTIAN_ONLY
    return false;
#endif
    uint kind = materials[material].kind;
    return kind == MATERIAL_SMOOTH_DIELECTRIC || kind == MATERIAL_SMOOTH_CONDUCTOR;
}

// Complex IOR of the interior relative to the exterior at λ.
vec2 material_eta(GpuMaterial m, float lambda) {
    return vec2(spectrum_eval(m.ior_n_spectrum, lambda), spectrum_eval(m.ior_k_spectrum, lambda));
}

struct LocalFrame { vec3 t; vec3 b; vec3 n; };
LocalFrame local_frame(vec3 ns) {
    LocalFrame f;
    f.n = ns;
    make_frame(ns, f.t, f.b);
    return f;
}
vec3 to_local(LocalFrame f, vec3 v) { return vec3(dot(v, f.t), dot(v, f.b), dot(v, f.n)); }
vec3 from_local(LocalFrame f, vec3 v) { return v.x * f.t + v.y * f.b + v.z * f.n; }

// A reflection lobe needs ω_i, ω_o on the same side of the geometric normal, transmission on
// opposite sides (§6.8).
bool geometric_side_ok(vec3 ng, vec3 wo, vec3 wi, uint lobe) {
    float s = dot(ng, wo) * dot(ng, wi);
    return lobe == LOBE_TRANSMISSION ? s < 0.0 : s > 0.0;
}

// Scalar f₀₀ of the non-delta part at λ (sr⁻¹, no cosine).
float bsdf_eval(uint material, float lambda, vec3 ns, vec3 ng, vec3 wo, vec3 wi) {
    GpuMaterial m = materials[material];
    if (m.kind == MATERIAL_LAMBERTIAN) {
        return lambertian_eval(spectrum_eval(m.albedo_spectrum, lambda), ns, ng, wo, wi);
    }
#ifndef GLINT_LAMBERTIAN_ONLY
    if (m.kind == MATERIAL_ROUGH_CONDUCTOR || m.kind == MATERIAL_ROUGH_DIELECTRIC) {
        uint lobe = dot(ng, wo) * dot(ng, wi) > 0.0 ? LOBE_REFLECTION : LOBE_TRANSMISSION;
        if (m.kind == MATERIAL_ROUGH_CONDUCTOR && lobe == LOBE_TRANSMISSION) return 0.0;
        if (!geometric_side_ok(ng, wo, wi, lobe)) return 0.0;
        LocalFrame f = local_frame(ns);
        return hs_scatter_eval(m, lambda, material_eta(m, lambda), to_local(f, wo), to_local(f, wi));
    }
#endif
    return 0.0;
}

// Solid-angle pdf of sampling ω_i (non-delta part, including lobe-selection probabilities).
float bsdf_pdf(uint material, float lambda, vec3 ns, vec3 ng, vec3 wo, vec3 wi) {
    GpuMaterial m = materials[material];
    if (m.kind == MATERIAL_LAMBERTIAN) return lambertian_pdf(ns, ng, wi);
#ifndef GLINT_LAMBERTIAN_ONLY
    if (m.kind == MATERIAL_ROUGH_CONDUCTOR || m.kind == MATERIAL_ROUGH_DIELECTRIC) {
        uint lobe = dot(ng, wo) * dot(ng, wi) > 0.0 ? LOBE_REFLECTION : LOBE_TRANSMISSION;
        if (m.kind == MATERIAL_ROUGH_CONDUCTOR && lobe == LOBE_TRANSMISSION) return 0.0;
        LocalFrame f = local_frame(ns);
        return hs_scatter_pdf(m, lambda, material_eta(m, lambda), to_local(f, wo), to_local(f, wi));
    }
#endif
    return 0.0;
}

struct BsdfSample {
    vec3 wi;
    float pdf;     // solid-angle pdf, or the discrete pmf of a delta lobe
    uint lobe;     // LOBE_* | LOBE_DELTA_BIT
    float weight;  // f₀₀ |cos θ_i| / pdf (or M₀₀ / pmf): the scalar throughput for RR
};

// Backward sampling of ω_i for known ω_o at λ (the sample stage, §4).
bool bsdf_sample(uint material, float lambda, vec3 ns, vec3 ng, vec3 wo, vec3 u, out BsdfSample s) {
    GpuMaterial m = materials[material];
    s.wi = vec3(0.0, 0.0, 1.0);
    s.pdf = 0.0;
    s.lobe = LOBE_REFLECTION;
    s.weight = 0.0;
    LocalFrame f = local_frame(ns);
    vec3 wo_l = to_local(f, wo);
    if (m.kind == MATERIAL_LAMBERTIAN) {
        s.wi = lambertian_sample(ns, u.xy);
        s.pdf = lambertian_pdf(ns, ng, s.wi);
        float fv = lambertian_eval(spectrum_eval(m.albedo_spectrum, lambda), ns, ng, wo, s.wi);
        if (s.pdf <= 0.0 || fv <= 0.0) return false;
        s.weight = fv * abs(dot(ns, s.wi)) / s.pdf;
        return true;
    }
#ifdef GLINT_LAMBERTIAN_ONLY
    return false;
#else
    vec2 eta = material_eta(m, lambda);
    vec3 wi_l;
    mat4 M;
    if (m.kind == MATERIAL_SMOOTH_DIELECTRIC) {
        uint lobe;
        float pmf;
        if (!smooth_dielectric_sample(wo_l, eta.x, u.x, wi_l, pmf, lobe)) return false;
        M = smooth_dielectric_mueller(wo_l, wi_l, eta.x, lobe);
        s.lobe = lobe | LOBE_DELTA_BIT;
        s.pdf = pmf;
        s.weight = M[0][0] / pmf;
    } else if (m.kind == MATERIAL_SMOOTH_CONDUCTOR) {
        wi_l = smooth_conductor_direction(wo_l);
        M = smooth_conductor_mueller(wo_l, eta);
        s.lobe = LOBE_REFLECTION | LOBE_DELTA_BIT;
        s.pdf = 1.0;
        s.weight = M[0][0];
    } else {
        bool specular;
        uint lobe;
        float pdf;
        if (!hs_sample(m, lambda, eta, wo_l, u, wi_l, pdf, specular, lobe)) return false;
        if (m.kind == MATERIAL_ROUGH_CONDUCTOR && lobe == LOBE_TRANSMISSION) return false;
        s.pdf = pdf;
        if (specular) {
            s.lobe = lobe | LOBE_DELTA_BIT;
            s.weight = hs_specular_mueller(m, lambda, eta, wo_l, wi_l, lobe)[0][0] / pdf;
        } else {
            s.lobe = lobe;
            s.weight = hs_scatter_eval(m, lambda, eta, wo_l, wi_l) * abs(wi_l.z) / pdf;
        }
    }
    s.wi = from_local(f, wi_l);
    if (!(s.pdf > 0.0) || !geometric_side_ok(ng, wo, s.wi, s.lobe & 255u)) return false;
    return s.weight > 0.0 && !isinf(s.weight) && !isnan(s.weight);
#endif
}

// The recorded lobe at λ for light arriving along −ω_i and leaving along ω_o, as scale × one
// Fresnel matrix in the interaction frames of §1.4 (the caller rotates the Stokes vector). A
// non-delta lobe is f (sr⁻¹); the caller multiplies by |cos θ_i| (§5.4). Zero if not allowed.
FresnelLobe bsdf_lobe(uint material, float lambda, vec3 ns, vec3 ng, vec3 wo, vec3 wi, uint lobe_bits) {
    GpuMaterial m = materials[material];
    uint lobe = lobe_bits & 255u;
    bool delta = (lobe_bits & LOBE_DELTA_BIT) != 0u;
    if (!geometric_side_ok(ng, wo, wi, lobe)) return fresnel_lobe_zero();
    if (m.kind == MATERIAL_LAMBERTIAN) {
        // Depolarizer: only M₀₀ (§6.3).
        float f = lambertian_eval(spectrum_eval(m.albedo_spectrum, lambda), ns, ng, wo, wi);
        return fresnel_lobe(FRESNEL_LOBE_DEPOLARIZE, f, 1.0, 1.0, vec2(1.0, 0.0));
    }
#ifdef GLINT_LAMBERTIAN_ONLY
    return fresnel_lobe_zero();
#else
    LocalFrame f = local_frame(ns);
    vec3 wo_l = to_local(f, wo), wi_l = to_local(f, wi);
    vec2 eta = material_eta(m, lambda);
    if (m.kind == MATERIAL_SMOOTH_DIELECTRIC) return smooth_dielectric_lobe(wo_l, wi_l, eta.x, lobe);
    if (m.kind == MATERIAL_SMOOTH_CONDUCTOR) return smooth_conductor_lobe(wo_l, eta);
    if (m.kind == MATERIAL_ROUGH_CONDUCTOR && lobe == LOBE_TRANSMISSION) return fresnel_lobe_zero();
    if (delta) return hs_specular_lobe(m, lambda, eta, wo_l, wi_l, lobe);
    return hs_scatter_lobe(m, lambda, eta, wo_l, wi_l);
#endif
}

mat4 bsdf_mueller(uint material, float lambda, vec3 ns, vec3 ng, vec3 wo, vec3 wi, uint lobe_bits) {
    return fresnel_lobe_mueller(bsdf_lobe(material, lambda, ns, ng, wo, wi, lobe_bits));
}
#endif
