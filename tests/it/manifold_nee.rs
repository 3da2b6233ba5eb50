//! Manifold NEE (glsl/stages/manifold_nee.comp, glsl/lights/specular_chain.glsl): a distant
//! light reaches a diffuse floor through a smooth dielectric body.
//! - Under a glass slab and a delta sun the floor's radiance is the bare floor's times the
//!   two interfaces' unpolarized transmission ½(T_s² + T_p²) (the beam is displaced, not
//!   concentrated), which BSDF sampling can never find; without manifold NEE the floor is dark.
//! - Under a 60° prism the beam is compressed or widened: the floor's irradiance ratio is
//!   ½(T_s1 T_s2 + T_p1 T_p2) · (cos θ₁ cos θ₂)/(cos θ₁′ cos θ₂′) · |d_out,y|/|d_in,y| (closed form).
//! - Under a 20° sun, where BSDF sampling also finds the sun through the slab, both estimators
//!   agree (the escape rule counts each path once).
//! - Through a dispersive prism the caustic is red at its near edge, white in the middle and
//!   blue at its far edge, where the closed-form edge rays put those wavelengths.
//! - Through a plate with a transmission grating underneath, a delta sun's orders together put
//!   the plain plate's (1 − R₀)² on the floor, and the order chains agree with BSDF sampling
//!   under a wide sun.
use crate::common;
use common::fresnel_sp;
use glint::render::RenderResult;
use glint::scene::RenderMode;

const N_GLASS: f64 = 1.5;

