//! The material kinds: one module per kind owns its model, its GPU packing (record words and
//! tables), its description for `glint info` and its traits. Its device side is
//! `glsl/materials/<kind>.glsl` (its entry points, named as this module) over its physics in
//! `glsl/bsdf/`. The kinds are registered once, in `material_kinds!` below
//! (docs/ARCHITECTURE.md "How to add a material").

pub mod birefringent;
pub mod coated_rough;
pub mod conductor;
pub mod dielectric;
pub mod film;
pub mod grating;
pub mod lambertian;
pub(crate) mod parse;
pub mod plastic;
pub mod polarizer;
pub mod rough;
pub mod surface;
pub mod thin_film;

pub use birefringent::{Birefringent, BirefringentSlab, DeltaN, DeltaNTexture, OpticAxis};
pub use coated_rough::CoatedRough;
pub use conductor::SmoothConductor;
pub use dielectric::SmoothDielectric;
pub use film::{FilmCoverage, FilmLayer, ThicknessMap, ThicknessNoise, ThicknessTexture, UvChannel};
pub use grating::{CrossedAxis, Grating, GratingDirection, GratingProfile, GratingSpec};
pub use lambertian::Lambertian;
pub use plastic::Plastic;
pub use polarizer::Polarizer;
pub use rough::{Rough, RoughConductor, RoughDielectric};
pub use surface::{Psd, RoughSurface};
pub use thin_film::ThinFilm;

use crate::layout::{self, GpuMaterial};
use crate::scene::load::{Builder, R};
use crate::scene::{Ior, PlanarTexture, RenderMode, Scene};

/// What the renderer must know about a material without naming its kind (bits `TRAIT_*`,
/// defined in src/layout.rs for Rust and GLSL).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Traits(pub u32);

pub use crate::layout::{
    TRAIT_COHERENCE_SENSITIVE, TRAIT_CROSSED, TRAIT_DELTA_ONLY, TRAIT_DEPOLARIZING, TRAIT_DIFFRACTIVE,
    TRAIT_DISPERSIVE, TRAIT_MANIFOLD_CASTER, TRAIT_MIRROR_CASTER, TRAIT_NEEDS_D, TRAIT_ONE_SIDED, TRAIT_POLARIZING,
    TRAIT_RETARDER, TRAIT_THIN_SHEET,
};

/// Each trait's name (`glint info`).
pub const TRAIT_NAMES: [(u32, &str); 13] = [
    (TRAIT_POLARIZING, "polarizing"),
    (TRAIT_RETARDER, "retarder"),
    (TRAIT_COHERENCE_SENSITIVE, "coherence-sensitive"),
    (TRAIT_NEEDS_D, "needs D"),
    (TRAIT_DISPERSIVE, "dispersive"),
    (TRAIT_DIFFRACTIVE, "diffractive"),
    (TRAIT_DELTA_ONLY, "delta-only"),
    (TRAIT_MANIFOLD_CASTER, "manifold caster"),
    (TRAIT_CROSSED, "crossed"),
    (TRAIT_MIRROR_CASTER, "mirror caster"),
    (TRAIT_ONE_SIDED, "one-sided"),
    (TRAIT_THIN_SHEET, "thin sheet"),
    (TRAIT_DEPOLARIZING, "depolarizing"),
];

/// The names of the traits in `bits`.
pub fn trait_names(bits: u32) -> Vec<&'static str> {
    TRAIT_NAMES
        .iter()
        .filter(|(b, _)| bits & b != 0)
        .map(|(_, n)| *n)
        .collect()
}

