//! `tamis sweep plan`: a sweep file — a base scene, scene keys swept over lists or ranges,
//! seeds, executor limits — expanded into its Cartesian product × seeds, every run validated
//! as a scene, written as one resolved scene per run named by its content hash, and the
//! manifest. [`export_runs`] writes a validation campaign into the same kind of folder.
//!
//! ```toml
//! base = "scene.toml"            # relative to this file; absent = the thesis default scene
//! seeds = [1, 2, 3]              # or an integer k: 1..=k; absent = the base scene's seeds
//! set = ["stop.time_cap=2"]      # optional fixed overrides, applied before the swept keys
//! [sweep]
//! "bed.height_over_d" = [3, 4]
//! "contact.e_pg" = { from = 0.5, to = 0.9, steps = 3 }
//! [slurm]                        # optional executor limits
//! time = "00:30:00"
//! mem = "1G"
//! max_parallel = 50
//! partition = "short"
//! ```

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};
use tamis::scene::{BedSpec, SceneFile};
use toml::{Table, Value};

use super::manifest::{Entry, FORMAT, Manifest, PlanInfo, RunKind, Written, write_plan};
use super::{SweepLimits, read_text};
use crate::CliError;

/// The keys a sweep file may have at its top level.
const TOP_KEYS: [&str; 5] = ["base", "seeds", "set", "sweep", "slurm"];

/// Most runs one plan may expand to (a typo in a range's `steps` should not write a million
/// files).
pub const MAX_RUNS: usize = 100_000;

/// A parsed sweep file.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepFile {
    /// The file as named in messages.
    pub origin: String,
    /// The base scene file (resolved against the sweep file's folder); `None` = the default.
    pub base: Option<PathBuf>,
    /// Seeds applied with `Scene::reseed`; `None` = the base scene's own.
    pub seeds: Option<Vec<u64>>,
    /// Fixed `key=value` overrides applied to the base before the swept keys.
    pub set: Vec<String>,
    /// The swept keys and their values, in the file's key order.
    pub axes: Vec<(String, Vec<Value>)>,
    /// Executor limits.
    pub limits: SweepLimits,
}

impl SweepFile {
    /// Reads and parses a sweep file.
    ///
    /// # Errors
    /// [`CliError::Io`] if unreadable, else as [`SweepFile::parse`].
    pub fn read(path: &Path) -> Result<Self, CliError> {
        let text = read_text(path)?;
        let folder = path.parent().unwrap_or(Path::new(""));
        Self::parse(&text, &path.display().to_string(), folder)
    }

