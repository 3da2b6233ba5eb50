//! The transmissive grating (glsl/bsdf/transmission_grating.glsl through
//! glsl/tests/transmission_grating.comp; docs/PHYSICS.md §6.6 on a §6.1 interface) against an
//! independent f64 model written here: order directions from the vector grating equation
//! η_o ω_o,xy = −η_i ω_i,xy + m (λ/Λ) ĝ through air → glass and glass → air, efficiencies from the
//! thin-phase-screen closed forms (sinusoid: J_m² by the trapezoid rule of the Bessel integral;
//! sawtooth: sinc²) with the reflection / transmission phases and the inside height sign, and the
//! interface's Fresnel split at ω_i. Also: zero depth = the smooth dielectric (values, sampling,
//! pmfs), the light-side albedo (= 1: lossless), total internal reflection from inside, grazing
//! directions, chi-square of the backward sampler against its pmf, and the loader's errors.
//! pc-sampling's widened orders (glsl/bsdf/transmission_grating_pc.glsl): chi-square of the widened
//! sampler against its pdf on both sides, unbiased weights, the narrow-bound limit = the delta
//! orders, and finite values at extreme bounds, grazing and beyond the critical angle. The coated
//! grating (glsl/bsdf/coated_transmission_grating.glsl): every lobe against an f64 composite of the
//! coat's Fresnel factors and the coat-frame model, the light-side albedo, and chi-square of its
//! sampler.
use crate::common;
use common::{chi_square, fresnel_sp};
use glint::gpu::KernelSet;
use glint::scene::Grating;
use std::f64::consts::PI;

type V4 = [f32; 4];
type Out = [V4; 8];

const SINUS: u32 = 0;
const RECT: u32 = 1;
const SAW_RISE: u32 = 3;
const N_GLASS: f64 = 1.5;

#[derive(Clone, Copy, Debug)]
struct Gr {
    g_deg: f64,
    period: f64,
    height: f64,
    profile: u32,
}

#[derive(Clone, Copy)]
struct In {
    op: u32,
    lam: f64,
    n: f64,
    u: [f32; 2],
    transmit: bool,
    m: i32,
    w: [f64; 3],
    w2: [f64; 3],
    gr: Gr,
    /// pc-sampling's bound σ² (ops 3, 4).
    var: f64,
    /// The coat's index (0: none; ops 3 to 6).
    nc: f64,
}

fn case(op: u32, gr: Gr, lam: f64, w: [f64; 3]) -> In {
    In {
        op,
        lam,
        n: N_GLASS,
        u: [0.5, 0.5],
        transmit: false,
        m: 0,
        w,
        w2: [0.0, 0.0, 1.0],
        gr,
        var: 0.0,
        nc: 0.0,
    }
}

fn pack(c: &In) -> [V4; 8] {
    let f = |x: f64| x as f32;
    let t = c.gr.g_deg.to_radians();
    [
        [c.op as f32, f(c.lam), f(c.n), c.u[0]],
        [if c.transmit { 1.0 } else { 0.0 }, c.m as f32, 0.0, c.u[1]],
        [f(c.w[0]), f(c.w[1]), f(c.w[2]), 0.0],
        [f(t.cos()), f(t.sin()), f(c.gr.period), f(c.gr.height)],
        [c.gr.profile as f32, 0.5, f(c.var), f(c.nc)],
        [f(c.w2[0]), f(c.w2[1]), f(c.w2[2]), 0.0],
        [0.0; 4],
        [0.0; 4],
    ]
}

fn run(cases: &[In]) -> Vec<Out> {
    let ctx = common::context();
    let mut ks = KernelSet::new(&ctx).unwrap();
    let packed: Vec<[V4; 8]> = cases.iter().map(pack).collect();
    let n = packed.len();
    let op = common::kernel::common_operation(cases.iter().map(|c| c.op));
    let flat =
        common::kernel::run_kernel_operation(&ctx, &mut ks, "tests_transmission_grating", op, &[], &packed, n, n * 8);
    drop(ks);
    common::assert_no_validation_errors();
    flat.chunks(8).map(|c| c.try_into().unwrap()).collect()
}

/// Unit direction at polar angle θ from +z (θ > 90°: inside), azimuth φ.
fn dir(theta_deg: f64, phi_deg: f64) -> [f64; 3] {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]
}

fn finite(o: &Out) -> bool {
    o.iter().flatten().all(|v| v.is_finite())
}

// ---------------------------------------------------------------------------------------------
// Independent f64 model.

/// (η of w's side, η of the other side): the exterior (z ≥ 0) is air.
fn sides(w: [f64; 3], n: f64) -> (f64, f64) {
    if w[2] >= 0.0 {
        (1.0, n)
    } else {
        (n, 1.0)
    }
}

fn bessel_j(m: i32, x: f64) -> f64 {
    let n = 512;
    (0..n)
        .map(|j| {
            let t = 2.0 * PI * j as f64 / n as f64;
            (m as f64 * t - x * t.sin()).cos()
        })
        .sum::<f64>()
        / n as f64
}

/// Raw e_m at the signed phase amplitude a (φ = a p(u)).
fn raw_eff(profile: u32, a: f64, m: i32) -> f64 {
    match profile {
        SINUS => bessel_j(m, a.abs()).powi(2),
        SAW_RISE => {
            let x = 0.5 * a - PI * m as f64;
            if x.abs() < 1e-9 {
                1.0
            } else {
                (x.sin() / x).powi(2)
            }
        }
        _ => panic!("profile {profile} not in the f64 model"),
    }
}

/// Tangential part of order m on the far side (η_far) from w (η_near), and whether it propagates.
fn order_xy(gr: Gr, lam: f64, eta_near: f64, eta_far: f64, w: [f64; 3], m: i32) -> [f64; 2] {
    let t = gr.g_deg.to_radians();
    let s = m as f64 * lam * 1e-3 / gr.period;
    [
        (s * t.cos() - eta_near * w[0]) / eta_far,
        (s * t.sin() - eta_near * w[1]) / eta_far,
    ]
}

