//! `cargo xtask peers [--codes liggghts,lammps-bin,lammps-multi] [--cfgs blob,perc]
//! [--ns 5000,20000] [--steps 20000] [--reps 1] [--threads 1,2] [--no-peers] [--out FILE]
//! [--baseline BIN]`:
//! side-by-side timing and memory of tamis, LIGGGHTS and LAMMPS on the peers' scenes
//! (`shared/peers/`: same data files, same contact parameters, same time step), one run after
//! another. Writes `docs/peers.md` (or `--out`) and prints what it wrote. `--baseline BIN` also
//! times another build's xtask binary (e.g. the commit before a refactor) in the same sweep, and
//! the time table gets the ratio baseline / tamis per thread count.
//!
//! Every run is its own process, and runs are strictly one after another (never two timed
//! processes at once), each wrapped in `/usr/bin/time -v` for its peak RSS:
//! - LIGGGHTS: `liggghts -in in.liggghts` with neighbour style `bin` (its `multi` finds no
//!   neighbours with `pair gran`); LAMMPS: `lmp -nocite -in in.lammps` with `bin` and `multi`;
//!   the same `-var` set as `run_bench.sh`, `OMP_NUM_THREADS=1`. A peer whose binary is not on
//!   `PATH` is skipped with a note.
//! - tamis: this binary re-executed as `xtask peers-child --data FILE --steps S --threads T [--stepping plain|multirate]`,
//!   which builds `tamis::percolation::peer_scene`, runs `run_soft_steps` and prints one JSON
//!   line ([`ChildOut`]), so that its RSS is isolated from the parent's.
//!
//! Time is wall seconds per (moving particle × step): the peers' `Loop time`, tamis' stepping
//! time (`RunStats::wall`). With `--reps R` each figure is the median of R runs; repetitions
//! go round all (config, N, code) runs in turn so that load drifts hit every code alike.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use crate::sysinfo::{cpu_model, load_avg, now_utc};

use serde::{Deserialize, Serialize};
use tamis::percolation::Summary;

/// A peer code and the neighbour style it runs with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Peer {
    Liggghts,
    LammpsBin,
    LammpsMulti,
}

impl Peer {
    const ALL: [Peer; 3] = [Peer::Liggghts, Peer::LammpsBin, Peer::LammpsMulti];

    fn key(self) -> &'static str {
        match self {
            Peer::Liggghts => "liggghts",
            Peer::LammpsBin => "lammps-bin",
            Peer::LammpsMulti => "lammps-multi",
        }
    }

    fn label(self) -> &'static str {
        match self {
            Peer::Liggghts => "LIGGGHTS bin",
            Peer::LammpsBin => "LAMMPS bin",
            Peer::LammpsMulti => "LAMMPS multi",
        }
    }

    fn binary(self) -> &'static str {
        match self {
            Peer::Liggghts => "liggghts",
            Peer::LammpsBin | Peer::LammpsMulti => "lmp",
        }
    }

    fn input(self) -> &'static str {
        match self {
            Peer::Liggghts => "in.liggghts",
            Peer::LammpsBin | Peer::LammpsMulti => "in.lammps",
        }
    }

    fn nstyle(self) -> &'static str {
        match self {
            Peer::LammpsMulti => "multi",
            Peer::Liggghts | Peer::LammpsBin => "bin",
        }
    }

    fn from_key(s: &str) -> Option<Peer> {
        Peer::ALL.into_iter().find(|p| p.key() == s)
    }

    /// Command-line arguments after the binary, as `run_bench.sh` passes them.
    fn args(self, dir: &Path, data: &Path, steps: u64, outdata: &Path) -> Vec<String> {
        let mut a = Vec::new();
        if self.binary() == "lmp" {
            a.push("-nocite".to_string());
        }
        let path = |p: &Path| p.to_string_lossy().into_owned();
        a.extend([
            "-in".into(),
            path(&dir.join(self.input())),
            "-log".into(),
            "none".into(),
        ]);
        for (k, v) in [
            ("data", path(data)),
            ("params", path(&dir.join("scenes/params.lmp"))),
            ("nsteps", steps.to_string()),
            ("nstyle", self.nstyle().to_string()),
            ("outdata", path(outdata)),
        ] {
            a.extend(["-var".to_string(), k.to_string(), v]);
        }
        a
    }
}

/// Who is timed in one column of the report.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Runner {
    Peer(Peer),
    /// tamis with this many force-loop threads.
    Tamis(usize),
    /// Another build of tamis (`--baseline BIN`, its xtask binary) with this many threads,
    /// timed in the same sweep so that the two builds compare under the same load.
    Baseline(usize),
}

impl Runner {
    fn label(self) -> String {
        match self {
            Runner::Peer(p) => p.label().to_string(),
            Runner::Tamis(t) => format!("tamis {t}T"),
            Runner::Baseline(t) => format!("baseline {t}T"),
        }
    }
}

struct Opts {
    cfgs: Vec<String>,
    ns: Vec<usize>,
    steps: u64,
    reps: usize,
    threads: Vec<usize>,
    codes: Vec<Peer>,
    out: Option<PathBuf>,
    baseline: Option<PathBuf>,
}

