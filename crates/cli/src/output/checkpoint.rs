//! `checkpoints/checkpoint_NNNNNN.ckpt`: the engine's bytes and the outputs' state, written
//! atomically, the newest `checkpoints_kept` kept.
//!
//! A checkpoint file is a 32-byte header — the magic `TAMISCK1`, the length of the JSON
//! part and of the engine part (u64, little endian), and a 64-bit FNV-1a hash of both parts —
//! then the JSON (`{"time": …, "outputs": OutputState}`) and the engine's opaque bytes. The
//! lengths catch a truncated (or extended) file, the hash a corrupted one, so a damaged
//! checkpoint is reported and skipped, never handed to the engine.
//!
//! A checkpoint is written to `NAME.tmp`, synced, then renamed over `NAME`; only after the new
//! one is in place are the older ones beyond the kept count deleted. A crash leaves at worst a
//! `.tmp`, which [`find_latest`] skips.

use std::fs;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use tamis_core::SampleClock;

use super::{OutputError, OutputState, write_atomic};

/// Folder of the checkpoints, inside the run folder.
pub const FOLDER: &str = "checkpoints";
/// Length of the header, bytes.
pub const HEADER_LEN: usize = 32;
const MAGIC: &[u8; 8] = b"TAMISCK1";

/// Where the rotation stood: the number of the next checkpoint, and the simulated-time
/// cadence.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CheckpointState {
    /// Number of the next checkpoint file.
    pub next_index: u64,
    /// The simulated-time cadence; `None` when only the wall-clock cadence is on (a clock that
    /// is never due holds an infinite time, which JSON cannot hold).
    pub clock: Option<SampleClock>,
}

/// A checkpoint read back.
#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    /// The file.
    pub path: PathBuf,
    /// Its number.
    pub index: u64,
    /// Simulated time of the checkpoint, s.
    pub time: f64,
    /// The outputs' state, for [`super::OutputSet::reopen`].
    pub outputs: OutputState,
    /// The engine's bytes, for its `restore`.
    pub engine: Vec<u8>,
}

#[derive(Serialize, Deserialize)]
struct Meta {
    time: f64,
    outputs: OutputState,
}

/// 64-bit FNV-1a: a few lines, no dependency, and any change of one byte changes it.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Encodes a checkpoint file: header, JSON state, engine bytes.
///
/// # Errors
/// [`OutputError::Malformed`] naming `path` (the file it is for) when the state does not
/// survive JSON (a non-finite time or length would be written as `null` and never read back).
pub fn encode(
    time: f64,
    outputs: &OutputState,
    engine: &[u8],
    path: &Path,
) -> Result<Vec<u8>, OutputError> {
    let unreadable = |e: String| {
        OutputError::malformed(path, format!("the outputs' state cannot be saved: {e}"))
    };
    let meta = serde_json::to_vec(&Meta {
        time,
        outputs: outputs.clone(),
    })
    .map_err(|e| unreadable(e.to_string()))?;
    // Checked here, where the run can still stop with a message, not at the resume.
    let back: Meta = serde_json::from_slice(&meta).map_err(|e| unreadable(e.to_string()))?;
    if back.time.to_bits() != time.to_bits() || &back.outputs != outputs {
        return Err(unreadable("it does not read back equal".into()));
    }
    let mut out = Vec::with_capacity(HEADER_LEN + meta.len() + engine.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(meta.len() as u64).to_le_bytes());
    out.extend_from_slice(&(engine.len() as u64).to_le_bytes());
    out.extend_from_slice(&[0; 8]);
    out.extend_from_slice(&meta);
    out.extend_from_slice(engine);
    let h = fnv1a64(&out[HEADER_LEN..]);
    out[24..32].copy_from_slice(&h.to_le_bytes());
    Ok(out)
}

/// Decodes a checkpoint file's bytes; `path` names it in errors.
///
/// # Errors
/// [`OutputError::Malformed`] naming `path` when the file is shorter than its header, is not a
/// checkpoint, is truncated or extended, fails its checksum, or its state does not parse.
pub fn decode(bytes: &[u8], path: &Path) -> Result<(f64, OutputState, Vec<u8>), OutputError> {
    let bad = |d: String| OutputError::malformed(path, d);
    if bytes.len() < HEADER_LEN {
        return Err(bad(format!(
            "truncated checkpoint: {} bytes, shorter than its {HEADER_LEN}-byte header",
            bytes.len()
        )));
    }
    if &bytes[..8] != MAGIC {
        return Err(bad("not a tamis checkpoint (wrong magic bytes)".into()));
    }
    let word = |k: usize| {
        let mut w = [0u8; 8];
        w.copy_from_slice(&bytes[8 * k..8 * k + 8]);
        u64::from_le_bytes(w)
    };
    let (meta_len, engine_len, hash) = (word(1), word(2), word(3));
    let expected = meta_len
        .checked_add(engine_len)
        .and_then(|b| b.checked_add(HEADER_LEN as u64));
    if expected != Some(bytes.len() as u64) {
        return Err(bad(format!(
            "truncated or damaged checkpoint: it holds {} bytes but its header says {}",
            bytes.len(),
            expected.map_or("more than 2^64".to_string(), |e| e.to_string())
        )));
    }
    if fnv1a64(&bytes[HEADER_LEN..]) != hash {
        return Err(bad(
            "corrupted checkpoint: its checksum does not match its content".into(),
        ));
    }
    // The lengths were checked against the file's length, so they fit in usize.
    let split = HEADER_LEN + meta_len as usize;
    let meta: Meta = serde_json::from_slice(&bytes[HEADER_LEN..split])
        .map_err(|e| bad(format!("checkpoint state: {e}")))?;
    Ok((meta.time, meta.outputs, bytes[split..].to_vec()))
}

