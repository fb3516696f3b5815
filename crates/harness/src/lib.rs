//! tamis-harness: a two-body contact harness for closed-form checks of contact laws and
//! integrators (Lominé 2007 §3.5).
//!
//! - [`Impact`]: sphere–sphere, sphere–fixed sphere or sphere–plane impact with normal and
//!   tangential velocity, spin and optional gravity, run until separation; the
//!   [`ImpactResult`] holds the normal and tangential restitution, contact time (force and
//!   overlap durations, interpolated), maximum overlap and force, force–time curve, energy
//!   trace, rebound angle and spin — the quantities of the Chung & Ooi (2011) benchmarks.
//! - [`Impact::run_phases`]: the same impact over many contact-onset phases (and t_c/dt
//!   offsets), giving the bias (phase mean) and the per-collision spread ([`PhaseStats`]) — a
//!   single run with t_c/dt an integer hides the dashpot's onset error.
//! - [`Resting`]: a sphere left on a plane under gravity for N steps.
//! - [`timing`]: ns per contact-step, median of repeated timed batches (criterion-style).
//!
//! Generic over any [`tamis_integrate::Integrator`] and any [`ContactModel`]; [`Law`] adapts a
//! `tamis_contact::PairLaw` (with its per-contact history).
//!
//! ```
//! use tamis_contact::{Lsd, derive::Targeting};
//! use tamis_harness::{Body, Geometry, Impact, Law};
//! use tamis_integrate::Gear;
//!
//! let body = Body::of_density(0.5e-3, 7800.0);
//! let lsd = Lsd::from_restitution(0.9, 2e5, body.mass, Targeting::Thesis).unwrap();
//! let t_c = tamis_contact::derive::lsd_contact_time(0.9, 2e5, body.mass).unwrap();
//! let r = Impact::normal(Geometry::SpherePlane, body, body, 0.5, t_c / 100.0)
//!     .run(Gear::<4, false>::new(), Law::normal(lsd))
//!     .unwrap();
//! assert!((r.restitution - 0.9).abs() < 1e-3);
//! assert!((r.contact_time / t_c - 1.0).abs() < 1e-2);
//! ```
#![warn(missing_docs)]

pub mod impact;
pub mod model;
pub mod resting;
pub mod timing;
pub mod two_body;

pub use impact::{EnergySample, ForceSample, Impact, ImpactResult, PhaseStats};
pub use model::{ContactModel, Law};
pub use resting::{Resting, RestingResult};
pub use two_body::{Body, Geometry, StepForce, TwoBody};

use tamis_core::CoreError;
use thiserror::Error;

/// Errors of a harness run.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum HarnessError {
    /// The time step does not resolve the contact.
    #[error(transparent)]
    TimeStep(#[from] tamis_integrate::IntegrateError),
    /// A run parameter (impact speed, onset phase, gravity, number of phases) failed a shared
    /// check; the message names it, its value and the bound.
    #[error(transparent)]
    Core(#[from] CoreError),
    /// A body of the pair failed a shared check. The message says which body; the check's own
    /// error is the [`source`](std::error::Error::source).
    #[error("{which} {source}")]
    Body {
        /// `"sphere i"` or `"partner sphere j"`.
        which: &'static str,
        /// The failed check (mass, radius or inertia).
        #[source]
        source: CoreError,
    },
    /// A frictional model needs an integrator that carries rotation.
    #[error(
        "the contact model has friction (tangential forces, torques) but integrator {scheme} was built without rotation: use ROT = true"
    )]
    RotationRequired {
        /// The scheme.
        scheme: &'static str,
    },
    /// The spheres did not separate.
    #[error("no separation after {steps} steps (overlap {overlap:e} m): raise max_steps")]
    NoSeparation {
        /// Steps run.
        steps: usize,
        /// Overlap at the end, m.
        overlap: f64,
    },
}
