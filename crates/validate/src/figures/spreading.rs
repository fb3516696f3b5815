//! Chapter 4: the cloud's spreading — altitude and lateral pdfs (Figs 4.24–4.26), ⟨ΔR²⟩ and ⟨Δz²⟩ (4.27, 4.28), D_⊥, D_∥ and D*_∥ (4.29–4.36), JSTAT Figs 11, 12.
//!
//! The pdf figures use the position snapshots of the tall event-driven runs of
//! `entry::tall` (in quick mode one run set serves 4.2, 4.3 and 4.24–4.26). The MD
//! figures take every run from the shared sweeps (M1, M3, M4, M5); only Fig 4.30's D/d 16
//! sweep (M2, full mode) is this family's own. JSTAT Figs 11 and 12 read the moment samples of
//! the J10 runs (same scenes as the transit family's J10, so the runs are shared).

use tamis_analysis::Estimate;
use tamis_analysis::window::{WindowOptions, find_linear_window};

use super::entry::{
    DRAWS, ED_ENGINE, MD_ENGINE, MIN_CHANGE, SNAP_TIMES, below_check, dedup, first_exit, histogram,
    linear_check, m1, m2, m4, m5, md_deviations, plan_of, plan_ratio_sweep, plot, pp, rel_gap,
    samples_in, series_names, series_of, shape_on_w, single, t0, table, tall, tall_deviations,
    tall_runs, weighted_mean, window_w,
};
use crate::campaign::{Results, RunRecord};
use crate::criteria::{
    Direction, Point, Series, bootstrap, flat, flat_criterion, fmt, fmt_est, in_band, saturates,
    saturates_criterion, skewness, trend, trend_criterion,
};
use crate::probe::Snapshot;
use crate::registry::{FigureSpec, Judgement, Mode, Plan, PlanPoint, Size, Table, ThesisEngine};
use crate::scenes::{BED_D, JSTAT_DISPERSION, Percolation};
use crate::sweeps;
use crate::verdict::{Check, Outcome, Verdict};

/// cm²/s per m²/s.
const CM2: f64 = 1e4;

/// Skewness threshold of "an upward tail" in the altitude pdf (Fig 4.24): |g₁| ≤ 0.3 is a
/// symmetric cloud, g₁ > 0.3 a tail. A judgement: at N 4000 a Gaussian sample has
/// |g₁| ≈ √(6/N) ≈ 0.04, and 0.3 is a tail visible on a histogram.
const TAIL: f64 = 0.3;

/// Excess-kurtosis band of "Gaussian" (|g₂| ≤ 0.6): half the distance to a uniform pdf
/// (g₂ = −1.2), a judgement.
const KURT: f64 = 0.6;

/// Significance of a dip between two modes, in Poisson σ (3, not 2: the test looks at every
/// one of ~18 valleys of the histogram).
const DIP_Z: f64 = 3.0;

/// Fewest particles in a snapshot for the pdf tests to have power.
const MIN_PDF_N: usize = 500;

// ---------------------------------------------------------------------------------------------
// Snapshot statistics.

/// Excess kurtosis g₂ = m₄/m₂² − 3.
pub(crate) fn excess_kurtosis(v: &[f64]) -> f64 {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let m2 = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n;
    let m4 = v.iter().map(|x| (x - m).powi(4)).sum::<f64>() / n;
    m4 / (m2 * m2) - 3.0
}

/// Population variance.
fn variance(v: &[f64]) -> f64 {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n
}

/// `v` standardised to zero mean and unit variance.
fn standardise(v: &[f64]) -> Vec<f64> {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let s = variance(v).sqrt().max(f64::MIN_POSITIVE);
    v.iter().map(|x| (x - m) / s).collect()
}

/// The deepest valley of a histogram of standardised values (20 bins of 0.3σ over ±3σ), in
/// Poisson σ: for each bin, the smaller of the excesses of the highest bins on its left and
/// its right over it, each divided by √(sum of the two counts). 0 for a unimodal histogram.
pub(crate) fn dip_sigma(z: &[f64]) -> f64 {
    const BINS: usize = 20;
    let mut c = [0.0f64; BINS];
    for &x in z {
        let k = ((x + 3.0) / 0.3).floor();
        if (0.0..BINS as f64).contains(&k) {
            c[k as usize] += 1.0;
        }
    }
    let mut best = 0.0f64;
    for j in 1..BINS - 1 {
        let left = c[..j].iter().copied().fold(0.0, f64::max);
        let right = c[j + 1..].iter().copied().fold(0.0, f64::max);
        if left > c[j] && right > c[j] {
            let s =
                ((left - c[j]) / (left + c[j]).sqrt()).min((right - c[j]) / (right + c[j]).sqrt());
            best = best.max(s);
        }
    }
    best
}

/// Unimodality from [`dip_sigma`] of `n` pooled standardised values: disagrees if the deepest
/// valley exceeds [`DIP_Z`]σ; agrees otherwise, given at least [`MIN_PDF_N`] values.
pub(crate) fn unimodal(dip: Result<(f64, usize), String>) -> Outcome {
    match dip {
        Err(e) => Outcome::inconclusive(e),
        Ok((_, n)) if n < MIN_PDF_N => Outcome::inconclusive(format!(
            "{n} values: the dip test needs at least {MIN_PDF_N}"
        )),
        Ok((d, n)) => Outcome::new(
            if d > DIP_Z {
                Verdict::Disagrees
            } else {
                Verdict::Agrees
            },
            format!("deepest valley {d:.2}σ over {n} values (bimodal beyond {DIP_Z}σ)"),
        ),
    }
}

/// The snapshot of `r` at `t` s from release (the first at or after it, within half an
/// interval of the tall runs' clock).
fn snap_at(r: &RunRecord, t: f64) -> Option<&Snapshot> {
    let t0 = t0(r);
    r.probes
        .snapshots
        .iter()
        .find(|s| s.time - t0 >= t - 1e-9 && s.time - t0 <= t + 0.1)
}

/// Component `axis` of a snapshot's positions.
fn coord(s: &Snapshot, axis: usize) -> Vec<f64> {
    s.pos.iter().map(|p| p[axis]).collect()
}

/// Marker of a statistic not judged because the cloud has begun to leave the bed.
const AFTER_EXIT: &str = "after the first exit";

/// g₁ of the altitudes at `t` (particle bootstrap), or why not.
fn skew_at(r: &RunRecord, t: f64) -> Result<Estimate, String> {
    if let Some(fe) = first_exit(r)
        && fe <= t
    {
        return Err(format!("{AFTER_EXIT} (at {} s)", fmt(fe)));
    }
    let s = snap_at(r, t).ok_or_else(|| {
        format!(
            "no snapshot at {} s (the run ended at {} s)",
            fmt(t),
            fmt(r.simulated_s)
        )
    })?;
    let z = coord(s, 2);
    if z.len() < 10 {
        return Err(format!("{} particles in the snapshot", z.len()));
    }
    bootstrap(&z, DRAWS, skewness).ok_or_else(|| "skewness not finite".into())
}

/// The time the upward tail disappears: the first snapshot after the skewness maximum from
/// which g₁ ≤ [`TAIL`] at every later snapshot before the first exit; error: the snapshot
/// resolution (interval/√12).
fn crossing_time(r: &RunRecord) -> Result<Estimate, String> {
    let t0 = t0(r);
    let fe = first_exit(r).unwrap_or(f64::INFINITY);
    let g: Vec<(f64, f64)> = r
        .probes
        .snapshots
        .iter()
        .map(|s| (s.time - t0, s))
        .filter(|(t, s)| *t < fe && s.pos.len() >= 10)
        .map(|(t, s)| (t, skewness(&coord(s, 2))))
        .collect();
    if g.len() < 3 {
        return Err(format!("{} snapshots before the first exit", g.len()));
    }
    let imax = g
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.1.total_cmp(&b.1.1))
        .map_or(0, |x| x.0);
    if g[imax].1 <= TAIL {
        return Err(format!(
            "no upward tail: g₁ never exceeds {TAIL} (largest {:.2} at {} s)",
            g[imax].1,
            fmt(g[imax].0)
        ));
    }
    let last_high = g.iter().rposition(|x| x.1 > TAIL).unwrap_or(imax);
    match g.get(last_high + 1) {
        Some(&(t, _)) => Ok(Estimate::new(t, super::entry::SNAP_INTERVAL / 12f64.sqrt())),
        None => Err(format!(
            "the tail is still there at the last snapshot before the first exit ({} s)",
            fmt(g[g.len() - 1].0)
        )),
    }
}

/// The interval snapshot nearest the middle of W (inside W).
fn mid_w_snapshot(r: &RunRecord) -> Result<&Snapshot, String> {
    let (lo, hi) = window_w(r)?;
    let t0 = t0(r);
    let mid = 0.5 * (lo + hi);
    r.probes
        .snapshots
        .iter()
        .filter(|s| (lo..=hi).contains(&(s.time - t0)))
        .min_by(|a, b| {
            ((a.time - t0) - mid)
                .abs()
                .total_cmp(&((b.time - t0) - mid).abs())
        })
        .ok_or_else(|| format!("no snapshot inside W = [{}, {}] s", fmt(lo), fmt(hi)))
}

/// A statistic of one coordinate at the middle of W, bootstrapped over particles.
fn mid_w_stat(r: &RunRecord, axis: usize, stat: fn(&[f64]) -> f64) -> Result<Estimate, String> {
    let v = coord(mid_w_snapshot(r)?, axis);
    if v.len() < 10 {
        return Err(format!("{} particles at the middle of W", v.len()));
    }
    bootstrap(&v, DRAWS, stat).ok_or_else(|| "statistic not finite".into())
}

