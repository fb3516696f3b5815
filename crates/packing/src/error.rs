//! The packing crate's error type: every message names the parameter, its value and the bound.

use thiserror::Error;

/// Why a packing request was refused. Raised by `validate()` before any work is done; a
/// target that merely cannot be reached is *not* an error (see [`crate::StopReason`]).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PackingError {
    /// A parameter failed a shared check (a count, a length, a dispersion outside its
    /// interval), or the core model refused the result (e.g. an empty domain). Bounds that
    /// follow from other parameters (a box at least four largest diameters wide) are numbers
    /// in the message, with the rule in the parameter's name.
    #[error(transparent)]
    Core(#[from] tamis_core::CoreError),
}

#[cfg(test)]
mod tests {
    use tamis_core::CoreError;

    use crate::powell::MAX_COUNT;
    use crate::{BlobParams, Distribution, PackingError, PowellParams};

    #[test]
    fn a_bad_parameter_is_the_core_error_by_name_value_and_bound() {
        let ok = PowellParams::new(100, 1e-3, (0.01, 0.01));
        let e = PowellParams {
            count: 0,
            ..ok.clone()
        }
        .validate()
        .unwrap_err();
        assert_eq!(
            e,
            PackingError::Core(CoreError::CountOutOfRange {
                what: "count",
                value: 0,
                min: 1,
                max: MAX_COUNT
            })
        );
        assert_eq!(e.to_string(), "count = 0 is outside [1, 100000000]");
        let gaussian = PowellParams {
            dispersion: 0.6,
            distribution: Distribution::Gaussian,
            ..ok.clone()
        };
        let e = gaussian.validate().unwrap_err().to_string();
        assert_eq!(
            e,
            "dispersion (Gaussian distribution) = 0.6 is outside [0, 0.5)"
        );
        let narrow = PowellParams {
            lateral_size: (0.002, 0.01),
            ..ok
        };
        let e = narrow.validate().unwrap_err().to_string();
        assert!(
            e.starts_with("lateral_size.0 (lx, m, >= MIN_LATERAL_DIAMETERS largest diameters) = 0.002 is outside [0.0042"),
            "{e}"
        );
        let blob = BlobParams::new(10, 1e-3, (0.0, 0.0), 0.0);
        let e = BlobParams {
            epsilon: 2e-3,
            ..blob
        }
        .validate()
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "blob epsilon (m, <= the diameter) = 0.002 is outside (0, 0.001]"
        );
        // Transparent: shown as the core error, whose (empty) source is forwarded.
        assert!(std::error::Error::source(&e).is_none());
    }
}
