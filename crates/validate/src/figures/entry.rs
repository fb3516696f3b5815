//! Chapter 4: the entry transient — ⟨z⟩(t) and V(t) (Figs 4.2, 4.3), the first-passage time t_init (Figs 4.4–4.10).
//!
//! Figs 4.2 and 4.3 run on tall event-driven beds (`tall`); in quick mode they share one run
//! set (N 2000, H/D 43) with the pdf figures 4.24–4.26 of the spreading family. Figs 4.4–4.10
//! take their soft-sphere runs from the shared sweeps (M1, M3, M4, M5 of the plan), so they
//! cost nothing beyond the transit family's runs; only the D/d 16 branches of 4.5 and 4.9
//! (full mode) are this family's own.
//!
//! The helpers at the top (the window W, the curvature test, a "differs" criterion, tables)
//! are shared with the spreading family.

use tamis_analysis::Estimate;
use tamis_analysis::transit::{batch_velocity, fit_velocity_relaxation};

use crate::campaign::{Results, RunRecord, RunSpec};
use crate::criteria::{
    Direction, Point, Series, Z, bootstrap, flat, fmt, fmt_est, in_band, linear, median, poly_fit,
    quantile, ratio_near_one, saturates, skewness, trend,
};
use crate::observables::{self, point};
use crate::probe::Probes;
use crate::registry::{
    FigureSpec, Judgement, Mode, Plan, PlanPoint, Plot, Size, Table, ThesisEngine,
};
use crate::scenes::Percolation;
use crate::sweeps;
use crate::verdict::{Check, Outcome, Verdict};

// ---------------------------------------------------------------------------------------------
// Shared helpers (also used by the spreading family).

/// Smallest relative change over a sweep that counts as the trend the thesis names ("augmente",
/// "diminue"): 10 % of the mean over the plotted range. A judgement: a change smaller than
/// that would not be described as a rise on a thesis figure.
pub(crate) const MIN_CHANGE: f64 = 0.10;

/// Smallest relative gap for "A lower than B" (5 %, a judgement, half of [`MIN_CHANGE`]).
pub(crate) const MIN_GAP: f64 = 0.05;

/// Largest share of the change over the window a quadratic term may carry in a "linear"
/// check (10 %, the same judgement as the registry's other linearity checks).
pub(crate) const MAX_CURV: f64 = 0.10;

/// Fewest moment samples a window must hold to be judged (0.08 s at the 0.01 s sampling).
pub(crate) const MIN_W_SAMPLES: usize = 8;

/// The engine phrases of [`Plan::engine`].
pub(crate) const ED_ENGINE: &str = "event-driven hard spheres (tamis-event)";
/// See [`ED_ENGINE`].
pub(crate) const MD_ENGINE: &str = "soft spheres (tamis-soft)";

/// The thesis's snapshot times of Fig 4.24, s from release.
pub(crate) const SNAP_TIMES: [f64; 6] = [0.0, 1.8, 3.8, 5.8, 7.8, 9.8];

/// Snapshot interval of the tall runs, s (the pdfs on W and the skewness series of 4.24).
pub(crate) const SNAP_INTERVAL: f64 = 0.2;

/// A plan point.
pub(crate) fn pp(series: impl Into<String>, x: f64, runs: Vec<RunSpec>) -> PlanPoint {
    PlanPoint {
        series: series.into(),
        x,
        runs,
    }
}

