//! # tamis-soft
//!
//! The clock-driven soft-sphere (molecular-dynamics) engine of Lominé (2007) §3.5: small
//! mobile spheres fall under gravity through a fixed bed of large spheres, laterally periodic,
//! until they leave through the exit plane at the bottom of the bed.
//!
//! - [`Engine`]`<N, T, I, PP>`: one monomorphic loop per normal law `N`, tangential law `T`
//!   (both from `tamis-contact`), integrator `I` (from `tamis-integrate`) and particle–particle
//!   contacts on/off `PP` (off = tracer mode, the single-particle limit of Bridgwater and
//!   Ippolito). Rotation, torques and tangential history exist only when `T` needs them and
//!   `I` integrates rotation: an effect that is off has no storage and no branch.
//! - [`registry`]: the one place where a run's runtime choices ([`LawChoice`],
//!   `tamis_integrate::Scheme`, particle contacts) are matched, once, to a specialised engine.
//! - [`checkpoint`]: bincode checkpoint/restart of the whole engine state (lists, contact
//!   histories, integrator, observers); a restarted run reproduces the uninterrupted one bit
//!   for bit.
//!
//! Forces are summed per particle over its own Verlet list in a fixed order, in fixed-size
//! chunks that rayon may run in parallel: results do not depend on the thread count.
#![warn(missing_docs)]

pub mod checkpoint;
pub mod config;
pub mod energy;
pub mod engine;
pub mod error;
pub mod outcome;
pub mod registry;

pub use config::{SoftConfig, Stepping};
pub use energy::Energy;
pub use engine::{ClassLaws, Engine, MultirateStats, SHIFT_RANGE};
pub use error::SoftError;
pub use outcome::{RunStats, SoftOutcome, StopReason};
pub use registry::{
    EngineVisitor, LawChoice, NormalChoice, PairParams, RunChoice, TangentialChoice, check_choice,
    run, with_engine, with_restored,
};
