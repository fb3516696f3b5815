//! Multi-rate stepping ([`Stepping::Multirate`](crate::Stepping::Multirate)): a particle in
//! free flight is held as its closed-form parabola and stepped again one step before it can
//! first touch anything.
//!
//! Under constant gravity velocity Verlet is exact on a parabola, so a particle with no
//! contact steps x₀ + v₀τ + ½gτ², v₀ + gτ (τ = (k − k₀) dt) up to round-off: plain stepping
//! computes the same numbers, one step at a time. The engine keeps one integer clock; particles
//! in or near contact stay in the columns and are stepped by the unchanged force kernel and
//! integrator; the others live in a [`FreeSet`], each with a **certificate**: the first step at
//! which it could come within `r + R + m` of a bed grain (the quartic (3.13) of the thesis's
//! §3.4.4, solved by the event engine's predictor), of another free particle (their relative
//! motion is straight, (3.12)), the step it crosses the first-passage plane or the exit plane,
//! and the end of the window over which its swept box was filed (a travel of
//! [`MrCtx::travel`]). Each certificate is one entry of a calendar by step.
//!
//! - **Onset as in plain stepping.** A contact starts at the first grid step with overlap, as
//!   in plain stepping (a graze between two grid points is missed by both alike): a certificate
//!   root τ at distance `r + R + m` is strictly before that step, so the particle is back in the
//!   columns at step ⌊τ/dt⌋ and its first force point is no later than the first overlap.
//! - **Free near stepped.** Every step, each stepped particle looks up the swept boxes of the
//!   free ones within `r + skin/2 + m/2` (it moves far less than skin/2 in a step, the
//!   Verlet-list rule's own assumption) and wakes them.
//! - **Going free.** A stepped particle goes free only when the integrator says its flight is
//!   the parabola ([`Integrator::in_free_flight`]: no force but gravity at the last step), no
//!   bed grain is within `r + R + m` (from the bed index, complete everywhere), no stepped
//!   particle's reach covers its new box, and its certificate leaves it at least
//!   [`MIN_FLIGHT`] steps of flight. A contact's history is then default already (it is reset
//!   at the first step without overlap). It is tried at steps where the lists are re-filed
//!   anyway and every [`FREE_EVERY`] steps, so that leaving the columns costs at most one
//!   re-filing per [`FREE_EVERY`] steps.
//! - **Waking.** A woken particle joins the columns at the last index with lists of its own
//!   (bed grains and stepped particles within reach until the next re-filing); the other
//!   lists stand.
//! - **Observers** see the same state: passages and exits at the grid step where the parabola
//!   evaluated there crosses the plane; samples, rest checks and the end-of-run records evaluate
//!   the parabolas at the step.
//! - **Determinism.** Everything here runs sequentially in calendar order and activations are
//!   applied in id order, so results do not depend on the thread count, and the free set is part
//!   of the checkpoint.

use std::collections::BTreeSet;

use serde::{Deserialize, Serialize};
use tamis_broadphase::{BedIndex, Grid, RebuildPolicy};
use tamis_contact::{ContactHistory, NormalLaw, TangentialLaw};
use tamis_core::{DVec3, Domain, ExitRecord, Observer, PassageRecord};
use tamis_event::predict::{fixed_contact_within, pair_contact};
use tamis_event::roots::RootMethod;
use tamis_integrate::Integrator;

use super::Engine;
use super::lists::{BedEntry, PpEntry, image_shift, shift_code};
use crate::SoftError;

/// Fewest steps of flight a certificate must leave for a particle to go free (below that, the
/// bookkeeping costs more than the steps it saves).
pub const MIN_FLIGHT: u64 = 4;

/// Steps a stepped particle waits before it tries to go free again after a certificate came
/// out shorter than [`MIN_FLIGHT`] or a stepped neighbour's reach covered it; the wait doubles
/// at each further refusal, up to [`RETRY_MAX`], and a contact resets it (a particle carried
/// along in a dense blob would otherwise pay for a certificate every few steps).
pub const RETRY_AFTER: u64 = 8;

/// Longest wait between two attempts to go free, steps.
pub const RETRY_MAX: u64 = 1 << 14;

/// Steps between two attempts to go free at steps where the lists are not re-filed anyway
/// (each flight that starts then costs a re-filing, shared by every particle leaving at it).
pub const FREE_EVERY: u64 = 32;

/// Steps between two checks, in debug builds, that no free particle overlaps anything.
const DEBUG_CHECK_EVERY: u64 = 16;

/// The liveness bit of [`FreeSet`]'s stamps.
const LIVE: u64 = 1 << 32;

/// A particle held as its parabola from step `k0`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct FreeGrain {
    pub(crate) id: u32,
    pub(crate) radius: f64,
    pub(crate) mass: f64,
    pub(crate) material: u16,
    /// Step of (x0, v0).
    pub(crate) k0: u64,
    pub(crate) x0: DVec3,
    pub(crate) v0: DVec3,
    /// Constant angular velocity (zero without rotation).
    pub(crate) omega: DVec3,
    pub(crate) passed: bool,
    pub(crate) rest_since: f64,
    pub(crate) rest_ref: DVec3,
    /// Bumped at every certificate: calendar and grid entries of an older generation are stale.
    pub(crate) epoch: u32,
    /// Step of the one valid calendar entry.
    pub(crate) next: u64,
    /// Step at which the particle must be stepped again.
    pub(crate) wake: u64,
    /// Box swept by the particle over its certificate window, inflated by radius + m/2.
    pub(crate) lo: DVec3,
    pub(crate) hi: DVec3,
    pub(crate) live: bool,
    /// Filed this step by a particle trying to go free (it is still in the columns).
    pub(crate) tentative: bool,
}

impl FreeGrain {
    /// Position and velocity at step `k ≥ k0`.
    #[inline]
    pub(crate) fn at(&self, k: u64, dt: f64, g: DVec3) -> (DVec3, DVec3) {
        let tau = (k - self.k0) as f64 * dt;
        (
            self.x0 + tau * self.v0 + (0.5 * tau * tau) * g,
            self.v0 + tau * g,
        )
    }
}

