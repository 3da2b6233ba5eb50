//! `thin_film`: a thin film or multilayer stack over a substrate (docs/PHYSICS.md §6.5): delta
//! reflection, and delta transmission when the substrate is transparent or absent (a
//! free-standing film, whose substrate is the outside, η = 1).
//!
//! ```toml
//! [[material]]
//! name = "soap"
//! type = "thin_film"          # thin film / multilayer stack (§6.5): delta reflection, and
//!                             # delta transmission unless the substrate absorbs
//! layers = [{ thickness = 300.0, ior = 1.33 }]   # 1..64 layers, nm (>= 0), the first faces
//!                             # the outside; each ior as above
//! substrate = "bk7"           # optional IOR; omitted: a free-standing film (soap bubble) with
//!                             # the outside on both sides
//! thickness_noise = { amplitude = 0.3, scale_mm = 5.0, octaves = 4 }
//!                             # optional (thin_film, coated_rough): every layer thickness ×
//!                             # max(0, 1 + amplitude · fbm(p / scale)) at the world-space hit
//!                             # point p; amplitude >= 0, scale_mm > 0, octaves 1..=8 (default 4)
//! thickness_texture = { path = "textures/soap_film.png", origin = [x, y, z], u = [..], v = [..], min = 0.3, max = 1.7 }
//!                             # optional (thin_film, coated_rough): every layer thickness ×
//!                             # (min + (max − min) × texel value) on a planar projection, see
//!                             # load/texture.rs; times the noise's factor when both are given
//! coverage = { factor = 0.5, path = "mask.png", channel = "r" }
//!                             # optional: the film covers a fraction F = factor (in [0, 1]) ×
//!                             # the texture's channel on texture coordinates (path or embedded,
//!                             # optional; read as data unless srgb = true): the lobe is
//!                             # F M_film + (1 − F) M_bare substrate (glTF's iridescence factor)
//! ```
//! Device side: glsl/bsdf/thin_film*.glsl.

use super::film::{
    pack_film, thickness_variation, variation_flags, Film, FilmCoverage, FilmLayer, RawFilm, ThicknessNoise,
    ThicknessTexture,
};
use super::parse::{KindCx, ParseMaterial};
use super::{pack_ior, MaterialModel, Traits, TRAIT_DELTA_ONLY, TRAIT_DISPERSIVE, TRAIT_NEEDS_D, TRAIT_POLARIZING};
use crate::layout::{self, GpuMaterial};
use crate::scene::load::{Builder, R};
use crate::scene::raw::{RawCoverage, RawIor, RawLayer, RawThicknessNoise, RawThicknessTexture, S};
use crate::scene::{Ior, RenderMode, Scene};

#[derive(Clone, Debug, PartialEq)]
pub struct ThinFilm {
    pub layers: Vec<FilmLayer>,
    pub substrate: Ior,
    pub free_standing: bool,
    pub thickness_noise: Option<ThicknessNoise>,
    pub thickness_texture: Option<ThicknessTexture>,
    pub coverage: Option<FilmCoverage>,
}

impl MaterialModel for ThinFilm {
    fn pack(&self, scene: &Scene, g: &mut GpuMaterial) {
        g.flags |= variation_flags(self.thickness_noise.as_ref(), self.thickness_texture.as_ref());
        if self.coverage.is_some() {
            g.flags |= layout::MATERIAL_FILM_COVERAGE;
        }
        if self.free_standing {
            g.flags |= layout::MATERIAL_FILM_FREE_STANDING;
        } else if scene.absorbs(&self.substrate) {
            g.flags |= layout::MATERIAL_FILM_OPAQUE;
        }
        pack_ior(g, &self.substrate);
    }
    fn tables(&self, _scene: &Scene) -> Vec<f32> {
        pack_film(
            &self.layers,
            &self.substrate,
            self.thickness_noise.as_ref(),
            self.thickness_texture.as_ref(),
            self.coverage.as_ref(),
        )
    }
    fn describe(&self, mode: RenderMode) -> String {
        let mut noise =
            thickness_variation(self.thickness_noise.is_some(), self.thickness_texture.is_some()).to_string();
        if let Some(c) = &self.coverage {
            let tex = if c.texture.is_some() { " × a texture" } else { "" };
            noise += &format!(
                ", covering {}{tex} of the surface (the bare substrate elsewhere)",
                c.factor
            );
        }
        let what = if self.free_standing {
            "free-standing film"
        } else {
            "film stack on a substrate"
        };
        let n = self.layers.len();
        match mode {
            RenderMode::RayOptics => format!("{what} of {n} layers, incoherent (intensities add){noise}"),
            RenderMode::SampleSolve if n == 1 => format!(
                "{what} of 1 layer, coherent transfer matrix in the sample stage, partially-coherent single film \
                 in the solve (internal orders, μ₁ from the bundle's D){noise}"
            ),
            RenderMode::PcSampling if n == 1 => format!(
                "{what} of 1 layer, partially-coherent single film under the global coherence bound in the \
                 solve{noise}"
            ),
            _ => format!("{what} of {n} layers, coherent transfer matrix (Airy recursion, Mueller){noise}"),
        }
    }
    fn summary(&self) -> &'static str {
        "thin film"
    }
    fn traits(&self, scene: &Scene) -> Traits {
        let mut t = TRAIT_POLARIZING | TRAIT_DELTA_ONLY;
        // A single film's delta lobes take the partially-coherent form; stacks stay coherent.
        if self.layers.len() == 1 {
            t |= TRAIT_NEEDS_D;
        }
        if self.substrate.dispersive && !self.free_standing && !scene.absorbs(&self.substrate) {
            t |= TRAIT_DISPERSIVE;
        }
        // Free-standing: air on both sides; on a substrate that transmits: an interface.
        if self.free_standing {
            t |= super::TRAIT_THIN_SHEET | super::TRAIT_ONE_SIDED;
        } else if !scene.absorbs(&self.substrate) {
            t |= super::TRAIT_ONE_SIDED;
        }
        Traits(t)
    }
}

/// The `thin_film` table's fields.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Raw {
    layers: Option<S<Vec<S<RawLayer>>>>,
    substrate: Option<S<RawIor>>,
    thickness_noise: Option<S<RawThicknessNoise>>,
    thickness_texture: Option<S<RawThicknessTexture>>,
    coverage: Option<S<RawCoverage>>,
}

impl ParseMaterial for ThinFilm {
    type Raw = Raw;
    fn parse(b: &mut Builder, raw: Raw, cx: &KindCx) -> R<Self> {
        let Film {
            layers,
            thickness_noise,
            thickness_texture,
        } = b.film(
            RawFilm {
                layers: &raw.layers,
                thickness_noise: &raw.thickness_noise,
                thickness_texture: &raw.thickness_texture,
            },
            cx,
        )?;
        let (substrate, free_standing) = match &raw.substrate {
            Some(v) => (b.ior(v, &cx.field("substrate"))?, false),
            // The outside (η = 1) is a free-standing film's substrate.
            None => {
                let one = b.add_spectrum(crate::spectral::constant(1.0));
                let zero = b.add_spectrum(crate::spectral::constant(0.0));
                (
                    Ior {
                        n: one,
                        k: zero,
                        dispersive: false,
                    },
                    true,
                )
            }
        };
        let coverage = match &raw.coverage {
            Some(c) => Some(b.film_coverage(c, &cx.field("coverage"))?),
            None => None,
        };
        Ok(ThinFilm {
            layers,
            substrate,
            free_standing,
            thickness_noise,
            thickness_texture,
            coverage,
        })
    }
}
