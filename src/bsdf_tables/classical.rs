//! Classical (ray-optics mode) counterparts of the wave-optical BSDFs.
//!
//! The ray-optics render mode replaces the Harvey–Shack rough conductor / dielectric
//! (docs/PHYSICS.md §6.4) by a Beckmann microfacet BSDF (`glsl/bsdf/microfacet.glsl`) whose slope
//! distribution has the rms slope of the surface. The host stores that roughness in
//! `GpuMaterial::classical.x`.

use crate::bsdf_tables::harvey_shack::PsdModel;
use crate::scene::Psd;
use std::f64::consts::PI;

/// Smallest and largest Beckmann α handed to the GPU (`glsl/bsdf/microfacet.glsl` is guarded
/// for this range).
pub const BECKMANN_ALPHA_MIN: f32 = 1e-4;
pub const BECKMANN_ALPHA_MAX: f32 = 1.0;

/// Band limit of the ABC slope integral: |ζ| ≤ 2 k̄ with k̄ = 2π / 0.55 µm (rad/µm).
pub const SLOPE_BAND_LIMIT_RAD_PER_UM: f64 = 2.0 * 2.0 * PI / 0.55;

/// Beckmann roughness α of a rough surface (rms height σ_h in µm, PSD of §6.4): the rms slope
///
/// ```text
/// α² = E|∇h|² = σ_h² ∫ |ζ|² p(ζ) d²ζ
/// ```
///
/// (the Beckmann slope density exp(−|s|²/α²)/(πα²) has E|s|² = α²), clamped to
/// [[`BECKMANN_ALPHA_MIN`], [`BECKMANN_ALPHA_MAX`]].
///
/// * Gaussian PSD (autocovariance σ_h² e^{−r²/ℓ²}): ∫ ρ² p d²ζ = 4/ℓ², so α = 2σ_h/ℓ exactly
///   (no band limit: the integral converges, and for ℓ ≳ 0.3 µm the part beyond the band limit
///   below is < 10⁻⁴ of it).
/// * ABC PSD: p ∝ (1 + Tρ²)^−(C+1)/2 makes the integral diverge for C ≤ 3 (and converge only
///   slowly above). It is band-limited to |ζ| ≤ K = 2k̄, k̄ = 2π/0.55 µm: spatial frequencies
///   beyond 2k̄ only diffract light of the visible band into evanescent directions (the
///   propagating disk of any direction lies inside |ζ| ≤ 2k), so they carry no geometric-optics
///   slope. The limit is applied for every C, which keeps α continuous in C. In closed form, with
///   x = Tρ², X = TK², q = (C+1)/2:
///
///   ```text
///   ∫_{|ζ|≤K} ρ² p d²ζ = (C−1)/(2T) · ∫₀^X x (1+x)^−q dx
///                      = (C−1)/(2T) · [E(2−q) − E(1−q)],   E(s) = ((1+X)^s − 1)/s
///   ```
///
///   with E(0) = ln(1+X) (C = 3), evaluated in f64 with `exp_m1` / `ln_1p` so that it is exact
///   to rounding across C = 3.
///
/// σ_h = 0 (or any non-finite result) gives the minimum α.
pub fn beckmann_alpha(sigma_h_um: f32, psd: &Psd) -> f32 {
    let s = sigma_h_um as f64;
    let moment = slope_moment(&PsdModel::from_psd(*psd), SLOPE_BAND_LIMIT_RAD_PER_UM);
    let a = (s * s * moment).sqrt();
    if !a.is_finite() || a <= 0.0 {
        return BECKMANN_ALPHA_MIN;
    }
    (a as f32).clamp(BECKMANN_ALPHA_MIN, BECKMANN_ALPHA_MAX)
}

