//! Coherent thin film / multilayer stack (docs/PHYSICS.md §6.5): the GPU packing read by
//! `glsl/bsdf/thin_film.glsl` and an f64 CPU reference (the characteristic-matrix product of
//! §6.5, the partially-coherent single film) used by the tests.
//!
//! # Packing (floats appended to the `spectra` buffer at offset `off`)
//!
//! u32 values are stored as their bits (`f32::from_bits`):
//!
//! | floats | content |
//! |---|---|
//! | `off` | N, the number of layers (u32) |
//! | `off + 1 + 3(j−1)` | thickness d_j of layer j = 1..N, nm (f32, ≥ 0; 0 = layer absent) |
//! | `off + 2 + 3(j−1)` | spectrum index of n_j(λ) (u32) |
//! | `off + 3 + 3(j−1)` | spectrum index of κ_j(λ) (u32, [`NO_SPECTRUM`] for κ = 0) |
//! | `off + 1 + 3N` | spectrum index of the substrate's n(λ) (u32) |
//! | `off + 2 + 3N` | spectrum index of the substrate's κ(λ) (u32, [`NO_SPECTRUM`] for κ = 0) |
//!
//! Layer 1 faces the ambient medium, layer N the substrate; [`stack_len`]`(N) = 3N + 3` floats.
//! The ambient index η₀ (real) is not packed: the GLSL caller passes the medium the ray arrives
//! in. A free-standing film has the ambient medium as its substrate.

/// Spectrum index meaning "κ = 0" (no absorption spectrum).
pub const NO_SPECTRUM: u32 = 0xffff_ffff;

/// One layer: thickness in nm and the spectrum indices of n(λ) and κ(λ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilmLayer {
    pub thickness_nm: f32,
    pub n: u32,
    pub k: u32,
}

/// A stack over a substrate (spectrum indices of the substrate's n and κ).
#[derive(Clone, Debug, PartialEq)]
pub struct FilmStack {
    pub layers: Vec<FilmLayer>,
    pub substrate_n: u32,
    pub substrate_k: u32,
}

/// The layer just above the base of a coated rough material (glsl/bsdf/coated_rough.glsl): the
/// last layer of non-zero thickness, or None when every layer is absent (the bare base).
pub fn medium_above_base(layers: &[crate::scene::FilmLayer]) -> Option<&crate::scene::FilmLayer> {
    layers.iter().rev().find(|l| l.thickness_nm > 0.0)
}

/// Floats taken by a packed stack of `layers` layers.
pub fn stack_len(layers: usize) -> usize {
    3 * layers + 3
}

/// The packed stack (see the module documentation), to append to `spectra`.
pub fn pack_stack(stack: &FilmStack) -> Vec<f32> {
    let mut v = Vec::with_capacity(stack_len(stack.layers.len()));
    v.push(f32::from_bits(stack.layers.len() as u32));
    for l in &stack.layers {
        assert!(
            l.thickness_nm >= 0.0 && l.thickness_nm.is_finite(),
            "film thickness {}",
            l.thickness_nm
        );
        v.push(l.thickness_nm);
        v.push(f32::from_bits(l.n));
        v.push(f32::from_bits(l.k));
    }
    v.push(f32::from_bits(stack.substrate_n));
    v.push(f32::from_bits(stack.substrate_k));
    v
}

/// Minimal f64 complex number for the reference.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct C64 {
    pub re: f64,
    pub im: f64,
}