/// Counters of multi-rate stepping.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct MultirateStats {
    /// Particles that went free.
    pub flights: u64,
    /// Free particles handed back to the integrator.
    pub wakeups: u64,
    /// Certificates computed (going free, window ends, passages).
    pub certificates: u64,
    /// Attempts to go free that failed (certificate too short, stepped neighbour near).
    pub refused: u64,
    /// Particle-steps not executed by the integrator (free particles × steps).
    pub skipped_particle_steps: u64,
    /// Exits recorded from a parabola.
    pub free_exits: u64,
}

/// The free particles, their calendar and counters (the part of multi-rate stepping that is
/// checkpointed; the spatial index of their boxes is rebuilt from it).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct FreeSet {
    pub(crate) grains: Vec<FreeGrain>,
    vacant: Vec<u32>,
    /// (step, slot, generation), processed in this order.
    calendar: BTreeSet<(u64, u32, u32)>,
    pub(crate) live: usize,
    pub(crate) stats: MultirateStats,
    /// Per slot, its generation with a liveness bit ([`FreeSet::is_current`]): the grid and the
    /// near lists test their entries here, a dense array that stays in cache, not in the
    /// grains themselves. Rebuilt from `grains` on a restore.
    #[serde(skip)]
    stamps: Vec<u64>,
}

impl FreeSet {
    fn alloc(&mut self, g: FreeGrain) -> u32 {
        self.live += 1;
        let s = match self.vacant.pop() {
            Some(s) => {
                self.grains[s as usize] = g;
                s
            }
            None => {
                self.grains.push(g);
                (self.grains.len() - 1) as u32
            }
        };
        self.restamp(s);
        s
    }

    /// Whether an entry (slot, generation) is that of a live particle's current certificate.
    #[inline]
    fn is_current(&self, slot: u32, epoch: u32) -> bool {
        self.stamps[slot as usize] == LIVE | u64::from(epoch)
    }

    fn restamp(&mut self, slot: u32) {
        let s = slot as usize;
        if self.stamps.len() < self.grains.len() {
            self.stamps.resize(self.grains.len(), 0);
        }
        let g = &self.grains[s];
        self.stamps[s] = if g.live { LIVE | u64::from(g.epoch) } else { 0 };
    }

    fn release(&mut self, slot: u32) {
        let g = &mut self.grains[slot as usize];
        g.live = false;
        g.tentative = false;
        g.epoch = g.epoch.wrapping_add(1);
        self.live -= 1;
        self.vacant.push(slot);
        self.restamp(slot);
    }

    fn schedule(&mut self, slot: u32, step: u64) {
        let g = &mut self.grains[slot as usize];
        g.next = step;
        self.calendar.insert((step, slot, g.epoch));
    }

    /// Live slots in slot order.
    pub(crate) fn live_slots(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.grains.len()).filter(|&s| self.grains[s].live && !self.grains[s].tentative)
    }
}

/// A uniform grid of the free particles' swept boxes (lateral axes wrap like the domain). A box
/// is filed in every cell it overlaps once grown by `pad` (the largest reach of a stepped
/// particle), so a stepped particle looks in its own cell only.
#[derive(Debug, Clone)]
pub(crate) struct BoxGrid {
    grid: Grid,
    len: DVec3,
    pad: f64,
    cells: Vec<Vec<(u32, u32)>>,
    /// Per cell, the stepped particles whose [`Near`] list was looked up from a point in it
    /// (column index, [`Near::look`]): a box filed later reaches exactly the lists anchored
    /// in the cells it is filed in, so filing it costs the cells it covers, not one test per
    /// stepped particle.
    anchors: Vec<Vec<(u32, u64)>>,
}

impl BoxGrid {
    fn new(domain: &Domain, cell: f64, pad: f64) -> Result<Self, SoftError> {
        let grid = Grid::fitting(domain, cell, 1 << 20).map_err(SoftError::Search)?;
        Ok(Self {
            cells: vec![Vec::new(); grid.len()],
            anchors: vec![Vec::new(); grid.len()],
            len: domain.lengths(),
            pad,
            grid,
        })
    }

    /// Calls `f` with every cell index the box [lo, hi] overlaps.
    fn for_cells(&self, lo: DVec3, hi: DVec3, mut f: impl FnMut(usize)) {
        let (g0, cs, n, per) = (
            self.grid.lo(),
            self.grid.cell_size(),
            self.grid.dims(),
            self.grid.periodic(),
        );
        let mut r = [(0i64, 0i64); 3];
        for a in 0..3 {
            let d = i64::from(n[a]);
            let c0 = ((lo[a] - g0[a]) / cs[a]).floor();
            let c1 = ((hi[a] - g0[a]) / cs[a]).floor();
            // Saturating casts: a box of non-finite extent covers the whole axis.
            let (c0, c1) = (c0.max(-1e15) as i64, c1.min(1e15) as i64);
            r[a] = if c0 > c1 {
                (0, d - 1)
            } else if per[a] {
                if c1 - c0 + 1 >= d {
                    (0, d - 1)
                } else {
                    (c0, c1)
                }
            } else {
                (c0.clamp(0, d - 1), c1.clamp(0, d - 1))
            };
        }
        for z in r[2].0..=r[2].1 {
            for y in r[1].0..=r[1].1 {
                for x in r[0].0..=r[0].1 {
                    let c = [
                        x.rem_euclid(i64::from(n[0])) as u32,
                        y.rem_euclid(i64::from(n[1])) as u32,
                        z.rem_euclid(i64::from(n[2])) as u32,
                    ];
                    f(self.grid.index(c) as usize);
                }
            }
        }
    }

    /// Files the box in every cell it overlaps once grown by the pad; `cells` receives them.
    fn insert(
        &mut self,
        slot: u32,
        epoch: u32,
        lo: DVec3,
        hi: DVec3,
        set: &FreeSet,
        cells: &mut Vec<usize>,
    ) {
        cells.clear();
        let pad = DVec3::splat(self.pad);
        self.for_cells(lo - pad, hi + pad, |c| cells.push(c));
        for &c in cells.iter() {
            let v = &mut self.cells[c];
            // Stale entries go when their cell is next written.
            v.retain(|&(s, gn)| set.is_current(s, gn));
            v.push((slot, epoch));
        }
    }

