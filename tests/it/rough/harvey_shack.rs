//! Harvey–Shack rough conductor / dielectric (docs/PHYSICS.md §6.4, glsl/bsdf/harvey_shack.glsl):
//! GPU values against the CPU reference (src/bsdf_tables/harvey_shack.rs) and oracle numbers,
//! chi-square goodness-of-fit of the sampler (and of the Lambertian cosine sampler), white
//! furnace from the light and the camera side, and finiteness in the limits.
//!
//! Test kernels: glsl/tests/hs_eval.comp, glsl/tests/hs_sample.comp (variant `furnace`: every
//! Fresnel Mueller matrix replaced by the identity).
use crate::common;
use crate::common::hs_reference::HsReference;
use crate::common::kernel::MaterialKernels;
use common::chi_square::{self, SphereGrid};
use glint::bsdf_tables::harvey_shack::{self as hs, HsSurface, PsdModel};
use glint::layout::{self, GpuMaterial};
use glint::scene::{Psd, RoughSurface};
use std::f64::consts::PI;

/// Gold at 550 nm (docs/PHYSICS.md §3.2).
const GOLD: [f32; 2] = [0.2917, 2.3914];
const GLASS: [f32; 2] = [1.5, 0.0];

/// The 8 oracle surfaces of hs_normalisation.py / rough_surface_hs.py, in their order:
/// ABC T = 0.05 µm² C = 3, ABC T = 1 µm² C = 2.2, Gaussian ℓ = 0.5 µm, Gaussian ℓ = 3 µm,
/// each with σ_h = 0.02 and 0.1 µm.
fn oracle_surfaces() -> Vec<RoughSurface> {
    let mut v = Vec::new();
    for p in [abc(0.05, 3.0), abc(1.0, 2.2), gauss(0.5), gauss(3.0)] {
        for sig in [0.02, 0.1] {
            v.push(RoughSurface {
                sigma_h_um: sig,
                psd: p,
            });
        }
    }
    v
}

/// ABC PSD with T in µm² (B = 2π√T).
fn abc(t: f64, c: f32) -> Psd {
    Psd::Abc {
        b_um: (2.0 * PI * t.sqrt()) as f32,
        c,
    }
}

fn gauss(l: f32) -> Psd {
    Psd::Gaussian {
        correlation_length_um: l,
    }
}

fn dir(theta_deg: f64, phi_deg: f64) -> [f64; 3] {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]
}

fn f3(v: [f64; 3]) -> [f32; 3] {
    [v[0] as f32, v[1] as f32, v[2] as f32]
}

fn d3(v: [f32; 3]) -> [f64; 3] {
    [v[0] as f64, v[1] as f64, v[2] as f64]
}

/// The table of a surface, built once per test process (the tests share oracle surfaces).
fn cached_tables(s: RoughSurface, dielectric: bool, n: f32) -> Vec<f32> {
    use std::collections::HashMap;
    use std::sync::{Mutex, OnceLock};
    static CACHE: OnceLock<Mutex<HashMap<String, Vec<f32>>>> = OnceLock::new();
    let key = format!("{s:?} {dielectric} {}", n.to_bits());
    let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
    if let Some(t) = cache.lock().unwrap().get(&key) {
        return t.clone();
    }
    let t = hs::harvey_shack_tables(&s, |_| n, dielectric);
    cache.lock().unwrap().insert(key, t.clone());
    t
}

/// One material: its GpuMaterial (table_offset set by `Gpu::new`), table and host model.
struct Mat {
    gpu: GpuMaterial,
    tables: Vec<f32>,
    surface: HsSurface,
    dielectric: bool,
    eta: [f32; 2],
}

impl Mat {
    fn new(s: RoughSurface, dielectric: bool, eta: [f32; 2]) -> Mat {
        let surface = HsSurface::new(&s);
        let tables = cached_tables(s, dielectric, eta[0]);
        let mut g = GpuMaterial {
            kind: if dielectric {
                layout::MATERIAL_ROUGH_DIELECTRIC
            } else {
                layout::MATERIAL_ROUGH_CONDUCTOR
            },
            ..Default::default()
        };
        g.surface = match surface.psd {
            PsdModel::Abc { t, c } => [s.sigma_h_um, layout::PSD_ABC as f32, t as f32, c as f32],
            PsdModel::Gaussian { l } => [s.sigma_h_um, layout::PSD_GAUSSIAN as f32, l as f32, 0.0],
        };
        Mat {
            gpu: g,
            tables,
            surface,
            dielectric,
            eta,
        }
    }

    fn reference(&self, unit_fresnel: bool) -> HsReference<'_> {
        HsReference {
            surface: self.surface,
            tables: &self.tables,
            dielectric: self.dielectric,
            eta: [self.eta[0] as f64, self.eta[1] as f64],
            unit_fresnel,
        }
    }
}

/// The test kernels with a set of materials bound.
struct Gpu {
    kernels: MaterialKernels,
    mats: Vec<Mat>,
}

impl Gpu {
    fn new(mut mats: Vec<Mat>) -> Gpu {
        // A dummy spectrum first, so that no table sits at offset 0 ("no table").
        let mut spectra = vec![0.0f32; layout::SPECTRUM_SAMPLES as usize];
        for m in &mut mats {
            m.gpu.table_offset = spectra.len() as u32;
            spectra.extend_from_slice(&m.tables);
        }
        let gm: Vec<GpuMaterial> = mats.iter().map(|m| m.gpu).collect();
        Gpu {
            kernels: MaterialKernels::new("hs", &gm, &spectra),
            mats,
        }
    }

    /// Runs `kernel` on `threads` threads with `input`, returns `outputs` vec4s.
    fn run(&mut self, kernel: &str, input: &[[f32; 4]], threads: usize, outputs: usize) -> Vec<[f32; 4]> {
        self.kernels.run(kernel, input, threads, outputs)
    }
}

/// One hs_eval case.
#[derive(Clone, Copy)]
struct Case {
    mat: usize,
    lambda: f64,
    wo: [f64; 3],
    wi: [f64; 3],
    lobe: u32,
}

