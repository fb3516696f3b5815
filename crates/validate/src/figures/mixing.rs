//! Chapter 5: mixing two species by spontaneous percolation (Figs 5.2–5.11, Table 5.1), on the
//! thesis's engine, soft-sphere MD (« Grâce à notre programme de simulation basé sur la méthode
//! de dynamique moléculaire de sphères molles », l. 1834).
//!
//! Scenes: the chapter-4 MD scene of the mode ([`sweeps::md`]) with a second blob of
//! N₂ = round(N (d/d₂)³) particles of diameter d₂ = d/(d/d₂) (equal volumes, Table 5.1),
//! face-to-face gap l_sep along x. Two kinds of runs:
//! - *mixing runs* (5.4–5.11): the mixing probe (Rose index (5.15) at K = 20, 10 and 40
//!   equal-mass half-circle samples; the thesis gives no m₀) and per-species moments; the run
//!   stops at the first exit, as the thesis computes M « alors que toutes les particules
//!   étaient encore mobiles » (l. 1955). The per-species V_stat and D come from the same runs:
//!   their stationary window ends at the first exit in any case;
//! - *exit runs* (5.2, 5.3): run until every particle is out, with species moments and
//!   position snapshots at the times of Fig 5.2.
//!
//! M_∞ is the mean of M over the last quarter of the sampled M(t) of each run (never a searched
//! plateau: the audit found the old plateau search dropped runs), combined over seeds.

use glam::DVec3;
use tamis_analysis::Estimate;
use tamis_analysis::dispersion::{Dispersion, dispersion_from_samples};
use tamis_analysis::transit::stationary_velocity_from_samples;
use tamis_analysis::window::WindowOptions;
use tamis_core::MomentSample;

use crate::campaign::{Results, RunRecord, RunSpec};
use crate::criteria::{
    Direction, Point, Series, flat, flat_criterion, fmt, fmt_est, in_band, trend, trend_criterion,
};
use crate::observables::combine;
use crate::probe::{MixingProbe, Probes};
use crate::registry::{
    FigureSpec, Judgement, Mode, Plan, PlanPoint, Plot, Size, Table, ThesisEngine,
};
use crate::scenes::{BED_D, Percolation, SecondBlob, equal_volume_n2};
use crate::sweeps;
use crate::verdict::{Check, Outcome};

/// Sample counts K of the mixing probe: judged at the first, the others reported beside it.
pub const K_SAMPLES: [usize; 3] = [20, 10, 40];

/// Sampling interval of M(t) and of the species moments, s.
pub const INTERVAL: f64 = 0.01;

/// The times of Fig 5.2, s.
pub const FIG5_2_TIMES: [f64; 6] = [0.22, 0.43, 0.65, 0.87, 1.09, 1.30];

/// Table 5.1 as printed (l. 1862–1873): (d/d₂, N₂ at N = 400, N₂ at N = 1000 or `None` for
/// the table's "x").
pub const TABLE_5_1: [(f64, usize, Option<usize>); 10] = [
    (1.1, 531, Some(1330)),
    (1.2, 691, Some(1727)),
    (1.3, 877, Some(2195)),
    (1.4, 1096, Some(2742)),
    (1.5, 1350, Some(3375)),
    (1.6, 1638, Some(4095)),
    (1.7, 1964, Some(4913)),
    (1.8, 2331, None),
    (1.9, 2743, None),
    (2.0, 3200, None),
];

const MD_NOTE: &str = "MD (soft spheres) with the mode's contacts and step";

/// The two-blob scene of a mode.
pub fn mix(mode: &Mode, n: usize, ratio: f64, l_sep: f64) -> Percolation {
    Percolation {
        second: Some(SecondBlob {
            size_ratio: ratio,
            l_sep_over_d: l_sep,
            n2: equal_volume_n2(n, ratio),
        }),
        ..sweeps::md(mode, n)
    }
}

/// Probes of a mixing run.
pub fn mixing_probes() -> Probes {
    Probes {
        species_moments: Some(INTERVAL),
        mixing: Some(MixingProbe {
            interval: INTERVAL,
            samples: K_SAMPLES.to_vec(),
        }),
        ..Probes::default()
    }
}

/// Probes of an exit run.
pub fn exit_probes() -> Probes {
    Probes {
        species_moments: Some(INTERVAL),
        snapshots_at: FIG5_2_TIMES.to_vec(),
        ..Probes::default()
    }
}

fn mixing_runs(mode: &Mode, n: usize, ratio: f64, l_sep: f64) -> Vec<RunSpec> {
    mix(mode, n, ratio, l_sep)
        .seeds(&mode.seed_list())
        .into_iter()
        .map(|r| r.with_probes(mixing_probes()))
        .collect()
}

/// N of type 1 per N_p group (400: N_p 25; 1000: N_p 63, Table 5.1).
fn groups(mode: &Mode) -> Vec<usize> {
    mode.pick(vec![10], vec![400], vec![400, 1000])
}

/// d/d₂ of the Table 5.1 sweep (5.4–5.6, 5.9) for type-1 count `n`.
fn ratios(mode: &Mode, n: usize) -> Vec<f64> {
    let all: Vec<f64> = (11..=20).map(|k| f64::from(k) / 10.0).collect();
    match mode.size {
        Size::Smoke | Size::Quick => vec![1.1, 1.2, 1.3],
        Size::Full if n >= 1000 => all[..7].to_vec(),
        Size::Full => all,
    }
}

/// l_sep/D of Figs 5.10–5.11 (d/d₂ 1.1).
fn l_seps(mode: &Mode) -> Vec<f64> {
    mode.pick(
        vec![0.3, 0.7, 1.0],
        vec![0.3, 0.7, 1.0],
        vec![0.2, 0.3, 0.5, 0.7, 1.0],
    )
}

/// d/d₂ of Figs 5.7–5.8 (l_sep 0.7 D; the thesis shows two unstated values).
fn fig5_7_ratios(mode: &Mode) -> Vec<f64> {
    mode.pick(vec![1.1], vec![1.1], vec![1.1, 2.0])
}

/// d/d₂ of the exit runs (Figs 5.2–5.3; unstated in the thesis).
fn exit_ratio(mode: &Mode) -> f64 {
    mode.pick(1.1, 1.1, 1.5)
}

fn np_label(mode: &Mode, n: usize) -> String {
    format!("N_p = {:.0}", mix(mode, n, 1.0, 1.0).n_p())
}

