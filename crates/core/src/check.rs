//! The shared family of parameter checks.
//!
//! Every tamis crate validates its inputs with these, so a bad value reads the same wherever it
//! is caught: each error names the parameter, its value and the bound ([`CoreError`]). Every
//! check rejects NaN and ±∞ first ([`CoreError::NotFinite`]): parameters are finite numbers,
//! even where the bound itself is unbounded. Each returns the value it accepted, so a check
//! can stand where the value is used: `let d = check_positive("d (m)", d)?;`.
//!
//! Crates wrap [`CoreError`] in their own error as `#[error(transparent)] Core(#[from]
//! CoreError)` and keep their own variants only for what these cannot say (an index into a
//! slice, two parameters in the wrong order, a search structure that does not fit its box).

use std::ops::Bound;

use glam::DVec3;

use crate::CoreError;

/// Checks that `value` is finite.
///
/// ```
/// assert_eq!(tamis_core::check_finite("z0 (m)", 0.5), Ok(0.5));
/// let e = tamis_core::check_finite("z0 (m)", f64::NAN).unwrap_err();
/// assert_eq!(e.to_string(), "z0 (m) = NaN is not finite: give a finite number");
/// ```
///
/// # Errors
/// [`CoreError::NotFinite`] naming `what` and `value`.
pub fn check_finite(what: &'static str, value: f64) -> Result<f64, CoreError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(CoreError::NotFinite { what, value })
    }
}

/// Checks that every component of `v` is finite.
///
/// ```
/// use tamis_core::DVec3;
/// let e = tamis_core::check_finite_vec("g (m/s^2)", DVec3::new(0.0, f64::INFINITY, 0.0));
/// let e = e.unwrap_err().to_string();
/// assert_eq!(e, "g (m/s^2) = [0.0, inf, 0.0] has a non-finite component: give finite coordinates");
/// ```
///
/// # Errors
/// [`CoreError::NotFiniteVector`] naming `what` and the three components.
pub fn check_finite_vec(what: &'static str, v: DVec3) -> Result<DVec3, CoreError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(CoreError::NotFiniteVector {
            what,
            value: [v.x, v.y, v.z],
        })
    }
}

/// Checks that `value` is finite and strictly positive: in (0, ∞).
///
/// ```
/// assert_eq!(tamis_core::check_positive("k_n (N/m)", 2e5), Ok(2e5));
/// let e = tamis_core::check_positive("k_n (N/m)", 0.0).unwrap_err();
/// assert_eq!(e.to_string(), "k_n (N/m) = 0 must be > 0");
/// assert!(tamis_core::check_positive("k_n (N/m)", f64::INFINITY).is_err());
/// ```
///
/// # Errors
/// [`CoreError::NotFinite`], or [`CoreError::NotPositive`] naming `what` and `value`.
pub fn check_positive(what: &'static str, value: f64) -> Result<f64, CoreError> {
    check_finite(what, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(CoreError::NotPositive { what, value })
    }
}

/// Checks that `value` is finite and not negative: in [0, ∞). Zero passes (a zero skin, a
/// zero damping, no friction).
///
/// ```
/// assert_eq!(tamis_core::check_non_negative("mu", 0.0), Ok(0.0));
/// let e = tamis_core::check_non_negative("mu", -0.1).unwrap_err();
/// assert_eq!(e.to_string(), "mu = -0.1 must be >= 0");
/// ```
///
/// # Errors
/// [`CoreError::NotFinite`], or [`CoreError::Negative`] naming `what` and `value`.
pub fn check_non_negative(what: &'static str, value: f64) -> Result<f64, CoreError> {
    check_finite(what, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(CoreError::Negative { what, value })
    }
}

