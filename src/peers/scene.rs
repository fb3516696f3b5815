//! The whole peers' scene in tamis and LIGGGHTS: floor-arrival times of the 1,000 small
//! spheres of `scene_blob_1000.data`, for ensembles of runs whose initial positions differ by
//! 1e-9 d, so that "agree" means "within each code's own chaotic scatter".
//!
//! A small sphere arrives the first time its centre is below z = d (the peers' convention;
//! tamis's exit floor at d/2 with its `z − r ≤ floor` rule is the same plane). LIGGGHTS runs
//! `docs/peers/scene/in.arrivals`, which records and deletes a sphere once it is below that
//! plane, checked every 2500 steps (0.5 ms), up to 5 s.

use std::fmt::Write as _;
use std::path::Path;

use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};
use tamis_core::{DVec3, System};

use super::PeerError;
use crate::scene::{BuiltScene, Scene};

/// Small-sphere diameter of the peers' scenes, m.
pub const D_SMALL: f64 = 1.6e-3;
/// Amplitude of the initial perturbation of an ensemble member, m (1e-9 d per component).
pub const PERTURBATION: f64 = 1e-9 * D_SMALL;

/// One run of an ensemble.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Variant {
    /// Name, also the stem of its result files.
    pub name: &'static str,
    /// Coulomb friction on (μ = 0.3) or off (μ = 0).
    pub friction: bool,
    /// Seed of tamis's perturbation of the small spheres' positions (`None`: the file's
    /// state).
    pub perturb_seed: Option<u64>,
    /// Seed of LIGGGHTS's `displace_atoms random` for the same member (LIGGGHTS wants a prime
    /// above 10,000); the two codes draw independent perturbations of the same size.
    pub peer_seed: u32,
}

/// The ensembles: five frictional runs and two frictionless ones, the first of each on the
/// file's own state (the same initial state in both codes).
pub const VARIANTS: [Variant; 7] = [
    Variant {
        name: "fric_0",
        friction: true,
        perturb_seed: None,
        peer_seed: 15485863,
    },
    Variant {
        name: "fric_1",
        friction: true,
        perturb_seed: Some(11),
        peer_seed: 15485863,
    },
    Variant {
        name: "fric_2",
        friction: true,
        perturb_seed: Some(12),
        peer_seed: 15485867,
    },
    Variant {
        name: "fric_3",
        friction: true,
        perturb_seed: Some(13),
        peer_seed: 32452843,
    },
    Variant {
        name: "fric_4",
        friction: true,
        perturb_seed: Some(14),
        peer_seed: 32452867,
    },
    Variant {
        name: "frictionless_0",
        friction: false,
        perturb_seed: None,
        peer_seed: 15485863,
    },
    Variant {
        name: "frictionless_1",
        friction: false,
        perturb_seed: Some(11),
        peer_seed: 49979687,
    },
];

/// The peers' scene on `data` with the peers' arrival plane, friction on or off.
pub fn scene(data: &Path, friction: bool) -> Scene {
    let mut s = crate::percolation::peer_scene(&data.to_string_lossy());
    s.observers.exit_floor_z = Some(0.5 * D_SMALL);
    s.effects.friction = friction;
    s
}

/// Moves every mobile particle by an independent uniform displacement in
/// [−`amplitude`, `amplitude`] per component (m), from `seed`.
pub fn perturb(system: &mut System, amplitude: f64, seed: u64) {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    for p in &mut system.particles.pos {
        *p += DVec3::new(
            rng.random_range(-amplitude..=amplitude),
            rng.random_range(-amplitude..=amplitude),
            rng.random_range(-amplitude..=amplitude),
        );
    }
}

/// The floor-arrival record of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Arrivals {
    /// (particle id, arrival time in s), in arrival order.
    pub times: Vec<(u32, f64)>,
    /// Spheres that never arrived (trapped or still inside at the end).
    pub not_arrived: usize,
    /// Simulated time at the end of the run, s.
    pub end_time: f64,
}

impl Arrivals {
    /// The same record cut at `horizon` (s): later arrivals count as not arrived. Runs that
    /// stop at different times (a trapping rule, a time cap) compare over a common horizon.
    pub fn until(&self, horizon: f64) -> Self {
        let times: Vec<(u32, f64)> = self
            .times
            .iter()
            .copied()
            .filter(|t| t.1 <= horizon)
            .collect();
        Self {
            not_arrived: self.not_arrived + self.times.len() - times.len(),
            times,
            end_time: self.end_time.min(horizon),
        }
    }

    /// Arrival times only, s.
    pub fn seconds(&self) -> Vec<f64> {
        self.times.iter().map(|t| t.1).collect()
    }

