//! A small percolation scene on a Powell bed (tamis-packing): every particle is accounted for,
//! nothing overlaps, and the run terminates by itself.

mod common;

use common::*;
use tamis_core::{Domain, Material, ObserverConfig, System};
use tamis_event::{EventConfig, EventEngine};
use tamis_packing::blob::bottom_above_bed;
use tamis_packing::{BlobParams, PowellParams, blob, generate};

#[test]
fn small_powell_bed_percolation_accounts_for_everyone() {
    let big_d = 0.016;
    let d = big_d / 10.0;
    let l = 5.0 * big_d;
    let packing =
        generate(&PowellParams::new(10_000, big_d, (l, l)).with_max_height(3.0 * big_d)).unwrap();
    let top = packing.top();
    let bp = BlobParams::new(60, d, (l / 2.0, l / 2.0), bottom_above_bed(top, big_d));
    let bl = blob(&bp).unwrap();
    let (_, hi) = bl.extent();
    let steel = Material::steel();
    let particles = bl.to_particles(0, &steel, 0, false);
    let system = System {
        domain: Domain::laterally_periodic(l, l, hi.z + big_d).unwrap(),
        materials: materials(0.99, 0.84),
        bed: packing.into_bed(1),
        particles,
        time: 0.0,
    };
    let observe = ObserverConfig {
        sample_interval: 0.02,
        passage_z: Some(top - big_d),
        exit_floor_z: 0.0,
    };
    let stop = stop_at(20.0);
    let mut eng = EventEngine::new(system, EventConfig::default(), observe, stop).unwrap();
    let (bed_pos, bed_r) = eng.bed();
    let (bed_pos, bed_r) = (bed_pos.to_vec(), bed_r.to_vec());
    let domain = Domain::laterally_periodic(l, l, 1.0).unwrap();
    let mut worst: f64 = 0.0;
    let mut k = 0u64;
    while eng.step().unwrap().is_some() {
        k += 1;
        // Spot-check overlaps every 97 events (a full check per event is O(N·bed)).
        if k.is_multiple_of(97) {
            let t = eng.time();
            for i in 0..eng.len() {
                if eng.has_exited(i) {
                    continue;
                }
                let (p, _) = eng.state_at(i, t);
                let (r, _) = eng.radius_mass(i);
                for (q, rq) in bed_pos.iter().zip(&bed_r) {
                    let dist = domain.min_image(p - *q).length();
                    worst = worst.max((r + rq - dist) / (2.0 * r));
                }
                for j in i + 1..eng.len() {
                    if eng.has_exited(j) {
                        continue;
                    }
                    let (pj, _) = eng.state_at(j, t);
                    let dist = eng.pair_delta(p, pj).length();
                    worst = worst.max((2.0 * r - dist) / (2.0 * r));
                }
            }
        }
    }
    assert!(worst <= 1e-9, "overlap {worst:e} d");
    let obs = eng.observations();
    obs.check_accounting(eng.active()).unwrap();
    assert_eq!(
        eng.active(),
        0,
        "the run ended by exits and rests, not the cap"
    );
    assert!(obs.exits.len() >= 50, "{} exits", obs.exits.len());
    assert!(obs.first_passage.len() >= obs.exits.len());
    assert!(!obs.samples.is_empty());
    // Exit times are ordered and after the free-fall time to the floor.
    let t_ff = (2.0 * top / 9.81f64).sqrt();
    assert!(obs.exits.windows(2).all(|w| w[0].time <= w[1].time));
    assert!(obs.exits[0].time > t_ff, "{} vs {t_ff}", obs.exits[0].time);
}
