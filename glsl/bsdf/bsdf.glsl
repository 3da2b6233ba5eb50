// Material dispatch (docs/PHYSICS.md §6): the one switch over GpuMaterial::kind. World-space
// entry points build the local shading frame (z = shading normal) and call the BSDF files,
// which work in local coordinates. Directions point away from the surface (§1.3).
//
// Two roles: the sample stage needs scalar values f₀₀, pdfs and sampling at λ₀; the solve
// stage needs the Mueller matrix of the recorded lobe at each wavelength (§5.4).
#ifndef GLINT_BSDF_GLSL
#define GLINT_BSDF_GLSL
//
// "Model no more than a scene needs": every branch on a material kind tests material_is, which
// is false for a kind outside the pipeline's SPEC_MATERIAL_KINDS (a specialization constant,
// src/layout.rs SPEC_*). The driver folds those branches, and the code only they reach, away
// when it creates the pipeline, so a smooth-dielectric scene's kernels carry no grating, film
// or Harvey–Shack code. The general kernels (every kind) give the same pixels
// (tests/it/specialization.rs).
#include "polar/fresnel.glsl"
#include "polar/stokes.glsl"
#include "plt/coherence.glsl"
#include "scene/texture.glsl"
#include "bsdf/lambertian.glsl"
#include "bsdf/smooth_dielectric.glsl"
#include "bsdf/smooth_conductor.glsl"
#include "bsdf/harvey_shack.glsl"
#include "bsdf/microfacet.glsl"
#include "bsdf/thin_film_bsdf.glsl"
#include "bsdf/thin_film_pc.glsl"
#include "bsdf/birefringent.glsl"
#include "bsdf/polarizer.glsl"
#include "bsdf/coated_rough.glsl"
#include "bsdf/plastic.glsl"
#include "bsdf/grating_bsdf.glsl"
#include "bsdf/transmission_grating_bsdf.glsl"

// Whether the pipeline carries material kind `kind`'s code.
bool scene_has_kind(uint kind) { return (SPEC_MATERIAL_KINDS & (1u << kind)) != 0u; }
// m is of kind `kind`, and the pipeline carries that kind.
bool material_is(GpuMaterial m, uint kind) { return scene_has_kind(kind) && m.kind == kind; }
// Every material is a Lambertian depolarizer: scalar S₀ transport (solve.comp).
bool scene_lambertian_only() { return SPEC_MATERIAL_KINDS == (1u << MATERIAL_LAMBERTIAN); }
// m has trait `t` (TRAIT_*, set by its host module, src/scene/materials), and some material of
// the pipeline's scene does (SPEC_TRAITS), so code only that trait needs folds away elsewhere.
bool material_has(GpuMaterial m, uint t) { return (SPEC_TRAITS & t) != 0u && (m.traits & t) != 0u; }

#include "bsdf/lobe.glsl"

// Render mode (layout.rs MODE_*): which form of each BSDF the kernels use.
bool mode_ray_optics() { return GLOBALS.mode == MODE_RAY_OPTICS; }
bool mode_pc_sampling() { return GLOBALS.mode == MODE_PC_SAMPLING; }

// Whether the grating's orders are the widened lobes of bsdf/grating_pc.glsl (pc-sampling) rather
// than deltas.
bool grating_pc_widened(GpuMaterial m) {
    // Reflective (bsdf/grating_pc.glsl) and transmissive (bsdf/transmission_grating_pc.glsl).
    return material_is(m, MATERIAL_GRATING) && mode_pc_sampling();
}

// Dielectrics distinguish the two faces; every other material is two-sided (docs/PHYSICS.md §6.8 [A]).
bool material_is_two_sided(uint material) {
    GpuMaterial m = materials[material];
    if (material_is(m, MATERIAL_THIN_FILM)) return (m.flags & MATERIAL_FILM_OPAQUE) != 0u;
    // A transmissive grating is a dielectric interface (bsdf/transmission_grating.glsl).
    if (material_is(m, MATERIAL_GRATING)) return (m.flags & MATERIAL_GRATING_TRANSMISSIVE) == 0u;
    return !material_is(m, MATERIAL_SMOOTH_DIELECTRIC) && !material_is(m, MATERIAL_ROUGH_DIELECTRIC);
}

// Only delta lobes: NEE cannot connect through it.
bool material_is_delta_only(uint material) {
    GpuMaterial m = materials[material];
    // pc-sampling widens a grating's orders into lobes NEE can reach (bsdf/grating_pc.glsl).
    if (material_is(m, MATERIAL_GRATING)) return !grating_pc_widened(m);
    return material_is(m, MATERIAL_SMOOTH_DIELECTRIC) || material_is(m, MATERIAL_SMOOTH_CONDUCTOR) ||
           material_is(m, MATERIAL_THIN_FILM) || material_is(m, MATERIAL_BIREFRINGENT) ||
           material_is(m, MATERIAL_POLARIZER);
}

// Complex IOR of the interior relative to the exterior at λ.
vec2 material_eta(GpuMaterial m, float lambda) {
    return vec2(spectrum_eval(m.ior_n_spectrum, lambda), spectrum_eval(m.ior_k_spectrum, lambda));
}

