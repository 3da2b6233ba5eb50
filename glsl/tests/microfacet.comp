#version 460
// Variants: the furnace axis of src/layout.rs KERNEL_AXES.
// Test kernel: the Beckmann microfacet BSDF (bsdf/microfacet.glsl), for tests/it/rough/microfacet.rs.
//   aux_input[0] = (ω_o.xyz, α)                 (ω_o = the known direction; modes 0, 1)
//   aux_input[1] = (η.x, η.y, material index, mode)
//   aux_input[2] = (n_a, n_b, seed, n_s)        (grid of mode 1 with n_s × n_s sub-cells, RNG seed of mode 0)
// Thread i writes aux_output[2i], aux_output[2i+1]:
//   mode 0  mf_sample with random u: (ω_i, code) and (pdf, weight f₀₀ |cos θ_i|/pdf,
//           mf_pdf(ω_o, ω_i), finite flag); code 0 failed, 1 reflection, 2 transmission.
//   mode 1  pdf integral of cell i of an n_a (cos θ ∈ [−1, 1]) × n_b (φ ∈ [0, 2π)) grid, each
//           cell split into n_s × n_s parts with 6 × 6 Gauss–Legendre nodes (the polar rows use
//           c = ±(1 − Δ v²)): (∫ mf_pdf dω, 0, 0, 0).
//   mode 2  point evaluation of case i: aux_input[4 + 2i] = (ω_o.xyz, α),
//           aux_input[5 + 2i] = (ω_i.xyz, 0): (mf_eval, mf_pdf, M₀₀ of mf_lobe, finite flag) and
//           (lobe scale, lobe cos_i, lobe kind, M₁₁ of mf_lobe).
//   mode 3  visible slopes: aux_input[4 + i] = (tan θ, u.x, u.y, 0): (mf_visible_slopes, 0, 0).
// The `furnace` variant defines MF_WHITE_FURNACE.
#include "common/kernel.glsl"
#include "common/math.glsl"
#include "common/rng.glsl"
#include "bsdf/microfacet.glsl"

const float GL6_X[6] = float[6](-0.9324695142031521, -0.6612093864662645, -0.2386191860831969,
                                0.2386191860831969, 0.6612093864662645, 0.9324695142031521);
const float GL6_W[6] = float[6](0.1713244923791704, 0.3607615730481386, 0.4679139345726910,
                                0.4679139345726910, 0.3607615730481386, 0.1713244923791704);

bool finite4(vec4 v) { return !any(isnan(v)) && !any(isinf(v)); }

void main() {
    uint i = thread_index();
    if (i >= push.wave_count) return;
    vec4 c0 = aux_input[0], c1 = aux_input[1], c2 = aux_input[2];
    vec3 wo = c0.xyz;
    float alpha = c0.w;
    vec2 eta = c1.xy;
    GpuMaterial m = materials[uint(c1.z)];
    uint mode = uint(c1.w);
    uint na = uint(c2.x), nb = uint(c2.y);
    vec4 a = vec4(0.0), b = vec4(0.0);
    if (mode == 0u) {
        uint rng = rng_seed(i, 0x3eedu, floatBitsToUint(c2.z));
        vec3 u = vec3(rng_next(rng), rng_next(rng), rng_next(rng));
        vec3 wi;
        float pdf;
        uint lobe;
        bool ok = mf_sample(m, alpha, eta, wo, u, wi, pdf, lobe);
        float w = 0.0, p2 = 0.0;
        if (ok) {
            w = mf_eval(m, alpha, eta, wo, wi) * abs(wi.z) / pdf;
            p2 = mf_pdf(m, alpha, eta, wo, wi);
        }
        a = vec4(wi, ok ? float(lobe + 1u) : 0.0);
        b = vec4(pdf, w, p2, 0.0);
        b.w = finite4(a) && finite4(b) ? 1.0 : 0.0;
    } else if (mode == 1u) {
        uint ic = i % na, ip = i / na, ns = max(uint(c2.w), 1u);
        float dc = 2.0 / float(na), dp = TWO_PI / float(nb);
        float c_lo = -1.0 + dc * float(ic), p_lo = dp * float(ip);
        float sum = 0.0;
        for (uint sx = 0u; sx < ns; sx++) {
            for (int x = 0; x < 6; x++) {
                float t = (float(sx) + 0.5 * (GL6_X[x] + 1.0)) / float(ns);
                float c, jac;
                if (ic == na - 1u) {  // top row: c = 1 − Δ v²
                    c = 1.0 - dc * t * t;
                    jac = 2.0 * dc * t;
                } else if (ic == 0u) {  // bottom row: c = −1 + Δ v²
                    c = -1.0 + dc * t * t;
                    jac = 2.0 * dc * t;
                } else {
                    c = c_lo + dc * t;
                    jac = dc;
                }
                float st = sqrt(max(0.0, 1.0 - c * c));
                for (uint sy = 0u; sy < ns; sy++) {
                    for (int y = 0; y < 6; y++) {
                        float phi = p_lo + dp * (float(sy) + 0.5 * (GL6_X[y] + 1.0)) / float(ns);
                        vec3 wi = vec3(st * cos(phi), st * sin(phi), c);
                        float w = 0.25 * GL6_W[x] * GL6_W[y] * jac * dp / float(ns * ns);
                        sum += w * mf_pdf(m, alpha, eta, wo, wi);
                    }
                }
            }
        }
        a = vec4(sum, 0.0, 0.0, 0.0);
    } else if (mode == 3u) {
        vec4 in0 = aux_input[4u + i];
        a = vec4(mf_visible_slopes(in0.x, in0.yz), 0.0, 0.0);
    } else {
        vec4 in0 = aux_input[4u + 2u * i], in1 = aux_input[5u + 2u * i];
        vec3 wo2 = in0.xyz, wi2 = in1.xyz;
        float al = in0.w;
        FresnelLobe l = mf_lobe(m, al, eta, wo2, wi2);
        mat4 mm = fresnel_lobe_mueller(l);
        a = vec4(mf_eval(m, al, eta, wo2, wi2), mf_pdf(m, al, eta, wo2, wi2), mm[0][0], 0.0);
        b = vec4(l.scale, l.cos_i, float(l.kind), mm[1][1]);
        bool ok = finite4(a) && finite4(b);
        for (int k = 0; k < 4; k++) ok = ok && finite4(mm[k]);
        a.w = ok ? 1.0 : 0.0;
    }
    aux_output[2u * i] = a;
    aux_output[2u * i + 1u] = b;
}
