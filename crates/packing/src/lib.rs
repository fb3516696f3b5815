//! # tamis-packing
//!
//! Random packings of spheres by Powell's sequential deposition (Powell 1980; Lominé 2007
//! §3.3), and their statistics.
//!
//! - [`generate`] builds a bed on the floor `z = 0` of a laterally periodic box from
//!   [`PowellParams`]: seed, first layer (floor + two contacts), then every sphere in exact
//!   contact with three placed ones at the lowest admissible site of a work zone ≈ D/5 thick.
//!   The result is a [`Packing`] (centres, radii, domain, [`PackingReport`]) that converts
//!   into a [`tamis_core::Bed`].
//! - [`blob()`] builds the cube-shaped blob of small particles (diameter `d`, built with
//!   `d + ε` then shrunk so no two touch) and [`blob_pair`] the two blobs of chapter 5.
//! - [`stats`] measures packing fraction (bulk and profile), coordination, overlaps, g(r),
//!   porosity.
//!
//! Units are SI (metres). No I/O; the same parameters and seed give bit-identical output.
#![warn(missing_docs)]

pub mod blob;
pub mod error;
mod first_layer;
mod grid;
pub mod powell;
pub mod radius;
mod random_sphere;
mod sites;
pub mod stats;
pub mod trilateration;

pub use blob::{Blob, BlobParams, blob, blob_pair};
pub use error::PackingError;
pub use powell::{Packing, PackingReport, PowellParams, Selection, StopReason, generate};
pub use radius::{DiameterSampler, Distribution};
