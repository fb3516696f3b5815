//! The event-driven engine (thesis §3.4.3): particles fly on parabolas between events, carry
//! their own local times and are advanced only when an event involves them; a calendar holds
//! predicted particle–particle, particle–grain, plane, cell-crossing, exit and sampling events.
//!
//! This module holds the engine's state, its construction, the accessors and the event loop;
//! `record` what a run reports, `collide` how an event changes the particles, `schedule`
//! how the next events are predicted and which calendar entries are still valid.

use std::time::Instant;

use glam::DVec3;
use tamis_core::{
    Domain, ExitRecord, MaterialId, Observations, Observer, ObserverConfig, PassageRecord,
    Recorder, StopRule, System, TrappedRecord, View,
};

use tamis_broadphase::{BedIndex, DoubleLinkCells, Grid};

use crate::calendar::{Calendar, Event, EventKind};
use crate::config::EventConfig;
use crate::error::{EventError, check_range};
use crate::operator::Restitution;
use crate::predict::{fall_time, flight};

mod collide;
mod record;
mod schedule;

pub use record::{EventKindRecord, EventMix, EventOutcome, EventRecord, EventStop};

use schedule::valid_event;

/// Where a particle is in its life: flying, put to rest as an obstacle (the rest rule), or gone
/// through the exit floor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    Active,
    Resting,
    Exited,
}

/// The event-driven inelastic hard-sphere engine.
pub struct EventEngine {
    cfg: EventConfig,
    observe: ObserverConfig,
    stop: StopRule,
    domain: Domain,
    bed_pos: Vec<DVec3>,
    bed_r: Vec<f64>,
    bed_mat: Vec<MaterialId>,
    id: Vec<u32>,
    pos: Vec<DVec3>,
    vel: Vec<DVec3>,
    omega: Vec<DVec3>,
    radius: Vec<f64>,
    mass: Vec<f64>,
    mat: Vec<MaterialId>,
    t_local: Vec<f64>,
    counter: Vec<u32>,
    state: Vec<State>,
    t_last: Vec<f64>,
    low_count: Vec<u32>,
    low_since: Vec<f64>,
    passed: Vec<bool>,
    e_table: Vec<Restitution>,
    nmat: usize,
    grid: Grid,
    cells: DoubleLinkCells,
    bed_index: BedIndex,
    cal: Calendar,
    accel: DVec3,
    g: f64,
    now: f64,
    active: usize,
    /// The standard observer: every record goes to it and to the caller's observer.
    recorder: Recorder,
    /// Time of the pending sample event (∞: none); an earlier request supersedes it.
    sample_at: f64,
    /// Reused buffers of the sample views.
    view_buf: ViewBuf,
    events: u64,
    mix: EventMix,
    stall_mark: (u64, f64),
    /// Why the run ended; `None` while it goes on.
    ended: Option<EventStop>,
    wall: f64,
    compact_at: usize,
}

/// The columns of a [`View`], kept between samples to reuse their allocations.
#[derive(Debug, Default)]
struct ViewBuf {
    id: Vec<u32>,
    pos: Vec<DVec3>,
    vel: Vec<DVec3>,
    radius: Vec<f64>,
    resting: Vec<bool>,
}

impl std::fmt::Debug for EventEngine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EventEngine")
            .field("particles", &self.pos.len())
            .field("active", &self.active)
            .field("bed", &self.bed_pos.len())
            .field("time", &self.now)
            .field("events", &self.events)
            .field("mix", &self.mix)
            .field("calendar", &self.cal.len())
            .finish_non_exhaustive()
    }
}

