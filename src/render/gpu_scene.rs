//! The scene on the GPU: BVH, triangles, materials, lights, spectra and the CIE table,
//! packed into the layouts of `layout.rs`, plus the light-selection tables.

use crate::gpu::{Buffer, Context, GpuError};
use crate::layout::{self, Globals, GpuLight, GpuMaterial, B};
use crate::scene::bvh::{self, BvhLayout, GpuBvh};
use crate::scene::environment_map::EnvMapSampler;
use crate::scene::{Projection, RenderMode, Scene};
use std::collections::HashMap;
use std::time::Duration;

/// Light-selection probabilities of NEE: each non-empty category (the emissive triangles
/// together, each distant light, each point light, the environment) is chosen with equal
/// probability; an
/// emissive triangle then by its power (area × scale × mean spectrum) (docs/PHYSICS.md §4 [A]).
#[derive(Clone, Debug, PartialEq)]
pub struct LightTables {
    /// The emitters' triangles, then the manifold NEE casters'.
    pub emitter_triangles: Vec<u32>,
    /// The emitters' CDF (emitter_count + 1 entries), then per light of the refraction chain
    /// the casters' CDF (caster_count + 1 entries each) and plane-group probabilities
    /// (caster_count), then each caster's plane group (`caster_cdfs`), then the mirror tables.
    pub emitter_cdf: Vec<f32>,
    pub emitter_count: usize,
    /// Smooth-dielectric triangles that manifold NEE refracts a light through (0: off).
    pub caster_count: usize,
    /// Mirror casters that manifold NEE reflects lamps in, and their groups (0: off).
    pub mirror_count: usize,
    pub mirror_group_count: usize,
    /// Per triangle: emitter pmf / area (0 for non-emissive triangles).
    pub triangle_light_pdf: Vec<f32>,
    pub select_emitters: f32,
    pub select_distant: f32,
    pub select_point: f32,
    pub select_environment: f32,
}

/// (p₁ − p₀) × (p₂ − p₀) of triangle `t`: along its front normal, twice its area long.
fn triangle_cross(scene: &Scene, t: usize) -> glam::DVec3 {
    crate::scene::shapes::tri_cross64(&scene.mesh.positions, &scene.mesh.indices[t])
}

fn triangle_area(scene: &Scene, t: usize) -> f32 {
    (0.5 * triangle_cross(scene, t).length()) as f32
}

/// The CDF of weights `w`: w.len() + 1 entries from 0, the last exactly 1; all 0 if the weights
/// sum to 0 (nothing can be drawn).
fn cumulative_cdf(w: &[f64]) -> Vec<f32> {
    let total: f64 = w.iter().sum();
    let mut cdf = vec![0.0f32];
    let mut acc = 0.0f64;
    for x in w {
        acc += x;
        cdf.push(if total > 0.0 { (acc / total) as f32 } else { 0.0 });
    }
    if total > 0.0 {
        *cdf.last_mut().unwrap() = 1.0;
    }
    cdf
}

/// Per material, whether it is a refraction caster of manifold NEE in `mode`
/// (`Traits::refraction_caster`: a smooth dielectric or a transmission grating, the chain
/// solver's interfaces, glsl/lights/specular_chain.glsl).
fn caster_materials(scene: &Scene, mode: RenderMode) -> Vec<bool> {
    scene
        .materials
        .iter()
        .map(|m| m.kind.model().traits(scene).refraction_caster(mode))
        .collect()
}

/// Whether triangle `t` is flat: its shading normal is its face normal everywhere (no vertex
/// normals, zero ones — surface_at then uses the face normal — or all three along the face;
/// `either_side`: along the face or all against it, which surface_at turns toward the face, as a
/// two-sided mirror caster needs).
fn flat_triangle(scene: &Scene, t: usize, either_side: bool) -> bool {
    if scene.mesh.normals.is_empty() {
        return true;
    }
    let face = triangle_cross(scene, t).normalize_or_zero();
    let along = |sign: f64| {
        scene.mesh.indices[t].iter().all(|&v| {
            let n = scene.mesh.normals[v as usize].as_dvec3();
            n.length_squared() <= 1e-16 || sign * n.normalize().dot(face) >= 1.0 - 1e-6
        })
    };
    along(1.0) || (either_side && along(-1.0))
}

/// The caster triangles of `scene`: the flat triangles of manifold NEE's caster materials, in
/// increasing order (lights.glsl `is_refraction_caster` searches them). Curved (smoothly shaded)
/// pieces are left to BSDF sampling: near a caustic's focus the chain's weight 1/|det J| has
/// unbounded variance, and BSDF sampling, which the chain's paths skip, is the technique that
/// finds a focus (docs/manifold-nee.md "Flat pieces only").
fn caster_triangles(scene: &Scene, mode: RenderMode) -> impl Iterator<Item = u32> + '_ {
    let casters = caster_materials(scene, mode);
    (0..scene.mesh.indices.len() as u32)
        .filter(move |&t| casters[scene.mesh.material[t as usize] as usize] && flat_triangle(scene, t as usize, false))
}

/// Whether some shape is of a caster material in `mode`, flat or not.
pub fn has_caster_material(scene: &Scene, mode: RenderMode) -> bool {
    let casters = caster_materials(scene, mode);
    scene.mesh.material.iter().any(|&m| casters[m as usize])
}

/// Whether `scene` has a light that the refraction chain can end on: a distant light, an
/// emissive triangle or a point light.
pub fn has_refraction_light(scene: &Scene) -> bool {
    !scene.distant_lights.is_empty() || !scene.point_lights.is_empty() || has_emissive_material(scene)
}

/// Whether manifold NEE's refraction chains have work in `scene`: some caster and some light
/// to chain, in `mode`.
pub fn manifold_applies(scene: &Scene, mode: RenderMode) -> bool {
    has_refraction_light(scene) && caster_triangles(scene, mode).next().is_some()
}

/// A sphere around `points`: the centre of their bounding box and the largest distance to it.
fn bounding_sphere(points: impl Iterator<Item = glam::Vec3> + Clone) -> (glam::Vec3, f32) {
    let (lo, hi) = points.clone().fold(
        (glam::Vec3::splat(f32::MAX), glam::Vec3::splat(f32::MIN)),
        |(lo, hi), p| (lo.min(p), hi.max(p)),
    );
    let centre = 0.5 * (lo + hi);
    (centre, points.map(|p| p.distance(centre)).fold(0.0f32, f32::max))
}

