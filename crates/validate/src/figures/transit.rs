//! Chapter 4's transit times and velocities — ⟨t⟩ and V against N_p, D/d, e_pg and e_pp (Figs
//! 4.11–4.23) — and JSTAT (Annex A) Figs 9, 10 and 13.
//!
//! Every figure is factored as "plan → runs → series → checks": [`collect`] turns a plan's runs
//! into [`Series`] (one per curve of the thesis's figure), and a `checks_*` function judges
//! the series. The checks functions take hand-made series in the tests, so each criterion is
//! shown to agree on thesis-like data and to disagree on wrong data.
//!
//! Cross-engine comparisons (4.15 against 4.14, 4.16, 4.19 against 4.18, 4.23 against 4.22)
//! use the event-driven twin of each MD scene ([`ed_twin`]: the same bed, blob, height and
//! seeds, frictionless as the thesis's ED), so that a difference is the engines' and not the
//! scenes'.

use tamis::scene::EngineKind;
use tamis_analysis::Estimate;

use crate::campaign::{Results, RunRecord};
use crate::criteria::{self, Direction, Series, Z, fmt, fmt_est};
use crate::observables;
use crate::registry::{
    FigureSpec, Judgement, Mode, Plan, PlanPoint, Plot, Size, Table, ThesisEngine,
};
use crate::scenes::{BED_D, JSTAT_DISPERSION, Percolation, SecondBlob};
use crate::sweeps;
use crate::verdict::{Check, Outcome, Verdict};

/// Smallest relative change over a sweep that counts as the trend the thesis plots (a
/// judgement: the thesis prints no magnitudes for these figures, and a change below 3 % over
/// the whole range would not be visible at its figures' scale). A right-sign trend
/// significantly below it disagrees ("too flat").
pub const MIN_CHANGE: f64 = 0.03;

/// Largest rise between consecutive points of a curve the thesis says has no regimes (4.11,
/// 4.12): 5 %, the plan's flatness tolerance for 4.13's plateau.
pub const NO_RISE_TOL: f64 = 0.05;

/// Saturation: the late slope at most this fraction of the early one (plan, "sat(0.3)").
pub const SAT_RATIO: f64 = 0.3;

/// Curvature share allowed for "quasi linéaire" (4.17): 15 % of the change over the range (a
/// judgement: a parabola through its vertex, y = x² on [0, 1], has 25 %; the plan's R² ≥ 0.9
/// had no power).
pub const QUASI_LINEAR: f64 = 0.15;

/// Curvature share allowed for "linéaire" (4.21): 10 % of the change (a judgement).
pub const LINEAR: f64 = 0.10;

/// |V_ED/V_MD − 1| at D/d 10 (Fig 4.16; plan).
pub const ENGINE_TOL: f64 = 0.25;

/// |V_ED/V_MD(μ = 0) − 1| at D/d 10 (plan; tamis's own cross-check, reported only).
pub const MU0_TOL: f64 = 0.10;

/// t(0.95)/t(0.5) of MD against ED (Fig 4.19 against 4.18; plan ±25 %).
pub const EPG_RATIO_TOL: f64 = 0.25;

/// JSTAT Fig 13: bidisperse d₂ against mono d₂ (plan: 10 %).
pub const J13_TOL: f64 = 0.10;

/// JSTAT Fig 9: "reaches a constant value" — t(175) against t(125) within 5 % (plan).
pub const LEVEL_TOL: f64 = 0.05;

/// The thesis's MD regime boundaries of Fig 4.13 (l. 1667) and the factor allowed (issue 14).
pub const REGIMES: [f64; 3] = [40.0, 75.0, 200.0];

/// Factor on each regime boundary.
pub const REGIME_FACTOR: f64 = 1.5;

/// Bootstrap draws of the breakpoint fit.
const BREAK_DRAWS: usize = 200;

/// The thesis's event-driven limit (l. 1663).
pub const ED_LIMIT: f64 = 175.0;

/// JSTAT Fig 13's size ratio d₁/d₂ (l. 2157).
pub const J13_SIZE_RATIO: f64 = 1.3;

// ---------------------------------------------------------------------------------------
// Helpers: scenes, series, tables.

/// The event-driven twin of a scene: same bed, blob, height and seeds; the event engine
/// (frictionless and spin-free, as the thesis's ED).
pub fn ed_twin(p: Percolation) -> Percolation {
    Percolation {
        engine: EngineKind::Event,
        ..p
    }
}

/// A taller event-driven scene: height H/D = `h`, with a time cap that leaves room for a
/// batch as slow as 4 cm/s.
fn tall(p: Percolation, h: f64) -> Percolation {
    Percolation {
        h_over_d: h,
        time_cap: p.time_cap.max(h * BED_D / 0.04),
        ..p
    }
}

/// A JSTAT scene (Annex A: 5 % bed dispersion).
fn jstat(p: Percolation) -> Percolation {
    Percolation {
        dispersion: JSTAT_DISPERSION,
        ..p
    }
}

fn point(series: impl Into<String>, x: f64, p: Percolation, mode: &Mode) -> PlanPoint {
    PlanPoint {
        series: series.into(),
        x,
        runs: sweeps::at_seeds(p, mode),
    }
}

/// The series of a plan, in the order of first appearance: `f` of each point's runs combined
/// over seeds (a point with a failed run stays as a failed point).
pub fn collect(
    plan: &Plan,
    results: &Results,
    f: impl Fn(&RunRecord) -> Result<Estimate, String>,
) -> Vec<Series> {
    let mut out: Vec<Series> = Vec::new();
    for p in &plan.points {
        let pt = observables::point(p, results, &f);
        match out.iter_mut().find(|s| s.label == p.series) {
            Some(s) => s.points.push(pt),
            None => out.push(Series::new(p.series.clone(), vec![pt])),
        }
    }
    out
}

/// The series labelled `label` (an empty one if absent: its checks are then inconclusive).
fn get(s: &[Series], label: &str) -> Series {
    s.iter()
        .find(|x| x.label == label)
        .cloned()
        .unwrap_or_else(|| Series::new(label, Vec::new()))
}

/// The value of `s` at `x` (relative match 1e-9), or why there is none.
fn at(s: &Series, x: f64) -> Result<Estimate, String> {
    s.points
        .iter()
        .find(|p| (p.x - x).abs() <= 1e-9 * x.abs().max(1.0))
        .ok_or_else(|| format!("{}: no point at {}", s.label, fmt(x)))?
        .y
        .clone()
        .map_err(|e| format!("{} at {}: {e}", s.label, fmt(x)))
}

/// Points of `s` in `[lo, hi]`, failed ones included (they decide whether a check can be
/// made in this mode, and then make it inconclusive).
fn count_in(s: &Series, lo: f64, hi: f64) -> usize {
    s.range(lo, hi).points.len()
}

/// The abscissas of `s` in order.
fn xs(s: &Series) -> Vec<f64> {
    let mut v: Vec<f64> = s.points.iter().map(|p| p.x).collect();
    v.sort_by(f64::total_cmp);
    v
}

