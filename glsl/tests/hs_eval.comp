#version 460
// Variants: the furnace axis of src/layout.rs KERNEL_AXES.
// Test kernel: point evaluation of the Harvey–Shack BSDF (bsdf/harvey_shack.glsl).
// Case i reads aux_input[4i .. 4i+3]:
//   in0 = (ω_o.xyz, λ nm), in1 = (ω_i.xyz, material index), in2 = (η.x, η.y, specular lobe, 0).
// Materials come from `materials[]`, tables from `spectra[]`. Writes aux_output[12i .. 12i+11]:
//   o0 = (hs_scatter_eval, hs_scatter_pdf, hs_specular_fraction(|ω_o.z|), hs_specular_pmf(lobe 0))
//   o1 = (hs_specular_pmf(lobe 1), hs_lobe_pdf, τ_exterior(|ω_o.z|), finite flag of everything)
//   o4..7  = hs_scatter_mueller columns, o8..11 = hs_specular_mueller(ω_o, ω_i, in2.z) columns.
// The `furnace` variant sets every Fresnel Mueller matrix to the identity.
#include "common/kernel.glsl"
#include "common/math.glsl"
#include "bsdf/harvey_shack.glsl"

bool finite4(vec4 v) { return !any(isnan(v)) && !any(isinf(v)); }

void main() {
    uint i = thread_index();
    if (i >= push.wave_count) return;
    vec4 in0 = aux_input[4u * i], in1 = aux_input[4u * i + 1u], in2 = aux_input[4u * i + 2u];
    GpuMaterial m = materials[uint(in1.w)];
    vec3 wo = in0.xyz, wi = in1.xyz;
    float lambda = in0.w;
    vec2 eta = in2.xy;
    uint lobe = uint(in2.z);
    vec4 o0 = vec4(hs_scatter_eval(m, lambda, eta, wo, wi), hs_scatter_pdf(m, lambda, eta, wo, wi),
                   hs_specular_fraction(m, lambda, abs(wo.z)), hs_specular_pmf(m, lambda, eta, wo, 0u));
    vec4 o1 = vec4(hs_specular_pmf(m, lambda, eta, wo, 1u), hs_lobe_pdf(m, lambda, eta, wo, wi),
                   hs_table(m, HS_SECTION_TAU_EXTERIOR, lambda, abs(wo.z)), 0.0);
    mat4 ms = hs_scatter_mueller(m, lambda, eta, wo, wi);
    mat4 md = hs_specular_mueller(m, lambda, eta, wo, wi, lobe);
    bool ok = finite4(o0) && finite4(o1);
    for (uint c = 0u; c < 4u; c++) ok = ok && finite4(ms[c]) && finite4(md[c]);
    o1.w = ok ? 1.0 : 0.0;
    uint b = 12u * i;
    aux_output[b] = o0;
    aux_output[b + 1u] = o1;
    aux_output[b + 2u] = vec4(0.0);
    aux_output[b + 3u] = vec4(0.0);
    for (uint c = 0u; c < 4u; c++) {
        aux_output[b + 4u + c] = ms[c];
        aux_output[b + 8u + c] = md[c];
    }
}
