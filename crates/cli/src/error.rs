//! The command's errors: each says what went wrong, where (file, line, key) and how to fix it.

use std::path::PathBuf;

use thiserror::Error;

/// Why a `tamis` command failed.
#[derive(Debug, Error)]
pub enum CliError {
    /// A scene file (or a `--set` override) was refused; the message has the file, line and
    /// column, the key, the value and the bound.
    #[error("{0}")]
    Scene(String),
    /// A file or folder could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The path as given.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The run failed in its engine.
    #[error(transparent)]
    Run(#[from] tamis::percolation::RunError),
    /// The soft engine refused a checkpoint or a setting.
    #[error("soft engine: {0}")]
    Soft(#[from] tamis_soft::SoftError),
    /// A data file could not be used.
    #[error(transparent)]
    Data(#[from] tamis::io::lammps::LammpsError),
    /// The output folder could not be written or read back.
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    /// A run folder could not be plotted.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// A run folder's `run.json` could not be written or read.
    #[error(transparent)]
    Info(#[from] crate::info::InfoError),
    /// A command-line request that cannot work on its input (a conversion that does not
    /// exist, `--set` where there is no scene), with what to do instead; exit status 2.
    #[error("{0}")]
    Usage(String),
    /// What a folder or file holds does not allow the command (no checkpoint to resume from,
    /// a complete run, a record that could not be written), with what to do instead.
    #[error("{0}")]
    Refused(String),
}

impl CliError {
    /// The process exit status for this error: 2 for a command-line mistake, else 1.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Usage(_) => 2,
            _ => 1,
        }
    }

    /// An [`CliError::Io`] for `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        CliError::Io {
            path: path.into(),
            source,
        }
    }
}
