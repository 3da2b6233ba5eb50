//! glTF 2.0 scenes (`.gltf` with external or embedded `data:` buffers, and `.glb`): translated
//! into glint's TOML scene text (camera, materials, lights) plus one [`ExtraMesh`] per
//! triangle primitive (in world space), and loaded with the TOML loader. Every mapping,
//! approximation and ignored construct is recorded in an [`ImportReport`]; errors are
//! [`SceneError`]s naming the file, the JSON line and column where the parser has them, and the
//! glTF path of the element (`meshes[0].primitives[1].attributes.POSITION`). The mapping per
//! material property is documented in docs/scene-format.md ("glTF 2.0").

use super::{toml_number as tn, toml_string as ts, toml_vec as tv, ImportReport, Imported, ReportEntry, ReportKind};
use crate::scene::load::{load_str_with_extras, ExtraMesh};
use crate::scene::shapes::Geometry;
use crate::scene::SceneError;
use crate::scene::UvTexture;
use glam::{DMat4, DVec3, Vec3};
use std::path::{Path, PathBuf};

type R<T> = Result<T, SceneError>;

/// Whether `path` names a glTF scene (`.gltf` or `.glb`).
pub fn is_gltf(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}

/// Import the glTF file at `path`. `defines` are the scene parameters of `-D NAME=VALUE`; glTF
/// takes one, `camera`: the name of the camera (or of its node) to render through, instead of
/// the scene's first.
pub fn import(path: &Path, defines: &[(String, String)]) -> R<Imported> {
    let bytes = std::fs::read(path).map_err(|e| err(path, "scene", format!("cannot read glTF file: {e}")))?;
    import_slice_with(&bytes, path, defines)
}

/// Import glTF (JSON or GLB) `bytes`; `path` names it in errors and resolves buffer files.
pub fn import_slice(bytes: &[u8], path: &Path) -> R<Imported> {
    import_slice_with(bytes, path, &[])
}

/// [`import_slice`] with the scene parameters of [`import`].
pub fn import_slice_with(bytes: &[u8], path: &Path, defines: &[(String, String)]) -> R<Imported> {
    let mut camera_name = None;
    for (k, v) in defines {
        if k != "camera" {
            return Err(err(
                path,
                "-D",
                format!("{k}={v}: a glTF scene takes only -D camera=NAME"),
            ));
        }
        camera_name = Some(v.clone());
    }
    check_indices(path, bytes)?;
    // The gltf crate's validation indexes some arrays unchecked: a panic there is an error too.
    let parsed = std::panic::catch_unwind(|| gltf::Gltf::from_slice(bytes)).map_err(|_| {
        err(
            path,
            "document",
            "the glTF validator failed on this file (an index out of range?)".into(),
        )
    })?;
    let gltf = parsed.map_err(|e| parse_error(path, bytes, e))?;
    let mut cx = Ctx {
        keys: if bytes.starts_with(b"glTF") {
            Vec::new()
        } else {
            top_level_keys(bytes)
        },
        path: path.to_path_buf(),
        dir: path.parent().unwrap_or(Path::new("")).to_path_buf(),
        report: Vec::new(),
        materials: Vec::new(),
        meshes: Vec::new(),
        lights: Vec::new(),
        images: Vec::new(),
        doc: None,
        camera: None,
        camera_name,
        cameras_seen: Vec::new(),
        bounds: (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        primitives: 0,
    };
    let buffers = cx.buffers(&gltf)?;
    let doc = &gltf.document;
    // Only the iridescence extension names textures by JSON index (Ctx::extension_texture).
    if doc.extensions_used().any(|e| e == "KHR_materials_iridescence") {
        cx.doc = Some(doc.clone());
    }
    for ext in doc.extensions_used() {
        if !SUPPORTED_EXTENSIONS.contains(&ext) {
            let kind = if doc.extensions_required().any(|r| r == ext) {
                "required by the file"
            } else {
                "used by the file"
            };
            cx.note(
                ReportKind::Ignored,
                "extensionsUsed",
                format!("extension {ext} ({kind}) is not supported and was ignored"),
            );
        }
    }
    let scene = match doc.default_scene().or_else(|| doc.scenes().next()) {
        Some(s) => s,
        None => return Err(err(path, "scenes", "the file has no scene".into())),
    };
    for node in scene.nodes() {
        cx.node(&node, DMat4::IDENTITY, &buffers, 0)?;
    }
    if cx.meshes.is_empty() {
        return Err(err(
            path,
            "meshes",
            format!("scene {} has no triangle mesh", scene.index()),
        ));
    }
    cx.finish()
}

/// The extensions this importer reads (docs/scene-format.md "glTF 2.0").
const SUPPORTED_EXTENSIONS: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_materials_ior",
    "KHR_materials_transmission",
    "KHR_materials_volume",
    "KHR_materials_specular",
    "KHR_materials_iridescence",
];

/// Node hierarchies deeper than this are refused (a cycle, or a hostile file).
const MAX_NODE_DEPTH: usize = 256;

/// An error at the glTF element `field`.
fn err(path: &Path, field: &str, message: String) -> SceneError {
    SceneError {
        file: path.to_path_buf(),
        line: 1,
        column: 1,
        field: field.into(),
        message,
    }
}

/// A parse or validation error of the gltf crate, at its JSON line and column where known.
fn parse_error(path: &Path, bytes: &[u8], e: gltf::Error) -> SceneError {
    match e {
        gltf::Error::Deserialize(j) => SceneError {
            file: path.to_path_buf(),
            line: j.line().max(1),
            column: j.column().max(1),
            field: "json".into(),
            message: format!("malformed glTF JSON: {j}"),
        },
        gltf::Error::Validation(list) => {
            let (first, what) = list
                .first()
                .map(|(p, v)| (p.to_string(), v.to_string()))
                .unwrap_or_else(|| ("document".into(), "invalid".into()));
            let more = if list.len() > 1 {
                format!(" (and {} more problems)", list.len() - 1)
            } else {
                String::new()
            };
            let mut e = err(path, &first, format!("invalid glTF: {what}{more}"));
            if let Some((line, column)) = json_position(bytes, &first) {
                e.line = line;
                e.column = column;
            }
            e
        }
        other => err(path, "file", format!("cannot read glTF: {other}")),
    }
}

/// Checks that every index a mesh primitive holds (attributes, indices, material) names an
/// existing accessor or material, before the gltf crate's validation reads through them.
fn check_indices(path: &Path, bytes: &[u8]) -> R<()> {
    let json: std::borrow::Cow<[u8]> = if bytes.starts_with(b"glTF") {
        match gltf::Glb::from_slice(bytes) {
            Ok(g) => g.json,
            Err(_) => return Ok(()), // the parser reports it
        }
    } else {
        std::borrow::Cow::Borrowed(bytes)
    };
    let Ok(v) = serde_json::from_slice::<serde_json::Value>(&json) else {
        return Ok(()); // the parser reports it, with its line and column
    };
    let len = |k: &str| v.get(k).and_then(|a| a.as_array()).map_or(0, |a| a.len());
    let (accessors, materials) = (len("accessors"), len("materials"));
    let meshes = v.get("meshes").and_then(|m| m.as_array()).cloned().unwrap_or_default();
    for (mi, mesh) in meshes.iter().enumerate() {
        let prims = mesh
            .get("primitives")
            .and_then(|p| p.as_array())
            .cloned()
            .unwrap_or_default();
        for (pi, prim) in prims.iter().enumerate() {
            let at = format!("meshes[{mi}].primitives[{pi}]");
            let mut refs: Vec<(String, &serde_json::Value, usize, &str)> = Vec::new();
            if let Some(attrs) = prim.get("attributes").and_then(|a| a.as_object()) {
                for (name, idx) in attrs {
                    refs.push((format!("{at}.attributes.{name}"), idx, accessors, "accessors"));
                }
            }
            if let Some(idx) = prim.get("indices") {
                refs.push((format!("{at}.indices"), idx, accessors, "accessors"));
            }
            if let Some(idx) = prim.get("material") {
                refs.push((format!("{at}.material"), idx, materials, "materials"));
            }
            for (field, idx, n, what) in refs {
                match idx.as_u64() {
                    Some(i) if (i as usize) < n => {}
                    _ => {
                        let mut e = err(
                            path,
                            &field,
                            format!("{idx} is not an index into the file's {n} {what}"),
                        );
                        if let Some((line, column)) = json_position(&json, "meshes") {
                            e.line = line;
                            e.column = column;
                        }
                        return Err(e);
                    }
                }
            }
        }
    }
    Ok(())
}

/// Line and column of each key of a JSON text's root object, in one pass.
fn top_level_keys(bytes: &[u8]) -> Vec<(Vec<u8>, (usize, usize))> {
    let mut out = Vec::new();
    let (mut depth, mut i, mut line, mut line_start) = (0usize, 0usize, 1usize, 0usize);
    while i < bytes.len() {
        match bytes[i] {
            b'\n' => {
                line += 1;
                line_start = i + 1;
            }
            b'{' | b'[' => depth += 1,
            b'}' | b']' => depth = depth.saturating_sub(1),
            b'"' => {
                let start = i;
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
                let mut j = i + 1;
                while j < bytes.len() && bytes[j].is_ascii_whitespace() {
                    j += 1;
                }
                if depth == 1 && bytes.get(j) == Some(&b':') {
                    let name = bytes[start + 1..i.min(bytes.len())].to_vec();
                    out.push((name, (line, start - line_start + 1)));
                }
            }
            _ => {}
        }
        i += 1;
    }
    out
}

