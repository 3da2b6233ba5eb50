//! Reading error curves: where a curve reaches a given error (log-log interpolation), the
//! equal-error ratio of two modes, and a curve's log-log slope.
//!
//! A curve is a list of (x, error) points with x increasing (x = seconds or spp).

/// How a crossing was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CrossingKind {
    /// Between two measured points (log-log interpolation).
    Interpolated,
    /// Past the last point, on the log-log line fitted to the last half of the points.
    Extrapolated,
    /// The first point is already at or below the level: x is the first point's, an upper bound.
    AtFirstPoint,
}

/// Where a curve reaches an error level.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    pub x: f64,
    pub kind: CrossingKind,
}

/// log-log linear interpolation of x at error `e` between (x0, e0) and (x1, e1).
fn interpolate(x0: f64, e0: f64, x1: f64, e1: f64, e: f64) -> f64 {
    let (lx0, lx1, le0, le1) = (x0.ln(), x1.ln(), e0.ln(), e1.ln());
    if (le1 - le0).abs() < 1e-300 {
        return x0;
    }
    (lx0 + (e.ln() - le0) * (lx1 - lx0) / (le1 - le0)).exp()
}

fn valid(curve: &[(f64, f64)]) -> Vec<(f64, f64)> {
    curve
        .iter()
        .copied()
        .filter(|(x, e)| x.is_finite() && e.is_finite() && *x > 0.0 && *e > 0.0)
        .collect()
}

/// Least-squares slope and intercept of ln e against ln x.
pub fn log_log_fit(curve: &[(f64, f64)]) -> Option<(f64, f64)> {
    let p = valid(curve);
    if p.len() < 2 {
        return None;
    }
    let n = p.len() as f64;
    let (mx, my) = p
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, e)| (a + x.ln() / n, b + e.ln() / n));
    let sxx: f64 = p.iter().map(|(x, _)| (x.ln() - mx).powi(2)).sum();
    let sxy: f64 = p.iter().map(|(x, e)| (x.ln() - mx) * (e.ln() - my)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    Some((slope, my - slope * mx))
}

/// The log-log slope of the last `fraction` of a curve's points (at least two): ≈ −1 for an
/// unbiased Monte Carlo estimator's MSE, ≈ 0 where a bias dominates.
pub fn tail_slope(curve: &[(f64, f64)], fraction: f64) -> Option<f64> {
    let p = valid(curve);
    let n = ((p.len() as f64 * fraction).ceil() as usize).clamp(2, p.len().max(2));
    if p.len() < 2 {
        return None;
    }
    log_log_fit(&p[p.len() - n..]).map(|f| f.0)
}

/// The first x at which the curve's error falls to `target`.
pub fn x_at_error(curve: &[(f64, f64)], target: f64) -> Option<Crossing> {
    let p = valid(curve);
    if p.is_empty() || !(target > 0.0 && target.is_finite()) {
        return None;
    }
    if p[0].1 <= target {
        return Some(Crossing {
            x: p[0].0,
            kind: CrossingKind::AtFirstPoint,
        });
    }
    for w in p.windows(2) {
        let ((x0, e0), (x1, e1)) = (w[0], w[1]);
        if e1 <= target {
            return Some(Crossing {
                x: interpolate(x0, e0, x1, e1, target),
                kind: CrossingKind::Interpolated,
            });
        }
    }
    let (slope, intercept) = log_log_fit(&p[p.len() / 2..])?;
    if slope >= 0.0 {
        return None;
    }
    Some(Crossing {
        x: ((target.ln() - intercept) / slope).exp(),
        kind: CrossingKind::Extrapolated,
    })
}

/// The equal-error comparison of a mode against another: the error `other` reaches at the end
/// of its curve, and where `mode` reaches that error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EqualError {
    /// The error of `other` at its last point.
    pub target_error: f64,
    /// x of `other`'s last point.
    pub other_x: f64,
    /// Where `mode` reaches `target_error`.
    pub mode_x: Crossing,
    /// other_x / mode_x: how many times less time (or fewer spp) `mode` needs for that error
    /// (a lower bound when `mode_x` is [`CrossingKind::AtFirstPoint`]).
    pub ratio: f64,
}

/// The equal-error ratio of `mode` against `other` (see [`EqualError`]); `None` when `mode`
/// never reaches `other`'s final error, not even by extrapolation.
pub fn equal_error(mode: &[(f64, f64)], other: &[(f64, f64)]) -> Option<EqualError> {
    let &(other_x, target_error) = valid(other).last()?;
    let mode_x = x_at_error(mode, target_error)?;
    Some(EqualError {
        target_error,
        other_x,
        mode_x,
        ratio: other_x / mode_x.x,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// e = a x^s sampled at x = 1, 2, 4, ...
    fn power_curve(a: f64, s: f64, n: u32) -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| 2f64.powi(i as i32))
            .map(|x| (x, a * x.powf(s)))
            .collect()
    }

    #[test]
    fn interpolation_is_exact_on_power_laws() {
        let c = power_curve(0.5, -1.0, 8);
        let hit = x_at_error(&c, 0.5 / 10.0).unwrap();
        assert_eq!(hit.kind, CrossingKind::Interpolated);
        assert!((hit.x - 10.0).abs() < 1e-9, "{hit:?}");
        assert!((tail_slope(&c, 0.5).unwrap() + 1.0).abs() < 1e-12);
    }

    #[test]
    fn equal_error_ratio_of_two_power_laws() {
        // Sample-solve: e = 0.1/t; other: e = 1/t up to t = 64, so it ends at 1/64, which
        // sample-solve reaches at t = 6.4: ratio 10.
        let ss = power_curve(0.1, -1.0, 8);
        let other = power_curve(1.0, -1.0, 7);
        let r = equal_error(&ss, &other).unwrap();
        assert!((r.target_error - 1.0 / 64.0).abs() < 1e-15);
        assert_eq!(r.other_x, 64.0);
        assert!(
            (r.mode_x.x - 6.4).abs() < 1e-9 && r.mode_x.kind == CrossingKind::Interpolated,
            "{r:?}"
        );
        assert!((r.ratio - 10.0).abs() < 1e-9);
    }

    #[test]
    fn extrapolates_past_the_last_point_and_refuses_a_plateau() {
        let ss = power_curve(1.0, -1.0, 4); // ends at e = 1/8
        let hit = x_at_error(&ss, 1.0 / 32.0).unwrap();
        assert!(
            hit.kind == CrossingKind::Extrapolated && (hit.x - 32.0).abs() < 1e-9,
            "{hit:?}"
        );
        // Already below the level at the first point: the first x, as a bound.
        let hit = x_at_error(&ss, 2.0).unwrap();
        assert_eq!((hit.x, hit.kind), (1.0, CrossingKind::AtFirstPoint));
        let plateau: Vec<(f64, f64)> = (0..6).map(|i| (2f64.powi(i), 0.2)).collect();
        assert_eq!(x_at_error(&plateau, 0.1), None);
        assert_eq!(tail_slope(&plateau, 0.5), Some(0.0));
    }

    #[test]
    fn noisy_curve_uses_the_first_crossing() {
        let c = vec![(1.0, 1.0), (2.0, 0.4), (4.0, 0.6), (8.0, 0.1)];
        let hit = x_at_error(&c, 0.5).unwrap();
        let expect = (2f64.ln() * (0.5f64.ln() / 0.4f64.ln())).exp();
        assert!((hit.x - expect).abs() < 1e-12, "{hit:?} vs {expect}");
    }
}