    /// Live entries whose box overlaps [lo, hi] (deduplicated, in slot order).
    fn query(&self, lo: DVec3, hi: DVec3, set: &FreeSet, out: &mut Vec<u32>) {
        out.clear();
        self.for_cells(lo, hi, |c| {
            for &(s, gn) in &self.cells[c] {
                if set.is_current(s, gn) {
                    let g = &set.grains[s as usize];
                    if boxes_meet(lo, hi, g.lo, g.hi, self.len, &self.grid) {
                        out.push(s);
                    }
                }
            }
        });
        out.sort_unstable();
        out.dedup();
    }
}

impl BoxGrid {
    /// Live entries whose box comes within `reach` (≤ the grid's pad) of `p` (deduplicated, in
    /// slot order).
    fn query_point(&self, p: DVec3, reach: f64, set: &FreeSet, out: &mut Vec<u32>) {
        out.clear();
        let per = self.grid.periodic();
        for &(s, ep) in &self.cells[self.grid.cell_of(p) as usize] {
            if set.is_current(s, ep) {
                let g = &set.grains[s as usize];
                if box_dist2(p, g.lo, g.hi, self.len, per) <= reach * reach {
                    out.push(s);
                }
            }
        }
        out.sort_unstable();
        out.dedup();
    }
}

/// The stepped particles binned by cell for one pass's wake-ups: linked cells whose heads
/// carry the pass that wrote them, so a pass costs its particles, never a sweep of the cells.
#[derive(Debug, Clone)]
pub(crate) struct SteppedCells {
    grid: Grid,
    /// Per cell: (pass, last column index filed, or `u32::MAX`).
    head: Vec<(u64, u32)>,
    /// Per column index, the one filed before it in its cell.
    next: Vec<u32>,
    pass: u64,
}

impl SteppedCells {
    /// Cells at least `reach` wide (enlarged to stay under 2^18 cells).
    fn new(domain: &Domain, reach: f64) -> Result<Self, SoftError> {
        let grid = Grid::fitting(domain, reach, 1 << 18).map_err(SoftError::Search)?;
        Ok(Self {
            head: vec![(0, u32::MAX); grid.len()],
            grid,
            next: Vec::new(),
            pass: 0,
        })
    }

    /// Starts a pass with no particle filed.
    fn begin(&mut self) {
        self.pass += 1;
        self.next.clear();
    }

    /// Files column index `j` (the next one: `j` = particles filed so far) at `p`.
    fn push(&mut self, j: usize, p: DVec3) {
        debug_assert_eq!(j, self.next.len());
        let h = &mut self.head[self.grid.cell_of(p) as usize];
        if h.0 != self.pass {
            *h = (self.pass, u32::MAX);
        }
        self.next.push(h.1);
        h.1 = j as u32;
    }

    /// Calls `f` with every filed index in the cells around `p` (a superset of those within
    /// one cell width of it).
    fn around(&self, p: DVec3, mut f: impl FnMut(usize)) {
        let (c, n, per) = (self.grid.coords(p), self.grid.dims(), self.grid.periodic());
        let mut cells = [0u32; 27];
        let mut k = 0;
        for dz in -1i64..=1 {
            for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    let mut q = [0u32; 3];
                    let mut inside = true;
                    for (a, d) in [dx, dy, dz].into_iter().enumerate() {
                        let v = i64::from(c[a]) + d;
                        let m = i64::from(n[a]);
                        q[a] = if per[a] {
                            v.rem_euclid(m) as u32
                        } else if (0..m).contains(&v) {
                            v as u32
                        } else {
                            inside = false;
                            0
                        };
                    }
                    if inside {
                        cells[k] = self.grid.index(q);
                        k += 1;
                    }
                }
            }
        }
        // A periodic axis of fewer than three cells meets the same cell twice.
        let cells = &mut cells[..k];
        cells.sort_unstable();
        let mut last = u32::MAX;
        for &cell in cells.iter() {
            if cell == last {
                continue;
            }
            last = cell;
            let h = self.head[cell as usize];
            if h.0 != self.pass {
                continue;
            }
            let mut j = h.1;
            while j != u32::MAX {
                f(j as usize);
                j = self.next[j as usize];
            }
        }
    }
}

/// Squared distance from `p` to the box [lo, hi], lateral axes at the point's image nearest
/// the box (boxes and points are unwrapped).
#[inline]
fn box_dist2(p: DVec3, lo: DVec3, hi: DVec3, len: DVec3, per: [bool; 3]) -> f64 {
    let mut d2 = 0.0;
    for a in 0..3 {
        let mut x = p[a];
        if per[a] {
            let (c, l) = (0.5 * (lo[a] + hi[a]), len[a]);
            if (x - c).abs() > 0.5 * l {
                x -= ((x - c) / l).round() * l;
            }
        }
        let d = (lo[a] - x).max(x - hi[a]).max(0.0);
        d2 += d * d;
    }
    d2
}

/// What one stepped particle knows of the free boxes near it: every live box within
/// `r + reach + slack` of `q`, where it last looked in the box grid. While it stays within
/// `slack` of `q`, a box within `r + reach` of it is in the list (filed before the look, it
/// was within `r + reach + slack` of `q`; filed after, [`Engine::file`] added it), so it
/// checks its few listed boxes instead of the grid.
#[derive(Debug, Clone, Default)]
pub(crate) struct Near {
    valid: bool,
    /// Which look this is (unique over the run): the key of its entry in
    /// [`BoxGrid::anchors`].
    look: u64,
    /// The particle's id (a guard: lists are per column index).
    id: u32,
    q: DVec3,
    /// (slot, generation) of the boxes.
    boxes: Vec<(u32, u32)>,
}

