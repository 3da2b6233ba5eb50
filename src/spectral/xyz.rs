//! Spectrum → CIE XYZ with glint's normalisation: XYZ = ∫ S cmf dλ / ∫ ȳ dλ over the grid.

use super::cmf::cie_cmf;
use crate::scene::model::SampledSpectrum;

/// Trapezoid weight of grid sample `i` of `n` (the grid step, 1 nm, cancels in the ratio).
fn weight(i: usize, n: usize) -> f64 {
    if i == 0 || i + 1 == n {
        0.5
    } else {
        1.0
    }
}

/// ∫ ȳ dλ over the grid (trapezoid, in units of the grid step).
fn y_integral() -> f64 {
    let cmf = cie_cmf();
    cmf.iter()
        .enumerate()
        .map(|(i, c)| weight(i, cmf.len()) * c[1] as f64)
        .sum()
}

/// CIE XYZ of `s` relative to the equal-energy spectrum: the constant 1 has Y = 1.
/// Trapezoid rule on the 1 nm grid. A spectrum with fewer than 401 samples is integrated
/// over the samples it has (extra samples are ignored).
pub fn spectrum_to_xyz(s: &SampledSpectrum) -> [f64; 3] {
    let cmf = cie_cmf();
    let n = cmf.len();
    let mut xyz = [0.0f64; 3];
    for (i, (&v, c)) in s.0.iter().zip(cmf).enumerate() {
        let w = weight(i, n) * v as f64;
        for k in 0..3 {
            xyz[k] += w * c[k] as f64;
        }
    }
    let norm = y_integral();
    xyz.map(|v| v / norm)
}

/// Y of `s` in glint's convention.
pub fn luminance(s: &SampledSpectrum) -> f64 {
    spectrum_to_xyz(s)[1]
}

/// `s` scaled so that its Y is 1. A spectrum whose Y is zero, negative or not finite is
/// returned unchanged.
pub fn normalised_to_unit_luminance(s: &SampledSpectrum) -> SampledSpectrum {
    let y = luminance(s);
    if !(y > 0.0 && y.is_finite()) {
        return s.clone();
    }
    SampledSpectrum(s.0.iter().map(|&v| (v as f64 / y) as f32).collect())
}

impl SampledSpectrum {
    /// CIE XYZ in glint's convention (see [`spectrum_to_xyz`]).
    pub fn to_xyz(&self) -> [f64; 3] {
        spectrum_to_xyz(self)
    }

    /// Largest sample (−∞ for an empty spectrum).
    pub fn max_value(&self) -> f32 {
        self.0.iter().copied().fold(f32::NEG_INFINITY, f32::max)
    }

    /// Smallest sample (+∞ for an empty spectrum).
    pub fn min_value(&self) -> f32 {
        self.0.iter().copied().fold(f32::INFINITY, f32::min)
    }
}

#[cfg(test)]
#[allow(clippy::excessive_precision, clippy::needless_range_loop)]
mod tests {
    use super::*;
    use crate::spectral::{constant, from_table};

    #[test]
    fn equal_energy_has_unit_luminance() {
        let xyz = spectrum_to_xyz(&constant(1.0));
        assert!((xyz[1] - 1.0).abs() < 1e-12);
        // Oracle (cie_srgb.txt, "Truncation to 380-780"): E over 380-780 nm relative to the
        // full-range ∫ȳ is [0.9999763, 0.9999952, 0.9998684]. glint divides by the
        // 380-780 ∫ȳ instead, i.e. by 0.9999952 of the full-range value.
        let expect = [0.9999763 / 0.9999952, 1.0, 0.9998684 / 0.9999952];
        for k in 0..3 {
            assert!((xyz[k] - expect[k]).abs() < 2e-6, "{xyz:?} vs {expect:?}");
        }
    }

    #[test]
    fn gaussian_matches_oracle() {
        // Oracle: gaussian 530 nm σ = 20 nm, E-relative over 360-830 nm:
        // XYZ = (0.103824, 0.362998, 0.040980). Its tails outside 380-780 are < 1e-12 and
        // the normalisation differs by 4.8e-6 relative, so the numbers agree to ~1e-6.
        let nm: Vec<f32> = (380..=780).map(|l| l as f32).collect();
        let v: Vec<f32> = nm
            .iter()
            .map(|l| (-0.5 * ((l - 530.0) / 20.0f32).powi(2)).exp())
            .collect();
        let xyz = spectrum_to_xyz(&from_table(&nm, &v).unwrap());
        let expect = [0.103824, 0.362998, 0.040980];
        for k in 0..3 {
            assert!((xyz[k] - expect[k]).abs() < 1e-5, "{xyz:?} vs {expect:?}");
        }
    }

    #[test]
    fn normalisation() {
        let s = normalised_to_unit_luminance(&constant(3.0));
        assert!((luminance(&s) - 1.0).abs() < 1e-6);
        assert!(s.0.iter().all(|&v| (v - 1.0).abs() < 1e-6));
        // Zero stays zero rather than becoming NaN.
        assert_eq!(normalised_to_unit_luminance(&constant(0.0)), constant(0.0));
        assert_eq!(constant(2.0).max_value(), 2.0);
        assert_eq!(constant(2.0).min_value(), 2.0);
    }
}
