//! Invariants as property tests on random collisions and random scenes.

mod common;

use common::*;
use parry3d_f64::math::Pose;
use parry3d_f64::query::{ShapeCastOptions, cast_shapes, distance};
use parry3d_f64::shape::Ball;
use proptest::prelude::*;
use tamis_core::DVec3;
use tamis_event::operator::{Restitution, Side, collide_fixed, collide_pair};
use tamis_event::predict::{fixed_contact, flight, pair_contact};
use tamis_event::scenes::RandomBox;
use tamis_event::{EventConfig, EventEngine, EventKindRecord, Plane, RootMethod};

const GV: DVec3 = DVec3::new(0.0, 0.0, -9.81);

fn vec3() -> impl Strategy<Value = DVec3> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn binary_collisions_conserve_momentum(
        vi in vec3(), vj in vec3(), wi in vec3(), wj in vec3(), n in vec3(),
        mi in 0.1..10.0f64, mj in 0.1..10.0f64, ri in 0.1..2.0f64, rj in 0.1..2.0f64,
        en in 0.0..=1.0f64, et in -1.0..=1.0f64,
    ) {
        prop_assume!(n.length() > 1e-3);
        let n = n.normalize();
        let e = Restitution { normal: en, tangential: et };
        let si = Side { vel: vi, omega: wi * 10.0, mass: mi, radius: ri };
        let sj = Side { vel: vj, omega: wj * 10.0, mass: mj, radius: rj };
        let p0 = mi * vi + mj * vj;
        for rot in [false, true] {
            let (a, b) = if rot { collide_pair::<true>(n, si, sj, e) } else { collide_pair::<false>(n, si, sj, e) };
            let p1 = mi * a.vel + mj * b.vel;
            prop_assert!((p1 - p0).length() <= 1e-12 * (p0.length() + mi + mj));
            if rot {
                // Angular momentum about the contact point (r_i − c = R_i n, r_j − c = −R_j n).
                let l = |x: Side, y: Side| {
                    x.mass * (x.radius * n).cross(x.vel) + y.mass * (-y.radius * n).cross(y.vel)
                        + 0.4 * x.mass * x.radius * x.radius * x.omega
                        + 0.4 * y.mass * y.radius * y.radius * y.omega
                };
                let scale = l(si, sj).length() + (mi + mj) * (ri + rj) * 10.0;
                prop_assert!((l(a, b) - l(si, sj)).length() <= 1e-12 * scale);
            }
            // The normal relative velocity is reversed and scaled by e_n.
            let vn0 = (vi - vj).dot(n);
            let vn1 = (a.vel - b.vel).dot(n);
            if !rot {
                prop_assert!((vn1 + en * vn0).abs() <= 1e-12 * (1.0 + vn0.abs()));
            }
        }
        // Against a fixed sphere: only v_i changes, normal part reversed.
        let a = collide_fixed::<false>(n, si, e);
        prop_assert!((a.vel.dot(n) + en * vi.dot(n)).abs() < 1e-12);
    }

    #[test]
    fn straight_contact_times_agree_with_parry_cast_shapes(
        r in vec3(), v in vec3(), s1 in 0.05..0.5f64, s2 in 0.05..0.5f64,
    ) {
        let r = r * 3.0;
        let sigma = s1 + s2;
        prop_assume!(r.length() > sigma * (1.0 + 1e-6));
        let ours = pair_contact(r, v, sigma);
        let b1 = Ball::new(s1);
        let b2 = Ball::new(s2);
        let hit = cast_shapes(
            &Pose::from_translation(r), v, &b1,
            &Pose::from_translation(DVec3::ZERO), DVec3::ZERO, &b2,
            ShapeCastOptions::with_max_time_of_impact(1e3),
        ).unwrap();
        match (ours, hit) {
            (Some(t), Some(h)) => prop_assert!((t - h.time_of_impact).abs() <= 1e-6 * (1.0 + t), "{t} vs {}", h.time_of_impact),
            (None, None) => {}
            (Some(t), None) => {
                // A grazing contact parry rounds away: distance at t is ~0 and motion tangential.
                let p = r + t * v;
                prop_assert!((p.length() - sigma).abs() < 1e-9 && p.dot(v).abs() < 1e-4 * v.length() * sigma, "ours {t}, parry none");
            }
            (None, Some(h)) => {
                let p = r + h.time_of_impact * v;
                prop_assert!(p.dot(v).abs() < 1e-4 * v.length() * sigma, "parry {} , ours none", h.time_of_impact);
            }
        }
    }

    #[test]
    fn parabola_contacts_agree_with_distance_and_substepped_chords(
        r in vec3(), v in vec3(), s1 in 0.01..0.2f64, s2 in 0.05..0.5f64,
    ) {
        // Lengths in metres, speeds in m/s: flights of up to ~0.5 s under g.
        let r = r * 0.6 + DVec3::new(0.0, 0.0, 0.3);
        let sigma = s1 + s2;
        prop_assume!(r.length() > sigma * (1.0 + 1e-6));
        let b1 = Ball::new(s1);
        let b2 = Ball::new(s2);
        let dist = |t: f64| {
            let (p, _) = flight(r, v, GV, t);
            distance(&Pose::from_translation(p), &b1, &Pose::from_translation(DVec3::ZERO), &b2)
                .unwrap()
                .distance
        };
        let horizon = 1.0;
        let steps = 4000;
        // Brute-force fine scan of the centre distance for the first penetration.
        let gap = |t: f64| flight(r, v, GV, t).0.length() - sigma;
        let scan = (0..=steps)
            .map(|k| horizon * k as f64 / steps as f64)
            .find(|&t| gap(t) <= 0.0);
        let dt = horizon / steps as f64;
        match fixed_contact(r, v, GV, sigma, RootMethod::Isolate) {
            Some(t) if t <= horizon => {
                // parry: touching at t…
                prop_assert!(dist(t) <= 1e-9 * sigma, "distance {} at t = {t}", dist(t));
                // …and separated on every sub-stepped chord before it.
                for k in 0..200 {
                    let tk = t * k as f64 / 200.0;
                    prop_assert!(dist(tk) > 0.0 || gap(tk) > -1e-12, "penetrates at {tk} < {t}");
                }
                if let Some(ts) = scan {
                    prop_assert!(t <= ts + 1e-12 && t >= ts - dt - 1e-12, "ours {t}, scan {ts}");
                } else {
                    // The scan stepped over a grazing dip: the contact must be near-tangential.
                    let (p, vel) = flight(r, v, GV, t);
                    prop_assert!(p.normalize().dot(vel).abs() < 0.05 * vel.length().max(1e-9) + 1e-6);
                }
            }
            _ => {
                prop_assert!(scan.is_none(), "scan finds contact at {:?}, ours none", scan);
            }
        }
    }
}

