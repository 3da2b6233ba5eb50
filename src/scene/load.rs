//! Loading a scene from a TOML file into a [`Scene`].
//!
//! Every error is a [`SceneError`] naming the file, the 1-based line and column, the dotted
//! field (`camera.resolution`, `shape[2].file`) and what is wrong; nothing in the input can
//! make the loader panic. Unknown fields are errors everywhere. [`load`] imports a `.xml` file
//! as a Mitsuba scene instead (`scene/import/mitsuba.rs`, docs/scene-format.md).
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
//! max_depth = 8               # 1..=64 (scattering vertices per path)
//! seed = 1                    # >= 0
//! mode = "sample-solve"       # sample-solve | coherent | pc-sampling | ray-optics
//! manifold_nee = true         # manifold NEE of distant lights through smooth dielectrics
//!                             # (default true; used where the scene has both)
//!
//! [coherence]                 # optional table (docs/PHYSICS.md §5.3); all optional
//! c_src = 3.14159             # > 0: sourced diffusivity = c_src × solid angle (default π)
//! max_solid_angle = 0.025     # Ω_max, sr, in (0, 4π]: cap on a bundle's solid angle
//! source_area = 10.0          # mm², > 0: sourcing area of emissive geometry
//! pc_solid_angle = 0.025      # sr, in (0, 4π]: pc-sampling's global coherence bound
//!
//! [[material]]
//! name = "white"              # unique
//! type = "lambertian"         # one of the kinds of src/scene/materials/ (each module's header
//!                             # documents its fields): lambertian, dielectric, conductor,
//!                             # rough_conductor, rough_dielectric, thin_film, coated_rough,
//!                             # grating, birefringent
//! albedo = 0.8                # the kind's fields (here lambertian's)
//! emission = { spectrum = "D65", scale = 5.0, two_sided = false }
//!                             # optional, any type; spectrum default "D65", scale (>= 0)
//!                             # default 1, two_sided default false (emit on the normal side
//!                             # only); or rgb = [r, g, b] (>= 0, linear sRGB) instead of
//!                             # spectrum: uplift(rgb) × D65, so [1, 1, 1] is D65 of Y = 1
//! ```
//!
//! An `ior` (every kind but lambertian) is one of:
//!
//! ```text
//!   1.5                        constant n (> 0), k = 0
//!   "bk7"                      an embedded table (case-insensitive):
//!     ag al au cr cu fe ni pt ti cu2o cuo tio2 tio2_rutile_o
//!     tio2_rutile_e bk7 sio2 mgf2 mgf2_e pmma polycarbonate water
//!     chitin keratin melanin  (see crate::spectral::ior)
//!   { cauchy = [A, B] }        n = A + B/λ², λ in µm, B in µm²
//!   { sellmeier = { b = [B1, B2, B3], c = [C1, C2, C3] } }
//!                              n² = 1 + Σ Bᵢλ²/(λ² − Cᵢ), C in µm²
//!   { n = <value>, k = <value> } numbers or { nm, values } tables;
//!                              k optional (default 0)
//! ```
//! n must be finite and > 0 and k finite and >= 0 over 380–780 nm. The IOR is dispersive
//! (docs/PHYSICS.md §2.2) when n varies by more than 1e-6 relative over the grid.
//!
//! ```toml
//! [[shape]]
//! type = "obj"                # obj | quad | disk | box | sphere | cylinder
//! file = "meshes/bunny.obj"   # obj only, relative to the scene file's folder
//! material = "white"          # required: the name of a [[material]]
//! # quad:     size = [w, h], centred at the origin in the local XY plane, normal +Z
//! # disk:     radius, segments (default 64, >= 3); local XY plane, normal +Z;
//! #           inner_radius (>= 0, < radius, default 0) cuts a central hole (a ring)
//! # box:      size = [x, y, z] centred at the origin, normals outward;
//! #           flip_normals = true makes them point inward (for rooms)
//! # sphere:   radius, subdivisions (icosphere level 0..=9, default 4 = 5120 triangles),
//! #           smooth normals
//! # rock:     radius, subdivisions (as sphere), displacement (relative, [0, 0.5), default
//! #           0.25): an icosphere displaced radially by fractal noise (a lumpy stone)
//! # cylinder: radius, height (along local Y, centred), segments (default 64, >= 3),
//! #           capped (default true)
//! flip_normals = false        # optional, any type: reverse winding and normals
//! transform = { translate = [0, 0, 0], rotate = [0, 0, 0], scale = 1.0 }
//!                             # optional; rotate = XYZ Euler degrees, about X first, then
//!                             # Y, then Z; scale a number or [x, y, z] (non-zero);
//!                             # applied scale → rotate → translate
//! # transform = { matrix = [1, 0, 0, tx,  0, 1, 0, ty,  0, 0, 1, tz,  0, 0, 0, 1] }
//!                             # or a general affine matrix: 16 numbers, row-major 4×4 acting
//!                             # on column vectors (p' = M p), last row 0 0 0 1, invertible;
//!                             # not combined with translate/rotate/scale
//! # Placed geometry must lie within MAX_COORDINATE (1e12 m) of the origin; triangles under
//! # MIN_TRIANGLE_AREA (1e-30 m²) are left out, and a shape with none left is an error.
//!
//! [[light]]
//! type = "distant"
//! direction = [0.0, -1.0, 0.0]    # direction the light TRAVELS; normalised by the loader
//! angular_diameter = 0.53         # degrees in [0, 180), optional, default 0 (delta light)
//! irradiance = 1.0                # in [0, 1e20] (every light strength, MAX_LIGHT_SCALE);
//!                                 # E(λ) = irradiance · spectrum(λ)
//! spectrum = "D65"                # optional, default "D65"
//!
//! [[light]]
//! type = "point"                  # an isotropic point light (no size; NEE only, §4.1)
//! position = [0.0, 2.0, 0.0]      # within MAX_COORDINATE of the origin
//! intensity = 1.0                 # radiant intensity in [0, 1e20]: I(λ) = intensity ·
//!                                 #   spectrum(λ) per steradian; E = I cosθ / r² at distance r
//! spectrum = "D65"                # optional, default "D65"
//!
//! [[light]]
//! type = "spot"                   # a point light that shines into a cone
//! position = [0.0, 2.0, 0.0]
//! direction = [0.0, -1.0, 0.0]    # the cone's axis (the direction it shines); normalised
//! intensity = 1.0                 # radiant intensity on the axis, as for "point"
//! cutoff_angle = 20.0             # optional: the cone's half angle, degrees in (0, 180],
//!                                 #   default 20; no light beyond it
//! beam_width = 15.0               # optional: half angle of the fully lit core, degrees in
//!                                 #   [0, cutoff_angle], default 3/4 of cutoff_angle
//! falloff = "angle"               # optional, between core and cutoff: "angle" (default,
//!                                 #   linear in θ: Mitsuba 3's spot) or "cosine" (t², t linear
//!                                 #   in cos θ: glTF's KHR_lights_punctual spot)
//! spectrum = "D65"                # optional, default "D65"
//!
//! [[light]]
//! type = "environment"            # at most one; exactly one of the two forms:
//! radiance = 1.0                  # constant: >= 0, radiance from every direction
//! spectrum = "D65"                #   optional, default "D65"
//! # file = "sky.exr"              # or a map: equirectangular EXR (R, G, B linear sRGB,
//! # scale = 1.0                   #   finite, >= 0), relative to the scene file; scale >= 0,
//!                                 #   default 1. L(ω, λ) = scale · uplift(rgb(ω))(λ) · W(λ)
//!                                 #   with W = spectral::emission_white() (D65, Y(rgb 1,1,1)
//!                                 #   = 1), which `Environment::spectrum` points to. Mapping:
//!                                 #   see model::EnvironmentMap. At most 2^27 texels.
//!
//! [[light]]
//! type = "sky"                    # Preetham clear sky + sun (scene/sky.rs); counts as the
//!                                 #   one environment light
//! direction = [0.3, -0.8, -0.4]   # direction sunlight TRAVELS; the sun must be above the horizon
//! turbidity = 3.0                 # optional, in [2, 10], default 3
//! scale = 0.05                    # optional: sky kcd/m² and sun klux times scale (default
//!                                 #   0.05: a white floor under a 45° sun has Y ≈ 1)
//! ground_albedo = 0.2             # optional, [0, 1]: uniform ground below the horizon
//! resolution = [256, 128]         # optional: size of the baked equirectangular map
//! sun = true                      # optional: also add the sun as a 0.53° distant light
//!
//! [[region]]                      # optional, any number: named regions of interest for
//! name = "highlight"              #   `glint converge` (unique, not "image", no comma)
//! rect = [0.25, 0.25, 0.75, 0.5]  # [x0, y0, x1, y1], normalised image coordinates (x right,
//!                                 #   y down, 0..1), x0 < x1, y0 < y1; a pixel is inside when
//!                                 #   its centre is
//! ```
//!
//! **Spectrum values** are a number (constant), a name of a CIE illuminant (`"D65"`, `"A"`,
//! `"E"`, `"F1"`..`"F12"`, case-insensitive), `{ blackbody = 5500 }` (kelvin), a table
//! `{ nm = [...], values = [...] }` (linear interpolation, clamped outside the table), or
//! `{ rgb = [r, g, b] }` (linear sRGB, Smits 1999 uplift, [`crate::spectral::uplift`]): as a
//! reflectance the uplift clamped to [0, 1] (components in [0, 1]); as an emission or light
//! spectrum uplift(rgb) × D65 scaled so that [1, 1, 1] has Y = 1 (components >= 0).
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
use super::materials::*;
use super::model::*;
use super::obj::load_obj;
use super::raw::*;
use super::shapes::{self, Geometry};
use super::sky;
use super::transform::Transform;
use crate::film::read_exr_rgb;
use crate::spectral;
use glam::Vec3;
use std::collections::HashMap;
use std::ops::Range;
use std::path::Path;