/// The default sweep: the one the committed `docs/peers.md` reports.
const DEFAULT_CFGS: [&str; 2] = ["blob", "perc"];
const DEFAULT_NS: [usize; 2] = [5000, 20000];
const DEFAULT_STEPS: u64 = 20000;
const DEFAULT_REPS: usize = 1;
const DEFAULT_THREADS: [usize; 2] = [1, 2];

#[derive(clap::Parser, Debug)]
#[command(
    name = "cargo xtask peers",
    about = "Timing and memory of tamis, LIGGGHTS and LAMMPS on the peers' scenes (docs/peers.md)",
    after_help = "A sweep other than the default (--cfgs, --ns, --steps, --reps, --threads, \
                  --codes, --no-peers) is partial: without --out it writes \
                  target/xtask/partial/docs/peers.md and leaves the committed docs/peers.md \
                  as it is. `cargo xtask peers --physics --help` for the physics comparison."
)]
struct Args {
    /// Scene configurations.
    #[arg(long, value_delimiter = ',', default_values_t = DEFAULT_CFGS.map(String::from))]
    cfgs: Vec<String>,
    /// Particle counts.
    #[arg(long, value_delimiter = ',', default_values_t = DEFAULT_NS)]
    ns: Vec<usize>,
    /// Time steps per run.
    #[arg(long, default_value_t = DEFAULT_STEPS)]
    steps: u64,
    /// Repetitions (each figure is the median).
    #[arg(long, default_value_t = DEFAULT_REPS)]
    reps: usize,
    /// tamis force-loop thread counts.
    #[arg(long, value_delimiter = ',', default_values_t = DEFAULT_THREADS)]
    threads: Vec<usize>,
    /// Peer codes: liggghts, lammps-bin, lammps-multi, or `none` (default: all three).
    #[arg(long)]
    codes: Option<String>,
    /// Time tamis only (same as --codes none).
    #[arg(long)]
    no_peers: bool,
    /// Report file (default: docs/peers.md, or its partial mirror for a reduced sweep).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Another build's xtask binary, timed in the same sweep.
    #[arg(long)]
    baseline: Option<PathBuf>,
}

/// The checked options of a clap parse.
fn opts(a: Args) -> Result<Opts, String> {
    let codes = match a.codes.as_deref() {
        _ if a.no_peers => Vec::new(),
        None => Peer::ALL.to_vec(),
        Some(v) if v.is_empty() || v == "none" => Vec::new(),
        Some(v) => v
            .split(',')
            .map(|s| {
                Peer::from_key(s.trim()).ok_or_else(|| {
                    format!("--codes: {s:?} is not one of liggghts, lammps-bin, lammps-multi")
                })
            })
            .collect::<Result<_, _>>()?,
    };
    let o = Opts {
        cfgs: a.cfgs,
        ns: a.ns,
        steps: a.steps,
        reps: a.reps,
        threads: a.threads,
        codes,
        out: a.out,
        baseline: a.baseline,
    };
    if o.steps == 0 {
        return Err("--steps = 0: must be >= 1".into());
    }
    if o.reps == 0 {
        return Err("--reps = 0: must be >= 1".into());
    }
    if o.ns.is_empty() || o.ns.contains(&0) {
        return Err(format!("--ns = {:?}: every N must be >= 1", o.ns));
    }
    if o.threads.is_empty() || o.threads.contains(&0) {
        return Err(format!(
            "--threads = {:?}: every count must be >= 1",
            o.threads
        ));
    }
    Ok(o)
}

/// Parses `args` (errors, and `--help`, as text: for tests).
#[cfg(test)]
fn parse(args: &[String]) -> Result<Opts, String> {
    use clap::Parser as _;
    let argv = std::iter::once("cargo xtask peers".to_string()).chain(args.iter().cloned());
    opts(Args::try_parse_from(argv).map_err(|e| e.to_string())?)
}

impl Opts {
    /// A sweep other than the default, whose report must not replace the committed one.
    fn is_partial(&self) -> bool {
        self.cfgs != DEFAULT_CFGS
            || self.ns != DEFAULT_NS
            || self.steps != DEFAULT_STEPS
            || self.reps != DEFAULT_REPS
            || self.threads != DEFAULT_THREADS
            || self.codes != Peer::ALL
    }

    /// The report file: `--out`, else `docs/peers.md` or its partial mirror.
    fn report(&self, root: &Path) -> PathBuf {
        self.out
            .clone()
            .unwrap_or_else(|| crate::out::report_path(root, "docs/peers.md", self.is_partial()))
    }
}

pub fn peers_dir() -> Result<PathBuf, String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    for c in [root.join("../shared/peers"), root.join("shared/peers")] {
        if c.join("in.liggghts").is_file() {
            return Ok(c);
        }
    }
    Err("shared/peers not found beside the checkout".into())
}

/// Whether `bin` is an executable file somewhere on `PATH`.
fn on_path(bin: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(bin).is_file()))
}

const TIME: &str = "/usr/bin/time";

