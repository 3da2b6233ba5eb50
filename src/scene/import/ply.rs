//! PLY meshes (ascii, binary_little_endian, binary_big_endian): the `vertex` element's x, y,
//! z (and nx, ny, nz when all present) and the `face` element's vertex index lists
//! (polygons fanned into triangles). Other elements and properties are skipped.

use crate::scene::shapes::Geometry;
use glam::Vec3;
use std::path::Path;

const MAX_ELEMENTS: usize = 1 << 28;

#[derive(Clone, Copy, PartialEq)]
enum Format {
    Ascii,
    Le,
    Be,
}

#[derive(Clone)]
enum Prop {
    Scalar(String, String),
    /// name, count type, item type
    List(String, String, String),
}

struct Element {
    name: String,
    count: usize,
    props: Vec<Prop>,
}

fn type_size(t: &str) -> Option<usize> {
    Some(match t {
        "char" | "uchar" | "int8" | "uint8" => 1,
        "short" | "ushort" | "int16" | "uint16" => 2,
        "int" | "uint" | "float" | "int32" | "uint32" | "float32" => 4,
        "double" | "float64" => 8,
        _ => return None,
    })
}

/// Reads values from the body in the file's format.
struct Body<'a> {
    fmt: Format,
    bytes: &'a [u8],
    pos: usize,
    words: std::str::SplitAsciiWhitespace<'a>,
}

impl Body<'_> {
    fn value(&mut self, t: &str) -> Result<f64, String> {
        if self.fmt == Format::Ascii {
            let w = self.words.next().ok_or("unexpected end of data")?;
            return w.parse::<f64>().map_err(|_| format!("`{w}` is not a number"));
        }
        let n = type_size(t).ok_or_else(|| format!("unknown property type `{t}`"))?;
        let b = self.bytes.get(self.pos..self.pos + n).ok_or("unexpected end of data")?;
        self.pos += n;
        let mut a = [0u8; 8];
        a[..n].copy_from_slice(b);
        if self.fmt == Format::Be {
            a[..n].reverse();
        }
        Ok(match t {
            "char" | "int8" => a[0] as i8 as f64,
            "uchar" | "uint8" => a[0] as f64,
            "short" | "int16" => i16::from_le_bytes([a[0], a[1]]) as f64,
            "ushort" | "uint16" => u16::from_le_bytes([a[0], a[1]]) as f64,
            "int" | "int32" => i32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            "uint" | "uint32" => u32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            "float" | "float32" => f32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            _ => f64::from_le_bytes(a),
        })
    }
}

/// The names PLY writers give the texture coordinates u and v.
const UV_NAMES: [&[&str]; 2] = [
    &["u", "s", "texture_u", "texture_s"],
    &["v", "t", "texture_v", "texture_t"],
];

pub fn read_ply(path: &Path) -> Result<Geometry, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    read_ply_bytes(&bytes).map_err(|e| format!("{}: invalid PLY file: {e}", path.display()))
}

