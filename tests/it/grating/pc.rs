//! pc-sampling's widened grating orders (glsl/bsdf/grating_pc.glsl, docs/PHYSICS.md §6.6
//! "Partially-coherent form"), through the test kernel glsl/tests/grating_pc.comp:
//! - the widened sampler's directions follow its pdf (chi-square over cells around every order),
//!   bare and under a polycarbonate coat;
//! - f_pc cos θ_i / pdf is an unbiased estimator of ∫ f_pc cos θ_i dω_i, and in the narrow-bound
//!   limit it is the coherent order weight (the delta grating of §6.6);
//! - near-singular and huge bounds, grazing views: finite values.
use crate::common;
use common::chi_square;
use glint::gpu::KernelSet;

type Case = [[f32; 4]; 5];
type Out = [[f32; 4]; 4];

#[derive(Clone, Copy)]
struct In {
    op: u32,
    lam: f64,
    nc: f64,
    var: f64,
    wo: [f64; 3],
    u: f32,
    g_deg: f64,
    period: f64,
    height: f64,
    profile: u32,
    eta: [f64; 2],
    v: [f64; 2],
}

fn pack(c: &In) -> Case {
    let f = |x: f64| x as f32;
    let g = c.g_deg.to_radians();
    [
        [c.op as f32, f(c.lam), f(c.nc), f(c.var)],
        [f(c.wo[0]), f(c.wo[1]), f(c.wo[2]), c.u],
        [f(g.cos()), f(g.sin()), f(c.period), f(c.height)],
        [c.profile as f32, f(c.eta[0]), f(c.eta[1]), 0.0],
        [f(c.v[0]), f(c.v[1]), 0.0, 0.0],
    ]
}

fn run(cases: &[In]) -> Vec<Out> {
    let ctx = common::context();
    let mut ks = KernelSet::new(&ctx).unwrap();
    let packed: Vec<Case> = cases.iter().map(pack).collect();
    let n = packed.len();
    let op = common::kernel::common_operation(cases.iter().map(|c| c.op));
    let flat = common::kernel::run_kernel_operation(&ctx, &mut ks, "tests_grating_pc", op, &[], &packed, n, n * 4);
    drop(ks);
    common::assert_no_validation_errors();
    flat.chunks(4).map(|c| c.try_into().unwrap()).collect()
}

fn dir(theta_deg: f64, phi_deg: f64) -> [f64; 3] {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]
}

fn xorshift(s: &mut u64) -> f32 {
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    ((*s >> 40) as f32) / (1u64 << 24) as f32
}

/// A bound of C_src Ω_g = 0.025 sr → σ² = 0.025/(4π²) (σ = 1.44°; C_src = 1 with the default
/// Ω_g, where the default C_src = π gives 2.56°).
const DEFAULT_VAR: f64 = 0.025 / (4.0 * std::f64::consts::PI * std::f64::consts::PI);
/// Aluminium at 550 nm (relative to the air).
const AL: [f64; 2] = [0.958, 6.69];

struct Config {
    name: &'static str,
    nc: f64,
    var: f64,
    wo: [f64; 3],
    g_deg: f64,
    period: f64,
    height: f64,
    profile: u32,
}

fn case(c: &Config, op: u32) -> In {
    In {
        op,
        lam: 550.0,
        nc: c.nc,
        var: c.var,
        wo: c.wo,
        u: 0.5,
        g_deg: c.g_deg,
        period: c.period,
        height: c.height,
        profile: c.profile,
        eta: AL,
        v: [0.0; 2],
    }
}

