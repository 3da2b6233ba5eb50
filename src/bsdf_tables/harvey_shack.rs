//! Harvey–Shack rough conductor / dielectric with an ABC or Gaussian surface PSD
//! (docs/PHYSICS.md §6.4, recommended form V4): PSD density p(ζ), radial CDF P(ρ) and its inverse,
//! the specular fraction α(θ), the propagating mass N(θ), the reciprocal factor χ (fixed-point
//! solve) and the table τ = χ √((1 − α)/N) read by `glsl/bsdf/harvey_shack.glsl`, the
//! per-direction normalisation N_T of the rough-dielectric transmission lobe, and a CPU
//! reference evaluation of f₀₀ and the pdf (used by the tests; it mirrors the GLSL code).
//!
//! # Table layout (one flat `Vec<f32>`, read at `GpuMaterial::table_offset` in `spectra`)
//!
//! The table consists of `sections` blocks of [`HS_SECTION_LEN`] = 41 × 64 floats. Within a block,
//! value (l, j) is at `l * 64 + j`, where
//! * l = 0..40 is the vacuum wavelength λ_l = 380 + 10 l nm (interpolated linearly in λ,
//!   clamped outside 380–780 nm), and
//! * j = 0..63 is the node μ_j = 1 − (1 − 0.004) j / 63 of μ = |cos θ| (descending from 1 to 0.004;
//!   interpolated linearly in μ and clamped outside).
//!
//! | block | content | present |
//! |---|---|---|
//! | 0 [`SECTION_TAU_EXTERIOR`] | τ(μ) for reflection in the exterior medium (η = 1, k = k_v) | always |
//! | 1 [`SECTION_TAU_INTERIOR`] | τ(μ) for reflection inside the dielectric (k = n(λ) k_v) | dielectric |
//! | 2 [`SECTION_NT_EXTERIOR`] | N_T(μ_i) for light incident from the exterior (η_i = 1, η_t = n) | dielectric |
//! | 3 [`SECTION_NT_INTERIOR`] | N_T(μ_i) for light incident from the interior (η_i = n, η_t = 1) | dielectric |
//!
//! A conductor table has 1 block (2,624 floats), a dielectric table 4 blocks (10,496 floats).
//! N_T is the PSD mass inside the transmission disk of §6.4 (centre distance ρ_c = k_v η_i sin θ_i,
//! radius ρ_r = k_v η_t); tabulating it keeps the GPU evaluation free of quadrature. It is
//! continuous in μ but has a kink at the critical angle (interior incidence), where the linear
//! interpolation errs most (measured by the unit tests).
//!
//! # Choices within §6.4
//!
//! * The fixed point is solved for the tabulated τ_j itself, with τ interpolated linearly in μ
//!   and clamped exactly as the GPU does ([`HsSurface::solve_chi`]), so the V4 energy condition
//!   holds at every node for the interpolant the renderer uses; χ_j = τ_j/√((1 − α_j)/N_j) agrees
//!   with the oracle's χ table to < 1e-3.
//! * Rough-dielectric transmission beyond the critical angle: there is no specular transmission
//!   (pmf 0, ξ_T = 1), and the scatter weight 1 − α_T uses cos θ_t := 0, the continuous extension
//!   of α_T = exp(−(k_v σ_h (η_i cos θ_i − η_t |cos θ_t|))²). The spec's α_T := 0 would give the
//!   lobe the full weight 1 however smooth the surface (energy gain at total internal reflection
//!   even for σ_h → 0). Even so the separately normalised R and T lobes are not jointly energy
//!   conserving inside the dielectric beyond the critical angle (open, §11 item 7).

// `!(x > 0.0)` is used on purpose: it is also true for NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::layout;
use crate::scene::{Psd, RoughSurface};
use std::f64::consts::PI;

// The table layout is defined once, in src/layout.rs (shared with the kernels).
/// Wavelength nodes of every block: 380, 390, …, 780 nm.
pub const HS_LAMBDA_COUNT: usize = layout::HS_LAMBDA_COUNT as usize;
pub const HS_LAMBDA_MIN_NM: f64 = 380.0;
pub const HS_LAMBDA_STEP_NM: f64 = 10.0;
/// μ = |cos θ| nodes of every block: 1 … HS_MU_MIN, equally spaced.
pub const HS_MU_COUNT: usize = layout::HS_MU_COUNT as usize;
pub const HS_MU_MIN: f64 = layout::HS_MU_MIN;
/// Floats per block.
pub const HS_SECTION_LEN: usize = layout::HS_SECTION_LEN as usize;
pub const SECTION_TAU_EXTERIOR: usize = layout::HS_SECTION_TAU_EXTERIOR as usize;
pub const SECTION_TAU_INTERIOR: usize = layout::HS_SECTION_TAU_INTERIOR as usize;
pub const SECTION_NT_EXTERIOR: usize = layout::HS_SECTION_NT_EXTERIOR as usize;
pub const SECTION_NT_INTERIOR: usize = layout::HS_SECTION_NT_INTERIOR as usize;

