//! Birefringent slab (glsl/bsdf/birefringent.glsl through glsl/tests/birefringent.comp),
//! docs/PHYSICS.md §6.7, against:
//! * the oracle `shared/oracles/fresnel_mueller.py` §4 (values copied below): the quartz plate
//!   n_o = 1.5443, n_e = 1.5534, d = 16.19 µm at 589.3 nm has δ = 1.57084 rad (π/2), and a
//!   quarter-wave plate with its fast axis at 45° turns x-linear light into (1, 0, 0, −1);
//! * an f64 Jones-calculus reference written here: every incoherent term of the slab (entry,
//!   k round trips through the two retarder passes, exit or front exit) as a Jones product,
//!   converted to Mueller by M_ij = ½ tr(σ_i J σ_j J†) in the §1.4 Stokes convention and summed
//!   until the terms vanish; n_e,eff from the textbook (cos²θ/n_o² + sin²θ/n_e²)^−½;
//! * the white furnace: the lossless slab's R + T = 1 (row 0 of R + T is (1, 0, 0, 0));
//! * the Δn = 0 limit: the incoherent series of glsl/bsdf/smooth_dielectric.glsl's four
//!   interface matrices (a smooth dielectric slab pair);
//! * grazing incidence: finite, R → M_R, T → 0.
//!
//! Measured errors are printed (run with --nocapture).
mod render;
use crate::common;
use glint::bsdf_tables::thin_film::C64;
use glint::gpu::KernelSet;

type V4 = [f32; 4];
type M4 = [[f64; 4]; 4];
type J2 = [[C64; 2]; 2];
type V3 = [f64; 3];

const OUT: usize = 16;

struct Case {
    op: u32,
    lambda: f64,
    n: f64,
    dn: f64,
    d_um: f64,
    lobe: u32,
    e1: [f64; 2],
    dir: V3,
    axis: V3,
}

impl Case {
    fn slab(dir: V3, axis: V3, n: f64, dn: f64, d_um: f64, lambda: f64) -> Case {
        Case {
            op: 0,
            lambda,
            n,
            dn,
            d_um,
            lobe: 0,
            e1: [1.0, 0.0],
            dir,
            axis,
        }
    }
    fn input(&self) -> [V4; 4] {
        let f = |x: f64| x as f32;
        [
            [self.op as f32, f(self.lambda), f(self.n), f(self.dn)],
            [f(self.d_um), self.lobe as f32, f(self.e1[0]), f(self.e1[1])],
            [f(self.dir[0]), f(self.dir[1]), f(self.dir[2]), 0.0],
            [f(self.axis[0]), f(self.axis[1]), f(self.axis[2]), 0.0],
        ]
    }
}

fn run(cases: &[Case]) -> Vec<Vec<V4>> {
    let ctx = common::context();
    let mut ks = KernelSet::new(&ctx).unwrap();
    let input: Vec<V4> = cases.iter().flat_map(|c| c.input()).collect();
    let out = common::kernel::run_kernel(
        &ctx,
        &mut ks,
        "tests_birefringent",
        &[],
        &input,
        cases.len(),
        OUT * cases.len(),
    );
    drop(ks);
    common::assert_no_validation_errors();
    out.chunks(OUT).map(|c| c.to_vec()).collect()
}

/// The matrix stored as four GLSL columns at o[k..k+4]: element (r, c) = o[k + c][r].
fn mat(o: &[V4], k: usize) -> M4 {
    let mut m = [[0.0; 4]; 4];
    for (r, row) in m.iter_mut().enumerate() {
        for (c, x) in row.iter_mut().enumerate() {
            *x = o[k + c][r] as f64;
        }
    }
    m
}

fn mmul(a: &M4, b: &M4) -> M4 {
    let mut m = [[0.0; 4]; 4];
    for r in 0..4 {
        for c in 0..4 {
            m[r][c] = (0..4).map(|k| a[r][k] * b[k][c]).sum();
        }
    }
    m
}

