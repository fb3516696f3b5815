//! `exits.csv`, `passages.csv` and `trapped.csv`: one row per record, streamed as the engine
//! reports them.

use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};
use tamis_core::Observer;
use tamis_core::observe::{ExitRecord, PassageRecord, TrappedRecord};

use super::stream::{CsvStream, StreamState};
use super::{Num, OutputError};

/// File name of the exits.
pub const EXITS: &str = "exits.csv";
/// File name of the first passages.
pub const PASSAGES: &str = "passages.csv";
/// File name of the trapped particles.
pub const TRAPPED: &str = "trapped.csv";
/// Header of `exits.csv`: particle id, exit time (s), lateral position at exit (m, unwrapped).
pub const EXITS_HEADER: &str = "id,t_s,x_m,y_m";
/// Header of `passages.csv`: particle id, time of the first downward crossing of H_init (s).
pub const PASSAGES_HEADER: &str = "id,t_s";
/// Header of `trapped.csv`: particle id, rest position (m, unwrapped), at rest since (s).
pub const TRAPPED_HEADER: &str = "id,x_m,y_m,z_m,since_s";

/// Where the three record files stood at a flush.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct RecordState {
    /// `exits.csv`.
    pub exits: StreamState,
    /// `passages.csv`.
    pub passages: StreamState,
    /// `trapped.csv`.
    pub trapped: StreamState,
}

/// An [`Observer`] that streams exits, first passages and trapped particles to their CSV
/// files. The hooks cannot return an error, so the first write error is kept and returned by
/// the next [`RecordWriter::flush`] (or seen through [`RecordWriter::error`]); nothing more is
/// written after it.
#[derive(Debug)]
pub struct RecordWriter {
    exits: CsvStream,
    passages: CsvStream,
    trapped: CsvStream,
    failed: Option<OutputError>,
}

impl RecordWriter {
    /// Creates the three files in `dir` with their headers.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file that cannot be created.
    pub fn create(dir: &Path) -> Result<Self, OutputError> {
        Ok(Self {
            exits: CsvStream::create(dir.join(EXITS), EXITS_HEADER)?,
            passages: CsvStream::create(dir.join(PASSAGES), PASSAGES_HEADER)?,
            trapped: CsvStream::create(dir.join(TRAPPED), TRAPPED_HEADER)?,
            failed: None,
        })
    }

    /// Reopens the three files of `dir` at `state` (rows written after it are dropped).
    ///
    /// # Errors
    /// [`OutputError::Shorter`], [`OutputError::Malformed`] or [`OutputError::Io`] naming the
    /// file.
    pub fn reopen(dir: &Path, state: &RecordState) -> Result<Self, OutputError> {
        Ok(Self {
            exits: CsvStream::reopen(dir.join(EXITS), EXITS_HEADER, &state.exits)?,
            passages: CsvStream::reopen(dir.join(PASSAGES), PASSAGES_HEADER, &state.passages)?,
            trapped: CsvStream::reopen(dir.join(TRAPPED), TRAPPED_HEADER, &state.trapped)?,
            failed: None,
        })
    }

    /// The first write error met by a hook, if any.
    pub fn error(&self) -> Option<&OutputError> {
        self.failed.as_ref()
    }

    /// Flushes the three files to the disk.
    ///
    /// # Errors
    /// The first error a hook met (once), or [`OutputError::Io`] naming the file that cannot
    /// be flushed.
    pub fn flush(&mut self) -> Result<RecordState, OutputError> {
        if let Some(e) = self.failed.take() {
            return Err(e);
        }
        Ok(RecordState {
            exits: self.exits.flush()?,
            passages: self.passages.flush()?,
            trapped: self.trapped.flush()?,
        })
    }

    fn keep(&mut self, r: Result<(), OutputError>) {
        if let Err(e) = r
            && self.failed.is_none()
        {
            self.failed = Some(e);
        }
    }
}

impl Observer for RecordWriter {
    fn passage(&mut self, r: &PassageRecord) {
        if self.failed.is_none() {
            let res = self.passages.row(|l| write!(l, "{},{}", r.id, Num(r.time)));
            self.keep(res);
        }
    }

    fn exit(&mut self, r: &ExitRecord) {
        if self.failed.is_none() {
            let res = self
                .exits
                .row(|l| write!(l, "{},{},{},{}", r.id, Num(r.time), Num(r.x), Num(r.y)));
            self.keep(res);
        }
    }

    fn trapped(&mut self, r: &TrappedRecord) {
        if self.failed.is_none() {
            let p = r.position;
            let res = self.trapped.row(|l| {
                write!(
                    l,
                    "{},{},{},{},{}",
                    r.id,
                    Num(p.x),
                    Num(p.y),
                    Num(p.z),
                    Num(r.since)
                )
            });
            self.keep(res);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_write_error_is_kept_and_returned_by_flush() {
        let dir = tempfile::tempdir().unwrap();
        let mut w = RecordWriter::create(dir.path()).unwrap();
        w.failed = Some(OutputError::malformed(Path::new("x"), "boom"));
        w.exit(&ExitRecord {
            id: 1,
            time: 1.0,
            x: 0.0,
            y: 0.0,
        });
        let e = w.flush().unwrap_err();
        assert!(e.to_string().contains("boom"), "{e}");
        // Nothing was written after the error.
        let s = w.flush().unwrap();
        assert_eq!(s.exits.rows, 0);
    }
}
