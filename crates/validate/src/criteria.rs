//! Criteria with power: every check of the registry is one of these functions, fixed before the
//! runs, and every one of them can say [`Verdict::Disagrees`].
//!
//! Common rules:
//! - A series is a list of points `(x, y ± σ)`; σ is the standard error over seeds
//!   ([`crate::observables::combine`]). A point whose runs failed or whose observable could
//!   not be estimated stays in the series as a failure: any failed point makes the check
//!   inconclusive, naming it. Points are never dropped silently.
//! - No verdict on fewer than three points (four for a curvature test, eight for a piecewise
//!   fit with three breakpoints).
//! - Significance is 2σ ([`Z`]). Fits are weighted least squares with weights 1/σ²; their
//!   covariance is scaled up by χ²/dof when the points scatter more than their error bars
//!   (model error counts as error, never as evidence).

use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};
use tamis_analysis::Estimate;

use crate::verdict::{Outcome, Verdict};

/// Significance threshold, in standard errors.
pub const Z: f64 = 2.0;

/// One point of a series: an abscissa and either a measured value or why there is none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// Abscissa (N_p, D/d, e_pg…).
    pub x: f64,
    /// The measured value with its standard error, or why it is missing.
    pub y: Result<Estimate, String>,
}

impl Point {
    /// A measured point.
    pub fn ok(x: f64, y: Estimate) -> Self {
        Self { x, y: Ok(y) }
    }

    /// A point that failed, and why.
    pub fn failed(x: f64, why: impl Into<String>) -> Self {
        Self {
            x,
            y: Err(why.into()),
        }
    }
}

/// A labelled list of points.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Series {
    /// Label (e.g. "N = 1000").
    pub label: String,
    /// Points in any order.
    pub points: Vec<Point>,
}

impl Series {
    /// A series.
    pub fn new(label: impl Into<String>, points: Vec<Point>) -> Self {
        Self {
            label: label.into(),
            points,
        }
    }

    /// The points with `lo <= x <= hi`.
    pub fn range(&self, lo: f64, hi: f64) -> Series {
        Series {
            label: self.label.clone(),
            points: self
                .points
                .iter()
                .filter(|p| p.x >= lo && p.x <= hi)
                .cloned()
                .collect(),
        }
    }

    /// The series with `f` applied to every abscissa (e.g. x ↦ x⁻³).
    pub fn map_x(&self, f: impl Fn(f64) -> f64) -> Series {
        Series {
            label: self.label.clone(),
            points: self
                .points
                .iter()
                .map(|p| Point {
                    x: f(p.x),
                    y: p.y.clone(),
                })
                .collect(),
        }
    }

    /// The measured points, sorted by x, or the reason the series cannot be judged: a failed
    /// point (named), or fewer than `min` points.
    pub fn usable(&self, min: usize) -> Result<Vec<(f64, Estimate)>, String> {
        let failed: Vec<String> = self
            .points
            .iter()
            .filter_map(|p| p.y.as_ref().err().map(|e| format!("x = {}: {e}", fmt(p.x))))
            .collect();
        if !failed.is_empty() {
            return Err(format!(
                "{} of {} points failed ({})",
                failed.len(),
                self.points.len(),
                failed.join("; ")
            ));
        }
        let mut v: Vec<(f64, Estimate)> = self
            .points
            .iter()
            .filter_map(|p| p.y.as_ref().ok().map(|y| (p.x, *y)))
            .filter(|(x, y)| x.is_finite() && y.value.is_finite())
            .collect();
        if v.len() < min {
            return Err(format!(
                "{} point(s); this criterion needs at least {min}",
                v.len()
            ));
        }
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(v)
    }
}

/// Expected direction of a trend.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Direction {
    /// y rises with x.
    Increasing,
    /// y falls with x.
    Decreasing,
}

impl Direction {
    fn sign(self) -> f64 {
        match self {
            Self::Increasing => 1.0,
            Self::Decreasing => -1.0,
        }
    }

    fn word(self) -> &'static str {
        match self {
            Self::Increasing => "rises",
            Self::Decreasing => "falls",
        }
    }
}

/// A weighted polynomial fit: coefficients (constant first) and their covariance.
#[derive(Debug, Clone, PartialEq)]
pub struct PolyFit {
    /// Coefficients c₀, c₁, … of y = Σ cₖ xᵏ.
    pub coef: Vec<f64>,
    /// Covariance matrix of the coefficients (scaled by max(1, χ²/dof)).
    pub cov: Vec<Vec<f64>>,
    /// χ² per degree of freedom of the fit (NaN without degrees of freedom).
    pub chi2_dof: f64,
}

impl PolyFit {
    /// Standard error of coefficient `k`.
    pub fn se(&self, k: usize) -> f64 {
        self.cov[k][k].max(0.0).sqrt()
    }
}