    /// Mean arrival time, s (`None` when nothing arrived).
    pub fn mean(&self) -> Option<f64> {
        (!self.times.is_empty())
            .then(|| self.times.iter().map(|t| t.1).sum::<f64>() / self.times.len() as f64)
    }

    /// The `q`-quantile (0 ≤ q ≤ 1) of the arrival times, s, by the nearest rank.
    pub fn quantile(&self, q: f64) -> Option<f64> {
        let mut s = self.seconds();
        if s.is_empty() {
            return None;
        }
        s.sort_by(f64::total_cmp);
        let k = ((q * s.len() as f64).ceil() as usize).clamp(1, s.len()) - 1;
        Some(s[k])
    }

    /// CSV text: a `#` header (`comment` lines), then `id,t_s` rows, then a
    /// `# not_arrived,end_time_s` trailer.
    pub fn to_csv(&self, comment: &[String]) -> String {
        let mut out = String::new();
        for c in comment {
            let _ = writeln!(out, "# {c}");
        }
        let _ = writeln!(out, "id,t_s");
        for (id, t) in &self.times {
            let _ = writeln!(out, "{id},{t:.9e}");
        }
        let _ = writeln!(
            out,
            "# not_arrived,end_time_s\n# {},{:.6e}",
            self.not_arrived, self.end_time
        );
        out
    }

    /// Reads [`Arrivals::to_csv`]'s format.
    ///
    /// # Errors
    /// [`PeerError::Parse`] naming the line that could not be read.
    pub fn from_csv(text: &str) -> Result<Self, PeerError> {
        let mut times = Vec::new();
        let mut trailer = None;
        let mut lines = text.lines().enumerate();
        while let Some((k, line)) = lines.next() {
            let bad = || PeerError::Parse(format!("arrivals line {}: {line:?}", k + 1));
            if line.starts_with("# not_arrived") {
                let (_, l) = lines.next().ok_or_else(bad)?;
                let (a, b) = l
                    .trim_start_matches('#')
                    .trim()
                    .split_once(',')
                    .ok_or_else(bad)?;
                trailer = Some((a.parse().map_err(|_| bad())?, b.parse().map_err(|_| bad())?));
            } else if line.starts_with('#') || line == "id,t_s" || line.is_empty() {
                continue;
            } else {
                let (a, b) = line.split_once(',').ok_or_else(bad)?;
                times.push((a.parse().map_err(|_| bad())?, b.parse().map_err(|_| bad())?));
            }
        }
        let (not_arrived, end_time) = trailer
            .ok_or_else(|| PeerError::Parse("arrivals: no `# not_arrived` trailer".into()))?;
        Ok(Self {
            times,
            not_arrived,
            end_time,
        })
    }

    /// Reads LIGGGHTS's arrival dump (`in.arrivals`: snapshots of `id x y z` at the step a
    /// sphere was first seen below the plane) and the spheres left at the end
    /// (`<dump>.left`), with time step `dt` (s).
    ///
    /// # Errors
    /// [`PeerError::Parse`] naming the line that could not be read.
    pub fn from_liggghts(dump: &str, left: &str, dt: f64) -> Result<Self, PeerError> {
        let mut times = Vec::new();
        let mut step = 0u64;
        let mut last_step = 0u64;
        let mut lines = dump.lines().enumerate().peekable();
        while let Some((k, line)) = lines.next() {
            let bad = |k: usize, l: &str| PeerError::Parse(format!("dump line {}: {l:?}", k + 1));
            if line.starts_with("ITEM: TIMESTEP") {
                let (k2, l) = lines.next().ok_or_else(|| bad(k, line))?;
                step = l.trim().parse().map_err(|_| bad(k2, l))?;
                last_step = last_step.max(step);
            } else if line.starts_with("ITEM: ATOMS") {
                while let Some((k2, l)) = lines.next_if(|(_, l)| !l.starts_with("ITEM:")) {
                    let id = l
                        .split_whitespace()
                        .next()
                        .and_then(|w| w.parse().ok())
                        .ok_or_else(|| bad(k2, l))?;
                    times.push((id, step as f64 * dt));
                }
            }
        }
        // `write_dump` of the spheres left: the count is its NUMBER OF ATOMS item; its
        // TIMESTEP is the last step run.
        let mut not_arrived = 0;
        let mut end_step = last_step;
        let mut it = left.lines();
        while let Some(line) = it.next() {
            if line.starts_with("ITEM: NUMBER OF ATOMS") {
                not_arrived = it
                    .next()
                    .and_then(|l| l.trim().parse().ok())
                    .ok_or_else(|| PeerError::Parse("left file: bad atom count".into()))?;
            } else if line.starts_with("ITEM: TIMESTEP") {
                end_step = it
                    .next()
                    .and_then(|l| l.trim().parse().ok())
                    .ok_or_else(|| PeerError::Parse("left file: bad time step".into()))?;
            }
        }
        Ok(Self {
            times,
            not_arrived,
            end_time: end_step as f64 * dt,
        })
    }
}

