//! The Harvey–Shack rough surface shared by `rough_conductor`, `rough_dielectric` and
//! `coated_rough` (docs/PHYSICS.md §6.4): its model, its record words and its τ/N_T table.
//!
//! ```toml
//! sigma_h = 0.02                                   # rms height, µm
//! psd = { type = "abc", b = 300.0, c = 2.5 }       # ABC (K-correlation): B µm, C > 1
//! # psd = { type = "gaussian", correlation_length = 2.0 }   # ℓ µm
//! ```

use crate::layout::{self, GpuMaterial};
use crate::scene::error::fmt_num;
use crate::scene::load::{Builder, R};
use crate::scene::raw::{RawPsd, S};
use crate::scene::RenderMode;
use std::ops::Range;

/// Surface power spectral density family of a Harvey–Shack surface (docs/PHYSICS.md §6.4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Psd {
    /// ABC / K-correlation: T = (B/2π)² µm² from Church's correlation parameter B (µm), C > 1.
    Abc { b_um: f32, c: f32 },
    /// Gaussian autocovariance σ_h² exp(−r²/ℓ²) with correlation length ℓ (µm).
    Gaussian { correlation_length_um: f32 },
}

/// A Harvey–Shack rough surface: rms height σ_h (µm) and its PSD.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoughSurface {
    pub sigma_h_um: f32,
    pub psd: Psd,
}

impl RoughSurface {
    /// The record's surface words, and the classical (ray-optics) counterpart: the Beckmann α
    /// of the surface slopes.
    pub fn pack(&self, g: &mut GpuMaterial) {
        g.classical[0] = crate::bsdf_tables::classical::beckmann_alpha(self.sigma_h_um, &self.psd);
        g.surface = match self.psd {
            // T = (B/2π)² µm² (docs/PHYSICS.md §6.4 table).
            Psd::Abc { b_um, c } => [
                self.sigma_h_um,
                layout::PSD_ABC as f32,
                (b_um / std::f32::consts::TAU).powi(2),
                c,
            ],
            Psd::Gaussian { correlation_length_um } => {
                [self.sigma_h_um, layout::PSD_GAUSSIAN as f32, correlation_length_um, 0.0]
            }
        };
        g.disk_radius_max = self.psd.disk_radius_max(DISK_STAND_IN_ERROR) as f32;
    }
}

/// ln Γ(x) for x > 0 (Lanczos, g = 7, 9 terms: ~1e-15 relative).
pub fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x) Γ(1 − x) = π / sin(πx).
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let t = x + 7.5;
    let sum = C[1..]
        .iter()
        .enumerate()
        .fold(C[0], |a, (i, c)| a + c / (x + 1.0 + i as f64));
    0.5 * (std::f64::consts::TAU).ln() + (x + 0.5) * t.ln() - t + sum.ln()
}

/// The largest error the solve's Gaussian stand-in for a distant light's disk may make in a
/// pixel, relative to the highlight's peak (docs/PHYSICS.md §5.3): 1 %.
pub const DISK_STAND_IN_ERROR: f64 = 0.01;

impl Psd {
    /// The lobe p(ζ) as a Gaussian scale mixture over ζ (rad/µm): (weight, per-axis variance)
    /// pairs whose weights sum to 1. A Gaussian PSD is one Gaussian of variance 2/ℓ²; ABC is a
    /// 2D Student-t, ν = C − 1, s² = 1/(Tν): Gamma(t; ν/2, 1) over variance ν s²/(2t), by the
    /// trapezoid rule in u = ln t on 64 nodes (§6.4 partially-coherent form).
    fn scale_mixture(&self) -> Vec<(f64, f64)> {
        match *self {
            Psd::Gaussian {
                correlation_length_um: l,
            } => vec![(1.0, 2.0 / (l as f64 * l as f64))],
            Psd::Abc { b_um, c } => {
                let t_um2 = (b_um as f64 / std::f64::consts::TAU).powi(2);
                let nu = c as f64 - 1.0;
                let s2 = 1.0 / (t_um2 * nu);
                let centre = (nu / 2.0).ln();
                let (u0, u1) = ((-16.0f64).min(centre - 16.0), 4.0f64.max(centre + 4.0));
                let n = 64;
                let du = (u1 - u0) / (n - 1) as f64;
                let ln_gamma = ln_gamma(nu / 2.0);
                (0..n)
                    .map(|i| {
                        let u = u0 + du * i as f64;
                        let t = u.exp();
                        let end = if i == 0 || i == n - 1 { 0.5 } else { 1.0 };
                        // Gamma(t; ν/2, 1) dt = t^(ν/2) e^(−t) / Γ(ν/2) du.
                        let w = end * du * ((nu / 2.0) * u - t - ln_gamma).exp();
                        (w, nu * s2 / (2.0 * t))
                    })
                    .collect()
            }
        }
    }

