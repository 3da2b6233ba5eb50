//! The thin-film stack shared by `thin_film` and `coated_rough` (docs/PHYSICS.md §6.5): its
//! layers, its spatial thickness variation and its packed table.
//!
//! ```toml
//! layers = [{ thickness = 350.0, ior = 1.33 }]     # nm; the first layer faces the outside
//! thickness_noise = { amplitude = 0.3, scale_mm = 5.0, octaves = 4 }
//! thickness_texture = { path = "t.png", origin = [..], u = [..], v = [..], min = 0.5, max = 1.5 }
//! ```

use super::parse::KindCx;
use crate::scene::load::{Builder, R};
use crate::scene::raw::{RawLayer, RawThicknessNoise, RawThicknessTexture, S};
use crate::scene::{Ior, PlanarTexture, UvTexture};
use glam::{Vec2, Vec3};

/// One layer of a thin-film stack: thickness (nm) and IOR.
#[derive(Clone, Debug, PartialEq)]
pub struct FilmLayer {
    pub thickness_nm: f32,
    pub ior: Ior,
}

/// Procedural modulation of a film's thickness (every layer scaled by
/// max(0, 1 + amplitude · fbm(p / scale)), bsdf_tables::thickness_noise).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThicknessNoise {
    pub amplitude: f32,
    pub scale_mm: f32,
    pub octaves: u32,
}

/// One channel (0 = R, 1 = G, 2 = B) of an RGB image on the mesh's texture coordinates, read
/// as data in [0, 1]: a film's thickness map (glTF's iridescence thickness texture reads G) or
/// its coverage (the factor texture reads R).
#[derive(Clone, Debug, PartialEq)]
pub struct UvChannel {
    pub texture: UvTexture,
    pub channel: u32,
}

impl UvChannel {
    /// The channel at uv (GLSL `uv_texture_rgb(..)[channel]`).
    pub fn value(&self, uv: Vec2) -> f32 {
        self.texture.value(uv)[self.channel as usize]
    }
}

/// Where a film thickness map's values come from.
#[derive(Clone, Debug, PartialEq)]
pub enum ThicknessMap {
    /// A grayscale image projected onto a plane in world space.
    Planar(PlanarTexture),
    /// One channel of an image on the mesh's texture coordinates.
    Uv(UvChannel),
}

/// A film thickness map (§6.5 [A]): every layer thickness is scaled by
/// min + (max − min) × the texture's value at the hit point (after any thickness noise: the
/// two factors multiply).
#[derive(Clone, Debug, PartialEq)]
pub struct ThicknessTexture {
    pub map: ThicknessMap,
    pub min: f32,
    pub max: f32,
}

impl ThicknessTexture {
    /// The thickness factor at the world point p with texture coordinates uv (GLSL
    /// `film_thickness_scale`).
    pub fn scale_at(&self, p: Vec3, uv: Vec2) -> f32 {
        let v = match &self.map {
            ThicknessMap::Planar(t) => t.value(p),
            ThicknessMap::Uv(c) => c.value(uv),
        };
        self.min + (self.max - self.min) * v
    }
}

/// A film's coverage F ∈ [0, 1] (glTF's iridescence factor and texture): the lobe is
/// F M_film + (1 − F) M_bare, the bare substrate being the film at zero thickness (§6.5 [A]).
/// F = factor × the texture's channel at the hit's texture coordinates, if any.
#[derive(Clone, Debug, PartialEq)]
pub struct FilmCoverage {
    pub factor: f32,
    pub texture: Option<UvChannel>,
}

impl FilmCoverage {
    /// F at texture coordinates uv (GLSL `film_coverage`).
    pub fn at(&self, uv: Vec2) -> f32 {
        let t = self.texture.as_ref().map_or(1.0, |c| c.value(uv));
        (self.factor * t).clamp(0.0, 1.0)
    }
    /// Its record (layout.rs MATERIAL_FILM_COVERAGE).
    fn record(&self) -> Vec<f32> {
        let block = self.texture.as_ref().map_or(Vec::new(), |c| c.texture.block());
        let channel = self.texture.as_ref().map_or(0, |c| c.channel);
        let mut v = vec![self.factor, channel as f32, block.len() as f32];
        v.extend(block);
        v
    }
}

/// The record flags of a film's thickness variation (layout.rs MATERIAL_FILM_THICKNESS_*).
pub(crate) fn variation_flags(noise: Option<&ThicknessNoise>, texture: Option<&ThicknessTexture>) -> u32 {
    let mut f = 0;
    if noise.is_some() {
        f |= crate::layout::MATERIAL_FILM_THICKNESS_NOISE;
    }
    if let Some(t) = texture {
        f |= crate::layout::MATERIAL_FILM_THICKNESS_TEXTURE;
        if matches!(t.map, ThicknessMap::Uv { .. }) {
            f |= crate::layout::MATERIAL_FILM_THICKNESS_UV;
        }
    }
    f
}

