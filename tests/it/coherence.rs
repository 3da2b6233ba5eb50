//! Bundle coherence bookkeeping on lavapipe (glsl/plt/coherence.glsl through the test kernel
//! glsl/tests/coherence.comp) against `shared/oracles/coherence.py`
//! (expected output `shared/oracles/expected/coherence.txt`, docs/PHYSICS.md §5.2–§5.5).
//! Sections of the oracle are named at each table. The oracle's float32 tolerance is 1e-4 relative.
use crate::common;
use glint::gpu::KernelSet;

type V4 = [f32; 4];
type Case = [V4; 4];
type V3 = [f64; 3];

fn run(cases: &[Case]) -> Vec<[V4; 4]> {
    let ctx = common::context();
    let mut ks = KernelSet::new(&ctx).unwrap();
    let n = cases.len();
    let flat = common::kernel::run_kernel(&ctx, &mut ks, "tests_coherence", &[], cases, n, n * 4);
    flat.chunks(4).map(|c| c.try_into().unwrap()).collect()
}

fn close(got: f64, want: f64, rel: f64, abs: f64, what: &str) {
    assert!(
        (got - want).abs() <= rel * want.abs() + abs,
        "{what}: got {got:.8e}, want {want:.8e}"
    );
}
fn v4(v: V3, w: f64) -> V4 {
    [v[0] as f32, v[1] as f32, v[2] as f32, w as f32]
}
fn unit(v: V3) -> V3 {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[0] / l, v[1] / l, v[2] / l]
}
fn sph(th_deg: f64, ph_deg: f64) -> V3 {
    let (t, p) = (th_deg.to_radians(), ph_deg.to_radians());
    [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]
}
fn refract(d: V3, eta: f64) -> V3 {
    let t = [d[0] / eta, d[1] / eta];
    [t[0], t[1], -(1.0 - t[0] * t[0] - t[1] * t[1]).sqrt()]
}
fn neg(v: V3) -> V3 {
    [-v[0], -v[1], -v[2]]
}
fn from_xy(xy: [f64; 2]) -> V3 {
    [xy[0], xy[1], (1.0 - xy[0] * xy[0] - xy[1] * xy[1]).sqrt()]
}
const N: V3 = [0.0, 0.0, 1.0];

fn interface_case(d_in: V3, d_out: V3, d: V3, ratio: f64) -> Case {
    [
        [1.0, ratio as f32, 0.0, 0.0],
        v4(d_in, d[0]),
        v4(d_out, d[1]),
        v4(N, d[2]),
    ]
}

/// The oracle's §5 interaction cases (coherence.py `interaction_cases`).
fn interaction_cases() -> Vec<(&'static str, V3, V3)> {
    let th = 45f64.to_radians();
    let mirror = ([th.sin(), 0.0, -th.cos()], [th.sin(), 0.0, th.cos()]);
    let d60 = [60f64.to_radians().sin(), 0.0, -60f64.to_radians().cos()];
    let wi = sph(30.0, 45.0);
    let conical = from_xy([-wi[0] + 0.55 / 1.6, -wi[1]]);
    let wi2 = sph(20.0, 0.0);
    let crossed = from_xy([-wi2[0], -wi2[1] + 2.0 * 0.55 / 1.5]);
    let wi3 = sph(60.0, 0.0);
    let d40 = [40f64.to_radians().sin(), 0.0, -40f64.to_radians().cos()];
    vec![
        ("mirror 45", mirror.0, mirror.1),
        ("refraction air->glass 60", d60, refract(d60, 1.5)),
        ("grating m=+1 conical", neg(wi), conical),
        ("crossed grating (0,+2)", neg(wi2), crossed),
        ("scatter 60/45/90", neg(wi3), sph(45.0, 90.0)),
        ("exact back-scatter 40", d40, neg(d40)),
        ("normal-incidence mirror", [0.0, 0.0, -1.0], [0.0, 0.0, 1.0]),
    ]
}

