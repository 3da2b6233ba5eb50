//! `grating`: a 1D or crossed 2D diffraction grating (docs/PHYSICS.md §6.6): reflective on a
//! conductor or dielectric base, optionally under a smooth dielectric coat, or (`transmissive`)
//! on a dielectric interface, reflecting and transmitting orders. Flat in ray-optics.
//!
//! ```toml
//! [[material]]
//! name = "cd"
//! type = "grating"            # 1D diffraction grating (§6.6): reflective on the base `ior`, or
//!                             # a transmission grating with `transmissive = true` (below)
//! ior = "al"
//! profile = "sinusoidal"      # sinusoidal | rectangular | triangle | sawtooth | sawtooth_falling
//! period = 1.6                # µm, > 0
//! height = 0.1                # µm, >= 0: amplitude (sinusoidal), step, or peak-to-valley
//! duty = 0.5                  # rectangular only, in [0, 1] (default 0.5)
//! direction = [1, 0, 0]       # grating vector: a world direction projected on the surface
//! # radial_center = [0, 0, 0] # or radial about a world point (concentric grooves, CD tracks)
//! coating_ior = 1.58          # optional smooth dielectric overcoat (n >= 1, k = 0; any IOR form):
//!                             # the grating under it, e.g. a CD's polycarbonate (§6.6 in a medium)
//! crossed = { period = 1.2, height = 0.08, profile = "sinusoidal", duty = 0.5, angle = 90 }
//!                             # optional second axis (a crossed 2D grating, e_mn = e_m e_n): ĝ₂ is
//!                             # ĝ₁ turned by `angle` degrees in the tangent plane
//! transmissive = false        # optional; true: the grating lies on a smooth dielectric interface
//!                             # (`ior` with k = 0, e.g. 1.5 or { cauchy = .. }) and reflects AND
//!                             # transmits orders; two faces like "dielectric" (front: the exterior,
//!                             # η = 1; a `coating_ior` coats the front); ray-optics renders the
//!                             # smooth (coated) interface
//! ```
//! Device side: glsl/bsdf/grating*.glsl, coated_grating.glsl, transmission_grating*.glsl.

use super::parse::{KindCx, ParseMaterial};
use super::{pack_ior, MaterialModel, Traits, TRAIT_CROSSED, TRAIT_DELTA_ONLY, TRAIT_DIFFRACTIVE, TRAIT_POLARIZING};
use crate::layout::{self, GpuMaterial};
use crate::scene::absorbs_k;
use crate::scene::load::{Builder, R};
use crate::scene::raw::{Exact, RawCrossedAxis, RawIor, S};
use crate::scene::{Ior, RenderMode, Scene};
use glam::Vec3;

/// Groove profile of a grating (§6.6 table).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GratingProfile {
    Sinusoidal,
    Rectangular,
    Triangle,
    SawtoothRising,
    SawtoothFalling,
}

impl GratingProfile {
    /// The table's profile id (glsl/bsdf/grating.glsl).
    fn id(self) -> u32 {
        match self {
            GratingProfile::Sinusoidal => 0,
            GratingProfile::Rectangular => 1,
            GratingProfile::Triangle => 2,
            GratingProfile::SawtoothRising => 3,
            GratingProfile::SawtoothFalling => 4,
        }
    }
}

/// Where the grating vector ĝ points: a world direction projected onto the surface, or radially
/// away from a world point (concentric grooves, CD tracks).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GratingDirection {
    Along(glam::Vec3),
    Radial(glam::Vec3),
}

#[derive(Clone, Debug, PartialEq)]
pub struct GratingSpec {
    pub profile: GratingProfile,
    pub period_um: f32,
    /// Amplitude (sinusoidal), step (rectangular) or peak-to-valley height, µm.
    pub height_um: f32,
    pub duty: f32,
    pub direction: GratingDirection,
    /// Smooth dielectric overcoat (real IOR ≥ 1 at every λ), e.g. a CD's polycarbonate.
    pub coating: Option<Ior>,
    /// The grating lies on a smooth dielectric interface (real `ior`) and also transmits orders
    /// (glsl/bsdf/transmission_grating.glsl); else it is reflective only.
    pub transmissive: bool,
    /// A second groove axis: a crossed (separable 2D) grating, e_mn = e_m e_n (§6.6).
    pub crossed: Option<CrossedAxis>,
}

