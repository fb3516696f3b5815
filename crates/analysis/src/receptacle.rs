//! The exit receptacle of the experiment (thesis §2.2, Figs 2.4–2.5, 2.20–2.22): 40 slats make
//! 400 cells of 10 mm × 10 mm (a 20 × 20 grid under the 20 cm aperture) in which the beads that
//! left the bed are counted; the counts along each axis are Gaussian and the two axes agree.

use serde::{Deserialize, Serialize};
use tamis_core::ExitRecord;

use tamis_core::{check_count, check_finite, check_positive};

use crate::error::{AnalysisError, check_all_finite, check_same_len};
use crate::levenberg_marquardt::{LmOptions, Model, Termination, Transform, minimise};
use crate::stats::Estimate;

/// Exit counts on a square grid. Cell `(ix, iy)` covers
/// `[cx − L/2 + ix·a, cx − L/2 + (ix+1)·a) × [same in y]`, `L = n·a` (the convention of
/// `tamis_core::Observations::receptacle_grid`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Receptacle {
    /// Cells per side.
    pub n: usize,
    /// Cell side a, m.
    pub cell: f64,
    /// Grid centre, m.
    pub centre: (f64, f64),
    /// Counts, row-major `[iy * n + ix]`.
    pub counts: Vec<u32>,
    /// Exits that fell outside the grid (trapped in the drawer, in the experiment).
    pub outside: usize,
}

impl Receptacle {
    /// The thesis's receptacle: 20 × 20 cells of 10 mm centred on `centre`.
    pub const THESIS_CELLS: usize = 20;
    /// Cell side of the thesis's receptacle, m.
    pub const THESIS_CELL: f64 = 0.01;

    /// Bins positions `(x, y)` (m).
    ///
    /// # Errors
    /// Mismatched or non-finite positions, a non-positive cell size, or `n == 0`.
    pub fn from_positions(
        x: &[f64],
        y: &[f64],
        centre: (f64, f64),
        cell: f64,
        n: usize,
    ) -> Result<Self, AnalysisError> {
        check_same_len("exit positions (x, y)", x.len(), y.len())?;
        if !x.is_empty() {
            check_all_finite("exit positions x", x)?;
            check_all_finite("exit positions y", y)?;
        }
        let cell = check_positive("receptacle cell size (m)", cell)?;
        check_count("receptacle cells per side", n, 1, 4096)?;
        check_finite("receptacle centre x (m)", centre.0)?;
        check_finite("receptacle centre y (m)", centre.1)?;
        let half = cell * n as f64 / 2.0;
        let mut counts = vec![0u32; n * n];
        let mut outside = 0;
        for (&px, &py) in x.iter().zip(y) {
            let fx = ((px - centre.0 + half) / cell).floor();
            let fy = ((py - centre.1 + half) / cell).floor();
            if fx >= 0.0 && fy >= 0.0 && fx < n as f64 && fy < n as f64 {
                counts[fy as usize * n + fx as usize] += 1;
            } else {
                outside += 1;
            }
        }
        Ok(Self {
            n,
            cell,
            centre,
            counts,
            outside,
        })
    }

    /// The thesis's 20 × 20 grid of 10 mm cells over exit records.
    ///
    /// # Errors
    /// As [`Receptacle::from_positions`].
    pub fn thesis(exits: &[ExitRecord], centre: (f64, f64)) -> Result<Self, AnalysisError> {
        let x: Vec<f64> = exits.iter().map(|e| e.x).collect();
        let y: Vec<f64> = exits.iter().map(|e| e.y).collect();
        Self::from_positions(&x, &y, centre, Self::THESIS_CELL, Self::THESIS_CELLS)
    }

    /// Centre of cell index `i` along an axis, relative to the grid centre, m.
    fn cell_centre(&self, i: usize) -> f64 {
        (i as f64 + 0.5) * self.cell - self.cell * self.n as f64 / 2.0
    }

    /// Counts summed along y (index ix) and along x (index iy): the transverse distributions
    /// of Figs 2.20–2.21.
    pub fn marginals(&self) -> (Vec<u32>, Vec<u32>) {
        let mut mx = vec![0; self.n];
        let mut my = vec![0; self.n];
        for iy in 0..self.n {
            for ix in 0..self.n {
                let c = self.counts[iy * self.n + ix];
                mx[ix] += c;
                my[iy] += c;
            }
        }
        (mx, my)
    }

