//! `birefringent`: a birefringent dielectric slab (docs/PHYSICS.md §6.7): a thin two-sided
//! plate, delta reflection and (undeviated) transmission through a linear retarder between two
//! Fresnel interfaces; the same model in every mode.
//!
//! ```toml
//! [[material]]
//! name = "stressed"
//! type = "birefringent"
//! ior = 1.49                  # the mean index (real, > |Δn|/2): constant, Cauchy, a table, ...
//! thickness = 2000.0          # µm, > 0
//! delta_n = 5e-4              # Δn = n_e − n_o (|Δn| < 1; negative: a negative crystal), or
//! # dn_texture = { path = "stress.png", origin = [x, y, z], u = [..], v = [..], scale = 1e-3 }
//! #                           # grayscale PNG (8/16 bit) or EXR; Δn = scale × value; the image
//! #                           # spans origin + s u + t v (s along its width, t down from its
//! #                           # top row), bilinear, clamped at the edges
//! direction = [1, 0, 0]       # optic axis: a world direction projected onto the surface
//! # radial_center = [0, 0, 0] # or in the surface, radially away from a world point
//! # optic_axis = [0, 0, 1]    # or a fixed 3D crystal axis (not projected)
//! ```
//! Device side: glsl/bsdf/birefringent.glsl.

use super::parse::{KindCx, ParseMaterial};
use super::{pack_ior, MaterialModel, Traits, TRAIT_DELTA_ONLY, TRAIT_POLARIZING, TRAIT_RETARDER};
use crate::layout::{self, GpuMaterial};
use crate::scene::load::{Builder, R};
use crate::scene::raw::{Exact, RawDnTexture, RawIor, S};
use crate::scene::{Ior, PlanarTexture, RenderMode, Scene};
use glam::Vec3;

/// Where a birefringent slab's optic axis points (docs/PHYSICS.md §6.7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OpticAxis {
    /// A world direction projected onto the surface: an in-plane axis (plane stress).
    InPlane(Vec3),
    /// In the surface, radially away from a world point (hoop or radial stress about a hole).
    Radial(Vec3),
    /// A fixed 3D crystal axis (unit, world space), not projected.
    Crystal(Vec3),
}

/// A Δn map: Δn = scale × the texture's value.
#[derive(Clone, Debug, PartialEq)]
pub struct DeltaNTexture {
    pub map: PlanarTexture,
    pub scale: f32,
}

/// The birefringence Δn = n_e − n_o of a slab: constant or from a texture (stress patterns).
#[derive(Clone, Debug, PartialEq)]
pub enum DeltaN {
    Constant(f32),
    Texture(DeltaNTexture),
}

/// A birefringent dielectric slab (§6.7): thickness, Δn and the optic axis; the material's
/// `ior` is the mean index (n_o = n − Δn/2, n_e = n + Δn/2).
#[derive(Clone, Debug, PartialEq)]
pub struct BirefringentSlab {
    pub thickness_um: f32,
    pub delta_n: DeltaN,
    pub axis: OpticAxis,
}