/// PSD mass fractions at which every radial quadrature is split (§6.4).
const MASS_BREAKS: [f64; 5] = [0.5, 0.9, 0.99, 0.999, 0.99999];
/// Gauss–Legendre nodes per radial segment of N(θ) and N_T (≥ 32, §6.4).
const N_NODES: usize = 32;
/// Radial × arc nodes per segment of the χ matrix (§6.4: 16 × 16 are enough).
const A_NODES: usize = 16;

/// μ_j of table node j.
pub fn mu_node(j: usize) -> f64 {
    1.0 - (1.0 - HS_MU_MIN) * j as f64 / (HS_MU_COUNT - 1) as f64
}

/// λ_l (nm) of table node l.
pub fn lambda_node(l: usize) -> f64 {
    HS_LAMBDA_MIN_NM + HS_LAMBDA_STEP_NM * l as f64
}

/// Floats returned by [`harvey_shack_tables`].
pub fn harvey_shack_table_len(dielectric: bool) -> usize {
    if dielectric {
        4 * HS_SECTION_LEN
    } else {
        HS_SECTION_LEN
    }
}

/// The normalised PSD over the angular spatial frequency ζ (rad/µm), ∫ p d²ζ = 1 (§6.4 table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PsdModel {
    /// p = (C−1)T/(2π) (1 + Tρ²)^−(C+1)/2, T in µm².
    Abc { t: f64, c: f64 },
    /// p = ℓ²/(4π) e^{−ℓ²ρ²/4}, ℓ in µm.
    Gaussian { l: f64 },
}

impl PsdModel {
    /// From the scene model: T = (B/2π)² for ABC.
    pub fn from_psd(psd: Psd) -> Self {
        match psd {
            Psd::Abc { b_um, c } => PsdModel::Abc {
                t: (b_um as f64 / (2.0 * PI)).powi(2),
                c: c as f64,
            },
            Psd::Gaussian { correlation_length_um } => PsdModel::Gaussian {
                l: correlation_length_um as f64,
            },
        }
    }

    /// p(ζ) at ρ² = |ζ|².
    pub fn density(&self, rho2: f64) -> f64 {
        match *self {
            PsdModel::Abc { t, c } => (c - 1.0) * t / (2.0 * PI) * (-(c + 1.0) / 2.0 * (t * rho2).ln_1p()).exp(),
            PsdModel::Gaussian { l } => l * l / (4.0 * PI) * (-l * l * rho2 / 4.0).exp(),
        }
    }

    /// Radial CDF P(ρ).
    pub fn cdf(&self, rho: f64) -> f64 {
        match *self {
            PsdModel::Abc { t, c } => -((-(c - 1.0) / 2.0) * (t * rho * rho).ln_1p()).exp_m1(),
            PsdModel::Gaussian { l } => -(-l * l * rho * rho / 4.0).exp_m1(),
        }
    }

    /// 1 − P(ρ).
    pub fn survival(&self, rho: f64) -> f64 {
        match *self {
            PsdModel::Abc { t, c } => ((-(c - 1.0) / 2.0) * (t * rho * rho).ln_1p()).exp(),
            PsdModel::Gaussian { l } => (-l * l * rho * rho / 4.0).exp(),
        }
    }

    /// P⁻¹(u), u ∈ [0, 1).
    pub fn inv_cdf(&self, u: f64) -> f64 {
        match *self {
            PsdModel::Abc { t, c } => ((-2.0 / (c - 1.0)) * (-u).ln_1p()).exp_m1().max(0.0).sqrt() / t.sqrt(),
            PsdModel::Gaussian { l } => (-4.0 * (-u).ln_1p()).max(0.0).sqrt() / l,
        }
    }

    /// PSD mass of the annulus ρ_lo ≤ ρ ≤ ρ_hi (the radial range of the sampler, M_tr).
    pub fn mass_between(&self, lo: f64, hi: f64) -> f64 {
        if lo <= 0.0 {
            self.cdf(hi)
        } else {
            (self.survival(lo) - self.survival(hi)).max(0.0)
        }
    }
}

/// Half-angle φ_max(ρ) of the arc of the circle |ζ| = ρ inside the disk |ζ − c| ≤ ρ_r with
/// |c| = ρ_c (§6.4; for reflection ρ_c = k sin θ, ρ_r = k). π when ρ_c = 0 or ρ = 0 (origin inside).
pub fn phi_max(rho: f64, rho_c: f64, rho_r: f64) -> f64 {
    if rho_c <= 0.0 {
        return if rho <= rho_r { PI } else { 0.0 };
    }
    if rho <= 0.0 {
        return if rho_c <= rho_r { PI } else { 0.0 };
    }
    let c = (rho * rho + rho_c * rho_c - rho_r * rho_r) / (2.0 * rho * rho_c);
    c.clamp(-1.0, 1.0).acos()
}