/// Var x / Var y at the middle of W (paired bootstrap over particles).
fn var_ratio(r: &RunRecord) -> Result<Estimate, String> {
    let s = mid_w_snapshot(r)?;
    let (x, y) = (coord(s, 0), coord(s, 1));
    if x.len() < 10 {
        return Err(format!("{} particles at the middle of W", x.len()));
    }
    let idx: Vec<f64> = (0..x.len()).map(|i| i as f64).collect();
    bootstrap(&idx, DRAWS, |ix| {
        let a: Vec<f64> = ix.iter().map(|&i| x[i as usize]).collect();
        let b: Vec<f64> = ix.iter().map(|&i| y[i as usize]).collect();
        variance(&a) / variance(&b)
    })
    .ok_or_else(|| "variance ratio not finite".into())
}

/// Standardised values of `axis` at the middle of W, pooled over the point's runs.
fn pooled_mid_w(p: &PlanPoint, results: &Results, axis: usize) -> Result<(f64, usize), String> {
    let mut all = Vec::new();
    for (k, s) in p.runs.iter().enumerate() {
        let r = results.get(s).map_err(|e| format!("seed {k}: {e}"))?;
        let snap = mid_w_snapshot(r).map_err(|e| format!("seed {k}: {e}"))?;
        all.extend(standardise(&coord(snap, axis)));
    }
    Ok((dip_sigma(&all), all.len()))
}

// ---------------------------------------------------------------------------------------------
// Fig 4.24.

fn plan_4_24(mode: &Mode) -> Plan {
    let p = tall(mode, 4000);
    let mut dev = tall_deviations(mode, 4000);
    dev.push("engine and H/D unstated for Fig 4.24: ED on the tall bed of Figs 4.25–4.26 (its times up to 9.8 s imply a tall bed)".into());
    plan_of(
        vec![pp("z pdf", p.n as f64, tall_runs(mode, 4000))],
        dev,
        ED_ENGINE,
    )
}

/// The checks of Fig 4.24 from g₁(z) at the thesis's times (a series in t) and the crossing
/// time; times after the first exit go to the notes, not to a check.
pub(crate) fn checks_4_24(
    g1: &Series,
    crossing: &Result<Estimate, String>,
) -> (Vec<Check>, Vec<String>) {
    let mut checks = Vec::new();
    let mut notes = Vec::new();
    let at = |t: f64| g1.points.iter().find(|p| (p.x - t).abs() < 1e-9);
    let early = at(1.8).map_or(Err("no point at 1.8 s".to_string()), |p| p.y.clone());
    checks.push(Check::hard(
        "at t = 1.8 s the altitude pdf has an upward tail",
        format!("skewness g₁(z) > {TAIL} beyond 2σ (particle bootstrap, combined over seeds)"),
        in_band("g₁(z) at 1.8 s", early, TAIL, f64::INFINITY),
    ));
    for p in g1.points.iter().filter(|p| p.x >= 5.8 - 1e-9) {
        match &p.y {
            Err(e) if e.contains(AFTER_EXIT) => notes.push(format!(
                "t = {} s is not judged: {e} (the pdf of the particles left in the bed is biased)",
                fmt(p.x)
            )),
            y => checks.push(Check::hard(
                format!("at t = {} s the tail is gone", fmt(p.x)),
                format!(
                    "|g₁(z)| ≤ {TAIL} (±2σ) at the thesis's times ≥ 5.8 s before the first exit"
                ),
                in_band(&format!("g₁(z) at {} s", fmt(p.x)), y.clone(), -TAIL, TAIL),
            )),
        }
    }
    checks.push(Check::hard(
        "the tail disappears around 3.8 s (thesis: gone for t > 3.8 s, snapshots 2 s apart)",
        format!("the time g₁(z) falls for good below {TAIL} (before the first exit) lies in [1.8, 5.8] s, ±2σ"),
        in_band("crossing time (s)", crossing.clone(), 1.8, 5.8),
    ));
    (checks, notes)
}

fn judge_4_24(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let Some(p) = plan.series("z pdf").next() else {
        return Judgement::default();
    };
    let g1 = Series::new(
        "g₁(z)",
        SNAP_TIMES
            .iter()
            .map(|&t| {
                let mut q = crate::observables::point(p, results, |r: &RunRecord| skew_at(r, t));
                q.x = t;
                q
            })
            .collect(),
    );
    let crossing = crate::observables::point(p, results, crossing_time).y;
    let (checks, mut notes) = checks_4_24(&g1, &crossing);
    if let Ok(c) = &crossing {
        notes.push(format!(
            "the upward tail is gone from t = {} s (thesis: after 3.8 s)",
            fmt_est(*c)
        ));
    }
    let mut plots = vec![super::entry::plot(
        "fig4_24_skew",
        "Skewness of the altitude pdf at the thesis's times",
        "t (s)",
        "g₁(z)",
        std::slice::from_ref(&g1),
        1.0,
    )];
    if let Some(r) = p.runs.first().and_then(|s| results.get(s).ok()) {
        let pdfs: Vec<Series> = SNAP_TIMES
            .iter()
            .filter_map(|&t| {
                let s = snap_at(r, t)?;
                let z: Vec<f64> = coord(s, 2).iter().map(|z| z / BED_D).collect();
                Some(histogram(&format!("t = {t} s"), &z, 30))
            })
            .collect();
        plots.push(plot(
            "fig4_24",
            "Altitude pdf (first seed)",
            "z/D",
            "pdf",
            &pdfs,
            1.0,
        ));
    }
    Judgement {
        checks,
        tables: vec![table(std::slice::from_ref(&g1), "t (s)", "g₁(z)", 1.0)],
        plots,
        notes,
    }
}

// ---------------------------------------------------------------------------------------------
// Figs 4.25 and 4.26.

fn plan_pdf_w(mode: &Mode) -> Plan {
    let p = tall(mode, 8000);
    let mut dev = tall_deviations(mode, 8000);
    dev.push("the pdfs are taken at the interval snapshot nearest the middle of W (the thesis does not state the time of Figs 4.25–4.26)".into());
    plan_of(
        vec![pp("cloud", p.n as f64, tall_runs(mode, 8000))],
        dev,
        ED_ENGINE,
    )
}

fn gauss_checks(
    axis: &str,
    g1: &Result<Estimate, String>,
    g2: &Result<Estimate, String>,
) -> Vec<Check> {
    vec![
        Check::hard(
            format!("the pdf of {axis} is Gaussian: symmetric"),
            format!("|g₁| ≤ {TAIL} (±2σ, particle bootstrap combined over seeds)"),
            in_band(&format!("g₁({axis})"), g1.clone(), -TAIL, TAIL),
        ),
        Check::hard(
            format!("the pdf of {axis} is Gaussian: normal tails"),
            format!("|excess kurtosis g₂| ≤ {KURT} (±2σ)"),
            in_band(&format!("g₂({axis})"), g2.clone(), -KURT, KURT),
        ),
    ]
}

/// The checks of Fig 4.25.
pub(crate) fn checks_4_25(
    g1: &Result<Estimate, String>,
    g2: &Result<Estimate, String>,
    dip: Result<(f64, usize), String>,
) -> Vec<Check> {
    let mut c = vec![Check::hard(
        "the pdf of z on W is unimodal",
        format!(
            "no valley deeper than {DIP_Z}σ (Poisson) in a 0.3σ-bin histogram of z standardised per run, seeds pooled (≥ {MIN_PDF_N} values)"
        ),
        unimodal(dip),
    )];
    c.extend(gauss_checks("z", g1, g2));
    c
}

fn judge_4_25(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let g1 = single(plan, results, "cloud", &|r| mid_w_stat(r, 2, skewness)).y;
    let g2 = single(plan, results, "cloud", &|r| {
        mid_w_stat(r, 2, excess_kurtosis)
    })
    .y;
    let dip = plan
        .series("cloud")
        .next()
        .ok_or_else(|| "no plan point".to_string())
        .and_then(|p| pooled_mid_w(p, results, 2));
    let mut t = Table::new(&["quantity", "value"]);
    t.row(super::entry::est_row("g₁(z)", &g1, 1.0));
    t.row(super::entry::est_row("g₂(z)", &g2, 1.0));
    Judgement {
        checks: checks_4_25(&g1, &g2, dip),
        tables: vec![t],
        plots: mid_w_plots(plan, results, &[(2, "z")], "fig4_25"),
        notes: Vec::new(),
    }
}

fn mid_w_plots(
    plan: &Plan,
    results: &Results,
    axes: &[(usize, &str)],
    name: &str,
) -> Vec<crate::registry::Plot> {
    let Some(r) = plan
        .series("cloud")
        .next()
        .and_then(|p| p.runs.first())
        .and_then(|s| results.get(s).ok())
    else {
        return Vec::new();
    };
    let Ok(s) = mid_w_snapshot(r) else {
        return Vec::new();
    };
    let series: Vec<Series> = axes
        .iter()
        .map(|&(a, l)| {
            let v: Vec<f64> = coord(s, a).iter().map(|x| x / BED_D).collect();
            histogram(l, &v, 30)
        })
        .collect();
    vec![plot(
        name,
        &format!(
            "pdf at t = {} s, the middle of W (first seed)",
            fmt(s.time - t0(r))
        ),
        "position / D",
        "pdf",
        &series,
        1.0,
    )]
}

