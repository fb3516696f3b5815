//! The observer seam: what both engines report during a run, through one small trait.
//!
//! An engine decides the physics of the records — when a particle exits (thesis §3.4.3), when it
//! first crosses H_init (§4.2.2), when it is declared trapped — and tells an [`Observer`]. At
//! the sample times the observer asks for ([`Observer::next_sample`]) it hands over a read-only,
//! engine-neutral [`View`] of the particles in the box. The event-driven engine also reports
//! every processed event ([`EventNote`]).
//!
//! Engines take the observer as a generic `&mut O`, so each hook of `()` (no observer) inlines
//! to nothing: an observable a run does not ask for costs nothing. Observers compose as tuples,
//! `(a, b)`, and a `Vec<Box<dyn Observer + Send>>` holds a list chosen at run time.
//!
//! Sampling contract:
//! - the soft engine calls [`Observer::sample`] at the end of the first step with
//!   `time >= next_sample()` (and once at construction when due);
//! - the event engine schedules a sample event at exactly `next_sample()` and calls `sample`
//!   with every particle advanced to that time.
//!
//! An observer advances its own schedule in `sample`; [`SampleClock`] keeps a schedule on the
//! grid `t0 + k · interval`, so that samples never drift.
//!
//! [`Recorder`] is the standard observer: it fills an [`Observations`] (exits, first passages,
//! trapped particles, moment samples), the engine-neutral record `tamis-analysis` reads.
//! [`Receptacle`] counts exits on the experiment's receptacle grid as they happen.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::observe::{ExitRecord, MomentSample, Observations, PassageRecord, TrappedRecord};

/// A read-only view of the particles in the box at one instant: time, ids, positions (unwrapped),
/// velocities and radii, as parallel slices in the engine's current order.
#[derive(Debug, Clone, Copy)]
pub struct View<'a> {
    /// Time, s.
    pub time: f64,
    /// Particle ids.
    pub id: &'a [u32],
    /// Positions (unwrapped: not folded into the periodic box), m.
    pub pos: &'a [DVec3],
    /// Velocities, m/s.
    pub vel: &'a [DVec3],
    /// Radii, m.
    pub radius: &'a [f64],
    /// Per particle, whether the engine has put it to rest as an obstacle (the event engine's
    /// rest rule); empty when no particle is at rest.
    pub resting: &'a [bool],
}

impl View<'_> {
    /// Number of particles in the view.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// Whether the view holds no particle.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Whether particle `k` of the view is at rest.
    pub fn is_resting(&self, k: usize) -> bool {
        self.resting.get(k).copied().unwrap_or(false)
    }

    /// Indices of the particles still moving (not at rest).
    pub fn moving(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.len()).filter(|&k| !self.is_resting(k))
    }
}

/// What one processed event of the event-driven engine was, by particle id.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventClass {
    /// Collision of particles `a` and `b`.
    ParticleParticle {
        /// First particle id.
        a: u32,
        /// Second particle id.
        b: u32,
    },
    /// Collision of a particle with bed sphere `grain` (its index in the bed).
    ParticleGrain {
        /// Particle id.
        particle: u32,
        /// Bed sphere index.
        grain: u32,
    },
    /// Collision of a particle with the reflecting plane.
    Plane {
        /// Particle id.
        particle: u32,
    },
    /// A particle crossed a cell face.
    CellCrossing {
        /// Particle id.
        particle: u32,
    },
    /// A particle exited through the floor.
    Exit {
        /// Particle id.
        particle: u32,
    },
    /// A sample was taken.
    Sample,
}

/// One processed event of the event-driven engine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventNote {
    /// Time, s.
    pub time: f64,
    /// What happened.
    pub class: EventClass,
    /// For collisions: normal approach speed before the impulse (≥ 0), m/s; else 0.
    pub approach_speed: f64,
    /// For collisions: the normal restitution applied (1 under the TC model); else 0.
    pub restitution: f64,
    /// Whether a particle was put to rest by this event.
    pub rested: bool,
}

/// What an engine reports during a run. Every hook has an empty default, so an observer
/// implements only what it needs.
pub trait Observer {
    /// Time of the next sample this observer wants, s (`f64::INFINITY`: none).
    fn next_sample(&self) -> f64 {
        f64::INFINITY
    }

    /// The particles in the box at a sample time (`view.time >= next_sample()`); the observer
    /// moves its schedule on.
    fn sample(&mut self, view: &View<'_>) {
        let _ = view;
    }

    /// A particle crossed the first-passage plane downwards for the first time.
    fn passage(&mut self, record: &PassageRecord) {
        let _ = record;
    }

    /// A particle left through the exit plane.
    fn exit(&mut self, record: &ExitRecord) {
        let _ = record;
    }

