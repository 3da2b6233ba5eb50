//! `lambertian`: a Lambertian depolarizer (docs/PHYSICS.md §6.3).
//!
//! ```toml
//! [[material]]
//! name = "white"
//! type = "lambertian"
//! albedo = 0.8            # reflectance spectrum in [0, 1]: a constant, RGB, a table, ...
//! ```
//! Device side: glsl/bsdf/lambertian.glsl.

use super::parse::{KindCx, ParseMaterial};
use super::{MaterialModel, Traits};
use crate::layout::GpuMaterial;
use crate::scene::load::{Builder, SpectrumUse, R};
use crate::scene::raw::{RawSpectrum, S};
use crate::scene::{RenderMode, Scene};

#[derive(Clone, Debug, PartialEq)]
pub struct Lambertian {
    /// Index into `Scene::spectra`.
    pub albedo: u32,
}

impl MaterialModel for Lambertian {
    fn pack(&self, _scene: &Scene, g: &mut GpuMaterial) {
        g.albedo_spectrum = self.albedo;
    }
    fn describe(&self, _mode: RenderMode) -> String {
        "Lambertian depolarizer".into()
    }
    fn summary(&self) -> &'static str {
        "lambertian"
    }
    fn traits(&self, _scene: &Scene) -> Traits {
        Traits(0)
    }
}

/// The `lambertian` table's fields.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Raw {
    albedo: Option<S<RawSpectrum>>,
}

impl ParseMaterial for Lambertian {
    type Raw = Raw;
    fn parse(b: &mut Builder, raw: Raw, cx: &KindCx) -> R<Self> {
        let albedo = cx.need(b, &raw.albedo, "albedo", "a reflectance spectrum in [0, 1]")?;
        let albedo = b.spectrum(albedo, &cx.field("albedo"), SpectrumUse::Reflectance)?;
        Ok(Lambertian { albedo })
    }
}