/// The model's order m of a branch from ω_i: (ω_o, ê, M₀₀), None if evanescent.
fn model_order(gr: Gr, lam: f64, n: f64, wi: [f64; 3], transmit: bool, m: i32) -> Option<([f64; 3], f64, f64)> {
    let (ei, ex) = sides(wi, n);
    let eo = if transmit { ex } else { ei };
    let xy = order_xy(gr, lam, ei, eo, wi, m);
    let r2 = xy[0] * xy[0] + xy[1] * xy[1];
    if r2 > 1.0 {
        return None;
    }
    let up = wi[2] >= 0.0;
    let z = (1.0 - r2).sqrt() * if up != transmit { 1.0 } else { -1.0 };
    let wo = [xy[0], xy[1], z];
    let ci = wi[2].abs();
    let f = common::fresnel_unpolarized(ci, ex / ei);
    if transmit && f >= 1.0 {
        return Some((wo, 0.0, 0.0)); // TIR: no transmitted orders
    }
    // h along +z: seen from inside, −h.
    let h = if up { gr.height } else { -gr.height };
    let kv = 2.0 * PI / (lam * 1e-3);
    let a = if transmit {
        let ct = (ex * ex - ei * ei * (1.0 - ci * ci)).sqrt() / ex;
        kv * (ex * ct - ei * ci) * h
    } else {
        -2.0 * kv * ei * ci * h
    };
    let tot: f64 = (-60..=60)
        .filter(|&k| {
            let q = order_xy(gr, lam, ei, eo, wi, k);
            q[0] * q[0] + q[1] * q[1] <= 1.0
        })
        .map(|k| raw_eff(gr.profile, a, k))
        .sum();
    let e = raw_eff(gr.profile, a, m) / tot;
    let m00 = if transmit {
        e * (1.0 - f) * (ex / ei).powi(2)
    } else {
        e * f
    };
    Some((wo, e, m00))
}

