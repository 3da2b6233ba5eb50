//! The denoiser (docs/denoising.md): an edge-avoiding à-trous wavelet filter in a compute
//! kernel (glsl/post/denoise.comp), guided by the feature AOVs (film::aov), so it runs on every
//! Vulkan device glint runs on.
//!
//! The colour is divided by the albedo before filtering and multiplied back after (texture and
//! material colour are not blurred); five iterations widen the 5 × 5 kernel's taps to 1, 2, 4,
//! 8 and 16 pixels. Two edge-stopping rules on the luminance are offered:
//! - [`Method::Svgf`]: in units of the pixel estimate's own standard deviation, from the
//!   variance AOV (Schied et al. 2017, §4.4–4.5), or at one sample from the 7 × 7
//!   neighbourhood's (§4.3); smooth regions are averaged widely, edges and features brighter than
//!   the noise survive.
//! - [`Method::Eaw`]: a fixed colour width, halved per iteration (Dammertz et al. 2010); the
//!   width is a multiple of the image's mean demodulated luminance.
//!
//! Before the iterations, a firefly pass scales down lone pixels that one sample dominates
//! (glsl/post/firefly.comp).
//!
//! Only linear sRGB is filtered. The raw image, XYZ and Stokes layers are never changed.

use crate::film::aov::Aovs;
use crate::gpu::{Buffer, Context, GpuError, KernelSet};
use crate::layout::{self, DenoiseParams, StagePush, B};
use crate::render::gpu_scene::bytes;

/// Which luminance edge-stopping rule the filter uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    Svgf,
    Eaw,
}

impl Method {
    pub fn parse(s: &str) -> Option<Method> {
        match s {
            "svgf" => Some(Method::Svgf),
            "eaw" => Some(Method::Eaw),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Method::Svgf => "svgf",
            Method::Eaw => "eaw",
        }
    }
}

/// The filter's parameters.
#[derive(Clone, Copy, Debug)]
pub struct Settings {
    pub method: Method,
    pub iterations: u32,
    /// SVGF: standard deviations; EAW: multiples of the mean demodulated luminance.
    pub sigma_luminance: f32,
    pub sigma_normal: f32,
    pub sigma_depth: f32,
    pub albedo_floor: f32,
    /// The firefly pass before the iterations (glsl/post/firefly.comp); None: off.
    pub firefly: Option<Firefly>,
}

/// The firefly pass: a pixel whose mean one sample dominates (variance of the mean ≥
/// `dominance` × mean²) and whose demodulated luminance exceeds `ratio` × its brightest
/// neighbour's is scaled down to that bound.
#[derive(Clone, Copy, Debug)]
pub struct Firefly {
    pub ratio: f32,
    pub dominance: f32,
}

impl Settings {
    /// The published defaults: SVGF σ_l = 4, σ_n = 128, σ_z = 1; EAW's colour width 3 × the
    /// mean luminance (the best of 0.5–16 on the Cornell box at 4 spp, docs/denoising.md) with
    /// the same normal and depth rules; before either, the firefly pass at twice the brightest
    /// neighbour and a dominance of ½ (on cd.toml at 4 spp, ratios 1–4 and dominances ¼–½ give
    /// SVGF relMSEs within 3 % of each other, docs/denoising.md "Fireflies").
    pub fn new(method: Method) -> Settings {
        Settings {
            method,
            iterations: 5,
            sigma_luminance: match method {
                Method::Svgf => 4.0,
                Method::Eaw => 3.0,
            },
            sigma_normal: 128.0,
            sigma_depth: 1.0,
            albedo_floor: 0.02,
            firefly: Some(Firefly {
                ratio: 2.0,
                dominance: 0.5,
            }),
        }
    }
}

fn luminance(c: [f32; 3]) -> f32 {
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

/// Pixels with fewer samples take their variance from their neighbourhood (measured on the Cornell
/// box at 2 and 3 spp: relMSE 0.014 and 0.009 with their own, 0.11 and 0.08 with the
/// neighbourhood's, whose fireflies widen their neighbours' stops).
const SPATIAL_VARIANCE_SAMPLES: u32 = 2;

/// Per pixel, the variance of the luminance over the 7 × 7 window around it (clipped at the
/// image's border), by summed-area tables of Y and Y².
fn spatial_variance(w: usize, h: usize, rgb: &[[f32; 3]]) -> Vec<f32> {
    let mut s1 = vec![0f64; (w + 1) * (h + 1)];
    let mut s2 = vec![0f64; (w + 1) * (h + 1)];
    for y in 0..h {
        for x in 0..w {
            let l = luminance(rgb[y * w + x]) as f64;
            let l = if l.is_finite() { l } else { 0.0 };
            let (i, up, left, diag) = (
                (y + 1) * (w + 1) + x + 1,
                y * (w + 1) + x + 1,
                (y + 1) * (w + 1) + x,
                y * (w + 1) + x,
            );
            s1[i] = l + s1[up] + s1[left] - s1[diag];
            s2[i] = l * l + s2[up] + s2[left] - s2[diag];
        }
    }
    let mut out = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let (x0, x1, y0, y1) = (x.saturating_sub(3), (x + 4).min(w), y.saturating_sub(3), (y + 4).min(h));
            let sum =
                |s: &[f64]| s[y1 * (w + 1) + x1] - s[y0 * (w + 1) + x1] - s[y1 * (w + 1) + x0] + s[y0 * (w + 1) + x0];
            let k = ((x1 - x0) * (y1 - y0)) as f64;
            let mean = sum(&s1) / k;
            out.push(((sum(&s2) / k - mean * mean).max(0.0) * k / (k - 1.0).max(1.0)) as f32);
        }
    }
    out
}

