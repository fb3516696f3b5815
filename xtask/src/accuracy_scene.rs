//! `cargo xtask accuracy --scene`: what the choices of a percolation run do to its observables,
//! and what each costs in CPU time, at the scale of a whole scene.
//!
//! Scenes: a dilute and a dense variant of the chapter-4 experiment (D/d 10, thesis
//! restitutions and stiffness) and, at `--size large`, the full-mode MD scene of `validate`.
//! Variants: dt ∈ {t_c/25, t_c/50, t_c/100, t_c/200} with velocity Verlet (the scene default,
//! Lominé 2007 §3.5.3 takes t_c/100); the other integrators of the soft registry at t_c/100;
//! contacts 4× and 16× softer with dt scaled to the softer t_c (and `validate --quick`'s
//! 16× softer at t_c/50); the event-driven engine; multi-rate stepping. Every variant runs the
//! same seeds (the same beds and blobs), so a deviation is the seed-paired difference from the
//! reference (t_c/200), with the seeds' scatter as its error bar. Cost is the thread CPU time
//! of each whole run (release to the last particle exited or trapped).
//!
//! Writes `docs/accuracy/scene.md` and one Pareto SVG per observable (`scene-*.svg`); a
//! `--size smoke` run (CI) or an `--only` run is partial and writes under
//! `target/xtask/partial/` ([`crate::out`]). Finished runs are cached under
//! `target/xtask/accuracy-scene/` by the hash of their resolved scene, so an interrupted sweep
//! resumes; `--fresh` ignores the cache.

use std::fmt::Write as _;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use plotters::prelude::*;
use serde::{Deserialize, Serialize};
use tamis::scene::{EngineKind, Scene};
use tamis_analysis::Estimate;
use tamis_cli::svg::COLORS;
use tamis_harness::timing::thread_cpu_time;
use tamis_integrate::Scheme;
use tamis_soft::Stepping;
use tamis_validate::campaign::{RunRecord, RunSpec, describe, execute};
use tamis_validate::observables::{self, combine};
use tamis_validate::scenes::Percolation;

use crate::sysinfo;

/// How large the sweep is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Size {
    /// Tiny scenes, two seeds: the pipeline only (CI). Partial.
    Smoke,
    /// The committed report's scenes.
    Standard,
    /// The issue's scale: N = 300 and 3000 at H/D 6 on a 10 D base, and the full-mode scene
    /// (N = 1000, H/D 14); hundreds of core-hours.
    Large,
}

#[derive(clap::Parser, Debug)]
#[command(
    name = "cargo xtask accuracy --scene",
    about = "Scene-level accuracy against CPU time (docs/accuracy/scene.md)"
)]
struct Args {
    /// Selects this command (`cargo xtask accuracy --scene`).
    #[arg(long)]
    scene: bool,
    /// Sweep size; `smoke` is partial (target/xtask/partial/).
    #[arg(long, value_enum, default_value = "standard")]
    size: Size,
    /// Seeds per variant (default: 2 smoke, 4 standard, 8 large).
    #[arg(long)]
    seeds: Option<usize>,
    /// Runs at a time (each on one thread).
    #[arg(long, default_value_t = 2)]
    jobs: usize,
    /// Only this scene (partial run).
    #[arg(long)]
    only: Option<String>,
    /// Ignore cached runs.
    #[arg(long)]
    fresh: bool,
}

/// One scene of the sweep.
#[derive(Debug, Clone)]
struct SceneDef {
    name: &'static str,
    base: Percolation,
}

fn scenes(size: Size) -> Vec<SceneDef> {
    let md = |n: usize, h: f64, lateral: f64, cap: f64| Percolation {
        h_over_d: h,
        lateral_over_d: lateral,
        time_cap: cap,
        ..Percolation::md(n, 0)
    };
    match size {
        Size::Smoke => vec![
            SceneDef {
                name: "dilute",
                base: md(8, 3.0, 6.0, 4.0),
            },
            SceneDef {
                name: "dense",
                base: md(40, 3.0, 6.0, 4.0),
            },
        ],
        Size::Standard => vec![
            SceneDef {
                name: "dilute",
                base: md(100, 4.0, 6.0, 20.0),
            },
            SceneDef {
                name: "dense",
                base: md(400, 4.0, 6.0, 20.0),
            },
        ],
        Size::Large => vec![
            SceneDef {
                name: "dilute",
                base: md(300, 6.0, 10.0, 20.0),
            },
            SceneDef {
                name: "dense",
                base: md(3000, 6.0, 10.0, 20.0),
            },
            SceneDef {
                name: "full",
                base: Percolation {
                    time_cap: 20.0,
                    ..Percolation::md(1000, 0)
                },
            },
        ],
    }
}

/// One way of running a scene.
#[derive(Debug, Clone, Copy)]
struct Variant {
    key: &'static str,
    what: &'static str,
    engine: EngineKind,
    dt_divisor: f64,
    /// Contact stiffness relative to the scene's.
    stiffness: f64,
    integrator: Scheme,
    stepping: Stepping,
}

/// The reference variant's key: the smallest step of the default integrator.
const REFERENCE: &str = "dt/200";
/// The scene default (thesis §3.5.3: t_c/100, velocity Verlet).
const DEFAULT: &str = "dt/100";
/// `validate --quick`'s soft-sphere setting (`tamis_validate::sweeps::md`).
const QUICK: &str = "k/16 dt/50";

