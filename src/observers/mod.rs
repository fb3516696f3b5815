//! Observers of the facade: implementations of [`tamis_core::Observer`] that either engine
//! reports to while it runs, so that no driver steps an engine by hand to measure something —
//! the mixing index M(t) of chapter 5, the vertical concentration profile (Fig. 4.24), progress
//! lines.

pub mod mixing;
pub mod profile;
pub mod progress;
