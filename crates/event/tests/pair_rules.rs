//! The particle–particle periodic rule and rotation, at engine level.

mod common;

use common::*;
use tamis_core::{Bed, DVec3, MaterialTable, PairProps, Particles, StopRule};
use tamis_event::{EventConfig, EventEngine, EventKindRecord};

fn across_boundary(periodic_pairs: bool) -> u64 {
    // Two particles on either side of the lateral boundary x = 0 ≡ 0.1, approaching through it.
    let r = 5e-4;
    let mut parts = Particles::new(false);
    particle(
        &mut parts,
        0,
        DVec3::new(0.1 - 2e-3, 0.05, 0.15),
        DVec3::new(0.5, 0.0, 0.0),
        r,
    );
    particle(
        &mut parts,
        1,
        DVec3::new(2e-3, 0.05, 0.15),
        DVec3::new(-0.5, 0.0, 0.0),
        r,
    );
    let sys = system(0.1, 0.2, materials(0.9, 0.9), Bed::new(), parts);
    let cfg = EventConfig {
        periodic_pairs,
        ..EventConfig::default()
    };
    let observe = exits_below(0.0);
    let stop = stop_at(0.02);
    let mut eng = EventEngine::new(sys, cfg, observe, stop).unwrap();
    eng.run().unwrap().event_mix.particle_particle
}

#[test]
fn thesis_rule_keeps_periodic_copies_apart_and_the_option_joins_them() {
    // Thesis §3.4.3: only spheres in the same periodic copy collide (unwrapped coordinates).
    assert_eq!(across_boundary(false), 0);
    assert_eq!(across_boundary(true), 1);
}

#[test]
fn rough_oblique_collision_spins_both_particles() {
    let r = 5e-4;
    let mut parts = Particles::new(true);
    particle(
        &mut parts,
        0,
        DVec3::new(0.05, 0.05, 0.15),
        DVec3::new(0.5, 0.0, 0.0),
        r,
    );
    particle(
        &mut parts,
        1,
        DVec3::new(0.053, 0.0505, 0.15),
        DVec3::ZERO,
        r,
    );
    let mut mats: MaterialTable = materials(0.9, 0.9);
    mats.set_pair(
        0,
        0,
        PairProps {
            restitution: 0.8,
            tangential_restitution: 0.3,
            friction: 0.0,
        },
    )
    .unwrap();
    let sys = system(0.1, 0.2, mats, Bed::new(), parts);
    let cfg = EventConfig {
        rotation: true,
        ..EventConfig::default()
    };
    let observe = exits_below(0.0);
    let mut eng = EventEngine::new(sys, cfg, observe, StopRule::default()).unwrap();
    let (m0, m1) = (eng.radius_mass(0).1, eng.radius_mass(1).1);
    loop {
        let rec = eng.step().unwrap().unwrap();
        if let EventKindRecord::ParticleParticle { .. } = rec.kind {
            let t = rec.time;
            let (_, v0) = eng.state_at(0, t);
            let (_, v1) = eng.state_at(1, t);
            // Momentum along x (no gravity component) conserved; both spin, about −z and −z.
            assert!((m0 * v0.x + m1 * v1.x - m0 * 0.5).abs() < 1e-15);
            let (w0, w1) = (eng.omega(0), eng.omega(1));
            assert!(w0.length() > 1.0 && w1.length() > 1.0, "{w0} {w1}");
            assert!(
                (w0 - w1).length() < 1e-9 * w0.length(),
                "equal spheres spin alike: {w0} {w1}"
            );
            break;
        }
    }
}
