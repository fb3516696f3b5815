//! The figure registry: one [`FigureSpec`] per numerical figure and table of the thesis, and
//! the driver that plans their runs, runs them once each through a [`Campaign`], judges them,
//! and adds seeds to a figure whose verdict is still inconclusive (up to [`Mode::max_seeds`]).

use serde::{Deserialize, Serialize};

use crate::campaign::{Campaign, Results, RunSpec, StoreError};
use crate::criteria::Series;
use crate::verdict::{Check, Verdict, figure_verdict};

/// How large the runs are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Size {
    /// Tiny scenes that exercise every figure's plan, runs and criteria in CI (minutes). Its
    /// verdicts are about the pipeline, never about the thesis.
    Smoke,
    /// Reduced sizes and heights (tens of minutes on 2 cores); every deviation is printed.
    Quick,
    /// The thesis's sizes, heights and sweeps (the campaign; days on 2 cores).
    Full,
}

impl Size {
    /// Lower-case name.
    pub fn word(self) -> &'static str {
        match self {
            Self::Smoke => "smoke",
            Self::Quick => "quick",
            Self::Full => "full",
        }
    }
}

/// The mode a figure is planned for.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Mode {
    /// Run size.
    pub size: Size,
    /// Seeds per point in this round.
    pub seeds: usize,
    /// Seeds per point a figure may grow to while inconclusive.
    pub max_seeds: usize,
    /// First seed (seed k of a point is `base_seed + k`).
    pub base_seed: u64,
}

impl Mode {
    /// The defaults of a size: smoke 1 seed and quick 2, neither growing (quick must finish
    /// within 45 min on 2 cores: one round of 2 seeds takes 35–41, a second round to 4
    /// seeds about 30 more; `--max-seeds 4` asks for it); full 3 growing to 12.
    pub fn of(size: Size) -> Self {
        let (seeds, max_seeds) = match size {
            Size::Smoke => (1, 1),
            Size::Quick => (2, 2),
            Size::Full => (3, 12),
        };
        Self {
            size,
            seeds,
            max_seeds,
            base_seed: 1,
        }
    }

    /// `smoke`, `quick` or `full` by size.
    pub fn pick<T>(&self, smoke: T, quick: T, full: T) -> T {
        match self.size {
            Size::Smoke => smoke,
            Size::Quick => quick,
            Size::Full => full,
        }
    }

    /// The seeds of this round.
    pub fn seed_list(&self) -> Vec<u64> {
        (0..self.seeds as u64).map(|k| self.base_seed + k).collect()
    }
}

/// The engine the thesis used for a figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ThesisEngine {
    /// Soft spheres (molecular dynamics, §3.5).
    Md,
    /// Event-driven hard spheres (§3.4).
    Ed,
    /// Both (Fig 4.16).
    Both,
    /// The packing generator alone (§3.3).
    Packing,
    /// No engine: a table or formula.
    None,
    /// Not stated in the thesis.
    Unstated,
}

impl ThesisEngine {
    /// Short name.
    pub fn word(self) -> &'static str {
        match self {
            Self::Md => "MD",
            Self::Ed => "ED",
            Self::Both => "ED + MD",
            Self::Packing => "packing",
            Self::None => "–",
            Self::Unstated => "unstated",
        }
    }
}

/// One point of a figure's plan: a series label, an abscissa, and the runs (one per seed)
/// whose observable is averaged into the point.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanPoint {
    /// Series the point belongs to (e.g. "N = 1000").
    pub series: String,
    /// Abscissa.
    pub x: f64,
    /// Its runs.
    pub runs: Vec<RunSpec>,
}

/// What a figure needs for one mode.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Plan {
    /// The points and their runs.
    pub points: Vec<PlanPoint>,
    /// How the scenes differ from the thesis's, one sentence each.
    pub deviations: Vec<String>,
    /// The engine(s) tamis uses for it.
    pub engine: String,
    /// Set when the figure is not run in this mode, with the reason.
    pub not_attempted: Option<String>,
}

impl Plan {
    /// A plan that runs nothing, with the reason.
    pub fn not_attempted(why: impl Into<String>) -> Self {
        Self {
            not_attempted: Some(why.into()),
            ..Self::default()
        }
    }

    /// Every run of the plan.
    pub fn runs(&self) -> impl Iterator<Item = &RunSpec> {
        self.points.iter().flat_map(|p| p.runs.iter())
    }

    /// The points of `series`.
    pub fn series<'a>(&'a self, series: &'a str) -> impl Iterator<Item = &'a PlanPoint> + 'a {
        self.points.iter().filter(move |p| p.series == series)
    }
}

/// A simple table for the report.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Table {
    /// Column headers.
    pub header: Vec<String>,
    /// Rows.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these headers.
    pub fn new(header: &[&str]) -> Self {
        Self {
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Adds a row.
    pub fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells);
    }
}

/// A plot for the report: series of points with error bars.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Plot {
    /// File stem (e.g. "fig4_13").
    pub name: String,
    /// Title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
}

