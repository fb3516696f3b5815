//! Validation errors of contact-law parameters and the time-step check.

use std::ops::Bound::{Excluded, Included};

use tamis_core::CoreError;
use thiserror::Error;

/// An invalid contact parameter. Every message names the parameter, its value and the bound.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ContactError {
    /// A parameter failed a shared check (not finite, not positive, negative, outside its
    /// interval, or a time step above t_c/10); the message names it, its value and the bound.
    #[error(transparent)]
    Core(#[from] CoreError),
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
}

/// Checks that a restitution coefficient lies in (0, 1] (Lominé 2007 eq. (3.5)): the laws take
/// ln e, and e = 0 would need infinite damping.
pub(crate) fn restitution(what: &'static str, value: f64) -> Result<f64, CoreError> {
    tamis_core::check_interval(what, value, Excluded(0.0), Included(1.0))
}

/// The time-step check engines call when a scene is built: `dt` (s) must not exceed t_c/10,
/// where `t_c` (s) is the shortest contact duration of the scene's pair classes
/// ([`crate::NormalLaw::contact_time`]). The thesis runs at dt = t_c/100 (Lominé 2007 §3.5.3). The check
/// itself is [`tamis_core::check_time_step`]; this keeps the crate's own entry point.
///
/// # Errors
/// [`ContactError::Core`] holding [`CoreError::TimeStepTooLarge`] naming `dt`, `t_c/10` and
/// `t_c`, or [`CoreError::NotFinite`] / [`CoreError::NotPositive`] naming `"dt"` or `"t_c"`.
pub fn check_time_step(dt: f64, t_c: f64) -> Result<(), ContactError> {
    Ok(tamis_core::check_time_step(dt, t_c)?)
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
            Err(ContactError::Core(CoreError::NotPositive {
                what: "dt",
                value: -1.0
            }))
        );
        assert!(matches!(
            check_time_step(1e-7, f64::NAN),
            Err(ContactError::Core(CoreError::NotFinite { what: "t_c", .. }))
        ));
    }

    #[test]
    fn restitution_bounds() {
        assert!(restitution("e_n", 1.0).is_ok());
        assert!(restitution("e_n", 0.0).is_err());
        let e = restitution("e_n", 1.2).unwrap_err().to_string();
        assert!(e.contains("1.2") && e.contains("(0, 1]"), "{e}");
    }

    #[test]
    fn a_bad_parameter_is_the_core_error_by_name_value_and_bound() {
        let e = crate::Lsd::new(-1.0, 0.0).unwrap_err();
        assert_eq!(
            e,
            ContactError::Core(CoreError::NotPositive {
                what: "LSD normal stiffness k_n (N/m)",
                value: -1.0
            })
        );
        assert_eq!(
            e.to_string(),
            "LSD normal stiffness k_n (N/m) = -1 must be > 0"
        );
        let e = crate::derive::lsd_contact_time(1.2, 2e5, 1e-6).unwrap_err();
        assert_eq!(
            e.to_string(),
            "normal restitution e_n = 1.2 is outside (0, 1]"
        );
        let e = crate::derive::hertz_stiffness(210e9, -1.0, 210e9, 0.3).unwrap_err();
        assert_eq!(
            e.to_string(),
            "Poisson ratio nu_i = -1 is outside (-1, 0.5]"
        );
        let e = crate::Coulomb::new(-0.5, 1e-3).unwrap_err();
        assert_eq!(
            e.to_string(),
            "Coulomb friction coefficient mu = -0.5 must be >= 0"
        );
        // Transparent: shown as the core error, whose (empty) source is forwarded.
        assert!(std::error::Error::source(&e).is_none());
    }
}
