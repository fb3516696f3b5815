//! Predicting events: pair, grain, plane, exit and cell-crossing times of one particle, the
//! neighbour search over the cells, and the validity test of calendar entries (collision
//! counters, Lominé 2007 §3.4.3).

use glam::DVec3;

use super::{EventEngine, State};
use crate::calendar::{Event, EventKind};
use crate::predict::{
    fall_time, fixed_contact, flight, pair_contact, plane_contact, quartic_coefficients,
};

impl EventEngine {
    /// Full re-prediction of particle `i` (its trajectory changed): bump its counter so every
    /// older event of `i` goes stale, then predict everything anew.
    pub(super) fn schedule(&mut self, i: usize) {
        self.counter[i] = self.counter[i].wrapping_add(1);
        self.push_pairs(i, None);
        let horizon = self.push_cell(i);
        self.push_grain(i, horizon);
        let h = self.pos[i].z - self.radius[i] - self.observe.exit_floor_z;
        let tau = fall_time(h, self.vel[i].z, self.g);
        self.push_event(i, tau, EventKind::Exit);
        if let Some(pl) = self.cfg.plane {
            let h = self.pos[i].z - self.radius[i] - pl.z;
            let tau = plane_contact(h, self.vel[i].z, self.g);
            self.push_event(i, tau, EventKind::Plane);
        }
    }

    /// Earliest contact of active particle `i` (at the current time) with particle `j`.
    #[inline]
    pub(super) fn predict_pair(&self, i: usize, j: usize) -> Option<f64> {
        let sigma = self.radius[i] + self.radius[j];
        if self.state[j] == State::Resting {
            let r = self.pair_delta(self.pos[i], self.pos[j]);
            return fixed_contact(r, self.vel[i], self.accel, sigma, self.cfg.root_method);
        }
        let (pj, vj) = flight(
            self.pos[j],
            self.vel[j],
            self.accel,
            self.now - self.t_local[j],
        );
        let r = self.pair_delta(self.pos[i], pj);
        pair_contact(r, self.vel[i] - vj, sigma)
    }

    /// Calls `f` for every particle filed in the 27 cells around particle `i`'s cell, or with
    /// `layer = Some((axis, positive))` only in the 3 × 3 layer beyond the face just crossed
    /// (the cells that were not neighbours before the crossing).
    pub(super) fn for_neighbours(
        &self,
        i: usize,
        layer: Option<(usize, bool)>,
        mut f: impl FnMut(usize),
    ) {
        let c = self.grid.unindex(self.cells.cell_of_sphere(i as u32));
        match layer {
            None => self.grid.for_each_neighbour(c, 1, |cell| {
                self.cells.for_each_in(cell, |j| f(j as usize));
            }),
            Some((axis, positive)) => {
                let Some(beyond) = self.grid.across(c, axis, positive) else {
                    return;
                };
                // The 3 × 3 cells around `beyond` in the two other axes (wrapped or clipped,
                // each distinct cell once).
                let (a1, a2) = match axis {
                    0 => (1, 2),
                    1 => (0, 2),
                    _ => (0, 1),
                };
                let around = |b: usize| -> ([u32; 3], usize) {
                    let mut v = [beyond[b]; 3];
                    let mut m = 1;
                    for up in [false, true] {
                        if let Some(x) = self.grid.across(beyond, b, up)
                            && !v[..m].contains(&x[b])
                        {
                            v[m] = x[b];
                            m += 1;
                        }
                    }
                    (v, m)
                };
                let (v1, m1) = around(a1);
                let (v2, m2) = around(a2);
                for &x1 in &v1[..m1] {
                    for &x2 in &v2[..m2] {
                        let mut cc = beyond;
                        cc[a1] = x1;
                        cc[a2] = x2;
                        self.cells
                            .for_each_in(self.grid.index(cc), |j| f(j as usize));
                    }
                }
            }
        }
    }

    /// Lateral image offset (multiple of the box lengths) of particle `i`'s unwrapped position
    /// relative to the frame of its bookkept (wrapped) cell.
    #[inline]
    fn image_offset(&self, i: usize) -> DVec3 {
        let c = self.grid.unindex(self.cells.cell_of_sphere(i as u32));
        let dims = self.grid.dims();
        let h = self.grid.cell_size();
        let lo = self.grid.lo();
        let len = self.domain.lengths();
        let mut off = DVec3::ZERO;
        for a in 0..2 {
            let n = f64::from(dims[a]);
            let u = ((self.pos[i][a] - lo[a]) / h[a]).floor();
            let ca = f64::from(c[a]);
            let unwrapped = ca + n * ((u - ca) / n).round();
            off[a] = (unwrapped / n).floor() * len[a];
        }
        off
    }

