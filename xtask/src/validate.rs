//! `cargo xtask validate [--smoke | --quick | --full] [--only 4.13,4.14] [--jobs N] [--resume]
//! [--store DIR] [--strict] [--list]`: the command line, the report and the plots of
//! `tamis-validate`, whose registry holds every figure (claim, engine, scenes, criterion).
//!
//! Runs are stored by content key under `target/xtask/validate/<mode>/runs/` as they finish,
//! so an interrupted campaign loses only the runs in flight. A plain invocation reuses stored
//! runs made at the same commit; `--resume` reuses any stored run of the same scene (across
//! commits: the report counts them).
//!
//! Exit status: 1 when a figure disagrees with the thesis (with `--strict`, also when one is
//! inconclusive); in smoke mode, whose scenes are too small to judge the thesis, 1 when a
//! scene fails to build. A complete quick or full run writes `docs/validation/README.md`; a
//! smoke run or one with `--only` writes under `target/xtask/partial/` ([`crate::out`]).

mod plot;
mod report;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use clap::Parser;
use tamis_validate::{Campaign, Mode, Results, Size, Store, Verdict};

#[derive(Parser, Debug)]
#[command(
    name = "cargo xtask validate",
    about = "Reproduce the thesis figures and judge them (docs/validation/)",
    after_help = "A run with --only, or in --smoke mode, is partial: it writes its README.md and \
                  SVGs to target/xtask/partial/docs/validation/ and leaves the committed report \
                  in docs/validation/ as it is."
)]
struct Args {
    /// Tiny scenes: exercises every figure's runs and criteria (CI).
    #[arg(long, conflicts_with_all = ["quick", "full"])]
    smoke: bool,
    /// Reduced sizes (default).
    #[arg(long, conflicts_with = "full")]
    quick: bool,
    /// The thesis's campaign (days on 2 cores; resumable).
    #[arg(long)]
    full: bool,
    /// Comma-separated figure ids (default: all; see --list).
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// Runs at once (each run single-threaded; results do not depend on it).
    #[arg(long, default_value_t = 2)]
    jobs: usize,
    /// Reuse every stored run of the same scene, whatever commit made it.
    #[arg(long)]
    resume: bool,
    /// Run store folder (default: `target/xtask/validate/<mode>/runs`).
    #[arg(long)]
    store: Option<PathBuf>,
    /// First seed of every point.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Fail on inconclusive figures too.
    #[arg(long)]
    strict: bool,
    /// Seeds per point in the first round (default: the mode's; a figure still
    /// inconclusive doubles them up to the mode's maximum, or to this if larger).
    #[arg(long)]
    seeds: Option<usize>,
    /// Most seeds per point a figure still inconclusive may grow to (default: the mode's).
    #[arg(long)]
    max_seeds: Option<usize>,
    /// Write the campaign's runs not yet in the store as a sweep folder (`tamis sweep`: local,
    /// Slurm array or GNU parallel; each task stores its run in DIR/store) and exit, instead
    /// of running them. Judge afterwards with `--store DIR/store --resume`.
    #[arg(long, value_name = "DIR")]
    export_sweep: Option<PathBuf>,
    /// Slurm time limit per task for --export-sweep (e.g. 12:00:00).
    #[arg(long, requires = "export_sweep")]
    task_time: Option<String>,
    /// Slurm memory per task for --export-sweep (e.g. 2G).
    #[arg(long, requires = "export_sweep")]
    task_mem: Option<String>,
    /// Run nothing: judge from the run store only (runs not there count as not run, so
    /// their figures are inconclusive). For a campaign collected from a cluster, or cut short.
    #[arg(long)]
    store_only: bool,
    /// Print the figure ids and titles, and exit.
    #[arg(long)]
    list: bool,
}

impl Args {
    fn size(&self) -> Size {
        if self.smoke {
            Size::Smoke
        } else if self.full {
            Size::Full
        } else {
            Size::Quick
        }
    }

    /// A run whose report must not replace the committed one.
    fn is_partial(&self) -> bool {
        !self.only.is_empty() || self.smoke
    }
}

/// The folder of the report and its SVGs: `docs/validation`, or its partial mirror.
fn out_dir(root: &Path, a: &Args) -> PathBuf {
    crate::out::report_path(root, "docs/validation", a.is_partial())
}

