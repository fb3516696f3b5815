//! The clock-driven soft-sphere engine (thesis §3.5.3): one monomorphic loop per choice of
//! normal law `N`, tangential law `T`, integrator `I` and particle–particle contacts `PP`.
//!
//! One step:
//! 1. `I::predict` moves the mobile particles to the force point;
//! 2. the neighbour search (`tamis-broadphase`, chosen per scene; default its cell-built
//!    Verlet list) is updated; when it re-found its candidate pairs, the engine re-files them
//!    into per-particle contact lists (sorted by partner, with their periodic shift), carrying
//!    each contact's history over by (particle id, partner);
//! 3. pair forces: each particle sums gravity, its bed contacts (law `pg`, the grain fixed with
//!    infinite mass) and, with `PP`, its particle contacts (law `pp`) over its **own** list in
//!    a fixed (sorted) order — fixed-size chunks of particles run on rayon workers, so the
//!    result is bit-identical whatever the thread count;
//! 4. `I::correct` completes the step;
//! 5. observers: exit plane (`z − r ≤ floor`: record, swap-remove), first passage, moment
//!    samples, rest checks for the trapping rule.
//!
//! Bed grains are never integrated. Positions are not wrapped (the lateral images are
//! resolved when the lists are built, each list entry carrying its periodic shift), so exit
//! positions and ⟨ΔR²⟩ are unwrapped for free.

use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use tamis_contact::{ContactHistory, Effective, Frame, Motion, NormalLaw, PairLaw, TangentialLaw};
use tamis_core::{
    Bed, DVec3, Domain, ExitRecord, MaterialTable, MomentSample, Observations, Particles,
    PassageRecord, System, TrappedRecord,
};
use tamis_integrate::{Integrator, State};

use crate::{SoftConfig, SoftError};
use tamis_broadphase::{Method, NeighbourSearch, SearchConfig};

/// Particles handled by one force task; fixed so that the work split, hence the result, does
/// not depend on the number of threads.
pub const CHUNK: usize = 256;

/// Verlet-list rebuilds between two re-sorts of the particles along the Morton curve.
pub const RESORT_EVERY: u64 = 8;

/// The pair laws of the two contact classes (thesis §3.5.3: k_npg, e_pg and k_npp, e_pp).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClassLaws<N: NormalLaw, T: TangentialLaw> {
    /// Particle–grain law (the grain is fixed: m_ij = m_i).
    pub pg: PairLaw<N, T>,
    /// Particle–particle law.
    pub pp: PairLaw<N, T>,
}

impl<N: NormalLaw, T: TangentialLaw> ClassLaws<N, T> {
    /// Both classes with `conventions`.
    pub fn with_conventions(self, conventions: tamis_contact::Conventions) -> Self {
        Self {
            pg: self.pg.with_conventions(conventions),
            pp: self.pp.with_conventions(conventions),
        }
    }
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum StopReason {
    /// Every released particle left through the exit plane.
    AllExited,
    /// Every particle still inside had been at rest for the stop rule's `rest_time`.
    RestTrapped,
    /// The stop rule's `time_cap` was reached.
    TimeCap,
    /// The caller's step budget ran out (`run_steps`).
    StepBudget,
}

/// Counters and phase timings of a run. Counters are deterministic; timings are wall-clock.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct RunStats {
    /// Steps taken.
    pub steps: u64,
    /// Σ over steps of the number of mobile particles.
    pub particle_steps: u64,
    /// Verlet-list rebuilds.
    pub rebuilds: u64,
    /// Re-sorts of the particles along the Morton curve (every [`RESORT_EVERY`] rebuilds).
    pub resorts: u64,
    /// Σ over steps of touching particle–grain contacts.
    pub pg_contacts: u64,
    /// Σ over steps of touching particle–particle contacts (each pair counted from both sides).
    pub pp_contacts: u64,
    /// Σ over steps of listed candidate pairs (bed + particle).
    pub candidates: u64,
    /// Largest overlap seen, as a fraction of the particle's diameter.
    pub max_overlap_ratio: f64,
    /// Σ over steps of the particles above the box top (thrown up, still flying: the top is
    /// open).
    #[serde(default)]
    pub above_top: u64,
    /// Wall time in `predict`, s.
    pub t_predict: f64,
    /// Wall time checking and rebuilding the lists, s.
    pub t_lists: f64,
    /// Wall time of the pair forces, s.
    pub t_forces: f64,
    /// Wall time in `correct`, s.
    pub t_correct: f64,
    /// Wall time of the observers and exits, s.
    pub t_observe: f64,
}

impl RunStats {
    /// Total wall time of the stepping phases, s.
    pub fn wall(&self) -> f64 {
        self.t_predict + self.t_lists + self.t_forces + self.t_correct + self.t_observe
    }

    /// Wall nanoseconds per particle-step.
    pub fn ns_per_particle_step(&self) -> f64 {
        if self.particle_steps == 0 {
            0.0
        } else {
            self.wall() * 1e9 / self.particle_steps as f64
        }
    }
}

/// Energy of the mobile particles (J): kinetic (translation + rotation), potential m g z, and
/// elastic energy stored in the touching contacts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// Kinetic energy, J.
    pub kinetic: f64,
    /// Gravitational potential energy relative to z = 0, J.
    pub potential: f64,
    /// Elastic energy of the normal springs, J.
    pub elastic: f64,
}

impl Energy {
    /// Sum of the three parts, J.
    pub fn total(&self) -> f64 {
        self.kinetic + self.potential + self.elastic
    }
}

/// A contact-list entry against a bed grain: its (periodic-image) centre and radius, and the
/// contact's history inline (the force loop streams the list, so a touching contact's history
/// costs no extra cache miss; zero-sized without friction).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct BedEntry<H> {
    pub(crate) centre: DVec3,
    pub(crate) radius: f64,
    /// Default = no contact in progress (reset at the first step without overlap).
    pub(crate) hist: H,
}