    /// Parses a sweep file's `text` (named `origin` in messages); `base` is resolved against
    /// `folder`.
    ///
    /// # Errors
    /// [`CliError::Refused`] naming the file, the key, its value and the accepted forms.
    pub fn parse(text: &str, origin: &str, folder: &Path) -> Result<Self, CliError> {
        let bad = |key: &str, what: String| CliError::Refused(format!("{origin}: {key}: {what}"));
        let table: Table = text.parse().map_err(|e: toml::de::Error| {
            CliError::Refused(format!("{origin}: {}", e.to_string().trim()))
        })?;
        for k in table.keys() {
            if !TOP_KEYS.contains(&k.as_str()) {
                return Err(bad(
                    k,
                    format!(
                        "unknown key; valid keys at the top level: {}",
                        TOP_KEYS.join(", ")
                    ),
                ));
            }
        }
        let base = match table.get("base") {
            None => None,
            Some(Value::String(s)) if !s.trim().is_empty() => Some(folder.join(s)),
            Some(v) => {
                return Err(bad(
                    "base",
                    format!(
                        "{v} is not a scene file name; write base = \"scene.toml\" (relative to the sweep file), or leave it out for the default scene"
                    ),
                ));
            }
        };
        let seeds = match table.get("seeds") {
            None => None,
            Some(v) => Some(parse_seeds(v).map_err(|w| bad("seeds", format!("{v}: {w}")))?),
        };
        let set = match table.get("set") {
            None => Vec::new(),
            Some(Value::Array(a)) => a
                .iter()
                .map(|v| match v {
                    Value::String(s) => Ok(s.clone()),
                    other => Err(bad(
                        "set",
                        format!("{other} is not a \"key=value\" string, e.g. set = [\"stop.time_cap=2\"]"),
                    )),
                })
                .collect::<Result<_, _>>()?,
            Some(v) => {
                return Err(bad(
                    "set",
                    format!("{v}: write a list of \"key=value\" strings, e.g. set = [\"stop.time_cap=2\"]"),
                ));
            }
        };
        let mut axes = Vec::new();
        match table.get("sweep") {
            None => {}
            Some(Value::Table(t)) => {
                for (key, v) in t {
                    let at = format!("sweep.\"{key}\"");
                    let values = parse_axis(v).map_err(|w| bad(&at, format!("{v}: {w}")))?;
                    axes.push((key.clone(), values));
                }
            }
            Some(v) => {
                return Err(bad(
                    "sweep",
                    format!(
                        "{v}: write a [sweep] table of scene keys, e.g. \"contact.e_pg\" = [0.6, 0.9]"
                    ),
                ));
            }
        }
        let limits = match table.get("slurm") {
            None => SweepLimits::default(),
            Some(v @ Value::Table(_)) => v.clone().try_into().map_err(|e: toml::de::Error| {
                bad(
                    "slurm",
                    format!(
                        "{}; valid keys: time, mem, max_parallel, partition",
                        e.message().trim()
                    ),
                )
            })?,
            Some(v) => {
                return Err(bad(
                    "slurm",
                    format!("{v}: write a [slurm] table (time, mem, max_parallel, partition)"),
                ));
            }
        };
        limits.check(origin)?;
        Ok(Self {
            origin: origin.to_string(),
            base,
            seeds,
            set,
            axes,
            limits,
        })
    }

    /// The swept keys.
    pub fn keys(&self) -> Vec<String> {
        self.axes.iter().map(|(k, _)| k.clone()).collect()
    }

    /// Every combination of the swept values (the last key varies fastest); one empty
    /// combination when nothing is swept.
    pub fn combinations(&self) -> Vec<Vec<&Value>> {
        let mut out: Vec<Vec<&Value>> = vec![Vec::new()];
        for (_, values) in &self.axes {
            out = out
                .into_iter()
                .flat_map(|c| {
                    values.iter().map(move |v| {
                        let mut c = c.clone();
                        c.push(v);
                        c
                    })
                })
                .collect();
        }
        out
    }
}

fn parse_seeds(v: &Value) -> Result<Vec<u64>, String> {
    let seed = |v: &Value| match v {
        Value::Integer(i) if *i >= 0 => Ok(*i as u64),
        _ => Err(format!(
            "{v} is not a seed (an integer >= 0); write seeds = [1, 2, 3] or seeds = 3 for 1..=3"
        )),
    };
    match v {
        Value::Integer(k) if (1..=MAX_RUNS as i64).contains(k) => Ok((1..=*k as u64).collect()),
        Value::Integer(_) => Err(format!(
            "an integer k means seeds 1..=k and must lie in [1, {MAX_RUNS}]"
        )),
        Value::Array(a) if !a.is_empty() => a.iter().map(seed).collect(),
        _ => Err("write seeds = [1, 2, 3] (a non-empty list) or seeds = 3 (1..=3)".into()),
    }
}