/// The checks of Fig 4.26.
pub(crate) fn checks_4_26(
    gx: (&Result<Estimate, String>, &Result<Estimate, String>),
    gy: (&Result<Estimate, String>, &Result<Estimate, String>),
    ratio: &Result<Estimate, String>,
) -> Vec<Check> {
    let mut c = gauss_checks("x", gx.0, gx.1);
    c.extend(gauss_checks("y", gy.0, gy.1));
    c.push(Check::hard(
        "the lateral spreading is isotropic",
        "Var x / Var y ∈ [0.9, 1.1] (plan.md), ±2σ (paired particle bootstrap, combined over seeds)",
        in_band("Var x / Var y", ratio.clone(), 0.9, 1.1),
    ));
    c
}

fn judge_4_26(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let st = |a: usize, f: fn(&[f64]) -> f64| {
        single(plan, results, "cloud", &move |r| mid_w_stat(r, a, f)).y
    };
    let (x1, x2, y1, y2) = (
        st(0, skewness),
        st(0, excess_kurtosis),
        st(1, skewness),
        st(1, excess_kurtosis),
    );
    let ratio = single(plan, results, "cloud", &var_ratio).y;
    let mut t = Table::new(&["quantity", "value"]);
    for (w, e) in [
        ("g₁(x)", &x1),
        ("g₂(x)", &x2),
        ("g₁(y)", &y1),
        ("g₂(y)", &y2),
        ("Var x / Var y", &ratio),
    ] {
        t.row(super::entry::est_row(w, e, 1.0));
    }
    Judgement {
        checks: checks_4_26((&x1, &x2), (&y1, &y2), &ratio),
        tables: vec![t],
        plots: mid_w_plots(plan, results, &[(0, "x"), (1, "y")], "fig4_26"),
        notes: Vec::new(),
    }
}

// ---------------------------------------------------------------------------------------------
// Figs 4.27 and 4.28.

/// M1 points with N_p ≥ 20 (all of them in smoke).
fn m1_dense(mode: &Mode) -> Vec<(f64, Percolation)> {
    let lo = mode.pick(0.0, 19.5, 19.5);
    m1(mode).into_iter().filter(|(np, _)| *np >= lo).collect()
}

fn plan_variance(mode: &Mode) -> Plan {
    let pts = m1_dense(mode);
    let ps: Vec<Percolation> = pts.iter().map(|x| x.1).collect();
    let mut dev = md_deviations(&ps, Some(8000));
    dev.push("judged at the largest N_p of the M1 sweep whose window W holds ≥ 8 samples in every seed (thesis: N 8000, N_p 252)".into());
    plan_of(
        pts.iter()
            .map(|(np, p)| pp("M1", *np, sweeps::at_seeds(*p, mode)))
            .collect(),
        dev,
        MD_ENGINE,
    )
}

/// The slope of a moment over W, from `window.rs` with the start fixed at W's (its error
/// includes the head/body disagreement of the correlated samples).
fn slope_on_w(r: &RunRecord, y: fn(&tamis_core::MomentSample) -> f64) -> Result<Estimate, String> {
    let (lo, hi) = window_w(r)?;
    let s = samples_in(r, 0.0, f64::INFINITY);
    let t: Vec<f64> = s.iter().map(|x| x.0).collect();
    let v: Vec<f64> = s.iter().map(|x| y(x.1)).collect();
    let end = t.iter().position(|&x| x >= hi).unwrap_or(t.len());
    let opts = WindowOptions {
        start: Some(lo),
        ..WindowOptions::default()
    };
    find_linear_window("moment on W", &t, &v, end, &opts)
        .map(|w| w.slope)
        .map_err(|e| e.to_string())
}

fn var_r(m: &tamis_core::MomentSample) -> f64 {
    m.var_r
}

fn var_z(m: &tamis_core::MomentSample) -> f64 {
    m.var_z
}

/// Picks the largest-x point whose runs all have a window W of ≥ 8 samples; the notes say
/// which larger points were passed over and why.
fn pick_usable<'a>(plan: &'a Plan, results: &Results) -> (Option<&'a PlanPoint>, Vec<String>) {
    let mut pts: Vec<&PlanPoint> = plan.points.iter().collect();
    pts.sort_by(|a, b| b.x.total_cmp(&a.x));
    let mut notes = Vec::new();
    for p in pts {
        let why = p.runs.iter().enumerate().find_map(|(k, s)| {
            let r = match results.get(s) {
                Ok(r) => r,
                Err(e) => return Some(format!("seed {k}: {e}")),
            };
            match window_w(r) {
                Ok((lo, hi)) if samples_in(r, lo, hi).len() >= super::entry::MIN_W_SAMPLES => None,
                Ok((lo, hi)) => Some(format!(
                    "seed {k}: W = [{}, {}] s holds too few samples",
                    fmt(lo),
                    fmt(hi)
                )),
                Err(e) => Some(format!("seed {k}: {e}")),
            }
        });
        match why {
            None => return (Some(p), notes),
            Some(w) => notes.push(format!("N_p = {} passed over: {w}", fmt(p.x))),
        }
    }
    (None, notes)
}

/// The checks of Figs 4.27/4.28 on the chosen point.
pub(crate) fn checks_variance(
    what: &str,
    kappa: &Result<Estimate, String>,
    slope: &Result<Estimate, String>,
) -> Vec<Check> {
    vec![
        linear_check(
            &format!("{what} grows linearly in t on W (diffusive)"),
            kappa,
        ),
        Check::hard(
            format!("{what} grows"),
            "slope on W > 0 beyond 2σ (window.rs slope error); significantly negative: disagrees",
            in_band("slope (m²/s)", slope.clone(), 0.0, f64::INFINITY),
        ),
    ]
}

fn judge_variance(
    plan: &Plan,
    results: &Results,
    what: &str,
    y: fn(&tamis_core::MomentSample) -> f64,
    factor: f64,
    name: &str,
) -> Judgement {
    let (p, mut notes) = pick_usable(plan, results);
    let Some(p) = p else {
        let none = Err("no M1 point has a usable window W".to_string());
        return Judgement {
            checks: checks_variance(what, &none, &none),
            notes,
            ..Judgement::default()
        };
    };
    notes.push(format!(
        "judged at N_p = {} (N = {})",
        fmt(p.x),
        p.runs
            .first()
            .map_or(0, |s| s.scene.blobs.first().map_or(0, |b| b.count))
    ));
    let kappa = crate::observables::point(p, results, |r: &RunRecord| {
        shape_on_w(r, &|t, _| t, &|m| y(m)).map(|s| s.kappa)
    })
    .y;
    let slope = crate::observables::point(p, results, |r: &RunRecord| slope_on_w(r, y)).y;
    if let Ok(s) = &slope {
        notes.push(format!(
            "slope on W / {factor} = {} cm²/s (the coefficient of (4.5)/(4.6))",
            fmt_est(s.scale(CM2 / factor))
        ));
    }
    let mut plots = Vec::new();
    if let Some(r) = p.runs.first().and_then(|s| results.get(s).ok()) {
        let step = (r.obs.samples.len() / 200).max(1);
        let t0 = t0(r);
        let pts = r
            .obs
            .samples
            .iter()
            .step_by(step)
            .map(|m| Point::ok(m.time - t0, Estimate::new(y(m) * CM2, 0.0)))
            .collect();
        let mut title = format!("{what} (first seed, N_p = {})", fmt(p.x));
        if let Ok((lo, hi)) = window_w(r) {
            title.push_str(&format!("; W = [{}, {}] s", fmt(lo), fmt(hi)));
        }
        plots.push(plot(
            name,
            &title,
            "t (s)",
            "cm²",
            &[Series::new(what, pts)],
            1.0,
        ));
    }
    let mut t = Table::new(&["quantity", "value"]);
    t.row(super::entry::est_row("κ on W", &kappa, 1.0));
    t.row(super::entry::est_row("slope on W (cm²/s)", &slope, CM2));
    Judgement {
        checks: checks_variance(what, &kappa, &slope),
        tables: vec![t],
        plots,
        notes,
    }
}

fn judge_4_27(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    judge_variance(plan, results, "⟨ΔR²⟩", var_r, 4.0, "fig4_27")
}

fn judge_4_28(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    judge_variance(plan, results, "⟨Δz²⟩", var_z, 2.0, "fig4_28")
}

// ---------------------------------------------------------------------------------------------
// Figs 4.29–4.36: the dispersion coefficients.

fn d_perp(r: &RunRecord) -> Result<Estimate, String> {
    crate::observables::d_perp(r)
}

fn d_par(r: &RunRecord) -> Result<Estimate, String> {
    crate::observables::d_par(r)
}

fn d_fit(r: &RunRecord) -> Result<Estimate, String> {
    crate::observables::fit_d_par(r)
}

/// The three coefficients' series of a plan's series `name` (m²/s).
fn coefficients(plan: &Plan, results: &Results, name: &str) -> [Series; 3] {
    let mut s = [
        series_of(plan, results, name, &d_perp),
        series_of(plan, results, name, &d_par),
        series_of(plan, results, name, &d_fit),
    ];
    for (x, l) in s.iter_mut().zip(["D_⊥", "D_∥", "D*_∥"]) {
        x.label = format!("{l} ({name})");
    }
    s
}

/// Weighted mean of the ratios a/b of two series at their shared abscissas x ≥ `lo`.
fn ratio_mean(a: &Series, b: &Series, lo: f64) -> Result<Estimate, String> {
    let v: Vec<Result<Estimate, String>> = a
        .points
        .iter()
        .filter(|p| p.x >= lo)
        .filter_map(|p| b.points.iter().find(|q| q.x == p.x).map(|q| (p, q)))
        .map(|(p, q)| match (&p.y, &q.y) {
            (Ok(a), Ok(b)) => Ok(a.ratio(b)),
            (Err(e), _) | (_, Err(e)) => Err(format!("x = {}: {e}", fmt(p.x))),
        })
        .collect();
    weighted_mean(&v)
}

