//! `tamis`: run percolation scenes from the command line, in the conventions of LAMMPS,
//! LIGGGHTS and MercuryDPM: an input file, an output folder, restart from checkpoints.
//!
//! ```text
//! tamis run [SCENE.toml] [--set key=value]... [--out DIR] [--threads N]
//! tamis scene default|check SCENE.toml|show SCENE.toml
//! tamis resume DIR
//! tamis convert INPUT OUTPUT
//! tamis plot DIR
//! tamis sweep plan SWEEP.toml --out DIR [--force]
//! tamis sweep run DIR --local [--jobs N]
//! tamis sweep slurm DIR [--submit] [--wait]
//! tamis sweep parallel DIR [--jobs N]
//! tamis sweep task DIR [--index I]
//! tamis sweep status DIR
//! tamis sweep collect DIR [--plot FIELD:KEY]...
//! ```
//!
//! Every error goes to stderr as one `error: …` message and the command exits with status 1
//! (2 for a malformed command line, 130 after an interrupt); `--help` exits 0.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use tamis_cli::run::{ProgressMode, RunRequest};
use tamis_cli::{CliError, convert, run, scene_cmd, sweep};

/// Granular flows through porous media: small grains percolating under gravity through a fixed
/// packing of larger spheres (Lominé 2007).
#[derive(Debug, Parser)]
#[command(name = "tamis", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// A scene file with overrides.
#[derive(Debug, Args)]
struct SceneArgs {
    /// Scene file (TOML); none = the thesis default scene (`tamis scene default` prints it).
    scene: Option<PathBuf>,
    /// Override one key of the scene, e.g. `--set contact.e_pg=0.6` or `--set engine=event`;
    /// repeatable, applied in order after the file.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a scene to its stop rule, writing the output folder (CSV records, ParaView
    /// snapshots, checkpoints, summary.json).
    Run {
        #[command(flatten)]
        scene: SceneArgs,
        /// Output folder (created; must not hold another run unless --force).
        #[arg(long, short, default_value = "tamis-run")]
        out: PathBuf,
        /// Force-loop threads (overrides the scene's `threads`; results do not depend on it).
        #[arg(long)]
        threads: Option<usize>,
        /// Replace a run already in the output folder.
        #[arg(long)]
        force: bool,
        /// Progress on stderr: a bar on a terminal, plain lines otherwise (`auto`), or always
        /// `lines`, or `off`.
        #[arg(long, value_enum, default_value_t = ProgressMode::Auto)]
        progress: ProgressMode,
    },
    /// Write, check or show a scene file.
    #[command(subcommand)]
    Scene(SceneCommand),
    /// Continue a run from the newest checkpoint in its folder; the result equals the
    /// uninterrupted run bit for bit.
    Resume {
        /// The run's output folder (the run continues with the thread count it was started
        /// with, which its checkpoint holds).
        dir: PathBuf,
        /// Progress on stderr (as for `run`).
        #[arg(long, value_enum, default_value_t = ProgressMode::Auto)]
        progress: ProgressMode,
    },
    /// Convert between a scene's initial state and files: a scene or a LAMMPS/LIGGGHTS data
    /// file in; a data file (.data), CSV (.csv), ParaView (.vtu) or scene file (.toml) out.
    Convert {
        /// Input: a scene file (.toml; its bed and blobs are built) or a data file (.data).
        input: PathBuf,
        /// Output, its kind from the extension: .data, .csv, .vtu or .toml (a data-file input
        /// only: a scene whose bed is that file).
        output: PathBuf,
        /// Atom type of the frozen bed in data files.
        #[arg(long, default_value_t = 2)]
        frozen_type: u32,
        /// Override one key of a scene input (as for `run`).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Plot a run's figures as SVG into DIR/plots/.
    Plot {
        /// The run's output folder.
        dir: PathBuf,
    },
    /// Parameter sweeps: plan the runs of a sweep file into a folder, run them on this
    /// machine, a Slurm job array or GNU parallel, and collect them into one table
    /// (docs/cluster.md).
    #[command(subcommand)]
    Sweep(SweepCommand),
}

#[derive(Debug, Subcommand)]
enum SweepCommand {
    /// Expand a sweep file (a base scene, swept scene keys, seeds, executor limits) into one
    /// resolved scene per run, named by its content hash, and DIR/manifest.csv; every run is
    /// checked first. Planning the same sweep again changes nothing.
    Plan {
        /// The sweep file (TOML; docs/cluster.md describes it).
        sweep: PathBuf,
        /// The sweep folder.
        #[arg(long, short)]
        out: PathBuf,
        /// Replace another plan in the folder (finished runs the new plan shares are kept).
        #[arg(long)]
        force: bool,
    },
    /// Run every unfinished task on this machine, N at a time, each as a child process.
    Run {
        /// The sweep folder.
        dir: PathBuf,
        /// Run on this machine (a cluster runs the tasks through `sweep slurm` or
        /// `sweep parallel`).
        #[arg(long, required = true)]
        local: bool,
        /// Tasks at once (default: one per core).
        #[arg(long, short)]
        jobs: Option<usize>,
    },
    /// Write DIR/job.sbatch, a Slurm job array of one single-core task per run, and submit
    /// it when asked.
    Slurm {
        /// The sweep folder.
        dir: PathBuf,
        /// Submit it with sbatch.
        #[arg(long)]
        submit: bool,
        /// Submit it with `sbatch --wait`: return when every task has ended.
        #[arg(long)]
        wait: bool,
    },
    /// Write DIR/jobs.txt and DIR/parallel.sh, the GNU parallel command that runs them
    /// (with a joblog and --resume-failed), and print the command.
    Parallel {
        /// The sweep folder.
        dir: PathBuf,
        /// Jobs at once (default: GNU parallel's, one per core).
        #[arg(long, short)]
        jobs: Option<usize>,
    },
    /// Run one manifest line: skipped if finished, resumed from its last checkpoint if an
    /// earlier attempt left one.
    Task {
        /// The sweep folder.
        dir: PathBuf,
        /// The manifest line, from 0 (default: $SLURM_ARRAY_TASK_ID).
        #[arg(long)]
        index: Option<usize>,
    },
    /// Count the done, running, failed and missing runs, with the failed runs' errors.
    Status {
        /// The sweep folder.
        dir: PathBuf,
    },
    /// Gather the finished runs into DIR/results.csv, DIR/points.csv (means and standard
    /// errors over seeds) and SVG plots in DIR/plots/.
    Collect {
        /// The sweep folder.
        dir: PathBuf,
        /// Plot a summary field against a swept key, e.g. `mean_transit_time_s:contact.e_pg`;
        /// repeatable (default: mean_transit_time_s against every numeric swept key).
        #[arg(long = "plot", value_name = "FIELD:KEY")]
        plot: Vec<String>,
    },
}

#[derive(Debug, Subcommand)]
enum SceneCommand {
    /// Print the thesis default scene with every key, commented with units, allowed values
    /// and the thesis section each comes from.
    Default {
        /// Write it to this file instead of stdout.
        #[arg(long, short)]
        out: Option<PathBuf>,
    },
    /// Check a scene without running it: resolved values, cost estimates and warnings.
    Check(SceneArgs),
    /// Print a scene fully resolved (every key, defaults filled in).
    Show(SceneArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match dispatch(cli.command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

fn dispatch(command: Command) -> Result<ExitCode, CliError> {
    match command {
        Command::Run {
            scene,
            out,
            threads,
            force,
            progress,
        } => {
            let req = RunRequest {
                scene: scene.scene,
                set: scene.set,
                out,
                threads,
                force,
                progress,
                interrupt: tamis_cli::run::install_interrupt()?,
            };
            run::report(run::run(req)?)
        }
        Command::Resume { dir, progress } => {
            let interrupt = tamis_cli::run::install_interrupt()?;
            run::report(run::resume(&dir, progress, interrupt)?)
        }
        Command::Scene(SceneCommand::Default { out }) => {
            scene_cmd::default(out.as_deref())?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Scene(SceneCommand::Check(a)) => {
            scene_cmd::check(a.scene.as_deref(), &a.set)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Scene(SceneCommand::Show(a)) => {
            scene_cmd::show(a.scene.as_deref(), &a.set)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Convert {
            input,
            output,
            frozen_type,
            set,
        } => {
            let msg = convert::convert(&input, &output, frozen_type, &set)?;
            eprintln!("{msg}");
            Ok(ExitCode::SUCCESS)
        }
        Command::Plot { dir } => {
            for line in tamis_cli::plot_cmd(&dir)? {
                println!("{line}");
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Sweep(c) => sweep_cmd(c),
    }
}

fn sweep_cmd(command: SweepCommand) -> Result<ExitCode, CliError> {
    match command {
        SweepCommand::Plan {
            sweep: file,
            out,
            force,
        } => {
            let r = sweep::plan(&file, &out, force)?;
            for w in &r.warnings {
                eprintln!("warning: {w}");
            }
            if r.unchanged {
                println!(
                    "{}: the same plan is already there ({} runs); nothing changed",
                    out.display(),
                    r.runs
                );
            } else {
                println!(
                    "planned {} runs ({} combinations × seeds) into {}; run them with `tamis sweep run {} --local`, `tamis sweep slurm {} --submit` or `tamis sweep parallel {}`",
                    r.runs,
                    r.combinations,
                    out.display(),
                    out.display(),
                    out.display(),
                    out.display()
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        SweepCommand::Run {
            dir,
            local: _,
            jobs,
        } => {
            let jobs = jobs.unwrap_or_else(|| {
                std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
            });
            let interrupt = tamis_cli::run::install_interrupt()?;
            let r = sweep::run_local(&dir, jobs, &interrupt)?;
            println!(
                "{} runs: {} started, {} already done, {} failed",
                r.total,
                r.started,
                r.skipped,
                r.failed.len()
            );
            for (i, id, m) in &r.failed {
                eprintln!("failed {i} {id}: {m}");
            }
            if r.interrupted {
                eprintln!(
                    "interrupted: run `tamis sweep run {} --local` again to finish (interrupted runs resume from their checkpoints)",
                    dir.display()
                );
                return Ok(ExitCode::from(130));
            }
            if r.failed.is_empty() {
                Ok(ExitCode::SUCCESS)
            } else {
                Err(CliError::Refused(format!(
                    "{} of {} tasks failed (listed above; logs in {}); fix the cause and run `tamis sweep run {} --local` again: only the runs not done run",
                    r.failed.len(),
                    r.started,
                    dir.join("logs").display(),
                    dir.display()
                )))
            }
        }
        SweepCommand::Slurm { dir, submit, wait } => {
            let job = sweep::write_sbatch(&dir)?;
            println!("wrote {}", job.display());
            if submit || wait {
                let out = sweep::submit_sbatch(&job, &dir, wait)?;
                println!("{out}");
            } else {
                println!("submit it with `sbatch {}`", job.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        SweepCommand::Parallel { dir, jobs } => {
            let (script, command) = sweep::write_parallel(&dir, jobs)?;
            println!(
                "wrote {} and {}",
                dir.join("jobs.txt").display(),
                script.display()
            );
            println!("{command}");
            Ok(ExitCode::SUCCESS)
        }
        SweepCommand::Task { dir, index } => match sweep::task(&dir, index)? {
            sweep::TaskOutcome::Skipped { id } => {
                println!("run {id}: already done, skipped");
                Ok(ExitCode::SUCCESS)
            }
            sweep::TaskOutcome::Done { id, resumed } => {
                let how = if resumed {
                    " (resumed from its checkpoint)"
                } else {
                    ""
                };
                println!("run {id}: done{how}");
                Ok(ExitCode::SUCCESS)
            }
            sweep::TaskOutcome::Interrupted { id } => {
                eprintln!("run {id}: interrupted after a checkpoint; the next task resumes it");
                Ok(ExitCode::from(130))
            }
        },
        SweepCommand::Status { dir } => {
            for line in sweep::status(&dir)?.lines() {
                println!("{line}");
            }
            Ok(ExitCode::SUCCESS)
        }
        SweepCommand::Collect { dir, plot } => {
            let r = sweep::collect(&dir, &plot)?;
            for p in [&r.results, &r.points, &r.timings]
                .into_iter()
                .chain(&r.plots)
            {
                println!("wrote {}", p.display());
            }
            for n in &r.notes {
                println!("note: {n}");
            }
            for (i, id, why) in &r.not_done {
                eprintln!("not done {i} {id}: {why}");
            }
            println!(
                "{} of {} runs collected{}",
                r.total - r.not_done.len(),
                r.total,
                if r.not_done.is_empty() {
                    String::new()
                } else {
                    format!(
                        "; {} not done (listed above, rows with their status in results.csv)",
                        r.not_done.len()
                    )
                }
            );
            Ok(ExitCode::SUCCESS)
        }
    }
}
