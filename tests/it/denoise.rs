//! Feature AOVs and the denoiser (docs/denoising.md): the AOVs change no pixel, their variance
//! is the samples' variance, their guides are a plane's albedo, normal and distance; the
//! à-trous filter keeps edges of its guides and removes noise, on synthetic images and on a
//! Cornell box against a long render; the firefly pass scales down only lone, one-sample spikes.
use crate::common;
use glint::denoise::{denoise, Firefly, Method, Settings};
use glint::film::aov::Aovs;
use glint::render::{render, Hooks};

/// With AOVs on, the image and its Stokes layers are bit for bit those without; each pixel's
/// variance AOV equals the variance of its samples, each rendered alone (sample ranges i..i+1).
#[test]
fn aovs_change_no_pixel_and_hold_the_variance_of_the_samples() {
    let ctx = common::context();
    let s = common::scene(crate::specialization::MIXED_SCENE);
    let n = 6u32;
    let mut o = common::options(&s);
    o.spp = n;
    o.max_depth = 4;
    o.stokes = true;
    let plain = render(ctx, &s, &o, Hooks::default()).unwrap();
    o.aov = true;
    let with = render(ctx, &s, &o, Hooks::default()).unwrap();
    let bits = |v: &[[f32; 3]]| v.iter().flat_map(|p| p.map(f32::to_bits)).collect::<Vec<_>>();
    assert_eq!(bits(&plain.xyz_sum), bits(&with.xyz_sum), "the image");
    assert_eq!(plain.stokes_sum, with.stokes_sum, "the Stokes layers");
    assert!(plain.aov_sum.is_none());
    let aovs = with.aovs().unwrap();

    // Each sample on its own: the same seed, one sample index per render.
    o.aov = false;
    o.stokes = false;
    o.spp = 1;
    let singles: Vec<Vec<[f32; 3]>> = (0..n)
        .map(|i| {
            o.first_sample = i;
            render(ctx, &s, &o, Hooks::default()).unwrap().xyz_sum
        })
        .collect();
    let mut worst = 0.0f64;
    for p in 0..with.xyz.len() {
        for c in 0..3 {
            let v: Vec<f64> = singles.iter().map(|x| x[p][c] as f64).collect();
            let mean = v.iter().sum::<f64>() / n as f64;
            let m2 = v.iter().map(|x| x * x).sum::<f64>() / n as f64;
            let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n as f64 * (n as f64 - 1.0));
            let got = aovs.variance[p][c] as f64;
            // f32 sums of squares: the difference cancels to about 1e-6 of the second moment.
            let tol = 1e-5 * m2 + 1e-12;
            worst = worst.max((got - var).abs() / tol);
            assert!(
                (got - var).abs() <= tol,
                "pixel {p} channel {c}: AOV {got}, samples {var} (tol {tol})"
            );
        }
    }
    println!("variance AOV against the samples' variance: worst error {worst:.3} of the tolerance");
    common::assert_no_validation_errors();
}

