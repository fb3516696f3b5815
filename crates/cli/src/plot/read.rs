//! Reading a run folder back: the CSV records `tamis run` writes, checked header by header and
//! row by row, into the engine-neutral [`Observations`] that `tamis-analysis` reads.

use std::path::{Path, PathBuf};

use tamis_core::{DVec3, ExitRecord, MomentSample, Observations, PassageRecord, TrappedRecord};

use super::PlotError;
use crate::info::RunInfo;

// The file names and headers are the writers' (`crate::output`), so the two sides cannot
// drift apart.
pub use crate::output::energy::{ENERGY as ENERGY_CSV, ENERGY_HEADER};
pub use crate::output::moments::{MOMENTS as MOMENTS_CSV, MOMENTS_HEADER};
pub use crate::output::records::{
    EXITS as EXITS_CSV, EXITS_HEADER, PASSAGES as PASSAGES_CSV, PASSAGES_HEADER,
    TRAPPED as TRAPPED_CSV, TRAPPED_HEADER,
};

/// The energy budget against time, one column per term of [`ENERGY_HEADER`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Energy {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// The terms (kinetic … dissipated tangential), each with its column name, J.
    pub terms: Vec<(&'static str, Vec<f64>)>,
    /// The column `total_j`, J.
    pub total: Vec<f64>,
}

/// Everything a run folder holds for the plots.
#[derive(Debug, Clone, PartialEq)]
pub struct RunData {
    /// `run.json`.
    pub info: RunInfo,
    /// The records: exits, first passages, trapped particles, moment samples (`released` from
    /// `run.json`). A file that is absent leaves its part empty and is listed in `absent`.
    pub observations: Observations,
    /// `energy.csv`, if present.
    pub energy: Option<Energy>,
    /// The record files that are absent (switched off in the scene's `[outputs]`).
    pub absent: Vec<&'static str>,
}

impl RunData {
    /// Reads a run folder: `run.json` is required; the CSV files are read when present.
    ///
    /// # Errors
    /// [`PlotError::Info`] for `run.json`; for a CSV file, [`PlotError::Io`],
    /// [`PlotError::Header`] or [`PlotError::Row`] naming the file and line.
    pub fn read(dir: &Path) -> Result<Self, PlotError> {
        let info = RunInfo::read(dir)?;
        let mut obs = Observations::new(info.released);
        let mut absent = Vec::new();
        let mut table = |name: &'static str, header: &'static str| {
            let t = Table::read(&dir.join(name), header)?;
            if t.is_none() {
                absent.push(name);
            }
            Ok::<_, PlotError>(t)
        };
        if let Some(t) = table(EXITS_CSV, EXITS_HEADER)? {
            obs.exits = t.map(|r| {
                Ok(ExitRecord {
                    id: t.id(r, 0)?,
                    time: r.values[1],
                    x: r.values[2],
                    y: r.values[3],
                })
            })?;
        }
        if let Some(t) = table(PASSAGES_CSV, PASSAGES_HEADER)? {
            obs.first_passage = t.map(|r| {
                Ok(PassageRecord {
                    id: t.id(r, 0)?,
                    time: r.values[1],
                })
            })?;
        }
        if let Some(t) = table(TRAPPED_CSV, TRAPPED_HEADER)? {
            obs.trapped = t.map(|r| {
                let v = &r.values;
                Ok(TrappedRecord {
                    id: t.id(r, 0)?,
                    position: DVec3::new(v[1], v[2], v[3]),
                    since: v[4],
                })
            })?;
        }
        if let Some(t) = table(MOMENTS_CSV, MOMENTS_HEADER)? {
            obs.samples = t.map(|r| {
                let v = &r.values;
                Ok(MomentSample {
                    time: v[0],
                    count: t.count(r, 1)?,
                    mean: DVec3::new(v[2], v[3], v[4]),
                    var_z: v[5],
                    var_r: v[6],
                })
            })?;
        }
        // energy.csv is optional by design (soft engine only), so not listed as absent.
        let names: Vec<&'static str> = ENERGY_HEADER.split(',').collect();
        let energy = Table::read(&dir.join(ENERGY_CSV), ENERGY_HEADER)?.map(|t| {
            let col = |k: usize| t.rows.iter().map(|r| r.values[k]).collect::<Vec<f64>>();
            Energy {
                t: col(0),
                terms: (1..names.len() - 1).map(|k| (names[k], col(k))).collect(),
                total: col(names.len() - 1),
            }
        });
        Ok(Self {
            info,
            observations: obs,
            energy,
            absent,
        })
    }
}

