//! Diffraction-grating building blocks (glsl/bsdf/grating.glsl through glsl/tests/grating.comp)
//! against the grating oracle (docs/PHYSICS.md §6.6; `shared/oracles/grating.py`, expected output
//! `shared/oracles/expected/grating.txt`, sections 1–7, copied below where used) and against an
//! independent f64 model written here: efficiencies from a midpoint quadrature of the phase
//! screen e^{iφ(u)}, Bessel functions from the trapezoid rule of their integral, and brute-force
//! sums over orders with the direct propagation test.
//!
//! Also: chi-square of the backward order sampler against its pmf, the light-side white
//! furnace (Σ propagating ê = 1), zero depth = base (only m = 0, ê₀ = 1), evanescent-only and
//! grazing configurations (finite, energy-bounded).
mod crossed;
mod pc;
mod render;
mod transmission;
mod transmission_render;
use crate::common;
use common::chi_square;
use glint::gpu::KernelSet;

use std::f64::consts::PI;

type V4 = [f32; 4];
type Case = [V4; 8];
type Out = [V4; 8];

const SINUS: u32 = 0;
const RECT: u32 = 1;
const TRIANGLE: u32 = 2;
const SAW_RISE: u32 = 3;
const SAW_FALL: u32 = 4;

// grating.txt §1 (verbatim).
const S1: &str = r#"
 Lobe directions, 1D grating, period 1.6 um, grating vector g = +x ==
-- wi: theta=0 deg, phi=0 deg, wi=[0. 0. 1.]
  lam=450nm m=-3:(-0.84375,-0.00000,0.53674) m=-2:(-0.56250,-0.00000,0.82680) m=-1:(-0.28125,-0.00000,0.95963) m=+0:(+0.00000,+0.00000,1.00000) m=+1:(+0.28125,+0.00000,0.95963) m=+2:(+0.56250,+0.00000,0.82680) m=+3:(+0.84375,+0.00000,0.53674)
  lam=550nm m=-3: evanescent m=-2:(-0.68750,-0.00000,0.72618) m=-1:(-0.34375,-0.00000,0.93906) m=+0:(+0.00000,+0.00000,1.00000) m=+1:(+0.34375,+0.00000,0.93906) m=+2:(+0.68750,+0.00000,0.72618) m=+3: evanescent
  lam=650nm m=-3: evanescent m=-2:(-0.81250,-0.00000,0.58296) m=-1:(-0.40625,-0.00000,0.91376) m=+0:(+0.00000,+0.00000,1.00000) m=+1:(+0.40625,+0.00000,0.91376) m=+2:(+0.81250,+0.00000,0.58296) m=+3: evanescent
-- wi: theta=30 deg, phi=0 deg, wi=[0.5      0.       0.866025]
  lam=450nm m=-3: evanescent m=-2: evanescent m=-1:(-0.78125,-0.00000,0.62422) m=+0:(-0.50000,+0.00000,0.86603) m=+1:(-0.21875,+0.00000,0.97578) m=+2:(+0.06250,+0.00000,0.99804) m=+3:(+0.34375,+0.00000,0.93906)
  lam=550nm m=-3: evanescent m=-2: evanescent m=-1:(-0.84375,-0.00000,0.53674) m=+0:(-0.50000,+0.00000,0.86603) m=+1:(-0.15625,+0.00000,0.98772) m=+2:(+0.18750,+0.00000,0.98226) m=+3:(+0.53125,+0.00000,0.84722)
  lam=650nm m=-3: evanescent m=-2: evanescent m=-1:(-0.90625,-0.00000,0.42274) m=+0:(-0.50000,+0.00000,0.86603) m=+1:(-0.09375,+0.00000,0.99560) m=+2:(+0.31250,+0.00000,0.94992) m=+3:(+0.71875,+0.00000,0.69527)
-- wi: theta=30 deg, phi=45 deg, wi=[0.353553 0.353553 0.866025]
  lam=450nm m=-3: evanescent m=-2:(-0.91605,-0.35355,0.18933) m=-1:(-0.63480,-0.35355,0.68704) m=+0:(-0.35355,-0.35355,0.86603) m=+1:(-0.07230,-0.35355,0.93262) m=+2:(+0.20895,-0.35355,0.91178) m=+3:(+0.49020,-0.35355,0.79669)
  lam=550nm m=-3: evanescent m=-2: evanescent m=-1:(-0.69730,-0.35355,0.62351) m=+0:(-0.35355,-0.35355,0.86603) m=+1:(-0.00980,-0.35355,0.93536) m=+2:(+0.33395,-0.35355,0.87377) m=+3:(+0.67770,-0.35355,0.64477)
  lam=650nm m=-3: evanescent m=-2: evanescent m=-1:(-0.75980,-0.35355,0.54562) m=+0:(-0.35355,-0.35355,0.86603) m=+1:(+0.05270,-0.35355,0.93393) m=+2:(+0.45895,-0.35355,0.81509) m=+3:(+0.86520,-0.35355,0.35558)
-- wi: theta=60 deg, phi=90 deg, wi=[0.       0.866025 0.5     ]
  lam=450nm m=-3: evanescent m=-2: evanescent m=-1:(-0.28125,-0.86603,0.41340) m=+0:(-0.00000,-0.86603,0.50000) m=+1:(+0.28125,-0.86603,0.41340) m=+2: evanescent m=+3: evanescent
  lam=550nm m=-3: evanescent m=-2: evanescent m=-1:(-0.34375,-0.86603,0.36309) m=+0:(-0.00000,-0.86603,0.50000) m=+1:(+0.34375,-0.86603,0.36309) m=+2: evanescent m=+3: evanescent
  lam=650nm m=-3: evanescent m=-2: evanescent m=-1:(-0.40625,-0.86603,0.29148) m=+0:(-0.00000,-0.86603,0.50000) m=+1:(+0.40625,-0.86603,0.29148) m=+2: evanescent m=+3: evanescent

"#;
// grating.txt §3 (verbatim).
const S3: &str = r#"
 Scalar efficiencies vs FFT of the phase screen ==
   profile   Phi      m=-3      m=-2      m=-1       m=0       m=1       m=2       m=3 sum(|m|<=40)
     sinus 0.500  0.000007  0.000937  0.058694  0.880726  0.058694  0.000937  0.000007   1.00000000
     sinus 1.500  0.003717  0.053865  0.311293  0.261968  0.311293  0.053865  0.003717   1.00000000
     sinus 3.142  0.111194  0.235646  0.081006  0.092563  0.081006  0.235646  0.111194   1.00000000
     sinus 2.405  0.039614  0.186436  0.269475  0.000000  0.269475  0.186436  0.039614   1.00000000
    rect50 0.500  0.002756  0.000000  0.024807  0.938791  0.024807  0.000000  0.002756   0.99937996
    rect50 1.500  0.020923  0.000000  0.188308  0.535369  0.188308  0.000000  0.020923   0.99529328
    rect50 3.142  0.045032  0.000000  0.405285  0.000000  0.405285  0.000000  0.045032   0.98986999
    rect50 2.405  0.039195  0.000000  0.352752  0.129619  0.352752  0.000000  0.039195   0.99118303
  triangle 0.500  0.000120  0.000040  0.010145  0.979340  0.010145  0.000040  0.000120   0.99999995
  triangle 1.500  0.000643  0.003017  0.082991  0.826011  0.082991  0.003017  0.000643   0.99999954
  triangle 3.142  0.000000  0.045032  0.250000  0.405285  0.250000  0.045032  0.000000   0.99999804
  triangle 2.405  0.000435  0.017737  0.179660  0.601921  0.179660  0.017737  0.000435   0.99999884
  sawtooth 0.500  0.000654  0.001434  0.005321  0.979340  0.007320  0.001682  0.000727   0.99969376
  sawtooth 1.500  0.004488  0.009393  0.030680  0.826011  0.081233  0.015176  0.006174   0.99767525
  sawtooth 3.142  0.008271  0.016211  0.045032  0.405285  0.405285  0.045032  0.016211   0.99499598
  sawtooth 2.405  0.007707  0.015533  0.046122  0.601921  0.231479  0.033718  0.012874   0.99564487
"#;

/// One grating axis (µm; profile as in grating.glsl).
#[derive(Clone, Copy, Debug)]
struct Axis {
    g: [f64; 2],
    period: f64,
    height: f64,
    profile: u32,
    duty: f64,
}

#[derive(Clone, Copy, Debug)]
struct Grating {
    a1: Axis,
    a2: Option<Axis>,
}

fn axis(g_angle_deg: f64, period: f64, height: f64, profile: u32, duty: f64) -> Axis {
    let t = g_angle_deg.to_radians();
    Axis {
        g: [t.cos(), t.sin()],
        period,
        height,
        profile,
        duty,
    }
}
fn grating1(a: Axis) -> Grating {
    Grating { a1: a, a2: None }
}

