#version 460
// Variants: the furnace axis of src/layout.rs KERNEL_AXES.
// Test kernel: sampling of the Harvey–Shack BSDF and of the Lambertian cosine sampler, for the
// chi-square and white-furnace tests (tests/it/rough/harvey_shack.rs). One configuration per dispatch:
//   aux_input[0] = (ω_o.xyz, λ nm)          (ω_o = the known direction)
//   aux_input[1] = (η.x, η.y, material index, mode)
//   aux_input[2] = (n_a, n_b, seed, lobe)   (grid sizes, RNG seed, lobe of mode 1)
//   aux_input[3] = (Lambertian shading normal xyz, mode 0: 1 = also evaluate the weights)
// Thread i writes aux_output[2i], aux_output[2i+1]:
//   mode 0  hs_sample with random u: (ω_i, code) and (pdf, weight M₀₀ cos/pdf or M₀₀/pmf, f₀₀, 0)
//           (weight and f₀₀ only if aux_input[3].w = 1, else 0);
//           code 0 failed, 1 scatter lobe, 2 specular R, 3 specular T.
//   mode 1  stratified scatter-only quadrature of lobe `lobe`: cell (i mod n_a, i / n_a) of an
//           n_a × n_b grid in u gives ω_s = hs_sample_lobe; (w_light, w_camera, ok, 0) with
//           w_light = f(ω_o := ω_s, ω_i := ω_o)|cos_s|/p, w_camera = f(ω_o, ω_s)|cos_s|/p,
//           p = hs_lobe_pdf(ω_o → ω_s); second vec4 = (ω_s, 0).
//   mode 2  pdf integral of cell i of an n_a (cos θ ∈ [−1, 1]) × n_b (φ ∈ [0, 2π)) grid with
//           6 × 6 Gauss–Legendre nodes (the polar rows use c = ±(1 − Δ v²) to remove the √ of
//           sin θ): (∫ hs_scatter_pdf dω, 0, 0, 0).
//   mode 3  Lambertian: ω_i = lambertian_sample(n, u): (ω_i, 1) and (lambertian_pdf, 0, 0, 0).
//   mode 4  like mode 2 for lambertian_pdf.
#include "common/kernel.glsl"
#include "common/math.glsl"
#include "common/rng.glsl"
#include "bsdf/lambertian.glsl"
#include "bsdf/harvey_shack.glsl"

const float GL6_X[6] = float[6](-0.9324695142031521, -0.6612093864662645, -0.2386191860831969,
                                0.2386191860831969, 0.6612093864662645, 0.9324695142031521);
const float GL6_W[6] = float[6](0.1713244923791704, 0.3607615730481386, 0.4679139345726910,
                                0.4679139345726910, 0.3607615730481386, 0.1713244923791704);

void main() {
    uint i = thread_index();
    if (i >= push.wave_count) return;
    vec4 c0 = aux_input[0], c1 = aux_input[1], c2 = aux_input[2], c3 = aux_input[3];
    vec3 wo = c0.xyz;
    float lambda = c0.w;
    vec2 eta = c1.xy;
    uint mode = uint(c1.w);
    GpuMaterial m = materials[uint(c1.z)];
    uint na = uint(c2.x), nb = uint(c2.y);
    vec3 ns = c3.xyz;
    vec4 a = vec4(0.0), b = vec4(0.0);
    if (mode == 0u || mode == 3u) {
        uint rng = rng_seed(i, 0x5eedu, floatBitsToUint(c2.z));
        vec3 u = vec3(rng_next(rng), rng_next(rng), rng_next(rng));
        if (mode == 3u) {
            vec3 wi = lambertian_sample(ns, u.xy);
            a = vec4(wi, 1.0);
            b = vec4(lambertian_pdf(ns, ns, wi), 0.0, 0.0, 0.0);
        } else {
            vec3 wi;
            float pdf;
            bool spec;
            uint lobe;
            bool ok = hs_sample(m, lambda, eta, wo, u, wi, pdf, spec, lobe);
            float code = !ok ? 0.0 : (!spec ? 1.0 : (lobe == 0u ? 2.0 : 3.0));
            float w = 0.0, f = 0.0;
            bool weights = c3.w > 0.5;
            if (ok && spec && weights) {
                w = hs_specular_mueller(m, lambda, eta, wo, wi, lobe)[0][0] / pdf;
            } else if (ok && weights) {
                f = hs_scatter_eval(m, lambda, eta, wo, wi);
                w = f * abs(wi.z) / pdf;
            }
            a = vec4(wi, code);
            b = vec4(pdf, w, f, 0.0);
        }
    } else if (mode == 1u) {
        uint lobe = uint(c2.w);
        vec2 u = (vec2(float(i % na), float(i / na)) + 0.5) / vec2(float(na), float(nb));
        vec3 ws;
        if (hs_sample_lobe(m, lambda, eta, wo, lobe, u, ws)) {
            float p = hs_lobe_pdf(m, lambda, eta, wo, ws);
            if (p > 0.0) {
                float fl = hs_scatter_eval(m, lambda, eta, ws, wo);
                float fc = hs_scatter_eval(m, lambda, eta, wo, ws);
                a = vec4(fl * abs(ws.z) / p, fc * abs(ws.z) / p, 1.0, 0.0);
            }
            b = vec4(ws, 0.0);
        }
    } else {
        uint ic = i % na, ip = i / na;
        float dc = 2.0 / float(na), dp = TWO_PI / float(nb);
        float c_lo = -1.0 + dc * float(ic), p_lo = dp * float(ip);
        float sum = 0.0;
        for (int x = 0; x < 6; x++) {
            float t = 0.5 * (GL6_X[x] + 1.0);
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
            for (int y = 0; y < 6; y++) {
                float phi = p_lo + dp * 0.5 * (GL6_X[y] + 1.0);
                vec3 wi = vec3(st * cos(phi), st * sin(phi), c);
                float pdf = mode == 4u ? lambertian_pdf(ns, ns, wi) : hs_scatter_pdf(m, lambda, eta, wo, wi);
                sum += 0.25 * GL6_W[x] * GL6_W[y] * jac * dp * pdf;
            }
        }
        a = vec4(sum, 0.0, 0.0, 0.0);
    }
    aux_output[2u * i] = a;
    aux_output[2u * i + 1u] = b;
}
