//! Validation errors of the shared model.

use std::ops::Bound;

use thiserror::Error;

/// An invalid value in the shared model. Every message names the parameter, its value and the
/// bound it violates, and says how to fix it.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CoreError {
    /// A scalar is NaN or infinite.
    #[error("{what} = {value} is not finite: give a finite number")]
    NotFinite {
        /// The parameter.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A vector has a NaN or infinite component.
    #[error("{what} = {value:?} has a non-finite component: give finite coordinates")]
    NotFiniteVector {
        /// The parameter.
        what: &'static str,
        /// Its value.
        value: [f64; 3],
    },
    /// A scalar that must be strictly positive is not.
    #[error("{what} = {value} must be > 0")]
    NotPositive {
        /// The parameter.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A scalar that must not be negative is ([`crate::check_non_negative`]).
    #[error("{what} = {value} must be >= 0")]
    Negative {
        /// The parameter.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A scalar lies outside its closed interval [`min`, `max`] ([`crate::check_in_range`]).
    #[error("{what} = {value} is outside [{min}, {max}]")]
    OutOfRange {
        /// The parameter.
        what: &'static str,
        /// Its value.
        value: f64,
        /// Lower bound, allowed.
        min: f64,
        /// Upper bound, allowed.
        max: f64,
    },
    /// A scalar lies outside an interval with an open or unbounded end
    /// ([`crate::check_interval`]).
    #[error("{what} = {value} is outside {}", interval(.lo, .hi))]
    OutsideInterval {
        /// The parameter.
        what: &'static str,
        /// Its value.
        value: f64,
        /// Lower end.
        lo: Bound<f64>,
        /// Upper end.
        hi: Bound<f64>,
    },
    /// A count lies outside its closed interval [`min`, `max`] ([`crate::check_count`]).
    #[error("{what} = {value} {}", count_bound(*.min, *.max))]
    CountOutOfRange {
        /// The parameter.
        what: &'static str,
        /// Its value.
        value: usize,
        /// Smallest allowed count.
        min: usize,
        /// Largest allowed count; `usize::MAX` for none.
        max: usize,
    },
    /// The domain box is empty or inverted along an axis.
    #[error("domain: hi[{axis}] = {hi} must exceed lo[{axis}] = {lo}")]
    EmptyDomain {
        /// Axis index (0 = x, 1 = y, 2 = z).
        axis: usize,
        /// Lower bound, m.
        lo: f64,
        /// Upper bound, m.
        hi: f64,
    },
    /// A material id does not exist in the table.
    #[error("material id {id} is not in the material table (it has {len} materials)")]
    UnknownMaterial {
        /// The id.
        id: u16,
        /// Number of materials in the table.
        len: usize,
    },
    /// Struct-of-arrays columns have different lengths.
    #[error("{what}: column lengths differ ({detail})")]
    Inconsistent {
        /// Which storage.
        what: &'static str,
        /// What differs.
        detail: String,
    },
    /// A sphere lies outside the domain along a non-periodic axis.
    #[error("{what} {index} at {position:?} lies outside the domain along axis {axis}")]
    OutsideDomain {
        /// "bed sphere" or "particle".
        what: &'static str,
        /// Its index.
        index: usize,
        /// Its position, m.
        position: [f64; 3],
        /// The axis.
        axis: usize,
    },
    /// A time step is too large for the shortest contact ([`crate::check_time_step`]).
    #[error(
        "dt = {dt:e} s exceeds t_c/10 = {limit:e} s (t_c = {t_c:e} s): reduce dt to at most t_c/10 (the thesis uses dt = t_c/100)"
    )]
    TimeStepTooLarge {
        /// The time step, s.
        dt: f64,
        /// The contact duration, s.
        t_c: f64,
        /// `t_c / 10`, s.
        limit: f64,
    },
    /// Serialisation or deserialisation failed.
    #[error("state (de)serialisation failed: {0}")]
    Codec(String),
}

/// `(a, b]`-style text of an interval, `∞` for an unbounded end.
fn interval(lo: &Bound<f64>, hi: &Bound<f64>) -> String {
    let lo = match lo {
        Bound::Included(a) => format!("[{a}"),
        Bound::Excluded(a) => format!("({a}"),
        Bound::Unbounded => "(-∞".to_owned(),
    };
    let hi = match hi {
        Bound::Included(b) => format!("{b}]"),
        Bound::Excluded(b) => format!("{b})"),
        Bound::Unbounded => "∞)".to_owned(),
    };
    format!("{lo}, {hi}")
}

/// The bound of a count; a lower bound alone when there is no upper one.
fn count_bound(min: usize, max: usize) -> String {
    if max == usize::MAX {
        format!("must be >= {min}")
    } else {
        format!("is outside [{min}, {max}]")
    }
}
