#version 460
// Test kernel: the partially-coherent Harvey–Shack lobe and the pc-sampling mode
// (bsdf/harvey_shack.glsl *_pc functions; tests/it/rough/harvey_shack_pc.rs).
// aux_input[0] = (op, n_a, n_b, param) is a header; the rest depends on the op.
//   op 0/1: case i reads aux_input[1 + 4i .. 4 + 4i]:
//     c0 = (ω_o.xyz, λ nm) (op 0: (ζ.x, ζ.y, 0, 0)), c1 = (ω_i.xyz, material index),
//     c2 = (η.x, η.y, σ_iso, 0), c3 = (Σxx, Σxy, Σyy, 0); writes aux_output[12i .. 12i+11]:
//     op 0  o0 = (hs_psd_density_pc(ζ, Σ), hs_psd_density(|ζ|²), finite, 0)
//     op 1  o0 = (hs_scatter_eval_pc(Σ), hs_scatter_eval, hs_scatter_pdf_pc(σ_iso), finite)
//           o1 = (hs_scatter_lobe_pc scale, hs_scatter_lobe scale, bits, hs_lobe_pdf_pc(σ_iso))
//           o2 = (hs_specular_pmf lobe 0, lobe 1, hs_scatter_pdf, 0), o3 = 0
//           o4..7 = hs_scatter_mueller_pc columns, o8..11 = hs_scatter_mueller columns;
//           bits = 1 if the pc and the coherent eval, lobe and Mueller matrix are bit-identical.
//   op 2/3: one configuration c0..c3 = aux_input[1..4] as above; thread i writes
//     aux_output[2i], aux_output[2i + 1]:
//     op 2  hs_sample_pc with u from the RNG (seed = bits of param): (ω_i, code) and
//           (pdf, hs_scatter_pdf_pc(ω_o, ω_i), 0, 0); code 0 failed, 1 scatter, 2 specular R,
//           3 specular T.
//     op 3  ∫ hs_scatter_pdf_pc dω over cell (i mod n_a, i / n_a) of an n_a (cos θ ∈ [−1, 1]) ×
//           n_b (φ ∈ [0, 2π)) grid, composite 3-point Gauss–Legendre with `param` sub-intervals
//           per axis (polar rows use c = ±(1 − Δ v²)): (∫ pdf dω, pmf_R, pmf_T, 0), (0).
// Quadrature nodes are computed arithmetically (no dynamically indexed constant arrays: they make
// lavapipe's compile slow).
#include "common/kernel.glsl"
#include "common/math.glsl"
#include "common/rng.glsl"
#include "bsdf/harvey_shack.glsl"

bool finite4(vec4 v) { return !any(isnan(v)) && !any(isinf(v)); }

bool same_bits(float a, float b) { return floatBitsToUint(a) == floatBitsToUint(b); }

// Node t ∈ (0, 1) and weight of node j of the composite 3-point Gauss–Legendre rule with n parts.
vec2 gl3(int j, int n) {
    int s = j / 3, r = j - 3 * s;
    float t = (float(s) + 0.5 + 0.5 * sqrt(0.6) * float(r - 1)) / float(n);
    return vec2(t, (r == 1 ? 8.0 / 9.0 : 5.0 / 9.0) * 0.5 / float(n));
}

