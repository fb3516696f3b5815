//! # tamis
//!
//! Granular flows through porous media, after F. Lominé's 2007 thesis *Écoulements de
//! particules dans un milieu poreux*. This facade re-exports the member crates and holds the
//! scene description ([`scene`]), the percolation driver ([`percolation`]), observers of the
//! thesis's observables ([`observers`]), LAMMPS data-file input ([`io`]) and the cross-code
//! comparison with LIGGGHTS ([`peers`]).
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
