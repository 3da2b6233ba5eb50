//! Young's double slit with generalized rays (docs/PHYSICS.md §7, the paper's Fig. 6), in 2D with
//! slits infinitely long in y, computed exactly with the Rayleigh–Sommerfeld integral of the
//! first kind:
//!
//!   U(x, z) = (i k z / 2) ∫ U₀(s) H₁⁽¹⁾(k R) / R ds,   R = √((x − s)² + z²)
//!
//! - (A) the ground truth: |U|² of a unit plane wave, integrated over a Gaussian observer window
//!   ("pixel") of std σ_p = z / (k σ_c);
//! - (B) generalized rays: mutually incoherent Gaussian beams ψ(s) = exp(−(s − x₀)² / (4σ_g²)),
//!   each diffracted exactly through the slits, summed in intensity over the beam centres x₀.
//!
//! §7: (A) = (B) in the paraxial limit, with σ_c = 2σ_g, and the interference term is multiplied
//! by μ(d) = exp(−d² / (2σ_c²)). The grids (positions, quadrature steps, the window's taps) are
//! those of `oracles/young_double_slit.py`, so the numbers can be compared with its output.

use std::f64::consts::PI;

/// The experiment's parameters (lengths in wavelengths).
#[derive(Clone, Copy, Debug)]
pub struct Setup {
    pub wavelength: f64,
    /// Slit-to-screen distance z.
    pub distance: f64,
    /// Slit width b.
    pub slit_width: f64,
    /// Intensity std of a generalized ray at the slits, σ_g.
    pub sigma_g: f64,
    /// Aperture quadrature step.
    pub ds: f64,
    /// Screen sampling step.
    pub dx: f64,
    /// Step of the beam centres x₀ in (B).
    pub beam_step: f64,
    /// Screen half-width of the reported pattern.
    pub half_width: f64,
}

impl Setup {
    /// The paper's Fig. 6: λ = 1, z = 10⁴λ, b = 40λ, σ_g = 100λ.
    pub fn paper() -> Setup {
        Setup {
            wavelength: 1.0,
            distance: 1e4,
            slit_width: 40.0,
            sigma_g: 100.0,
            ds: 1.0 / 8.0,
            dx: 0.25,
            beam_step: 4.0,
            half_width: 1000.0,
        }
    }
    pub fn k(&self) -> f64 {
        2.0 * PI / self.wavelength
    }
    /// σ_c = 2σ_g (§7).
    pub fn sigma_c(&self) -> f64 {
        2.0 * self.sigma_g
    }
    /// σ_p = z / (k σ_c) (§7).
    pub fn sigma_p(&self) -> f64 {
        self.distance / (self.k() * self.sigma_c())
    }
    /// μ(d) = exp(−d² / (2σ_c²)) (§7).
    pub fn mu(&self, d: f64) -> f64 {
        (-d * d / (2.0 * self.sigma_c().powi(2))).exp()
    }
}

/// The separations of the paper's Fig. 6.
pub const PAPER_SEPARATIONS: [f64; 3] = [150.0, 300.0, 800.0];

/// numpy's `arange(start, stop, step)`.
fn arange(start: f64, stop: f64, step: f64) -> Vec<f64> {
    let n = ((stop - start) / step).ceil().max(0.0) as usize;
    (0..n).map(|i| start + i as f64 * step).collect()
}

/// H₁⁽¹⁾(x) for large x (Hankel's asymptotic expansion, DLMF 10.17.5 with ν = 1, terms to
/// (8x)⁻³; at x = kz ≈ 6·10⁴ the first omitted term is below 1e-19).
pub fn hankel1_order1(x: f64) -> (f64, f64) {
    let mu = 4.0;
    let t = 1.0 / (8.0 * x);
    let p = 1.0 - (mu - 1.0) * (mu - 9.0) / 2.0 * t * t;
    let q = (mu - 1.0) * t - (mu - 1.0) * (mu - 9.0) * (mu - 25.0) / 6.0 * t * t * t;
    let amp = (2.0 / (PI * x)).sqrt();
    let (s, c) = (x - 0.75 * PI).sin_cos();
    // amp (p + i q)(c + i s)
    (amp * (p * c - q * s), amp * (p * s + q * c))
}