/// Gauss–Legendre nodes and weights on [−1, 1], cached for the sizes used here.
fn gauss_legendre(n: usize) -> std::sync::Arc<Vec<(f64, f64)>> {
    use std::sync::{Arc, Mutex, OnceLock};
    type Nodes = Arc<Vec<(f64, f64)>>;
    static CACHE: OnceLock<Mutex<Vec<(usize, Nodes)>>> = OnceLock::new();
    let cache = CACHE.get_or_init(|| Mutex::new(Vec::new()));
    if let Some((_, v)) = cache.lock().unwrap().iter().find(|(m, _)| *m == n) {
        return v.clone();
    }
    let v = Arc::new(gauss_legendre_nodes(n));
    cache.lock().unwrap().push((n, v.clone()));
    v
}

fn gauss_legendre_nodes(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-15 {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    out
}

/// Appends the nodes (ρ, dρ weight) of ∫_a^b g dρ with ρ = a + (b − a)(1 − cos πt)/2, t ∈ [0, 1]
/// (§6.4: removes the square-root behaviour of φ_max at the segment ends).
fn segment_nodes(a: f64, b: f64, gl: &[(f64, f64)], out: &mut Vec<(f64, f64)>) {
    for &(x, w) in gl {
        let t = 0.5 * (x + 1.0);
        let rho = a + (b - a) * (1.0 - (PI * t).cos()) / 2.0;
        out.push((rho, 0.5 * w * (b - a) * (PI / 2.0) * (PI * t).sin()));
    }
}

/// A Harvey–Shack surface in f64: σ_h (µm) and its PSD.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HsSurface {
    pub sigma_h_um: f64,
    pub psd: PsdModel,
}

/// The χ table of one wavenumber (§6.4).
#[derive(Clone, Debug)]
pub struct ChiSolution {
    /// χ(μ_j), j = 0..63.
    pub chi: Vec<f64>,
    /// τ(μ_j) = χ(μ_j) √((1 − α(μ_j))/N(μ_j)).
    pub tau: Vec<f64>,
    pub iterations: usize,
    /// max_i |χ_i (Aχ)_i − (1 − α_i)|.
    pub residual: f64,
}

impl HsSurface {
    pub fn new(s: &RoughSurface) -> Self {
        HsSurface {
            sigma_h_um: s.sigma_h_um as f64,
            psd: PsdModel::from_psd(s.psd),
        }
    }

    /// α = exp(−(2kσ_h μ)²) at wavenumber k (rad/µm) of the incident medium.
    pub fn alpha(&self, k: f64, mu: f64) -> f64 {
        let x = 2.0 * k * self.sigma_h_um * mu;
        (-x * x).exp()
    }

    /// 1 − α without cancellation.
    pub fn one_minus_alpha(&self, k: f64, mu: f64) -> f64 {
        let x = 2.0 * k * self.sigma_h_um * mu;
        -(-x * x).exp_m1()
    }

    /// Nodes of a radial integral over [lo, hi], split at the PSD mass radii and `breaks`.
    fn radial_nodes(&self, lo: f64, hi: f64, breaks: &[f64], gl: &[(f64, f64)]) -> Vec<(f64, f64)> {
        let mut b = vec![lo, hi];
        for &r in breaks {
            if r > lo && r < hi {
                b.push(r);
            }
        }
        for q in MASS_BREAKS {
            let r = self.psd.inv_cdf(q);
            if r.is_finite() && r > lo && r < hi {
                b.push(r);
            }
        }
        b.sort_by(|x, y| x.partial_cmp(y).unwrap());
        b.dedup_by(|x, y| (*x - *y).abs() <= 1e-12 * hi.abs().max(1e-300));
        let mut out = Vec::with_capacity(gl.len() * b.len());
        for w in b.windows(2) {
            segment_nodes(w[0], w[1], gl, &mut out);
        }
        out
    }

    /// PSD mass inside the disk |ζ − c| ≤ ρ_r, |c| = ρ_c:
    /// [ρ_r > ρ_c] P(ρ_r − ρ_c) + ∫_{|ρ_r−ρ_c|}^{ρ_r+ρ_c} 2 φ_max ρ p dρ (32-point Gauss–Legendre per
    /// segment, split at the PSD radii of mass 0.5 … 0.99999).
    pub fn disk_mass(&self, rho_c: f64, rho_r: f64) -> f64 {
        let inner = if rho_r > rho_c {
            self.psd.cdf(rho_r - rho_c)
        } else {
            0.0
        };
        let (lo, hi) = ((rho_r - rho_c).abs(), rho_r + rho_c);
        if !(hi > lo) {
            return inner;
        }
        let gl = gauss_legendre(N_NODES);
        let ring: f64 = self
            .radial_nodes(lo, hi, &[], &gl)
            .iter()
            .map(|&(r, dr)| 2.0 * phi_max(r, rho_c, rho_r) * r * self.psd.density(r * r) * dr)
            .sum();
        inner + ring
    }

    /// N(θ) at wavenumber k for μ = cos θ: mass of p inside the propagating disk.
    pub fn n_mass(&self, k: f64, mu: f64) -> f64 {
        let s = (1.0 - mu * mu).max(0.0).sqrt();
        self.disk_mass(k * s, k)
    }

