//! The output folder of a run: what `tamis run --out DIR` writes, and how a resumed run picks
//! it up again.
//!
//! ```text
//! DIR/exits.csv        id,t_s,x_m,y_m                                  (records)
//! DIR/passages.csv     id,t_s                                          (records)
//! DIR/trapped.csv      id,x_m,y_m,z_m,since_s                          (records)
//! DIR/moments.csv      t_s,inside,mean_x_m,mean_y_m,mean_z_m,var_z_m2,var_r_m2
//! DIR/energy.csv       t_s,kinetic_j,…,total_j
//! DIR/particles.pvd    ParaView time collection of the snapshots
//! DIR/snapshots/particles_NNNNNN.vtu
//! DIR/bed.vtu          the fixed bed, once
//! DIR/checkpoints/checkpoint_NNNNNN.ckpt
//! ```
//!
//! [`OutputSet`] bundles the writers that the scene's [`Outputs`] switches on. Each writer can
//! report its state ([`OutputState`]: byte length of each streaming file after a flush, the
//! snapshots listed in the collection, the cadence clocks) and be reopened from a folder and
//! that state: files are cut back to the recorded lengths and later snapshots deleted, so a run
//! resumed from a checkpoint appends exactly what the uninterrupted run would have written.
//!
//! Numbers are written in the shortest form that reads back to the same `f64` (see
//! [`Num`]), so a CSV value parsed again equals the recorded value bit for bit.

pub mod checkpoint;
pub mod energy;
pub mod moments;
pub mod records;
mod stream;
pub mod vtk;

use std::fmt;
use std::fs;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use tamis::scene::Outputs;
use tamis_core::observe::{ExitRecord, MomentSample, PassageRecord, TrappedRecord};
use tamis_core::{Bed, Observer};

pub use checkpoint::{Checkpoint, CheckpointState, Checkpointer, Latest, find_latest};
pub use energy::{EnergyRow, EnergyState, EnergyWriter};
pub use moments::{MomentState, MomentWriter};
pub use records::{RecordState, RecordWriter};
pub use stream::StreamState;
pub use vtk::{
    ParticlesBack, PvdEntry, Snapshot, SnapshotState, SnapshotWriter, read_pvd, read_vtu,
};

/// What went wrong with the output folder. Every variant names the file or folder, as the path
/// was given (relative paths stay relative).
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A file-system operation failed.
    #[error("{}: cannot {what}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What was being done ("create", "write", "read", …).
        what: &'static str,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The folder already holds a run and overwriting was not asked for.
    #[error(
        "{}: the folder already holds a run ({marker} exists); choose another folder (--out) or replace it (tamis run --force)",
        path.display()
    )]
    AlreadyARun {
        /// The folder.
        path: PathBuf,
        /// The file that marks a run (`run.json` or `summary.json`).
        marker: &'static str,
    },
    /// The run would not fit on the file system.
    #[error(
        "{}: not enough free space: the run would write about {needed} bytes but only {available} bytes are free",
        path.display()
    )]
    NoSpace {
        /// The folder.
        path: PathBuf,
        /// Estimated bytes the run writes.
        needed: u64,
        /// Free bytes on the folder's file system.
        available: u64,
    },
    /// A file does not have the expected content (a malformed collection, checkpoint or state,
    /// a CSV file whose header is not the expected one).
    #[error("{}: {detail}", path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        detail: String,
    },
    /// A streaming file is shorter than the length recorded in the checkpoint it is resumed
    /// from (it was cut or replaced since).
    #[error(
        "{}: holds {actual} bytes, fewer than the {recorded} recorded in the checkpoint; the folder was changed since",
        path.display()
    )]
    Shorter {
        /// The file.
        path: PathBuf,
        /// Bytes recorded in the state.
        recorded: u64,
        /// Bytes the file holds.
        actual: u64,
    },
    /// The outputs the state was written with differ from the ones asked for now.
    #[error("{}: the checkpoint's outputs do not match the scene's: {detail}", path.display())]
    StateMismatch {
        /// The folder.
        path: PathBuf,
        /// Which output differs.
        detail: String,
    },
    /// The VTK writer or reader failed.
    #[error("{}: VTK: {detail}", path.display())]
    Vtk {
        /// The file.
        path: PathBuf,
        /// vtkio's message.
        detail: String,
    },
    /// The slices of a snapshot do not have one entry per particle.
    #[error("snapshot at t = {time} s: `{field}` has {got} entries for {particles} particles")]
    SnapshotShape {
        /// Snapshot time, s.
        time: f64,
        /// The offending field.
        field: &'static str,
        /// Its length.
        got: usize,
        /// Number of particles (length of `pos`).
        particles: usize,
    },
}