/// Line and column of the root key that a glTF path starts with (`meshes[0]…` → `"meshes"`).
fn key_position(keys: &[(Vec<u8>, (usize, usize))], gltf_path: &str) -> Option<(usize, usize)> {
    let key = gltf_path.split(['.', '[']).next()?.as_bytes();
    keys.iter().find(|(k, _)| k == key).map(|(_, at)| *at)
}

/// [`key_position`] in a JSON text.
fn json_position(bytes: &[u8], gltf_path: &str) -> Option<(usize, usize)> {
    key_position(&top_level_keys(bytes), gltf_path)
}

struct Ctx {
    /// The root keys of a `.gltf` file's JSON and their lines and columns (none for a `.glb`).
    keys: Vec<(Vec<u8>, (usize, usize))>,
    path: PathBuf,
    dir: PathBuf,
    report: Vec<ReportEntry>,
    /// (glTF material index or None for the default material, glint name, TOML body).
    materials: Vec<(Option<usize>, String, String)>,
    meshes: Vec<ExtraMesh>,
    /// TOML `[[light]]` tables.
    lights: Vec<String>,
    /// Decoded images (`albedo_texture = { embedded = NAME }`), named by glTF image index
    /// (`_linear` for those read as data).
    images: Vec<(String, UvTexture)>,
    /// The document, for textures named by index in extensions the gltf crate does not parse.
    doc: Option<gltf::Document>,
    camera: Option<String>,
    /// The camera `-D camera=NAME` asks for, and the names of the cameras met.
    camera_name: Option<String>,
    cameras_seen: Vec<String>,
    bounds: (DVec3, DVec3),
    primitives: usize,
}

/// A glTF (f32) value as the f64 of its shortest decimal form: 1.33f32 → 1.33, not 1.3300000429.
fn dec(x: f32) -> f64 {
    x.to_string().parse().unwrap_or(x as f64)
}
fn rgb(c: [f32; 3]) -> String {
    format!("{{ rgb = [{}, {}, {}] }}", tn(dec(c[0])), tn(dec(c[1])), tn(dec(c[2])))
}

impl Ctx {
    fn note(&mut self, kind: ReportKind, element: &str, text: String) {
        let (line, column) = self.position(element);
        self.report.push(ReportEntry {
            file: self.path.clone(),
            line,
            column,
            kind,
            element: element.into(),
            text,
        });
    }

    fn err(&self, field: &str, message: String) -> SceneError {
        let mut e = err(&self.path, field, message);
        (e.line, e.column) = self.position(field);
        e
    }

    /// Line and column of the top-level key of a glTF path in a `.gltf` file (1:1 in a `.glb`).
    fn position(&self, gltf_path: &str) -> (usize, usize) {
        key_position(&self.keys, gltf_path).unwrap_or((1, 1))
    }

    /// The bytes of every buffer: the GLB blob, a `data:` URI or a file beside the scene.
    fn buffers(&mut self, gltf: &gltf::Gltf) -> R<Vec<Vec<u8>>> {
        let mut out = Vec::new();
        for b in gltf.document.buffers() {
            let field = format!("buffers[{}]", b.index());
            let data = match b.source() {
                gltf::buffer::Source::Bin => gltf
                    .blob
                    .clone()
                    .ok_or_else(|| self.err(&field, "refers to the GLB binary chunk, which the file lacks".into()))?,
                gltf::buffer::Source::Uri(uri) => {
                    if let Some(rest) = uri.strip_prefix("data:") {
                        let (_, payload) = rest
                            .split_once(";base64,")
                            .ok_or_else(|| self.err(&field, "a data: URI must be base64-encoded".into()))?;
                        base64_decode(payload).map_err(|m| self.err(&field, format!("bad base64 data: {m}")))?
                    } else {
                        let file = self.dir.join(percent_decode(uri));
                        std::fs::read(&file).map_err(|e| {
                            self.err(
                                &(field.clone() + ".uri"),
                                format!("cannot read {}: {e}", file.display()),
                            )
                        })?
                    }
                }
            };
            if data.len() < b.length() {
                return Err(self.err(
                    &field,
                    format!("holds {} bytes, its byteLength is {}", data.len(), b.length()),
                ));
            }
            out.push(data);
        }
        Ok(out)
    }

    fn node(&mut self, node: &gltf::Node, parent: DMat4, buffers: &[Vec<u8>], depth: usize) -> R<()> {
        let field = format!("nodes[{}]", node.index());
        if depth > MAX_NODE_DEPTH {
            return Err(self.err(&field, format!("the node hierarchy is deeper than {MAX_NODE_DEPTH}")));
        }
        let m = node.transform().matrix();
        let local = DMat4::from_cols_array_2d(&m.map(|c| c.map(|x| x as f64)));
        let world = parent * local;
        if !world.is_finite() {
            return Err(self.err(&field, "its transform is not finite".into()));
        }
        if world.determinant().abs() < 1e-30 {
            // A zero scale is how exporters hide a node.
            self.note(
                ReportKind::Ignored,
                &field,
                "a singular (zero-scale) transform: the node and its children are hidden".into(),
            );
            return Ok(());
        }
        if let Some(mesh) = node.mesh() {
            self.mesh(&mesh, world, buffers)?;
        }
        if let Some(cam) = node.camera() {
            let names: Vec<String> = [cam.name(), node.name()]
                .into_iter()
                .flatten()
                .map(str::to_string)
                .collect();
            let wanted = self.camera_name.as_ref().is_none_or(|w| names.contains(w));
            self.cameras_seen.push(
                names
                    .first()
                    .cloned()
                    .unwrap_or_else(|| format!("cameras[{}]", cam.index())),
            );
            if wanted {
                self.camera(&cam, world, &field);
            }
        }
        if let Some(light) = node.light() {
            self.light(&light, world, &field)?;
        }
        for child in node.children() {
            self.node(&child, world, buffers, depth + 1)?;
        }
        Ok(())
    }