/// Inputs of one kernel case (see glsl/tests/grating.comp).
#[derive(Clone, Copy)]
struct In {
    op: u32,
    lam: f64,
    eta_i: f64,
    eta_t: f64,
    transmit: bool,
    mn: (i32, i32),
    u: f32,
    w: [f64; 3],
    p0: f64,
    gr: Grating,
    fresnel: [f64; 2],
    omega: f64,
    cos: f64,
    x7: [f64; 3],
}

fn base(op: u32, gr: Grating, lam: f64, w: [f64; 3]) -> In {
    In {
        op,
        lam,
        eta_i: 1.0,
        eta_t: 1.5,
        transmit: false,
        mn: (0, 0),
        u: 0.5,
        w,
        p0: -1.0,
        gr,
        fresnel: [1.5, 0.0],
        omega: 0.0,
        cos: 1.0,
        x7: [0.0; 3],
    }
}

fn pack(c: &In) -> Case {
    let f = |x: f64| x as f32;
    let a2 = c.gr.a2.unwrap_or(Axis {
        g: [0.0, 1.0],
        period: 0.0,
        height: 0.0,
        profile: 0,
        duty: 0.5,
    });
    let a1 = c.gr.a1;
    [
        [c.op as f32, f(c.lam), f(c.eta_i), f(c.eta_t)],
        [if c.transmit { 1.0 } else { 0.0 }, c.mn.0 as f32, c.mn.1 as f32, c.u],
        [f(c.w[0]), f(c.w[1]), f(c.w[2]), f(c.p0)],
        [f(a1.g[0]), f(a1.g[1]), f(a1.period), f(a1.height)],
        [a1.profile as f32, f(a1.duty), a2.profile as f32, f(a2.duty)],
        [f(a2.g[0]), f(a2.g[1]), f(a2.period), f(a2.height)],
        [f(c.fresnel[0]), f(c.fresnel[1]), f(c.omega), f(c.cos)],
        [f(c.x7[0]), f(c.x7[1]), f(c.x7[2]), 0.0],
    ]
}

/// Runs the cases through `tests_grating` (8 input and 8 output vec4s per case).
fn run(cases: &[In]) -> Vec<Out> {
    let ctx = common::context();
    let mut ks = KernelSet::new(&ctx).unwrap();
    let packed: Vec<Case> = cases.iter().map(pack).collect();
    let n = packed.len();
    let op = common::kernel::common_operation(cases.iter().map(|c| c.op));
    let flat = common::kernel::run_kernel_operation(&ctx, &mut ks, "tests_grating", op, &[], &packed, n, n * 8);
    drop(ks);
    common::assert_no_validation_errors();
    flat.chunks(8).map(|c| c.try_into().unwrap()).collect()
}

fn dir(theta_deg: f64, phi_deg: f64) -> [f64; 3] {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]
}

/// Max-error tracker: records |got − want| and fails above tol.
struct Err {
    name: &'static str,
    max: f64,
}
impl Err {
    fn new(name: &'static str) -> Err {
        Err { name, max: 0.0 }
    }
    fn check(&mut self, what: &str, got: f64, want: f64, tol: f64) {
        let d = (got - want).abs();
        assert!(
            got.is_finite() && d <= tol,
            "{}: {what}: got {got:.8}, want {want:.8} (|diff| {d:.2e} > {tol:.1e})",
            self.name
        );
        self.max = self.max.max(d);
    }
    fn report(&self) {
        println!("{}: max |error| = {:.2e}", self.name, self.max);
    }
}

// ---------------------------------------------------------------------------------------------
// Independent f64 model.

/// Normalised phase profile p(u).
fn profile(p: u32, duty: f64, u: f64) -> f64 {
    match p {
        SINUS => (2.0 * PI * u).sin(),
        RECT => {
            if u < duty {
                1.0
            } else {
                0.0
            }
        }
        TRIANGLE => 1.0 - (2.0 * u - 1.0).abs(),
        SAW_RISE => u,
        _ => 1.0 - u,
    }
}

/// e_m = |∫₀¹ e^{i a p(u)} e^{−2πimu} du|² for m in −mmax..=mmax, midpoint rule with N = 4000
/// cells (every profile kink / jump, incl. duty 0.3, on a cell boundary).
fn screen_eff(p: u32, duty: f64, a: f64, mmax: i32) -> Vec<f64> {
    const N: usize = 4000;
    let screen: Vec<(f64, f64)> = (0..N)
        .map(|j| {
            let u = (j as f64 + 0.5) / N as f64;
            let ph = a * profile(p, duty, u);
            (ph.cos(), ph.sin())
        })
        .collect();
    (-mmax..=mmax)
        .map(|m| {
            let (mut re, mut im) = (0.0, 0.0);
            for (j, &(c, s)) in screen.iter().enumerate() {
                let u = (j as f64 + 0.5) / N as f64;
                let t = -2.0 * PI * m as f64 * u;
                let (ct, st) = (t.cos(), t.sin());
                re += c * ct - s * st;
                im += c * st + s * ct;
            }
            (re * re + im * im) / (N * N) as f64
        })
        .collect()
}

/// J_m(x) = (1/2π)∫₀^{2π} cos(mτ − x sin τ) dτ, trapezoid rule (spectrally exact here).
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

fn phase_factor(lam: f64, eta_i: f64, eta_t: f64, transmit: bool, wi: [f64; 3]) -> f64 {
    let kv = 2.0 * PI / (lam * 1e-3);
    let ci = wi[2].abs();
    if !transmit {
        return -2.0 * kv * eta_i * ci;
    }
    let st2 = eta_i * eta_i * (1.0 - ci * ci);
    let ct = (eta_t * eta_t - st2).max(0.0).sqrt() / eta_t;
    kv * (eta_t * ct - eta_i * ci)
}

const MB: i32 = 40; // brute-force order bound of the model

struct Model {
    gr: Grating,
    lam: f64,
    eta_i: f64,
    eta_t: f64,
    transmit: bool,
}

impl Model {
    fn eta_o(&self) -> f64 {
        if self.transmit {
            self.eta_t
        } else {
            self.eta_i
        }
    }
    fn shift(&self, m: i32, n: i32) -> [f64; 2] {
        let l = self.lam * 1e-3;
        let a = self.gr.a1;
        let mut s = [m as f64 * l / a.period * a.g[0], m as f64 * l / a.period * a.g[1]];
        if let Some(b) = self.gr.a2 {
            s[0] += n as f64 * l / b.period * b.g[0];
            s[1] += n as f64 * l / b.period * b.g[1];
        }
        s
    }
    fn nrange(&self) -> std::ops::RangeInclusive<i32> {
        if self.gr.a2.is_some() {
            -MB..=MB
        } else {
            0..=0
        }
    }
    /// Far-side tangential part from w on the near side.
    fn xy(&self, eta_near: f64, eta_far: f64, w: [f64; 3], m: i32, n: i32) -> [f64; 2] {
        let s = self.shift(m, n);
        [(s[0] - eta_near * w[0]) / eta_far, (s[1] - eta_near * w[1]) / eta_far]
    }
    fn prop(xy: [f64; 2]) -> bool {
        xy[0] * xy[0] + xy[1] * xy[1] <= 1.0
    }
    /// Per-axis raw efficiencies for the incident wi (index m + MB).
    fn axis_effs(&self, wi: [f64; 3]) -> (Vec<f64>, Vec<f64>) {
        let pf = phase_factor(self.lam, self.eta_i, self.eta_t, self.transmit, wi);
        let a = self.gr.a1;
        let e1 = screen_eff(a.profile, a.duty, pf * a.height, MB);
        let e2 = match self.gr.a2 {
            Some(b) => screen_eff(b.profile, b.duty, pf * b.height, MB),
            None => (0..=2 * MB).map(|i| if i == MB { 1.0 } else { 0.0 }).collect(),
        };
        (e1, e2)
    }
    /// Renormalised ê_mn(ω_i) and the propagating sum.
    fn ehat(&self, wi: [f64; 3], m: i32, n: i32) -> (f64, f64) {
        let (e1, e2) = self.axis_effs(wi);
        let mut tot = 0.0;
        for mm in -MB..=MB {
            for nn in self.nrange() {
                if Self::prop(self.xy(self.eta_i, self.eta_o(), wi, mm, nn)) {
                    tot += e1[(mm + MB) as usize] * e2[(nn + MB) as usize];
                }
            }
        }
        if !Self::prop(self.xy(self.eta_i, self.eta_o(), wi, m, n)) {
            return (0.0, tot);
        }
        (e1[(m + MB) as usize] * e2[(n + MB) as usize] / tot, tot)
    }
    /// Backward ω_i,mn(ω_o) (z > 0) or None.
    fn wi_back(&self, wo: [f64; 3], m: i32, n: i32) -> Option<[f64; 3]> {
        let xy = self.xy(self.eta_o(), self.eta_i, wo, m, n);
        Self::prop(xy).then(|| [xy[0], xy[1], (1.0 - xy[0] * xy[0] - xy[1] * xy[1]).max(0.0).sqrt()])
    }
    /// All (m, n, b_mn) with b > 0 and S.
    fn backward(&self, wo: [f64; 3]) -> (Vec<(i32, i32, f64, [f64; 3])>, f64) {
        let mut v = Vec::new();
        let mut s = 0.0;
        for m in -MB..=MB {
            for n in self.nrange() {
                if let Some(wi) = self.wi_back(wo, m, n) {
                    let (b, _) = self.ehat(wi, m, n);
                    s += b;
                    v.push((m, n, b, wi));
                }
            }
        }
        (v, s)
    }
}