/// Weighted mean of the points with x ≥ `lo`.
fn mean_above(s: &Series, lo: f64) -> Result<Estimate, String> {
    let v: Vec<Result<Estimate, String>> = s
        .points
        .iter()
        .filter(|p| p.x >= lo)
        .map(|p| p.y.clone())
        .collect();
    weighted_mean(&v).map_err(|e| format!("{}: {e}", s.label))
}

fn coef_judgement(
    checks: Vec<Check>,
    all: &[Series],
    x: &str,
    name: &str,
    title: &str,
) -> Judgement {
    Judgement {
        checks,
        tables: vec![table(all, x, "D (cm²/s)", CM2)],
        plots: vec![plot(name, title, x, "D (cm²/s)", all, CM2)],
        notes: Vec::new(),
    }
}

// Fig 4.29.

fn plan_4_29(mode: &Mode) -> Plan {
    let pts = m1_dense(mode);
    let ps: Vec<Percolation> = pts.iter().map(|x| x.1).collect();
    plan_of(
        pts.iter()
            .map(|(np, p)| pp("D/d = 10", *np, sweeps::at_seeds(*p, mode)))
            .collect(),
        md_deviations(&ps, None),
        MD_ENGINE,
    )
}

/// Tolerance of "très peu dépendant" (plan.md: flat within 30 %).
const FLAT_D: f64 = 0.30;

/// The checks of Fig 4.29.
pub(crate) fn checks_4_29(perp: &Series, par: &Series, fit: &Series) -> Vec<Check> {
    vec![
        Check::hard(
            "D_⊥ depends very little on N_p",
            flat_criterion(FLAT_D),
            flat(perp, FLAT_D),
        ),
        Check::hard(
            "D_∥ rises with N_p",
            trend_criterion(Direction::Increasing, 0.25) + " (plan.md: D_∥(252)/D_∥(20) ≥ 1.3)",
            trend(par, Direction::Increasing, 0.25),
        ),
        Check::soft(
            "D*_∥ from the (1.28) fit is shown beside D_∥ (no claim stated)",
            "weighted mean of D*_∥/D_∥ ∈ [0.5, 2] (plan.md), ±2σ",
            in_band(
                "D*_∥/D_∥",
                ratio_mean(fit, par, f64::NEG_INFINITY),
                0.5,
                2.0,
            ),
        ),
    ]
}

fn judge_4_29(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let [a, b, c] = coefficients(plan, results, "D/d = 10");
    let checks = checks_4_29(&a, &b, &c);
    coef_judgement(
        checks,
        &[a, b, c],
        "N_p",
        "fig4_29",
        "Dispersion coefficients against N_p, D/d 10",
    )
}

// Fig 4.30.

/// D_⊥ plateau band above D/d ≈ 12, cm²/s (thesis ≈ 4; plan.md [2, 8], which also covers a
/// 16–20 mm bed since D_⊥ scales as D^{3/2}).
const PLATEAU: (f64, f64) = (2.0e-4, 8.0e-4);

fn plan_4_30(mode: &Mode) -> Plan {
    if mode.size == Size::Quick {
        return Plan::not_attempted(
            "needs MD at D/d 16 for N 500–8000 (N_p 3.8–62): with dt ∝ d^{3/2} these runs cost ≈ 2× the D/d 10 ones per particle, ≈ 70 core-min per seed in quick (≈ 19 500 particles × ≈ 6e6 steps × ≈ 35 ns), beyond this family's 15 core-min quick budget; runs in --full",
        );
    }
    let m2 = m2(mode);
    let mut points: Vec<PlanPoint> = m2
        .iter()
        .map(|p| pp("D/d = 16", p.n_p(), sweeps::at_seeds(*p, mode)))
        .collect();
    let hi = m2.iter().map(|p| p.n_p()).fold(0.0, f64::max) * 1.05;
    let m1: Vec<(f64, Percolation)> = m1(mode).into_iter().filter(|(np, _)| *np <= hi).collect();
    points.extend(
        m1.iter()
            .map(|(np, p)| pp("D/d = 10", *np, sweeps::at_seeds(*p, mode))),
    );
    let mut ps = m2;
    ps.extend(m1.iter().map(|x| x.1));
    plan_of(points, md_deviations(&ps, None), MD_ENGINE)
}

/// Relative slope of a series (slope / weighted mean), with its error.
fn rel_slope(s: &Series) -> Result<Estimate, String> {
    let pts = s.usable(3)?;
    let (Some(l), Some(m)) = (
        crate::criteria::poly_fit(&pts, 1),
        crate::criteria::poly_fit(&pts, 0),
    ) else {
        return Err(format!("{}: singular fit", s.label));
    };
    let k = m.coef[0].abs().max(f64::MIN_POSITIVE);
    Ok(Estimate::new(l.coef[1] / k, l.se(1) / k))
}

/// The checks of Fig 4.30: D_⊥ at D/d 16 rises, more steeply than at D/d 10 over the same
/// N_p range, and sits in the plateau band.
pub(crate) fn checks_4_30(perp16: &Series, perp10: &Series) -> Vec<Check> {
    let steeper = match (rel_slope(perp16), rel_slope(perp10)) {
        (Ok(a), Ok(b)) => Ok(Estimate::new(
            a.value - b.value,
            (a.std_error.powi(2) + b.std_error.powi(2)).sqrt(),
        )),
        (Err(e), _) | (_, Err(e)) => Err(e),
    };
    vec![
        Check::hard(
            "D_⊥ rises clearly with N_p at D/d 16",
            trend_criterion(Direction::Increasing, 0.2) + " (plan.md ratio ≥ 1.2)",
            trend(perp16, Direction::Increasing, 0.2),
        ),
        Check::hard(
            "unlike D/d 10 (Fig 4.29): the rise is steeper at D/d 16",
            "relative slope (slope/mean) at D/d 16 minus that at D/d 10 over the same N_p range > 0 beyond 2σ; significantly negative: disagrees",
            in_band("Δ relative slope (1/N_p)", steeper, 0.0, f64::INFINITY),
        ),
        Check::hard(
            "D_⊥ at D/d 16 (above 12) is of the order of 4 cm²/s (issue 14 item 3)",
            "weighted mean of D_⊥ over the D/d 16 points ∈ [2, 8] cm²/s, ±2σ",
            in_band(
                "mean D_⊥ at D/d 16 (m²/s)",
                mean_above(perp16, f64::NEG_INFINITY),
                PLATEAU.0,
                PLATEAU.1,
            ),
        ),
    ]
}

fn judge_4_30(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let [a, b, c] = coefficients(plan, results, "D/d = 16");
    let ten = series_of(plan, results, "D/d = 10", &d_perp);
    let ten = Series::new("D_⊥ (D/d = 10)", ten.points);
    let checks = checks_4_30(&a, &ten);
    coef_judgement(
        checks,
        &[a, b, c, ten],
        "N_p",
        "fig4_30",
        "Dispersion coefficients against N_p, D/d 16",
    )
}

// Figs 4.31 and 4.32.

/// The checks of Fig 4.31. `shape` adds the full-mode checks that need three points on each
/// side of D/d 12.
pub(crate) fn checks_4_31(series: &[Series], shape: bool) -> Vec<Check> {
    let mut c = Vec::new();
    for s in series {
        if shape {
            c.push(Check::hard(
                format!("D_⊥ rises with D/d up to ≈ 12 ({})", s.label),
                trend_criterion(Direction::Increasing, 0.2) + " on D/d ≤ 12 (plan.md ratio ≥ 1.3)",
                trend(&s.range(0.0, 12.0), Direction::Increasing, 0.2),
            ));
            c.push(Check::hard(
                format!("above 12 the rise is less marked ({})", s.label),
                saturates_criterion(12.0, 1.0),
                saturates(s, Direction::Increasing, 12.0, 1.0),
            ));
        } else {
            c.push(Check::hard(
                format!("D_⊥ rises with D/d over the sweep ({})", s.label),
                trend_criterion(Direction::Increasing, MIN_CHANGE),
                trend(s, Direction::Increasing, MIN_CHANGE),
            ));
        }
        c.push(Check::soft(
            format!("D_⊥ \"semble saturer\" above 12 ({})", s.label),
            saturates_criterion(12.0, 0.3),
            saturates(s, Direction::Increasing, 12.0, 0.3),
        ));
        c.push(Check::hard(
            format!(
                "the plateau above D/d 12 is of the order of 4 cm²/s ({})",
                s.label
            ),
            "weighted mean of D_⊥ at D/d ≥ 12 ∈ [2, 8] cm²/s (plan.md, issue 14 item 3), ±2σ",
            in_band(
                "plateau D_⊥ (m²/s)",
                mean_above(s, 12.0),
                PLATEAU.0,
                PLATEAU.1,
            ),
        ));
    }
    if let [first, .., last] = series {
        c.push(Check::hard(
            "D_⊥ depends little on N",
            format!(
                "weighted mean over the shared D/d of the ratio {} / {} within [0.75, 1.25] (plan.md: spread ≤ 25 %), ±2σ",
                last.label, first.label
            ),
            in_band(
                "D_⊥ ratio across N",
                ratio_mean(last, first, f64::NEG_INFINITY),
                0.75,
                1.25,
            ),
        ));
    }
    c
}

