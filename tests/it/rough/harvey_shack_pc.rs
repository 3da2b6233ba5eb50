//! Partially-coherent Harvey–Shack lobe (docs/PHYSICS.md §6.4 "Partially-coherent form", §5.5 Σ_surf)
//! and the pc-sampling mode (glsl/bsdf/harvey_shack.glsl: hs_psd_density_pc, hs_scatter_*_pc,
//! hs_sample_pc, hs_scatter_pdf_pc), with the test kernel glsl/tests/hs_pc.comp:
//! 1. hs_psd_density_pc against rough_surface_hs.txt §4 and against a brute-force 2D convolution
//!    (f64) for anisotropic, correlated Σ; Σ = 0 bit-identical to the coherent density;
//! 2. the lobe, Mueller matrix and f₀₀ with Σ threaded through reflection and transmission:
//!    Σ = 0 bit-identical to the coherent functions, Σ > 0 scales them by (p ⋆ N)(ζ)/p(ζ) at the
//!    lobe's ζ, smooth and finite from Σ = 1e-12 to 1e4 µm⁻² and at grazing ω_o;
//! 3. chi-square goodness of fit of hs_sample_pc against hs_scatter_pdf_pc, failed samples (ζ
//!    outside the propagating disk) counted as the missing mass of the sub-probability density.
use crate::common;
use crate::common::kernel::MaterialKernels;
use common::chi_square::{self, SphereGrid};
use glint::bsdf_tables::harvey_shack::{self as hs, HsSurface, PsdModel};
use glint::layout::{self, GpuMaterial};
use glint::scene::{Psd, RoughSurface};
use std::f64::consts::PI;

const KERNEL: &str = "tests_hs_pc";
const GOLD: [f32; 2] = [0.2917, 2.3914];
const GLASS: [f32; 2] = [1.5, 0.0];

// ---------------------------------------------------------------------------------------------
// f64 reference

#[derive(Clone, Copy, Debug)]
enum P {
    Abc { t: f64, c: f64 },
    Gauss { l: f64 },
}

impl P {
    /// The unit-mass PSD density p at |ζ|² (§6.4 table).
    fn density(self, r2: f64) -> f64 {
        match self {
            P::Abc { t, c } => (c - 1.0) * t / (2.0 * PI) * (1.0 + t * r2).powf(-(c + 1.0) / 2.0),
            P::Gauss { l } => l * l / (4.0 * PI) * (-l * l * r2 / 4.0).exp(),
        }
    }

    /// GpuMaterial.surface of this PSD.
    fn surface(self, sigma_h: f32) -> [f32; 4] {
        match self {
            P::Abc { t, c } => [sigma_h, layout::PSD_ABC as f32, t as f32, c as f32],
            P::Gauss { l } => [sigma_h, layout::PSD_GAUSSIAN as f32, l as f32, 0.0],
        }
    }

    /// The PSD of a GpuMaterial.surface (the f32 parameters the GPU sees).
    fn of(s: [f32; 4]) -> P {
        if s[1] > 0.5 {
            P::Gauss { l: s[2] as f64 }
        } else {
            P::Abc {
                t: s[2] as f64,
                c: s[3] as f64,
            }
        }
    }
}

/// N(z; 0, b I + Σ), Σ = (Σxx, Σxy, Σyy).
fn normal2(z: [f64; 2], b: f64, s: [f64; 3]) -> f64 {
    let det = b * (b + s[0] + s[2]) + (s[0] * s[2] - s[1] * s[1]).max(0.0);
    let q =
        b * (z[0] * z[0] + z[1] * z[1]) + (s[2] * z[0] * z[0] - 2.0 * s[1] * z[0] * z[1] + s[0] * z[1] * z[1]).max(0.0);
    (-0.5 * q / det).exp() / (2.0 * PI * det.sqrt())
}

/// (p ⋆ N(0, Σ))(ζ): Gaussian closed form; ABC Gamma scale mixture with 4000 trapezoid nodes on
/// a range far wider than the GPU's (a quadrature-converged reference).
fn pc_mixture(p: P, z: [f64; 2], s: [f64; 3]) -> f64 {
    match p {
        P::Gauss { l } => normal2(z, 2.0 / (l * l), s),
        P::Abc { t, c } => {
            let a = 0.5 * (c - 1.0);
            let cc = a.ln();
            let (lo, hi) = ((-40.0f64).min(cc - 40.0), 8.0f64.max(cc + 8.0));
            let n = 4000;
            let h = (hi - lo) / (n - 1) as f64;
            let lg = chi_square::ln_gamma(a);
            let mut sum = 0.0;
            for j in 0..n {
                let u = lo + h * j as f64;
                let w = (a * u - u.exp() - lg).exp() * if j == 0 || j == n - 1 { 0.5 } else { 1.0 };
                sum += w * normal2(z, (-u).exp() / (2.0 * t), s);
            }
            h * sum
        }
    }
}

