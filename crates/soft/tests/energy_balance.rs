//! The energy balance E_kin + E_pot + E_el,n + E_el,t + D_n + D_t = E(0) on small scenes: an
//! elastic frictionless run conserves the mechanical part alone; a damped, frictional run
//! closes only with the dissipated terms; the bookkeeping never changes the trajectory, does
//! not depend on the thread count and survives a checkpoint; a head-on impact dissipates
//! (1 − e²) of its kinetic energy; contact counts match a brute-force count.

use tamis_broadphase::Method;
use tamis_contact::{
    CundallStrack, Frictionless, Lsd, LsdNoAttraction, PairLaw, TangentialLaw, derive::Targeting,
};
use tamis_core::{Bed, DVec3, Domain, Material, MaterialTable, PairProps, Particles, System};
use tamis_integrate::{FullStep, Gear, HalfStep, Integrator, Stormer, VelocityVerlet};
use tamis_soft::{ClassLaws, Energy, Engine, SoftConfig};

mod common;
use common::{D, Lattice, R, friction_laws, lattice_scene, mass};

/// The loose lattice (spacing 2.4 r) falling at 1 m/s, spinning with rotation.
fn scene(n: usize, rotation: bool) -> System {
    let lat = Lattice {
        spacing_over_r: 2.4,
        clearance: 0.2e-3,
        velocity: |k| DVec3::new(0.1 * (k % 5) as f64 - 0.2, 0.0, -1.0),
        spin: |k| DVec3::new(0.0, 50.0 * (k % 3) as f64, 0.0),
    };
    lattice_scene(n, rotation, &lat)
}

fn cfg(threads: usize, track: bool) -> SoftConfig {
    let mut c = SoftConfig::new(1.5e-7, 0.25 * 2.0 * R);
    c.threads = threads;
    c.observers.sample_interval = 1e-4;
    c.track_dissipation = track;
    c
}

fn bits(v: &[DVec3]) -> Vec<u64> {
    v.iter()
        .flat_map(|p| p.to_array().map(f64::to_bits))
        .collect()
}

fn energy_bits(e: &Energy) -> [u64; 7] {
    [
        e.kinetic,
        e.potential,
        e.elastic,
        e.elastic_tangential,
        e.dissipated_normal,
        e.dissipated_tangential,
        e.exited,
    ]
    .map(f64::to_bits)
}

/// Worst |E(t) − E(0)| over a run of `steps` steps (or until the first exit), for the total
/// with and without the dissipated terms, and the energy at the end.
struct Drift {
    with_dissipation: f64,
    mechanical_only: f64,
    end: Energy,
    steps: u64,
}

fn drift<N: tamis_contact::NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool>(
    e: &mut Engine<N, T, I, PP>,
    steps: u64,
) -> Drift {
    let e0 = e.energy();
    let (mut with, mut mech) = (0.0_f64, 0.0_f64);
    let mut done = 0;
    for _ in 0..steps {
        e.step().unwrap();
        if !e.observations().exits.is_empty() {
            break;
        }
        done += 1;
        let now = e.energy();
        with = with.max((now.total() - e0.total()).abs());
        mech = mech.max((now.mechanical() - e0.total()).abs());
    }
    Drift {
        with_dissipation: with,
        mechanical_only: mech,
        end: e.energy(),
        steps: done,
    }
}