fn variants() -> Vec<Variant> {
    let vv = Variant {
        key: "",
        what: "",
        engine: EngineKind::Soft,
        dt_divisor: 100.0,
        stiffness: 1.0,
        integrator: Scheme::VelocityVerletHalf,
        stepping: Stepping::Plain,
    };
    let dt = |key, what, d| Variant {
        key,
        what,
        dt_divisor: d,
        ..vv
    };
    vec![
        dt("dt/200", "velocity Verlet, dt = t_c/200 (reference)", 200.0),
        dt(
            "dt/100",
            "velocity Verlet, dt = t_c/100 (scene default, thesis §3.5.3)",
            100.0,
        ),
        dt("dt/50", "velocity Verlet, dt = t_c/50", 50.0),
        dt("dt/25", "velocity Verlet, dt = t_c/25", 25.0),
        Variant {
            key: "stormer",
            what: "Störmer (3.51), dt = t_c/100",
            integrator: Scheme::Stormer,
            ..vv
        },
        Variant {
            key: "vv-full",
            what: "velocity Verlet with full-step velocities in the forces, dt = t_c/100",
            integrator: Scheme::VelocityVerletFull,
            ..vv
        },
        Variant {
            key: "gear4",
            what: "Gear predictor–corrector, 4 values, dt = t_c/100",
            integrator: Scheme::Gear4,
            ..vv
        },
        Variant {
            key: "k/4",
            what: "contacts 4× softer (t_c × 2), dt = t_c/100 of the softer contact",
            stiffness: 0.25,
            ..vv
        },
        Variant {
            key: "k/16",
            what: "contacts 16× softer (t_c × 4), dt = t_c/100 of the softer contact",
            stiffness: 1.0 / 16.0,
            ..vv
        },
        Variant {
            key: "k/16 dt/50",
            what: "contacts 16× softer, dt = t_c/50 of the softer contact (validate --quick)",
            stiffness: 1.0 / 16.0,
            dt_divisor: 50.0,
            ..vv
        },
        Variant {
            key: "event",
            what: "event-driven hard spheres (frictionless, spin-free, the rest rule)",
            engine: EngineKind::Event,
            ..vv
        },
        Variant {
            key: "multirate",
            what: "multi-rate stepping, dt = t_c/100",
            stepping: Stepping::Multirate,
            ..vv
        },
    ]
}

impl Variant {
    fn spec(&self, base: &Percolation, seed: u64) -> RunSpec {
        let p = Percolation {
            engine: self.engine,
            dt_divisor: self.dt_divisor,
            stiffness: base.stiffness * self.stiffness,
            seed,
            ..*base
        };
        let mut s: Scene = p.scene();
        s.integrator = self.integrator;
        s.stepping = self.stepping;
        RunSpec::new(s)
    }

    /// Relative cost estimate for scheduling (largest runs first): steps ∝ divisor × √stiffness.
    fn weight(&self, base: &Percolation) -> f64 {
        let w = if self.engine == EngineKind::Event {
            2.0
        } else {
            // Steps per unit time ∝ dt_divisor / t_c, and t_c ∝ 1/√k.
            self.dt_divisor * self.stiffness.sqrt()
        };
        w * base.n as f64
    }
}

/// A run and the thread CPU time it took.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct Timed {
    pub(crate) cpu_s: f64,
    pub(crate) record: RunRecord,
}

/// The observables compared, with how they are read off a run.
type Observable = (
    &'static str,
    &'static str,
    fn(&RunRecord) -> Result<Estimate, String>,
);

const OBSERVABLES: [Observable; 4] = [
    (
        "t",
        "⟨t⟩ (mean net transit time, §4.2.2)",
        observables::mean_transit,
    ),
    (
        "vstat",
        "V_stat (stationary velocity, §4.2.1)",
        observables::v_stat,
    ),
    ("dperp", "D_⊥ (4.5)", observables::d_perp),
    ("dpar", "D_∥ (4.6)", observables::d_par),
];

/// Mean and 95 % confidence half-width (Student t) of `v`, as the contact costs compute them
/// ([`tamis_harness::timing::Estimate::from_samples`]); half-width infinite for one value.
fn mean_ci(v: &[f64]) -> (f64, f64) {
    let e = tamis_harness::timing::Estimate::from_samples(v, 0.95, f64::INFINITY);
    (e.mean_ns, e.half_width_ns)
}

/// A seed-paired deviation and the seeds it rests on.
#[derive(Debug, Clone)]
struct Dev {
    /// Relative deviation from the reference, with its standard error.
    dev: Estimate,
    /// The variant's own value over the seeds used.
    value: Estimate,
    /// Seeds where both the variant and the reference have a value.
    used: usize,
    /// Why each other seed has none ("seed k: …"), variant or reference.
    skipped: Vec<String>,
}

/// Fewest seed pairs a deviation is computed from: fewer cannot give an error bar.
const MIN_PAIRS: usize = 2;

/// Seed-paired relative deviation of `runs` from `reference`: per seed (v − r)/r̄ with the
/// runs' own errors combined, then [`combine`] over seeds (mean, and the larger of the seeds'
/// scatter and the runs' own errors), over the seeds where both have a value. The others are
/// named in [`Dev::skipped`]; with fewer than [`MIN_PAIRS`] pairs left, `Err` names them all.
fn deviation(
    runs: &[&RunRecord],
    reference: &[&RunRecord],
    f: fn(&RunRecord) -> Result<Estimate, String>,
) -> Result<Dev, String> {
    let get = |r: &RunRecord| -> Result<Estimate, String> {
        r.ok().and_then(f).and_then(|e| {
            if e.value.is_finite() {
                Ok(e)
            } else {
                Err("not finite".into())
            }
        })
    };
    let mut pairs = Vec::new();
    let mut skipped = Vec::new();
    for (k, (a, b)) in runs.iter().zip(reference).enumerate() {
        match (get(a), get(b)) {
            (Ok(x), Ok(y)) => pairs.push((x, y)),
            (Err(e), _) => skipped.push(format!("seed {k}: {e}")),
            (_, Err(e)) => skipped.push(format!("seed {k}: reference: {e}")),
        }
    }
    if pairs.len() < MIN_PAIRS {
        return Err(if skipped.is_empty() {
            "no runs".to_string()
        } else {
            skipped.join("; ")
        });
    }
    let r: Vec<Estimate> = pairs.iter().map(|p| p.1).collect();
    let v: Vec<Estimate> = pairs.iter().map(|p| p.0).collect();
    let r_mean = combine(&r).ok_or("no reference runs")?;
    let scale = r_mean.value.abs();
    if scale == 0.0 {
        return Err("reference is zero".into());
    }
    let diffs: Vec<Estimate> = pairs
        .iter()
        .map(|(a, b)| {
            Estimate::new(
                (a.value - b.value) / scale,
                (a.std_error.powi(2) + b.std_error.powi(2)).sqrt() / scale,
            )
        })
        .collect();
    Ok(Dev {
        dev: combine(&diffs).ok_or("no runs")?,
        value: combine(&v).ok_or("no runs")?,
        used: pairs.len(),
        skipped,
    })
}

