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
       cargo xtask multirate --ensemble R [--particles N] [--height H/D] [--jobs J] [--out FILE]
Runs each scene to its stop rule (every particle exited or trapped) with plain and with
multi-rate stepping, one after the other in this process, on one thread, and writes the
report (default docs/multirate.md; a partial run, with --particles, --max-time or --only,
writes under target/xtask/partial/).
With --ensemble: R replicas of the default scene perturbed by 1e-12 d
(tamis_validate::ensemble), with plain and with multi-rate stepping, J runs at a time
(cached under target/xtask/multirate-ensemble/); exit-time distributions, <t>, D_perp and
D_par compared against the plain replicas' own scatter (docs/multirate-ensemble.md; with
--particles or --height, under target/xtask/partial/).";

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
    let mut ensemble: Option<usize> = None;
    let mut height: Option<f64> = None;
    let mut jobs = 2usize;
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
            "--ensemble" => {
                ensemble = Some(val()?.parse().map_err(|e| format!("--ensemble: {e}"))?)
            }
            "--height" => height = Some(val()?.parse().map_err(|e| format!("--height: {e}"))?),
            "--jobs" => jobs = val()?.parse().map_err(|e| format!("--jobs: {e}"))?,
            "--help" | "-h" => {
                println!("{HELP}");
                return Ok(());
            }
            v => return Err(format!("unknown option {v}\n{HELP}")),
        }
    }
    if let Some(r) = ensemble {
        return run_ensemble(r, particles, height, jobs, out);
    }
    if height.is_some() {
        return Err(format!("--height goes with --ensemble\n{HELP}"));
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

/// `--ensemble`: design note E5 on the default scene (`tamis_validate::ensemble`).
fn run_ensemble(
    r: usize,
    particles: Option<i64>,
    height: Option<f64>,
    jobs: usize,
    out: Option<PathBuf>,
) -> Result<(), String> {
    use tamis_validate::ensemble;
    if r < ensemble::MIN_REPLICAS {
        return Err(format!(
            "--ensemble {r}: at least {} replicas per stepping",
            ensemble::MIN_REPLICAS
        ));
    }
    let mut scene = Scene::thesis_default();
    if let Some(n) = particles {
        for b in &mut scene.blobs {
            b.count = n;
        }
    }
    if let Some(h) = height
        && let tamis::scene::BedSpec::Powell { height_over_d, .. } = &mut scene.bed
    {
        *height_over_d = h;
    }
    let partial = particles.is_some() || height.is_some();
    let started = Instant::now();
    let mut specs = Vec::new();
    for stepping in [Stepping::Plain, Stepping::Multirate] {
        let mut s = scene.clone();
        s.stepping = stepping;
        for (k, spec) in ensemble::replicas(&s, r)?.into_iter().enumerate() {
            specs.push((format!("{} replica {k}", stepping.name()), 1.0, spec));
        }
    }
    let cache = crate::out::workspace_root().join("target/xtask/multirate-ensemble");
    let commit = sysinfo::git_commit();
    let load_before = sysinfo::load_avg();
    let timed = crate::accuracy_scene::run_all(
        "multirate --ensemble",
        &specs,
        &cache,
        jobs,
        false,
        &commit,
    )?;
    let (plain, mr): (Vec<_>, Vec<_>) = timed.iter().enumerate().partition(|(i, _)| *i < r);
    let cpu = |v: &[(usize, &crate::accuracy_scene::Timed)]| -> f64 {
        v.iter().map(|(_, t)| t.cpu_s).sum::<f64>() / v.len().max(1) as f64
    };
    let (cpu_plain, cpu_mr) = (cpu(&plain), cpu(&mr));
    let plain: Vec<_> = plain.into_iter().map(|(_, t)| t.record.clone()).collect();
    let mr: Vec<_> = mr.into_iter().map(|(_, t)| t.record.clone()).collect();
    for rec in plain.iter().chain(&mr) {
        if let Some(e) = &rec.error {
            return Err(format!("a replica failed: {e}"));
        }
    }
    let c = ensemble::compare(&plain, &mr);
    let mut rep = String::new();
    writeln!(
        rep,
        "# Multi-rate against plain stepping: replica ensembles (design note E5)\n\n\
         Generated by `cargo xtask multirate --ensemble {r}{}{}` (`xtask/src/multirate.rs`, over \
         `tamis_validate::ensemble`); do not edit by hand.\n\n\
         - date: {}\n- machine: {}\n- load average before: {}; after: {}\n- commit: {commit}\n\
         - wall time of this invocation: {:.0} s (cached runs cost none); {jobs} runs at a time\n",
        particles.map_or(String::new(), |n| format!(" --particles {n}")),
        height.map_or(String::new(), |h| format!(" --height {h}")),
        sysinfo::date_utc(),
        sysinfo::machine(),
        load_before,
        sysinfo::load_avg(),
        started.elapsed().as_secs_f64(),
    )
    .ok();
    writeln!(
        rep,
        "Scene: the default scene (`Scene::thesis_default`){}; {} particles, H/D {}. Replica k \
         lifts the blob by k × {:e} d above its gap: the same bed, the same blob, trajectories \
         that decorrelate after a few collisions. {r} replicas with plain stepping (the \
         reference) and {r} with multi-rate stepping. CPU time per run: plain {cpu_plain:.1} s, \
         multi-rate {cpu_mr:.1} s ({:.2}× plain).\n",
        if partial { ", reduced" } else { "" },
        scene.blobs.iter().map(|b| b.count).sum::<i64>(),
        match scene.bed {
            tamis::scene::BedSpec::Powell { height_over_d, .. } => height_over_d.to_string(),
            _ => "–".to_string(),
        },
        ensemble::PERTURBATION,
        cpu_mr / cpu_plain
    )
    .ok();
    writeln!(
        rep,
        "Each test rejects \"the same\" at p < {:.4} (family-wise {:.0} % over the four); a \
         value missing on a replica is counted, and fewer than {} values on a side leave no \
         verdict.\n\n| observable | plain (mean ± sd over replicas) | multi-rate | difference | p | verdict |\n|---|---|---|---|---|---|",
        ensemble::per_test_alpha(),
        100.0 * ensemble::ALPHA,
        ensemble::MIN_REPLICAS
    )
    .ok();
    let ms = |v: &[f64]| -> String {
        if v.len() < 2 {
            return format!("{v:?}");
        }
        let n = v.len() as f64;
        let m = v.iter().sum::<f64>() / n;
        let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        format!("{m:.4e} ± {sd:.1e} ({})", v.len())
    };
    for t in &c.scalars {
        let verdict = match t.differs() {
            Some(true) => "**differs**".to_string(),
            Some(false) => "inside the scatter".to_string(),
            None => format!("no verdict ({} values missing)", t.missing.len()),
        };
        writeln!(
            rep,
            "| {} | {} | {} | {} | {} | {verdict} |",
            t.name,
            ms(&t.a),
            ms(&t.b),
            t.difference.map_or("–".into(), |d| format!(
                "{:+.2} % ± {:.2}",
                100.0 * d.value,
                100.0 * d.std_error
            )),
            t.p.map_or("–".into(), |p| format!("{p:.3}")),
        )
        .ok();
    }
    writeln!(
        rep,
        "| exit times (KS) | {:.4} between two plain replicas | {:.4} between a plain and a multi-rate replica | {:+.4} | {:.3} | {} |\n",
        c.ks.within_a,
        c.ks.across,
        c.ks.across - c.ks.within_a,
        c.ks.p,
        if c.ks.differs() {
            "**differs**"
        } else {
            "inside the scatter"
        }
    )
    .ok();
    for t in &c.scalars {
        for m in &t.missing {
            writeln!(rep, "- {}: {m}", t.name).ok();
        }
    }
    writeln!(
        rep,
        "\nOverall: {}.",
        match c.differs() {
            Some(true) =>
                "multi-rate stepping differs from plain stepping beyond the chaotic scatter",
            Some(false) =>
                "multi-rate stepping is inside plain stepping's chaotic scatter on every test",
            None => "no test shows a difference, but some observable could not be tested",
        }
    )
    .ok();
    let path = out.unwrap_or_else(|| {
        crate::out::report_path(
            &crate::out::workspace_root(),
            "docs/multirate-ensemble.md",
            partial,
        )
    });
    if partial {
        crate::out::announce_partial("multirate --ensemble", &path);
    }
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).map_err(|e| e.to_string())?;
    }
    std::fs::write(&path, rep).map_err(|e| format!("{}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}
