//! The clock-driven soft-sphere engine (thesis §3.5.3): one monomorphic loop per choice of
//! normal law `N`, tangential law `T`, integrator `I` and particle–particle contacts `PP`.
//!
//! One step:
//! 1. `I::predict` moves the mobile particles to the force point;
//! 2. the contact lists are brought up to date as the neighbour search's own
//!    [`RebuildPolicy`] says (an exact search at every step, a
//!    Verlet list when a particle moved past its threshold); new candidates are re-filed into
//!    per-particle lists sorted by partner, with their periodic shift, carrying each contact's
//!    history over by (particle id, partner) — `engine/lists.rs`;
//! 3. pair forces: each particle sums gravity, its bed contacts (law `pg`, the grain fixed with
//!    infinite mass) and, with `PP`, its particle contacts (law `pp`) over its **own** list in
//!    a fixed (sorted) order — fixed-size chunks of particles run on rayon workers, so the
//!    result is bit-identical whatever the thread count — `engine/forces.rs`;
//! 4. `I::correct` completes the step;
//! 5. observers: exit plane (`z − r ≤ floor`: record, swap-remove), first passage, samples,
//!    rest checks for the trapping rule, every record through the [`Observer`] seam —
//!    `engine/observe.rs`.
//!
//! Bed grains are never integrated. Positions are not wrapped (the lateral images are
//! resolved when the lists are built, each list entry carrying its periodic shift), so exit
//! positions and ⟨ΔR²⟩ are unwrapped for free.

mod forces;
pub(crate) mod lists;
pub(crate) mod multirate;
mod observe;
pub(crate) mod state;

use std::time::Instant;

use tamis_broadphase::{Method, NeighbourSearch, RebuildPolicy, SearchConfig};
use tamis_contact::{ContactHistory, NormalLaw, PairLaw, TangentialLaw};
use tamis_core::morton::morton_order;
use tamis_core::{Bed, DVec3, Domain, MaterialTable, Observations, Observer, System};
use tamis_integrate::{Integrator, State};

pub use forces::CHUNK;
pub use lists::{RESORT_EVERY, RESORT_EVERY_EXACT, SHIFT_RANGE};
pub use multirate::{MIN_FLIGHT, MultirateStats, RETRY_AFTER, RETRY_MAX};
pub use state::PHASE_EVERY;

use self::forces::with_warm;
use self::lists::ContactLists;
use self::multirate::{FreeSet, MrCtx};
use self::state::{Clock, Columns, Ledger, PhaseClock, Watch};
use crate::{RunStats, SoftConfig, SoftError, SoftOutcome, Stepping, StopReason};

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