impl C64 {
    pub const fn new(re: f64, im: f64) -> Self {
        C64 { re, im }
    }
    pub const fn real(re: f64) -> Self {
        C64 { re, im: 0.0 }
    }
    pub fn conj(self) -> Self {
        C64::new(self.re, -self.im)
    }
    pub fn norm2(self) -> f64 {
        self.re * self.re + self.im * self.im
    }
    pub fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
    /// Principal square root (Re ≥ 0).
    pub fn sqrt(self) -> Self {
        let r = self.abs();
        if r == 0.0 {
            return C64::real(0.0);
        }
        let t = (0.5 * (r + self.re.abs())).sqrt();
        let u = 0.5 * self.im / t;
        if self.re >= 0.0 {
            C64::new(t, u)
        } else {
            C64::new(u.abs(), if self.im < 0.0 { -t } else { t })
        }
    }
    /// e^{self}.
    pub fn exp(self) -> Self {
        let m = self.re.exp();
        C64::new(m * self.im.cos(), m * self.im.sin())
    }
}
impl std::ops::Add for C64 {
    type Output = C64;
    fn add(self, b: C64) -> C64 {
        C64::new(self.re + b.re, self.im + b.im)
    }
}
impl std::ops::Sub for C64 {
    type Output = C64;
    fn sub(self, b: C64) -> C64 {
        C64::new(self.re - b.re, self.im - b.im)
    }
}
impl std::ops::Mul for C64 {
    type Output = C64;
    fn mul(self, b: C64) -> C64 {
        C64::new(self.re * b.re - self.im * b.im, self.re * b.im + self.im * b.re)
    }
}
impl std::ops::Mul<f64> for C64 {
    type Output = C64;
    fn mul(self, s: f64) -> C64 {
        C64::new(self.re * s, self.im * s)
    }
}
impl std::ops::Div for C64 {
    type Output = C64;
    fn div(self, b: C64) -> C64 {
        let d = b.norm2();
        C64::new(
            (self.re * b.re + self.im * b.im) / d,
            (self.im * b.re - self.re * b.im) / d,
        )
    }
}
impl std::ops::Neg for C64 {
    type Output = C64;
    fn neg(self) -> C64 {
        C64::new(-self.re, -self.im)
    }
}

/// Polarization.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pol {
    S,
    P,
}

/// q = η cos θ = √(η² − s²), s = η₀ sin θ₀, branch Im q > 0 (Re q > 0 if real), as the oracle.
pub fn kz_forward(n: C64, s: f64) -> C64 {
    let q = (n * n - C64::real(s * s)).sqrt();
    if q.im < -1e-14 || (q.im.abs() <= 1e-14 && q.re < 0.0) {
        -q
    } else {
        q
    }
}

/// Interface amplitudes (r, t) from a into b (tmm / Born & Wolf sign).
pub fn interface(pol: Pol, na: C64, nb: C64, qa: C64, qb: C64) -> (C64, C64) {
    let (ca, cb) = (qa / na, qb / nb);
    match pol {
        Pol::S => {
            let d = na * ca + nb * cb;
            ((na * ca - nb * cb) / d, na * ca * 2.0 / d)
        }
        Pol::P => {
            let d = nb * ca + na * cb;
            ((nb * ca - na * cb) / d, na * ca * 2.0 / d)
        }
    }
}

/// Result of the reference: complex r, t and R = |r|², T (power transmittance).
#[derive(Clone, Copy, Debug)]
pub struct StackRt {
    pub r: C64,
    pub t: C64,
    pub big_r: f64,
    pub big_t: f64,
}

/// The characteristic-matrix product of docs/PHYSICS.md §6.5 in f64 (the oracle's `stack_rt`).
/// `n`: [ambient, layer 1 … N, substrate] (ambient real), `d`: thicknesses in nm of the same
/// entries (ambient and substrate entries ignored), `theta0` in radians, `lambda` in nm.
pub fn stack_rt(pol: Pol, n: &[C64], d: &[f64], theta0: f64, lambda: f64) -> StackRt {
    stack_rt_cos(pol, n, d, theta0.cos(), lambda)
}