    /// N_T(θ_i) of the transmission lobe for light incident from index η_i into η_t (§6.4).
    pub fn n_transmission(&self, k_v: f64, eta_i: f64, eta_t: f64, mu_i: f64) -> f64 {
        let s = (1.0 - mu_i * mu_i).max(0.0).sqrt();
        self.disk_mass(k_v * eta_i * s, k_v * eta_t)
    }

    /// Nodes over the reflection disk of a known direction with cosine μ (azimuth 0):
    /// (cosine of the other direction, weight) with Σ w F = ∫ F p(ζ) d²ζ.
    pub fn disk_nodes(&self, k: f64, mu: f64, n: usize) -> Vec<(f64, f64)> {
        let gl = gauss_legendre(n);
        let s = (1.0 - mu * mu).max(0.0).sqrt();
        let breaks = if s > 0.0 { vec![k * (1.0 - s)] } else { vec![] };
        let mut out = Vec::new();
        for (rho, drho) in self.radial_nodes(0.0, k * (1.0 + s), &breaks, &gl) {
            let pm = phi_max(rho, k * s, k);
            if pm <= 0.0 {
                continue;
            }
            let base = 2.0 * rho * self.psd.density(rho * rho) * drho;
            for &(x, w) in gl.iter() {
                let t = 0.5 * (x + 1.0);
                let psi = pm * (PI * t / 2.0).sin();
                let dpsi = pm * (PI / 2.0) * (PI * t / 2.0).cos() * 0.5 * w;
                let rk = rho / k;
                let s2 = rk * rk + s * s - 2.0 * rk * s * psi.cos();
                out.push(((1.0 - s2).clamp(0.0, 1.0).sqrt(), base * dpsi));
            }
        }
        out
    }

    /// Solves the V4 energy condition at wavenumber k (§6.4) for the table τ_j itself: the
    /// fixed point τ_i ← √(τ_i (1 − α_i)/(Bτ)_i), started from V3 (χ ≡ 1, τ_j = √((1 − α_j)/N_j)),
    /// where (Bτ)_i = ∫_disk(μ_i) τ(μ_o) p d²ζ with τ interpolated linearly in μ and clamped
    /// exactly as the GPU does. So the tabulated τ satisfies τ_i (Bτ)_i = 1 − α_i at every node
    /// under the GPU's interpolation; χ_j = τ_j / √((1 − α_j)/N_j) is reported for comparison
    /// with the oracle (which interpolates χ instead; both agree to < 1e-3).
    pub fn solve_chi(&self, k: f64) -> ChiSolution {
        let j_n = HS_MU_COUNT;
        let mu: Vec<f64> = (0..j_n).map(mu_node).collect();
        let tgt: Vec<f64> = mu.iter().map(|&m| self.one_minus_alpha(k, m)).collect();
        let g: Vec<f64> = (0..j_n)
            .map(|j| {
                let n = self.n_mass(k, mu[j]);
                if n > 1e-300 && tgt[j] > 0.0 {
                    (tgt[j] / n).sqrt()
                } else {
                    0.0
                }
            })
            .collect();
        if !(self.sigma_h_um > 0.0) || g.iter().all(|&x| x == 0.0) {
            return ChiSolution {
                chi: vec![1.0; j_n],
                tau: vec![0.0; j_n],
                iterations: 0,
                residual: 0.0,
            };
        }
        let mut b = vec![vec![0.0f64; j_n]; j_n];
        for i in 0..j_n {
            for (co, w) in self.disk_nodes(k, mu[i], A_NODES) {
                let c = co.clamp(HS_MU_MIN, 1.0);
                let f = (1.0 - c) / (1.0 - HS_MU_MIN) * (j_n - 1) as f64;
                let j0 = (f.floor() as usize).min(j_n - 2);
                let t = f - j0 as f64;
                b[i][j0] += w * (1.0 - t);
                b[i][j0 + 1] += w * t;
            }
        }
        let apply = |x: &[f64]| -> Vec<f64> {
            b.iter()
                .map(|row| row.iter().zip(x).map(|(a, c)| a * c).sum())
                .collect()
        };
        let mut tau = g.clone();
        let mut iterations = 0;
        for it in 1..=1000 {
            iterations = it;
            let bt = apply(&tau);
            let new: Vec<f64> = (0..j_n)
                .map(|i| {
                    if bt[i] > 0.0 && tgt[i] > 0.0 {
                        (tau[i] * tgt[i] / bt[i]).sqrt()
                    } else {
                        0.0
                    }
                })
                .collect();
            let d = (0..j_n)
                .map(|i| (new[i] - tau[i]).abs() / g[i].max(1e-300))
                .fold(0.0, f64::max);
            tau = new;
            if d < 1e-12 {
                break;
            }
        }
        let bt = apply(&tau);
        let residual = (0..j_n).map(|i| (tau[i] * bt[i] - tgt[i]).abs()).fold(0.0, f64::max);
        let chi = (0..j_n).map(|i| if g[i] > 0.0 { tau[i] / g[i] } else { 1.0 }).collect();
        ChiSolution {
            chi,
            tau,
            iterations,
            residual,
        }
    }
}