impl EventEngine {
    /// Builds the engine and schedules the first events.
    ///
    /// # Errors
    /// [`EventError`] for an invalid system or stop rule, a configuration refused by
    /// [`EventConfig::validate`], restitution outside [0, 1] (e_t outside [−1, 1]), a domain
    /// that is not laterally periodic, a cell narrower than the largest particle, a particle
    /// outside the box, or an initial overlap beyond `config.overlap_tolerance`.
    pub fn new(
        system: System,
        config: EventConfig,
        observe: ObserverConfig,
        stop: StopRule,
    ) -> Result<Self, EventError> {
        system.validate()?;
        stop.validate()?;
        config.validate()?;
        validate_for(&config, &system, &observe)?;
        let nmat = system.materials.len();
        let mut e_table = Vec::with_capacity(nmat * nmat);
        for a in 0..nmat {
            for b in 0..nmat {
                let p = system.materials.pair(a as MaterialId, b as MaterialId);
                e_table.push(Restitution {
                    normal: p.restitution,
                    tangential: p.tangential_restitution,
                });
            }
        }
        let domain = system.domain;
        let parts = system.particles;
        let n = parts.len();
        let r_max = parts.max_radius();
        let cell_size = config.cell_size.unwrap_or_else(|| min_cell(r_max));
        let bed = system.bed;
        // Shared cell structures (tamis-broadphase): the grid, O(1) double-link moves and the
        // static per-cell bed lists (complete for mobiles up to r_max).
        let min = if n == 0 {
            domain.lengths().min_element() * 0.5
        } else {
            cell_size
        };
        let grid = Grid::new(&domain, min)?;
        let bed_index = BedIndex::on_grid(
            grid.clone(),
            &domain,
            &bed.pos,
            &bed.radius,
            r_max.max(f64::MIN_POSITIVE),
        )?;
        let cells = DoubleLinkCells::new(grid.clone());
        let omega = match (&parts.omega, config.rotation) {
            (Some(w), true) => w.clone(),
            _ => vec![DVec3::ZERO; n],
        };
        let t0 = system.time;
        let mut eng = Self {
            cfg: config,
            observe,
            stop,
            domain,
            bed_pos: bed.pos.iter().map(|p| domain.wrap(*p)).collect(),
            bed_r: bed.radius,
            bed_mat: bed.material,
            id: parts.id,
            pos: parts.pos,
            vel: parts.vel,
            omega,
            radius: parts.radius,
            mass: parts.mass,
            mat: parts.material,
            t_local: vec![t0; n],
            counter: vec![0; n],
            state: vec![State::Active; n],
            t_last: vec![f64::NEG_INFINITY; n],
            low_count: vec![0; n],
            low_since: vec![t0; n],
            passed: vec![false; n],
            e_table,
            nmat,
            grid,
            cells,
            bed_index,
            cal: Calendar::new(),
            accel: DVec3::new(0.0, 0.0, -config.gravity),
            g: config.gravity,
            now: t0,
            active: n,
            recorder: Recorder::new(n, t0, observe.sample_interval),
            sample_at: f64::INFINITY,
            view_buf: ViewBuf::default(),
            events: 0,
            mix: EventMix::default(),
            stall_mark: (0, t0),
            ended: (n == 0).then_some(EventStop::Settled),
            wall: 0.0,
            compact_at: 4 * n + 4096,
        };
        for i in 0..n {
            let c = eng.grid.cell_of(eng.pos[i]);
            eng.cells.push(c);
            if let Some(pz) = observe.passage_z {
                eng.passed[i] = eng.pos[i].z <= pz;
            }
        }
        eng.check_initial_overlaps()?;
        for i in 0..n {
            eng.schedule(i);
        }
        // The first sample (the recorder's at t0, or an observer's) is scheduled when a run
        // starts: only then is the caller's observer known.
        Ok(eng)
    }

