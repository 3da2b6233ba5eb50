//! Stability in angle where frames and branches degenerate: every delta material seen in its
//! mirror (or transmitted) direction under a 1° D65 sun, swept toward normal incidence and
//! toward grazing incidence, in every mode. The same seed draws the same wavelengths and
//! jitters at every angle, so neighbouring angles differ only by the physics, which between
//! them changes far less than the 1e-3 the sweep allows (near grazing: compared with the f64
//! Fresnel ratio where a closed form exists).
//!
//! To give a new delta material the same sweep, add a `Case` to `CASES`.
use crate::common;

use glint::render::{render, Hooks};
use glint::scene::RenderMode;

const MODES: [RenderMode; 4] = [
    RenderMode::SampleSolve,
    RenderMode::Coherent,
    RenderMode::PcSampling,
    RenderMode::RayOptics,
];
/// Incidence angles of the normal sweep, degrees.
const NEAR_NORMAL: [f64; 6] = [0.0, 1e-4, 0.01, 0.1, 1.0, 3.0];
/// Incidence angles of the grazing sweep, degrees.
const GRAZING: [f64; 3] = [89.0, 89.9, 89.99];

/// Where the camera looks from.
#[derive(Clone, Copy, Debug)]
enum Path {
    /// The mirror reflection of the sun.
    Reflect,
    /// Through the surface along the refracted direction, from inside a medium of index n
    /// (n = 1: straight through a two-sided slab in air).
    Transmit(f64),
}

struct Case {
    name: &'static str,
    material: &'static str,
    path: Path,
    /// The largest angle (degrees) up to which the physics changes by less than 1e-4 between
    /// neighbours of NEAR_NORMAL: 3° for bare Fresnel interfaces; 1° for films, whose phase
    /// follows cos θ_t; 0.1° for gratings, where orders (±3 at 524–543 nm for Λ = 1.6 µm) cross
    /// their cut-off between 0.1° and 1° and the renormalisation moves.
    smooth_to: f64,
    /// Whether what the camera sees is a delta lobe in every mode (pc-sampling widens grating
    /// orders into lobes, whose value at one direction is no reflectance).
    delta_in_pc: bool,
}

const CASES: &[Case] = &[
    Case {
        name: "conductor",
        material: r#"type = "conductor"
        ior = "au""#,
        path: Path::Reflect,
        smooth_to: 3.0,
        delta_in_pc: true,
    },
    Case {
        name: "dielectric R",
        material: r#"type = "dielectric"
        ior = 1.5"#,
        path: Path::Reflect,
        smooth_to: 3.0,
        delta_in_pc: true,
    },
    Case {
        name: "dielectric T",
        material: r#"type = "dielectric"
        ior = 1.5"#,
        path: Path::Transmit(1.5),
        smooth_to: 3.0,
        delta_in_pc: true,
    },
    Case {
        name: "thin film R",
        material: r#"type = "thin_film"
        layers = [{ thickness = 300.0, ior = 1.33 }]"#,
        path: Path::Reflect,
        smooth_to: 1.0,
        delta_in_pc: true,
    },
    Case {
        name: "thin film T",
        material: r#"type = "thin_film"
        layers = [{ thickness = 300.0, ior = 1.33 }]"#,
        path: Path::Transmit(1.0),
        smooth_to: 1.0,
        delta_in_pc: true,
    },
    Case {
        name: "multilayer R",
        material: r#"type = "thin_film"
        layers = [{ thickness = 100.0, ior = 2.3 }, { thickness = 150.0, ior = 1.38 }, { thickness = 100.0, ior = 2.3 }]
        substrate = "bk7""#,
        path: Path::Reflect,
        smooth_to: 1.0,
        delta_in_pc: true,
    },
    Case {
        name: "grating m=0",
        material: r#"type = "grating"
        ior = "al"
        profile = "sinusoidal"
        period = 1.6
        height = 0.1
        direction = [0, 1, 0]"#,
        path: Path::Reflect,
        smooth_to: 0.1,
        delta_in_pc: false,
    },
    Case {
        name: "coated grating m=0",
        material: r#"type = "grating"
        ior = "al"
        profile = "sinusoidal"
        period = 1.6
        height = 0.1
        direction = [0, 1, 0]
        coating_ior = 1.58"#,
        path: Path::Reflect,
        smooth_to: 0.1,
        delta_in_pc: false,
    },
    Case {
        name: "transmission grating T m=0",
        material: r#"type = "grating"
        ior = 1.5
        profile = "sinusoidal"
        period = 1.6
        height = 0.1
        direction = [0, 1, 0]
        transmissive = true"#,
        path: Path::Transmit(1.5),
        smooth_to: 0.1,
        delta_in_pc: false,
    },
    Case {
        name: "birefringent T",
        material: r#"type = "birefringent"
        ior = 1.5
        thickness = 500.0
        delta_n = 2e-3
        direction = [1, 0, 0]"#,
        path: Path::Transmit(1.0),
        smooth_to: 3.0,
        delta_in_pc: true,
    },
    Case {
        name: "coated rough specular",
        material: r#"type = "coated_rough"
        ior = "cu"
        layers = [{ thickness = 80.0, ior = "cu2o" }]
        sigma_h = 0.002
        psd = { type = "abc", b = 5.0, c = 3.0 }"#,
        path: Path::Reflect,
        smooth_to: 1.0,
        delta_in_pc: true,
    },
];

