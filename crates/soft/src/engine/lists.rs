//! Contact-list maintenance: when to ask the neighbour search for new candidates (the search's
//! own [`RebuildPolicy`]), re-filing its candidate pairs into per-particle lists that carry each
//! contact's history inline, and the Morton re-sort of the particles.

use std::collections::HashMap;

use serde::{Deserialize, Serialize};
use tamis_broadphase::RebuildPolicy;
use tamis_contact::{ContactHistory, NormalLaw, PairLaw, TangentialLaw};
use tamis_core::DVec3;
use tamis_core::morton::{is_identity, morton_order};
use tamis_integrate::Integrator;

use super::Engine;
use crate::SoftError;

/// Contact-list re-filings between two re-sorts of the particles along the Morton curve, with
/// a Verlet-list search (an exact search re-files at every step: it re-sorts every
/// [`RESORT_EVERY_EXACT`] re-filings).
pub const RESORT_EVERY: u64 = 8;

/// Re-filings between two re-sorts with an exact search (one re-filing per step).
pub const RESORT_EVERY_EXACT: u64 = 1000;

/// Periodic shifts of particle pairs are stored as a code into a table of
/// (2 SHIFT_RANGE + 1)² lateral multiples of the box: unwrapped neighbours more than
/// SHIFT_RANGE periods apart are reported as an error, never silently mishandled. Particles
/// that slide or bounce sideways for seconds (frictionless runs) drift apart by several
/// periods; 64 periods is metres of relative travel in a centimetre box, and the 400 kB table
/// is touched only at the few codes in use.
pub const SHIFT_RANGE: i32 = 64;
pub(crate) const SHIFT_SIDE: i32 = 2 * SHIFT_RANGE + 1;

/// A contact-list entry against a bed grain: its (periodic-image) centre and radius, and the
/// contact's history inline (the force loop streams the list, so a touching contact's history
/// costs no extra cache miss; zero-sized without friction).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct BedEntry<H> {
    pub(crate) centre: DVec3,
    pub(crate) radius: f64,
    /// Default = no contact in progress (reset at the first step without overlap).
    pub(crate) hist: H,
}

/// A contact-list entry against another particle: its index, the periodic shift to add to
/// its position, and the contact's history inline.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct PpEntry<H> {
    pub(crate) j: u32,
    /// Index into the engine's table of periodic shifts ([`SHIFT_RANGE`]).
    pub(crate) shift: u32,
    /// Default = no contact in progress.
    pub(crate) hist: H,
}

/// Per-particle contact lists (CSR by particle index), with the ids they were filed for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct ContactLists<H> {
    /// Particle ids, in index order, when the lists were filed (to carry histories over a
    /// re-filing after exits or a re-sort renumbered the particles).
    pub(crate) owner: Vec<u32>,
    /// Positions at the last neighbour-search rebuild (the displacement rule's reference).
    pub(crate) ref_pos: Vec<DVec3>,
    pub(crate) bed_start: Vec<u32>,
    pub(crate) bed: Vec<BedEntry<H>>,
    /// Bed-grain index of each bed entry.
    pub(crate) bed_key: Vec<u32>,
    pub(crate) pp_start: Vec<u32>,
    pub(crate) pp: Vec<PpEntry<H>>,
    /// Partner id of each particle entry.
    pub(crate) pp_key: Vec<u32>,
    /// False once a particle moved past the search's displacement threshold or one exited.
    pub(crate) valid: bool,
}

impl<H> ContactLists<H> {
    pub(crate) fn empty() -> Self {
        Self {
            owner: Vec::new(),
            ref_pos: Vec::new(),
            bed_start: vec![0],
            bed: Vec::new(),
            bed_key: Vec::new(),
            pp_start: vec![0],
            pp: Vec::new(),
            pp_key: Vec::new(),
            valid: false,
        }
    }
}

