//! `conductor`: a smooth conductor (docs/PHYSICS.md §6.2): delta reflection with the Fresnel
//! Mueller matrix of a complex IOR.
//!
//! ```toml
//! [[material]]
//! name = "gold"
//! type = "conductor"
//! ior = "au"              # a named metal, { n = .., k = .. }, or tables
//! ```
//! Device side: glsl/bsdf/smooth_conductor.glsl.

use super::parse::{KindCx, ParseMaterial};
use super::{pack_ior, MaterialModel, Traits, TRAIT_DELTA_ONLY, TRAIT_MIRROR_CASTER, TRAIT_POLARIZING};
use crate::layout::GpuMaterial;
use crate::scene::load::{Builder, R};
use crate::scene::raw::{RawIor, S};
use crate::scene::{Ior, RenderMode, Scene};

#[derive(Clone, Debug, PartialEq)]
pub struct SmoothConductor {
    pub ior: Ior,
}

impl MaterialModel for SmoothConductor {
    fn pack(&self, _scene: &Scene, g: &mut GpuMaterial) {
        pack_ior(g, &self.ior);
    }
    fn describe(&self, _mode: RenderMode) -> String {
        "smooth conductor (Fresnel Mueller)".into()
    }
    fn summary(&self) -> &'static str {
        "smooth conductor"
    }
    fn traits(&self, _scene: &Scene) -> Traits {
        Traits(TRAIT_POLARIZING | TRAIT_DELTA_ONLY | TRAIT_MIRROR_CASTER)
    }
}

/// The `conductor` table's fields.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Raw {
    ior: Option<S<RawIor>>,
}

impl ParseMaterial for SmoothConductor {
    type Raw = Raw;
    fn parse(b: &mut Builder, raw: Raw, cx: &KindCx) -> R<Self> {
        let ior = cx.need(b, &raw.ior, "ior", "a refractive index")?;
        Ok(SmoothConductor {
            ior: b.ior(ior, &cx.field("ior"))?,
        })
    }
}