/// Weighted least-squares polynomial of `degree` through `(x, y ± σ)`. Points with σ = 0 get
/// the smallest positive σ of the set (or 1 if all are 0: an unweighted fit). `None` if the
/// normal equations are singular or there are not more points than coefficients.
pub fn poly_fit(pts: &[(f64, Estimate)], degree: usize) -> Option<PolyFit> {
    let m = degree + 1;
    if pts.len() <= m {
        return None;
    }
    // Centre and scale x so the normal equations stay well conditioned.
    let (lo, hi) = pts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
    let c = 0.5 * (lo + hi);
    let h = (0.5 * (hi - lo)).max(f64::MIN_POSITIVE);
    let s_min = pts
        .iter()
        .map(|p| p.1.std_error)
        .filter(|s| *s > 0.0 && s.is_finite())
        .fold(f64::INFINITY, f64::min);
    let s_min = if s_min.is_finite() { s_min } else { 1.0 };
    let mut a = vec![vec![0.0; m]; m];
    let mut b = vec![0.0; m];
    for &(x, y) in pts {
        let s = if y.std_error > 0.0 && y.std_error.is_finite() {
            y.std_error
        } else {
            s_min
        };
        let w = 1.0 / (s * s);
        let u = (x - c) / h;
        let pw: Vec<f64> = (0..m).map(|k| u.powi(k as i32)).collect();
        for i in 0..m {
            b[i] += w * pw[i] * y.value;
            for j in 0..m {
                a[i][j] += w * pw[i] * pw[j];
            }
        }
    }
    let inv = invert(&a)?;
    let cu: Vec<f64> = (0..m)
        .map(|i| (0..m).map(|j| inv[i][j] * b[j]).sum())
        .collect();
    let mut chi2 = 0.0;
    for &(x, y) in pts {
        let s = if y.std_error > 0.0 && y.std_error.is_finite() {
            y.std_error
        } else {
            s_min
        };
        let u = (x - c) / h;
        let f: f64 = (0..m).map(|k| cu[k] * u.powi(k as i32)).sum();
        chi2 += ((y.value - f) / s).powi(2);
    }
    let dof = (pts.len() - m) as f64;
    let chi2_dof = chi2 / dof;
    let scale = chi2_dof.max(1.0);
    // Back from u = (x − c)/h to x: y = Σ cuₖ ((x − c)/h)ᵏ = Σ coefⱼ xʲ through the linear map T.
    let mut t = vec![vec![0.0; m]; m]; // coef = T · cu
    for k in 0..m {
        // ((x − c)/h)^k = h^-k Σ_j C(k, j) x^j (−c)^(k−j)
        for j in 0..=k {
            t[j][k] += binom(k, j) * (-c).powi((k - j) as i32) / h.powi(k as i32);
        }
    }
    let coef: Vec<f64> = (0..m)
        .map(|j| (0..m).map(|k| t[j][k] * cu[k]).sum())
        .collect();
    let mut cov = vec![vec![0.0; m]; m];
    for i in 0..m {
        for j in 0..m {
            let mut s = 0.0;
            for k in 0..m {
                for l in 0..m {
                    s += t[i][k] * inv[k][l] * t[j][l];
                }
            }
            cov[i][j] = s * scale;
        }
    }
    Some(PolyFit {
        coef,
        cov,
        chi2_dof,
    })
}

fn binom(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// Gauss–Jordan inverse of a small symmetric positive matrix.
fn invert(a: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let n = a.len();
    let mut m: Vec<Vec<f64>> = a.to_vec();
    let mut inv: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
        .collect();
    for col in 0..n {
        let piv = (col..n).max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))?;
        if m[piv][col].abs() < 1e-300 || !m[piv][col].is_finite() {
            return None;
        }
        m.swap(col, piv);
        inv.swap(col, piv);
        let p = m[col][col];
        for j in 0..n {
            m[col][j] /= p;
            inv[col][j] /= p;
        }
        for i in 0..n {
            if i != col {
                let f = m[i][col];
                for j in 0..n {
                    m[i][j] -= f * m[col][j];
                    inv[i][j] -= f * inv[col][j];
                }
            }
        }
    }
    Some(inv)
}

/// Short number formatting for reports (4 significant digits).
pub fn fmt(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if (1e-3..1e5).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.3e}")
    }
}

/// `value ± error` for reports.
pub fn fmt_est(e: Estimate) -> String {
    format!("{} ± {}", fmt(e.value), fmt(e.std_error))
}

