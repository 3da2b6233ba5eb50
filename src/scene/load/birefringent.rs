//! The `birefringent` material (docs/PHYSICS.md §6.7): validation of its fields.
//!
//! ```toml
//! [[material]]
//! name = "stressed"
//! type = "birefringent"       # a thin two-sided plate: retarder between two Fresnel interfaces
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
use super::*;

impl Builder<'_> {
    pub(super) fn birefringent(
        &mut self,
        m: &RawMaterial,
        f: &dyn Fn(&str) -> String,
        ior: Ior,
        ior_span: Range<usize>,
    ) -> R<MaterialKind> {
        let Some(t) = &m.thickness else {
            return self.err(
                m.kind.span(),
                &f("thickness"),
                "a `birefringent` material needs `thickness` (the slab thickness in µm)",
            );
        };
        let thickness_um = self.positive(t, &f("thickness"))?;
        let delta_n = match (&m.delta_n, &m.dn_texture) {
            (Some(_), Some(t)) => {
                return self.err(t.span(), &f("dn_texture"), "give `delta_n` or `dn_texture`, not both")
            }
            (None, None) => {
                return self.err(
                    m.kind.span(),
                    &f("delta_n"),
                    "a `birefringent` material needs `delta_n` (n_e − n_o) or `dn_texture`",
                )
            }
            (Some(d), None) => {
                let x = self.num(d, &f("delta_n"))?;
                if x.abs() >= 1.0 {
                    return self.err(d.span(), &f("delta_n"), format!("|Δn| must be below 1, got {x}"));
                }
                DeltaN::Constant(x)
            }
            (None, Some(t)) => DeltaN::Texture(self.dn_texture(t, &f("dn_texture"))?),
        };
        let max_dn = match &delta_n {
            DeltaN::Constant(x) => x.abs(),
            DeltaN::Texture(t) => t.map.texels.iter().fold(0.0f32, |a, v| a.max((v * t.scale).abs())),
        };
        if self.spectra[ior.k as usize].0.iter().any(|&k| k != 0.0) {
            return self.err(
                ior_span,
                &f("ior"),
                "a birefringent slab must be transparent: its mean index needs k = 0",
            );
        }
        let n_min = self.spectra[ior.n as usize]
            .0
            .iter()
            .fold(f32::INFINITY, |a, &v| a.min(v));
        if n_min - 0.5 * max_dn <= 0.0 {
            return self.err(
                ior_span,
                &f("ior"),
                format!("n_o = n − Δn/2 must be positive, but n = {n_min} and |Δn| reaches {max_dn}"),
            );
        }
        let given = [
            m.direction.as_ref().map(|v| ("direction", v)),
            m.radial_center.as_ref().map(|v| ("radial_center", v)),
            m.optic_axis.as_ref().map(|v| ("optic_axis", v)),
        ];
        let mut given = given.into_iter().flatten();
        let axis = match (given.next(), given.next()) {
            (Some(_), Some((name, v))) => {
                return self.err(
                    v.span(),
                    &f(name),
                    "give one of `direction`, `radial_center` or `optic_axis`",
                )
            }
            (None, _) => OpticAxis::InPlane(Vec3::X),
            (Some(("direction", v)), None) => OpticAxis::InPlane(self.direction(v, &f("direction"))?),
            (Some(("radial_center", v)), None) => OpticAxis::Radial(self.vec3(v, &f("radial_center"))?),
            (Some((_, v)), None) => OpticAxis::Crystal(self.direction(v, &f("optic_axis"))?),
        };
        Ok(MaterialKind::Birefringent {
            ior,
            slab: BirefringentSlab {
                thickness_um,
                delta_n,
                axis,
            },
        })
    }

    fn dn_texture(&self, t: &S<RawDnTexture>, field: &str) -> R<DeltaNTexture> {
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
    use crate::scene::{load_str, DeltaN, MaterialKind, OpticAxis, Scene};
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
            MaterialKind::Birefringent { slab, .. } => slab,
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
        let packed = crate::render::gpu_scene::birefringent_table(slab(&s));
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
            .filter(|m| matches!(&m.kind, MaterialKind::Birefringent { slab, .. } if matches!(slab.delta_n, DeltaN::Texture(_))))
            .count();
        assert_eq!(textured, 2);
        assert!(s
            .materials
            .iter()
            .any(|m| matches!(m.kind, MaterialKind::Grating { .. })));
        // Model selection: the retarders need polarization in every mode, ray-optics included.
        for mode in crate::scene::RenderMode::ALL {
            let models = crate::render::models::choose(&s, mode);
            assert!(models.polarization && !models.lambertian_only && !models.coherence_solve);
            assert!(
                models.reasons.iter().any(|r| r.starts_with("reflector, lever retard")),
                "{:?}",
                models.reasons
            );
        }
    }
}
