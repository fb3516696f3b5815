//! Checkpoint and restart (bincode): the whole engine state — particles, Verlet lists, contact
//! histories (inline in the list entries), integrator state, observers, counters — so that a restarted run
//! reproduces the uninterrupted one bit for bit.
//!
//! The integrator's own state (velocity Verlet's last accelerations, Störmer's x(t) − x(t − dt),
//! Gear's higher derivatives and the dt they are scaled with) is saved whole through
//! `Integrator::save` and put back with `Integrator::load`, so every scheme restarts exactly.
//!
//! The neighbour search is rebuilt from the restored positions; the engine's own lists and
//! displacement references are restored as they were, and contact sums run in partner order
//! over touching pairs only, so the trajectory does not depend on when the search last ran.

use serde::{Deserialize, Serialize};
use tamis_contact::{ContactHistory, NormalLaw, TangentialLaw};
use tamis_core::{Bed, DVec3, Domain, MaterialTable, Observations};
use tamis_integrate::Integrator;

use crate::engine::{BedEntry, PpEntry};
use crate::{ClassLaws, Engine, RunStats, SoftConfig, SoftError};

/// Version 2: the integrator's saved state replaces the restart from the last accelerations.
const VERSION: u32 = 4;

#[derive(Serialize, Deserialize)]
#[serde(
    bound = "H: Serialize + serde::de::DeserializeOwned, S: Serialize + serde::de::DeserializeOwned"
)]
struct Snapshot<H, S> {
    version: u32,
    integrator: String,
    pp: bool,
    rotation: bool,
    integ: S,
    cfg: SoftConfig,
    domain: Domain,
    materials: MaterialTable,
    bed: Bed,
    id: Vec<u32>,
    pos: Vec<DVec3>,
    vel: Vec<DVec3>,
    omega: Vec<DVec3>,
    radius: Vec<f64>,
    mass: Vec<f64>,
    material: Vec<u16>,
    acc: Vec<DVec3>,
    alpha: Vec<DVec3>,
    list_owner: Vec<u32>,
    ref_pos: Vec<DVec3>,
    bed_start: Vec<u32>,
    bed_list: Vec<BedEntry<H>>,
    bed_key: Vec<u32>,
    pp_start: Vec<u32>,
    pp_list: Vec<PpEntry<H>>,
    pp_key: Vec<u32>,
    lists_valid: bool,
    passed: Vec<bool>,
    rest_since: Vec<f64>,
    rest_ref: Vec<DVec3>,
    obs: Observations,
    t0: f64,
    step: u64,
    next_sample: f64,
    next_rest: f64,
    all_at_rest: bool,
    stats: RunStats,
}

fn ck(e: impl std::fmt::Display) -> SoftError {
    SoftError::Checkpoint(e.to_string())
}

impl<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool> Engine<N, T, I, PP> {
    /// Encodes the engine state.
    ///
    /// # Errors
    /// [`SoftError::Checkpoint`] on an encoding failure.
    pub fn checkpoint(&self) -> Result<Vec<u8>, SoftError> {
        let s = Snapshot::<ContactHistory<N, T>, I::Saved> {
            version: VERSION,
            integrator: I::NAME.into(),
            pp: PP,
            rotation: I::ROTATION,
            integ: self.integ.save(),
            cfg: self.cfg,
            domain: self.domain,
            materials: self.materials.clone(),
            bed: self.bed.clone(),
            id: self.id.clone(),
            pos: self.pos.clone(),
            vel: self.vel.clone(),
            omega: self.omega.clone(),
            radius: self.radius.clone(),
            mass: self.mass.clone(),
            material: self.material.clone(),
            acc: self.acc.clone(),
            alpha: self.alpha.clone(),
            list_owner: self.list_owner.clone(),
            ref_pos: self.ref_pos.clone(),
            bed_start: self.bed_start.clone(),
            bed_list: self.bed_list.clone(),
            bed_key: self.bed_key.clone(),
            pp_start: self.pp_start.clone(),
            pp_list: self.pp_list.clone(),
            pp_key: self.pp_key.clone(),
            lists_valid: self.lists_valid,
            passed: self.passed.clone(),
            rest_since: self.rest_since.clone(),
            rest_ref: self.rest_ref.clone(),
            obs: self.obs.clone(),
            t0: self.t0,
            step: self.step,
            next_sample: self.next_sample,
            next_rest: self.next_rest,
            all_at_rest: self.all_at_rest,
            stats: self.stats,
        };
        tamis_core::encode(&s).map_err(ck)
    }