impl OutputError {
    pub(crate) fn io(path: &Path, what: &'static str, source: std::io::Error) -> Self {
        OutputError::Io {
            path: path.to_path_buf(),
            what,
            source,
        }
    }

    pub(crate) fn malformed(path: &Path, detail: impl Into<String>) -> Self {
        OutputError::Malformed {
            path: path.to_path_buf(),
            detail: detail.into(),
        }
    }
}

/// An `f64` displayed in the shortest form that parses back to the same value: plain decimals
/// for moderate magnitudes, exponent form (`1.5e-7`) otherwise — Rust's `{}` alone would spell
/// out 1e300 with 300 digits. Non-finite values print as `NaN`, `inf`, `-inf`.
#[derive(Debug, Clone, Copy)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        let a = x.abs();
        if x == 0.0 || !x.is_finite() || (1e-5..1e16).contains(&a) {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

/// Writes `bytes` to `path` atomically: into `path.tmp`, then renamed over `path`, so a reader
/// (ParaView, a resumed run) never sees a half-written file. With `sync`, the data (and the
/// rename, through the folder) reach the disk before this returns.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8], sync: bool) -> Result<(), OutputError> {
    use std::io::Write;
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let mut f = fs::File::create(&tmp).map_err(|e| OutputError::io(&tmp, "create", e))?;
    f.write_all(bytes)
        .map_err(|e| OutputError::io(&tmp, "write", e))?;
    if sync {
        f.sync_all().map_err(|e| OutputError::io(&tmp, "sync", e))?;
    }
    drop(f);
    fs::rename(&tmp, path).map_err(|e| OutputError::io(path, "rename the .tmp file to", e))?;
    if sync {
        sync_dir(path.parent().unwrap_or(Path::new(".")));
    }
    Ok(())
}

/// Makes a rename in `dir` durable. Best effort: some file systems refuse to sync a folder,
/// and the file's own data are already synced.
pub(crate) fn sync_dir(dir: &Path) {
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    if let Ok(d) = fs::File::open(dir) {
        let _ = d.sync_all();
    }
}

/// What the run will be, for the free-space estimate of [`OutputSet::open_new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunPlan {
    /// Simulated time at the start (the engine's clock), s.
    pub start_time: f64,
    /// Simulated time cap, s.
    pub time_cap: f64,
    /// Particles released.
    pub particles: usize,
    /// Bed spheres.
    pub bed_spheres: usize,
    /// Moment sample interval (`observers.sample_interval`), s.
    pub sample_interval: f64,
    /// Size of one engine checkpoint, bytes (0 when unknown or checkpoints are off).
    pub checkpoint_bytes: u64,
}

/// Bytes of one particle in a snapshot `.vtu` (measured: 11 `f64` and 2 `u32` of point data, a
/// vertex cell of 17 bytes, base64 adds a third; see `docs/outputs.md`), rounded up.
pub const VTU_BYTES_PER_PARTICLE: u64 = 160;
/// Bytes of one bed sphere in `bed.vtu`, rounded up.
pub const BED_BYTES_PER_SPHERE: u64 = 100;
/// Fixed overhead of one `.vtu` file (XML, headers), bytes, rounded up.
pub const VTU_OVERHEAD: u64 = 4096;
/// Upper bound of a CSV row of `n` numbers: 25 characters a number (the longest shortest
/// round-trip form of an `f64`, `-2.2250738585072014e-308`, has 24) and a separator.
const fn row_bytes(n: u64) -> u64 {
    25 * n
}

/// Rows of a periodic output over `[start, cap]` at `interval` (0 or non-finite: none).
fn periodic_rows(plan: &RunPlan, interval: f64) -> u64 {
    if !(interval.is_finite() && interval > 0.0) {
        return 0;
    }
    let span = (plan.time_cap - plan.start_time).max(0.0);
    let rows = (span / interval).floor() + 1.0;
    // A cap of infinity with a cadence: no bound; saturate (and the space check then fails).
    if rows.is_finite() && rows < 1e18 {
        rows as u64
    } else {
        u64::MAX / 4
    }
}

