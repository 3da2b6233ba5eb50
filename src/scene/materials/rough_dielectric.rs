//! `rough_dielectric`: a Harvey–Shack rough dielectric (docs/PHYSICS.md §6.4, reflection and
//! transmission; Beckmann microfacets in ray-optics).
//!
//! ```toml
//! [[material]]
//! name = "frosted"
//! type = "rough_dielectric"
//! ior = 1.5
//! sigma_h = 0.3                                    # rms height, µm
//! psd = { type = "gaussian", correlation_length = 4.0 }
//! ```
//! Device side: glsl/bsdf/harvey_shack.glsl, glsl/bsdf/microfacet.glsl.

use super::parse::{KindCx, ParseMaterial};
use super::surface::{describe_rough, RawSurface, RoughSurface};
use super::{pack_ior, MaterialModel, Traits, TRAIT_COHERENCE_SENSITIVE, TRAIT_POLARIZING};
use crate::layout::GpuMaterial;
use crate::scene::load::{Builder, R};
use crate::scene::raw::{RawIor, RawPsd, S};
use crate::scene::{Ior, RenderMode, Scene};

#[derive(Clone, Debug, PartialEq)]
pub struct RoughDielectric {
    pub ior: Ior,
    pub surface: RoughSurface,
}

impl MaterialModel for RoughDielectric {
    fn pack(&self, _scene: &Scene, g: &mut GpuMaterial) {
        pack_ior(g, &self.ior);
        self.surface.pack(g);
    }
    fn tables(&self, scene: &Scene) -> Vec<f32> {
        let n = &scene.spectra[self.ior.n as usize];
        crate::bsdf_tables::harvey_shack::harvey_shack_tables(&self.surface, |nm| crate::spectral::eval(n, nm), true)
    }
    fn describe(&self, mode: RenderMode) -> String {
        describe_rough("dielectric", mode)
    }
    fn summary(&self) -> &'static str {
        "rough dielectric (Harvey–Shack)"
    }
    fn traits(&self, _scene: &Scene) -> Traits {
        Traits(TRAIT_POLARIZING | TRAIT_COHERENCE_SENSITIVE)
    }
}

/// The `rough_dielectric` table's fields.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Raw {
    ior: Option<S<RawIor>>,
    sigma_h: Option<S<f64>>,
    psd: Option<S<RawPsd>>,
}

impl ParseMaterial for RoughDielectric {
    type Raw = Raw;
    fn parse(b: &mut Builder, raw: Raw, cx: &KindCx) -> R<Self> {
        let ior = cx.need(b, &raw.ior, "ior", "a refractive index")?;
        let ior = b.ior(ior, &cx.field("ior"))?;
        let surface = b.rough_surface(
            RawSurface {
                sigma_h: &raw.sigma_h,
                psd: &raw.psd,
            },
            cx,
        )?;
        Ok(RoughDielectric { ior, surface })
    }
}