/// Keeps the first occurrence of every sentence.
pub(crate) fn dedup(v: Vec<String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for s in v {
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

/// A plan from its points, deviations and engine.
pub(crate) fn plan_of(points: Vec<PlanPoint>, deviations: Vec<String>, engine: &str) -> Plan {
    Plan {
        points,
        deviations: dedup(deviations),
        engine: engine.into(),
        not_attempted: None,
    }
}

/// The series names of a plan, in order of first appearance.
pub(crate) fn series_names(plan: &Plan) -> Vec<String> {
    dedup(plan.points.iter().map(|p| p.series.clone()).collect())
}

/// The series `name` of a plan, with observable `f` combined over seeds at each point.
pub(crate) fn series_of(
    plan: &Plan,
    results: &Results,
    name: &str,
    f: &dyn Fn(&RunRecord) -> Result<Estimate, String>,
) -> Series {
    Series::new(
        name,
        plan.series(name).map(|p| point(p, results, f)).collect(),
    )
}

/// The point of series `name` (its first), or a failed point saying it is missing.
pub(crate) fn single(
    plan: &Plan,
    results: &Results,
    name: &str,
    f: &dyn Fn(&RunRecord) -> Result<Estimate, String>,
) -> Point {
    match plan.series(name).next() {
        Some(p) => point(p, results, f),
        None => Point::failed(f64::NAN, format!("the plan has no point \"{name}\"")),
    }
}

/// A table of series: one row per point, values multiplied by `scale`.
pub(crate) fn table(series: &[Series], x: &str, y: &str, scale: f64) -> Table {
    let mut t = Table::new(&["series", x, y]);
    for s in series {
        for p in &s.points {
            let v = match &p.y {
                Ok(e) => fmt_est(e.scale(scale)),
                Err(why) => format!("failed: {why}"),
            };
            t.row(vec![s.label.clone(), fmt(p.x), v]);
        }
    }
    t
}

/// A plot of series, values multiplied by `scale`.
pub(crate) fn plot(
    name: &str,
    title: &str,
    x: &str,
    y: &str,
    series: &[Series],
    scale: f64,
) -> Plot {
    Plot {
        name: name.into(),
        title: title.into(),
        x_label: x.into(),
        y_label: y.into(),
        series: series.iter().map(|s| scaled(s, scale)).collect(),
    }
}

/// The series with every value (and error) multiplied by `k`.
pub(crate) fn scaled(s: &Series, k: f64) -> Series {
    Series::new(
        s.label.clone(),
        s.points
            .iter()
            .map(|p| Point {
                x: p.x,
                y: p.y.as_ref().map(|e| e.scale(k)).map_err(|e| e.clone()),
            })
            .collect(),
    )
}

/// A row of one estimate for a table.
pub(crate) fn est_row(what: &str, e: &Result<Estimate, String>, scale: f64) -> Vec<String> {
    vec![
        what.to_string(),
        match e {
            Ok(e) => fmt_est(e.scale(scale)),
            Err(w) => format!("failed: {w}"),
        },
    ]
}

/// A run's time origin: its first moment sample (the release).
pub(crate) fn t0(r: &RunRecord) -> f64 {
    r.obs.samples.first().map_or(0.0, |s| s.time)
}

/// Sorted exit times from release, s.
pub(crate) fn exit_times(r: &RunRecord) -> Vec<f64> {
    let t0 = t0(r);
    let mut v: Vec<f64> = r.obs.exits.iter().map(|e| e.time - t0).collect();
    v.sort_by(f64::total_cmp);
    v
}

/// Time of the first exit from release, s (`None` if nobody exited).
pub(crate) fn first_exit(r: &RunRecord) -> Option<f64> {
    exit_times(r).first().copied()
}

/// The plan's window W = [95 % of the particles have passed H_init, 5 % have exited], s from
/// release (plan.md, "Observables"). When fewer than 5 % exited, W ends at the last sample.
pub(crate) fn window_w(r: &RunRecord) -> Result<(f64, f64), String> {
    let n = r.obs.released;
    if n == 0 {
        return Err("no particle released".into());
    }
    let mut tp = observables::t_init_values(r);
    tp.sort_by(f64::total_cmp);
    let k95 = ((0.95 * n as f64).ceil() as usize).max(1);
    let Some(&start) = tp.get(k95 - 1) else {
        return Err(format!(
            "{} (W needs 95 %)",
            observables::passage_account(r)
        ));
    };
    let te = exit_times(r);
    let k5 = ((0.05 * n as f64).ceil() as usize).max(1);
    let end = match te.get(k5 - 1) {
        Some(&t) => t,
        None => r.obs.samples.last().map_or(0.0, |s| s.time - t0(r)),
    };
    if end <= start {
        return Err(format!(
            "W is empty: 5 % had exited at {} s, before 95 % passed H_init at {} s",
            fmt(end),
            fmt(start)
        ));
    }
    Ok((start, end))
}

/// The moment samples with `lo <= t < hi` (t from release): times and the samples.
pub(crate) fn samples_in(r: &RunRecord, lo: f64, hi: f64) -> Vec<(f64, &tamis_core::MomentSample)> {
    let t0 = t0(r);
    r.obs
        .samples
        .iter()
        .map(|s| (s.time - t0, s))
        .filter(|(t, _)| *t >= lo && *t < hi)
        .collect()
}

/// A straight line and its curvature over a window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Shape {
    /// Slope of the least-squares line, with its OLS error.
    pub slope: Estimate,
    /// Relative curvature κ = c (Δx/2)² / |b Δx| of the quadratic fit (c its x² coefficient,
    /// b the line's slope): the share of the change over the window the quadratic term
    /// carries, signed, with its error.
    pub kappa: Estimate,
}

/// [`Shape`] of y(x) (at least [`MIN_W_SAMPLES`] points). The fit's errors are ordinary
/// least squares (residual scatter); successive samples of one run are correlated, so the
/// seed-to-seed scatter of [`observables::combine`] is what bounds them in a verdict.
pub(crate) fn shape(x: &[f64], y: &[f64]) -> Result<Shape, String> {
    if x.len() != y.len() || x.len() < MIN_W_SAMPLES {
        return Err(format!(
            "{} samples in the window (at least {MIN_W_SAMPLES} needed)",
            x.len().min(y.len())
        ));
    }
    if x.iter().chain(y).any(|v| !v.is_finite()) {
        return Err("non-finite sample in the window".into());
    }
    // All points get the same tiny σ: poly_fit then rescales its covariance by χ²/dof, which
    // makes it the OLS covariance (independent of the σ chosen).
    let scale = y
        .iter()
        .map(|v| (v - y[0]).abs())
        .fold(0.0f64, f64::max)
        .max(y[0].abs())
        .max(f64::MIN_POSITIVE);
    let pts: Vec<(f64, Estimate)> = x
        .iter()
        .zip(y)
        .map(|(&a, &b)| (a, Estimate::new(b, 1e-9 * scale)))
        .collect();
    let (Some(l), Some(q)) = (poly_fit(&pts, 1), poly_fit(&pts, 2)) else {
        return Err("the line or quadratic fit is singular".into());
    };
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let span = hi - lo;
    let denom = (l.coef[1] * span).abs().max(f64::MIN_POSITIVE);
    let h = (span / 2.0).powi(2);
    Ok(Shape {
        slope: Estimate::new(l.coef[1], l.se(1)),
        kappa: Estimate::new(q.coef[2] * h / denom, q.se(2) * h / denom),
    })
}

/// The shape of a moment observable `f` over the run's window W.
pub(crate) fn shape_on_w(
    r: &RunRecord,
    x: &dyn Fn(f64, &tamis_core::MomentSample) -> f64,
    y: &dyn Fn(&tamis_core::MomentSample) -> f64,
) -> Result<Shape, String> {
    let (lo, hi) = window_w(r)?;
    let s = samples_in(r, lo, hi);
    let xs: Vec<f64> = s.iter().map(|(t, m)| x(*t, m)).collect();
    let ys: Vec<f64> = s.iter().map(|(_, m)| y(m)).collect();
    shape(&xs, &ys).map_err(|e| format!("W = [{}, {}] s: {e}", fmt(lo), fmt(hi)))
}

/// The linearity check on a combined curvature: κ within ±[`MAX_CURV`].
pub(crate) fn linear_check(claim: &str, kappa: &Result<Estimate, String>) -> Check {
    Check::hard(
        claim,
        format!(
            "relative curvature κ of a quadratic fit over W within ±{:.0} % (±{Z}σ inside: agrees; outside: disagrees); W = [95 % passed H_init, 5 % exited]",
            100.0 * MAX_CURV
        ),
        in_band("κ", kappa.clone(), -MAX_CURV, MAX_CURV),
    )
}

/// A ratio that differs from 1 by more than `tol`: agrees if |r − 1| − Zσ > tol, disagrees
/// if |r − 1| + Zσ ≤ tol (equal within the tolerance), inconclusive otherwise. The mirror of
/// [`ratio_near_one`], for claims that two speeds are not the same.
pub(crate) fn differs(label: &str, r: Result<Estimate, String>, tol: f64) -> Outcome {
    let r = match r {
        Ok(e) if e.value.is_finite() && e.std_error.is_finite() => e,
        Ok(_) => return Outcome::inconclusive(format!("{label}: not finite")),
        Err(w) => return Outcome::inconclusive(format!("{label}: {w}")),
    };
    let d = (r.value - 1.0).abs();
    let s = Z * r.std_error;
    let verdict = if d - s > tol {
        Verdict::Agrees
    } else if d + s <= tol {
        Verdict::Disagrees
    } else {
        Verdict::Inconclusive
    };
    Outcome::new(
        verdict,
        format!(
            "{label} = {} (differs from 1 by {:.1} %; tolerance {:.0} %)",
            fmt_est(r),
            100.0 * d,
            100.0 * tol
        ),
    )
}

/// Inverse-variance weighted mean of estimates (σ = 0 takes the smallest positive σ), its
/// error scaled up by √(χ²/dof) when the values scatter more than their errors.
pub(crate) fn weighted_mean(v: &[Result<Estimate, String>]) -> Result<Estimate, String> {
    let mut ok = Vec::new();
    for (k, e) in v.iter().enumerate() {
        match e {
            Ok(e) if e.value.is_finite() => ok.push(*e),
            Ok(_) => return Err(format!("value {k} is not finite")),
            Err(w) => return Err(format!("value {k}: {w}")),
        }
    }
    if ok.is_empty() {
        return Err("no values".into());
    }
    let smin = ok
        .iter()
        .map(|e| e.std_error)
        .filter(|s| *s > 0.0 && s.is_finite())
        .fold(f64::INFINITY, f64::min);
    let smin = if smin.is_finite() { smin } else { 1.0 };
    let w: Vec<f64> = ok
        .iter()
        .map(|e| {
            let s = if e.std_error > 0.0 && e.std_error.is_finite() {
                e.std_error
            } else {
                smin
            };
            1.0 / (s * s)
        })
        .collect();
    let sw: f64 = w.iter().sum();
    let m = ok.iter().zip(&w).map(|(e, w)| e.value * w).sum::<f64>() / sw;
    let mut se = (1.0 / sw).sqrt();
    if ok.len() > 1 {
        let chi2: f64 = ok
            .iter()
            .zip(&w)
            .map(|(e, w)| (e.value - m).powi(2) * w)
            .sum();
        se *= (chi2 / (ok.len() - 1) as f64).max(1.0).sqrt();
    }
    if ok.iter().all(|e| e.std_error == 0.0) && ok.len() == 1 {
        se = 0.0;
    }
    Ok(Estimate::new(m, se))
}

/// The relative gap 1 − b/a of two estimates, with first-order error.
pub(crate) fn rel_gap(
    a: &Result<Estimate, String>,
    b: &Result<Estimate, String>,
) -> Result<Estimate, String> {
    match (a, b) {
        (Ok(a), Ok(b)) if a.value != 0.0 => {
            let q = b.ratio(a);
            Ok(Estimate::new(1.0 - q.value, q.std_error))
        }
        (Ok(_), Ok(_)) => Err("zero reference".into()),
        (Err(e), _) | (_, Err(e)) => Err(e.clone()),
    }
}

/// "B below A": the weighted mean of the relative gaps 1 − B/A over `pairs` at least
/// [`MIN_GAP`] (±Zσ above: agrees; the whole interval below: disagrees).
pub(crate) fn below_check(claim: &str, pairs: &[(String, Result<Estimate, String>)]) -> Check {
    let gaps: Vec<Result<Estimate, String>> = pairs
        .iter()
        .map(|(l, g)| g.clone().map_err(|e| format!("{l}: {e}")))
        .collect();
    let m = weighted_mean(&gaps);
    let detail: Vec<String> = pairs
        .iter()
        .map(|(l, g)| match g {
            Ok(g) => format!(
                "{l}: {:+.1} ± {:.1} %",
                100.0 * g.value,
                100.0 * g.std_error
            ),
            Err(e) => format!("{l}: {e}"),
        })
        .collect();
    let mut o = in_band("mean relative gap", m, MIN_GAP, f64::INFINITY);
    o.measured = format!("{} [{}]", o.measured, detail.join("; "));
    Check::hard(
        claim,
        format!(
            "weighted mean over the compared points of 1 − B/A ≥ {:.0} % (±{Z}σ); disagrees if below it beyond {Z}σ",
            100.0 * MIN_GAP
        ),
        o,
    )
}

// ---------------------------------------------------------------------------------------------
// Scenes.

/// The tall event-driven bed of Figs 4.2, 4.3 and 4.24–4.26 (thesis: H/D 86 with the figure's
/// N). Quick: H/D 43 and N ≤ 2000, so that the five figures share one run set; smoke: the
/// smoke ED scene at N 20.
pub(crate) fn tall(mode: &Mode, thesis_n: usize) -> Percolation {
    match mode.size {
        Size::Smoke => sweeps::ed(mode, thesis_n.min(20)),
        Size::Quick => Percolation {
            h_over_d: 43.0,
            ..sweeps::ed(mode, thesis_n.min(2000))
        },
        Size::Full => Percolation {
            h_over_d: 86.0,
            ..sweeps::ed(mode, thesis_n)
        },
    }
}

/// The probes of the tall runs: snapshots at the thesis's times of Fig 4.24 and every
/// [`SNAP_INTERVAL`] s.
pub(crate) fn tall_probes() -> Probes {
    Probes {
        snapshots_at: SNAP_TIMES.to_vec(),
        snapshot_interval: Some(SNAP_INTERVAL),
        ..Probes::default()
    }
}

/// The tall runs at every seed of the round.
pub(crate) fn tall_runs(mode: &Mode, thesis_n: usize) -> Vec<RunSpec> {
    sweeps::at_seeds(tall(mode, thesis_n), mode)
        .into_iter()
        .map(|s| s.with_probes(tall_probes()))
        .collect()
}

/// Deviations of the tall runs.
pub(crate) fn tall_deviations(mode: &Mode, thesis_n: usize) -> Vec<String> {
    let mut v = tall(mode, thesis_n).deviations(86.0, Some(thesis_n));
    v.push(
        "laterally periodic 10 D × 10 D base (the thesis does not state this bed's base)".into(),
    );
    v
}

/// The M1 sweep's particle count at crowding number `n_p` (D/d 10); smoke keeps 8–40
/// particles.
pub(crate) fn m1_n(mode: &Mode, n_p: f64) -> usize {
    match mode.size {
        Size::Smoke => (n_p as usize).clamp(8, 40),
        _ => Percolation::n_for(n_p, 10.0),
    }
}

/// The M1 points: (N_p, scene).
pub(crate) fn m1(mode: &Mode) -> Vec<(f64, Percolation)> {
    sweeps::m1_np(mode)
        .into_iter()
        .map(|np| {
            let p = sweeps::md(mode, m1_n(mode, np));
            (p.n_p(), p)
        })
        .collect()
}

/// M2 (D/d 16, full only): the M1 particle counts at these crowding numbers, so that every
/// D/d 16 run has a D/d 10 twin at the same N (Fig 4.5) and the N_p range is the thesis's
/// 3.8–62 (Fig 4.30).
pub(crate) const M2_NP_AT_10: [f64; 6] = [16.0, 30.0, 60.0, 100.0, 157.0, 252.0];

/// The M2 scenes (D/d 16 at the M1 counts of [`M2_NP_AT_10`]; smoke: 8–16 particles).
pub(crate) fn m2(mode: &Mode) -> Vec<Percolation> {
    let ns: Vec<usize> = match mode.size {
        Size::Smoke => vec![8, 12, 16],
        _ => M2_NP_AT_10
            .iter()
            .map(|&np| Percolation::n_for(np, 10.0))
            .collect(),
    };
    ns.into_iter()
        .map(|n| {
            let p = sweeps::md(mode, n);
            Percolation {
                ratio: 16.0,
                // Smoke: the D/d 16 step is half the D/d 10 one; a short cap keeps CI cheap.
                time_cap: mode.pick(1.5, p.time_cap, p.time_cap),
                ..p
            }
        })
        .collect()
}

/// An M3 point: N particles at D/d `ratio`.
pub(crate) fn m3(mode: &Mode, n: usize, ratio: f64) -> Percolation {
    Percolation {
        ratio,
        ..sweeps::md(mode, n)
    }
}

/// An M4 point: N particles at e_pg (D/d 10 unless `ratio` says otherwise).
pub(crate) fn m4(mode: &Mode, n: usize, e_pg: f64, ratio: f64) -> Percolation {
    Percolation {
        e_pg,
        ratio,
        ..sweeps::md(mode, n)
    }
}

/// An M5 point: N particles at e_pp.
pub(crate) fn m5(mode: &Mode, n: usize, e_pp: f64) -> Percolation {
    Percolation {
        e_pp,
        ..sweeps::md(mode, n)
    }
}

/// Deviations of MD sweep points, deduplicated.
pub(crate) fn md_deviations(ps: &[Percolation], thesis_n: Option<usize>) -> Vec<String> {
    dedup(
        ps.iter()
            .flat_map(|p| p.deviations(14.0, thesis_n))
            .collect(),
    )
}

// ---------------------------------------------------------------------------------------------
// Figs 4.2 and 4.3: the batch's mean altitude and velocity on a tall ED bed.

/// N = 1 runs per seed of the round for the isolated-particle velocity.
fn isolated_per_seed(mode: &Mode) -> u64 {
    mode.pick(3, 10, 10)
}

fn isolated_runs(mode: &Mode) -> Vec<RunSpec> {
    let k = isolated_per_seed(mode) * mode.seeds as u64;
    let seeds: Vec<u64> = (0..k).map(|i| mode.base_seed + i).collect();
    Percolation {
        n: 1,
        ..tall(mode, 1)
    }
    .seeds(&seeds)
}

fn plan_tall_velocity(mode: &Mode) -> Plan {
    let p = tall(mode, 5000);
    let mut dev = tall_deviations(mode, 5000);
    dev.push("D/d = 10 (the thesis does not state D/d for Figs 4.2–4.3)".into());
    let iso = isolated_runs(mode);
    dev.push(format!(
        "the isolated-particle velocity V_1 comes from {} runs of N = 1 on the same scene (a new bed each): V_1 = (H_init − d/2)/(t_exit − t_init)",
        iso.len()
    ));
    plan_of(
        vec![
            pp("batch", p.n as f64, tall_runs(mode, 5000)),
            pp("isolated", 1.0, iso),
        ],
        dev,
        ED_ENGINE,
    )
}

/// Mean altitude ⟨z⟩ of a moment sample.
fn z_of(m: &tamis_core::MomentSample) -> f64 {
    m.mean.z
}

/// V_stat: −slope of ⟨z⟩ over W, m/s.
fn v_stat_w(r: &RunRecord) -> Result<Estimate, String> {
    let s = shape_on_w(r, &|t, _| t, &z_of)?;
    Ok(Estimate::new(-s.slope.value, s.slope.std_error))
}

/// κ of ⟨z⟩(t) on W.
fn z_kappa(r: &RunRecord) -> Result<Estimate, String> {
    shape_on_w(r, &|t, _| t, &z_of).map(|s| s.kappa)
}

/// First time (from release) ⟨z⟩ is at or below `z`.
fn z_crossing(r: &RunRecord, z: f64) -> Option<f64> {
    let t0 = t0(r);
    r.obs
        .samples
        .iter()
        .find(|s| s.mean.z <= z)
        .map(|s| s.time - t0)
}

/// V_top / V_stat: the mean speed of ⟨z⟩ over the first 3 D below the bed top against V_stat.
fn v_top_ratio(r: &RunRecord) -> Result<Estimate, String> {
    let d = r.bed_diameter;
    let (Some(a), Some(b)) = (z_crossing(r, r.bed_top), z_crossing(r, r.bed_top - 3.0 * d)) else {
        return Err("⟨z⟩ never reaches 3 D below the bed top".into());
    };
    if b <= a {
        return Err("⟨z⟩ crosses the top 3 D within one sample".into());
    }
    let dt_s = sample_dt(r);
    let v = 3.0 * d / (b - a);
    // One sample interval of uncertainty on the crossing interval.
    let top = Estimate::new(v, v * dt_s / (b - a));
    Ok(top.ratio(&v_stat_w(r)?))
}

/// The moment sampling interval of a run, s.
pub(crate) fn sample_dt(r: &RunRecord) -> f64 {
    match &r.obs.samples[..] {
        [a, b, ..] => b.time - a.time,
        _ => 0.01,
    }
}

/// The isolated particle's mean velocity below H_init, (H_init − d/2)/(t_exit − t_init), m/s.
fn v_isolated(r: &RunRecord) -> Result<Estimate, String> {
    let t = observables::mean_transit(r)?;
    let depth = r.h_init - 0.5 * r.particle_diameter;
    if t.value.is_nan() || t.value <= 0.0 {
        return Err("zero net transit".into());
    }
    Ok(Estimate::new(
        depth / t.value,
        depth * t.std_error / (t.value * t.value),
    ))
}

/// The batch velocity V(t − t₀) = −d⟨z⟩/dt, smoothed over 0.05 s, from the entry t₀ (⟨z⟩ at
/// the bed top) to the first exit; with the noise σ_V of the smoothed curve.
fn velocity_curve(r: &RunRecord) -> Result<(Vec<f64>, Vec<f64>, f64), String> {
    let Some(t_entry) = z_crossing(r, r.bed_top) else {
        return Err("⟨z⟩ never enters the bed".into());
    };
    let end = first_exit(r).unwrap_or(f64::INFINITY);
    let s = samples_in(r, t_entry, end);
    if s.len() < 20 {
        return Err(format!("{} samples between entry and first exit", s.len()));
    }
    let t: Vec<f64> = s.iter().map(|(t, _)| *t).collect();
    let z: Vec<f64> = s.iter().map(|(_, m)| m.mean.z).collect();
    let v = batch_velocity(&t, &z).map_err(|e| e.to_string())?;
    let k = ((0.05 / sample_dt(r)).round() as usize).max(1);
    let h = k / 2;
    let vs: Vec<f64> = (0..v.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(h), (i + h + 1).min(v.len()));
            v[a..b].iter().sum::<f64>() / (b - a) as f64
        })
        .collect();
    let resid = (v.iter().zip(&vs).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / v.len() as f64)
        .sqrt()
        / (k as f64).sqrt();
    Ok((t.iter().map(|x| x - t_entry).collect(), vs, resid))
}

