//! The renderer's wavelength grid (380..=780 nm, 1 nm) and interpolation onto it.

use crate::scene::model::{SampledSpectrum, LAMBDA_MAX_NM, LAMBDA_MIN_NM, SPECTRUM_SAMPLES};

/// Grid spacing in nm (1 nm).
pub const STEP_NM: f32 = (LAMBDA_MAX_NM - LAMBDA_MIN_NM) / (SPECTRUM_SAMPLES as f32 - 1.0);

/// Wavelength of grid sample `i` in nm.
pub fn wavelength_nm(i: usize) -> f32 {
    LAMBDA_MIN_NM + i as f32 * STEP_NM
}

/// Linear interpolation of `(nm, values)` at `x`, clamped to the edge values outside.
/// Requires `nm` strictly increasing and the same length as `values` (not checked here;
/// empty input gives 0).
pub(crate) fn interp(nm: &[f32], values: &[f32], x: f64) -> f64 {
    let n = nm.len().min(values.len());
    if n == 0 {
        return 0.0;
    }
    if x <= nm[0] as f64 {
        return values[0] as f64;
    }
    if x >= nm[n - 1] as f64 {
        return values[n - 1] as f64;
    }
    // First index with nm[j] > x; then nm[j-1] <= x < nm[j].
    let j = nm[..n].partition_point(|&l| (l as f64) <= x).clamp(1, n - 1);
    let (x0, x1) = (nm[j - 1] as f64, nm[j] as f64);
    let (y0, y1) = (values[j - 1] as f64, values[j] as f64);
    let t = (x - x0) / (x1 - x0);
    y0 + t * (y1 - y0)
}

/// Resample a (validated) table onto the grid.
pub(crate) fn resample(nm: &[f32], values: &[f32]) -> Vec<f32> {
    (0..SPECTRUM_SAMPLES)
        .map(|i| interp(nm, values, wavelength_nm(i) as f64) as f32)
        .collect()
}

/// Value of a grid spectrum at wavelength `nm` (linear interpolation, clamped at the ends).
pub fn eval(s: &SampledSpectrum, nm: f32) -> f32 {
    let n = s.0.len();
    if n == 0 {
        return 0.0;
    }
    let x = ((nm - LAMBDA_MIN_NM) / STEP_NM).clamp(0.0, (n - 1) as f32);
    if !x.is_finite() {
        return s.0[0];
    }
    let i = (x.floor() as usize).min(n - 1);
    let t = x - i as f32;
    match s.0.get(i + 1) {
        Some(&b) => s.0[i] + t * (b - s.0[i]),
        None => s.0[i],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_ends() {
        assert_eq!(STEP_NM, 1.0);
        assert_eq!(wavelength_nm(0), 380.0);
        assert_eq!(wavelength_nm(SPECTRUM_SAMPLES - 1), 780.0);
    }

    #[test]
    fn interp_and_eval() {
        let nm = [400.0, 500.0];
        let v = [1.0, 3.0];
        assert_eq!(interp(&nm, &v, 300.0), 1.0);
        assert_eq!(interp(&nm, &v, 450.0), 2.0);
        assert_eq!(interp(&nm, &v, 900.0), 3.0);
        let s = SampledSpectrum(resample(&nm, &v));
        assert!((eval(&s, 450.5) - 2.01).abs() < 1e-6);
        assert_eq!(eval(&s, 100.0), 1.0);
        assert_eq!(eval(&s, 1000.0), 3.0);
        assert_eq!(eval(&s, f32::NAN), 1.0);
    }
}