/// Checks that `value` is finite and lies in the **closed** interval [`min`, `max`]: both
/// bounds are allowed. For an open or unbounded end use [`check_interval`].
///
/// ```
/// assert_eq!(tamis_core::check_in_range("e_t", -1.0, -1.0, 1.0), Ok(-1.0));
/// let e = tamis_core::check_in_range("e_t", 1.5, -1.0, 1.0).unwrap_err();
/// assert_eq!(e.to_string(), "e_t = 1.5 is outside [-1, 1]");
/// ```
///
/// # Errors
/// [`CoreError::NotFinite`], or [`CoreError::OutOfRange`] naming `what`, `value`, `min` and
/// `max`.
pub fn check_in_range(
    what: &'static str,
    value: f64,
    min: f64,
    max: f64,
) -> Result<f64, CoreError> {
    debug_assert!(
        min <= max,
        "check_in_range({what}): empty interval [{min}, {max}]"
    );
    check_finite(what, value)?;
    if (min..=max).contains(&value) {
        Ok(value)
    } else {
        Err(CoreError::OutOfRange {
            what,
            value,
            min,
            max,
        })
    }
}

/// Checks that `value` lies in the closed unit interval [0, 1] (a fraction, a probability).
///
/// ```
/// let e = tamis_core::check_unit_interval("packing fraction", 1.2).unwrap_err();
/// assert_eq!(e.to_string(), "packing fraction = 1.2 is outside [0, 1]");
/// ```
///
/// # Errors
/// As [`check_in_range`] with `min = 0`, `max = 1`.
pub fn check_unit_interval(what: &'static str, value: f64) -> Result<f64, CoreError> {
    check_in_range(what, value, 0.0, 1.0)
}

/// Checks that `value` is finite and lies between `lo` and `hi`, each end
/// [`Bound::Included`], [`Bound::Excluded`] or [`Bound::Unbounded`]: the intervals
/// [`check_in_range`] cannot state, such as a restitution coefficient in (0, 1]
/// (Lominé 2007 eq. (3.5)) or a length of at least some multiple of a diameter.
///
/// ```
/// use std::ops::Bound::{Excluded, Included, Unbounded};
/// use tamis_core::check_interval;
/// assert_eq!(check_interval("e_n", 1.0, Excluded(0.0), Included(1.0)), Ok(1.0));
/// let e = check_interval("e_n", 0.0, Excluded(0.0), Included(1.0)).unwrap_err();
/// assert_eq!(e.to_string(), "e_n = 0 is outside (0, 1]");
/// let e = check_interval("lx (m)", 0.001, Included(0.004), Unbounded).unwrap_err();
/// assert_eq!(e.to_string(), "lx (m) = 0.001 is outside [0.004, ∞)");
/// ```
///
/// # Errors
/// [`CoreError::NotFinite`], or [`CoreError::OutsideInterval`] naming `what`, `value` and both
/// ends.
pub fn check_interval(
    what: &'static str,
    value: f64,
    lo: Bound<f64>,
    hi: Bound<f64>,
) -> Result<f64, CoreError> {
    check_finite(what, value)?;
    let above = match lo {
        Bound::Included(a) => value >= a,
        Bound::Excluded(a) => value > a,
        Bound::Unbounded => true,
    };
    let below = match hi {
        Bound::Included(b) => value <= b,
        Bound::Excluded(b) => value < b,
        Bound::Unbounded => true,
    };
    if above && below {
        Ok(value)
    } else {
        Err(CoreError::OutsideInterval {
            what,
            value,
            lo,
            hi,
        })
    }
}

/// Checks that a count lies in the closed interval [`min`, `max`]; pass `usize::MAX` for "no
/// upper bound".
///
/// ```
/// assert_eq!(tamis_core::check_count("count", 10, 1, 1000), Ok(10));
/// let e = tamis_core::check_count("count", 0, 1, 1000).unwrap_err();
/// assert_eq!(e.to_string(), "count = 0 is outside [1, 1000]");
/// let e = tamis_core::check_count("tries", 0, 1, usize::MAX).unwrap_err();
/// assert_eq!(e.to_string(), "tries = 0 must be >= 1");
/// ```
///
/// # Errors
/// [`CoreError::CountOutOfRange`] naming `what`, `value`, `min` and `max`.
pub fn check_count(
    what: &'static str,
    value: usize,
    min: usize,
    max: usize,
) -> Result<usize, CoreError> {
    if (min..=max).contains(&value) {
        Ok(value)
    } else {
        Err(CoreError::CountOutOfRange {
            what,
            value,
            min,
            max,
        })
    }
}