impl Traits {
    pub fn has(self, bit: u32) -> bool {
        self.0 & bit != 0
    }
    /// The coherence-sensitive lobe in `mode` (never in ray-optics, whose BSDFs are classical).
    pub fn coherence_sensitive(self, mode: RenderMode) -> bool {
        mode != RenderMode::RayOptics && self.has(TRAIT_COHERENCE_SENSITIVE)
    }
    /// Needs the bundle's D in `mode` without being coherence-sensitive.
    pub fn needs_bundle_d(self, mode: RenderMode) -> bool {
        mode != RenderMode::RayOptics && self.has(TRAIT_NEEDS_D)
    }
    /// A λ-dependent lobe shape in `mode` (hero-wavelength MIS over four wavelengths).
    pub fn lambda_lobe(self, mode: RenderMode) -> bool {
        self.coherence_sensitive(mode)
    }
    /// A delta reflection in `mode` that manifold NEE reflects lamps in: a Harvey–Shack surface's
    /// specular part exists outside ray-optics only (ray-optics replaces the lobe by classical
    /// microfacets); a grating's delta orders in sample-solve and coherent only (pc-sampling widens
    /// them into lobes that NEE reaches; ray-optics has no orders).
    pub fn mirror_caster(self, mode: RenderMode) -> bool {
        let delta_in_mode = if self.has(TRAIT_DIFFRACTIVE) {
            matches!(mode, RenderMode::SampleSolve | RenderMode::Coherent)
        } else {
            !(mode == RenderMode::RayOptics && self.has(TRAIT_COHERENCE_SENSITIVE))
        };
        self.has(TRAIT_MIRROR_CASTER) && delta_in_mode
    }
    /// An interface that manifold NEE's refraction chains pass in `mode`: a smooth dielectric in
    /// every mode, a transmission grating's delta orders except in pc-sampling (which widens them
    /// into lobes; ray-optics: its smooth interface).
    pub fn refraction_caster(self, mode: RenderMode) -> bool {
        self.has(TRAIT_MANIFOLD_CASTER) && !(self.has(TRAIT_DIFFRACTIVE) && mode == RenderMode::PcSampling)
    }
    /// Dispersive deltas in `mode` (λ₀ only through them).
    pub fn dispersive(self, mode: RenderMode) -> bool {
        self.has(TRAIT_DISPERSIVE) || (mode != RenderMode::RayOptics && self.has(TRAIT_DIFFRACTIVE))
    }
}

/// One material kind's host side.
pub trait MaterialModel {
    /// Fills the kind's words of the GPU record: IOR, flags, surface (not the table offset,
    /// nor emission).
    fn pack(&self, scene: &Scene, g: &mut GpuMaterial);
    /// Its per-material table, stored at `GpuMaterial::table_offset` in the spectra buffer
    /// (empty: none).
    fn tables(&self, _scene: &Scene) -> Vec<f32> {
        Vec::new()
    }
    /// The model it uses in `mode`, one line (`glint info`).
    fn describe(&self, mode: RenderMode) -> String;
    /// A short name (`glint profile`'s scene summary).
    fn summary(&self) -> &'static str;
    fn traits(&self, scene: &Scene) -> Traits;
    /// Other GPU kinds whose kernel code this one runs (bits `1 << MATERIAL_*`; the kernels'
    /// specialization keeps them).
    fn borrowed_kernel_kinds(&self) -> u32 {
        0
    }
}

/// Registers every kind: the `MaterialKind` enum (one variant per module's model, with its
/// TOML `type` and GPU kind) and its dispatch to the module.
macro_rules! material_kinds {
    ($($variant:ident($model:ty) = $name:literal, $gpu:expr;)*) => {
        /// A material's model: one variant per kind, each defined in its module.
        #[derive(Clone, Debug, PartialEq)]
        pub enum MaterialKind {
            $($variant($model)),*
        }

        impl MaterialKind {
            /// The kind's host side.
            pub fn model(&self) -> &dyn MaterialModel {
                match self {
                    $(MaterialKind::$variant(m) => m),*
                }
            }
            /// Its TOML `type`.
            pub fn type_name(&self) -> &'static str {
                match self {
                    $(MaterialKind::$variant(_) => $name),*
                }
            }
            /// Its GPU kind (`layout::MATERIAL_*`).
            pub fn gpu_kind(&self) -> u32 {
                match self {
                    $(MaterialKind::$variant(_) => $gpu),*
                }
            }
        }

        /// Every kind's GPU kind and TOML `type`, in registration order.
        pub const MATERIAL_KINDS: &[(u32, &str)] = &[$(($gpu, $name)),*];

        /// Every kind's TOML `type`, in registration order.
        pub const MATERIAL_TYPE_NAMES: &[&str] = &[$($name),*];

        /// Reads material `cx` as its kind.
        pub(crate) fn parse_kind(b: &mut Builder, cx: &parse::KindCx) -> R<MaterialKind> {
            match cx.type_name {
                $($name => parse::parse_as::<$model>(b, cx).map(MaterialKind::$variant),)*
                other => b.err(cx.type_span.clone(), &cx.field("type"), format!("unknown material type `{other}`")),
            }
        }
    };
}

