//! Named CIE illuminants on the grid, normalised to Y = 1 (glint's convention).

use super::data::{parse_csv, A, D65, F};
use super::grid::resample;
use super::table::constant;
use super::xyz::normalised_to_unit_luminance;
use crate::scene::model::SampledSpectrum;
use std::sync::OnceLock;

/// The names [`named`] accepts (case-insensitive).
pub const NAMED_SPECTRA: [&str; 15] = [
    "D65", "A", "E", "F1", "F2", "F3", "F4", "F5", "F6", "F7", "F8", "F9", "F10", "F11", "F12",
];

fn tabulated(text: &'static str) -> SampledSpectrum {
    let t = parse_csv(text, 1).expect("embedded CIE illuminant table is valid");
    normalised_to_unit_luminance(&SampledSpectrum(resample(&t.nm, &t.columns[0])))
}

/// A named illuminant: "D65", "A", "F1".."F12" (CIE tables, linearly interpolated onto the
/// grid; F-series are tabulated at 5 nm) or "E" (equal energy, constant 1). All have Y = 1.
/// Case-insensitive; `None` for an unknown name.
pub fn named(name: &str) -> Option<SampledSpectrum> {
    static D65_S: OnceLock<SampledSpectrum> = OnceLock::new();
    static A_S: OnceLock<SampledSpectrum> = OnceLock::new();
    static F_S: [OnceLock<SampledSpectrum>; 12] = [const { OnceLock::new() }; 12];
    let n = name.trim().to_ascii_uppercase();
    match n.as_str() {
        "E" => Some(constant(1.0)),
        "D65" => Some(D65_S.get_or_init(|| tabulated(D65)).clone()),
        "A" => Some(A_S.get_or_init(|| tabulated(A)).clone()),
        _ => {
            let digits = n.strip_prefix('F')?;
            if digits.is_empty()
                || digits.len() > 2
                || digits.starts_with('0')
                || !digits.bytes().all(|b| b.is_ascii_digit())
            {
                return None;
            }
            let k: usize = digits.parse().ok()?;
            if !(1..=12).contains(&k) {
                return None;
            }
            Some(F_S[k - 1].get_or_init(|| tabulated(F[k - 1])).clone())
        }
    }
}

#[cfg(test)]
#[allow(clippy::excessive_precision, clippy::needless_range_loop)]
mod tests {
    use super::*;
    use crate::scene::model::SPECTRUM_SAMPLES;
    use crate::spectral::spectrum_to_xyz;

    #[test]
    fn all_names_resolve_with_unit_luminance() {
        for name in NAMED_SPECTRA {
            for n in [name.to_string(), name.to_lowercase()] {
                let s = named(&n).unwrap_or_else(|| panic!("{n}"));
                assert_eq!(s.0.len(), SPECTRUM_SAMPLES);
                assert!(s.0.iter().all(|v| v.is_finite() && *v >= 0.0));
                assert!((spectrum_to_xyz(&s)[1] - 1.0).abs() < 1e-6, "{n}");
            }
        }
        for bad in ["", "F0", "F13", "F01", "D50", "FF", "F+1", "F-1", "foo"] {
            assert!(named(bad).is_none(), "{bad}");
        }
    }

    #[test]
    fn d65_xyz_matches_oracle() {
        // Oracle D65 over 380-780 nm relative to the full-range Y_D65:
        // [0.9504138, 0.9999973, 1.0887331]; glint normalises over 380-780, so divide by Y.
        // The oracle's D65 is colour-science's 5 nm table Sprague-interpolated to 1 nm; glint
        // embeds the official CIE 1 nm table (a linear interpolation of the 10 nm values).
        // That difference moves Z by 1.4e-4 (X by 3e-6), hence the per-component tolerance.
        let xyz = spectrum_to_xyz(&named("d65").unwrap());
        let expect = [0.9504138 / 0.9999973, 1.0, 1.0887331 / 0.9999973];
        let tol = [1e-5, 1e-9, 2e-4];
        for k in 0..3 {
            assert!((xyz[k] - expect[k]).abs() < tol[k], "{xyz:?} vs {expect:?}");
        }
        // And the full-range oracle values within the stated truncation error (< 5e-4 rel).
        let full = [0.950467, 1.0, 1.088968];
        for k in 0..3 {
            assert!((xyz[k] / full[k] - 1.0).abs() < 5e-4);
        }
    }

    #[test]
    fn a_and_f_chromaticities() {
        // A: oracle full-range xy = (0.44757, 0.40744); F-series xy from data/README headers.
        let xy = |n: &str| {
            let x = spectrum_to_xyz(&named(n).unwrap());
            let s = x[0] + x[1] + x[2];
            (x[0] / s, x[1] / s)
        };
        let (x, y) = xy("A");
        assert!((x - 0.44757).abs() < 5e-4 && (y - 0.40744).abs() < 5e-4, "{x} {y}");
        for (n, ex, ey) in [("F1", 0.3131, 0.3371), ("F7", 0.3128, 0.3292), ("F11", 0.3805, 0.3769)] {
            let (x, y) = xy(n);
            assert!((x - ex).abs() < 1e-3 && (y - ey).abs() < 1e-3, "{n}: {x} {y}");
        }
    }
}
