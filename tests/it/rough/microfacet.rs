//! Beckmann microfacet rough conductor / dielectric (glsl/bsdf/microfacet.glsl), the classical
//! counterpart of Harvey–Shack for the ray-optics mode: chi-square goodness of fit of the
//! visible-normal sampler against mf_pdf, white furnace (single-scattering Smith energy loss),
//! reciprocity, values against an f64 reference of the same formulas, and finiteness in the
//! limits (grazing and normal incidence, tiny α).
//!
//! Test kernel: glsl/tests/microfacet.comp (variant `furnace`: MF_WHITE_FURNACE, i.e. the
//! conductor's Fresnel matrix is the identity and the dielectric keeps only the scalar power
//! split F : 1 − F).
use crate::common;
use crate::common::kernel::MaterialKernels;
use common::chi_square::{self, SphereGrid};
use glint::bsdf_tables::harvey_shack as hs;
use glint::layout::{self, GpuMaterial};
use std::f64::consts::PI;

/// Gold at 550 nm (docs/PHYSICS.md §3.2).
const GOLD: [f32; 2] = [0.2917, 2.3914];
const GLASS: [f32; 2] = [1.5, 0.0];
/// Material indices in the materials buffer.
const CONDUCTOR: usize = 0;
const DIELECTRIC: usize = 1;

fn dir(theta_deg: f64, phi_deg: f64) -> [f64; 3] {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]
}

fn below(v: [f64; 3]) -> [f64; 3] {
    [v[0], v[1], -v[2]]
}

fn f3(v: [f64; 3]) -> [f32; 3] {
    [v[0] as f32, v[1] as f32, v[2] as f32]
}

fn d3(v: [f32; 3]) -> [f64; 3] {
    [v[0] as f64, v[1] as f64, v[2] as f64]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn close(a: f64, b: f64, rel: f64, abs: f64) -> bool {
    (a - b).abs() <= rel * b.abs() + abs
}

/// Deterministic xorshift for test directions.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform direction on the hemisphere of sign `side`.
    fn hemisphere(&mut self, side: f64) -> [f64; 3] {
        let z = self.next().max(1e-3);
        let p = 2.0 * PI * self.next();
        let r = (1.0 - z * z).sqrt();
        [r * p.cos(), r * p.sin(), side * z]
    }
}

// ---------------------------------------------------------------------------------------------
// f64 reference of the same formulas

fn reference(mat: usize, eta: [f32; 2], alpha: f32) -> Reference {
    Reference {
        dielectric: mat == DIELECTRIC,
        eta: [eta[0] as f64, eta[1] as f64],
        alpha: alpha as f64,
    }
}

struct Reference {
    dielectric: bool,
    eta: [f64; 2],
    alpha: f64,
}