/// One separation's result.
#[derive(Clone, Debug)]
pub struct Pattern {
    pub d: f64,
    /// Screen positions |x| ≤ half_width.
    pub x: Vec<f64>,
    /// (A): the windowed plane-wave intensity.
    pub i_a: Vec<f64>,
    /// (B): the incoherent sum of diffracted Gaussian beams.
    pub i_b: Vec<f64>,
    /// The plane-wave intensity |U|² without the window.
    pub i_coherent: Vec<f64>,
    /// (B)'s interference term Σ 2 Re(U₁ U₂*) over the beams (Uₙ: the part through slit n).
    pub interference_b: Vec<f64>,
    /// The plane wave's interference term 2 Re(U₁ U₂*).
    pub interference_coherent: Vec<f64>,
}

/// Summary figures of one pattern, as the oracle prints them.
#[derive(Clone, Copy, Debug)]
pub struct Summary {
    pub d: f64,
    pub mu_predicted: f64,
    pub visibility_coherent: f64,
    pub visibility_a: f64,
    pub visibility_b: f64,
    /// max |A − B| / max A.
    pub rel_max_diff: f64,
    /// rms(A − B) / rms(A).
    pub rel_rms_diff: f64,
    pub i_a0: f64,
    pub i_b0: f64,
    /// μ measured from (B): its interference term projected on the plane wave's, |x| ≤ 100λ.
    pub mu_measured: f64,
}

/// The oracle's visibility: (max − min)/(max + min) over |x| ≤ 60λ.
fn visibility(x: &[f64], i: &[f64]) -> f64 {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (xv, iv) in x.iter().zip(i) {
        if xv.abs() <= 60.0 {
            lo = lo.min(*iv);
            hi = hi.max(*iv);
        }
    }
    (hi - lo) / (hi + lo)
}

