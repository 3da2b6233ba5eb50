//! The partially-coherent single film of the solve stage (glsl/bsdf/thin_film_pc.glsl, docs/PHYSICS.md
//! §6.5 "Partially-coherent single film" [D]) through glsl/tests/thin_film_pc.comp, and end to end.
//!
//! * The f64 references here are the spec's formulas written out literally: the order amplitudes
//!   a₀ = r₀₁, a_m = t₀₁t₁₀r₁₂^m r₁₀^{m−1}e^{2imβ} (transmission t₀₁t₁₂e^{iβ}(r₁₂r₁₀e^{2iβ})^m) and the
//!   double sum X_ab = Σ_{m,m′} a_m conj(a_m′) μ₁^{(m−m′)²}, with as many orders as it takes to
//!   converge to 1e-13; the coherent limit is checked against the independent characteristic-matrix
//!   product (`stack_rt_cos`, checked against the oracle in tests/it/thin_film/mod.rs), and the
//!   incoherent limit against the classical slab R₀₁ + T₀₁T₁₀R₁₂/(1 − R₁₀R₁₂).
//! * Printed oracle values (shared/oracles/expected/thin_film_multilayer.txt §F) are copied below.
//! * Tolerance: the oracle's float32 bound for single films, abs 1e-5 on every Mueller element.
use crate::common;
use glint::bsdf_tables::thin_film::{
    interface, kz_forward, pack_stack, stack_rt_cos, FilmLayer, FilmStack, Pol, C64, NO_SPECTRUM,
};
use glint::gpu::{Buffer, KernelSet};
use glint::layout::{B, SPECTRUM_SAMPLES};
use glint::scene::RenderMode;

type V4 = [f32; 4];
type Case = [V4; 4];
type Out = [V4; 12];
type M4 = [[f64; 4]; 4];

fn re(x: f64) -> C64 {
    C64::real(x)
}
fn r32(x: f64) -> f64 {
    x as f32 as f64
}
fn c32(x: C64) -> C64 {
    C64::new(r32(x.re), r32(x.im))
}
fn cosd(deg: f64) -> f64 {
    deg.to_radians().cos()
}

/// A one-layer stack packed after constant spectra: ambient 1 | n1, d nm | n2.
struct Film {
    n1: C64,
    n2: C64,
    d: f64,
    off: u32,
    /// The substrate is transparent (light may come from behind).
    clear: bool,
}

struct Spectra {
    data: Vec<f32>,
    values: Vec<f32>,
}
impl Spectra {
    fn new(values: &[f32]) -> Spectra {
        let mut data = Vec::new();
        for &v in values {
            data.extend(std::iter::repeat(v).take(SPECTRUM_SAMPLES as usize));
        }
        Spectra {
            data,
            values: values.to_vec(),
        }
    }
    fn id(&self, v: f64) -> u32 {
        let v = v as f32;
        self.values
            .iter()
            .position(|&x| x == v)
            .unwrap_or_else(|| panic!("no spectrum {v}")) as u32
    }
    fn film(&mut self, n1: C64, d: f64, n2: C64) -> Film {
        let k = |s: &Spectra, x: f64| if x == 0.0 { NO_SPECTRUM } else { s.id(x) };
        let stack = FilmStack {
            layers: vec![FilmLayer {
                thickness_nm: d as f32,
                n: self.id(n1.re),
                k: k(self, n1.im),
            }],
            substrate_n: self.id(n2.re),
            substrate_k: k(self, n2.im),
        };
        let off = self.data.len() as u32;
        self.data.extend(pack_stack(&stack));
        Film {
            n1,
            n2,
            d,
            off,
            clear: n2.im == 0.0,
        }
    }
}

fn run(spectra: &[f32], cases: &[Case]) -> Vec<Out> {
    let ctx = common::context();
    let mut ks = KernelSet::new(&ctx).unwrap();
    let spec = Buffer::with_data(&ctx, "film spectra", bytemuck::cast_slice(spectra)).unwrap();
    let n = cases.len();
    let flat = common::kernel::run_kernel(
        &ctx,
        &mut ks,
        "tests_thin_film_pc",
        &[(B::Spectra, &spec)],
        cases,
        n,
        n * 12,
    );
    flat.chunks(12).map(|c| c.try_into().unwrap()).collect()
}

