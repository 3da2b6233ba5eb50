//! Procedural shapes in their local frame. Every triangle is counter-clockwise seen from
//! the side its shading normals point to, so geometric and shading normals agree.

use glam::Vec3;
use std::collections::HashMap;
use std::f32::consts::PI;

/// An indexed triangle mesh with one shading normal per vertex.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Geometry {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub indices: Vec<[u32; 3]>,
    /// Texture coordinates per vertex, or empty (model::UvTexture).
    pub uvs: Vec<glam::Vec2>,
}

impl Geometry {
    /// Total surface area.
    pub fn area(&self) -> f64 {
        self.indices.iter().map(|t| triangle_area(&self.positions, t)).sum()
    }

    /// Reverse the winding and negate the normals (outside ↔ inside).
    pub fn flip(&mut self) {
        for t in &mut self.indices {
            t.swap(1, 2);
        }
        for n in &mut self.normals {
            *n = -*n;
        }
    }

    fn push_vertex(&mut self, p: Vec3, n: Vec3) -> u32 {
        self.positions.push(p);
        self.normals.push(n);
        (self.positions.len() - 1) as u32
    }

    /// Append a planar quad a, b, c, d (counter-clockwise seen from `n`).
    fn push_quad(&mut self, corners: [Vec3; 4], n: Vec3) {
        let i = corners.map(|p| self.push_vertex(p, n));
        self.indices.push([i[0], i[1], i[2]]);
        self.indices.push([i[0], i[2], i[3]]);
    }
}

/// (b − a) × (c − a) of triangle `t`: twice its area along its geometric normal.
/// Twice the area vector of triangle `t`, in f64 (in f32 its squared length leaves the range
/// for edges beyond ~4e9 m or below ~1e-10 m).
pub fn tri_cross64(p: &[Vec3], t: &[u32; 3]) -> glam::DVec3 {
    let [a, b, c] = t.map(|i| p[i as usize].as_dvec3());
    (b - a).cross(c - a)
}

/// Area of triangle `t` (m²), computed in f64.
pub fn triangle_area(p: &[Vec3], t: &[u32; 3]) -> f64 {
    0.5 * tri_cross64(p, t).length()
}

pub fn tri_cross(p: &[Vec3], t: &[u32; 3]) -> Vec3 {
    let (a, b, c) = (p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]);
    (b - a).cross(c - a)
}

/// A `w` × `h` rectangle centred at the origin in the XY plane, normal +Z; texture coordinates
/// (0, 0) at (−w/2, −h/2) to (1, 1) at (w/2, h/2) (Mitsuba's `rectangle`).
pub fn quad(w: f32, h: f32) -> Geometry {
    let (x, y) = (0.5 * w, 0.5 * h);
    let mut g = Geometry::default();
    g.push_quad(
        [
            Vec3::new(-x, -y, 0.0),
            Vec3::new(x, -y, 0.0),
            Vec3::new(x, y, 0.0),
            Vec3::new(-x, y, 0.0),
        ],
        Vec3::Z,
    );
    g.uvs = g
        .positions
        .iter()
        .map(|p| glam::Vec2::new(if p.x > 0.0 { 1.0 } else { 0.0 }, if p.y > 0.0 { 1.0 } else { 0.0 }))
        .collect();
    g
}

/// A disk of `radius` in the XY plane, normal +Z, as a fan of `segments` triangles.
pub fn disk(radius: f32, segments: u32) -> Geometry {
    annulus(0.0, radius, segments)
}

/// Triangulates a convex polygon (vertex indices in counter-clockwise order) into n − 2
/// triangles of the same winding, without a centre vertex: one triangle between three
/// equally spaced vertices, then each remaining arc split at its middle vertex, recursively.
/// A fan from one vertex (or the centre) makes n slivers whose bounding boxes all overlap
/// at that vertex, on which BVH builders cluster in quadratic time (a 65536-segment disk took
/// 9 s, 262144 segments 166 s); here the boxes nest like the arcs and the build is linear.
pub fn convex_polygon_triangles(ring: &[u32]) -> Vec<[u32; 3]> {
    let n = ring.len();
    let mut out = Vec::with_capacity(n.saturating_sub(2));
    if n < 3 {
        return out;
    }
    let (a, b) = (n / 3, (2 * n) / 3);
    let b = b.max(a + 1);
    out.push([ring[0], ring[a], ring[b]]);
    // Arcs (i, j) of polygon positions, j − i ≥ 2; position n is vertex 0 again.
    let mut arcs = vec![(0, a), (a, b), (b, n)];
    while let Some((i, j)) = arcs.pop() {
        if j - i < 2 {
            continue;
        }
        let m = (i + j) / 2;
        out.push([ring[i], ring[m], ring[j % n]]);
        arcs.push((i, m));
        arcs.push((m, j));
    }
    out
}