/// One data row: its line in the file and its values, all finite.
struct Row {
    line: u64,
    values: Vec<f64>,
}

/// A CSV file of numbers with a known header.
struct Table {
    path: PathBuf,
    header: Vec<&'static str>,
    rows: Vec<Row>,
}

impl Table {
    /// Reads `path` if it exists (`None` if it does not), checking the header and that every
    /// row has one finite number per column.
    fn read(path: &Path, header_line: &'static str) -> Result<Option<Self>, PlotError> {
        let header: Vec<&'static str> = header_line.split(',').collect();
        let file = match std::fs::File::open(path) {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(source) => {
                return Err(PlotError::Io {
                    path: path.to_path_buf(),
                    source,
                });
            }
        };
        let row_err = |line: u64, detail: String| PlotError::Row {
            path: path.to_path_buf(),
            line,
            detail,
        };
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(true)
            // Row lengths are checked below, with a message that names the columns.
            .flexible(true)
            .from_reader(file);
        let found = rdr
            .headers()
            .map_err(|e| row_err(1, e.to_string()))?
            .iter()
            .map(str::trim)
            .collect::<Vec<_>>()
            .join(",");
        if found != header_line {
            return Err(PlotError::Header {
                path: path.to_path_buf(),
                expected: header_line.to_string(),
                found,
            });
        }
        let mut rows = Vec::new();
        for rec in rdr.records() {
            let rec = rec.map_err(|e| {
                let line = e.position().map_or(0, csv::Position::line);
                row_err(line, e.to_string())
            })?;
            let line = rec.position().map_or(0, csv::Position::line);
            if rec.len() != header.len() {
                return Err(row_err(
                    line,
                    format!(
                        "{} fields, expected {} ({})",
                        rec.len(),
                        header.len(),
                        header_line
                    ),
                ));
            }
            let values = rec
                .iter()
                .zip(&header)
                .map(|(s, col)| match s.trim().parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(v),
                    Ok(v) => Err(row_err(line, format!("column {col}: {v} is not finite"))),
                    Err(_) => Err(row_err(
                        line,
                        format!("column {col}: {s:?} is not a number"),
                    )),
                })
                .collect::<Result<Vec<f64>, _>>()?;
            rows.push(Row { line, values });
        }
        Ok(Some(Self {
            path: path.to_path_buf(),
            header: header.to_vec(),
            rows,
        }))
    }

    /// Converts every row with `f`.
    fn map<T>(&self, f: impl Fn(&Row) -> Result<T, PlotError>) -> Result<Vec<T>, PlotError> {
        self.rows.iter().map(f).collect()
    }

    /// Column `k` of `row` as a whole number up to `max`.
    fn whole(&self, row: &Row, k: usize, max: f64) -> Result<f64, PlotError> {
        let v = row.values[k];
        if v >= 0.0 && v <= max && v.fract() == 0.0 {
            Ok(v)
        } else {
            Err(PlotError::Row {
                path: self.path.clone(),
                line: row.line,
                detail: format!(
                    "column {}: {v} is not a whole number between 0 and {max}",
                    self.header[k]
                ),
            })
        }
    }

    /// Column `k` of `row` as a particle id.
    fn id(&self, row: &Row, k: usize) -> Result<u32, PlotError> {
        Ok(self.whole(row, k, f64::from(u32::MAX))? as u32)
    }

    /// Column `k` of `row` as a particle count.
    fn count(&self, row: &Row, k: usize) -> Result<usize, PlotError> {
        // 2⁵³: beyond it f64 no longer holds every whole number.
        Ok(self.whole(row, k, 9_007_199_254_740_992.0)? as usize)
    }
}
