//! The observer seam: what a caller's `Observer` sees is what the engine's recorder keeps, in
//! the same order; `()` changes nothing; an observer can end the run and sample on its own
//! grid without disturbing the recorder's.

mod common;

use common::*;
use tamis_core::{
    Domain, EventClass, EventNote, ExitRecord, Material, Observer, ObserverConfig, PassageRecord,
    SampleClock, System, TrappedRecord, View,
};
use tamis_event::{EventConfig, EventEngine, EventOutcome, EventStop};
use tamis_packing::blob::bottom_above_bed;
use tamis_packing::{BlobParams, PowellParams, blob, generate};

/// Recorder's sampling interval, s.
const RECORDER_INTERVAL: f64 = 0.02;

/// 30 particles of d = D/5 dropped on a two-grain-deep Powell bed (seeded): some pass, some
/// are trapped in the bed by the rest rule, and every one crosses the passage plane D below
/// the bed top before either. About 2e4 events; the run settles by itself before 1 s.
fn engine() -> EventEngine {
    engine_with(EventConfig::default())
}

/// [`engine`] with `cfg`.
fn engine_with(cfg: EventConfig) -> EventEngine {
    let big_d = 0.016;
    let d = big_d / 5.0;
    let l = 5.0 * big_d;
    let packing =
        generate(&PowellParams::new(10_000, big_d, (l, l)).with_max_height(2.0 * big_d)).unwrap();
    let top = packing.top();
    let bp = BlobParams::new(30, d, (l / 2.0, l / 2.0), bottom_above_bed(top, big_d));
    let bl = blob(&bp).unwrap();
    let (_, hi) = bl.extent();
    let system = System {
        domain: Domain::laterally_periodic(l, l, hi.z + big_d).unwrap(),
        materials: materials(0.8, 0.8),
        bed: packing.into_bed(1),
        particles: bl.to_particles(0, &Material::steel(), 0, false),
        time: 0.0,
    };
    let observe = ObserverConfig {
        sample_interval: RECORDER_INTERVAL,
        passage_z: Some(top - big_d),
        ..ObserverConfig::none()
    };
    EventEngine::new(system, cfg, observe, stop_at(5.0)).unwrap()
}

/// Keeps every record it is told, in the order it is told.
#[derive(Default)]
struct Log {
    exits: Vec<ExitRecord>,
    passages: Vec<PassageRecord>,
    trapped: Vec<TrappedRecord>,
}

impl Observer for Log {
    fn passage(&mut self, record: &PassageRecord) {
        self.passages.push(*record);
    }
    fn exit(&mut self, record: &ExitRecord) {
        self.exits.push(*record);
    }
    fn trapped(&mut self, record: &TrappedRecord) {
        self.trapped.push(*record);
    }
}

#[test]
fn an_observer_sees_every_record_the_recorder_keeps_in_the_same_order() {
    let mut log = Log::default();
    let out = engine().run_with(&mut log).unwrap();
    let o = &out.observations;
    assert!(o.exits.len() >= 5, "{} exits", o.exits.len());
    assert!(o.trapped.len() >= 5, "{} trapped", o.trapped.len());
    assert_eq!(
        o.first_passage.len(),
        o.released,
        "every particle crosses the plane"
    );
    assert_eq!(log.exits, o.exits);
    assert_eq!(log.trapped, o.trapped);
    // Particles are advanced lazily, so passages are found out of time order (and are here):
    // the recorder sorts its copy at the end.
    assert!(log.passages.windows(2).any(|w| w[0].time > w[1].time));
    let mut sorted = log.passages.clone();
    sorted.sort_by(|a, b| a.time.total_cmp(&b.time));
    assert_eq!(sorted, o.first_passage);

    // Stepping, the recorder holds exactly what the observer was told so far, in its order,
    // until the end of the run sorts it.
    let mut eng = engine();
    let mut log = Log::default();
    while eng.step_with(&mut log).unwrap().is_some() {
        if eng.stop_reason().is_none() {
            let now = eng.observations();
            assert_eq!(now.first_passage.len(), log.passages.len());
            assert_eq!(now.first_passage.last(), log.passages.last());
            assert_eq!(now.exits.last(), log.exits.last());
            assert_eq!(now.trapped.len(), log.trapped.len());
        }
    }
    assert_eq!(eng.observations(), o);
}

/// The two runs are the same, bit for bit (but for the wall-clock time).
fn same_outcome(a: &EventOutcome, b: &EventOutcome) {
    // Debug prints the shortest round-trip form of every f64: equal strings, equal bits.
    assert_eq!(
        format!("{:?}", a.observations),
        format!("{:?}", b.observations)
    );
    assert_eq!(
        (
            a.events,
            a.event_mix,
            a.sim_time.to_bits(),
            a.still_inside,
            a.stop
        ),
        (
            b.events,
            b.event_mix,
            b.sim_time.to_bits(),
            b.still_inside,
            b.stop
        )
    );
}

