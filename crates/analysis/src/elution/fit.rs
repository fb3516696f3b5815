//! Least-squares fits of cumulative elution curves by the laws of [`super::laws`], with the
//! crate's Levenberg–Marquardt solver, moment-based starting values, optional extra weight on
//! short transit times (thesis Fig 2.11), fixed parameters, standard errors and fit quality.

use serde::{Deserialize, Serialize};
use tamis_core::Observations;

use super::laws::{ElutionLaw, LawParams, Param, eval, exp_peclet};
use tamis_core::{check_finite, check_non_negative, check_positive};

use crate::error::{AnalysisError, check_same_len, check_times};
use crate::levenberg_marquardt::{LmOptions, Model, Termination, Transform, minimise};
use crate::stats::Estimate;

/// How residuals are weighted.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub enum Weighting {
    /// Every point counts the same.
    #[default]
    Uniform,
    /// Points with `t ≤ until` (s) get weight `factor` (> 0), the others 1: the thesis's "more
    /// weight to short transit times" (Fig 2.11, which does not give its weights; see
    /// docs/thesis.md, "Short-time weighting").
    ShortTimes {
        /// Time up to which points are up-weighted, s.
        until: f64,
        /// Weight of those points relative to the others.
        factor: f64,
    },
    /// One non-negative weight per point (for example `1/σᵢ²`, which makes the reduced χ² a
    /// proper goodness-of-fit statistic).
    PerPoint(Vec<f64>),
}

/// How one parameter is treated by a fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Setting {
    /// Fitted, starting from the moment-based guess.
    Free,
    /// Fitted, starting from this value.
    Start(f64),
    /// Held at this value.
    Fixed(f64),
}

/// Options of [`fit_elution`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ElutionFitOptions {
    /// Residual weights.
    pub weighting: Weighting,
    /// Per-parameter settings; later entries override earlier ones. Defaults: `C0` and `R`
    /// fixed at 1, everything else free.
    pub settings: Vec<(Param, Setting)>,
    /// Cap on model passes (each costs one evaluation of the curve and its Jacobian).
    pub max_iterations: usize,
}

impl Default for ElutionFitOptions {
    fn default() -> Self {
        Self {
            weighting: Weighting::Uniform,
            settings: vec![
                (Param::C0, Setting::Fixed(1.0)),
                (Param::R, Setting::Fixed(1.0)),
            ],
            max_iterations: 200,
        }
    }
}

impl ElutionFitOptions {
    /// Holds `p` at `value`.
    pub fn fix(mut self, p: Param, value: f64) -> Self {
        self.settings.push((p, Setting::Fixed(value)));
        self
    }
    /// Fits `p`, starting from `value`.
    pub fn start(mut self, p: Param, value: f64) -> Self {
        self.settings.push((p, Setting::Start(value)));
        self
    }
    /// Fits `p` from the automatic guess.
    pub fn free(mut self, p: Param) -> Self {
        self.settings.push((p, Setting::Free));
        self
    }
    /// Sets the weighting.
    pub fn weighting(mut self, w: Weighting) -> Self {
        self.weighting = w;
        self
    }
    fn setting(&self, p: Param) -> Setting {
        self.settings
            .iter()
            .rev()
            .find(|(q, _)| *q == p)
            .map_or(Setting::Free, |(_, s)| *s)
    }
}

/// One fitted (or held) parameter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FittedParam {
    /// Which parameter.
    pub param: Param,
    /// Value and standard error (0 when fixed; ∞ when the data cannot determine it).
    pub estimate: Estimate,
    /// Whether it was held fixed.
    pub fixed: bool,
}

/// Goodness of fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FitQuality {
    /// `1 − Σr²/Σ(y − ȳ)²` on unweighted residuals.
    pub r2: f64,
    /// Root-mean-square unweighted residual.
    pub rmse: f64,
    /// `Σ wᵢ rᵢ² / (n − m)` (a true reduced χ² when `wᵢ = 1/σᵢ²`; otherwise the residual
    /// variance per unit weight).
    pub reduced_chi2: f64,
    /// Points with non-zero weight.
    pub points: usize,
    /// Degrees of freedom `n − m`.
    pub dof: usize,
}

