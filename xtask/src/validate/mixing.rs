//! Mixing of two blobs by the bed (Lominé 2007, chapter 5): the Rose index M(t) (5.15)
//! over equal-mass half-circle samples (5.11)–(5.14) rises to a plateau M_∞ (Fig 5.7), M_∞ ≈ 0.8
//! whatever d/d₂ in 1.1–2.0 (Fig 5.9), the plateau comes sooner for a smaller separation l_sep
//! (Fig 5.10) and M_∞ depends little on l_sep (Fig 5.11).
//!
//! **Scene.** The facade's two-blob [`Scene`]: blob 1 of N steel particles d = D/10 and blob 2
//! of N₂ = round(N (d/d₂)³) steel particles d₂ (equal volume and mass, Table 5.1), side by side
//! along x with the face-to-face gap l_sep, symmetric about the bed axis, one D above the bed;
//! the chapter-4 bed and restitutions (the thesis does not restate them for chapter 5; see
//! docs/thesis.md, "Chapter 5 parameters").
//!
//! **Engine.** The event-driven engine (`tamis_event`, TC t_c = 1 µs, rest rule on), although
//! the thesis uses MD for chapter 5: these blobs are dilute (N_p = 25 and 63, both species
//! counted, below the ED limit N_p ≈ 175 of §4.2, where the ED and MD transit times agree), and
//! ED is about an order of magnitude cheaper per simulated second here.
//!
//! **M(t).** The observer `tamis::observers::mixing::MixingIndex` samples M: at every sample
//! time t_s it takes the horizontal positions of all particles and passes them to
//! `tamis_analysis::mixing::rose_index` with the bed axis as centre and x (the line joining
//! the blobs) as the direction of the half-planes, `K = √N` samples (`Sampling::Auto`; the
//! thesis does not give m₀); it stops the run at the first exit, as the thesis computes M
//! while all particles are inside. Until the event engine drives observers itself, the engine
//! is stepped event by event here and the observer is handed the positions at t_s (free
//! flight from each particle's last event; the one or two particles of the event that crossed
//! t_s are extrapolated back by less than one event interval). M_∞ is
//! `tamis_analysis::mixing::mixing_plateau` of M(t).

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use tamis::observers::mixing::MixingIndex;
use tamis::scene::{BedSpec, BlobSpec, EngineKind, Scene};
use tamis_analysis::Estimate;
use tamis_analysis::geometry::crowding_number;
use tamis_analysis::mixing::{Plateau, mixing_plateau};

use super::Ctx;
use super::plot::{self, Axes, Series};
use super::report::{Check, Figure, Table, Verdict};
use super::scene::{BED_D, combine};
use super::trend::{Direction, est, monotone, slope};

/// Thesis M_∞ (Fig 5.9) and the tolerance: the thesis reads "of the order of 0.8" off a figure
/// and does not state its sample mass m₀, on which M depends.
const M_INF: f64 = 0.8;
const M_TOL: f64 = 0.1;
/// "Independent of d/d₂" (Fig 5.9) and "depends little on l_sep" (Fig 5.11): M_∞ changes by less
/// than this over the range.
const FLAT: f64 = 0.1;
/// Plateau search: at least this many trailing samples, drift within this fraction of M.
const PLATEAU_POINTS: usize = 10;
const PLATEAU_TOL: f64 = 0.03;
/// Event budget per particle (plus the scene's fixed `EVENT_BUDGET_FLOOR`), as for the
/// percolation scenes.
const EVENTS_PER_PARTICLE: u64 = 4000;

/// One two-blob release.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mixer {
    /// N of type 1 (d = D/10).
    pub n: usize,
    /// d/d₂.
    pub size_ratio: f64,
    /// l_sep/D (face to face).
    pub l_sep_over_d: f64,
    /// Bed H/D.
    pub h_over_d: f64,
    /// Lateral box side L/D.
    pub lateral_over_d: f64,
    /// Seed of the bed and both blobs (`Scene::reseed`).
    pub seed: u64,
    /// Interval between M samples, s.
    pub sample_interval: f64,
    /// Simulated-time cap, s.
    pub time_cap: f64,
}