// ---------------------------------------------------------------------------------------------

#[test]
fn oracle_directions() {
    // §1: 1D, Λ = 1.6 µm, ĝ = +x, orders −3..3.
    let gr = grating1(axis(0.0, 1.6, 0.0, SINUS, 0.5));
    let mut cases = Vec::new();
    let mut want = Vec::new();
    let mut w = [0.0; 3];
    for line in S1.lines() {
        let line = line.trim();
        if let Some(r) = line.strip_prefix("-- wi: theta=") {
            let th: f64 = r.split(" deg").next().unwrap().parse().unwrap();
            let ph: f64 = r
                .split("phi=")
                .nth(1)
                .unwrap()
                .split(" deg")
                .next()
                .unwrap()
                .parse()
                .unwrap();
            w = dir(th, ph);
        } else if let Some(r) = line.strip_prefix("lam=") {
            let lam: f64 = r.split("nm").next().unwrap().parse().unwrap();
            let toks: Vec<&str> = r.split_whitespace().skip(1).collect();
            let mut i = 0;
            while i < toks.len() {
                let t = toks[i];
                let m: i32 = t[2..t.find(':').unwrap()].parse().unwrap();
                let rest = &t[t.find(':').unwrap() + 1..];
                let d = if rest.is_empty() {
                    i += 1;
                    assert_eq!(toks[i], "evanescent");
                    None
                } else {
                    let v: Vec<f64> = rest
                        .trim_matches(|c| c == '(' || c == ')')
                        .split(',')
                        .map(|x| x.parse().unwrap())
                        .collect();
                    Some([v[0], v[1], v[2]])
                };
                let mut c = base(0, gr, lam, w);
                c.mn = (m, 0);
                cases.push(c);
                want.push(d);
                i += 1;
            }
        }
    }
    assert_eq!(cases.len(), 84);
    // §2: crossed, Λ = (1.0, 1.5) µm, ĝ₁ = x, ĝ₂ = y, 550 nm, normal incidence.
    let gr2 = Grating {
        a1: axis(0.0, 1.0, 0.0, SINUS, 0.5),
        a2: Some(axis(90.0, 1.5, 0.0, SINUS, 0.5)),
    };
    let n1 = cases.len();
    for m in -1..=1 {
        for n in -2..=2 {
            let mut c = base(0, gr2, 550.0, [0.0, 0.0, 1.0]);
            c.mn = (m, n);
            cases.push(c);
            let x = m as f64 * 0.55;
            let y = n as f64 * 0.55 / 1.5;
            want.push(Some([x, y, (1.0 - x * x - y * y).sqrt()]));
        }
    }
    // Transmission into η_t = 1.5 and back: θ_i = 30°, φ = 45°, orders −3..3 (vector form).
    let n2 = cases.len();
    for m in -3..=3 {
        let mut c = base(0, gr, 550.0, dir(30.0, 45.0));
        c.transmit = true;
        c.mn = (m, 0);
        cases.push(c);
        let wi = dir(30.0, 45.0);
        let x = (-wi[0] + m as f64 * 0.55 / 1.6) / 1.5;
        let y = -wi[1] / 1.5;
        let r2 = x * x + y * y;
        want.push((r2 <= 1.0).then(|| [x, y, -(1.0 - r2).sqrt()]));
    }
    let out = run(&cases);
    let mut errs = [
        Err::new("§1 directions (oracle, 5 decimals)"),
        Err::new("§2 crossed directions"),
        Err::new("§1 vs exact f64 + transmitted directions"),
    ];
    for (k, (o, wnt)) in out.iter().zip(&want).enumerate() {
        let which = if k < n1 {
            0
        } else if k < n2 {
            1
        } else {
            2
        };
        match wnt {
            None => assert_eq!(o[0][3], 0.0, "case {k}: should be evanescent"),
            Some(d) => {
                assert_eq!(o[0][3], 1.0, "case {k}: should propagate");
                for j in 0..3 {
                    // the oracle prints 5 decimals
                    let tol = if k < n1 { 6e-6 } else { 2e-6 };
                    errs[which].check(&format!("case {k} dir[{j}]"), o[0][j] as f64, d[j], tol);
                }
                if k < n1 {
                    // exact f64 grating equation
                    let c = &cases[k];
                    let x = -c.w[0] + c.mn.0 as f64 * c.lam * 1e-3 / 1.6;
                    let y = -c.w[1];
                    let ex = [x, y, (1.0 - x * x - y * y).sqrt()];
                    for j in 0..3 {
                        errs[2].check(&format!("case {k} exact dir[{j}]"), o[0][j] as f64, ex[j], 2e-6);
                    }
                }
            }
        }
        // The order range agrees with the propagation test.
        if k < n1 {
            let (lo, hi) = (o[1][0] as i32, o[1][1] as i32);
            let m = cases[k].mn.0;
            assert_eq!(
                wnt.is_some(),
                lo <= m && m <= hi,
                "case {k}: order range [{lo}, {hi}] vs m = {m}"
            );
        }
    }
    for e in &errs {
        e.report();
    }
}

#[test]
fn oracle_efficiencies() {
    let mut cases = Vec::new();
    let mut want = Vec::new(); // (what, e_m or sum, tol)
                               // §3 table.
    for line in S3.lines().skip(2) {
        let t: Vec<&str> = line.split_whitespace().collect();
        if t.len() != 10 || t[0] == "profile" {
            continue;
        }
        let (p, duty) = match t[0] {
            "sinus" => (SINUS, 0.5),
            "rect50" => (RECT, 0.5),
            "triangle" => (TRIANGLE, 0.5),
            _ => (SAW_RISE, 0.5),
        };
        let mut phi: f64 = t[1].parse().unwrap();
        if t[1] == "3.142" {
            phi = PI;
        }
        let gr = grating1(axis(0.0, 1.6, 0.0, p, duty));
        for (j, m) in (-3..=3).enumerate() {
            let mut c = base(4, gr, 550.0, [0.0, 0.0, 1.0]);
            c.mn = (m, 0);
            c.x7 = [phi, -40.0, 40.0];
            cases.push(c);
            want.push((
                format!("§3 {} Φ={} m={m}", t[0], t[1]),
                t[2 + j].parse::<f64>().unwrap(),
                1e-5,
                j == 3,
            ));
        }
    }
    let n3 = cases.len();
    // Extra: every profile (both sawtooth senses), |m| ≤ 40, against the f64 quadrature of the
    // phase screen, incl. rect duty 0.3 and signed phases.
    let mut extra = Vec::new();
    for &(p, duty) in &[
        (SINUS, 0.5),
        (RECT, 0.5),
        (RECT, 0.3),
        (TRIANGLE, 0.5),
        (SAW_RISE, 0.5),
        (SAW_FALL, 0.5),
    ] {
        for &a in &[0.5, 1.0, 2.5, -2.5, PI, 2.0 * PI, 7.3, -15.0, 40.0] {
            let e = screen_eff(p, duty, a, 40);
            let gr = grating1(axis(0.0, 1.6, 0.0, p, duty));
            for m in -40..=40 {
                let mut c = base(4, gr, 550.0, [0.0, 0.0, 1.0]);
                c.mn = (m, 0);
                c.x7 = [a, -40.0, 40.0];
                cases.push(c);
                extra.push((p, duty, a, m, e[(m + 40) as usize], e.iter().sum::<f64>()));
            }
        }
    }
    let n4 = cases.len();
    // Bessel J_m(x), m ≤ 30, x ≤ 60, against the trapezoid integral; Σ J_k² over [lo, hi].
    let mut bes = Vec::new();
    for &x in &[0.0, 1e-5, 0.01, 0.3, 1.0, 2.405, 5.0, 12.0, 25.0, 40.0, 60.0, -7.0] {
        for m in [0, 1, 2, 3, 5, 8, 13, 20, 30, -1, -4, -29] {
            let mut c = base(3, grating1(axis(0.0, 1.6, 0.0, SINUS, 0.5)), 550.0, [0.0, 0.0, 1.0]);
            c.mn = (m, 0);
            c.x7 = [x, -3.0, 10.0];
            cases.push(c);
            let s: f64 = (-3..=10).map(|k| bessel_j(k, x).powi(2)).sum();
            bes.push((x, m, bessel_j(m, x), s));
        }
    }
    let out = run(&cases);
    let mut e3 = Err::new("§3 efficiencies");
    for k in 0..n3 {
        let (what, v, tol, _) = &want[k];
        e3.check(what, out[k][0][0] as f64, *v, *tol);
    }
    // §3 "sum(|m|<=40)" column: the m = 0 case of each row carries the sum over [−40, 40].
    let mut es = Err::new("§3 sum(|m|<=40)");
    for line in S3.lines().skip(2) {
        let t: Vec<&str> = line.split_whitespace().collect();
        if t.len() != 10 || t[0] == "profile" {
            continue;
        }
        let idx = want
            .iter()
            .position(|w| w.0.starts_with(&format!("§3 {} Φ={} m=0", t[0], t[1])))
            .unwrap();
        es.check(
            &format!("{} {}", t[0], t[1]),
            out[idx][0][1] as f64,
            t[9].parse().unwrap(),
            1e-5,
        );
    }
    let mut ex = Err::new("efficiencies vs f64 phase-screen quadrature (|m|<=40, all profiles)");
    let mut ex_sum = Err::new("Σ_{|m|<=40} e_m vs quadrature");
    for (k, &(p, duty, a, m, e, s)) in extra.iter().enumerate() {
        let o = out[n3 + k];
        ex.check(&format!("profile {p} duty {duty} a {a} m {m}"), o[0][0] as f64, e, 1e-5);
        if m == 0 {
            ex_sum.check(&format!("profile {p} duty {duty} a {a}"), o[0][1] as f64, s, 2e-5);
        }
    }
    let mut eb = Err::new("Bessel J_m (m<=30, x<=60)");
    let mut ebs = Err::new("Σ J_k² over [-3, 10] (one Miller pass)");
    for (k, &(x, m, j, s)) in bes.iter().enumerate() {
        let o = out[n4 + k];
        eb.check(&format!("J_{m}({x})"), o[0][0] as f64, j, 2e-6);
        ebs.check(&format!("x {x}"), o[0][1] as f64, s, 2e-6);
    }
    for e in [&e3, &es, &ex, &ex_sum, &eb, &ebs] {
        e.report();
    }
}