struct MaxErr(&'static str, f64);
impl MaxErr {
    fn check(&mut self, what: &str, got: f64, want: f64, tol: f64) {
        let d = (got - want).abs();
        assert!(
            got.is_finite() && d <= tol,
            "{}: {what}: got {got:.8}, want {want:.8} (|diff| {d:.2e} > {tol:.1e})",
            self.0
        );
        self.1 = self.1.max(d);
    }
    fn report(&self) {
        println!("{}: max |error| = {:.2e}", self.0, self.1);
    }
}

// ---------------------------------------------------------------------------------------------

/// Directions, efficiencies and M₀₀ of every order of both branches, air → glass and
/// glass → air, in and out of the plane of incidence, against the f64 model; the backward map
/// (ω_o → ω_i,m) inverts the forward one.
#[test]
fn orders_follow_the_vector_grating_equation_through_both_faces() {
    let gratings = [
        Gr {
            g_deg: 0.0,
            period: 1.6,
            height: 0.15,
            profile: SINUS,
        },
        Gr {
            g_deg: 25.0,
            period: 1.0,
            height: 0.3,
            profile: SAW_RISE,
        },
    ];
    let mut cases = Vec::new();
    for gr in gratings {
        for lam in [450.0, 550.0, 650.0] {
            for theta in [0.0, 20.0, 40.0, 75.0, 180.0, 160.0, 140.0, 125.0] {
                for phi in [0.0, 30.0] {
                    for transmit in [false, true] {
                        for m in -4..=4 {
                            let mut c = case(1, gr, lam, dir(theta, phi));
                            c.transmit = transmit;
                            c.m = m;
                            cases.push(c);
                        }
                    }
                }
            }
        }
    }
    let nf = cases.len();
    // Backward: from each propagating forward ω_o back to ω_i (same branch and order).
    let mut back = Vec::new();
    for c in &cases[..nf] {
        if let Some((wo, ..)) = model_order(c.gr, c.lam, c.n, c.w, c.transmit, c.m) {
            let mut b = *c;
            b.op = 0;
            b.w = wo;
            back.push((b, c.w));
        }
    }
    cases.extend(back.iter().map(|(b, _)| *b));
    let out = run(&cases);
    let (mut ed, mut ee, mut eb, mut ea) = (
        MaxErr("directions", 0.0),
        MaxErr("efficiency and M00", 0.0),
        MaxErr("backward map", 0.0),
        MaxErr("albedo", 0.0),
    );
    let mut propagating = 0;
    for (c, o) in cases[..nf].iter().zip(&out) {
        assert!(finite(o), "non-finite output");
        let what = format!("{:?} λ={} w={:?} T={} m={}", c.gr, c.lam, c.w, c.transmit, c.m);
        ea.check(&format!("{what} albedo"), o[0][0] as f64, 1.0, 2e-5);
        match model_order(c.gr, c.lam, c.n, c.w, c.transmit, c.m) {
            None => assert_eq!(o[1][3], 0.0, "{what}: propagates in glint only"),
            Some((wo, e, m00)) => {
                let r = (wo[0] * wo[0] + wo[1] * wo[1]).sqrt();
                if (r - 1.0).abs() < 1e-5 {
                    continue; // grazing order: f32 may decide either way
                }
                propagating += 1;
                assert_eq!(o[1][3], 1.0, "{what}: evanescent in glint only");
                for k in 0..3 {
                    ed.check(&format!("{what} ω_o[{k}]"), o[1][k] as f64, wo[k], 2e-6);
                }
                ee.check(&format!("{what} ê"), o[2][0] as f64, e, 2e-5);
                ee.check(&format!("{what} M00"), o[2][1] as f64, m00, 2e-5);
            }
        }
    }
    for ((b, wi), o) in back.iter().zip(&out[nf..]) {
        assert!(finite(o), "non-finite backward output");
        if o[6][3] > 0.0 || b.w[2].abs() > 1e-3 {
            for k in 0..3 {
                eb.check(
                    &format!("ω_o={:?} T={} m={} ω_i[{k}]", b.w, b.transmit, b.m),
                    o[6][k] as f64,
                    wi[k],
                    1e-5,
                );
            }
        }
    }
    println!("{propagating} propagating orders checked");
    for e in [&ed, &ee, &eb, &ea] {
        e.report();
    }
    assert!(propagating > 500, "only {propagating} propagating orders");
}

/// A grating of zero depth is exactly the smooth dielectric: the same sampled branch, ω_i and
/// pmf for the same random number, the same Mueller matrices, P(R) = F, albedo 1; from inside
/// beyond the critical angle only the reflection.
#[test]
fn zero_depth_is_the_smooth_dielectric() {
    let mut cases = Vec::new();
    for profile in [SINUS, RECT, SAW_RISE] {
        let gr = Gr {
            g_deg: 10.0,
            period: 1.6,
            height: 0.0,
            profile,
        };
        for theta in [
            0.0, 10.0, 30.0, 60.0, 85.0, 89.5, 180.0, 170.0, 150.0, 139.0, 137.0, 120.0, 95.0,
        ] {
            for phi in [0.0, 50.0] {
                for u in [0.01f32, 0.3, 0.7, 0.985] {
                    let mut c = case(0, gr, 550.0, dir(theta, phi));
                    c.u = [u, 0.4];
                    cases.push(c);
                }
            }
        }
    }
    let ns = cases.len();
    let out = run(&cases);
    // Mueller matrices at the smooth dielectric's sampled pairs, and the albedo from ω_i.
    let mut mcases = Vec::new();
    for (c, o) in cases.iter().zip(&out) {
        let mut d = *c;
        d.op = 2;
        d.w2 = [o[5][0] as f64, o[5][1] as f64, o[5][2] as f64];
        d.transmit = o[5][3] == 1.0;
        mcases.push(d);
        let mut a = *c;
        a.op = 1;
        mcases.push(a);
    }
    let mout = run(&mcases);
    let (mut ep, mut ew, mut em) = (MaxErr("pmf", 0.0), MaxErr("ω_i", 0.0), MaxErr("Mueller", 0.0));
    let mut tir = 0;
    for (k, (c, o)) in cases.iter().zip(&out).enumerate() {
        assert!(finite(o), "non-finite output");
        let what = format!("profile {} w={:?} u={}", c.gr.profile, c.w, c.u[0]);
        // smooth: ok, pmf, lobe; glint: ok, transmit, m, pmf
        assert_eq!(o[0][0], o[4][2], "{what}: ok");
        let f = o[3][2] as f64; // P(R)
        let (ei, ex) = sides(c.w, c.n);
        let fr = common::fresnel_unpolarized(c.w[2].abs(), ex / ei);
        ep.check(&format!("{what} P(R) vs the f64 F"), f, fr, 2e-5);
        if (c.u[0] as f64 - fr).abs() < 1e-4 {
            continue;
        }
        assert_eq!(o[0][1], o[5][3], "{what}: branch");
        assert_eq!(o[0][2], 0.0, "{what}: order");
        if fr >= 1.0 {
            tir += 1;
            assert_eq!(o[0][1], 0.0, "{what}: transmission under TIR");
            assert_eq!(o[2][2], 0.0, "{what}: S_T under TIR");
        }
        ep.check(&format!("{what} pmf"), o[0][3] as f64, o[4][3] as f64, 2e-6);
        ep.check(&format!("{what} pmf fn"), o[1][3] as f64, o[4][1] as f64, 2e-6);
        for j in 0..3 {
            ew.check(&format!("{what} ω_i[{j}]"), o[1][j] as f64, o[5][j] as f64, 2e-6);
        }
        let mo = &mout[2 * k];
        let scale = (0..4).map(|j| mo[4 + j][j].abs() as f64).fold(1.0, f64::max);
        for col in 0..4 {
            for row in 0..4 {
                em.check(
                    &format!("{what} M[{col}][{row}]"),
                    mo[col][row] as f64,
                    mo[4 + col][row] as f64,
                    2e-6 * scale,
                );
            }
        }
        let al = &mout[2 * k + 1];
        ep.check(&format!("{what} albedo"), al[0][0] as f64, 1.0, 2e-6);
        assert_eq!(al[0][1], if fr >= 1.0 { 1.0 } else { 2.0 }, "{what}: orders");
    }
    assert!(tir >= 24, "only {tir} TIR cases");
    for e in [&ep, &ew, &em] {
        e.report();
    }
    let _ = ns;
}

/// Light-side energy: the reflected plus transmitted power over all propagating orders is 1
/// (lossless dielectric), for every profile, depth, period, wavelength and incidence, from both
/// faces, grazing included; from inside beyond the critical angle only reflected orders carry
/// power; no NaN anywhere, also for grazing ω_o in the backward sampler.
#[test]
fn light_side_energy_is_conserved_and_tir_reflects_only() {
    let mut cases = Vec::new();
    for profile in [SINUS, RECT, 2, SAW_RISE] {
        for height in [0.05, 0.2, 0.5] {
            for period in [0.8, 1.6, 3.0] {
                for lam in [400.0, 550.0, 700.0] {
                    let gr = Gr {
                        g_deg: 15.0,
                        period,
                        height,
                        profile,
                    };
                    for theta in [
                        0.0, 30.0, 60.0, 80.0, 87.0, 89.99, 180.0, 150.0, 135.0, 120.0, 100.0, 90.01,
                    ] {
                        let mut c = case(1, gr, lam, dir(theta, 40.0));
                        c.transmit = true;
                        cases.push(c);
                    }
                }
            }
        }
    }
    let nf = cases.len();
    // Backward at grazing ω_o, both faces.
    for theta in [89.99, 90.01] {
        for u in [0.1f32, 0.6, 0.95] {
            let mut c = case(
                0,
                Gr {
                    g_deg: 0.0,
                    period: 1.0,
                    height: 0.3,
                    profile: SINUS,
                },
                500.0,
                dir(theta, 20.0),
            );
            c.u = [u, 0.5];
            cases.push(c);
        }
    }
    let out = run(&cases);
    let mut ea = MaxErr("albedo", 0.0);
    let mut tir = 0;
    for (c, o) in cases[..nf].iter().zip(&out) {
        assert!(finite(o), "non-finite output for {:?} w={:?}", c.gr, c.w);
        let what = format!("{:?} λ={} w={:?}", c.gr, c.lam, c.w);
        ea.check(&format!("{what} albedo"), o[0][0] as f64, 1.0, 2e-5);
        assert!(o[0][1] >= 1.0, "{what}: no order");
        let (ei, ex) = sides(c.w, c.n);
        if common::fresnel_unpolarized(c.w[2].abs(), ex / ei) >= 1.0 {
            tir += 1;
            // ê of every transmitted order is 0 (m = 0 here; the albedo sum covers the others).
            assert_eq!(o[2][0], 0.0, "{what}: transmitted ê under TIR");
            assert_eq!(o[2][2], 0.0, "{what}: transmitted split under TIR");
        }
    }
    for o in &out[nf..] {
        assert!(finite(o), "grazing backward: non-finite");
        assert!(o[0][3] >= 0.0 && o[0][3] <= 1.0 && o[3][2] >= 0.0 && o[3][2] <= 1.0);
    }
    println!("{tir} TIR incidences");
    ea.report();
    assert!(tir > 100, "only {tir} TIR cases");
}

/// Tiny xorshift generator for the sampler's random numbers.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        ((self.0 >> 40) as f32) / (1u64 << 24) as f32
    }
}