/// One finished process: its output and, under `/usr/bin/time -v`, its peak RSS.
struct Proc {
    stdout: String,
    stderr: String,
    ok: bool,
    rss_kb: Option<u64>,
}

/// Runs `prog args` to completion in `cwd` (under `/usr/bin/time -v` when installed).
fn run_timed(prog: &Path, args: &[String], cwd: &Path) -> Result<Proc, String> {
    let mut cmd = if Path::new(TIME).is_file() {
        let mut c = Command::new(TIME);
        c.arg("-v").arg(prog);
        c
    } else {
        Command::new(prog)
    };
    let out = cmd
        .args(args)
        .env("OMP_NUM_THREADS", "1")
        .current_dir(cwd)
        .output()
        .map_err(|e| format!("{}: {e}", prog.display()))?;
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    Ok(Proc {
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        rss_kb: parse_max_rss(&stderr),
        stderr,
        ok: out.status.success(),
    })
}

/// `Maximum resident set size (kbytes): N` from `/usr/bin/time -v`.
fn parse_max_rss(text: &str) -> Option<u64> {
    text.lines().find_map(|l| {
        l.trim()
            .strip_prefix("Maximum resident set size (kbytes):")
            .and_then(|v| v.trim().parse().ok())
    })
}

/// (seconds, steps) of the first `Loop time of T on P procs for S steps with A atoms` line with
/// S > 0 (the input scripts end with a `run 0`).
fn parse_loop_time(text: &str) -> Option<(f64, u64)> {
    text.lines().find_map(|l| {
        let w: Vec<&str> = l
            .strip_prefix("Loop time of ")?
            .split_whitespace()
            .collect();
        let t: f64 = w.first()?.parse().ok()?;
        let steps: u64 = w.get(5)?.parse().ok()?;
        (steps > 0 && w.get(6) == Some(&"steps")).then_some((t, steps))
    })
}

/// `Neighbor list builds = N` (both peers print it after the breakdown).
fn parse_neigh_builds(text: &str) -> Option<u64> {
    text.lines().find_map(|l| {
        l.trim()
            .strip_prefix("Neighbor list builds =")
            .and_then(|v| v.trim().parse().ok())
    })
}

/// One section of a peer's own timing breakdown.
#[derive(Debug, Clone, PartialEq)]
struct Section {
    name: String,
    seconds: f64,
    percent: f64,
}

/// The first timing breakdown in a peer's screen output: LIGGGHTS 3.8 prints
/// `Pair  time (%) = 0.0119 (48.08)`, LAMMPS 2021 a table `Pair | min | avg | max | %varavg |
/// %total` (the average is kept).
fn parse_breakdown(text: &str) -> Vec<Section> {
    let mut out: Vec<Section> = Vec::new();
    let mut in_table = false;
    for l in text.lines().map(str::trim) {
        let s = if let Some((name, rest)) = l.split_once("time (%) =") {
            let mut w = rest.split_whitespace();
            let sec = w.next().and_then(|s| s.parse().ok());
            let pct = w
                .next()
                .and_then(|s| s.trim_matches(|c| c == '(' || c == ')').parse().ok());
            sec.zip(pct).map(|(seconds, percent)| Section {
                name: name.trim().to_string(),
                seconds,
                percent,
            })
        } else if l.starts_with("Section |") {
            in_table = true;
            None
        } else if in_table {
            let c: Vec<&str> = l.split('|').map(str::trim).collect();
            if l.is_empty() {
                in_table = false;
            }
            match (c.len(), c.get(2).and_then(|s| s.parse().ok())) {
                (6, Some(seconds)) => c[5].parse().ok().map(|percent| Section {
                    name: c[0].to_string(),
                    seconds,
                    percent,
                }),
                _ => None,
            }
        } else {
            None
        };
        if let Some(s) = s {
            if out.iter().any(|o| o.name == s.name) {
                break;
            }
            out.push(s);
        }
    }
    out
}

/// What `xtask peers-child` prints: one JSON line.
#[derive(Debug, Serialize, Deserialize)]
pub struct ChildOut {
    /// Mobile particles.
    pub n: usize,
    /// Force-loop threads.
    pub threads: usize,
    /// Wall time to read the data file and build the scene, s.
    pub build_s: f64,
    /// Σ over steps of mobile particles (`RunStats::particle_steps`).
    pub particle_steps: u64,
    /// The run's summary (wall time, phases, contacts, rebuilds).
    pub summary: Summary,
}

#[derive(clap::Parser, Debug)]
#[command(
    name = "xtask peers-child",
    about = "One timed tamis run on a peer data file (internal to `cargo xtask peers`)"
)]
struct ChildArgs {
    /// LAMMPS data file of the scene.
    #[arg(long)]
    data: String,
    /// Time steps.
    #[arg(long)]
    steps: u64,
    /// Force-loop threads.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Stepping: plain or multirate.
    #[arg(long, default_value = "plain")]
    stepping: String,
}