/// The soft-sphere engine for one combination of laws and integrator.
pub struct Engine<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool> {
    pub(crate) cfg: SoftConfig,
    pub(crate) laws: ClassLaws<N, T>,
    pub(crate) integ: I,
    pub(crate) domain: Domain,
    pub(crate) materials: MaterialTable,
    pub(crate) bed: Bed,
    search: Box<dyn NeighbourSearch>,
    /// The search's own rule for when its candidates must be re-found.
    policy: RebuildPolicy,
    pub(crate) method: Method,
    pub(crate) cols: Columns,
    pub(crate) lists: ContactLists<ContactHistory<N, T>>,
    /// Lateral periodic shifts indexed by the particle entries' codes.
    pub(crate) shifts: Vec<DVec3>,
    pub(crate) watch: Watch,
    pub(crate) clock: Clock,
    pub(crate) stats: RunStats,
    /// The sampled phase times behind `stats`' phase times.
    pub(crate) phase: PhaseClock,
    /// Energy dissipated by the contacts and carried out by exits so far (with
    /// `cfg.track_dissipation`).
    pub(crate) ledger: Ledger,
    /// The particles held as parabolas (multi-rate stepping; empty with plain stepping).
    pub(crate) free: FreeSet,
    /// What multi-rate stepping derives from the scene (`None` with plain stepping).
    pub(crate) mr: Option<Box<MrCtx>>,
    pool: Option<rayon::ThreadPool>,
    /// Whether the current call runs on the pool's own threads ([`Engine::run_steps`]).
    in_pool: bool,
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
            return Err(SoftError::IntegratorNotFresh {
                scheme: I::NAME,
                particles: integ.len(),
            });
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
        let search = method.build(
            &domain,
            &bed.pos,
            &bed.radius,
            SearchConfig::new(cfg.skin, if rmax_p > 0.0 { rmax_p } else { 1.0 }),
        )?;
        let policy = search.rebuild_policy();
        let mut cols = Columns::from_particles(particles, I::ROTATION);
        // Store particles in space-filling-curve order so that list partners sit close in
        // memory (the force loop's partner loads are its cache misses). The integrator is
        // fresh, so its state needs no reordering.
        let order = morton_order(&domain, &cols.pos, 2.0 * rmax_p + cfg.skin);
        cols.permute(&order, I::ROTATION);
        let pool = if cfg.threads > 1 {
            Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(cfg.threads)
                    .build()
                    .map_err(|e| SoftError::ThreadPool {
                        threads: cfg.threads,
                        reason: e.to_string(),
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
        let watch = Watch {
            passed: cols
                .pos
                .iter()
                .map(|p| passage.is_some_and(|z| p.z < z))
                .collect(),
            rest_since: vec![f64::NAN; n],
            rest_ref: cols.pos.clone(),
            try_free: vec![0; n],
            backoff: vec![multirate::RETRY_AFTER as u32; n],
            next_rest: time + cfg.rest_check_interval,
            all_at_rest: false,
            recorder: tamis_core::Recorder::new(n, time, cfg.observers.sample_interval),
        };
        let mr = match cfg.stepping {
            Stepping::Plain => None,
            Stepping::Multirate => Some(Box::new(MrCtx::new(
                &domain,
                &bed.pos,
                &bed.radius,
                if rmax_p > 0.0 { rmax_p } else { cfg.skin },
                cfg.skin,
                policy,
            )?)),
        };
        let mut e = Self {
            laws,
            integ,
            domain,
            materials,
            bed,
            search,
            policy,
            method,
            cols,
            lists: ContactLists::empty(),
            shifts: lists::shift_table(domain.lengths()),
            watch,
            clock: Clock { t0: time, step: 0 },
            stats: RunStats::default(),
            phase: PhaseClock::default(),
            ledger: Ledger::default(),
            free: FreeSet::default(),
            mr,
            cfg,
            pool,
            in_pool: false,
        };
        e.setup_forces()?;
        e.sample_due(&mut ());
        Ok(e)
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
        self.clock.t0 + self.clock.step as f64 * self.cfg.dt
    }

    /// Steps taken since the engine was built (or since the checkpoint's origin).
    pub fn steps(&self) -> u64 {
        self.clock.step
    }

    /// Mobile particles still in the box (stepped and, with multi-rate stepping, free).
    pub fn len(&self) -> usize {
        self.cols.len() + self.free.live
    }

    /// Whether every particle has left.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Particles stepped by the integrator now (all of them with plain stepping; the accessors
    /// [`Self::positions`], [`Self::velocities`], [`Self::omegas`] and [`Self::ids`] show these,
    /// [`Self::snapshot`] shows every particle).
    pub fn stepped_len(&self) -> usize {
        self.cols.len()
    }

    /// Every particle still in the box at the current step, stepped ones first (in the
    /// engine's order), then the free ones evaluated on their parabolas.
    pub fn snapshot(&self) -> tamis_core::Particles {
        let mut p = self.cols.clone().into_particles(I::ROTATION);
        self.for_each_free(|g, x, v| {
            p.id.push(g.id);
            p.pos.push(x);
            p.vel.push(v);
            if let Some(w) = p.omega.as_mut() {
                w.push(g.omega);
            }
            p.radius.push(g.radius);
            p.mass.push(g.mass);
            p.material.push(g.material);
        });
        p
    }

    /// What the standard recorder saw so far.
    pub fn observations(&self) -> &Observations {
        self.watch.recorder.observations()
    }

    /// Counters and timings so far.
    pub fn stats(&self) -> &RunStats {
        &self.stats
    }

    /// Current positions of the stepped particles (unwrapped), m.
    pub fn positions(&self) -> &[DVec3] {
        &self.cols.pos
    }

    /// Current velocities, m/s.
    pub fn velocities(&self) -> &[DVec3] {
        &self.cols.vel
    }

    /// Current angular velocities, rad/s (empty when rotation is not integrated).
    pub fn omegas(&self) -> &[DVec3] {
        &self.cols.omega
    }

    /// Current ids.
    pub fn ids(&self) -> &[u32] {
        &self.cols.id
    }

    /// The neighbour-search method.
    pub fn search_method(&self) -> Method {
        self.method
    }

    /// The neighbour search's rule for re-finding its candidates, as the engine applies it.
    pub fn rebuild_policy(&self) -> RebuildPolicy {
        self.policy
    }

    /// Work counters of the neighbour search.
    pub fn search_stats(&self) -> tamis_broadphase::SearchStats {
        self.search.stats()
    }

    /// The run settings.
    pub fn config(&self) -> &SoftConfig {
        &self.cfg
    }

    /// Advances one time step.
    ///
    /// # Errors
    /// As [`Self::step_with`].
    pub fn step(&mut self) -> Result<(), SoftError> {
        self.step_with(&mut ())
    }

    /// Advances one time step, reporting exits, first passages and due samples to `obs` as
    /// well as to the standard recorder.
    ///
    /// # Errors
    /// [`SoftError::NotFinite`] when a state becomes non-finite; [`SoftError::Search`] or
    /// [`SoftError::PeriodicImagesTooFar`] when the contact lists cannot be built.
    pub fn step_with<O: Observer + Send + ?Sized>(&mut self, obs: &mut O) -> Result<(), SoftError> {
        self.step_from(obs, Instant::now()).map(|_| ())
    }

    /// One step whose wall time counts from `t_a` (the end of the previous step in a run, so
    /// that a step costs one clock reading); returns the end. The phases are timed on every
    /// [`PHASE_EVERY`]-th step only and [`RunStats`]' phase times are those samples scaled to
    /// the measured total: with a few stepped particles a step costs about a microsecond, and
    /// timing each phase of every step would cost a tenth of that.
    fn step_from<O: Observer + Send + ?Sized>(
        &mut self,
        obs: &mut O,
        t_a: Instant,
    ) -> Result<Instant, SoftError> {
        let dt = self.cfg.dt;
        let timed = self.stats.steps.is_multiple_of(PHASE_EVERY);
        self.phase.timed = timed;
        let stamp = || timed.then(Instant::now);
        // On the pool with several threads, an idle worker spins through the sequential phases
        // so that it is awake for the parallel force loop (rayon puts it to sleep otherwise,
        // and waking it at every step cost more than the split saved).
        let warm = self.in_pool && self.cfg.threads > 1;
        let (t_b, lists) = with_warm(warm, || {
            let mut st = State {
                pos: &mut self.cols.pos,
                vel: &mut self.cols.vel,
                omega: &mut self.cols.omega,
            };
            self.integ.predict(&mut st, dt);
            let t_b = stamp();
            (t_b, self.check_lists())
        });
        lists?;
        let t_c = stamp();
        self.forces_at(dt);
        let t_d = stamp();
        let t_e = with_warm(warm, || {
            let c = &mut self.cols;
            let mut st = State {
                pos: &mut c.pos,
                vel: &mut c.vel,
                omega: &mut c.omega,
            };
            self.integ.correct(&mut st, &c.acc, &c.alpha, dt);
            let t_e = stamp();
            self.stats.steps += 1;
            self.stats.particle_steps += self.cols.len() as u64;
            self.clock.step += 1;
            self.observe(obs);
            t_e
        });
        let t_f = Instant::now();
        let ph = &mut self.phase;
        ph.total += (t_f - t_a).as_secs_f64();
        if let (Some(b), Some(c), Some(d), Some(e)) = (t_b, t_c, t_d, t_e) {
            for (k, (x, y)) in [(t_a, b), (b, c), (c, d), (d, e), (e, t_f)]
                .into_iter()
                .enumerate()
            {
                ph.sampled[k] += (y - x).as_secs_f64();
            }
        }
        ph.write(&mut self.stats);
        Ok(t_f)
    }

    /// Whether the stop rule is met now.
    pub fn stop_reason(&self) -> Option<StopReason> {
        if self.is_empty() {
            Some(StopReason::AllExited)
        } else if self.watch.all_at_rest {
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
        self.run_steps_with(max_steps, &mut ())
    }

    /// [`Self::run_steps`], reporting to `obs` as well; stops early with
    /// [`StopReason::ObserverDone`] once `obs.stop_requested()`.
    ///
    /// # Errors
    /// As [`Self::step_with`].
    pub fn run_steps_with<O: Observer + Send + ?Sized>(
        &mut self,
        max_steps: u64,
        obs: &mut O,
    ) -> Result<StopReason, SoftError> {
        match self.pool.take() {
            Some(pool) => {
                // The whole loop runs on the pool's threads: the sequential phases occupy one of
                // its workers instead of an extra thread that idle-spinning workers would
                // compete with for the cores (2 workers + 1 caller on 2 cores was slower than
                // 1 thread).
                self.in_pool = true;
                let r = pool.install(|| self.run_steps_here(max_steps, obs));
                self.in_pool = false;
                self.pool = Some(pool);
                r
            }
            None => self.run_steps_here(max_steps, obs),
        }
    }

    fn run_steps_here<O: Observer + Send + ?Sized>(
        &mut self,
        max_steps: u64,
        obs: &mut O,
    ) -> Result<StopReason, SoftError> {
        // An observer handed over now may be due already (at the start of a run).
        self.sample_due(obs);
        let mut t = Instant::now();
        for _ in 0..max_steps {
            if let Some(r) = self.stop_reason() {
                return Ok(r);
            }
            if obs.stop_requested() {
                return Ok(StopReason::ObserverDone);
            }
            t = self.step_from(obs, t)?;
        }
        Ok(self
            .stop_reason()
            .or(obs.stop_requested().then_some(StopReason::ObserverDone))
            .unwrap_or(StopReason::StepBudget))
    }

    /// Runs to the stop rule and returns the outcome: the particles at rest for `rest_time`
    /// are recorded as trapped (position and since when); the accounting is checked.
    ///
    /// # Errors
    /// As [`Self::step`]; [`SoftError::Core`] if the accounting fails (a bug).
    pub fn run(self) -> Result<SoftOutcome, SoftError> {
        self.run_with(&mut ())
    }

    /// [`Self::run`], reporting to `obs` as well (it also sees the trapped records at the end).
    ///
    /// # Errors
    /// As [`Self::run`].
    pub fn run_with<O: Observer + Send + ?Sized>(
        mut self,
        obs: &mut O,
    ) -> Result<SoftOutcome, SoftError> {
        let stop = self.run_steps_with(u64::MAX, obs)?;
        self.finish_with(stop, obs)
    }

    /// Ends a run: records the trapped particles and returns the outcome.
    ///
    /// # Errors
    /// [`SoftError::Core`] if the accounting fails.
    pub fn finish(self, stop: StopReason) -> Result<SoftOutcome, SoftError> {
        self.finish_with(stop, &mut ())
    }

    /// [`Self::finish`], reporting the trapped particles to `obs` as well.
    ///
    /// # Errors
    /// As [`Self::finish`].
    pub fn finish_with<O: Observer + ?Sized>(
        mut self,
        stop: StopReason,
        obs: &mut O,
    ) -> Result<SoftOutcome, SoftError> {
        let time = self.time();
        self.record_trapped(obs);
        let particles = self.snapshot();
        let present = self.len();
        let observations = self.watch.recorder.into_observations();
        let inside = present - observations.trapped.len();
        observations.check_accounting(inside)?;
        Ok(SoftOutcome {
            observations,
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
