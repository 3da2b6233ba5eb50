//! Complex refractive indices η̃(λ) = n(λ) + iκ(λ) on the grid (docs/PHYSICS.md §3.3): the embedded
//! optical-constant tables (`data/ior/*.csv`, sources in `data/SOURCES.md`), the Cauchy law and
//! the Sellmeier formula.
//!
//! The tables are `wavelength_nm,n,k` (vacuum wavelength in nm, n and k dimensionless), every
//! 5 nm. They are resampled onto the 1 nm grid by linear interpolation in λ, clamped to the end
//! values outside the table. All tables cover 360–830 nm, so the whole 380–780 nm grid,
//! **except** `tio2_rutile_o` and `tio2_rutile_e` (Devore's formula, 430–830 nm only): below
//! 430 nm they hold their 430 nm value (rutile absorbs below ~410 nm, which the tables do not
//! model). `polycarbonate` and `pmma` are Sellmeier fits extrapolated below 436.8 nm, and
//! `chitin`, `keratin`, `melanin` are Cauchy fits measured over ~400–700 nm (see the CSV
//! headers and `data/SOURCES.md`).

use super::data::parse_csv;
use super::grid::{resample, wavelength_nm};
use crate::scene::model::{SampledSpectrum, SPECTRUM_SAMPLES};
use std::sync::OnceLock;

/// The embedded tables: (name, CSV text). Names are the file stems.
const TABLES: [(&str, &str); 24] = [
    ("ag", include_str!("data/ior/ag.csv")),
    ("al", include_str!("data/ior/al.csv")),
    ("au", include_str!("data/ior/au.csv")),
    ("cr", include_str!("data/ior/cr.csv")),
    ("cu", include_str!("data/ior/cu.csv")),
    ("fe", include_str!("data/ior/fe.csv")),
    ("ni", include_str!("data/ior/ni.csv")),
    ("pt", include_str!("data/ior/pt.csv")),
    ("ti", include_str!("data/ior/ti.csv")),
    ("cu2o", include_str!("data/ior/cu2o.csv")),
    ("cuo", include_str!("data/ior/cuo.csv")),
    ("tio2", include_str!("data/ior/tio2.csv")),
    ("tio2_rutile_o", include_str!("data/ior/tio2_rutile_o.csv")),
    ("tio2_rutile_e", include_str!("data/ior/tio2_rutile_e.csv")),
    ("bk7", include_str!("data/ior/bk7.csv")),
    ("sio2", include_str!("data/ior/sio2.csv")),
    ("mgf2", include_str!("data/ior/mgf2.csv")),
    ("mgf2_e", include_str!("data/ior/mgf2_e.csv")),
    ("pmma", include_str!("data/ior/pmma.csv")),
    ("polycarbonate", include_str!("data/ior/polycarbonate.csv")),
    ("water", include_str!("data/ior/water.csv")),
    ("chitin", include_str!("data/ior/chitin.csv")),
    ("keratin", include_str!("data/ior/keratin.csv")),
    ("melanin", include_str!("data/ior/melanin.csv")),
];

/// The names [`named_ior`] accepts (case-insensitive): metals `ag al au cr cu fe ni pt ti`,
/// oxides `cu2o cuo tio2 tio2_rutile_o tio2_rutile_e`, dielectrics `bk7` (SCHOTT N-BK7),
/// `sio2` (fused silica), `mgf2` (ordinary ray), `mgf2_e`, `pmma`, `polycarbonate`, `water`,
/// and the biological `chitin`, `keratin`, `melanin`.
pub const IOR_NAMES: [&str; 24] = {
    let mut names = [""; 24];
    let mut i = 0;
    while i < 24 {
        names[i] = TABLES[i].0;
        i += 1;
    }
    names
};

