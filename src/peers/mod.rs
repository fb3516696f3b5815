//! Cross-code comparison with the peers (LIGGGHTS 3.8): the same scenes, set up identically in
//! both codes, and the quantities that tell whether the two agree.
//!
//! - [`two_body`]: deterministic two-body contacts (head-on, oblique, spinning, resting,
//!   rolling) in both contact classes, with their LIGGGHTS decks;
//! - [`trajectory`]: one sphere through the bed from the same state, collision by collision;
//! - [`scene`]: the whole peers' scene, floor-arrival times over ensembles of perturbed runs.
//!
//! `cargo xtask peers --physics` runs LIGGGHTS on these decks and writes the comparison into
//! `docs/peers.md`; the LIGGGHTS results it produced are kept in `docs/peers/` so that the
//! tests compare against them without LIGGGHTS installed.

pub mod scene;
pub mod trajectory;
pub mod two_body;

/// Why a cross-code case could not be set up, run or read back.
#[derive(Debug, thiserror::Error)]
pub enum PeerError {
    /// The case's set-up is impossible (e.g. a data file without the requested atom).
    #[error("case: {0}")]
    Case(String),
    /// The shared model rejected a material or state.
    #[error(transparent)]
    Core(#[from] tamis_core::CoreError),
    /// A contact-law derivation rejected the case's parameters.
    #[error(transparent)]
    Contact(#[from] tamis_contact::ContactError),
    /// The soft engine failed.
    #[error(transparent)]
    Soft(#[from] tamis_soft::SoftError),
    /// The event engine failed.
    #[error(transparent)]
    Event(#[from] tamis_event::EventError),
    /// A peer's output could not be read.
    #[error("peer output: {0}")]
    Parse(String),
}
