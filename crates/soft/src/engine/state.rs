//! The engine's state, grouped into a few serialisable parts (the checkpoint holds these parts,
//! not a mirror of the engine's fields).

use serde::{Deserialize, Serialize};
use tamis_core::morton::permuted;
use tamis_core::{DVec3, Particles, Recorder};

/// The mobile particles, struct of arrays in the engine's (Morton) order, with the
/// accelerations of the last force pass. `omega` and `alpha` are empty without rotation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Columns {
    pub(crate) id: Vec<u32>,
    pub(crate) pos: Vec<DVec3>,
    pub(crate) vel: Vec<DVec3>,
    pub(crate) omega: Vec<DVec3>,
    pub(crate) radius: Vec<f64>,
    pub(crate) mass: Vec<f64>,
    pub(crate) material: Vec<u16>,
    pub(crate) acc: Vec<DVec3>,
    pub(crate) alpha: Vec<DVec3>,
}

impl Columns {
    /// The columns of `p`, with zero accelerations; `omega` and `alpha` only with `rotation`
    /// (a missing `omega` starts at rest).
    pub(crate) fn from_particles(p: Particles, rotation: bool) -> Self {
        let n = p.len();
        let Particles {
            id,
            pos,
            vel,
            omega,
            radius,
            mass,
            material,
        } = p;
        let (omega, alpha) = if rotation {
            (
                omega.unwrap_or_else(|| vec![DVec3::ZERO; n]),
                vec![DVec3::ZERO; n],
            )
        } else {
            (Vec::new(), Vec::new())
        };
        Self {
            id,
            pos,
            vel,
            omega,
            radius,
            mass,
            material,
            acc: vec![DVec3::ZERO; n],
            alpha,
        }
    }

    /// The particles, ending the columns.
    pub(crate) fn into_particles(self, rotation: bool) -> Particles {
        Particles {
            id: self.id,
            pos: self.pos,
            vel: self.vel,
            omega: rotation.then_some(self.omega),
            radius: self.radius,
            mass: self.mass,
            material: self.material,
        }
    }

    pub(crate) fn len(&self) -> usize {
        self.pos.len()
    }

    pub(crate) fn swap_remove(&mut self, i: usize, rotation: bool) {
        self.id.swap_remove(i);
        self.pos.swap_remove(i);
        self.vel.swap_remove(i);
        if rotation {
            self.omega.swap_remove(i);
            self.alpha.swap_remove(i);
        }
        self.radius.swap_remove(i);
        self.mass.swap_remove(i);
        self.material.swap_remove(i);
        self.acc.swap_remove(i);
    }

    pub(crate) fn permute(&mut self, order: &[usize], rotation: bool) {
        self.id = permuted(&self.id, order);
        self.pos = permuted(&self.pos, order);
        self.vel = permuted(&self.vel, order);
        if rotation {
            self.omega = permuted(&self.omega, order);
            self.alpha = permuted(&self.alpha, order);
        }
        self.radius = permuted(&self.radius, order);
        self.mass = permuted(&self.mass, order);
        self.material = permuted(&self.material, order);
        self.acc = permuted(&self.acc, order);
    }
}

/// What the engine watches for its own records: first passages, the trapping rule's anchors,
/// and the standard [`Recorder`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Watch {
    /// Per particle: already below the first-passage plane.
    pub(crate) passed: Vec<bool>,
    /// Per particle: since when it has stayed within `rest_radius` of its anchor, s (NaN
    /// before the first rest check).
    pub(crate) rest_since: Vec<f64>,
    /// Per particle: the trapping rule's anchor.
    pub(crate) rest_ref: Vec<DVec3>,
    /// Time of the next rest check, s.
    pub(crate) next_rest: f64,
    /// Whether every particle met the trapping rule at the last rest check.
    pub(crate) all_at_rest: bool,
    /// Exits, passages, trapped particles and moment samples.
    pub(crate) recorder: Recorder,
    /// Per particle: the first step at which multi-rate stepping may try to let it go free
    /// (unused with plain stepping).
    pub(crate) try_free: Vec<u64>,
    /// Per particle: steps to wait after the next refused attempt to go free (doubled at each
    /// refusal, reset by a contact).
    pub(crate) backoff: Vec<u32>,
}

impl Watch {
    pub(crate) fn swap_remove(&mut self, i: usize) {
        self.passed.swap_remove(i);
        self.rest_since.swap_remove(i);
        self.rest_ref.swap_remove(i);
        self.try_free.swap_remove(i);
        self.backoff.swap_remove(i);
    }

