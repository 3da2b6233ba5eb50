//! Pearson chi-square goodness-of-fit test of a direction sampler against its pdf, after
//! Mitsuba 3's `ChiSquareTest` (mitsuba/python/chi2.py):
//! 1. histogram the sampled directions on a grid over (cos θ, φ) ∈ [−1, 1] × [0, 2π);
//! 2. integrate the pdf over every cell by quadrature (done on the GPU by the caller) and scale
//!    by the sample count to get the expected frequencies; discrete (delta) branches and the
//!    like are extra cells with their own expected counts;
//! 3. pool cells with an expected frequency below a threshold (5) into one cell;
//! 4. Pearson's χ² with (cells − 1) degrees of freedom, p-value from the regularized upper
//!    incomplete gamma function; reject if p < α, with α corrected for the number of tests
//!    by Šidák: α' = 1 − (1 − α)^(1/n).
//!
//! Any cell with expected frequency 0 that received samples fails the test outright.

/// Number of cells of a (cos θ, φ) grid and the cell of a direction.
#[derive(Clone, Copy, Debug)]
pub struct SphereGrid {
    pub n_cos: usize,
    pub n_phi: usize,
}

impl SphereGrid {
    pub fn cells(&self) -> usize {
        self.n_cos * self.n_phi
    }

    /// Cell index `ic + n_cos · ip` of a unit direction (cos θ = z, φ = atan2(y, x) ∈ [0, 2π)).
    pub fn cell(&self, d: [f32; 3]) -> usize {
        let c = (d[2] as f64).clamp(-1.0, 1.0);
        let ic = (((c + 1.0) * 0.5 * self.n_cos as f64) as usize).min(self.n_cos - 1);
        let mut phi = (d[1] as f64).atan2(d[0] as f64);
        if phi < 0.0 {
            phi += 2.0 * std::f64::consts::PI;
        }
        let ip = ((phi / (2.0 * std::f64::consts::PI) * self.n_phi as f64) as usize).min(self.n_phi - 1);
        ic + self.n_cos * ip
    }
}

/// Šidák-corrected significance level for one of `tests` independent tests.
pub fn sidak(significance: f64, tests: usize) -> f64 {
    1.0 - (1.0 - significance).powf(1.0 / tests as f64)
}

/// A family of chi-square tests at a family-wise significance of 1 % (Šidák): `p_value(i, c)` runs
/// configuration `c` (the i-th) and returns its p-value; fails naming every rejected one.
pub fn assert_family<C>(configs: &[C], name: impl Fn(&C) -> String, mut p_value: impl FnMut(usize, &C) -> f64) {
    let alpha = sidak(0.01, configs.len());
    eprintln!(
        "{} chi-square tests, significance 0.01, Šidák-corrected per test: {alpha:.3e}",
        configs.len()
    );
    let mut failures = Vec::new();
    for (i, c) in configs.iter().enumerate() {
        let p = p_value(i, c);
        if p < alpha {
            failures.push(format!("{} (p = {p:.2e})", name(c)));
        }
    }
    assert!(
        failures.is_empty(),
        "chi-square rejected at α = {alpha:.2e}: {failures:#?}"
    );
}

#[derive(Clone, Debug)]
pub struct ChiSquareResult {
    pub statistic: f64,
    pub dof: usize,
    pub p_value: f64,
    /// Cells merged into the pooled cell.
    pub pooled: usize,
}

/// Pearson's χ² of observed vs expected frequencies (Mitsuba's pooling rule, threshold
/// `min_expected`). Err if a cell with zero expectation has samples, or nothing is left.
pub fn pearson(observed: &[f64], expected: &[f64], min_expected: f64) -> Result<ChiSquareResult, String> {
    assert_eq!(observed.len(), expected.len());
    let mut idx: Vec<usize> = (0..expected.len()).collect();
    idx.sort_by(|&a, &b| expected[a].partial_cmp(&expected[b]).unwrap());
    let (mut pooled_obs, mut pooled_exp, mut pooled) = (0.0, 0.0, 0usize);
    let (mut chsq, mut dof) = (0.0, 0usize);
    let mut impossible = 0.0;
    for &i in &idx {
        let (o, e) = (observed[i], expected[i]);
        if e <= 0.0 || e.is_nan() {
            impossible += o;
        } else if e < min_expected || (pooled_exp > 0.0 && pooled_exp < min_expected) {
            // low-expectation cells, then larger ones until the pool reaches the threshold
            pooled_obs += o;
            pooled_exp += e;
            pooled += 1;
        } else {
            chsq += (o - e) * (o - e) / e;
            dof += 1;
        }
    }
    if impossible > 0.0 {
        return Err(format!("{impossible} samples in cells with expected frequency 0"));
    }
    if pooled_exp > 0.0 {
        chsq += (pooled_obs - pooled_exp) * (pooled_obs - pooled_exp) / pooled_exp;
        dof += 1;
    }
    if dof < 2 {
        return Err(format!("only {dof} cells left after pooling"));
    }
    let dof = dof - 1;
    Ok(ChiSquareResult {
        statistic: chsq,
        dof,
        p_value: gamma_q(0.5 * dof as f64, 0.5 * chsq),
        pooled,
    })
}

/// ln Γ(x), x > 0: the library's (the Harvey–Shack PSD's Gamma scale mixture uses it too).
pub use glint::scene::materials::surface::ln_gamma;

/// Regularized upper incomplete gamma Q(a, x) = Γ(a, x)/Γ(a) (series for x < a + 1, Lentz's
/// continued fraction otherwise; Numerical Recipes §6.2).
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let gln = ln_gamma(a);
    if x < a + 1.0 {
        let (mut ap, mut sum, mut del) = (a, 1.0 / a, 1.0 / a);
        for _ in 0..100_000 {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if del.abs() < sum.abs() * 1e-15 {
                break;
            }
        }
        1.0 - sum * (-x + a * x.ln() - gln).exp()
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..100_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-15 {
                break;
            }
        }
        (-x + a * x.ln() - gln).exp() * h
    }
}