pub use super::error::SceneError;

mod texture;

/// Read and load the scene file at `path` (a `.xml` file is imported as Mitsuba XML, a `.gltf`
/// or `.glb` file as glTF 2.0).
pub fn load(path: &Path) -> Result<Scene, SceneError> {
    if let Some(imported) = super::import::import_by_extension(path, &[]) {
        return imported.map(|i| i.scene);
    }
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
    load_str_with_meshes(text, source, &[])
}

/// Geometry handed to the loader directly (importers of other formats): world-space
/// triangles with the name of a `[[material]]` of the scene text. Appended after the
/// `[[shape]]`s exactly like them (zero-area triangles dropped, missing normals flat).
pub struct ExtraMesh {
    pub material: String,
    pub geometry: Geometry,
}

/// [`load_str`] plus `meshes` appended to the scene's geometry. A mesh naming an unknown
/// material is an error at the start of the text, field `mesh[i].material`.
pub fn load_str_with_meshes(text: &str, source: &Path, meshes: &[ExtraMesh]) -> Result<Scene, SceneError> {
    load_str_with_extras(text, source, meshes, &[])
}

/// [`load_str_with_meshes`] plus images decoded by an importer (a glTF file's embedded PNGs),
/// which `albedo_texture = { embedded = NAME }` names.
pub fn load_str_with_extras(
    text: &str,
    source: &Path,
    meshes: &[ExtraMesh],
    images: &[(String, UvTexture)],
) -> Result<Scene, SceneError> {
    let cx = ErrCtx { file: source, text };
    let tree: Node = toml::from_str(text).map_err(|e| cx.syntax(&e))?;
    check_types(&cx, text)?;
    let raw: RawScene = toml::from_str(text).map_err(|e| cx.schema(&e, &tree))?;
    let tables = super::materials::parse::material_tables(text);
    Builder {
        cx: &cx,
        tree: &tree,
        source,
        spectra: Vec::new(),
        images,
    }
    .build(raw, tables, meshes)
}

const SHAPE_TYPES: &str = "obj, quad, disk, box, sphere, cylinder, rock";
const LIGHT_TYPES: &str = "distant, point, spot, environment, sky";

/// Checks every `type` of a material, shape and light before the schema: a table whose type is
/// unknown reports the type, not the first field that type would not take.
fn check_types(cx: &ErrCtx, text: &str) -> Result<(), SceneError> {
    #[derive(serde::Deserialize)]
    struct Kind {
        #[serde(rename = "type")]
        kind: Option<S<String>>,
    }
    #[derive(serde::Deserialize)]
    struct Kinds {
        #[serde(default)]
        material: Vec<Kind>,
        #[serde(default)]
        shape: Vec<Kind>,
        #[serde(default)]
        light: Vec<Kind>,
    }
    // Anything this view cannot read (a `type` that is not a string, say) the schema reports.
    let Ok(kinds) = toml::from_str::<Kinds>(text) else {
        return Ok(());
    };
    for (table, list, types) in [
        ("material", &kinds.material, MATERIAL_TYPE_NAMES.join(", ").as_str()),
        ("shape", &kinds.shape, SHAPE_TYPES),
        ("light", &kinds.light, LIGHT_TYPES),
    ] {
        for (i, k) in list.iter().enumerate() {
            if let Some(t) = &k.kind {
                if !types.split(", ").any(|x| x == t.get_ref()) {
                    return Err(cx.at(
                        t.span(),
                        format!("{table}[{i}].type"),
                        format!("unknown {table} type `{}`; expected one of: {types}", t.get_ref()),
                    ));
                }
            }
        }
    }
    Ok(())
}
/// Largest environment map accepted (texels): 2^27, e.g. 16384 × 8192.
const MAX_ENV_TEXELS: usize = 1 << 27;
const MAX_RESOLUTION: i64 = 65536;
const MAX_SEGMENTS: i64 = 1 << 20;
const MAX_SUBDIVISIONS: i64 = 9;

#[derive(Clone, Copy, PartialEq)]
pub(crate) enum SpectrumUse {
    Reflectance,
    Emission,
}

