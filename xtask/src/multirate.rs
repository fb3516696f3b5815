//! `cargo xtask multirate`: time to solution of plain and multi-rate stepping, in the same run,
//! on the default scene and on the peers' `scene_blob_1000.data`; the active fraction over time,
//! wake-ups per flight and the cost of the multi-rate pass; `docs/multirate.md`.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use tamis::scene::Scene;
use tamis_contact::{NormalLaw, TangentialLaw};
use tamis_integrate::Integrator;
use tamis_soft::{Engine, EngineVisitor, MultirateStats, RunStats, SoftError, Stepping};

use crate::sysinfo;

const HELP: &str = "usage: cargo xtask multirate [--scene default|blob1000] [--particles N] [--max-time S] [--only plain|multirate] [--out FILE]
Runs each scene to its stop rule (every particle exited or trapped) with plain and with
multi-rate stepping, one after the other in this process, on one thread, and writes the
report (default docs/multirate.md; a partial run, with --particles, --max-time or --only,
writes under target/xtask/partial/).";

/// One run's measurements.
struct Measured {
    stepping: Stepping,
    wall: f64,
    steps: u64,
    sim_time: f64,
    stats: RunStats,
    mr: MultirateStats,
    exited: usize,
    trapped: usize,
    released: usize,
    /// (time, stepped particles, particles inside) at every chunk.
    series: Vec<(f64, usize, usize)>,
    mean_transit: f64,
}

struct Drive {
    stepping: Stepping,
    max_time: f64,
}

impl EngineVisitor for Drive {
    type Output = Measured;

    fn visit<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool>(
        self,
        mut e: Engine<N, T, I, PP>,
    ) -> Result<Measured, SoftError> {
        let released = e.len();
        let chunk = ((2e-3 / e.config().dt).round() as u64).max(1);
        let t0 = Instant::now();
        let mut series = Vec::new();
        let stop = loop {
            let r = e.run_steps(chunk)?;
            series.push((e.time(), e.stepped_len(), e.len()));
            if r != tamis_soft::StopReason::StepBudget {
                break r;
            }
            if e.time() >= self.max_time {
                break r;
            }
        };
        let steps = e.steps();
        let sim_time = e.time();
        let stats = *e.stats();
        let mr = e.multirate_stats();
        let out = e.finish(stop)?;
        let wall = t0.elapsed().as_secs_f64();
        let obs = &out.observations;
        let mean_transit = if obs.exits.is_empty() {
            f64::NAN
        } else {
            obs.exits.iter().map(|x| x.time).sum::<f64>() / obs.exits.len() as f64
        };
        Ok(Measured {
            stepping: self.stepping,
            wall,
            steps,
            sim_time,
            stats,
            mr,
            exited: obs.exits.len(),
            trapped: obs.trapped.len(),
            released,
            series,
            mean_transit,
        })
    }
}

fn run_one(scene: &Scene, stepping: Stepping, max_time: f64) -> Result<Measured, String> {
    let mut s = scene.clone();
    s.stepping = stepping;
    s.threads = 1;
    let built = s.build().map_err(|e| e.to_string())?;
    tamis_soft::with_engine(
        built.system.clone(),
        &built.choice,
        built.config,
        Drive { stepping, max_time },
    )
    .map_err(|e| e.to_string())
}