fn judge_4_31(mode: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s: Vec<Series> = series_names(plan)
        .iter()
        .map(|n| {
            let mut x = series_of(plan, results, n, &d_perp);
            x.label = format!("D_⊥, {n}");
            x
        })
        .collect();
    let mut j = coef_judgement(
        checks_4_31(&s, mode.size == Size::Full),
        &s,
        "D/d",
        "fig4_31",
        "D_⊥ against D/d",
    );
    if mode.size != Size::Full {
        j.notes.push("the rise up to 12 and the saturation above it need three D/d on each side of 12: judged in --full only (here: the rise over the sweep and the plateau band)".into());
    }
    j
}

/// The checks of Fig 4.32 for one N: D_∥ falls on [10, 20], D*_∥ falls on the whole sweep,
/// and D*_∥/D_∥ ∈ [0.5, 2] for D/d ≥ 10.
pub(crate) fn checks_4_32(par: &Series, fit: &Series) -> Vec<Check> {
    vec![
        Check::hard(
            format!("D_∥ falls with D/d on [10, 20] ({})", par.label),
            trend_criterion(Direction::Decreasing, MIN_CHANGE),
            trend(&par.range(10.0, 20.0), Direction::Decreasing, MIN_CHANGE),
        ),
        Check::hard(
            format!("D*_∥ falls with D/d ({})", fit.label),
            trend_criterion(Direction::Decreasing, MIN_CHANGE),
            trend(fit, Direction::Decreasing, MIN_CHANGE),
        ),
        Check::hard(
            "the (1.28) fit reproduces D_∥ for D/d ≥ 10",
            "weighted mean over D/d ≥ 10 of D*_∥/D_∥ ∈ [0.5, 2] (plan.md), ±2σ",
            in_band("D*_∥/D_∥", ratio_mean(fit, par, 10.0), 0.5, 2.0),
        ),
    ]
}

fn judge_4_32(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let mut checks = Vec::new();
    let mut all = Vec::new();
    for n in series_names(plan) {
        let [_, b, c] = coefficients(plan, results, &n);
        checks.extend(checks_4_32(&b, &c));
        all.push(b);
        all.push(c);
    }
    coef_judgement(checks, &all, "D/d", "fig4_32", "D_∥ and D*_∥ against D/d")
}

// Figs 4.33–4.36.

fn plan_epg10(mode: &Mode) -> Plan {
    let mut points = Vec::new();
    let mut ps = Vec::new();
    for n in sweeps::sweep_ns(mode) {
        for e in sweeps::e_pg_list(mode) {
            let p = m4(mode, n, e, 10.0);
            points.push(pp(format!("N = {n}"), e, sweeps::at_seeds(p, mode)));
            ps.push(p);
        }
    }
    let mut dev = md_deviations(&ps, None);
    dev.push("N ∈ the shared sweep's counts (thesis: N = 1000, 2000 and 5000)".into());
    plan_of(points, dedup(dev), MD_ENGINE)
}

fn plan_epp(mode: &Mode) -> Plan {
    let n = sweeps::sweep_ns(mode).last().copied().unwrap_or(1000);
    let ps: Vec<Percolation> = sweeps::e_pp_list(mode)
        .into_iter()
        .map(|e| m5(mode, n, e))
        .collect();
    plan_of(
        ps.iter()
            .map(|p| pp(format!("N = {n}"), p.e_pp, sweeps::at_seeds(*p, mode)))
            .collect(),
        md_deviations(&ps, Some(2000)),
        MD_ENGINE,
    )
}

/// One trend check per series.
pub(crate) fn trend_checks(what: &str, series: &[Series], dir: Direction, min: f64) -> Vec<Check> {
    series
        .iter()
        .map(|s| {
            Check::hard(
                format!("{what} ({})", s.label),
                trend_criterion(dir, min),
                trend(s, dir, min),
            )
        })
        .collect()
}

/// One flatness check per series.
pub(crate) fn flat_checks(what: &str, series: &[Series], tol: f64) -> Vec<Check> {
    series
        .iter()
        .map(|s| {
            Check::hard(
                format!("{what} ({})", s.label),
                flat_criterion(tol),
                flat(s, tol),
            )
        })
        .collect()
}

fn per_series(
    plan: &Plan,
    results: &Results,
    f: &dyn Fn(&RunRecord) -> Result<Estimate, String>,
    what: &str,
) -> Vec<Series> {
    series_names(plan)
        .iter()
        .map(|n| {
            let mut s = series_of(plan, results, n, f);
            s.label = format!("{what}, {n}");
            s
        })
        .collect()
}

fn judge_4_33(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = per_series(plan, results, &d_perp, "D_⊥");
    coef_judgement(
        flat_checks("D_⊥ depends very little on e_pg", &s, FLAT_D),
        &s,
        "e_pg",
        "fig4_33",
        "D_⊥ against e_pg",
    )
}

fn judge_4_34(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = per_series(plan, results, &d_par, "D_∥");
    let mut all = s.clone();
    all.extend(per_series(plan, results, &d_fit, "D*_∥"));
    coef_judgement(
        trend_checks(
            "D_∥ falls as e_pg rises",
            &s,
            Direction::Decreasing,
            MIN_CHANGE,
        ),
        &all,
        "e_pg",
        "fig4_34",
        "D_∥ and D*_∥ against e_pg",
    )
}

fn judge_4_35(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = per_series(plan, results, &d_perp, "D_⊥");
    coef_judgement(
        trend_checks("D_⊥ rises with e_pp", &s, Direction::Increasing, MIN_CHANGE),
        &s,
        "e_pp",
        "fig4_35",
        "D_⊥ against e_pp",
    )
}

fn judge_4_36(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = per_series(plan, results, &d_par, "D_∥");
    coef_judgement(
        trend_checks(
            "D_∥ falls as e_pp rises",
            &s,
            Direction::Decreasing,
            MIN_CHANGE,
        ),
        &s,
        "e_pp",
        "fig4_36",
        "D_∥ against e_pp",
    )
}

// ---------------------------------------------------------------------------------------------
// JSTAT Figs 11 and 12.

/// The J10 scene of the transit family (JSTAT: N 1000, H/D 172, 5 % dispersion, e_pg = e_pp =
/// e), rebuilt field for field so that the runs are shared.
fn jstat(mode: &Mode, ratio: f64, e: f64) -> Percolation {
    let h = mode.pick(3.0, 43.0, 172.0);
    let p = Percolation {
        ratio,
        e_pg: e,
        e_pp: e,
        ..sweeps::ed(mode, mode.pick(20, 1000, 1000))
    };
    Percolation {
        h_over_d: h,
        time_cap: p.time_cap.max(h * BED_D / 0.04),
        dispersion: JSTAT_DISPERSION,
        ..p
    }
}

fn jstat_ratios(mode: &Mode) -> Vec<f64> {
    mode.pick(
        vec![7.0, 10.0, 14.0],
        vec![7.0, 10.0, 16.0],
        vec![6.5, 7.0, 8.0, 10.0, 12.0, 14.0, 16.0, 20.0],
    )
}

fn jstat_deviations(mode: &Mode) -> Vec<String> {
    let mut v = vec![
        "JSTAT's single restitution e is applied to both e_pg and e_pp; its values are unstated (0.5, 0.7, 0.9 chosen, as for J10)".to_string(),
        "bed D = 16 mm in a 10 D × 10 D periodic base (JSTAT: 20 mm, a 70 D × 70 D box); t* = t/√(2D/g)".to_string(),
        "⟨Δx²⟩ is taken as ⟨ΔR²⟩/2 (the planar variance of the moment samples; Fig 4.26 checks Var x ≈ Var y)".to_string(),
    ];
    if mode.size != Size::Full {
        v.push(format!(
            "H/D = {} (JSTAT 172)",
            fmt(mode.pick(3.0, 43.0, 172.0))
        ));
    }
    v
}

/// e of JSTAT Fig 11 (unstated; the plan's middle value).
const E_J11: f64 = 0.7;

fn plan_j11(mode: &Mode) -> Plan {
    let pts = jstat_ratios(mode)
        .into_iter()
        .map(|r| {
            pp(
                format!("D/d = {r}"),
                r,
                sweeps::at_seeds(jstat(mode, r, E_J11), mode),
            )
        })
        .collect();
    let mut dev = jstat_deviations(mode);
    dev.push(format!("e = {E_J11} for Fig 11 (unstated)"));
    plan_of(pts, dev, ED_ENGINE)
}

fn t_star_of(t: f64) -> f64 {
    t / (2.0 * BED_D / 9.81).sqrt()
}

fn dx2(m: &tamis_core::MomentSample) -> f64 {
    0.5 * m.var_r
}

/// The checks of JSTAT Fig 11: linear per D/d (κ per series point), slope rising with D/d.
pub(crate) fn checks_j11(
    kappas: &[(String, Result<Estimate, String>)],
    slopes: &Series,
) -> Vec<Check> {
    let mut c: Vec<Check> = kappas
        .iter()
        .map(|(l, k)| linear_check(&format!("⟨Δx²⟩ is linear in t* on W ({l})"), k))
        .collect();
    c.push(Check::hard(
        "lateral dispersion grows as the particles get smaller (slope rises with D/d)",
        trend_criterion(Direction::Increasing, MIN_CHANGE),
        trend(slopes, Direction::Increasing, MIN_CHANGE),
    ));
    c
}