/// The result of [`fit_elution`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ElutionFit {
    /// The law fitted.
    pub law: ElutionLaw,
    /// Depth x (bed height H), m.
    pub depth: f64,
    /// Parameters in `law.params()` order.
    pub params: Vec<FittedParam>,
    /// Goodness of fit.
    pub quality: FitQuality,
    /// Model passes used.
    pub iterations: usize,
    /// Why the solver stopped.
    pub termination: Termination,
    /// True when some free parameters are not determined by the data (their standard errors are
    /// infinite); hold one of them fixed.
    pub rank_deficient: bool,
}

impl ElutionFit {
    /// The estimate of `p`, if the law has it.
    pub fn get(&self, p: Param) -> Option<Estimate> {
        self.params
            .iter()
            .find(|f| f.param == p)
            .map(|f| f.estimate)
    }

    /// Fitted velocity V, m/s.
    pub fn velocity(&self) -> Estimate {
        self.get(Param::V)
            .unwrap_or(Estimate::new(f64::NAN, f64::NAN))
    }

    /// Fitted longitudinal dispersion D*_∥, m²/s.
    pub fn d_par(&self) -> Estimate {
        self.get(Param::DPar)
            .unwrap_or(Estimate::new(f64::NAN, f64::NAN))
    }

    /// Mean transit time ⟨t⟩ = R·x/V, s ((2.4) with R = 1), error from V only.
    pub fn mean_transit_time(&self) -> Estimate {
        let r = self.get(Param::R).map_or(1.0, |e| e.value);
        let v = self.velocity();
        Estimate::new(
            r * self.depth / v.value,
            r * self.depth * v.std_error / (v.value * v.value),
        )
    }

    /// All parameter values.
    pub fn law_params(&self) -> LawParams {
        let mut p = LawParams::new(f64::NAN, f64::NAN);
        for f in &self.params {
            p.set(f.param, f.estimate.value);
        }
        p
    }

    /// The fitted curve at `t`.
    pub fn curve(&self, t: f64) -> f64 {
        self.law.cumulative(self.depth, &self.law_params(), t)
    }
}

/// Mean and variance of the exit-time pdf and the plateau of a cumulative curve, from
/// `⟨t⟩ = ∫(1 − F)dt` and `⟨t²⟩ = ∫2t(1 − F)dt` with `F = C/max C` (trapezoids, F(0) = 0).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CurveMoments {
    /// Mean exit time, s.
    pub mean: f64,
    /// Variance of exit times, s².
    pub variance: f64,
    /// Largest value of the curve.
    pub plateau: f64,
}

/// Validates a curve and computes its [`CurveMoments`].
///
/// # Errors
/// Empty or mismatched input, fewer than 3 points, NaN/∞, negative times, all times equal, or
/// a curve that never rises.
pub fn curve_moments(t: &[f64], c: &[f64]) -> Result<CurveMoments, AnalysisError> {
    check_same_len("elution curve (t, C)", t.len(), c.len())?;
    crate::error::check_len("elution curve", t.len(), 3)?;
    check_times("elution curve times t", t)?;
    crate::error::check_all_finite("elution curve values C", c)?;
    let mut idx: Vec<usize> = (0..t.len()).collect();
    if t.windows(2).any(|w| w[1] < w[0]) {
        idx.sort_unstable_by(|&i, &j| t[i].total_cmp(&t[j]));
    }
    let (t0, t1) = (t[idx[0]], t[idx[idx.len() - 1]]);
    if !(t1 > t0) {
        return Err(AnalysisError::Degenerate {
            what: "elution curve",
            detail: format!("all {} times are equal (t = {t0} s)", t.len()),
        });
    }
    let q = (idx.len() / 4).max(1);
    let head: f64 = idx[..q].iter().map(|&i| c[i]).sum::<f64>() / q as f64;
    let tail: f64 = idx[idx.len() - q..].iter().map(|&i| c[i]).sum::<f64>() / q as f64;
    let plateau = c.iter().fold(f64::NEG_INFINITY, |m, &v| m.max(v));
    if !(tail > head) || !(plateau > 0.0) {
        return Err(AnalysisError::Degenerate {
            what: "elution curve",
            detail: format!(
                "the curve never rises (mean of the first quarter {head}, of the last quarter {tail}, maximum {plateau})"
            ),
        });
    }
    let (mut m1, mut m2) = (0.0, 0.0);
    let (mut tp, mut sp) = (0.0, 1.0);
    for &i in &idx {
        let s = 1.0 - (c[i] / plateau).clamp(0.0, 1.0);
        let dt = t[i] - tp;
        m1 += 0.5 * (s + sp) * dt;
        m2 += (t[i] * s + tp * sp) * dt;
        tp = t[i];
        sp = s;
    }
    let mut variance = m2 - m1 * m1;
    if !(variance > 0.0) || !(m1 > 0.0) {
        variance = (0.25 * m1.max(t1 * 0.5)).powi(2);
    }
    Ok(CurveMoments {
        mean: m1.max(1e-3 * t1),
        variance,
        plateau,
    })
}