impl Mixer {
    /// Chapter-4 defaults (H/D = 14, a 10 D × 10 D base), M every 0.01 s.
    pub fn thesis(n: usize, size_ratio: f64, l_sep_over_d: f64, seed: u64) -> Self {
        Self {
            n,
            size_ratio,
            l_sep_over_d,
            h_over_d: 14.0,
            lateral_over_d: 10.0,
            seed,
            sample_interval: 0.01,
            time_cap: 10.0,
        }
    }

    /// d = D/10, m.
    pub fn d(&self) -> f64 {
        BED_D / 10.0
    }

    /// N₂ = round(N (d/d₂)³) (equal volumes, Table 5.1).
    pub fn n2(&self) -> usize {
        (self.n as f64 * self.size_ratio.powi(3)).round() as usize
    }

    /// N_p of both species.
    pub fn n_p(&self) -> f64 {
        let c = |n: usize, d: f64| crowding_number(n as f64, d, BED_D).unwrap_or(f64::NAN);
        c(self.n, self.d()) + c(self.n2(), self.d() / self.size_ratio)
    }

    /// The facade scene, on the event engine.
    pub fn scene(&self) -> Scene {
        let mut s = Scene::thesis_default();
        s.engine = EngineKind::Event;
        s.bed = BedSpec::Powell {
            diameter: BED_D,
            height_over_d: self.h_over_d,
            lateral_over_d: self.lateral_over_d,
            dispersion: 0.05,
            seed: self.seed,
        };
        let blob = |count: usize, diameter: f64| BlobSpec {
            count: count as i64,
            diameter,
            material: 0,
            centre_xy: None,
            gap: None,
            velocity: [0.0; 3],
            seed: 0,
        };
        s.blobs = vec![
            blob(self.n, self.d()),
            blob(self.n2(), self.d() / self.size_ratio),
        ];
        s.reseed(self.seed);
        s.blob_separation = Some(self.l_sep_over_d * BED_D);
        // Hard spheres: normal restitution only (the thesis' production ED, §3.4).
        s.effects.friction = false;
        s.effects.rotation = Some(false);
        s.contact.e_pg = 0.84;
        s.contact.e_pp = 0.99;
        s.observers.sample_interval = self.sample_interval;
        s.stop.time_cap = self.time_cap;
        s.event.max_events_per_particle = Some(EVENTS_PER_PARTICLE);
        s
    }

    /// Builds the scene and runs it on the event engine, sampling M(t) until the first exit.
    pub fn run(&self) -> Result<MixRun, String> {
        let built = self.scene().build().map_err(|e| e.to_string())?;
        let mut obs = MixingIndex::two_blobs(&built, self.sample_interval)
            .ok_or("the mixing scene has two blobs")?;
        let mut eng = tamis::percolation::event_engine(&built).map_err(|e| e.to_string())?;
        let out = eng.run_with(&mut obs).map_err(|e| e.to_string())?;
        if let Some((ts, e)) = obs.failure() {
            return Err(format!("mixing index at t = {ts} s: {e}"));
        }
        let (t, m) = (obs.times().to_vec(), obs.index().to_vec());
        let plateau =
            mixing_plateau(&t, &m, PLATEAU_POINTS, PLATEAU_TOL).map_err(|e| e.to_string());
        Ok(MixRun {
            mixer: *self,
            per_sample: obs
                .last_state()
                .map_or(f64::NAN, |s| s.particles_per_sample),
            first_exit: obs.first_exit(),
            events: out.event_mix.total(),
            wall_s: 0.0,
            plateau,
            t,
            m,
        })
    }
}

/// A finished mixing run.
#[derive(Debug, Clone)]
pub struct MixRun {
    /// Its scene.
    pub mixer: Mixer,
    /// Sample times, s.
    pub t: Vec<f64>,
    /// M(t).
    pub m: Vec<f64>,
    /// Mean particles per sample.
    pub per_sample: f64,
    /// Time of the first exit, s (`None`: none before the cap).
    pub first_exit: Option<f64>,
    /// Events processed.
    pub events: u64,
    /// Wall time of the run (scene build included), s.
    pub wall_s: f64,
    /// The plateau of M(t), or why none was found.
    pub plateau: Result<Plateau, String>,
}

impl MixRun {
    /// M_∞, if M(t) has a plateau.
    pub fn m_inf(&self) -> Option<Estimate> {
        self.plateau.as_ref().ok().map(|p| p.value)
    }
}

