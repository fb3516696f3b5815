//! Automatic choice of the time window over which a series is linear in time: the diffusive
//! window of ⟨ΔR²⟩, ⟨Δz²⟩ (thesis Figs 4.27–4.28) and the stationary part of the mean altitude
//! (Fig 4.2). The thesis does not say how it chose its windows (see docs/thesis.md,
//! "Diffusive window").
//!
//! **Algorithm.** The window always ends at the last usable sample `e` (the caller cuts the
//! series before the first exit, where the statistics become biased). Its start is the
//! *earliest* index `i₀` such that the window `[i₀, e)` holds at least `min_points` samples
//! and whose first quarter and remaining three quarters have least-squares slopes `s₁`, `s₂`
//! that agree: `|s₁ − s₂| ≤ tolerance·|s| + 2√(σ²/S₁ + σ²/S₂)` (`s` the slope over the whole
//! window, `Sₖ = Σ(t − t̄)²` over each part, and σ the sample noise from second differences,
//! `σ² = Σ(yᵢ₊₁ − 2yᵢ + yᵢ₋₁)²/(6(n − 2))`, which a smooth trend or curvature barely affects;
//! the parts' own residuals would mistake curvature for noise). Comparing the window's head
//! with its body makes the test most sensitive to what a transient does: bend the start. A pre-diffusive transient curves the early part of the
//! series, so windows that include it fail the test and the start moves later; the earliest
//! passing start gives the longest straight window. Every candidate is evaluated in O(1) from
//! prefix sums, so the search is O(n).
//!
//! **Uncertainty.** The slope's standard error combines the OLS error with the
//! head/body disagreement `|s₁ − s₂|/2` in quadrature, because successive samples of a moment series are
//! strongly correlated (the same particles) and the OLS error alone would be optimistic.

use serde::{Deserialize, Serialize};

use crate::error::AnalysisError;
use crate::stats::Estimate;

/// Options of the window search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WindowOptions {
    /// Fewest samples in a window (≥ 6).
    pub min_points: usize,
    /// Relative tolerance on the head/body slope disagreement.
    pub tolerance: f64,
    /// If set, the window starts at the first sample at or after this time instead of being
    /// searched, s.
    pub start: Option<f64>,
}

impl Default for WindowOptions {
    fn default() -> Self {
        Self {
            min_points: 8,
            tolerance: 0.05,
            start: None,
        }
    }
}

/// A window over which a series was found linear, and the line fitted there.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinearWindow {
    /// First sample index (inclusive).
    pub first: usize,
    /// Last sample index (exclusive).
    pub end: usize,
    /// Time of the first sample, s.
    pub t_start: f64,
    /// Time of the last sample, s.
    pub t_end: f64,
    /// Slope over the window, with the combined standard error (see module docs).
    pub slope: Estimate,
    /// Intercept, with its OLS standard error.
    pub intercept: Estimate,
    /// Relative head/body slope disagreement `|s₁ − s₂|/|s|` (a straightness measure).
    pub curvature: f64,
}

#[derive(Clone, Copy)]
struct Prefix {
    n: f64,
    t: f64,
    y: f64,
    tt: f64,
    ty: f64,
    yy: f64,
}

struct Ols {
    sxx: f64,
    slope: f64,
    se: f64,
    intercept: f64,
    se_intercept: f64,
}

fn ols(p: &[Prefix], i: usize, j: usize) -> Option<Ols> {
    let (a, b) = (p[i], p[j]);
    let n = b.n - a.n;
    if n < 3.0 {
        return None;
    }
    let st = b.t - a.t;
    let sy = b.y - a.y;
    let mt = st / n;
    let my = sy / n;
    let sxx = (b.tt - a.tt) - st * mt;
    let sxy = (b.ty - a.ty) - st * my;
    let syy = (b.yy - a.yy) - sy * my;
    if !(sxx > 0.0) {
        return None;
    }
    let slope = sxy / sxx;
    let s2 = ((syy - slope * sxy).max(0.0)) / (n - 2.0);
    Some(Ols {
        sxx,
        slope,
        se: (s2 / sxx).sqrt(),
        intercept: my - slope * mt,
        se_intercept: (s2 * (1.0 / n + mt * mt / sxx)).sqrt(),
    })
}

