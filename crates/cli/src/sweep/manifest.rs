//! A sweep folder's plan: `manifest.csv` (one line per run, what every executor reads) and
//! `plan.json` (the swept keys and the executor limits), and writing a plan into a folder so
//! that planning again the same plan changes nothing and a different one is refused.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{SweepLimits, create_dir, read_text, write_file};
use crate::CliError;

/// The manifest's file name in a sweep folder.
pub const MANIFEST: &str = "manifest.csv";
/// The plan's file name in a sweep folder.
pub const PLAN: &str = "plan.json";
/// Layout version of `plan.json` and `manifest.csv`.
pub const FORMAT: u32 = 1;

/// What a manifest line runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunKind {
    /// A scene file run as `tamis run` (its `path` is the scene).
    Scene,
    /// A validation run (`tamis_validate::RunSpec`; its `path` is its `spec.json`), whose record
    /// goes to the folder's store.
    Validate,
}

impl RunKind {
    /// The manifest's word for it.
    pub fn key(self) -> &'static str {
        match self {
            RunKind::Scene => "scene",
            RunKind::Validate => "validate",
        }
    }
}

/// One manifest line: one run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Entry {
    /// Line number from 0: the Slurm array index and `--index` of its task.
    pub index: usize,
    /// Content hash of the run (the resolved scene; for a validation run its `RunKey`).
    pub id: String,
    /// What it runs.
    pub kind: RunKind,
    /// The swept values, one per [`Manifest::keys`], as written in the sweep file (TOML
    /// values; strings without their quotes).
    pub values: Vec<String>,
    /// The seed given to `Scene::reseed` (`None`: the base scene's own seeds).
    pub seed: Option<u64>,
    /// The run's input, relative to the sweep folder.
    pub path: String,
}

/// A sweep folder's `manifest.csv`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Manifest {
    /// The swept keys (scene keys, as `--set` accepts them), in column order.
    pub keys: Vec<String>,
    /// The runs, by index.
    pub entries: Vec<Entry>,
}

impl Manifest {
    /// The CSV text: `index,id,kind,<keys>,seed,path`.
    ///
    /// # Errors
    /// [`CliError::Refused`] if the CSV writer fails (it writes to memory: a bug).
    pub fn to_csv(&self) -> Result<String, CliError> {
        let fail = |e: &dyn std::fmt::Display| CliError::Refused(format!("manifest.csv: {e}"));
        let mut w = csv::Writer::from_writer(Vec::new());
        let mut header = vec!["index", "id", "kind"];
        header.extend(self.keys.iter().map(String::as_str));
        header.extend(["seed", "path"]);
        w.write_record(&header).map_err(|e| fail(&e))?;
        for e in &self.entries {
            let mut row = vec![e.index.to_string(), e.id.clone(), e.kind.key().to_string()];
            row.extend(e.values.iter().cloned());
            row.push(e.seed.map(|s| s.to_string()).unwrap_or_default());
            row.push(e.path.clone());
            w.write_record(&row).map_err(|e| fail(&e))?;
        }
        let bytes = w.into_inner().map_err(|e| fail(&e))?;
        String::from_utf8(bytes).map_err(|e| fail(&e))
    }

