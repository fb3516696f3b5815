//! Closed-form two-body checks of the linear spring–dashpot law (Lominé 2007 (3.27)–(3.33))
//! with the engine's default integrator, and of Schwager & Pöschel's (2007) restitution for the
//! max(0, ·) variant.

use tamis_contact::derive::{self, Targeting};
use tamis_contact::{Lsd, LsdNoAttraction, NormalLaw};
use tamis_harness::{Body, Geometry, Impact, ImpactResult, Law};
use tamis_integrate::EngineDefault;

/// Steel sphere of diameter 1 mm (thesis §2.2), the pg stiffness of §3.5.3.
fn body() -> Body {
    Body::of_density(0.5e-3, 7800.0)
}
const K_N: f64 = 2e5;

fn impact<N: NormalLaw>(geometry: Geometry, law: N, speed: f64, dt: f64) -> ImpactResult {
    Impact::normal(geometry, body(), body(), speed, dt)
        .run(EngineDefault::<false>::new(), Law::normal(law))
        .unwrap()
}

const GEOMETRIES: [Geometry; 3] = [
    Geometry::SpherePlane,
    Geometry::SphereFixedSphere,
    Geometry::SphereSphere,
];

#[test]
fn lsd_as_printed_matches_3_32_and_3_30_at_dt_tc_over_100() {
    let targets = [
        0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.84, 0.9, 0.95, 0.99,
    ];
    for geometry in GEOMETRIES {
        for &e in &targets {
            let probe = Impact::normal(geometry, body(), body(), 0.5, 1.0);
            let m = probe.effective().mass;
            let law = Lsd::from_restitution(e, K_N, m, Targeting::Thesis).unwrap();
            let t_c = derive::lsd_contact_time(e, K_N, m).unwrap();
            let r = impact(geometry, law, 0.5, t_c / 100.0);
            let tol = if e >= 0.5 { 1e-3 } else { 1e-2 };
            assert!(
                (r.restitution - e).abs() < tol,
                "{geometry:?} e_n = {e}: measured {} (|err| {:.2e} > {tol})",
                r.restitution,
                (r.restitution - e).abs()
            );
            // As printed the force ends with the overlap, at (3.30).
            assert!(
                (r.contact_time / t_c - 1.0).abs() < 1e-2,
                "{geometry:?} e_n = {e}: t = {} vs (3.30) {t_c}",
                r.contact_time
            );
            // (3.31): δ_max < V₀ t_c/π.
            assert!(r.max_overlap < 0.5 * t_c / std::f64::consts::PI);
        }
    }
}

#[test]
fn lsd_with_fix_matches_schwager_poschel() {
    for geometry in GEOMETRIES {
        for &e in &[0.1, 0.2, 0.3, 0.5, 0.7, 0.84, 0.9, 0.99] {
            let m = Impact::normal(geometry, body(), body(), 0.5, 1.0)
                .effective()
                .mass;
            // The thesis's way: (3.44) with the fix.
            let law = LsdNoAttraction::from_restitution(e, K_N, m, Targeting::Thesis).unwrap();
            let expected = derive::lsd_no_attraction_restitution(K_N, law.nu_n, m);
            let t_star = derive::lsd_no_attraction_contact_time(K_N, law.nu_n, m);
            let t_c = derive::lsd_contact_time(e, K_N, m).unwrap();
            let r = impact(geometry, law, 0.5, t_c / 100.0);
            assert!(
                (r.restitution - expected).abs() < 2e-3,
                "{geometry:?} (3.44) for {e}: measured {} vs Schwager-Poschel {expected}",
                r.restitution
            );
            // Realised restitution is no longer (3.32).
            if e < 0.9 {
                assert!(r.restitution - e > 5e-3, "{e}: {}", r.restitution);
            }
            // Force never attractive, and it ends before the overlap does.
            assert!(
                (r.contact_time / t_star - 1.0).abs() < 1e-2,
                "{geometry:?} {e}: contact time {} vs t* {t_star}",
                r.contact_time
            );
            if e < 0.9 {
                assert!(r.overlap_time > r.contact_time, "{e}: {r:?}");
            }

            // The exact way: the realised restitution is the target.
            let law = LsdNoAttraction::from_restitution(e, K_N, m, Targeting::Exact).unwrap();
            let r = impact(geometry, law, 0.5, t_c / 100.0);
            let tol = if e >= 0.5 { 1e-3 } else { 2e-3 };
            assert!(
                (r.restitution - e).abs() < tol,
                "{geometry:?} exact target {e}: measured {}",
                r.restitution
            );
        }
    }
}