/// Reads and checks a checkpoint file.
///
/// # Errors
/// [`OutputError::Io`] when it cannot be read; as [`decode`].
pub fn read_checkpoint(path: &Path) -> Result<Checkpoint, OutputError> {
    let bytes = fs::read(path).map_err(|e| OutputError::io(path, "read", e))?;
    let (time, outputs, engine) = decode(&bytes, path)?;
    let index = path
        .file_name()
        .and_then(|n| checkpoint_index(&n.to_string_lossy()))
        .unwrap_or(0);
    Ok(Checkpoint {
        path: path.to_path_buf(),
        index,
        time,
        outputs,
        engine,
    })
}

fn checkpoint_name(index: u64) -> String {
    format!("checkpoint_{index:06}.ckpt")
}

fn checkpoint_index(name: &str) -> Option<u64> {
    let digits = name.strip_prefix("checkpoint_")?.strip_suffix(".ckpt")?;
    // Only our own names: digits alone (not "+3" or " 3", which parse would accept).
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok()
}

/// Checkpoint files with their numbers.
type Numbered = Vec<(u64, PathBuf)>;

/// The checkpoint files of `folder` (by number, ascending) and the `.tmp` files left there.
fn list(folder: &Path) -> Result<(Numbered, Vec<PathBuf>), OutputError> {
    let mut done = Vec::new();
    let mut tmp = Vec::new();
    let entries = match fs::read_dir(folder) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok((done, tmp)),
        Err(e) => return Err(OutputError::io(folder, "list", e)),
    };
    for entry in entries {
        let entry = entry.map_err(|e| OutputError::io(folder, "list", e))?;
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if let Some(i) = checkpoint_index(&name) {
            done.push((i, entry.path()));
        } else if name.starts_with("checkpoint_") && name.ends_with(".ckpt.tmp") {
            tmp.push(entry.path());
        }
    }
    done.sort_by_key(|(i, _)| *i);
    Ok((done, tmp))
}

/// Removes every checkpoint (and `.tmp`) of `folder`.
pub(crate) fn remove_all(folder: &Path) -> Result<(), OutputError> {
    let (done, tmp) = list(folder)?;
    for p in done.into_iter().map(|(_, p)| p).chain(tmp) {
        fs::remove_file(&p).map_err(|e| OutputError::io(&p, "remove", e))?;
    }
    Ok(())
}

/// The newest valid checkpoint of a run folder, and the newer files that were skipped.
#[derive(Debug)]
pub struct Latest {
    /// The newest checkpoint that passed its checks (`None`: there is none).
    pub checkpoint: Option<Checkpoint>,
    /// Files skipped on the way, newest first, with why: a `.tmp` left by a crash, a
    /// truncated or corrupted checkpoint.
    pub skipped: Vec<(PathBuf, OutputError)>,
}

/// Finds the newest valid checkpoint in `run_dir/checkpoints/`.
///
/// # Errors
/// [`OutputError::Io`] when the folder exists but cannot be listed. A damaged checkpoint is
/// not an error: it is skipped and listed in [`Latest::skipped`].
pub fn find_latest(run_dir: &Path) -> Result<Latest, OutputError> {
    let folder = run_dir.join(FOLDER);
    let (done, tmp) = list(&folder)?;
    let mut skipped: Vec<(PathBuf, OutputError)> = tmp
        .into_iter()
        .map(|p| {
            let e = OutputError::malformed(&p, "unfinished checkpoint (.tmp left by a crash)");
            (p, e)
        })
        .collect();
    for (_, path) in done.into_iter().rev() {
        match read_checkpoint(&path) {
            Ok(c) => {
                return Ok(Latest {
                    checkpoint: Some(c),
                    skipped,
                });
            }
            Err(e) => skipped.push((path, e)),
        }
    }
    Ok(Latest {
        checkpoint: None,
        skipped,
    })
}

/// Writes checkpoints into `run_dir/checkpoints/` and keeps the newest ones.
#[derive(Debug)]
pub struct Checkpointer {
    folder: PathBuf,
    kept: usize,
    state: CheckpointState,
    pending: Option<u64>,
}

