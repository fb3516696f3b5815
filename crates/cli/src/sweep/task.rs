//! `tamis sweep task DIR --index I`: one manifest line, run idempotently — what every executor
//! runs (a local worker's child process, a Slurm array task, a GNU parallel job).
//!
//! A scene run writes into `runs/<id>/run.partial/` and is renamed to `runs/<id>/run/` only
//! once complete; a task that finds `run/` with a summary skips the run; one that finds
//! `run.partial/` with a valid checkpoint resumes from it (bit for bit, [`crate::run::resume`]),
//! else starts over. A validation run's record is saved atomically to `DIR/store`. Each task
//! keeps `runs/<id>/status` (`running host=H pid=P`, `done`, `failed: …`) and appends a line
//! to `runs/<id>/attempts.log` each time it starts the run.

use std::io::Write;
use std::path::Path;

use super::manifest::{Entry, Manifest, RunKind, run_dir};
use super::{create_dir, read_text, write_file};
use crate::CliError;
use crate::run::{self, Interrupt, ProgressMode, RunRequest};

/// The folder of a scene run's finished output, under `runs/<id>/`.
pub const RESULT: &str = "run";
/// The folder a scene run writes into until it is complete.
pub const PARTIAL: &str = "run.partial";
/// The validation store's folder in a sweep folder.
pub const STORE: &str = "store";

/// How a task ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TaskOutcome {
    /// The run was already finished; nothing was done.
    Skipped {
        /// The run's id.
        id: String,
    },
    /// The run was done now (`resumed`: from a checkpoint of an earlier attempt).
    Done {
        /// The run's id.
        id: String,
        /// Whether it continued from a checkpoint.
        resumed: bool,
    },
    /// An interrupt (Ctrl-C, SIGTERM from a scheduler's time limit) stopped it after a
    /// checkpoint; the next task resumes it.
    Interrupted {
        /// The run's id.
        id: String,
    },
}

/// A run's state as its folder shows it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RunStatus {
    /// Finished: its result is complete.
    Done,
    /// A task is running it (or was, on another host).
    Running {
        /// The task's host.
        host: String,
        /// The task's process id.
        pid: u32,
    },
    /// The last task failed (or died: killed, out of time or memory), with its error line.
    Failed(String),
    /// No task has started it (or its result was deleted).
    Missing,
}

impl RunStatus {
    /// One word: `done`, `running`, `failed`, `missing`.
    pub fn word(&self) -> &'static str {
        match self {
            RunStatus::Done => "done",
            RunStatus::Running { .. } => "running",
            RunStatus::Failed(_) => "failed",
            RunStatus::Missing => "missing",
        }
    }
}

/// The index of the task to run: `index`, else `$SLURM_ARRAY_TASK_ID`.
///
/// # Errors
/// [`CliError::Usage`] when neither is given or the variable is not a number.
pub fn task_index(index: Option<usize>) -> Result<usize, CliError> {
    if let Some(i) = index {
        return Ok(i);
    }
    match std::env::var("SLURM_ARRAY_TASK_ID") {
        Ok(v) => v.trim().parse().map_err(|_| {
            CliError::Usage(format!(
                "SLURM_ARRAY_TASK_ID = {v:?} is not a task index (a number from 0); pass --index I"
            ))
        }),
        Err(_) => Err(CliError::Usage(
            "no task index: pass --index I (a manifest line, from 0), or run it as a Slurm array task (which sets $SLURM_ARRAY_TASK_ID)".into(),
        )),
    }
}

/// `tamis sweep task DIR [--index I]`: runs manifest line `index` (`None`:
/// `$SLURM_ARRAY_TASK_ID`).
///
/// # Errors
/// [`CliError`] of the run (after writing `failed: …` to its status), of a malformed folder,
/// or [`CliError::Usage`] for a missing or out-of-range index.
pub fn task(dir: &Path, index: Option<usize>) -> Result<TaskOutcome, CliError> {
    let index = task_index(index)?;
    let manifest = Manifest::read(dir)?;
    let entry = manifest.entry(index)?.clone();
    let rd = run_dir(dir, &entry.id);
    create_dir(&rd)?;
    if result_done(dir, &entry) {
        if read_status(&rd) != Some(StatusLine::Done) {
            write_status(&rd, &StatusLine::Done)?;
        }
        return Ok(TaskOutcome::Skipped { id: entry.id });
    }
    let (host, pid) = (host_name(), std::process::id());
    append_attempt(&rd, &host, pid)?;
    write_status(&rd, &StatusLine::Running { host, pid })?;
    let r = match entry.kind {
        RunKind::Scene => run_scene(dir, &rd, &entry),
        RunKind::Validate => run_validation(dir, &entry),
    };
    match r {
        Ok(Some(resumed)) => {
            write_status(&rd, &StatusLine::Done)?;
            Ok(TaskOutcome::Done {
                id: entry.id,
                resumed,
            })
        }
        Ok(None) => {
            write_status(
                &rd,
                &StatusLine::Failed(
                    "interrupted after a checkpoint; the next task resumes it".into(),
                ),
            )?;
            Ok(TaskOutcome::Interrupted { id: entry.id })
        }
        Err(e) => {
            let line = one_line(&e.to_string());
            // The run's own error is the one to report; a status that cannot be written
            // as well changes nothing about it.
            let _ = write_status(&rd, &StatusLine::Failed(line));
            Err(e)
        }
    }
}

