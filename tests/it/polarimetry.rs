//! Polarimetry building blocks on lavapipe (glsl/polar/*.glsl, glsl/bsdf/smooth_*.glsl through
//! the test kernel glsl/tests/polar_ops.comp) against the Fresnel/Mueller oracle.
//!
//! Reference numbers are copied from `shared/oracles/expected/fresnel_mueller.txt` (script
//! `shared/oracles/fresnel_mueller.py`, docs/PHYSICS.md §1.4, §3); each table names its section.
//! The oracle's float32 tolerance is 2e-5 absolute on amplitudes and Mueller elements.
use crate::common;
use glint::gpu::{Buffer, KernelSet};
use glint::layout::{StagePush, B};

type V4 = [f32; 4];
type Case = [V4; 4];
type Out = [V4; 12];
type M4 = [[f64; 4]; 4];

const TOL: f64 = 2e-5;

/// Runs the cases through `tests_polar_ops` (4 input vec4s, 12 output vec4s per case).
fn run(cases: &[Case]) -> Vec<Out> {
    let ctx = common::context();
    let mut ks = KernelSet::new(&ctx).unwrap();
    let n = cases.len();
    let input = Buffer::with_data(&ctx, "polar in", bytemuck::cast_slice(cases)).unwrap();
    let output = Buffer::storage(&ctx, "polar out", (n * 12 * 16) as u64).unwrap();
    let set = ks.bind(&[(B::AuxInput, &input), (B::AuxOutput, &output)]).unwrap();
    let k = ks.get("tests_polar_ops").unwrap();
    let push = StagePush {
        wave_count: n as u32,
        ..Default::default()
    };
    ctx.run(|cb| ks.cmd_dispatch(cb, k, set, &push, n as u32)).unwrap();
    let flat: Vec<V4> = output.read_as(&ctx, n * 12).unwrap();
    ks.unbind(set);
    drop(ks);
    flat.chunks(12).map(|c| c.try_into().unwrap()).collect()
}

fn v3(v: [f64; 3], w: f64) -> V4 {
    [v[0] as f32, v[1] as f32, v[2] as f32, w as f32]
}
fn fresnel_case(cos_i: f64, eta: (f64, f64)) -> Case {
    [
        [0.0, cos_i as f32, eta.0 as f32, eta.1 as f32],
        [0.0; 4],
        [0.0; 4],
        [0.0; 4],
    ]
}
fn frame_case(s: [f64; 4], x_from: [f64; 3], x_to: [f64; 3], d: [f64; 3]) -> Case {
    [
        [1.0, s[0] as f32, s[1] as f32, s[2] as f32],
        v3(x_from, s[3]),
        v3(x_to, 0.0),
        v3(d, 0.0),
    ]
}
fn axes_case(d_in: [f64; 3], d_out: [f64; 3], x: [f64; 3]) -> Case {
    [[2.0, 0.0, 0.0, 0.0], v3(d_in, 0.0), v3(d_out, 0.0), v3(x, 0.0)]
}
fn retarder_case(theta: f64, delta: f64, s: [f64; 4]) -> Case {
    [
        [3.0, theta as f32, delta as f32, 0.0],
        s.map(|x| x as f32),
        [0.0; 4],
        [0.0; 4],
    ]
}
fn dielectric_case(n_int: f64, u: f32, wo: [f64; 3], wi: [f64; 3], lobe: u32) -> Case {
    [[4.0, n_int as f32, u, 0.0], v3(wo, 0.0), v3(wi, lobe as f64), [0.0; 4]]
}
fn conductor_case(eta: (f64, f64), wo: [f64; 3]) -> Case {
    [[5.0, eta.0 as f32, eta.1 as f32, 0.0], v3(wo, 0.0), [0.0; 4], [0.0; 4]]
}
fn complex_case(a: (f64, f64), b: (f64, f64), phi: f64) -> Case {
    [
        [6.0, phi as f32, 0.0, 0.0],
        [a.0 as f32, a.1 as f32, b.0 as f32, b.1 as f32],
        [0.0; 4],
        [0.0; 4],
    ]
}