/// Sun angular diameter (degrees) and camera field of view near normal and near grazing
/// incidence. At grazing both shrink so that the sun's disk stays above the surface's plane
/// and every camera ray meets the (then large) quad inside the disk's reflection.
fn sun_and_fov(theta_deg: f64) -> (f64, f64, f64) {
    if theta_deg > 45.0 {
        (0.1, 0.001, 100.0)
    } else {
        (1.0, 0.2, 1.0)
    }
}

/// The scene: a quad (normal +z) of `material`, a camera at 5 m at `theta_deg` from the
/// normal on the front side (in the xz plane) looking at the quad's centre, and a sun placed
/// where the camera ray goes after the interface: mirrored, or refracted into the medium of
/// index n and coming from there (for n = 1, straight through a two-sided slab in air).
fn scene_text(c: &Case, theta_deg: f64) -> String {
    let t = theta_deg.to_radians();
    let (s, co) = (t.sin(), t.cos());
    let travel = match c.path {
        Path::Reflect => [s, 0.0, -co],
        Path::Transmit(n) => {
            let st = s / n;
            [st, 0.0, (1.0 - st * st).sqrt()]
        }
    };
    let (sun, fov, size) = sun_and_fov(theta_deg);
    format!(
        r#"
        [camera]
        position = [{:?}, 0.0, {:?}]
        look_at = [0, 0, 0]
        up = [0, 1, 0]
        fov = {fov}
        resolution = [4, 4]
        [[material]]
        name = "m"
        {}
        [[shape]]
        type = "quad"
        size = [{size}, {size}]
        material = "m"
        [[light]]
        type = "distant"
        direction = [{:?}, {:?}, {:?}]
        angular_diameter = {sun}
        irradiance = 1.0
        spectrum = "D65"
        "#,
        5.0 * s,
        5.0 * co,
        c.material,
        travel[0],
        travel[1],
        travel[2]
    )
}

/// Image-mean Y over the sun's irradiance (the reflectance or transmittance seen) at each angle (16 pixels × 16 spp, depth 1, one seed).
fn sweep(ctx: &glint::gpu::Context, c: &Case, angles: &[f64], mode: RenderMode) -> Vec<f64> {
    angles
        .iter()
        .map(|&a| {
            let s = common::scene(&scene_text(c, a));
            let mut o = common::options(&s);
            o.spp = 16;
            o.max_depth = 1;
            o.seed = 3;
            o.mode = mode;
            let r = render(ctx, &s, &o, Hooks::default()).expect("render");
            assert_eq!(r.dropped_samples, 0, "{} at {a}°: dropped samples", c.name);
            common::mean_xyz(&r)[1] * std::f64::consts::PI * (0.5 * sun_and_fov(a).0).to_radians().sin().powi(2)
        })
        .collect()
}

