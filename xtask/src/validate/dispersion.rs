//! Dispersion (Figs 4.27–4.28 style, here on the event-driven engine): ⟨ΔR²⟩ = 4 D_⊥ t (4.5)
//! and ⟨Δz²⟩ = 2 D_∥ t (4.6) are linear in t between the entry transient and the first exit;
//! D_⊥, D_∥ from the automatic diffusive window of `tamis_analysis::dispersion`.
//!
//! Two bed heights: the thesis' H/D = 14, and H/D = 28. On frictionless hard spheres the blob
//! splashes sideways on the bed top and the lateral spread stays super-diffusive (the slope of
//! ⟨ΔR²⟩ decays from ~190 to ~16 cm²/s) for about 0.8 s, two thirds of the time before the first
//! exit at H/D = 14; the thesis' MD (friction μ = 0.3, rotation) damps it sooner. The taller
//! bed (JSTAT Fig 11 runs ED with H/D = 172) leaves a diffusive stretch long enough to judge.

use tamis_analysis::Estimate;
use tamis_analysis::dispersion::{VarianceSeries, dispersion_from_samples};
use tamis_analysis::stats::fit_line;
use tamis_analysis::window::{LinearWindow, WindowOptions};

use super::Ctx;
use super::plot::{self, Axes, Series};
use super::report::{Check, Figure, Table, Verdict};
use super::scene::{Percolation, Run, over_seeds};
use super::trend::est;

/// A diffusive window is accepted as "linear" when it spans at least this fraction of the
/// time before the first exit and a straight line explains this much of its variance.
const MIN_SPAN: f64 = 1.0 / 3.0;
const MIN_R2: f64 = 0.98;

/// R² of a straight line over the window, and the window's share of [t₀, first exit].
fn straightness(t: &[f64], y: &[f64], w: &LinearWindow, t_end: f64) -> (f64, f64) {
    let r2 = fit_line(&t[w.first..w.end], &y[w.first..w.end]).map_or(f64::NAN, |f| f.r2);
    let t0 = t.first().copied().unwrap_or(0.0);
    (r2, (w.t_end - w.t_start) / (t_end - t0))
}

/// The bed heights H/D of the figure.
const HEIGHTS: [f64; 2] = [14.0, 28.0];

/// Figs 4.27–4.28: ⟨ΔR²⟩ and ⟨Δz²⟩ against t, linear, with D_⊥ and D_∥, for each bed height.
pub fn fig4_27(ctx: &mut Ctx) -> Result<Figure, String> {
    let n = ctx.pick(2000, 5000);
    let seeds = ctx.seeds();
    let scene = |h: f64, s: u64| Percolation {
        sample_interval: 0.005,
        h_over_d: h,
        ..Percolation::thesis(n, s)
    };
    let mut fig = Figure::new(
        "fig4_27",
        "planar and vertical variances against t (Figs 4.27–4.28, on ED)",
        format!(
            "{}. H/D = {HEIGHTS:?}. N = {n} (N_p = {:.1}; the thesis uses MD with N = 8000, \
             beyond the ED limit N_p ≈ 175). Seeds {seeds:?}. ⟨ΔR²⟩ is the planar variance \
             ⟨(x−⟨x⟩)² + (y−⟨y⟩)²⟩ (docs/thesis.md, \"(4.3) planar variance\"); window from \
             `tamis_analysis::window`, ending at the first exit. A window counts as linear when a \
             straight line explains R² ≥ {MIN_R2} of it and it spans ≥ {MIN_SPAN:.2} of the time from the release to the \
             first exit.",
            scene(HEIGHTS[0], seeds[0]).describe(),
            scene(HEIGHTS[0], seeds[0]).n_p(),
        ),
    );
    let mut t = Table::new(&[
        "H/D",
        "seed",
        "first exit (s)",
        "D_⊥ (cm²/s)",
        "window ⟨ΔR²⟩ (s)",
        "R², span",
        "D_∥ (cm²/s)",
        "window ⟨Δz²⟩ (s)",
        "R², span",
    ]);
    for h in HEIGHTS {
        let scenes: Vec<Percolation> = seeds.iter().map(|&s| scene(h, s)).collect();
        let runs: Vec<std::sync::Arc<Run>> = ctx
            .runs
            .get_all(&scenes)
            .into_iter()
            .collect::<Result<_, _>>()?;
        one_height(ctx, &mut fig, &mut t, h, &seeds, &runs)?;
    }
    fig.table = t;
    fig.notes.push(
        "Thesis magnitudes (MD, D/d = 10): D_⊥ of a few cm²/s (Fig 4.31 saturates near \
         4 cm²/s at large D/d); D_∥ increases with N_p (Fig 4.29). Not checked numerically here."
            .into(),
    );
    Ok(fig)
}