#[test]
fn an_elastic_frictionless_fall_conserves_kinetic_potential_and_elastic_energy() {
    // e = 1, μ = 0: the printed LSD is a pure spring, nothing dissipates.
    let m = mass();
    let law = |k: f64, m_ij: f64| {
        PairLaw::frictionless(Lsd::from_restitution(1.0, k, m_ij, Targeting::Exact).unwrap())
    };
    let laws = ClassLaws::<Lsd, Frictionless> {
        pg: law(2e5, m),
        pp: law(5e5, 0.5 * m),
    };
    type E = Engine<Lsd, Frictionless, VelocityVerlet<FullStep, false>, true>;
    // Velocity Verlet's energy error is O((ω dt)²) per contact: dt = 3e-8 s is t_c/960 against
    // a grain, t_c/430 between particles (at the scenes' 1.5e-7 s the worst drift is 2.2e-5).
    let mut c = cfg(1, true);
    c.dt = 3e-8;
    let mut e = E::new(
        scene(40, false),
        laws,
        VelocityVerlet::<FullStep, false>::new(),
        Method::DEFAULT,
        c,
    )
    .unwrap();
    let e0 = e.energy().total();
    let d = drift(&mut e, 750_000);
    let s = e.stats();
    let rel = d.with_dissipation / e0.abs();
    eprintln!(
        "elastic: worst |E - E0| / |E0| = {rel:e} over {} steps, {} + {} contact-steps",
        d.steps, s.pg_contacts, s.pp_contacts
    );
    // Many contacts of both classes (t_c is about 190 steps against a grain, 90 between
    // particles), or the test means nothing.
    assert!(s.pg_contacts > 10_000, "{s:?}");
    assert!(s.pp_contacts > 5_000, "{s:?}");
    assert!(rel < 1e-6, "relative drift {rel:e}");
    // Nothing dissipates with e = 1 (a dashpot of ν = 0), and there are no springs.
    assert_eq!(d.end.dissipated_normal, 0.0);
    assert_eq!(d.end.dissipated_tangential, 0.0);
    assert_eq!(d.end.elastic_tangential, 0.0);
}

type FrictionEngine<I> = Engine<LsdNoAttraction, CundallStrack, I, true>;

fn friction_engine<I: Integrator>(
    integ: I,
    n: usize,
    threads: usize,
    track: bool,
) -> FrictionEngine<I> {
    Engine::new(
        scene(n, true),
        friction_laws(),
        integ,
        Method::DEFAULT,
        cfg(threads, track),
    )
    .unwrap()
}

#[test]
fn a_damped_frictional_fall_closes_the_balance_only_with_the_dissipated_terms() {
    // e_pg = 0.84, e_pp = 0.99, μ = 0.3 with Cundall–Strack springs: all four terms at work.
    let mut e = friction_engine(VelocityVerlet::<FullStep, true>::new(), 60, 1, true);
    let d = drift(&mut e, 150_000);
    let end = d.end;
    let dissipated = end.dissipated_normal + end.dissipated_tangential;
    eprintln!(
        "vv-full: D_n = {:e} J, D_t = {:e} J; worst |E - E0| / D = {:e} with the dissipated \
         terms, {:e} without, over {} steps",
        end.dissipated_normal,
        end.dissipated_tangential,
        d.with_dissipation / dissipated,
        d.mechanical_only / dissipated,
        d.steps
    );
    assert!(end.dissipated_normal > 0.0 && end.dissipated_tangential > 0.0);
    // Springs were loaded at some point (the last state may have few contacts).
    assert!(e.stats().pg_contacts > 20_000, "{:?}", e.stats());
    assert!(
        d.with_dissipation < 2e-3 * dissipated,
        "the balance misses by {:e} J of {dissipated:e} J dissipated",
        d.with_dissipation
    );
    // Dropping the dissipated terms leaves the balance open by about all of them.
    assert!(
        d.mechanical_only > 0.5 * dissipated,
        "{:e} vs {dissipated:e}",
        d.mechanical_only
    );
}

#[test]
fn the_balance_closes_through_exits_with_what_they_carry_away() {
    // Frictionless, damped grains through the two-grain bed: every one of them gets out
    // (tests/engine.rs, tracer mode), taking its energy along.
    let m = mass();
    let law = |k: f64, e: f64, m_ij: f64| {
        PairLaw::frictionless(
            LsdNoAttraction::from_restitution(e, k, m_ij, Targeting::Exact).unwrap(),
        )
    };
    let laws = ClassLaws::<LsdNoAttraction, Frictionless> {
        pg: law(2e5, 0.84, m),
        pp: law(5e5, 0.99, 0.5 * m),
    };
    let mut c = cfg(1, true);
    c.stop.time_cap = 1.0;
    type E = Engine<LsdNoAttraction, Frictionless, VelocityVerlet<FullStep, false>, true>;
    let mut e = E::new(
        scene(30, false),
        laws,
        VelocityVerlet::<FullStep, false>::new(),
        Method::DEFAULT,
        c,
    )
    .unwrap();
    let e0 = e.energy();
    let mut worst = 0.0_f64;
    while e.stop_reason().is_none() {
        e.run_steps(1_000).unwrap();
        worst = worst.max((e.energy().total() - e0.total()).abs());
    }
    let end = e.energy();
    let exits = e.observations().exits.len();
    eprintln!(
        "exits: {exits} exits, E_exited = {:e} J, D_n = {:e} J, worst |E - E0| / D_n = {:e}",
        end.exited,
        end.dissipated_normal,
        worst / end.dissipated_normal
    );
    assert!(exits > 10, "{exits}");
    assert!(end.exited != 0.0);
    assert!(worst < 1e-3 * end.dissipated_normal, "{worst:e} J");
    // Without the exits' share the balance is open by it.
    assert!((end.total() - end.exited - e0.total()).abs() > 1e3 * worst);
}