fn pc_case(f: &Film, lambda: f64, cos_i: f64, back: bool, mu1: f64) -> Case {
    [
        [0.0, f32::from_bits(f.off), lambda as f32, cos_i as f32],
        [1.0, if back { 1.0 } else { 0.0 }, mu1 as f32, 1.0],
        [0.0; 4],
        [0.0; 4],
    ]
}
fn mu_case(d: [f64; 3], shift: f64, e1: [f64; 3], lambda_med: f64, wi: [f64; 3]) -> Case {
    let f = |v: f64| v as f32;
    [
        [1.0, 0.0, 0.0, 0.0],
        [f(d[0]), f(d[1]), f(d[2]), f(shift)],
        [f(e1[0]), f(e1[1]), f(e1[2]), f(lambda_med)],
        [f(wi[0]), f(wi[1]), f(wi[2]), 0.0],
    ]
}

fn mat(o: &Out, k: usize) -> M4 {
    let mut m = [[0.0; 4]; 4];
    for (r, row) in m.iter_mut().enumerate() {
        for (col, e) in row.iter_mut().enumerate() {
            *e = o[k + col][r] as f64;
        }
    }
    m
}
fn mat_err(a: &M4, b: &M4) -> f64 {
    (0..16)
        .map(|i| (a[i / 4][i % 4] - b[i / 4][i % 4]).abs())
        .fold(0.0, f64::max)
}
/// M_pc of §6.5 from X_ss, X_pp, X_sp.
fn m_pc(xss: f64, xpp: f64, xsp: C64) -> M4 {
    let (a, b) = (0.5 * (xss + xpp), 0.5 * (xss - xpp));
    [
        [a, b, 0.0, 0.0],
        [b, a, 0.0, 0.0],
        [0.0, 0.0, xsp.re, xsp.im],
        [0.0, 0.0, -xsp.im, xsp.re],
    ]
}

/// The media as the light meets them (incidence n0 real, film n1, exit n2), f32-rounded.
fn media(f: &Film, back: bool) -> (f64, C64, C64) {
    if back {
        (r32(f.n2.re), c32(f.n1), re(1.0))
    } else {
        (1.0, c32(f.n1), c32(f.n2))
    }
}