struct LawModel<'a> {
    law: ElutionLaw,
    x: f64,
    t: &'a [f64],
    n: usize,
}

impl Model for LawModel<'_> {
    fn n_params(&self) -> usize {
        self.n
    }
    fn eval(&self, i: usize, p: &[f64], grad: Option<&mut [f64]>) -> f64 {
        eval(
            self.law,
            self.x,
            p,
            self.t[i],
            grad,
            exp_peclet(self.law, self.x, p),
        )
    }
    fn context(&self, p: &[f64]) -> f64 {
        exp_peclet(self.law, self.x, p)
    }
    #[inline]
    fn eval_in(&self, ctx: f64, i: usize, p: &[f64], grad: Option<&mut [f64]>) -> f64 {
        eval(self.law, self.x, p, self.t[i], grad, ctx)
    }
}

fn transform(p: Param) -> Transform {
    match p {
        Param::K | Param::Gamma => Transform::Linear,
        _ => Transform::Log,
    }
}

/// Fits the cumulative curve `C(tᵢ) = cᵢ` at depth `depth` (m) by `law`.
///
/// Starting values come from the curve's moments ([`curve_moments`]): for (1.28) the exit-time
/// pdf is inverse Gaussian, so `⟨t⟩ = Rx/V` and `var = 2D_∥x/V³·R`; the same relations give the
/// starting point of (2.1), (1.31) (K = 0) and (1.33) (γ = 0). The estimator assumes
/// independent residuals of equal variance (per unit weight): the points of an empirical
/// cumulative curve are correlated, so its standard errors are optimistic.
///
/// The fit always ends (pass cap); check [`ElutionFit::termination`]`.converged()` and
/// [`ElutionFit::rank_deficient`] before trusting the numbers.
///
/// # Errors
/// Invalid input (see [`curve_moments`]), an invalid depth, weights or setting, fewer points
/// than free parameters + 1, or a model that is not finite at the starting point.
pub fn fit_elution(
    law: ElutionLaw,
    depth: f64,
    t: &[f64],
    c: &[f64],
    opts: &ElutionFitOptions,
) -> Result<ElutionFit, AnalysisError> {
    let x = check_positive("depth x (m)", depth)?;
    let mom = curve_moments(t, c)?;
    let names = law.params();
    let np = names.len();
    for (p, s) in &opts.settings {
        let value = match s {
            Setting::Free => continue,
            Setting::Start(v) | Setting::Fixed(v) => *v,
        };
        if !names.contains(p) {
            if matches!(p, Param::C0 | Param::R) && value == 1.0 {
                continue; // the defaults, harmless for laws without the parameter
            }
            return Err(AnalysisError::FitFailed {
                what: law.equation(),
                detail: format!("{} is not a parameter of this law", p.name()),
            });
        }
        // Log-transformed parameters (V, D_par, C0, R) are fitted as ln p, so must be > 0.
        if transform(*p) == Transform::Linear {
            check_finite(p.name(), value)?;
        } else {
            check_positive(p.name(), value)?;
        }
    }
    let w = weights(&opts.weighting, t)?;
    let setting = |p: Param| opts.setting(p);
    let value_of = |p: Param| match setting(p) {
        Setting::Fixed(v) | Setting::Start(v) => Some(v),
        Setting::Free => None,
    };
    let r = value_of(Param::R).unwrap_or(1.0);
    let v_eff = x / mom.mean;
    let mut p0 = [0.0; 5];
    let mut fixed = [false; 5];
    let mut tr = [Transform::Log; 5];
    for (j, &name) in names.iter().enumerate() {
        tr[j] = transform(name);
        fixed[j] = matches!(setting(name), Setting::Fixed(_));
        p0[j] = value_of(name).unwrap_or(match name {
            Param::V => r * v_eff,
            Param::DPar => r * mom.variance * v_eff.powi(3) / (2.0 * x),
            Param::C0 => mom.plateau,
            Param::R => 1.0,
            Param::K | Param::Gamma => 0.0,
        });
    }
    let model = LawModel { law, x, t, n: np };
    let out = minimise(
        law.equation(),
        &model,
        c,
        &w,
        &p0[..np],
        &tr[..np],
        &fixed[..np],
        LmOptions {
            max_iterations: opts.max_iterations.max(2),
        },
    )?;
    let m = fixed[..np].iter().filter(|f| !**f).count();
    let points = w.iter().filter(|&&v| v > 0.0).count();
    let mean_c = c.iter().sum::<f64>() / c.len() as f64;
    let sst: f64 = c.iter().map(|&ci| (ci - mean_c).powi(2)).sum();
    // With unit weights the solver's χ² is already the unweighted residual sum.
    let ssr = if w.iter().all(|&wi| wi == 1.0) {
        out.chi2
    } else {
        (0..t.len())
            .map(|i| {
                let e = exp_peclet(law, x, &out.p);
                (c[i] - eval(law, x, &out.p, t[i], None, e)).powi(2)
            })
            .sum()
    };
    let params = names
        .iter()
        .enumerate()
        .map(|(j, &param)| FittedParam {
            param,
            estimate: Estimate::new(out.p[j], out.se[j]),
            fixed: fixed[j],
        })
        .collect();
    Ok(ElutionFit {
        law,
        depth: x,
        params,
        quality: FitQuality {
            r2: if sst > 0.0 { 1.0 - ssr / sst } else { f64::NAN },
            rmse: (ssr / t.len() as f64).sqrt(),
            reduced_chi2: out.chi2 / (points - m) as f64,
            points,
            dof: points - m,
        },
        iterations: out.iterations,
        termination: out.termination,
        rank_deficient: out.rank_deficient,
    })
}