/// Brute-force 2D convolution ∫ N(x; 0, Σ) p(ζ − x) d²x: x = L y with Σ = L Lᵀ from the
/// eigen-decomposition (valid for singular Σ too), trapezoid rule on a (2·span/h + 1)² grid of
/// y ∈ [−span, span]² with the standard normal weight.
fn brute_force(p: P, z: [f64; 2], s: [f64; 3], n: usize, span: f64) -> f64 {
    let tr = s[0] + s[2];
    let d = (0.25 * (s[0] - s[2]) * (s[0] - s[2]) + s[1] * s[1]).sqrt();
    let (l1, l2) = (0.5 * tr + d, (0.5 * tr - d).max(0.0));
    let v1 = if s[1] != 0.0 {
        let v = [l1 - s[2], s[1]];
        let n = (v[0] * v[0] + v[1] * v[1]).sqrt();
        [v[0] / n, v[1] / n]
    } else if s[0] >= s[2] {
        [1.0, 0.0]
    } else {
        [0.0, 1.0]
    };
    let v2 = [-v1[1], v1[0]];
    let (a1, a2) = (l1.sqrt(), l2.sqrt());
    let h = 2.0 * span / (n - 1) as f64;
    let phi: Vec<f64> = (0..n)
        .map(|i| {
            let y = -span + h * i as f64;
            h * (-0.5 * y * y).exp() / (2.0 * PI).sqrt()
        })
        .collect();
    let mut sum = 0.0;
    for i in 0..n {
        let y1 = -span + h * i as f64;
        for j in 0..n {
            let y2 = -span + h * j as f64;
            let x = [a1 * y1 * v1[0] + a2 * y2 * v2[0], a1 * y1 * v1[1] + a2 * y2 * v2[1]];
            let (dx, dy) = (z[0] - x[0], z[1] - x[1]);
            sum += phi[i] * phi[j] * p.density(dx * dx + dy * dy);
        }
    }
    sum
}

fn rel_err(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

// ---------------------------------------------------------------------------------------------
// GPU harness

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

/// A material: its GpuMaterial (table_offset set by `Gpu::new`), its table (empty: only the
/// density / sampling functions, which read no table) and η.
struct Mat {
    gpu: GpuMaterial,
    tables: Vec<f32>,
    eta: [f32; 2],
}

impl Mat {
    fn bare(p: P, sigma_h: f32, dielectric: bool, eta: [f32; 2]) -> Mat {
        let mut gpu = GpuMaterial {
            kind: if dielectric {
                layout::MATERIAL_ROUGH_DIELECTRIC
            } else {
                layout::MATERIAL_ROUGH_CONDUCTOR
            },
            ..Default::default()
        };
        gpu.surface = p.surface(sigma_h);
        Mat {
            gpu,
            tables: Vec::new(),
            eta,
        }
    }

    /// With the τ / N_T tables of src/bsdf_tables/harvey_shack.rs (for hs_scatter_eval).
    fn tabled(s: RoughSurface, dielectric: bool, eta: [f32; 2]) -> Mat {
        let surface = HsSurface::new(&s);
        let p = match surface.psd {
            PsdModel::Abc { t, c } => P::Abc { t, c },
            PsdModel::Gaussian { l } => P::Gauss { l },
        };
        let mut m = Mat::bare(p, s.sigma_h_um, dielectric, eta);
        m.tables = hs::harvey_shack_tables(&s, |_| eta[0], dielectric);
        m
    }

    fn psd(&self) -> P {
        P::of(self.gpu.surface)
    }
}

/// The pc test kernel with a set of materials bound.
struct Gpu {
    kernels: MaterialKernels,
    mats: Vec<Mat>,
}

impl Gpu {
    fn new(mut mats: Vec<Mat>) -> Gpu {
        // A dummy spectrum first, so that no table sits at offset 0.
        let mut spectra = vec![0.0f32; layout::SPECTRUM_SAMPLES as usize];
        for m in &mut mats {
            if !m.tables.is_empty() {
                m.gpu.table_offset = spectra.len() as u32;
                spectra.extend_from_slice(&m.tables);
            }
        }
        let gm: Vec<GpuMaterial> = mats.iter().map(|m| m.gpu).collect();
        Gpu {
            kernels: MaterialKernels::new("hs pc", &gm, &spectra),
            mats,
        }
    }

    /// Runs `KERNEL` on `threads` threads with `input`, returns `outputs` vec4s.
    fn run(&mut self, input: &[[f32; 4]], threads: usize, outputs: usize) -> Vec<[f32; 4]> {
        self.kernels.run(KERNEL, input, threads, outputs)
    }
}

/// One op-0 / op-1 case of hs_pc.comp.
#[derive(Clone, Copy, Debug)]
struct Case {
    mat: usize,
    lambda: f64,
    /// ω_o (op 1) or (ζ.x, ζ.y, 0) (op 0)
    wo: [f32; 3],
    wi: [f32; 3],
    sigma: [f64; 3],
    sigma_iso: f64,
}

fn run_cases(g: &mut Gpu, op: u32, cases: &[Case]) -> Vec<[[f32; 4]; 12]> {
    let mut input = vec![[op as f32, 0.0, 0.0, 0.0]];
    for c in cases {
        let eta = g.mats[c.mat].eta;
        input.push([c.wo[0], c.wo[1], c.wo[2], c.lambda as f32]);
        input.push([c.wi[0], c.wi[1], c.wi[2], c.mat as f32]);
        input.push([eta[0], eta[1], c.sigma_iso as f32, 0.0]);
        input.push([c.sigma[0] as f32, c.sigma[1] as f32, c.sigma[2] as f32, 0.0]);
    }
    let out = g.run(&input, cases.len(), 12 * cases.len());
    out.chunks(12).map(|o| o.try_into().unwrap()).collect()
}

fn f3(v: [f64; 3]) -> [f32; 3] {
    [v[0] as f32, v[1] as f32, v[2] as f32]
}

fn d3(v: [f32; 3]) -> [f64; 3] {
    [v[0] as f64, v[1] as f64, v[2] as f64]
}

fn dir(theta_deg: f64, phi_deg: f64) -> [f64; 3] {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]
}