/// What a figure's judge returns.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Judgement {
    /// The checks (hard and soft).
    pub checks: Vec<Check>,
    /// Tables of the measured points.
    pub tables: Vec<Table>,
    /// Plots.
    pub plots: Vec<Plot>,
    /// Measured facts worth a line (each computed from the runs).
    pub notes: Vec<String>,
}

/// One registry entry.
pub struct FigureSpec {
    /// Figure id as the thesis numbers it ("4.13", "5.9", "J9" for JSTAT Fig 9, "T5.1").
    pub id: &'static str,
    /// Short title.
    pub title: &'static str,
    /// The claim, quoted from the thesis (French) with an English gloss.
    pub claim: &'static str,
    /// Where: section, page or line of `lomine-2007.txt`, equation.
    pub source: &'static str,
    /// The engine the thesis used.
    pub thesis_engine: ThesisEngine,
    /// The criteria, in words, fixed before any run.
    pub criteria: &'static str,
    /// The runs for a mode.
    pub plan: fn(&Mode) -> Plan,
    /// The verdict from the runs.
    pub judge: fn(&Mode, &Plan, &Results) -> Judgement,
}

impl std::fmt::Debug for FigureSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FigureSpec").field("id", &self.id).finish()
    }
}

/// A judged figure.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureResult {
    /// Figure id.
    pub id: &'static str,
    /// Title.
    pub title: &'static str,
    /// The thesis's claim.
    pub claim: &'static str,
    /// Where in the thesis.
    pub source: &'static str,
    /// Thesis engine.
    pub thesis_engine: ThesisEngine,
    /// Engine(s) tamis used.
    pub engine: String,
    /// Criteria in words.
    pub criteria: &'static str,
    /// The figure's verdict.
    pub verdict: Verdict,
    /// Why not attempted, if so.
    pub not_attempted: Option<String>,
    /// Deviations from the thesis's scenes.
    pub deviations: Vec<String>,
    /// The judgement.
    pub judgement: Judgement,
    /// Seeds per point used.
    pub seeds: usize,
    /// Runs the figure used.
    pub runs: usize,
    /// Failed runs among them.
    pub failed_runs: usize,
    /// Engine wall time of its runs, s (shared runs counted in every figure that uses them).
    pub run_wall_s: f64,
}

/// Plans, runs and judges `figures` in rounds: round one at `mode.seeds` seeds; each later
/// round doubles the seeds of the figures still inconclusive, up to `mode.max_seeds`. Runs
/// shared between figures (same key) run once.
///
/// # Errors
/// [`StoreError`] if a finished run cannot be stored.
pub fn evaluate(
    figures: &[&FigureSpec],
    mode: &Mode,
    campaign: &Campaign,
    results: &mut Results,
) -> Result<Vec<FigureResult>, StoreError> {
    let mut seeds: Vec<usize> = vec![mode.seeds.max(1); figures.len()];
    let mut out: Vec<Option<FigureResult>> = vec![None; figures.len()];
    let mut pending: Vec<usize> = (0..figures.len()).collect();
    while !pending.is_empty() {
        let plans: Vec<(usize, Mode, Plan)> = pending
            .iter()
            .map(|&i| {
                let m = Mode {
                    seeds: seeds[i],
                    ..*mode
                };
                (i, m, (figures[i].plan)(&m))
            })
            .collect();
        let specs: Vec<RunSpec> = plans
            .iter()
            .flat_map(|(_, _, p)| p.runs().cloned())
            .collect();
        campaign.run(&specs, results)?;
        let mut next = Vec::new();
        for (i, m, plan) in plans {
            let r = judge_one(figures[i], &m, &plan, results);
            if r.verdict == Verdict::Inconclusive && seeds[i] < mode.max_seeds && r.runs > 0 {
                seeds[i] = (seeds[i] * 2).min(mode.max_seeds);
                next.push(i);
            }
            out[i] = Some(r);
        }
        pending = next;
    }
    Ok(out.into_iter().flatten().collect())
}

/// Judges one planned figure on `results` (its runs must have been run).
pub fn judge_one(f: &FigureSpec, mode: &Mode, plan: &Plan, results: &Results) -> FigureResult {
    let runs: Vec<&RunSpec> = plan.runs().collect();
    let failed_runs = runs.iter().filter(|s| results.get(s).is_err()).count();
    let run_wall_s = runs
        .iter()
        .filter_map(|s| results.get(s).ok())
        .map(|r| r.wall_s)
        .sum();
    let (verdict, judgement) = match &plan.not_attempted {
        Some(_) => (Verdict::NotAttempted, Judgement::default()),
        None => {
            let j = (f.judge)(mode, plan, results);
            (figure_verdict(&j.checks), j)
        }
    };
    FigureResult {
        id: f.id,
        title: f.title,
        claim: f.claim,
        source: f.source,
        thesis_engine: f.thesis_engine,
        engine: plan.engine.clone(),
        criteria: f.criteria,
        verdict,
        not_attempted: plan.not_attempted.clone(),
        deviations: plan.deviations.clone(),
        judgement,
        seeds: mode.seeds,
        runs: runs.len(),
        failed_runs,
        run_wall_s,
    }
}
