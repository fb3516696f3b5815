//! SVG figures of a finished run (`tamis plot DIR`): [`plot_run`] reads the run folder
//! ([`RunData::read`]) and writes into `DIR/plots/`:
//!
//! - `exits.svg`: the cumulative exit curve N_exit(t)/N (thesis Fig 2.8);
//! - `elution.svg`: the distribution of transit times t_exit − t_init (§4.2.2) with the
//!   ADE law (1.27) whose cumulative (1.28) is fitted to them (`tamis_analysis::elution`);
//! - `mean_z.svg`: ⟨z⟩(t) with the stationary-velocity fit (§4.2.1);
//! - `variances.svg`: ⟨Δz²⟩(t), ⟨ΔR²⟩(t) with the fits 2 D_∥ t and 4 D_⊥ t (4.5)–(4.6);
//! - `receptacle.svg`: the receptacle's grid of exit counts (§3.4.3);
//! - `energy.svg`, `energy_balance.svg`: the energy terms and the balance residual (soft
//!   engine, when `energy.csv` exists).
//!
//! A figure whose data are absent or too few is skipped with a note (see [`PlotReport`]); a
//! fit that fails leaves its figure without the fitted curve, with a note. Missing `run.json`
//! and malformed files are errors.

mod figures;
mod read;

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::info::InfoError;
use crate::svg::SvgError;

pub use read::{
    ENERGY_CSV, ENERGY_HEADER, EXITS_CSV, EXITS_HEADER, Energy, MOMENTS_CSV, MOMENTS_HEADER,
    PASSAGES_CSV, PASSAGES_HEADER, RunData, TRAPPED_CSV, TRAPPED_HEADER,
};

/// The sub-folder of a run folder the figures go to.
pub const PLOTS_DIR: &str = "plots";

/// Every figure [`plot_run`] may write into [`PLOTS_DIR`], in order. Those of a former plot
/// are removed first, so that a figure skipped now does not survive as if it were current.
pub const FIGURES: [&str; 7] = [
    "exits.svg",
    "elution.svg",
    "mean_z.svg",
    "variances.svg",
    "receptacle.svg",
    "energy.svg",
    "energy_balance.svg",
];

/// The file, in [`PLOTS_DIR`], listing the notes of the last [`plot_run`] (figures skipped
/// or drawn without their fit, and why); absent when there are none.
pub const NOTES_FILE: &str = "notes.txt";

/// Why a run folder could not be plotted.
#[derive(Debug, Error)]
pub enum PlotError {
    /// `run.json` is missing, unreadable or invalid.
    #[error(transparent)]
    Info(#[from] InfoError),
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A CSV file does not start with the expected header.
    #[error("{}: line 1: header {found:?}, expected {expected:?}", path.display())]
    Header {
        /// The file.
        path: PathBuf,
        /// The header `tamis run` writes.
        expected: String,
        /// The header found.
        found: String,
    },
    /// A malformed CSV row.
    #[error("{}: line {line}: {detail}", path.display())]
    Row {
        /// The file.
        path: PathBuf,
        /// The line in the file (the header is line 1).
        line: u64,
        /// What is wrong.
        detail: String,
    },
    /// A figure could not be drawn.
    #[error(transparent)]
    Svg(#[from] SvgError),
}

/// What [`plot_run_report`] did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlotReport {
    /// The SVG files written, in the order of the module docs, then [`NOTES_FILE`] if any.
    pub written: Vec<PathBuf>,
    /// Figures skipped or drawn without their fit, and why; fitted parameters that could not
    /// be trusted.
    pub notes: Vec<String>,
}

/// Plots the run folder `dir` into `dir/plots/` and returns the files written (the notes
/// are in `dir/plots/notes.txt`, or use [`plot_run_report`]).
///
/// # Errors
/// As [`plot_run_report`].
pub fn plot_run(dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    plot_run_report(dir).map(|r| r.written)
}

/// Plots the run folder `dir` into `dir/plots/` (the figures of the module docs) and says
/// which figures were skipped and why.
///
/// # Errors
/// [`PlotError::Info`] when `run.json` is missing or invalid, [`PlotError::Header`] or
/// [`PlotError::Row`] for a malformed CSV file (naming file and line), [`PlotError::Io`] when
/// `dir/plots` cannot be written, [`PlotError::Svg`] when the backend fails.
pub fn plot_run_report(dir: &Path) -> Result<PlotReport, PlotError> {
    let data = RunData::read(dir)?;
    let out = dir.join(PLOTS_DIR);
    std::fs::create_dir_all(&out).map_err(|source| PlotError::Io {
        path: out.clone(),
        source,
    })?;
    for name in FIGURES.iter().chain([&NOTES_FILE]) {
        remove_if_present(&out.join(name))?;
    }
    let mut report = PlotReport::default();
    for name in &data.absent {
        report.notes.push(format!(
            "{name}: absent (switched off in the scene's [outputs]?); figures that need it are skipped"
        ));
    }
    figures::draw_all(&data, &out, &mut report)?;
    if !report.notes.is_empty() {
        let notes = out.join(NOTES_FILE);
        std::fs::write(&notes, report.notes.join("\n") + "\n").map_err(|source| PlotError::Io {
            path: notes.clone(),
            source,
        })?;
        report.written.push(notes);
    }
    Ok(report)
}

/// Removes `path` unless it is already absent.
fn remove_if_present(path: &Path) -> Result<(), PlotError> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(PlotError::Io {
            path: path.to_path_buf(),
            source: e,
        }),
        _ => Ok(()),
    }
}