    /// Relative error, at the centre of a highlight, of the solve's Gaussian stand-in for a
    /// uniform disk of radius `radius_zeta` (rad/µm in ζ): (p ⋆ N(0, R²/4))(0) / (p ⋆ U_R)(0) − 1.
    /// The stand-in has the disk's second moment (C_src = π), is more peaked, and its error is
    /// largest at the centre (checked against the whole profile in the tests).
    pub fn disk_stand_in_error(&self, radius_zeta: f64) -> f64 {
        let r2 = radius_zeta * radius_zeta;
        let (mut gauss, mut disk) = (0.0, 0.0);
        for (w, v) in self.scale_mixture() {
            gauss += w / (std::f64::consts::TAU * (v + r2 / 4.0));
            // P(|σZ| < R) for a 2D Gaussian of per-axis variance v, over the disk's area.
            disk += w * -(-r2 / (2.0 * v)).exp_m1() / (std::f64::consts::PI * r2);
        }
        gauss / disk - 1.0
    }

    /// The largest disk radius (sine of the half angle) whose Gaussian stand-in errs by at most
    /// `bound` at every wavelength of the spectral range: at λ_min (largest k = 2π/λ, so the
    /// largest disk in ζ = k ω_xy; the tangential wavevector, and so ζ, is the same under a coat).
    pub fn disk_radius_max(&self, bound: f64) -> f64 {
        let k = std::f64::consts::TAU / (layout::LAMBDA_MIN as f64 * 1e-3);
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        if self.disk_stand_in_error(k * hi) <= bound {
            return hi;
        }
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if self.disk_stand_in_error(k * mid) <= bound {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }
}

/// The description of a Harvey–Shack `what` (conductor, dielectric) in `mode`.
pub fn describe_rough(what: &str, mode: RenderMode) -> String {
    match mode {
        RenderMode::SampleSolve => {
            format!("Harvey–Shack rough {what} (V4), coherent sampling, partially-coherent solve")
        }
        RenderMode::Coherent => format!("Harvey–Shack rough {what} (V4), coherent"),
        RenderMode::PcSampling => {
            format!("Harvey–Shack rough {what} (V4), partially coherent under the global bound (sampled and evaluated)")
        }
        RenderMode::RayOptics => {
            format!("Beckmann microfacet {what} (classical counterpart of the Harvey–Shack surface)")
        }
    }
}

/// The fields of a Harvey–Shack surface, as written.
pub(crate) struct RawSurface<'r> {
    pub sigma_h: &'r Option<S<f64>>,
    pub psd: &'r Option<S<RawPsd>>,
}

const PSD_TYPES: &str = "abc, gaussian";