/// f64 order amplitudes of the spec (reflection or transmission) for `pol`, and for
/// transmission the power factor f = T/|t|² and the radiance factor (η_out/η_in)².
struct Orders {
    a: Vec<C64>,
    power: f64,
    radiance: f64,
}
fn orders(pol: Pol, f: &Film, back: bool, cos0: f64, lambda: f64, reflect: bool) -> Orders {
    let (n0, n1, n2) = media(f, back);
    let (cos0, lambda, d) = (r32(cos0), r32(lambda), r32(f.d));
    let s = n0 * (1.0 - cos0 * cos0).max(0.0).sqrt();
    let (q0, q1, q2) = (re(n0 * cos0), kz_forward(n1, s), kz_forward(n2, s));
    let (r01, t01) = interface(pol, re(n0), n1, q0, q1);
    let (r10, t10) = interface(pol, n1, re(n0), q1, q0);
    let (r12, t12) = interface(pol, n1, n2, q1, q2);
    let e = (C64::new(0.0, 1.0) * q1 * (2.0 * std::f64::consts::PI / lambda * d)).exp();
    let g = r12 * r10 * e * e;
    // Orders until |g|^m < 1e-13 (at most 6000).
    let gm = g.abs();
    let n = if gm < 1e-13 {
        2
    } else {
        ((1e-13f64).ln() / gm.ln()).ceil().clamp(2.0, 6000.0) as usize
    };
    let mut a = Vec::with_capacity(n + 1);
    if reflect {
        a.push(r01);
        let mut am = t01 * t10 * r12 * e * e;
        for _ in 1..=n {
            a.push(am);
            am = am * g;
        }
    } else {
        let mut am = t01 * t12 * e;
        for _ in 0..=n {
            a.push(am);
            am = am * g;
        }
    }
    let power = match pol {
        Pol::S => q2.re.max(0.0) / q0.re,
        Pol::P => (n2 * q2.conj() / n2.conj()).re.max(0.0) / q0.re,
    };
    Orders {
        a,
        power: if q0.re > 0.0 { power } else { 0.0 },
        radiance: (n2.re / n0).powi(2),
    }
}
/// X_ab = Σ_{m,m′} a_m conj(b_m′) μ₁^{(m−m′)²}, the weights cut where they drop below 1e-30.
fn cross(a: &[C64], b: &[C64], mu1: f64) -> C64 {
    let kmax = if mu1 <= 0.0 {
        0
    } else if mu1 >= 1.0 {
        usize::MAX
    } else {
        ((69.0 / -mu1.ln()).sqrt().ceil() as usize).max(1)
    };
    let mut x = re(0.0);
    for (m, &am) in a.iter().enumerate() {
        let lo = m.saturating_sub(kmax);
        let hi = m.saturating_add(kmax).min(b.len() - 1);
        for (k, &bk) in b.iter().enumerate().take(hi + 1).skip(lo) {
            let dm = m.abs_diff(k) as i32;
            let w = if dm == 0 { 1.0 } else { mu1.powi(dm * dm) };
            x = x + am * bk.conj() * w;
        }
    }
    x
}
/// The f64 reference M_pc (reflection) or its transmission form.
fn reference(f: &Film, back: bool, cos0: f64, lambda: f64, mu1: f64, reflect: bool) -> M4 {
    let s = orders(Pol::S, f, back, cos0, lambda, reflect);
    let p = orders(Pol::P, f, back, cos0, lambda, reflect);
    let mu = r32(mu1);
    let (xss, xpp, xsp) = (
        cross(&s.a, &s.a, mu).re,
        cross(&p.a, &p.a, mu).re,
        cross(&s.a, &p.a, mu),
    );
    if reflect {
        return m_pc(xss, xpp, xsp);
    }
    let m = m_pc(s.power * xss, p.power * xpp, xsp * (s.power * p.power).sqrt());
    m.map(|row| row.map(|x| x * s.radiance))
}
/// The coherent limit from the characteristic-matrix product (independent of the order sums).
fn tmm(f: &Film, back: bool, cos0: f64, lambda: f64, reflect: bool) -> M4 {
    let (n0, n1, n2) = media(f, back);
    let n = [re(n0), n1, n2];
    let d = [0.0, r32(f.d), 0.0];
    let (s, p) = (
        stack_rt_cos(Pol::S, &n, &d, r32(cos0), r32(lambda)),
        stack_rt_cos(Pol::P, &n, &d, r32(cos0), r32(lambda)),
    );
    if reflect {
        return m_pc(s.big_r, p.big_r, s.r * p.r.conj());
    }
    let sc = |x: &glint::bsdf_tables::thin_film::StackRt| {
        if x.t.norm2() > 0.0 {
            x.t * (x.big_t / x.t.norm2()).sqrt()
        } else {
            re(0.0)
        }
    };
    let (ts, tp) = (sc(&s), sc(&p));
    let k = (n2.re / n0).powi(2);
    m_pc(s.big_t, p.big_t, ts * tp.conj()).map(|row| row.map(|x| x * k))
}
/// The classical incoherent slab (μ₁ = 0), from the interface powers: R₀₁ + T₀₁T₁₀R₁₂A/(1 − R₁₀R₁₂A)
/// with the round-trip attenuation A = |e^{2iβ}|² (s and p).
fn slab(pol: Pol, f: &Film, back: bool, cos0: f64, lambda: f64) -> f64 {
    let (n0, n1, n2) = media(f, back);
    let (cos0, lambda) = (r32(cos0), r32(lambda));
    let s = n0 * (1.0 - cos0 * cos0).max(0.0).sqrt();
    let (q0, q1, q2) = (re(n0 * cos0), kz_forward(n1, s), kz_forward(n2, s));
    let (r01, t01) = interface(pol, re(n0), n1, q0, q1);
    let (r10, t10) = interface(pol, n1, re(n0), q1, q0);
    let (r12, _) = interface(pol, n1, n2, q1, q2);
    let att = (C64::new(0.0, 2.0) * q1 * (2.0 * std::f64::consts::PI / lambda * r32(f.d)))
        .exp()
        .norm2();
    let (tt, rr) = ((t01 * t10).norm2(), r10.norm2() * r12.norm2() * att);
    r01.norm2() + tt * r12.norm2() * att / (1.0 - rr)
}

struct Stat {
    name: &'static str,
    max: f64,
    tol: f64,
}
impl Stat {
    fn new(name: &'static str, tol: f64) -> Stat {
        Stat { name, max: 0.0, tol }
    }
    fn add(&mut self, what: &str, err: f64) {
        assert!(
            err.is_finite() && err <= self.tol,
            "{}: {what}: error {err:.3e} > {:.0e}",
            self.name,
            self.tol
        );
        self.max = self.max.max(err);
    }
    fn report(&self) {
        println!("{:<64} max err {:.2e} (bound {:.0e})", self.name, self.max, self.tol);
    }
}

