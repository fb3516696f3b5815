//! Engine scenarios on small scenes: restart = uninterrupted run bit for bit, 1 thread = 2
//! threads, tracer mode, accounting, errors naming the particle.

use tamis_broadphase::Method;
use tamis_contact::{
    ContactHistory, CundallStrack, Frictionless, LsdNoAttraction, PairLaw, derive::Targeting,
};
use tamis_core::{Bed, DVec3, Domain, Material, MaterialTable, PairProps, Particles, System};
use tamis_integrate::{HalfStep, VelocityVerlet};
use tamis_soft::{ClassLaws, Engine, SoftConfig, StopReason};

mod common;
use common::{D, Lattice, R, friction_laws, lattice_scene, mass};

/// The loose lattice (spacing 2.4 r) falling at 1 m/s.
fn scene(n: usize, rotation: bool) -> System {
    let lat = Lattice {
        spacing_over_r: 2.4,
        clearance: 0.2e-3,
        velocity: |_| DVec3::new(0.0, 0.0, -1.0),
        spin: |_| DVec3::ZERO,
    };
    lattice_scene(n, rotation, &lat)
}

fn cfg(threads: usize) -> SoftConfig {
    let mut c = SoftConfig::new(1.5e-7, 0.25 * 2.0 * R);
    c.threads = threads;
    c.observers.sample_interval = 1e-4;
    c.observers.passage_z = Some(D);
    c
}

type FrictionEngine = Engine<LsdNoAttraction, CundallStrack, VelocityVerlet<HalfStep, true>, true>;

fn friction_engine(n: usize, threads: usize) -> FrictionEngine {
    Engine::new(
        scene(n, true),
        friction_laws(),
        VelocityVerlet::<HalfStep, true>::new(),
        Method::DEFAULT,
        cfg(threads),
    )
    .unwrap()
}

fn same_state(a: &FrictionEngine, b: &FrictionEngine) {
    assert_eq!(a.ids(), b.ids());
    let bits = |v: &[DVec3]| {
        v.iter()
            .flat_map(|p| p.to_array().map(f64::to_bits))
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(a.positions()), bits(b.positions()));
    assert_eq!(bits(a.velocities()), bits(b.velocities()));
    assert_eq!(a.observations(), b.observations());
    assert_eq!(a.steps(), b.steps());
}

#[test]
fn restart_reproduces_the_uninterrupted_run_bit_for_bit() {
    let mut a = friction_engine(600, 1);
    let t0 = std::time::Instant::now();
    a.run_steps(4000).unwrap();
    let elapsed = t0.elapsed().as_secs_f64();
    // The phase times add up to the stepping loop's wall time (measured at every step, split
    // on sampled steps): within the call's own, and most of it.
    let wall = a.stats().wall();
    assert!(
        wall <= elapsed && wall > 0.5 * elapsed,
        "{wall} s of {elapsed} s"
    );
    assert!(
        a.stats().t_forces > 0.0 && a.stats().t_lists > 0.0,
        "{:?}",
        a.stats()
    );
    let resorts_at_checkpoint = a.stats().resorts;
    let bytes = a.checkpoint().unwrap();
    a.run_steps(6000).unwrap();
    let mut b = FrictionEngine::restore(
        &bytes,
        friction_laws(),
        VelocityVerlet::<HalfStep, true>::new(),
        Method::DEFAULT,
    )
    .unwrap();
    b.run_steps(6000).unwrap();
    // The run must have exercised contacts with tangential history, so the test means something.
    assert!(a.stats().pg_contacts > 1000, "{:?}", a.stats());
    assert!(a.stats().pp_contacts > 100, "{:?}", a.stats());
    // ... and re-sorts of the particles on both sides of the checkpoint.
    assert!(a.stats().resorts > resorts_at_checkpoint, "{:?}", a.stats());
    same_state(&a, &b);
    // A checkpoint of another engine type is refused with a message naming both.
    let e =
        Engine::<LsdNoAttraction, CundallStrack, VelocityVerlet<HalfStep, true>, false>::restore(
            &bytes,
            friction_laws(),
            VelocityVerlet::<HalfStep, true>::new(),
            Method::DEFAULT,
        )
        .err()
        .unwrap();
    assert!(e.to_string().contains("particle contacts true"), "{e}");
}

