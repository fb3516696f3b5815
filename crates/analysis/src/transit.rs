//! Transit statistics (thesis §2.3, §4.2–4.3): transit-time summaries and distributions, first
//! passage at H_init, transit net of t_init, the stationary percolation velocity and the
//! exponential relaxation of the batch velocity (4.2).

use serde::{Deserialize, Serialize};
use tamis_core::{ExitRecord, MomentSample, PassageRecord};

use crate::error::{AnalysisError, check_len, check_same_len, check_times, time_span};
use crate::levenberg_marquardt::{LmOptions, Model, Termination, Transform, minimise};
use crate::stats::{Estimate, Summary, fit_line_robust};
use crate::window::{LinearWindow, WindowOptions, find_linear_window};

/// Summary of transit times `tᵢ` (s): mean ⟨t⟩ (the thesis's "weighted mean of the residence
/// times", §2.3, which for per-particle data is the plain mean) with standard error `s/√n`,
/// spread, median and range.
///
/// # Errors
/// Empty input, NaN/∞ or negative times.
pub fn transit_summary(times: &[f64]) -> Result<Summary, AnalysisError> {
    check_times("transit times", times)?;
    Summary::of("transit times", times)
}

/// Summary of the first-passage times t_init at H_init = 2 D below the bed top (§4.2.2,
/// Figs 4.4–4.6).
///
/// # Errors
/// As [`transit_summary`].
pub fn first_passage_summary(passages: &[PassageRecord]) -> Result<Summary, AnalysisError> {
    let t: Vec<f64> = passages.iter().map(|p| p.time).collect();
    check_times("first-passage times t_init", &t)?;
    Summary::of("first-passage times t_init", &t)
}

/// Height of the first-passage plane H_init, 2 D below the bed top (Lominé 2007 §4.2.2, which
/// does not define the bed top: pass the height of the highest bed-sphere top, or whatever
/// convention the scene uses; see docs/thesis.md, "Bed top"), m.
pub fn h_init(bed_top: f64, bed_diameter: f64) -> f64 {
    bed_top - 2.0 * bed_diameter
}

/// First downward crossing of the plane `z = plane` by a sampled trajectory `z(t)`, linearly
/// interpolated between samples; `None` if it never crosses (or the data are not finite).
/// A trajectory starting at or below the plane crosses at `t[0]`.
pub fn first_crossing(t: &[f64], z: &[f64], plane: f64) -> Option<f64> {
    let n = t.len().min(z.len());
    if n == 0 || !plane.is_finite() {
        return None;
    }
    if z[0] <= plane {
        return t[0].is_finite().then_some(t[0]);
    }
    for i in 1..n {
        if !(z[i].is_finite() && t[i].is_finite()) {
            return None;
        }
        if z[i] <= plane {
            let f = (z[i - 1] - plane) / (z[i - 1] - z[i]);
            return Some(t[i - 1] + f * (t[i] - t[i - 1]));
        }
    }
    None
}

/// Transit times net of the entry phase, `t_exit − t_init` (§4.3), matched by particle id.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NetTransit {
    /// Net transit times, s, in the order of the exits.
    pub times: Vec<f64>,
    /// Exits without a first-passage record (left out).
    pub unmatched: usize,
}

/// Computes [`NetTransit`] from exit and first-passage records.
///
/// # Errors
/// No exits, non-finite or negative times, or a particle that exits before it passed H_init.
pub fn net_transit_times(
    exits: &[ExitRecord],
    passages: &[PassageRecord],
) -> Result<NetTransit, AnalysisError> {
    check_len("exits", exits.len(), 1)?;
    let te: Vec<f64> = exits.iter().map(|e| e.time).collect();
    check_times("exit times", &te)?;
    let tp: Vec<f64> = passages.iter().map(|p| p.time).collect();
    if !tp.is_empty() {
        check_times("first-passage times", &tp)?;
    }
    let mut by_id: Vec<(u32, f64)> = passages.iter().map(|p| (p.id, p.time)).collect();
    by_id.sort_unstable_by_key(|p| p.0);
    let mut times = Vec::with_capacity(exits.len());
    let mut unmatched = 0;
    for e in exits {
        match by_id.binary_search_by_key(&e.id, |p| p.0) {
            Ok(k) => {
                let dt = e.time - by_id[k].1;
                if dt < 0.0 {
                    return Err(AnalysisError::Degenerate {
                        what: "net transit times",
                        detail: format!(
                            "particle {} exits at {} s before passing H_init at {} s",
                            e.id, e.time, by_id[k].1
                        ),
                    });
                }
                times.push(dt);
            }
            Err(_) => unmatched += 1,
        }
    }
    Ok(NetTransit { times, unmatched })
}

