//! Loading a scene from a TOML file into a [`Scene`].
//!
//! Every error is a [`SceneError`] naming the file, the 1-based line and column, the dotted
//! field (`camera.resolution`, `shape[2].file`) and what is wrong; nothing in the input can
//! make the loader panic. Unknown fields are errors everywhere.
//!
//! # Format
//!
//! ```toml
//! [camera]
//! position = [0.0, 1.0, 3.0]
//! look_at = [0.0, 1.0, 0.0]
//! up = [0.0, 1.0, 0.0]        # optional, default +Y; must not be parallel to the view direction
//! fov = 40.0                  # vertical, degrees, in (0, 180)
//! resolution = [256, 256]     # width, height (positive integers, at most 65536)
//! aperture_radius = 0.0       # metres; > 0 gives a thin lens (optional, default 0 = pinhole)
//! focus_distance = 3.0        # metres, > 0; required when aperture_radius > 0
//!
//! [render]                    # optional table; all optional (the CLI overrides them)
//! spp = 16                    # >= 1
//! max_depth = 8               # >= 0
//! seed = 1                    # >= 0
//!
//! [[material]]
//! name = "white"              # unique
//! type = "lambertian"         # the only type so far
//! albedo = 0.8                # a spectrum value (see below), must lie in [0, 1]
//! emission = { spectrum = "D65", scale = 5.0, two_sided = false }
//!                             # optional; spectrum default "D65", scale (>= 0) default 1,
//!                             # two_sided default false (emit on the normal side only)
//!
//! [[shape]]
//! type = "obj"                # obj | quad | disk | box | sphere | cylinder
//! file = "meshes/bunny.obj"   # obj only, relative to the scene file's folder
//! material = "white"          # required: the name of a [[material]]
//! # quad:     size = [w, h], centred at the origin in the local XY plane, normal +Z
//! # disk:     radius, segments (default 64, >= 3); local XY plane, normal +Z
//! # box:      size = [x, y, z] centred at the origin, normals outward;
//! #           flip_normals = true makes them point inward (for rooms)
//! # sphere:   radius, subdivisions (icosphere level 0..=9, default 4 = 5120 triangles),
//! #           smooth normals
//! # cylinder: radius, height (along local Y, centred), segments (default 64, >= 3),
//! #           capped (default true)
//! transform = { translate = [0, 0, 0], rotate = [0, 0, 0], scale = 1.0 }
//!                             # optional; rotate = XYZ Euler degrees, about X first, then
//!                             # Y, then Z; scale a number or [x, y, z] (non-zero);
//!                             # applied scale → rotate → translate
//!
//! [[light]]
//! type = "distant"
//! direction = [0.0, -1.0, 0.0]    # direction the light TRAVELS; normalised by the loader
//! angular_diameter = 0.53         # degrees in [0, 180), optional, default 0 (delta light)
//! irradiance = 1.0                # >= 0; E(λ) = irradiance · spectrum(λ)
//! spectrum = "D65"                # optional, default "D65"
//!
//! [[light]]
//! type = "environment"            # at most one; constant radiance from every direction
//! radiance = 1.0                  # >= 0
//! spectrum = "D65"                # optional, default "D65"
//! ```
//!
//! **Spectrum values** are a number (constant), a name of a CIE illuminant (`"D65"`, `"A"`,
//! `"E"`, `"F1"`..`"F12"`, case-insensitive), `{ blackbody = 5500 }` (kelvin), or a table
//! `{ nm = [...], values = [...] }` (linear interpolation, clamped outside the table).
//! Named illuminants and blackbodies are normalised to luminance Y = 1 (see
//! [`crate::spectral`]), so a D65 light of scale k has luminance k; numbers and tables are
//! used as written. Reflectances must lie in [0, 1], emission spectra must be >= 0.
//!
//! **Lights**: emissive materials on shapes are area lights; there is no separate area-light
//! type. A scene needs at least one light (a distant light, the environment, or a shape with
//! an emissive material of positive scale).
//!
//! **Geometry**: all shapes are merged into [`Scene::mesh`] in world space, every triangle
//! counter-clockwise seen from the side its shading normals point to (OBJ triangles are
//! flipped where needed to agree with the file's vertex normals; OBJ files without normals
//! are flat shaded). Mirroring transforms keep the winding consistent; normals are
//! transformed by the inverse transpose. Zero-area triangles are dropped. Every vertex has a
//! shading normal.

