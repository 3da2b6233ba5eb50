//! Wavefront OBJ meshes (via `tobj`): triangulated, vertex normals and texture coordinates
//! used when present.

use super::shapes::{tri_cross, Geometry};
use glam::Vec3;
use std::path::Path;

/// Load every model of the OBJ file at `path` as one local-space [`Geometry`].
///
/// If the file has per-vertex normals they become the shading normals, and each triangle's
/// winding is made to agree with them (flipped if its geometric normal points away from the
/// mean of its vertex normals). Otherwise the triangles are flat shaded: their vertices are
/// unshared and get the face normal. Errors are messages naming `path`.
pub fn load_obj(path: &Path) -> Result<Geometry, String> {
    // `..Default::default()` covers fields that only exist with some tobj features.
    #[allow(clippy::needless_update)]
    let opts = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let (models, _materials) =
        tobj::load_obj(path, &opts).map_err(|e| format!("cannot load OBJ file {}: {e}", path.display()))?;
    let mut g = Geometry::default();
    for m in &models {
        let mesh = &m.mesh;
        let np = mesh.positions.len() / 3;
        let pos: Vec<Vec3> = mesh
            .positions
            .chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect();
        if let Some(i) = pos.iter().position(|p| !p.is_finite()) {
            return Err(format!(
                "cannot load OBJ file {}: vertex {} of object `{}` is not finite",
                path.display(),
                i + 1,
                m.name
            ));
        }
        let has_normals = mesh.normals.len() == mesh.positions.len() && np > 0;
        let nrm: Vec<Vec3> = if has_normals {
            mesh.normals
                .chunks_exact(3)
                .map(|c| Vec3::new(c[0], c[1], c[2]).normalize_or_zero())
                .collect()
        } else {
            Vec::new()
        };
        let uv: Vec<glam::Vec2> = if mesh.texcoords.len() == 2 * np {
            mesh.texcoords
                .chunks_exact(2)
                .map(|c| glam::Vec2::new(c[0], c[1]))
                .collect()
        } else {
            vec![glam::Vec2::ZERO; np]
        };
        if let Some(i) = uv.iter().position(|t| !t.is_finite()) {
            return Err(format!(
                "cannot load OBJ file {}: texture coordinate {} of object `{}` is not finite",
                path.display(),
                i + 1,
                m.name
            ));
        }
        let mut tris = Vec::with_capacity(mesh.indices.len() / 3);
        for t in mesh.indices.chunks_exact(3) {
            if t.iter().any(|&i| i as usize >= np) {
                return Err(format!(
                    "cannot load OBJ file {}: face index out of range in object `{}`",
                    path.display(),
                    m.name
                ));
            }
            tris.push([t[0], t[1], t[2]]);
        }
        if has_normals && nrm.iter().all(|n| n.is_finite() && *n != Vec3::ZERO) {
            let base = g.positions.len() as u32;
            g.positions.extend_from_slice(&pos);
            g.normals.extend_from_slice(&nrm);
            g.uvs.extend_from_slice(&uv);
            for mut t in tris {
                let ng = tri_cross(&pos, &t);
                let ns: Vec3 = t.iter().map(|&i| nrm[i as usize]).sum();
                if ng.dot(ns) < 0.0 {
                    t.swap(1, 2);
                }
                g.indices.push(t.map(|i| i + base));
            }
        } else {
            for t in tris {
                let n = tri_cross(&pos, &t).normalize_or_zero();
                let base = g.positions.len() as u32;
                for &i in &t {
                    g.positions.push(pos[i as usize]);
                    g.normals.push(n);
                    g.uvs.push(uv[i as usize]);
                }
                g.indices.push([base, base + 1, base + 2]);
            }
        }
    }
    if g.indices.is_empty() {
        return Err(format!("OBJ file {} contains no triangles", path.display()));
    }
    Ok(g)
}
