//! Feature AOVs (docs/denoising.md): what the film's FILM_AOV sections sum per pixel, and the
//! layers made from those sums.
//!
//! - **variance**: of the pixel's mean X, Y, Z: (Σc²/n − (Σc/n)²)/(n − 1) from the same samples
//!   the image averages (0 below two samples).
//! - **albedo**: the albedo guide of the path's first vertex that is not delta-only (seen
//!   through any mirrors and glass before it): a Lambertian's albedo spectrum, a conductor's (or
//!   a coated base's) normal-incidence reflectance, 1 for other materials, and 1 for a path that
//!   escapes before such a vertex. Per sample its spectrum is integrated against the CMFs at 16
//!   wavelengths stratified from λ₀; the XYZ mean is converted to linear sRGB and divided by the
//!   equal-energy white's sRGB, so a white Lambertian is (1, 1, 1).
//! - **normal**: the first hit's shading normal, turned toward the camera ray, world space,
//!   averaged over the pixel's samples (a sample that hits nothing counts as 0) and normalised.
//! - **depth**: the first hit's distance from the ray origin in metres, averaged over the
//!   samples that hit.

/// A pixel's AOV sums: X², Y², Z² (xyz); albedo XYZ (xyz) and the samples that hit (w); shading
/// normal (xyz) and depth (w).
pub type AovTexel = [[f32; 4]; 3];

/// Channels of the AOV layers in the EXR (albedo 3, normal 3, depth 1, variance 3).
pub const CHANNELS: usize = 10;

/// Per-pixel AOV layers (row-major, top row first).
#[derive(Clone, Debug, Default)]
pub struct Aovs {
    /// Linear sRGB, white-balanced to the equal-energy white.
    pub albedo: Vec<[f32; 3]>,
    /// Unit shading normal, (0, 0, 0) where no sample hit.
    pub normal: Vec<[f32; 3]>,
    /// Mean distance of the hits (0 where no sample hit).
    pub depth: Vec<f32>,
    /// Variance of the pixel's mean X, Y, Z.
    pub variance: Vec<[f32; 3]>,
    /// Samples per pixel (empty: not known, e.g. guides made by hand).
    pub samples: Vec<u32>,
}

/// Linear sRGB of the equal-energy white in glint's XYZ convention (the albedo's white point).
fn white_srgb() -> [f32; 3] {
    let w = crate::spectral::table::constant(1.0).to_xyz();
    crate::spectral::xyz_to_linear_srgb([w[0] as f32, w[1] as f32, w[2] as f32])
}

impl Aovs {
    /// The layers of a film's sums: `xyz_sum` and `samples` as the image's, `aov` the AOV sums.
    pub fn from_sums(xyz_sum: &[[f32; 3]], samples: &[u32], aov: &[AovTexel]) -> Aovs {
        let white = white_srgb();
        let mut out = Aovs::default();
        for ((s1, &n), t) in xyz_sum.iter().zip(samples).zip(aov) {
            let nf = n as f64;
            let variance = if n >= 2 {
                let v = |k: usize| {
                    let mean = s1[k] as f64 / nf;
                    ((t[0][k] as f64 / nf - mean * mean).max(0.0) / (nf - 1.0)) as f32
                };
                [v(0), v(1), v(2)]
            } else {
                [0.0; 3]
            };
            let albedo = if n > 0 {
                let rgb = crate::spectral::xyz_to_linear_srgb([
                    (t[1][0] as f64 / nf) as f32,
                    (t[1][1] as f64 / nf) as f32,
                    (t[1][2] as f64 / nf) as f32,
                ]);
                [0, 1, 2].map(|k| (rgb[k] / white[k]).clamp(0.0, 1.0))
            } else {
                [0.0; 3]
            };
            let g = t[2];
            let len = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
            let normal = if len > 0.0 {
                [g[0] / len, g[1] / len, g[2] / len]
            } else {
                [0.0; 3]
            };
            let depth = if t[1][3] > 0.0 { g[3] / t[1][3] } else { 0.0 };
            out.albedo.push(albedo);
            out.normal.push(normal);
            out.depth.push(depth);
            out.variance.push(variance);
            out.samples.push(n);
        }
        out
    }
}

/// The `aov_sum` EXR layer's channels: (name, section, component) of the [`AovTexel`] each
/// stores, so that renders with AOVs merge and resume exactly (render::merge).
pub const SUM_CHANNELS: [(&str, usize, usize); 11] = [
    ("XX", 0, 0),
    ("YY", 0, 1),
    ("ZZ", 0, 2),
    ("albedoX", 1, 0),
    ("albedoY", 1, 1),
    ("albedoZ", 1, 2),
    ("hits", 1, 3),
    ("normalX", 2, 0),
    ("normalY", 2, 1),
    ("normalZ", 2, 2),
    ("depth", 2, 3),
];

/// The EXR layers of `aovs` (`albedo`, `normal`, `depth`, `variance`) and of the sums.
pub fn exr_layers(aovs: &Aovs, sums: &[AovTexel]) -> Vec<super::ExrLayer> {
    use super::ExrLayer;
    vec![
        ExrLayer::triples(Some("albedo"), ["R", "G", "B"], &aovs.albedo),
        ExrLayer::triples(Some("normal"), ["X", "Y", "Z"], &aovs.normal),
        ExrLayer {
            name: Some("depth".into()),
            channels: vec![("Z".into(), aovs.depth.clone())],
        },
        ExrLayer::triples(Some("variance"), ["X", "Y", "Z"], &aovs.variance),
        ExrLayer {
            name: Some("aov_sum".into()),
            channels: SUM_CHANNELS
                .iter()
                .map(|&(name, s, c)| (name.to_string(), sums.iter().map(|t| t[s][c]).collect()))
                .collect(),
        },
    ]
}

/// The AOV sums of an EXR's `aov_sum` layer, from its channels by name; `None` if it has none.
pub fn sums_from_channels(channels: &[(String, Vec<f32>)], pixels: usize) -> Option<Vec<AovTexel>> {
    let mut out = vec![[[0f32; 4]; 3]; pixels];
    for &(name, s, c) in &SUM_CHANNELS {
        let full = format!("aov_sum.{name}");
        let (_, v) = channels.iter().find(|(n, _)| *n == full)?;
        for (t, &x) in out.iter_mut().zip(v) {
            t[s][c] = x;
        }
    }
    Some(out)
}