/// Runs the command.
pub fn run(args: &[String]) -> Result<(), String> {
    let a: Args = crate::out::parse_or_exit("cargo xtask validate", args);
    let all = tamis_validate::all();
    if a.list {
        for f in &all {
            println!("{:6} {:8} {}", f.id, f.thesis_engine.word(), f.title);
        }
        return Ok(());
    }
    for id in &a.only {
        if !all.iter().any(|f| f.id == id) {
            let ids: Vec<&str> = all.iter().map(|f| f.id).collect();
            return Err(format!("unknown figure id {id:?}; ids: {}", ids.join(", ")));
        }
    }
    if a.jobs == 0 {
        return Err("--jobs 0: need at least one worker".into());
    }
    let figs: Vec<_> = all
        .into_iter()
        .filter(|f| a.only.is_empty() || a.only.iter().any(|o| o == f.id))
        .collect();
    let size = a.size();
    let base = Mode::of(size);
    if a.seeds == Some(0) {
        return Err("--seeds 0: a point needs at least one seed".into());
    }
    let seeds = a.seeds.unwrap_or(base.seeds);
    let mode = Mode {
        base_seed: a.seed,
        seeds,
        max_seeds: a.max_seeds.unwrap_or(base.max_seeds).max(seeds),
        ..base
    };
    if let Some(dir) = &a.export_sweep {
        return export(&a, &figs, &mode, dir);
    }
    let root = crate::out::workspace_root();
    let out = out_dir(&root, &a);
    if a.is_partial() {
        crate::out::announce_partial("validate --only / --smoke", &out);
    }
    std::fs::create_dir_all(&out).map_err(|e| format!("create {}: {e}", out.display()))?;
    let store_dir = a.store.clone().unwrap_or_else(|| {
        root.join("target/xtask/validate")
            .join(size.word())
            .join("runs")
    });
    let store = Store::open(&store_dir).map_err(|e| e.to_string())?;
    let commit = crate::sysinfo::git_commit_in(&root);
    let load_start = crate::sysinfo::load_avg();
    let executed = Arc::new(AtomicUsize::new(0));
    let ex = executed.clone();
    let campaign = Campaign {
        store: Some(store),
        jobs: a.jobs,
        commit: commit.clone(),
        on_run: Some(Box::new(move |e| {
            ex.fetch_add(1, Ordering::Relaxed);
            eprintln!(
                "  [{}/{}] {} {}: {}",
                e.finished,
                e.total,
                e.key,
                e.what,
                match &e.error {
                    None => format!("{:.1} s", e.wall_s),
                    Some(err) => format!("failed after {:.1} s: {err}", e.wall_s),
                }
            );
        })),
        reuse_commit: (!a.resume && !a.store_only).then(|| commit.clone()),
        store_only: a.store_only,
    };
    eprintln!(
        "validate: {} figures, mode {}, run store {}",
        figs.len(),
        size.word(),
        store_dir.display()
    );
    let t0 = Instant::now();
    let mut results = Results::default();
    let judged = tamis_validate::evaluate(&figs, &mode, &campaign, &mut results)
        .map_err(|e| e.to_string())?;
    let mut plots: BTreeMap<&str, Vec<String>> = BTreeMap::new();
    for f in &judged {
        for p in &f.judgement.plots {
            match plot::draw(&out, p) {
                Ok(file) => plots.entry(f.id).or_default().push(file),
                Err(e) => {
                    // A plot left from an earlier report would show points this one lacks.
                    let _ = std::fs::remove_file(out.join(plot::file_name(p)));
                    eprintln!("validate: Fig {} plot {}: {e}", f.id, p.name);
                }
            }
        }
    }
    let failed: Vec<_> = results.records().filter(|r| r.ok().is_err()).collect();
    let mut command = String::from("cargo xtask validate");
    for s in args {
        command.push(' ');
        command.push_str(s);
    }
    let header = report::Header {
        command,
        mode: size.word().into(),
        seeds: (mode.seeds, mode.max_seeds),
        commit: commit.clone(),
        date: crate::sysinfo::date_utc(),
        machine: crate::sysinfo::machine(),
        load_start,
        wall_s: t0.elapsed().as_secs_f64(),
        jobs: a.jobs,
        runs: results.len(),
        executed: executed.load(Ordering::Relaxed),
        foreign_commit_runs: results.records().filter(|r| r.commit != commit).count(),
        failed_runs: failed.len(),
        engine_s: results.records().map(|r| r.wall_s).sum(),
    };
    let readme = out.join("README.md");
    std::fs::write(&readme, report::render(&header, &judged, &plots))
        .map_err(|e| format!("write {}: {e}", readme.display()))?;
    println!("wrote {}", readme.display());
    let count = |v: Verdict| judged.iter().filter(|f| f.verdict == v).count();
    println!(
        "validate: {} agree, {} disagree, {} inconclusive, {} not attempted",
        count(Verdict::Agrees),
        count(Verdict::Disagrees),
        count(Verdict::Inconclusive),
        count(Verdict::NotAttempted)
    );
    for f in judged.iter().filter(|f| f.verdict == Verdict::Disagrees) {
        println!("  Fig {} disagrees: {}", f.id, f.title);
    }
    let broken: Vec<_> = failed
        .iter()
        .filter(|r| r.error.as_deref().is_some_and(|e| e.starts_with("scene:")))
        .collect();
    for r in &broken {
        eprintln!(
            "validate: run {} cannot be built: {}",
            r.key,
            r.error.as_deref().unwrap_or("")
        );
    }
    let fail = match size {
        Size::Smoke => !broken.is_empty(),
        _ => {
            !broken.is_empty()
                || count(Verdict::Disagrees) > 0
                || (a.strict && count(Verdict::Inconclusive) > 0)
        }
    };
    if fail {
        std::process::exit(1);
    }
    Ok(())
}

