//! CIE 1931 2° standard observer colour-matching functions on the grid.

use super::data::{parse_csv, CMF_1931_2DEG};
use super::grid::resample;
use std::sync::OnceLock;

/// x̄, ȳ, z̄ at the 401 grid wavelengths 380..=780 nm (the CIE 1 nm table, verbatim).
pub fn cie_cmf() -> &'static [[f32; 3]] {
    static CMF: OnceLock<Vec<[f32; 3]>> = OnceLock::new();
    CMF.get_or_init(|| {
        let t = parse_csv(CMF_1931_2DEG, 3).expect("embedded CIE CMF table is valid");
        let c: Vec<Vec<f32>> = t.columns.iter().map(|col| resample(&t.nm, col)).collect();
        (0..c[0].len()).map(|i| [c[0][i], c[1][i], c[2][i]]).collect()
    })
}

#[cfg(test)]
#[allow(clippy::excessive_precision, clippy::needless_range_loop)]
mod tests {
    use super::*;
    use crate::scene::model::SPECTRUM_SAMPLES;

    #[test]
    fn spot_values_match_oracle() {
        // /work/shared/oracles/expected/cie_srgb.txt, "CMF spot values".
        let cmf = cie_cmf();
        assert_eq!(cmf.len(), SPECTRUM_SAMPLES);
        let spots: [(usize, [f32; 3]); 7] = [
            (450, [0.336200, 0.038000, 1.772110]),
            (500, [0.004900, 0.323000, 0.272000]),
            (550, [0.433450, 0.994950, 0.008750]),
            (555, [0.512050, 1.000000, 0.005750]),
            (600, [1.062200, 0.631000, 0.000800]),
            (650, [0.283500, 0.107000, 0.000000]),
            (700, [0.011359, 0.004102, 0.000000]),
        ];
        for (nm, v) in spots {
            let c = cmf[nm - 380];
            for k in 0..3 {
                assert!((c[k] - v[k]).abs() < 1e-6, "{nm} nm: {c:?} vs {v:?}");
            }
        }
    }
}
