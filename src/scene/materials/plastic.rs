//! `plastic`: a Lambertian base under a smooth dielectric coat (docs/PHYSICS.md §6.9): the coat's
//! mirror reflection (Fresnel Mueller) and the base's diffuse light refracted in and out,
//! summed over its internal reflections. Mitsuba's `plastic` and glTF's dielectric base.
//!
//! ```toml
//! [[material]]
//! name = "red plastic"
//! type = "plastic"
//! albedo = { rgb = [0.7, 0.1, 0.1] }   # the base's reflectance spectrum in [0, 1]
//! ior = 1.5                  # the coat's index, a number in [1, 3] (optional, default 1.5)
//! albedo_texture = { path = "label.png" }   # optional: the base's albedo × the texture, as
//!                            #   for `lambertian`
//! ```
//! Device side: glsl/bsdf/plastic.glsl.

use super::parse::{KindCx, ParseMaterial};
use super::{MaterialModel, Traits, TRAIT_MIRROR_CASTER, TRAIT_POLARIZING};
use crate::bsdf_tables::harvey_shack::fresnel_reflectance;
use crate::layout::{self, GpuMaterial};
use crate::scene::load::{Builder, SpectrumUse, R};
use crate::scene::raw::{RawSpectrum, RawUvTexture, S};
use crate::scene::{RenderMode, Scene, UvTexture};

/// The coat's default index (polymers: PMMA 1.49, polycarbonate 1.59).
pub const DEFAULT_IOR: f32 = 1.5;

#[derive(Clone, Debug, PartialEq)]
pub struct Plastic {
    /// Index into `Scene::spectra` of the base's albedo.
    pub albedo: u32,
    /// Index into `Scene::spectra` of the coat's (constant) index.
    pub ior: u32,
    pub n: f32,
    /// Multiplies the base's albedo at the hit's texture coordinates.
    pub texture: Option<UvTexture>,
}

/// The mean internal reflectance F̄ᵢ = ∫ F(μ; 1/n) 2μ dμ of light diffusing inside a coat of
/// index n toward air (total internal reflection included), by the midpoint rule.
pub fn mean_internal_reflectance(n: f64) -> f64 {
    let steps = 1 << 14;
    let h = 1.0 / steps as f64;
    (0..steps)
        .map(|i| {
            let mu = (i as f64 + 0.5) * h;
            fresnel_reflectance(mu, [1.0 / n, 0.0]) * 2.0 * mu * h
        })
        .sum()
}

impl MaterialModel for Plastic {
    fn pack(&self, scene: &Scene, g: &mut GpuMaterial) {
        g.albedo_spectrum = self.albedo;
        g.ior_n_spectrum = self.ior;
        let fi = mean_internal_reflectance(self.n as f64);
        g.classical[1] = fi as f32;
        // The diffuse lobe's albedo at the base's largest ρ: the lobe choice's weight.
        // A texture only scales ρ by a reflectance in [0, 1]: ρ_max bounds the textured albedo too.
        let rho = scene.spectra[self.albedo as usize].max_value().clamp(0.0, 1.0) as f64;
        if self.texture.is_some() {
            g.flags |= layout::MATERIAL_ALBEDO_TEXTURE;
        }
        g.classical[2] = (rho * (1.0 - fi) / (1.0 - rho * fi).max(1e-9)) as f32;
    }
    fn tables(&self, _scene: &Scene) -> Vec<f32> {
        self.texture.as_ref().map_or(Vec::new(), UvTexture::block)
    }
    fn describe(&self, _mode: RenderMode) -> String {
        let texture = self.texture.as_ref().map_or(String::new(), |t| {
            format!(", base albedo × texture {}", t.path.display())
        });
        format!(
            "plastic: Lambertian base under a smooth coat (n = {}), Fresnel Mueller mirror + depolarized diffuse{texture}",
            self.n
        )
    }
    fn summary(&self) -> &'static str {
        "plastic"
    }
    fn traits(&self, _scene: &Scene) -> Traits {
        Traits(TRAIT_POLARIZING | TRAIT_MIRROR_CASTER | super::TRAIT_DEPOLARIZING)
    }
}

/// The `plastic` table's fields.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Raw {
    albedo: Option<S<RawSpectrum>>,
    ior: Option<S<f64>>,
    albedo_texture: Option<S<RawUvTexture>>,
}

impl ParseMaterial for Plastic {
    type Raw = Raw;
    fn parse(b: &mut Builder, raw: Raw, cx: &KindCx) -> R<Self> {
        let albedo = cx.need(b, &raw.albedo, "albedo", "the base's reflectance spectrum in [0, 1]")?;
        let albedo = b.spectrum(albedo, &cx.field("albedo"), SpectrumUse::Reflectance)?;
        let n = match &raw.ior {
            Some(v) => {
                let n = b.num(v, &cx.field("ior"))?;
                if !(1.0..=3.0).contains(&n) {
                    return b.err(
                        v.span(),
                        &cx.field("ior"),
                        format!("the coat's index must be a number in [1, 3], got {n}"),
                    );
                }
                n
            }
            None => DEFAULT_IOR,
        };
        let ior = b.add_spectrum(crate::spectral::constant(n));
        let texture = match &raw.albedo_texture {
            Some(t) => Some(b.uv_texture(t, &cx.field("albedo_texture"))?),
            None => None,
        };
        Ok(Plastic {
            albedo,
            ior,
            n,
            texture,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 1 − F̄ₑ = n² (1 − F̄ᵢ): the external and internal hemispherical transmittances agree, which
    /// makes a white plastic's albedo exactly 1; and F̄ᵢ against Egan & Hilgeman's fit.
    #[test]
    fn mean_reflectances_obey_reciprocity() {
        for n in [1.0f64, 1.33, 1.5, 2.0, 2.5] {
            let steps = 1 << 14;
            let h = 1.0 / steps as f64;
            let external: f64 = (0..steps)
                .map(|i| {
                    let mu = (i as f64 + 0.5) * h;
                    fresnel_reflectance(mu, [n, 0.0]) * 2.0 * mu * h
                })
                .sum();
            let internal = mean_internal_reflectance(n);
            assert!(
                ((1.0 - external) - n * n * (1.0 - internal)).abs() < 1e-4,
                "n = {n}: 1 − F̄ₑ = {}, n²(1 − F̄ᵢ) = {}",
                1.0 - external,
                n * n * (1.0 - internal)
            );
        }
        // n = 1.5: F̄ₑ = 0.0918, F̄ᵢ = 1 − (1 − 0.0918)/2.25 = 0.5963.
        assert!((mean_internal_reflectance(1.5) - 0.5963).abs() < 2e-3);
    }
}