fn madd(a: &M4, b: &M4) -> M4 {
    let mut m = *a;
    for r in 0..4 {
        for c in 0..4 {
            m[r][c] += b[r][c];
        }
    }
    m
}

fn mvec(a: &M4, v: [f64; 4]) -> [f64; 4] {
    let mut o = [0.0; 4];
    for (r, x) in o.iter_mut().enumerate() {
        *x = (0..4).map(|k| a[r][k] * v[k]).sum();
    }
    o
}

fn max_diff(a: &M4, b: &M4) -> f64 {
    (0..16)
        .map(|i| (a[i / 4][i % 4] - b[i / 4][i % 4]).abs())
        .fold(0.0, f64::max)
}

/// Stokes rotator R(ψ) of §1.4.
fn rot(psi: f64) -> M4 {
    let (c, s) = ((2.0 * psi).cos(), (2.0 * psi).sin());
    [
        [1.0, 0.0, 0.0, 0.0],
        [0.0, c, s, 0.0],
        [0.0, -s, c, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

// --- f64 vectors and 2×2 complex (Jones) matrices ---

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn norm(a: V3) -> V3 {
    let l = dot(a, a).sqrt();
    [a[0] / l, a[1] / l, a[2] / l]
}
fn neg(a: V3) -> V3 {
    [-a[0], -a[1], -a[2]]
}

fn jmul(a: &J2, b: &J2) -> J2 {
    let mut m = [[C64::default(); 2]; 2];
    for r in 0..2 {
        for c in 0..2 {
            m[r][c] = a[r][0] * b[0][c] + a[r][1] * b[1][c];
        }
    }
    m
}
fn jdiag(a: f64, b: f64) -> J2 {
    [[C64::real(a), C64::default()], [C64::default(), C64::real(b)]]
}

/// Linear retarder, fast axis at θ, the slow component lagging by δ (fresnel_mueller.py
/// `retarder_jones`): Rot(θ) diag(1, e^{iδ}) Rot(θ)ᵀ.
fn jret(theta: f64, delta: f64) -> J2 {
    let (c, s) = (theta.cos(), theta.sin());
    let e = C64::new(delta.cos(), delta.sin());
    let r = [[C64::real(c), C64::real(-s)], [C64::real(s), C64::real(c)]];
    let rt = [[C64::real(c), C64::real(s)], [C64::real(-s), C64::real(c)]];
    let d = [[C64::real(1.0), C64::default()], [C64::default(), e]];
    jmul(&jmul(&r, &d), &rt)
}

/// Mueller matrix of a Jones matrix in the §1.4 convention: M_ij = ½ tr(σ_i J σ_j J†), with
/// σ₀ = I, σ₁ = diag(1, −1), σ₂ = [[0, 1], [1, 0]], σ₃ = [[0, −i], [i, 0]] (S₃ = 2 Im(E_x* E_y)).
fn mueller(j: &J2) -> M4 {
    let z = C64::default();
    let one = C64::real(1.0);
    let i = C64::new(0.0, 1.0);
    let sig: [J2; 4] = [
        [[one, z], [z, one]],
        [[one, z], [z, -one]],
        [[z, one], [one, z]],
        [[z, -i], [i, z]],
    ];
    let jh: J2 = [[j[0][0].conj(), j[1][0].conj()], [j[0][1].conj(), j[1][1].conj()]];
    let mut m = [[0.0; 4]; 4];
    for a in 0..4 {
        for b in 0..4 {
            let p = jmul(&jmul(&jmul(&sig[a], j), &sig[b]), &jh);
            m[a][b] = 0.5 * (p[0][0] + p[1][1]).re;
        }
    }
    m
}

/// (δ, θ_fast) of one pass with wave normal k, optic axis a, in the frame (ŝ, k × ŝ).
fn pass_ref(k: V3, a: V3, s: V3, n: f64, dn: f64, d_um: f64, lambda_nm: f64, ct: f64) -> (f64, f64) {
    // cos²θ + sin²θ = 1 needs |a| = 1 to f64 precision (an f32-rounded axis is off by ~1e-7,
    // which shifts n_e,eff − n_o by ~1e-7 n: 1e-4 relative at Δn = 1e-3).
    let a = if dot(a, a) > 0.0 { norm(a) } else { a };
    let o = cross(k, a);
    if dot(o, o) < 1e-24 || dn == 0.0 {
        return (0.0, 0.0);
    }
    let (no, ne) = (n - 0.5 * dn, n + 0.5 * dn);
    let c = dot(k, a);
    let s2 = dot(o, o);
    let neff = 1.0 / (c * c / (no * no) + s2 / (ne * ne)).sqrt();
    let delta = 2.0 * std::f64::consts::PI / (lambda_nm * 1e-3) * d_um * (neff - no) / ct;
    (delta, dot(o, cross(k, s)).atan2(dot(o, s)))
}

/// The slab's (R, T) Mueller matrices by Jones calculus, each incoherent term summed.
fn slab_ref(d_in: V3, a: V3, n: f64, dn: f64, d_um: f64, lambda_nm: f64) -> (M4, M4) {
    let s = {
        let t = [-d_in[1], d_in[0], 0.0];
        if dot(t, t).sqrt() > 1e-6 {
            norm(t)
        } else {
            [1.0, 0.0, 0.0]
        }
    };
    let ci = d_in[2].abs();
    let ct = (1.0 - (1.0 - ci * ci) / (n * n)).sqrt();
    let rs = (ci - n * ct) / (ci + n * ct);
    let rp = (n * ci - ct) / (n * ci + ct);
    let num = 2.0 * (ci * n * ct).sqrt();
    let (ts, tp) = (num / (ci + n * ct), num / (n * ci + ct));
    let k1 = norm([d_in[0] / n, d_in[1] / n, ct * d_in[2].signum()]);
    let k2 = [k1[0], k1[1], -k1[2]];
    let (d1, th1) = pass_ref(k1, a, s, n, dn, d_um, lambda_nm, ct);
    let (d2, th2) = pass_ref(k2, a, s, n, dn, d_um, lambda_nm, ct);
    let (j1, j2) = (jret(th1, d1), jret(th2, d2));
    let (rf, ri, tt) = (jdiag(rs, rp), jdiag(-rs, -rp), jdiag(ts, tp));
    let round = jmul(&jmul(&jmul(&ri, &j2), &ri), &j1);
    let mut t_sum = [[0.0; 4]; 4];
    let mut r_sum = mueller(&rf);
    let mut state = tt; // after entry, k round trips done
    for _ in 0..100000 {
        let t_term = mueller(&jmul(&tt, &jmul(&j1, &state)));
        let r_term = mueller(&jmul(&tt, &jmul(&j2, &jmul(&ri, &jmul(&j1, &state)))));
        t_sum = madd(&t_sum, &t_term);
        r_sum = madd(&r_sum, &r_term);
        if t_term[0][0] + r_term[0][0] < 1e-17 {
            break;
        }
        state = jmul(&round, &state);
    }
    (r_sum, t_sum)
}

fn dir(theta_deg: f64, phi_deg: f64) -> V3 {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]
}

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Quartz (fresnel_mueller.py §4): mean index and Δn of n_o = 1.5443, n_e = 1.5534.
const QUARTZ_N: f64 = 0.5 * (1.5443 + 1.5534);
const QUARTZ_DN: f64 = 1.5534 - 1.5443;

#[test]
fn quartz_plate_is_a_quarter_wave_retarder() {
    let down = [0.0, 0.0, -1.0];
    let h = std::f64::consts::FRAC_1_SQRT_2;
    // Optic axis at −45° in the beam frame (x̂ = ŝ = +x, ŷ = d × x̂ = −y): a = (h, h, 0); the
    // o-wave (fast) axis ⟂ it is at +45°.
    let axis = [h, h, 0.0];
    let pass = Case {
        op: 2,
        d_um: 2.0 * std::f64::consts::PI / 0.5893 * 16.19,
        ..Case::slab(down, [1.0, 0.0, 0.0], QUARTZ_N, QUARTZ_DN, 0.0, 589.3)
    };
    let slab = Case::slab(down, axis, QUARTZ_N, QUARTZ_DN, 16.19, 589.3);
    let out = run(&[pass, slab]);
    let (delta, theta) = (out[0][0][0] as f64, out[0][0][1] as f64);
    println!(
        "quartz: δ = {delta:.6} rad (oracle 1.57084), fast axis θ = {:.4}°",
        theta.to_degrees()
    );
    assert!((delta - 1.57084).abs() < 2e-5, "δ = {delta}");
    // The fast axis is the o-wave polarization, ⟂ the optic axis (here x̂): ±90°.
    assert!((theta.abs() - std::f64::consts::FRAC_PI_2).abs() < 1e-5, "θ = {theta}");

    // The slab: T acting on x-linear light, normalised. The first pass gives the oracle's
    // (1, 0, 0, −1); the internal round trips (3δ, 5δ, … with weights R², R⁴ ≈ 0.2 %) pull S₃
    // toward 0 by ≈ 2R²; the Jones reference sums them.
    let t = mat(&out[1], 4);
    let (_, t_ref) = slab_ref(down, axis, QUARTZ_N, QUARTZ_DN, 16.19, 589.3);
    let s = mvec(&t, [1.0, 1.0, 0.0, 0.0]);
    let s_ref = mvec(&t_ref, [1.0, 1.0, 0.0, 0.0]);
    let sn: Vec<f64> = s.iter().map(|x| x / s[0]).collect();
    println!(
        "quartz slab: T·(1,1,0,0)/S₀ = {sn:.6?} (Jones reference {:.6?})",
        s_ref.map(|x| x / s_ref[0])
    );
    assert!(max_diff(&t, &t_ref) < 2e-5, "T vs Jones: {}", max_diff(&t, &t_ref));
    assert!(
        sn[1].abs() < 1e-3 && sn[2].abs() < 1e-3 && (sn[3] + 1.0).abs() < 0.01,
        "{sn:?}"
    );
}

#[test]
fn slab_matches_jones_reference() {
    let mut rng = Rng(0x9e3779b97f4a7c15);
    let mut cases = Vec::new();
    for i in 0..96 {
        let theta = [0.0, 20.0, 45.0, 60.0, 75.0, 85.0][i % 6] + rng.next();
        let mut d = dir(theta, 360.0 * rng.next());
        if i % 2 == 1 {
            d[2] = -d[2]; // entering through the other face
        }
        let d_in = neg(d);
        let axis = if i % 3 == 0 {
            norm([rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5]) // crystal axis
        } else {
            let p = std::f64::consts::TAU * rng.next();
            [p.cos(), p.sin(), 0.0] // in-plane (plane stress)
        };
        let n = 1.3 + 0.4 * rng.next();
        let dn = 0.01 * (2.0 * rng.next() - 1.0);
        let d_um = [5.0, 50.0, 500.0, 1000.0][i % 4] * (0.5 + rng.next());
        let lambda = 380.0 + 400.0 * rng.next();
        cases.push(Case::slab(d_in, axis, n, dn, d_um, lambda));
    }
    let out = run(&cases);
    let mut worst: f64 = 0.0;
    for (c, o) in cases.iter().zip(&out) {
        // Reference at the f32-rounded inputs the GPU sees.
        let r32 = |v: V3| v.map(|x| x as f32 as f64);
        let (r_ref, t_ref) = slab_ref(
            r32(c.dir),
            r32(c.axis),
            c.n as f32 as f64,
            c.dn as f32 as f64,
            c.d_um as f32 as f64,
            c.lambda as f32 as f64,
        );
        let e = max_diff(&mat(o, 0), &r_ref).max(max_diff(&mat(o, 4), &t_ref));
        assert!(
            e < 5e-5,
            "case {c:?}: max |GPU − Jones| = {e}",
            c = (c.dir, c.axis, c.n, c.dn, c.d_um, c.lambda)
        );
        worst = worst.max(e);
    }
    println!(
        "slab vs Jones reference: max |ΔM| = {worst:.3e} over {} cases",
        cases.len()
    );
}

#[test]
fn lossless_slab_white_furnace() {
    let mut cases = Vec::new();
    let thetas = [
        0.0, 10.0, 30.0, 45.0, 56.0, 60.0, 70.0, 80.0, 85.0, 88.0, 89.0, 89.9, 89.99,
    ];
    for (i, &t) in thetas.iter().enumerate() {
        for (j, &(dn, d_um)) in [(0.0, 1.0), (1e-3, 2000.0), (-5e-3, 300.0), (0.02, 50.0)]
            .iter()
            .enumerate()
        {
            let axis = if j % 2 == 0 {
                norm([1.0, 2.0, 0.0])
            } else {
                norm([0.3, -0.5, 0.8])
            };
            let d_in = neg(dir(t, 37.0 * i as f64));
            cases.push(Case::slab(d_in, axis, 1.5, dn, d_um, 550.0 + 10.0 * j as f64));
        }
    }
    let out = run(&cases);
    let mut worst = [0.0f64; 2];
    for (k, o) in out.iter().enumerate() {
        let (r, t) = (mat(o, 0), mat(o, 4));
        let theta = thetas[k / 4];
        let tol = if theta < 89.0 { 2e-6 } else { 2e-5 };
        for j in 0..4 {
            let sum = r[0][j] + t[0][j] - if j == 0 { 1.0 } else { 0.0 };
            worst[(theta >= 89.0) as usize] = worst[(theta >= 89.0) as usize].max(sum.abs());
            assert!(
                sum.abs() < tol,
                "θ = {theta}°, case {k}: row-0 R + T − δ₀ⱼ at j = {j}: {sum:e}"
            );
        }
    }
    println!(
        "white furnace: max |R + T − 1| (row 0) = {:.2e} for θ < 89°, {:.2e} for 89°–89.99°",
        worst[0], worst[1]
    );
}

#[test]
fn isotropic_slab_equals_dielectric_pair() {
    let thetas = [0.0, 15.0, 40.0, 56.31, 70.0, 85.0, 89.5];
    let n = 1.5;
    let mut cases = Vec::new();
    for &t in &thetas {
        let w = dir(t, 0.0);
        cases.push(Case::slab(neg(w), [1.0, 0.0, 0.0], n, 0.0, 1000.0, 550.0));
        cases.push(Case {
            op: 3,
            ..Case::slab(w, [0.0; 3], n, 0.0, 0.0, 550.0)
        });
        cases.push(Case {
            op: 4,
            ..Case::slab(w, [0.0; 3], n, 0.0, 0.0, 550.0)
        });
    }
    let out = run(&cases);
    let mut worst: f64 = 0.0;
    for (k, &t) in thetas.iter().enumerate() {
        let (r, tr) = (mat(&out[3 * k], 0), mat(&out[3 * k], 4));
        let d = &out[3 * k + 1];
        let (front, entry, inside, exit) = (mat(d, 0), mat(d, 4), mat(d, 8), mat(d, 12));
        // The smooth-dielectric pair: T = Σ exit (inside²)^k entry, R = front + Σ exit inside (inside²)^k entry.
        let mut t_pair = [[0.0; 4]; 4];
        let mut r_pair = front;
        let mut state = entry;
        let round = mmul(&inside, &inside);
        for _ in 0..4000 {
            t_pair = madd(&t_pair, &mmul(&exit, &state));
            r_pair = madd(&r_pair, &mmul(&exit, &mmul(&inside, &state)));
            state = mmul(&round, &state);
        }
        let e = max_diff(&r, &r_pair).max(max_diff(&tr, &t_pair));
        // The f64 closed form of the same series (real amplitudes, per polarization
        // T = (1 − R)/(1 + R); C = Σ of the s·p products).
        let ci = t.to_radians().cos();
        let ct = (1.0 - (1.0 - ci * ci) / (n * n)).sqrt();
        let (rs, rp) = ((ci - n * ct) / (ci + n * ct), (n * ci - ct) / (n * ci + ct));
        let (rs2, rp2) = (rs * rs, rp * rp);
        let (ts2, tp2) = (1.0 - rs2, 1.0 - rp2);
        let g = (rs * rp) * (rs * rp);
        let (r_s, r_p) = (2.0 * rs2 / (1.0 + rs2), 2.0 * rp2 / (1.0 + rp2));
        let (t_s, t_p) = (ts2 / (1.0 + rs2), tp2 / (1.0 + rp2));
        let c_t = ts2 * tp2 / (1.0 - g);
        let c_r = rs * rp * (1.0 + ts2 * tp2 / (1.0 - g));
        let form = |a: f64, b: f64, c: f64| -> M4 {
            [
                [a, b, 0.0, 0.0],
                [b, a, 0.0, 0.0],
                [0.0, 0.0, c, 0.0],
                [0.0, 0.0, 0.0, c],
            ]
        };
        let r_cf = form(0.5 * (r_s + r_p), 0.5 * (r_s - r_p), c_r);
        let t_cf = form(0.5 * (t_s + t_p), 0.5 * (t_s - t_p), c_t);
        let e_cf = max_diff(&r, &r_cf).max(max_diff(&tr, &t_cf));
        let pmf = out[3 * k + 2][0][0] as f64;
        // §6.7 literally (one back reflection, one pass for T): R + T per polarization is
        // R + (1 − R)²(1 + R) < 1, the deficit that the all-orders sum removes.
        let first = |r2: f64| r2 + (1.0 - r2) * (1.0 - r2) * (1.0 + r2);
        println!(
            "θ = {t:5.2}°: first-order-only R + T = {:.6} (s), {:.6} (p)",
            first(rs2),
            first(rp2)
        );
        println!(
            "θ = {t:5.2}°: R₀₀ = {:.6}, T₀₀ = {:.6}, |slab − dielectric pair| = {e:.2e}, |slab − f64 closed form| = \
             {e_cf:.2e}, pmf = {pmf:.6}",
            r[0][0], tr[0][0]
        );
        assert!(e_cf < 2e-6, "θ = {t}: {e_cf}");
        // The pair's own f32 error grows at grazing incidence, where its inside reflection
        // recomputes the outside cosine from a near-critical one (smooth_dielectric.glsl).
        assert!(e < if t < 89.0 { 2e-6 } else { 5e-5 }, "θ = {t}: {e}");
        assert!((pmf - r[0][0]).abs() < 2e-6, "θ = {t}: pmf {pmf} vs R₀₀ {}", r[0][0]);
        // Both polarizations keep their own power split: no retardance, B and C as a pair.
        assert!(r[2][3].abs() < 1e-7 && tr[2][3].abs() < 1e-7);
        worst = worst.max(e);
    }
    println!("Δn = 0 vs smooth dielectric slab pair: max |ΔM| = {worst:.2e}");
}

#[test]
fn grazing_incidence_is_finite() {
    let mut cases = Vec::new();
    let cosines: [f64; 7] = [0.0, 1e-9, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3];
    for &c in &cosines {
        let s = (1.0 - c * c).sqrt();
        cases.push(Case::slab(
            [s, 0.0, -c],
            norm([1.0, 1.0, 0.3]),
            1.5,
            2e-3,
            2000.0,
            500.0,
        ));
    }
    let out = run(&cases);
    for (o, &c) in out.iter().zip(&cosines) {
        let (r, t) = (mat(o, 0), mat(o, 4));
        assert!(
            r.iter().chain(t.iter()).flatten().all(|x| x.is_finite()),
            "cos {c}: {r:?} {t:?}"
        );
        let sum = r[0][0] + t[0][0];
        println!(
            "cos θ_i = {c:e}: R₀₀ = {:.7}, T₀₀ = {:.3e}, R + T = {sum:.7}",
            r[0][0], t[0][0]
        );
        assert!(t[0][0] >= 0.0 && t[0][0] < 10.0 * c + 1e-6, "T₀₀ = {}", t[0][0]);
        assert!((sum - 1.0).abs() < 3e-5, "cos {c}: R + T = {sum}");
    }
}

#[test]
fn lobe_is_expressed_in_the_callers_frame() {
    // Transmission: e1 = cos β ŝ + sin β (d × ŝ) gives M(e1) = R(β) M(ŝ) R(−β) (d_out = d_in).
    // Reflection at oblique incidence: e1 = ±ŝ gives M(ŝ) itself.
    let axis = norm([0.4, -0.7, 0.2]);
    let wo = dir(50.0, 20.0);
    let beta: f64 = 0.7;
    let slab = |d_in: V3| Case::slab(d_in, axis, 1.5, 3e-3, 200.0, 600.0);
    let cases = [
        Case {
            op: 1,
            lobe: 1,
            e1: [beta.cos(), beta.sin()],
            ..slab(wo)
        },
        Case {
            op: 1,
            lobe: 0,
            e1: [-1.0, 0.0],
            ..slab(wo)
        },
        slab(wo),                     // transmission: light travels along −ω_i = ω_o
        slab([wo[0], wo[1], -wo[2]]), // reflection: light travels along −mirror(ω_o)
    ];
    let out = run(&cases);
    let t_lobe = mat(&out[0], 0);
    let t_slab = mat(&out[2], 4);
    let expect_t = mmul(&mmul(&rot(beta), &t_slab), &rot(-beta));
    let r_lobe = mat(&out[1], 0);
    let r_slab = mat(&out[3], 0);
    let (et, er) = (max_diff(&t_lobe, &expect_t), max_diff(&r_lobe, &r_slab));
    println!("caller frame: transmission |ΔM| = {et:.2e}, reflection |ΔM| = {er:.2e}");
    assert!(et < 2e-6 && er < 2e-6, "{et} {er}");
    // The transmitted o-wave and e-wave are (nearly) eigenpolarizations at normal incidence:
    // linear light along the fast axis leaves linear along it, whatever the caller's x̂.
    let a = [1.0, 0.0, 0.0];
    let cases: Vec<Case> = [0.0, 0.4, 1.1, 2.5]
        .iter()
        .map(|&b: &f64| Case {
            op: 1,
            lobe: 1,
            e1: [b.cos(), b.sin()],
            ..Case::slab([0.0, 0.0, 1.0], a, 1.5, 2e-3, 800.0, 510.0)
        })
        .collect();
    let out = run(&cases);
    for (c, o) in cases.iter().zip(&out) {
        let m = mat(o, 0);
        // e1 at angle b from ŝ = x̂ toward d × ŝ; the fast axis (o-wave, ⟂ x̂: ±ŷ_beam) is at
        // π/2 from ŝ, i.e. at π/2 − b from e1.
        let b = c.e1[1].atan2(c.e1[0]);
        let alpha = std::f64::consts::FRAC_PI_2 - b;
        let s_in = [1.0, (2.0 * alpha).cos(), (2.0 * alpha).sin(), 0.0];
        let s_out = mvec(&m, s_in);
        let s_n: Vec<f64> = s_out.iter().map(|x| x / s_out[0]).collect();
        let e = (0..4).map(|k| (s_n[k] - s_in[k]).abs()).fold(0.0, f64::max);
        assert!(e < 1e-5, "b = {b}: {s_n:?} vs {s_in:?}");
    }
}