/// `xtask peers-child --data FILE --steps S --threads T [--stepping plain|multirate]`: one tamis run on a peer data file,
/// in its own process so that `/usr/bin/time -v` sees tamis' RSS alone. Prints a [`ChildOut`].
pub fn child(args: &[String]) -> Result<(), String> {
    let ChildArgs {
        data,
        steps,
        threads,
        stepping,
    } = crate::out::parse_or_exit("xtask peers-child", args);
    let mut scene = tamis::percolation::peer_scene(&data);
    scene.threads = threads;
    scene.stepping = match stepping.as_str() {
        "plain" => tamis_soft::Stepping::Plain,
        "multirate" => tamis_soft::Stepping::Multirate,
        v => return Err(format!("--stepping {v}: plain or multirate")),
    };
    let t0 = Instant::now();
    let built = scene.build().map_err(|e| e.to_string())?;
    let build_s = t0.elapsed().as_secs_f64();
    let n = built.system.particles.len();
    let (out, summary) =
        tamis::percolation::run_soft_steps(&built, steps).map_err(|e| e.to_string())?;
    let rec = ChildOut {
        n,
        threads,
        build_s,
        particle_steps: out.stats.particle_steps,
        summary,
    };
    println!(
        "{}",
        serde_json::to_string(&rec).map_err(|e| e.to_string())?
    );
    Ok(())
}

/// One timed run.
struct Sample {
    /// Wall seconds per (moving particle × step).
    secs: f64,
    rss_kb: Option<u64>,
    breakdown: Vec<Section>,
    /// Peers' neighbour-list builds.
    builds: Option<u64>,
    tamis: Option<ChildOut>,
}

/// Runs one (runner, data file) once (tamis with `stepping`: `plain` or `multirate`); `Err` is
/// a note for the report (the sweep goes on).
#[allow(clippy::too_many_arguments)]
fn measure(
    r: Runner,
    dir: &Path,
    data: &Path,
    n: usize,
    steps: u64,
    work: &Path,
    baseline: Option<&Path>,
    versions: &mut Vec<String>,
    stepping: &str,
) -> Result<Sample, String> {
    let per = n as f64 * steps as f64;
    match r {
        Runner::Peer(p) => {
            let outdata = work.join(format!("final_{}.data", p.key()));
            let prog = PathBuf::from(p.binary());
            let proc = run_timed(&prog, &p.args(dir, data, steps, &outdata), work)?;
            let tail = |s: &str| s[s.len().saturating_sub(800)..].to_string();
            let (t, ran) = parse_loop_time(&proc.stdout).ok_or_else(|| {
                format!(
                    "{} printed no loop time (ok = {}): {}",
                    p.label(),
                    proc.ok,
                    tail(&proc.stdout).replace('\n', " / ")
                )
            })?;
            if !proc.ok || ran != steps {
                return Err(format!(
                    "{} ran {ran} of {steps} steps, exit ok = {}: {}",
                    p.label(),
                    proc.ok,
                    tail(&proc.stderr).replace('\n', " / ")
                ));
            }
            if let Some(v) = proc.stdout.lines().find(|l| !l.trim().is_empty())
                && !versions.iter().any(|x| x == v.trim())
            {
                versions.push(v.trim().to_string());
            }
            Ok(Sample {
                secs: t / per,
                rss_kb: proc.rss_kb,
                breakdown: parse_breakdown(&proc.stdout),
                builds: parse_neigh_builds(&proc.stdout),
                tamis: None,
            })
        }
        Runner::Tamis(th) | Runner::Baseline(th) => {
            let exe = match (r, baseline) {
                (Runner::Baseline(_), Some(b)) => b.to_path_buf(),
                _ => std::env::current_exe().map_err(|e| format!("current_exe: {e}"))?,
            };
            let who = r.label();
            let args: Vec<String> = [
                "peers-child".to_string(),
                "--data".into(),
                data.to_string_lossy().into_owned(),
                "--steps".into(),
                steps.to_string(),
                "--threads".into(),
                th.to_string(),
                "--stepping".into(),
                stepping.to_string(),
            ]
            .into();
            let proc = run_timed(&exe, &args, work)?;
            let line = proc
                .stdout
                .lines()
                .rev()
                .find(|l| l.starts_with('{'))
                .filter(|_| proc.ok)
                .ok_or_else(|| {
                    format!(
                        "{who} failed: {}",
                        proc.stderr.lines().take(5).collect::<Vec<_>>().join(" / ")
                    )
                })?;
            let c: ChildOut =
                serde_json::from_str(line).map_err(|e| format!("tamis child output: {e}"))?;
            if c.n != n {
                return Err(format!(
                    "{who}: data file has {} mobile particles, expected {n}",
                    c.n
                ));
            }
            Ok(Sample {
                secs: c.summary.wall_s / per,
                rss_kb: proc.rss_kb,
                breakdown: Vec::new(),
                builds: None,
                tamis: Some(c),
            })
        }
    }
}

/// One timed run of a peer data file outside the `peers` sweep, in its own process under
/// `/usr/bin/time -v`: LIGGGHTS (`stepping: None`) or tamis on one thread with that stepping.
pub(crate) struct OneRun {
    /// Wall seconds per step: the peer's `Loop time`, tamis' stepping time, over `steps`.
    pub per_step_s: f64,
    /// Peak RSS, kB.
    pub rss_kb: Option<u64>,
    /// The peer's version line, or "tamis".
    pub who: String,
}