/// Multiple of the box lengths that brings `d` to its minimum image along the periodic axes.
#[inline]
pub(crate) fn image_shift(d: DVec3, lengths: DVec3, per: [bool; 3]) -> DVec3 {
    let mut s = DVec3::ZERO;
    for a in 0..3 {
        if per[a] {
            s[a] = (d[a] / lengths[a]).round() * lengths[a];
        }
    }
    s
}

/// The [`PpEntry::shift`] code of a lateral shift, with its multiples of the box (no code
/// beyond [`SHIFT_RANGE`] periods).
#[inline]
pub(crate) fn shift_code(sh: DVec3, lengths: DVec3) -> (Option<u32>, [i32; 2]) {
    let kx = (sh.x / lengths.x).round() as i32;
    let ky = (sh.y / lengths.y).round() as i32;
    let code = (kx.abs() <= SHIFT_RANGE && ky.abs() <= SHIFT_RANGE)
        .then(|| ((ky + SHIFT_RANGE) * SHIFT_SIDE + kx + SHIFT_RANGE) as u32);
    (code, [kx, ky])
}

/// The table of lateral periodic shifts a [`PpEntry::shift`] code indexes.
pub(crate) fn shift_table(lengths: DVec3) -> Vec<DVec3> {
    (0..SHIFT_SIDE * SHIFT_SIDE)
        .map(|c| {
            DVec3::new(
                f64::from(c % SHIFT_SIDE - SHIFT_RANGE) * lengths.x,
                f64::from(c / SHIFT_SIDE - SHIFT_RANGE) * lengths.y,
                0.0,
            )
        })
        .collect()
}

impl<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool> Engine<N, T, I, PP> {
    /// Whether the lists hold exactly the current particles (false after an exit, until the
    /// next step re-files them).
    pub(crate) fn lists_current(&self) -> bool {
        self.lists.owner == self.cols.id
    }

    /// Brings the lists up to date for the force pass, as the search's rule asks: an exact
    /// search re-finds its candidates at every step; a Verlet list only when the displacement
    /// check (in the observers' pass, fused with the exit test) invalidated the lists.
    pub(crate) fn check_lists(&mut self) -> Result<(), SoftError> {
        let every_step = matches!(self.policy, RebuildPolicy::EveryStep);
        let refile = every_step || !self.lists.valid;
        // Re-sort along the space-filling curve every few re-filings (the particles drift
        // apart in memory as they mix); the lists are re-filed just after, so nothing else
        // changes.
        let every = if every_step {
            RESORT_EVERY_EXACT
        } else {
            RESORT_EVERY
        };
        if refile && self.stats.rebuilds > 0 && self.stats.rebuilds.is_multiple_of(every) {
            self.resort();
        }
        if every_step {
            self.search
                .update(&self.cols.pos, &self.cols.radius)
                .map_err(|e| self.search_error(e))?;
            self.refile_lists()?;
        } else if !self.lists.valid {
            self.search
                .rebuild(&self.cols.pos, &self.cols.radius)
                .map_err(|e| self.search_error(e))?;
            self.refile_lists()?;
        }
        Ok(())
    }

    /// Squared displacement since the last rebuild beyond which the lists are stale: the
    /// search's threshold with a 10 % margin, because the next step's predictor moves a
    /// particle again (by v dt, far less than that margin at any speed a scene reaches) before
    /// the forces use the lists. Infinite for an exact search (it re-finds its pairs anyway).
    pub(crate) fn stale_displacement_sq(&self) -> f64 {
        match self.policy {
            RebuildPolicy::EveryStep => f64::INFINITY,
            RebuildPolicy::Displacement { threshold } => {
                let half = 0.9 * threshold;
                half * half
            }
        }
    }

