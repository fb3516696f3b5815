//! `energy.csv`: the energy balance of the mobile particles at the `energy_interval` cadence
//! (soft engine).

use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};
use tamis_core::SampleClock;

use super::stream::{CsvStream, StreamState};
use super::{Num, OutputError};

/// File name.
pub const ENERGY: &str = "energy.csv";
/// Header: time (s), then energies in J.
pub const ENERGY_HEADER: &str = "t_s,kinetic_j,potential_j,elastic_normal_j,elastic_tangential_j,dissipated_normal_j,dissipated_tangential_j,exited_j,total_j";

/// One row of `energy.csv` (a plain copy of the engine's energy diagnostic, so this module does
/// not depend on its exact type). Energies in J.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct EnergyRow {
    /// Time, s.
    pub time: f64,
    /// Kinetic energy, translation + rotation, J.
    pub kinetic: f64,
    /// Gravitational potential energy, J.
    pub potential: f64,
    /// Elastic energy stored in the normal springs, J.
    pub elastic_normal: f64,
    /// Elastic energy stored in the tangential springs, J.
    pub elastic_tangential: f64,
    /// Energy dissipated so far in normal contacts (cumulative), J.
    pub dissipated_normal: f64,
    /// Energy dissipated so far in tangential contacts: friction and damping (cumulative), J.
    pub dissipated_tangential: f64,
    /// Kinetic + potential energy carried out of the box by the particles exited so far
    /// (cumulative), J.
    pub exited: f64,
}

impl EnergyRow {
    /// The balance: kinetic + potential + stored elastic + dissipated + carried out by exits,
    /// J: constant when every loss is counted, up to the integrator's error (the check of the
    /// contact laws' energy accounting).
    pub fn total(&self) -> f64 {
        self.kinetic
            + self.potential
            + self.elastic_normal
            + self.elastic_tangential
            + self.dissipated_normal
            + self.dissipated_tangential
            + self.exited
    }
}

/// Where `energy.csv` and its cadence stood at a flush.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EnergyState {
    /// The file.
    pub stream: StreamState,
    /// The cadence.
    pub clock: SampleClock,
}

/// Streams energy rows to `energy.csv` and keeps their cadence.
#[derive(Debug)]
pub struct EnergyWriter {
    stream: CsvStream,
    clock: SampleClock,
}

impl EnergyWriter {
    /// Creates `dir/energy.csv` with its header; rows are due from `t0` every `interval` s.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file.
    pub fn create(dir: &Path, t0: f64, interval: f64) -> Result<Self, OutputError> {
        Ok(Self {
            stream: CsvStream::create(dir.join(ENERGY), ENERGY_HEADER)?,
            clock: SampleClock::new(t0, interval),
        })
    }

    /// Reopens `dir/energy.csv` at `state`.
    ///
    /// # Errors
    /// [`OutputError::Shorter`], [`OutputError::Malformed`] or [`OutputError::Io`] naming the
    /// file.
    pub fn reopen(dir: &Path, state: &EnergyState) -> Result<Self, OutputError> {
        Ok(Self {
            stream: CsvStream::reopen(dir.join(ENERGY), ENERGY_HEADER, &state.stream)?,
            clock: state.clock,
        })
    }

    /// Time of the next row, s.
    pub fn next_due(&self) -> f64 {
        self.clock.next()
    }

    /// Writes a row and moves the cadence past its time.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file.
    pub fn push(&mut self, r: &EnergyRow) -> Result<(), OutputError> {
        self.stream.row(|l| {
            write!(
                l,
                "{},{},{},{},{},{},{},{},{}",
                Num(r.time),
                Num(r.kinetic),
                Num(r.potential),
                Num(r.elastic_normal),
                Num(r.elastic_tangential),
                Num(r.dissipated_normal),
                Num(r.dissipated_tangential),
                Num(r.exited),
                Num(r.total())
            )
        })?;
        self.clock.advance(r.time);
        Ok(())
    }

    /// Flushes the file to the disk.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file.
    pub fn flush(&mut self) -> Result<EnergyState, OutputError> {
        Ok(EnergyState {
            stream: self.stream.flush()?,
            clock: self.clock,
        })
    }
}
