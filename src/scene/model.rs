//! The loaded scene, flattened for the renderer: one triangle soup with a material per
//! triangle, spectra sampled on the renderer's wavelength grid, lights and camera.
//! This is the contract between `scene::load` (which builds it from a TOML file) and
//! `render` (which uploads it). Units: metres, radians, nanometres.

use super::materials::MaterialKind;
use glam::Vec3;
use std::path::PathBuf;

/// Number of samples of every spectrum: 380..=780 nm at 1 nm (docs/PHYSICS.md §2.1 range).
pub const SPECTRUM_SAMPLES: usize = 401;
pub const LAMBDA_MIN_NM: f32 = 380.0;
pub const LAMBDA_MAX_NM: f32 = 780.0;

/// A spectrum on the 1 nm grid 380..=780 nm. Values are relative spectral radiance (emission),
/// or reflectance in [0, 1] (albedo).
#[derive(Clone, Debug, PartialEq)]
pub struct SampledSpectrum(pub Vec<f32>);

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Pinhole camera.
    Pinhole,
    /// Thin lens with aperture radius (m) and focus distance (m) along the view axis.
    ThinLens { aperture_radius: f32, focus_distance: f32 },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    pub position: Vec3,
    pub look_at: Vec3,
    pub up: Vec3,
    /// Vertical field of view, radians.
    pub fov_y: f32,
    pub projection: Projection,
    pub width: u32,
    pub height: u32,
}

/// A complex refractive index η̃(λ) = n(λ) + iκ(λ) of a material relative to vacuum (the
/// exterior medium is vacuum/air, η = 1). Both spectra index `Scene::spectra`, already
/// evaluated on the grid from a constant, Cauchy, Sellmeier or tabulated model.
#[derive(Clone, Debug, PartialEq)]
pub struct Ior {
    pub n: u32,
    pub k: u32,
    /// n varies with λ (Cauchy B ≠ 0, Sellmeier, a table): refraction is a dispersive delta
    /// (docs/PHYSICS.md §2.2).
    pub dispersive: bool,
}

/// A grayscale image on a planar projection (Δn maps §6.7, film thickness maps §6.5): it spans
/// `origin + s·u + t·v`, s, t ∈ [0, 1] (s along the image's width, t down its height from the
/// top row), sampled bilinearly between texel centres and clamped at the edges
/// (glsl/bsdf/planar_texture.glsl, [`PlanarTexture::value`]).
#[derive(Clone, Debug, PartialEq)]
pub struct PlanarTexture {
    pub path: PathBuf,
    pub width: u32,
    pub height: u32,
    /// Row-major, top row first, the image's values as stored (PNG: integer / max; EXR: as is).
    pub texels: Vec<f32>,
    pub origin: Vec3,
    pub u: Vec3,
    pub v: Vec3,
}

impl PlanarTexture {
    /// The texture's value at the world point p: the CPU reference of the kernels'
    /// `planar_texture_value` (the same steps in f32; equal to rounding).
    pub fn value(&self, p: Vec3) -> f32 {
        let (w, h) = (self.width as usize, self.height as usize);
        let q = p - self.origin;
        let x = (q.dot(self.u / self.u.length_squared()) * w as f32 - 0.5).clamp(0.0, (w - 1) as f32);
        let y = (q.dot(self.v / self.v.length_squared()) * h as f32 - 0.5).clamp(0.0, (h - 1) as f32);
        let (x0, y0) = ((x as usize).min(w - 1), (y as usize).min(h - 1));
        let (x1, y1) = ((x0 + 1).min(w - 1), (y0 + 1).min(h - 1));
        let (fx, fy) = (x - x0 as f32, y - y0 as f32);
        let t = |x: usize, y: usize| self.texels[y * w + x];
        let mix = |a: f32, b: f32, f: f32| a * (1.0 - f) + b * f;
        mix(mix(t(x0, y0), t(x1, y0), fx), mix(t(x0, y1), t(x1, y1), fx), fy)
    }
}