const GOLD: C64 = C64::new(0.2917, 2.3914);

fn spectra() -> Spectra {
    Spectra::new(&[1.0, 1.33, 1.38, 1.52, 2.0, 0.05, 0.2917, 2.3914, 1.3, 1.5])
}

/// μ₁ = 1 is Airy (the characteristic-matrix product), μ₁ = 0 the incoherent slab, and every μ₁
/// in between the spec's order double sum, for reflection and transmission, from the front and
/// (transparent substrates) from behind, at 0–89.9°; oracle §F's printed R(μ₁).
#[test]
fn pc_film_matches_airy_the_slab_and_the_order_sum() {
    let mut sp = spectra();
    let films = [
        sp.film(re(1.33), 300.0, re(1.0)),               // soap film (oracle §A, §F)
        sp.film(re(1.33), 4000.0, re(1.0)),              // thick soap film
        sp.film(re(1.38), 550.0 / 4.0 / 1.38, re(1.52)), // MgF₂ AR coat (§B)
        sp.film(C64::new(2.0, 0.05), 120.0, GOLD),       // absorbing oxide on gold (§C)
        sp.film(re(2.0), 2000.0, re(1.52)),              // thick high-index film on glass
        sp.film(re(1.3), 700.0, re(1.5)),                // from behind: TIR at film | air past 41.8°, FTIR past 60.1°
    ];
    let angles = [0.0, 30.0, 45.0, 60.0, 75.0, 85.0, 89.0, 89.9];
    let mus = [1.0, 0.999, 0.9, 0.5, 0.1, 0.0];
    let mut cases = Vec::new();
    let mut keys = Vec::new();
    for (fi, f) in films.iter().enumerate() {
        for back in [false, true] {
            if back && !f.clear {
                continue;
            }
            for &th in &angles {
                for lam in [450.0, 600.0] {
                    for &mu in &mus {
                        keys.push((fi, back, th, lam, mu));
                        cases.push(pc_case(f, lam, cosd(th), back, mu));
                    }
                }
            }
        }
    }
    // Oracle §F: soap film, 550 nm, 45°.
    let f_mus = [1.0, 0.9, 0.5, 0.1, 0.0];
    let f0 = cases.len();
    for &mu in &f_mus {
        cases.push(pc_case(&films[0], 550.0, cosd(45.0), false, mu));
    }
    let out = run(&sp.data, &cases);

    let mut e_airy = Stat::new("μ₁ = 1: M_R, M_T vs f64 characteristic-matrix product", 1e-5);
    let mut e_slab = Stat::new("μ₁ = 0: R_s, R_p vs the incoherent slab", 1e-5);
    let mut e_sum = Stat::new("0 < μ₁ < 1: M_R, M_T vs f64 order double sum", 1e-5);
    for (k, &(fi, back, th, lam, mu)) in keys.iter().enumerate() {
        let f = &films[fi];
        let what = format!("film {fi} back {back} θ {th} λ {lam} μ₁ {mu}");
        let (mr, mt) = (mat(&out[k], 4), mat(&out[k], 8));
        assert!(out[k].iter().flatten().all(|x| x.is_finite()), "{what}: not finite");
        let c = cosd(th);
        if mu == 1.0 {
            e_airy.add(&format!("{what} R"), mat_err(&mr, &tmm(f, back, c, lam, true)));
            if f.clear {
                e_airy.add(&format!("{what} T"), mat_err(&mt, &tmm(f, back, c, lam, false)));
            }
        } else {
            e_sum.add(
                &format!("{what} R"),
                mat_err(&mr, &reference(f, back, c, lam, mu, true)),
            );
            if f.clear {
                e_sum.add(
                    &format!("{what} T"),
                    mat_err(&mt, &reference(f, back, c, lam, mu, false)),
                );
            }
        }
        if mu == 0.0 {
            e_slab.add(
                &format!("{what} R_s"),
                (mr[0][0] + mr[0][1] - slab(Pol::S, f, back, c, lam)).abs(),
            );
            e_slab.add(
                &format!("{what} R_p"),
                (mr[0][0] - mr[0][1] - slab(Pol::P, f, back, c, lam)).abs(),
            );
        }
    }
    // Printed: s: R(μ₁=1,.9,.5,.1,0) = 0.091779 0.091340 0.093472 0.098166 0.099414,
    //          p: 0.004751 0.004818 0.005098 0.005385 0.005457 (6 decimals: + 5e-7).
    const F_S: [f64; 5] = [0.091779, 0.091340, 0.093472, 0.098166, 0.099414];
    const F_P: [f64; 5] = [0.004751, 0.004818, 0.005098, 0.005385, 0.005457];
    let mut e_f = Stat::new("oracle §F printed R_s, R_p(μ₁)", 1e-5 + 5e-7);
    for k in 0..5 {
        let m = mat(&out[f0 + k], 4);
        e_f.add(&format!("μ₁ {} R_s", f_mus[k]), (m[0][0] + m[0][1] - F_S[k]).abs());
        e_f.add(&format!("μ₁ {} R_p", f_mus[k]), (m[0][0] - m[0][1] - F_P[k]).abs());
    }
    e_airy.report();
    e_slab.report();
    e_sum.report();
    e_f.report();
    common::assert_no_validation_errors();
}

