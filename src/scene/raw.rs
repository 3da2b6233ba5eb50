//! The scene file as written (serde structs, `deny_unknown_fields`, spans kept), before
//! validation. See `load.rs` for the format.

use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;
use std::fmt;
use toml::Spanned;

pub(crate) type S<T> = Spanned<T>;

/// An array of exactly N values: serde's `[T; N]` reads the first N of a longer TOML array
/// and drops the rest silently, so `position = [0, 1, 3, 4]` must be an error instead.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Exact<T, const N: usize>(pub [T; N]);

impl<T, const N: usize> std::ops::Deref for Exact<T, N> {
    type Target = [T; N];
    fn deref(&self) -> &[T; N] {
        &self.0
    }
}

impl<'de, T: Deserialize<'de> + Copy + Default, const N: usize> Deserialize<'de> for Exact<T, N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T, const N: usize>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de> + Copy + Default, const N: usize> Visitor<'de> for V<T, N> {
            type Value = Exact<T, N>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(f, "an array of {N} numbers")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut a: A) -> Result<Exact<T, N>, A::Error> {
                let mut v = [T::default(); N];
                for (i, c) in v.iter_mut().enumerate() {
                    *c = a
                        .next_element::<T>()?
                        .ok_or_else(|| de::Error::invalid_length(i, &self))?;
                }
                let mut n = N;
                while a.next_element::<de::IgnoredAny>()?.is_some() {
                    n += 1;
                }
                if n > N {
                    return Err(de::Error::invalid_length(n, &self));
                }
                Ok(Exact(v))
            }
        }
        d.deserialize_seq(V::<T, N>(std::marker::PhantomData))
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawScene {
    pub camera: S<RawCamera>,
    #[serde(default)]
    pub render: Option<S<RawRender>>,
    #[serde(default)]
    pub coherence: Option<S<RawCoherence>>,
    #[serde(default)]
    pub material: Vec<S<RawMaterial>>,
    #[serde(default)]
    pub shape: Vec<S<RawShape>>,
    #[serde(default)]
    pub light: Vec<S<RawLight>>,
    #[serde(default)]
    pub region: Vec<S<RawRegion>>,
}

/// A named region of interest of the image (`glint converge`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRegion {
    pub name: S<String>,
    pub rect: S<Exact<f64, 4>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCamera {
    pub position: S<Exact<f64, 3>>,
    pub look_at: S<Exact<f64, 3>>,
    pub up: Option<S<Exact<f64, 3>>>,
    pub fov: S<f64>,
    pub resolution: S<Exact<i64, 2>>,
    pub aperture_radius: Option<S<f64>>,
    pub focus_distance: Option<S<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRender {
    pub spp: Option<S<i64>>,
    pub max_depth: Option<S<i64>>,
    pub seed: Option<S<i64>>,
    pub mode: Option<S<String>>,
    pub manifold_nee: Option<S<bool>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCoherence {
    pub c_src: Option<S<f64>>,
    pub max_solid_angle: Option<S<f64>>,
    /// mm²
    pub source_area: Option<S<f64>>,
    pub pc_solid_angle: Option<S<f64>>,
}

/// The fields every `[[material]]` has; the rest belong to its kind, which reads them itself
/// (src/scene/materials/parse.rs), so unknown fields are rejected there.
#[derive(Debug, Deserialize)]
pub(crate) struct RawMaterial {
    pub name: S<String>,
    #[serde(rename = "type")]
    pub kind: S<String>,
    pub emission: Option<S<RawEmission>>,
}

/// The second axis of a crossed grating: ĝ₂ is ĝ₁ turned by `angle` (degrees, default 90) in
/// the tangent plane.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCrossedAxis {
    pub period: S<f64>,
    pub height: S<f64>,
    pub profile: Option<S<String>>,
    pub duty: Option<S<f64>>,
    pub angle: Option<S<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawThicknessNoise {
    pub amplitude: S<f64>,
    /// mm
    pub scale_mm: S<f64>,
    pub octaves: Option<S<i64>>,
}

/// `dn_texture = { path = "...", origin = [..], u = [..], v = [..], scale = .. }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDnTexture {
    pub path: S<String>,
    pub origin: S<Exact<f64, 3>>,
    pub u: S<Exact<f64, 3>>,
    pub v: S<Exact<f64, 3>>,
    pub scale: S<f64>,
}

/// `thickness_texture = { path = "...", origin = [..], u = [..], v = [..], min = .., max = .. }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawThicknessTexture {
    pub path: Option<S<String>>,
    /// An image an importer decoded (on texture coordinates only).
    pub embedded: Option<S<String>>,
    /// origin, u, v: a planar projection; none of them: the mesh's texture coordinates.
    pub origin: Option<S<Exact<f64, 3>>>,
    pub u: Option<S<Exact<f64, 3>>>,
    pub v: Option<S<Exact<f64, 3>>>,
    /// On texture coordinates: "r", "g" or "b" (default "r").
    pub channel: Option<S<String>>,
    /// On texture coordinates: decode a PNG's sRGB curve (default false: the values are data).
    pub srgb: Option<S<bool>>,
    pub min: S<f64>,
    pub max: S<f64>,
}