/// The flat table for `surface` (layout in the module docs): τ for exterior reflection, and for a
/// dielectric also τ for interior reflection and N_T for light from either side. `n_int_at(λ_nm)`
/// is the real interior index (relative to the exterior) at the 10 nm nodes; unused for a conductor.
pub fn harvey_shack_tables(surface: &RoughSurface, n_int_at: impl Fn(f32) -> f32, dielectric: bool) -> Vec<f32> {
    let s = HsSurface::new(surface);
    let n_int: Vec<f64> = (0..HS_LAMBDA_COUNT)
        .map(|l| {
            if dielectric {
                n_int_at(lambda_node(l) as f32) as f64
            } else {
                1.0
            }
        })
        .collect();
    let sections = if dielectric { 4 } else { 1 };
    let mut out = vec![0.0f32; sections * HS_SECTION_LEN];
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
        .clamp(1, HS_LAMBDA_COUNT);
    let one = |l: usize| -> Vec<[f64; HS_MU_COUNT]> {
        let k_v = 2.0 * PI / (lambda_node(l) * 1e-3);
        let mut blocks = Vec::with_capacity(sections);
        let mut b = [0.0; HS_MU_COUNT];
        b.copy_from_slice(&s.solve_chi(k_v).tau);
        blocks.push(b);
        if dielectric {
            let n = n_int[l];
            b.copy_from_slice(&s.solve_chi(n * k_v).tau);
            blocks.push(b);
            for (eta_i, eta_t) in [(1.0, n), (n, 1.0)] {
                for (j, v) in b.iter_mut().enumerate() {
                    *v = s.n_transmission(k_v, eta_i, eta_t, mu_node(j));
                }
                blocks.push(b);
            }
        }
        blocks
    };
    let results: Vec<(usize, Vec<[f64; HS_MU_COUNT]>)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                let one = &one;
                scope.spawn(move || {
                    (t..HS_LAMBDA_COUNT)
                        .step_by(threads)
                        .map(|l| (l, one(l)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles.into_iter().flat_map(|h| h.join().unwrap()).collect()
    });
    for (l, blocks) in results {
        for (sec, b) in blocks.iter().enumerate() {
            for (j, v) in b.iter().enumerate() {
                out[sec * HS_SECTION_LEN + l * HS_MU_COUNT + j] = *v as f32;
            }
        }
    }
    out
}

/// Bilinear table lookup in (λ, μ), clamped, exactly as `hs_table` in the GLSL.
pub fn table_lookup(tables: &[f32], section: usize, lambda_nm: f64, mu: f64) -> f64 {
    let fl = ((lambda_nm - HS_LAMBDA_MIN_NM) / HS_LAMBDA_STEP_NM).clamp(0.0, (HS_LAMBDA_COUNT - 1) as f64);
    let l0 = (fl.floor() as usize).min(HS_LAMBDA_COUNT - 2);
    let tl = fl - l0 as f64;
    let fm = ((1.0 - mu) / (1.0 - HS_MU_MIN) * (HS_MU_COUNT - 1) as f64).clamp(0.0, (HS_MU_COUNT - 1) as f64);
    let j0 = (fm.floor() as usize).min(HS_MU_COUNT - 2);
    let tm = fm - j0 as f64;
    let v = |l: usize, j: usize| tables[section * HS_SECTION_LEN + l * HS_MU_COUNT + j] as f64;
    let a = v(l0, j0) * (1.0 - tm) + v(l0, j0 + 1) * tm;
    let b = v(l0 + 1, j0) * (1.0 - tm) + v(l0 + 1, j0 + 1) * tm;
    a * (1.0 - tl) + b * tl
}

// ----------------------------------------------------------------------------------------------
// Fresnel (docs/PHYSICS.md §3.1–§3.2), unpolarized elements only, for the CPU reference.

#[derive(Clone, Copy, Debug)]
struct Cx {
    re: f64,
    im: f64,
}

impl Cx {
    fn new(re: f64, im: f64) -> Self {
        Cx { re, im }
    }
    fn add(self, o: Cx) -> Cx {
        Cx::new(self.re + o.re, self.im + o.im)
    }
    fn sub(self, o: Cx) -> Cx {
        Cx::new(self.re - o.re, self.im - o.im)
    }
    fn mul(self, o: Cx) -> Cx {
        Cx::new(self.re * o.re - self.im * o.im, self.re * o.im + self.im * o.re)
    }
    fn scale(self, s: f64) -> Cx {
        Cx::new(self.re * s, self.im * s)
    }
    fn conj(self) -> Cx {
        Cx::new(self.re, -self.im)
    }
    fn abs2(self) -> f64 {
        self.re * self.re + self.im * self.im
    }
    fn div(self, o: Cx) -> Cx {
        let d = o.abs2();
        self.mul(o.conj()).scale(1.0 / d)
    }
    fn sqrt(self) -> Cx {
        let r = self.abs2().sqrt();
        if r == 0.0 {
            return Cx::new(0.0, 0.0);
        }
        let t = (0.5 * (r + self.re.abs())).sqrt();
        let u = 0.5 * self.im / t;
        if self.re >= 0.0 {
            Cx::new(t, u)
        } else {
            Cx::new(u.abs(), if self.im < 0.0 { -t } else { t })
        }
    }
}

/// (r_s, r_p, t_s, t_p, c_t) for incidence cosine c_i and relative index η (§3.1).
fn fresnel(ci: f64, eta: Cx) -> (Cx, Cx, Cx, Cx, Cx) {
    let ci = ci.clamp(0.0, 1.0);
    // c_t = q/η with q = η c_t = √(η² − 1 + c_i²) on the decaying branch Im q ≥ 0 (§1.2); a
    // rule on Im c_t would pick c_t ≈ −1 by rounding at normal incidence on a conductor.
    let mut q = eta.mul(eta).add(Cx::new(ci * ci - 1.0, 0.0)).sqrt();
    if q.im < 0.0 {
        q = q.scale(-1.0);
    }
    let ct = q.div(eta);
    let ds = Cx::new(ci, 0.0).add(eta.mul(ct));
    let dp = eta.scale(ci).add(ct);
    if ds.abs2() < 1e-300 || dp.abs2() < 1e-300 {
        let z = Cx::new(0.0, 0.0);
        let o = Cx::new(1.0, 0.0);
        return (z, z, o, o, ct);
    }
    let rs = Cx::new(ci, 0.0).sub(eta.mul(ct)).div(ds);
    let rp = eta.scale(ci).sub(ct).div(dp);
    let ts = Cx::new(2.0 * ci, 0.0).div(ds);
    let tp = Cx::new(2.0 * ci, 0.0).div(dp);
    (rs, rp, ts, tp, ct)
}

/// Unpolarized reflectance ½(R_s + R_p) for relative index η = (n, κ); 1 under TIR.
pub fn fresnel_reflectance(cos_i: f64, eta: [f64; 2]) -> f64 {
    let ci = cos_i.clamp(0.0, 1.0);
    if eta[1] == 0.0 && eta[0] * eta[0] - 1.0 + ci * ci < 0.0 {
        return 1.0;
    }
    let (rs, rp, ..) = fresnel(ci, Cx::new(eta[0], eta[1]));
    (0.5 * (rs.abs2() + rp.abs2())).clamp(0.0, 1.0)
}

/// M_T₀₀ in radiance form (§3.2): (Re η)² · ½(Re(η c_t)|t_s|² + Re(η c_t*)|t_p|²)/c_i; 0 under TIR.
pub fn fresnel_transmittance_radiance(cos_i: f64, eta: [f64; 2]) -> f64 {
    let ci = cos_i.clamp(0.0, 1.0);
    if eta[1] == 0.0 && eta[0] * eta[0] - 1.0 + ci * ci < 0.0 {
        return 0.0;
    }
    if ci <= 0.0 {
        return 0.0;
    }
    let e = Cx::new(eta[0], eta[1]);
    let (_, _, ts, tp, ct) = fresnel(ci, e);
    let fs = e.mul(ct).re.max(0.0);
    let fp = e.mul(ct.conj()).re.max(0.0);
    eta[0] * eta[0] * 0.5 * (fs * ts.abs2() + fp * tp.abs2()) / ci
}

/// 2π / λ (rad/µm) for λ in nm.
pub fn vacuum_wavenumber(lambda_nm: f64) -> f64 {
    2.0 * PI / (lambda_nm * 1e-3)
}

#[cfg(test)]
mod tests {
    use super::*;

    const LAM: f64 = 550.0;

    fn abc(t: f64, c: f64, sig: f64) -> HsSurface {
        HsSurface {
            sigma_h_um: sig,
            psd: PsdModel::Abc { t, c },
        }
    }
    fn gauss(l: f64, sig: f64) -> HsSurface {
        HsSurface {
            sigma_h_um: sig,
            psd: PsdModel::Gaussian { l },
        }
    }
    /// The 8 oracle surfaces of hs_normalisation.py, in its order.
    fn oracle_surfaces() -> Vec<HsSurface> {
        let mut v = Vec::new();
        for p in [
            PsdModel::Abc { t: 0.05, c: 3.0 },
            PsdModel::Abc { t: 1.0, c: 2.2 },
            PsdModel::Gaussian { l: 0.5 },
            PsdModel::Gaussian { l: 3.0 },
        ] {
            for sig in [0.02, 0.1] {
                v.push(HsSurface {
                    sigma_h_um: sig,
                    psd: p,
                });
            }
        }
        v
    }
    /// A RoughSurface whose host model is `s` (T = (B/2π)² ⇒ B = 2π√T).
    fn rough(s: &HsSurface) -> RoughSurface {
        RoughSurface {
            sigma_h_um: s.sigma_h_um as f32,
            psd: match s.psd {
                PsdModel::Abc { t, c } => Psd::Abc {
                    b_um: (2.0 * PI * t.sqrt()) as f32,
                    c: c as f32,
                },
                PsdModel::Gaussian { l } => Psd::Gaussian {
                    correlation_length_um: l as f32,
                },
            },
        }
    }
    /// Conductor tables of the 8 oracle surfaces, built once for all tests.
    fn oracle_tables() -> &'static Vec<Vec<f32>> {
        static T: std::sync::OnceLock<Vec<Vec<f32>>> = std::sync::OnceLock::new();
        T.get_or_init(|| {
            oracle_surfaces()
                .iter()
                .map(|s| harvey_shack_tables(&rough(s), |_| 1.0, false))
                .collect()
        })
    }
    fn dir(theta_deg: f64, phi_deg: f64) -> [f64; 3] {
        let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
        [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]
    }

    #[test]
    fn gauss_legendre_integrates_polynomials() {
        let gl = gauss_legendre(32);
        let s: f64 = gl.iter().map(|(x, w)| w * x.powi(10)).sum();
        assert!((s - 2.0 / 11.0).abs() < 1e-14, "{s}");
        assert!((gl.iter().map(|p| p.1).sum::<f64>() - 2.0).abs() < 1e-13);
    }

    #[test]
    fn psd_is_normalised_and_invertible() {
        for p in [
            PsdModel::Abc { t: 0.05, c: 3.0 },
            PsdModel::Abc { t: 1.0, c: 2.2 },
            PsdModel::Gaussian { l: 0.5 },
            PsdModel::Gaussian { l: 3.0 },
        ] {
            for u in [1e-6, 0.1, 0.5, 0.9, 0.999] {
                let r = p.inv_cdf(u);
                assert!((p.cdf(r) - u).abs() < 1e-12 * u.max(1e-3), "{p:?} {u}");
                assert!((p.cdf(r) + p.survival(r) - 1.0).abs() < 1e-14);
            }
            // ∫ 2π ρ p dρ to the 0.99999 radius = 0.99999
            let s = HsSurface {
                sigma_h_um: 0.1,
                psd: p,
            };
            let r = p.inv_cdf(0.99999);
            let m: f64 = s
                .radial_nodes(0.0, r, &[], &gauss_legendre(32))
                .iter()
                .map(|&(x, d)| 2.0 * PI * x * p.density(x * x) * d)
                .sum();
            assert!((m - 0.99999).abs() < 1e-9, "{p:?}: {m}");
        }
    }

    /// rough_surface_hs.txt §1 (N(wi) and f_V2 columns, 550 nm) and hs_normalisation.txt §1
    /// (α column). f_V2 = (1 − α_i) k² p(ζ)/N(ω_i) checks p and N together.
    #[test]
    fn n_alpha_and_v2_values_match_oracle() {
        let k = vacuum_wavenumber(LAM);
        let n_exp = [
            [0.867116, 0.803095, 0.561321],
            [0.946466, 0.929534, 0.803130],
            [0.999713, 0.967444, 0.657853],
            [1.000000, 1.000000, 0.999369],
        ];
        let s = oracle_surfaces();
        for (i, row) in n_exp.iter().enumerate() {
            for (j, th) in [0.0f64, 30.0, 60.0].iter().enumerate() {
                let n = s[2 * i].n_mass(k, th.to_radians().cos());
                assert!((n - row[j]).abs() < 1.5e-6, "surface {i} θ {th}: N {n} vs {}", row[j]);
            }
        }
        // f_V2 for (θ_i, θ_o, φ_o) = (0,10,0), (30,30,180), (30,40,180), (60,45,90); rows as oracle
        let fv2 = [
            [3.15182e-01, 3.74921e-01, 2.92044e-01, 2.24478e-03],
            [1.66344e+00, 2.53479e+00, 1.97447e+00, 3.21663e-02],
            [3.85863e-01, 3.88707e+00, 4.87413e-01, 4.50755e-04],
            [2.03647e+00, 2.62800e+01, 3.29533e+00, 6.45905e-03],
            [3.82712e-01, 3.89037e-01, 3.29433e-01, 7.49260e-06],
            [2.01985e+00, 2.63022e+00, 2.22725e+00, 1.07365e-04],
            [2.51458e-03, 1.35494e+01, 3.40303e-02, 1.85759e-159],
            [1.32712e-02, 9.16055e+01, 2.30074e-01, 2.66182e-158],
        ];
        let pairs = [
            (0.0, 10.0, 0.0),
            (30.0, 30.0, 180.0),
            (30.0, 40.0, 180.0),
            (60.0, 45.0, 90.0),
        ];
        for (si, surf) in s.iter().enumerate() {
            for (pi, &(ti, to, po)) in pairs.iter().enumerate() {
                let wi = dir(ti, 0.0);
                let wo = dir(to, po);
                let (zx, zy) = (k * (wi[0] + wo[0]), k * (wi[1] + wo[1]));
                let f = surf.one_minus_alpha(k, wi[2]) * k * k * surf.psd.density(zx * zx + zy * zy)
                    / surf.n_mass(k, wi[2]);
                let e = fv2[si][pi];
                assert!((f / e - 1.0).abs() < 2e-5, "surface {si} pair {pi}: {f} vs {e}");
            }
        }
        let alpha = [0.81155, 0.82298, 0.85504, 0.90086, 0.94914, 0.97587, 0.99372, 0.99842];
        for (a, th) in alpha.iter().zip([0.0f64, 15.0, 30.0, 45.0, 60.0, 70.0, 80.0, 85.0]) {
            let v = s[0].alpha(k, th.to_radians().cos());
            assert!((v - a).abs() < 6e-6, "α({th}) = {v} vs {a}");
        }
    }

    /// hs_normalisation.txt §5: χ at every 3rd node, tolerance abs 1e-3 (the oracle's).
    #[test]
    fn chi_tables_match_oracle() {
        let k = vacuum_wavenumber(LAM);
        let expect = [
            (
                abc(0.05, 3.0, 0.1),
                [
                    0.9874, 0.9888, 0.9929, 1.0000, 1.0102, 1.0227, 1.0367, 1.0504, 1.0615, 1.0675, 1.0653, 1.0521,
                    1.0249, 0.9813, 0.9195, 0.8384, 0.7379, 0.6190, 0.4838, 0.3352, 0.1771, 0.0139,
                ],
            ),
            (
                gauss(0.5, 0.1),
                [
                    1.0004, 0.9922, 0.9884, 0.9907, 0.9992, 1.0124, 1.0285, 1.0451, 1.0596, 1.0690, 1.0703, 1.0604,
                    1.0364, 0.9956, 0.9359, 0.8561, 0.7558, 0.6358, 0.4980, 0.3457, 0.1828, 0.0143,
                ],
            ),
        ];
        for (s, chi) in &expect {
            let sol = s.solve_chi(k);
            assert!(
                sol.residual < 1e-10 && sol.iterations < 100,
                "{:?}",
                (sol.residual, sol.iterations)
            );
            for (n, j) in (0..64).step_by(3).enumerate() {
                assert!(
                    (sol.chi[j] - chi[n]).abs() < 1e-3,
                    "{s:?} node {j}: χ {} vs {}",
                    sol.chi[j],
                    chi[n]
                );
            }
        }
    }

    /// White furnace by quadrature (F = 1): α + ∫ f cos dω = 1 with τ interpolated from the
    /// table, on the 8 oracle surfaces, on and off the μ nodes, at a node wavelength and between
    /// two (555 nm). Oracle: hs_normalisation.txt §2 (≤ 2.7e-4 with τ tabulated).
    #[test]
    fn furnace_quadrature_with_tau_table() {
        let mut worst: f64 = 0.0;
        let mut where_ = String::new();
        for (s, tables) in oracle_surfaces().into_iter().zip(oracle_tables()) {
            for lam in [550.0, 555.0, 380.0, 780.0] {
                let k = vacuum_wavenumber(lam);
                for th in [0.0f64, 7.3, 30.0, 44.1, 60.0, 71.7, 80.0, 85.0, 87.5] {
                    let mu = th.to_radians().cos();
                    let tau_k = table_lookup(tables, 0, lam, mu);
                    let sc: f64 = s
                        .disk_nodes(k, mu, 40)
                        .iter()
                        .map(|&(co, w)| w * tau_k * table_lookup(tables, 0, lam, co))
                        .sum();
                    let a = s.alpha(k, mu) + sc;
                    if (a - 1.0).abs() > worst {
                        worst = (a - 1.0).abs();
                        where_ = format!("{s:?} λ {lam} θ {th}");
                    }
                    assert!((a - 1.0).abs() < 1e-3, "{s:?} λ {lam} θ {th}: albedo {a}");
                }
            }
        }
        eprintln!("max |albedo − 1| with τ tables: {worst:.2e} ({where_})");
    }

    #[test]
    fn tables_are_finite_in_the_limits() {
        for (sig, psd) in [
            (0.0, Psd::Abc { b_um: 1.0, c: 3.0 }),
            (
                1e-6,
                Psd::Gaussian {
                    correlation_length_um: 3.0,
                },
            ),
            (10.0, Psd::Abc { b_um: 10.0, c: 1.05 }),
            (
                0.1,
                Psd::Gaussian {
                    correlation_length_um: 50.0,
                },
            ),
            (0.1, Psd::Abc { b_um: 1e-3, c: 9.0 }),
        ] {
            let t = harvey_shack_tables(&RoughSurface { sigma_h_um: sig, psd }, |_| 1.5, true);
            assert_eq!(t.len(), harvey_shack_table_len(true));
            assert!(t.iter().all(|v| v.is_finite() && *v >= 0.0), "σ {sig} {psd:?}");
            if sig == 0.0 {
                assert!(t[..2 * HS_SECTION_LEN].iter().all(|v| *v == 0.0));
            }
        }
    }
}