/// A contact-list entry against another particle: its index, the periodic shift to add to
/// its position, and the contact's history inline.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct PpEntry<H> {
    pub(crate) j: u32,
    /// Index into the engine's table of periodic shifts ([`SHIFT_RANGE`]).
    pub(crate) shift: u32,
    /// Default = no contact in progress.
    pub(crate) hist: H,
}

/// Periodic shifts of particle pairs are stored as a code into a table of
/// (2 SHIFT_RANGE + 1)² lateral multiples of the box: unwrapped neighbours more than
/// SHIFT_RANGE periods apart are reported as an error, never silently mishandled.
pub const SHIFT_RANGE: i32 = 3;
const SHIFT_SIDE: i32 = 2 * SHIFT_RANGE + 1;

/// The soft-sphere engine for one combination of laws and integrator.
pub struct Engine<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool> {
    pub(crate) cfg: SoftConfig,
    pub(crate) laws: ClassLaws<N, T>,
    pub(crate) integ: I,
    pub(crate) domain: Domain,
    pub(crate) materials: MaterialTable,
    pub(crate) bed: Bed,
    search: Box<dyn NeighbourSearch>,
    search_exact: bool,
    pub(crate) method: Method,
    pub(crate) gravity: DVec3,
    // Mobile particles (struct of arrays).
    pub(crate) id: Vec<u32>,
    pub(crate) pos: Vec<DVec3>,
    pub(crate) vel: Vec<DVec3>,
    pub(crate) omega: Vec<DVec3>,
    pub(crate) radius: Vec<f64>,
    pub(crate) mass: Vec<f64>,
    pub(crate) material: Vec<u16>,
    pub(crate) acc: Vec<DVec3>,
    pub(crate) alpha: Vec<DVec3>,
    // Verlet lists (CSR by particle) and the contact histories aligned with them.
    pub(crate) list_owner: Vec<u32>,
    pub(crate) ref_pos: Vec<DVec3>,
    pub(crate) bed_start: Vec<u32>,
    pub(crate) bed_list: Vec<BedEntry<ContactHistory<N, T>>>,
    pub(crate) bed_key: Vec<u32>,
    pub(crate) pp_start: Vec<u32>,
    pub(crate) pp_list: Vec<PpEntry<ContactHistory<N, T>>>,
    pub(crate) pp_key: Vec<u32>,
    pub(crate) lists_valid: bool,
    shifts: Vec<DVec3>,
    // Observers.
    pub(crate) passed: Vec<bool>,
    pub(crate) rest_since: Vec<f64>,
    pub(crate) rest_ref: Vec<DVec3>,
    pub(crate) obs: Observations,
    pub(crate) t0: f64,
    pub(crate) step: u64,
    pub(crate) next_sample: f64,
    pub(crate) next_rest: f64,
    pub(crate) all_at_rest: bool,
    pub(crate) stats: RunStats,
    pool: Option<rayon::ThreadPool>,
    /// Whether the current call runs on the pool's own threads ([`Engine::run_steps`]).
    in_pool: bool,
}

/// What a finished run returns.
#[derive(Debug, Clone, PartialEq)]
pub struct SoftOutcome {
    /// Everything the observers recorded (exits, passages, trapped, samples).
    pub observations: Observations,
    /// Why the run stopped.
    pub stop: StopReason,
    /// Counters and timings.
    pub stats: RunStats,
    /// Final state (the particles still in the box, trapped ones included).
    pub system: System,
}

struct Ctx<'a, N: NormalLaw, T: TangentialLaw> {
    laws: &'a ClassLaws<N, T>,
    dt: f64,
    gravity: DVec3,
    pos: &'a [DVec3],
    vel: &'a [DVec3],
    omega: &'a [DVec3],
    radius: &'a [f64],
    mass: &'a [f64],
    bed_start: &'a [u32],
    shifts: &'a [DVec3],
    pp_start: &'a [u32],
}

struct Job<'a, H> {
    a: usize,
    b: usize,
    acc: &'a mut [DVec3],
    alpha: &'a mut [DVec3],
    bed: &'a mut [BedEntry<H>],
    pp: &'a mut [PpEntry<H>],
}

/// What a force task returns: its counters and the reactions (partner index, Δacceleration,
/// Δangular acceleration) to apply to particles of later chunks' lists.
struct ChunkOut {
    stats: ChunkStats,
    reactions: Vec<(u32, DVec3, DVec3)>,
}

#[derive(Clone, Copy, Default)]
struct ChunkStats {
    pg: u64,
    pp: u64,
    max_ov: f64,
}

