//! `polarizer`: an ideal thin polarizing sheet (docs/PHYSICS.md §3.4, §6.10): light crosses it
//! undeviated, with the Mueller matrix of a linear diattenuating retarder whose axis lies in
//! the sheet — a linear polarizer (`cross_transmittance = 0`, the default), a wave plate
//! (`cross_transmittance = transmittance`, `retardance` δ), or anything between. No
//! reflection, no refraction, air on both sides; the same model in every mode. Mitsuba's
//! `polarizer` and `retarder`.
//!
//! ```toml
//! [[material]]
//! name = "sheet"
//! type = "polarizer"
//! axis = [1, 0, 0]           # the transmission (polarizer) or fast (wave plate) axis: a world
//!                            #   direction, projected onto the sheet at each point
//! transmittance = 1.0        # intensity transmittance of light polarized along the axis, [0, 1]
//! cross_transmittance = 0.0  # ... and across it, [0, 1] (0: an ideal polarizer)
//! retardance = 0.0           # degrees: the across component's phase lag (90: a quarter-wave plate)
//! ```
//! Tilted incidence follows Korger et al. 2013 (as Mitsuba does): the absorbing (slow) axis is
//! the in-sheet direction ⟂ `axis`, projected onto the plane ⟂ the ray.
//! Device side: glsl/bsdf/polarizer.glsl.

use super::parse::{KindCx, ParseMaterial};
use super::{MaterialModel, Traits, TRAIT_DELTA_ONLY, TRAIT_POLARIZING, TRAIT_RETARDER};
use crate::layout::{polarizer_record as w, GpuMaterial};
use crate::scene::load::{Builder, R};
use crate::scene::raw::{Exact, S};
use crate::scene::{RenderMode, Scene};
use glam::Vec3;

#[derive(Clone, Debug, PartialEq)]
pub struct Polarizer {
    /// Transmission (fast) axis, a unit world direction projected onto the sheet.
    pub axis: Vec3,
    /// Intensity transmittance along the axis.
    pub transmittance: f32,
    /// Intensity transmittance across the axis.
    pub cross_transmittance: f32,
    /// Phase lag of the across component, radians.
    pub retardance: f32,
}

impl Polarizer {
    /// What the sheet is, in words.
    pub fn element(&self) -> &'static str {
        if self.cross_transmittance == 0.0 {
            "linear polarizer"
        } else if self.cross_transmittance == self.transmittance && self.retardance != 0.0 {
            "wave plate"
        } else if self.retardance == 0.0 && self.cross_transmittance == self.transmittance {
            "neutral filter"
        } else {
            "linear diattenuating retarder"
        }
    }

    /// The record of layout::polarizer_record.
    pub fn table(&self) -> Vec<f32> {
        let mut t = vec![0.0f32; w::WORDS as usize];
        t[w::AXIS as usize..w::AXIS as usize + 3].copy_from_slice(&self.axis.to_array());
        t[w::TRANSMITTANCE as usize] = self.transmittance;
        t[w::CROSS_TRANSMITTANCE as usize] = self.cross_transmittance;
        t[w::RETARDANCE as usize] = self.retardance;
        t
    }
}

impl MaterialModel for Polarizer {
    fn pack(&self, _scene: &Scene, _g: &mut GpuMaterial) {}
    fn tables(&self, _scene: &Scene) -> Vec<f32> {
        self.table()
    }
    fn describe(&self, _mode: RenderMode) -> String {
        format!(
            "polarizing sheet ({}: T∥ = {}, T⊥ = {}, δ = {}°), undeviated delta transmission; the same in every mode",
            self.element(),
            self.transmittance,
            self.cross_transmittance,
            self.retardance.to_degrees()
        )
    }
    fn summary(&self) -> &'static str {
        "polarizer"
    }
    fn traits(&self, _scene: &Scene) -> Traits {
        let retarder = if self.retardance != 0.0 && self.cross_transmittance > 0.0 {
            TRAIT_RETARDER
        } else {
            0
        };
        Traits(TRAIT_POLARIZING | TRAIT_DELTA_ONLY | super::TRAIT_THIN_SHEET | retarder)
    }
}

