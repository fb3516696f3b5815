//! The engine default integrator against the LSD closed forms (3.30), (3.32) at dt = t_c/100,
//! the effect of the force-time velocity estimate, the time-step check, and stability over
//! impact speeds from 1e-6 to 10 m/s.

use tamis_contact::{Hertz, Lsd, derive};
use tamis_core::CoreError;
use tamis_harness::{Body, Geometry, HarnessError, Impact, Law};
use tamis_integrate::{EngineDefault, HalfStep, IntegrateError, Integrator, VelocityVerlet};

const K: f64 = 2e5;

fn body() -> Body {
    Body::of_density(0.5e-3, 7800.0)
}

/// Over 16 onset phases (and t_c/dt offsets, [`Impact::run_phases`]) and three geometries:
/// the largest |bias| of e (mean − e_n), of t_c (mean/t_c − 1), and the largest per-collision
/// |e − e_n| (spread).
fn stats<I: Integrator + Default>(e: f64, div: f64) -> (f64, f64, f64) {
    let b = body();
    let (mut bias, mut bias_t, mut spread) = (0.0f64, 0.0f64, 0.0f64);
    for geometry in [
        Geometry::SpherePlane,
        Geometry::SphereFixedSphere,
        Geometry::SphereSphere,
    ] {
        let m = Impact::normal(geometry, b, b, 1.0, 1.0).effective().mass;
        let law = Lsd::from_restitution(e, K, m, derive::Targeting::Thesis).unwrap();
        let t_c = derive::lsd_contact_time(e, K, m).unwrap();
        let s = Impact::normal(geometry, b, b, 0.3, t_c / div)
            .run_phases(I::default(), Law::normal(law), 16)
            .unwrap();
        bias = bias.max(s.restitution_bias(e).abs());
        bias_t = bias_t.max(s.contact_time_bias(t_c).abs());
        spread = spread.max(s.restitution_spread(e));
    }
    (bias, bias_t, spread)
}

/// With the engine default at dt = t_c/100, the LSD as printed gives e_n within
/// 1e-3 of (3.32) for e_n ∈ [0.5, 0.99] and within 1e-2 for [0.1, 0.5), and t_c within 1 % of
/// (3.30) — as a bias over contact-onset phases. The per-collision spread is larger (the
/// dashpot's force jump at the onset is an O(dt) impulse error whose sign depends on the
/// phase): it is printed here and tabulated in docs/accuracy/contact.md.
#[test]
fn default_integrator_meets_the_lsd_closed_forms_at_t_c_over_100() {
    for e in [
        0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.84, 0.9, 0.95, 0.99,
    ] {
        let (bias, bias_t, spread) = stats::<EngineDefault<false>>(e, 100.0);
        eprintln!(
            "e_n = {e}: bias {bias:.2e}, t_c bias {bias_t:.2e}, per-collision spread {spread:.2e}"
        );
        let tol = if e >= 0.5 { 1e-3 } else { 1e-2 };
        assert!(
            bias < tol,
            "e_n = {e}: restitution bias {bias:e} (tolerance {tol:e})"
        );
        assert!(bias_t < 1e-2, "e_n = {e}: contact time bias {bias_t:e}");
        // The spread is first order in dt and bounded by the dashpot impulse ν v dt / (m v).
        assert!(spread < 1e-2, "e_n = {e}: spread {spread:e}");
    }
}

#[test]
fn half_step_velocity_misses_the_dashpot() {
    // Velocity Verlet handing v(t + dt/2) to the dashpot is biased by about 1.3e-3 at
    // e_n = 0.5 and dt = t_c/100 — the reason the engine default is
    // not plain velocity Verlet.
    let (half, _, _) = stats::<VelocityVerlet<HalfStep, false>>(0.5, 100.0);
    let (default, _, _) = stats::<EngineDefault<false>>(0.5, 100.0);
    eprintln!("e_n = 0.5, dt = t_c/100: vv-half bias {half:.2e}, default bias {default:.2e}");
    assert!(half > 1e-3, "{half:e}");
    assert!(default < half / 2.0, "{default:e} vs {half:e}");
}

#[test]
fn time_step_above_t_c_over_10_is_rejected_naming_both_values() {
    let b = body();
    let law = Lsd::from_restitution(0.9, K, b.mass, derive::Targeting::Thesis).unwrap();
    let t_c = derive::lsd_contact_time(0.9, K, b.mass).unwrap();
    let err = Impact::normal(Geometry::SpherePlane, b, b, 1.0, t_c / 9.0)
        .run(EngineDefault::<false>::default(), Law::normal(law))
        .unwrap_err();
    let HarnessError::TimeStep(IntegrateError::Core(CoreError::TimeStepTooLarge {
        dt, limit, ..
    })) = &err
    else {
        panic!("wrong error {err:?}");
    };
    let msg = err.to_string();
    assert!(msg.contains(&format!("dt = {dt:e} s")), "{msg}");
    assert!(msg.contains(&format!("t_c/10 = {limit:e} s")), "{msg}");
    assert!((limit - t_c / 10.0).abs() < 1e-20);
    assert!(
        Impact::normal(Geometry::SpherePlane, b, b, 1.0, t_c / 10.0)
            .run(EngineDefault::<false>::default(), Law::normal(law))
            .is_ok()
    );
}

#[test]
fn impact_speeds_from_micro_to_ten_metres_per_second_stay_stable() {
    let b = body();
    let law = Lsd::from_restitution(0.84, K, b.mass, derive::Targeting::Thesis).unwrap();
    let t_c = derive::lsd_contact_time(0.84, K, b.mass).unwrap();
    let hertz = Hertz::new(1.1e11).unwrap();
    for v in [1e-6, 1e-4, 1e-2, 1.0, 10.0] {
        // Linear law: restitution independent of speed.
        let r = Impact::normal(Geometry::SpherePlane, b, b, v, t_c / 100.0)
            .run(EngineDefault::<false>::default(), Law::normal(law))
            .unwrap();
        assert!(
            (r.restitution - 0.84).abs() < 1e-3,
            "v = {v}: e = {}",
            r.restitution
        );
        assert!(
            r.max_overlap < v * t_c / std::f64::consts::PI,
            "(3.31) at v = {v}"
        );
        // Hertz: elastic at every speed, dt from its own speed-dependent t_c.
        let eff = Impact::normal(Geometry::SpherePlane, b, b, v, 1.0).effective();
        let t_h = derive::hertz_contact_time(1.1e11, eff.mass, eff.radius, v);
        let r = Impact::normal(Geometry::SpherePlane, b, b, v, t_h / 100.0)
            .run(EngineDefault::<false>::default(), Law::normal(hertz))
            .unwrap();
        assert!(
            (r.restitution - 1.0).abs() < 1e-4,
            "Hertz v = {v}: e = {}",
            r.restitution
        );
        assert!((r.contact_time / t_h - 1.0).abs() < 1e-2, "Hertz v = {v}");
    }
}
