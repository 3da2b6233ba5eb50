#version 460
// Test kernel: the coated rough base (glsl/bsdf/coated_rough.glsl) and the thickness noise
// (glsl/bsdf/thickness_noise.glsl), for tests/it/coated_rough/mod.rs. One configuration per dispatch:
//   aux_input[0] = (ω_o.xyz, λ nm)
//   aux_input[1] = (material index, mode, seed (u32 bits), σ_iso (< 0: coherent))
//   aux_input[2] = (n_a, n_b, thickness scale, form: 0 coherent/pc, 1 classical, 2 bare HS base,
//                    3 bare Beckmann base (mode 0 only))
//   aux_input[4 + i] = (p.xyz, noise offset (u32 bits))   (mode 5 only)
// Thread i writes aux_output[2i], aux_output[2i+1]:
//   mode 0  sample with random u: (ω_i, code) and (pdf, weight M₀₀/pmf or f₀₀ cos/pdf, specular
//           pmf at ω_o, 0); code 0 failed, 1 scatter lobe, 2 specular.
//   mode 2  ∫ (non-delta pdf) dω over cell i of an n_a (cos θ) × n_b (φ) grid, 6 × 6 Gauss–Legendre.
//   mode 5  (thickness_noise_scale(offset, p), tn_fbm(p, 4), tn_value(p, 0), 0) at point i.
#include "common/kernel.glsl"
#include "common/math.glsl"
#include "common/rng.glsl"
#include "bsdf/coated_rough.glsl"

const float GL6_X[6] = float[6](-0.9324695142031521, -0.6612093864662645, -0.2386191860831969,
                                0.2386191860831969, 0.6612093864662645, 0.9324695142031521);
const float GL6_W[6] = float[6](0.1713244923791704, 0.3607615730481386, 0.4679139345726910,
                                0.4679139345726910, 0.3607615730481386, 0.1713244923791704);

vec2 eta_of(GpuMaterial m, float lambda) {
    return vec2(spectrum_eval(m.ior_n_spectrum, lambda), spectrum_eval(m.ior_k_spectrum, lambda));
}

float lobe_pdf(Coated c, uint form, float lambda, vec2 eta, vec3 wo, vec3 wi, float sig) {
    if (form == 1u) return coated_classical_pdf(c, lambda, eta, wo, wi);
    if (form == 2u) return sig < 0.0 ? hs_scatter_pdf(c.base, lambda, eta, wo, wi)
                                     : hs_scatter_pdf_pc(c.base, lambda, eta, wo, wi, sig);
    return coated_scatter_pdf(c, lambda, eta, wo, wi, sig);
}

void main() {
    uint i = thread_index();
    if (i >= push.wave_count) return;
    vec4 c0 = aux_input[0], c1 = aux_input[1], c2 = aux_input[2];
    vec3 wo = c0.xyz;
    float lambda = c0.w;
    GpuMaterial m = materials[uint(c1.x)];
    uint mode = uint(c1.y);
    float sig = c1.w;
    uint form = uint(c2.w);
    vec2 eta = eta_of(m, lambda);
    Coated c = coated_at(m, lambda, c2.z);
    vec4 a = vec4(0.0), b = vec4(0.0);
    if (mode == 0u) {
        uint rng = rng_seed(i, 0xc0a7u, floatBitsToUint(c1.z));
        vec4 u = vec4(rng_next(rng), rng_next(rng), rng_next(rng), rng_next(rng));
        vec3 wi;
        float pdf, w = 0.0, pmf;
        bool spec, ok;
        vec3 sig3 = sig < 0.0 ? vec3(0.0) : vec3(sig, 0.0, sig);
        if (form == 1u) {
            ok = coated_classical_sample(c, lambda, eta, wo, u.xyz, wi, pdf, spec);
            pmf = coated_classical_delta_pmf(c, lambda, wo);
            if (ok) w = spec ? coated_classical_delta_mueller(c, lambda, wo)[0][0] / pdf
                             : coated_classical_eval(c, lambda, eta, wo, wi) * wi.z / pdf;
        } else if (form == 3u) {
            uint lobe;
            ok = mf_sample(c.base, c.base.classical.x, eta, wo, u.xyz, wi, pdf, lobe);
            spec = false;
            pmf = 0.0;
            if (ok) w = mf_eval(c.base, c.base.classical.x, eta, wo, wi) * wi.z / pdf;
        } else if (form == 2u) {
            uint lobe;
            ok = sig < 0.0 ? hs_sample(c.base, lambda, eta, wo, u.xyz, wi, pdf, spec, lobe)
                           : hs_sample_pc(c.base, lambda, eta, wo, u, sig, wi, pdf, spec, lobe);
            pmf = hs_specular_pmf(c.base, lambda, eta, wo, HS_LOBE_R);
            if (ok) w = spec ? hs_specular_mueller(c.base, lambda, eta, wo, wi, lobe)[0][0] / pdf
                             : hs_scatter_eval_pc(c.base, lambda, eta, wo, wi, sig3) * wi.z / pdf;
        } else {
            ok = coated_sample(c, lambda, eta, wo, u, sig, wi, pdf, spec);
            pmf = 1.0 - coated_xi(c, lambda, wo);
            if (ok) w = spec ? coated_specular_mueller(c, lambda, wo)[0][0] / pdf
                             : coated_scatter_eval(c, lambda, eta, wo, wi, sig3) * wi.z / pdf;
        }
        a = vec4(ok ? wi : vec3(0.0), !ok ? 0.0 : (spec ? 2.0 : 1.0));
        b = vec4(ok ? pdf : 0.0, w, pmf, 0.0);
    } else if (mode == 2u) {
        uint na = uint(c2.x), nb = uint(c2.y);
        uint ic = i % na, ip = i / na;
        float dc = 2.0 / float(na), dp = TWO_PI / float(nb);
        float c_lo = -1.0 + dc * float(ic), p_lo = dp * float(ip);
        float sum = 0.0;
        for (int x = 0; x < 6; x++) {
            float t = 0.5 * (GL6_X[x] + 1.0);
            float cz, jac;
            if (ic == na - 1u) {  // top row: cos θ = 1 − Δ v² (removes the √ of sin θ)
                cz = 1.0 - dc * t * t;
                jac = 2.0 * dc * t;
            } else {
                cz = c_lo + dc * t;
                jac = dc;
            }
            float st = sqrt(max(0.0, 1.0 - cz * cz));
            for (int y = 0; y < 6; y++) {
                float phi = p_lo + dp * 0.5 * (GL6_X[y] + 1.0);
                vec3 wi = vec3(st * cos(phi), st * sin(phi), cz);
                sum += 0.25 * GL6_W[x] * GL6_W[y] * jac * dp * lobe_pdf(c, form, lambda, eta, wo, wi, sig);
            }
        }
        a = vec4(sum, 0.0, 0.0, 0.0);
    } else if (mode == 5u) {
        vec4 q = aux_input[4u + i];
        a = vec4(thickness_noise_scale(floatBitsToUint(q.w), q.xyz), tn_fbm(q.xyz, 4u), tn_value(q.xyz, 0u), 0.0);
    }
    aux_output[2u * i] = a;
    aux_output[2u * i + 1u] = b;
}
