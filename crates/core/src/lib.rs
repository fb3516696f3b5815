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
//! - [`check`]: the parameter checks every crate shares ([`check_positive`],
//!   [`check_in_range`], [`check_time_step`]...), returning a [`CoreError`] that names the
//!   parameter, its value and the bound.
//!
//! Units are SI throughout: metres, seconds, kilograms, newtons, pascals.
#![warn(missing_docs)]

pub mod check;
pub mod domain;
pub mod error;
pub mod material;
pub mod morton;
pub mod observe;
pub mod observer;
pub mod particles;
pub mod system;

pub use check::{
    check_count, check_finite, check_finite_vec, check_in_range, check_interval,
    check_non_negative, check_positive, check_time_step, check_unit_interval,
};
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
