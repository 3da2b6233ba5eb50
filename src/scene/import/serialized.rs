//! Mitsuba's `serialized` mesh format: a sequence of zlib-compressed meshes, each after a
//! header (u16 0x041C, u16 version 3 or 4), and at the end of the file a table of their
//! byte offsets (u64 in version 4, u32 in version 3) followed by the mesh count (u32). All
//! little-endian. A compressed mesh is: u32 flags, (version 4) a NUL-terminated name, u64
//! vertex count, u64 triangle count, positions, normals (flag 0x1), UVs (0x2), colours (0x8),
//! then triangle indices (u32, or u64 beyond 2³² vertices); floats are f32 (flag 0x1000) or
//! f64 (0x2000).

use crate::scene::shapes::Geometry;
use flate2::read::ZlibDecoder;
use glam::Vec3;
use std::io::Read;
use std::path::Path;

const MAGIC: u16 = 0x041C;
const HAS_NORMALS: u32 = 0x0001;
const HAS_UVS: u32 = 0x0002;
const HAS_COLORS: u32 = 0x0008;
const FACE_NORMALS: u32 = 0x0010;
const SINGLE: u32 = 0x1000;
const DOUBLE: u32 = 0x2000;
/// Largest mesh accepted (vertices or triangles).
const MAX_ELEMENTS: u64 = 1 << 28;

fn u16_at(b: &[u8], o: usize) -> Option<u16> {
    Some(u16::from_le_bytes(b.get(o..o + 2)?.try_into().ok()?))
}
fn u32_at(b: &[u8], o: usize) -> Option<u32> {
    Some(u32::from_le_bytes(b.get(o..o + 4)?.try_into().ok()?))
}
fn u64_at(b: &[u8], o: usize) -> Option<u64> {
    Some(u64::from_le_bytes(b.get(o..o + 8)?.try_into().ok()?))
}

/// Mesh `index` of the serialized file at `path`, with its vertex normals unless the file
/// asks for face normals (then flat shaded).
pub fn read_serialized(path: &Path, index: u64) -> Result<Geometry, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let bad = |what: &str| format!("{} is not a valid Mitsuba serialized file: {what}", path.display());
    let version = match (u16_at(&bytes, 0), u16_at(&bytes, 2)) {
        (Some(MAGIC), Some(v @ (3 | 4))) => v,
        (Some(MAGIC), Some(v)) => return Err(bad(&format!("unsupported version {v}"))),
        _ => return Err(bad("bad header")),
    };
    let n = bytes.len();
    let count = n
        .checked_sub(4)
        .and_then(|o| u32_at(&bytes, o))
        .ok_or_else(|| bad("truncated"))? as u64;
    if index >= count {
        return Err(format!(
            "{}: shape_index {index} is out of range (the file holds {count} meshes)",
            path.display()
        ));
    }
    let offset = if version == 3 {
        let o = (n as u64)
            .checked_sub(4 * (count + 1 - index))
            .ok_or_else(|| bad("truncated offset table"))?;
        u32_at(&bytes, o as usize).map(u64::from)
    } else {
        let o = (n as u64)
            .checked_sub(8 * (count - index) + 4)
            .ok_or_else(|| bad("truncated offset table"))?;
        u64_at(&bytes, o as usize)
    }
    .ok_or_else(|| bad("truncated offset table"))? as usize;
    if u16_at(&bytes, offset) != Some(MAGIC) {
        return Err(bad(&format!("mesh {index} has no header at byte {offset}")));
    }
    let start = offset + 4;
    if start > n {
        return Err(bad("truncated"));
    }
    let mut data = Vec::new();
    ZlibDecoder::new(&bytes[start..])
        .read_to_end(&mut data)
        .map_err(|e| bad(&format!("mesh {index}: cannot decompress: {e}")))?;
    parse_mesh(&data, version).map_err(|e| bad(&format!("mesh {index}: {e}")))
}

