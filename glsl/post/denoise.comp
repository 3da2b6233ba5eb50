#version 460
// One à-trous iteration of the denoiser (docs/denoising.md): a 5 × 5 B3-spline kernel whose taps
// lie 2^i pixels apart (i = push.bounce), weighted by edge-stopping functions of the guides.
// aux_input[2p] = albedo (linear sRGB), aux_input[2p + 1] = shading normal (xyz) and depth (w);
// aux_output[h · N + p] = demodulated colour (rgb) and the variance of its luminance (w),
// read from half push.parity and written to the other.
//   DENOISE_SVGF: the luminance stop is scaled by the 3 × 3-filtered standard deviation of the
//     pixel's estimate (Schied et al. 2017, eq. 3–5), the variance filtered with the squared weights.
//   DENOISE_EAW: a fixed colour width halved at each iteration (Dammertz et al. 2010).
#include "common/kernel.glsl"
#include "post/denoise.glsl"

const float B3[3] = float[](0.375, 0.25, 0.0625);

void main() {
    uint p = thread_index();
    uint n = P.width * P.height;
    if (p >= n) return;
    uint src = push.parity * n, dst = (1u - push.parity) * n;
    int w = int(P.width), h = int(P.height);
    int x = int(p % P.width), y = int(p / P.width);
    int step = 1 << push.bounce;

    vec4 cp = aux_output[src + p];
    vec4 gp = aux_input[2u * p + 1u];
    bool hit_p = dot(gp.xyz, gp.xyz) > 0.0;
    vec3 np = hit_p ? normalize(gp.xyz) : vec3(0.0);
    float lp = luminance(cp.rgb);

    // The depth's largest change to a 4-neighbour (per pixel), and the 3 × 3 Gaussian of the variance.
    float dz = 0.0, var_p = 0.0, var_w = 0.0;
    for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
            int qx = x + dx, qy = y + dy;
            if (qx < 0 || qy < 0 || qx >= w || qy >= h) continue;
            uint q = uint(qy * w + qx);
            float k = (dx == 0 ? 0.5 : 0.25) * (dy == 0 ? 0.5 : 0.25);
            var_p += k * aux_output[src + q].w;
            var_w += k;
            if (abs(dx) + abs(dy) == 1 && hit_p) {
                vec4 gq = aux_input[2u * q + 1u];
                if (dot(gq.xyz, gq.xyz) > 0.0) dz = max(dz, abs(gq.w - gp.w));
            }
        }
    }
    var_p /= var_w;
    float sigma_l = P.method == DENOISE_SVGF ? P.sigma_luminance * sqrt(max(var_p, 0.0)) + 1e-10
                                             : P.sigma_luminance * exp2(-float(push.bounce)) + 1e-10;

    vec3 sum = vec3(0.0);
    float wsum = 0.0, vsum = 0.0;
    for (int dy = -2; dy <= 2; ++dy) {
        for (int dx = -2; dx <= 2; ++dx) {
            int qx = x + dx * step, qy = y + dy * step;
            if (qx < 0 || qy < 0 || qx >= w || qy >= h) continue;
            uint q = uint(qy * w + qx);
            vec4 cq = aux_output[src + q];
            vec4 gq = aux_input[2u * q + 1u];
            bool hit_q = dot(gq.xyz, gq.xyz) > 0.0;
            float wn = hit_p != hit_q ? 0.0 : (hit_p ? pow(max(0.0, dot(np, normalize(gq.xyz))), P.sigma_normal) : 1.0);
            float dist = float(step) * length(vec2(dx, dy));
            float wz = hit_p ? exp(-abs(gq.w - gp.w) / (P.sigma_depth * dz * dist + 1e-4 * gp.w + 1e-12)) : 1.0;
            float wl;
            if (P.method == DENOISE_SVGF) {
                wl = exp(-abs(luminance(cq.rgb) - lp) / sigma_l);
            } else {
                vec3 d = cq.rgb - cp.rgb;
                wl = exp(-dot(d, d) / (sigma_l * sigma_l));
            }
            float wgt = B3[abs(dx)] * B3[abs(dy)] * wn * wz * wl;
            if (dx == 0 && dy == 0) wgt = B3[0] * B3[0];
            sum += wgt * cq.rgb;
            vsum += wgt * wgt * cq.w;
            wsum += wgt;
        }
    }
    aux_output[dst + p] = vec4(sum / wsum, vsum / (wsum * wsum));
}