/// §4 and the light-side white furnace: Σ over the propagating orders of ê = 1, for 1D and
/// crossed, reflection and transmission, every profile; GPU ê vs the f64 model.
#[test]
fn renormalisation_and_light_side_furnace() {
    // §4: sinusoid h_amp = 60 nm, Λ = 1.6 µm, 550 nm, θ_i = 30°.
    const S4: [(i32, f64, f64, f64); 6] = [
        (-1, -57.5383, 0.245013, 0.251423),
        (0, -30.0000, 0.458983, 0.470991),
        (1, -8.9893, 0.245013, 0.251423),
        (2, 10.8069, 0.024455, 0.025095),
        (3, 32.0900, 0.001017, 0.001044),
        (4, 61.0450, 0.000023, 0.000024),
    ];
    let gr = grating1(axis(0.0, 1.6, 0.06, SINUS, 0.5));
    let wi = dir(30.0, 0.0);
    let mut cases = Vec::new();
    for &(m, ..) in &S4 {
        for op in [0, 1] {
            let mut c = base(op, gr, 550.0, wi);
            c.mn = (m, 0);
            cases.push(c);
        }
    }
    // Furnace configurations: (grating, λ, ω_i, transmit, η_t).
    let configs: Vec<(Grating, f64, [f64; 3], bool, f64)> = vec![
        (
            grating1(axis(0.0, 1.6, 0.06, SINUS, 0.5)),
            550.0,
            dir(30.0, 0.0),
            false,
            1.5,
        ),
        (
            grating1(axis(20.0, 2.3, 0.15, RECT, 0.3)),
            480.0,
            dir(50.0, 70.0),
            false,
            1.5,
        ),
        (
            grating1(axis(-35.0, 1.1, 0.2, TRIANGLE, 0.5)),
            650.0,
            dir(10.0, 200.0),
            false,
            1.5,
        ),
        (
            grating1(axis(0.0, 3.0, 0.25, SAW_RISE, 0.5)),
            550.0,
            dir(75.0, 30.0),
            false,
            1.5,
        ),
        (
            grating1(axis(90.0, 1.4, 0.3, SAW_FALL, 0.5)),
            420.0,
            dir(40.0, 120.0),
            false,
            1.5,
        ),
        (
            grating1(axis(0.0, 2.0, 0.5, SAW_RISE, 0.5)),
            550.0,
            dir(20.0, 0.0),
            true,
            1.5,
        ),
        (
            grating1(axis(30.0, 1.7, 0.4, SINUS, 0.5)),
            600.0,
            dir(35.0, 80.0),
            true,
            1.33,
        ),
        (
            Grating {
                a1: axis(0.0, 1.0, 0.05, SINUS, 0.5),
                a2: Some(axis(90.0, 1.5, 0.08, RECT, 0.4)),
            },
            550.0,
            dir(25.0, 40.0),
            false,
            1.5,
        ),
        (
            Grating {
                a1: axis(10.0, 1.8, 0.1, TRIANGLE, 0.5),
                a2: Some(axis(70.0, 1.2, 0.06, SINUS, 0.5)),
            },
            500.0,
            dir(45.0, 10.0),
            true,
            1.5,
        ),
    ];
    let n4 = cases.len();
    let mut idx = Vec::new();
    for (ci, &(gr, lam, wi, tr, et)) in configs.iter().enumerate() {
        let crossed = gr.a2.is_some();
        for m in -12..=12 {
            for n in if crossed { -12..=12 } else { 0..=0 } {
                let mut c = base(1, gr, lam, wi);
                c.transmit = tr;
                c.eta_t = et;
                c.mn = (m, n);
                cases.push(c);
                idx.push((ci, m, n));
            }
        }
    }
    let out = run(&cases);
    let mut e4 = Err::new("§4 renormalisation");
    for (j, &(m, th, raw, ren)) in S4.iter().enumerate() {
        let (od, oe) = (out[2 * j], out[2 * j + 1]);
        assert_eq!(od[0][3], 1.0);
        e4.check(
            &format!("m={m} θ_o"),
            (od[0][0] as f64).atan2(od[0][2] as f64).to_degrees(),
            th,
            1e-3,
        );
        e4.check(&format!("m={m} raw"), oe[0][0] as f64, raw, 1e-5);
        e4.check(&format!("m={m} renorm"), oe[0][1] as f64, ren, 1e-5);
        e4.check("sum over propagating (raw)", oe[0][2] as f64, 0.974504, 1e-5);
        assert_eq!((od[1][0], od[1][1]), (-1.0, 4.0), "propagating range");
    }
    e4.report();
    let mut ef = Err::new("light-side furnace Σ ê");
    let mut em = Err::new("ê vs f64 model (1D/crossed, R/T)");
    for (ci, &(gr, lam, wi, tr, et)) in configs.iter().enumerate() {
        let model = Model {
            gr,
            lam,
            eta_i: 1.0,
            eta_t: et,
            transmit: tr,
        };
        let (e1, e2) = model.axis_effs(wi);
        let mut tot_ref = 0.0;
        for m in -MB..=MB {
            for n in model.nrange() {
                if Model::prop(model.xy(1.0, model.eta_o(), wi, m, n)) {
                    tot_ref += e1[(m + MB) as usize] * e2[(n + MB) as usize];
                }
            }
        }
        let mut sum = 0.0;
        for (k, &(c2, m, n)) in idx.iter().enumerate() {
            if c2 != ci {
                continue;
            }
            let o = out[n4 + k];
            sum += o[0][1] as f64;
            let prop = Model::prop(model.xy(1.0, model.eta_o(), wi, m, n));
            let want = if prop {
                e1[(m + MB) as usize] * e2[(n + MB) as usize] / tot_ref
            } else {
                0.0
            };
            em.check(&format!("config {ci} ({m},{n})"), o[0][1] as f64, want, 2e-5);
            em.check(&format!("config {ci} propagating sum"), o[0][2] as f64, tot_ref, 2e-5);
        }
        ef.check(&format!("config {ci}"), sum, 1.0, 2e-5);
    }
    ef.report();
    em.report();
}