#[test]
fn no_observer_is_the_plain_run() {
    let plain = engine().run().unwrap();
    let unit = engine().run_with(&mut ()).unwrap();
    assert!(plain.observations.exits.len() >= 5 && plain.observations.samples.len() >= 10);
    assert_eq!(plain.stop, EventStop::Settled);
    same_outcome(&plain, &unit);
    // Behind dyn, and stepped (each step re-checks the sample schedule): the same run.
    let dyn_obs: &mut dyn Observer = &mut ();
    same_outcome(&plain, &engine().run_with(dyn_obs).unwrap());
    let mut eng = engine();
    let mut steps = 0u64;
    while eng.step().unwrap().is_some() {
        steps += 1;
    }
    assert_eq!(steps, plain.events);
    assert_eq!(
        format!("{:?}", eng.observations()),
        format!("{:?}", plain.observations)
    );
    assert_eq!(eng.stop_reason(), Some(EventStop::Settled));
}

/// Asks to stop at the first exit.
#[derive(Default)]
struct FirstExit {
    exit: Option<ExitRecord>,
}

impl Observer for FirstExit {
    fn exit(&mut self, record: &ExitRecord) {
        self.exit.get_or_insert(*record);
    }
    fn stop_requested(&self) -> bool {
        self.exit.is_some()
    }
}

#[test]
fn an_observer_ends_the_run_right_after_the_event_it_waited_for() {
    // Where the first exit falls in the full run.
    let mut eng = engine();
    let mut k = 0u64;
    let first = loop {
        k += 1;
        let rec = eng.step().unwrap().expect("the run has exits");
        if matches!(rec.kind, tamis_event::EventKindRecord::Exit { .. }) {
            break rec;
        }
    };
    let full = engine().run().unwrap();
    assert!(full.observations.exits.len() >= 5);

    let mut eng = engine();
    let mut stop = FirstExit::default();
    let out = eng.run_with(&mut stop).unwrap();
    assert_eq!(out.stop, EventStop::Observer);
    assert_eq!(eng.stop_reason(), Some(EventStop::Observer));
    assert_eq!(out.events, k, "ended at the exit event");
    assert_eq!(out.observations.exits.len(), 1);
    assert_eq!(out.observations.exits[0], stop.exit.unwrap());
    assert_eq!(out.observations.exits[0], full.observations.exits[0]);
    assert_eq!(out.sim_time, first.time);
    // Everyone else is still in the box (or already trapped), the clock at the stop time.
    assert!(out.still_inside > 0);
    out.observations.check_accounting(out.still_inside).unwrap();
    assert_eq!(
        out.observations.exits.len() + out.observations.trapped.len() + out.still_inside,
        out.observations.released
    );
    assert_eq!(eng.time(), out.sim_time);
    // The run is over: further steps do nothing.
    assert!(eng.step().unwrap().is_none());
    assert_eq!(eng.observations(), &out.observations);
}

/// Samples on its own grid and keeps what it saw.
struct Sampler {
    clock: SampleClock,
    times: Vec<f64>,
    /// (in the box, moving) per sample.
    counts: Vec<(usize, usize)>,
}

impl Observer for Sampler {
    fn next_sample(&self) -> f64 {
        self.clock.next()
    }
    fn sample(&mut self, view: &View<'_>) {
        self.times.push(view.time);
        self.counts.push((view.len(), view.moving().count()));
        self.clock.advance(view.time);
    }
}

#[test]
fn an_observer_samples_on_its_own_grid_and_leaves_the_recorders_alone() {
    let plain = engine().run().unwrap();
    let (t0, iv) = (0.001, 0.007);
    let mut s = Sampler {
        clock: SampleClock::new(t0, iv),
        times: Vec::new(),
        counts: Vec::new(),
    };
    let out = engine().run_with(&mut s).unwrap();

    // Exactly on t0 + k iv, every grid point up to the end of the run.
    let expected: Vec<f64> = (0..)
        .map(|k| t0 + f64::from(k) * iv)
        .take_while(|&t| t <= out.sim_time)
        .collect();
    assert!(expected.len() >= 100, "{} samples", expected.len());
    assert_eq!(s.times, expected);
    // The views hold the particles not yet exited, the moving ones among them.
    let released = out.observations.released;
    for (&t, &(inside, moving)) in s.times.iter().zip(&s.counts) {
        let gone = out
            .observations
            .exits
            .iter()
            .filter(|e| e.time <= t)
            .count();
        assert_eq!(inside, released - gone, "t = {t}");
        assert!(moving <= inside);
    }
    assert!(s.counts.iter().any(|&(inside, moving)| moving < inside));

    // The recorder's samples stay on its own grid and are those of the plain run.
    let rec = &out.observations.samples;
    assert!(rec.len() >= 10);
    for (k, m) in rec.iter().enumerate() {
        assert_eq!(m.time, k as f64 * RECORDER_INTERVAL, "sample {k}");
    }
    same_outcome_but_events(&plain, &out);
    let distinct = |a: &[f64], b: &[f64]| {
        let mut t: Vec<f64> = a.iter().chain(b).copied().collect();
        t.sort_by(f64::total_cmp);
        t.dedup();
        t.len() as u64
    };
    let rec_times: Vec<f64> = rec.iter().map(|m| m.time).collect();
    assert_eq!(out.event_mix.other, distinct(&rec_times, &s.times));

    // An observer joining mid-run wants a sample before the recorder's pending one, which
    // then goes stale: still one sample event per instant, and the recorder's unchanged.
    let mut eng = engine();
    while eng.time() < 0.1 {
        eng.step().unwrap().unwrap();
    }
    let pending = eng.observations().samples.last().unwrap().time + RECORDER_INTERVAL;
    let t0 = 0.5 * (eng.time() + pending);
    let mut late = Sampler {
        clock: SampleClock::new(t0, iv),
        times: Vec::new(),
        counts: Vec::new(),
    };
    let out = eng.run_with(&mut late).unwrap();
    let expected: Vec<f64> = (0..)
        .map(|k| t0 + f64::from(k) * iv)
        .take_while(|&t| t <= out.sim_time)
        .collect();
    assert!(expected.len() >= 50, "{} samples", expected.len());
    assert_eq!(late.times, expected);
    let rec_times: Vec<f64> = out.observations.samples.iter().map(|m| m.time).collect();
    assert_eq!(out.event_mix.other, distinct(&rec_times, &late.times));
    same_outcome_but_events(&plain, &out);
}