/// A film's packed stack (bsdf_tables::thin_film), followed by its thickness noise if any,
/// its coverage if any (MATERIAL_FILM_COVERAGE), then its thickness texture if any (min, max, then a planar texture block, or the channel and
/// a texture block on texture coordinates; layout.rs MATERIAL_FILM_THICKNESS_TEXTURE, _UV).
pub(crate) fn pack_film(
    layers: &[FilmLayer],
    substrate: &Ior,
    noise: Option<&ThicknessNoise>,
    texture: Option<&ThicknessTexture>,
    coverage: Option<&FilmCoverage>,
) -> Vec<f32> {
    use crate::bsdf_tables::thin_film::{pack_stack, FilmStack};
    let mut v = pack_stack(&FilmStack {
        layers: layers
            .iter()
            .map(|l| crate::bsdf_tables::thin_film::FilmLayer {
                thickness_nm: l.thickness_nm,
                n: l.ior.n,
                k: l.ior.k,
            })
            .collect(),
        substrate_n: substrate.n,
        substrate_k: substrate.k,
    });
    if let Some(n) = noise {
        v.extend(crate::bsdf_tables::thickness_noise::pack_noise(n));
    }
    if let Some(c) = coverage {
        v.extend(c.record());
    }
    if let Some(t) = texture {
        v.extend([t.min, t.max]);
        match &t.map {
            ThicknessMap::Planar(p) => v.extend(super::planar_texture_block(p)),
            ThicknessMap::Uv(c) => {
                v.push(c.channel as f32);
                v.extend(c.texture.block());
            }
        }
    }
    v
}

/// The description's note on a film's spatially varying thickness.
pub(crate) fn thickness_variation(noise: bool, texture: bool) -> &'static str {
    match (noise, texture) {
        (false, false) => "",
        (true, false) => ", thickness varied by procedural noise",
        (false, true) => ", thickness varied by a texture",
        (true, true) => ", thickness varied by procedural noise and a texture",
    }
}

/// A film's fields, as written.
pub(crate) struct RawFilm<'r> {
    pub layers: &'r Option<S<Vec<S<RawLayer>>>>,
    pub thickness_noise: &'r Option<S<RawThicknessNoise>>,
    pub thickness_texture: &'r Option<S<RawThicknessTexture>>,
}

/// A film's validated layers and thickness variation.
pub(crate) struct Film {
    pub layers: Vec<FilmLayer>,
    pub thickness_noise: Option<ThicknessNoise>,
    pub thickness_texture: Option<ThicknessTexture>,
}

impl Builder<'_> {
    /// The film of material `cx`: 1 to 64 layers (required) and its optional variation.
    pub(crate) fn film(&mut self, raw: RawFilm, cx: &KindCx) -> R<Film> {
        let raw_layers = cx.need(self, raw.layers, "layers", "[{ thickness = <nm>, ior = .. }, ...]")?;
        if raw_layers.get_ref().is_empty() || raw_layers.get_ref().len() > 64 {
            return self.err(raw_layers.span(), &cx.field("layers"), "a film needs 1 to 64 layers");
        }
        let mut layers = Vec::new();
        for (j, l) in raw_layers.get_ref().iter().enumerate() {
            let l = l.get_ref();
            let thickness_nm = self.non_negative(&l.thickness, &cx.field(&format!("layers[{j}].thickness")))?;
            let ior = self.ior(&l.ior, &cx.field(&format!("layers[{j}].ior")))?;
            layers.push(FilmLayer { thickness_nm, ior });
        }
        let thickness_noise = match raw.thickness_noise {
            None => None,
            Some(v) => Some(self.thickness_noise(v, &cx.field("thickness_noise"))?),
        };
        let thickness_texture = match raw.thickness_texture {
            None => None,
            Some(v) => Some(self.thickness_texture(v, &cx.field("thickness_texture"))?),
        };
        Ok(Film {
            layers,
            thickness_noise,
            thickness_texture,
        })
    }

    /// `thickness_noise = { amplitude, scale_mm, octaves }`.
    pub(crate) fn thickness_noise(&self, v: &S<RawThicknessNoise>, field: &str) -> R<ThicknessNoise> {
        let n = v.get_ref();
        let amplitude = self.non_negative(&n.amplitude, &format!("{field}.amplitude"))?;
        let scale_mm = self.positive(&n.scale_mm, &format!("{field}.scale_mm"))?;
        let octaves = match &n.octaves {
            Some(o) => self.int(o, &format!("{field}.octaves"), 1, 8)? as u32,
            None => 4,
        };
        Ok(ThicknessNoise {
            amplitude,
            scale_mm,
            octaves,
        })
    }
}