    fn mesh(&mut self, mesh: &gltf::Mesh, world: DMat4, buffers: &[Vec<u8>]) -> R<()> {
        let normal_m = world.inverse().transpose();
        for prim in mesh.primitives() {
            let field = format!("meshes[{}].primitives[{}]", mesh.index(), prim.index());
            if prim.mode() != gltf::mesh::Mode::Triangles {
                self.note(
                    ReportKind::Ignored,
                    &field,
                    format!("mode {:?}: only triangles render in glint", prim.mode()),
                );
                continue;
            }
            let reader = prim.reader(|b| buffers.get(b.index()).map(|v| v.as_slice()));
            let positions: Vec<Vec3> = reader
                .read_positions()
                .ok_or_else(|| {
                    self.err(
                        &(field.clone() + ".attributes.POSITION"),
                        "missing, or outside its buffer".into(),
                    )
                })?
                .map(|p| {
                    let q = world.transform_point3(DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64));
                    q.as_vec3()
                })
                .collect();
            if let Some(bad) = positions.iter().position(|p| !p.is_finite()) {
                return Err(self.err(
                    &(field.clone() + ".attributes.POSITION"),
                    format!("vertex {bad} is not finite"),
                ));
            }
            let normals: Vec<Vec3> = match reader.read_normals() {
                Some(n) => n
                    .map(|v| {
                        let w = normal_m.transform_vector3(DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64));
                        w.normalize_or_zero().as_vec3()
                    })
                    .collect(),
                None => Vec::new(),
            };
            if !normals.is_empty() && normals.len() != positions.len() {
                return Err(self.err(
                    &(field.clone() + ".attributes.NORMAL"),
                    format!("has {} entries for {} positions", normals.len(), positions.len()),
                ));
            }
            // glTF's uv (0, 0) is the image's top-left corner, glint's its bottom-left: v flips.
            let uvs: Vec<glam::Vec2> = match reader.read_tex_coords(0) {
                Some(t) => t.into_f32().map(|[u, v]| glam::Vec2::new(u, 1.0 - v)).collect(),
                None => Vec::new(),
            };
            if !uvs.is_empty() && uvs.len() != positions.len() {
                return Err(self.err(
                    &(field.clone() + ".attributes.TEXCOORD_0"),
                    format!("has {} entries for {} positions", uvs.len(), positions.len()),
                ));
            }
            if uvs.iter().any(|t| !t.is_finite()) {
                return Err(self.err(
                    &(field.clone() + ".attributes.TEXCOORD_0"),
                    "texture coordinates must be finite".to_string(),
                ));
            }
            let flat: Vec<u32> = match reader.read_indices() {
                Some(i) => i.into_u32().collect(),
                None => (0..positions.len() as u32).collect(),
            };
            if flat.len() % 3 != 0 {
                return Err(self.err(
                    &(field.clone() + ".indices"),
                    format!("{} indices are not whole triangles", flat.len()),
                ));
            }
            if let Some(bad) = flat.iter().find(|&&i| i as usize >= positions.len()) {
                return Err(self.err(
                    &(field.clone() + ".indices"),
                    format!("index {bad} is out of range for {} vertices", positions.len()),
                ));
            }
            // glTF's front faces wind counter-clockwise; a mirroring transform flips them.
            let mirrored = world.determinant() < 0.0;
            let indices: Vec<[u32; 3]> = flat
                .chunks_exact(3)
                .map(|t| {
                    if mirrored {
                        [t[0], t[2], t[1]]
                    } else {
                        [t[0], t[1], t[2]]
                    }
                })
                .collect();
            if indices.is_empty() {
                continue;
            }
            for p in &positions {
                let d = p.as_dvec3();
                self.bounds = (self.bounds.0.min(d), self.bounds.1.max(d));
            }
            let material = self.material(&prim.material(), buffers)?;
            self.meshes.push(ExtraMesh {
                material,
                geometry: Geometry {
                    positions,
                    normals,
                    indices,
                    uvs,
                },
            });
            self.primitives += 1;
        }
        Ok(())
    }

    /// The glint material of a glTF material (translated once), by name.
    fn material(&mut self, m: &gltf::Material, buffers: &[Vec<u8>]) -> R<String> {
        if let Some((_, name, _)) = self.materials.iter().find(|(i, _, _)| *i == m.index()) {
            return Ok(name.clone());
        }
        let field = match m.index() {
            Some(i) => format!("materials[{i}]"),
            None => "the default material".to_string(),
        };
        let name = match (m.index(), m.name()) {
            (Some(i), Some(n)) => format!("{i}_{n}"),
            (Some(i), None) => format!("material_{i}"),
            (None, _) => "gltf_default".to_string(),
        };
        let mut body = self.material_body(m, &field, buffers)?;
        // The base colour's texture multiplies the albedo of a Lambertian or plastic base.
        if let Some(info) = m.pbr_metallic_roughness().base_color_texture() {
            let tex_field = format!("{field}.pbrMetallicRoughness.baseColorTexture");
            let albedo = body.starts_with("type = \"lambertian\"") || body.starts_with("type = \"plastic\"");
            if !albedo || body.contains("emission") {
                self.note(
                    ReportKind::Ignored,
                    &tex_field,
                    "a base-colour texture applies to glint's Lambertian and plastic bases only: the factor alone is used"
                        .into(),
                );
            } else if let Some(line) = self.base_color_texture(&info, buffers, &tex_field)? {
                body.push('\n');
                body.push_str(&line);
            }
        }
        self.materials.push((m.index(), name.clone(), body));
        Ok(name)
    }

    fn material_body(&mut self, m: &gltf::Material, field: &str, buffers: &[Vec<u8>]) -> R<String> {
        let pbr = m.pbr_metallic_roughness();
        let base = pbr.base_color_factor();
        let color = [base[0], base[1], base[2]];
        let metallic = dec(pbr.metallic_factor());
        let roughness = dec(pbr.roughness_factor());
        let ior = dec(m.ior().unwrap_or(1.5));
        for (tex, what) in [
            (pbr.metallic_roughness_texture().is_some(), "metallicRoughnessTexture"),
            (m.normal_texture().is_some(), "normalTexture"),
            (m.occlusion_texture().is_some(), "occlusionTexture"),
            (m.emissive_texture().is_some(), "emissiveTexture"),
        ] {
            if tex {
                self.note(
                    ReportKind::Ignored,
                    &format!("{field}.{what}"),
                    "glint has no UV-mapped textures: the factor alone is used".into(),
                );
            }
        }
        if m.alpha_mode() != gltf::material::AlphaMode::Opaque || base[3] < 1.0 {
            self.note(
                ReportKind::Ignored,
                &format!("{field}.alphaMode"),
                format!("{:?} alpha (base alpha {}): rendered opaque", m.alpha_mode(), base[3]),
            );
        }
        let strength = m.emissive_strength().unwrap_or(1.0);
        let e = m.emissive_factor();
        let emission = [e[0] * strength, e[1] * strength, e[2] * strength];
        if emission.iter().any(|c| *c > 0.0) {
            // An emitter: its base colour becomes the Lambertian albedo of the lamp.
            self.note(
                ReportKind::Mapped,
                &format!("{field}.emissiveFactor"),
                format!(
                    "emitter: one-sided emission of radiance rgb {emission:?} (emissiveFactor × emissive_strength {strength}), Lambertian albedo rgb {color:?}"
                ),
            );
            return Ok(format!(
                "type = \"lambertian\"\nalbedo = {}\nemission = {{ rgb = [{}, {}, {}] }}",
                rgb(color),
                tn(dec(emission[0])),
                tn(dec(emission[1])),
                tn(dec(emission[2]))
            ));
        }
        if let Some(ext) = m.extensions().and_then(|x| x.get("KHR_materials_iridescence")) {
            let num = |k: &str, d: f64| ext.get(k).and_then(|v| v.as_f64()).unwrap_or(d);
            let factor = num("iridescenceFactor", 0.0);
            if factor > 0.0 {
                return self.iridescent(
                    m,
                    ext,
                    field,
                    buffers,
                    factor,
                    num("iridescenceIor", 1.3),
                    num("iridescenceThicknessMaximum", 400.0),
                    metallic,
                    color,
                    ior,
                );
            }
        }
        let transmission = m.transmission().map_or(0.0, |t| dec(t.transmission_factor()));
        if transmission > 0.0 {
            if transmission < 1.0 {
                self.note(
                    ReportKind::Approximated,
                    &format!("{field}.KHR_materials_transmission"),
                    format!("transmissionFactor {transmission} rendered as a fully transmitting dielectric"),
                );
            }
            if color != [1.0; 3] {
                self.note(
                    ReportKind::Ignored,
                    &format!("{field}.baseColorFactor"),
                    format!("the tint {color:?} of a transmitting material (glint's dielectrics are clear)"),
                );
            }
            if m.volume().is_some() {
                self.note(
                    ReportKind::Ignored,
                    &format!("{field}.KHR_materials_volume"),
                    "thickness and attenuation: glint's dielectric is a clear solid bounded by the mesh".into(),
                );
            }
            self.note(
                ReportKind::Mapped,
                field,
                format!("transmission → dielectric of IOR {ior} (KHR_materials_ior)"),
            );
            return Ok(match self.rough(field, roughness) {
                None => format!("type = \"dielectric\"\nior = {}", tn(ior)),
                Some(r) => format!("type = \"rough_dielectric\"\nior = {}\n{r}", tn(ior)),
            });
        }
        if metallic >= 0.5 {
            if metallic < 1.0 {
                self.note(
                    ReportKind::Approximated,
                    &format!("{field}.metallicFactor"),
                    format!("metallicFactor {metallic} rendered as a metal"),
                );
            }
            let ior = self.metal_ior(color, field);
            return Ok(match self.rough(field, roughness) {
                None => format!("type = \"conductor\"\nior = {ior}"),
                Some(r) => format!("type = \"rough_conductor\"\nior = {ior}\n{r}"),
            });
        }
        if metallic > 0.0 {
            self.note(
                ReportKind::Approximated,
                &format!("{field}.metallicFactor"),
                format!("metallicFactor {metallic} rendered as a dielectric base"),
            );
        }
        if m.specular().is_some() {
            self.note(
                ReportKind::Ignored,
                &format!("{field}.KHR_materials_specular"),
                "the dielectric base's specular layer is not modelled (below)".into(),
            );
        }
        // A glossy dielectric base is a coat over its colour (plastic); a rough one's highlight
        // spreads over the hemisphere, which a Lambertian of its colour matches better than a
        // smooth coat's mirror would.
        if roughness <= PLASTIC_MAX_ROUGHNESS {
            let n = ior.clamp(1.0, 3.0);
            self.note(
                ReportKind::Approximated,
                field,
                format!(
                    "dielectric base → plastic: Lambertian of albedo rgb {color:?} under a smooth coat of index {n} (roughness {roughness} rendered smooth)"
                ),
            );
            return Ok(format!("type = \"plastic\"\nalbedo = {}\nior = {n}", rgb(color)));
        }
        self.note(
            ReportKind::Approximated,
            field,
            format!(
                "dielectric base → Lambertian of albedo rgb {color:?}: the base's specular reflection (IOR {ior}, roughness {roughness} > {PLASTIC_MAX_ROUGHNESS}) is not modelled"
            ),
        );
        Ok(format!("type = \"lambertian\"\nalbedo = {}", rgb(color)))
    }

    /// A thin film over the base (KHR_materials_iridescence): the film's exact transfer matrix
    /// instead of the extension's approximation (docs/scene-format.md).
    #[allow(clippy::too_many_arguments)]
    fn iridescent(
        &mut self,
        m: &gltf::Material,
        ext: &serde_json::Value,
        field: &str,
        buffers: &[Vec<u8>],
        factor: f64,
        film_ior: f64,
        thickness_nm: f64,
        metallic: f64,
        color: [f32; 3],
        base_ior: f64,
    ) -> R<String> {
        let f = format!("{field}.KHR_materials_iridescence");
        if !(film_ior >= 1.0 && film_ior.is_finite()) {
            return Err(self.err(
                &(f.clone() + ".iridescenceIor"),
                format!("must be at least 1, got {film_ior}"),
            ));
        }
        if !(thickness_nm >= 0.0 && thickness_nm.is_finite()) {
            return Err(self.err(
                &(f.clone() + ".iridescenceThicknessMaximum"),
                format!("must be a non-negative thickness in nm, got {thickness_nm}"),
            ));
        }
        // The factor (× the factor texture's R) mixes the film's Fresnel with the bare base's:
        // glint's film coverage F, F M_film + (1 − F) M_bare.
        let mut coverage = None;
        let factor_texture = match ext.get("iridescenceTexture") {
            Some(t) => self.extension_texture(t, buffers, &format!("{f}.iridescenceTexture"))?,
            None => None,
        };
        if factor < 1.0 || factor_texture.is_some() {
            let tex = factor_texture.map_or(String::new(), |src| format!(", {src}, channel = \"r\""));
            coverage = Some(format!("coverage = {{ factor = {}{tex} }}", tn(factor.min(1.0))));
            self.note(
                ReportKind::Mapped,
                &(f.clone() + ".iridescenceFactor"),
                format!(
                    "film coverage {factor}{}: the film's and the bare base's Mueller matrices mixed, as the extension mixes their Fresnel terms",
                    if tex.is_empty() { "" } else { " × the factor texture's R" }
                ),
            );
        }
        // The thickness texture's G channel: thickness = min + (max − min) G (nm), a film of
        // `max` nm scaled by min/max + (1 − min/max) G.
        let mut thickness_line = None;
        if let Some(t) = ext.get("iridescenceThicknessTexture") {
            let tf = format!("{f}.iridescenceThicknessTexture");
            let t_min = ext
                .get("iridescenceThicknessMinimum")
                .and_then(|v| v.as_f64())
                .unwrap_or(100.0);
            if !(t_min >= 0.0 && t_min <= thickness_nm) {
                return Err(self.err(
                    &(f.clone() + ".iridescenceThicknessMinimum"),
                    format!("must lie in [0, iridescenceThicknessMaximum = {thickness_nm}], got {t_min}"),
                ));
            }
            if thickness_nm > 0.0 {
                if let Some(src) = self.extension_texture(t, buffers, &tf)? {
                    self.note(
                        ReportKind::Mapped,
                        &tf,
                        format!(
                            "film thickness {t_min} + ({thickness_nm} − {t_min}) × G nm on the texture coordinates"
                        ),
                    );
                    thickness_line = Some(format!(
                        "thickness_texture = {{ {src}, channel = \"g\", min = {}, max = 1.0 }}",
                        tn(t_min / thickness_nm)
                    ));
                }
            }
        }
        let roughness = m.pbr_metallic_roughness().roughness_factor();
        if roughness > 0.0 {
            self.note(
                ReportKind::Approximated,
                field,
                format!("roughness {roughness} of an iridescent material: the film is rendered smooth"),
            );
        }
        let substrate = if metallic >= 0.5 {
            self.metal_ior(color, field)
        } else {
            if m.transmission().is_none() {
                self.note(
                    ReportKind::Approximated,
                    field,
                    format!("the film's dielectric base (IOR {base_ior}) is rendered as a clear substrate; its diffuse colour {color:?} is not modelled"),
                );
            }
            tn(base_ior)
        };
        self.note(
            ReportKind::Mapped,
            &f,
            format!("thin film of {thickness_nm} nm, IOR {film_ior}, on substrate {substrate} (exact transfer matrix)"),
        );
        let mut body = format!(
            "type = \"thin_film\"\nlayers = [{{ thickness = {}, ior = {} }}]\nsubstrate = {substrate}",
            tn(thickness_nm),
            tn(film_ior)
        );
        for line in [thickness_line, coverage].into_iter().flatten() {
            body.push('\n');
            body.push_str(&line);
        }
        Ok(body)
    }

    /// The complex IOR of a metal of base colour (F0) `color`: a measured table where the
    /// colour is within METAL_MATCH of that metal's F0, else n = 1 and k per channel from
    /// F0 = k²/(4 + k²).
    fn metal_ior(&mut self, color: [f32; 3], field: &str) -> String {
        let near = KNOWN_METALS
            .iter()
            .map(|name| {
                let f0 = metal_f0(name);
                let d: f32 = (0..3).map(|i| (f0[i] - color[i]).powi(2)).sum();
                (name, d.sqrt())
            })
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((name, d)) = near.filter(|(_, d)| *d < METAL_MATCH) {
            self.note(
                ReportKind::Approximated,
                &format!("{field}.baseColorFactor"),
                format!("metal of F0 rgb {color:?} → glint's measured {name} (its F0 within {d:.3})"),
            );
            return ts(name);
        }
        let k = |f0: f32| {
            let f = (f0 as f64).clamp(1e-4, 0.9999);
            2.0 * (f / (1.0 - f)).sqrt()
        };
        self.note(
            ReportKind::Approximated,
            &format!("{field}.baseColorFactor"),
            format!(
                "metal of F0 rgb {color:?} → n = 1, k(λ) through (610, 550, 465 nm) with F0 = k²/(4 + k²) at each (F0 at normal incidence exact, its angle dependence approximate)"
            ),
        );
        format!(
            "{{ n = 1.0, k = {{ nm = [465.0, 550.0, 610.0], values = [{}, {}, {}] }} }}",
            tn(k(color[2])),
            tn(k(color[1])),
            tn(k(color[0]))
        )
    }

    /// Harvey–Shack parameters for glTF roughness r (GGX α = r²), or None for a smooth surface.
    fn rough(&mut self, field: &str, roughness: f64) -> Option<String> {
        let alpha = roughness * roughness;
        if alpha < SMOOTH_ALPHA {
            if roughness > 0.0 {
                self.note(
                    ReportKind::Approximated,
                    &format!("{field}.roughnessFactor"),
                    format!("roughness {roughness} (α = {alpha:.2e}) rendered smooth"),
                );
            }
            return None;
        }
        // Beckmann-matched lobe width (as for Mitsuba's alpha, docs/scene-format.md): the
        // Harvey–Shack Gaussian PSD of correlation length ℓ = λ_match / (2π α).
        let ell = ROUGH_MATCH_UM / (2.0 * std::f64::consts::PI * alpha);
        self.note(
            ReportKind::Approximated,
            &format!("{field}.roughnessFactor"),
            format!(
                "roughness {roughness} (GGX α = {alpha:.4}) → Harvey–Shack sigma_h = {ROUGH_SIGMA_H_UM} µm, Gaussian PSD ℓ = {ell:.4} µm (lobe width matched at {} nm as a Beckmann α; GGX's long tails are not modelled)",
                ROUGH_MATCH_UM * 1000.0
            ),
        );
        Some(format!(
            "sigma_h = {}\npsd = {{ type = \"gaussian\", correlation_length = {} }}",
            tn(ROUGH_SIGMA_H_UM),
            tn(ell)
        ))
    }

    fn camera(&mut self, cam: &gltf::Camera, world: DMat4, field: &str) {
        if self.camera.is_some() {
            self.note(
                ReportKind::Ignored,
                field,
                "a further camera (the first one in the scene is used)".into(),
            );
            return;
        }
        let gltf::camera::Projection::Perspective(p) = cam.projection() else {
            self.note(
                ReportKind::Ignored,
                field,
                "an orthographic camera: glint's cameras are perspective".into(),
            );
            return;
        };
        let eye = world.transform_point3(DVec3::ZERO);
        let fwd = world.transform_vector3(DVec3::NEG_Z).normalize_or_zero();
        let up = world.transform_vector3(DVec3::Y).normalize_or_zero();
        let aspect = p.aspect_ratio().map_or(DEFAULT_ASPECT, |a| a as f64);
        let height = DEFAULT_HEIGHT;
        let width = ((height as f64 * aspect).round() as u32).max(1);
        self.note(
            ReportKind::Mapped,
            field,
            format!(
                "perspective camera, vertical fov {:.3}°, {width}x{height} (aspect {aspect:.4}); znear/zfar ignored",
                (p.yfov() as f64).to_degrees()
            ),
        );
        self.camera = Some(format!(
            "position = {}\nlook_at = {}\nup = {}\nfov = {}\nresolution = [{width}, {height}]",
            tv(eye),
            tv(eye + fwd),
            tv(up),
            tn((p.yfov() as f64).to_degrees())
        ));
    }

    fn light(&mut self, light: &gltf::khr_lights_punctual::Light, world: DMat4, field: &str) -> R<()> {
        use gltf::khr_lights_punctual::Kind;
        let color = light.color();
        let intensity = dec(light.intensity());
        if !(intensity >= 0.0 && intensity.is_finite()) || color.iter().any(|c| !(*c >= 0.0 && c.is_finite())) {
            return Err(self.err(
                field,
                format!("light intensity {intensity} and colour {color:?} must be finite and non-negative"),
            ));
        }
        if intensity == 0.0 {
            self.note(ReportKind::Ignored, field, "a light of zero intensity".into());
            return Ok(());
        }
        match light.kind() {
            Kind::Directional => {
                let d = world.transform_vector3(DVec3::NEG_Z).normalize_or_zero();
                self.note(
                    ReportKind::Mapped,
                    field,
                    format!("directional light → distant delta light, irradiance {intensity} (lux as relative units), rgb {color:?}"),
                );
                self.lights.push(format!(
                    "[[light]]\ntype = \"distant\"\ndirection = {}\nangular_diameter = 0.0\nirradiance = {}\nspectrum = {}\n",
                    tv(d),
                    tn(intensity),
                    rgb(color)
                ));
            }
            Kind::Point => {
                let at = world.transform_point3(DVec3::ZERO);
                self.note(
                    ReportKind::Mapped,
                    field,
                    format!("point light → point light, intensity {intensity} (cd as relative units), rgb {color:?}"),
                );
                self.lights.push(format!(
                    "[[light]]\ntype = \"point\"\nposition = {}\nintensity = {}\nspectrum = {}\n",
                    tv(at),
                    tn(intensity),
                    rgb(color)
                ));
            }
            Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => {
                // A spot shines along −z of its node; glTF's recommended falloff is smooth in cos θ.
                let at = world.transform_point3(DVec3::ZERO);
                let axis = world.transform_vector3(DVec3::NEG_Z).normalize_or_zero();
                let outer = (outer_cone_angle as f64).to_degrees();
                let inner = (inner_cone_angle as f64).to_degrees();
                if axis == DVec3::ZERO || !(outer > 0.0 && outer <= 90.0) || !(0.0..=outer).contains(&inner) {
                    return Err(self.err(
                        field,
                        format!(
                            "spot cone angles inner {inner}° and outer {outer}° must satisfy 0 ≤ inner ≤ outer ≤ 90°, outer > 0, on a non-degenerate node transform"
                        ),
                    ));
                }
                self.note(
                    ReportKind::Mapped,
                    field,
                    format!(
                        "spot light → spot light (falloff \"cosine\"), intensity {intensity} (cd as relative units), rgb {color:?}"
                    ),
                );
                self.lights.push(format!(
                    "[[light]]\ntype = \"spot\"\nposition = {}\ndirection = {}\nintensity = {}\ncutoff_angle = {}\nbeam_width = {}\nfalloff = \"cosine\"\nspectrum = {}\n",
                    tv(at),
                    tv(axis),
                    tn(intensity),
                    tn(outer),
                    tn(inner),
                    rgb(color)
                ));
            }
        }
        if light.range().is_some() {
            self.note(
                ReportKind::Ignored,
                field,
                "range: glint's lights fall off as 1/r² everywhere (the range cut-off is not modelled)".into(),
            );
        }
        Ok(())
    }

    /// The `albedo_texture` line of a base-colour texture: a PNG file beside the scene, or a PNG in
    /// a buffer view or a `data:` URI (decoded here, sRGB); None (reported) for other formats and
    /// for texture coordinates other than TEXCOORD_0.
    fn base_color_texture(
        &mut self,
        info: &gltf::texture::Info,
        buffers: &[Vec<u8>],
        field: &str,
    ) -> R<Option<String>> {
        let image = info.texture().source();
        Ok(self
            .image_source(&image, info.tex_coord(), buffers, field, true)?
            .map(|src| format!("albedo_texture = {{ {src} }}")))
    }

    /// `image_source` (read as data) of a texture an extension names by JSON
    /// (`{ "index", "texCoord" }`, which the gltf crate does not parse for every extension).
    fn extension_texture(&mut self, t: &serde_json::Value, buffers: &[Vec<u8>], field: &str) -> R<Option<String>> {
        // Taken out for the borrow of its image (and put back whatever happens): no copy.
        let doc = self.doc.take();
        let index = t.get("index").and_then(|v| v.as_u64());
        let out = match index.and_then(|i| doc.as_ref().and_then(|d| d.textures().nth(i as usize))) {
            Some(texture) => {
                let tex_coord = t.get("texCoord").and_then(|v| v.as_u64()).unwrap_or(0) as u32;
                self.image_source(&texture.source(), tex_coord, buffers, field, false)
            }
            None => Err(self.err(&format!("{field}.index"), "names no texture of the file".into())),
        };
        self.doc = doc;
        out
    }

    /// Where a texture's image comes from, as TOML fields: `path = ..` for a PNG file beside the
    /// scene, `embedded = NAME` for a PNG in a buffer view or a `data:` URI (decoded here, with
    /// the sRGB curve when `srgb`); None (reported) for other formats and for texture
    /// coordinates other than TEXCOORD_0. The sampler is not read (reported).
    fn image_source(
        &mut self,
        image: &gltf::Image,
        tex_coord: u32,
        buffers: &[Vec<u8>],
        field: &str,
        srgb: bool,
    ) -> R<Option<String>> {
        if tex_coord != 0 {
            self.note(
                ReportKind::Ignored,
                field,
                format!("texCoord {tex_coord}: glint reads TEXCOORD_0 only; the factor alone is used"),
            );
            return Ok(None);
        }
        self.note(
            ReportKind::Approximated,
            field,
            "sampled bilinearly and repeating (the sampler's filters and wrap modes, and any KHR_texture_transform, are not read)".into(),
        );
        let name = if srgb {
            format!("gltf_image_{}", image.index())
        } else {
            format!("gltf_image_{}_linear", image.index())
        };
        if self.images.iter().any(|(n, _)| *n == name) {
            return Ok(Some(format!("embedded = {}", ts(&name))));
        }
        let bytes = match image.source() {
            gltf::image::Source::Uri { uri, mime_type } => {
                let lower = uri.to_ascii_lowercase();
                let png = match uri.strip_prefix("data:") {
                    Some(rest) => rest.starts_with("image/png"),
                    None => mime_type.map_or(lower.ends_with(".png"), |m| m == "image/png"),
                };
                if !png {
                    self.note(
                        ReportKind::Ignored,
                        field,
                        "not a PNG image: glint reads PNG textures only; the factor alone is used".into(),
                    );
                    return Ok(None);
                }
                let Some(rest) = uri.strip_prefix("data:") else {
                    let file = self.dir.join(percent_decode(uri));
                    let decode = if srgb { "" } else { ", srgb = false" };
                    return Ok(Some(format!("path = {}{decode}", ts(&file.display().to_string()))));
                };
                let (_, payload) = rest
                    .split_once(";base64,")
                    .ok_or_else(|| self.err(field, "a data: URI must be base64-encoded".into()))?;
                base64_decode(payload).map_err(|m| self.err(field, format!("bad base64 data: {m}")))?
            }
            gltf::image::Source::View { view, mime_type } => {
                if mime_type != "image/png" {
                    self.note(
                        ReportKind::Ignored,
                        field,
                        format!("a {mime_type} image: glint reads PNG textures only; the factor alone is used"),
                    );
                    return Ok(None);
                }
                let data = &buffers[view.buffer().index()];
                let (a, b) = (view.offset(), view.offset() + view.length());
                data.get(a..b)
                    .ok_or_else(|| {
                        self.err(
                            field,
                            format!("image {}'s buffer view lies outside its buffer", image.index()),
                        )
                    })?
                    .to_vec()
            }
        };
        let what = format!("{} image {}", self.path.display(), image.index());
        let (width, height, rgb) =
            crate::scene::texture::decode_png_rgb(&bytes, &what, srgb).map_err(|m| self.err(field, m))?;
        self.images.push((
            name.clone(),
            UvTexture {
                path: PathBuf::from(&name),
                width,
                height,
                rgb,
            },
        ));
        Ok(Some(format!("embedded = {}", ts(&name))))
    }

    /// The TOML text and the loaded scene.
    fn finish(mut self) -> R<Imported> {
        if let (Some(want), None) = (&self.camera_name, &self.camera) {
            return Err(self.err(
                "cameras",
                format!(
                    "-D camera={want}: no camera or camera node of that name (the scene's cameras: {})",
                    if self.cameras_seen.is_empty() {
                        "none".to_string()
                    } else {
                        self.cameras_seen.join(", ")
                    }
                ),
            ));
        }
        let (lo, hi) = self.bounds;
        let mut toml = String::from("# Imported from glTF by glint (src/scene/import/gltf.rs).\n[camera]\n");
        match self.camera.take() {
            Some(c) => toml.push_str(&c),
            None => {
                // Default framing: the bounding box seen from +z at a 40° vertical fov.
                let centre = (lo + hi) * 0.5;
                let radius = ((hi - lo).length() * 0.5).max(1e-6);
                let dist = radius / (20f64.to_radians().sin());
                let eye = centre + DVec3::new(0.0, 0.0, dist);
                self.note(
                    ReportKind::Approximated,
                    "cameras",
                    format!(
                        "no camera: the scene's bounding sphere framed from +z at {} (fov 40°)",
                        tv(eye)
                    ),
                );
                toml.push_str(&format!(
                    "position = {}\nlook_at = {}\nup = [0.0, 1.0, 0.0]\nfov = 40.0\nresolution = [{}, {DEFAULT_HEIGHT}]",
                    tv(eye),
                    tv(centre),
                    (DEFAULT_HEIGHT as f64 * DEFAULT_ASPECT).round() as u32
                ));
            }
        }
        toml.push('\n');
        let emissive = self.materials.iter().any(|(_, _, b)| b.contains("emission"));
        if self.lights.is_empty() && !emissive {
            self.note(
                ReportKind::Approximated,
                "extensions.KHR_lights_punctual",
                "no lights and no emissive material: a uniform white environment of radiance 1 lights the scene (as a glTF viewer's default environment would)".into(),
            );
            self.lights
                .push("[[light]]\ntype = \"environment\"\nradiance = 1.0\n".into());
        }
        for (_, name, body) in &self.materials {
            toml.push_str(&format!("\n[[material]]\nname = {}\n{body}\n", ts(name)));
        }
        for l in &self.lights {
            toml.push('\n');
            toml.push_str(l);
        }
        let scene = load_str_with_extras(&toml, &self.path, &self.meshes, &self.images).map_err(|mut e| {
            e.message = format!("{} (in the TOML translation, field {}: {})", e.message, e.field, e.line);
            e.field = "glTF import".into();
            e.line = 1;
            e.column = 1;
            e
        })?;
        Ok(Imported {
            scene,
            report: ImportReport { entries: self.report },
            toml,
            shapes: self.primitives,
        })
    }
}

