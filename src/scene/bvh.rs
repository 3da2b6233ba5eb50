//! Bounding volume hierarchy for the triangle soup, built with `obvhs` and flattened into the
//! two storage buffers the GPU traversal (`glsl/bvh/traverse_cwbvh.glsl`,
//! `glsl/bvh/traverse_bvh2.glsl`) reads, plus a CPU reference traversal that the GPU must match.
//!
//! # Buffer layout (keep in sync with the GLSL headers)
//!
//! `triangles: Vec<[f32; 4]>` (GLSL `vec4 bvh_triangles[]`): three `vec4` per triangle, in BVH
//! primitive order (primitive `i` at `3i .. 3i+3`):
//! - `[3i+0] = (v0.x, v0.y, v0.z, f32::from_bits(original_triangle_id))` (read the id with
//!   `floatBitsToUint(.w)`; it is a bit pattern, never arithmetic on it),
//! - `[3i+1] = (e1 = v1 − v0, 0)`,
//! - `[3i+2] = (e2 = v2 − v0, 0)`.
//!
//! `original_triangle_id` indexes `TriangleMesh::indices` / `material`. The hit test is
//! Möller–Trumbore on these values (see [`intersect_triangle`]); barycentrics `u` is the weight
//! of `v1`, `v` the weight of `v2`, `1 − u − v` of `v0`.
//!
//! `nodes: Vec<[u32; 4]>` (GLSL `uvec4 bvh_nodes[]`), root = node 0:
//! - [`BvhLayout::Cwbvh`]: obvhs' 80-byte `CwBvhNode` (compressed 8-wide BVH, Ylitie et al.
//!   2017) copied verbatim as five `uvec4` per node, node `n` at `5n .. 5n+5` (see
//!   [`pack_cwbvh_node`] for the word map). `child_base_idx` counts nodes, `primitive_base_idx`
//!   counts primitives (triangle `vec4` index = 3 · primitive).
//! - [`BvhLayout::Bvh2`]: obvhs' `Bvh2Node` repacked as two `uvec4` per node, node `n` at
//!   `2n, 2n+1`: `(min.xyz as f32 bits, prim_count)`, `(max.xyz as f32 bits, first_index)`.
//!   `prim_count == 0`: inner node, children are nodes `first_index` and `first_index + 1`;
//!   otherwise a leaf holding primitives `first_index .. first_index + prim_count`.
//!
//! An empty mesh still gets non-empty buffers (one node that hits nothing, one degenerate
//! triangle with id `u32::MAX`), since Vulkan cannot bind empty buffers.
//!
//! # Ray semantics (CPU and GPU identical)
//!
//! A hit needs `tmin < t < tmax` (both strict) with `t` in units of `dir` (not normalised
//! here). Closest hit keeps the first triangle found at the smallest `t` (a later triangle must
//! be strictly closer to replace it), so ties go to the one met first in traversal order, which
//! CPU and GPU share. Triangles whose vertices are not finite or whose indices are out of range
//! are left out of the BVH (counted in `skipped_triangles`); degenerate ones are kept and never
//! hit. Reciprocal directions follow obvhs' `safe_inverse` (|d| ≤ f32::EPSILON → ±2^23 with the
//! sign bit of `d`).

use std::fmt;
use std::time::{Duration, Instant};

use glam::{UVec2, Vec3, Vec3A};
use obvhs::bvh2::builder::build_bvh2_from_tris;
use obvhs::bvh2::Bvh2;
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::cwbvh::node::CwBvhNode;
use obvhs::cwbvh::CwBvh;
use obvhs::triangle::Triangle;
use obvhs::BvhBuildParams;

use crate::scene::model::TriangleMesh;

/// `uvec4`s per CWBVH node (80 bytes).
pub const CWBVH_NODE_UVEC4S: usize = 5;
/// `uvec4`s per BVH2 node (32 bytes).
pub const BVH2_NODE_UVEC4S: usize = 2;
/// `vec4`s per triangle.
pub const TRIANGLE_VEC4S: usize = 3;
/// Traversal stack entries (CPU and GPU). CWBVH: `uvec2` entries, as obvhs' own stack;
/// BVH2: `uint` entries. On overflow the newest entry is overwritten (obvhs' `StackStack`
/// semantics, `min(sp + 1, SIZE − 1)`): results may then miss geometry, identically on CPU and
/// GPU, but traversal never hangs or leaves the array. `GpuBvh::max_depth` tells whether a tree
/// fits (depth < stack size).
pub const CWBVH_STACK_SIZE: usize = 32;
pub const BVH2_STACK_SIZE: usize = 64;
/// Triangle id of the padding triangle of an empty BVH.
pub const NO_TRIANGLE: u32 = u32::MAX;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BvhLayout {
    /// obvhs compressed wide BVH8 (faster on the GPU; the default).
    Cwbvh,
    /// obvhs binary BVH (PLOC + reinsertion + leaf collapse).
    Bvh2,
}

/// A hit found by the CPU reference traversal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CpuHit {
    /// Original triangle id (index into `TriangleMesh::indices`).
    pub triangle: u32,
    pub t: f32,
    /// Barycentric weight of `v1`.
    pub u: f32,
    /// Barycentric weight of `v2`.
    pub v: f32,
}

#[derive(Clone)]
enum Inner {
    Empty,
    /// obvhs' tree, for its `traverse!` macro.
    Cwbvh(CwBvh),
    /// The BVH2 reference traverses the packed buffers directly.
    Bvh2,
}

/// A BVH flattened for upload (see the module docs for the exact layout).
#[derive(Clone)]
pub struct GpuBvh {
    pub nodes: Vec<[u32; 4]>,
    pub triangles: Vec<[f32; 4]>,
    pub layout: BvhLayout,
    /// BVH nodes (not `uvec4`s).
    pub node_count: usize,
    /// Triangles in the BVH (0 for an empty one, whose buffer holds one padding triangle).
    pub primitive_count: usize,
    /// Triangles of the source mesh left out (non-finite vertex or index out of range).
    pub skipped_triangles: usize,
    /// Depth of the tree (root = 0); traversal is exact while `max_depth < *_STACK_SIZE`.
    pub max_depth: u32,
    /// World-space bounds of all BVH triangles (`[min, max]`; zero when empty).
    pub bounds: [Vec3; 2],
    /// Wall time of `build` (triangle gathering, obvhs build, packing).
    pub build_time: Duration,
    /// The part of `build_time` spent in obvhs' builder proper (its `core_build_time`).
    pub core_build_time: Duration,
    inner: Inner,
}

impl fmt::Debug for GpuBvh {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("GpuBvh")
            .field("layout", &self.layout)
            .field("node_count", &self.node_count)
            .field("primitive_count", &self.primitive_count)
            .field("skipped_triangles", &self.skipped_triangles)
            .field("max_depth", &self.max_depth)
            .field("bounds", &self.bounds)
            .field("build_time", &self.build_time)
            .field("core_build_time", &self.core_build_time)
            .finish_non_exhaustive()
    }
}

