//! `lambertian`: a Lambertian depolarizer (docs/PHYSICS.md §6.3).
//!
//! ```toml
//! [[material]]
//! name = "white"
//! type = "lambertian"
//! albedo = 0.8            # reflectance spectrum in [0, 1]: a constant, RGB, a table, ...
//! albedo_texture = { path = "floor.png", srgb = true }
//!                         # optional: the albedo × the texture's RGB (uplifted, clamped to
//!                         #   [0, 1]) at the mesh's texture coordinates (model::UvTexture);
//!                         #   PNG sRGB-decoded unless srgb = false, or EXR (linear)
//! ```
//! Device side: glsl/bsdf/lambertian.glsl.

use super::parse::{KindCx, ParseMaterial};
use super::{MaterialModel, Traits};
use crate::layout::{self, GpuMaterial};
use crate::scene::load::{Builder, SpectrumUse, R};
use crate::scene::raw::{RawSpectrum, RawUvTexture, S};
use crate::scene::{RenderMode, Scene, UvTexture};

#[derive(Clone, Debug, PartialEq)]
pub struct Lambertian {
    /// Index into `Scene::spectra`.
    pub albedo: u32,
    /// Multiplies the albedo at the hit's texture coordinates.
    pub texture: Option<UvTexture>,
}

impl MaterialModel for Lambertian {
    fn pack(&self, _scene: &Scene, g: &mut GpuMaterial) {
        g.albedo_spectrum = self.albedo;
        if self.texture.is_some() {
            g.flags |= layout::MATERIAL_ALBEDO_TEXTURE;
        }
    }
    fn tables(&self, _scene: &Scene) -> Vec<f32> {
        self.texture.as_ref().map_or(Vec::new(), UvTexture::block)
    }
    fn describe(&self, _mode: RenderMode) -> String {
        match &self.texture {
            Some(t) => format!("Lambertian depolarizer, albedo × texture {}", t.path.display()),
            None => "Lambertian depolarizer".into(),
        }
    }
    fn summary(&self) -> &'static str {
        "lambertian"
    }
    fn traits(&self, _scene: &Scene) -> Traits {
        Traits(layout::LAMBERTIAN_TRAITS)
    }
}

/// The `lambertian` table's fields.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Raw {
    albedo: Option<S<RawSpectrum>>,
    albedo_texture: Option<S<RawUvTexture>>,
}

impl ParseMaterial for Lambertian {
    type Raw = Raw;
    fn parse(b: &mut Builder, raw: Raw, cx: &KindCx) -> R<Self> {
        let albedo = cx.need(b, &raw.albedo, "albedo", "a reflectance spectrum in [0, 1]")?;
        let albedo = b.spectrum(albedo, &cx.field("albedo"), SpectrumUse::Reflectance)?;
        let texture = match &raw.albedo_texture {
            Some(t) => Some(b.uv_texture(t, &cx.field("albedo_texture"))?),
            None => None,
        };
        Ok(Lambertian { albedo, texture })
    }
}