    pub(crate) fn permute(&mut self, order: &[usize]) {
        self.passed = permuted(&self.passed, order);
        self.rest_since = permuted(&self.rest_since, order);
        self.rest_ref = permuted(&self.rest_ref, order);
        self.try_free = permuted(&self.try_free, order);
        self.backoff = permuted(&self.backoff, order);
    }
}

/// Simulated time as `t0 + step · dt`: a product, not a running sum, so that time carries no
/// accumulated round-off.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct Clock {
    pub(crate) t0: f64,
    pub(crate) step: u64,
}

/// The energy ledger since t = 0, J: what the contacts dissipated, split by slot, and what the
/// exited particles carried away (accumulated only with
/// [`SoftConfig::track_dissipation`](crate::SoftConfig::track_dissipation); zero otherwise).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct Ledger {
    /// By the normal laws (dashpot, and what the max(0, ·) clamp of (3.33) removes), J.
    pub(crate) normal: f64,
    /// By the tangential laws (Coulomb sliding, springs dropped at separation), J.
    pub(crate) tangential: f64,
    /// Kinetic + potential energy of the particles at their exit, J.
    pub(crate) exited: f64,
}

/// Steps between two steps whose phases are timed one by one ([`crate::RunStats`]' phase times
/// are those samples scaled to the measured total). Odd, so that
/// the timed steps run through every residue of the engine's other periods (multi-rate's
/// attempts to go free every 32 steps, the re-filings they cause at the next step).
pub const PHASE_EVERY: u64 = 17;

/// Wall time of the stepping loop, measured at every step, and its split into phases
/// (predict, lists, forces, correct, observers, and the multi-rate pass within the observers),
/// measured on every [`PHASE_EVERY`]-th step. [`crate::RunStats`]' phase times are the
/// sampled ones scaled to the total, so they add up to the measured wall time.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct PhaseClock {
    pub(crate) total: f64,
    pub(crate) sampled: [f64; 6],
    /// Whether the current step is one whose phases are timed.
    pub(crate) timed: bool,
}

impl PhaseClock {
    /// Writes the scaled phase times into `s`.
    pub(crate) fn write(&self, s: &mut crate::RunStats) {
        let sum: f64 = self.sampled[..5].iter().sum();
        if sum <= 0.0 {
            return;
        }
        let k = self.total / sum;
        for (field, x) in PHASES.iter().zip(self.sampled) {
            *field(s) = x * k;
        }
    }

    /// The clock that continues the phase times of a restored run.
    pub(crate) fn resume(s: &crate::RunStats) -> Self {
        let mut s = *s;
        let sampled = PHASES.map(|field| *field(&mut s));
        Self {
            total: sampled[..5].iter().sum(),
            sampled,
            timed: false,
        }
    }
}

/// [`crate::RunStats`]' phase times in [`PhaseClock::sampled`]'s order.
const PHASES: [fn(&mut crate::RunStats) -> &mut f64; 6] = [
    |s| &mut s.t_predict,
    |s| &mut s.t_lists,
    |s| &mut s.t_forces,
    |s| &mut s.t_correct,
    |s| &mut s.t_observe,
    |s| &mut s.t_multirate,
];

#[cfg(test)]
mod phase_tests {
    use super::PhaseClock;
    use crate::RunStats;

    #[test]
    fn sampled_phases_are_scaled_to_the_measured_total() {
        let mut c = PhaseClock {
            total: 10.0,
            sampled: [0.1, 0.2, 0.3, 0.3, 0.1, 0.05],
            timed: false,
        };
        let mut s = RunStats::default();
        c.write(&mut s);
        assert!((s.wall() - 10.0).abs() < 1e-12, "{}", s.wall());
        assert!((s.t_forces - 3.0).abs() < 1e-12);
        // The multi-rate pass is part of the observers' time, scaled alike.
        assert!((s.t_multirate - 0.5).abs() < 1e-12 && s.t_multirate < s.t_observe);
        // A restored run continues the same split.
        let mut r = PhaseClock::resume(&s);
        r.total += 10.0;
        r.write(&mut s);
        assert!((s.wall() - 20.0).abs() < 1e-9 && (s.t_forces - 6.0).abs() < 1e-9);
        // Before any timed step, nothing is invented.
        c.sampled = [0.0; 6];
        let mut z = RunStats::default();
        c.write(&mut z);
        assert_eq!(z, RunStats::default());
    }
}