// ---------------------------------------------------------------------------------------------
// Packing

/// The five `uvec4` of a CWBVH node: exactly the little-endian words of obvhs' `#[repr(C)]`
/// `CwBvhNode` (obvhs-0.4.0/src/cwbvh/node.rs):
/// - `[0] = (p.x, p.y, p.z as f32 bits, e[0] | e[1] << 8 | e[2] << 16 | imask << 24)`
/// - `[1] = (child_base_idx, primitive_base_idx, child_meta[0..4], child_meta[4..8])`
/// - `[2] = (child_min_x[0..4], child_min_x[4..8], child_max_x[0..4], child_max_x[4..8])`
/// - `[3]`, `[4]`: the same for y and z.
///
/// Byte `k` of a 4-byte group is child `k` (`k + 4` for the second word), bits `8k .. 8k+8`.
pub fn pack_cwbvh_node(n: &CwBvhNode) -> [[u32; 4]; CWBVH_NODE_UVEC4S] {
    let w = |b: &[u8]| u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
    let q = |lo: &[u8; 8], hi: &[u8; 8]| [w(&lo[0..4]), w(&lo[4..8]), w(&hi[0..4]), w(&hi[4..8])];
    [
        [
            n.p.x.to_bits(),
            n.p.y.to_bits(),
            n.p.z.to_bits(),
            n.e[0] as u32 | (n.e[1] as u32) << 8 | (n.e[2] as u32) << 16 | (n.imask as u32) << 24,
        ],
        [
            n.child_base_idx,
            n.primitive_base_idx,
            w(&n.child_meta[0..4]),
            w(&n.child_meta[4..8]),
        ],
        q(&n.child_min_x, &n.child_max_x),
        q(&n.child_min_y, &n.child_max_y),
        q(&n.child_min_z, &n.child_max_z),
    ]
}

fn pack_bvh2_node(n: &obvhs::bvh2::node::Bvh2Node) -> [[u32; 4]; BVH2_NODE_UVEC4S] {
    let a = n.aabb();
    [
        [a.min.x.to_bits(), a.min.y.to_bits(), a.min.z.to_bits(), n.prim_count],
        [a.max.x.to_bits(), a.max.y.to_bits(), a.max.z.to_bits(), n.first_index],
    ]
}

fn pack_triangle(v0: Vec3, v1: Vec3, v2: Vec3, id: u32) -> [[f32; 4]; TRIANGLE_VEC4S] {
    let e1 = v1 - v0;
    let e2 = v2 - v0;
    [
        [v0.x, v0.y, v0.z, f32::from_bits(id)],
        [e1.x, e1.y, e1.z, 0.0],
        [e2.x, e2.y, e2.z, 0.0],
    ]
}

/// Vertices of triangle `id` of `mesh`, or `None` if an index is out of range or a vertex is not
/// finite (such triangles are not put in the BVH).
pub fn mesh_triangle(mesh: &TriangleMesh, id: usize) -> Option<[Vec3; 3]> {
    let idx = mesh.indices.get(id)?;
    let v = [
        *mesh.positions.get(idx[0] as usize)?,
        *mesh.positions.get(idx[1] as usize)?,
        *mesh.positions.get(idx[2] as usize)?,
    ];
    v.iter().all(|p| p.is_finite()).then_some(v)
}

/// Build the BVH of `mesh` (obvhs `BvhBuildParams::medium_build()`, no spatial splits, so each
/// triangle appears exactly once) and flatten it.
pub fn build(mesh: &TriangleMesh, layout: BvhLayout) -> GpuBvh {
    build_with_params(mesh, layout, BvhBuildParams::medium_build())
}

/// [`build`] with explicit obvhs parameters (e.g. `BvhBuildParams::fast_build()` for quicker
/// builds of big meshes). With `pre_split`, a triangle may appear in several leaves (its packed
/// copy is then repeated in `triangles`); traversal results are unaffected.
pub fn build_with_params(mesh: &TriangleMesh, layout: BvhLayout, params: BvhBuildParams) -> GpuBvh {
    let start = Instant::now();
    let mut tris = Vec::with_capacity(mesh.indices.len());
    let mut ids = Vec::with_capacity(mesh.indices.len());
    let mut skipped = 0;
    for id in 0..mesh.indices.len() {
        match mesh_triangle(mesh, id) {
            Some([a, b, c]) if id < u32::MAX as usize => {
                tris.push(Triangle {
                    v0: a.into(),
                    v1: b.into(),
                    v2: c.into(),
                });
                ids.push(id as u32);
            }
            _ => skipped += 1,
        }
    }

    let mut core = Duration::ZERO;
    let mut bvh = GpuBvh {
        nodes: Vec::new(),
        triangles: Vec::new(),
        layout,
        node_count: 0,
        primitive_count: 0,
        skipped_triangles: skipped,
        max_depth: 0,
        bounds: [Vec3::ZERO; 2],
        build_time: Duration::ZERO,
        core_build_time: Duration::ZERO,
        inner: Inner::Empty,
    };
    if tris.is_empty() {
        match layout {
            BvhLayout::Cwbvh => bvh.nodes.extend([[0u32; 4]; CWBVH_NODE_UVEC4S]),
            BvhLayout::Bvh2 => {
                // A leaf root over the padding triangle (which can never be hit).
                bvh.nodes.extend([[0, 0, 0, 1], [0, 0, 0, 0]]);
            }
        }
        bvh.node_count = 1;
        bvh.triangles
            .extend(pack_triangle(Vec3::ZERO, Vec3::ZERO, Vec3::ZERO, NO_TRIANGLE));
    } else {
        let primitive_indices: Vec<u32>;
        match layout {
            BvhLayout::Cwbvh => {
                let cw = build_cwbvh_from_tris(&tris, params, &mut core);
                bvh.nodes.reserve(cw.nodes.len() * CWBVH_NODE_UVEC4S);
                for n in &cw.nodes {
                    bvh.nodes.extend(pack_cwbvh_node(n));
                }
                bvh.node_count = cw.nodes.len();
                bvh.max_depth = cwbvh_depth(&cw);
                bvh.bounds = [cw.total_aabb.min.into(), cw.total_aabb.max.into()];
                primitive_indices = cw.primitive_indices.clone();
                bvh.inner = Inner::Cwbvh(cw);
            }
            BvhLayout::Bvh2 => {
                let b2 = build_bvh2_from_tris(&tris, params, &mut core);
                bvh.nodes.reserve(b2.nodes.len() * BVH2_NODE_UVEC4S);
                for n in &b2.nodes {
                    bvh.nodes.extend(pack_bvh2_node(n));
                }
                bvh.node_count = b2.nodes.len();
                bvh.max_depth = bvh2_depth(&b2);
                let root = b2.nodes[0].aabb();
                bvh.bounds = [root.min.into(), root.max.into()];
                primitive_indices = b2.primitive_indices.clone();
                bvh.inner = Inner::Bvh2;
            }
        }
        bvh.triangles.reserve(primitive_indices.len() * TRIANGLE_VEC4S);
        for &local in &primitive_indices {
            let t = &tris[local as usize];
            bvh.triangles.extend(pack_triangle(
                t.v0.into(),
                t.v1.into(),
                t.v2.into(),
                ids[local as usize],
            ));
        }
        bvh.primitive_count = primitive_indices.len();
    }
    bvh.build_time = start.elapsed();
    bvh.core_build_time = core;
    bvh
}