/// ∫ |ζ|² p(ζ) d²ζ (rad²/µm²): over the whole plane for the Gaussian PSD, over |ζ| ≤ `band`
/// for ABC (see [`beckmann_alpha`]).
pub fn slope_moment(psd: &PsdModel, band: f64) -> f64 {
    match *psd {
        PsdModel::Gaussian { l } => 4.0 / (l * l),
        PsdModel::Abc { t, c } => {
            let big_x = t * band * band;
            let lg = big_x.ln_1p(); // ln(1 + X)
            let q = 0.5 * (c + 1.0);
            // E(s) = ((1+X)^s − 1)/s = expm1(s L)/s, → L for s → 0.
            let e = |s: f64| {
                let sl = s * lg;
                if sl.abs() < 1e-10 {
                    lg * (1.0 + 0.5 * sl)
                } else {
                    sl.exp_m1() / s
                }
            };
            (c - 1.0) / (2.0 * t) * (e(2.0 - q) - e(1.0 - q))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn abc(t: f64, c: f32) -> Psd {
        Psd::Abc {
            b_um: (2.0 * PI * t.sqrt()) as f32,
            c,
        }
    }

    /// ∫_{|ζ|≤K} ρ² p d²ζ by composite Gauss–Legendre (5 points) in u = ln(1 + Tρ²)
    /// (Gaussian: in ρ on [0, K]), 4000 panels.
    fn quadrature(psd: &PsdModel, k: f64) -> f64 {
        const X: [f64; 5] = [
            -0.906_179_845_938_664,
            -0.538_469_310_105_683,
            0.0,
            0.538_469_310_105_683,
            0.906_179_845_938_664,
        ];
        const W: [f64; 5] = [
            0.236_926_885_056_189,
            0.478_628_670_499_366,
            0.568_888_888_888_889,
            0.478_628_670_499_366,
            0.236_926_885_056_189,
        ];
        let n = 4000;
        let (lo, hi, to_rho): (f64, f64, Box<dyn Fn(f64) -> (f64, f64)>) = match *psd {
            PsdModel::Abc { t, .. } => (
                0.0,
                (t * k * k).ln_1p(),
                // ρ² = (e^u − 1)/T, ρ dρ = e^u du/(2T)
                Box::new(move |u: f64| (u.exp_m1() / t, u.exp() / (2.0 * t))),
            ),
            PsdModel::Gaussian { .. } => (0.0, k, Box::new(|r: f64| (r * r, r))),
        };
        let h = (hi - lo) / n as f64;
        let mut sum = 0.0;
        for i in 0..n {
            let a = lo + h * i as f64;
            for (x, w) in X.iter().zip(W) {
                let v = a + 0.5 * h * (x + 1.0);
                let (rho2, jac) = to_rho(v);
                sum += 0.5 * h * w * rho2 * psd.density(rho2) * 2.0 * PI * jac;
            }
        }
        sum
    }

    #[test]
    fn gaussian_psd_gives_two_sigma_over_l() {
        for (s, l) in [(0.02f32, 0.5f32), (0.1, 3.0), (0.05, 1.5), (0.01, 0.25)] {
            let a = beckmann_alpha(
                s,
                &Psd::Gaussian {
                    correlation_length_um: l,
                },
            );
            let e = 2.0 * s as f64 / l as f64;
            assert!((a as f64 / e - 1.0).abs() < 1e-6, "σ {s} ℓ {l}: {a} vs {e}");
        }
        // the closed moment against quadrature over a plane large enough to hold all of it
        let g = PsdModel::Gaussian { l: 0.7 };
        let q = quadrature(&g, 60.0);
        assert!((q / slope_moment(&g, 0.0) - 1.0).abs() < 1e-10, "{q}");
    }

    #[test]
    fn abc_closed_form_matches_quadrature() {
        let k = SLOPE_BAND_LIMIT_RAD_PER_UM;
        for (t, c) in [
            (0.05, 3.0),
            (1.0, 2.2),
            (0.05, 1.5),
            (1e-4, 9.0),
            (4.0, 1.01),
            (0.3, 3.0 + 1e-7),
            (0.3, 3.0 - 1e-7),
            (0.3, 4.5),
        ] {
            let p = PsdModel::Abc { t, c };
            let closed = slope_moment(&p, k);
            let quad = quadrature(&p, k);
            assert!(
                (closed / quad - 1.0).abs() < 1e-9,
                "T {t} C {c}: closed {closed}, quadrature {quad}"
            );
        }
    }

    #[test]
    fn abc_limits() {
        let k = SLOPE_BAND_LIMIT_RAD_PER_UM;
        // C = 3: (1/T)(ln(1+X) − X/(1+X)); continuous across C = 3
        let t = 0.05;
        let x = t * k * k;
        let e3 = (x.ln_1p() - x / (1.0 + x)) / t;
        let p3 = slope_moment(&PsdModel::Abc { t, c: 3.0 }, k);
        assert!((p3 / e3 - 1.0).abs() < 1e-12, "{p3} vs {e3}");
        for dc in [1e-12, 1e-9, 1e-6] {
            let lo = slope_moment(&PsdModel::Abc { t, c: 3.0 - dc }, k);
            let hi = slope_moment(&PsdModel::Abc { t, c: 3.0 + dc }, k);
            assert!((lo / p3 - 1.0).abs() < 10.0 * dc && (hi / p3 - 1.0).abs() < 10.0 * dc);
        }
        // C > 3, infinite band: 2/(T(C−3))
        let (t, c) = (0.2, 5.0);
        let inf = slope_moment(&PsdModel::Abc { t, c }, 1e9);
        assert!((inf / (2.0 / (t * (c - 3.0))) - 1.0).abs() < 1e-9, "{inf}");
        // the scene-level conversion T = (B/2π)²
        let a = beckmann_alpha(0.01, &abc(0.05, 3.0));
        let e = (1e-4 * e3).sqrt();
        assert!((a as f64 / e - 1.0).abs() < 1e-5, "{a} vs {e}");
        // monotone in σ_h, clamped at both ends
        assert_eq!(beckmann_alpha(0.0, &abc(0.05, 3.0)), BECKMANN_ALPHA_MIN);
        assert_eq!(beckmann_alpha(1e-9, &abc(0.05, 3.0)), BECKMANN_ALPHA_MIN);
        assert_eq!(beckmann_alpha(10.0, &abc(1.0, 2.2)), BECKMANN_ALPHA_MAX);
        assert_eq!(
            beckmann_alpha(
                10.0,
                &Psd::Gaussian {
                    correlation_length_um: 0.5
                }
            ),
            BECKMANN_ALPHA_MAX
        );
        assert!(beckmann_alpha(0.02, &abc(1.0, 2.2)) < beckmann_alpha(0.04, &abc(1.0, 2.2)));
    }

    #[test]
    fn oracle_surfaces_alpha() {
        // the 8 oracle surfaces of tests/it/rough/harvey_shack.rs: finite, in range, and printed
        for (name, psd) in [
            ("ABC T=0.05 C=3", abc(0.05, 3.0)),
            ("ABC T=1 C=2.2", abc(1.0, 2.2)),
            (
                "Gauss ℓ=0.5",
                Psd::Gaussian {
                    correlation_length_um: 0.5,
                },
            ),
            (
                "Gauss ℓ=3",
                Psd::Gaussian {
                    correlation_length_um: 3.0,
                },
            ),
        ] {
            for s in [0.02f32, 0.1] {
                let a = beckmann_alpha(s, &psd);
                assert!(a.is_finite() && (BECKMANN_ALPHA_MIN..=BECKMANN_ALPHA_MAX).contains(&a));
                eprintln!("{name} σ_h = {s}: α = {a:.5}");
            }
        }
    }
}
