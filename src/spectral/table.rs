//! Spectra from user tables and constants.

use super::grid::resample;
use crate::scene::model::{SampledSpectrum, SPECTRUM_SAMPLES};

/// The constant spectrum `v` at every grid wavelength.
pub fn constant(v: f32) -> SampledSpectrum {
    SampledSpectrum(vec![v; SPECTRUM_SAMPLES])
}

/// A spectrum from a table of `(nm, value)` pairs: linear interpolation between the points,
/// clamped to the first/last value outside the table.
///
/// Errors: different lengths, fewer than 2 points, wavelengths not strictly increasing,
/// any non-finite wavelength or value.
pub fn from_table(nm: &[f32], values: &[f32]) -> Result<SampledSpectrum, String> {
    if nm.len() != values.len() {
        return Err(format!(
            "`nm` has {} entries but `values` has {}; they must have the same length",
            nm.len(),
            values.len()
        ));
    }
    if nm.len() < 2 {
        return Err(format!("a spectrum table needs at least 2 points, found {}", nm.len()));
    }
    if let Some(i) = nm.iter().position(|x| !x.is_finite()) {
        return Err(format!("nm[{i}] = {} is not a finite number", nm[i]));
    }
    if let Some(i) = values.iter().position(|x| !x.is_finite()) {
        return Err(format!("values[{i}] = {} is not a finite number", values[i]));
    }
    if let Some(i) = nm.windows(2).position(|w| w[1] <= w[0]) {
        return Err(format!(
            "wavelengths must be strictly increasing, but nm[{}] = {} follows nm[{i}] = {}",
            i + 1,
            nm[i + 1],
            nm[i]
        ));
    }
    Ok(SampledSpectrum(resample(nm, values)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_clamps() {
        let s = from_table(&[400.0, 500.0, 600.0], &[0.0, 1.0, 0.5]).unwrap();
        assert_eq!(s.0.len(), SPECTRUM_SAMPLES);
        assert_eq!(s.0[0], 0.0); // 380 nm: clamped to the first value
        assert_eq!(s.0[20], 0.0); // 400 nm
        assert!((s.0[70] - 0.5).abs() < 1e-6); // 450 nm
        assert_eq!(s.0[120], 1.0); // 500 nm
        assert!((s.0[170] - 0.75).abs() < 1e-6); // 550 nm
        assert_eq!(s.0[400], 0.5); // 780 nm: clamped to the last value
    }

    #[test]
    fn table_errors() {
        let e = from_table(&[400.0, 500.0], &[1.0]).unwrap_err();
        assert!(e.contains("same length"), "{e}");
        let e = from_table(&[400.0], &[1.0]).unwrap_err();
        assert!(e.contains("at least 2 points"), "{e}");
        let e = from_table(&[], &[]).unwrap_err();
        assert!(e.contains("at least 2 points"), "{e}");
        let e = from_table(&[400.0, 400.0], &[1.0, 2.0]).unwrap_err();
        assert!(e.contains("strictly increasing"), "{e}");
        let e = from_table(&[500.0, 400.0], &[1.0, 2.0]).unwrap_err();
        assert!(e.contains("strictly increasing"), "{e}");
        let e = from_table(&[400.0, 500.0], &[1.0, f32::NAN]).unwrap_err();
        assert!(e.contains("values[1]") && e.contains("finite"), "{e}");
        let e = from_table(&[400.0, f32::INFINITY], &[1.0, 2.0]).unwrap_err();
        assert!(e.contains("nm[1]") && e.contains("finite"), "{e}");
    }

    #[test]
    fn constant_is_constant() {
        let c = constant(0.25);
        assert_eq!(c.0.len(), SPECTRUM_SAMPLES);
        assert!(c.0.iter().all(|&v| v == 0.25));
    }
}