fn judge_j11(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let mut kappas = Vec::new();
    let mut slopes = Vec::new();
    for p in &plan.points {
        let sh = |r: &RunRecord| shape_on_w(r, &|t, _| t_star_of(t), &dx2);
        kappas.push((
            p.series.clone(),
            crate::observables::point(p, results, |r: &RunRecord| sh(r).map(|s| s.kappa)).y,
        ));
        slopes.push(crate::observables::point(p, results, |r: &RunRecord| {
            sh(r).map(|s| s.slope)
        }));
    }
    let slopes = Series::new("d⟨Δx²⟩/dt* (m²)", slopes);
    let mut t = Table::new(&["series", "κ"]);
    for (l, k) in &kappas {
        t.row(vec![
            l.clone(),
            super::entry::est_row("", k, 1.0)[1].clone(),
        ]);
    }
    Judgement {
        checks: checks_j11(&kappas, &slopes),
        tables: vec![
            t,
            table(
                std::slice::from_ref(&slopes),
                "D/d",
                "slope (cm² per t*)",
                CM2,
            ),
        ],
        plots: vec![plot(
            "figJ11",
            "Slope of ⟨Δx²⟩ against t* on W",
            "D/d",
            "cm² per unit t*",
            std::slice::from_ref(&slopes),
            CM2,
        )],
        notes: Vec::new(),
    }
}

/// e values of JSTAT Fig 12 (two, unstated; the plan's choice).
const E_J12: [f64; 2] = [0.5, 0.9];

fn plan_j12(mode: &Mode) -> Plan {
    let pts = E_J12
        .iter()
        .map(|&e| {
            pp(
                format!("e = {e}"),
                e,
                sweeps::at_seeds(jstat(mode, 10.0, e), mode),
            )
        })
        .collect();
    let mut dev = jstat_deviations(mode);
    dev.push("D/d = 10 for Fig 12 (unstated)".into());
    plan_of(pts, dev, ED_ENGINE)
}

/// The checks of JSTAT Fig 12: ⟨z⟩ linear in ⟨Δx²⟩ at both e; |slope| smaller at the larger e.
pub(crate) fn checks_j12(
    kappas: &[(String, Result<Estimate, String>)],
    low_e: &Result<Estimate, String>,
    high_e: &Result<Estimate, String>,
) -> Vec<Check> {
    let mut c: Vec<Check> = kappas
        .iter()
        .map(|(l, k)| linear_check(&format!("⟨z⟩ is linear in ⟨Δx²⟩ on W ({l})"), k))
        .collect();
    let abs =
        |e: &Result<Estimate, String>| e.clone().map(|e| Estimate::new(e.value.abs(), e.std_error));
    c.push(below_check(
        "dispersion is easier at the higher e: |d⟨z⟩/d⟨Δx²⟩| is smaller",
        &[(
            "|slope| at the higher e vs the lower".into(),
            rel_gap(&abs(low_e), &abs(high_e)),
        )],
    ));
    c
}

