//! The executors: a worker pool on this machine ([`run_local`]), a Slurm job array
//! ([`write_sbatch`], [`submit_sbatch`]) and GNU parallel ([`write_parallel`]). All of them run
//! `tamis sweep task DIR --index I` (the same executable, by its absolute path), one process
//! per manifest line, so a task is isolated the same way on a laptop and on a cluster.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use super::manifest::{Manifest, PlanInfo};
use super::task::{RunStatus, result_done, run_status};
use super::{create_dir, write_file};
use crate::CliError;
use crate::run::Interrupt;

/// The executable to run the tasks: this one, by its absolute path.
///
/// # Errors
/// [`CliError::Refused`] if the operating system does not tell.
pub fn current_exe() -> Result<PathBuf, CliError> {
    std::env::current_exe().map_err(|e| {
        CliError::Refused(format!(
            "cannot find the tamis executable to run the tasks with: {e}"
        ))
    })
}

/// The absolute path of the sweep folder.
fn absolute(dir: &Path) -> Result<PathBuf, CliError> {
    dir.canonicalize().map_err(|e| CliError::io(dir, e))
}

/// A path quoted for a POSIX shell.
fn quote(p: &Path) -> String {
    format!("'{}'", p.display().to_string().replace('\'', r"'\''"))
}

/// What a local run did.
#[derive(Debug, Clone, Default)]
pub struct LocalReport {
    /// Runs in the manifest.
    pub total: usize,
    /// Runs already finished before (no task started).
    pub skipped: usize,
    /// Tasks started.
    pub started: usize,
    /// Tasks that failed: index, id and error line.
    pub failed: Vec<(usize, String, String)>,
    /// The pool stopped on an interrupt before every task was started.
    pub interrupted: bool,
}

/// `tamis sweep run DIR --local --jobs N`: runs every unfinished manifest line, `jobs` tasks
/// at a time, each as a child process `tamis sweep task DIR --index I` whose output goes to
/// `DIR/logs/local-I.log`. An interrupt stops starting new tasks (the running ones get the
/// signal too and checkpoint).
///
/// # Errors
/// [`CliError::Usage`] for `jobs = 0`; as [`Manifest::read`]; [`CliError::Io`].
pub fn run_local(dir: &Path, jobs: usize, interrupt: &Interrupt) -> Result<LocalReport, CliError> {
    if jobs == 0 {
        return Err(CliError::Usage(
            "--jobs 0: at least one task must run at a time (--jobs 1 or more)".into(),
        ));
    }
    let manifest = Manifest::read(dir)?;
    let exe = current_exe()?;
    let logs = dir.join("logs");
    create_dir(&logs)?;
    let todo: Vec<usize> = manifest
        .entries
        .iter()
        .filter(|e| !result_done(dir, e))
        .map(|e| e.index)
        .collect();
    let mut report = LocalReport {
        total: manifest.entries.len(),
        skipped: manifest.entries.len() - todo.len(),
        ..LocalReport::default()
    };
    let next = AtomicUsize::new(0);
    let started = AtomicUsize::new(0);
    let errors: Mutex<Vec<CliError>> = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..jobs.min(todo.len()) {
            s.spawn(|| {
                loop {
                    if interrupt.is_set() {
                        break;
                    }
                    let Some(&i) = todo.get(next.fetch_add(1, Ordering::Relaxed)) else {
                        break;
                    };
                    let log = logs.join(format!("local-{i}.log"));
                    let spawned = std::fs::File::create(&log)
                        .and_then(|f| Ok((f.try_clone()?, f)))
                        .map_err(|e| CliError::io(&log, e))
                        .and_then(|(out, err)| {
                            Command::new(&exe)
                                .args(["sweep", "task"])
                                .arg(dir)
                                .arg("--index")
                                .arg(i.to_string())
                                .stdin(Stdio::null())
                                .stdout(out)
                                .stderr(err)
                                .status()
                                .map_err(|e| CliError::io(&exe, e))
                        });
                    started.fetch_add(1, Ordering::Relaxed);
                    if let Err(e) = spawned
                        && let Ok(mut g) = errors.lock()
                    {
                        g.push(e);
                    }
                }
            });
        }
    });
    if let Some(e) = errors.into_inner().ok().and_then(|v| v.into_iter().next()) {
        return Err(e);
    }
    report.started = started.into_inner();
    report.interrupted = interrupt.is_set();
    for &i in &todo {
        let e = &manifest.entries[i];
        match run_status(dir, e) {
            RunStatus::Done => {}
            RunStatus::Failed(m) => report.failed.push((i, e.id.clone(), m)),
            RunStatus::Missing | RunStatus::Running { .. } => {
                if !report.interrupted {
                    report.failed.push((
                        i,
                        e.id.clone(),
                        format!(
                            "the task ended without a result; see {}",
                            logs.join(format!("local-{i}.log")).display()
                        ),
                    ));
                }
            }
        }
    }
    Ok(report)
}

