//! Bouncing ball on a plane and on the apex of a fixed sphere (thesis (3.14)–(3.16)).

use tamis_event::scenes::{BouncingBall, Support};
use tamis_event::{EventConfig, EventEngine, EventError, EventKindRecord, RestRule};

const G: f64 = 9.81;
const R: f64 = 1e-3;
const H0: f64 = 0.05;

/// Builds the scene: a ball released at rest H0 above its support (plane or sphere apex).
fn engine(on_sphere: bool, e: f64, t_c: f64, rest: bool, time_cap: f64) -> EventEngine {
    let support = if on_sphere {
        Support::SphereApex {
            centre_z: 0.02,
            radius: 0.01,
        }
    } else {
        Support::Plane { z: 0.02 }
    };
    BouncingBall {
        radius: R,
        drop_height: H0,
        restitution: e,
        support,
        config: EventConfig {
            t_c,
            rest: rest.then(RestRule::default),
            ..EventConfig::default()
        },
        time_cap,
    }
    .engine()
    .unwrap()
}

fn is_impact(k: &EventKindRecord) -> bool {
    matches!(
        k,
        EventKindRecord::Plane { .. } | EventKindRecord::ParticleGrain { .. }
    )
}

fn impact_times_match_closed_form(on_sphere: bool, e: f64) {
    let mut eng = engine(on_sphere, e, 0.0, false, 10.0);
    let v0 = (2.0 * G * H0).sqrt();
    let mut expected = (2.0 * H0 / G).sqrt();
    let mut flight = 2.0 * e * v0 / G;
    let mut checked = 0;
    while flight > 1e-9 {
        let rec = loop {
            let r = eng.step().unwrap().expect("run ended early");
            if is_impact(&r.kind) {
                break r;
            }
        };
        let rel = (rec.time - expected).abs() / expected;
        assert!(
            rel < 1e-9,
            "impact {checked}: t = {} vs (3.14) {expected}, rel {rel:e}",
            rec.time
        );
        assert_eq!(rec.restitution, e);
        checked += 1;
        expected += flight;
        flight *= e;
    }
    assert!(checked > 10, "{checked}");
    // Keep bouncing until the clock stops advancing between impacts: the flight time 2 e^k V0/g
    // has then fallen below half an ulp of the clock (≈ T), after "a few hundred" bounces for
    // e = 0.9 (about 330) and about 50 for e = 0.5.
    let t_end = (2.0 * H0 / G).sqrt() + 2.0 * v0 * e / (G * (1.0 - e));
    let ulp = f64::EPSILON * t_end;
    let k_pred = ((0.5 * ulp) / (2.0 * v0 / G)).ln() / e.ln();
    let mut k = checked;
    let mut last = f64::NEG_INFINITY;
    let mut stalled = None;
    loop {
        let r = match eng.step() {
            Ok(r) => r.expect("run ended early"),
            Err(e) => {
                stalled = Some(e);
                break;
            }
        };
        if is_impact(&r.kind) {
            k += 1;
            if r.time - last <= 2.0 * ulp {
                break;
            }
            last = r.time;
        }
    }
    let k = k as f64;
    // On the plane the position is exactly z = r at every impact, so the clock freezes when
    // predicted; on the sphere the rounded gap keeps intervals at a few ulps until the stall
    // detector's mean-interval bound (1e-13 s) stops the run.
    if !on_sphere {
        assert!(
            (k - k_pred).abs() <= 0.15 * k_pred,
            "clock froze after {k} bounces, expected ≈ {k_pred:.0}"
        );
    }
    // Without TC the intervals keep shrinking until they fall below one ulp of the clock: the
    // stall detector must stop the run with a clear error rather than hang.
    let err = match stalled {
        Some(e) => e,
        None => eng.run().unwrap_err(),
    };
    assert!(matches!(err, EventError::Stall { .. }), "{err}");
    let msg = err.to_string();
    assert!(msg.contains("TC model"), "{msg}");
}