fn cwbvh_depth(bvh: &CwBvh) -> u32 {
    let mut max = 0;
    let mut stack = vec![(0u32, 0u32)];
    while let Some((n, d)) = stack.pop() {
        max = max.max(d);
        let node = &bvh.nodes[n as usize];
        for c in 0..8 {
            if !node.is_leaf(c) {
                stack.push((node.child_node_index(c), d + 1));
            }
        }
    }
    max
}

fn bvh2_depth(bvh: &Bvh2) -> u32 {
    let mut max = 0;
    let mut stack = vec![(0u32, 0u32)];
    while let Some((n, d)) = stack.pop() {
        max = max.max(d);
        let node = &bvh.nodes[n as usize];
        if !node.is_leaf() {
            stack.push((node.first_index, d + 1));
            stack.push((node.first_index + 1, d + 1));
        }
    }
    max
}

// ---------------------------------------------------------------------------------------------
// Reference arithmetic (the GLSL is a line-by-line transcription: same operations, same order,
// no fused multiply-add in the triangle test)

#[inline(always)]
fn dot(a: Vec3, b: Vec3) -> f32 {
    a.x * b.x + a.y * b.y + a.z * b.z
}

#[inline(always)]
fn cross(a: Vec3, b: Vec3) -> Vec3 {
    Vec3::new(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x)
}

/// obvhs' `ray::safe_inverse`: `1/x`, or `±1/f32::EPSILON` (= ±2^23, sign of `x`'s sign bit)
/// when `|x| <= f32::EPSILON`.
#[inline(always)]
pub fn safe_inverse(x: f32) -> f32 {
    if x.abs() <= f32::EPSILON {
        x.signum() / f32::EPSILON
    } else {
        1.0 / x
    }
}

/// Möller–Trumbore ray/triangle test on the packed form `(v0, e1 = v1 − v0, e2 = v2 − v0)`.
/// Returns `(t, u, v)` for a hit with `tmin < t < tmax`, `u, v ≥ 0`, `u + v ≤ 1` (edges and
/// vertices count as inside, so a ray through a shared edge hits both triangles at the same
/// `t`). The inside decision is made on the undivided numerators against `|det|` (exact sign
/// logic, no division); `det == 0` (parallel or degenerate) never hits; NaNs never hit.
#[inline(always)]
pub fn intersect_triangle(
    origin: Vec3,
    dir: Vec3,
    v0: Vec3,
    e1: Vec3,
    e2: Vec3,
    tmin: f32,
    tmax: f32,
) -> Option<(f32, f32, f32)> {
    let pvec = cross(dir, e2);
    let det = dot(e1, pvec);
    let tvec = origin - v0;
    let qvec = cross(tvec, e1);
    let mut u_num = dot(tvec, pvec);
    let mut v_num = dot(dir, qvec);
    let mut t_num = dot(e2, qvec);
    let mut abs_det = det;
    if det < 0.0 {
        u_num = -u_num;
        v_num = -v_num;
        t_num = -t_num;
        abs_det = -det;
    }
    if !(abs_det > 0.0 && u_num >= 0.0 && v_num >= 0.0 && u_num + v_num <= abs_det) {
        return None;
    }
    let t = t_num / abs_det;
    if !(t > tmin && t < tmax) {
        return None;
    }
    Some((t, u_num / abs_det, v_num / abs_det))
}

/// Brute-force closest hit over all triangles of `mesh` in id order (ties: lowest id), skipping
/// the triangles `build` leaves out. Test reference.
pub fn closest_hit_brute_force(mesh: &TriangleMesh, origin: Vec3, dir: Vec3, tmin: f32, tmax: f32) -> Option<CpuHit> {
    let mut best: Option<CpuHit> = None;
    let mut t_best = tmax;
    for id in 0..mesh.indices.len() {
        let Some([a, b, c]) = mesh_triangle(mesh, id) else {
            continue;
        };
        if let Some((t, u, v)) = intersect_triangle(origin, dir, a, b - a, c - a, tmin, t_best) {
            t_best = t;
            best = Some(CpuHit {
                triangle: id as u32,
                t,
                u,
                v,
            });
        }
    }
    best
}

/// Ray octant word for obvhs' child ordering (`ray_get_octant_inv4`), taken from the sign of the
/// reciprocal direction (= the sign bit of the direction).
#[inline(always)]
fn octant_inv4(inv: Vec3) -> u32 {
    (if inv.x < 0.0 { 0 } else { 0x0404_0404 })
        | (if inv.y < 0.0 { 0 } else { 0x0202_0202 })
        | (if inv.z < 0.0 { 0 } else { 0x0101_0101 })
}

#[inline(always)]
fn max3(v: Vec3) -> f32 {
    v.x.max(v.y).max(v.z)
}

#[inline(always)]
fn min3(v: Vec3) -> f32 {
    v.x.min(v.y).min(v.z)
}

/// Relative rounding slack of the CWBVH child-box test (see [`cwbvh_hitmask`]): 2^-20.
pub const CWBVH_SLACK: f32 = 1.0 / 1_048_576.0;
/// Far-distance scale of the BVH2 box test, `1 + 2^-21` (> `1 + 2γ₃`, PBRT 4 §6.8.2): a ray
/// through a box face, edge or corner is never culled.
pub const BVH2_FAR_SCALE: f32 = 1.0 + 1.0 / 2_097_152.0;

