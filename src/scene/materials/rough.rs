//! `rough_conductor` and `rough_dielectric`: a Harvey–Shack rough interface
//! (docs/PHYSICS.md §6.4): a conductor reflects only, a dielectric reflects and transmits;
//! Beckmann microfacets in ray-optics.
//!
//! ```toml
//! [[material]]
//! name = "brushed"
//! type = "rough_conductor"    # or "rough_dielectric": Harvey–Shack (§6.4)
//! ior = "al"
//! sigma_h = 0.05              # rms height, µm, > 0
//! psd = { type = "abc", b = 5.0, c = 3.0 }    # B in µm (> 0), C > 1 (optional, default 3)
//! # psd = { type = "gaussian", correlation_length = 2.0 }    # ℓ in µm, > 0
//! ```
//! Device side: glsl/bsdf/harvey_shack.glsl, glsl/bsdf/microfacet.glsl.

use super::parse::{KindCx, ParseMaterial};
use super::surface::{describe_rough, RawSurface, RoughSurface};
use super::{pack_ior, MaterialModel, Traits, TRAIT_COHERENCE_SENSITIVE, TRAIT_MIRROR_CASTER, TRAIT_POLARIZING};
use crate::layout::GpuMaterial;
use crate::scene::load::{Builder, R};
use crate::scene::raw::{RawIor, RawPsd, S};
use crate::scene::{Ior, RenderMode, Scene};

/// A Harvey–Shack rough interface; `TRANSMITS`: a dielectric (reflection and transmission),
/// else a conductor (reflection only).
#[derive(Clone, Debug, PartialEq)]
pub struct Rough<const TRANSMITS: bool> {
    pub ior: Ior,
    pub surface: RoughSurface,
}

/// `rough_conductor`.
pub type RoughConductor = Rough<false>;
/// `rough_dielectric`.
pub type RoughDielectric = Rough<true>;

impl<const TRANSMITS: bool> MaterialModel for Rough<TRANSMITS> {
    fn pack(&self, _scene: &Scene, g: &mut GpuMaterial) {
        pack_ior(g, &self.ior);
        self.surface.pack(g);
    }
    fn tables(&self, scene: &Scene) -> Vec<f32> {
        let n = &scene.spectra[self.ior.n as usize];
        crate::bsdf_tables::harvey_shack::harvey_shack_tables(
            &self.surface,
            |nm| crate::spectral::eval(n, nm),
            TRANSMITS,
        )
    }
    fn describe(&self, mode: RenderMode) -> String {
        describe_rough(if TRANSMITS { "dielectric" } else { "conductor" }, mode)
    }
    fn summary(&self) -> &'static str {
        if TRANSMITS {
            "rough dielectric (Harvey–Shack)"
        } else {
            "rough conductor (Harvey–Shack)"
        }
    }
    fn traits(&self, _scene: &Scene) -> Traits {
        // The conductor's specular part is a mirror; the dielectric's would need its
        // transmission in the chain too.
        let side = if TRANSMITS {
            super::TRAIT_ONE_SIDED
        } else {
            TRAIT_MIRROR_CASTER
        };
        Traits(TRAIT_POLARIZING | TRAIT_COHERENCE_SENSITIVE | side)
    }
}

/// The `rough_conductor` / `rough_dielectric` table's fields.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Raw {
    ior: Option<S<RawIor>>,
    sigma_h: Option<S<f64>>,
    psd: Option<S<RawPsd>>,
}

impl<const TRANSMITS: bool> ParseMaterial for Rough<TRANSMITS> {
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
        Ok(Rough { ior, surface })
    }
}