/// Whether two boxes overlap, lateral axes taken at their nearest periodic images.
fn boxes_meet(alo: DVec3, ahi: DVec3, blo: DVec3, bhi: DVec3, len: DVec3, grid: &Grid) -> bool {
    let per = grid.periodic();
    (0..3).all(|a| {
        let mut shift = 0.0;
        if per[a] {
            let d = 0.5 * (alo[a] + ahi[a]) - 0.5 * (blo[a] + bhi[a]);
            shift = (d / len[a]).round() * len[a];
        }
        alo[a] - shift <= bhi[a] && blo[a] <= ahi[a] - shift
    })
}

/// Minimum-image difference along the periodic axes.
fn min_image(mut d: DVec3, len: DVec3, per: [bool; 3]) -> DVec3 {
    for a in 0..3 {
        if per[a] {
            d[a] -= (d[a] / len[a]).round() * len[a];
        }
    }
    d
}

/// What multi-rate stepping derives from the scene (not checkpointed: rebuilt from it).
#[derive(Debug, Clone)]
pub(crate) struct MrCtx {
    /// Bed grains reachable from each cell by a particle of radius ≤ r_max + m + travel.
    bed: BedIndex,
    /// The free particles' boxes.
    grid: BoxGrid,
    /// Largest travel of one certificate window, m.
    pub(crate) travel: f64,
    /// Certificate margin m, m.
    pub(crate) margin: f64,
    /// Reach of a stepped particle over its radius when it looks for free ones, m.
    reach: f64,
    /// The lists' displacement threshold when a woken particle's lists can be filed on their
    /// own ([`Engine::append_woken`]): a Verlet-list search whose threshold the bed index
    /// covers. `None`: a wake-up re-files every list.
    append_thr: Option<f64>,
    /// The stepped particles by cell, for [`Engine::append_woken`]'s particle partners (with
    /// `append_thr`).
    stepped: Option<SteppedCells>,
    /// How far a stepped particle moves before it looks in the box grid again, m.
    slack: f64,
    /// Per stepped particle (column index), the free boxes near it.
    near: Vec<Near>,
    /// The next [`Near::look`].
    looks: u64,
    scratch: Vec<u32>,
    cells: Vec<usize>,
}

impl MrCtx {
    /// Column `i` now holds another particle and the columns are `len` long (a swap-remove).
    pub(crate) fn forget_index(&mut self, i: usize, len: usize) {
        if let Some(n) = self.near.get_mut(i) {
            n.valid = false;
        }
        self.near.truncate(len);
    }

    /// Every column may hold another particle (a re-sort).
    pub(crate) fn forget_all(&mut self) {
        self.near.clear();
    }
}

impl MrCtx {
    pub(crate) fn new(
        domain: &Domain,
        bed_pos: &[DVec3],
        bed_radius: &[f64],
        r_max: f64,
        skin: f64,
        policy: RebuildPolicy,
    ) -> Result<Self, SoftError> {
        let margin = 0.05 * skin;
        // Short windows keep boxes small, so in a dense region a box overlaps few stepped
        // particles; a certificate costs microseconds, a skin of flight thousands of steps.
        let travel = skin;
        let append_thr = match policy {
            RebuildPolicy::Displacement { threshold } if threshold <= margin + travel => {
                Some(threshold)
            }
            _ => None,
        };
        let reach_bed = r_max + margin + travel;
        let stepped = match append_thr {
            Some(thr) => Some(SteppedCells::new(domain, 2.0 * r_max + 3.0 * thr)?),
            None => None,
        };
        // Cells as the lists' own bed index sizes them (half a bed radius at least): cells of
        // the reach alone file each bed grain in thousands of cells (150 MB for 1,551 grains)
        // for a few entries less per look.
        let r_bed = bed_radius.iter().copied().fold(0.0, f64::max);
        let bed = BedIndex::new(
            domain,
            bed_pos,
            bed_radius,
            reach_bed,
            (0.5 * r_bed).max(reach_bed),
        )
        .map_err(SoftError::Search)?;
        let reach = 0.5 * skin + 0.5 * margin;
        let slack = 0.25 * skin;
        let grid = BoxGrid::new(
            domain,
            2.0 * (r_max + margin + reach) + travel,
            r_max + reach + slack,
        )?;
        Ok(Self {
            bed,
            grid,
            travel,
            margin,
            reach,
            append_thr,
            stepped,
            slack,
            near: Vec::new(),
            looks: 0,
            scratch: Vec::new(),
            cells: Vec::new(),
        })
    }
}

/// A certificate: the step to be stepped again, the step of the next calendar entry, the
/// swept box.
struct Certificate {
    wake: u64,
    next: u64,
    lo: DVec3,
    hi: DVec3,
}

/// Earliest τ > 0 at which h0 + h1 τ + ½ a τ² reaches 0, for h0 > 0.
fn first_crossing(h0: f64, h1: f64, a: f64) -> Option<f64> {
    let (qa, qb, qc) = (0.5 * a, h1, h0);
    if qa == 0.0 {
        return (qb < 0.0).then(|| -qc / qb);
    }
    let disc = qb * qb - 4.0 * qa * qc;
    if disc < 0.0 {
        return None;
    }
    let q = -0.5 * (qb + qb.signum() * disc.sqrt());
    let mut best: Option<f64> = None;
    for r in [q / qa, if q != 0.0 { qc / q } else { f64::NAN }] {
        if r > 0.0 && best.is_none_or(|b| r < b) {
            best = Some(r);
        }
    }
    best
}

/// The first step after `now` at which `cond` holds, near the continuous estimate `tau` (s
/// after `now`): the estimate is corrected by evaluating `cond` at grid steps, so the step is
/// the one the parabola evaluated at grid steps gives.
fn first_step(now: u64, tau: Option<f64>, dt: f64, cond: impl Fn(u64) -> bool) -> u64 {
    let Some(tau) = tau.filter(|t| t.is_finite()) else {
        return u64::MAX;
    };
    let steps = (tau / dt).ceil();
    if steps >= 1e15 {
        return u64::MAX;
    }
    let guess = now + (steps as u64).max(1);
    let mut s = guess;
    while s > now + 1 && cond(s - 1) {
        s -= 1;
    }
    for _ in 0..64 {
        if cond(s) {
            return s;
        }
        s += 1;
    }
    // Never reached for a root of a quadratic; an early re-examination is safe (the particle
    // is certified again from there).
    guess
}

