//! `tamis sweep status` and `tamis sweep collect`: where every run of a sweep stands, and the
//! finished runs gathered into one table beside their swept values and seeds, the means and
//! standard errors over seeds per point, and SVG plots of a summary field against a swept key.
//!
//! ```text
//! DIR/results.csv   index,id,<swept keys>,seed,status,<every summary field>  (one row per run)
//! DIR/points.csv    <swept keys>,runs,done,<field>_mean,<field>_sem,<field>_n …  (one row per point)
//! DIR/timings.csv   index,id,wall_s,ns_per_particle_step,…  (what depends on the machine)
//! DIR/plots/<field>_vs_<key>.svg
//! ```
//!
//! Numbers are written in the shortest form that reads back to the same `f64`
//! ([`crate::output::Num`]); `results.csv` holds no wall times, so two executors of the same
//! plan write it byte for byte the same. Runs not done keep their row (status `missing`,
//! `running`, `failed`) and are listed in the report: none is dropped silently.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::de::{Deserializer, MapAccess, Visitor};
use serde_json::Value;

use super::manifest::{Entry, Manifest, RunKind, run_dir};
use super::task::{RESULT, RunStatus, read_spec, run_status, store};
use super::{create_dir, write_file};
use crate::CliError;
use crate::output::Num;

/// Summary fields that depend on the machine, not on the run: kept out of `results.csv`
/// (in `timings.csv`), so tables of the same plan compare bit for bit.
pub const TIMING_FIELDS: [&str; 4] = ["wall_s", "ns_per_particle_step", "ns_per_event", "phase_ns"];

/// The field plotted when no `--plot` is given.
pub const DEFAULT_FIELD: &str = "mean_transit_time_s";

/// Where every run of a sweep stands.
#[derive(Debug, Clone, Default)]
pub struct StatusReport {
    /// Runs in the manifest.
    pub total: usize,
    /// Finished runs.
    pub done: usize,
    /// Runs a task is running.
    pub running: Vec<(usize, String, String)>,
    /// Failed runs: index, id, error line.
    pub failed: Vec<(usize, String, String)>,
    /// Runs no task has finished: index, id.
    pub missing: Vec<(usize, String)>,
}

impl StatusReport {
    /// The report as lines: the counts, then each failed and running run.
    pub fn lines(&self) -> Vec<String> {
        let mut v = vec![format!(
            "{} runs: {} done, {} running, {} failed, {} missing",
            self.total,
            self.done,
            self.running.len(),
            self.failed.len(),
            self.missing.len()
        )];
        v.extend(
            self.failed
                .iter()
                .map(|(i, id, m)| format!("failed  {i} {id}: {m}")),
        );
        v.extend(
            self.running
                .iter()
                .map(|(i, id, m)| format!("running {i} {id}: {m}")),
        );
        v
    }
}

/// `tamis sweep status DIR`.
///
/// # Errors
/// As [`Manifest::read`].
pub fn status(dir: &Path) -> Result<StatusReport, CliError> {
    let manifest = Manifest::read(dir)?;
    let mut r = StatusReport {
        total: manifest.entries.len(),
        ..StatusReport::default()
    };
    for e in &manifest.entries {
        match run_status(dir, e) {
            RunStatus::Done => r.done += 1,
            RunStatus::Running { host, pid } => {
                r.running
                    .push((e.index, e.id.clone(), format!("pid {pid} on {host}")));
            }
            RunStatus::Failed(m) => r.failed.push((e.index, e.id.clone(), m)),
            RunStatus::Missing => r.missing.push((e.index, e.id.clone())),
        }
    }
    Ok(r)
}

/// What `collect` wrote.
#[derive(Debug, Clone, Default)]
pub struct CollectReport {
    /// `results.csv`.
    pub results: PathBuf,
    /// `points.csv`.
    pub points: PathBuf,
    /// `timings.csv`.
    pub timings: PathBuf,
    /// The SVG plots written.
    pub plots: Vec<PathBuf>,
    /// Plots not drawn, and why.
    pub notes: Vec<String>,
    /// Runs in the manifest.
    pub total: usize,
    /// Runs not done: index, id, status and error line.
    pub not_done: Vec<(usize, String, String)>,
}

/// A summary's fields in the file's order.
struct Ordered(Vec<(String, Value)>);

impl<'de> serde::Deserialize<'de> for Ordered {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Ordered;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a JSON object")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Ordered, A::Error> {
                let mut v = Vec::new();
                while let Some(entry) = m.next_entry::<String, Value>()? {
                    v.push(entry);
                }
                Ok(Ordered(v))
            }
        }
        d.deserialize_map(V)
    }
}