    fn check_initial_overlaps(&self) -> Result<(), EventError> {
        let tol = self.cfg.overlap_tolerance;
        let n = self.pos.len();
        for i in 0..n {
            let p = self.pos[i];
            let lo = self.domain.lo();
            let hi = self.domain.hi();
            if !(p.z >= lo.z && p.z < hi.z) {
                return Err(tamis_core::CoreError::OutsideDomain {
                    what: "particle",
                    index: i,
                    position: p.to_array(),
                    axis: 2,
                }
                .into());
            }
            let mut err = None;
            self.for_neighbours(i, None, |j| {
                if j > i && err.is_none() {
                    let d = self.pair_delta(p, self.pos[j]).length();
                    let sigma = self.radius[i] + self.radius[j];
                    if sigma - d > tol * sigma {
                        err = Some((format!("particles {i} and {j}"), sigma - d, sigma));
                    }
                }
            });
            // Brute force over the bed: the cell lists leave out cells buried inside grains.
            for k in 0..self.bed_pos.len() {
                let d = self.domain.min_image(p - self.bed_pos[k]).length();
                let sigma = self.radius[i] + self.bed_r[k];
                if sigma - d > tol * sigma && err.is_none() {
                    err = Some((format!("particle {i} and bed sphere {k}"), sigma - d, sigma));
                }
            }
            if let Some(pl) = self.cfg.plane {
                let ov = pl.z - (p.z - self.radius[i]);
                if ov > tol * self.radius[i] && err.is_none() {
                    err = Some((format!("particle {i} and the plane"), ov, self.radius[i]));
                }
            }
            if let Some((what, overlap, sigma)) = err {
                return Err(EventError::InitialOverlap {
                    what,
                    overlap,
                    relative: overlap / sigma,
                    tolerance: tol,
                });
            }
        }
        Ok(())
    }

