//! RGB → spectrum uplift for RGB albedos, emission and environment maps (docs/PHYSICS.md §2.3):
//! Smits 1999, the 7-spectrum basis (white, cyan, magenta, yellow, red, green, blue) that the
//! reference implementation uses.
//!
//! **Basis table.** B. Smits, "An RGB-to-Spectrum Conversion for Reflectances", Journal of
//! Graphics Tools 4(4), 11–22 (1999), doi:10.1080/10867651.1999.10487511: one value per basis
//! spectrum for each of 10 bins of 34 nm covering 380–720 nm. The numbers are the paper's
//! table (cross-checked against the copy in colour-science, BSD-3-Clause,
//! `colour/recovery/datasets/smits1999.py`). glint places each value at its bin centre,
//! λᵢ = 397 + 34·i nm (i = 0..9), interpolates linearly between centres and holds the end values
//! outside 397–703 nm (so 703–780 nm repeat the last bin). This continuous reading reproduces
//! saturated sRGB primaries under D65 within 3.5 %; piecewise-constant bins give 5.7 %, and
//! colour-science's placement of the values at 380 + 37.8·i nm gives 10 %.
//! `glsl/spectral/rgb_uplift.glsl` holds the same numbers; a GPU test compares the two.
//!
//! **Algorithm** (Smits 1999): with the smallest component m, the spectrum is m·white plus
//! the two-colour part: e.g. for r ≤ g ≤ b, r·white + (g − r)·cyan + (b − g)·blue. It is
//! linear in rgb within each ordering and positively homogeneous (uplift(s·rgb) = s·uplift(rgb),
//! s ≥ 0), so it serves HDR radiance as well as reflectances. Negative components are clamped
//! to 0 first.
//!
//! * Reflectance ([`rgb_to_spectrum`]): clamped to [0, 1] (the red and cyan basis spectra
//!   slightly exceed 1). Under D65 it reproduces the linear sRGB input within a few per cent.
//! * Emission ([`rgb_to_emission_spectrum`]): uplift(rgb)(λ) · W(λ) with the white
//!   W = [`emission_white`] = D65 scaled so that rgb (1, 1, 1) has luminance Y = 1 exactly
//!   (glint's Y convention, see [`crate::spectral`]): rgb (1, 1, 1) is D65 white of Y = 1.

use super::grid::wavelength_nm;
use super::illuminant::named;
use super::xyz::luminance;
use crate::scene::model::{SampledSpectrum, SPECTRUM_SAMPLES};
use std::sync::OnceLock;

/// Centre of Smits' first bin (nm): the bins are 380–414, 414–448, ..., 686–720 nm.
pub const SMITS_FIRST_CENTRE_NM: f32 = 397.0;
/// Bin width = spacing of the bin centres (nm).
pub const SMITS_STEP_NM: f32 = 34.0;
/// 1 / [`SMITS_STEP_NM`] as the literal the GLSL uses (a multiply is exactly rounded on every
/// Vulkan device, a divide is not).
#[allow(clippy::excessive_precision)]
pub const SMITS_INV_STEP_PER_NM: f32 = 0.029411764705882353;

/// Smits 1999 basis, rows white, cyan, magenta, yellow, red, green, blue; columns the 10
/// bins, placed at their centres 397 + 34·i nm.
pub const SMITS_BASIS: [[f32; 10]; 7] = [
    [
        1.0000, 1.0000, 0.9999, 0.9993, 0.9992, 0.9998, 1.0000, 1.0000, 1.0000, 1.0000,
    ],
    [
        0.9710, 0.9426, 1.0007, 1.0007, 1.0007, 1.0007, 0.1564, 0.0000, 0.0000, 0.0000,
    ],
    [
        1.0000, 1.0000, 0.9685, 0.2229, 0.0000, 0.0458, 0.8369, 1.0000, 1.0000, 0.9959,
    ],
    [
        0.0001, 0.0000, 0.1088, 0.6651, 1.0000, 1.0000, 0.9996, 0.9586, 0.9685, 0.9840,
    ],
    [
        0.1012, 0.0515, 0.0000, 0.0000, 0.0000, 0.0000, 0.8325, 1.0149, 1.0149, 1.0149,
    ],
    [
        0.0000, 0.0000, 0.0273, 0.7937, 1.0000, 0.9418, 0.1719, 0.0000, 0.0000, 0.0025,
    ],
    [
        1.0000, 1.0000, 0.8916, 0.3323, 0.0000, 0.0000, 0.0003, 0.0369, 0.0483, 0.0496,
    ],
];

const WHITE: usize = 0;
const CYAN: usize = 1;
const MAGENTA: usize = 2;
const YELLOW: usize = 3;
const RED: usize = 4;
const GREEN: usize = 5;
const BLUE: usize = 6;