impl<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool> Engine<N, T, I, PP> {
    /// Builds the engine from a validated [`System`], the two class laws, a fresh integrator
    /// and a neighbour-search method. Every particle in `system` counts as released.
    ///
    /// # Errors
    /// [`SoftError`] when the configuration or the state is invalid.
    pub fn new(
        system: System,
        laws: ClassLaws<N, T>,
        integ: I,
        method: Method,
        cfg: SoftConfig,
    ) -> Result<Self, SoftError> {
        cfg.validate()?;
        system.validate()?;
        if !integ.is_empty() {
            return Err(SoftError::Unsupported(
                "the integrator must be fresh (no particles)".into(),
            ));
        }
        let System {
            domain,
            materials,
            bed,
            particles,
            time,
        } = system;
        let n = particles.len();
        let rmax_p = particles.max_radius();
        let search = method
            .build(
                &domain,
                &bed.pos,
                &bed.radius,
                SearchConfig::new(cfg.skin, if rmax_p > 0.0 { rmax_p } else { 1.0 }),
            )
            .map_err(|e| SoftError::Search(e.to_string()))?;
        let Particles {
            id,
            pos,
            vel,
            omega,
            radius,
            mass,
            material,
        } = particles;
        let omega = if I::ROTATION {
            omega.unwrap_or_else(|| vec![DVec3::ZERO; n])
        } else {
            Vec::new()
        };
        // Store particles in space-filling-curve order so that list partners sit close in
        // memory (the force loop's partner loads are its cache misses). The integrator is
        // fresh, so its state needs no reordering.
        let order = spatial_order(&domain, &pos, 2.0 * rmax_p + cfg.skin);
        let (id, pos, vel, radius, mass, material) = (
            permuted(id, &order),
            permuted(pos, &order),
            permuted(vel, &order),
            permuted(radius, &order),
            permuted(mass, &order),
            permuted(material, &order),
        );
        let omega = if I::ROTATION {
            permuted(omega, &order)
        } else {
            omega
        };
        let pool = if cfg.threads > 1 {
            Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(cfg.threads)
                    .build()
                    .map_err(|e| SoftError::Config {
                        what: "threads",
                        value: cfg.threads as f64,
                        bound: format!("thread pool could not start: {e}"),
                    })?,
            )
        } else {
            None
        };
        let mut integ = integ;
        for _ in 0..n {
            integ.push(cfg.gravity, DVec3::ZERO);
        }
        let passage = cfg.observers.passage_z;
        let passed = pos
            .iter()
            .map(|p| passage.is_some_and(|z| p.z < z))
            .collect();
        let mut e = Self {
            laws,
            integ,
            domain,
            materials,
            bed,
            search,
            search_exact: method.is_exact(),
            method,
            gravity: cfg.gravity,
            id,
            acc: vec![DVec3::ZERO; n],
            alpha: if I::ROTATION {
                vec![DVec3::ZERO; n]
            } else {
                Vec::new()
            },
            pos,
            vel,
            omega,
            radius,
            mass,
            material,
            list_owner: Vec::new(),
            ref_pos: Vec::new(),
            bed_start: vec![0],
            bed_list: Vec::new(),
            bed_key: Vec::new(),
            pp_start: vec![0],
            pp_list: Vec::new(),
            pp_key: Vec::new(),
            lists_valid: false,
            shifts: (0..SHIFT_SIDE * SHIFT_SIDE)
                .map(|c| {
                    let l = domain.lengths();
                    DVec3::new(
                        f64::from(c % SHIFT_SIDE - SHIFT_RANGE) * l.x,
                        f64::from(c / SHIFT_SIDE - SHIFT_RANGE) * l.y,
                        0.0,
                    )
                })
                .collect(),
            passed,
            rest_since: vec![f64::NAN; n],
            rest_ref: Vec::new(),
            obs: Observations::new(n),
            t0: time,
            step: 0,
            next_sample: time,
            next_rest: time + cfg.rest_check_interval,
            all_at_rest: false,
            stats: RunStats::default(),
            cfg,
            pool,
            in_pool: false,
        };
        e.rest_ref.clone_from(&e.pos);
        e.setup_forces()?;
        e.sample_if_due();
        Ok(e)
    }

    /// Forces on the initial state, so that the first half-kick sees the contacts a state
    /// starts with (a data file of grains already inside the bed, a restart from a peer's
    /// state), as LAMMPS and LIGGGHTS compute them at set-up. Histories are not advanced
    /// (dt = 0 in the laws, then every history back to fresh), the counters are left as they
    /// were and the lists are re-filed at the first step, so a state without contacts steps
    /// exactly as if this pass had not run.
    fn setup_forces(&mut self) -> Result<(), SoftError> {
        if self.pos.is_empty() {
            return Ok(());
        }
        let stats = self.stats;
        self.check_lists()?;
        self.forces_at(0.0);
        let fresh = ContactHistory::<N, T>::default();
        for ent in &mut self.bed_list {
            ent.hist = fresh;
        }
        for ent in &mut self.pp_list {
            ent.hist = fresh;
        }
        self.stats = stats;
        self.lists_valid = false;
        self.integ.clear();
        for i in 0..self.pos.len() {
            let alpha = if I::ROTATION {
                self.alpha[i]
            } else {
                DVec3::ZERO
            };
            self.integ.push(self.acc[i], alpha);
        }
        Ok(())
    }

    /// Replaces the stop rule (e.g. to extend the time cap of a restored run).
    ///
    /// # Errors
    /// [`SoftError::Core`] naming a non-positive value.
    pub fn set_stop_rule(&mut self, stop: tamis_core::StopRule) -> Result<(), SoftError> {
        stop.validate()?;
        self.cfg.stop = stop;
        Ok(())
    }

    /// The two class laws (for [`Engine::restore`] of a checkpoint of this engine).
    pub fn laws(&self) -> &ClassLaws<N, T> {
        &self.laws
    }

    /// The integrator with its current per-particle state.
    pub fn integrator(&self) -> &I {
        &self.integ
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.t0 + self.step as f64 * self.cfg.dt
    }

    /// Steps taken since the engine was built (or since the checkpoint's origin).
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// Mobile particles still integrated.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// Whether every particle has left.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// What the observers recorded so far.
    pub fn observations(&self) -> &Observations {
        &self.obs
    }

    /// Counters and timings so far.
    pub fn stats(&self) -> &RunStats {
        &self.stats
    }

    /// Current positions of the mobile particles (unwrapped), m.
    pub fn positions(&self) -> &[DVec3] {
        &self.pos
    }

    /// Current velocities, m/s.
    pub fn velocities(&self) -> &[DVec3] {
        &self.vel
    }

    /// Current angular velocities, rad/s (empty when rotation is not integrated).
    pub fn omegas(&self) -> &[DVec3] {
        &self.omega
    }

    /// Current ids.
    pub fn ids(&self) -> &[u32] {
        &self.id
    }

    /// The neighbour-search method.
    pub fn search_method(&self) -> Method {
        self.method
    }

    /// Work counters of the neighbour search.
    pub fn search_stats(&self) -> tamis_broadphase::SearchStats {
        self.search.stats()
    }

    /// The run settings.
    pub fn config(&self) -> &SoftConfig {
        &self.cfg
    }

    /// Energy of the mobile particles at the current state: kinetic, m g z, and the normal
    /// springs' elastic energy at the current overlaps (each pair once; history-dependent
    /// normal laws are evaluated with a fresh history, and tangential springs are not
    /// included).
    pub fn energy(&self) -> Energy {
        let g = -self.gravity.z;
        let mut kinetic = 0.0;
        let mut potential = 0.0;
        for i in 0..self.len() {
            kinetic += 0.5 * self.mass[i] * self.vel[i].length_squared();
            if I::ROTATION {
                let inertia = 0.4 * self.mass[i] * self.radius[i] * self.radius[i];
                kinetic += 0.5 * inertia * self.omega[i].length_squared();
            }
            potential += self.mass[i] * g * self.pos[i].z;
        }
        // The lists hold every touching pair once (the Verlet rule keeps a margin, so they are
        // still complete when flagged for a rebuild); after an exit they are stale until the
        // next step, and the pairs are then found by brute force.
        let mut elastic = 0.0;
        if self.list_owner != self.id {
            for i in 0..self.len() {
                let (p, r, m) = (self.pos[i], self.radius[i], self.mass[i]);
                for k in 0..self.bed.len() {
                    let d = self.domain.min_image(p - self.bed.pos[k]);
                    if let Some(f) = Frame::sphere_sphere(d, r, self.bed.radius[k]) {
                        let eff = Effective::sphere_fixed_sphere(m, r, self.bed.radius[k]);
                        elastic += self.laws.pg.normal.elastic_energy(
                            f.overlap,
                            &eff,
                            &Default::default(),
                        );
                    }
                }
                if PP {
                    for j in i + 1..self.len() {
                        let d = self.domain.min_image(p - self.pos[j]);
                        if let Some(f) = Frame::sphere_sphere(d, r, self.radius[j]) {
                            let eff = Effective::sphere_sphere(m, self.mass[j], r, self.radius[j]);
                            elastic += self.laws.pp.normal.elastic_energy(
                                f.overlap,
                                &eff,
                                &Default::default(),
                            );
                        }
                    }
                }
            }
        } else {
            for i in 0..self.len() {
                let (p, r, m) = (self.pos[i], self.radius[i], self.mass[i]);
                for e in self.bed_start[i] as usize..self.bed_start[i + 1] as usize {
                    let ent = self.bed_list[e];
                    if let Some(f) = Frame::sphere_sphere(p - ent.centre, r, ent.radius) {
                        let eff = Effective::sphere_fixed_sphere(m, r, ent.radius);
                        elastic += self.laws.pg.normal.elastic_energy(
                            f.overlap,
                            &eff,
                            &Default::default(),
                        );
                    }
                }
                if PP {
                    for e in self.pp_start[i] as usize..self.pp_start[i + 1] as usize {
                        let ent = self.pp_list[e];
                        let j = ent.j as usize;
                        let rij = p - (self.pos[j] + self.shifts[ent.shift as usize]);
                        if let Some(f) = Frame::sphere_sphere(rij, r, self.radius[j]) {
                            let eff = Effective::sphere_sphere(m, self.mass[j], r, self.radius[j]);
                            elastic += self.laws.pp.normal.elastic_energy(
                                f.overlap,
                                &eff,
                                &Default::default(),
                            );
                        }
                    }
                }
            }
        }
        Energy {
            kinetic,
            potential,
            elastic,
        }
    }

    /// Advances one time step.
    ///
    /// # Errors
    /// [`SoftError::NotFinite`] when a state becomes non-finite.
    pub fn step(&mut self) -> Result<(), SoftError> {
        let dt = self.cfg.dt;
        // On the pool with several threads, an idle worker spins through the sequential phases
        // so that it is awake for the parallel force loop (rayon puts it to sleep otherwise,
        // and waking it at every step cost more than the split saved).
        let warm = self.in_pool && self.cfg.threads > 1;
        let t_a = Instant::now();
        let (t_b, lists) = with_warm(warm, || {
            let mut st = State {
                pos: &mut self.pos,
                vel: &mut self.vel,
                omega: &mut self.omega,
            };
            self.integ.predict(&mut st, dt);
            let t_b = Instant::now();
            (t_b, self.check_lists())
        });
        lists?;
        let t_c = Instant::now();
        self.forces();
        let t_d = Instant::now();
        let (t_e, observed) = with_warm(warm, || {
            let mut st = State {
                pos: &mut self.pos,
                vel: &mut self.vel,
                omega: &mut self.omega,
            };
            self.integ.correct(&mut st, &self.acc, &self.alpha, dt);
            let t_e = Instant::now();
            self.stats.steps += 1;
            self.stats.particle_steps += self.len() as u64;
            self.step += 1;
            (t_e, self.observe())
        });
        observed?;
        let t_f = Instant::now();
        let s = &mut self.stats;
        s.t_predict += (t_b - t_a).as_secs_f64();
        s.t_lists += (t_c - t_b).as_secs_f64();
        s.t_forces += (t_d - t_c).as_secs_f64();
        s.t_correct += (t_e - t_d).as_secs_f64();
        s.t_observe += (t_f - t_e).as_secs_f64();
        Ok(())
    }

    fn check_lists(&mut self) -> Result<(), SoftError> {
        let refile = self.search_exact || !self.lists_valid;
        // Re-sort along the space-filling curve every few rebuilds (the particles drift apart
        // in memory as they mix); the lists are re-filed just after, so nothing else changes.
        let every = if self.search_exact {
            1000
        } else {
            RESORT_EVERY
        };
        if refile && self.stats.rebuilds > 0 && self.stats.rebuilds.is_multiple_of(every) {
            self.resort();
        }
        if self.search_exact {
            // Exact methods re-find the candidates at every step.
            self.search
                .update(&self.pos, &self.radius)
                .map_err(|e| self.search_error(e))?;
            self.rebuild()?;
        } else if !self.lists_valid {
            // Verlet-list methods: the engine owns the displacement rule (checked in the
            // observers' pass) and asks the search for a rebuild when it fires.
            self.search
                .rebuild(&self.pos, &self.radius)
                .map_err(|e| self.search_error(e))?;
            self.rebuild()?;
        }
        Ok(())
    }

    /// Reorders every per-particle column (and the integrator's state) along the Morton
    /// curve of the current positions. Only before a re-filing of the lists: the old lists are
    /// read through `list_owner` and the ids, never through the new indices.
    fn resort(&mut self) {
        let rmax = self.radius.iter().fold(0.0_f64, |a, &r| a.max(r));
        let order = spatial_order(&self.domain, &self.pos, 2.0 * rmax + self.cfg.skin);
        if order.iter().enumerate().all(|(k, &i)| k == i) {
            return;
        }
        let p = |v: &mut Vec<DVec3>| *v = permuted(std::mem::take(v), &order);
        p(&mut self.pos);
        p(&mut self.vel);
        p(&mut self.acc);
        p(&mut self.rest_ref);
        if I::ROTATION {
            p(&mut self.omega);
            p(&mut self.alpha);
        }
        self.id = permuted(std::mem::take(&mut self.id), &order);
        self.radius = permuted(std::mem::take(&mut self.radius), &order);
        self.mass = permuted(std::mem::take(&mut self.mass), &order);
        self.material = permuted(std::mem::take(&mut self.material), &order);
        self.passed = permuted(std::mem::take(&mut self.passed), &order);
        self.rest_since = permuted(std::mem::take(&mut self.rest_since), &order);
        self.integ.permute(&order);
        self.stats.resorts += 1;
    }

    /// Rebuilds the neighbour search's own structure at the current positions (after a
    /// restore), leaving the engine's lists as they are.
    pub(crate) fn resync_search(&mut self) -> Result<(), SoftError> {
        if !self.pos.is_empty() {
            self.search
                .rebuild(&self.pos, &self.radius)
                .map_err(|e| self.search_error(e))?;
        }
        Ok(())
    }

    fn search_error(&self, e: tamis_broadphase::BroadphaseError) -> SoftError {
        match (0..self.pos.len()).find(|&i| !(self.pos[i].is_finite() && self.vel[i].is_finite())) {
            Some(i) => self.bad_particle(i),
            None => SoftError::Search(e.to_string()),
        }
    }

    fn bad_particle(&self, i: usize) -> SoftError {
        SoftError::NotFinite {
            id: self.id[i],
            step: self.step,
            time: self.time(),
        }
    }

    /// Re-files the search's candidate pairs into per-particle lists sorted by partner, each
    /// entry with its periodic shift: bed pairs under their particle, particle pairs once,
    /// under the lower index. Touching contacts keep their history, found by (particle id,
    /// grain) or (lower id, higher id).
    pub(crate) fn rebuild(&mut self) -> Result<(), SoftError> {
        use std::collections::HashMap;
        let n = self.pos.len();
        self.stats.rebuilds += 1;
        let lengths = self.domain.lengths();
        let per = self.domain.periodic();
        let shift_of = |d: DVec3| -> DVec3 {
            // Multiple of the box length that brings d to its minimum image.
            let mut s = DVec3::ZERO;
            for a in 0..3 {
                if per[a] {
                    s[a] = (d[a] / lengths[a]).round() * lengths[a];
                }
            }
            s
        };
        // Contacts in progress (non-default history) of the old lists.
        let has_history = PairLaw::<N, T>::HAS_HISTORY;
        let fresh = ContactHistory::<N, T>::default();
        let mut old_bed: HashMap<(u32, u32), ContactHistory<N, T>> = HashMap::new();
        let mut old_pp: HashMap<(u32, u32), ContactHistory<N, T>> = HashMap::new();
        if has_history {
            for (k, &owner) in self.list_owner.iter().enumerate() {
                for e in self.bed_start[k] as usize..self.bed_start[k + 1] as usize {
                    if self.bed_list[e].hist != fresh {
                        old_bed.insert((owner, self.bed_key[e]), self.bed_list[e].hist);
                    }
                }
                if PP {
                    for e in self.pp_start[k] as usize..self.pp_start[k + 1] as usize {
                        if self.pp_list[e].hist != fresh {
                            let other = self.pp_key[e];
                            old_pp
                                .insert((owner.min(other), owner.max(other)), self.pp_list[e].hist);
                        }
                    }
                }
            }
        }
        let pairs = self.search.pairs();
        // Bed lists: counting sort by particle, then by grain within a particle.
        let mut bed_start = vec![0u32; n + 1];
        for &(i, _) in pairs.fixed {
            bed_start[i as usize + 1] += 1;
        }
        for i in 0..n {
            bed_start[i + 1] += bed_start[i];
        }
        let nb = bed_start[n] as usize;
        let mut bed_key = vec![0u32; nb];
        let mut fill = bed_start.clone();
        for &(i, k) in pairs.fixed {
            bed_key[fill[i as usize] as usize] = k;
            fill[i as usize] += 1;
        }
        // The old lists' buffers are reused (their histories are in the maps now), so a
        // rebuild never holds two generations of lists at once.
        let mut bed_list = std::mem::take(&mut self.bed_list);
        bed_list.clear();
        bed_list.reserve(nb);
        let mut pp_list = std::mem::take(&mut self.pp_list);
        pp_list.clear();
        let mut pp_key = std::mem::take(&mut self.pp_key);
        pp_key.clear();
        for i in 0..n {
            let (a, b) = (bed_start[i] as usize, bed_start[i + 1] as usize);
            bed_key[a..b].sort_unstable();
            for &k in &bed_key[a..b] {
                let c = self.bed.pos[k as usize];
                let hist = if has_history {
                    old_bed.get(&(self.id[i], k)).copied().unwrap_or(fresh)
                } else {
                    fresh
                };
                bed_list.push(BedEntry {
                    centre: c + shift_of(self.pos[i] - c),
                    radius: self.bed.radius[k as usize],
                    hist,
                });
            }
        }
        // Particle lists: each pair once, under its lower index; the force loop applies the
        // reaction to the partner after the parallel part, in a fixed order.
        let mut pp_start = vec![0u32; n + 1];
        if PP {
            for &(i, j) in pairs.mobile {
                pp_start[i.min(j) as usize + 1] += 1;
            }
            for i in 0..n {
                pp_start[i + 1] += pp_start[i];
            }
            let np = pp_start[n] as usize;
            let mut partner = vec![(0u32, 0u32); np];
            let mut fill = pp_start.clone();
            for &(i, j) in pairs.mobile {
                let (lo, hi) = (i.min(j), i.max(j));
                partner[fill[lo as usize] as usize] = (self.id[hi as usize], hi);
                fill[lo as usize] += 1;
            }
            pp_list.reserve(np);
            pp_key.reserve(np);
            for i in 0..n {
                let (a, b) = (pp_start[i] as usize, pp_start[i + 1] as usize);
                partner[a..b].sort_unstable();
                for e in a..b {
                    let (key, j) = partner[e];
                    let sh = shift_of(self.pos[i] - self.pos[j as usize]);
                    let kx = (sh.x / lengths.x).round() as i32;
                    let ky = (sh.y / lengths.y).round() as i32;
                    if kx.abs() > SHIFT_RANGE || ky.abs() > SHIFT_RANGE {
                        // Leave consistent (empty) lists behind: the step fails, nothing reads
                        // a half-built list.
                        self.bed_start = vec![0; n + 1];
                        self.pp_start = vec![0; n + 1];
                        self.bed_key.clear();
                        self.list_owner.clone_from(&self.id);
                        self.lists_valid = false;
                        return Err(SoftError::Unsupported(format!(
                            "particles id {} and {} are neighbours {kx} x {ky} periods apart in unwrapped coordinates (at most {SHIFT_RANGE})",
                            self.id[i], key
                        )));
                    }
                    let id = self.id[i];
                    let hist = if has_history {
                        old_pp
                            .get(&(id.min(key), id.max(key)))
                            .copied()
                            .unwrap_or(fresh)
                    } else {
                        fresh
                    };
                    pp_list.push(PpEntry {
                        j,
                        shift: ((ky + SHIFT_RANGE) * SHIFT_SIDE + kx + SHIFT_RANGE) as u32,
                        hist,
                    });
                    pp_key.push(key);
                }
            }
        }
        self.bed_start = bed_start;
        self.bed_list = bed_list;
        self.bed_key = bed_key;
        self.pp_start = pp_start;
        self.pp_list = pp_list;
        self.pp_key = pp_key;
        self.list_owner.clone_from(&self.id);
        self.ref_pos.clone_from(&self.pos);
        self.lists_valid = true;
        Ok(())
    }

    fn forces(&mut self) {
        self.forces_at(self.cfg.dt);
    }

    /// Pair forces with `dt` as the laws' step (0 at set-up: springs do not advance).
    fn forces_at(&mut self, dt: f64) {
        let n = self.pos.len();
        let (nb_total, np_total) = (self.bed_list.len(), self.pp_list.len());
        let ctx = Ctx {
            laws: &self.laws,
            dt,
            gravity: self.gravity,
            pos: &self.pos,
            vel: &self.vel,
            omega: &self.omega,
            radius: &self.radius,
            mass: &self.mass,
            bed_start: &self.bed_start,
            shifts: &self.shifts,
            pp_start: &self.pp_start,
        };
        let mut jobs = Vec::with_capacity(n.div_ceil(CHUNK));
        let (mut acc, mut alpha) = (&mut self.acc[..], &mut self.alpha[..]);
        let (mut bl, mut pl) = (&mut self.bed_list[..], &mut self.pp_list[..]);
        let mut a = 0;
        while a < n {
            let b = (a + CHUNK).min(n);
            let (x, rest) = acc.split_at_mut(b - a);
            acc = rest;
            let (y, rest) = alpha.split_at_mut(if I::ROTATION { b - a } else { 0 });
            alpha = rest;
            let nb = (ctx.bed_start[b] - ctx.bed_start[a]) as usize;
            let (z, rest) = bl.split_at_mut(nb);
            bl = rest;
            let np = if PP {
                (ctx.pp_start[b] - ctx.pp_start[a]) as usize
            } else {
                0
            };
            let (w, rest) = pl.split_at_mut(np);
            pl = rest;
            jobs.push(Job {
                a,
                b,
                acc: x,
                alpha: y,
                bed: z,
                pp: w,
            });
            a = b;
        }
        let par = |jobs: Vec<Job<'_, _>>| -> Vec<ChunkOut> {
            jobs.into_par_iter()
                .map(|j| kernel::<N, T, I, PP>(&ctx, j))
                .collect()
        };
        let results: Vec<ChunkOut> = match &self.pool {
            _ if self.in_pool && jobs.len() > 1 => par(jobs),
            Some(pool) if jobs.len() > 1 => pool.install(|| par(jobs)),
            _ => jobs
                .into_iter()
                .map(|j| kernel::<N, T, I, PP>(&ctx, j))
                .collect(),
        };
        // Reactions on the partners of particle pairs, in chunk then list order: the same
        // order whatever the number of threads.
        for r in results {
            for (j, da, dw) in r.reactions {
                self.acc[j as usize] += da;
                if I::ROTATION {
                    self.alpha[j as usize] += dw;
                }
            }
            self.stats.pg_contacts += r.stats.pg;
            self.stats.pp_contacts += r.stats.pp;
            self.stats.max_overlap_ratio = self.stats.max_overlap_ratio.max(r.stats.max_ov);
        }
        self.stats.candidates += (nb_total + np_total) as u64;
    }

    /// One pass after `correct`: first passage, exit plane, box top, and the Verlet
    /// displacement check for the next step.
    fn observe(&mut self) -> Result<(), SoftError> {
        let time = self.time();
        let floor = self.cfg.observers.exit_floor_z;
        let pz = self.cfg.observers.passage_z.unwrap_or(f64::NEG_INFINITY);
        let top = self.domain.hi().z;
        // 10 % margin on skin/2: the predictor of the next step moves a particle by v dt, far
        // less than 0.05 skin at any speed the scene can reach.
        let half = 0.45 * self.cfg.skin;
        let thr = half * half;
        let mut exited = false;
        let mut above = 0;
        for i in (0..self.pos.len()).rev() {
            let p = self.pos[i];
            if p.z < pz && !self.passed[i] {
                self.passed[i] = true;
                self.obs.first_passage.push(PassageRecord {
                    id: self.id[i],
                    time,
                });
            }
            if p.z - self.radius[i] <= floor {
                self.obs.exits.push(ExitRecord {
                    id: self.id[i],
                    time,
                    x: p.x,
                    y: p.y,
                });
                self.remove(i);
                exited = true;
                continue;
            }
            // The space above the bed is open: a grain thrown above the box top keeps flying
            // and comes back. The search grids clamp it into their top cells, where every
            // partner is still found (`tamis_broadphase::grid`).
            if p.z >= top {
                above += 1;
            }
            // NaN fails the comparison too, and the rebuild then names the particle.
            let d2 = (p - self.ref_pos[i]).length_squared();
            if d2 > thr || d2.is_nan() {
                self.lists_valid = false;
            }
        }
        self.stats.above_top += above;
        if exited {
            self.lists_valid = false;
        }
        self.sample_if_due();
        if time >= self.next_rest {
            self.next_rest = time + self.cfg.rest_check_interval;
            // Trapped = confined within rest_radius of an anchor for rest_time: a wedged grain
            // rolls to and fro in its pocket forever (no rolling resistance, undamped
            // tangential springs), a grain crossing a pore or bouncing does not stay confined.
            // Leaving the ball re-anchors at the current position.
            let reach = self.cfg.rest_radius;
            let mut all = !self.pos.is_empty();
            for i in 0..self.pos.len() {
                let moved = (self.pos[i] - self.rest_ref[i]).length_squared();
                if moved > reach * reach || moved.is_nan() || self.rest_since[i].is_nan() {
                    self.rest_ref[i] = self.pos[i];
                    self.rest_since[i] = time;
                }
                all &= time - self.rest_since[i] >= self.cfg.stop.rest_time;
            }
            self.all_at_rest = all;
        }
        Ok(())
    }

    fn sample_if_due(&mut self) {
        let time = self.time();
        if time >= self.next_sample {
            if let Some(s) = MomentSample::from_positions(time, self.pos.iter().copied()) {
                self.obs.samples.push(s);
            }
            // Keep the schedule on the grid t0 + k * interval.
            let iv = self.cfg.observers.sample_interval;
            let k = ((time - self.t0) / iv).floor() + 1.0;
            self.next_sample = self.t0 + k * iv;
        }
    }

    fn remove(&mut self, i: usize) {
        self.id.swap_remove(i);
        self.pos.swap_remove(i);
        self.vel.swap_remove(i);
        if I::ROTATION {
            self.omega.swap_remove(i);
            self.alpha.swap_remove(i);
        }
        self.radius.swap_remove(i);
        self.mass.swap_remove(i);
        self.material.swap_remove(i);
        self.acc.swap_remove(i);
        self.passed.swap_remove(i);
        self.rest_since.swap_remove(i);
        self.rest_ref.swap_remove(i);
        self.ref_pos.swap_remove(i);
        self.integ.swap_remove(i);
    }

    /// Whether the stop rule is met now.
    pub fn stop_reason(&self) -> Option<StopReason> {
        if self.pos.is_empty() {
            Some(StopReason::AllExited)
        } else if self.all_at_rest {
            Some(StopReason::RestTrapped)
        } else if self.time() >= self.cfg.stop.time_cap {
            Some(StopReason::TimeCap)
        } else {
            None
        }
    }

    /// Runs until the stop rule is met or `max_steps` steps have been taken; returns the
    /// reason ([`StopReason::StepBudget`] when the budget ran out first).
    ///
    /// # Errors
    /// As [`Self::step`].
    pub fn run_steps(&mut self, max_steps: u64) -> Result<StopReason, SoftError> {
        match self.pool.take() {
            Some(pool) => {
                // The whole loop runs on the pool's threads: the sequential phases occupy one of
                // its workers instead of an extra thread that idle-spinning workers would
                // compete with for the cores (2 workers + 1 caller on 2 cores was slower than
                // 1 thread).
                self.in_pool = true;
                let r = pool.install(|| self.run_steps_here(max_steps));
                self.in_pool = false;
                self.pool = Some(pool);
                r
            }
            None => self.run_steps_here(max_steps),
        }
    }

    fn run_steps_here(&mut self, max_steps: u64) -> Result<StopReason, SoftError> {
        for _ in 0..max_steps {
            if let Some(r) = self.stop_reason() {
                return Ok(r);
            }
            self.step()?;
        }
        Ok(self.stop_reason().unwrap_or(StopReason::StepBudget))
    }

    /// Runs to the stop rule and returns the outcome: the particles at rest for `rest_time`
    /// are recorded as trapped (position and since when); the accounting is checked.
    ///
    /// # Errors
    /// As [`Self::step`]; [`SoftError::Core`] if the accounting fails (a bug).
    pub fn run(mut self) -> Result<SoftOutcome, SoftError> {
        let stop = self.run_steps(u64::MAX)?;
        self.finish(stop)
    }

    /// Ends a run: records the trapped particles and returns the outcome.
    ///
    /// # Errors
    /// [`SoftError::Core`] if the accounting fails.
    pub fn finish(mut self, stop: StopReason) -> Result<SoftOutcome, SoftError> {
        let time = self.time();
        for i in 0..self.pos.len() {
            let since = self.rest_since[i];
            if !since.is_nan() && time - since >= self.cfg.stop.rest_time {
                self.obs.trapped.push(TrappedRecord {
                    id: self.id[i],
                    position: self.pos[i],
                    since,
                });
            }
        }
        let inside = self.pos.len() - self.obs.trapped.len();
        self.obs.check_accounting(inside)?;
        let n = self.pos.len();
        let particles = Particles {
            id: self.id,
            pos: self.pos,
            vel: self.vel,
            omega: I::ROTATION.then_some(self.omega),
            radius: self.radius,
            mass: self.mass,
            material: self.material,
        };
        debug_assert_eq!(particles.len(), n);
        Ok(SoftOutcome {
            observations: self.obs,
            stop,
            stats: self.stats,
            system: System {
                domain: self.domain,
                materials: self.materials,
                bed: self.bed,
                particles,
                time,
            },
        })
    }
}