/// The second axis of a crossed grating; its grating vector is the first one's turned by
/// `angle_deg` in the tangent plane.
#[derive(Clone, Debug, PartialEq)]
pub struct CrossedAxis {
    pub profile: GratingProfile,
    pub period_um: f32,
    pub height_um: f32,
    pub duty: f32,
    pub angle_deg: f32,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Grating {
    /// The base (reflective) or the interface (transmissive).
    pub ior: Ior,
    pub grating: GratingSpec,
}

impl MaterialModel for Grating {
    fn pack(&self, _scene: &Scene, g: &mut GpuMaterial) {
        let s = &self.grating;
        if s.coating.is_some() {
            g.flags |= layout::MATERIAL_GRATING_COATED;
        }
        if s.crossed.is_some() {
            g.flags |= layout::MATERIAL_GRATING_CROSSED;
        }
        if s.transmissive {
            g.flags |= layout::MATERIAL_GRATING_TRANSMISSIVE;
        }
        pack_ior(g, &self.ior);
    }
    /// The record of layout::grating_record (the crossed axis only for a crossed grating).
    fn tables(&self, _scene: &Scene) -> Vec<f32> {
        use layout::grating_record as w;
        let s = &self.grating;
        let (mode, v) = match s.direction {
            GratingDirection::Along(d) => (0u32, d),
            GratingDirection::Radial(c) => (1u32, c),
        };
        let len = if s.crossed.is_some() {
            w::WORDS
        } else {
            w::CROSSED_PERIOD
        };
        let mut t = vec![0.0f32; len as usize];
        let mut put = |at: u32, values: &[f32]| t[at as usize..][..values.len()].copy_from_slice(values);
        put(w::PROFILE, &[f32::from_bits(s.profile.id())]);
        put(w::PERIOD, &[s.period_um]);
        put(w::HEIGHT, &[s.height_um]);
        put(w::DUTY, &[s.duty]);
        put(w::DIRECTION_MODE, &[f32::from_bits(mode)]);
        put(w::VECTOR, &[v.x, v.y, v.z]);
        put(w::COAT_IOR, &[f32::from_bits(s.coating.as_ref().map_or(0, |c| c.n))]);
        if let Some(c) = &s.crossed {
            let a = c.angle_deg.to_radians();
            put(w::CROSSED_PERIOD, &[c.period_um]);
            put(w::CROSSED_HEIGHT, &[c.height_um]);
            put(w::CROSSED_PROFILE, &[f32::from_bits(c.profile.id())]);
            put(w::CROSSED_DUTY, &[c.duty]);
            put(w::CROSSED_COS, &[a.cos()]);
            put(w::CROSSED_SIN, &[a.sin()]);
        }
        t
    }
    fn describe(&self, mode: RenderMode) -> String {
        let g = &self.grating;
        let base = match (g.transmissive, g.coating.is_some()) {
            (true, false) => "smooth dielectric interface",
            (true, true) => "smooth dielectric interface under its coat",
            (false, true) => "mirror of the grating's base under its coat",
            (false, false) => "mirror of the grating's base",
        };
        if mode == RenderMode::RayOptics {
            return format!("flat {base} (classical: no diffraction orders)");
        }
        let kind = if g.transmissive { "transmission" } else { "reflective" };
        let axes = if g.crossed.is_some() { "crossed (2D) " } else { "" };
        let second = match &g.crossed {
            Some(c) => format!(" × {} µm", c.period_um),
            None => String::new(),
        };
        let coat = if g.coating.is_some() {
            " under a smooth dielectric coat (Fresnel in and out, orders in the medium, TIR-trapped orders \
             dropped)"
        } else {
            ""
        };
        let orders = if mode == RenderMode::PcSampling {
            "Gaussian-widened (the global coherence bound)"
        } else {
            "delta"
        };
        format!(
            "{kind} {axes}{:?} grating, period {} µm{second}{coat}: {orders} diffraction orders (scalar thin \
             phase screen), orders other than (0, 0) dispersive",
            g.profile, g.period_um
        )
    }
    fn summary(&self) -> &'static str {
        "diffraction grating"
    }
    fn traits(&self, _scene: &Scene) -> Traits {
        let crossed = if self.grating.crossed.is_some() {
            TRAIT_CROSSED
        } else {
            0
        };
        // A transmission grating is a dielectric interface, whose m = 0 order refracts.
        let interface = match (self.grating.transmissive, self.ior.dispersive) {
            (false, _) => 0,
            (true, false) => super::TRAIT_ONE_SIDED,
            (true, true) => super::TRAIT_ONE_SIDED | super::TRAIT_DISPERSIVE,
        };
        // A 1D grating's orders are manifold NEE's chains (docs/manifold-nee.md): a reflective
        // one's in reflection chains (docs/PHYSICS.md §4.2), a transmissive one's in refraction
        // chains.
        let caster = match (self.grating.crossed.is_some(), self.grating.transmissive) {
            (true, _) => 0,
            (false, false) => super::TRAIT_MIRROR_CASTER,
            (false, true) => super::TRAIT_MANIFOLD_CASTER,
        };
        Traits(TRAIT_POLARIZING | TRAIT_DELTA_ONLY | TRAIT_DIFFRACTIVE | crossed | interface | caster)
    }
}

/// The `grating` table's fields.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Raw {
    ior: Option<S<RawIor>>,
    profile: Option<S<String>>,
    period: Option<S<f64>>,
    height: Option<S<f64>>,
    duty: Option<S<f64>>,
    direction: Option<S<Exact<f64, 3>>>,
    radial_center: Option<S<Exact<f64, 3>>>,
    coating_ior: Option<S<RawIor>>,
    crossed: Option<S<RawCrossedAxis>>,
    transmissive: Option<S<bool>>,
}

