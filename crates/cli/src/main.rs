//! `tamis`: run percolation scenes from the command line, in the conventions of LAMMPS,
//! LIGGGHTS and MercuryDPM: an input file, an output folder, restart from checkpoints.
//!
//! ```text
//! tamis run [SCENE.toml] [--set key=value]... [--out DIR] [--threads N]
//! tamis scene default|check SCENE.toml|show SCENE.toml
//! tamis resume DIR
//! tamis convert INPUT OUTPUT
//! tamis plot DIR
//! ```
//!
//! Every error goes to stderr as one `error: …` message and the command exits with status 1
//! (2 for a malformed command line, 130 after an interrupt); `--help` exits 0.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use tamis_cli::run::{ProgressMode, RunRequest};
use tamis_cli::{CliError, convert, run, scene_cmd};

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
    }
}
