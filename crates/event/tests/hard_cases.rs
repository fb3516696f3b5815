//! Hard cases of contact detection, each with an analytic expectation.

mod common;

use common::*;
use tamis_core::{Bed, DVec3, ObserverConfig, Particles, StopRule};
use tamis_event::predict::{fixed_contact, pair_contact, quartic_coefficients};
use tamis_event::roots::cases::from_roots;
use tamis_event::roots::poly::horner;
use tamis_event::{EventConfig, EventEngine, EventKindRecord, RestRule, RootMethod};

const GV: DVec3 = DVec3::new(0.0, 0.0, -9.81);
/// Length scale: a power of two so the 3-4-5 geometry below is exact.
const S: f64 = 1.0 / 1024.0;

#[test]
fn tiny_times_of_impact_head_on() {
    let sigma = 5.0 * S;
    for k in 3..=12 {
        let x = sigma + sigma * 10f64.powi(-k);
        let gap = x - sigma; // exact (Sterbenz)
        // Moving pair, straight relative motion at 1 m/s.
        let t = pair_contact(DVec3::new(x, 0.0, 0.0), DVec3::new(-1.0, 0.0, 0.0), sigma).unwrap();
        assert!(((t - gap) / gap).abs() < 1e-12, "k={k}: {t:e} vs {gap:e}");
        // Against a fixed sphere from above, under gravity: gap = τ + ½ g τ².
        let want = 2.0 * gap / (1.0 + (1.0 + 2.0 * 9.81 * gap).sqrt());
        for m in RootMethod::ALL {
            let t = fixed_contact(
                DVec3::new(0.0, 0.0, x),
                DVec3::new(0.0, 0.0, -1.0),
                GV,
                sigma,
                m,
            );
            if m == RootMethod::Isolate {
                let t = t.unwrap();
                assert!(
                    ((t - want) / want).abs() < 1e-12,
                    "k={k}: {t:e} vs {want:e}"
                );
            }
        }
    }
}

#[test]
fn tiny_times_of_impact_oblique() {
    // Relative position (X, 3S, 0), velocity −x: contact when X − τ = 4S (3-4-5 triangle), an
    // impact 37° off the normal.
    let sigma = 5.0 * S;
    for k in 3..=12 {
        let x = 4.0 * S + sigma * 10f64.powi(-k);
        let want = x - 4.0 * S; // exact
        let r = DVec3::new(x, 3.0 * S, 0.0);
        let v = DVec3::new(-1.0, 0.0, 0.0);
        let t = pair_contact(r, v, sigma).unwrap();
        assert!(
            ((t - want) / want).abs() < 1e-10,
            "k={k}: {t:e} vs {want:e}"
        );
        // Same against a fixed sphere with gravity ⊥ to the motion (its effect is < 1e-13).
        let t = fixed_contact(r, v, GV, sigma, RootMethod::Isolate).unwrap();
        assert!(
            ((t - want) / want).abs() < 1e-10,
            "k={k}: {t:e} vs {want:e}"
        );
    }
}

#[test]
fn after_an_apex_bounce_the_next_hit_is_after_two_v_over_g() {
    // Resting exactly on the apex (or 1 ulp inside) and leaving upwards at v: the quartic has a
    // root at ~0 where the pair recedes; the next contact is the return at 2v/g.
    let sigma = 0.011;
    for z in [
        sigma,
        sigma * (1.0 - f64::EPSILON),
        sigma * (1.0 + f64::EPSILON),
    ] {
        for v in [1.0, 0.1, 1e-3] {
            let want = 2.0 * v / 9.81;
            for m in [RootMethod::Isolate, RootMethod::Factored] {
                let t = fixed_contact(
                    DVec3::new(0.0, 0.0, z),
                    DVec3::new(0.0, 0.0, v),
                    GV,
                    sigma,
                    m,
                )
                .unwrap();
                assert!(
                    ((t - want) / want).abs() < 1e-9,
                    "{m:?} v={v}: {t:e} vs {want:e}"
                );
            }
        }
    }
}