fn configs() -> Vec<Config> {
    vec![
        Config {
            name: "CD sinusoid, bare, θ_o = 20°, 1.44° bound",
            nc: 0.0,
            var: DEFAULT_VAR,
            wo: dir(20.0, 30.0),
            g_deg: 0.0,
            period: 1.6,
            height: 0.11,
            profile: 0,
        },
        Config {
            name: "rectangular, bare, θ_o = 60°, 4° bound",
            nc: 0.0,
            var: (4f64.to_radians()).powi(2),
            wo: dir(60.0, 200.0),
            g_deg: 35.0,
            period: 2.2,
            height: 0.15,
            profile: 1,
        },
        Config {
            name: "CD sinusoid under n_c = 1.58, θ_o = 10°, 1.44° bound",
            nc: 1.58,
            var: DEFAULT_VAR,
            wo: dir(10.0, 100.0),
            g_deg: 0.0,
            period: 1.6,
            height: 0.05,
            profile: 0,
        },
    ]
}

/// Chi-square of the widened sampler against grating_pc_pdf: cells of 0.8σ in direction cosines
/// over ±4σ about every sampled order's centre ω_i,mn, one cell for the rest (elsewhere, at the
/// horizon, or off the hemisphere: the sampler's failures), with expectations from 3 × 3
/// midpoint quadrature of pdf / cos θ_i per cell.
#[test]
fn widened_sampler_follows_its_pdf() {
    const N: usize = 60000;
    const K: usize = 10;
    const Q: usize = 3;
    let cfgs = configs();
    let alpha = chi_square::sidak(0.01, cfgs.len());
    let mut seed = 0x2545f4914f6cdd1du64;
    for c in &cfgs {
        let samples: Vec<In> = (0..N)
            .map(|_| {
                let mut k = case(c, 0);
                k.u = xorshift(&mut seed);
                k.v = [xorshift(&mut seed) as f64, xorshift(&mut seed) as f64];
                k
            })
            .collect();
        let out = run(&samples);
        // Order centres seen in the samples.
        let mut centres: Vec<(i32, [f64; 2])> = Vec::new();
        for o in &out {
            let m = o[2][3] as i32;
            if o[0][3] == 1.0 && !centres.iter().any(|x| x.0 == m) {
                centres.push((m, [o[2][0] as f64, o[2][1] as f64]));
            }
        }
        let sigma = c.var.sqrt();
        let half = 4.0 * sigma;
        let cell = 2.0 * half / K as f64;
        // One global grid of cells (size 0.8σ): the cells whose centre lies within ±4σ of a
        // sampled order's centre and which lie wholly inside the unit disk; everything else
        // (and the sampler's failures) is the rest cell, whose expectation is the complement.
        let mut cells: std::collections::HashMap<(i64, i64), usize> = std::collections::HashMap::new();
        let mut cell_list = Vec::new();
        for (_, ctr) in &centres {
            let (i0, j0) = (
                ((ctr[0] - half) / cell).floor() as i64,
                ((ctr[1] - half) / cell).floor() as i64,
            );
            for i in i0..=i0 + K as i64 + 1 {
                for j in j0..=j0 + K as i64 + 1 {
                    let (cx, cy) = ((i as f64 + 0.5) * cell, (j as f64 + 0.5) * cell);
                    let near = (cx - ctr[0]).abs() <= half && (cy - ctr[1]).abs() <= half;
                    let inside = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
                        .iter()
                        .all(|(a, b)| ((i as f64 + a) * cell).powi(2) + ((j as f64 + b) * cell).powi(2) < 1.0);
                    if near && inside && !cells.contains_key(&(i, j)) {
                        cells.insert((i, j), cell_list.len());
                        cell_list.push((i, j));
                    }
                }
            }
        }
        let nb = cell_list.len();
        let assign = |x: f64, y: f64| -> usize {
            *cells
                .get(&((x / cell).floor() as i64, (y / cell).floor() as i64))
                .unwrap_or(&nb)
        };
        let mut probes = Vec::new();
        for &(i, j) in &cell_list {
            for a in 0..Q {
                for b in 0..Q {
                    let mut p = case(c, 1);
                    p.v = [
                        (i as f64 + (a as f64 + 0.5) / Q as f64) * cell,
                        (j as f64 + (b as f64 + 0.5) / Q as f64) * cell,
                    ];
                    probes.push(p);
                }
            }
        }
        let pr = run(&probes);
        let mut exp = vec![0.0; nb + 1];
        let da = (cell / Q as f64).powi(2);
        for (k, (p, o)) in probes.iter().zip(&pr).enumerate() {
            let z = (1.0 - p.v[0] * p.v[0] - p.v[1] * p.v[1]).sqrt();
            exp[k / (Q * Q)] += o[0][0] as f64 / z * da * N as f64;
        }
        let inside: f64 = exp[..nb].iter().sum();
        exp[nb] = (N as f64 - inside).max(0.0);
        // Unbiasedness: the mean weight of the draws inside the cells is ∫ f_pc dxy over them.
        let fint: f64 = pr.iter().map(|o| o[0][1] as f64 * da).sum();
        let w_in: Vec<f64> = out
            .iter()
            .map(|o| {
                let inner = o[0][3] == 1.0 && assign(o[0][0] as f64, o[0][1] as f64) < nb;
                if inner {
                    o[1][2] as f64
                } else {
                    0.0
                }
            })
            .collect();
        let wmean = w_in.iter().sum::<f64>() / N as f64;
        let wsd = (w_in.iter().map(|w| (w - wmean).powi(2)).sum::<f64>() / (N * (N - 1)) as f64).sqrt();
        println!(
            "{}: ∫ f_pc dxy over the cells {fint:.5}, mean weight there {wmean:.5} ± {wsd:.5}",
            c.name
        );
        assert!(
            (wmean - fint).abs() < 4.0 * wsd + 3e-3 * fint,
            "{}: mean weight {wmean} vs ∫ f {fint}",
            c.name
        );
        let mut obs = vec![0.0; nb + 1];
        let mut failures = 0usize;
        for o in &out {
            if o[0][3] != 1.0 {
                failures += 1;
                obs[nb] += 1.0;
                continue;
            }
            obs[assign(o[0][0] as f64, o[0][1] as f64)] += 1.0;
            // A positive pdf and a finite positive weight at every sample.
            assert!(
                o[1][0] > 0.0 && o[1][2].is_finite() && o[1][2] > 0.0,
                "{}: sample {o:?}",
                c.name
            );
        }
        let r = chi_square::pearson(&obs, &exp, 5.0).unwrap_or_else(|e| panic!("{}: {e}", c.name));
        println!(
            "chi-square {}: {} orders, χ² = {:.2}, dof = {}, p = {:.4}; pdf mass in the inner cells {:.5}, failures {failures}",
            c.name,
            centres.len(),
            r.statistic,
            r.dof,
            r.p_value,
            inside / N as f64
        );
        assert!(r.p_value > alpha, "{}: p = {} < {alpha}", c.name, r.p_value);
        assert!(centres.len() >= 2, "{}: only {} orders sampled", c.name, centres.len());
    }
}

