//! Checkpoint and restart for every integrator the engine offers (issue 5, item 6): a frictional
//! scene with rotation, particle–grain and particle–particle contacts, run N steps
//! uninterrupted and N/2 + checkpoint + restore + N/2, must end bit for bit in the same state.

use tamis_broadphase::Method;
use tamis_contact::{CundallStrack, LsdNoAttraction, PairLaw, derive::Targeting};
use tamis_core::{
    Bed, DVec3, Domain, Material, MaterialTable, Observations, PairProps, Particles, System,
};
use tamis_integrate::{Integrator, Scheme, SchemeVisitor, with_scheme};
use tamis_soft::{ClassLaws, Engine, SoftConfig, StopReason};

const D: f64 = 0.016;
const R: f64 = 0.0008;
/// Steps of the uninterrupted run; the checkpoint is taken half-way.
const STEPS: u64 = 2400;

/// A 5 D × 5 D Powell bed two grains deep and `n` particles on a tight lattice reaching into
/// its top, falling at 1 m/s with a spin, so that contacts with the bed and between particles
/// start early.
fn scene(n: usize) -> System {
    let l = 5.0 * D;
    let pk = tamis_packing::generate(
        &tamis_packing::PowellParams::new(300, D, (l, l))
            .with_seed(3)
            .with_max_height(2.0 * D),
    )
    .unwrap();
    let bed: Bed = pk.to_bed(0);
    let top = bed.top().unwrap();
    let domain = Domain::laterally_periodic(l, l, top + 4.0 * D).unwrap();
    let materials = MaterialTable::new(
        vec![Material::glass(), Material::steel()],
        PairProps::smooth(0.9),
    )
    .unwrap();
    let mut p = Particles::new(true);
    let side = (n as f64).cbrt().ceil() as usize + 2;
    let m = Material::steel().sphere_mass(R);
    let mut k = 0;
    'fill: for z in 0..4 * side {
        for y in 0..side {
            for x in 0..side {
                if k == n {
                    break 'fill;
                }
                let c = DVec3::new(
                    0.5 * l + (x as f64 - 0.5 * side as f64) * 2.1 * R + 0.05 * R * (k % 3) as f64,
                    0.5 * l + (y as f64 - 0.5 * side as f64) * 2.1 * R,
                    top - 0.4 * D + z as f64 * 2.1 * R,
                );
                let clear = (0..bed.len())
                    .all(|g| domain.delta(c, bed.pos[g]).length() > bed.radius[g] + R + 0.1e-3);
                if clear {
                    // Alternate speeds so that particles catch up with each other.
                    let v = DVec3::new(0.0, 0.0, -1.0 - 0.5 * (k % 2) as f64);
                    p.push(k as u32, c, v, R, m, 1);
                    if let Some(w) = p.omega.as_mut() {
                        w[k] = DVec3::new(50.0, -30.0 * (k % 5) as f64, 10.0);
                    }
                    k += 1;
                }
            }
        }
    }
    assert_eq!(k, n);
    System {
        domain,
        materials,
        bed,
        particles: p,
        time: 0.0,
    }
}

fn laws() -> ClassLaws<LsdNoAttraction, CundallStrack> {
    let m = Material::steel().sphere_mass(R);
    let law = |k: f64, e: f64, m_ij: f64| {
        PairLaw::new(
            LsdNoAttraction::from_restitution(e, k, m_ij, Targeting::Exact).unwrap(),
            CundallStrack::new(2.0 / 7.0 * k, 0.3).unwrap(),
        )
    };
    ClassLaws {
        pg: law(2e5, 0.84, m),
        pp: law(5e5, 0.99, 0.5 * m),
    }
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
