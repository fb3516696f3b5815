//! `run.json`: what a run folder needs to be read back without its scene file — the
//! version and engine that wrote it, the bed's geometry (bed top, the first-passage plane
//! H_init of thesis §4.2.2, the exit floor) and the receptacle under the bed (§3.4.3).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use tamis::scene::EngineKind;
use thiserror::Error;

/// The file name of [`RunInfo`] in a run folder.
pub const RUN_INFO_FILE: &str = "run.json";

/// Why `run.json` could not be read, written or trusted.
#[derive(Debug, Error)]
pub enum InfoError {
    /// The file is not there (not a run folder, or the run never started).
    #[error("{}: missing (is this a `tamis run` output folder?)", path.display())]
    Missing {
        /// The file looked for.
        path: PathBuf,
    },
    /// Reading or writing failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Not the JSON of a [`RunInfo`] (the message gives line and column).
    #[error("{}: {source}", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// The parse error, with its line and column.
        source: serde_json::Error,
    },
    /// A field is out of its domain.
    #[error("{}: {field} = {value}: {expected}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The JSON field.
        field: &'static str,
        /// Its value, as read.
        value: String,
        /// What it must be.
        expected: &'static str,
    },
}

/// The identity and geometry of a run, as `tamis run` writes it to `run.json`. Lengths are in
/// m, times in s, heights are z coordinates (z up).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunInfo {
    /// Version of the `tamis` crates that ran it.
    pub tamis_version: String,
    /// `git rev-parse HEAD` of the tree that was built (or `"unknown"`).
    pub git_commit: String,
    /// Engine: `"soft"` (soft spheres, §3.5) or `"event"` (event-driven hard spheres, §3.4).
    pub engine: EngineKind,
    /// Particles released (N): the denominator of the cumulative exit curve N_exit(t)/N.
    pub released: usize,
    /// Bed-sphere diameter D.
    pub bed_diameter_m: f64,
    /// Percolating-particle diameter d.
    pub particle_diameter_m: f64,
    /// Height of the bed top (the convention of the scene; see `tamis_analysis::transit::h_init`).
    pub bed_top_m: f64,
    /// Height of the first-passage plane H_init = bed top − 2 D (§4.2.2), if the run recorded
    /// first passages.
    pub h_init_m: Option<f64>,
    /// Height of the exit plane under the bed (§3.4.3: one particle radius).
    pub exit_floor_z_m: f64,
    /// Box sides `[lx, ly, lz]`.
    pub box_m: [f64; 3],
    /// Centre `[x, y]` of the receptacle grid.
    pub receptacle_centre_m: [f64; 2],
    /// Side of a receptacle cell (the thesis: 10 mm).
    pub receptacle_cell_m: f64,
    /// Cells per side of the receptacle grid (the thesis: 20).
    pub receptacle_cells: usize,
    /// Time step of the soft engine; `None` for the event engine.
    pub dt_s: Option<f64>,
    /// Contact duration t_c of the soft engine's normal law (§3.5.2); `None` for the event
    /// engine.
    pub t_c_s: Option<f64>,
}

impl RunInfo {
    /// Reads and checks `dir/run.json`.
    ///
    /// # Errors
    /// [`InfoError::Missing`] if absent, [`InfoError::Io`], [`InfoError::Json`] (with line and
    /// column) or [`InfoError::Invalid`] for a field out of its domain (see [`RunInfo::check`]).
    pub fn read(dir: &Path) -> Result<Self, InfoError> {
        let path = dir.join(RUN_INFO_FILE);
        let text = std::fs::read_to_string(&path).map_err(|source| {
            if source.kind() == std::io::ErrorKind::NotFound {
                InfoError::Missing { path: path.clone() }
            } else {
                InfoError::Io {
                    path: path.clone(),
                    source,
                }
            }
        })?;
        let info: Self = serde_json::from_str(&text).map_err(|source| InfoError::Json {
            path: path.clone(),
            source,
        })?;
        info.check(&path)?;
        Ok(info)
    }

    /// Writes `dir/run.json` (pretty-printed) and returns its path.
    ///
    /// # Errors
    /// [`InfoError::Io`].
    pub fn write(&self, dir: &Path) -> Result<PathBuf, InfoError> {
        let path = dir.join(RUN_INFO_FILE);
        let io = |source| InfoError::Io {
            path: path.clone(),
            source,
        };
        // Serialising plain numbers, strings and arrays cannot fail; NaN becomes `null`, which
        // `check` rejects on the way back in.
        let text = serde_json::to_string_pretty(self).map_err(|e| io(std::io::Error::other(e)))?;
        std::fs::write(&path, text + "\n").map_err(io)?;
        Ok(path)
    }