/// Runs the mixers on `threads` workers, in order.
fn run_all(threads: usize, mixers: &[Mixer]) -> Vec<Result<MixRun, String>> {
    let next = AtomicUsize::new(0);
    let done = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..threads.clamp(1, mixers.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(m) = mixers.get(k) else { break };
                    let t0 = std::time::Instant::now();
                    let r = m.run().map(|mut r| {
                        r.wall_s = t0.elapsed().as_secs_f64();
                        r
                    });
                    eprintln!(
                        "  mixing run N = {} + {}, d/d2 = {}, l_sep/D = {}, seed {}: {}",
                        m.n,
                        m.n2(),
                        m.size_ratio,
                        m.l_sep_over_d,
                        m.seed,
                        match &r {
                            Ok(r) => format!(
                                "{} events, {:.1} s, M_inf {}",
                                r.events,
                                r.wall_s,
                                r.m_inf().map_or("none".into(), |e| format!("{e}"))
                            ),
                            Err(e) => format!("failed: {e}"),
                        }
                    );
                    if let Ok(mut v) = done.lock() {
                        v.push((k, r));
                    }
                }
            });
        }
    });
    let mut v = done.into_inner().unwrap_or_default();
    v.sort_by_key(|(k, _)| *k);
    v.into_iter().map(|(_, r)| r).collect()
}

/// The runs of one point (all seeds) and their combined M_∞.
struct Point {
    x: f64,
    mixer: Mixer,
    runs: Vec<MixRun>,
    m_inf: Option<Estimate>,
}

/// Runs `mixers` × seeds, grouping the results by point; failures go to `notes`.
fn points(
    ctx: &Ctx,
    xs_and_mixers: &[(f64, Mixer)],
    notes: &mut Vec<String>,
    what: &str,
) -> Vec<Point> {
    let seeds = ctx.seeds();
    let all: Vec<Mixer> = xs_and_mixers
        .iter()
        .flat_map(|(_, m)| seeds.iter().map(move |&s| Mixer { seed: s, ..*m }))
        .collect();
    let mut results = run_all(ctx.runs.threads(), &all).into_iter();
    xs_and_mixers
        .iter()
        .map(|&(x, mixer)| {
            let mut runs = Vec::new();
            for r in results.by_ref().take(seeds.len()) {
                match r {
                    Ok(r) => {
                        if let Err(e) = &r.plateau {
                            notes.push(format!(
                                "{what} = {x}, seed {}: no plateau: {e}",
                                r.mixer.seed
                            ));
                        }
                        runs.push(r);
                    }
                    Err(e) => notes.push(format!("{what} = {x}: run failed: {e}")),
                }
            }
            let v: Vec<Estimate> = runs.iter().filter_map(MixRun::m_inf).collect();
            Point {
                x,
                mixer,
                m_inf: combine(&v),
                runs,
            }
        })
        .collect()
}

fn table_header(x_name: &str) -> Table {
    Table::new(&[
        "N_p",
        x_name,
        "N + N₂",
        "particles per sample",
        "M(0)",
        "M_∞ (per seed)",
        "plateau from (s)",
        "first exit (s)",
        "M before the first exit",
        "M_∞",
        "events",
        "wall s",
    ])
}

fn table_row(t: &mut Table, p: &Point) {
    let join = |f: &dyn Fn(&MixRun) -> String| p.runs.iter().map(f).collect::<Vec<_>>().join(", ");
    t.row(vec![
        format!("{:.1}", p.mixer.n_p()),
        format!("{}", p.x),
        format!("{} + {}", p.mixer.n, p.mixer.n2()),
        join(&|r| format!("{:.1}", r.per_sample)),
        join(&|r| r.m.first().map_or("—".into(), |m| format!("{m:.3}"))),
        join(&|r| r.m_inf().map_or("—".into(), |e| format!("{:.3}", e.value))),
        join(&|r| {
            r.plateau
                .as_ref()
                .map_or("—".into(), |p| format!("{:.2}", p.start))
        }),
        join(&|r| r.first_exit.map_or("—".into(), |t| format!("{t:.2}"))),
        join(&|r| r.m.last().map_or("—".into(), |m| format!("{m:.3}"))),
        p.m_inf.map_or("—".into(), |e| est(e, 1.0, 3)),
        format!("{}", p.runs.iter().map(|r| r.events).sum::<u64>()),
        format!("{:.1}", p.runs.iter().map(|r| r.wall_s).sum::<f64>()),
    ]);
}