    /// Rebuilds an engine from [`Engine::checkpoint`] bytes, with the same laws, a fresh
    /// integrator of the same scheme (its state is loaded from the checkpoint) and a
    /// neighbour-search method (the counters and timings continue from the checkpoint).
    ///
    /// # Errors
    /// [`SoftError::Checkpoint`] when the bytes do not decode, were written by a different
    /// engine type (integrator, rotation, particle contacts), or hold an integrator state that
    /// does not fit the particles.
    pub fn restore(
        bytes: &[u8],
        laws: ClassLaws<N, T>,
        integ: I,
        method: tamis_broadphase::Method,
    ) -> Result<Self, SoftError> {
        let s: Snapshot<ContactHistory<N, T>, I::Saved> = tamis_core::decode(bytes).map_err(ck)?;
        if s.version != VERSION
            || s.integrator != I::NAME
            || s.pp != PP
            || s.rotation != I::ROTATION
        {
            return Err(SoftError::Checkpoint(format!(
                "checkpoint was written by integrator {} (rotation {}, particle contacts {}, version {}), not {} (rotation {}, particle contacts {PP}, version {VERSION})",
                s.integrator,
                s.rotation,
                s.pp,
                s.version,
                I::NAME,
                I::ROTATION
            )));
        }
        // An empty engine of the right shape, then every field from the snapshot.
        let particles = tamis_core::Particles {
            id: s.id.clone(),
            pos: s.pos.clone(),
            vel: s.vel.clone(),
            omega: I::ROTATION.then(|| s.omega.clone()),
            radius: s.radius.clone(),
            mass: s.mass.clone(),
            material: s.material.clone(),
        };
        let system = tamis_core::System {
            domain: s.domain,
            materials: s.materials.clone(),
            bed: s.bed.clone(),
            particles,
            time: s.t0,
        };
        let mut e = Self::new(system, laws, integ, method, s.cfg)?;
        e.integ.load(s.integ).map_err(ck)?;
        if e.integ.len() != s.pos.len() {
            return Err(SoftError::Checkpoint(format!(
                "integrator {} state holds {} particles, the checkpoint {}",
                I::NAME,
                e.integ.len(),
                s.pos.len()
            )));
        }
        e.id = s.id;
        e.pos = s.pos;
        e.vel = s.vel;
        e.omega = s.omega;
        e.radius = s.radius;
        e.mass = s.mass;
        e.material = s.material;
        e.acc = s.acc;
        e.alpha = s.alpha;
        e.list_owner = s.list_owner;
        e.ref_pos = s.ref_pos;
        e.bed_start = s.bed_start;
        e.bed_list = s.bed_list;
        e.bed_key = s.bed_key;
        e.pp_start = s.pp_start;
        e.pp_list = s.pp_list;
        e.pp_key = s.pp_key;
        e.lists_valid = s.lists_valid;
        e.passed = s.passed;
        e.rest_since = s.rest_since;
        e.rest_ref = s.rest_ref;
        e.obs = s.obs;
        e.t0 = s.t0;
        e.step = s.step;
        e.next_sample = s.next_sample;
        e.next_rest = s.next_rest;
        e.all_at_rest = s.all_at_rest;
        e.stats = s.stats;
        e.resync_search()?;
        Ok(e)
    }
}
