//! Errors of the soft-sphere engine: every message names the particle, the step or the value.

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
        bound: String,
    },
    /// The combination of choices is not in the registry.
    #[error("unsupported combination: {0}")]
    Unsupported(String),
    /// A checkpoint could not be written or read back.
    #[error("checkpoint: {0}")]
    Checkpoint(String),
    /// The shared model rejected the state.
    #[error(transparent)]
    Core(#[from] tamis_core::CoreError),
    /// A contact-law parameter is invalid.
    #[error("contact law: {0}")]
    Contact(String),
    /// The neighbour search failed.
    #[error("neighbour search: {0}")]
    Search(String),
    /// The integrator rejected the time step.
    #[error("integrator: {0}")]
    Integrate(String),
}