    /// Fits `A·exp(−(x−μx)²/(2σx²) − (y−μy)²/(2σy²))` to the cell counts (cell centres) by
    /// Levenberg–Marquardt, starting from the count-weighted moments.
    ///
    /// Assumes an axis-aligned Gaussian spread (no correlation), cells small against σ, and
    /// Poisson counts: residuals are weighted by `1/max(model, 1)` estimated from the starting
    /// moments (approximately Pearson's χ²). Isotropy is tested by
    /// `z = (σx² − σy²)/√(SE_x² + SE_y²)`.
    ///
    /// # Errors
    /// Fewer than 10 counted exits, all counts in one row or column, or a failed fit.
    pub fn fit_gaussian(&self) -> Result<GaussianFit2d, AnalysisError> {
        let total: u64 = self.counts.iter().map(|&c| c as u64).sum();
        if total < 10 {
            return Err(AnalysisError::TooFew {
                what: "receptacle counts",
                got: total as usize,
                need: 10,
            });
        }
        let n = self.n;
        let (mut sx, mut sy, mut sxx, mut syy) = (0.0, 0.0, 0.0, 0.0);
        for iy in 0..n {
            for ix in 0..n {
                let c = self.counts[iy * n + ix] as f64;
                let (x, y) = (self.cell_centre(ix), self.cell_centre(iy));
                sx += c * x;
                sy += c * y;
                sxx += c * x * x;
                syy += c * y * y;
            }
        }
        let tf = total as f64;
        let (mx, my) = (sx / tf, sy / tf);
        // Sheppard's correction a²/12 for binning, floored at a quarter cell.
        let floor = (0.25 * self.cell).powi(2);
        let vx = (sxx / tf - mx * mx - self.cell.powi(2) / 12.0).max(floor);
        let vy = (syy / tf - my * my - self.cell.powi(2) / 12.0).max(floor);
        let (occupied_x, occupied_y) = {
            let (a, b) = self.marginals();
            (
                a.iter().filter(|&&c| c > 0).count(),
                b.iter().filter(|&&c| c > 0).count(),
            )
        };
        if occupied_x < 2 || occupied_y < 2 {
            return Err(AnalysisError::Degenerate {
                what: "receptacle Gaussian fit",
                detail: format!(
                    "exits occupy {occupied_x} column(s) and {occupied_y} row(s); at least 2 each are needed"
                ),
            });
        }
        let amp = tf * self.cell * self.cell / (2.0 * std::f64::consts::PI * (vx * vy).sqrt());
        let p0 = [amp, mx, my, vx.sqrt(), vy.sqrt()];
        let model = Gauss2 { r: self };
        let y: Vec<f64> = self.counts.iter().map(|&c| c as f64).collect();
        let w: Vec<f64> = (0..n * n)
            .map(|i| 1.0 / model.eval(i, &p0, None).max(1.0))
            .collect();
        let out = minimise(
            "receptacle 2-D Gaussian",
            &model,
            &y,
            &w,
            &p0,
            &[
                Transform::Log,
                Transform::Linear,
                Transform::Linear,
                Transform::Log,
                Transform::Log,
            ],
            &[false; 5],
            LmOptions {
                max_iterations: 200,
            },
        )?;
        let var = |k: usize| Estimate::new(out.p[k].powi(2), 2.0 * out.p[k] * out.se[k]);
        let (var_x, var_y) = (var(3), var(4));
        let z = (var_x.value - var_y.value)
            / (var_x.std_error.powi(2) + var_y.std_error.powi(2)).sqrt();
        Ok(GaussianFit2d {
            amplitude: Estimate::new(out.p[0], out.se[0]),
            mean_x: Estimate::new(out.p[1] + self.centre.0, out.se[1]),
            mean_y: Estimate::new(out.p[2] + self.centre.1, out.se[2]),
            var_x,
            var_y,
            isotropy_z: z,
            isotropic: z.abs() < 2.0,
            termination: out.termination,
        })
    }
}

struct Gauss2<'a> {
    r: &'a Receptacle,
}

impl Model for Gauss2<'_> {
    fn n_params(&self) -> usize {
        5
    }
    fn eval(&self, i: usize, p: &[f64], grad: Option<&mut [f64]>) -> f64 {
        let (ix, iy) = (i % self.r.n, i / self.r.n);
        let (x, y) = (self.r.cell_centre(ix), self.r.cell_centre(iy));
        let (ux, uy) = ((x - p[1]) / p[3], (y - p[2]) / p[4]);
        let e = (-0.5 * (ux * ux + uy * uy)).exp();
        let f = p[0] * e;
        if let Some(g) = grad {
            g[0] = e;
            g[1] = f * ux / p[3];
            g[2] = f * uy / p[4];
            g[3] = f * ux * ux / p[3];
            g[4] = f * uy * uy / p[4];
        }
        f
    }
}

