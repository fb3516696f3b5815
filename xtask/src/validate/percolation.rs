//! Event-driven percolation figures of chapter 4 (Lominé 2007 §4.3): ⟨t⟩ against N_p (Fig 4.12),
//! ⟨t⟩ and V_stat against D/d (Figs 4.14, 4.16), ⟨t⟩ against e_pg (Fig 4.18), V_stat against
//! e_pp (Fig 4.22). Each is a sweep of [`Percolation`] scenes over one parameter, repeated over
//! seeds, reduced with tamis-analysis and judged by [`trend`](super::trend). The sweep
//! machinery ([`Spec`], [`sweep`]) is shared with the soft-sphere figures.

use std::sync::Arc;

use tamis_analysis::Estimate;

use super::Ctx;
use super::plot::{self, Axes, Series};
use super::report::{Figure, Table};
use super::scene::{Percolation, Run, over_seeds};
use super::trend::{Direction, linear_rising, monotone, regimes, rising_then_saturating};

/// The quantity a figure plots.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Observable {
    /// ⟨t⟩ = mean of t_exit − t_init, s.
    MeanTransit,
    /// V_stat, shown in cm/s.
    VStat,
}

impl Observable {
    fn of(self, r: &Run) -> Option<Estimate> {
        match self {
            Self::MeanTransit => r.mean_transit(),
            Self::VStat => r.v_stat(),
        }
    }

    /// Display scale (SI → shown unit).
    fn scale(self) -> f64 {
        match self {
            Self::MeanTransit => 1.0,
            Self::VStat => 100.0,
        }
    }

    fn label(self) -> &'static str {
        match self {
            Self::MeanTransit => "⟨t⟩ (s)",
            Self::VStat => "V_stat (cm/s)",
        }
    }
}

/// The expected shape of the curve.
#[derive(Debug, Clone, Copy)]
pub enum Shape {
    /// Monotone in the given direction.
    Monotone(Direction),
    /// Increasing, then flattening.
    RisingSaturating,
    /// Increasing and straight.
    LinearRising,
    /// Decreasing below the first bound, increasing above the second (three regimes).
    Regimes(f64, f64),
}

/// One curve: label and its points (plotted x, scene template; seeds are set by the sweep).
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// Points.
    pub points: Vec<(f64, Percolation)>,
}

impl Curve {
    /// A curve over `values`, each mapped to its plotted x and scene.
    pub fn over(
        label: impl Into<String>,
        values: &[f64],
        point: impl Fn(f64) -> (f64, Percolation),
    ) -> Self {
        Self {
            label: label.into(),
            points: values.iter().map(|&v| point(v)).collect(),
        }
    }
}

/// A sweep figure.
pub struct Spec {
    /// Figure id.
    pub id: &'static str,
    /// Title.
    pub title: &'static str,
    /// Name of the plotted x.
    pub x_name: &'static str,
    /// The thesis' statement.
    pub expectation: &'static str,
    /// Plotted quantity.
    pub observable: Observable,
    /// Expected shape.
    pub shape: Shape,
    /// Curves.
    pub curves: Vec<Curve>,
}

