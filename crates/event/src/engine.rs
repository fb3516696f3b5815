//! The event-driven engine (thesis §3.4.3): particles fly on parabolas between events, carry
//! their own local times and are advanced only when an event involves them; a calendar holds
//! predicted particle–particle, particle–grain, plane, cell-crossing, exit and sampling events.

use std::time::Instant;

use glam::DVec3;
use serde::{Deserialize, Serialize};
use tamis_core::{
    Domain, ExitRecord, MaterialId, MomentSample, Observations, ObserverConfig, PassageRecord,
    StopRule, System, TrappedRecord,
};

use tamis_broadphase::{BedIndex, DoubleLinkCells, Grid};

use crate::calendar::{Calendar, Event, EventKind};
use crate::config::{EventConfig, TcPairRule};
use crate::error::EventError;
use crate::operator::{Restitution, Side, collide_fixed, collide_pair};
use crate::predict::{
    fall_time, fixed_contact, flight, pair_contact, plane_contact, quartic_coefficients,
};

/// Counts of processed events by kind.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct EventMix {
    /// Particle–grain (bed) collisions.
    pub particle_grain: u64,
    /// Particle–particle collisions (including with resting particles).
    pub particle_particle: u64,
    /// Collisions with the plane.
    pub plane: u64,
    /// Cell crossings.
    pub cell_crossings: u64,
    /// Exits through the floor.
    pub exits: u64,
    /// Everything else (moment samples).
    pub other: u64,
}

impl EventMix {
    /// Total.
    pub fn total(&self) -> u64 {
        self.particle_grain
            + self.particle_particle
            + self.plane
            + self.cell_crossings
            + self.exits
            + self.other
    }

    /// Collisions of any kind.
    pub fn collisions(&self) -> u64 {
        self.particle_grain + self.particle_particle + self.plane
    }
}

/// The result of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EventOutcome {
    /// Exits, first passages, trapped particles, moments.
    pub observations: Observations,
    /// Processed events (stale calendar entries excluded).
    pub events: u64,
    /// Events by kind.
    pub event_mix: EventMix,
    /// Wall-clock time of the run, s.
    pub wall_s: f64,
    /// Simulated time at the end, s.
    pub sim_time: f64,
    /// Particles still moving in the box at the end.
    pub still_inside: usize,
}

impl EventOutcome {
    /// Events per wall-clock second.
    pub fn events_per_s(&self) -> f64 {
        self.events as f64 / self.wall_s.max(1e-12)
    }
}

/// What one processed event was (particle indices are engine-internal; see
/// [`EventEngine::particle_id`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EventKindRecord {
    /// Collision of particles `i` and `j`.
    ParticleParticle {
        /// First particle.
        i: usize,
        /// Second particle.
        j: usize,
    },
    /// Collision of particle `i` with bed sphere `k`.
    ParticleGrain {
        /// Particle.
        i: usize,
        /// Bed sphere.
        k: usize,
    },
    /// Collision of particle `i` with the plane.
    Plane {
        /// Particle.
        i: usize,
    },
    /// Particle `i` crossed a cell face.
    CellCrossing {
        /// Particle.
        i: usize,
    },
    /// Particle `i` exited.
    Exit {
        /// Particle.
        i: usize,
    },
    /// A moment sample was taken.
    Sample,
}

