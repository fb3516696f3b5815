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

const HELP: &str = "usage: cargo xtask multirate [--scene NAME]... [--particles N] [--max-time S] [--only plain|multirate] [--peer-steps S] [--peer-reps R] [--no-peer] [--no-memory] [--out FILE]
       cargo xtask multirate --ensemble R [--particles N] [--height H/D] [--jobs J] [--out FILE]
Runs each scene to its stop rule (every particle exited or trapped) with plain and with
multi-rate stepping, one after the other in this process, on one thread, and writes the
report (default docs/multirate.md; a partial run, with --scene, --particles, --max-time or
--only, writes under target/xtask/partial/). Scenes: default (the thesis's default scene),
or CFGN for the peers' data file scenes/scene_CFG_N.data (blob1000, perc1000, dispersed1000,
...); the full report runs default, blob1000 and dispersed1000.
On a peer data file, LIGGGHTS runs the same file for --peer-steps steps (default 50000),
--peer-reps times (default 3, the median is kept), in the same invocation: its wall time per
step times the steps plain stepping needed to the last arrival is its time to solution.
Unless --no-memory, peak RSS of tamis (plain, multi-rate) and LIGGGHTS on the perc scenes at
N = 5000 and 20000 (--peer-steps / 10 steps each) gives the incremental memory per small
sphere.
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
    let mut peer_steps = Some(50_000u64);
    let mut peer_reps = 3usize;
    let mut memory = true;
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
            "--peer-steps" => {
                peer_steps = Some(val()?.parse().map_err(|e| format!("--peer-steps: {e}"))?)
            }
            "--peer-reps" => {
                peer_reps = val()?.parse().map_err(|e| format!("--peer-reps: {e}"))?;
                if peer_reps == 0 {
                    return Err("--peer-reps: at least 1".into());
                }
            }
            "--no-peer" => peer_steps = None,
            "--no-memory" => memory = false,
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
    let partial = !scenes.is_empty()
        || particles.is_some()
        || max_time.is_finite()
        || only.is_some()
        || peer_steps.is_none()
        || !memory;
    if scenes.is_empty() {
        scenes = vec!["default".into(), "blob1000".into(), "dispersed1000".into()];
    }
    let mut report = String::new();
    writeln!(
        report,
        "# Multi-rate stepping: time to solution against plain stepping\n"
    )
    .ok();
    writeln!(
        report,
        "Generated by `cargo xtask multirate{}` on {} ({}, load {}), commit {}. One thread; each \
         scene run to its stop rule with plain stepping, then with multi-rate stepping, in the \
         same process; LIGGGHTS, where it runs, in its own process right after.\n",
        args.iter().map(|a| format!(" {a}")).collect::<String>(),
        sysinfo::date_utc(),
        sysinfo::machine(),
        sysinfo::load_avg(),
        sysinfo::git_commit()
    )
    .ok();
    let mut summary = Vec::new();
    for name in &scenes {
        let (mut scene, data) = scene_named(name)?;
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
        let peer = match (&data, peer_steps) {
            (Some(d), Some(steps)) if particles.is_none() => {
                eprintln!("multirate: LIGGGHTS on {name}, {steps} steps × {peer_reps}…");
                Some(liggghts_cost(
                    d,
                    runs.first().map_or(0, |m| m.released),
                    steps,
                    peer_reps,
                ))
            }
            _ => None,
        };
        write_scene(&mut report, name, &runs, peer.as_ref());
        summary.push(summary_row(name, &runs, peer.as_ref()));
    }
    if memory && !partial {
        eprintln!("multirate: memory per small sphere…");
        write_memory(&mut report, peer_steps.unwrap_or(50_000) / 10);
    }
    let head = format!(
        "| scene | plain, s | multi-rate, s | multi-rate vs plain | LIGGGHTS (est.), s | multi-rate vs LIGGGHTS |\n|---|---|---|---|---|---|\n{}\n",
        summary.concat()
    );
    if let Some(at) = report.find("## ") {
        report.insert_str(at, &head);
    }
    crate::out::write_report(out, "docs/multirate.md", partial, "multirate", &report)?;
    Ok(())
}

/// The scene called `name`: `default`, or `CFGN` for the peers' `scenes/scene_CFG_N.data`
/// (with the data file's path).
fn scene_named(name: &str) -> Result<(Scene, Option<PathBuf>), String> {
    if name == "default" {
        return Ok((Scene::thesis_default(), None));
    }
    let split = name.find(|c: char| c.is_ascii_digit()).ok_or(format!(
        "--scene {name}: default or CFGN (blob1000, dispersed1000, …)"
    ))?;
    let (cfg, n) = name.split_at(split);
    let p = crate::peers::peers_dir()?.join(format!("scenes/scene_{cfg}_{n}.data"));
    if !p.is_file() {
        return Err(format!("--scene {name}: no data file {}", p.display()));
    }
    let scene = tamis::percolation::peer_scene(p.to_str().ok_or("non-UTF-8 path")?);
    Ok((scene, Some(p)))
}