/// Runs the sweep and builds the figure.
pub fn sweep(ctx: &mut Ctx, spec: Spec) -> Result<Figure, String> {
    let seeds = ctx.seeds();
    let scenes: Vec<Percolation> = spec
        .curves
        .iter()
        .flat_map(|c| c.points.iter())
        .flat_map(|(_, p)| seeds.iter().map(move |&s| Percolation { seed: s, ..*p }))
        .collect();
    let mut results = ctx.runs.get_all(&scenes).into_iter();
    let template = spec
        .curves
        .first()
        .and_then(|c| c.points.first())
        .map(|p| p.1)
        .ok_or("empty sweep")?;
    let mut fig = Figure::new(
        spec.id,
        spec.title,
        format!(
            "{}. Varied: {}. Seeds {:?} per point (bed and blob); mean ± standard error over \
             seeds (the larger of the runs' own errors and the seed-to-seed scatter).",
            template.describe(),
            spec.x_name,
            seeds
        ),
    );
    let mut table = Table::new(&[
        "curve",
        spec.x_name,
        "N",
        "N_p",
        "exited / trapped / inside",
        "⟨t⟩ (s)",
        "V_stat (cm/s)",
        "events / steps",
        "engine s",
    ]);
    let mut series = Vec::new();
    for c in &spec.curves {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        let mut failed = 0;
        for (x, p) in &c.points {
            let mut runs: Vec<Arc<Run>> = Vec::new();
            for r in results.by_ref().take(seeds.len()) {
                match r {
                    Ok(r) => runs.push(r),
                    Err(e) => {
                        failed += 1;
                        fig.notes.push(format!(
                            "{} at {} = {x}: run failed: {e}",
                            c.label, spec.x_name
                        ));
                    }
                }
            }
            let sum = |f: fn(&Run) -> usize| runs.iter().map(|r| f(r)).sum::<usize>();
            let t = over_seeds(&runs, Run::mean_transit);
            let v = over_seeds(&runs, Run::v_stat);
            let show = |e: Option<Estimate>, k: f64, prec: usize| {
                e.map_or("—".into(), |e| super::trend::est(e, k, prec))
            };
            table.row(vec![
                c.label.clone(),
                format!("{x:.3}"),
                format!("{}", p.n),
                format!("{:.1}", p.n_p()),
                format!(
                    "{} / {} / {}",
                    sum(|r| r.summary.exited),
                    sum(|r| r.summary.trapped),
                    sum(|r| r.still_inside)
                ),
                show(t, 1.0, 4),
                show(v, 100.0, 3),
                format!("{}", runs.iter().map(|r| r.events).sum::<u64>()),
                format!("{:.1}", runs.iter().map(|r| r.wall_s).sum::<f64>()),
            ]);
            for r in &runs {
                for n in &r.summary.notes {
                    if (spec.observable == Observable::VStat && n.starts_with("stationary"))
                        || (spec.observable == Observable::MeanTransit && n.starts_with("net"))
                    {
                        fig.notes
                            .push(format!("{} at {} = {x}: {n}", c.label, spec.x_name));
                    }
                }
            }
            if let Some(y) = over_seeds(&runs, |r| spec.observable.of(r)) {
                xs.push(*x);
                ys.push(y);
            }
        }
        let expectation = format!("{} ({})", spec.expectation, c.label);
        let unit = format!("{} per unit {}", spec.observable.label(), spec.x_name);
        let scaled: Vec<Estimate> = ys
            .iter()
            .map(|e| e.scale(spec.observable.scale()))
            .collect();
        let mut check = match spec.shape {
            Shape::Monotone(d) => monotone(&expectation, &xs, &scaled, d, &unit),
            Shape::RisingSaturating => rising_then_saturating(&expectation, &xs, &scaled),
            Shape::LinearRising => linear_rising(&expectation, &xs, &scaled),
            Shape::Regimes(lo, hi) => regimes(&expectation, &xs, &scaled, lo, hi),
        };
        // Say in the summary when the trend rests on fewer points than planned.
        let missing = c.points.len() - xs.len();
        if failed > 0 || missing > 0 {
            check.measured.push_str(&format!(
                "; {failed} of {} runs failed, {missing} of {} points without a value (see notes)",
                c.points.len() * seeds.len(),
                c.points.len()
            ));
        }
        fig.checks.push(check);
        series.push(Series::new(
            c.label.clone(),
            xs.iter()
                .zip(&scaled)
                .map(|(x, e)| (*x, e.value, e.std_error))
                .collect(),
        ));
    }
    fig.table = table;
    let name = format!("{}.svg", spec.id);
    plot::xy(
        &ctx.out.join(&name),
        &Axes::new(spec.title, spec.x_name, spec.observable.label()),
        &series,
    )?;
    fig.plots.push(name);
    Ok(fig)
}

/// Fig 4.12: ⟨t⟩ against N_p (ED, D/d = 10, H/D = 14), decreasing, N_p < 175.
pub fn fig4_12(ctx: &mut Ctx) -> Result<Figure, String> {
    let ns: Vec<f64> = ctx.pick(
        vec![100.0, 300.0, 1000.0, 2500.0],
        vec![
            50.0, 100.0, 200.0, 500.0, 1000.0, 2000.0, 3000.0, 4000.0, 5000.0,
        ],
    );
    let curve = Curve::over("D/d = 10, H/D = 14", &ns, |n| {
        let p = Percolation::thesis(n as usize, 0);
        (p.n_p(), p)
    });
    sweep(
        ctx,
        Spec {
            id: "fig4_12",
            title: "Fig 4.12 — mean transit time against N_p (ED)",
            x_name: "N_p",
            expectation: "⟨t⟩ decreases with N_p, no regimes (ED, N_p < 175)",
            observable: Observable::MeanTransit,
            shape: Shape::Monotone(Direction::Decreasing),
            curves: vec![curve],
        },
    )
}