/// One cell: numbers in their shortest round-trip form, arrays of numbers as `[a;b]` (only
/// the timing array has one), strings as they are, lists of strings joined by `; `.
fn cell(v: &Value) -> String {
    match v {
        Value::Null => String::new(),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => number(n),
        Value::String(s) => s.clone(),
        Value::Array(a) => {
            a.iter()
                .map(cell)
                .collect::<Vec<_>>()
                .join(if a.iter().all(Value::is_number) {
                    ";"
                } else {
                    "; "
                })
        }
        Value::Object(_) => v.to_string(),
    }
}

fn number(n: &serde_json::Number) -> String {
    if let Some(i) = n.as_i64() {
        i.to_string()
    } else if let Some(u) = n.as_u64() {
        u.to_string()
    } else {
        Num(n.as_f64().unwrap_or(f64::NAN)).to_string()
    }
}

/// The fields of a finished run: a scene run's `summary.json`; a validation run's record
/// (its end and the summary of its records).
fn fields(dir: &Path, e: &Entry) -> Result<Vec<(String, Value)>, CliError> {
    match e.kind {
        RunKind::Scene => {
            let p = run_dir(dir, &e.id).join(RESULT).join("summary.json");
            let text = std::fs::read_to_string(&p).map_err(|err| CliError::io(&p, err))?;
            let o: Ordered = serde_json::from_str(&text).map_err(|err| {
                CliError::Refused(format!(
                    "{}: {err}; run the task again (`tamis sweep task {} --index {}`)",
                    p.display(),
                    dir.display(),
                    e.index
                ))
            })?;
            Ok(o.0)
        }
        RunKind::Validate => {
            let spec = read_spec(dir, e)?;
            let r = store(dir)?.load(&spec.key()).ok_or_else(|| {
                CliError::Refused(format!("validation run {}: no record in the store", e.id))
            })?;
            let summary = serde_json::to_value(&r.summary)
                .map_err(|err| CliError::Refused(format!("run {}: {err}", e.id)))?;
            let mut v = vec![
                ("engine".to_string(), Value::from(r.engine.clone())),
                ("stop".to_string(), Value::from(r.stop.clone())),
                ("simulated_s".to_string(), Value::from(r.simulated_s)),
                ("work".to_string(), Value::from(r.work)),
                ("still_inside".to_string(), Value::from(r.still_inside)),
                ("wall_s".to_string(), Value::from(r.wall_s)),
            ];
            if let Value::Object(m) = summary {
                v.extend(m);
            }
            Ok(v)
        }
    }
}

fn csv_text(rows: &[Vec<String>]) -> Result<String, CliError> {
    let fail = |e: &dyn std::fmt::Display| CliError::Refused(format!("CSV: {e}"));
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.write_record(r).map_err(|e| fail(&e))?;
    }
    let bytes = w.into_inner().map_err(|e| fail(&e))?;
    String::from_utf8(bytes).map_err(|e| fail(&e))
}

/// A plotted point: the swept key's value, the mean and its standard error.
type PlotPoint = (f64, f64, f64);

/// A point: the swept values shared by runs that differ only by their seed.
struct Point {
    values: Vec<String>,
    runs: usize,
    done: Vec<usize>,
}