    /// Reads `dir/manifest.csv`.
    ///
    /// # Errors
    /// [`CliError::Refused`] when the folder holds no plan, or naming the line and column of
    /// a malformed manifest.
    pub fn read(dir: &Path) -> Result<Self, CliError> {
        let path = dir.join(MANIFEST);
        if !path.is_file() {
            return Err(CliError::Refused(format!(
                "{}: not a sweep folder (it has no {MANIFEST}); write one with `tamis sweep plan SWEEP.toml --out {}`",
                dir.display(),
                dir.display()
            )));
        }
        let text = read_text(&path)?;
        let bad = |line: usize, what: String| {
            CliError::Refused(format!(
                "{}: line {line}: {what} (the file is written by `tamis sweep plan`; plan again with --force to rewrite it)",
                path.display()
            ))
        };
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let header: Vec<String> = r
            .headers()
            .map_err(|e| bad(1, e.to_string()))?
            .iter()
            .map(str::to_string)
            .collect();
        let n = header.len();
        if n < 5 || header[..3] != ["index", "id", "kind"] || header[n - 2..] != ["seed", "path"] {
            return Err(bad(
                1,
                format!(
                    "the header is `{}`, expected `index,id,kind,<swept keys>,seed,path`",
                    header.join(",")
                ),
            ));
        }
        let keys = header[3..n - 2].to_vec();
        let mut entries = Vec::new();
        for (i, rec) in r.records().enumerate() {
            let line = i + 2;
            let rec = rec.map_err(|e| bad(line, e.to_string()))?;
            if rec.len() != n {
                return Err(bad(
                    line,
                    format!("{} fields, the header has {n}", rec.len()),
                ));
            }
            let index: usize = rec[0]
                .parse()
                .map_err(|_| bad(line, format!("index = {:?} is not a number", &rec[0])))?;
            if index != entries.len() {
                return Err(bad(
                    line,
                    format!(
                        "index = {index}, expected {} (lines in order)",
                        entries.len()
                    ),
                ));
            }
            let kind = match &rec[2] {
                "scene" => RunKind::Scene,
                "validate" => RunKind::Validate,
                k => {
                    return Err(bad(
                        line,
                        format!("kind = {k:?}: expected scene or validate"),
                    ));
                }
            };
            let seed = match &rec[n - 2] {
                "" => None,
                s => Some(
                    s.parse()
                        .map_err(|_| bad(line, format!("seed = {s:?} is not a number")))?,
                ),
            };
            let id = rec[1].to_string();
            if id.is_empty() || !id.chars().all(|c| c.is_ascii_hexdigit()) {
                return Err(bad(line, format!("id = {id:?} is not a content hash")));
            }
            entries.push(Entry {
                index,
                id,
                kind,
                values: rec.iter().skip(3).take(n - 5).map(str::to_string).collect(),
                seed,
                path: rec[n - 1].to_string(),
            });
        }
        Ok(Self { keys, entries })
    }

    /// The line `index`.
    ///
    /// # Errors
    /// [`CliError::Usage`] naming the index and the valid range.
    pub fn entry(&self, index: usize) -> Result<&Entry, CliError> {
        self.entries.get(index).ok_or_else(|| {
            CliError::Usage(format!(
                "--index {index}: the manifest has {} run(s), indices 0 to {}",
                self.entries.len(),
                self.entries.len().saturating_sub(1)
            ))
        })
    }
}

/// `plan.json`: what the manifest was planned from.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlanInfo {
    /// Layout version ([`FORMAT`]).
    pub format: u32,
    /// The sweep file (or `validation campaign`) it came from, as given.
    pub source: String,
    /// The swept keys.
    pub keys: Vec<String>,
    /// The seeds (`None`: the base scene's own).
    pub seeds: Option<Vec<u64>>,
    /// Combinations × seeds before identical runs were merged.
    pub combinations: usize,
    /// Runs in the manifest.
    pub runs: usize,
    /// Executor limits.
    pub limits: SweepLimits,
}

impl PlanInfo {
    /// Reads `dir/plan.json`.
    ///
    /// # Errors
    /// [`CliError::Refused`] if it is absent or malformed.
    pub fn read(dir: &Path) -> Result<Self, CliError> {
        let path = dir.join(PLAN);
        if !path.is_file() {
            return Err(CliError::Refused(format!(
                "{}: not a sweep folder (it has no {PLAN}); write one with `tamis sweep plan SWEEP.toml --out {}`",
                dir.display(),
                dir.display()
            )));
        }
        serde_json::from_str(&read_text(&path)?).map_err(|e| {
            CliError::Refused(format!(
                "{}: {e} (plan again with `tamis sweep plan … --force` to rewrite it)",
                path.display()
            ))
        })
    }
}

/// Whether [`write_plan`] wrote the folder or found the same plan there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Written {
    /// The plan was written (a new folder, or a different plan replaced with `force`).
    New,
    /// The folder already held this plan; nothing changed (finished runs kept).
    Unchanged,
}

