//! Observers of a run, each an implementation of [`tamis_core::Observer`] that either engine
//! reports to: progress lines, the vertical concentration profile (Fig. 4.24).

pub mod profile;
pub mod progress;
