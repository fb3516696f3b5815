//! What engines record during a run, in an engine-neutral form that `tamis-analysis` reads.
//!
//! Every released particle ends a run in exactly one of three states: still in the box,
//! [exited](ExitRecord) through the exit plane with a time and lateral position, or
//! [trapped](TrappedRecord) (at rest for longer than the scene's rule allows) with where and
//! since when. [`Observations::check_accounting`] proves nothing was dropped.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::CoreError;

/// A particle that left through the exit plane under the bed (thesis §3.4.3: height = radius).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ExitRecord {
    /// Particle id.
    pub id: u32,
    /// Exit time, s (from release).
    pub time: f64,
    /// Lateral position at exit, unwrapped (not folded into the periodic box), m.
    pub x: f64,
    /// Lateral position at exit, unwrapped, m.
    pub y: f64,
}

/// First passage of a particle through a horizontal plane (t_init at H_init = 2 D below the bed
/// top, thesis §4.2.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PassageRecord {
    /// Particle id.
    pub id: u32,
    /// Time of first downward crossing, s.
    pub time: f64,
}

/// A particle the stopping rule declared trapped: at rest (speed below the scene's threshold)
/// since `since`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrappedRecord {
    /// Particle id.
    pub id: u32,
    /// Position where it rests (unwrapped), m.
    pub position: DVec3,
    /// Time since which it has been at rest, s.
    pub since: f64,
}

/// Moments of the particles still in the bed at one instant (thesis (4.3)–(4.4)).
///
/// `var_r` is the *planar* variance `⟨(x−⟨x⟩)² + (y−⟨y⟩)²⟩`, which is what `4 D_⊥ t` (4.5)
/// describes (Lominé 2007 §4.4.2 prints (4.3) as the variance of the scalar radius; see
/// docs/thesis.md, "(4.3) planar variance").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MomentSample {
    /// Time, s.
    pub time: f64,
    /// Number of particles included (still in the box, not trapped).
    pub count: usize,
    /// Mean position (unwrapped), m.
    pub mean: DVec3,
    /// Planar variance `⟨ΔR²⟩`, m².
    pub var_r: f64,
    /// Vertical variance `⟨Δz²⟩`, m².
    pub var_z: f64,
}

impl MomentSample {
    /// Moments of `positions` (unwrapped) at `time`; `None` when empty.
    pub fn from_positions(time: f64, positions: impl IntoIterator<Item = DVec3>) -> Option<Self> {
        // Two-pass would need the data twice; Welford keeps one pass and is stable.
        let mut n = 0usize;
        let mut mean = DVec3::ZERO;
        let mut m2 = DVec3::ZERO;
        for p in positions {
            n += 1;
            let d = p - mean;
            mean += d / n as f64;
            m2 += d * (p - mean);
        }
        (n > 0).then(|| {
            let var = m2 / n as f64;
            Self {
                time,
                count: n,
                mean,
                var_r: var.x + var.y,
                var_z: var.z,
            }
        })
    }
}

/// Everything recorded in a run.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Observations {
    /// Number of particles released.
    pub released: usize,
    /// Exits, in time order.
    pub exits: Vec<ExitRecord>,
    /// First passages at the observation depth, in time order.
    pub first_passage: Vec<PassageRecord>,
    /// Trapped particles.
    pub trapped: Vec<TrappedRecord>,
    /// Sampled moments, in time order.
    pub samples: Vec<MomentSample>,
}

impl Observations {
    /// Empty observations for `released` particles.
    pub fn new(released: usize) -> Self {
        Self {
            released,
            ..Self::default()
        }
    }

    /// Exit times, s.
    pub fn exit_times(&self) -> Vec<f64> {
        self.exits.iter().map(|e| e.time).collect()
    }

    /// The cumulative exit curve (the experiment's balance signal, thesis Fig 2.8): sorted exit
    /// times and the fraction of released particles out by then.
    pub fn cumulative_exit_curve(&self) -> Vec<(f64, f64)> {
        let mut t = self.exit_times();
        t.sort_by(f64::total_cmp);
        let n = self.released.max(1) as f64;
        t.into_iter()
            .enumerate()
            .map(|(i, t)| (t, (i + 1) as f64 / n))
            .collect()
    }

    /// Counts exits on a grid of square cells of side `cell` (m) centred on `(cx, cy)` with
    /// `n × n` cells (the thesis's receptacle: 20 × 20 cells of 10 mm). Row-major `[iy][ix]`;
    /// the second value counts exits that fell outside the grid.
    pub fn receptacle_grid(&self, cx: f64, cy: f64, cell: f64, n: usize) -> (Vec<Vec<u32>>, usize) {
        let mut r = crate::observer::Receptacle::new([cx, cy], cell, n);
        for e in &self.exits {
            r.count(e.x, e.y);
        }
        (r.grid(), r.outside())
    }