#[test]
fn one_and_two_threads_give_identical_results() {
    // More particles than one force chunk, so two threads really split the work.
    let mut a = friction_engine(700, 1);
    let mut b = friction_engine(700, 2);
    a.run_steps(12000).unwrap();
    b.run_steps(12000).unwrap();
    assert!(a.stats().pp_contacts > 0 && a.stats().pg_contacts > 0);
    same_state(&a, &b);
}

#[test]
fn tracer_mode_has_no_particle_contacts_and_accounts_for_everyone() {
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
    let mut c = cfg(1);
    c.dt = 1e-6;
    c.stop.time_cap = 3.0;
    c.stop.rest_time = 0.2;
    let e = Engine::<LsdNoAttraction, Frictionless, VelocityVerlet<HalfStep, false>, false>::new(
        scene(60, false),
        laws,
        VelocityVerlet::<HalfStep, false>::new(),
        Method::DEFAULT,
        c,
    )
    .unwrap();
    let out = e.run().unwrap();
    assert_eq!(out.stats.pp_contacts, 0);
    assert!(out.stats.pg_contacts > 0);
    let o = &out.observations;
    assert_eq!(o.released, 60);
    // Frictionless grains through a two-grain bed at D/d = 10 all get out.
    assert_eq!(
        out.stop,
        StopReason::AllExited,
        "{} exited, left: {:?}",
        o.exits.len(),
        out.system.particles.pos
    );
    assert_eq!(o.exits.len(), 60);
    o.check_accounting(0).unwrap();
    // Everyone crossed the passage plane before exiting, and exits happen at z - r <= 0.
    assert_eq!(o.first_passage.len(), 60);
    for ex in &o.exits {
        let p = o.first_passage.iter().find(|p| p.id == ex.id).unwrap();
        assert!(p.time <= ex.time);
    }
    assert!(out.stats.max_overlap_ratio > 0.0 && out.stats.max_overlap_ratio < 0.02);
    let _ = ContactHistory::<LsdNoAttraction, Frictionless>::default();
}

#[test]
fn a_grain_thrown_above_the_top_keeps_flying_comes_back_and_exits() {
    let mut s = scene(5, true);
    let top = s.domain.hi().z;
    // 2 m/s up from just above the bed: it climbs about 0.2 m, far above the box top.
    s.particles.vel[3] = DVec3::new(0.0, 0.0, 2.0);
    let mut e = FrictionEngine::new(
        s,
        friction_laws(),
        VelocityVerlet::<HalfStep, true>::new(),
        Method::DEFAULT,
        cfg(1),
    )
    .unwrap();
    let mut highest = f64::NEG_INFINITY;
    while e.stop_reason().is_none() {
        e.run_steps(10_000).unwrap();
        if let Some(k) = e.ids().iter().position(|&id| id == 3) {
            highest = highest.max(e.positions()[k].z);
        }
    }
    assert!(highest > top + 0.1, "highest {highest} m, top {top} m");
    assert!(e.stats().above_top > 0);
    let stop = e.stop_reason().unwrap();
    let out = e.finish(stop).unwrap();
    let exit = out.observations.exits.iter().find(|x| x.id == 3);
    // Up and down again takes 2 v / g ≈ 0.41 s before it even reaches the bed.
    assert!(exit.is_some_and(|x| x.time > 0.4), "{exit:?}");
    assert_eq!(
        out.observations.exits.len() + out.observations.trapped.len(),
        5
    );
}

#[test]
fn a_state_that_starts_in_contact_feels_its_contact_force_from_the_first_half_kick() {
    // A particle at rest pressed 1 µm into a grain: the first half-kick must carry k δ / m,
    // as LAMMPS and LIGGGHTS compute forces at set-up (seen against LIGGGHTS in
    // `tamis::peers::two_body`, case `pg_preloaded`).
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
    let delta = 1e-6;
    let mut particles = Particles::new(true);
    let p0 = c + DVec3::Z * (0.5 * D + R - delta);
    particles.push(0, p0, DVec3::ZERO, R, mass(), 1);
    let system = System {
        domain,
        materials,
        bed,
        particles,
        time: 0.0,
    };
    let c = cfg(1);
    let mut e = FrictionEngine::new(
        system,
        friction_laws(),
        VelocityVerlet::<HalfStep, true>::new(),
        Method::DEFAULT,
        c,
    )
    .unwrap();
    e.step().unwrap();
    let a0 = 2e5 * delta / mass() - tamis_core::G;
    let want = 0.5 * a0 * c.dt * c.dt;
    let got = e.positions()[0].z - p0.z;
    assert!(
        (got - want).abs() < 1e-6 * want.abs(),
        "moved {got:e} m in the first step, expected {want:e} m"
    );
}