impl Reference {
    fn medium(&self, z: f64) -> f64 {
        if z > 0.0 {
            1.0
        } else {
            self.eta[0]
        }
    }
    fn rel_eta(&self, z: f64) -> [f64; 2] {
        if z > 0.0 {
            self.eta
        } else {
            let d = self.eta[0] * self.eta[0] + self.eta[1] * self.eta[1];
            [self.eta[0] / d, -self.eta[1] / d]
        }
    }
    fn d(&self, h: [f64; 3]) -> f64 {
        if h[2] <= 0.0 {
            return 0.0;
        }
        let (c2, a2) = (h[2] * h[2], self.alpha * self.alpha);
        let t2 = (h[0] * h[0] + h[1] * h[1]) / c2;
        (-t2 / a2).exp() / (PI * a2 * c2 * c2)
    }
    fn lambda(&self, w: [f64; 3]) -> f64 {
        let s = (w[0] * w[0] + w[1] * w[1]).sqrt();
        if s == 0.0 {
            return 0.0;
        }
        let a = w[2].abs() / (self.alpha * s);
        0.5 * ((-a * a).exp() / (a * PI.sqrt()) - common::erfc(a))
    }
    fn g1(&self, w: [f64; 3]) -> f64 {
        1.0 / (1.0 + self.lambda(w))
    }
    /// (h, |η_i ω_i + η_o ω_o| or |ω_i + ω_o|, transmission) of a pair.
    fn half(&self, wo: [f64; 3], wi: [f64; 3]) -> ([f64; 3], f64, bool) {
        let trans = wo[2] * wi[2] < 0.0;
        let (eo, ei) = (self.medium(wo[2]), self.medium(wi[2]));
        let mut h: Vec<f64> = (0..3)
            .map(|k| {
                if trans {
                    -(ei * wi[k] + eo * wo[k])
                } else {
                    wi[k] + wo[k]
                }
            })
            .collect();
        let hl = dot([h[0], h[1], h[2]], [h[0], h[1], h[2]]).sqrt();
        let s = if h[2] < 0.0 { -1.0 } else { 1.0 } / hl;
        for v in &mut h {
            *v *= s;
        }
        ([h[0], h[1], h[2]], hl, trans)
    }
    /// f₀₀ (sr⁻¹), real Fresnel at the facet.
    fn eval(&self, wo: [f64; 3], wi: [f64; 3]) -> f64 {
        if wo[2] == 0.0 || wi[2] == 0.0 || (!self.dielectric && (wo[2] < 0.0 || wi[2] < 0.0)) {
            return 0.0;
        }
        let (h, hl, trans) = self.half(wo, wi);
        let (co, ci) = (dot(wo, h), dot(wi, h));
        if co * wo[2] <= 0.0 || ci * wi[2] <= 0.0 {
            return 0.0;
        }
        let dg = self.d(h) * self.g1(wo) * self.g1(wi);
        let e = self.rel_eta(wi[2]);
        if trans {
            let ei = self.medium(wi[2]);
            (ci * co / (wi[2] * wo[2])).abs() * ei * ei * dg / (hl * hl)
                * hs::fresnel_transmittance_radiance(ci.abs(), e)
        } else {
            dg / (4.0 * (wi[2] * wo[2]).abs()) * hs::fresnel_reflectance(ci.abs(), e)
        }
    }
    /// Solid-angle pdf of the visible-normal sampler.
    fn pdf(&self, wo: [f64; 3], wi: [f64; 3]) -> f64 {
        if wo[2] == 0.0 || wi[2] == 0.0 || (!self.dielectric && (wo[2] < 0.0 || wi[2] < 0.0)) {
            return 0.0;
        }
        let s = wo[2].signum();
        let (o, i) = ([s * wo[0], s * wo[1], s * wo[2]], [s * wi[0], s * wi[1], s * wi[2]]);
        let trans = i[2] < 0.0;
        let (eo, ei) = (self.medium(wo[2]), self.medium(wi[2]));
        let h: Vec<f64> = (0..3)
            .map(|k| if trans { -(eo * o[k] + ei * i[k]) } else { o[k] + i[k] })
            .collect();
        let hl = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
        let sg = if h[2] < 0.0 { -1.0 } else { 1.0 } / hl;
        let h = [h[0] * sg, h[1] * sg, h[2] * sg];
        let (co, ci) = (dot(o, h), dot(i, h));
        if co <= 0.0 || (trans && ci >= 0.0) || (!trans && ci <= 0.0) {
            return 0.0;
        }
        let pv = self.g1(o) * co * self.d(h) / o[2];
        let mut pl = 1.0;
        if self.dielectric {
            let f = hs::fresnel_reflectance(co, self.rel_eta(wo[2]));
            pl = if trans { 1.0 - f } else { f };
        }
        if trans {
            pl * pv * ei * ei * ci.abs() / (hl * hl)
        } else {
            pl * pv / (4.0 * co)
        }
    }
}

// ---------------------------------------------------------------------------------------------
// GPU harness

/// The test kernels with a materials buffer [conductor, dielectric].
struct Gpu {
    kernels: MaterialKernels,
}

impl Gpu {
    fn new() -> Gpu {
        let gm: Vec<GpuMaterial> = [layout::MATERIAL_ROUGH_CONDUCTOR, layout::MATERIAL_ROUGH_DIELECTRIC]
            .iter()
            .map(|&kind| GpuMaterial {
                kind,
                ..Default::default()
            })
            .collect();
        Gpu {
            kernels: MaterialKernels::new("mf", &gm, &[0.0f32; 4]),
        }
    }

    /// Runs `kernel` on `threads` threads with `input`, returns `outputs` vec4s.
    fn run(&mut self, kernel: &str, input: &[[f32; 4]], threads: usize, outputs: usize) -> Vec<[f32; 4]> {
        self.kernels.run(kernel, input, threads, outputs)
    }

    /// Mode 0: `n` samples for known ω_o; per sample (ω_i, code) and (pdf, weight, mf_pdf, finite).
    #[allow(clippy::too_many_arguments)]
    fn sample(
        &mut self,
        kernel: &str,
        mat: usize,
        eta: [f32; 2],
        alpha: f32,
        wo: [f32; 3],
        n: usize,
        seed: u32,
    ) -> Vec<[f32; 4]> {
        let header = vec![
            [wo[0], wo[1], wo[2], alpha],
            [eta[0], eta[1], mat as f32, 0.0],
            [0.0, 0.0, f32::from_bits(seed), 0.0],
            [0.0; 4],
        ];
        self.run(kernel, &header, n, 2 * n)
    }

    /// Mode 2: point evaluation of (ω_o, ω_i, α) cases.
    fn eval(&mut self, kernel: &str, mat: usize, eta: [f32; 2], cases: &[([f32; 3], [f32; 3], f32)]) -> Vec<EvalOut> {
        let mut input = vec![
            [0.0, 0.0, 1.0, 0.5],
            [eta[0], eta[1], mat as f32, 2.0],
            [0.0; 4],
            [0.0; 4],
        ];
        for (wo, wi, a) in cases {
            input.push([wo[0], wo[1], wo[2], *a]);
            input.push([wi[0], wi[1], wi[2], 0.0]);
        }
        let out = self.run(kernel, &input, cases.len(), 2 * cases.len());
        out.chunks(2)
            .map(|o| EvalOut {
                f: o[0][0] as f64,
                pdf: o[0][1] as f64,
                m00: o[0][2] as f64,
                finite: o[0][3] == 1.0,
                scale: o[1][0] as f64,
                m11: o[1][3] as f64,
            })
            .collect()
    }
}