/// The D/d curve of Figs 4.14 and 4.16 for N particles.
fn ratio_curve(ctx: &Ctx, n: usize) -> Curve {
    let ratios = ctx.pick(
        vec![6.5, 8.0, 10.0, 13.0, 16.0, 20.0],
        vec![6.5, 7.0, 8.0, 9.0, 10.0, 12.0, 14.0, 16.0, 18.0, 20.0],
    );
    Curve::over(format!("N = {n}"), &ratios, |r| {
        (
            r,
            Percolation {
                ratio: r,
                ..Percolation::thesis(n, 0)
            },
        )
    })
}

/// Fig 4.14: ⟨t⟩ against D/d from 6.5 to 20 (ED, H/D = 14), decreasing.
pub fn fig4_14(ctx: &mut Ctx) -> Result<Figure, String> {
    let ns: Vec<usize> = ctx.pick(vec![1000], vec![500, 1000, 2000]);
    let curves = ns.iter().map(|&n| ratio_curve(ctx, n)).collect();
    sweep(
        ctx,
        Spec {
            id: "fig4_14",
            title: "Fig 4.14 — mean transit time against D/d (ED)",
            x_name: "D/d",
            expectation: "⟨t⟩ decreases with D/d",
            observable: Observable::MeanTransit,
            shape: Shape::Monotone(Direction::Decreasing),
            curves,
        },
    )
}

/// Fig 4.16: V_stat against D/d (ED, N = 1000), increasing then saturating (same runs as the
/// N = 1000 curve of Fig 4.14).
pub fn fig4_16(ctx: &mut Ctx) -> Result<Figure, String> {
    let curves = vec![ratio_curve(ctx, 1000)];
    sweep(
        ctx,
        Spec {
            id: "fig4_16",
            title: "Fig 4.16 — stationary velocity against D/d (ED)",
            x_name: "D/d",
            expectation: "V_stat increases with D/d and seems to saturate",
            observable: Observable::VStat,
            shape: Shape::RisingSaturating,
            curves,
        },
    )
}

/// Fig 4.18: ⟨t⟩ against e_pg (ED, D/d = 10, e_pp = 0.99), increasing.
pub fn fig4_18(ctx: &mut Ctx) -> Result<Figure, String> {
    let es: Vec<f64> = ctx.pick(
        vec![0.6, 0.75, 0.84, 0.9, 0.95],
        vec![0.5, 0.6, 0.7, 0.8, 0.84, 0.9, 0.95],
    );
    let n = ctx.pick(1000, 2000);
    let curve = Curve::over(format!("N = {n}"), &es, |e| {
        (
            e,
            Percolation {
                e_pg: e,
                ..Percolation::thesis(n, 0)
            },
        )
    });
    sweep(
        ctx,
        Spec {
            id: "fig4_18",
            title: "Fig 4.18 — mean transit time against e_pg (ED)",
            x_name: "e_pg",
            expectation: "⟨t⟩ increases with e_pg",
            observable: Observable::MeanTransit,
            shape: Shape::Monotone(Direction::Increasing),
            curves: vec![curve],
        },
    )
}

/// Fig 4.22: V_stat against e_pp (ED, e_pg = 0.84), decreasing (more so for larger N).
pub fn fig4_22(ctx: &mut Ctx) -> Result<Figure, String> {
    let es: Vec<f64> = ctx.pick(
        vec![0.5, 0.7, 0.9, 0.99],
        vec![0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.99],
    );
    let ns: Vec<usize> = ctx.pick(vec![1000], vec![1000, 2000]);
    let curves = ns
        .iter()
        .map(|&n| {
            Curve::over(format!("N = {n}"), &es, |e| {
                (
                    e,
                    Percolation {
                        e_pp: e,
                        ..Percolation::thesis(n, 0)
                    },
                )
            })
        })
        .collect();
    sweep(
        ctx,
        Spec {
            id: "fig4_22",
            title: "Fig 4.22 — stationary velocity against e_pp (ED)",
            x_name: "e_pp",
            expectation: "V_stat decreases as e_pp increases",
            observable: Observable::VStat,
            shape: Shape::Monotone(Direction::Decreasing),
            curves,
        },
    )
}
