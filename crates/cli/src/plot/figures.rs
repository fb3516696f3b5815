//! The figures of [`super::plot_run`], each drawn from the records with the analysis crate's
//! own estimators (no fit is re-implemented here).

use std::path::Path;

use tamis_analysis::dispersion::{dispersion_from_samples, peclet};
use tamis_analysis::elution::{ElutionFit, ElutionFitOptions, ElutionLaw, Param, fit_elution};
use tamis_analysis::transit::{
    net_transit_times, stationary_velocity_from_samples, time_distribution,
};
use tamis_analysis::window::{LinearWindow, WindowOptions};

use super::read::{EXITS_CSV, MOMENTS_CSV, PASSAGES_CSV, RunData};
use super::{PlotError, PlotReport};
use crate::svg::{self, Axes, Grid, Series};

/// Title of `exits.svg` (followed by the counts).
const EXITS_TITLE: &str = "Cumulative exits N_exit(t)/N";
/// Title of `elution.svg`.
const ELUTION_TITLE: &str =
    "Elution curve: transit times t_exit − t_init and the ADE law (1.27)–(1.28)";
/// Title of `mean_z.svg`.
const MEAN_Z_TITLE: &str = "Mean altitude ⟨z⟩(t) and the stationary velocity V_stat";
/// Title of `variances.svg`.
const VARIANCES_TITLE: &str =
    "Variances ⟨Δz²⟩(t), ⟨ΔR²⟩(t) and the fits 2 D_∥ t, 4 D_⊥ t (4.5)–(4.6)";
/// Title of `receptacle.svg` (followed by the grid and the exits outside it).
const RECEPTACLE_TITLE: &str = "Receptacle: exits per cell";
/// Title of `energy.svg`.
const ENERGY_TITLE: &str = "Energy terms against t";
/// Title of `energy_balance.svg`.
const BALANCE_TITLE: &str = "Energy balance residual E_total(t) − E_total(0)";

/// Points on a drawn fit curve.
const CURVE_POINTS: usize = 400;

/// A number for a legend: four significant decimals in scientific notation, which both
/// reads well and parses back (`str::parse::<f64>`).
fn sci(v: f64) -> String {
    format!("{v:.4e}")
}

/// Draws every figure the data allow, recording files and notes in `report`.
pub(super) fn draw_all(
    data: &RunData,
    out: &Path,
    report: &mut PlotReport,
) -> Result<(), PlotError> {
    let obs = &data.observations;
    if obs.exits.is_empty() {
        // An absent file is already noted; an empty one is a run in which nothing left.
        if !data.absent.contains(&EXITS_CSV) {
            report.notes.push(
                "exits.csv has no rows (no particle left the bed): exits.svg, elution.svg and \
                 receptacle.svg are skipped, they have nothing to show"
                    .into(),
            );
        }
    } else {
        cumulative_exits(data, out, report)?;
        elution(data, out, report)?;
    }
    moments(data, out, report)?;
    if !obs.exits.is_empty() {
        receptacle(data, out, report)?;
    }
    energy(data, out, report)?;
    Ok(())
}

/// Draws `series` into `out/name` and records it.
fn save(
    out: &Path,
    name: &str,
    axes: &Axes,
    series: &[Series],
    report: &mut PlotReport,
) -> Result<(), PlotError> {
    let path = out.join(name);
    svg::xy(&path, axes, series)?;
    report.written.push(path);
    Ok(())
}

/// `exits.svg`: the cumulative exit curve N_exit(t)/N (Fig 2.8), a staircase from 0.
fn cumulative_exits(data: &RunData, out: &Path, report: &mut PlotReport) -> Result<(), PlotError> {
    let obs = &data.observations;
    let curve = obs.cumulative_exit_curve();
    let mut pts = vec![(0.0, 0.0)];
    let mut prev = 0.0;
    for (t, c) in curve {
        pts.push((t, prev));
        pts.push((t, c));
        prev = c;
    }
    let title = format!(
        "{EXITS_TITLE} — N = {} released, {} exited, {} trapped",
        obs.released,
        obs.exits.len(),
        obs.trapped.len()
    );
    let axes = Axes::new(title, "t since release (s)", "N_exit(t) / N");
    let series = [Series::curve("exits", pts)];
    save(out, "exits.svg", &axes, &series, report)
}