struct EvalOut {
    f: f64,
    pdf: f64,
    m00: f64,
    finite: bool,
    scale: f64,
    m11: f64,
}

// ---------------------------------------------------------------------------------------------
// 1. Chi-square goodness of fit of mf_sample against mf_pdf

const GRID: SphereGrid = SphereGrid { n_cos: 80, n_phi: 80 };
const SAMPLES: usize = 1 << 19;
/// Sub-cells per cell side of the pdf quadrature: the transmission lobe is ≈ (1 − 1/η) α wide,
/// narrower than a polar cell for α = 0.1.
const SUBCELLS: usize = 4;

struct ChiConfig {
    name: String,
    mat: usize,
    eta: [f32; 2],
    alpha: f32,
    wo: [f64; 3],
}

/// One chi-square test (cells of the sphere grid + one cell for failed samples, whose expected
/// count is the pdf mass missing from the sphere); returns its p-value.
fn chi_square_one(g: &mut Gpu, c: &ChiConfig, seed: u32) -> f64 {
    let wo = f3(c.wo);
    let samples = g.sample("tests_microfacet", c.mat, c.eta, c.alpha, wo, SAMPLES, seed);
    let header = vec![
        [wo[0], wo[1], wo[2], c.alpha],
        [c.eta[0], c.eta[1], c.mat as f32, 1.0],
        [GRID.n_cos as f32, GRID.n_phi as f32, 0.0, SUBCELLS as f32],
        [0.0; 4],
    ];
    let cells = g.run("tests_microfacet", &header, GRID.cells(), 2 * GRID.cells());
    let n = SAMPLES as f64;
    let mut observed = vec![0.0; GRID.cells() + 1];
    let (mut failed, mut trans) = (0usize, 0usize);
    for s in samples.chunks(2) {
        assert!(s[1][3] == 1.0, "{}: non-finite sample {s:?}", c.name);
        match s[0][3] as u32 {
            0 => {
                failed += 1;
                observed[GRID.cells()] += 1.0;
            }
            code => {
                let (wi, pdf, pdf2) = ([s[0][0], s[0][1], s[0][2]], s[1][0], s[1][2]);
                let same_side = (wi[2] > 0.0) == (wo[2] > 0.0);
                assert!(
                    (code == 1) == same_side && pdf > 0.0 && pdf == pdf2,
                    "{}: inconsistent sample {s:?}",
                    c.name
                );
                trans += (code == 2) as usize;
                observed[GRID.cell(wi)] += 1.0;
            }
        }
    }
    let mut expected: Vec<f64> = cells.chunks(2).map(|v| v[0][0] as f64 * n).collect();
    let mass = expected.iter().sum::<f64>() / n;
    assert!(mass < 1.0 + 2e-3, "{}: pdf integrates to {mass} > 1", c.name);
    expected.push((n * (1.0 - mass)).max(0.0));
    let r = chi_square::pearson(&observed, &expected, 5.0).unwrap_or_else(|e| panic!("{}: {e}", c.name));
    eprintln!(
        "  χ² {:<40} p = {:.4}  (χ² = {:.1}, dof {}, pooled {}, pdf mass {:.5}, failed {:.5}, T {:.4})",
        c.name,
        r.p_value,
        r.statistic,
        r.dof,
        r.pooled,
        mass,
        failed as f64 / n,
        trans as f64 / n
    );
    r.p_value
}

#[test]
fn chi_square_visible_normal_sampler() {
    // statistical test: 20 configurations × 2^19 samples on 6,400 cells + the failure cell
    let mut g = Gpu::new();
    let mut configs = Vec::new();
    for alpha in [0.1f32, 0.4] {
        for th in [0.0, 40.0, 80.0] {
            configs.push(ChiConfig {
                name: format!("conductor α={alpha} θ_o={th}"),
                mat: CONDUCTOR,
                eta: GOLD,
                alpha,
                wo: dir(th, 37.0),
            });
        }
        for th in [0.0, 40.0, 80.0] {
            configs.push(ChiConfig {
                name: format!("glass α={alpha} θ_o={th} outside"),
                mat: DIELECTRIC,
                eta: GLASS,
                alpha,
                wo: dir(th, 200.0),
            });
        }
        // inside: below (0°, 30°) and beyond (60°, 80°) the critical angle 41.8°
        for th in [0.0, 30.0, 60.0, 80.0] {
            configs.push(ChiConfig {
                name: format!("glass α={alpha} θ_o={th} inside"),
                mat: DIELECTRIC,
                eta: GLASS,
                alpha,
                wo: below(dir(th, 123.0)),
            });
        }
    }
    chi_square::assert_family(
        &configs,
        |c| c.name.clone(),
        |i, c| chi_square_one(&mut g, c, 0x9e37_79b9 ^ (i as u32).wrapping_mul(0x85eb_ca6b)),
    );
    common::assert_no_validation_errors();
}