/// `(n, k)` of the named material on the grid (see the module docs for the interpolation),
/// or `None` for an unknown name. Case-insensitive; surrounding whitespace is ignored.
pub fn named_ior(name: &str) -> Option<(SampledSpectrum, SampledSpectrum)> {
    static CACHE: [OnceLock<(SampledSpectrum, SampledSpectrum)>; 24] = [const { OnceLock::new() }; 24];
    let key = name.trim().to_ascii_lowercase();
    let i = TABLES.iter().position(|(n, _)| *n == key)?;
    Some(
        CACHE[i]
            .get_or_init(|| {
                let t = parse_csv(TABLES[i].1, 2).expect("embedded IOR table is valid");
                (
                    SampledSpectrum(resample(&t.nm, &t.columns[0])),
                    SampledSpectrum(resample(&t.nm, &t.columns[1])),
                )
            })
            .clone(),
    )
}

/// Cauchy's law η(λ) = A + B/λ² with λ in µm and B in µm² (docs/PHYSICS.md §3.3).
pub fn cauchy(a: f32, b_um2: f32) -> SampledSpectrum {
    SampledSpectrum(
        (0..SPECTRUM_SAMPLES)
            .map(|i| {
                let l = wavelength_nm(i) as f64 * 1e-3;
                (a as f64 + b_um2 as f64 / (l * l)) as f32
            })
            .collect(),
    )
}

/// The Sellmeier formula n²(λ) = 1 + Σᵢ Bᵢ λ² / (λ² − Cᵢ) with λ in µm and Cᵢ in µm².
/// Where n² ≤ 0 or is not finite (a pole λ² = Cᵢ on the grid) the sample is NaN; callers that
/// take user coefficients must check (the scene loader does).
pub fn sellmeier(b: [f32; 3], c_um2: [f32; 3]) -> SampledSpectrum {
    SampledSpectrum(
        (0..SPECTRUM_SAMPLES)
            .map(|i| {
                let l2 = (wavelength_nm(i) as f64 * 1e-3).powi(2);
                let n2 = 1.0 + (0..3).map(|j| b[j] as f64 * l2 / (l2 - c_um2[j] as f64)).sum::<f64>();
                if n2 > 0.0 && n2.is_finite() {
                    n2.sqrt() as f32
                } else {
                    f32::NAN
                }
            })
            .collect(),
    )
}

/// Whether `n` varies over the grid by more than 1e-6 relative (max − min > 1e-6 · max |n|):
/// refraction through it is then a dispersive delta (docs/PHYSICS.md §2.2).
pub fn is_dispersive(n: &SampledSpectrum) -> bool {
    let (lo, hi) = (n.min_value(), n.max_value());
    let scale = lo.abs().max(hi.abs());
    (hi - lo) as f64 > 1e-6 * scale as f64
}

#[cfg(test)]
#[allow(clippy::excessive_precision)]
mod tests {
    use super::*;
    use crate::spectral::eval;

    #[test]
    fn every_table_loads_and_is_physical() {
        for name in IOR_NAMES {
            for n in [name.to_string(), name.to_ascii_uppercase(), format!(" {name} ")] {
                let (nn, kk) = named_ior(&n).unwrap_or_else(|| panic!("{n}"));
                assert_eq!(nn.0.len(), SPECTRUM_SAMPLES);
                assert_eq!(kk.0.len(), SPECTRUM_SAMPLES);
                assert!(nn.0.iter().all(|v| v.is_finite() && *v > 0.0), "{name}");
                assert!(kk.0.iter().all(|v| v.is_finite() && *v >= 0.0), "{name}");
                assert!(is_dispersive(&nn), "{name}: tabulated n should vary");
            }
        }
        for bad in ["", "gold", "a u", "bk8", "au.csv"] {
            assert!(named_ior(bad).is_none(), "{bad}");
        }
    }

