//! Validation errors of the neighbour search.

use tamis_core::CoreError;
use thiserror::Error;

/// An invalid input to a neighbour search. Every message names the parameter, its value and the
/// bound it violates.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum BroadphaseError {
    /// A scalar parameter (skin, largest mobile radius, cell size, reach) failed a shared
    /// check; the message names it, its value and the bound.
    #[error(transparent)]
    Core(#[from] CoreError),
    /// A sphere centre has a NaN or infinite coordinate.
    #[error("{what} {index} has position {value:?} with a non-finite coordinate")]
    BadPosition {
        /// "mobile sphere" or "bed sphere".
        what: &'static str,
        /// Its index.
        index: usize,
        /// The position, m.
        value: [f64; 3],
    },
    /// A sphere radius is not finite and strictly positive.
    #[error("{what} {index} has radius {value} m: radii must be finite and > 0")]
    BadRadius {
        /// "mobile sphere" or "bed sphere".
        what: &'static str,
        /// Its index.
        index: usize,
        /// The radius, m.
        value: f64,
    },
    /// A mobile radius exceeds the `max_mobile_radius` the search was built for.
    #[error(
        "mobile sphere {index} has radius {value} m > max_mobile_radius = {max} m the search was built for"
    )]
    RadiusTooLarge {
        /// Its index.
        index: usize,
        /// The radius, m.
        value: f64,
        /// The configured bound, m.
        max: f64,
    },
    /// Position and radius slices have different lengths.
    #[error("{what}: {positions} positions but {radii} radii")]
    LengthMismatch {
        /// Which spheres.
        what: &'static str,
        /// Number of positions.
        positions: usize,
        /// Number of radii.
        radii: usize,
    },
    /// A periodic box length is too small for minimum-image pair search.
    #[error(
        "periodic length along axis {axis} = {length} m is less than twice the interaction range \
         2 x {range} m: the minimum image could miss or double-count pairs; enlarge the box or make \
         the axis non-periodic"
    )]
    PeriodicBoxTooSmall {
        /// Axis (0 = x, 1 = y, 2 = z).
        axis: usize,
        /// Box length along it, m.
        length: f64,
        /// Largest centre-to-centre interaction range, m.
        range: f64,
    },
    /// A periodic box length is smaller than one cell.
    #[error("periodic length along axis {axis} = {length} m is smaller than one cell = {cell} m")]
    BoxSmallerThanCell {
        /// Axis.
        axis: usize,
        /// Box length along it, m.
        length: f64,
        /// Required minimum cell size, m.
        cell: f64,
    },
    /// The grid would need more cells than the limit.
    #[error(
        "grid needs {cells} cells, more than the limit {limit}: use larger cells or a sparse method"
    )]
    TooManyCells {
        /// Cells required.
        cells: u128,
        /// The limit.
        limit: u128,
    },
    /// More spheres than a `u32` index can address.
    #[error("{what}: {count} spheres exceed the u32 index limit")]
    TooManySpheres {
        /// Which spheres.
        what: &'static str,
        /// How many.
        count: usize,
    },
}
