//! Errors of the analysis crate: every message names what was wrong, with its value or bound.

use thiserror::Error;

/// What went wrong while analysing data.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AnalysisError {
    /// No data at all.
    #[error("{what}: no points given")]
    Empty {
        /// The input that was empty.
        what: &'static str,
    },
    /// Too few points for the estimator.
    #[error("{what}: {got} points given, at least {need} needed")]
    TooFew {
        /// The input that was too short.
        what: &'static str,
        /// Number of points given.
        got: usize,
        /// Minimum number the estimator needs.
        need: usize,
    },
    /// Two inputs that must pair up have different lengths.
    #[error("{what}: lengths differ ({left} vs {right})")]
    LengthMismatch {
        /// The pair of inputs.
        what: &'static str,
        /// Length of the first input.
        left: usize,
        /// Length of the second input.
        right: usize,
    },
    /// A value of a data series is NaN or infinite (scalar parameters: [`Self::Core`]).
    #[error("{what}[{index}] = {value} is not finite")]
    NotFinite {
        /// The input holding the value.
        what: &'static str,
        /// Its position.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A time of a data series is negative (scalar parameters: [`Self::Core`]).
    #[error("{what}[{index}] = {value} is negative")]
    Negative {
        /// The input holding the value.
        what: &'static str,
        /// Its position.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A scalar parameter failed a shared check (not finite, not positive, negative, outside
    /// its interval, a count out of range); the message names it, its value and the bound.
    #[error(transparent)]
    Core(#[from] tamis_core::CoreError),
    /// The data are valid numbers but carry no information for the estimator
    /// (all times equal, a curve that never rises, zero variance...).
    #[error("{what}: {detail}")]
    Degenerate {
        /// The estimator or input.
        what: &'static str,
        /// Why it is degenerate, with the numbers.
        detail: String,
    },
    /// A fit could not start or ended without a usable optimum.
    #[error("{what} fit failed: {detail}")]
    FitFailed {
        /// The model being fitted.
        what: &'static str,
        /// Why.
        detail: String,
    },
}

/// Checks that `v` is non-empty and every value is finite.
pub(crate) fn check_all_finite(what: &'static str, v: &[f64]) -> Result<(), AnalysisError> {
    if v.is_empty() {
        return Err(AnalysisError::Empty { what });
    }
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(AnalysisError::NotFinite {
            what,
            index,
            value: v[index],
        }),
        None => Ok(()),
    }
}

/// Checks that every value is finite and non-negative (times).
pub(crate) fn check_times(what: &'static str, v: &[f64]) -> Result<(), AnalysisError> {
    check_all_finite(what, v)?;
    match v.iter().position(|&x| x < 0.0) {
        Some(index) => Err(AnalysisError::Negative {
            what,
            index,
            value: v[index],
        }),
        None => Ok(()),
    }
}

/// Checks two slices pair up.
pub(crate) fn check_same_len(what: &'static str, a: usize, b: usize) -> Result<(), AnalysisError> {
    if a == b {
        Ok(())
    } else {
        Err(AnalysisError::LengthMismatch {
            what,
            left: a,
            right: b,
        })
    }
}

/// The range `(min, max)` of the (finite) times `t`, or [`AnalysisError::Degenerate`] for
/// `what` when every time is the same.
pub(crate) fn time_span(what: &'static str, t: &[f64]) -> Result<(f64, f64), AnalysisError> {
    let lo = t.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = t.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if hi > lo {
        Ok((lo, hi))
    } else {
        Err(AnalysisError::Degenerate {
            what,
            detail: format!("all {} times are equal ({lo} s)", t.len()),
        })
    }
}

/// Checks there are at least `need` points.
pub(crate) fn check_len(what: &'static str, got: usize, need: usize) -> Result<(), AnalysisError> {
    if got == 0 {
        Err(AnalysisError::Empty { what })
    } else if got < need {
        Err(AnalysisError::TooFew { what, got, need })
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use tamis_core::CoreError;

    use super::AnalysisError;
    use crate::geometry::pore_volume;
    use crate::mixing::{MixingOptions, Sampling, Species, rose_index};

    #[test]
    fn a_bad_parameter_is_the_core_error_by_name_value_and_bound() {
        let e = pore_volume(-1e-3).unwrap_err();
        assert_eq!(
            e,
            AnalysisError::Core(CoreError::NotPositive {
                what: "bed diameter D (m)",
                value: -1e-3
            })
        );
        assert_eq!(e.to_string(), "bed diameter D (m) = -0.001 must be > 0");
        let x = [0.0, 1.0, 2.0, 3.0];
        let s = Species::new(&x, &x, 1.0);
        let opts = MixingOptions {
            sampling: Sampling::Samples(9),
            ..Default::default()
        };
        let e = rose_index(s, s, &opts).unwrap_err().to_string();
        assert_eq!(
            e,
            "number of samples K (at most the number of particles) = 9 is outside [2, 8]"
        );
        let opts = MixingOptions {
            sampling: Sampling::SampleMass(0.5),
            ..Default::default()
        };
        let e = rose_index(s, s, &opts).unwrap_err();
        assert_eq!(
            e.to_string(),
            "sample mass m0 (kg, m_min < m0 < M_a, Lominé 2007 eq. (5.11)) = 0.5 is outside (1, 4)"
        );
        // Transparent: shown as the core error, whose (empty) source is forwarded.
        assert!(std::error::Error::source(&e).is_none());
    }
}