/// Fig 5.7 check: every run's M(t) rises from M(0) to a plateau.
fn rises_to_plateau(points: &[Point]) -> Check {
    let runs: Vec<&MixRun> = points.iter().flat_map(|p| &p.runs).collect();
    let with = runs.iter().filter(|r| r.plateau.is_ok()).count();
    let rise: Vec<f64> = runs
        .iter()
        .filter_map(|r| Some(r.m_inf()?.value - r.m.first()?))
        .collect();
    let min_rise = rise.iter().copied().fold(f64::INFINITY, f64::min);
    let ok = !runs.is_empty() && with == runs.len() && min_rise > 0.2;
    Check {
        expectation: "M rises with t to a plateau M_∞ (Fig 5.7)".into(),
        measured: format!(
            "plateau found in {with} of {} runs; smallest rise M_∞ − M(0) = {min_rise:.3} \
             (criterion: a plateau in every run and a rise > 0.2)",
            runs.len()
        ),
        verdict: if runs.is_empty() {
            Verdict::Missing
        } else if ok {
            Verdict::Yes
        } else {
            Verdict::No
        },
    }
}

/// M_∞ of every point within [`M_TOL`] of [`M_INF`].
fn near_thesis(label: &str, ps: &[&Point]) -> Check {
    let vals: Vec<(f64, Estimate)> = ps.iter().filter_map(|p| Some((p.x, p.m_inf?))).collect();
    let inside = vals
        .iter()
        .filter(|(_, e)| (e.value - M_INF).abs() <= M_TOL)
        .count();
    Check {
        expectation: format!("M_∞ ≈ 0.8 ({label}, l_sep/D = 1)"),
        measured: format!(
            "M_∞ = {} at d/d₂ = {} (reference {M_INF}, tolerance ±{M_TOL}); {inside} of {} \
             measured points within{}",
            vals.iter()
                .map(|(_, e)| est(*e, 1.0, 3))
                .collect::<Vec<_>>()
                .join(", "),
            vals.iter()
                .map(|(x, _)| format!("{x}"))
                .collect::<Vec<_>>()
                .join(", "),
            vals.len(),
            if vals.len() < ps.len() {
                format!(
                    "; {} of {} points without a plateau (see notes)",
                    ps.len() - vals.len(),
                    ps.len()
                )
            } else {
                String::new()
            }
        ),
        verdict: if vals.is_empty() {
            Verdict::Missing
        } else if inside == vals.len() {
            Verdict::Yes
        } else {
            Verdict::No
        },
    }
}

/// M_∞ changes by less than [`FLAT`] over the range of x (a fitted line's change).
fn flat(expectation: String, x_name: &str, ps: &[&Point]) -> Check {
    let (xs, ys): (Vec<f64>, Vec<Estimate>) =
        ps.iter().filter_map(|p| Some((p.x, p.m_inf?))).unzip();
    let Some(s) = slope(&xs, &ys) else {
        return Check {
            expectation,
            measured: format!("fewer than 2 points with a plateau ({})", xs.len()),
            verdict: Verdict::Missing,
        };
    };
    let range = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - xs.iter().copied().fold(f64::INFINITY, f64::min);
    let change = s.value * range;
    Check {
        expectation,
        measured: format!(
            "slope {} per unit {x_name}, i.e. a change of {change:+.3} ± {:.3} over {x_name} = \
             {:.1}–{:.1} (criterion |change| ≤ {FLAT})",
            est(s, 1.0, 3),
            s.std_error * range,
            xs.first().copied().unwrap_or(f64::NAN),
            xs.last().copied().unwrap_or(f64::NAN),
        ),
        verdict: if change.abs() <= FLAT {
            Verdict::Yes
        } else {
            Verdict::No
        },
    }
}

fn m_series(r: &MixRun) -> Vec<(f64, f64)> {
    r.t.iter().copied().zip(r.m.iter().copied()).collect()
}

