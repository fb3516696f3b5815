//! Observers of the facade: implementations of [`tamis_core::Observer`] that compute an
//! observable of the thesis while an engine runs, so that no driver steps an engine by hand
//! to measure it.

pub mod mixing;