/// An upper estimate of the bytes a run writes into its folder with these outputs: snapshots ×
/// particles × [`VTU_BYTES_PER_PARTICLE`], the bed, the CSV rows (records at most one exit or
/// trap and one passage a particle, a row per sample and per energy interval), and the
/// checkpoints kept (one more while a new one is written).
pub fn estimate_bytes(outputs: &Outputs, plan: &RunPlan) -> u64 {
    let n = plan.particles as u64;
    let mut total: u64 = 4096; // headers of the CSV files, the pvd, scene.toml, run.json
    if outputs.records {
        // An exit (4 numbers) or a trap (5), and a passage (2).
        total = total.saturating_add(n.saturating_mul(row_bytes(5) + row_bytes(2)));
    }
    if outputs.moments {
        let rows = periodic_rows(plan, plan.sample_interval);
        total = total.saturating_add(rows.saturating_mul(row_bytes(7)));
    }
    let energy = periodic_rows(plan, outputs.energy_interval);
    total = total.saturating_add(energy.saturating_mul(row_bytes(8)));
    let snaps = periodic_rows(plan, outputs.vtk_interval);
    if snaps > 0 {
        let per = VTU_OVERHEAD + n.saturating_mul(VTU_BYTES_PER_PARTICLE) + 120; // + pvd line
        total = total.saturating_add(snaps.saturating_mul(per));
        total = total.saturating_add(
            VTU_OVERHEAD + (plan.bed_spheres as u64).saturating_mul(BED_BYTES_PER_SPHERE),
        );
    }
    let checkpoints_on =
        outputs.checkpoint_interval > 0.0 || outputs.checkpoint_wall_interval > 0.0;
    if checkpoints_on {
        let kept = outputs.checkpoints_kept.max(1) as u64 + 1;
        let each = plan
            .checkpoint_bytes
            .saturating_add(checkpoint::HEADER_LEN as u64 + 4096);
        total = total.saturating_add(kept.saturating_mul(each));
    }
    total
}

/// The state of every writer of an [`OutputSet`] after a flush: what a checkpoint stores so
/// that [`OutputSet::reopen`] can continue the folder exactly. `None`: that output is off.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutputState {
    /// `exits.csv`, `passages.csv`, `trapped.csv`.
    pub records: Option<RecordState>,
    /// `moments.csv`.
    pub moments: Option<MomentState>,
    /// `energy.csv`.
    pub energy: Option<EnergyState>,
    /// The snapshot series.
    pub snapshots: Option<SnapshotState>,
    /// The checkpoint rotation.
    pub checkpoints: Option<CheckpointState>,
}

impl OutputState {
    /// Parses a state from its JSON form.
    ///
    /// # Errors
    /// [`OutputError::Malformed`] naming `path` (where the JSON came from) when it does not
    /// parse.
    pub fn from_json(bytes: &[u8], path: &Path) -> Result<Self, OutputError> {
        serde_json::from_slice(bytes)
            .map_err(|e| OutputError::malformed(path, format!("output state: {e}")))
    }

    /// The JSON form.
    pub fn to_json(&self) -> Vec<u8> {
        // Only numbers, strings and options: serialisation cannot fail.
        serde_json::to_vec(self).unwrap_or_default()
    }
}

/// Names of the files that mark a folder as holding a run.
/// (`scene.toml`, `run.json`, `summary.json` and `final.data` are the run loop's.)
const RUN_MARKERS: [&str; 2] = ["run.json", "summary.json"];

/// Checks the folder for a new run and creates it: refuses a folder holding a run (its
/// `run.json` or `summary.json`) unless `overwrite`, and proves the folder writable by creating
/// and removing a probe file. With `overwrite`, the files this module owns from the earlier run
/// (snapshots, checkpoints) are removed, so none is mistaken for the new run's.
///
/// # Errors
/// [`OutputError::AlreadyARun`], or [`OutputError::Io`] naming the folder or probe file.
pub fn prepare_folder(dir: &Path, overwrite: bool) -> Result<(), OutputError> {
    if dir.exists() && !dir.is_dir() {
        return Err(OutputError::io(
            dir,
            "use as the output folder",
            std::io::Error::new(std::io::ErrorKind::NotADirectory, "it is not a folder"),
        ));
    }
    fs::create_dir_all(dir).map_err(|e| OutputError::io(dir, "create the output folder", e))?;
    for marker in RUN_MARKERS {
        if dir.join(marker).exists() && !overwrite {
            return Err(OutputError::AlreadyARun {
                path: dir.to_path_buf(),
                marker,
            });
        }
    }
    let probe = dir.join(".tamis-write-probe");
    fs::write(&probe, b"probe")
        .map_err(|e| OutputError::io(&probe, "write in the output folder", e))?;
    fs::remove_file(&probe).map_err(|e| OutputError::io(&probe, "remove", e))?;
    if overwrite {
        // Every file this module owns, so that none from the earlier run (an energy.csv when
        // the new run has energy off, say) passes for the new run's.
        for name in [
            records::EXITS,
            records::PASSAGES,
            records::TRAPPED,
            moments::MOMENTS,
            energy::ENERGY,
            vtk::PVD,
            vtk::BED,
        ] {
            let p = dir.join(name);
            match fs::remove_file(&p) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(OutputError::io(&p, "remove", e));
                }
                _ => {}
            }
        }
        vtk::remove_snapshots_from(dir, 0)?;
        checkpoint::remove_all(&dir.join(checkpoint::FOLDER))?;
    }
    Ok(())
}