/// The weights of the 7 basis spectra for `rgb` (Smits 1999; negative inputs clamped to 0).
pub fn smits_weights(rgb: [f32; 3]) -> [f32; 7] {
    let [r, g, b] = rgb.map(|c| if c > 0.0 { c } else { 0.0 });
    let mut w = [0.0f32; 7];
    if r <= g && r <= b {
        w[WHITE] = r;
        if g <= b {
            w[CYAN] = g - r;
            w[BLUE] = b - g;
        } else {
            w[CYAN] = b - r;
            w[GREEN] = g - b;
        }
    } else if g <= r && g <= b {
        w[WHITE] = g;
        if r <= b {
            w[MAGENTA] = r - g;
            w[BLUE] = b - r;
        } else {
            w[MAGENTA] = b - g;
            w[RED] = r - b;
        }
    } else {
        w[WHITE] = b;
        if r <= g {
            w[YELLOW] = r - b;
            w[GREEN] = g - r;
        } else {
            w[YELLOW] = g - b;
            w[RED] = r - g;
        }
    }
    w
}

/// The uplifted spectrum of `rgb` at `lambda_nm`, not clamped above (≥ 0 for any input):
/// the host twin of GLSL `rgb_uplift`, in the same f32 arithmetic.
pub fn rgb_uplift(rgb: [f32; 3], lambda_nm: f32) -> f32 {
    let w = smits_weights(rgb);
    let t = ((lambda_nm - SMITS_FIRST_CENTRE_NM) * SMITS_INV_STEP_PER_NM).clamp(0.0, 9.0);
    let t = if t.is_finite() { t } else { 0.0 };
    let i = (t as usize).min(8);
    let f = t - i as f32;
    let mut v = 0.0f32;
    for (wb, basis) in w.iter().zip(&SMITS_BASIS) {
        let a = basis[i];
        v += wb * (a + f * (basis[i + 1] - a));
    }
    v.max(0.0)
}

/// The reflectance spectrum of a linear sRGB albedo on the grid: [`rgb_uplift`] clamped to
/// [0, 1].
pub fn rgb_to_spectrum(rgb: [f32; 3]) -> SampledSpectrum {
    SampledSpectrum(
        (0..SPECTRUM_SAMPLES)
            .map(|i| rgb_uplift(rgb, wavelength_nm(i)).clamp(0.0, 1.0))
            .collect(),
    )
}

/// The white W(λ) of RGB emission: D65 scaled so that uplift(1, 1, 1) · W has Y = 1.
pub fn emission_white() -> SampledSpectrum {
    static W: OnceLock<SampledSpectrum> = OnceLock::new();
    W.get_or_init(|| {
        let d65 = named("D65").expect("D65 is embedded");
        let white = SampledSpectrum(
            (0..SPECTRUM_SAMPLES)
                .map(|i| rgb_uplift([1.0; 3], wavelength_nm(i)) * d65.0[i])
                .collect(),
        );
        let y = luminance(&white);
        SampledSpectrum(d65.0.iter().map(|&v| (v as f64 / y) as f32).collect())
    })
    .clone()
}