/// One (scene, variant) cell of the results.
#[derive(Debug, Clone)]
struct Cell {
    variant: Variant,
    /// CPU s per run: mean and 95 % half-width over seeds.
    cpu: (f64, f64),
    /// Per observable: the deviation, or why there is none.
    dev: Vec<Result<Dev, String>>,
    /// Runs that failed, with their messages.
    failed: Vec<String>,
    /// Particles left inside at the end, over all seeds.
    inside: usize,
}

impl Cell {
    /// Whether observable `k` is shown within `tol` at 95 %: |dev| + 2σ ≤ tol.
    fn within(&self, k: usize, tol: f64) -> bool {
        matches!(&self.dev[k], Ok(d) if d.dev.value.abs() + 2.0 * d.dev.std_error <= tol)
    }
    /// Whether observable `k` deviates significantly (|dev| > 2σ).
    fn significant(&self, k: usize) -> bool {
        matches!(&self.dev[k], Ok(d) if d.dev.value.abs() > 2.0 * d.dev.std_error)
    }
}

/// Runs every spec (label, scheduling weight, spec) not in the cache, `jobs` at a time,
/// heaviest first, each on its own thread (thread CPU time measured around it) and cached under
/// `cache` by its content key; returns the results in the order of `specs`. `what` names the
/// command in its progress lines.
pub(crate) fn run_all(
    what: &str,
    specs: &[(String, f64, RunSpec)],
    cache: &Path,
    jobs: usize,
    fresh: bool,
    commit: &str,
) -> Result<Vec<Timed>, String> {
    std::fs::create_dir_all(cache).map_err(|e| format!("{}: {e}", cache.display()))?;
    let path = |s: &RunSpec| cache.join(format!("{}.json", s.key().0));
    let mut out: Vec<Option<Timed>> = specs
        .iter()
        .map(|(_, _, s)| {
            if fresh {
                return None;
            }
            std::fs::read(path(s))
                .ok()
                .and_then(|b| serde_json::from_slice(&b).ok())
        })
        .collect();
    let mut todo: Vec<usize> = (0..specs.len()).filter(|&i| out[i].is_none()).collect();
    todo.sort_by(|&a, &b| specs[b].1.total_cmp(&specs[a].1));
    let cached = specs.len() - todo.len();
    eprintln!(
        "{what}: {} runs ({} cached, {} to run, {} at a time)",
        specs.len(),
        cached,
        todo.len(),
        jobs
    );
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let results = Mutex::new(Vec::new());
    let write_err = Mutex::new(None::<String>);
    std::thread::scope(|sc| {
        for _ in 0..jobs.clamp(1, todo.len().max(1)) {
            sc.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&i) = todo.get(k) else { break };
                    let (label, _, spec) = &specs[i];
                    let t0 = thread_cpu_time();
                    let record = execute(spec, commit);
                    let cpu_s = (thread_cpu_time() - t0).as_secs_f64();
                    let timed = Timed { cpu_s, record };
                    let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                    eprintln!(
                        "[{n}/{}] {label}: {cpu_s:.1} CPU s, {}",
                        todo.len(),
                        timed.record.error.as_deref().unwrap_or(&timed.record.stop)
                    );
                    match serde_json::to_vec(&timed) {
                        Ok(b) => {
                            if let Err(e) = std::fs::write(path(spec), b) {
                                *write_err.lock().unwrap_or_else(|p| p.into_inner()) =
                                    Some(format!("caching {label}: {e}"));
                            }
                        }
                        Err(e) => {
                            *write_err.lock().unwrap_or_else(|p| p.into_inner()) =
                                Some(format!("serialising {label}: {e}"));
                        }
                    }
                    results
                        .lock()
                        .unwrap_or_else(|p| p.into_inner())
                        .push((i, timed));
                }
            });
        }
    });
    if let Some(e) = write_err.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    for (i, t) in results.into_inner().unwrap_or_else(|p| p.into_inner()) {
        out[i] = Some(t);
    }
    out.into_iter()
        .enumerate()
        .map(|(i, t)| t.ok_or_else(|| format!("run {} produced nothing", specs[i].0)))
        .collect()
}