    /// Distance from the first-passage plane H_init down to the exit plane: the depth x of
    /// the transit net of t_init (§4.3) in the ADE laws (1.27)–(1.28). `None` without H_init,
    /// or when a bed shallower than 2 D puts H_init at or below the exit plane (no particle
    /// then crosses it).
    pub fn transit_depth(&self) -> Option<f64> {
        self.h_init_m
            .map(|h| h - self.exit_floor_z_m)
            .filter(|x| *x > 0.0)
    }

    /// Checks every field's domain; `path` names the file in the error.
    ///
    /// # Errors
    /// [`InfoError::Invalid`] naming the first bad field.
    pub fn check(&self, path: &Path) -> Result<(), InfoError> {
        let bad = |field, value: String, expected| InfoError::Invalid {
            path: path.to_path_buf(),
            field,
            value,
            expected,
        };
        let positive = |field, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(bad(field, v.to_string(), "a finite number > 0"))
            }
        };
        let finite = |field, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(bad(field, v.to_string(), "a finite number"))
            }
        };
        if self.released == 0 {
            return Err(bad("released", "0".into(), "at least 1 particle"));
        }
        positive("bed_diameter_m", self.bed_diameter_m)?;
        positive("particle_diameter_m", self.particle_diameter_m)?;
        finite("bed_top_m", self.bed_top_m)?;
        finite("exit_floor_z_m", self.exit_floor_z_m)?;
        if let Some(h) = self.h_init_m {
            finite("h_init_m", h)?;
        }
        for l in self.box_m {
            positive("box_m", l)?;
        }
        for c in self.receptacle_centre_m {
            finite("receptacle_centre_m", c)?;
        }
        positive("receptacle_cell_m", self.receptacle_cell_m)?;
        // A grid beyond 10⁴ cells a side is a typo, and would allocate 10⁸ counters.
        if !(1..=10_000).contains(&self.receptacle_cells) {
            return Err(bad(
                "receptacle_cells",
                self.receptacle_cells.to_string(),
                "between 1 and 10000",
            ));
        }
        if let Some(dt) = self.dt_s {
            positive("dt_s", dt)?;
        }
        if let Some(tc) = self.t_c_s {
            positive("t_c_s", tc)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info() -> RunInfo {
        RunInfo {
            tamis_version: "0.1.0".into(),
            git_commit: "abc".into(),
            engine: EngineKind::Event,
            released: 100,
            bed_diameter_m: 0.008,
            particle_diameter_m: 0.0015,
            bed_top_m: 0.17,
            h_init_m: Some(0.154),
            exit_floor_z_m: 0.00075,
            box_m: [0.1, 0.1, 0.2],
            receptacle_centre_m: [0.05, 0.05],
            receptacle_cell_m: 0.01,
            receptacle_cells: 20,
            dt_s: None,
            t_c_s: None,
        }
    }

    #[test]
    fn round_trips_with_the_documented_field_names() {
        let dir = tempfile::tempdir().unwrap();
        let path = info().write(dir.path()).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("\"engine\": \"event\"") && text.contains("\"dt_s\": null"));
        assert_eq!(RunInfo::read(dir.path()).unwrap(), info());
        assert!((info().transit_depth().unwrap() - 0.15325).abs() < 1e-12);
    }

    #[test]
    fn a_field_out_of_its_domain_is_named() {
        let dir = tempfile::tempdir().unwrap();
        for (bad, field) in [
            (
                RunInfo {
                    receptacle_cells: 0,
                    ..info()
                },
                "receptacle_cells",
            ),
            (
                RunInfo {
                    bed_diameter_m: -1.0,
                    ..info()
                },
                "bed_diameter_m",
            ),
        ] {
            bad.write(dir.path()).unwrap();
            let e = RunInfo::read(dir.path()).unwrap_err();
            assert!(
                matches!(&e, InfoError::Invalid { field: f, .. } if *f == field),
                "{e}"
            );
            assert!(e.to_string().contains("run.json"), "{e}");
        }
        std::fs::write(
            dir.path().join(RUN_INFO_FILE),
            "{\n  \"released\": \"many\"\n}",
        )
        .unwrap();
        let e = RunInfo::read(dir.path()).unwrap_err();
        assert!(
            matches!(e, InfoError::Json { .. }) && e.to_string().contains("line 2"),
            "{e}"
        );
    }
}
