//! # tamis-event
//!
//! Event-driven inelastic hard-sphere (IHS) engine for particles percolating through a fixed
//! bed under gravity (Lominé 2007 §3.4):
//!
//! - [`operator`]: the collision operator (3.1)–(3.10), rotation optional (off by default);
//! - [`predict`]: contact times — the quadratic (3.12) for moving pairs, the quartic (3.13)
//!   for a moving sphere against a fixed one, planes, cell faces and the exit floor — under the
//!   overlap-and-approach rule of Bannerman et al. (2014);
//! - [`roots`]: root isolation (default) and the classical closed forms for comparison;
//! - [`calendar`]: the event heap with per-particle collision counters;
//! - cells, O(1) moves, bed lists and crossing times come from `tamis-broadphase`
//!   (`Grid`, `DoubleLinkCells`, `BedIndex`, `Grid::exit`);
//! - [`engine`]: [`EventEngine`], with the TC model (3.17), a rest rule and stall detection;
//!   it reports through the `tamis_core::Observer` seam (`run_with`, `step_with`) to its own
//!   `tamis_core::Recorder` and to the caller's observer;
//! - [`scenes`]: seeded random closed boxes for invariant tests and the `energy_drift` example.
//!
//! ```no_run
//! # fn demo(system: tamis_core::System) -> Result<(), tamis_event::EventError> {
//! use tamis_event::{EventConfig, EventEngine};
//! let mut engine = EventEngine::new(
//!     system,
//!     EventConfig::default(),
//!     tamis_core::ObserverConfig::default(),
//!     tamis_core::StopRule::default(),
//! )?;
//! let outcome = engine.run()?;
//! println!("{} events, {:.0} events/s", outcome.events, outcome.events_per_s());
//! # Ok(()) }
//! ```
#![warn(missing_docs)]

pub mod calendar;
pub mod config;
pub mod engine;
pub mod error;
pub mod operator;
pub mod predict;
pub mod roots;
pub mod scenes;

pub use config::{EventConfig, Plane, RestRule, StallRule, TcPairRule};
pub use engine::{EventEngine, EventKindRecord, EventMix, EventOutcome, EventRecord, EventStop};
pub use error::EventError;
pub use roots::RootMethod;
