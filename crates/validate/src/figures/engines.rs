//! tamis's own cross-checks of its engines (issue 14 item 5 and the plan's quick control):
//! - X1: soft and hard spheres on the same scenes below the ED limit N_p ≈ 175;
//! - X2: the TC model (3.17) on an isolated three-grain pocket, against the closed form of a
//!   simultaneous three-contact impact, and the TC pair rule's effect on ⟨t⟩;
//! - X3: the control of quick mode's MD shortcut (contacts 16× softer, dt = t_c/50) against
//!   the thesis's stiffness and dt = t_c/100 on one scene.

use tamis::event::{EventConfig, EventEngine, EventKindRecord, TcPairRule};
use tamis::scene::EngineKind;
use tamis_analysis::Estimate;
use tamis_core::{
    Bed, DVec3, Domain, Material, MaterialTable, ObserverConfig, PairProps, Particles, StopRule,
    System,
};

use crate::campaign::{Results, RunRecord};
use crate::criteria::{Point, Series, fmt, fmt_est, in_band, ratio_near_one};
use crate::observables::{self, combine};
use crate::registry::{
    FigureSpec, Judgement, Mode, Plan, PlanPoint, Plot, Size, Table, ThesisEngine,
};
use crate::scenes::{BED_D, Percolation};
use crate::sweeps;
use crate::verdict::Check;

// ---------------------------------------------------------------------------------------------
// Shared.

type Obs = fn(&RunRecord) -> Result<Estimate, String>;

/// The four observables compared, with the tolerance of X1 against MD μ = 0.3 and against
/// the μ = 0 twin.
const OBSERVABLES: [(&str, Obs, f64, f64); 4] = [
    ("⟨t⟩", observables::mean_transit, 0.15, 0.10),
    ("V_stat", observables::v_stat, 0.15, 0.10),
    ("D_⊥", observables::d_perp, 0.30, 0.25),
    ("D_∥", observables::d_par, 0.30, 0.25),
];

/// (N_p, N) of an N_p list at D/d 10 (smoke: N 10, 20, 30, the transit family's smoke sweep).
fn np_points(mode: &Mode, nps: &[f64]) -> Vec<(f64, usize)> {
    match mode.size {
        Size::Smoke => [10, 20, 30]
            .iter()
            .map(|&n| (sweeps::md(mode, n).n_p(), n))
            .collect(),
        _ => nps
            .iter()
            .map(|&np| (np, Percolation::n_for(np, 10.0)))
            .collect(),
    }
}

fn point(series: &str, x: f64, p: Percolation, mode: &Mode) -> PlanPoint {
    PlanPoint {
        series: series.into(),
        x,
        runs: sweeps::at_seeds(p, mode),
    }
}

fn series(plan: &Plan, name: &str, results: &Results, f: Obs) -> Series {
    Series::new(
        name,
        plan.series(name)
            .map(|p| observables::point(p, results, f))
            .collect(),
    )
}

fn at(s: &Series, x: f64) -> Result<Estimate, String> {
    s.points
        .iter()
        .find(|p| (p.x - x).abs() < 1e-9)
        .map_or(Err(format!("{}: no point at {}", s.label, fmt(x))), |p| {
            p.y.clone()
        })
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
            row.push(match at(s, x) {
                Ok(e) => fmt_est(e),
                Err(e) => format!("— ({e})"),
            });
        }
        t.row(row);
    }
    t
}

// ---------------------------------------------------------------------------------------------
// X1: soft against hard spheres.

const X1_MD: &str = "MD μ 0.3";
const X1_ED: &str = "ED";
const X1_MU0: &str = "MD μ 0";

fn x1_points(mode: &Mode) -> Vec<(f64, usize)> {
    let nps: Vec<f64> = sweeps::m1_np(mode)
        .into_iter()
        .filter(|np| *np < 175.0)
        .collect();
    np_points(mode, &nps)
}

/// How many of the X1 points get a μ = 0 MD twin (each is a new MD run).
fn x1_mu0(mode: &Mode) -> usize {
    mode.pick(2, 2, usize::MAX)
}

