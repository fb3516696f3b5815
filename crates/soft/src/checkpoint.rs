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
use crate::engine::multirate::FreeSet;
use crate::engine::state::{Clock, Columns, Ledger, Watch};
use crate::{ClassLaws, Engine, RunStats, SoftConfig, SoftError};

/// Checkpoint format version. Version 6: the contacts' dissipated energy
/// ([`crate::Energy::dissipated_normal`], [`crate::Energy::dissipated_tangential`]),
/// `SoftConfig::track_dissipation`, and the law names in the engine kind. Version 5:
/// the state parts replace the field-by-field snapshot; the observers' state is the standard
/// recorder's.
pub const VERSION: u32 = 8;

/// Which engine type wrote a snapshot; a restore into another type is refused.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Kind {
    version: u32,
    normal: String,
    tangential: String,
    integrator: String,
    pp: bool,
    rotation: bool,
}

impl std::fmt::Display for Kind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "laws {} + {}, integrator {} (rotation {}, particle contacts {}, version {})",
            self.normal, self.tangential, self.integrator, self.rotation, self.pp, self.version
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
    ledger: Ledger,
    free: FreeSet,
}

impl<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool> Engine<N, T, I, PP> {
    fn kind() -> Kind {
        Kind {
            version: VERSION,
            normal: N::NAME.into(),
            tangential: T::NAME.into(),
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
            ledger: &'a Ledger,
            free: &'a FreeSet,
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
            ledger: &self.ledger,
            free: &self.free,
        };
        Ok(tamis_core::encode(&s)?)
    }

    /// Rebuilds an engine from [`Engine::checkpoint`] bytes, with the same laws, a fresh
    /// integrator of the same scheme (its state is loaded from the checkpoint) and a
    /// neighbour-search method (the counters and timings continue from the checkpoint).
    ///
    /// # Errors
    /// [`SoftError::Core`] when the bytes do not decode; [`SoftError::CheckpointMismatch`] when
    /// they were written by a different engine type (normal and tangential law, integrator,
    /// rotation, particle contacts, version); [`SoftError::CheckpointIntegrator`] or [`SoftError::Integrate`] when the
    /// integrator state does not fit the particles.
    pub fn restore(
        bytes: &[u8],
        laws: ClassLaws<N, T>,
        integ: I,
        method: tamis_broadphase::Method,
    ) -> Result<Self, SoftError> {
        // The kind leads the snapshot, and the version leads the kind: read them alone first,
        // so that a checkpoint of another version or engine type is named as such instead of
        // failing somewhere in its body.
        let (version, _): (u32, usize) = decode_prefix(bytes)?;
        if version != VERSION {
            return Err(SoftError::CheckpointMismatch {
                written: format!("format version {version}"),
                expected: format!("format version {VERSION} ({})", Self::kind()),
            });
        }
        let (kind, _): (Kind, usize) = decode_prefix(bytes)?;
        if kind != Self::kind() {
            return Err(SoftError::CheckpointMismatch {
                written: kind.to_string(),
                expected: Self::kind().to_string(),
            });
        }
        let (s, used): (Snapshot<ContactHistory<N, T>, I::Saved>, usize) = decode_prefix(bytes)?;
        if used != bytes.len() {
            return Err(SoftError::Core(tamis_core::CoreError::Codec(format!(
                "{} trailing bytes after the checkpoint",
                bytes.len() - used
            ))));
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
        check_shape::<_, PP>(&s.cols, &s.lists, &s.watch, I::ROTATION, e.shifts.len())?;
        e.cols = s.cols;
        e.lists = s.lists;
        e.watch = s.watch;
        e.clock = s.clock;
        e.stats = s.stats;
        e.phase = crate::engine::state::PhaseClock::resume(&e.stats);
        e.ledger = s.ledger;
        if !s.free.grains.is_empty() && e.mr.is_none() {
            return Err(SoftError::Core(tamis_core::CoreError::Codec(
                "inconsistent checkpoint: free particles without multi-rate stepping".into(),
            )));
        }
        e.free = s.free;
        e.refile_free();
        e.resync_search()?;
        Ok(e)
    }
}

/// Decodes a value from the start of `bytes` (the encoding of `tamis_core::encode`), returning
/// it and the bytes it used. The decoder may claim at most max(1 MiB, 64 `bytes.len()`) bytes
/// for the strings and byte buffers it allocates up front: a corrupted length prefix is then
/// an error, not an allocation of whatever size it says (bincode allocates a string's length
/// before it reads it).
fn decode_prefix<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<(T, usize), SoftError> {
    use bincode::config::standard;
    use bincode::serde::decode_from_slice;
    macro_rules! tiers {
        ($($bits:literal),*) => {
            match bytes.len() {
                $(l if l <= 1 << $bits => decode_from_slice(bytes, standard().with_limit::<{ 1 << $bits }>()),)*
                _ => decode_from_slice(bytes, standard()),
            }
        };
    }
    // A few tiers (each one is a copy of the decoder): a bogus length may allocate up to 1 MiB
    // for a small input, up to 64 times the input for a large one.
    let r = tiers!(20, 26, 32, 40);
    r.map_err(|e| SoftError::Core(tamis_core::CoreError::Codec(e.to_string())))
}

/// Checks that the decoded parts fit together (column lengths, list offsets and indices), so
/// that a corrupted checkpoint is an error here instead of an out-of-bounds index in a later
/// step.
fn check_shape<H, const PP: bool>(
    cols: &Columns,
    lists: &ContactLists<H>,
    watch: &Watch,
    rotation: bool,
    shifts: usize,
) -> Result<(), SoftError> {
    let bad = |what: &str| {
        Err(SoftError::Core(tamis_core::CoreError::Codec(format!(
            "inconsistent checkpoint: {what}"
        ))))
    };
    let n = cols.id.len();
    let spin = if rotation { n } else { 0 };
    let columns = [
        cols.pos.len(),
        cols.vel.len(),
        cols.radius.len(),
        cols.mass.len(),
        cols.material.len(),
        cols.acc.len(),
        watch.passed.len(),
        watch.rest_since.len(),
        watch.rest_ref.len(),
        watch.try_free.len(),
        watch.backoff.len(),
    ];
    if columns.iter().any(|&l| l != n) || cols.omega.len() != spin || cols.alpha.len() != spin {
        return bad("particle columns of different lengths");
    }
    if lists.ref_pos.len() != n && !(n == 0 && lists.ref_pos.is_empty()) {
        return bad("displacement references do not match the particles");
    }
    // The lists may be stale (filed before an exit): they must be consistent with their own
    // owners, and current when marked valid.
    let m = lists.owner.len();
    if lists.valid && lists.owner != cols.id {
        return bad("lists marked current for other particles");
    }
    let offsets_ok = |start: &[u32], len: usize| {
        start.len() == m + 1
            && start[0] == 0
            && start.windows(2).all(|w| w[0] <= w[1])
            && start[m] as usize == len
    };
    if !offsets_ok(&lists.bed_start, lists.bed.len()) || lists.bed_key.len() != lists.bed.len() {
        return bad("bed-contact list offsets");
    }
    if !offsets_ok(&lists.pp_start, lists.pp.len()) || lists.pp_key.len() != lists.pp.len() {
        return bad("particle-contact list offsets");
    }
    if PP
        && lists
            .pp
            .iter()
            .any(|e| e.j as usize >= m || e.shift as usize >= shifts)
    {
        return bad("particle-contact partner or periodic shift out of range");
    }
    Ok(())
}