/// §6: blaze side from the height profiles (reflection: rising sawtooth blazes −Φ/2π;
/// transmission air → 1.5: +Φ_T/2π).
#[test]
fn oracle_phase_sign_blaze_side() {
    // (a) reflection, Λ = 1.6 µm, 550 nm, normal incidence: H → (e₋₁, e₀, e₊₁), brightest m.
    const S6A: [(f64, [f64; 3], i32); 4] = [
        (0.02, [0.0060, 0.9827, 0.0045], 0),
        (0.07, [0.0938, 0.8042, 0.0331], 0),
        (0.1375, [0.4053, 0.4053, 0.0450], -1),
        (0.275, [1.0000, 0.0000, 0.0000], -1),
    ];
    let mut cases = Vec::new();
    for &(h, ..) in &S6A {
        for prof in [SAW_RISE, SAW_FALL] {
            for m in -6..=6 {
                let mut c = base(1, grating1(axis(0.0, 1.6, h, prof, 0.5)), 550.0, [0.0, 0.0, 1.0]);
                c.mn = (m, 0);
                cases.push(c);
            }
        }
    }
    let na = cases.len();
    // (b) transmission, Λ = 10 µm, η_t = 1.5: H = 0.55 → m_B = +0.5, H = 1.1 → m_B = +1.
    for &h in &[0.55, 1.1] {
        for m in -6..=6 {
            let mut c = base(1, grating1(axis(0.0, 10.0, h, SAW_RISE, 0.5)), 550.0, [0.0, 0.0, 1.0]);
            c.transmit = true;
            c.mn = (m, 0);
            cases.push(c);
        }
    }
    let out = run(&cases);
    let mut e6 = Err::new("§6 blaze side");
    for (i, &(h, e, mb)) in S6A.iter().enumerate() {
        for (pi, sign) in [(0usize, 1i32), (1, -1)] {
            let base_k = (2 * i + pi) * 13;
            let raw = |m: i32| out[base_k + (m + 6) as usize][0][0] as f64;
            for (j, m) in (-1..=1).enumerate() {
                // the falling sawtooth is the mirror image: e_m(falling) = e_{−m}(rising)
                e6.check(&format!("H={h} profile {pi} m={m}"), raw(sign * m), e[j], 6e-5);
            }
            let best = (-6..=6).max_by(|&a, &b| raw(a).partial_cmp(&raw(b)).unwrap()).unwrap();
            if h == 0.275 {
                assert_eq!(best, sign * mb, "H={h}: brightest order");
            }
        }
    }
    let tb = |hi: usize, m: i32| out[na + hi * 13 + (m + 6) as usize][0][0] as f64;
    e6.check("T H=0.55 e₀ = e₊₁", tb(0, 1), tb(0, 0), 1e-5);
    e6.check("T H=0.55 e₊₁", tb(0, 1), 4.0 / (PI * PI), 1e-4);
    assert!(tb(0, -1) < 0.1, "transmission blazes toward +g");
    e6.check("T H=1.1 e₊₁", tb(1, 1), 1.0, 1e-4);
    e6.report();
}

/// §7: backward sampling S(ω_o), b_m, pmf, weight S·F₀₀ at the order half vector.
#[test]
fn oracle_backward_sampling() {
    const S7: [(f64, f64, &[(i32, f64)]); 4] = [
        (
            0.0,
            0.93189,
            &[(-2, 0.0164), (-1, 0.2791), (0, 0.3410), (1, 0.2791), (2, 0.0164)],
        ),
        (
            30.0,
            0.92924,
            &[
                (-1, 0.1345),
                (0, 0.4710),
                (1, 0.2850),
                (2, 0.0378),
                (3, 0.0009),
                (4, 0.0),
            ],
        ),
        (
            60.0,
            1.16590,
            &[(0, 0.8795), (1, 0.2462), (2, 0.0380), (3, 0.0021), (4, 0.0), (5, 0.0)],
        ),
        (
            80.0,
            1.23436,
            &[(0, 0.9858), (1, 0.2119), (2, 0.0344), (3, 0.0023), (4, 0.0), (5, 0.0)],
        ),
    ];
    let gr = grating1(axis(0.0, 1.6, 0.06, SINUS, 0.5));
    let mut cases = Vec::new();
    for &(th, _, row) in &S7 {
        for &(m, _) in row {
            for p0 in [-1.0, 0.3] {
                let mut c = base(2, gr, 550.0, dir(th, 0.0));
                c.mn = (m, 0);
                c.p0 = p0;
                c.u = 0.37;
                cases.push(c);
            }
        }
        // an evanescent backward order
        let mut c = base(2, gr, 550.0, dir(th, 0.0));
        c.mn = (-9, 0);
        cases.push(c);
    }
    let out = run(&cases);
    let mut e7 = Err::new("§7 backward S, b_m");
    let mut ew = Err::new("§7 pmf / weight S·F₀₀");
    let mut k = 0;
    for &(th, s, row) in &S7 {
        let model = Model {
            gr,
            lam: 550.0,
            eta_i: 1.0,
            eta_t: 1.5,
            transmit: false,
        };
        let wo = dir(th, 0.0);
        let (list, s_ref) = model.backward(wo);
        let b0 = list.iter().find(|x| x.0 == 0).unwrap().2;
        for &(m, b) in row {
            for p0 in [-1.0, 0.3] {
                let o = out[k];
                k += 1;
                e7.check(&format!("θ_o={th} S"), o[0][1] as f64, s, 1e-5);
                e7.check(&format!("θ_o={th} m={m} b"), o[0][0] as f64, b, 5e-5);
                let bm = list.iter().find(|x| x.0 == m).unwrap().2;
                e7.check(&format!("θ_o={th} m={m} b vs model"), o[0][0] as f64, bm, 1e-5);
                let pmf = if p0 < 0.0 {
                    bm / s_ref
                } else if m == 0 {
                    p0
                } else {
                    (1.0 - p0) * bm / (s_ref - b0)
                };
                ew.check(&format!("θ_o={th} m={m} p0={p0} pmf"), o[0][3] as f64, pmf, 1e-5);
                // The sampled order (u = 0.37): weight = b/pmf, S for the default pmf; F₀₀ at ĥ_m.
                let (sm, spmf, weight) = (o[1][0] as i32, o[1][2] as f64, o[1][3] as f64);
                let (_, _, sb, swi) = *list.iter().find(|x| x.0 == sm).unwrap();
                if p0 < 0.0 {
                    ew.check("weight = S", weight, s_ref, 1e-5);
                }
                ew.check("weight = b/pmf", weight * spmf, sb, 1e-5);
                let h = [swi[0] + wo[0], swi[1] + wo[1], swi[2] + wo[2]];
                let hl = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
                let c = (swi[0] * h[0] + swi[1] * h[1] + swi[2] * h[2]) / hl;
                ew.check("cos at ĥ_m", o[3][2] as f64, c, 2e-6);
                ew.check(
                    "F₀₀ · weight",
                    o[4][0] as f64,
                    weight * common::fresnel_unpolarized(c, 1.5),
                    1e-5,
                );
                assert_eq!(o[4][1] == 1.0, sm != 0, "dispersive flag");
                for j in 0..3 {
                    ew.check("sampled ω_i", o[2][j] as f64, swi[j], 2e-6);
                }
            }
        }
        let o = out[k];
        k += 1;
        assert_eq!(
            (o[0][0], o[0][3], o[5][3]),
            (0.0, 0.0, 0.0),
            "evanescent backward order"
        );
    }
    e7.report();
    ew.report();
}

fn xorshift(s: &mut u64) -> f32 {
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    ((*s >> 40) as f32) / (1u64 << 24) as f32
}

/// Chi-square of grating_sample_order against grating_order_pmf.
#[test]
fn order_sampler_chi_square() {
    let configs: Vec<(&str, Grating, f64, [f64; 3], bool, f64)> = vec![
        (
            "§7 sinusoid θ_o=30°",
            grating1(axis(0.0, 1.6, 0.06, SINUS, 0.5)),
            -1.0,
            dir(30.0, 0.0),
            false,
            1.5,
        ),
        (
            "§7 sinusoid θ_o=30°, robust p0",
            grating1(axis(0.0, 1.6, 0.06, SINUS, 0.5)),
            0.25,
            dir(30.0, 0.0),
            false,
            1.5,
        ),
        (
            "rect 0.3 conical",
            grating1(axis(30.0, 2.2, 0.2, RECT, 0.3)),
            -1.0,
            dir(40.0, 100.0),
            false,
            1.5,
        ),
        (
            "crossed sin × saw",
            Grating {
                a1: axis(0.0, 1.3, 0.07, SINUS, 0.5),
                a2: Some(axis(90.0, 1.9, 0.2, SAW_RISE, 0.5)),
            },
            -1.0,
            dir(20.0, 60.0),
            false,
            1.5,
        ),
        (
            "transmission saw",
            grating1(axis(0.0, 2.0, 0.6, SAW_RISE, 0.5)),
            -1.0,
            [0.2, 0.1, -(1.0f64 - 0.05).sqrt()],
            true,
            1.5,
        ),
    ];
    const N: usize = 40000;
    let mut seed = 0x9e3779b97f4a7c15u64;
    let mut cases = Vec::new();
    let mut pmf_cases = Vec::new();
    for &(_, gr, p0, wo, tr, et) in &configs {
        for _ in 0..N {
            let mut c = base(2, gr, 550.0, wo);
            c.p0 = p0;
            c.transmit = tr;
            c.eta_t = et;
            c.u = xorshift(&mut seed);
            cases.push(c);
        }
        for m in -8..=8 {
            for n in -8..=8 {
                if gr.a2.is_none() && n != 0 {
                    continue;
                }
                let mut c = base(2, gr, 550.0, wo);
                c.p0 = p0;
                c.transmit = tr;
                c.eta_t = et;
                c.mn = (m, n);
                pmf_cases.push(c);
            }
        }
    }
    let n_samples = cases.len();
    cases.extend_from_slice(&pmf_cases);
    let out = run(&cases);
    let alpha = chi_square::sidak(0.01, configs.len());
    let mut pk = n_samples;
    for (ci, &(name, gr, ..)) in configs.iter().enumerate() {
        let mut orders = Vec::new();
        let mut pmf = Vec::new();
        for m in -8..=8 {
            for n in -8..=8 {
                if gr.a2.is_none() && n != 0 {
                    continue;
                }
                orders.push((m, n));
                pmf.push(out[pk][0][3] as f64);
                pk += 1;
            }
        }
        let total: f64 = pmf.iter().sum();
        assert!((total - 1.0).abs() < 1e-5, "{name}: Σ pmf = {total}");
        let mut obs = vec![0.0; orders.len()];
        for o in &out[ci * N..(ci + 1) * N] {
            assert_eq!(o[4][2], 1.0, "{name}: sampling failed");
            let mn = (o[1][0] as i32, o[1][1] as i32);
            let j = orders
                .iter()
                .position(|&x| x == mn)
                .unwrap_or_else(|| panic!("{name}: order {mn:?} out of range"));
            obs[j] += 1.0;
            // the sampler's pmf equals the pmf function
            assert!(
                (o[1][2] as f64 - pmf[j]).abs() < 1e-5,
                "{name}: sampler pmf {} vs {}",
                o[1][2],
                pmf[j]
            );
        }
        let exp: Vec<f64> = pmf.iter().map(|p| p * N as f64).collect();
        let r = chi_square::pearson(&obs, &exp, 5.0).unwrap_or_else(|e| panic!("{name}: {e}"));
        println!(
            "chi-square {name}: χ² = {:.2}, dof = {}, p = {:.4}",
            r.statistic, r.dof, r.p_value
        );
        assert!(r.p_value > alpha, "{name}: p = {} < {alpha}", r.p_value);
    }
}