    #[test]
    fn gold_at_550nm() {
        // The embedded gold table is Johnson & Christy 1972, sampled at 5 nm; its 550 nm row
        // is 0.424149 + 2.47205i (data/README: 0.424, 2.472). docs/PHYSICS.md §3.2 quotes
        // 0.2917 + 2.3914i, which is Babar & Weaver 2015 — a different dataset that is not
        // shipped; the two differ by 0.13 in n (docs/how-it-works.md "Design decisions" notes that films differ there).
        let (n, k) = named_ior("au").unwrap();
        assert!((eval(&n, 550.0) - 0.424149).abs() < 1e-6);
        assert!((eval(&k, 550.0) - 2.47205).abs() < 1e-5);
        // Grid samples between table rows are linear interpolations: 552 nm.
        let expect_n = 0.424149 + 0.4 * (0.403254 - 0.424149);
        assert!((eval(&n, 552.0) - expect_n).abs() < 1e-6);
        // And k is within 4 % of the Babar & Weaver value quoted in docs/PHYSICS.md §3.2.
        assert!((eval(&k, 550.0) / 2.3914 - 1.0).abs() < 0.04);
    }

    #[test]
    fn other_550nm_values_match_the_data_readme() {
        let cases = [
            ("ag", 0.060, 3.597),
            ("cu", 1.007, 2.582),
            ("al", 1.015, 6.627),
            ("cr", 3.181, 3.329),
            ("ti", 2.542, 3.435),
            ("sio2", 1.4599, 0.0),
            ("bk7", 1.5185, 7.2e-9),
            ("water", 1.3330, 2.0e-9),
            ("pmma", 1.4926, 0.0),
            ("polycarbonate", 1.5892, 0.0),
        ];
        for (name, en, ek) in cases {
            let (n, k) = named_ior(name).unwrap();
            assert!((eval(&n, 550.0) - en).abs() < 1.5e-3, "{name} n");
            assert!((eval(&k, 550.0) - ek).abs() < 1.5e-3, "{name} k");
        }
    }

    #[test]
    fn rutile_is_clamped_below_430nm() {
        let (n, _) = named_ior("tio2_rutile_o").unwrap();
        assert!((eval(&n, 430.0) - 2.8717).abs() < 1e-5);
        assert_eq!(eval(&n, 380.0), eval(&n, 430.0));
    }

    #[test]
    fn cauchy_prism() {
        // docs/PHYSICS.md §3.3: B = 0.005 µm², η(550 nm) = 1.2 ⇒ A = 1.18347107.
        let s = cauchy(1.18347107, 0.005);
        assert!((eval(&s, 550.0) - 1.2).abs() < 1e-6, "{}", eval(&s, 550.0));
        assert!(is_dispersive(&s));
        assert!(eval(&s, 400.0) > eval(&s, 700.0));
        assert!(!is_dispersive(&cauchy(1.5, 0.0)));
        assert_eq!(cauchy(1.5, 0.0), crate::spectral::constant(1.5));
    }

    #[test]
    fn bk7_sellmeier_matches_table() {
        // SCHOTT N-BK7 catalog coefficients (C in µm²).
        let s = sellmeier(
            [1.03961212, 0.231792344, 1.01046945],
            [0.00600069867, 0.0200179144, 103.560653],
        );
        let (table, _) = named_ior("BK7").unwrap();
        // The table is the same formula sampled every 5 nm; the 1 nm grid interpolates it
        // linearly, so between rows the two differ by the curvature term only (< 1e-5).
        let worst =
            s.0.iter()
                .zip(&table.0)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0f32, f32::max);
        assert!(worst < 2e-5, "worst |Δn| = {worst}");
        assert!((eval(&s, 550.0) - 1.51852).abs() < 1e-5);
    }

    #[test]
    fn sellmeier_pole_is_nan() {
        // C = 0.25 µm² puts a pole at λ = 500 nm, on the grid.
        let s = sellmeier([1.0, 0.0, 0.0], [0.25, 0.0, 0.0]);
        assert!(s.0[120].is_nan());
        // Just below the pole λ² − C < 0 and n² = 1 + Bλ²/(λ² − C) < 0: also NaN.
        assert!(s.0[119].is_nan());
        assert!(s.0[0].is_nan());
        assert!(s.0[121] > 1.0 && s.0[400].is_finite());
    }
}
