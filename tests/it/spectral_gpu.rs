//! GLSL spectra and colour-matching functions against cie_srgb.py's oracle values: XYZ of
//! test spectra through the GPU's interpolation, and linear sRGB through the host matrix.
use crate::common;
use glint::gpu::{Buffer, KernelSet};
use glint::layout::{StagePush, B};
use glint::scene::SampledSpectrum;
use glint::spectral;

#[test]
fn gpu_xyz_of_test_spectra_matches_oracle() {
    let gaussian = SampledSpectrum(
        (0..glint::scene::SPECTRUM_SAMPLES)
            .map(|i| (-0.5 * ((380.0 + i as f32 - 530.0) / 20.0).powi(2)).exp())
            .collect(),
    );
    // (spectrum, oracle XYZ, oracle linear sRGB) from oracles/expected/cie_srgb.txt: XYZ relative to
    // ∫ E ȳ = 1 (E, gaussian) or normalised to Y = 1 (D65, A, 5000 K). The oracle integrates
    // 360-830 nm; glint 380-780 nm, which changes XYZ by < 5e-4 relative (same file).
    let cases: Vec<(&str, SampledSpectrum, [f64; 3], [f64; 3])> = vec![
        (
            "E",
            spectral::constant(1.0),
            [1.000079, 1.0, 1.000328],
            [1.205070, 0.948216, 0.908976],
        ),
        (
            "D65",
            spectral::named("D65").unwrap(),
            [0.950467, 1.0, 1.088968],
            [1.000081, 0.999985, 0.999906],
        ),
        (
            "A",
            spectral::named("A").unwrap(),
            [1.098503, 1.0, 0.355849],
            [1.845401, 0.826038, 0.233255],
        ),
        (
            "5000 K",
            spectral::blackbody(5000.0),
            [0.981494, 1.0, 0.862581],
            [1.213516, 0.960506, 0.762347],
        ),
        (
            "gaussian 530/20",
            gaussian,
            [0.103824, 0.362998, 0.040980],
            [-0.242009, 0.582045, -0.024953],
        ),
    ];
    let ctx = common::context();
    let mut ks = KernelSet::new(&ctx).unwrap();
    let spectra: Vec<f32> = cases.iter().flat_map(|c| c.1 .0.iter().copied()).collect();
    let sb = Buffer::with_data(&ctx, "spectra", bytemuck::cast_slice(&spectra)).unwrap();
    let cmf = Buffer::with_data(
        &ctx,
        "cmf",
        bytemuck::cast_slice(&glint::render::gpu_scene::cmf_table()),
    )
    .unwrap();
    let lambdas: Vec<[f32; 4]> = (0..cases.len())
        .map(|i| [450.0 + 50.0 * i as f32, 0.0, 0.0, 0.0])
        .collect();
    let input = Buffer::with_data(&ctx, "in", bytemuck::cast_slice(&lambdas)).unwrap();
    let out = Buffer::storage(&ctx, "out", cases.len() as u64 * 16).unwrap();
    let set = ks
        .bind(&[
            (B::Spectra, &sb),
            (B::Cmf, &cmf),
            (B::AuxInput, &input),
            (B::AuxOutput, &out),
        ])
        .unwrap();
    let k = ks.get("tests_spectrum_xyz").unwrap();
    let push = StagePush {
        wave_count: cases.len() as u32,
        ..Default::default()
    };
    ctx.run(|cb| ks.cmd_dispatch(cb, k, set, &push, cases.len() as u32))
        .unwrap();
    let res: Vec<[f32; 4]> = out.read_as(&ctx, cases.len()).unwrap();
    for (i, (name, s, xyz, rgb)) in cases.iter().enumerate() {
        let g = res[i];
        for c in 0..3 {
            let tol = 6e-4 * xyz[c].abs().max(0.05);
            assert!(
                (g[c] as f64 - xyz[c]).abs() <= tol,
                "{name}: XYZ[{c}] GPU {} vs oracle {}",
                g[c],
                xyz[c]
            );
        }
        let srgb = spectral::xyz_to_linear_srgb([g[0], g[1], g[2]]);
        for c in 0..3 {
            assert!(
                (srgb[c] as f64 - rgb[c]).abs() <= 1.5e-3,
                "{name}: sRGB[{c}] {} vs oracle {}",
                srgb[c],
                rgb[c]
            );
        }
        // The hero estimator's per-λ value S(λ) ȳ(λ)/p_u matches the host tables at λ.
        let l = lambdas[i][0];
        let host = spectral::eval(s, l) * spectral::cie_cmf()[(l - 380.0) as usize][1] * 400.0;
        let ybar_sum: f32 = {
            let c = spectral::cie_cmf();
            (0..c.len())
                .map(|j| c[j][1] * if j == 0 || j == c.len() - 1 { 0.5 } else { 1.0 })
                .sum()
        };
        assert!(
            (g[3] - host / ybar_sum).abs() <= 1e-4 * (host / ybar_sum).abs().max(1e-3),
            "{name}: hero value at {l} nm"
        );
    }
    ks.unbind(set);
    drop(ks);
    common::assert_no_validation_errors();
}