/// A histogram normalised as a probability density.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Histogram {
    /// Bin edges (`bins + 1` values).
    pub edges: Vec<f64>,
    /// Counts per bin.
    pub counts: Vec<usize>,
    /// Density per bin: `count / (n · width)`, integrates to 1.
    pub density: Vec<f64>,
}

/// Transit-time distribution (the derivative of the cumulative exit curve, Fig 2.9) on `bins`
/// equal bins spanning the data.
///
/// # Errors
/// Empty/NaN/negative input, `bins == 0`, or all values equal.
pub fn time_distribution(times: &[f64], bins: usize) -> Result<Histogram, AnalysisError> {
    check_times("transit times", times)?;
    tamis_core::check_count("histogram bins", bins, 1, 1_000_000)?;
    let (lo, hi) = time_span("transit-time distribution", times)?;
    let w = (hi - lo) / bins as f64;
    let mut counts = vec![0usize; bins];
    for &t in times {
        let k = (((t - lo) / w) as usize).min(bins - 1);
        counts[k] += 1;
    }
    let n = times.len() as f64;
    Ok(Histogram {
        edges: (0..=bins).map(|k| lo + k as f64 * w).collect(),
        density: counts.iter().map(|&c| c as f64 / (n * w)).collect(),
        counts,
    })
}

/// The stationary percolation velocity and the window it was measured over.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StationaryVelocity {
    /// V_stat = −d⟨z⟩/dt, m/s (positive downwards), from a Huber-robust line over the window.
    pub velocity: Estimate,
    /// The window (from [`find_linear_window`]).
    pub window: LinearWindow,
}

/// Stationary velocity from the mean altitude ⟨z⟩(t) (§4.2.1, Fig 4.2): the slope of a
/// Huber-robust straight line over the stationary window, which starts after the top transient
/// (found automatically unless `opts.start` is set, see [`crate::window`]) and ends at
/// `end_time` (the first exit: afterwards ⟨z⟩ of the remaining particles is biased upwards).
///
/// Assumes ⟨z⟩ linear in t in the window (constant mean velocity). The standard error is the
/// larger of the robust fit's and the window's (which accounts for correlated samples).
///
/// # Errors
/// Invalid series, too few samples before `end_time`, or no straight window.
pub fn stationary_velocity(
    t: &[f64],
    z: &[f64],
    end_time: Option<f64>,
    opts: &WindowOptions,
) -> Result<StationaryVelocity, AnalysisError> {
    check_same_len("mean altitude (t, z)", t.len(), z.len())?;
    let end = end_index(t, end_time);
    let window = find_linear_window("mean altitude", t, z, end, opts)?;
    let r = window.first..window.end;
    let robust = fit_line_robust(&t[r.clone()], &z[r])?;
    let se = robust.slope.std_error.max(window.slope.std_error);
    Ok(StationaryVelocity {
        velocity: Estimate::new(-robust.slope.value, se),
        window,
    })
}

/// [`stationary_velocity`] on engine samples, ending at `first_exit` if given, else at the
/// first sample whose particle count has dropped.
///
/// # Errors
/// As [`stationary_velocity`].
pub fn stationary_velocity_from_samples(
    samples: &[MomentSample],
    first_exit: Option<f64>,
    opts: &WindowOptions,
) -> Result<StationaryVelocity, AnalysisError> {
    let t: Vec<f64> = samples.iter().map(|s| s.time).collect();
    let z: Vec<f64> = samples.iter().map(|s| s.mean.z).collect();
    let end = first_exit.or_else(|| count_drop_time(samples));
    stationary_velocity(&t, &z, end, opts)
}

/// Time of the first sample whose count is below the first sample's (particles have left).
pub(crate) fn count_drop_time(samples: &[MomentSample]) -> Option<f64> {
    let n0 = samples.first()?.count;
    samples.iter().find(|s| s.count < n0).map(|s| s.time)
}