/// Compares the estimate with the free space of the folder's file system.
///
/// # Errors
/// [`OutputError::NoSpace`] naming both numbers; [`OutputError::Io`] when the free space cannot
/// be read.
pub fn check_space(dir: &Path, needed: u64) -> Result<(), OutputError> {
    let available =
        fs4::available_space(dir).map_err(|e| OutputError::io(dir, "read the free space of", e))?;
    if needed > available {
        return Err(OutputError::NoSpace {
            path: dir.to_path_buf(),
            needed,
            available,
        });
    }
    Ok(())
}

/// The writers of a run's folder chosen by the scene's [`Outputs`]. It is an [`Observer`]
/// (forwarding exits, passages and trapped particles to the record CSVs), so the run loop
/// passes it to `step_with`; moments, energy rows, snapshots and checkpoints are pushed by the
/// run loop at the cadences this set keeps (`*_due`).
#[derive(Debug)]
pub struct OutputSet {
    dir: PathBuf,
    records: Option<RecordWriter>,
    moments: Option<MomentWriter>,
    energy: Option<EnergyWriter>,
    snapshots: Option<SnapshotWriter>,
    checkpoints: Option<Checkpointer>,
}

impl OutputSet {
    /// Opens the writers for a new run in `dir`: [`prepare_folder`], the space check
    /// ([`estimate_bytes`] against the free space), then every file the outputs ask for,
    /// with its header.
    ///
    /// # Errors
    /// As [`prepare_folder`] and [`check_space`]; [`OutputError::Io`] naming a file that
    /// cannot be created.
    pub fn open_new(
        dir: &Path,
        outputs: &Outputs,
        plan: &RunPlan,
        overwrite: bool,
    ) -> Result<Self, OutputError> {
        prepare_folder(dir, overwrite)?;
        check_space(dir, estimate_bytes(outputs, plan))?;
        let t0 = plan.start_time;
        Ok(Self {
            dir: dir.to_path_buf(),
            records: outputs
                .records
                .then(|| RecordWriter::create(dir))
                .transpose()?,
            moments: outputs
                .moments
                .then(|| MomentWriter::create(dir))
                .transpose()?,
            energy: (outputs.energy_interval > 0.0)
                .then(|| EnergyWriter::create(dir, t0, outputs.energy_interval))
                .transpose()?,
            snapshots: (outputs.vtk_interval > 0.0)
                .then(|| SnapshotWriter::create(dir, t0, outputs.vtk_interval))
                .transpose()?,
            checkpoints: checkpoints_on(outputs)
                .then(|| {
                    Checkpointer::create(
                        dir,
                        t0,
                        outputs.checkpoint_interval,
                        outputs.checkpoints_kept,
                    )
                })
                .transpose()?,
        })
    }

