// Ideal thin polarizing sheet (docs/PHYSICS.md §6.10): undeviated transmission through a linear
// diattenuating retarder whose axis lies in the sheet; no reflection, air on both sides.
//
// In the element's frame (x̂′ = the effective transmission axis t, ŷ′ = d × x̂′) the amplitudes
// are √T∥ along t and √T⊥ e^{iδ} across it, so M′ = M(√T∥, √T⊥ e^{iδ}) (§3.2's form): a linear
// polarizer for T⊥ = 0, polar/retarder.glsl's linear_retarder(0, δ) for T∥ = T⊥ = 1. Tilted
// incidence (Korger et al. 2013): the absorbing (slow) axis a is the in-sheet direction ⟂ the
// axis, projected onto the plane ⟂ d, and t = d × a.
#ifndef GLINT_POLARIZER_GLSL
#define GLINT_POLARIZER_GLSL
#include "polar/fresnel.glsl"
#include "polar/stokes.glsl"

// The sheet's axis at the hit, in the local frame (t, b, n): the packed world direction
// projected onto the tangent plane (the local x̂ where it is ⟂ the sheet).
vec3 polarizer_axis(GpuMaterial m, vec3 t, vec3 b) {
    uint o = m.table_offset + POLARIZER_AXIS;
    vec3 aw = vec3(spectra[o], spectra[o + 1u], spectra[o + 2u]);
    vec2 a = vec2(dot(aw, t), dot(aw, b));
    float l = length(a);
    return l > 1e-6 ? vec3(a / l, 0.0) : vec3(1.0, 0.0, 0.0);
}

// M₀₀: the sheet's transmittance of unpolarized light, (T∥ + T⊥)/2.
float polarizer_unpolarized_transmittance(GpuMaterial m) {
    return 0.5 * (spectra[m.table_offset + POLARIZER_TRANSMITTANCE] + spectra[m.table_offset + POLARIZER_CROSS_TRANSMITTANCE]);
}

// The Mueller matrix for light crossing along d_in (local, unit) with the caller's frame
// x̂ = e1 (local, ⟂ d_in; 0: any) on both sides, axis: polarizer_axis.
mat4 polarizer_mueller(GpuMaterial m, vec3 d_in, vec3 e1, vec3 axis) {
    float tp = spectra[m.table_offset + POLARIZER_TRANSMITTANCE];
    float tc = spectra[m.table_offset + POLARIZER_CROSS_TRANSMITTANCE];
    float delta = spectra[m.table_offset + POLARIZER_RETARDANCE];
    vec3 absorbing = vec3(-axis.y, axis.x, 0.0);  // z × axis
    vec3 a = absorbing - dot(absorbing, d_in) * d_in;
    float la = length(a);
    vec3 e = e1 - dot(e1, d_in) * d_in;
    e = length(e) > 1e-6 ? normalize(e) : perpendicular_axis(d_in);
    vec3 t = la > 1e-6 ? cross(d_in, a / la) : e;
    float sqp = sqrt(tp), sqc = sqrt(tc);
    mat4 M = mueller_from_amplitudes(vec2(sqp, 0.0), sqc * vec2(cos(delta), sin(delta)));
    float psi = frame_rotation_angle(e, t, d_in);
    return stokes_rotator(-psi) * M * stokes_rotator(psi);
}
#endif