/// Checks that a time step `dt` (s) resolves the shortest contact duration `t_c` (s):
/// `0 < dt <= t_c / 10`. The thesis runs at dt = t_c/100 (Lominé 2007 §3.5.3); beyond t_c/10 a
/// contact spans fewer than ten steps. A relative slack of 1e-9 lets dt = t_c/10 computed
/// elsewhere pass despite round-off. The one implementation behind
/// `tamis_integrate::check_time_step` and `tamis_contact::check_time_step`.
///
/// ```
/// assert!(tamis_core::check_time_step(2.9e-6, 2.9e-5).is_ok());
/// let e = tamis_core::check_time_step(4e-6, 2.9e-5).unwrap_err().to_string();
/// assert!(e.contains("dt = 4e-6 s exceeds t_c/10 = 2.9e-6 s"), "{e}");
/// assert!(tamis_core::check_time_step(f64::NAN, 2.9e-5).is_err());
/// assert!(tamis_core::check_time_step(1e-7, 0.0).is_err());
/// ```
///
/// # Errors
/// [`CoreError::NotFinite`] or [`CoreError::NotPositive`] naming `"dt"` or `"t_c"`, and
/// [`CoreError::TimeStepTooLarge`] naming `dt`, `t_c/10` and `t_c`.
pub fn check_time_step(dt: f64, t_c: f64) -> Result<(), CoreError> {
    check_positive("dt", dt)?;
    check_positive("t_c", t_c)?;
    let limit = t_c / 10.0;
    if dt > limit * (1.0 + 1e-9) {
        return Err(CoreError::TimeStepTooLarge { dt, t_c, limit });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ops::Bound::{Excluded, Included, Unbounded};

    #[test]
    fn every_check_rejects_nan_and_infinity_by_name() {
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let results = [
                check_finite("p", v),
                check_positive("p", v),
                check_non_negative("p", v),
                check_in_range("p", v, -1.0, 1.0),
                check_unit_interval("p", v),
                check_interval("p", v, Unbounded, Unbounded),
            ];
            for r in results {
                assert!(
                    matches!(r, Err(CoreError::NotFinite { what: "p", .. })),
                    "{v}: {r:?}"
                );
            }
        }
    }

    #[test]
    fn bounds_are_inclusive_or_exclusive_as_stated() {
        assert!(check_positive("p", 0.0).is_err());
        assert_eq!(check_non_negative("p", 0.0), Ok(0.0));
        assert_eq!(check_in_range("p", 2.0, 1.0, 2.0), Ok(2.0));
        assert_eq!(check_in_range("p", 1.0, 1.0, 2.0), Ok(1.0));
        assert!(check_in_range("p", 2.0 + 1e-15, 1.0, 2.0).is_err());
        assert!(check_interval("p", 1.0, Included(0.0), Excluded(1.0)).is_err());
        assert!(check_interval("p", -1.0, Excluded(-1.0), Included(0.5)).is_err());
        assert_eq!(
            check_interval("p", 0.5, Excluded(-1.0), Included(0.5)),
            Ok(0.5)
        );
        assert_eq!(check_count("n", 7, 7, 7), Ok(7));
        assert!(check_count("n", 8, 7, 7).is_err());
    }

    #[test]
    fn messages_name_parameter_value_and_bound() {
        let e = check_non_negative("skin (m)", -1e-3)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "skin (m) = -0.001 must be >= 0");
        let e = check_interval("nu", -2.0, Excluded(-1.0), Included(0.5))
            .unwrap_err()
            .to_string();
        assert_eq!(e, "nu = -2 is outside (-1, 0.5]");
        let e = check_interval("h", -2.0, Unbounded, Excluded(-3.0))
            .unwrap_err()
            .to_string();
        assert_eq!(e, "h = -2 is outside (-∞, -3)");
    }
}