    /// Reopens the writers of `dir` at `state` (from the checkpoint a run resumes from):
    /// streaming files cut back to their recorded lengths, snapshots past the recorded ones
    /// deleted and the collection rewritten, the cadences where they were.
    ///
    /// # Errors
    /// [`OutputError::StateMismatch`] when `outputs` switches on an output the state lacks (or
    /// off one it has); [`OutputError::Shorter`], [`OutputError::Malformed`] or
    /// [`OutputError::Io`] naming the file that cannot be continued.
    pub fn reopen(dir: &Path, outputs: &Outputs, state: &OutputState) -> Result<Self, OutputError> {
        let mismatch = |what: &str, want: bool| OutputError::StateMismatch {
            path: dir.to_path_buf(),
            detail: format!(
                "{what} is {} now but was {} when the checkpoint was written",
                if want { "on" } else { "off" },
                if want { "off" } else { "on" }
            ),
        };
        fn pair<T>(want: bool, have: &Option<T>) -> Option<Option<&T>> {
            match (want, have) {
                (true, Some(s)) => Some(Some(s)),
                (false, None) => Some(None),
                _ => None,
            }
        }
        let records = pair(outputs.records, &state.records)
            .ok_or_else(|| mismatch("records", outputs.records))?;
        let moments = pair(outputs.moments, &state.moments)
            .ok_or_else(|| mismatch("moments", outputs.moments))?;
        let energy_on = outputs.energy_interval > 0.0;
        let energy = pair(energy_on, &state.energy).ok_or_else(|| mismatch("energy", energy_on))?;
        let vtk_on = outputs.vtk_interval > 0.0;
        let snapshots =
            pair(vtk_on, &state.snapshots).ok_or_else(|| mismatch("snapshots", vtk_on))?;
        let ck_on = checkpoints_on(outputs);
        let checkpoints =
            pair(ck_on, &state.checkpoints).ok_or_else(|| mismatch("checkpoints", ck_on))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            records: records.map(|s| RecordWriter::reopen(dir, s)).transpose()?,
            moments: moments.map(|s| MomentWriter::reopen(dir, s)).transpose()?,
            energy: energy.map(|s| EnergyWriter::reopen(dir, s)).transpose()?,
            snapshots: snapshots
                .map(|s| SnapshotWriter::reopen(dir, s))
                .transpose()?,
            checkpoints: checkpoints
                .map(|s| Checkpointer::reopen(dir, s, outputs.checkpoints_kept))
                .transpose()?,
        })
    }

    /// The run folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The first error a record hook met, if any (the hooks cannot return it; check it now
    /// and then so that a full disk stops the run early; [`OutputSet::flush`] returns it too).
    pub fn error(&self) -> Option<&OutputError> {
        self.records.as_ref().and_then(RecordWriter::error)
    }

    /// The record writer (`None`: records are off).
    pub fn records(&mut self) -> Option<&mut RecordWriter> {
        self.records.as_mut()
    }

    /// Writes the moment samples not written yet: pass the engine's whole
    /// `observations().samples` after each step (or whenever), the rows are the engine's own
    /// samples, bit for bit. Nothing when moments are off.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming `moments.csv`.
    pub fn sync_moments(&mut self, samples: &[MomentSample]) -> Result<(), OutputError> {
        match &mut self.moments {
            Some(m) => m.sync(samples),
            None => Ok(()),
        }
    }

    /// Time of the next energy row, s (`f64::INFINITY`: energy is off).
    pub fn energy_due(&self) -> f64 {
        self.energy
            .as_ref()
            .map_or(f64::INFINITY, EnergyWriter::next_due)
    }

    /// Writes an energy row (call when `row.time >= energy_due()`; the cadence moves past it).
    ///
    /// # Errors
    /// [`OutputError::Io`] naming `energy.csv`.
    pub fn push_energy(&mut self, row: &EnergyRow) -> Result<(), OutputError> {
        match &mut self.energy {
            Some(e) => e.push(row),
            None => Ok(()),
        }
    }

    /// Time of the next snapshot, s (`f64::INFINITY`: snapshots are off).
    pub fn snapshot_due(&self) -> f64 {
        self.snapshots
            .as_ref()
            .map_or(f64::INFINITY, SnapshotWriter::next_due)
    }

    /// Writes a snapshot and lists it in `particles.pvd` (call when `snap.time >=
    /// snapshot_due()`). Returns its path, `None` when snapshots are off.
    ///
    /// # Errors
    /// As [`SnapshotWriter::write`].
    pub fn write_snapshot(&mut self, snap: &Snapshot<'_>) -> Result<Option<PathBuf>, OutputError> {
        self.snapshots.as_mut().map(|s| s.write(snap)).transpose()
    }

    /// Writes `bed.vtu` if snapshots are on and it was not written yet (a resumed run keeps
    /// the first one). Returns its path when written.
    ///
    /// # Errors
    /// As [`SnapshotWriter::write_bed`].
    pub fn write_bed(&mut self, bed: &Bed) -> Result<Option<PathBuf>, OutputError> {
        match &mut self.snapshots {
            Some(s) if !s.bed_written() => s.write_bed(bed).map(Some),
            _ => Ok(None),
        }
    }

    /// Time of the next checkpoint on the simulated-time cadence, s (`f64::INFINITY`: none;
    /// the wall-clock cadence is the run loop's).
    pub fn checkpoint_due(&self) -> f64 {
        self.checkpoints
            .as_ref()
            .map_or(f64::INFINITY, Checkpointer::next_due)
    }

    /// Whether checkpoints are on (either cadence).
    pub fn checkpoints_on(&self) -> bool {
        self.checkpoints.is_some()
    }

    /// Flushes every file and writes a checkpoint of the engine's bytes with the outputs'
    /// state at `time` (its simulated time), keeping the newest `checkpoints_kept`. Sync the
    /// moments first, so that the state covers the same samples as the engine. Returns the
    /// checkpoint's path, `None` when checkpoints are off.
    ///
    /// # Errors
    /// As [`OutputSet::flush`] and [`Checkpointer::write`].
    pub fn write_checkpoint(
        &mut self,
        time: f64,
        engine: &[u8],
    ) -> Result<Option<PathBuf>, OutputError> {
        let Some(c) = &mut self.checkpoints else {
            return Ok(None);
        };
        c.advance(time);
        let state = self.flush()?;
        let Some(c) = &mut self.checkpoints else {
            return Ok(None);
        };
        c.write(time, &state, engine).map(Some)
    }

    /// Flushes every file to the disk and returns the state that [`OutputSet::reopen`]
    /// continues from.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file that cannot be flushed, or the first error a
    /// record hook met.
    pub fn flush(&mut self) -> Result<OutputState, OutputError> {
        Ok(OutputState {
            records: self.records.as_mut().map(RecordWriter::flush).transpose()?,
            moments: self.moments.as_mut().map(MomentWriter::flush).transpose()?,
            energy: self.energy.as_mut().map(EnergyWriter::flush).transpose()?,
            snapshots: self.snapshots.as_ref().map(SnapshotWriter::state),
            checkpoints: self.checkpoints.as_ref().map(Checkpointer::state),
        })
    }

    /// Flushes and closes every file (the end of a run).
    ///
    /// # Errors
    /// As [`OutputSet::flush`].
    pub fn finish(mut self) -> Result<OutputState, OutputError> {
        self.flush()
    }
}

