//! Small statistical building blocks: a value with its standard error, sample moments, and
//! straight-line fits (ordinary least squares and the Huber-weighted robust fit).

use serde::{Deserialize, Serialize};

use crate::error::{AnalysisError, check_all_finite, check_len, check_same_len};

/// An estimated quantity and its one-sigma standard error (same units as the value).
///
/// `std_error` is `f64::INFINITY` when the data do not determine the value (for example a fit
/// parameter confounded with another).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// The estimate.
    pub value: f64,
    /// Its standard error (one sigma).
    pub std_error: f64,
}

impl Estimate {
    /// A value with its standard error.
    pub const fn new(value: f64, std_error: f64) -> Self {
        Self { value, std_error }
    }

    /// Relative standard error `std_error / |value|`.
    pub fn relative_error(&self) -> f64 {
        self.std_error / self.value.abs()
    }

    /// `self / other` with first-order error propagation for independent estimates:
    /// `(σ_q/q)² = (σ_a/a)² + (σ_b/b)²`.
    pub fn ratio(&self, other: &Estimate) -> Estimate {
        let q = self.value / other.value;
        let rel = (self.relative_error().powi(2) + other.relative_error().powi(2)).sqrt();
        Estimate::new(q, (q * rel).abs())
    }

    /// `self · other` with first-order error propagation for independent estimates.
    pub fn product(&self, other: &Estimate) -> Estimate {
        let q = self.value * other.value;
        let rel = (self.relative_error().powi(2) + other.relative_error().powi(2)).sqrt();
        Estimate::new(q, (q * rel).abs())
    }

    /// `k · self` for an exact constant `k`.
    pub fn scale(&self, k: f64) -> Estimate {
        Estimate::new(self.value * k, self.std_error * k.abs())
    }
}

impl std::fmt::Display for Estimate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:.6e} ± {:.2e}", self.value, self.std_error)
    }
}

/// Summary of a sample of scalar values (for example transit times).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Number of values.
    pub count: usize,
    /// Mean, with standard error `s/√n`.
    pub mean: Estimate,
    /// Sample standard deviation `s` (denominator n − 1; 0 for a single value).
    pub std_dev: f64,
    /// Median.
    pub median: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

impl Summary {
    /// Summarises `values`.
    ///
    /// # Errors
    /// Empty input, or a NaN/infinite value (named by index).
    pub fn of(what: &'static str, values: &[f64]) -> Result<Self, AnalysisError> {
        check_all_finite(what, values)?;
        let n = values.len();
        let (mean, m2) = mean_m2(values);
        let var = if n > 1 { m2 / (n - 1) as f64 } else { 0.0 };
        let mut sorted = values.to_vec();
        sorted.sort_unstable_by(f64::total_cmp);
        let median = if n % 2 == 1 {
            sorted[n / 2]
        } else {
            0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
        };
        Ok(Self {
            count: n,
            mean: Estimate::new(mean, (var / n as f64).sqrt()),
            std_dev: var.sqrt(),
            median,
            min: sorted[0],
            max: sorted[n - 1],
        })
    }
}

/// Welford mean and sum of squared deviations.
pub(crate) fn mean_m2(v: &[f64]) -> (f64, f64) {
    let mut mean = 0.0;
    let mut m2 = 0.0;
    for (i, &x) in v.iter().enumerate() {
        let d = x - mean;
        mean += d / (i + 1) as f64;
        m2 += d * (x - mean);
    }
    (mean, m2)
}

/// A straight line `y = intercept + slope · x` fitted to data.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LineFit {
    /// Slope, with standard error.
    pub slope: Estimate,
    /// Intercept, with standard error.
    pub intercept: Estimate,
    /// Coefficient of determination of the (weighted) fit.
    pub r2: f64,
    /// Number of points used.
    pub count: usize,
}

/// Ordinary least-squares line, with standard errors from the residual variance
/// `σ̂² = Σ r² / (n − 2)` (independent, equal-variance errors assumed).
///
/// # Errors
/// Fewer than 3 points, non-finite values, or all `x` equal.
pub fn fit_line(x: &[f64], y: &[f64]) -> Result<LineFit, AnalysisError> {
    check_same_len("line fit (x, y)", x.len(), y.len())?;
    check_len("line fit", x.len(), 3)?;
    check_all_finite("line fit x", x)?;
    check_all_finite("line fit y", y)?;
    weighted_line(x, y, None)
}

