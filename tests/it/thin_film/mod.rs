//! Thin film / multilayer stack (glsl/bsdf/thin_film.glsl through glsl/tests/thin_film.comp)
//! against the oracle `shared/oracles/thin_film_multilayer.py` (docs/PHYSICS.md §6.5).
//!
//! * Sections A–D: the oracle's tables are read from `tests/data/thin_film_multilayer.txt`, a
//!   verbatim copy of `shared/oracles/expected/thin_film_multilayer.txt` (printed to 6 decimals).
//!   E–G: the few printed values are copied below, each naming its section.
//! * Every GPU value is also compared with the f64 reference of `glint::bsdf_tables::thin_film`
//!   (the §6.5 matrix product, which reproduces the printed tables to their rounding), evaluated
//!   at the f32-rounded inputs the GPU sees, so that the float32 error itself is measured.
//! * Tolerances: the oracle states abs 1e-5 on R, T for single films and 1e-4 for stacks up to
//!   ~20 layers in float32, and 2e-5 on the amplitudes r, t of the Airy recursion (§G). The
//!   comparisons with the printed tables add their rounding (5e-7). The measured errors are
//!   printed (run with --nocapture) and are far below these bounds.
mod pc;
mod render;
mod thickness_texture;
use crate::common;
use glint::bsdf_tables::thin_film::{
    pack_stack, pc_cross, pc_film_orders, stack_rt_cos, FilmLayer, FilmStack, Pol, StackRt, C64, NO_SPECTRUM,
};
use glint::gpu::{Buffer, KernelSet};
use glint::layout::{B, SPECTRUM_SAMPLES};

type V4 = [f32; 4];
type Case = [V4; 4];
type Out = [V4; 12];
type M4 = [[f64; 4]; 4];

/// Constant spectra (one per distinct value) followed by the packed stacks.
struct Spectra {
    data: Vec<f32>,
    values: Vec<f32>,
    count: u32,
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
            count: values.len() as u32,
        }
    }
    fn id(&self, v: f32) -> u32 {
        self.values
            .iter()
            .position(|&x| x == v)
            .unwrap_or_else(|| panic!("no spectrum {v}")) as u32
    }
    /// Appends a stack; `n`: [ambient, layers…, substrate] (the ambient entry is the caller's η₀
    /// and not packed), `d`: thicknesses (nm) of the same entries.
    fn stack(&mut self, n: &[C64], d: &[f64]) -> u32 {
        let idx = |c: C64| {
            (
                self.id(c.re as f32),
                if c.im == 0.0 { NO_SPECTRUM } else { self.id(c.im as f32) },
            )
        };
        let last = n.len() - 1;
        let layers = (1..last)
            .map(|j| {
                let (ni, ki) = idx(n[j]);
                FilmLayer {
                    thickness_nm: d[j] as f32,
                    n: ni,
                    k: ki,
                }
            })
            .collect();
        let (sn, sk) = idx(n[last]);
        assert!(self.data.len() >= self.count as usize * SPECTRUM_SAMPLES as usize);
        let off = self.data.len() as u32;
        self.data.extend(pack_stack(&FilmStack {
            layers,
            substrate_n: sn,
            substrate_k: sk,
        }));
        off
    }
}

fn run(spectra: &[f32], cases: &[Case]) -> Vec<Out> {
    let ctx = common::context();
    let mut ks = KernelSet::new(&ctx).unwrap();
    let n = cases.len();
    let spec = Buffer::with_data(&ctx, "film spectra", bytemuck::cast_slice(spectra)).unwrap();
    let flat = common::kernel::run_kernel(
        &ctx,
        &mut ks,
        "tests_thin_film",
        &[(B::Spectra, &spec)],
        cases,
        n,
        n * 12,
    );
    flat.chunks(12).map(|c| c.try_into().unwrap()).collect()
}

fn amp_case(off: u32, lambda: f64, cos_i: f64, eta0: f64, from_substrate: bool) -> Case {
    [
        [0.0, f32::from_bits(off), lambda as f32, cos_i as f32],
        [eta0 as f32, if from_substrate { 1.0 } else { 0.0 }, 0.0, 0.0],
        [0.0; 4],
        [0.0; 4],
    ]
}
fn pc_case(off: u32, lambda: f64, cos_i: f64, eta0: f64, mu1: f64, nord: u32) -> Case {
    [
        [1.0, f32::from_bits(off), lambda as f32, cos_i as f32],
        [eta0 as f32, 0.0, mu1 as f32, nord as f32],
        [0.0; 4],
        [0.0; 4],
    ]
}
fn bare_case(cos_i: f64, eta0: f64, eta: C64) -> Case {
    [
        [2.0, 0.0, 550.0, cos_i as f32],
        [eta0 as f32, 0.0, 0.0, 0.0],
        [eta.re as f32, eta.im as f32, 0.0, 0.0],
        [0.0; 4],
    ]
}

