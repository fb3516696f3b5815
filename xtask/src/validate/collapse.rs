//! Inelastic collapse (§3.4.4, (3.14)–(3.17)): a steel ball dropped on a plane under the event
//! engine, without and with the TC model.
//!
//! Without TC the impact times follow (3.14) and accumulate towards the finite time (3.15)
//! until the flights fall below the clock's resolution and the engine reports a stall. With
//! TC (t_c = 1 µs) the collisions turn elastic once a flight is shorter than t_c, i.e. after
//! ≈ k_max (3.16) inelastic bounces.
//!
//! This is a check of the engine's collision rule, not a percolation run: one ball, no bed, a
//! reflecting plane and the rest rule off, none of which a `tamis::scene::Scene` describes. The
//! scene is the event crate's own `tamis_event::scenes::BouncingBall` (the one its
//! bouncing-ball tests use); this file drives it event by event (it needs every impact record).

use tamis_event::scenes::{BouncingBall, Support};
use tamis_event::{EventConfig, EventEngine, EventKindRecord};

use super::Ctx;
use super::plot::{self, Axes, Series};
use super::report::{Check, Figure, Table, Verdict};

const G: f64 = tamis_core::G;
/// Drop height of the ball's bottom above the plane, m.
const H0: f64 = 0.05;
/// Ball radius, m (d = 1.6 mm: D/d = 10 with D = 16 mm).
const R: f64 = 0.8e-3;
/// TC duration, s (the thesis value).
const T_C: f64 = 1e-6;

struct Bounces {
    /// Impact times, s.
    times: Vec<f64>,
    /// Restitution applied at each impact.
    restitution: Vec<f64>,
    /// How the run ended.
    end: String,
}

fn engine(e: f64, t_c: f64) -> Result<EventEngine, String> {
    BouncingBall {
        radius: R,
        drop_height: H0,
        restitution: e,
        support: Support::Plane { z: 0.0 },
        config: EventConfig {
            t_c,
            rest: None,
            ..EventConfig::default()
        },
        time_cap: 10.0,
    }
    .engine()
    .map_err(|e| e.to_string())
}

/// Steps until `max_impacts` impacts, the end of the run or an error (recorded, not raised:
/// the stall without TC is the expected outcome).
fn bounce(e: f64, t_c: f64, max_impacts: usize) -> Result<Bounces, String> {
    let mut eng = engine(e, t_c)?;
    let mut b = Bounces {
        times: Vec::new(),
        restitution: Vec::new(),
        end: format!("stopped after {max_impacts} impacts"),
    };
    while b.times.len() < max_impacts {
        match eng.step() {
            Ok(Some(r)) => {
                if matches!(r.kind, EventKindRecord::Plane { .. }) {
                    b.times.push(r.time);
                    b.restitution.push(r.restitution);
                }
            }
            Ok(None) => {
                b.end = "run ended".into();
                break;
            }
            Err(err) => {
                b.end = format!("engine error: {err}");
                break;
            }
        }
    }
    Ok(b)
}