/// Per light of the refraction chain, the casters' selection CDF (glsl/stages/manifold_nee.comp
/// orders them: each distant light, the emissive triangles `emitters` together, each point
/// light). A distant light: each caster by its area projected toward the light's axis, widened
/// so that every face some direction of the disc lights keeps a chance: area × max(0, n_g·ω_l +
/// 2 sin(θ_h/2)), since |ω − ω_l| ≤ 2 sin(θ_h/2) inside the disc [A]. A lamp inside the sphere
/// (c, r) (a point light: r = 0): area × max(0, n_g·(c − p₀) + r) / (|c − p̄| + r), p₀ a vertex
/// and p̄ the centroid — positive exactly when some lamp point lies in front of the caster's
/// plane (the chain's entry needs n_g·ω > 0), and about the projected area for a small lamp.
/// A light that lights no caster gets an all-zero CDF (manifold NEE then finds nothing for it).
/// Each light's CDF (caster_count + 1 floats) is followed by its *plane-group* probabilities
/// (caster_count floats): under a distant light a chain solved from one caster may end anywhere
/// on the caster's coplanar group (`caster_plane_groups`; the chain map is affine there, so the
/// solution is reached from every triangle of the group), so a path through the group has the
/// group's probability, the sum over its triangles; from a lamp the triangle's own. After every
/// light, each caster's group (u32 bits).
fn caster_cdfs(scene: &Scene, casters: &[u32], emitters: &[u32]) -> Vec<f32> {
    let groups = caster_plane_groups(scene, casters);
    let group_pmfs = |cdf: &[f32]| -> Vec<f32> {
        let mut sum = vec![0.0f64; casters.len()];
        for k in 0..casters.len() {
            sum[groups[k] as usize] += (cdf[k + 1] - cdf[k]) as f64;
        }
        (0..casters.len()).map(|k| sum[groups[k] as usize] as f32).collect()
    };
    let mut out = Vec::new();
    for l in &scene.distant_lights {
        let to_light = -l.direction.normalize();
        let sin_h = 2.0 * (0.25 * l.angular_diameter).sin();
        let w: Vec<f64> = casters
            .iter()
            .map(|&t| {
                let cr = triangle_cross(scene, t as usize);
                0.5 * cr.length() * (cr.normalize_or_zero().dot(to_light.as_dvec3()) + sin_h as f64).max(0.0)
            })
            .collect();
        let cdf = cumulative_cdf(&w);
        let pmfs = group_pmfs(&cdf);
        out.extend(cdf);
        out.extend(pmfs);
    }
    let mut lamps = Vec::new();
    if !emitters.is_empty() {
        let points = emitters
            .iter()
            .flat_map(|&t| scene.mesh.indices[t as usize])
            .map(|v| scene.mesh.positions[v as usize]);
        lamps.push(bounding_sphere(points));
    }
    lamps.extend(scene.point_lights.iter().map(|l| (l.position, 0.0)));
    for (c, r) in lamps {
        let (c, r) = (c.as_dvec3(), r as f64);
        let w: Vec<f64> = casters
            .iter()
            .map(|&t| {
                let cr = triangle_cross(scene, t as usize);
                let [a, b, d] = scene.mesh.indices[t as usize].map(|v| scene.mesh.positions[v as usize].as_dvec3());
                let front = cr.normalize_or_zero().dot(c - a) + r;
                0.5 * cr.length() * front.max(0.0) / (c.distance((a + b + d) / 3.0) + r).max(1e-30)
            })
            .collect();
        let cdf = cumulative_cdf(&w);
        let pmfs: Vec<f32> = cdf.windows(2).map(|p| p[1] - p[0]).collect();
        out.extend(cdf);
        out.extend(pmfs);
    }
    out.extend(groups.iter().map(|&g| f32::from_bits(g)));
    out
}

/// Each caster's plane group (an index into `casters` of the group's first member): casters of
/// one material that share an edge (its two end points) and lie in one plane (a quad's two
/// triangles, a box's or a prism's face).
fn caster_plane_groups(scene: &Scene, casters: &[u32]) -> Vec<u32> {
    let mut parent: Vec<usize> = (0..casters.len()).collect();
    fn root(parent: &mut [usize], mut k: usize) -> usize {
        while parent[k] != k {
            parent[k] = parent[parent[k]];
            k = parent[k];
        }
        k
    }
    let plane = |t: u32| {
        let n = triangle_cross(scene, t as usize).normalize_or_zero();
        let p = scene.mesh.positions[scene.mesh.indices[t as usize][0] as usize].as_dvec3();
        (n, n.dot(p))
    };
    // Edges by their end points' positions (meshes may repeat a vertex per face).
    let key = |v: u32| scene.mesh.positions[v as usize].to_array().map(f32::to_bits);
    let mut by_edge: HashMap<([u32; 3], [u32; 3]), usize> = HashMap::new();
    for (k, &t) in casters.iter().enumerate() {
        let [a, b, c] = scene.mesh.indices[t as usize];
        for (u, v) in [(a, b), (b, c), (c, a)] {
            let (u, v) = (key(u), key(v));
            let edge = (u.min(v), u.max(v));
            if let Some(&j) = by_edge.get(&edge) {
                let (tj, (nk, dk), (nj, dj)) = (casters[j], plane(t), plane(casters[j]));
                let size = triangle_area(scene, t as usize).sqrt() as f64;
                if scene.mesh.material[t as usize] == scene.mesh.material[tj as usize]
                    && nk.dot(nj) >= 1.0 - 1e-9
                    && (dk - dj).abs() <= 1e-6 * size.max(1e-9)
                {
                    let (rk, rj) = (root(&mut parent, k), root(&mut parent, j));
                    parent[rk.max(rj)] = rk.min(rj);
                }
            } else {
                by_edge.insert(edge, k);
            }
        }
    }
    let mut groups: Vec<u32> = (0..casters.len()).map(|k| root(&mut parent, k) as u32).collect();
    // A group whose extent exceeds GROUP_REACH of its smallest triangle's √area is split into its
    // triangles: the chain's Newton steps are damped to 4 √area of the chosen triangle
    // (glsl/lights/specular_chain.glsl solve_chain), 8 of them, so every member must reach every
    // point of its group within that.
    const GROUP_REACH: f64 = 16.0;
    let mut extent: HashMap<u32, (glam::DVec3, glam::DVec3, f64)> = HashMap::new();
    for (k, &t) in casters.iter().enumerate() {
        let e = extent
            .entry(groups[k])
            .or_insert((glam::DVec3::MAX, glam::DVec3::MIN, f64::MAX));
        for v in scene.mesh.indices[t as usize] {
            let p = scene.mesh.positions[v as usize].as_dvec3();
            e.0 = e.0.min(p);
            e.1 = e.1.max(p);
        }
        e.2 = e.2.min((triangle_area(scene, t as usize) as f64).sqrt());
    }
    for (k, g) in groups.iter_mut().enumerate() {
        let (lo, hi, scale) = extent[g];
        if lo.distance(hi) > GROUP_REACH * scale {
            *g = k as u32;
        }
    }
    groups
}