/// LIGGGHTS on the same data file: wall time per step (median of `reps` runs of `steps`
/// steps), or why it was not measured.
struct PeerCost {
    per_step: Result<f64, String>,
    steps: u64,
    reps: usize,
    who: String,
}

fn liggghts_cost(data: &std::path::Path, n: usize, steps: u64, reps: usize) -> PeerCost {
    let mut times = Vec::new();
    let mut who = String::new();
    let mut err = None;
    for _ in 0..reps {
        match crate::peers::run_once(data, n, steps, None) {
            Ok(r) => {
                times.push(r.per_step_s);
                who = r.who;
            }
            Err(e) => {
                err = Some(e);
                break;
            }
        }
    }
    PeerCost {
        per_step: match err {
            Some(e) => Err(e),
            None => crate::peers::median(times).ok_or("no run".into()),
        },
        steps,
        reps,
        who,
    }
}

/// LIGGGHTS's estimated time to solution: its time per step times the steps plain stepping
/// needed to the last arrival (the same dt, the same contact laws, the same data file).
fn peer_total(peer: Option<&PeerCost>, runs: &[Measured]) -> Option<f64> {
    let plain = runs.iter().find(|m| m.stepping == Stepping::Plain)?;
    let per = *peer?.per_step.as_ref().ok()?;
    Some(per * plain.steps as f64)
}

fn summary_row(name: &str, runs: &[Measured], peer: Option<&PeerCost>) -> String {
    let wall = |s: Stepping| runs.iter().find(|m| m.stepping == s).map(|m| m.wall);
    let (p, m) = (wall(Stepping::Plain), wall(Stepping::Multirate));
    let f = |x: Option<f64>, unit: &str| x.map_or("–".into(), |v| format!("{v:.1}{unit}"));
    let ratio = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) => format!("{:.2}×", a / b),
        _ => "–".into(),
    };
    let lig = peer_total(peer, runs);
    format!(
        "| `{name}` | {} | {} | {} | {} | {} |\n",
        f(p, ""),
        f(m, ""),
        ratio(p, m),
        f(lig, ""),
        ratio(lig, m)
    )
}

/// Peak RSS of tamis (plain and multi-rate) and LIGGGHTS on the perc scenes at N = 5000 and
/// 20000, and the incremental memory per small sphere (the fixed cost of binary, bed and
/// tables cancels in the difference).
fn write_memory(r: &mut String, steps: u64) {
    let dir = match crate::peers::peers_dir() {
        Ok(d) => d,
        Err(e) => {
            writeln!(r, "## Memory per small sphere\n\nNot measured: {e}\n").ok();
            return;
        }
    };
    let who: [(&str, Option<&str>); 3] = [
        ("tamis plain", Some("plain")),
        ("tamis multi-rate", Some("multirate")),
        ("LIGGGHTS", None),
    ];
    let ns = [5000usize, 20000];
    writeln!(
        r,
        "## Memory per small sphere\n\nPeak RSS (`/usr/bin/time -v`, MB = 10^6 bytes) of one \
         process running `scene_perc_N.data` for {steps} steps on one thread, and the \
         incremental memory per small sphere (RSS(20000) − RSS(5000)) / 15000, kB = 10^3 \
         bytes.\n\n| code | RSS N = 5000 | RSS N = 20000 | kB per sphere |\n|---|---|---|---|"
    )
    .ok();
    for (label, stepping) in who {
        let rss: Vec<Result<u64, String>> = ns
            .iter()
            .map(|&n| {
                let data = dir.join(format!("scenes/scene_perc_{n}.data"));
                crate::peers::run_once(&data, n, steps, stepping).and_then(|o| {
                    o.rss_kb
                        .ok_or("no peak RSS (is /usr/bin/time installed?)".to_string())
                })
            })
            .collect();
        let cell = |x: &Result<u64, String>| match x {
            Ok(kb) => format!("{:.1} MB", *kb as f64 * 1.024e-3),
            Err(e) => format!("– ({e})"),
        };
        let inc = match (&rss[0], &rss[1]) {
            (Ok(a), Ok(b)) => format!(
                "{:.3}",
                (*b as f64 - *a as f64) * 1.024 / (ns[1] - ns[0]) as f64
            ),
            _ => "–".into(),
        };
        writeln!(
            r,
            "| {label} | {} | {} | {inc} |",
            cell(&rss[0]),
            cell(&rss[1])
        )
        .ok();
    }
    writeln!(r).ok();
}