    /// A particle was declared trapped.
    fn trapped(&mut self, record: &TrappedRecord) {
        let _ = record;
    }

    /// An event was processed (event-driven engine only).
    fn event(&mut self, note: &EventNote) {
        let _ = note;
    }

    /// Whether the observer has seen what it needs: the engine then ends the run (its stop
    /// reason says so) instead of running to its stop rule.
    fn stop_requested(&self) -> bool {
        false
    }
}

/// No observer: every hook inlines to nothing.
impl Observer for () {}

/// Forwards every hook to the observer behind a pointer.
macro_rules! forward {
    ($($ptr:ty),*) => {$(
        impl<O: Observer + ?Sized> Observer for $ptr {
            fn next_sample(&self) -> f64 {
                (**self).next_sample()
            }
            fn sample(&mut self, view: &View<'_>) {
                (**self).sample(view);
            }
            fn passage(&mut self, record: &PassageRecord) {
                (**self).passage(record);
            }
            fn exit(&mut self, record: &ExitRecord) {
                (**self).exit(record);
            }
            fn trapped(&mut self, record: &TrappedRecord) {
                (**self).trapped(record);
            }
            fn event(&mut self, note: &EventNote) {
                (**self).event(note);
            }
            fn stop_requested(&self) -> bool {
                (**self).stop_requested()
            }
        }
    )*};
}

forward!(&mut O, Box<O>);

/// Both observers, each sampled on its own schedule.
impl<A: Observer, B: Observer> Observer for (A, B) {
    fn next_sample(&self) -> f64 {
        self.0.next_sample().min(self.1.next_sample())
    }
    fn sample(&mut self, view: &View<'_>) {
        if view.time >= self.0.next_sample() {
            self.0.sample(view);
        }
        if view.time >= self.1.next_sample() {
            self.1.sample(view);
        }
    }
    fn passage(&mut self, record: &PassageRecord) {
        self.0.passage(record);
        self.1.passage(record);
    }
    fn exit(&mut self, record: &ExitRecord) {
        self.0.exit(record);
        self.1.exit(record);
    }
    fn trapped(&mut self, record: &TrappedRecord) {
        self.0.trapped(record);
        self.1.trapped(record);
    }
    fn event(&mut self, note: &EventNote) {
        self.0.event(note);
        self.1.event(note);
    }
    fn stop_requested(&self) -> bool {
        self.0.stop_requested() || self.1.stop_requested()
    }
}

/// Every observer of the list, each sampled on its own schedule (a list chosen at run time).
impl<O: Observer> Observer for Vec<O> {
    fn next_sample(&self) -> f64 {
        self.iter()
            .map(Observer::next_sample)
            .fold(f64::INFINITY, f64::min)
    }
    fn sample(&mut self, view: &View<'_>) {
        for o in self.iter_mut() {
            if view.time >= o.next_sample() {
                o.sample(view);
            }
        }
    }
    fn passage(&mut self, record: &PassageRecord) {
        self.iter_mut().for_each(|o| o.passage(record));
    }
    fn exit(&mut self, record: &ExitRecord) {
        self.iter_mut().for_each(|o| o.exit(record));
    }
    fn trapped(&mut self, record: &TrappedRecord) {
        self.iter_mut().for_each(|o| o.trapped(record));
    }
    fn event(&mut self, note: &EventNote) {
        self.iter_mut().for_each(|o| o.event(note));
    }
    fn stop_requested(&self) -> bool {
        self.iter().any(Observer::stop_requested)
    }
}

/// A sampling schedule on the grid `t0 + k · interval` (an infinite interval: never).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SampleClock {
    t0: f64,
    interval: f64,
    next: f64,
}

impl SampleClock {
    /// A schedule whose first sample is due at `t0`, then every `interval` s.
    pub fn new(t0: f64, interval: f64) -> Self {
        Self {
            t0,
            interval,
            next: if interval.is_finite() && interval > 0.0 {
                t0
            } else {
                f64::INFINITY
            },
        }
    }

    /// Time of the next sample, s.
    pub fn next(&self) -> f64 {
        self.next
    }

    /// Moves the schedule past `time`: the next grid point strictly after it.
    pub fn advance(&mut self, time: f64) {
        if !self.next.is_finite() {
            return;
        }
        let iv = self.interval;
        let k = ((time - self.t0) / iv).floor() + 1.0;
        let mut next = self.t0 + k * iv;
        // At a grid point itself the quotient can round below k; never schedule `time` again.
        if next <= time {
            next = self.t0 + (k + 1.0) * iv;
        }
        self.next = next;
    }
}

