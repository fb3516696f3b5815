//! `tamis-validate`: the thesis's figures (Lominé 2007, *Écoulements de particules dans un
//! milieu poreux*, chapters 3–5 and the JSTAT paper of Annex A) as a library.
//!
//! - [`registry`]: one [`FigureSpec`] per numerical figure and table — the thesis's claim
//!   (quoted, with its line in the thesis text), the engine the thesis used, the scenes (built
//!   only through `tamis::scene::Scene`, see [`scenes`]), the observable, the criterion and
//!   the verdict ([`Verdict`]: agrees / disagrees / inconclusive / not attempted).
//! - [`criteria`]: the criteria, every one of which can disagree, judged against standard
//!   errors over seeds; no verdict on fewer than three points; failed points make a figure
//!   inconclusive, never silently dropped.
//! - [`campaign`]: each run a pure function of (scene, seed, probes) under a content-hash key,
//!   written atomically; resumable; a run shared by several figures runs once.
//! - [`probe`]: the extra observables a figure asks for, through the observer seam.
//! - [`ensemble`]: replicas perturbed by 10⁻¹² d, and two ensembles told apart only beyond
//!   that chaotic scatter (multi-rate against plain stepping, `cargo xtask multirate
//!   --ensemble`).
//!
//! Users can run and judge any figure from their own code:
//!
//! ```no_run
//! use tamis_validate::{Campaign, Mode, Results, Size, evaluate, figure};
//! let fig = figure("4.14").expect("registered");
//! let mut results = Results::default();
//! let r = evaluate(&[fig], &Mode::of(Size::Quick), &Campaign::in_memory(2), &mut results)
//!     .expect("in memory");
//! println!("{}: {}", r[0].id, r[0].verdict);
//! ```

pub mod campaign;
pub mod criteria;
pub mod ensemble;
pub mod figures;
pub mod observables;
pub mod probe;
pub mod registry;
pub mod scenes;
pub mod sweeps;
pub mod verdict;

pub use campaign::{Campaign, Results, RunKey, RunRecord, RunSpec, Store, StoreError};
pub use registry::{
    FigureResult, FigureSpec, Judgement, Mode, Plan, PlanPoint, Size, ThesisEngine, evaluate,
};
pub use verdict::{Check, Outcome, Verdict};

/// Every registered figure, in the thesis's order.
pub fn all() -> Vec<&'static FigureSpec> {
    figures::all()
}

/// The figure of id `id` ("4.13", "J9", "T5.1"), if registered.
pub fn figure(id: &str) -> Option<&'static FigureSpec> {
    all().into_iter().find(|f| f.id == id)
}