impl Builder<'_> {
    /// A surface's `sigma_h` and `psd` (both required) of material `cx`.
    pub(crate) fn rough_surface(&self, raw: RawSurface, cx: &super::parse::KindCx) -> R<RoughSurface> {
        let sigma_h = cx.need(self, raw.sigma_h, "sigma_h", "the rms surface height in µm")?;
        let psd = cx.need(
            self,
            raw.psd,
            "psd",
            "{ type = \"abc\", b, c } or { type = \"gaussian\", correlation_length }",
        )?;
        Ok(RoughSurface {
            sigma_h_um: self.positive(sigma_h, &cx.field("sigma_h"))?,
            psd: self.psd(psd, &cx.field("psd"))?,
        })
    }

    /// A PSD table: its family's fields only (serde reads the union of both).
    pub(crate) fn psd(&self, v: &S<RawPsd>, field: &str) -> R<Psd> {
        let p = v.get_ref();
        let f = |name: &str| format!("{field}.{name}");
        let kind = p.kind.get_ref().as_str();
        let allowed: &[&str] = match kind {
            "abc" => &["b", "c"],
            "gaussian" => &["correlation_length"],
            other => {
                return self.err(
                    p.kind.span(),
                    &f("type"),
                    format!("unknown PSD type `{other}`; expected one of: {PSD_TYPES}"),
                )
            }
        };
        let present: [(&str, Option<Range<usize>>); 3] = [
            ("b", p.b.as_ref().map(|v| v.span())),
            ("c", p.c.as_ref().map(|v| v.span())),
            ("correlation_length", p.correlation_length.as_ref().map(|v| v.span())),
        ];
        let mut takes: Vec<&str> = vec!["type"];
        takes.extend(allowed);
        self.only_allowed(&present, allowed, &takes, &f, kind, "PSD")?;
        let need = |v: Option<&S<f64>>, name: &str, what: &str| -> R<f32> {
            match v {
                Some(v) => self.positive(v, &f(name)),
                None => self.err(
                    p.kind.span(),
                    &f(name),
                    format!("a `{kind}` PSD needs `{name}` ({what})"),
                ),
            }
        };
        if kind == "abc" {
            let b_um = need(p.b.as_ref(), "b", "Church's correlation parameter B in µm")?;
            let c = match &p.c {
                Some(c) => {
                    let x = self.num(c, &f("c"))?;
                    if x <= 1.0 {
                        return self.err(
                            c.span(),
                            &f("c"),
                            format!("must be greater than 1, got {}", fmt_num(x as f64)),
                        );
                    }
                    x
                }
                None => 3.0,
            };
            Ok(Psd::Abc { b_um, c })
        } else {
            let correlation_length_um = need(p.correlation_length.as_ref(), "correlation_length", "in µm")?;
            Ok(Psd::Gaussian { correlation_length_um })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{PI, TAU};

    #[test]
    fn ln_gamma_matches_known_values() {
        for (x, g) in [
            (0.5, PI.sqrt()),
            (1.0, 1.0),
            (1.5, PI.sqrt() / 2.0),
            (5.0, 24.0),
            (0.25, 3.625_609_908_221_908),
        ] {
            assert!((ln_gamma(x) - f64::ln(g)).abs() < 1e-12, "ln Γ({x})");
        }
    }

    /// The lobe p(ζ) of the PSD table (docs/PHYSICS.md §6.4), in closed form.
    fn lobe(psd: &Psd, rho: f64) -> f64 {
        match *psd {
            Psd::Gaussian {
                correlation_length_um: l,
            } => {
                let l = l as f64;
                l * l / (4.0 * PI) * (-l * l * rho * rho / 4.0).exp()
            }
            Psd::Abc { b_um, c } => {
                let (t, c) = ((b_um as f64 / TAU).powi(2), c as f64);
                (c - 1.0) * t / TAU * (1.0 + t * rho * rho).powf(-(c + 1.0) / 2.0)
            }
        }
    }

    /// (p ⋆ U_R)(x) and (p ⋆ N(0, R²/4))(x) at (x, 0), by brute-force polar quadrature of the
    /// closed-form lobe (not the scale mixture the renderer's bound uses).
    fn profiles(psd: &Psd, r: f64, x: f64) -> (f64, f64) {
        let (nr, nphi) = (240, 240);
        let (mut disk, mut gauss) = (0.0, 0.0);
        let s2 = r * r / 4.0;
        let reach = 6.0 * s2.sqrt();
        for i in 0..nr {
            for j in 0..nphi {
                let phi = TAU * (j as f64 + 0.5) / nphi as f64;
                let (c, s) = (phi.cos(), phi.sin());
                let a = r * (i as f64 + 0.5) / nr as f64;
                let (dx, dy) = (x - a * c, -a * s);
                disk += lobe(psd, (dx * dx + dy * dy).sqrt()) * a * (r / nr as f64) * (TAU / nphi as f64);
                let b = reach * (i as f64 + 0.5) / nr as f64;
                let (dx, dy) = (x - b * c, -b * s);
                let n = (-b * b / (2.0 * s2)).exp() / (TAU * s2);
                gauss += lobe(psd, (dx * dx + dy * dy).sqrt()) * n * b * (reach / nr as f64) * (TAU / nphi as f64);
            }
        }
        (disk / (PI * r * r), gauss)
    }

    /// The stand-in's error: the centre value equals the brute-force convolutions', and no
    /// other point of the profile errs more (so the bound holds for every pixel), for a
    /// Gaussian and three ABC lobes near the 1 % bound.
    #[test]
    fn disk_stand_in_error_is_largest_at_the_centre_and_matches_brute_force() {
        let cases = [
            Psd::Gaussian {
                correlation_length_um: 3.0,
            },
            Psd::Abc { b_um: 2.0, c: 1.5 },
            Psd::Abc { b_um: 2.0, c: 3.0 },
            Psd::Abc { b_um: 2.0, c: 6.0 },
        ];
        for psd in cases {
            // The disk where this lobe's error is 3 %: sharp enough for a clear profile.
            let k = TAU / (layout::LAMBDA_MIN as f64 * 1e-3);
            let r = k * psd.disk_radius_max(0.03);
            let centre = psd.disk_stand_in_error(r);
            let (e0, g0) = profiles(&psd, r, 0.0);
            let brute = g0 / e0 - 1.0;
            assert!(
                (brute - centre).abs() < 2e-3 * centre.abs() + 2e-5,
                "{psd:?}: centre error {centre} vs brute force {brute}"
            );
            assert!((centre - 0.03).abs() < 1e-9, "{psd:?}: bisection {centre}");
            let worst = (1..40)
                .map(|i| {
                    let x = r * 3.0 * i as f64 / 40.0;
                    let (e, g) = profiles(&psd, r, x);
                    (g - e).abs() / e0
                })
                .fold(0.0, f64::max);
            println!("{psd:?}: disk radius {r:.4} rad/µm, centre error {centre:.5}, brute {brute:.5}, worst elsewhere {worst:.5}");
            assert!(
                worst <= brute * 1.001,
                "{psd:?}: error {worst} off centre > {brute} at the centre"
            );
        }
    }

    /// For a Gaussian PSD the bound is σ_ζ = √2/ℓ ≥ 1.1498 k R (independently solved from the
    /// Rice integral's closed form at the centre, tools-free): ℓ = 3 µm admits a 1.4208° disk
    /// radius at 380 nm, so a 3° sun is integrated and a 3.0° radius is not.
    #[test]
    fn gaussian_lobe_admits_disks_up_to_its_width() {
        let psd = Psd::Gaussian {
            correlation_length_um: 3.0,
        };
        let r = psd.disk_radius_max(DISK_STAND_IN_ERROR);
        let expected = (1.4208150451672688f64).to_radians().sin();
        assert!((r / expected - 1.0).abs() < 1e-6, "{r} vs {expected}");
        // A sharp lobe (ℓ = 12 µm, ~0.6° rms at 550 nm) under a 3° sun is disk-sampled.
        let sharp = Psd::Gaussian {
            correlation_length_um: 12.0,
        };
        assert!(sharp.disk_radius_max(DISK_STAND_IN_ERROR) < 1.5f64.to_radians().sin());
        // The error grows with the disk.
        let errs: Vec<f64> = [0.01, 0.1, 0.5, 1.0, 2.0]
            .iter()
            .map(|&r| psd.disk_stand_in_error(r))
            .collect();
        assert!(errs.windows(2).all(|w| w[0] < w[1]), "{errs:?}");
    }
}
