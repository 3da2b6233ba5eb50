//! Young's double slit with generalized rays (docs/PHYSICS.md §7, paper Fig. 6), CPU only:
//! - (A) the exact Rayleigh–Sommerfeld plane wave through a Gaussian pixel window and (B) the
//!   incoherent sum of exactly diffracted Gaussian beams agree within 1 % of the peak for
//!   d = 150, 300, 800λ;
//! - (B)'s interference term is the plane wave's times μ(d) = exp(−d²/(2σ_c²));
//! - every figure matches `oracles/young_double_slit.py`, whose output is copied verbatim into
//!   `tests/data/young_double_slit.txt`.
//!
//! About 10 s in release (three 8001 × 640 × ~400 beam sums).
use glint::analysis::double_slit::{pattern, Pattern, Setup, Summary, PAPER_SEPARATIONS};

/// One row of the oracle's summary table.
struct OracleRow {
    d: f64,
    mu: f64,
    v_coh: f64,
    v_a: f64,
    v_b: f64,
    rel_max: f64,
    rel_rms: f64,
    i_a0: f64,
    i_b0: f64,
}

/// The oracle's summary rows and its peak-normalised profiles: (d, 'A' | 'B', values at xs).
fn oracle() -> (Vec<OracleRow>, Vec<f64>, Vec<(f64, char, Vec<f64>)>) {
    let text = include_str!("../data/young_double_slit.txt");
    let mut rows = Vec::new();
    let mut profiles = Vec::new();
    let mut xs = Vec::new();
    for line in text.lines() {
        let t: Vec<&str> = line.split_whitespace().collect();
        if t.len() == 9 && t[0].parse::<f64>().is_ok() {
            let v: Vec<f64> = t.iter().map(|s| s.parse().unwrap()).collect();
            rows.push(OracleRow {
                d: v[0],
                mu: v[1],
                v_coh: v[2],
                v_a: v[3],
                v_b: v[4],
                rel_max: v[5],
                rel_rms: v[6],
                i_a0: v[7],
                i_b0: v[8],
            });
        } else if t.first() == Some(&"d") && t.get(1).is_some_and(|s| s.starts_with("x=")) {
            xs = t[1..].iter().map(|s| s[2..].parse().unwrap()).collect();
        } else if let Some(head) = t.first().filter(|h| h.ends_with('A') || h.ends_with('B')) {
            let (d, which) = head.split_at(head.len() - 1);
            if let Ok(d) = d.parse::<f64>() {
                let vals = t[1..].iter().map(|s| s.parse().unwrap()).collect();
                profiles.push((d, which.chars().next().unwrap(), vals));
            }
        }
    }
    assert_eq!(rows.len(), 3, "oracle summary rows");
    assert_eq!(profiles.len(), 6, "oracle profiles");
    (rows, xs, profiles)
}

fn close(name: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "{name}: got {got}, oracle {want} (tolerance {tol})"
    );
}

#[test]
fn double_slit_matches_the_oracle_and_section_7() {
    let setup = Setup::paper();
    close("sigma_p", setup.sigma_p(), 7.9577, 5e-5);
    let (rows, xs, profiles) = oracle();
    let patterns: Vec<(Pattern, Summary)> = PAPER_SEPARATIONS
        .iter()
        .map(|&d| {
            let p = pattern(&setup, d);
            let s = p.summary(&setup);
            (p, s)
        })
        .collect();
    for ((p, s), o) in patterns.iter().zip(&rows) {
        let d = s.d;
        assert_eq!(d, o.d);
        println!(
            "d = {d}: max|A-B|/max A = {:.4e}, rms = {:.4e}, V_A = {:.4}, V_B = {:.4}, mu = {:.4e} measured vs {:.4e}",
            s.rel_max_diff, s.rel_rms_diff, s.visibility_a, s.visibility_b, s.mu_measured, s.mu_predicted
        );
        // §7: A and B agree within 1 % of the peak.
        assert!(
            s.rel_max_diff < 0.01,
            "d = {d}: max |A − B| = {:.3e} of peak",
            s.rel_max_diff
        );
        // The oracle's printed figures (rounded to the digits it prints).
        close(&format!("d={d} mu"), s.mu_predicted, o.mu, 5e-7);
        close(&format!("d={d} V_coh"), s.visibility_coherent, o.v_coh, 5e-5);
        close(&format!("d={d} V_A"), s.visibility_a, o.v_a, 5e-5);
        close(&format!("d={d} V_B"), s.visibility_b, o.v_b, 5e-5);
        close(&format!("d={d} rel max"), s.rel_max_diff, o.rel_max, 6e-4 * o.rel_max);
        close(&format!("d={d} rel rms"), s.rel_rms_diff, o.rel_rms, 6e-4 * o.rel_rms);
        close(&format!("d={d} I_A(0)"), s.i_a0, o.i_a0, 5e-7);
        close(&format!("d={d} I_B(0)"), s.i_b0, o.i_b0, 5e-7);
        for (_, which, vals) in profiles.iter().filter(|pr| pr.0 == d) {
            for (x, want) in xs.iter().zip(vals) {
                let (a, b) = p.normalised_at(*x);
                let got = if *which == 'A' { a } else { b };
                close(&format!("d={d} {which}(x={x})"), got, *want, 5.1e-6);
            }
        }
        // §7: B's interference term is μ(d) times the plane wave's (measured by projection over
        // |x| ≤ 100λ): 0.7544 / 0.3382 / 4.0e-4 against 0.7548 / 0.3247 / 3.35e-4. The
        // tolerance, 6 % of μ plus 1e-4, covers the non-paraxial and envelope terms (4.2 % at
        // d = 300).
        let tol = 0.06 * s.mu_predicted + 1e-4;
        assert!(
            (s.mu_measured - s.mu_predicted).abs() < tol,
            "d = {d}: mu measured {:.4e}, predicted {:.4e}",
            s.mu_measured,
            s.mu_predicted
        );
    }
    // The fringe visibility falls with d.
    let mu: Vec<f64> = patterns.iter().map(|(_, s)| s.mu_measured).collect();
    assert!(mu[0] > mu[1] && mu[1] > mu[2], "{mu:?}");
}