/// Fig 5.9 (and the M(t) of Fig 5.7): M_∞ against d/d₂ for N_p = 25 and 63, l_sep/D = 1.
pub fn fig5_9(ctx: &mut Ctx) -> Result<Figure, String> {
    // Table 5.1: N = 400 (N_p = 25) for d/d₂ = 1.1–2.0 and N = 1000 (N_p = 63) up to 1.7 only
    // ("x" beyond: N₂ = 8000 would cost as much as the rest of the figure).
    let full: Vec<f64> = (11..=20).map(|k| f64::from(k) / 10.0).collect();
    let groups: Vec<(usize, Vec<f64>)> = vec![
        (400, ctx.pick(vec![1.1, 1.5, 2.0], full.clone())),
        (1000, ctx.pick(vec![1.1, 1.4, 1.7], full[..7].to_vec())),
    ];
    let ratios: Vec<f64> = groups[0].1.clone();
    let seeds = ctx.seeds();
    let template = Mixer::thesis(400, 1.1, 1.0, seeds[0]);
    let mut fig = Figure::new(
        "fig5_9",
        "mixing index M_∞ against d/d₂ (Figs 5.7, 5.9; on ED)",
        format!(
            "Two blobs through `tamis::scene::Scene` (two `BlobSpec`s and `blob_separation`): \
             N steel particles d = D/10 and N₂ = round(N (d/d₂)³) steel particles d₂ (equal \
             volume and mass), face-to-face gap l_sep = 1 D along x, symmetric about the bed \
             axis, one D above a Powell bed D = 16 mm (5 % dispersion), H/D = {}, base {} D × {} \
             D laterally periodic; e_pg = 0.84, e_pp = 0.99. Engine: event-driven (`tamis_event`, \
             TC t_c = 1 µs, rest rule on) instead of the thesis' MD, valid here since \
             N_p ≤ 63 < 175 (both species counted) and ~10× cheaper. M(t) = Rose index (5.15) of \
             `tamis_analysis::mixing::rose_index` over K = √N equal-mass half-circle samples \
             (signed radius about the bed axis, half-planes split by the plane x = axis), every \
             {} s until the first exit; M_∞ = `mixing_plateau` (≥ {PLATEAU_POINTS} trailing \
             samples, drift ≤ {PLATEAU_TOL} M), median over the plateau. Seeds {seeds:?}; \
             M_∞ per point = mean over seeds (error: the larger of the runs' own and the \
             seed-to-seed scatter).",
            template.h_over_d,
            template.lateral_over_d,
            template.lateral_over_d,
            template.sample_interval
        ),
    );
    let mut notes = Vec::new();
    let mut pts_by_group = Vec::new();
    for (n, rs) in &groups {
        let xm: Vec<(f64, Mixer)> = rs
            .iter()
            .map(|&r| (r, Mixer::thesis(*n, r, 1.0, 0)))
            .collect();
        pts_by_group.push(points(ctx, &xm, &mut notes, "d/d₂"));
    }
    let all: Vec<Point> = pts_by_group.into_iter().flatten().collect();
    fig.checks.push(rises_to_plateau(&all));
    let mut table = table_header("d/d₂");
    let mut series = Vec::new();
    for (n, _) in &groups {
        let ps: Vec<&Point> = all.iter().filter(|p| p.mixer.n == *n).collect();
        let label = format!(
            "N_p = {:.0}",
            ps.first().map_or(f64::NAN, |p| p.mixer.n_p())
        );
        fig.checks.push(near_thesis(&label, &ps));
        fig.checks.push(flat(
            format!("M_∞ independent of d/d₂ in 1.1–2.0 ({label})"),
            "d/d₂",
            &ps,
        ));
        for p in &ps {
            table_row(&mut table, p);
        }
        series.push(Series::new(
            label,
            ps.iter()
                .filter_map(|p| Some((p.x, p.m_inf?.value, p.m_inf?.std_error)))
                .collect(),
        ));
    }
    let (lo, hi) = (ratios[0], ratios[ratios.len() - 1]);
    series.push(Series::curve(
        format!("thesis M_∞ ≈ {M_INF}"),
        vec![(lo, M_INF), (hi, M_INF)],
    ));
    plot::xy(
        &ctx.out.join("fig5_9.svg"),
        &Axes::new("Fig 5.9 — M_∞ against d/d₂, l_sep/D = 1", "d/d₂", "M_∞"),
        &series,
    )?;
    fig.plots.push("fig5_9.svg".into());
    // Fig 5.7: M(t) of the first seed, N_p = 25, smallest and largest d/d₂.
    let mut curves = Vec::new();
    for p in all.iter().filter(|p| p.mixer.n == groups[0].0) {
        if (p.x == lo || p.x == hi)
            && let Some(r) = p.runs.first()
        {
            let mut s = Series::new(
                format!("d/d₂ = {}, seed {}", p.x, r.mixer.seed),
                m_series(r).into_iter().map(|(t, m)| (t, m, 0.0)).collect(),
            );
            s.markers = false;
            curves.push(s);
        }
    }
    if !curves.is_empty() {
        plot::xy(
            &ctx.out.join("fig5_7.svg"),
            &Axes::new(
                "Fig 5.7 — M(t) until the first exit, N_p = 25, l_sep/D = 1",
                "t (s)",
                "M",
            ),
            &curves,
        )?;
        fig.plots.push("fig5_7.svg".into());
    }
    fig.table = table;
    notes.push(format!(
        "A random mixture in samples of n particles has σ_m² ≈ σ₀²/n, i.e. M ≈ 1 − 1/n (≈ {:.2} \
         for the smallest samples here): M_∞ below that measures incomplete mixing, and M_∞ \
         depends on the sample size m₀, which the thesis does not give.",
        1.0 - 1.0
            / all
                .iter()
                .flat_map(|p| &p.runs)
                .map(|r| r.per_sample)
                .fold(f64::INFINITY, f64::min)
    ));
    notes
        .push("N₂ is rounded from N (d/d₂)³; the thesis' Table 5.1 lists values 0–2 lower.".into());
    fig.notes = notes;
    Ok(fig)
}