/// The mathematical matrix M[row][col] from the four GLSL columns o[k..k+4].
fn mat(o: &Out, k: usize) -> M4 {
    let mut m = [[0.0; 4]; 4];
    for (r, row) in m.iter_mut().enumerate() {
        for (c, e) in row.iter_mut().enumerate() {
            *e = o[k + c][r] as f64;
        }
    }
    m
}
fn vec4(v: V4) -> [f64; 4] {
    v.map(|x| x as f64)
}
fn mul(m: &M4, s: [f64; 4]) -> [f64; 4] {
    let mut o = [0.0; 4];
    for r in 0..4 {
        o[r] = (0..4).map(|c| m[r][c] * s[c]).sum();
    }
    o
}
fn close(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got:.7}, want {want:.7} (|diff| {:.2e} > {tol:.1e})",
        (got - want).abs()
    );
}
fn close4(what: &str, got: [f64; 4], want: [f64; 4], tol: f64) {
    for i in 0..4 {
        close(&format!("{what}[{i}]"), got[i], want[i], tol);
    }
}
fn close_mat(what: &str, got: &M4, want: &M4, tol: f64) {
    for r in 0..4 {
        for c in 0..4 {
            close(&format!("{what}({r},{c})"), got[r][c], want[r][c], tol);
        }
    }
}
fn scale(m: &M4, s: f64) -> M4 {
    m.map(|row| row.map(|e| e * s))
}
fn cosd(deg: f64) -> f64 {
    deg.to_radians().cos()
}
fn dir(theta_deg: f64, phi: f64, up: bool) -> [f64; 3] {
    let (st, ct) = (theta_deg.to_radians().sin(), theta_deg.to_radians().cos());
    [st * phi.cos(), st * phi.sin(), if up { ct } else { -ct }]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn normalize(a: [f64; 3]) -> [f64; 3] {
    let l = dot(a, a).sqrt();
    a.map(|x| x / l)
}
fn xyz(v: V4) -> [f64; 3] {
    [v[0] as f64, v[1] as f64, v[2] as f64]
}
fn all_finite(o: &Out) -> bool {
    o.iter().flatten().all(|x| x.is_finite())
}

// fresnel_mueller.txt §1 "Dielectric, air -> glass (eta = 1.5)":
// theta, rs, rp, ts, tp, Rs, Rp, Ts, Tp, R_unpol. The 56.310° row is Brewster, atan(1.5).
const AIR_GLASS: [[f64; 10]; 7] = [
    [
        0.000, -0.200000, 0.200000, 0.800000, 0.800000, 0.040000, 0.040000, 0.960000, 0.960000, 0.040000,
    ],
    [
        30.000, -0.240408, 0.158900, 0.759592, 0.772600, 0.057796, 0.025249, 0.942204, 0.974751, 0.041523,
    ],
    [
        45.000, -0.303337, 0.092013, 0.696663, 0.728009, 0.092013, 0.008466, 0.907987, 0.991534, 0.050240,
    ],
    [
        -1.0, -0.384615, 0.000000, 0.615385, 0.666667, 0.147929, 0.000000, 0.852071, 1.000000, 0.073964,
    ],
    [
        60.000, -0.420204, -0.042449, 0.579796, 0.638367, 0.176571, 0.001802, 0.823429, 0.998198, 0.089187,
    ],
    [
        80.000, -0.733890, -0.486635, 0.266110, 0.342243, 0.538595, 0.236814, 0.461405, 0.763186, 0.387704,
    ],
    [
        89.000, -0.969264, -0.932147, 0.030736, 0.045235, 0.939472, 0.868898, 0.060528, 0.131102, 0.904185,
    ],
];

// fresnel_mueller.txt §1: Mueller reflection matrix, eta = 1.5, theta = 45°, frame x = s.
const MR_45: M4 = [
    [0.05024, 0.041773, 0.0, 0.0],
    [0.041773, 0.05024, 0.0, 0.0],
    [0.0, 0.0, -0.027911, 0.0],
    [0.0, 0.0, 0.0, -0.027911],
];
// fresnel_mueller.txt §1: Mueller transmission matrix in power normalisation; the radiance
// form M_T of docs/PHYSICS.md §3.2 is this times (eta_t/eta_i)² = 2.25.
const MT_45_POWER: M4 = [
    [0.94976, -0.041773, 0.0, 0.0],
    [-0.041773, 0.94976, 0.0, 0.0],
    [0.0, 0.0, 0.948841, 0.0],
    [0.0, 0.0, 0.0, 0.948841],
];

// fresnel_mueller.txt §2 "Dielectric, glass -> air (eta = 1/1.5), incl. TIR":
// theta, |rs|, |rp|, arg rs, arg rp, m22, m23.
const GLASS_AIR: [[f64; 7]; 6] = [
    [0.00, 0.200000, 0.200000, 0.00000, 3.14159, -0.040000, -0.000000],
    [30.00, 0.325227, 0.067879, 0.00000, 3.14159, -0.022076, -0.000000],
    [41.00, 0.728682, 0.478044, 0.00000, 0.00000, 0.348342, 0.000000],
    [42.00, 1.000000, 1.000000, -0.15409, -0.34396, 0.982029, 0.188733],
    [45.00, 1.000000, 1.000000, -0.64350, -1.28700, 0.800000, 0.600000],
    [60.00, 1.000000, 1.000000, -1.67096, -2.37711, 0.760870, 0.648905],
];
// fresnel_mueller.txt §2: critical angle in degrees.
const CRITICAL_DEG: f64 = 41.810315;

// fresnel_mueller.txt §3 "Conductor: gold at 550 nm", eta = 0.2917 + 2.3914i:
// theta, Re rs, Im rs, Re rp, Im rp, m00, m01, m22, m23.
const GOLD_ETA: (f64, f64) = (0.2917, 2.3914);
const GOLD: [[f64; 9]; 7] = [
    [
        0.0, -0.650291, -0.647437, 0.650291, 0.647437, 0.842053, 0.000000, -0.842053, 0.000000,
    ],
    [
        30.0, -0.726438, -0.580172, 0.558216, 0.712338, 0.841671, 0.022640, -0.818788, 0.193608,
    ],
    [
        45.0, -0.805765, -0.490494, 0.408672, 0.790446, 0.840830, 0.049012, -0.717003, 0.436462,
    ],
    [
        60.0, -0.890283, -0.360039, 0.111288, 0.867046, 0.843193, 0.079039, -0.411248, 0.731849,
    ],
    [
        70.0, -0.939743, -0.252047, -0.226855, 0.845505, 0.856493, 0.090151, 0.000078, 0.851736,
    ],
    [
        80.0, -0.977584, -0.130560, -0.675430, 0.610963, 0.901100, 0.071618, 0.580523, 0.685452,
    ],
    [
        85.0, -0.990892, -0.066093, -0.881426, 0.352705, 0.943774, 0.042461, 0.850086, 0.407749,
    ],
];
// fresnel_mueller.txt §3: normal-incidence reflectance |(1-eta)/(1+eta)|².
const GOLD_R0: f64 = 0.842053;

// fresnel_mueller.txt §4: fast axis θ (rad), retardance δ (rad), S_out for x-linear input.
const RETARDER: [(f64, f64, [f64; 4]); 3] = [
    (
        std::f64::consts::FRAC_PI_4,
        std::f64::consts::FRAC_PI_2,
        [1.0, 0.0, 0.0, -1.0],
    ),
    (
        std::f64::consts::FRAC_PI_8,
        std::f64::consts::FRAC_PI_3,
        [1.0, 0.75, 0.25, -0.612372],
    ),
    (0.3, 2.0, [1.0, 0.548502, 0.659952, -0.513428]),
];
// fresnel_mueller.txt §4: x-linear seen in a frame rotated by +45°.
const X_LINEAR_IN_45_FRAME: [f64; 4] = [1.0, 0.0, -1.0, 0.0];

#[test]
fn dielectric_air_to_glass_matches_oracle() {
    let thetas: Vec<f64> = AIR_GLASS
        .iter()
        .map(|r| if r[0] < 0.0 { 1.5f64.atan().to_degrees() } else { r[0] })
        .collect();
    let mut cases: Vec<Case> = thetas.iter().map(|t| fresnel_case(cosd(*t), (1.5, 0.0))).collect();
    // Reverse direction (glass -> air) at the refracted angles: same R, T by reciprocity.
    let rev: Vec<f64> = thetas
        .iter()
        .map(|t| (t.to_radians().sin() / 1.5).asin().to_degrees())
        .collect();
    cases.extend(rev.iter().map(|t| fresnel_case(cosd(*t), (1.0 / 1.5, 0.0))));
    let out = run(&cases);
    for (i, row) in AIR_GLASS.iter().enumerate() {
        let o = &out[i];
        let th = thetas[i];
        let w = |name: &str| format!("air->glass {th:.3}° {name}");
        close(&w("Re rs"), o[0][0] as f64, row[1], TOL);
        close(&w("Re rp"), o[0][2] as f64, row[2], TOL);
        close(&w("Re ts"), o[1][0] as f64, row[3], TOL);
        close(&w("Re tp"), o[1][2] as f64, row[4], TOL);
        for (k, j) in [(0, 1), (0, 3), (1, 1), (1, 3)] {
            close(&w("imaginary part"), o[k][j] as f64, 0.0, TOL);
        }
        let (rs2, rp2) = ((o[0][0] as f64).powi(2), (o[0][2] as f64).powi(2));
        close(&w("Rs = |rs|²"), rs2, row[5], TOL);
        close(&w("Rp = |rp|²"), rp2, row[6], TOL);
        let mr = mat(o, 4);
        let mt = mat(o, 8);
        close(&w("Rs = M_R00 + M_R01"), mr[0][0] + mr[0][1], row[5], TOL);
        close(&w("Rp = M_R00 - M_R01"), mr[0][0] - mr[0][1], row[6], TOL);
        // M_T is the radiance form: (eta_t/eta_i)² = 2.25 times the power transmittances.
        let (ts, tp) = ((mt[0][0] + mt[0][1]) / 2.25, (mt[0][0] - mt[0][1]) / 2.25);
        close(&w("Ts"), ts, row[7], TOL);
        close(&w("Tp"), tp, row[8], TOL);
        close(&w("R_unpol"), o[2][2] as f64, row[9], TOL);
        close(&w("Rs + Ts"), row[5] + ts, 1.0, 1e-5);
        close(&w("Rp + Tp"), row[6] + tp, 1.0, 1e-5);
        close(&w("Rs + Ts (GPU)"), mr[0][0] + mr[0][1] + ts, 1.0, 1e-5);
        close(&w("Rp + Tp (GPU)"), mr[0][0] - mr[0][1] + tp, 1.0, 1e-5);
        // Power transmittances from the amplitudes, Re(eta c_t)/c_i |t|² (docs/PHYSICS.md §3.1).
        let ci = cosd(th);
        let fac = 1.5 * o[2][0] as f64 / ci;
        close(&w("Ts from ts"), fac * (o[1][0] as f64).powi(2), row[7], 3.0 * TOL);
        close(&w("Tp from tp"), fac * (o[1][2] as f64).powi(2), row[8], 3.0 * TOL);
        close(&w("Im cos_t"), o[2][1] as f64, 0.0, TOL);

        // Reverse: glass -> air at the refracted angle; T weight (1/1.5)².
        let o = &out[AIR_GLASS.len() + i];
        let mr = mat(o, 4);
        let mt = mat(o, 8);
        let k = (1.0f64 / 1.5).powi(2);
        let w = |name: &str| format!("glass->air {:.3}° {name}", rev[i]);
        // Near the critical angle (the 89° row maps to 41.80°) R is ill-conditioned in the f32
        // input cosine, so the reciprocity comparison is looser there.
        let tol = if rev[i] > 41.0 { 1e-4 } else { TOL };
        close(&w("Rs"), mr[0][0] + mr[0][1], row[5], tol);
        close(&w("Rp"), mr[0][0] - mr[0][1], row[6], tol);
        close(
            &w("Rs + Ts"),
            mr[0][0] + mr[0][1] + (mt[0][0] + mt[0][1]) / k,
            1.0,
            1e-5,
        );
        close(
            &w("Rp + Tp"),
            mr[0][0] - mr[0][1] + (mt[0][0] - mt[0][1]) / k,
            1.0,
            1e-5,
        );
    }
    common::assert_no_validation_errors();
}

#[test]
fn mueller_45_degrees_matches_oracle() {
    let out = run(&[fresnel_case(cosd(45.0), (1.5, 0.0))]);
    let mr = mat(&out[0], 4);
    let mt = mat(&out[0], 8);
    close_mat("M_R 45°", &mr, &MR_45, TOL);
    close_mat("M_T 45° (radiance)", &mt, &scale(&MT_45_POWER, 2.25), 2.25 * TOL);
    close("m00(R) + m00(T)/2.25", mr[0][0] + mt[0][0] / 2.25, 1.0, 1e-5);
    close("m01(R) + m01(T)/2.25", mr[0][1] + mt[0][1] / 2.25, 0.0, 1e-5);
    common::assert_no_validation_errors();
}

#[test]
fn glass_to_air_tir_matches_oracle() {
    let mut cases: Vec<Case> = GLASS_AIR
        .iter()
        .map(|r| fresnel_case(cosd(r[0]), (1.0 / 1.5, 0.0)))
        .collect();
    // Sweep through the critical angle in 0.002° steps.
    let sweep: Vec<f64> = (0..=100).map(|i| 41.71 + 0.002 * i as f64).collect();
    cases.extend(sweep.iter().map(|t| fresnel_case(cosd(*t), (1.0 / 1.5, 0.0))));
    let out = run(&cases);
    let wrap = |a: f64| {
        let mut a = a % std::f64::consts::TAU;
        if a > std::f64::consts::PI {
            a -= std::f64::consts::TAU;
        }
        if a < -std::f64::consts::PI {
            a += std::f64::consts::TAU;
        }
        a
    };
    for (i, row) in GLASS_AIR.iter().enumerate() {
        let o = &out[i];
        let w = |name: &str| format!("glass->air {:.2}° {name}", row[0]);
        let rs = (o[0][0] as f64, o[0][1] as f64);
        let rp = (o[0][2] as f64, o[0][3] as f64);
        close(&w("|rs|"), rs.0.hypot(rs.1), row[1], TOL);
        close(&w("|rp|"), rp.0.hypot(rp.1), row[2], TOL);
        close(&w("arg rs"), wrap(rs.1.atan2(rs.0) - row[3]), 0.0, 1e-4);
        close(&w("arg rp"), wrap(rp.1.atan2(rp.0) - row[4]), 0.0, 1e-4);
        let mr = mat(o, 4);
        close(&w("m22"), mr[2][2], row[5], TOL);
        close(&w("m23"), mr[2][3], row[6], TOL);
        close(&w("m32 = -m23"), mr[3][2], -row[6], TOL);
        close(&w("Im cos_t >= 0"), (o[2][1] as f64).min(0.0), 0.0, 0.0);
        let tir = row[0] > CRITICAL_DEG;
        if tir {
            close(&w("R = 1 under TIR"), o[2][2] as f64, 1.0, 0.0);
            assert!(
                mat(o, 8).iter().flatten().all(|e| *e == 0.0),
                "{}",
                w("M_T = 0 under TIR")
            );
            close(&w("M_R00 under TIR"), mr[0][0], 1.0, TOL);
        } else {
            let mt = mat(o, 8);
            let k = (1.0f64 / 1.5).powi(2);
            close(&w("R + T"), mr[0][0] + mt[0][0] / k, 1.0, 1e-5);
        }
    }
    let mut last_t = None;
    let mut first_tir = None;
    for (j, t) in sweep.iter().enumerate() {
        let o = &out[GLASS_AIR.len() + j];
        if mat(o, 8)[0][0] > 0.0 {
            last_t = Some(*t);
        }
        if first_tir.is_none() && o[2][2] == 1.0 {
            first_tir = Some(*t);
        }
    }
    let (last_t, first_tir) = (last_t.unwrap(), first_tir.unwrap());
    assert!(
        last_t < first_tir && first_tir - last_t < 0.0025,
        "transmission ends at {last_t}°, TIR starts at {first_tir}°"
    );
    assert!(
        (last_t - 0.002..=first_tir + 0.002).contains(&CRITICAL_DEG),
        "critical angle {CRITICAL_DEG}° outside [{last_t}, {first_tir}]"
    );
    common::assert_no_validation_errors();
}

#[test]
fn gold_550nm_matches_oracle() {
    let mut cases: Vec<Case> = GOLD.iter().map(|r| fresnel_case(cosd(r[0]), GOLD_ETA)).collect();
    cases.extend(GOLD.iter().map(|r| conductor_case(GOLD_ETA, dir(r[0], 0.4, true))));
    let out = run(&cases);
    for (i, row) in GOLD.iter().enumerate() {
        let o = &out[i];
        let w = |name: &str| format!("gold {:.0}° {name}", row[0]);
        close(&w("Re rs"), o[0][0] as f64, row[1], TOL);
        close(&w("Im rs"), o[0][1] as f64, row[2], TOL);
        close(&w("Re rp"), o[0][2] as f64, row[3], TOL);
        close(&w("Im rp"), o[0][3] as f64, row[4], TOL);
        for (k, m) in [(4usize, &out[i]), (4usize, &out[GOLD.len() + i])] {
            let mr = mat(m, k);
            close(&w("m00"), mr[0][0], row[5], TOL);
            close(&w("m01"), mr[0][1], row[6], TOL);
            close(&w("m10"), mr[1][0], row[6], TOL);
            close(&w("m22"), mr[2][2], row[7], TOL);
            close(&w("m23"), mr[2][3], row[8], TOL);
            close(&w("m33"), mr[3][3], row[7], TOL);
            close(&w("m32"), mr[3][2], -row[8], TOL);
        }
        close(&w("fresnel_reflectance"), o[2][2] as f64, row[5], TOL);
        close(&w("Im cos_t >= 0"), (o[2][1] as f64).min(0.0), 0.0, 0.0);
        let c = &out[GOLD.len() + i];
        let wo = dir(row[0], 0.4, true);
        close4(&w("mirror direction"), vec4(c[0]), [-wo[0], -wo[1], wo[2], 0.0], 1e-6);
    }
    close("gold R(0°)", mat(&out[0], 4)[0][0], GOLD_R0, TOL);
    common::assert_no_validation_errors();
}

#[test]
fn retarder_and_polarizer() {
    let xlin = [1.0, 1.0, 0.0, 0.0];
    let mut cases: Vec<Case> = RETARDER.iter().map(|(t, d, _)| retarder_case(*t, *d, xlin)).collect();
    // Malus: polarizer at θ on linear light at φ.
    let mut malus = Vec::new();
    for theta_deg in [0.0f64, 10.0, 30.0, 45.0, 60.0, 90.0, 120.0, 170.0] {
        for phi_deg in [0.0f64, 25.0, 90.0] {
            let p = 2.0 * phi_deg.to_radians();
            malus.push((theta_deg.to_radians(), phi_deg.to_radians()));
            cases.push(retarder_case(
                theta_deg.to_radians(),
                0.3,
                [2.0, 2.0 * p.cos(), 2.0 * p.sin(), 0.0],
            ));
        }
    }
    let unpol = cases.len();
    cases.push(retarder_case(0.7, 0.5, [1.0, 0.0, 0.0, 0.0]));
    cases.push(retarder_case(0.7, 0.5, [1.0, 0.0, 0.0, 1.0]));
    let out = run(&cases);
    for (i, (t, d, want)) in RETARDER.iter().enumerate() {
        let o = &out[i];
        let w = format!("retarder θ={t:.4} δ={d:.4}");
        close4(&format!("{w}: M S"), vec4(o[0]), *want, TOL);
        close4(&format!("{w}: host M S"), mul(&mat(o, 4), xlin), *want, TOL);
        // Rows/columns of a retarder are orthonormal (it is a rotation of the Poincaré sphere).
        let m = mat(o, 4);
        for a in 0..4 {
            for b in 0..4 {
                let e: f64 = (0..4).map(|k| m[a][k] * m[b][k]).sum();
                close(&format!("{w}: M Mᵀ({a},{b})"), e, if a == b { 1.0 } else { 0.0 }, TOL);
            }
        }
    }
    for (j, (theta, phi)) in malus.iter().enumerate() {
        let o = &out[RETARDER.len() + j];
        let i0 = 2.0 * (theta - phi).cos().powi(2);
        let w = format!("polarizer θ={theta:.3} on linear φ={phi:.3}");
        let want = [i0, i0 * (2.0 * theta).cos(), i0 * (2.0 * theta).sin(), 0.0];
        close4(&w, vec4(o[1]), want, 2.0 * TOL);
        // Ideal polarizer is idempotent: P P = P.
        let p = mat(o, 8);
        let mut pp = [[0.0; 4]; 4];
        for r in 0..4 {
            for c in 0..4 {
                pp[r][c] = (0..4).map(|k| p[r][k] * p[k][c]).sum();
            }
        }
        close_mat(&format!("{w}: P P"), &pp, &p, TOL);
    }
    close("polarizer on unpolarized", out[unpol][1][0] as f64, 0.5, TOL);
    close("polarizer on circular", out[unpol + 1][1][0] as f64, 0.5, TOL);
    close(
        "crossed polarizers",
        {
            // x-polarizer output through a y-polarizer: the host product of two GPU matrices.
            let px = mat(&out[RETARDER.len()], 8); // θ = 0
            let py = mat(&out[RETARDER.len() + 5 * 3], 8); // θ = 90°
            mul(&py, mul(&px, [1.0, 0.0, 0.0, 0.0]))[0]
        },
        0.0,
        TOL,
    );
    common::assert_no_validation_errors();
}

#[test]
fn stokes_frames_and_axes() {
    let s45 = std::f64::consts::FRAC_1_SQRT_2;
    let z = [0.0, 0.0, 1.0];
    let mut cases = vec![
        // fresnel_mueller.txt §4: x-linear in a frame rotated by +45° about d.
        frame_case([1.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [s45, s45, 0.0], z),
        // -30°: ψ negative.
        frame_case(
            [1.0, 0.3, -0.4, 0.5],
            [1.0, 0.0, 0.0],
            [cosd(30.0), -cosd(60.0), 0.0],
            z,
        ),
        // d = -z: ŷ = d × x̂ = -ŷ_world, so x̂' = +ŷ_world is ψ = -90°.
        frame_case(
            [1.0, 0.3, -0.4, 0.5],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, -1.0],
        ),
        // Degenerate target (x_to ∥ d): identity, finite.
        frame_case([1.0, 0.3, -0.4, 0.5], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], z),
    ];
    let fixed = cases.len();
    // Random frames about a random d: invariants and round trips.
    let mut seed = 0x2545f4914f6cdd1du64;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut frames = Vec::new();
    for _ in 0..32 {
        let d = normalize([rnd(), rnd(), rnd()]);
        let xa = normalize(cross(d, [rnd(), rnd(), rnd()]));
        let xb = normalize(cross(d, [rnd(), rnd(), rnd()]));
        let s = [1.0, 0.6 * rnd(), 0.6 * rnd(), 0.5 * rnd()];
        frames.push((s, xa, xb, d));
        cases.push(frame_case(s, xa, xb, d));
    }
    let axes = cases.len();
    let din = normalize([1.0, 0.2, -1.0]);
    let dout = normalize([0.4, -0.1, 1.0]);
    cases.push(axes_case(din, dout, [0.0, 1.0, 0.0]));
    // Exact back-scatter at oblique incidence: x̂ re-orthogonalised against d_in.
    let x_bs = [0.3, 0.9, 0.1];
    cases.push(axes_case(din, din.map(|x| -x), x_bs));
    // Straight transmission along -z.
    cases.push(axes_case([0.0, 0.0, -1.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.25]));
    // x̂ ∥ d_in (invalid frame): still a unit axis ⟂ d_in.
    cases.push(axes_case([0.0, 0.0, -1.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]));
    for d in [
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
        [1.0, 0.0, 0.0],
        normalize([0.3, -0.7, -0.2]),
    ] {
        cases.push(axes_case(d, [0.0; 3], [0.0; 3]));
    }
    let out = run(&cases);

    close4("x-linear in +45° frame", vec4(out[0][0]), X_LINEAR_IN_45_FRAME, TOL);
    // GLSL atan is only a few ulps-accurate on lavapipe (~4e-6 rel.).
    close("ψ(+45°)", out[0][1][0] as f64, std::f64::consts::FRAC_PI_4, 1e-5);
    close4("R(ψ) S (+45°)", vec4(out[0][2]), X_LINEAR_IN_45_FRAME, TOL);
    close("ψ(-30°)", out[1][1][0] as f64, -30f64.to_radians(), 1e-5);
    let p = -60f64.to_radians();
    let want = [1.0, 0.3 * p.cos() - 0.4 * p.sin(), -0.3 * p.sin() - 0.4 * p.cos(), 0.5];
    close4("S in -30° frame", vec4(out[1][0]), want, TOL);
    close("ψ(d = -z)", out[2][1][0] as f64, -std::f64::consts::FRAC_PI_2, 1e-5);
    close4("S in -90° frame", vec4(out[2][0]), [1.0, -0.3, 0.4, 0.5], TOL);
    close4(
        "degenerate target: identity",
        vec4(out[3][0]),
        [1.0, 0.3, -0.4, 0.5],
        1e-7,
    );
    for (j, (s, xa, xb, d)) in frames.iter().enumerate() {
        let o = &out[fixed + j];
        let psi = dot(*xb, cross(*d, *xa)).atan2(dot(*xb, *xa));
        let w = format!("random frame {j}");
        close(&format!("{w}: ψ"), o[1][0] as f64, psi, 1e-5);
        let got = vec4(o[0]);
        close4(&format!("{w}: stokes_to_frame = R(ψ) S"), got, vec4(o[2]), TOL);
        close4(&format!("{w}: host R(ψ) S"), got, mul(&mat(o, 4), *s), TOL);
        close(&format!("{w}: S0"), got[0], s[0], 1e-6);
        close(&format!("{w}: S3"), got[3], s[3], 1e-6);
        close(
            &format!("{w}: linear degree"),
            got[1].hypot(got[2]),
            s[1].hypot(s[2]),
            TOL,
        );
        // The inverse rotation is R(-ψ); the reversed pair gives -ψ.
        let back = mul(
            &mat(o, 4).iter().enumerate().fold([[0.0; 4]; 4], |mut t, (r, row)| {
                for c in 0..4 {
                    t[c][r] = row[c];
                }
                t
            }),
            got,
        );
        close4(&format!("{w}: R(ψ)ᵀ R(ψ) S"), back, *s, TOL);
    }
    let s_axis = xyz(out[axes][0]);
    close4(
        "ŝ = d_in × d_out",
        [s_axis[0], s_axis[1], s_axis[2], 0.0],
        {
            let c = normalize(cross(din, dout));
            [c[0], c[1], c[2], 0.0]
        },
        1e-6,
    );
    let s_bs = xyz(out[axes + 1][0]);
    let want = normalize({
        let k = dot(x_bs, din);
        [x_bs[0] - k * din[0], x_bs[1] - k * din[1], x_bs[2] - k * din[2]]
    });
    close4(
        "back-scatter fallback",
        [s_bs[0], s_bs[1], s_bs[2], 0.0],
        [want[0], want[1], want[2], 0.0],
        1e-6,
    );
    close4("straight fallback", vec4(out[axes + 2][0]), [1.0, 0.0, 0.0, 0.0], 1e-6);
    let s_bad = xyz(out[axes + 3][0]);
    close("x̂ ∥ d_in: unit", dot(s_bad, s_bad), 1.0, 1e-6);
    close("x̂ ∥ d_in: ⟂ d_in", s_bad[2], 0.0, 1e-6);
    for k in 0..4 {
        let o = &out[axes + 4 + k];
        let d = xyz(cases[axes + 4 + k][1]);
        let x = xyz(o[1]);
        close(&format!("perpendicular_axis {k}: unit"), dot(x, x), 1.0, 1e-6);
        close(&format!("perpendicular_axis {k}: ⟂"), dot(x, d), 0.0, 1e-6);
    }
    common::assert_no_validation_errors();
}

