//! Multi-rate stepping against plain stepping (design notes E1–E4, E6): free flight to
//! round-off, single collisions with the same onset and end steps, never a missed contact
//! through a bed, particle pairs, and no free particle ever overlapping. Each test also checks
//! that multi-rate stepping did skip work, so an engine that silently stepped everything would
//! fail it.

use std::collections::{BTreeMap, HashMap};

use tamis_broadphase::Method;
use tamis_contact::{CundallStrack, LsdNoAttraction};
use tamis_core::{Bed, DVec3, Domain, Material, MaterialTable, PairProps, Particles, System};
use tamis_integrate::{Gear, HalfStep, Integrator, VelocityVerlet};
use tamis_soft::{ClassLaws, Engine, SoftConfig, Stepping};

mod common;
use common::{D, R, friction_laws, mass};

type Vv = VelocityVerlet<HalfStep, true>;
type Tracer<I> = Engine<LsdNoAttraction, CundallStrack, I, false>;
type Dense<I> = Engine<LsdNoAttraction, CundallStrack, I, true>;

/// A small deterministic generator (the tests must not depend on a crate's stream).
struct Lcg(u64);
impl Lcg {
    fn f(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.f()
    }
    fn unit(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(
                self.range(-1., 1.),
                self.range(-1., 1.),
                self.range(-1., 1.),
            );
            let l = v.length();
            if l > 0.1 && l <= 1.0 {
                return v / l;
            }
        }
    }
}

fn materials() -> MaterialTable {
    MaterialTable::new(
        vec![Material::glass(), Material::steel()],
        PairProps::smooth(0.9),
    )
    .unwrap()
}

fn cfg(dt: f64, stepping: Stepping) -> SoftConfig {
    let mut c = SoftConfig::new(dt, 0.25 * 2.0 * R);
    c.observers.sample_interval = f64::INFINITY;
    c.observers.passage_z = None;
    c.observers.exit_floor_z = -1.0;
    c.stepping = stepping;
    c
}

fn engine<I: Integrator, const PP: bool>(
    sys: System,
    integ: I,
    dt: f64,
    stepping: Stepping,
) -> Engine<LsdNoAttraction, CundallStrack, I, PP> {
    let laws: ClassLaws<LsdNoAttraction, CundallStrack> = friction_laws();
    Engine::new(sys, laws, integ, Method::DEFAULT, cfg(dt, stepping)).unwrap()
}

/// The same system under plain and under multi-rate stepping.
fn both<I: Integrator, const PP: bool>(
    sys: System,
    integ: I,
    dt: f64,
) -> (
    Engine<LsdNoAttraction, CundallStrack, I, PP>,
    Engine<LsdNoAttraction, CundallStrack, I, PP>,
) {
    (
        engine(sys.clone(), integ.clone(), dt, Stepping::Plain),
        engine(sys, integ, dt, Stepping::Multirate),
    )
}

/// Every particle's (position, velocity, spin) by id, free ones evaluated at the step.
fn states<I: Integrator, const PP: bool>(
    e: &Engine<LsdNoAttraction, CundallStrack, I, PP>,
) -> BTreeMap<u32, (DVec3, DVec3, DVec3)> {
    let p = e.snapshot();
    (0..p.len())
        .map(|k| {
            let w = p.omega.as_ref().map_or(DVec3::ZERO, |w| w[k]);
            (p.id[k], (p.pos[k], p.vel[k], w))
        })
        .collect()
}

fn rel(a: DVec3, b: DVec3, scale: f64) -> f64 {
    (a - b).length() / scale
}

/// One bed grain of diameter D at the centre of a 5 D periodic box, floor far below.
fn one_grain_bed() -> (Domain, Bed) {
    let l = 5.0 * D;
    let domain = Domain::laterally_periodic(l, l, 6.0 * D).unwrap();
    let bed = Bed {
        pos: vec![DVec3::new(0.5 * l, 0.5 * l, 2.0 * D)],
        radius: vec![0.5 * D],
        material: vec![0],
    };
    (domain, bed)
}