/// Energy: R + T = 1 for lossless films at every μ₁ (R = an average of the coherent R over a phase
/// jitter), R ≤ 1 over gold, finite at grazing incidence (cos θ = 0 and 1e-4) and with TIR inside
/// the film; zero thickness is the bare substrate at μ₁ = 1, which is what the solve uses there
/// (Δ = 0).
#[test]
fn pc_film_is_energy_bounded_and_finite() {
    let mut sp = spectra();
    let films = [
        sp.film(re(1.33), 300.0, re(1.0)),
        sp.film(re(1.33), 4000.0, re(1.0)),
        sp.film(re(1.38), 99.6, re(1.52)),
        sp.film(re(2.0), 2000.0, re(1.52)),
        sp.film(re(1.3), 700.0, re(1.5)),
        sp.film(C64::new(2.0, 0.05), 120.0, GOLD),
    ];
    let zero = sp.film(re(1.38), 0.0, re(1.52));
    let cosines = [1.0, 0.7, 0.3, 0.05, 1e-2, 1e-3, 1e-4, 0.0];
    let mus = [1.0, 0.999, 0.97, 0.7, 0.3, 0.01, 0.0];
    let mut cases = Vec::new();
    let mut keys = Vec::new();
    for (fi, f) in films.iter().enumerate() {
        for back in [false, true] {
            if back && !f.clear {
                continue;
            }
            for &c in &cosines {
                for lam in [400.0, 550.0, 700.0] {
                    for &mu in &mus {
                        keys.push((fi, back, c, lam, mu));
                        cases.push(pc_case(f, lam, c, back, mu));
                    }
                }
            }
        }
    }
    let z0 = cases.len();
    for &c in &cosines {
        cases.push(pc_case(&zero, 550.0, c, false, 1.0));
    }
    let out = run(&sp.data, &cases);
    let mut e_energy = Stat::new("lossless: R + T − 1 (unpolarized, s, p)", 1e-5);
    let mut worst_r: f64 = 0.0;
    for (k, &(fi, back, c, lam, mu)) in keys.iter().enumerate() {
        let what = format!("film {fi} back {back} cos {c} λ {lam} μ₁ {mu}");
        assert!(out[k].iter().flatten().all(|x| x.is_finite()), "{what}: not finite");
        // An evanescent layer (frustrated TIR from behind) has Δ = 0, so the solve only uses
        // μ₁ = 1 there: the order picture (μ₁ < 1) has no meaning without a propagating layer.
        if out[k][0][0] == 0.0 && c < 1.0 && mu < 1.0 {
            continue;
        }
        let (mr, mt) = (mat(&out[k], 4), mat(&out[k], 8));
        let f = &films[fi];
        // Transmission is in radiance form: back to power by (η_in/η_out)².
        let (n0, _, n2) = media(f, back);
        let k_rad = (n0 / n2.re).powi(2);
        let (rs, rp) = (mr[0][0] + mr[0][1], mr[0][0] - mr[0][1]);
        worst_r = worst_r.max(rs.max(rp));
        assert!(
            rs <= 1.0 + 1e-5 && rp <= 1.0 + 1e-5 && rs >= 0.0 && rp >= 0.0,
            "{what}: R {rs} {rp}"
        );
        // |M₂₂|, |M₂₃| ≤ √(X_ss X_pp): a physical (non-amplifying) Mueller matrix.
        let xsp = (mr[2][2].powi(2) + mr[2][3].powi(2)).sqrt();
        assert!(xsp <= (rs * rp).sqrt() + 1e-6, "{what}: |X_sp| {xsp}");
        if f.clear && c > 0.0 {
            let (ts, tp) = (k_rad * (mt[0][0] + mt[0][1]), k_rad * (mt[0][0] - mt[0][1]));
            e_energy.add(&format!("{what} s"), (rs + ts - 1.0).abs());
            e_energy.add(&format!("{what} p"), (rp + tp - 1.0).abs());
        }
    }
    let mut e_zero = Stat::new("zero thickness: Δ = 0 and M_R, M_T = the bare substrate", 1e-6);
    let bare = Film {
        n1: re(1.52),
        n2: re(1.52),
        d: 0.0,
        off: 0,
        clear: true,
    };
    for (k, &c) in cosines.iter().enumerate() {
        let o = &out[z0 + k];
        e_zero.add(&format!("cos {c} Δ"), o[0][0].abs() as f64);
        e_zero.add(
            &format!("cos {c} R"),
            mat_err(&mat(o, 4), &tmm(&bare, false, c, 550.0, true)),
        );
        if c > 0.0 {
            e_zero.add(
                &format!("cos {c} T"),
                mat_err(&mat(o, 8), &tmm(&bare, false, c, 550.0, false)),
            );
        }
    }
    println!("largest R_s, R_p: {worst_r:.6}");
    e_energy.report();
    e_zero.report();
    common::assert_no_validation_errors();
}

