//! The force pass: pair forces over each particle's own contact lists, in fixed-size chunks
//! that rayon may run in parallel, with the reactions on partners applied afterwards in a fixed
//! order — bit-identical whatever the thread count.

use rayon::prelude::*;
use tamis_contact::{
    ContactForce, ContactHistory, Effective, Frame, Motion, NormalLaw, PairLaw, TangentialLaw,
};
use tamis_core::DVec3;
use tamis_integrate::Integrator;

use super::lists::{BedEntry, PpEntry};
use super::state::Ledger;
use super::{ClassLaws, Engine};
use crate::SoftError;

/// Particles handled by one force task; fixed so that the work split, hence the result, does
/// not depend on the number of threads.
pub const CHUNK: usize = 256;

struct Ctx<'a, N: NormalLaw, T: TangentialLaw> {
    laws: &'a ClassLaws<N, T>,
    dt: f64,
    gravity: DVec3,
    pos: &'a [DVec3],
    vel: &'a [DVec3],
    omega: &'a [DVec3],
    radius: &'a [f64],
    mass: &'a [f64],
    bed_start: &'a [u32],
    shifts: &'a [DVec3],
    pp_start: &'a [u32],
}

/// One chunk of particles `a..b` with its slices of the accelerations and contact lists.
struct Job<'a, H> {
    a: usize,
    b: usize,
    acc: &'a mut [DVec3],
    alpha: &'a mut [DVec3],
    bed: &'a mut [BedEntry<H>],
    pp: &'a mut [PpEntry<H>],
}

/// What a force task returns: its counters, the reactions (partner index, Δacceleration,
/// Δangular acceleration) to apply to particles of later chunks' lists, and the energy its
/// contacts dissipated this step (J; zero unless the dissipation variant ran).
struct ChunkOut {
    stats: ChunkStats,
    reactions: Vec<(u32, DVec3, DVec3)>,
    dissipated: Ledger,
}

#[derive(Clone, Copy, Default)]
struct ChunkStats {
    pg: u64,
    pp: u64,
    max_ov: f64,
}

impl<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool> Engine<N, T, I, PP> {
    /// Forces on the initial state, so that the first half-kick sees the contacts a state
    /// starts with (a data file of grains already inside the bed, a restart from a peer's
    /// state), as LAMMPS and LIGGGHTS compute them at set-up. Histories are not advanced
    /// (dt = 0 in the laws, then every history back to fresh), the counters are left as they
    /// were and the lists are re-filed at the first step, so a state without contacts steps
    /// exactly as if this pass had not run.
    pub(crate) fn setup_forces(&mut self) -> Result<(), SoftError> {
        if self.cols.pos.is_empty() {
            return Ok(());
        }
        let stats = self.stats;
        self.check_lists()?;
        self.forces_at(0.0);
        let fresh = ContactHistory::<N, T>::default();
        for ent in &mut self.lists.bed {
            ent.hist = fresh;
        }
        for ent in &mut self.lists.pp {
            ent.hist = fresh;
        }
        self.stats = stats;
        self.lists.valid = false;
        self.integ.clear();
        for i in 0..self.cols.len() {
            let alpha = if I::ROTATION {
                self.cols.alpha[i]
            } else {
                DVec3::ZERO
            };
            self.integ.push(self.cols.acc[i], alpha);
        }
        Ok(())
    }

