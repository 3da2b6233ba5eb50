//! Importance sampling of an equirectangular [`EnvironmentMap`] by luminance: the host side of
//! `glsl/lights/environment_map.glsl` (same mapping, same tables, same f32 arithmetic), and the
//! two GPU buffers it reads.
//!
//! **Mapping** (the one definition, [`EnvironmentMap`]): ω = (sin θ cos φ, cos θ, sin θ sin φ),
//! θ ∈ [0, π] from +Y, φ ∈ [0, 2π); u = φ/2π, v = θ/π; texel (⌊u·W⌋, ⌊v·H⌋), row-major with the
//! top row (θ = 0) first. Lookups are nearest-texel.
//!
//! **Distribution.** Texel (x, y) is chosen with probability P ∝ Y(x, y) · Ω_y, where
//! Y = 0.2126 R + 0.7152 G + 0.0722 B is the linear-sRGB luminance and
//! Ω_y = (2π/W)(cos θ_y − cos θ_{y+1}) = (2π/W) · 2 sin(π(y + ½)/H) sin(π/2H) the texel's exact
//! solid angle (the "luminance × sin θ" weight, integrated over the texel). Inside the texel the
//! direction is uniform in (φ, cos θ), i.e. uniform in solid angle, so the solid-angle pdf is
//! piecewise constant: pdf(ω) = P(texel(ω)) / Ω_y. It is finite at the poles (Ω_y > 0 for
//! every row, written in the product form so that f32 does not cancel it to 0). A map whose
//! luminance is zero everywhere gets the weights Ω_y alone: the same code then samples the
//! uniform sphere, pdf = 1/4π. A row whose weights are all zero gets a uniform conditional CDF
//! (never sampled; its pdf is 0).
//!
//! **`env_cdf` layout** (one flat `float[]`, `(H + 1) + H·(W + 1)` entries):
//!
//! ```text
//! [0 ..= H]                          marginal CDF over rows: cdf[0] = 0, cdf[H] = 1
//! [H + 1 + y·(W + 1) + x], x = 0..=W conditional CDF of row y: 0 at x = 0, 1 at x = W
//! ```
//!
//! P(x, y) = (cdf[y+1] − cdf[y]) · (row_y[x+1] − row_y[x]): probabilities are differences of the
//! stored (f32) CDFs, so sampling by inversion and the pdf agree exactly. A texel whose
//! probability is below the f32 resolution of the CDF (~6e-8 of the total) is never sampled.
//!
//! **`env_texels` layout**: one `vec4` per texel, index y·W + x: (R, G, B, luminance Y).

use super::model::EnvironmentMap;
use glam::Vec3;
use std::f32::consts::PI;

/// Luminance weights of linear sRGB (the Y row of the sRGB → XYZ matrix, D65 white).
pub const LUMINANCE_WEIGHTS: [f32; 3] = [0.212639, 0.7151687, 0.0721923];

/// Linear-sRGB luminance of a texel.
pub fn texel_luminance(rgb: [f32; 3]) -> f32 {
    LUMINANCE_WEIGHTS[0] * rgb[0] + LUMINANCE_WEIGHTS[1] * rgb[1] + LUMINANCE_WEIGHTS[2] * rgb[2]
}

/// The sampling tables of one map, ready for upload (see the module docs for the layouts).
#[derive(Clone, Debug, PartialEq)]
pub struct EnvMapSampler {
    pub width: u32,
    pub height: u32,
    /// The `env_cdf` buffer.
    pub cdf: Vec<f32>,
    /// The `env_texels` buffer: (R, G, B, luminance).
    pub texels: Vec<[f32; 4]>,
    /// True when the map's luminance is zero everywhere and the tables sample the uniform
    /// sphere.
    pub uniform: bool,
}

/// Solid angle of one texel of row `y` (f32, the formula the GLSL uses).
pub fn texel_solid_angle(y: u32, width: u32, height: u32) -> f32 {
    let h = height as f32;
    (2.0 * PI / width as f32) * 2.0 * (PI * (y as f32 + 0.5) / h).sin() * (PI / (2.0 * h)).sin()
}