/// Visible-slope inversion (the core of the sampler) against the exact inverse CDF in f64:
/// slope x solves ∫_{−∞}^{s} (1 − t tan θ) e^{−t²} dt = u · (its value at s = cot θ), slope y
/// = erf⁻¹(2u − 1). Far tails are limited by f32 resolution of erf near ±1.
#[test]
fn visible_slope_inversion() {
    let mut g = Gpu::new();
    let cdf = |s: f64, tan_t: f64| (2.0 - common::erfc(s)) + tan_t / PI.sqrt() * (-s * s).exp();
    let invert = |u: f64, tan_t: f64| {
        let top = if tan_t > 1e-7 { 1.0 / tan_t } else { 1e7 };
        let total = cdf(top.min(30.0), tan_t);
        let (mut lo, mut hi) = (-30.0f64, top.min(30.0));
        for _ in 0..200 {
            let m = 0.5 * (lo + hi);
            if cdf(m, tan_t) < u * total {
                lo = m;
            } else {
                hi = m;
            }
        }
        0.5 * (lo + hi)
    };
    let mut cases = Vec::new();
    for tan_t in [0.0f32, 1e-3, 0.1, 0.5, 1.0, 2.2685, 10.0, 1e3, 1e5] {
        for k in 0..400 {
            // u spread log-uniformly toward both ends and uniformly in between
            let t = (k as f64 + 0.5) / 400.0;
            let u = match k % 3 {
                0 => 10f64.powf(-6.0 * t),
                1 => 1.0 - 10f64.powf(-6.0 * t),
                _ => t,
            };
            cases.push((tan_t, (u as f32).clamp(1e-6, 1.0 - 1e-6)));
        }
    }
    let mut input = vec![[0.0, 0.0, 1.0, 0.5], [1.0, 0.0, 0.0, 3.0], [0.0; 4], [0.0; 4]];
    for &(t, u) in &cases {
        input.push([t, u, u, 0.0]);
    }
    let out = g.run("tests_microfacet", &input, cases.len(), 2 * cases.len());
    let mut worst = [0.0f64; 3];
    for (&(t, u), o) in cases.iter().zip(out.chunks(2)) {
        let (u, tan_t) = (u as f64, t as f64);
        let sx = invert(u, tan_t);
        let sy = invert(u, 0.0);
        let tail = u.min(1.0 - u);
        let (band, tol) = if tail >= 1e-2 {
            (0, 5e-5)
        } else if tail >= 1e-4 {
            (1, 1e-3)
        } else {
            (2, 5e-2)
        };
        let (ex, ey) = ((o[0][0] as f64 - sx).abs(), (o[0][1] as f64 - sy).abs());
        assert!(
            ex <= tol && ey <= tol,
            "tan θ {tan_t} u {u}: GPU slopes ({}, {}), exact ({sx}, {sy})",
            o[0][0],
            o[0][1]
        );
        worst[band] = worst[band].max(ex).max(ey);
    }
    eprintln!(
        "visible slopes vs exact inversion: max |Δs| {:.1e} (u ∈ [0.01, 0.99]), {:.1e} (to 1e-4 of the ends), {:.1e} (beyond)",
        worst[0], worst[1], worst[2]
    );
    common::assert_no_validation_errors();
}

// ---------------------------------------------------------------------------------------------
// 2. White furnace

/// Independent f64 quadrature of the furnace albedo E_h[w] over the visible normals of ω_o
/// (MF_WHITE_FURNACE: w = G1(ω_i) on the valid reflected / refracted ω_i, weighted F : 1 − F for
/// the dielectric). Visible-normal measure G1(ω_o) max(0, ω_o·h)/(ω_o,z h_z) · e^{−y²} 2y dy dφ/(2π)
/// with y = tan θ_h/α, midpoint rule on y ∈ [0, 6.5] × φ ∈ [0, 2π).
fn furnace_quadrature(r: &Reference, wo: [f64; 3]) -> f64 {
    let s = wo[2].signum();
    let o = [s * wo[0], s * wo[1], s * wo[2]];
    let rel = r.rel_eta(wo[2]); // η_far/η_near
    let (ny, nphi, ymax) = (400, 400, 6.5);
    let g1o = r.g1(o);
    let mut sum = 0.0;
    for iy in 0..ny {
        let y = (iy as f64 + 0.5) * ymax / ny as f64;
        let tn = r.alpha * y;
        let hz = 1.0 / (1.0 + tn * tn).sqrt();
        let hs_ = tn * hz;
        let wy = (-y * y).exp() * 2.0 * y * ymax / ny as f64;
        for ip in 0..nphi {
            let phi = (ip as f64 + 0.5) * 2.0 * PI / nphi as f64;
            let h = [hs_ * phi.cos(), hs_ * phi.sin(), hz];
            let co = dot(o, h);
            if co <= 0.0 {
                continue;
            }
            let w = wy / nphi as f64 * g1o * co / (o[2] * hz);
            let f = if r.dielectric {
                hs::fresnel_reflectance(co, rel)
            } else {
                1.0
            };
            let wr = [2.0 * co * h[0] - o[0], 2.0 * co * h[1] - o[1], 2.0 * co * h[2] - o[2]];
            if wr[2] > 0.0 {
                sum += w * f * r.g1(wr);
            }
            if r.dielectric && f < 1.0 {
                let q = 1.0 / rel[0]; // η_o/η_i
                let ct2 = 1.0 - q * q * (1.0 - co * co);
                if ct2 > 0.0 {
                    let k = q * co - ct2.sqrt();
                    let wt = [-q * o[0] + k * h[0], -q * o[1] + k * h[1], -q * o[2] + k * h[2]];
                    if wt[2] < 0.0 {
                        sum += w * (1.0 - f) * r.g1(wt);
                    }
                }
            }
        }
    }
    sum
}