/// Orders |m| ≤ LOBE_M of both branches: lobe cell j = branch · (2 LOBE_M + 1) + m + LOBE_M.
const LOBE_M: i32 = 12;
const LOBE_CELLS: usize = 2 * (2 * LOBE_M + 1) as usize;

/// The lobe cell of a draw (o0 = (ok, transmit, m, pmf)).
fn lobe_cell(o: &Out) -> usize {
    let m = o[0][2] as i32;
    assert!(m.abs() <= LOBE_M, "order {m} out of range");
    (o[0][1] as usize) * (2 * LOBE_M + 1) as usize + (m + LOBE_M) as usize
}

/// Per configuration, n draws of the backward sampler `op` (0: bare, 5: coated at n_c = nc) and
/// the pmf (`pmf_of` a probe's output) of every lobe cell: (pmfs, draws).
fn lobe_draws_and_pmfs(
    op: u32,
    nc: f64,
    configs: &[(&str, Gr, f64, [f64; 3])],
    n: usize,
    seed: u64,
    pmf_of: impl Fn(&Out) -> f64,
) -> Vec<(Vec<f64>, Vec<Out>)> {
    let mut cases = Vec::new();
    let mut rng = Rng(seed);
    for &(_, gr, lam, w) in configs {
        for _ in 0..n {
            let mut c = case(op, gr, lam, w);
            c.nc = nc;
            c.u = [rng.next(), rng.next()];
            cases.push(c);
        }
    }
    let ns = cases.len();
    for &(_, gr, lam, w) in configs {
        for transmit in [false, true] {
            for m in -LOBE_M..=LOBE_M {
                let mut c = case(op, gr, lam, w);
                c.nc = nc;
                c.transmit = transmit;
                c.m = m;
                cases.push(c);
            }
        }
    }
    let out = run(&cases);
    (0..configs.len())
        .map(|ci| {
            let pmf = (0..LOBE_CELLS)
                .map(|j| pmf_of(&out[ns + ci * LOBE_CELLS + j]))
                .collect();
            (pmf, out[ci * n..(ci + 1) * n].to_vec())
        })
        .collect()
}

/// Chi-square of the backward sampler's (branch, order) frequencies against its pmf, which sums
/// to 1 over both branches; the sampler's pmf equals the pmf function (bsdf_lobe_density's).
#[test]
fn backward_sampler_matches_its_pmf() {
    const N: usize = 20000;
    let configs: [(&str, Gr, f64, [f64; 3]); 4] = [
        (
            "sinusoid, air side 20°",
            Gr {
                g_deg: 0.0,
                period: 1.6,
                height: 0.15,
                profile: SINUS,
            },
            550.0,
            dir(20.0, 30.0),
        ),
        (
            "sinusoid, glass side 25°",
            Gr {
                g_deg: 0.0,
                period: 1.6,
                height: 0.15,
                profile: SINUS,
            },
            550.0,
            dir(155.0, 10.0),
        ),
        (
            "sinusoid, glass side beyond the critical angle",
            Gr {
                g_deg: 0.0,
                period: 1.2,
                height: 0.2,
                profile: SINUS,
            },
            600.0,
            dir(130.0, 0.0),
        ),
        (
            "sawtooth, air side 0°",
            Gr {
                g_deg: 30.0,
                period: 1.0,
                height: 0.5,
                profile: SAW_RISE,
            },
            450.0,
            dir(0.0, 0.0),
        ),
    ];
    let draws = lobe_draws_and_pmfs(0, 0.0, &configs, N, 0x9E3779B97F4A7C15, |o| o[3][3] as f64);
    let alpha = chi_square::sidak(0.01, configs.len());
    for (ci, ((name, ..), (pmf, out))) in configs.iter().zip(&draws).enumerate() {
        let total: f64 = pmf.iter().sum();
        assert!((total - 1.0).abs() < 1e-5, "{name}: Σ pmf = {total}");
        let pt: f64 = pmf[LOBE_CELLS / 2..].iter().sum();
        let mut obs = vec![0.0; LOBE_CELLS];
        for o in out {
            assert!(finite(o), "{name}: non-finite");
            assert_eq!(o[0][0], 1.0, "{name}: sampling failed");
            let j = lobe_cell(o);
            obs[j] += 1.0;
            let (p, q) = (o[0][3] as f64, o[1][3] as f64);
            assert!(
                (p - pmf[j]).abs() < 1e-5 && (p - q).abs() < 1e-5,
                "{name}: sampler pmf {p} vs {} / {q}",
                pmf[j]
            );
            // The sampled ω_i lies on the branch's side.
            let w = configs[ci].3;
            assert_eq!(
                (o[1][2] as f64 * w[2] < 0.0) as u32 as f32,
                o[0][1],
                "{name}: ω_i on the wrong side"
            );
        }
        let exp: Vec<f64> = pmf.iter().map(|p| p * N as f64).collect();
        let r = chi_square::pearson(&obs, &exp, 5.0).unwrap_or_else(|e| panic!("{name}: {e}"));
        println!(
            "chi-square {name}: P(T) = {pt:.4}, χ² = {:.2}, dof = {}, p = {:.4}",
            r.statistic, r.dof, r.p_value
        );
        assert!(r.p_value > alpha, "{name}: p = {} < {alpha}", r.p_value);
        assert!(pt > 0.0 && pt < 1.0, "{name}: P(T) = {pt}");
    }
}

fn scene_with(material: &str) -> String {
    format!(
        r#"[camera]
position = [0.0, 0.0, 3.0]
look_at = [0.0, 0.0, 0.0]
fov = 30.0
resolution = [8, 8]

[[material]]
name = "g"
type = "grating"
{material}

[[shape]]
type = "quad"
size = [1.0, 1.0]
material = "g"

[[light]]
type = "environment"
radiance = 1.0
"#
    )
}