/// μ₁ = exp(−½ uᵀΘ⁻¹u) from the bundle's D_eff in its incident frame (any s-axis ⟂ ω_i): the
/// oracle's printed μ₁ for three bundles (§F), anisotropic D in rotated frames against the f64
/// form, and the degenerate cases: D = 0, D only along ŝ (Θ singular: the p-shift is fully
/// coherent), a huge D (incoherent), Δ = 0 and normal incidence (exactly 1).
#[test]
fn pc_film_mu1_from_the_bundle_diffusivity() {
    let th = 45f64.to_radians();
    let wi = [-th.sin(), 0.0, th.cos()]; // light arrives along −ω_i = (sin θ, 0, −cos θ)
    let e_s = [0.0, 1.0, 0.0]; // ŝ ⟂ the plane of incidence
    let mut cases = Vec::new();
    // Oracle §F: soap film 300 nm at 45°, λ 550 nm, shift Δcosθ₀ = 0.2663 µm; paper-literal
    // Θ⁻¹ = Ω/λ², i.e. D_eff = Ω. The shift comes from the GPU (case 0 of the first film).
    let mut sp = spectra();
    let soap = sp.film(re(1.33), 300.0, re(1.0));
    let shift_case = pc_case(&soap, 550.0, th.cos(), false, 1.0);
    let shift = run(&sp.data, &[shift_case])[0][0][0] as f64;
    let printed = [(6.8e-5, 0.999992), (1e-3, 0.999883), (2.5e-2, 0.997073)];
    for &(om, _) in &printed {
        cases.push(mu_case([om, 0.0, om], shift, e_s, 0.55, wi));
    }
    // Anisotropic D in a frame rotated by ψ about d = −ω_i: the same bundle, so the same μ₁.
    let d_sp = [0.3, 0.12, 0.1]; // (ss, sp, pp) in the (ŝ, d × ŝ) frame
    let dvec = [th.sin(), 0.0, -th.cos()];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let p_ax = cross(dvec, e_s);
    let psis = [0.0, 0.4, 1.3, 2.9, -2.2];
    for &psi in &psis {
        let (c, s) = (f64::cos(psi), f64::sin(psi));
        let e1 = [0, 1, 2].map(|i| c * e_s[i] + s * p_ax[i]);
        // D′ = R D Rᵀ, R = [[c, s], [−s, c]] (plt/coherence.glsl coherence_to_frame).
        let (a, b, e) = (d_sp[0], d_sp[1], d_sp[2]);
        let dr = [
            c * c * a + 2.0 * c * s * b + s * s * e,
            -c * s * a + (c * c - s * s) * b + c * s * e,
            s * s * a - 2.0 * c * s * b + c * c * e,
        ];
        cases.push(mu_case(dr, 2.0, e1, 0.5, wi));
    }
    let deg = cases.len();
    cases.push(mu_case([0.0, 0.0, 0.0], 2.0, e_s, 0.5, wi)); // coherent bundle
    cases.push(mu_case([5.0, 0.0, 0.0], 2.0, e_s, 0.5, wi)); // D only along ŝ
    cases.push(mu_case([0.0, 0.0, 1e-30], 2.0, e_s, 0.5, wi)); // nearly coherent
    cases.push(mu_case([6.283, 0.0, 6.283], 2.0, e_s, 0.5, wi)); // the clamp's largest D
    cases.push(mu_case([1e30, 0.0, 1e30], 2.0, e_s, 0.5, wi)); // Θ → 0
    cases.push(mu_case([0.3, 0.0, 0.3], 0.0, e_s, 0.5, wi)); // Δ = 0
    cases.push(mu_case([0.3, 0.0, 0.3], 2.0, [1.0, 0.0, 0.0], 0.5, [0.0, 0.0, 1.0])); // normal incidence
    let out = run(&sp.data, &cases);
    let mu = |k: usize| out[k][0][0] as f64;
    let mut e_p = Stat::new("μ₁ vs oracle §F printed (shift from the GPU)", 2e-6);
    for (k, &(_, want)) in printed.iter().enumerate() {
        e_p.add(&format!("Ω {}", printed[k].0), (mu(k) - want).abs());
    }
    let mut e_rot = Stat::new("μ₁ of an anisotropic bundle in rotated frames vs f64", 1e-6);
    // u = Δ (0, −cos θ) in (ŝ, d × ŝ): the surface shift along +x projects on the p-axis.
    let up = 2.0 * th.cos();
    let want = (-0.5 * up * up * d_sp[2] / 0.25).exp();
    for k in 0..psis.len() {
        e_rot.add(&format!("ψ {}", psis[k]), (mu(printed.len() + k) - want).abs());
    }
    println!("anisotropic μ₁ = {want:.6}");
    assert_eq!(mu(deg), 1.0, "D = 0");
    assert_eq!(mu(deg + 1), 1.0, "D along ŝ only");
    assert!(mu(deg + 2) == 1.0 || (1.0 - mu(deg + 2)) < 1e-7, "D = 1e-30");
    assert!(mu(deg + 3) < 1e-10 && mu(deg + 3) >= 0.0, "largest D: {}", mu(deg + 3));
    assert_eq!(mu(deg + 4), 0.0, "D = 1e30");
    assert_eq!(mu(deg + 5), 1.0, "Δ = 0");
    assert_eq!(mu(deg + 6), 1.0, "normal incidence");
    e_p.report();
    e_rot.report();
    common::assert_no_validation_errors();
}