void main() {
    uint i = thread_index();
    if (i >= push.wave_count) return;
    vec4 hd = aux_input[0];
    uint op = uint(hd.x);
    uint ci = op <= 1u ? i : 0u;
    vec4 c0 = aux_input[1u + 4u * ci], c1 = aux_input[2u + 4u * ci];
    vec4 c2 = aux_input[3u + 4u * ci], c3 = aux_input[4u + 4u * ci];
    GpuMaterial m = materials[uint(c1.w)];
    vec3 wo = c0.xyz, wi = c1.xyz, sigma = c3.xyz;
    float lambda = c0.w, siso = c2.z;
    vec2 eta = c2.xy;
    if (op == 0u) {
        vec4 o = vec4(hs_psd_density_pc(m, c0.xy, sigma), hs_psd_density(m, dot(c0.xy, c0.xy)), 0.0, 0.0);
        o.z = finite4(o) ? 1.0 : 0.0;
        aux_output[12u * i] = o;
    } else if (op == 1u) {
        vec4 o0 = vec4(hs_scatter_eval_pc(m, lambda, eta, wo, wi, sigma), hs_scatter_eval(m, lambda, eta, wo, wi),
                       hs_scatter_pdf_pc(m, lambda, eta, wo, wi, siso), 0.0);
        FresnelLobe lp = hs_scatter_lobe_pc(m, lambda, eta, wo, wi, sigma);
        FresnelLobe lc = hs_scatter_lobe(m, lambda, eta, wo, wi);
        mat4 mp = hs_scatter_mueller_pc(m, lambda, eta, wo, wi, sigma);
        mat4 mc = hs_scatter_mueller(m, lambda, eta, wo, wi);
        bool bits = same_bits(o0.x, o0.y) && same_bits(lp.scale, lc.scale) && lp.kind == lc.kind;
        bool ok = true;
        for (uint c = 0u; c < 4u; c++) {
            for (uint r = 0u; r < 4u; r++) bits = bits && same_bits(mp[c][r], mc[c][r]);
            ok = ok && finite4(mp[c]) && finite4(mc[c]);
        }
        vec4 o1 = vec4(lp.scale, lc.scale, bits ? 1.0 : 0.0, hs_lobe_pdf_pc(m, lambda, eta, wo, wi, siso));
        vec4 o2 = vec4(hs_specular_pmf(m, lambda, eta, wo, 0u), hs_specular_pmf(m, lambda, eta, wo, 1u),
                       hs_scatter_pdf(m, lambda, eta, wo, wi), 0.0);
        ok = ok && finite4(o0) && finite4(o1) && finite4(o2);
        o0.w = ok ? 1.0 : 0.0;
        uint b = 12u * i;
        aux_output[b] = o0;
        aux_output[b + 1u] = o1;
        aux_output[b + 2u] = o2;
        aux_output[b + 3u] = vec4(0.0);
        for (uint c = 0u; c < 4u; c++) {
            aux_output[b + 4u + c] = mp[c];
            aux_output[b + 8u + c] = mc[c];
        }
    } else if (op == 2u) {
        uint rng = rng_seed(i, 0x9c0du, floatBitsToUint(hd.w));
        vec4 u = vec4(rng_next(rng), rng_next(rng), rng_next(rng), rng_next(rng));
        vec3 ws;
        float pdf;
        bool spec;
        uint lobe;
        bool ok = hs_sample_pc(m, lambda, eta, wo, u, siso, ws, pdf, spec, lobe);
        float code = !ok ? 0.0 : (!spec ? 1.0 : (lobe == 0u ? 2.0 : 3.0));
        float pe = ok && !spec ? hs_scatter_pdf_pc(m, lambda, eta, wo, ws, siso) : 0.0;
        aux_output[2u * i] = vec4(ws, code);
        aux_output[2u * i + 1u] = vec4(pdf, pe, 0.0, 0.0);
    } else {
        uint na = uint(hd.y), nb = uint(hd.z);
        int parts = int(hd.w), nq = 3 * parts;
        uint ic = i % na, ip = i / na;
        float dc = 2.0 / float(na), dp = TWO_PI / float(nb);
        float c_lo = -1.0 + dc * float(ic), p_lo = dp * float(ip);
        float sum = 0.0;
        for (int q = 0; q < nq * nq; q++) {
            vec2 gx = gl3(q / nq, parts), gy = gl3(q % nq, parts);
            float t = gx.x, c, jac;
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
            float st = sqrt(max(0.0, 1.0 - c * c)), phi = p_lo + dp * gy.x;
            vec3 w = vec3(st * cos(phi), st * sin(phi), c);
            sum += gx.y * gy.y * jac * dp * hs_scatter_pdf_pc(m, lambda, eta, wo, w, siso);
        }
        aux_output[2u * i] = vec4(sum, hs_specular_pmf(m, lambda, eta, wo, 0u), hs_specular_pmf(m, lambda, eta, wo, 1u), 0.0);
        aux_output[2u * i + 1u] = vec4(0.0);
    }
}
