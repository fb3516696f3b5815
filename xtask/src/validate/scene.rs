//! The percolation scene of chapter 4 (Lominé 2007), shared by every percolation figure and both
//! engines: a Powell bed of glass spheres (D = 16 mm, 5 % dispersion) in a laterally periodic
//! box, a cube-shaped blob of N steel particles (D/d) one mean D above the bed top, released
//! at rest; H_init = top − 2D; ⟨t⟩ = mean of t_exit − t_init (§4.2.2).
//!
//! [`Percolation`] is only a description: [`Percolation::scene`] turns it into a
//! `tamis::scene::Scene` (its thesis defaults: LSD + Cundall–Strack, μ = 0.3, velocity Verlet,
//! dt = t_c/100 for the soft engine; the `[event]` defaults, TC t_c = 1 µs and the rest rule,
//! for the event engine) and [`Percolation::run`] runs it through `BuiltScene::run`. Both
//! engines therefore share the bed, the blob, the material table, the seeds
//! (`Scene::reseed`) and H_init (two measured mean bed diameters below the bed top).
//!
//! Runs are cached by scene, so figures that plot different quantities of the same runs
//! (⟨t⟩ and V_stat against D/d) share them, and independent runs go to worker threads (each run
//! is deterministic, so the results do not depend on the thread count).

use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use tamis::scene::{BedSpec, EngineKind, Scene};
use tamis_analysis::geometry::crowding_number;
use tamis_analysis::{Estimate, RunSummary};
use tamis_core::Observations;

/// Bed-sphere mean diameter D, m (the thesis' glass beads).
pub const BED_D: f64 = 0.016;

/// Event budget per released particle of an event-driven run at H/D ≤ 14 (proportionally more
/// for taller beds; plus the scene's fixed `EVENT_BUDGET_FLOOR`). Runs at e_pg = 0.84 need
/// ~1500 events per particle, at e_pg = 0.6 about 21 000: the TC model's minimal hops.
const EVENTS_PER_PARTICLE: u64 = 30_000;

/// One percolation scene (all lengths relative to D).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Percolation {
    /// Engine.
    pub engine: EngineKind,
    /// Particles N.
    pub n: usize,
    /// D/d.
    pub ratio: f64,
    /// Bed height H/D.
    pub h_over_d: f64,
    /// Lateral box side L/D.
    pub lateral_over_d: f64,
    /// Particle–bed restitution e_pg.
    pub e_pg: f64,
    /// Particle–particle restitution e_pp.
    pub e_pp: f64,
    /// Seed of the bed and the blob (`Scene::reseed`).
    pub seed: u64,
    /// Moment sampling interval, s.
    pub sample_interval: f64,
    /// Simulated-time cap, s.
    pub time_cap: f64,
    /// Soft engine only: dt = t_c / `dt_divisor` (thesis: 100).
    pub dt_divisor: f64,
}

impl Percolation {
    /// The thesis defaults (Lominé 2007 ch. 4, e.g. Fig 4.4): D/d = 10, H/D = 14, e_pg = 0.84,
    /// e_pp = 0.99; a 10 D × 10 D base; on the event engine.
    pub fn thesis(n: usize, seed: u64) -> Self {
        Self {
            engine: EngineKind::Event,
            n,
            ratio: 10.0,
            h_over_d: 14.0,
            lateral_over_d: 10.0,
            e_pg: 0.84,
            e_pp: 0.99,
            seed,
            sample_interval: 0.01,
            time_cap: 40.0,
            dt_divisor: 100.0,
        }
    }

    /// Particle diameter d, m.
    pub fn d(&self) -> f64 {
        BED_D / self.ratio
    }

    /// Crowding number N_p (§1.3.2).
    pub fn n_p(&self) -> f64 {
        crowding_number(self.n as f64, self.d(), BED_D).unwrap_or(f64::NAN)
    }

    /// The same scene on the soft-sphere engine.
    pub fn soft(self) -> Self {
        Self {
            engine: EngineKind::Soft,
            ..self
        }
    }

