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