/// A ring between `inner` and `outer` radius in the local XY plane, normal +Z (`inner` = 0
/// gives a disk, triangulated by `convex_polygon_triangles`).
pub fn annulus(inner: f32, outer: f32, segments: u32) -> Geometry {
    let mut g = Geometry::default();
    let at = |r: f32, i: u32| {
        let a = 2.0 * PI * i as f32 / segments as f32;
        Vec3::new(r * a.cos(), r * a.sin(), 0.0)
    };
    if inner <= 0.0 {
        let ring: Vec<u32> = (0..segments).map(|i| g.push_vertex(at(outer, i), Vec3::Z)).collect();
        g.indices.extend(convex_polygon_triangles(&ring));
        return g;
    }
    for i in 0..segments {
        g.push_vertex(at(inner, i), Vec3::Z);
        g.push_vertex(at(outer, i), Vec3::Z);
    }
    for i in 0..segments {
        let j = (i + 1) % segments;
        let (a, b, c, d) = (2 * i, 2 * i + 1, 2 * j + 1, 2 * j);
        g.indices.push([a, b, c]);
        g.indices.push([a, c, d]);
    }
    g
}

/// An axis-aligned box of `size` centred at the origin, flat faces, normals outward.
pub fn cuboid(size: Vec3) -> Geometry {
    let h = 0.5 * size;
    let mut g = Geometry::default();
    // For each face normal n, pick in-plane axes u, v with u × v = n.
    for n in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z] {
        let u = if n.x != 0.0 {
            Vec3::Y * n.x
        } else if n.y != 0.0 {
            Vec3::Z * n.y
        } else {
            Vec3::X * n.z
        };
        let v = n.cross(u);
        let c = n * h;
        let (u, v) = (u * h, v * h);
        g.push_quad([c - u - v, c + u - v, c + u + v, c - u + v], n);
    }
    g
}