/// Runs (or resumes) a scene run; `Some(resumed)` when it finished, `None` on an interrupt.
fn run_scene(dir: &Path, rd: &Path, e: &Entry) -> Result<Option<bool>, CliError> {
    let partial = rd.join(PARTIAL);
    let result = rd.join(RESULT);
    let interrupt = run::install_interrupt().unwrap_or_else(|_| Interrupt::default());
    let resumable = partial.join("scene.toml").is_file()
        && crate::output::find_latest(&partial).is_ok_and(|l| l.checkpoint.is_some());
    let (report, resumed) = if resumable {
        // A summary left by an attempt killed while it finished is stale: the run continues
        // from its last checkpoint and writes it again.
        for f in ["summary.json", "final.data"] {
            let p = partial.join(f);
            if p.exists() {
                std::fs::remove_file(&p).map_err(|err| CliError::io(&p, err))?;
            }
        }
        eprintln!("run {}: resuming from its last checkpoint", e.id);
        (run::resume(&partial, ProgressMode::Off, interrupt)?, true)
    } else {
        if partial.exists() {
            std::fs::remove_dir_all(&partial).map_err(|err| CliError::io(&partial, err))?;
        }
        let req = RunRequest {
            scene: Some(dir.join(&e.path)),
            set: Vec::new(),
            out: partial.clone(),
            threads: None,
            force: false,
            progress: ProgressMode::Off,
            interrupt,
        };
        (run::run(req)?, false)
    };
    if report.interrupted {
        return Ok(None);
    }
    if result.exists() {
        // An incomplete result (its summary was deleted to run it again).
        std::fs::remove_dir_all(&result).map_err(|err| CliError::io(&result, err))?;
    }
    std::fs::rename(&partial, &result).map_err(|err| CliError::io(&result, err))?;
    crate::output::sync_dir(rd);
    Ok(Some(resumed))
}

/// Runs a validation spec and saves its record; `Some(false)` when it finished.
fn run_validation(dir: &Path, e: &Entry) -> Result<Option<bool>, CliError> {
    let spec = read_spec(dir, e)?;
    let record = tamis_validate::campaign::execute(&spec, crate::provenance().1);
    store(dir)?
        .save(&record)
        .map_err(|err| CliError::Refused(err.to_string()))?;
    match &record.error {
        None => Ok(Some(false)),
        Some(err) => Err(CliError::Refused(format!(
            "validation run {}: {err} (the record with this error is in {}/{STORE})",
            e.id,
            dir.display()
        ))),
    }
}

/// The validation spec of a manifest line, checked against its id.
///
/// # Errors
/// [`CliError::Refused`] naming `spec.json` when it is unreadable, not a spec, or of another
/// run.
pub fn read_spec(dir: &Path, e: &Entry) -> Result<tamis_validate::RunSpec, CliError> {
    let p = dir.join(&e.path);
    let text = read_text(&p)?;
    let spec = tamis_validate::RunSpec::from_text(&text).map_err(|m| {
        CliError::Refused(format!(
            "{}: {m}; export the campaign again (cargo xtask validate --full --export-sweep DIR)",
            p.display()
        ))
    })?;
    if spec.key().0 != e.id {
        return Err(CliError::Refused(format!(
            "{}: holds run {}, but the manifest names it {}; export the campaign again",
            p.display(),
            spec.key(),
            e.id
        )));
    }
    Ok(spec)
}

/// The sweep folder's validation store.
///
/// # Errors
/// [`CliError::Refused`] if it cannot be created.
pub fn store(dir: &Path) -> Result<tamis_validate::Store, CliError> {
    tamis_validate::Store::open(dir.join(STORE)).map_err(|e| CliError::Refused(e.to_string()))
}

/// Whether the run of `e` is finished: a scene run's `run/summary.json` is whole and not
/// that of an interrupt; a validation run's record is in the store without an error.
pub fn result_done(dir: &Path, e: &Entry) -> bool {
    match e.kind {
        RunKind::Scene => summary_complete(&run_dir(dir, &e.id).join(RESULT)),
        RunKind::Validate => tamis_validate::Store::open(dir.join(STORE))
            .ok()
            .and_then(|s| s.load(&tamis_validate::RunKey(e.id.clone())))
            .is_some_and(|r| r.error.is_none()),
    }
}

