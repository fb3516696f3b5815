//! The `tamis` command's library: the output folder a run writes (CSV records, ParaView
//! snapshots, checkpoints), the plots of a finished run, the run loop behind `tamis run`
//! and `tamis resume`, and the parameter sweeps of `tamis sweep` (on this machine, a Slurm
//! job array or GNU parallel). The binary (`src/main.rs`) is a thin clap front end over it;
//! every piece is usable from Rust as well.

pub mod convert;
pub mod error;
pub mod info;
pub mod output;
pub mod plot;
pub mod progress;
pub mod run;
pub mod scene_cmd;
pub mod svg;
pub mod sweep;

pub use error::CliError;

/// The tamis version and the commit it was built from (`unknown` outside a git checkout).
pub fn provenance() -> (&'static str, &'static str) {
    (env!("CARGO_PKG_VERSION"), env!("TAMIS_GIT_COMMIT"))
}

/// `tamis plot DIR`: writes the run's figures and returns one line per figure (or per figure
/// skipped, and why).
///
/// # Errors
/// [`CliError::Plot`] naming the file and line that could not be read.
pub fn plot_cmd(dir: &std::path::Path) -> Result<Vec<String>, CliError> {
    let r = plot::plot_run_report(dir)?;
    let mut lines: Vec<String> = r
        .written
        .iter()
        .map(|p| format!("wrote {}", p.display()))
        .collect();
    lines.extend(r.notes.iter().map(|n| format!("note: {n}")));
    Ok(lines)
}