/// An RGB image on the mesh's texture coordinates that multiplies a material's albedo
/// (glsl/scene/texture.glsl, [`UvTexture::value`]): uv = (0, 0) is the image's bottom-left
/// corner and (1, 1) its top right (OBJ's and Mitsuba's convention; the glTF importer flips v);
/// it repeats outside [0, 1]², bilinear between texel centres.
#[derive(Clone, Debug, PartialEq)]
pub struct UvTexture {
    pub path: PathBuf,
    pub width: u32,
    pub height: u32,
    /// Linear sRGB, row-major, top row first.
    pub rgb: Vec<[f32; 3]>,
}

impl UvTexture {
    /// The texture at uv: the CPU reference of the kernels' `uv_texture_rgb`.
    pub fn value(&self, uv: glam::Vec2) -> [f32; 3] {
        let (w, h) = (self.width as usize, self.height as usize);
        let x = uv.x.rem_euclid(1.0) * w as f32 - 0.5;
        let y = (1.0 - uv.y.rem_euclid(1.0)) * h as f32 - 0.5;
        let (xf, yf) = (x.floor(), y.floor());
        let (fx, fy) = (x - xf, y - yf);
        let wrap = |i: f32, n: usize| (i as i64).rem_euclid(n as i64) as usize;
        let (x0, x1) = (wrap(xf, w), wrap(xf + 1.0, w));
        let (y0, y1) = (wrap(yf, h), wrap(yf + 1.0, h));
        let t = |x: usize, y: usize| self.rgb[y * w + x];
        let mut out = [0.0; 3];
        for (c, o) in out.iter_mut().enumerate() {
            let top = t(x0, y0)[c] * (1.0 - fx) + t(x1, y0)[c] * fx;
            let bottom = t(x0, y1)[c] * (1.0 - fx) + t(x1, y1)[c] * fx;
            *o = top * (1.0 - fy) + bottom * fy;
        }
        out
    }

    /// The texture block of layout.rs UV_TEX_* (a material's table).
    pub fn block(&self) -> Vec<f32> {
        let mut t = vec![self.width as f32, self.height as f32];
        t.extend(self.rgb.iter().flatten());
        t
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Emission {
    /// Index into `Scene::spectra`.
    pub spectrum: u32,
    pub scale: f32,
    /// Emit from both faces (default: only the side the geometric normal points to).
    pub two_sided: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    pub kind: MaterialKind,
    pub emission: Option<Emission>,
}

/// All geometry as one indexed triangle list in world space.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    pub positions: Vec<Vec3>,
    /// Per-vertex shading normals, same length as `positions`, or empty (flat shading).
    pub normals: Vec<Vec3>,
    /// Per-vertex texture coordinates (UvTexture), same length as `positions`, or empty (all 0).
    pub uvs: Vec<glam::Vec2>,
    pub indices: Vec<[u32; 3]>,
    /// Material index per triangle (same length as `indices`).
    pub material: Vec<u32>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct DistantLight {
    /// Unit direction in which the light *travels* (from the sun toward the scene).
    pub direction: Vec3,
    /// Full angular diameter of the source disc, radians (0 = delta light).
    pub angular_diameter: f32,
    /// Index into `Scene::spectra`: relative spectral irradiance shape.
    pub spectrum: u32,
    /// Irradiance on a surface facing the light: E(λ) = irradiance · spectrum(λ).
    pub irradiance: f32,
}

/// A point light, or a spot light with `spot` (docs/PHYSICS.md §4.1): radiant intensity
/// I(λ, ω) = intensity · spectrum(λ) · falloff(ω) from `position`, so a surface at distance r
/// facing it receives E = I / r².
#[derive(Clone, Debug, PartialEq)]
pub struct PointLight {
    pub position: Vec3,
    /// Index into `Scene::spectra`: relative spectral intensity shape.
    pub spectrum: u32,
    /// Radiant intensity on the axis (W sr⁻¹ per unit of the spectrum).
    pub intensity: f32,
    pub spot: Option<Spot>,
}

/// A spot light's cone about `direction`: full intensity within `beam_width` of the axis, none
/// beyond `cutoff`, and `falloff` between.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spot {
    /// Unit axis of the cone (the direction the light shines).
    pub direction: Vec3,
    /// Half angle of the cone, radians, in (0, π].
    pub cutoff: f32,
    /// Half angle of the fully lit core, radians, in [0, cutoff].
    pub beam_width: f32,
    pub falloff: SpotFalloff,
}

/// How a spot light's intensity falls from its core to its cutoff (θ from the axis).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpotFalloff {
    /// Linear in angle: (cutoff − θ) / (cutoff − beam_width) (Mitsuba 3's `spot`).
    Angle,
    /// Smooth in cosine: t², t = (cos θ − cos cutoff) / (cos beam_width − cos cutoff)
    /// (the glTF KHR_lights_punctual spot).
    Cosine,
}