impl BirefringentSlab {
    /// The slab's parameters at its `table_offset` (layout.rs BIREF_PARAM_*).
    pub fn table(&self) -> Vec<f32> {
        let axis = match self.axis {
            OpticAxis::InPlane(v) | OpticAxis::Radial(v) | OpticAxis::Crystal(v) => v,
        };
        let mut t = vec![0.0f32; layout::BIREF_PARAM_TEXELS as usize];
        t[layout::BIREF_PARAM_THICKNESS as usize] = self.thickness_um;
        let a = layout::BIREF_PARAM_AXIS as usize;
        t[a..a + 3].copy_from_slice(&axis.to_array());
        match &self.delta_n {
            DeltaN::Constant(dn) => t[layout::BIREF_PARAM_DELTA_N as usize] = *dn,
            DeltaN::Texture(tex) => {
                t[layout::BIREF_PARAM_DELTA_N as usize] = tex.scale;
                t.truncate(layout::BIREF_PARAM_TEX_WIDTH as usize);
                t.extend(super::planar_texture_block(&tex.map));
            }
        }
        t
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Birefringent {
    /// The mean index.
    pub ior: Ior,
    pub slab: BirefringentSlab,
}

impl MaterialModel for Birefringent {
    fn pack(&self, _scene: &Scene, g: &mut GpuMaterial) {
        g.flags |= match self.slab.axis {
            OpticAxis::InPlane(_) => 0,
            OpticAxis::Radial(_) => layout::MATERIAL_BIREF_RADIAL_AXIS,
            OpticAxis::Crystal(_) => layout::MATERIAL_BIREF_CRYSTAL_AXIS,
        };
        pack_ior(g, &self.ior);
    }
    fn tables(&self, _scene: &Scene) -> Vec<f32> {
        self.slab.table()
    }
    fn describe(&self, _mode: RenderMode) -> String {
        format!(
            "birefringent slab, {} µm: Fresnel interfaces around a linear retarder (δ ∝ 1/λ, all internal \
             reflections summed incoherently), delta lobes; the same in every mode",
            self.slab.thickness_um
        )
    }
    fn summary(&self) -> &'static str {
        "birefringent slab"
    }
    fn traits(&self, _scene: &Scene) -> Traits {
        Traits(TRAIT_POLARIZING | TRAIT_DELTA_ONLY | TRAIT_RETARDER | super::TRAIT_THIN_SHEET)
    }
}

/// The `birefringent` table's fields.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Raw {
    ior: Option<S<RawIor>>,
    thickness: Option<S<f64>>,
    delta_n: Option<S<f64>>,
    dn_texture: Option<S<RawDnTexture>>,
    direction: Option<S<Exact<f64, 3>>>,
    radial_center: Option<S<Exact<f64, 3>>>,
    optic_axis: Option<S<Exact<f64, 3>>>,
}

impl ParseMaterial for Birefringent {
    type Raw = Raw;
    fn parse(b: &mut Builder, raw: Raw, cx: &KindCx) -> R<Self> {
        let ior_raw = cx.need(b, &raw.ior, "ior", "a refractive index")?;
        let ior_span = ior_raw.span();
        let ior = b.ior(ior_raw, &cx.field("ior"))?;
        let Some(t) = &raw.thickness else {
            return b.err(
                cx.type_span.clone(),
                &cx.field("thickness"),
                "a `birefringent` material needs `thickness` (the slab thickness in µm)",
            );
        };
        let thickness_um = b.positive(t, &cx.field("thickness"))?;
        let delta_n = match (&raw.delta_n, &raw.dn_texture) {
            (Some(_), Some(t)) => {
                return b.err(
                    t.span(),
                    &cx.field("dn_texture"),
                    "give `delta_n` or `dn_texture`, not both",
                )
            }
            (None, None) => {
                return b.err(
                    cx.type_span.clone(),
                    &cx.field("delta_n"),
                    "a `birefringent` material needs `delta_n` (n_e − n_o) or `dn_texture`",
                )
            }
            (Some(d), None) => {
                let x = b.num(d, &cx.field("delta_n"))?;
                if x.abs() >= 1.0 {
                    return b.err(d.span(), &cx.field("delta_n"), format!("|Δn| must be below 1, got {x}"));
                }
                DeltaN::Constant(x)
            }
            (None, Some(t)) => DeltaN::Texture(b.dn_texture(t, &cx.field("dn_texture"))?),
        };
        let max_dn = match &delta_n {
            DeltaN::Constant(x) => x.abs(),
            DeltaN::Texture(t) => t.map.texels.iter().fold(0.0f32, |a, v| a.max((v * t.scale).abs())),
        };
        if b.spectra[ior.k as usize].0.iter().any(|&k| k != 0.0) {
            return b.err(
                ior_span.clone(),
                &cx.field("ior"),
                "a birefringent slab must be transparent: its mean index needs k = 0",
            );
        }
        let n_min = b.spectra[ior.n as usize].0.iter().fold(f32::INFINITY, |a, &v| a.min(v));
        if n_min - 0.5 * max_dn <= 0.0 {
            return b.err(
                ior_span.clone(),
                &cx.field("ior"),
                format!("n_o = n − Δn/2 must be positive, but n = {n_min} and |Δn| reaches {max_dn}"),
            );
        }
        let given = [
            raw.direction.as_ref().map(|v| ("direction", v)),
            raw.radial_center.as_ref().map(|v| ("radial_center", v)),
            raw.optic_axis.as_ref().map(|v| ("optic_axis", v)),
        ];
        let mut given = given.into_iter().flatten();
        let axis = match (given.next(), given.next()) {
            (Some(_), Some((name, v))) => {
                return b.err(
                    v.span(),
                    &cx.field(name),
                    "give one of `direction`, `radial_center` or `optic_axis`",
                )
            }
            (None, _) => OpticAxis::InPlane(Vec3::X),
            (Some(("direction", v)), None) => OpticAxis::InPlane(b.direction(v, &cx.field("direction"))?),
            (Some(("radial_center", v)), None) => OpticAxis::Radial(b.vec3(v, &cx.field("radial_center"))?),
            (Some((_, v)), None) => OpticAxis::Crystal(b.direction(v, &cx.field("optic_axis"))?),
        };
        Ok(Birefringent {
            ior,
            slab: BirefringentSlab {
                thickness_um,
                delta_n,
                axis,
            },
        })
    }
}

