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
    Domain, MaterialId, Observations, ObserverConfig, PassageRecord, StopRule, System,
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

pub use record::{EventKindRecord, EventMix, EventOutcome, EventRecord};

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
}

/// Smallest cell width for particles up to radius `r_max`: one diameter, so that contacts are
/// found in the 27 neighbouring cells.
fn min_cell(r_max: f64) -> f64 {
    2.0 * r_max * (1.0 + 1e-12)
}

/// The checks of [`EventEngine::new`] that need the system and observers besides
/// [`EventConfig::validate`]: a finite exit floor, a domain periodic in x and y only, every
/// restitution of the material table in range, the plane's material, and a cell at least one
/// particle diameter wide.
fn validate_for(
    config: &EventConfig,
    system: &System,
    observe: &ObserverConfig,
) -> Result<(), EventError> {
    check_range("exit floor z (m)", observe.exit_floor_z, f64::MIN, f64::MAX)?;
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