/// Mean and standard error of the sampler's weight f₀₀|cos θ_i|/pdf (failed samples weigh 0).
#[allow(clippy::too_many_arguments)]
fn mc_albedo(
    g: &mut Gpu,
    kernel: &str,
    mat: usize,
    eta: [f32; 2],
    alpha: f32,
    wo: [f64; 3],
    n: usize,
    seed: u32,
) -> (f64, f64, f64) {
    let out = g.sample(kernel, mat, eta, alpha, f3(wo), n, seed);
    let (mut sum, mut sum2, mut sum_t) = (0.0, 0.0, 0.0);
    for s in out.chunks(2) {
        assert!(s[1][3] == 1.0, "non-finite sample {s:?}");
        let w = if s[0][3] != 0.0 { s[1][1] as f64 } else { 0.0 };
        sum += w;
        sum2 += w * w;
        if s[0][3] == 2.0 {
            sum_t += w;
        }
    }
    let nf = n as f64;
    let mean = sum / nf;
    let var = (sum2 / nf - mean * mean).max(0.0) * nf / (nf - 1.0);
    (mean, (var / nf).sqrt(), sum_t / nf)
}

/// Lower bound of the dielectric furnace R + T for α ≤ 0.3: below the conductor's 0.9 because,
/// seen from inside near the critical angle, light refracted by facets tilted toward ω_o leaves
/// below the horizon (lost in single scattering).
const DIELECTRIC_FURNACE_MIN: f64 = 0.85;

#[test]
fn white_furnace() {
    let mut g = Gpu::new();
    let n = 1 << 18;
    let mut seed = 11u32;
    // (a) conductor, M_R = I: albedo = E[G1(ω_i)] ≤ 1; ≥ 0.9 for α ≤ 0.3 (single-scattering
    // Smith loses the multiply scattered energy).
    for alpha in [1e-4f32, 0.05, 0.1, 0.2, 0.3, 0.5, 1.0] {
        let mut line = String::new();
        for th in [0.0, 40.0, 60.0, 80.0, 89.0] {
            seed += 1;
            let wo = dir(th, 15.0);
            let (mean, se, _) = mc_albedo(&mut g, "tests_microfacet_furnace", CONDUCTOR, GOLD, alpha, wo, n, seed);
            let q = furnace_quadrature(&reference(CONDUCTOR, GOLD, alpha), wo);
            line += &format!(" {th}°: {mean:.4}±{se:.4} [{q:.4}]");
            assert!(
                mean <= 1.0 + 3.0 * se + 1e-5,
                "conductor α {alpha} θ {th}: albedo {mean} ± {se}"
            );
            assert!(
                (mean - q).abs() < 4.0 * se + 5e-4,
                "conductor α {alpha} θ {th}: MC {mean} ± {se}, quadrature {q}"
            );
            if alpha <= 0.3 {
                assert!(mean >= 0.9, "conductor α {alpha} θ {th}: albedo {mean} ± {se}");
            }
        }
        eprintln!("  furnace conductor α={alpha}:{line}");
    }
    // (b) dielectric η = 1.5, scalar power split F : 1 − F: R + T = E[G1(ω_i)] ≤ 1, from outside
    // and inside (beyond the critical angle mostly TIR).
    for alpha in [0.05f32, 0.1, 0.2, 0.3, 0.5] {
        for side in [1.0, -1.0] {
            let mut line = String::new();
            for th in [0.0, 40.0, 60.0, 80.0, 89.0] {
                seed += 1;
                let mut wo = dir(th, 15.0);
                wo[2] *= side;
                let (mean, se, t) = mc_albedo(
                    &mut g,
                    "tests_microfacet_furnace",
                    DIELECTRIC,
                    GLASS,
                    alpha,
                    wo,
                    n,
                    seed,
                );
                let q = furnace_quadrature(&reference(DIELECTRIC, GLASS, alpha), wo);
                line += &format!(" {th}°: {mean:.4}±{se:.4} [{q:.4}] (T {t:.3})");
                assert!(
                    mean <= 1.0 + 3.0 * se + 1e-5,
                    "glass α {alpha} side {side} θ {th}: R + T = {mean} ± {se}"
                );
                assert!(
                    (mean - q).abs() < 4.0 * se + 5e-4,
                    "glass α {alpha} side {side} θ {th}: MC {mean} ± {se}, quadrature {q}"
                );
                if alpha <= 0.3 {
                    assert!(
                        mean >= DIELECTRIC_FURNACE_MIN,
                        "glass α {alpha} side {side} θ {th}: R + T = {mean} ± {se}"
                    );
                }
            }
            eprintln!(
                "  furnace glass α={alpha} {}:{line}",
                if side > 0.0 { "outside" } else { "inside " }
            );
        }
    }
    // (c) with the real Fresnel: gold ≤ its normal-incidence reflectance bound 1, and glass power
    // R + (η_i/η_o)² T ≤ 1 (the T weight carries the radiance factor (η_o/η_i)²).
    for th in [0.0, 60.0, 85.0] {
        seed += 1;
        let (gold, se, _) = mc_albedo(&mut g, "tests_microfacet", CONDUCTOR, GOLD, 0.2, dir(th, 0.0), n, seed);
        assert!(gold <= 1.0 && gold > 0.7, "gold θ {th}: {gold} ± {se}");
        for side in [1.0, -1.0] {
            seed += 1;
            let mut wo = dir(th, 0.0);
            wo[2] *= side;
            let (all, _, t) = mc_albedo(&mut g, "tests_microfacet", DIELECTRIC, GLASS, 0.2, wo, n, seed);
            let ratio2 = if side > 0.0 { 2.25 } else { 1.0 / 2.25 }; // (η_i/η_o)²
            let power = all - t + ratio2 * t;
            eprintln!("  glass α=0.2 θ {th} side {side}: R + T (power) = {power:.4}");
            assert!(power <= 1.0 + 5e-3 && power > 0.8, "glass θ {th} side {side}: {power}");
        }
    }
    common::assert_no_validation_errors();
}