/// The denoised linear sRGB of `rgb` (`width` × `height`, row-major) under the guides `aovs`.
pub fn denoise(
    ctx: &Context,
    width: u32,
    height: u32,
    rgb: &[[f32; 3]],
    aovs: &Aovs,
    settings: &Settings,
) -> Result<Vec<[f32; 3]>, GpuError> {
    let n = (width as usize) * (height as usize);
    if rgb.len() != n || aovs.albedo.len() != n {
        return Err(GpuError(format!(
            "denoise: {} pixels and {} AOV pixels for a {width}x{height} image",
            rgb.len(),
            aovs.albedo.len()
        )));
    }
    // Demodulation by the albedo where it is not black (docs/denoising.md).
    let factor: Vec<[f32; 3]> = aovs
        .albedo
        .iter()
        .map(|a| {
            if luminance(*a) >= settings.albedo_floor {
                a.map(|c| c.max(settings.albedo_floor))
            } else {
                [1.0; 3]
            }
        })
        .collect();
    let spatial = spatial_variance(width as usize, height as usize, rgb);
    let mut colour = Vec::with_capacity(2 * n);
    let mut mean_luminance = 0.0f64;
    for i in 0..n {
        let f = factor[i];
        let c = [rgb[i][0] / f[0], rgb[i][1] / f[1], rgb[i][2] / f[2]];
        let fl = luminance(f);
        // A pixel's own variance needs two samples: below that, the 7 × 7 neighbourhood's
        // variance of one sample stands in for it (Schied et al. 2017, §4.3).
        let samples = aovs.samples.get(i).copied().unwrap_or(u32::MAX);
        let var_y = if samples < SPATIAL_VARIANCE_SAMPLES {
            spatial[i] / samples.max(1) as f32
        } else {
            aovs.variance[i][1]
        };
        let var = var_y / (fl * fl);
        let c = if c.iter().all(|v| v.is_finite()) { c } else { [0.0; 3] };
        mean_luminance += luminance(c) as f64;
        colour.push([c[0], c[1], c[2], if var.is_finite() { var } else { 0.0 }]);
    }
    mean_luminance /= n.max(1) as f64;
    colour.resize(2 * n, [0.0; 4]);
    let features: Vec<[f32; 4]> = (0..n)
        .flat_map(|i| {
            let (a, nrm) = (aovs.albedo[i], aovs.normal[i]);
            [[a[0], a[1], a[2], 0.0], [nrm[0], nrm[1], nrm[2], aovs.depth[i]]]
        })
        .collect();
    let params = DenoiseParams {
        width,
        height,
        method: match settings.method {
            Method::Svgf => layout::DENOISE_SVGF,
            Method::Eaw => layout::DENOISE_EAW,
        },
        sigma_luminance: match settings.method {
            Method::Svgf => settings.sigma_luminance,
            Method::Eaw => settings.sigma_luminance * (mean_luminance as f32).max(1e-8),
        },
        sigma_normal: settings.sigma_normal,
        sigma_depth: settings.sigma_depth,
        firefly_ratio: settings.firefly.map_or(f32::INFINITY, |f| f.ratio),
        firefly_dominance: settings.firefly.map_or(f32::INFINITY, |f| f.dominance),
    };
    let params_buf = Buffer::with_data(ctx, "denoise params", bytes(std::slice::from_ref(&params)))?;
    let features_buf = Buffer::with_data(ctx, "denoise guides", bytemuck::cast_slice(&features))?;
    let colour_buf = Buffer::with_data(ctx, "denoise colour", bytemuck::cast_slice(&colour))?;
    let mut ks = KernelSet::new(ctx)?;
    let kernel = ks.get("post_denoise")?;
    let firefly = match settings.firefly {
        Some(_) => Some(ks.get("post_firefly")?),
        None => None,
    };
    // The firefly pass writes half 1, so the iterations start from it.
    let first = firefly.is_some() as u32;
    let set = ks.bind(&[
        (B::DenoiseParams, &params_buf),
        (B::AuxInput, &features_buf),
        (B::AuxOutput, &colour_buf),
    ])?;
    let result = ctx.run(|cb| {
        if let Some(k) = firefly {
            let push = StagePush {
                wave_count: n as u32,
                ..Default::default()
            };
            ks.cmd_dispatch(cb, k, set, &push, n as u32);
            ctx.barrier(cb);
        }
        for i in 0..settings.iterations {
            let push = StagePush {
                wave_count: n as u32,
                bounce: i,
                parity: (i + first) & 1,
                ..Default::default()
            };
            ks.cmd_dispatch(cb, kernel, set, &push, n as u32);
            ctx.barrier(cb);
        }
    });
    ks.unbind(set);
    result?;
    let half = ((settings.iterations + first) & 1) as usize;
    let all: Vec<[f32; 4]> = colour_buf.read_as(ctx, 2 * n)?;
    let out = &all[half * n..(half + 1) * n];
    Ok(out
        .iter()
        .zip(&factor)
        .map(|(c, f)| [c[0] * f[0], c[1] * f[1], c[2] * f[2]])
        .collect())
}