    /// One-line description for set-up paragraphs.
    pub fn describe(&self) -> String {
        let engine = match self.engine {
            EngineKind::Event => "event-driven via `tamis::scene::Scene` (`engine = \"event\"`: \
                                  TC t_c = 1 µs, rest rule on, smooth hard spheres)"
                .to_string(),
            EngineKind::Soft => format!(
                "soft spheres via `tamis::scene::Scene::thesis_default` (LSD with the (3.33) fix, \
                 Cundall–Strack μ = 0.3, rotation, velocity Verlet, dt = t_c/{})",
                self.dt_divisor
            ),
        };
        format!(
            "{engine}, Powell bed D = {:.0} mm (5 % uniform dispersion), H/D = {}, base {} D × {} D \
             laterally periodic; steel particles d = D/{} released at rest as a cube one D above \
             the bed top; e_pg = {}, e_pp = {}; ⟨t⟩ = mean of t_exit − t_init with \
             H_init = top − 2D (D: the bed's measured mean diameter); samples every {} s; cap {} s",
            BED_D * 1e3,
            self.h_over_d,
            self.lateral_over_d,
            self.lateral_over_d,
            self.ratio,
            self.e_pg,
            self.e_pp,
            self.sample_interval,
            self.time_cap
        )
    }

    fn key(&self) -> String {
        format!("{self:?}")
    }

    /// The facade scene: the thesis defaults with this description's engine, bed, blob,
    /// restitutions, seeds, sampling, cap, time-step divisor and event budget.
    pub fn scene(&self) -> Scene {
        let mut s = Scene::thesis_default();
        s.engine = self.engine;
        s.bed = BedSpec::Powell {
            diameter: BED_D,
            height_over_d: self.h_over_d,
            lateral_over_d: self.lateral_over_d,
            dispersion: 0.05,
            seed: self.seed,
        };
        s.blobs.truncate(1);
        let b = &mut s.blobs[0];
        b.count = self.n as i64;
        b.diameter = self.d();
        s.reseed(self.seed);
        s.contact.e_pg = self.e_pg;
        s.contact.e_pp = self.e_pp;
        s.observers.sample_interval = self.sample_interval;
        s.stop.time_cap = self.time_cap;
        s.dt_divisor = self.dt_divisor;
        // A budget of events: a run that grinds through tiny intervals without stalling
        // outright fails with a clear message instead of holding the report.
        s.event.max_events_per_particle =
            Some((EVENTS_PER_PARTICLE as f64 * (self.h_over_d / 14.0).max(1.0)) as u64);
        s
    }

    /// Builds the scene and runs it on its engine.
    pub fn run(&self) -> Result<Run, String> {
        let built = self.scene().build().map_err(|e| e.to_string())?;
        let h_init = built
            .h_init()
            .ok_or("the scene has no first-passage plane")?;
        let (out, _) = built.run().map_err(|e| e.to_string())?;
        Ok(Run {
            summary: RunSummary::from_observations(out.observations(), h_init),
            h_init,
            events: out.work(),
            wall_s: out.wall_s(),
            still_inside: out.still_inside(),
            obs: out.into_observations(),
        })
    }
}

/// A finished run and its analysis.
#[derive(Debug, Clone)]
pub struct Run {
    /// Raw records.
    pub obs: Observations,
    /// Headline numbers (tamis-analysis), depth = H_init.
    pub summary: RunSummary,
    /// H_init, m.
    pub h_init: f64,
    /// Events processed (event engine) or time steps (soft engine).
    pub events: u64,
    /// Engine wall time, s.
    pub wall_s: f64,
    /// Particles neither exited nor trapped at the cap.
    pub still_inside: usize,
}

impl Run {
    /// ⟨t⟩: mean net transit time t_exit − t_init, s.
    pub fn mean_transit(&self) -> Option<Estimate> {
        self.summary.net_transit.map(|s| s.mean)
    }

    /// V_stat, m/s.
    pub fn v_stat(&self) -> Option<Estimate> {
        self.summary.stationary_velocity
    }
}

/// Finished runs by scene (a failed run keeps its error message).
pub struct RunCache {
    threads: usize,
    done: HashMap<String, Result<Arc<Run>, String>>,
}