/// Σ in f32, as the GPU sees it (the reference uses the same rounded values).
fn sig32(s: [f64; 3]) -> [f64; 3] {
    [s[0] as f32 as f64, s[1] as f32 as f64, s[2] as f32 as f64]
}

// ---------------------------------------------------------------------------------------------
// 1. The convolved density

/// rough_surface_hs.txt §4: Σ = [[0.8, 0.2], [0.2, 0.3]] µm⁻²; (PSD, ζ, value) with the
/// Gaussian closed forms and the ABC brute-force ("numeric") values.
const ORACLE_SIGMA: [f64; 3] = [0.8, 0.2, 0.3];
const ORACLE_S4: [(P, [f64; 2], f64); 18] = [
    (P::Gauss { l: 3.0 }, [0.0, 0.0], 2.264815e-01),
    (P::Gauss { l: 3.0 }, [0.5, -0.3], 1.701322e-01),
    (P::Gauss { l: 3.0 }, [1.5, 0.7], 6.350226e-02),
    (P::Gauss { l: 0.5 }, [0.0, 0.0], 1.862768e-02),
    (P::Gauss { l: 0.5 }, [0.5, -0.3], 1.825795e-02),
    (P::Gauss { l: 0.5 }, [1.5, 0.7], 1.595991e-02),
    (P::Abc { t: 1.0, c: 3.0 }, [0.0, 0.0], 1.297389e-01),
    (P::Abc { t: 1.0, c: 3.0 }, [0.5, -0.3], 1.056791e-01),
    (P::Abc { t: 1.0, c: 3.0 }, [3.0, 1.0], 6.227224e-03),
    (P::Abc { t: 1.0, c: 3.0 }, [8.0, -5.0], 4.085429e-05),
    (P::Abc { t: 1.0, c: 2.2 }, [0.0, 0.0], 8.936248e-02),
    (P::Abc { t: 1.0, c: 2.2 }, [0.5, -0.3], 7.508497e-02),
    (P::Abc { t: 1.0, c: 2.2 }, [3.0, 1.0], 7.077798e-03),
    (P::Abc { t: 1.0, c: 2.2 }, [8.0, -5.0], 1.461305e-04),
    (P::Abc { t: 0.05, c: 3.0 }, [0.0, 0.0], 1.443174e-02),
    (P::Abc { t: 0.05, c: 3.0 }, [0.5, -0.3], 1.402423e-02),
    (P::Abc { t: 0.05, c: 3.0 }, [3.0, 1.0], 7.294062e-03),
    (P::Abc { t: 0.05, c: 3.0 }, [8.0, -5.0], 5.480732e-04),
];