/// The `polarizer` table's fields.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Raw {
    axis: Option<S<Exact<f64, 3>>>,
    transmittance: Option<S<f64>>,
    cross_transmittance: Option<S<f64>>,
    retardance: Option<S<f64>>,
}

impl ParseMaterial for Polarizer {
    type Raw = Raw;
    fn parse(b: &mut Builder, raw: Raw, cx: &KindCx) -> R<Self> {
        let axis = cx.need(b, &raw.axis, "axis", "the transmission axis, a world direction")?;
        let axis = b.direction(axis, &cx.field("axis"))?;
        let fraction = |b: &Builder, v: &Option<S<f64>>, name: &str, default: f32| -> R<f32> {
            let Some(v) = v else { return Ok(default) };
            let x = b.num(v, &cx.field(name))?;
            if !(0.0..=1.0).contains(&x) {
                return b.err(v.span(), &cx.field(name), format!("must be in [0, 1], got {x}"));
            }
            Ok(x)
        };
        let transmittance = fraction(b, &raw.transmittance, "transmittance", 1.0)?;
        let cross_transmittance = fraction(b, &raw.cross_transmittance, "cross_transmittance", 0.0)?;
        let retardance = match &raw.retardance {
            Some(v) => b.num(v, &cx.field("retardance"))?.to_radians(),
            None => 0.0,
        };
        Ok(Polarizer {
            axis,
            transmittance,
            cross_transmittance,
            retardance,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sheet's Mueller matrix (row-major, f64) for light crossing it along `d` (unit) with its
    /// Stokes frame x̂ = `x` (unit, ⟂ d; ŷ = d × x̂) at a point of normal `n` where the projected
    /// axis is `axis` (unit, in the sheet): the host twin of glsl/bsdf/polarizer.glsl, for tests.
    fn mueller(p: &Polarizer, d: Vec3, x: Vec3, n: Vec3, axis: Vec3) -> [[f64; 4]; 4] {
        let (d, x) = (d.as_dvec3(), x.as_dvec3());
        let absorbing = n.as_dvec3().cross(axis.as_dvec3());
        let a = (absorbing - absorbing.dot(d) * d).normalize_or_zero();
        let t = d.cross(a);
        let t = if t == glam::DVec3::ZERO { x } else { t };
        // Angle ψ from x̂ to the element's axis, counter-clockwise about d.
        let psi = t.dot(d.cross(x)).atan2(t.dot(x));
        let (tp, tc, delta) = (
            p.transmittance as f64,
            p.cross_transmittance as f64,
            p.retardance as f64,
        );
        let (a_, b_) = (0.5 * (tp + tc), 0.5 * (tp - tc));
        let (c_, s_) = ((tp * tc).sqrt() * delta.cos(), -(tp * tc).sqrt() * delta.sin());
        // In the element's frame: [[A, B, 0, 0], [B, A, 0, 0], [0, 0, C, S], [0, 0, −S, C]].
        let e = [
            [a_, b_, 0.0, 0.0],
            [b_, a_, 0.0, 0.0],
            [0.0, 0.0, c_, s_],
            [0.0, 0.0, -s_, c_],
        ];
        let rot = |psi: f64| {
            let (c, s) = ((2.0 * psi).cos(), (2.0 * psi).sin());
            [
                [1.0, 0.0, 0.0, 0.0],
                [0.0, c, s, 0.0],
                [0.0, -s, c, 0.0],
                [0.0, 0.0, 0.0, 1.0],
            ]
        };
        let mul = |a: [[f64; 4]; 4], b: [[f64; 4]; 4]| {
            let mut m = [[0.0; 4]; 4];
            for (i, row) in m.iter_mut().enumerate() {
                for (j, v) in row.iter_mut().enumerate() {
                    *v = (0..4).map(|k| a[i][k] * b[k][j]).sum();
                }
            }
            m
        };
        // Into the element's frame (x̂ → axis: R(ψ)), through it, back (R(−ψ)).
        mul(rot(-psi), mul(e, rot(psi)))
    }
    use crate::scene::{load_str, MaterialKind};
    use std::path::Path;

    fn load(material: &str) -> Result<Polarizer, String> {
        let text = format!(
            "[camera]\nposition = [0, 0, 3]\nlook_at = [0, 0, 0]\nfov = 40\nresolution = [8, 8]\n\
             [[material]]\nname = \"sheet\"\ntype = \"polarizer\"\n{material}\n\
             [[shape]]\ntype = \"quad\"\nsize = [1, 1]\nmaterial = \"sheet\"\n\
             [[light]]\ntype = \"environment\"\nradiance = 1.0\n"
        );
        let s = load_str(&text, Path::new("t.toml")).map_err(|e| e.to_string())?;
        match &s.materials[0].kind {
            MaterialKind::Polarizer(p) => Ok(p.clone()),
            k => panic!("{k:?}"),
        }
    }

    #[test]
    fn reads_every_field_and_names_the_element() {
        let p = load("axis = [0, 2, 0]").unwrap();
        assert_eq!(
            (p.axis, p.transmittance, p.cross_transmittance, p.retardance),
            (Vec3::Y, 1.0, 0.0, 0.0)
        );
        assert_eq!(p.element(), "linear polarizer");
        let q = load("axis = [1, 0, 0]\ntransmittance = 0.9\ncross_transmittance = 0.9\nretardance = 90").unwrap();
        assert_eq!(q.element(), "wave plate");
        assert!((q.retardance - std::f32::consts::FRAC_PI_2).abs() < 1e-6);
        assert_eq!(q.table(), vec![1.0, 0.0, 0.0, 0.9, 0.9, q.retardance]);
    }

    #[test]
    fn errors_name_file_position_and_field() {
        for (body, field, what) in [
            ("transmittance = 1.0", "material[0].axis", "needs `axis`"),
            ("axis = [0, 0, 0]", "material[0].axis", "zero"),
            (
                "axis = [1, 0, 0]\ntransmittance = 1.5",
                "material[0].transmittance",
                "[0, 1]",
            ),
            (
                "axis = [1, 0, 0]\ncross_transmittance = -0.1",
                "material[0].cross_transmittance",
                "[0, 1]",
            ),
            ("axis = [1, 0, 0]\nior = 1.5", "material[0].ior", "not a field"),
            ("axis = [1, 0]", "material[0].axis", "3"),
        ] {
            let e = load(body).err().unwrap_or_else(|| panic!("accepted {body}"));
            let prefix_ok = e.starts_with("t.toml:") && e.split(':').nth(1).is_some_and(|l| l.parse::<u32>().is_ok());
            assert!(prefix_ok && e.contains(field) && e.contains(what), "{body}: {e}");
        }
    }

    /// Malus's law and a quarter-wave plate, in a frame turned against the axis.
    #[test]
    fn host_mueller_is_malus_and_a_quarter_wave_plate() {
        let n = Vec3::Z;
        let d = -Vec3::Z;
        let x = Vec3::X;
        let pol = Polarizer {
            axis: Vec3::X,
            transmittance: 1.0,
            cross_transmittance: 0.0,
            retardance: 0.0,
        };
        for deg in [0.0f32, 30.0, 45.0, 90.0] {
            let axis = Vec3::new(deg.to_radians().cos(), deg.to_radians().sin(), 0.0);
            let m = mueller(&pol, d, x, n, axis);
            // x-polarized light (1, 1, 0, 0): cos² of the angle between x̂ and the axis.
            let out = m[0][0] + m[0][1];
            assert!(
                (out - (deg as f64).to_radians().cos().powi(2)).abs() < 1e-6,
                "{deg}: {out}"
            );
        }
        let qwp = Polarizer {
            axis: Vec3::X,
            transmittance: 1.0,
            cross_transmittance: 1.0,
            retardance: std::f32::consts::FRAC_PI_2,
        };
        // Fast axis at 45° to x̂ in the frame (x̂, d × x̂): x-linear light becomes circular,
        // (1, 1, 0, 0) → (1, 0, 0, −1) as polar/retarder.glsl's linear_retarder(π/4, π/2).
        let axis = d.cross(x).normalize() * 0.5f32.sqrt() + x * 0.5f32.sqrt();
        let m = mueller(&qwp, d, x, n, axis);
        let s: Vec<f64> = (0..4).map(|i| m[i][0] + m[i][1]).collect();
        assert!(
            (s[0] - 1.0).abs() < 1e-6 && s[1].abs() < 1e-6 && s[2].abs() < 1e-6 && (s[3] + 1.0).abs() < 1e-6,
            "{s:?}"
        );
    }
}