    /// Pair forces with `dt` as the laws' step (0 at set-up: springs do not advance).
    pub(crate) fn forces_at(&mut self, dt: f64) {
        let c = &mut self.cols;
        let l = &mut self.lists;
        let n = c.pos.len();
        let (nb_total, np_total) = (l.bed.len(), l.pp.len());
        let ctx = Ctx {
            laws: &self.laws,
            dt,
            gravity: self.cfg.gravity,
            pos: &c.pos,
            vel: &c.vel,
            omega: &c.omega,
            radius: &c.radius,
            mass: &c.mass,
            bed_start: &l.bed_start,
            shifts: &self.shifts,
            pp_start: &l.pp_start,
        };
        let mut jobs = Vec::with_capacity(n.div_ceil(CHUNK));
        let (mut acc_rest, mut alpha_rest) = (&mut c.acc[..], &mut c.alpha[..]);
        let (mut bed_rest, mut pp_rest) = (&mut l.bed[..], &mut l.pp[..]);
        let mut a = 0;
        while a < n {
            let b = (a + CHUNK).min(n);
            let (acc, rest) = acc_rest.split_at_mut(b - a);
            acc_rest = rest;
            let (alpha, rest) = alpha_rest.split_at_mut(if I::ROTATION { b - a } else { 0 });
            alpha_rest = rest;
            let nb = (ctx.bed_start[b] - ctx.bed_start[a]) as usize;
            let (bed, rest) = bed_rest.split_at_mut(nb);
            bed_rest = rest;
            let np = if PP {
                (ctx.pp_start[b] - ctx.pp_start[a]) as usize
            } else {
                0
            };
            let (pp, rest) = pp_rest.split_at_mut(np);
            pp_rest = rest;
            jobs.push(Job {
                a,
                b,
                acc,
                alpha,
                bed,
                pp,
            });
            a = b;
        }
        // The bookkeeping is a compile-time variant of the loop, chosen here once per step, so
        // a run without it runs the very loop it ran before the option existed. Not at set-up
        // (dt = 0): nothing moves, and the histories are reset afterwards.
        let results = if self.cfg.track_dissipation && dt > 0.0 {
            run_jobs::<N, T, I, PP, true>(&ctx, jobs, self.pool.as_ref(), self.in_pool)
        } else {
            run_jobs::<N, T, I, PP, false>(&ctx, jobs, self.pool.as_ref(), self.in_pool)
        };
        // Reactions on the partners of particle pairs, in chunk then list order: the same
        // order whatever the number of threads.
        for r in results {
            for (j, da, dw) in r.reactions {
                c.acc[j as usize] += da;
                if I::ROTATION {
                    c.alpha[j as usize] += dw;
                }
            }
            self.stats.pg_contacts += r.stats.pg;
            self.stats.pp_contacts += r.stats.pp;
            self.stats.max_overlap_ratio = self.stats.max_overlap_ratio.max(r.stats.max_ov);
            // Summed in chunk order (chunks have a fixed size): the same sums whatever the
            // number of threads.
            self.ledger.normal += r.dissipated.normal;
            self.ledger.tangential += r.dissipated.tangential;
        }
        self.stats.candidates += (nb_total + np_total) as u64;
    }
}

/// Runs the force tasks, on rayon workers when there are several chunks and threads.
fn run_jobs<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool, const DISS: bool>(
    ctx: &Ctx<'_, N, T>,
    jobs: Vec<Job<'_, ContactHistory<N, T>>>,
    pool: Option<&rayon::ThreadPool>,
    in_pool: bool,
) -> Vec<ChunkOut> {
    let par = |jobs: Vec<Job<'_, _>>| -> Vec<ChunkOut> {
        jobs.into_par_iter()
            .map(|j| kernel::<N, T, I, PP, DISS>(ctx, j))
            .collect()
    };
    match pool {
        _ if in_pool && jobs.len() > 1 => par(jobs),
        Some(pool) if jobs.len() > 1 => pool.install(|| par(jobs)),
        _ => jobs
            .into_iter()
            .map(|j| kernel::<N, T, I, PP, DISS>(ctx, j))
            .collect(),
    }
}