fn plan_x1(mode: &Mode) -> Plan {
    let mut points = Vec::new();
    for (k, (np, n)) in x1_points(mode).into_iter().enumerate() {
        let md = sweeps::md(mode, n);
        points.push(point(X1_MD, np, md, mode));
        points.push(point(
            X1_ED,
            np,
            Percolation {
                engine: EngineKind::Event,
                ..md
            },
            mode,
        ));
        if k < x1_mu0(mode) {
            points.push(point(X1_MU0, np, Percolation { mu: 0.0, ..md }, mode));
        }
    }
    let md = sweeps::md(mode, 1000);
    let mut deviations = md.deviations(14.0, None);
    deviations.push(
        "both engines run the MD scene of the mode (its H/D, box, bed and blob); the ED run \
         ignores the contact stiffness and step, and is frictionless and spin-free as in the \
         thesis's ED"
            .into(),
    );
    if mode.size != Size::Full {
        deviations.push(format!(
            "the μ = 0 twin at the {} smallest N_p only (cost)",
            x1_mu0(mode)
        ));
    }
    Plan {
        points,
        deviations,
        engine: format!(
            "MD (k × {}, dt = t_c/{}) and ED (TC t_c = 1 µs) on the same scenes",
            fmt(md.stiffness),
            md.dt_divisor
        ),
        not_attempted: None,
    }
}

/// X1's checks from the three engines' series of one observable.
pub fn checks_x1(
    name: &str,
    md: &Series,
    ed: &Series,
    mu0: &Series,
    tol: f64,
    tol0: f64,
) -> Vec<Check> {
    let mut v = Vec::new();
    for p in &ed.points {
        v.push(Check::hard(
            format!("{name}: ED against MD μ = 0.3 at N_p = {}", fmt(p.x)),
            format!("ratio within 1 ± {:.0} % at ±2σ", 100.0 * tol),
            ratio_near_one(name, p.y.clone(), at(md, p.x), tol),
        ));
    }
    for p in &mu0.points {
        v.push(Check::hard(
            format!(
                "{name}: ED against the frictionless MD twin at N_p = {}",
                fmt(p.x)
            ),
            format!("ratio within 1 ± {:.0} % at ±2σ", 100.0 * tol0),
            ratio_near_one(name, at(ed, p.x), p.y.clone(), tol0),
        ));
    }
    v
}

fn judge_x1(_mode: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let mut j = Judgement::default();
    for (name, f, tol, tol0) in OBSERVABLES {
        let md = series(plan, X1_MD, results, f);
        let ed = series(plan, X1_ED, results, f);
        let mu0 = series(plan, X1_MU0, results, f);
        j.checks.extend(checks_x1(name, &md, &ed, &mu0, tol, tol0));
        let mut t = table_of("N_p", &[md.clone(), ed.clone(), mu0.clone()]);
        t.header[0] = format!("N_p ({name})");
        j.tables.push(t);
        j.plots.push(Plot {
            name: format!(
                "x1_{}",
                name.replace(['⟨', '⟩'], "t")
                    .replace('⊥', "perp")
                    .replace('∥', "par")
            ),
            title: format!("X1 — {name}: soft against hard spheres"),
            x_label: "N_p".into(),
            y_label: name.into(),
            series: vec![md, ed, mu0],
        });
    }
    j
}

// ---------------------------------------------------------------------------------------------
// X2: the TC model on a three-grain pocket.

/// Restitution of the pocket experiments (issue 14 item 5).
pub const POCKET_E: f64 = 0.5;

/// Impact speed of the dropped grain, m/s.
const POCKET_V: f64 = 0.5;

/// Time after the first contact over which the impact's collisions are counted, s (100 t_c).
const POCKET_WINDOW: f64 = 1e-4;

/// The pocket's partners.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pocket {
    /// Three fixed bed spheres D in contact, grain d = D/5 (it cannot pass the throat:
    /// D/d = 5 < 6.46).
    Bed,
    /// Three free particles d in contact, grain d (a pocket in a dense blob; the TC pair
    /// rule decides).
    Particles,
}

/// TC setting of a pocket run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tc {
    /// TC on with a pair rule.
    On(TcPairRule),
    /// t_c = 0.
    Off,
}

/// What a pocket impact measured.
#[derive(Debug, Clone, PartialEq)]
pub struct PocketImpact {
    /// Fraction of the impact kinetic energy kept (1 − dissipated / ½ m v²).
    pub kept: f64,
    /// Collisions within the window.
    pub collisions: usize,
    /// How the run ended early, if it did (e.g. a stall without TC).
    pub note: Option<String>,
}