    /// Reorders every per-particle column (and the integrator's state) along the Morton
    /// curve of the current positions. Only before a re-filing of the lists: the old lists are
    /// read through `owner` and the ids, never through the new indices.
    fn resort(&mut self) {
        let rmax = self.cols.radius.iter().fold(0.0_f64, |a, &r| a.max(r));
        let order = morton_order(&self.domain, &self.cols.pos, 2.0 * rmax + self.cfg.skin);
        if is_identity(&order) {
            return;
        }
        self.cols.permute(&order, I::ROTATION);
        if let Some(mr) = self.mr.as_mut() {
            mr.forget_all();
        }
        self.watch.permute(&order);
        self.integ.permute(&order);
        self.stats.resorts += 1;
    }

    /// Rebuilds the neighbour search's own structure at the current positions (after a
    /// restore), leaving the engine's lists as they are.
    pub(crate) fn resync_search(&mut self) -> Result<(), SoftError> {
        if !self.cols.pos.is_empty() {
            self.search
                .rebuild(&self.cols.pos, &self.cols.radius)
                .map_err(|e| self.search_error(e))?;
        }
        Ok(())
    }

    /// A search failure: the particle whose state went non-finite if there is one (the usual
    /// cause: dt too large), else the search's own error.
    fn search_error(&self, e: tamis_broadphase::BroadphaseError) -> SoftError {
        let c = &self.cols;
        match (0..c.len()).find(|&i| !(c.pos[i].is_finite() && c.vel[i].is_finite())) {
            Some(i) => SoftError::NotFinite {
                id: c.id[i],
                step: self.clock.step,
                time: self.time(),
            },
            None => SoftError::Search(e),
        }
    }

    /// Re-files the search's candidate pairs into per-particle lists sorted by partner, each
    /// entry with its periodic shift: bed pairs under their particle, particle pairs once,
    /// under the lower index. Touching contacts keep their history, found by (particle id,
    /// grain) or (lower id, higher id).
    fn refile_lists(&mut self) -> Result<(), SoftError> {
        let n = self.cols.len();
        self.stats.rebuilds += 1;
        let lengths = self.domain.lengths();
        let per = self.domain.periodic();
        let shift_of = |d: DVec3| image_shift(d, lengths, per);
        let (old_bed, old_pp) = self.histories_in_progress();
        let has_history = PairLaw::<N, T>::HAS_HISTORY;
        let fresh = ContactHistory::<N, T>::default();
        let pos = &self.cols.pos;
        let id = &self.cols.id;
        let pairs = self.search.pairs();
        let l = &mut self.lists;
        // Bed lists: counting sort by particle, then by grain within a particle.
        let mut bed_start = vec![0u32; n + 1];
        for &(i, _) in pairs.fixed {
            bed_start[i as usize + 1] += 1;
        }
        for i in 0..n {
            bed_start[i + 1] += bed_start[i];
        }
        let nb = bed_start[n] as usize;
        let mut bed_key = vec![0u32; nb];
        let mut fill = bed_start.clone();
        for &(i, k) in pairs.fixed {
            bed_key[fill[i as usize] as usize] = k;
            fill[i as usize] += 1;
        }
        // The old lists' buffers are reused (their histories are in the maps now), so a
        // re-filing never holds two generations of lists at once.
        let mut bed_list = std::mem::take(&mut l.bed);
        bed_list.clear();
        bed_list.reserve(nb);
        let mut pp_list = std::mem::take(&mut l.pp);
        pp_list.clear();
        let mut pp_key = std::mem::take(&mut l.pp_key);
        pp_key.clear();
        for i in 0..n {
            let (a, b) = (bed_start[i] as usize, bed_start[i + 1] as usize);
            bed_key[a..b].sort_unstable();
            for &k in &bed_key[a..b] {
                let c = self.bed.pos[k as usize];
                let hist = if has_history {
                    old_bed.get(&(id[i], k)).copied().unwrap_or(fresh)
                } else {
                    fresh
                };
                bed_list.push(BedEntry {
                    centre: c + shift_of(pos[i] - c),
                    radius: self.bed.radius[k as usize],
                    hist,
                });
            }
        }
        // Particle lists: each pair once, under its lower index; the force loop applies the
        // reaction to the partner after the parallel part, in a fixed order.
        let mut pp_start = vec![0u32; n + 1];
        if PP {
            for &(i, j) in pairs.mobile {
                pp_start[i.min(j) as usize + 1] += 1;
            }
            for i in 0..n {
                pp_start[i + 1] += pp_start[i];
            }
            let np = pp_start[n] as usize;
            let mut partner = vec![(0u32, 0u32); np];
            let mut fill = pp_start.clone();
            for &(i, j) in pairs.mobile {
                let (lo, hi) = (i.min(j), i.max(j));
                partner[fill[lo as usize] as usize] = (id[hi as usize], hi);
                fill[lo as usize] += 1;
            }
            pp_list.reserve(np);
            pp_key.reserve(np);
            for i in 0..n {
                let (a, b) = (pp_start[i] as usize, pp_start[i + 1] as usize);
                partner[a..b].sort_unstable();
                for e in a..b {
                    let (key, j) = partner[e];
                    let (code, [kx, ky]) = shift_code(shift_of(pos[i] - pos[j as usize]), lengths);
                    if code.is_none() {
                        // Leave consistent (empty) lists behind: the step fails, nothing reads
                        // a half-built list.
                        l.bed_start = vec![0; n + 1];
                        l.pp_start = vec![0; n + 1];
                        l.bed_key.clear();
                        l.owner.clone_from(id);
                        l.valid = false;
                        return Err(SoftError::PeriodicImagesTooFar {
                            a: id[i],
                            b: key,
                            periods: [kx, ky],
                            max: SHIFT_RANGE,
                        });
                    }
                    let me = id[i];
                    let hist = if has_history {
                        match old_pp.get(&(me.min(key), me.max(key))) {
                            Some(&h) if me < key => h,
                            Some(&h) => h.swapped(),
                            None => fresh,
                        }
                    } else {
                        fresh
                    };
                    pp_list.push(PpEntry {
                        j,
                        shift: code.unwrap_or_default(),
                        hist,
                    });
                    pp_key.push(key);
                }
            }
        }
        l.bed_start = bed_start;
        l.bed = bed_list;
        l.bed_key = bed_key;
        l.pp_start = pp_start;
        l.pp = pp_list;
        l.pp_key = pp_key;
        l.owner.clone_from(id);
        l.ref_pos.clone_from(pos);
        l.valid = true;
        Ok(())
    }