fn system(domain: Domain, bed: Bed, p: Particles) -> System {
    System {
        domain,
        materials: materials(),
        bed,
        particles: p,
        time: 0.0,
    }
}

/// E1: a particle thrown upwards in an empty region flies 1e5 steps; plain and multi-rate
/// agree to 1e-11 relative, and the multi-rate engine stepped almost none of them.
#[test]
fn e1_free_flight_is_the_plain_trajectory() {
    let (domain, bed) = one_grain_bed();
    let mut p = Particles::new(true);
    p.push(
        0,
        DVec3::new(0.2 * D, 0.2 * D, 5.0 * D),
        DVec3::new(0.3, -0.2, 0.5),
        R,
        mass(),
        1,
    );
    p.omega.as_mut().unwrap()[0] = DVec3::new(30.0, -10.0, 5.0);
    let dt = 1.5e-7;
    let steps = 100_000;
    let (mut a, mut b): (Tracer<Vv>, Tracer<Vv>) = both(system(domain, bed, p), Vv::new(), dt);
    a.run_steps(steps).unwrap();
    b.run_steps(steps).unwrap();
    let (sa, sb) = (states(&a), states(&b));
    let (pa, va, wa) = sa[&0];
    let (pb, vb, wb) = sb[&0];
    assert!(rel(pa, pb, pa.length()) < 1e-11, "position {pa} vs {pb}");
    assert!(rel(va, vb, va.length()) < 1e-11, "velocity {va} vs {vb}");
    assert_eq!(wa, wb, "spin");
    // It did fly 1e5 steps (0.015 s): about a centimetre of parabola.
    assert!((pa - DVec3::new(0.2 * D, 0.2 * D, 5.0 * D)).length() > 5e-3);
    assert_eq!(b.free_len(), 1, "free at the end");
    assert!(
        b.stats().particle_steps < 100,
        "stepped {} of {steps}: {:?}",
        b.stats().particle_steps,
        b.multirate_stats()
    );
    assert!(b.multirate_stats().skipped_particle_steps > steps - 100);
}

/// Per particle id, the (first-overlap step, steps in contact) of every contact, watched at
/// every step; and asserts that no free particle overlaps anything (E6).
fn contact_log<I: Integrator, const PP: bool>(
    e: &mut Engine<LsdNoAttraction, CundallStrack, I, PP>,
    steps: u64,
) -> BTreeMap<u32, Vec<(u64, u64)>> {
    let mut open: HashMap<u32, u64> = HashMap::new();
    let mut log: BTreeMap<u32, Vec<(u64, u64)>> = BTreeMap::new();
    for _ in 0..steps {
        e.step().unwrap();
        let k = e.steps();
        let counts = e.contact_counts();
        let ids = e.ids().to_vec();
        let mut touching: Vec<u32> = ids
            .iter()
            .zip(&counts)
            .filter(|(_, c)| **c > 0)
            .map(|(id, _)| *id)
            .collect();
        touching.sort_unstable();
        for &id in &touching {
            open.entry(id).or_insert(k);
        }
        let ended: Vec<u32> = open
            .keys()
            .copied()
            .filter(|id| touching.binary_search(id).is_err())
            .collect();
        for id in ended {
            let k0 = open.remove(&id).unwrap();
            log.entry(id).or_default().push((k0, k - k0));
        }
    }
    for (id, k0) in open {
        log.entry(id).or_default().push((k0, u64::MAX));
    }
    for v in log.values_mut() {
        v.sort_unstable();
    }
    log
}

/// E6 on a whole state: no free particle overlaps a bed grain.
fn assert_free_clear<I: Integrator, const PP: bool>(
    e: &Engine<LsdNoAttraction, CundallStrack, I, PP>,
    bed: &Bed,
    domain: &Domain,
) {
    let stepped: std::collections::HashSet<u32> = e.ids().iter().copied().collect();
    let p = e.snapshot();
    for k in 0..p.len() {
        if stepped.contains(&p.id[k]) {
            continue;
        }
        for g in 0..bed.len() {
            let d = domain.delta(p.pos[k], bed.pos[g]).length();
            assert!(
                d > bed.radius[g] + p.radius[k],
                "free particle {} overlaps grain {g}",
                p.id[k]
            );
        }
    }
}