/// V_max / V_stat.
/// The acceleration phase: (V_max − V(t₀)) / V_stat.
fn acceleration(r: &RunRecord) -> Result<Estimate, String> {
    let (_, v, sv) = velocity_curve(r)?;
    let vmax = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let vs = v_stat_w(r)?;
    Ok(Estimate::new(
        (vmax - v[0]) / vs.value,
        std::f64::consts::SQRT_2 * sv / vs.value,
    ))
}

fn peak_ratio(r: &RunRecord) -> Result<Estimate, String> {
    let (_, v, sv) = velocity_curve(r)?;
    let vmax = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Ok(Estimate::new(vmax, sv).ratio(&v_stat_w(r)?))
}

/// The relaxation after the peak: (τ / window length, fitted asymptote / V_stat).
fn relaxation(r: &RunRecord) -> Result<(Estimate, Estimate), String> {
    let (t, v, _) = velocity_curve(r)?;
    let ipk = v
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map_or(0, |p| p.0);
    let (tt, vv): (Vec<f64>, Vec<f64>) = t[ipk..]
        .iter()
        .zip(&v[ipk..])
        .map(|(a, b)| (a - t[ipk], *b))
        .unzip();
    if tt.len() < 10 {
        return Err(format!("{} samples after the velocity peak", tt.len()));
    }
    let span = tt[tt.len() - 1];
    let f = fit_velocity_relaxation(&tt, &vv).map_err(|e| e.to_string())?;
    if !f.termination.converged() {
        return Err(format!(
            "relaxation fit did not converge ({:?})",
            f.termination
        ));
    }
    Ok((f.tau.scale(1.0 / span), f.v_stat.ratio(&v_stat_w(r)?)))
}