/// The measured metals a glTF metal's base colour is matched against ([`metal_f0`]).
const KNOWN_METALS: &[&str] = &["au", "ag", "cu", "al", "cr", "fe", "ni", "pt", "ti"];

/// Linear-sRGB F0 of a measured metal: its normal-incidence reflectance
/// ((n − 1)² + k²) / ((n + 1)² + k²) under D65, relative to D65 (white → 1).
pub fn metal_f0(name: &str) -> [f32; 3] {
    let Some((n, k)) = crate::spectral::named_ior(name) else {
        return [0.0; 3];
    };
    let d65 = crate::spectral::named("D65").expect("D65");
    let lit = crate::scene::SampledSpectrum(
        n.0.iter()
            .zip(&k.0)
            .zip(&d65.0)
            .map(|((n, k), e)| {
                let (n, k) = (*n as f64, *k as f64);
                (((n - 1.0).powi(2) + k * k) / ((n + 1.0).powi(2) + k * k) * *e as f64) as f32
            })
            .collect(),
    );
    let white = crate::spectral::spectrum_to_xyz(&d65)[1];
    let xyz = crate::spectral::spectrum_to_xyz(&lit).map(|c| (c / white) as f32);
    crate::spectral::xyz_to_linear_srgb(xyz)
}
/// Largest RGB distance of a base colour from a known metal's F0 that selects its table.
/// The largest roughnessFactor of a dielectric base rendered as a plastic (a smooth coat over
/// its colour); rougher bases are Lambertian of their colour.
const PLASTIC_MAX_ROUGHNESS: f64 = 0.3;
const METAL_MATCH: f32 = 0.08;
/// GGX α below which a surface renders smooth.
const SMOOTH_ALPHA: f64 = 1e-3;
/// The Harvey–Shack surface of a rough glTF material (as for Mitsuba's rough BSDFs).
const ROUGH_SIGMA_H_UM: f64 = 1.0;
const ROUGH_MATCH_UM: f64 = 0.55;
/// Image size when the camera gives only an aspect ratio (or there is no camera).
const DEFAULT_HEIGHT: u32 = 480;
const DEFAULT_ASPECT: f64 = 4.0 / 3.0;