/// A random closed scene: bed spheres and particles above a reflecting plane, e = 1.
fn random_scene(seed: u64, n: usize) -> EventEngine {
    // Periodic pairs keep the particles of this small box meeting (see below).
    random_scene_with(seed, n, 1.0, 1.0, 0.0, None, true)
}

fn random_scene_with(
    seed: u64,
    n: usize,
    e_pp: f64,
    e_pg: f64,
    t_c: f64,
    rest: Option<tamis_event::RestRule>,
    periodic_pairs: bool,
) -> EventEngine {
    let sys = RandomBox {
        seed,
        side: 0.02,
        height: 0.04,
        grains: 4,
        grain_radius: 0.003,
        grain_z: 0.004..0.012,
        particles: n,
        radius: 5e-4,
        particle_z: 0.002..0.03,
        speed: 0.5,
        restitution_pp: e_pp,
        restitution_pg: e_pg,
    }
    .system()
    .unwrap();
    let cfg = EventConfig {
        t_c,
        rest,
        periodic_pairs,
        plane: Some(Plane {
            z: 0.001,
            material: 1,
        }),
        ..EventConfig::default()
    };
    EventEngine::new(sys, cfg, exits_below(-1.0), stop_at(100.0)).unwrap()
}

fn max_overlap(eng: &EventEngine) -> f64 {
    let t = eng.time();
    let (bed_pos, bed_r) = eng.bed();
    let l = 0.02;
    let mut worst: f64 = 0.0;
    for i in 0..eng.len() {
        let (pi, _) = eng.state_at(i, t);
        let (ri, _) = eng.radius_mass(i);
        for j in i + 1..eng.len() {
            let (pj, _) = eng.state_at(j, t);
            let (rj, _) = eng.radius_mass(j);
            worst = worst.max((ri + rj - eng.pair_delta(pi, pj).length()) / (ri + rj));
        }
        for (q, rq) in bed_pos.iter().zip(bed_r) {
            let mut d = pi - *q;
            d.x -= l * (d.x / l).round();
            d.y -= l * (d.y / l).round();
            worst = worst.max((ri + rq - d.length()) / (2.0 * ri));
        }
        worst = worst.max((0.001 - (pi.z - ri)) / (2.0 * ri));
    }
    worst
}