/// Runs a built scene in the soft engine to its stop rule and returns its arrivals.
///
/// # Errors
/// [`PeerError::Soft`] from the engine.
pub fn run_soft(built: &BuiltScene) -> Result<Arrivals, PeerError> {
    let out = tamis_soft::run(built.system.clone(), &built.choice, built.config)?;
    Ok(Arrivals {
        times: out
            .observations
            .exits
            .iter()
            .map(|e| (e.id, e.time))
            .collect(),
        not_arrived: out.system.particles.len(),
        end_time: out.system.time,
    })
}

/// Runs a built scene in the event-driven engine (hard spheres, no friction, no rotation,
/// instantaneous contacts; the scene's `[event]` settings, see
/// [`crate::percolation::event_engine`]) and returns its arrivals.
///
/// # Errors
/// [`PeerError::Event`] from the engine.
pub fn run_event(built: &BuiltScene) -> Result<Arrivals, PeerError> {
    let n = built.system.particles.len();
    let out = crate::percolation::event_engine(built)?.run()?;
    let times: Vec<(u32, f64)> = out
        .observations
        .exits
        .iter()
        .map(|e| (e.id, e.time))
        .collect();
    Ok(Arrivals {
        not_arrived: n - times.len(),
        times,
        end_time: out.sim_time,
    })
}

/// Pairwise KS distances between the members of `a` and of `b` (every cross pair), or within
/// `a` (every distinct pair) when `b` is `None`.
pub fn pairwise_ks(a: &[Arrivals], b: Option<&[Arrivals]>) -> Vec<f64> {
    let ks =
        |x: &Arrivals, y: &Arrivals| tamis_analysis::stats::ks_distance(&x.seconds(), &y.seconds());
    match b {
        Some(b) => a
            .iter()
            .flat_map(|x| b.iter().map(move |y| ks(x, y)))
            .collect(),
        None => (0..a.len())
            .flat_map(|i| (i + 1..a.len()).map(move |j| (i, j)))
            .map(|(i, j)| ks(&a[i], &a[j]))
            .collect(),
    }
}

/// Mean and standard error of the members' mean arrival times, s.
pub fn ensemble_mean(runs: &[Arrivals]) -> Option<(f64, f64)> {
    let m: Vec<f64> = runs.iter().filter_map(Arrivals::mean).collect();
    if m.is_empty() {
        return None;
    }
    let n = m.len() as f64;
    let mean = m.iter().sum::<f64>() / n;
    let se = if m.len() > 1 {
        (m.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt()
    } else {
        f64::NAN
    };
    Some((mean, se))
}

/// What a comparison of two ensembles concludes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Too few members to measure the within-code scatter: fewer than three pairs in one
    /// ensemble (three runs per code at least).
    Inconclusive,
    /// The mean cross-code KS distance lies within the largest within-code one and the means
    /// are within [`MEAN_TOLERANCE`] of each other.
    Agree,
    /// Otherwise.
    Disagree,
}

/// Relative difference of the ensemble means beyond which two codes disagree.
pub const MEAN_TOLERANCE: f64 = 0.02;

/// Two ensembles of arrivals (code `a` against code `b`) and the numbers the verdict rests on:
/// the KS distances within each ensemble and across, and the ensemble means.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// KS distances between the members of `a`, pair by pair.
    pub within_a: Vec<f64>,
    /// KS distances between the members of `b`.
    pub within_b: Vec<f64>,
    /// KS distances of every member of `a` to every member of `b`.
    pub cross: Vec<f64>,
    /// Mean and standard error of `a`'s member means, s (NaN when `a` has no arrival).
    pub mean_a: (f64, f64),
    /// Mean and standard error of `b`'s member means, s.
    pub mean_b: (f64, f64),
}

impl Comparison {
    /// Compares the ensembles `a` and `b` (cut to a common horizon by the caller).
    pub fn new(a: &[Arrivals], b: &[Arrivals]) -> Self {
        let nan = (f64::NAN, f64::NAN);
        Self {
            within_a: pairwise_ks(a, None),
            within_b: pairwise_ks(b, None),
            cross: pairwise_ks(a, Some(b)),
            mean_a: ensemble_mean(a).unwrap_or(nan),
            mean_b: ensemble_mean(b).unwrap_or(nan),
        }
    }