/// Runs the command.
pub fn run(args: &[String]) -> Result<(), String> {
    let a: Args = crate::out::parse_or_exit("cargo xtask accuracy --scene", args);
    let root = crate::out::workspace_root();
    let seeds = a.seeds.unwrap_or(match a.size {
        Size::Smoke => 2,
        Size::Standard => 4,
        Size::Large => 8,
    });
    if seeds == 0 {
        return Err("--seeds 0: at least 1 seed is needed (2 or more for error bars)".into());
    }
    let mut defs = scenes(a.size);
    if let Some(only) = &a.only {
        defs.retain(|d| d.name == only);
        if defs.is_empty() {
            let names: Vec<_> = scenes(a.size).iter().map(|d| d.name).collect();
            return Err(format!(
                "--only {only:?}: no such scene at this size; scenes: {}",
                names.join(", ")
            ));
        }
    }
    let partial = a.size == Size::Smoke || a.only.is_some();
    let commit = sysinfo::git_commit_in(&root);
    let date = sysinfo::now_utc();
    let load_before = sysinfo::load_avg();
    let vars = variants();
    let mut specs = Vec::new();
    for d in &defs {
        for v in &vars {
            for k in 0..seeds as u64 {
                specs.push((
                    format!("{} {} seed {k}", d.name, v.key),
                    v.weight(&d.base),
                    v.spec(&d.base, 1 + k),
                ));
            }
        }
    }
    let cache = root.join("target/xtask/accuracy-scene");
    let t0 = std::time::Instant::now();
    let timed = run_all("accuracy --scene", &specs, &cache, a.jobs, a.fresh, &commit)?;
    let wall = t0.elapsed().as_secs_f64();
    let load_after = sysinfo::load_avg();
    let mut tables = Vec::new();
    let per = seeds;
    for (si, d) in defs.iter().enumerate() {
        let block = &timed[si * vars.len() * per..(si + 1) * vars.len() * per];
        let of = |vi: usize| -> Vec<&Timed> { block[vi * per..(vi + 1) * per].iter().collect() };
        let ref_i = vars
            .iter()
            .position(|v| v.key == REFERENCE)
            .ok_or("no reference variant")?;
        let reference: Vec<&RunRecord> = of(ref_i).iter().map(|t| &t.record).collect();
        let cells: Vec<Cell> = vars
            .iter()
            .enumerate()
            .map(|(vi, v)| {
                let runs = of(vi);
                let recs: Vec<&RunRecord> = runs.iter().map(|t| &t.record).collect();
                let cpu: Vec<f64> = runs.iter().map(|t| t.cpu_s).collect();
                Cell {
                    variant: *v,
                    cpu: mean_ci(&cpu),
                    dev: OBSERVABLES
                        .iter()
                        .map(|(_, _, f)| deviation(&recs, &reference, *f))
                        .collect(),
                    failed: recs
                        .iter()
                        .enumerate()
                        .filter_map(|(k, r)| r.error.as_ref().map(|e| format!("seed {k}: {e}")))
                        .collect(),
                    inside: recs.iter().map(|r| r.still_inside).sum(),
                }
            })
            .collect();
        tables.push((d.clone(), cells));
    }
    let dir = crate::out::report_path(&root, "docs/accuracy", partial);
    if partial {
        crate::out::announce_partial("accuracy --scene (smoke or --only)", &dir);
    }
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for (k, (key, what, _)) in OBSERVABLES.iter().enumerate() {
        let p = dir.join(format!("scene-{key}.svg"));
        pareto(&p, what, k, &tables)?;
        println!("wrote {}", p.display());
    }
    let commits: std::collections::BTreeSet<&str> =
        timed.iter().map(|t| t.record.commit.as_str()).collect();
    let total_cpu: f64 = timed.iter().map(|t| t.cpu_s).sum();
    let meta = Meta {
        command: command_line(a.size, a.seeds, a.only.as_deref()),
        date,
        machine: sysinfo::cpu_model(),
        load: (load_before, load_after),
        commit,
        run_commits: commits.into_iter().map(str::to_string).collect(),
        seeds,
        total_cpu,
        wall,
        jobs: a.jobs,
        debug: cfg!(debug_assertions),
        size: a.size,
    };
    let md = dir.join("scene.md");
    std::fs::write(&md, markdown(&meta, &tables))
        .map_err(|e| format!("writing {}: {e}", md.display()))?;
    println!("wrote {}", md.display());
    Ok(())
}

fn command_line(size: Size, seeds: Option<usize>, only: Option<&str>) -> String {
    let mut s = String::from("cargo xtask accuracy --scene");
    match size {
        Size::Smoke => s.push_str(" --size smoke"),
        Size::Standard => {}
        Size::Large => s.push_str(" --size large"),
    }
    if let Some(k) = seeds {
        let _ = write!(s, " --seeds {k}");
    }
    if let Some(o) = only {
        let _ = write!(s, " --only {o}");
    }
    s
}

/// What the report says about where and how it was made.
struct Meta {
    command: String,
    date: String,
    machine: String,
    load: (String, String),
    commit: String,
    run_commits: Vec<String>,
    seeds: usize,
    total_cpu: f64,
    wall: f64,
    jobs: usize,
    debug: bool,
    size: Size,
}

fn pct(e: &Estimate) -> String {
    format!("{:+.2} % ± {:.2}", 100.0 * e.value, 100.0 * e.std_error)
}

/// A note number for `text` in `notes`, added if new: a failure reason is printed once below
/// its table, not in every cell it empties.
fn note(notes: &mut Vec<String>, text: &str) -> usize {
    match notes.iter().position(|n| n == text) {
        Some(i) => i + 1,
        None => {
            notes.push(text.to_string());
            notes.len()
        }
    }
}

fn fmt_dev(c: &Cell, k: usize, notes: &mut Vec<String>) -> String {
    match &c.dev[k] {
        Ok(d) => {
            let mut out = if c.variant.key == REFERENCE {
                "reference".to_string()
            } else if c.significant(k) {
                format!("**{}**", pct(&d.dev))
            } else {
                pct(&d.dev)
            };
            if !d.skipped.is_empty() {
                let _ = write!(
                    out,
                    " ({} of {} seeds [{}])",
                    d.used,
                    d.used + d.skipped.len(),
                    note(notes, &d.skipped.join("; "))
                );
            }
            out
        }
        Err(e) => format!("n/a [{}]", note(notes, e)),
    }
}