impl ParseMaterial for Grating {
    type Raw = Raw;
    fn parse(b: &mut Builder, raw: Raw, cx: &KindCx) -> R<Self> {
        let f = |name: &str| cx.field(name);
        let ior_raw = cx.need(b, &raw.ior, "ior", "a refractive index")?;
        let ior = b.ior(ior_raw, &f("ior"))?;
        let period = cx.need(b, &raw.period, "period", "the grating period in µm")?;
        let height = cx.need(b, &raw.height, "height", "the groove height in µm")?;
        let profile = b.grating_profile(raw.profile.as_ref(), &f("profile"))?;
        let period_um = b.positive(period, &f("period"))?;
        let height_um = b.non_negative(height, &f("height"))?;
        let duty = b.grating_duty(raw.duty.as_ref(), &f("duty"))?;
        let crossed = match &raw.crossed {
            Some(c) => Some(b.crossed_axis(c.get_ref(), &f("crossed"))?),
            None => None,
        };
        let direction = match (&raw.direction, &raw.radial_center) {
            (Some(_), Some(c)) => {
                return b.err(
                    c.span(),
                    &f("radial_center"),
                    "give `direction` or `radial_center`, not both",
                )
            }
            (Some(d), None) => GratingDirection::Along(b.direction(d, &f("direction"))?),
            (None, Some(c)) => GratingDirection::Radial(b.vec3(c, &f("radial_center"))?),
            (None, None) => GratingDirection::Along(Vec3::X),
        };
        let coating = match &raw.coating_ior {
            Some(v) => {
                let c = b.ior(v, &f("coating_ior"))?;
                let n = &b.spectra[c.n as usize].0;
                let k = &b.spectra[c.k as usize].0;
                if absorbs_k(k) || n.iter().any(|&n| !(n >= 1.0)) {
                    return b.err(
                        v.span(),
                        &f("coating_ior"),
                        "the coat must be a transparent dielectric: n >= 1 and k = 0 over 380-780 nm",
                    );
                }
                Some(c)
            }
            None => None,
        };
        let transmissive = raw.transmissive.as_ref().is_some_and(|b| *b.get_ref());
        // The interface of a transmissive grating must be a transparent dielectric: the
        // transmitted orders travel through it (§6.1, §6.6).
        if transmissive && absorbs_k(&b.spectra[ior.k as usize].0) {
            return b.err(
                ior_raw.span(),
                &f("ior"),
                "a transmissive grating needs a transparent dielectric: k = 0 (<= 1e-4) over 380-780 nm",
            );
        }
        Ok(Grating {
            ior,
            grating: GratingSpec {
                profile,
                period_um,
                height_um,
                duty,
                direction,
                coating,
                crossed,
                transmissive,
            },
        })
    }
}

impl Builder<'_> {
    /// A grating profile name (default sinusoidal).
    pub(crate) fn grating_profile(&self, p: Option<&S<String>>, field: &str) -> R<GratingProfile> {
        Ok(match p.map(|p| (p.get_ref().as_str(), p.span())) {
            None | Some(("sinusoidal", _)) => GratingProfile::Sinusoidal,
            Some(("rectangular", _)) => GratingProfile::Rectangular,
            Some(("triangle", _)) => GratingProfile::Triangle,
            Some(("sawtooth", _)) => GratingProfile::SawtoothRising,
            Some(("sawtooth_falling", _)) => GratingProfile::SawtoothFalling,
            Some((other, span)) => {
                return self.err(
                    span,
                    field,
                    format!(
                        "unknown profile `{other}`; expected one of: sinusoidal, rectangular, triangle, sawtooth, \
                         sawtooth_falling"
                    ),
                )
            }
        })
    }

    /// A crossed grating's second axis (`crossed = { period, height, profile, duty, angle }`);
    /// `field` names the table (`material[i].crossed`).
    pub(crate) fn crossed_axis(&self, c: &RawCrossedAxis, field: &str) -> R<CrossedAxis> {
        let sub = |name: &str| format!("{field}.{name}");
        let angle_deg = match &c.angle {
            Some(a) => {
                let x = self.num(a, &sub("angle"))?;
                if !(x.abs() >= 1.0 && x.abs() <= 179.0) {
                    return self.err(
                        a.span(),
                        &sub("angle"),
                        format!("the axes must not be parallel: |angle| in [1, 179] degrees, got {x}"),
                    );
                }
                x
            }
            None => 90.0,
        };
        Ok(CrossedAxis {
            profile: self.grating_profile(c.profile.as_ref(), &sub("profile"))?,
            period_um: self.positive(&c.period, &sub("period"))?,
            height_um: self.non_negative(&c.height, &sub("height"))?,
            duty: self.grating_duty(c.duty.as_ref(), &sub("duty"))?,
            angle_deg,
        })
    }

    /// A rectangular profile's duty cycle in [0, 1] (default 0.5).
    pub(crate) fn grating_duty(&self, d: Option<&S<f64>>, field: &str) -> R<f32> {
        match d {
            Some(d) => {
                let x = self.num(d, field)?;
                if !(0.0..=1.0).contains(&x) {
                    return self.err(d.span(), field, format!("must be in [0, 1], got {x}"));
                }
                Ok(x)
            }
            None => Ok(0.5),
        }
    }
}