fn read_ply_bytes(bytes: &[u8]) -> Result<Geometry, String> {
    let end = bytes
        .windows(10)
        .position(|w| w == b"end_header")
        .ok_or("no end_header")?;
    let header = std::str::from_utf8(&bytes[..end]).map_err(|_| "header is not text")?;
    let mut body_start = end + 10;
    while body_start < bytes.len() && bytes[body_start] != b'\n' {
        body_start += 1;
    }
    body_start += 1;
    let mut lines = header.lines();
    if lines.next().map(str::trim) != Some("ply") {
        return Err("does not start with `ply`".into());
    }
    let mut fmt = None;
    let mut elems: Vec<Element> = Vec::new();
    for l in lines {
        let w: Vec<&str> = l.split_ascii_whitespace().collect();
        match w.as_slice() {
            ["format", f, _] => {
                fmt = Some(match *f {
                    "ascii" => Format::Ascii,
                    "binary_little_endian" => Format::Le,
                    "binary_big_endian" => Format::Be,
                    other => return Err(format!("unknown format `{other}`")),
                })
            }
            ["element", name, count] => {
                let count: usize = count.parse().map_err(|_| format!("bad element count `{count}`"))?;
                if count > MAX_ELEMENTS {
                    return Err(format!("element `{name}` has too many items ({count})"));
                }
                elems.push(Element {
                    name: name.to_string(),
                    count,
                    props: Vec::new(),
                })
            }
            ["property", "list", ct, it, name] => elems
                .last_mut()
                .ok_or("property before element")?
                .props
                .push(Prop::List(name.to_string(), ct.to_string(), it.to_string())),
            ["property", t, name] => elems
                .last_mut()
                .ok_or("property before element")?
                .props
                .push(Prop::Scalar(name.to_string(), t.to_string())),
            _ => {}
        }
    }
    let fmt = fmt.ok_or("no format line")?;
    let body = bytes.get(body_start..).unwrap_or(&[]);
    let text = if fmt == Format::Ascii {
        std::str::from_utf8(body).map_err(|_| "ascii body is not text")?
    } else {
        ""
    };
    let mut r = Body {
        fmt,
        bytes: body,
        pos: 0,
        words: text.split_ascii_whitespace(),
    };
    let mut g = Geometry::default();
    let mut normals = Vec::new();
    let mut faces: Vec<Vec<usize>> = Vec::new();
    for e in &elems {
        for _ in 0..e.count {
            let mut v = [0.0f64; 8];
            let mut idx = Vec::new();
            for p in &e.props {
                match p {
                    Prop::Scalar(name, t) => {
                        let x = r.value(t)?;
                        if let Some(k) = ["x", "y", "z", "nx", "ny", "nz"].iter().position(|n| n == name) {
                            v[k] = x;
                        } else if let Some(k) = UV_NAMES.iter().position(|n| n.contains(&name.as_str())) {
                            v[6 + k] = x;
                        }
                    }
                    Prop::List(name, ct, it) => {
                        let n = r.value(ct)?;
                        if !(0.0..=1024.0).contains(&n) {
                            return Err(format!("list of {n} items"));
                        }
                        for _ in 0..n as usize {
                            let x = r.value(it)?;
                            if e.name == "face" && (name == "vertex_indices" || name == "vertex_index") {
                                idx.push(x);
                            }
                        }
                    }
                }
            }
            if e.name == "vertex" {
                g.positions.push(Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32));
                normals.push(Vec3::new(v[3] as f32, v[4] as f32, v[5] as f32).normalize_or_zero());
                g.uvs.push(glam::Vec2::new(v[6] as f32, v[7] as f32));
            } else if e.name == "face" {
                faces.push(idx.iter().map(|&x| x as usize).collect());
            }
        }
    }
    let has_normals = elems.iter().any(|e| {
        e.name == "vertex"
            && ["nx", "ny", "nz"]
                .iter()
                .all(|n| e.props.iter().any(|p| matches!(p, Prop::Scalar(m, _) if m == n)))
    });
    let nv = g.positions.len();
    for f in faces {
        if f.iter().any(|&i| i >= nv) {
            return Err("face index out of range".into());
        }
        for k in 1..f.len().saturating_sub(1) {
            g.indices.push([f[0] as u32, f[k] as u32, f[k + 1] as u32]);
        }
    }
    if g.positions.iter().any(|p| !p.is_finite()) {
        return Err("a vertex is not finite".into());
    }
    if g.uvs.iter().any(|t| !t.is_finite()) {
        return Err("a texture coordinate is not finite".into());
    }
    if g.indices.is_empty() {
        return Err("no faces".into());
    }
    if has_normals {
        g.normals = normals;
        super::mitsuba::orient_to_normals(&mut g);
        Ok(g)
    } else {
        Ok(super::mitsuba::flat(&g))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_and_binary() {
        let a = b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
        let g = read_ply_bytes(a).unwrap();
        assert_eq!(g.indices.len(), 2);
        let mut b = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n".to_vec();
        for p in [[0f32, 0., 0.], [1., 0., 0.], [0., 1., 0.]] {
            for c in p {
                b.extend_from_slice(&c.to_le_bytes());
            }
        }
        b.push(3);
        for i in [0u32, 1, 2] {
            b.extend_from_slice(&i.to_le_bytes());
        }
        let g = read_ply_bytes(&b).unwrap();
        assert_eq!(g.indices.len(), 1);
        assert!(read_ply_bytes(&b[..b.len() - 2]).is_err());
        assert!(read_ply_bytes(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n").is_err());
    }
}