/// A camera 3 m above a grey Lambertian (albedo 0.5) and a rough gold plane: the albedo guide is
/// 0.5 on the grey and gold's normal-incidence reflectance (host f64 from the IOR table) on
/// the gold, the normal is +y, the depth the distance along each pixel's ray.
#[test]
fn guides_of_planes_are_their_albedo_normal_and_distance() {
    let text = r#"
        [camera]
        position = [0, 3, 0]
        up = [0, 0, -1]
        look_at = [0, 0, 0]
        fov = 30
        resolution = [32, 16]
        [[material]]
        name = "grey"
        type = "lambertian"
        albedo = 0.5
        [[material]]
        name = "gold"
        type = "rough_conductor"
        ior = "au"
        sigma_h = 0.05
        psd = { type = "abc", b = 5.0, c = 3.0 }
        [[shape]]
        type = "quad"
        size = [2.0, 2.0]
        material = "grey"
        transform = { rotate = [-90, 0, 0], translate = [-1.0, 0, 0] }
        [[shape]]
        type = "quad"
        size = [2.0, 2.0]
        material = "gold"
        transform = { rotate = [-90, 0, 0], translate = [1.0, 0, 0] }
        [[light]]
        type = "environment"
        radiance = 1.0
    "#;
    let r = common::render_text_with(text, glint::scene::RenderMode::SampleSolve, 16, 2, 3, |o| o.aov = true);
    let a = r.aovs().unwrap();
    let (w, h) = (32usize, 16usize);
    // Gold's normal-incidence reflectance, to XYZ, to sRGB over the equal-energy white's.
    let (n, k) = glint::spectral::named_ior("au").unwrap();
    let f0 = glint::scene::model::SampledSpectrum(
        n.0.iter()
            .zip(&k.0)
            .map(|(&n, &k)| ((n - 1.0).powi(2) + k * k) / ((n + 1.0).powi(2) + k * k))
            .collect(),
    );
    let to_rgb = |s: &glint::scene::model::SampledSpectrum| {
        let x = s.to_xyz();
        glint::spectral::xyz_to_linear_srgb([x[0] as f32, x[1] as f32, x[2] as f32])
    };
    let white = to_rgb(&glint::spectral::constant(1.0));
    let gold = to_rgb(&f0);
    let gold = [0, 1, 2].map(|c| gold[c] / white[c]);
    let tan_half = 15f64.to_radians().tan();
    for y in 0..h {
        for x in 0..w {
            let p = y * w + x;
            // Pixel centres well inside one plane (the planes meet at the image's middle column).
            if x == w / 2 - 1 || x == w / 2 {
                continue;
            }
            let expect = if x < w / 2 { [0.5f32; 3] } else { gold };
            for c in 0..3 {
                assert!(
                    (a.albedo[p][c] - expect[c]).abs() < 0.01,
                    "pixel ({x}, {y}) albedo {:?}, expected {expect:?}",
                    a.albedo[p]
                );
            }
            assert!((a.normal[p][1] - 1.0).abs() < 1e-5, "normal {:?}", a.normal[p]);
            // The distance through image point (u, v) (pixel units), at the pixel centre; the
            // AOV averages it over 16 jittered points, so it may differ by its spread there: 4
            // standard errors of a uniform jitter over the local gradient, plus curvature.
            let at = |u: f64, v: f64| {
                let ndc = (
                    (2.0 * u / w as f64 - 1.0) * tan_half * 2.0,
                    (1.0 - 2.0 * v / h as f64) * tan_half,
                );
                3.0 * (1.0 + ndc.0 * ndc.0 + ndc.1 * ndc.1).sqrt()
            };
            let (u, v) = (x as f64 + 0.5, y as f64 + 0.5);
            let distance = at(u, v);
            let gradient =
                ((at(u + 0.5, v) - at(u - 0.5, v)).powi(2) + (at(u, v + 0.5) - at(u, v - 0.5)).powi(2)).sqrt();
            let tol = 4.0 * gradient / (12.0f64 * 16.0).sqrt() + 1e-4 * distance;
            assert!(
                (a.depth[p] as f64 - distance).abs() < tol,
                "pixel ({x}, {y}) depth {}, expected {distance} ± {tol}",
                a.depth[p]
            );
        }
    }
    common::assert_no_validation_errors();
}

/// Deterministic noise in [-1, 1].
fn noise(i: usize) -> f32 {
    let mut x = (i as u32).wrapping_mul(0x9e37_79b9) ^ 0x85eb_ca6b;
    x ^= x >> 15;
    x = x.wrapping_mul(0x2c1b_3c6d);
    x ^= x >> 12;
    (x as f32 / u32::MAX as f32) * 2.0 - 1.0
}