fn checkpoints_on(outputs: &Outputs) -> bool {
    outputs.checkpoint_interval > 0.0 || outputs.checkpoint_wall_interval > 0.0
}

impl Observer for OutputSet {
    fn passage(&mut self, record: &PassageRecord) {
        if let Some(r) = &mut self.records {
            r.passage(record);
        }
    }
    fn exit(&mut self, record: &ExitRecord) {
        if let Some(r) = &mut self.records {
            r.exit(record);
        }
    }
    fn trapped(&mut self, record: &TrappedRecord) {
        if let Some(r) = &mut self.records {
            r.trapped(record);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_bit_for_bit_and_stay_short() {
        for x in [
            0.0,
            -0.0,
            1.0,
            0.1,
            1.0 / 3.0,
            1e-7,
            -2.2250738585072014e-308,
            5e-324,
            1e300,
            f64::MAX,
            123456.789,
            1e16 - 2.0, // the largest f64 below 1e16, printed in plain decimals
            1e16,
        ] {
            let s = Num(x).to_string();
            let back: f64 = s.parse().unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{x} -> {s}");
            assert!(s.len() <= 24, "{s}");
        }
        assert_eq!(Num(1e300).to_string(), "1e300");
        assert_eq!(Num(0.25).to_string(), "0.25");
        assert!(Num(f64::NAN).to_string().parse::<f64>().unwrap().is_nan());
    }

    #[test]
    fn the_estimate_grows_with_particles_and_snapshots() {
        let plan = RunPlan {
            start_time: 0.0,
            time_cap: 1.0,
            particles: 1000,
            bed_spheres: 100,
            sample_interval: 0.01,
            checkpoint_bytes: 0,
        };
        let off = Outputs {
            vtk_interval: 0.0,
            ..Outputs::default()
        };
        let on = Outputs {
            vtk_interval: 0.1,
            ..Outputs::default()
        };
        let a = estimate_bytes(&off, &plan);
        let b = estimate_bytes(&on, &plan);
        // 11 snapshots of 1000 particles.
        assert!(b - a >= 11 * 1000 * VTU_BYTES_PER_PARTICLE, "{a} {b}");
        let big = RunPlan {
            particles: 2000,
            ..plan
        };
        assert!(estimate_bytes(&on, &big) > b);
        let endless = RunPlan {
            time_cap: f64::INFINITY,
            ..plan
        };
        assert!(estimate_bytes(&on, &endless) > 1 << 60);
    }
}