/// `elution.svg`: the distribution of the transit times t_exit − t_init (§4.2.2, §4.3) as a
/// density per particle that passed H_init, with the pulse solution (1.27) of the ADE whose
/// cumulative (1.28) is fitted to the transit times (depth x = H_init − exit plane; C₀ free
/// when some of them have not exited).
fn elution(data: &RunData, out: &Path, report: &mut PlotReport) -> Result<(), PlotError> {
    let obs = &data.observations;
    let mut skip = |why: String| report.notes.push(format!("elution.svg skipped: {why}"));
    let Some(x) = data.info.transit_depth() else {
        skip(
            "run.json has no first-passage plane above the exit plane (h_init_m absent, or a bed \
             shallower than its 2 D depth), so the transit times t_exit − t_init are unknown"
                .into(),
        );
        return Ok(());
    };
    if obs.first_passage.is_empty() {
        if !data.absent.contains(&PASSAGES_CSV) {
            skip("passages.csv has no rows (no particle passed H_init)".into());
        }
        return Ok(());
    }
    let net = match net_transit_times(&obs.exits, &obs.first_passage) {
        Ok(n) => n,
        Err(e) => {
            skip(format!("transit times: {e}"));
            return Ok(());
        }
    };
    let passed = obs.first_passage.len();
    // About √n bins: enough to show the shape, few enough to keep each count meaningful.
    let bins = ((net.times.len() as f64).sqrt().round() as usize).clamp(5, 60);
    let hist = match time_distribution(&net.times, bins) {
        Ok(h) => h,
        Err(e) => {
            skip(format!("transit-time histogram: {e}"));
            return Ok(());
        }
    };
    if net.unmatched > 0 {
        report.notes.push(format!(
            "elution.svg: {} exits without a first passage at H_init are left out",
            net.unmatched
        ));
    }
    // Per particle that passed H_init, so the histogram integrates to the fraction that exited,
    // like the fitted density (C₀ times a unit pdf).
    let frac = net.times.len() as f64 / passed as f64;
    let heights: Vec<f64> = hist.density.iter().map(|d| d * frac).collect();
    let mut series = vec![Series::steps(
        format!(
            "transit times: {} exits of {passed} passages",
            net.times.len()
        ),
        &hist.edges,
        &heights,
    )];
    match fit_transit(&net.times, passed, x) {
        Ok(fit) => {
            let (v, d) = (fit.velocity().value, fit.d_par().value);
            let t1 = hist.edges.last().copied().unwrap_or(0.0);
            let p = fit.law_params();
            let curve = (1..=CURVE_POINTS)
                .map(|i| {
                    let t = t1 * i as f64 / CURVE_POINTS as f64;
                    (t, fit.law.density(x, &p, t))
                })
                .collect();
            series.push(Series::curve(
                format!(
                    "ADE (1.28) fit: V = {} m/s, D_∥ = {} m²/s, Pe = xV/D_∥ = {:.4} (x = {:.4} m)",
                    sci(v),
                    sci(d),
                    peclet(v, x, d),
                    x
                ),
                curve,
            ));
        }
        Err(why) => report
            .notes
            .push(format!("elution.svg: drawn without the ADE fit: {why}")),
    }
    let axes = Axes::new(
        ELUTION_TITLE,
        "transit time t_exit − t_init (s)",
        "exits per passage per s (1/s)",
    );
    save(out, "elution.svg", &axes, &series, report)
}

/// The (1.28) fit of the cumulative curve of `times` (fraction of the `passed` particles out
/// by each time) at depth `x`; a fit that did not converge or left a parameter undetermined
/// is refused, with the reason.
fn fit_transit(times: &[f64], passed: usize, x: f64) -> Result<ElutionFit, String> {
    let mut t = times.to_vec();
    t.sort_by(f64::total_cmp);
    let c: Vec<f64> = (1..=t.len()).map(|i| i as f64 / passed as f64).collect();
    let mut opts = ElutionFitOptions::default();
    if t.len() < passed {
        opts = opts.free(Param::C0);
    }
    let fit = fit_elution(ElutionLaw::Advection, x, &t, &c, &opts).map_err(|e| e.to_string())?;
    if !fit.termination.converged() {
        return Err(format!(
            "the (1.28) fit did not converge ({:?} after {} passes)",
            fit.termination, fit.iterations
        ));
    }
    if fit.rank_deficient {
        return Err("the (1.28) fit leaves a parameter undetermined".into());
    }
    Ok(fit)
}

/// The straight line of `w` over its window, for drawing.
fn window_line(w: &LinearWindow) -> Vec<(f64, f64)> {
    [w.t_start, w.t_end]
        .into_iter()
        .map(|t| (t, w.intercept.value + w.slope.value * t))
        .collect()
}