/// Worst residual of the damped frictional fall with integrator `I`, over D_n + D_t, with and
/// without the dissipated terms.
fn damped_residual<I: Integrator>(integ: I) -> (f64, f64) {
    let mut e = friction_engine(integ, 60, 1, true);
    let d = drift(&mut e, 150_000);
    let dissipated = d.end.dissipated_normal + d.end.dissipated_tangential;
    (
        d.with_dissipation / dissipated,
        d.mechanical_only / dissipated,
    )
}

#[test]
fn every_integrator_closes_the_balance_to_its_order() {
    // The half-step velocity lags by dt/2, so the one-point quadrature of the dissipated power
    // misses by O(dt/t_c) of it; the other estimates are O(dt²).
    for (name, (with, without), bound) in [
        (
            "vv-half",
            damped_residual(VelocityVerlet::<HalfStep, true>::new()),
            2e-2,
        ),
        ("stormer", damped_residual(Stormer::<true>::new()), 2e-3),
        ("gear4", damped_residual(Gear::<4, true>::new()), 2e-3),
    ] {
        eprintln!(
            "{name}: worst |E - E0| / D = {with:e} with the dissipated terms, {without:e} without"
        );
        assert!(with < bound, "{name}: {with:e}");
        assert!(without > 0.5, "{name}: {without:e}");
    }
}

#[test]
fn tracking_dissipation_does_not_change_the_trajectory() {
    let mut a = friction_engine(VelocityVerlet::<HalfStep, true>::new(), 60, 1, false);
    let mut b = friction_engine(VelocityVerlet::<HalfStep, true>::new(), 60, 1, true);
    a.run_steps(40_000).unwrap();
    b.run_steps(40_000).unwrap();
    assert!(a.stats().pg_contacts > 1_000);
    assert_eq!(bits(a.positions()), bits(b.positions()));
    assert_eq!(bits(a.velocities()), bits(b.velocities()));
    assert_eq!(bits(a.omegas()), bits(b.omegas()));
    assert_eq!(a.observations(), b.observations());
    // Off: nothing accumulated; on: something.
    assert_eq!(a.energy().dissipated_normal, 0.0);
    assert!(b.energy().dissipated_normal > 0.0);
}

#[test]
fn one_and_two_threads_give_identical_accumulators() {
    // More particles than one force chunk, so two threads really split the work.
    let mut a = friction_engine(VelocityVerlet::<HalfStep, true>::new(), 600, 1, true);
    let mut b = friction_engine(VelocityVerlet::<HalfStep, true>::new(), 600, 2, true);
    a.run_steps(4_000).unwrap();
    b.run_steps(4_000).unwrap();
    assert!(a.stats().pp_contacts > 100, "{:?}", a.stats());
    let (ea, eb) = (a.energy(), b.energy());
    assert!(ea.dissipated_normal > 0.0 && ea.dissipated_tangential > 0.0);
    assert_eq!(energy_bits(&ea), energy_bits(&eb));
    assert_eq!(bits(a.positions()), bits(b.positions()));
}