/// End to end: a thick free-standing film (n = 1.33, ≈ 4 µm, at a fringe maximum of 550 nm at
/// 45°) reflects a narrow-band area light (triangle 546–554 nm) 0.5 m away into the camera. The
/// sourced bundle has D_eff = Ω_max = 0.025 (source area 10⁴ mm², C_src = π: the clamp of §5.3), so
/// the film sees μ₁(λ) = exp(−½(Δ cos θ₀)² Ω_max/λ²) ≈ 0.59 at 550 nm (Δ cos θ₀ = 3.58 µm). The
/// image must be: sample-solve the partially-coherent film, strictly between coherent mode (the
/// Airy fringe maximum) and ray-optics (the incoherent slab); pc-sampling the film under its
/// global bound (D = C_src Ω_g = 0.0785, μ₁ ≈ 0.19). Predictions: ∫ L(λ) M₀₀(λ) ȳ(λ) dλ with the
/// f64 order sums above.
#[test]
fn thick_film_under_an_area_light_renders_between_airy_and_incoherent() {
    let (n1, th) = (1.33f64, 45f64.to_radians());
    let nc1 = (n1 * n1 - th.sin().powi(2)).sqrt(); // η₁ cos θ₁
                                                   // 2β = 33π at 550 nm: |r| at a maximum (r₀₁ and r₁₂ of opposite signs).
    let d = 33.0 * 550.0 / (4.0 * nc1);
    let text = format!(
        r#"
        [camera]
        position = [0.0, 0.0, 0.0]
        look_at = [0.70710678, 0.0, -0.70710678]
        fov = 0.1
        resolution = [16, 16]
        [coherence]
        c_src = 3.14159265
        max_solid_angle = 0.025
        pc_solid_angle = 0.025
        source_area = 10000.0
        [[material]]
        name = "film"
        type = "thin_film"
        layers = [{{ thickness = {d}, ior = {n1} }}]
        [[material]]
        name = "lamp"
        type = "lambertian"
        albedo = 0.0
        emission = {{ spectrum = {{ nm = [546.0, 550.0, 554.0], values = [0.0, 1.0, 0.0] }}, scale = 1.0, two_sided = true }}
        [[shape]]
        type = "quad"
        size = [1.0, 1.0]
        material = "film"
        transform = {{ translate = [10.0, 0.0, -10.0] }}
        [[shape]]
        type = "quad"
        size = [0.6, 0.6]
        material = "lamp"
        transform = {{ rotate = [0.0, 45.0, 0.0], translate = [10.35355339, 0.0, -9.64644661] }}
        "#
    );
    let mut sp = spectra();
    let film = sp.film(re(n1), d, re(1.0));
    let shift = 2e-3 * d * th.sin() / nc1 * th.cos(); // Δ cos θ₀, µm
    let cmf = glint::render::gpu_scene::cmf_table();
    let ybar = |l: f64| {
        let x = l - 380.0;
        let i = x.floor() as usize;
        let t = x - i as f64;
        (1.0 - t) * cmf[i][1] as f64 + t * cmf[i + 1][1] as f64
    };
    // Y = ∫ L M₀₀ ȳ dλ for a lobe m00(λ), 0.01 nm steps over the line.
    let predict = |m00: &dyn Fn(f64) -> f64| {
        let h = 0.01;
        (0..800)
            .map(|k| {
                let l = 546.0 + (k as f64 + 0.5) * h;
                let tri = 1.0 - (l - 550.0).abs() / 4.0;
                tri * m00(l) * ybar(l) * h
            })
            .sum::<f64>()
    };
    let c0 = th.cos();
    let mu_of = |dd: f64| move |l: f64| (-0.5 * shift * shift * dd / (l * 1e-3).powi(2)).exp();
    let (mu_ss, mu_pcs) = (mu_of(0.025), mu_of(std::f64::consts::PI * 0.025));
    let y_airy = predict(&|l| tmm(&film, false, c0, l, true)[0][0]);
    let y_slab = predict(&|l| 0.5 * (slab(Pol::S, &film, false, c0, l) + slab(Pol::P, &film, false, c0, l)));
    let y_pc = predict(&|l| reference(&film, false, c0, l, mu_ss(l), true)[0][0]);
    let y_pcs = predict(&|l| reference(&film, false, c0, l, mu_pcs(l), true)[0][0]);
    println!(
        "μ₁(550) = {:.4} (sample-solve), {:.4} (pc-sampling); predicted Y: Airy {y_airy:.5}, \
         sample-solve {y_pc:.5}, pc-sampling {y_pcs:.5}, incoherent {y_slab:.5}",
        mu_ss(550.0),
        mu_pcs(550.0)
    );
    assert!(y_slab < y_pcs && y_pcs < y_pc && y_pc < y_airy);
    let mut got = Vec::new();
    for (mode, spp, want) in [
        (RenderMode::SampleSolve, 128, y_pc),
        (RenderMode::Coherent, 512, y_airy),
        (RenderMode::RayOptics, 128, y_slab),
        (RenderMode::PcSampling, 256, y_pcs),
    ] {
        let t = std::time::Instant::now();
        let r = common::render_text(&text, mode, spp, 2, 7);
        let (m, sem) = common::region_stats(&r, 1, 1)[0];
        println!(
            "{mode:?}: Y = {m:.5} ± {sem:.5}, predicted {want:.5} ({:+.2} %), {:.1} s",
            100.0 * (m / want - 1.0),
            t.elapsed().as_secs_f64()
        );
        assert!(
            (m - want).abs() < 4.5 * sem + 0.015 * want,
            "{mode:?}: Y = {m:.5} ± {sem:.5}, predicted {want:.5}"
        );
        got.push((m, sem));
    }
    // Sample-solve strictly between the two limits (the exact predictions), each by more than
    // 4.5 of its standard errors, and between the coherent and ray-optics renders.
    let (ss, coh, ray) = (got[0], got[1], got[2]);
    assert!(
        ss.0 + 4.5 * ss.1 < y_airy,
        "sample-solve {ss:?} not below Airy {y_airy}"
    );
    assert!(
        ss.0 - 4.5 * ss.1 > y_slab,
        "sample-solve {ss:?} not above the incoherent slab {y_slab}"
    );
    assert!(
        ray.0 < ss.0 && ss.0 < coh.0,
        "renders not ordered: {ray:?} {ss:?} {coh:?}"
    );
    common::assert_no_validation_errors();
}