/// Computes (A) and (B) for slit separation `d`.
pub fn pattern(setup: &Setup, d: f64) -> Pattern {
    let Setup {
        distance: z,
        slit_width: b,
        sigma_g,
        ds,
        dx,
        beam_step,
        half_width,
        ..
    } = *setup;
    let k = setup.k();
    let sigma_p = setup.sigma_p();
    // Aperture quadrature points, slit 1 then slit 2 (mid-point rule).
    let slit1 = arange(-d / 2.0 - b / 2.0 + ds / 2.0, -d / 2.0 + b / 2.0, ds);
    let slit2 = arange(d / 2.0 - b / 2.0 + ds / 2.0, d / 2.0 + b / 2.0, ds);
    let n1 = slit1.len();
    let s: Vec<f64> = slit1.into_iter().chain(slit2).collect();
    // The screen extends past the reported range by the window's reach.
    let x_fine = arange(-half_width - 400.0, half_width + 400.0 + 1e-9, dx);
    let x0 = arange(-d / 2.0 - 6.0 * sigma_g, d / 2.0 + 6.0 * sigma_g + 1e-9, beam_step);
    // Beam profiles at the aperture, [beam][s].
    let g: Vec<Vec<f64>> = x0
        .iter()
        .map(|&c| {
            s.iter()
                .map(|&sv| (-(sv - c).powi(2) / (4.0 * sigma_g * sigma_g)).exp())
                .collect()
        })
        .collect();
    let beam_norm = beam_step / (sigma_g * (2.0 * PI).sqrt());

    let mut i_coh_fine = Vec::with_capacity(x_fine.len());
    let (mut x, mut i_b, mut i_coh, mut t_b, mut t_coh) = (vec![], vec![], vec![], vec![], vec![]);
    let (mut hr, mut hi) = (vec![0.0; s.len()], vec![0.0; s.len()]);
    for &xv in &x_fine {
        // RS kernel row: (i k z / 2) H₁(kR)/R ds.
        for (j, &sv) in s.iter().enumerate() {
            let r = ((xv - sv).powi(2) + z * z).sqrt();
            let (a, bb) = hankel1_order1(k * r);
            let f = k * z / 2.0 / r * ds;
            hr[j] = -bb * f;
            hi[j] = a * f;
        }
        let sum = |v: &[f64]| v.iter().sum::<f64>();
        let (u1r, u1i) = (sum(&hr[..n1]), sum(&hi[..n1]));
        let (u2r, u2i) = (sum(&hr[n1..]), sum(&hi[n1..]));
        i_coh_fine.push((u1r + u2r).powi(2) + (u1i + u2i).powi(2));
        if xv.abs() > half_width {
            continue;
        }
        x.push(xv);
        i_coh.push(*i_coh_fine.last().unwrap());
        t_coh.push(2.0 * (u1r * u2r + u1i * u2i));
        let (mut ib, mut tb) = (0.0, 0.0);
        for gj in &g {
            let (b1r, b1i) = dot2(&hr[..n1], &hi[..n1], &gj[..n1]);
            let (b2r, b2i) = dot2(&hr[n1..], &hi[n1..], &gj[n1..]);
            ib += (b1r + b2r).powi(2) + (b1i + b2i).powi(2);
            tb += 2.0 * (b1r * b2r + b1i * b2i);
        }
        i_b.push(ib * beam_norm);
        t_b.push(tb * beam_norm);
    }
    // (A): the Gaussian window, with the oracle's taps and numpy's convolve(..., 'same').
    let ker_x = arange(-6.0 * sigma_p, 6.0 * sigma_p + 1e-9, dx);
    let mut ker: Vec<f64> = ker_x.iter().map(|t| (-0.5 * (t / sigma_p).powi(2)).exp()).collect();
    let ksum: f64 = ker.iter().sum();
    ker.iter_mut().for_each(|w| *w /= ksum);
    let shift = (ker.len() - 1) / 2;
    let first = x_fine.iter().position(|&v| v.abs() <= half_width).unwrap_or(0);
    let i_a = (0..x.len())
        .map(|n| {
            let i = first + n + shift;
            ker.iter()
                .enumerate()
                .filter_map(|(m, w)| i.checked_sub(m).and_then(|j| i_coh_fine.get(j)).map(|v| v * w))
                .sum()
        })
        .collect();
    Pattern {
        d,
        x,
        i_a,
        i_b,
        i_coherent: i_coh,
        interference_b: t_b,
        interference_coherent: t_coh,
    }
}

/// (Σ a·w, Σ b·w) with four independent partial sums, so the loop vectorises.
fn dot2(a: &[f64], b: &[f64], w: &[f64]) -> (f64, f64) {
    let (mut sa, mut sb) = ([0.0f64; 4], [0.0f64; 4]);
    let n = w.len() / 4 * 4;
    for ((ca, cb), cw) in a[..n]
        .chunks_exact(4)
        .zip(b[..n].chunks_exact(4))
        .zip(w[..n].chunks_exact(4))
    {
        for l in 0..4 {
            sa[l] += ca[l] * cw[l];
            sb[l] += cb[l] * cw[l];
        }
    }
    let (mut ra, mut rb) = (sa.iter().sum::<f64>(), sb.iter().sum::<f64>());
    for i in n..w.len() {
        ra += a[i] * w[i];
        rb += b[i] * w[i];
    }
    (ra, rb)
}