/// Relative change of y over the x range implied by a line: Δ = b (x_max − x_min) / |ȳ|, with
/// its standard error.
fn relative_change(pts: &[(f64, Estimate)], fit: &PolyFit) -> (f64, f64) {
    let span = pts.last().map_or(0.0, |p| p.0) - pts.first().map_or(0.0, |p| p.0);
    let mean = pts.iter().map(|p| p.1.value).sum::<f64>() / pts.len() as f64;
    let scale = span / mean.abs().max(f64::MIN_POSITIVE);
    (fit.coef[1] * scale, fit.se(1) * scale.abs())
}

/// A monotone trend: y rises (or falls) with x by at least `min_change` (relative change of
/// the fitted line over the x range; 0 accepts any significant change).
///
/// - agrees: the weighted slope has the stated sign beyond [`Z`]σ, and the change is not
///   significantly below `min_change` (its upper bound reaches it);
/// - disagrees: the slope has the opposite sign beyond Zσ, or the change is significantly
///   smaller than `min_change` (upper bound below it: too flat);
/// - inconclusive otherwise, or on fewer than 3 points or any failed point.
pub fn trend(s: &Series, dir: Direction, min_change: f64) -> Outcome {
    let pts = match s.usable(3) {
        Ok(p) => p,
        Err(e) => return Outcome::inconclusive(format!("{}: {e}", s.label)),
    };
    let Some(fit) = poly_fit(&pts, 1) else {
        return Outcome::inconclusive(format!("{}: the line fit is singular", s.label));
    };
    let (b, se) = (fit.coef[1], fit.se(1));
    let (d, sd) = relative_change(&pts, &fit);
    let signed = d * dir.sign();
    let measured = format!(
        "{}: slope {} ± {} ({:.1}σ), change over [{}, {}] {:+.1} ± {:.1} % ({} points)",
        s.label,
        fmt(b),
        fmt(se),
        b / se.max(f64::MIN_POSITIVE),
        fmt(pts[0].0),
        fmt(pts[pts.len() - 1].0),
        100.0 * d,
        100.0 * sd,
        pts.len()
    );
    let verdict = if signed < -Z * sd {
        Verdict::Disagrees
    } else if signed + Z * sd < min_change {
        // Covers also an insignificant slope with a tight error bar: flat where a trend of at
        // least `min_change` was claimed.
        Verdict::Disagrees
    } else if signed > Z * sd {
        Verdict::Agrees
    } else {
        Verdict::Inconclusive
    };
    Outcome::new(verdict, measured)
}

/// Words for [`trend`]'s criterion.
pub fn trend_criterion(dir: Direction, min_change: f64) -> String {
    format!(
        "{} (weighted slope beyond {Z}σ; disagrees if reversed beyond {Z}σ or if the change over the range is below {:.0} % beyond {Z}σ)",
        dir.word(),
        100.0 * min_change
    )
}

/// Flat within `tol` (relative): the fitted change over the range and every point's deviation
/// from the weighted mean.
///
/// - agrees: |change| + Zσ ≤ tol and every |yᵢ − ȳ|/ȳ + Zσᵢ ≤ tol;
/// - disagrees: |change| − Zσ > tol, or some |yᵢ − ȳ|/ȳ − Zσᵢ > tol (not flat within error);
/// - inconclusive otherwise.
pub fn flat(s: &Series, tol: f64) -> Outcome {
    let pts = match s.usable(3) {
        Ok(p) => p,
        Err(e) => return Outcome::inconclusive(format!("{}: {e}", s.label)),
    };
    let Some(fit) = poly_fit(&pts, 1) else {
        return Outcome::inconclusive(format!("{}: the line fit is singular", s.label));
    };
    let (d, sd) = relative_change(&pts, &fit);
    let Some(c0) = poly_fit(&pts, 0) else {
        return Outcome::inconclusive(format!("{}: the mean is singular", s.label));
    };
    let mean = c0.coef[0];
    let m = mean.abs().max(f64::MIN_POSITIVE);
    let devs: Vec<(f64, f64)> = pts
        .iter()
        .map(|(_, y)| ((y.value - mean).abs() / m, y.std_error / m))
        .collect();
    let worst = devs
        .iter()
        .copied()
        .fold((0.0f64, 0.0f64), |a, b| if b.0 > a.0 { b } else { a });
    let measured = format!(
        "{}: mean {}, change over range {:+.1} ± {:.1} %, largest deviation {:.1} ± {:.1} % ({} points)",
        s.label,
        fmt(mean),
        100.0 * d,
        100.0 * sd,
        100.0 * worst.0,
        100.0 * worst.1,
        pts.len()
    );
    let verdict = if d.abs() - Z * sd > tol || devs.iter().any(|(v, e)| v - Z * e > tol) {
        Verdict::Disagrees
    } else if d.abs() + Z * sd <= tol && devs.iter().all(|(v, e)| v + Z * e <= tol) {
        Verdict::Agrees
    } else {
        Verdict::Inconclusive
    };
    Outcome::new(verdict, measured)
}

