//! The friction wedge: a grain falling into the gap between two bed spheres narrower than its
//! own diameter stays pinched there exactly when its two contact normals lie within the
//! friction angle atan μ of antiparallel, i.e. when cos θ = (R + g/2)/(R + r) > cos(atan μ),
//! with R the bed radius, r the grain radius, g the spheres' surface gap and θ the angle of each
//! normal to the line of the spheres' centres. Above the capture threshold (Lominé 2007
//! eq. (1.9)) no pore stops a grain by size, yet at μ = 0.3 such wedges hold grains in the
//! thesis's percolation scene (docs/thesis.md, "Friction wedges above the capture threshold");
//! these tests pin the mechanism on one pair of spheres, on both sides of the bound and without
//! friction.

use tamis_broadphase::Method;
use tamis_contact::{CundallStrack, Frictionless, LsdNoAttraction, PairLaw, derive::Targeting};
use tamis_core::{Bed, DVec3, Domain, Material, MaterialTable, PairProps, Particles, System};
use tamis_integrate::{HalfStep, VelocityVerlet};
use tamis_soft::{ClassLaws, Engine, SoftConfig, SoftOutcome, StopReason};

mod common;
use common::{D, R, mass};

/// Bed radius, m.
const RB: f64 = 0.5 * D;
/// Normal stiffness particle–bed, N/m (the thesis's k_npg).
const K: f64 = 2e5;

/// Angle θ (rad) of each contact normal to the line of centres for a surface gap `g`.
fn theta(g: f64) -> f64 {
    ((RB + 0.5 * g) / (RB + R)).acos()
}

/// Two glass spheres side by side along x, surface gap `g`, and one steel grain released
/// 1.5 r above where it would touch both, 0.2 r off the plane of the centres along the gap
/// (so that a grain the gap cannot hold rolls out along it), falling at 0.5 m/s.
fn pair_scene(g: f64, rotation: bool) -> System {
    let l = 4.0 * D;
    let c = DVec3::new(0.5 * l, 0.5 * l, D);
    let s = RB + 0.5 * g;
    let mut bed = Bed::new();
    bed.push(c - DVec3::X * s, RB, 0);
    bed.push(c + DVec3::X * s, RB, 0);
    let h = ((RB + R).powi(2) - s * s).sqrt();
    let mut p = Particles::new(rotation);
    p.push(
        0,
        c + DVec3::new(0.0, 0.2 * R, h + 1.5 * R),
        DVec3::new(0.0, 0.0, -0.5),
        R,
        mass(),
        1,
    );
    let materials = MaterialTable::new(
        vec![Material::glass(), Material::steel()],
        PairProps::smooth(0.9),
    )
    .unwrap();
    System {
        domain: Domain::laterally_periodic(l, l, 3.0 * D).unwrap(),
        materials,
        bed,
        particles: p,
        time: 0.0,
    }
}

fn cfg() -> SoftConfig {
    let mut c = SoftConfig::new(2e-7, 0.25 * 2.0 * R);
    c.stop.time_cap = 1.0;
    c.stop.rest_time = 0.2;
    c
}

/// LSD particle–bed with e_pg = 0.84 (the grain meets only the bed).
fn normal() -> LsdNoAttraction {
    LsdNoAttraction::from_restitution(0.84, K, mass(), Targeting::Exact).unwrap()
}

fn run_friction(g: f64, mu: f64) -> SoftOutcome {
    let l = PairLaw::new(normal(), CundallStrack::new(2.0 / 7.0 * K, mu).unwrap());
    Engine::<LsdNoAttraction, CundallStrack, VelocityVerlet<HalfStep, true>, true>::new(
        pair_scene(g, true),
        ClassLaws { pg: l, pp: l },
        VelocityVerlet::<HalfStep, true>::new(),
        Method::DEFAULT,
        cfg(),
    )
    .unwrap()
    .run()
    .unwrap()
}

fn run_frictionless(g: f64) -> SoftOutcome {
    let l = PairLaw::frictionless(normal());
    Engine::<LsdNoAttraction, Frictionless, VelocityVerlet<HalfStep, false>, false>::new(
        pair_scene(g, false),
        ClassLaws { pg: l, pp: l },
        VelocityVerlet::<HalfStep, false>::new(),
        Method::DEFAULT,
        cfg(),
    )
    .unwrap()
    .run()
    .unwrap()
}

/// The overlaps (m) of the grain's final position with the two bed spheres.
fn overlaps(out: &SoftOutcome, at: DVec3) -> [f64; 2] {
    let b = &out.system.bed;
    [0, 1].map(|j| b.radius[j] + R - out.system.domain.delta(at, b.pos[j]).length())
}

#[test]
fn a_grain_stays_pinched_in_a_gap_whose_normals_lie_within_the_friction_angle() {
    let mu: f64 = 0.3;
    let g = 0.85 * 2.0 * R;
    assert!(theta(g) < mu.atan(), "the case must lie inside the bound");
    let out = run_friction(g, mu);
    let o = &out.observations;
    assert_eq!(out.stop, StopReason::RestTrapped, "{o:?}");
    assert_eq!((o.exits.len(), o.trapped.len()), (0, 1));
    let at = o.trapped[0].position;
    // Held by both spheres at once, with a pre-stress far above its weight: the normal force of
    // each contact is k·overlap, compared with m g.
    let ov = overlaps(&out, at);
    let weight = mass() * tamis_core::GRAVITY.length();
    assert!(
        ov.iter().all(|&x| K * x > 10.0 * weight),
        "overlaps {ov:?} m, weight-level overlap {} m",
        weight / K
    );
}

#[test]
fn the_same_gap_without_friction_lets_the_grain_roll_out() {
    let g = 0.85 * 2.0 * R;
    let out = run_frictionless(g);
    let o = &out.observations;
    assert_eq!(out.stop, StopReason::AllExited, "{o:?}");
    assert_eq!((o.exits.len(), o.trapped.len()), (1, 0));
}

#[test]
fn a_gap_whose_normals_lie_outside_the_friction_angle_does_not_hold_the_grain() {
    let mu: f64 = 0.3;
    let g = 0.40 * 2.0 * R;
    assert!(theta(g) > mu.atan(), "the case must lie outside the bound");
    let out = run_friction(g, mu);
    let o = &out.observations;
    assert_eq!(out.stop, StopReason::AllExited, "{o:?}");
    assert_eq!((o.exits.len(), o.trapped.len()), (1, 0));
}

#[test]
fn a_smaller_friction_coefficient_releases_the_pinched_grain() {
    // The first test's gap (θ ≈ 9.5°) with μ = 0.1 (atan μ ≈ 5.7°): outside the bound.
    let mu: f64 = 0.1;
    let g = 0.85 * 2.0 * R;
    assert!(theta(g) > mu.atan());
    let out = run_friction(g, mu);
    assert_eq!(out.stop, StopReason::AllExited, "{:?}", out.observations);
}