/// Whether `run_folder/summary.json` is a complete summary of a run that ended by itself.
pub fn summary_complete(run_folder: &Path) -> bool {
    let Ok(text) = std::fs::read_to_string(run_folder.join("summary.json")) else {
        return false;
    };
    let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) else {
        return false;
    };
    v.get("stop")
        .and_then(|s| s.as_str())
        .is_some_and(|s| s != run::INTERRUPTED)
}

/// The state of manifest line `e`: its result, else its status file (a `running` task whose
/// process is gone from this host counts as failed).
pub fn run_status(dir: &Path, e: &Entry) -> RunStatus {
    if result_done(dir, e) {
        return RunStatus::Done;
    }
    match read_status(&run_dir(dir, &e.id)) {
        None | Some(StatusLine::Done) => RunStatus::Missing,
        Some(StatusLine::Failed(m)) => RunStatus::Failed(m),
        Some(StatusLine::Running { host, pid }) => {
            if host == host_name() && !alive(pid) {
                RunStatus::Failed(format!(
                    "the task (pid {pid} on {host}) ended without finishing: killed, or out of time or memory; the next task resumes it"
                ))
            } else {
                RunStatus::Running { host, pid }
            }
        }
    }
}

/// A status file's content.
#[derive(Debug, Clone, PartialEq, Eq)]
enum StatusLine {
    Done,
    Running { host: String, pid: u32 },
    Failed(String),
}

fn write_status(rd: &Path, s: &StatusLine) -> Result<(), CliError> {
    let text = match s {
        StatusLine::Done => "done\n".to_string(),
        StatusLine::Running { host, pid } => format!("running host={host} pid={pid}\n"),
        StatusLine::Failed(m) => format!("failed: {m}\n"),
    };
    write_file(&rd.join("status"), &text)
}

fn read_status(rd: &Path) -> Option<StatusLine> {
    let text = std::fs::read_to_string(rd.join("status")).ok()?;
    let line = text.lines().next()?.trim();
    if line == "done" {
        return Some(StatusLine::Done);
    }
    if let Some(m) = line.strip_prefix("failed: ") {
        return Some(StatusLine::Failed(m.to_string()));
    }
    let rest = line.strip_prefix("running ")?;
    let mut host = None;
    let mut pid = None;
    for part in rest.split_whitespace() {
        if let Some(h) = part.strip_prefix("host=") {
            host = Some(h.to_string());
        } else if let Some(p) = part.strip_prefix("pid=") {
            pid = p.parse().ok();
        }
    }
    Some(StatusLine::Running {
        host: host?,
        pid: pid?,
    })
}

fn append_attempt(rd: &Path, host: &str, pid: u32) -> Result<(), CliError> {
    let p = rd.join("attempts.log");
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let slurm = std::env::var("SLURM_JOB_ID")
        .map(|j| format!(" slurm_job={j}"))
        .unwrap_or_default();
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&p)
        .map_err(|e| CliError::io(&p, e))?;
    writeln!(f, "start unix_time={secs} host={host} pid={pid}{slurm}")
        .map_err(|e| CliError::io(&p, e))
}

/// The first line of a message, the rest joined with ` / `.
fn one_line(m: &str) -> String {
    m.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" / ")
}

/// This machine's host name (`unknown` if it cannot be read).
pub fn host_name() -> String {
    if let Ok(h) = std::fs::read_to_string("/proc/sys/kernel/hostname") {
        let h = h.trim();
        if !h.is_empty() {
            return h.to_string();
        }
    }
    std::process::Command::new("uname")
        .arg("-n")
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "unknown".into())
}

/// Whether process `pid` of this host is a live `tamis sweep` task. Without `/proc` it is
/// taken as alive (the status is then reported as written).
fn alive(pid: u32) -> bool {
    if !Path::new("/proc/self").exists() {
        return true;
    }
    match std::fs::read(format!("/proc/{pid}/cmdline")) {
        // A pid reused by another program is not the task.
        Ok(cmd) => cmd.windows(5).any(|w| w == b"sweep"),
        Err(_) => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_lines_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        for s in [
            StatusLine::Done,
            StatusLine::Running {
                host: "node1".into(),
                pid: 42,
            },
            StatusLine::Failed("scene.toml:2:8: bad".into()),
        ] {
            write_status(dir.path(), &s).unwrap();
            assert_eq!(read_status(dir.path()), Some(s));
        }
        assert_eq!(one_line("a\n\n  b \n"), "a / b");
    }

    #[test]
    fn the_index_comes_from_the_flag_or_slurm() {
        assert_eq!(task_index(Some(3)).unwrap(), 3);
    }
}
