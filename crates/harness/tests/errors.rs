//! Bad run parameters and bodies are refused with the shared core checks: the message names
//! the parameter, its value and the bound, and a body's error keeps the failed check as its
//! source.

use std::error::Error;

use tamis_contact::{Lsd, derive::Targeting};
use tamis_core::CoreError;
use tamis_harness::{Body, Geometry, HarnessError, Impact, Law};
use tamis_integrate::{Gear, IntegrateError};

fn body() -> Body {
    Body::of_density(0.5e-3, 7800.0)
}

fn impact(speed: f64, dt: f64) -> Impact {
    Impact::normal(Geometry::SpherePlane, body(), body(), speed, dt)
}

fn law() -> Law<Lsd, tamis_contact::Frictionless> {
    Law::normal(Lsd::from_restitution(0.9, 2e5, body().mass, Targeting::Thesis).unwrap())
}

#[test]
fn a_bad_run_parameter_is_the_core_error_naming_value_and_bound() {
    let e = impact(-0.5, 1e-7)
        .run(Gear::<4, false>::new(), law())
        .unwrap_err();
    assert_eq!(
        e,
        HarnessError::Core(CoreError::NotPositive {
            what: "normal impact speed (m/s)",
            value: -0.5
        })
    );
    assert_eq!(
        e.to_string(),
        "normal impact speed (m/s) = -0.5 must be > 0"
    );

    let mut late = impact(0.5, 1e-7);
    late.onset_phase = 1.0;
    let e = late.run(Gear::<4, false>::new(), law()).unwrap_err();
    assert_eq!(e.to_string(), "onset phase = 1 is outside [0, 1)");

    let e = impact(0.5, 1e-7)
        .run_phases(Gear::<4, false>::new(), law(), 0)
        .unwrap_err();
    assert_eq!(e.to_string(), "number of onset phases = 0 must be >= 1");
    // Transparent: the core error is shown as is and its (empty) source forwarded.
    assert!(e.source().is_none());
}

#[test]
fn a_bad_body_names_the_body_and_keeps_the_check_as_source() {
    let mut b = body();
    b.radius = f64::NAN;
    let e = Impact::normal(Geometry::SpherePlane, b, body(), 0.5, 1e-7)
        .run(Gear::<4, false>::new(), law())
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "sphere i radius (m) = NaN is not finite: give a finite number"
    );
    let source = e.source().expect("the failed check is the source");
    assert!(matches!(
        source.downcast_ref::<CoreError>(),
        Some(CoreError::NotFinite {
            what: "radius (m)",
            ..
        })
    ));
    assert!(source.source().is_none());
}

#[test]
fn a_time_step_error_reaches_the_core_error_through_both_crates() {
    let e = impact(0.5, 1e-3)
        .run(Gear::<4, false>::new(), law())
        .unwrap_err();
    assert!(matches!(
        e,
        HarnessError::TimeStep(IntegrateError::Core(CoreError::TimeStepTooLarge {
            dt: 1e-3,
            ..
        }))
    ));
    assert!(
        e.to_string().starts_with("dt = 1e-3 s exceeds t_c/10 = "),
        "{e}"
    );
}
