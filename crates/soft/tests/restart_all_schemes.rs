//! Checkpoint and restart for every integrator the engine offers: a frictional
//! scene with rotation, particle–grain and particle–particle contacts, run N steps
//! uninterrupted and N/2 + checkpoint + restore + N/2, must end bit for bit in the same state.

use tamis_broadphase::Method;
use tamis_contact::{CundallStrack, LsdNoAttraction};
use tamis_core::{DVec3, Observations, System};
use tamis_integrate::{Integrator, Scheme, SchemeVisitor, with_scheme};
use tamis_soft::{Engine, SoftConfig, StopReason};

mod common;
use common::{D, Lattice, R, friction_laws as laws, lattice_scene};

/// Steps of the uninterrupted run; the checkpoint is taken half-way.
const STEPS: u64 = 2400;

/// `n` particles on a tight lattice (spacing 2.1 r) reaching into the bed's top, falling at 1
/// or 1.5 m/s with a spin, so that contacts with the bed and between particles start early.
fn scene(n: usize) -> System {
    let lat = Lattice {
        spacing_over_r: 2.1,
        clearance: 0.1e-3,
        velocity: |k| DVec3::new(0.0, 0.0, -1.0 - 0.5 * (k % 2) as f64),
        spin: |k| DVec3::new(50.0, -30.0 * (k % 5) as f64, 10.0),
    };
    lattice_scene(n, true, &lat)
}

fn cfg() -> SoftConfig {
    // dt = 5e-7 s ≈ t_c/60 of the stiffer pair.
    let mut c = SoftConfig::new(5e-7, 0.25 * 2.0 * R);
    c.observers.sample_interval = 1e-4;
    c.observers.passage_z = Some(D);
    c
}

type E<I> = Engine<LsdNoAttraction, CundallStrack, I, true>;

/// Everything compared bit for bit at the end of a run.
#[derive(Debug, PartialEq)]
struct Final {
    ids: Vec<u32>,
    bits: Vec<u64>,
    energy: [u64; 3],
    steps: u64,
    pg_contacts: u64,
    pp_contacts: u64,
    obs: Observations,
}

fn finish<I: Integrator>(e: E<I>) -> Final {
    let energy = e.energy();
    let energy = [energy.kinetic, energy.potential, energy.elastic].map(f64::to_bits);
    let out = e.finish(StopReason::StepBudget).unwrap();
    let p = &out.system.particles;
    let omega = p.omega.as_ref().expect("rotation is on");
    assert!(omega.iter().any(|w| *w != DVec3::ZERO));
    let bits = [&p.pos, &p.vel, omega]
        .into_iter()
        .flat_map(|c| c.iter().flat_map(|v| v.to_array().map(f64::to_bits)))
        .collect();
    Final {
        ids: p.id.clone(),
        bits,
        energy,
        steps: out.stats.steps,
        pg_contacts: out.stats.pg_contacts,
        pp_contacts: out.stats.pp_contacts,
        obs: out.observations,
    }
}

struct Check;

impl SchemeVisitor for Check {
    type Output = ();

    fn visit<I: Integrator>(self, fresh: I) {
        let mut a = E::new(scene(200), laws(), fresh.clone(), Method::DEFAULT, cfg()).unwrap();
        // A checkpoint before the first step (Störmer's start-up not yet done) and one half-way.
        let at_start = a.checkpoint().unwrap();
        a.run_steps(STEPS / 2).unwrap();
        let half_way = a.checkpoint().unwrap();
        a.run_steps(STEPS / 2).unwrap();
        let a = finish(a);
        // The run must have exercised both contact classes with tangential history.
        assert!(a.pg_contacts > 1000, "{}: {a:?}", I::NAME);
        assert!(a.pp_contacts > 100, "{}: {a:?}", I::NAME);
        assert!(!a.obs.samples.is_empty());

        for (bytes, steps) in [(half_way, STEPS / 2), (at_start, STEPS)] {
            let mut b = E::restore(&bytes, laws(), fresh.clone(), Method::DEFAULT).unwrap();
            b.run_steps(steps).unwrap();
            assert_eq!(
                a,
                finish(b),
                "{}: restart after {} steps differs",
                I::NAME,
                STEPS - steps
            );
        }
    }
}

#[test]
fn every_scheme_restarts_bit_for_bit() {
    for s in Scheme::ALL {
        with_scheme::<true, _>(s, Check);
    }
}

#[test]
fn a_checkpoint_of_another_scheme_is_refused() {
    let e = E::new(
        scene(20),
        laws(),
        tamis_integrate::Gear::<4, true>::new(),
        Method::DEFAULT,
        cfg(),
    )
    .unwrap();
    let bytes = e.checkpoint().unwrap();
    let err = E::restore(
        &bytes,
        laws(),
        tamis_integrate::Gear::<5, true>::new(),
        Method::DEFAULT,
    )
    .err()
    .unwrap()
    .to_string();
    assert!(err.contains("gear4") && err.contains("gear5"), "{err}");
}