impl Builder<'_> {
    pub(crate) fn dn_texture(&self, t: &S<RawDnTexture>, field: &str) -> R<DeltaNTexture> {
        let r = t.get_ref();
        let map = self.planar_texture(&r.path, &r.origin, &r.u, &r.v, field)?;
        let scale = self.num(&r.scale, &format!("{field}.scale"))?;
        if let Some(x) = map.texels.iter().find(|x| (**x * scale).abs() >= 1.0) {
            return self.err(
                r.scale.span(),
                &format!("{field}.scale"),
                format!("|Δn| = |scale × texel| must be below 1, got {}", x * scale),
            );
        }
        Ok(DeltaNTexture { map, scale })
    }
}

#[cfg(test)]
mod tests {
    use crate::scene::{load_str, Birefringent, DeltaN, MaterialKind, OpticAxis, Scene};
    use std::path::Path;

    fn scene(material: &str) -> String {
        format!(
            "[camera]\nposition = [0, 0, 3]\nlook_at = [0, 0, 0]\nfov = 40\nresolution = [8, 8]\n\
             [[material]]\nname = \"plate\"\ntype = \"birefringent\"\n{material}\n\
             [[shape]]\ntype = \"quad\"\nsize = [1, 1]\nmaterial = \"plate\"\n\
             [[light]]\ntype = \"environment\"\nradiance = 1.0\n"
        )
    }

    fn load(material: &str, file: &Path) -> Result<Scene, String> {
        load_str(&scene(material), file).map_err(|e| e.to_string())
    }

    fn slab(s: &Scene) -> &crate::scene::BirefringentSlab {
        match &s.materials[0].kind {
            MaterialKind::Birefringent(Birefringent { slab, .. }) => slab,
            k => panic!("{k:?}"),
        }
    }