#[test]
fn a_restored_run_continues_the_accumulators_bit_for_bit() {
    let mut a = friction_engine(VelocityVerlet::<HalfStep, true>::new(), 60, 1, true);
    a.run_steps(20_000).unwrap();
    let at_checkpoint = a.energy();
    assert!(at_checkpoint.dissipated_tangential > 0.0);
    let bytes = a.checkpoint().unwrap();
    a.run_steps(20_000).unwrap();
    let mut b = FrictionEngine::restore(
        &bytes,
        friction_laws(),
        VelocityVerlet::<HalfStep, true>::new(),
        Method::DEFAULT,
    )
    .unwrap();
    assert_eq!(energy_bits(&b.energy()), energy_bits(&at_checkpoint));
    b.run_steps(20_000).unwrap();
    assert!(a.energy().dissipated_normal > at_checkpoint.dissipated_normal);
    assert_eq!(energy_bits(&a.energy()), energy_bits(&b.energy()));
    assert_eq!(bits(a.positions()), bits(b.positions()));
}

/// One particle and one fixed grain, no gravity, the particle `gap` above the grain moving
/// straight at it with speed `v`.
fn head_on(v: f64, gap: f64) -> System {
    let l = 3.0 * D;
    let domain = Domain::laterally_periodic(l, l, 4.0 * D).unwrap();
    let materials = MaterialTable::new(
        vec![Material::glass(), Material::steel()],
        PairProps::smooth(0.9),
    )
    .unwrap();
    let mut bed = Bed::new();
    let c = DVec3::new(0.5 * l, 0.5 * l, D);
    bed.push(c, 0.5 * D, 0);
    let mut particles = Particles::new(true);
    particles.push(
        0,
        c + DVec3::Z * (0.5 * D + R + gap),
        DVec3::new(0.0, 0.0, -v),
        R,
        mass(),
        1,
    );
    System {
        domain,
        materials,
        bed,
        particles,
        time: 0.0,
    }
}

/// Runs a head-on impact on a fixed grain at `v` with restitution `e` through normal law `N`,
/// returns (kinetic energy before, energy after the rebound).
fn impact<N: tamis_contact::NormalLaw>(normal: N, v: f64) -> (f64, Energy) {
    let mut c = cfg(1, true);
    c.gravity = DVec3::ZERO;
    c.dt = 1e-8;
    let law = PairLaw::frictionless(normal);
    type Vv = VelocityVerlet<FullStep, false>;
    let mut e = Engine::<N, Frictionless, Vv, false>::new(
        head_on(v, 1e-5),
        ClassLaws { pg: law, pp: law },
        Vv::new(),
        Method::DEFAULT,
        c,
    )
    .unwrap();
    let k0 = e.energy().kinetic;
    // Well past the contact (t_c ≈ 29 µs): 1e-5 m at v, t_c, and as far back out.
    let steps = ((2.0 * 1e-5 / v + 40e-6) / c.dt) as u64;
    e.run_steps(steps).unwrap();
    assert!(e.velocities()[0].z > 0.0, "rebounded");
    assert_eq!(e.contact_counts(), vec![0], "out of contact");
    (k0, e.energy())
}

#[test]
fn a_head_on_impact_dissipates_one_minus_e_squared_of_its_kinetic_energy() {
    let m = mass();
    for e_n in [0.5, 0.84] {
        let v = 0.5;
        // The clamped law (3.33) with damping that realises e_n exactly, and the printed law
        // (3.27) with its own damping (3.44), whose attractive end the bookkeeping also sees.
        let clamped = LsdNoAttraction::from_restitution(e_n, 2e5, m, Targeting::Exact).unwrap();
        let printed = Lsd::from_restitution(e_n, 2e5, m, Targeting::Exact).unwrap();
        for (name, (k0, end)) in [
            ("(3.33)", impact(clamped, v)),
            ("(3.27)", impact(printed, v)),
        ] {
            let want = (1.0 - e_n * e_n) * k0;
            let got = end.dissipated_normal;
            let e_real = (end.kinetic / k0).sqrt();
            eprintln!(
                "{name} e = {e_n}: D_n / (1 - e^2) K0 - 1 = {:e}; realised e = {e_real}, balance \
                 residual (K + D_n - K0) / K0 = {:e}",
                got / want - 1.0,
                (end.total() - k0) / k0
            );
            // The integrator realises e only to O(dt/t_c) (the dashpot's force jumps at first
            // touch, somewhere inside a step; dt = t_c/2900 here), so D_n meets the nominal
            // (1 − e²) K0 to that order ...
            assert!(
                (got / want - 1.0).abs() < 1e-3,
                "{name}: {got:e} vs {want:e}"
            );
            // ... and the realised one, K0 − K_after, far closer: the balance.
            assert!((end.total() - k0).abs() < 2e-6 * k0, "{name}: {end:?}");
            assert_eq!(end.dissipated_tangential, 0.0);
        }
    }
}

