//! # tamis
//!
//! Granular flows through porous media, after F. Lominé's 2007 thesis *Écoulements de
//! particules dans un milieu poreux*. This facade re-exports the member crates and holds the
//! scene description ([`scene`]), the percolation driver ([`percolation`]), observers of the
//! thesis's observables ([`observers`]), LAMMPS data-file input ([`io`]) and the cross-code
//! comparison with LIGGGHTS ([`peers`]). The `tamis` command (package `tamis-cli`) runs scene
//! files and writes output folders; this crate is the same thing as a library.
//!
//! ## Example: a scene, its run, its exit times
//!
//! The thesis's percolation experiment (Lominé 2007 chapter 4) on a small bed: ten steel
//! grains released above a Powell packing two bed diameters deep, run on the soft-sphere
//! engine until every grain has left the bottom (or 0.8 s of simulated time).
//!
//! ```
//! use tamis::scene::Scene;
//!
//! let mut scene = Scene::small(2.0, 5.0, 10); // H/D = 2, a 5 D × 5 D base, 10 grains
//! scene.stop.time_cap = 0.8; // s
//! let built = scene.build()?; // validates every choice, generates the bed and the blob
//! let (outcome, summary) = built.run()?;
//!
//! let exits = &outcome.observations().exits; // id, time since release (s), exit x, y (m)
//! assert_eq!(summary.exited, exits.len());
//! assert_eq!(summary.exited + summary.trapped + summary.inside, 10);
//! for e in exits {
//!     assert!(e.time > 0.0 && e.time <= 0.8);
//! }
//! if let Some(t) = summary.mean_exit_time_s {
//!     println!("{} grains out, mean exit time {t:.3} s", summary.exited);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

pub use tamis_analysis as analysis;
pub use tamis_broadphase as broadphase;
pub use tamis_contact as contact;
pub use tamis_core as core;
pub use tamis_event as event;
pub use tamis_harness as harness;
pub use tamis_integrate as integrate;
pub use tamis_packing as packing;
pub use tamis_soft as soft;

pub mod io;
pub mod observers;
pub mod peers;
pub mod percolation;
pub mod scene;