/// Result of [`Receptacle::fit_gaussian`]. Positions in the frame of the exit coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GaussianFit2d {
    /// Peak count per cell.
    pub amplitude: Estimate,
    /// Mean x, m.
    pub mean_x: Estimate,
    /// Mean y, m.
    pub mean_y: Estimate,
    /// Variance along x, m².
    pub var_x: Estimate,
    /// Variance along y, m².
    pub var_y: Estimate,
    /// `(σx² − σy²)/√(SE_x² + SE_y²)`.
    pub isotropy_z: f64,
    /// `|isotropy_z| < 2` (the two axes agree at about 95 %).
    pub isotropic: bool,
    /// Why the solver stopped.
    pub termination: Termination,
}

impl GaussianFit2d {
    /// Planar variance `σx² + σy²` = ⟨ΔR²⟩ for (2.5), m².
    pub fn planar_variance(&self) -> Estimate {
        Estimate::new(
            self.var_x.value + self.var_y.value,
            (self.var_x.std_error.powi(2) + self.var_y.std_error.powi(2)).sqrt(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tamis_core::Observations;

    /// Deterministic quasi-Gaussian points (Box–Muller on a Halton sequence).
    fn points(n: usize, sx: f64, sy: f64, mx: f64, my: f64) -> (Vec<f64>, Vec<f64>) {
        let halton = |mut i: usize, b: usize| {
            let (mut f, mut r) = (1.0, 0.0);
            while i > 0 {
                f /= b as f64;
                r += f * (i % b) as f64;
                i /= b;
            }
            r
        };
        (1..=n)
            .map(|i| {
                let (u, v) = (halton(i, 2), halton(i, 3));
                let r = (-2.0 * u.ln()).sqrt();
                let a = 2.0 * std::f64::consts::PI * v;
                (mx + sx * r * a.cos(), my + sy * r * a.sin())
            })
            .unzip()
    }

    #[test]
    fn gaussian_fit_recovers_spread_and_isotropy() {
        let (x, y) = points(20_000, 0.025, 0.025, 0.004, -0.003);
        let r = Receptacle::from_positions(&x, &y, (0.0, 0.0), 0.01, 20).unwrap();
        assert_eq!(
            r.counts.iter().map(|&c| c as usize).sum::<usize>() + r.outside,
            20_000
        );
        let g = r.fit_gaussian().unwrap();
        assert!(g.termination.converged(), "{g:?}");
        assert!((g.var_x.value.sqrt() - 0.025).abs() < 0.025 * 0.03, "{g:?}");
        assert!((g.var_y.value.sqrt() - 0.025).abs() < 0.025 * 0.03, "{g:?}");
        assert!((g.mean_x.value - 0.004).abs() < 5e-4 && (g.mean_y.value + 0.003).abs() < 5e-4);
        assert!(g.isotropic, "{g:?}");
        let (x, y) = points(20_000, 0.03, 0.018, 0.0, 0.0);
        let g = Receptacle::from_positions(&x, &y, (0.0, 0.0), 0.01, 20)
            .unwrap()
            .fit_gaussian()
            .unwrap();
        assert!(!g.isotropic && g.isotropy_z > 2.0, "{g:?}");
    }

    #[test]
    fn binning_matches_core() {
        let mut obs = Observations::new(0);
        let (x, y) = points(500, 0.04, 0.04, 0.0, 0.0);
        for (i, (&x, &y)) in x.iter().zip(&y).enumerate() {
            obs.exits.push(ExitRecord {
                id: i as u32,
                time: 1.0,
                x,
                y,
            });
        }
        let r = Receptacle::thesis(&obs.exits, (0.0, 0.0)).unwrap();
        let (g, outside) = obs.receptacle_grid(0.0, 0.0, 0.01, 20);
        assert_eq!(outside, r.outside);
        for iy in 0..20 {
            for ix in 0..20 {
                assert_eq!(g[iy][ix], r.counts[iy * 20 + ix]);
            }
        }
        assert!(r.fit_gaussian().is_ok());
        let one =
            Receptacle::from_positions(&[0.001; 50], &[0.001; 50], (0.0, 0.0), 0.01, 20).unwrap();
        assert!(one.fit_gaussian().is_err());
    }
}