impl Pattern {
    pub fn summary(&self, setup: &Setup) -> Summary {
        let peak = self.i_a.iter().cloned().fold(0.0, f64::max);
        let max_diff = self
            .i_a
            .iter()
            .zip(&self.i_b)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let n = self.x.len() as f64;
        let rms = |v: &mut dyn Iterator<Item = f64>| (v.map(|t| t * t).sum::<f64>() / n).sqrt();
        let rel_rms_diff =
            rms(&mut self.i_a.iter().zip(&self.i_b).map(|(a, b)| a - b)) / rms(&mut self.i_a.iter().copied());
        let i0 = self
            .x
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .map_or(0, |p| p.0);
        let (mut num, mut den) = (0.0, 0.0);
        for ((xv, tb), tc) in self.x.iter().zip(&self.interference_b).zip(&self.interference_coherent) {
            if xv.abs() <= 100.0 {
                num += tb * tc;
                den += tc * tc;
            }
        }
        Summary {
            d: self.d,
            mu_predicted: setup.mu(self.d),
            visibility_coherent: visibility(&self.x, &self.i_coherent),
            visibility_a: visibility(&self.x, &self.i_a),
            visibility_b: visibility(&self.x, &self.i_b),
            rel_max_diff: max_diff / peak,
            rel_rms_diff,
            i_a0: self.i_a[i0],
            i_b0: self.i_b[i0],
            mu_measured: num / den,
        }
    }

    /// (I_A, I_B) / max I_A at the screen sample nearest `x`.
    pub fn normalised_at(&self, x: f64) -> (f64, f64) {
        let peak = self.i_a.iter().cloned().fold(0.0, f64::max);
        let i = self
            .x
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - x).abs().total_cmp(&(b.1 - x).abs()))
            .map_or(0, |p| p.0);
        (self.i_a[i] / peak, self.i_b[i] / peak)
    }

    /// CSV: x, I_A, I_B, the unwindowed plane-wave intensity, and (B)'s and the plane wave's
    /// interference terms.
    pub fn csv(&self) -> String {
        let mut s = String::from("x,i_a,i_b,i_coherent,interference_b,interference_coherent\n");
        for i in 0..self.x.len() {
            s += &format!(
                "{},{:.8e},{:.8e},{:.8e},{:.8e},{:.8e}\n",
                self.x[i],
                self.i_a[i],
                self.i_b[i],
                self.i_coherent[i],
                self.interference_b[i],
                self.interference_coherent[i]
            );
        }
        s
    }
}

impl Summary {
    pub const CSV_HEADER: &'static str =
        "d,mu_predicted,mu_measured,visibility_coherent,visibility_a,visibility_b,rel_max_diff,rel_rms_diff,i_a0,i_b0";

    pub fn csv_row(&self) -> String {
        format!(
            "{},{:.6e},{:.6e},{:.6},{:.6},{:.6},{:.6e},{:.6e},{:.8},{:.8}",
            self.d,
            self.mu_predicted,
            self.mu_measured,
            self.visibility_coherent,
            self.visibility_a,
            self.visibility_b,
            self.rel_max_diff,
            self.rel_rms_diff,
            self.i_a0,
            self.i_b0
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arange_matches_numpy_lengths() {
        assert_eq!(arange(-1400.0, 1400.0 + 1e-9, 0.25).len(), 11201);
        assert_eq!(arange(-95.0 + 1.0 / 16.0, -55.0, 0.125).len(), 320);
        assert_eq!(arange(-750.0, 750.0 + 1e-9, 4.0).len(), 376);
    }

    #[test]
    fn hankel_asymptotic_matches_reference_values() {
        // J₁ and Y₁ from mpmath at 30 digits. At x = 100 the truncated series is good to ~1e-10
        // (first omitted term); at 1000 to ~1e-14.
        for (x, j1, y1, tol) in [
            (100.0, -0.077_145_352_014_112_16, -0.020_372_312_002_759_793, 1e-9),
            (1000.0, 0.004_728_311_907_089_524, -0.024_784_331_292_351_779, 1e-14),
        ] {
            let (re, im) = hankel1_order1(x);
            assert!((re - j1).abs() < tol && (im - y1).abs() < tol, "x = {x}: {re} {im}");
        }
    }
}
