//! Processing one event: free flight to the event time, the collision operator with the TC
//! model (3.17) and the rest rule, exits and cell crossings.

use glam::DVec3;
use tamis_core::{ExitRecord, MaterialId, Observer, TrappedRecord};

use super::{EventEngine, EventKindRecord, EventRecord, State};
use crate::calendar::{Event, EventKind};
use crate::config::TcPairRule;
use crate::operator::{Restitution, Side, collide_fixed, collide_pair};

impl EventEngine {
    /// Restitution of the material pair `(a, b)`, from the table checked at construction.
    fn restitution(&self, a: MaterialId, b: MaterialId) -> Restitution {
        self.e_table[a as usize * self.nmat + b as usize]
    }

    /// Whether particle `i` collided less than t_c ago: its next collision is elastic (TC
    /// model, Lominé 2007 §3.4.4, (3.17)).
    fn tc_elastic(&self, i: usize) -> bool {
        self.cfg.t_c > 0.0 && self.now - self.t_last[i] < self.cfg.t_c
    }

    /// Applies the valid event `ev` (the clock is already at its time), reports what it
    /// recorded to the recorder and `obs`, and re-predicts what it changed.
    pub(super) fn process<O: Observer + ?Sized>(&mut self, ev: Event, obs: &mut O) -> EventRecord {
        let t = ev.time;
        let i = ev.i as usize;
        let mut rec = EventRecord {
            time: t,
            kind: EventKindRecord::Sample,
            approach_speed: 0.0,
            restitution: 0.0,
            rested: false,
        };
        match ev.kind {
            EventKind::Sample => {
                self.mix.other += 1;
                self.take_sample(t, obs);
            }
            EventKind::Exit => {
                self.mix.exits += 1;
                self.advance(i, t, obs);
                let r = ExitRecord {
                    id: self.id[i],
                    time: t,
                    x: self.pos[i].x,
                    y: self.pos[i].y,
                };
                self.report_exit(obs, r);
                // Exited particles stay filed in their (bottom-layer) cell and are skipped by
                // state: the double-link lists only remove by swap, which would renumber.
                self.state[i] = State::Exited;
                self.counter[i] = self.counter[i].wrapping_add(1);
                self.active -= 1;
                rec.kind = EventKindRecord::Exit { i };
            }
            EventKind::Cell { axis, dir } => {
                self.mix.cell_crossings += 1;
                self.advance(i, t, obs);
                let c = self.grid.unindex(self.cells.cell_of_sphere(i as u32));
                if let Some(next) = self.grid.across(c, axis as usize, dir > 0) {
                    self.cells.move_to(i as u32, self.grid.index(next));
                }
                // The trajectory is unchanged, so every event already predicted for i stays
                // valid: only the newly adjacent layer, the new bed list and the next face.
                self.push_pairs(i, Some((axis as usize, dir > 0)));
                let horizon = self.push_cell(i);
                self.push_grain(i, horizon);
                rec.kind = EventKindRecord::CellCrossing { i };
            }
            EventKind::Plane => {
                self.mix.plane += 1;
                self.advance(i, t, obs);
                let pl = self.cfg.plane.expect("plane events need a plane");
                let mut e = self.restitution(self.mat[i], pl.material);
                if self.tc_elastic(i) {
                    e = Restitution {
                        normal: 1.0,
                        tangential: -1.0,
                    };
                }
                rec.approach_speed = (-self.vel[i].z).max(0.0);
                rec.restitution = e.normal;
                self.hit_fixed(i, DVec3::Z, e);
                rec.rested = self.after_collision(i, obs);
                rec.kind = EventKindRecord::Plane { i };
            }
            EventKind::Grain { k } => {
                self.mix.particle_grain += 1;
                self.advance(i, t, obs);
                let k = k as usize;
                // At contact |r| = R + r < L/2 (checked by the bed index), so the minimum image
                // is the grain the prediction used.
                let n = unit(self.domain.min_image(self.pos[i] - self.bed_pos[k]));
                let mut e = self.restitution(self.mat[i], self.bed_mat[k]);
                if self.tc_elastic(i) {
                    e = Restitution {
                        normal: 1.0,
                        tangential: -1.0,
                    };
                }
                rec.approach_speed = (-self.vel[i].dot(n)).max(0.0);
                rec.restitution = e.normal;
                self.hit_fixed(i, n, e);
                rec.rested = self.after_collision(i, obs);
                rec.kind = EventKindRecord::ParticleGrain { i, k };
            }
            EventKind::Pair { j, .. } => {
                self.mix.particle_particle += 1;
                let j = j as usize;
                self.advance(i, t, obs);
                let mut e = self.restitution(self.mat[i], self.mat[j]);
                let resting = self.state[j] == State::Resting;
                let elastic = if resting {
                    self.tc_elastic(i)
                } else {
                    self.advance(j, t, obs);
                    match self.cfg.tc_pair_rule {
                        TcPairRule::Either => self.tc_elastic(i) || self.tc_elastic(j),
                        TcPairRule::Both => self.tc_elastic(i) && self.tc_elastic(j),
                    }
                };
                if elastic {
                    e = Restitution {
                        normal: 1.0,
                        tangential: -1.0,
                    };
                }
                let n = unit(self.pair_delta(self.pos[i], self.pos[j]));
                rec.approach_speed = (-(self.vel[i] - self.vel[j]).dot(n)).max(0.0);
                rec.restitution = e.normal;
                if resting {
                    self.hit_fixed(i, n, e);
                    rec.rested = self.after_collision(i, obs);
                } else {
                    let si = self.side(i);
                    let sj = self.side(j);
                    let (a, b) = if self.cfg.rotation {
                        collide_pair::<true>(n, si, sj, e)
                    } else {
                        collide_pair::<false>(n, si, sj, e)
                    };
                    self.vel[i] = a.vel;
                    self.omega[i] = a.omega;
                    self.vel[j] = b.vel;
                    self.omega[j] = b.omega;
                    let ri = self.after_collision(i, obs);
                    let rj = self.after_collision(j, obs);
                    rec.rested = ri || rj;
                }
                rec.kind = EventKindRecord::ParticleParticle { i, j };
            }
        }
        rec
    }