/// The standard observer: fills an [`Observations`] — exits, first passages and trapped
/// particles as reported, and a [`MomentSample`] of the moving particles (thesis (4.3)–(4.4))
/// on its sampling grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Recorder {
    obs: Observations,
    clock: SampleClock,
}

impl Recorder {
    /// A recorder for `released` particles, sampling moments from `t0` every `interval` s
    /// (`f64::INFINITY`: no samples).
    pub fn new(released: usize, t0: f64, interval: f64) -> Self {
        Self {
            obs: Observations::new(released),
            clock: SampleClock::new(t0, interval),
        }
    }

    /// What was recorded so far.
    pub fn observations(&self) -> &Observations {
        &self.obs
    }

    /// The records, ending the recorder.
    pub fn into_observations(self) -> Observations {
        self.obs
    }

    /// Sorts exits and first passages by time (an engine that reports them out of order calls
    /// this once at the end).
    pub fn sort_by_time(&mut self) {
        self.obs
            .first_passage
            .sort_by(|a, b| a.time.total_cmp(&b.time));
        self.obs.exits.sort_by(|a, b| a.time.total_cmp(&b.time));
    }
}

impl Observer for Recorder {
    fn next_sample(&self) -> f64 {
        self.clock.next()
    }
    fn sample(&mut self, view: &View<'_>) {
        let moving = view.moving().map(|k| view.pos[k]);
        if let Some(s) = MomentSample::from_positions(view.time, moving) {
            self.obs.samples.push(s);
        }
        self.clock.advance(view.time);
    }
    fn passage(&mut self, record: &PassageRecord) {
        self.obs.first_passage.push(*record);
    }
    fn exit(&mut self, record: &ExitRecord) {
        self.obs.exits.push(*record);
    }
    fn trapped(&mut self, record: &TrappedRecord) {
        self.obs.trapped.push(*record);
    }
}

/// Counts exits on a grid of `n × n` square cells of side `cell` (m) centred on `centre`
/// (the experiment's receptacle: 20 × 20 cells of 10 mm, thesis §2.2), as they happen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Receptacle {
    centre: [f64; 2],
    cell: f64,
    n: usize,
    counts: Vec<u32>,
    outside: usize,
}

impl Receptacle {
    /// An empty receptacle. A non-positive or non-finite `cell` counts every exit as outside.
    pub fn new(centre: [f64; 2], cell: f64, n: usize) -> Self {
        Self {
            centre,
            cell,
            n,
            counts: vec![0; n * n],
            outside: 0,
        }
    }

    /// Counts per cell, row-major `[iy][ix]`.
    pub fn grid(&self) -> Vec<Vec<u32>> {
        self.counts
            .chunks(self.n.max(1))
            .map(<[u32]>::to_vec)
            .collect()
    }

    /// Exits that fell outside the grid.
    pub fn outside(&self) -> usize {
        self.outside
    }

    /// Exits counted in all, inside the grid or not.
    pub fn total(&self) -> usize {
        self.counts.iter().map(|&c| c as usize).sum::<usize>() + self.outside
    }

    /// Files one exit position.
    pub fn count(&mut self, x: f64, y: f64) {
        let half = self.cell * self.n as f64 / 2.0;
        let fx = ((x - self.centre[0] + half) / self.cell).floor();
        let fy = ((y - self.centre[1] + half) / self.cell).floor();
        let n = self.n as f64;
        // NaN fails every comparison and lands outside.
        if fx >= 0.0 && fy >= 0.0 && fx < n && fy < n {
            self.counts[fy as usize * self.n + fx as usize] += 1;
        } else {
            self.outside += 1;
        }
    }
}