fn markdown(meta: &Meta, tables: &[(SceneDef, Vec<Cell>)]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# What accuracy costs at the scale of a scene\n");
    let _ = writeln!(
        s,
        "Generated by `{}` (`xtask/src/accuracy_scene.rs`); do not edit by hand.\n",
        meta.command
    );
    let _ = writeln!(
        s,
        "- date: {}\n- machine: {}\n- load average (1, 5, 15 min) before: {}; after: {}\n- commit: {}\n\
         - runs made by: {}\n- seeds per variant: {}; runs {} at a time, each on one thread\n\
         - total CPU time of the runs: {:.0} s; wall time of this invocation: {:.0} s (cached runs cost none){}\n",
        meta.date,
        meta.machine,
        meta.load.0,
        meta.load.1,
        meta.commit,
        meta.run_commits.join(", "),
        meta.seeds,
        meta.jobs,
        meta.total_cpu,
        meta.wall,
        if meta.debug {
            "\n- **debug build: CPU times are not representative**"
        } else {
            ""
        }
    );
    let _ = writeln!(s, "## Set-up\n");
    let _ = writeln!(
        s,
        "Each scene is run with every variant below on the same {} seeds (seed k builds the same bed and blob in \
         every variant). Reported per variant:\n\n\
         - **CPU s/run**: thread CPU time of a whole run (release to every particle exited or trapped), mean over \
         seeds ± the 95 % confidence half-width (Student t); the ratio to the reference's mean;\n\
         - **deviation** of each observable from the reference `{REFERENCE}`: per seed (variant − reference) / \
         reference mean, averaged over seeds, ± one standard error (the larger of the seeds' scatter and the runs' \
         own particle-level errors, `tamis_validate::observables::combine`). **Bold**: significant, |deviation| > \
         2σ.\n",
        meta.seeds
    );
    let _ = writeln!(s, "Variants:\n");
    if let Some((_, cells)) = tables.first() {
        for c in cells {
            let _ = writeln!(s, "- `{}`: {}", c.variant.key, c.variant.what);
        }
    }
    let _ = writeln!(s, "\nObservables:\n");
    for (_, what, _) in OBSERVABLES {
        let _ = writeln!(s, "- {what}");
    }
    let _ = writeln!(s);
    for (d, cells) in tables {
        let p = d.base;
        let _ = writeln!(
            s,
            "## Scene `{}`: {}, H/D = {}, base {} D × {} D, N_p = {:.2}\n",
            d.name,
            describe(&p.scene()),
            p.h_over_d,
            p.lateral_over_d,
            p.lateral_over_d,
            p.n_p()
        );
        let reference = cells.iter().find(|c| c.variant.key == REFERENCE);
        let mut notes = Vec::new();
        if let Some(r) = reference {
            let _ = write!(s, "Reference values (mean over seeds ± standard error):");
            for (k, (_, what, _)) in OBSERVABLES.iter().enumerate() {
                match &r.dev[k] {
                    Ok(d) => {
                        let _ = write!(
                            s,
                            " {} = {:.4e} ± {:.1e}",
                            what.split(' ').next().unwrap_or(what),
                            d.value.value,
                            d.value.std_error
                        );
                        if !d.skipped.is_empty() {
                            let _ = write!(
                                s,
                                " ({} of {} seeds [{}])",
                                d.used,
                                d.used + d.skipped.len(),
                                note(&mut notes, &d.skipped.join("; "))
                            );
                        }
                        s.push(';');
                    }
                    Err(e) => {
                        let _ = write!(s, " {what}: n/a [{}];", note(&mut notes, e));
                    }
                }
            }
            let _ = writeln!(s, "\n");
        }
        let ref_cpu = reference.map_or(f64::NAN, |r| r.cpu.0);
        let _ = write!(s, "| variant | CPU s/run | × reference |");
        for (key, _, _) in OBSERVABLES {
            let _ = write!(s, " {key} |");
        }
        let _ = writeln!(s, " left inside | failed |");
        let _ = write!(s, "|---|---|---|");
        for _ in OBSERVABLES {
            let _ = write!(s, "---|");
        }
        let _ = writeln!(s, "---|---|");
        for c in cells {
            let _ = write!(
                s,
                "| `{}` | {:.2} ± {:.2} | {:.2} |",
                c.variant.key,
                c.cpu.0,
                c.cpu.1,
                c.cpu.0 / ref_cpu
            );
            for k in 0..OBSERVABLES.len() {
                let _ = write!(s, " {} |", fmt_dev(c, k, &mut notes));
            }
            let _ = writeln!(
                s,
                " {} | {} |",
                c.inside,
                if c.failed.is_empty() {
                    "0".to_string()
                } else {
                    c.failed.join("; ")
                }
            );
        }
        let _ = writeln!(s);
        if !notes.is_empty() {
            let _ = writeln!(s, "Why a value is missing (n/a):\n");
            for (i, n) in notes.iter().enumerate() {
                let _ = writeln!(s, "{}. {n}", i + 1);
            }
            let _ = writeln!(s);
        }
    }
    let (tested, sig) = tables
        .iter()
        .flat_map(|(_, cells)| cells.iter().filter(|c| c.variant.key != REFERENCE))
        .flat_map(|c| (0..OBSERVABLES.len()).map(move |k| (c, k)))
        .filter(|(c, k)| c.dev[*k].is_ok())
        .fold((0usize, 0usize), |(t, n), (c, k)| {
            (t + 1, n + usize::from(c.significant(k)))
        });
    let _ = writeln!(
        s,
        "Of the {tested} deviations estimated above, {sig} are significant at 2σ; chance alone would make about {:.1} \
         of them so (4.55 % of {tested}, if none were real). Every variant of a scene is compared with the same \
         reference runs, so the reference's own scatter moves all of a scene's deviations of one observable together.\n",
        0.0455 * tested as f64
    );
    let _ = writeln!(s, "## Pareto plots\n");
    let _ = writeln!(
        s,
        "|deviation| from the reference against CPU s per run (log–log), one colour per scene; bars ± 2σ; the \
         line joins each scene's Pareto front (the variants no other variant beats on both cost and deviation).\n"
    );
    for (key, what, _) in OBSERVABLES {
        let _ = writeln!(s, "![{what}](scene-{key}.svg)\n");
    }
    let _ = writeln!(s, "## Recommendation\n");
    let _ = writeln!(
        s,
        "For each scene, observable and tolerance: the cheapest variant shown within the tolerance at 95 % \
         (|deviation| + 2σ ≤ tolerance). Where no variant other than the reference is shown within it, the table \
         says so, and whether the ensemble can resolve that tolerance at all (2σ of the closest variant).\n"
    );
    let _ = writeln!(
        s,
        "| scene | observable | tolerance | use | CPU s/run | saving |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    let mut words = Vec::new();
    for (d, cells) in tables {
        let ref_cpu = cells
            .iter()
            .find(|c| c.variant.key == REFERENCE)
            .map_or(f64::NAN, |c| c.cpu.0);
        for tol in TOLS {
            let mut keys: Vec<(usize, &str)> = OBSERVABLES
                .iter()
                .enumerate()
                .map(|(k, (_, w, _))| (k, *w))
                .collect();
            keys.push((usize::MAX, "all four"));
            for (k, what) in keys {
                let short = what.split(' ').next().unwrap_or(what);
                let ok = |c: &&Cell| {
                    c.variant.key != REFERENCE
                        && if k == usize::MAX {
                            (0..OBSERVABLES.len()).all(|j| c.within(j, tol))
                        } else {
                            c.within(k, tol)
                        }
                };
                let best = cells
                    .iter()
                    .filter(ok)
                    .min_by(|a, b| a.cpu.0.total_cmp(&b.cpu.0));
                match best {
                    Some(c) => {
                        let _ = writeln!(
                            s,
                            "| {} | {short} | {:.0} % | `{}` | {:.2} | {:.1}× |",
                            d.name,
                            100.0 * tol,
                            c.variant.key,
                            c.cpu.0,
                            ref_cpu / c.cpu.0
                        );
                        words.push(format!(
                            "- **{}**: for {} within {:.0} %, use `{}` ({}); it costs {:.2} CPU s per run, {:.1}× less than the reference.",
                            d.name,
                            subject(k, short),
                            100.0 * tol,
                            c.variant.key,
                            c.variant.what,
                            c.cpu.0,
                            ref_cpu / c.cpu.0
                        ));
                    }
                    None => {
                        let res = resolution(cells, k);
                        let why = if res > tol {
                            format!(
                                "none shown; the ensemble cannot resolve {:.0} % (2σ ≥ {:.1} %): more seeds (`--seeds`)",
                                100.0 * tol,
                                100.0 * res
                            )
                        } else {
                            match closest(cells, k) {
                                Some((key, b)) => format!(
                                    "none shown; the closest, `{key}`, is within {:.1} % at 95 %",
                                    100.0 * b
                                ),
                                None => "none shown".to_string(),
                            }
                        };
                        let _ = writeln!(
                            s,
                            "| {} | {short} | {:.0} % | {why} | — | — |",
                            d.name,
                            100.0 * tol
                        );
                        words.push(format!(
                            "- **{}**: for {} within {:.0} %, {why}.",
                            d.name,
                            subject(k, short),
                            100.0 * tol
                        ));
                    }
                }
            }
        }
    }
    let _ = writeln!(s, "\nIn words:\n");
    for w in words {
        let _ = writeln!(s, "{w}");
    }
    let _ = writeln!(s, "\n## The defaults\n");
    for (d, cells) in tables {
        for (key, role) in [
            (DEFAULT, "the scene default (`dt_divisor = 100`)"),
            (QUICK, "`validate --quick`'s soft-sphere setting"),
        ] {
            if let Some(c) = cells.iter().find(|c| c.variant.key == key) {
                let _ = writeln!(s, "- **{}**, `{key}`, {role}: {}", d.name, verdict(c));
            }
        }
    }
    let _ = writeln!(
        s,
        "\n## Regenerate\n\n```\ncargo xtask accuracy --scene                 # standard: N = 100 and 400 at H/D 4 (runs are cached under target/xtask/accuracy-scene/)\n\
         cargo xtask accuracy --scene --size smoke    # CI: tiny scenes, written under target/xtask/partial/\n\
         cargo xtask accuracy --scene --size large    # N = 300 and 3000 at H/D 6, and the full-mode scene (N = 1000, H/D 14)\n```\n"
    );
    if meta.size != Size::Large
        && let Some(h) = extrapolate(tables, &scenes(Size::Large), 8)
    {
        let _ = writeln!(
            s,
            "Cost of `--size large`, extrapolated from this run's CPU time per particle and per unit of bed height \
             (the largest scene here, summed over its variants), scaled by N × H/D and 8 seeds: ≈ {h:.0} core-hours \
             ({:.0} h of wall time at 2 runs at a time).",
            h / 2.0
        );
    }
    s
}

/// Core-hours of running every variant of `target` with `target_seeds` seeds, from the CPU time
/// per particle and per H/D of the largest scene of `tables` (particle-steps ∝ N × H).
fn extrapolate(
    tables: &[(SceneDef, Vec<Cell>)],
    target: &[SceneDef],
    target_seeds: usize,
) -> Option<f64> {
    let (d, cells) = tables.iter().max_by_key(|(d, _)| d.base.n)?;
    let per_run: f64 = cells.iter().map(|c| c.cpu.0).sum();
    let unit = per_run / (d.base.n as f64 * d.base.h_over_d);
    let total: f64 = target
        .iter()
        .map(|t| unit * t.base.n as f64 * t.base.h_over_d * target_seeds as f64)
        .sum();
    total.is_finite().then_some(total / 3600.0)
}

/// What a recommendation is about: one observable, or all four (`usize::MAX`).
fn subject(k: usize, short: &str) -> String {
    if k == usize::MAX {
        "all four observables".into()
    } else {
        short.to_string()
    }
}

/// Tolerances of the recommendation table.
const TOLS: [f64; 2] = [0.01, 0.05];

/// Smallest 2σ of observable `k` (or, for `usize::MAX`, the largest over observables of each
/// variant's, minimised over variants) among the non-reference variants.
fn resolution(cells: &[Cell], k: usize) -> f64 {
    let two_sigma = |c: &Cell, j: usize| match &c.dev[j] {
        Ok(d) => 2.0 * d.dev.std_error,
        Err(_) => f64::INFINITY,
    };
    cells
        .iter()
        .filter(|c| c.variant.key != REFERENCE)
        .map(|c| {
            if k == usize::MAX {
                (0..OBSERVABLES.len())
                    .map(|j| two_sigma(c, j))
                    .fold(0.0, f64::max)
            } else {
                two_sigma(c, k)
            }
        })
        .fold(f64::INFINITY, f64::min)
}

/// The non-reference variant with the smallest 95 % bound |dev| + 2σ on observable `k` (or,
/// for `usize::MAX`, on the worst of the four), and that bound.
fn closest(cells: &[Cell], k: usize) -> Option<(&'static str, f64)> {
    let bound = |c: &Cell, j: usize| match &c.dev[j] {
        Ok(d) => d.dev.value.abs() + 2.0 * d.dev.std_error,
        Err(_) => f64::INFINITY,
    };
    cells
        .iter()
        .filter(|c| c.variant.key != REFERENCE)
        .map(|c| {
            let b = if k == usize::MAX {
                (0..OBSERVABLES.len())
                    .map(|j| bound(c, j))
                    .fold(0.0, f64::max)
            } else {
                bound(c, k)
            };
            (c.variant.key, b)
        })
        .filter(|(_, b)| b.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// One sentence on a variant's deviations, computed from them.
fn verdict(c: &Cell) -> String {
    let mut sig = Vec::new();
    let mut max_bound = 0.0f64;
    let mut missing = Vec::new();
    let mut partial = Vec::new();
    for (k, (key, _, _)) in OBSERVABLES.iter().enumerate() {
        match &c.dev[k] {
            Ok(d) => {
                max_bound = max_bound.max(d.dev.value.abs() + 2.0 * d.dev.std_error);
                if c.significant(k) {
                    sig.push(format!("{key} {}", pct(&d.dev)));
                }
                if !d.skipped.is_empty() {
                    partial.push(format!(
                        "{key} on {} of {} seeds",
                        d.used,
                        d.used + d.skipped.len()
                    ));
                }
            }
            Err(_) => missing.push(*key),
        }
    }
    let mut out = if sig.is_empty() {
        format!(
            "no observable deviates significantly from `{REFERENCE}`; every deviation is below {:.1} % at 95 %",
            100.0 * max_bound
        )
    } else {
        format!(
            "significant deviations from `{REFERENCE}`: {} (every deviation below {:.1} % at 95 %)",
            sig.join(", "),
            100.0 * max_bound
        )
    };
    if !partial.is_empty() {
        let _ = write!(out, "; {}", partial.join(", "));
    }
    if !missing.is_empty() {
        let _ = write!(out, "; not estimated: {}", missing.join(", "));
    }
    let _ = write!(out, "; {:.2} CPU s per run.", c.cpu.0);
    out
}

/// The Pareto plot of observable `k`: |deviation| against CPU s per run, log–log.
fn pareto(
    path: &Path,
    what: &str,
    k: usize,
    tables: &[(SceneDef, Vec<Cell>)],
) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("plot {}: {e}", path.display());
    let floor = 1e-4;
    let pts: Vec<Vec<(f64, f64, f64, &str)>> = tables
        .iter()
        .map(|(_, cells)| {
            cells
                .iter()
                .filter(|c| c.variant.key != REFERENCE && c.cpu.0 > 0.0)
                .filter_map(|c| match &c.dev[k] {
                    Ok(d) => Some((c.cpu.0, d.dev.value.abs(), d.dev.std_error, c.variant.key)),
                    Err(_) => None,
                })
                .collect()
        })
        .collect();
    let all: Vec<_> = pts.iter().flatten().collect();
    if all.is_empty() {
        // Nothing to draw (e.g. an observable no run estimated): an empty plot says so.
        let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        root.draw_text(
            &format!("{what}: no variant has a deviation to plot"),
            &("sans-serif", 18).into_text_style(&root),
            (40, 280),
        )
        .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
        return Ok(());
    }
    let x0 = all.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let x1 = all.iter().map(|p| p.0).fold(0.0, f64::max);
    let y1 = all
        .iter()
        .map(|p| p.1 + 2.0 * p.2)
        .fold(floor * 10.0, f64::max);
    let root = SVGBackend::new(path, (1000, 650)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{what}: |deviation from {REFERENCE}| against cost"),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(
            (x0 / 1.5..x1 * 1.5).log_scale(),
            (floor..y1 * 2.0).log_scale(),
        )
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("CPU s per run")
        .y_desc("|relative deviation|")
        .x_label_formatter(&|v| format!("{v:.2e}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .map_err(|e| err(&e))?;
    for (si, ((d, _), p)) in tables.iter().zip(&pts).enumerate() {
        let c = COLORS[si % COLORS.len()];
        for &(x, y, e, label) in p {
            let lo = (y - 2.0 * e).max(floor);
            let hi = (y + 2.0 * e).max(floor);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x, lo), (x, hi)],
                    c.stroke_width(1),
                )))
                .map_err(|e| err(&e))?;
            chart
                .draw_series(std::iter::once(Circle::new(
                    (x, y.max(floor)),
                    4,
                    c.filled(),
                )))
                .map_err(|e| err(&e))?;
            chart
                .draw_series(std::iter::once(Text::new(
                    label.to_string(),
                    (x * 1.04, y.max(floor)),
                    ("sans-serif", 11).into_font().color(&c),
                )))
                .map_err(|e| err(&e))?;
        }
        let front = pareto_front(p.iter().map(|q| (q.0, q.1)).collect());
        chart
            .draw_series(LineSeries::new(
                front.into_iter().map(|(x, y)| (x, y.max(floor))),
                c.stroke_width(2),
            ))
            .map_err(|e| err(&e))?
            .label(d.name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// The non-dominated points of `(cost, deviation)` (no other point is both cheaper and
/// closer), by increasing cost.
fn pareto_front(mut p: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut front: Vec<(f64, f64)> = Vec::new();
    for q in p {
        if front.last().is_none_or(|l| q.1 < l.1) {
            front.push(q);
        }
    }
    front
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_front_keeps_only_points_nothing_beats() {
        let f = pareto_front(vec![
            (3.0, 0.1),
            (1.0, 0.5),
            (2.0, 0.6),
            (4.0, 0.01),
            (5.0, 0.02),
        ]);
        assert_eq!(f, vec![(1.0, 0.5), (3.0, 0.1), (4.0, 0.01)]);
    }

    #[test]
    fn the_confidence_interval_matches_a_hand_value() {
        // Mean 2, sd 1 over 3 values: half-width t(2, 0.975) / √3 = 4.3027 / 1.7321.
        let (m, h) = mean_ci(&[1.0, 2.0, 3.0]);
        assert_eq!(m, 2.0);
        assert!((h - 4.302_652_7 / 3f64.sqrt()).abs() < 1e-6, "{h}");
        assert!(mean_ci(&[1.0]).1.is_infinite());
    }

    fn rec(t: f64) -> RunRecord {
        // A scene that fails at build time gives a record at once; only the observable
        // read by the tests is filled in.
        let mut bad = Scene::small(2.0, 5.0, 1);
        bad.dt_divisor = -1.0;
        let mut r = execute(&RunSpec::new(bad), "test");
        assert!(r.error.is_some());
        r.error = None;
        r.summary.stationary_velocity = Some(Estimate::new(t, 0.0));
        r
    }

    #[test]
    fn deviations_are_paired_by_seed_and_significant_only_beyond_two_sigma() {
        // Seed-to-seed values vary by ±10 %, but the variant is 0.01 (1 % of the reference
        // mean) above its own seed's reference every time: pairing shows it, at zero scatter.
        let refs: Vec<RunRecord> = [1.0, 1.1, 0.9].map(rec).into();
        let vars: Vec<RunRecord> = [1.01, 1.11, 0.91].map(rec).into();
        let r: Vec<&RunRecord> = refs.iter().collect();
        let v: Vec<&RunRecord> = vars.iter().collect();
        let d = deviation(&v, &r, observables::v_stat).unwrap().dev;
        assert!((d.value - 0.01).abs() < 1e-12, "{d:?}");
        assert!(d.std_error < 1e-12, "{d:?}");
        // A variant whose deviations change sign between seeds is not significant.
        let noisy: Vec<RunRecord> = [1.05, 1.045, 0.85].map(rec).into();
        let n: Vec<&RunRecord> = noisy.iter().collect();
        let d = deviation(&n, &r, observables::v_stat).unwrap();
        let cell = Cell {
            variant: variants()[1],
            cpu: (1.0, 0.1),
            dev: vec![Ok(d.clone())],
            failed: vec![],
            inside: 0,
        };
        assert!(!cell.significant(0), "{d:?}");
        assert!(!cell.within(0, 0.01));
    }

    #[test]
    fn a_failed_seed_is_named_not_dropped() {
        let refs: Vec<RunRecord> = [1.0, 1.1].map(rec).into();
        let mut vars: Vec<RunRecord> = [1.0, 1.1].map(rec).into();
        vars[1].error = Some("engine: boom".into());
        let r: Vec<&RunRecord> = refs.iter().collect();
        let v: Vec<&RunRecord> = vars.iter().collect();
        let e = deviation(&v, &r, observables::v_stat).unwrap_err();
        assert!(e.contains("seed 1") && e.contains("boom"), "{e}");
        // With enough seeds left the deviation rests on the others, and says which are out
        // and why, on either side of the pair.
        let mut refs: Vec<RunRecord> = [1.0, 1.1, 0.9, 1.0].map(rec).into();
        let mut vars: Vec<RunRecord> = [1.01, 1.11, 0.91, 1.01].map(rec).into();
        vars[1].error = Some("engine: boom".into());
        refs[3].summary.stationary_velocity = None;
        let r: Vec<&RunRecord> = refs.iter().collect();
        let v: Vec<&RunRecord> = vars.iter().collect();
        let d = deviation(&v, &r, observables::v_stat).unwrap();
        assert_eq!(d.used, 2);
        assert_eq!(d.skipped.len(), 2, "{:?}", d.skipped);
        assert!(d.skipped[0].starts_with("seed 1") && d.skipped[0].contains("boom"));
        assert!(
            d.skipped[1].starts_with("seed 3: reference"),
            "{:?}",
            d.skipped
        );
        // Seeds 0 and 2 are left: 0.01 over their reference mean 0.95.
        assert!((d.dev.value - 0.01 / 0.95).abs() < 1e-12, "{d:?}");
    }

    #[test]
    fn every_size_has_the_reference_default_and_quick_variants() {
        let keys: Vec<_> = variants().iter().map(|v| v.key).collect();
        for k in [REFERENCE, DEFAULT, QUICK] {
            assert!(keys.contains(&k), "{k}");
        }
        let mut sorted = keys.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), keys.len(), "duplicate variant keys");
        // The variants change what they say they change.
        let base = scenes(Size::Standard)[0].base;
        let s = |key: &str| {
            variants()
                .into_iter()
                .find(|v| v.key == key)
                .unwrap()
                .spec(&base, 1)
                .scene
        };
        assert_eq!(s("dt/25").dt_divisor, 25.0);
        assert_eq!(s("gear4").integrator, Scheme::Gear4);
        assert_eq!(s("multirate").stepping, Stepping::Multirate);
        assert_eq!(s("event").engine, EngineKind::Event);
        assert_eq!(s("k/16").contact.k_npg, s(REFERENCE).contact.k_npg / 16.0);
        let v = variants()[0];
        assert_ne!(v.spec(&base, 1).scene.bed, v.spec(&base, 2).scene.bed);
        // Softer contacts take fewer steps: scheduled after the reference.
        let w = |key: &str| {
            variants()
                .into_iter()
                .find(|v| v.key == key)
                .unwrap()
                .weight(&base)
        };
        assert!(w("k/16") < w(DEFAULT) && w(DEFAULT) < w(REFERENCE));
    }
}