fn parse_axis(v: &Value) -> Result<Vec<Value>, String> {
    let form = "write a list [a, b, …] or a range { from = a, to = b, steps = n }";
    match v {
        Value::Array(a) if !a.is_empty() => {
            if a.iter().any(|x| matches!(x, Value::Table(_))) {
                return Err(format!("a swept value cannot be a table; {form}"));
            }
            Ok(a.clone())
        }
        Value::Array(_) => Err(format!("an empty list sweeps nothing; {form}")),
        Value::Table(t) => {
            for k in t.keys() {
                if !["from", "to", "steps"].contains(&k.as_str()) {
                    return Err(format!("unknown key `{k}` in a range; {form}"));
                }
            }
            let num = |k: &str| match t.get(k) {
                Some(Value::Integer(i)) => Ok((*i as f64, true)),
                Some(Value::Float(f)) if f.is_finite() => Ok((*f, false)),
                Some(x) => Err(format!("{k} = {x} is not a finite number; {form}")),
                None => Err(format!("the range has no `{k}`; {form}")),
            };
            let (from, fi) = num("from")?;
            let (to, ti) = num("to")?;
            let steps = match t.get("steps") {
                Some(Value::Integer(n)) if (1..=MAX_RUNS as i64).contains(n) => *n as usize,
                Some(x) => {
                    return Err(format!(
                        "steps = {x}: the number of values, an integer in [1, {MAX_RUNS}]"
                    ));
                }
                None => return Err(format!("the range has no `steps`; {form}")),
            };
            let xs: Vec<f64> = (0..steps)
                .map(|i| {
                    if i + 1 == steps && steps > 1 {
                        to
                    } else {
                        from + (to - from) * i as f64 / (steps.max(2) - 1) as f64
                    }
                })
                .collect();
            // Integer ends and integer steps stay integers (a particle count can be swept).
            let ints = fi && ti && xs.iter().all(|x| x.fract() == 0.0);
            Ok(xs
                .into_iter()
                .map(|x| {
                    if ints {
                        Value::Integer(x as i64)
                    } else {
                        Value::Float(x)
                    }
                })
                .collect())
        }
        _ => Err(form.to_string()),
    }
}

/// A swept value as TOML (the `--set` value).
fn toml_text(v: &Value) -> String {
    match v {
        // `Value`'s display writes floats in TOML's form (`1.0`, `inf`); the shortest
        // round-trip digits are kept.
        Value::Float(f) if f.is_finite() && f.fract() == 0.0 && f.abs() < 1e15 => {
            format!("{f:.1}")
        }
        other => other.to_string(),
    }
}

/// A swept value as the manifest shows it: strings without quotes.
fn cell_text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        other => toml_text(other),
    }
}

/// The hex SHA-256 (first 12 bytes) of a resolved scene: a scene run's id.
pub fn content_id(resolved: &str) -> String {
    let d = Sha256::digest(resolved.as_bytes());
    d.iter().take(12).map(|b| format!("{b:02x}")).collect()
}

/// What a plan wrote.
#[derive(Debug, Clone)]
pub struct PlanReport {
    /// The sweep folder.
    pub dir: PathBuf,
    /// Combinations × seeds.
    pub combinations: usize,
    /// Distinct runs (identical combinations merged).
    pub runs: usize,
    /// The folder already held this plan: nothing was changed.
    pub unchanged: bool,
    /// The scenes' warnings, each once, with how many runs have it.
    pub warnings: Vec<String>,
}