/// Child hit mask of a packed CWBVH node, as obvhs' `CwBvhNode::intersect_ray_basic`
/// (obvhs-0.4.0/src/cwbvh/node.rs) but (a) on the packed words, 32 bits at a time (no 64-bit
/// integers in core GLSL), (b) the lower interval bound is the ray's `tmin` instead of obvhs'
/// fixed `EPSILON = 1e-4`, (c) near/far planes are chosen by the sign of the reciprocal
/// direction (obvhs uses `dir < 0`, which mis-handles `dir = -0.0`), (d) each child interval is
/// widened by `slack_scale · (max|adj_org| + 255·max|adj_inv|)` (obvhs: 0; [`CWBVH_SLACK`] in
/// use) so boundary-grazing rays are not culled. Bits 24..32: inner children by traversal
/// priority; bits 0..24: leaf primitives (unary count at the offset).
#[inline(always)]
fn cwbvh_hitmask(
    w: &[[u32; 4]; 5],
    origin: Vec3,
    inv: Vec3,
    tmin: f32,
    tmax: f32,
    oct_inv4: u32,
    slack_scale: f32,
) -> u32 {
    let p = Vec3::new(
        f32::from_bits(w[0][0]),
        f32::from_bits(w[0][1]),
        f32::from_bits(w[0][2]),
    );
    let e = Vec3::new(
        f32::from_bits((w[0][3] & 0xff) << 23),
        f32::from_bits(((w[0][3] >> 8) & 0xff) << 23),
        f32::from_bits(((w[0][3] >> 16) & 0xff) << 23),
    );
    let adj_inv = e * inv;
    let adj_org = (p - origin) * inv;
    // Rounding slack (t units): bounds the error of `q * adj_inv + adj_org` (and obvhs' up to
    // one-ulp non-conservative quantisation) so that a ray through a box face, edge or corner
    // is never culled. Applied outward to both interval ends.
    let slack = slack_scale * (max3(adj_org.abs()) + 255.0 * max3(adj_inv.abs()));
    let (nx, ny, nz) = (inv.x < 0.0, inv.y < 0.0, inv.z < 0.0);
    let mut hitmask = 0u32;
    for half in 0..2 {
        let meta4 = w[1][2 + half];
        let is_inner4 = (meta4 & (meta4 << 1)) & 0x1010_1010;
        let inner_mask4 = (is_inner4 >> 4).wrapping_mul(0xff);
        let bit_index4 = (meta4 ^ (oct_inv4 & inner_mask4)) & 0x1f1f_1f1f;
        let child_bits4 = (meta4 >> 5) & 0x0707_0707;
        for j in 0..4 {
            let s = 8 * j;
            let q = |word: u32| ((word >> s) & 0xff) as f32;
            let (lo_x, hi_x) = (q(w[2][half]), q(w[2][2 + half]));
            let (lo_y, hi_y) = (q(w[3][half]), q(w[3][2 + half]));
            let (lo_z, hi_z) = (q(w[4][half]), q(w[4][2 + half]));
            let (near_x, far_x) = if nx { (hi_x, lo_x) } else { (lo_x, hi_x) };
            let (near_y, far_y) = if ny { (hi_y, lo_y) } else { (lo_y, hi_y) };
            let (near_z, far_z) = if nz { (hi_z, lo_z) } else { (lo_z, hi_z) };
            let t0x = near_x * adj_inv.x + adj_org.x;
            let t0y = near_y * adj_inv.y + adj_org.y;
            let t0z = near_z * adj_inv.z + adj_org.z;
            let t1x = far_x * adj_inv.x + adj_org.x;
            let t1y = far_y * adj_inv.y + adj_org.y;
            let t1z = far_z * adj_inv.z + adj_org.z;
            let t0 = (t0x.max(t0y).max(t0z) - slack).max(tmin);
            let t1 = (t1x.min(t1y).min(t1z) + slack).min(tmax);
            if t0 <= t1 {
                hitmask |= ((child_bits4 >> s) & 0xff) << ((bit_index4 >> s) & 0xff);
            }
        }
    }
    hitmask
}

struct RayQ {
    o: Vec3,
    d: Vec3,
    inv: Vec3,
    tmin: f32,
    tmax: f32,
}

impl GpuBvh {
    #[inline(always)]
    fn primitive(&self, prim: usize) -> (Vec3, Vec3, Vec3, u32) {
        let t = &self.triangles[prim * TRIANGLE_VEC4S..prim * TRIANGLE_VEC4S + 3];
        (
            Vec3::new(t[0][0], t[0][1], t[0][2]),
            Vec3::new(t[1][0], t[1][1], t[1][2]),
            Vec3::new(t[2][0], t[2][1], t[2][2]),
            t[0][3].to_bits(),
        )
    }

    #[inline(always)]
    fn hit_primitive(&self, prim: usize, ray: &RayQ, tmax: f32) -> Option<CpuHit> {
        let (v0, e1, e2, id) = self.primitive(prim);
        intersect_triangle(ray.o, ray.d, v0, e1, e2, ray.tmin, tmax).map(|(t, u, v)| CpuHit { triangle: id, t, u, v })
    }