/// The emission spectrum of a linear sRGB radiance: uplift(rgb)(λ) · [`emission_white`](λ)
/// (not clamped; rgb (1, 1, 1) gives Y = 1).
pub fn rgb_to_emission_spectrum(rgb: [f32; 3]) -> SampledSpectrum {
    let w = emission_white();
    SampledSpectrum(
        (0..SPECTRUM_SAMPLES)
            .map(|i| rgb_uplift(rgb, wavelength_nm(i)) * w.0[i])
            .collect(),
    )
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;
    use crate::spectral::{spectrum_to_xyz, xyz_to_linear_srgb};

    /// Linear sRGB of a reflectance lit by D65 (Y = 1), in glint's normalisation.
    fn reflected_rgb(s: &SampledSpectrum) -> [f32; 3] {
        let d65 = named("D65").unwrap();
        let lit = SampledSpectrum(s.0.iter().zip(&d65.0).map(|(a, b)| a * b).collect());
        xyz_to_linear_srgb(spectrum_to_xyz(&lit).map(|v| v as f32))
    }

    #[test]
    fn white_is_constant_one() {
        let s = rgb_to_spectrum([1.0; 3]);
        assert!(s.0.iter().all(|v| (v - 1.0).abs() <= 1e-3), "{:?}", s.min_value());
        assert_eq!(rgb_to_spectrum([0.0; 3]), crate::spectral::constant(0.0));
        // Greys are scaled whites.
        let g = rgb_to_spectrum([0.25; 3]);
        assert!(g.0.iter().all(|v| (v - 0.25).abs() <= 3e-4));
    }

    #[test]
    fn round_trip_under_d65() {
        // rgb → reflectance → (× D65) → XYZ → linear sRGB.
        let cases: [[f32; 3]; 14] = [
            [1.0, 1.0, 1.0],
            [0.5, 0.5, 0.5],
            [0.18, 0.18, 0.18],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 1.0, 1.0],
            [1.0, 0.0, 1.0],
            [1.0, 1.0, 0.0],
            [0.8, 0.3, 0.1],
            [0.2, 0.6, 0.4],
            [0.3, 0.3, 0.9],
            [0.9, 0.7, 0.5],
            [0.05, 0.1, 0.02],
        ];
        let mut worst = 0.0f32;
        for rgb in cases {
            let out = reflected_rgb(&rgb_to_spectrum(rgb));
            for k in 0..3 {
                let e = (out[k] - rgb[k]).abs();
                worst = worst.max(e);
                // Absolute error relative to the brightest component.
                let scale = rgb.iter().copied().fold(0.0f32, f32::max);
                assert!(e <= 0.05 * scale, "{rgb:?} → {out:?}");
            }
        }
        eprintln!("worst round-trip error {worst}");
        // Greys to 1e-3.
        for g in [1.0f32, 0.5, 0.18] {
            let out = reflected_rgb(&rgb_to_spectrum([g; 3]));
            assert!(out.iter().all(|c| (c - g).abs() < 1e-3 * g.max(0.1)), "{g}: {out:?}");
        }
    }

    #[test]
    fn reflectance_is_in_unit_range_and_homogeneous() {
        let mut state = 1u32;
        let mut next = || {
            state = state.wrapping_mul(1664525).wrapping_add(1013904223);
            (state >> 8) as f32 / (1u32 << 24) as f32
        };
        for _ in 0..200 {
            let rgb = [next(), next(), next()];
            let s = rgb_to_spectrum(rgb);
            assert!(s.0.iter().all(|v| (0.0..=1.0).contains(v)));
            for l in [380.0f32, 451.3, 555.0, 719.9, 780.0] {
                let a = rgb_uplift(rgb, l);
                let b = rgb_uplift(rgb.map(|c| 4.0 * c), l);
                assert!((b - 4.0 * a).abs() <= 1e-5 * b.max(1.0));
            }
        }
        // Negative components are treated as 0.
        assert_eq!(rgb_uplift([-1.0, 0.0, 0.0], 600.0), 0.0);
        // Outside the first/last bin centres the end values are held.
        assert_eq!(rgb_uplift([1.0, 0.0, 0.0], 780.0), 1.0149);
        assert_eq!(rgb_uplift([1.0, 0.0, 0.0], 720.0), 1.0149);
        assert_eq!(rgb_uplift([0.0, 0.0, 1.0], 380.0), 1.0);
        assert_eq!(rgb_uplift([0.0, 1.0, 0.0], 397.0 + 4.0 * 34.0), 1.0);
        assert!((rgb_uplift([0.0, 1.0, 0.0], 397.0 + 3.5 * 34.0) - 0.5 * (0.7937 + 1.0)).abs() < 1e-6);
    }

    #[test]
    fn emission_white_is_d65_of_unit_luminance() {
        let s = rgb_to_emission_spectrum([1.0; 3]);
        assert!((luminance(&s) - 1.0).abs() < 1e-6);
        let rgb = xyz_to_linear_srgb(spectrum_to_xyz(&s).map(|v| v as f32));
        assert!(rgb.iter().all(|c| (c - 1.0).abs() < 2e-3), "{rgb:?}");
        // HDR values scale linearly, and the round trip holds for emission too.
        let s = rgb_to_emission_spectrum([4.0, 2.0, 0.5]);
        let rgb = xyz_to_linear_srgb(spectrum_to_xyz(&s).map(|v| v as f32));
        for (a, b) in rgb.iter().zip([4.0f32, 2.0, 0.5]) {
            assert!((a - b).abs() < 0.05 * 4.0, "{rgb:?}");
        }
        let d65 = named("D65").unwrap();
        let w = emission_white();
        let ratio = w.0[200] / d65.0[200];
        assert!((ratio - 1.0).abs() < 1e-3, "W is D65 up to a factor ~1: {ratio}");
    }
}

/// The 7 Smits basis spectra on the grid (white, cyan, magenta, yellow, red, green, blue), as
/// uploaded for the GPU's `rgb_uplift`: the basis is piecewise linear between knots at whole
/// nanometres, so linear interpolation on the 1 nm grid reproduces it.
pub fn smits_basis_spectra() -> [SampledSpectrum; 7] {
    let pure: [[f32; 3]; 7] = [
        [1.0, 1.0, 1.0],
        [0.0, 1.0, 1.0],
        [1.0, 0.0, 1.0],
        [1.0, 1.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    pure.map(|rgb| {
        SampledSpectrum(
            (0..SPECTRUM_SAMPLES)
                .map(|i| rgb_uplift(rgb, wavelength_nm(i)))
                .collect(),
        )
    })
}