fn z_plot(plan: &Plan, results: &Results) -> Option<Plot> {
    let r = plan.series("batch").next()?.runs.first()?;
    let r = results.get(r).ok()?;
    let t0 = t0(r);
    let step = (r.obs.samples.len() / 200).max(1);
    let pts = r
        .obs
        .samples
        .iter()
        .step_by(step)
        .map(|s| Point::ok(s.time - t0, Estimate::new(s.mean.z, 0.0)))
        .collect();
    Some(plot(
        "fig4_2",
        "Mean altitude of the batch (first seed)",
        "t (s)",
        "⟨z⟩ (m)",
        &[Series::new("⟨z⟩", pts)],
        1.0,
    ))
}

/// The checks of Fig 4.2 from the combined per-run measurements.
pub(crate) fn checks_4_2(
    kappa: &Result<Estimate, String>,
    transient: &Result<Estimate, String>,
    vstat: &Result<Estimate, String>,
    v1: &Result<Estimate, String>,
) -> Vec<Check> {
    vec![
        linear_check("⟨z⟩(t) is linear on W (constant mean velocity)", kappa),
        Check::hard(
            "the top of the bed is a transient: the mean speed over the first 3 D below the top is not V_stat",
            "V_top/V_stat differs from 1 by more than 10 % beyond 2σ (plan.md tolerance); equal within 10 %: disagrees",
            differs("V_top/V_stat", transient.clone(), 0.10),
        ),
        Check::hard(
            "(inset) the constant mean velocity is that of isolated particles",
            "V_stat (slope of ⟨z⟩ on W) within ±20 % of V_1 from the N = 1 runs (plan.md), ±2σ",
            ratio_near_one("V_stat vs V_1", vstat.clone(), v1.clone(), 0.20),
        ),
    ]
}

fn judge_4_2(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let kappa = single(plan, results, "batch", &z_kappa).y;
    let vstat = single(plan, results, "batch", &v_stat_w).y;
    let transient = single(plan, results, "batch", &v_top_ratio).y;
    let v1 = single(plan, results, "isolated", &v_isolated).y;
    let mut t = Table::new(&["quantity", "value"]);
    t.row(est_row("κ of ⟨z⟩ on W", &kappa, 1.0));
    t.row(est_row("V_stat (cm/s)", &vstat, 100.0));
    t.row(est_row("V_top/V_stat", &transient, 1.0));
    t.row(est_row("V_1, isolated (cm/s)", &v1, 100.0));
    Judgement {
        checks: checks_4_2(&kappa, &transient, &vstat, &v1),
        tables: vec![t],
        plots: z_plot(plan, results).into_iter().collect(),
        notes: Vec::new(),
    }
}

/// The checks of Fig 4.3.
pub(crate) fn checks_4_3(
    accel: &Result<Estimate, String>,
    peak: &Result<Estimate, String>,
    tau: &Result<Estimate, String>,
    asym: &Result<Estimate, String>,
    vstat: &Result<Estimate, String>,
    v1: &Result<Estimate, String>,
) -> Vec<Check> {
    vec![
        Check::hard(
            "V(t − t₀) first accelerates (t₀: the batch enters the bed)",
            "(V_max − V(t₀))/V_stat ≥ 0.1 beyond 2σ, t₀ the time ⟨z⟩ crosses the bed top; a maximum at t₀ (no acceleration) disagrees",
            in_band("(V_max − V(t₀))/V_stat", accel.clone(), 0.1, f64::INFINITY),
        ),
        Check::hard(
            "V(t − t₀) reaches a maximum above V_stat",
            "V_max/V_stat ≥ 1.2 (plan.md; 0.05 s smoothing), ±2σ",
            in_band("V_max/V_stat", peak.clone(), 1.2, f64::INFINITY),
        ),
        Check::hard(
            "then relaxes exponentially (4.2): the relaxation completes within the run",
            "τ of the fit V_stat + (V₀ − V_stat) e^{−t/τ} after the peak is at most 1/3 of the fitted span (±2σ); beyond: disagrees",
            in_band("τ / span", tau.clone(), 0.0, 1.0 / 3.0),
        ),
        Check::hard(
            "the exponential relaxes to V_stat",
            "fitted asymptote / V_stat (slope of ⟨z⟩ on W) within ±15 % (plan.md), ±2σ",
            in_band("V_∞/V_stat", asym.clone(), 0.85, 1.15),
        ),
        Check::hard(
            "V_stat is the velocity of an isolated particle",
            "V_stat / V_1 within ±15 % (plan.md), ±2σ",
            ratio_near_one("V_stat vs V_1", vstat.clone(), v1.clone(), 0.15),
        ),
    ]
}

fn judge_4_3(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let accel = single(plan, results, "batch", &acceleration).y;
    let peak = single(plan, results, "batch", &peak_ratio).y;
    let tau = single(plan, results, "batch", &|r| relaxation(r).map(|x| x.0)).y;
    let asym = single(plan, results, "batch", &|r| relaxation(r).map(|x| x.1)).y;
    let vstat = single(plan, results, "batch", &v_stat_w).y;
    let v1 = single(plan, results, "isolated", &v_isolated).y;
    let mut t = Table::new(&["quantity", "value"]);
    t.row(est_row("(V_max − V(t₀))/V_stat", &accel, 1.0));
    t.row(est_row("V_max/V_stat", &peak, 1.0));
    t.row(est_row("τ / span", &tau, 1.0));
    t.row(est_row("V_∞/V_stat", &asym, 1.0));
    t.row(est_row("V_stat (cm/s)", &vstat, 100.0));
    t.row(est_row("V_1 (cm/s)", &v1, 100.0));
    let mut plots = Vec::new();
    if let Some(r) = plan
        .series("batch")
        .next()
        .and_then(|p| p.runs.first())
        .and_then(|s| results.get(s).ok())
        && let Ok((t, v, _)) = velocity_curve(r)
    {
        let step = (t.len() / 200).max(1);
        let pts = t
            .iter()
            .zip(&v)
            .step_by(step)
            .map(|(a, b)| Point::ok(*a, Estimate::new(100.0 * b, 0.0)))
            .collect();
        plots.push(plot(
            "fig4_3",
            "Batch velocity after entry (first seed, 0.05 s smoothing)",
            "t − t₀ (s)",
            "V (cm/s)",
            &[Series::new("V", pts)],
            1.0,
        ));
    }
    Judgement {
        checks: checks_4_3(&accel, &peak, &tau, &asym, &vstat, &v1),
        tables: vec![t],
        plots,
        notes: Vec::new(),
    }
}

// ---------------------------------------------------------------------------------------------
// Figs 4.4–4.10: t_init.

/// The M1 point nearest N = 5000 (Fig 4.4).
fn fig44_point(mode: &Mode) -> Percolation {
    m1(mode)
        .into_iter()
        .map(|(_, p)| p)
        .min_by_key(|p| (p.n as i64 - 5000).abs())
        .unwrap_or_else(|| sweeps::md(mode, 5000))
}

fn plan_4_4(mode: &Mode) -> Plan {
    let p = fig44_point(mode);
    plan_of(
        vec![pp(
            format!("N = {}", p.n),
            p.n as f64,
            sweeps::at_seeds(p, mode),
        )],
        p.deviations(14.0, Some(5000)),
        MD_ENGINE,
    )
}

/// t_init values of a run, or why they cannot be used (fewer than 99 % crossed H_init).
fn t_init_checked(r: &RunRecord) -> Result<Vec<f64>, String> {
    observables::mean_t_init(r)?;
    let v = observables::t_init_values(r);
    if v.len() < 3 {
        return Err(format!("{} first passages", v.len()));
    }
    Ok(v)
}

fn mean_minus_median(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64 - median(v)
}

/// Bootstrap resamples per statistic.
pub(crate) const DRAWS: usize = 200;

fn t_init_skew(r: &RunRecord) -> Result<Estimate, String> {
    let v = t_init_checked(r)?;
    bootstrap(&v, DRAWS, skewness).ok_or_else(|| "skewness not finite".into())
}

fn t_init_gap(r: &RunRecord) -> Result<Estimate, String> {
    let v = t_init_checked(r)?;
    bootstrap(&v, DRAWS, mean_minus_median).ok_or_else(|| "mean − median not finite".into())
}

/// The checks of Fig 4.4.
pub(crate) fn checks_4_4(
    skew: &Result<Estimate, String>,
    gap: &Result<Estimate, String>,
) -> Vec<Check> {
    vec![
        Check::hard(
            "the pdf of t_init has a tail towards long times",
            "skewness g₁ > 0 beyond 2σ (particle bootstrap per seed, combined over seeds); significantly negative: disagrees",
            in_band("g₁(t_init)", skew.clone(), 0.0, f64::INFINITY),
        ),
        Check::hard(
            "the mean of t_init exceeds its median (the same tail)",
            "mean − median > 0 beyond 2σ (bootstrap); significantly negative: disagrees",
            in_band("mean − median (s)", gap.clone(), 0.0, f64::INFINITY),
        ),
    ]
}

