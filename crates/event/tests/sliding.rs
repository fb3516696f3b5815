//! Regression: a particle sliding over a fixed grain under gravity (zero normal speed, gravity
//! pressing it on) once looped forever on zero-time contacts at e_pg ≤ 0.75 in the percolation
//! scene ("stall: 20000 events advanced the clock by only 0 s"). With TC on, every contact with a
//! fixed sphere now leaves at least g_n t_c / 2 of outward normal speed.

mod common;

use common::*;
use tamis_core::{Bed, DVec3, Particles};
use tamis_event::{EventConfig, EventEngine, EventKindRecord};

fn sliding_scene(e_pg: f64) -> EventEngine {
    let big = 0.008;
    let small = 0.0008;
    let sigma = big + small;
    let c = DVec3::new(0.02, 0.02, big);
    let mut bed = Bed::new();
    bed.push(c, big, 1);
    let mut parts = Particles::new(false);
    // Touching the grain 30° from its apex, moving tangentially (zero normal speed).
    let th = 30f64.to_radians();
    let n = DVec3::new(th.sin(), 0.0, th.cos());
    let t = DVec3::new(th.cos(), 0.0, -th.sin());
    particle(&mut parts, 0, c + n * sigma, t * 0.05, small);
    let sys = system(0.04, 0.1, materials(0.99, e_pg), bed, parts);
    let observe = exits_below(0.0);
    let stop = stop_at(2.0);
    EventEngine::new(sys, EventConfig::default(), observe, stop).unwrap()
}

#[test]
fn sliding_over_a_grain_advances_the_clock_and_ends() {
    for e_pg in [0.5, 0.84, 1.0] {
        let mut eng = sliding_scene(e_pg);
        let mut last = 0.0;
        let mut contacts = 0u64;
        let mut min_gap = f64::INFINITY;
        while let Some(rec) = eng.step().unwrap_or_else(|e| panic!("e_pg = {e_pg}: {e}")) {
            if let EventKindRecord::ParticleGrain { .. } = rec.kind {
                if contacts > 0 {
                    min_gap = min_gap.min(rec.time - last);
                }
                contacts += 1;
                last = rec.time;
            }
            assert!(contacts < 5_000_000, "e_pg = {e_pg}: no end in sight");
        }
        // Consecutive contacts with the grain are at least ~t_c apart (never zero time).
        assert!(
            contacts >= 1,
            "e_pg = {e_pg}: the particle never touched the grain"
        );
        assert!(
            min_gap >= 0.5e-6 || contacts == 1,
            "e_pg = {e_pg}: gap {min_gap:e}"
        );
        let out = eng.observations();
        out.check_accounting(0).unwrap();
    }
}