/// Per material, whether manifold NEE reflects lamps in it in `mode` (Traits::mirror_caster).
fn mirror_materials(scene: &Scene, mode: RenderMode) -> Vec<bool> {
    scene
        .materials
        .iter()
        .map(|m| m.kind.model().traits(scene).mirror_caster(mode) && m.emission.is_none())
        .collect()
}

/// Whether triangle t is smoothly shaded (every vertex has a normal).
fn smooth_triangle(scene: &Scene, t: u32) -> bool {
    !scene.mesh.normals.is_empty()
        && scene.mesh.indices[t as usize]
            .iter()
            .all(|&v| scene.mesh.normals[v as usize].length_squared() > 0.0)
}

/// The triangles manifold NEE reflects lamps in, in `mode`: those of mirror materials, a
/// grating's flat-shaded ones only (its order's chain has one solution on a flat linear piece,
/// docs/PHYSICS.md §4.2; on a curved one the seed misses solutions, which the skip would lose).
fn mirror_caster_triangles(scene: &Scene, mode: RenderMode) -> Vec<u32> {
    let mirrors = mirror_materials(scene, mode);
    let diffractive: Vec<bool> = scene
        .materials
        .iter()
        .map(|m| m.kind.model().traits(scene).has(crate::layout::TRAIT_DIFFRACTIVE))
        .collect();
    (0..scene.mesh.indices.len() as u32)
        .filter(|&t| {
            let m = scene.mesh.material[t as usize] as usize;
            mirrors[m] && (!diffractive[m] || flat_triangle(scene, t as usize, true))
        })
        .collect()
}

/// Whether manifold NEE's reflection chains have work in `scene`: some mirror caster triangle,
/// and some emissive triangle or point light to reflect.
pub fn reflection_applies(scene: &Scene, mode: RenderMode) -> bool {
    let lamps = !scene.point_lights.is_empty() || has_emissive_material(scene);
    lamps && !mirror_caster_triangles(scene, mode).is_empty()
}

/// Whether some triangle's material emits (a positive emission scale).
pub fn has_emissive_material(scene: &Scene) -> bool {
    let emits: Vec<bool> = scene
        .materials
        .iter()
        .map(|m| m.emission.as_ref().is_some_and(|e| e.scale > 0.0))
        .collect();
    scene.mesh.material.iter().any(|&m| emits[m as usize])
}

/// The mirror casters in groups whose chains have one solution each for two points outside a
/// convex piece (glsl/lights/mirror_chain.glsl): the connected pieces of smoothly shaded
/// triangles (triangles that share vertices share their shading normals, so the normal field is
/// continuous over the piece), and each flat-shaded triangle alone (a facet reflects a point
/// into a point at most once). Ordered by first triangle.
fn mirror_groups(scene: &Scene, mode: RenderMode) -> Vec<Vec<u32>> {
    let tris = mirror_caster_triangles(scene, mode);
    let smooth = |t: u32| smooth_triangle(scene, t);
    // Union–find over the smooth triangles' vertex indices; a flat triangle keeps its own root.
    let mut parent: Vec<u32> = (0..scene.mesh.positions.len() as u32).collect();
    fn root(parent: &mut [u32], mut v: u32) -> u32 {
        while parent[v as usize] != v {
            parent[v as usize] = parent[parent[v as usize] as usize];
            v = parent[v as usize];
        }
        v
    }
    for &t in tris.iter().filter(|&&t| smooth(t)) {
        let [a, b, c] = scene.mesh.indices[t as usize];
        let ra = root(&mut parent, a);
        for v in [b, c] {
            let rv = root(&mut parent, v);
            parent[rv as usize] = ra;
        }
    }
    let mut groups: Vec<Vec<u32>> = Vec::new();
    let mut index = std::collections::HashMap::new();
    // A group holds one material (a grating's order is drawn from its caster's period).
    for &t in &tris {
        let piece = if smooth(t) {
            root(&mut parent, scene.mesh.indices[t as usize][0]) as u64
        } else {
            (1u64 << 32) | t as u64
        };
        let key = (piece, scene.mesh.material[t as usize]);
        let g = *index.entry(key).or_insert_with(|| {
            groups.push(Vec::new());
            groups.len() - 1
        });
        groups[g].push(t);
    }
    groups
}