/// `tamis sweep collect DIR [--plot FIELD:KEY]…`: writes `results.csv`, `points.csv`,
/// `timings.csv` and the plots (default: [`DEFAULT_FIELD`] against every numeric swept key).
///
/// # Errors
/// As [`Manifest::read`]; [`CliError::Usage`] for a `--plot` naming an unknown field or key;
/// [`CliError::Refused`] for a finished run whose summary is unreadable; [`CliError::Io`].
pub fn collect(dir: &Path, plots: &[String]) -> Result<CollectReport, CliError> {
    let manifest = Manifest::read(dir)?;
    let keys = &manifest.keys;
    let mut report = CollectReport {
        total: manifest.entries.len(),
        ..CollectReport::default()
    };
    // Fields of the finished runs, and every field name in first-seen order.
    let mut per_run: Vec<Option<BTreeMap<String, Value>>> = Vec::new();
    let mut names: Vec<String> = Vec::new();
    for e in &manifest.entries {
        let st = run_status(dir, e);
        if st != RunStatus::Done {
            let why = match &st {
                RunStatus::Failed(m) => format!("failed: {m}"),
                RunStatus::Running { host, pid } => format!("running (pid {pid} on {host})"),
                _ => "missing".into(),
            };
            report.not_done.push((e.index, e.id.clone(), why));
            per_run.push(None);
            continue;
        }
        let f = fields(dir, e)?;
        for (k, _) in &f {
            if !names.contains(k) {
                names.push(k.clone());
            }
        }
        per_run.push(Some(f.into_iter().collect()));
    }
    let (timing, table): (Vec<String>, Vec<String>) = names
        .into_iter()
        .partition(|n| TIMING_FIELDS.contains(&n.as_str()));
    // results.csv and timings.csv.
    let mut head: Vec<String> = vec!["index".into(), "id".into()];
    head.extend(keys.iter().cloned());
    head.extend(["seed".to_string(), "status".to_string()]);
    let mut results = vec![head.iter().cloned().chain(table.iter().cloned()).collect()];
    let mut timings = vec![
        ["index".to_string(), "id".to_string()]
            .into_iter()
            .chain(timing.iter().cloned())
            .collect::<Vec<_>>(),
    ];
    for (e, f) in manifest.entries.iter().zip(&per_run) {
        let mut row = vec![e.index.to_string(), e.id.clone()];
        row.extend(e.values.iter().cloned());
        row.push(e.seed.map(|s| s.to_string()).unwrap_or_default());
        match f {
            Some(f) => {
                row.push("done".into());
                row.extend(table.iter().map(|k| f.get(k).map(cell).unwrap_or_default()));
                let mut t = vec![e.index.to_string(), e.id.clone()];
                t.extend(
                    timing
                        .iter()
                        .map(|k| f.get(k).map(cell).unwrap_or_default()),
                );
                timings.push(t);
            }
            None => {
                let st = report
                    .not_done
                    .iter()
                    .find(|(i, _, _)| *i == e.index)
                    .map_or("missing", |(_, _, w)| {
                        w.split(':').next().unwrap_or("missing")
                    });
                let st = st.split(' ').next().unwrap_or(st).to_string();
                row.push(st);
                row.extend(table.iter().map(|_| String::new()));
            }
        }
        results.push(row);
    }
    report.results = dir.join("results.csv");
    write_file(&report.results, &csv_text(&results)?)?;
    report.timings = dir.join("timings.csv");
    write_file(&report.timings, &csv_text(&timings)?)?;

    // points.csv: the numeric fields' means and standard errors over the seeds of a point.
    let numeric: Vec<String> = table
        .iter()
        .filter(|k| {
            per_run
                .iter()
                .flatten()
                .any(|f| f.get(*k).is_some_and(Value::is_number))
        })
        .cloned()
        .collect();
    let mut points: Vec<Point> = Vec::new();
    for (e, f) in manifest.entries.iter().zip(&per_run) {
        let p = match points.iter_mut().position(|p| p.values == e.values) {
            Some(i) => &mut points[i],
            None => {
                points.push(Point {
                    values: e.values.clone(),
                    runs: 0,
                    done: Vec::new(),
                });
                points.last_mut().expect("just pushed")
            }
        };
        p.runs += 1;
        if f.is_some() {
            p.done.push(e.index);
        }
    }
    let stats = |p: &Point, k: &str| -> (f64, f64, usize) {
        let xs: Vec<f64> = p
            .done
            .iter()
            .filter_map(|&i| per_run[i].as_ref()?.get(k)?.as_f64())
            .collect();
        mean_sem(&xs)
    };
    let mut head: Vec<String> = keys.clone();
    head.extend(["runs".to_string(), "done".to_string()]);
    for k in &numeric {
        head.extend([format!("{k}_mean"), format!("{k}_sem"), format!("{k}_n")]);
    }
    let mut rows = vec![head];
    for p in &points {
        let mut row = p.values.clone();
        row.extend([p.runs.to_string(), p.done.len().to_string()]);
        for k in &numeric {
            let (m, s, n) = stats(p, k);
            let show = |x: f64| {
                if x.is_finite() {
                    Num(x).to_string()
                } else {
                    String::new()
                }
            };
            row.extend([show(m), show(s), n.to_string()]);
        }
        rows.push(row);
    }
    report.points = dir.join("points.csv");
    write_file(&report.points, &csv_text(&rows)?)?;

    // Plots.
    let requests: Vec<(String, String)> = if plots.is_empty() {
        let numeric_keys: Vec<&String> = keys
            .iter()
            .enumerate()
            .filter(|(j, _)| points.iter().all(|p| p.values[*j].parse::<f64>().is_ok()))
            .map(|(_, k)| k)
            .collect();
        if !numeric.iter().any(|k| k == DEFAULT_FIELD) {
            report.notes.push(format!(
                "no plot: no finished run has {DEFAULT_FIELD} (plot another field with --plot FIELD:KEY)"
            ));
            Vec::new()
        } else {
            if numeric_keys.is_empty() {
                report
                    .notes
                    .push("no plot: no swept key has numeric values".into());
            }
            numeric_keys
                .into_iter()
                .map(|k| (DEFAULT_FIELD.to_string(), k.clone()))
                .collect()
        }
    } else {
        plots
            .iter()
            .map(|r| parse_plot(r, &numeric, keys, &table))
            .collect::<Result<_, _>>()?
    };
    if !requests.is_empty() {
        create_dir(&dir.join("plots"))?;
    }
    for (field, key) in requests {
        let j = keys.iter().position(|k| *k == key).unwrap_or(0);
        // One series per combination of the other swept keys.
        let mut series: Vec<(String, Vec<PlotPoint>)> = Vec::new();
        for p in &points {
            let Ok(x) = p.values[j].parse::<f64>() else {
                return Err(CliError::Usage(format!(
                    "--plot {field}:{key}: {key} = {:?} is not a number; plot against a numeric swept key",
                    p.values[j]
                )));
            };
            let (m, s, n) = stats(p, &field);
            if n == 0 {
                continue;
            }
            let label = keys
                .iter()
                .zip(&p.values)
                .enumerate()
                .filter(|(i, _)| *i != j)
                .map(|(_, (k, v))| format!("{k} = {v}"))
                .collect::<Vec<_>>()
                .join(", ");
            let label = if label.is_empty() {
                field.clone()
            } else {
                label
            };
            let e = if s.is_finite() { s } else { 0.0 };
            match series.iter_mut().find(|(l, _)| *l == label) {
                Some((_, pts)) => pts.push((x, m, e)),
                None => series.push((label, vec![(x, m, e)])),
            }
        }
        let series: Vec<crate::svg::Series> = series
            .into_iter()
            .map(|(l, mut pts)| {
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                crate::svg::Series::new(l, pts)
            })
            .collect();
        let path =
            dir.join("plots")
                .join(format!("{}_vs_{}.svg", file_part(&field), file_part(&key)));
        let axes = crate::svg::Axes::new(
            format!("{field} against {key} (mean ± standard error over seeds)"),
            key.clone(),
            field.clone(),
        );
        match crate::svg::xy(&path, &axes, &series) {
            Ok(()) => report.plots.push(path),
            Err(e) => report.notes.push(format!("no plot: {e}")),
        }
    }
    Ok(report)
}

