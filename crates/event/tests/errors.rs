//! Bad input returns clear errors naming the value and the bound.

mod common;

use common::*;
use tamis_core::{Bed, DVec3, MaterialTable, ObserverConfig, Particles, StopRule};
use tamis_event::{EventConfig, EventEngine, EventError};

fn one_particle(z: f64) -> Particles {
    let mut p = Particles::new(false);
    particle(&mut p, 0, DVec3::new(0.05, 0.05, z), DVec3::ZERO, 5e-4);
    p
}

fn build(sys: tamis_core::System, cfg: EventConfig) -> Result<EventEngine, EventError> {
    EventEngine::new(sys, cfg, ObserverConfig::default(), StopRule::default())
}

#[test]
fn restitution_outside_unit_interval() {
    // The core table refuses e > 1, so forge one through serde as a corrupt input file would.
    let mats = materials(0.9, 0.8);
    let mut v = serde_json::to_value(&mats).unwrap();
    v["pairs"][1]["restitution"] = serde_json::json!(1.25);
    let bad: MaterialTable = serde_json::from_value(v).unwrap();
    let sys = system(0.1, 0.2, bad, Bed::new(), one_particle(0.1));
    let e = build(sys, EventConfig::default()).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("1.25") && msg.contains("[0, 1]"), "{msg}");
}

#[test]
fn negative_tc() {
    let sys = system(0.1, 0.2, materials(0.9, 0.8), Bed::new(), one_particle(0.1));
    let cfg = EventConfig {
        t_c: -1e-6,
        ..EventConfig::default()
    };
    let msg = build(sys, cfg).unwrap_err().to_string();
    assert!(msg.contains("t_c") && msg.contains("-0.000001"), "{msg}");
}

#[test]
fn a_nan_or_zero_sample_interval_and_a_zero_collision_rest_rule_are_refused() {
    let sys = || system(0.1, 0.2, materials(0.9, 0.8), Bed::new(), one_particle(0.1));
    for iv in [f64::NAN, 0.0, -1e-3] {
        let observe = ObserverConfig {
            sample_interval: iv,
            ..ObserverConfig::default()
        };
        let e = EventEngine::new(sys(), EventConfig::default(), observe, StopRule::default());
        let msg = e.unwrap_err().to_string();
        assert!(msg.contains("sample_interval"), "{iv}: {msg}");
    }
    // Infinity is the documented "no samples".
    let none = ObserverConfig::none();
    assert!(EventEngine::new(sys(), EventConfig::default(), none, StopRule::default()).is_ok());
    let cfg = EventConfig {
        rest: Some(tamis_event::RestRule { collisions: 0 }),
        ..EventConfig::default()
    };
    let msg = build(sys(), cfg).unwrap_err().to_string();
    assert!(
        msg.contains("rest rule collisions") && msg.contains("= 0"),
        "{msg}"
    );
}

#[test]
fn particle_outside_the_box() {
    let sys = system(0.1, 0.2, materials(0.9, 0.8), Bed::new(), one_particle(0.3));
    let msg = build(sys, EventConfig::default()).unwrap_err().to_string();
    assert!(msg.contains("particle 0"), "{msg}");
}

#[test]
fn overlap_with_the_bed_beyond_tolerance() {
    let mut bed = Bed::new();
    bed.push(DVec3::new(0.05, 0.05, 0.05), 0.01, 1);
    let sys = system(0.1, 0.2, materials(0.9, 0.8), bed, one_particle(0.0604));
    let msg = build(sys, EventConfig::default()).unwrap_err().to_string();
    assert!(
        msg.contains("bed sphere 0") && msg.contains("tolerance"),
        "{msg}"
    );
}

#[test]
fn every_particle_is_accounted_for() {
    // Two particles fall to the exit floor; samples and exits recorded.
    let mut p = Particles::new(false);
    particle(
        &mut p,
        7,
        DVec3::new(0.01, 0.02, 0.1),
        DVec3::new(0.3, 0.0, 0.0),
        5e-4,
    );
    particle(&mut p, 9, DVec3::new(0.05, 0.05, 0.15), DVec3::ZERO, 5e-4);
    let sys = system(0.1, 0.2, materials(0.9, 0.8), Bed::new(), p);
    let observe = ObserverConfig {
        sample_interval: 0.01,
        passage_z: Some(0.05),
        exit_floor_z: 0.0,
    };
    let mut eng =
        EventEngine::new(sys, EventConfig::default(), observe, StopRule::default()).unwrap();
    let out = eng.run().unwrap();
    let o = &out.observations;
    assert_eq!(o.exits.len(), 2);
    assert_eq!(o.first_passage.len(), 2);
    o.check_accounting(0).unwrap();
    // Exit of id 7: z − r = 0 at t = √(2 (0.1 − 5e-4)/g), x unwrapped (it crossed x = 0.1).
    let t7 = (2.0 * (0.1 - 5e-4) / 9.81f64).sqrt();
    let e7 = o.exits.iter().find(|e| e.id == 7).unwrap();
    assert!((e7.time - t7).abs() < 1e-12);
    assert!((e7.x - (0.01 + 0.3 * t7)).abs() < 1e-12, "{}", e7.x);
    let p9 = o.first_passage.iter().find(|p| p.id == 9).unwrap();
    assert!((p9.time - (2.0 * 0.1 / 9.81f64).sqrt()).abs() < 1e-12);
    assert!(o.samples.len() >= 10 && o.samples[0].count == 2);
    let curve = o.cumulative_exit_curve();
    assert_eq!(curve.last().unwrap().1, 1.0);
}