#[test]
fn convolved_density_matches_oracle_and_brute_force() {
    // PSDs of the brute-force comparison (the oracle's first, then C = 5, 9 and 1.2).
    let psds = [
        P::Gauss { l: 3.0 },
        P::Gauss { l: 0.5 },
        P::Abc { t: 1.0, c: 3.0 },
        P::Abc { t: 1.0, c: 2.2 },
        P::Abc { t: 0.05, c: 3.0 },
        P::Abc { t: 1.0, c: 5.0 },
        P::Abc { t: 0.2, c: 9.0 },
        P::Abc { t: 1.0, c: 1.2 },
    ];
    let mats: Vec<Mat> = psds.iter().map(|&p| Mat::bare(p, 0.1, false, GOLD)).collect();
    let mut g = Gpu::new(mats);
    let mat_of = |p: P| -> usize { psds.iter().position(|q| format!("{q:?}") == format!("{p:?}")).unwrap() };
    let case = |mat: usize, z: [f64; 2], sigma: [f64; 3]| Case {
        mat,
        lambda: 550.0,
        wo: [z[0] as f32, z[1] as f32, 0.0],
        wi: [0.0; 3],
        sigma,
        sigma_iso: 0.0,
    };

    // (a) the oracle's §4 numbers
    let cases: Vec<Case> = ORACLE_S4
        .iter()
        .map(|&(p, z, _)| case(mat_of(p), z, ORACLE_SIGMA))
        .collect();
    let out = run_cases(&mut g, 0, &cases);
    let mut worst = [0.0f64; 2];
    for (&(p, z, e), o) in ORACLE_S4.iter().zip(&out) {
        let v = o[0][0] as f64;
        let err = rel_err(v, e);
        assert!(
            o[0][2] == 1.0 && err < 2e-4,
            "{p:?} ζ {z:?}: GPU {v}, oracle {e} (rel {err:.1e})"
        );
        let i = matches!(p, P::Abc { .. }) as usize;
        worst[i] = worst[i].max(err);
    }
    eprintln!(
        "rough_surface_hs.txt §4 (Σ = [[0.8, 0.2], [0.2, 0.3]]): max rel err Gaussian closed form {:.1e}, ABC numeric {:.1e}",
        worst[0], worst[1]
    );

    // (b) anisotropic, correlated Σ vs a brute-force 2D convolution in f64
    let sigmas: [[f64; 3]; 5] = [
        [0.3, 0.12, 0.05],   // correlated, condition number ≈ 200
        [0.02, -0.015, 0.5], // anticorrelated, long along y
        [4.0, 1.5, 1.0],     // wider than most PSDs
        [1e-3, 5e-4, 2e-3],  // nearly coherent
        [0.8, 0.2, 0.3],     // the oracle's
    ];
    let zetas: [[f64; 2]; 6] = [
        [0.0, 0.0],
        [0.5, -0.3],
        [-0.4, 1.1],
        [1.2, 0.4],
        [3.0, 1.0],
        [8.0, -5.0],
    ];
    let mut cases = Vec::new();
    let mut refs = Vec::new();
    for (m, &p) in psds.iter().enumerate() {
        for &s in &sigmas {
            for &z in &zetas {
                let s32 = sig32(s);
                let z32 = [z[0] as f32 as f64, z[1] as f32 as f64];
                let r = brute_force(p, z32, s32, 641, 12.0);
                if r < 1e-20 {
                    continue; // far Gaussian tails (the grid's reach, and f32 exponents)
                }
                cases.push(case(m, z, s));
                refs.push((p, z, s, r, pc_mixture(p, z32, s32)));
            }
        }
    }
    let out = run_cases(&mut g, 0, &cases);
    let mut worst = vec![0.0f64; psds.len()];
    let mut worst_mix: f64 = 0.0;
    for ((c, &(p, z, s, r, mix)), o) in cases.iter().zip(&refs).zip(&out) {
        let v = o[0][0] as f64;
        let err = rel_err(v, r);
        assert!(
            o[0][2] == 1.0 && err < 2e-4,
            "{p:?} Σ {s:?} ζ {z:?}: GPU {v}, brute force {r} (rel {err:.1e})"
        );
        worst[c.mat] = worst[c.mat].max(err);
        worst_mix = worst_mix.max(rel_err(mix, r));
    }
    eprintln!(
        "anisotropic Σ vs brute-force convolution ({} points), max rel err per PSD:",
        cases.len()
    );
    for (p, w) in psds.iter().zip(&worst) {
        eprintln!("    {p:?}: {w:.1e}");
    }
    eprintln!("  (f64 reference mixture vs brute force: {worst_mix:.1e})");
    assert!(
        worst_mix < 1e-6,
        "the f64 reference mixture disagrees with the brute force: {worst_mix:.1e}"
    );

    // (c) Σ = 0: exactly the coherent density, bit for bit; a tiny Σ: within f32 rounding of it
    let mut cases = Vec::new();
    for m in 0..g.mats.len() {
        for &z in &zetas {
            for z in [z, [z[0] * 0.1, z[1] * 3.0], [1e-20, 0.0], [40.0, 0.0]] {
                cases.push(case(m, z, [0.0; 3]));
                cases.push(case(m, z, [1e-12, 0.0, 1e-12]));
            }
        }
    }
    let out = run_cases(&mut g, 0, &cases);
    let mut worst_tiny: f64 = 0.0;
    for (pair, o) in cases.chunks(2).zip(out.chunks(2)) {
        let (c0, c1) = (o[0][0], o[1][0]);
        assert!(
            c0[0].to_bits() == c0[1].to_bits(),
            "Σ = 0 not bit-identical: {:?}: {} vs {}",
            pair[0],
            c0[0],
            c0[1]
        );
        assert!(c1[2] == 1.0, "{:?}: {:?}", pair[1], c1);
        if c0[1] > 1e-30 {
            let e = rel_err(c1[0] as f64, c0[1] as f64);
            assert!(e < 1e-4, "Σ = 1e-12: {:?}: {} vs coherent {}", pair[1], c1[0], c0[1]);
            worst_tiny = worst_tiny.max(e);
        }
    }
    eprintln!("Σ = 0 bit-identical to hs_psd_density; Σ = 1e-12 I: max rel diff {worst_tiny:.1e}");
    common::assert_no_validation_errors();
}