/// The solve's emission-sampled wavelengths (docs/PHYSICS.md §2.2): λ ~ p_e from the tabulated CDF of
/// an F11 spectrum (spectral::emission_cdf, glsl/spectral/emission_sampling.glsl). A chi-square
/// test of the histogram against p_e over 400 one-nanometre bins, and p_e integrates to 1.
#[test]
fn emission_wavelength_sampling_matches_its_pdf() {
    let f11 = spectral::named("F11").unwrap();
    let cdf = spectral::emission_cdf::emission_cdf(&f11.0).unwrap();
    let n = 1usize << 18;
    let input: Vec<[f32; 4]> = (0..n)
        .map(|i| {
            let u = (i as f64 + 0.5) / n as f64;
            // a scrambled stratified sequence: van der Corput in base 2
            let mut v = 0.0f64;
            let (mut f, mut k) = (0.5, i);
            while k > 0 {
                v += f * (k & 1) as f64;
                k >>= 1;
                f *= 0.5;
            }
            [v as f32, (380.0 + 400.0 * u) as f32, 0.0, 0.0]
        })
        .collect();
    let ctx = common::context();
    let mut ks = KernelSet::new(&ctx).unwrap();
    let sb = Buffer::with_data(&ctx, "spectra", bytemuck::cast_slice(&cdf)).unwrap();
    let ib = Buffer::with_data(&ctx, "in", bytemuck::cast_slice(&input)).unwrap();
    let ob = Buffer::storage(&ctx, "out", (n * 16) as u64).unwrap();
    let set = ks
        .bind(&[(B::Spectra, &sb), (B::AuxInput, &ib), (B::AuxOutput, &ob)])
        .unwrap();
    let k = ks.get("tests_emission_sampling").unwrap();
    let push = StagePush {
        wave_count: n as u32,
        ..Default::default()
    };
    ctx.run(|cb| ks.cmd_dispatch(cb, k, set, &push, n as u32)).unwrap();
    let out: Vec<[f32; 4]> = ob.read_as(&ctx, n).unwrap();
    ks.unbind(set);
    let mut hist = vec![0f64; 400];
    let mut integral = 0.0f64;
    for (o, i) in out.iter().zip(&input) {
        assert!((380.0..780.0).contains(&o[0]), "λ = {}", o[0]);
        let b = ((o[0] - 380.0) as usize).min(399);
        hist[b] += 1.0;
        // The density at the sample equals its bin's mass.
        assert!((o[1] as f64 - (cdf[b + 1] - cdf[b]) as f64).abs() < 1e-6);
        integral += o[2] as f64 * 400.0 / n as f64;
        let _ = i;
    }
    assert!((integral - 1.0).abs() < 2e-3, "∫ p_e = {integral}");
    let expected: Vec<f64> = (0..400).map(|b| (cdf[b + 1] - cdf[b]) as f64 * n as f64).collect();
    let (chi2, dof) = expected
        .iter()
        .zip(&hist)
        .filter(|(e, _)| **e > 5.0)
        .fold((0.0, 0usize), |(c, d), (e, o)| (c + (o - e) * (o - e) / e, d + 1));
    // Stratified u: far below the χ² mean; a wrong bin search shows up as χ² ≫ dof.
    assert!(chi2 < dof as f64 * 1.5, "χ² = {chi2} over {dof} bins");
    common::assert_no_validation_errors();
}