/// Validates a raw scene into a [`Scene`]; the material modules (src/scene/materials) add
/// their parsers to it.
pub(crate) struct Builder<'a> {
    pub(crate) cx: &'a ErrCtx<'a>,
    /// The document's span tree (names the field of a deserialisation error).
    tree: &'a Node,
    source: &'a Path,
    pub(crate) spectra: Vec<SampledSpectrum>,
    /// Images an importer decoded (load_str_with_extras).
    images: &'a [(String, UvTexture)],
}

pub(crate) type R<T> = Result<T, SceneError>;

impl Builder<'_> {
    /// Rejects the first field in `present` that is set but not in `allowed` for a `kind` of
    /// `what` (material, shape, light, PSD); `takes` lists the fields that kind accepts.
    pub(crate) fn only_allowed(
        &self,
        present: &[(&str, Option<Range<usize>>)],
        allowed: &[&str],
        takes: &[&str],
        field: &dyn Fn(&str) -> String,
        kind: &str,
        what: &str,
    ) -> R<()> {
        for (name, span) in present {
            if let Some(span) = span {
                if !allowed.contains(name) {
                    return self.err(
                        span.clone(),
                        &field(name),
                        format!(
                            "`{name}` is not a field of a `{kind}` {what} (it takes: {})",
                            takes.join(", ")
                        ),
                    );
                }
            }
        }
        Ok(())
    }

    pub(crate) fn err<T>(&self, span: Range<usize>, field: &str, msg: impl Into<String>) -> R<T> {
        Err(self.cx.at(span, field, msg))
    }

    /// A deserialisation error's `message` at `span`, the field named from the document.
    pub(crate) fn schema_error(&self, message: &str, span: Option<Range<usize>>) -> SceneError {
        self.cx.schema_at(message, span, self.tree)
    }
    pub(crate) fn num(&self, v: &S<f64>, field: &str) -> R<f32> {
        let x = *v.get_ref();
        if !x.is_finite() || !(x as f32).is_finite() {
            return self.err(v.span(), field, format!("must be a finite number, got {}", fmt_num(x)));
        }
        Ok(x as f32)
    }

    pub(crate) fn positive(&self, v: &S<f64>, field: &str) -> R<f32> {
        let x = self.num(v, field)?;
        if x <= 0.0 {
            return self.err(v.span(), field, format!("must be positive, got {}", fmt_num(x as f64)));
        }
        Ok(x)
    }

    pub(crate) fn non_negative(&self, v: &S<f64>, field: &str) -> R<f32> {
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

    /// A light's or emitter's strength (emission scale, irradiance, radiance, sky or map
    /// scale): non-negative and at most `MAX_LIGHT_SCALE`.
    pub(crate) fn light_scale(&self, v: &S<f64>, field: &str) -> R<f32> {
        let x = self.non_negative(v, field)?;
        if *v.get_ref() > MAX_LIGHT_SCALE {
            return self.err(
                v.span(),
                field,
                format!(
                    "must be at most {}, got {}: glint carries radiance in f32, and paths through a \
                     stronger light would overflow it (to infinity, dropped samples and a black image)",
                    fmt_num(MAX_LIGHT_SCALE),
                    fmt_num(*v.get_ref())
                ),
            );
        }
        Ok(x)
    }

    pub(crate) fn vec3(&self, v: &S<Exact<f64, 3>>, field: &str) -> R<Vec3> {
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

    pub(crate) fn direction(&self, v: &S<Exact<f64, 3>>, field: &str) -> R<Vec3> {
        let d = self.vec3(v, field)?;
        let n = d.normalize_or_zero();
        if n == Vec3::ZERO || !n.is_finite() {
            return self.err(v.span(), field, "zero-length direction");
        }
        Ok(n)
    }

    pub(crate) fn int(&self, v: &S<i64>, field: &str, lo: i64, hi: i64) -> R<i64> {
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

    pub(crate) fn add_spectrum(&mut self, s: SampledSpectrum) -> u32 {
        if let Some(i) = self.spectra.iter().position(|t| *t == s) {
            return i as u32;
        }
        self.spectra.push(s);
        (self.spectra.len() - 1) as u32
    }

    pub(crate) fn default_d65(&mut self) -> u32 {
        let d65 = spectral::named("D65").unwrap_or_else(|| spectral::constant(1.0));
        self.add_spectrum(d65)
    }

    pub(crate) fn spectrum(&mut self, v: &S<RawSpectrum>, field: &str, usage: SpectrumUse) -> R<u32> {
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
            RawSpectrum::Rgb(c) => {
                let rgb = self.vec3(&S::new(span.clone(), Exact(*c)), field)?.to_array();
                match usage {
                    SpectrumUse::Reflectance => {
                        if rgb.iter().any(|c| !(0.0..=1.0).contains(c)) {
                            return self.err(
                                span,
                                field,
                                format!("the rgb components of a reflectance must lie in [0, 1], got {c:?}"),
                            );
                        }
                        spectral::rgb_to_spectrum(rgb)
                    }
                    SpectrumUse::Emission => {
                        if rgb.iter().any(|c| *c < 0.0) {
                            return self.err(
                                span,
                                field,
                                format!("the rgb components of an emission must not be negative, got {c:?}"),
                            );
                        }
                        spectral::rgb_to_emission_spectrum(rgb)
                    }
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

    pub(crate) fn build(mut self, raw: RawScene, tables: Vec<toml_edit::Table>, extra: &[ExtraMesh]) -> R<Scene> {
        let camera = self.camera(&raw.camera)?;
        let render = self.render(raw.render.as_ref())?;
        let coherence = self.coherence(raw.coherence.as_ref())?;
        let (materials, by_name) = self.materials(&raw.material, tables)?;
        let mut mesh = TriangleMesh::default();
        for (i, s) in raw.shape.iter().enumerate() {
            self.shape(s, i, &by_name, &mut mesh)?;
        }
        for (i, m) in extra.iter().enumerate() {
            let Some(&id) = by_name.get(&m.material) else {
                return Err(self.cx.at_start(
                    format!("mesh[{i}].material"),
                    format!("unknown material `{}`", m.material),
                ));
            };
            append(&mut mesh, &m.geometry, id).map_err(|e| self.cx.at_start(format!("mesh[{i}]"), e))?;
        }
        let (distant_lights, point_lights, environment) = self.lights(&raw.light)?;
        let regions = self.regions(&raw.region)?;
        let emissive = mesh
            .material
            .iter()
            .any(|&m| materials[m as usize].emission.as_ref().is_some_and(|e| e.scale > 0.0));
        if distant_lights.is_empty() && point_lights.is_empty() && environment.is_none() && !emissive {
            return Err(self.cx.at_start(
                "light",
                "scene has no light (add a [[light]], or an emissive material with a positive scale on a shape)",
            ));
        }
        Ok(Scene {
            source: self.source.to_path_buf(),
            camera,
            render,
            coherence,
            spectra: self.spectra,
            materials,
            mesh,
            distant_lights,
            point_lights,
            environment,
            regions,
        })
    }

    pub(crate) fn regions(&self, raw: &[S<RawRegion>]) -> R<Vec<Region>> {
        let mut out: Vec<Region> = Vec::new();
        for (i, r) in raw.iter().enumerate() {
            let f = |k: &str| format!("region[{i}].{k}");
            let name = r.get_ref().name.get_ref().trim().to_string();
            if name.is_empty() || name.contains(',') {
                return self.err(
                    r.get_ref().name.span(),
                    &f("name"),
                    "region name must be non-empty and contain no comma (it is a CSV field)",
                );
            }
            if name == "image" || out.iter().any(|o| o.name == name) {
                return self.err(
                    r.get_ref().name.span(),
                    &f("name"),
                    format!("region name {name:?} is taken (\"image\" is the whole image)"),
                );
            }
            let v = &r.get_ref().rect;
            let a = v.get_ref();
            let ok = a.iter().all(|x| x.is_finite() && (0.0..=1.0).contains(x)) && a[0] < a[2] && a[1] < a[3];
            if !ok {
                return self.err(
                    v.span(),
                    &f("rect"),
                    format!(
                        "must be [x0, y0, x1, y1] in normalised image coordinates (0..1, y down) \
                         with x0 < x1 and y0 < y1, got [{}, {}, {}, {}]",
                        fmt_num(a[0]),
                        fmt_num(a[1]),
                        fmt_num(a[2]),
                        fmt_num(a[3])
                    ),
                );
            }
            out.push(Region {
                name,
                rect: a.map(|x| x as f32),
            });
        }
        Ok(out)
    }

    pub(crate) fn camera(&self, c: &S<RawCamera>) -> R<Camera> {
        let c = c.get_ref();
        let position = self.vec3(&c.position, "camera.position")?;
        let look_at = self.vec3(&c.look_at, "camera.look_at")?;
        // The view direction in f64: in f32 |look_at − position|² overflows for coordinates
        // beyond ~1e19, which would read as a zero-length direction.
        let (p64, l64) = (c.position.get_ref(), c.look_at.get_ref());
        let d64 = [l64[0] - p64[0], l64[1] - p64[1], l64[2] - p64[2]];
        let len64 = (d64[0] * d64[0] + d64[1] * d64[1] + d64[2] * d64[2]).sqrt();
        let farthest = p64.iter().chain(l64.iter()).fold(0.0f64, |m, x| m.max(x.abs()));
        if len64 > MAX_COORDINATE || farthest > MAX_COORDINATE {
            return self.err(
                c.position.span(),
                "camera.position",
                format!(
                    "the camera is {} m from look_at and {} m from the origin; glint traces in f32 and \
                     keeps the scene within {} m",
                    fmt_num(len64),
                    fmt_num(farthest),
                    fmt_num(MAX_COORDINATE)
                ),
            );
        }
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
        for &r in res.iter() {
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

    pub(crate) fn render(&self, r: Option<&S<RawRender>>) -> R<RenderSettings> {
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
                .map(|v| self.int(v, "render.max_depth", 1, 64))
                .transpose()?
                .map(|v| v as u32),
            seed: r
                .seed
                .as_ref()
                .map(|v| self.int(v, "render.seed", 0, i64::MAX))
                .transpose()?
                .map(|v| v as u64),
            mode: match &r.mode {
                None => None,
                Some(m) => Some(RenderMode::parse(m.get_ref()).ok_or_else(|| {
                    self.cx.at(
                        m.span(),
                        "render.mode",
                        format!(
                            "unknown mode {:?} (expected one of: sample-solve, coherent, pc-sampling, ray-optics)",
                            m.get_ref()
                        ),
                    )
                })?),
            },
            manifold_nee: r.manifold_nee.as_ref().map(|v| *v.get_ref()),
        })
    }

    pub(crate) fn coherence(&self, r: Option<&S<RawCoherence>>) -> R<CoherenceSettings> {
        let mut c = CoherenceSettings::default();
        let Some(r) = r else { return Ok(c) };
        let r = r.get_ref();
        let four_pi = 4.0 * std::f32::consts::PI;
        let solid_angle = |v: &S<f64>, field: &str| -> R<f32> {
            let x = self.positive(v, field)?;
            if x > four_pi {
                return self.err(v.span(), field, format!("a solid angle must be at most 4π sr, got {x}"));
            }
            Ok(x)
        };
        if let Some(v) = &r.c_src {
            c.c_src = self.positive(v, "coherence.c_src")?;
        }
        if let Some(v) = &r.max_solid_angle {
            c.omega_max = solid_angle(v, "coherence.max_solid_angle")?;
            c.pc_solid_angle = c.omega_max;
        }
        if let Some(v) = &r.source_area {
            c.source_area_m2 = self.positive(v, "coherence.source_area")? * 1e-6;
        }
        if let Some(v) = &r.pc_solid_angle {
            c.pc_solid_angle = solid_angle(v, "coherence.pc_solid_angle")?;
        }
        Ok(c)
    }

    pub(crate) fn materials(
        &mut self,
        raw: &[S<RawMaterial>],
        tables: Vec<toml_edit::Table>,
    ) -> R<(Vec<Material>, HashMap<String, u32>)> {
        let mut out = Vec::new();
        let mut by_name: HashMap<String, u32> = HashMap::new();
        for (i, (m, mut table)) in raw.iter().zip(tables).enumerate() {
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
            for common in ["name", "type", "emission"] {
                table.remove(common);
            }
            let Some(&type_name) = MATERIAL_TYPE_NAMES.iter().find(|t| **t == m.kind.get_ref().as_str()) else {
                return self.err(
                    m.kind.span(),
                    &f("type"),
                    format!(
                        "unknown material type `{}`; expected one of: {}",
                        m.kind.get_ref(),
                        MATERIAL_TYPE_NAMES.join(", ")
                    ),
                );
            };
            let cx = super::materials::parse::KindCx {
                index: i,
                type_name,
                type_span: m.kind.span(),
                table,
            };
            let material_kind = parse_kind(self, &cx)?;
            let emission = match &m.emission {
                None => None,
                Some(e) => {
                    let e = e.get_ref();
                    let spectrum = match (&e.spectrum, &e.rgb) {
                        (Some(_), Some(rgb)) => {
                            return self.err(
                                rgb.span(),
                                &f("emission.rgb"),
                                "give either `spectrum` or `rgb`, not both",
                            )
                        }
                        (Some(s), None) => self.spectrum(s, &f("emission.spectrum"), SpectrumUse::Emission)?,
                        (None, Some(rgb)) => {
                            let raw = S::new(rgb.span(), RawSpectrum::Rgb(rgb.get_ref().0));
                            self.spectrum(&raw, &f("emission.rgb"), SpectrumUse::Emission)?
                        }
                        (None, None) => self.default_d65(),
                    };
                    let scale = match &e.scale {
                        Some(s) => self.light_scale(s, &f("emission.scale"))?,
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
                kind: material_kind,
                emission,
            });
        }
        Ok((out, by_name))
    }

    /// An IOR value → `Ior` (n and k added to the spectra). n must be positive and k
    /// non-negative (and both finite) at every grid wavelength.
    pub(crate) fn ior(&mut self, v: &S<RawIor>, field: &str) -> R<Ior> {
        let span = v.span();
        // (n, k, and where to report a bad n / k: field and span).
        let whole = |f: String| ((f.clone(), span.clone()), (f, span.clone()));
        let (n, k, (n_at, k_at)) = match v.get_ref() {
            RawIor::Constant(x) => {
                let x = self.positive(&S::new(span.clone(), *x), field)?;
                (spectral::constant(x), spectral::constant(0.0), whole(field.to_string()))
            }
            RawIor::Named(name) => match spectral::named_ior(name) {
                Some((n, k)) => (n, k, whole(field.to_string())),
                None => {
                    return self.err(
                        span,
                        field,
                        format!("unknown IOR `{name}`; known names: {}", spectral::IOR_NAMES.join(", ")),
                    )
                }
            },
            RawIor::Cauchy([a, b]) => {
                let f = format!("{field}.cauchy");
                let a = self.num(&S::new(span.clone(), *a), &f)?;
                let b = self.num(&S::new(span.clone(), *b), &f)?;
                (spectral::cauchy(a, b), spectral::constant(0.0), whole(f))
            }
            RawIor::Sellmeier(s) => {
                let f = format!("{field}.sellmeier");
                let b = self.vec3(&S::new(span.clone(), s.b), &f)?.to_array();
                let c = self.vec3(&S::new(span.clone(), s.c), &f)?.to_array();
                (spectral::sellmeier(b, c), spectral::constant(0.0), whole(f))
            }
            RawIor::Nk { n, k } => {
                let (nf, kf) = (format!("{field}.n"), format!("{field}.k"));
                let nn = self.ior_spectrum(n, &nf)?;
                let kk = match k {
                    Some(k) => self.ior_spectrum(k, &kf)?,
                    None => spectral::constant(0.0),
                };
                let k_span = k.as_ref().map_or(span.clone(), |k| k.span());
                (nn, kk, ((nf, n.span()), (kf, k_span)))
            }
        };
        self.check_ior(&n, n_at.1, &n_at.0, "n", true)?;
        self.check_ior(&k, k_at.1, &k_at.0, "k", false)?;
        let dispersive = spectral::ior::is_dispersive(&n);
        Ok(Ior {
            n: self.add_spectrum(n),
            k: self.add_spectrum(k),
            dispersive,
        })
    }

    /// `n` (positive) or `k` (non-negative) must hold at every grid wavelength.
    pub(crate) fn check_ior(
        &self,
        s: &SampledSpectrum,
        span: Range<usize>,
        field: &str,
        what: &str,
        positive: bool,
    ) -> R<()> {
        for (i, &v) in s.0.iter().enumerate() {
            let bad = !v.is_finite() || if positive { v <= 0.0 } else { v < 0.0 };
            if bad {
                let need = if positive { "positive" } else { "non-negative" };
                return self.err(
                    span,
                    field,
                    format!(
                        "{what} must be finite and {need} over 380–780 nm, but {what}({} nm) = {}",
                        spectral::wavelength_nm(i),
                        fmt_num(v as f64)
                    ),
                );
            }
        }
        Ok(())
    }

    /// The `n` or `k` of an `{ n, k }` IOR: a number or a `{ nm, values }` table.
    pub(crate) fn ior_spectrum(&mut self, v: &S<RawSpectrum>, field: &str) -> R<SampledSpectrum> {
        let span = v.span();
        match v.get_ref() {
            RawSpectrum::Constant(c) => Ok(spectral::constant(self.num(&S::new(span, *c), field)?)),
            RawSpectrum::Table { nm, values } => {
                let nm: Vec<f32> = nm.iter().map(|&x| x as f32).collect();
                let values: Vec<f32> = values.iter().map(|&x| x as f32).collect();
                spectral::from_table(&nm, &values).or_else(|e| self.err(span, field, format!("invalid table: {e}")))
            }
            _ => self.err(
                span,
                field,
                "an IOR component must be a number or a table { nm = [...], values = [...] }",
            ),
        }
    }

    /// `thickness_noise = { amplitude, scale_mm, octaves }`: amplitude >= 0 (relative),
    /// scale_mm > 0, octaves 1..=8 (default 4).
    pub(crate) fn shape(
        &self,
        s: &S<RawShape>,
        i: usize,
        by_name: &HashMap<String, u32>,
        mesh: &mut TriangleMesh,
    ) -> R<()> {
        let s = s.get_ref();
        let f = |name: &str| format!("shape[{i}].{name}");
        let kind = s.kind.get_ref().as_str();
        let allowed: &[&str] = match kind {
            "obj" => &["file"],
            "quad" => &["size"],
            "disk" => &["radius", "inner_radius", "segments"],
            "box" => &["size", "flip_normals"],
            "sphere" => &["radius", "subdivisions"],
            "rock" => &["radius", "subdivisions", "displacement"],
            "cylinder" => &["radius", "height", "segments", "capped"],
            other => {
                return self.err(
                    s.kind.span(),
                    &f("type"),
                    format!("unknown shape type `{other}`; expected one of: {SHAPE_TYPES}"),
                )
            }
        };
        let present: [(&str, Option<Range<usize>>); 10] = [
            ("file", s.file.as_ref().map(|v| v.span())),
            ("inner_radius", s.inner_radius.as_ref().map(|v| v.span())),
            ("displacement", s.displacement.as_ref().map(|v| v.span())),
            ("size", s.size.as_ref().map(|v| v.span())),
            ("radius", s.radius.as_ref().map(|v| v.span())),
            ("height", s.height.as_ref().map(|v| v.span())),
            ("segments", s.segments.as_ref().map(|v| v.span())),
            ("subdivisions", s.subdivisions.as_ref().map(|v| v.span())),
            ("capped", s.capped.as_ref().map(|v| v.span())),
            ("flip_normals", s.flip_normals.as_ref().map(|v| v.span())),
        ];
        let mut takes: Vec<&str> = allowed.to_vec();
        takes.extend(["material", "transform"]);
        if kind != "box" {
            takes.push("flip_normals");
        }
        let mut allowed = allowed.to_vec();
        allowed.push("flip_normals");
        self.only_allowed(&present, &allowed, &takes, &f, kind, "shape")?;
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
            "disk" => {
                let outer = need(s.radius.as_ref(), "radius")?;
                let inner = match &s.inner_radius {
                    Some(v) => {
                        let r = self.non_negative(v, &f("inner_radius"))?;
                        if r >= outer {
                            return self.err(
                                v.span(),
                                &f("inner_radius"),
                                format!("must be below radius ({}), got {}", fmt_num(outer as f64), fmt_num(r as f64)),
                            );
                        }
                        r
                    }
                    None => 0.0,
                };
                shapes::annulus(inner, outer, count(s.segments.as_ref(), "segments", 64, 3, MAX_SEGMENTS)?)
            }
            "box" => {
                let v = size(3)?;
                shapes::cuboid(Vec3::new(v[0], v[1], v[2]))
            }
            "sphere" => shapes::icosphere(
                need(s.radius.as_ref(), "radius")?,
                count(s.subdivisions.as_ref(), "subdivisions", 4, 0, MAX_SUBDIVISIONS)?,
            ),
            "rock" => {
                let displacement = match &s.displacement {
                    Some(d) => {
                        let x = self.num(d, &f("displacement"))?;
                        if !(0.0..0.5).contains(&x) {
                            return self.err(d.span(), &f("displacement"), format!("must be in [0, 0.5), got {x}"));
                        }
                        x
                    }
                    None => 0.25,
                };
                shapes::rock(
                    need(s.radius.as_ref(), "radius")?,
                    count(s.subdivisions.as_ref(), "subdivisions", 4, 0, MAX_SUBDIVISIONS)?,
                    displacement,
                )
            }
            _ /* cylinder */ => shapes::cylinder(
                need(s.radius.as_ref(), "radius")?,
                need(s.height.as_ref(), "height")?,
                count(s.segments.as_ref(), "segments", 64, 3, MAX_SEGMENTS)?,
                s.capped.as_ref().is_none_or(|b| *b.get_ref()),
            ),
        };
        if s.flip_normals.as_ref().is_some_and(|b| *b.get_ref()) {
            geo.flip();
        }
        if let Some(t) = &s.transform {
            self.transform(t, i)?.apply(&mut geo);
        }
        // An error in the placed geometry is the transform's if there is one, else the size's.
        let (span, field) = match (&s.transform, &s.file, &s.radius, &s.size) {
            (Some(t), ..) => (t.span(), "transform"),
            (None, Some(file), ..) => (file.span(), "file"),
            (None, None, Some(r), _) => (r.span(), "radius"),
            (None, None, None, Some(v)) => (v.span(), "size"),
            _ => (s.kind.span(), "type"),
        };
        append(mesh, &geo, material).or_else(|e| self.err(span, &f(field), e))
    }

    pub(crate) fn transform(&self, t: &S<RawTransform>, i: usize) -> R<Transform> {
        let t = t.get_ref();
        let f = |name: &str| format!("shape[{i}].transform.{name}");
        let mut out = Transform::default();
        if let Some(v) = &t.matrix {
            if let Some((name, span)) = [
                ("translate", t.translate.as_ref().map(|x| x.span())),
                ("rotate", t.rotate.as_ref().map(|x| x.span())),
                ("scale", t.scale.as_ref().map(|x| x.span())),
            ]
            .into_iter()
            .find_map(|(n, s)| s.map(|s| (n, s)))
            {
                return self.err(
                    span,
                    &f(name),
                    format!("`{name}` cannot be combined with `matrix` (fold it into the matrix)"),
                );
            }
            let a = v.get_ref();
            if a.len() != 16 {
                return self.err(
                    v.span(),
                    &f("matrix"),
                    format!("a matrix needs 16 numbers (row-major 4x4), got {}", a.len()),
                );
            }
            if let Some(x) = a.iter().find(|x| !x.is_finite() || !(**x as f32).is_finite()) {
                return self.err(
                    v.span(),
                    &f("matrix"),
                    format!("must be finite numbers, got {}", fmt_num(*x)),
                );
            }
            if a[12..] != [0.0, 0.0, 0.0, 1.0] {
                return self.err(
                    v.span(),
                    &f("matrix"),
                    format!(
                        "the last row must be 0 0 0 1 (an affine transform), got {} {} {} {}",
                        fmt_num(a[12]),
                        fmt_num(a[13]),
                        fmt_num(a[14]),
                        fmt_num(a[15])
                    ),
                );
            }
            let cols: Vec<f32> = (0..16).map(|i| a[(i % 4) * 4 + i / 4] as f32).collect();
            let m = glam::Mat4::from_cols_slice(&cols);
            let lin = glam::Mat3::from_mat4(m);
            let scale = lin.x_axis.length() * lin.y_axis.length() * lin.z_axis.length();
            let det = lin.determinant();
            if !(det.abs() > 1e-9 * scale && lin.inverse().is_finite()) {
                return self.err(v.span(), &f("matrix"), "the matrix is singular (not invertible)");
            }
            return Ok(Transform::from_matrix(m));
        }
        if let Some(v) = &t.translate {
            out.translate = self.vec3(v, &f("translate"))?;
        }
        if let Some(v) = &t.rotate {
            out.rotate_deg = self.vec3(v, &f("rotate"))?;
        }
        if let Some(v) = &t.scale {
            let sc = S::new(v.span(), Exact(v.get_ref().0));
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

    /// Read and validate the environment map `file` (relative to the scene file's folder).
    pub(crate) fn environment_map(&self, file: &S<String>, field: &str) -> R<EnvironmentMap> {
        let dir = self.source.parent().unwrap_or(Path::new(""));
        let path = dir.join(file.get_ref());
        if !path.is_file() {
            let why = if path.exists() { "is not a file" } else { "not found" };
            return self.err(file.span(), field, format!("environment map {} {why}", path.display()));
        }
        let (width, height, rgb) = read_exr_rgb(&path)
            .or_else(|e| self.err(file.span(), field, format!("cannot read environment map: {e}")))?;
        if width == 0 || height == 0 || width.saturating_mul(height) > MAX_ENV_TEXELS {
            return self.err(
                file.span(),
                field,
                format!(
                    "environment map {} is {width}x{height}; it must have between 1 and {MAX_ENV_TEXELS} texels",
                    path.display()
                ),
            );
        }
        if let Some(i) = rgb.iter().position(|c| c.iter().any(|v| !v.is_finite() || *v < 0.0)) {
            return self.err(
                file.span(),
                field,
                format!(
                    "environment map {}: texel ({}, {}) is {:?}; every R, G, B must be finite and non-negative",
                    path.display(),
                    i % width,
                    i / width,
                    rgb[i]
                ),
            );
        }
        Ok(EnvironmentMap {
            path,
            width: width as u32,
            height: height as u32,
            rgb,
        })
    }

    /// A Preetham sky (`type = "sky"`, scene/sky.rs): the baked environment and, unless
    /// `sun = false`, the sun as a distant light.
    pub(crate) fn sky(&mut self, l: &RawLight, i: usize) -> R<(Option<DistantLight>, Environment)> {
        let f = |name: &str| format!("light[{i}].{name}");
        let Some(d) = &l.direction else {
            return self.err(
                l.kind.span(),
                &f("direction"),
                "a `sky` light needs `direction`, the direction sunlight travels",
            );
        };
        let sun_travel = self.direction(d, &f("direction"))?;
        if sun_travel.y >= -1e-3 {
            return self.err(
                d.span(),
                &f("direction"),
                "the sun must be above the horizon: sunlight must travel downward (y < 0)",
            );
        }
        let turbidity = match &l.turbidity {
            Some(t) => {
                let x = self.num(t, &f("turbidity"))? as f64;
                let (lo, hi) = sky::TURBIDITY_RANGE;
                if !(lo..=hi).contains(&x) {
                    return self.err(
                        t.span(),
                        &f("turbidity"),
                        format!(
                            "must be in [{lo}, {hi}] (the range of Preetham's fits), got {}",
                            fmt_num(x)
                        ),
                    );
                }
                x
            }
            None => 3.0,
        };
        let scale = match &l.scale {
            Some(s) => self.light_scale(s, &f("scale"))? as f64,
            None => sky::DEFAULT_SCALE,
        };
        let ground_albedo = match &l.ground_albedo {
            Some(a) => {
                let x = self.non_negative(a, &f("ground_albedo"))? as f64;
                if x > 1.0 {
                    return self.err(
                        a.span(),
                        &f("ground_albedo"),
                        format!("must be in [0, 1], got {}", fmt_num(x)),
                    );
                }
                x
            }
            None => sky::DEFAULT_GROUND_ALBEDO,
        };
        let resolution = match &l.resolution {
            Some(r) => {
                let [w, h] = r.get_ref().0;
                if !(4..=8192).contains(&w) || !(2..=4096).contains(&h) {
                    return self.err(
                        r.span(),
                        &f("resolution"),
                        format!("width must be in 4..=8192 and height in 2..=4096, got [{w}, {h}]"),
                    );
                }
                [w as u32, h as u32]
            }
            None => sky::DEFAULT_RESOLUTION,
        };
        let params = sky::SkyParams {
            sun_travel,
            turbidity,
            scale,
            ground_albedo,
            resolution,
        };
        let (mut sun, sun_spectrum, map) = sky::daylight(&params);
        let with_sun = l.sun.as_ref().is_none_or(|b| *b.get_ref());
        let sun = if with_sun {
            sun.spectrum = self.add_spectrum(sun_spectrum);
            Some(sun)
        } else {
            None
        };
        let spectrum = self.add_spectrum(spectral::emission_white());
        Ok((
            sun,
            Environment {
                spectrum,
                scale: 1.0,
                map: Some(map),
            },
        ))
    }

    /// A light's required non-negative amount (`irradiance` / `radiance`).
    pub(crate) fn light_amount(&self, l: &RawLight, i: usize, name: &str, v: Option<&S<f64>>) -> R<f32> {
        let field = format!("light[{i}].{name}");
        match v {
            Some(v) => self.light_scale(v, &field),
            None => {
                let alt = if l.kind.get_ref() == "environment" {
                    " (or `file` for an environment map)"
                } else {
                    ""
                };
                self.err(
                    l.kind.span(),
                    &field,
                    format!("a `{}` light needs `{name}`{alt}", l.kind.get_ref()),
                )
            }
        }
    }

    #[allow(clippy::type_complexity)]
    pub(crate) fn lights(
        &mut self,
        raw: &[S<RawLight>],
    ) -> R<(Vec<DistantLight>, Vec<PointLight>, Option<Environment>)> {
        let mut distant = Vec::new();
        let mut points = Vec::new();
        let mut env: Option<(usize, Environment)> = None;
        for (i, l) in raw.iter().enumerate() {
            let l = l.get_ref();
            let f = |name: &str| format!("light[{i}].{name}");
            let kind = l.kind.get_ref().as_str();
            let allowed: &[&str] = match kind {
                "distant" => &["direction", "angular_diameter", "irradiance", "spectrum"],
                "point" => &["position", "intensity", "spectrum"],
                "spot" => &[
                    "position",
                    "direction",
                    "intensity",
                    "cutoff_angle",
                    "beam_width",
                    "falloff",
                    "spectrum",
                ],
                "environment" => &["radiance", "spectrum", "file", "scale"],
                "sky" => &["direction", "turbidity", "scale", "ground_albedo", "resolution", "sun"],
                other => {
                    return self.err(
                        l.kind.span(),
                        &f("type"),
                        format!("unknown light type `{other}`; expected one of: {LIGHT_TYPES}"),
                    )
                }
            };
            let present: [(&str, Option<Range<usize>>); 16] = [
                ("position", l.position.as_ref().map(|v| v.span())),
                ("intensity", l.intensity.as_ref().map(|v| v.span())),
                ("cutoff_angle", l.cutoff_angle.as_ref().map(|v| v.span())),
                ("beam_width", l.beam_width.as_ref().map(|v| v.span())),
                ("falloff", l.falloff.as_ref().map(|v| v.span())),
                ("direction", l.direction.as_ref().map(|v| v.span())),
                ("turbidity", l.turbidity.as_ref().map(|v| v.span())),
                ("ground_albedo", l.ground_albedo.as_ref().map(|v| v.span())),
                ("resolution", l.resolution.as_ref().map(|v| v.span())),
                ("sun", l.sun.as_ref().map(|v| v.span())),
                ("angular_diameter", l.angular_diameter.as_ref().map(|v| v.span())),
                ("irradiance", l.irradiance.as_ref().map(|v| v.span())),
                ("radiance", l.radiance.as_ref().map(|v| v.span())),
                ("spectrum", l.spectrum.as_ref().map(|v| v.span())),
                ("file", l.file.as_ref().map(|v| v.span())),
                ("scale", l.scale.as_ref().map(|v| v.span())),
            ];
            self.only_allowed(&present, allowed, allowed, &f, kind, "light")?;
            if kind == "sky" {
                if let Some((j, _)) = env {
                    return self.err(
                        l.kind.span(),
                        &f("type"),
                        format!("at most one environment light is allowed (the first is light[{j}])"),
                    );
                }
                let (sun, environment) = self.sky(l, i)?;
                distant.extend(sun);
                env = Some((i, environment));
                continue;
            }
            if kind == "environment" {
                // Exactly one of the two forms: `file` (+ `scale`) or `radiance` (+ `spectrum`).
                let map_field = match (&l.file, &l.scale) {
                    (Some(_), _) => Some("file"),
                    (None, Some(_)) => Some("scale"),
                    _ => None,
                };
                let const_field = match (&l.radiance, &l.spectrum) {
                    (Some(v), _) => Some(("radiance", v.span())),
                    (None, Some(v)) => Some(("spectrum", v.span())),
                    _ => None,
                };
                if let (Some(mf), Some((cf, span))) = (map_field, const_field) {
                    return self.err(
                        span,
                        &f(cf),
                        format!(
                            "`{cf}` cannot be combined with `{mf}`: an environment light is either a map \
                             (`file`, optional `scale`) or constant (`radiance`, optional `spectrum`)"
                        ),
                    );
                }
                if l.file.is_none() {
                    if let Some(sc) = &l.scale {
                        return self.err(
                            sc.span(),
                            &f("scale"),
                            "`scale` belongs to an environment map; give `file` too, or use `radiance` for a constant environment",
                        );
                    }
                }
            }
            if let (Some(file), "environment") = (&l.file, kind) {
                if let Some((j, _)) = env {
                    return self.err(
                        l.kind.span(),
                        &f("type"),
                        format!("at most one environment light is allowed (the first is light[{j}])"),
                    );
                }
                let scale = match &l.scale {
                    Some(s) => self.light_scale(s, &f("scale"))?,
                    None => 1.0,
                };
                let map = self.environment_map(file, &f("file"))?;
                let spectrum = self.add_spectrum(spectral::emission_white());
                env = Some((
                    i,
                    Environment {
                        spectrum,
                        scale,
                        map: Some(map),
                    },
                ));
                continue;
            }
            let spectrum = match &l.spectrum {
                Some(s) => self.spectrum(s, &f("spectrum"), SpectrumUse::Emission)?,
                None => self.default_d65(),
            };
            if kind == "point" || kind == "spot" {
                points.push(self.point_light(l, i, spectrum)?);
            } else if kind == "distant" {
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
        Ok((distant, points, env.map(|(_, e)| e)))
    }

    /// A `point` or `spot` light (light[i]) with its spectrum already read.
    fn point_light(&self, l: &RawLight, i: usize, spectrum: u32) -> R<PointLight> {
        let f = |name: &str| format!("light[{i}].{name}");
        let kind = l.kind.get_ref().as_str();
        let Some(p) = &l.position else {
            return self.err(
                l.kind.span(),
                &f("position"),
                format!("a `{kind}` light needs `position`"),
            );
        };
        let position = self.vec3(p, &f("position"))?;
        if position.as_dvec3().length() > MAX_COORDINATE {
            return self.err(
                p.span(),
                &f("position"),
                format!("must lie within {} m of the origin", fmt_num(MAX_COORDINATE)),
            );
        }
        let intensity = self.light_amount(l, i, "intensity", l.intensity.as_ref())?;
        let spot = if kind == "spot" {
            let Some(d) = &l.direction else {
                return self.err(
                    l.kind.span(),
                    &f("direction"),
                    "a `spot` light needs `direction` (its axis)",
                );
            };
            let direction = self.direction(d, &f("direction"))?;
            let cutoff = match &l.cutoff_angle {
                Some(a) => {
                    let x = *a.get_ref();
                    if !(x > 0.0 && x <= 180.0) {
                        return self.err(
                            a.span(),
                            &f("cutoff_angle"),
                            format!("must be in (0, 180] degrees, got {}", fmt_num(x)),
                        );
                    }
                    x
                }
                None => 20.0,
            };
            let beam = match &l.beam_width {
                Some(a) => {
                    let x = *a.get_ref();
                    if !(0.0..=cutoff).contains(&x) {
                        return self.err(
                            a.span(),
                            &f("beam_width"),
                            format!(
                                "must be in [0, cutoff_angle] = [0, {}] degrees, got {}",
                                fmt_num(cutoff),
                                fmt_num(x)
                            ),
                        );
                    }
                    x
                }
                None => 0.75 * cutoff,
            };
            let falloff = match l.falloff.as_ref().map(|v| (v.get_ref().as_str(), v.span())) {
                None | Some(("angle", _)) => SpotFalloff::Angle,
                Some(("cosine", _)) => SpotFalloff::Cosine,
                Some((other, span)) => {
                    return self.err(
                        span,
                        &f("falloff"),
                        format!("unknown falloff `{other}`; expected \"angle\" or \"cosine\""),
                    )
                }
            };
            Some(Spot {
                direction,
                cutoff: (cutoff as f32).to_radians(),
                beam_width: (beam as f32).to_radians(),
                falloff,
            })
        } else {
            None
        };
        Ok(PointLight {
            position,
            spectrum,
            intensity,
            spot,
        })
    }
}

/// Append `g` (world space) to `mesh` with material `m`, dropping zero-area or non-finite
/// triangles (and the vertices only they used).
/// Largest emission scale, irradiance, radiance or light scale: leaves f32 headroom for the
/// 4e9 radiance gain of a 0.001° sun disk and the spectral estimator's 1/pdf(λ) factors.
pub(crate) const MAX_LIGHT_SCALE: f64 = 1e20;

/// Farthest a vertex may lie from the origin along any axis (m; 7 astronomical units). The f32
/// ray–triangle test multiplies three coordinate differences (glsl/bvh/triangle.glsl `t_num`):
/// up to (2e12)³ = 8e36 it stays below f32's 3.4e38.
pub(crate) const MAX_COORDINATE: f64 = 1e12;
/// Smallest triangle area (m²) kept: below it the f32 intersection's edge cross products
/// approach f32's smallest normal numbers.
pub(crate) const MIN_TRIANGLE_AREA: f64 = 1e-30;

/// Appends the triangles of `g` with material `m`. Areas are computed in f64 (in f32 the
/// cross product's squared length overflows for edges beyond ~1e9 m and underflows below
/// ~1e-10 m). Zero-area triangles (and slivers under `MIN_TRIANGLE_AREA`) are left out; a
/// vertex beyond `MAX_COORDINATE`, or a shape with no triangle left, is an error.
fn append(mesh: &mut TriangleMesh, g: &Geometry, m: u32) -> Result<(), String> {
    if let Some(p) = g
        .positions
        .iter()
        .find(|p| !p.is_finite() || p.abs().max_element() as f64 > MAX_COORDINATE)
    {
        let c = |x: f32| if x == 0.0 { "0".to_string() } else { format!("{x:.3e}") };
        return Err(format!(
            "a vertex lies at ({}, {}, {}); glint traces in f32 and keeps the scene within {} m of the origin",
            c(p.x),
            c(p.y),
            c(p.z),
            fmt_num(MAX_COORDINATE)
        ));
    }
    let mut remap = vec![u32::MAX; g.positions.len()];
    let mut largest = 0.0f64;
    let before = mesh.indices.len();
    for t in &g.indices {
        let cross = shapes::tri_cross64(&g.positions, t);
        let area = 0.5 * cross.length();
        largest = largest.max(area);
        if !(area >= MIN_TRIANGLE_AREA) {
            continue;
        }
        let face = (cross / cross.length()).as_vec3();
        let mut out = [0u32; 3];
        for (o, &i) in out.iter_mut().zip(t) {
            let i = i as usize;
            if remap[i] == u32::MAX {
                remap[i] = mesh.positions.len() as u32;
                mesh.positions.push(g.positions[i]);
                let n = g.normals.get(i).copied().unwrap_or(Vec3::ZERO);
                mesh.normals
                    .push(if n.is_finite() && n != Vec3::ZERO { n } else { face });
                mesh.uvs.push(g.uvs.get(i).copied().unwrap_or(glam::Vec2::ZERO));
            }
            *o = remap[i];
        }
        mesh.indices.push(out);
        mesh.material.push(m);
    }
    if mesh.indices.len() == before && !g.indices.is_empty() {
        return Err(if largest == 0.0 && g.indices.len() == 1 {
            "its one triangle has zero area".to_string()
        } else if largest == 0.0 {
            format!("all {} triangles have zero area", g.indices.len())
        } else {
            format!(
                "all {} triangles are smaller than {} m² (the largest is {} m²), below what glint's f32 \
                 intersection resolves; scene units are metres",
                g.indices.len(),
                fmt_num(MIN_TRIANGLE_AREA),
                format!("{largest:.3e}")
            )
        });
    }
    Ok(())
}

#[cfg(test)]
#[path = "load_tests.rs"]
mod tests;