    #[test]
    fn accepts_every_form() {
        let f = Path::new("t.toml");
        let s = load("ior = 1.49\nthickness = 2000.0\ndelta_n = -5e-4", f).unwrap();
        assert_eq!(slab(&s).thickness_um, 2000.0);
        assert_eq!(slab(&s).delta_n, DeltaN::Constant(-5e-4));
        assert_eq!(slab(&s).axis, OpticAxis::InPlane(glam::Vec3::X));
        let s = load(
            "ior = { cauchy = [1.48, 0.004] }\nthickness = 16.19\ndelta_n = 0.0091\noptic_axis = [0, 0, 2]",
            f,
        )
        .unwrap();
        assert_eq!(slab(&s).axis, OpticAxis::Crystal(glam::Vec3::Z));
        let s = load(
            "ior = 1.5\nthickness = 1.0\ndelta_n = 0.0\nradial_center = [1, 2, 3]",
            f,
        )
        .unwrap();
        assert_eq!(slab(&s).axis, OpticAxis::Radial(glam::Vec3::new(1.0, 2.0, 3.0)));

        // A 3 × 2 8-bit grayscale PNG next to the scene file.
        let dir = crate::test_dir::TempDir::new("biref-load");
        let file = std::fs::File::create(dir.join("dn.png")).unwrap();
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), 3, 2);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        enc.write_header()
            .unwrap()
            .write_image_data(&[0, 51, 255, 102, 204, 0])
            .unwrap();
        let tex = "ior = 1.5\nthickness = 100.0\n\
                   dn_texture = { path = \"dn.png\", origin = [0, 0, 0], u = [2, 0, 0], v = [0, -1, 0], scale = 1e-3 }";
        let s = load(tex, &dir.join("s.toml")).unwrap();
        let DeltaN::Texture(t) = &slab(&s).delta_n else {
            panic!()
        };
        assert_eq!((t.map.width, t.map.height, t.scale), (3, 2, 1e-3));
        assert_eq!(t.map.texels, [0.0, 0.2, 1.0, 0.4, 0.8, 0.0]);
        let packed = slab(&s).table();
        use crate::layout::*;
        assert_eq!(packed[BIREF_PARAM_TEX_WIDTH as usize], 3.0);
        assert_eq!(packed[BIREF_PARAM_TEX_U as usize], 0.5); // u / |u|²
        assert_eq!(packed[BIREF_PARAM_TEX_V as usize + 1], -1.0);
        assert_eq!(packed.len(), BIREF_PARAM_TEXELS as usize + 6);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn errors_name_file_position_and_field() {
        let f = Path::new("t.toml");
        for (body, field, what) in [
            ("ior = 1.5\ndelta_n = 1e-3", "material[0].thickness", "needs `thickness`"),
            ("ior = 1.5\nthickness = -1.0\ndelta_n = 1e-3", "material[0].thickness", "positive"),
            ("ior = 1.5\nthickness = 1.0", "material[0].delta_n", "needs `delta_n`"),
            ("ior = 1.5\nthickness = 1.0\ndelta_n = 1.5", "material[0].delta_n", "below 1"),
            ("thickness = 1.0\ndelta_n = 1e-3", "material[0].ior", "needs `ior`"),
            ("ior = \"au\"\nthickness = 1.0\ndelta_n = 1e-3", "material[0].ior", "transparent"),
            ("ior = 1.5\nthickness = 1.0\ndelta_n = 1e-3\nsigma_h = 0.1", "material[0].sigma_h", "not a field"),
            (
                "ior = 1.5\nthickness = 1.0\ndelta_n = 1e-3\ndirection = [1, 0, 0]\noptic_axis = [0, 0, 1]",
                "material[0].optic_axis",
                "one of",
            ),
            ("ior = 1.5\nthickness = 1.0\ndelta_n = 1e-3\ndirection = [0, 0, 0]", "material[0].direction", "zero"),
            (
                "ior = 1.5\nthickness = 1.0\ndelta_n = 1e-3\n\
                 dn_texture = { path = \"a.png\", origin = [0, 0, 0], u = [1, 0, 0], v = [0, 1, 0], scale = 1 }",
                "material[0].dn_texture",
                "not both",
            ),
            (
                "ior = 1.5\nthickness = 1.0\n\
                 dn_texture = { path = \"missing.png\", origin = [0, 0, 0], u = [1, 0, 0], v = [0, 1, 0], scale = 1e-3 }",
                "material[0].dn_texture.path",
                "missing.png",
            ),
            (
                "ior = 1.5\nthickness = 1.0\n\
                 dn_texture = { path = \"a.tga\", origin = [0, 0, 0], u = [1, 0, 0], v = [0, 1, 0], scale = 1e-3 }",
                "material[0].dn_texture.path",
                ".png or .exr",
            ),
        ] {
            let e = load(body, f).err().unwrap_or_else(|| panic!("accepted {body}"));
            let prefix_ok = e.starts_with("t.toml:") && e.split(':').nth(1).is_some_and(|l| l.parse::<u32>().is_ok());
            assert!(prefix_ok && e.contains(field) && e.contains(what), "{body}: {e}");
        }
    }

    #[test]
    fn bike_parts_scene_loads() {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/bike-parts.toml");
        let s = crate::scene::load(&p).unwrap_or_else(|e| panic!("{e}"));
        let textured = s
            .materials
            .iter()
            .filter(|m| matches!(&m.kind, MaterialKind::Birefringent(Birefringent { slab, .. }) if matches!(slab.delta_n, DeltaN::Texture(_))))
            .count();
        assert_eq!(textured, 2);
        assert!(s.materials.iter().any(|m| matches!(m.kind, MaterialKind::Grating(_))));
        // Model selection: the retarders need polarization in every mode, ray-optics included.
        for mode in crate::scene::RenderMode::ALL {
            let mut opts = crate::render::RenderOptions::from_scene(&s);
            opts.mode = mode;
            let models = crate::render::models::plan(&s, &opts);
            assert!(models.polarization && !models.lambertian_only && !models.coherence_solve);
            assert!(
                models.reasons.iter().any(|r| r.starts_with("reflector, lever retard")),
                "{:?}",
                models.reasons
            );
        }
    }
}