/// Runs `data` (N = `n` moving spheres) for `steps` steps: LIGGGHTS when `stepping` is `None`
/// (an error when it is not on `PATH`), else tamis with that stepping (`plain`, `multirate`).
pub(crate) fn run_once(
    data: &Path,
    n: usize,
    steps: u64,
    stepping: Option<&str>,
) -> Result<OneRun, String> {
    let dir = peers_dir()?;
    let work = std::env::temp_dir().join("tamis_peers");
    std::fs::create_dir_all(&work).map_err(|e| format!("{}: {e}", work.display()))?;
    let runner = match stepping {
        None if !on_path(Peer::Liggghts.binary()) => {
            return Err("liggghts is not on PATH (apt-get install liggghts)".into());
        }
        None => Runner::Peer(Peer::Liggghts),
        Some(_) => Runner::Tamis(1),
    };
    let mut versions = Vec::new();
    let s = measure(
        runner,
        &dir,
        data,
        n,
        steps,
        &work,
        None,
        &mut versions,
        stepping.unwrap_or("plain"),
    )?;
    Ok(OneRun {
        per_step_s: s.secs * n as f64,
        rss_kb: s.rss_kb,
        who: versions.pop().unwrap_or_else(|| "tamis".into()),
    })
}

pub(crate) fn median(mut v: Vec<f64>) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => None,
        k if k % 2 == 1 => Some(v[k / 2]),
        k => Some(0.5 * (v[k / 2 - 1] + v[k / 2])),
    }
}

/// The run whose time is the median (upper median for an even count).
fn median_run(v: &[Sample]) -> Option<&Sample> {
    let mut idx: Vec<usize> = (0..v.len()).collect();
    idx.sort_by(|&a, &b| v[a].secs.total_cmp(&v[b].secs));
    idx.get(v.len() / 2).map(|&i| &v[i])
}

/// One (config, N) row: every runner's samples.
struct Row {
    cfg: String,
    n: usize,
    samples: Vec<Vec<Sample>>,
}

fn fmt_opt(x: Option<f64>, prec: usize) -> String {
    x.map_or("–".into(), |v| format!("{v:.prec$}"))
}