/// hs_eval outputs of a case: o0, o1, scatter Mueller (columns), specular Mueller (columns).
struct EvalOut {
    f: f64,
    pdf: f64,
    alpha: f64,
    pmf_r: f64,
    pmf_t: f64,
    lobe_pdf: f64,
    tau: f64,
    finite: bool,
    scatter: [[f32; 4]; 4],
    specular: [[f32; 4]; 4],
}

fn eval(g: &mut Gpu, kernel: &str, cases: &[Case]) -> Vec<EvalOut> {
    let mut input = Vec::with_capacity(4 * cases.len());
    for c in cases {
        let eta = g.mats[c.mat].eta;
        let (wo, wi) = (f3(c.wo), f3(c.wi));
        input.push([wo[0], wo[1], wo[2], c.lambda as f32]);
        input.push([wi[0], wi[1], wi[2], c.mat as f32]);
        input.push([eta[0], eta[1], c.lobe as f32, 0.0]);
        input.push([0.0; 4]);
    }
    let out = g.run(kernel, &input, cases.len(), 12 * cases.len());
    out.chunks(12)
        .map(|o| EvalOut {
            f: o[0][0] as f64,
            pdf: o[0][1] as f64,
            alpha: o[0][2] as f64,
            pmf_r: o[0][3] as f64,
            pmf_t: o[1][0] as f64,
            lobe_pdf: o[1][1] as f64,
            tau: o[1][2] as f64,
            finite: o[1][3] == 1.0,
            scatter: [o[4], o[5], o[6], o[7]],
            specular: [o[8], o[9], o[10], o[11]],
        })
        .collect()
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

fn close(a: f64, b: f64, rel: f64, abs: f64) -> bool {
    (a - b).abs() <= rel * b.abs() + abs
}

// ---------------------------------------------------------------------------------------------
// 1. Values

const ORACLE_PAIRS: [(f64, f64, f64); 4] = [
    (0.0, 10.0, 0.0),
    (30.0, 30.0, 180.0),
    (30.0, 40.0, 180.0),
    (60.0, 45.0, 90.0),
];

#[test]
fn gpu_values_match_oracle_and_cpu_reference() {
    let mut mats: Vec<Mat> = oracle_surfaces()
        .into_iter()
        .map(|s| Mat::new(s, false, GOLD))
        .collect();
    let n_oracle = mats.len();
    for s in [oracle_surfaces()[1], oracle_surfaces()[5], oracle_surfaces()[3]] {
        mats.push(Mat::new(s, true, GLASS));
    }
    let mut g = Gpu::new(mats);

    // (a) oracle point values, F = 1 (furnace variant). GPU ω_o := oracle ω_i (the known
    // direction of the oracle's pdf), GPU ω_i := oracle ω_o.
    let mut cases = Vec::new();
    for m in 0..n_oracle {
        for &(ti, to, po) in &ORACLE_PAIRS {
            cases.push(Case {
                mat: m,
                lambda: 550.0,
                wo: dir(ti, 0.0),
                wi: dir(to, po),
                lobe: 0,
            });
            cases.push(Case {
                mat: m,
                lambda: 550.0,
                wo: dir(to, po),
                wi: dir(ti, 0.0),
                lobe: 0,
            });
        }
    }
    let out = eval(&mut g, "tests_hs_eval_furnace", &cases);
    let mut worst = [0.0f64; 4];
    for (n, pair) in out.chunks(2).enumerate() {
        let e = common::oracle_values::V4_POINT_VALUES[n];
        let (a, b) = (&pair[0], &pair[1]);
        let ctx = format!(
            "oracle row {n}: α {} τ_i {} τ_o {} f {} pdf {} vs {e:?}",
            a.alpha, a.tau, b.tau, a.f, a.pdf
        );
        assert!(a.finite && b.finite, "{ctx}");
        assert!((a.alpha - e[0]).abs() < 2e-6, "{ctx}");
        assert!(close(a.tau, e[1], 1e-3, 0.0) && close(b.tau, e[2], 1e-3, 0.0), "{ctx}");
        if e[3] < 1e-30 {
            assert!(a.f < 1e-30 && a.pdf < 1e-30, "{ctx}");
        } else {
            assert!(close(a.f, e[3], 2e-3, 0.0) && close(a.pdf, e[4], 2e-3, 0.0), "{ctx}");
            assert!(close(b.f, a.f, 1e-5, 0.0), "not reciprocal: {ctx} / {}", b.f);
            worst[0] = worst[0].max((a.f / e[3] - 1.0).abs());
            worst[1] = worst[1].max((a.pdf / e[4] - 1.0).abs());
        }
        worst[2] = worst[2].max((a.tau / e[1] - 1.0).abs()).max((b.tau / e[2] - 1.0).abs());
        worst[3] = worst[3].max((a.alpha - e[0]).abs());
    }
    eprintln!(
        "vs hs_normalisation.txt §6: max rel err f {:.1e}, pdf {:.1e}, τ {:.1e}; max abs err α {:.1e}",
        worst[0], worst[1], worst[2], worst[3]
    );

    // (b) random configurations vs the CPU reference, with Fresnel (gold; glass from both sides).
    let mut rng = Rng(0x1234_5678_9abc_def1);
    let mut cases = Vec::new();
    for m in 0..g.mats.len() {
        for n in 0..400 {
            let dielectric = g.mats[m].dielectric;
            let so = if dielectric && n % 2 == 1 { -1.0 } else { 1.0 };
            let si = if dielectric && n % 4 >= 2 { -so } else { so };
            let wo = rng.hemisphere(so);
            let mut wi = rng.hemisphere(si);
            if n % 5 == 0 {
                // near the specular / refracted direction, where the lobe peaks
                let ek = if so > 0.0 { 1.0 } else { g.mats[m].eta[0] as f64 };
                let es = if si > 0.0 { 1.0 } else { g.mats[m].eta[0] as f64 };
                let mut xy = [
                    -ek / es * wo[0] + 0.05 * (rng.next() - 0.5),
                    -ek / es * wo[1] + 0.05 * (rng.next() - 0.5),
                ];
                let r2 = xy[0] * xy[0] + xy[1] * xy[1];
                if r2 > 0.98 {
                    xy = [xy[0] * 0.98 / r2.sqrt(), xy[1] * 0.98 / r2.sqrt()];
                }
                wi = [xy[0], xy[1], si * (1.0 - xy[0] * xy[0] - xy[1] * xy[1]).sqrt()];
            }
            cases.push(Case {
                mat: m,
                lambda: 380.0 + 400.0 * rng.next(),
                wo: d3(f3(wo)),
                wi: d3(f3(wi)),
                lobe: if si == so { 0 } else { 1 },
            });
        }
    }
    let out = eval(&mut g, "tests_hs_eval", &cases);
    let mut worst_f: f64 = 0.0;
    let mut worst_pdf: f64 = 0.0;
    for (c, o) in cases.iter().zip(&out) {
        let r = g.mats[c.mat].reference(false);
        let f = r.scatter_eval(c.lambda, c.wo, c.wi);
        let pdf = r.scatter_pdf(c.lambda, c.wo, c.wi);
        let ctx = format!(
            "mat {} λ {:.1} ω_o {:?} ω_i {:?}: GPU f {} pdf {} pmf {} {}, CPU f {f} pdf {pdf}",
            c.mat, c.lambda, c.wo, c.wi, o.f, o.pdf, o.pmf_r, o.pmf_t
        );
        assert!(o.finite, "{ctx}");
        // Values below ~1e-6 of the lobe's peak lose relative precision in f32 (exp of large
        // arguments); compare them on an absolute scale.
        let peak_r = r.scatter_eval(c.lambda, c.wo, [-c.wo[0], -c.wo[1], c.wo[2]]);
        let peak_t = if r.dielectric && !r.tir(c.wo) {
            let ek = if c.wo[2] > 0.0 { 1.0 } else { r.eta[0] };
            let es = if c.wo[2] > 0.0 { r.eta[0] } else { 1.0 };
            let xy = [-ek / es * c.wo[0], -ek / es * c.wo[1]];
            let z = -c.wo[2].signum() * (1.0 - xy[0] * xy[0] - xy[1] * xy[1]).max(0.0).sqrt();
            r.scatter_eval(c.lambda, c.wo, [xy[0], xy[1], z])
        } else {
            0.0
        };
        let f_scale = 1e-6 * (1.0 + peak_r.max(peak_t));
        // Near the facet's critical angle (transmitted facet cosine → 0) M_T is steep (∝ √c_t):
        // f32 rounding of the directions moves it by more than 1e-3 there.
        let facet_ct = {
            let (ei, eo) = (
                if c.wi[2] > 0.0 { 1.0 } else { r.eta[0] },
                if c.wo[2] > 0.0 { 1.0 } else { r.eta[0] },
            );
            let h: Vec<f64> = (0..3).map(|k| -(ei * c.wi[k] + eo * c.wo[k])).collect();
            let hl = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt().max(1e-12);
            let d = (h[0] * c.wo[0] + h[1] * c.wo[1] + h[2] * c.wo[2]) / hl;
            if c.wo[2] * c.wi[2] > 0.0 {
                1.0
            } else {
                d.abs()
            }
        };
        let rel = if facet_ct < 0.05 { 3e-2 } else { 1e-3 };
        assert!(close(o.f, f, rel, f_scale), "f: {ctx}");
        assert!(close(o.pdf, pdf, 1e-3, 1e-6), "pdf: {ctx}");
        assert!(
            close(o.scatter[0][0] as f64, o.f, 1e-5, 1e-30),
            "Mueller₀₀ ≠ f₀₀: {ctx}"
        );
        for lobe in [0, 1] {
            let p = r.specular_pmf(c.lambda, c.wo, lobe);
            let gp = if lobe == 0 { o.pmf_r } else { o.pmf_t };
            assert!(close(gp, p, 1e-4, 1e-6), "pmf {lobe}: {ctx} (CPU {p})");
        }
        assert!(
            close(o.alpha, r.specular_fraction(c.lambda, c.wo[2]), 1e-5, 1e-7),
            "α: {ctx}"
        );
        if f > 1e-3 * f_scale * 1e6 {
            worst_f = worst_f.max((o.f / f - 1.0).abs());
        }
        if pdf > 1e-3 {
            worst_pdf = worst_pdf.max((o.pdf / pdf - 1.0).abs());
        }
        // Mueller structure of §3.2: [[A, B, 0, 0], [B, A, 0, 0], [0, 0, C, D], [0, 0, −D, C]]
        let m = o.scatter;
        assert!(
            close(m[1][1] as f64, m[0][0] as f64, 1e-5, 1e-30) && m[2][0] == 0.0 && m[0][2] == 0.0,
            "{ctx}"
        );
        assert!((m[3][2] + m[2][3]).abs() <= 1e-5 * m[0][0].abs() + 1e-30, "{ctx}");
    }
    eprintln!("GPU vs CPU reference: max rel err f {worst_f:.1e}, pdf {worst_pdf:.1e}");

    // (c) specular Mueller matrices: α M_R at the mirror direction, α_T M_T at the refracted one.
    let mut cases = Vec::new();
    for m in [0, n_oracle, n_oracle + 1] {
        for th in [0.0, 30.0, 60.0, 85.0] {
            for side in [1.0, -1.0] {
                if !g.mats[m].dielectric && side < 0.0 {
                    continue;
                }
                let mut wo = dir(th, 40.0);
                wo[2] *= side;
                let mirror = [-wo[0], -wo[1], wo[2]];
                cases.push(Case {
                    mat: m,
                    lambda: 550.0,
                    wo,
                    wi: mirror,
                    lobe: 0,
                });
                let ek = if side > 0.0 { 1.0 } else { 1.5 };
                let es = if side > 0.0 { 1.5 } else { 1.0 };
                let xy = [-ek / es * wo[0], -ek / es * wo[1]];
                let r2 = xy[0] * xy[0] + xy[1] * xy[1];
                if g.mats[m].dielectric && r2 < 1.0 {
                    cases.push(Case {
                        mat: m,
                        lambda: 550.0,
                        wo,
                        wi: [xy[0], xy[1], -side * (1.0 - r2).sqrt()],
                        lobe: 1,
                    });
                }
            }
        }
    }
    let out = eval(&mut g, "tests_hs_eval", &cases);
    for (c, o) in cases.iter().zip(&out) {
        let r = g.mats[c.mat].reference(false);
        let eta = [g.mats[c.mat].eta[0] as f64, g.mats[c.mat].eta[1] as f64];
        let kv = hs::vacuum_wavenumber(c.lambda);
        let expect = if c.lobe == 0 {
            let (k, rel) = if c.wo[2] > 0.0 {
                (kv, eta)
            } else {
                (kv * eta[0], [1.0 / eta[0], 0.0])
            };
            r.surface.alpha(k, c.wo[2].abs()) * hs::fresnel_reflectance(c.wi[2].abs(), rel)
        } else {
            let rel = if c.wi[2] > 0.0 { eta } else { [1.0 / eta[0], 0.0] };
            r.alpha_t(c.lambda, c.wi) * hs::fresnel_transmittance_radiance(c.wi[2].abs(), rel)
        };
        assert!(
            o.finite && close(o.specular[0][0] as f64, expect, 2e-5, 1e-7),
            "{:?}: {} vs {expect}",
            c.wo,
            o.specular[0][0]
        );
    }
    common::assert_no_validation_errors();
}

// ---------------------------------------------------------------------------------------------
// 2. Chi-square goodness of fit of the samplers

const GRID: SphereGrid = SphereGrid { n_cos: 80, n_phi: 80 };
const SAMPLES: usize = 1 << 19;

/// One sampler configuration: material (None = Lambertian with shading normal `ns`), known ω_o.
struct ChiConfig {
    name: String,
    mat: Option<usize>,
    lambda: f64,
    wo: [f64; 3],
    ns: [f64; 3],
}

/// Runs one chi-square test; returns its p-value.
fn chi_square_one(g: &mut Gpu, c: &ChiConfig, seed: u32) -> f64 {
    let (mat, eta, mode_sample, mode_pdf) = match c.mat {
        Some(m) => (m, g.mats[m].eta, 0.0, 2.0),
        None => (0, [1.0, 0.0], 3.0, 4.0),
    };
    let (wo, ns) = (f3(c.wo), f3(c.ns));
    let header = |mode: f32, na: usize, nb: usize| {
        vec![
            [wo[0], wo[1], wo[2], c.lambda as f32],
            [eta[0], eta[1], mat as f32, mode],
            [na as f32, nb as f32, f32::from_bits(seed), 0.0],
            [ns[0], ns[1], ns[2], 0.0],
        ]
    };
    let samples = g.run("tests_hs_sample", &header(mode_sample, 0, 0), SAMPLES, 2 * SAMPLES);
    let cells = g.run(
        "tests_hs_sample",
        &header(mode_pdf, GRID.n_cos, GRID.n_phi),
        GRID.cells(),
        2 * GRID.cells(),
    );
    let n = SAMPLES as f64;
    let mut observed = vec![0.0; GRID.cells() + 2];
    let mut failed = 0usize;
    for s in samples.chunks(2) {
        match s[0][3] as u32 {
            0 => failed += 1,
            1 => observed[GRID.cell([s[0][0], s[0][1], s[0][2]])] += 1.0,
            2 => observed[GRID.cells()] += 1.0,
            _ => observed[GRID.cells() + 1] += 1.0,
        }
        assert!(
            s[0].iter().chain(s[1].iter()).all(|v| v.is_finite()),
            "{}: non-finite sample {s:?}",
            c.name
        );
    }
    let mut expected: Vec<f64> = cells.chunks(2).map(|v| v[0][0] as f64 * n).collect();
    let (pmf_r, pmf_t) = if c.mat.is_some() {
        let o = eval(
            g,
            "tests_hs_eval",
            &[Case {
                mat,
                lambda: c.lambda,
                wo: c.wo,
                wi: c.wo,
                lobe: 0,
            }],
        );
        (o[0].pmf_r, o[0].pmf_t)
    } else {
        (0.0, 0.0)
    };
    expected.push(pmf_r * n);
    expected.push(pmf_t * n);
    let total: f64 = expected.iter().sum();
    assert!(
        (failed as f64) < 1e-4 * n,
        "{}: {failed} of {SAMPLES} samples failed",
        c.name
    );
    assert!(
        (total / n - 1.0).abs() < 2e-3,
        "{}: pdf + pmfs integrate to {} (expected 1)",
        c.name,
        total / n
    );
    let r = chi_square::pearson(&observed, &expected, 5.0).unwrap_or_else(|e| panic!("{}: {e}", c.name));
    eprintln!(
        "  χ² {:<44} p = {:.4}  (χ² = {:.1}, dof {}, pooled {}, mass {:.5}, spec {:.4}/{:.4}, failed {failed})",
        c.name,
        r.p_value,
        r.statistic,
        r.dof,
        r.pooled,
        total / n,
        pmf_r,
        pmf_t
    );
    r.p_value
}

#[test]
fn chi_square_harvey_shack_and_lambertian_samplers() {
    // slow statistical test: 32 configurations × 2^19 samples, 6,400 cells each (~25 s)
    let surfaces = [
        (
            "ABC T=0.05 C=3 σ=0.1",
            RoughSurface {
                sigma_h_um: 0.1,
                psd: abc(0.05, 3.0),
            },
        ),
        (
            "Gauss ℓ=0.5 σ=0.1",
            RoughSurface {
                sigma_h_um: 0.1,
                psd: gauss(0.5),
            },
        ),
        (
            "ABC T=1 C=2.2 σ=0.1",
            RoughSurface {
                sigma_h_um: 0.1,
                psd: abc(1.0, 2.2),
            },
        ),
        (
            "Gauss ℓ=1.5 σ=0.05",
            RoughSurface {
                sigma_h_um: 0.05,
                psd: gauss(1.5),
            },
        ),
    ];
    let mut mats = Vec::new();
    for (_, s) in &surfaces {
        mats.push(Mat::new(*s, false, GOLD));
    }
    for (_, s) in &surfaces[..2] {
        mats.push(Mat::new(*s, true, GLASS));
    }
    let mut g = Gpu::new(mats);
    let mut configs = Vec::new();
    let lambdas = [550.0, 450.0, 633.0, 700.0, 410.0];
    let conductor_angles: [&[f64]; 4] = [
        &[0.0, 30.0, 60.0, 85.0, 89.0],
        &[0.0, 30.0, 60.0, 85.0, 89.0],
        &[0.0, 60.0, 89.0],
        &[30.0, 89.0],
    ];
    for (m, (name, _)) in surfaces.iter().enumerate() {
        for (a, th) in conductor_angles[m].iter().enumerate() {
            configs.push(ChiConfig {
                name: format!("conductor {name} θ_o={th}"),
                mat: Some(m),
                lambda: lambdas[(a + m) % 5],
                wo: dir(*th, 37.0),
                ns: [0.0, 0.0, 1.0],
            });
        }
    }
    let outside_angles: [&[f64]; 2] = [&[0.0, 30.0, 60.0, 85.0, 89.0], &[0.0, 45.0, 85.0, 89.0]];
    for (m, (name, _)) in surfaces[..2].iter().enumerate() {
        for (a, th) in outside_angles[m].iter().enumerate() {
            configs.push(ChiConfig {
                name: format!("dielectric {name} θ_o={th} outside"),
                mat: Some(4 + m),
                lambda: lambdas[(a + 2 * m) % 5],
                wo: dir(*th, 200.0),
                ns: [0.0, 0.0, 1.0],
            });
        }
    }
    for (m, th) in [(0, 0.0), (0, 30.0), (0, 45.0), (0, 70.0), (0, 89.0), (1, 60.0)] {
        let mut wo = dir(th, 123.0);
        wo[2] = -wo[2];
        configs.push(ChiConfig {
            name: format!("dielectric {} θ_o={th} inside", surfaces[m].0),
            mat: Some(4 + m),
            lambda: 550.0,
            wo,
            ns: [0.0, 0.0, 1.0],
        });
    }
    let tilted = {
        let v = [0.3f64, -0.2, 0.9];
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        [v[0] / l, v[1] / l, v[2] / l]
    };
    for (name, ns) in [("lambertian n=z", [0.0, 0.0, 1.0]), ("lambertian tilted n", tilted)] {
        configs.push(ChiConfig {
            name: name.into(),
            mat: None,
            lambda: 550.0,
            wo: [0.0, 0.0, 1.0],
            ns,
        });
    }
    chi_square::assert_family(
        &configs,
        |c| c.name.clone(),
        |i, c| chi_square_one(&mut g, c, 0x9e37_79b9 ^ (i as u32).wrapping_mul(0x85eb_ca6b)),
    );
    common::assert_no_validation_errors();
}

#[test]
fn chi_square_tail_function() {
    // Quantiles of the chi-square distribution (χ²_{0.95}(1), χ²_{0.99}(3), χ²_{0.95}(100),
    // χ²_{0.99}(1000)) and their upper-tail probabilities.
    for (x, k, p) in [
        (3.841458820694124, 1, 0.05),
        (11.344866730144373, 3, 0.01),
        (124.34211340400407, 100, 0.05),
        (1106.9689, 1000, 0.01),
    ] {
        let q = chi_square::gamma_q(0.5 * k as f64, 0.5 * x);
        assert!((q / p - 1.0).abs() < 1e-3, "Q({k}, {x}) = {q}, expected {p}");
    }
    assert!((chi_square::ln_gamma(10.0) - 362880f64.ln()).abs() < 1e-12);
    // The test can fail: a histogram drawn from a shifted distribution is rejected.
    let expected = vec![1000.0; 100];
    let mut observed = expected.clone();
    for (i, o) in observed.iter_mut().enumerate() {
        *o += if i < 50 { 60.0 } else { -60.0 };
    }
    let r = chi_square::pearson(&observed, &expected, 5.0).unwrap();
    assert!(r.p_value < 1e-6, "{r:?}");
    let mut zero = vec![10.0; 10];
    zero[3] = 0.0;
    assert!(chi_square::pearson(&[10.0; 10], &zero, 5.0).is_err());
}

// ---------------------------------------------------------------------------------------------
// 3. White furnace

/// α(θ_k) + ∫ f cos dω of the scatter lobe `lobe` with known direction ω_k, by stratified
/// sampling of the lobe on an n × n grid: (light side, camera side) scatter integrals.
fn lobe_integral(g: &mut Gpu, kernel: &str, mat: usize, lambda: f64, wk: [f64; 3], lobe: u32, n: usize) -> (f64, f64) {
    let eta = g.mats[mat].eta;
    let wk = f3(wk);
    let header = vec![
        [wk[0], wk[1], wk[2], lambda as f32],
        [eta[0], eta[1], mat as f32, 1.0],
        [n as f32, n as f32, 0.0, lobe as f32],
        [0.0, 0.0, 1.0, 0.0],
    ];
    let out = g.run(kernel, &header, n * n, 2 * n * n);
    let (mut l, mut c) = (0.0, 0.0);
    for o in out.chunks(2) {
        l += o[0][0] as f64;
        c += o[0][1] as f64;
    }
    (l / (n * n) as f64, c / (n * n) as f64)
}

#[test]
fn white_furnace() {
    let mut mats: Vec<Mat> = oracle_surfaces()
        .into_iter()
        .map(|s| Mat::new(s, false, GOLD))
        .collect();
    let n_oracle = mats.len();
    for s in [oracle_surfaces()[1], oracle_surfaces()[4]] {
        mats.push(Mat::new(s, true, GLASS));
    }
    let mut g = Gpu::new(mats);

    // (a) V4, M_R = I: light-side and camera-side albedo = 1 (hs_normalisation.txt §2: V4
    // within 2e-4, white_furnace.txt §4: 1.00000), on and off the table wavelengths.
    let mut worst: f64 = 0.0;
    for m in 0..n_oracle {
        for lambda in [550.0, 555.0] {
            for th in [0.0, 30.0, 60.0, 80.0, 85.0] {
                if lambda == 555.0 && (m % 2 == 1 || th == 30.0) {
                    continue;
                }
                let wk = dir(th, 15.0);
                let (l, c) = lobe_integral(&mut g, "tests_hs_sample_furnace", m, lambda, wk, 0, 192);
                let a = g.mats[m].reference(true).specular_fraction(lambda, wk[2]);
                let (al, ac) = (a + l, a + c);
                worst = worst.max((al - 1.0).abs()).max((ac - 1.0).abs());
                assert!(
                    (al - 1.0).abs() < 2e-3 && (ac - 1.0).abs() < 2e-3,
                    "surface {m} λ {lambda} θ {th}: light side {al}, camera side {ac}"
                );
            }
        }
    }
    eprintln!("furnace (quadrature, M_R = I, 8 surfaces × 5 angles at 550 nm, 4 × 4 at 555 nm): max |albedo − 1| = {worst:.2e}");

    // (b) camera-side Monte Carlo with the full backward sampler (specular + scatter branches),
    // as hs_normalisation.txt §4 (ABC T=0.05 σ=0.1 and Gauss ℓ=0.5 σ=0.1: E[w] = 1).
    for m in [1, 5] {
        for th in [0.0, 60.0, 80.0, 85.0] {
            let wo = f3(dir(th, 0.0));
            let header = vec![
                [wo[0], wo[1], wo[2], 550.0],
                [GOLD[0], GOLD[1], m as f32, 0.0],
                [0.0, 0.0, f32::from_bits(77 + m as u32), 0.0],
                [0.0, 0.0, 1.0, 1.0],
            ];
            let n = if th < 70.0 { 1 << 18 } else { 1 << 19 };
            let out = g.run("tests_hs_sample_furnace", &header, n, 2 * n);
            let w: Vec<f64> = out.chunks(2).map(|o| o[1][1] as f64).collect();
            let mean = w.iter().sum::<f64>() / w.len() as f64;
            let var = w.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (w.len() - 1) as f64;
            let se = (var / w.len() as f64).sqrt();
            eprintln!("  camera-side MC surface {m} θ_o={th}: E[w] = {mean:.5} ± {se:.5}");
            assert!(
                (mean - 1.0).abs() < 4.0 * se + 1e-3,
                "surface {m} θ_o {th}: E[w] = {mean} ± {se}"
            );
        }
    }

    // (c) gold (real Fresnel at the half vector): energy ≤ 1, and ≈ the normal-incidence R.
    for m in 0..n_oracle {
        for th in [0.0, 45.0, 80.0] {
            let wk = dir(th, 0.0);
            let (l, _) = lobe_integral(&mut g, "tests_hs_sample", m, 550.0, wk, 0, 128);
            let r = g.mats[m].reference(false);
            let e = r.specular_fraction(550.0, wk[2])
                * hs::fresnel_reflectance(wk[2], [GOLD[0] as f64, GOLD[1] as f64])
                + l;
            assert!(e <= 1.0 + 1e-3 && e > 0.75, "gold surface {m} θ {th}: energy {e}");
        }
    }

    // (d) rough dielectric, M = I: each lobe is normalised. Reflection (V4, exterior and
    // interior τ tables): α + ∫ f_R cos = 1 from both sides; transmission (normalised per
    // incident direction, docs/PHYSICS.md §6.4): α_T + ∫ f_T cos θ_t dω_t = 1 from the light side.
    for m in [n_oracle, n_oracle + 1] {
        for side in [1.0, -1.0] {
            for th in [0.0, 30.0, 45.0, 60.0, 85.0] {
                let mut wk = dir(th, 70.0);
                wk[2] *= side;
                let (l, c) = lobe_integral(&mut g, "tests_hs_sample_furnace", m, 550.0, wk, 0, 192);
                let (lt, _) = lobe_integral(&mut g, "tests_hs_sample_furnace", m, 550.0, wk, 1, 192);
                let r = g.mats[m].reference(true);
                let k = hs::vacuum_wavenumber(550.0) * if side > 0.0 { 1.0 } else { 1.5 };
                let a = r.surface.alpha(k, wk[2].abs());
                assert!(
                    (a + l - 1.0).abs() < 2e-3 && (a + c - 1.0).abs() < 2e-3,
                    "dielectric {m} side {side} θ {th}: R lobe light {} camera {}",
                    a + l,
                    a + c
                );
                let at = r.alpha_t(550.0, wk);
                assert!(
                    (at + lt - 1.0).abs() < 3e-3,
                    "dielectric {m} side {side} θ {th}: T lobe {}",
                    at + lt
                );
            }
        }
    }

    // (e) rough glass with Fresnel: light-side power balance R + T/(η_t/η_i)². Not a
    // conservation law of the spec's model (§6.4 [D], §11 item 7: the V4 R lobe and the T lobe are
    // normalised separately, Fresnel at the half vector): wide lobes lose energy at grazing
    // incidence from outside (T-lobe facets that cannot refract get M_T = 0), and from inside
    // beyond the critical angle the R lobe alone already carries ≈ 1 (F = 1 on most facets) while
    // the T scatter lobe adds (1 − α_T) T̄ on top: 1.34 for ABC T = 0.05 µm², σ_h = 0.1 µm at 60°
    // (OPEN: needs a joint R/T normalisation). Bounds: ≤ 1.01 from outside, ≤ 1.05 from inside
    // below the critical angle, a sanity bound beyond it.
    let mut balance = Vec::new();
    for m in [n_oracle, n_oracle + 1] {
        for side in [1.0, -1.0] {
            let mut line = String::new();
            for th in [0.0, 30.0, 60.0, 80.0] {
                let mut wk = dir(th, 0.0);
                wk[2] *= side;
                let (rl, _) = lobe_integral(&mut g, "tests_hs_sample", m, 550.0, wk, 0, 128);
                let (tl, _) = lobe_integral(&mut g, "tests_hs_sample", m, 550.0, wk, 1, 128);
                let r = g.mats[m].reference(false);
                let (rel, k, et2) = if side > 0.0 {
                    ([1.5, 0.0], hs::vacuum_wavenumber(550.0), 1.5f64 * 1.5)
                } else {
                    ([1.0 / 1.5, 0.0], hs::vacuum_wavenumber(550.0) * 1.5, 1.0 / 2.25)
                };
                let rs = r.surface.alpha(k, wk[2].abs()) * hs::fresnel_reflectance(wk[2].abs(), rel);
                let ts = r.alpha_t(550.0, wk) * hs::fresnel_transmittance_radiance(wk[2].abs(), rel);
                let e = rs + rl + (ts + tl) / et2;
                line += &format!(" θ={th}: {e:.4}");
                balance.push((m, side, th, e));
            }
            eprintln!(
                "  rough glass {m} {}: R + T/η² ={line}",
                if side > 0.0 { "outside" } else { "inside" }
            );
        }
    }
    for (m, side, th, e) in balance {
        let critical = (1.0f64 / 1.5).asin().to_degrees();
        let upper = if side > 0.0 {
            1.01
        } else if th < critical {
            1.05
        } else {
            1.5
        };
        assert!(e > 0.7 && e < upper, "rough glass {m} side {side} θ {th}: R + T = {e}");
    }
    common::assert_no_validation_errors();
}

// ---------------------------------------------------------------------------------------------
// 4. Limits

#[test]
fn finite_in_the_limits() {
    let surfaces = [
        RoughSurface {
            sigma_h_um: 0.0,
            psd: abc(0.05, 3.0),
        },
        RoughSurface {
            sigma_h_um: 1e-6,
            psd: gauss(3.0),
        },
        RoughSurface {
            sigma_h_um: 10.0,
            psd: abc(1.0, 2.2),
        },
        RoughSurface {
            sigma_h_um: 0.1,
            psd: abc(1.0, 1.01),
        },
        RoughSurface {
            sigma_h_um: 0.1,
            psd: gauss(50.0),
        },
        RoughSurface {
            sigma_h_um: 0.3,
            psd: abc(1e-4, 9.0),
        },
    ];
    let mut mats = Vec::new();
    for s in &surfaces {
        mats.push(Mat::new(*s, false, GOLD));
        mats.push(Mat::new(*s, true, GLASS));
    }
    mats.push(Mat::new(surfaces[2], true, [1.0, 0.0])); // index-matched
    let mut g = Gpu::new(mats);
    let dirs: Vec<[f64; 3]> = vec![
        [0.0, 0.0, 1.0],
        [1e-7, 0.0, 1.0],
        dir(30.0, 10.0),
        dir(60.0, 200.0),
        dir(89.9, 45.0),
        [1.0 - 1e-7, 0.0, 4.5e-4],
        [(1.0f64 - 1e-14).sqrt(), 0.0, 1e-7],
        [0.0, 1.0, 1e-7],
    ];
    let mut cases = Vec::new();
    for m in 0..g.mats.len() {
        for wo in &dirs {
            for wi in &dirs {
                for (so, si) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                    let wo = [wo[0], wo[1], so * wo[2]];
                    cases.push(Case {
                        mat: m,
                        lambda: 380.0,
                        wo,
                        wi: [wi[0], wi[1], si * wi[2]],
                        lobe: 0,
                    });
                    cases.push(Case {
                        mat: m,
                        lambda: 780.0,
                        wo,
                        wi: [-wo[0], -wo[1], si * wo[2]],
                        lobe: 1,
                    });
                    cases.push(Case {
                        mat: m,
                        lambda: 555.0,
                        wo,
                        wi: [-wo[0], -wo[1], -wo[2]],
                        lobe: 1,
                    });
                }
            }
        }
    }
    let out = eval(&mut g, "tests_hs_eval", &cases);
    for (c, o) in cases.iter().zip(&out) {
        assert!(o.finite, "non-finite: mat {} ω_o {:?} ω_i {:?}", c.mat, c.wo, c.wi);
        assert!(o.f >= 0.0 && o.pdf >= 0.0 && o.pmf_r >= 0.0 && o.pmf_t >= 0.0 && o.lobe_pdf >= 0.0);
        assert!(o.pmf_r + o.pmf_t <= 1.0 + 1e-6);
        if c.mat < 2 {
            // σ_h = 0: α = 1, no scatter lobe, the delta branch takes everything
            assert!(
                o.alpha == 1.0 && o.f == 0.0 && o.pdf == 0.0,
                "σ_h = 0: {:?}",
                (o.alpha, o.f, o.pdf)
            );
        }
    }
    // the sampler in the same limits: finite outputs, consistent codes
    for m in 0..g.mats.len() {
        for wo in &dirs {
            for so in [1.0, -1.0] {
                let wo = f3([wo[0], wo[1], so * wo[2]]);
                let eta = g.mats[m].eta;
                let header = vec![
                    [wo[0], wo[1], wo[2], 500.0],
                    [eta[0], eta[1], m as f32, 0.0],
                    [0.0, 0.0, f32::from_bits(m as u32 * 7 + 1), 0.0],
                    [0.0, 0.0, 1.0, 1.0],
                ];
                let out = g.run("tests_hs_sample", &header, 4096, 2 * 4096);
                for s in out.chunks(2) {
                    assert!(
                        s[0].iter().chain(s[1].iter()).all(|v| v.is_finite()),
                        "mat {m} ω_o {wo:?}: {s:?}"
                    );
                    if s[0][3] != 0.0 {
                        assert!(s[1][0] > 0.0, "accepted sample with pdf 0: mat {m} ω_o {wo:?}: {s:?}");
                    }
                    if m < 2 && s[0][3] != 0.0 {
                        assert!(s[0][3] >= 2.0, "σ_h = 0 must only take the delta branch");
                    }
                }
            }
        }
    }
    common::assert_no_validation_errors();
}