// ---------------------------------------------------------------------------------------------
// 3. Reciprocity and 4. values

/// Random (ω_o, ω_i) pairs, same side or opposite sides.
fn random_pairs(rng: &mut Rng, n: usize, dielectric: bool) -> Vec<([f32; 3], [f32; 3])> {
    (0..n)
        .map(|k| {
            let so = if dielectric && k % 2 == 1 { -1.0 } else { 1.0 };
            let si = if dielectric && k % 4 >= 2 { -so } else { so };
            (f3(rng.hemisphere(so)), f3(rng.hemisphere(si)))
        })
        .collect()
}

/// Transmitted cosine at the facet of a T pair (1 for R): small where M_T is steep.
fn facet_cos_t(r: &Reference, wo: [f64; 3], wi: [f64; 3]) -> f64 {
    if wo[2] * wi[2] > 0.0 {
        return 1.0;
    }
    let (h, _, _) = r.half(wo, wi);
    dot(wo, h).abs().min(dot(wi, h).abs())
}

#[test]
fn reciprocity() {
    let mut g = Gpu::new();
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let mut worst: [f64; 2] = [0.0; 2];
    for (mat, eta) in [(CONDUCTOR, GOLD), (DIELECTRIC, GLASS)] {
        for alpha in [0.05f32, 0.3, 1.0] {
            let pairs = random_pairs(&mut rng, 2000, mat == DIELECTRIC);
            let fwd: Vec<_> = pairs.iter().map(|&(o, i)| (o, i, alpha)).collect();
            let bwd: Vec<_> = pairs.iter().map(|&(o, i)| (i, o, alpha)).collect();
            let a = g.eval("tests_microfacet", mat, eta, &fwd);
            let b = g.eval("tests_microfacet", mat, eta, &bwd);
            let r = Reference {
                dielectric: mat == DIELECTRIC,
                eta: [eta[0] as f64, eta[1] as f64],
                alpha: alpha as f64,
            };
            let peak = a.iter().chain(&b).map(|o| o.f).fold(0.0, f64::max);
            for ((&(o, i), x), y) in pairs.iter().zip(&a).zip(&b) {
                let (wo, wi) = (d3(o), d3(i));
                let trans = wo[2] * wi[2] < 0.0;
                // f(i → o)/η_o² = f(o → i)/η_i²: mf_eval(ω_o, ω_i) is f(i → o)
                let (eo, ei) = (r.medium(wo[2]), r.medium(wi[2]));
                let (lhs, rhs) = (x.f / (eo * eo), y.f / (ei * ei));
                let rel = if facet_cos_t(&r, wo, wi) < 0.05 { 1e-2 } else { 2e-4 };
                assert!(
                    x.finite && y.finite && close(lhs, rhs, rel, 1e-9 * peak),
                    "mat {mat} α {alpha} ω_o {wo:?} ω_i {wi:?}: f/η_o² {lhs} vs {rhs}"
                );
                if lhs > 1e-6 * peak && rel < 1e-3 {
                    let k = trans as usize;
                    worst[k] = worst[k].max((lhs / rhs - 1.0).abs());
                }
            }
        }
    }
    eprintln!(
        "reciprocity: max rel deviation R {:.1e}, T (f/η_o² vs f/η_i²) {:.1e}",
        worst[0], worst[1]
    );
    common::assert_no_validation_errors();
}