/// Index of the first sample at or after `end_time` (all samples if `None`).
pub(crate) fn end_index(t: &[f64], end_time: Option<f64>) -> usize {
    match end_time {
        Some(te) => t.iter().position(|&ti| ti >= te).unwrap_or(t.len()),
        None => t.len(),
    }
}

/// Batch velocity `V = −d⟨z⟩/dt` by central differences (one-sided at the ends), m/s.
///
/// # Errors
/// Fewer than 2 samples, non-finite values, or non-increasing times.
pub fn batch_velocity(t: &[f64], z: &[f64]) -> Result<Vec<f64>, AnalysisError> {
    check_same_len("mean altitude (t, z)", t.len(), z.len())?;
    check_len("mean altitude", t.len(), 2)?;
    crate::error::check_all_finite("mean altitude t", t)?;
    crate::error::check_all_finite("mean altitude z", z)?;
    if let Some(i) = t.windows(2).position(|w| !(w[1] > w[0])) {
        return Err(AnalysisError::Degenerate {
            what: "batch velocity",
            detail: format!("times must increase (t[{}] = {})", i + 1, t[i + 1]),
        });
    }
    let n = t.len();
    Ok((0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            -(z[b] - z[a]) / (t[b] - t[a])
        })
        .collect())
}

/// Fit of the velocity relaxation (4.2): `V(t) = V_stat + (V₀ − V_stat) e^{−t/τ}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Relaxation {
    /// V_stat, m/s.
    pub v_stat: Estimate,
    /// V₀ = V(0), m/s.
    pub v0: Estimate,
    /// τ, s.
    pub tau: Estimate,
    /// Root-mean-square residual, m/s.
    pub rmse: f64,
    /// Why the solver stopped.
    pub termination: Termination,
}

struct RelaxModel<'a>(&'a [f64]);

impl Model for RelaxModel<'_> {
    fn n_params(&self) -> usize {
        3
    }
    fn eval(&self, i: usize, p: &[f64], grad: Option<&mut [f64]>) -> f64 {
        let e = (-self.0[i] / p[2]).exp();
        if let Some(g) = grad {
            g[0] = 1.0 - e;
            g[1] = e;
            g[2] = (p[1] - p[0]) * e * self.0[i] / (p[2] * p[2]);
        }
        p[0] + (p[1] - p[0]) * e
    }
}