material_kinds! {
    Lambertian(Lambertian) = "lambertian", layout::MATERIAL_LAMBERTIAN;
    SmoothDielectric(SmoothDielectric) = "dielectric", layout::MATERIAL_SMOOTH_DIELECTRIC;
    SmoothConductor(SmoothConductor) = "conductor", layout::MATERIAL_SMOOTH_CONDUCTOR;
    RoughConductor(RoughConductor) = "rough_conductor", layout::MATERIAL_ROUGH_CONDUCTOR;
    RoughDielectric(RoughDielectric) = "rough_dielectric", layout::MATERIAL_ROUGH_DIELECTRIC;
    ThinFilm(ThinFilm) = "thin_film", layout::MATERIAL_THIN_FILM;
    CoatedRough(CoatedRough) = "coated_rough", layout::MATERIAL_COATED_ROUGH;
    Grating(Grating) = "grating", layout::MATERIAL_GRATING;
    Birefringent(Birefringent) = "birefringent", layout::MATERIAL_BIREFRINGENT;
    Plastic(Plastic) = "plastic", layout::MATERIAL_PLASTIC;
    Polarizer(Polarizer) = "polarizer", layout::MATERIAL_POLARIZER;
}

impl MaterialKind {
    /// The GPU kinds whose kernel code this material runs (bits `1 << MATERIAL_*`).
    pub fn kernel_kinds(&self) -> u32 {
        1 << self.gpu_kind() | self.model().borrowed_kernel_kinds()
    }
}

/// Sets the record's IOR spectra and the dispersive flag.
pub(crate) fn pack_ior(g: &mut GpuMaterial, ior: &Ior) {
    g.ior_n_spectrum = ior.n;
    g.ior_k_spectrum = ior.k;
    if ior.dispersive {
        g.flags |= layout::MATERIAL_DISPERSIVE;
    }
}

/// A planar texture block (layout.rs PLANAR_TEX_*, glsl/bsdf/planar_texture.glsl).
pub fn planar_texture_block(tex: &PlanarTexture) -> Vec<f32> {
    let mut t = vec![0.0f32; layout::PLANAR_TEX_TEXELS as usize];
    t[layout::PLANAR_TEX_WIDTH as usize] = tex.width as f32;
    t[layout::PLANAR_TEX_HEIGHT as usize] = tex.height as f32;
    for (off, v) in [
        (layout::PLANAR_TEX_ORIGIN, tex.origin),
        (layout::PLANAR_TEX_U, tex.u / tex.u.length_squared()),
        (layout::PLANAR_TEX_V, tex.v / tex.v.length_squared()),
    ] {
        t[off as usize..off as usize + 3].copy_from_slice(&v.to_array());
    }
    t.extend_from_slice(&tex.texels);
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One registered kind per GPU kind, and every GPU kind registered.
    #[test]
    fn registry_covers_every_gpu_kind_once() {
        let mut kinds: Vec<u32> = MATERIAL_KINDS.iter().map(|(k, _)| *k).collect();
        kinds.sort_unstable();
        kinds.dedup();
        assert_eq!(kinds.len(), MATERIAL_KINDS.len());
        assert_eq!(kinds, (0..MATERIAL_KINDS.len() as u32).collect::<Vec<_>>());
    }
}