/// Words for [`flat`]'s criterion.
pub fn flat_criterion(tol: f64) -> String {
    format!(
        "flat within {:.0} % (fitted change and every point's deviation from the mean, ±{Z}σ)",
        100.0 * tol
    )
}

/// Linear in x with a slope of the stated sign, tested against a curvature term: the
/// quadratic fit's x² coefficient c and the curvature's share of the change over the range,
/// κ = |c| (Δx/2)² / |b Δx| (b the line's slope).
///
/// - agrees: slope of the stated sign beyond Zσ, and c within Zσ of 0 or κ ≤ `max_curvature`;
/// - disagrees: slope reversed beyond Zσ, or c beyond Zσ with κ > `max_curvature`;
/// - inconclusive otherwise, or on fewer than 4 points.
pub fn linear(s: &Series, dir: Direction, max_curvature: f64) -> Outcome {
    let pts = match s.usable(4) {
        Ok(p) => p,
        Err(e) => return Outcome::inconclusive(format!("{}: {e}", s.label)),
    };
    let (Some(l), Some(q)) = (poly_fit(&pts, 1), poly_fit(&pts, 2)) else {
        return Outcome::inconclusive(format!("{}: the fits are singular", s.label));
    };
    let (b, sb) = (l.coef[1], l.se(1));
    let (c, sc) = (q.coef[2], q.se(2));
    let span = pts[pts.len() - 1].0 - pts[0].0;
    let kappa = c.abs() * (span / 2.0).powi(2) / (b * span).abs().max(f64::MIN_POSITIVE);
    let measured = format!(
        "{}: slope {} ± {} ({:.1}σ), curvature {} ± {} ({:.1}σ, κ = {:.1} % of the change; {} points)",
        s.label,
        fmt(b),
        fmt(sb),
        b / sb.max(f64::MIN_POSITIVE),
        fmt(c),
        fmt(sc),
        c / sc.max(f64::MIN_POSITIVE),
        100.0 * kappa,
        pts.len()
    );
    let signed = b * dir.sign();
    let curved = c.abs() > Z * sc && kappa > max_curvature;
    let verdict = if signed < -Z * sb || curved {
        Verdict::Disagrees
    } else if signed > Z * sb {
        Verdict::Agrees
    } else {
        Verdict::Inconclusive
    };
    Outcome::new(verdict, measured)
}

/// Words for [`linear`]'s criterion.
pub fn linear_criterion(dir: Direction, max_curvature: f64) -> String {
    format!(
        "linear, {} (slope beyond {Z}σ; disagrees if a quadratic term is beyond {Z}σ and carries more than {:.0} % of the change)",
        dir.word(),
        100.0 * max_curvature
    )
}

/// Saturation: the slope over `x > split` is at most `ratio` times the slope over
/// `x <= split` (each part needs 3 points; the early slope must have the stated sign beyond
/// Zσ). With δ = ratio·|b_early| − |b_late| and σ_δ its error:
/// agrees if δ > Zσ_δ; disagrees if δ < −Zσ_δ (the late part still climbs); else inconclusive.
pub fn saturates(s: &Series, dir: Direction, split: f64, ratio: f64) -> Outcome {
    let early = Series::new(
        s.label.clone(),
        s.points.iter().filter(|p| p.x <= split).cloned().collect(),
    );
    let late = Series::new(
        s.label.clone(),
        s.points.iter().filter(|p| p.x > split).cloned().collect(),
    );
    let (pe, pl) = match (early.usable(3), late.usable(3)) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) => return Outcome::inconclusive(format!("{} early part: {e}", s.label)),
        (_, Err(e)) => return Outcome::inconclusive(format!("{} late part: {e}", s.label)),
    };
    let (Some(fe), Some(fl)) = (poly_fit(&pe, 1), poly_fit(&pl, 1)) else {
        return Outcome::inconclusive(format!("{}: a part's fit is singular", s.label));
    };
    let (be, se) = (fe.coef[1] * dir.sign(), fe.se(1));
    let (bl, sl) = (fl.coef[1] * dir.sign(), fl.se(1));
    let measured = format!(
        "{}: early slope {} ± {}, late slope {} ± {} (x > {}; ratio {:.2})",
        s.label,
        fmt(be),
        fmt(se),
        fmt(bl),
        fmt(sl),
        fmt(split),
        bl / be
    );
    if be <= Z * se {
        return Outcome::inconclusive(format!(
            "{measured}; the early part does not {}",
            dir.word()
        ));
    }
    let delta = ratio * be - bl.abs();
    let sd = ((ratio * se).powi(2) + sl.powi(2)).sqrt();
    let verdict = if delta > Z * sd {
        Verdict::Agrees
    } else if delta < -Z * sd {
        Verdict::Disagrees
    } else {
        Verdict::Inconclusive
    };
    Outcome::new(verdict, measured)
}