    /// Proves every particle is accounted for: `exited + trapped + still_inside == released`,
    /// and no id is both exited and trapped.
    ///
    /// # Errors
    /// [`CoreError::Inconsistent`] with the counts.
    pub fn check_accounting(&self, still_inside: usize) -> Result<(), CoreError> {
        let total = self.exits.len() + self.trapped.len() + still_inside;
        let mut ids: Vec<u32> = self
            .exits
            .iter()
            .map(|e| e.id)
            .chain(self.trapped.iter().map(|t| t.id))
            .collect();
        ids.sort_unstable();
        let dup = ids.windows(2).any(|w| w[0] == w[1]);
        if total != self.released || dup {
            return Err(CoreError::Inconsistent {
                what: "particle accounting",
                detail: format!(
                    "released {} but exited {} + trapped {} + inside {} = {total}{}",
                    self.released,
                    self.exits.len(),
                    self.trapped.len(),
                    still_inside,
                    if dup {
                        " (an id is recorded twice)"
                    } else {
                        ""
                    }
                ),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_match_two_pass() {
        let pts: Vec<DVec3> = (0..100)
            .map(|i| {
                DVec3::new(
                    (i as f64).sin(),
                    (i as f64 * 0.7).cos() * 2.0,
                    i as f64 * 0.01,
                )
            })
            .collect();
        let s = MomentSample::from_positions(1.0, pts.iter().copied()).unwrap();
        let n = pts.len() as f64;
        let mean = pts.iter().copied().sum::<DVec3>() / n;
        let var: DVec3 = pts.iter().map(|p| (*p - mean) * (*p - mean)).sum::<DVec3>() / n;
        assert!((s.var_r - (var.x + var.y)).abs() < 1e-12);
        assert!((s.var_z - var.z).abs() < 1e-12);
        assert!(MomentSample::from_positions(0.0, std::iter::empty()).is_none());
    }

    #[test]
    fn accounting_catches_losses_and_duplicates() {
        let mut o = Observations::new(3);
        o.exits.push(ExitRecord {
            id: 0,
            time: 1.0,
            x: 0.0,
            y: 0.0,
        });
        o.trapped.push(TrappedRecord {
            id: 1,
            position: DVec3::ZERO,
            since: 0.5,
        });
        o.check_accounting(1).unwrap();
        assert!(o.check_accounting(0).is_err());
        o.trapped[0].id = 0;
        let e = o.check_accounting(1).unwrap_err();
        assert!(e.to_string().contains("twice"), "{e}");
    }

    #[test]
    fn receptacle_counts_every_exit() {
        let mut o = Observations::new(4);
        for (i, (x, y)) in [(0.001, 0.001), (-0.004, 0.0), (0.5, 0.0), (0.099, -0.099)]
            .iter()
            .enumerate()
        {
            o.exits.push(ExitRecord {
                id: i as u32,
                time: 1.0,
                x: *x,
                y: *y,
            });
        }
        let (g, outside) = o.receptacle_grid(0.0, 0.0, 0.01, 20);
        let inside: u32 = g.iter().flatten().sum();
        assert_eq!(inside as usize + outside, 4);
        assert_eq!(outside, 1);
        assert_eq!(g[10][10], 1);
        assert_eq!(g[10][9], 1);
        assert_eq!(g[0][19], 1);
    }
}

/// What an engine observes during a run, shared by both engines so their outputs compare.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ObserverConfig {
    /// Interval between [`MomentSample`]s, s (`f64::INFINITY` disables sampling).
    pub sample_interval: f64,
    /// Height of the first-passage plane (H_init, thesis §4.2.2: 2 D below the bed top), m;
    /// `None` disables first-passage records.
    pub passage_z: Option<f64>,
    /// Height of the exit plane's floor, m: a particle exits when its centre height above this
    /// floor reaches its radius (thesis §3.4.3), i.e. `z - r <= exit_floor_z`.
    pub exit_floor_z: f64,
}

impl Default for ObserverConfig {
    fn default() -> Self {
        Self {
            sample_interval: 1e-2,
            passage_z: None,
            exit_floor_z: 0.0,
        }
    }
}

impl ObserverConfig {
    /// Only what every run records: exits through the floor at z = 0 (and the particles an
    /// engine declares trapped). No moment samples, no first-passage plane. Another floor:
    /// `ObserverConfig { exit_floor_z, ..ObserverConfig::none() }`.
    pub fn none() -> Self {
        Self {
            sample_interval: f64::INFINITY,
            passage_z: None,
            exit_floor_z: 0.0,
        }
    }
}

/// When a run stops. A run ends when every particle has exited or been declared trapped, or at
/// `time_cap`. With friction a grain can stay wedged forever (seen in LIGGGHTS with μ = 0.3),
/// so a particle that stays within `rest_speed × rest_time` of one position for `rest_time`
/// (its mean speed over that time is below `rest_speed`, whatever it does inside that ball:
/// a wedged grain keeps vibrating in its undamped tangential springs) is recorded as trapped.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StopRule {
    /// Hard limit on simulated time, s.
    pub time_cap: f64,
    /// Mean speed over `rest_time` below which a particle counts as at rest, m/s.
    pub rest_speed: f64,
    /// Time a particle must stay at rest to be declared trapped, s.
    pub rest_time: f64,
}

impl Default for StopRule {
    fn default() -> Self {
        Self {
            time_cap: 60.0,
            rest_speed: 1e-3,
            rest_time: 0.5,
        }
    }
}

impl StopRule {
    /// Checks the values.
    ///
    /// # Errors
    /// [`CoreError`] naming the first non-positive value.
    pub fn validate(&self) -> Result<(), CoreError> {
        crate::check_positive("stop rule time_cap (s)", self.time_cap)?;
        crate::check_positive("stop rule rest_speed (m/s)", self.rest_speed)?;
        crate::check_positive("stop rule rest_time (s)", self.rest_time)?;
        Ok(())
    }
}