/// `coverage = { factor, path | embedded, channel, srgb }` (thin_film): the film's coverage.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCoverage {
    pub factor: Option<S<f64>>,
    pub path: Option<S<String>>,
    pub embedded: Option<S<String>>,
    pub channel: Option<S<String>>,
    pub srgb: Option<S<bool>>,
}

/// `albedo_texture = { path = "floor.png", srgb = true }` (or `{ embedded = NAME }`: an image
/// an importer decoded).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawUvTexture {
    pub path: Option<S<String>>,
    pub srgb: Option<S<bool>>,
    pub embedded: Option<S<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawLayer {
    /// nm
    pub thickness: S<f64>,
    pub ior: S<RawIor>,
}

/// `psd = { type = "abc", b = .., c = .. }` or `{ type = "gaussian", correlation_length = .. }`:
/// the union of both families' fields; which ones a type accepts is checked in `load.rs`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPsd {
    #[serde(rename = "type")]
    pub kind: S<String>,
    pub b: Option<S<f64>>,
    pub c: Option<S<f64>>,
    pub correlation_length: Option<S<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSellmeier {
    pub b: Exact<f64, 3>,
    pub c: Exact<f64, 3>,
}

/// An IOR value: a number, a table name, `{ cauchy = [A, B] }`, `{ sellmeier = { b, c } }` or
/// `{ n = <spectrum>, k = <spectrum> }` (k optional).
#[derive(Debug)]
pub(crate) enum RawIor {
    Constant(f64),
    Named(String),
    Cauchy([f64; 2]),
    Sellmeier(RawSellmeier),
    Nk {
        n: S<RawSpectrum>,
        k: Option<S<RawSpectrum>>,
    },
}

const IOR_EXPECTING: &str = "an IOR: a number, a material name such as \"bk7\" or \"au\", { cauchy = [A, B] }, { sellmeier = { b = [..], c = [..] } } or { n = .., k = .. }";

