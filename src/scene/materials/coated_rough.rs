//! `coated_rough`: a thin film or stack over a Harvey–Shack rough conductor (docs/PHYSICS.md
//! §6.5 coated rough base, §6.4): the film's transfer matrix on the specular part, the base's
//! scatter lobe seen through the film.
//!
//! ```toml
//! [[material]]
//! name = "tarnished"
//! type = "coated_rough"       # a film (layers as above) over a Harvey–Shack rough conductor
//! ior = "cu"                  # the base's IOR (k = 0: an opaque dielectric, its refracted light
//!                             # absorbed); sigma_h and psd as for rough_conductor
//! layers = [{ thickness = 80.0, ior = "cu2o" }]
//! sigma_h = 0.03
//! psd = { type = "abc", b = 5.0, c = 3.0 }
//! ```
//! Device side: glsl/bsdf/coated_rough.glsl (a bare base takes the rough conductor's branches).

use super::film::{
    pack_film, thickness_variation, variation_flags, Film, FilmLayer, RawFilm, ThicknessNoise, ThicknessTexture,
};
use super::parse::{KindCx, ParseMaterial};
use super::surface::{describe_rough, RawSurface, RoughSurface};
use super::{pack_ior, MaterialModel, Traits, TRAIT_COHERENCE_SENSITIVE, TRAIT_POLARIZING};
use crate::layout::{self, GpuMaterial};
use crate::scene::load::{Builder, R};
use crate::scene::raw::{RawIor, RawLayer, RawPsd, RawThicknessNoise, RawThicknessTexture, S};
use crate::scene::{Ior, RenderMode, Scene};

#[derive(Clone, Debug, PartialEq)]
pub struct CoatedRough {
    pub layers: Vec<FilmLayer>,
    pub ior: Ior,
    pub surface: RoughSurface,
    pub thickness_noise: Option<ThicknessNoise>,
    pub thickness_texture: Option<ThicknessTexture>,
}

impl MaterialModel for CoatedRough {
    fn borrowed_kernel_kinds(&self) -> u32 {
        // A bare coat takes the rough conductor's branches (glsl/bsdf/bsdf.glsl `coated_or_bare`).
        1 << layout::MATERIAL_ROUGH_CONDUCTOR
    }
    fn pack(&self, _scene: &Scene, g: &mut GpuMaterial) {
        g.flags |= variation_flags(self.thickness_noise.as_ref(), self.thickness_texture.as_ref());
        pack_ior(g, &self.ior);
        self.surface.pack(g);
    }
    fn tables(&self, scene: &Scene) -> Vec<f32> {
        // Harvey–Shack tables with the "interior" index of the medium just above the base
        // (block 1: τ at k = n_f k_v, glsl/bsdf/coated_rough.glsl), then the film.
        let above = crate::bsdf_tables::thin_film::medium_above_base(&self.layers);
        let n_f = above.map(|l| scene.spectra[l.ior.n as usize].clone());
        let mut t = crate::bsdf_tables::harvey_shack::harvey_shack_tables(
            &self.surface,
            |nm| n_f.as_ref().map_or(1.0, |n| crate::spectral::eval(n, nm)),
            true,
        );
        let none = f32::from_bits(crate::bsdf_tables::thin_film::NO_SPECTRUM);
        match above {
            Some(l) => t.extend([f32::from_bits(l.ior.n), f32::from_bits(l.ior.k)]),
            None => t.extend([none, none]),
        }
        t.extend(pack_film(
            &self.layers,
            &self.ior,
            self.thickness_noise.as_ref(),
            self.thickness_texture.as_ref(),
            None,
        ));
        t
    }
    fn describe(&self, mode: RenderMode) -> String {
        let noise = thickness_variation(self.thickness_noise.is_some(), self.thickness_texture.is_some());
        let n = self.layers.len();
        match mode {
            RenderMode::RayOptics => format!(
                "film of {n} layers (incoherent, delta top reflection) over a Beckmann microfacet conductor seen \
                 through the film{noise}"
            ),
            _ => format!(
                "film of {n} layers over a rough conductor: transfer-matrix specular (Debye–Waller base amplitude), \
                 {} seen through the film{noise}",
                describe_rough("conductor", mode)
            ),
        }
    }
    fn summary(&self) -> &'static str {
        "film over a rough conductor (coated rough)"
    }
    fn traits(&self, _scene: &Scene) -> Traits {
        Traits(TRAIT_POLARIZING | TRAIT_COHERENCE_SENSITIVE)
    }
}

/// The `coated_rough` table's fields.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Raw {
    layers: Option<S<Vec<S<RawLayer>>>>,
    ior: Option<S<RawIor>>,
    sigma_h: Option<S<f64>>,
    psd: Option<S<RawPsd>>,
    thickness_noise: Option<S<RawThicknessNoise>>,
    thickness_texture: Option<S<RawThicknessTexture>>,
}

impl ParseMaterial for CoatedRough {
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
        let ior = cx.need(b, &raw.ior, "ior", "the rough base's refractive index")?;
        let ior = b.ior(ior, &cx.field("ior"))?;
        let surface = b.rough_surface(
            RawSurface {
                sigma_h: &raw.sigma_h,
                psd: &raw.psd,
            },
            cx,
        )?;
        Ok(CoatedRough {
            layers,
            ior,
            surface,
            thickness_noise,
            thickness_texture,
        })
    }
}