/// The x values of a plan's series, sorted.
fn plan_xs(plan: &Plan, series: &str) -> Vec<f64> {
    let mut v: Vec<f64> = plan.series(series).map(|p| p.x).collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// a/b with its propagated error.
fn ratio_est(a: Result<Estimate, String>, b: Result<Estimate, String>) -> Result<Estimate, String> {
    let (a, b) = (a?, b?);
    if b.value == 0.0 || !b.value.is_finite() {
        return Err(format!("ratio with denominator {}", fmt(b.value)));
    }
    let r = a.value / b.value;
    let sr = r.abs() * ((a.std_error / a.value).powi(2) + (b.std_error / b.value).powi(2)).sqrt();
    Ok(Estimate::new(r, sr))
}

/// (a − b)/b with its propagated error (the spread S of Fig 4.20).
fn rel_diff(a: Result<Estimate, String>, b: Result<Estimate, String>) -> Result<Estimate, String> {
    ratio_est(a, b).map(|r| Estimate::new(r.value - 1.0, r.std_error))
}

/// A list for deviations: "5, 20, 40".
fn list(v: &[f64]) -> String {
    v.iter().map(|x| fmt_g(*x)).collect::<Vec<_>>().join(", ")
}

/// A number without trailing zeros.
fn fmt_g(x: f64) -> String {
    let s = format!("{x}");
    if s.len() > 8 { fmt(x) } else { s }
}

/// A table of every point of `series`: curve, x, y ± σ (or why it failed).
fn table_of(series: &[Series], x: &str, y: &str) -> Table {
    let mut t = Table::new(&["curve", x, y]);
    for s in series {
        let mut pts = s.points.clone();
        pts.sort_by(|a, b| a.x.total_cmp(&b.x));
        for p in pts {
            t.row(vec![
                s.label.clone(),
                fmt(p.x),
                match &p.y {
                    Ok(e) => fmt_est(*e),
                    Err(e) => format!("failed: {e}"),
                },
            ]);
        }
    }
    t
}

fn plot(name: &str, title: &str, x: &str, y: &str, series: Vec<Series>) -> Plot {
    Plot {
        name: name.into(),
        title: title.into(),
        x_label: x.into(),
        y_label: y.into(),
        series,
    }
}

/// ⟨t⟩, s.
fn transit(r: &RunRecord) -> Result<Estimate, String> {
    observables::mean_transit(r)
}

/// ⟨t⟩* = ⟨t⟩/√(2D/g) (JSTAT).
fn transit_star(r: &RunRecord) -> Result<Estimate, String> {
    observables::mean_transit(r).map(|t| observables::t_star(t, BED_D))
}

/// V* = V_stat/√(2gD).
fn v_star(r: &RunRecord) -> Result<Estimate, String> {
    observables::v_stat(r).map(|v| observables::v_star(v, BED_D))
}

/// ⟨t⟩ of blob `k`'s particles (chapter 5 / JSTAT Fig 13 species), net of t_init, s: the
/// mean over the species' exited particles with its standard error.
pub fn species_transit(r: &RunRecord, k: usize) -> Result<Estimate, String> {
    let &(lo, hi) = r
        .blob_ids
        .get(k)
        .ok_or_else(|| format!("the run has {} blob(s), no blob {k}", r.blob_ids.len()))?;
    let mut pass: Vec<(u32, f64)> = r
        .obs
        .first_passage
        .iter()
        .filter(|p| p.id >= lo && p.id < hi)
        .map(|p| (p.id, p.time))
        .collect();
    pass.sort_by_key(|p| p.0);
    let times: Vec<f64> = r
        .obs
        .exits
        .iter()
        .filter(|e| e.id >= lo && e.id < hi)
        .filter_map(|e| {
            pass.binary_search_by_key(&e.id, |p| p.0)
                .ok()
                .map(|i| e.time - pass[i].1)
        })
        .collect();
    if times.len() < 2 {
        return Err(format!(
            "blob {k}: {} exit(s) with a passage at H_init",
            times.len()
        ));
    }
    let n = times.len() as f64;
    let m = times.iter().sum::<f64>() / n;
    let sd = (times.iter().map(|t| (t - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    Ok(Estimate::new(m, sd / n.sqrt()))
}

// ---------------------------------------------------------------------------------------
// Criteria of this family (beyond crate::criteria), each able to disagree.

/// No regime: no rise between consecutive points (x sorted). With dᵢ = yᵢ₊₁ − yᵢ and σᵢ its
/// error: disagrees if some dᵢ > Zσᵢ (a significant rise, the signature of a regime change);
/// agrees if every dᵢ + Zσᵢ ≤ `tol`·ȳ (any rise is bounded below `tol`); else inconclusive.
/// Needs 3 points.
pub fn no_rise(s: &Series, tol: f64) -> Outcome {
    let pts = match s.usable(3) {
        Ok(p) => p,
        Err(e) => return Outcome::inconclusive(format!("{}: {e}", s.label)),
    };
    let mean = pts.iter().map(|p| p.1.value).sum::<f64>() / pts.len() as f64;
    let mut worst: Option<(f64, f64, f64, f64)> = None; // (z, d, σ, x)
    let mut bounded = true;
    for w in pts.windows(2) {
        let d = w[1].1.value - w[0].1.value;
        let sd = (w[0].1.std_error.powi(2) + w[1].1.std_error.powi(2)).sqrt();
        let z = d / sd.max(f64::MIN_POSITIVE);
        if worst.is_none_or(|b| z > b.0) {
            worst = Some((z, d, sd, w[1].0));
        }
        if d + Z * sd > tol * mean.abs() {
            bounded = false;
        }
    }
    let Some((z, d, sd, x)) = worst else {
        return Outcome::inconclusive(format!("{}: no pairs", s.label));
    };
    let measured = format!(
        "{}: largest step up {} ± {} ({:+.1}σ, {:+.1} % of the mean) into x = {} ({} points)",
        s.label,
        fmt(d),
        fmt(sd),
        z,
        100.0 * d / mean.abs().max(f64::MIN_POSITIVE),
        fmt(x),
        pts.len()
    );
    let verdict = if z > Z {
        Verdict::Disagrees
    } else if bounded {
        Verdict::Agrees
    } else {
        Verdict::Inconclusive
    };
    Outcome::new(verdict, measured)
}

/// Words for [`no_rise`].
pub fn no_rise_criterion(tol: f64) -> String {
    format!(
        "no rise between consecutive points: disagrees if one rises beyond {Z}σ; agrees if every rise is below {:.0} % of the mean by {Z}σ",
        100.0 * tol
    )
}

/// `lo < hi`: agrees if hi − lo > Zσ, disagrees if lo − hi > Zσ, else inconclusive.
pub fn ordered(label: &str, lo: Result<Estimate, String>, hi: Result<Estimate, String>) -> Outcome {
    let (a, b) = match (lo, hi) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => return Outcome::inconclusive(format!("{label}: {e}")),
    };
    let d = b.value - a.value;
    let sd = (a.std_error.powi(2) + b.std_error.powi(2)).sqrt();
    let measured = format!(
        "{label}: {} against {} (difference {} ± {}, {:+.1}σ)",
        fmt_est(a),
        fmt_est(b),
        fmt(d),
        fmt(sd),
        d / sd.max(f64::MIN_POSITIVE)
    );
    let verdict = if !d.is_finite() || !sd.is_finite() {
        Verdict::Inconclusive
    } else if d > Z * sd {
        Verdict::Agrees
    } else if -d > Z * sd {
        Verdict::Disagrees
    } else {
        Verdict::Inconclusive
    };
    Outcome::new(verdict, measured)
}

/// Words for [`ordered`].
pub fn ordered_criterion(what: &str) -> String {
    format!("{what}, beyond {Z}σ of the difference (the reverse beyond {Z}σ disagrees)")
}

/// Weighted line slope of a series (≥ 3 points), or why not.
fn slope(s: &Series) -> Result<Estimate, String> {
    let pts = s.usable(3).map_err(|e| format!("{}: {e}", s.label))?;
    let f = criteria::poly_fit(&pts, 1).ok_or_else(|| format!("{}: singular fit", s.label))?;
    Ok(Estimate::new(f.coef[1], f.se(1)))
}

/// The two curves trend the same way (Figs 4.15 against 4.14, 4.23 against 4.22): each
/// weighted line slope beyond Zσ of the same sign agrees; both beyond Zσ of opposite signs
/// disagrees; otherwise inconclusive.
pub fn same_sign(a: &Series, b: &Series) -> Outcome {
    let (sa, sb) = match (slope(a), slope(b)) {
        (Ok(x), Ok(y)) => (x, y),
        (Err(e), _) | (_, Err(e)) => return Outcome::inconclusive(e),
    };
    let za = sa.value / sa.std_error.max(f64::MIN_POSITIVE);
    let zb = sb.value / sb.std_error.max(f64::MIN_POSITIVE);
    let measured = format!(
        "{}: slope {} ({:+.1}σ); {}: slope {} ({:+.1}σ)",
        a.label,
        fmt_est(sa),
        za,
        b.label,
        fmt_est(sb),
        zb
    );
    let verdict = if za.abs() > Z && zb.abs() > Z {
        if za.signum() == zb.signum() {
            Verdict::Agrees
        } else {
            Verdict::Disagrees
        }
    } else {
        Verdict::Inconclusive
    };
    Outcome::new(verdict, measured)
}

/// Words for [`same_sign`].
pub fn same_sign_criterion() -> String {
    format!(
        "both weighted line slopes beyond {Z}σ with the same sign (opposite signs, both beyond {Z}σ, disagree)"
    )
}

/// `steep` falls or rises more steeply than `gentle`: with δ = |b_steep| − |b_gentle| and σ its
/// error, agrees if δ > Zσ, disagrees if δ < −Zσ, else inconclusive (3 points per curve).
pub fn steeper(gentle: &Series, steep: &Series) -> Outcome {
    let (g, s) = match (slope(gentle), slope(steep)) {
        (Ok(x), Ok(y)) => (x, y),
        (Err(e), _) | (_, Err(e)) => return Outcome::inconclusive(e),
    };
    let d = s.value.abs() - g.value.abs();
    let sd = (g.std_error.powi(2) + s.std_error.powi(2)).sqrt();
    let measured = format!(
        "|slope| {}: {}, {}: {} (difference {} ± {}, {:+.1}σ)",
        gentle.label,
        fmt(g.value.abs()),
        steep.label,
        fmt(s.value.abs()),
        fmt(d),
        fmt(sd),
        d / sd.max(f64::MIN_POSITIVE)
    );
    let verdict = if d > Z * sd {
        Verdict::Agrees
    } else if d < -Z * sd {
        Verdict::Disagrees
    } else {
        Verdict::Inconclusive
    };
    Outcome::new(verdict, measured)
}

/// Every outcome agrees (one disagreement disagrees; otherwise inconclusive).
fn all_of(outcomes: Vec<Outcome>) -> Outcome {
    if outcomes.is_empty() {
        return Outcome::inconclusive("nothing to compare");
    }
    let v = Verdict::combine(outcomes.iter().map(|o| o.verdict));
    Outcome::new(
        v,
        outcomes
            .iter()
            .map(|o| format!("[{}] {}", o.verdict.word(), o.measured))
            .collect::<Vec<_>>()
            .join("; "),
    )
}

/// At least a fraction `frac` of the outcomes agree (JSTAT Fig 10: "at ≥ 7 of 8 D/d"): agrees
/// if ⌈frac·n⌉ agree; disagrees if more than n − ⌈frac·n⌉ disagree (the threshold is out of
/// reach); otherwise inconclusive.
pub fn at_least(frac: f64, outcomes: Vec<Outcome>) -> Outcome {
    let n = outcomes.len();
    if n == 0 {
        return Outcome::inconclusive("nothing to compare");
    }
    let need = (frac * n as f64 - 1e-9).ceil() as usize;
    let yes = outcomes
        .iter()
        .filter(|o| o.verdict == Verdict::Agrees)
        .count();
    let no = outcomes
        .iter()
        .filter(|o| o.verdict == Verdict::Disagrees)
        .count();
    let v = if yes >= need {
        Verdict::Agrees
    } else if no > n - need {
        Verdict::Disagrees
    } else {
        Verdict::Inconclusive
    };
    Outcome::new(
        v,
        format!(
            "{yes} of {n} agree, {no} disagree ({need} needed): {}",
            outcomes
                .iter()
                .map(|o| format!("[{}] {}", o.verdict.word(), o.measured))
                .collect::<Vec<_>>()
                .join("; ")
        ),
    )
}

// ---------------------------------------------------------------------------------------
// Sweeps of this family (beyond crate::sweeps).

/// (N_p, scene) of the MD N_p sweep M1 at D/d 10 ([`sweeps::m1_np`]; smoke: N 10, 20, 30).
fn m1_points(mode: &Mode) -> Vec<(f64, Percolation)> {
    match mode.size {
        Size::Smoke => [10, 20, 30]
            .iter()
            .map(|&n| {
                let p = sweeps::md(mode, n);
                (p.n_p(), p)
            })
            .collect(),
        _ => sweeps::m1_np(mode)
            .into_iter()
            .map(|np| (np, sweeps::md(mode, Percolation::n_for(np, 10.0))))
            .collect(),
    }
}

/// (N_p, scene) of an ED N_p sweep on `base(n)` at D/d `ratio` (smoke: N 10, 20, 30).
fn np_points(
    mode: &Mode,
    nps: &[f64],
    ratio: f64,
    base: impl Fn(usize) -> Percolation,
) -> Vec<(f64, Percolation)> {
    match mode.size {
        Size::Smoke => [10, 20, 30]
            .iter()
            .map(|&n| {
                let p = Percolation { ratio, ..base(n) };
                (p.n_p(), p)
            })
            .collect(),
        _ => nps
            .iter()
            .map(|&np| {
                (
                    np,
                    Percolation {
                        ratio,
                        ..base(Percolation::n_for(np, ratio))
                    },
                )
            })
            .collect(),
    }
}

fn h_label(h: f64) -> String {
    format!("H/D = {}", fmt_g(h))
}

fn judgement(
    (plan, results): (&Plan, &Results),
    checks: Vec<Check>,
    series: Vec<Series>,
    (x, y): (&str, &str),
    name: &str,
    title: &str,
    mut notes: Vec<String>,
) -> Judgement {
    notes.extend(leftover_note(plan, results));
    Judgement {
        checks,
        tables: vec![table_of(&series, x, y)],
        plots: vec![plot(name, title, x, y, series)],
        notes,
    }
}

/// ⟨t⟩ and V cover the particles that exited: say how many runs ended with particles trapped
/// or still inside, and the worst fraction.
fn leftover_note(plan: &Plan, results: &Results) -> Option<String> {
    let mut runs = 0;
    let mut with = 0;
    let mut worst = (0.0f64, String::new());
    for spec in plan.runs() {
        let Ok(r) = results.get(spec) else { continue };
        runs += 1;
        let left = r.summary.trapped + r.still_inside;
        if left > 0 {
            with += 1;
            let f = left as f64 / r.summary.released.max(1) as f64;
            if f > worst.0 {
                worst = (f, crate::campaign::describe(&spec.scene));
            }
        }
    }
    (with > 0).then(|| {
        format!(
            "{with} of {runs} finished runs ended with particles trapped or still inside (worst {:.1} %: {}); ⟨t⟩ and V_stat cover the exited particles",
            100.0 * worst.0,
            worst.1
        )
    })
}

/// Whether every run of each point finished (`Err`: the first failure), per point of
/// `series`.
fn statuses(plan: &Plan, results: &Results, series: &str) -> Vec<(f64, Result<(), String>)> {
    plan.series(series)
        .map(|p| {
            let r = p
                .runs
                .iter()
                .enumerate()
                .find_map(|(k, s)| results.get(s).err().map(|e| format!("seed {k}: {e}")));
            (p.x, r.map_or(Ok(()), Err))
        })
        .collect()
}

// ---------------------------------------------------------------------------------------
// Fig 4.11: ⟨t⟩(N_p), ED, several (tall) heights.

fn heights_4_11(mode: &Mode) -> Vec<f64> {
    mode.pick(vec![3.0, 5.0], vec![14.0, 43.0], vec![43.0, 86.0, 172.0])
}

fn plan_4_11(mode: &Mode) -> Plan {
    let heights = heights_4_11(mode);
    let mut plan = Plan {
        engine: "ED (event-driven hard spheres, TC)".into(),
        ..Plan::default()
    };
    for &h in &heights {
        // Quick: the H/D 14 curve is 4.12's sweep (shared); the tall one is cut to 3 points.
        let nps = match mode.size {
            Size::Quick if h > 14.0 => vec![5.0, 20.0, 60.0],
            _ => sweeps::e1_np(mode),
        };
        for (x, p) in np_points(mode, &nps, 10.0, |n| tall(sweeps::ed(mode, n), h)) {
            plan.points.push(point(h_label(h), x, p, mode));
        }
    }
    let full = Mode::of(Size::Full);
    plan.deviations.push(format!(
        "heights H/D {} are a choice: the thesis calls them 'très grande' without values (the plan's full set: {})",
        list(&heights),
        list(&heights_4_11(&full))
    ));
    if mode.size != Size::Full {
        plan.deviations.push(format!(
            "N_p per height: {} (full: {} at every height)",
            heights
                .iter()
                .map(|&h| format!("H/D {}: {}", fmt_g(h), list(&plan_xs(&plan, &h_label(h)))))
                .collect::<Vec<_>>()
                .join("; "),
            list(&sweeps::e1_np(&full))
        ));
    }
    plan
}

fn checks_4_11(series: &[Series]) -> Vec<Check> {
    let mut c = Vec::new();
    for s in series {
        c.push(Check::hard(
            format!("⟨t⟩ decreases with N_p at {}", s.label),
            criteria::trend_criterion(Direction::Decreasing, MIN_CHANGE),
            criteria::trend(s, Direction::Decreasing, MIN_CHANGE),
        ));
        c.push(Check::hard(
            format!("no flow regimes (no rise) at {}", s.label),
            no_rise_criterion(NO_RISE_TOL),
            no_rise(s, NO_RISE_TOL),
        ));
    }
    let mut order = Vec::new();
    for w in series.windows(2) {
        for x in xs(&w[0]) {
            if w[1]
                .points
                .iter()
                .any(|p| (p.x - x).abs() <= 1e-9 * x.max(1.0))
            {
                order.push(ordered(
                    &format!("N_p = {}: {} < {}", fmt(x), w[0].label, w[1].label),
                    at(&w[0], x),
                    at(&w[1], x),
                ));
            }
        }
    }
    if series.len() >= 2 {
        c.push(Check::hard(
            "⟨t⟩ is longer in the taller bed at every shared N_p",
            ordered_criterion("⟨t⟩(lower H) < ⟨t⟩(taller H) at every shared N_p"),
            all_of(order),
        ));
    }
    c
}

fn judge_4_11(_: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = collect(plan, results, transit);
    judgement(
        (plan, results),
        checks_4_11(&s),
        s,
        ("N_p", "⟨t⟩ (s)"),
        "fig4_11",
        "Fig 4.11: mean transit time against N_p, ED, several heights",
        Vec::new(),
    )
}

// ---------------------------------------------------------------------------------------
// Fig 4.12: ⟨t⟩(N_p), ED, H/D 14, and the event-driven limit.

/// 4.12's curve: the ED sweep at the mode's H/D (14 outside smoke).
fn main_4_12(mode: &Mode) -> String {
    h_label(sweeps::ed(mode, 1).h_over_d)
}
const BEYOND_4_12: &str = "beyond N_p = 175 (limit probe, not judged as a trend)";

fn plan_4_12(mode: &Mode) -> Plan {
    let mut plan = Plan {
        engine: "ED (event-driven hard spheres, TC)".into(),
        ..Plan::default()
    };
    for (x, p) in np_points(mode, &sweeps::e1_np(mode), 10.0, |n| sweeps::ed(mode, n)) {
        plan.points.push(point(main_4_12(mode), x, p, mode));
    }
    let beyond = mode.pick(vec![], vec![200.0], vec![200.0, 250.0, 300.0]);
    for np in beyond {
        let p = sweeps::ed(mode, Percolation::n_for(np, 10.0));
        plan.points.push(point(BEYOND_4_12, np, p, mode));
    }
    let rep = sweeps::ed(mode, 1000);
    plan.deviations = rep.deviations(14.0, None);
    if mode.size != Size::Full {
        plan.deviations.push(format!(
            "N_p ∈ {{{}}} (full: {})",
            list(&plan_xs(&plan, &main_4_12(mode))),
            list(&sweeps::e1_np(&Mode::of(Size::Full)))
        ));
    }
    plan
}

/// The thesis's ED ran up to N_p = 175 (l. 1663): agrees if every seed of the sweep's point at
/// N_p ≥ `limit` (the first such) finished; disagrees if one ran out of its event budget or
/// stalled; inconclusive on another failure or when the sweep stops short of `limit`.
pub fn limit_check(status: &[(f64, Result<(), String>)], limit: f64) -> Outcome {
    let mut v: Vec<&(f64, Result<(), String>)> = status.iter().collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    let Some((x, r)) = v
        .iter()
        .find(|p| p.0 >= limit * (1.0 - 1e-9))
        .map(|p| (p.0, &p.1))
    else {
        return Outcome::inconclusive(format!(
            "the sweep stops at N_p = {} (below {})",
            v.last().map_or("–".into(), |p| fmt(p.0)),
            fmt(limit)
        ));
    };
    match r {
        Ok(()) => Outcome::new(
            Verdict::Agrees,
            format!(
                "N_p = {}: every seed finished within its event budget",
                fmt(x)
            ),
        ),
        Err(e) if e.contains("event budget") || e.contains("stall") => {
            Outcome::new(Verdict::Disagrees, format!("N_p = {}: {e}", fmt(x)))
        }
        Err(e) => Outcome::inconclusive(format!("N_p = {}: {e}", fmt(x))),
    }
}

fn checks_4_12(main: &Series, status: &[(f64, Result<(), String>)]) -> Vec<Check> {
    vec![
        Check::hard(
            "⟨t⟩ decreases with N_p on [5, 100]",
            criteria::trend_criterion(Direction::Decreasing, MIN_CHANGE),
            criteria::trend(&main.range(0.0, 100.0), Direction::Decreasing, MIN_CHANGE),
        ),
        Check::hard(
            "no flow regimes (no rise) up to the largest N_p",
            no_rise_criterion(NO_RISE_TOL),
            no_rise(main, NO_RISE_TOL),
        ),
        Check::hard(
            "the event-driven engine runs up to N_p = 175",
            "every seed at N_p = 175 finishes within its event budget (30 000 events per particle); running out of it or stalling disagrees",
            limit_check(status, ED_LIMIT),
        ),
    ]
}

/// The largest N_p whose runs all finished, and the failures, as a note.
fn limit_note(status: &[(f64, Result<(), String>)]) -> String {
    let ok = status
        .iter()
        .filter(|p| p.1.is_ok())
        .map(|p| p.0)
        .fold(f64::NAN, f64::max);
    let failed: Vec<String> = status
        .iter()
        .filter_map(|p| {
            p.1.as_ref()
                .err()
                .map(|e| format!("N_p = {}: {e}", fmt(p.0)))
        })
        .collect();
    format!(
        "largest N_p whose runs all finished: {} (thesis limit {}; reaching further is not a failure){}",
        if ok.is_finite() {
            fmt(ok)
        } else {
            "none".into()
        },
        fmt(ED_LIMIT),
        if failed.is_empty() {
            String::new()
        } else {
            format!("; failed: {}", failed.join("; "))
        }
    )
}

fn judge_4_12(mode: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = collect(plan, results, transit);
    let main = main_4_12(mode);
    let mut status = statuses(plan, results, &main);
    status.extend(statuses(plan, results, BEYOND_4_12));
    judgement(
        (plan, results),
        checks_4_12(&get(&s, &main), &status),
        s,
        ("N_p", "⟨t⟩ (s)"),
        "fig4_12",
        "Fig 4.12: mean transit time against N_p, ED, H/D 14",
        vec![limit_note(&status)],
    )
}

// ---------------------------------------------------------------------------------------
// Fig 4.13: ⟨t⟩(N_p), MD, the three regimes.

const SERIES_4_13: &str = "D/d = 10";

fn plan_4_13(mode: &Mode) -> Plan {
    let mut plan = Plan {
        engine: "MD (soft spheres)".into(),
        ..Plan::default()
    };
    let pts = m1_points(mode);
    for (x, p) in &pts {
        plan.points.push(point(SERIES_4_13, *x, *p, mode));
    }
    let rep = sweeps::md(mode, 1000);
    plan.deviations = rep.deviations(14.0, None);
    if mode.size != Size::Full {
        plan.deviations.push(format!(
            "N_p ∈ {{{}}} (full: {})",
            list(&pts.iter().map(|p| p.0).collect::<Vec<_>>()),
            list(&sweeps::m1_np(&Mode::of(Size::Full)))
        ));
    }
    plan
}

/// 4.13's checks: each sub-claim is judged when the sweep has enough points in its range
/// (failed points count: they make the check inconclusive), and listed in the notes as
/// full-mode-only otherwise.
fn checks_4_13(s: &Series) -> (Vec<Check>, Vec<String>) {
    let mut c = Vec::new();
    let mut notes = Vec::new();
    let mut skip = |what: &str, n: usize, need: usize| {
        notes.push(format!(
            "{what}: not judged here ({n} point(s) in its range, {need} needed; the full sweep has them)"
        ))
    };
    c.push(Check::hard(
        "(i) ⟨t⟩ decreases on N_p ∈ [5, 40]",
        criteria::trend_criterion(Direction::Decreasing, MIN_CHANGE),
        criteria::trend(&s.range(0.0, 40.0), Direction::Decreasing, MIN_CHANGE),
    ));
    let n = count_in(s, 40.0, 75.0);
    if n >= 3 {
        c.push(Check::hard(
            "(ii) plateau on N_p ∈ [40, 75]",
            criteria::flat_criterion(0.05),
            criteria::flat(&s.range(40.0, 75.0), 0.05),
        ));
    } else {
        skip("(ii) plateau on [40, 75]", n, 3);
    }
    let n = count_in(s, 75.0, 200.0);
    if n >= 3 {
        c.push(Check::hard(
            "(iii) ⟨t⟩ increases on N_p ∈ [75, 200]",
            criteria::trend_criterion(Direction::Increasing, MIN_CHANGE),
            criteria::trend(&s.range(75.0, 200.0), Direction::Increasing, MIN_CHANGE),
        ));
    } else {
        let r = s.range(75.0, 200.0);
        let x = xs(&r);
        if let [a, b] = x[..] {
            c.push(Check::soft(
                format!(
                    "(iii) ⟨t⟩ increases on [75, 200]: two points only ({} and {}), reported",
                    fmt(a),
                    fmt(b)
                ),
                ordered_criterion("⟨t⟩ at the lower N_p < ⟨t⟩ at the higher"),
                ordered(&s.label, at(&r, a), at(&r, b)),
            ));
        }
        skip("(iii) rise on [75, 200] as a trend", n, 3);
    }
    let (early, late) = (count_in(s, 75.0, 180.0), count_in(s, 180.1, 1e9));
    if early >= 3 && late >= 3 {
        c.push(Check::hard(
            "(iv) ⟨t⟩ saturates above N_p ≈ 200",
            criteria::saturates_criterion(180.0, SAT_RATIO),
            criteria::saturates(&s.range(75.0, 1e9), Direction::Increasing, 180.0, SAT_RATIO),
        ));
    } else {
        skip("(iv) saturation above 200", early.min(late), 3);
    }
    let n = s.points.len();
    if n >= 8 {
        c.push(Check::hard(
            "regime boundaries N_p ≈ 40 / 75 / 200 (l. 1667)",
            format!(
                "breakpoints of a continuous 4-piece linear fit, each 95 % bootstrap interval ({BREAK_DRAWS} draws) within ×÷{REGIME_FACTOR} of 40, 75, 200 (issue 14); an interval entirely outside its band disagrees"
            ),
            criteria::breakpoints(s, &REGIMES, REGIME_FACTOR, BREAK_DRAWS),
        ));
    } else {
        skip("regime boundaries (piecewise fit)", n, 8);
    }
    let high = s.range(200.0, 1e9);
    let x = xs(&high);
    if x.len() >= 2 {
        let (a, b) = (x[x.len() - 2], x[x.len() - 1]);
        c.push(Check::soft(
            format!(
                "the slight dip near N_p = 275 ('manque de données', l. 1669): ⟨t⟩({}) < ⟨t⟩({})",
                fmt(b),
                fmt(a)
            ),
            ordered_criterion("⟨t⟩ at the last N_p below the one before"),
            ordered(&s.label, at(&high, b), at(&high, a)),
        ));
    }
    (c, notes)
}

fn judge_4_13(_: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = collect(plan, results, transit);
    let (checks, notes) = checks_4_13(&get(&s, SERIES_4_13));
    judgement(
        (plan, results),
        checks,
        s,
        ("N_p", "⟨t⟩ (s)"),
        "fig4_13",
        "Fig 4.13: mean transit time against N_p, MD, D/d 10",
        notes,
    )
}

// ---------------------------------------------------------------------------------------
// Figs 4.14–4.17: the size ratio D/d.

fn n_label(n: usize) -> String {
    format!("N = {n}")
}

fn md_label(n: usize) -> String {
    format!("MD N = {n}")
}

fn twin_label(n: usize) -> String {
    format!("ED twin N = {n}")
}

/// The ED D/d list of 4.14 and 4.20: quick adds D/d 8, 12 and 17 to the shared list so that
/// the saturation has three points on each side of D/d 12 (ED runs are cheap).
fn ed_ratios(mode: &Mode) -> Vec<f64> {
    match mode.size {
        Size::Quick => vec![7.0, 8.0, 10.0, 12.0, 14.0, 17.0, 20.0],
        _ => sweeps::ratios(mode),
    }
}

/// The N of the ED D/d sweep (the thesis: "différentes valeurs de N").
fn ed_ns_4_14(mode: &Mode) -> Vec<usize> {
    mode.pick(vec![30], vec![500, 1000], vec![500, 1000, 2000])
}

/// The split of the saturation check on D/d: [6.5, 12] against (12, 20].
const SPLIT_DD: f64 = 12.0;

fn plan_4_14(mode: &Mode) -> Plan {
    let mut plan = Plan {
        engine: "ED (event-driven hard spheres, TC)".into(),
        ..Plan::default()
    };
    for n in ed_ns_4_14(mode) {
        for r in ed_ratios(mode) {
            let p = Percolation {
                ratio: r,
                ..sweeps::ed(mode, n)
            };
            plan.points.push(point(n_label(n), r, p, mode));
        }
    }
    plan.deviations = sweeps::ed(mode, 1000).deviations(14.0, None);
    if mode.size != Size::Full {
        let full = Mode::of(Size::Full);
        plan.deviations.push(format!(
            "D/d ∈ {{{}}}, N ∈ {{{}}} (full: D/d {}; N 500, 1000, 2000)",
            list(&ed_ratios(mode)),
            ed_ns_4_14(mode)
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", "),
            list(&ed_ratios(&full))
        ));
    }
    plan
}

/// ⟨t⟩ falls with D/d and flattens (4.14, 4.15): per curve, a trend and, where the curve has
/// three points on each side of D/d 12, the saturation.
fn checks_dd_transit(series: &[Series], notes: &mut Vec<String>) -> Vec<Check> {
    let mut c = Vec::new();
    for s in series {
        c.push(Check::hard(
            format!("⟨t⟩ decreases with D/d at {}", s.label),
            criteria::trend_criterion(Direction::Decreasing, MIN_CHANGE),
            criteria::trend(s, Direction::Decreasing, MIN_CHANGE),
        ));
        let (early, late) = (
            count_in(s, 0.0, SPLIT_DD),
            count_in(s, SPLIT_DD + 1e-9, 1e9),
        );
        if early >= 3 && late >= 3 {
            c.push(Check::hard(
                format!(
                    "⟨t⟩ depends less and less on D/d above a threshold at {}",
                    s.label
                ),
                criteria::saturates_criterion(SPLIT_DD, SAT_RATIO),
                criteria::saturates(s, Direction::Decreasing, SPLIT_DD, SAT_RATIO),
            ));
        } else {
            notes.push(format!(
                "{}: the flattening is not judged here ({early} D/d ≤ {} and {late} above; 3 each needed)",
                s.label,
                fmt(SPLIT_DD)
            ));
        }
    }
    c
}

fn judge_4_14(_: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = collect(plan, results, transit);
    let mut notes = Vec::new();
    let checks = checks_dd_transit(&s, &mut notes);
    judgement(
        (plan, results),
        checks,
        s,
        ("D/d", "⟨t⟩ (s)"),
        "fig4_14",
        "Fig 4.14: mean transit time against D/d, ED",
        notes,
    )
}

/// The MD D/d sweep M3 (and, with `twins`, the ED twin of each scene).
fn m3_plan(mode: &Mode, twins: bool) -> Plan {
    let mut plan = Plan {
        engine: if twins {
            "MD (soft spheres); ED twins of the same scenes for the comparison".into()
        } else {
            "MD (soft spheres)".into()
        },
        ..Plan::default()
    };
    for n in sweeps::sweep_ns(mode) {
        for r in sweeps::ratios(mode) {
            let p = Percolation {
                ratio: r,
                ..sweeps::md(mode, n)
            };
            plan.points.push(point(md_label(n), r, p, mode));
            if twins {
                plan.points.push(point(twin_label(n), r, ed_twin(p), mode));
            }
        }
    }
    plan.deviations = sweeps::md(mode, 1000).deviations(14.0, None);
    if mode.size != Size::Full {
        let full = Mode::of(Size::Full);
        plan.deviations.push(format!(
            "D/d ∈ {{{}}}, N ∈ {{{}}} (full: D/d {}; N {})",
            list(&sweeps::ratios(mode)),
            sweeps::sweep_ns(mode)
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", "),
            list(&sweeps::ratios(&full)),
            sweeps::sweep_ns(&full)
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    if twins {
        plan.deviations.push(
            "the ED comparison curve is the event-driven twin of each MD scene (same bed, blob, height and seeds), not 4.14's runs"
                .into(),
        );
    }
    plan
}

fn plan_4_15(mode: &Mode) -> Plan {
    m3_plan(mode, true)
}

fn checks_4_15(series: &[Series], notes: &mut Vec<String>) -> Vec<Check> {
    let md: Vec<Series> = series
        .iter()
        .filter(|s| s.label.starts_with("MD"))
        .cloned()
        .collect();
    let mut c = checks_dd_transit(&md, notes);
    for s in &md {
        let twin = get(series, &s.label.replacen("MD", "ED twin", 1));
        c.push(Check::hard(
            format!("same trend as ED (4.14) at {}", s.label),
            same_sign_criterion(),
            same_sign(s, &twin),
        ));
    }
    c
}

fn judge_4_15(_: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = collect(plan, results, transit);
    let mut notes = Vec::new();
    let checks = checks_4_15(&s, &mut notes);
    judgement(
        (plan, results),
        checks,
        s,
        ("D/d", "⟨t⟩ (s)"),
        "fig4_15",
        "Fig 4.15: mean transit time against D/d, MD (ED twins beside)",
        notes,
    )
}

const MD_4_16: &str = "MD";
const ED_4_16: &str = "ED";
const MU0_4_16: &str = "MD μ = 0";

fn plan_4_16(mode: &Mode) -> Plan {
    let n = sweeps::sweep_ns(mode)[0];
    let mut plan = Plan {
        engine: "ED and MD on the same scenes (ED twins of the MD scenes), plus an MD μ = 0 twin at D/d 10".into(),
        ..Plan::default()
    };
    for r in sweeps::ratios(mode) {
        let p = Percolation {
            ratio: r,
            ..sweeps::md(mode, n)
        };
        plan.points.push(point(MD_4_16, r, p, mode));
        plan.points.push(point(ED_4_16, r, ed_twin(p), mode));
    }
    let mu0 = Percolation {
        mu: 0.0,
        ..sweeps::md(mode, n)
    };
    plan.points.push(point(MU0_4_16, 10.0, mu0, mode));
    plan.deviations = sweeps::md(mode, n).deviations(14.0, Some(1000));
    plan.deviations.push(
        "ED runs on the MD scenes (same bed, blob, height, seeds); the thesis does not say its two curves share scenes"
            .into(),
    );
    if mode.size != Size::Full {
        plan.deviations.push(format!(
            "D/d ∈ {{{}}} (full: {})",
            list(&sweeps::ratios(mode)),
            list(&sweeps::ratios(&Mode::of(Size::Full)))
        ));
    }
    plan
}

fn checks_4_16(series: &[Series], notes: &mut Vec<String>) -> Vec<Check> {
    let (md, ed, mu0) = (
        get(series, MD_4_16),
        get(series, ED_4_16),
        get(series, MU0_4_16),
    );
    let mut c = Vec::new();
    for s in [&ed, &md] {
        c.push(Check::hard(
            format!("V_stat increases with D/d ({})", s.label),
            criteria::trend_criterion(Direction::Increasing, MIN_CHANGE),
            criteria::trend(s, Direction::Increasing, MIN_CHANGE),
        ));
        let (early, late) = (
            count_in(s, 0.0, SPLIT_DD),
            count_in(s, SPLIT_DD + 1e-9, 1e9),
        );
        if early >= 3 && late >= 3 {
            c.push(Check::soft(
                format!("V_stat 'semble saturer' ({})", s.label),
                criteria::saturates_criterion(SPLIT_DD, SAT_RATIO),
                criteria::saturates(s, Direction::Increasing, SPLIT_DD, SAT_RATIO),
            ));
        } else {
            notes.push(format!(
                "{}: the saturation is not judged here ({early} D/d ≤ {} and {late} above)",
                s.label,
                fmt(SPLIT_DD)
            ));
        }
    }
    c.push(Check::hard(
        "the two engines give the same V_stat at D/d 10",
        format!(
            "|V_ED/V_MD − 1| + {Z}σ ≤ {:.0} % agrees, − {Z}σ > {:.0} % disagrees (plan)",
            100.0 * ENGINE_TOL,
            100.0 * ENGINE_TOL
        ),
        criteria::ratio_near_one(
            "V_ED / V_MD at D/d 10",
            at(&ed, 10.0),
            at(&md, 10.0),
            ENGINE_TOL,
        ),
    ));
    c.push(Check::soft(
        "ED against frictionless MD at D/d 10 (tamis's cross-check, not a thesis claim)",
        format!(
            "|V_ED/V_MD(μ = 0) − 1| within {:.0} % by {Z}σ (plan)",
            100.0 * MU0_TOL
        ),
        criteria::ratio_near_one(
            "V_ED / V_MD(μ = 0) at D/d 10",
            at(&ed, 10.0),
            at(&mu0, 10.0),
            MU0_TOL,
        ),
    ));
    let ratios: Vec<String> = xs(&md)
        .into_iter()
        .map(|x| match ratio_est(at(&ed, x), at(&md, x)) {
            Ok(r) => format!("D/d {}: {}", fmt(x), fmt_est(r)),
            Err(e) => format!("D/d {}: {e}", fmt(x)),
        })
        .collect();
    notes.push(format!("V_ED / V_MD per D/d: {}", ratios.join("; ")));
    c
}

fn judge_4_16(_: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = collect(plan, results, |r| {
        observables::v_stat(r).map(|v| Estimate::new(100.0 * v.value, 100.0 * v.std_error))
    });
    let mut notes = Vec::new();
    let checks = checks_4_16(&s, &mut notes);
    judgement(
        (plan, results),
        checks,
        s,
        ("D/d", "V_stat (cm/s)"),
        "fig4_16",
        "Fig 4.16: stationary velocity against D/d, ED and MD",
        notes,
    )
}

fn plan_4_17(mode: &Mode) -> Plan {
    m3_plan(mode, false)
}

fn checks_4_17(series: &[Series]) -> Vec<Check> {
    series
        .iter()
        .map(|s| {
            Check::hard(
                format!("⟨t⟩ quasi linear in (D/d)⁻³, increasing, at {}", s.label),
                criteria::linear_criterion(Direction::Increasing, QUASI_LINEAR),
                criteria::linear(
                    &s.map_x(|x| x.powi(-3)),
                    Direction::Increasing,
                    QUASI_LINEAR,
                ),
            )
        })
        .collect()
}

fn judge_4_17(_: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = collect(plan, results, transit);
    let checks = checks_4_17(&s);
    judgement(
        (plan, results),
        checks,
        s.iter().map(|s| s.map_x(|x| x.powi(-3))).collect(),
        ("(D/d)⁻³", "⟨t⟩ (s)"),
        "fig4_17",
        "Fig 4.17: mean transit time against (D/d)⁻³, MD",
        Vec::new(),
    )
}

// ---------------------------------------------------------------------------------------
// Figs 4.18–4.23: the restitution coefficients.

fn plan_4_18(mode: &Mode) -> Plan {
    let n = mode.pick(30, 2000, 2000);
    let mut plan = Plan {
        engine: "ED (event-driven hard spheres, TC)".into(),
        ..Plan::default()
    };
    for e in sweeps::e_pg_list(mode) {
        let p = Percolation {
            e_pg: e,
            ..sweeps::ed(mode, n)
        };
        plan.points.push(point(n_label(n), e, p, mode));
    }
    plan.deviations = sweeps::ed(mode, n).deviations(14.0, Some(2000));
    if mode.size != Size::Full {
        plan.deviations.push(format!(
            "e_pg ∈ {{{}}} (full: {})",
            list(&sweeps::e_pg_list(mode)),
            list(&sweeps::e_pg_list(&Mode::of(Size::Full)))
        ));
    }
    plan
}

fn checks_rising(series: &[Series], what: &str) -> Vec<Check> {
    series
        .iter()
        .map(|s| {
            Check::hard(
                format!("{what} at {}", s.label),
                criteria::trend_criterion(Direction::Increasing, MIN_CHANGE),
                criteria::trend(s, Direction::Increasing, MIN_CHANGE),
            )
        })
        .collect()
}

fn judge_4_18(_: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = collect(plan, results, transit);
    judgement(
        (plan, results),
        checks_rising(&s, "⟨t⟩ increases with e_pg"),
        s,
        ("e_pg", "⟨t⟩ (s)"),
        "fig4_18",
        "Fig 4.18: mean transit time against e_pg, ED, N 2000",
        Vec::new(),
    )
}

/// The MD e_pg sweep M4 at D/d 10 (with `twins`, the ED twin of each scene).
fn m4_plan(mode: &Mode, twins: bool) -> Plan {
    let mut plan = Plan {
        engine: if twins {
            "MD (soft spheres); ED twins of the same scenes for the comparison".into()
        } else {
            "MD (soft spheres)".into()
        },
        ..Plan::default()
    };
    for n in sweeps::sweep_ns(mode) {
        for e in sweeps::e_pg_list(mode) {
            let p = Percolation {
                e_pg: e,
                ..sweeps::md(mode, n)
            };
            plan.points.push(point(md_label(n), e, p, mode));
            if twins {
                plan.points.push(point(twin_label(n), e, ed_twin(p), mode));
            }
        }
    }
    plan.deviations = sweeps::md(mode, 1000).deviations(14.0, None);
    if mode.size != Size::Full {
        let full = Mode::of(Size::Full);
        plan.deviations.push(format!(
            "e_pg ∈ {{{}}}, N ∈ {{{}}} (full: e_pg {}; N {})",
            list(&sweeps::e_pg_list(mode)),
            sweeps::sweep_ns(mode)
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", "),
            list(&sweeps::e_pg_list(&full)),
            sweeps::sweep_ns(&full)
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    if twins {
        plan.deviations.push(
            "the ED comparison is the event-driven twin of each MD scene (same bed, blob, height and seeds), not 4.18's N 2000 runs"
                .into(),
        );
    }
    plan
}

fn plan_4_19(mode: &Mode) -> Plan {
    m4_plan(mode, true)
}

/// t(e_max)/t(e_min) of a curve.
fn end_ratio(s: &Series) -> Result<Estimate, String> {
    let x = xs(s);
    match (x.first(), x.last()) {
        (Some(&a), Some(&b)) if b > a => ratio_est(at(s, b), at(s, a)),
        _ => Err(format!("{}: fewer than two points", s.label)),
    }
}

fn checks_4_19(series: &[Series]) -> Vec<Check> {
    let md: Vec<Series> = series
        .iter()
        .filter(|s| s.label.starts_with("MD"))
        .cloned()
        .collect();
    let mut c = checks_rising(&md, "⟨t⟩ increases with e_pg");
    for s in &md {
        let twin = get(series, &s.label.replacen("MD", "ED twin", 1));
        c.push(Check::hard(
            format!("as in ED (4.18): t(e_pg max)/t(e_pg min) at {}", s.label),
            format!(
                "MD's ratio over ED's within {:.0} % by {Z}σ (plan); beyond it by {Z}σ disagrees",
                100.0 * EPG_RATIO_TOL
            ),
            criteria::ratio_near_one(
                &format!("[t(max)/t(min)]_MD / [t(max)/t(min)]_ED at {}", s.label),
                end_ratio(s),
                end_ratio(&twin),
                EPG_RATIO_TOL,
            ),
        ));
    }
    c
}

fn judge_4_19(_: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = collect(plan, results, transit);
    judgement(
        (plan, results),
        checks_4_19(&s),
        s,
        ("e_pg", "⟨t⟩ (s)"),
        "fig4_19",
        "Fig 4.19: mean transit time against e_pg, MD (ED twins beside)",
        Vec::new(),
    )
}

fn e_pg_4_20(mode: &Mode) -> Vec<f64> {
    match mode.size {
        Size::Smoke => sweeps::e_pg_list(mode),
        _ => vec![0.5, 0.7, 0.84, 0.95],
    }
}

fn e_label(e: f64) -> String {
    format!("e_pg = {}", fmt_g(e))
}

fn plan_4_20(mode: &Mode) -> Plan {
    let n = mode.pick(30, 1000, 1000);
    let mut plan = Plan {
        engine: "ED (event-driven hard spheres, TC)".into(),
        ..Plan::default()
    };
    for e in e_pg_4_20(mode) {
        for r in sweeps::ratios(mode) {
            let p = Percolation {
                e_pg: e,
                ratio: r,
                ..sweeps::ed(mode, n)
            };
            plan.points.push(point(e_label(e), r, p, mode));
        }
    }
    plan.deviations = sweeps::ed(mode, n).deviations(14.0, Some(1000));
    plan.deviations.push(
        "D/d is swept (the caption's 'D/d = 10' contradicts its own abscissa); e_pg ∈ {0.5, 0.7, 0.84, 0.95} is the plan's choice (the thesis's values are unstated)"
            .into(),
    );
    if mode.size != Size::Full {
        plan.deviations.push(format!(
            "D/d ∈ {{{}}} (full: {})",
            list(&sweeps::ratios(mode)),
            list(&sweeps::ratios(&Mode::of(Size::Full)))
        ));
    }
    plan
}

/// The curves against e_pg at each D/d (from the curves against D/d at each e_pg).
fn transpose(series: &[Series], prefix: &str) -> Vec<Series> {
    let mut ds: Vec<f64> = series.iter().flat_map(xs).collect();
    ds.sort_by(f64::total_cmp);
    ds.dedup();
    ds.into_iter()
        .map(|d| {
            let pts = series
                .iter()
                .filter_map(|s| {
                    let e: f64 = s.label.rsplit(' ').next()?.parse().ok()?;
                    Some(match at(s, d) {
                        Ok(v) => criteria::Point::ok(e, v),
                        Err(why) => criteria::Point::failed(e, why),
                    })
                })
                .collect();
            Series::new(format!("{prefix} {}", fmt_g(d)), pts)
        })
        .collect()
}

fn checks_4_20(series: &[Series]) -> Vec<Check> {
    let by_d = transpose(series, "D/d =");
    let mut c = checks_rising(&by_d, "⟨t⟩ increases with e_pg");
    // The spread S = (t(e_max) − t(e_min))/t(e_min) at the largest D/d against D/d 10.
    let spread = |s: &Series| {
        let x = xs(s);
        match (x.first(), x.last()) {
            (Some(&a), Some(&b)) if b > a => rel_diff(at(s, b), at(s, a)),
            _ => Err(format!("{}: fewer than two e_pg", s.label)),
        }
    };
    let ten = by_d.iter().find(|s| s.label == "D/d = 10");
    let top = by_d.last();
    if let (Some(ten), Some(top)) = (ten, top)
        && top.label != ten.label
    {
        c.push(Check::soft(
            format!(
                "the e_pg effect 'semble moins nette' near D/d 20 than near 10: S({}) < S(D/d = 10)",
                top.label
            ),
            ordered_criterion("S = (t(e_pg max) − t(e_pg min))/t(e_pg min) smaller at the largest D/d"),
            ordered("S", spread(top), spread(ten)),
        ));
    }
    c
}

fn judge_4_20(_: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = collect(plan, results, transit);
    judgement(
        (plan, results),
        checks_4_20(&s),
        s,
        ("D/d", "⟨t⟩ (s)"),
        "fig4_20",
        "Fig 4.20: mean transit time against D/d for several e_pg, ED, N 1000",
        Vec::new(),
    )
}

fn plan_4_21(mode: &Mode) -> Plan {
    m4_plan(mode, false)
}

/// (1 − e)^{1/4}.
fn quarter(e: f64) -> f64 {
    (1.0 - e).max(0.0).powf(0.25)
}

fn checks_4_21(series: &[Series]) -> Vec<Check> {
    series
        .iter()
        .map(|s| {
            Check::hard(
                format!("V* linear in (1 − e_pg)^¼, increasing, at {}", s.label),
                criteria::linear_criterion(Direction::Increasing, LINEAR),
                criteria::linear(&s.map_x(quarter), Direction::Increasing, LINEAR),
            )
        })
        .collect()
}

fn judge_4_21(_: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = collect(plan, results, v_star);
    let checks = checks_4_21(&s);
    judgement(
        (plan, results),
        checks,
        s.iter().map(|s| s.map_x(quarter)).collect(),
        ("(1 − e_pg)^¼", "V* = V_stat/√(2gD)"),
        "fig4_21",
        "Fig 4.21: dimensionless stationary velocity against (1 − e_pg)^¼, MD",
        Vec::new(),
    )
}

fn ns_4_22(mode: &Mode) -> Vec<usize> {
    mode.pick(vec![20, 40], vec![1000, 2000], vec![1000, 2000])
}

fn plan_4_22(mode: &Mode) -> Plan {
    let mut plan = Plan {
        engine: "ED (event-driven hard spheres, TC)".into(),
        ..Plan::default()
    };
    for n in ns_4_22(mode) {
        for e in sweeps::e_pp_list(mode) {
            let p = Percolation {
                e_pp: e,
                ..sweeps::ed(mode, n)
            };
            plan.points.push(point(n_label(n), e, p, mode));
        }
    }
    plan.deviations = sweeps::ed(mode, 1000).deviations(14.0, None);
    if mode.size != Size::Full {
        plan.deviations.push(format!(
            "e_pp ∈ {{{}}} (full: {})",
            list(&sweeps::e_pp_list(mode)),
            list(&sweeps::e_pp_list(&Mode::of(Size::Full)))
        ));
    }
    plan
}

fn checks_falling_v(series: &[Series]) -> Vec<Check> {
    series
        .iter()
        .map(|s| {
            Check::hard(
                format!("V* decreases with e_pp at {}", s.label),
                criteria::trend_criterion(Direction::Decreasing, MIN_CHANGE),
                criteria::trend(s, Direction::Decreasing, MIN_CHANGE),
            )
        })
        .collect()
}

fn checks_4_22(series: &[Series]) -> Vec<Check> {
    let mut c = checks_falling_v(series);
    if let [gentle, steep] = series {
        c.push(Check::hard(
            format!("the decrease is less pronounced at {} than at {}", gentle.label, steep.label),
            format!(
                "|weighted slope| larger at {} than at {} beyond {Z}σ of the difference (the reverse beyond {Z}σ disagrees)",
                steep.label, gentle.label
            ),
            steeper(gentle, steep),
        ));
    }
    c
}

fn judge_4_22(_: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = collect(plan, results, v_star);
    judgement(
        (plan, results),
        checks_4_22(&s),
        s,
        ("e_pp", "V* = V_stat/√(2gD)"),
        "fig4_22",
        "Fig 4.22: dimensionless stationary velocity against e_pp, ED",
        Vec::new(),
    )
}

fn plan_4_23(mode: &Mode) -> Plan {
    let mut plan = Plan {
        engine: "MD (soft spheres); ED twins of the same scenes for the comparison".into(),
        ..Plan::default()
    };
    for n in sweeps::sweep_ns(mode) {
        for e in sweeps::e_pp_list(mode) {
            let p = Percolation {
                e_pp: e,
                ..sweeps::md(mode, n)
            };
            plan.points.push(point(md_label(n), e, p, mode));
            plan.points.push(point(twin_label(n), e, ed_twin(p), mode));
        }
    }
    let ns = sweeps::sweep_ns(mode);
    let thesis_n = (!ns.contains(&2000)).then_some(2000);
    plan.deviations = sweeps::md(mode, ns[0]).deviations(14.0, thesis_n);
    if mode.size != Size::Full {
        plan.deviations.push(format!(
            "e_pp ∈ {{{}}} (full: {})",
            list(&sweeps::e_pp_list(mode)),
            list(&sweeps::e_pp_list(&Mode::of(Size::Full)))
        ));
    }
    plan.deviations.push(
        "the ED comparison is the event-driven twin of each MD scene (same bed, blob, height and seeds), not 4.22's runs"
            .into(),
    );
    plan
}

fn checks_4_23(series: &[Series]) -> Vec<Check> {
    let md: Vec<Series> = series
        .iter()
        .filter(|s| s.label.starts_with("MD"))
        .cloned()
        .collect();
    let mut c = checks_falling_v(&md);
    for s in &md {
        let twin = get(series, &s.label.replacen("MD", "ED twin", 1));
        c.push(Check::hard(
            format!("same trend as ED (4.22) at {}", s.label),
            same_sign_criterion(),
            same_sign(s, &twin),
        ));
    }
    c
}

fn judge_4_23(_: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = collect(plan, results, v_star);
    judgement(
        (plan, results),
        checks_4_23(&s),
        s,
        ("e_pp", "V* = V_stat/√(2gD)"),
        "fig4_23",
        "Fig 4.23: dimensionless stationary velocity against e_pp, MD (ED twins beside)",
        Vec::new(),
    )
}

// ---------------------------------------------------------------------------------------
// JSTAT (Annex A) Figs 9, 10, 13: event-driven, 5 % bed dispersion, normalised times.

/// J9's curves (D/d, H/D) and N_p lists per mode.
fn curves_j9(mode: &Mode) -> Vec<(f64, f64, Vec<f64>)> {
    let full = vec![
        5.0, 10.0, 20.0, 40.0, 60.0, 80.0, 100.0, 125.0, 150.0, 175.0,
    ];
    match mode.size {
        Size::Smoke => vec![(10.0, 3.0, vec![]), (8.0, 3.0, vec![])],
        Size::Quick => vec![
            (10.0, 14.0, vec![5.0, 20.0, 60.0, 120.0, 175.0]),
            (8.0, 14.0, vec![5.0, 20.0, 60.0, 120.0]),
        ],
        Size::Full => vec![
            (10.0, 14.0, full.clone()),
            (10.0, 86.0, full.clone()),
            (8.0, 14.0, full.clone()),
            (16.0, 14.0, full),
        ],
    }
}

fn j9_label(r: f64, h: f64) -> String {
    format!("D/d = {}, H/D = {}", fmt_g(r), fmt_g(h))
}

fn plan_j9(mode: &Mode) -> Plan {
    let mut plan = Plan {
        engine: "ED (event-driven hard spheres, TC)".into(),
        ..Plan::default()
    };
    for (r, h, nps) in curves_j9(mode) {
        for (x, p) in np_points(mode, &nps, r, |n| jstat(tall(sweeps::ed(mode, n), h))) {
            plan.points.push(point(j9_label(r, h), x, p, mode));
        }
    }
    plan.deviations.push(
        "(D/d, H/D) ∈ {(10, 14), (10, 86), (8, 14), (16, 14)} is the plan's choice: JSTAT's caption says 'different values of size ratios D/d and H/D' without them"
            .into(),
    );
    plan.deviations.push(
        "bed D = 16 mm in a 10 D × 10 D periodic base (JSTAT: 20 mm, a 70 D × 70 D box); times are made dimensionless, t* = t/√(2D/g)"
            .into(),
    );
    if mode.size == Size::Quick {
        plan.deviations.push(
            "quick: the curves (10, 14) with N_p {5, 20, 60, 120, 175} and (8, 14) with N_p {5, 20, 60, 120}; (10, 86) and (16, 14) run in full only"
                .into(),
        );
    }
    plan
}

fn checks_j9(series: &[Series]) -> Vec<Check> {
    let mut c = Vec::new();
    for s in series {
        c.push(Check::hard(
            format!("⟨t⟩* decreases with N_p on [5, 100] at {}", s.label),
            criteria::trend_criterion(Direction::Decreasing, MIN_CHANGE),
            criteria::trend(&s.range(0.0, 100.0), Direction::Decreasing, MIN_CHANGE),
        ));
        let x = xs(s);
        let top = x.iter().copied().rfind(|v| *v >= ED_LIMIT - 1e-9);
        let mid = x.iter().copied().rfind(|v| (115.0..=135.0).contains(v));
        if let (Some(a), Some(b)) = (mid, top) {
            c.push(Check::soft(
                format!(
                    "'seems to reach a constant value for N_p ≈ 140' at {}: ⟨t⟩*({}) ≈ ⟨t⟩*({}) (conflicts with 4.12's monotone decrease)",
                    s.label,
                    fmt(b),
                    fmt(a)
                ),
                format!(
                    "|ratio − 1| within {:.0} % by {Z}σ (plan)",
                    100.0 * LEVEL_TOL
                ),
                criteria::ratio_near_one(&s.label, at(s, b), at(s, a), LEVEL_TOL),
            ));
        }
    }
    c
}

fn judge_j9(_: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = collect(plan, results, transit_star);
    judgement(
        (plan, results),
        checks_j9(&s),
        s,
        ("N_p", "⟨t⟩* = ⟨t⟩/√(2D/g)"),
        "figJ9",
        "JSTAT Fig 9: normalised mean transit time against N_p, ED",
        Vec::new(),
    )
}

fn ratios_j10(mode: &Mode) -> Vec<f64> {
    mode.pick(
        vec![7.0, 10.0, 14.0],
        vec![7.0, 10.0, 16.0],
        vec![6.5, 7.0, 8.0, 10.0, 12.0, 14.0, 16.0, 20.0],
    )
}

/// JSTAT's three restitution coefficients (unstated; the plan's choice), e_pg = e_pp = e.
const E_J10: [f64; 3] = [0.5, 0.7, 0.9];

fn h_j10(mode: &Mode) -> f64 {
    mode.pick(3.0, 43.0, 172.0)
}

fn plan_j10(mode: &Mode) -> Plan {
    let n = mode.pick(20, 1000, 1000);
    let h = h_j10(mode);
    let mut plan = Plan {
        engine: "ED (event-driven hard spheres, TC)".into(),
        ..Plan::default()
    };
    for e in E_J10 {
        for r in ratios_j10(mode) {
            let p = jstat(tall(
                Percolation {
                    ratio: r,
                    e_pg: e,
                    e_pp: e,
                    ..sweeps::ed(mode, n)
                },
                h,
            ));
            plan.points.push(point(format!("e = {e}"), r, p, mode));
        }
    }
    plan.deviations.push(
        "JSTAT's single restitution e is applied to both e_pg and e_pp; its three values are unstated (0.5, 0.7, 0.9 chosen)"
            .into(),
    );
    plan.deviations.push(
        "bed D = 16 mm in a 10 D × 10 D periodic base (JSTAT: 20 mm, a 70 D × 70 D box); t* = t/√(2D/g)"
            .into(),
    );
    if mode.size != Size::Full {
        plan.deviations.push(format!(
            "H/D = {} (JSTAT 172); D/d ∈ {{{}}} (full: {})",
            fmt_g(h),
            list(&ratios_j10(mode)),
            list(&ratios_j10(&Mode::of(Size::Full)))
        ));
    }
    plan
}

/// The e of a J10 curve's label "e = 0.5".
fn checks_j10(series: &[Series]) -> Vec<Check> {
    let mut c = Vec::new();
    for s in series {
        c.push(Check::hard(
            format!("⟨t⟩* decreases with D/d at {}", s.label),
            criteria::trend_criterion(Direction::Decreasing, MIN_CHANGE),
            criteria::trend(s, Direction::Decreasing, MIN_CHANGE),
        ));
    }
    let by_d = transpose(series, "D/d =");
    c.push(Check::hard(
        "⟨t⟩* increases with e (at ≥ 7 of 8 D/d)",
        format!(
            "per D/d, {}; at least 7/8 of the D/d agree (disagrees when that is out of reach)",
            criteria::trend_criterion(Direction::Increasing, MIN_CHANGE)
        ),
        at_least(
            7.0 / 8.0,
            by_d.iter()
                .map(|s| criteria::trend(s, Direction::Increasing, MIN_CHANGE))
                .collect(),
        ),
    ));
    c
}

fn judge_j10(_: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let s = collect(plan, results, transit_star);
    judgement(
        (plan, results),
        checks_j10(&s),
        s,
        ("D/d", "⟨t⟩* = ⟨t⟩/√(2D/g)"),
        "figJ10",
        "JSTAT Fig 10: normalised mean transit time against D/d for three e, ED, N 1000",
        Vec::new(),
    )
}

const BI_J13: &str = "bidisperse 600 + 600: the d₂ species";
const MONO_J13: &str = "mono 1200 of d₂";

fn ratios_j13(mode: &Mode) -> Vec<f64> {
    mode.pick(
        vec![10.0, 13.0, 16.0],
        vec![10.0, 13.0, 16.0],
        vec![8.5, 10.0, 12.0, 14.0, 16.0, 18.0, 20.0],
    )
}

fn plan_j13(mode: &Mode) -> Plan {
    let half = mode.pick(10, 600, 600);
    let h = h_j10(mode);
    let mut plan = Plan {
        engine: "ED (event-driven hard spheres, TC)".into(),
        ..Plan::default()
    };
    for r2 in ratios_j13(mode) {
        let base = jstat(tall(sweeps::ed(mode, half), h));
        let bi = Percolation {
            ratio: r2 / J13_SIZE_RATIO,
            second: Some(SecondBlob {
                size_ratio: J13_SIZE_RATIO,
                l_sep_over_d: 0.0,
                n2: half,
            }),
            ..base
        };
        let mono = Percolation {
            ratio: r2,
            n: 2 * half,
            ..base
        };
        plan.points.push(point(BI_J13, r2, bi, mode));
        plan.points.push(point(MONO_J13, r2, mono, mode));
    }
    plan.deviations.push(
        "the 600 d₁ + 600 d₂ are two single-size blobs side by side along x with no gap (l_sep = 0), not one mixed pile: a tamis blob has one diameter (BlobSpec)"
            .into(),
    );
    plan.deviations.push(
        "the mono reference is 1200 particles of d₂ (JSTAT's text: 'a set of 1200 particles made only with this size'; its caption says d₁)"
            .into(),
    );
    plan.deviations.push(format!(
        "H/D = {} (unstated in JSTAT; the plan takes Fig 10's 172); bed D = 16 mm, 10 D × 10 D base; t* = t/√(2D/g)",
        fmt_g(h)
    ));
    if mode.size != Size::Full {
        plan.deviations.push(format!(
            "D/d₂ ∈ {{{}}} (full: {})",
            list(&ratios_j13(mode)),
            list(&ratios_j13(&Mode::of(Size::Full)))
        ));
    }
    plan
}

fn checks_j13(series: &[Series]) -> Vec<Check> {
    let (bi, mono) = (get(series, BI_J13), get(series, MONO_J13));
    let mut c = Vec::new();
    for s in [&bi, &mono] {
        c.push(Check::hard(
            format!("⟨t⟩* decreases with D/d₂ ({})", s.label),
            criteria::trend_criterion(Direction::Decreasing, MIN_CHANGE),
            criteria::trend(s, Direction::Decreasing, MIN_CHANGE),
        ));
    }
    c.push(Check::hard(
        "the d₂ particles behave almost like a mono-size set of 1200 d₂",
        format!(
            "at every D/d₂, |t_bi/t_mono − 1| within {:.0} % by {Z}σ (plan); beyond it by {Z}σ disagrees",
            100.0 * J13_TOL
        ),
        all_of(
            xs(&bi)
                .into_iter()
                .map(|x| {
                    criteria::ratio_near_one(
                        &format!("D/d₂ = {}", fmt(x)),
                        at(&bi, x),
                        at(&mono, x),
                        J13_TOL,
                    )
                })
                .collect(),
        ),
    ));
    c
}

fn judge_j13(_: &Mode, plan: &Plan, results: &Results) -> Judgement {
    // The bidisperse runs' d₂ species is their second blob.
    let mut s = Vec::new();
    for label in [BI_J13, MONO_J13] {
        let pts = plan
            .series(label)
            .map(|p| {
                observables::point(p, results, |r| {
                    let t = if label == BI_J13 {
                        species_transit(r, 1)
                    } else {
                        transit(r)
                    };
                    t.map(|t| observables::t_star(t, BED_D))
                })
            })
            .collect();
        s.push(Series::new(label, pts));
    }
    judgement(
        (plan, results),
        checks_j13(&s),
        s,
        ("D/d₂", "⟨t⟩* of the d₂ particles"),
        "figJ13",
        "JSTAT Fig 13: normalised mean transit time of the small species against D/d₂, ED",
        Vec::new(),
    )
}

/// The family's registry entries.
pub static FIGURES: &[FigureSpec] = &[
    FigureSpec {
        id: "4.11",
        title: "⟨t⟩ against N_p, ED, several heights",
        claim: "« le temps moyen de transit décroît avec le paramètre N_p et [...] il n'est pas possible, contrairement au cas expérimental, de distinguer plusieurs régimes d'écoulements » — the mean transit time decreases with N_p, and unlike the experiment no flow regimes can be told apart (tall beds, event-driven).",
        source: "§4.3.1, Fig 4.11 (caption l. 1655; text l. 1660)",
        thesis_engine: ThesisEngine::Ed,
        criteria: "Per height: ⟨t⟩ falls with N_p (weighted slope beyond 2σ; a change below 3 % over the range beyond 2σ disagrees); no rise between consecutive points (a rise beyond 2σ disagrees; agrees when every rise is below 5 % of the mean by 2σ). Across heights: ⟨t⟩ longer in the taller bed at every shared N_p, beyond 2σ.",
        plan: plan_4_11,
        judge: judge_4_11,
    },
    FigureSpec {
        id: "4.12",
        title: "⟨t⟩ against N_p, ED, H/D 14, and the ED limit",
        claim: "« Comme sur la figure 4.11, on n'observe pas sur la figure 4.12 plusieurs régimes d'écoulements. Cependant, pour des raisons propres à la méthode Event-Driven il n'a pas été possible de poursuivre cette étude [...] pour des valeurs de N_p supérieures à 175. » — as in 4.11, no flow regimes at H/D 14; the event-driven method could not go beyond N_p = 175.",
        source: "§4.3.1, Fig 4.12 (caption l. 1658; text l. 1662–1663)",
        thesis_engine: ThesisEngine::Ed,
        criteria: "⟨t⟩ falls on N_p ∈ [5, 100] (weighted slope beyond 2σ, a change below 3 % beyond 2σ disagrees); no rise between consecutive points up to the largest N_p (as 4.11); the N_p = 175 runs finish within the event budget (running out or stalling disagrees). The largest N_p that ran is reported; going past 175 is not a failure.",
        plan: plan_4_12,
        judge: judge_4_12,
    },
    FigureSpec {
        id: "4.13",
        title: "⟨t⟩ against N_p, MD: three regimes",
        claim: "« les trois régimes d'écoulement mis en évidence expérimentalement sont également observés. [...] Ce second régime est observable entre N_p ≈ 40 et N_p ≈ 75. Lorsque N_p dépasse la valeur de 75, on observe que le temps moyen de transit augmente [...]. Lorsque la valeur de N_p dépasse 200, on observe alors une saturation [...]. La légère diminution [...] pour N_p = 275 provient d'un manque de données » — the three experimental regimes appear in MD: ⟨t⟩ falls below N_p ≈ 40, is flat from 40 to 75, rises above 75 and saturates above 200; the slight dip at 275 comes from poor statistics.",
        source: "§4.3.1, Fig 4.13 (caption l. 1665; text l. 1667–1669)",
        thesis_engine: ThesisEngine::Md,
        criteria: "(i) falls on [5, 40] (slope beyond 2σ, a change below 3 % beyond 2σ disagrees); (ii) flat within 5 % on [40, 75]; (iii) rises on [75, 200] (as (i)); (iv) saturates: |slope on N_p > 180| ≤ 0.3 × slope on [75, 180], by 2σ; the breakpoints of a continuous 4-piece linear fit within ×÷1.5 of 40 / 75 / 200 (95 % bootstrap intervals; issue 14). Each is judged only where the sweep has the points (3 per range, 8 for the fit; quick has (i) only, with (iii) on two points reported); soft: the dip near 275.",
        plan: plan_4_13,
        judge: judge_4_13,
    },
    FigureSpec {
        id: "4.14",
        title: "⟨t⟩ against D/d, ED, several N",
        claim: "« Plus les particules sont petites, plus elles atteignent rapidement le bas du milieu poreux. » and « sur les figures 4.14 et 4.15 le temps moyen de transit est de moins en moins dépendant du rapport D/d quand celui-ci dépasse un certain seuil » — the smaller the particles, the sooner they reach the bottom; above a threshold ⟨t⟩ depends less and less on D/d.",
        source: "§4.3.2, Fig 4.14 (caption l. 1676; text l. 1678, 1686)",
        thesis_engine: ThesisEngine::Ed,
        criteria: "Per N: ⟨t⟩ falls with D/d (weighted slope beyond 2σ; a change below 3 % beyond 2σ disagrees); it flattens: |slope for D/d > 12| ≤ 0.3 × slope for D/d ≤ 12, by 2σ either way (3 points per side; quick adds D/d 8, 12, 17 to have them).",
        plan: plan_4_14,
        judge: judge_4_14,
    },
    FigureSpec {
        id: "4.15",
        title: "⟨t⟩ against D/d, MD, several N",
        claim: "« Quelle que soit la technique utilisée, la similitude des résultats entre les courbes 4.14 et 4.15 montre que le comportement est assez général. Plus les particules sont petites, plus elles atteignent rapidement le bas du milieu poreux. » — whichever technique, 4.14 (ED) and 4.15 (MD) are alike: smaller particles reach the bottom sooner.",
        source: "§4.3.2, Fig 4.15 (caption l. 1681; text l. 1678, 1686)",
        thesis_engine: ThesisEngine::Md,
        criteria: "Per N: as 4.14 (falls; flattens where 3 D/d lie on each side of 12, i.e. full mode); and the same trend as ED: the weighted slopes of MD and of the ED twins of the same scenes both beyond 2σ with the same sign (opposite signs, both beyond 2σ, disagree).",
        plan: plan_4_15,
        judge: judge_4_15,
    },
    FigureSpec {
        id: "4.16",
        title: "V_stat against D/d, ED and MD",
        claim: "« la vitesse obtenue dans l'état stationnaire augmente avec le rapport de taille D/d et semble saturer » (Fig 4.16, 'par les deux techniques de simulations') — the stationary velocity rises with D/d and seems to saturate, with both techniques.",
        source: "§4.3.2, Fig 4.16 (caption l. 1684; text l. 1678)",
        thesis_engine: ThesisEngine::Both,
        criteria: "For each engine: V_stat rises with D/d (weighted slope beyond 2σ; a change below 3 % beyond 2σ disagrees); soft ('semble'): saturation, |slope above D/d 12| ≤ 0.3 × slope below, by 2σ. Hard: |V_ED/V_MD − 1| ≤ 25 % at D/d 10 by 2σ (plan), ED running the MD scenes. Soft: ED against an MD μ = 0 twin within 10 % (tamis's cross-check).",
        plan: plan_4_16,
        judge: judge_4_16,
    },
    FigureSpec {
        id: "4.17",
        title: "⟨t⟩ against (D/d)⁻³, MD",
        claim: "« Nous pouvons constater que le temps moyen de transit augmente de manière quasi linéaire lorsque l'encombrement augmente. » — ⟨t⟩ rises almost linearly with the crowding (D/d)⁻³.",
        source: "§4.3.2, Fig 4.17 (caption l. 1689; text l. 1686)",
        thesis_engine: ThesisEngine::Md,
        criteria: "Per N, ⟨t⟩ against (D/d)⁻³: weighted line slope > 0 beyond 2σ, tested against a quadratic term: disagrees if the x² coefficient is beyond 2σ and carries more than 15 % of the change over the range ('quasi linéaire'; a judgement: y = x² on [0, 1] carries 25 %). 4 points at least.",
        plan: plan_4_17,
        judge: judge_4_17,
    },
    FigureSpec {
        id: "4.18",
        title: "⟨t⟩ against e_pg, ED, N 2000",
        claim: "« Lorsque le coefficient de restitution e_pg [...] augmente, le temps moyen de transit du paquet de particules augmente. » — ⟨t⟩ rises with e_pg (event-driven, N = 2000).",
        source: "§4.3.3, Fig 4.18 (caption l. 1700; text l. 1697, 1705)",
        thesis_engine: ThesisEngine::Ed,
        criteria: "⟨t⟩ rises with e_pg: weighted slope beyond 2σ; a change below 3 % over the range beyond 2σ disagrees.",
        plan: plan_4_18,
        judge: judge_4_18,
    },
    FigureSpec {
        id: "4.19",
        title: "⟨t⟩ against e_pg, MD, several N",
        claim: "« Les figures 4.18 et 4.19 montrent que les résultats sont similaires quelle que soit la technique de simulation utilisée. » — MD gives the same rise of ⟨t⟩ with e_pg as ED.",
        source: "§4.3.3, Fig 4.19 (caption l. 1703; text l. 1697, 1705)",
        thesis_engine: ThesisEngine::Md,
        criteria: "Per N: ⟨t⟩ rises with e_pg (as 4.18); and t(e_pg max)/t(e_pg min) of MD within ±25 % of the same ratio from the ED twins of the same scenes, by 2σ (plan).",
        plan: plan_4_19,
        judge: judge_4_19,
    },
    FigureSpec {
        id: "4.20",
        title: "⟨t⟩ against D/d for several e_pg, ED, N 1000",
        claim: "« l'augmentation du temps moyen de transit avec e_pg semble moins nette pour les valeurs de D/d proche de 20 que pour les rapports de tailles de l'ordre de 10 » — ⟨t⟩ rises with e_pg at every D/d; the rise seems less clear near D/d 20 than near 10.",
        source: "§4.3.3, Fig 4.20 (caption l. 1708; text l. 1710)",
        thesis_engine: ThesisEngine::Ed,
        criteria: "At every D/d, ⟨t⟩ rises with e_pg (weighted slope beyond 2σ; a change below 3 % beyond 2σ disagrees). Soft ('semble'): the spread S = (t(0.95) − t(0.5))/t(0.5) is smaller at the largest D/d than at D/d 10, beyond 2σ.",
        plan: plan_4_20,
        judge: judge_4_20,
    },
    FigureSpec {
        id: "4.21",
        title: "V* against (1 − e_pg)^¼, MD",
        claim: "« La figure 4.21 montre l'évolution de la vitesse mesurée dans l'état stationnaire en fonction de (1 − e_pg)^{1/4}. On constate alors que l'évolution est linéaire. » — V_stat is linear in (1 − e_pg)^¼, as Wilkinson and Edwards found for one particle.",
        source: "§4.3.3, Fig 4.21 (caption l. 1717; text l. 1710)",
        thesis_engine: ThesisEngine::Md,
        criteria: "Per N, V* = V_stat/√(2gD) against (1 − e_pg)^¼: weighted line slope > 0 beyond 2σ (intercept free), tested against a quadratic term: disagrees if the x² coefficient is beyond 2σ and carries more than 10 % of the change ('linéaire'; a judgement). 4 points at least.",
        plan: plan_4_21,
        judge: judge_4_21,
    },
    FigureSpec {
        id: "4.22",
        title: "V* against e_pp, ED, N 1000 and 2000",
        claim: "« plus le coefficient de restitution e_pp est grand, plus la vitesse moyenne de percolation mesurée dans l'état stationnaire diminue [...] la décroissance [...] avec e_pp est moins prononcée pour N = 1000 que pour N = 2000 » — V_stat falls with e_pp, less steeply at N = 1000 than at N = 2000.",
        source: "§4.3.3, Fig 4.22 (caption l. 1720; text l. 1714, 1725)",
        thesis_engine: ThesisEngine::Ed,
        criteria: "Per N: V* falls with e_pp (weighted slope beyond 2σ; a change below 3 % beyond 2σ disagrees). |slope| larger at N 2000 than at N 1000 beyond 2σ of the difference (the reverse beyond 2σ disagrees).",
        plan: plan_4_22,
        judge: judge_4_22,
    },
    FigureSpec {
        id: "4.23",
        title: "V* against e_pp, MD, N 2000",
        claim: "« Les figures 4.22 et 4.23 montrent que plus le coefficient de restitution e_pp est grand, plus la vitesse moyenne de percolation mesurée dans l'état stationnaire diminue. » — in MD as in ED, V_stat falls with e_pp.",
        source: "§4.3.3, Fig 4.23 (caption l. 1723; text l. 1714)",
        thesis_engine: ThesisEngine::Md,
        criteria: "Per N: V* falls with e_pp (as 4.22); and the same trend as the ED twins of the same scenes (both slopes beyond 2σ with the same sign; opposite signs disagree).",
        plan: plan_4_23,
        judge: judge_4_23,
    },
    FigureSpec {
        id: "J9",
        title: "JSTAT Fig 9: ⟨t⟩* against N_p, ED",
        claim: "« As we can observe in figure 9, the mean transit time decreases with N_p and seems to reach a constant value for N_p ≈ 140. »",
        source: "Annex A (JSTAT) §5.2, Fig 9 (text l. 2131; caption l. 2140)",
        thesis_engine: ThesisEngine::Ed,
        criteria: "Per curve: ⟨t⟩* falls on N_p ∈ [5, 100] (weighted slope beyond 2σ; a change below 3 % beyond 2σ disagrees). Soft ('seems', and it conflicts with 4.12): levelling, ⟨t⟩*(175) within 5 % of ⟨t⟩*(125) by 2σ (plan).",
        plan: plan_j9,
        judge: judge_j9,
    },
    FigureSpec {
        id: "J10",
        title: "JSTAT Fig 10: ⟨t⟩* against D/d for three e, ED, N 1000, H/D 172",
        claim: "« Figure 10 demonstrates that the mean transit time decreases with D/d. » and « Figure 10 shows also that the mean transit time increases with e »",
        source: "Annex A (JSTAT) §5.2, Fig 10 (text l. 2133, 2135; caption l. 2143)",
        thesis_engine: ThesisEngine::Ed,
        criteria: "Per e: ⟨t⟩* falls with D/d (weighted slope beyond 2σ; a change below 3 % beyond 2σ disagrees). Per D/d, ⟨t⟩* rises with e (same test), at ≥ 7/8 of the D/d (plan: 7 of 8); disagrees when that count is out of reach.",
        plan: plan_j10,
        judge: judge_j10,
    },
    FigureSpec {
        id: "J13",
        title: "JSTAT Fig 13: bidisperse 600 + 600 against mono 1200, ED",
        claim: "« Figure 13 shows that particles of diameter d_2 behave almost like a set of 1200 particles made only with this size. The smallest particles do not see the influence of intermediate ones. »",
        source: "Annex A (JSTAT) §5.3, Fig 13 (text l. 2157–2159; caption l. 2164)",
        thesis_engine: ThesisEngine::Ed,
        criteria: "At every D/d₂: ⟨t⟩* of the d₂ species within 10 % of the mono-d₂ set's by 2σ (plan; beyond it by 2σ disagrees). Both curves fall with D/d₂ (weighted slope beyond 2σ; a change below 3 % beyond 2σ disagrees).",
        plan: plan_j13,
        judge: judge_j13,
    },
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::Campaign;
    use crate::registry::evaluate;
    use crate::verdict::Weight;

    #[test]
    fn every_figure_plans_runs_and_judges_in_smoke_mode() {
        let figs: Vec<&FigureSpec> = FIGURES.iter().collect();
        let ids: Vec<&str> = figs.iter().map(|f| f.id).collect();
        assert_eq!(
            ids,
            [
                "4.11", "4.12", "4.13", "4.14", "4.15", "4.16", "4.17", "4.18", "4.19", "4.20",
                "4.21", "4.22", "4.23", "J9", "J10", "J13"
            ]
        );
        let t = std::time::Instant::now();
        let mut results = Results::default();
        let out = evaluate(
            &figs,
            &Mode::of(Size::Smoke),
            &Campaign::in_memory(1),
            &mut results,
        )
        .expect("in memory");
        let wall: f64 = results.records().map(|r| r.wall_s).sum();
        eprintln!(
            "smoke: {} runs, engine wall {wall:.1} s, total {:.1} s",
            results.len(),
            t.elapsed().as_secs_f64()
        );
        for r in &out {
            assert_eq!(r.failed_runs, 0, "{}: {:?}", r.id, r.judgement.tables);
            assert_ne!(r.verdict, Verdict::NotAttempted, "{}", r.id);
            assert!(r.runs > 0, "{}", r.id);
            assert!(
                r.judgement.checks.iter().any(|c| c.weight == Weight::Hard),
                "{}: no hard check",
                r.id
            );
            assert_eq!(r.judgement.plots.len(), 1, "{}", r.id);
            assert!(!r.judgement.tables[0].rows.is_empty(), "{}", r.id);
            assert!(!r.engine.is_empty() && !r.claim.is_empty() && !r.source.is_empty());
        }
    }

    #[test]
    fn quick_and_full_plans_share_the_campaign_runs() {
        use std::collections::BTreeSet;
        for size in [Size::Quick, Size::Full] {
            let m = Mode::of(size);
            let plans: Vec<(&str, Plan)> = FIGURES.iter().map(|f| (f.id, (f.plan)(&m))).collect();
            let keys = |id: &str| -> BTreeSet<crate::campaign::RunKey> {
                plans
                    .iter()
                    .find(|p| p.0 == id)
                    .map(|p| p.1.runs().map(|r| r.key()).collect())
                    .unwrap_or_default()
            };
            for (id, p) in &plans {
                assert!(p.not_attempted.is_none(), "{id}");
                assert!(!p.engine.is_empty(), "{id}");
                assert!(p.runs().count() > 0, "{id}");
                if size == Size::Quick {
                    assert!(!p.deviations.is_empty(), "{id}: quick deviates somewhere");
                }
            }
            // 4.13 is M1: the shared sweep's scenes, seed for seed.
            let m1: BTreeSet<_> = sweeps::m1_np(&m)
                .iter()
                .flat_map(|&np| sweeps::at_seeds(sweeps::md(&m, Percolation::n_for(np, 10.0)), &m))
                .map(|r| r.key())
                .collect();
            assert_eq!(keys("4.13"), m1);
            // 4.17 and 4.21 are subsets of 4.15 and 4.19 (their ED twins aside).
            assert!(keys("4.17").is_subset(&keys("4.15")));
            assert!(keys("4.21").is_subset(&keys("4.19")));
            // 4.16's ED curve is 4.15's twins at N 1000; the D/d 10 MD point is M4's e_pg 0.84.
            assert!(
                keys("4.16").intersection(&keys("4.15")).count() >= 2 * sweeps::ratios(&m).len()
            );
            assert!(!keys("4.19").is_disjoint(&keys("4.15")));
            // The 0.84 column of 4.20 is 4.14's N 1000 curve.
            assert!(!keys("4.20").is_disjoint(&keys("4.14")));
            if size == Size::Quick {
                // 4.11's H/D 14 curve is 4.12's sweep.
                assert!(
                    keys("4.12")
                        .iter()
                        .filter(|k| keys("4.11").contains(k))
                        .count()
                        >= 10
                );
            }
            // Work per engine, particles × runs, for the cost estimate in the report.
            let mut all: BTreeSet<crate::campaign::RunKey> = BTreeSet::new();
            let (mut md, mut ed, mut ed_h14) = (0i64, 0i64, 0.0f64);
            for (id, p) in &plans {
                let before = (md, ed_h14);
                for r in p.runs() {
                    if all.insert(r.key()) {
                        let n: i64 = r.scene.blobs.iter().map(|b| b.count).sum();
                        match r.scene.engine {
                            EngineKind::Soft => md += n,
                            EngineKind::Event => {
                                ed += n;
                                // The ED cost grows with the bed height (transit time).
                                if let tamis::scene::BedSpec::Powell { height_over_d, .. } =
                                    r.scene.bed
                                {
                                    ed_h14 += n as f64 * height_over_d / 14.0;
                                }
                            }
                        }
                    }
                }
                eprintln!(
                    "{} {id}: new MD particle-runs {}, ED {:.0} (H/D-14 equivalents)",
                    size.word(),
                    md - before.0,
                    ed_h14 - before.1
                );
            }
            eprintln!(
                "{}: {} distinct runs; MD particle-runs {md}, ED {ed} ({ed_h14:.0} in H/D-14 equivalents)",
                size.word(),
                all.len()
            );
        }
    }

    // ---- synthetic data: each judging routine agrees on thesis-like data and disagrees on
    // wrong data.

    fn ser(label: &str, xs: &[f64], f: impl Fn(f64) -> f64, se: f64) -> Series {
        Series::new(
            label,
            xs.iter()
                .map(|&x| criteria::Point::ok(x, Estimate::new(f(x), se)))
                .collect(),
        )
    }

    fn hard(c: &[Check]) -> Verdict {
        crate::verdict::figure_verdict(c)
    }

    fn show(c: &[Check]) -> String {
        c.iter()
            .map(|c| {
                format!(
                    "[{:?} {}] {}: {}",
                    c.weight, c.outcome.verdict, c.claim, c.outcome.measured
                )
            })
            .collect::<Vec<_>>()
            .join("\n")
    }

    fn est(v: f64, se: f64) -> Result<Estimate, String> {
        Ok(Estimate::new(v, se))
    }

    const NP: [f64; 6] = [5.0, 20.0, 60.0, 100.0, 125.0, 175.0];
    const DD: [f64; 10] = [6.5, 7.0, 8.0, 9.0, 10.0, 12.0, 14.0, 16.0, 18.0, 20.0];
    const EPG: [f64; 7] = [0.5, 0.6, 0.7, 0.8, 0.84, 0.9, 0.95];

    #[test]
    fn family_criteria_agree_and_disagree() {
        let falling = ser("s", &NP, |x| 3.0 - 0.004 * x, 0.01);
        assert_eq!(no_rise(&falling, NO_RISE_TOL).verdict, Verdict::Agrees);
        let bump = ser("s", &NP, |x| if x > 80.0 { 3.0 } else { 2.5 }, 0.01);
        assert_eq!(no_rise(&bump, NO_RISE_TOL).verdict, Verdict::Disagrees);
        let noisy = ser("s", &NP, |_| 3.0, 0.5);
        assert_eq!(no_rise(&noisy, NO_RISE_TOL).verdict, Verdict::Inconclusive);

        assert_eq!(
            ordered("o", est(1.0, 0.1), est(2.0, 0.1)).verdict,
            Verdict::Agrees
        );
        assert_eq!(
            ordered("o", est(2.0, 0.1), est(1.0, 0.1)).verdict,
            Verdict::Disagrees
        );
        assert_eq!(
            ordered("o", est(1.0, 0.1), est(1.1, 0.1)).verdict,
            Verdict::Inconclusive
        );
        assert_eq!(
            ordered("o", Err("failed".into()), est(1.0, 0.1)).verdict,
            Verdict::Inconclusive
        );

        let down = ser("a", &DD, |x| 5.0 - 0.1 * x, 0.01);
        let down2 = ser("b", &DD, |x| 4.0 - 0.05 * x, 0.01);
        let up = ser("c", &DD, |x| 1.0 + 0.1 * x, 0.01);
        assert_eq!(same_sign(&down, &down2).verdict, Verdict::Agrees);
        assert_eq!(same_sign(&down, &up).verdict, Verdict::Disagrees);
        assert_eq!(steeper(&down2, &down).verdict, Verdict::Agrees);
        assert_eq!(steeper(&down, &down2).verdict, Verdict::Disagrees);

        let yes = || Outcome::new(Verdict::Agrees, "y");
        let no = || Outcome::new(Verdict::Disagrees, "n");
        let unsure = || Outcome::inconclusive("?");
        let mut v: Vec<Outcome> = (0..7).map(|_| yes()).collect();
        v.push(unsure());
        assert_eq!(at_least(7.0 / 8.0, v).verdict, Verdict::Agrees);
        let mut v: Vec<Outcome> = (0..6).map(|_| yes()).collect();
        v.extend([no(), no()]);
        assert_eq!(at_least(7.0 / 8.0, v).verdict, Verdict::Disagrees);
        let mut v: Vec<Outcome> = (0..6).map(|_| yes()).collect();
        v.extend([no(), unsure()]);
        assert_eq!(at_least(7.0 / 8.0, v).verdict, Verdict::Inconclusive);

        let ok: Vec<(f64, Result<(), String>)> = vec![(120.0, Ok(())), (175.0, Ok(()))];
        assert_eq!(limit_check(&ok, ED_LIMIT).verdict, Verdict::Agrees);
        let budget = vec![
            (120.0, Ok(())),
            (
                175.0,
                Err("seed 0: engine: event engine: event budget exhausted: 9 events".into()),
            ),
        ];
        assert_eq!(limit_check(&budget, ED_LIMIT).verdict, Verdict::Disagrees);
        let short = vec![(120.0, Ok(()))];
        assert_eq!(limit_check(&short, ED_LIMIT).verdict, Verdict::Inconclusive);
        let other = vec![(175.0, Err("seed 1: not run".into()))];
        assert_eq!(limit_check(&other, ED_LIMIT).verdict, Verdict::Inconclusive);
        assert!(limit_note(&budget).contains("largest N_p whose runs all finished: 120"));
    }

    #[test]
    fn np_figures_4_11_and_4_12() {
        let good = vec![
            ser("H/D = 43", &NP, |x| 6.0 - 0.004 * x, 0.01),
            ser("H/D = 86", &NP, |x| 12.0 - 0.006 * x, 0.01),
        ];
        let c = checks_4_11(&good);
        assert_eq!(hard(&c), Verdict::Agrees, "{}", show(&c));
        // Regimes (a rise above N_p 60) where the thesis sees none.
        let regimes = vec![
            ser(
                "H/D = 43",
                &NP,
                |x| 6.0 - 0.01 * x + 0.02 * (x - 60.0).max(0.0),
                0.01,
            ),
            ser("H/D = 86", &NP, |x| 12.0 - 0.006 * x, 0.01),
        ];
        let c = checks_4_11(&regimes);
        assert_eq!(hard(&c), Verdict::Disagrees, "{}", show(&c));
        // The taller bed faster: wrong.
        let swapped = vec![good[1].clone(), good[0].clone()];
        assert_eq!(hard(&checks_4_11(&swapped)), Verdict::Disagrees);

        let ok = vec![(175.0, Ok(()))];
        let main = ser("H/D = 14", &NP, |x| 2.0 - 0.002 * x, 0.005);
        let c = checks_4_12(&main, &ok);
        assert_eq!(hard(&c), Verdict::Agrees, "{}", show(&c));
        let rising = ser("H/D = 14", &NP, |x| 2.0 + 0.002 * x, 0.005);
        assert_eq!(hard(&checks_4_12(&rising, &ok)), Verdict::Disagrees);
        let budget = vec![(175.0, Err("event budget exhausted".to_string()))];
        assert_eq!(hard(&checks_4_12(&main, &budget)), Verdict::Disagrees);
    }

    /// The thesis's 4.13 shape: falls to 40, flat to 75, rises to 200, flat after.
    fn regimes(x: f64) -> f64 {
        if x < 40.0 {
            3.0 - 0.02 * (x - 40.0)
        } else if x < 75.0 {
            3.0
        } else if x < 200.0 {
            3.0 + 0.01 * (x - 75.0)
        } else {
            4.25
        }
    }

    #[test]
    fn regimes_of_4_13() {
        let full = sweeps::m1_np(&Mode::of(Size::Full));
        let s = ser(SERIES_4_13, &full, regimes, 0.005);
        let (c, notes) = checks_4_13(&s);
        assert!(notes.is_empty(), "{notes:?}");
        assert_eq!(c.iter().filter(|c| c.weight == Weight::Hard).count(), 5);
        assert_eq!(hard(&c), Verdict::Agrees, "{}", show(&c));
        // ED-like monotone decrease: no plateau, no rise, no breakpoints at 40/75/200.
        let mono = ser(SERIES_4_13, &full, |x| 3.0 - 0.004 * x, 0.005);
        let (c, _) = checks_4_13(&mono);
        assert_eq!(hard(&c), Verdict::Disagrees, "{}", show(&c));
        // Quick: (i) decides, (iii) on two points is reported only, the rest is noted.
        let quick = sweeps::m1_np(&Mode::of(Size::Quick));
        let (c, notes) = checks_4_13(&ser(SERIES_4_13, &quick, regimes, 0.005));
        assert_eq!(c.iter().filter(|c| c.weight == Weight::Hard).count(), 1);
        assert!(
            c.iter()
                .any(|c| c.weight == Weight::Soft && c.claim.starts_with("(iii)"))
        );
        assert_eq!(notes.len(), 4, "{notes:?}");
        assert_eq!(hard(&c), Verdict::Agrees);
    }

    #[test]
    fn size_ratio_figures_4_14_to_4_17() {
        let mut notes = Vec::new();
        let good = vec![ser("N = 1000", &DD, |x| 1.0 + 20.0 / (x * x), 0.002)];
        let c = checks_dd_transit(&good, &mut notes);
        assert_eq!(c.len(), 2);
        assert_eq!(hard(&c), Verdict::Agrees, "{}", show(&c));
        // Falls linearly to the end: no flattening.
        let straight = vec![ser("N = 1000", &DD, |x| 2.0 - 0.05 * x, 0.002)];
        assert_eq!(
            hard(&checks_dd_transit(&straight, &mut notes)),
            Verdict::Disagrees
        );

        let md = ser("MD N = 1000", &DD, |x| 1.0 + 20.0 / (x * x), 0.002);
        let twin = ser("ED twin N = 1000", &DD, |x| 0.9 + 18.0 / (x * x), 0.002);
        let c = checks_4_15(&[md.clone(), twin], &mut notes);
        assert_eq!(hard(&c), Verdict::Agrees, "{}", show(&c));
        let wrong_twin = ser("ED twin N = 1000", &DD, |x| 0.5 + 0.05 * x, 0.002);
        assert_eq!(
            hard(&checks_4_15(&[md, wrong_twin], &mut notes)),
            Verdict::Disagrees
        );

        let v = |x: f64| 10.0 - 40.0 / x;
        let set = |ed_scale: f64| {
            vec![
                ser(MD_4_16, &DD, v, 0.02),
                ser(ED_4_16, &DD, move |x| ed_scale * v(x), 0.02),
                ser(MU0_4_16, &[10.0], v, 0.02),
            ]
        };
        let c = checks_4_16(&set(1.05), &mut notes);
        assert_eq!(hard(&c), Verdict::Agrees, "{}", show(&c));
        assert!(
            notes
                .last()
                .is_some_and(|n| n.contains("V_ED / V_MD per D/d"))
        );
        let c = checks_4_16(&set(1.6), &mut notes);
        assert_eq!(hard(&c), Verdict::Disagrees, "{}", show(&c));

        let r = [7.0, 10.0, 14.0, 20.0];
        let lin = vec![ser("MD N = 1000", &r, |x| 1.0 + 300.0 * x.powi(-3), 0.002)];
        let c = checks_4_17(&lin);
        assert_eq!(hard(&c), Verdict::Agrees, "{}", show(&c));
        let curved = vec![ser("MD N = 1000", &r, |x| 1.0 + 1e5 * x.powi(-6), 0.002)];
        let c = checks_4_17(&curved);
        assert_eq!(hard(&c), Verdict::Disagrees, "{}", show(&c));
    }

    #[test]
    fn restitution_figures_4_18_to_4_23() {
        let up = vec![ser("N = 2000", &EPG, |e| 1.0 + 2.0 * e * e, 0.01)];
        assert_eq!(hard(&checks_rising(&up, "rises")), Verdict::Agrees);
        let down = vec![ser("N = 2000", &EPG, |e| 3.0 - e, 0.01)];
        assert_eq!(hard(&checks_rising(&down, "rises")), Verdict::Disagrees);

        let md = ser("MD N = 1000", &EPG, |e| 1.0 + 2.0 * e * e, 0.01);
        let twin = ser("ED twin N = 1000", &EPG, |e| 0.9 + 1.9 * e * e, 0.01);
        let c = checks_4_19(&[md.clone(), twin]);
        assert_eq!(hard(&c), Verdict::Agrees, "{}", show(&c));
        let flat_twin = ser("ED twin N = 1000", &EPG, |e| 2.0 + 0.1 * e, 0.01);
        assert_eq!(hard(&checks_4_19(&[md, flat_twin])), Verdict::Disagrees);

        // 4.20: curves against D/d per e_pg; the e_pg effect weaker at large D/d.
        let r = [7.0, 10.0, 14.0, 20.0];
        let grid = |f: fn(f64, f64) -> f64| -> Vec<Series> {
            [0.5, 0.7, 0.84, 0.95]
                .iter()
                .map(|&e| ser(&e_label(e), &r, move |d| f(d, e), 0.005))
                .collect()
        };
        let c = checks_4_20(&grid(|d, e| 1.0 + 10.0 * e / d));
        assert_eq!(hard(&c), Verdict::Agrees, "{}", show(&c));
        assert_eq!(
            c.iter()
                .find(|c| c.weight == Weight::Soft)
                .map(|c| c.outcome.verdict),
            Some(Verdict::Agrees)
        );
        let c = checks_4_20(&grid(|d, e| 1.0 + 10.0 * (1.0 - e) / d));
        assert_eq!(hard(&c), Verdict::Disagrees, "{}", show(&c));

        let quarter_lin = vec![ser("MD N = 1000", &EPG, |e| 0.1 + 0.2 * quarter(e), 0.0005)];
        let c = checks_4_21(&quarter_lin);
        assert_eq!(hard(&c), Verdict::Agrees, "{}", show(&c));
        let in_e = vec![ser("MD N = 1000", &EPG, |e| 0.5 * (1.0 - e), 0.0005)];
        let c = checks_4_21(&in_e);
        assert_eq!(hard(&c), Verdict::Disagrees, "{}", show(&c));

        let epp = [0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.99];
        let n1 = ser("N = 1000", &epp, |e| 0.30 - 0.02 * e, 0.0005);
        let n2 = ser("N = 2000", &epp, |e| 0.30 - 0.06 * e, 0.0005);
        let c = checks_4_22(&[n1.clone(), n2.clone()]);
        assert_eq!(hard(&c), Verdict::Agrees, "{}", show(&c));
        let c = checks_4_22(&[n2.clone(), n1.clone()]);
        assert_eq!(hard(&c), Verdict::Disagrees, "{}", show(&c));

        let md = ser("MD N = 2000", &epp, |e| 0.30 - 0.05 * e, 0.0005);
        let twin = ser("ED twin N = 2000", &epp, |e| 0.32 - 0.06 * e, 0.0005);
        assert_eq!(hard(&checks_4_23(&[md.clone(), twin])), Verdict::Agrees);
        let twin_up = ser("ED twin N = 2000", &epp, |e| 0.2 + 0.06 * e, 0.0005);
        assert_eq!(hard(&checks_4_23(&[md, twin_up])), Verdict::Disagrees);
    }

    #[test]
    fn jstat_figures() {
        let nps = [5.0, 20.0, 60.0, 100.0, 125.0, 175.0];
        let level = |x: f64| 10.0 - 0.03 * x.min(120.0);
        let c = checks_j9(&[ser("D/d = 10, H/D = 14", &nps, level, 0.01)]);
        assert_eq!(hard(&c), Verdict::Agrees, "{}", show(&c));
        let soft = c
            .iter()
            .find(|c| c.weight == Weight::Soft)
            .expect("levelling");
        assert_eq!(
            soft.outcome.verdict,
            Verdict::Agrees,
            "{}",
            soft.outcome.measured
        );
        let c = checks_j9(&[ser("D/d = 10, H/D = 14", &nps, |x| 5.0 + 0.01 * x, 0.01)]);
        assert_eq!(hard(&c), Verdict::Disagrees, "{}", show(&c));

        let r = [6.5, 7.0, 8.0, 10.0, 12.0, 14.0, 16.0, 20.0];
        let good: Vec<Series> = E_J10
            .iter()
            .map(|&e| {
                ser(
                    &format!("e = {e}"),
                    &r,
                    move |d| (1.0 + e) * (1.0 + 50.0 / d),
                    0.01,
                )
            })
            .collect();
        let c = checks_j10(&good);
        assert_eq!(hard(&c), Verdict::Agrees, "{}", show(&c));
        let bad: Vec<Series> = E_J10
            .iter()
            .map(|&e| {
                ser(
                    &format!("e = {e}"),
                    &r,
                    move |d| (2.0 - e) * (1.0 + 50.0 / d),
                    0.01,
                )
            })
            .collect();
        assert_eq!(hard(&checks_j10(&bad)), Verdict::Disagrees);

        let r2 = [8.5, 10.0, 12.0, 14.0, 16.0, 18.0, 20.0];
        let t = |d: f64| 2.0 + 40.0 / d;
        let c = checks_j13(&[
            ser(BI_J13, &r2, |d| 1.02 * t(d), 0.01),
            ser(MONO_J13, &r2, t, 0.01),
        ]);
        assert_eq!(hard(&c), Verdict::Agrees, "{}", show(&c));
        let c = checks_j13(&[
            ser(BI_J13, &r2, |d| 1.4 * t(d), 0.01),
            ser(MONO_J13, &r2, t, 0.01),
        ]);
        assert_eq!(hard(&c), Verdict::Disagrees, "{}", show(&c));
    }

    #[test]
    fn species_transit_keeps_to_its_blob() {
        // A record of a scene that cannot be built, filled by hand.
        let mut r = crate::campaign::execute(&Percolation::ed(0, 1).run(), "test");
        r.error = None;
        r.blob_ids = vec![(0, 3), (3, 6)];
        let exit = |id, time| tamis_core::ExitRecord {
            id,
            time,
            x: 0.0,
            y: 0.0,
        };
        let pass = |id, time| tamis_core::PassageRecord { id, time };
        r.obs.first_passage = (0..6).map(|i| pass(i, 0.1)).collect();
        r.obs.exits = vec![
            exit(0, 1.1),
            exit(1, 1.1),
            exit(3, 2.1),
            exit(4, 2.3),
            exit(5, 2.5),
        ];
        let t1 = species_transit(&r, 1).expect("blob 1");
        assert!((t1.value - 2.2).abs() < 1e-12, "{t1:?}");
        assert!((t1.std_error - 0.2 / 3f64.sqrt()).abs() < 1e-12);
        let t0 = species_transit(&r, 0).expect("blob 0");
        assert!((t0.value - 1.0).abs() < 1e-12);
        assert!(species_transit(&r, 2).is_err());
    }
}