fn weighted_line(x: &[f64], y: &[f64], w: Option<&[f64]>) -> Result<LineFit, AnalysisError> {
    let n = x.len();
    let wi = |i: usize| w.map_or(1.0, |w| w[i]);
    let (mut sw, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for i in 0..n {
        sw += wi(i);
        sx += wi(i) * x[i];
        sy += wi(i) * y[i];
    }
    let (mx, my) = (sx / sw, sy / sw);
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let (dx, dy) = (x[i] - mx, y[i] - my);
        sxx += wi(i) * dx * dx;
        sxy += wi(i) * dx * dy;
        syy += wi(i) * dy * dy;
    }
    let spread = x.iter().fold(0.0f64, |m, &v| m.max((v - mx).abs()));
    if !(sxx > 0.0) || spread <= 1e-14 * mx.abs() {
        return Err(AnalysisError::Degenerate {
            what: "line fit",
            detail: format!("all {n} abscissae are equal (x = {mx})"),
        });
    }
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let ssr = (syy - slope * sxy).max(0.0);
    // Weights are relative (scale unknown): σ̂² = Σ w r² / (n − 2), Cov = σ̂² (XᵀWX)⁻¹.
    let s2 = ssr / (n as f64 - 2.0);
    let se_slope = (s2 / sxx).sqrt();
    let se_int = (s2 * (1.0 / sw + mx * mx / sxx)).sqrt();
    let r2 = if syy > 0.0 { 1.0 - ssr / syy } else { 1.0 };
    Ok(LineFit {
        slope: Estimate::new(slope, se_slope),
        intercept: Estimate::new(intercept, se_int),
        r2,
        count: n,
    })
}

/// Robust straight line by Huber-weighted iteratively reweighted least squares.
///
/// Residuals beyond `k = 1.345 ŝ` (ŝ = 1.4826 × median absolute residual) get weight `k/|r|`,
/// which keeps 95 % efficiency on Gaussian noise while bounding the pull of outliers (Huber
/// 1964). Starts from the ordinary least-squares line; at most 50 reweightings.
/// Standard errors are those of the final weighted fit.
///
/// # Errors
/// As [`fit_line`].
pub fn fit_line_robust(x: &[f64], y: &[f64]) -> Result<LineFit, AnalysisError> {
    let mut fit = fit_line(x, y)?;
    let n = x.len();
    let mut w = vec![1.0; n];
    let mut r = vec![0.0; n];
    for _ in 0..50 {
        for i in 0..n {
            r[i] = y[i] - fit.intercept.value - fit.slope.value * x[i];
        }
        let mut abs: Vec<f64> = r.iter().map(|v| v.abs()).collect();
        let mid = abs.len() / 2;
        let (_, med, _) = abs.select_nth_unstable_by(mid, f64::total_cmp);
        let s = 1.4826 * *med;
        if !(s > 0.0) {
            break;
        }
        let k = 1.345 * s;
        for i in 0..n {
            w[i] = if r[i].abs() <= k { 1.0 } else { k / r[i].abs() };
        }
        let next = weighted_line(x, y, Some(&w))?;
        let done = (next.slope.value - fit.slope.value).abs()
            <= 1e-10 * (fit.slope.value.abs() + fit.slope.std_error);
        fit = next;
        if done {
            break;
        }
    }
    Ok(fit)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_fit_matches_closed_form() {
        let x: Vec<f64> = (0..10).map(f64::from).collect();
        let y: Vec<f64> = x
            .iter()
            .map(|&v| 2.0 + 3.0 * v + if v as i32 % 2 == 0 { 0.1 } else { -0.1 })
            .collect();
        let f = fit_line(&x, &y).unwrap();
        assert!((f.slope.value - 3.0).abs() < 0.02);
        // SE of slope for residual sd ≈ 0.1 and Sxx = 82.5
        assert!(f.slope.std_error > 0.005 && f.slope.std_error < 0.02);
        assert!(f.r2 > 0.999);
    }

    #[test]
    fn robust_fit_ignores_outliers() {
        let x: Vec<f64> = (0..50).map(f64::from).collect();
        let mut y: Vec<f64> = x
            .iter()
            .map(|&v| 1.0 - 0.5 * v + 0.01 * (v * 7.1).sin())
            .collect();
        y[10] += 100.0;
        y[40] -= 80.0;
        let plain = fit_line(&x, &y).unwrap();
        let robust = fit_line_robust(&x, &y).unwrap();
        assert!((robust.slope.value + 0.5).abs() < 0.01, "{robust:?}");
        assert!((plain.slope.value + 0.5).abs() > 0.1);
    }

    #[test]
    fn degenerate_lines_are_errors() {
        assert!(matches!(
            fit_line(&[1.0, 1.0, 1.0], &[0.0, 1.0, 2.0]),
            Err(AnalysisError::Degenerate { .. })
        ));
        assert!(matches!(
            fit_line(&[], &[]),
            Err(AnalysisError::Empty { .. })
        ));
        assert!(matches!(
            fit_line(&[0.0, f64::NAN, 1.0], &[0.0, 1.0, 2.0]),
            Err(AnalysisError::NotFinite { index: 1, .. })
        ));
    }

    #[test]
    fn summary_of_values() {
        let s = Summary::of("t", &[1.0, 2.0, 3.0, 4.0]).unwrap();
        assert_eq!(s.median, 2.5);
        assert!((s.mean.value - 2.5).abs() < 1e-15);
        assert!((s.std_dev - (5.0f64 / 3.0).sqrt()).abs() < 1e-12);
    }
}