/// GPU film_amplitudes output.
struct Amp {
    rs: C64,
    rp: C64,
    ts: C64,
    tp: C64,
    big_ts: f64,
    big_tp: f64,
    mr: M4,
    mt: M4,
}
fn c(v: V4, hi: bool) -> C64 {
    if hi {
        C64::new(v[2] as f64, v[3] as f64)
    } else {
        C64::new(v[0] as f64, v[1] as f64)
    }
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
fn amp(o: &Out) -> Amp {
    Amp {
        rs: c(o[0], false),
        rp: c(o[0], true),
        ts: c(o[1], false),
        tp: c(o[1], true),
        big_ts: o[2][0] as f64,
        big_tp: o[2][1] as f64,
        mr: mat(o, 4),
        mt: mat(o, 8),
    }
}
fn finite(o: &Out) -> bool {
    o.iter().flatten().all(|x| x.is_finite())
}
/// M(a_s, a_p) of docs/PHYSICS.md §3.2 in f64.
fn mueller(a_s: C64, a_p: C64) -> M4 {
    let (s2, p2) = (a_s.norm2(), a_p.norm2());
    let (a, b) = (0.5 * (s2 + p2), 0.5 * (s2 - p2));
    let sp = a_s * a_p.conj();
    [
        [a, b, 0.0, 0.0],
        [b, a, 0.0, 0.0],
        [0.0, 0.0, sp.re, sp.im],
        [0.0, 0.0, -sp.im, sp.re],
    ]
}
fn mat_err(a: &M4, b: &M4) -> f64 {
    let mut e: f64 = 0.0;
    for r in 0..4 {
        for k in 0..4 {
            e = e.max((a[r][k] - b[r][k]).abs());
        }
    }
    e
}
fn r32(x: f64) -> f64 {
    x as f32 as f64
}
fn c32(x: C64) -> C64 {
    C64::new(r32(x.re), r32(x.im))
}
/// The f64 reference at the f32-rounded inputs the GPU receives.
fn reference(pol: Pol, n: &[C64], d: &[f64], cos_i: f64, lambda: f64) -> StackRt {
    let n: Vec<C64> = n.iter().map(|&x| c32(x)).collect();
    let d: Vec<f64> = d.iter().map(|&x| r32(x)).collect();
    stack_rt_cos(pol, &n, &d, r32(cos_i), r32(lambda))
}

/// Running maximum of an error, with the bound it must stay under.
struct Stat {
    name: String,
    max: f64,
    tol: f64,
}
impl Stat {
    fn new(name: &str, tol: f64) -> Stat {
        Stat {
            name: name.to_string(),
            max: 0.0,
            tol,
        }
    }
    fn add(&mut self, what: &str, got: f64, want: f64) {
        let e = (got - want).abs();
        assert!(
            e <= self.tol && got.is_finite(),
            "{}: {what}: got {got:.8}, want {want:.8} (|diff| {e:.2e} > {:.1e})",
            self.name,
            self.tol
        );
        self.max = self.max.max(e);
    }
    fn addc(&mut self, what: &str, got: C64, want: C64) {
        self.add(&format!("{what} (|Δ| complex)"), (got - want).abs(), 0.0);
    }
    fn report(&self) {
        println!("{:<58} max err {:.2e} (bound {:.0e})", self.name, self.max, self.tol);
    }
}

/// Rows (λ, θ, Rs, Rp, R_unp, Ts, Tp) of section `letter` of the oracle's output.
fn oracle_table(letter: char) -> Vec<[f64; 7]> {
    let text = include_str!("../../data/thin_film_multilayer.txt");
    let mut rows = Vec::new();
    let mut inside = false;
    for line in text.lines() {
        if let Some(rest) = line.strip_prefix("== ") {
            inside = rest.starts_with(letter);
            continue;
        }
        if !inside {
            continue;
        }
        let v: Vec<f64> = line.split_whitespace().filter_map(|w| w.parse().ok()).collect();
        if v.len() == 7 && line.split_whitespace().count() == 7 {
            rows.push(v.try_into().unwrap());
        }
    }
    assert!(!rows.is_empty(), "section {letter} not found");
    rows
}

fn re(x: f64) -> C64 {
    C64::real(x)
}
fn cosd(deg: f64) -> f64 {
    deg.to_radians().cos()
}

struct Stack {
    n: Vec<C64>,
    d: Vec<f64>,
    off: u32,
}

#[test]
fn thin_film_against_oracle() {
    let (nh, nl) = (2.35, 1.46);
    let gold = C64::new(0.2917, 2.3914);
    let oxide = C64::new(2.0, 0.05);
    let mut sp = Spectra::new(&[
        1.0, 1.33, 1.38, 1.52, 2.35, 1.46, 2.0, 0.05, 0.2917, 2.3914, 1.5, 1.2, 0.3, 3.5, 0.0,
    ]);
    let mk = |sp: &mut Spectra, n: Vec<C64>, d: Vec<f64>| {
        let off = sp.stack(&n, &d);
        Stack { n, d, off }
    };
    // Oracle stacks (d entries of ambient and substrate are ignored).
    let soap = mk(&mut sp, vec![re(1.0), re(1.33), re(1.0)], vec![0.0, 300.0, 0.0]);
    let ar = mk(
        &mut sp,
        vec![re(1.0), re(1.38), re(1.52)],
        vec![0.0, 550.0 / 4.0 / 1.38, 0.0],
    );
    let gold_ox = mk(&mut sp, vec![re(1.0), oxide, gold], vec![0.0, 120.0, 0.0]);
    let bragg_n = |pairs: usize| {
        let mut n = vec![re(1.0)];
        let mut d = vec![0.0];
        for _ in 0..pairs {
            n.extend([re(nh), re(nl)]);
            d.extend([550.0 / 4.0 / nh, 550.0 / 4.0 / nl]);
        }
        n.push(re(1.52));
        d.push(0.0);
        (n, d)
    };
    let (bn, bd) = bragg_n(8);
    let bragg = mk(&mut sp, bn, bd);
    let ftir: Vec<Stack> = [200.0, 1000.0, 10000.0]
        .iter()
        .map(|&g| mk(&mut sp, vec![re(1.5), re(1.0), re(1.5)], vec![0.0, g, 0.0]))
        .collect();
    // Extra stacks: zero thickness, bare interface, 32 layers (lossless and absorbing), TIR inside.
    let zero_ar = mk(&mut sp, vec![re(1.0), re(1.38), re(1.52)], vec![0.0, 0.0, 0.0]);
    let bare_glass = mk(&mut sp, vec![re(1.0), re(1.52)], vec![0.0, 0.0]);
    let zero_on_gold = mk(&mut sp, vec![re(1.0), oxide, re(2.35), gold], vec![0.0, 0.0, 0.0, 0.0]);
    let bare_gold = mk(&mut sp, vec![re(1.0), gold], vec![0.0, 0.0]);
    let zero32 = {
        let (n, mut d) = bragg_n(16);
        d.iter_mut().for_each(|x| *x = 0.0);
        mk(&mut sp, n, d)
    };
    let (bn, bd) = bragg_n(16);
    let bragg32 = mk(&mut sp, bn, bd);
    let mixed32 = {
        let mats = [
            re(2.35),
            oxide,
            re(1.2),
            re(1.46),
            C64::new(0.3, 3.5),
            re(1.0),
            re(1.38),
            re(2.0),
        ];
        let mut n = vec![re(1.0)];
        let mut d = vec![0.0];
        for j in 0..32 {
            n.push(mats[j % mats.len()]);
            d.push(if j % 8 == 4 {
                15.0
            } else {
                40.0 + 23.0 * ((j * 7) % 11) as f64
            });
        }
        n.push(gold);
        d.push(0.0);
        mk(&mut sp, n, d)
    };
    let mixed32_lossless = {
        let mats = [re(2.35), re(1.2), re(1.46), re(1.0), re(1.38), re(2.0)];
        let mut n = vec![re(1.0)];
        let mut d = vec![0.0];
        for j in 0..32 {
            n.push(mats[j % mats.len()]);
            d.push(30.0 + 37.0 * ((j * 5) % 13) as f64);
        }
        n.push(re(1.52));
        d.push(0.0);
        mk(&mut sp, n, d)
    };
    // TIR inside a film: glass ambient, a low-index film (evanescent past 53.1°) between glass
    // and a high-index layer, on glass.
    let tir_film = mk(
        &mut sp,
        vec![re(1.5), re(2.35), re(1.2), re(1.5)],
        vec![0.0, 80.0, 300.0, 0.0],
    );

    // ---- cases ----
    let mut cases: Vec<Case> = Vec::new();
    let push = |cs: &mut Vec<Case>, c: Case| {
        cs.push(c);
        cs.len() - 1
    };
    struct Row {
        stack: usize,
        row: [f64; 7],
        idx: usize,
    }
    let tables = [('A', &soap), ('B', &ar), ('C', &gold_ox), ('D', &bragg)];
    let mut rows = Vec::new();
    for (si, (letter, st)) in tables.iter().enumerate() {
        for row in oracle_table(*letter) {
            let idx = push(&mut cases, amp_case(st.off, row[0], cosd(row[1]), 1.0, false));
            rows.push(Row { stack: si, row, idx });
        }
    }
    // E: Airy, soap film, 550 nm.
    let e_idx: Vec<usize> = [0.0, 30.0, 60.0]
        .iter()
        .map(|&th| push(&mut cases, amp_case(soap.off, 550.0, cosd(th), 1.0, false)))
        .collect();
    // F: partially coherent, soap film, 550 nm, 45°.
    let mus = [1.0, 0.9, 0.5, 0.1, 0.0];
    let f_idx: Vec<usize> = mus
        .iter()
        .map(|&mu| push(&mut cases, pc_case(soap.off, 550.0, cosd(45.0), 1.0, mu, 16)))
        .collect();
    let f_airy = push(&mut cases, amp_case(soap.off, 550.0, cosd(45.0), 1.0, false));
    // PC limits at other angles / on the AR coat and the oxide film on gold.
    let mut pc_limits = Vec::new();
    for st in [&soap, &ar, &gold_ox] {
        for th in [0.0, 30.0, 70.0] {
            for lam in [450.0, 600.0] {
                let a = push(&mut cases, amp_case(st.off, lam, cosd(th), 1.0, false));
                let p1 = push(&mut cases, pc_case(st.off, lam, cosd(th), 1.0, 1.0, 16));
                let p0 = push(&mut cases, pc_case(st.off, lam, cosd(th), 1.0, 0.0, 16));
                pc_limits.push((st, th, lam, a, p1, p0));
            }
        }
    }
    // G: Airy recursion in float32 vs TMM; FTIR.
    let g_idx = [
        push(&mut cases, amp_case(bragg.off, 550.0, cosd(40.0), 1.0, false)),
        push(&mut cases, amp_case(gold_ox.off, 550.0, cosd(45.0), 1.0, false)),
    ];
    let ftir_idx: Vec<usize> = ftir
        .iter()
        .map(|st| push(&mut cases, amp_case(st.off, 550.0, cosd(60.0), 1.5, false)))
        .collect();
    // Zero thickness vs bare, and vs fresnel.glsl.
    let mut zero = Vec::new();
    for th in [0.0, 20.0, 45.0, 70.0, 85.0, 89.9] {
        for (z, b, eta) in [
            (&zero_ar, &bare_glass, re(1.52)),
            (&zero_on_gold, &bare_gold, gold),
            (&zero32, &bare_glass, re(1.52)),
        ] {
            let iz = push(&mut cases, amp_case(z.off, 550.0, cosd(th), 1.0, false));
            let ib = push(&mut cases, amp_case(b.off, 550.0, cosd(th), 1.0, false));
            let iff = push(&mut cases, bare_case(cosd(th), 1.0, eta));
            zero.push((th, iz, ib, iff, b));
        }
    }
    // 32-layer stacks, TIR film, reverse direction, grazing: vs the f64 reference.
    let mut general = Vec::new();
    for (st, eta0, rev, tol_name) in [
        (&bragg32, 1.0, false, "32-layer Bragg (HL)^16"),
        (&mixed32, 1.0, false, "32-layer mixed absorbing stack on gold"),
        (&mixed32_lossless, 1.0, false, "32-layer mixed lossless stack on glass"),
        (&tir_film, 1.5, false, "TIR inside a film (glass | 2.35 | 1.2 | glass)"),
        (&ar, 1.0, true, "reverse: AR coat seen from the glass"),
        (&bragg, 1.0, true, "reverse: Bragg (HL)^8 seen from the glass"),
        (&soap, 1.0, true, "reverse: soap film"),
    ] {
        for th in [0.0, 25.0, 40.0, 50.0, 60.0, 75.0, 88.0] {
            for lam in [400.0, 480.0, 550.0, 633.0, 780.0] {
                let i = push(&mut cases, amp_case(st.off, lam, cosd(th), eta0, rev));
                general.push((tol_name, st, eta0, rev, th, lam, i));
            }
        }
    }
    let all_stacks = [
        &soap,
        &ar,
        &gold_ox,
        &bragg,
        &ftir[0],
        &ftir[1],
        &ftir[2],
        &bragg32,
        &mixed32,
        &mixed32_lossless,
        &tir_film,
    ];
    let mut grazing = Vec::new();
    for st in all_stacks {
        let eta0 = st.n[0].re;
        for ci in [0.0, 1e-7, 1e-4, 1e-2] {
            for rev in [false, true] {
                if rev && st.n.last().unwrap().im != 0.0 {
                    continue;
                }
                let i = push(&mut cases, amp_case(st.off, 550.0, ci, eta0, rev));
                grazing.push((st, eta0, rev, ci, i));
            }
        }
    }

    let t0 = std::time::Instant::now();
    let out = run(&sp.data, &cases);
    println!(
        "{} cases on the GPU in {:.2} s (incl. context and kernel)",
        cases.len(),
        t0.elapsed().as_secs_f64()
    );
    common::assert_no_validation_errors();
    for (i, o) in out.iter().enumerate() {
        assert!(finite(o), "case {i}: non-finite output {o:?}");
    }

    // ---- A–D: tables ----
    let names = [
        "A soap film",
        "B MgF2 AR coat",
        "C absorbing oxide on gold",
        "D Bragg (HL)^8",
    ];
    let stacks = [&soap, &ar, &gold_ox, &bragg];
    for si in 0..4 {
        let single = si < 3;
        let printed_tol = if single { 1e-5 } else { 1e-4 };
        let mut e_print = Stat::new(
            &format!("{} vs printed table (R_s,R_p,R,T_s,T_p)", names[si]),
            printed_tol,
        );
        let mut e_ref = Stat::new(
            &format!("{} vs f64 TMM (R, T)", names[si]),
            if single { 2e-6 } else { 2e-5 },
        );
        let mut e_cpu = Stat::new(&format!("{} f64 TMM vs printed table", names[si]), 6e-7);
        let mut e_energy = Stat::new(&format!("{} energy R + T = 1", names[si]), 1e-5);
        let mut e_mr = Stat::new(
            &format!("{} M_R, M_T vs f64 Mueller", names[si]),
            if single { 2e-6 } else { 2e-5 },
        );
        let st = stacks[si];
        for r in rows.iter().filter(|r| r.stack == si) {
            let a = amp(&out[r.idx]);
            let [lam, th, rs, rp, ru, ts, tp] = r.row;
            let (gs, gp) = (a.rs.norm2(), a.rp.norm2());
            let what = format!("λ {lam} θ {th}");
            e_print.add(&format!("{what} Rs"), gs, rs);
            e_print.add(&format!("{what} Rp"), gp, rp);
            e_print.add(&format!("{what} R"), 0.5 * (gs + gp), ru);
            e_print.add(&format!("{what} Ts"), a.big_ts, ts);
            e_print.add(&format!("{what} Tp"), a.big_tp, tp);
            let exact_s = stack_rt_cos(Pol::S, &st.n, &st.d, cosd(th), lam);
            let exact_p = stack_rt_cos(Pol::P, &st.n, &st.d, cosd(th), lam);
            e_cpu.add(&format!("{what} Rs"), exact_s.big_r, rs);
            e_cpu.add(&format!("{what} Rp"), exact_p.big_r, rp);
            e_cpu.add(&format!("{what} Ts"), exact_s.big_t, ts);
            e_cpu.add(&format!("{what} Tp"), exact_p.big_t, tp);
            let s = reference(Pol::S, &st.n, &st.d, cosd(th), lam);
            let p = reference(Pol::P, &st.n, &st.d, cosd(th), lam);
            e_ref.add(&format!("{what} Rs"), gs, s.big_r);
            e_ref.add(&format!("{what} Rp"), gp, p.big_r);
            e_ref.add(&format!("{what} Ts"), a.big_ts, s.big_t);
            e_ref.add(&format!("{what} Tp"), a.big_tp, p.big_t);
            e_mr.add(&format!("{what} M_R"), mat_err(&a.mr, &mueller(s.r, p.r)), 0.0);
            let eta_sub = st.n.last().unwrap().re;
            if st.n.last().unwrap().im == 0.0 {
                let ratio2 = eta_sub * eta_sub;
                let ft = |x: StackRt| x.t * (x.big_t / x.t.norm2()).sqrt();
                let want = mueller(ft(s), ft(p)).map(|row| row.map(|v| v * ratio2));
                e_mr.add(&format!("{what} M_T"), mat_err(&a.mt, &want), 0.0);
                e_energy.add(&format!("{what} s"), gs + a.big_ts, 1.0);
                e_energy.add(&format!("{what} p"), gp + a.big_tp, 1.0);
                // M₀₀ of M_R + M_T/(η_t/η_i)² is the unpolarized R + T.
                e_energy.add(&format!("{what} M00"), a.mr[0][0] + a.mt[0][0] / ratio2, 1.0);
            }
        }
        e_print.report();
        e_cpu.report();
        e_ref.report();
        e_mr.report();
        if st.n.last().unwrap().im == 0.0 {
            e_energy.report();
        }
    }

    // ---- E: Airy vs TMM (soap film, 550 nm); printed r_airy and |r|² ----
    const E_AIRY: [(f64, [f64; 2], [f64; 2]); 3] = [
        (0.0, [-0.271633, 0.040567], [0.271633, -0.040567]),
        (30.0, [-0.271082, 0.135575], [0.168678, -0.087586]),
        (60.0, [-0.088503, 0.214000], [-0.013035, 0.039277]),
    ];
    let mut e_e = Stat::new("E Airy r (s, p) vs printed r_airy", 1e-5);
    let mut e_e2 = Stat::new("E Airy r (s, p) vs f64 TMM", 2e-6);
    for (k, (th, rs, rp)) in E_AIRY.iter().enumerate() {
        let a = amp(&out[e_idx[k]]);
        e_e.addc(&format!("θ {th} r_s"), a.rs, C64::new(rs[0], rs[1]));
        e_e.addc(&format!("θ {th} r_p"), a.rp, C64::new(rp[0], rp[1]));
        e_e2.addc(
            &format!("θ {th} r_s"),
            a.rs,
            reference(Pol::S, &soap.n, &soap.d, cosd(*th), 550.0).r,
        );
        e_e2.addc(
            &format!("θ {th} r_p"),
            a.rp,
            reference(Pol::P, &soap.n, &soap.d, cosd(*th), 550.0).r,
        );
    }
    e_e.report();
    e_e2.report();

    // ---- F: partially-coherent single film ----
    const F_S: [f64; 5] = [0.091779, 0.091340, 0.093472, 0.098166, 0.099414];
    const F_P: [f64; 5] = [0.004751, 0.004818, 0.005098, 0.005385, 0.005457];
    let mut e_f = Stat::new("F M_pc R_s, R_p(μ₁) vs printed", 1e-5);
    let mut e_f2 = Stat::new("F M_pc (all elements) vs f64 order sum", 2e-6);
    let orders = |st: &Stack, pol, cos0: f64, lam: f64| {
        pc_film_orders(
            pol,
            r32(st.n[0].re),
            c32(st.n[1]),
            c32(st.n[2]),
            r32(st.d[1]),
            r32(cos0),
            r32(lam),
            16,
        )
    };
    let pc_ref = |st: &Stack, cos0: f64, lam: f64, mu: f64| {
        let (s, p) = (orders(st, Pol::S, cos0, lam), orders(st, Pol::P, cos0, lam));
        let (xss, xpp, xsp) = (pc_cross(&s, &s, mu).re, pc_cross(&p, &p, mu).re, pc_cross(&s, &p, mu));
        let (a, b) = (0.5 * (xss + xpp), 0.5 * (xss - xpp));
        [
            [a, b, 0.0, 0.0],
            [b, a, 0.0, 0.0],
            [0.0, 0.0, xsp.re, xsp.im],
            [0.0, 0.0, -xsp.im, xsp.re],
        ]
    };
    for (k, &mu) in mus.iter().enumerate() {
        let m = mat(&out[f_idx[k]], 4);
        e_f.add(&format!("μ₁ {mu} R_s"), m[0][0] + m[0][1], F_S[k]);
        e_f.add(&format!("μ₁ {mu} R_p"), m[0][0] - m[0][1], F_P[k]);
        e_f2.add(
            &format!("μ₁ {mu}"),
            mat_err(&m, &pc_ref(&soap, cosd(45.0), 550.0, r32(mu))),
            0.0,
        );
    }
    // μ₁ = 1: Airy (M(r_s, r_p) of film_amplitudes); μ₁ = 0: the incoherent slab.
    // f32 sums of 17² order products; the oracle's single-film bound.
    let mut e_lim = Stat::new("F M_pc(μ₁=1) = M_R Airy; M_pc(μ₁=0) = incoherent slab", 1e-5);
    let airy = amp(&out[f_airy]);
    e_lim.add(
        "soap 45° μ₁=1 vs GPU Airy",
        mat_err(&mat(&out[f_idx[0]], 4), &airy.mr),
        0.0,
    );
    let slab = |st: &Stack, pol, cos0: f64, lam: f64| {
        let n0 = re(r32(st.n[0].re));
        let (n1, n2) = (c32(st.n[1]), c32(st.n[2]));
        let cos0 = r32(cos0);
        let s = n0.re * (1.0 - cos0 * cos0).sqrt();
        let q0 = re(n0.re * cos0);
        let (q1, q2) = (
            glint::bsdf_tables::thin_film::kz_forward(n1, s),
            glint::bsdf_tables::thin_film::kz_forward(n2, s),
        );
        use glint::bsdf_tables::thin_film::interface;
        let (r01, t01) = interface(pol, n0, n1, q0, q1);
        let (r10, t10) = interface(pol, n1, n0, q1, q0);
        let (r12, _) = interface(pol, n1, n2, q1, q2);
        // Incoherent slab with the film's absorption per round trip |e^{2iβ}|² (1 if lossless).
        let att = (C64::new(0.0, 2.0) * q1 * (2.0 * std::f64::consts::PI / r32(lam) * r32(st.d[1])))
            .exp()
            .norm2();
        r01.norm2() + t01.norm2() * t10.norm2() * r12.norm2() * att / (1.0 - r10.norm2() * r12.norm2() * att)
    };
    for &(st, th, lam, a, p1, p0) in &pc_limits {
        let m1 = mat(&out[p1], 4);
        let m0 = mat(&out[p0], 4);
        e_lim.add(
            &format!("{:?} θ {th} λ {lam} μ₁=1", st.n),
            mat_err(&m1, &amp(&out[a]).mr),
            0.0,
        );
        let (rs, rp) = (slab(st, Pol::S, cosd(th), lam), slab(st, Pol::P, cosd(th), lam));
        e_lim.add(&format!("θ {th} λ {lam} μ₁=0 R_s"), m0[0][0] + m0[0][1], rs);
        e_lim.add(&format!("θ {th} λ {lam} μ₁=0 R_p"), m0[0][0] - m0[0][1], rp);
        // X_sp at μ₁ = 0 is Σ a_m^s conj(a_m^p) (no cross-order terms).
        let (s, p) = (orders(st, Pol::S, cosd(th), lam), orders(st, Pol::P, cosd(th), lam));
        e_lim.add(&format!("θ {th} λ {lam} μ₁=0 M22"), m0[2][2], pc_cross(&s, &p, 0.0).re);
    }
    // Printed lateral shift and μ₁ of three bundles: μ₁ = exp(−½ v² Θ⁻¹_pp).
    let shift = out[f_idx[0]][0][0] as f64;
    let mut e_sh = Stat::new("F lateral shift (µm) and μ₁ vs printed", 1e-4);
    e_sh.add("shift", shift, 0.2663);
    for (omega, mu1) in [(6.8e-5, 0.999992), (1e-3, 0.999883), (2.5e-2, 0.997073)] {
        let inv = omega / (0.55f64 * 0.55);
        e_sh.add(&format!("μ₁ Ω {omega}"), (-0.5 * shift * shift * inv).exp(), mu1);
    }
    e_f.report();
    e_f2.report();
    e_lim.report();
    e_sh.report();

    // ---- G: float32 recursion vs TMM, and FTIR ----
    let mut e_g = Stat::new("G float32 Airy recursion r, t vs f64 TMM", 2e-5);
    for (k, (st, th)) in [(&bragg, 40.0), (&gold_ox, 45.0)].iter().enumerate() {
        let a = amp(&out[g_idx[k]]);
        let s = reference(Pol::S, &st.n, &st.d, cosd(*th), 550.0);
        let p = reference(Pol::P, &st.n, &st.d, cosd(*th), 550.0);
        e_g.addc("r_s", a.rs, s.r);
        e_g.addc("r_p", a.rp, p.r);
        e_g.addc("t_s", a.ts, s.t);
        e_g.addc("t_p", a.tp, p.t);
    }
    let mut e_ftir = Stat::new("G FTIR gap 0.2/1/10 µm |r_s| vs printed and f64, R+T=1", 1e-5);
    for (k, (st, r_abs)) in ftir.iter().zip([0.956174, 1.0, 1.0]).enumerate() {
        let a = amp(&out[ftir_idx[k]]);
        e_ftir.add("|r_s| printed", a.rs.abs(), r_abs);
        let s = reference(Pol::S, &st.n, &st.d, cosd(60.0), 550.0);
        let p = reference(Pol::P, &st.n, &st.d, cosd(60.0), 550.0);
        assert!(s.r.abs().is_finite(), "f64 reference overflowed");
        e_ftir.addc("r_s", a.rs, s.r);
        e_ftir.addc("r_p", a.rp, p.r);
        e_ftir.add("R_s + T_s", a.rs.norm2() + a.big_ts, 1.0);
        e_ftir.add("R_p + T_p", a.rp.norm2() + a.big_tp, 1.0);
        e_ftir.add("T_s vs f64", a.big_ts, s.big_t);
    }
    e_g.report();
    e_ftir.report();

    // ---- zero thickness = bare interface ----
    let mut e_zero = Stat::new("zero-thickness layers = bare stack (exact)", 0.0);
    // Equivalent formulas (q-based here, relative η and c_t in fresnel.glsl): a few f32 ulps.
    let mut e_zf = Stat::new("bare stack vs fresnel.glsl fresnel_amplitudes", 3e-7);
    for &(th, iz, ib, iff, _) in &zero {
        let (z, b, f) = (&out[iz], &out[ib], &out[iff]);
        for k in 0..12 {
            for l in 0..4 {
                e_zero.add(&format!("θ {th} o[{k}][{l}]"), z[k][l] as f64, b[k][l] as f64);
            }
        }
        for k in 0..2 {
            for l in 0..4 {
                e_zf.add(&format!("θ {th} o[{k}][{l}]"), b[k][l] as f64, f[k][l] as f64);
            }
        }
    }
    e_zero.report();
    e_zf.report();

    // ---- 32 layers, TIR film, reverse direction ----
    let mut groups: Vec<(&str, Stat, Stat)> = Vec::new();
    for (name, st, eta0, rev, th, lam, i) in &general {
        if !groups.iter().any(|g| g.0 == *name) {
            // The oracle's float32 bounds: 1e-5 for single films, 1e-4 for stacks.
            let tol = if st.n.len() <= 3 { 1e-5 } else { 1e-4 };
            groups.push((
                name,
                Stat::new(&format!("{name}: R, T vs f64 TMM"), tol),
                Stat::new(&format!("{name}: R + T = 1"), tol),
            ));
        }
        let g = groups.iter_mut().find(|g| g.0 == *name).unwrap();
        let mut n = st.n.clone();
        let mut d = st.d.clone();
        n[0] = re(*eta0);
        if *rev {
            n.reverse();
            d.reverse();
        }
        let a = amp(&out[*i]);
        let s = reference(Pol::S, &n, &d, cosd(*th), *lam);
        let p = reference(Pol::P, &n, &d, cosd(*th), *lam);
        let what = format!("θ {th} λ {lam}");
        g.1.add(&format!("{what} Rs"), a.rs.norm2(), s.big_r);
        g.1.add(&format!("{what} Rp"), a.rp.norm2(), p.big_r);
        g.1.add(&format!("{what} Ts"), a.big_ts, s.big_t);
        g.1.add(&format!("{what} Tp"), a.big_tp, p.big_t);
        let lossless = n.iter().all(|x| x.im == 0.0);
        if lossless {
            g.2.add(&format!("{what} s"), a.rs.norm2() + a.big_ts, 1.0);
            g.2.add(&format!("{what} p"), a.rp.norm2() + a.big_tp, 1.0);
        }
    }
    for g in &groups {
        g.1.report();
        if g.2.max > 0.0 {
            g.2.report();
        }
    }
    // Reciprocity of the lossless stacks: T from either side is the same.
    let mut e_rec = Stat::new("reciprocity T(ambient→substrate) = T(substrate→ambient)", 1e-5);
    for (_, st, _, _, th, lam, i) in general.iter().filter(|g| g.3 && g.1.n.iter().all(|x| x.im == 0.0)) {
        // Same transverse wavevector seen from the ambient: sin θ₀ = n_sub sin θ / η₀.
        let n_sub = st.n.last().unwrap().re;
        let s0 = n_sub * th.to_radians().sin() / st.n[0].re;
        if s0 >= 1.0 {
            let a = amp(&out[*i]);
            e_rec.add(&format!("TIR θ {th} λ {lam} T_s"), a.big_ts, 0.0);
            continue;
        }
        let cos0 = (1.0 - s0 * s0).sqrt();
        let fwd_s = reference(Pol::S, &st.n, &st.d, cos0, *lam);
        let a = amp(&out[*i]);
        e_rec.add(&format!("θ {th} λ {lam} T_s"), a.big_ts, fwd_s.big_t);
    }
    e_rec.report();

    // ---- grazing incidence: finite, 0 ≤ R ≤ 1, T ≥ 0 ----
    let mut e_gr = Stat::new("grazing (cos_i = 0, 1e-7, 1e-4, 1e-2): R, T vs f64 TMM", 1e-4);
    for &(st, eta0, rev, ci, i) in &grazing {
        let a = amp(&out[i]);
        for x in [a.rs.norm2(), a.rp.norm2(), a.big_ts, a.big_tp] {
            assert!((-1e-6..=1.0 + 1e-5).contains(&x), "grazing cos_i {ci}: value {x}");
        }
        if ci > 0.0 {
            let mut n = st.n.clone();
            let mut d = st.d.clone();
            n[0] = re(eta0);
            if rev {
                n.reverse();
                d.reverse();
            }
            let s = reference(Pol::S, &n, &d, ci, 550.0);
            let p = reference(Pol::P, &n, &d, ci, 550.0);
            e_gr.add(&format!("cos {ci} Rs"), a.rs.norm2(), s.big_r);
            e_gr.add(&format!("cos {ci} Rp"), a.rp.norm2(), p.big_r);
            e_gr.add(&format!("cos {ci} Ts"), a.big_ts, s.big_t);
            e_gr.add(&format!("cos {ci} Tp"), a.big_tp, p.big_t);
        } else {
            e_gr.add("cos 0 T_s", a.big_ts, 0.0);
            e_gr.add("cos 0 T_p", a.big_tp, 0.0);
        }
    }
    e_gr.report();
}

/// The ray-optics counterpart (incoherent stack, film_incoherent_powers): R + T = 1 for lossless
/// stacks from both sides at every angle; a single film equals the incoherent slab
/// R₀₁ + T₀₁T₁₀R₁₂/(1 − R₁₀R₁₂) of §6.5; an absorbing stack keeps R + T < 1.
#[test]
fn incoherent_stack_conserves_energy_and_matches_the_slab() {
    let mut sp = Spectra::new(&[1.0, 1.33, 2.3, 1.4, 1.7, 1.52, 2.0, 0.05]);
    let single = sp.stack(&[re(1.0), re(1.33), re(1.0)], &[0.0, 300.0, 0.0]);
    let three = sp.stack(
        &[re(1.0), re(2.3), re(1.4), re(1.7), re(1.0)],
        &[0.0, 120.0, 200.0, 80.0, 0.0],
    );
    let on_glass = sp.stack(&[re(1.0), re(2.3), re(1.52)], &[0.0, 90.0, 0.0]);
    let lossy = sp.stack(&[re(1.0), C64::new(2.0, 0.05), re(1.52)], &[0.0, 400.0, 0.0]);
    let mut cases = Vec::new();
    let cosines = [1.0, 0.8, 0.5, 0.2, 0.05, 1e-3];
    for &off in &[single, three, on_glass, lossy] {
        for &c in &cosines {
            for back in [false, true] {
                let mut k = amp_case(off, 550.0, c, 1.0, back);
                k[0][0] = 3.0;
                cases.push(k);
            }
        }
    }
    let out = run(&sp.data, &cases);
    let mut i = 0;
    for (si, _) in [single, three, on_glass, lossy].iter().enumerate() {
        for &c in &cosines {
            for back in [false, true] {
                let p = out[i][0];
                i += 1;
                assert!(p.iter().all(|x| x.is_finite() && *x >= 0.0 && *x <= 1.0), "{p:?}");
                let (es, ep) = (p[0] + p[2], p[1] + p[3]);
                if si < 3 {
                    // Lossless; from the glass side beyond its critical angle T = 0, R = 1.
                    assert!(
                        (es - 1.0).abs() < 2e-5 && (ep - 1.0).abs() < 2e-5,
                        "stack {si} cos {c} back {back}: {p:?}"
                    );
                } else {
                    assert!(es < 1.0 && ep < 1.0, "lossy stack: {p:?}");
                }
                if si == 0 && !back {
                    // Incoherent slab, s and p, from the f64 bare interfaces.
                    for (pol, got) in [(Pol::S, p[0]), (Pol::P, p[1])] {
                        let sin1 = (1.0 - c * c).sqrt() / 1.33;
                        let c1 = (1.0 - sin1 * sin1).sqrt();
                        let r01 = reference(pol, &[re(1.0), re(1.33)], &[0.0, 0.0], c, 550.0).big_r;
                        let r10 = reference(pol, &[re(1.33), re(1.0)], &[0.0, 0.0], c1, 550.0).big_r;
                        let want = r01 + (1.0 - r01) * (1.0 - r10) * r10 / (1.0 - r10 * r10);
                        assert!(
                            (got as f64 - want).abs() < 2e-6,
                            "slab {pol:?} cos {c}: {got} vs {want}"
                        );
                    }
                }
            }
        }
    }
    common::assert_no_validation_errors();
}