#[test]
fn smooth_dielectric_sampling_and_energy() {
    let u_hi = 1.0f32 - f32::EPSILON / 2.0; // largest u < 1
    let thetas = [0.0, 10.0, 30.0, 41.0, 41.8, 41.81, 41.9, 45.0, 60.0, 80.0, 89.0, 89.99];
    let indices = [1.5, 1.2, 2.4, 1.0, 0.75];
    let mut cases = Vec::new();
    let mut meta = Vec::new();
    for &n in &indices {
        for &t in &thetas {
            for up in [true, false] {
                let wo = dir(t, 0.7, up);
                for u in [0.0f32, 0.37, u_hi] {
                    meta.push((n, t, up, u, wo));
                    cases.push(dielectric_case(n, u, wo, [0.0, 0.0, 1.0], 0));
                }
            }
        }
    }
    // Oracle cross-checks at 45° (fresnel_mueller.txt §1): reflection outside, and refraction of
    // light arriving from air at 45° seen from inside the glass.
    let orc = cases.len();
    let wo_r = dir(45.0, 0.0, true);
    cases.push(dielectric_case(1.5, 0.0, wo_r, [-wo_r[0], -wo_r[1], wo_r[2]], 0));
    let s_t = 45f64.to_radians().sin() / 1.5;
    let wo_t = [s_t, 0.0, -(1.0 - s_t * s_t).sqrt()];
    let wi_t = [-45f64.to_radians().sin(), 0.0, cosd(45.0)];
    cases.push(dielectric_case(1.5, u_hi, wo_t, wi_t, 1));
    // Wrong-side combinations evaluate to zero.
    cases.push(dielectric_case(1.5, 0.0, wo_r, wi_t.map(|x| -x), 0));
    cases.push(dielectric_case(1.5, 0.0, wo_r, wo_r, 1));
    let out = run(&cases);

    for (j, &(n, t, up, u, wo)) in meta.iter().enumerate() {
        let o = &out[j];
        let w = format!("n={n} θo={t}° {} u={u}", if up { "outside" } else { "inside" });
        assert!(all_finite(o), "{w}: non-finite output {o:?}");
        let (p0, p1) = (o[1][2] as f64, o[1][3] as f64);
        assert!(
            (0.0..=1.0).contains(&p0) && (0.0..=1.0).contains(&p1),
            "{w}: pmfs {p0} {p1}"
        );
        close(&format!("{w}: pmf sum"), p0 + p1, 1.0, 1e-6);
        assert_eq!(o[1][0], 1.0, "{w}: sample failed");
        let lobe = o[1][1] as u32;
        let wi = xyz(o[0]);
        let pmf = o[0][3] as f64;
        let m = mat(o, 4);
        let (eta_o, eta_i) = if up { (1.0, n) } else { (n, 1.0) };
        // Critical angle seen from ω_o's side (η(other)/η(ω_o) < 1).
        let tir = (eta_i / eta_o) < 1.0 && t.to_radians().sin() > eta_i / eta_o;
        let want_lobe = if (u as f64) < p0 { 0 } else { 1 };
        assert_eq!(lobe, want_lobe, "{w}: lobe");
        if tir {
            assert_eq!(p0, 1.0, "{w}: F = 1 under TIR");
            assert_eq!(lobe, 0, "{w}: TIR must reflect");
        }
        if n == 1.0 {
            assert_eq!(p0, 0.0, "{w}: index-matched F = 0");
        }
        close(&format!("{w}: |ω_i|"), dot(wi, wi), 1.0, 1e-6);
        if lobe == 0 {
            close4(
                &format!("{w}: mirror"),
                [wi[0], wi[1], wi[2], 0.0],
                [-wo[0], -wo[1], wo[2], 0.0],
                1e-6,
            );
            close(&format!("{w}: pmf"), pmf, p0, 1e-7);
            // Reflection weight M00/pmf = 1.
            close(&format!("{w}: M_R00 = 1·pmf"), m[0][0], pmf, TOL);
        } else {
            assert!(wi[2] * wo[2] < 0.0, "{w}: refraction stays on ω_o's side");
            close(&format!("{w}: pmf"), pmf, p1, 1e-7);
            // Snell: η_o ω_o,xy = −η_i ω_i,xy.
            close(&format!("{w}: Snell x"), eta_i * wi[0], -eta_o * wo[0], 1e-5);
            close(&format!("{w}: Snell y"), eta_i * wi[1], -eta_o * wo[1], 1e-5);
            // Refraction weight M00/pmf = (η_t/η_i)² with η_t = η(ω_o side).
            let k = (eta_o / eta_i).powi(2);
            close(&format!("{w}: M_T00 = (η_t/η_i)²·pmf"), m[0][0], k * pmf, k * TOL);
            // R + T = 1 for this geometry: M_R00(ω_o) + M_T00/(η_t/η_i)².
            close(&format!("{w}: R + T"), p0 + m[0][0] / k, 1.0, TOL);
            if n == 1.0 {
                close_mat(
                    &format!("{w}: index-matched M_T = I"),
                    &m,
                    &{
                        let mut i = [[0.0; 4]; 4];
                        (0..4).for_each(|k| i[k][k] = 1.0);
                        i
                    },
                    TOL,
                );
                close4(
                    &format!("{w}: straight"),
                    [wi[0], wi[1], wi[2], 0.0],
                    [-wo[0], -wo[1], -wo[2], 0.0],
                    1e-6,
                );
            }
        }
    }
    close_mat("dielectric M_R 45° (sampled)", &mat(&out[orc], 4), &MR_45, TOL);
    close_mat("dielectric M_R 45° (explicit)", &mat(&out[orc], 8), &MR_45, TOL);
    let o = &out[orc + 1];
    assert_eq!(o[1][1], 1.0, "45° refraction: lobe");
    close4(
        "45° refraction: ω_i",
        vec4(o[0]).map(|x| x),
        [wi_t[0], wi_t[1], wi_t[2], o[0][3] as f64],
        1e-6,
    );
    close_mat(
        "dielectric M_T 45° (sampled)",
        &mat(o, 4),
        &scale(&MT_45_POWER, 2.25),
        2.25 * TOL,
    );
    close_mat(
        "dielectric M_T 45° (explicit)",
        &mat(o, 8),
        &scale(&MT_45_POWER, 2.25),
        2.25 * TOL,
    );
    // Reciprocity: F at ω_o (inside, θ_t) equals F at 45° outside.
    close("F(θ_t inside) = R_unpol(45°)", o[1][2] as f64, AIR_GLASS[2][9], TOL);
    for k in [orc + 2, orc + 3] {
        assert!(
            mat(&out[k], 8).iter().flatten().all(|e| *e == 0.0),
            "wrong-side lobe must be zero"
        );
    }
    common::assert_no_validation_errors();
}