impl<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool> Engine<N, T, I, PP> {
    /// The certificate of a particle at (p, v), radius r, at step `now` ([`MrCtx`]); `slot` is
    /// its own slot (skipped among the free ones), and the free partners whose contact comes
    /// first have their own wake brought forward.
    fn certify(&mut self, slot: u32, now: u64) -> Certificate {
        let dt = self.cfg.dt;
        let g = self.cfg.gravity;
        let me = self.free.grains[slot as usize].clone();
        let (p, v) = me.at(now, dt, g);
        let r = me.radius;
        let mr = self.mr.as_mut().expect("multirate context");
        self.free.stats.certificates += 1;
        // Window: a travel of at most `travel` from p.
        let (sv, sg) = (v.length(), g.length());
        let tau_w = 2.0 * mr.travel / (sv + (sv * sv + 2.0 * sg * mr.travel).sqrt());
        let mut end = now + ((tau_w / dt).floor() as u64).max(1);
        let tau_end = (end - now) as f64 * dt;
        // Swept box of the centre over [0, tau_end]: the end points and the apex per axis.
        let q = |t: f64| p + t * v + (0.5 * t * t) * g;
        let (mut lo, mut hi) = (p.min(q(tau_end)), p.max(q(tau_end)));
        for a in 0..3 {
            if g[a] != 0.0 {
                let t = -v[a] / g[a];
                if t > 0.0 && t < tau_end {
                    let x = q(t)[a];
                    lo[a] = lo[a].min(x);
                    hi[a] = hi[a].max(x);
                }
            }
        }
        let pad = DVec3::splat(r + 0.5 * mr.margin);
        let (lo, hi) = (lo - pad, hi + pad);
        // A window's end is not a wake-up: the particle is certified again from its parabola.
        let mut wake = u64::MAX;
        // Bed grains: the first root at r + R + m within the window.
        let off = p - self.domain.wrap(p);
        for e in mr.bed.near(p) {
            let c = e.center + off;
            let sigma = r + e.radius + mr.margin;
            if let Some(t) = fixed_contact_within(p - c, v, g, sigma, RootMethod::Isolate, tau_end)
            {
                wake = wake.min(now + (t / dt).floor() as u64);
            }
        }
        // Free particles: straight relative motion (particles do not interact in tracer mode).
        let mut near = std::mem::take(&mut mr.scratch);
        if PP {
            mr.grid.query(lo, hi, &self.free, &mut near);
        } else {
            near.clear();
        }
        let (len, per) = (self.domain.lengths(), self.domain.periodic());
        for &h in &near {
            if h == slot {
                continue;
            }
            let o = &self.free.grains[h as usize];
            let (ph, vh) = o.at(now, dt, g);
            let sigma = r + o.radius + mr.margin;
            if let Some(t) = pair_contact(min_image(p - ph, len, per), v - vh, sigma) {
                let w = now + (t / dt).floor() as u64;
                wake = wake.min(w);
                if w < o.wake {
                    let o = &mut self.free.grains[h as usize];
                    o.wake = w;
                    if w < o.next {
                        let old = (o.next, h, o.epoch);
                        self.free.calendar.remove(&old);
                        self.free.schedule(h, w.max(now));
                    }
                }
            }
        }
        self.mr.as_mut().expect("multirate context").scratch = near;
        // Observers' planes.
        let floor = self.cfg.observers.exit_floor_z;
        // Grid positions as the calendar evaluates them (from k0), so the step found is the
        // one at which the crossing is recorded.
        let at = |k: u64| me.at(k, dt, g).0;
        let exit = first_step(now, first_crossing(p.z - r - floor, v.z, g.z), dt, |k| {
            at(k).z - r <= floor
        });
        end = end.min(exit);
        if let Some(pz) = self.cfg.observers.passage_z
            && !me.passed
            && p.z >= pz
        {
            let pass = first_step(now, first_crossing(p.z - pz, v.z, g.z), dt, |k| {
                at(k).z < pz
            });
            end = end.min(pass);
        }
        let wake = wake.max(now);
        Certificate {
            wake,
            next: end.min(wake),
            lo,
            hi,
        }
    }

    /// Files slot's certificate: generation, calendar, box grid.
    fn file(&mut self, slot: u32, c: &Certificate) {
        let gr = &mut self.free.grains[slot as usize];
        gr.epoch = gr.epoch.wrapping_add(1);
        gr.wake = c.wake;
        gr.lo = c.lo;
        gr.hi = c.hi;
        let epoch = gr.epoch;
        self.free.restamp(slot);
        self.free.schedule(slot, c.next);
        // The box grid serves particle contacts only.
        if PP {
            let mr = self.mr.as_mut().expect("multirate context");
            let mut cells = std::mem::take(&mut mr.cells);
            mr.grid
                .insert(slot, epoch, c.lo, c.hi, &self.free, &mut cells);
            let (len, per) = (self.domain.lengths(), self.domain.periodic());
            // A list within r + reach + slack ≤ pad of the box is anchored in one of its cells.
            for &cell in &cells {
                for &(i, look) in &mr.grid.anchors[cell] {
                    let Some(nr) = mr.near.get_mut(i as usize) else {
                        continue;
                    };
                    let s = self.cols.radius[i as usize] + mr.reach + mr.slack;
                    if nr.valid && nr.look == look && box_dist2(nr.q, c.lo, c.hi, len, per) <= s * s
                    {
                        nr.boxes.push((slot, epoch));
                    }
                }
            }
            mr.cells = cells;
        }
    }