/// Two-sample Kolmogorov–Smirnov distance sup_t |F_a(t) − F_b(t)| between the empirical
/// distribution functions of `a` and `b` (non-finite values are ignored; 0 when either sample
/// is empty).
pub fn ks_distance(a: &[f64], b: &[f64]) -> f64 {
    let sorted = |v: &[f64]| {
        let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
        s.sort_by(f64::total_cmp);
        s
    };
    let (a, b) = (sorted(a), sorted(b));
    if a.is_empty() || b.is_empty() {
        return 0.0;
    }
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let (mut i, mut j, mut d) = (0, 0, 0.0f64);
    while i < a.len() && j < b.len() {
        // Step past every sample at the next smallest value in both, so ties count together.
        let t = a[i].min(b[j]);
        while i < a.len() && a[i] <= t {
            i += 1;
        }
        while j < b.len() && b[j] <= t {
            j += 1;
        }
        d = d.max((i as f64 / na - j as f64 / nb).abs());
    }
    d
}

/// Critical KS distance of two samples of sizes `na`, `nb` at significance `alpha` (asymptotic
/// c(α) √((na + nb)/(na nb)), c(α) = √(−ln(α/2)/2)): a larger distance rejects "same
/// distribution" at that level.
pub fn ks_critical(na: usize, nb: usize, alpha: f64) -> f64 {
    let (na, nb) = (na as f64, nb as f64);
    (-(alpha / 2.0).ln() / 2.0).sqrt() * ((na + nb) / (na * nb)).sqrt()
}

#[cfg(test)]
mod ks_tests {
    use super::*;

    #[test]
    fn identical_samples_are_at_distance_zero_and_disjoint_ones_at_one() {
        let a = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(ks_distance(&a, &a), 0.0);
        assert_eq!(ks_distance(&a, &[5.0, 6.0]), 1.0);
        assert_eq!(ks_distance(&[], &a), 0.0);
    }

    #[test]
    fn distance_of_shifted_samples_matches_the_hand_count() {
        // F_a jumps at 1..=4, F_b at 2.5..=5.5: largest gap 0.5 at t in [2, 2.5).
        let a = [1.0, 2.0, 3.0, 4.0];
        let b = [2.5, 3.5, 4.5, 5.5];
        assert!((ks_distance(&a, &b) - 0.5).abs() < 1e-15);
        assert!((ks_distance(&b, &a) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn ties_across_samples_are_stepped_together() {
        assert_eq!(ks_distance(&[1.0, 2.0], &[1.0, 2.0, 2.0, 1.0]), 0.0);
    }

    #[test]
    fn critical_value_at_five_percent() {
        // c(0.05) = 1.358; n = m = 1000: 1.358 * sqrt(2/1000) = 0.0607.
        assert!((ks_critical(1000, 1000, 0.05) - 0.0607).abs() < 2e-4);
    }
}