impl<'de> Deserialize<'de> for RawIor {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawIor;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(IOR_EXPECTING)
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawIor, E> {
                Ok(RawIor::Constant(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawIor, E> {
                Ok(RawIor::Constant(v as f64))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawIor, E> {
                Ok(RawIor::Constant(v))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<RawIor, E> {
                Ok(RawIor::Named(v.to_string()))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut a: A) -> Result<RawIor, A::Error> {
                const FIELDS: &[&str] = &["cauchy", "sellmeier", "n", "k"];
                let (mut cauchy, mut sellmeier, mut n, mut k) = (None, None, None, None);
                while let Some(key) = a.next_key::<String>()? {
                    match key.as_str() {
                        "cauchy" if cauchy.is_none() => cauchy = Some(a.next_value::<Exact<f64, 2>>()?.0),
                        "sellmeier" if sellmeier.is_none() => sellmeier = Some(a.next_value::<RawSellmeier>()?),
                        "n" if n.is_none() => n = Some(a.next_value::<S<RawSpectrum>>()?),
                        "k" if k.is_none() => k = Some(a.next_value::<S<RawSpectrum>>()?),
                        "cauchy" | "sellmeier" | "n" | "k" => return Err(de::Error::duplicate_field("ior key")),
                        other => return Err(de::Error::unknown_field(other, FIELDS)),
                    }
                }
                match (cauchy, sellmeier, n, k) {
                    (Some(c), None, None, None) => Ok(RawIor::Cauchy(c)),
                    (None, Some(s), None, None) => Ok(RawIor::Sellmeier(s)),
                    (None, None, Some(n), k) => Ok(RawIor::Nk { n, k }),
                    (None, None, None, Some(_)) => Err(de::Error::missing_field("n")),
                    (None, None, None, None) => Err(de::Error::custom(
                        "an empty IOR table; give { cauchy = [A, B] }, { sellmeier = { b = [..], c = [..] } } or { n = .., k = .. }",
                    )),
                    _ => Err(de::Error::custom(
                        "an IOR table must be exactly one of { cauchy = [A, B] }, { sellmeier = { b = [..], c = [..] } } or { n = .., k = .. }",
                    )),
                }
            }
        }
        d.deserialize_any(V)
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawEmission {
    pub spectrum: Option<S<RawSpectrum>>,
    /// Linear sRGB radiance (alternative to `spectrum`).
    pub rgb: Option<S<Exact<f64, 3>>>,
    pub scale: Option<S<f64>>,
    pub two_sided: Option<bool>,
}

/// One `[[shape]]`: the union of every shape type's fields; which ones a type accepts is
/// checked in `load.rs` (so errors can say "not a field of a quad").
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawShape {
    #[serde(rename = "type")]
    pub kind: S<String>,
    pub material: S<String>,
    pub file: Option<S<String>>,
    pub size: Option<S<Vec<f64>>>,
    pub radius: Option<S<f64>>,
    /// Disk only: radius of the central hole (an annulus).
    pub inner_radius: Option<S<f64>>,
    pub height: Option<S<f64>>,
    pub segments: Option<S<i64>>,
    pub subdivisions: Option<S<i64>>,
    pub capped: Option<S<bool>>,
    /// `rock` only: relative radial displacement.
    pub displacement: Option<S<f64>>,
    pub flip_normals: Option<S<bool>>,
    pub transform: Option<S<RawTransform>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawTransform {
    pub translate: Option<S<Exact<f64, 3>>>,
    pub rotate: Option<S<Exact<f64, 3>>>,
    pub scale: Option<S<RawScale>>,
    /// Row-major 4×4 affine matrix (16 numbers); excludes translate, rotate and scale.
    pub matrix: Option<S<Vec<f64>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawLight {
    #[serde(rename = "type")]
    pub kind: S<String>,
    pub direction: Option<S<Exact<f64, 3>>>,
    pub angular_diameter: Option<S<f64>>,
    pub irradiance: Option<S<f64>>,
    pub radiance: Option<S<f64>>,
    pub spectrum: Option<S<RawSpectrum>>,
    /// Environment map (EXR), relative to the scene file.
    pub file: Option<S<String>>,
    /// Environment map (or sky) radiance scale.
    pub scale: Option<S<f64>>,
    /// Preetham sky: atmospheric turbidity.
    pub turbidity: Option<S<f64>>,
    /// Preetham sky: albedo of the uniform ground below the horizon.
    pub ground_albedo: Option<S<f64>>,
    /// Preetham sky: baked map size [width, height].
    pub resolution: Option<S<Exact<i64, 2>>>,
    /// Preetham sky: add the sun as a distant light (default true).
    pub sun: Option<S<bool>>,
    /// Point and spot lights: where the light is.
    pub position: Option<S<Exact<f64, 3>>>,
    /// Point and spot lights: radiant intensity (on the spot's axis).
    pub intensity: Option<S<f64>>,
    /// Spot light: half angle of the cone, degrees.
    pub cutoff_angle: Option<S<f64>>,
    /// Spot light: half angle of the fully lit core, degrees.
    pub beam_width: Option<S<f64>>,
    /// Spot light: "angle" or "cosine".
    pub falloff: Option<S<String>>,
}

/// A spectrum value: a number, a name, `{ blackbody = K }`, `{ nm = [..], values = [..] }` or
/// `{ rgb = [r, g, b] }`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum RawSpectrum {
    Constant(f64),
    Named(String),
    Blackbody(f64),
    Table { nm: Vec<f64>, values: Vec<f64> },
    Rgb([f64; 3]),
}

const SPECTRUM_EXPECTING: &str =
    "a spectrum: a number, a named illuminant such as \"D65\", { blackbody = 5500 }, { nm = [...], values = [...] } or { rgb = [r, g, b] }";

impl<'de> Deserialize<'de> for RawSpectrum {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawSpectrum;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(SPECTRUM_EXPECTING)
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawSpectrum, E> {
                Ok(RawSpectrum::Constant(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawSpectrum, E> {
                Ok(RawSpectrum::Constant(v as f64))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawSpectrum, E> {
                Ok(RawSpectrum::Constant(v))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<RawSpectrum, E> {
                Ok(RawSpectrum::Named(v.to_string()))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut a: A) -> Result<RawSpectrum, A::Error> {
                const FIELDS: &[&str] = &["blackbody", "nm", "values", "rgb"];
                let (mut bb, mut nm, mut values, mut rgb) = (None, None, None, None);
                while let Some(k) = a.next_key::<String>()? {
                    match k.as_str() {
                        "blackbody" if bb.is_none() => bb = Some(a.next_value::<f64>()?),
                        "nm" if nm.is_none() => nm = Some(a.next_value::<Vec<f64>>()?),
                        "values" if values.is_none() => values = Some(a.next_value::<Vec<f64>>()?),
                        "rgb" if rgb.is_none() => rgb = Some(a.next_value::<Exact<f64, 3>>()?.0),
                        "blackbody" | "nm" | "values" | "rgb" => {
                            return Err(de::Error::duplicate_field("spectrum key"))
                        }
                        other => return Err(de::Error::unknown_field(other, FIELDS)),
                    }
                }
                match (bb, nm, values, rgb) {
                    (Some(k), None, None, None) => Ok(RawSpectrum::Blackbody(k)),
                    (None, Some(nm), Some(values), None) => Ok(RawSpectrum::Table { nm, values }),
                    (None, None, None, Some(rgb)) => Ok(RawSpectrum::Rgb(rgb)),
                    (None, Some(_), None, None) => Err(de::Error::missing_field("values")),
                    (None, None, Some(_), None) => Err(de::Error::missing_field("nm")),
                    _ => Err(de::Error::custom(
                        "a spectrum table must be exactly one of { blackbody = K }, { nm = [...], values = [...] } or { rgb = [r, g, b] }",
                    )),
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// `scale = 2.0` or `scale = [x, y, z]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct RawScale(pub [f64; 3]);

impl<'de> Deserialize<'de> for RawScale {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawScale;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or an array of 3 numbers")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawScale, E> {
                Ok(RawScale([v as f64; 3]))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawScale, E> {
                Ok(RawScale([v as f64; 3]))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawScale, E> {
                Ok(RawScale([v; 3]))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut a: A) -> Result<RawScale, A::Error> {
                let mut v = [0.0; 3];
                for (i, c) in v.iter_mut().enumerate() {
                    *c = a
                        .next_element::<f64>()?
                        .ok_or_else(|| de::Error::invalid_length(i, &self))?;
                }
                if a.next_element::<f64>()?.is_some() {
                    return Err(de::Error::custom(
                        "expected a number or an array of 3 numbers, found more than 3",
                    ));
                }
                Ok(RawScale(v))
            }
        }
        d.deserialize_any(V)
    }
}