    /// The multi-rate pass at the end of the observers' pass of step `now`: due calendar
    /// entries, particles going free, free particles a stepped one reaches.
    pub(crate) fn multirate_pass<O: Observer + ?Sized>(&mut self, obs: &mut O) {
        let now = self.clock.step;
        let dt = self.cfg.dt;
        let g = self.cfg.gravity;
        let time = self.time();
        let mut wake_slots: Vec<u32> = Vec::new();
        // 1. Due entries.
        while let Some(&(s, slot, epoch)) = self.free.calendar.first() {
            if s > now {
                break;
            }
            self.free.calendar.pop_first();
            let gr = &self.free.grains[slot as usize];
            if !gr.live || gr.tentative || gr.epoch != epoch || gr.next != s {
                continue;
            }
            let (p, v) = gr.at(now, dt, g);
            let r = gr.radius;
            let pz = self.cfg.observers.passage_z.unwrap_or(f64::NEG_INFINITY);
            if p.z < pz && !gr.passed {
                let rec = PassageRecord { id: gr.id, time };
                self.free.grains[slot as usize].passed = true;
                self.watch.recorder.passage(&rec);
                obs.passage(&rec);
            }
            let gr = &self.free.grains[slot as usize];
            if p.z - r <= self.cfg.observers.exit_floor_z {
                let rec = ExitRecord {
                    id: gr.id,
                    time,
                    x: p.x,
                    y: p.y,
                };
                if self.cfg.track_dissipation {
                    self.ledger.exited += 0.5 * gr.mass * v.length_squared()
                        + if I::ROTATION {
                            0.2 * gr.mass * gr.radius * gr.radius * gr.omega.length_squared()
                        } else {
                            0.0
                        }
                        - gr.mass * g.dot(p);
                }
                self.watch.recorder.exit(&rec);
                obs.exit(&rec);
                self.free.stats.free_exits += 1;
                self.free.release(slot);
                continue;
            }
            if now >= gr.wake {
                wake_slots.push(slot);
                continue;
            }
            // A window's end or a plane: a new certificate from the same parabola.
            let c = self.certify(slot, now);
            self.file(slot, &c);
        }
        // 2. Stepped particles that may go free: when the lists are re-filed anyway (the
        //    displacement rule fired this step, or an exact search re-files at every step), and
        //    else every FREE_EVERY steps, so that going free costs at most one re-filing per
        //    FREE_EVERY steps however many particles leave; the lists must still be those of
        //    the stepped particles (no exit this step), as `try_free` reads them by index.
        let mut tentative: Vec<(usize, u32)> = Vec::new();
        let refiling = !self.lists.valid || matches!(self.policy, RebuildPolicy::EveryStep);
        if (refiling || now.is_multiple_of(FREE_EVERY)) && self.lists_current() {
            tentative = self.try_free(now);
        }
        // 3. Every stepped particle wakes the free ones it reaches; a tentative one it reaches
        //    stays stepped.
        let reach = self.mr.as_ref().expect("multirate context").reach;
        // `try_free` lists them in index order.
        let is_tentative = |i: usize| tentative.binary_search_by_key(&i, |t| t.0).is_ok();
        let mut hits = std::mem::take(&mut self.mr.as_mut().expect("ctx").scratch);
        let mut cancel: Vec<u32> = Vec::new();
        if PP && self.free.live > 0 {
            let mr = self.mr.as_mut().expect("multirate context");
            let (c, set) = (&self.cols, &self.free);
            let (len, per) = (self.domain.lengths(), self.domain.periodic());
            let slack2 = mr.slack * mr.slack;
            mr.near.resize_with(c.len(), Near::default);
            for i in 0..c.len() {
                if !tentative.is_empty() && is_tentative(i) {
                    continue;
                }
                let (p, ri) = (c.pos[i], c.radius[i]);
                let nr = &mut mr.near[i];
                debug_assert!(
                    !nr.valid || nr.id == c.id[i],
                    "near list of another particle"
                );
                if !nr.valid || (p - nr.q).length_squared() > slack2 {
                    mr.grid
                        .query_point(p, ri + reach + mr.slack, set, &mut hits);
                    nr.boxes.clear();
                    nr.boxes
                        .extend(hits.iter().map(|&h| (h, set.grains[h as usize].epoch)));
                    (nr.valid, nr.id, nr.q, nr.look) = (true, c.id[i], p, mr.looks);
                    let cell = mr.grid.grid.cell_of(p) as usize;
                    let near = &mr.near;
                    let a = &mut mr.grid.anchors[cell];
                    // Stale anchors go when their cell is next written.
                    a.retain(|&(j, look)| {
                        near.get(j as usize)
                            .is_some_and(|n| n.valid && n.look == look)
                    });
                    a.push((i as u32, mr.looks));
                    mr.looks += 1;
                }
                let nr = &mut mr.near[i];
                nr.boxes.retain(|&(h, ep)| set.is_current(h, ep));
                for &(h, _) in &nr.boxes {
                    let g = &set.grains[h as usize];
                    if box_dist2(p, g.lo, g.hi, len, per) <= (ri + reach) * (ri + reach) {
                        if g.tentative {
                            cancel.push(h);
                        } else {
                            wake_slots.push(h);
                        }
                    }
                }
            }
        }
        self.mr.as_mut().expect("multirate context").scratch = hits;
        // 4. Apply: tentative ones leave the columns (highest index first, so the indices of
        //    the others hold), woken ones join them in id order.
        cancel.sort_unstable();
        cancel.dedup();
        let mut leaving: Vec<(usize, u32)> = Vec::new();
        for (i, slot) in tentative {
            if cancel.binary_search(&slot).is_ok() {
                self.free.release(slot);
                self.refuse(i, now);
            } else {
                leaving.push((i, slot));
            }
        }
        leaving.sort_unstable_by_key(|&(i, _)| std::cmp::Reverse(i));
        let changed = !leaving.is_empty() || !wake_slots.is_empty();
        for &(i, slot) in &leaving {
            self.free.grains[slot as usize].tentative = false;
            self.remove(i);
            self.free.stats.flights += 1;
        }
        wake_slots.sort_unstable();
        wake_slots.dedup();
        let mut woken: Vec<(u32, u32)> = wake_slots
            .into_iter()
            .filter(|&s| self.free.grains[s as usize].live)
            .map(|s| (self.free.grains[s as usize].id, s))
            .collect();
        woken.sort_unstable();
        // Woken particles get lists of their own while the others' lists stand; anything else
        // that changed the columns re-files every list at the next step.
        let thr = self.mr.as_ref().expect("multirate context").append_thr;
        let mut append = match thr {
            Some(_) => self.lists.valid && leaving.is_empty() && self.lists_current(),
            None => false,
        };
        if append && PP && !woken.is_empty() {
            let mr = self.mr.as_mut().expect("multirate context");
            if let Some(sc) = mr.stepped.as_mut() {
                sc.begin();
                for (j, &p) in self.cols.pos.iter().enumerate() {
                    sc.push(j, p);
                }
            }
        }
        for (_, slot) in woken {
            self.activate(slot, now);
            if append {
                let i = self.cols.len() - 1;
                append = self.append_woken(i, thr.unwrap_or_default());
                if let Some(sc) = self
                    .mr
                    .as_mut()
                    .and_then(|m| m.stepped.as_mut())
                    .filter(|_| PP)
                {
                    sc.push(i, self.cols.pos[i]);
                }
            }
        }
        if changed && !append {
            self.lists.valid = false;
        }
        if cfg!(debug_assertions) && now.is_multiple_of(DEBUG_CHECK_EVERY) {
            self.assert_free_clear();
        }
    }