/// 550 nm, the oracle tables' wavelength.
const LAM: f64 = 550.0;

/// hs_normalisation.txt §6: V4 point values (F = 1, floored ξ, known direction ω_i).
/// Columns: α_i, τ(μ_i), τ(μ_o), f_V4, pdf. Tolerance: τ rel 1e-3, f and pdf rel 2e-3
/// (τ is interpolated from its 64-node table here; the oracle interpolates χ instead).
#[test]
fn cpu_reference_matches_the_oracle_v4_point_values() {
    let rows = common::oracle_values::V4_POINT_VALUES;
    let pairs = [
        (0.0, 10.0, 0.0),
        (30.0, 30.0, 180.0),
        (30.0, 40.0, 180.0),
        (60.0, 45.0, 90.0),
    ];
    for (si, rs) in oracle_surfaces().into_iter().enumerate() {
        let tables = &cached_tables(rs, false, 1.0);
        let s = &HsSurface::new(&rs);
        // The f32 surface round trip changes T by ~1e-7 relative: negligible here.
        let r = HsReference {
            surface: *s,
            tables,
            dielectric: false,
            eta: [1.0, 0.0],
            unit_fresnel: true,
        };
        for (pi, &(ti, to, po)) in pairs.iter().enumerate() {
            let e = rows[4 * si + pi];
            let (wi, wo) = (dir(ti, 0.0), dir(to, po));
            let ai = r.specular_fraction(LAM, wi[2]);
            let tau_i = hs::table_lookup(tables, 0, LAM, wi[2]);
            let tau_o = hs::table_lookup(tables, 0, LAM, wo[2]);
            // known direction = the oracle's ω_i: pass it as ω_o of the sampler.
            let f = r.scatter_eval(LAM, wo, wi);
            let pdf = r.scatter_pdf(LAM, wi, wo);
            let ctx = format!("surface {si} pair {pi}: {:?} vs {e:?}", (ai, tau_i, tau_o, f, pdf));
            assert!((ai - e[0]).abs() < 1e-6, "{ctx}");
            assert!(
                (tau_i / e[1] - 1.0).abs() < 1e-3 && (tau_o / e[2] - 1.0).abs() < 1e-3,
                "{ctx}"
            );
            assert!(
                (f / e[3] - 1.0).abs() < 2e-3 && (pdf / e[4] - 1.0).abs() < 2e-3,
                "{ctx}"
            );
            assert!(
                (f - r.scatter_eval(LAM, wi, wo)).abs() <= 1e-12 * f,
                "not reciprocal: {ctx}"
            );
        }
    }
}