impl Observer for Receptacle {
    fn exit(&mut self, record: &ExitRecord) {
        self.count(record.x, record.y);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view<'a>(time: f64, pos: &'a [DVec3], resting: &'a [bool]) -> View<'a> {
        View {
            time,
            id: &[0, 1, 2][..pos.len()],
            pos,
            vel: &[DVec3::ZERO; 3][..pos.len()],
            radius: &[1e-3; 3][..pos.len()],
            resting,
        }
    }

    #[test]
    fn sample_clock_stays_on_its_grid_and_never_repeats_a_time() {
        let mut c = SampleClock::new(0.5, 0.1);
        assert_eq!(c.next(), 0.5);
        // Exactly at grid points computed as t0 + k * iv (the event engine samples there).
        for k in 0..1000 {
            let t = 0.5 + f64::from(k) * 0.1;
            assert!(t >= c.next() || (c.next() - t).abs() < 1e-12, "{k}");
            c.advance(t);
            assert!(c.next() > t, "{k}: next {} <= {t}", c.next());
            assert!((c.next() - (0.5 + f64::from(k + 1) * 0.1)).abs() < 1e-12);
        }
        // A late step skips the missed grid points.
        c.advance(1000.55);
        assert!((c.next() - 1000.6).abs() < 1e-9, "{}", c.next());
        let mut never = SampleClock::new(0.0, f64::INFINITY);
        never.advance(1.0);
        assert_eq!(never.next(), f64::INFINITY);
    }

    #[test]
    fn recorder_samples_only_moving_particles_and_keeps_every_record() {
        let mut r = Recorder::new(3, 0.0, 0.25);
        let pos = [
            DVec3::ZERO,
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(100.0, 0.0, 0.0),
        ];
        r.sample(&view(0.0, &pos, &[false, false, true]));
        let s = r.observations().samples[0];
        assert_eq!(s.count, 2);
        assert!((s.mean.x - 1.0).abs() < 1e-15 && (s.var_r - 1.0).abs() < 1e-15);
        assert_eq!(r.next_sample(), 0.25);
        r.exit(&ExitRecord {
            id: 0,
            time: 0.1,
            x: 0.0,
            y: 0.0,
        });
        r.passage(&PassageRecord { id: 1, time: 0.2 });
        r.trapped(&TrappedRecord {
            id: 2,
            position: pos[2],
            since: 0.0,
        });
        let o = r.into_observations();
        assert_eq!(
            (o.exits.len(), o.first_passage.len(), o.trapped.len()),
            (1, 1, 1)
        );
        o.check_accounting(1).unwrap();
    }

    #[derive(Default)]
    struct Count {
        clock: Option<SampleClock>,
        samples: usize,
        exits: usize,
    }

    impl Observer for Count {
        fn next_sample(&self) -> f64 {
            self.clock.map_or(f64::INFINITY, |c| c.next())
        }
        fn sample(&mut self, view: &View<'_>) {
            self.samples += 1;
            if let Some(c) = &mut self.clock {
                c.advance(view.time);
            }
        }
        fn exit(&mut self, _: &ExitRecord) {
            self.exits += 1;
        }
        fn stop_requested(&self) -> bool {
            self.exits >= 2
        }
    }

    #[test]
    fn composites_sample_each_member_on_its_own_schedule_and_forward_every_record() {
        let fast = Count {
            clock: Some(SampleClock::new(0.0, 0.1)),
            ..Count::default()
        };
        let slow = Count {
            clock: Some(SampleClock::new(0.0, 0.5)),
            ..Count::default()
        };
        let mut pair = (fast, slow);
        let pos = [DVec3::ZERO];
        let mut t = 0.0;
        loop {
            let due = pair.next_sample();
            assert!(due >= t);
            if due > 0.95 {
                break;
            }
            t = due;
            pair.sample(&view(t, &pos, &[]));
        }
        assert_eq!(pair.0.samples, 10);
        assert_eq!(pair.1.samples, 2);
        let rec = ExitRecord {
            id: 0,
            time: 1.0,
            x: 0.0,
            y: 0.0,
        };
        pair.exit(&rec);
        assert!(!pair.stop_requested());
        pair.exit(&rec);
        assert!(pair.stop_requested());
        let mut list: Vec<Box<dyn Observer + Send>> = vec![
            Box::new(Count::default()),
            Box::new(Receptacle::new([0.0; 2], 0.01, 2)),
        ];
        assert_eq!(list.next_sample(), f64::INFINITY);
        list.exit(&rec);
        list.exit(&rec);
        assert!(list.stop_requested());
        assert!(!().stop_requested());
    }

    #[test]
    fn receptacle_counts_every_exit_where_it_fell() {
        let mut r = Receptacle::new([0.0, 0.0], 0.01, 20);
        for (x, y) in [
            (0.001, 0.001),
            (-0.004, 0.0),
            (0.5, 0.0),
            (0.099, -0.099),
            (f64::NAN, 0.0),
        ] {
            r.exit(&ExitRecord {
                id: 0,
                time: 1.0,
                x,
                y,
            });
        }
        let g = r.grid();
        assert_eq!(r.total(), 5);
        assert_eq!(r.outside(), 2);
        assert_eq!((g[10][10], g[10][9], g[0][19]), (1, 1, 1));
        // The post-hoc grid of the same exits agrees.
        let mut o = Observations::new(4);
        for (i, (x, y)) in [(0.001, 0.001), (-0.004, 0.0), (0.5, 0.0), (0.099, -0.099)]
            .into_iter()
            .enumerate()
        {
            o.exits.push(ExitRecord {
                id: i as u32,
                time: 1.0,
                x,
                y,
            });
        }
        let (post, outside) = o.receptacle_grid(0.0, 0.0, 0.01, 20);
        assert_eq!(outside + 1, r.outside());
        assert_eq!(post, g);
    }
}