    /// The contacts in progress (non-default history) of the current lists, by (particle id,
    /// grain) and (lower id, higher id), a pair's history as seen from its lower id (the list
    /// files it under the lower *index*, which a re-sort or a particle leaving may swap); empty
    /// maps for laws without history.
    #[allow(clippy::type_complexity)]
    fn histories_in_progress(
        &self,
    ) -> (
        HashMap<(u32, u32), ContactHistory<N, T>>,
        HashMap<(u32, u32), ContactHistory<N, T>>,
    ) {
        let mut old_bed = HashMap::new();
        let mut old_pp = HashMap::new();
        if !PairLaw::<N, T>::HAS_HISTORY {
            return (old_bed, old_pp);
        }
        let fresh = ContactHistory::<N, T>::default();
        let l = &self.lists;
        for (k, &owner) in l.owner.iter().enumerate() {
            for e in l.bed_start[k] as usize..l.bed_start[k + 1] as usize {
                if l.bed[e].hist != fresh {
                    old_bed.insert((owner, l.bed_key[e]), l.bed[e].hist);
                }
            }
            if PP {
                for e in l.pp_start[k] as usize..l.pp_start[k + 1] as usize {
                    if l.pp[e].hist != fresh {
                        let other = l.pp_key[e];
                        // Kept as seen from the lower id, whichever particle filed it.
                        let h = l.pp[e].hist;
                        let h = if owner < other { h } else { h.swapped() };
                        old_pp.insert((owner.min(other), owner.max(other)), h);
                    }
                }
            }
        }
        (old_bed, old_pp)
    }
}