/// `tamis sweep plan SWEEP.toml --out DIR`.
///
/// # Errors
/// [`CliError::Refused`] for a malformed sweep file; [`CliError::Scene`] for a combination the
/// scene refuses (the message names the key, the value and the combination); as
/// [`write_plan`] for the folder.
pub fn plan(sweep_path: &Path, out: &Path, force: bool) -> Result<PlanReport, CliError> {
    let sweep = SweepFile::read(sweep_path)?;
    let (base_text, base_origin, base_folder) = match &sweep.base {
        Some(p) => (
            read_text(p).map_err(|e| {
                CliError::Refused(format!(
                    "{}: base = {:?}: {e} (the base scene is relative to the sweep file)",
                    sweep.origin,
                    p.display().to_string()
                ))
            })?,
            p.display().to_string(),
            p.parent().map(Path::to_path_buf).unwrap_or_default(),
        ),
        None => (
            String::new(),
            "default scene".to_string(),
            sweep_path
                .parent()
                .map(Path::to_path_buf)
                .unwrap_or_default(),
        ),
    };
    let combos = sweep.combinations();
    let seeds: Vec<Option<u64>> = match &sweep.seeds {
        Some(s) => s.iter().copied().map(Some).collect(),
        None => vec![None],
    };
    let total = combos.len().saturating_mul(seeds.len());
    if total > MAX_RUNS {
        return Err(CliError::Refused(format!(
            "{}: the sweep expands to {total} runs, more than {MAX_RUNS}; sweep fewer values or split it into several plans",
            sweep.origin
        )));
    }
    let keys = sweep.keys();
    let mut entries: Vec<Entry> = Vec::new();
    let mut files = Vec::new();
    let mut seen = BTreeSet::new();
    let mut warnings: BTreeMap<String, usize> = BTreeMap::new();
    for combo in &combos {
        let mut set = sweep.set.clone();
        set.extend(
            keys.iter()
                .zip(combo)
                .map(|(k, v)| format!("{k}={}", toml_text(v))),
        );
        for seed in &seeds {
            let desc = describe(&keys, combo, *seed);
            let at = |e: &dyn std::fmt::Display| {
                CliError::Scene(format!("{}: run {desc}: {e}", sweep.origin))
            };
            let mut file = SceneFile::parse(&base_text, &base_origin, &set).map_err(|e| at(&e))?;
            if let Some(s) = seed {
                file.scene.reseed(*s);
            }
            if let BedSpec::File { path, .. } = &mut file.scene.bed
                && Path::new(path.as_str()).is_relative()
            {
                *path = base_folder.join(&*path).display().to_string();
            }
            let built = file.build().map_err(|e| at(&e))?;
            for w in built.warnings {
                *warnings.entry(w).or_default() += 1;
            }
            let body = file.scene.to_toml_resolved().map_err(|e| at(&e))?;
            let id = content_id(&body);
            if !seen.insert(id.clone()) {
                continue;
            }
            let rel = format!("scenes/{id}.toml");
            files.push((
                rel.clone(),
                format!(
                    "# tamis sweep run {id} ({desc}), planned from {}; the id is the SHA-256 of the text below\n{body}",
                    sweep.origin
                ),
            ));
            entries.push(Entry {
                index: entries.len(),
                id,
                kind: RunKind::Scene,
                values: combo.iter().map(|v| cell_text(v)).collect(),
                seed: *seed,
                path: rel,
            });
        }
    }
    let manifest = Manifest { keys, entries };
    let info = PlanInfo {
        format: FORMAT,
        source: sweep.origin.clone(),
        keys: manifest.keys.clone(),
        seeds: sweep.seeds.clone(),
        combinations: total,
        runs: manifest.entries.len(),
        limits: sweep.limits.clone(),
    };
    let written = write_plan(out, &manifest, &info, &files, force)?;
    Ok(PlanReport {
        dir: out.to_path_buf(),
        combinations: total,
        runs: manifest.entries.len(),
        unchanged: written == Written::Unchanged,
        warnings: warnings
            .into_iter()
            .map(|(w, n)| format!("{w} ({n} run(s))"))
            .collect(),
    })
}

fn describe(keys: &[String], combo: &[&Value], seed: Option<u64>) -> String {
    let mut parts: Vec<String> = keys
        .iter()
        .zip(combo)
        .map(|(k, v)| format!("{k} = {}", toml_text(v)))
        .collect();
    if let Some(s) = seed {
        parts.push(format!("seed {s}"));
    }
    if parts.is_empty() {
        "the base scene".into()
    } else {
        parts.join(", ")
    }
}

/// Writes a validation campaign as a sweep folder: one `runs/<key>/spec.json` per distinct run
/// (`RunSpec::to_text`) and a manifest of `kind = validate` lines, so the campaign runs on any
/// executor; each task stores its record in `dir/store` (`tamis_validate::Store`). Exporting
/// the same campaign again changes nothing; a different one is refused (see
/// [`export_runs_with`] to replace it).
///
/// # Errors
/// [`CliError::Refused`] when a spec cannot be written out or the folder holds another plan;
/// [`CliError::Io`].
pub fn export_runs(
    dir: &Path,
    specs: &[tamis_validate::RunSpec],
    limits: &SweepLimits,
) -> Result<PlanReport, CliError> {
    export_runs_with(dir, specs, limits, false)
}