/// Zero depth = base, evanescent-only gratings, grazing incidence, light-side sampling.
#[test]
fn limits_and_light_side_sampling() {
    let mut cases = Vec::new();
    // zero depth: only m = 0, ê₀ = 1 (every profile, R and T); backward S = 1, weight 1.
    for p in [SINUS, RECT, TRIANGLE, SAW_RISE, SAW_FALL] {
        for tr in [false, true] {
            let gr = grating1(axis(15.0, 1.6, 0.0, p, 0.3));
            for m in -3..=3 {
                let mut c = base(1, gr, 550.0, dir(35.0, 20.0));
                c.transmit = tr;
                c.mn = (m, 0);
                cases.push(c);
            }
            let mut c = base(
                2,
                gr,
                550.0,
                if tr {
                    [0.3, 0.2, -(1.0f64 - 0.13).sqrt()]
                } else {
                    dir(35.0, 20.0)
                },
            );
            c.transmit = tr;
            c.u = 0.99;
            cases.push(c);
        }
    }
    let nz = cases.len();
    // evanescent-only (Λ = 0.25 µm < λ/2 at normal incidence; deep gratings): ê₀ = 1, S = 1.
    for p in [SINUS, RECT, TRIANGLE, SAW_RISE] {
        let gr = grating1(axis(0.0, 0.25, 0.3, p, 0.5));
        let mut c = base(1, gr, 550.0, [0.0, 0.0, 1.0]);
        cases.push(c);
        c.mn = (1, 0);
        cases.push(c);
        let mut c = base(2, gr, 550.0, [0.0, 0.0, 1.0]);
        c.u = 0.5;
        cases.push(c);
    }
    let ne = cases.len();
    // grazing incidence / grazing ω_o, and a deep grating at the limits (finite, bounded).
    let gdirs = [
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.999999, 0.0, 0.0014142],
        [-0.6, 0.8, 0.0],
    ];
    for p in [SINUS, RECT, TRIANGLE, SAW_FALL] {
        for &w in &gdirs {
            for h in [0.05, 2.0] {
                let gr = Grating {
                    a1: axis(0.0, 1.6, h, p, 0.5),
                    a2: if p == RECT {
                        Some(axis(90.0, 2.1, h, SINUS, 0.5))
                    } else {
                        None
                    },
                };
                for op in [1, 2, 5] {
                    let mut c = base(op, gr, 550.0, w);
                    c.u = 0.7;
                    cases.push(c);
                }
            }
        }
    }
    let ng = cases.len();
    // light-side sampling: chi-square-free check that the pmf equals ê (op 5 vs op 1).
    let gr = grating1(axis(0.0, 1.6, 0.12, TRIANGLE, 0.5));
    let mut seed = 12345u64;
    for _ in 0..2000 {
        let mut c = base(5, gr, 550.0, dir(30.0, 0.0));
        c.u = xorshift(&mut seed);
        cases.push(c);
    }
    let nl = cases.len();
    for m in -6..=6 {
        let mut c = base(1, gr, 550.0, dir(30.0, 0.0));
        c.mn = (m, 0);
        cases.push(c);
    }
    let out = run(&cases);
    for o in &out {
        assert!(o.iter().flatten().all(|x| x.is_finite()), "non-finite output {o:?}");
    }
    let mut e = Err::new("zero depth / evanescent-only");
    for (k, c) in cases[..nz].iter().enumerate() {
        let o = out[k];
        if c.op == 1 {
            e.check(
                "zero depth ê_m",
                o[0][1] as f64,
                if c.mn.0 == 0 { 1.0 } else { 0.0 },
                1e-7,
            );
        } else {
            e.check("zero depth S", o[0][1] as f64, 1.0, 1e-7);
            e.check("zero depth weight", o[1][3] as f64, 1.0, 1e-7);
            assert_eq!(
                (o[1][0], o[1][1], o[4][1]),
                (0.0, 0.0, 0.0),
                "zero depth samples m = 0, not dispersive"
            );
        }
    }
    for k in nz..ne {
        let (c, o) = (&cases[k], out[k]);
        if c.op == 1 {
            e.check(
                "evanescent-only ê",
                o[0][1] as f64,
                if c.mn.0 == 0 { 1.0 } else { 0.0 },
                1e-6,
            );
        } else {
            e.check("evanescent-only S", o[0][1] as f64, 1.0, 1e-6);
            assert_eq!(o[1][0], 0.0);
        }
    }
    e.report();
    for k in ne..ng {
        let (c, o) = (&cases[k], out[k]);
        match c.op {
            1 => assert!(
                o[0][1] >= 0.0 && o[0][1] <= 1.0 + 1e-5 && o[0][2] >= 0.0 && o[0][2] <= 1.0 + 1e-4,
                "grazing ê {o:?}"
            ),
            2 => {
                // S is bounded by the number of propagating orders; the m = 0 mirror order exists.
                assert!(
                    o[4][2] == 1.0 && o[0][1] > 0.0 && o[0][1] < 50.0,
                    "grazing backward {o:?} {:?} {:?}",
                    c.w,
                    c.gr
                );
            }
            _ => assert!(
                o[0][3] == 1.0 && o[0][2] > 0.0 && o[0][2] <= 1.0 + 1e-5,
                "grazing light-side {o:?}"
            ),
        }
    }
    let ehat: Vec<f64> = (0..13).map(|j| out[nl + j][0][1] as f64).collect();
    let mut counts = vec![0.0; 13];
    let mut el = Err::new("light-side pmf = ê");
    for o in &out[ng..nl] {
        let m = o[0][0] as i32;
        counts[(m + 6) as usize] += 1.0;
        el.check("pmf", o[0][2] as f64, ehat[(m + 6) as usize], 1e-6);
        assert!(o[1][2] > 0.0);
    }
    let exp: Vec<f64> = ehat.iter().map(|p| p * 2000.0).collect();
    let r = chi_square::pearson(&counts, &exp, 5.0).unwrap();
    println!(
        "chi-square light-side sampler: χ² = {:.2}, dof = {}, p = {:.4}",
        r.statistic, r.dof, r.p_value
    );
    assert!(r.p_value > 0.001);
    el.report();
}

/// §5: partially-coherent lobe width σ_dc = √Ω/(2π) at normal incidence; (s, p) at 60°.
#[test]
fn oracle_pc_width() {
    const S5: [(f64, f64); 4] = [
        (6.8e-5, 1.312425e-03),
        (1e-4, 1.591549e-03),
        (1e-3, 5.032921e-03),
        (2.5e-2, 2.516461e-02),
    ];
    let mut cases = Vec::new();
    for &(om, _) in &S5 {
        let mut c = base(6, grating1(axis(0.0, 1.6, 0.0, SINUS, 0.5)), 550.0, [0.0, 0.0, 1.0]);
        c.omega = om;
        c.cos = 1.0;
        cases.push(c);
    }
    let mut c = base(6, grating1(axis(0.0, 1.6, 0.0, SINUS, 0.5)), 550.0, [0.0, 0.0, 1.0]);
    c.omega = 1e-3;
    c.cos = 0.5;
    cases.push(c);
    let out = run(&cases);
    let mut e = Err::new("§5 PC width (relative)");
    for (k, &(_, s)) in S5.iter().enumerate() {
        e.check("σ_dc", (out[k][0][0] as f64).sqrt() / s, 1.0, 1e-5);
    }
    let v = 1e-3 / (4.0 * PI * PI);
    e.check("Σ_dc,s", out[4][0][0] as f64 / v, 1.0, 1e-5);
    e.check("Σ_dc,p", out[4][0][1] as f64 / (0.25 * v), 1.0, 1e-5);
    e.report();
}