/// Two particles pressed together across the periodic boundary, whose unwrapped positions lie
/// `periods` boxes apart, and the engine's first step on them.
fn across_the_boundary(periods: f64) -> Result<FrictionEngine, tamis_soft::SoftError> {
    let l = 3.0 * D;
    let domain = Domain::laterally_periodic(l, l, 6.0 * D).unwrap();
    let materials = MaterialTable::new(
        vec![Material::glass(), Material::steel()],
        PairProps::smooth(0.9),
    )
    .unwrap();
    let delta = 1e-6;
    let mut particles = Particles::new(true);
    let z = 3.0 * D;
    particles.push(
        0,
        DVec3::new(R - 0.5 * delta, 0.5 * l, z),
        DVec3::ZERO,
        R,
        mass(),
        1,
    );
    let x1 = l - R + 0.5 * delta + periods * l;
    particles.push(1, DVec3::new(x1, 0.5 * l, z), DVec3::ZERO, R, mass(), 1);
    let system = System {
        domain,
        materials,
        bed: Bed::new(),
        particles,
        time: 0.0,
    };
    let mut e = FrictionEngine::new(
        system,
        friction_laws(),
        VelocityVerlet::<HalfStep, true>::new(),
        Method::DEFAULT,
        cfg(1),
    )?;
    e.step()?;
    Ok(e)
}

#[test]
fn neighbours_many_periods_apart_in_unwrapped_coordinates_still_collide() {
    // Frictionless grains skate sideways for seconds: a pair 5 periods apart in unwrapped
    // coordinates is an ordinary contact through the boundary.
    let e = across_the_boundary(5.0).expect("a pair 5 periods apart is in range");
    let v = e.velocities();
    let (i0, i1) = (
        e.ids().iter().position(|&i| i == 0).unwrap(),
        e.ids().iter().position(|&i| i == 1).unwrap(),
    );
    assert!(
        v[i0].x > 0.0 && v[i1].x < 0.0,
        "no push apart: {:?} {:?}",
        v[i0],
        v[i1]
    );
    assert!(
        (v[i0].x + v[i1].x).abs() < 1e-12 * v[i0].x.abs(),
        "momentum: {v:?}"
    );
    // Beyond the table's range the step fails with the pair named, never a wrong shift.
    let far = f64::from(tamis_soft::SHIFT_RANGE + 2);
    match across_the_boundary(far) {
        Err(e) => {
            let m = e.to_string();
            assert!(
                m.contains("periods apart") && m.contains("id 0") || m.contains("id 1"),
                "{m}"
            );
        }
        Ok(_) => panic!("a pair {far} periods apart was accepted"),
    }
}

/// Three grains in a triangle whose hole is narrower than a particle, in a periodic 3 D × 3 D
/// box: particle 0 is dropped onto the hole and wedges there; particle 1 falls beside the
/// triangle, through the open box, and exits.
fn wedge_scene(drop_height: f64) -> (System, DVec3) {
    let l = 3.0 * D;
    let rg = 0.5 * D;
    let c = rg + 0.6 * R; // centroid-to-centre distance: hole radius 0.6 r
    let centre = DVec3::new(0.5 * l, 0.5 * l, rg + 0.01);
    let mut bed = Bed::new();
    for k in 0..3 {
        let a = std::f64::consts::TAU * k as f64 / 3.0;
        bed.push(centre + c * DVec3::new(a.cos(), a.sin(), 0.0), rg, 0);
    }
    let domain = Domain::laterally_periodic(l, l, centre.z + 4.0 * D).unwrap();
    let materials = MaterialTable::new(
        vec![Material::glass(), Material::steel()],
        PairProps::smooth(0.9),
    )
    .unwrap();
    let mut p = Particles::new(true);
    let m = mass();
    let h = ((rg + R).powi(2) - c * c).sqrt();
    let seat = centre + DVec3::new(0.0, 0.0, h);
    p.push(
        0,
        seat + DVec3::new(1e-5, 0.0, drop_height),
        DVec3::ZERO,
        R,
        m,
        1,
    );
    p.push(
        1,
        DVec3::new(0.05 * l, 0.05 * l, centre.z),
        DVec3::ZERO,
        R,
        m,
        1,
    );
    let system = System {
        domain,
        materials,
        bed,
        particles: p,
        time: 0.0,
    };
    (system, seat)
}