/// Runs the command.
pub fn run(args: &[String]) -> Result<(), String> {
    let o = opts(crate::out::parse_or_exit("cargo xtask peers", args))?;
    let dir = peers_dir()?;
    let work = std::env::temp_dir().join("tamis_peers");
    std::fs::create_dir_all(&work).map_err(|e| format!("{}: {e}", work.display()))?;
    let mut notes = Vec::new();
    if !Path::new(TIME).is_file() {
        notes.push(format!("{TIME} not found: peak RSS not measured"));
    }
    let mut runners = Vec::new();
    for p in &o.codes {
        if on_path(p.binary()) {
            runners.push(Runner::Peer(*p));
        } else {
            notes.push(format!(
                "{} skipped: `{}` is not on PATH",
                p.label(),
                p.binary()
            ));
        }
    }
    let n_peers = runners.len();
    runners.extend(o.threads.iter().map(|&t| Runner::Tamis(t)));
    if let Some(b) = &o.baseline {
        if !b.is_file() {
            return Err(format!("--baseline {}: no such file", b.display()));
        }
        runners.extend(o.threads.iter().map(|&t| Runner::Baseline(t)));
    }
    let mut rows = Vec::new();
    for cfg in &o.cfgs {
        for &n in &o.ns {
            let data = dir.join(format!("scenes/scene_{cfg}_{n}.data"));
            if !data.is_file() {
                return Err(format!("missing {}", data.display()));
            }
            rows.push(Row {
                cfg: cfg.clone(),
                n,
                samples: runners.iter().map(|_| Vec::new()).collect(),
            });
        }
    }
    let started = now_utc();
    let load_start = load_avg();
    let mut versions = Vec::new();
    for rep in 1..=o.reps {
        for row in &mut rows {
            let data = dir.join(format!("scenes/scene_{}_{}.data", row.cfg, row.n));
            for (k, &r) in runners.iter().enumerate() {
                let base = o.baseline.as_deref();
                match measure(
                    r,
                    &dir,
                    &data,
                    row.n,
                    o.steps,
                    &work,
                    base,
                    &mut versions,
                    "plain",
                ) {
                    Ok(s) => {
                        println!(
                            "rep {rep} {} N={} {}: {:.1} ns/particle-step, RSS {}",
                            row.cfg,
                            row.n,
                            r.label(),
                            s.secs * 1e9,
                            s.rss_kb.map_or("–".into(), |kb| format!(
                                "{:.1} MB",
                                kb as f64 * 1024.0 / 1e6
                            ))
                        );
                        row.samples[k].push(s);
                    }
                    Err(e) => {
                        println!("rep {rep} {} N={} {}: {e}", row.cfg, row.n, r.label());
                        notes.push(format!("rep {rep} {} N={}: {e}", row.cfg, row.n));
                    }
                }
            }
        }
    }
    let load_end = load_avg();
    let ended = now_utc();

    let med_ns = |s: &[Sample]| median(s.iter().map(|x| x.secs * 1e9).collect());
    let med_rss = |s: &[Sample]| {
        median(
            s.iter()
                .filter_map(|x| x.rss_kb.map(|k| k as f64 * 1024.0))
                .collect(),
        )
    };
    let labels: Vec<String> = runners.iter().map(|r| r.label()).collect();
    // Speed-ups and ratios are against tamis at 1 thread (or the first count asked for).
    let base_k = n_peers + o.threads.iter().position(|&t| t == 1).unwrap_or_default();
    let base_t = o.threads[base_k - n_peers];
    let tamis_ks: Vec<usize> = (n_peers..n_peers + o.threads.len()).collect();
    let baseline_ks: Vec<usize> = (n_peers + o.threads.len()..runners.len()).collect();

    let mut md = String::from(
        "# tamis vs LIGGGHTS and LAMMPS, side by side\n\n\
Written by `cargo xtask peers`. Same data files (`shared/peers/scenes/`), same contact\n\
parameters (`params.lmp`: LSD k_n = 2e5 N/m, e_pp 0.99 / e_pg 0.84, Cundall–Strack k_t = 2/7 k_n,\n\
μ = 0.3, no tangential damping, dt = 2.03e-7 s, skin 0.4 mm), velocity Verlet everywhere\n\
(`nve/sphere`); LIGGGHTS with `pair gran` and neighbour style `bin` (its `multi` finds no\n\
neighbours with `pair gran`), LAMMPS with `pair granular hooke … mass_velocity` and neighbour\n\
styles `bin` and `multi`. Each run is its own process under `/usr/bin/time -v`, runs strictly\n\
one after another, peers on one thread (`OMP_NUM_THREADS=1`); tamis runs as a child process\n\
(`xtask peers-child`) so that its RSS is its own. Times are wall nanoseconds per (moving\n\
particle × step): the peers' `Loop time`, tamis' stepping time (`RunStats::wall`, scene\n\
building excluded). Absolute times drift with the machine and its load: compare ratios.\n\n",
    );
    let _ = writeln!(md, "- Command: `cargo xtask peers {}`", args.join(" "));
    let _ = writeln!(md, "- Date: {started} – {ended}");
    let _ = writeln!(md, "- Machine: {}", cpu_model());
    let _ = writeln!(
        md,
        "- Load average (1, 5, 15 min, `/proc/loadavg`): {load_start} at the start, {load_end} at the end"
    );
    if !versions.is_empty() {
        let _ = writeln!(md, "- Peers: {}", versions.join("; "));
    }
    let _ = writeln!(
        md,
        "- Steps per run: {}; repetitions: {} (median); tamis threads: {}",
        o.steps,
        o.reps,
        o.threads
            .iter()
            .map(|t| t.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    for n in &notes {
        let _ = writeln!(md, "- Note: {n}");
    }

    // Time.
    md += "\n## Time, ns per particle-step\n\n| cfg | N |";
    for l in &labels {
        let _ = write!(md, " {l} |");
    }
    md += " best peer |";
    for &k in &tamis_ks {
        let _ = write!(md, " best peer / {} |", labels[k]);
    }
    let others: Vec<usize> = tamis_ks.iter().copied().filter(|&k| k != base_k).collect();
    for &k in &others {
        let _ = write!(
            md,
            " tamis speed-up t{base_t}/t{} |",
            o.threads[k - n_peers]
        );
    }
    for &k in &baseline_ks {
        let _ = write!(md, " {} / {} |", labels[k], labels[k - o.threads.len()]);
    }
    md += "\n|---|---|";
    md += &"---|".repeat(labels.len() + 1 + tamis_ks.len() + others.len() + baseline_ks.len());
    md += "\n";
    for row in &rows {
        let ns: Vec<Option<f64>> = row.samples.iter().map(|s| med_ns(s)).collect();
        let best = (0..n_peers)
            .filter_map(|k| ns[k].map(|v| (k, v)))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        let _ = write!(md, "| {} | {} |", row.cfg, row.n);
        for v in &ns {
            let _ = write!(md, " {} |", fmt_opt(*v, 1));
        }
        let _ = write!(
            md,
            " {} |",
            best.map_or("–".into(), |(k, _)| labels[k].clone())
        );
        for &k in &tamis_ks {
            let r = best.zip(ns[k]).map(|((_, b), t)| b / t);
            let _ = write!(md, " {} |", fmt_opt(r, 2));
        }
        for &k in &others {
            let _ = write!(
                md,
                " {} |",
                fmt_opt(ns[base_k].zip(ns[k]).map(|(a, b)| a / b), 2)
            );
        }
        for &k in &baseline_ks {
            let r = ns[k].zip(ns[k - o.threads.len()]).map(|(b, t)| b / t);
            let _ = write!(md, " {} |", fmt_opt(r, 3));
        }
        md += "\n";
    }

    // Memory.
    md += "\n## Memory\n\nPeak RSS of the whole process (`Maximum resident set size`: binary, the 1,551 bed grains,\n\
lists, buffers), MB (10^6 bytes), and that RSS divided by the N moving spheres, kB per sphere.\n\n| cfg | N |";
    for l in &labels {
        let _ = write!(md, " {l} |");
    }
    md += "\n|---|---|";
    md += &"---|".repeat(labels.len());
    md += "\n";
    for row in &rows {
        let _ = write!(md, "| {} | {} |", row.cfg, row.n);
        for s in &row.samples {
            let cell = med_rss(s).map_or("–".into(), |b| {
                format!("{:.1} MB ({:.2} kB/N)", b / 1e6, b / 1e3 / row.n as f64)
            });
            let _ = write!(md, " {cell} |");
        }
        md += "\n";
    }
    let (nlo, nhi) = (
        *o.ns.iter().min().unwrap_or(&0),
        *o.ns.iter().max().unwrap_or(&0),
    );
    if nhi > nlo {
        let _ = write!(
            md,
            "\nIncremental memory per small sphere, (RSS(N={nhi}) − RSS(N={nlo})) / {}, kB (10^3 bytes;\n\
the fixed cost of binary, bed and tables cancels):\n\n| cfg |",
            nhi - nlo
        );
        for l in &labels {
            let _ = write!(md, " {l} |");
        }
        md += "\n|---|";
        md += &"---|".repeat(labels.len());
        md += "\n";
        for cfg in &o.cfgs {
            let find = |n: usize| rows.iter().find(|r| &r.cfg == cfg && r.n == n);
            let (Some(lo), Some(hi)) = (find(nlo), find(nhi)) else {
                continue;
            };
            let _ = write!(md, "| {cfg} |");
            for k in 0..labels.len() {
                let inc = med_rss(&hi.samples[k])
                    .zip(med_rss(&lo.samples[k]))
                    .map(|(h, l)| (h - l) / (nhi - nlo) as f64 / 1e3);
                let _ = write!(md, " {} |", fmt_opt(inc, 3));
            }
            md += "\n";
        }
    }

    // tamis phases.
    md += "\n## tamis per phase, ns per particle-step (`Summary::phase_ns`, median run)\n\n\
| cfg | N | threads | predict | lists | forces | correct | observe | candidates | pg contacts | pp contacts | rebuilds | build s |\n\
|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for row in &rows {
        for &k in &tamis_ks {
            let Some(c) = median_run(&row.samples[k]).and_then(|s| s.tamis.as_ref()) else {
                continue;
            };
            let s = &c.summary;
            let _ = write!(md, "| {} | {} | {} |", row.cfg, row.n, c.threads);
            // A soft run always has them; an event run (never timed here) would print NaN.
            for p in s.phase_ns.unwrap_or([f64::NAN; 5]) {
                let _ = write!(md, " {p:.1} |");
            }
            let _ = writeln!(
                md,
                " {:.2} | {:.4} | {:.4} | {} | {:.3} |",
                s.candidates_per_particle_step.unwrap_or(f64::NAN),
                s.pg_contacts_per_particle_step.unwrap_or(f64::NAN),
                s.pp_contacts_per_particle_step.unwrap_or(f64::NAN),
                s.rebuilds.unwrap_or(0),
                c.build_s
            );
        }
    }
    md += "\n(candidates and contacts per particle-step; pp contacts counted from both sides.)\n";

    // Peers' breakdown.
    if n_peers > 0 {
        md += "\n## Peers' own breakdown (median run): seconds (% of the loop)\n\n";
        for row in &rows {
            for k in 0..n_peers {
                let Some(s) = median_run(&row.samples[k]) else {
                    continue;
                };
                let b = s
                    .breakdown
                    .iter()
                    .map(|x| format!("{} {:.3} ({:.1} %)", x.name, x.seconds, x.percent))
                    .collect::<Vec<_>>()
                    .join(", ");
                let builds = s
                    .builds
                    .map_or(String::new(), |n| format!("; {n} neighbour-list builds"));
                let _ = writeln!(md, "- {} {} {}: {b}{builds}", row.cfg, row.n, labels[k]);
            }
        }
    }

    let path = o.report(&crate::out::workspace_root());
    if o.out.is_none() && o.is_partial() {
        crate::out::announce_partial("peers on a reduced sweep", &path);
    }
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    // The Physics section (`cargo xtask peers --physics`) is kept as it is.
    let physics = std::fs::read_to_string(&path)
        .ok()
        .and_then(|old| {
            old.find(crate::physics::PHYSICS_HEADING)
                .map(|i| old[i..].to_string())
        })
        .unwrap_or_default();
    let md = if physics.is_empty() {
        md
    } else {
        format!("{}\n\n{physics}", md.trim_end())
    };
    std::fs::write(&path, &md).map_err(|e| format!("{}: {e}", path.display()))?;
    println!("\n{md}\nwrote {}", path.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIGGGHTS: &str = "\
Setting up run ...
Loop time of 0.0248861 on 1 procs for 200 steps with 2551 atoms, finish time Mon Dec 14 01:45:48 2026


Pair  time (%) = 0.0119656 (48.0813)
Neigh time (%) = 0 (0)
Comm  time (%) = 0.00224202 (9.00911)
Outpt time (%) = 0.000122344 (0.491616)
Other time (%) = 0.0105562 (42.418)

Loop time of 2.255e-06 on 1 procs for 0 steps with 2551 atoms, finish time Mon Dec 14 01:45:48 2026
";

    const LAMMPS: &str = "\
     200     2551 0.0083708457   0.22525936   0.23994736            0   0.02759825 
Loop time of 0.0276306 on 1 procs for 200 steps with 2551 atoms

99.9% CPU use with 1 MPI tasks x 1 OpenMP threads

MPI task timing breakdown:
Section |  min time  |  avg time  |  max time  |%varavg| %total
---------------------------------------------------------------
Pair    | 0.011663   | 0.011663   | 0.011663   |   0.0 | 42.21
Neigh   | 0          | 0          | 0          |   0.0 |  0.00
Comm    | 0.0033425  | 0.0033425  | 0.0033425  |   0.0 | 12.10
Output  | 0.00016462 | 0.00016462 | 0.00016462 |   0.0 |  0.60
Modify  | 0.0094915  | 0.0094915  | 0.0094915  |   0.0 | 34.35
Other   |            | 0.002969   |            |       | 10.75

Nlocal:        2551.00 ave        2551 max        2551 min
Neighbor list builds = 7
Loop time of 3.762e-06 on 1 procs for 0 steps with 2551 atoms
";

    const TIME_V: &str = "\
\tCommand being timed: \"lmp -nocite -in in.lammps\"
\tUser time (seconds): 0.22
\tElapsed (wall clock) time (h:mm:ss or m:ss): 0:00.71
\tAverage resident set size (kbytes): 0
\tMaximum resident set size (kbytes): 84120
\tExit status: 0
";

    #[test]
    fn time_v_peak_rss() {
        assert_eq!(parse_max_rss(TIME_V), Some(84120));
        assert_eq!(parse_max_rss("Average resident set size (kbytes): 0"), None);
    }

    #[test]
    fn loop_time_skips_the_final_run_0() {
        assert_eq!(parse_loop_time(LIGGGHTS), Some((0.0248861, 200)));
        assert_eq!(parse_loop_time(LAMMPS), Some((0.0276306, 200)));
        assert_eq!(
            parse_loop_time("Loop time of 2e-6 on 1 procs for 0 steps with 9 atoms"),
            None
        );
    }

    #[test]
    fn breakdowns_of_both_peers() {
        let l = parse_breakdown(LIGGGHTS);
        let names: Vec<&str> = l.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["Pair", "Neigh", "Comm", "Outpt", "Other"]);
        assert_eq!(l[0].seconds, 0.0119656);
        assert_eq!(l[4].percent, 42.418);
        let m = parse_breakdown(LAMMPS);
        let names: Vec<&str> = m.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(
            names,
            ["Pair", "Neigh", "Comm", "Output", "Modify", "Other"]
        );
        assert_eq!(m[4].seconds, 0.0094915);
        assert_eq!(m[5].seconds, 0.002969);
        assert_eq!(m[5].percent, 10.75);
        let total: f64 = m.iter().map(|s| s.percent).sum();
        assert!((total - 100.0).abs() < 0.05, "{total}");
        assert_eq!(parse_neigh_builds(LAMMPS), Some(7));
        assert_eq!(parse_neigh_builds(LIGGGHTS), None);
    }

    #[test]
    fn flags() {
        let a = |s: &str| s.split_whitespace().map(String::from).collect::<Vec<_>>();
        let o = parse(&a("--codes lammps-multi,liggghts --threads 1,2,4 --reps 3")).unwrap();
        assert_eq!(o.codes, [Peer::LammpsMulti, Peer::Liggghts]);
        assert_eq!(o.threads, [1, 2, 4]);
        assert_eq!(o.reps, 3);
        assert!(parse(&a("--no-peers")).unwrap().codes.is_empty());
        assert!(parse(&a("--codes lammps")).is_err());
        assert!(parse(&a("--reps 0")).is_err());
        assert!(parse(&a("--steps")).is_err());
        assert_eq!(median(vec![3.0, 1.0, 2.0, 10.0]), Some(2.5));
        assert_eq!(median(vec![3.0, 1.0, 2.0]), Some(2.0));
    }

    #[test]
    fn a_reduced_sweep_writes_beside_the_committed_report_never_over_it() {
        let a = |s: &str| s.split_whitespace().map(String::from).collect::<Vec<_>>();
        let root = Path::new("ws");
        let committed = root.join("docs/peers.md");
        assert_eq!(parse(&[]).unwrap().report(root), committed);
        assert_eq!(parse(&a("--baseline b")).unwrap().report(root), committed);
        for reduced in [
            "--ns 5000",
            "--no-peers",
            "--cfgs blob",
            "--steps 100",
            "--threads 1",
        ] {
            let p = parse(&a(reduced)).unwrap().report(root);
            assert_ne!(p, committed, "{reduced}");
            assert!(
                !p.starts_with(root.join("docs")),
                "{reduced}: {}",
                p.display()
            );
        }
        let chosen = parse(&a("--ns 5000 --out x.md")).unwrap().report(root);
        assert_eq!(chosen, Path::new("x.md"));
    }
}