#[test]
fn schwager_poschel_values_of_the_fix() {
    let m = body().mass;
    for &(e32, expected) in &[(0.1, 0.25), (0.5, 0.55), (0.84, 0.845)] {
        let law = LsdNoAttraction::from_restitution(e32, K_N, m, Targeting::Thesis).unwrap();
        let t_c = derive::lsd_contact_time(e32, K_N, m).unwrap();
        let r = impact(Geometry::SpherePlane, law, 1.0, t_c / 100.0);
        assert!(
            (r.restitution - expected).abs() < 5e-3,
            "(3.32) = {e32}: measured {}, Schwager & Pöschel give {expected}",
            r.restitution
        );
    }
}

#[test]
fn fixed_force_is_never_attractive_through_the_collision() {
    let m = body().mass;
    let law = LsdNoAttraction::from_restitution(0.3, K_N, m, Targeting::Thesis).unwrap();
    let t_c = derive::lsd_contact_time(0.3, K_N, m).unwrap();
    let mut imp = Impact::normal(Geometry::SpherePlane, body(), body(), 1.0, t_c / 100.0);
    imp.record = true;
    let r = imp
        .run(EngineDefault::<false>::new(), Law::normal(law))
        .unwrap();
    assert!(r.curve.iter().all(|s| s.normal_force >= 0.0));
    // The printed law does attract at the end of the same collision.
    let law = Lsd::from_restitution(0.3, K_N, m, Targeting::Thesis).unwrap();
    let r = imp
        .run(EngineDefault::<false>::new(), Law::normal(law))
        .unwrap();
    assert!(r.curve.iter().any(|s| s.normal_force < 0.0));
}

#[test]
fn restitution_is_speed_independent_from_1e_6_to_10_m_per_s() {
    let m = body().mass;
    let e = 0.84;
    let t_c = derive::lsd_contact_time(e, K_N, m).unwrap();
    for &v in &[1e-6, 1e-4, 1e-2, 1.0, 10.0] {
        for exact in [false, true] {
            let r = if exact {
                let law = LsdNoAttraction::from_restitution(e, K_N, m, Targeting::Exact).unwrap();
                impact(Geometry::SpherePlane, law, v, t_c / 100.0)
            } else {
                let law = Lsd::from_restitution(e, K_N, m, Targeting::Thesis).unwrap();
                impact(Geometry::SpherePlane, law, v, t_c / 100.0)
            };
            assert!(r.restitution.is_finite());
            assert!(
                (r.restitution - e).abs() < 1e-3,
                "v = {v}: {}",
                r.restitution
            );
            assert!(
                r.max_energy_gain < 1e-9,
                "v = {v}: gain {}",
                r.max_energy_gain
            );
        }
    }
}

#[test]
fn time_step_above_tc_over_10_is_rejected_naming_both_values() {
    let m = body().mass;
    let law = Lsd::from_restitution(0.9, K_N, m, Targeting::Thesis).unwrap();
    let t_c = derive::lsd_contact_time(0.9, K_N, m).unwrap();
    let err = Impact::normal(Geometry::SpherePlane, body(), body(), 1.0, t_c / 5.0)
        .run(EngineDefault::<false>::new(), Law::normal(law))
        .unwrap_err()
        .to_string();
    assert!(err.contains("dt") && err.contains("t_c/10"), "{err}");
    // The contact crate's own check, for engines.
    let e = tamis_contact::check_time_step(t_c / 5.0, t_c)
        .unwrap_err()
        .to_string();
    assert!(e.contains(&format!("{:e}", t_c / 5.0)), "{e}");
    assert!(e.contains(&format!("{:e}", t_c / 10.0)), "{e}");
}