// The albedo guide's spectrum (docs/denoising.md): a Lambertian's or a plastic base's albedo, a conductor's (or a
// coated base's) normal-incidence reflectance ((n−1)² + k²)/((n+1)² + k²), 1 for the rest.
float bsdf_guide_albedo(GpuMaterial m, float lambda) {
    if (material_is(m, MATERIAL_LAMBERTIAN) || material_is(m, MATERIAL_PLASTIC)) return material_albedo(m, lambda);
    if (material_is(m, MATERIAL_SMOOTH_CONDUCTOR) || material_is(m, MATERIAL_ROUGH_CONDUCTOR) ||
        material_is(m, MATERIAL_COATED_ROUGH)) {
        vec2 e = material_eta(m, lambda);
        return ((e.x - 1.0) * (e.x - 1.0) + e.y * e.y) / ((e.x + 1.0) * (e.x + 1.0) + e.y * e.y);
    }
    return 1.0;
}

// The albedo guide in XYZ: its spectrum at the AOV wavelengths of λ₀ (spectral/spectrum.glsl).
vec3 bsdf_guide_albedo_xyz(uint material, float lambda0) {
    GpuMaterial m = materials[material];
    vec3 xyz = vec3(0.0);
    for (uint j = 0u; j < AOV_ALBEDO_WAVELENGTHS; ++j) {
        float l = aov_albedo_wavelength(lambda0, j);
        xyz += bsdf_guide_albedo(m, l) * cmf_eval(l);
    }
    return xyz * AOV_ALBEDO_STEP;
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

// The birefringent slab's lobe at p (glsl/bsdf/birefringent.glsl), local directions, e1_l the
// caller's incident s-axis (local; 0: any).
mat4 biref_mueller(GpuMaterial m, float lambda, vec3 p, LocalFrame f, vec3 wo_l, vec3 wi_l, vec3 e1_l, uint lobe) {
    vec3 a = biref_axis(m, p, f.t, f.b, f.n);
    return biref_lobe_mueller(wo_l, wi_l, e1_l, a, material_eta(m, lambda).x, biref_delta_n(m, p),
                              biref_thickness_um(m), lambda, lobe);
}

// A reflection lobe needs ω_i, ω_o on the same side of the geometric normal, transmission on
// opposite sides (§6.8).
bool geometric_side_ok(vec3 ng, vec3 wo, vec3 wi, uint lobe) {
    float s = dot(ng, wo) * dot(ng, wi);
    return lobe == LOBE_TRANSMISSION ? s < 0.0 : s > 0.0;
}

bool material_is_rough(GpuMaterial m) {
    return material_is(m, MATERIAL_ROUGH_CONDUCTOR) || material_is(m, MATERIAL_ROUGH_DIELECTRIC);
}

// pc-sampling's global coherence bound as an isotropic diffusivity (Θ_g = λ²/(C_src Ω_g)).
float pc_bound_diffusivity() { return GLOBALS.c_src * GLOBALS.pc_solid_angle; }
vec3 pc_bound_d() { return vec3(pc_bound_diffusivity(), 0.0, pc_bound_diffusivity()); }
// The widened grating orders' direction-cosine variance under the bound (bsdf/grating_pc.glsl).
float grating_pc_bound_variance() { return grating_pc_variance(pc_bound_diffusivity()); }

// pc-sampling's isotropic sampling covariance of ζ (µm⁻², per axis) at a vertex whose known
// direction lies in the medium of index eta_k: Θ_g⁻¹ = C_src Ω_g / λ_med² bounds Σ_surf from above.
float pc_sampling_sigma(float lambda_nm, float eta_k) {
    float lm = lambda_nm * 1e-3 / eta_k;
    return pc_bound_diffusivity() / (lm * lm);
}

// Whether the recorded lobe's value depends on the bundle's coherence (docs/PHYSICS.md §5.4 step 3):
// the Harvey–Shack scatter lobe (in every mode but ray-optics). Lambertian, smooth and specular
// delta lobes do not; their D transform still matters for later vertices.
bool bsdf_coherence_sensitive(uint material, uint lobe_bits) {
    return material_has(materials[material], TRAIT_COHERENCE_SENSITIVE) && (lobe_bits & LOBE_DELTA_BIT) == 0u &&
           !mode_ray_optics();
}

// Whether the recorded lobe needs the incident bundle's D without being coherence-sensitive in
// the sense above: a single film's delta lobes (partially-coherent film, §6.5 [D]). The solve
// then tracks D on the path, but the vertex does not change the distant-light handling
// (solve.comp distant_integrated): a sun seen in a film stays a disk-sampled light, D = 0 (§5.3).
bool bsdf_needs_d(uint material) {
    return material_has(materials[material], TRAIT_NEEDS_D) && !mode_ray_optics();
}

// Whether the recorded lobe depolarizes and resets the bundle's coherence to an area source at
// the next receiver (docs/PHYSICS.md §5.5): a Lambertian, and a plastic's diffuse lobe.
bool bsdf_resets_coherence(uint material, uint lobe_bits) {
    GpuMaterial m = materials[material];
    return material_is(m, MATERIAL_LAMBERTIAN) || (material_is(m, MATERIAL_PLASTIC) && (lobe_bits & LOBE_DELTA_BIT) == 0u);
}

// A coated rough material without a film is its rough conductor base, bit for bit
// (coated_rough.glsl); callers then take the rough conductor's branches (so a pipeline that
// carries MATERIAL_COATED_ROUGH carries MATERIAL_ROUGH_CONDUCTOR too: render/models.rs).
GpuMaterial coated_or_bare(GpuMaterial m) {
    if (material_is(m, MATERIAL_COATED_ROUGH) && coated_bare(m)) m.kind = MATERIAL_ROUGH_CONDUCTOR;
    return m;
}

// Σ_surf = W Θ⁻¹ Wᵀ (µm⁻², local tangent frame f) of a bundle with diffusivity d_in in the
// incident frame (e1, −ω_i × e1), Θ⁻¹ = D_eff / λ_med² on ω_i's side (local z = wi_z) (§5.5).
vec3 rough_surface_sigma(vec2 eta, float lambda, vec3 wi, float wi_z, vec3 d_in, vec3 e1, LocalFrame f) {
    float lm = lambda * 1e-3 / hs_medium(eta, wi_z);
    return coherence_sigma_surf(coherence_theta_inv(d_in, lm), e1, cross(-wi, e1), f.t, f.b);
}

// Scalar f₀₀ of the non-delta part at λ (sr⁻¹, no cosine), in the mode's form (pc-sampling:
// under the global coherence bound, isotropic in the incident frame).
float bsdf_eval(uint material, float lambda, vec3 p, vec3 ns, vec3 ng, vec3 wo, vec3 wi) {
    GpuMaterial m = materials[material];
    if (material_is(m, MATERIAL_LAMBERTIAN)) {
        return lambertian_eval(material_albedo(m, lambda), ns, ng, wo, wi);
    }
    if (material_is(m, MATERIAL_PLASTIC)) {
        if (!geometric_side_ok(ng, wo, wi, LOBE_REFLECTION)) return 0.0;
        LocalFrame f = local_frame(ns);
        return plastic_diffuse_eval(material_albedo(m, lambda), spectrum_eval(m.ior_n_spectrum, lambda),
                                    m.classical.y, to_local(f, wo), to_local(f, wi));
    }
    m = coated_or_bare(m);
    if (grating_pc_widened(m) && tgrating_transmissive(m)) {
        uint lobe = dot(ng, wo) * dot(ng, wi) > 0.0 ? LOBE_REFLECTION : LOBE_TRANSMISSION;
        if (!geometric_side_ok(ng, wo, wi, lobe)) return 0.0;
        LocalFrame f = local_frame(ns);
        vec3 wo_l = to_local(f, wo), wi_l = to_local(f, wi);
        return tgrating_bsdf_mueller(grating_at(m, p, f.t, f.b), lambda, material_eta(m, lambda).x,
                                     grating_coat_or_air(m, lambda), wo_l, wi_l, lobe, false,
                                     interaction_s_axis(-wi_l, wo_l, vec3(1.0, 0.0, 0.0)), grating_pc_bound_variance())[0][0];
    }
    if (grating_pc_widened(m)) {
        if (!geometric_side_ok(ng, wo, wi, LOBE_REFLECTION)) return 0.0;
        LocalFrame f = local_frame(ns);
        vec3 wo_l = to_local(f, wo), wi_l = to_local(f, wi);
        return grating_pc_mueller(grating_at(m, p, f.t, f.b), lambda, grating_coat_or_air(m, lambda), material_eta(m, lambda),
                                  wo_l, wi_l, interaction_s_axis(-wi_l, wo_l, vec3(1.0, 0.0, 0.0)),
                                  grating_pc_bound_variance())[0][0];
    }
    if (material_is(m, MATERIAL_COATED_ROUGH)) {
        // Film at its packed thickness: this value only gates NEE and sets the drawn direction's
        // Russian-roulette weight (sample_bsdf.comp); the solve evaluates the lobe at the hit,
        // with the position's thickness (bsdf_mueller).
        if (!geometric_side_ok(ng, wo, wi, LOBE_REFLECTION)) return 0.0;
        LocalFrame f = local_frame(ns);
        vec2 eta = material_eta(m, lambda);
        vec3 wo_l = to_local(f, wo), wi_l = to_local(f, wi);
        Coated c = coated_at(m, lambda, 1.0);
        if (mode_ray_optics()) return coated_classical_eval(c, lambda, eta, wo_l, wi_l);
        vec3 sig = vec3(0.0);
        if (mode_pc_sampling()) sig = rough_surface_sigma(eta, lambda, wi, wi_l.z, pc_bound_d(), interaction_s_axis(-wi, wo, f.t), f);
        return coated_scatter_eval(c, lambda, eta, wo_l, wi_l, sig);
    }
    if (material_is_rough(m)) {
        uint lobe = dot(ng, wo) * dot(ng, wi) > 0.0 ? LOBE_REFLECTION : LOBE_TRANSMISSION;
        if (material_is(m, MATERIAL_ROUGH_CONDUCTOR) && lobe == LOBE_TRANSMISSION) return 0.0;
        if (!geometric_side_ok(ng, wo, wi, lobe)) return 0.0;
        LocalFrame f = local_frame(ns);
        vec2 eta = material_eta(m, lambda);
        vec3 wo_l = to_local(f, wo), wi_l = to_local(f, wi);
        if (mode_ray_optics()) return mf_eval(m, m.classical.x, eta, wo_l, wi_l);
        if (mode_pc_sampling()) {
            vec3 sig = rough_surface_sigma(eta, lambda, wi, wi_l.z, pc_bound_d(), interaction_s_axis(-wi, wo, f.t), f);
            return hs_scatter_eval_pc(m, lambda, eta, wo_l, wi_l, sig);
        }
        return hs_scatter_eval(m, lambda, eta, wo_l, wi_l);
    }
    return 0.0;
}

// Solid-angle pdf of sampling ω_i (non-delta part, including lobe-selection probabilities),
// for the mode's sampler.
float bsdf_pdf(uint material, float lambda, vec3 p, vec3 ns, vec3 ng, vec3 wo, vec3 wi) {
    GpuMaterial m = materials[material];
    if (material_is(m, MATERIAL_LAMBERTIAN)) return lambertian_pdf(ns, ng, wi);
    if (material_is(m, MATERIAL_PLASTIC)) {
        if (dot(ng, wi) <= 0.0) return 0.0;
        LocalFrame f = local_frame(ns);
        return plastic_diffuse_pdf(to_local(f, wo), spectrum_eval(m.ior_n_spectrum, lambda), m.classical.z, to_local(f, wi));
    }
    m = coated_or_bare(m);
    if (grating_pc_widened(m) && tgrating_transmissive(m)) {
        uint lobe = dot(ng, wo) * dot(ng, wi) > 0.0 ? LOBE_REFLECTION : LOBE_TRANSMISSION;
        if (!geometric_side_ok(ng, wo, wi, lobe)) return 0.0;
        LocalFrame f = local_frame(ns);
        return tgrating_pc_pdf(grating_at(m, p, f.t, f.b), lambda, material_eta(m, lambda).x,
                               grating_coat_or_air(m, lambda), to_local(f, wo), to_local(f, wi), grating_pc_bound_variance());
    }
    if (grating_pc_widened(m)) {
        if (!geometric_side_ok(ng, wo, wi, LOBE_REFLECTION)) return 0.0;
        LocalFrame f = local_frame(ns);
        return grating_pc_pdf(grating_at(m, p, f.t, f.b), lambda, grating_coat_or_air(m, lambda), to_local(f, wo),
                              to_local(f, wi), grating_pc_bound_variance());
    }
    if (material_is(m, MATERIAL_COATED_ROUGH)) {
        LocalFrame f = local_frame(ns);
        vec2 eta = material_eta(m, lambda);
        vec3 wo_l = to_local(f, wo), wi_l = to_local(f, wi);
        Coated c = coated_at(m, lambda, 1.0);  // the pdf does not depend on the thickness
        if (mode_ray_optics()) return coated_classical_pdf(c, lambda, eta, wo_l, wi_l);
        float sig = mode_pc_sampling() ? pc_sampling_sigma(lambda, 1.0) : -1.0;
        return coated_scatter_pdf(c, lambda, eta, wo_l, wi_l, sig);
    }
    if (material_is_rough(m)) {
        uint lobe = dot(ng, wo) * dot(ng, wi) > 0.0 ? LOBE_REFLECTION : LOBE_TRANSMISSION;
        if (material_is(m, MATERIAL_ROUGH_CONDUCTOR) && lobe == LOBE_TRANSMISSION) return 0.0;
        LocalFrame f = local_frame(ns);
        vec2 eta = material_eta(m, lambda);
        vec3 wo_l = to_local(f, wo), wi_l = to_local(f, wi);
        if (mode_ray_optics()) return mf_pdf(m, m.classical.x, eta, wo_l, wi_l);
        if (mode_pc_sampling()) {
            return hs_scatter_pdf_pc(m, lambda, eta, wo_l, wi_l, pc_sampling_sigma(lambda, hs_medium(eta, wo_l.z)));
        }
        return hs_scatter_pdf(m, lambda, eta, wo_l, wi_l);
    }
    return 0.0;
}

struct BsdfSample {
    vec3 wi;
    float pdf;     // solid-angle pdf (BSDF_PDF_BY_CALLER: bsdf_pdf's), or the pmf of a delta lobe
    uint lobe;     // LOBE_* | LOBE_DELTA_BIT
    float weight;  // delta lobes: M₀₀ / pmf, the scalar throughput for RR; else left to the caller
};

// A non-delta draw whose density is bsdf_pdf's (the pc-sampling grating's order mixture).
#define BSDF_PDF_BY_CALLER -1.0

// Backward sampling of ω_i for known ω_o at λ (the sample stage, §4), from the mode's form of
// the BSDF: coherent (sample-solve, coherent), partially coherent under the global bound
// (pc-sampling), classical microfacet (ray-optics). A non-delta draw returns its direction,
// lobe and pdf only: its weight f₀₀ |cos θ_i| / pdf is the caller's, from bsdf_eval (and from
// bsdf_pdf when pdf = BSDF_PDF_BY_CALLER), so that the stage kernel evaluates every material's
// lobe at one call site, shared with NEE (sample_bsdf.comp): each call site inlines the whole
// material switch, and the kernel's cold lavapipe compile grows faster than its size.
bool bsdf_sample(uint material, float lambda, vec3 p, vec3 ns, vec3 ng, vec3 wo, vec4 u, out BsdfSample s) {
    GpuMaterial m = coated_or_bare(materials[material]);
    s.wi = vec3(0.0, 0.0, 1.0);
    s.pdf = 0.0;
    s.lobe = LOBE_REFLECTION;
    s.weight = 0.0;
    LocalFrame f = local_frame(ns);
    vec3 wo_l = to_local(f, wo);
    if (material_is(m, MATERIAL_LAMBERTIAN)) {
        s.wi = lambertian_sample(ns, u.xy);
        s.pdf = lambertian_pdf(ns, ng, s.wi);
        return s.pdf > 0.0;
    }
    vec2 eta = material_eta(m, lambda);
    vec3 wi_l;
    mat4 M;
    if (material_is(m, MATERIAL_SMOOTH_DIELECTRIC)) {
        uint lobe;
        float pmf;
        if (!smooth_dielectric_sample(wo_l, eta.x, u.x, wi_l, pmf, lobe)) return false;
        M = smooth_dielectric_mueller(wo_l, wi_l, eta.x, lobe);
        s.lobe = lobe | LOBE_DELTA_BIT;
        s.pdf = pmf;
        s.weight = M[0][0] / pmf;
    } else if (material_is(m, MATERIAL_SMOOTH_CONDUCTOR)) {
        wi_l = smooth_conductor_direction(wo_l);
        M = smooth_conductor_mueller(wo_l, eta);
        s.lobe = LOBE_REFLECTION | LOBE_DELTA_BIT;
        s.pdf = 1.0;
        s.weight = M[0][0];
    } else if (material_is(m, MATERIAL_GRATING) && tgrating_transmissive(m) && grating_pc_widened(m)) {
        // pc-sampling: the drawn order's lobe (bsdf/transmission_grating_pc.glsl).
        bool transmit;
        vec3 wi_m;
        ivec2 mn;
        float pmf;
        if (!tgrating_pc_sample(grating_at(m, p, f.t, f.b), lambda, eta.x, grating_coat_or_air(m, lambda), wo_l, u.xy,
                                u.zw, grating_pc_bound_variance(), wi_l, transmit, wi_m, mn, pmf)) return false;
        s.lobe = transmit ? LOBE_TRANSMISSION : LOBE_REFLECTION;
        s.pdf = BSDF_PDF_BY_CALLER;  // the order mixture's density: bsdf_pdf
    } else if (material_is(m, MATERIAL_GRATING) && tgrating_transmissive(m)) {
        // Delta orders in sample-solve and coherent; ray-optics: the smooth dielectric.
        float pmf;
        uint bits;
        Grating gr = grating_at(m, p, f.t, f.b);
        float nc = grating_coat_or_air(m, lambda);
        if (!tgrating_bsdf_sample(gr, lambda, eta.x, nc, wo_l, u.xy, mode_ray_optics(), wi_l, pmf, bits)) return false;
        s.lobe = bits | LOBE_DELTA_BIT;
        s.pdf = pmf;
        // M₀₀ does not depend on the frames' s axis.
        s.weight = tgrating_bsdf_mueller(gr, lambda, eta.x, nc, wo_l, wi_l, bits, mode_ray_optics(),
                                         interaction_s_axis(-wi_l, wo_l, vec3(1.0, 0.0, 0.0)), 0.0)[0][0] /
                   pmf;
    } else if (material_is(m, MATERIAL_GRATING)) {
        float pmf;
        uint bits;
        Grating gr = grating_at(m, p, f.t, f.b);
        if (!grating_bsdf_sample(m, gr, lambda, wo_l, u.x, mode_ray_optics(), wi_l, pmf, bits)) return false;
        if (grating_pc_widened(m)) {
            // pc-sampling: the order's lobe around ω_i,mn (bsdf/grating_pc.glsl).
            float var = grating_pc_bound_variance();
            vec3 wi_m = wi_l;
            if (!grating_pc_perturb(wi_m, u.yz, var, wi_l)) return false;
            s.lobe = LOBE_REFLECTION;
            s.pdf = BSDF_PDF_BY_CALLER;  // the order mixture's density: bsdf_pdf
        } else {
            s.lobe = LOBE_REFLECTION | LOBE_DELTA_BIT | bits;
            s.pdf = pmf;
            // M₀₀ does not depend on the frames' s axis.
            s.weight = grating_bsdf_mueller(m, gr, lambda, eta, wo_l, wi_l, bits,
                                            interaction_s_axis(-wi_l, wo_l, vec3(1.0, 0.0, 0.0)), mode_ray_optics())[0][0] /
                       pmf;
        }
    } else if (material_is(m, MATERIAL_BIREFRINGENT)) {
        uint lobe;
        float pmf;
        if (!biref_sample(wo_l, eta.x, u.x, wi_l, pmf, lobe)) return false;
        s.lobe = lobe | LOBE_DELTA_BIT;
        s.pdf = pmf;
        s.weight = biref_mueller(m, lambda, p, f, wo_l, wi_l, vec3(0.0), lobe)[0][0] / pmf;
    } else if (material_is(m, MATERIAL_POLARIZER)) {
        // Straight through (bsdf/polarizer.glsl).
        wi_l = -wo_l;
        s.lobe = LOBE_TRANSMISSION | LOBE_DELTA_BIT;
        s.pdf = 1.0;
        s.weight = polarizer_unpolarized_transmittance(m);
    } else if (material_is(m, MATERIAL_THIN_FILM)) {
        uint lobe;
        float pmf;
        if (!film_sample(m, lambda, wo_l, u.x, mode_ray_optics(), wi_l, pmf, lobe)) return false;
        s.lobe = lobe | LOBE_DELTA_BIT;
        s.pdf = pmf;
        s.weight = film_mueller_covered(m, lambda, wo_l, wi_l, lobe, mode_ray_optics(), film_thickness_scale(m, m.table_offset, p))[0][0] / pmf;
    } else if (material_is(m, MATERIAL_PLASTIC)) {
        bool spec;
        float pdf;
        if (!plastic_sample(wo_l, eta.x, m.classical.z, u.xyz, wi_l, pdf, spec)) return false;
        s.pdf = pdf;
        s.lobe = LOBE_REFLECTION | (spec ? LOBE_DELTA_BIT : 0u);
        if (spec) s.weight = plastic_fresnel(wo_l.z, eta.x) / pdf;
    } else if (material_is(m, MATERIAL_COATED_ROUGH)) {
        Coated c = coated_at(m, lambda, coated_scale_at(m, p));
        bool spec;
        float pdf;
        if (mode_ray_optics()) {
            if (!coated_classical_sample(c, lambda, eta, wo_l, u.xyz, wi_l, pdf, spec)) return false;
        } else {
            float sig = mode_pc_sampling() ? pc_sampling_sigma(lambda, 1.0) : -1.0;
            if (!coated_sample(c, lambda, eta, wo_l, u, sig, wi_l, pdf, spec)) return false;
        }
        s.pdf = pdf;
        s.lobe = LOBE_REFLECTION | (spec ? LOBE_DELTA_BIT : 0u);
        if (spec) {
            mat4 Ms = mode_ray_optics() ? coated_classical_delta_mueller(c, lambda, wo_l)
                                        : coated_specular_mueller(c, lambda, wo_l);
            s.weight = Ms[0][0] / pdf;
        }
    } else if (material_is_rough(m) && mode_ray_optics()) {
        uint lobe;
        float pdf;
        if (!mf_sample(m, m.classical.x, eta, wo_l, u.xyz, wi_l, pdf, lobe)) return false;
        s.lobe = lobe;
        s.pdf = pdf;
    } else if (material_is_rough(m)) {
        bool specular;
        uint lobe;
        float pdf;
        if (mode_pc_sampling()) {
            float sig = pc_sampling_sigma(lambda, hs_medium(eta, wo_l.z));
            if (!hs_sample_pc(m, lambda, eta, wo_l, u, sig, wi_l, pdf, specular, lobe)) return false;
        } else {
            if (!hs_sample(m, lambda, eta, wo_l, u.xyz, wi_l, pdf, specular, lobe)) return false;
        }
        if (material_is(m, MATERIAL_ROUGH_CONDUCTOR) && lobe == LOBE_TRANSMISSION) return false;
        s.pdf = pdf;
        if (specular) {
            s.lobe = lobe | LOBE_DELTA_BIT;
            s.weight = hs_specular_mueller(m, lambda, eta, wo_l, wi_l, lobe)[0][0] / pdf;
        } else {
            s.lobe = lobe;
        }
    } else {
        return false;
    }
    s.wi = from_local(f, wi_l);
    if (!(s.pdf > 0.0 || s.pdf == BSDF_PDF_BY_CALLER) || !geometric_side_ok(ng, wo, s.wi, s.lobe & 255u)) return false;
    if ((s.lobe & LOBE_DELTA_BIT) == 0u) return true;  // the weight is the caller's
    return s.weight > 0.0 && !isinf(s.weight) && !isnan(s.weight);
}

// The recorded lobe at λ for light arriving along −ω_i and leaving along ω_o, as scale × one
// Fresnel matrix in the interaction frames of §1.4 (the caller rotates the Stokes vector). A
// non-delta lobe is f (sr⁻¹); the caller multiplies by |cos θ_i| (§5.4). Zero if not allowed.
// d_in: the incident bundle's diffusivity D_eff (xx, xy, yy) in the incident interaction frame
// (e1, −ω_i × e1) (plt/coherence.glsl); the partially-coherent lobe uses it (0: coherent).
FresnelLobe bsdf_lobe(uint material, float lambda, vec3 ns, vec3 ng, vec3 wo, vec3 wi, uint lobe_bits,
                      vec3 d_in, vec3 e1) {
    GpuMaterial m = materials[material];
    uint lobe = lobe_bits & 255u;
    bool delta = (lobe_bits & LOBE_DELTA_BIT) != 0u;
    if (!geometric_side_ok(ng, wo, wi, lobe)) return fresnel_lobe_zero();
    if (material_is(m, MATERIAL_LAMBERTIAN)) {
        // Depolarizer: only M₀₀ (§6.3).
        float f = lambertian_eval(material_albedo(m, lambda), ns, ng, wo, wi);
        return fresnel_lobe(FRESNEL_LOBE_DEPOLARIZE, f, 1.0, 1.0, vec2(1.0, 0.0));
    }
    m = coated_or_bare(m);
    LocalFrame f = local_frame(ns);
    vec3 wo_l = to_local(f, wo), wi_l = to_local(f, wi);
    vec2 eta = material_eta(m, lambda);
    if (material_is(m, MATERIAL_SMOOTH_DIELECTRIC)) return smooth_dielectric_lobe(wo_l, wi_l, eta.x, lobe);
    if (material_is(m, MATERIAL_SMOOTH_CONDUCTOR)) return smooth_conductor_lobe(wo_l, eta);
    if (material_is(m, MATERIAL_PLASTIC)) {
        if (lobe != LOBE_REFLECTION) return fresnel_lobe_zero();
        return plastic_lobe(material_albedo(m, lambda), eta.x, m.classical.y, wo_l, wi_l, delta);
    }
    // The rest are the rough kinds (bsdf_mueller handles films, gratings and slabs).
    if (!material_is_rough(m)) return fresnel_lobe_zero();
    if (material_is(m, MATERIAL_ROUGH_CONDUCTOR) && lobe == LOBE_TRANSMISSION) return fresnel_lobe_zero();
    if (mode_ray_optics()) return mf_lobe(m, m.classical.x, eta, wo_l, wi_l);
    if (delta) return hs_specular_lobe(m, lambda, eta, wo_l, wi_l, lobe);
    if (d_in == vec3(0.0)) return hs_scatter_lobe(m, lambda, eta, wo_l, wi_l);
    return hs_scatter_lobe_pc(m, lambda, eta, wo_l, wi_l, rough_surface_sigma(eta, lambda, wi, wi_l.z, d_in, e1, f));
}

// Mueller matrix of the recorded lobe (bsdf_lobe, or a thin film's stack, which is not one
// Fresnel matrix) in the §1.4 frames; d_in, e1 as for bsdf_lobe.
mat4 bsdf_mueller(uint material, float lambda, vec3 p, vec3 ns, vec3 ng, vec3 wo, vec3 wi, uint lobe_bits,
                  vec3 d_in, vec3 e1) {
    GpuMaterial m = materials[material];
    if (material_is(m, MATERIAL_GRATING) && tgrating_transmissive(m)) {
        if (!geometric_side_ok(ng, wo, wi, lobe_bits & 255u)) return mat4(0.0);
        LocalFrame f = local_frame(ns);
        // A non-delta lobe is pc-sampling's widened orders (bsdf/transmission_grating_pc.glsl).
        float var = (lobe_bits & LOBE_DELTA_BIT) == 0u ? grating_pc_bound_variance() : 0.0;
        return tgrating_bsdf_mueller(grating_at(m, p, f.t, f.b), lambda, material_eta(m, lambda).x,
                                     grating_coat_or_air(m, lambda), to_local(f, wo), to_local(f, wi),
                                     lobe_bits & ~LOBE_DELTA_BIT, mode_ray_optics(), to_local(f, e1), var);
    }
    if (material_is(m, MATERIAL_GRATING)) {
        if (!geometric_side_ok(ng, wo, wi, lobe_bits & 255u)) return mat4(0.0);
        LocalFrame f = local_frame(ns);
        Grating gr = grating_at(m, p, f.t, f.b);
        if ((lobe_bits & LOBE_DELTA_BIT) == 0u) {
            // pc-sampling's widened orders (bsdf/grating_pc.glsl).
            return grating_pc_mueller(gr, lambda, grating_coat_or_air(m, lambda), material_eta(m, lambda), to_local(f, wo),
                                      to_local(f, wi), to_local(f, e1), grating_pc_bound_variance());
        }
        return grating_bsdf_mueller(m, gr, lambda, material_eta(m, lambda), to_local(f, wo), to_local(f, wi), lobe_bits,
                                    to_local(f, e1), mode_ray_optics());
    }
    if (material_is(m, MATERIAL_BIREFRINGENT)) {
        if (!geometric_side_ok(ng, wo, wi, lobe_bits & 255u)) return mat4(0.0);
        LocalFrame f = local_frame(ns);
        return biref_mueller(m, lambda, p, f, to_local(f, wo), to_local(f, wi), to_local(f, e1), lobe_bits & 255u);
    }
    if (material_is(m, MATERIAL_POLARIZER)) {
        if (!geometric_side_ok(ng, wo, wi, lobe_bits & 255u)) return mat4(0.0);
        LocalFrame f = local_frame(ns);
        return polarizer_mueller(m, to_local(f, -wi), to_local(f, e1), polarizer_axis(m, f.t, f.b));
    }
    if (material_is(m, MATERIAL_THIN_FILM)) {
        uint lobe = lobe_bits & 255u;
        if (!geometric_side_ok(ng, wo, wi, lobe)) return mat4(0.0);
        LocalFrame f = local_frame(ns);
        // A single film under a bundle of known D (sample-solve; pc-sampling's global bound)
        // takes the partially-coherent form (thin_film_pc.glsl).
        if (d_in != vec3(0.0) && !mode_ray_optics() && film_pc_single(m)) {
            return film_cover(m, film_pc_mueller(m, lambda, to_local(f, wo), to_local(f, wi), lobe,
                                                 film_thickness_scale(m, m.table_offset, p), d_in, to_local(f, e1)),
                              lambda, to_local(f, wo), to_local(f, wi), lobe, false);
        }
        return film_mueller_covered(m, lambda, to_local(f, wo), to_local(f, wi), lobe, mode_ray_optics(),
                                    film_thickness_scale(m, m.table_offset, p));
    }
    if (material_is(m, MATERIAL_COATED_ROUGH) && !coated_bare(m)) {
        if (!geometric_side_ok(ng, wo, wi, LOBE_REFLECTION) || (lobe_bits & 255u) != LOBE_REFLECTION) return mat4(0.0);
        LocalFrame f = local_frame(ns);
        vec3 wo_l = to_local(f, wo), wi_l = to_local(f, wi);
        vec2 eta = material_eta(m, lambda);
        Coated c = coated_at(m, lambda, coated_scale_at(m, p));
        bool delta = (lobe_bits & LOBE_DELTA_BIT) != 0u;
        if (mode_ray_optics()) {
            return delta ? coated_classical_delta_mueller(c, lambda, wo_l)
                         : fresnel_lobe_mueller(coated_classical_lobe(c, lambda, eta, wo_l, wi_l));
        }
        if (delta) return coated_specular_mueller(c, lambda, wo_l);
        vec3 sig = d_in == vec3(0.0) ? vec3(0.0) : rough_surface_sigma(eta, lambda, wi, wi_l.z, d_in, e1, f);
        return fresnel_lobe_mueller(coated_scatter_lobe(c, lambda, eta, wo_l, wi_l, sig));
    }
    return fresnel_lobe_mueller(bsdf_lobe(material, lambda, ns, ng, wo, wi, lobe_bits, d_in, e1));
}

// The sample stage's density of the recorded lobe at λ: the solid-angle pdf of a non-delta
// lobe (bsdf_pdf), or the pmf of a delta lobe (hero-wavelength MIS, docs/PHYSICS.md §2.2).
float bsdf_lobe_density(uint material, float lambda, vec3 p, vec3 ns, vec3 ng, vec3 wo, vec3 wi, uint lobe_bits) {
    if ((lobe_bits & LOBE_DELTA_BIT) == 0u) return bsdf_pdf(material, lambda, p, ns, ng, wo, wi);
    GpuMaterial m = coated_or_bare(materials[material]);
    uint lobe = lobe_bits & 255u;
    LocalFrame f = local_frame(ns);
    vec3 wo_l = to_local(f, wo);
    vec2 eta = material_eta(m, lambda);
    if (material_is(m, MATERIAL_COATED_ROUGH)) {
        Coated c = coated_at(m, lambda, 1.0);
        return mode_ray_optics() ? coated_classical_delta_pmf(c, lambda, wo_l) : 1.0 - coated_xi(c, lambda, wo_l);
    }
    if (material_is(m, MATERIAL_SMOOTH_DIELECTRIC)) return smooth_dielectric_pmf(wo_l, eta.x, lobe);
    if (material_is(m, MATERIAL_SMOOTH_CONDUCTOR) || material_is(m, MATERIAL_POLARIZER)) return 1.0;
    if (material_is(m, MATERIAL_PLASTIC)) return plastic_specular_pmf(wo_l, eta.x, m.classical.z);
    if (material_is(m, MATERIAL_GRATING) && tgrating_transmissive(m)) {
        return tgrating_bsdf_pmf(grating_at(m, p, f.t, f.b), lambda, eta.x, grating_coat_or_air(m, lambda), wo_l,
                                 lobe_bits, mode_ray_optics());
    }
    if (material_is(m, MATERIAL_GRATING)) {
        return grating_bsdf_pmf(m, grating_at(m, p, f.t, f.b), lambda, wo_l, lobe_bits, mode_ray_optics());
    }
    if (material_is(m, MATERIAL_BIREFRINGENT)) {
        float pr = biref_reflection_pmf(abs(wo_l.z), eta.x);
        return lobe == BIREF_LOBE_REFLECTION ? pr : 1.0 - pr;
    }
    if (material_is(m, MATERIAL_THIN_FILM)) {
        float pr = film_reflection_pmf(m, lambda, wo_l, mode_ray_optics());
        return lobe == 0u ? pr : 1.0 - pr;
    }
    if (material_is_rough(m)) return hs_specular_pmf(m, lambda, eta, wo_l, lobe);
    return 0.0;
}

// η_i/η_o = λ_med,o/λ_med,i across the recorded lobe at λ (1 for reflection) (§5.5).
float bsdf_medium_ratio(uint material, float lambda, vec3 ng, vec3 wo, vec3 wi) {
    if (dot(ng, wo) * dot(ng, wi) > 0.0) return 1.0;
    GpuMaterial m = materials[material];
    if (material_is(m, MATERIAL_THIN_FILM) && (m.flags & MATERIAL_FILM_FREE_STANDING) != 0u) return 1.0;
    // Air on both sides of the plate and the sheet.
    if (material_is(m, MATERIAL_BIREFRINGENT) || material_is(m, MATERIAL_POLARIZER)) return 1.0;
    float n = spectrum_eval(m.ior_n_spectrum, lambda);
    // Dielectrics keep their front normal: ω on the front side lies in the exterior (η = 1).
    return dot(ng, wi) > 0.0 ? 1.0 / n : n;
}
#endif