/// A probability-density histogram of `v` on `bins` equal bins, as a series (Poisson errors).
pub(crate) fn histogram(label: &str, v: &[f64], bins: usize) -> Series {
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    if v.is_empty() || hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return Series::new(label, Vec::new());
    }
    let w = (hi - lo) / bins as f64;
    let mut c = vec![0usize; bins];
    for &x in v {
        c[(((x - lo) / w) as usize).min(bins - 1)] += 1;
    }
    let n = v.len() as f64;
    Series::new(
        label,
        c.iter()
            .enumerate()
            .map(|(k, &m)| {
                Point::ok(
                    lo + (k as f64 + 0.5) * w,
                    Estimate::new(m as f64 / (n * w), (m as f64).sqrt() / (n * w)),
                )
            })
            .collect(),
    )
}

fn judge_4_4(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let name = series_names(plan).into_iter().next().unwrap_or_default();
    let skew = single(plan, results, &name, &t_init_skew).y;
    let gap = single(plan, results, &name, &t_init_gap).y;
    let pooled: Vec<f64> = plan
        .series(&name)
        .flat_map(|p| p.runs.iter())
        .filter_map(|s| results.get(s).ok())
        .flat_map(observables::t_init_values)
        .collect();
    let mut t = Table::new(&["quantity", "value"]);
    t.row(est_row("skewness g₁", &skew, 1.0));
    t.row(est_row("mean − median (s)", &gap, 1.0));
    let mut notes = Vec::new();
    if !pooled.is_empty() {
        notes.push(format!(
            "{} first passages pooled over seeds: mean {} s, median {} s, 90th percentile {} s",
            pooled.len(),
            fmt(pooled.iter().sum::<f64>() / pooled.len() as f64),
            fmt(median(&pooled)),
            fmt(quantile(&pooled, 0.9))
        ));
    }
    Judgement {
        checks: checks_4_4(&skew, &gap),
        tables: vec![t],
        plots: vec![plot(
            "fig4_4",
            "pdf of t_init (seeds pooled)",
            "t_init (s)",
            "pdf (1/s)",
            &[histogram(&name, &pooled, 30)],
            1.0,
        )],
        notes,
    }
}

// Fig 4.5.

fn plan_4_5(mode: &Mode) -> Plan {
    let m1 = m1(mode);
    let mut points: Vec<PlanPoint> = m1
        .iter()
        .map(|(_, p)| pp("D/d = 10", p.n as f64, sweeps::at_seeds(*p, mode)))
        .collect();
    let mut scenes: Vec<Percolation> = m1.iter().map(|x| x.1).collect();
    let mut dev = Vec::new();
    if mode.size == Size::Full {
        for p in m2(mode) {
            points.push(pp("D/d = 16", p.n as f64, sweeps::at_seeds(p, mode)));
            scenes.push(p);
        }
    } else {
        // The D/d 16 runs cost 2× per particle (dt ∝ d^{3/2}) and are this family's own: in
        // quick and smoke the lower curve at larger D/d is judged on the shared D/d sweep.
        let n = sweeps::sweep_ns(mode)[0];
        for r in sweeps::ratios(mode) {
            if r >= 10.0 {
                let p = m3(mode, n, r);
                points.push(pp(
                    format!("N = {n} (D/d sweep)"),
                    r,
                    sweeps::at_seeds(p, mode),
                ));
                scenes.push(p);
            }
        }
        dev.push(format!(
            "the D/d 16 curve runs in --full only; here \"lower at larger D/d\" compares D/d 10 with the shared D/d sweep's larger ratios at N = {n}"
        ));
    }
    dev.extend(md_deviations(&scenes, None));
    plan_of(points, dev, MD_ENGINE)
}

/// The checks of Fig 4.5: the D/d 10 curve, the optional D/d 16 curve, and the relative gaps
/// 1 − t(larger D/d)/t(D/d 10) at matched points.
pub(crate) fn checks_4_5(
    s10: &Series,
    s16: Option<&Series>,
    gaps: &[(String, Result<Estimate, String>)],
) -> Vec<Check> {
    let mut c = vec![Check::hard(
        "⟨t_init⟩ rises with N (D/d 10)",
        crate::criteria::trend_criterion(Direction::Increasing, MIN_CHANGE),
        trend(s10, Direction::Increasing, MIN_CHANGE),
    )];
    if let Some(s16) = s16 {
        c.push(Check::hard(
            "⟨t_init⟩ rises with N (D/d 16)",
            crate::criteria::trend_criterion(Direction::Increasing, MIN_CHANGE),
            trend(s16, Direction::Increasing, MIN_CHANGE),
        ));
    }
    c.push(below_check(
        "⟨t_init⟩ is lower at the larger D/d (thesis: D/d 16 below D/d 10)",
        gaps,
    ));
    c.push(Check::soft(
        "the rise \"semble ralentir et tendre vers une saturation\" at large N",
        crate::criteria::saturates_criterion(4000.0, 0.5) + " (on N ≥ 900)",
        saturates(
            &s10.range(900.0, f64::INFINITY),
            Direction::Increasing,
            4000.0,
            0.5,
        ),
    ));
    c.push(Check::soft(
        "a \"légère diminution\" of ⟨t_init⟩ at a few hundred particles",
        crate::criteria::trend_criterion(Direction::Decreasing, 0.0) + " on N ∈ [150, 1000]",
        trend(&s10.range(150.0, 1000.0), Direction::Decreasing, 0.0),
    ));
    c
}

fn judge_4_5(mode: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let f: &dyn Fn(&RunRecord) -> Result<Estimate, String> = &observables::mean_t_init;
    let s10 = series_of(plan, results, "D/d = 10", f);
    let mut all = vec![s10.clone()];
    let mut gaps = Vec::new();
    let s16 = if mode.size == Size::Full {
        let s16 = series_of(plan, results, "D/d = 16", f);
        for p in &s16.points {
            let twin = s10.points.iter().find(|q| q.x == p.x);
            let g = match twin {
                Some(q) => rel_gap(&q.y, &p.y),
                None => Err("no D/d 10 run at this N".into()),
            };
            gaps.push((format!("N = {}", fmt(p.x)), g));
        }
        all.push(s16.clone());
        Some(s16)
    } else {
        let name = series_names(plan)
            .into_iter()
            .find(|s| s.contains("D/d sweep"))
            .unwrap_or_default();
        let sw = series_of(plan, results, &name, f);
        let base = sw.points.iter().find(|p| p.x == 10.0).map(|p| p.y.clone());
        for p in sw.points.iter().filter(|p| p.x > 10.0) {
            let g = match &base {
                Some(b) => rel_gap(b, &p.y),
                None => Err("no D/d 10 point".into()),
            };
            gaps.push((format!("D/d {} vs 10", fmt(p.x)), g));
        }
        all.push(sw);
        None
    };
    Judgement {
        checks: checks_4_5(&s10, s16.as_ref(), &gaps),
        tables: vec![table(&all, "N or D/d", "⟨t_init⟩ (s)", 1.0)],
        plots: vec![plot(
            "fig4_5",
            "⟨t_init⟩ against N",
            "N",
            "⟨t_init⟩ (s)",
            &all[..s16.as_ref().map_or(1, |_| 2)],
            1.0,
        )],
        notes: Vec::new(),
    }
}

// Fig 4.6.

fn plan_4_6(mode: &Mode) -> Plan {
    let min_n = mode.pick(0, 500, 500);
    let ps: Vec<Percolation> = m1(mode)
        .into_iter()
        .map(|x| x.1)
        .filter(|p| p.n >= min_n)
        .collect();
    let mut points = Vec::new();
    for p in &ps {
        for s in ["std(t_init)", "q90 − q10"] {
            points.push(pp(s, p.n as f64, sweeps::at_seeds(*p, mode)));
        }
    }
    let mut dev = md_deviations(&ps, None);
    dev.push("every M1 point with N ≥ 500 (thesis: N = 500, 5000, 8000)".into());
    plan_of(points, dev, MD_ENGINE)
}

fn t_init_std(r: &RunRecord) -> Result<Estimate, String> {
    let v = t_init_checked(r)?;
    bootstrap(&v, DRAWS, |x| {
        let m = x.iter().sum::<f64>() / x.len() as f64;
        (x.iter().map(|a| (a - m).powi(2)).sum::<f64>() / (x.len() as f64 - 1.0).max(1.0)).sqrt()
    })
    .ok_or_else(|| "std not finite".into())
}

fn t_init_idr(r: &RunRecord) -> Result<Estimate, String> {
    let v = t_init_checked(r)?;
    bootstrap(&v, DRAWS, |x| quantile(x, 0.9) - quantile(x, 0.1))
        .ok_or_else(|| "interdecile range not finite".into())
}