/// [`stack_rt`] with the incidence cosine given instead of the angle.
pub fn stack_rt_cos(pol: Pol, n: &[C64], d: &[f64], cos0: f64, lambda: f64) -> StackRt {
    assert!(n.len() >= 2 && d.len() == n.len());
    let sin0 = (1.0 - cos0 * cos0).max(0.0).sqrt();
    let s = n[0].re * sin0;
    let q: Vec<C64> = n
        .iter()
        .enumerate()
        .map(|(j, &nj)| {
            if j == 0 {
                C64::real(n[0].re * cos0)
            } else {
                kz_forward(nj, s)
            }
        })
        .collect();
    let k0 = 2.0 * std::f64::consts::PI / lambda;
    let one = C64::real(1.0);
    let zero = C64::real(0.0);
    let mut m = [[one, zero], [zero, one]];
    let mul = |a: [[C64; 2]; 2], b: [[C64; 2]; 2]| {
        let mut c = [[zero; 2]; 2];
        for i in 0..2 {
            for k in 0..2 {
                c[i][k] = a[i][0] * b[0][k] + a[i][1] * b[1][k];
            }
        }
        c
    };
    for j in 0..n.len() - 1 {
        if j > 0 {
            let delta = q[j] * (k0 * d[j]);
            let i = C64::new(0.0, 1.0);
            m = mul(m, [[(-(i * delta)).exp(), zero], [zero, (i * delta).exp()]]);
        }
        let (r, t) = interface(pol, n[j], n[j + 1], q[j], q[j + 1]);
        m = mul(m, [[one / t, r / t], [r / t, one / t]]);
    }
    let r = m[1][0] / m[0][0];
    let t = one / m[0][0];
    let last = n.len() - 1;
    let (c0, cn) = (q[0] / n[0], q[last] / n[last]);
    let big_t = match pol {
        Pol::S => t.norm2() * (n[last] * cn).re / (n[0] * c0).re,
        Pol::P => t.norm2() * (n[last] * cn.conj()).re / (n[0] * c0.conj()).re,
    };
    StackRt {
        r,
        t,
        big_r: r.norm2(),
        big_t,
    }
}

/// The partially-coherent single film's reflectance (docs/PHYSICS.md §6.5 [D], the oracle's
/// `partially_coherent_film_R`) and the cross term: returns X_aa for `pol` summed over orders
/// 0..=nord with weights μ₁^{(m−m′)²}.
pub fn pc_film_orders(pol: Pol, n0: f64, n1: C64, n2: C64, d: f64, cos0: f64, lambda: f64, nord: usize) -> Vec<C64> {
    let s = n0 * (1.0 - cos0 * cos0).max(0.0).sqrt();
    let (q0, q1, q2) = (C64::real(n0 * cos0), kz_forward(n1, s), kz_forward(n2, s));
    let n0c = C64::real(n0);
    let (r01, t01) = interface(pol, n0c, n1, q0, q1);
    let (r10, t10) = interface(pol, n1, n0c, q1, q0);
    let (r12, _) = interface(pol, n1, n2, q1, q2);
    let e = (C64::new(0.0, 2.0) * q1 * (2.0 * std::f64::consts::PI / lambda * d)).exp();
    let mut a = vec![r01];
    let mut am = t01 * t10 * r12 * e;
    for _ in 1..=nord {
        a.push(am);
        am = am * r12 * r10 * e;
    }
    a
}

/// X_ab = Σ a_m conj(b_m′) μ₁^{(m−m′)²} for two order lists.
pub fn pc_cross(a: &[C64], b: &[C64], mu1: f64) -> C64 {
    let mut x = C64::real(0.0);
    for (m, &am) in a.iter().enumerate() {
        for (k, &bk) in b.iter().enumerate() {
            let dm = m as i64 - k as i64;
            let w = if dm == 0 { 1.0 } else { mu1.powi((dm * dm) as i32) };
            x = x + am * bk.conj() * w;
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packing_layout() {
        let s = FilmStack {
            layers: vec![FilmLayer {
                thickness_nm: 120.0,
                n: 3,
                k: NO_SPECTRUM,
            }],
            substrate_n: 5,
            substrate_k: 6,
        };
        let v = pack_stack(&s);
        assert_eq!(v.len(), stack_len(1));
        assert_eq!(v[0].to_bits(), 1);
        assert_eq!(v[1], 120.0);
        assert_eq!(v[2].to_bits(), 3);
        assert_eq!(v[3].to_bits(), NO_SPECTRUM);
        assert_eq!((v[4].to_bits(), v[5].to_bits()), (5, 6));
    }

    #[test]
    fn soap_film_matches_oracle_table() {
        // thin_film_multilayer.txt §A, 550 nm, 45°: Rs 0.091779, Rp 0.004751, Ts 0.908221.
        let n = [C64::real(1.0), C64::real(1.33), C64::real(1.0)];
        let d = [0.0, 300.0, 0.0];
        let s = stack_rt(Pol::S, &n, &d, 45f64.to_radians(), 550.0);
        let p = stack_rt(Pol::P, &n, &d, 45f64.to_radians(), 550.0);
        assert!((s.big_r - 0.091779).abs() < 6e-7 && (p.big_r - 0.004751).abs() < 6e-7);
        assert!((s.big_t - 0.908221).abs() < 6e-7);
    }
}
