// Stokes frames and frame rotation (docs/PHYSICS.md §1.4).
//
// MATRIX LAYOUT: GLSL matrices are column-major. The mathematical element M(row r, col c) is
// m[c][r], and the constructor mat4(c0, c1, c2, c3) takes COLUMNS. With that, `M * S` is the
// textbook product S_out = M S_in.
//
// A ray along d carries the frame (x̂, ŷ, d) with ŷ = d × x̂. S = (S₀, S₁, S₂, S₃) with
// S₁ = |E_x|² − |E_y|², S₂ = 2 Re(E_x E_y*), S₃ = 2 Im(E_x* E_y).
#ifndef GLINT_POLAR_STOKES_GLSL
#define GLINT_POLAR_STOKES_GLSL
#include "common/math.glsl"

// R(ψ) = [[1,0,0,0],[0,cos2ψ,sin2ψ,0],[0,−sin2ψ,cos2ψ,0],[0,0,0,1]]: re-expresses S in the
// frame whose x̂′ is x̂ turned by ψ counter-clockwise about d (note the 2ψ).
mat4 stokes_rotator_cs(float c2, float s2) {
    return mat4(vec4(1.0, 0.0, 0.0, 0.0),
                vec4(0.0, c2, -s2, 0.0),
                vec4(0.0, s2, c2, 0.0),
                vec4(0.0, 0.0, 0.0, 1.0));
}

mat4 stokes_rotator(float psi) {
    return stokes_rotator_cs(cos(2.0 * psi), sin(2.0 * psi));
}

// ψ = atan2(x̂′·ŷ, x̂′·x̂) with ŷ = d × x̂: the angle from x_from to x_to counter-clockwise about
// d. 0 when x_to has no component in the frame plane (atan(0, 0) is undefined in GLSL).
float frame_rotation_angle(vec3 x_from, vec3 x_to, vec3 d) {
    vec3 y_from = cross(d, x_from);
    float a = dot(x_to, x_from), b = dot(x_to, y_from);
    if (a * a + b * b < 1e-30) return 0.0;
    return atan(b, a);
}

// S′ = R(ψ) S for the same ψ as frame_rotation_angle, with cos2ψ and sin2ψ taken from the dot
// products directly (no trigonometry). Identity when x_to is degenerate.
vec4 stokes_to_frame(vec4 S, vec3 x_from, vec3 x_to, vec3 d) {
    vec3 y_from = cross(d, x_from);
    float a = dot(x_to, x_from), b = dot(x_to, y_from);
    float r2 = a * a + b * b;
    if (r2 < 1e-30) return S;
    float c2 = (a * a - b * b) / r2, s2 = 2.0 * a * b / r2;
    return vec4(S.x, c2 * S.y + s2 * S.z, -s2 * S.y + c2 * S.z, S.w);
}

// The matrix form of stokes_to_frame: R(ψ) with S′ = R(ψ) S (identity when x_to is degenerate).
mat4 stokes_frame_rotator(vec3 x_from, vec3 x_to, vec3 d) {
    vec3 y_from = cross(d, x_from);
    float a = dot(x_to, x_from), b = dot(x_to, y_from);
    float r2 = a * a + b * b;
    if (r2 < 1e-30) return mat4(1.0);
    return stokes_rotator_cs((a * a - b * b) / r2, 2.0 * a * b / r2);
}

// Any unit x̂ ⟂ d (d need not be unit; d = 0 gives +x).
vec3 perpendicular_axis(vec3 d) {
    float l = length(d);
    if (!(l > 0.0)) return vec3(1.0, 0.0, 0.0);
    vec3 t, b;
    make_frame(d / l, t, b);
    return normalize(t);
}

// Interaction frame axis ŝ = normalize(d_in × d_out). When |d_in × d_out| < 1e-6 (normal
// incidence, straight transmission, exact back-scatter) it is the given x̂ re-orthogonalised
// against d_in, normalize(x̂ − (x̂·d_in) d_in) (at a surface, pass incidence_plane_axis); if that
// too degenerates (x̂ ∥ d_in, which a valid frame never has), any axis ⟂ d_in. The incident frame is (ŝ, d_in × ŝ), the outgoing frame
// (ŝ, d_out × ŝ).
vec3 interaction_s_axis(vec3 d_in, vec3 d_out, vec3 x_current);

// The fallback x̂ to give interaction_s_axis at a surface of normal n: the normal of the plane
// of incidence, normalize(d_in × n), which defines s and p where d_out does not (a straight
// transmission through a free-standing film or a birefringent slab, an exact back-scatter;
// their T_s ≠ T_p off normal incidence); x_current only at normal incidence, where s and p
// are equivalent. A frame from the bundle's x̂ there applies the diattenuation about the
// wrong axes and breaks energy conservation between vertices (two parallel n = 2.3 films in a
// white furnace at 60°: 1.14 instead of 1).
vec3 incidence_plane_axis(vec3 d_in, vec3 n, vec3 x_current) {
    vec3 c = cross(d_in, n);
    float l = length(c);
    return l >= 1e-6 ? c / l : x_current;
}

vec3 interaction_s_axis(vec3 d_in, vec3 d_out, vec3 x_current) {
    vec3 c = cross(d_in, d_out);
    float l = length(c);
    if (l >= 1e-6) return c / l;
    vec3 s = x_current - dot(x_current, d_in) * d_in;
    float ls = length(s);
    if (ls >= 1e-6) return s / ls;
    return perpendicular_axis(d_in);
}
#endif