#[test]
fn sourcing_matches_oracle_sections_1_and_2() {
    // §1: distant, D = Ω I (C_src = 1): Θ = λ²/Ω. §2: area a = 10 mm², Θ = λ² r² / a.
    let mut cases = Vec::new();
    for om in [6.8e-5f32, 1e-3, 0.025] {
        cases.push([[2.0, om, 1.0, 0.025], [1e-5, 0.1, 0.9, 0.0], [0.0; 4], [0.0; 4]]);
    }
    for r in [0.1f32, 1.0, 5.0] {
        cases.push([[2.0, 0.0, 1.0, 0.025], [1e-5, r, 0.0, 0.0], [0.0; 4], [0.0; 4]]);
    }
    let out = run(&cases);
    let sun_theta = [(0.45, 2977.9412), (0.55, 4448.5294), (0.65, 6213.2353)];
    let cluster = [(0.45, 202.5), (0.55, 302.5), (0.65, 422.5)];
    let cap = [(0.45, 8.1), (0.55, 12.1), (0.65, 16.9)];
    for (k, table) in [sun_theta, cluster, cap].iter().enumerate() {
        let d = out[k][0];
        assert_eq!(d[1], 0.0);
        assert_eq!(d[0], d[2]);
        for &(lam, theta) in table {
            close(lam * lam / d[0] as f64, theta, 1e-5, 0.0, "distant Θ");
        }
        // Area source at r₁ = 0.1 m, then propagated by 0.9 m equals the source seen at 1 m.
        close(out[k][2][0] as f64, 1e-5, 1e-5, 0.0, "propagated area D_eff");
    }
    let area = [
        [(0.45, 2.025e2), (0.55, 3.025e2), (0.65, 4.225e2)],
        [(0.45, 2.025e4), (0.55, 3.025e4), (0.65, 4.225e4)],
        [(0.45, 5.0625e5), (0.55, 7.5625e5), (0.65, 1.05625e6)],
    ];
    for (k, table) in area.iter().enumerate() {
        let d = out[3 + k][1];
        for &(lam, theta) in table {
            close(lam * lam / d[0] as f64, theta, 1e-5, 0.0, "area Θ");
        }
    }
    // The clamp a ≤ Ω_max r₁² (after C_src): a 10 mm² source 1 mm away is capped at Ω_max.
    let capped = run(&[[
        [2.0, 0.0, std::f32::consts::PI, 0.025],
        [1e-5, 1e-3, 0.0, 0.0],
        [0.0; 4],
        [0.0; 4],
    ]]);
    close(capped[0][1][0] as f64, 0.025, 1e-6, 0.0, "area clamp");
    common::assert_no_validation_errors();
}

#[test]
fn frame_rotation_matches_oracle_section_4() {
    let d = [2.0e-3, 4.0e-4, 5.0e-4];
    let want = [
        (30.0, [0.001971, -0.00045, 0.000529]),
        (90.0, [0.0005, -0.0004, 0.002]),
        (-75.0, [4.004809e-04, 2.858984e-05, 2.099519e-03]),
    ];
    let cases: Vec<Case> = want
        .iter()
        .map(|(psi, _)| {
            let p = (*psi as f64).to_radians();
            [
                [0.0, 0.0, 0.0, 1.0],
                v4(d, 0.0),
                [1.0, 0.0, 0.0, 0.0],
                v4([p.cos(), p.sin(), 0.0], 0.0),
            ]
        })
        .collect();
    let out = run(&cases);
    for (o, (psi, w)) in out.iter().zip(want) {
        for c in 0..3 {
            // The oracle prints 6 decimals (numpy precision=6) for the first two rows.
            close(o[0][c] as f64, w[c], 2e-4, 6e-7, &format!("ψ={psi} D[{c}]"));
        }
        // Invariants: trace and determinant.
        let (a, b, e) = (o[0][0] as f64, o[0][1] as f64, o[0][2] as f64);
        close(a + e, 2.5e-3, 1e-5, 0.0, "trace");
        close(a * e - b * b, 8.4e-7, 1e-4, 0.0, "det");
    }
    common::assert_no_validation_errors();
}

