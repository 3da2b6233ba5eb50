//! The f64 CPU reference of `glsl/bsdf/harvey_shack.glsl` (same formulas and table
//! interpolation), which the Harvey–Shack GPU tests compare against.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::f64::consts::PI;

use glint::bsdf_tables::harvey_shack::{
    fresnel_reflectance, fresnel_transmittance_radiance, phi_max, table_lookup, vacuum_wavenumber, HsSurface,
    SECTION_NT_EXTERIOR, SECTION_NT_INTERIOR, SECTION_TAU_EXTERIOR, SECTION_TAU_INTERIOR,
};

fn cinv(eta: [f64; 2]) -> [f64; 2] {
    let d = eta[0] * eta[0] + eta[1] * eta[1];
    [eta[0] / d, -eta[1] / d]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// CPU reference of `glsl/bsdf/harvey_shack.glsl` (same formulas and table interpolation, in
/// f64). Local frame z = outward normal; ω_o, ω_i point away from the surface; `eta` is the
/// interior index relative to the exterior (complex for a conductor).
#[derive(Clone, Copy, Debug)]
pub struct HsReference<'a> {
    pub surface: HsSurface,
    /// The table of [`harvey_shack_tables`] for this surface.
    pub tables: &'a [f32],
    pub dielectric: bool,
    pub eta: [f64; 2],
    /// M_R = M_T = identity (white furnace; `HS_WHITE_FURNACE` in the GLSL).
    pub unit_fresnel: bool,
}