/// Grazing backward sampling, 1D (every profile, shallow and deep): the sampler succeeds, is
/// finite and weight·pmf = b.
#[test]
fn grazing_backward_1d() {
    grazing_backward(false);
}

/// The same for a crossed rect × sinus grating at grazing ω_o. This used to return "no order"
/// although S > 0 (S = 1.127, 1.157) for whole SIMD batches: lavapipe caps the loop iterations of
/// an invocation batch at 65535 for all loops together, and the per-order Miller passes of the
/// crossed renormaliser (deep grooves, h = 2 µm) ran past it (see GRATING_CROSSED_MAX_ORDER in
/// glsl/bsdf/grating.glsl).
#[test]
fn grazing_crossed_sampling() {
    grazing_backward(true);
}

fn grazing_backward(crossed: bool) {
    let gdirs = [
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.999999, 0.0, 0.0014142],
        [-0.6, 0.8, 0.0],
    ];
    let mut cases = Vec::new();
    for p in [SINUS, RECT, TRIANGLE, SAW_FALL] {
        for &w in &gdirs {
            for h in [0.05, 2.0] {
                let gr = Grating {
                    a1: axis(0.0, 1.6, h, p, 0.5),
                    a2: if crossed {
                        Some(axis(90.0, 2.1, h, SINUS, 0.5))
                    } else {
                        None
                    },
                };
                for u in [0.0f32, 0.3, 0.7, 0.999] {
                    let mut c = base(2, gr, 550.0, w);
                    c.u = u;
                    cases.push(c);
                }
            }
        }
    }
    let out = run(&cases);
    for (c, o) in cases.iter().zip(&out) {
        assert!(o.iter().flatten().all(|x| x.is_finite()));
        assert!(
            o[4][2] == 1.0 && o[0][1] > 0.0 && o[0][1] < 50.0,
            "grazing backward {o:?} {:?} {:?}",
            c.w,
            c.gr
        );
        assert!(o[1][2] > 0.0 && (o[1][3] * o[1][2] - o[2][3]).abs() < 1e-5);
    }
}

// ---------------------------------------------------------------------------------------------
// The grating under a smooth dielectric coat (glsl/bsdf/coated_grating.glsl, ops 7 and 8).

fn coated(op: u32, gr: Grating, lam: f64, nc: f64, wo: [f64; 3]) -> In {
    let mut c = base(op, gr, lam, wo);
    c.eta_i = nc;
    c
}

/// The S1 oracle's ω_i, λ, m and order direction (None: evanescent).
fn s1_entries() -> Vec<([f64; 3], f64, i32, Option<[f64; 3]>)> {
    let mut out = Vec::new();
    let mut w = [0.0; 3];
    for line in S1.lines() {
        let line = line.trim();
        if let Some(r) = line.strip_prefix("-- wi: theta=") {
            let th: f64 = r.split(" deg").next().unwrap().parse().unwrap();
            let ph: f64 = r
                .split("phi=")
                .nth(1)
                .unwrap()
                .split(" deg")
                .next()
                .unwrap()
                .parse()
                .unwrap();
            w = dir(th, ph);
        } else if let Some(r) = line.strip_prefix("lam=") {
            let lam: f64 = r.split("nm").next().unwrap().parse().unwrap();
            let toks: Vec<&str> = r.split_whitespace().skip(1).collect();
            let mut i = 0;
            while i < toks.len() {
                let t = toks[i];
                let m: i32 = t[2..t.find(':').unwrap()].parse().unwrap();
                let rest = &t[t.find(':').unwrap() + 1..];
                let d = if rest.is_empty() {
                    i += 1;
                    None
                } else {
                    let v: Vec<f64> = rest
                        .trim_matches(|c| c == '(' || c == ')')
                        .split(',')
                        .map(|x| x.parse().unwrap())
                        .collect();
                    Some([v[0], v[1], v[2]])
                };
                out.push((w, lam, m, d));
                i += 1;
            }
        }
    }
    out
}

/// Under a coat (n_c = 1.58) the orders leave in the air grating equation's directions (§1 of
/// grating.txt read backward: ω_i,m from ω_o), and the orders that are evanescent in the air
/// but propagate in the coat (TIR-trapped) are never sampled (b = 0).
#[test]
fn coated_directions_are_the_air_grating_equation() {
    let nc = 1.58;
    let gr = grating1(axis(0.0, 1.6, 0.1, SINUS, 0.5));
    let entries = s1_entries();
    assert_eq!(entries.len(), 84);
    let cases: Vec<In> = entries
        .iter()
        .map(|&(w, lam, m, _)| {
            let mut c = coated(7, gr, lam, nc, w);
            c.mn = (m, 0);
            c
        })
        .collect();
    let out = run(&cases);
    let mut e = Err::new("coated directions vs §1 (5 decimals)");
    let mut trapped = 0;
    for (k, ((w, lam, m, want), o)) in entries.iter().zip(&out).enumerate() {
        match want {
            Some(d) => {
                assert_eq!(o[3][3], 1.0, "case {k}: order should be reachable");
                // ω_i in the air = n_c × the coat direction's tangential part.
                for j in 0..2 {
                    e.check(&format!("case {k} dir[{j}]"), nc * o[3][j] as f64, d[j], 6e-6);
                }
                let z_air = (1.0 - (nc * o[3][0] as f64).powi(2) - (nc * o[3][1] as f64).powi(2)).sqrt();
                e.check(&format!("case {k} z"), z_air, d[2], 2e-5);
            }
            None => {
                assert_eq!(o[3][3], 0.0, "case {k}: evanescent in the air, must not be sampled");
                let x = -w[0] + *m as f64 * lam * 1e-3 / 1.6;
                if (x * x + w[1] * w[1]).sqrt() <= nc {
                    trapped += 1;
                }
            }
        }
    }
    e.report();
    println!("TIR-trapped orders checked: {trapped}");
    assert!(
        trapped >= 8,
        "the table should contain orders trapped in the coat ({trapped})"
    );
}

/// n_c = 1: the coated grating is the uncoated one (same b_m, S, b₀₀; M₀₀ = ê_m F(ĥ_m), no top
/// reflection).
#[test]
fn coated_unit_index_is_the_uncoated_grating() {
    let configs = [
        (grating1(axis(0.0, 1.6, 0.08, SINUS, 0.5)), dir(30.0, 0.0)),
        (grating1(axis(30.0, 2.2, 0.2, RECT, 0.3)), dir(40.0, 100.0)),
        (grating1(axis(0.0, 1.2, 0.3, SAW_RISE, 0.5)), dir(5.0, 0.0)),
    ];
    let mut cases = Vec::new();
    for &(gr, wo) in &configs {
        for m in -4..=4 {
            let mut c = coated(7, gr, 550.0, 1.0, wo);
            c.mn = (m, 0);
            cases.push(c);
            let mut c = base(2, gr, 550.0, wo);
            c.mn = (m, 0);
            cases.push(c);
        }
    }
    let out = run(&cases);
    // Second pass: M of each reachable order at its ω_i, and ê there (op 1).
    let mut cases2 = Vec::new();
    for (k, pair) in out.chunks(2).enumerate() {
        let (gr, wo) = configs[k / 9];
        let m = (k % 9) as i32 - 4;
        let (co, un) = (&pair[0], &pair[1]);
        let mut e = Err::new("coated n_c = 1 vs uncoated");
        for j in 0..3 {
            e.check(
                &format!("k {k} (b, S, b0)[{j}]"),
                co[0][j] as f64,
                un[0][j] as f64,
                2e-6,
            );
        }
        if un[0][0] > 0.0 {
            let wi = [un[5][0] as f64, un[5][1] as f64, un[5][2] as f64];
            let mut c = coated(8, gr, 550.0, 1.0, wo);
            c.mn = (m, 0);
            c.x7 = wi;
            c.fresnel = [1.5, 0.0];
            cases2.push(c);
            let mut c = base(1, gr, 550.0, wi);
            c.mn = (m, 0);
            cases2.push(c);
        }
    }
    assert!(cases2.len() >= 20);
    let out2 = run(&cases2);
    let mut e = Err::new("coated n_c = 1: M₀₀ = ê F(ĥ)");
    for (pair, cs) in out2.chunks(2).zip(cases2.chunks(2)) {
        let (wo, wi) = (cs[0].w, cs[0].x7);
        let h = [wo[0] + wi[0], wo[1] + wi[1], wo[2] + wi[2]];
        let l = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
        let c = (wi[0] * h[0] + wi[1] * h[1] + wi[2] * h[2]) / l;
        let want = pair[1][0][1] as f64 * common::fresnel_unpolarized(c, 1.5);
        e.check("M00", pair[0][0][0] as f64, want, 2e-6);
    }
    e.report();
}