/// A 64 × 64 image in four quadrants: two normals (left, right) × two albedos (top, bottom), a
/// constant irradiance 0.6 under ±60 % noise with its variance AOV; the truth is albedo × 0.6.
fn quadrants() -> (Vec<[f32; 3]>, Vec<[f32; 3]>, Aovs) {
    let (w, h) = (64usize, 64usize);
    let mut aovs = Aovs::default();
    let (mut noisy, mut truth) = (Vec::new(), Vec::new());
    for y in 0..h {
        for x in 0..w {
            let albedo = if y < h / 2 { [0.8f32, 0.5, 0.2] } else { [0.1, 0.3, 0.9] };
            let normal = if x < w / 2 { [0.0f32, 0.0, 1.0] } else { [1.0, 0.0, 0.0] };
            let t = albedo.map(|a| a * 0.6);
            let e = 1.0 + 0.6 * noise(y * w + x);
            noisy.push(t.map(|v| v * e));
            truth.push(t);
            aovs.albedo.push(albedo);
            aovs.normal.push(normal);
            aovs.depth.push(2.0);
            // Uniform noise of half-width 0.6 t: variance 0.12 t² (of the luminance, Y).
            let ty = 0.2126 * t[0] + 0.7152 * t[1] + 0.0722 * t[2];
            aovs.variance.push([0.0, 0.12 * ty * ty, 0.0]);
        }
    }
    (noisy, truth, aovs)
}

#[test]
fn denoiser_removes_noise_and_keeps_the_edges_of_its_guides() {
    let ctx = common::context();
    let (noisy, truth, aovs) = quadrants();
    let rms = |img: &[[f32; 3]], keep: &dyn Fn(usize, usize) -> bool| {
        let (mut s, mut n) = (0.0f64, 0usize);
        for y in 0..64 {
            for x in 0..64 {
                if keep(x, y) {
                    let p = y * 64 + x;
                    for c in 0..3 {
                        s += ((img[p][c] - truth[p][c]) as f64 / truth[p][c] as f64).powi(2);
                    }
                    n += 3;
                }
            }
        }
        (s / n as f64).sqrt()
    };
    let all = |_: usize, _: usize| true;
    // The pixels on either side of an edge: a filter that blurs across it errs there by tens of %.
    let edges = |x: usize, y: usize| x == 31 || x == 32 || y == 31 || y == 32;
    let raw = rms(&noisy, &all);
    for method in [Method::Svgf, Method::Eaw] {
        let out = denoise(ctx, 64, 64, &noisy, &aovs, &Settings::new(method)).unwrap();
        let (whole, at_edges) = (rms(&out, &all), rms(&out, &edges));
        println!("{method:?}: relative RMS error {raw:.4} raw, {whole:.4} denoised, {at_edges:.4} at the edges");
        // Measured: SVGF 0.025, EAW 0.012 against 0.35 raw.
        let gain = if method == Method::Svgf { 4.0 } else { 2.0 };
        assert!(whole < raw / gain, "{method:?}: {whole} against {raw} raw");
        assert!(
            at_edges < raw / 2.0,
            "{method:?} blurs across the guides' edges: {at_edges}"
        );
        // A constant image of a constant albedo is a fixed point (the weights are normalized).
        let flat = vec![[0.25f32, 0.5, 0.75]; 64 * 64];
        let mut grey = aovs.clone();
        grey.albedo = vec![[0.5; 3]; 64 * 64];
        let out = denoise(ctx, 64, 64, &flat, &grey, &Settings::new(method)).unwrap();
        for (p, v) in out.iter().enumerate() {
            for c in 0..3 {
                assert!((v[c] - flat[p][c]).abs() < 1e-5, "{method:?}: pixel {p}: {v:?}");
            }
        }
    }
    // Bad sizes are an error, not a panic.
    assert!(denoise(ctx, 32, 64, &noisy, &aovs, &Settings::new(Method::Svgf)).is_err());
    common::assert_no_validation_errors();
}