/// Manifold NEE's mirror tables: the casters by group (appended to `emitter_triangles`), and
/// the floats appended to `emitter_cdf`: per group MIRROR_GROUP_FLOATS (first caster and count
/// as uint bits, the group's CDF interval by area, its bounding sphere's centre and radius),
/// then per group the CDF over its casters by area (count + 1 entries, at the group's first
/// caster + its index). Also marks each caster's `triangle_light_pdf` as −(1 + group).
fn mirror_tables(scene: &Scene, mode: RenderMode, triangle_light_pdf: &mut [f32]) -> (Vec<u32>, Vec<f32>, usize) {
    let groups = mirror_groups(scene, mode);
    let areas: Vec<Vec<f64>> = groups
        .iter()
        .map(|g| g.iter().map(|&t| triangle_area(scene, t as usize) as f64).collect())
        .collect();
    let group_cdf = cumulative_cdf(&areas.iter().map(|a| a.iter().sum()).collect::<Vec<f64>>());
    let mut triangles = Vec::new();
    let mut table = Vec::new();
    let mut cdfs = Vec::new();
    for (g, tris) in groups.iter().enumerate() {
        let (centre, radius) = bounding_sphere(
            tris.iter()
                .flat_map(|&t| scene.mesh.indices[t as usize])
                .map(|v| scene.mesh.positions[v as usize]),
        );
        table.extend([
            f32::from_bits(triangles.len() as u32),
            f32::from_bits(tris.len() as u32),
            group_cdf[g],
            group_cdf[g + 1],
            centre.x,
            centre.y,
            centre.z,
            radius,
        ]);
        cdfs.extend(cumulative_cdf(&areas[g]));
        for &t in tris {
            triangle_light_pdf[t as usize] = -(1.0 + g as f32);
        }
        triangles.extend(tris);
    }
    table.extend(cdfs);
    (triangles, table, groups.len())
}

/// The light tables; with `manifold`, the casters of manifold NEE too (where they apply in
/// `mode`).
pub fn light_tables(scene: &Scene, manifold: bool, mode: RenderMode) -> LightTables {
    let ntri = scene.mesh.indices.len();
    let mut emitter_triangles = Vec::new();
    let mut power = Vec::new();
    for t in 0..ntri {
        let m = &scene.materials[scene.mesh.material[t] as usize];
        if let Some(e) = &m.emission {
            let s = &scene.spectra[e.spectrum as usize].0;
            let mean = s.iter().sum::<f32>() / s.len() as f32;
            let p = triangle_area(scene, t) * e.scale * mean * if e.two_sided { 2.0 } else { 1.0 };
            if p > 0.0 && p.is_finite() {
                emitter_triangles.push(t as u32);
                power.push(p as f64);
            }
        }
    }
    let total: f64 = power.iter().sum();
    let mut emitter_cdf = cumulative_cdf(&power);
    let mut triangle_light_pdf = vec![0.0f32; ntri];
    for (i, &t) in emitter_triangles.iter().enumerate() {
        triangle_light_pdf[t as usize] = (power[i] / total) as f32 / triangle_area(scene, t as usize);
    }
    let categories = (!emitter_triangles.is_empty()) as usize
        + scene.distant_lights.len()
        + scene.point_lights.len()
        + scene.environment.is_some() as usize;
    let p = if categories > 0 { 1.0 / categories as f32 } else { 0.0 };
    let emitter_count = emitter_triangles.len();
    let casters: Vec<u32> = if manifold && manifold_applies(scene, mode) {
        caster_triangles(scene, mode).collect()
    } else {
        Vec::new()
    };
    if !casters.is_empty() {
        emitter_cdf.extend(caster_cdfs(scene, &casters, &emitter_triangles));
        emitter_triangles.extend(&casters);
    }
    let (mirrors, mirror_table, mirror_group_count) = if manifold && reflection_applies(scene, mode) {
        mirror_tables(scene, mode, &mut triangle_light_pdf)
    } else {
        (Vec::new(), Vec::new(), 0)
    };
    emitter_triangles.extend(&mirrors);
    emitter_cdf.extend(mirror_table);
    LightTables {
        emitter_count,
        caster_count: casters.len(),
        mirror_count: mirrors.len(),
        mirror_group_count,
        select_emitters: if emitter_count == 0 { 0.0 } else { p },
        select_distant: p,
        select_point: p,
        select_environment: if scene.environment.is_some() { p } else { 0.0 },
        emitter_triangles,
        emitter_cdf,
        triangle_light_pdf,
    }
}

/// The per-render constants for `scene`.
/// Russian roulette starts at this depth (docs/how-it-works.md "Design decisions").
pub const RR_START_DEPTH: u32 = 3;

