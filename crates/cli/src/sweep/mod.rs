//! `tamis sweep`: parameter sweeps as folders of independent, idempotent tasks that any
//! executor can run — a worker pool on this machine, a Slurm job array, GNU parallel — gathered
//! back into one table.
//!
//! ```text
//! DIR/plan.json          what was planned (swept keys, executor limits, run count)
//! DIR/manifest.csv       index,id,kind,<swept keys>,seed,path — one line per run
//! DIR/scenes/<id>.toml   the resolved scene of a run (kind = scene); id = its content hash
//! DIR/runs/<id>/status   done | running host=H pid=P | failed: <error line>
//! DIR/runs/<id>/attempts.log   one line per task that started the run
//! DIR/runs/<id>/run/     the finished run's output folder (summary.json …), renamed from
//!                        run.partial/ only once the run is complete
//! DIR/runs/<id>/spec.json      a validation run (kind = validate); its record goes to
//! DIR/store/<id>.bin           the validation campaign's store
//! DIR/job.sbatch, DIR/jobs.txt, DIR/parallel.sh, DIR/logs/   the executors' files
//! DIR/results.csv, DIR/points.csv, DIR/timings.csv, DIR/plots/   `tamis sweep collect`
//! ```
//!
//! Every task ([`task::task`]) runs one manifest line and is idempotent: a finished run is
//! skipped, a run's result appears only complete (its folder is renamed into place at the
//! end, a validation record is written atomically), a killed task leaves nothing that looks
//! finished, and a task that finds checkpoints of an earlier attempt resumes from the newest
//! ([`crate::run::resume`]), so the result equals an uninterrupted run bit for bit.
//! `docs/cluster.md` is the user's guide.

pub mod collect;
pub mod exec;
pub mod manifest;
pub mod plan;
pub mod task;

use serde::{Deserialize, Serialize};

pub use collect::{CollectReport, StatusReport, collect, status};
pub use exec::{LocalReport, run_local, submit_sbatch, write_parallel, write_sbatch};
pub use manifest::{Entry, Manifest, PlanInfo, RunKind};
pub use plan::{PlanReport, SweepFile, export_runs, export_runs_with, plan};
pub use task::{RunStatus, TaskOutcome, run_status, task};

use crate::CliError;

/// The executor limits of a plan (the sweep file's `[slurm]` table): what one task may use
/// and how many run at once. Every field is optional; Slurm's defaults apply to those left
/// out.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepLimits {
    /// Wall-time limit of one task, in Slurm's forms: `MM`, `MM:SS`, `HH:MM:SS`, `D-HH`,
    /// `D-HH:MM`, `D-HH:MM:SS` (`#SBATCH --time`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<String>,
    /// Memory of one task, a number with an optional unit `K`, `M`, `G` or `T`
    /// (`#SBATCH --mem`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mem: Option<String>,
    /// Tasks running at once (`#SBATCH --array=0-(n-1)%max_parallel`), at least 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_parallel: Option<usize>,
    /// Slurm partition (`#SBATCH --partition`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub partition: Option<String>,
}

impl SweepLimits {
    /// Checks every limit's form; `origin` names the file in the message.
    ///
    /// # Errors
    /// [`CliError::Refused`] naming the key, its value and the accepted forms.
    pub fn check(&self, origin: &str) -> Result<(), CliError> {
        let bad = |key: &str, value: &str, expected: &str| {
            CliError::Refused(format!(
                "{origin}: slurm.{key} = {value:?} is invalid: {expected}"
            ))
        };
        if let Some(t) = &self.time {
            let ok = !t.is_empty()
                && t.chars()
                    .all(|c| c.is_ascii_digit() || c == ':' || c == '-')
                && t.split(['-', ':']).all(|p| !p.is_empty())
                && t.matches('-').count() <= 1
                && t.matches(':').count() <= 2;
            if !ok {
                return Err(bad(
                    "time",
                    t,
                    "write minutes or [D-]HH:MM:SS, e.g. \"30\", \"01:30:00\" or \"2-00:00:00\"",
                ));
            }
        }
        if let Some(m) = &self.mem {
            let digits = m.trim_end_matches(['K', 'M', 'G', 'T', 'k', 'm', 'g', 't']);
            let ok = !digits.is_empty()
                && digits.chars().all(|c| c.is_ascii_digit())
                && m.len() - digits.len() <= 1;
            if !ok {
                return Err(bad(
                    "mem",
                    m,
                    "write a number of megabytes or a number with K, M, G or T, e.g. \"500M\" or \"2G\"",
                ));
            }
        }
        if self.max_parallel == Some(0) {
            return Err(bad(
                "max_parallel",
                "0",
                "at least 1 task must run at once (leave it out for no limit)",
            ));
        }
        if let Some(p) = &self.partition
            && (p.is_empty() || p.chars().any(|c| c.is_whitespace() || c == '\''))
        {
            return Err(bad(
                "partition",
                p,
                "a partition name (`sinfo -s` lists them), without spaces or quotes",
            ));
        }
        Ok(())
    }
}

/// Reads a whole file, the error naming it.
pub(crate) fn read_text(path: &std::path::Path) -> Result<String, CliError> {
    std::fs::read_to_string(path).map_err(|e| CliError::io(path, e))
}

/// Creates a folder and its parents, the error naming it.
pub(crate) fn create_dir(path: &std::path::Path) -> Result<(), CliError> {
    std::fs::create_dir_all(path).map_err(|e| CliError::io(path, e))
}

/// Writes a file atomically (a `.tmp` renamed over it).
pub(crate) fn write_file(path: &std::path::Path, text: &str) -> Result<(), CliError> {
    crate::output::write_atomic(path, text.as_bytes(), false).map_err(CliError::from)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_accept_slurm_forms_and_name_a_bad_one() {
        let ok = SweepLimits {
            time: Some("1-02:00:00".into()),
            mem: Some("500M".into()),
            max_parallel: Some(4),
            partition: Some("short".into()),
        };
        ok.check("s.toml").unwrap();
        for (l, key) in [
            (
                SweepLimits {
                    time: Some("1h".into()),
                    ..SweepLimits::default()
                },
                "slurm.time",
            ),
            (
                SweepLimits {
                    mem: Some("lots".into()),
                    ..SweepLimits::default()
                },
                "slurm.mem",
            ),
            (
                SweepLimits {
                    max_parallel: Some(0),
                    ..SweepLimits::default()
                },
                "slurm.max_parallel",
            ),
        ] {
            let e = l.check("s.toml").unwrap_err().to_string();
            assert!(e.contains(key) && e.contains("s.toml"), "{e}");
        }
    }
}