#[test]
fn interface_transfer_matches_oracle_section_5() {
    // (a) Isotropic distant bundle D = 1e-3 I at λ₀ = 0.55 µm through three interfaces.
    let th45 = 45f64.to_radians();
    let d_m = [th45.sin(), 0.0, -th45.cos()];
    let d60 = [60f64.to_radians().sin(), 0.0, -60f64.to_radians().cos()];
    let d30 = [30f64.to_radians().sin(), 0.0, -30f64.to_radians().cos()];
    let iso = [1e-3, 0.0, 1e-3];
    let basic = [
        // (case, want P diag, want D_o diag, want Θ_o diag)
        (
            interface_case(d_m, [d_m[0], 0.0, -d_m[2]], iso, 1.0),
            [1.0, -1.0],
            [1e-3, 1e-3],
            [302.5, 302.5],
        ),
        (
            interface_case(d60, refract(d60, 1.5), iso, 1.0 / 1.5),
            [1.0, 1.632993],
            [4.444444e-4, 1.666667e-4],
            [302.5, 806.6667],
        ),
        (
            interface_case(d30, refract(d30, 1.0 / 1.5), iso, 1.5),
            [1.0, 0.763763],
            [2.25e-3, 3.857143e-3],
            [134.4444, 78.4259],
        ),
    ];
    let out = run(&basic.iter().map(|b| b.0).collect::<Vec<_>>());
    for (k, (o, b)) in out.iter().zip(&basic).enumerate() {
        close(o[0][0] as f64, b.1[0], 1e-5, 1e-6, &format!("case {k} P11"));
        close(o[0][3] as f64, b.1[1], 1e-5, 1e-6, &format!("case {k} P22"));
        close(o[0][1] as f64, 0.0, 0.0, 1e-6, "P21");
        close(o[0][2] as f64, 0.0, 0.0, 1e-6, "P12");
        close(o[1][0] as f64, b.2[0], 1e-4, 0.0, &format!("case {k} D_o xx"));
        close(o[1][2] as f64, b.2[1], 1e-4, 0.0, &format!("case {k} D_o yy"));
        // Θ_o = λ_o² D_o⁻¹ with λ_o = 0.55/η_o.
        let lam_o = 0.55 * if k == 1 { 1.0 / 1.5 } else { 1.0 };
        close(lam_o * lam_o / o[1][0] as f64, b.3[0], 1e-4, 0.0, "Θ_o xx");
        close(lam_o * lam_o / o[1][2] as f64, b.3[1], 1e-4, 0.0, "Θ_o yy");
    }

    // (b) The general P, and an anisotropic Θ_i = [[300, 120], [120, 100]] (λ = 1: D = Θ⁻¹),
    // and (c) Σ_surf for Θ⁻¹ = [[3e-3, 1e-3], [1e-3, 1e-3]].
    let want_p = [
        [1.0, 0.0, 0.0, -1.0],
        [1.0, 0.0, 0.0, 1.6330],
        [1.0, 0.0, 0.1403, -1.0801],
        [1.0, 0.0, -0.2669, -0.6253],
        [1.0, 0.0, -1.2247, -1.4142],
        [1.0, 0.0, -0.0, -1.0],
        [1.0, 0.0, -0.0, -1.0],
    ];
    let want_theta = [
        [300.00, -120.00, 100.00],
        [300.00, 195.96, 266.67],
        [300.00, -87.51, 86.18],
        [300.00, -155.11, 100.53],
        [300.00, -537.13, 1065.69],
        [300.00, -120.00, 100.00],
        [300.00, -120.00, 100.00],
    ];
    let want_sigma = [
        [5.000000e-04, 7.071068e-04, 3.000000e-03],
        [2.500000e-04, 5.000000e-04, 3.000000e-03],
        [1.793513e-03, -1.480204e-03, 2.057973e-03],
        [2.889159e-03, 5.809957e-04, 7.281012e-04],
        [7.831501e-04, 4.234431e-04, 8.673995e-04],
        [1.046565e-03, 1.070573e-03, 2.216560e-03],
        [1.800000e-03, 1.400000e-03, 2.200000e-03],
    ];
    let th_i: [[f64; 2]; 2] = [[300.0, 120.0], [120.0, 100.0]];
    let det = th_i[0][0] * th_i[1][1] - th_i[0][1] * th_i[1][0];
    let d_aniso = [th_i[1][1] / det, -th_i[0][1] / det, th_i[0][0] / det];
    let cases = interaction_cases();
    let a = run(&cases
        .iter()
        .map(|c| interface_case(c.1, c.2, d_aniso, 1.0))
        .collect::<Vec<_>>());
    let s = run(&cases
        .iter()
        .map(|c| interface_case(c.1, c.2, [3e-3, 1e-3, 1e-3], 1.0))
        .collect::<Vec<_>>());
    for (k, (name, _, _)) in cases.iter().enumerate() {
        // P as (P11, P21, P12, P22) vs the oracle's [[P11, P12], [P21, P22]].
        let p = a[k][0];
        let w = want_p[k];
        close(p[0] as f64, w[0], 0.0, 1e-4, &format!("{name} P11"));
        close(p[2] as f64, w[1], 0.0, 1e-4, &format!("{name} P12"));
        close(p[1] as f64, w[2], 0.0, 1e-4, &format!("{name} P21"));
        close(p[3] as f64, w[3], 0.0, 1e-4, &format!("{name} P22"));
        // Θ_o = D_o⁻¹ (λ ratio 1).
        let (dx, dy, dz) = (a[k][1][0] as f64, a[k][1][1] as f64, a[k][1][2] as f64);
        let det = dx * dz - dy * dy;
        let theta = [dz / det, -dy / det, dx / det];
        for c in 0..3 {
            close(theta[c], want_theta[k][c], 2e-4, 0.02, &format!("{name} Θ_o[{c}]"));
        }
        for c in 0..3 {
            close(
                s[k][3][c] as f64,
                want_sigma[k][c],
                1e-4,
                1e-9,
                &format!("{name} Σ_surf[{c}]"),
            );
        }
    }
    common::assert_no_validation_errors();
}