impl Spot {
    /// The falloff factor at angle θ from the axis, given as cos θ (layout.rs SPOT_*; the GLSL
    /// is glsl/lights/lights.glsl `spot_factor`).
    pub fn factor(&self, cos_theta: f32) -> f32 {
        let cos_cut = self.cutoff.cos();
        if cos_theta <= cos_cut {
            return 0.0;
        }
        match self.falloff {
            SpotFalloff::Angle => {
                let theta = cos_theta.clamp(-1.0, 1.0).acos();
                if theta <= self.beam_width {
                    1.0
                } else {
                    ((self.cutoff - theta) / (self.cutoff - self.beam_width).max(1e-7)).clamp(0.0, 1.0)
                }
            }
            SpotFalloff::Cosine => {
                let t = ((cos_theta - cos_cut) / (self.beam_width.cos() - cos_cut).max(1e-7)).clamp(0.0, 1.0);
                t * t
            }
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    /// Radiance L(λ) = scale · spectrum(λ) from every direction (times the map, if any).
    pub spectrum: u32,
    pub scale: f32,
    /// An equirectangular (latitude–longitude) image, RGB uplifted per texel; with a map,
    /// L(ω, λ) = scale · uplift(rgb(ω))(λ) and `spectrum` is unused.
    pub map: Option<EnvironmentMap>,
}

/// A latitude–longitude environment image in linear sRGB, row-major, top row first. The
/// direction ω = (sin θ cos φ, cos θ, sin θ sin φ), θ ∈ [0, π] from +Y, φ ∈ [0, 2π), maps to
/// u = φ/2π, v = θ/π: texel (⌊u·width⌋, ⌊v·height⌋). `glsl/lights/environment_map.glsl`
/// implements the same mapping.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvironmentMap {
    pub path: PathBuf,
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<[f32; 3]>,
}

/// Optional render settings stored in the scene file; the CLI overrides them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RenderSettings {
    pub spp: Option<u32>,
    pub max_depth: Option<u32>,
    pub seed: Option<u64>,
    pub mode: Option<RenderMode>,
    /// Manifold NEE through smooth dielectrics toward distant lights (default on).
    pub manifold_nee: Option<bool>,
}

/// The render modes (docs/render-modes.md; layout.rs MODE_*).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RenderMode {
    /// The paper's method: coherent sampling at λ₀, partially-coherent PLT solve.
    #[default]
    SampleSolve,
    /// Perfectly coherent generalized rays only (no bundle solve, λ₀ only).
    Coherent,
    /// Partially-coherent BSDFs under one global coherence bound, sampled and evaluated (PLT22).
    PcSampling,
    /// Classical BSDFs, no interference.
    RayOptics,
}