    /// Particle id (from the system) of engine index `i`.
    pub fn particle_id(&self, i: usize) -> u32 {
        self.id[i]
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Current clock, s.
    pub fn time(&self) -> f64 {
        self.now
    }

    /// Observations so far (the engine's [`Recorder`]).
    pub fn observations(&self) -> &Observations {
        self.recorder.observations()
    }

    /// Why the run ended, or `None` while it goes on (see [`EventStop`]).
    pub fn stop_reason(&self) -> Option<EventStop> {
        self.ended
    }

    /// Events by kind so far.
    pub fn event_mix(&self) -> EventMix {
        self.mix
    }

    /// Particles still moving.
    pub fn active(&self) -> usize {
        self.active
    }

    /// Whether particle `i` has been put to rest.
    pub fn is_resting(&self, i: usize) -> bool {
        self.state[i] == State::Resting
    }

    /// Whether particle `i` has exited.
    pub fn has_exited(&self, i: usize) -> bool {
        self.state[i] == State::Exited
    }

    /// Position and velocity of particle `i` at time `t` ≥ its local time (free flight).
    pub fn state_at(&self, i: usize, t: f64) -> (DVec3, DVec3) {
        if self.state[i] != State::Active {
            return (self.pos[i], DVec3::ZERO);
        }
        flight(self.pos[i], self.vel[i], self.accel, t - self.t_local[i])
    }

    /// Angular velocity of particle `i` (zero without rotation).
    pub fn omega(&self, i: usize) -> DVec3 {
        self.omega[i]
    }

    /// Radius and mass of particle `i`.
    pub fn radius_mass(&self, i: usize) -> (f64, f64) {
        (self.radius[i], self.mass[i])
    }

    /// Mechanical energy of the particles at the current time, J: ½ m v² + m g z, plus the
    /// rotational ½ I ω² = (1/5) m r² ω² (zero without rotation), with z measured from the
    /// domain's floor z = 0. Conserved to rounding by elastic smooth collisions without TC
    /// (checked per event by the property tests and over 1e6 events by `energy_drift`).
    pub fn mechanical_energy(&self) -> f64 {
        let t = self.now;
        (0..self.len())
            .map(|i| {
                let (p, v) = self.state_at(i, t);
                let (r, m) = self.radius_mass(i);
                m * (0.5 * v.length_squared() + self.g * p.z)
                    + 0.2 * m * r * r * self.omega[i].length_squared()
            })
            .sum()
    }

    /// Separation vector between particles used by the pair rule (unwrapped, or minimum image
    /// with `periodic_pairs`).
    #[inline]
    pub fn pair_delta(&self, a: DVec3, b: DVec3) -> DVec3 {
        if self.cfg.periodic_pairs {
            self.domain.min_image(a - b)
        } else {
            a - b
        }
    }

    /// The bed spheres' (wrapped) centres and radii.
    pub fn bed(&self) -> (&[DVec3], &[f64]) {
        (&self.bed_pos, &self.bed_r)
    }

    /// Runs until every particle has exited or rested, or the time cap.
    ///
    /// # Errors
    /// [`EventError::Stall`] on inelastic collapse, or an accounting failure. A spent event
    /// budget is not an error: the run ends with [`EventStop::EventBudget`].
    pub fn run(&mut self) -> Result<EventOutcome, EventError> {
        self.run_with(&mut ())
    }

    /// As [`run`](Self::run), reporting to `obs` as well as to the engine's recorder: every
    /// exit, first passage and trapped particle as it is found, a [`View`] at each time `obs`
    /// asks for ([`Observer::next_sample`]), and an [`EventNote`](tamis_core::EventNote) per
    /// processed event. The run also ends, with [`EventStop::Observer`], after the event at
    /// which [`Observer::stop_requested`] turns true.
    ///
    /// First passages are reported when a particle is advanced past the plane, which with
    /// local clocks is not in time order; the recorder sorts its records at the end.
    ///
    /// # Errors
    /// As [`run`](Self::run).
    pub fn run_with<O: Observer + ?Sized>(
        &mut self,
        obs: &mut O,
    ) -> Result<EventOutcome, EventError> {
        let start = Instant::now();
        self.request_sample(obs);
        let res = loop {
            match self.step_inner(obs) {
                Ok(Some(_)) => {}
                Ok(None) => break Ok(()),
                Err(e) => break Err(e),
            }
        };
        self.wall += start.elapsed().as_secs_f64();
        res?;
        let observations = self.recorder.observations();
        observations.check_accounting(self.active)?;
        Ok(EventOutcome {
            observations: observations.clone(),
            events: self.events,
            event_mix: self.mix,
            wall_s: self.wall,
            sim_time: self.now,
            still_inside: self.active,
            stop: self.ended.unwrap_or(EventStop::Settled),
        })
    }

    /// Processes the next valid event; `None` once the run is over.
    ///
    /// # Errors
    /// As [`run`](Self::run).
    pub fn step(&mut self) -> Result<Option<EventRecord>, EventError> {
        self.step_with(&mut ())
    }

    /// As [`step`](Self::step), reporting to `obs` as [`run_with`](Self::run_with) does; the
    /// records an event produces come before its [`EventNote`](tamis_core::EventNote). `obs`
    /// may differ from call to call: each call first schedules a sample at the earliest time
    /// the recorder or `obs` wants one, if that is before the pending sample.
    ///
    /// # Errors
    /// As [`run`](Self::run).
    pub fn step_with<O: Observer + ?Sized>(
        &mut self,
        obs: &mut O,
    ) -> Result<Option<EventRecord>, EventError> {
        let start = Instant::now();
        self.request_sample(obs);
        let r = self.step_inner(obs);
        self.wall += start.elapsed().as_secs_f64();
        r
    }

    /// Schedules a sample event at the earliest time the recorder or `obs` wants one, unless
    /// one is pending already by then (the later one then goes stale). A time already past is
    /// sampled now.
    fn request_sample<O: Observer + ?Sized>(&mut self, obs: &O) {
        if self.ended.is_some() {
            return;
        }
        let want = self.recorder.next_sample().min(obs.next_sample());
        if want < self.sample_at && want <= self.stop.time_cap {
            self.push_sample(want.max(self.now));
        }
    }

    /// Puts the sample event at `t` on the calendar; it is the only valid one.
    fn push_sample(&mut self, t: f64) {
        self.sample_at = t;
        self.cal.push(Event {
            time: t,
            i: 0,
            ci: 0,
            kind: EventKind::Sample,
        });
    }

    /// The sample event at `t`: a [`View`] of every particle still in the box, advanced to
    /// `t` without moving the engine's state, to whichever of the recorder and `obs` is due;
    /// then the next sample event at the earliest time either wants.
    fn take_sample<O: Observer + ?Sized>(&mut self, t: f64, obs: &mut O) {
        let mut b = std::mem::take(&mut self.view_buf);
        b.id.clear();
        b.pos.clear();
        b.vel.clear();
        b.radius.clear();
        b.resting.clear();
        for k in (0..self.pos.len()).filter(|&k| self.state[k] != State::Exited) {
            let (p, v) = self.state_at(k, t);
            b.id.push(self.id[k]);
            b.pos.push(p);
            b.vel.push(v);
            b.radius.push(self.radius[k]);
            b.resting.push(self.state[k] == State::Resting);
        }
        let any_resting = b.resting.contains(&true);
        let view = View {
            time: t,
            id: &b.id,
            pos: &b.pos,
            vel: &b.vel,
            radius: &b.radius,
            resting: if any_resting { &b.resting } else { &[] },
        };
        if t >= self.recorder.next_sample() {
            self.recorder.sample(&view);
        }
        if t >= obs.next_sample() {
            obs.sample(&view);
        }
        self.view_buf = b;
        self.sample_at = f64::INFINITY;
        let next = self.recorder.next_sample().min(obs.next_sample());
        // An observer that does not move its schedule past `t` is not sampled again.
        if next > t && next <= self.stop.time_cap {
            self.push_sample(next);
        }
    }

    fn step_inner<O: Observer + ?Sized>(
        &mut self,
        obs: &mut O,
    ) -> Result<Option<EventRecord>, EventError> {
        if self.ended.is_some() {
            return Ok(None);
        }
        loop {
            let Some(ev) = self.cal.pop() else {
                // Every flying particle has an exit event, so an empty calendar means none is.
                self.finish(self.now, EventStop::Settled, obs);
                return Ok(None);
            };
            if ev.time > self.stop.time_cap {
                self.finish(self.stop.time_cap.max(self.now), EventStop::TimeCap, obs);
                return Ok(None);
            }
            if !self.valid(&ev) {
                continue;
            }
            self.now = self.now.max(ev.time);
            let rec = self.process(ev, obs);
            self.events += 1;
            let note = rec.note(&self.id);
            self.recorder.event(&note);
            obs.event(&note);
            self.check_stall()?;
            let budget_spent = self.cfg.max_events.is_some_and(|max| self.events >= max);
            // Stale entries make every pop dearer: compact when they dominate (amortised O(1)).
            if self.cal.len() > self.compact_at {
                self.compact();
                // Valid events can outnumber the base threshold (many pair predictions in a
                // dense blob): never compact again before the heap has doubled.
                self.compact_at = (4 * self.pos.len() + 4096).max(2 * self.cal.len());
            }
            if self.active == 0 {
                self.finish(self.now, EventStop::Settled, obs);
            } else if budget_spent {
                self.finish(self.now, EventStop::EventBudget, obs);
            } else if obs.stop_requested() || self.recorder.stop_requested() {
                self.finish(self.now, EventStop::Observer, obs);
            }
            return Ok(Some(rec));
        }
    }

    fn check_stall(&mut self) -> Result<(), EventError> {
        let w = self.cfg.stall.window;
        if w == 0 || self.events - self.stall_mark.0 < w {
            return Ok(());
        }
        let span = self.now - self.stall_mark.1;
        let events = self.events - self.stall_mark.0;
        let min_interval = self.cfg.stall.min_mean_interval;
        self.stall_mark = (self.events, self.now);
        if span < events as f64 * min_interval {
            return Err(EventError::Stall {
                time: self.now,
                events,
                span,
                mean: span / events as f64,
                min_interval,
            });
        }
        Ok(())
    }

    fn compact(&mut self) {
        let counter = &self.counter;
        let state = &self.state;
        let sample_at = self.sample_at;
        self.cal
            .retain(|e| valid_event(e, counter, state, sample_at));
    }

    fn valid(&self, e: &Event) -> bool {
        valid_event(e, &self.counter, &self.state, self.sample_at)
    }

    /// Ends the run at `t_end` for reason `why`: the flying particles are advanced to it (their
    /// first passages on the way reported), the recorder's records sorted by time.
    fn finish<O: Observer + ?Sized>(&mut self, t_end: f64, why: EventStop, obs: &mut O) {
        self.now = self.now.max(t_end);
        for i in 0..self.pos.len() {
            if self.state[i] == State::Active {
                self.advance(i, self.now, obs);
            }
        }
        self.recorder.sort_by_time();
        self.ended = Some(why);
    }

    /// Reports an exit to the recorder and to `obs`.
    fn report_exit<O: Observer + ?Sized>(&mut self, obs: &mut O, r: ExitRecord) {
        self.recorder.exit(&r);
        obs.exit(&r);
    }

    /// Reports a trapped particle to the recorder and to `obs`.
    fn report_trapped<O: Observer + ?Sized>(&mut self, obs: &mut O, r: TrappedRecord) {
        self.recorder.trapped(&r);
        obs.trapped(&r);
    }

    /// Free flight of particle `i` to time `t`, reporting a first passage crossed on the way.
    #[inline]
    fn advance<O: Observer + ?Sized>(&mut self, i: usize, t: f64, obs: &mut O) {
        let dt = t - self.t_local[i];
        if dt <= 0.0 {
            return;
        }
        if let Some(pz) = self.observe.passage_z
            && !self.passed[i]
        {
            let z0 = self.pos[i].z;
            if z0 > pz {
                let tau = fall_time(z0 - pz, self.vel[i].z, self.g);
                if tau <= dt {
                    self.passed[i] = true;
                    let r = PassageRecord {
                        id: self.id[i],
                        time: self.t_local[i] + tau,
                    };
                    self.recorder.passage(&r);
                    obs.passage(&r);
                }
            }
        }
        let (p, v) = flight(self.pos[i], self.vel[i], self.accel, dt);
        self.pos[i] = p;
        self.vel[i] = v;
        self.t_local[i] = t;
    }
}

/// Smallest cell width for particles up to radius `r_max`: one diameter, so that contacts are
/// found in the 27 neighbouring cells.
fn min_cell(r_max: f64) -> f64 {
    2.0 * r_max * (1.0 + 1e-12)
}

/// The checks of [`EventEngine::new`] that need the system and observers besides
/// [`EventConfig::validate`]: a finite exit floor, a positive sample interval, a domain periodic in x and y only, every
/// restitution of the material table in range, the plane's material, and a cell at least one
/// particle diameter wide.
fn validate_for(
    config: &EventConfig,
    system: &System,
    observe: &ObserverConfig,
) -> Result<(), EventError> {
    check_range("exit floor z (m)", observe.exit_floor_z, f64::MIN, f64::MAX)?;
    // Infinity means "no samples"; NaN or a non-positive interval is a mistake, not a request
    // to sample nothing (the soft engine refuses it too).
    let iv = observe.sample_interval;
    if iv.is_nan() || iv <= 0.0 {
        return Err(EventError::OutOfRange {
            what: "observers sample_interval (s; infinity: no samples)".into(),
            value: iv,
            min: f64::MIN_POSITIVE,
            max: f64::INFINITY,
        });
    }
    let per = system.domain.periodic();
    if !(per[0] && per[1] && !per[2]) {
        return Err(EventError::Domain(per));
    }
    let nmat = system.materials.len();
    for a in 0..nmat {
        for b in 0..nmat {
            let p = system.materials.pair(a as MaterialId, b as MaterialId);
            check_range(
                &format!("normal restitution e_n of materials ({a}, {b})"),
                p.restitution,
                0.0,
                1.0,
            )?;
            check_range(
                &format!("tangential restitution e_t of materials ({a}, {b})"),
                p.tangential_restitution,
                -1.0,
                1.0,
            )?;
        }
    }
    if let Some(pl) = config.plane {
        system.materials.check_id(pl.material)?;
    }
    if let Some(s) = config.cell_size {
        let min = min_cell(system.particles.max_radius());
        check_range("cell size (m)", s, min, f64::MAX)?;
    }
    Ok(())
}