/// Words for [`saturates`]'s criterion.
pub fn saturates_criterion(split: f64, ratio: f64) -> String {
    format!(
        "saturates: |slope beyond x = {}| ≤ {ratio} × slope below it, by {Z}σ either way (3 points per part)",
        fmt(split)
    )
}

/// A value inside `[lo, hi]`: agrees if its ±Zσ interval lies inside, disagrees if that
/// interval misses the band, inconclusive if it straddles an edge.
pub fn in_band(label: &str, e: Result<Estimate, String>, lo: f64, hi: f64) -> Outcome {
    let e = match e {
        Ok(e) if e.value.is_finite() => e,
        Ok(_) => return Outcome::inconclusive(format!("{label}: not finite")),
        Err(why) => return Outcome::inconclusive(format!("{label}: {why}")),
    };
    let (a, b) = (e.value - Z * e.std_error, e.value + Z * e.std_error);
    let measured = format!("{label} = {} (band [{}, {}])", fmt_est(e), fmt(lo), fmt(hi));
    let verdict = if a >= lo && b <= hi {
        Verdict::Agrees
    } else if b < lo || a > hi {
        Verdict::Disagrees
    } else {
        Verdict::Inconclusive
    };
    Outcome::new(verdict, measured)
}

/// Two estimates of the same quantity (two engines, a run and its control) agree within a
/// relative `tol`: with r = a/b, agrees if |r − 1| + Zσ_r ≤ tol, disagrees if
/// |r − 1| − Zσ_r > tol, else inconclusive.
pub fn ratio_near_one(
    label: &str,
    a: Result<Estimate, String>,
    b: Result<Estimate, String>,
    tol: f64,
) -> Outcome {
    let (a, b) = match (a, b) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => return Outcome::inconclusive(format!("{label}: {e}")),
    };
    let r = a.value / b.value;
    let sr = r.abs() * ((a.std_error / a.value).powi(2) + (b.std_error / b.value).powi(2)).sqrt();
    let measured = format!(
        "{label}: {} against {}, ratio {} ± {} (tolerance {:.0} %)",
        fmt_est(a),
        fmt_est(b),
        fmt(r),
        fmt(sr),
        100.0 * tol
    );
    let verdict = if !r.is_finite() || !sr.is_finite() {
        Verdict::Inconclusive
    } else if (r - 1.0).abs() + Z * sr <= tol {
        Verdict::Agrees
    } else if (r - 1.0).abs() - Z * sr > tol {
        Verdict::Disagrees
    } else {
        Verdict::Inconclusive
    };
    Outcome::new(verdict, measured)
}

/// The continuous piecewise-linear fit with `k` breakpoints of least weighted squared error,
/// breakpoints searched among the midpoints between consecutive abscissas and the abscissas
/// themselves (each segment keeps at least two points). Returns the breakpoints in order.
pub fn piecewise_breakpoints(pts: &[(f64, f64, f64)], k: usize) -> Option<Vec<f64>> {
    let n = pts.len();
    if n < 2 * (k + 1) {
        return None;
    }
    let mut cands: Vec<f64> = Vec::new();
    for i in 1..n - 2 {
        cands.push(pts[i].0);
        cands.push(0.5 * (pts[i].0 + pts[i + 1].0));
    }
    cands.push(pts[n - 2].0);
    cands.sort_by(f64::total_cmp);
    cands.dedup();
    let mut best: Option<(f64, Vec<f64>)> = None;
    let mut idx = vec![0usize; k];
    fn rec(
        depth: usize,
        start: usize,
        idx: &mut Vec<usize>,
        cands: &[f64],
        pts: &[(f64, f64, f64)],
        best: &mut Option<(f64, Vec<f64>)>,
    ) {
        if depth == idx.len() {
            let bps: Vec<f64> = idx.iter().map(|&i| cands[i]).collect();
            // Each segment must hold two points at least.
            let mut edges = vec![f64::NEG_INFINITY];
            edges.extend(&bps);
            edges.push(f64::INFINITY);
            let ok = edges
                .windows(2)
                .all(|w| pts.iter().filter(|p| p.0 >= w[0] && p.0 <= w[1]).count() >= 2);
            if !ok {
                return;
            }
            if let Some(sse) = hinge_sse(pts, &bps)
                && best.as_ref().is_none_or(|b| sse < b.0)
            {
                *best = Some((sse, bps));
            }
            return;
        }
        for i in start..cands.len() {
            idx[depth] = i;
            rec(depth + 1, i + 1, idx, cands, pts, best);
        }
    }
    rec(0, 0, &mut idx, &cands, pts, &mut best);
    best.map(|b| b.1)
}