#[test]
fn the_balance_check_fails_on_a_wrong_restitution() {
    // The closed-form check above can fail: a law set for e = 0.84 does not dissipate the
    // (1 − e²) of e = 0.8.
    let m = mass();
    let law = LsdNoAttraction::from_restitution(0.84, 2e5, m, Targeting::Exact).unwrap();
    let (k0, end) = impact(law, 0.5);
    let wrong = (1.0 - 0.8 * 0.8) * k0;
    assert!((end.dissipated_normal / wrong - 1.0).abs() > 1e-2);
}

/// Brute-force coordination: every particle against every bed grain (minimum image) and every
/// other particle.
fn brute_counts<N: tamis_contact::NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool>(
    e: &Engine<N, T, I, PP>,
    system: &System,
) -> Vec<u32> {
    let (p, r) = (e.positions(), e.radii());
    let dom = &system.domain;
    let bed = &system.bed;
    (0..p.len())
        .map(|i| {
            let grains = (0..bed.len())
                .filter(|&k| dom.min_image(p[i] - bed.pos[k]).length() < r[i] + bed.radius[k])
                .count();
            let others = (0..p.len())
                .filter(|&j| j != i && dom.min_image(p[i] - p[j]).length() < r[i] + r[j])
                .count();
            (grains + others) as u32
        })
        .collect()
}

#[test]
fn contact_counts_match_a_brute_force_count() {
    // A dense lattice (spacing 2.1 r) so that particles touch each other as well as grains.
    let lat = Lattice {
        spacing_over_r: 2.1,
        clearance: 0.0,
        velocity: |_| DVec3::new(0.0, 0.0, -1.0),
        spin: |_| DVec3::ZERO,
    };
    let system = lattice_scene(300, true, &lat);
    let mut e = FrictionEngine::new(
        system.clone(),
        friction_laws(),
        VelocityVerlet::<HalfStep, true>::new(),
        Method::DEFAULT,
        cfg(1, false),
    )
    .unwrap();
    let mut checked = (0, 0);
    for _ in 0..20 {
        e.run_steps(1_000).unwrap();
        let counts = e.contact_counts();
        assert_eq!(counts.len(), e.ids().len());
        assert_eq!(e.radii().len(), e.ids().len());
        assert_eq!(counts, brute_counts(&e, &system));
        checked.0 += counts.iter().filter(|&&c| c > 0).count();
        checked.1 += counts.iter().map(|&c| c as usize).sum::<usize>();
        if !e.observations().exits.is_empty() {
            // After an exit the lists are stale until the next step: the brute-force path.
            assert_eq!(e.contact_counts(), brute_counts(&e, &system));
        }
    }
    assert!(checked.0 > 100 && checked.1 > checked.0, "{checked:?}");
}

#[test]
fn a_wrong_count_is_caught() {
    // The comparison above can fail: dropping the particle–particle contacts changes the
    // counts of a dense lattice.
    let lat = Lattice {
        spacing_over_r: 1.99,
        clearance: 0.0,
        velocity: |_| DVec3::ZERO,
        spin: |_| DVec3::ZERO,
    };
    let system = lattice_scene(50, true, &lat);
    let e = Engine::<LsdNoAttraction, CundallStrack, VelocityVerlet<HalfStep, true>, false>::new(
        system.clone(),
        friction_laws(),
        VelocityVerlet::<HalfStep, true>::new(),
        Method::DEFAULT,
        cfg(1, false),
    )
    .unwrap();
    assert_ne!(e.contact_counts(), brute_counts(&e, &system));
}