    /// Debug builds: no free particle overlaps a bed grain or a stepped particle (design note
    /// E6, with the plain overlap test) — a missed wake-up would show as such an overlap.
    fn assert_free_clear(&self) {
        let (now, dt, g) = (self.clock.step, self.cfg.dt, self.cfg.gravity);
        let mr = self.mr.as_ref().expect("multirate context");
        let (len, per) = (self.domain.lengths(), self.domain.periodic());
        for s in self.free.live_slots() {
            let gr = &self.free.grains[s];
            let (p, _) = gr.at(now, dt, g);
            let off = p - self.domain.wrap(p);
            for e in mr.bed.near(p) {
                let d = (p - (e.center + off)).length();
                assert!(
                    d > gr.radius + e.radius,
                    "free particle {} overlaps bed grain {} at step {now}",
                    gr.id,
                    e.index
                );
            }
            if PP {
                for j in 0..self.cols.len() {
                    let d = min_image(p - self.cols.pos[j], len, per).length();
                    assert!(
                        d > gr.radius + self.cols.radius[j],
                        "free particle {} overlaps stepped particle {} at step {now}",
                        gr.id,
                        self.cols.id[j]
                    );
                }
            }
        }
    }

    /// Stepped particles that may go free now: their free-grain records are filed as
    /// tentative (index in the columns, slot).
    fn try_free(&mut self, now: u64) -> Vec<(usize, u32)> {
        let n = self.cols.len();
        let g = self.cfg.gravity;
        let margin = self.mr.as_ref().expect("multirate context").margin;
        let mut cand = vec![false; n];
        for i in 0..n {
            if self.watch.try_free[i] > now {
                continue;
            }
            let w = if I::ROTATION {
                self.cols.omega[i]
            } else {
                DVec3::ZERO
            };
            if self.integ.in_free_flight(i, g, w) {
                cand[i] = true;
            } else {
                // In contact: the next attempt comes soon after it ends.
                self.watch.backoff[i] = RETRY_AFTER as u32;
            }
        }
        if !cand.iter().any(|&c| c) {
            return Vec::new();
        }
        // Bed grains from the bed index, which is complete wherever the particles are (the
        // lists, filed before the displacement rule fired, may lack a grain now within the
        // margin). Stepped neighbours from the lists only sift: step 3 of the pass checks every
        // stepped particle against the new box.
        let (c, l) = (&self.cols, &self.lists);
        let mr = self.mr.as_ref().expect("multirate context");
        for i in 0..n {
            if !cand[i] {
                continue;
            }
            let (p, r) = (c.pos[i], c.radius[i]);
            let off = p - self.domain.wrap(p);
            for e in mr.bed.near(p) {
                let s = r + e.radius + margin;
                if (p - (e.center + off)).length_squared() <= s * s {
                    cand[i] = false;
                    break;
                }
            }
        }
        if PP {
            for i in 0..n {
                for ent in &l.pp[l.pp_start[i] as usize..l.pp_start[i + 1] as usize] {
                    let j = ent.j as usize;
                    if !(cand[i] || cand[j]) {
                        continue;
                    }
                    let d = c.pos[i] - (c.pos[j] + self.shifts[ent.shift as usize]);
                    let s = c.radius[i] + c.radius[j] + margin;
                    if d.length_squared() <= s * s {
                        cand[i] = false;
                        cand[j] = false;
                    }
                }
            }
        }
        let mut out = Vec::new();
        for i in 0..n {
            if !cand[i] {
                continue;
            }
            let c = &self.cols;
            let gr = FreeGrain {
                id: c.id[i],
                radius: c.radius[i],
                mass: c.mass[i],
                material: c.material[i],
                k0: now,
                x0: c.pos[i],
                v0: c.vel[i],
                omega: if I::ROTATION { c.omega[i] } else { DVec3::ZERO },
                passed: self.watch.passed[i],
                rest_since: self.watch.rest_since[i],
                rest_ref: self.watch.rest_ref[i],
                epoch: 0,
                next: u64::MAX,
                wake: u64::MAX,
                lo: DVec3::ZERO,
                hi: DVec3::ZERO,
                live: true,
                tentative: true,
            };
            let slot = self.free.alloc(gr);
            let cert = self.certify(slot, now);
            if cert.next < now + MIN_FLIGHT {
                self.free.release(slot);
                self.refuse(i, now);
                continue;
            }
            self.file(slot, &cert);
            out.push((i, slot));
        }
        out
    }

    /// A refused attempt of stepped particle `i` to go free at step `now`.
    fn refuse(&mut self, i: usize, now: u64) {
        let w = &mut self.watch;
        let b = u64::from(w.backoff[i]);
        w.try_free[i] = now + b;
        w.backoff[i] = (2 * b).min(RETRY_MAX) as u32;
        self.free.stats.refused += 1;
    }