pub fn globals(
    scene: &Scene,
    lights: &LightTables,
    width: u32,
    height: u32,
    max_depth: u32,
    seed: u32,
    wave_size: u32,
) -> Globals {
    let cam = &scene.camera;
    let fwd = (cam.look_at - cam.position).normalize();
    let right = fwd.cross(cam.up).normalize();
    let up = right.cross(fwd);
    let (lens_radius, focus) = match cam.projection {
        Projection::Pinhole => (0.0, 1.0),
        Projection::ThinLens {
            aperture_radius,
            focus_distance,
        } => (aperture_radius, focus_distance),
    };
    let extent = {
        let mut lo = glam::Vec3::splat(f32::MAX);
        let mut hi = glam::Vec3::splat(f32::MIN);
        for p in &scene.mesh.positions {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        if scene.mesh.positions.is_empty() {
            1.0
        } else {
            (hi - lo).max_element().max(1e-3)
        }
    };
    Globals {
        camera_origin: [cam.position.x, cam.position.y, cam.position.z, (cam.fov_y * 0.5).tan()],
        camera_right: [right.x, right.y, right.z, width as f32 / height as f32],
        camera_up: [up.x, up.y, up.z, lens_radius],
        camera_forward: [fwd.x, fwd.y, fwd.z, focus],
        width,
        height,
        max_depth,
        seed,
        wave_size,
        mode: layout::MODE_SAMPLE_SOLVE,
        triangle_count: scene.mesh.indices.len() as u32,
        emitter_count: lights.emitter_count as u32,
        caster_count: lights.caster_count as u32,
        mirror_count: lights.mirror_count as u32,
        mirror_group_count: lights.mirror_group_count as u32,
        distant_count: scene.distant_lights.len() as u32,
        point_count: scene.point_lights.len() as u32,
        // With a map, the environment's spectrum is the emission white appended after the
        // scene's spectra by `GpuScene::upload`.
        environment_spectrum: match &scene.environment {
            Some(e) if e.map.is_some() => scene.spectra.len() as u32,
            Some(e) => e.spectrum,
            None => u32::MAX,
        },
        env_width: scene
            .environment
            .as_ref()
            .and_then(|e| e.map.as_ref())
            .map_or(0, |m| m.width),
        env_height: scene
            .environment
            .as_ref()
            .and_then(|e| e.map.as_ref())
            .map_or(0, |m| m.height),
        uplift_basis: uplift_basis_index(scene),
        environment_scale: scene.environment.as_ref().map(|e| e.scale).unwrap_or(0.0),
        select_emitters: lights.select_emitters,
        select_distant: lights.select_distant,
        select_point: lights.select_point,
        select_environment: lights.select_environment,
        rr_start_depth: RR_START_DEPTH,
        c_src: scene.coherence.c_src,
        omega_max: scene.coherence.omega_max,
        source_area: scene.coherence.source_area_m2,
        pc_solid_angle: scene.coherence.pc_solid_angle,
        // Absolute floor of the spawn offset; offset_origin also scales with |p| (math.glsl).
        ray_epsilon: 1e-5 * extent,
        ..Default::default()
    }
}

/// Where `GpuScene::upload` puts the 7 uplift basis spectra: after the scene's spectra and the
/// environment map's emission white.
fn uplift_basis_index(scene: &Scene) -> u32 {
    let map = scene.environment.as_ref().is_some_and(|e| e.map.is_some());
    scene.spectra.len() as u32 + map as u32
}

/// The bytes of plain-old-data values (layout.rs structs, primitive arrays) for an upload.
pub(crate) fn bytes<T: Copy>(v: &[T]) -> &[u8] {
    // SAFETY: T is plain old data from layout.rs or a primitive array; any bit pattern is valid.
    unsafe { std::slice::from_raw_parts(v.as_ptr() as *const u8, std::mem::size_of_val(v)) }
}

/// The uploaded scene.
pub struct GpuScene {
    /// FNV-1a (64-bit) of every uploaded scene table except the globals and the BVH (which
    /// depend on the render's settings and layout): equal for the same geometry, materials,
    /// lights and textures, wherever their files lay (render::output "glint.scene_hash").
    pub content_hash: u64,
    pub globals: Buffer,
    pub bvh_nodes: Buffer,
    pub bvh_triangles: Buffer,
    pub vertex_positions: Buffer,
    pub vertex_normals: Buffer,
    pub triangle_vertices: Buffer,
    pub triangle_light_pdf: Buffer,
    pub emitter_triangles: Buffer,
    pub emitter_cdf: Buffer,
    pub materials: Buffer,
    pub lights: Buffer,
    pub spectra: Buffer,
    pub cmf: Buffer,
    pub env_texels: Buffer,
    pub env_cdf: Buffer,
    pub globals_value: Globals,
    pub bvh_build_time: Duration,
    pub bvh_nodes_count: usize,
}

/// Packs a scene's materials, appending each material's table (its module's
/// `MaterialModel::tables`) to `tables`, whose first element will sit at `spectra[base]`.
pub fn materials_with_tables(scene: &Scene, base: usize, tables: &mut Vec<f32>) -> Vec<GpuMaterial> {
    let mut out = materials(scene);
    for (g, m) in out.iter_mut().zip(&scene.materials) {
        let t = m.kind.model().tables(scene);
        if !t.is_empty() {
            g.table_offset = (base + tables.len()) as u32;
            tables.extend(t);
        }
    }
    out
}

/// Packs a scene's materials (without table offsets: see `materials_with_tables`).
pub fn materials(scene: &Scene) -> Vec<GpuMaterial> {
    scene
        .materials
        .iter()
        .map(|m| {
            let model = m.kind.model();
            let mut g = GpuMaterial {
                kind: m.kind.gpu_kind(),
                emission_cdf: u32::MAX,
                traits: model.traits(scene).0,
                ..Default::default()
            };
            model.pack(scene, &mut g);
            if let Some(e) = &m.emission {
                g.flags |= layout::MATERIAL_EMISSIVE;
                if e.two_sided {
                    g.flags |= layout::MATERIAL_TWO_SIDED_EMISSION;
                }
                g.emission_spectrum = e.spectrum;
                g.emission_scale = e.scale;
            }
            g
        })
        .collect()
}

/// Packs a scene's lights: the distant ones, radiance inside the disc L = E / (π sin²θ_h), so
/// a facing surface receives E (∫ L cosθ dω over the cone = π L sin²θ_h); then the point and
/// spot lights.
pub fn pack_lights(scene: &Scene) -> Vec<GpuLight> {
    let distant = scene.distant_lights.iter().map(|l| {
        let to = -l.direction.normalize();
        let half = 0.5 * l.angular_diameter;
        let (cos_max, radiance, solid_angle) = if half > 0.0 {
            let s = half.sin();
            (
                half.cos(),
                l.irradiance / (std::f32::consts::PI * s * s),
                std::f32::consts::TAU * (1.0 - half.cos()),
            )
        } else {
            (1.0, 0.0, 0.0)
        };
        GpuLight {
            to_light: [to.x, to.y, to.z, cos_max],
            spectrum: l.spectrum,
            irradiance: l.irradiance,
            radiance,
            solid_angle,
            emission_cdf: u32::MAX,
            ..Default::default()
        }
    });
    let points = scene.point_lights.iter().map(|l| {
        let p = l.position;
        let mut g = GpuLight {
            to_light: [p.x, p.y, p.z, 1.0],
            spot_axis: [0.0, 0.0, 0.0, -1.0],
            spectrum: l.spectrum,
            irradiance: l.intensity,
            emission_cdf: u32::MAX,
            spot_falloff: layout::SPOT_NONE,
            ..Default::default()
        };
        if let Some(spot) = &l.spot {
            let a = spot.direction.normalize();
            g.spot_axis = [a.x, a.y, a.z, spot.cutoff.cos()];
            g.spot_falloff = match spot.falloff {
                crate::scene::SpotFalloff::Angle => layout::SPOT_FALLOFF_ANGLE,
                crate::scene::SpotFalloff::Cosine => layout::SPOT_FALLOFF_COSINE,
            };
            g.spot_cutoff = spot.cutoff;
            g.spot_beam = spot.beam_width;
            g.spot_cos_beam = spot.beam_width.cos();
        }
        g
    });
    distant.chain(points).collect()
}

/// CIE 1931 x̄ȳz̄ on the grid divided by ∫ȳ (trapezoid, as spectral::spectrum_to_xyz).
pub fn cmf_table() -> Vec<[f32; 4]> {
    let cmf = crate::spectral::cie_cmf();
    let n = cmf.len();
    let ysum: f64 = (0..n)
        .map(|i| cmf[i][1] as f64 * if i == 0 || i == n - 1 { 0.5 } else { 1.0 })
        .sum();
    cmf.iter()
        .map(|c| {
            [
                (c[0] as f64 / ysum) as f32,
                (c[1] as f64 / ysum) as f32,
                (c[2] as f64 / ysum) as f32,
                0.0,
            ]
        })
        .collect()
}

impl GpuScene {
    pub fn upload(
        ctx: &Context,
        scene: &Scene,
        globals_value: Globals,
        lights: &LightTables,
        layout: BvhLayout,
    ) -> Result<Self, GpuError> {
        // Refuse a mesh whose packed triangles (three vec4 each, at least once) cannot fit one
        // storage buffer before spending the BVH build on it.
        let limit = ctx.info.max_storage_buffer_range;
        let least = scene.mesh.indices.len() as u64 * 48;
        if least > limit {
            return Err(GpuError(format!(
                "scene too large for {}: its {} triangles need at least {:.1} MiB in bvh_triangles, more than the \
                 {:.0} MiB a storage buffer may hold",
                ctx.info.name,
                scene.mesh.indices.len(),
                least as f64 / (1u64 << 20) as f64,
                limit as f64 / (1u64 << 20) as f64
            )));
        }
        let bvh: GpuBvh = bvh::build(&scene.mesh, layout);
        // Texture coordinate u in the positions' w, v in the normals' (layout.rs bindings).
        let uv = |i: usize| scene.mesh.uvs.get(i).copied().unwrap_or(glam::Vec2::ZERO);
        let positions: Vec<[f32; 4]> = (scene.mesh.positions.iter().enumerate())
            .map(|(i, p)| [p.x, p.y, p.z, uv(i).x])
            .collect();
        let has_normals = scene.mesh.normals.len() == scene.mesh.positions.len();
        let normals: Vec<[f32; 4]> = (0..scene.mesh.positions.len())
            .map(|i| {
                let n = if has_normals {
                    scene.mesh.normals[i]
                } else {
                    glam::Vec3::ZERO
                };
                [n.x, n.y, n.z, uv(i).y]
            })
            .collect();
        let tris: Vec<[u32; 4]> = scene
            .mesh
            .indices
            .iter()
            .zip(&scene.mesh.material)
            .map(|(i, m)| [i[0], i[1], i[2], *m])
            .collect();
        let mut spectra: Vec<f32> = scene.spectra.iter().flat_map(|s| s.0.iter().copied()).collect();
        let map = scene.environment.as_ref().and_then(|e| e.map.as_ref());
        let sampler = map.map(EnvMapSampler::new);
        if map.is_some() {
            spectra.extend(crate::spectral::uplift::emission_white().0);
        }
        debug_assert_eq!(
            spectra.len(),
            uplift_basis_index(scene) as usize * crate::scene::SPECTRUM_SAMPLES
        );
        for b in crate::spectral::uplift::smits_basis_spectra() {
            spectra.extend(b.0);
        }
        let mut tables = Vec::new();
        let mut packed_materials = materials_with_tables(scene, spectra.len(), &mut tables);
        spectra.extend(tables);
        // Emission-sampling tables for the solve's extra wavelengths (docs/PHYSICS.md §2.2).
        let mut packed_lights = pack_lights(scene);
        let cdf_of = |spectra: &mut Vec<f32>, index: u32| -> u32 {
            if !crate::spectral::emission_cdf::worth_sampling(&scene.spectra[index as usize].0) {
                return u32::MAX;
            }
            match crate::spectral::emission_cdf::emission_cdf(&scene.spectra[index as usize].0) {
                Some(cdf) => {
                    let off = spectra.len() as u32;
                    spectra.extend(cdf);
                    off
                }
                None => u32::MAX,
            }
        };
        for (g, m) in packed_materials.iter_mut().zip(&scene.materials) {
            if let Some(e) = &m.emission {
                g.emission_cdf = cdf_of(&mut spectra, e.spectrum);
            }
        }
        let light_spectra = scene.distant_lights.iter().map(|l| l.spectrum);
        for (g, spectrum) in packed_lights
            .iter_mut()
            .zip(light_spectra.chain(scene.point_lights.iter().map(|l| l.spectrum)))
        {
            g.emission_cdf = cdf_of(&mut spectra, spectrum);
        }
        let (env_texels, env_cdf) = match &sampler {
            Some(s) => (bytes(&s.texels).to_vec(), bytes(&s.cdf).to_vec()),
            None => (vec![0u8; 16], vec![0u8; 16]),
        };
        // One storage buffer may not exceed the device's maxStorageBufferRange (128 MiB on
        // lavapipe): say so clearly instead of binding a buffer the kernels cannot address.
        let up = |name: &str, data: &[u8]| {
            if data.len() as u64 > limit {
                return Err(GpuError(format!(
                    "scene too large for {}: {name} needs {:.1} MiB, more than the {:.0} MiB a storage buffer may hold \
                     ({} triangles)",
                    ctx.info.name,
                    data.len() as f64 / (1u64 << 20) as f64,
                    limit as f64 / (1u64 << 20) as f64,
                    scene.mesh.indices.len()
                )));
            }
            Buffer::with_data(ctx, name, data)
        };
        let content_hash = content_hash(&[
            bytes(&positions),
            bytes(&normals),
            bytes(&tris),
            bytes(&lights.triangle_light_pdf),
            bytes(&lights.emitter_triangles),
            bytes(&lights.emitter_cdf),
            bytes(&packed_materials),
            bytes(&packed_lights),
            bytes(&spectra),
            &env_texels,
            &env_cdf,
        ]);
        Ok(GpuScene {
            content_hash,
            globals: up("globals", bytes(&[globals_value]))?,
            bvh_nodes: up("bvh_nodes", bytes(&bvh.nodes))?,
            bvh_triangles: up("bvh_triangles", bytes(&bvh.triangles))?,
            vertex_positions: up("vertex_positions", bytes(&positions))?,
            vertex_normals: up("vertex_normals", bytes(&normals))?,
            triangle_vertices: up("triangle_vertices", bytes(&tris))?,
            triangle_light_pdf: up("triangle_light_pdf", bytes(&lights.triangle_light_pdf))?,
            emitter_triangles: up("emitter_triangles", bytes(&lights.emitter_triangles))?,
            emitter_cdf: up("emitter_cdf", bytes(&lights.emitter_cdf))?,
            materials: up("materials", bytes(&packed_materials))?,
            lights: up("lights", bytes(&packed_lights))?,
            spectra: up("spectra", bytes(&spectra))?,
            cmf: up("cmf", bytes(&cmf_table()))?,
            env_texels: up("env_texels", &env_texels)?,
            env_cdf: up("env_cdf", &env_cdf)?,
            globals_value,
            bvh_build_time: bvh.build_time,
            bvh_nodes_count: bvh.node_count,
        })
    }

    pub fn bindings(&self) -> Vec<(B, &Buffer)> {
        vec![
            (B::Globals, &self.globals),
            (B::BvhNodes, &self.bvh_nodes),
            (B::BvhTriangles, &self.bvh_triangles),
            (B::VertexPositions, &self.vertex_positions),
            (B::VertexNormals, &self.vertex_normals),
            (B::TriangleVertices, &self.triangle_vertices),
            (B::TriangleLightPdf, &self.triangle_light_pdf),
            (B::EmitterTriangles, &self.emitter_triangles),
            (B::EmitterCdf, &self.emitter_cdf),
            (B::Materials, &self.materials),
            (B::Lights, &self.lights),
            (B::Spectra, &self.spectra),
            (B::Cmf, &self.cmf),
            (B::EnvTexels, &self.env_texels),
            (B::EnvCdf, &self.env_cdf),
        ]
    }

    /// Bytes of scene data on the GPU.
    pub fn memory(&self) -> u64 {
        self.bindings().iter().map(|(_, b)| b.size).sum()
    }
}

/// FNV-1a over the parts, each preceded by its length.
fn content_hash(parts: &[&[u8]]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |b: u8| {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    };
    for p in parts {
        for b in (p.len() as u64).to_le_bytes() {
            eat(b);
        }
        for &b in *p {
            eat(b);
        }
    }
    h
}

#[cfg(test)]
mod cdf_tests {
    use super::cumulative_cdf;

    #[test]
    fn cumulative_cdf_ends_at_one_or_stays_zero() {
        assert_eq!(cumulative_cdf(&[]), vec![0.0]);
        assert_eq!(cumulative_cdf(&[1.0, 3.0]), vec![0.0, 0.25, 1.0]);
        assert_eq!(cumulative_cdf(&[0.0, 0.0]), vec![0.0, 0.0, 0.0]);
    }
}

#[cfg(test)]
mod mirror_tests {
    use super::*;

    /// Two gold spheres, a plastic quad and a Lambertian floor under a lamp: each sphere and the
    /// quad is one mirror group (its shading normals are continuous), the floor and the lamp are
    /// none; the group table's CDF is by area and every caster carries its group; ray-optics
    /// keeps the quad only (the spheres' rough gold has no specular part there).
    #[test]
    fn mirror_groups_are_the_connected_smooth_pieces() {
        let s = crate::scene::load_str(
            r#"
            [camera]
            position = [0, 1, 3]
            look_at = [0, 0, 0]
            fov = 40
            resolution = [8, 8]
            [[material]]
            name = "gold"
            type = "rough_conductor"
            ior = "au"
            sigma_h = 0.02
            psd = { type = "gaussian", correlation_length = 1.0 }
            [[material]]
            name = "shiny"
            type = "plastic"
            albedo = 0.5
            [[material]]
            name = "floor"
            type = "lambertian"
            albedo = 0.5
            [[material]]
            name = "lamp"
            type = "lambertian"
            albedo = 0.0
            emission = { spectrum = "D65", scale = 1.0 }
            [[shape]]
            type = "sphere"
            radius = 0.2
            subdivisions = 1
            material = "gold"
            [[shape]]
            type = "sphere"
            radius = 0.4
            subdivisions = 1
            material = "gold"
            transform = { translate = [1.0, 0.0, 0.0] }
            [[shape]]
            type = "quad"
            size = [1.0, 1.0]
            material = "shiny"
            transform = { translate = [0.0, 0.0, -1.0] }
            [[shape]]
            type = "quad"
            size = [4.0, 4.0]
            material = "floor"
            transform = { rotate = [-90, 0, 0], translate = [0.0, -0.5, 0.0] }
            [[shape]]
            type = "quad"
            size = [0.5, 0.5]
            material = "lamp"
            transform = { rotate = [90, 0, 0], translate = [0.0, 2.0, 0.0] }
            "#,
            std::path::Path::new("mirrors.toml"),
        )
        .unwrap();
        let groups = mirror_groups(&s, RenderMode::SampleSolve);
        let sizes: Vec<usize> = groups.iter().map(Vec::len).collect();
        assert_eq!(sizes, vec![80, 80, 2]);
        let t = light_tables(&s, true, RenderMode::SampleSolve);
        assert_eq!((t.mirror_count, t.mirror_group_count), (162, 3));
        let base = t.emitter_count + 1;
        let table = &t.emitter_cdf[base..base + 3 * layout::MIRROR_GROUP_FLOATS as usize];
        let area = |g: &[u32]| g.iter().map(|&x| triangle_area(&s, x as usize) as f64).sum::<f64>();
        let total: f64 = groups.iter().map(|g| area(g)).sum();
        for (g, tris) in groups.iter().enumerate() {
            let rec = &table[g * 8..g * 8 + 8];
            assert_eq!(rec[1].to_bits() as usize, tris.len());
            assert!((((rec[3] - rec[2]) as f64) - area(tris) / total).abs() < 1e-6);
            for &x in tris {
                assert_eq!(t.triangle_light_pdf[x as usize], -(1.0 + g as f32));
            }
        }
        let rays = mirror_groups(&s, RenderMode::RayOptics);
        assert_eq!(rays.iter().map(Vec::len).collect::<Vec<_>>(), vec![2]);
        // Switched off, no caster is marked.
        let off = light_tables(&s, false, RenderMode::SampleSolve);
        assert_eq!(off.mirror_count, 0);
        assert!(off.triangle_light_pdf.iter().all(|&p| p >= 0.0));
    }
}

#[cfg(test)]
mod caster_tests {
    use super::*;

    /// A glass box 2 × 0.2 × 2 m at the origin, seen from above, with `extra` shapes and lights.
    fn glass_box(extra: &str) -> Scene {
        glass_box_sized([2.0, 0.2, 2.0], extra)
    }

    /// `glass_box` of `size` (m).
    fn glass_box_sized(size: [f64; 3], extra: &str) -> Scene {
        let [sx, sy, sz] = size;
        let text = format!(
            r#"
            [camera]
            position = [0, 1, 3]
            look_at = [0, 0, 0]
            fov = 40
            resolution = [8, 8]
            [[material]]
            name = "glass"
            type = "dielectric"
            ior = 1.5
            [[shape]]
            type = "box"
            size = [{sx:?}, {sy:?}, {sz:?}]
            material = "glass"
            {extra}
            "#
        );
        crate::scene::load_str(&text, std::path::Path::new("casters.toml")).unwrap()
    }

    /// A long thin glass bar: its end faces' two triangles form a plane group each, its long
    /// faces (50 × their triangles' √area) are split into their triangles, which a chain's
    /// damped Newton steps from the far end could not cross.
    #[test]
    fn plane_groups_pair_coplanar_triangles_within_reach() {
        let sun = r#"
            [[light]]
            type = "distant"
            direction = [0.0, -1.0, 0.0]
            irradiance = 1.0
            "#;
        let s = glass_box(sun);
        let casters: Vec<u32> = caster_triangles(&s, RenderMode::SampleSolve).collect();
        let groups = caster_plane_groups(&s, &casters);
        assert_eq!(groups.iter().collect::<std::collections::HashSet<_>>().len(), 6);
        let bar = glass_box_sized([10.0, 0.01, 0.01], sun);
        let casters: Vec<u32> = caster_triangles(&bar, RenderMode::SampleSolve).collect();
        let groups = caster_plane_groups(&bar, &casters);
        for (k, &t) in casters.iter().enumerate() {
            let end = triangle_cross(&bar, t as usize).normalize().x.abs() > 0.99;
            let mates = groups.iter().filter(|&&g| g == groups[k]).count();
            assert_eq!(mates, if end { 2 } else { 1 }, "caster {k} (end face: {end})");
        }
    }

    /// A glass box under a lamp quad and a point light, with a distant light, and a smooth glass
    /// sphere: the box's flat triangles are the casters (the curved sphere is left to BSDF
    /// sampling); one caster CDF per light (distant, the emitters, the point light); from the
    /// lamps above, only the box's top face can be entered, so its two triangles share the CDF.
    #[test]
    fn refraction_casters_get_a_cdf_per_light_and_lamps_see_the_faces_they_front() {
        let s = glass_box(
            r#"
            [[material]]
            name = "lamp"
            type = "lambertian"
            albedo = 0.0
            emission = { spectrum = "D65", scale = 1.0 }
            [[shape]]
            type = "quad"
            size = [0.3, 0.3]
            material = "lamp"
            transform = { rotate = [90, 0, 0], translate = [0.0, 1.0, 0.0] }
            [[shape]]
            type = "sphere"
            radius = 0.2
            subdivisions = 2
            material = "glass"
            transform = { translate = [0.0, 0.5, 0.0] }
            [[light]]
            type = "point"
            position = [0.0, 1.0, 0.0]
            intensity = 1.0
            [[light]]
            type = "distant"
            direction = [1.0, -1.0, 0.0]
            irradiance = 1.0
            "#,
        );
        assert!(manifold_applies(&s, RenderMode::SampleSolve));
        let t = light_tables(&s, true, RenderMode::SampleSolve);
        assert_eq!((t.emitter_count, t.caster_count), (2, 12));
        let casters = &t.emitter_triangles[2..14];
        let cdfs: Vec<&[f32]> = t.emitter_cdf[3..3 + 3 * 25].chunks(25).map(|c| &c[..13]).collect();
        let top = |k: usize| triangle_cross(&s, casters[k] as usize).normalize().y > 0.99;
        for (light, cdf) in cdfs.iter().enumerate() {
            assert_eq!(cdf[12], 1.0, "light {light}");
            for k in 0..12 {
                let p = cdf[k + 1] - cdf[k];
                let facing = triangle_cross(&s, casters[k] as usize).normalize();
                if light == 0 {
                    // The distant light travels along (1, −1, 0): the top and the −x side.
                    assert_eq!(
                        p > 0.0,
                        facing.y > 0.99 || facing.x < -0.99,
                        "distant light, caster {k}"
                    );
                } else {
                    assert_eq!(p > 0.0, top(k), "lamp {light}, caster {k}");
                    if top(k) {
                        assert!((p - 0.5).abs() < 1e-6, "lamp {light}, caster {k}: {p}");
                    }
                }
            }
        }
        // The plane groups: each face's two triangles; under the distant light a face's
        // probability is the sum of its two triangles', from a lamp each triangle's own.
        let groups: Vec<u32> = t.emitter_cdf[3 + 3 * 25..3 + 3 * 25 + 12]
            .iter()
            .map(|g| g.to_bits())
            .collect();
        for k in 0..12 {
            let mates: Vec<usize> = (0..12).filter(|&j| groups[j] == groups[k]).collect();
            assert_eq!(mates.len(), 2, "caster {k}: group {mates:?}");
            let n = |j: usize| triangle_cross(&s, casters[j] as usize).normalize();
            assert!(n(mates[0]).dot(n(mates[1])) > 0.999);
            for (light, block) in t.emitter_cdf[3..3 + 3 * 25].chunks(25).enumerate() {
                let p = |j: usize| block[j + 1] - block[j];
                let expected = if light == 0 { p(mates[0]) + p(mates[1]) } else { p(k) };
                assert!((block[13 + k] - expected).abs() < 1e-6, "light {light}, caster {k}");
            }
        }
        // An environment is no chain endpoint: glass under the sky alone is not chained.
        let sky = glass_box(
            r#"
            [[light]]
            type = "environment"
            radiance = 1.0
            "#,
        );
        assert!(!manifold_applies(&sky, RenderMode::SampleSolve));
    }
}
