//! The observers' pass after each step: first passage, exit plane, box top, the lists'
//! displacement check, samples for the observers that ask, and the trapping rule. Every record
//! goes through the [`Observer`] seam, to the engine's [`Recorder`](tamis_core::Recorder) and
//! to the caller's observer alike.

use tamis_contact::{NormalLaw, TangentialLaw};
use tamis_core::{ExitRecord, Observer, PassageRecord, TrappedRecord, View};
use tamis_integrate::Integrator;

use super::Engine;

impl<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool> Engine<N, T, I, PP> {
    /// One pass after `correct`.
    pub(crate) fn observe<O: Observer + ?Sized>(&mut self, obs: &mut O) {
        let time = self.time();
        let floor = self.cfg.observers.exit_floor_z;
        let pz = self.cfg.observers.passage_z.unwrap_or(f64::NEG_INFINITY);
        let top = self.domain.hi().z;
        let thr = self.stale_displacement_sq();
        let mut exited = false;
        let mut above = 0;
        for i in (0..self.cols.len()).rev() {
            let p = self.cols.pos[i];
            if p.z < pz && !self.watch.passed[i] {
                self.watch.passed[i] = true;
                let rec = PassageRecord {
                    id: self.cols.id[i],
                    time,
                };
                self.watch.recorder.passage(&rec);
                obs.passage(&rec);
            }
            if p.z - self.cols.radius[i] <= floor {
                let rec = ExitRecord {
                    id: self.cols.id[i],
                    time,
                    x: p.x,
                    y: p.y,
                };
                self.watch.recorder.exit(&rec);
                obs.exit(&rec);
                if self.cfg.track_dissipation {
                    self.ledger.exited += self.mechanical_energy_of(i);
                }
                self.remove(i);
                exited = true;
                continue;
            }
            // The space above the bed is open: a grain thrown above the box top keeps flying
            // and comes back. The search grids clamp it into their top cells, where every
            // partner is still found (`tamis_broadphase::grid`).
            if p.z >= top {
                above += 1;
            }
            // NaN fails the comparison too, and the re-filing then names the particle.
            let d2 = (p - self.lists.ref_pos[i]).length_squared();
            if d2 > thr || d2.is_nan() {
                self.lists.valid = false;
            }
        }
        self.stats.above_top += above;
        if exited {
            self.lists.valid = false;
        }
        if self.mr.is_some() {
            if self.phase.timed {
                let t0 = std::time::Instant::now();
                self.multirate_pass(obs);
                self.phase.sampled[5] += t0.elapsed().as_secs_f64();
            } else {
                self.multirate_pass(obs);
            }
        }
        self.sample_due(obs);
        if time >= self.watch.next_rest {
            self.rest_check(time);
        }
    }

    /// Hands the current state to the recorder and to `obs`, each if its next sample is due.
    pub(crate) fn sample_due<O: Observer + ?Sized>(&mut self, obs: &mut O) {
        let time = self.time();
        let rec_due = time >= self.watch.recorder.next_sample();
        let obs_due = time >= obs.next_sample();
        if !(rec_due || obs_due) {
            return;
        }
        // With free particles, the view holds the stepped ones then the free ones at the step.
        let all;
        let c = if self.free.live > 0 {
            all = self.snapshot();
            (&all.id, &all.pos, &all.vel, &all.radius)
        } else {
            let c = &self.cols;
            (&c.id, &c.pos, &c.vel, &c.radius)
        };
        let view = View {
            time,
            id: c.0,
            pos: c.1,
            vel: c.2,
            radius: c.3,
            resting: &[],
        };
        if rec_due {
            self.watch.recorder.sample(&view);
        }
        if obs_due {
            obs.sample(&view);
        }
    }

    /// The trapping rule: confined within `rest_radius` of an anchor for `rest_time`. A wedged
    /// grain rolls to and fro in its pocket forever (no rolling resistance, undamped
    /// tangential springs); a grain crossing a pore or bouncing does not stay confined.
    /// Leaving the ball re-anchors at the current position.
    fn rest_check(&mut self, time: f64) {
        let mut all = !self.is_empty();
        let w = &mut self.watch;
        w.next_rest = time + self.cfg.rest_check_interval;
        let reach = self.cfg.rest_radius;
        for i in 0..self.cols.len() {
            let moved = (self.cols.pos[i] - w.rest_ref[i]).length_squared();
            if moved > reach * reach || moved.is_nan() || w.rest_since[i].is_nan() {
                w.rest_ref[i] = self.cols.pos[i];
                w.rest_since[i] = time;
            }
            all &= time - w.rest_since[i] >= self.cfg.stop.rest_time;
        }
        if self.free.live > 0 {
            all &= self.rest_check_free(time);
        }
        self.watch.all_at_rest = all;
    }

    /// Records the particles that meet the trapping rule now (at the end of a run).
    pub(crate) fn record_trapped<O: Observer + ?Sized>(&mut self, obs: &mut O) {
        let time = self.time();
        for i in 0..self.cols.len() {
            let since = self.watch.rest_since[i];
            if !since.is_nan() && time - since >= self.cfg.stop.rest_time {
                let rec = TrappedRecord {
                    id: self.cols.id[i],
                    position: self.cols.pos[i],
                    since,
                };
                self.watch.recorder.trapped(&rec);
                obs.trapped(&rec);
            }
        }
        let mut free = Vec::new();
        self.for_each_free(|g, p, _| {
            if !g.rest_since.is_nan() && time - g.rest_since >= self.cfg.stop.rest_time {
                free.push(TrappedRecord {
                    id: g.id,
                    position: p,
                    since: g.rest_since,
                });
            }
        });
        for rec in free {
            self.watch.recorder.trapped(&rec);
            obs.trapped(&rec);
        }
    }

    /// Removes particle `i` from every column (swap-remove: the last particle takes its index).
    pub(crate) fn remove(&mut self, i: usize) {
        if let Some(mr) = self.mr.as_mut() {
            mr.forget_index(i, self.cols.len() - 1);
        }
        self.cols.swap_remove(i, I::ROTATION);
        self.watch.swap_remove(i);
        self.lists.ref_pos.swap_remove(i);
        self.integ.swap_remove(i);
    }
}