/// Weighted SSE of the hinge model y = a + b x + Σ cⱼ max(0, x − βⱼ).
fn hinge_sse(pts: &[(f64, f64, f64)], bps: &[f64]) -> Option<f64> {
    let m = 2 + bps.len();
    let basis = |x: f64| -> Vec<f64> {
        let mut v = vec![1.0, x];
        v.extend(bps.iter().map(|b| (x - b).max(0.0)));
        v
    };
    let mut a = vec![vec![0.0; m]; m];
    let mut r = vec![0.0; m];
    for &(x, y, s) in pts {
        let w = 1.0 / (s * s);
        let f = basis(x);
        for i in 0..m {
            r[i] += w * f[i] * y;
            for j in 0..m {
                a[i][j] += w * f[i] * f[j];
            }
        }
    }
    let inv = invert(&a)?;
    let c: Vec<f64> = (0..m)
        .map(|i| (0..m).map(|j| inv[i][j] * r[j]).sum())
        .collect();
    Some(
        pts.iter()
            .map(|&(x, y, s)| {
                let f = basis(x);
                let p: f64 = (0..m).map(|i| c[i] * f[i]).sum();
                ((y - p) / s).powi(2)
            })
            .sum(),
    )
}

/// Breakpoints of a `expected.len()`-piece… continuous piecewise-linear fit near the thesis's
/// values within a factor `factor` (each expected βⱼ has the band [βⱼ/factor, βⱼ·factor]).
/// The breakpoints' 95 % intervals come from a parametric bootstrap (y redrawn from each
/// point's σ, `draws` times, seeded: deterministic).
///
/// - agrees: every interval lies inside its band;
/// - disagrees: some interval misses its band entirely;
/// - inconclusive otherwise, or on fewer than 2(k + 1) points.
pub fn breakpoints(s: &Series, expected: &[f64], factor: f64, draws: usize) -> Outcome {
    let k = expected.len();
    let pts = match s.usable(2 * (k + 1)) {
        Ok(p) => p,
        Err(e) => return Outcome::inconclusive(format!("{}: {e}", s.label)),
    };
    let s_min = pts
        .iter()
        .map(|p| p.1.std_error)
        .filter(|v| *v > 0.0)
        .fold(f64::INFINITY, f64::min);
    let s_min = if s_min.is_finite() { s_min } else { 1.0 };
    let base: Vec<(f64, f64, f64)> = pts
        .iter()
        .map(|(x, y)| {
            (
                *x,
                y.value,
                if y.std_error > 0.0 {
                    y.std_error
                } else {
                    s_min
                },
            )
        })
        .collect();
    let Some(central) = piecewise_breakpoints(&base, k) else {
        return Outcome::inconclusive(format!("{}: no piecewise fit", s.label));
    };
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(0x5EED_B0B5);
    let mut samples: Vec<Vec<f64>> = vec![Vec::new(); k];
    for _ in 0..draws {
        let p: Vec<(f64, f64, f64)> = base
            .iter()
            .map(|&(x, y, s)| (x, y + s * normal(&mut rng), s))
            .collect();
        if let Some(b) = piecewise_breakpoints(&p, k) {
            for j in 0..k {
                samples[j].push(b[j]);
            }
        }
    }
    let mut parts = Vec::new();
    let mut any_out = false;
    let mut all_in = true;
    for j in 0..k {
        let v = &mut samples[j];
        v.sort_by(f64::total_cmp);
        let (lo, hi) = if v.len() >= 20 {
            (
                v[v.len() * 25 / 1000],
                v[(v.len() * 975 / 1000).min(v.len() - 1)],
            )
        } else {
            (f64::NEG_INFINITY, f64::INFINITY)
        };
        let (blo, bhi) = (expected[j] / factor, expected[j] * factor);
        if hi < blo || lo > bhi {
            any_out = true;
        }
        if !(lo >= blo && hi <= bhi) {
            all_in = false;
        }
        parts.push(format!(
            "β{} = {} (95 % [{}, {}], thesis {} → band [{}, {}])",
            j + 1,
            fmt(central[j]),
            fmt(lo),
            fmt(hi),
            fmt(expected[j]),
            fmt(blo),
            fmt(bhi)
        ));
    }
    let verdict = if any_out {
        Verdict::Disagrees
    } else if all_in {
        Verdict::Agrees
    } else {
        Verdict::Inconclusive
    };
    Outcome::new(verdict, format!("{}: {}", s.label, parts.join("; ")))
}