    /// obvhs' CWBVH traversal (the `traverse!` macro: octant-ordered groups, obvhs' 32-entry
    /// stack) with [`cwbvh_hitmask`] and [`intersect_triangle`] on the packed buffers.
    fn trace_cwbvh(&self, bvh: &CwBvh, ray: &RayQ, any: bool) -> Option<CpuHit> {
        let mut best = None;
        let mut tmax = ray.tmax;
        let mut state = bvh.new_traversal(Vec3A::from(ray.d));
        state.oct_inv4 = octant_inv4(ray.inv);
        let mut node;
        'trace: {
            obvhs::traverse!(
                bvh,
                node,
                state,
                cwbvh_hitmask(
                    &pack_cwbvh_node(node),
                    ray.o,
                    ray.inv,
                    ray.tmin,
                    tmax,
                    state.oct_inv4,
                    CWBVH_SLACK
                ),
                {
                    if let Some(hit) = self.hit_primitive(state.primitive_id as usize, ray, tmax) {
                        tmax = hit.t;
                        best = Some(hit);
                        if any {
                            break 'trace;
                        }
                    }
                }
            );
        }
        best
    }

    /// Slab test of packed BVH2 node `n`, as obvhs' `Aabb::intersect_ray`
    /// (obvhs-0.4.0/src/aabb.rs), except that the far distance is scaled by [`BVH2_FAR_SCALE`]
    /// and compared with the ray's `tmin` (obvhs: 0). Returns the entry distance, or infinity
    /// for a miss.
    #[inline(always)]
    fn bvh2_node_t(&self, n: u32, ray: &RayQ) -> f32 {
        let a = &self.nodes[n as usize * BVH2_NODE_UVEC4S];
        let b = &self.nodes[n as usize * BVH2_NODE_UVEC4S + 1];
        let lo = Vec3::new(f32::from_bits(a[0]), f32::from_bits(a[1]), f32::from_bits(a[2]));
        let hi = Vec3::new(f32::from_bits(b[0]), f32::from_bits(b[1]), f32::from_bits(b[2]));
        let t1 = (lo - ray.o) * ray.inv;
        let t2 = (hi - ray.o) * ray.inv;
        let t_near = max3(t1.min(t2));
        let t_far = min3(t1.max(t2)) * BVH2_FAR_SCALE;
        if t_far >= t_near && t_far >= ray.tmin {
            t_near
        } else {
            f32::INFINITY
        }
    }

    /// `(prim_count, first_index)` of packed BVH2 node `n`.
    #[inline(always)]
    fn bvh2_node_info(&self, n: u32) -> (u32, u32) {
        (
            self.nodes[n as usize * BVH2_NODE_UVEC4S][3],
            self.nodes[n as usize * BVH2_NODE_UVEC4S + 1][3],
        )
    }

    /// BVH2 traversal on the packed buffers: a transcription of obvhs'
    /// `Bvh2::ray_traverse_dynamic` (obvhs-0.4.0/src/bvh2/mod.rs: test both children, visit the
    /// nearer first, intersect leaves immediately, push the farther) with the robust slab test
    /// of [`Self::bvh2_node_t`] and the fixed GPU stack. Returns `true` from `leaf` to stop.
    fn trace_bvh2(&self, ray: &RayQ, any: bool) -> Option<CpuHit> {
        let mut best: Option<CpuHit> = None;
        let mut tmax = ray.tmax;
        // Intersect a leaf's primitives; true = stop traversal (any-hit found).
        let leaf = |first: u32, count: u32, tmax: &mut f32, best: &mut Option<CpuHit>| -> bool {
            for prim in first..first + count {
                if let Some(hit) = self.hit_primitive(prim as usize, ray, *tmax) {
                    *tmax = hit.t;
                    *best = Some(hit);
                    if any {
                        return true;
                    }
                }
            }
            false
        };
        if !(self.bvh2_node_t(0, ray) < tmax) {
            return None;
        }
        let (root_count, root_first) = self.bvh2_node_info(0);
        if root_count != 0 {
            leaf(root_first, root_count, &mut tmax, &mut best);
            return best;
        }
        let mut stack = [0u32; BVH2_STACK_SIZE];
        let mut sp = 0usize;
        let mut current = root_first;
        loop {
            let (mut near, mut far) = (current, current + 1);
            let mut t_near = self.bvh2_node_t(near, ray);
            let mut t_far = self.bvh2_node_t(far, ray);
            if t_near > t_far {
                std::mem::swap(&mut near, &mut far);
                std::mem::swap(&mut t_near, &mut t_far);
            }
            let (near_count, near_first) = self.bvh2_node_info(near);
            let (far_count, far_first) = self.bvh2_node_info(far);
            let mut go_near = t_near < tmax;
            if go_near && near_count != 0 {
                if leaf(near_first, near_count, &mut tmax, &mut best) {
                    return best;
                }
                go_near = false;
            }
            let mut go_far = t_far < tmax;
            if go_far && far_count != 0 {
                if leaf(far_first, far_count, &mut tmax, &mut best) {
                    return best;
                }
                go_far = false;
            }
            match (go_near, go_far) {
                (true, true) => {
                    current = near_first;
                    stack[sp] = far_first;
                    sp = (sp + 1).min(BVH2_STACK_SIZE - 1);
                }
                (true, false) => current = near_first,
                (false, true) => current = far_first,
                (false, false) => {
                    if sp == 0 {
                        return best;
                    }
                    sp -= 1;
                    current = stack[sp];
                }
            }
        }
    }

    fn trace(&self, origin: Vec3, dir: Vec3, tmin: f32, tmax: f32, any: bool) -> Option<CpuHit> {
        let ray = RayQ {
            o: origin,
            d: dir,
            inv: Vec3::new(safe_inverse(dir.x), safe_inverse(dir.y), safe_inverse(dir.z)),
            tmin,
            tmax,
        };
        match &self.inner {
            Inner::Empty => None,
            Inner::Cwbvh(b) => self.trace_cwbvh(b, &ray, any),
            Inner::Bvh2 => self.trace_bvh2(&ray, any),
        }
    }

    /// CPU reference closest hit: `(original triangle id, t)`. `mesh` must be the mesh the BVH
    /// was built from (only checked in debug builds).
    pub fn closest_hit_cpu(
        &self,
        mesh: &TriangleMesh,
        origin: Vec3,
        dir: Vec3,
        tmin: f32,
        tmax: f32,
    ) -> Option<(u32, f32)> {
        debug_assert_eq!(mesh.indices.len(), self.primitive_count + self.skipped_triangles);
        self.trace(origin, dir, tmin, tmax, false).map(|h| (h.triangle, h.t))
    }

    /// CPU reference closest hit with barycentrics (what GPU `trace_closest` returns).
    pub fn closest_hit_cpu_full(&self, origin: Vec3, dir: Vec3, tmin: f32, tmax: f32) -> Option<CpuHit> {
        self.trace(origin, dir, tmin, tmax, false)
    }

    /// CPU reference occlusion test: is any triangle hit with `tmin < t < tmax`?
    pub fn any_hit_cpu(&self, mesh: &TriangleMesh, origin: Vec3, dir: Vec3, tmin: f32, tmax: f32) -> bool {
        debug_assert_eq!(mesh.indices.len(), self.primitive_count + self.skipped_triangles);
        self.trace(origin, dir, tmin, tmax, true).is_some()
    }

    /// `uvec4`s per node for this layout.
    pub fn node_stride_uvec4(&self) -> usize {
        match self.layout {
            BvhLayout::Cwbvh => CWBVH_NODE_UVEC4S,
            BvhLayout::Bvh2 => BVH2_NODE_UVEC4S,
        }
    }

    /// Whether the traversal stack is deep enough for this tree.
    pub fn fits_traversal_stack(&self) -> bool {
        let size = match self.layout {
            BvhLayout::Cwbvh => CWBVH_STACK_SIZE,
            BvhLayout::Bvh2 => BVH2_STACK_SIZE,
        };
        (self.max_depth as usize) < size - 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    /// Small deterministic PRNG (xorshift64*).
    struct Rng(u64);
    impl Rng {
        fn next_u32(&mut self) -> u32 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 32) as u32
        }
        fn f(&mut self) -> f32 {
            (self.next_u32() >> 8) as f32 / (1u32 << 24) as f32
        }
        fn range(&mut self, a: f32, b: f32) -> f32 {
            a + (b - a) * self.f()
        }
        fn dir(&mut self) -> Vec3 {
            loop {
                let v = Vec3::new(self.range(-1.0, 1.0), self.range(-1.0, 1.0), self.range(-1.0, 1.0));
                let l = v.length();
                if l > 0.01 && l <= 1.0 {
                    return v / l;
                }
            }
        }
    }

    fn mesh_from(positions: Vec<Vec3>, indices: Vec<[u32; 3]>) -> TriangleMesh {
        let material = vec![0; indices.len()];
        TriangleMesh {
            positions,
            normals: Vec::new(),
            uvs: Vec::new(),
            indices,
            material,
        }
    }

    pub(crate) fn icosphere(subdivisions: u32, radius: f32, center: Vec3) -> TriangleMesh {
        let t = (1.0 + 5.0f32.sqrt()) / 2.0;
        let mut pos: Vec<Vec3> = [
            (-1.0, t, 0.0),
            (1.0, t, 0.0),
            (-1.0, -t, 0.0),
            (1.0, -t, 0.0),
            (0.0, -1.0, t),
            (0.0, 1.0, t),
            (0.0, -1.0, -t),
            (0.0, 1.0, -t),
            (t, 0.0, -1.0),
            (t, 0.0, 1.0),
            (-t, 0.0, -1.0),
            (-t, 0.0, 1.0),
        ]
        .iter()
        .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
        .collect();
        let mut idx: Vec<[u32; 3]> = vec![
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ];
        for _ in 0..subdivisions {
            let mut cache: HashMap<(u32, u32), u32> = HashMap::new();
            let mut mid = |a: u32, b: u32, pos: &mut Vec<Vec3>| -> u32 {
                let key = (a.min(b), a.max(b));
                *cache.entry(key).or_insert_with(|| {
                    pos.push(((pos[a as usize] + pos[b as usize]) * 0.5).normalize());
                    pos.len() as u32 - 1
                })
            };
            let mut next = Vec::with_capacity(idx.len() * 4);
            for [a, b, c] in idx {
                let ab = mid(a, b, &mut pos);
                let bc = mid(b, c, &mut pos);
                let ca = mid(c, a, &mut pos);
                next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
            }
            idx = next;
        }
        mesh_from(pos.into_iter().map(|p| p * radius + center).collect(), idx)
    }

    fn random_soup(n: usize, seed: u64, extent: f32, size: f32) -> TriangleMesh {
        let mut rng = Rng(seed);
        let mut pos = Vec::with_capacity(3 * n);
        for _ in 0..n {
            let c = Vec3::new(
                rng.range(-extent, extent),
                rng.range(-extent, extent),
                rng.range(-extent, extent),
            );
            for _ in 0..3 {
                pos.push(c + Vec3::new(rng.range(-size, size), rng.range(-size, size), rng.range(-size, size)));
            }
        }
        let idx = (0..n as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
        mesh_from(pos, idx)
    }

    /// A closed unit box of axis-aligned quads (12 triangles, shared edges and exact ties along
    /// the diagonals), plus a floor quad and two coplanar overlapping quads.
    fn box_scene() -> TriangleMesh {
        let mut pos = Vec::new();
        let mut idx = Vec::new();
        let mut quad = |a: Vec3, b: Vec3, c: Vec3, d: Vec3| {
            let base = pos.len() as u32;
            pos.extend([a, b, c, d]);
            idx.push([base, base + 1, base + 2]);
            idx.push([base, base + 2, base + 3]);
        };
        let v = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
        quad(v(0., 0., 0.), v(1., 0., 0.), v(1., 0., 1.), v(0., 0., 1.));
        quad(v(0., 1., 0.), v(0., 1., 1.), v(1., 1., 1.), v(1., 1., 0.));
        quad(v(0., 0., 0.), v(0., 1., 0.), v(1., 1., 0.), v(1., 0., 0.));
        quad(v(0., 0., 1.), v(1., 0., 1.), v(1., 1., 1.), v(0., 1., 1.));
        quad(v(0., 0., 0.), v(0., 0., 1.), v(0., 1., 1.), v(0., 1., 0.));
        quad(v(1., 0., 0.), v(1., 1., 0.), v(1., 1., 1.), v(1., 0., 1.));
        quad(v(-3., -0.5, -3.), v(3., -0.5, -3.), v(3., -0.5, 3.), v(-3., -0.5, 3.));
        quad(v(0.2, 0.5, 0.2), v(0.8, 0.5, 0.2), v(0.8, 0.5, 0.8), v(0.2, 0.5, 0.8));
        quad(v(0.3, 0.5, 0.3), v(0.9, 0.5, 0.3), v(0.9, 0.5, 0.9), v(0.3, 0.5, 0.9));
        mesh_from(pos, idx)
    }

    /// Compare BVH traversal against brute force for many random rays; returns (hits, exact
    /// ties, near ties).
    fn check_against_brute_force(mesh: &TriangleMesh, rays: usize, seed: u64) -> (usize, usize, usize) {
        let mut rng = Rng(seed);
        let mut lo = Vec3::splat(f32::MAX);
        let mut hi = Vec3::splat(f32::MIN);
        for p in &mesh.positions {
            if p.is_finite() {
                lo = lo.min(*p);
                hi = hi.max(*p);
            }
        }
        if lo.x > hi.x {
            lo = Vec3::splat(-1.0);
            hi = Vec3::splat(1.0);
        }
        let margin = (hi - lo).max_element() * 0.3 + 0.1;
        let (lo, hi) = (lo - margin, hi + margin);
        let bvhs = [build(mesh, BvhLayout::Cwbvh), build(mesh, BvhLayout::Bvh2)];
        let (mut hits, mut ties, mut near_ties) = (0, 0, 0);
        for i in 0..rays {
            let o = Vec3::new(rng.range(lo.x, hi.x), rng.range(lo.y, hi.y), rng.range(lo.z, hi.z));
            let mut d = match i % 8 {
                // aim at a vertex (exercises edges/vertices and shared-edge ties)
                0 if !mesh.positions.is_empty() => {
                    let p = mesh.positions[rng.next_u32() as usize % mesh.positions.len()];
                    if p.is_finite() {
                        p - o
                    } else {
                        rng.dir()
                    }
                }
                // axis-aligned directions, with both signed zeros
                1 => {
                    let mut d = Vec3::ZERO;
                    d[(rng.next_u32() % 3) as usize] = if rng.f() < 0.5 { -1.0 } else { 1.0 };
                    for k in 0..3 {
                        if d[k] == 0.0 && rng.f() < 0.5 {
                            d[k] = -0.0;
                        }
                    }
                    d
                }
                2 => rng.dir() * 37.0, // unnormalised
                _ => rng.dir(),
            };
            if d == Vec3::ZERO {
                d = Vec3::X;
            }
            let tmin = if i % 3 == 0 { 0.0 } else { 1e-3 };
            let tmax = if i % 5 == 0 {
                rng.range(0.0, margin * 4.0)
            } else {
                f32::INFINITY
            };
            let brute = closest_hit_brute_force(mesh, o, d, tmin, tmax);
            for bvh in &bvhs {
                let got = bvh.closest_hit_cpu_full(o, d, tmin, tmax);
                let any = bvh.any_hit_cpu(mesh, o, d, tmin, tmax);
                assert_eq!(
                    any,
                    brute.is_some(),
                    "{:?} any-hit mismatch ray {i}: o={o} d={d}",
                    bvh.layout
                );
                match (brute, got) {
                    (None, None) => {}
                    (Some(b), Some(g)) => {
                        if b.t != g.t {
                            // A near-tie: another triangle hit within a few ulps of the closest
                            // one; rounding in the box test may cull the (marginally) nearer
                            // box once the other triangle set tmax. Allowed: BVH's t ≥ the
                            // brute-force minimum, within 4 ulps, and its triangle really hits
                            // there. Rays aimed exactly at a vertex may graze a neighbour, whose
                            // Möller–Trumbore t is then ill-conditioned (seen: 5e-6 relative,
                            // hit point outside the triangle's own box): 1e-5 relative there.
                            let close = if i % 8 == 0 {
                                g.t - b.t <= 1e-5 * b.t.abs()
                            } else {
                                g.t.to_bits() - b.t.to_bits() <= 4
                            };
                            assert!(
                                g.t > b.t && close,
                                "{:?} t mismatch ray {i}: o={o} d={d} brute {b:?} vs bvh {g:?}",
                                bvh.layout
                            );
                            let [a, bb, c] = mesh_triangle(mesh, g.triangle as usize).unwrap();
                            let alt = intersect_triangle(o, d, a, bb - a, c - a, tmin, tmax).unwrap();
                            assert_eq!(alt.0.to_bits(), g.t.to_bits());
                            near_ties += 1;
                        } else if b.triangle != g.triangle {
                            // A tie: the BVH's triangle must hit at exactly the same t.
                            let [a, bb, c] = mesh_triangle(mesh, g.triangle as usize).unwrap();
                            let alt = intersect_triangle(o, d, a, bb - a, c - a, tmin, tmax).unwrap();
                            assert_eq!(alt.0.to_bits(), g.t.to_bits());
                            assert_eq!((alt.1, alt.2), (g.u, g.v));
                            ties += 1;
                        } else {
                            assert_eq!((b.u, b.v), (g.u, g.v));
                        }
                        assert_eq!(bvh.closest_hit_cpu(mesh, o, d, tmin, tmax), Some((g.triangle, g.t)));
                        hits += 1;
                    }
                    _ => panic!(
                        "{:?} hit mismatch ray {i}: o={o} d={d} tmin={tmin} tmax={tmax}: brute {brute:?} bvh {got:?}",
                        bvh.layout
                    ),
                }
            }
        }
        (hits, ties, near_ties)
    }

    fn check_buffers(mesh: &TriangleMesh, bvh: &GpuBvh) {
        assert_eq!(bvh.nodes.len(), bvh.node_count * bvh.node_stride_uvec4());
        let valid = (0..mesh.indices.len())
            .filter(|&i| mesh_triangle(mesh, i).is_some())
            .count();
        assert_eq!(bvh.primitive_count, valid);
        assert_eq!(bvh.skipped_triangles, mesh.indices.len() - valid);
        assert_eq!(bvh.triangles.len(), bvh.primitive_count.max(1) * 3);
        let mut seen = vec![false; mesh.indices.len()];
        for p in 0..bvh.primitive_count {
            let (v0, e1, e2, id) = bvh.primitive(p);
            assert!(!seen[id as usize], "triangle {id} twice");
            seen[id as usize] = true;
            let [a, b, c] = mesh_triangle(mesh, id as usize).unwrap();
            assert_eq!((v0, e1, e2), (a, b - a, c - a));
            assert_eq!(bvh.triangles[3 * p + 1][3], 0.0);
        }
        assert!(bvh.fits_traversal_stack(), "depth {}", bvh.max_depth);
        if bvh.layout == BvhLayout::Cwbvh {
            for n in bvh.nodes.chunks(5) {
                assert!((n[1][0] as usize) <= bvh.node_count);
                assert!((n[1][1] as usize) <= bvh.primitive_count.max(1));
            }
        }
    }

    #[test]
    fn cwbvh_packing_matches_repr_c_bytes() {
        let mesh = icosphere(2, 1.0, Vec3::ZERO);
        let Inner::Cwbvh(cw) = build(&mesh, BvhLayout::Cwbvh).inner else {
            panic!()
        };
        assert_eq!(std::mem::size_of::<CwBvhNode>(), 80);
        for n in &cw.nodes {
            // SAFETY: CwBvhNode is repr(C), Pod, 80 bytes without padding.
            let raw: [u32; 20] = unsafe { std::mem::transmute(*n) };
            let packed = pack_cwbvh_node(n);
            assert_eq!(raw.as_slice(), packed.as_flattened());
        }
    }

    #[test]
    fn hitmask_matches_obvhs_node_test() {
        // With tmin = obvhs' EPSILON and no zero direction components, the 32-bit-half
        // transcription must give obvhs' exact child masks (both its scalar and SIMD paths).
        let mesh = random_soup(3000, 7, 5.0, 0.4);
        let Inner::Cwbvh(cw) = build(&mesh, BvhLayout::Cwbvh).inner else {
            panic!()
        };
        let mut rng = Rng(99);
        let mut nonzero = 0;
        for _ in 0..20_000 {
            let n = &cw.nodes[rng.next_u32() as usize % cw.nodes.len()];
            let o = Vec3::new(rng.range(-6.0, 6.0), rng.range(-6.0, 6.0), rng.range(-6.0, 6.0));
            let extent = n.compute_extent();
            let target = Vec3::from(n.p)
                + Vec3::from(extent) * Vec3::new(rng.range(0.0, 255.0), rng.range(0.0, 255.0), rng.range(0.0, 255.0));
            let d = (target - o).normalize();
            let tmax = if rng.f() < 0.3 {
                rng.range(0.0, 10.0)
            } else {
                f32::INFINITY
            };
            let ray = obvhs::ray::Ray::new(o.into(), d.into(), 0.0, tmax);
            let inv = Vec3::new(safe_inverse(d.x), safe_inverse(d.y), safe_inverse(d.z));
            let oct = octant_inv4(inv);
            let mine = cwbvh_hitmask(&pack_cwbvh_node(n), o, inv, 1e-4, tmax, oct, 0.0);
            assert_eq!(mine, n.intersect_ray_basic(&ray, oct));
            assert_eq!(mine, n.intersect_ray(&ray, oct));
            nonzero += (mine != 0) as usize;
        }
        assert!(nonzero > 5000, "{nonzero}");
    }

    #[test]
    fn traversal_matches_brute_force() {
        let meshes = [
            ("box", box_scene(), 20_000),
            ("soup", random_soup(400, 1, 2.0, 0.7), 10_000),
            ("icosphere", icosphere(3, 1.0, Vec3::new(0.5, -0.25, 2.0)), 10_000),
            (
                "tiny-far",
                random_soup(200, 5, 1e-3, 3e-4).clone_offset(Vec3::splat(1e4)),
                5_000,
            ),
        ];
        for (name, mesh, rays) in meshes {
            for b in [build(&mesh, BvhLayout::Cwbvh), build(&mesh, BvhLayout::Bvh2)] {
                check_buffers(&mesh, &b);
            }
            let (hits, ties, near) = check_against_brute_force(&mesh, rays, 1234);
            println!("{name}: {hits} hits, {ties} exact ties, {near} near ties (of {rays} rays x 2 layouts)");
            assert!(
                hits > rays / 10,
                "{name}: too few hits ({hits}) to be a meaningful test"
            );
        }
    }

    trait Offset {
        fn clone_offset(self, by: Vec3) -> Self;
    }
    impl Offset for TriangleMesh {
        fn clone_offset(mut self, by: Vec3) -> Self {
            self.positions.iter_mut().for_each(|p| *p += by);
            self
        }
    }

    #[test]
    fn edge_cases_empty_single_invalid() {
        let empty = TriangleMesh::default();
        for layout in [BvhLayout::Cwbvh, BvhLayout::Bvh2] {
            let b = build(&empty, layout);
            assert_eq!(b.primitive_count, 0);
            assert_eq!(b.node_count, 1);
            assert_eq!(b.nodes.len(), b.node_stride_uvec4());
            assert_eq!(b.triangles.len(), 3);
            assert_eq!(b.triangles[0][3].to_bits(), NO_TRIANGLE);
            assert_eq!(b.closest_hit_cpu(&empty, Vec3::ZERO, Vec3::X, 0.0, f32::INFINITY), None);
            assert!(!b.any_hit_cpu(&empty, Vec3::ZERO, Vec3::X, 0.0, f32::INFINITY));
        }

        let single = mesh_from(
            vec![Vec3::new(0., 0., 1.), Vec3::new(1., 0., 1.), Vec3::new(0., 1., 1.)],
            vec![[0, 1, 2]],
        );
        for layout in [BvhLayout::Cwbvh, BvhLayout::Bvh2] {
            let b = build(&single, layout);
            check_buffers(&single, &b);
            let h = b
                .closest_hit_cpu_full(Vec3::new(0.25, 0.5, 0.0), Vec3::Z, 0.0, f32::INFINITY)
                .unwrap();
            assert_eq!((h.triangle, h.t, h.u, h.v), (0, 1.0, 0.25, 0.5));
            // tmin / tmax are strict.
            assert!(b
                .closest_hit_cpu_full(Vec3::new(0.25, 0.5, 0.0), Vec3::Z, 1.0, f32::INFINITY)
                .is_none());
            assert!(b
                .closest_hit_cpu_full(Vec3::new(0.25, 0.5, 0.0), Vec3::Z, 0.0, 1.0)
                .is_none());
            assert!(b
                .closest_hit_cpu_full(Vec3::new(0.25, 0.5, 0.0), -Vec3::Z, 0.0, f32::INFINITY)
                .is_none());
        }

        // Out-of-range index, NaN and infinite vertices, a degenerate triangle: skipped or never hit.
        let mut m = box_scene();
        let n = m.positions.len() as u32;
        m.positions.push(Vec3::new(f32::NAN, 0.0, 0.0));
        m.positions.push(Vec3::new(0.0, f32::INFINITY, 0.0));
        m.indices.push([0, 1, n + 5]);
        m.indices.push([0, 1, n]);
        m.indices.push([n + 1, 1, 2]);
        m.indices.push([0, 0, 1]);
        m.material.resize(m.indices.len(), 0);
        for layout in [BvhLayout::Cwbvh, BvhLayout::Bvh2] {
            let b = build(&m, layout);
            assert_eq!(b.skipped_triangles, 3);
            check_buffers(&m, &b);
        }
        check_against_brute_force(&m, 3000, 77);
    }

    #[test]
    fn glsl_constants_agree() {
        let cw = include_str!("../../glsl/bvh/traverse_cwbvh.glsl");
        let b2 = include_str!("../../glsl/bvh/traverse_bvh2.glsl");
        let define = |s: &str, name: &str| -> f32 {
            let line = s.lines().find(|l| l.starts_with(&format!("#define {name} "))).unwrap();
            line.split_whitespace().nth(2).unwrap().parse().unwrap()
        };
        assert_eq!(define(cw, "GLINT_CWBVH_SLACK"), CWBVH_SLACK);
        assert_eq!(define(b2, "GLINT_BVH2_FAR_SCALE"), BVH2_FAR_SCALE);
        assert_eq!(define(cw, "GLINT_CWBVH_STACK_SIZE") as usize, CWBVH_STACK_SIZE);
        assert_eq!(define(b2, "GLINT_BVH2_STACK_SIZE") as usize, BVH2_STACK_SIZE);
        assert_eq!(f32::from_bits(0x4b00_0000), 1.0 / f32::EPSILON);
    }

    /// `cargo test --release -- --ignored --nocapture bvh_build_benchmark`
    #[test]
    #[ignore]
    fn bvh_build_benchmark() {
        let sphere = icosphere(8, 1.0, Vec3::ZERO); // 1,310,720 triangles
        let soup = random_soup(1_000_000, 42, 10.0, 0.05);
        for (name, mesh) in [("icosphere(8)", &sphere), ("random soup", &soup)] {
            for layout in [BvhLayout::Cwbvh, BvhLayout::Bvh2] {
                let _warm = build(&mesh, layout);
                let fast = build_with_params(mesh, layout, BvhBuildParams::fast_build());
                println!(
                    "{name:>13} {layout:?} fast_build: {:.1} ms total, {:.1} ms obvhs core",
                    fast.build_time.as_secs_f64() * 1e3,
                    fast.core_build_time.as_secs_f64() * 1e3
                );
                drop(fast);
                let b = build(&mesh, layout);
                let mut rng = Rng(3);
                let rays = 200_000;
                let t0 = Instant::now();
                let mut hits = 0;
                for _ in 0..rays {
                    let o = Vec3::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0), rng.range(-3.0, 3.0));
                    let d = rng.dir();
                    hits += b.closest_hit_cpu(mesh, o, d, 0.0, f32::INFINITY).is_some() as u32;
                }
                let rate = rays as f64 / t0.elapsed().as_secs_f64() / 1e6;
                println!(
                    "{name:>13} {:>8} tris {layout:?}: medium_build {:>7.1} ms ({:.1} ms obvhs core), {} nodes, depth {}, \
                     buffers {:.1} MB nodes + {:.1} MB tris; CPU closest-hit {rate:.2} Mrays/s (1 thread, {hits} hits)",
                    mesh.indices.len(),
                    b.build_time.as_secs_f64() * 1e3,
                    b.core_build_time.as_secs_f64() * 1e3,
                    b.node_count,
                    b.max_depth,
                    (b.nodes.len() * 16) as f64 / 1e6,
                    (b.triangles.len() * 16) as f64 / 1e6,
                );
            }
        }
    }
}