impl HsReference<'_> {
    /// Index of the medium on the side of a direction (exterior 1, interior Re η).
    fn medium(&self, z: f64) -> f64 {
        if z > 0.0 {
            1.0
        } else {
            self.eta[0]
        }
    }

    /// Relative index η_t/η_i for incidence from the side of a direction.
    fn rel(&self, z: f64) -> [f64; 2] {
        if z > 0.0 {
            self.eta
        } else {
            cinv(self.eta)
        }
    }

    /// α in the exterior medium (`hs_specular_fraction`).
    pub fn specular_fraction(&self, lambda_nm: f64, cos_theta: f64) -> f64 {
        self.surface.alpha(vacuum_wavenumber(lambda_nm), cos_theta.abs())
    }

    /// Total internal reflection of the mean surface for light along w (no refracted partner).
    pub fn tir(&self, w: [f64; 3]) -> bool {
        self.medium(w[2]) * (w[0] * w[0] + w[1] * w[1]).sqrt() >= self.medium(-w[2])
    }

    /// Transmission fraction α_T = exp(−(k_v σ_h (η_i cos θ_i − η_t |cos θ_t|))²) for light incident
    /// along w. Beyond the critical angle (no specular transmission) cos θ_t := 0, the continuous
    /// extension used for the scatter weight 1 − α_T (see glsl/bsdf/harvey_shack.glsl).
    pub fn alpha_t(&self, lambda_nm: f64, w: [f64; 3]) -> f64 {
        let kv = vacuum_wavenumber(lambda_nm);
        let (ei, et) = (self.medium(w[2]), self.medium(-w[2]));
        let mu = w[2].abs();
        let st = ei * (w[0] * w[0] + w[1] * w[1]).sqrt() / et;
        let ct = if st >= 1.0 { 0.0 } else { (1.0 - st * st).sqrt() };
        let x = kv * self.surface.sigma_h_um * (ei * mu - et * ct);
        (-x * x).exp()
    }

    /// Probabilities (p_R, p_T) of the lobe choice at the known direction ω_o.
    pub fn lobe_probabilities(&self, wo: [f64; 3]) -> (f64, f64) {
        if !self.dielectric || (!(self.surface.sigma_h_um > 0.0) && self.tir(wo)) {
            return (1.0, 0.0);
        }
        let f = fresnel_reflectance(wo[2].abs(), self.rel(wo[2]));
        let pt = (1.0 - f).max(0.05);
        (1.0 - pt, pt)
    }

    /// ξ of lobe 0 (R) or 1 (T) at the known direction ω_o.
    pub fn xi(&self, lambda_nm: f64, wo: [f64; 3], lobe: u32) -> f64 {
        let kv = vacuum_wavenumber(lambda_nm);
        let s = &self.surface;
        if !(s.sigma_h_um > 0.0) {
            return 0.0;
        }
        if lobe == 0 {
            let k = self.medium(wo[2]) * kv;
            s.one_minus_alpha(k, wo[2].abs())
                .max(s.one_minus_alpha(k, 1.0).min(0.5))
        } else {
            let (ek, es) = (self.medium(wo[2]), self.medium(-wo[2]));
            let x0 = kv * s.sigma_h_um * (ek - es);
            let floor = (-(-x0 * x0).exp_m1()).min(0.5);
            if self.tir(wo) {
                1.0
            } else {
                (1.0 - self.alpha_t(lambda_nm, wo)).max(floor)
            }
        }
    }

    /// `hs_specular_pmf`.
    pub fn specular_pmf(&self, lambda_nm: f64, wo: [f64; 3], lobe: u32) -> f64 {
        if wo[2] == 0.0 || (!self.dielectric && (wo[2] < 0.0 || lobe != 0)) {
            return 0.0;
        }
        let (pr, pt) = self.lobe_probabilities(wo);
        if lobe == 1 && self.tir(wo) {
            return 0.0;
        }
        (if lobe == 0 { pr } else { pt }) * (1.0 - self.xi(lambda_nm, wo, lobe))
    }

    /// `hs_scatter_eval`: f₀₀ of the scatter lobe (sr⁻¹, no cosine).
    pub fn scatter_eval(&self, lambda_nm: f64, wo: [f64; 3], wi: [f64; 3]) -> f64 {
        if wo[2] == 0.0 || wi[2] == 0.0 {
            return 0.0;
        }
        if !self.dielectric && (wo[2] < 0.0 || wi[2] < 0.0) {
            return 0.0;
        }
        let kv = vacuum_wavenumber(lambda_nm);
        if wo[2] * wi[2] > 0.0 {
            let k = self.medium(wo[2]) * kv;
            let (zx, zy) = (k * (wi[0] + wo[0]), k * (wi[1] + wo[1]));
            let p = self.surface.psd.density(zx * zx + zy * zy);
            let sec = if wo[2] > 0.0 {
                SECTION_TAU_EXTERIOR
            } else {
                SECTION_TAU_INTERIOR
            };
            let tau_o = table_lookup(self.tables, sec, lambda_nm, wo[2].abs());
            let tau_i = table_lookup(self.tables, sec, lambda_nm, wi[2].abs());
            let f = if self.unit_fresnel {
                1.0
            } else {
                let h = [wi[0] + wo[0], wi[1] + wo[1], wi[2] + wo[2]];
                let hl = dot(h, h).sqrt();
                fresnel_reflectance(dot(wi, h).abs() / hl, self.rel(wi[2]))
            };
            tau_o * tau_i * k * k * p * f
        } else {
            let (ei, eo) = (self.medium(wi[2]), self.medium(wo[2]));
            let (zx, zy) = (kv * (ei * wi[0] + eo * wo[0]), kv * (ei * wi[1] + eo * wo[1]));
            let p = self.surface.psd.density(zx * zx + zy * zy);
            let at = self.alpha_t(lambda_nm, wi);
            let sec = if wi[2] > 0.0 {
                SECTION_NT_EXTERIOR
            } else {
                SECTION_NT_INTERIOR
            };
            let nt = table_lookup(self.tables, sec, lambda_nm, wi[2].abs());
            if !(nt > 1e-30) {
                return 0.0;
            }
            let t = if self.unit_fresnel {
                1.0
            } else {
                let mut h = [
                    -(ei * wi[0] + eo * wo[0]),
                    -(ei * wi[1] + eo * wo[1]),
                    -(ei * wi[2] + eo * wo[2]),
                ];
                let hl = dot(h, h).sqrt();
                if hl < 1e-9 {
                    h = [0.0, 0.0, wi[2].signum()];
                } else {
                    h = [h[0] / hl, h[1] / hl, h[2] / hl];
                }
                if dot(h, wi) < 0.0 {
                    h = [-h[0], -h[1], -h[2]];
                }
                let (ci, ct) = (dot(wi, h), -dot(wo, h));
                if ci <= 0.0 || ct <= 0.0 {
                    0.0
                } else {
                    fresnel_transmittance_radiance(ci, self.rel(wi[2]))
                }
            };
            (1.0 - at) * kv * kv * eo * eo * p / nt * t
        }
    }

    /// Density of the scatter lobe given the lobe (no ξ, no R/T choice), known ω_o, sampled ω_i.
    pub fn lobe_pdf(&self, lambda_nm: f64, wo: [f64; 3], wi: [f64; 3]) -> f64 {
        if wo[2] == 0.0 || wi[2] == 0.0 {
            return 0.0;
        }
        let kv = vacuum_wavenumber(lambda_nm);
        let (ek, es) = (self.medium(wo[2]), self.medium(wi[2]));
        let rho_c = kv * ek * (wo[0] * wo[0] + wo[1] * wo[1]).sqrt();
        let rho_r = kv * es;
        let (zx, zy) = (kv * (es * wi[0] + ek * wo[0]), kv * (es * wi[1] + ek * wo[1]));
        let rho2 = zx * zx + zy * zy;
        let pm = phi_max(rho2.sqrt(), rho_c, rho_r);
        let mtr = self.surface.psd.mass_between((rho_c - rho_r).max(0.0), rho_c + rho_r);
        if !(pm > 0.0) || !(mtr > 0.0) {
            return 0.0;
        }
        (PI / pm) * self.surface.psd.density(rho2) * kv * kv * es * es * wi[2].abs() / mtr
    }

    /// `hs_scatter_pdf`: solid-angle pdf including ξ and the R/T choice.
    pub fn scatter_pdf(&self, lambda_nm: f64, wo: [f64; 3], wi: [f64; 3]) -> f64 {
        if wo[2] == 0.0 || wi[2] == 0.0 {
            return 0.0;
        }
        if !self.dielectric && (wo[2] < 0.0 || wi[2] < 0.0) {
            return 0.0;
        }
        let lobe = if wo[2] * wi[2] > 0.0 { 0 } else { 1 };
        let (pr, pt) = self.lobe_probabilities(wo);
        let pl = if lobe == 0 { pr } else { pt };
        pl * self.xi(lambda_nm, wo, lobe) * self.lobe_pdf(lambda_nm, wo, wi)
    }
}
