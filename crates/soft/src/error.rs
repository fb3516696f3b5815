//! Errors of the soft-sphere engine: every message names the particle, the step or the value,
//! and errors of the crates below keep their type (`#[from]`), so callers can match on them and
//! follow the source chain.

use thiserror::Error;

/// What can go wrong when setting up or running the engine.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SoftError {
    /// A particle's state became non-finite (the time step is too large for the stiffness).
    #[error("particle id {id} has a non-finite state at step {step} (t = {time:e} s): reduce dt")]
    NotFinite {
        /// Particle id.
        id: u32,
        /// Step number.
        step: u64,
        /// Simulated time, s.
        time: f64,
    },
    /// A configuration value is out of range.
    #[error("{what} = {value:e} is out of range: {bound}")]
    Config {
        /// The parameter.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The bound it violates.
        bound: &'static str,
    },
    /// The worker-thread pool could not start.
    #[error("threads = {threads}: the thread pool could not start ({reason}); use fewer threads")]
    ThreadPool {
        /// Threads asked for.
        threads: usize,
        /// The pool's own message.
        reason: String,
    },
    /// The neighbour-search key is not in `tamis_broadphase::Method`.
    #[error("unknown neighbour search {key:?}; known: {known}")]
    UnknownSearch {
        /// The key given.
        key: String,
        /// The valid keys, comma-separated.
        known: String,
    },
    /// The integrator is not one the engine is instantiated for.
    #[error("integrator {scheme} is not in the soft engine's registry (use one of {known})")]
    SchemeNotInRegistry {
        /// The scheme's name.
        scheme: &'static str,
        /// The schemes the registry holds, comma-separated.
        known: String,
    },
    /// Rotation was asked for with a tangential law that exerts no torque.
    #[error(
        "rotation without friction (no torque would ever act): leave rotation unset or false, or choose a tangential law"
    )]
    RotationWithoutFriction,
    /// The integrator handed to [`crate::Engine::new`] already holds particles.
    #[error("the integrator {scheme} must be fresh, but holds {particles} particles")]
    IntegratorNotFresh {
        /// The scheme's name.
        scheme: &'static str,
        /// Particles it holds.
        particles: usize,
    },
    /// Two neighbours are further apart in unwrapped coordinates than the shift table covers.
    #[error(
        "particles id {a} and {b} are neighbours {} x {} periods apart in unwrapped coordinates (at most {max})",
        periods[0], periods[1]
    )]
    PeriodicImagesTooFar {
        /// First particle id.
        a: u32,
        /// Second particle id.
        b: u32,
        /// Periods apart along x and y.
        periods: [i32; 2],
        /// The largest supported.
        max: i32,
    },
    /// A checkpoint was written by a different engine type.
    #[error("checkpoint was written by {written}, not {expected}")]
    CheckpointMismatch {
        /// The engine that wrote it (laws, integrator, rotation, particle contacts, version).
        written: String,
        /// The engine restoring it.
        expected: String,
    },
    /// A checkpoint's integrator state does not fit its particles.
    #[error(
        "checkpoint: integrator {scheme} state holds {held} particles, the checkpoint {particles}"
    )]
    CheckpointIntegrator {
        /// The scheme's name.
        scheme: &'static str,
        /// Particles in the integrator state.
        held: usize,
        /// Particles in the checkpoint.
        particles: usize,
    },
    /// The shared model rejected the state, or a checkpoint did not encode or decode.
    #[error(transparent)]
    Core(#[from] tamis_core::CoreError),
    /// A contact-law parameter is invalid.
    #[error(transparent)]
    Contact(#[from] tamis_contact::ContactError),
    /// The neighbour search failed.
    #[error(transparent)]
    Search(#[from] tamis_broadphase::BroadphaseError),
    /// The integrator rejected its input.
    #[error(transparent)]
    Integrate(#[from] tamis_integrate::IntegrateError),
}