/// cos θ of the grain's contact normals with vertical.
fn pocket_cos(kind: Pocket) -> f64 {
    let (big, small) = match kind {
        Pocket::Bed => (0.5 * BED_D, 0.1 * BED_D),
        Pocket::Particles => (0.05 * BED_D, 0.05 * BED_D),
    };
    let rho = 2.0 * big / 3f64.sqrt();
    (1.0 - (rho / (big + small)).powi(2)).sqrt()
}

/// The closed form of a simultaneous, symmetric, frictionless impact with Newton's
/// restitution `e` at each of the three contacts: the kinetic energy kept. Fixed partners: the
/// grain rebounds vertically at e v, so e². Free partners of the grain's mass, contact normals
/// at cos θ = c from vertical: equal impulses J with J/m = v c (1+e)/(1+3c²), grain velocity
/// u = −v + 3cJ/m, so (u² + 3 (J/m)²)/v².
pub fn pocket_closed_form(kind: Pocket, e: f64) -> f64 {
    match kind {
        Pocket::Bed => e * e,
        Pocket::Particles => {
            let c = pocket_cos(kind);
            let j = c * (1.0 + e) / (1.0 + 3.0 * c * c);
            let u = -1.0 + 3.0 * c * j;
            u * u + 3.0 * j * j
        }
    }
}

/// Drops one grain symmetrically onto a three-grain pocket on the event engine and measures
/// the kinetic energy it kept (all particles counted for free partners).
pub fn pocket_impact(kind: Pocket, tc: Tc, e: f64) -> Result<PocketImpact, String> {
    let err = |e: &dyn std::fmt::Display| e.to_string();
    let lx = 0.1;
    let mut mats = MaterialTable::new(
        vec![Material::steel(), Material::glass()],
        PairProps::smooth(e),
    )
    .map_err(|e| err(&e))?;
    mats.set_pair(0, 1, PairProps::smooth(e))
        .map_err(|e| err(&e))?;
    let (cx, cy, zb) = (0.5 * lx, 0.5 * lx, 0.1);
    let mut bed = Bed::new();
    let mut parts = Particles::new(false);
    let steel = Material::steel();
    let (big, small) = match kind {
        Pocket::Bed => (0.5 * BED_D, 0.1 * BED_D),
        Pocket::Particles => (0.05 * BED_D, 0.05 * BED_D),
    };
    // Partners a hair apart so that no two start overlapped.
    let rho = 2.0 * big * (1.0 + 1e-9) / 3f64.sqrt();
    for k in 0..3 {
        let phi = std::f64::consts::FRAC_PI_2 + k as f64 * 2.0 * std::f64::consts::PI / 3.0;
        let p = DVec3::new(cx + rho * phi.cos(), cy + rho * phi.sin(), zb);
        match kind {
            Pocket::Bed => bed.push(p, big, 1),
            Pocket::Particles => {
                parts.push(k as u32 + 1, p, DVec3::ZERO, big, steel.sphere_mass(big), 0)
            }
        }
    }
    let zc = zb + ((big + small).powi(2) - rho * rho).sqrt();
    let gap = 1e-7;
    let m = steel.sphere_mass(small);
    parts.push(
        0,
        DVec3::new(cx, cy, zc + gap),
        DVec3::new(0.0, 0.0, -POCKET_V),
        small,
        m,
        0,
    );
    let system = System {
        domain: Domain::laterally_periodic(lx, lx, 0.2).map_err(|e| err(&e))?,
        materials: mats,
        bed,
        particles: parts,
        time: 0.0,
    };
    let cfg = EventConfig {
        t_c: match tc {
            Tc::On(_) => 1e-6,
            Tc::Off => 0.0,
        },
        tc_pair_rule: match tc {
            Tc::On(r) => r,
            Tc::Off => TcPairRule::Either,
        },
        rest: None,
        ..EventConfig::default()
    };
    let observe = ObserverConfig {
        exit_floor_z: 0.0,
        ..ObserverConfig::none()
    };
    let stop = StopRule {
        time_cap: 0.05,
        ..StopRule::default()
    };
    let mut eng = EventEngine::new(system, cfg, observe, stop).map_err(|e| err(&e))?;
    let e0 = eng.mechanical_energy();
    // The kinetic energy at contact: the start's plus the fall through the gap.
    let ke0 = 0.5 * m * POCKET_V * POCKET_V + m * cfg.gravity * gap;
    let mut first: Option<f64> = None;
    let mut after = e0;
    let mut collisions = 0usize;
    let mut note = None;
    for _ in 0..200_000 {
        match eng.step() {
            Ok(Some(rec)) => {
                let hit = matches!(
                    rec.kind,
                    EventKindRecord::ParticleGrain { .. }
                        | EventKindRecord::ParticleParticle { .. }
                );
                if let Some(t1) = first
                    && rec.time > t1 + POCKET_WINDOW
                {
                    break;
                }
                if hit {
                    first.get_or_insert(rec.time);
                    collisions += 1;
                    after = eng.mechanical_energy();
                }
            }
            Ok(None) => break,
            Err(e) => {
                note = Some(format!(
                    "the engine stopped after {collisions} collisions: {e}"
                ));
                break;
            }
        }
    }
    if first.is_none() {
        return Err("the grain never touched the pocket".into());
    }
    Ok(PocketImpact {
        kept: 1.0 - (e0 - after) / ke0,
        collisions,
        note,
    })
}