/// The loader: `transmissive = true` gives the flag and keeps a dispersive IOR dispersive, a coat
/// adds the coated flag; an absorbing IOR or coat is an error naming the file, line and field.
#[test]
fn loader_accepts_transmissive_gratings_and_names_bad_fields() {
    use glint::scene::{load_str, MaterialKind};
    let p = std::path::Path::new("tg.toml");
    let s = load_str(
        &scene_with("ior = { cauchy = [1.5, 0.0042] }\nperiod = 1.5\nheight = 0.12\ntransmissive = true"),
        p,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    match &s.materials[0].kind {
        MaterialKind::Grating(Grating { ior, grating }) => {
            assert!(grating.transmissive && ior.dispersive);
        }
        k => panic!("{k:?}"),
    }
    let g = glint::render::gpu_scene::materials(&s);
    assert_ne!(g[0].flags & glint::layout::MATERIAL_GRATING_TRANSMISSIVE, 0);
    assert_ne!(g[0].flags & glint::layout::MATERIAL_DISPERSIVE, 0);
    // A coat on a transmission grating (coated_transmission_grating.glsl): both flags.
    let c = load_str(
        &scene_with("ior = 1.5\nperiod = 1.5\nheight = 0.1\ncoating_ior = 1.6\ntransmissive = true"),
        p,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let cf = glint::render::gpu_scene::materials(&c)[0].flags;
    assert_ne!(cf & glint::layout::MATERIAL_GRATING_TRANSMISSIVE, 0);
    assert_ne!(cf & glint::layout::MATERIAL_GRATING_COATED, 0);
    let r = load_str(&scene_with("ior = 1.5\nperiod = 1.5\nheight = 0.1"), p).unwrap();
    assert_eq!(
        glint::render::gpu_scene::materials(&r)[0].flags & glint::layout::MATERIAL_GRATING_TRANSMISSIVE,
        0
    );
    for (mat, line, field, msg) in [
        (
            "ior = \"al\"\nperiod = 1.5\nheight = 0.1\ntransmissive = true",
            10,
            "material[0].ior",
            "transparent dielectric",
        ),
        (
            "ior = 1.5\nperiod = 1.5\nheight = 0.1\ncoating_ior = \"al\"\ntransmissive = true",
            13,
            "material[0].coating_ior",
            "transparent dielectric",
        ),
        (
            "ior = 1.5\nperiod = 1.5\nheight = 0.1\ntransmissive = 1",
            13,
            "material[0].transmissive",
            "",
        ),
    ] {
        let e = load_str(&scene_with(mat), p)
            .err()
            .unwrap_or_else(|| panic!("no error for {mat}"))
            .to_string();
        assert!(e.starts_with(&format!("tg.toml:{line}:")), "{e}");
        assert!(e.contains(field) && e.contains(msg), "{e}");
    }
}

// ---------------------------------------------------------------------------------------------
// pc-sampling's widened orders.

/// A bound of C_src Ω_g = 0.025 sr → σ² = 0.025/(4π²) (σ = 1.44°; C_src = 1 with the default
/// Ω_g, where the default C_src = π gives 2.56°).
const PC_VAR: f64 = 0.025 / (4.0 * PI * PI);

/// (name, grating, λ, ω_o, σ², n_c) of the widened-sampler tests: both faces, both branches,
/// bare (n_c = 0) and under a coat.
fn pc_configs() -> Vec<(&'static str, Gr, f64, [f64; 3], f64, f64)> {
    let sinus = Gr {
        g_deg: 0.0,
        period: 1.6,
        height: 0.15,
        profile: SINUS,
    };
    vec![
        (
            "sinusoid, ω_o in the air at 20°, 1.44° bound",
            sinus,
            550.0,
            dir(20.0, 30.0),
            PC_VAR,
            0.0,
        ),
        (
            "sinusoid, ω_o in the glass at 25°, 1.44° bound",
            sinus,
            550.0,
            dir(155.0, 10.0),
            PC_VAR,
            0.0,
        ),
        (
            "sinusoid under n_c = 1.6, ω_o in the air at 20°, 1.44° bound",
            sinus,
            550.0,
            dir(20.0, 30.0),
            PC_VAR,
            1.6,
        ),
        (
            "sinusoid under n_c = 1.6, ω_o in the glass at 25°, 1.44° bound",
            sinus,
            550.0,
            dir(155.0, 10.0),
            PC_VAR,
            1.6,
        ),
        (
            "rectangular, ω_o in the air at 50°, 4° bound",
            Gr {
                g_deg: 35.0,
                period: 2.2,
                height: 0.25,
                profile: RECT,
            },
            480.0,
            dir(50.0, 200.0),
            4f64.to_radians().powi(2),
            0.0,
        ),
    ]
}

/// Draws of op 3 (the widened sampler) for one configuration.
fn pc_draws(gr: Gr, lam: f64, w: [f64; 3], var: f64, nc: f64, n: usize, rng: &mut Rng) -> Vec<In> {
    (0..n)
        .map(|_| {
            let mut c = case(3, gr, lam, w);
            c.var = var;
            c.nc = nc;
            c.u = [rng.next(), rng.next()];
            c.w2 = [rng.next() as f64, rng.next() as f64, 0.0];
            c
        })
        .collect()
}

/// Chi-square of the widened sampler against tgrating_pc_pdf: on each side, cells of 0.8σ in
/// direction cosines over ±4σ about every sampled order's centre ω_i,m, one cell for the rest
/// (elsewhere, and the sampler's failures); expectations from 3 × 3 midpoint quadrature of
/// pdf / |cos θ_i|. The mean weight f |cos θ_i| / pdf of the draws in the cells is ∫ f dxy there.
#[test]
fn widened_sampler_follows_its_pdf() {
    const N: usize = 60000;
    const K: i64 = 10;
    const Q: usize = 3;
    let cfgs = pc_configs();
    let alpha = chi_square::sidak(0.01, cfgs.len());
    let mut rng = Rng(0x2545F4914F6CDD1D);
    for &(name, gr, lam, w, var, nc) in &cfgs {
        let out = run(&pc_draws(gr, lam, w, var, nc, N, &mut rng));
        // Sampled order centres per side (side 1: the glass, z < 0).
        let mut centres: Vec<(usize, i32, [f64; 2])> = Vec::new();
        for o in &out {
            let (side, m) = ((o[2][2] < 0.0) as usize, o[2][3] as i32);
            if o[0][3] == 1.0 && !centres.iter().any(|c| c.0 == side && c.1 == m) {
                centres.push((side, m, [o[2][0] as f64, o[2][1] as f64]));
            }
        }
        let sigma = var.sqrt();
        let half = 4.0 * sigma;
        let cell = 2.0 * half / K as f64;
        let mut cells = std::collections::HashMap::new();
        let mut list = Vec::new();
        for &(side, _, ctr) in &centres {
            let (i0, j0) = (
                ((ctr[0] - half) / cell).floor() as i64,
                ((ctr[1] - half) / cell).floor() as i64,
            );
            for i in i0..=i0 + K + 1 {
                for j in j0..=j0 + K + 1 {
                    let (cx, cy) = ((i as f64 + 0.5) * cell, (j as f64 + 0.5) * cell);
                    let near = (cx - ctr[0]).abs() <= half && (cy - ctr[1]).abs() <= half;
                    let inside = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
                        .iter()
                        .all(|(a, b)| ((i as f64 + a) * cell).powi(2) + ((j as f64 + b) * cell).powi(2) < 1.0);
                    if near && inside && !cells.contains_key(&(side, i, j)) {
                        cells.insert((side, i, j), list.len());
                        list.push((side, i, j));
                    }
                }
            }
        }
        let nb = list.len();
        let assign = |o: &Out| -> usize {
            let side = (o[0][2] < 0.0) as usize;
            let (x, y) = (o[0][0] as f64, o[0][1] as f64);
            *cells
                .get(&(side, (x / cell).floor() as i64, (y / cell).floor() as i64))
                .unwrap_or(&nb)
        };
        let mut probes = Vec::new();
        for &(side, i, j) in &list {
            for a in 0..Q {
                for b in 0..Q {
                    let (x, y) = (
                        (i as f64 + (a as f64 + 0.5) / Q as f64) * cell,
                        (j as f64 + (b as f64 + 0.5) / Q as f64) * cell,
                    );
                    let z = (1.0 - x * x - y * y).sqrt();
                    let mut p = case(4, gr, lam, w);
                    p.var = var;
                    p.nc = nc;
                    p.w2 = [x, y, if side == 1 { -z } else { z }];
                    probes.push(p);
                }
            }
        }
        let pr = run(&probes);
        let da = (cell / Q as f64).powi(2);
        let mut exp = vec![0.0; nb + 1];
        let mut fint = 0.0;
        for (k, (p, o)) in probes.iter().zip(&pr).enumerate() {
            assert!(finite(o) && o[0][0] >= 0.0 && o[0][1] >= 0.0, "{name}: probe {o:?}");
            exp[k / (Q * Q)] += o[0][0] as f64 / p.w2[2].abs() * da * N as f64;
            fint += o[0][1] as f64 * da;
        }
        let inner: f64 = exp[..nb].iter().sum();
        exp[nb] = (N as f64 - inner).max(0.0);
        let mut obs = vec![0.0; nb + 1];
        let mut w_in = Vec::with_capacity(N);
        for o in &out {
            assert!(finite(o), "{name}: non-finite draw {o:?}");
            if o[0][3] != 1.0 {
                obs[nb] += 1.0;
                w_in.push(0.0);
                continue;
            }
            // f (and the weight) is 0 where a perturbed draw from the glass lands beyond the
            // critical angle: the model transmits no order under TIR of the Snell direction.
            assert!(o[1][0] > 0.0 && o[1][2] >= 0.0, "{name}: draw {o:?}");
            // The drawn branch is the side's: transmission iff ω_i and ω_o are on opposite sides.
            assert_eq!(o[1][3] == 1.0, (o[0][2] as f64) * w[2] < 0.0, "{name}: branch {o:?}");
            let c = assign(o);
            obs[c] += 1.0;
            w_in.push(if c < nb { o[1][2] as f64 } else { 0.0 });
        }
        let wmean = w_in.iter().sum::<f64>() / N as f64;
        let wsd = (w_in.iter().map(|x| (x - wmean).powi(2)).sum::<f64>() / (N * (N - 1)) as f64).sqrt();
        let sides: Vec<usize> = centres.iter().map(|c| c.0).collect();
        println!(
            "{name}: {} order lobes ({} in the glass), ∫ f dxy over the cells {fint:.5}, mean weight there {wmean:.5} ± {wsd:.5}",
            centres.len(),
            sides.iter().filter(|&&s| s == 1).count()
        );
        assert!(
            (wmean - fint).abs() < 4.0 * wsd + 3e-3 * fint,
            "{name}: mean weight {wmean} vs ∫ f {fint}"
        );
        let r = chi_square::pearson(&obs, &exp, 5.0).unwrap_or_else(|e| panic!("{name}: {e}"));
        println!(
            "chi-square {name}: χ² = {:.2}, dof = {}, p = {:.4}; pdf mass in the cells {:.5}",
            r.statistic,
            r.dof,
            r.p_value,
            inner / N as f64
        );
        assert!(r.p_value > alpha, "{name}: p = {} < {alpha}", r.p_value);
        assert!(
            sides.contains(&0) && sides.contains(&1),
            "{name}: lobes on one side only"
        );
        assert!(centres.len() >= 4, "{name}: only {} lobes sampled", centres.len());
    }
}

/// In the narrow-bound limit the widened orders are the delta orders: at σ² = 1e-9 a draw's
/// weight f_pc |cos θ_i| / pdf is its order's delta weight M₀₀ / pmf to 1e-2 (3e-2 within 1 % of
/// the critical angle; all but 0.1 % of the draws) and the means agree to 1e-3. At the bound's σ²
/// the mean moves by the variation of M_m across the lobes and by the parts of lobes cut off by the
/// horizon or, inside the glass, by the critical angle, where the model transmits nothing (< 30 %;
/// 21 % for the 4° bound at 50°).
#[test]
fn narrow_bound_limit_is_the_delta_grating() {
    const N: usize = 40000;
    let mut rng = Rng(0xD1B54A32D192ED03);
    for (name, gr, lam, w, var, nc) in pc_configs() {
        let mut means = Vec::new();
        for v in [1e-9, var] {
            let out = run(&pc_draws(gr, lam, w, v, nc, N, &mut rng));
            let (mut sum, mut coh, mut off) = (0.0, 0.0, 0usize);
            for o in &out {
                assert!(finite(o), "{name}: non-finite {o:?}");
                let x = if o[0][3] == 1.0 { o[1][2] as f64 } else { 0.0 };
                assert!(x >= 0.0, "{name}: weight {o:?}");
                sum += x;
                coh += o[3][0] as f64;
                // Per draw to 1 %: a wrong order, lobe normalisation or radiance factor is O(1).
                // Finer is not an invariant here: f32 rounds a lobe's centre by ~1e-7 (0.3 % of
                // the weight at σ = 3e-5, more under a coat's conversions), ê and Fresnel at
                // grazing orders vary by 0.4 % across the lobe, and within 1 % of the critical
                // angle (an order drawn from inside the glass) the Fresnel slope diverges: 3 %.
                let wz = o[2][2] as f64;
                let near_critical = wz < 0.0 && N_GLASS * (1.0 - wz * wz).sqrt() > 0.99;
                let tol = if near_critical { 3e-2 } else { 1e-2 };
                if v < 1e-6 && (x - o[3][0] as f64).abs() > tol * (1.0 + o[3][0] as f64) {
                    if off < 5 {
                        println!("{name}: draw off its delta weight: {:?}", &o[..4]);
                    }
                    off += 1;
                }
            }
            let (mean, cm) = (sum / N as f64, coh / N as f64);
            println!("{name}: σ² = {v:.2e}: mean weight {mean:.5}, delta {cm:.5}, draws off by > 1 %: {off}");
            if v < 1e-6 {
                assert!(off * 1000 < N, "{name}: {off} draws differ from their delta weight");
                assert!((mean / cm - 1.0).abs() < 1e-3, "{name}: {mean} vs delta {cm}");
            }
            means.push(mean);
        }
        println!("{name}: widened / delta mean weight {:.4}", means[1] / means[0]);
        assert!(
            (means[1] / means[0] - 1.0).abs() < 0.3,
            "{name}: {} vs {}",
            means[1],
            means[0]
        );
    }
}

/// Near-singular (σ² = 1e-14) and huge (σ² = 0.05) bounds, grazing ω_o on both faces and ω_o
/// inside beyond the critical angle, bare and coated: every output finite, every pdf, f and
/// weight ≥ 0.
#[test]
fn widened_extremes_are_finite() {
    let mut rng = Rng(7);
    let gr = Gr {
        g_deg: 20.0,
        period: 1.2,
        height: 0.2,
        profile: SINUS,
    };
    let mut cases = Vec::new();
    for var in [1e-14, 0.05] {
        for th in [0.0, 75.0, 89.5, 89.99, 130.0, 179.0, 90.5, 90.01] {
            for nc in [0.0, 1.6] {
                cases.extend(pc_draws(gr, 600.0, dir(th, 40.0), var, nc, 64, &mut rng));
            }
            for k in 0..64 {
                let mut p = case(4, gr, 600.0, dir(th, 40.0));
                p.var = var;
                p.nc = if k % 2 == 0 { 0.0 } else { 1.6 };
                let (x, y) = (rng.next() as f64 * 1.4 - 0.7, rng.next() as f64 * 1.4 - 0.7);
                let z = (1.0 - x * x - y * y).max(0.0).sqrt();
                p.w2 = [x, y, if rng.next() < 0.5 { -z } else { z }];
                cases.push(p);
            }
        }
    }
    let out = run(&cases);
    for (c, o) in cases.iter().zip(&out) {
        assert!(finite(o), "non-finite {o:?} for σ² {} ω_o {:?}", c.var, c.w);
        if c.op == 3 && o[0][3] == 1.0 {
            assert!(o[1][0] >= 0.0 && o[1][1] >= 0.0 && o[1][2] >= 0.0, "negative {o:?}");
        }
        if c.op == 4 {
            assert!(o[0][0] >= 0.0 && o[0][1] >= 0.0, "negative pdf/f {o:?}");
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The coated transmission grating (glsl/bsdf/coated_transmission_grating.glsl).

const N_COAT: f64 = 1.6;

/// The f64 composite of an in-plane order (ĝ in the plane of incidence, so s and p never mix):
/// T_in (air → coat) · the coat-frame order (λ/n_c, n/n_c: the uncoated model) · T_out (coat →
/// air), each s/p power factor in radiance form, plus the top reflection on the specular lobe.
/// Returns (ω_o outside, M₀₀); None if evanescent or trapped in the coat.
fn model_coated(gr: Gr, lam: f64, n: f64, nc: f64, wi: [f64; 3], transmit: bool, m: i32) -> Option<([f64; 3], f64)> {
    let into = |w: [f64; 3]| {
        let (x, y) = (w[0] / nc, w[1] / nc);
        [x, y, (1.0 - x * x - y * y).sqrt()]
    };
    let wic = if wi[2] > 0.0 { into(wi) } else { wi };
    let (woc, e, _) = model_order(gr, lam / nc, n / nc, wic, transmit, m)?;
    let wo = if woc[2] > 0.0 {
        let (x, y) = (woc[0] * nc, woc[1] * nc);
        if x * x + y * y >= 1.0 {
            return None; // trapped in the coat
        }
        [x, y, (1.0 - x * x - y * y).sqrt()]
    } else {
        woc
    };
    let (ei, ex) = sides(wic, n / nc);
    let (gs, gp) = {
        let (rs, rp) = fresnel_sp(wic[2].abs(), ex / ei);
        if transmit {
            let k = (ex / ei).powi(2);
            ((1.0 - rs) * k, (1.0 - rp) * k)
        } else {
            (rs, rp)
        }
    };
    let (tis, tip) = if wi[2] > 0.0 {
        let (rs, rp) = fresnel_sp(wi[2], nc);
        ((1.0 - rs) * nc * nc, (1.0 - rp) * nc * nc)
    } else {
        (1.0, 1.0)
    };
    let (tos, top) = if wo[2] > 0.0 {
        let (rs, rp) = fresnel_sp(woc[2], 1.0 / nc);
        ((1.0 - rs) / (nc * nc), (1.0 - rp) / (nc * nc))
    } else {
        (1.0, 1.0)
    };
    let mut m00 = 0.5 * e * (tis * gs * tos + tip * gp * top);
    if !transmit && m == 0 && wi[2] > 0.0 {
        let (rs, rp) = fresnel_sp(wi[2], nc);
        m00 += 0.5 * (rs + rp);
    }
    Some((wo, m00))
}

/// The coated lobes against the f64 composite, in the plane of incidence, from the air and from
/// the glass, every order of both branches; the light-side albedo is their power sum (plus the
/// top reflection), ≤ 1, and < 1 by what the single-pass coat drops.
#[test]
fn coated_lobes_match_the_f64_composite() {
    let grs = [
        Gr {
            g_deg: 0.0,
            period: 1.6,
            height: 0.15,
            profile: SINUS,
        },
        Gr {
            g_deg: 0.0,
            period: 1.0,
            height: 0.4,
            profile: SAW_RISE,
        },
    ];
    let mut cases = Vec::new();
    let mut want = Vec::new();
    let mut albedo_want = Vec::new();
    for gr in grs {
        for lam in [450.0, 600.0] {
            // (150° would send m = −2 of λ = 600 nm exactly along the surface, a measure-zero
            // direction whose side the lobe cannot tell: 148°.)
            for th in [0.0, 30.0, 65.0, 148.0, 170.0] {
                let wi = dir(th, 0.0);
                let mut total = 0.0;
                if wi[2] > 0.0 {
                    let (rs, rp) = fresnel_sp(wi[2], N_COAT);
                    total += 0.5 * (rs + rp);
                }
                for transmit in [false, true] {
                    for m in -15..=15 {
                        let Some((wo, m00)) = model_coated(gr, lam, N_GLASS, N_COAT, wi, transmit, m) else {
                            continue;
                        };
                        let (ei, _) = sides(wi, N_GLASS);
                        let (eo, _) = sides(wo, N_GLASS);
                        let top = if !transmit && m == 0 && wi[2] > 0.0 {
                            let (rs, rp) = fresnel_sp(wi[2], N_COAT);
                            0.5 * (rs + rp)
                        } else {
                            0.0
                        };
                        total += (m00 - top) * (ei / eo).powi(2);
                        let mut c = case(6, gr, lam, wo);
                        c.nc = N_COAT;
                        c.w2 = wi;
                        c.transmit = transmit;
                        c.m = m;
                        cases.push(c);
                        want.push((th, lam, transmit, m, m00));
                    }
                }
                let mut c = case(6, gr, lam, wi);
                c.nc = N_COAT;
                cases.push(c);
                want.push((th, lam, false, 99, f64::NAN));
                albedo_want.push((th, lam, total));
            }
        }
    }
    let out = run(&cases);
    let mut worst: f64 = 0.0;
    let mut albedos = albedo_want.iter();
    for (o, &(th, lam, transmit, m, m00)) in out.iter().zip(&want) {
        assert!(finite(o), "non-finite {o:?}");
        if m == 99 {
            let &(_, _, a) = albedos.next().unwrap();
            let got = o[0][0] as f64;
            println!(
                "θ_i = {th}°, λ = {lam}: albedo {got:.6} (model {a:.6}), {} orders",
                o[0][1]
            );
            assert!(
                (got - a).abs() < 2e-5 + 1e-4 * a,
                "albedo at θ_i {th}, λ {lam}: {got} vs {a}"
            );
            assert!(got <= 1.0 + 1e-5, "albedo {got} > 1");
            continue;
        }
        let got = o[1][0] as f64;
        let err = (got - m00).abs() / (1e-3 + m00);
        worst = worst.max(err);
        assert!(
            (got - m00).abs() < 2e-6 + 2e-4 * m00,
            "θ_i {th}, λ {lam}, transmit {transmit}, m {m}: M₀₀ {got} vs model {m00}"
        );
    }
    println!(
        "coated lobes vs the f64 composite: worst relative error {worst:.2e} over {} lobes",
        want.len()
    );
}

/// Chi-square of the coated backward sampler's (top/branch, order) frequencies against
/// ctgrating_pmf, with one cell for the draws that fail (orders trapped in the coat); the
/// sampler's pmf is the pmf function's, and every weight M₀₀/pmf is finite.
#[test]
fn coated_sampler_matches_its_pmf() {
    const N: usize = 20000;
    let sinus = Gr {
        g_deg: 25.0,
        period: 1.6,
        height: 0.15,
        profile: SINUS,
    };
    let configs = [
        ("coated sinusoid, air side 20°", sinus, 550.0, dir(20.0, 30.0)),
        ("coated sinusoid, air side 75°", sinus, 480.0, dir(75.0, 200.0)),
        ("coated sinusoid, glass side 25°", sinus, 550.0, dir(155.0, 10.0)),
    ];
    let draws = lobe_draws_and_pmfs(5, N_COAT, &configs, N, 0x853C49E6748FEA9B, |o| o[2][0] as f64);
    let alpha = chi_square::sidak(0.01, configs.len());
    for ((name, ..), (pmf, out)) in configs.iter().zip(&draws) {
        let total: f64 = pmf.iter().sum();
        assert!(total <= 1.0 + 1e-5 && total > 0.5, "{name}: Σ pmf = {total}");
        let mut obs = vec![0.0; LOBE_CELLS + 1];
        for o in out {
            assert!(finite(o), "{name}: non-finite");
            if o[0][0] != 1.0 {
                obs[LOBE_CELLS] += 1.0;
                continue;
            }
            let j = lobe_cell(o);
            obs[j] += 1.0;
            let (p, q) = (o[0][3] as f64, o[1][3] as f64);
            assert!(
                (p - pmf[j]).abs() < 1e-5 && (p - q).abs() < 1e-5,
                "{name}: sampler pmf {p} vs {} / {q}",
                pmf[j]
            );
            let w = o[3][0] as f64 / p;
            assert!(w.is_finite() && w > 0.0, "{name}: weight {w} ({o:?})");
        }
        let mut exp: Vec<f64> = pmf.iter().map(|p| p * N as f64).collect();
        exp.push((1.0 - total).max(0.0) * N as f64);
        let r = chi_square::pearson(&obs, &exp, 5.0).unwrap_or_else(|e| panic!("{name}: {e}"));
        println!(
            "chi-square {name}: Σ pmf = {total:.5} (failures {}), χ² = {:.2}, dof = {}, p = {:.4}",
            obs[LOBE_CELLS], r.statistic, r.dof, r.p_value
        );
        assert!(r.p_value > alpha, "{name}: p = {} < {alpha}", r.p_value);
    }
}