// ---------------------------------------------------------------------------------------------
// 2. The lobe with Σ threaded through reflection and transmission

/// Deterministic xorshift for test directions.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn hemisphere(&mut self, side: f64) -> [f64; 3] {
        let z = self.next().max(1e-3);
        let p = 2.0 * PI * self.next();
        let r = (1.0 - z * z).sqrt();
        [r * p.cos(), r * p.sin(), side * z]
    }
}

#[test]
fn pc_lobe_threading_and_limits() {
    let mats = vec![
        Mat::tabled(
            RoughSurface {
                sigma_h_um: 0.1,
                psd: abc(0.05, 3.0),
            },
            false,
            GOLD,
        ),
        Mat::tabled(
            RoughSurface {
                sigma_h_um: 0.1,
                psd: gauss(0.5),
            },
            true,
            GLASS,
        ),
        Mat::tabled(
            RoughSurface {
                sigma_h_um: 0.05,
                psd: abc(1.0, 5.0),
            },
            true,
            GLASS,
        ),
    ];
    let mut g = Gpu::new(mats);
    let s0 = [0.3, 0.12, 0.05];
    let mut sigmas: Vec<[f64; 3]> = vec![
        [0.0; 3],
        [1e-12, 0.0, 1e-12],
        [1e-12, 1e-12, 1e-12], // singular (rank 1)
        [1e4, 0.0, 1e4],
        [1e4, 9999.5, 1e4], // huge and nearly singular
        [4.0, -1.5, 1.0],
    ];
    for eps in [1e-9, 1e-6, 1e-4, 1e-2, 1.0, 100.0] {
        sigmas.push([s0[0] * eps, s0[1] * eps, s0[2] * eps]);
    }
    // direction pairs: random R and T pairs (a fifth near the specular direction), plus grazing
    let mut rng = Rng(0x51ab_1e5e_ed00_c0de);
    let mut pairs: Vec<(usize, [f64; 3], [f64; 3])> = Vec::new();
    for m in 0..g.mats.len() {
        let dielectric = g.mats[m].gpu.kind == layout::MATERIAL_ROUGH_DIELECTRIC;
        for n in 0..48 {
            let so = if dielectric && n % 2 == 1 { -1.0 } else { 1.0 };
            let si = if dielectric && n % 4 >= 2 { -so } else { so };
            let wo = rng.hemisphere(so);
            let mut wi = rng.hemisphere(si);
            if n % 5 == 0 {
                let ek = if so > 0.0 { 1.0 } else { 1.5 };
                let es = if si > 0.0 { 1.0 } else { 1.5 };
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
            pairs.push((m, wo, wi));
        }
        let graze = [(1.0f64 - 1e-8).sqrt(), 0.0, 1e-4];
        for side in if dielectric { vec![1.0, -1.0] } else { vec![1.0] } {
            let wo = [graze[0], graze[1], side * graze[2]];
            pairs.push((m, wo, [-wo[0], -wo[1], wo[2]]));
            pairs.push((m, wo, dir(30.0, 180.0)));
            pairs.push((m, dir(40.0, 10.0), [0.0, -graze[0], side * graze[2]]));
            if dielectric {
                pairs.push((m, wo, [0.1, 0.2, -side * (0.95f64).sqrt()]));
            }
        }
    }
    let mut cases = Vec::new();
    for &(m, wo, wi) in &pairs {
        for &s in &sigmas {
            cases.push(Case {
                mat: m,
                lambda: 550.0,
                wo: f3(wo),
                wi: f3(wi),
                sigma: s,
                sigma_iso: 0.5 * (s[0] + s[2]),
            });
        }
    }
    let out = run_cases(&mut g, 1, &cases);
    let kv = hs::vacuum_wavenumber(550.0);
    let (mut worst_ratio, mut worst_pdf, mut worst_tiny): (f64, f64, f64) = (0.0, 0.0, 0.0);
    let (mut checked_r, mut checked_t) = (0, 0);
    for (c, o) in cases.iter().zip(&out) {
        let (wo, wi) = (d3(c.wo), d3(c.wi));
        let ctx = format!("mat {} ω_o {wo:?} ω_i {wi:?} Σ {:?}: {:?}", c.mat, c.sigma, &o[..3]);
        let (f_pc, f, pdf_pc, finite) = (o[0][0] as f64, o[0][1] as f64, o[0][2] as f64, o[0][3] == 1.0);
        assert!(finite && f_pc >= 0.0 && pdf_pc >= 0.0, "non-finite or negative: {ctx}");
        if c.sigma == [0.0; 3] {
            assert!(
                o[1][2] == 1.0,
                "Σ = 0: pc lobe / Mueller / f₀₀ not bit-identical to the coherent ones: {ctx}"
            );
            continue;
        }
        // ζ of the lobe (reflection: k(ω_i + ω_o); transmission: k_v(η_i ω_i + η_o ω_o))
        let p = g.mats[c.mat].psd();
        let med = |z: f64| if z > 0.0 { 1.0 } else { g.mats[c.mat].eta[0] as f64 };
        let (ei, eo) = if wo[2] * wi[2] > 0.0 {
            (med(wo[2]), med(wo[2]))
        } else {
            (med(wi[2]), med(wo[2]))
        };
        let zeta = [kv * (ei * wi[0] + eo * wo[0]), kv * (ei * wi[1] + eo * wo[1])];
        let s32 = sig32(c.sigma);
        let p0 = p.density(zeta[0] * zeta[0] + zeta[1] * zeta[1]);
        let ppc = pc_mixture(p, zeta, s32);
        // Mueller matrix = f₀₀ × the same Fresnel structure: M_pc = (f_pc / f) M
        if f > 1e-25 && p0 > 1e-30 {
            let ratio = ppc / p0;
            let got = f_pc / f;
            let e = rel_err(got, ratio);
            assert!(e < 2e-4, "ratio f_pc/f = {got}, (p⋆N)/p = {ratio} (rel {e:.1e}): {ctx}");
            worst_ratio = worst_ratio.max(e);
            if wo[2] * wi[2] > 0.0 {
                checked_r += 1;
            } else {
                checked_t += 1;
            }
            let (mp, mc) = (&o[4..8], &o[8..12]);
            assert!(rel_err(mp[0][0] as f64, f_pc) < 1e-5, "Mueller₀₀ ≠ f₀₀: {ctx}");
            for col in 0..4 {
                for row in 0..4 {
                    let want = got * mc[col][row] as f64;
                    assert!(
                        (mp[col][row] as f64 - want).abs() <= 2e-5 * mp[0][0] as f64 + 1e-30,
                        "M_pc[{col}][{row}] = {} vs {want}: {ctx}",
                        mp[col][row]
                    );
                }
            }
            if c.sigma[0] <= 1e-12 {
                worst_tiny = worst_tiny.max(rel_err(f_pc, f));
                assert!(rel_err(f_pc, f) < 1e-4, "Σ = 1e-12 jumps: {ctx}");
            }
        }
        // hs_lobe_pdf_pc = (p ⋆ N(0, σ_iso I))(ζ) (k_v η_i)² |cos θ_i|, ζ with the disk of ω_o
        let si = c.sigma_iso as f32 as f64;
        let (ek, es) = (med(wo[2]), med(wi[2]));
        let zs = [kv * (es * wi[0] + ek * wo[0]), kv * (es * wi[1] + ek * wo[1])];
        let lp = pc_mixture(p, zs, [si, 0.0, si]) * (kv * es).powi(2) * wi[2].abs();
        let valid = g.mats[c.mat].gpu.kind == layout::MATERIAL_ROUGH_DIELECTRIC || (wo[2] > 0.0 && wi[2] > 0.0);
        if valid && lp > 1e-25 {
            let e = rel_err(o[1][3] as f64, lp);
            assert!(e < 2e-4, "hs_lobe_pdf_pc {} vs {lp}: {ctx}", o[1][3]);
            worst_pdf = worst_pdf.max(e);
        }
    }
    assert!(
        checked_r > 100 && checked_t > 100,
        "too few checked cases: R {checked_r}, T {checked_t}"
    );
    eprintln!(
        "{} cases: Σ = 0 bit-identical; f_pc/f vs (p⋆N)/p at the lobe's ζ (R {checked_r}, T {checked_t} cases): max rel err {worst_ratio:.1e}; Σ = 1e-12: max |f_pc/f − 1| {worst_tiny:.1e}; hs_lobe_pdf_pc: max rel err {worst_pdf:.1e}",
        cases.len()
    );
    common::assert_no_validation_errors();
}

// ---------------------------------------------------------------------------------------------
// 3. Chi-square goodness of fit of hs_sample_pc against hs_scatter_pdf_pc

const GRID: SphereGrid = SphereGrid { n_cos: 80, n_phi: 80 };
const SAMPLES: usize = 1 << 19;
/// Gauss–Legendre sub-intervals per cell axis of the pdf quadrature (3 nodes each).
const PARTS: f32 = 3.0;

struct PcConfig {
    name: String,
    mat: usize,
    wo: [f64; 3],
    sigma_iso: f64,
    /// σ_iso of the pdf that is integrated (≠ sigma_iso: a control that must be rejected)
    pdf_sigma: f64,
}

fn header(op: u32, na: usize, nb: usize, param: f32, c: &PcConfig, sigma: f64, eta: [f32; 2]) -> Vec<[f32; 4]> {
    let wo = f3(c.wo);
    vec![
        [op as f32, na as f32, nb as f32, param],
        [wo[0], wo[1], wo[2], 550.0],
        [0.0, 0.0, 0.0, c.mat as f32],
        [eta[0], eta[1], sigma as f32, 0.0],
        [0.0; 4],
    ]
}

/// One chi-square test: its p-value, the failed fraction and the failed cell's z-score.
fn chi_square_one(g: &mut Gpu, c: &PcConfig, seed: u32) -> (f64, f64) {
    let eta = g.mats[c.mat].eta;
    let seed = f32::from_bits(0x3f80_0000 + seed);
    let samples = g.run(&header(2, 0, 0, seed, c, c.sigma_iso, eta), SAMPLES, 2 * SAMPLES);
    let cells = g.run(
        &header(3, GRID.n_cos, GRID.n_phi, PARTS, c, c.pdf_sigma, eta),
        GRID.cells(),
        2 * GRID.cells(),
    );
    let n = SAMPLES as f64;
    let nc = GRID.cells();
    let mut observed = vec![0.0; nc + 3];
    for s in samples.chunks(2) {
        assert!(
            s[0].iter().chain(s[1].iter()).all(|v| v.is_finite()),
            "{}: non-finite sample {s:?}",
            c.name
        );
        match s[0][3] as u32 {
            0 => observed[nc + 2] += 1.0,
            1 => {
                observed[GRID.cell([s[0][0], s[0][1], s[0][2]])] += 1.0;
                let (pdf, again) = (s[1][0] as f64, s[1][1] as f64);
                assert!(pdf > 0.0, "{}: accepted scatter sample with pdf 0: {s:?}", c.name);
                assert!(
                    rel_err(pdf, again) < 1e-6,
                    "{}: sampler pdf {pdf} ≠ hs_scatter_pdf_pc {again}",
                    c.name
                );
            }
            2 => observed[nc] += 1.0,
            _ => observed[nc + 1] += 1.0,
        }
    }
    let mut expected: Vec<f64> = cells.chunks(2).map(|v| v[0][0] as f64 * n).collect();
    let (pmf_r, pmf_t) = (cells[0][1] as f64, cells[0][2] as f64);
    expected.push(pmf_r * n);
    expected.push(pmf_t * n);
    let mass: f64 = expected.iter().sum::<f64>() / n;
    assert!(mass <= 1.0 + 2e-4, "{}: pdf + pmfs integrate to {mass} > 1", c.name);
    let missing = (1.0 - mass).max(0.0);
    expected.push(missing * n);
    let failed = observed[nc + 2];
    let z = (failed - missing * n) / (missing * n).max(1.0).sqrt();
    let r = chi_square::pearson(&observed, &expected, 5.0).unwrap_or_else(|e| panic!("{}: {e}", c.name));
    eprintln!(
        "  χ² {:<58} p = {:.4}  (χ² = {:.1}, dof {}, pooled {}, spec {:.4}/{:.4}, failed {:.4} vs missing mass {:.4}, z = {z:+.2})",
        c.name,
        r.p_value,
        r.statistic,
        r.dof,
        r.pooled,
        pmf_r,
        pmf_t,
        failed / n,
        missing
    );
    (r.p_value, failed / n)
}

#[test]
fn chi_square_pc_sampler() {
    // PSD widths (per-axis variance of p, or its scale² for the heavy-tailed ABC):
    // ABC T = 0.05 µm², C = 3: 1/(Tν) = 10 µm⁻²; Gaussian ℓ = 3 µm: 2/ℓ² = 0.22 µm⁻²;
    // ABC T = 1 µm², C = 2.2: 0.83 µm⁻²; Gaussian ℓ = 0.5 µm: 8 µm⁻².
    let mats = vec![
        Mat::bare(P::Abc { t: 0.05, c: 3.0 }, 0.1, false, GOLD),
        Mat::bare(P::Gauss { l: 3.0 }, 0.1, false, GOLD),
        Mat::bare(P::Abc { t: 1.0, c: 2.2 }, 0.1, true, GLASS),
        Mat::bare(P::Gauss { l: 0.5 }, 0.1, true, GLASS),
        Mat::bare(P::Abc { t: 1.0, c: 5.0 }, 0.02, false, GOLD),
    ];
    let mut g = Gpu::new(mats);
    let inside = |th: f64, ph: f64| {
        let d = dir(th, ph);
        [d[0], d[1], -d[2]]
    };
    let mut configs = Vec::new();
    let mut add = |name: &str, mat: usize, wo: [f64; 3], s: f64| {
        configs.push(PcConfig {
            name: format!("{name} σ_iso={s}"),
            mat,
            wo,
            sigma_iso: s,
            pdf_sigma: s,
        })
    };
    add("conductor ABC T=0.05 C=3 θ_o=0", 0, dir(0.0, 0.0), 0.05);
    add("conductor ABC T=0.05 C=3 θ_o=0", 0, dir(0.0, 0.0), 10.0);
    add("conductor ABC T=0.05 C=3 θ_o=60", 0, dir(60.0, 37.0), 10.0);
    add("conductor Gauss ℓ=3 θ_o=30", 1, dir(30.0, 37.0), 0.002);
    add("conductor Gauss ℓ=3 θ_o=30", 1, dir(30.0, 37.0), 0.2);
    add("conductor Gauss ℓ=3 θ_o=80", 1, dir(80.0, 200.0), 0.2);
    add("conductor ABC T=1 C=5 θ_o=45", 4, dir(45.0, 10.0), 0.0);
    add("dielectric ABC T=1 C=2.2 θ_o=45 outside", 2, dir(45.0, 200.0), 0.01);
    add("dielectric ABC T=1 C=2.2 θ_o=45 outside", 2, dir(45.0, 200.0), 1.0);
    add("dielectric ABC T=1 C=2.2 θ_o=30 inside", 2, inside(30.0, 123.0), 1.0);
    add(
        "dielectric ABC T=1 C=2.2 θ_o=60 inside (TIR)",
        2,
        inside(60.0, 123.0),
        0.5,
    );
    add("dielectric Gauss ℓ=0.5 θ_o=0 outside", 3, dir(0.0, 0.0), 8.0);
    add("dielectric Gauss ℓ=0.5 θ_o=20 inside", 3, inside(20.0, 300.0), 0.08);
    let n_tests = configs.len();
    // controls: the sampler at one σ_iso against the pdf at another must be rejected
    configs.push(PcConfig {
        name: "control: samples σ_iso=10, pdf σ_iso=7".into(),
        mat: 0,
        wo: dir(0.0, 0.0),
        sigma_iso: 10.0,
        pdf_sigma: 7.0,
    });
    configs.push(PcConfig {
        name: "control: samples σ_iso=1, pdf σ_iso=0.7 (T lobe)".into(),
        mat: 2,
        wo: inside(30.0, 123.0),
        sigma_iso: 1.0,
        pdf_sigma: 0.7,
    });
    let alpha = chi_square::sidak(0.01, n_tests);
    eprintln!("{n_tests} chi-square tests, significance 0.01, Šidák-corrected per test: {alpha:.3e}");
    let mut failures = Vec::new();
    let mut max_failed: f64 = 0.0;
    for (i, c) in configs.iter().enumerate() {
        let (p, failed) = chi_square_one(&mut g, c, 17 * i as u32 + 3);
        if i < n_tests {
            max_failed = max_failed.max(failed);
            if p < alpha {
                failures.push(format!("{} (p = {p:.2e})", c.name));
            }
        } else if p > 1e-6 {
            failures.push(format!("{} not rejected (p = {p:.2e})", c.name));
        }
    }
    assert!(failures.is_empty(), "chi-square: {failures:#?}");
    assert!(
        max_failed > 0.1,
        "no configuration exercises failed (outside-disk) samples"
    );
    common::assert_no_validation_errors();
}