const X2_EITHER: &str = "ED, TC rule either";
const X2_BOTH: &str = "ED, TC rule both";

fn x2_points(mode: &Mode) -> Vec<(f64, usize)> {
    np_points(
        mode,
        &mode.pick(vec![], vec![20.0, 60.0, 120.0], sweeps::e1_np(mode)),
    )
}

fn plan_x2(mode: &Mode) -> Plan {
    let mut points = Vec::new();
    for (np, n) in x2_points(mode) {
        let ed = sweeps::ed(mode, n);
        points.push(point(X2_EITHER, np, ed, mode));
        points.push(point(
            X2_BOTH,
            np,
            Percolation {
                tc_pair_rule: Some(TcPairRule::Both),
                ..ed
            },
            mode,
        ));
    }
    Plan {
        points,
        deviations: sweeps::ed(mode, 1000).deviations(14.0, None),
        engine: "ED (tamis_event) directly for the pockets; ED percolation scenes for ⟨t⟩".into(),
        not_attempted: None,
    }
}

/// One row of X2's pocket table.
#[derive(Debug, Clone, PartialEq)]
pub struct PocketRow {
    /// Partners.
    pub kind: Pocket,
    /// TC setting.
    pub tc: Tc,
    /// The measurement, or why it failed.
    pub impact: Result<PocketImpact, String>,
}

fn pocket_word(kind: Pocket) -> &'static str {
    match kind {
        Pocket::Bed => "three fixed bed spheres D, grain D/5",
        Pocket::Particles => "three free particles d, grain d",
    }
}

fn tc_word(tc: Tc) -> &'static str {
    match tc {
        Tc::On(TcPairRule::Either) => "TC, rule either",
        Tc::On(TcPairRule::Both) => "TC, rule both",
        Tc::Off => "no TC",
    }
}

/// X2's checks: each pocket row against the closed form (±0.05 of the impact energy; TC off is
/// reported only), and ⟨t⟩ with rule both against rule either (±5 %).
pub fn checks_x2(rows: &[PocketRow], either: &Series, both: &Series) -> Vec<Check> {
    let mut v = Vec::new();
    for r in rows {
        let want = pocket_closed_form(r.kind, POCKET_E);
        let claim = format!(
            "{}, {}: kinetic energy kept as in a simultaneous three-contact impact",
            pocket_word(r.kind),
            tc_word(r.tc)
        );
        let crit = format!(
            "kept fraction within {} ± 0.05 (the closed form at e = {POCKET_E})",
            fmt(want)
        );
        let o = in_band(
            "kept fraction",
            r.impact
                .as_ref()
                .map(|i| Estimate::new(i.kept, 0.0))
                .map_err(|e| e.clone()),
            want - 0.05,
            want + 0.05,
        );
        v.push(match r.tc {
            Tc::Off => Check::soft(claim, crit, o),
            Tc::On(_) => Check::hard(claim, crit, o),
        });
    }
    for p in &both.points {
        v.push(Check::hard(
            format!("⟨t⟩ at N_p = {}: TC rule both against either", fmt(p.x)),
            "ratio within 1 ± 5 % at ±2σ (a judgement: the size of the smallest trends the ED figures resolve)",
            ratio_near_one("⟨t⟩", p.y.clone(), at(either, p.x), 0.05),
        ));
    }
    v
}

fn pocket_rows() -> Vec<PocketRow> {
    let mut v = Vec::new();
    for kind in [Pocket::Bed, Pocket::Particles] {
        for tc in [
            Tc::On(TcPairRule::Either),
            Tc::On(TcPairRule::Both),
            Tc::Off,
        ] {
            v.push(PocketRow {
                kind,
                tc,
                impact: pocket_impact(kind, tc, POCKET_E),
            });
        }
    }
    v
}

