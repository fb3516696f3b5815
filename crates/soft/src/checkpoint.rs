//! Checkpoint and restart (bincode): the whole engine state — particles, contact lists with
//! their histories (inline in the list entries), integrator state, observers' state, counters —
//! so that a restarted run reproduces the uninterrupted one bit for bit.
//!
//! The snapshot holds the engine's state parts as they are (the particle columns, the contact
//! lists, what the observers watch, the clock, the counters), so a new field of a part needs no
//! edit here. The integrator's own state (velocity Verlet's last accelerations, Störmer's
//! x(t) − x(t − dt), Gear's higher derivatives and the dt they are scaled with) is saved whole
//! through `Integrator::save` and put back with `Integrator::load`, so every scheme restarts
//! exactly.
//!
//! The neighbour search is rebuilt from the restored positions; the engine's own lists and
//! displacement references are restored as they were, and contact sums run in partner order
//! over touching pairs only, so the trajectory does not depend on when the search last ran.

use serde::{Deserialize, Serialize};
use tamis_contact::{ContactHistory, NormalLaw, TangentialLaw};
use tamis_core::{Bed, Domain, MaterialTable};
use tamis_integrate::Integrator;

use crate::engine::lists::ContactLists;
use crate::engine::state::{Clock, Columns, Watch};
use crate::{ClassLaws, Engine, RunStats, SoftConfig, SoftError};

/// Version 5: the state parts replace the field-by-field snapshot; the observers' state is the
/// standard recorder's.
const VERSION: u32 = 5;

/// Which engine type wrote a snapshot; a restore into another type is refused.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Kind {
    version: u32,
    integrator: String,
    pp: bool,
    rotation: bool,
}

impl std::fmt::Display for Kind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "integrator {} (rotation {}, particle contacts {}, version {})",
            self.integrator, self.rotation, self.pp, self.version
        )
    }
}

#[derive(Serialize, Deserialize)]
#[serde(
    bound = "H: Serialize + serde::de::DeserializeOwned, S: Serialize + serde::de::DeserializeOwned"
)]
struct Snapshot<H, S> {
    kind: Kind,
    integ: S,
    cfg: SoftConfig,
    domain: Domain,
    materials: MaterialTable,
    bed: Bed,
    cols: Columns,
    lists: ContactLists<H>,
    watch: Watch,
    clock: Clock,
    stats: RunStats,
}

impl<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool> Engine<N, T, I, PP> {
    fn kind() -> Kind {
        Kind {
            version: VERSION,
            integrator: I::NAME.into(),
            pp: PP,
            rotation: I::ROTATION,
        }
    }

    /// Encodes the engine state.
    ///
    /// # Errors
    /// [`SoftError::Core`] on an encoding failure.
    pub fn checkpoint(&self) -> Result<Vec<u8>, SoftError> {
        #[derive(Serialize)]
        #[serde(bound = "H: Serialize, S: Serialize")]
        struct SnapshotRef<'a, H, S> {
            kind: Kind,
            integ: S,
            cfg: &'a SoftConfig,
            domain: &'a Domain,
            materials: &'a MaterialTable,
            bed: &'a Bed,
            cols: &'a Columns,
            lists: &'a ContactLists<H>,
            watch: &'a Watch,
            clock: &'a Clock,
            stats: &'a RunStats,
        }
        let s = SnapshotRef::<ContactHistory<N, T>, I::Saved> {
            kind: Self::kind(),
            integ: self.integ.save(),
            cfg: &self.cfg,
            domain: &self.domain,
            materials: &self.materials,
            bed: &self.bed,
            cols: &self.cols,
            lists: &self.lists,
            watch: &self.watch,
            clock: &self.clock,
            stats: &self.stats,
        };
        Ok(tamis_core::encode(&s)?)
    }

    /// Rebuilds an engine from [`Engine::checkpoint`] bytes, with the same laws, a fresh
    /// integrator of the same scheme (its state is loaded from the checkpoint) and a
    /// neighbour-search method (the counters and timings continue from the checkpoint).
    ///
    /// # Errors
    /// [`SoftError::Core`] when the bytes do not decode; [`SoftError::CheckpointMismatch`] when
    /// they were written by a different engine type (integrator, rotation, particle contacts,
    /// version); [`SoftError::CheckpointIntegrator`] or [`SoftError::Integrate`] when the
    /// integrator state does not fit the particles.
    pub fn restore(
        bytes: &[u8],
        laws: ClassLaws<N, T>,
        integ: I,
        method: tamis_broadphase::Method,
    ) -> Result<Self, SoftError> {
        let s: Snapshot<ContactHistory<N, T>, I::Saved> = tamis_core::decode(bytes)?;
        if s.kind != Self::kind() {
            return Err(SoftError::CheckpointMismatch {
                written: s.kind.to_string(),
                expected: Self::kind().to_string(),
            });
        }
        // An engine of the right shape over the snapshot's particles, then every part from the
        // snapshot.
        let particles = s.cols.clone().into_particles(I::ROTATION);
        let system = tamis_core::System {
            domain: s.domain,
            materials: s.materials,
            bed: s.bed,
            particles,
            time: s.clock.t0,
        };
        let mut e = Self::new(system, laws, integ, method, s.cfg)?;
        e.integ.load(s.integ)?;
        if e.integ.len() != s.cols.len() {
            return Err(SoftError::CheckpointIntegrator {
                scheme: I::NAME,
                held: e.integ.len(),
                particles: s.cols.len(),
            });
        }
        e.cols = s.cols;
        e.lists = s.lists;
        e.watch = s.watch;
        e.clock = s.clock;
        e.stats = s.stats;
        e.resync_search()?;
        Ok(e)
    }
}