use super::error::{fmt_num, ErrCtx, Node};
use super::model::*;
use super::obj::load_obj;
use super::raw::*;
use super::shapes::{self, tri_cross, Geometry};
use super::transform::Transform;
use crate::spectral;
use glam::Vec3;
use std::collections::HashMap;
use std::ops::Range;
use std::path::Path;

pub use super::error::SceneError;

/// Read and load the scene file at `path`.
pub fn load(path: &Path) -> Result<Scene, SceneError> {
    let text = std::fs::read_to_string(path).map_err(|e| SceneError {
        file: path.to_path_buf(),
        line: 1,
        column: 1,
        field: "scene".into(),
        message: format!("cannot read scene file: {e}"),
    })?;
    load_str(&text, path)
}

/// Load a scene from `text`. `source` names the file in error messages and in
/// [`Scene::source`]; relative OBJ paths resolve against its parent folder.
pub fn load_str(text: &str, source: &Path) -> Result<Scene, SceneError> {
    let cx = ErrCtx { file: source, text };
    let tree: Node = toml::from_str(text).map_err(|e| cx.syntax(&e))?;
    let raw: RawScene = toml::from_str(text).map_err(|e| cx.schema(&e, &tree))?;
    Builder {
        cx: &cx,
        source,
        spectra: Vec::new(),
    }
    .build(raw)
}

const SHAPE_TYPES: &str = "obj, quad, disk, box, sphere, cylinder";
const LIGHT_TYPES: &str = "distant, environment";
const MATERIAL_TYPES: &str = "lambertian";
const MAX_RESOLUTION: i64 = 65536;
const MAX_SEGMENTS: i64 = 1 << 20;
const MAX_SUBDIVISIONS: i64 = 9;

#[derive(Clone, Copy, PartialEq)]
enum SpectrumUse {
    Reflectance,
    Emission,
}

struct Builder<'a> {
    cx: &'a ErrCtx<'a>,
    source: &'a Path,
    spectra: Vec<SampledSpectrum>,
}

type R<T> = Result<T, SceneError>;