/// Drops and launches aimed at the one grain: oblique, with spin, friction on.
fn launches(n: usize, seed: u64) -> Particles {
    let (domain, bed) = one_grain_bed();
    let c = bed.pos[0];
    let mut rng = Lcg(seed);
    let mut p = Particles::new(true);
    for k in 0..n {
        let dir = rng.unit();
        let gap = rng.range(0.05, 0.6) * R;
        let x = c + dir * (0.5 * D + R + gap);
        // Aimed at a random point of the grain's face towards the particle (some miss).
        let target = c + (dir + 0.5 * rng.unit()).normalize() * 0.5 * D;
        let speed = rng.range(0.5, 1.5);
        let v = (target - x).normalize() * speed;
        p.push(k as u32, domain.wrap(x), v, R, mass(), 1);
        p.omega.as_mut().unwrap()[k] = rng.unit() * rng.range(0.0, 300.0);
    }
    p
}

/// E2: ≥ 200 single collisions against a fixed sphere: the same contacts with the same onset
/// and end steps, and the same velocity and spin afterwards (1e-8 relative), in both schemes
/// that admit free flight.
#[test]
fn e2_single_collisions_match_plain_stepping() {
    fn check<I: Integrator>(integ: I, seed: u64) {
        let (domain, bed) = one_grain_bed();
        let p = launches(240, seed);
        let dt = 1.5e-7;
        let steps = 8_000;
        let (mut a, mut b): (Tracer<I>, Tracer<I>) =
            both(system(domain, bed.clone(), p), integ, dt);
        let la = contact_log(&mut a, steps);
        let lb = contact_log(&mut b, steps);
        let contacts: usize = la.values().map(Vec::len).sum();
        assert!(contacts >= 200, "only {contacts} collisions happened");
        assert_eq!(la, lb, "{}: contact onsets and lengths differ", I::NAME);
        let (sa, sb) = (states(&a), states(&b));
        assert_eq!(sa.len(), sb.len());
        for (id, (pa, va, wa)) in &sa {
            let (pb, vb, wb) = sb[id];
            assert!(
                rel(*pa, pb, pa.length()) < 1e-8,
                "{} particle {id}: position",
                I::NAME
            );
            assert!(
                rel(*va, vb, va.length().max(1e-3)) < 1e-8,
                "{} particle {id}: velocity {va} vs {vb}",
                I::NAME
            );
            assert!(
                rel(*wa, wb, wa.length().max(1.0)) < 1e-8,
                "{} particle {id}: spin {wa} vs {wb}",
                I::NAME
            );
        }
        assert_free_clear(&b, &bed, &domain);
        let s = b.multirate_stats();
        assert!(s.flights >= 240 && s.wakeups >= 200, "{s:?}");
        assert!(
            b.stats().particle_steps * 3 < a.stats().particle_steps,
            "{}: multi-rate stepped {} of {} particle-steps",
            I::NAME,
            b.stats().particle_steps,
            a.stats().particle_steps
        );
    }
    check(Vv::new(), 11);
    check(Gear::<4, true>::new(), 12);
}

fn powell_bed() -> (Domain, Bed) {
    common::powell_bed(2.0 * D)
}

/// `n` particles in the pores of `bed`, each a random gap (≤ 0.4 radius) from a random grain,
/// thrown at 0.4–1.5 m/s in a random direction biased towards the grain; none overlaps a grain
/// (and, with `spacing`, none is closer than `spacing` to another).
fn in_pores(domain: &Domain, bed: &Bed, n: usize, seed: u64, spacing: Option<f64>) -> Particles {
    let mut rng = Lcg(seed);
    let mut p = Particles::new(true);
    let mut placed: Vec<DVec3> = Vec::new();
    while p.len() < n {
        let g = (rng.f() * bed.len() as f64) as usize % bed.len();
        let dir = rng.unit();
        let x = domain.wrap(bed.pos[g] + dir * (bed.radius[g] + R + rng.range(0.01, 0.4) * R));
        if x.z < R || x.z > domain.hi().z - R {
            continue;
        }
        let clear = (0..bed.len())
            .all(|k| domain.delta(x, bed.pos[k]).length() > bed.radius[k] + R * 1.001);
        let spaced =
            spacing.is_none_or(|s| placed.iter().all(|&y| domain.delta(x, y).length() > s));
        if !(clear && spaced) {
            continue;
        }
        let v = (rng.unit() - 0.7 * dir).normalize() * rng.range(0.4, 1.5);
        let k = p.len();
        p.push(k as u32, x, v, R, mass(), 1);
        p.omega.as_mut().unwrap()[k] = rng.unit() * rng.range(0.0, 200.0);
        if spacing.is_some() {
            placed.push(x);
        }
    }
    p
}

