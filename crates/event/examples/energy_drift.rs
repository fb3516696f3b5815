//! Energy drift of the engine with e = 1 over 1e6 events (the property test runs a CI-sized
//! version): a random closed scene of particles, fixed spheres and a reflecting plane.
//!
//! `cargo run --release -p tamis-event --example energy_drift -- [events] [particles]`

use tamis_core::{ObserverConfig, StopRule};
use tamis_event::scenes::RandomBox;
use tamis_event::{EventConfig, EventEngine, Plane};

fn main() {
    let events: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let n: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1000);
    let sys = RandomBox {
        seed: 11,
        side: 0.04,
        height: 0.06,
        grains: 12,
        grain_radius: 0.004,
        grain_z: 0.005..0.02,
        particles: n,
        radius: 5e-4,
        particle_z: 0.002..0.04,
        speed: 0.5,
        restitution_pp: 1.0,
        restitution_pg: 1.0,
    }
    .system()
    .unwrap();
    let cfg = EventConfig {
        t_c: 0.0,
        rest: None,
        plane: Some(Plane {
            z: 0.001,
            material: 1,
        }),
        // Large cells: most events are then collisions rather than crossings.
        cell_size: Some(0.004),
        ..EventConfig::default()
    };
    let observe = ObserverConfig {
        exit_floor_z: -1.0,
        ..ObserverConfig::none()
    };
    let stop = StopRule {
        time_cap: 1e6,
        ..StopRule::default()
    };
    let mut eng = EventEngine::new(sys, cfg, observe, stop).unwrap();
    let e0 = eng.mechanical_energy();
    let mut prev = e0;
    let mut worst: f64 = 0.0;
    let check_every = 1u64.max(events / 100_000);
    let mut k = 0u64;
    while k < events {
        let Some(_) = eng.step().unwrap() else { break };
        k += 1;
        if k.is_multiple_of(check_every) {
            let e = eng.mechanical_energy();
            worst = worst.max(((e - prev) / e0).abs() / check_every as f64);
            prev = e;
        }
    }
    let e1 = eng.mechanical_energy();
    let mix = eng.event_mix();
    println!(
        "{k} events ({} collisions), {n} particles, simulated {:.3} s: total relative drift {:.2e}, \
         worst mean drift per event over {check_every}-event blocks {:.2e}, total/events {:.2e}",
        mix.collisions(),
        eng.time(),
        (e1 - e0) / e0,
        worst,
        ((e1 - e0) / e0).abs() / k as f64
    );
}