/// Writes a plan into `dir`: the run inputs (`files`, paths relative to `dir`), `plan.json`,
/// and `manifest.csv` last, so an interrupted plan is not a plan. The same plan again changes
/// nothing but rewrites missing inputs; a different plan is refused unless `force` (finished
/// runs are content-addressed, so those still in the new plan are kept and reused).
///
/// # Errors
/// [`CliError::Refused`] for a folder holding another plan or other files, [`CliError::Io`].
pub fn write_plan(
    dir: &Path,
    manifest: &Manifest,
    info: &PlanInfo,
    files: &[(String, String)],
    force: bool,
) -> Result<Written, CliError> {
    let csv = manifest.to_csv()?;
    let json = serde_json::to_string_pretty(info)
        .map_err(|e| CliError::Refused(format!("plan.json: {e}")))?
        + "\n";
    let manifest_path = dir.join(MANIFEST);
    let mut outcome = Written::New;
    if manifest_path.is_file() {
        let old_csv = read_text(&manifest_path)?;
        let old_json = std::fs::read_to_string(dir.join(PLAN)).unwrap_or_default();
        if old_csv == csv && old_json == json {
            outcome = Written::Unchanged;
        } else if !force {
            let old_runs = old_csv.lines().count().saturating_sub(1);
            let what = if old_csv == csv {
                "the same runs with other executor limits".to_string()
            } else {
                format!("{old_runs} run(s), this plan {}", manifest.entries.len())
            };
            return Err(CliError::Refused(format!(
                "{}: holds another sweep plan ({what}); choose another --out, or replace the plan with --force (finished runs that the new plan also has are kept)",
                dir.display()
            )));
        }
    } else if !force
        && let Ok(mut d) = std::fs::read_dir(dir)
        && d.next().is_some()
    {
        return Err(CliError::Refused(format!(
            "{}: the folder is not empty and holds no sweep plan; choose an empty or new --out folder (or --force to plan into it anyway)",
            dir.display()
        )));
    }
    create_dir(dir)?;
    for (rel, text) in files {
        let p = dir.join(rel);
        if outcome == Written::Unchanged && p.is_file() {
            continue;
        }
        if let Some(parent) = p.parent() {
            create_dir(parent)?;
        }
        write_file(&p, text)?;
    }
    if outcome == Written::New {
        write_file(&dir.join(PLAN), &json)?;
        write_file(&manifest_path, &csv)?;
    }
    Ok(outcome)
}

/// `DIR/runs/<id>`: where a run's status, attempts and result live.
pub fn run_dir(dir: &Path, id: &str) -> PathBuf {
    dir.join("runs").join(id)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn manifest() -> Manifest {
        Manifest {
            keys: vec!["contact.e_pg".into(), "engine".into()],
            entries: vec![
                Entry {
                    index: 0,
                    id: "ab12".into(),
                    kind: RunKind::Scene,
                    values: vec!["0.5".into(), "event".into()],
                    seed: Some(1),
                    path: "scenes/ab12.toml".into(),
                },
                Entry {
                    index: 1,
                    id: "cd34".into(),
                    kind: RunKind::Validate,
                    values: vec!["0.9".into(), "soft".into()],
                    seed: None,
                    path: "runs/cd34/spec.json".into(),
                },
            ],
        }
    }

    #[test]
    fn the_manifest_round_trips_and_a_bad_line_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let m = manifest();
        std::fs::write(dir.path().join(MANIFEST), m.to_csv().unwrap()).unwrap();
        assert_eq!(Manifest::read(dir.path()).unwrap(), m);
        let e = m.entry(5).unwrap_err().to_string();
        assert!(e.contains("--index 5") && e.contains("0 to 1"), "{e}");
        let text = m.to_csv().unwrap().replace(",validate,", ",other,");
        std::fs::write(dir.path().join(MANIFEST), text).unwrap();
        let e = Manifest::read(dir.path()).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("kind"), "{e}");
    }
}
