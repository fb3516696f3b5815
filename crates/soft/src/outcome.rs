//! What a run reports: why it stopped, its counters and timings, and the final outcome.

use serde::{Deserialize, Serialize};
use tamis_core::{Observations, System};

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum StopReason {
    /// Every released particle left through the exit plane.
    AllExited,
    /// Every particle still inside had been at rest for the stop rule's `rest_time`.
    RestTrapped,
    /// The stop rule's `time_cap` was reached.
    TimeCap,
    /// The caller's step budget ran out (`run_steps`).
    StepBudget,
    /// The caller's observer had seen what it needs (`tamis_core::Observer::stop_requested`).
    ObserverDone,
}

/// Counters and phase timings of a run. Counters are deterministic; timings are wall-clock.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct RunStats {
    /// Steps taken.
    pub steps: u64,
    /// Σ over steps of the number of mobile particles.
    pub particle_steps: u64,
    /// Contact-list re-filings (one per neighbour-search rebuild with a Verlet list, one per
    /// step with an exact method).
    pub rebuilds: u64,
    /// Re-sorts of the particles along the Morton curve (every
    /// [`RESORT_EVERY`](crate::engine::RESORT_EVERY) rebuilds).
    pub resorts: u64,
    /// Σ over steps of touching particle–grain contacts.
    pub pg_contacts: u64,
    /// Σ over steps of touching particle–particle contacts (each pair counted from both sides).
    pub pp_contacts: u64,
    /// Σ over steps of listed candidate pairs (bed + particle).
    pub candidates: u64,
    /// Largest overlap seen, as a fraction of the particle's diameter.
    pub max_overlap_ratio: f64,
    /// Σ over steps of the particles above the box top (thrown up, still flying: the top is
    /// open).
    #[serde(default)]
    pub above_top: u64,
    /// Wall time in `predict`, s. The phase times add up to the stepping loop's wall time,
    /// measured at every step; its split into phases is measured on every
    /// [`PHASE_EVERY`](crate::engine::PHASE_EVERY)-th step (an estimate, exact in the sum).
    pub t_predict: f64,
    /// Wall time checking and rebuilding the lists, s.
    pub t_lists: f64,
    /// Wall time of the pair forces, s.
    pub t_forces: f64,
    /// Wall time in `correct`, s.
    pub t_correct: f64,
    /// Wall time of the observers and exits, s (including `t_multirate`).
    pub t_observe: f64,
    /// Wall time of multi-rate stepping's own pass (certificates, wake-ups, particles going
    /// free), s; part of `t_observe`.
    #[serde(default)]
    pub t_multirate: f64,
}

impl RunStats {
    /// Total wall time of the stepping phases, s.
    pub fn wall(&self) -> f64 {
        self.t_predict + self.t_lists + self.t_forces + self.t_correct + self.t_observe
    }

    /// Wall nanoseconds per particle-step.
    pub fn ns_per_particle_step(&self) -> f64 {
        if self.particle_steps == 0 {
            0.0
        } else {
            self.wall() * 1e9 / self.particle_steps as f64
        }
    }
}

/// What a finished run returns.
#[derive(Debug, Clone, PartialEq)]
pub struct SoftOutcome {
    /// Everything the standard recorder saw (exits, passages, trapped, samples).
    pub observations: Observations,
    /// Why the run stopped.
    pub stop: StopReason,
    /// Counters and timings.
    pub stats: RunStats,
    /// Final state (the particles still in the box, trapped ones included).
    pub system: System,
}