#[test]
fn grazing_drops_near_tangency() {
    // Falling from rest at height h above a fixed sphere's centre with lateral offset b: first
    // contact where the centre height is √(σ² − b²).
    let sigma = 0.011;
    let h = 0.03;
    for k in 4..=12 {
        let delta = 10f64.powi(-k);
        let b = sigma * (1.0 - delta);
        let zc = ((sigma - b) * (sigma + b)).sqrt(); // σ − b exact
        let want = (2.0 * (h - zc) / 9.81).sqrt();
        let r = DVec3::new(b, 0.0, h);
        let t = fixed_contact(r, DVec3::ZERO, GV, sigma, RootMethod::Isolate)
            .unwrap_or_else(|| panic!("missed grazing contact at δ = {delta:e}"));
        assert!(
            ((t - want) / want).abs() < 1e-9,
            "δ={delta:e}: {t} vs {want}"
        );
        // Just outside tangency: a miss, or a contact with a (nearly) tangential velocity.
        let b_out = sigma * (1.0 + delta);
        let r = DVec3::new(b_out, 0.0, h);
        if let Some(t) = fixed_contact(r, DVec3::ZERO, GV, sigma, RootMethod::Isolate) {
            assert!(t.is_finite());
            let p = r + 0.5 * t * t * GV;
            let vn = (t * GV).dot(p.normalize());
            assert!(vn.abs() < 1e-4 * (t * 9.81), "δ={delta:e}: vn = {vn:e}");
        }
    }
    // Exact tangency: b = σ. Never NaN: a miss, or a zero-impulse contact at the tangency.
    for m in RootMethod::ALL {
        let r = DVec3::new(sigma, 0.0, h);
        let t = fixed_contact(r, DVec3::ZERO, GV, sigma, m);
        if let Some(t) = t {
            assert!(t.is_finite(), "{m:?}");
            let want = (2.0 * h / 9.81).sqrt();
            assert!(((t - want) / want).abs() < 1e-6, "{m:?}: {t}");
        }
    }
    // Exact tangency of a straight pair: grazing hit with zero normal speed or miss.
    let t = pair_contact(DVec3::new(1.0, 0.5, 0.0), DVec3::new(-1.0, 0.0, 0.0), 0.5);
    if let Some(t) = t {
        assert!((t - 1.0).abs() < 1e-12);
    }
}

fn two_particle_engine(gap_rel: f64, approaching: bool) -> EventEngine {
    let r = 5e-4;
    let sigma = 2.0 * r;
    let mut parts = Particles::new(false);
    let v = if approaching { 0.1 } else { -0.1 };
    particle(
        &mut parts,
        0,
        DVec3::new(0.05, 0.05, 0.15),
        DVec3::new(v, 0.0, 0.0),
        r,
    );
    particle(
        &mut parts,
        1,
        DVec3::new(0.05 + sigma * (1.0 + gap_rel), 0.05, 0.15),
        DVec3::new(-v, 0.0, 0.0),
        r,
    );
    let sys = system(0.1, 0.2, materials(0.9, 0.9), Bed::new(), parts);
    let observe = exits_below(0.0);
    let stop = stop_at(0.02);
    EventEngine::new(sys, EventConfig::default(), observe, stop).unwrap()
}

#[test]
fn overlapped_pairs_collide_now_if_approaching_and_never_if_receding() {
    // Predictor level.
    let sigma = 1e-3;
    let x = sigma * (1.0 - 1e-10);
    assert_eq!(
        pair_contact(DVec3::new(x, 0.0, 0.0), DVec3::new(-0.1, 0.0, 0.0), sigma),
        Some(0.0)
    );
    assert_eq!(
        pair_contact(DVec3::new(x, 0.0, 0.0), DVec3::new(0.1, 0.0, 0.0), sigma),
        None
    );
    // Engine level: one collision at t = 0 when approaching, none when receding, no livelock.
    let mut eng = two_particle_engine(-1e-10, true);
    let out = eng.run().unwrap();
    assert_eq!(out.event_mix.particle_particle, 1);
    let mut eng = two_particle_engine(-1e-10, false);
    let out = eng.run().unwrap();
    assert_eq!(out.event_mix.particle_particle, 0);
    assert!(out.events < 200, "{}", out.events);
    // Beyond tolerance: a clear error.
    let r = 5e-4;
    let mut parts = Particles::new(false);
    particle(&mut parts, 0, DVec3::new(0.05, 0.05, 0.15), DVec3::ZERO, r);
    particle(
        &mut parts,
        1,
        DVec3::new(0.05 + 2.0 * r * 0.99, 0.05, 0.15),
        DVec3::ZERO,
        r,
    );
    let sys = system(0.1, 0.2, materials(0.9, 0.9), Bed::new(), parts);
    let e = EventEngine::new(
        sys,
        EventConfig::default(),
        ObserverConfig::default(),
        StopRule::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("particles 0 and 1"), "{e}");
}

fn throat(r_over_big: f64) -> (EventEngine, f64) {
    // Three touching fixed spheres of radius R around the box axis at height z0; a small sphere
    // released on the axis (slightly off it) above the throat.
    let big = 0.008;
    let l = 0.06;
    let z0 = 0.03;
    let c = DVec3::new(l / 2.0, l / 2.0, z0);
    let rc = 2.0 * big / 3f64.sqrt(); // circumradius of the triangle of side 2R
    let mut bed = Bed::new();
    for k in 0..3 {
        let a = k as f64 * std::f64::consts::TAU / 3.0;
        bed.push(c + DVec3::new(rc * a.cos(), rc * a.sin(), 0.0), big, 1);
    }
    let r = r_over_big * big;
    let mut parts = Particles::new(false);
    particle(
        &mut parts,
        0,
        c + DVec3::new(1e-3 * r, 0.0, big + 2.0 * r),
        DVec3::ZERO,
        r,
    );
    let sys = system(l, 0.08, materials(0.9, 0.5), bed, parts);
    let observe = exits_below(0.0);
    let stop = StopRule {
        time_cap: 5.0,
        rest_speed: 1e-3,
        rest_time: 0.5,
    };
    let cfg = EventConfig {
        rest: Some(RestRule::default()),
        ..EventConfig::default()
    };
    (EventEngine::new(sys, cfg, observe, stop).unwrap(), z0)
}