/// Fits the cumulative exit curve of a run (fraction of the released particles out by each
/// exit time, [`Observations::cumulative_exit_curve`]) at depth `depth` = bed height H.
/// Trapped particles keep the plateau below 1: free `C0` (`opts.free(Param::C0)`) then.
///
/// # Errors
/// As [`fit_elution`].
pub fn fit_exit_curve(
    law: ElutionLaw,
    depth: f64,
    obs: &Observations,
    opts: &ElutionFitOptions,
) -> Result<ElutionFit, AnalysisError> {
    let (t, c): (Vec<f64>, Vec<f64>) = obs.cumulative_exit_curve().into_iter().unzip();
    fit_elution(law, depth, &t, &c, opts)
}

fn weights(w: &Weighting, t: &[f64]) -> Result<Vec<f64>, AnalysisError> {
    match w {
        Weighting::Uniform => Ok(vec![1.0; t.len()]),
        Weighting::ShortTimes { until, factor } => {
            check_finite("short-time weighting `until` (s)", *until)?;
            let f = check_positive("short-time weighting factor", *factor)?;
            Ok(t.iter()
                .map(|&ti| if ti <= *until { f } else { 1.0 })
                .collect())
        }
        Weighting::PerPoint(w) => {
            check_same_len("elution weights vs times", w.len(), t.len())?;
            for &v in w {
                check_non_negative("elution weight", v)?;
            }
            Ok(w.clone())
        }
    }
}