/// Energy one touching contact removes in one step, J, split by slot: what the integrator
/// is handed minus what the elastic parts store (thesis §3.5.2).
///
/// - Normal: (F_n − F_el(δ)) δ̇ dt, with F_el(δ) the law's force at zero overlap rate and the
///   pre-step history (k_n δ for the LSD, (3.27)/(3.33)): the dashpot's ν_n δ̇² dt, and while
///   the max(0, ·) clamp of (3.33) is active, −k_n δ δ̇ dt ≥ 0 (the spring energy the clamp
///   withholds).
/// - Tangential: −P_t dt − ΔE_t, with P_t the power of F_t and of the torques on the pair at
///   the velocities the law sees, and ΔE_t the change of the spring energy
///   ([`TangentialLaw::elastic_energy`]): Coulomb sliding, the viscous part, and the ½ k_t
///   |V^t dt|² of the implicit spring update.
///
/// δ̇ and the velocities are those of the force point (the integrator's estimate at the time
/// of the positions), so this is a one-point quadrature of the dissipated power.
#[inline]
#[allow(clippy::too_many_arguments)]
fn dissipation<N: NormalLaw, T: TangentialLaw>(
    law: &PairLaw<N, T>,
    frame: &Frame,
    motion: &Motion,
    eff: &Effective,
    before: &ContactHistory<N, T>,
    after: &ContactHistory<N, T>,
    cf: &ContactForce,
    dt: f64,
) -> (f64, f64) {
    let rate = -motion.v_ij.dot(frame.normal);
    let mut h = before.normal;
    let f_el = law.normal.force(frame.overlap, 0.0, eff, &mut h);
    let d_n = (cf.normal_force - f_el) * rate * dt;
    if !T::NEEDS_ROTATION {
        return (d_n, 0.0);
    }
    let f_t = cf.tangential_force;
    let p_t = f_t.dot(motion.v_ij) + cf.torque_i.dot(motion.w_i) + cf.torque_j.dot(motion.w_j);
    let stored = law.tangential.elastic_energy(&after.tangential)
        - law.tangential.elastic_energy(&before.tangential);
    (d_n, -p_t * dt - stored)
}

/// Runs `f`; with `warm`, on a rayon pool, lets another worker spin until `f` is done (it runs
/// nothing else: if no worker takes the spinner, this thread finds the flag set and returns).
pub(crate) fn with_warm<R: Send>(warm: bool, f: impl FnOnce() -> R + Send) -> R {
    if !warm {
        return f();
    }
    let done = std::sync::atomic::AtomicBool::new(false);
    let (r, ()) = rayon::join(
        || {
            let r = f();
            done.store(true, std::sync::atomic::Ordering::Release);
            r
        },
        || {
            while !done.load(std::sync::atomic::Ordering::Acquire) {
                std::hint::spin_loop();
            }
        },
    );
    r
}

/// Ends a contact that no longer overlaps: its history goes back to the default, the state
/// of a new contact (a write only at separation; nothing at all without friction).
#[inline]
fn separate<H: Copy + Default + PartialEq>(hist: &mut H, has_history: bool) {
    if has_history && *hist != H::default() {
        *hist = H::default();
    }
}

