//! The loaded scene, flattened for the renderer: one triangle soup with a material per
//! triangle, spectra sampled on the renderer's wavelength grid, lights and camera.
//! This is the contract between `scene::load` (which builds it from a TOML file) and
//! `render` (which uploads it). Units: metres, radians, nanometres.

use glam::Vec3;
use std::path::PathBuf;

/// Number of samples of every spectrum: 380..=780 nm at 1 nm (PHYSICS.md §2.1 range).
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
    ThinLens {
        aperture_radius: f32,
        focus_distance: f32,
    },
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

#[derive(Clone, Debug, PartialEq)]
pub enum MaterialKind {
    /// Lambertian reflector; `albedo` indexes `Scene::spectra`.
    Lambertian { albedo: u32 },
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

#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    /// Constant radiance L(λ) = scale · spectrum(λ) from every direction.
    pub spectrum: u32,
    pub scale: f32,
}

/// Optional render settings stored in the scene file; the CLI overrides them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RenderSettings {
    pub spp: Option<u32>,
    pub max_depth: Option<u32>,
    pub seed: Option<u64>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The file this scene was read from (relative paths inside it resolve against its folder).
    pub source: PathBuf,
    pub camera: Camera,
    pub render: RenderSettings,
    pub spectra: Vec<SampledSpectrum>,
    pub materials: Vec<Material>,
    pub mesh: TriangleMesh,
    pub distant_lights: Vec<DistantLight>,
    pub environment: Option<Environment>,
}