/// In the narrow-bound limit the widened orders are the deltas of §6.6: at σ² = 1e-9 (lobes
/// 3e-5 wide) a draw's weight f_pc cos θ_i / pdf is the coherent weight b_m F₀₀ / p_m of its
/// order (M₀₀ / p_m coated) to 1e-3 (all but 0.1 % of the draws), and the means agree to 1e-3. At the bound σ² the mean weight moves only by the variation of
/// ê_m M_m across the lobe (< 2 %).
#[test]
fn narrow_bound_limit_is_the_coherent_grating() {
    const N: usize = 40000;
    let mut seed = 0x9e3779b97f4a7c15u64;
    for c in configs() {
        let mut means = Vec::new();
        for var in [1e-9, c.var] {
            let draws: Vec<In> = (0..N)
                .map(|_| {
                    let mut k = case(&c, 0);
                    k.var = var;
                    k.u = xorshift(&mut seed);
                    k.v = [xorshift(&mut seed) as f64, xorshift(&mut seed) as f64];
                    k
                })
                .collect();
            let out = run(&draws);
            let mut off = 0usize;
            let (mut sum, mut sum2, mut coh) = (0.0, 0.0, 0.0);
            for o in &out {
                let w = if o[0][3] == 1.0 { o[1][2] as f64 } else { 0.0 };
                assert!(w.is_finite() && w >= 0.0, "{}: weight {o:?}", c.name);
                sum += w;
                sum2 += w * w;
                coh += o[3][0] as f64;
                // Absolute (weights are O(1)): ê_m of a weak order (J₀ or J₃ near a zero) changes
                // by up to 5e-4 relative across the 3e-5 lobe.
                if var < 1e-6 && (w - o[3][0] as f64).abs() > 1e-3 {
                    off += 1;
                }
            }
            let mean = sum / N as f64;
            let sd = ((sum2 / N as f64 - mean * mean).max(0.0) / (N - 1) as f64).sqrt();
            println!(
                "{}: σ² = {var:.2e}: mean weight {mean:.5} ± {sd:.5}, coherent {:.5}, draws off by > 1e-3: {off}",
                c.name,
                coh / N as f64
            );
            if var < 1e-6 {
                // A draw can differ where an order crosses the horizon within the lobe's 3e-5
                // (the renormalisation of ê_m jumps there); the mean must not.
                assert!(
                    off * 1000 < N,
                    "{}: {off} draws differ from their coherent weight",
                    c.name
                );
                assert!(
                    (mean / (coh / N as f64) - 1.0).abs() < 1e-3,
                    "{}: {mean} vs coherent {}",
                    c.name,
                    coh / N as f64
                );
            }
            means.push((mean, sd));
        }
        let ((narrow, sn), (wide, sw)) = (means[0], means[1]);
        assert!(narrow > 0.3 && narrow < 1.3, "{}: narrow mean {narrow}", c.name);
        println!(
            "{}: widened / delta mean weight {:.4} (± {:.4})",
            c.name,
            wide / narrow,
            (sn * sn + sw * sw).sqrt() / narrow
        );
        assert!(
            wide > 0.7 * narrow && wide < 1.3 * narrow,
            "{}: {wide} vs {narrow}",
            c.name
        );
    }
}