/// Runs the command.
pub fn run(args: &[String]) -> Result<(), String> {
    let mut scenes: Vec<String> = Vec::new();
    let mut particles: Option<i64> = None;
    let mut max_time = f64::INFINITY;
    let mut only: Option<Stepping> = None;
    let mut out: Option<PathBuf> = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut val = || {
            it.next()
                .cloned()
                .ok_or(format!("{a} needs a value\n{HELP}"))
        };
        match a.as_str() {
            "--scene" => scenes.push(val()?),
            "--particles" => {
                particles = Some(val()?.parse().map_err(|e| format!("--particles: {e}"))?)
            }
            "--max-time" => max_time = val()?.parse().map_err(|e| format!("--max-time: {e}"))?,
            "--only" => {
                only = Some(match val()?.as_str() {
                    "plain" => Stepping::Plain,
                    "multirate" => Stepping::Multirate,
                    v => return Err(format!("--only {v}: plain or multirate")),
                })
            }
            "--out" => out = Some(PathBuf::from(val()?)),
            "--help" | "-h" => {
                println!("{HELP}");
                return Ok(());
            }
            v => return Err(format!("unknown option {v}\n{HELP}")),
        }
    }
    if scenes.is_empty() {
        scenes = vec!["default".into(), "blob1000".into()];
    }
    let partial = particles.is_some() || max_time.is_finite() || only.is_some();
    let mut report = String::new();
    writeln!(
        report,
        "# Multi-rate stepping: time to solution against plain stepping\n"
    )
    .ok();
    writeln!(
        report,
        "Generated by `cargo xtask multirate` on {} ({}, load {}), commit {}. One thread; each \
         scene run to its stop rule with plain stepping, then with multi-rate stepping, in the \
         same process.\n",
        sysinfo::date_utc(),
        sysinfo::machine(),
        sysinfo::load_avg(),
        sysinfo::git_commit()
    )
    .ok();
    for name in &scenes {
        let mut scene = match name.as_str() {
            "default" => Scene::thesis_default(),
            "blob1000" => {
                let p = crate::peers::peers_dir()?.join("scenes/scene_blob_1000.data");
                tamis::percolation::peer_scene(p.to_str().ok_or("non-UTF-8 path")?)
            }
            v => return Err(format!("--scene {v}: default or blob1000")),
        };
        if let Some(n) = particles {
            for b in &mut scene.blobs {
                b.count = n;
            }
        }
        let mut runs = Vec::new();
        for stepping in [Stepping::Plain, Stepping::Multirate] {
            if only.is_some_and(|o| o != stepping) {
                continue;
            }
            eprintln!("multirate: scene {name}, {} stepping…", stepping.name());
            let m = run_one(&scene, stepping, max_time)?;
            eprintln!(
                "  {:.1} s wall, {} steps, {} particle-steps, {}",
                m.wall,
                m.steps,
                m.stats.particle_steps,
                mr_line(&m.mr)
            );
            runs.push(m);
        }
        write_scene(&mut report, name, &runs);
    }
    let path = out.unwrap_or_else(|| {
        crate::out::report_path(&crate::out::workspace_root(), "docs/multirate.md", partial)
    });
    if partial {
        crate::out::announce_partial("multirate", &path);
    }
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).map_err(|e| e.to_string())?;
    }
    std::fs::write(&path, report).map_err(|e| format!("{}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}

fn mr_line(s: &MultirateStats) -> String {
    format!(
        "flights {}, wake-ups {}, certificates {}, refused {}, free exits {}",
        s.flights, s.wakeups, s.certificates, s.refused, s.free_exits
    )
}

fn write_scene(r: &mut String, name: &str, runs: &[Measured]) {
    let Some(first) = runs.first() else {
        return;
    };
    writeln!(
        r,
        "## Scene `{name}` ({} particles)\n\n| stepping | wall, s | steps | particle-steps executed | exited | trapped | ⟨t⟩, s | speed-up |\n|---|---|---|---|---|---|---|---|",
        first.released
    )
    .ok();
    let plain = runs.iter().find(|m| m.stepping == Stepping::Plain);
    for m in runs {
        let speed = plain.map_or("–".into(), |p| format!("{:.2}×", p.wall / m.wall));
        writeln!(
            r,
            "| {} | {:.1} | {} | {} | {} | {} | {:.4} | {speed} |",
            m.stepping.name(),
            m.wall,
            m.steps,
            m.stats.particle_steps,
            m.exited,
            m.trapped,
            m.mean_transit
        )
        .ok();
    }
    if let Some(m) = runs.iter().find(|m| m.stepping == Stepping::Multirate) {
        let s = &m.mr;
        let per_flight = s.wakeups as f64 / s.flights.max(1) as f64;
        let cost = m.stats.t_multirate / (s.certificates + s.wakeups).max(1) as f64;
        writeln!(
            r,
            "\nMulti-rate counters: {}; {:.2} wake-ups per flight; the multi-rate pass took \
             {:.1} s of {:.1} s ({:.2} µs per certificate or wake-up); {:.1} % of the plain \
             particle-steps executed.\n",
            mr_line(s),
            per_flight,
            m.stats.t_multirate,
            m.wall,
            1e6 * cost,
            100.0 * m.stats.particle_steps as f64
                / plain.map_or(f64::NAN, |p| p.stats.particle_steps as f64)
        )
        .ok();
        writeln!(r, "Active (stepped) fraction of the particles inside, over time:\n\n| t, s | stepped | inside | fraction |\n|---|---|---|---|").ok();
        let n = m.series.len();
        let every = (n / 20).max(1);
        for (k, &(t, a, inside)) in m.series.iter().enumerate() {
            if k % every == 0 || k + 1 == n {
                writeln!(
                    r,
                    "| {t:.3} | {a} | {inside} | {:.3} |",
                    a as f64 / inside.max(1) as f64
                )
                .ok();
            }
        }
        writeln!(r).ok();
    }
    let _ = first.sim_time;
}