type V2 = [f64; 2];
fn dot(a: V2, b: V2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
fn norm(a: V2) -> V2 {
    let l = dot(a, a).sqrt();
    [a[0] / l, a[1] / l]
}
/// Refraction of propagation direction d at unit normal n (n·d < 0), η = n₁/n₂.
fn refract(d: V2, n: V2, eta: f64) -> Option<V2> {
    let ci = -dot(n, d);
    let k = 1.0 - eta * eta * (1.0 - ci * ci);
    if k < 0.0 {
        return None;
    }
    let s = eta * ci - k.sqrt();
    Some([eta * d[0] + s * n[0], eta * d[1] + s * n[1]])
}

fn render_opts(text: &str, spp: u32, seed: u64, manifold: bool, mode: RenderMode) -> RenderResult {
    common::render_text_with(text, mode, spp, 4, seed, |o| o.manifold_nee = manifold)
}

/// Mean Y over the image and its standard error.
fn mean_y(r: &RenderResult) -> (f64, f64) {
    common::region_stats(r, 1, 1)[0]
}

/// A Lambertian floor (albedo 0.5, y = 0, 6 m square) seen by `camera`, with `body` shapes of
/// material "glass" (index `ior`) and one `light`.
fn floor_scene(camera: &str, ior: &str, body: &str, light: &str) -> String {
    floor_scene_sized(camera, ior, body, light, 6.0)
}

/// `floor_scene` with a floor of side `floor` (m).
fn floor_scene_sized(camera: &str, ior: &str, body: &str, light: &str, floor: f64) -> String {
    format!(
        r#"
        {camera}
        [[material]]
        name = "floor"
        type = "lambertian"
        albedo = 0.5
        [[material]]
        name = "glass"
        type = "dielectric"
        ior = {ior}
        [[shape]]
        type = "quad"
        size = [{floor:?}, {floor:?}]
        material = "floor"
        transform = {{ rotate = [-90, 0, 0] }}
        {body}
        {light}
        "#
    )
}

/// A distant light of unit irradiance and an equal-energy spectrum travelling along `d`.
fn sun(d: [f64; 3], diameter: f64) -> String {
    format!(
        r#"
        [[light]]
        type = "distant"
        direction = [{}, {}, {}]
        angular_diameter = {diameter}
        irradiance = 1.0
        spectrum = "E"
        "#,
        d[0], d[1], d[2]
    )
}

/// A low camera at z = 3 looking at the floor under a body hung at y ≈ 0.5 (8 × 8 pixels).
const LOW_CAMERA: &str = r#"
    [camera]
    position = [0.0, 0.25, 3.0]
    look_at = [0.0, 0.0, 0.3]
    fov = 2.0
    resolution = [8, 8]
    "#;

/// A floor (albedo 0.5) seen from a low camera at z = 3 that passes under a 2 cm glass slab
/// hung at y = 0.5 (`slab`), lit by a sun travelling along (0.5, −1, 0) of disc `diameter`°.
fn slab_scene(slab: bool, diameter: f64) -> String {
    let slab = if slab {
        r#"
        [[shape]]
        type = "box"
        size = [2.0, 0.02, 2.0]
        material = "glass"
        transform = { translate = [0.0, 0.51, 0.0] }
        "#
    } else {
        ""
    };
    let camera = LOW_CAMERA;
    floor_scene(camera, &N_GLASS.to_string(), slab, &sun([0.5, -1.0, 0.0], diameter))
}

#[test]
fn slab_passes_the_delta_sun_with_the_two_interfaces_transmission() {
    let bare = mean_y(&render_opts(
        &slab_scene(false, 0.0),
        4,
        1,
        true,
        RenderMode::SampleSolve,
    ));
    // Without manifold NEE no path finds a delta sun through the slab: what remains is the
    // sunlit floor beyond the slab seen in the slab's underside (≈ R, a few 1e-3 of the bare floor).
    let (off, _) = mean_y(&render_opts(
        &slab_scene(true, 0.0),
        16,
        2,
        false,
        RenderMode::SampleSolve,
    ));
    println!(
        "slab without manifold NEE: floor Y {off:.6} ({:.4} of the bare floor)",
        off / bare.0
    );
    assert!(off < 0.01 * bare.0);
    let ci = 1.0 / 1.25f64.sqrt();
    let (rs, rp) = fresnel_sp(ci, N_GLASS);
    let expected = 0.5 * ((1.0 - rs).powi(2) + (1.0 - rp).powi(2));
    for mode in [RenderMode::SampleSolve, RenderMode::RayOptics, RenderMode::Coherent] {
        let (m, sem) = mean_y(&render_opts(&slab_scene(true, 0.0), 64, 2, true, mode));
        let ratio = (m - off) / bare.0;
        println!(
            "slab, {mode:?}: floor Y {m:.5} ± {sem:.5} vs bare {:.5}: beam ratio {ratio:.4} ± {:.4}, closed form {expected:.4}",
            bare.0,
            sem / bare.0
        );
        assert!(
            (ratio - expected).abs() < 0.005 + 4.0 * sem / bare.0,
            "{mode:?}: {ratio} vs {expected}"
        );
    }
    common::assert_no_validation_errors();
}

#[test]
fn manifold_nee_agrees_with_bsdf_sampling_under_a_wide_sun() {
    // A 20° disc: BSDF sampling from the floor escapes through the slab into the sun often
    // enough to converge; manifold NEE takes those paths over (their escapes skip the sun).
    let text = slab_scene(true, 20.0);
    let (on, sem_on) = mean_y(&render_opts(&text, 256, 3, true, RenderMode::SampleSolve));
    let (off, sem_off) = mean_y(&render_opts(&text, 2048, 4, false, RenderMode::SampleSolve));
    let sem = (sem_on * sem_on + sem_off * sem_off).sqrt();
    println!("20° sun through the slab: manifold NEE {on:.5} ± {sem_on:.5}, BSDF sampling {off:.5} ± {sem_off:.5}");
    assert!((on - off).abs() < 4.0 * sem + 0.01 * off, "{on} vs {off}");
    assert!(
        sem_on < 0.5 * sem_off,
        "manifold NEE should be the low-variance estimator"
    );
    common::assert_no_validation_errors();
}

/// A 2 cm glass plate (n = 1.5) hung with its underside at y = 0.5: a plain top face and, under
/// it, a sinusoidal transmission grating (Λ = 0.8 µm, `height` µm deep, grooves along z), of
/// `size` (x × z, m), over the floor (albedo 0.5, 30 m square).
fn grating_plate(size: [f64; 2], height: f64) -> String {
    format!(
        r#"
        [[material]]
        name = "hologram"
        type = "grating"
        ior = 1.5
        transmissive = true
        profile = "sinusoidal"
        period = 0.8
        height = {height}
        direction = [1.0, 0.0, 0.0]
        [[shape]]
        type = "quad"
        size = [{:?}, {:?}]
        material = "glass"
        transform = {{ rotate = [-90, 0, 0], translate = [0.0, 0.52, 0.0] }}
        [[shape]]
        type = "quad"
        size = [{:?}, {:?}]
        material = "hologram"
        transform = {{ rotate = [90, 0, 0], translate = [0.0, 0.5, 0.0] }}
        "#,
        size[0], size[1], size[0], size[1]
    )
}

/// Manifold NEE through a transmission grating's orders (docs/manifold-nee.md "Transmission
/// gratings"): a delta sun at normal incidence through `grating_plate` (20 m along the grating
/// vector, 0.25 µm deep), the floor under it seen from the low camera of `slab_scene`. Every
/// transmitted order leaves the underside as a collimated beam over the plate's footprint shifted
/// by 0.5 m · tan θ_m, and between parallel planes a beam keeps its irradiance per unit area, so
/// the floor (inside every footprint that carries power: |tan θ_m| < 20 except within 0.5 nm of
/// the m = ±2 cutoff at 400 nm) gets E (1 − R₀)(1 − F(0)) Σ_m ê_m = (1 − R₀)² of the open sun,
/// the plain plate's (ê renormalised over the propagating orders, docs/PHYSICS.md §6.6). Order 0
/// alone would give (1 − R₀)² ê₀(λ), about a third of it (ê₀ = J₀²/(J₀² + 2J₁²) = 0.34 at
/// 550 nm, phase amplitude 1.43), and without manifold
/// NEE the floor is dark.
#[test]
fn transmission_grating_orders_carry_the_sun_through_a_plate() {
    let camera = LOW_CAMERA;
    let light = sun([0.0, -1.0, 0.0], 0.0);
    let bare = mean_y(&render_opts(
        &floor_scene_sized(camera, "1.5", "", &light, 30.0),
        4,
        1,
        true,
        RenderMode::SampleSolve,
    ));
    let text = floor_scene_sized(camera, "1.5", &grating_plate([20.0, 2.0], 0.25), &light, 30.0);
    let (off, _) = mean_y(&render_opts(&text, 16, 2, false, RenderMode::SampleSolve));
    println!(
        "grating plate without manifold NEE: floor Y {off:.6} ({:.4} of the bare floor)",
        off / bare.0
    );
    assert!(off < 0.02 * bare.0);
    let r0 = ((N_GLASS - 1.0) / (N_GLASS + 1.0)).powi(2);
    let expected = (1.0 - r0).powi(2);
    for mode in [RenderMode::SampleSolve, RenderMode::Coherent, RenderMode::RayOptics] {
        let (m, sem) = mean_y(&render_opts(&text, 256, 2, true, mode));
        let ratio = (m - off) / bare.0;
        println!(
            "grating plate, {mode:?}: floor Y {m:.5} ± {sem:.5} vs bare {:.5}: ratio {ratio:.4} ± {:.4}, closed form {expected:.4}",
            bare.0,
            sem / bare.0
        );
        assert!(
            (ratio - expected).abs() < 0.005 + 4.0 * sem / bare.0,
            "{mode:?}: {ratio} vs {expected}"
        );
    }
    common::assert_no_validation_errors();
}

/// A 0.6 m `grating_plate` (0.25 µm deep) under a 20° sun travelling along (0.3, −1, 0), the
/// floor under and beside it seen from below the plate, looking down (no horizon, no plate in
/// view) at 16 × 16: order 0's footprint and the first orders' rainbows on either side.
fn grating_plate_wide_sun() -> String {
    let camera = r#"
        [camera]
        position = [0.0, 0.4, 1.2]
        look_at = [0.15, 0.0, 0.0]
        fov = 25.0
        resolution = [16, 16]
        "#;
    floor_scene_sized(
        camera,
        "1.5",
        &grating_plate([0.6, 0.6], 0.25),
        &sun([0.3, -1.0, 0.0], 20.0),
        30.0,
    )
}

/// The transmission grating's order chains and BSDF sampling estimate the same image under a
/// sun wide enough for BSDF sampling to find through the orders: each block of 4 × 4 agrees
/// within 3.5 standard errors of the difference (`assert_chains_agree_with_bsdf_sampling`).
/// Slow statistical test: the BSDF-sampled side needs 8× the samples.
#[test]
fn transmission_grating_chains_agree_with_bsdf_sampling_slow() {
    assert_chains_agree_with_bsdf_sampling(&grating_plate_wide_sun(), RenderMode::SampleSolve, 8, 64);
}

/// The 60° prism of scenes/meshes/prism.obj (apex up, axis z), base at y = `h`, and the
/// centre ray of a sun travelling along `d`: where it lands on the floor (x) and the closed-form
/// irradiance ratio there (floor under the beam / floor under the open sun).
fn prism_closed_form(h: f64, d: V2) -> (f64, f64) {
    let s3 = 3f64.sqrt() / 2.0;
    let apex = [0.0, h + 0.1 * s3];
    let left_n = norm([-s3, 0.5]);
    let right_n = norm([s3, 0.5]);
    let bottom_n = [0.0, -1.0];
    // Entry at the left face's midpoint.
    let p1 = [-0.025, h + 0.05 * s3];
    let d1 = norm(refract(d, left_n, 1.0 / N_GLASS).unwrap());
    let (ci1, ct1) = (-dot(left_n, d), -dot(left_n, d1));
    // Exit: the nearer of the right face and the bottom.
    let hit = |n: V2, q: V2| {
        let t = dot([q[0] - p1[0], q[1] - p1[1]], n) / dot(d1, n);
        (t > 1e-9).then_some(t)
    };
    let tr = hit(right_n, apex);
    let tb = hit(bottom_n, [0.0, h]);
    let (t, n2) = match (tr, tb) {
        (Some(a), Some(b)) if a < b => (a, right_n),
        (Some(_), Some(b)) => (b, bottom_n),
        (Some(a), None) => (a, right_n),
        (None, Some(b)) => (b, bottom_n),
        _ => panic!("no exit"),
    };
    let p2 = [p1[0] + t * d1[0], p1[1] + t * d1[1]];
    let d2 = norm(refract(d1, [-n2[0], -n2[1]], N_GLASS).expect("the test's geometry must not reflect totally"));
    let (ci2, ct2) = (dot(n2, d1), dot(n2, d2));
    let (rs1, rp1) = fresnel_sp(ci1, N_GLASS);
    let (rs2, rp2) = fresnel_sp(ci2, 1.0 / N_GLASS);
    let t_total = 0.5 * ((1.0 - rs1) * (1.0 - rs2) + (1.0 - rp1) * (1.0 - rp2));
    let widths = (ci1 * ci2) / (ct1 * ct2);
    let x = p2[0] + d2[0] * (-p2[1] / d2[1]);
    (x, t_total * widths * d2[1].abs() / d[1].abs())
}

/// The floor under the prism (base at y = `h`, of index `ior`; none without `with_prism`) seen at
/// floor point (x, 0, 0) from below the prism, with vertical field `fov`° on `res` × `res`
/// pixels, under a delta sun travelling along `d`.
fn prism_scene(h: f64, d: V2, x: f64, with_prism: bool, ior: &str, fov: f64, res: u32) -> String {
    let prism = if with_prism {
        format!(
            r#"
            [[shape]]
            type = "obj"
            file = "../scenes/meshes/prism.obj"
            material = "glass"
            transform = {{ translate = [0.0, {h}, 0.0] }}
            "#
        )
    } else {
        String::new()
    };
    let camera = format!(
        r#"
        [camera]
        position = [{x}, 0.09, 0.25]
        look_at = [{x}, 0.0, 0.0]
        fov = {fov}
        resolution = [{res}, {res}]
        "#
    );
    floor_scene(&camera, ior, &prism, &sun([d[0], d[1], 0.0], 0.0))
}

/// Whether the line from floor point (x, 0) toward the sun (against `d`) crosses the prism's
/// section (base at y = h): then the floor there gets the beam only.
fn in_prism_shadow(h: f64, d: V2, x: f64) -> bool {
    let s3 = 3f64.sqrt() / 2.0;
    let tri = [[-0.05, h], [0.05, h], [0.0, h + 0.1 * s3]];
    let cross = |a: V2, b: V2| a[0] * b[1] - a[1] * b[0];
    let r = [-d[0], -d[1]];
    (0..3).any(|i| {
        let (a, b) = (tri[i], tri[(i + 1) % 3]);
        let e = [b[0] - a[0], b[1] - a[1]];
        let q = [a[0] - x, a[1]];
        let den = cross(r, e);
        if den.abs() < 1e-12 {
            return false;
        }
        let t = cross(q, e) / den;
        let u = cross(q, r) / den;
        t > 0.0 && (0.0..=1.0).contains(&u)
    })
}

#[test]
fn prism_caustic_matches_the_closed_form_beam_compression() {
    let h = 0.1;
    for d in [norm([0.2, -1.0]), norm([0.45, -1.0])] {
        let (x, ratio) = prism_closed_form(h, d);
        // Where the straight line to the sun misses the prism the floor gets the open sun too.
        let direct = if in_prism_shadow(h, d, x) { 0.0 } else { 1.0 };
        let bare = mean_y(&render_opts(
            &prism_scene(h, d, x, false, &N_GLASS.to_string(), 1.0, 6),
            4,
            1,
            true,
            RenderMode::SampleSolve,
        ));
        let (m, sem) = mean_y(&render_opts(
            &prism_scene(h, d, x, true, &N_GLASS.to_string(), 1.0, 6),
            128,
            2,
            true,
            RenderMode::SampleSolve,
        ));
        let got = m / bare.0 - direct;
        println!(
            "prism, sun along ({:.3}, {:.3}): floor x = {x:.4} (open sun: {direct}), beam ratio {got:.4} ± {:.4}, closed form {ratio:.4}",
            d[0],
            d[1],
            sem / bare.0
        );
        assert!((got - ratio).abs() < 0.01 + 4.0 * sem / bare.0, "{got} vs {ratio}");
    }
    common::assert_no_validation_errors();
}

/// Where the edge ray entering the left face at fraction `f` of its height (0: the bottom
/// corner, 1: the apex) lands on the floor, for index `n` (prism base at y = `h`, bottom exit).
fn prism_edge_landing(h: f64, d: V2, f: f64, n: f64) -> f64 {
    let s3 = 3f64.sqrt() / 2.0;
    let left_n = norm([-s3, 0.5]);
    let p1 = [-0.05 + f * 0.05, h + f * 0.1 * s3];
    let d1 = norm(refract(d, left_n, 1.0 / n).unwrap());
    let t = (h - p1[1]) / d1[1];
    let p2 = [p1[0] + t * d1[0], h];
    assert!(
        p2[0].abs() <= 0.05,
        "test geometry: the edge ray must leave through the bottom"
    );
    let d2 = norm(refract(d1, [0.0, 1.0], n).expect("test geometry: no TIR at the bottom"));
    p2[0] + d2[0] * (-h / d2[1])
}

/// The chromaticity of what `with` adds over `without` (summed over the image).
fn added_chromaticity(with: &RenderResult, without: &RenderResult) -> [f64; 2] {
    let mut s = [0.0f64; 3];
    for (p, q) in with.xyz.iter().zip(&without.xyz) {
        for k in 0..3 {
            s[k] += p[k] as f64 - q[k] as f64;
        }
    }
    let t = s[0] + s[1] + s[2];
    [s[0] / t, s[1] / t]
}

#[test]
fn dispersive_prism_caustic_is_red_and_blue_at_its_edges() {
    // A Cauchy glass n = 1.45 + 0.01/λ² (λ in µm): each wavelength's beam leaves the bottom face
    // displaced, so the caustic's near edge gets only the long wavelengths (λ > 620 nm at the
    // 620 nm beam's edge) and its far edge only the short ones (λ < 480 nm); the middle, where
    // every beam overlaps, is white (equal-energy sun: (1/3, 1/3)).
    let (h, d) = (0.3, norm([0.2, -1.0]));
    let n = |nm: f64| 1.45 + 0.01 / (nm * 1e-3).powi(2);
    let red_edge = prism_edge_landing(h, d, 0.005, n(620.0));
    let blue_edge = prism_edge_landing(h, d, 0.995, n(480.0));
    let middle = 0.5 * (prism_edge_landing(h, d, 0.995, n(700.0)) + prism_edge_landing(h, d, 0.005, n(400.0)));
    for (x, what) in [(red_edge, "near edge"), (middle, "middle"), (blue_edge, "far edge")] {
        let text = prism_scene(h, d, x, true, "{ cauchy = [1.45, 0.01] }", 0.3, 4);
        // The open sun also lights these floor points (white): the caustic is what manifold NEE adds.
        let with = render_opts(&text, 256, 5, true, RenderMode::SampleSolve);
        let without = render_opts(&text, 64, 6, false, RenderMode::SampleSolve);
        let xy = added_chromaticity(&with, &without);
        println!(
            "dispersive prism caustic, {what} (floor x = {x:.4}): xy = ({:.4}, {:.4})",
            xy[0], xy[1]
        );
        match what {
            "near edge" => assert!(xy[0] > 0.55, "{what}: {xy:?} should be red"),
            "far edge" => assert!(xy[0] < 0.2, "{what}: {xy:?} should be blue"),
            _ => assert!(
                (xy[0] - 1.0 / 3.0).abs() < 0.03 && (xy[1] - 1.0 / 3.0).abs() < 0.03,
                "{what}: {xy:?}"
            ),
        }
    }
    common::assert_no_validation_errors();
}

/// Unpolarized Fresnel reflectance ½(|r_s|² + |r_p|²) of a conductor of complex index n + ik at
/// cos θ_i (f64, complex arithmetic as (re, im) pairs).
fn conductor_reflectance(ci: f64, n: f64, k: f64) -> f64 {
    type C = (f64, f64);
    let mul = |a: C, b: C| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
    let div = |a: C, b: C| {
        let d = b.0 * b.0 + b.1 * b.1;
        ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
    };
    let sqrt = |a: C| {
        let r = (a.0 * a.0 + a.1 * a.1).sqrt();
        let re = (0.5 * (r + a.0)).sqrt();
        let im = (0.5 * (r - a.0)).sqrt().copysign(a.1);
        (re, im)
    };
    let eta = (n, k);
    let eta2 = mul(eta, eta);
    let st2 = div((1.0 - ci * ci, 0.0), eta2);
    let ct = sqrt((1.0 - st2.0, -st2.1));
    let e_ct = mul(eta, ct);
    let rs = div((ci - e_ct.0, -e_ct.1), (ci + e_ct.0, e_ct.1));
    let e_ci = (eta.0 * ci, eta.1 * ci);
    let rp = div((e_ci.0 - ct.0, e_ci.1 - ct.1), (e_ci.0 + ct.0, e_ci.1 + ct.1));
    0.5 * (rs.0 * rs.0 + rs.1 * rs.1 + rp.0 * rp.0 + rp.1 * rp.1)
}

/// A floor (albedo 0.5) seen straight down at P = (0.5, 0, 0) through a 1° camera, a conductor
/// mirror in the plane x = 1, and a spot light at L = (0, 1, 0) aimed at the mirror point M =
/// (1, ⅓, 0) that reflects L onto P; P lies 30° off the spot's axis, beyond its 15° cutoff, so
/// only the reflection lights it.
fn mirror_spot_scene(mirror: bool) -> String {
    let mirror = if mirror {
        r#"
        [[shape]]
        type = "quad"
        size = [2.0, 2.0]
        material = "mirror"
        transform = { rotate = [0, -90, 0], translate = [1.0, 1.0, 0.0] }
        "#
    } else {
        ""
    };
    format!(
        r#"
        [camera]
        position = [0.5, 2.0, 0.0]
        up = [0, 0, -1]
        look_at = [0.5, 0.0, 0.0]
        fov = 1.0
        resolution = [8, 8]
        [[material]]
        name = "floor"
        type = "lambertian"
        albedo = 0.5
        [[material]]
        name = "mirror"
        type = "conductor"
        ior = {{ n = 0.2, k = 3.0 }}
        [[shape]]
        type = "quad"
        size = [6.0, 6.0]
        material = "floor"
        transform = {{ rotate = [-90, 0, 0] }}
        {mirror}
        [[light]]
        type = "spot"
        position = [0.0, 1.0, 0.0]
        direction = [1.0, -0.6666667, 0.0]
        intensity = 2.0
        cutoff_angle = 15.0
        beam_width = 14.0
        "#
    )
}

#[test]
fn mirror_reflects_a_spot_light_onto_the_floor_as_the_closed_form() {
    // The mirror image of L is L' = (2, 1, 0): P receives R(θ_M) I cos θ_P / |L' − P|², with
    // θ_M the incidence at M (cos = (L→M)·x̂) and cos θ_P = 1 / |L' − P|.
    let d2 = 1.5f64 * 1.5 + 1.0;
    let cos_m = 1.0 / (1.0f64 + (2.0f64 / 3.0).powi(2)).sqrt();
    let r = conductor_reflectance(cos_m, 0.2, 3.0);
    let expected = 0.5 / std::f64::consts::PI * r * 2.0 * (1.0 / d2.sqrt()) / d2;
    for mode in [RenderMode::SampleSolve, RenderMode::Coherent, RenderMode::RayOptics] {
        let on = render_opts(&mirror_spot_scene(true), 16, 3, true, mode);
        let (y, sem) = mean_y(&on);
        eprintln!("{mode:?}: floor via the mirror {y:.6} ± {sem:.6}, closed form {expected:.6} (R = {r:.5})");
        // The spectral estimate's noise (one wavelength per path in coherent mode) and 0.1 % for
        // the closed form's variation over the 3.5 cm patch.
        assert!(
            (y - expected).abs() < 4.0 * sem + 1e-3 * expected,
            "{mode:?}: {y} ± {sem} against {expected}"
        );
        // BSDF sampling cannot reach a point light through a mirror; without the mirror the
        // floor there is dark as well (beyond the cutoff).
        for (mirror, manifold) in [(true, false), (false, true)] {
            let r = render_opts(&mirror_spot_scene(mirror), 4, 3, manifold, mode);
            assert_eq!(mean_y(&r).0, 0.0, "{mode:?}, mirror {mirror}, manifold NEE {manifold}");
        }
    }
}

/// A Lambertian floor (albedo 0.5, 1.6 m square) under a 2 × 2 m glass slab (y ∈ [0.4, 0.6],
/// `slab`) and `light` at y = 1, seen from below the slab at 8 × 8 pixels around the point
/// P = (0, 0, 0) right below the light; the floor ends inside the slab's shadow, so every path
/// that lights it crosses the slab's two faces.
fn lamp_slab_scene(slab: bool, light: &str) -> String {
    let slab = if slab {
        r#"
        [[shape]]
        type = "box"
        size = [2.0, 0.2, 2.0]
        material = "glass"
        transform = { translate = [0.0, 0.5, 0.0] }
        "#
    } else {
        ""
    };
    let camera = r#"
        [camera]
        position = [0.0, 0.25, 1.0]
        look_at = [0.0, 0.0, 0.0]
        fov = 0.5
        resolution = [8, 8]
        "#;
    floor_scene_sized(camera, &N_GLASS.to_string(), slab, light, 1.6)
}

/// The emissive square of side `a` at y = 1, facing down, and its material.
fn lamp_quad(a: f64) -> String {
    format!(
        r#"
        [[material]]
        name = "lamp"
        type = "lambertian"
        albedo = 0.0
        emission = {{ spectrum = "E", scale = 10.0 }}
        [[shape]]
        type = "quad"
        size = [{a}, {a}]
        material = "lamp"
        transform = {{ rotate = [90, 0, 0], translate = [0.0, 1.0, 0.0] }}
        "#
    )
}

/// ∫ T(θ) cos θ (dω/dA) dA over a horizontal lamp square of side `a` centred at height `h`
/// above a floor point, through a horizontal slab of thickness `t` and index `n` between them
/// (t = 0: none): the floor's irradiance per unit lamp radiance, by the midpoint rule on k × k
/// cells. The ray leaving the floor at θ reaches the lamp's plane ρ(θ) = (h − t) tan θ + t tan θ_g
/// off the axis (sin θ_g = sin θ / n), so dω/dA = sin θ / (ρ ρ′(θ)); T = ½((1 − R_s)² + (1 − R_p)²)
/// at the two interfaces (the same angles, so the same Fresnel factors).
fn lamp_through_slab(a: f64, h: f64, t: f64, n: f64, k: usize) -> f64 {
    let rho_of = |th: f64| {
        let tg = (th.sin() / n).asin();
        let drho = (h - t) / th.cos().powi(2) + t / tg.cos().powi(2) * th.cos() / (n * tg.cos());
        ((h - t) * th.tan() + t * tg.tan(), drho)
    };
    let mut sum = 0.0;
    for i in 0..k {
        for j in 0..k {
            let (x, z) = ((i as f64 + 0.5) / k as f64 - 0.5, (j as f64 + 0.5) / k as f64 - 0.5);
            let rho = a * (x * x + z * z).sqrt();
            let mut th = (rho / h).atan();
            for _ in 0..50 {
                let (r, dr) = rho_of(th);
                th -= (r - rho) / dr;
            }
            let (rs, rp) = if t > 0.0 { fresnel_sp(th.cos(), n) } else { (0.0, 0.0) };
            let transmission = 0.5 * ((1.0 - rs).powi(2) + (1.0 - rp).powi(2));
            sum += transmission * th.cos() * th.sin() / (rho * rho_of(th).1);
        }
    }
    sum * (a / k as f64).powi(2)
}

/// Renders at max depth 3: the floor point, the slab's two faces and the light. (From depth 4
/// on, the slab's side faces add images of the lamp by total internal reflection — floor →
/// bottom → side (TIR) → top → lamp, about 3 % each — which the closed form leaves out.)
fn render_depth3(text: &str, spp: u32, seed: u64, manifold: bool, mode: RenderMode) -> (f64, f64) {
    mean_y(&common::render_text_with(text, mode, spp, 3, seed, |o| {
        o.manifold_nee = manifold
    }))
}

/// Manifold NEE from a lamp through a glass slab: the floor's irradiance is the closed form
/// (Fresnel transmittance × radiance × the solid angle the slab's refraction widens the lamp
/// to); BSDF sampling alone agrees; a point light, which BSDF sampling cannot reach through
/// glass, gives T(0) I / (h − t + t/n)².
#[test]
fn slab_under_a_lamp_passes_the_closed_form_irradiance() {
    let (h, t, n) = (1.0, 0.2, N_GLASS);
    let expected = lamp_through_slab(0.3, h, t, n, 400) / lamp_through_slab(0.3, h, 0.0, 1.0, 400);
    let bare = render_depth3(
        &lamp_slab_scene(false, &lamp_quad(0.3)),
        64,
        5,
        true,
        RenderMode::SampleSolve,
    );
    let check = |what: &str, (y, sem): (f64, f64), bare: (f64, f64), expected: f64, floor: f64| {
        let ratio = y / bare.0;
        let se = ratio * ((sem / y).powi(2) + (bare.1 / bare.0).powi(2)).sqrt();
        eprintln!(
            "{what}: floor Y {y:.6} ± {sem:.6}, bare {:.6}: ratio {ratio:.5} ± {se:.5}, closed form {expected:.5}",
            bare.0
        );
        assert!(
            (ratio - expected).abs() < 4.0 * se + floor * expected,
            "{what}: {ratio} ± {se} against {expected}"
        );
    };
    let text = lamp_slab_scene(true, &lamp_quad(0.3));
    for mode in [RenderMode::SampleSolve, RenderMode::RayOptics, RenderMode::Coherent] {
        let on = render_depth3(&text, 256, 6, true, mode);
        check(&format!("lamp, manifold NEE, {mode:?}"), on, bare, expected, 2e-3);
    }
    // BSDF sampling alone (about 3 % of the floor's paths reach the lamp through the slab).
    let off = render_depth3(&text, 4096, 7, false, RenderMode::SampleSolve);
    check("lamp, BSDF sampling", off, bare, expected, 2e-3);

    let point = r#"
        [[light]]
        type = "point"
        position = [0.0, 1.0, 0.0]
        intensity = 2.0
        "#;
    let (rs, _) = fresnel_sp(1.0, n);
    let expected = (1.0 - rs).powi(2) * h * h / (h - t + t / n).powi(2);
    let bare = render_depth3(&lamp_slab_scene(false, point), 4, 5, true, RenderMode::SampleSolve);
    for mode in [RenderMode::SampleSolve, RenderMode::RayOptics, RenderMode::Coherent] {
        let on = render_depth3(&lamp_slab_scene(true, point), 512, 6, true, mode);
        check(
            &format!("point light, manifold NEE, {mode:?}"),
            on,
            bare,
            expected,
            1e-3,
        );
        let off = render_depth3(&lamp_slab_scene(true, point), 4, 6, false, mode);
        assert_eq!(off.0, 0.0, "{mode:?}: a point light through glass without manifold NEE");
    }
    common::assert_no_validation_errors();
}

/// A room's corner lit by a small ceiling lamp, with a rough gold sphere (Harvey–Shack,
/// σ_h = 20 nm: about 80 % of it a mirror in the visible) that reflects the lamp onto the
/// walls and the floor, seen at 16 × 16.
const GOLD_CORNER: &str = r#"
    [camera]
    position = [0.0, 1.0, 3.0]
    look_at = [0.3, 0.5, 0.0]
    fov = 40.0
    resolution = [16, 16]
    [[material]]
    name = "white"
    type = "lambertian"
    albedo = 0.7
    [[material]]
    name = "lamp"
    type = "lambertian"
    albedo = 0.0
    emission = { spectrum = "D65", scale = 20.0 }
    [[material]]
    name = "gold"
    type = "rough_conductor"
    ior = "au"
    sigma_h = 0.02
    psd = { type = "gaussian", correlation_length = 1.0 }
    [[shape]]
    type = "quad"
    size = [4.0, 4.0]
    material = "white"
    transform = { rotate = [-90, 0, 0] }
    [[shape]]
    type = "quad"
    size = [4.0, 4.0]
    material = "white"
    transform = { rotate = [0, -90, 0], translate = [1.0, 1.0, 0.0] }
    [[shape]]
    type = "quad"
    size = [0.5, 0.5]
    material = "lamp"
    transform = { rotate = [90, 0, 0], translate = [0.0, 2.0, 0.0] }
    [[shape]]
    type = "sphere"
    radius = 0.35
    subdivisions = 4
    material = "gold"
    transform = { translate = [0.5, 0.35, -0.2] }
"#;

/// Per-block mean Y of `passes` independent renders at `spp`, and the standard error of each
/// block's mean from the spread between passes.
fn block_means(text: &str, mode: RenderMode, manifold: bool, spp: u32, passes: u64) -> Vec<(f64, f64)> {
    let runs: Vec<Vec<(f64, f64)>> = (0..passes)
        .map(|p| {
            common::region_stats(
                &render_opts(text, spp, 100 + p + 50 * manifold as u64, manifold, mode),
                1,
                4,
            )
        })
        .collect();
    let n = passes as f64;
    (0..runs[0].len())
        .map(|b| {
            let m = runs.iter().map(|r| r[b].0).sum::<f64>() / n;
            let var = runs.iter().map(|r| (r[b].0 - m).powi(2)).sum::<f64>() / (n - 1.0);
            (m, (var / n).sqrt())
        })
        .collect()
}

/// Manifold NEE on (`spp_on` per pass) and off (`spp_off`) estimate the same image of `text`:
/// every block of 4 × 4 agrees within 3.5 standard errors of the difference (Šidák over 16
/// blocks at a family-wise 1 %: 3.2), the errors from 8 independent passes of each; a block with
/// no spread in either (dark) must read the same in both.
fn assert_chains_agree_with_bsdf_sampling(text: &str, mode: RenderMode, spp_on: u32, spp_off: u32) {
    let on = block_means(text, mode, true, spp_on, 8);
    let off = block_means(text, mode, false, spp_off, 8);
    let mut worst: f64 = 0.0;
    for (i, (a, b)) in on.iter().zip(&off).enumerate() {
        let se = (a.1 * a.1 + b.1 * b.1).sqrt();
        let z = if se > 0.0 { (a.0 - b.0) / se } else { 0.0 };
        eprintln!(
            "{mode:?} block {i:2}: manifold {:.5} ± {:.5}  BSDF {:.5} ± {:.5}  z {z:+.2}",
            a.0, a.1, b.0, b.1
        );
        if se == 0.0 {
            assert_eq!(a.0, b.0, "{mode:?} block {i}: dark in one estimate only");
        }
        worst = worst.max(z.abs());
    }
    assert!(worst < 3.5, "{mode:?}: a block differs by {worst:.2} standard errors");
}

/// Manifold NEE's reflection chains and BSDF sampling estimate the same image: each lit block of
/// 4 × 4 agrees within 3.5 standard errors of the difference (Šidák over 16 blocks at a
/// family-wise 1 %: 3.2), the errors from 8 independent passes of each.
/// Slow statistical test (~15 s): the BSDF-sampled side needs 8× the samples.
#[test]
fn reflection_chains_agree_with_bsdf_sampling_on_a_gold_sphere() {
    // Sample-solve; the closed-form mirror test above covers the other modes.
    assert_chains_agree_with_bsdf_sampling(GOLD_CORNER, RenderMode::SampleSolve, 8, 64);
}

/// A wall beside an aluminium grating (1 µm period, sinusoidal, on the floor) under a small
/// lamp: the grating's first order throws a rainbow band onto the wall, seen at 16 × 16.
const GRATING_WALL: &str = r#"
    [camera]
    position = [-1.0, 1.0, 3.0]
    look_at = [0.6, 0.6, 0.0]
    fov = 45.0
    resolution = [16, 16]
    [[material]]
    name = "white"
    type = "lambertian"
    albedo = 0.7
    [[material]]
    name = "lamp"
    type = "lambertian"
    albedo = 0.0
    emission = { spectrum = "D65", scale = 20.0 }
    [[material]]
    name = "grating"
    type = "grating"
    ior = "al"
    profile = "sinusoidal"
    period = 1.0
    height = 0.12
    direction = [1.0, 0.0, 0.0]
    [[shape]]
    type = "quad"
    size = [4.0, 4.0]
    material = "white"
    transform = { rotate = [-90, 0, 0] }
    [[shape]]
    type = "quad"
    size = [4.0, 4.0]
    material = "white"
    transform = { rotate = [0, -90, 0], translate = [1.0, 1.0, 0.0] }
    [[shape]]
    type = "quad"
    size = [0.5, 0.5]
    material = "lamp"
    transform = { rotate = [90, 0, 0], translate = [-0.5, 2.0, 0.0] }
    [[shape]]
    type = "quad"
    size = [0.8, 0.8]
    material = "grating"
    transform = { rotate = [-90, 0, 0], translate = [0.0, 0.01, 0.0] }
"#;

/// Manifold NEE's grating-order chains (docs/PHYSICS.md §4.2) and BSDF sampling estimate the
/// same image: each block of 4 × 4 agrees within 3.5 standard errors of the difference (Šidák
/// over 16 blocks at a family-wise 1 %: 3.2), the errors from 8 independent passes of each. With
/// the chains on, BSDF-sampled paths through an order to the lamp are skipped, so the band the
/// two images share is the chains' alone.
/// Slow statistical test: the BSDF-sampled side needs 8× the samples.
#[test]
fn grating_order_chains_agree_with_bsdf_sampling_slow() {
    for mode in [RenderMode::SampleSolve, RenderMode::Coherent] {
        assert_chains_agree_with_bsdf_sampling(GRATING_WALL, mode, 4, 32);
    }
}
