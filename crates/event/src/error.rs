//! Errors of the event engine. Messages name the parameter, its value and the bound.

use tamis_core::CoreError;

/// What can go wrong when building or running an [`EventEngine`](crate::EventEngine).
#[derive(Debug, thiserror::Error)]
pub enum EventError {
    /// The system failed core validation.
    #[error(transparent)]
    Core(#[from] CoreError),
    /// The shared cell structures refused the scene (e.g. a periodic box shorter than twice
    /// the bed radius plus the particle radius).
    #[error(transparent)]
    Broadphase(#[from] tamis_broadphase::BroadphaseError),
    /// A parameter outside its admissible range.
    #[error("{what} = {value} is outside [{min}, {max}]")]
    OutOfRange {
        /// The parameter.
        what: String,
        /// Its value.
        value: f64,
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
    /// Two spheres overlap at start by more than the tolerance.
    #[error(
        "initial overlap: {what} overlap by {overlap:e} m = {relative:e} of their contact distance, \
         above the tolerance {tolerance:e}"
    )]
    InitialOverlap {
        /// Which spheres (`particle 3 and bed sphere 17`).
        what: String,
        /// Overlap depth, m.
        overlap: f64,
        /// Overlap relative to the contact distance.
        relative: f64,
        /// Allowed relative overlap.
        tolerance: f64,
    },
    /// The domain is not laterally periodic and bounded in z.
    #[error(
        "the event engine needs a domain periodic in x and y and bounded in z; got periodic = {0:?}"
    )]
    Domain([bool; 3]),
    /// The run stalled: the clock stopped advancing (inelastic collapse or a livelock).
    #[error(
        "stall at t = {time} s: {events} events advanced the clock by only {span:e} s \
         (mean interval {mean:e} s < {min_interval:e} s): inelastic collapse — enable the TC \
         model (t_c > 0) and/or the rest rule"
    )]
    Stall {
        /// Clock, s.
        time: f64,
        /// Events in the window.
        events: u64,
        /// Clock advance over the window, s.
        span: f64,
        /// Mean interval, s.
        mean: f64,
        /// The configured minimum mean interval, s.
        min_interval: f64,
    },
}

/// `Ok` if `value` is finite and in `[min, max]`, else [`EventError::OutOfRange`] naming it.
pub(crate) fn check_range(what: &str, value: f64, min: f64, max: f64) -> Result<(), EventError> {
    if value.is_finite() && value >= min && value <= max {
        Ok(())
    } else {
        Err(EventError::OutOfRange {
            what: what.to_string(),
            value,
            min,
            max,
        })
    }
}
