//! Validation errors of contact-law parameters and the time-step check.

use tamis_core::CoreError;
use thiserror::Error;

/// An invalid contact parameter. Every message names the parameter, its value and the bound.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ContactError {
    /// A parameter is NaN or infinite.
    #[error("{what} = {value} is not finite: give a finite number")]
    NotFinite {
        /// The parameter.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A parameter that must be strictly positive is not.
    #[error("{what} = {value} must be > 0")]
    NotPositive {
        /// The parameter.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A parameter that must be non-negative is negative.
    #[error("{what} = {value} must be >= 0")]
    Negative {
        /// The parameter.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A parameter lies outside its allowed interval (bounds described in `range`).
    #[error("{what} = {value} is outside {range}")]
    OutOfRange {
        /// The parameter.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The allowed interval, e.g. "(0, 1]".
        range: &'static str,
    },
    /// The Walton–Braun stiffnesses are in the wrong order.
    #[error(
        "Walton-Braun loading stiffness k1 = {k1} N/m must not exceed unloading stiffness k2 = {k2} N/m (e_n = sqrt(k1/k2) <= 1)"
    )]
    StiffnessOrder {
        /// Loading stiffness, N/m.
        k1: f64,
        /// Unloading stiffness, N/m.
        k2: f64,
    },
    /// The damping is at or above critical, so the closed forms (3.29)–(3.32) do not apply.
    #[error(
        "LSD damping nu_n = {nu_n} N s/m is not below critical 2 sqrt(k_n m_ij) = {critical} N s/m"
    )]
    Overdamped {
        /// Damping, N·s/m.
        nu_n: f64,
        /// Critical damping, N·s/m.
        critical: f64,
    },
    /// The time step is too large for the contact duration.
    #[error("dt = {dt:e} s exceeds t_c/10 = {limit:e} s: reduce dt (the thesis uses dt = t_c/100)")]
    TimeStep {
        /// Requested step, s.
        dt: f64,
        /// t_c/10, s.
        limit: f64,
    },
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(what: &'static str, value: f64) -> Result<f64, ContactError> {
    if !value.is_finite() {
        Err(ContactError::NotFinite { what, value })
    } else if value > 0.0 {
        Ok(value)
    } else {
        Err(ContactError::NotPositive { what, value })
    }
}

/// Checks that `value` is finite and non-negative.
pub(crate) fn non_negative(what: &'static str, value: f64) -> Result<f64, ContactError> {
    if !value.is_finite() {
        Err(ContactError::NotFinite { what, value })
    } else if value >= 0.0 {
        Ok(value)
    } else {
        Err(ContactError::Negative { what, value })
    }
}

/// Checks that a restitution coefficient lies in (0, 1].
pub(crate) fn restitution(what: &'static str, value: f64) -> Result<f64, ContactError> {
    if value.is_finite() && value > 0.0 && value <= 1.0 {
        Ok(value)
    } else if !value.is_finite() {
        Err(ContactError::NotFinite { what, value })
    } else {
        Err(ContactError::OutOfRange {
            what,
            value,
            range: "(0, 1]",
        })
    }
}

/// The time-step check engines call when a scene is built: `dt` (s) must not exceed t_c/10,
/// where `t_c` (s) is the shortest contact duration of the scene's pair classes
/// ([`crate::NormalLaw::contact_time`]). The thesis runs at dt = t_c/100 (§3.5.3). The check
/// itself is [`tamis_core::check_time_step`]; this maps its errors to [`ContactError`].
///
/// # Errors
/// [`ContactError::TimeStep`] naming both values, or [`ContactError::NotFinite`] /
/// [`ContactError::NotPositive`] when `dt` or `t_c` is not a positive number.
pub fn check_time_step(dt: f64, t_c: f64) -> Result<(), ContactError> {
    tamis_core::check_time_step(dt, t_c).map_err(|e| match e {
        CoreError::TimeStepTooLarge { dt, limit, .. } => ContactError::TimeStep { dt, limit },
        CoreError::NotFinite { what, value } => ContactError::NotFinite { what, value },
        CoreError::NotPositive { what, value } => ContactError::NotPositive { what, value },
        // The check returns no other variant; name the step and its bound all the same.
        _ => ContactError::OutOfRange {
            what: "dt",
            value: dt,
            range: "(0, t_c/10]",
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_step_error_names_both_values() {
        let e = check_time_step(4e-6, 2.9e-5).unwrap_err();
        let s = e.to_string();
        assert!(s.contains("dt = 4e-6 s"), "{s}");
        assert!(s.contains("t_c/10 = 2.9e-6 s"), "{s}");
        assert!(check_time_step(2.9e-6, 2.9e-5).is_ok());
        assert_eq!(
            check_time_step(-1.0, 2.9e-5),
            Err(ContactError::NotPositive {
                what: "dt",
                value: -1.0
            })
        );
        assert!(matches!(
            check_time_step(1e-7, f64::NAN),
            Err(ContactError::NotFinite { what: "t_c", .. })
        ));
    }

    #[test]
    fn restitution_bounds() {
        assert!(restitution("e_n", 1.0).is_ok());
        assert!(restitution("e_n", 0.0).is_err());
        let e = restitution("e_n", 1.2).unwrap_err().to_string();
        assert!(e.contains("1.2") && e.contains("(0, 1]"), "{e}");
    }
}