/// Reflectance of a conductor of constant index 0.2 + 3i at incidence θ (f64, §3.1).
fn constant_conductor_reflectance(theta_deg: f64) -> f64 {
    let (n, k) = (0.2f64, 3.0f64);
    let c = theta_deg.to_radians().cos();
    let s2 = 1.0 - c * c;
    // q = √(η² − sin²θ) for η = n + ik (principal root, Im q ≥ 0).
    let (re, im) = (n * n - k * k - s2, 2.0 * n * k);
    let r = (re * re + im * im).sqrt();
    let (qr, qi) = (((r + re) / 2.0).sqrt(), ((r - re) / 2.0).sqrt());
    let abs2 = |a: f64, b: f64| a * a + b * b;
    let rs = abs2(c - qr, -qi) / abs2(c + qr, qi);
    // r_p = (η² c − q)/(η² c + q)
    let (e2r, e2i) = (n * n - k * k, 2.0 * n * k);
    let rp = abs2(e2r * c - qr, e2i * c - qi) / abs2(e2r * c + qr, e2i * c + qi);
    0.5 * (rs + rp)
}

/// The continuity check: relative change between neighbouring angles.
fn rel_change(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-12)
}

#[test]
fn near_normal_incidence_is_continuous_for_every_delta_material() {
    let ctx = common::context();
    let mut checked = 0;
    for c in CASES {
        for mode in MODES {
            let v = sweep(&ctx, c, &NEAR_NORMAL, mode);
            println!("{:28} {:12}: {:?}", c.name, format!("{mode:?}"), v);
            assert!(
                v.iter().all(|x| x.is_finite() && *x > 0.0),
                "{} {mode:?}: {v:?}",
                c.name
            );
            for i in 1..NEAR_NORMAL.len() {
                if NEAR_NORMAL[i] <= c.smooth_to {
                    let d = rel_change(v[i - 1], v[i]);
                    assert!(
                        d <= 1e-3,
                        "{} {mode:?}: {}° → {}°: {} → {} (relative change {d:.2e})",
                        c.name,
                        NEAR_NORMAL[i - 1],
                        NEAR_NORMAL[i],
                        v[i - 1],
                        v[i]
                    );
                    checked += 1;
                }
            }
        }
    }
    println!("{checked} neighbouring pairs checked");
    common::assert_no_validation_errors();
}

#[test]
fn grazing_incidence_is_finite_bounded_and_monotone() {
    let ctx = common::context();
    for c in CASES {
        for mode in MODES {
            let v = sweep(&ctx, c, &GRAZING, mode);
            println!("{:28} {:12}: {:?}", c.name, format!("{mode:?}"), v);
            // Energy: a reflectance or transmittance ≤ 1, up to the estimator's noise (256
            // samples; λ₀-only modes see a total reflector at 1.036 with this seed).
            assert!(
                v.iter().all(|x| x.is_finite() && *x >= 0.0 && *x <= 1.06),
                "{} {mode:?}: {v:?}",
                c.name
            );
            // Every smooth interface tends to total reflection at grazing incidence.
            let delta = mode != RenderMode::PcSampling || c.delta_in_pc;
            if matches!(c.path, Path::Reflect) && delta {
                for i in 1..v.len() {
                    assert!(
                        v[i] >= v[i - 1] * (1.0 - 1e-4),
                        "{} {mode:?}: not rising toward grazing: {v:?}",
                        c.name
                    );
                }
                assert!(v[v.len() - 1] > 0.9, "{} {mode:?}: {v:?}", c.name);
            }
        }
    }
    // A constant-index conductor (deterministic lobe, λ-independent reflectance): the ratios
    // between grazing angles are the f64 Fresnel ratios.
    let cond = Case {
        name: "conductor 0.2 + 3i",
        material: r#"type = "conductor"
        ior = { n = 0.2, k = 3.0 }"#,
        path: Path::Reflect,
        smooth_to: 3.0,
        delta_in_pc: true,
    };
    for mode in MODES {
        let v = sweep(&ctx, &cond, &GRAZING, mode);
        for i in 1..v.len() {
            let want = constant_conductor_reflectance(GRAZING[i]) / constant_conductor_reflectance(GRAZING[i - 1]);
            let got = v[i] / v[i - 1];
            assert!(
                (got / want - 1.0).abs() <= 1e-3,
                "{mode:?}: R({})/R({}) = {got}, Fresnel {want}",
                GRAZING[i],
                GRAZING[i - 1]
            );
        }
    }
    common::assert_no_validation_errors();
}