/// The checks of Fig 4.6: both widths rise with N.
pub(crate) fn checks_4_6(std: &Series, idr: &Series) -> Vec<Check> {
    vec![
        Check::hard(
            "the pdf of t_init widens with N (standard deviation)",
            crate::criteria::trend_criterion(Direction::Increasing, MIN_CHANGE),
            trend(std, Direction::Increasing, MIN_CHANGE),
        ),
        Check::hard(
            "the pdf of t_init widens with N (interdecile range q90 − q10)",
            crate::criteria::trend_criterion(Direction::Increasing, MIN_CHANGE),
            trend(idr, Direction::Increasing, MIN_CHANGE),
        ),
    ]
}

fn judge_4_6(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let std = series_of(plan, results, "std(t_init)", &t_init_std);
    let idr = series_of(plan, results, "q90 − q10", &t_init_idr);
    let all = [std.clone(), idr.clone()];
    let mut plots = vec![plot(
        "fig4_6_width",
        "Width of the t_init pdf against N",
        "N",
        "s",
        &all,
        1.0,
    )];
    let pdfs: Vec<Series> = plan
        .series("std(t_init)")
        .filter_map(|p| {
            let v: Vec<f64> = p
                .runs
                .iter()
                .filter_map(|s| results.get(s).ok())
                .flat_map(observables::t_init_values)
                .collect();
            (!v.is_empty()).then(|| histogram(&format!("N = {}", fmt(p.x)), &v, 30))
        })
        .collect();
    plots.push(plot(
        "fig4_6",
        "pdfs of t_init (seeds pooled)",
        "t_init (s)",
        "pdf (1/s)",
        &pdfs,
        1.0,
    ));
    Judgement {
        checks: checks_4_6(&std, &idr),
        tables: vec![table(&all, "N", "width (s)", 1.0)],
        plots,
        notes: Vec::new(),
    }
}

// Figs 4.7 and 4.8.

/// The shared D/d sweep (M3): one series per N of [`sweeps::sweep_ns`], x = D/d.
pub(crate) fn plan_ratio_sweep(mode: &Mode) -> Plan {
    let mut points = Vec::new();
    let mut ps = Vec::new();
    for n in sweeps::sweep_ns(mode) {
        for r in sweeps::ratios(mode) {
            let p = m3(mode, n, r);
            points.push(pp(format!("N = {n}"), r, sweeps::at_seeds(p, mode)));
            ps.push(p);
        }
    }
    plan_of(points, md_deviations(&ps, None), MD_ENGINE)
}

fn t_init_series(plan: &Plan, results: &Results) -> Vec<Series> {
    series_names(plan)
        .iter()
        .map(|n| series_of(plan, results, n, &observables::mean_t_init))
        .collect()
}

/// The checks of Fig 4.7: ⟨t_init⟩ falls with D/d on every series.
pub(crate) fn checks_4_7(series: &[Series]) -> Vec<Check> {
    series
        .iter()
        .map(|s| {
            Check::hard(
                format!("⟨t_init⟩ falls with D/d ({})", s.label),
                crate::criteria::trend_criterion(Direction::Decreasing, MIN_CHANGE),
                trend(s, Direction::Decreasing, MIN_CHANGE),
            )
        })
        .collect()
}

fn judge_4_7(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = t_init_series(plan, results);
    Judgement {
        checks: checks_4_7(&s),
        tables: vec![table(&s, "D/d", "⟨t_init⟩ (s)", 1.0)],
        plots: vec![plot(
            "fig4_7",
            "⟨t_init⟩ against D/d",
            "D/d",
            "⟨t_init⟩ (s)",
            &s,
            1.0,
        )],
        notes: Vec::new(),
    }
}

/// The checks of Fig 4.8: ⟨t_init⟩ linear and rising in (D/d)^−3 (series already mapped).
pub(crate) fn checks_4_8(series: &[Series]) -> Vec<Check> {
    series
        .iter()
        .map(|s| {
            Check::hard(
                format!("⟨t_init⟩ is linear and rising in (D/d)^−3 ({})", s.label),
                crate::criteria::linear_criterion(Direction::Increasing, MAX_CURV),
                linear(s, Direction::Increasing, MAX_CURV),
            )
        })
        .collect()
}

fn judge_4_8(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s: Vec<Series> = t_init_series(plan, results)
        .iter()
        .map(|s| s.map_x(|x| x.powi(-3)))
        .collect();
    Judgement {
        checks: checks_4_8(&s),
        tables: vec![table(&s, "(D/d)^−3", "⟨t_init⟩ (s)", 1.0)],
        plots: vec![plot(
            "fig4_8",
            "⟨t_init⟩ against (D/d)^−3",
            "(D/d)^−3",
            "⟨t_init⟩ (s)",
            &s,
            1.0,
        )],
        notes: Vec::new(),
    }
}

// Figs 4.9 and 4.10.

fn plan_4_9(mode: &Mode) -> Plan {
    let mut points = Vec::new();
    let mut ps = Vec::new();
    let ratios: Vec<f64> = match mode.size {
        Size::Full => vec![10.0, 16.0],
        _ => vec![10.0],
    };
    for &ratio in &ratios {
        for n in sweeps::sweep_ns(mode) {
            for e in sweeps::e_pg_list(mode) {
                let p = m4(mode, n, e, ratio);
                points.push(pp(
                    format!("N = {n}, D/d = {ratio}"),
                    e,
                    sweeps::at_seeds(p, mode),
                ));
                ps.push(p);
            }
        }
    }
    let mut dev = md_deviations(&ps, None);
    if mode.size != Size::Full {
        dev.push("the D/d 16 series runs in --full only (this family's own runs, 2× the cost per particle)".into());
    }
    plan_of(points, dev, MD_ENGINE)
}

/// The checks of Fig 4.9: ⟨t_init⟩ rises with e_pg on every series.
pub(crate) fn checks_4_9(series: &[Series]) -> Vec<Check> {
    series
        .iter()
        .map(|s| {
            Check::hard(
                format!("⟨t_init⟩ rises with e_pg ({})", s.label),
                crate::criteria::trend_criterion(Direction::Increasing, MIN_CHANGE),
                trend(s, Direction::Increasing, MIN_CHANGE),
            )
        })
        .collect()
}

fn judge_4_9(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = t_init_series(plan, results);
    Judgement {
        checks: checks_4_9(&s),
        tables: vec![table(&s, "e_pg", "⟨t_init⟩ (s)", 1.0)],
        plots: vec![plot(
            "fig4_9",
            "⟨t_init⟩ against e_pg",
            "e_pg",
            "⟨t_init⟩ (s)",
            &s,
            1.0,
        )],
        notes: Vec::new(),
    }
}

fn plan_4_10(mode: &Mode) -> Plan {
    let mut points = Vec::new();
    let mut ps = Vec::new();
    for n in sweeps::sweep_ns(mode) {
        for e in sweeps::e_pp_list(mode) {
            let p = m5(mode, n, e);
            points.push(pp(format!("N = {n}"), e, sweeps::at_seeds(p, mode)));
            ps.push(p);
        }
    }
    plan_of(points, md_deviations(&ps, None), MD_ENGINE)
}

/// Tolerance of "⟨t_init⟩ à peu près constant" in e_pp (plan.md: 10 %).
const FLAT_T_INIT: f64 = 0.10;

/// The checks of Fig 4.10: ⟨t_init⟩ flat in e_pp on every series.
pub(crate) fn checks_4_10(series: &[Series]) -> Vec<Check> {
    series
        .iter()
        .map(|s| {
            Check::hard(
                format!("⟨t_init⟩ does not depend on e_pp ({})", s.label),
                crate::criteria::flat_criterion(FLAT_T_INIT),
                flat(s, FLAT_T_INIT),
            )
        })
        .collect()
}

fn judge_4_10(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = t_init_series(plan, results);
    Judgement {
        checks: checks_4_10(&s),
        tables: vec![table(&s, "e_pp", "⟨t_init⟩ (s)", 1.0)],
        plots: vec![plot(
            "fig4_10",
            "⟨t_init⟩ against e_pp",
            "e_pp",
            "⟨t_init⟩ (s)",
            &s,
            1.0,
        )],
        notes: Vec::new(),
    }
}

// ---------------------------------------------------------------------------------------------
// The registry entries.