/// Fits (4.2) to a batch velocity `v(t)` (t measured from entry, `t − t₀` in Fig 4.3) by
/// Levenberg–Marquardt (τ log-parametrised). Starting values: V_stat = mean of the last fifth,
/// V₀ = first value, τ = the first time `|v − V_stat|` drops below `|V₀ − V_stat|/e`.
///
/// Assumes the mean of the Langevin model (4.1), `dV/dt = −(V − V_stat)/τ` (Lominé 2007 §4.2.1
/// prints `−1/τ` without V, and it is V − V_stat that decays; see docs/thesis.md, "(4.1) missing
/// V"), and independent residuals.
///
/// # Errors
/// Fewer than 5 points, NaN/∞ or negative times, all times equal, or a failed fit.
pub fn fit_velocity_relaxation(t: &[f64], v: &[f64]) -> Result<Relaxation, AnalysisError> {
    check_same_len("velocity (t, v)", t.len(), v.len())?;
    check_len("velocity relaxation", t.len(), 5)?;
    check_times("velocity relaxation t", t)?;
    crate::error::check_all_finite("velocity relaxation v", v)?;
    let (tmin, tmax) = time_span("velocity relaxation", t)?;
    let mut idx: Vec<usize> = (0..t.len()).collect();
    idx.sort_unstable_by(|&a, &b| t[a].total_cmp(&t[b]));
    let k = (idx.len() / 5).max(1);
    let vs = idx[idx.len() - k..].iter().map(|&i| v[i]).sum::<f64>() / k as f64;
    let v0 = v[idx[0]];
    let thresh = (v0 - vs).abs() / std::f64::consts::E;
    let tau0 = idx
        .iter()
        .find(|&&i| (v[i] - vs).abs() < thresh)
        .map_or(0.3 * (tmax - tmin), |&i| t[i] - tmin)
        .max(1e-3 * (tmax - tmin));
    let w = vec![1.0; t.len()];
    let out = minimise(
        "velocity relaxation (4.2)",
        &RelaxModel(t),
        v,
        &w,
        &[vs, v0, tau0],
        &[Transform::Linear, Transform::Linear, Transform::Log],
        &[false; 3],
        LmOptions {
            max_iterations: 300,
        },
    )?;
    Ok(Relaxation {
        v_stat: Estimate::new(out.p[0], out.se[0]),
        v0: Estimate::new(out.p[1], out.se[1]),
        tau: Estimate::new(out.p[2], out.se[2]),
        rmse: (out.chi2 / t.len() as f64).sqrt(),
        termination: out.termination,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relaxation_recovers_tau() {
        let t: Vec<f64> = (0..300).map(|i| i as f64 * 0.02).collect();
        let v: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(i, &t)| {
                0.05 + (0.3 - 0.05) * (-t / 0.7).exp() + 0.002 * ((i * 7) % 11) as f64 / 11.0
                    - 0.001
            })
            .collect();
        let r = fit_velocity_relaxation(&t, &v).unwrap();
        assert!(r.termination.converged());
        assert!((r.tau.value - 0.7).abs() < 0.02, "{r:?}");
        assert!((r.v_stat.value - 0.05).abs() < 1e-3, "{r:?}");
        assert!((r.v0.value - 0.3).abs() < 5e-3, "{r:?}");
    }

    #[test]
    fn crossing_is_interpolated() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let z = [0.5, 0.4, 0.2, 0.1];
        assert_eq!(first_crossing(&t, &z, 0.3), Some(1.5));
        assert_eq!(first_crossing(&t, &z, 0.0), None);
        assert_eq!(first_crossing(&t, &z, 0.6), Some(0.0));
        assert_eq!(first_crossing(&t, &[0.5, f64::NAN, 0.0, 0.0], 0.3), None);
        assert!((h_init(0.16, 0.016) - 0.128).abs() < 1e-15);
    }

    #[test]
    fn net_transit_matches_by_id() {
        let exits = [
            ExitRecord {
                id: 3,
                time: 5.0,
                x: 0.0,
                y: 0.0,
            },
            ExitRecord {
                id: 1,
                time: 4.0,
                x: 0.0,
                y: 0.0,
            },
            ExitRecord {
                id: 9,
                time: 6.0,
                x: 0.0,
                y: 0.0,
            },
        ];
        let pass = [
            PassageRecord { id: 1, time: 0.5 },
            PassageRecord { id: 3, time: 1.0 },
        ];
        let n = net_transit_times(&exits, &pass).unwrap();
        assert_eq!(n.times, vec![4.0, 3.5]);
        assert_eq!(n.unmatched, 1);
        let bad = [PassageRecord { id: 1, time: 4.5 }];
        assert!(net_transit_times(&exits[1..2], &bad).is_err());
    }

    #[test]
    fn distribution_integrates_to_one() {
        let t: Vec<f64> = (0..1000)
            .map(|i| 1.0 + (i as f64 * 0.37).sin().abs())
            .collect();
        let h = time_distribution(&t, 25).unwrap();
        let w = h.edges[1] - h.edges[0];
        let total: f64 = h.density.iter().sum::<f64>() * w;
        assert!((total - 1.0).abs() < 1e-12);
        assert_eq!(h.counts.iter().sum::<usize>(), 1000);
        assert!(time_distribution(&[2.0, 2.0], 5).is_err());
        assert!(transit_summary(&[1.0, -2.0]).is_err());
    }

    #[test]
    fn stationary_velocity_after_a_transient() {
        // z falls slowly, then at 0.1 m/s; robust to one outlier.
        let t: Vec<f64> = (0..300).map(|i| i as f64 * 0.01).collect();
        let mut z: Vec<f64> = t
            .iter()
            .map(|&t| {
                if t < 0.5 {
                    0.3 - 0.1 * t * t
                } else {
                    0.3 - 0.025 - 0.1 * (t - 0.5)
                }
            })
            .collect();
        z[200] += 0.01;
        let s = stationary_velocity(&t, &z, Some(2.8), &WindowOptions::default()).unwrap();
        assert!((s.velocity.value - 0.1).abs() < 1e-3, "{s:?}");
        assert!(s.window.t_start >= 0.1 && s.window.t_end < 2.8, "{s:?}");
    }
}