/// The inelastic-collapse check.
pub fn collapse(ctx: &mut Ctx) -> Result<Figure, String> {
    let es: Vec<f64> = ctx.pick(vec![0.5, 0.84], vec![0.5, 0.7, 0.84, 0.9]);
    let v0 = (2.0 * G * H0).sqrt();
    let t_first = (2.0 * H0 / G).sqrt();
    let mut fig = Figure::new(
        "collapse",
        "inelastic collapse of a bouncing ball, (3.14)–(3.17)",
        format!(
            "`tamis_event` with a reflecting plane: a steel ball (d = 1.6 mm) dropped from \
             {H0} m (V₀ = {v0:.4} m/s); without TC (t_c = 0) until the engine stops, and with \
             the TC model t_c = 1 µs. (3.14) t_(k+1) = 2 e^(k+1) V₀/g; (3.15) \
             T = t₀ + 2 V₀ e/(g(1 − e)); (3.16) k_max = ln(g t_c/(2V₀))/ln e."
        ),
    );
    let mut t = Table::new(&[
        "e",
        "impacts without TC",
        "max rel. error of impact times vs (3.14)",
        "last impact / T (3.15)",
        "end without TC",
        "inelastic impacts with TC",
        "k_max (3.16)",
        "flight after TC, s",
    ]);
    let mut series = Vec::new();
    for (k, &e) in es.iter().enumerate() {
        let free = bounce(e, 0.0, 100_000)?;
        let total = t_first + 2.0 * v0 * e / (G * (1.0 - e));
        // (3.14): impact k at t_first + Σ_{j=1..k} 2 e^j V0/g; compared while the flight is
        // longer than 1 ns (below that the clock's ulp is a visible fraction of it).
        let mut expected = t_first;
        let mut flight = 2.0 * e * v0 / G;
        let mut worst: f64 = 0.0;
        for &tm in &free.times {
            if flight < 1e-9 {
                break;
            }
            worst = worst.max((tm - expected).abs() / expected);
            expected += flight;
            flight *= e;
        }
        let last = free.times.last().copied().unwrap_or(f64::NAN);
        let k_max = (G * T_C / (2.0 * v0)).ln() / e.ln();
        let tc = bounce(e, T_C, k_max.ceil() as usize + 60)?;
        let inelastic = tc.restitution.iter().take_while(|&&r| r < 1.0).count();
        let elastic_after = tc.restitution[inelastic.min(tc.restitution.len())..]
            .iter()
            .all(|&r| r == 1.0);
        let n = tc.times.len();
        let late_flight = if n >= 3 {
            tc.times[n - 1] - tc.times[n - 2]
        } else {
            f64::NAN
        };
        fig.checks.push(Check {
            expectation: format!("e = {e}: impact times follow (3.14) and accumulate to T (3.15)"),
            measured: format!(
                "{} impacts; max rel. error {worst:.1e}; last impact at {last:.6} s, T = {total:.6} s",
                free.times.len()
            ),
            verdict: if worst < 1e-6 && (last - total).abs() < 1e-6 * total {
                Verdict::Yes
            } else {
                Verdict::No
            },
        });
        fig.checks.push(Check {
            expectation: format!(
                "e = {e}: with TC, collisions turn elastic after ≈ k_max = {k_max:.1} bounces"
            ),
            measured: format!(
                "{inelastic} inelastic impacts, then {} elastic ({})",
                n - inelastic,
                if elastic_after {
                    "all elastic"
                } else {
                    "some inelastic again"
                }
            ),
            verdict: if (inelastic as f64 - k_max).abs() <= 1.5 && elastic_after {
                Verdict::Yes
            } else {
                Verdict::No
            },
        });
        t.row(vec![
            format!("{e}"),
            format!("{}", free.times.len()),
            format!("{worst:.1e}"),
            format!("{:.9}", last / total),
            free.end.split(':').take(2).collect::<Vec<_>>().join(":"),
            format!("{inelastic}"),
            format!("{k_max:.2}"),
            format!("{late_flight:.2e}"),
        ]);
        let flights = |b: &Bounces| -> Vec<(f64, f64, f64)> {
            b.times
                .windows(2)
                .enumerate()
                .map(|(j, w)| ((j + 1) as f64, w[1] - w[0], 0.0))
                .filter(|p| p.1 > 0.0)
                .collect()
        };
        if k == es.len() - 1 {
            let kmax = free.times.len() as f64;
            series.push(Series::curve(
                format!("(3.14), e = {e}"),
                (1..free.times.len())
                    .map(|j| (j as f64, 2.0 * e.powi(j as i32) * v0 / G))
                    .take_while(|p| p.0 <= kmax)
                    .collect(),
            ));
            series.push(Series::new(format!("no TC, e = {e}"), flights(&free)));
            series.push(Series::new(format!("TC t_c = 1 µs, e = {e}"), flights(&tc)));
            series.push(Series::curve("t_c", vec![(1.0, T_C), (kmax, T_C)]));
        }
    }
    fig.table = t;
    fig.notes.push(
        "Without TC the flights shrink geometrically until they fall below one ulp of the \
         clock; the engine's stall detector then stops the run (the collapse the thesis \
         describes). With TC the flight settles at about t_c and the ball never comes to rest \
         (the rest rule is off here)."
            .into(),
    );
    let name = "collapse.svg";
    let mut axes = Axes::new(
        "Inelastic collapse — time between impacts",
        "impact k",
        "t_(k+1) − t_k, s",
    );
    axes.log_y = true;
    plot::xy(&ctx.out.join(name), &axes, &series)?;
    fig.plots.push(name.into());
    Ok(fig)
}
