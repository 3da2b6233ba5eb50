//! `dielectric`: a smooth dielectric interface (docs/PHYSICS.md §6.1): delta reflection and
//! refraction with the Fresnel Mueller matrices; dispersive when n varies with λ.
//!
//! ```toml
//! [[material]]
//! name = "glass"
//! type = "dielectric"
//! ior = "bk7"             # a constant, a named glass, Cauchy, Sellmeier or a table
//! ```
//! Device side: glsl/bsdf/smooth_dielectric.glsl; manifold NEE refracts through it
//! (glsl/lights/specular_chain.glsl).

use super::parse::{KindCx, ParseMaterial};
use super::{
    pack_ior, MaterialModel, Traits, TRAIT_DELTA_ONLY, TRAIT_DISPERSIVE, TRAIT_MANIFOLD_CASTER, TRAIT_POLARIZING,
};
use crate::layout::GpuMaterial;
use crate::scene::load::{Builder, R};
use crate::scene::raw::{RawIor, S};
use crate::scene::{Ior, RenderMode, Scene};

#[derive(Clone, Debug, PartialEq)]
pub struct SmoothDielectric {
    pub ior: Ior,
}

impl MaterialModel for SmoothDielectric {
    fn pack(&self, _scene: &Scene, g: &mut GpuMaterial) {
        pack_ior(g, &self.ior);
    }
    fn describe(&self, _mode: RenderMode) -> String {
        format!(
            "smooth dielectric (Fresnel Mueller{})",
            if self.ior.dispersive { ", dispersive" } else { "" }
        )
    }
    fn summary(&self) -> &'static str {
        "smooth dielectric"
    }
    fn traits(&self, _scene: &Scene) -> Traits {
        let dispersive = if self.ior.dispersive { TRAIT_DISPERSIVE } else { 0 };
        Traits(TRAIT_POLARIZING | TRAIT_DELTA_ONLY | TRAIT_MANIFOLD_CASTER | super::TRAIT_ONE_SIDED | dispersive)
    }
}

/// The `dielectric` table's fields.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Raw {
    ior: Option<S<RawIor>>,
}

impl ParseMaterial for SmoothDielectric {
    type Raw = Raw;
    fn parse(b: &mut Builder, raw: Raw, cx: &KindCx) -> R<Self> {
        let ior = cx.need(b, &raw.ior, "ior", "a refractive index")?;
        Ok(SmoothDielectric {
            ior: b.ior(ior, &cx.field("ior"))?,
        })
    }
}