fn judge_x2(_mode: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let rows = pocket_rows();
    let either = series(plan, X2_EITHER, results, observables::mean_transit);
    let both = series(plan, X2_BOTH, results, observables::mean_transit);
    let mut t = Table::new(&[
        "pocket",
        "TC",
        "kept (measured)",
        "kept (closed form)",
        "collisions",
        "note",
    ]);
    for r in &rows {
        let (k, c, n) = match &r.impact {
            Ok(i) => (
                fmt(i.kept),
                i.collisions.to_string(),
                i.note.clone().unwrap_or_default(),
            ),
            Err(e) => ("—".into(), "—".into(), e.clone()),
        };
        t.row(vec![
            pocket_word(r.kind).into(),
            tc_word(r.tc).into(),
            k,
            fmt(pocket_closed_form(r.kind, POCKET_E)),
            c,
            n,
        ]);
    }
    let mut notes = Vec::new();
    let kept = |kind, tc| {
        rows.iter()
            .find(|r| r.kind == kind && r.tc == tc)
            .and_then(|r| r.impact.as_ref().ok())
            .map(|i| i.kept)
    };
    if let (Some(a), Some(b)) = (
        kept(Pocket::Bed, Tc::On(TcPairRule::Either)),
        kept(Pocket::Bed, Tc::On(TcPairRule::Both)),
    ) {
        notes.push(format!(
            "Bed pocket: kept {} with rule either, {} with rule both: the pair rule only \
             decides particle–particle collisions, a collision with a bed sphere is elastic \
             whenever the grain itself collided less than t_c ago.",
            fmt(a),
            fmt(b)
        ));
    }
    let ratios: Vec<String> = both
        .points
        .iter()
        .filter_map(|p| {
            let (a, b) = (p.y.as_ref().ok()?, at(&either, p.x).ok()?);
            Some(format!("{} at N_p {}", fmt(a.value / b.value), fmt(p.x)))
        })
        .collect();
    if !ratios.is_empty() {
        notes.push(format!("⟨t⟩(both)/⟨t⟩(either): {}.", ratios.join(", ")));
    }
    Judgement {
        checks: checks_x2(&rows, &either, &both),
        tables: vec![t, table_of("N_p (⟨t⟩, s)", &[either.clone(), both.clone()])],
        plots: vec![Plot {
            name: "x2_tc_rule".into(),
            title: "X2 — ⟨t⟩ under the two TC pair rules".into(),
            x_label: "N_p".into(),
            y_label: "⟨t⟩ (s)".into(),
            series: vec![either, both],
        }],
        notes,
    }
}

// ---------------------------------------------------------------------------------------------
// X3: the control of quick mode's softened MD.

const X3_SOFT: &str = "MD softened (quick)";
const X3_STIFF: &str = "MD thesis stiffness";

/// The control's soft scene (the quick MD scene at N_p 5, shared with the M1 sweep) and its
/// stiff twin.
fn x3_pair(mode: &Mode) -> (f64, Percolation, Percolation) {
    // Full mode runs MD at the thesis's stiffness already; the control is of quick's scenes.
    let q = match mode.size {
        Size::Full => Mode {
            size: Size::Quick,
            ..*mode
        },
        _ => *mode,
    };
    let (np, n) = np_points(&q, &[5.0])[0];
    let soft = sweeps::md(&q, n);
    let stiff = match mode.size {
        // Smoke: the code path only (a 4× softening at t_c/50 keeps it cheap).
        Size::Smoke => Percolation {
            stiffness: 0.25,
            ..soft
        },
        _ => Percolation {
            stiffness: 1.0,
            dt_divisor: 100.0,
            ..soft
        },
    };
    (np, soft, stiff)
}

fn plan_x3(mode: &Mode) -> Plan {
    let (np, soft, stiff) = x3_pair(mode);
    let mut deviations = vec![format!(
        "N = {} (N_p {}; the plan's q6 asks for N = 500: the stiff twin costs 8× the soft one \
         per particle, ≈ 1.5 core-min per seed at N = {} against ≈ 5 at 500)",
        soft.n,
        fmt(np),
        soft.n
    )];
    deviations.extend(stiff.deviations(14.0, None));
    Plan {
        points: vec![
            point(X3_SOFT, np, soft, mode),
            point(X3_STIFF, np, stiff, mode),
        ],
        deviations,
        engine: format!(
            "MD: k × {} at dt = t_c/{} against k × {} at dt = t_c/{}",
            fmt(soft.stiffness),
            soft.dt_divisor,
            fmt(stiff.stiffness),
            stiff.dt_divisor
        ),
        not_attempted: None,
    }
}