/// Figs 5.10–5.11: M(t) and M_∞ against l_sep (N_p = 25, d/d₂ = 1.1): the plateau is reached
/// sooner for smaller l_sep; M_∞ decreases only slightly.
pub fn fig5_10(ctx: &mut Ctx) -> Result<Figure, String> {
    let seps: Vec<f64> = ctx.pick(
        vec![0.3, 0.5, 0.7, 1.0],
        vec![0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0],
    );
    let seeds = ctx.seeds();
    let mut fig = Figure::new(
        "fig5_10",
        "M(t) and M_∞ against l_sep (Figs 5.10–5.11; on ED)",
        format!(
            "The scene of fig5_9 with N = 400 (N_p = 25), d/d₂ = 1.1 and l_sep/D = {seps:?}. \
             Seeds {seeds:?}. Plateau start = `mixing_plateau`'s start, mean over seeds."
        ),
    );
    let xm: Vec<(f64, Mixer)> = seps
        .iter()
        .map(|&l| (l, Mixer::thesis(400, 1.1, l, 0)))
        .collect();
    let mut notes = Vec::new();
    let ps = points(ctx, &xm, &mut notes, "l_sep/D");
    let starts: Vec<(f64, Estimate)> = ps
        .iter()
        .filter_map(|p| {
            let v: Vec<Estimate> = p
                .runs
                .iter()
                .filter_map(|r| r.plateau.as_ref().ok())
                .map(|pl| Estimate::new(pl.start, 0.0))
                .collect();
            Some((p.x, combine(&v)?))
        })
        .collect();
    let (sx, sy): (Vec<f64>, Vec<Estimate>) = starts.iter().copied().unzip();
    fig.checks.push(monotone(
        "the plateau is reached sooner for smaller l_sep (Fig 5.10, N_p = 25, d/d₂ = 1.1)",
        &sx,
        &sy,
        Direction::Increasing,
        "plateau start (s) per unit l_sep/D",
    ));
    let refs: Vec<&Point> = ps.iter().collect();
    fig.checks.push(flat(
        "M_∞ depends little on l_sep (slight decrease, Fig 5.11)".into(),
        "l_sep/D",
        &refs,
    ));
    let mut table = table_header("l_sep/D");
    for p in &ps {
        table_row(&mut table, p);
    }
    fig.table = table;
    let curves: Vec<Series> = ps
        .iter()
        .filter_map(|p| {
            let r = p.runs.first()?;
            let mut s = Series::new(
                format!("l_sep = {} D, seed {}", p.x, r.mixer.seed),
                m_series(r).into_iter().map(|(t, m)| (t, m, 0.0)).collect(),
            );
            s.markers = false;
            Some(s)
        })
        .collect();
    if !curves.is_empty() {
        plot::xy(
            &ctx.out.join("fig5_10.svg"),
            &Axes::new(
                "Fig 5.10 — M(t) for several l_sep, N_p = 25, d/d₂ = 1.1",
                "t (s)",
                "M",
            ),
            &curves,
        )?;
        fig.plots.push("fig5_10.svg".into());
    }
    plot::xy(
        &ctx.out.join("fig5_11.svg"),
        &Axes::new(
            "Fig 5.11 — M_∞ against l_sep, N_p = 25, d/d₂ = 1.1",
            "l_sep/D",
            "M_∞",
        ),
        &[Series::new(
            "M_∞",
            ps.iter()
                .filter_map(|p| Some((p.x, p.m_inf?.value, p.m_inf?.std_error)))
                .collect(),
        )],
    )?;
    fig.plots.push("fig5_11.svg".into());
    fig.notes = notes;
    Ok(fig)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(x: f64, m: f64) -> Point {
        Point {
            x,
            mixer: Mixer::thesis(400, x, 1.0, 1),
            runs: Vec::new(),
            m_inf: Some(Estimate::new(m, 0.01)),
        }
    }

    #[test]
    fn equal_volumes_give_the_table_5_1_crowding() {
        for (r, n2) in [(1.1, 532), (1.5, 1350), (2.0, 3200)] {
            let m = Mixer::thesis(400, r, 1.0, 1);
            assert_eq!(m.n2(), n2);
            // N_p counts both species: twice the 12.6 of N = 400 at D/d = 10.
            assert!((m.n_p() - 25.2).abs() < 0.05, "{r}: {}", m.n_p());
        }
        assert!((Mixer::thesis(1000, 1.3, 1.0, 1).n_p() - 63.0).abs() < 0.05);
    }

    #[test]
    fn verdicts_follow_the_tolerances() {
        let good = [point(1.1, 0.82), point(1.5, 0.79), point(2.0, 0.76)];
        let refs: Vec<&Point> = good.iter().collect();
        assert_eq!(near_thesis("g", &refs).verdict, Verdict::Yes);
        assert_eq!(flat("f".into(), "x", &refs).verdict, Verdict::Yes);
        let bad = [point(1.1, 0.9), point(1.5, 0.7), point(2.0, 0.5)];
        let refs: Vec<&Point> = bad.iter().collect();
        assert_eq!(near_thesis("b", &refs).verdict, Verdict::No);
        assert_eq!(flat("f".into(), "x", &refs).verdict, Verdict::No);
    }

    #[test]
    fn two_blobs_start_segregated_and_mix() {
        let m = Mixer {
            h_over_d: 4.0,
            lateral_over_d: 5.0,
            sample_interval: 0.005,
            ..Mixer::thesis(30, 1.5, 0.5, 3)
        };
        let built = m.scene().build().unwrap();
        let p = &built.system.particles;
        assert_eq!(p.len(), 30 + m.n2());
        // Blob 1 left of the axis, blob 2 right, a face-to-face gap of l_sep.
        let cx = built.receptacle_centre[0];
        let right_1 = (0..30)
            .map(|i| p.pos[i].x + p.radius[i])
            .fold(f64::MIN, f64::max);
        let left_2 = (30..p.len())
            .map(|i| p.pos[i].x - p.radius[i])
            .fold(f64::MAX, f64::min);
        assert!(right_1 < cx && left_2 > cx);
        assert!((left_2 - right_1 - 0.5 * BED_D).abs() < 1e-9 * BED_D);
        let r = m.run().unwrap();
        assert!(r.first_exit.is_some(), "{:?}", r.first_exit);
        assert!(
            r.m.len() > 10 && r.t.windows(2).all(|w| w[1] > w[0]),
            "{} samples, first exit {:?}",
            r.m.len(),
            r.first_exit
        );
        assert!(r.m[0] < 0.2, "M(0) = {}", r.m[0]);
        let last = *r.m.last().unwrap();
        assert!(last > r.m[0] + 0.2, "M rose only from {} to {last}", r.m[0]);
    }
}
