// Ray-bundle coherence bookkeeping of the PLT solve (docs/PHYSICS.md §5.1–§5.5).
//
// The bundle's diffusivity is kept as D_eff, dimensionless (a "solid angle", §5.2):
//   distant bundle: D_eff = D;   area bundle: D_eff = D / r²  (D in m², r = accumulated distance, m)
// so that Θ = λ_med² D_eff⁻¹ for both, and Θ⁻¹ = D_eff / λ_med² (µm⁻², the covariance of the
// transverse wavevector). D_eff is a symmetric 2×2 matrix stored as vec3 (xx, xy, yy) in the
// bundle frame (x̂, ŷ = d × x̂) of polar/stokes.glsl. D_eff = 0 is a perfectly coherent bundle.
// Nothing here inverts D: every BSDF-side quantity needs Θ⁻¹ only (§5.5 Σ_surf), and the
// transfer matrix P has the closed-form inverse of a lower-triangular 2×2.
#ifndef GLINT_PLT_COHERENCE_GLSL
#define GLINT_PLT_COHERENCE_GLSL

// Largest trace kept for D_eff: a bundle spread over more than the sphere is spatially
// incoherent anyway; the clamp keeps grazing transfers (P⁻¹ → ∞) finite.
#define COHERENCE_D_MAX 12.566371

vec3 coherence_clamp(vec3 d) {
    d = max(d, vec3(0.0, -3.0e38, 0.0));
    // Positive semi-definite: |xy| ≤ √(xx yy).
    float lim = sqrt(d.x * d.z);
    d.y = clamp(d.y, -lim, lim);
    float tr = d.x + d.z;
    if (!(tr <= COHERENCE_D_MAX)) d = tr > 0.0 && !isinf(tr) ? d * (COHERENCE_D_MAX / tr) : vec3(COHERENCE_D_MAX * 0.5, 0.0, COHERENCE_D_MAX * 0.5);
    return d;
}

// Isotropic sourcing D_eff = C_src · min(Ω, Ω_max) · I (distant lights, environment, §5.3).
vec3 coherence_source_distant(float solid_angle, float c_src, float omega_max) {
    float d = c_src * min(max(solid_angle, 0.0), omega_max);
    return vec3(d, 0.0, d);
}

// Area sourcing at the first receiver, distance r₁ (m): D_eff = min(C_src a, Ω_max r₁²) / r₁²
// (§5.3; the clamp applies after the C_src factor, §11 (c)).
vec3 coherence_source_area(float area_m2, float r1, float c_src, float omega_max) {
    float d = r1 > 0.0 ? min(c_src * area_m2 / (r1 * r1), omega_max) : omega_max;
    return vec3(d, 0.0, d);
}

// Area bundles: Θ grows as r², so D_eff scales by (r / (r + Δ))² on each propagation (§5.4.1).
vec3 coherence_propagate(vec3 d, float r, float delta) {
    float s = r > 0.0 ? r / (r + max(delta, 0.0)) : 1.0;
    return d * (s * s);
}

// Re-expresses D_eff in the frame whose x̂′ = x_to (about the travel direction dir; §5.5 frame
// rotation, coherence.py §4): D′ = R D Rᵀ, R = [[c, s], [−s, c]], c = x̂′·x̂, s = x̂′·ŷ.
vec3 coherence_to_frame(vec3 d, vec3 x_from, vec3 x_to, vec3 dir) {
    vec3 y_from = cross(dir, x_from);
    float c = dot(x_to, x_from), s = dot(x_to, y_from);
    float l2 = c * c + s * s;
    if (l2 < 1e-30) return d;
    float inv = inversesqrt(l2);
    c *= inv;
    s *= inv;
    // R D Rᵀ for symmetric D = [[a, b], [b, e]].
    float a = d.x, b = d.y, e = d.z;
    return vec3(c * c * a + 2.0 * c * s * b + s * s * e,
                -c * s * a + (c * c - s * s) * b + c * s * e,
                s * s * a - 2.0 * c * s * b + c * c * e);
}

// Transfer matrix P of §5.5, Θ_o = P Θ_i Pᵀ, for the interaction frames (ŝ, d_in × ŝ) →
// (ŝ, d_out × ŝ): P_ab = ê′_a·ê_b − (ê_b·n)(ê′_a·d_in)/(d_in·n), n = shading normal.
// Returned column-major as mat2 (math element (a, b) = P[b][a]).
mat2 coherence_transfer(vec3 d_in, vec3 d_out, vec3 s_axis, vec3 n) {
    vec3 e1 = s_axis, e2 = cross(d_in, s_axis);
    vec3 f1 = s_axis, f2 = cross(d_out, s_axis);
    float dn = dot(d_in, n);
    dn = abs(dn) < 1e-6 ? (dn < 0.0 ? -1e-6 : 1e-6) : dn;
    float g1 = dot(f1, d_in) / dn, g2 = dot(f2, d_in) / dn;
    float n1 = dot(e1, n), n2 = dot(e2, n);
    return mat2(vec2(dot(f1, e1) - n1 * g1, dot(f2, e1) - n1 * g2),
                vec2(dot(f1, e2) - n2 * g1, dot(f2, e2) - n2 * g2));
}

// D_o = (λ_o/λ_i)² P⁻ᵀ D_i P⁻¹ with λ_o/λ_i = η_i/η_o (§5.5); the result is clamped.
vec3 coherence_transform(vec3 d, mat2 P, float lambda_ratio) {
    float det = P[0][0] * P[1][1] - P[1][0] * P[0][1];
    det = abs(det) < 1e-12 ? (det < 0.0 ? -1e-12 : 1e-12) : det;
    mat2 Pi = mat2(vec2(P[1][1], -P[0][1]), vec2(-P[1][0], P[0][0])) / det;  // P⁻¹
    mat2 D = mat2(vec2(d.x, d.y), vec2(d.y, d.z));
    mat2 O = transpose(Pi) * D * Pi;
    float r2 = lambda_ratio * lambda_ratio;
    return coherence_clamp(r2 * vec3(O[0][0], 0.5 * (O[1][0] + O[0][1]), O[1][1]));
}

// Θ⁻¹ = D_eff / λ_med² (µm⁻²; λ_med in µm), the transverse-wavevector covariance (§5.2).
vec3 coherence_theta_inv(vec3 d, float lambda_med_um) { return d / (lambda_med_um * lambda_med_um); }

// Σ_surf = W Θ⁻¹ Wᵀ (µm⁻²) in the tangent basis (t, b), W_ab = t̂_a·ê_b, with Θ⁻¹ expressed in
// the incident frame (e1, e2 = d_in × e1) (§5.5 "BSDF-side quantity").
vec3 coherence_sigma_surf(vec3 theta_inv, vec3 e1, vec3 e2, vec3 t, vec3 b) {
    vec3 d = theta_inv;
    mat2 W = mat2(vec2(dot(t, e1), dot(b, e1)), vec2(dot(t, e2), dot(b, e2)));
    mat2 Ti = mat2(vec2(d.x, d.y), vec2(d.y, d.z));
    mat2 S = W * Ti * transpose(W);
    return vec3(S[0][0], 0.5 * (S[1][0] + S[0][1]), S[1][1]);
}

// Mutual coherence μ(v) = exp(−½ vᵀ Θ⁻¹ v) between transverse offsets v (µm) (§5.2).
float coherence_mutual(vec3 d, float lambda_med_um, vec2 v) {
    float q = (d.x * v.x * v.x + 2.0 * d.y * v.x * v.y + d.z * v.y * v.y) / (lambda_med_um * lambda_med_um);
    return exp(-0.5 * q);
}
#endif