impl RenderMode {
    pub const ALL: [RenderMode; 4] = [
        RenderMode::SampleSolve,
        RenderMode::Coherent,
        RenderMode::PcSampling,
        RenderMode::RayOptics,
    ];
    pub fn name(self) -> &'static str {
        match self {
            RenderMode::SampleSolve => "sample-solve",
            RenderMode::Coherent => "coherent",
            RenderMode::PcSampling => "pc-sampling",
            RenderMode::RayOptics => "ray-optics",
        }
    }
    pub fn parse(s: &str) -> Option<RenderMode> {
        RenderMode::ALL.into_iter().find(|m| m.name() == s)
    }
    /// The layout.rs MODE_* value.
    pub fn gpu(self) -> u32 {
        match self {
            RenderMode::SampleSolve => crate::layout::MODE_SAMPLE_SOLVE,
            RenderMode::Coherent => crate::layout::MODE_COHERENT,
            RenderMode::PcSampling => crate::layout::MODE_PC_SAMPLING,
            RenderMode::RayOptics => crate::layout::MODE_RAY_OPTICS,
        }
    }
}

/// Coherence settings of the PLT solve (docs/PHYSICS.md §5.3, §11.1; scene table `[coherence]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoherenceSettings {
    /// C_src: every source's diffusivity is C_src × its solid angle (or area). Default π, the
    /// van Cittert–Zernike second-moment match of a uniform disk (coherence.py §3); the paper
    /// is literal with 1.
    pub c_src: f32,
    /// Ω_max (sr): cap on a sourced bundle's solid angle.
    pub omega_max: f32,
    /// Sourcing area of emissive geometry, m² (paper: 10 mm²).
    pub source_area_m2: f32,
    /// pc-sampling's global coherence bound: the solid angle (sr) every light is assumed to
    /// subtend, Θ_g = λ²/(C_src Ω_g). Default Ω_max, the least coherent bundle the solve sources.
    pub pc_solid_angle: f32,
}

impl Default for CoherenceSettings {
    fn default() -> Self {
        CoherenceSettings {
            c_src: std::f32::consts::PI,
            omega_max: 0.025,
            source_area_m2: 10e-6,
            pc_solid_angle: 0.025,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The file this scene was read from (relative paths inside it resolve against its folder).
    pub source: PathBuf,
    pub camera: Camera,
    pub render: RenderSettings,
    pub coherence: CoherenceSettings,
    pub spectra: Vec<SampledSpectrum>,
    pub materials: Vec<Material>,
    pub mesh: TriangleMesh,
    pub distant_lights: Vec<DistantLight>,
    pub point_lights: Vec<PointLight>,
    pub environment: Option<Environment>,
    /// Named regions of interest for convergence measurements (`glint converge`).
    pub regions: Vec<Region>,
}

/// A named rectangle of the image in normalised coordinates: x to the right, y down, the
/// whole image is [0, 0, 1, 1]. A pixel belongs to it when its centre lies inside.
#[derive(Clone, Debug, PartialEq)]
pub struct Region {
    pub name: String,
    /// [x0, y0, x1, y1] with 0 <= x0 < x1 <= 1 and 0 <= y0 < y1 <= 1.
    pub rect: [f32; 4],
}

impl Region {
    /// Row-major indices of the pixels of a `width` × `height` image whose centres lie inside.
    pub fn pixels(&self, width: u32, height: u32) -> Vec<usize> {
        let [x0, y0, x1, y1] = self.rect;
        let inside = |i: u32, n: u32, lo: f32, hi: f32| {
            let c = (i as f32 + 0.5) / n as f32;
            c >= lo && c < hi
        };
        (0..height)
            .filter(|&y| inside(y, height, y0, y1))
            .flat_map(|y| {
                (0..width)
                    .filter(move |&x| inside(x, width, x0, x1))
                    .map(move |x| (y * width + x) as usize)
            })
            .collect()
    }
}

impl Scene {
    /// Whether a medium of this IOR absorbs (κ > 1e-4 somewhere on the grid): a film on it
    /// only reflects (MATERIAL_FILM_OPAQUE).
    pub fn absorbs(&self, ior: &Ior) -> bool {
        absorbs_k(&self.spectra[ior.k as usize].0)
    }
}

/// Whether tabulated κ values absorb: κ > 1e-4 somewhere (the one threshold of the loader's
/// transparency checks and of `Scene::absorbs`).
pub fn absorbs_k(k: &[f32]) -> bool {
    k.iter().any(|&k| k > 1e-4)
}