fn parse_mesh(d: &[u8], version: u16) -> Result<Geometry, String> {
    let short = || "truncated mesh data".to_string();
    let flags = u32_at(d, 0).ok_or_else(short)?;
    let mut o = 4;
    if version == 4 {
        let len = d[o..].iter().position(|&b| b == 0).ok_or_else(short)?;
        o += len + 1;
    }
    let nv = u64_at(d, o).ok_or_else(short)?;
    let nt = u64_at(d, o + 8).ok_or_else(short)?;
    o += 16;
    if nv > MAX_ELEMENTS || nt > MAX_ELEMENTS {
        return Err(format!("{nv} vertices, {nt} triangles: too large"));
    }
    let (nv, nt) = (nv as usize, nt as usize);
    let fsize = if flags & DOUBLE != 0 {
        8
    } else if flags & SINGLE != 0 {
        4
    } else {
        return Err("neither single nor double precision".into());
    };
    let read_f = |at: usize| -> Option<f32> {
        if fsize == 4 {
            Some(f32::from_le_bytes(d.get(at..at + 4)?.try_into().ok()?))
        } else {
            Some(f64::from_le_bytes(d.get(at..at + 8)?.try_into().ok()?) as f32)
        }
    };
    let vec3s = |at: usize, count: usize| -> Option<Vec<Vec3>> {
        (0..count)
            .map(|i| {
                let b = at + i * 3 * fsize;
                Some(Vec3::new(read_f(b)?, read_f(b + fsize)?, read_f(b + 2 * fsize)?))
            })
            .collect()
    };
    let positions = vec3s(o, nv).ok_or_else(short)?;
    o += nv * 3 * fsize;
    let mut normals = Vec::new();
    if flags & HAS_NORMALS != 0 {
        normals = vec3s(o, nv).ok_or_else(short)?;
        o += nv * 3 * fsize;
    }
    let mut uvs = Vec::new();
    if flags & HAS_UVS != 0 {
        uvs = (0..nv)
            .map(|i| {
                let b = o + i * 2 * fsize;
                Some(glam::Vec2::new(read_f(b)?, read_f(b + fsize)?))
            })
            .collect::<Option<Vec<_>>>()
            .ok_or_else(short)?;
        o += nv * 2 * fsize;
    }
    if flags & HAS_COLORS != 0 {
        o += nv * 3 * fsize;
    }
    let wide = nv > u32::MAX as usize;
    let mut indices = Vec::with_capacity(nt.min(d.len() / 12));
    for t in 0..nt {
        let mut tri = [0u32; 3];
        for (k, v) in tri.iter_mut().enumerate() {
            let i = if wide {
                u64_at(d, o + (t * 3 + k) * 8).ok_or_else(short)? as usize
            } else {
                u32_at(d, o + (t * 3 + k) * 4).ok_or_else(short)? as usize
            };
            if i >= nv {
                return Err(format!("triangle {t} has vertex index {i} >= {nv}"));
            }
            *v = i as u32;
        }
        indices.push(tri);
    }
    if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
        return Err(format!("vertex {i} is not finite"));
    }
    if let Some(i) = uvs.iter().position(|t| !t.is_finite()) {
        return Err(format!("texture coordinate {i} is not finite"));
    }
    if flags & FACE_NORMALS != 0 {
        normals.clear();
    }
    let mut g = Geometry {
        positions,
        normals: normals.iter().map(|n| n.normalize_or_zero()).collect(),
        indices,
        uvs,
    };
    if g.normals.is_empty() {
        g = super::mitsuba::flat(&g);
    } else {
        super::mitsuba::orient_to_normals(&mut g);
    }
    Ok(g)
}

/// Positions, normals (may be empty) and triangles of one mesh.
#[cfg(test)]
pub(crate) type TestMesh = (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<[u32; 3]>);

/// A serialized (version 4, f32) file of `meshes`.
#[cfg(test)]
pub(crate) fn write_serialized(meshes: &[TestMesh]) -> Vec<u8> {
    use flate2::write::ZlibEncoder;
    use std::io::Write;
    let mut out = Vec::new();
    let mut offsets = Vec::new();
    for (p, n, t) in meshes {
        offsets.push(out.len() as u64);
        out.extend_from_slice(&MAGIC.to_le_bytes());
        out.extend_from_slice(&4u16.to_le_bytes());
        let mut m = Vec::new();
        let flags = SINGLE | if n.is_empty() { 0 } else { HAS_NORMALS };
        m.extend_from_slice(&flags.to_le_bytes());
        m.extend_from_slice(b"mesh\0");
        m.extend_from_slice(&(p.len() as u64).to_le_bytes());
        m.extend_from_slice(&(t.len() as u64).to_le_bytes());
        for v in p.iter().chain(n.iter()) {
            for c in v {
                m.extend_from_slice(&c.to_le_bytes());
            }
        }
        for tri in t {
            for i in tri {
                m.extend_from_slice(&i.to_le_bytes());
            }
        }
        let mut z = ZlibEncoder::new(Vec::new(), flate2::Compression::default());
        let _ = z.write_all(&m);
        out.extend_from_slice(&z.finish().unwrap_or_default());
    }
    for o in &offsets {
        out.extend_from_slice(&o.to_le_bytes());
    }
    out.extend_from_slice(&(meshes.len() as u32).to_le_bytes());
    out
}
