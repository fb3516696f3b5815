//! `moments.csv`: the moment samples of the particles still moving in the bed (thesis
//! (4.3)–(4.4)), one row per sample.
//!
//! The rows are the engine's own [`MomentSample`]s (its standard recorder samples at
//! `observers.sample_interval`): [`MomentWriter::sync`] writes those not written yet, so the
//! file holds exactly `Observations::samples`, and a second clock that could drift from the
//! engine's is never needed.

use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};
use tamis_core::observe::MomentSample;

use super::stream::{CsvStream, StreamState};
use super::{Num, OutputError};

/// File name.
pub const MOMENTS: &str = "moments.csv";
/// Header: time (s), particles included, mean position (m), vertical variance ⟨Δz²⟩ (m²),
/// planar variance ⟨ΔR²⟩ (m²).
pub const MOMENTS_HEADER: &str = "t_s,inside,mean_x_m,mean_y_m,mean_z_m,var_z_m2,var_r_m2";

/// Where `moments.csv` stood at a flush (its rows are the samples written).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct MomentState {
    /// The file.
    pub stream: StreamState,
}

/// Streams moment samples to `moments.csv`.
#[derive(Debug)]
pub struct MomentWriter {
    stream: CsvStream,
}

impl MomentWriter {
    /// Creates `dir/moments.csv` with its header.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file.
    pub fn create(dir: &Path) -> Result<Self, OutputError> {
        Ok(Self {
            stream: CsvStream::create(dir.join(MOMENTS), MOMENTS_HEADER)?,
        })
    }

    /// Reopens `dir/moments.csv` at `state`.
    ///
    /// # Errors
    /// [`OutputError::Shorter`], [`OutputError::Malformed`] or [`OutputError::Io`] naming the
    /// file.
    pub fn reopen(dir: &Path, state: &MomentState) -> Result<Self, OutputError> {
        Ok(Self {
            stream: CsvStream::reopen(dir.join(MOMENTS), MOMENTS_HEADER, &state.stream)?,
        })
    }

    /// Samples written so far.
    pub fn written(&self) -> usize {
        self.stream.state().rows as usize
    }

    /// Writes one sample.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file.
    pub fn push(&mut self, s: &MomentSample) -> Result<(), OutputError> {
        self.stream.row(|l| {
            write!(
                l,
                "{},{},{},{},{},{},{}",
                Num(s.time),
                s.count,
                Num(s.mean.x),
                Num(s.mean.y),
                Num(s.mean.z),
                Num(s.var_z),
                Num(s.var_r)
            )
        })
    }

    /// Writes the samples of `all` past the ones already written (`all` is the engine's whole
    /// list of samples, which only grows).
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file.
    pub fn sync(&mut self, all: &[MomentSample]) -> Result<(), OutputError> {
        for s in all.iter().skip(self.written()) {
            self.push(s)?;
        }
        Ok(())
    }

    /// Flushes the file to the disk.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file.
    pub fn flush(&mut self) -> Result<MomentState, OutputError> {
        Ok(MomentState {
            stream: self.stream.flush()?,
        })
    }
}