#[test]
fn finite_at_grazing_tir_and_matched_index() {
    let cosines = [0.0, 1e-30, 1e-12, 1e-7, 1e-4, 0.01, 0.3, 0.7453, 0.7454, 0.99999, 1.0];
    let etas = [
        (1.0, 0.0),
        (1.0 + 1e-7, 0.0),
        (1.0 - 1e-7, 0.0),
        (1.5, 0.0),
        (1.0 / 1.5, 0.0),
        (2.4, 0.0),
        (1e-4, 0.0),
        (40.0, 0.0),
        GOLD_ETA,
        (1.0, 1e-6),
        (0.05, 4.0),
        (0.0, 1.0),
        (0.0, 0.0),
    ];
    let mut cases = Vec::new();
    for &c in &cosines {
        for &e in &etas {
            cases.push(fresnel_case(c, e));
        }
    }
    let nf = cases.len();
    let zs = [1.0, 0.5, 1e-3, 1e-6, 1e-9, 0.0, -1e-9, -1e-6, -1e-3, -0.5, -1.0];
    for &n in &[1.0, 1.5, 1.0 + 1e-7, 0.5, 3.0] {
        for &z in &zs {
            let r = (1.0f64 - z * z).sqrt();
            let wo = [r * 0.6, r * 0.8, z];
            for u in [0.0f32, 0.5, 1.0 - f32::EPSILON / 2.0] {
                cases.push(dielectric_case(n, u, wo, [-wo[0], -wo[1], -wo[2]], 1));
            }
            cases.push(conductor_case(GOLD_ETA, wo));
        }
    }
    cases.push(complex_case((0.0, 0.0), (0.0, 0.0), 0.0));
    cases.push(frame_case([1.0, 0.5, 0.5, 0.0], [0.0; 3], [0.0; 3], [0.0; 3]));
    cases.push(axes_case([0.0; 3], [0.0; 3], [0.0; 3]));
    let out = run(&cases);
    for (j, o) in out.iter().enumerate() {
        assert!(all_finite(o), "case {j} {:?}: non-finite output {o:?}", cases[j]);
    }
    let mut k = 0;
    for &c in &cosines {
        for &e in &etas {
            let o = &out[k];
            k += 1;
            let w = format!("cos={c:e} η={e:?}");
            let r = o[2][2] as f64;
            assert!((0.0..=1.0).contains(&r), "{w}: R = {r}");
            assert!(o[2][1] >= 0.0, "{w}: Im cos_t = {}", o[2][1]);
            let mr = mat(o, 4);
            let mt = mat(o, 8);
            assert!(mr[0][0] >= 0.0 && mr[0][0] <= 1.0 + 1e-5, "{w}: M_R00 = {}", mr[0][0]);
            assert!(mt[0][0] >= 0.0, "{w}: M_T00 = {}", mt[0][0]);
            // |M01| ≤ M00 and |C|, |D| ≤ M00: physically realisable.
            for m in [&mr, &mt] {
                assert!(m[0][1].abs() <= m[0][0] * (1.0 + 1e-5) + 1e-30, "{w}: |m01| > m00");
                assert!(
                    m[2][2].hypot(m[2][3]) <= m[0][0] * (1.0 + 1e-5) + 1e-30,
                    "{w}: |C+iD| > m00"
                );
            }
            if e.1 == 0.0 && e.0 > 1e-3 {
                // Real dielectric: R + T = 1 unless TIR (T = 0, R = 1).
                let kf = e.0 * e.0;
                close(&format!("{w}: R + T"), mr[0][0] + mt[0][0] / kf, 1.0, 5e-5);
            }
            if e == (1.0, 0.0) {
                close(&format!("{w}: matched R"), r, 0.0, 1e-6);
                close(&format!("{w}: matched T"), mt[0][0], 1.0, 1e-5);
            }
        }
    }
    assert!(out[nf..].iter().all(all_finite));
    common::assert_no_validation_errors();
}