impl Checkpointer {
    /// Creates `dir/checkpoints/` (removing `.tmp` files a crash left); on the simulated-time
    /// cadence a checkpoint is due every `interval` s after `t0` (0: never; the wall-clock
    /// cadence is the caller's). `kept` is at least 1.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the folder.
    pub fn create(dir: &Path, t0: f64, interval: f64, kept: usize) -> Result<Self, OutputError> {
        let folder = dir.join(FOLDER);
        fs::create_dir_all(&folder).map_err(|e| OutputError::io(&folder, "create", e))?;
        let (_, tmp) = list(&folder)?;
        for p in tmp {
            fs::remove_file(&p).map_err(|e| OutputError::io(&p, "remove", e))?;
        }
        Ok(Self {
            folder,
            kept: kept.max(1),
            state: CheckpointState {
                next_index: 0,
                // A checkpoint of the initial state is of no use: the first one is due one
                // interval in.
                clock: (interval.is_finite() && interval > 0.0)
                    .then(|| SampleClock::new(t0 + interval, interval)),
            },
            pending: None,
        })
    }

    /// Reopens the rotation of `dir` at `state`: checkpoints numbered from
    /// `state.next_index` on (a future abandoned by the resume, or damaged files) and `.tmp`
    /// files are removed, so the rotation never keeps them over the new ones.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the folder or a file.
    pub fn reopen(dir: &Path, state: &CheckpointState, kept: usize) -> Result<Self, OutputError> {
        let folder = dir.join(FOLDER);
        fs::create_dir_all(&folder).map_err(|e| OutputError::io(&folder, "create", e))?;
        let (done, tmp) = list(&folder)?;
        let later = done
            .into_iter()
            .filter(|(i, _)| *i >= state.next_index)
            .map(|(_, p)| p);
        for p in later.chain(tmp) {
            fs::remove_file(&p).map_err(|e| OutputError::io(&p, "remove", e))?;
        }
        Ok(Self {
            folder,
            kept: kept.max(1),
            state: *state,
            pending: None,
        })
    }

    /// Time of the next checkpoint on the simulated-time cadence, s.
    pub fn next_due(&self) -> f64 {
        self.state.clock.map_or(f64::INFINITY, |c| c.next())
    }

    /// The rotation's state.
    pub fn state(&self) -> CheckpointState {
        self.state
    }

    /// Starts a checkpoint at `time`: moves the cadence past it and takes the next number, so
    /// that the state saved inside the checkpoint already points past it.
    pub fn advance(&mut self, time: f64) {
        if let Some(c) = &mut self.state.clock {
            c.advance(time);
        }
        self.pending = Some(self.state.next_index);
        self.state.next_index += 1;
    }

    /// Writes a checkpoint (numbered by the last [`Checkpointer::advance`], or the next
    /// number), then deletes all but the newest `kept`. Returns its path.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file that cannot be written, synced, renamed or removed.
    pub fn write(
        &mut self,
        time: f64,
        outputs: &OutputState,
        engine: &[u8],
    ) -> Result<PathBuf, OutputError> {
        let index = match self.pending.take() {
            Some(i) => i,
            None => {
                self.state.next_index += 1;
                self.state.next_index - 1
            }
        };
        let path = self.folder.join(checkpoint_name(index));
        write_atomic(&path, &encode(time, outputs, engine, &path)?, true)?;
        let (done, _) = list(&self.folder)?;
        let older = done.len().saturating_sub(self.kept);
        for (_, p) in done.into_iter().take(older) {
            fs::remove_file(&p).map_err(|e| OutputError::io(&p, "remove", e))?;
        }
        Ok(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state() -> OutputState {
        OutputState {
            records: None,
            moments: None,
            energy: None,
            snapshots: None,
            checkpoints: None,
        }
    }

    #[test]
    fn every_single_bit_flip_and_every_truncation_is_detected() {
        let p = Path::new("checkpoints/checkpoint_000001.ckpt");
        let bytes = encode(1.5, &state(), b"engine state bytes", p).unwrap();
        // A time JSON cannot hold is refused at the write, not found unreadable at the resume.
        let e = encode(f64::INFINITY, &state(), b"", p)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("checkpoint_000001.ckpt") && e.contains("cannot be saved"),
            "{e}"
        );
        let (t, s, e) = decode(&bytes, p).unwrap();
        assert_eq!(
            (t, s, e.as_slice()),
            (1.5, state(), &b"engine state bytes"[..])
        );
        for bit in 0..bytes.len() * 8 {
            let mut b = bytes.clone();
            b[bit / 8] ^= 1 << (bit % 8);
            assert!(decode(&b, p).is_err(), "bit {bit} flipped went unnoticed");
        }
        for len in 0..bytes.len() {
            let e = decode(&bytes[..len], p).unwrap_err().to_string();
            assert!(
                e.contains("checkpoint_000001.ckpt") && e.contains("truncated"),
                "{e}"
            );
        }
    }

    #[test]
    fn only_our_names_count_as_checkpoints() {
        assert_eq!(checkpoint_index("checkpoint_000012.ckpt"), Some(12));
        for n in [
            "checkpoint_+12.ckpt",
            "checkpoint_.ckpt",
            "checkpoint_000012.ckpt.tmp",
            "x_000012.ckpt",
        ] {
            assert_eq!(checkpoint_index(n), None, "{n}");
        }
    }
}