/// A standard normal draw (Box–Muller).
pub fn normal(rng: &mut Xoshiro256PlusPlus) -> f64 {
    let u: f64 = rng.random::<f64>().max(1e-300);
    let v: f64 = rng.random::<f64>();
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

/// A statistic of a sample with its bootstrap standard error (`draws` resamples, seeded).
/// `None` if the sample is empty or the statistic is not finite on it.
pub fn bootstrap(sample: &[f64], draws: usize, stat: impl Fn(&[f64]) -> f64) -> Option<Estimate> {
    if sample.is_empty() {
        return None;
    }
    let v = stat(sample);
    if !v.is_finite() {
        return None;
    }
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(0xB007_57A9);
    let mut buf = vec![0.0; sample.len()];
    let mut vals = Vec::with_capacity(draws);
    for _ in 0..draws {
        for b in buf.iter_mut() {
            *b = sample[rng.random_range(0..sample.len())];
        }
        let s = stat(&buf);
        if s.is_finite() {
            vals.push(s);
        }
    }
    let n = vals.len() as f64;
    if n < 2.0 {
        return Some(Estimate::new(v, f64::INFINITY));
    }
    let m = vals.iter().sum::<f64>() / n;
    let sd = (vals.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    Some(Estimate::new(v, sd))
}

/// Sample skewness g₁ = m₃ / m₂^{3/2}.
pub fn skewness(v: &[f64]) -> f64 {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let m2 = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n;
    let m3 = v.iter().map(|x| (x - m).powi(3)).sum::<f64>() / n;
    m3 / m2.powf(1.5)
}

/// Median (of a copy).
pub fn median(v: &[f64]) -> f64 {
    quantile(v, 0.5)
}

/// Quantile `q` ∈ [0, 1] by linear interpolation (of a copy); NaN if empty.
pub fn quantile(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let h = q.clamp(0.0, 1.0) * (s.len() - 1) as f64;
    let (i, f) = (h.floor() as usize, h.fract());
    if i + 1 < s.len() {
        s[i] * (1.0 - f) + s[i + 1] * f
    } else {
        s[i]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(f: impl Fn(f64) -> f64, xs: &[f64], se: f64) -> Series {
        Series::new(
            "s",
            xs.iter()
                .map(|&x| Point::ok(x, Estimate::new(f(x), se)))
                .collect(),
        )
    }

    const XS: [f64; 6] = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];

    #[test]
    fn poly_fit_recovers_a_quadratic() {
        let s = series(|x| 2.0 - 3.0 * x + 0.5 * x * x, &XS, 0.1);
        let p = s.usable(3).unwrap();
        let f = poly_fit(&p, 2).unwrap();
        assert!((f.coef[0] - 2.0).abs() < 1e-9, "{:?}", f.coef);
        assert!((f.coef[1] + 3.0).abs() < 1e-9);
        assert!((f.coef[2] - 0.5).abs() < 1e-9);
        // Unweighted line through 3 points: known slope error.
        let l = poly_fit(
            &series(|x| x, &[0.0, 1.0, 2.0, 3.0], 1.0).usable(3).unwrap(),
            1,
        )
        .unwrap();
        assert!(
            (l.se(1) - (1.0f64 / 5.0).sqrt()).abs() < 1e-12,
            "{}",
            l.se(1)
        );
    }

    #[test]
    fn trend_agrees_disagrees_and_abstains() {
        let up = series(|x| 10.0 + x, &XS, 0.1);
        assert_eq!(
            trend(&up, Direction::Increasing, 0.05).verdict,
            Verdict::Agrees
        );
        // Reversed beyond 2σ.
        assert_eq!(
            trend(&up, Direction::Decreasing, 0.0).verdict,
            Verdict::Disagrees
        );
        // Right sign but significantly too flat: +0.5 % over the range, 5 % asked.
        let weak = series(|x| 100.0 + 0.1 * x, &XS, 0.01);
        let o = trend(&weak, Direction::Increasing, 0.05);
        assert_eq!(o.verdict, Verdict::Disagrees, "{}", o.measured);
        // Flat with a tight error bar where any rise was asked for is not "yes".
        let flat_ = series(|_| 5.0, &XS, 0.01);
        assert_eq!(
            trend(&flat_, Direction::Increasing, 0.02).verdict,
            Verdict::Disagrees
        );
        // Noisy: undecided.
        let noisy = series(|x| 10.0 + 0.1 * x, &XS, 5.0);
        assert_eq!(
            trend(&noisy, Direction::Increasing, 0.0).verdict,
            Verdict::Inconclusive
        );
        // Two points never decide; a failed point makes it inconclusive, never dropped.
        let two = series(|x| x, &[1.0, 2.0], 0.01);
        assert_eq!(
            trend(&two, Direction::Increasing, 0.0).verdict,
            Verdict::Inconclusive
        );
        let mut f = up.clone();
        f.points.push(Point::failed(7.0, "event budget"));
        let o = trend(&f, Direction::Increasing, 0.0);
        assert_eq!(o.verdict, Verdict::Inconclusive);
        assert!(o.measured.contains("event budget"), "{}", o.measured);
    }

    #[test]
    fn flat_detects_a_plateau_that_is_not_flat() {
        let f = series(|_| 4.0, &XS, 0.02);
        assert_eq!(flat(&f, 0.05).verdict, Verdict::Agrees);
        let slope = series(|x| 4.0 + 0.2 * x, &XS, 0.02);
        assert_eq!(flat(&slope, 0.05).verdict, Verdict::Disagrees);
        // A U shape has no slope but is not flat.
        let u = series(|x| 4.0 + (x - 3.5).powi(2), &XS, 0.02);
        assert_eq!(flat(&u, 0.10).verdict, Verdict::Disagrees);
        let noisy = series(|_| 4.0, &XS, 0.5);
        assert_eq!(flat(&noisy, 0.05).verdict, Verdict::Inconclusive);
    }

    #[test]
    fn linear_is_tested_against_curvature() {
        let l = series(|x| 1.0 + 2.0 * x, &XS, 0.05);
        assert_eq!(
            linear(&l, Direction::Increasing, 0.1).verdict,
            Verdict::Agrees
        );
        let q = series(|x| x * x, &XS, 0.05);
        let o = linear(&q, Direction::Increasing, 0.1);
        assert_eq!(o.verdict, Verdict::Disagrees, "{}", o.measured);
        let three = series(|x| x, &XS[..3], 0.05);
        assert_eq!(
            linear(&three, Direction::Increasing, 0.1).verdict,
            Verdict::Inconclusive
        );
    }

    #[test]
    fn saturation_needs_the_late_slope_to_be_small() {
        let xs = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0];
        let sat = series(|x| (x.min(4.0)) + 0.01 * x, &xs, 0.01);
        assert_eq!(
            saturates(&sat, Direction::Increasing, 4.0, 0.3).verdict,
            Verdict::Agrees
        );
        let line = series(|x| x, &xs, 0.01);
        assert_eq!(
            saturates(&line, Direction::Increasing, 4.0, 0.3).verdict,
            Verdict::Disagrees
        );
    }

    #[test]
    fn band_and_ratio() {
        assert_eq!(
            in_band("C", Ok(Estimate::new(0.60, 0.005)), 0.57, 0.63).verdict,
            Verdict::Agrees
        );
        assert_eq!(
            in_band("C", Ok(Estimate::new(0.70, 0.005)), 0.57, 0.63).verdict,
            Verdict::Disagrees
        );
        assert_eq!(
            in_band("C", Ok(Estimate::new(0.62, 0.01)), 0.57, 0.63).verdict,
            Verdict::Inconclusive
        );
        assert_eq!(
            in_band("C", Err("no bed".into()), 0.57, 0.63).verdict,
            Verdict::Inconclusive
        );
        let a = Ok(Estimate::new(1.0, 0.01));
        assert_eq!(
            ratio_near_one("t", a.clone(), Ok(Estimate::new(1.02, 0.01)), 0.1).verdict,
            Verdict::Agrees
        );
        assert_eq!(
            ratio_near_one("t", a, Ok(Estimate::new(1.5, 0.01)), 0.1).verdict,
            Verdict::Disagrees
        );
    }

    #[test]
    fn breakpoints_are_found_and_judged() {
        let xs: Vec<f64> = (0..16).map(|i| 5.0 + 20.0 * i as f64).collect();
        // Falls to 40, flat to 75, rises to 200, flat after: the thesis's 4.13 shape.
        let f = |x: f64| {
            if x < 40.0 {
                3.0 - 0.02 * (x - 40.0)
            } else if x < 75.0 {
                3.0
            } else if x < 200.0 {
                3.0 + 0.01 * (x - 75.0)
            } else {
                4.25
            }
        };
        let s = series(f, &xs, 0.005);
        let o = breakpoints(&s, &[40.0, 75.0, 200.0], 1.5, 100);
        assert_eq!(o.verdict, Verdict::Agrees, "{}", o.measured);
        let o = breakpoints(&s, &[40.0, 150.0, 280.0], 1.2, 100);
        assert_eq!(o.verdict, Verdict::Disagrees, "{}", o.measured);
    }

    #[test]
    fn bootstrap_skewness_of_an_exponential_is_positive() {
        let v: Vec<f64> = (1..2000).map(|i| -((i as f64) / 2000.0).ln()).collect();
        let e = bootstrap(&v, 200, skewness).unwrap();
        assert!(e.value > 1.5 && e.std_error < 0.5, "{e:?}");
        assert!((median(&[3.0, 1.0, 2.0]) - 2.0).abs() < 1e-15);
    }
}
