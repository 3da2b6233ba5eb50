// Ray/triangle intersection and triangle access shared by both BVH traversals
// (traverse_cwbvh.glsl, traverse_bvh2.glsl): Möller–Trumbore on the BVH-order triangle buffer
// (v0 | original id bits, e1, e2; src/scene/bvh.rs documents the packing), with the same tie
// and rounding rules as the CPU reference in src/scene/bvh.rs.
#ifndef GLINT_BVH_COMMON_GLSL
#define GLINT_BVH_COMMON_GLSL

#define GLINT_BVH_NO_TRIANGLE 0xffffffffu
#define GLINT_BVH_INFINITY uintBitsToFloat(0x7f800000u)

// obvhs ray::safe_inverse: 1/x, or +-1/f32::EPSILON = +-2^23 (sign bit of x) if |x| <= 2^-23.
float glint_bvh_safe_inverse(float x) {
    if (abs(x) <= 1.1920928955078125e-7) {
        return uintBitsToFloat((floatBitsToUint(x) & 0x80000000u) | 0x4b000000u);
    }
    return 1.0 / x;
}

vec3 glint_bvh_safe_inverse(vec3 d) {
    return vec3(glint_bvh_safe_inverse(d.x), glint_bvh_safe_inverse(d.y), glint_bvh_safe_inverse(d.z));
}

float glint_bvh_max3(vec3 v) { return max(max(v.x, v.y), v.z); }
float glint_bvh_min3(vec3 v) { return min(min(v.x, v.y), v.z); }

// Moller-Trumbore on primitive `prim` (bvh.rs `intersect_triangle`). `precise` forbids fused
// multiply-add so the inside/outside decisions equal the CPU's bit for bit. Edges and vertices
// count as inside (u, v >= 0, u + v <= 1, decided on the undivided numerators against |det|);
// det == 0 and NaN never hit. Accepts tmin < t < tmax.
bool glint_bvh_intersect_triangle(vec3 o, vec3 d, uint prim, float tmin, float tmax,
                                  out float t, out vec2 bary) {
    t = 0.0;
    bary = vec2(0.0);
    vec3 v0 = bvh_triangles[3u * prim].xyz;
    vec3 e1 = bvh_triangles[3u * prim + 1u].xyz;
    vec3 e2 = bvh_triangles[3u * prim + 2u].xyz;
    precise vec3 pvec = vec3(d.y * e2.z - d.z * e2.y, d.z * e2.x - d.x * e2.z, d.x * e2.y - d.y * e2.x);
    precise float det = e1.x * pvec.x + e1.y * pvec.y + e1.z * pvec.z;
    precise vec3 tvec = o - v0;
    precise vec3 qvec = vec3(tvec.y * e1.z - tvec.z * e1.y, tvec.z * e1.x - tvec.x * e1.z,
                             tvec.x * e1.y - tvec.y * e1.x);
    precise float u_num = tvec.x * pvec.x + tvec.y * pvec.y + tvec.z * pvec.z;
    precise float v_num = d.x * qvec.x + d.y * qvec.y + d.z * qvec.z;
    precise float t_num = e2.x * qvec.x + e2.y * qvec.y + e2.z * qvec.z;
    precise float abs_det = det;
    if (det < 0.0) {
        u_num = -u_num;
        v_num = -v_num;
        t_num = -t_num;
        abs_det = -det;
    }
    precise float uv_sum = u_num + v_num;
    if (!(abs_det > 0.0 && u_num >= 0.0 && v_num >= 0.0 && uv_sum <= abs_det)) {
        return false;
    }
    float th = t_num / abs_det;
    if (!(th > tmin && th < tmax)) {
        return false;
    }
    t = th;
    bary = vec2(u_num / abs_det, v_num / abs_det);
    return true;
}

uint glint_bvh_triangle_id(uint prim) {
    return floatBitsToUint(bvh_triangles[3u * prim].w);
}

#endif // GLINT_BVH_COMMON_GLSL
