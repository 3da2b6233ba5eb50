//! The `birefringent` material (PHYSICS.md §6.7): validation of its fields.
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
            DeltaN::Texture(t) => t.texels.iter().fold(0.0f32, |a, v| a.max((v * t.scale).abs())),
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
        let sub = |n: &str| format!("{field}.{n}");
        let rel = r.path.get_ref();
        let path = self.source.parent().unwrap_or(Path::new(".")).join(rel);
        let (width, height, texels) =
            crate::scene::texture::read_gray_texture(&path).map_err(|e| self.cx.at(r.path.span(), sub("path"), e))?;
        let origin = self.vec3(&r.origin, &sub("origin"))?;
        let u = self.vec3(&r.u, &sub("u"))?;
        let v = self.vec3(&r.v, &sub("v"))?;
        if !(u.cross(v).length() > 1e-12 * u.length_squared().max(v.length_squared())) || u.length() == 0.0 {
            return self.err(r.v.span(), &sub("v"), "`u` and `v` must be non-zero and not parallel");
        }
        let scale = self.num(&r.scale, &sub("scale"))?;
        if let Some(x) = texels.iter().find(|x| (**x * scale).abs() >= 1.0) {
            return self.err(
                r.scale.span(),
                &sub("scale"),
                format!("|Δn| = |scale × texel| must be below 1, got {}", x * scale),
            );
        }
        Ok(DeltaNTexture {
            path,
            width,
            height,
            texels,
            origin,
            u,
            v,
            scale,
        })
    }
}