#[test]
fn a_wedged_grain_is_reported_trapped_with_where_and_since_when() {
    let (system, seat) = wedge_scene(8.0e-3);
    let mut c = cfg(1);
    c.dt = 5e-7;
    c.stop.time_cap = 5.0;
    c.stop.rest_time = 0.2;
    c.rest_radius = 0.1 * D;
    let e = FrictionEngine::new(
        system,
        friction_laws(),
        VelocityVerlet::<HalfStep, true>::new(),
        Method::DEFAULT,
        c,
    )
    .unwrap();
    let out = e.run().unwrap();
    let o = &out.observations;
    assert_eq!(out.stop, StopReason::RestTrapped, "t = {}", out.system.time);
    assert_eq!(o.exits.len(), 1);
    assert_eq!(o.exits[0].id, 1);
    assert_eq!(o.trapped.len(), 1);
    let t = &o.trapped[0];
    assert_eq!(t.id, 0);
    // Seated on the three grains (within the overlap mg/k and the rest ball).
    assert!(
        (t.position - seat).length() < 0.05 * R,
        "{:?} vs {seat:?}",
        t.position
    );
    // It fell 3 r, bounced and settled: at rest well before the end, not before it landed.
    let t_fall = (2.0 * 3.0 * R / 9.81).sqrt();
    assert!(
        t.since > t_fall && t.since <= out.system.time - 0.2,
        "{}",
        t.since
    );
    // The run ends once the trapped grain has been at rest for rest_time, not at the cap.
    assert!(out.system.time < 2.0, "{}", out.system.time);
    o.check_accounting(0).unwrap();
}

#[test]
fn an_elastic_grain_rattling_in_its_pocket_forever_counts_as_trapped() {
    // e_pg = 1, no friction: dropped 1.5 mm above its seat, the grain bounces between the
    // three grains for ever (it can never climb over them, 6 mm higher), so it is never at
    // rest; it stays confined, so the run ends with it trapped instead of at the time cap.
    let (system, seat) = wedge_scene(1.5e-3);
    let m = mass();
    let law = |e: f64, m_ij: f64| {
        PairLaw::frictionless(
            LsdNoAttraction::from_restitution(e, 2e5, m_ij, Targeting::Exact).unwrap(),
        )
    };
    let laws = ClassLaws::<LsdNoAttraction, Frictionless> {
        pg: law(1.0, m),
        pp: law(1.0, 0.5 * m),
    };
    let mut c = cfg(1);
    c.dt = 5e-7;
    c.stop.time_cap = 4.0;
    c.stop.rest_time = 1.2;
    c.rest_radius = 0.5 * D;
    type E = Engine<LsdNoAttraction, Frictionless, VelocityVerlet<HalfStep, false>, true>;
    let mut e = E::new(
        system,
        laws,
        VelocityVerlet::<HalfStep, false>::new(),
        Method::DEFAULT,
        c,
    )
    .unwrap();
    // Still bouncing after a second: kinetic energy comparable to the drop's m g h.
    assert_eq!(e.run_steps(2_000_000).unwrap(), StopReason::StepBudget);
    let speed = e.velocities()[0].length();
    let zmax = e.positions()[0].z;
    let out = e.run().unwrap();
    assert_eq!(out.stop, StopReason::RestTrapped, "t = {}", out.system.time);
    let o = &out.observations;
    assert_eq!(o.exits.len(), 1);
    assert_eq!(o.trapped.len(), 1);
    assert_eq!(o.trapped[0].id, 0);
    assert!((o.trapped[0].position - seat).length() < 0.25 * D);
    assert!(out.system.time < 2.5, "{}", out.system.time);
    // The particle did not come to rest: the rule caught it by confinement alone.
    let moving = speed > 1e-2 || (zmax - seat.z).abs() > 1e-4;
    assert!(moving, "speed {speed}, z - seat {}", zmax - seat.z);
    o.check_accounting(0).unwrap();
}