/// `tamis sweep slurm DIR`: writes `DIR/job.sbatch`, a job array of one single-core task per
/// manifest line with the plan's limits, its logs in `DIR/logs/`, and returns its path.
///
/// # Errors
/// As [`Manifest::read`] and [`PlanInfo::read`]; [`CliError::Refused`] for an empty plan.
pub fn write_sbatch(dir: &Path) -> Result<PathBuf, CliError> {
    let manifest = Manifest::read(dir)?;
    let info = PlanInfo::read(dir)?;
    let n = manifest.entries.len();
    if n == 0 {
        return Err(CliError::Refused(format!(
            "{}: the plan has no runs; nothing to submit",
            dir.display()
        )));
    }
    let abs = absolute(dir)?;
    let exe = current_exe()?;
    let logs = abs.join("logs");
    create_dir(&logs)?;
    let l = &info.limits;
    let array = match l.max_parallel {
        Some(m) => format!("0-{}%{m}", n - 1),
        None => format!("0-{}", n - 1),
    };
    let mut s = format!(
        "#!/bin/bash\n\
         # Written by `tamis sweep slurm`: one array task per line of manifest.csv ({n} runs).\n\
         # Submit: sbatch {job}   (or `tamis sweep slurm DIR --submit [--wait]`)\n\
         # Each task runs `tamis sweep task DIR`, which takes its line from $SLURM_ARRAY_TASK_ID,\n\
         # skips a finished run and resumes an interrupted one; resubmitting runs only what is left.\n\
         #SBATCH --job-name=tamis-sweep\n\
         #SBATCH --array={array}\n\
         #SBATCH --ntasks=1\n\
         #SBATCH --cpus-per-task=1\n",
        job = quote(&abs.join("job.sbatch")),
    );
    if let Some(t) = &l.time {
        // The task is the batch process itself (`exec`): SIGTERM a minute before the limit
        // lets an interrupted run checkpoint, and the next submission resumes it.
        s += &format!("#SBATCH --time={t}\n#SBATCH --signal=B:TERM@60\n");
    }
    if let Some(m) = &l.mem {
        s += &format!("#SBATCH --mem={m}\n");
    }
    if let Some(p) = &l.partition {
        s += &format!("#SBATCH --partition={p}\n");
    }
    s += &format!(
        "#SBATCH --output={}\nexec {} sweep task {}\n",
        logs.join("slurm-%A_%a.out").display(),
        quote(&exe),
        quote(&abs)
    );
    let path = abs.join("job.sbatch");
    write_file(&path, &s)?;
    Ok(path)
}

/// Submits `job` with `sbatch` (with `--wait`: returns when every task has ended) and returns
/// sbatch's output.
///
/// # Errors
/// [`CliError::Refused`] if `sbatch` is not on `PATH`, refuses the job, or (with `wait`)
/// reports failed tasks.
pub fn submit_sbatch(job: &Path, dir: &Path, wait: bool) -> Result<String, CliError> {
    let mut c = Command::new("sbatch");
    if wait {
        c.arg("--wait");
    }
    let out = c.arg(job).stdin(Stdio::null()).output().map_err(|e| {
        CliError::Refused(format!(
            "sbatch: cannot run it ({e}); submit {} from a Slurm login node (`sbatch {}`), or use `tamis sweep parallel` / `tamis sweep run --local`",
            job.display(),
            job.display()
        ))
    })?;
    let text = String::from_utf8_lossy(&out.stdout).trim().to_string();
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr).trim().to_string();
        return Err(CliError::Refused(format!(
            "sbatch {}: {} {err} {text}; `tamis sweep status {}` lists the failed runs (resubmitting runs only those not done)",
            job.display(),
            out.status,
            dir.display()
        )));
    }
    Ok(text)
}

/// `tamis sweep parallel DIR`: writes `DIR/jobs.txt` (one task command a line) and
/// `DIR/parallel.sh` (the GNU parallel command, with a joblog that `--resume-failed` reads),
/// and returns the script's path and its command line.
///
/// # Errors
/// As [`Manifest::read`]; [`CliError::Usage`] for `jobs = 0`; [`CliError::Io`].
pub fn write_parallel(dir: &Path, jobs: Option<usize>) -> Result<(PathBuf, String), CliError> {
    if jobs == Some(0) {
        return Err(CliError::Usage(
            "--jobs 0: at least one task must run at a time (--jobs 1 or more, or leave it out for one per core)".into(),
        ));
    }
    let manifest = Manifest::read(dir)?;
    let abs = absolute(dir)?;
    let exe = current_exe()?;
    let mut list = String::new();
    for e in &manifest.entries {
        list += &format!(
            "{} sweep task {} --index {}\n",
            quote(&exe),
            quote(&abs),
            e.index
        );
    }
    let jobs_file = abs.join("jobs.txt");
    write_file(&jobs_file, &list)?;
    let jobs_flag = jobs.map(|j| format!("--jobs {j} ")).unwrap_or_default();
    let command = format!(
        "parallel {jobs_flag}--joblog {} --resume-failed < {}",
        quote(&abs.join("parallel.joblog")),
        quote(&jobs_file)
    );
    let script = format!(
        "#!/bin/sh\n\
         # Written by `tamis sweep parallel`: the {n} tasks of this sweep with GNU parallel.\n\
         # --joblog records every task; run this again after a failure and --resume-failed\n\
         # reruns the failed tasks and skips those the joblog lists as done (the tasks\n\
         # themselves skip finished runs: delete the joblog to look at every run again).\n\
         # Several hosts: add `--sshloginfile HOSTS` (one login a line, e.g. `4/node1`,\n\
         # `:` for this machine); the sweep folder and the tamis executable must be at the\n\
         # same path on every host (a shared file system).\n\
         {command}\n",
        n = manifest.entries.len()
    );
    let path = abs.join("parallel.sh");
    write_file(&path, &script)?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755));
    }
    Ok((path, command))
}