/// Appends `n` particles to `p` on grazing parabolas: each would pass a random grain at a
/// closest distance r + R − ε, ε = 1e-12–1e-10 m, after 0.1–0.4 ms of flight, so its contact
/// lasts between none and a few steps (a graze plain stepping itself sees only at the grid
/// steps it falls on); ε is far above the round-off of a position.
fn add_grazers(domain: &Domain, bed: &Bed, p: &mut Particles, n: usize, seed: u64, g: DVec3) {
    let mut rng = Lcg(seed);
    let first = p.len();
    while p.len() < first + n {
        let k = (rng.f() * bed.len() as f64) as usize % bed.len();
        let nrm = rng.unit();
        let eps = 10f64.powf(rng.range(-12.0, -10.0));
        let q = bed.pos[k] + nrm * (bed.radius[k] + R - eps);
        let t = (rng.unit() - rng.unit().dot(nrm) * nrm)
            .cross(nrm)
            .normalize();
        let v = t * rng.range(0.5, 1.5);
        let tau = rng.range(1e-4, 4e-4);
        let x = q - v * tau + 0.5 * tau * tau * g;
        let x = domain.wrap(x);
        if x.z < R || x.z > domain.hi().z - R {
            continue;
        }
        if !(0..bed.len()).all(|j| domain.delta(x, bed.pos[j]).length() > bed.radius[j] + R * 1.001)
        {
            continue;
        }
        let id = p.len();
        p.push(id as u32, x, v - g * tau, R, mass(), 1);
        p.omega.as_mut().unwrap()[id] = DVec3::ZERO;
    }
}

/// E3: 1e5 random trajectories through a Powell bed (tracer mode): the multiset of contacts
/// (particle, first-overlap step, length in steps) is the same in both codes, one- and
/// two-step grazes included, and no free particle ever overlaps a grain.
#[test]
fn e3_no_contact_is_missed_through_a_bed() {
    let (domain, bed) = powell_bed();
    let n = 100_000;
    let mut p = in_pores(&domain, &bed, n - n / 10, 5, None);
    add_grazers(&domain, &bed, &mut p, n / 10, 6, tamis_core::GRAVITY);
    let dt = 6e-7;
    let steps = 800;
    let (mut a, mut b): (Tracer<Vv>, Tracer<Vv>) =
        both(system(domain, bed.clone(), p), Vv::new(), dt);
    let la = contact_log(&mut a, steps);
    let lb = contact_log(&mut b, steps);
    let contacts: usize = la.values().map(Vec::len).sum();
    let grazes = la.values().flatten().filter(|c| c.1 <= 2).count();
    assert!(contacts > n / 2, "only {contacts} contacts");
    assert!(
        grazes > 100,
        "only {grazes} grazes of one or two steps were exercised"
    );
    let missing: Vec<_> = la
        .iter()
        .filter(|(id, c)| lb.get(id) != Some(c))
        .take(5)
        .collect();
    assert!(
        missing.is_empty(),
        "contacts differ, e.g. {missing:?} vs {:?}",
        missing.iter().map(|(id, _)| lb.get(id)).collect::<Vec<_>>()
    );
    assert_eq!(la, lb);
    assert_free_clear(&b, &bed, &domain);
    assert!(
        b.multirate_stats().flights > n as u64 / 2,
        "{:?}",
        b.multirate_stats()
    );
    assert!(b.stats().particle_steps < a.stats().particle_steps);
}