/// The family's registry entries.
pub static FIGURES: &[FigureSpec] = &[
    FigureSpec {
        id: "4.2",
        title: "Mean altitude of a batch on a tall bed",
        claim: "« nous observons que l'écoulement se fait avec une vitesse moyenne de percolation constante […] dans la partie haute de l'empilement, le paquet de particules a besoin d'un certain laps de temps pour atteindre une vitesse moyenne de percolation constante » ; insert : « une vitesse moyenne de percolation constante correspondant à la vitesse moyenne d'écoulement de particules isolées ». (The batch falls at a constant mean velocity after a transient at the top of the bed; at long times its velocity is that of isolated particles.)",
        source: "§4.2.1, l. 1560–1568; Fig 4.2 caption l. 1566 (ED, N 5000, H/D 86)",
        thesis_engine: ThesisEngine::Ed,
        criteria: "(1) ⟨z⟩(t) linear on W = [95 % passed H_init, 5 % exited]: the relative curvature κ of a quadratic fit within ±10 % (±2σ over seeds); (2) transient: the mean speed of ⟨z⟩ over the first 3 D below the bed top differs from V_stat (slope on W) by more than 10 % beyond 2σ, and equal within 10 % disagrees; (3) inset: V_stat within ±20 % of the isolated-particle velocity V_1 = (H_init − d/2)/(t_exit − t_init) of N = 1 runs on the same scene (tolerances from plan.md; the slope of ⟨z⟩ after most particles have left is not used: removing the lowest particles biases it).",
        plan: plan_tall_velocity,
        judge: judge_4_2,
    },
    FigureSpec {
        id: "4.3",
        title: "Batch velocity after entry: acceleration, then exponential relaxation",
        claim: "« le paquet de particules subit une phase d'accélération puis une phase de décélération pour demeurer avec une vitesse moyenne de percolation V_stat constante correspondant à la vitesse d'une particule isolée » ; « Cette relaxation suit une loi exponentielle ». (The batch accelerates, then decelerates exponentially to a constant V_stat, the velocity of an isolated particle.)",
        source: "§4.2.1, l. 1570; Fig 4.3 caption l. 1577; (4.2) (ED, N 5000, H/D 86)",
        thesis_engine: ThesisEngine::Ed,
        criteria: "V(t − t₀) = −d⟨z⟩/dt smoothed over 0.05 s from the entry t₀ (⟨z⟩ at the bed top) to the first exit. (0) acceleration: (V_max − V(t₀))/V_stat ≥ 0.1 beyond 2σ (a judgement); (1) V_max/V_stat ≥ 1.2 (plan.md), ±2σ; (2) the fit V_stat + (V₀ − V_stat) e^{−t/τ} after the peak has τ ≤ 1/3 of the fitted span (it relaxes within the run), ±2σ; (3) its asymptote within ±15 % of V_stat from the slope of ⟨z⟩ on W; (4) V_stat within ±15 % of the isolated-particle velocity V_1 (N = 1 runs, plan.md).",
        plan: plan_tall_velocity,
        judge: judge_4_3,
    },
    FigureSpec {
        id: "4.4",
        title: "pdf of the first-passage time t_init",
        claim: "« La figure 4.4 traduit un étalement des t_init vers les temps longs. » (The distribution of t_init spreads towards long times.)",
        source: "§4.2.2, l. 1587; Fig 4.4 caption l. 1590 (MD, N 5000, D/d 10, H/D 14)",
        thesis_engine: ThesisEngine::Md,
        criteria: "At the M1 point nearest N = 5000, with t_init the first crossing of H_init = top − 2D (≥ 99 % must cross): skewness g₁ > 0 beyond 2σ and mean − median > 0 beyond 2σ (particle bootstrap per seed, 200 draws, combined over seeds); significantly negative: disagrees.",
        plan: plan_4_4,
        judge: judge_4_4,
    },
    FigureSpec {
        id: "4.5",
        title: "⟨t_init⟩ against N for D/d 10 and 16",
        claim: "« d'une manière générale, le temps moyen ⟨t_init⟩ augmente avec le nombre de particules » ; « une légère diminution du temps moyen […] de l'ordre de quelques centaines » ; « l'augmentation de ⟨t_init⟩ avec N semble ralentir et tendre vers une saturation » ; « la valeur de ⟨t_init⟩ est plus faible pour un rapport D/d = 16 que pour un rapport D/d = 10 ». (⟨t_init⟩ rises with N, with a slight dip at a few hundred, seems to saturate, and is lower at D/d 16.)",
        source: "§4.2.3, l. 1603–1608; Fig 4.5 caption l. 1601 (MD, H/D 14)",
        thesis_engine: ThesisEngine::Md,
        criteria: "(1) ⟨t_init⟩ rises with N over the M1 sweep (weighted slope beyond 2σ, change ≥ 10 % of the mean; too flat or reversed beyond 2σ disagrees), and the same for D/d 16 (full); (2) lower at the larger D/d: weighted mean of 1 − t(D/d 16)/t(D/d 10) over matched N ≥ 5 % beyond 2σ (full; quick/smoke: the shared D/d sweep's ratios ≥ 14 against D/d 10 at the same N); soft: saturation (slope beyond N 4000 ≤ 0.5 × the slope on [900, 4000]) and the dip (falls on N ∈ [150, 1000]).",
        plan: plan_4_5,
        judge: judge_4_5,
    },
    FigureSpec {
        id: "4.6",
        title: "t_init pdfs broaden with N",
        claim: "« en augmentant le nombre de particules à l'entrée du milieu poreux, on retarde leur injection dans le milieu poreux. Ceci est par exemple visible sur la figure 4.6 qui montre la dispersion des t_init pour N = 500, N = 5000 et N = 8000. » (More particles delay the injection: the t_init distribution widens with N.)",
        source: "§4.2.3, l. 1603; Fig 4.6 caption l. 1606 (MD, H/D 14)",
        thesis_engine: ThesisEngine::Md,
        criteria: "On the M1 points with N ≥ 500: the standard deviation of t_init and its interdecile range q90 − q10 (bootstrap errors, combined over seeds) each rise with N (weighted slope beyond 2σ, change ≥ 10 %; too flat or reversed beyond 2σ disagrees).",
        plan: plan_4_6,
        judge: judge_4_6,
    },
    FigureSpec {
        id: "4.7",
        title: "⟨t_init⟩ against D/d",
        claim: "« On remarque que ⟨t_init⟩ décroît quand le rapport de taille D/d augmente. » (⟨t_init⟩ falls as D/d grows.)",
        source: "§4.2.3, l. 1614; Fig 4.7 caption l. 1617 (MD)",
        thesis_engine: ThesisEngine::Md,
        criteria: "Per N of the shared D/d sweep: ⟨t_init⟩ falls with D/d (weighted slope beyond 2σ, change ≥ 10 %; too flat or reversed beyond 2σ disagrees).",
        plan: plan_ratio_sweep,
        judge: judge_4_7,
    },
    FigureSpec {
        id: "4.8",
        title: "⟨t_init⟩ against (D/d)^−3",
        claim: "« il peut paraître plus adéquat de représenter l'évolution de ⟨t_init⟩ en fonction de (D/d)^−3 […] Elle montre clairement que le temps moyen de passage à la profondeur H_init croît avec (D/d)^−3 » ; « Des ajustements linéaires sont également représentés ». (⟨t_init⟩ grows with (D/d)^−3, with linear fits.)",
        source: "§4.2.3, l. 1619; Fig 4.8 caption l. 1622 (MD)",
        thesis_engine: ThesisEngine::Md,
        criteria: "Per N of the shared D/d sweep (≥ 4 points): ⟨t_init⟩ against (D/d)^−3 rises (slope beyond 2σ) and is linear: a quadratic term beyond 2σ carrying more than 10 % of the change disagrees.",
        plan: plan_ratio_sweep,
        judge: judge_4_8,
    },
    FigureSpec {
        id: "4.9",
        title: "⟨t_init⟩ against e_pg",
        claim: "« Nous constatons que le temps moyen ⟨t_init⟩ augmente lorsque la dissipation d'énergie lors d'une collision entre une particule et une sphère du milieu poreux diminue, autrement dit lorsque le coefficient de restitution augmente. » (⟨t_init⟩ rises with e_pg.)",
        source: "§4.2.3, l. 1630; Fig 4.9 caption l. 1633 (MD, several N, two D/d)",
        thesis_engine: ThesisEngine::Md,
        criteria: "Per (N, D/d) series of the shared e_pg sweep (D/d 16 in full only): ⟨t_init⟩ rises with e_pg (weighted slope beyond 2σ, change ≥ 10 %; too flat or reversed beyond 2σ disagrees).",
        plan: plan_4_9,
        judge: judge_4_9,
    },
    FigureSpec {
        id: "4.10",
        title: "⟨t_init⟩ against e_pp",
        claim: "« On constate que ⟨t_init⟩ est à peu près constant et ne dépend donc pas de la valeur du coefficient de restitution e_pp. » (⟨t_init⟩ is roughly constant in e_pp.)",
        source: "§4.2.3, l. 1637–1639; Fig 4.10 caption l. 1642 (MD)",
        thesis_engine: ThesisEngine::Md,
        criteria: "Per N of the shared e_pp sweep: flat within 10 % (plan.md): the fitted change over the range and every point's deviation from the weighted mean within 10 % (±2σ); beyond 10 % by 2σ disagrees.",
        plan: plan_4_10,
        judge: judge_4_10,
    },
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::Campaign;
    use crate::registry::evaluate;

    fn series(xs: &[f64], f: impl Fn(f64) -> f64, se: f64) -> Series {
        Series::new(
            "s",
            xs.iter()
                .map(|&x| Point::ok(x, Estimate::new(f(x), se)))
                .collect(),
        )
    }

    #[test]
    fn shape_sees_a_line_and_a_parabola() {
        let x: Vec<f64> = (0..50).map(|i| i as f64 * 0.01).collect();
        let line: Vec<f64> = x.iter().map(|t| 1.0 - 0.1 * t).collect();
        let s = shape(&x, &line).unwrap();
        assert!((s.slope.value + 0.1).abs() < 1e-9, "{s:?}");
        assert!(s.kappa.value.abs() < 1e-6);
        let para: Vec<f64> = x.iter().map(|t| 1.0 - 0.1 * t - 2.0 * t * t).collect();
        let s = shape(&x, &para).unwrap();
        assert!(s.kappa.value.abs() > MAX_CURV, "{s:?}");
        assert!(shape(&x[..5], &line[..5]).is_err());
    }

    #[test]
    fn differs_agrees_disagrees_and_abstains() {
        let v = |x, s| Ok(Estimate::new(x, s));
        assert_eq!(differs("r", v(1.5, 0.05), 0.1).verdict, Verdict::Agrees);
        assert_eq!(differs("r", v(0.6, 0.05), 0.1).verdict, Verdict::Agrees);
        assert_eq!(differs("r", v(1.02, 0.01), 0.1).verdict, Verdict::Disagrees);
        assert_eq!(
            differs("r", v(1.1, 0.2), 0.1).verdict,
            Verdict::Inconclusive
        );
        assert_eq!(
            differs("r", Err("x".into()), 0.1).verdict,
            Verdict::Inconclusive
        );
    }

    #[test]
    fn below_check_needs_a_real_gap() {
        let g = |x: f64| ("p".to_string(), Ok(Estimate::new(x, 0.01)));
        let yes = below_check("c", &[g(0.2), g(0.25)]);
        assert_eq!(
            yes.outcome.verdict,
            Verdict::Agrees,
            "{}",
            yes.outcome.measured
        );
        let no = below_check("c", &[g(-0.1), g(-0.05)]);
        assert_eq!(no.outcome.verdict, Verdict::Disagrees);
        let none = below_check("c", &[g(0.0), g(0.01)]);
        assert_eq!(
            none.outcome.verdict,
            Verdict::Disagrees,
            "equal is not lower"
        );
        let failed = below_check("c", &[g(0.2), ("q".into(), Err("run failed".into()))]);
        assert_eq!(failed.outcome.verdict, Verdict::Inconclusive);
        let r = rel_gap(&Ok(Estimate::new(2.0, 0.0)), &Ok(Estimate::new(1.5, 0.0))).unwrap();
        assert!((r.value - 0.25).abs() < 1e-12);
    }

    #[test]
    fn fig_4_2_and_4_3_checks() {
        let e = |x, s| Ok(Estimate::new(x, s));
        let good = checks_4_2(
            &e(0.01, 0.01),
            &e(1.5, 0.05),
            &e(0.1, 0.002),
            &e(0.102, 0.002),
        );
        assert!(
            good.iter().all(|c| c.outcome.verdict == Verdict::Agrees),
            "{good:?}"
        );
        let bad = checks_4_2(
            &e(0.4, 0.02),
            &e(1.0, 0.01),
            &e(0.05, 0.002),
            &e(0.1, 0.002),
        );
        assert!(
            bad.iter().all(|c| c.outcome.verdict == Verdict::Disagrees),
            "{bad:?}"
        );
        let good = checks_4_3(
            &e(0.6, 0.05),
            &e(1.6, 0.05),
            &e(0.1, 0.02),
            &e(1.0, 0.02),
            &e(0.1, 0.001),
            &e(0.1, 0.002),
        );
        assert!(
            good.iter().all(|c| c.outcome.verdict == Verdict::Agrees),
            "{good:?}"
        );
        let bad = checks_4_3(
            &e(0.0, 0.02),
            &e(1.0, 0.02),
            &e(2.0, 0.1),
            &e(0.5, 0.02),
            &e(0.1, 0.001),
            &e(0.2, 0.002),
        );
        assert!(
            bad.iter().all(|c| c.outcome.verdict == Verdict::Disagrees),
            "{bad:?}"
        );
    }

    #[test]
    fn fig_4_4_checks_see_the_tail() {
        // An exponential sample (tail to long times) against its mirror image.
        let v: Vec<f64> = (1..3000).map(|i| -((i as f64) / 3000.0).ln()).collect();
        let w: Vec<f64> = v.iter().map(|x| 10.0 - x).collect();
        let e = |v: &[f64]| {
            (
                bootstrap(v, 100, skewness).ok_or(String::new()),
                bootstrap(v, 100, mean_minus_median).ok_or(String::new()),
            )
        };
        let (s, g) = e(&v);
        assert!(
            checks_4_4(&s, &g)
                .iter()
                .all(|c| c.outcome.verdict == Verdict::Agrees)
        );
        let (s, g) = e(&w);
        assert!(
            checks_4_4(&s, &g)
                .iter()
                .all(|c| c.outcome.verdict == Verdict::Disagrees)
        );
    }

    #[test]
    fn t_init_trend_checks() {
        let ns = [160.0, 635.0, 1270.0, 2380.0, 4760.0, 8000.0];
        let up = series(&ns, |n| 0.2 + 0.5 * (n / 3000.0).tanh(), 0.005);
        let down = series(&ns, |n| 0.8 - 0.00005 * n, 0.005);
        let gaps = vec![("N = 1000".to_string(), Ok(Estimate::new(0.2, 0.02)))];
        let c = checks_4_5(&up, Some(&up), &gaps);
        let hard: Vec<_> = c
            .iter()
            .filter(|c| c.weight == crate::verdict::Weight::Hard)
            .collect();
        assert!(
            hard.iter().all(|c| c.outcome.verdict == Verdict::Agrees),
            "{c:?}"
        );
        let c = checks_4_5(&down, None, &[("x".into(), Ok(Estimate::new(-0.2, 0.02)))]);
        assert!(
            c.iter()
                .filter(|c| c.weight == crate::verdict::Weight::Hard)
                .all(|c| c.outcome.verdict == Verdict::Disagrees),
            "{c:?}"
        );
        assert!(
            checks_4_6(&up, &up)
                .iter()
                .all(|c| c.outcome.verdict == Verdict::Agrees)
        );
        assert!(
            checks_4_6(&down, &up)
                .iter()
                .any(|c| c.outcome.verdict == Verdict::Disagrees)
        );
        let rs = [6.5, 7.0, 10.0, 14.0, 20.0];
        let fall = series(&rs, |r| 0.3 + 50.0 * r.powi(-3), 0.002);
        assert!(
            checks_4_7(std::slice::from_ref(&fall))
                .iter()
                .all(|c| c.outcome.verdict == Verdict::Agrees)
        );
        assert!(
            checks_4_7(&[series(&rs, |r| r / 10.0, 0.002)])
                .iter()
                .all(|c| c.outcome.verdict == Verdict::Disagrees)
        );
        let mapped = fall.map_x(|x| x.powi(-3));
        assert!(
            checks_4_8(&[mapped])
                .iter()
                .all(|c| c.outcome.verdict == Verdict::Agrees)
        );
        let curved = series(&rs, |r| 0.3 + 1e4 * r.powi(-6), 0.0005).map_x(|x| x.powi(-3));
        assert!(
            checks_4_8(&[curved])
                .iter()
                .all(|c| c.outcome.verdict == Verdict::Disagrees)
        );
        let es = [0.5, 0.6, 0.7, 0.84, 0.95];
        assert!(
            checks_4_9(&[series(&es, |e| 0.3 + 0.4 * e, 0.005)])
                .iter()
                .all(|c| c.outcome.verdict == Verdict::Agrees)
        );
        assert!(
            checks_4_9(&[series(&es, |e| 0.7 - 0.4 * e, 0.005)])
                .iter()
                .all(|c| c.outcome.verdict == Verdict::Disagrees)
        );
        assert!(
            checks_4_10(&[series(&es, |_| 0.5, 0.002)])
                .iter()
                .all(|c| c.outcome.verdict == Verdict::Agrees)
        );
        assert!(
            checks_4_10(&[series(&es, |e| 0.2 + 0.6 * e, 0.002)])
                .iter()
                .all(|c| c.outcome.verdict == Verdict::Disagrees)
        );
    }

    #[test]
    fn weighted_mean_scales_with_scatter() {
        let m = weighted_mean(&[Ok(Estimate::new(1.0, 0.1)), Ok(Estimate::new(3.0, 0.1))]).unwrap();
        assert!((m.value - 2.0).abs() < 1e-12);
        assert!(m.std_error > 0.9, "{m:?}");
        assert!(weighted_mean(&[Err("x".into())]).is_err());
    }

    /// Both families in one evaluation: they share the MD sweeps, which then run once.
    #[test]
    fn every_entry_and_spreading_figure_runs_in_smoke() {
        let mode = Mode::of(Size::Smoke);
        let figs: Vec<&FigureSpec> = FIGURES
            .iter()
            .chain(super::super::spreading::FIGURES)
            .collect();
        let mut results = Results::default();
        let out = evaluate(&figs, &mode, &Campaign::in_memory(2), &mut results).expect("in memory");
        assert_eq!(out.len(), figs.len());
        for r in &out {
            assert!(r.not_attempted.is_none(), "{}: {:?}", r.id, r.not_attempted);
            assert_ne!(r.verdict, Verdict::NotAttempted, "{}", r.id);
            assert!(r.runs > 0, "{} planned no runs", r.id);
            assert!(!r.judgement.checks.is_empty(), "{} has no checks", r.id);
            assert!(r.failed_runs < r.runs, "{}: every run failed", r.id);
        }
        // The tall runs carry the snapshots the pdf figures read; the isolated runs ran.
        let r = results.get(&tall_runs(&mode, 4000)[0]).expect("tall run");
        assert!(!r.probes.snapshots.is_empty());
        assert!(isolated_runs(&mode).iter().all(|s| results.get(s).is_ok()));
        // Where the runs allow it, a measurement is made: 4.4's skewness is a number.
        let f44 = out.iter().find(|r| r.id == "4.4").expect("4.4");
        assert!(
            f44.judgement.checks[0]
                .outcome
                .measured
                .contains("g₁(t_init) = "),
            "{:?}",
            f44.judgement.checks[0]
        );
    }
}