/// Per-seed ratios soft/stiff of `f` (same seed = same bed and blob), combined over seeds.
fn paired_ratio(
    soft: &PlanPoint,
    stiff: &PlanPoint,
    results: &Results,
    f: Obs,
) -> Result<Estimate, String> {
    let mut v = Vec::new();
    for (k, (a, b)) in soft.runs.iter().zip(&stiff.runs).enumerate() {
        let a = results
            .get(a)
            .and_then(f)
            .map_err(|e| format!("seed {k} soft: {e}"))?;
        let b = results
            .get(b)
            .and_then(f)
            .map_err(|e| format!("seed {k} stiff: {e}"))?;
        let r = a.value / b.value;
        let se =
            r.abs() * ((a.std_error / a.value).powi(2) + (b.std_error / b.value).powi(2)).sqrt();
        v.push(Estimate::new(r, se));
    }
    combine(&v).ok_or_else(|| "no runs".into())
}

/// X3's checks from the paired ratios (⟨t⟩, V_stat, D_⊥, D_∥).
pub fn checks_x3(ratios: &[(&str, Result<Estimate, String>)]) -> Vec<Check> {
    ratios
        .iter()
        .map(|(name, r)| {
            let tol = match *name {
                "⟨t⟩" | "V_stat" => 0.05,
                _ => 0.15,
            };
            let o = ratio_near_one(name, r.clone(), Ok(Estimate::new(1.0, 0.0)), tol);
            let claim = format!("{name}: the softened quick MD matches the thesis's stiffness");
            let crit = format!(
                "paired per-seed ratio soft/stiff within 1 ± {:.0} % at ±2σ (plan §3 q6)",
                100.0 * tol
            );
            if *name == "D_∥" {
                // The plan bounds ⟨t⟩, V_stat and D_⊥ only.
                Check::soft(claim, crit, o)
            } else {
                Check::hard(claim, crit, o)
            }
        })
        .collect()
}

fn judge_x3(_mode: &Mode, plan: &Plan, results: &Results) -> Judgement {
    let (Some(soft), Some(stiff)) = (plan.series(X3_SOFT).next(), plan.series(X3_STIFF).next())
    else {
        return Judgement::default();
    };
    let ratios: Vec<(&str, Result<Estimate, String>)> = OBSERVABLES
        .iter()
        .map(|(n, f, _, _)| (*n, paired_ratio(soft, stiff, results, *f)))
        .collect();
    let mut t = Table::new(&["observable", X3_SOFT, X3_STIFF, "paired ratio"]);
    for ((name, f, _, _), (_, r)) in OBSERVABLES.iter().zip(&ratios) {
        let show = |p: Point| match p.y {
            Ok(e) => fmt_est(e),
            Err(e) => format!("— ({e})"),
        };
        t.row(vec![
            name.to_string(),
            show(observables::point(soft, results, *f)),
            show(observables::point(stiff, results, *f)),
            r.as_ref()
                .map_or_else(|e| format!("— ({e})"), |e| fmt_est(*e)),
        ]);
    }
    let walls: Vec<f64> = [soft, stiff]
        .iter()
        .map(|p| {
            p.runs
                .iter()
                .filter_map(|s| results.get(s).ok())
                .map(|r| r.wall_s)
                .sum()
        })
        .collect();
    Judgement {
        checks: checks_x3(&ratios),
        tables: vec![t],
        plots: Vec::new(),
        notes: vec![format!(
            "Engine wall time over the seeds: softened {} s, stiff {} s.",
            fmt(walls[0]),
            fmt(walls[1])
        )],
    }
}

// ---------------------------------------------------------------------------------------------
// Registry.

