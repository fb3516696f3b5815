//! The observer seam inside the soft engine: a caller's observer sees exactly the records the
//! standard recorder keeps, samples on its own grid, can end a run, and costs the run nothing
//! (the trajectory is bit-identical with and without it).

use tamis_broadphase::Method;
use tamis_core::{
    DVec3, ExitRecord, Observer, PassageRecord, SampleClock, System, TrappedRecord, View,
};
use tamis_integrate::{HalfStep, VelocityVerlet};
use tamis_soft::{Engine, SoftConfig, SoftOutcome, StopReason};

mod common;
use common::{D, Lattice, R, friction_laws, lattice_scene};

fn scene() -> System {
    let lat = Lattice {
        spacing_over_r: 2.4,
        clearance: 0.2e-3,
        velocity: |_| DVec3::new(0.0, 0.0, -1.5),
        spin: |_| DVec3::ZERO,
    };
    lattice_scene(40, true, &lat)
}

fn engine() -> Engine<
    tamis_contact::LsdNoAttraction,
    tamis_contact::CundallStrack,
    VelocityVerlet<HalfStep, true>,
    true,
> {
    let mut c = SoftConfig::new(1.5e-7, 0.5 * R);
    c.observers.sample_interval = 1e-3;
    c.observers.passage_z = Some(D);
    c.stop.time_cap = 0.15;
    Engine::new(
        scene(),
        friction_laws(),
        VelocityVerlet::<HalfStep, true>::new(),
        Method::DEFAULT,
        c,
    )
    .unwrap()
}

/// Keeps every record it is told, and samples every `interval` s.
struct Log {
    clock: SampleClock,
    samples: Vec<(f64, usize)>,
    exits: Vec<ExitRecord>,
    passages: Vec<PassageRecord>,
    trapped: Vec<TrappedRecord>,
    stop_after_exits: usize,
}

impl Log {
    fn new(interval: f64, stop_after_exits: usize) -> Self {
        Self {
            clock: SampleClock::new(0.0, interval),
            samples: Vec::new(),
            exits: Vec::new(),
            passages: Vec::new(),
            trapped: Vec::new(),
            stop_after_exits,
        }
    }
}

impl Observer for Log {
    fn next_sample(&self) -> f64 {
        self.clock.next()
    }
    fn sample(&mut self, view: &View<'_>) {
        self.samples.push((view.time, view.len()));
        self.clock.advance(view.time);
    }
    fn passage(&mut self, r: &PassageRecord) {
        self.passages.push(*r);
    }
    fn exit(&mut self, r: &ExitRecord) {
        self.exits.push(*r);
    }
    fn trapped(&mut self, r: &TrappedRecord) {
        self.trapped.push(*r);
    }
    fn stop_requested(&self) -> bool {
        self.exits.len() >= self.stop_after_exits
    }
}

fn bits(o: &SoftOutcome) -> Vec<u64> {
    o.system
        .particles
        .pos
        .iter()
        .chain(&o.system.particles.vel)
        .flat_map(|p| p.to_array().map(f64::to_bits))
        .collect()
}

#[test]
fn an_observer_sees_every_record_samples_on_its_own_grid_and_changes_nothing() {
    let plain = engine().run().unwrap();
    let mut log = Log::new(2.5e-3, usize::MAX);
    let seen = engine().run_with(&mut log).unwrap();
    // It tested something: exits and passages happened.
    assert!(
        seen.observations.exits.len() > 10,
        "{:?} {}",
        seen.stop,
        seen.observations.exits.len()
    );
    assert!(!seen.observations.first_passage.is_empty());
    assert_eq!(log.exits, seen.observations.exits);
    assert_eq!(log.passages, seen.observations.first_passage);
    assert_eq!(log.trapped, seen.observations.trapped);
    // The observer changes nothing: same records, same trajectory, bit for bit.
    assert_eq!(seen.observations, plain.observations);
    assert_eq!(bits(&seen), bits(&plain));
    assert_eq!(seen.stop, plain.stop);
    // Its own grid: first at t = 0 (handed over at the start), then every 2.5 ms at the first
    // step at or after each grid point, while the recorder kept its 1 ms grid.
    let dt = 1.5e-7;
    assert!(log.samples.len() >= 20, "{}", log.samples.len());
    assert_eq!(log.samples[0].0, 0.0);
    for (k, &(t, n)) in log.samples.iter().enumerate() {
        let grid = k as f64 * 2.5e-3;
        assert!(
            t >= grid - 1e-15 && t < grid + dt * 1.0001,
            "sample {k} at {t}"
        );
        assert!(n <= 40);
    }
    let rec = &seen.observations.samples;
    assert!((rec[1].time - 1e-3).abs() < dt * 1.0001, "{}", rec[1].time);
}

#[test]
fn an_observer_ends_the_run_when_it_has_seen_enough() {
    let mut log = Log::new(f64::INFINITY, 3);
    let out = engine().run_with(&mut log).unwrap();
    assert_eq!(out.stop, StopReason::ObserverDone);
    assert_eq!(log.exits.len(), 3);
    assert_eq!(out.observations.exits.len(), 3);
    // Nothing is lost: the other particles are still in the box.
    out.observations
        .check_accounting(out.system.particles.len() - out.observations.trapped.len())
        .unwrap();
    assert!(log.samples.is_empty());
    // A budget given in steps ends with the observer's reason too when it is done first.
    let mut e = engine();
    let mut log = Log::new(f64::INFINITY, 1);
    assert_eq!(
        e.run_steps_with(u64::MAX, &mut log).unwrap(),
        StopReason::ObserverDone
    );
}
