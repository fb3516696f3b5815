//! # tamis-core
//!
//! The shared model every tamis crate builds on:
//!
//! - [`Domain`]: the simulation box, periodic per axis, with minimum-image helpers;
//! - [`Material`] and [`MaterialTable`]: density, elastic constants, and per-pair
//!   restitution and friction (particle–grain and particle–particle classes, Lominé 2007 §3.5.3);
//! - [`Bed`] (fixed spheres, never integrated) and [`Particles`] (mobile spheres) in
//!   struct-of-arrays storage, the angular velocity present only when a scene enables rotation;
//! - [`System`]: domain + materials + bed + particles + clock, with a serde/bincode round trip;
//! - [`observe`]: the records engines emit (exits, first passages, trapped particles, moments);
//! - [`observer`]: the [`Observer`] seam both engines report through, and the standard
//!   [`Recorder`];
//! - [`morton`]: Morton (Z-order) particle ordering for memory locality;
//! - [`CoreError`]: validation errors that name the parameter, its value and the bound.
//!
//! Units are SI throughout: metres, seconds, kilograms, newtons, pascals.
#![warn(missing_docs)]

pub mod domain;
pub mod error;
pub mod material;
pub mod morton;
pub mod observe;
pub mod observer;
pub mod particles;
pub mod system;

pub use domain::Domain;
pub use error::CoreError;
pub use glam::DVec3;
pub use material::{Material, MaterialId, MaterialTable, PairClass, PairProps};
pub use observe::{
    ExitRecord, MomentSample, Observations, ObserverConfig, PassageRecord, StopRule, TrappedRecord,
};
pub use observer::{EventClass, EventNote, Observer, Receptacle, Recorder, SampleClock, View};
pub use particles::{Bed, Particles};
pub use system::{System, decode, encode};

/// Standard gravity, m/s². The thesis gives no value (see docs/thesis.md, "g").
pub const G: f64 = 9.81;

/// Gravity vector pointing along −z, m/s².
pub const GRAVITY: DVec3 = DVec3::new(0.0, 0.0, -G);

/// Checks that `value` is finite, returning a [`CoreError::NotFinite`] naming `what` otherwise.
pub fn check_finite(what: &'static str, value: f64) -> Result<f64, CoreError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(CoreError::NotFinite { what, value })
    }
}

/// Checks that `value` is finite and strictly positive.
pub fn check_positive(what: &'static str, value: f64) -> Result<f64, CoreError> {
    check_finite(what, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(CoreError::NotPositive { what, value })
    }
}

/// Checks that a time step `dt` (s) resolves the shortest contact duration `t_c` (s):
/// `0 < dt <= t_c / 10`. The thesis runs at dt = t_c/100 (§3.5.3); beyond t_c/10 a contact
/// spans fewer than ten steps. A relative slack of 1e-9 lets dt = t_c/10 computed elsewhere pass
/// despite round-off. The one implementation behind `tamis_integrate::check_time_step` and
/// `tamis_contact::check_time_step`.
///
/// ```
/// assert!(tamis_core::check_time_step(2.9e-6, 2.9e-5).is_ok());
/// let e = tamis_core::check_time_step(4e-6, 2.9e-5).unwrap_err().to_string();
/// assert!(e.contains("dt = 4e-6 s exceeds t_c/10 = 2.9e-6 s"), "{e}");
/// assert!(tamis_core::check_time_step(f64::NAN, 2.9e-5).is_err());
/// assert!(tamis_core::check_time_step(1e-7, 0.0).is_err());
/// ```
///
/// # Errors
/// [`CoreError::NotFinite`] or [`CoreError::NotPositive`] naming `"dt"` or `"t_c"`, and
/// [`CoreError::TimeStepTooLarge`] naming `dt`, `t_c/10` and `t_c`.
pub fn check_time_step(dt: f64, t_c: f64) -> Result<(), CoreError> {
    check_positive("dt", dt)?;
    check_positive("t_c", t_c)?;
    let limit = t_c / 10.0;
    if dt > limit * (1.0 + 1e-9) {
        return Err(CoreError::TimeStepTooLarge { dt, t_c, limit });
    }
    Ok(())
}

/// Checks that every component of `v` is finite.
pub fn check_finite_vec(what: &'static str, v: DVec3) -> Result<DVec3, CoreError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(CoreError::NotFiniteVector {
            what,
            value: [v.x, v.y, v.z],
        })
    }
}