/// The family's registry entries.
pub static FIGURES: &[FigureSpec] = &[
    FigureSpec {
        id: "X1",
        title: "soft against hard spheres on the same scenes",
        claim: "« Les résultats propres aux simulations numériques […] bénéficieront ainsi d'une \
                confrontation entre les deux techniques de simulations mises au point au cours \
                de cette thèse. » (Results only simulations can give are cross-checked between \
                the two engines.) The ED is limited to N_p < 175 because « une des hypothèses de \
                base de la technique Event-Driven est de considérer les collisions comme \
                binaires et instantanées » (l. 1662): below it, the two engines are expected to \
                agree.",
        source: "§4.1, l. 1554; §4.2.2, l. 1662",
        thesis_engine: ThesisEngine::Both,
        criteria: "Per N_p below 175 and per observable (⟨t⟩, V_stat, D_⊥, D_∥), the ratio \
                   ED/MD on the same scene (same bed, blob and seed): against MD μ = 0.3 within \
                   1 ± 15 % for ⟨t⟩ and V_stat and 1 ± 30 % for D_⊥ and D_∥; against the \
                   frictionless MD twin within 1 ± 10 % and 1 ± 25 % (the plan's 4.16 tolerances \
                   for V, widened for the dispersion coefficients, which carry larger errors). \
                   ±2σ inside agrees, outside disagrees.",
        plan: plan_x1,
        judge: judge_x1,
    },
    FigureSpec {
        id: "X2",
        title: "the TC model on a three-grain pocket, and the TC pair rule",
        claim: "« Une manière élégante de remédier au collapse inélastique […] est connue sous le \
                nom de modèle TC (Luding, 1998a). Cette variante du modèle IHS offre la \
                possibilité de remédier au collapse inélastique, il permet aussi de simuler des \
                contacts à plus de deux particules. » (The TC model cures inelastic collapse and \
                also simulates contacts of more than two particles.) Issue 14 item 5: with TC, a \
                grain landing in a three-grain pocket kept 94 % of its kinetic energy at e = 0.5 \
                (3 % without TC).",
        source: "§3.4.4, l. 1186, (3.17) l. 1192",
        thesis_engine: ThesisEngine::Ed,
        criteria: "A grain dropped at 0.5 m/s symmetrically onto three touching grains at e = 0.5 \
                   (a bed pocket: three fixed spheres D, grain D/5; a blob pocket: three free \
                   particles d, grain d): the kinetic energy kept within ±0.05 of the closed form \
                   of a simultaneous frictionless three-contact impact (bed e² = 0.25; free \
                   partners 0.5), for each TC pair rule (hard) and without TC (reported). Then \
                   ⟨t⟩ of ED percolation with rule both against rule either within 1 ± 5 % at \
                   ±2σ per N_p (a judgement: the smallest trends the ED figures resolve).",
        plan: plan_x2,
        judge: judge_x2,
    },
    FigureSpec {
        id: "X3",
        title: "control of quick mode's softened MD",
        claim: "tamis's quick mode runs MD with contacts 16× softer (t_c × 4) at dt = t_c/50 \
                instead of the thesis's k_npg = 2e5, k_npp = 5e5 N/m and dt = t_c/100 (§3.5.3); \
                the plan (§3 q6) requires the shortcut to move ⟨t⟩ and V_stat by at most 5 % and \
                D_⊥ by at most 15 %.",
        source: "§3.5.3, l. 1393 (dt = t_c/100); validation plan §3 q6",
        thesis_engine: ThesisEngine::Md,
        criteria: "One dilute MD scene (N_p 5) run softened (quick) and at the thesis's stiffness \
                   with dt = t_c/100, same seeds; the per-seed ratio soft/stiff combined over \
                   seeds: ⟨t⟩ and V_stat within 1 ± 5 %, D_⊥ within 1 ± 15 % at ±2σ (plan §3 q6; \
                   outside disagrees); D_∥ reported within 1 ± 15 %.",
        plan: plan_x3,
        judge: judge_x3,
    },
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::Campaign;
    use crate::registry::evaluate;
    use crate::verdict::Verdict;

    fn s(label: &str, pts: &[(f64, f64, f64)]) -> Series {
        Series::new(
            label,
            pts.iter()
                .map(|&(x, y, e)| Point::ok(x, Estimate::new(y, e)))
                .collect(),
        )
    }

    #[test]
    fn smoke_plans_and_judges_every_figure() {
        let mode = Mode::of(Size::Smoke);
        let figs: Vec<&FigureSpec> = FIGURES.iter().collect();
        let r = evaluate(
            &figs,
            &mode,
            &Campaign::in_memory(1),
            &mut Results::default(),
        )
        .unwrap();
        assert_eq!(r.len(), 3);
        for f in &r {
            assert_ne!(f.verdict, Verdict::NotAttempted, "{}", f.id);
            assert!(!f.judgement.checks.is_empty(), "{}", f.id);
            assert!(f.runs > 0, "{}", f.id);
            assert_eq!(f.failed_runs, 0, "{}", f.id);
        }
        // X1: 3 ED points and 2 μ = 0 twins per observable.
        assert_eq!(r[0].judgement.checks.len(), 4 * 5);
    }

    #[test]
    fn pocket_closed_forms() {
        assert!((pocket_closed_form(Pocket::Bed, 0.5) - 0.25).abs() < 1e-12);
        assert!((pocket_closed_form(Pocket::Particles, 0.5) - 0.5).abs() < 1e-6);
        // Elastic impacts keep everything.
        assert!((pocket_closed_form(Pocket::Particles, 1.0) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn pocket_measurements_are_physical() {
        // Elastic: nothing is dissipated, whatever the TC setting.
        for kind in [Pocket::Bed, Pocket::Particles] {
            let i = pocket_impact(kind, Tc::On(TcPairRule::Either), 1.0).unwrap();
            assert!((i.kept - 1.0).abs() < 1e-3, "{kind:?}: {i:?}");
            assert!(i.collisions >= 3, "{i:?}");
        }
        // Free partners with rule both: every contact inelastic, so no more energy kept than
        // the simultaneous impact (sequential binary impacts dissipate at least as much here).
        let both = pocket_impact(Pocket::Particles, Tc::On(TcPairRule::Both), 0.5).unwrap();
        let either = pocket_impact(Pocket::Particles, Tc::On(TcPairRule::Either), 0.5).unwrap();
        assert!(either.kept > both.kept, "{either:?} {both:?}");
    }

    #[test]
    fn checks_agree_and_disagree() {
        // X1.
        let md = s("md", &[(5.0, 2.0, 0.02), (20.0, 1.9, 0.02)]);
        let ed_ok = s("ed", &[(5.0, 2.02, 0.02), (20.0, 1.88, 0.02)]);
        let ed_bad = s("ed", &[(5.0, 3.0, 0.02), (20.0, 2.9, 0.02)]);
        let c = checks_x1("⟨t⟩", &md, &ed_ok, &md, 0.15, 0.10);
        assert!(
            c.iter().all(|c| c.outcome.verdict == Verdict::Agrees),
            "{c:?}"
        );
        let c = checks_x1("⟨t⟩", &md, &ed_bad, &md, 0.15, 0.10);
        assert!(
            c.iter().all(|c| c.outcome.verdict == Verdict::Disagrees),
            "{c:?}"
        );
        // X2.
        let rows = |kept: f64| -> Vec<PocketRow> {
            [Pocket::Bed, Pocket::Particles]
                .iter()
                .map(|&kind| PocketRow {
                    kind,
                    tc: Tc::On(TcPairRule::Either),
                    impact: Ok(PocketImpact {
                        kept: if kind == Pocket::Bed { kept } else { 0.5 },
                        collisions: 3,
                        note: None,
                    }),
                })
                .collect()
        };
        let c = checks_x2(&rows(0.26), &md, &ed_ok);
        assert!(
            c.iter().all(|c| c.outcome.verdict == Verdict::Agrees),
            "{c:?}"
        );
        let c = checks_x2(&rows(0.94), &md, &ed_bad);
        assert_eq!(c[0].outcome.verdict, Verdict::Disagrees);
        assert!(
            c[2..]
                .iter()
                .all(|c| c.outcome.verdict == Verdict::Disagrees)
        );
        // X3.
        let near = vec![
            ("⟨t⟩", Ok(Estimate::new(1.01, 0.01))),
            ("V_stat", Ok(Estimate::new(0.99, 0.01))),
            ("D_⊥", Ok(Estimate::new(1.05, 0.03))),
        ];
        assert!(
            checks_x3(&near)
                .iter()
                .all(|c| c.outcome.verdict == Verdict::Agrees)
        );
        let far = vec![
            ("⟨t⟩", Ok(Estimate::new(1.2, 0.01))),
            ("V_stat", Ok(Estimate::new(0.8, 0.01))),
            ("D_⊥", Ok(Estimate::new(1.5, 0.03))),
        ];
        assert!(
            checks_x3(&far)
                .iter()
                .all(|c| c.outcome.verdict == Verdict::Disagrees)
        );
    }
}
