//! Cost of the dissipation bookkeeping: steps of a frictional scene (600 particles in and
//! above a small bed, every contact with a Cundall–Strack spring) with
//! `SoftConfig::track_dissipation` off and on. Off must cost what the engine cost before the
//! option existed (the loop is a compile-time variant chosen once per step). Each iteration
//! runs the same 200 steps from the same checkpoint.
//!
//! `cargo bench -p tamis-soft --bench dissipation`. For the cost before the option existed,
//! run the `off` case on the sources of before it (drop the `track_dissipation` line).
//! Measured on a shared 2-core machine: off 4.48 ms, on 4.79 ms (+7 %), before 4.53 ms per
//! 200 steps.

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use tamis_broadphase::Method;
use tamis_integrate::{HalfStep, VelocityVerlet};
use tamis_soft::{Engine, SoftConfig};

#[path = "../tests/common/mod.rs"]
mod common;
use common::{Lattice, R, friction_laws, lattice_scene};

type E = Engine<
    tamis_contact::LsdNoAttraction,
    tamis_contact::CundallStrack,
    VelocityVerlet<HalfStep, true>,
    true,
>;

/// A checkpoint of the scene once most particles are in the bed and touch something.
fn warmed_up(track: bool) -> Vec<u8> {
    let lat = Lattice {
        spacing_over_r: 2.2,
        clearance: 0.1e-3,
        velocity: |_| tamis_core::DVec3::new(0.0, 0.0, -1.0),
        spin: |_| tamis_core::DVec3::ZERO,
    };
    let mut c = SoftConfig::new(1.5e-7, 0.25 * 2.0 * R);
    c.track_dissipation = track;
    let mut e = E::new(
        lattice_scene(600, true, &lat),
        friction_laws(),
        VelocityVerlet::<HalfStep, true>::new(),
        Method::DEFAULT,
        c,
    )
    .unwrap();
    e.run_steps(20_000).unwrap();
    e.checkpoint().unwrap()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("dissipation");
    g.sample_size(30);
    for (name, track) in [("off", false), ("on", true)] {
        let bytes = warmed_up(track);
        // Every iteration: the same 200 steps from the same state.
        g.bench_function(name, |b| {
            b.iter_batched(
                || {
                    E::restore(
                        &bytes,
                        friction_laws(),
                        VelocityVerlet::<HalfStep, true>::new(),
                        Method::DEFAULT,
                    )
                    .unwrap()
                },
                |mut e| e.run_steps(200).unwrap(),
                BatchSize::PerIteration,
            )
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