#[test]
fn values_match_f64_reference() {
    let mut g = Gpu::new();
    // hand-picked pairs: (material, α, ω_o, ω_i)
    let picked: Vec<(usize, f32, [f64; 3], [f64; 3])> = vec![
        (CONDUCTOR, 0.3, dir(30.0, 0.0), dir(45.0, 200.0)),
        (CONDUCTOR, 0.3, dir(0.0, 0.0), dir(10.0, 60.0)),
        (CONDUCTOR, 0.3, dir(70.0, 10.0), dir(60.0, 200.0)),
        (CONDUCTOR, 0.1, dir(20.0, 0.0), dir(25.0, 185.0)),
        (CONDUCTOR, 0.7, dir(85.0, 0.0), dir(40.0, 90.0)),
        (DIELECTRIC, 0.3, dir(40.0, 0.0), dir(35.0, 170.0)),
        (DIELECTRIC, 0.3, dir(40.0, 0.0), below(dir(30.0, 175.0))),
        (DIELECTRIC, 0.1, dir(60.0, 30.0), below(dir(33.0, 205.0))),
        (DIELECTRIC, 0.3, below(dir(20.0, 0.0)), dir(35.0, 185.0)),
        (DIELECTRIC, 0.3, below(dir(20.0, 0.0)), below(dir(25.0, 170.0))),
        (DIELECTRIC, 0.3, below(dir(60.0, 0.0)), below(dir(55.0, 190.0))),
        (DIELECTRIC, 0.7, below(dir(10.0, 0.0)), dir(50.0, 120.0)),
    ];
    let mut worst: [f64; 2] = [0.0; 2];
    for &(mat, alpha, wo, wi) in &picked {
        let eta = if mat == CONDUCTOR { GOLD } else { GLASS };
        let (o, i) = (f3(wo), f3(wi));
        let out = &g.eval("tests_microfacet", mat, eta, &[(o, i, alpha)])[0];
        let r = Reference {
            dielectric: mat == DIELECTRIC,
            eta: [eta[0] as f64, eta[1] as f64],
            alpha: alpha as f64,
        };
        let (f, pdf) = (r.eval(d3(o), d3(i)), r.pdf(d3(o), d3(i)));
        eprintln!(
            "  mat {mat} α {alpha} ω_o {:?} ω_i {:?}: f {:.6e} (ref {f:.6e}), pdf {:.6e} (ref {pdf:.6e})",
            o, i, out.f, out.pdf
        );
        assert!(f > 0.0 && pdf > 0.0, "reference is 0: check the test pair");
        assert!(out.finite && close(out.f, f, 1e-4, 0.0), "f: GPU {} vs {f}", out.f);
        assert!(close(out.pdf, pdf, 1e-4, 0.0), "pdf: GPU {} vs {pdf}", out.pdf);
        assert!(close(out.m00, out.f, 1e-5, 0.0), "M₀₀ {} ≠ f₀₀ {}", out.m00, out.f);
        worst[0] = worst[0].max((out.f / f - 1.0).abs());
        worst[1] = worst[1].max((out.pdf / pdf - 1.0).abs());
    }
    // random pairs, away from the far tail of D (tan²θ_h/α² ≤ 20) and from the facet's
    // critical angle, where f32 rounding of the directions dominates
    let mut rng = Rng(0x1234_5678_9abc_def1);
    let mut checked = 0;
    for (mat, eta) in [(CONDUCTOR, GOLD), (DIELECTRIC, GLASS)] {
        for alpha in [0.1f32, 0.3, 0.7] {
            let pairs = random_pairs(&mut rng, 400, mat == DIELECTRIC);
            let cases: Vec<_> = pairs.iter().map(|&(o, i)| (o, i, alpha)).collect();
            let out = g.eval("tests_microfacet", mat, eta, &cases);
            let r = Reference {
                dielectric: mat == DIELECTRIC,
                eta: [eta[0] as f64, eta[1] as f64],
                alpha: alpha as f64,
            };
            for (&(o, i), x) in pairs.iter().zip(&out) {
                let (wo, wi) = (d3(o), d3(i));
                let (f, pdf) = (r.eval(wo, wi), r.pdf(wo, wi));
                let (h, _, _) = r.half(wo, wi);
                let e = (h[0] * h[0] + h[1] * h[1]) / (h[2] * h[2]) / (r.alpha * r.alpha);
                let ctx = format!(
                    "mat {mat} α {alpha} ω_o {wo:?} ω_i {wi:?}: GPU f {} pdf {}, ref f {f} pdf {pdf}",
                    x.f, x.pdf
                );
                assert!(x.finite, "{ctx}");
                if e <= 20.0 && facet_cos_t(&r, wo, wi) > 0.05 {
                    assert!(close(x.f, f, 1e-4, 1e-30), "{ctx}");
                    assert!(close(x.pdf, pdf, 1e-4, 1e-30), "{ctx}");
                    if f > 0.0 {
                        worst[0] = worst[0].max((x.f / f - 1.0).abs());
                    }
                    if pdf > 0.0 {
                        worst[1] = worst[1].max((x.pdf / pdf - 1.0).abs());
                    }
                    checked += 1;
                } else {
                    assert!(close(x.f, f, 2e-2, 1e-6) && close(x.pdf, pdf, 2e-2, 1e-6), "{ctx}");
                }
                // Mueller structure: M₀₀ = f₀₀, M₁₁ = M₀₀ (§3.2)
                assert!(
                    close(x.m00, x.f, 1e-5, 1e-30) && close(x.m11, x.m00, 1e-5, 1e-30),
                    "{ctx}"
                );
                assert!(x.f == 0.0 || x.scale > 0.0, "{ctx}");
            }
        }
    }
    eprintln!(
        "vs f64 reference ({} hand-picked + {checked} random pairs): max rel err f {:.1e}, pdf {:.1e}",
        picked.len(),
        worst[0],
        worst[1]
    );
    common::assert_no_validation_errors();
}