/// One chunk's forces; with `DISS`, also the energy its contacts dissipate (a separate
/// monomorphic copy: without it not one extra instruction runs).
#[inline]
fn kernel<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool, const DISS: bool>(
    ctx: &Ctx<'_, N, T>,
    job: Job<'_, ContactHistory<N, T>>,
) -> ChunkOut {
    let has_history = PairLaw::<N, T>::HAS_HISTORY;
    let rot = I::ROTATION && T::NEEDS_ROTATION;
    let mut st = ChunkStats::default();
    let mut reactions = Vec::new();
    let mut diss = Ledger::default();
    let bed_base = ctx.bed_start[job.a] as usize;
    let pp_base = ctx.pp_start[job.a] as usize;
    let mut seen = 0;
    for i in job.a..job.b {
        let p = ctx.pos[i];
        let v = ctx.vel[i];
        let r = ctx.radius[i];
        let m = ctx.mass[i];
        let w = if I::ROTATION {
            ctx.omega[i]
        } else {
            DVec3::ZERO
        };
        let mut f = DVec3::ZERO;
        let mut tq = DVec3::ZERO;
        let (e0, e1) = (ctx.bed_start[i] as usize, ctx.bed_start[i + 1] as usize);
        for ent in &mut job.bed[e0 - bed_base..e1 - bed_base] {
            if let Some(frame) = Frame::sphere_sphere(p - ent.centre, r, ent.radius) {
                let mut h = ent.hist;
                let eff = Effective::sphere_fixed_sphere(m, r, ent.radius);
                let motion = Motion {
                    v_ij: v,
                    w_i: w,
                    w_j: DVec3::ZERO,
                };
                let cf = ctx.laws.pg.force(&frame, &motion, &eff, ctx.dt, &mut h);
                if DISS {
                    let (d_n, d_t) = dissipation(
                        &ctx.laws.pg,
                        &frame,
                        &motion,
                        &eff,
                        &ent.hist,
                        &h,
                        &cf,
                        ctx.dt,
                    );
                    diss.normal += d_n;
                    diss.tangential += d_t;
                }
                if has_history {
                    ent.hist = h;
                }
                f += cf.force;
                if rot {
                    tq += cf.torque_i;
                }
                st.pg += 1;
                st.max_ov = st.max_ov.max(frame.overlap / (2.0 * r));
            } else {
                if DISS {
                    // A spring dropped at separation: its energy is gone.
                    diss.tangential += ctx.laws.pg.tangential.elastic_energy(&ent.hist.tangential);
                }
                separate(&mut ent.hist, has_history);
            }
        }
        if PP {
            let (e0, e1) = (ctx.pp_start[i] as usize, ctx.pp_start[i + 1] as usize);
            for ent in &mut job.pp[e0 - pp_base..e1 - pp_base] {
                let j = ent.j as usize;
                let rj = ctx.radius[j];
                let rij = p - (ctx.pos[j] + ctx.shifts[ent.shift as usize]);
                if let Some(frame) = Frame::sphere_sphere(rij, r, rj) {
                    let mut h = ent.hist;
                    let mj = ctx.mass[j];
                    let eff = Effective::sphere_sphere(m, mj, r, rj);
                    let motion = Motion {
                        v_ij: v - ctx.vel[j],
                        w_i: w,
                        w_j: if I::ROTATION {
                            ctx.omega[j]
                        } else {
                            DVec3::ZERO
                        },
                    };
                    let cf = ctx.laws.pp.force(&frame, &motion, &eff, ctx.dt, &mut h);
                    if DISS {
                        let (d_n, d_t) = dissipation(
                            &ctx.laws.pp,
                            &frame,
                            &motion,
                            &eff,
                            &ent.hist,
                            &h,
                            &cf,
                            ctx.dt,
                        );
                        diss.normal += d_n;
                        diss.tangential += d_t;
                    }
                    if has_history {
                        ent.hist = h;
                    }
                    f += cf.force;
                    let dw = if rot {
                        tq += cf.torque_i;
                        cf.torque_j / (0.4 * mj * rj * rj)
                    } else {
                        DVec3::ZERO
                    };
                    reactions.push((ent.j, -cf.force / mj, dw));
                    st.pp += 2;
                    st.max_ov = st.max_ov.max(frame.overlap / (2.0 * r.min(rj)));
                } else {
                    if DISS {
                        diss.tangential +=
                            ctx.laws.pp.tangential.elastic_energy(&ent.hist.tangential);
                    }
                    separate(&mut ent.hist, has_history);
                }
            }
        }
        // Free flight (the vast majority of particle-steps) costs no division.
        let li = i - job.a;
        let touched = st.pg + st.pp != seen;
        seen = st.pg + st.pp;
        job.acc[li] = if touched {
            ctx.gravity + f / m
        } else {
            ctx.gravity
        };
        if I::ROTATION {
            job.alpha[li] = if rot && touched {
                tq / (0.4 * m * r * r)
            } else {
                DVec3::ZERO
            };
        }
    }
    ChunkOut {
        stats: st,
        reactions,
        dissipated: diss,
    }
}