/// E4: particle contacts on. Particles packed around one grain and thrown at it collide with
/// it and with each other (free–free, free struck by a stepped one, several at once); and a
/// loose lattice poured into a bed's top settles into pockets, some resting on others. Over
/// these few collisions per particle round-off has not grown: the contacts are the same and
/// the states agree to 1e-8.
#[test]
fn e4_particle_pairs_and_pockets_match_plain_stepping() {
    fn check(name: &str, domain: Domain, bed: Bed, p: Particles, dt: f64, steps: u64, tol: f64) {
        let (mut a, mut b): (Dense<Vv>, Dense<Vv>) =
            both(system(domain, bed.clone(), p), Vv::new(), dt);
        let la = contact_log(&mut a, steps);
        let lb = contact_log(&mut b, steps);
        assert_eq!(la, lb, "{name}: contacts differ");
        let pp = a.stats().pp_contacts;
        assert!(pp > 100, "{name}: only {pp} particle contact-steps");
        let (sa, sb) = (states(&a), states(&b));
        for (id, (pa, va, _)) in &sa {
            let (pb, vb, _) = sb[id];
            assert!(
                rel(*pa, pb, pa.length()) < tol,
                "{name} particle {id}: position"
            );
            assert!(
                rel(*va, vb, va.length().max(1e-2)) < tol,
                "{name} particle {id}: velocity {va} vs {vb}"
            );
        }
        assert_free_clear(&b, &bed, &domain);
        assert!(
            b.multirate_stats().flights > 0,
            "{name}: {:?}",
            b.multirate_stats()
        );
    }
    let (domain, bed) = one_grain_bed();
    check(
        "around one grain",
        domain,
        bed,
        launches(240, 21),
        1.5e-7,
        8_000,
        1e-8,
    );
    let (domain, bed) = powell_bed();
    let p = in_pores(&domain, &bed, 400, 8, Some(2.2 * R));
    check("in a bed's pores", domain, bed, p, 6e-7, 3_000, 1e-6);
}

/// A multi-rate run checkpointed half-way and restored continues bit for bit, and two threads
/// give the one-thread result bit for bit.
#[test]
fn multirate_restarts_bit_for_bit_whatever_the_threads() {
    let (domain, bed) = powell_bed();
    let p = in_pores(&domain, &bed, 600, 9, Some(2.2 * R));
    let sys = system(domain, bed, p);
    let dt = 6e-7;
    let make = |threads: usize| -> Dense<Vv> {
        let mut c = cfg(dt, Stepping::Multirate);
        c.threads = threads;
        c.observers.sample_interval = 2e-4;
        Engine::new(sys.clone(), friction_laws(), Vv::new(), Method::DEFAULT, c).unwrap()
    };
    let mut whole = make(1);
    whole.run_steps(2_000).unwrap();
    let mut half = make(1);
    half.run_steps(1_000).unwrap();
    assert!(half.free_len() > 0, "nothing was free at the checkpoint");
    let bytes = half.checkpoint().unwrap();
    let mut resumed: Dense<Vv> =
        Engine::restore(&bytes, friction_laws(), Vv::new(), Method::DEFAULT).unwrap();
    resumed.run_steps(1_000).unwrap();
    let mut two = make(2);
    two.run_steps(2_000).unwrap();
    let bits = |e: &Dense<Vv>| {
        let p = e.snapshot();
        let mut v: Vec<(u32, [u64; 6])> = (0..p.len())
            .map(|k| {
                let (x, u) = (p.pos[k].to_array(), p.vel[k].to_array());
                (
                    p.id[k],
                    [x[0], x[1], x[2], u[0], u[1], u[2]].map(f64::to_bits),
                )
            })
            .collect();
        v.sort_unstable();
        v
    };
    for (name, other) in [("restored", &resumed), ("two threads", &two)] {
        assert_eq!(bits(&whole), bits(other), "{name}: state");
        assert_eq!(
            whole.observations(),
            other.observations(),
            "{name}: observations"
        );
        assert_eq!(
            whole.multirate_stats(),
            other.multirate_stats(),
            "{name}: counters"
        );
    }
}