/// The texel (x, y) that direction `dir` (any length > 0) falls in.
pub fn texel_of(dir: Vec3, width: u32, height: u32) -> (u32, u32) {
    // θ = atan2(|ω_xz|, ω_y): accurate near row boundaries and poles (acos is not, on GPUs).
    let pole = dir.x == 0.0 && dir.z == 0.0;
    let theta = if pole {
        if dir.y < 0.0 {
            PI
        } else {
            0.0
        }
    } else {
        (dir.x * dir.x + dir.z * dir.z).sqrt().atan2(dir.y)
    };
    let mut phi = if pole { 0.0 } else { dir.z.atan2(dir.x) };
    if phi < 0.0 {
        phi += 2.0 * PI;
    }
    let u = phi / (2.0 * PI);
    let v = theta / PI;
    let x = ((u * width as f32) as u32).min(width - 1);
    let y = ((v * height as f32) as u32).min(height - 1);
    (x, y)
}

/// The unit direction of (u, v) ∈ [0, 1]² in the map's parametrisation.
pub fn direction_of_uv(u: f32, v: f32) -> Vec3 {
    let (phi, theta) = (2.0 * PI * u, PI * v);
    Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin())
}

/// Largest i in [lo, hi − 1] with cdf[i] ≤ u (cdf[lo] ≤ u assumed), the GLSL's search.
fn search(cdf: &[f32], mut lo: usize, mut hi: usize, u: f32) -> usize {
    while lo + 1 < hi {
        let mid = (lo + hi) / 2;
        if cdf[mid] <= u {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Largest f32 below 1.
const ONE_MINUS_EPSILON: f32 = 1.0 - f32::EPSILON / 2.0;

impl EnvMapSampler {
    /// Build the tables of `map`. Panics if the map is empty or `rgb` has the wrong length
    /// (the scene loader guarantees neither happens); negative or non-finite texels count as
    /// luminance 0 here (the loader rejects them).
    pub fn new(map: &EnvironmentMap) -> EnvMapSampler {
        let (w, h) = (map.width as usize, map.height as usize);
        assert!(w > 0 && h > 0, "empty environment map");
        assert_eq!(map.rgb.len(), w * h, "environment map size mismatch");
        let texels: Vec<[f32; 4]> = map
            .rgb
            .iter()
            .map(|&c| [c[0], c[1], c[2], texel_luminance(c)])
            .collect();
        let lum = |i: usize| -> f64 {
            let y = texels[i][3];
            if y > 0.0 && y.is_finite() {
                y as f64
            } else {
                0.0
            }
        };
        let uniform = (0..w * h).all(|i| lum(i) == 0.0);
        let mut cdf = vec![0.0f32; (h + 1) + h * (w + 1)];
        let mut row_sums = vec![0.0f64; h];
        for y in 0..h {
            let omega = texel_solid_angle(y as u32, map.width, map.height) as f64;
            let weights: Vec<f64> = (0..w)
                .map(|x| if uniform { 1.0 } else { lum(y * w + x) } * omega)
                .collect();
            let sum: f64 = weights.iter().sum();
            row_sums[y] = sum;
            let row = &mut cdf[h + 1 + y * (w + 1)..h + 1 + (y + 1) * (w + 1)];
            let mut acc = 0.0f64;
            for x in 0..w {
                row[x] = if sum > 0.0 {
                    (acc / sum) as f32
                } else {
                    x as f32 / w as f32
                };
                acc += weights[x];
            }
            row[w] = 1.0;
        }
        let total: f64 = row_sums.iter().sum();
        let mut acc = 0.0f64;
        for y in 0..h {
            cdf[y] = (acc / total) as f32;
            acc += row_sums[y];
        }
        cdf[h] = 1.0;
        EnvMapSampler {
            width: map.width,
            height: map.height,
            cdf,
            texels,
            uniform,
        }
    }

    fn row(&self, y: u32) -> &[f32] {
        let (w, h) = (self.width as usize, self.height as usize);
        let start = h + 1 + y as usize * (w + 1);
        &self.cdf[start..start + w + 1]
    }

    /// Probability of choosing texel (x, y).
    pub fn texel_probability(&self, x: u32, y: u32) -> f32 {
        let (pr, row) = (self.cdf[y as usize + 1] - self.cdf[y as usize], self.row(y));
        pr * (row[x as usize + 1] - row[x as usize])
    }

    /// Solid-angle pdf of sampling `dir` (GLSL `env_map_pdf`).
    pub fn pdf(&self, dir: Vec3) -> f32 {
        let (x, y) = texel_of(dir, self.width, self.height);
        self.texel_probability(x, y) / texel_solid_angle(y, self.width, self.height)
    }

    /// Nearest-texel RGB in direction `dir` (GLSL `env_map_rgb`).
    pub fn rgb(&self, dir: Vec3) -> [f32; 3] {
        let (x, y) = texel_of(dir, self.width, self.height);
        let t = self.texels[(y * self.width + x) as usize];
        [t[0], t[1], t[2]]
    }

    /// A direction ∝ luminance from `u` ∈ [0, 1)² and its solid-angle pdf, which is
    /// [`pdf`](Self::pdf) of the returned direction (GLSL `env_map_sample`).
    pub fn sample(&self, u: [f32; 2]) -> (Vec3, f32) {
        let (w, h) = (self.width, self.height);
        let u0 = u[0].clamp(0.0, ONE_MINUS_EPSILON);
        let u1 = u[1].clamp(0.0, ONE_MINUS_EPSILON);
        let y = search(&self.cdf, 0, h as usize, u0) as u32;
        let (c0, c1) = (self.cdf[y as usize], self.cdf[y as usize + 1]);
        let fy = ((u0 - c0) / (c1 - c0)).clamp(0.0, ONE_MINUS_EPSILON);
        let row = self.row(y);
        let x = search(row, 0, w as usize, u1) as u32;
        let (r0, r1) = (row[x as usize], row[x as usize + 1]);
        let fx = ((u1 - r0) / (r1 - r0)).clamp(0.0, ONE_MINUS_EPSILON);
        let dir = texel_direction(x, y, fx, fy, w, h);
        (dir, self.pdf(dir))
    }
}

/// The direction at fractional position (fx, fy) ∈ [0, 1)² of texel (x, y): uniform in φ and
/// in cos θ across the texel (the GLSL's formula).
pub fn texel_direction(x: u32, y: u32, fx: f32, fy: f32, width: u32, height: u32) -> Vec3 {
    let h = height as f32;
    let phi = 2.0 * PI * (x as f32 + fx) / width as f32;
    let theta0 = PI * y as f32 / h;
    // cos θ0 − cos θ1 in the product form (no cancellation near the poles).
    let dcos = 2.0 * (PI * (y as f32 + 0.5) / h).sin() * (PI / (2.0 * h)).sin();
    let cos_theta = (theta0.cos() - fy * dcos).clamp(-1.0, 1.0);
    let sin_theta = ((1.0 - cos_theta) * (1.0 + cos_theta)).max(0.0).sqrt();
    Vec3::new(sin_theta * phi.cos(), cos_theta, sin_theta * phi.sin())
}

/// A synthetic map for tests (unit and GPU): a dim sky gradient, a bright 2×1 spot, a black
/// row and a bright texel in the top (pole) row.
#[doc(hidden)]
pub fn test_map(w: u32, h: u32) -> EnvironmentMap {
    let mut rgb = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let mut c = [0.1 + 0.02 * y as f32, 0.2, 0.3 + 0.01 * x as f32];
            if y == h / 2 {
                c = [0.0; 3];
            }
            if y == h / 3 && (x == w / 4 || x == w / 4 + 1) {
                c = [50.0, 40.0, 30.0];
            }
            if y == 0 && x == 1 {
                c = [5.0, 5.0, 5.0];
            }
            rgb.push(c);
        }
    }
    EnvironmentMap {
        path: std::path::PathBuf::from("test.exr"),
        width: w,
        height: h,
        rgb,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f32 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 40) as f32 / (1u64 << 24) as f32
        }
    }

    /// ∫ pdf dω by the midpoint rule on a fine (φ, cos θ) grid (not aligned with the texels).
    fn integrate_pdf(s: &EnvMapSampler, nphi: usize, ncos: usize) -> f64 {
        let mut sum = 0.0f64;
        for j in 0..ncos {
            let c = 1.0 - 2.0 * (j as f64 + 0.5) / ncos as f64;
            let st = (1.0 - c * c).sqrt();
            for i in 0..nphi {
                let phi = 2.0 * std::f64::consts::PI * (i as f64 + 0.5) / nphi as f64;
                let d = Vec3::new((st * phi.cos()) as f32, c as f32, (st * phi.sin()) as f32);
                sum += s.pdf(d) as f64;
            }
        }
        sum * 4.0 * std::f64::consts::PI / (nphi * ncos) as f64
    }

    #[test]
    fn layout_and_cdf_shape() {
        let s = EnvMapSampler::new(&test_map(8, 6));
        assert_eq!(s.cdf.len(), 7 + 6 * 9);
        assert_eq!(s.texels.len(), 48);
        assert_eq!((s.cdf[0], s.cdf[6]), (0.0, 1.0));
        assert!(s.cdf[..7].windows(2).all(|w| w[0] <= w[1]));
        for y in 0..6 {
            let r = s.row(y);
            assert_eq!((r[0], r[8]), (0.0, 1.0));
            assert!(r.windows(2).all(|w| w[0] <= w[1]));
        }
        // The black row has probability 0 and a uniform conditional CDF.
        assert_eq!(s.cdf[4], s.cdf[3]);
        assert_eq!(s.row(3)[4], 0.5);
        assert!(!s.uniform);
        let total: f64 = (0..6)
            .flat_map(|y| (0..8).map(move |x| (x, y)))
            .map(|(x, y)| s.texel_probability(x, y) as f64)
            .sum();
        assert!((total - 1.0).abs() < 1e-6);
        assert_eq!(s.texels[1][3], texel_luminance([5.0; 3]));
    }

    #[test]
    fn pdf_integrates_to_one() {
        for (w, h) in [(16, 8), (7, 5), (1, 1), (64, 32)] {
            let s = EnvMapSampler::new(&test_map(w, h));
            let i = integrate_pdf(&s, 1024, 1024);
            assert!((i - 1.0).abs() < 5e-3, "{w}x{h}: ∫pdf = {i}");
        }
    }

    #[test]
    fn pdf_is_proportional_to_luminance() {
        let m = test_map(16, 8);
        let s = EnvMapSampler::new(&m);
        // pdf / luminance is the same constant for every lit texel.
        let mut k = None;
        for y in 0..8 {
            for x in 0..16 {
                let lum = texel_luminance(m.rgb[(y * 16 + x) as usize]);
                let d = texel_direction(x, y, 0.5, 0.5, 16, 8);
                assert_eq!(texel_of(d, 16, 8), (x, y));
                let p = s.pdf(d);
                if lum == 0.0 {
                    assert_eq!(p, 0.0);
                    continue;
                }
                let r = p / lum;
                let k0 = *k.get_or_insert(r);
                assert!((r / k0 - 1.0).abs() < 1e-4, "({x},{y}) {r} vs {k0}");
            }
        }
    }

    #[test]
    fn samples_follow_pdf_and_are_consistent() {
        let (w, h) = (16u32, 8u32);
        let s = EnvMapSampler::new(&test_map(w, h));
        let n = 200_000usize;
        let mut counts = vec![0u32; (w * h) as usize];
        let mut rng = Rng(0x1234_5678_9abc_def1);
        for _ in 0..n {
            let (d, pdf) = s.sample([rng.next(), rng.next()]);
            assert!(d.is_finite() && (d.length() - 1.0).abs() < 1e-5);
            assert!(pdf > 0.0 && pdf.is_finite(), "{d:?}");
            assert_eq!(pdf, s.pdf(d));
            let (x, y) = texel_of(d, w, h);
            counts[(y * w + x) as usize] += 1;
        }
        let mut chi2 = 0.0f64;
        let mut dof = 0;
        for y in 0..h {
            for x in 0..w {
                let e = n as f64 * s.texel_probability(x, y) as f64;
                let o = counts[(y * w + x) as usize] as f64;
                if e == 0.0 {
                    assert_eq!(o, 0.0, "texel ({x},{y}) has probability 0");
                    continue;
                }
                chi2 += (o - e) * (o - e) / e;
                dof += 1;
            }
        }
        // 99.9 % quantile of χ² with ~dof degrees of freedom is below dof + 4.5·√(2 dof).
        let limit = dof as f64 + 4.5 * (2.0 * dof as f64).sqrt();
        assert!(chi2 < limit, "χ² = {chi2} over {dof} bins (limit {limit})");
    }

    #[test]
    fn zero_map_is_uniform_sphere() {
        let mut m = test_map(12, 6);
        m.rgb.iter_mut().for_each(|c| *c = [0.0; 3]);
        let s = EnvMapSampler::new(&m);
        assert!(s.uniform);
        let mut rng = Rng(99);
        let mut mean = Vec3::ZERO;
        for _ in 0..20_000 {
            let (d, pdf) = s.sample([rng.next(), rng.next()]);
            assert!((pdf * 4.0 * PI - 1.0).abs() < 1e-4, "{pdf}");
            mean += d;
        }
        assert!((mean / 20_000.0).length() < 0.03, "{mean:?}");
        let d = Vec3::new(0.3, -0.2, 0.9).normalize();
        assert!((s.pdf(d) * 4.0 * PI - 1.0).abs() < 1e-4);
    }

    #[test]
    fn poles_are_finite() {
        for (w, h) in [(16, 8), (4096, 2048), (3, 1)] {
            let s = EnvMapSampler::new(&test_map(w, h));
            for d in [Vec3::Y, -Vec3::Y, Vec3::new(0.0, 2.0, 0.0), Vec3::new(1e-30, 1.0, 0.0)] {
                let p = s.pdf(d);
                assert!(p.is_finite() && p >= 0.0, "{w}x{h} {d:?}: {p}");
                let rgb = s.rgb(d);
                assert!(rgb.iter().all(|c| c.is_finite()));
            }
            assert_eq!(texel_of(Vec3::Y, w, h), (0, 0));
            assert_eq!(texel_of(-Vec3::Y, w, h).1, h - 1);
            for u in [[0.0, 0.0], [0.999_999_9, 0.999_999_9], [1.0, 1.0], [0.5, 0.0]] {
                let (d, p) = s.sample(u);
                assert!(d.is_finite() && p.is_finite(), "{u:?}: {d:?} {p}");
            }
            assert!(texel_solid_angle(0, w, h) > 0.0);
        }
    }

    #[test]
    fn mapping_matches_model_definition() {
        // ω = (sin θ cos φ, cos θ, sin θ sin φ) ↦ (⌊u W⌋, ⌊v H⌋).
        let (w, h) = (8, 4);
        assert_eq!(texel_of(direction_of_uv(0.01, 0.01), w, h), (0, 0));
        assert_eq!(texel_of(direction_of_uv(0.26, 0.3), w, h), (2, 1));
        assert_eq!(texel_of(direction_of_uv(0.99, 0.99), w, h), (7, 3));
        assert_eq!(texel_of(Vec3::X, w, h), (0, 2));
        assert_eq!(texel_of(Vec3::Z, w, h), (2, 2));
        assert_eq!(texel_of(-Vec3::X, w, h), (4, 2));
        assert_eq!(texel_of(-Vec3::Z, w, h), (6, 2));
    }
}