/// Checks, table rows and plot of one bed height.
fn one_height(
    ctx: &Ctx,
    fig: &mut Figure,
    t: &mut Table,
    h: f64,
    seeds: &[u64],
    runs: &[std::sync::Arc<Run>],
) -> Result<(), String> {
    let mut linear_perp = Vec::new();
    let mut linear_par = Vec::new();
    let mut first_plot = None;
    for (run, seed) in runs.iter().zip(seeds) {
        let first_exit = run
            .obs
            .exits
            .iter()
            .map(|e| e.time)
            .fold(f64::INFINITY, f64::min);
        let d = match dispersion_from_samples(
            &run.obs.samples,
            first_exit.is_finite().then_some(first_exit),
            &WindowOptions::default(),
        ) {
            Ok(d) => d,
            Err(e) => {
                fig.notes.push(format!("H/D = {h}, seed {seed}: {e}"));
                continue;
            }
        };
        let v = VarianceSeries::from_samples(&run.obs.samples);
        let t_end = first_exit.min(v.t.last().copied().unwrap_or(0.0));
        let (r2p, spanp) = straightness(&v.t, &v.var_r, &d.perp_window, t_end);
        let (r2z, spanz) = straightness(&v.t, &v.var_z, &d.par_window, t_end);
        linear_perp.push((r2p, spanp, d.perp_window.t_start));
        linear_par.push((r2z, spanz, d.par_window.t_start));
        t.row(vec![
            format!("{h}"),
            format!("{seed}"),
            format!("{t_end:.2}"),
            est(d.d_perp, 1e4, 3),
            format!("{:.2}–{:.2}", d.perp_window.t_start, d.perp_window.t_end),
            format!("{r2p:.4}, {spanp:.2}"),
            est(d.d_par, 1e4, 3),
            format!("{:.2}–{:.2}", d.par_window.t_start, d.par_window.t_end),
            format!("{r2z:.4}, {spanz:.2}"),
        ]);
        if first_plot.is_none() {
            first_plot = Some((v, d, t_end, *seed));
        }
    }
    if let Some(r) = runs.first() {
        fig.notes.push(format!(
            "H/D = {h}: H_init = {:.4} m above the exit floor.",
            r.h_init
        ));
    }
    let d_perp = over_seeds(runs, |r| r.summary.d_perp);
    let d_par = over_seeds(runs, |r| r.summary.d_par);
    let verdict = |l: &[(f64, f64, f64)]| {
        if l.is_empty() {
            Verdict::Missing
        } else if l
            .iter()
            .all(|(r2, span, _)| *r2 >= MIN_R2 && *span >= MIN_SPAN)
        {
            Verdict::Yes
        } else {
            Verdict::No
        }
    };
    let describe = |l: &[(f64, f64, f64)], d: Option<Estimate>, what: &str| {
        let r2 = l.iter().map(|x| x.0).fold(f64::INFINITY, f64::min);
        let span = l.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
        let start = l.iter().map(|x| x.2).fold(f64::NEG_INFINITY, f64::max);
        format!(
            "{what} = {} cm²/s; worst window R² {r2:.4}, span {span:.2} of the time before the \
             first exit, latest start {start:.2} s (criteria R² ≥ {MIN_R2}, span ≥ {MIN_SPAN:.2})",
            d.map_or("—".into(), |d| est(d, 1e4, 3))
        )
    };
    fig.checks.push(Check {
        expectation: format!("⟨ΔR²⟩ linear in t (4.5) after the entry transient (H/D = {h})"),
        measured: describe(&linear_perp, d_perp, "D_⊥"),
        verdict: verdict(&linear_perp),
    });
    fig.checks.push(Check {
        expectation: format!("⟨Δz²⟩ linear in t (4.6) after the entry transient (H/D = {h})"),
        measured: describe(&linear_par, d_par, "D_∥"),
        verdict: verdict(&linear_par),
    });
    if let Some((v, d, t_end, seed)) = first_plot {
        let cm2 = 1e4;
        let keep = |y: &[f64]| -> Vec<(f64, f64, f64)> {
            v.t.iter()
                .zip(y)
                .filter(|(t, _)| **t <= t_end)
                .map(|(t, y)| (*t, y * cm2, 0.0))
                .collect()
        };
        let line = |w: &LinearWindow| {
            let f = |t: f64| (w.intercept.value + w.slope.value * t) * cm2;
            vec![(w.t_start, f(w.t_start)), (w.t_end, f(w.t_end))]
        };
        let mut perp = Series::new("⟨ΔR²⟩", keep(&v.var_r));
        perp.markers = false;
        let mut par = Series::new("⟨Δz²⟩", keep(&v.var_z));
        par.markers = false;
        let name = if h == HEIGHTS[0] {
            "fig4_27.svg".to_string()
        } else {
            format!("fig4_27_h{h}.svg")
        };
        plot::xy(
            &ctx.out.join(&name),
            &Axes::new(
                format!(
                    "Figs 4.27–4.28 — variances against t, N = {}, H/D = {h}, seed {seed}",
                    runs[0].obs.released
                ),
                "t (s)",
                "variance (cm²)",
            ),
            &[
                perp,
                Series::curve(
                    format!("4 D_⊥ t fit, D_⊥ = {:.3} cm²/s", d.d_perp.value * cm2),
                    line(&d.perp_window),
                ),
                par,
                Series::curve(
                    format!("2 D_∥ t fit, D_∥ = {:.3} cm²/s", d.d_par.value * cm2),
                    line(&d.par_window),
                ),
            ],
        )?;
        fig.plots.push(name);
    }
    Ok(())
}