/// The observer's extra sample events count as events; nothing else may differ.
fn same_outcome_but_events(plain: &EventOutcome, with: &EventOutcome) {
    assert_eq!(
        format!("{:?}", plain.observations),
        format!("{:?}", with.observations)
    );
    let extra = with.event_mix.other - plain.event_mix.other;
    assert!(extra > 0);
    assert_eq!(with.events, plain.events + extra);
    let mut mix = with.event_mix;
    mix.other = plain.event_mix.other;
    assert_eq!(mix, plain.event_mix);
    assert_eq!(with.sim_time.to_bits(), plain.sim_time.to_bits());
}

/// Counts the notes by class.
#[derive(Default)]
struct Notes {
    all: Vec<EventNote>,
}

impl Observer for Notes {
    fn event(&mut self, note: &EventNote) {
        self.all.push(*note);
    }
}

#[test]
fn every_processed_event_is_noted_once() {
    let mut notes = Notes::default();
    let out = engine().run_with(&mut notes).unwrap();
    let n = &notes.all;
    assert!(out.events > 1000, "{} events", out.events);
    assert_eq!(n.len() as u64, out.events);
    assert!(n.windows(2).all(|w| w[0].time <= w[1].time));
    let count = |f: fn(&EventClass) -> bool| n.iter().filter(|e| f(&e.class)).count() as u64;
    let m = out.event_mix;
    assert_eq!(
        count(|c| matches!(c, EventClass::ParticleGrain { .. })),
        m.particle_grain
    );
    assert_eq!(
        count(|c| matches!(c, EventClass::ParticleParticle { .. })),
        m.particle_particle
    );
    assert_eq!(count(|c| matches!(c, EventClass::Plane { .. })), m.plane);
    assert_eq!(
        count(|c| matches!(c, EventClass::CellCrossing { .. })),
        m.cell_crossings
    );
    assert_eq!(count(|c| matches!(c, EventClass::Sample)), m.other);
    assert!(m.particle_grain > 0 && m.particle_particle > 0 && m.other > 0);
    // Exits by id, in the recorder's order.
    let exits: Vec<(u32, f64)> = n
        .iter()
        .filter_map(|e| match e.class {
            EventClass::Exit { particle } => Some((particle, e.time)),
            _ => None,
        })
        .collect();
    let recorded: Vec<(u32, f64)> = out
        .observations
        .exits
        .iter()
        .map(|e| (e.id, e.time))
        .collect();
    assert_eq!(exits, recorded);
    // Every rest is noted (a pair collision can rest both particles under one note).
    let rested = n.iter().filter(|e| e.rested).count();
    assert!(rested > 0 && rested <= out.observations.trapped.len());
}

#[test]
fn a_spent_event_budget_ends_the_run_as_an_account() {
    let full = engine().run().unwrap();
    assert_eq!(full.stop, EventStop::Settled);
    let budget = full.events / 2;
    let cfg = |max| EventConfig {
        max_events: Some(max),
        ..EventConfig::default()
    };
    let out = engine_with(cfg(budget)).run().unwrap();
    assert_eq!(out.stop, EventStop::EventBudget);
    assert_eq!(out.events, budget);
    // Halfway through, some particles are still flying: they are counted, not lost.
    assert!(out.still_inside > 0, "{out:?}");
    out.observations.check_accounting(out.still_inside).unwrap();
    assert_eq!(
        out.observations.exits.len() + out.observations.trapped.len() + out.still_inside,
        out.observations.released
    );
    // The events before the budget ran out are the full run's.
    let n = out.observations.exits.len();
    assert!(n < full.observations.exits.len());
    assert_eq!(out.observations.exits[..], full.observations.exits[..n]);
    // A budget the run does not reach changes nothing; one that ends with the last event
    // leaves the run settled.
    same_outcome(&full, &engine_with(cfg(full.events + 1)).run().unwrap());
    same_outcome(&full, &engine_with(cfg(full.events)).run().unwrap());
}