#[test]
fn complex_helpers() {
    let cases = [
        complex_case((3.0, 4.0), (1.0, -2.0), 0.5),
        complex_case((-4.0, 0.0), (3.0, 4.0), -2.0),
        complex_case((-4.0, -1e-4), (0.0, 0.0), 0.0),
        complex_case((0.0, 2.0), (1e-20, 0.0), std::f64::consts::PI),
        complex_case((0.0, 0.0), (2.0, 0.0), 0.0),
    ];
    let out = run(&cases);
    // a b and a / b.
    close4(
        "(3+4i)(1-2i), (3+4i)/(1-2i)",
        vec4(out[0][0]),
        [11.0, -2.0, -1.0, 2.0],
        1e-5,
    );
    close4("√(3+4i), conj", vec4(out[0][1]), [2.0, 1.0, 3.0, -4.0], 1e-6);
    close4(
        "|a|², e^{0.5i}, arg",
        vec4(out[0][2]),
        [25.0, 0.5f64.cos(), 0.5f64.sin(), 4f64.atan2(3.0)],
        1e-5, // GLSL atan is a few ulps on lavapipe
    );
    // Principal branch on the cut: √(−4) = +2i; just below the cut: ≈ −2i.
    close4(
        "√(−4)",
        [out[1][1][0] as f64, out[1][1][1] as f64, 0.0, 0.0],
        [0.0, 2.0, 0.0, 0.0],
        1e-6,
    );
    close4(
        "−4/(3+4i)",
        [out[1][0][2] as f64, out[1][0][3] as f64, 0.0, 0.0],
        [-0.48, 0.64, 0.0, 0.0],
        1e-6,
    );
    close("arg(−4)", out[1][2][3] as f64, std::f64::consts::PI, 1e-5);
    close4(
        "√(−4 − 1e-4 i)",
        [out[2][1][0] as f64, out[2][1][1] as f64, 0.0, 0.0],
        [2.5e-5, -2.0, 0.0, 0.0],
        1e-6,
    );
    close4(
        "a / 0 = 0",
        [out[2][0][2] as f64, out[2][0][3] as f64, 0.0, 0.0],
        [0.0; 4],
        0.0,
    );
    close4(
        "2i / 1e-20",
        [out[3][0][2] as f64, out[3][0][3] as f64, 0.0, 0.0],
        [0.0, 2e20, 0.0, 0.0],
        2e14,
    );
    close4(
        "√(2i)",
        [out[3][1][0] as f64, out[3][1][1] as f64, 0.0, 0.0],
        [1.0, 1.0, 0.0, 0.0],
        1e-6,
    );
    close4(
        "√0, arg 0",
        [out[4][1][0] as f64, out[4][1][1] as f64, out[4][2][3] as f64, 0.0],
        [0.0; 4],
        0.0,
    );
    common::assert_no_validation_errors();
}