/// Finds the linear window of `y(t)` among the first `end` samples (see module docs).
///
/// `t` must be finite and increasing, `y` finite (checked).
///
/// # Errors
/// Fewer than `min_points` samples before `end`, non-finite or non-increasing data, or no
/// window that passes the straightness test (the message gives the best disagreement found).
pub fn find_linear_window(
    what: &'static str,
    t: &[f64],
    y: &[f64],
    end: usize,
    opts: &WindowOptions,
) -> Result<LinearWindow, AnalysisError> {
    crate::error::check_same_len(what, t.len(), y.len())?;
    crate::error::check_all_finite(what, t)?;
    crate::error::check_all_finite(what, y)?;
    if let Some(i) = t.windows(2).position(|w| !(w[1] > w[0])) {
        return Err(AnalysisError::Degenerate {
            what,
            detail: format!(
                "times must increase, but t[{}] = {} follows t[{i}] = {}",
                i + 1,
                t[i + 1],
                t[i]
            ),
        });
    }
    tamis_core::check_non_negative("window tolerance", opts.tolerance)?;
    let min = opts.min_points.max(6);
    let end = end.min(t.len());
    crate::error::check_len(what, end, min)?;
    // Shift t and y to reduce cancellation in the sums.
    let (t0, y0) = (t[0], y[0]);
    let mut p = Vec::with_capacity(end + 1);
    let mut acc = Prefix {
        n: 0.0,
        t: 0.0,
        y: 0.0,
        tt: 0.0,
        ty: 0.0,
        yy: 0.0,
    };
    p.push(acc);
    // Prefix sums of squared second differences centred on each sample.
    let mut d2 = vec![0.0; end + 1];
    for i in 0..end {
        let sd = if i > 0 && i + 1 < end {
            (y[i + 1] - 2.0 * y[i] + y[i - 1]).powi(2)
        } else {
            0.0
        };
        d2[i + 1] = d2[i] + sd;
    }
    for i in 0..end {
        let (ti, yi) = (t[i] - t0, y[i] - y0);
        acc.n += 1.0;
        acc.t += ti;
        acc.y += yi;
        acc.tt += ti * ti;
        acc.ty += ti * yi;
        acc.yy += yi * yi;
        p.push(acc);
    }
    let candidates: Vec<usize> = match opts.start {
        Some(ts) => {
            let i = t[..end].iter().position(|&ti| ti >= ts).unwrap_or(end);
            if end - i < min {
                return Err(AnalysisError::TooFew {
                    what,
                    got: end.saturating_sub(i),
                    need: min,
                });
            }
            vec![i]
        }
        None => (0..=end - min).collect(),
    };
    let forced = opts.start.is_some();
    let mut best = f64::INFINITY;
    for i0 in candidates {
        let mid = i0 + ((end - i0) / 4).max(3);
        let (Some(w), Some(a), Some(b)) = (ols(&p, i0, end), ols(&p, i0, mid), ols(&p, mid, end))
        else {
            continue;
        };
        let diff = (a.slope - b.slope).abs();
        let inner = (end - i0).saturating_sub(2).max(1) as f64;
        let noise2 = (d2[end - 1] - d2[i0 + 1]).max(0.0) / (6.0 * inner);
        let allowed =
            opts.tolerance * w.slope.abs() + 2.0 * (noise2 / a.sxx + noise2 / b.sxx).sqrt();
        let curvature = diff / w.slope.abs();
        best = best.min(curvature);
        if forced || (w.slope != 0.0 && diff <= allowed) {
            let se = (w.se * w.se + 0.25 * diff * diff).sqrt();
            return Ok(LinearWindow {
                first: i0,
                end,
                t_start: t[i0],
                t_end: t[end - 1],
                slope: Estimate::new(w.slope, se),
                intercept: Estimate::new(w.intercept + y0 - w.slope * t0, w.se_intercept),
                curvature,
            });
        }
    }
    Err(AnalysisError::Degenerate {
        what,
        detail: format!(
            "no window of ≥ {min} samples before sample {end} is straight: the smallest \
             head/body slope disagreement is {best:.3} (tolerance {})",
            opts.tolerance
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skips_a_ballistic_transient() {
        // y = t² up to t = 1, then linear with slope 2 (continuous, C¹).
        let t: Vec<f64> = (0..200).map(|i| i as f64 * 0.025).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| {
                if t < 1.0 {
                    t * t
                } else {
                    1.0 + 2.0 * (t - 1.0)
                }
            })
            .collect();
        let w = find_linear_window("test", &t, &y, t.len(), &WindowOptions::default()).unwrap();
        // Most of the transient is skipped; what remains biases the slope by about
        // tolerance/4, which the reported error covers.
        assert!(w.t_start > 0.25 && w.t_start < 1.05, "{w:?}");
        assert!((w.slope.value - 2.0).abs() < 0.04, "{w:?}");
        assert!((w.slope.value - 2.0).abs() < w.slope.std_error, "{w:?}");
        // Forced start.
        let w = find_linear_window(
            "test",
            &t,
            &y,
            t.len(),
            &WindowOptions {
                start: Some(2.0),
                ..Default::default()
            },
        )
        .unwrap();
        assert!((w.slope.value - 2.0).abs() < 1e-9 && w.t_start >= 2.0);
    }

    #[test]
    fn rejects_curved_and_bad_series() {
        let t: Vec<f64> = (0..50).map(f64::from).collect();
        let y: Vec<f64> = t.iter().map(|t| t.powi(3)).collect();
        assert!(find_linear_window("cubic", &t, &y, 50, &WindowOptions::default()).is_err());
        let mut bad = t.clone();
        bad[10] = 9.0;
        assert!(find_linear_window("t", &bad, &y, 50, &WindowOptions::default()).is_err());
        assert!(
            find_linear_window("short", &t[..4], &y[..4], 4, &WindowOptions::default()).is_err()
        );
    }
}
