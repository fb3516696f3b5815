//! Errors of scene resolution: each names the parameter, its value and the bound, or carries
//! the typed error of the crate that refused the value.

use thiserror::Error;

/// Scene errors; each names the parameter, its value and the bound.
#[derive(Debug, Error)]
pub enum SceneError {
    /// A value is out of range.
    #[error("{what} = {value} is invalid: {bound}")]
    Invalid {
        /// The parameter.
        what: String,
        /// Its value.
        value: f64,
        /// The bound.
        bound: String,
    },
    /// A name (search method, integrator…) that is not one of the valid ones.
    #[error("{what} = {value:?} is not known; valid: {valid}")]
    UnknownName {
        /// The parameter.
        what: String,
        /// The name given.
        value: String,
        /// The valid names, comma-separated.
        valid: String,
    },
    /// Two settings that cannot go together.
    #[error("{what}: {reason}")]
    Conflict {
        /// The settings involved.
        what: String,
        /// Why they conflict, and what to change.
        reason: String,
    },
    /// The blob overlaps the bed.
    #[error(
        "blob {blob} overlaps the bed: particle at z = {z:.6} m is {overlap:.3e} m inside bed sphere {grain} (blob bottom must clear the bed top {bed_top:.6} m)"
    )]
    BlobOverlapsBed {
        /// Blob index.
        blob: usize,
        /// Height of the offending particle, m.
        z: f64,
        /// Overlap depth, m.
        overlap: f64,
        /// Bed sphere index.
        grain: usize,
        /// Bed top, m.
        bed_top: f64,
    },
    /// The scene TOML could not be parsed (the message names the key).
    #[error("scene TOML: {0}")]
    Toml(#[from] toml::de::Error),
    /// The scene could not be rendered as TOML.
    #[error("scene TOML: {0}")]
    TomlWrite(#[from] toml::ser::Error),
    /// The packing generator (bed or blobs) refused its parameters.
    #[error("packing: {0}")]
    Packing(#[from] tamis_packing::PackingError),
    /// A data file could not be used.
    #[error(transparent)]
    Lammps(#[from] crate::io::lammps::LammpsError),
    /// The shared model rejected the state.
    #[error(transparent)]
    Core(#[from] tamis_core::CoreError),
    /// The contact-law derivations rejected a parameter.
    #[error("contact: {0}")]
    Contact(#[from] tamis_contact::ContactError),
    /// The soft engine refused its run settings.
    #[error("soft engine settings: {0}")]
    SoftSettings(#[from] tamis_soft::SoftError),
    /// The time step is too large for the contact time (or not positive).
    #[error("time step: {0}")]
    TimeStep(#[from] tamis_integrate::IntegrateError),
}

/// A [`SceneError::Invalid`].
pub(crate) fn invalid(what: impl Into<String>, value: f64, bound: impl Into<String>) -> SceneError {
    SceneError::Invalid {
        what: what.into(),
        value,
        bound: bound.into(),
    }
}