/// N_T from the table vs direct quadrature and vs an independent brute-force 2D integral;
/// the transmission lobe is normalised: α_T + ∫ lobe cos θ_t dω_t = 1 for M_T = I.
#[test]
fn cpu_reference_transmission_lobe_is_normalised() {
    let rs = RoughSurface {
        sigma_h_um: 0.1,
        psd: abc(0.05, 3.0),
    };
    let s = HsSurface::new(&rs);
    let n = 1.5;
    let tables = hs::harvey_shack_tables(&rs, |_| n as f32, true);
    let kv = hs::vacuum_wavenumber(LAM);
    // brute force: mass of p on a polar grid of the disk
    for (ei, et, mu) in [(1.0, n, 0.7), (n, 1.0, 0.9), (n, 1.0, 0.6)] {
        let sn = (1.0f64 - mu * mu).sqrt();
        let (rc, rr) = (kv * ei * sn, kv * et);
        let m = 1000;
        let mut bf = 0.0;
        for a in 0..m {
            let r = rr * (a as f64 + 0.5) / m as f64;
            for b in 0..m {
                let ph = 2.0 * PI * (b as f64 + 0.5) / m as f64;
                let (x, y) = (rc + r * ph.cos(), r * ph.sin());
                bf += s.psd.density(x * x + y * y) * r * (rr / m as f64) * (2.0 * PI / m as f64);
            }
        }
        let q = s.n_transmission(kv, ei, et, mu);
        assert!((q / bf - 1.0).abs() < 1e-5, "N_T {q} vs brute force {bf}");
    }
    let r = HsReference {
        surface: s,
        tables: &tables,
        dielectric: true,
        eta: [n, 0.0],
        unit_fresnel: true,
    };
    let mut worst_interp: f64 = 0.0;
    for side in [1.0f64, -1.0] {
        let (ei, et) = if side > 0.0 { (1.0, n) } else { (n, 1.0) };
        for th in [0.0f64, 20.0, 40.0, 41.5, 42.0, 45.0, 60.0, 80.0, 88.0] {
            let mu = th.to_radians().cos();
            let sec = if side > 0.0 {
                hs::SECTION_NT_EXTERIOR
            } else {
                hs::SECTION_NT_INTERIOR
            };
            let exact = s.n_transmission(kv, ei, et, mu);
            let tab = hs::table_lookup(&tables, sec, LAM, mu);
            worst_interp = worst_interp.max((tab / exact - 1.0).abs());
            // ∫ lobe cos dω_t on a (cos θ_t, φ) grid of the other hemisphere
            let wi = [th.to_radians().sin(), 0.0, side * mu];
            let m = 400;
            let mut integral = 0.0;
            for a in 0..m {
                let u = (a as f64 + 0.5) / m as f64; // c = 1 − u², dc = 2u du
                let c = 1.0 - u * u;
                let st = (1.0 - c * c).sqrt();
                for b in 0..2 * m {
                    let ph = PI * (b as f64 + 0.5) / m as f64;
                    let wo = [st * ph.cos(), st * ph.sin(), -side * c];
                    integral += r.scatter_eval(LAM, wo, wi) * c * 2.0 * u / m as f64 * (PI / m as f64);
                }
            }
            let total = r.alpha_t(LAM, wi) + integral;
            let expect = 1.0 + (1.0 - r.alpha_t(LAM, wi)) * (exact / tab - 1.0);
            assert!(
                (total - expect).abs() < 3e-3,
                "side {side} θ {th}: α_T + ∫ = {total}, expected {expect} (N_T table {tab}, exact {exact})"
            );
        }
    }
    eprintln!("max relative N_T interpolation error at the test angles: {worst_interp:.2e}");
    assert!(worst_interp < 2e-3, "N_T interpolation error {worst_interp}");
}
