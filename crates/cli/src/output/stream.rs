//! A streaming CSV file: a header, then rows appended through a buffer, with its byte length
//! tracked so that a checkpoint can record it and a resumed run cut the file back to it.

use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::OutputError;

/// Where a streaming file stood at a flush: its length and its rows (header excluded).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct StreamState {
    /// Length of the file, bytes.
    pub bytes: u64,
    /// Data rows written.
    pub rows: u64,
}

/// One CSV file being written.
#[derive(Debug)]
pub(crate) struct CsvStream {
    path: PathBuf,
    out: BufWriter<File>,
    bytes: u64,
    rows: u64,
    line: String,
}

impl CsvStream {
    /// Creates (or truncates) `path` and writes `header` as its first line.
    pub(crate) fn create(path: PathBuf, header: &str) -> Result<Self, OutputError> {
        let file = File::create(&path).map_err(|e| OutputError::io(&path, "create", e))?;
        let mut s = Self {
            path,
            out: BufWriter::new(file),
            bytes: 0,
            rows: 0,
            line: String::new(),
        };
        s.write_line(header)?;
        s.rows = 0;
        Ok(s)
    }

    /// Opens `path` to continue after `state`: checks its header, cuts it to `state.bytes`
    /// (dropping rows written after the checkpoint) and appends from there.
    pub(crate) fn reopen(
        path: PathBuf,
        header: &str,
        state: &StreamState,
    ) -> Result<Self, OutputError> {
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .open(&path)
            .map_err(|e| OutputError::io(&path, "open to continue", e))?;
        let actual = file
            .metadata()
            .map_err(|e| OutputError::io(&path, "read the length of", e))?
            .len();
        if actual < state.bytes {
            return Err(OutputError::Shorter {
                path,
                recorded: state.bytes,
                actual,
            });
        }
        let mut first = String::new();
        BufReader::new(&file)
            .take(header.len() as u64 + 2)
            .read_line(&mut first)
            .map_err(|e| OutputError::io(&path, "read", e))?;
        if first.trim_end_matches(['\n', '\r']) != header {
            return Err(OutputError::malformed(
                &path,
                format!("first line is {first:?}, expected the header {header:?}"),
            ));
        }
        if (header.len() as u64 + 1) > state.bytes {
            return Err(OutputError::malformed(
                &path,
                format!(
                    "the recorded length {} is shorter than the header",
                    state.bytes
                ),
            ));
        }
        file.set_len(state.bytes)
            .map_err(|e| OutputError::io(&path, "cut back to its checkpoint length", e))?;
        let mut file = file;
        file.seek(SeekFrom::End(0))
            .map_err(|e| OutputError::io(&path, "seek to the end of", e))?;
        Ok(Self {
            path,
            out: BufWriter::new(file),
            bytes: state.bytes,
            rows: state.rows,
            line: String::new(),
        })
    }

    /// Appends one row built by `f` into the line buffer (no newline: added here).
    pub(crate) fn row(
        &mut self,
        f: impl FnOnce(&mut String) -> std::fmt::Result,
    ) -> Result<(), OutputError> {
        let mut line = std::mem::take(&mut self.line);
        line.clear();
        // Formatting numbers into a String cannot fail.
        let _ = f(&mut line);
        let r = self.write_line(&line);
        self.line = line;
        r
    }

    fn write_line(&mut self, line: &str) -> Result<(), OutputError> {
        self.out
            .write_all(line.as_bytes())
            .and_then(|()| self.out.write_all(b"\n"))
            .map_err(|e| OutputError::io(&self.path, "write", e))?;
        self.bytes += line.len() as u64 + 1;
        self.rows += 1;
        Ok(())
    }

    /// Flushes the buffer and syncs the data to the disk (a checkpoint records the length, so
    /// that length must be on the disk too).
    pub(crate) fn flush(&mut self) -> Result<StreamState, OutputError> {
        self.out
            .flush()
            .map_err(|e| OutputError::io(&self.path, "flush", e))?;
        self.out
            .get_ref()
            .sync_data()
            .map_err(|e| OutputError::io(&self.path, "sync", e))?;
        Ok(self.state())
    }

    /// The length and rows so far (buffered bytes included).
    pub(crate) fn state(&self) -> StreamState {
        StreamState {
            bytes: self.bytes,
            rows: self.rows,
        }
    }
}