/// Runs `f`; with `warm`, on a rayon pool, lets another worker spin until `f` is done (it runs
/// nothing else: if no worker takes the spinner, this thread finds the flag set and returns).
fn with_warm<R: Send>(warm: bool, f: impl FnOnce() -> R + Send) -> R {
    if !warm {
        return f();
    }
    let done = std::sync::atomic::AtomicBool::new(false);
    let (r, ()) = rayon::join(
        || {
            let r = f();
            done.store(true, std::sync::atomic::Ordering::Release);
            r
        },
        || {
            while !done.load(std::sync::atomic::Ordering::Acquire) {
                std::hint::spin_loop();
            }
        },
    );
    r
}

/// Indices of `pos` sorted along a Morton (Z-order) curve over cells of side `cell` of the
/// wrapped positions; ties keep index order, so the order is deterministic.
fn spatial_order(domain: &Domain, pos: &[DVec3], cell: f64) -> Vec<usize> {
    // Spreads the low 21 bits of x so that two zero bits separate consecutive ones.
    fn spread(x: u64) -> u64 {
        let mut x = x & 0x1f_ffff;
        x = (x | x << 32) & 0x001f_0000_0000_ffff;
        x = (x | x << 16) & 0x001f_0000_ff00_00ff;
        x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
        x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
        (x | x << 2) & 0x1249_2492_4924_9249
    }
    let lo = domain.lo();
    let cell = if cell > 0.0 && cell.is_finite() {
        cell
    } else {
        1.0
    };
    let key = |p: DVec3| -> u64 {
        let w = domain.wrap(p) - lo;
        let c = |x: f64| (x / cell).clamp(0.0, 2_097_151.0) as u64;
        spread(c(w.x)) | spread(c(w.y)) << 1 | spread(c(w.z)) << 2
    };
    let mut keyed: Vec<(u64, usize)> = pos.iter().enumerate().map(|(i, &p)| (key(p), i)).collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, i)| i).collect()
}

