//! Errors of scene resolution: each names the parameter (as its scene-file key path, e.g.
//! `contact.e_pg`), its value and the bound, or carries the typed error of the crate that
//! refused the value under the key it came from ([`SceneError::At`]).

use thiserror::Error;

/// Scene errors; each names the parameter by its scene-file key path, its value and the bound.
#[derive(Debug, Error)]
pub enum SceneError {
    /// A value is out of range.
    #[error("{what} = {value} is invalid: {bound}")]
    Invalid {
        /// The key path, as the scene file spells it (`contact.e_pg`, `blobs[0].count`).
        what: String,
        /// Its value.
        value: f64,
        /// The bound, with the unit, and how to fix it.
        bound: String,
    },
    /// A name (search method, integrator…) that is not one of the valid ones.
    #[error("{what} = {value:?} is not known; valid: {valid}")]
    UnknownName {
        /// The key path.
        what: String,
        /// The name given.
        value: String,
        /// The valid names, comma-separated.
        valid: String,
    },
    /// Two settings that cannot go together.
    #[error("{what}: {reason}")]
    Conflict {
        /// The settings involved, as `key = value` phrases.
        what: String,
        /// Why they conflict, and what to change.
        reason: String,
        /// The key paths involved, the one to point at first.
        keys: Vec<String>,
    },
    /// Another crate refused the value at `key` (its own error says why).
    #[error("{key}: {source}")]
    At {
        /// The key path whose value was refused.
        key: String,
        /// The refusal.
        source: Box<SceneError>,
    },
    /// The blob overlaps the bed.
    #[error(
        "blob {blob} overlaps the bed: particle at z = {z:.6} m is {overlap:.3e} m inside bed sphere {grain} (blob bottom must clear the bed top {bed_top:.6} m; raise blobs[{blob}].gap)"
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
    /// The scene file could not be read (syntax, unknown key, wrong type), with its location.
    #[error(transparent)]
    File(Box<super::SceneFileError>),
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
    /// The event engine refused its settings.
    #[error("event engine settings: {0}")]
    EventSettings(#[from] tamis_event::EventError),
    /// The time step is too large for the contact time (or not positive).
    #[error("time step: {0}")]
    TimeStep(#[from] tamis_integrate::IntegrateError),
}

impl SceneError {
    /// The key paths the error concerns, the one to point at first; empty when the error is
    /// about no single key (a state a data file describes, say).
    pub fn keys(&self) -> Vec<String> {
        match self {
            SceneError::Invalid { what, .. } | SceneError::UnknownName { what, .. } => {
                vec![what.clone()]
            }
            SceneError::Conflict { keys, .. } => keys.clone(),
            SceneError::At { key, .. } => vec![key.clone()],
            SceneError::BlobOverlapsBed { blob, .. } => vec![format!("blobs[{blob}].gap")],
            SceneError::File(e) => e.key().map(str::to_string).into_iter().collect(),
            _ => Vec::new(),
        }
    }

    /// Wraps `self` as refused at `key` (unless it already names a key).
    pub(crate) fn at(self, key: impl Into<String>) -> SceneError {
        if self.keys().is_empty() {
            SceneError::At {
                key: key.into(),
                source: Box::new(self),
            }
        } else {
            self
        }
    }
}

/// A [`SceneError::Invalid`].
pub(crate) fn invalid(what: impl Into<String>, value: f64, bound: impl Into<String>) -> SceneError {
    SceneError::Invalid {
        what: what.into(),
        value,
        bound: bound.into(),
    }
}

/// A [`SceneError::Conflict`] of `keys`.
pub(crate) fn conflict(
    keys: &[&str],
    what: impl Into<String>,
    reason: impl Into<String>,
) -> SceneError {
    SceneError::Conflict {
        what: what.into(),
        reason: reason.into(),
        keys: keys.iter().map(|k| k.to_string()).collect(),
    }
}