    /// Hands free particle `slot` back to the columns, at its state of step `now`.
    fn activate(&mut self, slot: u32, now: u64) {
        let (dt, g) = (self.cfg.dt, self.cfg.gravity);
        let gr = self.free.grains[slot as usize].clone();
        let (p, v) = gr.at(now, dt, g);
        let c = &mut self.cols;
        c.id.push(gr.id);
        c.pos.push(p);
        c.vel.push(v);
        if I::ROTATION {
            c.omega.push(gr.omega);
            c.alpha.push(DVec3::ZERO);
        }
        c.radius.push(gr.radius);
        c.mass.push(gr.mass);
        c.material.push(gr.material);
        c.acc.push(g);
        let w = &mut self.watch;
        w.passed.push(gr.passed);
        w.rest_since.push(gr.rest_since);
        w.rest_ref.push(gr.rest_ref);
        w.try_free.push(now + 1);
        w.backoff.push(RETRY_AFTER as u32);
        self.lists.ref_pos.push(p);
        self.integ.push(g, DVec3::ZERO);
        self.free.stats.wakeups += 1;
        self.free.stats.skipped_particle_steps += now - gr.k0;
        self.free.release(slot);
    }

    /// Files the contact lists of the particle just woken at index `i` (the last), leaving
    /// every other list as it is: the bed grains within r + R + thr and the stepped particles
    /// within r + r_j + 3 thr, with fresh histories (a free particle touches nothing). They stay
    /// complete until the displacement rule re-files every list: by then this particle is
    /// within thr of where it woke, and a partner within thr of its own reference, so within
    /// 2 thr of where it is now. Returns false, changing nothing, when a partner's image is
    /// beyond the shift table (the caller then re-files every list, which reports it).
    fn append_woken(&mut self, i: usize, thr: f64) -> bool {
        let mr = self.mr.as_ref().expect("multirate context");
        let (c, l) = (&self.cols, &mut self.lists);
        debug_assert!(l.owner.len() == i && c.len() == i + 1 && l.ref_pos.len() == i + 1);
        let (p, r) = (c.pos[i], c.radius[i]);
        let (len, per) = (self.domain.lengths(), self.domain.periodic());
        let mut bed: Vec<(u32, DVec3, f64)> = Vec::new();
        for e in mr.bed.near(p) {
            let k = e.index;
            let g = self.bed.pos[k as usize];
            let centre = g + image_shift(p - g, len, per);
            let s = r + e.radius + thr;
            if (p - centre).length_squared() <= s * s {
                bed.push((k, centre, e.radius));
            }
        }
        bed.sort_unstable_by_key(|b| b.0);
        bed.dedup_by_key(|b| b.0);
        let mut pp: Vec<(u32, u32, u32)> = Vec::new();
        if PP {
            // Cells at least 2 r_max + 3 thr wide hold every partner within reach.
            let sc = mr.stepped.as_ref().expect("stepped cells with append_thr");
            let mut missing = false;
            sc.around(p, |j| {
                let sh = image_shift(p - c.pos[j], len, per);
                let s = r + c.radius[j] + 3.0 * thr;
                if (p - (c.pos[j] + sh)).length_squared() <= s * s {
                    match shift_code(sh, len).0 {
                        Some(code) => pp.push((c.id[j], j as u32, code)),
                        None => missing = true,
                    }
                }
            });
            if missing {
                return false;
            }
            // In partner order, as a re-filing files them.
            pp.sort_unstable();
        }
        let fresh = ContactHistory::<N, T>::default();
        for (k, centre, radius) in bed {
            l.bed.push(BedEntry {
                centre,
                radius,
                hist: fresh,
            });
            l.bed_key.push(k);
        }
        l.bed_start.push(l.bed.len() as u32);
        for (key, j, shift) in pp {
            l.pp.push(PpEntry {
                j,
                shift,
                hist: fresh,
            });
            l.pp_key.push(key);
        }
        l.pp_start.push(l.pp.len() as u32);
        l.owner.push(c.id[i]);
        true
    }

    /// Rebuilds the box grid from the free set (after a restore).
    pub(crate) fn refile_free(&mut self) {
        for s in 0..self.free.grains.len() {
            self.free.restamp(s as u32);
        }
        let slots: Vec<usize> = self.free.live_slots().collect();
        if let Some(mr) = self.mr.as_mut().filter(|_| PP) {
            for s in slots {
                let g = &self.free.grains[s];
                let (epoch, lo, hi) = (g.epoch, g.lo, g.hi);
                mr.grid
                    .insert(s as u32, epoch, lo, hi, &self.free, &mut mr.cells);
            }
        }
    }

    /// Calls `f(id, position, velocity, radius)` for every free particle at the current step,
    /// in slot order.
    pub(crate) fn for_each_free(&self, mut f: impl FnMut(&FreeGrain, DVec3, DVec3)) {
        let (now, dt, g) = (self.clock.step, self.cfg.dt, self.cfg.gravity);
        for s in self.free.live_slots() {
            let gr = &self.free.grains[s];
            let (p, v) = gr.at(now, dt, g);
            f(gr, p, v);
        }
    }

    /// The trapping rule's check for the free particles (as `rest_check` does for the stepped
    /// ones); returns whether all of them meet it.
    pub(crate) fn rest_check_free(&mut self, time: f64) -> bool {
        let (now, dt, g) = (self.clock.step, self.cfg.dt, self.cfg.gravity);
        let reach = self.cfg.rest_radius;
        let rest_time = self.cfg.stop.rest_time;
        let mut all = true;
        for s in 0..self.free.grains.len() {
            let gr = &mut self.free.grains[s];
            if !gr.live || gr.tentative {
                continue;
            }
            let (p, _) = gr.at(now, dt, g);
            let moved = (p - gr.rest_ref).length_squared();
            if moved > reach * reach || moved.is_nan() || gr.rest_since.is_nan() {
                gr.rest_ref = p;
                gr.rest_since = time;
            }
            all &= time - gr.rest_since >= rest_time;
        }
        all
    }

    /// Multi-rate counters, including the particle-steps the free particles are skipping now.
    pub fn multirate_stats(&self) -> MultirateStats {
        let mut s = self.free.stats;
        let now = self.clock.step;
        for k in self.free.live_slots() {
            s.skipped_particle_steps += now - self.free.grains[k].k0;
        }
        s
    }

    /// Free (not stepped) particles now; 0 with plain stepping.
    pub fn free_len(&self) -> usize {
        self.free.live
    }
}