// ---------------------------------------------------------------------------------------------
// 5. Limits

#[test]
fn finite_at_grazing_normal_and_tiny_alpha() {
    let mut g = Gpu::new();
    let g2 = 1e-5f64;
    let dirs: Vec<[f64; 3]> = vec![
        [0.0, 0.0, 1.0],
        [1e-7, 0.0, 1.0],
        dir(30.0, 10.0),
        dir(60.0, 200.0),
        dir(89.9, 45.0),
        [(1.0 - g2 * g2).sqrt(), 0.0, g2],
        [0.0, -(1.0 - g2 * g2).sqrt(), g2],
        [(1.0f64 - 1e-14).sqrt(), 0.0, 1e-7],
    ];
    let alphas = [0.0f32, 1e-4, 1e-3, 0.05, 0.3, 1.0, 2.0];
    let mats = [(CONDUCTOR, GOLD), (DIELECTRIC, GLASS), (DIELECTRIC, [1.0, 0.0])];
    for &(mat, eta) in &mats {
        let mut cases = Vec::new();
        for &a in &alphas {
            for wo in &dirs {
                for wi in &dirs {
                    for (so, si) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                        let o = [wo[0], wo[1], so * wo[2]];
                        cases.push((f3(o), f3([wi[0], wi[1], si * wi[2]]), a));
                        // mirror and straight-through partners (normal incidence included)
                        cases.push((f3(o), f3([-o[0], -o[1], si * o[2]]), a));
                        cases.push((f3(o), f3([-o[0], -o[1], -o[2]]), a));
                    }
                }
            }
        }
        let out = g.eval("tests_microfacet", mat, eta, &cases);
        for (c, o) in cases.iter().zip(&out) {
            assert!(o.finite, "non-finite: mat {mat} η {eta:?} case {c:?}");
            assert!(o.f >= 0.0 && o.pdf >= 0.0, "negative: mat {mat} case {c:?}");
            if mat == CONDUCTOR && (c.0[2] < 0.0 || c.1[2] < 0.0) {
                assert!(o.f == 0.0 && o.pdf == 0.0, "conductor inside: {c:?}");
            }
        }
        // normal incidence, tiny α: the peak is finite and large
        let peak = &g.eval(
            "tests_microfacet",
            mat,
            eta,
            &[([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], 1e-4)],
        )[0];
        if eta[0] != 1.0 {
            assert!(
                peak.finite && peak.f > 1e5 && peak.pdf > 1e5,
                "mat {mat}: peak f {} pdf {}",
                peak.f,
                peak.pdf
            );
        }
        // the sampler in the same limits
        let mut seed = 1u32;
        for &a in &alphas {
            for wo in &dirs {
                for so in [1.0, -1.0] {
                    seed += 1;
                    let o = f3([wo[0], wo[1], so * wo[2]]);
                    let out = g.sample("tests_microfacet", mat, eta, a, o, 2048, seed);
                    let mut ok = 0;
                    for s in out.chunks(2) {
                        assert!(s[1][3] == 1.0, "mat {mat} α {a} ω_o {o:?}: non-finite {s:?}");
                        if s[0][3] != 0.0 {
                            ok += 1;
                            assert!(s[1][0] > 0.0 && s[1][1] >= 0.0, "mat {mat} α {a} ω_o {o:?}: {s:?}");
                        }
                    }
                    if mat == CONDUCTOR && so < 0.0 {
                        assert_eq!(ok, 0, "conductor sampled from inside");
                    }
                    // tiny α: essentially every sample is the mirror (or refracted) direction
                    if (a == 1e-4 || a == 0.0) && (mat != CONDUCTOR || so > 0.0) && o[2].abs() > 0.1 && eta[0] != 1.0 {
                        assert!(ok > 2000, "mat {mat} α {a} ω_o {o:?}: only {ok} of 2048 samples");
                    }
                }
            }
        }
    }
    common::assert_no_validation_errors();
}