    /// Predicts the contacts of `i` with every particle in its 27 cells (or only the layer
    /// beyond a crossed face, see [`for_neighbours`](Self::for_neighbours)).
    pub(super) fn push_pairs(&mut self, i: usize, layer: Option<(usize, bool)>) {
        let mut found: [(u32, f64); 64] = [(0, 0.0); 64];
        let mut m = 0;
        let mut overflow = Vec::new();
        self.for_neighbours(i, layer, |j| {
            if j != i
                && self.state[j] != State::Exited
                && let Some(tau) = self.predict_pair(i, j)
            {
                if m < found.len() {
                    found[m] = (j as u32, tau);
                    m += 1;
                } else {
                    overflow.push((j as u32, tau));
                }
            }
        });
        for &(j, tau) in found[..m].iter().chain(overflow.iter()) {
            let kind = EventKind::Pair {
                j,
                cj: self.counter[j as usize],
            };
            self.push_event(i, tau, kind);
        }
    }

    /// Earliest bed contact of `i` before `horizon` (its next cell crossing, after which the
    /// new cell's list is searched again).
    pub(super) fn push_grain(&mut self, i: usize, horizon: f64) {
        let cell = self.cells.cell_of_sphere(i as u32);
        let p = self.pos[i] - self.image_offset(i);
        let v = self.vel[i];
        let ri = self.radius[i];
        let mut best: Option<(f64, u32)> = None;
        // Reachable distance before the horizon (see `fixed_contact_within`), squared tests.
        let reach = if horizon.is_finite() {
            (v.length() * horizon + 0.5 * self.g * horizon * horizon) * (1.0 + 1e-9)
        } else {
            f64::INFINITY
        };
        for e in self.bed_index.cell(cell) {
            let k = e.index;
            let r = p - e.center;
            let sigma = ri + e.radius;
            let lim = sigma + reach;
            if r.length_squared() > lim * lim {
                continue;
            }
            let q = quartic_coefficients(r, v, self.accel, sigma);
            if let Some(tau) = self.cfg.root_method.earliest_contact_within(&q, horizon)
                && best.is_none_or(|b| tau < b.0)
            {
                best = Some((tau, k));
            }
        }
        if let Some((tau, k)) = best {
            self.push_event(i, tau, EventKind::Grain { k });
        }
    }

    /// Schedules an event of particle `i` after `delay`, stamped with its collision counter
    /// (a later re-prediction of `i` makes it stale).
    #[inline]
    pub(super) fn push_event(&mut self, i: usize, delay: f64, kind: EventKind) {
        self.cal.push(Event {
            time: self.now + delay,
            i: i as u32,
            ci: self.counter[i],
            kind,
        });
    }

    /// Schedules the next cell crossing of `i` and returns its delay (∞ if none).
    pub(super) fn push_cell(&mut self, i: usize) -> f64 {
        let cell = self.cells.cell_of_sphere(i as u32);
        match self.grid.exit(cell, self.pos[i], self.vel[i], self.accel) {
            Some(x) => {
                let kind = EventKind::Cell {
                    axis: x.axis as u8,
                    dir: if x.positive { 1 } else { -1 },
                };
                self.push_event(i, x.t, kind);
                x.t
            }
            None => f64::INFINITY,
        }
    }
}

/// Whether calendar entry `e` still describes the future: its particles are still flying
/// (or, for a pair partner, at rest) and neither was re-predicted since it was scheduled; a
/// sample event, if it is the pending one at `sample_at` (an earlier request supersedes it).
pub(super) fn valid_event(e: &Event, counter: &[u32], state: &[State], sample_at: f64) -> bool {
    match e.kind {
        EventKind::Sample => e.time == sample_at,
        _ => {
            let i = e.i as usize;
            if state[i] != State::Active || counter[i] != e.ci {
                return false;
            }
            if let EventKind::Pair { j, cj } = e.kind {
                let j = j as usize;
                state[j] != State::Exited && counter[j] == cj
            } else {
                true
            }
        }
    }
}