    /// Mean cross-code KS distance (NaN without pairs).
    pub fn cross_mean(&self) -> f64 {
        self.cross.iter().sum::<f64>() / self.cross.len() as f64
    }

    /// Largest within-code KS distance of either ensemble (0 without pairs).
    pub fn within_max(&self) -> f64 {
        self.within_a
            .iter()
            .chain(&self.within_b)
            .copied()
            .fold(0.0, f64::max)
    }

    /// (mean of `a` − mean of `b`) / mean of `b`.
    pub fn relative_mean_difference(&self) -> f64 {
        (self.mean_a.0 - self.mean_b.0) / self.mean_b.0
    }

    /// The difference of the means in units of its standard error.
    pub fn mean_difference_in_se(&self) -> f64 {
        (self.mean_a.0 - self.mean_b.0) / self.mean_a.1.hypot(self.mean_b.1)
    }

    /// The verdict: one or two within-code pairs are no estimate of a scatter.
    pub fn verdict(&self) -> Verdict {
        if self.within_a.len() < 3 || self.within_b.len() < 3 {
            Verdict::Inconclusive
        } else if self.cross_mean() <= self.within_max()
            && self.relative_mean_difference().abs() <= MEAN_TOLERANCE
        {
            Verdict::Agree
        } else {
            Verdict::Disagree
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trip_keeps_every_arrival_and_the_trailer() {
        let a = Arrivals {
            times: vec![(3, 0.5), (1, 1.25e-3)],
            not_arrived: 2,
            end_time: 8.0,
        };
        let b = Arrivals::from_csv(&a.to_csv(&["made by a test".into()])).unwrap();
        assert_eq!(b.times.len(), 2);
        assert_eq!(b.times[0].0, 3);
        assert!((b.times[1].1 - 1.25e-3).abs() < 1e-12);
        assert_eq!((b.not_arrived, b.end_time), (2, 8.0));
        assert!(Arrivals::from_csv("id,t_s\n1,x\n").is_err());
        assert!(Arrivals::from_csv("id,t_s\n1,0.5\n").is_err(), "no trailer");
    }

    #[test]
    fn liggghts_dump_gives_step_times_and_the_left_count() {
        let dump = "ITEM: TIMESTEP\n500\nITEM: NUMBER OF ATOMS\n0\nITEM: BOX BOUNDS pp pp fm\n0 1\n0 1\n0 1\nITEM: ATOMS id x y z \n\
                    ITEM: TIMESTEP\n1000\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp fm\n0 1\n0 1\n0 1\nITEM: ATOMS id x y z \n7 0 0 1e-3\n9 0 0 1e-3\n";
        let left = "ITEM: TIMESTEP\n1500\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp fm\n0 1\n0 1\n0 1\nITEM: ATOMS id x y z vx vy vz\n4 0 0 0.1 0 0 0\n";
        let a = Arrivals::from_liggghts(dump, left, 1e-4).unwrap();
        assert_eq!(a.times, vec![(7, 0.1), (9, 0.1)]);
        assert_eq!(a.not_arrived, 1);
        assert!((a.end_time - 0.15).abs() < 1e-12);
        assert!(Arrivals::from_liggghts("ITEM: TIMESTEP\nx\n", "", 1e-4).is_err());
    }

    #[test]
    fn quantiles_and_means() {
        let a = Arrivals {
            times: (1..=10).map(|k| (k, k as f64)).collect(),
            not_arrived: 0,
            end_time: 10.0,
        };
        assert_eq!(a.quantile(0.5), Some(5.0));
        assert_eq!(a.quantile(0.1), Some(1.0));
        assert_eq!(a.quantile(0.9), Some(9.0));
        assert_eq!(a.mean(), Some(5.5));
        let (m, se) = ensemble_mean(&[a.clone(), a]).unwrap();
        assert_eq!((m, se), (5.5, 0.0));
    }

    #[test]
    fn perturbation_is_bounded_seeded_and_moves_everyone() {
        let mut scene = crate::scene::Scene::thesis_default();
        scene.blobs[0].count = 20;
        let built = scene.build().unwrap();
        let mut a = built.system.clone();
        let mut b = built.system.clone();
        perturb(&mut a, 1e-12, 5);
        perturb(&mut b, 1e-12, 5);
        assert_eq!(a.particles.pos, b.particles.pos);
        for (p, q) in a.particles.pos.iter().zip(&built.system.particles.pos) {
            let d = *p - *q;
            assert!(d.abs().max_element() <= 1e-12 && d != DVec3::ZERO);
        }
        perturb(&mut b, 1e-12, 6);
        assert_ne!(a.particles.pos, b.particles.pos);
    }
}