/// `--export-sweep DIR`: the first round's runs of `figs` that the store does not hold, as a
/// sweep folder.
fn export(
    a: &Args,
    figs: &[&tamis_validate::FigureSpec],
    mode: &Mode,
    dir: &Path,
) -> Result<(), String> {
    let store = a
        .store
        .as_ref()
        .map(Store::open)
        .transpose()
        .map_err(|e| e.to_string())?;
    let mut specs = Vec::new();
    let mut held = 0usize;
    for f in figs {
        for s in (f.plan)(mode).runs() {
            if store.as_ref().is_some_and(|st| st.load(&s.key()).is_some()) {
                held += 1;
            } else {
                specs.push(s.clone());
            }
        }
    }
    let limits = tamis_cli::sweep::SweepLimits {
        time: a.task_time.clone(),
        mem: a.task_mem.clone(),
        max_parallel: None,
        partition: None,
    };
    let r = tamis_cli::sweep::export_runs(dir, &specs, &limits).map_err(|e| e.to_string())?;
    println!(
        "validate: {} figures, mode {}, {} seed(s) per point: {} distinct runs exported to {} \
         ({} already in the store){}",
        figs.len(),
        mode.size.word(),
        mode.seeds,
        r.runs,
        r.dir.display(),
        held,
        if r.unchanged {
            "; the folder already held this export"
        } else {
            ""
        }
    );
    println!(
        "next: `tamis sweep slurm {0} --submit` (or `tamis sweep run {0} --local --jobs N`, or \
         `tamis sweep parallel {0}`), then `cargo xtask validate --{1} --store {0}/store --resume`",
        r.dir.display(),
        mode.size.word()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(a: &[&str]) -> Args {
        Args::try_parse_from(std::iter::once("validate").chain(a.iter().copied()))
            .expect("valid arguments")
    }

    #[test]
    fn partial_runs_write_beside_the_committed_report_never_over_it() {
        let root = Path::new("ws");
        let committed = root.join("docs/validation");
        assert_eq!(out_dir(root, &args(&[])), committed);
        assert_eq!(out_dir(root, &args(&["--full"])), committed);
        for a in [&["--only", "3.2"][..], &["--smoke"][..]] {
            let partial = out_dir(root, &args(a));
            assert_ne!(partial, committed);
            assert!(
                !partial.starts_with(root.join("docs")),
                "{}",
                partial.display()
            );
        }
        assert_eq!(args(&["--smoke"]).size(), Size::Smoke);
        assert_eq!(args(&[]).size(), Size::Quick);
    }
}