#[test]
fn mutual_coherence_matches_oracle_section_6() {
    // Θ = λ²/1e-3 at λ = 0.55, seen on the surface at θ: the beam offset of a surface offset
    // (s, p) is (s, p cos θ).
    let want = [
        (0.0, [1.6, 0.0], 0.99577753),
        (0.0, [0.0, 1.6], 0.99577753),
        (45.0, [1.6, 0.0], 0.99577753),
        (45.0, [0.0, 1.6], 0.99788653),
        (75.0, [1.6, 0.0], 0.99577753),
        (75.0, [0.0, 1.6], 0.99971659),
    ];
    let cases: Vec<Case> = want
        .iter()
        .map(|(th, v, _)| {
            let c = (*th as f64).to_radians().cos();
            [
                [3.0, 0.0, 0.0, 0.0],
                [1e-3, 0.0, 1e-3, 0.0],
                [v[0] as f32, (v[1] * c) as f32, 0.55, 0.0],
                [0.0; 4],
            ]
        })
        .collect();
    let out = run(&cases);
    for (o, (th, v, mu)) in out.iter().zip(want) {
        close(o[0][0] as f64, mu, 1e-6, 0.0, &format!("μ at θ={th} v={v:?}"));
    }
    common::assert_no_validation_errors();
}

/// Stability: grazing and degenerate transfers keep D finite, symmetric and positive semi-definite.
#[test]
fn grazing_transfers_stay_finite() {
    let mut cases = Vec::new();
    for &th in &[0.0, 60.0, 89.9, 89.999, 90.0] {
        for &tho in &[0.0, 45.0, 89.99, 90.0] {
            let d_in = neg(sph(th, 0.0));
            let d_out = sph(tho, 120.0);
            cases.push(interface_case(unit(d_in), unit(d_out), [1e-3, 2e-4, 5e-4], 1.0));
            cases.push(interface_case(unit(d_in), unit(d_out), [1e-30, 0.0, 1e-30], 1.0));
        }
    }
    for o in run(&cases) {
        let d = o[1];
        assert!(d.iter().all(|x| x.is_finite()), "{d:?}");
        assert!(
            d[0] >= 0.0 && d[2] >= 0.0 && d[1] * d[1] <= d[0] * d[2] * 1.0001 + 1e-30,
            "{d:?}"
        );
        assert!(d[0] + d[2] <= 12.6, "{d:?}");
        assert!(o[3].iter().all(|x| x.is_finite()));
    }
    common::assert_no_validation_errors();
}