    /// The collision operator's view of particle `i`.
    fn side(&self, i: usize) -> Side {
        Side {
            vel: self.vel[i],
            omega: self.omega[i],
            mass: self.mass[i],
            radius: self.radius[i],
        }
    }

    fn hit_fixed(&mut self, i: usize, n: DVec3, e: Restitution) {
        let s = self.side(i);
        let a = if self.cfg.rotation {
            collide_fixed::<true>(n, s, e)
        } else {
            collide_fixed::<false>(n, s, e)
        };
        self.vel[i] = a.vel;
        self.omega[i] = a.omega;
        // A particle sliding over a fixed sphere (or plane) with gravity pressing it on leaves
        // each (elastic, under TC) bounce with a vanishing normal speed, and the next contact is
        // predicted at the same instant: an endless zero-time loop. With TC on, guarantee a flight
        // of at least t_c before it can touch again: outward normal speed >= g_n t_c / 2. This is
        // an explicit, bounded energy source of at most m (g t_c)^2 / 8 per contact, documented in
        // `EventConfig::t_c`; with TC off the stall detector reports the collapse instead.
        if self.cfg.t_c > 0.0 {
            let g_n = self.g * n.z;
            if g_n > 0.0 {
                let v_min = 0.5 * g_n * self.cfg.t_c;
                let v_n = self.vel[i].dot(n);
                if v_n < v_min {
                    self.vel[i] += (v_min - v_n) * n;
                }
            }
        }
    }

    /// TC clock, rest rule, then re-prediction. Returns whether the particle was put to rest.
    fn after_collision<O: Observer + ?Sized>(&mut self, i: usize, obs: &mut O) -> bool {
        self.t_last[i] = self.now;
        if let Some(rest) = self.cfg.rest {
            if self.vel[i].length() < self.stop.rest_speed {
                if self.low_count[i] == 0 {
                    self.low_since[i] = self.now;
                }
                self.low_count[i] += 1;
                if self.low_count[i] >= rest.collisions {
                    self.make_rest(i, obs);
                    return true;
                }
            } else {
                self.low_count[i] = 0;
            }
        }
        self.schedule(i);
        false
    }

    /// Puts particle `i` to rest where it is (the rest rule): an immobile obstacle from now on.
    fn make_rest<O: Observer + ?Sized>(&mut self, i: usize, obs: &mut O) {
        self.vel[i] = DVec3::ZERO;
        self.omega[i] = DVec3::ZERO;
        self.state[i] = State::Resting;
        self.counter[i] = self.counter[i].wrapping_add(1);
        self.active -= 1;
        let r = TrappedRecord {
            id: self.id[i],
            position: self.pos[i],
            since: self.low_since[i],
        };
        self.report_trapped(obs, r);
        // Neighbours predicted against a moving i; re-predict them against the obstacle.
        let mut nb = Vec::new();
        self.for_neighbours(i, None, |j| nb.push(j));
        for j in nb {
            if j != i
                && self.state[j] == State::Active
                && let Some(tau) = self.predict_pair(j, i)
            {
                let kind = EventKind::Pair {
                    j: i as u32,
                    cj: self.counter[i],
                };
                self.push_event(j, tau, kind);
            }
        }
    }
}

/// Unit vector along `d` (+z for a zero vector: at a predicted contact the centres are a
/// contact distance apart, so this is only a guard).
#[inline]
fn unit(d: DVec3) -> DVec3 {
    let l = d.length();
    if l > 0.0 { d / l } else { DVec3::Z }
}