impl RunCache {
    /// An empty cache running up to `threads` scenes at once.
    pub fn new(threads: usize) -> Self {
        Self {
            threads: threads.max(1),
            done: HashMap::new(),
        }
    }

    /// Worker threads.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Runs every scene not run yet (in parallel), then returns all results in order.
    pub fn get_all(&mut self, scenes: &[Percolation]) -> Vec<Result<Arc<Run>, String>> {
        let mut todo: Vec<Percolation> = Vec::new();
        for s in scenes {
            if !self.done.contains_key(&s.key()) && !todo.contains(s) {
                todo.push(*s);
            }
        }
        let next = AtomicUsize::new(0);
        let results = Mutex::new(Vec::new());
        std::thread::scope(|scope| {
            for _ in 0..self.threads.min(todo.len()) {
                scope.spawn(|| {
                    loop {
                        let k = next.fetch_add(1, Ordering::Relaxed);
                        let Some(s) = todo.get(k) else { break };
                        let r = s.run().map(Arc::new);
                        eprintln!(
                            "  {:?} run N = {}, D/d = {}, e_pg = {}, e_pp = {}, seed {}: {}",
                            s.engine,
                            s.n,
                            s.ratio,
                            s.e_pg,
                            s.e_pp,
                            s.seed,
                            match &r {
                                Ok(r) => format!("{} events/steps, {:.1} s", r.events, r.wall_s),
                                Err(e) => format!("failed: {e}"),
                            }
                        );
                        if let Ok(mut v) = results.lock() {
                            v.push((s.key(), r));
                        }
                    }
                });
            }
        });
        for (k, r) in results.into_inner().unwrap_or_default() {
            self.done.insert(k, r);
        }
        scenes
            .iter()
            .map(|s| {
                self.done
                    .get(&s.key())
                    .cloned()
                    .unwrap_or_else(|| Err("run lost (worker panicked)".into()))
            })
            .collect()
    }
}

/// Mean over seeds of a per-run estimate: value = mean of the runs' values, standard error =
/// √(Σ seᵢ²)/k combined with the seed-to-seed scatter sd/√k (the larger). `None` if no run
/// gives a value.
pub fn over_seeds(runs: &[Arc<Run>], f: impl Fn(&Run) -> Option<Estimate>) -> Option<Estimate> {
    let v: Vec<Estimate> = runs.iter().filter_map(|r| f(r)).collect();
    combine(&v)
}

/// Mean of per-seed estimates with the error rule of [`over_seeds`]; `None` if `v` is empty.
pub fn combine(v: &[Estimate]) -> Option<Estimate> {
    let k = v.len() as f64;
    if v.is_empty() {
        return None;
    }
    let mean = v.iter().map(|e| e.value).sum::<f64>() / k;
    let within = v.iter().map(|e| e.std_error.powi(2)).sum::<f64>().sqrt() / k;
    let between = if v.len() > 1 {
        (v.iter().map(|e| (e.value - mean).powi(2)).sum::<f64>() / (k - 1.0)).sqrt() / k.sqrt()
    } else {
        0.0
    };
    Some(Estimate::new(mean, within.max(between)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_engines_get_the_same_facade_scene() {
        let p = Percolation {
            h_over_d: 3.0,
            lateral_over_d: 5.0,
            time_cap: 2.0,
            ..Percolation::thesis(20, 3)
        };
        let (event, soft) = (p.scene(), p.soft().scene());
        assert_eq!(event.engine, EngineKind::Event);
        assert_eq!(
            Scene {
                engine: EngineKind::Soft,
                ..event.clone()
            },
            soft
        );
        let (be, bs) = (event.build().unwrap(), soft.build().unwrap());
        assert_eq!(be.system, bs.system);
        assert_eq!(be.h_init(), bs.h_init());
        assert_eq!(be.event.max_events, Some(30_000 * 20 + 2_000_000));
        let r = p.run().unwrap();
        assert_eq!(r.obs.released, 20);
        assert_eq!(Some(r.h_init), be.h_init());
        assert!(r.events > 0 && r.obs.exits.len() + r.obs.trapped.len() + r.still_inside == 20);
    }
}