/// Decodes `%XX` escapes of a relative URI.
fn percent_decode(uri: &str) -> String {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            let hex = |c: u8| (c as char).to_digit(16);
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Standard base64 (RFC 4648, padding optional).
fn base64_decode(s: &str) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(s.len() / 4 * 3);
    let (mut acc, mut bits) = (0u32, 0u32);
    for (i, c) in s.bytes().enumerate() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            b'=' => break,
            b'\r' | b'\n' | b' ' => continue,
            _ => return Err(format!("character {:?} at {i}", c as char)),
        };
        acc = (acc << 6) | v as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::{json, Value};

    fn b64(bytes: &[u8]) -> String {
        const A: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        let mut out = String::new();
        for c in bytes.chunks(3) {
            let n = (c[0] as u32) << 16 | (*c.get(1).unwrap_or(&0) as u32) << 8 | *c.get(2).unwrap_or(&0) as u32;
            for i in 0..4 {
                if i <= c.len() {
                    out.push(A[(n >> (18 - 6 * i) & 63) as usize] as char);
                } else {
                    out.push('=');
                }
            }
        }
        out
    }

    /// A unit quad (±1 in x, y; normal +z; two triangles): its buffer bytes.
    fn quad_bytes() -> Vec<u8> {
        let mut b = Vec::new();
        for p in [
            [-1.0f32, -1.0, 0.0],
            [1.0, -1.0, 0.0],
            [1.0, 1.0, 0.0],
            [-1.0, 1.0, 0.0],
        ] {
            p.iter().for_each(|x| b.extend(x.to_le_bytes()));
        }
        for _ in 0..4 {
            [0.0f32, 0.0, 1.0].iter().for_each(|x| b.extend(x.to_le_bytes()));
        }
        for i in [0u16, 1, 2, 0, 2, 3] {
            b.extend(i.to_le_bytes());
        }
        b
    }

    /// A glTF document: the quad as mesh 0 (with `material` as materials[0] when given), node 0
    /// holding it, `nodes` after it (all roots of scene 0) and `top` merged into the root.
    fn doc(material: Option<Value>, nodes: Vec<Value>, top: Value, buffer: Value) -> Value {
        let mut prim = json!({ "attributes": { "POSITION": 0, "NORMAL": 1 }, "indices": 2 });
        let mut d = json!({
            "asset": { "version": "2.0" },
            "buffers": [buffer],
            "bufferViews": [
                { "buffer": 0, "byteOffset": 0, "byteLength": 48 },
                { "buffer": 0, "byteOffset": 48, "byteLength": 48 },
                { "buffer": 0, "byteOffset": 96, "byteLength": 12 }
            ],
            "accessors": [
                { "bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, -1, 0], "max": [1, 1, 0] },
                { "bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3" },
                { "bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR" }
            ],
            "meshes": [{ "primitives": [] }],
            "nodes": [{ "mesh": 0 }],
            "scenes": [{ "nodes": [] }],
            "scene": 0
        });
        if let Some(m) = material {
            prim["material"] = json!(0);
            d["materials"] = json!([m]);
        }
        d["meshes"][0]["primitives"] = json!([prim]);
        let mut roots = vec![json!(0)];
        for n in nodes {
            roots.push(json!(d["nodes"].as_array().unwrap().len()));
            d["nodes"].as_array_mut().unwrap().push(n);
        }
        d["scenes"][0]["nodes"] = json!(roots);
        for (k, v) in top.as_object().cloned().unwrap_or_default() {
            d[k] = v;
        }
        d
    }

    fn embedded() -> Value {
        let b = quad_bytes();
        json!({ "byteLength": b.len(), "uri": format!("data:application/octet-stream;base64,{}", b64(&b)) })
    }

    fn import_json(d: &Value) -> R<Imported> {
        import_slice(
            serde_json::to_string_pretty(d).unwrap().as_bytes(),
            Path::new("test.gltf"),
        )
    }

    fn material_toml(m: Value) -> String {
        import_json(&doc(Some(m), vec![], json!({}), embedded())).unwrap().toml
    }

    /// A base-colour texture in a buffer view (as in a .glb) on a quad with TEXCOORD_0: the
    /// plastic base's albedo_texture is the decoded image, v flipped; a JPEG is reported ignored.
    #[test]
    fn base_color_textures_become_albedo_textures() {
        let mut png_bytes = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut png_bytes, 2, 1);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            enc.write_header()
                .unwrap()
                .write_image_data(&[255, 0, 0, 0, 0, 255])
                .unwrap();
        }
        let mut b = quad_bytes();
        for uv in [[0.0f32, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]] {
            uv.iter().for_each(|x| b.extend(x.to_le_bytes()));
        }
        let png_at = b.len();
        b.extend(&png_bytes);
        let material = json!({ "pbrMetallicRoughness": {
            "baseColorFactor": [0.5, 0.5, 0.5, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.1,
            "baseColorTexture": { "index": 0 } } });
        let mut d = doc(
            Some(material),
            vec![],
            json!({}),
            json!({ "byteLength": b.len(), "uri": format!("data:application/octet-stream;base64,{}", b64(&b)) }),
        );
        d["bufferViews"].as_array_mut().unwrap().extend([
            json!({ "buffer": 0, "byteOffset": 108, "byteLength": 32 }),
            json!({ "buffer": 0, "byteOffset": png_at, "byteLength": png_bytes.len() }),
        ]);
        d["accessors"]
            .as_array_mut()
            .unwrap()
            .push(json!({ "bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC2" }));
        d["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = json!(3);
        d["textures"] = json!([{ "source": 0 }]);
        d["images"] = json!([{ "bufferView": 4, "mimeType": "image/png" }]);
        let i = import_json(&d).unwrap();
        assert!(
            i.toml.contains("albedo_texture = { embedded = \"gltf_image_0\" }"),
            "{}",
            i.toml
        );
        let crate::scene::MaterialKind::Plastic(p) = &i.scene.materials[0].kind else {
            panic!("{:?}", i.scene.materials[0].kind)
        };
        let t = p.texture.as_ref().expect("a texture");
        assert_eq!(
            (t.width, t.height, t.rgb.clone()),
            (2, 1, vec![[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
        );
        // glTF's v = 1 − glint's: the first vertex (glTF uv (0, 1)) has glint uv (0, 0).
        let first = i
            .scene
            .mesh
            .positions
            .iter()
            .position(|q| q.x < 0.0 && q.y < 0.0)
            .unwrap();
        assert_eq!(i.scene.mesh.uvs[first], glam::Vec2::ZERO);
        // The same image as a PNG file beside the scene: its path.
        let dir = crate::test_dir::TempDir::new("gltf-texture-file");
        std::fs::write(dir.join("wood grain.png"), &png_bytes).unwrap();
        d["images"] = json!([{ "uri": "wood%20grain.png" }]);
        let i = import_slice(serde_json::to_string(&d).unwrap().as_bytes(), &dir.join("t.gltf")).unwrap();
        let crate::scene::MaterialKind::Plastic(p) = &i.scene.materials[0].kind else {
            panic!()
        };
        assert_eq!(
            p.texture.as_ref().map(|t| t.path.clone()),
            Some(dir.join("wood grain.png"))
        );
        // The same image as a JPEG file: ignored, reported.
        d["images"] = json!([{ "uri": "wood.jpg" }]);
        let i = import_json(&d).unwrap();
        assert!(!i.toml.contains("albedo_texture"), "{}", i.toml);
        assert!(
            i.report.to_string().contains("glint reads PNG textures only"),
            "{}",
            i.report
        );
    }

    #[test]
    fn base64_round_trips_the_rfc_examples() {
        assert_eq!(base64_decode("Zm9vYmFy").unwrap(), b"foobar");
        assert_eq!(base64_decode("Zm9vYg==").unwrap(), b"foob");
        assert_eq!(base64_decode("Zm8").unwrap(), b"fo");
        assert_eq!(base64_decode(&b64(&quad_bytes())).unwrap(), quad_bytes());
        assert!(base64_decode("Zm9v!").is_err());
    }

    #[test]
    fn positions_are_those_of_top_level_keys() {
        let text = b"{\n  \"scenes\": [{ \"nodes\": [0] }],\n  \"nodes\": [{ \"name\": \"a\\\"b\" }]\n}";
        assert_eq!(json_position(text, "nodes[0]"), Some((3, 3)));
        assert_eq!(json_position(text, "scenes[0].nodes"), Some((2, 3)));
        assert_eq!(json_position(text, "meshes[0]"), None);
    }

    #[test]
    fn percent_escapes_are_decoded() {
        assert_eq!(percent_decode("my%20mesh.bin"), "my mesh.bin");
        assert_eq!(percent_decode("plain.bin"), "plain.bin");
        assert_eq!(percent_decode("bad%2"), "bad%2");
        assert_eq!(percent_decode("é%zz"), "é%zz");
    }

    #[test]
    fn gold_f0_is_warm_and_below_one() {
        let f = metal_f0("au");
        assert!(f[0] > f[1] && f[1] > f[2] && f[2] > 0.2 && f[0] < 1.05, "{f:?}");
        let ag = metal_f0("ag");
        assert!(ag.iter().all(|c| *c > 0.85), "{ag:?}");
    }

    #[test]
    fn quad_with_a_camera_imports_mesh_camera_and_a_default_environment() {
        let cam = json!({ "camera": 0, "translation": [0.0, 0.0, 5.0] });
        let top = json!({ "cameras": [{ "type": "perspective", "perspective": { "yfov": 0.5, "aspectRatio": 2.0, "znear": 0.1 } }] });
        let i = import_json(&doc(None, vec![cam], top, embedded())).unwrap();
        assert_eq!(i.shapes, 1);
        assert_eq!(i.scene.mesh.indices.len(), 2);
        assert!(i.toml.contains("position = [0.0, 0.0, 5.0]"), "{}", i.toml);
        assert!(i.toml.contains("look_at = [0.0, 0.0, 4.0]"), "{}", i.toml);
        assert!(
            i.toml
                .contains(&format!("fov = {:?}", 0.5f32 as f64 * 180.0 / std::f64::consts::PI))
                || i.toml.contains("fov = 28.64"),
            "{}",
            i.toml
        );
        assert!(i.toml.contains("resolution = [960, 480]"), "{}", i.toml);
        assert!(i.toml.contains("type = \"environment\""), "{}", i.toml);
        // The default material (white metal, roughness 1) and the environment are reported.
        let r = i.report.to_string();
        assert!(r.contains("no lights and no emissive material"), "{r}");
        assert!(r.contains("the default material"), "{r}");
    }

    #[test]
    fn a_camera_is_chosen_by_name() {
        let top = json!({ "cameras": [
            { "name": "wide", "type": "perspective", "perspective": { "yfov": 1.0, "znear": 0.1 } },
            { "name": "tele", "type": "perspective", "perspective": { "yfov": 0.1, "znear": 0.1 } }
        ] });
        let nodes = vec![
            json!({ "camera": 0, "translation": [0.0, 0.0, 5.0] }),
            json!({ "camera": 1, "name": "tele_node", "translation": [0.0, 0.0, 9.0] }),
        ];
        let text = serde_json::to_string(&doc(None, nodes, top, embedded())).unwrap();
        let pick =
            |name: &str| import_slice_with(text.as_bytes(), Path::new("c.gltf"), &[("camera".into(), name.into())]);
        assert!(import_slice(text.as_bytes(), Path::new("c.gltf"))
            .unwrap()
            .toml
            .contains("position = [0.0, 0.0, 5.0]"));
        assert!(pick("tele").unwrap().toml.contains("position = [0.0, 0.0, 9.0]"));
        assert!(pick("tele_node").unwrap().toml.contains("position = [0.0, 0.0, 9.0]"));
        let e = pick("zoom").err().unwrap().to_string();
        assert!(e.contains("-D camera=zoom") && e.contains("wide, tele"), "{e}");
        let e = import_slice_with(text.as_bytes(), Path::new("c.gltf"), &[("spp".into(), "4".into())])
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("only -D camera=NAME"), "{e}");
    }

    #[test]
    fn metals_dielectrics_and_emitters_map_to_glint_kinds() {
        let au = metal_f0("au");
        let t = material_toml(
            json!({ "pbrMetallicRoughness": { "baseColorFactor": [au[0], au[1], au[2], 1.0], "metallicFactor": 1.0, "roughnessFactor": 0.0 } }),
        );
        assert!(t.contains("type = \"conductor\"\nior = \"au\""), "{t}");
        let t = material_toml(
            json!({ "pbrMetallicRoughness": { "baseColorFactor": [0.3, 0.9, 0.2, 1.0], "metallicFactor": 1.0, "roughnessFactor": 0.5 } }),
        );
        assert!(
            t.contains("type = \"rough_conductor\"\nior = { n = 1.0, k = { nm = [465.0, 550.0, 610.0]"),
            "{t}"
        );
        let ell = 0.55 / (2.0 * std::f64::consts::PI * 0.25);
        assert!(t.contains(&format!("correlation_length = {ell:?}")), "{t}");
        let t = material_toml(json!({
            "pbrMetallicRoughness": { "metallicFactor": 0.0, "roughnessFactor": 0.0 },
            "extensions": { "KHR_materials_transmission": { "transmissionFactor": 1.0 }, "KHR_materials_ior": { "ior": 1.33 } }
        }));
        assert!(t.contains("type = \"dielectric\"\nior = 1.33"), "{t}");
        // glTF's default roughness is 1: a rough dielectric.
        let t = material_toml(json!({ "extensions": { "KHR_materials_transmission": { "transmissionFactor": 1.0 } } }));
        assert!(t.contains("type = \"rough_dielectric\"\nior = 1.5"), "{t}");
        let t = material_toml(
            json!({ "pbrMetallicRoughness": { "baseColorFactor": [0.5, 0.25, 0.125, 1.0], "metallicFactor": 0.0 } }),
        );
        assert!(
            t.contains("type = \"lambertian\"\nalbedo = { rgb = [0.5, 0.25, 0.125] }"),
            "{t}"
        );
        let t = material_toml(json!({
            "emissiveFactor": [1.0, 0.5, 0.25],
            "extensions": { "KHR_materials_emissive_strength": { "emissiveStrength": 4.0 } }
        }));
        assert!(t.contains("emission = { rgb = [4.0, 2.0, 1.0] }"), "{t}");
        assert!(!t.contains("environment"), "an emitter lights the scene: {t}");
    }

    #[test]
    fn iridescence_is_a_thin_film_on_the_base() {
        let au = metal_f0("au");
        let t = material_toml(json!({
            "pbrMetallicRoughness": { "baseColorFactor": [au[0], au[1], au[2], 1.0], "metallicFactor": 1.0, "roughnessFactor": 0.0 },
            "extensions": { "KHR_materials_iridescence": { "iridescenceFactor": 1.0, "iridescenceIor": 1.4, "iridescenceThicknessMaximum": 250.0 } }
        }));
        assert!(
            t.contains("type = \"thin_film\"\nlayers = [{ thickness = 250.0, ior = 1.4 }]\nsubstrate = \"au\""),
            "{t}"
        );
        // Defaults of the extension: IOR 1.3, 400 nm; a dielectric base is the film's substrate.
        let t = material_toml(json!({
            "pbrMetallicRoughness": { "metallicFactor": 0.0 },
            "extensions": { "KHR_materials_iridescence": { "iridescenceFactor": 0.5 }, "KHR_materials_ior": { "ior": 1.6 } }
        }));
        assert!(
            t.contains("layers = [{ thickness = 400.0, ior = 1.3 }]\nsubstrate = 1.6"),
            "{t}"
        );
        // A factor below 1: the film covers that fraction (the bare base elsewhere).
        assert!(t.contains("coverage = { factor = 0.5 }"), "{t}");
        let bad = doc(
            Some(
                json!({ "extensions": { "KHR_materials_iridescence": { "iridescenceFactor": 1.0, "iridescenceIor": 0.5 } } }),
            ),
            vec![],
            json!({}),
            embedded(),
        );
        let e = import_json(&bad).err().expect("an IOR below 1 is an error").to_string();
        assert!(
            e.contains("materials[0].KHR_materials_iridescence.iridescenceIor"),
            "{e}"
        );
    }

    #[test]
    fn punctual_lights_become_distant_point_and_spot_lights() {
        let top = json!({
            "extensionsUsed": ["KHR_lights_punctual"],
            "extensions": { "KHR_lights_punctual": { "lights": [
                { "type": "directional", "intensity": 3.0 },
                { "type": "point", "intensity": 10.0, "color": [1.0, 0.5, 0.5] },
                { "type": "spot", "intensity": 4.0, "range": 9.0,
                  "spot": { "innerConeAngle": 0.2, "outerConeAngle": 0.5 } }
            ] } }
        });
        // The directional light and the spot turned to shine along −y; the point light at (0, 2, 1).
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let nodes = vec![
            json!({ "rotation": [-s, 0.0, 0.0, s], "extensions": { "KHR_lights_punctual": { "light": 0 } } }),
            json!({ "translation": [0.0, 2.0, 1.0], "extensions": { "KHR_lights_punctual": { "light": 1 } } }),
            json!({ "translation": [1.0, 3.0, 0.0], "rotation": [-s, 0.0, 0.0, s],
                    "extensions": { "KHR_lights_punctual": { "light": 2 } } }),
        ];
        let i = import_json(&doc(None, nodes, top, embedded())).unwrap();
        assert!(i.toml.contains("type = \"distant\""), "{}", i.toml);
        assert!(i.toml.contains("irradiance = 3.0"), "{}", i.toml);
        let l = &i.scene.distant_lights[0];
        assert!((l.direction.y + 1.0).abs() < 1e-5, "{:?}", l.direction);
        let p = &i.scene.point_lights[0];
        assert!(p.position.abs_diff_eq(glam::Vec3::new(0.0, 2.0, 1.0), 1e-6) && p.intensity == 10.0);
        assert!(p.spot.is_none());
        let sp = &i.scene.point_lights[1];
        let cone = sp.spot.expect("a spot");
        assert!(sp.position.abs_diff_eq(glam::Vec3::new(1.0, 3.0, 0.0), 1e-6) && sp.intensity == 4.0);
        assert!((cone.direction.y + 1.0).abs() < 1e-5, "{:?}", cone.direction);
        assert!((cone.cutoff - 0.5).abs() < 1e-6 && (cone.beam_width - 0.2).abs() < 1e-6);
        assert_eq!(cone.falloff, crate::scene::SpotFalloff::Cosine);
        let report = i.report.to_string();
        assert!(report.contains("point light → point light"), "{report}");
        assert!(report.contains("range: glint's lights fall off"), "{report}");
    }

    #[test]
    fn node_transforms_compose_and_mirroring_keeps_the_front_face() {
        let mut d = doc(None, vec![], json!({}), embedded());
        // Root node 0 becomes a parent: translate, then its child (the mesh) scaled by (−2, 2, 2).
        d["nodes"] =
            json!([{ "translation": [0.0, 0.0, -5.0], "children": [1] }, { "mesh": 0, "scale": [-2.0, 2.0, 2.0] }]);
        d["scenes"][0]["nodes"] = json!([0]);
        let i = import_json(&d).unwrap();
        let m = &i.scene.mesh;
        assert!(
            m.positions.iter().all(|p| (p.z + 5.0).abs() < 1e-6 && p.x.abs() == 2.0),
            "{:?}",
            m.positions
        );
        for t in &m.indices {
            let c = crate::scene::shapes::tri_cross(&m.positions, t);
            assert!(c.z > 0.0, "a mirrored transform must keep the +z front face: {c:?}");
        }
    }

    #[test]
    fn a_zero_scale_node_is_hidden() {
        let mut d = doc(
            None,
            vec![json!({ "mesh": 0, "scale": [0.0, 0.0, 0.0] })],
            json!({}),
            embedded(),
        );
        d["scenes"][0]["nodes"] = json!([0, 1]);
        let i = import_json(&d).unwrap();
        assert_eq!(i.shapes, 1);
        assert!(
            i.report
                .to_string()
                .contains("nodes[1]: ignored: a singular (zero-scale) transform"),
            "{}",
            i.report
        );
    }

    #[test]
    fn glb_with_a_binary_chunk_imports_like_the_json() {
        let bin = quad_bytes();
        let d = doc(None, vec![], json!({}), json!({ "byteLength": bin.len() }));
        let mut text = serde_json::to_vec(&d).unwrap();
        while text.len() % 4 != 0 {
            text.push(b' ');
        }
        let mut padded = bin.clone();
        while padded.len() % 4 != 0 {
            padded.push(0);
        }
        let total = 12 + 8 + text.len() + 8 + padded.len();
        let mut glb = Vec::new();
        glb.extend(b"glTF");
        glb.extend(2u32.to_le_bytes());
        glb.extend((total as u32).to_le_bytes());
        glb.extend((text.len() as u32).to_le_bytes());
        glb.extend(b"JSON");
        glb.extend(&text);
        glb.extend((padded.len() as u32).to_le_bytes());
        glb.extend(b"BIN\0");
        glb.extend(&padded);
        let a = import_slice(&glb, Path::new("t.glb")).unwrap();
        let b = import_json(&doc(None, vec![], json!({}), embedded())).unwrap();
        assert_eq!(a.scene.mesh.positions, b.scene.mesh.positions);
        assert_eq!(a.toml, b.toml);
    }

    #[test]
    fn bad_files_are_errors_naming_the_place() {
        // Malformed JSON: line and column of the parser.
        let e = import_slice(
            b"{\n  \"asset\": {\"version\": \"2.0\"},\n  \"nodes\": [,]\n}",
            Path::new("bad.gltf"),
        )
        .err()
        .unwrap();
        assert_eq!((e.line, e.file.to_str().unwrap()), (3, "bad.gltf"), "{e}");
        // An index past the vertices.
        let mut b = quad_bytes();
        b[96..98].copy_from_slice(&9u16.to_le_bytes());
        let buf = json!({ "byteLength": b.len(), "uri": format!("data:application/octet-stream;base64,{}", b64(&b)) });
        let e = import_json(&doc(None, vec![], json!({}), buf))
            .err()
            .unwrap()
            .to_string();
        assert!(
            e.contains("meshes[0].primitives[0].indices") && e.contains("index 9"),
            "{e}"
        );
        // A buffer file that is not there.
        let e = import_json(&doc(
            None,
            vec![],
            json!({}),
            json!({ "byteLength": 108, "uri": "missing.bin" }),
        ))
        .err()
        .unwrap()
        .to_string();
        assert!(e.contains("buffers[0].uri") && e.contains("missing.bin"), "{e}");
        // A buffer shorter than its byteLength.
        let e = import_json(&doc(
            None,
            vec![],
            json!({}),
            json!({ "byteLength": 200, "uri": format!("data:application/octet-stream;base64,{}", b64(&quad_bytes())) }),
        ))
        .err()
        .unwrap()
        .to_string();
        assert!(e.contains("buffers[0]") && e.contains("byteLength is 200"), "{e}");
        // Lines only: ignored, and then the scene has no triangles.
        let mut d = doc(None, vec![], json!({}), embedded());
        d["meshes"][0]["primitives"][0]["mode"] = json!(1);
        let e = import_json(&d).err().unwrap().to_string();
        assert!(e.contains("no triangle mesh"), "{e}");
        // A dangling accessor index: the gltf crate's validation, at its path.
        let mut d = doc(None, vec![], json!({}), embedded());
        d["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(7);
        let e = import_json(&d).err().unwrap().to_string();
        assert!(
            e.contains("meshes[0].primitives[0].attributes.POSITION: 7 is not an index into the file's 3 accessors"),
            "{e}"
        );
        let mut d = doc(Some(json!({})), vec![], json!({}), embedded());
        d["meshes"][0]["primitives"][0]["material"] = json!(4);
        let e = import_json(&d).err().unwrap().to_string();
        assert!(e.contains("meshes[0].primitives[0].material: 4 is not an index"), "{e}");
        // Not glTF at all.
        assert!(import_slice(b"\x00\x01binary", Path::new("x.glb")).is_err());
    }

    #[test]
    fn unsupported_extensions_are_reported() {
        let top = json!({ "extensionsUsed": ["KHR_materials_sheen"], "extensionsRequired": [] });
        let i = import_json(&doc(None, vec![], top, embedded())).unwrap();
        assert!(
            i.report
                .to_string()
                .contains("KHR_materials_sheen (used by the file) is not supported"),
            "{}",
            i.report
        );
    }

    #[test]
    fn the_loader_imports_gltf_files_by_extension() {
        let dir = crate::test_dir::TempDir::new("gltf_load");
        let path = dir.join("quad.gltf");
        let bin = quad_bytes();
        std::fs::write(dir.join("quad data.bin"), &bin).unwrap();
        let d = doc(
            None,
            vec![],
            json!({}),
            json!({ "byteLength": bin.len(), "uri": "quad%20data.bin" }),
        );
        std::fs::write(&path, serde_json::to_string(&d).unwrap()).unwrap();
        let s = crate::scene::load(&path).unwrap();
        assert_eq!(
            crate::scene::load_with_defines(&path, &[]).unwrap().mesh.indices.len(),
            2
        );
        assert_eq!(s.mesh.indices.len(), 2);
    }
}