#[test]
fn small_sphere_passes_the_throat_of_three_touching_spheres() {
    let limit = 2.0 / 3f64.sqrt() - 1.0; // (1.9): Φ_a⁻¹
    let (mut eng, _) = throat(limit * 0.97);
    let out = eng.run().unwrap();
    assert_eq!(out.observations.exits.len(), 1, "{:?}", out.event_mix);
    assert_eq!(out.event_mix.particle_grain, 0);
}

#[test]
fn larger_sphere_comes_to_rest_in_the_pocket() {
    let limit = 2.0 / 3f64.sqrt() - 1.0;
    let (mut eng, z0) = throat(limit * 1.05);
    let out = eng.run().unwrap();
    assert!(out.observations.exits.is_empty());
    assert_eq!(out.observations.trapped.len(), 1, "{:?}", out.event_mix);
    let p = out.observations.trapped[0].position;
    assert!(p.z > z0, "rests above the throat plane: z = {}", p.z);
    assert!(
        out.sim_time < 5.0,
        "the run terminated through the rest rule"
    );
}

#[test]
fn cell_face_exactly_at_the_apex_is_not_crossed() {
    // g = 8, v = 4: apex 1 m above the start, exactly on a face of the 1 m cells.
    let mut parts = Particles::new(false);
    particle(
        &mut parts,
        0,
        DVec3::new(0.5, 0.5, 2.0),
        DVec3::new(0.0, 0.0, 4.0),
        0.25,
    );
    let sys = system(8.0, 8.0, materials(0.9, 0.9), Bed::new(), parts);
    let cfg = EventConfig {
        gravity: 8.0,
        // Just under 1 m: the shared grid pads the minimum by 1e-9 and must still fit 8 cells.
        cell_size: Some(0.999_999_99),
        ..EventConfig::default()
    };
    let observe = exits_below(0.0);
    let mut eng = EventEngine::new(sys, cfg, observe, StopRule::default()).unwrap();
    let mut kinds = Vec::new();
    while let Some(r) = eng.step().unwrap() {
        kinds.push((r.time, r.kind));
    }
    let crossings = kinds
        .iter()
        .filter(|(_, k)| matches!(k, EventKindRecord::CellCrossing { .. }))
        .count();
    // Down through z = 2 (at t = 1 s) and z = 1; the apex face at z = 3 is touched, not crossed.
    assert_eq!(crossings, 2, "{kinds:?}");
    let (t_exit, _) = kinds.last().copied().unwrap();
    // 2 + 4t − 4t² = 0.25
    let want = (4.0 + (16.0f64 + 28.0).sqrt()) / 8.0;
    assert!((t_exit - want).abs() < 1e-12, "{t_exit} vs {want}");
    assert!((kinds[0].0 - 1.0).abs() < 1e-12, "{kinds:?}");
}

#[test]
fn quartic_accuracy_suite() {
    // (roots, relative tolerance on each root for the default method)
    let cases: [([f64; 4], f64); 6] = [
        ([1.0, 1.0 + 1e-3, 1.0 + 2e-3, 2.0], 1e-8), // clustered (coefficient rounding: κ ≈ 1e7)
        ([1e-6, 1e-3, 1.0, 1e3], 1e-9),             // widely spread
        ([1e-9, 1e-5, 0.1, 50.0], 1e-9),            // widely spread, tiny first
        ([-3.0, 1.0, 1.0, 2.0], 1e-7),              // double root (ε^½ conditioning)
        ([0.5, 2.0, 2.0, 2.0], 1e-4),               // triple root (ε^⅓ conditioning)
        ([-1.0, 0.25, 0.75, 1e4], 1e-9),            // mixed signs
    ];
    for (roots, tol) in cases {
        let c = from_roots(roots);
        let got = RootMethod::Isolate.quartic_roots(&c);
        let got = got.as_slice();
        assert!(!got.is_empty(), "{roots:?}");
        // Every true root is matched by a computed one.
        for &want in &roots {
            let best = got
                .iter()
                .map(|g| ((g - want) / want).abs())
                .fold(f64::INFINITY, f64::min);
            assert!(
                best < tol,
                "{roots:?}: {got:?} misses {want} (err {best:e})"
            );
        }
        // And every computed root is a root: small residual relative to the term sizes.
        for &g in got {
            let scale: f64 = c
                .iter()
                .enumerate()
                .map(|(k, ck)| (ck * g.powi(k as i32)).abs())
                .sum();
            assert!(
                horner(&c, g).abs() <= 1e-12 * scale,
                "{roots:?}: residual at {g}"
            );
        }
    }
    // A physical quartic with a tiny first root: contact after 1e-9 s.
    let c = quartic_coefficients(
        DVec3::new(0.0, 0.0, 0.011 + 1e-9),
        DVec3::new(0.0, 0.0, -1.0),
        GV,
        0.011,
    );
    let t = RootMethod::Isolate.earliest_contact(&c).unwrap();
    assert!(((t - 1e-9) / 1e-9).abs() < 1e-6, "{t:e}");
}