fn judge_j12(_m: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let sh = |r: &RunRecord| shape_on_w(r, &|_, m| dx2(m), &|m| m.mean.z);
    let mut kappas = Vec::new();
    let mut slopes = Vec::new();
    for p in &plan.points {
        kappas.push((
            p.series.clone(),
            crate::observables::point(p, results, |r: &RunRecord| sh(r).map(|s| s.kappa)).y,
        ));
        slopes.push(crate::observables::point(p, results, |r: &RunRecord| {
            sh(r).map(|s| s.slope)
        }));
    }
    let low = slopes
        .first()
        .map_or(Err("no point".to_string()), |p| p.y.clone());
    let high = slopes
        .last()
        .map_or(Err("no point".to_string()), |p| p.y.clone());
    let s = Series::new("d⟨z⟩/d⟨Δx²⟩ (1/m)", slopes);
    Judgement {
        checks: checks_j12(&kappas, &low, &high),
        tables: vec![table(std::slice::from_ref(&s), "e", "slope (1/m)", 1.0)],
        plots: vec![plot(
            "figJ12",
            "Slope of ⟨z⟩ against ⟨Δx²⟩ on W",
            "e",
            "1/m",
            std::slice::from_ref(&s),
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
        id: "4.24",
        title: "Altitude pdf over time: the upward tail disappears",
        claim: "« au début du processus, la tache de dispersion présente une queue dirigée vers le haut de l'empilement […] Au bout d'un certain temps, cette queue disparaît et la tache de dispersion devient uniforme. Sur la figure 4.24, on voit la disparition de la queue pour t > 3,8 s. » (Early on, the altitude distribution has a tail towards the top; it disappears for t > 3.8 s.)",
        source: "§4.4.1, l. 1733; Fig 4.24 caption l. 1736 (N 4000; engine and H/D unstated)",
        thesis_engine: ThesisEngine::Unstated,
        criteria: "Skewness g₁ of the particles' altitudes (particle bootstrap, combined over seeds), threshold 0.3 (a judgement: a Gaussian sample of 4000 has |g₁| ≈ 0.04): (1) g₁ > 0.3 beyond 2σ at 1.8 s; (2) |g₁| ≤ 0.3 (±2σ) at each thesis time ≥ 5.8 s that precedes the first exit (later times are reported, not judged: the pdf of the particles left is biased); (3) the time g₁ falls for good below 0.3 (snapshots every 0.2 s before the first exit) lies in [1.8, 5.8] s (the thesis's neighbouring snapshots), ±2σ.",
        plan: plan_4_24,
        judge: judge_4_24,
    },
    FigureSpec {
        id: "4.25",
        title: "pdf of the altitude on W",
        claim: "« La figure 4.25 et la figure 4.26 illustrent respectivement la fonction de densité de probabilité de la position des particules dans les directions longitudinale et transversale. » ; « la tache de dispersion devient uniforme ». (The pdf of the particles' altitude once the cloud has become uniform.)",
        source: "§4.4.1, l. 1733; Fig 4.25 caption l. 1739 (ED, N 8000, H/D 86, D/d 10)",
        thesis_engine: ThesisEngine::Ed,
        criteria: "At the snapshot nearest the middle of W = [95 % passed H_init, 5 % exited]: (1) unimodal: no valley deeper than 3σ (Poisson) in a 0.3σ-bin histogram of z standardised per run, seeds pooled, ≥ 500 values; (2) Gaussian: |g₁| ≤ 0.3 and |excess kurtosis| ≤ 0.6 (±2σ, particle bootstrap combined over seeds; judgements: 0.6 is half the distance to a uniform pdf).",
        plan: plan_pdf_w,
        judge: judge_4_25,
    },
    FigureSpec {
        id: "4.26",
        title: "pdfs of the lateral positions on W, with Gaussian fits",
        claim: "« Distribution des particules dans la direction perpendiculaire à l'écoulement […] Des ajustements gaussiens sont également représentés. » (The lateral pdfs are Gaussian.)",
        source: "§4.4.1, l. 1733; Fig 4.26 caption l. 1742 (ED, N 8000, H/D 86, D/d 10)",
        thesis_engine: ThesisEngine::Ed,
        criteria: "At the snapshot nearest the middle of W, for x and for y: |g₁| ≤ 0.3 and |excess kurtosis| ≤ 0.6 (±2σ, particle bootstrap combined over seeds); isotropy: Var x / Var y ∈ [0.9, 1.1] (plan.md), ±2σ.",
        plan: plan_pdf_w,
        judge: judge_4_26,
    },
    FigureSpec {
        id: "4.27",
        title: "Planar variance ⟨ΔR²⟩ against t",
        claim: "« Des ajustements linéaires sont également représentés sur les figures 4.27 et 4.28. La linéarité de la variance avec le temps est caractéristique d'un phénomène diffusif. » (⟨ΔR²⟩ grows linearly in t: diffusion; deviations at early and late times.)",
        source: "§4.4.2, l. 1758–1760; (4.3), (4.5); Fig 4.27 caption l. 1771 (MD, N 8000, D/d 10, H/D 14)",
        thesis_engine: ThesisEngine::Md,
        criteria: "Planar ⟨ΔR²⟩ from the moment samples on W = [95 % passed H_init, 5 % exited] (deviations outside W are the thesis's own): relative curvature κ of a quadratic fit within ±10 % (±2σ over seeds) and slope > 0 beyond 2σ (slope and its error from window.rs with the start fixed at W's). Judged at the largest N_p of the M1 sweep whose W holds ≥ 8 samples in every seed.",
        plan: plan_variance,
        judge: judge_4_27,
    },
    FigureSpec {
        id: "4.28",
        title: "Vertical variance ⟨Δz²⟩ against t",
        claim: "« La linéarité de la variance avec le temps est caractéristique d'un phénomène diffusif. » (⟨Δz²⟩ grows linearly in t, under the same conditions as Fig 4.27.)",
        source: "§4.4.2, l. 1758–1760; (4.4), (4.6); Fig 4.28 caption l. 1774 (MD, N 8000, D/d 10, H/D 14)",
        thesis_engine: ThesisEngine::Md,
        criteria: "⟨Δz²⟩ from the moment samples on W: relative curvature κ within ±10 % (±2σ over seeds) and slope > 0 beyond 2σ (window.rs slope on W). Judged at the largest N_p of the M1 sweep whose W holds ≥ 8 samples in every seed.",
        plan: plan_variance,
        judge: judge_4_28,
    },
    FigureSpec {
        id: "4.29",
        title: "D_⊥, D_∥ and D*_∥ against N_p at D/d 10",
        claim: "« le coefficient de dispersion dans la direction perpendiculaire à l'écoulement est très peu dépendant du nombre de particules injectées. En revanche, on constate que le coefficient de dispersion dans la direction de l'écoulement augmente lorsque le nombre de particules augmente. » (D_⊥ barely depends on N_p; D_∥ rises with N_p.)",
        source: "§4.4.3, l. 1783; Fig 4.29 caption l. 1781 (MD, D/d 10, H/D 14)",
        thesis_engine: ThesisEngine::Md,
        criteria: "On the M1 points with N_p ≥ 20: D_⊥ flat within 30 % (plan.md; fitted change and every point's deviation, ±2σ); D_∥ rises (weighted slope beyond 2σ, change ≥ 25 % ≈ plan.md's ratio 1.3; too flat or reversed beyond 2σ disagrees); soft: D*_∥/D_∥ ∈ [0.5, 2].",
        plan: plan_4_29,
        judge: judge_4_29,
    },
    FigureSpec {
        id: "4.30",
        title: "D_⊥, D_∥ and D*_∥ against N_p at D/d 16",
        claim: "« A la différence des résultats présentés sur la figure 4.29, on constate très nettement une augmentation de la valeur du coefficient de dispersion D_⊥ avec N_p. » (At D/d 16, D_⊥ clearly rises with N_p, unlike D/d 10.)",
        source: "§4.4.3, l. 1783; Fig 4.30 caption l. 1786 (MD, D/d 16, H/D 14, N 500–8000)",
        thesis_engine: ThesisEngine::Md,
        criteria: "(1) D_⊥ rises with N_p at D/d 16 (weighted slope beyond 2σ, change ≥ 20 %, plan.md); (2) its relative slope exceeds that of D/d 10 over the same N_p range, beyond 2σ; (3) D/d 16 lies above D/d 12: the weighted mean of D_⊥ ∈ [2, 8] cm²/s (thesis ≈ 4, issue 14 item 3), ±2σ.",
        plan: plan_4_30,
        judge: judge_4_30,
    },
    FigureSpec {
        id: "4.31",
        title: "D_⊥ against D/d: rise, then a plateau near 4 cm²/s",
        claim: "« le coefficient de dispersion D_⊥ augmente lorsque le rapport de taille augmente jusqu'à une valeur de D/d ≈ 12 […] Lorsque le rapport de taille est supérieur à 12, on remarque que cette augmentation est moins marquée et que le coefficient de dispersion D_⊥ semble saturer à une valeur de l'ordre de 4 cm²s⁻¹ […] le coefficient D_⊥ dépend peu du nombre de particules ». (D_⊥ rises up to D/d ≈ 12, then less, seeming to saturate near 4 cm²/s; it depends little on N.)",
        source: "§4.4.4, l. 1790–1797; Fig 4.31 caption l. 1793 (MD, several N, H/D 14)",
        thesis_engine: ThesisEngine::Md,
        criteria: "Per N of the shared D/d sweep: the plateau (weighted mean of D_⊥ at D/d ≥ 12) ∈ [2, 8] cm²/s (plan.md, issue 14 item 3), ±2σ. Full: D_⊥ rises on D/d ≤ 12 (change ≥ 20 %), and the slope above 12 is at most the slope below (\"moins marquée\"; saturates criterion with ratio 1), by 2σ either way; quick/smoke (too few D/d per side): D_⊥ rises over the sweep (change ≥ 10 %). Soft: saturation with ratio 0.3 (\"semble saturer\"). Across N: weighted means within ±25 %, ±2σ.",
        plan: plan_ratio_sweep,
        judge: judge_4_31,
    },
    FigureSpec {
        id: "4.32",
        title: "D_∥ and D*_∥ against D/d",
        claim: "« On remarque que le coefficient de dispersion décroît lorsque le rapport de taille augmente, et que pour D/d < 10, un écart important entre le coefficient de dispersion obtenu par la loi d'ajustement et celui issu du calcul de la variance […] la loi d'ajustement, qui reproduit bien l'évolution de D_∥ en fonction de D/d pour des rapports de tailles plus grands ». (D_∥ falls with D/d; the fit's D*_∥ matches D_∥ above D/d 10.)",
        source: "§4.4.4, l. 1797–1802; Fig 4.32 caption l. 1800 (MD, several N, H/D 14)",
        thesis_engine: ThesisEngine::Md,
        criteria: "Per N of the shared D/d sweep: D_∥ falls on D/d ∈ [10, 20] and D*_∥ falls on the whole sweep (weighted slope beyond 2σ, change ≥ 10 %); the weighted mean of D*_∥/D_∥ over D/d ≥ 10 ∈ [0.5, 2] (plan.md), ±2σ.",
        plan: plan_ratio_sweep,
        judge: judge_4_32,
    },
    FigureSpec {
        id: "4.33",
        title: "D_⊥ against e_pg",
        claim: "« On remarque que le coefficient de dispersion D_⊥ dépend très peu du coefficient de restitution e_pg. » (D_⊥ barely depends on e_pg.)",
        source: "§4.4.5, l. 1808; Fig 4.33 caption l. 1811 (MD, N 1000/2000/5000, H/D 14)",
        thesis_engine: ThesisEngine::Md,
        criteria: "Per N of the shared e_pg sweep (D/d 10): D_⊥ flat within 30 % (plan.md), ±2σ; beyond 30 % by 2σ disagrees.",
        plan: plan_epg10,
        judge: judge_4_33,
    },
    FigureSpec {
        id: "4.34",
        title: "D_∥ against e_pg",
        claim: "« Le coefficient de dispersion diminue lorsque le coefficient de restitution entre les particules en écoulement et les sphères du milieu poreux augmente. » (D_∥ falls as e_pg rises.)",
        source: "§4.4.5, l. 1808–1813; Fig 4.34 caption l. 1816 (MD, N 1000/2000/5000, H/D 14)",
        thesis_engine: ThesisEngine::Md,
        criteria: "Per N of the shared e_pg sweep (D/d 10): D_∥ falls with e_pg (weighted slope beyond 2σ, change ≥ 10 %; too flat or reversed beyond 2σ disagrees). D*_∥ is shown, not judged.",
        plan: plan_epg10,
        judge: judge_4_34,
    },
    FigureSpec {
        id: "4.35",
        title: "D_⊥ against e_pp",
        claim: "« On constate que plus le coefficient de restitution e_pp est grand, plus les particules se dispersent latéralement. » (D_⊥ rises with e_pp.)",
        source: "§4.4.5, l. 1823–1828; Fig 4.35 caption l. 1819 (MD, N 2000, D/d 10, H/D 14)",
        thesis_engine: ThesisEngine::Md,
        criteria: "On the shared e_pp sweep at its largest N (full: 2000): D_⊥ rises with e_pp (weighted slope beyond 2σ, change ≥ 10 %; too flat or reversed beyond 2σ disagrees).",
        plan: plan_epp,
        judge: judge_4_35,
    },
    FigureSpec {
        id: "4.36",
        title: "D_∥ against e_pp",
        claim: "« si l'on considère la figure 4.36 […] on remarque le comportement inverse. C'est-à-dire que plus le coefficient e_pp est grand et moins les particules se dispersent dans la direction de l'écoulement. » (D_∥ falls as e_pp rises.)",
        source: "§4.4.5, l. 1828–1830; Fig 4.36 caption l. 1826 (MD, N 2000, D/d 10, H/D 14)",
        thesis_engine: ThesisEngine::Md,
        criteria: "On the shared e_pp sweep at its largest N (full: 2000): D_∥ falls with e_pp (weighted slope beyond 2σ, change ≥ 10 %; too flat or reversed beyond 2σ disagrees).",
        plan: plan_epp,
        judge: judge_4_36,
    },
    FigureSpec {
        id: "J11",
        title: "JSTAT Fig 11: ⟨Δx²⟩ against t* for several D/d",
        claim: "« Figure 11 represents the dependence of the mean square displacement of particles, in a transversal direction, on time for different ratios D/d. It illustrates an increase of lateral dispersion when particles have smaller diameters. […] the linearity of the dependence of ⟨(Δx)²⟩ on time illustrates the diffusive behaviour of the percolation process. »",
        source: "Annex A (JSTAT) §5.2, l. 2133; Fig 11 caption l. 2152 (ED, N 1000, H/D 172)",
        thesis_engine: ThesisEngine::Ed,
        criteria: "On the J10 runs at e = 0.7: per D/d, ⟨Δx²⟩ = ⟨ΔR²⟩/2 against t* = t/√(2D/g) on W has relative curvature κ within ±10 % (±2σ over seeds); the slope on W rises with D/d (weighted slope beyond 2σ, change ≥ 10 %; too flat or reversed beyond 2σ disagrees).",
        plan: plan_j11,
        judge: judge_j11,
    },
    FigureSpec {
        id: "J12",
        title: "JSTAT Fig 12: ⟨z⟩ against ⟨Δx²⟩ for two e",
        claim: "« Figure 12 shows the linearity between the evolutions of mean variance of the position distribution in the x direction with the mean altitude of the beads. It illustrates that dispersion is easier for higher restitution coefficient »",
        source: "Annex A (JSTAT) §5.2, l. 2145; Fig 12 caption l. 2155 (ED, N 1000)",
        thesis_engine: ThesisEngine::Ed,
        criteria: "On the J10 runs at D/d 10, e = 0.5 and 0.9: ⟨z⟩ against ⟨Δx²⟩ = ⟨ΔR²⟩/2 on W has relative curvature κ within ±10 % (±2σ over seeds) at both e; |d⟨z⟩/d⟨Δx²⟩| at e 0.9 is below that at e 0.5 by ≥ 5 % (relative gap, ±2σ; a significantly smaller gap disagrees).",
        plan: plan_j12,
        judge: judge_j12,
    },
];

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    fn series(xs: &[f64], f: impl Fn(f64) -> f64, se: f64) -> Series {
        Series::new(
            "s",
            xs.iter()
                .map(|&x| Point::ok(x, Estimate::new(f(x), se)))
                .collect(),
        )
    }

    fn gauss(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        (0..n).map(|_| crate::criteria::normal(&mut rng)).collect()
    }

    fn all(c: &[Check], v: Verdict) -> bool {
        c.iter()
            .filter(|c| c.weight == crate::verdict::Weight::Hard)
            .all(|c| c.outcome.verdict == v)
    }

    #[test]
    fn moments_and_dip_tell_shapes_apart() {
        let g = gauss(4000, 1);
        assert!(excess_kurtosis(&g).abs() < 0.2);
        assert!(dip_sigma(&standardise(&g)) < DIP_Z);
        let two: Vec<f64> = g
            .iter()
            .enumerate()
            .map(|(i, x)| 0.4 * x + if i % 2 == 0 { -1.5 } else { 1.5 })
            .collect();
        assert!(dip_sigma(&standardise(&two)) > DIP_Z);
        let u: Vec<f64> = (0..4000).map(|i| i as f64 / 4000.0).collect();
        assert!((excess_kurtosis(&u) + 1.2).abs() < 0.01);
    }

    #[test]
    fn fig_4_24_checks() {
        let pts = |v: [f64; 6]| {
            Series::new(
                "g₁",
                SNAP_TIMES
                    .iter()
                    .zip(v)
                    .map(|(&t, g)| Point::ok(t, Estimate::new(g, 0.03)))
                    .collect(),
            )
        };
        let (c, _) = checks_4_24(
            &pts([0.0, 1.2, 0.4, 0.05, 0.0, -0.05]),
            &Ok(Estimate::new(4.2, 0.06)),
        );
        assert!(all(&c, Verdict::Agrees), "{c:?}");
        let (c, _) = checks_4_24(
            &pts([0.0, 0.0, 0.9, 0.9, 1.0, 1.0]),
            &Ok(Estimate::new(9.0, 0.06)),
        );
        assert!(all(&c, Verdict::Disagrees), "{c:?}");
        // A time after the first exit is a note, not a check.
        let mut s = pts([0.0, 1.2, 0.4, 0.05, 0.0, 0.0]);
        s.points[5] = Point::failed(9.8, format!("seed 0: {AFTER_EXIT} (at 8 s)"));
        let (c, notes) = checks_4_24(&s, &Ok(Estimate::new(4.2, 0.06)));
        assert!(
            all(&c, Verdict::Agrees) && notes.len() == 1,
            "{c:?} {notes:?}"
        );
    }

    #[test]
    fn fig_4_25_and_4_26_checks() {
        let e = |x, s| Ok(Estimate::new(x, s));
        let g = standardise(&gauss(4000, 2));
        assert!(all(
            &checks_4_25(&e(0.02, 0.04), &e(0.05, 0.08), Ok((dip_sigma(&g), g.len()))),
            Verdict::Agrees
        ));
        assert!(all(
            &checks_4_25(&e(0.9, 0.04), &e(-1.1, 0.08), Ok((5.0, 4000))),
            Verdict::Disagrees
        ));
        assert_eq!(
            checks_4_25(&e(0.0, 0.04), &e(0.0, 0.08), Ok((0.0, 100)))[0]
                .outcome
                .verdict,
            Verdict::Inconclusive
        );
        let ok = (&e(0.0, 0.04), &e(0.1, 0.08));
        assert!(all(&checks_4_26(ok, ok, &e(1.01, 0.02)), Verdict::Agrees));
        let bad = (&e(0.8, 0.04), &e(2.0, 0.08));
        assert!(all(
            &checks_4_26(bad, bad, &e(1.5, 0.02)),
            Verdict::Disagrees
        ));
    }

    #[test]
    fn variance_checks() {
        let e = |x, s| Ok(Estimate::new(x, s));
        assert!(all(
            &checks_variance("v", &e(0.02, 0.02), &e(1e-4, 1e-5)),
            Verdict::Agrees
        ));
        assert!(all(
            &checks_variance("v", &e(0.5, 0.02), &e(-1e-4, 1e-5)),
            Verdict::Disagrees
        ));
    }

    #[test]
    fn dispersion_coefficient_checks() {
        let nps = [20.0, 40.0, 75.0, 150.0, 252.0];
        let perp = series(&nps, |_| 4e-4, 1e-5);
        let par = series(&nps, |x| 2e-4 * (1.0 + x / 100.0), 5e-6);
        assert!(all(&checks_4_29(&perp, &par, &par), Verdict::Agrees));
        let wrong = series(&nps, |x| 2e-4 * (1.0 + x / 50.0), 5e-6);
        // The soft D*/D check disagrees without touching the verdict.
        let c = checks_4_29(&perp, &par, &series(&nps, |_| 2e-3, 1e-5));
        assert_eq!(c[2].outcome.verdict, Verdict::Disagrees);
        assert_eq!(crate::verdict::figure_verdict(&c), Verdict::Agrees);
        assert_eq!(
            checks_4_29(&wrong, &perp, &perp)[0].outcome.verdict,
            Verdict::Disagrees
        );
        assert_eq!(
            checks_4_29(&wrong, &perp, &perp)[1].outcome.verdict,
            Verdict::Disagrees
        );
        let np16 = [3.8, 7.7, 15.0, 25.0, 39.0, 62.0];
        let rising = series(&np16, |x| 3e-4 * (1.0 + x / 40.0), 5e-6);
        let flat10 = series(&np16, |_| 4e-4, 5e-6);
        assert!(all(&checks_4_30(&rising, &flat10), Verdict::Agrees));
        let low = series(&np16, |_| 0.5e-4, 1e-6);
        assert!(all(&checks_4_30(&low, &rising), Verdict::Disagrees));
        let rs = [6.5, 7.0, 8.0, 9.0, 10.0, 12.0, 14.0, 16.0, 18.0, 20.0];
        let sat = series(
            &rs,
            |r| {
                if r < 12.0 {
                    1e-4 + 0.5e-4 * (r - 6.5)
                } else {
                    3.75e-4 + 0.01e-4 * (r - 12.0)
                }
            },
            3e-6,
        );
        let c = checks_4_31(&[sat.clone(), sat.clone()], true);
        assert!(all(&c, Verdict::Agrees), "{c:?}");
        // Accelerating instead of levelling, far above 4 cm²/s, and N-dependent.
        let convex = series(&rs, |r| 1e-5 * r * r, 3e-6);
        let c = checks_4_31(
            &[convex.clone(), series(&rs, |r| 2.5e-5 * r * r, 3e-6)],
            true,
        );
        assert_eq!(crate::verdict::figure_verdict(&c), Verdict::Disagrees);
        for k in [1, 3, 8] {
            assert_eq!(c[k].outcome.verdict, Verdict::Disagrees, "{:?}", c[k]);
        }
        let line = series(&rs, |r| 1e-4 * r, 3e-6);
        let fall = series(&rs, |r| 5e-4 / r, 1e-6);
        assert!(all(&checks_4_32(&fall, &fall), Verdict::Agrees));
        assert!(all(
            &checks_4_32(&line, &series(&rs, |r| 1e-2 * r, 1e-6)),
            Verdict::Disagrees
        ));
        let es = [0.5, 0.7, 0.84, 0.95];
        assert!(all(
            &flat_checks("f", &[series(&es, |_| 4e-4, 1e-5)], FLAT_D),
            Verdict::Agrees
        ));
        assert!(all(
            &flat_checks("f", &[series(&es, |e| 4e-4 * e * e * 4.0, 1e-5)], FLAT_D),
            Verdict::Disagrees
        ));
        assert!(all(
            &trend_checks(
                "t",
                &[series(&es, |e| 4e-4 * e, 1e-6)],
                Direction::Increasing,
                MIN_CHANGE
            ),
            Verdict::Agrees
        ));
        assert!(all(
            &trend_checks(
                "t",
                &[series(&es, |e| 4e-4 * e, 1e-6)],
                Direction::Decreasing,
                MIN_CHANGE
            ),
            Verdict::Disagrees
        ));
    }

    #[test]
    fn jstat_checks() {
        let e = |x, s| Ok(Estimate::new(x, s));
        let k = vec![
            ("a".to_string(), e(0.01, 0.02)),
            ("b".to_string(), e(-0.03, 0.02)),
        ];
        let rs = [7.0, 10.0, 16.0];
        assert!(all(
            &checks_j11(&k, &series(&rs, |r| 1e-5 * r, 1e-7)),
            Verdict::Agrees
        ));
        let kb = vec![("a".to_string(), e(0.6, 0.02))];
        assert!(all(
            &checks_j11(&kb, &series(&rs, |r| 1e-4 / r, 1e-7)),
            Verdict::Disagrees
        ));
        assert!(all(
            &checks_j12(&k, &e(-30.0, 1.0), &e(-20.0, 1.0)),
            Verdict::Agrees
        ));
        assert!(all(
            &checks_j12(&kb, &e(-20.0, 1.0), &e(-30.0, 1.0)),
            Verdict::Disagrees
        ));
    }

    #[test]
    fn quick_does_not_attempt_4_30_and_says_why() {
        let q = plan_4_30(&Mode::of(Size::Quick));
        assert!(
            q.not_attempted
                .as_deref()
                .is_some_and(|w| w.contains("core-min"))
        );
        assert!(q.points.is_empty());
        let f = plan_4_30(&Mode::of(Size::Full));
        assert!(f.not_attempted.is_none() && f.series("D/d = 16").count() == 6);
        let m = Mode::of(Size::Quick);
        assert_eq!(plan_j12(&m).points.len(), 2);
        assert_eq!(jstat(&m, 10.0, 0.9).h_over_d, 43.0);
    }
}