/// One processed event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventRecord {
    /// Time, s.
    pub time: f64,
    /// What happened.
    pub kind: EventKindRecord,
    /// For collisions: normal approach speed before the impulse (≥ 0), m/s; else 0.
    pub approach_speed: f64,
    /// For collisions: the normal restitution actually applied (1 under the TC model).
    pub restitution: f64,
    /// Whether a particle was put to rest by this event.
    pub rested: bool,
}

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
    obs: Observations,
    events: u64,
    mix: EventMix,
    stall_mark: (u64, f64),
    finished: bool,
    wall: f64,
    compact_at: usize,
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
    /// [`EventError`] for an invalid system, restitution outside [0, 1] (e_t outside [−1, 1]),
    /// t_c < 0, non-positive gravity, a domain that is not laterally periodic, a particle
    /// outside the box, or an initial overlap beyond `config.overlap_tolerance`.
    pub fn new(
        system: System,
        config: EventConfig,
        observe: ObserverConfig,
        stop: StopRule,
    ) -> Result<Self, EventError> {
        system.validate()?;
        stop.validate()?;
        let range = |what: &str, value: f64, min: f64, max: f64| -> Result<(), EventError> {
            if value.is_finite() && value >= min && value <= max {
                Ok(())
            } else {
                Err(EventError::OutOfRange {
                    what: what.to_string(),
                    value,
                    min,
                    max,
                })
            }
        };
        range("TC duration t_c (s)", config.t_c, 0.0, f64::MAX)?;
        range(
            "gravity (m/s^2)",
            config.gravity,
            f64::MIN_POSITIVE,
            f64::MAX,
        )?;
        range("overlap tolerance", config.overlap_tolerance, 0.0, 1.0)?;
        range(
            "stall min_mean_interval (s)",
            config.stall.min_mean_interval,
            0.0,
            f64::MAX,
        )?;
        if !observe.exit_floor_z.is_finite() {
            return Err(EventError::OutOfRange {
                what: "exit floor z (m)".into(),
                value: observe.exit_floor_z,
                min: f64::MIN,
                max: f64::MAX,
            });
        }
        let per = system.domain.periodic();
        if !(per[0] && per[1] && !per[2]) {
            return Err(EventError::Domain(per));
        }
        let nmat = system.materials.len();
        let mut e_table = Vec::with_capacity(nmat * nmat);
        for a in 0..nmat {
            for b in 0..nmat {
                let p = system.materials.pair(a as MaterialId, b as MaterialId);
                range(
                    &format!("normal restitution e_n of materials ({a}, {b})"),
                    p.restitution,
                    0.0,
                    1.0,
                )?;
                range(
                    &format!("tangential restitution e_t of materials ({a}, {b})"),
                    p.tangential_restitution,
                    -1.0,
                    1.0,
                )?;
                e_table.push(Restitution {
                    normal: p.restitution,
                    tangential: p.tangential_restitution,
                });
            }
        }
        if let Some(pl) = config.plane {
            system.materials.check_id(pl.material)?;
            range("plane z (m)", pl.z, f64::MIN, f64::MAX)?;
        }
        let domain = system.domain;
        let parts = system.particles;
        let n = parts.len();
        let r_max = parts.max_radius();
        let min_cell = 2.0 * r_max * (1.0 + 1e-12);
        let cell_size = match config.cell_size {
            Some(s) => {
                range("cell size (m)", s, min_cell, f64::MAX)?;
                s
            }
            None => min_cell,
        };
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
            obs: Observations::new(n),
            events: 0,
            mix: EventMix::default(),
            stall_mark: (0, t0),
            finished: false,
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
        if observe.sample_interval.is_finite() && observe.sample_interval > 0.0 {
            eng.cal.push(Event {
                time: t0,
                i: 0,
                ci: 0,
                kind: EventKind::Sample,
            });
        }
        if n == 0 {
            eng.finished = true;
        }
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

    /// Observations so far.
    pub fn observations(&self) -> &Observations {
        &self.obs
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
    /// [`EventError::Stall`] on inelastic collapse, [`EventError::EventBudget`], or an
    /// accounting failure.
    pub fn run(&mut self) -> Result<EventOutcome, EventError> {
        let start = Instant::now();
        let res = (|| {
            while self.step_inner()?.is_some() {}
            Ok::<(), EventError>(())
        })();
        self.wall += start.elapsed().as_secs_f64();
        res?;
        self.obs.check_accounting(self.active)?;
        Ok(EventOutcome {
            observations: self.obs.clone(),
            events: self.events,
            event_mix: self.mix,
            wall_s: self.wall,
            sim_time: self.now,
            still_inside: self.active,
        })
    }

    /// Processes the next valid event; `None` once the run is over.
    ///
    /// # Errors
    /// As [`run`](Self::run).
    pub fn step(&mut self) -> Result<Option<EventRecord>, EventError> {
        let start = Instant::now();
        let r = self.step_inner();
        self.wall += start.elapsed().as_secs_f64();
        r
    }

    fn step_inner(&mut self) -> Result<Option<EventRecord>, EventError> {
        if self.finished {
            return Ok(None);
        }
        loop {
            let Some(ev) = self.cal.pop() else {
                self.finish(self.now);
                return Ok(None);
            };
            if ev.time > self.stop.time_cap {
                self.finish(self.stop.time_cap.max(self.now));
                return Ok(None);
            }
            if !self.valid(&ev) {
                continue;
            }
            self.now = self.now.max(ev.time);
            let rec = self.process(ev);
            self.events += 1;
            self.check_stall()?;
            if let Some(max) = self.cfg.max_events
                && self.events >= max
            {
                return Err(EventError::EventBudget(self.events));
            }
            // Stale entries make every pop dearer: compact when they dominate (amortised O(1)).
            if self.cal.len() > self.compact_at {
                self.compact();
                // Valid events can outnumber the base threshold (many pair predictions in a
                // dense blob): never compact again before the heap has doubled.
                self.compact_at = (4 * self.pos.len() + 4096).max(2 * self.cal.len());
            }
            if self.active == 0 {
                self.finish(self.now);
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
        self.cal.retain(|e| valid_event(e, counter, state));
    }

    fn valid(&self, e: &Event) -> bool {
        valid_event(e, &self.counter, &self.state)
    }

    fn finish(&mut self, t_end: f64) {
        self.now = self.now.max(t_end);
        for i in 0..self.pos.len() {
            if self.state[i] == State::Active {
                self.advance(i, self.now);
            }
        }
        self.obs
            .first_passage
            .sort_by(|a, b| a.time.total_cmp(&b.time));
        self.obs.exits.sort_by(|a, b| a.time.total_cmp(&b.time));
        self.finished = true;
    }

    /// Free flight of particle `i` to time `t`, recording a first passage crossed on the way.
    #[inline]
    fn advance(&mut self, i: usize, t: f64) {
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
                    self.obs.first_passage.push(PassageRecord {
                        id: self.id[i],
                        time: self.t_local[i] + tau,
                    });
                }
            }
        }
        let (p, v) = flight(self.pos[i], self.vel[i], self.accel, dt);
        self.pos[i] = p;
        self.vel[i] = v;
        self.t_local[i] = t;
    }

    fn restitution(&self, a: MaterialId, b: MaterialId) -> Restitution {
        self.e_table[a as usize * self.nmat + b as usize]
    }

    fn tc_elastic(&self, i: usize) -> bool {
        self.cfg.t_c > 0.0 && self.now - self.t_last[i] < self.cfg.t_c
    }

    fn process(&mut self, ev: Event) -> EventRecord {
        let t = ev.time;
        let i = ev.i as usize;
        let mut rec = EventRecord {
            time: t,
            kind: EventKindRecord::Sample,
            approach_speed: 0.0,
            restitution: 0.0,
            rested: false,
        };
        match ev.kind {
            EventKind::Sample => {
                self.mix.other += 1;
                let pos: Vec<DVec3> = (0..self.pos.len())
                    .filter(|&k| self.state[k] == State::Active)
                    .map(|k| self.state_at(k, t).0)
                    .collect();
                if let Some(s) = MomentSample::from_positions(t, pos) {
                    self.obs.samples.push(s);
                }
                let next = t + self.observe.sample_interval;
                if next <= self.stop.time_cap && next > t {
                    self.cal.push(Event {
                        time: next,
                        i: 0,
                        ci: 0,
                        kind: EventKind::Sample,
                    });
                }
            }
            EventKind::Exit => {
                self.mix.exits += 1;
                self.advance(i, t);
                self.obs.exits.push(ExitRecord {
                    id: self.id[i],
                    time: t,
                    x: self.pos[i].x,
                    y: self.pos[i].y,
                });
                // Exited particles stay filed in their (bottom-layer) cell and are skipped by
                // state: the double-link lists only remove by swap, which would renumber.
                self.state[i] = State::Exited;
                self.counter[i] = self.counter[i].wrapping_add(1);
                self.active -= 1;
                rec.kind = EventKindRecord::Exit { i };
            }
            EventKind::Cell { axis, dir } => {
                self.mix.cell_crossings += 1;
                self.advance(i, t);
                let c = self.grid.unindex(self.cells.cell_of_sphere(i as u32));
                if let Some(next) = self.grid.across(c, axis as usize, dir > 0) {
                    self.cells.move_to(i as u32, self.grid.index(next));
                }
                // The trajectory is unchanged, so every event already predicted for i stays
                // valid: only the newly adjacent layer, the new bed list and the next face.
                self.push_pairs(i, Some((axis as usize, dir > 0)));
                let horizon = self.push_cell(i);
                self.push_grain(i, horizon);
                rec.kind = EventKindRecord::CellCrossing { i };
            }
            EventKind::Plane => {
                self.mix.plane += 1;
                self.advance(i, t);
                let pl = self.cfg.plane.expect("plane events need a plane");
                let mut e = self.restitution(self.mat[i], pl.material);
                if self.tc_elastic(i) {
                    e = Restitution {
                        normal: 1.0,
                        tangential: -1.0,
                    };
                }
                rec.approach_speed = (-self.vel[i].z).max(0.0);
                rec.restitution = e.normal;
                self.hit_fixed(i, DVec3::Z, e);
                rec.rested = self.after_collision(i);
                rec.kind = EventKindRecord::Plane { i };
            }
            EventKind::Grain { k } => {
                self.mix.particle_grain += 1;
                self.advance(i, t);
                let k = k as usize;
                // At contact |r| = R + r < L/2 (checked by the bed index), so the minimum image
                // is the grain the prediction used.
                let n = unit(self.domain.min_image(self.pos[i] - self.bed_pos[k]));
                let mut e = self.restitution(self.mat[i], self.bed_mat[k]);
                if self.tc_elastic(i) {
                    e = Restitution {
                        normal: 1.0,
                        tangential: -1.0,
                    };
                }
                rec.approach_speed = (-self.vel[i].dot(n)).max(0.0);
                rec.restitution = e.normal;
                self.hit_fixed(i, n, e);
                rec.rested = self.after_collision(i);
                rec.kind = EventKindRecord::ParticleGrain { i, k };
            }
            EventKind::Pair { j, .. } => {
                self.mix.particle_particle += 1;
                let j = j as usize;
                self.advance(i, t);
                let mut e = self.restitution(self.mat[i], self.mat[j]);
                let resting = self.state[j] == State::Resting;
                let elastic = if resting {
                    self.tc_elastic(i)
                } else {
                    self.advance(j, t);
                    match self.cfg.tc_pair_rule {
                        TcPairRule::Either => self.tc_elastic(i) || self.tc_elastic(j),
                        TcPairRule::Both => self.tc_elastic(i) && self.tc_elastic(j),
                    }
                };
                if elastic {
                    e = Restitution {
                        normal: 1.0,
                        tangential: -1.0,
                    };
                }
                let n = unit(self.pair_delta(self.pos[i], self.pos[j]));
                rec.approach_speed = (-(self.vel[i] - self.vel[j]).dot(n)).max(0.0);
                rec.restitution = e.normal;
                if resting {
                    self.hit_fixed(i, n, e);
                    rec.rested = self.after_collision(i);
                } else {
                    let si = self.side(i);
                    let sj = self.side(j);
                    let (a, b) = if self.cfg.rotation {
                        collide_pair::<true>(n, si, sj, e)
                    } else {
                        collide_pair::<false>(n, si, sj, e)
                    };
                    self.vel[i] = a.vel;
                    self.omega[i] = a.omega;
                    self.vel[j] = b.vel;
                    self.omega[j] = b.omega;
                    let ri = self.after_collision(i);
                    let rj = self.after_collision(j);
                    rec.rested = ri || rj;
                }
                rec.kind = EventKindRecord::ParticleParticle { i, j };
            }
        }
        rec
    }

    fn side(&self, i: usize) -> Side {
        Side {
            vel: self.vel[i],
            omega: self.omega[i],
            mass: self.mass[i],
            radius: self.radius[i],
        }
    }

    fn hit_fixed(&mut self, i: usize, n: DVec3, e: Restitution) {
        let s = self.side(i);
        let a = if self.cfg.rotation {
            collide_fixed::<true>(n, s, e)
        } else {
            collide_fixed::<false>(n, s, e)
        };
        self.vel[i] = a.vel;
        self.omega[i] = a.omega;
        // A particle sliding over a fixed sphere (or plane) with gravity pressing it on leaves
        // each (elastic, under TC) bounce with a vanishing normal speed, and the next contact is
        // predicted at the same instant: an endless zero-time loop. With TC on, guarantee a flight
        // of at least t_c before it can touch again: outward normal speed >= g_n t_c / 2. This is
        // an explicit, bounded energy source of at most m (g t_c)^2 / 8 per contact, documented in
        // `EventConfig::t_c`; with TC off the stall detector reports the collapse instead.
        if self.cfg.t_c > 0.0 {
            let g_n = self.g * n.z;
            if g_n > 0.0 {
                let v_min = 0.5 * g_n * self.cfg.t_c;
                let v_n = self.vel[i].dot(n);
                if v_n < v_min {
                    self.vel[i] += (v_min - v_n) * n;
                }
            }
        }
    }

    /// TC clock, rest rule, then re-prediction. Returns whether the particle was put to rest.
    fn after_collision(&mut self, i: usize) -> bool {
        self.t_last[i] = self.now;
        if let Some(rest) = self.cfg.rest {
            if self.vel[i].length() < self.stop.rest_speed {
                if self.low_count[i] == 0 {
                    self.low_since[i] = self.now;
                }
                self.low_count[i] += 1;
                if self.low_count[i] >= rest.collisions {
                    self.make_rest(i);
                    return true;
                }
            } else {
                self.low_count[i] = 0;
            }
        }
        self.schedule(i);
        false
    }

    fn make_rest(&mut self, i: usize) {
        self.vel[i] = DVec3::ZERO;
        self.omega[i] = DVec3::ZERO;
        self.state[i] = State::Resting;
        self.counter[i] = self.counter[i].wrapping_add(1);
        self.active -= 1;
        self.obs.trapped.push(TrappedRecord {
            id: self.id[i],
            position: self.pos[i],
            since: self.low_since[i],
        });
        // Neighbours predicted against a moving i; re-predict them against the obstacle.
        let mut nb = Vec::new();
        self.for_neighbours(i, None, |j| nb.push(j));
        for j in nb {
            if j != i
                && self.state[j] == State::Active
                && let Some(tau) = self.predict_pair(j, i)
            {
                let kind = EventKind::Pair {
                    j: i as u32,
                    cj: self.counter[i],
                };
                self.push_event(j, tau, kind);
            }
        }
    }

    /// Full re-prediction of particle `i` (its trajectory changed): bump its counter so every
    /// older event of `i` goes stale, then predict everything anew.
    fn schedule(&mut self, i: usize) {
        self.counter[i] = self.counter[i].wrapping_add(1);
        self.push_pairs(i, None);
        let horizon = self.push_cell(i);
        self.push_grain(i, horizon);
        let h = self.pos[i].z - self.radius[i] - self.observe.exit_floor_z;
        let tau = fall_time(h, self.vel[i].z, self.g);
        self.push_event(i, tau, EventKind::Exit);
        if let Some(pl) = self.cfg.plane {
            let h = self.pos[i].z - self.radius[i] - pl.z;
            let tau = plane_contact(h, self.vel[i].z, self.g);
            self.push_event(i, tau, EventKind::Plane);
        }
    }

    /// Earliest contact of active particle `i` (at the current time) with particle `j`.
    #[inline]
    fn predict_pair(&self, i: usize, j: usize) -> Option<f64> {
        let sigma = self.radius[i] + self.radius[j];
        if self.state[j] == State::Resting {
            let r = self.pair_delta(self.pos[i], self.pos[j]);
            return fixed_contact(r, self.vel[i], self.accel, sigma, self.cfg.root_method);
        }
        let (pj, vj) = flight(
            self.pos[j],
            self.vel[j],
            self.accel,
            self.now - self.t_local[j],
        );
        let r = self.pair_delta(self.pos[i], pj);
        pair_contact(r, self.vel[i] - vj, sigma)
    }

    /// Calls `f` for every particle filed in the 27 cells around particle `i`'s cell, or with
    /// `layer = Some((axis, positive))` only in the 3 × 3 layer beyond the face just crossed
    /// (the cells that were not neighbours before the crossing).
    fn for_neighbours(&self, i: usize, layer: Option<(usize, bool)>, mut f: impl FnMut(usize)) {
        let c = self.grid.unindex(self.cells.cell_of_sphere(i as u32));
        match layer {
            None => self.grid.for_each_neighbour(c, 1, |cell| {
                self.cells.for_each_in(cell, |j| f(j as usize));
            }),
            Some((axis, positive)) => {
                let Some(beyond) = self.grid.across(c, axis, positive) else {
                    return;
                };
                // The 3 × 3 cells around `beyond` in the two other axes (wrapped or clipped,
                // each distinct cell once).
                let (a1, a2) = match axis {
                    0 => (1, 2),
                    1 => (0, 2),
                    _ => (0, 1),
                };
                let around = |b: usize| -> ([u32; 3], usize) {
                    let mut v = [beyond[b]; 3];
                    let mut m = 1;
                    for up in [false, true] {
                        if let Some(x) = self.grid.across(beyond, b, up)
                            && !v[..m].contains(&x[b])
                        {
                            v[m] = x[b];
                            m += 1;
                        }
                    }
                    (v, m)
                };
                let (v1, m1) = around(a1);
                let (v2, m2) = around(a2);
                for &x1 in &v1[..m1] {
                    for &x2 in &v2[..m2] {
                        let mut cc = beyond;
                        cc[a1] = x1;
                        cc[a2] = x2;
                        self.cells
                            .for_each_in(self.grid.index(cc), |j| f(j as usize));
                    }
                }
            }
        }
    }

    /// Lateral image offset (multiple of the box lengths) of particle `i`'s unwrapped position
    /// relative to the frame of its bookkept (wrapped) cell.
    #[inline]
    fn image_offset(&self, i: usize) -> DVec3 {
        let c = self.grid.unindex(self.cells.cell_of_sphere(i as u32));
        let dims = self.grid.dims();
        let h = self.grid.cell_size();
        let lo = self.grid.lo();
        let len = self.domain.lengths();
        let mut off = DVec3::ZERO;
        for a in 0..2 {
            let n = f64::from(dims[a]);
            let u = ((self.pos[i][a] - lo[a]) / h[a]).floor();
            let ca = f64::from(c[a]);
            let unwrapped = ca + n * ((u - ca) / n).round();
            off[a] = (unwrapped / n).floor() * len[a];
        }
        off
    }

    fn push_pairs(&mut self, i: usize, layer: Option<(usize, bool)>) {
        let mut found: [(u32, f64); 64] = [(0, 0.0); 64];
        let mut m = 0;
        let mut overflow = Vec::new();
        self.for_neighbours(i, layer, |j| {
            if j != i
                && self.state[j] != State::Exited
                && let Some(tau) = self.predict_pair(i, j)
            {
                if m < found.len() {
                    found[m] = (j as u32, tau);
                    m += 1;
                } else {
                    overflow.push((j as u32, tau));
                }
            }
        });
        for &(j, tau) in found[..m].iter().chain(overflow.iter()) {
            let kind = EventKind::Pair {
                j,
                cj: self.counter[j as usize],
            };
            self.push_event(i, tau, kind);
        }
    }

    /// Earliest bed contact of `i` before `horizon` (its next cell crossing, after which the
    /// new cell's list is searched again).
    fn push_grain(&mut self, i: usize, horizon: f64) {
        let cell = self.cells.cell_of_sphere(i as u32);
        let p = self.pos[i] - self.image_offset(i);
        let v = self.vel[i];
        let ri = self.radius[i];
        let mut best: Option<(f64, u32)> = None;
        // Reachable distance before the horizon (see `fixed_contact_within`), squared tests.
        let reach = if horizon.is_finite() {
            (v.length() * horizon + 0.5 * self.g * horizon * horizon) * (1.0 + 1e-9)
        } else {
            f64::INFINITY
        };
        for e in self.bed_index.cell(cell) {
            let k = e.index;
            let r = p - e.center;
            let sigma = ri + e.radius;
            let lim = sigma + reach;
            if r.length_squared() > lim * lim {
                continue;
            }
            let q = quartic_coefficients(r, v, self.accel, sigma);
            if let Some(tau) = self.cfg.root_method.earliest_contact_within(&q, horizon)
                && best.is_none_or(|b| tau < b.0)
            {
                best = Some((tau, k));
            }
        }
        if let Some((tau, k)) = best {
            self.push_event(i, tau, EventKind::Grain { k });
        }
    }

    /// Schedules an event of particle `i` after `delay`, stamped with its collision counter
    /// (a later re-prediction of `i` makes it stale).
    #[inline]
    fn push_event(&mut self, i: usize, delay: f64, kind: EventKind) {
        self.cal.push(Event {
            time: self.now + delay,
            i: i as u32,
            ci: self.counter[i],
            kind,
        });
    }

    /// Schedules the next cell crossing of `i` and returns its delay (∞ if none).
    fn push_cell(&mut self, i: usize) -> f64 {
        let cell = self.cells.cell_of_sphere(i as u32);
        match self.grid.exit(cell, self.pos[i], self.vel[i], self.accel) {
            Some(x) => {
                let kind = EventKind::Cell {
                    axis: x.axis as u8,
                    dir: if x.positive { 1 } else { -1 },
                };
                self.push_event(i, x.t, kind);
                x.t
            }
            None => f64::INFINITY,
        }
    }
}

fn valid_event(e: &Event, counter: &[u32], state: &[State]) -> bool {
    match e.kind {
        EventKind::Sample => true,
        _ => {
            let i = e.i as usize;
            if state[i] != State::Active || counter[i] != e.ci {
                return false;
            }
            if let EventKind::Pair { j, cj } = e.kind {
                let j = j as usize;
                state[j] != State::Exited && counter[j] == cj
            } else {
                true
            }
        }
    }
}

#[inline]
fn unit(d: DVec3) -> DVec3 {
    let l = d.length();
    if l > 0.0 { d / l } else { DVec3::Z }
}