/// Mean, standard error of the mean (NaN below two values) and count.
fn mean_sem(xs: &[f64]) -> (f64, f64, usize) {
    let n = xs.len();
    if n == 0 {
        return (f64::NAN, f64::NAN, 0);
    }
    let m = xs.iter().sum::<f64>() / n as f64;
    if n < 2 {
        return (m, f64::NAN, n);
    }
    let var = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1) as f64;
    (m, (var / n as f64).sqrt(), n)
}

/// `FIELD:KEY` of `--plot`, checked against the collected fields and the swept keys.
fn parse_plot(
    r: &str,
    numeric: &[String],
    keys: &[String],
    all: &[String],
) -> Result<(String, String), CliError> {
    let Some((field, key)) = r.split_once(':') else {
        return Err(CliError::Usage(format!(
            "--plot {r}: write FIELD:KEY, e.g. --plot {DEFAULT_FIELD}:{}",
            keys.first().map_or("KEY", String::as_str)
        )));
    };
    if !numeric.iter().any(|n| n == field) {
        let why = if all.iter().any(|n| n == field) {
            "is not numeric"
        } else {
            "is not a field of the collected summaries"
        };
        return Err(CliError::Usage(format!(
            "--plot {r}: `{field}` {why}; numeric fields: {}",
            numeric.join(", ")
        )));
    }
    if !keys.iter().any(|k| k == key) {
        return Err(CliError::Usage(format!(
            "--plot {r}: `{key}` is not a swept key; swept keys: {}",
            if keys.is_empty() {
                "none".to_string()
            } else {
                keys.join(", ")
            }
        )));
    }
    Ok((field.to_string(), key.to_string()))
}

/// A key or field as part of a file name.
fn file_part(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect::<String>()
        .trim_matches('_')
        .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn means_and_standard_errors() {
        let (m, s, n) = mean_sem(&[1.0, 2.0, 3.0]);
        assert_eq!((m, n), (2.0, 3));
        assert!((s - (1.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert!(mean_sem(&[4.0]).1.is_nan());
        assert_eq!(file_part("blobs[0].diameter"), "blobs_0__diameter");
    }

    #[test]
    fn cells_round_trip_floats() {
        let v: Value = serde_json::from_str("[0.1, 1e-7, 3, null, \"a\"]").unwrap();
        let a = v.as_array().unwrap();
        assert_eq!(cell(&a[0]), "0.1");
        assert_eq!(cell(&a[1]), "1e-7");
        assert_eq!(cell(&a[2]), "3");
        assert_eq!(cell(&a[3]), "");
        assert_eq!(cell(&a[4]), "a");
    }
}