/// [`export_runs`], replacing another plan in `dir` when `force`.
///
/// # Errors
/// As [`export_runs`].
pub fn export_runs_with(
    dir: &Path,
    specs: &[tamis_validate::RunSpec],
    limits: &SweepLimits,
    force: bool,
) -> Result<PlanReport, CliError> {
    limits.check("the export's limits")?;
    let mut entries = Vec::new();
    let mut files = Vec::new();
    let mut seen = BTreeSet::new();
    for (i, spec) in specs.iter().enumerate() {
        let key = spec.key().0;
        if !seen.insert(key.clone()) {
            continue;
        }
        let text = spec.to_text().map_err(|e| {
            CliError::Refused(format!(
                "validation run {i} ({}): cannot be written out: {e}",
                tamis_validate::campaign::describe(&spec.scene)
            ))
        })?;
        let rel = format!("runs/{key}/spec.json");
        files.push((rel.clone(), text + "\n"));
        let seed = match spec.scene.bed {
            BedSpec::Powell { seed, .. } => Some(seed),
            BedSpec::File { .. } => None,
        };
        entries.push(Entry {
            index: entries.len(),
            id: key,
            kind: RunKind::Validate,
            values: Vec::new(),
            seed,
            path: rel,
        });
    }
    let manifest = Manifest {
        keys: Vec::new(),
        entries,
    };
    let info = PlanInfo {
        format: FORMAT,
        source: "validation campaign".into(),
        keys: Vec::new(),
        seeds: None,
        combinations: specs.len(),
        runs: manifest.entries.len(),
        limits: limits.clone(),
    };
    let written = write_plan(dir, &manifest, &info, &files, force)?;
    Ok(PlanReport {
        dir: dir.to_path_buf(),
        combinations: specs.len(),
        runs: manifest.entries.len(),
        unchanged: written == Written::Unchanged,
        warnings: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<SweepFile, CliError> {
        SweepFile::parse(text, "s.toml", Path::new(""))
    }

    #[test]
    fn lists_ranges_and_seeds_expand() {
        let s = parse(
            "seeds = 2\n[sweep]\n\"blobs[0].count\" = [10, 20]\n\"contact.e_pg\" = { from = 0.5, to = 0.9, steps = 3 }\n\"n\" = { from = 1, to = 3, steps = 3 }\n",
        )
        .unwrap();
        assert_eq!(s.seeds, Some(vec![1, 2]));
        assert_eq!(s.combinations().len(), 2 * 3 * 3);
        let epg = &s.axes.iter().find(|(k, _)| k == "contact.e_pg").unwrap().1;
        assert_eq!(
            epg,
            &vec![Value::Float(0.5), Value::Float(0.7), Value::Float(0.9)]
        );
        let n = &s.axes.iter().find(|(k, _)| k == "n").unwrap().1;
        assert_eq!(n[1], Value::Integer(2));
        assert_eq!(toml_text(&Value::Float(3.0)), "3.0");
        assert_eq!(toml_text(&Value::Float(0.1)), "0.1");
    }

    #[test]
    fn a_malformed_sweep_file_names_the_key() {
        for (text, key) in [
            ("bogus = 1", "bogus"),
            ("seeds = 0", "seeds"),
            ("seeds = [\"a\"]", "seeds"),
            ("[sweep]\n\"contact.e_pg\" = 0.5", "sweep.\"contact.e_pg\""),
            (
                "[sweep]\n\"contact.e_pg\" = { from = 0.5, steps = 2 }",
                "sweep.\"contact.e_pg\"",
            ),
            ("[slurm]\ntimes = \"1\"", "slurm"),
            ("base = 3", "base"),
        ] {
            let e = parse(text).unwrap_err().to_string();
            assert!(e.starts_with("s.toml: ") && e.contains(key), "{text}: {e}");
        }
    }
}