/// In-plane orders (ĝ = x, φ = 0; no frame rotations, s and p do not mix) against an
/// independent f64 model: M₀₀ = δ_m0 R_top + ê_m ½ Σ_{s,p} (1 − R_in) R_base (1 − R_out), with ê_m
/// the coat's J_m(Φ′)² renormalised over the orders propagating in the coat, Φ′ = 2 k_v n_c cos θ′_i h,
/// R_base at the coat-side half vector and η_base/n_c; and M₀₁ = ½ Σ ±(…) (the diattenuation).
#[test]
fn coated_in_plane_against_f64_model() {
    let (nc, eb, lam, period, h) = (1.58, 2.4, 550.0, 1.6, 0.06);
    let gr = grating1(axis(0.0, period, h, SINUS, 0.5));
    let kv = 2.0 * PI / (lam * 1e-3);
    let shift = lam * 1e-3 / period;
    let mut cases = Vec::new();
    let mut want = Vec::new();
    for th_i in [0.0f64, 25.0, 50.0, 75.0] {
        let wi = dir(th_i, 0.0);
        for m in -5..=5 {
            // Air direction of order m (the uncoated grating equation); skip evanescent ones.
            let x_o = -wi[0] + m as f64 * shift;
            if x_o.abs() > 1.0 {
                continue;
            }
            let wo = [x_o, 0.0, (1.0 - x_o * x_o).sqrt()];
            // Coat directions.
            let (xi_c, xo_c) = (wi[0] / nc, x_o / nc);
            let (zi_c, zo_c) = ((1.0 - xi_c * xi_c).sqrt(), (1.0 - xo_c * xo_c).sqrt());
            let phi = 2.0 * kv * nc * zi_c * h;
            let norm: f64 = (-40..=40)
                .filter(|&q| (-xi_c + q as f64 * shift / nc).abs() <= 1.0)
                .map(|q| bessel_j(q, phi).powi(2))
                .sum();
            let e = bessel_j(m, phi).powi(2) / norm;
            let hv = [xi_c + xo_c, zi_c + zo_c];
            let ch = (xi_c * hv[0] + zi_c * hv[1]) / (hv[0] * hv[0] + hv[1] * hv[1]).sqrt();
            let (rs_in, rp_in) = common::fresnel_sp(wi[2], nc);
            let (rs_b, rp_b) = common::fresnel_sp(ch, eb / nc);
            let (rs_o, rp_o) = common::fresnel_sp(wo[2], nc);
            let s = (1.0 - rs_in) * rs_b * (1.0 - rs_o);
            let p = (1.0 - rp_in) * rp_b * (1.0 - rp_o);
            let (rs_t, rp_t) = if m == 0 {
                common::fresnel_sp(wi[2], nc)
            } else {
                (0.0, 0.0)
            };
            let m00 = 0.5 * (s + p) * e + 0.5 * (rs_t + rp_t);
            let m01 = 0.5 * (s - p) * e + 0.5 * (rs_t - rp_t);
            let mut c = coated(8, gr, lam, nc, wo);
            c.mn = (m, 0);
            c.x7 = wi;
            c.fresnel = [eb, 0.0];
            cases.push(c);
            want.push((m00, m01));
        }
    }
    assert!(cases.len() >= 20);
    let out = run(&cases);
    let mut e = Err::new("coated in-plane M vs f64 model");
    for (k, (o, &(m00, m01))) in out.iter().zip(&want).enumerate() {
        e.check(
            &format!("case {k} M00"),
            o[0][0] as f64,
            m00,
            2e-5 * m00.max(1e-3).max(1.0),
        );
        // M(0, 1) is column 1, row 0; its sign follows the §1.4 s-axis choice.
        e.check(&format!("case {k} |M01|"), (o[1][0] as f64).abs(), m01.abs(), 2e-5);
    }
    e.report();
}

/// Energy bound of the coated grating (single-pass model): R_top ≤ Σ_lobes M₀₀ ≤ 1 from every
/// ω_i, finite also when only the (0, 0) order propagates (Λ < λ/n_c) and at grazing incidence.
#[test]
fn coated_energy_bound() {
    let mut cases = Vec::new();
    let mut tops = Vec::new();
    let grs = [
        grating1(axis(0.0, 1.6, 0.1, SINUS, 0.5)),
        grating1(axis(20.0, 1.6, 0.4, RECT, 0.4)),
        grating1(axis(0.0, 3.0, 0.3, SAW_RISE, 0.5)),
        grating1(axis(0.0, 0.2, 0.1, SINUS, 0.5)),
    ];
    for &gr in &grs {
        for nc in [1.0, 1.58, 2.2] {
            for base_eta in [[1.2, 7.0], [0.01, 30.0], [1.5, 0.0]] {
                for lam in [400.0, 550.0, 700.0] {
                    for (th, ph) in [
                        (0.0, 0.0),
                        (20.0, 37.0),
                        (45.0, 90.0),
                        (70.0, 0.0),
                        (85.0, 120.0),
                        (89.9, 10.0),
                    ] {
                        let wi = dir(th, ph);
                        let mut c = coated(8, gr, lam, nc, [0.0, 0.0, 1.0]);
                        c.x7 = wi;
                        c.fresnel = base_eta;
                        cases.push(c);
                        let (rs, rp) = common::fresnel_sp(wi[2], nc);
                        tops.push(0.5 * (rs + rp));
                    }
                }
            }
        }
    }
    let out = run(&cases);
    let (mut lo, mut hi) = (f64::MAX, 0.0f64);
    for (k, (o, &top)) in out.iter().zip(&tops).enumerate() {
        let a = o[4][0] as f64;
        assert!(a.is_finite(), "case {k}: albedo {a}");
        assert!(a <= 1.0 + 1e-5, "case {k}: albedo {a} > 1");
        assert!(a >= top - 1e-6, "case {k}: albedo {a} < R_top {top}");
        lo = lo.min(a);
        hi = hi.max(a);
    }
    println!("coated albedo over {} cases: [{lo:.5}, {hi:.5}]", cases.len());
}

/// Chi-square of the coated backward sampler against its pmf (and every sample lands on the air
/// grating equation with a finite, positive lobe value).
#[test]
fn coated_order_sampler_chi_square() {
    let configs: Vec<(&str, Grating, f64, [f64; 3])> = vec![
        (
            "coated sinus θ_o=30°",
            grating1(axis(0.0, 1.6, 0.1, SINUS, 0.5)),
            1.58,
            dir(30.0, 0.0),
        ),
        (
            "coated rect conical",
            grating1(axis(30.0, 2.2, 0.2, RECT, 0.3)),
            1.58,
            dir(40.0, 100.0),
        ),
        (
            "coated saw normal",
            grating1(axis(0.0, 1.2, 0.3, SAW_RISE, 0.5)),
            2.0,
            dir(0.0, 0.0),
        ),
    ];
    const N: usize = 20000;
    const M: i32 = 10;
    let mut seed = 0x2545f4914f6cdd1du64;
    let mut cases = Vec::new();
    for &(_, gr, nc, wo) in &configs {
        for _ in 0..N {
            let mut c = coated(7, gr, 550.0, nc, wo);
            c.u = xorshift(&mut seed);
            cases.push(c);
        }
        for m in -M..=M {
            let mut c = coated(7, gr, 550.0, nc, wo);
            c.mn = (m, 0);
            cases.push(c);
        }
    }
    let out = run(&cases);
    let alpha = chi_square::sidak(0.01, configs.len());
    let per = N + (2 * M + 1) as usize;
    let mut e = Err::new("coated sampled directions");
    for (ci, &(name, gr, _, wo)) in configs.iter().enumerate() {
        let o = &out[ci * per..(ci + 1) * per];
        let pmf: Vec<f64> = o[N..].iter().map(|x| x[0][3] as f64).collect();
        let total: f64 = pmf.iter().sum();
        assert!((total - 1.0).abs() < 1e-5, "{name}: Σ pmf = {total}");
        let mut obs = vec![0.0; pmf.len()];
        for s in &o[..N] {
            assert_eq!(s[1][3], 1.0, "{name}: sampling failed");
            let m = s[1][0] as i32;
            let j = (m + M) as usize;
            obs[j] += 1.0;
            assert!(
                (s[1][2] as f64 - pmf[j]).abs() < 1e-5,
                "{name}: sampler pmf {} vs {}",
                s[1][2],
                pmf[j]
            );
            assert!(s[2][3] > 0.0 && s[2][3].is_finite(), "{name}: lobe M00 {}", s[2][3]);
            for k in 0..2 {
                let want = -wo[k] + m as f64 * 0.55 / gr.a1.period * gr.a1.g[k];
                e.check(&format!("{name} m {m} ω_i[{k}]"), s[2][k] as f64, want, 2e-5);
            }
        }
        let exp: Vec<f64> = pmf.iter().map(|p| p * N as f64).collect();
        let r = chi_square::pearson(&obs, &exp, 5.0).unwrap_or_else(|e| panic!("{name}: {e}"));
        println!(
            "chi-square {name}: χ² = {:.2}, dof = {}, p = {:.4}",
            r.statistic, r.dof, r.p_value
        );
        assert!(r.p_value > alpha, "{name}: p = {} < {alpha}", r.p_value);
    }
    e.report();
}