fn permuted<T: Copy>(v: Vec<T>, order: &[usize]) -> Vec<T> {
    order.iter().map(|&i| v[i]).collect()
}

/// Ends a contact that no longer overlaps: its history goes back to the default, the state
/// of a new contact (a write only at separation; nothing at all without friction).
#[inline]
fn separate<H: Copy + Default + PartialEq>(hist: &mut H, has_history: bool) {
    if has_history && *hist != H::default() {
        *hist = H::default();
    }
}

#[inline]
fn kernel<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool>(
    ctx: &Ctx<'_, N, T>,
    job: Job<'_, ContactHistory<N, T>>,
) -> ChunkOut {
    let has_history = PairLaw::<N, T>::HAS_HISTORY;
    let rot = I::ROTATION && T::NEEDS_ROTATION;
    let mut st = ChunkStats::default();
    let mut reactions = Vec::new();
    let bed_base = ctx.bed_start[job.a] as usize;
    let pp_base = ctx.pp_start[job.a] as usize;
    let mut seen = 0;
    for i in job.a..job.b {
        let p = ctx.pos[i];
        let v = ctx.vel[i];
        let r = ctx.radius[i];
        let m = ctx.mass[i];
        let w = if I::ROTATION {
            ctx.omega[i]
        } else {
            DVec3::ZERO
        };
        let mut f = DVec3::ZERO;
        let mut tq = DVec3::ZERO;
        let (e0, e1) = (ctx.bed_start[i] as usize, ctx.bed_start[i + 1] as usize);
        for ent in &mut job.bed[e0 - bed_base..e1 - bed_base] {
            if let Some(frame) = Frame::sphere_sphere(p - ent.centre, r, ent.radius) {
                let mut h = ent.hist;
                let eff = Effective::sphere_fixed_sphere(m, r, ent.radius);
                let motion = Motion {
                    v_ij: v,
                    w_i: w,
                    w_j: DVec3::ZERO,
                };
                let cf = ctx.laws.pg.force(&frame, &motion, &eff, ctx.dt, &mut h);
                if has_history {
                    ent.hist = h;
                }
                f += cf.force;
                if rot {
                    tq += cf.torque_i;
                }
                st.pg += 1;
                st.max_ov = st.max_ov.max(frame.overlap / (2.0 * r));
            } else {
                separate(&mut ent.hist, has_history);
            }
        }
        if PP {
            let (e0, e1) = (ctx.pp_start[i] as usize, ctx.pp_start[i + 1] as usize);
            for ent in &mut job.pp[e0 - pp_base..e1 - pp_base] {
                let j = ent.j as usize;
                let rj = ctx.radius[j];
                let rij = p - (ctx.pos[j] + ctx.shifts[ent.shift as usize]);
                if let Some(frame) = Frame::sphere_sphere(rij, r, rj) {
                    let mut h = ent.hist;
                    let mj = ctx.mass[j];
                    let eff = Effective::sphere_sphere(m, mj, r, rj);
                    let motion = Motion {
                        v_ij: v - ctx.vel[j],
                        w_i: w,
                        w_j: if I::ROTATION {
                            ctx.omega[j]
                        } else {
                            DVec3::ZERO
                        },
                    };
                    let cf = ctx.laws.pp.force(&frame, &motion, &eff, ctx.dt, &mut h);
                    if has_history {
                        ent.hist = h;
                    }
                    f += cf.force;
                    let dw = if rot {
                        tq += cf.torque_i;
                        cf.torque_j / (0.4 * mj * rj * rj)
                    } else {
                        DVec3::ZERO
                    };
                    reactions.push((ent.j, -cf.force / mj, dw));
                    st.pp += 2;
                    st.max_ov = st.max_ov.max(frame.overlap / (2.0 * r.min(rj)));
                } else {
                    separate(&mut ent.hist, has_history);
                }
            }
        }
        // Free flight (the vast majority of particle-steps) costs no division.
        let li = i - job.a;
        let touched = st.pg + st.pp != seen;
        seen = st.pg + st.pp;
        job.acc[li] = if touched {
            ctx.gravity + f / m
        } else {
            ctx.gravity
        };
        if I::ROTATION {
            job.alpha[li] = if rot && touched {
                tq / (0.4 * m * r * r)
            } else {
                DVec3::ZERO
            };
        }
    }
    ChunkOut {
        stats: st,
        reactions,
    }
}