/// The firefly pass alone (no iterations): a lone pixel that one sample dominates is scaled down
/// to `ratio` × its brightest neighbour; the same pixel with a small variance (a real highlight),
/// two adjacent spikes (a feature, not a lone sample) and every other pixel are left as they are.
#[test]
fn firefly_pass_scales_down_only_lone_spikes() {
    let ctx = common::context();
    let (w, h) = (32usize, 32usize);
    let mut aovs = Aovs::default();
    let mut image = Vec::new();
    for i in 0..w * h {
        let t = 0.4 * (1.0 + 0.2 * noise(i));
        image.push([t, 0.8 * t, 0.6 * t]);
        aovs.albedo.push([0.5; 3]);
        aovs.normal.push([0.0, 0.0, 1.0]);
        aovs.depth.push(2.0);
        aovs.variance.push([0.0, 0.01 * t * t, 0.0]);
    }
    let lum = |c: [f32; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    let spike = |image: &mut Vec<[f32; 3]>, aovs: &mut Aovs, p: usize, gain: f32, dominated: bool| {
        image[p] = image[p].map(|v| v * gain);
        let y = lum(image[p]);
        // A lone spike among n samples: the variance of the mean is the mean squared.
        aovs.variance[p][1] = if dominated { y * y } else { 0.01 * y * y };
    };
    let (lone, highlight, pair) = (5 * w + 5, 20 * w + 20, (10 * w + 20, 10 * w + 21));
    spike(&mut image, &mut aovs, lone, 50.0, true);
    spike(&mut image, &mut aovs, highlight, 50.0, false);
    spike(&mut image, &mut aovs, pair.0, 50.0, true);
    spike(&mut image, &mut aovs, pair.1, 40.0, true);
    let firefly = Firefly {
        ratio: 2.0,
        dominance: 0.5,
    };
    let settings = Settings {
        iterations: 0,
        firefly: Some(firefly),
        ..Settings::new(Method::Svgf)
    };
    let out = denoise(ctx, w as u32, h as u32, &image, &aovs, &settings).unwrap();
    let (x, y) = (lone % w, lone / w);
    let brightest = (y - 1..=y + 1)
        .flat_map(|qy| (x - 1..=x + 1).map(move |qx| qy * w + qx))
        .filter(|&q| q != lone)
        .map(|q| lum(image[q]))
        .fold(0.0f32, f32::max);
    let scale = firefly.ratio * brightest / lum(image[lone]);
    println!(
        "the lone spike scaled by {scale:.4} to {} × its brightest neighbour",
        firefly.ratio
    );
    for p in 0..w * h {
        let expected = if p == lone {
            image[p].map(|v| v * scale)
        } else {
            image[p]
        };
        for c in 0..3 {
            assert!(
                (out[p][c] - expected[c]).abs() <= 1e-5 * expected[c].abs(),
                "pixel ({}, {}): {:?}, expected {expected:?}",
                p % w,
                p / w,
                out[p]
            );
        }
    }
    common::assert_no_validation_errors();
}

/// The Cornell box at 96 × 96, 4 spp: denoised, its relative MSE against a 512-spp render is a
/// fraction of the raw image's (an actual render's noise, fireflies and all): SVGF's a quarter at
/// most, the fixed-width EAW's a half.
#[test]
fn denoised_cornell_box_is_closer_to_a_long_render() {
    let ctx = common::context();
    let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/cornell.toml"));
    let s = glint::scene::load(path).unwrap();
    let mut o = common::options(&s);
    o.resolution = Some((96, 96));
    o.spp = 512;
    o.seed = 11;
    let reference = render(ctx, &s, &o, Hooks::default()).unwrap();
    o.spp = 4;
    o.seed = 12;
    o.aov = true;
    let r = render(ctx, &s, &o, Hooks::default()).unwrap();
    let pixels: Vec<usize> = (0..96 * 96).collect();
    let rel = |xyz: &[[f32; 3]]| glint::analysis::converge::rel_mse(xyz, &reference.xyz, &pixels);
    let raw = rel(&r.xyz);
    for method in [Method::Svgf, Method::Eaw] {
        let rgb = denoise(
            ctx,
            96,
            96,
            &r.linear_srgb(),
            &r.aovs().unwrap(),
            &Settings::new(method),
        )
        .unwrap();
        let xyz: Vec<[f32; 3]> = rgb.iter().map(|&p| glint::spectral::linear_srgb_to_xyz(p)).collect();
        let den = rel(&xyz);
        println!("cornell 96², 4 spp: relMSE raw {raw:.4}, {method:?} {den:.4} (against 512 spp)");
        // Measured: SVGF 0.016, EAW 0.034 against 0.127 raw (docs/denoising.md).
        let gain = if method == Method::Svgf { 4.0 } else { 2.0 };
        assert!(den < raw / gain, "{method:?}: {den} against {raw}");
    }
    common::assert_no_validation_errors();
}