#[test]
fn plane_e09() {
    impact_times_match_closed_form(false, 0.9);
}

#[test]
fn plane_e05() {
    impact_times_match_closed_form(false, 0.5);
}

#[test]
fn sphere_apex_e09() {
    impact_times_match_closed_form(true, 0.9);
}

#[test]
fn sphere_apex_e05() {
    impact_times_match_closed_form(true, 0.5);
}

fn tc_turns_elastic_then_rests(on_sphere: bool, e: f64) {
    let t_c = 1e-6;
    let mut eng = engine(on_sphere, e, t_c, true, 10.0);
    let v0 = (2.0 * G * H0).sqrt();
    let t_first = (2.0 * H0 / G).sqrt();
    let t_total = t_first + 2.0 * v0 * e / (G * (1.0 - e)); // (3.15) after the first impact
    let mut first_elastic = None;
    let mut impacts = Vec::new();
    let mut rested = false;
    while let Some(rec) = eng.step().unwrap() {
        if is_impact(&rec.kind) {
            impacts.push(rec.time);
            if rec.restitution == 1.0 && first_elastic.is_none() {
                first_elastic = Some(rec.time);
            }
        }
        rested |= rec.rested;
    }
    let t_el = first_elastic.expect("TC never made a bounce elastic");
    assert!(
        (t_el - t_total).abs() <= t_c / (1.0 - e),
        "elastic from {t_el}, T = {t_total}, |Δ| = {:e} > t_c/(1−e) = {:e}",
        (t_el - t_total).abs(),
        t_c / (1.0 - e)
    );
    assert!(rested, "the rest rule should end the run");
    let obs = eng.observations();
    assert_eq!(obs.trapped.len(), 1);
    obs.check_accounting(eng.active()).unwrap();
    // Meanwhile the event rate stays bounded by about 1/t_c: no two impacts closer than t_c/2.
    let after: Vec<f64> = impacts.iter().copied().filter(|&t| t >= t_el).collect();
    for w in after.windows(2) {
        assert!(w[1] - w[0] > 0.5 * t_c, "impacts {:e} s apart", w[1] - w[0]);
    }
}

#[test]
fn tc_plane_e09() {
    tc_turns_elastic_then_rests(false, 0.9);
}

#[test]
fn tc_plane_e05() {
    tc_turns_elastic_then_rests(false, 0.5);
}

#[test]
fn tc_sphere_e09() {
    tc_turns_elastic_then_rests(true, 0.9);
}

#[test]
fn tc_sphere_e05() {
    tc_turns_elastic_then_rests(true, 0.5);
}

#[test]
fn tc_without_rest_ends_at_time_cap_with_bounded_rate() {
    let t_c = 1e-6;
    let e = 0.5;
    let v0 = (2.0 * G * H0).sqrt();
    let t_total = (2.0 * H0 / G).sqrt() + 2.0 * v0 * e / (G * (1.0 - e));
    let cap = t_total + 0.02; // 0.02 s of elastic micro-bounces after the collapse time
    let mut eng = engine(false, e, t_c, false, cap);
    let out = eng.run().unwrap();
    assert_eq!(out.sim_time, cap);
    assert_eq!(out.still_inside, 1);
    out.observations.check_accounting(out.still_inside).unwrap();
    // Once elastic the flight time stays at its last value, between e t_c and t_c: the rate is
    // bounded by 1/(e t_c) and at least 1/t_c.
    let k_max = ((G * t_c / (2.0 * v0)).ln() / e.ln()).ceil(); // (3.16)
    let elastic_span = cap - t_total;
    let n = out.event_mix.collisions() as f64;
    let hi = k_max + 2.0 + (elastic_span + t_c / (1.0 - e)) / (e * t_c);
    let lo = (elastic_span - t_c / (1.0 - e)) / t_c;
    assert!(
        n <= hi && n >= lo,
        "{n} collisions, expected in [{lo}, {hi}]"
    );
}