/// Where each run's time went (the engine's phase times: measured in total, split on sampled
/// steps), and the speed-up multi-rate stepping would reach if only its stepped particles'
/// own work (predict, forces, correct) cost anything.
fn write_phases(r: &mut String, runs: &[Measured]) {
    writeln!(
        r,
        "\nWhere the time goes (s; the engine's phase times, their split sampled on one step in \
         {}):\n\n| stepping | predict | lists | forces | correct | observers | of which \
         multi-rate pass | µs per step | ns per executed particle-step | touching contacts per \
         executed particle-step |\n|---|---|---|---|---|---|---|---|---|---|",
        tamis_soft::engine::PHASE_EVERY
    )
    .ok();
    for m in runs {
        let t = &m.stats;
        let ps = t.particle_steps.max(1) as f64;
        writeln!(
            r,
            "| {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.3} | {:.1} | {:.3} |",
            m.stepping.name(),
            t.t_predict,
            t.t_lists,
            t.t_forces,
            t.t_correct,
            t.t_observe,
            t.t_multirate,
            1e6 * t.wall() / t.steps.max(1) as f64,
            1e9 * t.wall() / ps,
            (t.pg_contacts + t.pp_contacts) as f64 / ps
        )
        .ok();
    }
    let plain = runs.iter().find(|m| m.stepping == Stepping::Plain);
    let multi = runs.iter().find(|m| m.stepping == Stepping::Multirate);
    if let (Some(p), Some(m)) = (plain, multi) {
        let own = m.stats.t_predict + m.stats.t_forces + m.stats.t_correct;
        writeln!(
            r,
            "\nThe stepped particles' own work in the multi-rate run (predict, forces, correct: \
             {own:.1} s) bounds its speed-up at {:.2}× with every other cost at zero; the lists, \
             the observers and the multi-rate pass take the other {:.1} s.",
            p.wall / own,
            m.stats.wall() - own
        )
        .ok();
    }
}

fn mr_line(s: &MultirateStats) -> String {
    format!(
        "flights {}, wake-ups {}, certificates {}, refused {}, free exits {}",
        s.flights, s.wakeups, s.certificates, s.refused, s.free_exits
    )
}

fn write_scene(r: &mut String, name: &str, runs: &[Measured], peer: Option<&PeerCost>) {
    let Some(first) = runs.first() else {
        return;
    };
    writeln!(
        r,
        "## Scene `{name}` ({} particles)\n\n| stepping | wall, s | steps | simulated, s | particle-steps executed | exited | trapped | ⟨t⟩, s | speed-up |\n|---|---|---|---|---|---|---|---|---|",
        first.released
    )
    .ok();
    let plain = runs.iter().find(|m| m.stepping == Stepping::Plain);
    for m in runs {
        let speed = plain.map_or("–".into(), |p| format!("{:.2}×", p.wall / m.wall));
        writeln!(
            r,
            "| {} | {:.1} | {} | {:.4} | {} | {} | {} | {:.4} | {speed} |",
            m.stepping.name(),
            m.wall,
            m.steps,
            m.sim_time,
            m.stats.particle_steps,
            m.exited,
            m.trapped,
            m.mean_transit
        )
        .ok();
    }
    if let Some(p) = peer {
        match &p.per_step {
            Ok(per) => {
                let total = peer_total(Some(p), runs);
                let vs = |s: Stepping| {
                    runs.iter()
                        .find(|m| m.stepping == s)
                        .zip(total)
                        .map_or("–".into(), |(m, t)| format!("{:.2}×", t / m.wall))
                };
                writeln!(
                    r,
                    "\n{} on the same data file: {:.3} ms per step (median of {} runs \
                     of {} steps from the file's state, one thread); times the {} steps plain \
                     stepping needed to the last arrival: {} s. tamis against it: plain {}, \
                     multi-rate {}.",
                    p.who,
                    1e3 * per,
                    p.reps,
                    p.steps,
                    plain.map_or(0, |m| m.steps),
                    total.map_or("–".into(), |t| format!("{t:.0}")),
                    vs(Stepping::Plain),
                    vs(Stepping::Multirate)
                )
                .ok();
            }
            Err(e) => {
                writeln!(r, "\nLIGGGHTS not measured: {e}.").ok();
            }
        }
    }
    write_phases(r, runs);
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
    crate::out::write_report(
        out,
        "docs/multirate-ensemble.md",
        partial,
        "multirate --ensemble",
        &rep,
    )?;
    Ok(())
}