impl Builder<'_> {
    fn err<T>(&self, span: Range<usize>, field: &str, msg: impl Into<String>) -> R<T> {
        Err(self.cx.at(span, field, msg))
    }

    fn num(&self, v: &S<f64>, field: &str) -> R<f32> {
        let x = *v.get_ref();
        if !x.is_finite() || !(x as f32).is_finite() {
            return self.err(v.span(), field, format!("must be a finite number, got {}", fmt_num(x)));
        }
        Ok(x as f32)
    }

    fn positive(&self, v: &S<f64>, field: &str) -> R<f32> {
        let x = self.num(v, field)?;
        if x <= 0.0 {
            return self.err(v.span(), field, format!("must be positive, got {}", fmt_num(x as f64)));
        }
        Ok(x)
    }

    fn non_negative(&self, v: &S<f64>, field: &str) -> R<f32> {
        let x = self.num(v, field)?;
        if x < 0.0 {
            return self.err(
                v.span(),
                field,
                format!("must not be negative, got {}", fmt_num(x as f64)),
            );
        }
        Ok(x)
    }

    fn vec3(&self, v: &S<[f64; 3]>, field: &str) -> R<Vec3> {
        let a = v.get_ref();
        if let Some(x) = a.iter().find(|x| !x.is_finite() || !((**x as f32).is_finite())) {
            return self.err(
                v.span(),
                field,
                format!("components must be finite numbers, got {}", fmt_num(*x)),
            );
        }
        Ok(Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32))
    }

    fn direction(&self, v: &S<[f64; 3]>, field: &str) -> R<Vec3> {
        let d = self.vec3(v, field)?;
        let n = d.normalize_or_zero();
        if n == Vec3::ZERO || !n.is_finite() {
            return self.err(v.span(), field, "zero-length direction");
        }
        Ok(n)
    }

    fn int(&self, v: &S<i64>, field: &str, lo: i64, hi: i64) -> R<i64> {
        let x = *v.get_ref();
        if x < lo || x > hi {
            let msg = if hi == i64::MAX {
                format!("must be at least {lo}, got {x}")
            } else {
                format!("must be in {lo}..={hi}, got {x}")
            };
            return self.err(v.span(), field, msg);
        }
        Ok(x)
    }

    fn add_spectrum(&mut self, s: SampledSpectrum) -> u32 {
        if let Some(i) = self.spectra.iter().position(|t| *t == s) {
            return i as u32;
        }
        self.spectra.push(s);
        (self.spectra.len() - 1) as u32
    }

    fn default_d65(&mut self) -> u32 {
        let d65 = spectral::named("D65").unwrap_or_else(|| spectral::constant(1.0));
        self.add_spectrum(d65)
    }

    fn spectrum(&mut self, v: &S<RawSpectrum>, field: &str, usage: SpectrumUse) -> R<u32> {
        let span = v.span();
        let s = match v.get_ref() {
            RawSpectrum::Constant(c) => {
                let c = self.num(&S::new(span.clone(), *c), field)?;
                spectral::constant(c)
            }
            RawSpectrum::Named(name) => match spectral::named(name) {
                Some(s) => s,
                None => {
                    return self.err(
                        span,
                        field,
                        format!(
                            "unknown spectrum `{name}`; known names: {}",
                            spectral::NAMED_SPECTRA.join(", ")
                        ),
                    )
                }
            },
            RawSpectrum::Blackbody(k) => {
                let k = self.num(&S::new(span.clone(), *k), field)?;
                if k <= 0.0 {
                    return self.err(
                        span,
                        field,
                        format!("blackbody temperature must be positive kelvin, got {k}"),
                    );
                }
                spectral::blackbody(k)
            }
            RawSpectrum::Table { nm, values } => {
                let nm: Vec<f32> = nm.iter().map(|&x| x as f32).collect();
                let values: Vec<f32> = values.iter().map(|&x| x as f32).collect();
                match spectral::from_table(&nm, &values) {
                    Ok(s) => s,
                    Err(e) => return self.err(span, field, format!("invalid spectrum table: {e}")),
                }
            }
        };
        let (lo, hi) = (s.min_value(), s.max_value());
        match usage {
            SpectrumUse::Reflectance if lo < 0.0 || hi > 1.0 => {
                return self.err(
                    span,
                    field,
                    format!(
                        "a reflectance must lie in [0, 1], but this spectrum ranges over [{}, {}]",
                        fmt_num(lo as f64),
                        fmt_num(hi as f64)
                    ),
                );
            }
            SpectrumUse::Emission if lo < 0.0 => {
                return self.err(
                    span,
                    field,
                    format!("an emission spectrum must not be negative (minimum {lo})"),
                );
            }
            _ => {}
        }
        Ok(self.add_spectrum(s))
    }

    fn build(mut self, raw: RawScene) -> R<Scene> {
        let camera = self.camera(&raw.camera)?;
        let render = self.render(raw.render.as_ref())?;
        let (materials, by_name) = self.materials(&raw.material)?;
        let mut mesh = TriangleMesh::default();
        for (i, s) in raw.shape.iter().enumerate() {
            self.shape(s, i, &by_name, &mut mesh)?;
        }
        let (distant_lights, environment) = self.lights(&raw.light)?;
        let emissive = mesh
            .material
            .iter()
            .any(|&m| materials[m as usize].emission.as_ref().is_some_and(|e| e.scale > 0.0));
        if distant_lights.is_empty() && environment.is_none() && !emissive {
            return Err(self.cx.at_start(
                "light",
                "scene has no light (add a [[light]], or an emissive material with a positive scale on a shape)",
            ));
        }
        Ok(Scene {
            source: self.source.to_path_buf(),
            camera,
            render,
            spectra: self.spectra,
            materials,
            mesh,
            distant_lights,
            environment,
        })
    }

    fn camera(&self, c: &S<RawCamera>) -> R<Camera> {
        let c = c.get_ref();
        let position = self.vec3(&c.position, "camera.position")?;
        let look_at = self.vec3(&c.look_at, "camera.look_at")?;
        let view = (look_at - position).normalize_or_zero();
        if view == Vec3::ZERO || !view.is_finite() {
            return self.err(
                c.look_at.span(),
                "camera.look_at",
                "look_at equals position (zero-length view direction)",
            );
        }
        let up = match &c.up {
            Some(u) => {
                let up = self.direction(u, "camera.up")?;
                if view.cross(up).length() < 1e-6 {
                    return self.err(u.span(), "camera.up", "up is parallel to the view direction");
                }
                up
            }
            None => {
                if view.cross(Vec3::Y).length() < 1e-6 {
                    return self.err(
                        c.look_at.span(),
                        "camera.look_at",
                        "the view direction is parallel to the default up (+Y); give camera.up",
                    );
                }
                Vec3::Y
            }
        };
        let fov = self.num(&c.fov, "camera.fov")?;
        if !(fov > 0.0 && fov < 180.0) {
            return self.err(
                c.fov.span(),
                "camera.fov",
                format!("must be in (0, 180) degrees, got {}", fmt_num(fov as f64)),
            );
        }
        let res = c.resolution.get_ref();
        for &r in res {
            if r <= 0 || r > MAX_RESOLUTION {
                return self.err(
                    c.resolution.span(),
                    "camera.resolution",
                    format!("width and height must be positive integers up to {MAX_RESOLUTION}, got {res:?}"),
                );
            }
        }
        let aperture = match &c.aperture_radius {
            Some(a) => self.non_negative(a, "camera.aperture_radius")?,
            None => 0.0,
        };
        let focus = match &c.focus_distance {
            Some(f) => Some(self.positive(f, "camera.focus_distance")?),
            None => None,
        };
        let projection = if aperture > 0.0 {
            match focus {
                Some(focus_distance) => Projection::ThinLens {
                    aperture_radius: aperture,
                    focus_distance,
                },
                None => {
                    let span = c.aperture_radius.as_ref().map_or(0..0, |a| a.span());
                    return self.err(
                        span,
                        "camera.focus_distance",
                        "focus_distance is required when aperture_radius > 0",
                    );
                }
            }
        } else {
            Projection::Pinhole
        };
        Ok(Camera {
            position,
            look_at,
            up,
            fov_y: fov.to_radians(),
            projection,
            width: res[0] as u32,
            height: res[1] as u32,
        })
    }

    fn render(&self, r: Option<&S<RawRender>>) -> R<RenderSettings> {
        let Some(r) = r else {
            return Ok(RenderSettings::default());
        };
        let r = r.get_ref();
        let u32max = u32::MAX as i64;
        Ok(RenderSettings {
            spp: r
                .spp
                .as_ref()
                .map(|v| self.int(v, "render.spp", 1, u32max))
                .transpose()?
                .map(|v| v as u32),
            max_depth: r
                .max_depth
                .as_ref()
                .map(|v| self.int(v, "render.max_depth", 0, u32max))
                .transpose()?
                .map(|v| v as u32),
            seed: r
                .seed
                .as_ref()
                .map(|v| self.int(v, "render.seed", 0, i64::MAX))
                .transpose()?
                .map(|v| v as u64),
        })
    }

    fn materials(&mut self, raw: &[S<RawMaterial>]) -> R<(Vec<Material>, HashMap<String, u32>)> {
        let mut out = Vec::new();
        let mut by_name: HashMap<String, u32> = HashMap::new();
        for (i, m) in raw.iter().enumerate() {
            let m = m.get_ref();
            let f = |name: &str| format!("material[{i}].{name}");
            let name = m.name.get_ref().clone();
            if name.is_empty() {
                return self.err(m.name.span(), &f("name"), "material name must not be empty");
            }
            if let Some(&j) = by_name.get(&name) {
                return self.err(
                    m.name.span(),
                    &f("name"),
                    format!("duplicate material name `{name}` (first defined as material[{j}])"),
                );
            }
            if m.kind.get_ref() != "lambertian" {
                return self.err(
                    m.kind.span(),
                    &f("type"),
                    format!(
                        "unknown material type `{}`; expected one of: {MATERIAL_TYPES}",
                        m.kind.get_ref()
                    ),
                );
            }
            let albedo = self.spectrum(&m.albedo, &f("albedo"), SpectrumUse::Reflectance)?;
            let emission = match &m.emission {
                None => None,
                Some(e) => {
                    let e = e.get_ref();
                    let spectrum = match &e.spectrum {
                        Some(s) => self.spectrum(s, &f("emission.spectrum"), SpectrumUse::Emission)?,
                        None => self.default_d65(),
                    };
                    let scale = match &e.scale {
                        Some(s) => self.non_negative(s, &f("emission.scale"))?,
                        None => 1.0,
                    };
                    Some(Emission {
                        spectrum,
                        scale,
                        two_sided: e.two_sided.unwrap_or(false),
                    })
                }
            };
            by_name.insert(name.clone(), out.len() as u32);
            out.push(Material {
                name,
                kind: MaterialKind::Lambertian { albedo },
                emission,
            });
        }
        Ok((out, by_name))
    }

    fn shape(&self, s: &S<RawShape>, i: usize, by_name: &HashMap<String, u32>, mesh: &mut TriangleMesh) -> R<()> {
        let s = s.get_ref();
        let f = |name: &str| format!("shape[{i}].{name}");
        let kind = s.kind.get_ref().as_str();
        let allowed: &[&str] = match kind {
            "obj" => &["file"],
            "quad" => &["size"],
            "disk" => &["radius", "segments"],
            "box" => &["size", "flip_normals"],
            "sphere" => &["radius", "subdivisions"],
            "cylinder" => &["radius", "height", "segments", "capped"],
            other => {
                return self.err(
                    s.kind.span(),
                    &f("type"),
                    format!("unknown shape type `{other}`; expected one of: {SHAPE_TYPES}"),
                )
            }
        };
        let present: [(&str, Option<Range<usize>>); 8] = [
            ("file", s.file.as_ref().map(|v| v.span())),
            ("size", s.size.as_ref().map(|v| v.span())),
            ("radius", s.radius.as_ref().map(|v| v.span())),
            ("height", s.height.as_ref().map(|v| v.span())),
            ("segments", s.segments.as_ref().map(|v| v.span())),
            ("subdivisions", s.subdivisions.as_ref().map(|v| v.span())),
            ("capped", s.capped.as_ref().map(|v| v.span())),
            ("flip_normals", s.flip_normals.as_ref().map(|v| v.span())),
        ];
        for (name, span) in present {
            if let Some(span) = span {
                if !allowed.contains(&name) {
                    let mut takes: Vec<&str> = allowed.to_vec();
                    takes.extend(["material", "transform"]);
                    return self.err(
                        span,
                        &f(name),
                        format!(
                            "`{name}` is not a field of a `{kind}` shape (it takes: {})",
                            takes.join(", ")
                        ),
                    );
                }
            }
        }
        let material = match by_name.get(s.material.get_ref()) {
            Some(&m) => m,
            None => {
                let mut known: Vec<&str> = by_name.keys().map(String::as_str).collect();
                known.sort_unstable();
                let list = if known.is_empty() {
                    "no materials are defined".to_string()
                } else {
                    format!("defined materials: {}", known.join(", "))
                };
                return self.err(
                    s.material.span(),
                    &f("material"),
                    format!("unknown material `{}`; {list}", s.material.get_ref()),
                );
            }
        };
        let need = |v: Option<&S<f64>>, name: &str| -> R<f32> {
            match v {
                Some(v) => self.positive(v, &f(name)),
                None => self.err(s.kind.span(), &f(name), format!("a `{kind}` shape needs `{name}`")),
            }
        };
        let count = |v: Option<&S<i64>>, name: &str, default: i64, lo: i64, hi: i64| -> R<u32> {
            match v {
                Some(v) => Ok(self.int(v, &f(name), lo, hi)? as u32),
                None => Ok(default as u32),
            }
        };
        let size = |n: usize| -> R<Vec<f32>> {
            let Some(v) = &s.size else {
                return self.err(
                    s.kind.span(),
                    &f("size"),
                    format!("a `{kind}` shape needs `size` ({n} numbers)"),
                );
            };
            if v.get_ref().len() != n {
                return self.err(
                    v.span(),
                    &f("size"),
                    format!("a `{kind}` size needs {n} numbers, got {}", v.get_ref().len()),
                );
            }
            v.get_ref()
                .iter()
                .map(|&x| self.positive(&S::new(v.span(), x), &f("size")))
                .collect()
        };
        let mut geo: Geometry = match kind {
            "obj" => {
                let Some(file) = &s.file else {
                    return self.err(s.kind.span(), &f("file"), "an `obj` shape needs `file`");
                };
                let dir = self.source.parent().unwrap_or(Path::new(""));
                let path = dir.join(file.get_ref());
                if !path.is_file() {
                    let why = if path.exists() { "is not a file" } else { "not found" };
                    return self.err(file.span(), &f("file"), format!("OBJ file {} {why}", path.display()));
                }
                load_obj(&path).or_else(|e| self.err(file.span(), &f("file"), e))?
            }
            "quad" => {
                let v = size(2)?;
                shapes::quad(v[0], v[1])
            }
            "disk" => shapes::disk(need(s.radius.as_ref(), "radius")?, count(s.segments.as_ref(), "segments", 64, 3, MAX_SEGMENTS)?),
            "box" => {
                let v = size(3)?;
                let mut g = shapes::cuboid(Vec3::new(v[0], v[1], v[2]));
                if s.flip_normals.as_ref().is_some_and(|b| *b.get_ref()) {
                    g.flip();
                }
                g
            }
            "sphere" => shapes::icosphere(
                need(s.radius.as_ref(), "radius")?,
                count(s.subdivisions.as_ref(), "subdivisions", 4, 0, MAX_SUBDIVISIONS)?,
            ),
            _ /* cylinder */ => shapes::cylinder(
                need(s.radius.as_ref(), "radius")?,
                need(s.height.as_ref(), "height")?,
                count(s.segments.as_ref(), "segments", 64, 3, MAX_SEGMENTS)?,
                s.capped.as_ref().is_none_or(|b| *b.get_ref()),
            ),
        };
        if let Some(t) = &s.transform {
            self.transform(t, i)?.apply(&mut geo);
        }
        append(mesh, &geo, material);
        Ok(())
    }

    fn transform(&self, t: &S<RawTransform>, i: usize) -> R<Transform> {
        let t = t.get_ref();
        let f = |name: &str| format!("shape[{i}].transform.{name}");
        let mut out = Transform::default();
        if let Some(v) = &t.translate {
            out.translate = self.vec3(v, &f("translate"))?;
        }
        if let Some(v) = &t.rotate {
            out.rotate_deg = self.vec3(v, &f("rotate"))?;
        }
        if let Some(v) = &t.scale {
            let sc = S::new(v.span(), v.get_ref().0);
            let s = self.vec3(&sc, &f("scale"))?;
            if s.x == 0.0 || s.y == 0.0 || s.z == 0.0 {
                return self.err(
                    v.span(),
                    &f("scale"),
                    format!("scale components must be non-zero, got {:?}", v.get_ref().0),
                );
            }
            out.scale = s;
        }
        Ok(out)
    }

    /// A light's required non-negative amount (`irradiance` / `radiance`).
    fn light_amount(&self, l: &RawLight, i: usize, name: &str, v: Option<&S<f64>>) -> R<f32> {
        let field = format!("light[{i}].{name}");
        match v {
            Some(v) => self.non_negative(v, &field),
            None => self.err(
                l.kind.span(),
                &field,
                format!("a `{}` light needs `{name}`", l.kind.get_ref()),
            ),
        }
    }

    fn lights(&mut self, raw: &[S<RawLight>]) -> R<(Vec<DistantLight>, Option<Environment>)> {
        let mut distant = Vec::new();
        let mut env: Option<(usize, Environment)> = None;
        for (i, l) in raw.iter().enumerate() {
            let l = l.get_ref();
            let f = |name: &str| format!("light[{i}].{name}");
            let kind = l.kind.get_ref().as_str();
            let allowed: &[&str] = match kind {
                "distant" => &["direction", "angular_diameter", "irradiance", "spectrum"],
                "environment" => &["radiance", "spectrum"],
                other => {
                    return self.err(
                        l.kind.span(),
                        &f("type"),
                        format!("unknown light type `{other}`; expected one of: {LIGHT_TYPES}"),
                    )
                }
            };
            let present: [(&str, Option<Range<usize>>); 5] = [
                ("direction", l.direction.as_ref().map(|v| v.span())),
                ("angular_diameter", l.angular_diameter.as_ref().map(|v| v.span())),
                ("irradiance", l.irradiance.as_ref().map(|v| v.span())),
                ("radiance", l.radiance.as_ref().map(|v| v.span())),
                ("spectrum", l.spectrum.as_ref().map(|v| v.span())),
            ];
            for (name, span) in present {
                if let Some(span) = span {
                    if !allowed.contains(&name) {
                        return self.err(
                            span,
                            &f(name),
                            format!(
                                "`{name}` is not a field of a `{kind}` light (it takes: {})",
                                allowed.join(", ")
                            ),
                        );
                    }
                }
            }
            let spectrum = match &l.spectrum {
                Some(s) => self.spectrum(s, &f("spectrum"), SpectrumUse::Emission)?,
                None => self.default_d65(),
            };
            if kind == "distant" {
                let Some(d) = &l.direction else {
                    return self.err(l.kind.span(), &f("direction"), "a `distant` light needs `direction`");
                };
                let direction = self.direction(d, &f("direction"))?;
                let irradiance = self.light_amount(l, i, "irradiance", l.irradiance.as_ref())?;
                let angular_diameter = match &l.angular_diameter {
                    Some(a) => {
                        let x = self.non_negative(a, &f("angular_diameter"))?;
                        if x >= 180.0 {
                            return self.err(
                                a.span(),
                                &f("angular_diameter"),
                                format!("must be below 180 degrees, got {}", fmt_num(x as f64)),
                            );
                        }
                        x.to_radians()
                    }
                    None => 0.0,
                };
                distant.push(DistantLight {
                    direction,
                    angular_diameter,
                    spectrum,
                    irradiance,
                });
            } else {
                let scale = self.light_amount(l, i, "radiance", l.radiance.as_ref())?;
                if let Some((j, _)) = env {
                    return self.err(
                        l.kind.span(),
                        &f("type"),
                        format!("at most one environment light is allowed (the first is light[{j}])"),
                    );
                }
                env = Some((
                    i,
                    Environment {
                        spectrum,
                        scale,
                        map: None,
                    },
                ));
            }
        }
        Ok((distant, env.map(|(_, e)| e)))
    }
}

/// Append `g` (world space) to `mesh` with material `m`, dropping zero-area or non-finite
/// triangles (and the vertices only they used).
fn append(mesh: &mut TriangleMesh, g: &Geometry, m: u32) {
    let mut remap = vec![u32::MAX; g.positions.len()];
    for t in &g.indices {
        let c = tri_cross(&g.positions, t);
        let area2 = c.length();
        if !(area2 > 0.0 && area2.is_finite()) {
            continue;
        }
        let mut out = [0u32; 3];
        for (o, &i) in out.iter_mut().zip(t) {
            let i = i as usize;
            if remap[i] == u32::MAX {
                remap[i] = mesh.positions.len() as u32;
                mesh.positions.push(g.positions[i]);
                let n = g.normals.get(i).copied().unwrap_or(Vec3::ZERO);
                mesh.normals
                    .push(if n.is_finite() && n != Vec3::ZERO { n } else { c / area2 });
            }
            *o = remap[i];
        }
        mesh.indices.push(out);
        mesh.material.push(m);
    }
}

#[cfg(test)]
#[path = "load_tests.rs"]
mod tests;