/// An icosphere of `radius`: an icosahedron subdivided `level` times (20·4^level triangles),
/// vertices on the sphere, smooth normals.
pub fn icosphere(radius: f32, level: u32) -> Geometry {
    let t = (1.0 + 5.0f32.sqrt()) / 2.0;
    #[rustfmt::skip]
    let mut pos: Vec<Vec3> = [
        [-1.0, t, 0.0], [1.0, t, 0.0], [-1.0, -t, 0.0], [1.0, -t, 0.0],
        [0.0, -1.0, t], [0.0, 1.0, t], [0.0, -1.0, -t], [0.0, 1.0, -t],
        [t, 0.0, -1.0], [t, 0.0, 1.0], [-t, 0.0, -1.0], [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|p| Vec3::from_array(*p).normalize())
    .collect();
    #[rustfmt::skip]
    let mut tris: Vec<[u32; 3]> = vec![
        [0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11],
        [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8],
        [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9],
        [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1],
    ];
    for _ in 0..level {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::with_capacity(tris.len() * 3 / 2);
        let mut midpoint = |a: u32, b: u32, pos: &mut Vec<Vec3>| -> u32 {
            let key = (a.min(b), a.max(b));
            *mid.entry(key).or_insert_with(|| {
                pos.push((pos[a as usize] + pos[b as usize]).normalize());
                (pos.len() - 1) as u32
            })
        };
        let mut next = Vec::with_capacity(tris.len() * 4);
        for [a, b, c] in tris {
            let ab = midpoint(a, b, &mut pos);
            let bc = midpoint(b, c, &mut pos);
            let ca = midpoint(c, a, &mut pos);
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        tris = next;
    }
    Geometry {
        normals: pos.clone(),
        positions: pos.iter().map(|p| *p * radius).collect(),
        indices: tris,
        uvs: Vec::new(),
    }
}

/// A lumpy rock: an icosphere of `radius` and subdivision `level` whose vertices are displaced
/// radially by radius × displacement × fbm(2.5 d̂) (the value noise of
/// bsdf_tables::thickness_noise, 4 octaves, a fixed pattern), with smooth normals from the
/// area-weighted face normals. |displacement| < 0.5 keeps the surface star-shaped about the
/// centre, so every triangle stays counter-clockwise seen from outside.
pub fn rock(radius: f32, level: u32, displacement: f32) -> Geometry {
    let mut g = icosphere(1.0, level);
    for p in &mut g.positions {
        let d = *p;
        let x = [2.5 * d.x + 11.3, 2.5 * d.y - 3.7, 2.5 * d.z + 5.9];
        *p = d * radius * (1.0 + displacement * crate::bsdf_tables::thickness_noise::fbm(x, 4));
    }
    let mut normals = vec![Vec3::ZERO; g.positions.len()];
    for t in &g.indices {
        let c = tri_cross(&g.positions, t);
        for &i in t {
            normals[i as usize] += c;
        }
    }
    g.normals = normals.into_iter().map(|n| n.normalize_or_zero()).collect();
    g
}

/// A cylinder of `radius` and `height` along Y, centred at the origin, `segments` around,
/// smooth side normals, optional flat caps.
pub fn cylinder(radius: f32, height: f32, segments: u32, capped: bool) -> Geometry {
    let mut g = Geometry::default();
    let hy = 0.5 * height;
    // Angle θ measured from +Z toward +X: a point is (r sin θ, y, r cos θ).
    let dir = |i: u32| {
        let a = 2.0 * PI * (i % segments) as f32 / segments as f32;
        Vec3::new(a.sin(), 0.0, a.cos())
    };
    let base = g.positions.len() as u32;
    for i in 0..segments {
        let n = dir(i);
        g.push_vertex(n * radius - Vec3::Y * hy, n);
        g.push_vertex(n * radius + Vec3::Y * hy, n);
    }
    for i in 0..segments {
        let j = (i + 1) % segments;
        let (b0, t0, b1, t1) = (base + 2 * i, base + 2 * i + 1, base + 2 * j, base + 2 * j + 1);
        // Outward is CCW: going +θ along the bottom, then up.
        g.indices.push([b0, b1, t1]);
        g.indices.push([b0, t1, t0]);
    }
    if capped {
        for (y, n) in [(hy, Vec3::Y), (-hy, -Vec3::Y)] {
            let ring: Vec<u32> = (0..segments)
                .map(|i| g.push_vertex(dir(i) * radius + Vec3::Y * y, n))
                .collect();
            // +θ runs counter-clockwise seen from +Y (from +Z toward +X), so the top cap keeps
            // the ring's order and the bottom cap reverses it.
            for [a, b, c] in convex_polygon_triangles(&ring) {
                g.indices.push(if n.y > 0.0 { [a, b, c] } else { [a, c, b] });
            }
        }
    }
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every triangle's geometric normal agrees with its vertices' shading normals, and
    /// (for closed convex shapes) points away from the centre.
    fn assert_consistent(g: &Geometry, outward: bool) {
        assert_eq!(g.positions.len(), g.normals.len());
        for t in &g.indices {
            let ng = tri_cross(&g.positions, t);
            assert!(ng.length() > 0.0);
            for &i in t {
                assert!(ng.dot(g.normals[i as usize]) > 0.0, "triangle {t:?}");
            }
            if outward {
                let centroid = t.iter().map(|&i| g.positions[i as usize]).sum::<Vec3>() / 3.0;
                assert!(ng.dot(centroid) > 0.0, "triangle {t:?} faces inward");
            }
        }
    }

    #[test]
    fn quad_area_and_normal() {
        let g = quad(2.0, 3.0);
        assert!((g.area() - 6.0).abs() < 1e-6);
        assert!(tri_cross(&g.positions, &g.indices[0])
            .normalize()
            .abs_diff_eq(Vec3::Z, 1e-6));
        assert_consistent(&g, false);
    }

    #[test]
    fn annulus_area_and_hole() {
        let n = 96;
        let g = annulus(0.5, 2.0, n);
        assert_eq!(g.indices.len(), 2 * n as usize);
        let polygon = |r: f64| 0.5 * n as f64 * r * r * (2.0 * std::f64::consts::PI / n as f64).sin();
        assert!((g.area() - (polygon(2.0) - polygon(0.5))).abs() < 1e-4);
        assert_consistent(&g, false);
        assert!(g.positions.iter().all(|p| p.length() > 0.49));
    }

    #[test]
    fn disk_area() {
        let n = 64;
        let g = disk(2.0, n);
        assert_eq!(g.indices.len(), n as usize - 2);
        let polygon = 0.5 * n as f64 * 4.0 * (2.0 * std::f64::consts::PI / n as f64).sin();
        assert!((g.area() - polygon).abs() < 1e-4);
        assert!((g.area() / (std::f64::consts::PI * 4.0) - 1.0).abs() < 2e-3);
        assert_consistent(&g, false);
        for t in &g.indices {
            assert!(tri_cross(&g.positions, t).normalize().abs_diff_eq(Vec3::Z, 1e-6));
        }
    }

    #[test]
    fn box_normals_outward() {
        let mut g = cuboid(Vec3::new(1.0, 2.0, 3.0));
        assert_eq!(g.indices.len(), 12);
        assert!((g.area() - 2.0 * (2.0 + 3.0 + 6.0)).abs() < 1e-5);
        assert_consistent(&g, true);
        for n in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z] {
            assert_eq!(g.normals.iter().filter(|&&m| m == n).count(), 4);
        }
        g.flip();
        for t in &g.indices {
            let centroid = t.iter().map(|&i| g.positions[i as usize]).sum::<Vec3>() / 3.0;
            assert!(tri_cross(&g.positions, t).dot(centroid) < 0.0);
        }
    }

    #[test]
    fn icosphere_area_and_normals() {
        let r = 1.5f32;
        let g = icosphere(r, 4);
        assert_eq!(g.indices.len(), 20 * 256);
        let exact = 4.0 * std::f64::consts::PI * (r as f64).powi(2);
        assert!((g.area() / exact - 1.0).abs() < 0.01, "{} vs {exact}", g.area());
        assert_consistent(&g, true);
        for (p, n) in g.positions.iter().zip(&g.normals) {
            assert!((p.length() - r).abs() < 1e-5);
            assert!(n.abs_diff_eq(*p / r, 1e-5));
        }
        assert_eq!(icosphere(1.0, 0).indices.len(), 20);
        assert_consistent(&icosphere(1.0, 0), true);
    }

    #[test]
    fn rock_is_lumpy_and_consistently_wound() {
        let g = rock(1.0, 4, 0.3);
        assert_consistent(&g, true);
        let radii: Vec<f32> = g.positions.iter().map(|p| p.length()).collect();
        let (lo, hi) = radii.iter().fold((f32::MAX, 0.0f32), |(a, b), &r| (a.min(r), b.max(r)));
        assert!(lo > 0.7 && hi < 1.3 && hi - lo > 0.1, "radii in [{lo}, {hi}]");
        for (p, n) in g.positions.iter().zip(&g.normals) {
            assert!((n.length() - 1.0).abs() < 1e-4 && n.dot(*p) > 0.0);
        }
        assert_eq!(rock(1.0, 3, 0.0), {
            let mut s = icosphere(1.0, 3);
            s.normals = rock(1.0, 3, 0.0).normals;
            s
        });
    }

    #[test]
    fn cylinder_area_and_normals() {
        let (r, h, n) = (0.5f32, 2.0f32, 64u32);
        let g = cylinder(r, h, n, true);
        assert_consistent(&g, true);
        let poly = 0.5 * n as f64 * (r as f64).powi(2) * (2.0 * std::f64::consts::PI / n as f64).sin();
        let side = n as f64 * 2.0 * r as f64 * (std::f64::consts::PI / n as f64).sin() * h as f64;
        assert!((g.area() - (side + 2.0 * poly)).abs() < 1e-4, "{}", g.area());
        let open = cylinder(r, h, n, false);
        assert_eq!(open.indices.len(), 2 * n as usize);
        assert!((open.area() - side).abs() < 1e-4);
    }

    /// The polygon triangulation covers the polygon exactly once with its winding, and no vertex
    /// is shared by more than O(log n) triangles (a fan shares one vertex among all n).
    #[test]
    fn convex_polygon_triangulation_is_exact_and_balanced() {
        for n in [3u32, 4, 5, 7, 64, 1000, 65536] {
            let g = disk(1.0, n);
            assert_eq!(g.indices.len(), n as usize - 2, "n = {n}");
            let polygon = 0.5 * n as f64 * (2.0 * std::f64::consts::PI / n as f64).sin();
            assert!(
                (g.area() / polygon - 1.0).abs() < 1e-4,
                "n = {n}: area {} vs {polygon}",
                g.area()
            );
            // Beyond ~10⁴ segments three neighbouring f32 vertices are no longer convex (the
            // sagitta (2π/n)²/2 falls below f32 rounding), whatever the triangulation.
            if n <= 4096 {
                for t in &g.indices {
                    assert!(tri_cross(&g.positions, t).z > 0.0, "n = {n}: a triangle faces −Z");
                }
            }
            let mut uses = vec![0u32; n as usize];
            for t in &g.indices {
                for &v in t {
                    uses[v as usize] += 1;
                }
            }
            let bound = 2 * (32 - n.leading_zeros()) + 2;
            let most = *uses.iter().max().unwrap();
            assert!(
                most <= bound,
                "n = {n}: a vertex is in {most} triangles (bound {bound})"
            );
        }
    }
}