/// `mean_z.svg` (⟨z⟩ with the V_stat fit, §4.2.1) and `variances.svg` (⟨Δz²⟩, ⟨ΔR²⟩ with the
/// fits of (4.5)–(4.6)), with the windows the analysis crate finds, ending at the first exit.
fn moments(data: &RunData, out: &Path, report: &mut PlotReport) -> Result<(), PlotError> {
    let obs = &data.observations;
    let s = &obs.samples;
    if s.is_empty() {
        if !data.absent.contains(&MOMENTS_CSV) {
            report
                .notes
                .push("moments.csv has no rows: mean_z.svg and variances.svg are skipped".into());
        }
        return Ok(());
    }
    let first_exit = obs.exits.iter().map(|e| e.time).reduce(f64::min);
    let opts = WindowOptions::default();
    let col = |f: &dyn Fn(&tamis_core::MomentSample) -> f64| -> Vec<(f64, f64)> {
        s.iter().map(|m| (m.time, f(m))).collect()
    };
    let mut z = vec![Series::curve(
        "⟨z⟩ of the particles inside",
        col(&|m| m.mean.z),
    )];
    match stationary_velocity_from_samples(s, first_exit, &opts) {
        Ok(v) => {
            // V_stat is the robust slope; draw it through the window's least-squares centre.
            let w = v.window;
            let tm = 0.5 * (w.t_start + w.t_end);
            let zm = w.intercept.value + w.slope.value * tm;
            let vs = v.velocity.value;
            let line = [w.t_start, w.t_end]
                .into_iter()
                .map(|t| (t, zm - vs * (t - tm)))
                .collect();
            z.push(Series::curve(
                format!(
                    "fit: V_stat = {} m/s over {:.3}–{:.3} s",
                    sci(vs),
                    w.t_start,
                    w.t_end
                ),
                line,
            ));
        }
        Err(e) => report
            .notes
            .push(format!("mean_z.svg: drawn without the V_stat fit: {e}")),
    }
    let axes = Axes::new(MEAN_Z_TITLE, "t since release (s)", "⟨z⟩ (m)");
    save(out, "mean_z.svg", &axes, &z, report)?;
    let mut var = vec![
        Series::curve("⟨Δz²⟩", col(&|m| m.var_z)),
        Series::curve("⟨ΔR²⟩ (planar)", col(&|m| m.var_r)),
    ];
    match dispersion_from_samples(s, first_exit, &opts) {
        Ok(d) => {
            var.push(Series::curve(
                format!("fit 2 D_∥ t: D_∥ = {} m²/s", sci(d.d_par.value)),
                window_line(&d.par_window),
            ));
            var.push(Series::curve(
                format!("fit 4 D_⊥ t: D_⊥ = {} m²/s", sci(d.d_perp.value)),
                window_line(&d.perp_window),
            ));
        }
        Err(e) => report.notes.push(format!(
            "variances.svg: drawn without the (4.5)–(4.6) fits: {e}"
        )),
    }
    let axes = Axes::new(VARIANCES_TITLE, "t since release (s)", "variance (m²)");
    save(out, "variances.svg", &axes, &var, report)
}

/// `receptacle.svg`: exit counts on the receptacle grid (§3.4.3; the thesis's 20 × 20 cells
/// of 10 mm), in mm from its centre; exits outside the grid are counted in the title.
fn receptacle(data: &RunData, out: &Path, report: &mut PlotReport) -> Result<(), PlotError> {
    let info = &data.info;
    let [cx, cy] = info.receptacle_centre_m;
    let (cell, n) = (info.receptacle_cell_m, info.receptacle_cells);
    let (counts, outside) = data.observations.receptacle_grid(cx, cy, cell, n);
    let cell_mm = cell * 1e3;
    let half = -0.5 * n as f64 * cell_mm;
    // Rounded to the µm so that 7 mm does not print as 7.000000000000001 mm.
    let cell_txt = (cell_mm * 1e3).round() / 1e3;
    let title = format!(
        "{RECEPTACLE_TITLE} ({n} × {n} cells of {cell_txt} mm), {outside} of {} exits outside the grid",
        data.observations.exits.len()
    );
    let axes = Axes::new(title, "x − x_c (mm)", "y − y_c (mm)");
    let path = out.join("receptacle.svg");
    svg::heat_map(
        &path,
        &axes,
        &Grid {
            counts: &counts,
            origin: (half, half),
            cell: cell_mm,
        },
    )?;
    report.written.push(path);
    Ok(())
}

/// `energy.svg` (every term of `energy.csv` against t) and `energy_balance.svg` (the drift
/// of the total from its first value, which a conservative bookkeeping keeps at 0).
fn energy(data: &RunData, out: &Path, report: &mut PlotReport) -> Result<(), PlotError> {
    let Some(e) = &data.energy else {
        report.notes.push(
            "energy.csv absent (event engine, or [outputs] energy_interval = 0): energy.svg and \
             energy_balance.svg are skipped"
                .into(),
        );
        return Ok(());
    };
    let Some(&e0) = e.total.first() else {
        report
            .notes
            .push("energy.csv has no rows: energy.svg and energy_balance.svg are skipped".into());
        return Ok(());
    };
    let pts =
        |y: &[f64]| -> Vec<(f64, f64)> { e.t.iter().copied().zip(y.iter().copied()).collect() };
    let mut terms: Vec<Series> = e
        .terms
        .iter()
        .map(|(name, y)| Series::curve(name.trim_end_matches("_j").replace('_', " "), pts(y)))
        .collect();
    terms.push(Series::curve("total", pts(&e.total)));
    let axes = Axes::new(ENERGY_TITLE, "t since release (s)", "energy (J)");
    save(out, "energy.svg", &axes, &terms, report)?;
    let residual: Vec<f64> = e.total.iter().map(|v| v - e0).collect();
    let worst = residual.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    let relative = if e0 == 0.0 {
        String::new()
    } else {
        format!(" ({} of |E_total(0)|)", sci(worst / e0.abs()))
    };
    let label = format!("E_total − E_total(0): max |·| = {} J{relative}", sci(worst));
    let axes = Axes::new(BALANCE_TITLE, "t since release (s)", "residual (J)");
    save(
        out,
        "energy_balance.svg",
        &axes,
        &[Series::curve(label, pts(&residual))],
        report,
    )
}