#[test]
fn elastic_scenes_conserve_energy_and_never_overlap() {
    for seed in 0..4 {
        let mut eng = random_scene(seed, 12);
        let mut e_prev = eng.mechanical_energy();
        let e0 = e_prev;
        let mut worst_drift: f64 = 0.0;
        let mut collisions = 0;
        for _ in 0..10_000 {
            let rec = eng.step().unwrap().unwrap();
            let e = eng.mechanical_energy();
            worst_drift = worst_drift.max(((e - e_prev) / e0).abs());
            e_prev = e;
            if rec.approach_speed > 0.0 {
                collisions += 1;
            }
            let ov = max_overlap(&eng);
            assert!(ov <= 1e-9, "seed {seed}: overlap {ov:e} d after {rec:?}");
        }
        assert!(collisions > 100, "seed {seed}: {collisions} collisions");
        assert!(
            worst_drift < 1e-12,
            "seed {seed}: energy drift {worst_drift:e} per event"
        );
    }
}

#[test]
fn inelastic_scenes_with_tc_and_rest_never_overlap() {
    for seed in 10..13 {
        let mut eng = random_scene_with(
            seed,
            12,
            0.99,
            0.84,
            1e-6,
            Some(tamis_event::RestRule::default()),
            false,
        );
        let mut n = 0;
        while let Some(rec) = eng.step().unwrap() {
            let ov = max_overlap(&eng);
            assert!(ov <= 1e-9, "seed {seed}: overlap {ov:e} d after {rec:?}");
            n += 1;
            if n == 10_000 {
                break;
            }
        }
        eng.observations().check_accounting(eng.active()).unwrap();
    }
}

#[test]
fn every_engine_pair_collision_conserves_linear_momentum() {
    let mut checked = 0;
    for seed in 20..24 {
        // Periodic pairs: under the thesis rule the particles drift into different periodic
        // copies of this small box and stop meeting.
        let mut eng = random_scene_with(seed, 40, 0.7, 1.0, 0.0, None, true);
        for _ in 0..20_000 {
            let t0 = eng.time();
            let before: Vec<(tamis_core::DVec3, f64)> = (0..eng.len())
                .map(|i| (eng.state_at(i, t0).1, eng.radius_mass(i).1))
                .collect();
            let Some(rec) = eng.step().unwrap() else {
                break;
            };
            if let EventKindRecord::ParticleParticle { i, j } = rec.kind {
                let dt = rec.time - t0;
                let g = DVec3::new(0.0, 0.0, -9.81 * dt);
                let p0 = before[i].1 * (before[i].0 + g) + before[j].1 * (before[j].0 + g);
                let p1 = before[i].1 * eng.state_at(i, rec.time).1
                    + before[j].1 * eng.state_at(j, rec.time).1;
                assert!(
                    (p1 - p0).length() <= 1e-12 * p0.length().max(1e-9),
                    "{p0} {p1}"
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 50, "{checked} pair collisions checked");
}
