//! Planck blackbody spectra.

use super::grid::wavelength_nm;
use super::xyz::normalised_to_unit_luminance;
use crate::scene::model::{SampledSpectrum, SPECTRUM_SAMPLES};

const H: f64 = 6.626_070_15e-34; // J s
const C: f64 = 299_792_458.0; // m / s
const KB: f64 = 1.380_649e-23; // J / K

/// Planck spectral radiance B(λ, T) in W·sr⁻¹·m⁻³ (λ in nm, T in K).
pub fn planck_radiance(lambda_nm: f64, kelvin: f64) -> f64 {
    let l = lambda_nm * 1e-9;
    2.0 * H * C * C / l.powi(5) / (H * C / (l * KB * kelvin)).exp_m1()
}

/// ln B(λ, T) up to a constant, robust for any T > 0 (no overflow at low T).
fn ln_planck(lambda_nm: f64, kelvin: f64) -> f64 {
    let l = lambda_nm * 1e-9;
    let x = H * C / (l * KB * kelvin);
    // ln(e^x − 1) = x + ln(1 − e^−x)
    let ln_expm1 = if x > 30.0 {
        x + (-(-x).exp()).ln_1p()
    } else {
        x.exp_m1().ln()
    };
    -5.0 * l.ln() - ln_expm1
}

/// A blackbody at `kelvin`, normalised to Y = 1. Returns the zero spectrum when `kelvin`
/// is not a positive finite number (the scene loader rejects such input first).
pub fn blackbody(kelvin: f32) -> SampledSpectrum {
    let t = kelvin as f64;
    if !(t > 0.0 && t.is_finite()) {
        return SampledSpectrum(vec![0.0; SPECTRUM_SAMPLES]);
    }
    let ln: Vec<f64> = (0..SPECTRUM_SAMPLES)
        .map(|i| ln_planck(wavelength_nm(i) as f64, t))
        .collect();
    let max = ln.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let s = SampledSpectrum(ln.iter().map(|&v| (v - max).exp() as f32).collect());
    normalised_to_unit_luminance(&s)
}

#[cfg(test)]
#[allow(clippy::excessive_precision, clippy::needless_range_loop)]
mod tests {
    use super::*;
    use crate::spectral::{spectrum_to_xyz, xyz_to_linear_srgb};

    fn argmax(s: &SampledSpectrum) -> f32 {
        let i = (0..s.0.len()).max_by(|&a, &b| s.0[a].total_cmp(&s.0[b])).unwrap();
        wavelength_nm(i)
    }

    #[test]
    fn wien_peak() {
        const B: f32 = 2.897_771_955e6; // Wien's constant, nm·K
        for t in [4000.0f32, 5000.0, 6000.0, 7000.0] {
            let peak = argmax(&blackbody(t));
            assert!(
                (peak - B / t).abs() <= 1.0,
                "T = {t}: peak {peak} nm, Wien {} nm",
                B / t
            );
        }
        // Hot: peak below the grid → monotonically decreasing; cold: increasing.
        let hot = blackbody(20000.0);
        assert!(hot.0.windows(2).all(|w| w[1] < w[0]));
        let cold = blackbody(2000.0);
        assert!(cold.0.windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn shape_matches_planck() {
        let s = blackbody(5000.0);
        let r = s.0[200] / s.0[100]; // 580 nm vs 480 nm
        let p = planck_radiance(580.0, 5000.0) / planck_radiance(480.0, 5000.0);
        assert!((r as f64 / p - 1.0).abs() < 1e-5);
    }

    #[test]
    fn unit_luminance_and_oracle_5000k() {
        // Oracle: blackbody 5000 K (Y = 1, 360-830 nm) → XYZ (0.981494, 1, 0.862581),
        // linear sRGB (1.213516, 0.960506, 0.762347). Truncation to 380-780 nm < 1e-3.
        let xyz = spectrum_to_xyz(&blackbody(5000.0));
        let expect = [0.981494, 1.0, 0.862581];
        for k in 0..3 {
            assert!((xyz[k] - expect[k]).abs() < 1e-3, "{xyz:?}");
        }
        let rgb = xyz_to_linear_srgb(xyz.map(|v| v as f32));
        let e = [1.213516, 0.960506, 0.762347];
        for k in 0..3 {
            assert!((rgb[k] - e[k]).abs() < 2e-3, "{rgb:?}");
        }
    }

    #[test]
    fn extreme_temperatures() {
        for t in [1.0f32, 100.0, 1e7] {
            let s = blackbody(t);
            assert!(s.0.iter().all(|v| v.is_finite() && *v >= 0.0), "{t}");
            assert!((spectrum_to_xyz(&s)[1] - 1.0).abs() < 1e-4, "{t}");
        }
        for t in [0.0f32, -5.0, f32::NAN, f32::INFINITY] {
            assert!(blackbody(t).0.iter().all(|&v| v == 0.0));
        }
    }
}