fn base_deviations(mode: &Mode, n: usize) -> Vec<String> {
    let p = mix(mode, n, 1.1, 1.0);
    let mut v = p.deviations(14.0, None);
    v.push(
        "the thesis does not restate H/D, e_pg, e_pp or the contact law for chapter 5: the \
         chapter-4 values are used"
            .into(),
    );
    if mode.size != Size::Full {
        v.push(format!(
            "{} type-1 particles (thesis 400 and 1000, Table 5.1)",
            groups(mode)
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    v
}

fn engine_word(mode: &Mode) -> String {
    let p = sweeps::md(mode, 1);
    format!(
        "{MD_NOTE} (k × {}, dt = t_c/{}), H/D {}",
        fmt(p.stiffness),
        p.dt_divisor,
        p.h_over_d
    )
}

// ---------------------------------------------------------------------------------------------
// Per-run observables.

/// Per-species moments of blob `b` as engine moment samples (planar variance x + y).
pub fn species_samples(r: &RunRecord, b: usize) -> Result<Vec<MomentSample>, String> {
    let s = r
        .probes
        .species
        .get(b)
        .ok_or_else(|| format!("no species moments for blob {}", b + 1))?;
    Ok(s.iter()
        .filter(|m| m.count > 0)
        .map(|m| MomentSample {
            time: m.time,
            count: m.count,
            mean: DVec3::from_array(m.mean),
            var_r: m.var[0] + m.var[1],
            var_z: m.var[2],
        })
        .collect())
}

fn first_exit(r: &RunRecord) -> Option<f64> {
    r.obs
        .exits
        .iter()
        .map(|e| e.time)
        .fold(None, |m: Option<f64>, t| Some(m.map_or(t, |m| m.min(t))))
        .or(r.probes.first_exit)
}

/// V_stat of species `b` (m/s, downwards), window ending at the first exit.
pub fn species_v(r: &RunRecord, b: usize) -> Result<Estimate, String> {
    let s = species_samples(r, b)?;
    stationary_velocity_from_samples(&s, first_exit(r), &WindowOptions::default())
        .map(|v| Estimate::new(v.velocity.value.abs(), v.velocity.std_error))
        .map_err(|e| format!("species {} V_stat: {e}", b + 1))
}

/// D_⊥ and D_∥ of species `b`.
pub fn species_dispersion(r: &RunRecord, b: usize) -> Result<Dispersion, String> {
    let s = species_samples(r, b)?;
    dispersion_from_samples(&s, first_exit(r), &WindowOptions::default())
        .map_err(|e| format!("species {} dispersion: {e}", b + 1))
}

/// M(t) of a run at sample count `k`: times from the first sample, and M.
pub fn m_series(r: &RunRecord, k: usize) -> Result<(Vec<f64>, Vec<f64>), String> {
    let m = r
        .probes
        .mixing
        .iter()
        .find(|m| m.samples == k)
        .ok_or_else(|| format!("no M(t) at K = {k}"))?;
    if let Some(f) = &m.failure {
        return Err(format!("M(t) at K = {k} failed {f}"));
    }
    if m.index.len() < 8 {
        return Err(format!(
            "M(t) at K = {k} has {} samples (< 8) before the first exit",
            m.index.len()
        ));
    }
    let t0 = m.time[0];
    Ok((m.time.iter().map(|t| t - t0).collect(), m.index.clone()))
}

fn sd(v: &[f64]) -> f64 {
    let n = v.len() as f64;
    if n < 2.0 {
        return 0.0;
    }
    let m = v.iter().sum::<f64>() / n;
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
}

/// M_∞ of one M(t): the mean over its last quarter; error sd/√(n/5) (samples 0.01 s apart are
/// correlated over ≈ 0.05 s).
pub fn m_inf_of(m: &[f64]) -> Result<Estimate, String> {
    let q = (m.len() / 4).max(2);
    if m.len() < 8 {
        return Err(format!("{} samples of M (< 8)", m.len()));
    }
    let tail = &m[m.len() - q..];
    let mean = tail.iter().sum::<f64>() / q as f64;
    let se = sd(tail) / ((q as f64 / 5.0).max(1.0)).sqrt();
    Ok(Estimate::new(mean, se))
}

/// M_∞ of a run at K.
pub fn m_inf(r: &RunRecord, k: usize) -> Result<Estimate, String> {
    m_series(r, k).and_then(|(_, m)| m_inf_of(&m))
}

/// t₉₀: the first sample time (from the first sample) at which M reaches 90 % of M_∞, with the
/// sample interval as its error.
pub fn t90_of(t: &[f64], m: &[f64]) -> Result<Estimate, String> {
    let mi = m_inf_of(m)?.value;
    t.iter()
        .zip(m)
        .find(|(_, v)| **v >= 0.9 * mi)
        .map(|(t, _)| Estimate::new(*t, INTERVAL))
        .ok_or_else(|| "M never reaches 90 % of M_∞".into())
}

/// The per-seed point of `f` over the runs of a plan point (a failed seed fails the point).
fn pt(
    p: &PlanPoint,
    results: &Results,
    f: impl Fn(&RunRecord) -> Result<Estimate, String>,
) -> Point {
    crate::observables::point(p, results, f)
}

fn series_of(
    plan: &Plan,
    name: &str,
    label: &str,
    results: &Results,
    f: impl Fn(&RunRecord) -> Result<Estimate, String> + Copy,
) -> Series {
    Series::new(
        label,
        plan.series(name).map(|p| pt(p, results, f)).collect(),
    )
}

fn table_of(x_name: &str, series: &[Series]) -> Table {
    let mut h = vec![x_name.to_string()];
    h.extend(series.iter().map(|s| s.label.clone()));
    let mut t = Table {
        header: h,
        rows: Vec::new(),
    };
    let mut xs: Vec<f64> = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.x))
        .collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    for x in xs {
        let mut row = vec![fmt(x)];
        for s in series {
            row.push(
                s.points
                    .iter()
                    .find(|p| p.x == x)
                    .map_or("—".into(), |p| match &p.y {
                        Ok(e) => fmt_est(*e),
                        Err(e) => format!("failed: {e}"),
                    }),
            );
        }
        t.row(row);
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

// ---------------------------------------------------------------------------------------------
// Plans.

fn sweep_plan(mode: &Mode) -> Plan {
    let mut points = Vec::new();
    for n in groups(mode) {
        for r in ratios(mode, n) {
            points.push(PlanPoint {
                series: np_label(mode, n),
                x: r,
                runs: mixing_runs(mode, n, r, 1.0),
            });
        }
    }
    let mut deviations = base_deviations(mode, groups(mode)[0]);
    if mode.size != Size::Full {
        deviations.push(format!(
            "d/d₂ ∈ {{{}}} only (thesis 1.1–2.0; the larger ratios multiply N₂ and shrink the \
             step: full only)",
            ratios(mode, 400)
                .iter()
                .map(|r| fmt(*r))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    Plan {
        points,
        deviations,
        engine: engine_word(mode),
        not_attempted: None,
    }
}

fn fig5_7_plan(mode: &Mode) -> Plan {
    let n = groups(mode)[0];
    let points = fig5_7_ratios(mode)
        .into_iter()
        .map(|r| PlanPoint {
            series: "l_sep 0.7".into(),
            x: r,
            runs: mixing_runs(mode, n, r, 0.7),
        })
        .collect();
    let mut deviations = base_deviations(mode, n);
    deviations.push(format!(
        "d/d₂ ∈ {{{}}} (the thesis's two values are unstated)",
        fig5_7_ratios(mode)
            .iter()
            .map(|r| fmt(*r))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    Plan {
        points,
        deviations,
        engine: engine_word(mode),
        not_attempted: None,
    }
}

fn lsep_plan(mode: &Mode) -> Plan {
    let n = groups(mode)[0];
    let points = l_seps(mode)
        .into_iter()
        .map(|l| PlanPoint {
            series: "d/d₂ 1.1".into(),
            x: l,
            runs: mixing_runs(mode, n, 1.1, l),
        })
        .collect();
    Plan {
        points,
        deviations: base_deviations(mode, n),
        engine: engine_word(mode),
        not_attempted: None,
    }
}

fn exit_plan(mode: &Mode) -> Plan {
    let n = groups(mode)[0];
    let r = exit_ratio(mode);
    let runs = mix(mode, n, r, 1.0)
        .seeds(&mode.seed_list())
        .into_iter()
        .map(|s| s.with_probes(exit_probes()))
        .collect();
    let mut deviations = base_deviations(mode, n);
    deviations.push(format!(
        "d/d₂ = {} and l_sep = 1 D (the thesis does not state them for Figs 5.2–5.3)",
        fmt(r)
    ));
    Plan {
        points: vec![PlanPoint {
            series: "exit".into(),
            x: r,
            runs,
        }],
        deviations,
        engine: engine_word(mode),
        not_attempted: None,
    }
}

fn table_plan(_mode: &Mode) -> Plan {
    Plan {
        points: Vec::new(),
        deviations: Vec::new(),
        engine: "none (a table against its formula)".into(),
        not_attempted: None,
    }
}

// ---------------------------------------------------------------------------------------------
// Judges.

/// Fig 5.2's x-distribution statistics at each snapshot time of one run: (t, σ₁, σ₂, sep)
/// with sep = |x̄₁ − x̄₂|/(σ₁ + σ₂). Snapshots after the first exit are marked.
fn snapshot_stats(r: &RunRecord) -> Vec<(f64, Result<[f64; 3], String>)> {
    let t0 = r.obs.samples.first().map_or(0.0, |s| s.time);
    let fe = first_exit(r).unwrap_or(f64::INFINITY);
    FIG5_2_TIMES
        .iter()
        .map(|&t| {
            let snap = r
                .probes
                .snapshots
                .iter()
                .find(|s| (s.time - t0 - t).abs() < 0.5 * INTERVAL + 1e-3);
            let v = match snap {
                None => Err(format!("no snapshot at t = {t} s")),
                Some(s) if s.time > fe => Err(format!(
                    "after the first exit (t = {} s); the thesis's distributions precede it",
                    fmt(fe - t0)
                )),
                Some(s) => {
                    let xs = |b: usize| -> Vec<f64> {
                        let Some(&(lo, hi)) = r.blob_ids.get(b) else {
                            return Vec::new();
                        };
                        s.id.iter()
                            .zip(&s.pos)
                            .filter(|(id, _)| **id >= lo && **id < hi)
                            .map(|(_, p)| p[0])
                            .collect()
                    };
                    let (a, b) = (xs(0), xs(1));
                    if a.len() < 3 || b.len() < 3 {
                        Err("fewer than 3 particles of a species in the snapshot".into())
                    } else {
                        let m = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
                        let (sa, sb) = (sd(&a), sd(&b));
                        Ok([sa, sb, (m(&a) - m(&b)).abs() / (sa + sb)])
                    }
                }
            };
            (t, v)
        })
        .collect()
}

/// Per snapshot time, (time, the species statistics or why there are none).
type SnapshotStats = Vec<(f64, Result<[f64; 3], String>)>;

fn judge_5_2(_mode: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let Some(p) = plan.points.first() else {
        return Judgement::default();
    };
    let mut per_seed: Vec<Result<SnapshotStats, String>> = Vec::new();
    for s in &p.runs {
        per_seed.push(results.get(s).map(snapshot_stats));
    }
    let mk = |j: usize, label: &str| -> Series {
        let pts = FIG5_2_TIMES
            .iter()
            .enumerate()
            .map(|(i, &t)| {
                let mut v = Vec::new();
                for (k, seed) in per_seed.iter().enumerate() {
                    match seed {
                        Err(e) => return Point::failed(t, format!("seed {k}: {e}")),
                        Ok(stats) => match &stats[i].1 {
                            Ok(a) => v.push(Estimate::new(a[j], 0.0)),
                            Err(e) => return Point::failed(t, format!("seed {k}: {e}")),
                        },
                    }
                }
                match combine(&v) {
                    Some(e) => Point::ok(t, e),
                    None => Point::failed(t, "no runs"),
                }
            })
            .collect();
        Series::new(label, pts)
    };
    let s1 = mk(0, "σ_x type 1 (m)");
    let s2 = mk(1, "σ_x type 2 (m)");
    let sep = mk(2, "|x̄₁ − x̄₂| / (σ₁ + σ₂)");
    let fes: Vec<f64> = p
        .runs
        .iter()
        .filter_map(|s| results.get(s).ok())
        .filter_map(|r| {
            let t0 = r.obs.samples.first().map_or(0.0, |s| s.time);
            first_exit(r).map(|f| f - t0)
        })
        .collect();
    let earliest = fes.iter().copied().fold(f64::INFINITY, f64::min);
    // The thesis's distributions all precede the first exit: judge the times before it.
    let before = |s: &Series| s.range(0.0, earliest);
    let j = checks_5_2(&before(&s1), &before(&s2), &before(&sep), earliest);
    Judgement {
        checks: j,
        tables: vec![table_of("t (s)", &[s1.clone(), s2.clone(), sep.clone()])],
        plots: vec![plot(
            "fig5_2",
            "Fig 5.2 — lateral spread of each species",
            "t (s)",
            "σ_x (m)",
            vec![s1, s2],
        )],
        notes: vec![format!(
            "First exit at {} s (earliest over seeds); only the snapshot times before it are \
             judged.",
            fmt(earliest)
        )],
    }
}

/// The checks of Fig 5.2 from its series (times before the first exit).
pub fn checks_5_2(s1: &Series, s2: &Series, sep: &Series, first_exit: f64) -> Vec<Check> {
    vec![
        Check::hard(
            "type-1 blob spreads laterally with time",
            trend_criterion(Direction::Increasing, 0.0),
            trend(s1, Direction::Increasing, 0.0),
        ),
        Check::hard(
            "type-2 blob spreads laterally with time",
            trend_criterion(Direction::Increasing, 0.0),
            trend(s2, Direction::Increasing, 0.0),
        ),
        Check::hard(
            "the two species' distributions merge (separation over widths falls)",
            trend_criterion(Direction::Decreasing, 0.0),
            trend(sep, Direction::Decreasing, 0.0),
        ),
        Check::soft(
            "no particle has left the bed by t = 1.30 s (Fig 5.2 shows both blobs whole)",
            "earliest first exit over seeds in [1.30, ∞) s",
            in_band(
                "first exit (s)",
                Ok(Estimate::new(first_exit, 0.0)),
                1.30,
                f64::INFINITY,
            ),
        ),
    ]
}

/// Overlap coefficient Σ min(p₁, p₂) of two samples' histograms (bins of `w`).
pub fn overlap(a: &[f64], b: &[f64], w: f64) -> Option<f64> {
    if a.is_empty() || b.is_empty() || w <= 0.0 {
        return None;
    }
    let lo = a.iter().chain(b).copied().fold(f64::INFINITY, f64::min);
    let hi = a.iter().chain(b).copied().fold(f64::NEG_INFINITY, f64::max);
    let n = (((hi - lo) / w).floor() as usize + 1).min(100_000);
    let hist = |v: &[f64]| {
        let mut h = vec![0.0; n];
        for x in v {
            h[(((x - lo) / w) as usize).min(n - 1)] += 1.0 / v.len() as f64;
        }
        h
    };
    let (ha, hb) = (hist(a), hist(b));
    Some(ha.iter().zip(&hb).map(|(x, y)| x.min(*y)).sum())
}

fn exit_overlap(r: &RunRecord) -> Result<Estimate, String> {
    let xs = |b: usize| -> Vec<f64> {
        let Some(&(lo, hi)) = r.blob_ids.get(b) else {
            return Vec::new();
        };
        r.obs
            .exits
            .iter()
            .filter(|e| e.id >= lo && e.id < hi)
            .map(|e| e.x)
            .collect()
    };
    let (a, b) = (xs(0), xs(1));
    if a.len() < 10 || b.len() < 10 {
        return Err(format!(
            "{} and {} exits of the two species (< 10)",
            a.len(),
            b.len()
        ));
    }
    let w = 0.5 * BED_D;
    let v = overlap(&a, &b, w).ok_or("no histogram")?;
    // Sampling noise of the coefficient: half the width of its drop for two samples of one
    // distribution, ≈ √(bins/n).
    let bins = ((a
        .iter()
        .chain(&b)
        .copied()
        .fold(f64::NEG_INFINITY, f64::max)
        - a.iter().chain(&b).copied().fold(f64::INFINITY, f64::min))
        / w)
        .max(1.0);
    let se = 0.5 * (bins / a.len().min(b.len()) as f64).sqrt();
    Ok(Estimate::new(v, se))
}

fn judge_5_3(_mode: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let Some(p) = plan.points.first() else {
        return Judgement::default();
    };
    let ovl = crate::observables::point(p, results, exit_overlap);
    let checks = checks_5_3(ovl.y.clone());
    let mut notes = Vec::new();
    for s in &p.runs {
        if let Ok(r) = results.get(s) {
            notes.push(format!(
                "seed run: {} of {} particles exited, {} trapped, {} still inside",
                r.obs.exits.len(),
                r.obs.released,
                r.obs.trapped.len(),
                r.still_inside
            ));
        }
    }
    Judgement {
        checks,
        tables: vec![table_of(
            "d/d₂",
            &[Series::new("exit-x overlap coefficient", vec![ovl])],
        )],
        plots: Vec::new(),
        notes,
    }
}

/// The check of Fig 5.3 from the exit-position overlap coefficient.
pub fn checks_5_3(ovl: Result<Estimate, String>) -> Vec<Check> {
    vec![Check::hard(
        "« à la sortie du milieu poreux, les particules sont mélangées »",
        "overlap coefficient of the two species' exit-x histograms (bins D/2) in [0.7, 1] at ±2σ (the plan's threshold)",
        in_band("overlap", ovl, 0.7, 1.0),
    )]
}

/// The species observables of Figs 5.4–5.6.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SpeciesObs {
    V,
    DPar,
    DPerp,
}

fn species_obs(o: SpeciesObs, b: usize) -> impl Fn(&RunRecord) -> Result<Estimate, String> + Copy {
    move |r: &RunRecord| match o {
        SpeciesObs::V => species_v(r, b),
        SpeciesObs::DPar => species_dispersion(r, b).map(|d| d.d_par),
        SpeciesObs::DPerp => species_dispersion(r, b).map(|d| d.d_perp),
    }
}

fn judge_species(mode: &Mode, plan: &Plan, results: &Results, o: SpeciesObs) -> Judgement {
    let mut checks = Vec::new();
    let mut all = Vec::new();
    for n in groups(mode) {
        let name = np_label(mode, n);
        let t1 = series_of(
            plan,
            &name,
            &format!("type 1, {name}"),
            results,
            species_obs(o, 0),
        );
        let t2 = series_of(
            plan,
            &name,
            &format!("type 2, {name}"),
            results,
            species_obs(o, 1),
        );
        checks.extend(checks_species(o, &t1, &t2));
        all.push(t1);
        all.push(t2);
    }
    let (id, y) = match o {
        SpeciesObs::V => ("fig5_4", "V_stat (m/s)"),
        SpeciesObs::DPar => ("fig5_5", "D_∥ (m²/s)"),
        SpeciesObs::DPerp => ("fig5_6", "D_⊥ (m²/s)"),
    };
    Judgement {
        checks,
        tables: vec![table_of("d/d₂", &all)],
        plots: vec![plot(
            id,
            &format!("{y} per species against d/d₂"),
            "d/d₂",
            y,
            all,
        )],
        notes: Vec::new(),
    }
}

fn checks_species(o: SpeciesObs, t1: &Series, t2: &Series) -> Vec<Check> {
    match o {
        SpeciesObs::V => vec![
            Check::hard(
                "V_stat of type 2 rises with d/d₂",
                trend_criterion(Direction::Increasing, 0.0),
                trend(t2, Direction::Increasing, 0.0),
            ),
            Check::hard(
                "V_stat of type 1 « évolue très peu » with d/d₂",
                flat_criterion(0.10),
                flat(t1, 0.10),
            ),
        ],
        SpeciesObs::DPar => vec![
            Check::hard(
                "D_∥ of type 1 « peu dépendante » of d/d₂",
                flat_criterion(0.50),
                flat(t1, 0.50),
            ),
            Check::hard(
                "D_∥ of type 2 « peu dépendante » of d/d₂",
                flat_criterion(0.50),
                flat(t2, 0.50),
            ),
        ],
        SpeciesObs::DPerp => vec![
            Check::hard(
                "D_⊥ of type 1 independent of d/d₂",
                flat_criterion(0.25),
                flat(t1, 0.25),
            ),
            Check::hard(
                "D_⊥ of type 2 rises with d/d₂",
                trend_criterion(Direction::Increasing, 0.0),
                trend(t2, Direction::Increasing, 0.0),
            ),
        ],
    }
}

fn judge_5_4(mode: &Mode, plan: &Plan, results: &Results) -> Judgement {
    judge_species(mode, plan, results, SpeciesObs::V)
}
fn judge_5_5(mode: &Mode, plan: &Plan, results: &Results) -> Judgement {
    judge_species(mode, plan, results, SpeciesObs::DPar)
}
fn judge_5_6(mode: &Mode, plan: &Plan, results: &Results) -> Judgement {
    judge_species(mode, plan, results, SpeciesObs::DPerp)
}

/// M(t) over seeds on the common sample grid (up to the shortest run): one point per sample,
/// each seed's per-sample error the scatter of its last quarter.
fn m_curve(p: &PlanPoint, results: &Results, k: usize) -> Series {
    let mut runs = Vec::new();
    for (i, s) in p.runs.iter().enumerate() {
        match results.get(s).and_then(|r| m_series(r, k)) {
            Ok(v) => runs.push(v),
            Err(e) => {
                return Series::new(
                    format!("d/d₂ {}, K {k}", fmt(p.x)),
                    vec![Point::failed(0.0, format!("seed {i}: {e}"))],
                );
            }
        }
    }
    let len = runs.iter().map(|r| r.0.len()).min().unwrap_or(0);
    let noise: Vec<f64> = runs
        .iter()
        .map(|(_, m)| {
            m_inf_of(m).map_or(0.0, |e| {
                sd(&m[m.len() - (m.len() / 4).max(2)..]).max(e.std_error)
            })
        })
        .collect();
    let pts = (0..len)
        .map(|j| {
            let v: Vec<Estimate> = runs
                .iter()
                .zip(&noise)
                .map(|((_, m), s)| Estimate::new(m[j], *s))
                .collect();
            let t = runs[0].0[j];
            combine(&v).map_or(Point::failed(t, "no runs"), |e| Point::ok(t, e))
        })
        .collect();
    Series::new(format!("d/d₂ {}, K {k}", fmt(p.x)), pts)
}

/// The checks of Fig 5.7 on one seed-averaged M(t) curve and its M_∞.
pub fn checks_5_7(curve: &Series, m_inf: Result<Estimate, String>) -> Vec<Check> {
    let t_end = curve.points.iter().map(|p| p.x).fold(0.0, f64::max);
    vec![
        Check::hard(
            format!("{}: « l'indice M augmente peu à peu »", curve.label),
            format!(
                "over the first half of the sampled time: {}",
                trend_criterion(Direction::Increasing, 0.0)
            ),
            trend(&curve.range(0.0, 0.5 * t_end), Direction::Increasing, 0.0),
        ),
        Check::soft(
            format!("{}: M « semble atteindre une valeur limite »", curve.label),
            format!(
                "over the last quarter of the sampled time: {} (0.05 at M ≈ 0.8, the plan's plateau)",
                flat_criterion(0.06)
            ),
            flat(&curve.range(0.75 * t_end, t_end), 0.06),
        ),
        Check::hard(
            format!("{}: the limit is a good mixture", curve.label),
            "M_∞ (mean of the last quarter, K = 20) in [0.6, 1] at ±2σ (the plan's band)",
            in_band("M_∞", m_inf, 0.6, 1.0),
        ),
    ]
}

fn judge_5_7(_mode: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let mut checks = Vec::new();
    let mut curves = Vec::new();
    let mut rows = Vec::new();
    for p in &plan.points {
        let c = m_curve(p, results, K_SAMPLES[0]);
        let mi = crate::observables::point(p, results, |r| m_inf(r, K_SAMPLES[0]));
        checks.extend(checks_5_7(&c, mi.y.clone()));
        let mut row = vec![fmt(p.x)];
        for k in K_SAMPLES {
            let e = crate::observables::point(p, results, |r| m_inf(r, k));
            row.push(match e.y {
                Ok(e) => fmt_est(e),
                Err(e) => format!("failed: {e}"),
            });
        }
        rows.push(row);
        curves.push(c);
    }
    let mut t = Table::new(&["d/d₂", "M_∞ (K = 20)", "M_∞ (K = 10)", "M_∞ (K = 40)"]);
    for r in rows {
        t.row(r);
    }
    Judgement {
        checks,
        tables: vec![t],
        plots: vec![plot("fig5_7", "Fig 5.7 — M(t), l_sep = 0.7 D", "t (s)", "M", curves)],
        notes: vec![
            "M is computed until the first exit (the runs stop there), as in the thesis; M_∞ depends on the \
             sample count K (a random mixture gives M ≈ 1 − 1/n for n particles per sample)."
                .into(),
        ],
    }
}

/// Depth of the centroid of both species below the bed top, in D, at each M sample; and the
/// depth at which M first reaches 90 % of M_∞.
fn depth_at_90(r: &RunRecord, k: usize) -> Result<Estimate, String> {
    let (t, m) = m_series(r, k)?;
    let t90 = t90_of(&t, &m)?.value;
    let a = species_samples(r, 0)?;
    let b = species_samples(r, 1)?;
    let t0 = r
        .probes
        .mixing
        .iter()
        .find(|s| s.samples == k)
        .and_then(|s| s.time.first().copied())
        .unwrap_or(0.0);
    let at = |s: &[MomentSample]| {
        s.iter()
            .min_by(|x, y| {
                (x.time - t0 - t90)
                    .abs()
                    .total_cmp(&(y.time - t0 - t90).abs())
            })
            .copied()
    };
    let (Some(a), Some(b)) = (at(&a), at(&b)) else {
        return Err("no species moments".into());
    };
    let z = (a.mean.z * a.count as f64 + b.mean.z * b.count as f64) / (a.count + b.count) as f64;
    Ok(Estimate::new((r.bed_top - z) / r.bed_diameter, 0.1))
}

fn centroid_depth_curve(p: &PlanPoint, results: &Results) -> Series {
    let Some(r) = p.runs.first().and_then(|s| results.get(s).ok()) else {
        return Series::new("centroid depth", vec![Point::failed(0.0, "run failed")]);
    };
    let (Ok(a), Ok(b)) = (species_samples(r, 0), species_samples(r, 1)) else {
        return Series::new(
            "centroid depth",
            vec![Point::failed(0.0, "no species moments")],
        );
    };
    let pts = a
        .iter()
        .zip(&b)
        .map(|(a, b)| {
            let z = (a.mean.z * a.count as f64 + b.mean.z * b.count as f64)
                / (a.count + b.count).max(1) as f64;
            Point::ok(
                a.time,
                Estimate::new((r.bed_top - z) / r.bed_diameter, 0.05),
            )
        })
        .collect();
    Series::new(format!("centroid depth / D, d/d₂ {}", fmt(p.x)), pts)
}

/// The checks of Fig 5.8.
pub fn checks_5_8(depth: &Series, d90: Result<Estimate, String>, h_over_d: f64) -> Vec<Check> {
    vec![
        Check::hard(
            format!(
                "{}: the packet goes deeper with time (the abscissa of Fig 5.8)",
                depth.label
            ),
            trend_criterion(Direction::Increasing, 0.0),
            trend(depth, Direction::Increasing, 0.0),
        ),
        Check::hard(
            "the stationary value is reached within the bed (« dépend peu de la hauteur de l'empilement »)",
            format!(
                "centroid depth where M first reaches 90 % of M_∞, over H, in [0, 0.75] at ±2σ (H = {} D; a judgement: the upper three quarters of the bed)",
                fmt(h_over_d)
            ),
            in_band(
                "depth₉₀ / H",
                d90.map(|e| Estimate::new(e.value / h_over_d, e.std_error / h_over_d)),
                0.0,
                0.75,
            ),
        ),
    ]
}

fn judge_5_8(mode: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let h = sweeps::md(mode, 1).h_over_d;
    let mut checks = Vec::new();
    let mut curves = Vec::new();
    for p in &plan.points {
        let depth = centroid_depth_curve(p, results);
        let d90 = crate::observables::point(p, results, |r| depth_at_90(r, K_SAMPLES[0]));
        checks.extend(checks_5_8(&depth, d90.y.clone(), h));
        curves.push(depth);
    }
    Judgement {
        checks,
        tables: Vec::new(),
        plots: vec![plot(
            "fig5_8",
            "Fig 5.8 — depth of the packet's centroid against time",
            "t (s)",
            "depth / D",
            curves,
        )],
        notes: Vec::new(),
    }
}

/// The checks of Fig 5.9 on the M_∞(d/d₂) series of one N_p.
pub fn checks_5_9(s: &Series) -> Vec<Check> {
    let mut v: Vec<Check> = s
        .points
        .iter()
        .map(|p| {
            Check::hard(
                format!(
                    "{}, d/d₂ = {}: M_∞ « de l'ordre de 0,8 »",
                    s.label,
                    fmt(p.x)
                ),
                "M_∞ (K = 20) in 0.8 ± 0.1 at ±2σ (issue 14 item 3; the plan's band)",
                in_band("M_∞", p.y.clone(), 0.7, 0.9),
            )
        })
        .collect();
    v.push(Check::hard(
        format!("{}: d/d₂ « a peu d'influence » on M_∞", s.label),
        flat_criterion(0.10),
        flat(s, 0.10),
    ));
    v
}

fn judge_5_9(mode: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let mut checks = Vec::new();
    let mut all = Vec::new();
    for n in groups(mode) {
        let name = np_label(mode, n);
        let s20 = series_of(plan, &name, &format!("{name}, K = 20"), results, |r| {
            m_inf(r, 20)
        });
        checks.extend(checks_5_9(&s20));
        for k in &K_SAMPLES[1..] {
            let k = *k;
            let s = series_of(
                plan,
                &name,
                &format!("{name}, K = {k}"),
                results,
                move |r| m_inf(r, k),
            );
            checks.push(Check::soft(
                format!("{name}: M_∞ at K = {k} (reported beside K = 20)"),
                "every point in 0.8 ± 0.1 at ±2σ (report only: the thesis gives no m₀)",
                Outcome::new(
                    crate::verdict::Verdict::combine(
                        s.points
                            .iter()
                            .map(|p| in_band("M_∞", p.y.clone(), 0.7, 0.9).verdict),
                    ),
                    s.points
                        .iter()
                        .map(|p| {
                            format!(
                                "{}: {}",
                                fmt(p.x),
                                p.y.as_ref().map_or_else(|e| e.clone(), |e| fmt_est(*e))
                            )
                        })
                        .collect::<Vec<_>>()
                        .join("; "),
                ),
            ));
            all.push(s);
        }
        all.insert(0, s20);
    }
    Judgement {
        checks,
        tables: vec![table_of("d/d₂", &all)],
        plots: vec![plot(
            "fig5_9",
            "Fig 5.9 — M_∞ against d/d₂, l_sep = 1 D",
            "d/d₂",
            "M_∞",
            all,
        )],
        notes: Vec::new(),
    }
}

/// The check of Fig 5.10 on t₉₀(l_sep).
pub fn checks_5_10(t90: &Series) -> Vec<Check> {
    vec![Check::hard(
        "« la valeur stationnaire est plus rapidement atteinte » for smaller l_sep",
        format!(
            "t₉₀ (first time M ≥ 0.9 M_∞, K = 20) against l_sep: {}",
            trend_criterion(Direction::Increasing, 0.0)
        ),
        trend(t90, Direction::Increasing, 0.0),
    )]
}

fn t90_run(r: &RunRecord) -> Result<Estimate, String> {
    m_series(r, K_SAMPLES[0]).and_then(|(t, m)| t90_of(&t, &m))
}

fn judge_5_10(_mode: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let t90 = series_of(plan, "d/d₂ 1.1", "t₉₀ (s)", results, t90_run);
    let curves: Vec<Series> = plan
        .points
        .iter()
        .map(|p| {
            let mut c = m_curve(p, results, K_SAMPLES[0]);
            c.label = format!("l_sep = {} D", fmt(p.x));
            c
        })
        .collect();
    Judgement {
        checks: checks_5_10(&t90),
        tables: vec![table_of("l_sep / D", &[t90])],
        plots: vec![plot(
            "fig5_10",
            "Fig 5.10 — M(t) for several l_sep, d/d₂ = 1.1",
            "t (s)",
            "M",
            curves,
        )],
        notes: Vec::new(),
    }
}

/// The checks of Fig 5.11 on M_∞(l_sep).
pub fn checks_5_11(m: &Series) -> Vec<Check> {
    vec![
        Check::hard(
            "M_∞ « dépend peu » of l_sep",
            flat_criterion(0.10),
            flat(m, 0.10),
        ),
        Check::soft(
            "« une légère diminution de M_∞ » from l_sep = 0.2 D to 1 D",
            trend_criterion(Direction::Decreasing, 0.0),
            trend(m, Direction::Decreasing, 0.0),
        ),
    ]
}

fn judge_5_11(_mode: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let m = series_of(plan, "d/d₂ 1.1", "M_∞ (K = 20)", results, |r| {
        m_inf(r, 20)
    });
    Judgement {
        checks: checks_5_11(&m),
        tables: vec![table_of("l_sep / D", std::slice::from_ref(&m))],
        plots: vec![plot(
            "fig5_11",
            "Fig 5.11 — M_∞ against l_sep, d/d₂ = 1.1",
            "l_sep / D",
            "M_∞",
            vec![m],
        )],
        notes: Vec::new(),
    }
}

/// One row of Table 5.1 against the equal-volume rule: (d/d₂, N, printed N₂, round(N r³)).
pub fn table_rows() -> Vec<(f64, usize, usize, usize)> {
    let mut v = Vec::new();
    for (r, a, b) in TABLE_5_1 {
        v.push((r, 400, a, equal_volume_n2(400, r)));
        if let Some(b) = b {
            v.push((r, 1000, b, equal_volume_n2(1000, r)));
        }
    }
    v
}

/// The checks of Table 5.1 on its rows (d/d₂, N, printed, computed).
pub fn checks_t5_1(rows: &[(f64, usize, usize, usize)]) -> Vec<Check> {
    let mut out = Vec::new();
    for n in [400usize, 1000] {
        let g: Vec<_> = rows.iter().filter(|r| r.1 == n).collect();
        if g.is_empty() {
            continue;
        }
        let worst = g
            .iter()
            .map(|r| (r.2 as f64 - r.3 as f64).abs())
            .fold(0.0, f64::max);
        let rel = g
            .iter()
            .map(|r| (r.2 as f64 - r.3 as f64).abs() / r.3 as f64)
            .fold(0.0, f64::max);
        let n_p = |r: f64, n2: usize| {
            Percolation {
                second: Some(SecondBlob {
                    size_ratio: r,
                    l_sep_over_d: 1.0,
                    n2,
                }),
                ..Percolation::md(n, 1)
            }
            .n_p()
        };
        let nominal = if n == 400 { 25.0 } else { 63.0 };
        let np_dev = g
            .iter()
            .map(|r| (n_p(r.0, r.2) - nominal).abs() / nominal)
            .fold(0.0, f64::max);
        out.push(Check::hard(
            format!("N = {n}: the printed N₂ are the equal-volume counts round(N (d/d₂)³)"),
            "largest |printed − round(N (d/d₂)³)| within [0, 0.5] (integer equality)",
            in_band(
                "largest difference",
                Ok(Estimate::new(worst, 0.0)),
                0.0,
                0.5,
            ),
        ));
        out.push(Check::soft(
            format!("N = {n}: equal volumes of the two species"),
            "largest relative difference of N₂ from N (d/d₂)³ within 0.5 %",
            in_band(
                "largest relative difference",
                Ok(Estimate::new(rel, 0.0)),
                0.0,
                0.005,
            ),
        ));
        out.push(Check::hard(
            format!("N = {n}: « Le volume total de particules est fixé à la valeur de N_p » ({nominal})"),
            "largest relative deviation of the two species' N_p (printed N₂) from the nominal N_p within 2 %",
            in_band("largest N_p deviation", Ok(Estimate::new(np_dev, 0.0)), 0.0, 0.02),
        ));
    }
    out
}

fn judge_t5_1(_mode: &Mode, _plan: &Plan, _results: &Results) -> Judgement {
    let rows = table_rows();
    let mut t = Table::new(&[
        "d/d₂",
        "N",
        "N₂ printed",
        "round(N (d/d₂)³)",
        "floor(N (d/d₂)³)",
        "difference",
    ]);
    for r in &rows {
        let floor = (r.1 as f64 * r.0.powi(3)).floor() as i64;
        t.row(vec![
            fmt(r.0),
            r.1.to_string(),
            r.2.to_string(),
            r.3.to_string(),
            floor.to_string(),
            (r.2 as i64 - r.3 as i64).to_string(),
        ]);
    }
    let differ = rows.iter().filter(|r| r.2 != r.3).count();
    let below = rows.iter().filter(|r| r.2 < r.3).count();
    let floor_ok = rows
        .iter()
        .filter(|r| (r.1 as f64 * r.0.powi(3)).floor() as usize == r.2)
        .count();
    let worst = rows
        .iter()
        .map(|r| (r.2 as f64 - r.3 as f64).abs() / r.3 as f64)
        .fold(0.0, f64::max);
    Judgement {
        checks: checks_t5_1(&rows),
        tables: vec![t],
        plots: Vec::new(),
        notes: vec![format!(
            "{differ} of {} printed N₂ differ from round(N (d/d₂)³), {below} of them below it (the \
             largest relative difference {:.2} %); floor(N (d/d₂)³) matches {floor_ok} rows, so \
             neither rounding explains the table. The thesis states only the equal-volume rule; \
             the differences are within one or two particles, which moves the volume balance by \
             at most {:.2} %. The runs use round(N (d/d₂)³).",
            rows.len(),
            100.0 * worst,
            100.0 * worst
        )],
    }
}

// ---------------------------------------------------------------------------------------------
// Registry.

const SRC_5: &str = "§5.1, l. 1834";

/// The family's registry entries.
pub static FIGURES: &[FigureSpec] = &[
    FigureSpec {
        id: "5.2",
        title: "lateral distributions of the two species over time",
        claim: "« La figure 5.2 montre la distribution des deux paquets de particules dans la \
                direction perpendiculaire à l'écoulement. » (Both packets spread laterally and \
                merge as they flow; snapshots at t = 0.22–1.30 s, both blobs still in the bed.)",
        source: "§5.1, l. 1842 (text), l. 1854 (caption)",
        thesis_engine: ThesisEngine::Md,
        criteria: "On the snapshot times of Fig 5.2 before the first exit: σ_x of each species \
                   rises with t (weighted slope beyond 2σ; disagrees if reversed beyond 2σ); \
                   |x̄₁ − x̄₂|/(σ₁ + σ₂) falls with t (same test); soft: no exit before 1.30 s.",
        plan: exit_plan,
        judge: judge_5_2,
    },
    FigureSpec {
        id: "5.3",
        title: "exit positions of the two species",
        claim: "« La figure 5.3 montre quant à elle la distribution des deux espèces de billes à \
                la sortie de l'empilement. Cette figure illustre le fait qu'à la sortie du milieu \
                poreux, les particules sont mélangées. » (At the exit the species are mixed.)",
        source: "§5.1, l. 1842; caption l. 1857",
        thesis_engine: ThesisEngine::Md,
        criteria: "Overlap coefficient Σ min(p₁, p₂) of the two species' exit-x histograms \
                   (bins D/2), mean over seeds, in [0.7, 1] at ±2σ (the plan's threshold); \
                   outside disagrees.",
        plan: exit_plan,
        judge: judge_5_3,
    },
    FigureSpec {
        id: "5.4",
        title: "V_stat per species against d/d₂",
        claim: "« Nous observons que la vitesse d'écoulement des particules de type 2 augmente \
                avec le rapport d/d_2. » « la vitesse d'écoulement des particules de type 1 \
                évolue très peu avec le rapport de taille d/d_2 » (Type 2 speeds up with d/d₂, \
                type 1 barely changes.)",
        source: SRC_5,
        thesis_engine: ThesisEngine::Md,
        criteria: "Per N_p: V_stat of type 2 rises with d/d₂ (weighted slope beyond 2σ; \
                   disagrees if reversed beyond 2σ); V_stat of type 1 flat within 10 % (fitted \
                   change and every point, ±2σ). V_stat per species from the species' mean \
                   altitude on its stationary window, ending at the first exit.",
        plan: sweep_plan,
        judge: judge_5_4,
    },
    FigureSpec {
        id: "5.5",
        title: "D_∥ per species against d/d₂",
        claim: "« la dispersion longitudinale est peu dépendante du rapport de taille d/d_2 pour \
                la gamme de rapport de taille D/d et D/d_2 utilisée » (Longitudinal dispersion \
                depends little on d/d₂.)",
        source: "§5.1, l. 1880",
        thesis_engine: ThesisEngine::Md,
        criteria: "Per N_p and species: D_∥ = ½ d⟨Δz²⟩/dt flat within 50 % over d/d₂ (the plan's \
                   tolerance for « peu dépendante »; ±2σ).",
        plan: sweep_plan,
        judge: judge_5_5,
    },
    FigureSpec {
        id: "5.6",
        title: "D_⊥ per species against d/d₂",
        claim: "« Tandis que le coefficient de dispersion D_⊥ des particules de type 1 est \
                indépendant de d/d_2, la figure 5.6 permet de remarquer que la dispersion des \
                particules de type 2 augmente avec le rapport de taille d/d_2. »",
        source: "§5.1, l. 1884",
        thesis_engine: ThesisEngine::Md,
        criteria: "Per N_p: D_⊥ of type 1 flat within 25 % (±2σ); D_⊥ of type 2 rises with \
                   d/d₂ (weighted slope beyond 2σ; disagrees if reversed beyond 2σ).",
        plan: sweep_plan,
        judge: judge_5_6,
    },
    FigureSpec {
        id: "5.7",
        title: "Rose index M(t), l_sep = 0.7 D",
        claim: "« Nous pouvons observer sur la figure 5.7 que l'indice M augmente peu à peu et \
                semble atteindre une valeur limite. » (M rises and seems to reach a limit.)",
        source: "§5.2.2, l. 1955; caption l. 1957",
        thesis_engine: ThesisEngine::Md,
        criteria: "Per d/d₂, M(t) at K = 20 averaged over seeds: rises over the first half of \
                   the sampled time (slope beyond 2σ); soft (« semble »): flat within 6 % over \
                   the last quarter (0.05 at M ≈ 0.8, the plan); M_∞ = mean of the last quarter \
                   in [0.6, 1] at ±2σ. K = 10 and 40 reported beside.",
        plan: fig5_7_plan,
        judge: judge_5_7,
    },
    FigureSpec {
        id: "5.8",
        title: "M against the depth of the packet",
        claim: "« la figure 5.8 montre la valeur de l'indice de mélange suivant la profondeur \
                atteinte par le paquet de particules. La présence de cette valeur stationnaire \
                est donc caractéristique du mélangeur et dépend donc peu de la hauteur de \
                l'empilement. »",
        source: "§5.2.2, l. 1959; caption l. 1962",
        thesis_engine: ThesisEngine::Md,
        criteria: "The packet's centroid goes deeper with time (slope beyond 2σ); the depth at \
                   which M first reaches 90 % of M_∞ (K = 20) lies in the upper three quarters \
                   of the bed (depth/H in [0, 0.75] at ±2σ; a judgement of « dépend peu de la \
                   hauteur »).",
        plan: fig5_7_plan,
        judge: judge_5_8,
    },
    FigureSpec {
        id: "5.9",
        title: "M_∞ against d/d₂",
        claim: "« On constate que le rapport de taille entre les deux types de particules a peu \
                d'influence sur la qualité du mélange. L'indice M_∞ reste constant à une valeur \
                de l'ordre de 0,8. »",
        source: "§5.2.2, l. 1964; caption l. 1967",
        thesis_engine: ThesisEngine::Md,
        criteria: "Per N_p and d/d₂ (l_sep = 1 D): M_∞ at K = 20 in 0.8 ± 0.1 at ±2σ (issue 14 \
                   item 3); per N_p, M_∞ flat within 10 % over d/d₂ (±2σ). K = 10 and 40 \
                   reported beside (soft).",
        plan: sweep_plan,
        judge: judge_5_9,
    },
    FigureSpec {
        id: "5.10",
        title: "M(t) for several l_sep",
        claim: "« On constate que la valeur stationnaire est plus rapidement atteinte lorsque \
                l_sep = 0,3D que lorsque l_sep = 0,5D ou l_sep = 0,7D. »",
        source: "§5.2.2, l. 1972; caption l. 1974",
        thesis_engine: ThesisEngine::Md,
        criteria: "t₉₀ (first sample time with M ≥ 0.9 M_∞, K = 20, error = the sample \
                   interval) rises with l_sep (weighted slope beyond 2σ; disagrees if reversed \
                   beyond 2σ).",
        plan: lsep_plan,
        judge: judge_5_10,
    },
    FigureSpec {
        id: "5.11",
        title: "M_∞ against l_sep",
        claim: "« Bien que nous puissions remarquer une légère diminution de M_∞ lorsque l_sep \
                varie entre 0,2D et 1D, la valeur M_∞ de l'indice de mélange dépend peu de la \
                distance initiale séparant les deux paquets. »",
        source: "§5.2.2, l. 1976; caption l. 1979",
        thesis_engine: ThesisEngine::Md,
        criteria: "M_∞ (K = 20) flat within 10 % over l_sep (±2σ); soft (« légère »): M_∞ falls \
                   with l_sep (slope beyond 2σ).",
        plan: lsep_plan,
        judge: judge_5_11,
    },
    FigureSpec {
        id: "T5.1",
        title: "Table 5.1: N and N₂ per d/d₂",
        claim: "« Lorsque nous changeons le rapport d/d_2, le nombre N_2 de particules de type 2 \
                varie de telle sorte que le volume de particules de type 2 soit égal au volume \
                de particules de type 1. » (N₂ such that both species have equal volumes; the \
                total volume is set by N_p = 25 or 63.)",
        source: "§5.1, Tableau 5.1, l. 1862–1875",
        thesis_engine: ThesisEngine::None,
        criteria: "Per N: every printed N₂ equals round(N (d/d₂)³) (integer equality; a \
                   mismatch is a disagreement with the printed value); soft: equal volumes \
                   within 0.5 %; the N_p of both species within 2 % of the stated 25 or 63.",
        plan: table_plan,
        judge: judge_t5_1,
    },
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::Campaign;
    use crate::registry::evaluate;
    use crate::verdict::Verdict;

    fn s(f: impl Fn(f64) -> f64, xs: &[f64], se: f64) -> Series {
        Series::new(
            "s",
            xs.iter()
                .map(|&x| Point::ok(x, Estimate::new(f(x), se)))
                .collect(),
        )
    }

    #[test]
    fn smoke_plans_and_judges_every_figure() {
        let mode = Mode::of(Size::Smoke);
        let figs: Vec<&FigureSpec> = FIGURES.iter().collect();
        let mut res = Results::default();
        let r = evaluate(&figs, &mode, &Campaign::in_memory(1), &mut res).unwrap();
        assert_eq!(r.len(), FIGURES.len());
        for f in &r {
            assert_ne!(f.verdict, Verdict::NotAttempted, "{}", f.id);
            assert!(!f.judgement.checks.is_empty(), "{}", f.id);
            if f.id != "T5.1" {
                assert!(f.runs > 0, "{}", f.id);
                assert_eq!(f.failed_runs, 0, "{}: {:?}", f.id, f.judgement);
            }
        }
        // The mixing runs recorded M(t) at the three K and both species' moments.
        let rec = res.records().find(|r| !r.probes.mixing.is_empty()).unwrap();
        assert_eq!(rec.probes.mixing.len(), 3);
        assert_eq!(rec.probes.species.len(), 2);
        // T5.1 disagrees with its printed values (they are not round(N (d/d₂)³)).
        let t = r.iter().find(|f| f.id == "T5.1").unwrap();
        assert_eq!(t.verdict, Verdict::Disagrees);
    }

    #[test]
    fn table_5_1_rows_match_the_rule_where_exact() {
        let rows = table_rows();
        assert_eq!(rows.len(), 17);
        // d/d₂ = 1.5 and 2.0 are exact in both the formula and the table.
        assert!(rows.iter().any(|r| r.0 == 1.5 && r.2 == r.3));
        let good: Vec<_> = rows.iter().map(|r| (r.0, r.1, r.3, r.3)).collect();
        for c in checks_t5_1(&good) {
            assert_eq!(c.outcome.verdict, Verdict::Agrees, "{}", c.outcome.measured);
        }
        // A table off by 10 % disagrees on every count.
        let bad: Vec<_> = rows
            .iter()
            .map(|r| (r.0, r.1, r.3 * 11 / 10, r.3))
            .collect();
        assert!(
            checks_t5_1(&bad)
                .iter()
                .all(|c| c.outcome.verdict == Verdict::Disagrees)
        );
    }

    #[test]
    fn m_inf_and_t90_on_a_saturating_curve() {
        let t: Vec<f64> = (0..60).map(|k| k as f64 * INTERVAL).collect();
        let m: Vec<f64> = t.iter().map(|t| 0.8 * (1.0 - (-t / 0.1).exp())).collect();
        let mi = m_inf_of(&m).unwrap();
        assert!((mi.value - 0.8).abs() < 0.01, "{mi:?}");
        let t90 = t90_of(&t, &m).unwrap();
        assert!((t90.value - 0.23).abs() < 0.02, "{t90:?}");
        assert!(m_inf_of(&m[..5]).is_err());
    }

    #[test]
    fn mixing_checks_agree_and_disagree() {
        let xs = [1.1, 1.3, 1.5, 1.7, 2.0];
        let good = s(|_| 0.8, &xs, 0.01);
        assert!(
            checks_5_9(&good)
                .iter()
                .all(|c| c.outcome.verdict == Verdict::Agrees)
        );
        let low = s(|x| 0.4 + 0.1 * x, &xs, 0.01);
        assert!(
            checks_5_9(&low)
                .iter()
                .all(|c| c.outcome.verdict == Verdict::Disagrees)
        );
        // 5.7: a saturating curve agrees; a falling one disagrees.
        let ts: Vec<f64> = (0..40).map(|k| k as f64 * 0.01).collect();
        let rise = s(|t| 0.8 * (1.0 - (-t / 0.05).exp()), &ts, 0.005);
        let c = checks_5_7(&rise, Ok(Estimate::new(0.8, 0.01)));
        assert!(
            c.iter().all(|c| c.outcome.verdict == Verdict::Agrees),
            "{c:?}"
        );
        let fall = s(|t| 0.8 - t, &ts, 0.005);
        let c = checks_5_7(&fall, Ok(Estimate::new(0.45, 0.01)));
        assert_eq!(c[0].outcome.verdict, Verdict::Disagrees);
        assert_eq!(c[2].outcome.verdict, Verdict::Disagrees);
        // 5.10: t₉₀ rising with l_sep agrees, falling disagrees.
        let ls = [0.3, 0.5, 0.7, 1.0];
        assert_eq!(
            checks_5_10(&s(|l| 0.2 + 0.3 * l, &ls, 0.01))[0]
                .outcome
                .verdict,
            Verdict::Agrees
        );
        assert_eq!(
            checks_5_10(&s(|l| 0.6 - 0.3 * l, &ls, 0.01))[0]
                .outcome
                .verdict,
            Verdict::Disagrees
        );
        // 5.11: flat agrees; a steep drop disagrees.
        assert_eq!(
            checks_5_11(&s(|_| 0.8, &ls, 0.005))[0].outcome.verdict,
            Verdict::Agrees
        );
        assert_eq!(
            checks_5_11(&s(|l| 0.95 - 0.4 * l, &ls, 0.005))[0]
                .outcome
                .verdict,
            Verdict::Disagrees
        );
        // 5.8: deepening centroid, plateau reached at a fifth of the bed.
        let depth = s(|t| 10.0 * t, &ts, 0.05);
        let c = checks_5_8(&depth, Ok(Estimate::new(2.0, 0.1)), 14.0);
        assert!(
            c.iter().all(|c| c.outcome.verdict == Verdict::Agrees),
            "{c:?}"
        );
        let c = checks_5_8(&s(|t| -t, &ts, 0.05), Ok(Estimate::new(13.0, 0.1)), 14.0);
        assert!(
            c.iter().all(|c| c.outcome.verdict == Verdict::Disagrees),
            "{c:?}"
        );
    }

    #[test]
    fn species_and_distribution_checks_agree_and_disagree() {
        let xs = [1.1, 1.3, 1.5, 1.7, 2.0];
        let flat1 = s(|_| 0.1, &xs, 0.001);
        let up2 = s(|x| 0.05 * x, &xs, 0.001);
        for o in [SpeciesObs::V, SpeciesObs::DPerp] {
            assert!(
                checks_species(o, &flat1, &up2)
                    .iter()
                    .all(|c| c.outcome.verdict == Verdict::Agrees)
            );
            // Swapped roles: type 1 rising, type 2 falling.
            let down2 = s(|x| 0.2 - 0.05 * x, &xs, 0.001);
            assert!(
                checks_species(o, &up2, &down2)
                    .iter()
                    .all(|c| c.outcome.verdict == Verdict::Disagrees)
            );
        }
        let steep = s(|x| x * x, &xs, 0.001);
        assert!(
            checks_species(SpeciesObs::DPar, &flat1, &flat1)
                .iter()
                .all(|c| c.outcome.verdict == Verdict::Agrees)
        );
        assert!(
            checks_species(SpeciesObs::DPar, &steep, &steep)
                .iter()
                .all(|c| c.outcome.verdict == Verdict::Disagrees)
        );
        // 5.2: spreading and merging agree; shrinking disagrees.
        let ts = [0.22, 0.43, 0.65, 0.87];
        let grow = s(|t| 0.01 + 0.02 * t, &ts, 1e-4);
        let merge = s(|t| 2.0 - t, &ts, 0.01);
        let c = checks_5_2(&grow, &grow, &merge, 1.5);
        assert!(
            c.iter().all(|c| c.outcome.verdict == Verdict::Agrees),
            "{c:?}"
        );
        let c = checks_5_2(&merge, &merge, &grow, 0.5);
        assert!(
            c.iter().all(|c| c.outcome.verdict == Verdict::Disagrees),
            "{c:?}"
        );
        // 5.3: identical samples overlap fully; disjoint ones not at all.
        let a: Vec<f64> = (0..400).map(|k| k as f64 * 1e-4).collect();
        assert!((overlap(&a, &a, 0.004).unwrap() - 1.0).abs() < 1e-12);
        let b: Vec<f64> = a.iter().map(|x| x + 1.0).collect();
        assert!(overlap(&a, &b, 0.004).unwrap() < 1e-12);
        assert_eq!(
            checks_5_3(Ok(Estimate::new(0.9, 0.02)))[0].outcome.verdict,
            Verdict::Agrees
        );
        assert_eq!(
            checks_5_3(Ok(Estimate::new(0.3, 0.02)))[0].outcome.verdict,
            Verdict::Disagrees
        );
    }
}