/// Near-singular (σ² = 1e-14) and huge (σ² = 0.05, ~13°) bounds, grazing ω_o: every output is
/// finite, every weight non-negative.
#[test]
fn extreme_bounds_and_grazing_are_finite() {
    let mut seed = 7u64;
    let mut cases = Vec::new();
    for c in configs() {
        for var in [1e-14, 0.05] {
            for th in [0.0, 75.0, 89.5, 89.99] {
                for _ in 0..64 {
                    let mut k = case(&c, 0);
                    k.var = var;
                    k.wo = dir(th, 40.0);
                    k.u = xorshift(&mut seed);
                    k.v = [xorshift(&mut seed) as f64, xorshift(&mut seed) as f64];
                    cases.push(k);
                    let mut p = case(&c, 1);
                    p.var = var;
                    p.wo = dir(th, 40.0);
                    p.v = [
                        xorshift(&mut seed) as f64 * 1.4 - 0.7,
                        xorshift(&mut seed) as f64 * 1.4 - 0.7,
                    ];
                    cases.push(p);
                }
            }
        }
    }
    let out = run(&cases);
    for (k, o) in cases.iter().zip(&out) {
        for v in o.iter().flatten() {
            assert!(v.is_finite(), "non-finite output {o:?} for var {} wo {:?}", k.var, k.wo);
        }
        if k.op == 0 && o[0][3] == 1.0 {
            assert!(o[1][2] >= 0.0, "negative weight {o:?}");
        }
        if k.op == 1 {
            assert!(o[0][0] >= 0.0 && o[0][1] >= 0.0, "negative pdf/f {o:?}");
        }
    }
}
